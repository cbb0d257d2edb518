// Deconvolution on the simulated rig that needs calibrating (core/sim/rig_truth.hpp): the
// slanted-edge target under the perturbed rig (the objective's Airy PSF per channel, the camera's
// colour mixing and vignetting, noise), the PSF measured by the slanted-edge method on its all-on
// HDR image, and the session's HDR images deconvolved with it: MTF50 rises and the edge's ringing
// stays bounded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "core/calibration/hdr_deconvolution.hpp"
#include "core/calibration/slanted_edge.hpp"
#include "core/session/session.hpp"
#include "core/sim/simulate.hpp"

namespace fs = std::filesystem;
using namespace md;
using namespace md::calibration;

namespace {

// Over- and undershoot of an edge-spread function as fractions of its step: the extremes against
// the plateaus (the mean of the outer fifth of the bins on each side). The ESF is averaged along
// the edge, so the pixel noise hardly enters.
std::pair<double, double> esfRinging(const std::vector<double>& esf) {
  const size_t n = esf.size(), k = n / 5;
  double a = 0, b = 0;
  for (size_t i = 0; i < k; ++i) a += esf[i], b += esf[n - 1 - i];
  a /= double(k), b /= double(k);
  const double lo = std::min(a, b), hi = std::max(a, b);
  const auto [mn, mx] = std::minmax_element(esf.begin(), esf.end());
  return {(*mx - hi) / (hi - lo), (lo - *mn) / (hi - lo)};
}

}  // namespace

TEST(DeconvolutionSimulatedRig, SlantedEdgeSharpensWithBoundedRinging) {
  const fs::path dir = fs::temp_directory_path() / ("md_test_deconv_sim_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  sim::SimOptions o;
  o.point_lights = 2;
  o.plan.sh_patterns = false;
  o.plan.all_on_every = 0;
  o.rig_perturbation.seed = 5;
  const int size = 128;
  sim::simulateSession(dir, "slanted-edge", size, 1, o);
  Session s = Session::open(dir);
  const auto allOn = s.plan().ofKind(ConditionKind::AllOn);
  ASSERT_FALSE(allOn.empty());
  const std::string id = allOn.front()->id;
  const Json truth = readJsonFile(dir / "ground_truth" / "rig_truth.json");
  const auto trueSigma = truth["psf"]["with_pixel_sigma_px"].get<std::vector<double>>();

  SlantedEdgeOptions so;
  so.roi = cv::Rect(24, 24, size - 48, size - 48);
  const cv::Mat blurred = s.readHdr(id);
  const SlantedEdgeResult before = measureSlantedEdge(blurred, so, id);
  DeconvolutionOptions opt;
  opt.sigma_px = {before.channel("r").psf.sigma_px, before.channel("g").psf.sigma_px, before.channel("b").psf.sigma_px};
  // Plain Richardson-Lucy with as many iterations, for comparison.
  DeconvolutionOptions plain = opt;
  plain.tv_weight = 0;
  const SlantedEdgeResult rl = measureSlantedEdge(deconvolve(blurred, plain), so, id);
  const SessionDeconvolutionStats st = deconvolveSessionHdr(s, opt, "measured");
  EXPECT_EQ(st.deconvolved, int(s.plan().conditions.size()) - 1);  // all-on and point lights; the dark is left
  EXPECT_EQ(st.skipped_dark, 1);
  const SlantedEdgeResult after = measureSlantedEdge(s.readHdr(id), so, id);

  const char* names[3] = {"r", "g", "b"};
  for (int c = 0; c < 3; ++c) {
    const ChannelResponse &b = before.channel(names[c]), &a = after.channel(names[c]);
    ASSERT_TRUE(b.mtf50 && a.mtf50) << names[c];
    const auto [over0, under0] = esfRinging(b.esf);
    const auto [over, under] = esfRinging(a.esf);
    const auto [overRl, underRl] = esfRinging(rl.channel(names[c]).esf);
    std::printf("%s: PSF sigma %.3f px (truth with the pixel %.3f), MTF50 %.4f -> %.4f (x%.2f; plain RL x%.2f), ESF overshoot "
                "%.1f %% -> %.1f %% (plain RL %.1f %%), undershoot %.1f %% -> %.1f %% (%.1f %%)\n",
                names[c], b.psf.sigma_px, trueSigma[size_t(c)], *b.mtf50, *a.mtf50, *a.mtf50 / *b.mtf50,
                *rl.channel(names[c]).mtf50 / *b.mtf50, 100 * over0, 100 * over, 100 * overRl, 100 * under0, 100 * under,
                100 * underRl);
    // The slanted edge measures the optics with the pixel aperture.
    EXPECT_NEAR(b.psf.sigma_px, trueSigma[size_t(c)], 0.12 * trueSigma[size_t(c)]) << names[c];
    EXPECT_GT(*a.mtf50, 1.7 * *b.mtf50) << names[c];
    EXPECT_LT(over, 0.03) << names[c];
    EXPECT_LT(under, 0.03) << names[c];
    EXPECT_LE(over, overRl) << names[c];
  }
  fs::remove_all(dir);
}
