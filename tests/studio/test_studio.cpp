// The studio's main window: all docks and menus, the undo stack on a real edit of the session,
// settings (geometry, recent sessions) kept across windows, the German translation, the About box,
// a selected light condition lighting the dome and loading its HDR image, and the Fit Inspector
// inspecting the pixel clicked in the Image panel, and the Process menu running normals, fit and
// height on a worker thread (with progress, cancellation and the document reloaded afterwards).
#include <QDockWidget>
#include <QMenu>
#include <QSignalSpy>
#include <QTableWidget>
#include <QTest>
#include <QTimer>
#include <QComboBox>
#include <QSpinBox>
#include <QApplication>
#include <QTemporaryDir>
#include <unistd.h>
#include <functional>

#include "app/studio/main_window.hpp"
#include "app/studio/process_runner.hpp"
#include "app/studio/translations.hpp"
#include "core/sim/simulate.hpp"
#include "core/svbrdf/fit.hpp"
#include "widgets/fitview/fit_inspector.hpp"
#include "widgets/fitview/fit_options_dialog.hpp"
#include "widgets/domeview/dome_view.hpp"
#include "widgets/gui_test_util.hpp"
#include "widgets/imageview/image_view.hpp"
#include "widgets/log/log_panel.hpp"
#include "widgets/session/session_panel.hpp"
#include "widgets/test_session_util.hpp"

using md::studio::MainWindow;
using md::studio::StudioOptions;
using md::test::waitUntil;
namespace fs = std::filesystem;

namespace {

class StudioTest : public md::test::GuiTest {
protected:
  void SetUp() override {
    GuiTest::SetUp();
    if (IsSkipped()) return;
    ASSERT_TRUE(tmp.isValid());
    options.settings_file = tmp.filePath(QStringLiteral("studio.ini"));
  }
  void TearDown() override { md::studio::removeTranslations(); }
  QString path(const char* name) const { return tmp.filePath(QLatin1String(name)); }

  QTemporaryDir tmp;
  StudioOptions options;
};

// A small simulated capture for the processing tests: the coin, 32 x 32 px, 60 point lights and no
// SH patterns (photometric-stereo normals), in `dir`.
void simulateCoin(const QString& dir) {
  md::sim::SimOptions so;
  so.plan.sh_patterns = false;
  so.point_lights = 60;
  md::sim::simulateSession(dir.toStdString(), "coin", 32, 3, so);
}

md::Json sampleOnDisk(const QString& dir) {
  return md::Session::open(dir.toStdString(), md::Session::Mode::ReadOnly).sample();
}

TEST_F(StudioTest, OpensWithAllDocksAndMenus) {
  MainWindow w(options);
  w.show();
  ASSERT_TRUE(waitUntil([&] { return w.domeView()->framesRendered() > 0; })) << "the dome view never painted";
  const QStringList expected = {"sessionDock", "captureDock", "deviceDock", "stageDock", "domeDock", "imageDock", "fitDock", "logDock"};
  ASSERT_EQ(w.docks().size(), expected.size());
  for (const QString& name : expected) {
    QDockWidget* d = w.dock(name);
    ASSERT_NE(d, nullptr) << name.toStdString();
    EXPECT_FALSE(d->isHidden()) << name.toStdString();
    EXPECT_FALSE(d->windowTitle().isEmpty());
    EXPECT_TRUE(d->toggleViewAction()->isChecked());
    EXPECT_TRUE(w.viewMenu()->actions().contains(d->toggleViewAction())) << name.toStdString();
  }
  EXPECT_TRUE(w.dock(QStringLiteral("domeDock"))->isVisible());
  EXPECT_TRUE(w.dock(QStringLiteral("logDock"))->isVisible());
  EXPECT_EQ(w.fileMenu()->title(), QStringLiteral("&File"));
  EXPECT_EQ(w.editMenu()->title(), QStringLiteral("&Edit"));
  EXPECT_EQ(w.viewMenu()->title(), QStringLiteral("&View"));
  EXPECT_EQ(w.helpMenu()->title(), QStringLiteral("&Help"));
  EXPECT_TRUE(w.editMenu()->actions().contains(w.undoAction()));
  EXPECT_FALSE(w.undoAction()->isEnabled());  // nothing to undo yet

  // The View menu's toggle hides and shows a dock.
  QAction* logToggle = w.dock(QStringLiteral("logDock"))->toggleViewAction();
  logToggle->trigger();
  EXPECT_TRUE(w.dock(QStringLiteral("logDock"))->isHidden());
  logToggle->trigger();
  EXPECT_FALSE(w.dock(QStringLiteral("logDock"))->isHidden());

  // The dome shows the default 374-LED layout; the grabbed window is not blank.
  EXPECT_EQ(w.domeView()->lightCount(), 374);
  const QImage shot = w.grab().toImage();
  EXPECT_GT(md::test::distinctColors(shot), 200);
}

TEST_F(StudioTest, UndoRedoRenamesTheSample) {
  MainWindow w(options);
  const QString dir = path("S");
  ASSERT_TRUE(w.newSession(dir, QStringLiteral("original"), true));
  EXPECT_EQ(w.document()->sampleName(), QStringLiteral("original"));
  EXPECT_EQ(w.recentSessions().value(0), QFileInfo(dir).absoluteFilePath());

  ASSERT_TRUE(w.renameSample(QStringLiteral("gold foil")));
  EXPECT_EQ(w.document()->sampleName(), QStringLiteral("gold foil"));
  EXPECT_EQ(sampleOnDisk(dir)["name"], "gold foil") << "the edit must be saved";
  EXPECT_TRUE(w.undoAction()->isEnabled());
  EXPECT_TRUE(w.undoAction()->text().contains(QStringLiteral("gold foil"))) << w.undoAction()->text().toStdString();
  EXPECT_TRUE(w.windowTitle().startsWith(QStringLiteral("gold foil")));

  w.undoAction()->trigger();
  EXPECT_EQ(w.document()->sampleName(), QStringLiteral("original"));
  EXPECT_EQ(sampleOnDisk(dir)["name"], "original");
  EXPECT_TRUE(w.redoAction()->isEnabled());

  w.redoAction()->trigger();
  EXPECT_EQ(w.document()->sampleName(), QStringLiteral("gold foil"));
  EXPECT_EQ(sampleOnDisk(dir)["name"], "gold foil");

  // A description is another undoable edit; undoing it removes the field again.
  ASSERT_TRUE(w.setSampleDescription(QStringLiteral("rolled, 25 um")));
  EXPECT_EQ(sampleOnDisk(dir)["description"], "rolled, 25 um");
  EXPECT_EQ(w.document()->undoStack()->count(), 2);
  w.undoAction()->trigger();
  EXPECT_FALSE(sampleOnDisk(dir).contains("description"));
  EXPECT_EQ(sampleOnDisk(dir)["name"], "gold foil");

  // No change, no command.
  EXPECT_FALSE(w.renameSample(QStringLiteral("gold foil")));
  // Opening another session starts a new history.
  md::test::makeSmallSession(path("T").toStdString());
  ASSERT_TRUE(w.openSession(path("T"), true));
  EXPECT_EQ(w.document()->undoStack()->count(), 0);
}

TEST_F(StudioTest, ReadOnlySessionRefusesEdits) {
  const QString dir = path("R");
  md::test::makeSmallSession(dir.toStdString());
  MainWindow w(options);
  ASSERT_TRUE(w.document()->open(dir, nullptr, /*readOnly=*/true));
  EXPECT_FALSE(w.document()->isWritable());
  EXPECT_EQ(w.document()->session()->mode(), md::Session::Mode::ReadOnly);
  QSignalSpy failed(w.document(), &md::studio::StudioDocument::editFailed);
  EXPECT_FALSE(w.renameSample(QStringLiteral("x")));
  EXPECT_EQ(failed.count(), 1);
  EXPECT_EQ(w.document()->undoStack()->count(), 0);
  EXPECT_EQ(sampleOnDisk(dir)["name"], "brushed steel");
  if (::geteuid() != 0) {
    // A folder without write permission opens read-only by itself.
    fs::permissions(dir.toStdString(), fs::perms::owner_write, fs::perm_options::remove);
    ASSERT_TRUE(w.openSession(dir, true));
    EXPECT_FALSE(w.document()->isWritable());
    fs::permissions(dir.toStdString(), fs::perms::owner_write, fs::perm_options::add);
  }
}

TEST_F(StudioTest, BadSessionIsReportedAndNothingChanges) {
  MainWindow w(options);
  ASSERT_TRUE(w.newSession(path("good"), QStringLiteral("keep me"), true));
  const int errorsBefore = w.logPanel()->errorCount();
  EXPECT_FALSE(w.openSession(path("no-such-folder"), true));
  EXPECT_EQ(w.document()->sampleName(), QStringLiteral("keep me")) << "the open session stays open";
  ASSERT_TRUE(waitUntil([&] { return w.logPanel()->errorCount() > errorsBefore; }));
  EXPECT_FALSE(w.recentSessions().contains(QFileInfo(path("no-such-folder")).absoluteFilePath()));
}

TEST_F(StudioTest, SettingsKeepGeometryAndRecentSessions) {
  md::test::makeSmallSession(path("A").toStdString());
  {
    MainWindow w(options);
    w.show();
    w.resize(1000, 700);
    waitUntil([&] { return w.width() == 1000; }, 2000);
    ASSERT_TRUE(w.openSession(path("A"), true));
    w.dock(QStringLiteral("fitDock"))->hide();
    w.close();  // saves
  }
  MainWindow w2(options);
  EXPECT_EQ(w2.recentSessions(), QStringList{QFileInfo(path("A")).absoluteFilePath()});
  w2.show();
  ASSERT_TRUE(waitUntil([&] { return w2.isVisible(); }));
  EXPECT_EQ(w2.size(), QSize(1000, 700));
  EXPECT_TRUE(w2.dock(QStringLiteral("fitDock"))->isHidden()) << "dock state restored";
  EXPECT_FALSE(w2.dock(QStringLiteral("domeDock"))->isHidden());
}

TEST_F(StudioTest, GermanTranslationChangesMenus) {
  EXPECT_TRUE(md::studio::availableLanguages().contains(QStringLiteral("de")));
  EXPECT_EQ(md::studio::chooseLanguage({"studio", "--lang", "de"}), QStringLiteral("de"));
  EXPECT_EQ(md::studio::chooseLanguage({"studio", "--lang=en"}), QStringLiteral("en"));
  ASSERT_TRUE(md::studio::installTranslations(QStringLiteral("de")));
  {
    MainWindow w(options);
    EXPECT_EQ(w.fileMenu()->title(), QStringLiteral("&Datei"));
    EXPECT_EQ(w.editMenu()->title(), QStringLiteral("&Bearbeiten"));
    EXPECT_EQ(w.dock(QStringLiteral("logDock"))->windowTitle(), QStringLiteral("Protokoll"));
    EXPECT_EQ(w.dock(QStringLiteral("domeDock"))->windowTitle(), QStringLiteral("Kuppel"));
    // Switching language at run time retranslates the open window.
    md::studio::removeTranslations();
    QCoreApplication::processEvents();
    EXPECT_EQ(w.fileMenu()->title(), QStringLiteral("&File"));
    md::studio::installTranslations(QStringLiteral("de"));
    QCoreApplication::processEvents();
    EXPECT_EQ(w.fileMenu()->title(), QStringLiteral("&Datei"));
  }
  EXPECT_FALSE(md::studio::installTranslations(QStringLiteral("xx")));
}

TEST_F(StudioTest, AboutListsLibraryVersions) {
  MainWindow w(options);
  const QString about = w.aboutText();
  for (const char* name : {"MicroDome", "Qt", "VTK", "OpenCV", "Ceres", "OpenEXR", "Aravis"})
    EXPECT_TRUE(about.contains(QLatin1String(name))) << name;
  EXPECT_TRUE(about.contains(QStringLiteral("9.1"))) << "VTK version";
  EXPECT_TRUE(about.contains(QLatin1String(qVersion())));
}

TEST_F(StudioTest, SelectedConditionLightsDomeAndLoadsHdr) {
  const QString dir = path("S");
  md::test::makeSmallSession(dir.toStdString());
  MainWindow w(options);
  ASSERT_TRUE(w.openSession(dir, true));
  EXPECT_EQ(w.sessionPanel()->conditionCount(), 4);
  // The first condition (L000) is shown on open.
  EXPECT_EQ(w.domeView()->litCount(), 1);
  EXPECT_FLOAT_EQ(w.domeView()->levels()[0], 1.0f);
  w.selectCondition(QStringLiteral("L200"), false);
  EXPECT_EQ(w.domeView()->litCount(), 1);
  EXPECT_FLOAT_EQ(w.domeView()->levels()[200], 1.0f);
  w.selectCondition(QStringLiteral("sh_1_0_pos"), false);
  EXPECT_EQ(w.domeView()->litCount(), 187);
  w.selectCondition(QStringLiteral("allon_0"), false);
  EXPECT_EQ(w.domeView()->litCount(), 374);
  // Activating a condition with an HDR image shows it.
  // (opening already loaded L000's HDR image: the first lit condition is shown)
  QSignalSpy loaded(w.imageView(), &md::widgets::ImageView::imageLoaded);
  w.selectCondition(QStringLiteral("L000"), true);
  ASSERT_TRUE(waitUntil([&] { return loaded.count() >= 1 && !w.imageView()->isLoading(); }));
  EXPECT_EQ(w.imageView()->image().cols, 64);
  EXPECT_NEAR(w.imageView()->image().at<cv::Vec3f>(3, 3)[1], 0.5f, 1e-3);
}

TEST_F(StudioTest, FitInspectorInspectsTheClickedPixel) {
  // a fitted session: the simulated coin, 32 x 32 px, 60 point lights, K = 2, one iteration
  const QString dir = path("fitted");
  simulateCoin(dir);
  {
    md::Session s = md::Session::open(dir.toStdString());
    md::svbrdf::FitOptions fo;
    fo.K = 2;
    fo.max_iterations = 1;
    md::svbrdf::fitSession(s, fo);
  }
  MainWindow w(options);
  w.show();
  md::widgets::FitInspector* fi = w.fitInspector();
  ASSERT_NE(fi, nullptr);
  EXPECT_EQ(w.dock(QStringLiteral("fitDock"))->widget(), fi);
  QSignalSpy loaded(fi, &md::widgets::FitInspector::fitLoaded);
  ASSERT_TRUE(w.openSession(dir, true));
  ASSERT_TRUE(waitUntil([&] { return loaded.count() == 1; }, 30000)) << fi->statusText().toStdString();
  EXPECT_EQ(fi->basisCount(), 2);
  // opening showed the first light's HDR image; a click on its centre pixel inspects (16, 16)
  ASSERT_TRUE(waitUntil([&] { return !w.imageView()->isLoading() && !w.imageView()->image().empty(); }));
  QSignalSpy inspected(fi, &md::widgets::FitInspector::pixelInspected);
  QWidget* canvas = w.imageView()->canvas();
  QTest::mouseClick(canvas, Qt::LeftButton, {}, canvas->rect().center());
  ASSERT_TRUE(waitUntil([&] { return inspected.count() == 1 && !fi->isBusy(); }, 20000));
  ASSERT_NE(fi->inspection(), nullptr);
  EXPECT_NEAR(fi->inspection()->x, 16, 1);
  EXPECT_NEAR(fi->inspection()->y, 16, 1);
  EXPECT_EQ(fi->inspection()->lights.size(), 60u);
  EXPECT_TRUE(w.dock(QStringLiteral("fitDock"))->isVisible());
  // a basis' weight map goes to the Image panel
  emit fi->basisTable()->cellDoubleClicked(0, 0);
  EXPECT_EQ(w.imageView()->image().channels(), 1);
  EXPECT_EQ(w.imageView()->image().size(), cv::Size(32, 32));
  EXPECT_TRUE(w.imageView()->title().contains(QStringLiteral("basis 0")));
  // closing the session empties the inspector
  w.document()->close();
  EXPECT_FALSE(fi->hasFit());
  EXPECT_TRUE(fi->statusText().contains(QStringLiteral("Open a session")));
}

TEST_F(StudioTest, ProcessMenuRunsTheStepsOnAWorker) {
  const QString dir = path("process");
  simulateCoin(dir);
  MainWindow w(options);
  w.show();
  ASSERT_TRUE(w.openSession(dir, true));
  ASSERT_TRUE(w.renameSample(QStringLiteral("coin under test")));  // an undoable edit before processing
  md::studio::ProcessRunner* runner = w.processRunner();
  QSignalSpy finished(runner, &md::studio::ProcessRunner::finished);
  QSignalSpy progress(runner, &md::studio::ProcessRunner::progress);
  QAction* rename = nullptr;
  for (QAction* a : w.editMenu()->actions())
    if (a->text().contains(QStringLiteral("name"))) rename = a;
  ASSERT_NE(rename, nullptr);
  auto runAndWait = [&](MainWindow::Step step, int K) {
    const int before = finished.count();
    md::svbrdf::FitOptions fo;
    fo.K = K;
    EXPECT_TRUE(w.runStep(step, fo));
    EXPECT_FALSE(w.runStep(step, fo)) << "a second step started while one runs";
    EXPECT_FALSE(rename->isEnabled()) << "sample edits while a step writes the session";
    EXPECT_TRUE(waitUntil([&] { return finished.count() > before; }, 120000));
    const QList<QVariant> r = finished.last();
    EXPECT_TRUE(r.at(2).toBool()) << r.at(0).toString().toStdString() << ": " << r.at(4).toString().toStdString();
  };
  runAndWait(MainWindow::Step::Normals, 0);
  EXPECT_TRUE(w.document()->session()->hasResult("normals.exr"));  // the document was reloaded
  EXPECT_TRUE(rename->isEnabled());
  QSignalSpy loaded(w.fitInspector(), &md::widgets::FitInspector::fitLoaded);
  runAndWait(MainWindow::Step::Fit, 2);
  EXPECT_GT(progress.count(), 0);
  EXPECT_TRUE(w.document()->session()->hasResult("svbrdf/fit.json"));
  ASSERT_TRUE(waitUntil([&] { return loaded.count() >= 1 && !w.fitInspector()->isBusy(); }, 30000));
  EXPECT_EQ(w.fitInspector()->basisCount(), 2);
  runAndWait(MainWindow::Step::Height, 0);
  EXPECT_TRUE(w.document()->session()->hasResult("height_um.exr"));
  // the undo history survived the reloads
  EXPECT_TRUE(w.undoAction()->isEnabled());
  EXPECT_EQ(w.document()->sampleName(), QStringLiteral("coin under test"));
  // a step cancelled at once ends as cancelled and leaves a session that opens
  const int before = finished.count();
  md::svbrdf::FitOptions two;
  two.K = 2;
  ASSERT_TRUE(w.runStep(MainWindow::Step::Fit, two));
  runner->cancel();
  ASSERT_TRUE(waitUntil([&] { return finished.count() > before; }, 120000));
  EXPECT_TRUE(finished.last().at(3).toBool()) << finished.last().at(4).toString().toStdString();
  EXPECT_NO_THROW(md::Session::open(dir.toStdString(), md::Session::Mode::ReadOnly));
  EXPECT_TRUE(rename->isEnabled());
}

// Process > Fit SVBRDF asks for the options, fits with them (fit.json records them) and offers them
// again next time; cancelling the dialog fits nothing.
TEST_F(StudioTest, FitDialogRunsTheChosenOptionsAndOffersThemAgain) {
  const QString dir = path("fitdialog");
  simulateCoin(dir);
  MainWindow w(options);
  w.show();
  ASSERT_TRUE(w.openSession(dir, true));
  QSignalSpy finished(w.processRunner(), &md::studio::ProcessRunner::finished);
  int shownK = -1;
  // answers the dialog once it is up (polled, so a slow start cannot leave exec() waiting)
  std::function<void(bool, int)> answer = [&](bool accept, int tries) {
    QTimer::singleShot(20, [&, accept, tries] {
      auto* d = qobject_cast<md::widgets::FitOptionsDialog*>(QApplication::activeModalWidget());
      if (!d) {
        if (tries > 0) answer(accept, tries - 1);
        return;
      }
      shownK = d->kSpin()->value();
      if (!accept) {
        d->reject();
        return;
      }
      d->kSpin()->setValue(2);
      d->fresnelCombo()->setCurrentIndex(1);  // the Fresnel slope
      d->findChild<QSpinBox*>(QStringLiteral("fitIterations"))->setValue(1);
      d->accept();
    });
  };
  answer(true, 250);
  ASSERT_TRUE(w.fitWithDialog());
  EXPECT_EQ(shownK, 0) << "the first dialog shows the defaults";
  ASSERT_TRUE(waitUntil([&] { return finished.count() == 1; }, 120000));
  EXPECT_TRUE(finished.last().at(2).toBool()) << finished.last().at(4).toString().toStdString();
  const md::Json fj = w.document()->session()->readResultJson("svbrdf/fit");
  EXPECT_EQ(fj["options"]["K"], 2);
  EXPECT_EQ(fj["options"]["fresnel"], "linear-in-cos-theta-d");
  EXPECT_EQ(fj["iterations"].size(), 1u);
  answer(false, 250);
  EXPECT_FALSE(w.fitWithDialog()) << "a cancelled dialog started a fit";
  EXPECT_EQ(shownK, 2) << "the dialog did not offer the last fit's options";
  EXPECT_FALSE(w.processRunner()->isRunning());
}

}  // namespace
