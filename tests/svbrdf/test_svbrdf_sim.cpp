// The fit on the simulator's sessions: MERL materials (not our model), sensor noise, cast shadows,
// stray light, clipped highlights. Real assertions where the fit works today (the coin at 48^2 with
// its 3 materials), and on all three presets with K chosen by CV; the 512^2 figures are measured by
// `microdome bench --benchmark_filter=FitSimulated` (docs/benchmarks.md).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "core/image/exr_io.hpp"
#include "core/normals/normals_session.hpp"
#include "core/session/session.hpp"
#include "core/sim/simulate.hpp"
#include "core/svbrdf/fit.hpp"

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
