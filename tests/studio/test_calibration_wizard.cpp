// The calibration wizard end to end on a small perturbed simulated rig (96 x 96 px, rig seed 7,
// 12 point lights, no device waits): opened from Tools ▸ Calibrate Rig…, each part's page has the
// simulated rig place its target, captures through the capture engine (the Devices panel's devices
// released and reopened), calibrates, shows the detection over the capture and the result's plot,
// and is accepted into calibration.json; Intensity and Stray light reuse the Stage and Lights
// captures. The Summary compares the sections with the previous calibration, applies the
// calibration to an open session and references it from a rig file. With
// MICRODOME_WIZARD_SHOTS=DIR the pages are saved there (docs/images/calibration-*.png).
#include <QCheckBox>
#include <QDir>
#include <QLabel>
#include <QMenu>
#include <QPushButton>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <vtkChartXY.h>

#include "app/studio/calibration_overlay.hpp"
#include "app/studio/calibration_wizard.hpp"
#include "app/studio/capture_panel.hpp"
#include "app/studio/device_panel.hpp"
#include "app/studio/main_window.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/session/session.hpp"
#include "core/util/json_util.hpp"
#include "devices/sim/sim_world.hpp"
#include "widgets/fitview/chart_view.hpp"
#include "widgets/gui_test_util.hpp"

using md::studio::CalibrationOverlay;
using md::studio::CalibrationPartPage;
using md::studio::CalibrationWizard;
using md::studio::CalibrationWizardOptions;
using md::studio::MainWindow;
using md::studio::StudioOptions;
using md::test::waitUntil;
namespace fs = std::filesystem;

namespace {

class CalibrationWizardTest : public md::test::GuiTest {
protected:
  void SetUp() override {
    GuiTest::SetUp();
    if (IsSkipped()) return;
    ASSERT_TRUE(tmp.isValid());
    if (qEnvironmentVariableIsSet("MICRODOME_TEST_KEEP")) tmp.setAutoRemove(false);
    options.settings_file = tmp.filePath(QStringLiteral("studio.ini"));
    options.ask_resume_capture = false;
    md::Json rig = md::readJsonFile(fs::path(MICRODOME_SOURCE_DIR) / "resources/rigs/simulated.json");
    auto& scene = rig["devices"][0]["settings"]["scene"];
    scene["size"] = 96;
    scene["perturbed_rig_seed"] = 7;
    scene["drift_max_px"] = 0;
    rig["devices"][0]["settings"]["world"] = "calibration-wizard-test";
    for (auto& d : rig["devices"]) d["settings"]["world"] = "calibration-wizard-test";
    rig_file = tmp.filePath(QStringLiteral("rig.json"));
    std::ofstream(rig_file.toStdString()) << rig.dump(2);
  }
  QTemporaryDir tmp;
  StudioOptions options;
  QString rig_file;
};

void shot(QWidget* w, const char* name) {
  const QByteArray dir = qgetenv("MICRODOME_WIZARD_SHOTS");
  if (dir.isEmpty()) return;
  QCoreApplication::processEvents();
  const QImage img = w->grab().toImage();
  EXPECT_TRUE(img.save(QDir(QString::fromLocal8Bit(dir)).filePath(QLatin1String(name)))) << name;
}

TEST_F(CalibrationWizardTest, RunsEveryPartEndToEndOnTheSimulatedRig) {
  MainWindow w(options);
  w.capturePanel()->setRigFile(rig_file);
  w.devicePanel()->activate();
  ASSERT_TRUE(waitUntil([&] { return w.devicePanel()->isLoaded(); }, 20000));
  ASSERT_NE(w.toolsMenu(), nullptr);
  ASSERT_TRUE(w.toolsMenu()->actions().size() >= 1);

  CalibrationWizardOptions o;
  o.calibration_dir = tmp.filePath(QStringLiteral("cal"));
  o.time_scale = 0;
  o.point_lights = 12;
  o.engine.faults.fault_wait_s = 5;
  CalibrationWizard* wiz = w.openCalibrationWizard(o);
  ASSERT_NE(wiz, nullptr);
  EXPECT_TRUE(wiz->isSimulated());
  EXPECT_EQ(wiz->options().rig_file, rig_file);
  ASSERT_EQ(wiz->partPages().size(), 6);

  QStringList done, unavailable;
  for (CalibrationPartPage* page : wiz->partPages()) {
    const std::string part = page->info().part;
    SCOPED_TRACE(part);
    ASSERT_EQ(wiz->currentPage(), page);
    // the simulated rig places the page's target
    ASSERT_TRUE(waitUntil([&] { return page->captureButton()->isEnabled(); }, 20000)) << page->message().toStdString();
    EXPECT_EQ(wiz->placedSample().toStdString(), page->info().target);
    EXPECT_FALSE(page->isComplete());
    QTest::mouseClick(page->captureButton(), Qt::LeftButton);
    EXPECT_TRUE(wiz->isBusy());
    ASSERT_TRUE(waitUntil([&] {
      return page->state() == CalibrationPartPage::State::Done || page->state() == CalibrationPartPage::State::Failed;
    }, 60000));
    if (page->state() == CalibrationPartPage::State::Failed) {
      const QString m = page->message();
      if (m.contains(QStringLiteral("not available in this build"))) {
        // a part whose calibration has not landed in core/calibration yet
        std::cout << "part " << part << " not available: " << m.toStdString() << "\n";
        unavailable << QString::fromStdString(part);
        page->findChild<QCheckBox*>(QStringLiteral("skipPart"))->setChecked(true);
        ASSERT_TRUE(page->isComplete());
        wiz->next();
        continue;
      }
      FAIL() << part << " failed: " << m.toStdString();
    }
    // the capture (or the reused one) and the report
    ASSERT_FALSE(page->sessions().isEmpty());
    EXPECT_TRUE(fs::exists(fs::path(page->sessions().front().toStdString()) / "session.json"));
    if (part == "intensity") {
      EXPECT_EQ(page->sessions(), wiz->partPage("stage")->sessions()) << "reuses the white-target capture";
    }
    if (part == "stray") {
      EXPECT_EQ(page->sessions(), wiz->partPage("lights")->sessions()) << "reuses the chrome-ball capture";
    }
    EXPECT_TRUE(page->report().is_object());
    // the detection over the all-on image
    CalibrationOverlay* ov = page->overlay();
    EXPECT_TRUE(ov->hasImage());
    EXPECT_EQ(ov->imageSize(), QSize(96, 96));
    using K = CalibrationOverlay::Shape::Kind;
    if (part == "lights") {
      EXPECT_EQ(ov->shapeCount(K::Circle), 1) << "the ball's outline";
      EXPECT_GE(ov->shapeCount(K::Point), 6) << "the highlights";
      EXPECT_GE(page->chart()->seriesCount(), 2) << "the LED map, measured and nominal";
    }
    if (part == "color") {
      EXPECT_EQ(ov->shapeCount(K::Rect), 24) << "the chart's patches";
      EXPECT_GE(page->chart()->chart()->GetNumberOfPlots(), 2) << "the ΔE00 bars and the target";
    }
    if (part == "resolution") {
      EXPECT_EQ(ov->shapeCount(K::Rect), 1) << "the edge's region";
      EXPECT_GE(page->chart()->seriesCount(), 3) << "the MTF curves";
      EXPECT_GT(md::test::distinctColors(ov->render(4.0)), 20);
    }
    EXPECT_FALSE(page->figuresLabel()->text().isEmpty());
    EXPECT_FALSE(page->findChild<QLabel*>(QStringLiteral("diagram"))->pixmap().isNull()) << "the target's diagram";
    if (part == "lights") shot(wiz, "calibration-lights.png");
    if (part == "color") shot(wiz, "calibration-colour.png");
    if (part == "resolution") shot(wiz, "calibration-resolution.png");
    // Accept: the section is in the calibration folder
    QTest::mouseClick(page->acceptButton(), Qt::LeftButton);
    ASSERT_TRUE(page->isAccepted()) << wiz->lastMessage().toStdString();
    const auto cal = md::calibration::CalibrationFile::open(fs::path(o.calibration_dir.toStdString()));
    EXPECT_TRUE(cal.has(part));
    done << QString::fromStdString(part);
    ASSERT_TRUE(page->isComplete());
    wiz->next();
  }
  std::cout << "calibrated: " << done.join(QLatin1Char(' ')).toStdString()
            << (unavailable.isEmpty() ? std::string() : "; not available yet: " + unavailable.join(QLatin1Char(' ')).toStdString()) << "\n";
  EXPECT_FALSE(done.isEmpty());

  // Summary: the figures of every accepted section (no previous calibration here)
  ASSERT_EQ(wiz->currentPage(), wiz->summaryPage());
  auto* summary = wiz->summaryPage();
  EXPECT_GE(summary->figureRows(), done.size());
  for (const QString& part : done) {
    bool found = false;
    for (int r = 0; r < summary->table()->rowCount(); ++r) found |= summary->table()->item(r, 0)->text() == part;
    EXPECT_TRUE(found) << part.toStdString();
  }
  shot(wiz, "calibration-summary.png");

  // Apply to an open session (a copy of a capture) and reference from a rig file
  const QString sessionCopy = tmp.filePath(QStringLiteral("session"));
  QString captured;
  for (CalibrationPartPage* page : wiz->partPages())
    if (captured.isEmpty() && !page->sessions().isEmpty()) captured = page->sessions().front();
  ASSERT_FALSE(captured.isEmpty());
  fs::copy(captured.toStdString(), sessionCopy.toStdString(), fs::copy_options::recursive);
  ASSERT_TRUE(w.openSession(sessionCopy, true));
  QTest::mouseClick(summary->applyButton(), Qt::LeftButton);
  EXPECT_TRUE(summary->statusLabel()->text().contains(QStringLiteral("Applied"))) << summary->statusLabel()->text().toStdString();
  const md::Session applied = md::Session::open(sessionCopy.toStdString(), md::Session::Mode::ReadOnly);
  EXPECT_TRUE(applied.calibration().is_object() && !applied.calibration().empty());
  ASSERT_TRUE(wiz->referenceFromRigFile(rig_file)) << wiz->lastMessage().toStdString();
  const md::Json rig = md::readJsonFile(rig_file.toStdString());
  EXPECT_EQ(fs::path(rig.value("calibration", std::string())), fs::absolute(o.calibration_dir.toStdString()));

  // a second wizard compares with the calibration the rig file now references
  wiz->close();
  ASSERT_TRUE(waitUntil([&] { return w.calibrationWizard() == nullptr; }, 5000));
  CalibrationWizardOptions o2 = o;
  o2.calibration_dir = tmp.filePath(QStringLiteral("cal2"));
  CalibrationWizard* wiz2 = w.openCalibrationWizard(o2);
  EXPECT_EQ(fs::path(wiz2->previousCalibration().toStdString()), fs::absolute(o.calibration_dir.toStdString()));
  wiz2->summaryPage()->refresh();
  int previous = 0;
  for (int r = 0; r < wiz2->summaryPage()->table()->rowCount(); ++r)
    previous += wiz2->summaryPage()->table()->item(r, 2)->text() != QStringLiteral("–");
  EXPECT_GE(previous, done.size()) << "the previous calibration's figures";
  wiz2->close();
}

TEST_F(CalibrationWizardTest, SimulatedWorldPlacesSamplesKeepingTheRig) {
  md::dev::PhysicsSceneOptions so;
  so.size = 32;
  so.perturbed_rig_seed = 7;
  so.noise = false;
  auto world = md::dev::SimWorld::shared("place-sample-test", so);
  world->placeSample("chrome-ball");  // before the scene is built: recorded
  EXPECT_EQ(world->samplePreset(), "chrome-ball");
  const md::Rig before = world->scene().rig();
  EXPECT_TRUE(world->scene().perturbed());
  EXPECT_EQ(world->scene().sampleJson().value("preset", std::string()), "chrome-ball");
  const md::dev::PhysicsScene* ball = &world->scene();
  world->placeSample("white-target");
  EXPECT_EQ(world->samplePreset(), "white-target");
  EXPECT_NE(&world->scene(), ball);
  EXPECT_TRUE(world->scene().perturbed()) << "the rig's perturbation is kept";
  EXPECT_EQ(world->scene().rig().toJson(), before.toJson()) << "the same nominal rig";
  EXPECT_EQ(world->scene().trueRig().toJson(), ball->trueRig().toJson()) << "the same physical rig";
  world->placeSample("chrome-ball");
  EXPECT_EQ(&world->scene(), ball) << "a sample placed before takes its scene again";
  EXPECT_THROW(world->placeSample("no-such-preset"), md::Error);
  EXPECT_EQ(world->samplePreset(), "chrome-ball");
}

}  // namespace
