// The log panel shows messages from every module, including ones logged on worker threads (they
// are queued onto the GUI thread), and filters by level.
#include <QHeaderView>
#include <QTableView>
#include <thread>

#include "core/util/log.hpp"
#include "widgets/gui_test_util.hpp"
#include "widgets/log/log_panel.hpp"

using md::test::waitUntil;
using md::widgets::LogModel;
using md::widgets::LogPanel;

namespace {

class LogPanelTest : public md::test::GuiTest {};

TEST_F(LogPanelTest, ShowsWarningFromWorkerThread) {
  LogPanel panel;
  Qt::HANDLE guiThread = QThread::currentThreadId();
  Qt::HANDLE appendThread = nullptr;
  QObject::connect(&panel, &LogPanel::messageAdded, [&](int, const QString&, const QString&) {
    appendThread = QThread::currentThreadId();
  });
  std::thread worker([] { md::log::warning("sim", "stage drifted 3 um during capture"); });
  worker.join();
  // Queued: nothing is appended until the GUI thread processes events.
  EXPECT_EQ(panel.model()->rowCount(), 0);
  ASSERT_TRUE(waitUntil([&] { return panel.model()->rowCount() == 1; }));
  const auto& e = panel.model()->entry(0);
  EXPECT_EQ(e.level, md::log::Level::Warning);
  EXPECT_EQ(e.module, QStringLiteral("sim"));
  EXPECT_EQ(e.message, QStringLiteral("stage drifted 3 um during capture"));
  EXPECT_EQ(panel.warningCount(), 1);
  EXPECT_EQ(panel.errorCount(), 0);
  EXPECT_EQ(appendThread, guiThread);
  EXPECT_EQ(panel.model()->index(0, LogModel::MessageColumn).data().toString(),
            QStringLiteral("stage drifted 3 um during capture"));
}

TEST_F(LogPanelTest, ManyThreadsNothingLost) {
  LogPanel panel;
  std::vector<std::thread> ts;
  for (int t = 0; t < 4; ++t)
    ts.emplace_back([t] {
      for (int i = 0; i < 50; ++i) md::log::error("worker" + std::to_string(t), "failure " + std::to_string(i));
    });
  for (auto& t : ts) t.join();
  ASSERT_TRUE(waitUntil([&] { return panel.model()->rowCount() == 200; }));
  EXPECT_EQ(panel.errorCount(), 200);
}

TEST_F(LogPanelTest, FiltersByLevelAndText) {
  LogPanel panel;
  md::log::info("hdr", "merged 12 exposures");
  md::log::warning("registration", "drift above 2 px");
  md::log::error("camera", "no frame within 5 s");
  ASSERT_TRUE(waitUntil([&] { return panel.model()->rowCount() == 3; }));
  EXPECT_EQ(panel.visibleRowCount(), 3);  // default: info and above
  panel.setMinimumLevel(md::log::Level::Warning);
  EXPECT_EQ(panel.visibleRowCount(), 2);
  panel.setMinimumLevel(md::log::Level::Error);
  EXPECT_EQ(panel.visibleRowCount(), 1);
  panel.setMinimumLevel(md::log::Level::Info);
  panel.filterModel()->setText(QStringLiteral("drift"));
  EXPECT_EQ(panel.visibleRowCount(), 1);
  panel.filterModel()->setText(QString());
  panel.clear();
  EXPECT_EQ(panel.model()->rowCount(), 0);
  EXPECT_EQ(panel.warningCount(), 0);
}

TEST_F(LogPanelTest, DestroyedPanelStopsListening) {
  {
    LogPanel panel;
    md::log::warning("x", "queued but never delivered");
  }  // destroyed with a queued message pending
  QCoreApplication::processEvents();
  md::log::warning("x", "after the panel is gone");  // must not crash
  SUCCEED();
}

TEST(LogModelTest, DropsOldestBeyondCapacity) {
  LogModel m(3);
  for (int i = 0; i < 5; ++i) m.append({QDateTime::currentDateTime(), md::log::Level::Info, "m", QString::number(i)});
  ASSERT_EQ(m.rowCount(), 3);
  EXPECT_EQ(m.entry(0).message, QStringLiteral("2"));
  EXPECT_EQ(m.entry(2).message, QStringLiteral("4"));
}

// The Level column shows its whole word beside the icon (not elided to "E…"), in a panel as
// narrow as a dock and with messages far longer than the panel.
TEST_F(LogPanelTest, LevelColumnShowsTheWholeWord) {
  LogPanel panel;
  panel.resize(420, 200);
  panel.show();
  md::log::info("studio", "started");
  md::log::warning("fit", std::string(400, 'w'));
  md::log::error("studio", "Fit failed: " + std::string(300, 'e'));
  ASSERT_TRUE(waitUntil([&] { return panel.model()->rowCount() == 3; }));
  QCoreApplication::processEvents();
  QTableView* t = panel.table();
  const QFontMetrics fm(t->font());
  int needed = 0;
  for (int r = 0; r < 3; ++r)
    needed = std::max(needed, fm.horizontalAdvance(panel.model()->index(r, LogModel::LevelColumn).data().toString()));
  const int icon = t->style()->pixelMetric(QStyle::PM_SmallIconSize);
  EXPECT_GE(t->columnWidth(LogModel::LevelColumn), needed + icon) << "text " << needed << " px, icon " << icon << " px";
  EXPECT_GE(t->columnWidth(LogModel::LevelColumn), fm.horizontalAdvance(QStringLiteral("Warning")) + icon);
}

}  // namespace
