// core/focus: the measures prefer sharp images (with noise and glints); fusion of synthetic stacks
// (all-in-focus quality, sub-step depth, alignment of a magnified and shifted slice); every file
// format; every bad input gets a clear error; the PCB stack from ../shared fuses.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/focus/focus_measure.hpp"
#include "core/focus/fusion.hpp"
#include "core/focus/stack_file.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/util/error.hpp"
#include "focus/focus_test_util.hpp"

using namespace md;
using namespace md::focus;
namespace fs = std::filesystem;

namespace {

cv::Mat grey(const cv::Mat& rgb) {
  cv::Mat g;
  cv::cvtColor(rgb, g, cv::COLOR_RGB2GRAY);
  return g;
}

// A stack of `n` slices of `sharp` whose in-focus slice (fractional) is depth(x) = x / (w - 1) * (n - 1):
// each slice is blurred per pixel by sigma_per_slice * |depth - k|.
std::vector<cv::Mat> rampStack(const cv::Mat& sharp, int n, double sigma_per_slice, cv::Mat* depth) {
  const int w = sharp.cols, h = sharp.rows;
  *depth = cv::Mat(h, w, CV_32F);
  for (int x = 0; x < w; ++x) depth->col(x).setTo(float(double(x) / (w - 1) * (n - 1)));
  std::vector<cv::Mat> levels;  // blurs at 0, 0.25, 0.5, ... slices of defocus
  for (int q = 0; q <= 4 * (n - 1); ++q) levels.push_back(test::blurred(sharp, sigma_per_slice * q / 4.0));
  std::vector<cv::Mat> out;
  for (int k = 0; k < n; ++k) {
    cv::Mat s(h, w, CV_32FC3);
    for (int x = 0; x < w; ++x) {
      const double d = std::abs(depth->at<float>(0, x) - k) * 4.0;
      const int q0 = std::min(int(d), 4 * (n - 1)), q1 = std::min(q0 + 1, 4 * (n - 1));
      const double t = d - q0;
      cv::Mat c = levels[size_t(q0)].col(x) * (1 - t) + levels[size_t(q1)].col(x) * t;
      c.copyTo(s.col(x));
    }
    out.push_back(s);
  }
  return out;
}

std::vector<cv::Mat> to8(const std::vector<cv::Mat>& v) {
  std::vector<cv::Mat> o;
  for (const auto& m : v) {
    cv::Mat b;
    m.convertTo(b, CV_8U, 255.0);
    o.push_back(b);
  }
  return o;
}

template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const md::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FocusMeasure, EveryMeasurePrefersTheSharperImage) {
  const cv::Mat t = grey(test::texture(96, 96, 3));
  cv::RNG rng(7);
  for (Measure m : allMeasures()) {
    double prev = 1e300;
    for (double s : {0.0, 1.0, 2.0, 4.0, 8.0}) {
      cv::Mat b = test::blurred(t, s), noise(b.size(), CV_32F);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, 0.01);
      b += noise;
      // A glint: a small saturated spot, present in every frame.
      cv::circle(b, cv::Point(30, 40), 2, cv::Scalar(20.0), -1);
      const double v = focusMeasure(b, m);
      EXPECT_LT(v, prev) << measureName(m) << " at blur " << s;
      prev = v;
    }
    EXPECT_GT(focusMeasure(t, m, cv::Rect(10, 10, 40, 40)), focusMeasure(test::blurred(t, 2), m, cv::Rect(10, 10, 40, 40)));
  }
  EXPECT_EQ(parseMeasure("brenner"), Measure::Brenner);
  EXPECT_FALSE(parseMeasure("sobel"));
  EXPECT_NE(errorOf([&] { focusMeasure(t, Measure::Tenengrad, cv::Rect(200, 200, 10, 10)); }).find("region"), std::string::npos);
}

TEST(FocusFusion, RampStackIsSharpEverywhereWithSubStepDepth) {
  const cv::Mat sharp = test::texture(160, 120, 11);
  cv::Mat depth;
  const std::vector<cv::Mat> slices = rampStack(sharp, 5, 1.6, &depth);
  const std::vector<double> z{0, 10, 20, 30, 40};
  FuseOptions o;
  o.align = false;
  const FuseResult r = fuseImages(slices, z, o);
  ASSERT_EQ(r.image.size(), sharp.size());
  const double psnr = psnrDb(sharp, r.image);
  double best_single = 0;
  for (const auto& s : slices) best_single = std::max(best_single, psnrDb(sharp, s));
  EXPECT_GT(psnr, 27.0);
  EXPECT_GT(psnr, best_single + 5.0);
  cv::Mat err = r.depth_um - depth * 10.0;
  const cv::Rect inner(8, 8, sharp.cols - 16, sharp.rows - 16);
  const double rmse = std::sqrt(cv::mean(err(inner).mul(err(inner)))[0]);
  EXPECT_LT(rmse, 3.0) << "depth RMSE in um for 10 um steps";
  EXPECT_GT(cv::mean(r.confidence)[0], 0.2);
  // The same through tiles of a few rows: the bands must join without seams.
  FuseOptions t = o;
  t.tile_rows = 16;
  const FuseResult rt = fuseImages(slices, z, t);
  EXPECT_GT(rt.tiles, 3);
  EXPECT_GT(psnrDb(r.image, rt.image), 40.0);
}

TEST(FocusFusion, AlignsAMagnifiedAndShiftedSlice) {
  const cv::Mat sharp = test::texture(200, 160, 5);
  cv::Mat depth;
  std::vector<cv::Mat> slices = rampStack(sharp, 3, 1.5, &depth);
  // Slice 2 seen 1 % larger and shifted by (3, -2) px: reference pixel p is slice pixel 1.01 p + (3, -2)... as warped.
  const double s = 1.01, dx = -2.5, dy = 1.5;
  cv::Mat moved;
  cv::warpAffine(slices[2], moved, cv::Mat(cv::Matx23d(s, 0, dx, 0, s, dy)), slices[2].size(), cv::INTER_CUBIC | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REFLECT);
  slices[2] = moved;
  const FuseResult r = fuseImages(to8(slices), {0, 1, 2});
  ASSERT_EQ(r.alignment.size(), 3u);
  // Reference pixel p shows what slice 2 holds at (p - d) / s.
  // Measured: 0.02 % in scale and 0.02 px at the centre, on a stack whose blur differs across each slice.
  EXPECT_NEAR(r.alignment[2].scale, 1 / s, 0.002);
  const double cx = 0.5 * (sharp.cols - 1), cy = 0.5 * (sharp.rows - 1);
  EXPECT_NEAR(r.alignment[2].scale * cx + r.alignment[2].dx_px, (cx - dx) / s, 0.25);
  EXPECT_NEAR(r.alignment[2].scale * cy + r.alignment[2].dy_px, (cy - dy) / s, 0.25);
  EXPECT_TRUE(r.alignment[0].identity);
  const cv::Rect inner(12, 12, sharp.cols - 24, sharp.rows - 24);
  cv::Mat ref8;
  sharp.convertTo(ref8, CV_8U, 255.0);
  cv::Mat ref;
  ref8.convertTo(ref, CV_32F);
  EXPECT_GT(psnrDb(ref(inner).clone(), r.image(inner).clone()), 26.0);
}

TEST(FocusFusion, ReadsEveryFormatAndWritesThem) {
  const fs::path d = test::focusDir("formats");
  const cv::Mat sharp = test::texture(96, 80, 9);
  cv::Mat depth;
  const auto slices = rampStack(sharp, 4, 1.5, &depth);
  std::vector<fs::path> jpg, png, tif, exr;
  for (size_t k = 0; k < slices.size(); ++k) {
    cv::Mat b8, b16, bgr8, bgr16;
    slices[k].convertTo(b8, CV_8U, 255.0);
    slices[k].convertTo(b16, CV_16U, 65535.0);
    cv::cvtColor(b8, bgr8, cv::COLOR_RGB2BGR);
    cv::cvtColor(b16, bgr16, cv::COLOR_RGB2BGR);
    jpg.push_back(d / ("s" + std::to_string(k) + ".jpg"));
    cv::imwrite(jpg.back().string(), bgr8, {cv::IMWRITE_JPEG_QUALITY, 97});
    png.push_back(d / ("s" + std::to_string(k) + ".png"));
    writePng16(png.back(), b16);
    tif.push_back(d / ("s" + std::to_string(k) + ".tif"));
    cv::imwrite(tif.back().string(), bgr16);
    exr.push_back(d / ("s" + std::to_string(k) + ".exr"));
    ExrWriteOptions eo;
    eo.half = false;
    writeExr(exr.back(), slices[k], eo);
  }
  EXPECT_EQ(readSlice(jpg[0]).depth(), CV_8U);
  EXPECT_EQ(readSlice(png[0]).depth(), CV_16U);
  EXPECT_EQ(readSlice(tif[0]).depth(), CV_16U);
  EXPECT_EQ(readSlice(exr[0]).depth(), CV_32F);
  // The JPEG slices' reference is the sharp image through the same encoder: its 4:2:0 chroma cannot
  // hold this texture's per-pixel colour noise (the sharp image alone comes back at 22 dB).
  cv::Mat sharp_jpeg;
  {
    cv::Mat s8, bgr;
    sharp.convertTo(s8, CV_8U, 255.0);
    cv::cvtColor(s8, bgr, cv::COLOR_RGB2BGR);
    std::vector<uchar> buf;
    cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, 97});
    cv::cvtColor(cv::imdecode(buf, cv::IMREAD_COLOR), bgr, cv::COLOR_BGR2RGB);
    bgr.convertTo(sharp_jpeg, CV_32F, 1.0 / 255.0);
  }
  for (const auto* set : {&jpg, &png, &tif, &exr}) {
    const FuseResult r = fuseFiles(*set, {});
    cv::Mat ref = (set == &jpg ? sharp_jpeg : sharp) * r.white;
    EXPECT_GT(psnrDb(ref, r.image), 27.0) << (*set)[0];
    for (const char* ext : {".png", ".tif", ".exr"}) {
      const fs::path out = d / (std::string("fused") + ext);
      writeFused(out, r);
      const cv::Mat back = readSlice(out);
      EXPECT_EQ(back.size(), sharp.size()) << out;
      EXPECT_EQ(back.channels(), 3) << out;
    }
  }
  fs::remove_all(d);
}

TEST(FocusFusion, BadInputGetsAClearError) {
  const fs::path d = test::focusDir("bad");
  const cv::Mat a = test::texture(64, 64, 1), b = test::texture(80, 64, 2);
  // Different sizes.
  EXPECT_NE(errorOf([&] { fuseImages({a, b}, {}); }).find("images of different sizes"), std::string::npos);
  cv::Mat a8, b8;
  a.convertTo(a8, CV_8U, 255);
  b.convertTo(b8, CV_8U, 255);
  writePng8(d / "a.png", a8);
  writePng8(d / "b.png", b8);
  EXPECT_NE(errorOf([&] { fuseFiles({d / "a.png", d / "b.png"}, {}); }).find("images of different sizes"), std::string::npos);
  // A single image.
  EXPECT_NE(errorOf([&] { fuseFiles({d / "a.png"}, {}); }).find("at least 2 images"), std::string::npos);
  EXPECT_NE(errorOf([&] { fuseImages({a}, {}); }).find("at least 2 images"), std::string::npos);
  // An unreadable file, and a missing one.
  {
    std::ofstream(d / "broken.png") << "not a PNG at all";
  }
  const std::string unreadable = errorOf([&] { fuseFiles({d / "a.png", d / "broken.png"}, {}); });
  EXPECT_NE(unreadable.find("broken.png"), std::string::npos) << unreadable;
  EXPECT_NE(errorOf([&] { fuseFiles({d / "a.png", d / "missing.png"}, {}); }).find("no such file"), std::string::npos);
  // A repeated Z, in memory and in stack.json.
  EXPECT_NE(errorOf([&] { fuseImages({a, a.clone()}, {5.0, 5.0}); }).find("repeated Z"), std::string::npos);
  const Json doc = {{"format", "microdome-focus-stack"}, {"version", 1},
                    {"frames", Json::array({{{"file", "a.png"}, {"z_um", 10}}, {{"file", "b.png"}, {"z_um", 10}}})}};
  EXPECT_NE(errorOf([&] { StackFile::parse(doc, "stack.json"); }).find("repeated Z"), std::string::npos);
  // Not enough overlap to align: two unrelated scenes, and one shifted by most of the frame.
  const cv::Mat other = test::texture(64, 64, 99);
  EXPECT_NE(errorOf([&] { fuseImages({a, other}, {}); }).find("not enough overlap to align"), std::string::npos);
  const cv::Mat big = test::texture(160, 120, 4);
  const cv::Mat left = big(cv::Rect(0, 0, 96, 96)).clone(), right = big(cv::Rect(64, 24, 96, 96)).clone();
  EXPECT_NE(errorOf([&] { fuseImages({left, right}, {}); }).find("not enough overlap to align"), std::string::npos);
  fs::remove_all(d);
}

TEST(FocusFusion, PcbStackFromSharedData) {
  const fs::path dir = fs::path(MICRODOME_SHARED_DIR) / "data/focus-stack-pcb";
  if (!fs::exists(dir / "pcb_001.jpg")) GTEST_SKIP() << "no " << dir << " (../shared is absent)";
  std::vector<fs::path> files;
  for (int i = 1; i <= 7; ++i) files.push_back(dir / ("pcb_00" + std::to_string(i) + ".jpg"));
  const FuseResult r = fuseFiles(files, {});
  ASSERT_EQ(r.image.cols, 2048);
  ASSERT_EQ(r.image.rows, 1536);
  EXPECT_GT(r.tiles, 1);
  const cv::Mat expected = readSlice(dir / "expected.jpg");
  cv::Mat e;
  expected.convertTo(e, CV_32F);
  if (e.size() == r.image.size()) {
    const double psnr = psnrDb(e, r.image);
    RecordProperty("psnr_vs_expected_db", std::to_string(psnr));
    EXPECT_GT(psnr, 25.0);
  }
  // Sharper than every slice (no-reference: mean Tenengrad over the frame).
  const double fused = focusMeasure(grey(r.image), Measure::Tenengrad);
  for (const auto& f : files) {
    cv::Mat s;
    readSlice(f).convertTo(s, CV_32F);
    EXPECT_GT(fused, focusMeasure(grey(s), Measure::Tenengrad)) << f;
  }
}
