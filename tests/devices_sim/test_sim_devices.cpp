// The simulated dome, stage and camera: latencies, state, and (when core/sim is built) that the
// camera renders what the dome shows, with the exposure, gain and the stage's defocus.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "devices/sim/sim_camera.hpp"
#include "devices/sim/sim_dome.hpp"
#include "devices/sim/sim_stage.hpp"
#include "devices_api/device_test_util.hpp"

using namespace md::dev;

namespace {
PhysicsSceneOptions smallScene() {
  PhysicsSceneOptions o;
  o.preset = "coin";
  o.size = 32;
  o.seed = 3;
  o.noise = false;
  o.cache_budget_mb = 64;
  return o;
}
double meanOf(const Frame& f) { return cv::mean(f.data)[0] + cv::mean(f.data)[1] + cv::mean(f.data)[2]; }
double sharpness(const Frame& f) {
  cv::Mat g = f.toLinearGray(), lap;
  cv::Laplacian(g, lap, CV_32F);
  cv::Scalar m, s;
  cv::meanStdDev(lap, m, s);
  return s[0] * s[0];
}
}  // namespace

TEST(SimDome, ConfirmsPatternsAfterTheSerialLatency) {
  auto world = std::make_shared<SimWorld>(smallScene());
  SimDome dome("dome", world);
  openSync(dome);
  LedLevels l(kDomeLedCount, 0);
  l[137] = 4095;
  l[3] = 2048;
  QElapsedTimer t;
  t.start();
  setLevelsSync(dome, l);
  EXPECT_GE(t.elapsed(), static_cast<qint64>(dome.patternLatency_s() * 1000.0) - 1);  // ~65 ms at 115200 baud
  EXPECT_EQ(dome.levels(), l);
  const auto wl = world->levels();
  EXPECT_FLOAT_EQ(wl[137], 1.0f);
  EXPECT_NEAR(wl[3], 2048.0f / 4095.0f, 1e-6);
  setLedSync(dome, 3, 0);
  EXPECT_EQ(dome.levels()[3], 0);
  EXPECT_EQ(dome.levels()[137], 4095);
  allOffSync(dome);
  EXPECT_EQ(world->levels()[137], 0.0f);
}

TEST(SimDome, RefusesBadPatternsWithReasons) {
  auto world = std::make_shared<SimWorld>(smallScene());
  SimDome dome("dome", world);
  openSync(dome);
  try {
    setLevelsSync(dome, LedLevels(10, 0));
    FAIL();
  } catch (const DeviceFailure& e) {
    EXPECT_EQ(e.error().kind, DeviceError::Kind::InvalidArgument);
    EXPECT_TRUE(e.error().reason.contains("374"));
  }
  EXPECT_THROW(setLedSync(dome, 374, 1), DeviceFailure);
  EXPECT_THROW(setLedSync(dome, 5, 4096), DeviceFailure);

  QVector<float> bad(kDomeLedCount, 0.5f);
  bad[9] = std::nanf("");
  std::vector<DeviceError> errs;
  QObject ctx;
  QObject::connect(&dome, &Device::error, &ctx, [&](const DeviceError& e) { errs.push_back(e); });
  dome.setLevelsNormalised(bad);
  ASSERT_TRUE(waitUntil([&] { return !errs.empty(); }, 1000));
  EXPECT_TRUE(errs[0].reason.contains("LED 9"));
}

TEST(SimStage, MovesAtItsSpeedAndSharesZ) {
  auto world = std::make_shared<SimWorld>(smallScene());
  SimStageOptions o;
  o.speed_um_s = 2000;
  SimStage stage("stage", world, o);
  openSync(stage);
  QElapsedTimer t;
  t.start();
  stage.moveAbsolute(Axis::Z, 1000.0);
  md::dev::test::spin(250);
  const double mid = world->z_um();
  const double midS = t.elapsed() / 1000.0;
  // Under way, and never ahead of its speed, however long the loaded machine took to come back
  // (10 ms of slack: the timer counts whole milliseconds and the stage steps on its own clock).
  EXPECT_GT(mid, 0.0);
  EXPECT_LE(mid, o.speed_um_s * (midS + 0.010));
  ASSERT_TRUE(waitUntil([&] { return stage.state() == DeviceState::Idle; }, 3000));
  EXPECT_GE(t.elapsed(), 500);
  EXPECT_DOUBLE_EQ(world->z_um(), 1000.0);
  EXPECT_DOUBLE_EQ(readPositionSync(stage, Axis::Z), 1000.0);
  EXPECT_THROW(moveAbsoluteSync(stage, Axis::Z, 5000.0), DeviceFailure);  // outside the travel
  homeSync(stage);
  EXPECT_DOUBLE_EQ(world->z_um(), 0.0);
}

TEST(SimCamera, RendersWhatTheDomeShowsWithExposureGainAndTiming) {
  if (!PhysicsScene::available()) GTEST_SKIP() << "built without core/sim";
  PhysicsSceneOptions so = smallScene();
  so.preset = "printout";  // diffuse: no highlight saturates
  auto world = std::make_shared<SimWorld>(so);
  SimDome dome("dome", world);
  SimCameraOptions co;
  co.exposure_us = 2000;
  co.readout_us = 5000;
  SimCamera cam("camera", world, co);
  openSync(dome);
  openSync(cam, 20000);
  EXPECT_EQ(cam.propertyValue(Camera::kWidth).toLongLong(), 32);

  const Frame dark = grabSync(cam);
  ASSERT_EQ(dark.format, PixelFormat::RGB12);
  ASSERT_EQ(dark.data.type(), CV_16UC3);
  const double black = 3 * 32.0;
  EXPECT_NEAR(meanOf(dark), black, 3.0);  // LEDs off: the black level

  // A few LEDs at half level: bright, but no pixel saturates (ratios below stay linear).
  LedLevels some(kDomeLedCount, 0);
  for (int i : {10, 100, 200, 300}) some[i] = 1024;
  setLevelsSync(dome, some);
  QElapsedTimer t;
  t.start();
  const Frame lit = grabSync(cam);
  EXPECT_GE(t.elapsed(), 7 - 1);  // exposure + readout of wall time
  const double s1 = meanOf(lit) - black;
  EXPECT_GT(s1, 30.0);
  double lo, hi;
  cv::minMaxLoc(lit.data.reshape(1), &lo, &hi);
  ASSERT_LT(hi, 2000.0) << "the test pattern saturates; the ratios below would not be linear";

  setPropertySync(cam, Camera::kExposure, 4000.0);
  const double s2 = meanOf(grabSync(cam)) - black;
  EXPECT_NEAR(s2 / s1, 2.0, 0.1);  // linear in exposure (no pixel saturated at these levels)
  setPropertySync(cam, Camera::kExposure, 2000.0);
  setPropertySync(cam, Camera::kGain, 6.0206);
  const double s3 = meanOf(grabSync(cam)) - black;
  EXPECT_NEAR(s3 / s1, 2.0, 0.1);
}

TEST(SimCamera, StageZDefocusesTheImage) {
  if (!PhysicsScene::available()) GTEST_SKIP() << "built without core/sim";
  PhysicsSceneOptions so = smallScene();
  so.depth_of_field_um = 5.0;
  so.sigma_px_per_um = 0.2;
  auto world = std::make_shared<SimWorld>(so);
  SimDome dome("dome", world);
  SimStage stage("stage", world);
  SimCamera cam("camera", world);
  openSync(dome);
  openSync(stage);
  openSync(cam, 20000);
  LedLevels l(kDomeLedCount, 0);
  for (int i = 0; i < kDomeLedCount; i += 7) l[i] = 4095;
  setLevelsSync(dome, l);
  const double focused = sharpness(grabSync(cam));
  moveAbsoluteSync(stage, Axis::Z, 60.0);
  const double blurred = sharpness(grabSync(cam));
  EXPECT_LT(blurred, 0.5 * focused) << "focused " << focused << " blurred " << blurred;
}

TEST(SimCamera, StreamsAtTheFrameRateWithSoftwareTrigger) {
  if (!PhysicsScene::available()) GTEST_SKIP() << "built without core/sim";
  auto world = std::make_shared<SimWorld>(smallScene());
  SimCameraOptions co;
  co.frame_rate_hz = 20;
  SimCamera cam("camera", world, co);
  md::dev::test::Recorder rec(cam);
  openSync(cam, 20000);
  StreamOptions so;
  so.max_frames = 5;
  QElapsedTimer t;
  t.start();
  cam.startStream(so);
  ASSERT_TRUE(waitUntil([&] { return rec.stream_stopped > 0; }, 5000));
  EXPECT_EQ(rec.frames.size(), 5u);
  EXPECT_GE(t.elapsed(), 4 * 50 - 5);  // 20 Hz
  for (size_t i = 1; i < rec.frames.size(); ++i) EXPECT_EQ(rec.frames[i].frame_id, rec.frames[i - 1].frame_id + 1);

  setPropertySync(cam, Camera::kTriggerMode, QString("software"));
  rec.frames.clear();
  cam.startStream({});
  md::dev::test::spin(200);
  EXPECT_TRUE(rec.frames.empty());
  cam.trigger();
  cam.trigger();
  ASSERT_TRUE(waitUntil([&] { return rec.frames.size() >= 2; }, 3000));
  cam.stopStream();
  ASSERT_TRUE(waitUntil([&] { return rec.stream_stopped > 1; }, 3000));
  EXPECT_EQ(rec.frames.size(), 2u);
}
