// Windows of a larger simulated object (core/sim SampleSpec::object_px) and simulated mosaics
// (core/mosaic/simulate_mosaic.hpp): one object, one rig, tile truth = the object's window.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/image/exr_io.hpp"
#include "core/session/session.hpp"
#include <opencv2/core.hpp>
#include "core/mosaic/simulate_mosaic.hpp"
#include "core/sim/sample.hpp"
#include "core/util/error.hpp"
#include "session/session_fixture.hpp"

using namespace md;
using namespace md::mosaic;
namespace fs = std::filesystem;

namespace {

sim::SampleSpec windowSpec(double ox, double oy, int size = 48, int margin = 0) {
  sim::SampleSpec s;
  s.preset = "coin";
  s.seed = 11;
  s.size = size;
  s.margin_px = margin;
  s.object_px = 160;
  s.origin_px = {ox, oy};
  return s;
}

// Bilinear sample of a CV_32F map at (x, y) (in-range only).
double bilinear(const cv::Mat& m, double x, double y) {
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto v = [&](int r, int c) { return double(m.at<float>(std::clamp(r, 0, m.rows - 1), std::clamp(c, 0, m.cols - 1))); };
  return (1 - fy) * ((1 - fx) * v(y0, x0) + fx * v(y0, x0 + 1)) + fy * ((1 - fx) * v(y0 + 1, x0) + fx * v(y0 + 1, x0 + 1));
}

}  // namespace

TEST(MosaicObject, WindowsOfOneObjectAgreeWhereTheyOverlap) {
  const sim::Sample obj = sim::makeObject(windowSpec(0, 0));
  const int P = obj.spec.margin_px;
  ASSERT_EQ(P, sim::objectPadPx(160));
  ASSERT_EQ(obj.height_um.rows, 160 + 2 * P);
  // At an integer origin the window is the object's crop, exactly (heights and materials).
  const sim::Sample a = sim::makeSample(windowSpec(37, 52, 48, 3));
  const cv::Rect inObj(P + 37 - 3, P + 52 - 3, 54, 54);
  EXPECT_EQ(cv::norm(a.height_um, obj.height_um(inObj), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.material_id, obj.material_id(inObj), cv::NORM_INF), 0.0);
  // Two windows with the same fractional origin agree in their overlap to float precision.
  const sim::Sample b = sim::makeSample(windowSpec(10.3, 5.6));
  const sim::Sample c = sim::makeSample(windowSpec(42.3, 21.6));  // 32 px right, 16 px down of b
  const cv::Mat hb = b.height_um(cv::Rect(32, 16, 16, 32)), hc = c.height_um(cv::Rect(0, 0, 16, 32));
  EXPECT_LT(cv::norm(hb, hc, cv::NORM_INF), 1e-3);
  EXPECT_EQ(cv::norm(b.material_id(cv::Rect(32, 16, 16, 32)), c.material_id(cv::Rect(0, 0, 16, 32)), cv::NORM_INF), 0.0);
  // A fractional window is the object resampled: against bilinear interpolation of the object,
  // the difference is the interpolators' (bicubic vs bilinear) on the coin's relief.
  double sq = 0;
  int n = 0;
  for (int r = 0; r < 48; ++r)
    for (int k = 0; k < 48; ++k) {
      const double d = b.height_um.at<float>(r, k) - bilinear(obj.height_um, P + 10.3 + k, P + 5.6 + r);
      sq += d * d;
      ++n;
    }
  double lo, hi;
  cv::minMaxLoc(obj.height_um, &lo, &hi);
  EXPECT_LT(std::sqrt(sq / n), 0.01 * (hi - lo));
  // The coin is scaled to the object: 160 px of relief like a 160 px field.
  EXPECT_NEAR(obj.stats().max_um - obj.stats().min_um, sim::makeSample("coin", 160, 11).stats().max_um - sim::makeSample("coin", 160, 11).stats().min_um,
              0.25 * (hi - lo));
  // sample.json says where the window lies.
  EXPECT_EQ(b.toJson()["object_px"], 160);
  EXPECT_DOUBLE_EQ(b.toJson()["origin_px"][0].get<double>(), 10.3);
  // Calibration targets are one field.
  sim::SampleSpec bad = windowSpec(0, 0);
  bad.preset = "chrome-ball";
  EXPECT_THROW(sim::makeSample(bad), InputError);
}

TEST(MosaicSimulate, TwoByTwoTilesOfOneObjectWithTheTrueOffsets) {
  mdtest::TempDir t;
  const fs::path dir = t.path / "M";
  MosaicSimOptions o;
  o.preset = "coin";
  o.size = 64;
  o.fields = 2;
  o.overlap = 0.5;  // 32 px: the least that registers
  o.seed = 5;
  o.stage_error_um = 2.0;
  o.sim.point_lights = 6;
  o.sim.plan.sh_patterns = false;
  o.sim.plan.all_on_every = 100;
  o.shadow_margin_px = 10;  // (automatic: 22 px here; fewer pixels to render keep the test short)
  const MosaicSimReport rep = simulateMosaic(dir, o);
  EXPECT_EQ(rep.tiles_total, 4);
  EXPECT_EQ(rep.tiles_simulated, 4);
  EXPECT_EQ(rep.canvas, cv::Size(96, 96));
  EXPECT_EQ(rep.object_px, 96);
  EXPECT_EQ(rep.shadow_margin_px, 10);
  std::printf("2x2 tiles of 64 px: %.2f s, shadow margin %d px\n", rep.seconds, rep.shadow_margin_px);

  const Mosaic m = Mosaic::open(dir, Mosaic::Mode::ReadOnly);
  for (const auto& st : m.status()) EXPECT_EQ(st.state, TileState::Captured) << st.tile.id;
  EXPECT_FALSE(m.calibration().empty());
  EXPECT_NO_THROW(m.validateCalibrations());  // one rig and calibration in every tile

  // tiles.json: planned = the canvas's nominal offsets, true = planned + the stage error in px.
  const auto offs = readTrueOffsets(dir);
  ASSERT_EQ(offs.size(), 4u);
  std::map<std::string, TrueTileOffset> byId;
  double maxErr = 0;
  for (const auto& off : offs) {
    byId[off.id] = off;
    const cv::Point2d nom = m.nominalOffset(m.tile(off.id));
    EXPECT_NEAR(off.planned_px.x, nom.x, 1e-9);
    EXPECT_NEAR(off.planned_px.y, nom.y, 1e-9);
    EXPECT_NEAR(off.true_px.x - off.planned_px.x, off.error_um.x / 0.62, 1e-9);
    EXPECT_NEAR(off.true_px.y - off.planned_px.y, -off.error_um.y / 0.62, 1e-9);
    EXPECT_LE(std::abs(off.error_um.x), 6.0 + 1e-12);
    maxErr = std::max({maxErr, std::abs(off.error_um.x), std::abs(off.error_um.y)});
    // The tile's session is the object's window at the true offset.
    const Session s = Session::open(m.tileSessionPath(off.id), Session::Mode::ReadOnly);
    EXPECT_EQ(s.sample()["object_px"], 96);
    EXPECT_DOUBLE_EQ(s.sample()["origin_px"][0].get<double>(), off.true_px.x);
    EXPECT_DOUBLE_EQ(s.sample()["origin_px"][1].get<double>(), off.true_px.y);
  }
  EXPECT_GT(maxErr, 0.3);  // a real error, fractional px
  EXPECT_NEAR(byId["r01c01"].planned_px.x, 32, 1e-9);

  // Ground truth: every tile's heights are the object's at the true offset. Between tiles (and
  // against the canvas truth) the sample positions differ by fractions of a pixel, so the check
  // interpolates bilinearly; the bound is the interpolation's on this relief.
  const cv::Mat whole = readExr(dir / "ground_truth" / "height_um.exr");
  ASSERT_EQ(whole.size(), cv::Size(96, 96));
  double lo, hi;
  cv::minMaxLoc(whole, &lo, &hi);
  std::map<std::string, cv::Mat> gt;
  for (const auto& [id, off] : byId) {
    gt[id] = readExr(m.tileSessionPath(id) / "ground_truth" / "height_um.exr");
    double sq = 0;
    int n = 0;
    for (int r = 2; r < 62; ++r)
      for (int c = 2; c < 62; ++c) {
        const double d = gt[id].at<float>(r, c) - bilinear(whole, off.true_px.x + c, off.true_px.y + r);
        sq += d * d;
        ++n;
      }
    EXPECT_LT(std::sqrt(sq / n), 0.02 * (hi - lo)) << id;
  }
  // Overlapping tiles agree at the true offsets: r00c00 and r00c01 share 32 columns.
  const TrueTileOffset &A = byId["r00c00"], &B = byId["r00c01"];
  double sq = 0, sqPlanned = 0;
  int n = 0;
  for (int r = 4; r < 60; ++r)
    for (int c = 36; c < 60; ++c) {
      const double bx = A.true_px.x + c - B.true_px.x, by = A.true_px.y + r - B.true_px.y;
      const double d = gt["r00c00"].at<float>(r, c) - bilinear(gt["r00c01"], bx, by);
      const double dp = gt["r00c00"].at<float>(r, c) - bilinear(gt["r00c01"], A.planned_px.x + c - B.planned_px.x,
                                                                  A.planned_px.y + r - B.planned_px.y);
      sq += d * d;
      sqPlanned += dp * dp;
      ++n;
    }
  const double rmsTrue = std::sqrt(sq / n), rmsPlanned = std::sqrt(sqPlanned / n);
  EXPECT_LT(rmsTrue, 0.02 * (hi - lo));
  EXPECT_LT(rmsTrue, 0.5 * rmsPlanned);  // the stage error is real: the planned offsets fit worse
  std::printf("overlap r00c00/r00c01: height RMS at the true offsets %.4f um, at the planned %.4f um (relief %.2f um)\n",
              rmsTrue, rmsPlanned, hi - lo);

  // The pictures agree too: the all-on images of the two tiles (one rig, one object, each its own
  // noise) match in the overlap at the true offsets, to the noise, the near-field lighting's change
  // across the field and the interpolation; at the planned offsets much less. Median relative
  // difference: the coin's polish glints (a few pixels, up to 60x the level) move with the
  // sub-pixel phase at which each tile samples the surface and are left to the median.
  {
    auto grey = [&](const std::string& id) {
      const Session s = Session::open(m.tileSessionPath(id), Session::Mode::ReadOnly);
      cv::Mat g;
      cv::transform(s.readHdr("ALLON_000"), g, cv::Matx13f(1.f / 3, 1.f / 3, 1.f / 3));
      return g;
    };
    const cv::Mat ga = grey("r00c00"), gb = grey("r00c01");
    std::vector<double> dTrue, dPlanned;
    for (int r = 4; r < 60; ++r)
      for (int c = 36; c < 60; ++c) {
        const double va = ga.at<float>(r, c);
        dTrue.push_back(std::abs(std::log(va / bilinear(gb, A.true_px.x + c - B.true_px.x, A.true_px.y + r - B.true_px.y))));
        dPlanned.push_back(
            std::abs(std::log(va / bilinear(gb, A.planned_px.x + c - B.planned_px.x, A.planned_px.y + r - B.planned_px.y))));
      }
    auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    const double relTrue = median(dTrue), relPlanned = median(dPlanned);
    std::printf("overlap r00c00/r00c01: all-on images' median |log ratio| %.4f at the true offsets, %.4f at the planned\n",
                relTrue, relPlanned);
    EXPECT_LT(relTrue, 0.05);
    EXPECT_LT(relTrue, relPlanned);
    EXPECT_GT(relTrue, 0.0);  // each tile has its own noise
  }

  // The journal: each tile started and captured.
  int started = 0, captured = 0;
  for (const auto& e : m.journal()) {
    started += e["event"] == "tile_started";
    captured += e["event"] == "tile_captured";
  }
  EXPECT_EQ(started, 4);
  EXPECT_EQ(captured, 4);

  // Resume: complete tiles are kept; a lost tile is simulated again, identically.
  const cv::Mat before = gt["r01c01"].clone();
  fs::remove_all(m.tileSessionPath("r01c01"));
  const MosaicSimReport again = simulateMosaic(dir, o);
  EXPECT_EQ(again.tiles_simulated, 1);
  EXPECT_EQ(again.tiles_skipped, 3);
  EXPECT_EQ(cv::norm(before, readExr(m.tileSessionPath("r01c01") / "ground_truth" / "height_um.exr"), cv::NORM_INF), 0.0);
  // Another simulation in the same folder is refused.
  MosaicSimOptions other = o;
  other.seed = 6;
  EXPECT_THROW(simulateMosaic(dir, other), InputError);
}
