// Hardware in the loop: a short plan (dark, all-on, 10 point lights) captured through the real
// drivers: Aravis against arv-fake-gv-camera-0.8, the dome firmware in simavr behind a pty, and the
// Zaber emulator. The result is a valid session. Skips where an emulator is missing.
#include <gtest/gtest.h>

#include <QTemporaryDir>

#include "camera/fake_gv_camera.hpp"
#include "capture/capture_test_util.hpp"
#include "devices/capture/capture_engine.hpp"
#include "devices/capture/capture_setup.hpp"
#include "devices/stage/zaber_emulator.hpp"
#include "devices_api/device_test_util.hpp"
#include "dome/bridge_process.hpp"

using namespace md;
namespace fs = std::filesystem;

TEST(CaptureHardwareInTheLoop, ShortPlanThroughTheRealDriversGivesAValidSession) {
  md::dev::test::app();
  if (md::dev::test::fakeCameraBinary().empty()) GTEST_SKIP() << "arv-fake-gv-camera-0.8 is not installed (aravis-tools)";
  const QString missing = md::test::domeEmulatorMissing();
  if (!missing.isEmpty()) GTEST_SKIP() << missing.toStdString();
  QTemporaryDir tmp;
  md::dev::test::FakeGvCamera cam(md::dev::test::uniqueSerial("MDc"));
  ASSERT_TRUE(cam.running()) << "the fake camera did not come up";
  md::test::BridgeProcess bridge(md::test::domeFirmwareElf(), tmp.filePath("dome-tty"));
  QString why;
  ASSERT_TRUE(bridge.start(&why)) << why.toStdString();
  ASSERT_TRUE(bridge.waitForLatches(1, 5000));
  md::dev::ZaberEmulatorOptions zo;
  zo.start_homed = true;
  md::dev::ZaberEmulator zaber(zo);

  const fs::path d = md::test::freshDir("hil");
  const Json rig = {{"format", "microdome-rig"}, {"version", 1}, {"name", "hil"},
                    {"devices",
                     {{{"name", "camera"}, {"kind", "camera"}, {"driver", "aravis"},
                       {"settings", {{"device_id", cam.id()}, {"width", 64}, {"height", 48}, {"pixel_format", "Mono8"}}}},
                      {{"name", "dome"}, {"kind", "dome"}, {"driver", "serial"}, {"settings", {{"port", bridge.pty().toStdString()}}}},
                      {{"name", "stage"}, {"kind", "stage"}, {"driver", "zaber"}, {"settings", {{"port", zaber.portPath()}}}}}}};
  writeJsonFile(d / "rig.json", rig);
  // Dark, all-on, 10 point lights, a closing all-on; exposures the fake camera takes.
  CapturePlan plan;
  plan.default_exposures_us = {1000, 4000};
  plan.conditions.push_back({kDarkConditionId, ConditionKind::Dark});
  plan.conditions.push_back({"ALLON_000", ConditionKind::AllOn});
  for (int k = 0; k < 10; ++k) {
    LightCondition c;
    c.id = pointConditionId(k * 37);
    c.kind = ConditionKind::Point;
    c.led = k * 37;
    plan.conditions.push_back(c);
  }
  plan.conditions.push_back({"ALLON_001", ConditionKind::AllOn});
  writeJsonFile(d / "plan.json", plan.toJson());

  capture::CaptureRequest req;
  req.rig_file = d / "rig.json";
  req.out = d / "S";
  req.plan = (d / "plan.json").string();
  capture::PreparedCapture pc = capture::prepareCapture(req);
  capture::EngineOptions eo;
  eo.exposure.enabled = false;  // the fake camera's picture does not depend on the light
  eo.z_um = 100.0;
  eo.faults.fault_wait_s = 10.0;  // a fault here fails the test rather than waiting
  capture::CaptureEngine engine(pc.devices, *pc.session, eo);
  const size_t latchesBefore = bridge.latches().size();
  const capture::CaptureReport r = engine.run();
  capture::closeRig(pc.devices);
  EXPECT_EQ(r.conditions_captured, 13);
  EXPECT_EQ(r.frames_written, 26);
  EXPECT_GE(bridge.latches().size(), latchesBefore + 12);  // every condition's levels reached the LEDs
  EXPECT_NEAR(zaber.position_um(), 100.0, 0.1);
  const Session s = Session::open(d / "S", Session::Mode::ReadOnly);
  EXPECT_TRUE(s.check().empty());
  for (const auto& c : s.plan().conditions) EXPECT_TRUE(s.hasHdr(c.id)) << c.id;
  EXPECT_EQ(s.rig().camera.width, 64);
  EXPECT_EQ(s.devices()["camera"]["driver"], "aravis");
  EXPECT_EQ(s.readFrame("L037", 1000).size(), cv::Size(64, 48));
}
