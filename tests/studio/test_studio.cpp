// The studio's main window: all docks and menus, the undo stack on a real edit of the session,
// settings (geometry, recent sessions) kept across windows, the German translation, the About box,
// a selected light condition lighting the dome and loading its HDR image, and the Fit Inspector
// inspecting the pixel clicked in the Image panel, and the Process menu running normals, fit and
// height on a worker thread (with progress, cancellation and the document reloaded afterwards).
// The studio's defects found under Xvfb stay fixed: the built-in window icon, View ▸ Reset Layout
// after a restart, an inspected pixel keeping the image in view, Resume Fit only for an
// interrupted fit, the question when another session opens during a step, File ▸ Open Image's
// failures in a message box and PNG files, the Image panel kept across a step, and a step refused
// (the holder named) while another writer holds the session lock.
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
#include <QMessageBox>
#include <QPushButton>
#include <QStatusBar>
#include <QFile>
#include <thread>
#include <fstream>
#include <unistd.h>
#include <functional>

#include "app/studio/main_window.hpp"
#include "app/studio/process_runner.hpp"
#include "app/studio/translations.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/sim/simulate.hpp"
#include "core/svbrdf/fit.hpp"
#include "widgets/fitview/fit_inspector.hpp"
#include "widgets/fitview/fit_options_dialog.hpp"
#include "widgets/domeview/dome_view.hpp"
#include "widgets/gui_test_util.hpp"
#include "widgets/imageview/image_view.hpp"
#include "widgets/log/core_text.hpp"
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
  const QStringList expected = {"sessionDock", "captureDock", "deviceDock", "stageDock", "mosaicDock", "domeDock",
                                 "imageDock", "fitDock", "heightDock", "brdfDock", "relightDock", "materialsDock", "logDock"};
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
  EXPECT_TRUE(w.imageView()->isVisible()) << "inspecting a pixel hid the image clicked on";
  // with the Fit Inspector in a tab beside the Image panel, a click leaves the image in front
  w.tabifyDockWidget(w.dock(QStringLiteral("imageDock")), w.dock(QStringLiteral("fitDock")));
  w.dock(QStringLiteral("imageDock"))->raise();
  ASSERT_TRUE(waitUntil([&] { return w.imageView()->isVisible(); }));
  QTest::mouseClick(canvas, Qt::LeftButton, {}, canvas->rect().center() + QPoint(3, 0));
  ASSERT_TRUE(waitUntil([&] { return inspected.count() == 2 && !fi->isBusy(); }, 20000));
  EXPECT_TRUE(w.imageView()->isVisible()) << "the Fit Inspector's tab was raised over the image";
  EXPECT_TRUE(w.statusBar()->currentMessage().contains(QStringLiteral("Fit Inspector"))) << w.statusBar()->currentMessage().toStdString();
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
      d->findChild<QSpinBox*>(QStringLiteral("fit_max_iterations"))->setValue(1);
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

// Clicks the button named `button` of the modal message box named `box` once it is up (polled).
void answerBox(const QString& box, const QString& button, int tries = 500) {
  QTimer::singleShot(10, [box, button, tries] {
    auto* b = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
    if (!b || b->objectName() != box) {
      if (tries > 0) answerBox(box, button, tries - 1);
      return;
    }
    if (auto* pb = b->findChild<QPushButton*>(button)) pb->click();
  });
}

// A step that runs until it is cancelled (at most 60 s).
md::studio::ProcessRunner::Job untilCancelled() {
  return [](md::Session&, const md::ProgressFn&, const md::CancelToken& c) {
    for (int i = 0; i < 6000 && !c.cancelled(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    c.check();
    return QStringLiteral("ran");
  };
}

TEST_F(StudioTest, WindowIconIsBuiltIn) {
  MainWindow w(options);
  EXPECT_TRUE(QFile::exists(QStringLiteral(":/studio/icons/microdome.svg")));
  EXPECT_FALSE(w.windowIcon().isNull());
  EXPECT_FALSE(w.windowIcon().pixmap(48, 48).isNull()) << "the SVG icon does not render";
}

// View ▸ Reset Layout after a restart with saved settings gives the default sizes (the Dome kept
// about 70 px), and the reset layout is what the next start restores.
TEST_F(StudioTest, ResetLayoutAfterARestartGivesTheDefaultSizes) {
  {
    MainWindow w(options);
    w.show();
    ASSERT_TRUE(waitUntil([&] { return w.isVisible() && w.dock(QStringLiteral("domeDock"))->width() > 100; }));
    w.close();  // saves the layout
  }
  MainWindow w(options);
  w.show();
  ASSERT_TRUE(waitUntil([&] { return w.isVisible(); }));
  waitUntil([] { return false; }, 200);
  w.dock(QStringLiteral("imageDock"))->setFloating(true);
  w.resetLayoutAction()->trigger();
  QDockWidget* dome = w.dock(QStringLiteral("domeDock"));
  EXPECT_TRUE(waitUntil([&] { return dome->width() > w.width() * 30 / 100; }, 3000))
      << "dome " << dome->width() << " px of " << w.width();
  EXPECT_FALSE(w.dock(QStringLiteral("imageDock"))->isFloating());
  EXPECT_GT(w.dock(QStringLiteral("imageDock"))->width(), w.width() * 20 / 100);
  EXPECT_TRUE(waitUntil([&] { return dome->height() > w.height() * 50 / 100; }, 3000)) << "dome " << dome->height() << " px high";
  w.close();
  MainWindow again(options);
  again.show();
  ASSERT_TRUE(waitUntil([&] { return again.isVisible(); }));
  EXPECT_TRUE(waitUntil([&] { return again.dock(QStringLiteral("domeDock"))->width() > again.width() * 30 / 100; }, 3000))
      << "saved after the reset: dome " << again.dock(QStringLiteral("domeDock"))->width() << " px";
}

// Resume Fit is offered only for an interrupted fit (fit.json's status is not "complete").
TEST_F(StudioTest, ResumeFitOnlyForAnInterruptedFit) {
  const QString dir = path("resume");
  simulateCoin(dir);
  MainWindow w(options);
  ASSERT_TRUE(w.openSession(dir, true));
  EXPECT_FALSE(w.resumeFitAction()->isEnabled()) << "no fit at all";
  {
    md::Session s = md::Session::open(dir.toStdString());
    md::svbrdf::FitOptions fo;
    fo.K = 2;
    fo.max_iterations = 1;
    md::svbrdf::fitSession(s, fo);
  }
  ASSERT_TRUE(w.openSession(dir, true));
  EXPECT_FALSE(w.hasResumableFit());
  EXPECT_FALSE(w.resumeFitAction()->isEnabled()) << "the fit is complete";
  EXPECT_FALSE(w.runStep(MainWindow::Step::ResumeFit));
  const QString said = w.statusBar()->currentMessage();
  EXPECT_TRUE(said.contains(QStringLiteral("Fit SVBRDF"))) << said.toStdString();
  EXPECT_FALSE(said.contains(QStringLiteral("--resume"))) << said.toStdString();
  {
    // as a fit killed after an iteration leaves it
    md::Session s = md::Session::open(dir.toStdString());
    md::Json fj = s.readResultJson("svbrdf/fit");
    fj["status"] = "running";
    s.writeResultJson("svbrdf/fit", fj);
  }
  ASSERT_TRUE(w.openSession(dir, true));
  EXPECT_TRUE(w.hasResumableFit());
  EXPECT_TRUE(w.resumeFitAction()->isEnabled());
  {
    // a run whose only iteration was discarded: nothing to resume, said the studio's way
    md::Session s = md::Session::open(dir.toStdString());
    md::Json fj = s.readResultJson("svbrdf/fit");
    fj["iterations"][0]["kept"] = false;
    s.writeResultJson("svbrdf/fit", fj);
  }
  ASSERT_TRUE(w.openSession(dir, true));
  QSignalSpy finished(w.processRunner(), &md::studio::ProcessRunner::finished);
  ASSERT_TRUE(w.runStep(MainWindow::Step::ResumeFit));
  ASSERT_TRUE(waitUntil([&] { return finished.count() == 1; }, 60000));
  EXPECT_FALSE(finished.last().at(2).toBool());
  const QString error = finished.last().at(4).toString();
  EXPECT_TRUE(error.contains(QStringLiteral("nothing to resume"))) << error.toStdString();
  EXPECT_TRUE(error.contains(QStringLiteral("Process > Fit SVBRDF"))) << error.toStdString();
  EXPECT_FALSE(error.contains(QStringLiteral("--resume"))) << error.toStdString();
}

// Opening another session while a step runs asks: keep it running, cancel it, or stay.
TEST_F(StudioTest, OpeningAnotherSessionDuringAStepAsks) {
  for (const char* n : {"A", "B", "C"}) md::test::makeSmallSession(path(n).toStdString());
  options.ask_resume_capture = false;
  MainWindow w(options);
  w.show();
  ASSERT_TRUE(w.openSession(path("A"), true));
  md::studio::ProcessRunner* runner = w.processRunner();
  QSignalSpy finished(runner, &md::studio::ProcessRunner::finished);
  ASSERT_TRUE(runner->start(QStringLiteral("Fit"), path("A"), untilCancelled(), "fit"));
  answerBox(QStringLiteral("stepRunningBox"), QStringLiteral("dontOpen"));
  EXPECT_FALSE(w.openSession(path("B")));
  EXPECT_EQ(QFileInfo(w.document()->dir()), QFileInfo(path("A")));
  EXPECT_TRUE(runner->isRunning());
  answerBox(QStringLiteral("stepRunningBox"), QStringLiteral("keepStepAndOpen"));
  EXPECT_TRUE(w.openSession(path("B")));
  EXPECT_EQ(QFileInfo(w.document()->dir()), QFileInfo(path("B")));
  waitUntil([] { return false; }, 100);
  EXPECT_TRUE(runner->isRunning()) << "kept running";
  answerBox(QStringLiteral("stepRunningBox"), QStringLiteral("cancelStepAndOpen"));
  EXPECT_TRUE(w.openSession(path("C")));
  EXPECT_EQ(QFileInfo(w.document()->dir()), QFileInfo(path("C")));
  ASSERT_TRUE(waitUntil([&] { return finished.count() == 1; }, 10000));
  EXPECT_TRUE(finished.last().at(3).toBool()) << "the step was cancelled";
  // the cancelled step's session is not reloaded into the open one
  EXPECT_EQ(QFileInfo(w.document()->dir()), QFileInfo(path("C")));
}

// File ▸ Open Image: a file that is no image gets a message box naming it (not "a corrupt
// OpenEXR"), and the height preview PNG opens.
TEST_F(StudioTest, OpenImageFailureIsShownAndPngOpens) {
  MainWindow w(options);
  w.show();
  const QString text = path("notes.png");
  {
    std::ofstream f(text.toStdString());
    f << "not an image";
  }
  w.openImage(text);
  QMessageBox* box = nullptr;
  ASSERT_TRUE(waitUntil([&] { return (box = w.findChild<QMessageBox*>(QStringLiteral("openImageError"))) && box->isVisible(); }));
  EXPECT_TRUE(box->text().contains(QStringLiteral("notes.png"))) << box->text().toStdString();
  EXPECT_FALSE(box->text().contains(QStringLiteral("OpenEXR file"), Qt::CaseInsensitive)) << box->text().toStdString();
  box->close();
  cv::Mat p16(12, 16, CV_16UC1, cv::Scalar(30000));
  md::writePng16(path("height_preview.png").toStdString(), p16);
  QSignalSpy loaded(w.imageView(), &md::widgets::ImageView::imageLoaded);
  w.openImage(path("height_preview.png"));
  ASSERT_TRUE(waitUntil([&] { return loaded.count() == 1; }));
  EXPECT_EQ(w.imageView()->image().size(), cv::Size(16, 12));
  EXPECT_EQ(w.findChild<QMessageBox*>(QStringLiteral("openImageError")), nullptr);
}

// A processing step reloads the session but leaves the Image panel as it was: the same image,
// exposure, zoom and pan.
TEST_F(StudioTest, AStepKeepsTheImagePanel) {
  const QString dir = path("keep");
  simulateCoin(dir);
  MainWindow w(options);
  w.show();
  ASSERT_TRUE(w.openSession(dir, true));
  ASSERT_TRUE(waitUntil([&] { return !w.imageView()->isLoading() && !w.imageView()->image().empty(); }));
  const QString title = w.imageView()->title();
  w.imageView()->setExposure(-2.0);
  w.imageView()->setZoom(2.5);
  w.imageView()->setPan(QPointF(12, 7));
  QSignalSpy finished(w.processRunner(), &md::studio::ProcessRunner::finished);
  QSignalSpy loaded(w.imageView(), &md::widgets::ImageView::imageLoaded);
  ASSERT_TRUE(w.runStep(MainWindow::Step::Normals));
  ASSERT_TRUE(waitUntil([&] { return finished.count() == 1; }, 60000));
  ASSERT_TRUE(finished.last().at(2).toBool()) << finished.last().at(4).toString().toStdString();
  waitUntil([&] { return loaded.count() > 0 && !w.imageView()->isLoading(); }, 5000);
  EXPECT_EQ(w.imageView()->title(), title);
  EXPECT_DOUBLE_EQ(w.imageView()->exposure(), -2.0);
  EXPECT_DOUBLE_EQ(w.imageView()->zoom(), 2.5);
  EXPECT_EQ(w.imageView()->pan(), QPointF(12, 7));
}

// A step on a session another writer holds is refused on its worker, and the refusal names the
// holder in a message box; once the lock is free the step runs.
TEST_F(StudioTest, AStepIsRefusedWhileAnotherWriterHoldsTheSession) {
  const QString dir = path("locked");
  simulateCoin(dir);
  MainWindow w(options);
  w.show();
  ASSERT_TRUE(w.openSession(dir, true));
  QSignalSpy finished(w.processRunner(), &md::studio::ProcessRunner::finished);
  {
    md::Session other = md::Session::open(dir.toStdString());
    const md::SessionLock held = other.lockForWriting("fit");
    ASSERT_TRUE(w.runStep(MainWindow::Step::Normals));
    ASSERT_TRUE(waitUntil([&] { return finished.count() == 1; }, 30000));
    EXPECT_FALSE(finished.last().at(2).toBool());
    EXPECT_TRUE(w.processRunner()->lastRefused());
    QMessageBox* box = nullptr;
    ASSERT_TRUE(waitUntil([&] { return (box = w.findChild<QMessageBox*>(QStringLiteral("sessionLockedBox"))) && box->isVisible(); }));
    EXPECT_TRUE(box->text().contains(QStringLiteral("`fit`"))) << box->text().toStdString();
    EXPECT_TRUE(box->text().contains(QStringLiteral("pid %1").arg(::getpid()))) << box->text().toStdString();
    EXPECT_FALSE(w.document()->session()->hasResult("normals.exr"));
    box->close();
  }
  ASSERT_TRUE(w.runStep(MainWindow::Step::Normals));
  ASSERT_TRUE(waitUntil([&] { return finished.count() == 2; }, 60000));
  EXPECT_TRUE(finished.last().at(2).toBool()) << finished.last().at(4).toString().toStdString();
  EXPECT_FALSE(w.processRunner()->lastRefused());
  // the lock was the worker's for the step only: another writer can take it now
  md::Session after = md::Session::open(dir.toStdString());
  EXPECT_NO_THROW(after.lockForWriting("fit"));
}

// In German the core's progress texts, stop reasons and check problems are German too, and numbers
// have decimal commas (the height map's range in the Image panel); in English they are as written.
TEST_F(StudioTest, GermanInterfaceTranslatesCoreTextsAndNumbers) {
  using md::widgets::coreText;
  ASSERT_TRUE(md::studio::installTranslations(QStringLiteral("de")));
  EXPECT_EQ(QLocale().toString(1.5, 'f', 1), QStringLiteral("1,5"));
  EXPECT_EQ(coreText(std::string("cross-validation error rose at iteration 3")),
            QStringLiteral("der Kreuzvalidierungsfehler stieg in Iteration 3"));
  EXPECT_EQ(coreText(std::string("iteration 2: tile 3 of 16")), QStringLiteral("Iteration 2: Kachel 3 von 16"));
  EXPECT_EQ(coreText(std::string("the journal records this HDR image but the file is missing")),
            QStringLiteral("das Journal verzeichnet dieses HDR-Bild, aber die Datei fehlt"));
  EXPECT_EQ(coreText(std::string("a text the studio does not know")), QStringLiteral("a text the studio does not know"));
  const std::string h = path("height_um.exr").toStdString();
  cv::Mat m(4, 8, CV_32FC1);
  for (int x = 0; x < 8; ++x) m.col(x).setTo(-1.25f + 2.5f * float(x) / 7.0f);
  md::writeExr(h, m, {});
  {
    md::widgets::ImageView v;
    QSignalSpy loaded(&v, &md::widgets::ImageView::imageLoaded);
    v.openFile(QString::fromStdString(h));
    ASSERT_TRUE(waitUntil([&] { return loaded.count() == 1; }));
    EXPECT_TRUE(v.infoText().contains(QStringLiteral("Höhe -1,25 µm bis 1,25 µm"))) << v.infoText().toStdString();
  }
  md::studio::removeTranslations();
  EXPECT_EQ(coreText(std::string("iteration 2: tile 3 of 16")), QStringLiteral("iteration 2: tile 3 of 16"));
}

}  // namespace
