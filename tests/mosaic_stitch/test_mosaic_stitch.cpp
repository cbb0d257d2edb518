// Stitching (core/mosaic/stitch.hpp): registration of overlapping tiles against known fractional
// offsets, rejected pairs, too small overlaps, feathered blending without seams, holes for missing
// tiles, one global integration against the truth. Synthetic tiles are windows of one large relief
// resampled at their true offsets; the end-to-end check on a simulated mosaic is in
// test_mosaic_stitch_e2e.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "core/height/height.hpp"
#include "core/mosaic/stitch.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::mosaic;

namespace {

constexpr double kPitch = 0.62;

// A smooth relief (µm) of random bumps and a texture for the all-on image, on W x H px.
struct World {
  cv::Mat height_um, albedo;
};

World makeWorld(int W, int H, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  World w;
  w.height_um = cv::Mat(H, W, CV_32F, cv::Scalar(0));
  for (int k = 0; k < 60; ++k) {
    const double cx = U(rng) * W, cy = U(rng) * H, r = 6 + 20 * U(rng), a = (U(rng) - 0.4) * 3.0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const double d2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (r * r);
        if (d2 < 9) w.height_um.at<float>(y, x) += float(a * std::exp(-d2));
      }
  }
  cv::Mat noise(H, W, CV_32F);
  cv::randu(noise, 0, 1);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::normalize(noise, noise, 0.3, 1.0, cv::NORM_MINMAX);
  w.albedo = noise;
  return w;
}

// dst(u) = src(u + t): the window of `src` whose top-left is at t.
cv::Mat window(const cv::Mat& src, cv::Point2d t, cv::Size size) {
  cv::Mat out;
  cv::warpAffine(src, out, cv::Matx23d(1, 0, -t.x, 0, 1, -t.y), size, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

// Lambertian grey of the relief under a light from the upper left.
cv::Mat shade(const cv::Mat& normals, const cv::Mat& albedo) {
  cv::Mat g(normals.size(), CV_32F);
  const cv::Vec3f l = cv::normalize(cv::Vec3f(-0.4f, 0.3f, 0.87f));
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) g.at<float>(r, c) = albedo.at<float>(r, c) * std::max(0.f, normals.at<cv::Vec3f>(r, c).dot(l)) * 1000.f;
  return g;
}

struct Synthetic {
  std::vector<StitchTile> tiles;
  std::vector<cv::Point2d> truth;
  std::vector<cv::Mat> tile_height;
  World world;
  cv::Size canvas;
};

// rows x cols tiles of `tile` px with `overlap` px between neighbours; stage error up to `err` px.
Synthetic makeMosaic(int rows, int cols, int tile, int overlap, double err, unsigned seed, double normal_noise = 0.0) {
  Synthetic s;
  const int step = tile - overlap;
  const cv::Size canvas(step * (cols - 1) + tile, step * (rows - 1) + tile);
  s.canvas = canvas;
  const int margin = 16;  // the world extends beyond the canvas so that shifted tiles stay inside it
  s.world = makeWorld(canvas.width + 2 * margin, canvas.height + 2 * margin, seed);
  std::mt19937 rng(seed + 1);
  std::uniform_real_distribution<double> E(-err, err);
  std::normal_distribution<double> G(0, normal_noise);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      StitchTile t;
      t.row = r;
      t.col = c;
      t.id = "r0" + std::to_string(r) + "c0" + std::to_string(c);
      t.size = cv::Size(tile, tile);
      // fractional nominal offsets, as a stage position in mm gives
      t.nominal_px = cv::Point2d(c * step + 0.3, r * step + 0.45);
      const cv::Point2d truth = t.nominal_px + cv::Point2d(E(rng), E(rng));
      s.truth.push_back(truth);
      const cv::Point2d w = truth + cv::Point2d(margin, margin);
      const cv::Mat h = window(s.world.height_um, w, t.size);
      s.tile_height.push_back(h);
      t.normals = height::normalsFromHeight(h, kPitch);
      if (normal_noise > 0) {
        for (int y = 0; y < tile; ++y)
          for (int x = 0; x < tile; ++x) {
            cv::Vec3f& n = t.normals.at<cv::Vec3f>(y, x);
            n += cv::Vec3f(float(G(rng)), float(G(rng)), 0.f);
            n = cv::normalize(n);
          }
      }
      t.albedo = window(s.world.albedo, w, t.size);
      cv::cvtColor(t.albedo, t.albedo, cv::COLOR_GRAY2RGB);
      t.grey = shade(height::normalsFromHeight(h, kPitch), window(s.world.albedo, w, t.size));
      s.tiles.push_back(t);
    }
  return s;
}

// The truth on the canvas (the world without its margin).
cv::Mat canvasTruth(const Synthetic& s) { return window(s.world.height_um, cv::Point2d(16, 16), s.canvas); }

}  // namespace

TEST(MosaicStitch, RegistersFractionalOffsetsWithinTarget) {
  const Synthetic s = makeMosaic(3, 3, 96, 24, 3.0, 7);
  const TileRegistration reg = registerTiles(s.tiles);
  EXPECT_EQ(reg.accepted, 12) << "3x3 tiles have 12 neighbour pairs";
  EXPECT_TRUE(reg.warnings.empty());
  // Against the truth after removing the unobservable mean shift.
  cv::Point2d mean(0, 0);
  for (size_t i = 0; i < s.tiles.size(); ++i) mean += s.truth[i] - reg.offsets[i];
  mean *= 1.0 / double(s.tiles.size());
  double sum = 0, mx = 0, stageMax = 0;
  for (size_t i = 0; i < s.tiles.size(); ++i) {
    const cv::Point2d e = reg.offsets[i] + mean - s.truth[i];
    sum += std::hypot(e.x, e.y);
    mx = std::max(mx, std::hypot(e.x, e.y));
    const cv::Point2d es = s.tiles[i].nominal_px - s.truth[i];
    stageMax = std::max(stageMax, std::hypot(es.x, es.y));
  }
  std::printf("registration 3x3 of 96 px, 24 px overlap: mean %.3f px, max %.3f px (stage error up to %.2f px), "
              "pair residuals mean %.3f max %.3f px\n",
              sum / 9, mx, stageMax, reg.mean_residual_px, reg.max_residual_px);
  EXPECT_LE(mx, 0.2);
  EXPECT_GT(stageMax, 1.0) << "the test must start from a stage error the registration has to correct";
  // The stage prior keeps the mean where the stage put it.
  cv::Point2d meanNominal(0, 0), meanReg(0, 0);
  for (size_t i = 0; i < s.tiles.size(); ++i) meanNominal += s.tiles[i].nominal_px, meanReg += reg.offsets[i];
  EXPECT_NEAR(meanNominal.x, meanReg.x, 1e-6);
  EXPECT_NEAR(meanNominal.y, meanReg.y, 1e-6);
}

TEST(MosaicStitch, UncorrelatedOverlapIsRejectedAndNamed) {
  Synthetic s = makeMosaic(1, 3, 96, 24, 2.0, 11);
  // The right-hand tile shows something else entirely.
  cv::randu(s.tiles[2].grey, 0, 1000);
  const TileRegistration reg = registerTiles(s.tiles);
  ASSERT_EQ(reg.pairs.size(), 2u);
  EXPECT_TRUE(reg.pairs[0].accepted);
  EXPECT_FALSE(reg.pairs[1].accepted);
  bool named = false, placed = false;
  for (const auto& w : reg.warnings) {
    named = named || (w.find("r00c01 / r00c02") != std::string::npos);
    placed = placed || (w.find("tile r00c02 has no registered overlap") != std::string::npos);
  }
  EXPECT_TRUE(named) << "the warning names the rejected pair";
  EXPECT_TRUE(placed) << "the warning says the tile stays at its stage position";
  EXPECT_NEAR(reg.offsets[2].x, s.tiles[2].nominal_px.x, 0.05);
}

TEST(MosaicStitch, DepartureBeyondTheBoundIsRejected) {
  Synthetic s = makeMosaic(1, 2, 96, 32, 0.0, 12);
  // The stage says tile 1 sits 6 px further right than it was captured.
  s.tiles[1].nominal_px.x += 6;
  RegisterOptions o;
  o.max_departure_px = 3;
  const TileRegistration reg = registerTiles(s.tiles, o);
  ASSERT_EQ(reg.pairs.size(), 1u);
  EXPECT_FALSE(reg.pairs[0].accepted);
  EXPECT_NE(reg.pairs[0].note.find("departs from the stage's by"), std::string::npos) << reg.pairs[0].note;
  EXPECT_NEAR(reg.pairs[0].measured.x - reg.pairs[0].nominal.x, -6.0, 0.2);
  o.max_departure_px = 10;
  const TileRegistration ok = registerTiles(s.tiles, o);
  EXPECT_TRUE(ok.pairs[0].accepted);
  EXPECT_NEAR(ok.offsets[1].x - ok.offsets[0].x, s.truth[1].x - s.truth[0].x, 0.1);
}

TEST(MosaicStitch, TooSmallOverlapIsAClearError) {
  const Synthetic s = makeMosaic(1, 2, 96, 6, 0.0, 13);
  try {
    registerTiles(s.tiles);
    FAIL() << "a 6 px overlap was accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("r00c00 and r00c01"), std::string::npos) << m;
    EXPECT_NE(m.find("overlap by 6.0 px"), std::string::npos) << m;
  }
}

TEST(MosaicStitch, BlendedNormalsHaveNoSeamAndMissingTileIsAHole) {
  Synthetic s = makeMosaic(2, 2, 96, 24, 2.5, 21, 0.01);
  const TileRegistration reg = registerTiles(s.tiles);
  const Blended b = blendTiles(s.tiles, reg.offsets, s.canvas);
  // Normals against the truth's (at the truth's registration shift).
  cv::Point2d shift(0, 0);
  for (size_t i = 0; i < s.tiles.size(); ++i) shift += s.truth[i] - reg.offsets[i];
  shift *= 0.25;
  const cv::Mat truthN = height::normalsFromHeight(window(s.world.height_um, cv::Point2d(16, 16) + shift, s.canvas), kPitch);
  cv::Mat inner;
  cv::erode(b.mask, inner, cv::Mat(), cv::Point(-1, -1), 3);
  double seamSum = 0, offSum = 0;
  long seamN = 0, offN = 0;
  const int step = 96 - 24;
  for (int r = 0; r < s.canvas.height; ++r)
    for (int c = 0; c < s.canvas.width; ++c) {
      if (!inner.at<uchar>(r, c)) continue;
      const double d = std::acos(std::clamp(double(b.normals.at<cv::Vec3f>(r, c).dot(truthN.at<cv::Vec3f>(r, c))), -1.0, 1.0)) * 180 / CV_PI;
      const bool seam = (c >= step && c < 96) || (r >= step && r < 96);
      (seam ? seamSum : offSum) += d;
      (seam ? seamN : offN) += 1;
      EXPECT_NEAR(cv::norm(b.normals.at<cv::Vec3f>(r, c)), 1.0, 1e-5);
    }
  std::printf("blended normals: mean error %.3f deg in overlaps, %.3f deg elsewhere\n", seamSum / seamN, offSum / offN);
  EXPECT_LT(seamSum / seamN, offSum / offN * 1.1) << "the overlaps are no worse than the rest (noise averages there)";
  EXPECT_LT(offSum / offN, 1.0);
  // Tiles moved by the stage error leave at most a few px of the canvas border uncovered; nothing inside.
  const cv::Rect interior(4, 4, s.canvas.width - 8, s.canvas.height - 8);
  EXPECT_EQ(cv::countNonZero(b.mask(interior) == 0), 0);
  EXPECT_LT(b.hole_pixels, 4 * (s.canvas.width + s.canvas.height));
  EXPECT_FALSE(b.albedo.empty());

  // Tile r01c01 missing: its own area is a hole, the rest is covered.
  Synthetic m = s;
  m.tiles[3].normals.release();
  m.tiles[3].grey.release();
  m.tiles[3].albedo.release();
  const TileRegistration reg2 = registerTiles(m.tiles);
  EXPECT_EQ(reg2.accepted, 2);
  const Blended h = blendTiles(m.tiles, reg2.offsets, m.canvas);
  EXPECT_GT(h.hole_pixels, 60 * 60);
  EXPECT_EQ(h.mask.at<uchar>(m.canvas.height - 5, m.canvas.width - 5), 0) << "inside the missing tile";
  EXPECT_EQ(h.mask.at<uchar>(5, 5), 255);
  EXPECT_EQ(h.tiles_covering.at<uchar>(5, 5), 1);
  EXPECT_EQ(h.tiles_covering.at<uchar>(50, 80), 2);
}

TEST(MosaicStitch, FeatherWeightsFollowTheMask) {
  cv::Mat mask(20, 30, CV_8U, cv::Scalar(255));
  mask(cv::Rect(10, 5, 4, 4)).setTo(0);
  const cv::Mat w = featherWeights(mask.size(), mask);
  EXPECT_FLOAT_EQ(w.at<float>(0, 15), 1.f);     // at the border
  EXPECT_FLOAT_EQ(w.at<float>(6, 11), 0.f);     // an invalid pixel
  EXPECT_GT(w.at<float>(15, 25), 4.f);
  EXPECT_THROW(featherWeights(cv::Size(10, 10), mask), InputError);
}

TEST(MosaicStitch, GlobalHeightsHaveNoSeamStepAndBeatOneTile) {
  const Synthetic s = makeMosaic(2, 3, 96, 24, 2.5, 31, 0.01);
  const TileRegistration reg = registerTiles(s.tiles);
  const Blended b = blendTiles(s.tiles, reg.offsets, s.canvas);
  height::IntegrateOptions io;
  io.pitch_um = kPitch;
  io.mask = b.mask;
  const cv::Mat h = height::integrateNormals(b.normals, io);
  StitchTruth truth;
  truth.offsets = s.truth;
  truth.height_um = canvasTruth(s);
  truth.tile_height_um = s.tile_height;
  std::vector<cv::Mat> own;
  for (const auto& t : s.tiles) {
    height::IntegrateOptions to;
    to.pitch_um = kPitch;
    own.push_back(height::integrateNormals(t.normals, to));
  }
  const StitchAccuracy a = evaluateStitch(s.tiles, reg, b, h, truth, own);
  std::printf("heights 2x3 of 96 px: registration mean %.3f max %.3f px; height rms %.3f um of %.2f um relief; "
              "seam step rms %.4f um (control %.4f, %lld samples); seam band rms %.4f vs off-seam %.4f um; "
              "per tile: own %.4f um, stitched footprint %.4f um\n",
              a.registration_mean_px, a.registration_max_px, a.height_rms_um, a.relief_um, a.seam_step_rms_um,
              a.control_step_rms_um, a.seam_samples, a.seam_band_rms_um, a.off_seam_rms_um, a.tile_own_rms_um,
              a.stitched_footprint_rms_um);
  EXPECT_EQ(a.tiles_compared, 6);
  EXPECT_LE(a.registration_max_px, 0.2);
  ASSERT_TRUE(a.has_heights);
  EXPECT_GT(a.seam_samples, 300);
  EXPECT_LE(a.seam_step_rms_um, 0.1);
  EXPECT_LE(a.stitched_footprint_rms_um, a.tile_own_rms_um * 1.05);
  EXPECT_EQ(a.tiles_height_compared, 6);
  EXPECT_GT(a.relief_um, 2.0);
}
