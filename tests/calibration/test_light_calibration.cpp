// Light positions from a chrome ball (core/calibration/chrome_ball, light_calibration): the circle
// fit and the highlight on analytic images of our own (known centre, radius and direction), the bad
// inputs, and the whole calibration on the simulated perturbed rig against its truth, with the
// nominal rig's error beside it; the lights section written and applied; `calibrate lights` exit codes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "core/calibration/calibration_file.hpp"
#include "core/calibration/chrome_ball.hpp"
#include "core/calibration/light_calibration.hpp"
#include "core/session/session.hpp"
#include "core/sim/simulate.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"

namespace fs = std::filesystem;
using namespace md;
using namespace md::calibration;

namespace {
constexpr double kPi = 3.14159265358979323846;

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) : path(fs::temp_directory_path() / ("md-lights-" + name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

// An all-on image of a ball: stage `stage`, the ball's outer ring `ring`, an inner disk of
// highlights (0.7 R) `inner` (<= 0: none), area-sampled 8x8 and blurred by sigma 1.2 px.
// A shadow crescent: outside the ball but within R of (cx + shx, cy + shy), the stage is `shadow` (the
// stage under a ball on a tilted stage, seen beside its silhouette).
cv::Mat ballImage(int n, double cx, double cy, double R, double stage, double ring, double inner, double cx2 = -1, double cy2 = -1,
                  double shx = 0, double shy = 0, double shadow = -1) {
  cv::Mat m(n, n, CV_32F);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      double acc = 0;
      for (int sy = 0; sy < 8; ++sy)
        for (int sx = 0; sx < 8; ++sx) {
          const double x = c + (sx + 0.5) / 8 - 0.5, y = r + (sy + 0.5) / 8 - 0.5;
          auto level = [&](double bx, double by) {
            const double d = std::hypot(x - bx, y - by);
            return d < 0.7 * R && inner > 0 ? inner : d < R ? ring : -1.0;
          };
          double v = level(cx, cy);
          if (v < 0 && cx2 >= 0) v = level(cx2, cy2);
          if (v < 0 && shadow >= 0 && std::hypot(x - cx - shx, y - cy - shy) < R) v = shadow;
          acc += v < 0 ? stage : v;
        }
      m.at<float>(r, c) = float(acc / 64);
    }
  cv::GaussianBlur(m, m, cv::Size(0, 0), 1.2);
  cv::Mat rgb;
  cv::merge(std::vector<cv::Mat>{m, m, m}, rgb);
  return rgb;
}

// A point-light image: the ball at level `bg` on a stage of 2 bg, a Gaussian highlight (sigma 1.3 px,
// peak `peak`) where the mirror reflection of the view meets direction `l`.
cv::Mat highlightImage(int n, const BallFit& b, const Eigen::Vector3d& l, double peak, double bg, cv::Point2d* at = nullptr) {
  const Eigen::Vector3d nrm = (l.normalized() + Eigen::Vector3d::UnitZ()).normalized();
  const double hx = b.cx_px + b.radius_px * nrm.x(), hy = b.cy_px - b.radius_px * nrm.y();
  if (at) *at = {hx, hy};
  cv::Mat m(n, n, CV_32F);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double d2 = (c - hx) * (c - hx) + (r - hy) * (r - hy);
      m.at<float>(r, c) = float((std::hypot(c - b.cx_px, r - b.cy_px) < b.radius_px ? bg : 2 * bg) + peak * std::exp(-d2 / (2 * 1.3 * 1.3)));
    }
  return m;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.normalized().cross(b.normalized()).norm(), a.normalized().dot(b.normalized())) * 180 / kPi;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

fs::path simulateBall(const fs::path& dir, unsigned long long seed, double tilt_deg, int lights, bool shortExposure = true) {
  sim::SimOptions o;
  o.plan.sh_patterns = false;
  o.plan.all_on_every = 0;
  // Without the short exposure, one long one: the highlights clip and there is no HDR to recover them.
  o.plan.exposures_us = shortExposure ? std::vector<double>{20, 250, 2000, 16000} : std::vector<double>{16000};
  o.point_lights = lights;
  o.rig_perturbation.seed = 7;
  o.rig_perturbation.stage_tilt_deg = tilt_deg;
  sim::simulateSession(dir, "chrome-ball", 128, seed, o);
  return dir;
}
}  // namespace

// The outline is the edge points' inner envelope (a 10 % quantile fit), so on clean edges its
// radius reads up to a quarter pixel small; the light calibration takes the radius from the
// highlights (radius_source "highlights").
TEST(ChromeBall, CircleFitOnAnalyticBalls) {
  // The sim's look: a dark ring around a bright disk of highlights, on a brighter stage.
  {
    const BallFit f = detectChromeBall(ballImage(160, 81.3, 77.6, 50.2, 1.0, 0.6, 4.0), "synthetic");
    EXPECT_NEAR(f.cx_px, 81.3, 0.08);
    EXPECT_NEAR(f.cy_px, 77.6, 0.08);
    EXPECT_NEAR(f.radius_px, 50.2, 0.25);
    EXPECT_LT(f.rms_px, 0.25);
  }
  // A ball brighter than the stage everywhere (no separate highlight disk).
  {
    const BallFit f = detectChromeBall(ballImage(160, 76.8, 83.1, 45.5, 0.2, 2.0, 0), "synthetic");
    EXPECT_NEAR(f.cx_px, 76.8, 0.08);
    EXPECT_NEAR(f.cy_px, 83.1, 0.08);
    EXPECT_NEAR(f.radius_px, 45.5, 0.25);
  }
}

TEST(ChromeBall, HighlightDirectionOnAnalyticImages) {
  BallFit b;
  b.cx_px = 80.4;
  b.cy_px = 78.9;
  b.radius_px = 60;
  double worst = 0;
  for (double th : {5.0, 30.0, 55.0, 80.0})
    for (double ph : {10.0, 100.0, 200.0, 290.0}) {
      const Eigen::Vector3d l(std::sin(th * kPi / 180) * std::cos(ph * kPi / 180), std::sin(th * kPi / 180) * std::sin(ph * kPi / 180),
                              std::cos(th * kPi / 180));
      cv::Point2d at;
      cv::Mat img = highlightImage(160, b, l, 1000, 5, &at);
      // A faint diffraction spike (2 % of the peak) through the highlight and a hot pixel on the ball.
      for (int c = 0; c < 160; ++c) img.at<float>(int(std::lround(at.y)), c) += 20.f * float(std::exp(-std::abs(c - at.x) / 15));
      img.at<float>(int(b.cy_px) + 20, int(b.cx_px) - 25) = 5000;
      const Highlight h = locateHighlight(img, b, "synthetic", "1");
      worst = std::max(worst, angleDeg(h.direction, l));
    }
  EXPECT_LT(worst, 0.1) << "worst direction error over 16 directions";
}

TEST(ChromeBall, BadInputIsNamed) {
  const std::string two = errorOf([] { detectChromeBall(ballImage(200, 55, 60, 35, 1.0, 0.6, 4.0, 145, 140), "two.exr"); });
  EXPECT_NE(two.find("two.exr"), std::string::npos) << two;
  EXPECT_NE(two.find("two balls"), std::string::npos) << two;
  const std::string none = errorOf([] { detectChromeBall(cv::Mat(128, 128, CV_32FC3, cv::Scalar::all(100)), "flat.exr"); });
  EXPECT_NE(none.find("flat.exr"), std::string::npos) << none;
  EXPECT_NE(none.find("no ball found"), std::string::npos) << none;

  BallFit b;
  b.cx_px = 64;
  b.cy_px = 64;
  b.radius_px = 40;
  // A bright spot on the stage, outside the ball.
  cv::Mat out = highlightImage(128, b, Eigen::Vector3d(0, 0, 1), 0, 5);
  cv::circle(out, cv::Point(120, 10), 2, cv::Scalar(900), -1);
  const std::string outside = errorOf([&] { locateHighlight(out, b, "L017.exr", "17"); });
  EXPECT_NE(outside.find("L017.exr"), std::string::npos) << outside;
  EXPECT_NE(outside.find("LED 17"), std::string::npos) << outside;
  EXPECT_NE(outside.find("outside the ball"), std::string::npos) << outside;
  // A clipped highlight: a flat top in a single exposure, or at the HDR image's clipping level.
  cv::Mat sat = highlightImage(128, b, Eigen::Vector3d(0.3, 0.2, 1), 3000, 5);
  cv::min(sat, 1000.0, sat);
  HighlightOptions single;
  single.hdr = false;
  const std::string s1 = errorOf([&] { locateHighlight(sat, b, "L003.exr", "3", single); });
  EXPECT_NE(s1.find("saturated"), std::string::npos) << s1;
  EXPECT_NE(s1.find("L003.exr"), std::string::npos) << s1;
  HighlightOptions clip;
  clip.clip_level = 1000;
  EXPECT_NE(errorOf([&] { locateHighlight(sat, b, "L003.exr", "3", clip); }).find("saturated"), std::string::npos);
}

TEST(LightCalibration, SimulatedRigAgainstTruth) {
  TempDir tmp("sim");
  // Untilted stage: the chrome ball's directions are the camera frame's (see docs/calibration.md on the tilt).
  const Session s = Session::open(simulateBall(tmp.path / "flat", 1, 0.0, 60), Session::Mode::ReadOnly);
  const LightCalibration c = calibrateLights({&s});
  ASSERT_EQ(c.leds.size(), 60u);
  ASSERT_TRUE(c.has_truth);
  const Json gt = readJsonFile(s.groundTruthDir() / "sample.json");
  EXPECT_NEAR(c.placements[0].ball.cx_px, gt["target"]["center_px"][0].get<double>(), 0.1);
  EXPECT_NEAR(c.placements[0].ball.cy_px, gt["target"]["center_px"][1].get<double>(), 0.1);
  EXPECT_NEAR(c.placements[0].ball.radius_px, gt["target"]["radius_px"].get<double>(), 0.2);
  // At 128 px one pixel on the ball is 2.4 degrees of light direction: 0.3 degrees needs >= 256 px
  // (docs/calibration.md); here the bound is what 128 px gives, well below the nominal rig's error.
  EXPECT_LT(c.mean_error_deg, 0.65);
  EXPECT_LT(c.mean_error_mm, 0.5);
  EXPECT_LT(c.mean_error_deg, 0.4 * c.nominal_mean_error_deg);
  EXPECT_LT(c.mean_error_mm, 0.4 * c.nominal_mean_error_mm);

  // Written as the lights section and applied: the calibrated rig has the measured positions.
  const Json r = runLightCalibration({&s}, tmp.path / "cal", Json::object());
  EXPECT_TRUE(fs::exists(tmp.path / "cal" / "maps" / "lights.svg"));
  EXPECT_NEAR(r["mean_error_deg"].get<double>(), c.mean_error_deg, 1e-9);
  const auto cal = calibration::CalibrationFile::open(tmp.path / "cal");
  ASSERT_TRUE(cal.has("lights"));
  const Rig applied = calibration::applyCalibration(s.rig(), cal);
  for (const auto& e : c.leds) EXPECT_LT((applied.lights[e.index].position_mm - e.position_mm).norm(), 1e-9);
}

TEST(LightCalibration, TwoPlacementsAndTiltedStage) {
  TempDir tmp("two");
  const Session a = Session::open(simulateBall(tmp.path / "a", 1, 0.75, 30), Session::Mode::ReadOnly);
  const Session b = Session::open(simulateBall(tmp.path / "b", 2, 0.75, 30), Session::Mode::ReadOnly);
  const LightCalibration c = calibrateLights({&a, &b});
  ASSERT_EQ(c.placements.size(), 2u);
  ASSERT_EQ(c.leds.size(), 30u);
  for (const auto& e : c.leds) {
    EXPECT_EQ(e.placements, 2);
    EXPECT_LT(e.residual_deg, 1.5) << "LED " << e.id;
  }
  EXPECT_GT(c.mean_residual_deg, 0.0);
  // The tilted stage (the camera sees the ball along its own axis): better than nominal.
  EXPECT_LT(c.mean_error_deg, c.nominal_mean_error_deg);
  // The camera images the ball's centre (radius R above the tilted stage) shifted from the stage's
  // contact point by R tan(tilt) along the view; beside the silhouette it also sees the shadowed
  // stage under the ball. The outline still gives the centre within a tenth of a pixel.
  for (const Session* s : {&a, &b}) {
    const JsonRef t(s->sample(), "sample");
    const std::vector<double> cpx = t["target"]["center_px"].numbers();
    const double R = t["target"]["radius_um"].num(), pitch = s->rig().camera.pixel_pitch_um;
    const Json truth = readJsonFile(s->groundTruthDir() / "rig_truth.json");
    const auto v = JsonRef(truth, "rig_truth")["view_stage_frame"].vec3();
    const double ex = cpx[0] - R * (v[0] / v[2]) / pitch, ey = cpx[1] + R * (v[1] / v[2]) / pitch;
    const BallPlacement& p = c.placements[s == &a ? 0 : 1];
    std::printf("ball centre (%.3f, %.3f), expected (%.3f, %.3f)\n", p.ball.cx_px, p.ball.cy_px, ex, ey);
    EXPECT_NEAR(p.ball.cx_px, ex, 0.1);
    EXPECT_NEAR(p.ball.cy_px, ey, 0.1);
  }
}

TEST(LightCalibration, SaturatedHighlightNamesTheFile) {
  TempDir tmp("sat");
  const Session s = Session::open(simulateBall(tmp.path / "s", 1, 0.75, 20, false), Session::Mode::ReadOnly);
  const std::string e = errorOf([&] { calibrateLights({&s}); });
  EXPECT_NE(e.find("saturated"), std::string::npos) << e;
  EXPECT_NE(e.find(".exr"), std::string::npos) << e;
}

TEST(LightCalibration, CliExitCodes) {
  const std::string cli = std::string(MICRODOME_BINARY_DIR) + "/app/cli/microdome";
  TempDir tmp("cli");
  auto run = [&](const std::string& a) {
    const int rc = std::system((cli + " " + a + " > " + (tmp.path / "out.txt").string() + " 2>&1").c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  EXPECT_EQ(run("calibrate lights"), 2);
  EXPECT_EQ(run("calibrate lights " + tmp.path.string() + " --out " + (tmp.path / "cal").string()), 4);  // no session.json
  simulateBall(tmp.path / "s", 1, 0.75, 12);
  EXPECT_EQ(run("calibrate lights " + (tmp.path / "s").string() + " --out " + (tmp.path / "cal").string() + " --json"), 0);
  const Json j = readJsonFile(tmp.path / "cal" / "calibration.json");
  EXPECT_EQ(j["sections"]["lights"]["leds"].size(), 12u);
}
