// The fit on the simulator's sessions: MERL materials (not our model), sensor noise, cast shadows,
// stray light, clipped highlights. Real assertions where the fit works today (the coin at 48^2 with
// its 3 materials), and on all three presets with K chosen by CV; the 512^2 figures are measured by
// `microdome bench --benchmark_filter=FitSimulated` (docs/benchmarks.md).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/height/height.hpp"
#include "core/image/exr_io.hpp"
#include "core/normals/normals_session.hpp"
#include "core/rig/led_visibility.hpp"
#include "core/session/session.hpp"
#include "core/sim/simulate.hpp"
#include "core/svbrdf/fit.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::svbrdf;
namespace fs = std::filesystem;

namespace {

struct SimCase {
  std::string preset;
  int size;
  int K;  // 0 = automatic
};

double meanSignal(const Session& s) {
  auto src = openSessionSource(s);
  double sum = 0;
  long long n = 0;
  for (int l = 0; l < src->lightCount(); l += 7) {
    const cv::Mat m = src->read(l, cv::Rect(0, 0, src->size().width, src->size().height));
    sum += cv::mean(m)[0] + cv::mean(m)[1] + cv::mean(m)[2];
    n += 3;
  }
  return sum / n;
}

struct SimRun {
  NormalError before, after;
  FitResult r;
  double rel_heldout = 0;
  std::vector<double> saturation;
};

SimRun runCase(const SimCase& c) {
  const fs::path dir = fs::temp_directory_path() /
                       ("md_svbrdf_sim_" + c.preset + "_" + std::to_string(c.K) + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  sim::simulateSession(dir, c.preset, c.size, 2);
  Session s = Session::open(dir);
  normals::computeSessionNormals(s);
  EXPECT_TRUE(s.hasResult("normals_sh.exr"));
  const cv::Mat gt = readExr(s.groundTruthDir() / "normals.exr");
  const cv::Mat init = s.hasResult("normals_sh.exr") ? s.readResultExr("normals_sh") : s.readResultExr("normals_ps");
  SimRun run;
  run.before = normalError(init, gt);
  FitOptions opt;
  opt.K = c.K;
  opt.k_max = 5;
  opt.max_iterations = 3;
  opt.tile_px = 32;
  opt.basis_sample_pixels = 3000;
  opt.cv_sample_pixels = 800;
  run.r = fitSession(s, opt);
  run.after = normalError(run.r.svbrdf.normals, gt);
  double held = 0;
  for (const auto& it : run.r.report.iterations)
    if (it.kept) held = it.heldout_rmse;
  run.rel_heldout = held / meanSignal(s);
  auto src = openSessionSource(s);
  run.saturation = sessionSaturationLevels(s, *src);
  std::cout << c.preset << " (K " << (c.K ? std::to_string(c.K) : "auto") << "): normals " << run.before.mean_deg
            << " -> " << run.after.mean_deg << " deg, K " << run.r.report.K << ", held-out RMSE / mean signal "
            << run.rel_heldout << ", saturated " << run.r.report.excluded_saturated << "\n";
  fs::remove_all(dir);
  return run;
}

}  // namespace

// The coin (brass, nickel, black oxide: mirror-like highlights that clip at the shortest exposure)
// with its true K = 3: the fit must improve the SH normals and treat the clipped highlights as
// saturated. (The held-out RMSE, about 2x the mean signal, is dominated by a few highlights.)
TEST(SvbrdfSim, CoinFitImprovesTheShNormals) {
  const SimRun run = runCase({"coin", 48, 3});
  // 0.81 -> 0.73 deg with the shadow-aware SH start (0.80 -> 0.70 from the older, unshadowed one).
  EXPECT_LT(run.after.mean_deg, 0.95 * run.before.mean_deg);
  EXPECT_LT(run.after.median_deg, run.before.median_deg);
  EXPECT_EQ(run.r.report.K, 3);
  EXPECT_TRUE(std::isfinite(run.rel_heldout));  // reported, not bounded: a few mirror highlights dominate it
  EXPECT_GT(run.r.report.excluded_saturated, 0);
  // The simulated camera: 12 bits, black level 32, shortest exposure 250 us.
  ASSERT_FALSE(run.saturation.empty());
  EXPECT_NEAR(run.saturation[0], 0.97 * (0.98 * 4095 - 32) / 250e-6, 1.0);
}

// Cast shadows by geometry (FitOptions::cast_shadows): the fit integrates its normals to a relief
// and leaves out the LEDs that relief hides. On the coin (raised letters and rim, 48^2) the pairs it
// leaves out number about as many as the true relief's hidden (pixel, training LED) pairs; without
// the option it leaves none out.
TEST(SvbrdfSim, CastShadowsOfTheFittedReliefAreLeftOut) {
  const fs::path dir = fs::temp_directory_path() / ("md_svbrdf_cast_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  sim::simulateSession(dir, "coin", 48, 2);
  Session s = Session::open(dir);
  normals::computeSessionNormals(s);
  FitOptions opt;
  opt.K = 3;
  opt.max_iterations = 2;
  opt.tile_px = 32;
  opt.cv_sample_pixels = 400;
  opt.write_results = false;
  opt.shadow_ratio = 0;  // only the geometric test
  opt.cast_shadows = true;
  const FitResult with = fitSession(s, opt);
  opt.cast_shadows = false;
  const FitResult without = fitSession(s, opt);
  EXPECT_EQ(without.report.excluded_cast_shadow, 0);
  EXPECT_EQ(without.report.excluded_shadow, 0);
  // Against the truth, pair by pair: the visibility of the ground truth's relief and that of the
  // relief of the fit's own final normals (what the fit would use next), on the training lights.
  const cv::Mat h = readExr(s.groundTruthDir() / "height_um.exr");
  const LedVisibility truth = ledVisibility(s.rig(), h);
  height::IntegrateOptions io;
  io.pitch_um = s.rig().camera.pixel_pitch_um;
  const LedVisibility fitted = ledVisibility(s.rig(), height::integrateNormals(with.svbrdf.normals, io));
  auto src = openSessionSource(s);
  const auto& held = with.report.heldout_conditions;
  long long hiddenTrue = 0, hiddenFit = 0, both = 0;
  for (int l = 0; l < src->lightCount(); ++l) {
    if (std::find(held.begin(), held.end(), src->condition(l)) != held.end()) continue;
    for (int r = 0; r < h.rows; ++r)
      for (int c = 0; c < h.cols; ++c) {
        const bool t = !truth.visible(r, c, src->led(l)), f = !fitted.visible(r, c, src->led(l));
        hiddenTrue += t;
        hiddenFit += f;
        both += t && f;
      }
  }
  ASSERT_GT(hiddenTrue, 1000);  // the coin's relief casts shadows on the dome's low LEDs
  const double precision = double(both) / double(std::max(1LL, hiddenFit));
  const double recall = double(both) / double(hiddenTrue);
  // the fit's last pass left out (per channel) about as many pairs as its final relief hides
  const double passOverFitted = double(with.report.excluded_cast_shadow) / 3.0 / double(std::max(1LL, hiddenFit));
  std::cout << "cast shadows: hidden pairs true " << hiddenTrue << ", fitted relief " << hiddenFit << ", both " << both
            << " (precision " << precision << ", recall " << recall << "); last pass left out " << passOverFitted
            << " x the fitted relief's count\n";
  RecordProperty("cast_shadow_precision", std::to_string(precision));
  RecordProperty("cast_shadow_recall", std::to_string(recall));
  EXPECT_GT(precision, 0.7);
  EXPECT_GT(recall, 0.25);
  EXPECT_GT(passOverFitted, 0.5);
  EXPECT_LT(passOverFitted, 2.0);
  // The ratio test beside the geometric one: for all LEDs, or only for those within 10 degrees of the
  // fitted relief's horizon (FitOptions::shadow_ratio_horizon_deg), which leaves out fewer.
  opt.cast_shadows = true;
  opt.shadow_ratio = 0.2;
  opt.shadow_ratio_horizon_deg = 0;  // the ratio test for every LED (the default is 10)
  const FitResult allLeds = fitSession(s, opt);
  opt.shadow_ratio_horizon_deg = 10;
  const FitResult nearHorizon = fitSession(s, opt);
  std::cout << "ratio test left out " << allLeds.report.excluded_shadow << " for all LEDs, " << nearHorizon.report.excluded_shadow
            << " near the horizon\n";
  EXPECT_GT(nearHorizon.report.excluded_shadow, 0);
  EXPECT_LT(nearHorizon.report.excluded_shadow, allLeds.report.excluded_shadow);
  EXPECT_TRUE(with.report.toJson()["excluded"].contains("cast_shadow"));
  fs::remove_all(dir);
  FitOptions bad;
  bad.cast_shadow_tol_um = -1;
  EXPECT_THROW(bad.validate(), InputError);
}

class SvbrdfSim : public ::testing::TestWithParam<SimCase> {};

// With K chosen by CV, on all three presets at 48^2: the fit, started from the SH and PS normals
// together, must end at least 20 % below the SH normals' mean error (2026-12-17: coin 0.81 ->
// 0.53 deg, printout 1.37 -> 0.69, banknote 2.76 -> 1.33) and below their median, with more than
// one basis. The held-out error is reported, not bounded: at this size a few held-out highlights
// dominate it (held-out RMSE 3.5-7x the training RMSE, 5x the mean signal on the coin). The
// held-out PSNR / SSIM targets are measured at 512^2 (FitSimulated, docs/benchmarks.md).
TEST_P(SvbrdfSim, FitsSimulatedSessionAndImprovesTheShNormals) {
  const SimRun run = runCase(GetParam());
  EXPECT_LT(run.after.mean_deg, 0.8 * run.before.mean_deg);
  EXPECT_LT(run.after.median_deg, run.before.median_deg);
  EXPECT_GE(run.r.report.K, 2);
  EXPECT_TRUE(std::isfinite(run.rel_heldout));
}

INSTANTIATE_TEST_SUITE_P(Presets, SvbrdfSim,
                         ::testing::Values(SimCase{"coin", 48, 0}, SimCase{"printout", 48, 0},
                                           SimCase{"banknote", 48, 0}),
                         [](const auto& info) { return info.param.preset; });
