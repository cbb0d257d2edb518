// The studio's Stage panel on a small simulated rig (80 x 80 px scene, depth of field 20 µm, its own
// simulated world), driving the Device panel's stage in the devices thread: a +10 µm jog, Ctrl+Page
// Up (+100 µm), a Go to beyond the travel (the stage's own refusal shown), Stop during a slow move
// (the stage is left between start and target), and Autofocus from 200 µm away (within a quarter of
// the depth of field of the scene's focus). `MICRODOME_STAGE_PANEL_SHOT=FILE` also writes a picture
// of the panel after the autofocus (docs/images/stage-panel.png).
#include <QDockWidget>
#include <QLabel>
#include <QPushButton>
#include <QTemporaryDir>
#include <QTest>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "app/studio/capture_panel.hpp"
#include "app/studio/device_panel.hpp"
#include "app/studio/main_window.hpp"
#include "app/studio/stage_panel.hpp"
#include "core/util/json_util.hpp"
#include "widgets/gui_test_util.hpp"

using md::dev::DeviceKind;
using md::dev::DeviceState;
using md::studio::DevicePanel;
using md::studio::MainWindow;
using md::studio::StagePanel;
using md::studio::StudioOptions;
using md::test::waitUntil;
namespace fs = std::filesystem;

namespace {

constexpr double kFocusZ_um = 40.0;
constexpr double kDof_um = 20.0;

class StagePanelTest : public md::test::GuiTest {
protected:
  void SetUp() override {
    GuiTest::SetUp();
    if (IsSkipped()) return;
    ASSERT_TRUE(tmp.isValid());
    options.settings_file = tmp.filePath(QStringLiteral("studio.ini"));
    options.ask_resume_capture = false;
    static int world = 0;
    const std::string world_name = "stage-panel-" + std::to_string(++world);
    md::Json rig = md::readJsonFile(fs::path(MICRODOME_SOURCE_DIR) / "resources/rigs/simulated.json");
    for (auto& d : rig["devices"]) {
      md::Json& s = d["settings"];
      s["world"] = world_name;
      if (d["kind"] == "camera") {
        s["scene"]["size"] = 80;
        s["scene"]["depth_of_field_um"] = kDof_um;
        s["scene"]["focus_z_um"] = kFocusZ_um;
        s["scene"]["drift_max_px"] = 0.0;
      }
    }
    rig_file = tmp.filePath(QStringLiteral("rig.json"));
    std::ofstream(rig_file.toStdString()) << rig.dump(2);
  }

  // The window with the Stage dock shown and the rig's devices idle.
  StagePanel* openPanel(MainWindow& w) {
    w.capturePanel()->setRigFile(rig_file);
    w.show();
    QDockWidget* dock = w.dock(QStringLiteral("stageDock"));
    EXPECT_NE(dock, nullptr);
    if (!dock) return nullptr;
    dock->show();
    dock->raise();
    StagePanel* p = w.stagePanel();
    p->activate();
    DevicePanel* d = w.devicePanel();
    const bool up = waitUntil(
        [&] {
          return d->state(DeviceKind::Stage) == DeviceState::Idle && d->state(DeviceKind::Camera) == DeviceState::Idle &&
                 d->state(DeviceKind::LightDome) == DeviceState::Idle && p->hasPosition();
        },
        30000);
    EXPECT_TRUE(up) << "the devices did not come up: " << p->statusText().toStdString();
    return up ? p : nullptr;
  }
  static bool settledAt(const StagePanel* p, double z) { return !p->isMoving() && std::abs(p->position_um() - z) < 1e-6; }

  QTemporaryDir tmp;
  StudioOptions options;
  QString rig_file;
};

TEST_F(StagePanelTest, JogButtonsAndPageUpKeysMoveTheStage) {
  MainWindow w(options);
  StagePanel* p = openPanel(w);
  ASSERT_NE(p, nullptr);
  EXPECT_DOUBLE_EQ(p->position_um(), 0.0);
  EXPECT_DOUBLE_EQ(p->limits().min_um, -2000.0);
  EXPECT_DOUBLE_EQ(p->limits().max_um, 2000.0);
  EXPECT_TRUE(p->findChild<QLabel*>(QStringLiteral("stageLimits"))->text().contains(QStringLiteral("2000")));
  ASSERT_TRUE(p->hasSpeed());
  EXPECT_DOUBLE_EQ(p->speed_um_s(), 2000.0);

  auto* plus10 = p->findChild<QPushButton*>(QStringLiteral("jogPlus10"));
  ASSERT_NE(plus10, nullptr);
  ASSERT_TRUE(plus10->isEnabled());
  QTest::mouseClick(plus10, Qt::LeftButton);
  ASSERT_TRUE(waitUntil([&] { return settledAt(p, 10.0); }, 10000)) << p->position_um() << " " << p->lastError().toStdString();
  EXPECT_TRUE(p->findChild<QLabel*>(QStringLiteral("stagePosition"))->text().contains(QStringLiteral("10.00")));
  EXPECT_TRUE(p->lastError().isEmpty()) << p->lastError().toStdString();

  p->setFocus();
  QTest::keyClick(p, Qt::Key_PageUp, Qt::ControlModifier);
  ASSERT_TRUE(waitUntil([&] { return settledAt(p, 110.0); }, 10000)) << p->position_um();
  QTest::keyClick(p, Qt::Key_PageDown, Qt::ShiftModifier);
  ASSERT_TRUE(waitUntil([&] { return settledAt(p, 100.0); }, 10000)) << p->position_um();
  QTest::keyClick(p, Qt::Key_PageDown);
  ASSERT_TRUE(waitUntil([&] { return settledAt(p, 99.0); }, 10000)) << p->position_um();
  // after each move a frame is measured in the devices thread
  ASSERT_TRUE(waitUntil([&] { return p->hasFocusValue() && std::abs(p->focusHistory().last().x() - 99.0) < 1e-6; }, 10000));
  EXPECT_GT(p->lastFocusValue(), 0.0);

  QTest::mouseClick(p->findChild<QPushButton*>(QStringLiteral("homeButton")), Qt::LeftButton);
  ASSERT_TRUE(waitUntil([&] { return settledAt(p, 0.0); }, 10000)) << p->position_um();
}

TEST_F(StagePanelTest, GoToBeyondTheLimitsShowsTheStagesRefusal) {
  MainWindow w(options);
  StagePanel* p = openPanel(w);
  ASSERT_NE(p, nullptr);
  p->goTo(2500.0);
  ASSERT_TRUE(waitUntil([&] { return !p->lastError().isEmpty(); }, 10000));
  // Stage::moveAbsolute's reason, as DeviceError::message() gives it
  EXPECT_TRUE(p->lastError().contains(QStringLiteral("outside the travel"))) << p->lastError().toStdString();
  EXPECT_TRUE(p->lastError().startsWith(QStringLiteral("stage:"))) << p->lastError().toStdString();
  EXPECT_TRUE(p->lastError().contains(QStringLiteral("move z"))) << p->lastError().toStdString();
  EXPECT_TRUE(p->findChild<QLabel*>(QStringLiteral("stageError"))->text().contains(QStringLiteral("outside the travel")));
  EXPECT_FALSE(p->isMoving());
  EXPECT_DOUBLE_EQ(p->position_um(), 0.0);
  // a good move afterwards clears it
  p->goTo(-25.0);
  ASSERT_TRUE(waitUntil([&] { return settledAt(p, -25.0); }, 10000));
  EXPECT_TRUE(p->lastError().isEmpty());
}

TEST_F(StagePanelTest, StopDuringASlowMoveLeavesTheStageOnTheWay) {
  MainWindow w(options);
  StagePanel* p = openPanel(w);
  ASSERT_NE(p, nullptr);
  p->setSpeed(100.0);
  ASSERT_TRUE(waitUntil([&] { return p->speed_um_s() == 100.0; }, 5000));
  p->goTo(1000.0);  // 10 s at 100 um/s
  ASSERT_TRUE(waitUntil([&] { return p->isMoving(); }, 5000));
  auto* stop = p->findChild<QPushButton*>(QStringLiteral("stopButton"));
  ASSERT_TRUE(stop->isEnabled());
  waitUntil([] { return false; }, 500);
  QTest::mouseClick(stop, Qt::LeftButton);
  ASSERT_TRUE(waitUntil([&] { return !p->isMoving(); }, 5000)) << "the stop did not end the move";
  EXPECT_GT(p->position_um(), 0.0);
  EXPECT_LT(p->position_um(), 1000.0);
  EXPECT_LT(p->position_um(), 500.0) << "the move was not stopped when asked";
  EXPECT_TRUE(p->lastError().isEmpty()) << "a stop is not an error: " << p->lastError().toStdString();
  EXPECT_TRUE(p->findChild<QLabel*>(QStringLiteral("stageError"))->text().startsWith(QStringLiteral("Stopped")));
  // the position the panel shows is the stage's
  const double z = p->position_um();
  p->jog(1.0);
  ASSERT_TRUE(waitUntil([&] { return settledAt(p, z + 1.0); }, 10000)) << p->position_um() << " vs " << z;
}

TEST_F(StagePanelTest, AutofocusFrom200umAwayFindsTheScenesFocus) {
  MainWindow w(options);
  StagePanel* p = openPanel(w);
  ASSERT_NE(p, nullptr);
  p->goTo(kFocusZ_um + 200.0);
  ASSERT_TRUE(waitUntil([&] { return settledAt(p, kFocusZ_um + 200.0); }, 10000));
  auto* af = p->findChild<QPushButton*>(QStringLiteral("autofocusButton"));
  ASSERT_TRUE(waitUntil([&] { return af->isEnabled(); }, 5000));
  QTest::mouseClick(af, Qt::LeftButton);
  EXPECT_TRUE(p->isAutofocusing());
  EXPECT_FALSE(p->findChild<QPushButton*>(QStringLiteral("jogPlus10"))->isEnabled());
  EXPECT_TRUE(p->findChild<QPushButton*>(QStringLiteral("cancelAutofocusButton"))->isEnabled());
  ASSERT_TRUE(waitUntil([&] { return !p->isAutofocusing(); }, 120000)) << "the autofocus did not finish";
  const auto& r = p->lastAutofocus();
  ASSERT_TRUE(r.ok) << r.message.toStdString();
  std::string curve;
  for (const QPointF& q : p->focusHistory()) curve += " (" + std::to_string(q.x()) + ", " + std::to_string(q.y()) + ")";
  EXPECT_LE(std::abs(r.z_um - kFocusZ_um), kDof_um / 4) << "autofocus ended at " << r.z_um << "; samples" << curve;
  EXPECT_DOUBLE_EQ(r.depth_of_field_um, kDof_um);
  EXPECT_GT(r.frames, 3);
  EXPECT_LE(r.frames, StagePanel::kAutofocusMaxFrames);
  EXPECT_DOUBLE_EQ(p->position_um(), r.z_um) << "the stage is left at the focus";
  EXPECT_GE(p->focusHistory().size(), 4);
  const QString status = p->findChild<QLabel*>(QStringLiteral("autofocusStatus"))->text();
  EXPECT_TRUE(status.contains(QString::number(r.frames))) << status.toStdString();
  EXPECT_TRUE(p->findChild<QPushButton*>(QStringLiteral("jogPlus10"))->isEnabled());
  std::cout << "autofocus: Z " << r.z_um << " um (focus " << kFocusZ_um << ") after " << r.frames << " frames, " << r.wall_s << " s\n";

  if (const QByteArray shot = qgetenv("MICRODOME_STAGE_PANEL_SHOT"); !shot.isEmpty()) {
    p->resize(std::max(p->width(), 420), p->sizeHint().height());
    const QImage img = p->grab().toImage();
    EXPECT_TRUE(img.save(QString::fromLocal8Bit(shot)));
  }
}

TEST_F(StagePanelTest, AutofocusCanBeCancelled) {
  MainWindow w(options);
  StagePanel* p = openPanel(w);
  ASSERT_NE(p, nullptr);
  p->setSpeed(200.0);  // slow enough to cancel on the way
  ASSERT_TRUE(waitUntil([&] { return p->speed_um_s() == 200.0; }, 5000));
  ASSERT_TRUE(p->startAutofocus());
  waitUntil([] { return false; }, 800);
  ASSERT_TRUE(p->isAutofocusing()) << "finished before it could be cancelled";
  QTest::mouseClick(p->findChild<QPushButton*>(QStringLiteral("cancelAutofocusButton")), Qt::LeftButton);
  ASSERT_TRUE(waitUntil([&] { return !p->isAutofocusing(); }, 10000)) << "the cancel was not noticed";
  EXPECT_FALSE(p->lastAutofocus().ok);
  EXPECT_TRUE(p->lastAutofocus().cancelled) << p->lastAutofocus().message.toStdString();
  EXPECT_TRUE(p->lastError().isEmpty()) << p->lastError().toStdString();
  // the stage takes moves again
  const double z = p->position_um();
  p->setSpeed(2000.0);
  p->jog(-10.0);
  ASSERT_TRUE(waitUntil([&] { return settledAt(p, z - 10.0); }, 10000)) << p->position_um() << " vs " << z;
}

// Closing the window while an autofocus runs: the devices thread finishes it (cancelled) and then
// deletes its host; nothing waits and nothing crashes.
TEST_F(StagePanelTest, ClosingTheWindowDuringAnAutofocus) {
  {
    MainWindow w(options);
    StagePanel* p = openPanel(w);
    ASSERT_NE(p, nullptr);
    ASSERT_TRUE(p->startAutofocus());
    waitUntil([] { return false; }, 300);
  }
  waitUntil([] { return false; }, 1500);
  SUCCEED();
}

}  // namespace
