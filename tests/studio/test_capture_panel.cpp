// The studio's Capture panel and Device panel on a small simulated rig (24 x 24 px, a 12-condition
// plan): a capture started from the panel runs on its own thread, reports every condition done and
// opens its session; pause and resume during a capture; a cancelled capture is resumable and
// Resume capture completes it; the Device panel shows the rig's devices idle, All on / All off and
// one LED (also by a click in the Dome view) reach the simulated dome.
#include <QCheckBox>
#include <QDir>
#include <QDockWidget>
#include <QFileInfo>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QThread>
#include <QTest>
#include <filesystem>
#include <fstream>

#include "app/studio/capture_panel.hpp"
#include "app/studio/capture_runner.hpp"
#include "app/studio/device_panel.hpp"
#include "app/studio/main_window.hpp"
#include "core/session/session.hpp"
#include "core/util/json_util.hpp"
#include "devices/capture/capture_options.hpp"
#include "devices/capture/capture_setup.hpp"
#include "widgets/domeview/dome_view.hpp"
#include "widgets/liveview/live_view.hpp"
#include "widgets/gui_test_util.hpp"

using md::capture::ConditionStatus;
using md::dev::DeviceKind;
using md::dev::DeviceState;
using md::studio::CapturePanel;
using md::studio::DevicePanel;
using md::studio::MainWindow;
using md::studio::StudioOptions;
using md::test::waitUntil;
namespace fs = std::filesystem;

namespace {

constexpr int kConditions = 12;

class CapturePanelTest : public md::test::GuiTest {
protected:
  void SetUp() override {
    GuiTest::SetUp();
    if (IsSkipped()) return;
    ASSERT_TRUE(tmp.isValid());
    options.settings_file = tmp.filePath(QStringLiteral("studio.ini"));
    options.ask_resume_capture = false;
    // the simulated rig at 24 x 24 px
    md::Json rig = md::readJsonFile(fs::path(MICRODOME_SOURCE_DIR) / "resources/rigs/simulated.json");
    rig["devices"][0]["settings"]["scene"]["size"] = 24;
    rig_file = tmp.filePath(QStringLiteral("rig.json"));
    std::ofstream(rig_file.toStdString()) << rig.dump(2);
    // dark, one all-on, 10 point lights; brackets of 250 and 2000 us
    md::CapturePlan plan;
    plan.default_exposures_us = {250, 2000};
    md::LightCondition dark;
    dark.id = "DARK";
    dark.kind = md::ConditionKind::Dark;
    plan.conditions.push_back(dark);
    md::LightCondition all;
    all.id = "ALLON_000";
    all.kind = md::ConditionKind::AllOn;
    plan.conditions.push_back(all);
    for (int i = 0; i < 10; ++i) {
      md::LightCondition c;
      c.led = i * 37;
      c.id = md::pointConditionId(c.led);
      c.kind = md::ConditionKind::Point;
      plan.conditions.push_back(c);
    }
    plan_file = tmp.filePath(QStringLiteral("plan.json"));
    std::ofstream(plan_file.toStdString()) << plan.toJson().dump(2);
  }
  QString path(const char* name) const { return tmp.filePath(QLatin1String(name)); }

  void setUpCapture(CapturePanel* p, const char* out, double scale) {
    p->setRigFile(rig_file);
    p->setPlanFile(plan_file);
    p->setOutputDir(path(out));
    p->setSampleName(QStringLiteral("test coin"));
    p->setTimeScale(scale);
    md::capture::EngineOptions eo;
    eo.faults.fault_wait_s = 5;
    p->setEngineOptions(eo);
  }
  static int hdrFiles(const QString& dir) {
    return int(QDir(QDir(dir).filePath(QStringLiteral("hdr"))).entryList(QDir::Files).size());
  }
  static int countStatus(const CapturePanel* p, ConditionStatus s) {
    int n = 0;
    for (int i = 0; i < p->conditionCount(); ++i) n += p->conditionStatus(i) == s;
    return n;
  }
  static QPushButton* button(CapturePanel* p, const char* name) { return p->findChild<QPushButton*>(QLatin1String(name)); }

  QTemporaryDir tmp;
  StudioOptions options;
  QString rig_file, plan_file;
};

TEST_F(CapturePanelTest, PlanInfoCountsConditionsAndEstimatesTime) {
  MainWindow w(options);
  CapturePanel* p = w.capturePanel();
  ASSERT_NE(p, nullptr);
  ASSERT_NE(w.dock(QStringLiteral("deviceDock")), nullptr);
  EXPECT_EQ(p->planFile(), QString());
  EXPECT_EQ(p->planConditionCount(), 447);  // the standard plan on the default dome
  EXPECT_GT(p->planEstimate_s(), 447 * 0.066);
  p->setPlanFile(plan_file);
  EXPECT_EQ(p->planConditionCount(), kConditions);
  // 12 x 66 ms latch + 11 brackets of 2.25 ms exposure and 16 ms readout (+ the dark's)
  EXPECT_NEAR(p->planEstimate_s(), 12 * (0.066 + 0.00225 + 0.016), 1e-6);
  EXPECT_FALSE(button(p, "startButton")->isEnabled());  // no output folder yet
  p->setOutputDir(path("s"));
  EXPECT_TRUE(button(p, "startButton")->isEnabled());
  EXPECT_FALSE(button(p, "pauseButton")->isEnabled());
  EXPECT_FALSE(button(p, "cancelButton")->isEnabled());
}

TEST_F(CapturePanelTest, OptionsFormFollowsTheDeclaredTable) {
  MainWindow w(options);
  CapturePanel* p = w.capturePanel();
  const auto& specs = md::capture::engineOptionSpecs();
  for (const auto& spec : specs)
    EXPECT_NE(p->findChild<QWidget*>(QString::fromStdString("option-" + spec.name)), nullptr) << spec.name;
  // The form shows what it is given and gives back what it shows.
  md::capture::EngineOptions o;
  o.exposure.max_exposures = 2;
  o.exposure.enabled = false;
  o.faults.fault_wait_s = 12.5;
  p->setEngineOptions(o);
  EXPECT_EQ(md::capture::engineOptionsToJson(p->engineOptions()), md::capture::engineOptionsToJson(o));
  auto* spin = p->findChild<QSpinBox*>(QStringLiteral("option-max-exposures"));
  ASSERT_NE(spin, nullptr);
  EXPECT_EQ(spin->maximum(), int(md::capture::findEngineOption("max-exposures")->maximum));
  spin->setValue(3);
  EXPECT_EQ(p->engineOptions().exposure.max_exposures, 3);
  p->findChild<QCheckBox*>(QStringLiteral("option-fixed-exposures"))->setChecked(false);
  EXPECT_TRUE(p->engineOptions().exposure.enabled);
}

TEST_F(CapturePanelTest, CaptureCompletesAndOpensTheSession) {
  MainWindow w(options);
  w.show();
  CapturePanel* p = w.capturePanel();
  setUpCapture(p, "cap", 0.0);
  ASSERT_TRUE(p->startCapture()) << p->lastMessage().toStdString();
  EXPECT_TRUE(p->isBusy());
  EXPECT_FALSE(button(p, "startButton")->isEnabled());
  ASSERT_TRUE(waitUntil([&] { return !p->isBusy(); }, 120000)) << "the capture did not finish";
  ASSERT_EQ(p->conditionCount(), kConditions) << p->lastMessage().toStdString();
  for (int i = 0; i < kConditions; ++i) EXPECT_EQ(p->conditionStatus(i), ConditionStatus::Done) << i;
  EXPECT_EQ(p->conditionTable()->rowCount(), kConditions);
  EXPECT_EQ(p->conditionTable()->item(kConditions - 1, 2)->text(), QStringLiteral("done"));
  EXPECT_EQ(p->progressBar()->value(), 1000);
  EXPECT_GT(p->framesShown(), 0);
  EXPECT_FALSE(p->lastFrame().empty());
  EXPECT_EQ(p->lastFrame().width(), 24);
  ASSERT_TRUE(w.document()->isOpen());
  EXPECT_EQ(QFileInfo(w.document()->dir()), QFileInfo(path("cap")));
  EXPECT_EQ(hdrFiles(path("cap")), kConditions);
  EXPECT_EQ(p->resumableDir(), QString());
  EXPECT_FALSE(button(p, "startButton")->isEnabled());  // the folder exists now
  EXPECT_FALSE(p->startCapture());
  EXPECT_TRUE(p->lastMessage().contains(QStringLiteral("already exists"))) << p->lastMessage().toStdString();
  EXPECT_FALSE(md::capture::captureIncomplete(*w.document()->session()));
}

TEST_F(CapturePanelTest, PauseAndResumeDuringACapture) {
  MainWindow w(options);
  w.show();
  CapturePanel* p = w.capturePanel();
  setUpCapture(p, "paused", 1.0);
  QSignalSpy pausedSpy(p->runner(), &md::studio::CaptureRunner::paused);
  QSignalSpy resumedSpy(p->runner(), &md::studio::CaptureRunner::resumed);
  ASSERT_TRUE(p->startCapture());
  ASSERT_TRUE(waitUntil([&] { return p->currentCondition() >= 1 || !p->isBusy(); }, 60000));
  ASSERT_TRUE(p->isBusy()) << "finished before it could be paused: " << p->lastMessage().toStdString();
  EXPECT_TRUE(button(p, "pauseButton")->isEnabled());
  EXPECT_FALSE(button(p, "resumeButton")->isEnabled());
  p->pauseCapture();
  ASSERT_TRUE(waitUntil([&] { return p->isPaused(); }, 20000)) << "the pause was never reported";
  EXPECT_EQ(pausedSpy.count(), 1);
  EXPECT_TRUE(p->pauseLine().startsWith(QStringLiteral("Paused"))) << p->pauseLine().toStdString();
  EXPECT_FALSE(button(p, "pauseButton")->isEnabled());
  EXPECT_TRUE(button(p, "resumeButton")->isEnabled());
  EXPECT_TRUE(p->progressBar()->text().contains(QStringLiteral("paused")) || p->progressBar()->format().contains(QStringLiteral("paused")));
  // nothing new is captured while paused
  const int capturing = p->currentCondition();
  waitUntil([] { return false; }, 600);
  EXPECT_TRUE(p->isPaused());
  EXPECT_EQ(p->currentCondition(), capturing);
  p->resumeCapture();
  ASSERT_TRUE(waitUntil([&] { return !p->isBusy(); }, 60000));
  EXPECT_EQ(resumedSpy.count(), 1);
  for (int i = 0; i < kConditions; ++i) EXPECT_EQ(p->conditionStatus(i), ConditionStatus::Done) << i;
  EXPECT_EQ(hdrFiles(path("paused")), kConditions);
  EXPECT_EQ(QFileInfo(w.document()->dir()), QFileInfo(path("paused")));
}

TEST_F(CapturePanelTest, CancelLeavesAResumableSessionThatResumeCaptureCompletes) {
  MainWindow w(options);
  w.show();
  CapturePanel* p = w.capturePanel();
  setUpCapture(p, "cancelled", 1.0);
  ASSERT_TRUE(p->startCapture());
  ASSERT_TRUE(waitUntil([&] { return countStatus(p, ConditionStatus::Done) >= 2 || !p->isBusy(); }, 60000));
  ASSERT_TRUE(p->isBusy()) << "finished before it could be cancelled";
  EXPECT_TRUE(button(p, "cancelButton")->isEnabled());
  p->cancelCapture();
  ASSERT_TRUE(waitUntil([&] { return !p->isBusy(); }, 60000));
  EXPECT_LT(countStatus(p, ConditionStatus::Done), kConditions);
  // the session is open and offered for resuming
  ASSERT_TRUE(w.document()->isOpen());
  EXPECT_EQ(QFileInfo(w.document()->dir()), QFileInfo(path("cancelled")));
  EXPECT_TRUE(md::capture::captureIncomplete(*w.document()->session()));
  EXPECT_EQ(QFileInfo(p->resumableDir()), QFileInfo(path("cancelled")));
  QPushButton* resume = button(p, "resumeCaptureButton");
  EXPECT_TRUE(resume->isEnabled());
  EXPECT_LT(hdrFiles(path("cancelled")), kConditions);

  // opening it again offers it too
  w.document()->close();
  EXPECT_EQ(p->resumableDir(), QString());
  ASSERT_TRUE(w.openSession(path("cancelled"), true));
  EXPECT_EQ(QFileInfo(p->resumableDir()), QFileInfo(path("cancelled")));
  EXPECT_TRUE(resume->isEnabled());

  p->setTimeScale(0.0);
  QTest::mouseClick(resume, Qt::LeftButton);
  EXPECT_TRUE(p->isBusy());
  ASSERT_TRUE(waitUntil([&] { return !p->isBusy(); }, 120000));
  EXPECT_TRUE(p->runner()->isResume());
  for (int i = 0; i < kConditions; ++i) EXPECT_EQ(p->conditionStatus(i), ConditionStatus::Done) << i << " " << p->lastMessage().toStdString();
  EXPECT_EQ(hdrFiles(path("cancelled")), kConditions);
  ASSERT_TRUE(w.document()->isOpen());
  EXPECT_FALSE(md::capture::captureIncomplete(*w.document()->session()));
  EXPECT_EQ(p->resumableDir(), QString());
  EXPECT_FALSE(resume->isEnabled());
}

// Closing the window while a capture runs cancels it without waiting; the thread ends by itself
// and the session stays resumable.
TEST_F(CapturePanelTest, ClosingTheWindowDuringACaptureLeavesItResumable) {
  {
    MainWindow w(options);
    w.show();
    CapturePanel* p = w.capturePanel();
    setUpCapture(p, "closed", 1.0);
    ASSERT_TRUE(p->startCapture());
    ASSERT_TRUE(waitUntil([&] { return p->currentCondition() >= 1 || !p->isBusy(); }, 60000));
    ASSERT_TRUE(p->isBusy());
  }
  // the capture thread notices the cancellation at the next frame and leaves a valid journal
  ASSERT_TRUE(waitUntil(
      [&] {
        try {
          const md::Session s = md::Session::open(path("closed").toStdString(), md::Session::Mode::ReadOnly);
          return s.journal().hdrDone().size() >= 1;
        } catch (const std::exception&) {
          return false;
        }
      },
      20000));
  waitUntil([] { return false; }, 1500);
  const md::Session s = md::Session::open(path("closed").toStdString(), md::Session::Mode::ReadOnly);
  EXPECT_TRUE(md::capture::captureIncomplete(s));
}

TEST_F(CapturePanelTest, LiveViewStreamsFromTheDevicePanelsCameraAndLetsGoForACapture) {
  MainWindow w(options);
  w.show();
  CapturePanel* p = w.capturePanel();
  DevicePanel* d = w.devicePanel();
  p->setRigFile(rig_file);
  d->activate();
  auto* live = p->findChild<md::widgets::LiveView*>();
  ASSERT_NE(live, nullptr);
  ASSERT_TRUE(waitUntil([&] { return d->isLoaded() && live->camera() != nullptr && live->camera()->isOpen(); }, 30000))
      << "the Device panel's camera did not reach the live view";
  // The camera lives in the devices thread; the live view drives it through that thread.
  EXPECT_NE(live->camera()->thread(), QThread::currentThread());
  live->startStream();
  ASSERT_TRUE(waitUntil([&] { return live->displayedFrameCount() >= 3; }, 20000))
      << "no frames streamed; received " << live->receivedFrameCount() << ", status: "
      << live->findChild<QLabel*>(QStringLiteral("liveStatus"))->text().toStdString();
  live->stopStream();
  ASSERT_TRUE(waitUntil([&] { return !live->camera()->isStreaming(); }, 10000));
  // A capture takes the devices: the live view lets the camera go first, shows the capture's
  // frames, and gets the camera back afterwards.
  setUpCapture(p, "live-S", 0.0);
  ASSERT_TRUE(p->startCapture()) << p->lastMessage().toStdString();
  ASSERT_TRUE(waitUntil([&] { return !p->isBusy(); }, 120000)) << "the capture did not finish";
  EXPECT_EQ(countStatus(p, ConditionStatus::Done), kConditions);
  ASSERT_TRUE(waitUntil([&] { return live->camera() != nullptr; }, 30000)) << "the camera did not come back";
}

TEST_F(CapturePanelTest, DevicePanelShowsStatesAndDrivesTheDome) {
  MainWindow w(options);
  w.show();
  CapturePanel* p = w.capturePanel();
  DevicePanel* d = w.devicePanel();
  p->setRigFile(rig_file);
  EXPECT_EQ(d->rigFile(), rig_file);
  d->activate();
  auto allIdle = [&] {
    return d->isLoaded() && d->hasDevice(DeviceKind::Camera) && d->hasDevice(DeviceKind::LightDome) && d->hasDevice(DeviceKind::Stage) &&
           d->state(DeviceKind::Camera) == DeviceState::Idle && d->state(DeviceKind::LightDome) == DeviceState::Idle &&
           d->state(DeviceKind::Stage) == DeviceState::Idle;
  };
  ASSERT_TRUE(waitUntil(allIdle, 30000)) << "the devices did not come up idle";
  auto* allOn = d->findChild<QPushButton*>(QStringLiteral("allOnButton"));
  ASSERT_NE(allOn, nullptr);
  EXPECT_TRUE(allOn->isEnabled());
  QTest::mouseClick(allOn, Qt::LeftButton);
  auto levelsAre = [&](int level) {
    const auto l = d->domeLevels();
    if (l.size() != md::dev::kDomeLedCount) return false;
    for (quint16 v : l)
      if (v != level) return false;
    return true;
  };
  ASSERT_TRUE(waitUntil([&] { return levelsAre(4095); }, 10000)) << "All on did not reach the dome";
  EXPECT_EQ(w.domeView()->litCount(), md::dev::kDomeLedCount);
  d->allOff();
  ASSERT_TRUE(waitUntil([&] { return levelsAre(0); }, 10000));
  d->showLed(7);
  ASSERT_TRUE(waitUntil([&] { return d->domeLevels().size() == md::dev::kDomeLedCount && d->domeLevels()[7] == 4095; }, 10000));
  int lit = 0;
  for (quint16 v : d->domeLevels()) lit += v > 0;
  EXPECT_EQ(lit, 1);

  // a click on an LED in the Dome view lights it alone
  QDockWidget* dome = w.dock(QStringLiteral("domeDock"));
  dome->show();
  dome->raise();
  ASSERT_TRUE(waitUntil([&] { return w.domeView()->framesRendered() > 0; }, 10000));
  int target = -1;
  QPoint pos;
  for (int i = 200; i < md::dev::kDomeLedCount && target < 0; ++i) {
    pos = d->ledPosition(i);
    if (w.domeView()->rect().adjusted(5, 5, -5, -5).contains(pos) && d->ledAt(pos) == i) target = i;
  }
  ASSERT_GE(target, 0) << "no LED found on screen";
  QTest::mouseClick(w.domeView(), Qt::LeftButton, {}, pos);
  ASSERT_TRUE(waitUntil([&] { return d->domeLevels().size() == md::dev::kDomeLedCount && d->domeLevels()[target] == 4095; }, 10000))
      << "the click on LED " << target << " did not light it";
  EXPECT_EQ(d->domeLevels()[7], 0);

  // a capture takes the devices and gives them back
  setUpCapture(p, "devices", 0.0);
  ASSERT_TRUE(p->startCapture());
  ASSERT_TRUE(waitUntil([&] { return d->isReleased(); }, 1000));
  ASSERT_TRUE(waitUntil([&] { return !p->isBusy(); }, 120000));
  for (int i = 0; i < kConditions; ++i) EXPECT_EQ(p->conditionStatus(i), ConditionStatus::Done) << i;
  EXPECT_FALSE(d->isReleased());
  ASSERT_TRUE(waitUntil(allIdle, 30000)) << "the devices were not reopened after the capture";
}

}  // namespace
