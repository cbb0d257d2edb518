// The mosaic plan (core/mosaic/plan.hpp): geometry, coverage, visiting order, focus maps, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "core/mosaic/mosaic.hpp"
#include "core/mosaic/plan.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::mosaic;

namespace {

PlanOptions rectOptions(double x0, double y0, double x1, double y1) {
  PlanOptions o;
  o.region = Region::rect(x0, y0, x1, y1);
  o.field_w = 512;
  o.field_h = 384;
  o.pitch_um = 0.62;
  o.overlap = 0.2;
  return o;
}

cv::Rect2d fieldOf(const Tile& t, const PlanOptions& o) {
  const double fw = o.field_w * o.pitch_um / 1000, fh = o.field_h * o.pitch_um / 1000;
  return {t.x_mm - fw / 2, t.y_mm - fh / 2, fw, fh};
}

const Tile* at(const Plan& p, int row, int col) {
  for (const auto& t : p.tiles)
    if (t.row == row && t.col == col) return &t;
  return nullptr;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(MosaicPlan, NeighboursOverlapByTheAskedFractionInPixels) {
  const PlanOptions o = rectOptions(-1.0, -0.6, 1.3, 0.9);  // 2.3 x 1.5 mm
  const Plan p = makePlan(o);
  // 512 px x 0.62 = 0.31744 mm field, step 0.8 of it: columns = ceil((2.3 - 0.31744) / 0.253952) + 1 = 9.
  EXPECT_EQ(p.cols, 9);
  EXPECT_EQ(p.rows, int(std::ceil((1.5 - 0.23808) / (0.8 * 0.23808))) + 1);
  EXPECT_EQ(int(p.tiles.size()), p.rows * p.cols);
  const CanvasGeometry cg = canvasGeometry(p.tiles, o.field_w, o.field_h, o.pitch_um);
  for (int r = 0; r < p.rows; ++r)
    for (int c = 0; c < p.cols; ++c) {
      const Tile* t = at(p, r, c);
      ASSERT_NE(t, nullptr);
      if (c + 1 < p.cols) {
        const cv::Point2d a = cg.nominalOffset(*t), b = cg.nominalOffset(*at(p, r, c + 1));
        EXPECT_NEAR(a.x + o.field_w - b.x, 0.2 * 512, 1e-6);  // overlap in px: 102.4
        EXPECT_NEAR(a.y, b.y, 1e-9);
      }
      if (r + 1 < p.rows) {
        const cv::Point2d a = cg.nominalOffset(*t), b = cg.nominalOffset(*at(p, r + 1, c));
        EXPECT_NEAR(a.y + o.field_h - b.y, 0.2 * 384, 1e-6);  // rows grow down: row r+1 is lower
        EXPECT_LT(at(p, r + 1, c)->y_mm, t->y_mm);
      }
    }
  // The grid is centred on the region and covers it; one column fewer would not.
  const cv::Rect2d b = o.region.bounds();
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const auto& t : p.tiles) {
    const cv::Rect2d f = fieldOf(t, o);
    x0 = std::min(x0, f.x);
    x1 = std::max(x1, f.x + f.width);
    y0 = std::min(y0, f.y);
    y1 = std::max(y1, f.y + f.height);
  }
  EXPECT_LE(x0, b.x);
  EXPECT_GE(x1, b.x + b.width);
  EXPECT_LE(y0, b.y);
  EXPECT_GE(y1, b.y + b.height);
  EXPECT_NEAR((x0 + x1) / 2, b.x + b.width / 2, 1e-12);
  EXPECT_LT((p.cols - 1) * p.step_x_mm, b.width);  // cols-1 tiles span less than the region
  // Canvas: the union of the fields in px.
  EXPECT_EQ(cg.width, int(std::ceil((x1 - x0) * 1000 / o.pitch_um - 1e-6)));
  EXPECT_NEAR(cg.nominalOffset(*at(p, 0, 0)).x, 0.0, 1e-9);
  EXPECT_NEAR(cg.nominalOffset(*at(p, 0, 0)).y, 0.0, 1e-9);
  // Stage position <-> canvas offset round trip.
  const cv::Point2d back = cg.stagePosition_mm(cg.nominalOffset(*at(p, 2, 3)));
  EXPECT_NEAR(back.x, at(p, 2, 3)->x_mm, 1e-12);
  EXPECT_NEAR(back.y, at(p, 2, 3)->y_mm, 1e-12);
  std::set<std::string> ids;
  for (const auto& t : p.tiles) ids.insert(t.id);
  EXPECT_EQ(ids.size(), p.tiles.size());
  EXPECT_TRUE(ids.count("r00c00") && ids.count("r00c08"));
}

TEST(MosaicPlan, PolygonTilesCoverItAndEveryKeptFieldOverlapsIt) {
  // An L-shaped outline (mm): the plan keeps only tiles touching it.
  PlanOptions o = rectOptions(0, 0, 1, 1);
  o.region = Region::polygon({{0, 0}, {2.4, 0}, {2.4, 0.8}, {0.9, 0.8}, {0.9, 2.0}, {0, 2.0}});
  const Plan p = makePlan(o);
  ASSERT_LT(int(p.tiles.size()), p.rows * p.cols);  // the L's empty corner needs no tiles
  for (const auto& t : p.tiles) EXPECT_GT(o.region.overlapArea(fieldOf(t, o)), 0.0) << t.id;
  // Every point of the polygon lies in some kept field.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(0, 2.4), uy(0, 2.0);
  int inside = 0;
  for (int i = 0; i < 4000; ++i) {
    const cv::Point2d q(ux(rng), uy(rng));
    if (!o.region.contains(q)) continue;
    ++inside;
    bool covered = false;
    for (const auto& t : p.tiles) covered = covered || fieldOf(t, o).contains(q);
    EXPECT_TRUE(covered) << q;
  }
  EXPECT_GT(inside, 1500);
  // The grid cells left out do not touch the polygon.
  const double fw = o.field_w * o.pitch_um / 1000, fh = o.field_h * o.pitch_um / 1000;
  const cv::Rect2d b = o.region.bounds();
  const double gx0 = b.x + b.width / 2 - (p.cols - 1) * p.step_x_mm / 2, gy0 = b.y + b.height / 2 + (p.rows - 1) * p.step_y_mm / 2;
  int leftOut = 0;
  for (int r = 0; r < p.rows; ++r)
    for (int c = 0; c < p.cols; ++c)
      if (!at(p, r, c)) {
        ++leftOut;
        const cv::Rect2d f(gx0 + c * p.step_x_mm - fw / 2, gy0 - r * p.step_y_mm - fh / 2, fw, fh);
        EXPECT_LE(o.region.overlapArea(f), 1e-12);
      }
  EXPECT_EQ(leftOut, p.rows * p.cols - int(p.tiles.size()));
  EXPECT_NEAR(o.region.area_mm2(), 2.4 * 0.8 + 0.9 * 1.2, 1e-12);
}

TEST(MosaicPlan, SerpentineRowsAndShorterOrTheSameAfterTwoOpt) {
  PlanOptions o = rectOptions(0, 0, 1, 1);
  o.region = Region::polygon({{0, 0}, {2.4, 0}, {2.4, 0.8}, {0.9, 0.8}, {0.9, 2.0}, {0, 2.0}});
  o.order = VisitOrder::Serpentine;
  const Plan s = makePlan(o);
  // Serpentine: rows top to bottom, alternating direction.
  for (size_t i = 1; i < s.tiles.size(); ++i) {
    const Tile &a = s.tiles[i - 1], &b = s.tiles[i];
    EXPECT_LE(a.row, b.row);
    if (a.row == b.row) {
      EXPECT_EQ(b.col - a.col, a.row % 2 == 0 ? 1 : -1) << a.id << " -> " << b.id;
    }
  }
  EXPECT_NEAR(s.travel_mm, travelLength(s.tiles), 1e-12);
  EXPECT_NEAR(s.travel_mm, s.serpentine_travel_mm, 1e-12);
  o.order = VisitOrder::Shortest;
  const Plan q = makePlan(o);
  EXPECT_EQ(q.tiles.size(), s.tiles.size());
  EXPECT_LE(q.travel_mm, s.travel_mm + 1e-12);
  EXPECT_NEAR(q.serpentine_travel_mm, s.travel_mm, 1e-12);
  EXPECT_EQ(q.tiles.front().id, s.tiles.front().id);  // the path starts where the serpentine does
  // 2-opt untangles a shuffled path: points on a line end up in order (travel = the span).
  std::vector<Tile> line;
  for (int i = 0; i < 12; ++i) line.push_back({"t" + std::to_string(i), 0, i, double(i), 0.0, 0.0});
  std::mt19937 rng(3);
  std::shuffle(line.begin() + 1, line.end(), rng);
  std::swap(*std::find_if(line.begin(), line.end(), [](const Tile& t) { return t.col == 0; }), line.front());
  const double before = travelLength(line);
  improveOrder2Opt(line);
  EXPECT_GT(before, 11.0);
  EXPECT_NEAR(travelLength(line), 11.0, 1e-12);
  // A ring-shaped region with a hole, where serpentine rows jump across: 2-opt is strictly shorter.
  o.region = Region::polygon({{0, 0}, {3, 0}, {3, 3}, {0, 3}, {0, 2.2}, {2.2, 2.2}, {2.2, 0.8}, {0, 0.8}});
  o.order = VisitOrder::Shortest;
  const Plan ring = makePlan(o);
  EXPECT_LT(ring.travel_mm, ring.serpentine_travel_mm);
}

TEST(MosaicPlan, FocusMapInterpolatesAKnownPlane) {
  auto plane = [](double x, double y) { return 12.5 + 3.0 * x - 7.25 * y; };
  PlanOptions o = rectOptions(-1, -1, 1, 1);
  o.focus.mode = FocusSpec::Mode::Map;
  for (auto xy : {cv::Point2d(-1, -1), cv::Point2d(1, -0.8), cv::Point2d(0.9, 1), cv::Point2d(-0.7, 0.95)})
    o.focus.points.push_back({xy.x, xy.y, plane(xy.x, xy.y)});
  const Plan p = makePlan(o);  // 4 points: the least-squares plane
  for (const auto& t : p.tiles) EXPECT_NEAR(t.z_um, plane(t.x_mm, t.y_mm), 1e-9) << t.id;
  // A plane with measurement noise: least squares, not interpolation (residuals spread).
  FocusSpec noisy = o.focus;
  noisy.points[0].z_um += 1.0;
  EXPECT_GT(std::abs(focusAt(noisy, -1, -1) - plane(-1, -1)), 0.1);
  EXPECT_LT(std::abs(focusAt(noisy, -1, -1) - plane(-1, -1)), 0.9);
  // Thin-plate spline (6+ points): exact at the points and exact for a plane.
  FocusSpec tps;
  tps.mode = FocusSpec::Mode::Map;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 8; ++i) {
    const double x = u(rng), y = u(rng);
    tps.points.push_back({x, y, plane(x, y)});
  }
  EXPECT_NEAR(focusAt(tps, 0.33, -0.41), plane(0.33, -0.41), 1e-8);
  tps.points[3].z_um += 5;  // a bump: honoured at its point
  EXPECT_NEAR(focusAt(tps, tps.points[3].x_mm, tps.points[3].y_mm), tps.points[3].z_um, 1e-8);
  // Inverse distance with 2 points: exact at both, between them in the middle.
  FocusSpec idw;
  idw.mode = FocusSpec::Mode::Map;
  idw.points = {{0, 0, 10}, {1, 0, 20}};
  EXPECT_NEAR(focusAt(idw, 0, 0), 10, 1e-12);
  EXPECT_NEAR(focusAt(idw, 0.5, 0), 15, 1e-12);
  // Fixed and autofocus: the one Z.
  FocusSpec fixed;
  fixed.z_um = -40;
  EXPECT_EQ(focusAt(fixed, 3, 3), -40);
  // Collinear points leave a plane undetermined.
  FocusSpec line;
  line.mode = FocusSpec::Mode::Map;
  line.points = {{0, 0, 1}, {1, 1, 2}, {2, 2, 3}};
  EXPECT_NE(errorOf([&] { focusAt(line, 0, 1); }).find("lie on one line"), std::string::npos);
}

TEST(MosaicPlan, BadInputIsRefusedNamingWhatAndWhere) {
  // Beyond the stage's travel (25 mm Zaber stage: -12.5 .. 12.5 mm).
  std::string e = errorOf([] { makePlan(rectOptions(10, 0, 14, 1)); });
  EXPECT_NE(e.find("beyond the stage's travel"), std::string::npos) << e;
  EXPECT_NE(e.find("tile r"), std::string::npos) << e;
  EXPECT_NE(e.find("12.500"), std::string::npos) << e;
  PlanOptions t = rectOptions(10, 0, 14, 1);
  t.travel = {0, 50, 0, 50};  // a rig with a longer stage
  EXPECT_NO_THROW(makePlan(t));
  // Too small an overlap: says how many px it is.
  PlanOptions o = rectOptions(0, 0, 1, 1);
  o.overlap = 0.05;
  e = errorOf([&] { makePlan(o); });
  EXPECT_NE(e.find("too small to register"), std::string::npos) << e;
  EXPECT_NE(e.find("19.2 px"), std::string::npos) << e;  // 0.05 x 384
  o.overlap = 0.2;
  o.field_w = o.field_h = 128;  // 25.6 px < 32 px
  e = errorOf([&] { makePlan(o); });
  EXPECT_NE(e.find("25.6 px"), std::string::npos) << e;
  EXPECT_NE(e.find("0.250"), std::string::npos) << e;  // the overlap that would do
  o.overlap = 0.25;
  EXPECT_NO_THROW(makePlan(o));
  // Empty regions.
  e = errorOf([] { makePlan(rectOptions(1, 0, 1, 2)); });
  EXPECT_NE(e.find("is empty"), std::string::npos) << e;
  PlanOptions p = rectOptions(0, 0, 1, 1);
  p.region = Region::polygon({{0, 0}, {1, 0}});
  e = errorOf([&] { makePlan(p); });
  EXPECT_NE(e.find("at least 3 points, got 2"), std::string::npos) << e;
  // A bow tie crosses itself: named edges and the crossing point.
  p.region = Region::polygon({{0, 0}, {1, 1}, {1, 0}, {0, 1}});
  e = errorOf([&] { makePlan(p); });
  EXPECT_NE(e.find("intersects itself"), std::string::npos) << e;
  EXPECT_NE(e.find("(0.500, 0.500)"), std::string::npos) << e;
  p.region = Region::polygon({{0, 0}, {1, 0}, {2, 0}});
  e = errorOf([&] { makePlan(p); });
  EXPECT_NE(e.find("folds back"), std::string::npos) << e;
  p.region = Region::polygon({{0, 0}, {1, 0}, {1, 1}, {std::nan(""), 1}});
  e = errorOf([&] { makePlan(p); });
  EXPECT_NE(e.find("point 4 is not a finite number"), std::string::npos) << e;
  // A focus map without points.
  p = rectOptions(0, 0, 1, 1);
  p.focus.mode = FocusSpec::Mode::Map;
  e = errorOf([&] { makePlan(p); });
  EXPECT_NE(e.find("at least one measured point"), std::string::npos) << e;
}
