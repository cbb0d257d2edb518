// Richardson-Lucy deconvolution with the fitted Gaussian PSF: MTF50 rises, the edge's ringing stays
// bounded, the flux is kept, and bad arguments are refused.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <nlohmann/json.hpp>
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

// RL-TV (the default options: 30 iterations, TV weight 0.005) against plain Richardson-Lucy with as
// many iterations, on the edge above: it sharpens at least as much and rings at most half as much.
// Measured (docs/calibration.md): MTF50 x2.01 / 2.09 / 2.05, overshoot 4.5-5.1 %, undershoot
// 2.8-3.0 %; plain RL x1.86-1.88, overshoot 12.2-12.6 %, undershoot 4.0-4.3 %.
TEST(Deconvolution, TotalVariationBoundsTheRinging) {
  EdgeSpec e;
  e.width = 160;
  e.height = 200;
  e.channels = 3;
  e.sigma_px = {1.8, 1.4, 1.6};
  e.noise = 0.002;
  const cv::Mat blurred = renderEdge(e);
  const cv::Rect inner(20, 20, e.width - 40, e.height - 40);
  SlantedEdgeOptions so;
  so.roi = inner;
  const SlantedEdgeResult before = measureSlantedEdge(blurred, so);
  DeconvolutionOptions tv;
  tv.sigma_px = {before.channel("r").psf.sigma_px, before.channel("g").psf.sigma_px, before.channel("b").psf.sigma_px};
  ASSERT_EQ(tv.iterations, 30);
  ASSERT_GT(tv.tv_weight, 0);
  DeconvolutionOptions plain = tv;
  plain.tv_weight = 0;
  const cv::Mat a = deconvolve(blurred, tv), b = deconvolve(blurred, plain);
  const SlantedEdgeResult ra = measureSlantedEdge(a, so), rb = measureSlantedEdge(b, so);
  std::vector<cv::Mat> pa, pb;
  cv::split(a(inner), pa);
  cv::split(b(inner), pb);
  const char* names[3] = {"r", "g", "b"};
  for (int c = 0; c < 3; ++c) {
    const double m0 = *before.channel(names[c]).mtf50;
    const double mtv = *ra.channel(names[c]).mtf50, mrl = *rb.channel(names[c]).mtf50;
    const auto [over, under] = ringing(pa[size_t(c)], e.low, e.high);
    const auto [overRl, underRl] = ringing(pb[size_t(c)], e.low, e.high);
    std::printf("%s: MTF50 %.4f -> TV %.4f (x%.2f), RL %.4f (x%.2f); overshoot TV %.1f %% RL %.1f %%, undershoot TV %.1f %% RL %.1f %%\n",
                names[c], m0, mtv, mtv / m0, mrl, mrl / m0, 100 * over, 100 * overRl, 100 * under, 100 * underRl);
    EXPECT_GT(mtv, 1.8 * m0) << names[c];
    EXPECT_GE(mtv, mrl) << names[c];
    EXPECT_LT(over, 0.07) << names[c];
    EXPECT_LT(under, 0.05) << names[c];
    EXPECT_LT(over, 0.6 * overRl) << names[c];
  }
  EXPECT_NEAR(cv::mean(a(inner))[1] / cv::mean(blurred(inner))[1], 1.0, 0.01);
  // The TV term does not depend on the image's scale: the same edge in DN/s (here times 2^16, so that
  // the float rounding scales exactly too) deconvolves to the same image times that scale.
  const cv::Mat scaled = deconvolve(blurred * 65536.0, tv);
  EXPECT_LT(cv::norm(scaled / 65536.0, a, cv::NORM_INF), 1e-6);
}

TEST(Deconvolution, OptionsAreChecked) {
  DeconvolutionOptions o;
  o.sigma_px = {1, 1, 1};
  EXPECT_NO_THROW(o.validate());
  o.tv_weight = 0.25;
  EXPECT_THROW(o.validate(), InputError);
  o.tv_weight = -0.1;
  EXPECT_THROW(o.validate(), InputError);
  o.tv_weight = 0.005;
  o.sigma_px[1] = 25;
  EXPECT_THROW(o.validate(), InputError);
  o.sigma_px[1] = 1;
  o.iterations = 0;
  EXPECT_THROW(o.validate(), InputError);
  const auto j = DeconvolutionOptions{}.toJson();
  EXPECT_EQ(j["method"], "richardson-lucy-tv");
  EXPECT_EQ(j["iterations"], 30);
}

// The PSF for `hdr --deconvolve`: the report of `calibrate mtf --json`, a grey image's report, a
// resolution section and a calibration file's sections.resolution; bad documents name the field.
TEST(Deconvolution, PsfSigmaFromReportsAndCalibrationFiles) {
  EdgeSpec e;
  e.channels = 3;
  e.sigma_px = {1.6, 1.0, 1.3};
  const SlantedEdgeResult rgb = measureSlantedEdge(renderEdge(e));
  const auto s = psfSigmaFromJson(toJson(rgb), "report.json");
  EXPECT_NEAR(s[0], 1.6, 0.01);
  EXPECT_NEAR(s[1], 1.0, 0.01);
  EXPECT_NEAR(s[2], 1.3, 0.01);
  e.channels = 1;
  e.sigma_px = {1.2, 1.2, 1.2};
  const auto g = psfSigmaFromJson(toJson(measureSlantedEdge(renderEdge(e))), "grey.json");
  EXPECT_NEAR(g[0], 1.2, 0.01);
  EXPECT_EQ(g[0], g[2]);
  const auto r = psfSigmaFromJson(nlohmann::json::parse(R"({"resolution": {"psf_sigma_px": {"r": 1.5, "g": 1.1, "b": 1.2}}})"), "r.json");
  EXPECT_EQ(r, (std::array<double, 3>{1.5, 1.1, 1.2}));
  const auto c = psfSigmaFromJson(
      nlohmann::json::parse(R"({"format": "microdome-calibration", "sections": {"resolution": {"psf_sigma_px": [1.4, 0.9, 1.1]}}})"),
      "calibration.json");
  EXPECT_EQ(c, (std::array<double, 3>{1.4, 0.9, 1.1}));
  auto message = [](const char* doc) {
    try {
      psfSigmaFromJson(nlohmann::json::parse(doc), "psf.json");
    } catch (const InputError& ex) {
      return std::string(ex.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{}").find("no PSF"), std::string::npos);
  EXPECT_NE(message(R"({"psf_sigma_px": {"r": 1, "g": "x", "b": 1}})").find("/psf_sigma_px/g"), std::string::npos);
  EXPECT_NE(message(R"({"psf_sigma_px": {"r": 1, "g": 30, "b": 1}})").find("[0, 20]"), std::string::npos);
  EXPECT_NE(message(R"({"psf_sigma_px": {"r": 1, "g": 1}})").find("needs r, g and b"), std::string::npos);
  EXPECT_NE(message(R"({"resolution": {"psf_sigma_px": [1, 2]}})").find("/resolution/psf_sigma_px"), std::string::npos);
  EXPECT_NE(message("{}").find("psf.json"), std::string::npos);
  // A calibration folder stands for its calibration.json.
  const auto dir = std::filesystem::temp_directory_path() / ("md-psf-cal-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "calibration.json") << R"({"format": "microdome-calibration", "sections": {"resolution": {"psf_sigma_px": [1.3, 1.2, 1.1]}}})";
  EXPECT_EQ(readPsfSigmaFile(dir), (std::array<double, 3>{1.3, 1.2, 1.1}));
  EXPECT_EQ(readPsfSigmaFile(dir / "calibration.json"), (std::array<double, 3>{1.3, 1.2, 1.1}));
  std::filesystem::remove_all(dir);
}
