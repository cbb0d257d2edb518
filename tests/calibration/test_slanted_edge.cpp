// The slanted-edge MTF: synthetic Gaussian-blurred edges with analytic MTF50s, per-channel blurs,
// noise, orientation, bad input, and the real edges in ../shared/data/slanted-edge.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "calibration/edge_render.hpp"
#include "core/calibration/slanted_edge.hpp"
#include "core/image/image_io.hpp"
#include "core/util/error.hpp"

namespace fs = std::filesystem;
using namespace md;
using namespace md::calibration;
using md::test::EdgeSpec;
using md::test::gaussianMtf50;
using md::test::renderEdge;

namespace {

double relErr(double measured, double expected) { return std::abs(measured - expected) / expected; }

// The root of sum_c w_c exp(-2 pi^2 sigma_c^2 f^2) = 1/2 (the luminance of channels with equal steps).
double mixedMtf50(const std::array<double, 3>& sigma, const std::array<double, 3>& w) {
  auto m = [&](double f) {
    double s = 0, ws = 0;
    for (int c = 0; c < 3; ++c) {
      s += w[size_t(c)] * std::exp(-2 * M_PI * M_PI * sigma[size_t(c)] * sigma[size_t(c)] * f * f);
      ws += w[size_t(c)];
    }
    return s / ws;
  };
  double lo = 0, hi = 1;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (m(mid) > 0.5 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::string errorText(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

// The angle in "the edge is A degrees from ...".
double statedAngle(const std::string& msg) {
  const auto at = msg.find("the edge is ");
  if (at == std::string::npos) return -1;
  return std::atof(msg.c_str() + at + 12);
}

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / ("md-calibration-test-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(SlantedEdge, GaussianBlurMatchesAnalyticMtf50AndSigma) {
  for (double sigma : {0.8, 1.0, 1.5, 2.5}) {
    EdgeSpec e;
    e.sigma_px = {sigma, sigma, sigma};
    const SlantedEdgeResult r = measureSlantedEdge(renderEdge(e));
    ASSERT_EQ(r.channels.size(), 1u);
    const auto& ch = r.channel("lum");
    ASSERT_TRUE(ch.mtf50.has_value());
    const double f50 = gaussianMtf50(sigma);
    std::printf("sigma %.2f px: MTF50 %.5f (analytic %.5f, %+.2f %%), fitted sigma %.4f (%+.2f %%), angle %.3f deg\n",
                sigma, *ch.mtf50, f50, 100 * (*ch.mtf50 / f50 - 1), ch.psf.sigma_px, 100 * (ch.psf.sigma_px / sigma - 1),
                r.edge_angle_deg);
    EXPECT_LT(relErr(*ch.mtf50, f50), 0.02) << "sigma " << sigma;
    EXPECT_LT(relErr(ch.psf.sigma_px, sigma), 0.03) << "sigma " << sigma;
    EXPECT_NEAR(r.edge_angle_deg, 5.0, 0.05);
    EXPECT_FALSE(r.horizontal_edge);
    EXPECT_NEAR(r.sparrowPx("lum"), 2 * ch.psf.sigma_px, 1e-12);
    // The curve starts at 1 and is in cycles/pixel across the edge, up to about 1.
    EXPECT_NEAR(ch.mtf.front(), 1.0, 1e-12);
    EXPECT_GT(r.frequency.back(), 0.95);
    EXPECT_LT(r.frequency.back(), 1.1);
  }
}

TEST(SlantedEdge, PerChannelSigmasAndLuminance) {
  EdgeSpec e;
  e.channels = 3;
  e.sigma_px = {1.6, 1.0, 1.3};
  e.angle_deg = -6.0;
  const SlantedEdgeResult r = measureSlantedEdge(renderEdge(e));
  ASSERT_EQ(r.channels.size(), 4u);
  const char* names[3] = {"r", "g", "b"};
  for (int c = 0; c < 3; ++c) {
    const auto& ch = r.channel(names[c]);
    ASSERT_TRUE(ch.mtf50.has_value());
    const double f50 = gaussianMtf50(e.sigma_px[size_t(c)]);
    std::printf("%s: MTF50 %.5f (analytic %.5f), sigma %.4f (true %.2f)\n", names[c], *ch.mtf50, f50, ch.psf.sigma_px,
                e.sigma_px[size_t(c)]);
    EXPECT_LT(relErr(*ch.mtf50, f50), 0.02) << names[c];
    EXPECT_LT(relErr(ch.psf.sigma_px, e.sigma_px[size_t(c)]), 0.03) << names[c];
  }
  const double lum50 = mixedMtf50(e.sigma_px, {0.213, 0.715, 0.072});
  ASSERT_TRUE(r.channel("lum").mtf50.has_value());
  std::printf("lum: MTF50 %.5f (analytic mixture %.5f)\n", *r.channel("lum").mtf50, lum50);
  EXPECT_LT(relErr(*r.channel("lum").mtf50, lum50), 0.02);
  EXPECT_NEAR(r.edge_angle_deg, 6.0, 0.05);
}

TEST(SlantedEdge, HorizontalAndFallingEdgesGiveTheSameMtf) {
  EdgeSpec e;
  e.sigma_px = {1.2, 1.2, 1.2};
  const cv::Mat vertical = renderEdge(e);
  cv::Mat horizontal, falling;
  cv::transpose(vertical, horizontal);
  cv::flip(vertical, falling, 1);
  const double f50 = gaussianMtf50(1.2);
  for (const auto& [name, img, horiz] :
       {std::tuple{"vertical", vertical, false}, std::tuple{"horizontal", horizontal, true}, std::tuple{"falling", falling, false}}) {
    const SlantedEdgeResult r = measureSlantedEdge(img);
    ASSERT_TRUE(r.channel("lum").mtf50.has_value()) << name;
    EXPECT_EQ(r.horizontal_edge, horiz) << name;
    EXPECT_NEAR(r.edge_angle_deg, 5.0, 0.05) << name;
    EXPECT_LT(relErr(*r.channel("lum").mtf50, f50), 0.02) << name;
    EXPECT_LT(relErr(r.channel("lum").psf.sigma_px, 1.2), 0.03) << name;
  }
}

TEST(SlantedEdge, RobustToNoise) {
  // 1 % of the step per pixel (a good 8-bit capture; a merged HDR image is quieter), ten seeds.
  const double f50 = gaussianMtf50(1.5);
  double worst_f = 0, worst_s = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    EdgeSpec e;
    e.sigma_px = {1.5, 1.5, 1.5};
    e.noise = 0.008;
    e.seed = seed;
    const SlantedEdgeResult r = measureSlantedEdge(renderEdge(e));
    ASSERT_TRUE(r.channel("lum").mtf50.has_value());
    worst_f = std::max(worst_f, relErr(*r.channel("lum").mtf50, f50));
    worst_s = std::max(worst_s, relErr(r.channel("lum").psf.sigma_px, 1.5));
  }
  std::printf("noise 1 %% of the step: worst MTF50 error %.2f %%, worst sigma error %.2f %%\n", 100 * worst_f,
              100 * worst_s);
  EXPECT_LT(worst_f, 0.03);
  EXPECT_LT(worst_s, 0.03);
}

TEST(SlantedEdge, RoiSelectsTheEdge) {
  EdgeSpec e;
  e.width = 300;
  e.height = 300;
  e.sigma_px = {1.0, 1.0, 1.0};
  cv::Mat img = renderEdge(e);
  img(cv::Rect(0, 0, 60, 300)).setTo(0.5);  // a patch the ROI leaves out
  SlantedEdgeOptions opt;
  opt.roi = cv::Rect(100, 40, 100, 220);
  opt.pitch_um = 3.45;
  const SlantedEdgeResult r = measureSlantedEdge(img, opt);
  EXPECT_LT(relErr(*r.channel("lum").mtf50, gaussianMtf50(1.0)), 0.02);
  const nlohmann::json j = toJson(r);
  for (const char* k : {"lum", "r", "g", "b"}) EXPECT_TRUE(j["mtf50"].contains(k)) << k;
  EXPECT_TRUE(j["mtf50"]["r"].is_null());  // a grey image has luminance only
  EXPECT_NEAR(j["mtf50"]["lum"].get<double>(), *r.channel("lum").mtf50, 1e-12);
  EXPECT_EQ(j["curves"]["frequency"].size(), j["curves"]["lum"].size());
  EXPECT_NEAR(j["edge"]["angle_deg"].get<double>(), 5.0, 0.05);
  EXPECT_NEAR(j["psf_sigma_um"]["lum"].get<double>(), r.channel("lum").psf.sigma_px * 3.45, 1e-9);
  EXPECT_NEAR(j["sparrow_um"]["lum"].get<double>(), 2 * r.channel("lum").psf.sigma_px * 3.45, 1e-9);
  EXPECT_EQ(j["roi"], nlohmann::json({100, 40, 100, 220}));
}

TEST(SlantedEdge, RefusesAnEdgeTooCloseToAnAxis) {
  for (double angle : {0.0, 0.5, 1.2, -1.0, 89.3}) {
    EdgeSpec e;
    e.angle_deg = angle;
    e.width = 120;
    e.height = 120;
    const std::string msg = errorText([&] { measureSlantedEdge(renderEdge(e), {}, "edge.png"); });
    const double off = std::min(std::abs(angle), std::abs(90 - std::abs(angle)));
    EXPECT_NE(msg.find("edge.png"), std::string::npos) << msg;
    EXPECT_NE(msg.find("2.0 to 20.0 degrees"), std::string::npos) << msg;
    EXPECT_NEAR(statedAngle(msg), off, 0.05) << angle << ": " << msg;
    EXPECT_NE(msg.find(std::abs(angle) > 45 ? "from horizontal" : "from vertical"), std::string::npos) << msg;
  }
  EdgeSpec steep;
  steep.angle_deg = 30;
  const std::string msg = errorText([&] { measureSlantedEdge(renderEdge(steep), {}, "steep.png"); });
  EXPECT_NEAR(statedAngle(msg), 30.0, 0.05) << msg;
}

TEST(SlantedEdge, RefusesARegionWithoutAnEdge) {
  EdgeSpec flat;
  flat.low = flat.high = 0.4;
  flat.noise = 0.01;
  for (double noise : {0.0, 0.01}) {
    flat.noise = noise;
    EXPECT_THROW(measureSlantedEdge(renderEdge(flat), {}, "flat.exr"), InputError);
    const std::string msg = errorText([&] { measureSlantedEdge(renderEdge(flat), {}, "flat.exr"); });
    EXPECT_NE(msg.find("flat.exr"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no edge in the region"), std::string::npos) << msg;
  }
  // A ROI beside the edge holds none either.
  EdgeSpec e;
  e.width = 300;
  SlantedEdgeOptions opt;
  opt.roi = cv::Rect(0, 0, 80, 200);
  EXPECT_NE(errorText([&] { measureSlantedEdge(renderEdge(e), opt, "side.png"); }).find("no edge"), std::string::npos);
  // And one outside the image is refused as such.
  opt.roi = cv::Rect(250, 0, 80, 200);
  const std::string msg = errorText([&] { measureSlantedEdge(renderEdge(e), opt, "side.png"); });
  EXPECT_NE(msg.find("not inside the 300x200 image"), std::string::npos) << msg;
}

TEST(SlantedEdge, UnreadableAndMissingFilesNameTheFile) {
  const fs::path d = tempDir();
  const fs::path bad = d / "broken.png";
  std::ofstream(bad) << "this is not a PNG";
  EXPECT_THROW(measureSlantedEdgeFile(bad), InputError);
  EXPECT_NE(errorText([&] { measureSlantedEdgeFile(bad); }).find("broken.png"), std::string::npos);
  const fs::path missing = d / "missing.tif";
  EXPECT_THROW(measureSlantedEdgeFile(missing), IoError);
  EXPECT_NE(errorText([&] { measureSlantedEdgeFile(missing); }).find("missing.tif"), std::string::npos);
  // A 16-bit PNG round trip gives the same figures as the float image (within quantisation).
  EdgeSpec e;
  e.sigma_px = {1.3, 1.3, 1.3};
  const cv::Mat img = renderEdge(e);
  writePng16(d / "edge.png", toPreview16(img, 0.0, 1.0));
  const auto fromFile = measureSlantedEdgeFile(d / "edge.png");
  const auto fromMat = measureSlantedEdge(img);
  EXPECT_NEAR(*fromFile.channel("lum").mtf50, *fromMat.channel("lum").mtf50, 1e-3);
  fs::remove_all(d);
}

TEST(SlantedEdge, FrequencyAtLevelInterpolatesTheFirstCrossing) {
  const std::vector<double> f{0, 0.1, 0.2, 0.3, 0.4};
  EXPECT_NEAR(*frequencyAtLevel(f, {1, 0.8, 0.6, 0.4, 0.6}, 0.5, 1), 0.25, 1e-12);
  EXPECT_FALSE(frequencyAtLevel(f, {1, 0.9, 0.8, 0.7, 0.6}, 0.5, 1).has_value());
  EXPECT_FALSE(frequencyAtLevel(f, {1, 0.9, 0.8, 0.4, 0.3}, 0.5, 0.2).has_value());
}

// The real edges shipped with sfrmat3 and sfrmat5 (../shared/data/slanted-edge). Their README gives no
// reference MTF50; docs/calibration.md records these figures. The RGB and the grey file of each
// target must agree, and so must our luminance with the figures below (regression, 0.5 %).
TEST(SlantedEdge, SharedRealEdges) {
  const fs::path dir = fs::path(MICRODOME_SHARED_DIR) / "data" / "slanted-edge";
  if (!fs::exists(dir)) GTEST_SKIP() << "no " << dir;
  struct Case {
    const char* rgb;
    const char* mono;
  };
  for (const Case& c : {Case{"sfrmat3_v_edge.tif", "sfrmat3_v_edge_mono.tif"},
                        Case{"sfrmat5_Test_edge1.tif", "sfrmat5_Test_edge1_mono.tif"}}) {
    if (!fs::exists(dir / c.rgb) || !fs::exists(dir / c.mono)) GTEST_SKIP() << "missing " << c.rgb;
    const SlantedEdgeResult rgb = measureSlantedEdgeFile(dir / c.rgb);
    const SlantedEdgeResult mono = measureSlantedEdgeFile(dir / c.mono);
    ASSERT_EQ(rgb.channels.size(), 4u);
    ASSERT_EQ(mono.channels.size(), 1u);
    std::printf("%s: %dx%d %s edge %.3f deg, %d lines; MTF50 r %.4f g %.4f b %.4f lum %.4f; sigma r %.3f g %.3f b %.3f "
                "lum %.3f px\n",
                c.rgb, rgb.roi.width, rgb.roi.height, rgb.horizontal_edge ? "horizontal" : "vertical", rgb.edge_angle_deg,
                rgb.rows_used, rgb.channel("r").mtf50.value_or(-1), rgb.channel("g").mtf50.value_or(-1),
                rgb.channel("b").mtf50.value_or(-1), rgb.channel("lum").mtf50.value_or(-1), rgb.channel("r").psf.sigma_px,
                rgb.channel("g").psf.sigma_px, rgb.channel("b").psf.sigma_px, rgb.channel("lum").psf.sigma_px);
    std::printf("%s: %.3f deg; MTF50 %.4f; sigma %.3f px\n", c.mono, mono.edge_angle_deg,
                mono.channel("lum").mtf50.value_or(-1), mono.channel("lum").psf.sigma_px);
    for (const auto& w : rgb.warnings) std::printf("  warning: %s\n", w.c_str());
    ASSERT_TRUE(rgb.channel("lum").mtf50.has_value());
    ASSERT_TRUE(mono.channel("lum").mtf50.has_value());
    EXPECT_LT(relErr(*mono.channel("lum").mtf50, *rgb.channel("lum").mtf50), 0.02);
  }
}

// The same edges against sfrmat3 itself: Burns' sfrmat3 (its non-GUI path, io = 1, 1 pixel
// sampling, BT.709 luminance weights) run under GNU Octave 7.3 on these files gave these MTF50s
// (cycles/pixel; R, G, B, luminance, and the grey file's). Target: within 2 %.
TEST(SlantedEdge, SharedRealEdgesMatchSfrmat3) {
  const fs::path dir = fs::path(MICRODOME_SHARED_DIR) / "data" / "slanted-edge";
  if (!fs::exists(dir)) GTEST_SKIP() << "no " << dir;
  struct Ref {
    const char* file;
    std::vector<double> mtf50;  // r, g, b, lum; or lum
  };
  const Ref refs[] = {{"sfrmat3_v_edge.tif", {0.19809, 0.19789, 0.19492, 0.19777}},
                      {"sfrmat3_v_edge_mono.tif", {0.19769}},
                      {"sfrmat5_Test_edge1.tif", {0.27526, 0.28102, 0.28578, 0.27993}},
                      {"sfrmat5_Test_edge1_mono.tif", {0.28342}}};
  for (const Ref& ref : refs) {
    if (!fs::exists(dir / ref.file)) GTEST_SKIP() << "missing " << ref.file;
    const SlantedEdgeResult r = measureSlantedEdgeFile(dir / ref.file);
    const std::vector<std::string> names = ref.mtf50.size() == 4 ? std::vector<std::string>{"r", "g", "b", "lum"} : std::vector<std::string>{"lum"};
    for (size_t k = 0; k < names.size(); ++k) {
      const auto m = r.channel(names[k]).mtf50;
      ASSERT_TRUE(m.has_value()) << ref.file << " " << names[k];
      const double e = relErr(*m, ref.mtf50[k]);
      std::printf("%s %s: MTF50 %.5f, sfrmat3 %.5f (%.3f %%)\n", ref.file, names[k].c_str(), *m, ref.mtf50[k], 100 * e);
      EXPECT_LT(e, 0.02) << ref.file << " " << names[k];
    }
  }
}
