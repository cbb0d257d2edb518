// The simulated stage's X and Y axes: timing, limits, the seeded positioning error (recorded as
// truth), a stage without XY; and the camera rendering the window of an object larger than the field
// at the stage's true XY (x right, y up in the image).
#include <gtest/gtest.h>

#include <QElapsedTimer>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "devices/sim/sim_camera.hpp"
#include "devices/sim/sim_stage.hpp"
#include "devices_api/device_test_util.hpp"

using namespace md::dev;

namespace {
PhysicsSceneOptions objectScene() {
  PhysicsSceneOptions o;
  o.preset = "coin";
  o.size = 32;
  o.seed = 5;
  o.noise = false;
  o.pixel_pitch_um = 10.0;
  o.object_px = 96;
  o.cache_budget_mb = 16;
  return o;
}
}  // namespace

TEST(SimStageXY, MovesXAndYAtTheirSpeedWithARepeatableSeededError) {
  auto world = std::make_shared<SimWorld>(objectScene());
  SimStageOptions o;
  o.xy_speed_um_s = 20000;
  o.xy_error_um = 2.0;
  SimStage stage("stage", world, o);
  EXPECT_EQ(stage.axes(), (QList<Axis>{Axis::X, Axis::Y, Axis::Z}));
  openSync(stage);
  EXPECT_DOUBLE_EQ(stage.limits(Axis::X).min_um, -12500.0);
  EXPECT_DOUBLE_EQ(stage.limits(Axis::Y).max_um, 12500.0);
  QElapsedTimer t;
  t.start();
  // Reported: the target, as an open-loop stage does; true: the target plus the seeded error.
  EXPECT_DOUBLE_EQ(moveAbsoluteSync(stage, Axis::X, 2000.0), 2000.0);
  EXPECT_GE(t.elapsed(), 100);  // 2 mm at 20 mm/s
  EXPECT_DOUBLE_EQ(moveAbsoluteSync(stage, Axis::Y, -1000.0), -1000.0);
  const auto [x, y] = world->xy_um();
  EXPECT_DOUBLE_EQ(x - 2000.0, stage.lastXYError(Axis::X));
  EXPECT_DOUBLE_EQ(y + 1000.0, stage.lastXYError(Axis::Y));
  EXPECT_NEAR(stage.lastXYError(Axis::X), stage.positioningError(Axis::X, 2000.0), 1e-9);
  EXPECT_NE(stage.lastXYError(Axis::X), 0.0);
  EXPECT_LT(std::abs(stage.lastXYError(Axis::X)), 10.0);
  // The same target again (after going elsewhere): the same true position.
  moveAbsoluteSync(stage, Axis::X, 0.0);
  moveAbsoluteSync(stage, Axis::X, 2000.0);
  EXPECT_DOUBLE_EQ(world->xy_um().first, x);
  // The error's spread over many targets is the option's RMS (per axis), and X and Y differ.
  double sx = 0, sy = 0, sxy = 0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const double ex = stage.positioningError(Axis::X, 100.0 * k), ey = stage.positioningError(Axis::Y, 100.0 * k);
    sx += ex * ex;
    sy += ey * ey;
    sxy += ex * ey;
  }
  EXPECT_NEAR(std::sqrt(sx / n), 2.0, 0.1);
  EXPECT_NEAR(std::sqrt(sy / n), 2.0, 0.1);
  EXPECT_LT(std::abs(sxy / n), 0.3);
  EXPECT_EQ(stage.positioningError(Axis::Z, 100.0), 0.0);
  // Limits, and home (every axis to 0).
  EXPECT_THROW(moveAbsoluteSync(stage, Axis::Y, 13000.0), DeviceFailure);
  homeSync(stage);
  EXPECT_DOUBLE_EQ(stage.position_um(Axis::X), 0.0);
  EXPECT_NEAR(world->xy_um().first, stage.positioningError(Axis::X, 0.0), 1e-12);
}

TEST(SimStageXY, AStageWithoutXYRefusesXYMovesAndOneThatFallsSilentNeverAnswers) {
  auto world = std::make_shared<SimWorld>(objectScene());
  SimStageOptions o;
  o.xy = false;
  SimStage z_only("stage", world, o);
  EXPECT_EQ(z_only.axes(), QList<Axis>{Axis::Z});
  openSync(z_only);
  try {
    moveAbsoluteSync(z_only, Axis::X, 10.0);
    FAIL() << "a Z stage moved in X";
  } catch (const DeviceFailure& e) {
    EXPECT_EQ(e.error().kind, DeviceError::Kind::NotSupported);
    EXPECT_TRUE(e.error().reason.contains("no x axis")) << e.error().reason.toStdString();
  }
  SimStageOptions s;
  s.silent_after_moves = 1;
  SimStage silent("stage2", world, s);
  openSync(silent);
  moveAbsoluteSync(silent, Axis::X, 10.0);
  QElapsedTimer t;
  t.start();
  EXPECT_THROW(moveAbsoluteSync(silent, Axis::X, 20.0, 300), DeviceFailure);
  EXPECT_GE(t.elapsed(), 290);  // no answer: the helper's timeout
}

TEST(SimCameraXY, RendersTheObjectsWindowAtTheStagesTrueXY) {
  if (!PhysicsScene::available()) GTEST_SKIP() << "built without core/sim";
  PhysicsSceneOptions so = objectScene();
  so.preset = "printout";  // diffuse: the comparison is not ruled by a few glints
  auto world = std::make_shared<SimWorld>(so);
  world->setTimeScale(0.0);
  SimStageOptions o;
  o.xy_error_um = 0.0;
  SimStage stage("stage", world, o);
  openSync(stage);
  const std::vector<float> levels(size_t(world->scene().ledCount()), 0.3f);
  auto radianceAt = [&](double x_um, double y_um) {
    moveAbsoluteSync(stage, Axis::X, x_um);
    moveAbsoluteSync(stage, Axis::Y, y_um);
    const auto [xt, yt] = world->xy_um();
    // The window is where the stage truly is: the target plus its error, at the pitch.
    const cv::Point2d origin = world->scene().options().origin_px;
    EXPECT_NEAR(origin.x, windowOrigin(so, xt, yt).x, 1e-9);
    EXPECT_NEAR(origin.x, (xt / so.pixel_pitch_um) + 32.0, 1e-9);  // (96 - 32) / 2 = 32 at the object's centre
    EXPECT_EQ(xt, x_um);  // no positioning error here (whole-pixel shifts)
    EXPECT_NEAR(origin.y, (-yt / so.pixel_pitch_um) + 32.0, 1e-9);
    return std::make_pair(world->scene().radiance(levels, 0.0, 0.0), cv::Point2d(xt, yt));
  };
  const auto [a, pa] = radianceAt(0.0, 0.0);
  const auto [b, pb] = radianceAt(100.0, 0.0);   // 10 px right: the content moves 10 px left
  const auto [c, pc] = radianceAt(0.0, 100.0);   // 10 px up: the content moves 10 px down
  EXPECT_GE(world->windowsBuilt(), 3);
  // Compare at the true shift (sub-pixel, from the stage's errors), away from the border.
  auto agreement = [](const cv::Mat& ref, const cv::Mat& moved, cv::Point2d shift_px) {
    cv::Mat warped;
    const cv::Matx23d M(1, 0, shift_px.x, 0, 1, shift_px.y);  // moved(p) = ref(p + shift)
    cv::warpAffine(ref, warped, M, ref.size(), cv::INTER_CUBIC | cv::WARP_INVERSE_MAP);
    const cv::Rect inner(12, 12, ref.cols - 24, ref.rows - 24);
    cv::Mat d;
    cv::absdiff(warped(inner), moved(inner), d);
    return cv::mean(d)[1] / cv::mean(moved(inner))[1];
  };
  const double p = so.pixel_pitch_um;
  const double errB = agreement(a, b, {(pb.x - pa.x) / p, -(pb.y - pa.y) / p});
  const double errC = agreement(a, c, {(pc.x - pa.x) / p, -(pc.y - pa.y) / p});
  // Whole-pixel shifts (no stage error here): the windows agree to 0.03 % (measured).
  EXPECT_LT(errB, 0.005) << "x right";
  EXPECT_LT(errC, 0.005) << "y up";
  // The content moving the other way (x left) does not agree.
  const double wrong = agreement(a, b, {-(pb.x - pa.x) / p, 0.0});
  EXPECT_GT(wrong, 0.1);

  // With a positioning error the window follows the true position, not the target.
  auto world2 = std::make_shared<SimWorld>(so);
  world2->setTimeScale(0.0);
  SimStageOptions o2;
  o2.xy_error_um = 3.0;
  SimStage stage2("stage", world2, o2);
  openSync(stage2);
  moveAbsoluteSync(stage2, Axis::X, 100.0);
  moveAbsoluteSync(stage2, Axis::Y, 50.0);
  const auto [xt, yt] = world2->xy_um();
  EXPECT_NEAR(xt, 100.0 + stage2.positioningError(Axis::X, 100.0), 1e-9);
  EXPECT_NEAR(yt, 50.0 + stage2.positioningError(Axis::Y, 50.0), 1e-9);
  const cv::Point2d origin = world2->scene().options().origin_px;
  EXPECT_NEAR(origin.x, xt / so.pixel_pitch_um + 32.0, 1e-9);
  EXPECT_NEAR(origin.y, -yt / so.pixel_pitch_um + 32.0, 1e-9);
  EXPECT_GT(std::abs(origin.x - 42.0) + std::abs(origin.y - 27.0), 0.02);
}
