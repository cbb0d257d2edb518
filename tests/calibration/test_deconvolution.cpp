// Richardson-Lucy deconvolution with the fitted Gaussian PSF: MTF50 rises, the edge's ringing stays
// bounded, the flux is kept, and bad arguments are refused.
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/core.hpp>

#include "calibration/edge_render.hpp"
#include "core/calibration/deconvolution.hpp"
#include "core/calibration/slanted_edge.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::calibration;
using md::test::EdgeSpec;
using md::test::renderEdge;

namespace {

// Overshoot above the bright side and undershoot below the dark one, as fractions of the step.
std::pair<double, double> ringing(const cv::Mat& grey, double low, double high) {
  double mn = 0, mx = 0;
  cv::minMaxLoc(grey, &mn, &mx);
  return {(mx - high) / (high - low), (low - mn) / (high - low)};
}

// The edge's ringing (over- and undershoot as a fraction of the step, noise included) allowed after
// up to 100 iterations. Measured: overshoot 11 % after 10, 13 % after 30, 14 % after 100 iterations
// (docs/calibration.md); it grows slowly with the iterations and the bound catches a divergence.
constexpr double kRingingBound = 0.18;

}  // namespace

TEST(Deconvolution, RaisesMtf50WithBoundedRinging) {
  EdgeSpec e;
  e.width = 160;
  e.height = 200;
  e.channels = 3;
  e.sigma_px = {1.8, 1.4, 1.6};
  e.low = 0.1;
  e.high = 0.9;
  e.noise = 0.002;
  const cv::Mat blurred = renderEdge(e);
  const cv::Rect inner(20, 20, e.width - 40, e.height - 40);
  SlantedEdgeOptions opt;
  opt.roi = inner;
  const SlantedEdgeResult before = measureSlantedEdge(blurred, opt);
  const std::array<double, 3> sigma{before.channel("r").psf.sigma_px, before.channel("g").psf.sigma_px,
                                    before.channel("b").psf.sigma_px};
  double previous_g50 = *before.channel("g").mtf50;
  cv::Mat sharp;
  for (int iterations : {10, 30, 100}) {
    sharp = deconvolveRichardsonLucy(blurred, sigma, iterations);
    ASSERT_EQ(sharp.type(), CV_32FC3);
    const SlantedEdgeResult after = measureSlantedEdge(sharp, opt);
    std::vector<cv::Mat> planes;
    cv::split(sharp(inner), planes);
    const char* names[3] = {"r", "g", "b"};
    for (int c = 0; c < 3; ++c) {
      const double m0 = *before.channel(names[c]).mtf50, m1 = *after.channel(names[c]).mtf50;
      const auto [over, under] = ringing(planes[size_t(c)], e.low, e.high);
      std::printf("%3d iterations, %s: sigma %.3f px, MTF50 %.4f -> %.4f (x%.2f), overshoot %.1f %%, undershoot %.1f %%\n",
                  iterations, names[c], sigma[size_t(c)], m0, m1, m1 / m0, 100 * over, 100 * under);
      EXPECT_GT(m1, 1.3 * m0) << names[c];
      EXPECT_LT(over, kRingingBound) << names[c] << ", " << iterations << " iterations";
      EXPECT_LT(under, kRingingBound) << names[c] << ", " << iterations << " iterations";
    }
    // More iterations sharpen further.
    EXPECT_GT(*after.channel("g").mtf50, previous_g50);
    previous_g50 = *after.channel("g").mtf50;
  }
  // Richardson-Lucy keeps the total intensity.
  EXPECT_NEAR(cv::mean(sharp(inner))[1] / cv::mean(blurred(inner))[1], 1.0, 0.01);
}

TEST(Deconvolution, ZeroSigmaLeavesAChannelAndBadArgumentsAreRefused) {
  EdgeSpec e;
  e.channels = 3;
  const cv::Mat img = renderEdge(e);
  const cv::Mat out = deconvolveRichardsonLucy(img, {0, 0, 0}, 5);
  EXPECT_EQ(cv::norm(out, img, cv::NORM_INF), 0.0);
  EXPECT_THROW(deconvolveRichardsonLucy(img, {1, 1, 1}, 0), InputError);
  EXPECT_THROW(deconvolveRichardsonLucy(img, {1, -1, 1}, 5), InputError);
  EXPECT_THROW(deconvolveRichardsonLucy(cv::Mat(), {1, 1, 1}, 5), InputError);
}
