#include "core/mosaic/plan.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/util/error.hpp"

namespace md::mosaic {

namespace {

std::string fmt(double v, int prec = 3) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}
std::string pt(cv::Point2d p) { return "(" + fmt(p.x) + ", " + fmt(p.y) + ")"; }

double cross(cv::Point2d a, cv::Point2d b) { return a.x * b.y - a.y * b.x; }

double polygonArea(const std::vector<cv::Point2d>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

// Proper or touching intersection of segments ab and cd; the crossing point in `at`.
bool segmentsIntersect(cv::Point2d a, cv::Point2d b, cv::Point2d c, cv::Point2d d, cv::Point2d& at) {
  const cv::Point2d r = b - a, s = d - c;
  const double den = cross(r, s);
  const double scale = std::max({std::abs(r.x), std::abs(r.y), std::abs(s.x), std::abs(s.y), 1e-300});
  if (std::abs(den) <= 1e-12 * scale * scale) {
    // Parallel: overlapping collinear segments count as an intersection.
    if (std::abs(cross(c - a, r)) > 1e-12 * scale * scale) return false;
    const double rr = r.dot(r);
    if (rr <= 0) return false;
    const double t0 = (c - a).dot(r) / rr, t1 = (d - a).dot(r) / rr;
    if (std::max(t0, t1) < 0 || std::min(t0, t1) > 1) return false;
    at = a + r * std::clamp(std::max(0.0, std::min(t0, t1)), 0.0, 1.0);
    return true;
  }
  const double t = cross(c - a, s) / den, u = cross(c - a, r) / den;
  if (t < 0 || t > 1 || u < 0 || u > 1) return false;
  at = a + r * t;
  return true;
}

// Sutherland-Hodgman: the part of polygon `poly` inside the axis-aligned rectangle (a convex clip window).
std::vector<cv::Point2d> clipToRect(std::vector<cv::Point2d> poly, const cv::Rect2d& r) {
  auto clip = [&](auto inside, auto intersect) {
    std::vector<cv::Point2d> out;
    for (size_t i = 0; i < poly.size(); ++i) {
      const cv::Point2d cur = poly[i], prev = poly[(i + poly.size() - 1) % poly.size()];
      const bool ci = inside(cur), pi = inside(prev);
      if (ci) {
        if (!pi) out.push_back(intersect(prev, cur));
        out.push_back(cur);
      } else if (pi) {
        out.push_back(intersect(prev, cur));
      }
    }
    poly = std::move(out);
  };
  const double x0 = r.x, x1 = r.x + r.width, y0 = r.y, y1 = r.y + r.height;
  auto atX = [](double x) {
    return [x](cv::Point2d p, cv::Point2d q) { return cv::Point2d(x, p.y + (q.y - p.y) * (x - p.x) / (q.x - p.x)); };
  };
  auto atY = [](double y) {
    return [y](cv::Point2d p, cv::Point2d q) { return cv::Point2d(p.x + (q.x - p.x) * (y - p.y) / (q.y - p.y), y); };
  };
  clip([&](cv::Point2d p) { return p.x >= x0; }, atX(x0));
  if (poly.empty()) return poly;
  clip([&](cv::Point2d p) { return p.x <= x1; }, atX(x1));
  if (poly.empty()) return poly;
  clip([&](cv::Point2d p) { return p.y >= y0; }, atY(y0));
  if (poly.empty()) return poly;
  clip([&](cv::Point2d p) { return p.y <= y1; }, atY(y1));
  return poly;
}

bool finite(cv::Point2d p) { return std::isfinite(p.x) && std::isfinite(p.y); }

}  // namespace

std::string tileId(int row, int col, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "r%0*dc%0*d", digits, row, digits, col);
  return b;
}

// ------------------------------------------------------------------ Region

Region Region::rect(double x0, double y0, double x1, double y1) {
  Region r;
  r.kind = Kind::Rect;
  r.points_mm = {{x0, y0}, {x1, y1}};
  return r;
}

Region Region::polygon(std::vector<cv::Point2d> v) {
  Region r;
  r.kind = Kind::Polygon;
  r.points_mm = std::move(v);
  return r;
}

std::vector<cv::Point2d> Region::outline() const {
  if (kind == Kind::Polygon) return points_mm;
  if (points_mm.size() != 2) return {};
  const cv::Point2d a = points_mm[0], b = points_mm[1];
  return {{a.x, a.y}, {b.x, a.y}, {b.x, b.y}, {a.x, b.y}};
}

cv::Rect2d Region::bounds() const {
  const auto o = outline();
  if (o.empty()) return {};
  double x0 = o[0].x, x1 = o[0].x, y0 = o[0].y, y1 = o[0].y;
  for (const auto& p : o) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

double Region::area_mm2() const { return std::abs(polygonArea(outline())); }

bool Region::contains(cv::Point2d p) const {
  const auto o = outline();
  bool in = false;
  for (size_t i = 0, j = o.size() - 1; i < o.size(); j = i++) {
    if ((o[i].y > p.y) != (o[j].y > p.y) && p.x < (o[j].x - o[i].x) * (p.y - o[i].y) / (o[j].y - o[i].y) + o[i].x) in = !in;
  }
  return in;
}

double Region::overlapArea(const cv::Rect2d& r) const {
  // Clipping a simple polygon (convex or not) to a convex window gives a polygon (possibly with
  // degenerate bridges along the window's edges) whose signed area is the intersection's.
  return std::abs(polygonArea(clipToRect(outline(), r)));
}

void Region::validate(const std::string& where) const {
  for (size_t i = 0; i < points_mm.size(); ++i)
    if (!finite(points_mm[i]))
      throw InputError(where, "region", "point " + std::to_string(i + 1) + " is not a finite number");
  if (kind == Kind::Rect) {
    if (points_mm.size() != 2) throw InputError(where, "region", "a rectangle needs two corners x0,y0,x1,y1");
    const cv::Point2d a = points_mm[0], b = points_mm[1];
    if (!(b.x > a.x) || !(b.y > a.y))
      throw InputError(where, "region",
                       "the rectangle " + fmt(a.x) + "," + fmt(a.y) + "," + fmt(b.x) + "," + fmt(b.y) +
                           " mm is empty (x1 must exceed x0 and y1 exceed y0)");
    return;
  }
  const auto& p = points_mm;
  if (p.size() < 3)
    throw InputError(where, "region", "a polygon needs at least 3 points, got " + std::to_string(p.size()));
  const size_t n = p.size();
  for (size_t i = 0; i < n; ++i)
    if (p[i] == p[(i + 1) % n])
      throw InputError(where, "region",
                       "polygon points " + std::to_string(i + 1) + " and " + std::to_string((i + 1) % n + 1) +
                           " are the same point " + pt(p[i]) + " mm");
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      const cv::Point2d a = p[i], b = p[(i + 1) % n], c = p[j], d = p[(j + 1) % n];
      cv::Point2d at;
      if (adjacent) {
        // Neighbouring edges share one vertex; folding back along each other is a crossing too.
        const cv::Point2d shared = (j == i + 1) ? b : a;
        const cv::Point2d u = (j == i + 1) ? a - b : b - a, w = (j == i + 1) ? d - c : c - d;
        if (std::abs(cross(u, w)) <= 1e-12 * std::max(1.0, u.dot(u) + w.dot(w)) && u.dot(w) > 0)
          throw InputError(where, "region",
                           "the polygon folds back on itself at point " + pt(shared) + " mm (edges " +
                               std::to_string(i + 1) + " and " + std::to_string(j + 1) + " overlap)");
        continue;
      }
      if (segmentsIntersect(a, b, c, d, at))
        throw InputError(where, "region",
                         "the polygon intersects itself: edge " + std::to_string(i + 1) + " " + pt(a) + "-" + pt(b) +
                             " crosses edge " + std::to_string(j + 1) + " " + pt(c) + "-" + pt(d) + " at " + pt(at) +
                             " mm");
    }
  if (area_mm2() <= 0) throw InputError(where, "region", "the polygon encloses no area");
}

Json Region::toJson() const {
  if (kind == Kind::Rect) {
    const cv::Point2d a = points_mm.at(0), b = points_mm.at(1);
    return {{"kind", "rect"}, {"rect_mm", {a.x, a.y, b.x, b.y}}};
  }
  Json pts = Json::array();
  for (const auto& p : points_mm) pts.push_back({p.x, p.y});
  return {{"kind", "polygon"}, {"points_mm", pts}};
}

Region Region::fromJson(const JsonRef& j) {
  j.requireObject();
  const std::string k = j["kind"].str();
  if (k == "rect") {
    const auto v = j["rect_mm"].numbers();
    if (v.size() != 4) j["rect_mm"].fail("expected [x0, y0, x1, y1]");
    return rect(v[0], v[1], v[2], v[3]);
  }
  if (k == "polygon") {
    const JsonRef pts = j["points_mm"];
    pts.requireArray();
    std::vector<cv::Point2d> v;
    for (size_t i = 0; i < pts.size(); ++i) {
      const auto xy = pts[i].numbers();
      if (xy.size() != 2) pts[i].fail("expected [x, y]");
      v.push_back({xy[0], xy[1]});
    }
    return polygon(std::move(v));
  }
  j["kind"].fail("expected \"rect\" or \"polygon\", got \"" + k + "\"");
}

// ------------------------------------------------------------------ order, focus names

std::string visitOrderName(VisitOrder o) { return o == VisitOrder::Serpentine ? "serpentine" : "shortest"; }

VisitOrder visitOrderFromName(const std::string& n) {
  if (n == "serpentine") return VisitOrder::Serpentine;
  if (n == "shortest") return VisitOrder::Shortest;
  throw InputError("mosaic plan", "order", "expected serpentine or shortest, got \"" + n + "\"");
}

std::string focusModeName(FocusSpec::Mode m) {
  switch (m) {
    case FocusSpec::Mode::Fixed: return "fixed";
    case FocusSpec::Mode::Map: return "map";
    case FocusSpec::Mode::Autofocus: return "autofocus";
  }
  return "fixed";
}

FocusSpec::Mode focusModeFromName(const std::string& n) {
  if (n == "fixed") return FocusSpec::Mode::Fixed;
  if (n == "map") return FocusSpec::Mode::Map;
  if (n == "autofocus") return FocusSpec::Mode::Autofocus;
  throw InputError("mosaic plan", "focus", "expected fixed, map or autofocus, got \"" + n + "\"");
}

void FocusSpec::validate(const std::string& where) const {
  if (!std::isfinite(z_um)) throw InputError(where, "focus", "z_um is not a finite number");
  if (method != "auto" && method != "plane" && method != "idw" && method != "tps")
    throw InputError(where, "focus", "method must be auto, plane, idw or tps, got \"" + method + "\"");
  if (mode != Mode::Map) return;
  if (points.empty()) throw InputError(where, "focus", "a focus map needs at least one measured point x,y,z");
  for (size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (!std::isfinite(p.x_mm) || !std::isfinite(p.y_mm) || !std::isfinite(p.z_um))
      throw InputError(where, "focus", "focus point " + std::to_string(i + 1) + " is not finite");
    for (size_t k = 0; k < i; ++k)
      if (points[k].x_mm == p.x_mm && points[k].y_mm == p.y_mm)
        throw InputError(where, "focus",
                         "focus points " + std::to_string(k + 1) + " and " + std::to_string(i + 1) + " are at the same place " +
                             pt({p.x_mm, p.y_mm}) + " mm");
  }
  const size_t n = points.size();
  const std::string m = method == "auto" ? (n == 1 ? "const" : n == 2 ? "idw" : n <= 5 ? "plane" : "tps") : method;
  if ((m == "plane" || m == "tps") && n < 3)
    throw InputError(where, "focus", "a " + m + " focus map needs at least 3 points, got " + std::to_string(n));
  if (m == "plane" || m == "tps") {
    // Collinear points leave the plane undetermined.
    double best = 0;
    for (size_t i = 1; i < n; ++i)
      for (size_t k = i + 1; k < n; ++k)
        best = std::max(best, std::abs(cross(cv::Point2d(points[i].x_mm - points[0].x_mm, points[i].y_mm - points[0].y_mm),
                                             cv::Point2d(points[k].x_mm - points[0].x_mm, points[k].y_mm - points[0].y_mm))));
    if (best < 1e-9)
      throw InputError(where, "focus", "the focus points lie on one line: a " + m + " through them is undetermined; add a point off the line");
  }
}

Json FocusSpec::toJson() const {
  Json j = {{"mode", focusModeName(mode)}, {"z_um", z_um}};
  if (mode == Mode::Map) {
    Json pts = Json::array();
    for (const auto& p : points) pts.push_back({{"x_mm", p.x_mm}, {"y_mm", p.y_mm}, {"z_um", p.z_um}});
    j["points"] = pts;
    j["method"] = method;
  }
  return j;
}

FocusSpec FocusSpec::fromJson(const JsonRef& j) {
  j.requireObject();
  FocusSpec f;
  f.mode = focusModeFromName(j["mode"].str());
  f.z_um = j.numOr("z_um", 0.0);
  f.method = j.strOr("method", "auto");
  if (j.has("points")) {
    const JsonRef pts = j["points"];
    pts.requireArray();
    for (size_t i = 0; i < pts.size(); ++i)
      f.points.push_back({pts[i]["x_mm"].num(), pts[i]["y_mm"].num(), pts[i]["z_um"].num()});
  }
  return f;
}

double focusAt(const FocusSpec& f, double x, double y) {
  if (f.mode != FocusSpec::Mode::Map) return f.z_um;
  f.validate();
  const auto& P = f.points;
  const size_t n = P.size();
  const std::string m = f.method == "auto" ? (n == 1 ? "const" : n == 2 ? "idw" : n <= 5 ? "plane" : "tps") : f.method;
  if (m == "const") return P[0].z_um;
  if (m == "idw") {
    // Inverse distance (power 2); exact at the points.
    double ws = 0, zs = 0;
    for (const auto& p : P) {
      const double d2 = (p.x_mm - x) * (p.x_mm - x) + (p.y_mm - y) * (p.y_mm - y);
      if (d2 < 1e-18) return p.z_um;
      ws += 1.0 / d2;
      zs += p.z_um / d2;
    }
    return zs / ws;
  }
  // Coordinates relative to the points' centroid (conditioning).
  double mx = 0, my = 0;
  for (const auto& p : P) {
    mx += p.x_mm / double(n);
    my += p.y_mm / double(n);
  }
  if (m == "plane") {
    const Eigen::Index nn = Eigen::Index(n);
    Eigen::MatrixXd A(nn, 3);
    Eigen::VectorXd b(nn);
    for (size_t i = 0; i < n; ++i) {
      A(Eigen::Index(i), 0) = P[i].x_mm - mx;
      A(Eigen::Index(i), 1) = P[i].y_mm - my;
      A(Eigen::Index(i), 2) = 1.0;
      b(Eigen::Index(i)) = P[i].z_um;
    }
    const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
    return c(0) * (x - mx) + c(1) * (y - my) + c(2);
  }
  // Thin-plate spline: z = sum w_i U(|p - p_i|) + a0 + a1 x + a2 y, U(r) = r^2 log r; exact at the points.
  const auto U = [](double r2) { return r2 <= 0 ? 0.0 : 0.5 * r2 * std::log(r2); };
  const Eigen::Index N = Eigen::Index(n);
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(N + 3, N + 3);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(N + 3);
  for (Eigen::Index i = 0; i < N; ++i) {
    const double xi = P[size_t(i)].x_mm - mx, yi = P[size_t(i)].y_mm - my;
    for (Eigen::Index k = 0; k < N; ++k) {
      const double dx = xi - (P[size_t(k)].x_mm - mx), dy = yi - (P[size_t(k)].y_mm - my);
      L(i, k) = U(dx * dx + dy * dy);
    }
    L(i, N) = L(N, i) = 1.0;
    L(i, N + 1) = L(N + 1, i) = xi;
    L(i, N + 2) = L(N + 2, i) = yi;
    rhs(i) = P[size_t(i)].z_um;
  }
  const Eigen::VectorXd w = L.fullPivLu().solve(rhs);
  double z = w(N) + w(N + 1) * (x - mx) + w(N + 2) * (y - my);
  for (Eigen::Index i = 0; i < N; ++i) {
    const double dx = x - P[size_t(i)].x_mm, dy = y - P[size_t(i)].y_mm;
    z += w(i) * U(dx * dx + dy * dy);
  }
  return z;
}

// ------------------------------------------------------------------ travel

void StageTravel::validate(const std::string& where) const {
  if (!std::isfinite(x_min_mm) || !std::isfinite(x_max_mm) || !std::isfinite(y_min_mm) || !std::isfinite(y_max_mm) ||
      !(x_max_mm > x_min_mm) || !(y_max_mm > y_min_mm))
    throw InputError(where, "travel",
                     "the stage's travel must be x_min < x_max and y_min < y_max (mm), got x " + fmt(x_min_mm) + " .. " +
                         fmt(x_max_mm) + ", y " + fmt(y_min_mm) + " .. " + fmt(y_max_mm));
}

Json StageTravel::toJson() const {
  return {{"x_mm", {x_min_mm, x_max_mm}}, {"y_mm", {y_min_mm, y_max_mm}}};
}

StageTravel StageTravel::fromJson(const JsonRef& j) {
  StageTravel t;
  const auto x = j["x_mm"].numbers(), y = j["y_mm"].numbers();
  if (x.size() != 2) j["x_mm"].fail("expected [min, max]");
  if (y.size() != 2) j["y_mm"].fail("expected [min, max]");
  t.x_min_mm = x[0];
  t.x_max_mm = x[1];
  t.y_min_mm = y[0];
  t.y_max_mm = y[1];
  return t;
}

// ------------------------------------------------------------------ options

void PlanOptions::validate(const std::string& where) const {
  if (field_w < 8 || field_h < 8 || field_w > 65536 || field_h > 65536)
    throw InputError(where, "field_px", "the tile size must be 8 .. 65536 px, got " + std::to_string(field_w) + "x" + std::to_string(field_h));
  if (!std::isfinite(pitch_um) || pitch_um <= 0 || pitch_um > 1000)
    throw InputError(where, "pitch_um", "the pixel pitch must be a positive number of µm (at most 1000), got " + fmt(pitch_um));
  if (!std::isfinite(overlap) || overlap >= 0.9)
    throw InputError(where, "overlap", "the overlap must be a fraction of the field below 0.9, got " + fmt(overlap));
  const int smaller = std::min(field_w, field_h);
  const double px = overlap * smaller;
  if (overlap < min_overlap_fraction || px < min_overlap_px) {
    const int need_px = std::max(min_overlap_px, int(std::ceil(min_overlap_fraction * smaller)));
    throw InputError(where, "overlap",
                     "an overlap of " + fmt(overlap, 3) + " is " + fmt(px, 1) + " px of the " + std::to_string(smaller) +
                         " px field: too small to register the tiles (at least " + fmt(100 * min_overlap_fraction, 0) +
                         " % and " + std::to_string(min_overlap_px) + " px are needed: an overlap of " +
                         fmt(double(need_px) / smaller, 3) + " or more)");
  }
  region.validate(where);
  focus.validate(where);
  travel.validate(where);
}

Json PlanOptions::toJson() const {
  return {{"region", region.toJson()},
          {"overlap", overlap},
          {"field_px", {field_w, field_h}},
          {"pitch_um", pitch_um},
          {"order", visitOrderName(order)},
          {"focus", focus.toJson()},
          {"travel", travel.toJson()},
          {"min_overlap_fraction", min_overlap_fraction},
          {"min_overlap_px", min_overlap_px}};
}

PlanOptions PlanOptions::fromJson(const JsonRef& j) {
  j.requireObject();
  PlanOptions o;
  o.region = Region::fromJson(j["region"]);
  o.overlap = j["overlap"].num();
  const JsonRef f = j["field_px"];
  f.requireArray();
  if (f.size() != 2) f.fail("expected [W, H]");
  o.field_w = int(f[0].integer());
  o.field_h = int(f[1].integer());
  o.pitch_um = j["pitch_um"].num();
  try {
    o.order = visitOrderFromName(j["order"].str());
  } catch (const InputError& e) {
    j["order"].fail(e.reason());
  }
  o.focus = FocusSpec::fromJson(j["focus"]);
  if (j.has("travel")) o.travel = StageTravel::fromJson(j["travel"]);
  o.min_overlap_fraction = j.numOr("min_overlap_fraction", o.min_overlap_fraction);
  o.min_overlap_px = int(j.numOr("min_overlap_px", o.min_overlap_px));
  return o;
}

// ------------------------------------------------------------------ planning

double travelLength(const std::vector<Tile>& t) {
  double d = 0;
  for (size_t i = 1; i < t.size(); ++i) d += std::hypot(t[i].x_mm - t[i - 1].x_mm, t[i].y_mm - t[i - 1].y_mm);
  return d;
}

void improveOrder2Opt(std::vector<Tile>& t) {
  const size_t n = t.size();
  if (n < 4) return;
  auto dist = [&](size_t a, size_t b) { return std::hypot(t[a].x_mm - t[b].x_mm, t[a].y_mm - t[b].y_mm); };
  // Open path, first tile fixed: reversing t[i..k] replaces edges (i-1,i) and (k,k+1) by (i-1,k)
  // and (i,k+1); with k the last tile only the first edge changes.
  bool improved = true;
  for (int pass = 0; improved && pass < 1000; ++pass) {
    improved = false;
    for (size_t i = 1; i + 1 < n; ++i)
      for (size_t k = i + 1; k < n; ++k) {
        const double before = dist(i - 1, i) + (k + 1 < n ? dist(k, k + 1) : 0.0);
        const double after = dist(i - 1, k) + (k + 1 < n ? dist(i, k + 1) : 0.0);
        if (after < before - 1e-9) {
          std::reverse(t.begin() + long(i), t.begin() + long(k) + 1);
          improved = true;
        }
      }
  }
}

Plan makePlan(const PlanOptions& o) {
  o.validate();
  Plan p;
  p.options = o;
  const double fw = o.field_w * o.pitch_um / 1000.0, fh = o.field_h * o.pitch_um / 1000.0;
  const double sx = fw * (1 - o.overlap), sy = fh * (1 - o.overlap);
  p.step_x_mm = sx;
  p.step_y_mm = sy;
  const cv::Rect2d b = o.region.bounds();
  // As few columns as cover the box (a tolerance of 1e-9 of a step against rounding).
  auto count = [](double extent, double field, double step) {
    if (extent <= field) return 1;
    return int(std::ceil((extent - field) / step - 1e-9)) + 1;
  };
  const int cols = count(b.width, fw, sx), rows = count(b.height, fh, sy);
  if (double(cols) * rows > 1e6)
    throw InputError("mosaic plan", "region",
                     "the region needs " + std::to_string(cols) + " x " + std::to_string(rows) + " tiles: more than a million");
  p.cols = cols;
  p.rows = rows;
  const int digits = std::max(rows, cols) > 100 ? 3 : 2;
  const double cx = b.x + b.width / 2, cy = b.y + b.height / 2;
  const double x0 = cx - (cols - 1) * sx / 2, yTop = cy + (rows - 1) * sy / 2;
  // Serpentine: even rows left to right, odd rows right to left (row 0 at the top).
  std::vector<Tile> tiles;
  const double minArea = 1e-9 * fw * fh;
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < cols; ++k) {
      const int c = (r % 2 == 0) ? k : cols - 1 - k;
      Tile t;
      t.row = r;
      t.col = c;
      t.id = tileId(r, c, digits);
      t.x_mm = x0 + c * sx;
      t.y_mm = yTop - r * sy;
      const cv::Rect2d field(t.x_mm - fw / 2, t.y_mm - fh / 2, fw, fh);
      if (o.region.kind == Region::Kind::Polygon && o.region.overlapArea(field) <= minArea) continue;
      t.z_um = focusAt(o.focus, t.x_mm, t.y_mm);
      tiles.push_back(t);
    }
  if (tiles.empty()) throw InputError("mosaic plan", "region", "no tile's field overlaps the region");
  p.serpentine_travel_mm = travelLength(tiles);
  if (o.order == VisitOrder::Shortest) improveOrder2Opt(tiles);
  p.travel_mm = travelLength(tiles);
  // Every stage position must be reachable.
  const StageTravel& tr = o.travel;
  for (const auto& t : tiles)
    if (t.x_mm < tr.x_min_mm - 1e-9 || t.x_mm > tr.x_max_mm + 1e-9 || t.y_mm < tr.y_min_mm - 1e-9 || t.y_mm > tr.y_max_mm + 1e-9)
      throw InputError("mosaic plan", "region",
                       "the region lies beyond the stage's travel: tile " + t.id + " needs the stage at (" + fmt(t.x_mm) +
                           ", " + fmt(t.y_mm) + ") mm, the travel is x " + fmt(tr.x_min_mm) + " .. " + fmt(tr.x_max_mm) +
                           ", y " + fmt(tr.y_min_mm) + " .. " + fmt(tr.y_max_mm) + " mm");
  p.tiles = std::move(tiles);
  return p;
}

}  // namespace md::mosaic
