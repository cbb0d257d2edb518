// The perturbed simulated rig (core/sim/rig_truth) and the calibration targets (core/sim/targets),
// and the colour conversions they use (core/color).
#include <gtest/gtest.h>

#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/color/colour.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/session/session.hpp"
#include "core/sim/rig_truth.hpp"
#include "core/sim/simulate.hpp"
#include "core/sim/targets.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::sim;
namespace fs = std::filesystem;

namespace {
constexpr double kPi = 3.14159265358979323846;
Rig nominalRig(int size) {
  SimOptions o;
  o.rig_perturbation.seed = 1;  // nominal intensities (no baked-in spread)
  return simulatedRig(size, 1, o);
}
}  // namespace

TEST(RigTruth, UnperturbedIsTheNominalRig) {
  const Rig n = nominalRig(64);
  const RigTruth t = makeRigTruth(n, RigPerturbation{});
  EXPECT_FALSE(t.perturbed());
  ASSERT_EQ(t.stage_frame.lights.size(), n.lights.size());
  for (size_t i = 0; i < n.lights.size(); ++i) EXPECT_EQ(t.stage_frame.lights[i].position_mm, n.lights[i].position_mm);
  cv::Mat img(8, 8, CV_32FC3, cv::Scalar(1, 2, 3));
  applyCameraResponse(img, t);
  EXPECT_EQ(cv::norm(img - cv::Mat(8, 8, CV_32FC3, cv::Scalar(1, 2, 3))), 0.0);
  EXPECT_EQ(psfMargin(t), 0);
}

TEST(RigTruth, PerturbationHasTheDeclaredTolerancesAndIsDeterministic) {
  const Rig n = nominalRig(64);
  RigPerturbation p;
  p.seed = 42;
  const RigTruth a = makeRigTruth(n, p), b = makeRigTruth(n, p);
  p.seed = 43;
  const RigTruth c = makeRigTruth(n, p);
  double sumMm = 0, maxMm = 0, sumRadial = 0, minI = 9, maxI = 0;
  for (size_t i = 0; i < n.lights.size(); ++i) {
    const Eigen::Vector3d d = a.camera_frame.lights[i].position_mm - n.lights[i].position_mm;
    sumMm += d.norm();
    maxMm = std::max(maxMm, d.norm());
    sumRadial += std::abs(d.dot(n.lights[i].position_mm.normalized()));
    EXPECT_EQ(a.camera_frame.lights[i].position_mm, b.camera_frame.lights[i].position_mm);
    const double I = a.camera_frame.lights[i].intensity_rgb.mean();
    minI = std::min(minI, I);
    maxI = std::max(maxI, I);
  }
  const double K = double(n.lights.size());
  EXPECT_GT(sumMm / K, 1.0);   // assembly tolerances of 1-2 mm
  EXPECT_LT(sumMm / K, 1.6);
  EXPECT_LE(maxMm, 2.0 + 1e-9);
  EXPECT_LT(sumRadial / K, 0.2);  // mostly along the dome's surface
  EXPECT_LT(minI, 0.93);
  EXPECT_GT(maxI, 1.07);
  EXPECT_GT(minI, 0.85);
  EXPECT_LT(maxI, 1.15);
  EXPECT_NEAR(std::acos(a.stage_normal.z()) * 180 / kPi, 0.75, 1e-9);
  EXPECT_NE(a.stage_normal, c.stage_normal);
  // The stage frame is the camera frame rotated: the view is tilted by the same angle, distances kept.
  EXPECT_NEAR(std::acos(a.stage_frame.camera.view.z()) * 180 / kPi, 0.75, 1e-9);
  EXPECT_NEAR((a.camera_to_stage * a.stage_normal - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(a.stage_frame.lights[5].position_mm.norm(), a.camera_frame.lights[5].position_mm.norm(), 1e-9);
  // Airy PSF: Gaussian-equivalent sigma 0.21 lambda / NA over the pitch, red widest.
  EXPECT_NEAR(a.psf_sigma_px[1], 0.21 * 0.540 / 0.14 / 0.62, 1e-9);
  EXPECT_GT(a.psf_sigma_px[0], a.psf_sigma_px[2]);
  // The truth file round-trips.
  const Json j = a.toJson();
  const RigTruth r = RigTruth::fromJson(JsonRef(j, "rig_truth.json"));
  EXPECT_EQ(r.camera_frame.lights[7].position_mm, a.camera_frame.lights[7].position_mm);
  EXPECT_NEAR(j["mean_led_offset_mm"].get<double>(), sumMm / K, 1e-9);
}

TEST(RigTruth, AiryKernelIsNormalisedAndItsWidthMatchesTheGaussianEquivalent) {
  const cv::Mat k = airyKernel(0.14, 540, 0.62);
  EXPECT_EQ(k.rows % 2, 1);
  EXPECT_NEAR(cv::sum(k)[0], 1.0, 1e-5);
  // The full width at half maximum along the centre row: the Airy pattern's is 0.514 lambda/NA
  // (the Gaussian of sigma 0.21 lambda/NA has 0.495 lambda/NA).
  const int h = k.rows / 2;
  const float peak = k.at<float>(h, h);
  double half = 0;
  for (int c = h; c + 1 < k.cols; ++c) {
    const float a = k.at<float>(h, c), b = k.at<float>(h, c + 1);
    if (a >= peak / 2 && b < peak / 2) {
      half = (c - h) + (a - peak / 2) / (a - b);
      break;
    }
  }
  const double lambdaOverNaPx = 0.540 / 0.14 / 0.62;
  EXPECT_GT(2 * half, 0.514 * lambdaOverNaPx - 0.15);
  EXPECT_LT(2 * half, 0.514 * lambdaOverNaPx + 0.15);
  EXPECT_THROW(airyKernel(0, 540, 0.62), InputError);
}

TEST(SimTargets, ChromeBallWhiteTargetChartAndEdgeHaveTheirDeclaredGeometry) {
  SampleSpec s;
  s.size = 100;
  s.seed = 3;
  s.preset = "chrome-ball";
  const Sample ball = makeSample(s);
  const BallTruth bt = chromeBallTruth(s);
  EXPECT_NEAR(bt.radius_px, 38, 1e-9);
  EXPECT_NEAR(ball.height_um.at<float>(int(std::lround(bt.cy_px)), int(std::lround(bt.cx_px))), 2 * bt.radius_um, 0.5);
  EXPECT_EQ(ball.height_um.at<float>(0, 0), 0.0f);
  EXPECT_EQ(ball.materials[1].name, "chrome");
  EXPECT_TRUE(ball.toJson().contains("target"));

  s.preset = "white-target";
  const Sample white = makeSample(s);
  EXPECT_EQ(cv::countNonZero(white.height_um), 0);
  EXPECT_DOUBLE_EQ(white.materials[0].rgb[1].rhoD, 0.8);

  s.preset = "colorchecker";
  const Sample chart = makeSample(s);
  ASSERT_EQ(chart.materials.size(), 25u);
  // Patch 19 (white 9.5) is near-neutral and bright; patch 15 (red) is red.
  const auto& w = chart.materials[19].rgb;
  EXPECT_GT(w[1].rhoD, 0.8);
  EXPECT_NEAR(w[0].rhoD / w[1].rhoD, 1.0, 0.05);
  const auto& red = chart.materials[15].rgb;
  EXPECT_GT(red[0].rhoD, 3 * red[1].rhoD);
  const cv::Rect r = colorCheckerPatchRect(s, 14);
  EXPECT_EQ(chart.material_id.at<uint8_t>(r.y + r.height / 2, r.x + r.width / 2), 15);

  s.preset = "slanted-edge";
  const Sample edge = makeSample(s);
  const double a = slantedEdgeAngleDeg(s);
  EXPECT_GE(std::abs(a), 4.0);
  EXPECT_LE(std::abs(a), 6.0);
  // The row through the centre switches from dark to bright near the centre column.
  const int mid = s.size / 2;
  EXPECT_EQ(edge.material_id.at<uint8_t>(mid, 5), 0);
  EXPECT_EQ(edge.material_id.at<uint8_t>(mid, s.size - 5), 16);
  EXPECT_EQ(edge.materials.size(), 17u);
}

TEST(Colour, ConversionsRoundTripAndDeltaE2000MatchesSharmasTable) {
  // Sharma, Wu and Dalal (2005), Table 1, pairs 1, 7 and 17.
  EXPECT_NEAR(color::deltaE2000({50, 2.6772, -79.7751}, {50, 0, -82.7485}), 2.0425, 1e-4);
  EXPECT_NEAR(color::deltaE2000({50, 0, 0}, {50, -1, 2}), 2.3669, 1e-4);
  EXPECT_NEAR(color::deltaE2000({50, 2.5, 0}, {73, 25, -18}), 27.1492, 1e-4);
  // D50 white maps to linear sRGB white (1,1,1) through Bradford.
  const Eigen::Vector3d w = color::labD50ToLinearSrgb({100, 0, 0});
  EXPECT_NEAR(w[0], 1.0, 2e-3);
  EXPECT_NEAR(w[1], 1.0, 2e-3);
  EXPECT_NEAR(w[2], 1.0, 2e-3);
  for (const auto& p : color::colorChecker24()) {
    const Eigen::Vector3d rgb = color::labD50ToLinearSrgb(p.lab);
    EXPECT_LT(color::deltaE2000(color::linearSrgbToLabD50(rgb), p.lab), 1e-3) << p.name;
  }
  EXPECT_NEAR(color::srgbDecode(color::srgbEncode(0.2)), 0.2, 1e-12);
}

TEST(SimSession, PerturbedRigRecordsTheNominalRigAndWritesTheTruth) {
  const fs::path dir = fs::temp_directory_path() / ("md_test_sim_perturbed_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  SimOptions o;
  o.point_lights = 4;
  o.plan.sh_patterns = false;
  o.plan.all_on_every = 0;
  o.rig_perturbation.seed = 9;
  simulateSession(dir, "slanted-edge", 48, 1, o);
  Session s = Session::open(dir);
  for (const auto& l : s.rig().lights) EXPECT_EQ(l.intensity_rgb, Eigen::Vector3d::Ones());
  EXPECT_EQ(s.rig().lights[10].position_mm, defaultDomeLayout()[10].position_mm);
  ASSERT_TRUE(fs::exists(dir / "ground_truth" / "rig_truth.json"));
  const Json t = readJsonFile(dir / "ground_truth" / "rig_truth.json");
  EXPECT_TRUE(t["perturbed"].get<bool>());
  EXPECT_EQ(t["perturbation"]["seed"].get<int>(), 9);
  // The same rig seed on another target: the same truth.
  const fs::path dir2 = dir.string() + "_b";
  fs::remove_all(dir2);
  simulateSession(dir2, "white-target", 48, 2, o);
  const Json t2 = readJsonFile(dir2 / "ground_truth" / "rig_truth.json");
  EXPECT_EQ(t2["leds"][100]["position_mm"], t["leds"][100]["position_mm"]);
  EXPECT_EQ(t2["stage_normal"], t["stage_normal"]);
  // The white target under the perturbed rig is vignetted: corners darker than the centre.
  Session s2 = Session::open(dir2);
  std::string aid;
  for (const auto& c : s2.plan().conditions)
    if (c.kind == ConditionKind::AllOn) aid = c.id;
  const cv::Mat img = s2.readHdr(aid);
  cv::Mat g;
  cv::cvtColor(img, g, cv::COLOR_RGB2GRAY);
  const double centre = cv::mean(g(cv::Rect(20, 20, 8, 8)))[0], corner = cv::mean(g(cv::Rect(0, 0, 4, 4)))[0];
  EXPECT_LT(corner, centre * 0.97);
  // A different perturbation seed is a different simulation: refused on resume.
  o.rig_perturbation.seed = 10;
  EXPECT_THROW(simulateSession(dir, "slanted-edge", 48, 1, o), InputError);
  fs::remove_all(dir);
  fs::remove_all(dir2);
}
