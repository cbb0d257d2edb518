// Tile registration, feathered blending and the stitch's accuracy figures (stitch.hpp,
// docs/mosaic-stitch.md). Phase correlation and resampling are OpenCV's; the global solve is Eigen's
// sparse Cholesky.
#include "core/mosaic/stitch.hpp"

#include <Eigen/Sparse>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <optional>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <sstream>

#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::mosaic {
namespace {

std::string fmt(double v, int prec = 2) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(prec) << v;
  return o.str();
}

cv::Rect2d nominalRect(const StitchTile& t) { return {t.nominal_px.x, t.nominal_px.y, double(t.size.width), double(t.size.height)}; }

// The grey image phase correlation sees: linear or log, zero mean and unit deviation.
cv::Mat prepare(const cv::Mat& grey, Intensity intensity, double sigma) {
  cv::Mat g;
  if (grey.channels() == 3) cv::cvtColor(grey, g, cv::COLOR_RGB2GRAY);
  else grey.convertTo(g, CV_32F);
  if (g.type() != CV_32F) g.convertTo(g, CV_32F);
  cv::patchNaNs(g, 0.0);
  if (intensity == Intensity::Log) {
    const double m = std::max(1e-12, cv::mean(cv::max(g, 0.0))[0]);
    cv::Mat pos = cv::max(g, 0.0);
    cv::log(pos + 0.01 * m, g);
  }
  if (sigma > 0) cv::GaussianBlur(g, g, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
  cv::Scalar mean, sd;
  cv::meanStdDev(g, mean, sd);
  g = (g - mean[0]) / std::max(sd[0], 1e-12);
  return g;
}

cv::Mat shifted(const cv::Mat& img, cv::Point2d t) {
  // dst(x) = src(x - t)
  const cv::Matx23d m(1, 0, t.x, 0, 1, t.y);
  cv::Mat out;
  cv::warpAffine(img, out, m, img.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

struct Measured { cv::Point2d d; double response = 0, correlation = 0; std::string note; };

// b's offset minus a's from their overlap `ov` (canvas pixels, nominal).
Measured measurePair(const StitchTile& A, const StitchTile& B, const cv::Mat& ga, const cv::Mat& gb, const cv::Rect& ov,
                     const RegisterOptions& opt) {
  // Integer crop origins in each tile; the measured shift is exact whatever the rounding.
  const cv::Point ia(int(std::lround(ov.x - A.nominal_px.x)), int(std::lround(ov.y - A.nominal_px.y)));
  const cv::Point ib(int(std::lround(ov.x - B.nominal_px.x)), int(std::lround(ov.y - B.nominal_px.y)));
  cv::Rect ra(ia, ov.size()), rb(ib, ov.size());
  // Clip both to their tiles with the same size.
  const cv::Rect fa(cv::Point(0, 0), ga.size()), fb(cv::Point(0, 0), gb.size());
  int x0 = std::max({0, -ra.x, -rb.x}), y0 = std::max({0, -ra.y, -rb.y});
  int x1 = std::min({ov.width, fa.width - ra.x, fb.width - rb.x}), y1 = std::min({ov.height, fa.height - ra.y, fb.height - rb.y});
  ra = cv::Rect(ra.x + x0, ra.y + y0, x1 - x0, y1 - y0);
  rb = cv::Rect(rb.x + x0, rb.y + y0, x1 - x0, y1 - y0);
  const cv::Mat ca = prepare(ga(ra), opt.intensity, opt.smooth_px), cb = prepare(gb(rb), opt.intensity, opt.smooth_px);
  cv::Mat win;
  cv::createHanningWindow(win, ca.size(), CV_32F);
  // cb(x) = ca(x - s)  <=>  s = phaseCorrelate(ca, cb)
  double resp = 0;
  cv::Point2d s = cv::phaseCorrelate(ca, cb, win, &resp);
  Measured m;
  if (opt.refine == Refine::PhaseCorrelation)
    for (int k = 0; k < opt.refine_iterations; ++k) {
      // Resample both halves of the way so they carry the same interpolation blur, then measure what is left.
      const cv::Mat a2 = shifted(ca, s * 0.5), b2 = shifted(cb, -s * 0.5);
      double r2 = 0;
      const cv::Point2d r = cv::phaseCorrelate(a2, b2, win, &r2);
      s += r;
      if (std::hypot(r.x, r.y) < 1e-3) break;
    }
  else if (opt.refine == Refine::Ecc) {
    // cb(x + s) = ca(x): ECC's warp maps the template's (ca) coordinates into the input's (cb).
    cv::Mat warp = (cv::Mat_<float>(2, 3) << 1, 0, float(s.x), 0, 1, float(s.y));
    try {
      cv::findTransformECC(ca, cb, warp, cv::MOTION_TRANSLATION,
                           cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6), cv::noArray(), 3);
      const cv::Point2d e(warp.at<float>(0, 2), warp.at<float>(1, 2));
      if (std::hypot(e.x - s.x, e.y - s.y) < 2.0) s = e;
      else m.note = "ECC moved the phase-correlation estimate by more than 2 px: kept the latter";
    } catch (const cv::Exception&) {
      m.note = "ECC did not converge: the phase-correlation estimate is kept";
    }
  }
  m.response = resp;
  {
    // The normalised cross-correlation of the two overlaps aligned by the estimate, away from the
    // borders the resampling extrapolates.
    const cv::Mat a2 = shifted(ca, s * 0.5), b2 = shifted(cb, -s * 0.5);
    const int bx = int(std::ceil(std::abs(s.x) * 0.5)) + 2, by = int(std::ceil(std::abs(s.y) * 0.5)) + 2;
    if (a2.cols > 2 * bx + 4 && a2.rows > 2 * by + 4) {
      const cv::Rect in(bx, by, a2.cols - 2 * bx, a2.rows - 2 * by);
      cv::Mat r;
      cv::matchTemplate(a2(in), b2(in), r, cv::TM_CCOEFF_NORMED);
      m.correlation = r.at<float>(0, 0);
    }
  }
  // cb(u) = canvas(u + ib + t_b), ca(u) = canvas(u + ia + t_a): s = (ia + t_a) - (ib + t_b)
  m.d = cv::Point2d(ra.x - rb.x, ra.y - rb.y) - s;
  return m;
}

}  // namespace

const char* intensityName(Intensity i) { return i == Intensity::Log ? "log" : "linear"; }
const char* refineName(Refine r) { return r == Refine::Ecc ? "ecc" : r == Refine::PhaseCorrelation ? "phase" : "none"; }
Refine parseRefine(const std::string& s) {
  if (s == "none") return Refine::None;
  if (s == "phase") return Refine::PhaseCorrelation;
  if (s == "ecc") return Refine::Ecc;
  throw InputError("", "refine", "expected none, phase or ecc, not '" + s + "'");
}
Intensity parseIntensity(const std::string& s) {
  if (s == "linear") return Intensity::Linear;
  if (s == "log") return Intensity::Log;
  throw InputError("", "intensity", "expected linear or log, not '" + s + "'");
}

void RegisterOptions::validate() const {
  auto bad = [](const char* f, const std::string& why) { throw InputError("stitch options", f, why); };
  if (min_overlap_px < 4) bad("min_overlap_px", "must be at least 4 px");
  if (!(min_response >= 0 && min_response < 1)) bad("min_response", "must be in [0, 1)");
  if (!(min_correlation >= -1 && min_correlation < 1)) bad("min_correlation", "must be in [-1, 1)");
  if (!(max_departure_px > 0)) bad("max_departure_px", "must be positive");
  if (!(smooth_px >= 0 && smooth_px <= 10)) bad("smooth_px", "must be in [0, 10] px");
  if (refine_iterations < 0 || refine_iterations > 20) bad("refine_iterations", "must be in 0..20");
  if (!(pair_sigma_px > 0) || !(prior_sigma_px > 0)) bad("pair_sigma_px", "the sigmas must be positive");
  if (!(outlier_px > 0)) bad("outlier_px", "must be positive");
}

TileRegistration registerTiles(const std::vector<StitchTile>& tiles, const RegisterOptions& opt, const CancelToken* cancel) {
  opt.validate();
  const auto t0 = std::chrono::steady_clock::now();
  TileRegistration R;
  const int N = int(tiles.size());
  R.offsets.resize(N);
  for (int i = 0; i < N; ++i) R.offsets[i] = tiles[i].nominal_px;

  std::vector<cv::Mat> grey(N);
  for (int i = 0; i < N; ++i) {
    if (tiles[i].grey.empty()) continue;
    if (tiles[i].grey.size() != tiles[i].size)
      throw InputError(tiles[i].id, "grey", "the all-on image is " + std::to_string(tiles[i].grey.cols) + "x" +
                                                std::to_string(tiles[i].grey.rows) + " px, the tile " +
                                                std::to_string(tiles[i].size.width) + "x" + std::to_string(tiles[i].size.height));
    grey[i] = tiles[i].grey;
  }

  // Neighbours: one row or one column apart. Their nominal overlap must be large enough to register.
  for (int a = 0; a < N; ++a)
    for (int b = a + 1; b < N; ++b) {
      if (std::abs(tiles[a].row - tiles[b].row) + std::abs(tiles[a].col - tiles[b].col) != 1) continue;
      const cv::Rect2d ra = nominalRect(tiles[a]), rb = nominalRect(tiles[b]);
      const double ox = std::min(ra.x + ra.width, rb.x + rb.width) - std::max(ra.x, rb.x);
      const double oy = std::min(ra.y + ra.height, rb.y + rb.height) - std::max(ra.y, rb.y);
      const bool horizontal = tiles[a].row == tiles[b].row;
      const double across = horizontal ? ox : oy, along = horizontal ? oy : ox;
      if (across < opt.min_overlap_px || along < opt.min_overlap_px)
        throw InputError("tiles " + tiles[a].id + " and " + tiles[b].id, "overlap",
                         "overlap too small to register: the neighbours overlap by " + fmt(std::max(0.0, across), 1) +
                             " px (at least " + std::to_string(opt.min_overlap_px) +
                             " px are needed); plan the mosaic with a larger overlap");
      if (grey[a].empty() || grey[b].empty()) continue;  // a missing tile: nothing to register
      PairOffset p;
      p.a = a;
      p.b = b;
      p.id_a = tiles[a].id;
      p.id_b = tiles[b].id;
      const int x0 = int(std::ceil(std::max(ra.x, rb.x))), y0 = int(std::ceil(std::max(ra.y, rb.y)));
      const int x1 = int(std::floor(std::min(ra.x + ra.width, rb.x + rb.width)));
      const int y1 = int(std::floor(std::min(ra.y + ra.height, rb.y + rb.height)));
      p.overlap = cv::Rect(x0, y0, x1 - x0, y1 - y0);
      p.nominal = tiles[b].nominal_px - tiles[a].nominal_px;
      R.pairs.push_back(p);
    }

  // Phase correlation per pair (independent; OpenCV's FFTs are the cost).
  std::vector<Measured> meas(R.pairs.size());
  cv::parallel_for_(cv::Range(0, int(R.pairs.size())), [&](const cv::Range& r) {
    for (int k = r.start; k < r.end; ++k) {
      if (cancel && cancel->cancelled()) return;
      const auto& p = R.pairs[k];
      meas[k] = measurePair(tiles[p.a], tiles[p.b], grey[p.a], grey[p.b], p.overlap, opt);
    }
  });
  if (cancel) cancel->check();
  for (size_t k = 0; k < R.pairs.size(); ++k) {
    auto& p = R.pairs[k];
    p.measured = meas[k].d;
    p.response = meas[k].response;
    p.correlation = meas[k].correlation;
    if (!meas[k].note.empty()) R.warnings.push_back("pair " + p.id_a + " / " + p.id_b + ": " + meas[k].note);
    const cv::Point2d dev = p.measured - p.nominal;
    if (!std::isfinite(p.measured.x) || !std::isfinite(p.measured.y)) p.note = "phase correlation failed";
    else if (p.response < opt.min_response)
      p.note = "phase-correlation response " + fmt(p.response, 3) + " below " + fmt(opt.min_response, 3);
    else if (p.correlation < opt.min_correlation)
      p.note = "the aligned overlaps correlate by " + fmt(p.correlation, 3) + " only (at least " + fmt(opt.min_correlation, 2) +
               " needed)";
    else if (std::hypot(dev.x, dev.y) > opt.max_departure_px)
      p.note = "measured offset departs from the stage's by " + fmt(std::hypot(dev.x, dev.y), 1) + " px (more than " +
               fmt(opt.max_departure_px, 1) + ")";
    p.accepted = p.note.empty();
  }

  // Global least squares, x and y separately: sum_pairs w (t_b - t_a - d)^2 + sum_tiles l (t_i - o_i)^2.
  const double w = 1.0 / (opt.pair_sigma_px * opt.pair_sigma_px), l = 1.0 / (opt.prior_sigma_px * opt.prior_sigma_px);
  auto solve = [&]() {
    Eigen::SparseMatrix<double> M(N, N);
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::VectorXd bx = Eigen::VectorXd::Zero(N), by = Eigen::VectorXd::Zero(N);
    for (int i = 0; i < N; ++i) {
      trip.emplace_back(i, i, l);
      bx[i] += l * tiles[i].nominal_px.x;
      by[i] += l * tiles[i].nominal_px.y;
    }
    for (const auto& p : R.pairs) {
      if (!p.accepted) continue;
      trip.emplace_back(p.a, p.a, w);
      trip.emplace_back(p.b, p.b, w);
      trip.emplace_back(p.a, p.b, -w);
      trip.emplace_back(p.b, p.a, -w);
      bx[p.b] += w * p.measured.x;
      bx[p.a] -= w * p.measured.x;
      by[p.b] += w * p.measured.y;
      by[p.a] -= w * p.measured.y;
    }
    M.setFromTriplets(trip.begin(), trip.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> chol(M);
    if (chol.info() != Eigen::Success) throw Error("stitch", "registration", "the tile offsets' normal equations are singular");
    const Eigen::VectorXd x = chol.solve(bx), y = chol.solve(by);
    for (int i = 0; i < N; ++i) R.offsets[i] = cv::Point2d(x[i], y[i]);
  };
  for (;;) {
    solve();
    int worst = -1;
    double worstRes = 0;
    for (int k = 0; k < int(R.pairs.size()); ++k) {
      auto& p = R.pairs[k];
      p.fitted = R.offsets[p.b] - R.offsets[p.a];
      p.residual_px = p.accepted ? std::hypot(p.fitted.x - p.measured.x, p.fitted.y - p.measured.y) : 0.0;
      if (p.accepted && p.residual_px > worstRes) {
        worstRes = p.residual_px;
        worst = k;
      }
    }
    if (worst < 0 || worstRes <= opt.outlier_px) break;
    R.pairs[worst].accepted = false;
    R.pairs[worst].note = "inconsistent with the other overlaps: residual " + fmt(worstRes, 2) + " px after the global solve";
  }

  double sum = 0;
  std::vector<int> acceptedPerTile(N, 0);
  for (const auto& p : R.pairs) {
    if (!p.accepted) {
      R.warnings.push_back("pair " + p.id_a + " / " + p.id_b + " rejected: " + p.note);
      continue;
    }
    ++R.accepted;
    sum += p.residual_px;
    R.max_residual_px = std::max(R.max_residual_px, p.residual_px);
    ++acceptedPerTile[p.a];
    ++acceptedPerTile[p.b];
  }
  R.mean_residual_px = R.accepted ? sum / R.accepted : 0.0;
  for (int i = 0; i < N; ++i)
    if (!grey[i].empty() && acceptedPerTile[i] == 0 && N > 1)
      R.warnings.push_back("tile " + tiles[i].id + " has no registered overlap: placed at its stage position");
  for (const auto& wmsg : R.warnings) log::warning("mosaic", wmsg);
  R.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return R;
}

Json TileRegistration::toJson(const std::vector<StitchTile>& tiles) const {
  Json j;
  j["accepted_pairs"] = accepted;
  j["pairs_total"] = pairs.size();
  j["mean_residual_px"] = mean_residual_px;
  j["max_residual_px"] = max_residual_px;
  j["seconds"] = seconds;
  j["tiles"] = Json::array();
  for (size_t i = 0; i < tiles.size() && i < offsets.size(); ++i)
    j["tiles"].push_back({{"id", tiles[i].id},
                          {"row", tiles[i].row},
                          {"col", tiles[i].col},
                          {"present", tiles[i].present()},
                          {"nominal_px", {tiles[i].nominal_px.x, tiles[i].nominal_px.y}},
                          {"offset_px", {offsets[i].x, offsets[i].y}},
                          {"size_px", {tiles[i].size.width, tiles[i].size.height}}});
  j["pairs"] = Json::array();
  for (const auto& p : pairs)
    j["pairs"].push_back({{"a", p.id_a},
                          {"b", p.id_b},
                          {"overlap_px", {p.overlap.x, p.overlap.y, p.overlap.width, p.overlap.height}},
                          {"nominal_px", {p.nominal.x, p.nominal.y}},
                          {"measured_px", {p.measured.x, p.measured.y}},
                          {"fitted_px", {p.fitted.x, p.fitted.y}},
                          {"response", p.response},
                          {"correlation", p.correlation},
                          {"accepted", p.accepted},
                          {"residual_px", p.residual_px},
                          {"note", p.note}});
  j["warnings"] = warnings;
  return j;
}

cv::Size canvasSize(const std::vector<StitchTile>& tiles) {
  double w = 0, h = 0;
  for (const auto& t : tiles) {
    w = std::max(w, t.nominal_px.x + t.size.width);
    h = std::max(h, t.nominal_px.y + t.size.height);
  }
  return {int(std::ceil(w - 1e-6)), int(std::ceil(h - 1e-6))};
}

cv::Mat featherWeights(const cv::Size& size, const cv::Mat& mask) {
  cv::Mat valid(size.height + 2, size.width + 2, CV_8U, cv::Scalar(0));
  if (mask.empty()) valid(cv::Rect(1, 1, size.width, size.height)).setTo(255);
  else {
    if (mask.size() != size || mask.type() != CV_8U) throw InputError("mask", "", "the tile's mask must be 8-bit and of the tile's size");
    cv::Mat m = mask != 0;
    m.copyTo(valid(cv::Rect(1, 1, size.width, size.height)));
  }
  cv::Mat d;
  cv::distanceTransform(valid, d, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  return d(cv::Rect(1, 1, size.width, size.height)).clone();
}

Blended blendTiles(const std::vector<StitchTile>& tiles, const std::vector<cv::Point2d>& offsets, cv::Size canvas,
                   const BlendOptions& opt) {
  if (offsets.size() != tiles.size()) throw InputError("stitch", "offsets", "one offset per tile is needed");
  Blended out;
  const int W = canvas.width, H = canvas.height;
  cv::Mat accN(H, W, CV_32FC3, cv::Scalar::all(0)), accA(H, W, CV_32FC3, cv::Scalar::all(0));
  cv::Mat accW(H, W, CV_32F, cv::Scalar(0));
  out.tiles_covering = cv::Mat(H, W, CV_8U, cv::Scalar(0));
  // Extra maps only when every present tile has the same number of them.
  int extraCount = -1;
  bool anyAlbedo = false;
  for (const auto& t : tiles) {
    if (t.normals.empty()) continue;
    if (extraCount < 0) extraCount = int(t.extra.size());
    else if (extraCount != int(t.extra.size())) extraCount = 0;
    anyAlbedo = anyAlbedo || !t.albedo.empty();
  }
  extraCount = std::max(extraCount, 0);
  std::vector<cv::Mat> accE(extraCount);
  for (auto& e : accE) e = cv::Mat(H, W, CV_32F, cv::Scalar(0));

  for (size_t i = 0; i < tiles.size(); ++i) {
    const auto& t = tiles[i];
    if (t.normals.empty()) continue;
    if (t.normals.size() != t.size || t.normals.type() != CV_32FC3)
      throw InputError(t.id, "normals", "the tile's normals must be CV_32FC3 of the tile's size");
    const cv::Point2d o = offsets[i];
    const int x0 = int(std::floor(o.x)), y0 = int(std::floor(o.y));
    const cv::Rect roi = cv::Rect(x0, y0, t.size.width + 2, t.size.height + 2) & cv::Rect(0, 0, W, H);
    if (roi.empty()) continue;
    // dst(x) = src(x - (o - roi.tl()))
    const cv::Matx23d m(1, 0, o.x - roi.x, 0, 1, o.y - roi.y);
    cv::Mat wt;
    cv::Mat fw = featherWeights(t.size, t.mask);
    if (opt.feather_power != 1.0) cv::pow(fw, opt.feather_power, fw);
    cv::warpAffine(fw, wt, m, roi.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    auto warp = [&](const cv::Mat& src) {
      cv::Mat s = src.clone(), d;
      cv::patchNaNs(s, 0.0);
      cv::warpAffine(s, d, m, roi.size(), opt.interpolation, cv::BORDER_REPLICATE);
      return d;
    };
    const cv::Mat n = warp(t.normals);
    cv::Mat wt3;
    cv::merge(std::vector<cv::Mat>{wt, wt, wt}, wt3);
    accN(roi) += n.mul(wt3);
    if (!t.albedo.empty()) {
      cv::Mat a = t.albedo;
      if (a.channels() == 1) cv::cvtColor(a, a, cv::COLOR_GRAY2RGB);
      if (a.size() != t.size) throw InputError(t.id, "albedo", "the tile's albedo is not of the tile's size");
      accA(roi) += warp(a).mul(wt3);
    }
    for (int k = 0; k < extraCount; ++k) {
      if (t.extra[k].size() != t.size || t.extra[k].channels() != 1)
        throw InputError(t.id, "map " + std::to_string(k), "the tile's map is not single-channel of the tile's size");
      accE[k](roi) += warp(t.extra[k]).mul(wt);
    }
    accW(roi) += wt;
    cv::Mat cov = out.tiles_covering(roi);
    cv::add(cov, cv::Scalar(1), cov, wt > 0);
  }

  out.mask = accW >= opt.min_weight;
  out.hole_pixels = (long long)W * H - cv::countNonZero(out.mask);
  cv::Mat inv;
  cv::divide(1.0, cv::max(accW, 1e-12), inv);
  cv::Mat inv3;
  cv::merge(std::vector<cv::Mat>{inv, inv, inv}, inv3);
  out.normals = accN.mul(inv3);
  // renormalise; holes (0,0,1)
  out.normals.forEach<cv::Vec3f>([&](cv::Vec3f& v, const int* pos) {
    const float len = std::sqrt(v.dot(v));
    if (out.mask.at<uchar>(pos[0], pos[1]) == 0 || !(len > 1e-6f)) v = cv::Vec3f(0, 0, 1);
    else v /= len;
  });
  if (anyAlbedo) {
    out.albedo = accA.mul(inv3);
    out.albedo.setTo(cv::Scalar::all(0), out.mask == 0);
  }
  for (auto& e : accE) {
    cv::Mat v = e.mul(inv);
    v.setTo(0, out.mask == 0);
    out.extra.push_back(v);
  }
  return out;
}

// ---- accuracy ----
namespace {

double rms(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / double(v.size()));
}

}  // namespace

StitchAccuracy evaluateStitch(const std::vector<StitchTile>& tiles, const TileRegistration& reg, const Blended& blended,
                              const cv::Mat& height_um, const StitchTruth& truth, const std::vector<cv::Mat>& own_heights) {
  StitchAccuracy A;
  const int N = int(tiles.size());
  if (truth.offsets.size() != tiles.size()) throw InputError("ground truth", "tiles", "the truth has not one offset per tile");
  // Registered tiles: present with at least one accepted pair (or the only tile).
  std::vector<int> used;
  std::vector<int> pairsOf(N, 0);
  for (const auto& p : reg.pairs)
    if (p.accepted) ++pairsOf[p.a], ++pairsOf[p.b];
  for (int i = 0; i < N; ++i)
    if (!tiles[i].grey.empty() && (pairsOf[i] > 0 || N == 1)) used.push_back(i);
  cv::Point2d shift(0, 0);
  for (int i : used) shift += truth.offsets[i] - reg.offsets[i];
  if (!used.empty()) shift *= 1.0 / double(used.size());
  A.mosaic_shift_px = shift;
  double sum = 0;
  for (int i : used) {
    const cv::Point2d e = reg.offsets[i] + shift - truth.offsets[i];
    const double d = std::hypot(e.x, e.y);
    sum += d;
    if (d >= A.registration_max_px) {
      A.registration_max_px = d;
      A.registration_worst = tiles[i].id;
    }
  }
  A.tiles_compared = int(used.size());
  A.registration_mean_px = used.empty() ? 0.0 : sum / double(used.size());

  if (truth.height_um.empty() || height_um.empty()) return A;
  A.has_heights = true;
  // The truth as the stitched canvas sees it: stitched X shows the truth at X + shift.
  cv::Mat T;
  const cv::Matx23d m(1, 0, -shift.x, 0, 1, -shift.y);
  cv::warpAffine(truth.height_um, T, m, height_um.size(), cv::INTER_CUBIC, cv::BORDER_REPLICATE);
  // Compare inside the mask, 2 px in from its edges (and inside the truth).
  cv::Mat mask = blended.mask.clone();
  {
    cv::Mat inTruth(height_um.size(), CV_8U, cv::Scalar(0));
    const cv::Rect tr = cv::Rect(0, 0, truth.height_um.cols, truth.height_um.rows) & cv::Rect(0, 0, height_um.cols, height_um.rows);
    inTruth(tr).setTo(255);
    mask &= inTruth;
    cv::erode(mask, mask, cv::Mat(), cv::Point(-1, -1), 2, cv::BORDER_CONSTANT, 0);
  }
  const auto whole = height::heightError(height_um, T, mask);
  A.height_rms_um = whole.rms_um;
  A.relief_um = whole.relief_um;
  cv::Mat diff = height_um - T - whole.offset_um;  // stitched - truth, offset removed

  // Seam bands and the steps across them; controls at tile centres.
  cv::Mat seamBand(height_um.size(), CV_8U, cv::Scalar(0));
  std::vector<double> steps, controls, edgeControls, bandSteps, bandControls, ownSteps;
  constexpr int kSeamHalfWidth = 1;
  auto valid = [&](int r, int c) { return r >= 0 && c >= 0 && r < mask.rows && c < mask.cols && mask.at<uchar>(r, c); };
  auto step = [&](bool horizontal, int fixed, int lo, int hi) -> std::optional<double> {
    // horizontal seam between left/right tiles: across = columns lo..hi at row `fixed`
    const int r0 = horizontal ? fixed : lo, c0 = horizontal ? lo : fixed;
    const int r1 = horizontal ? fixed : hi, c1 = horizontal ? hi : fixed;
    if (!valid(r0, c0) || !valid(r1, c1)) return std::nullopt;
    return double(diff.at<float>(r1, c1) - diff.at<float>(r0, c0));
  };
  for (const auto& p : reg.pairs) {
    if (!p.accepted) continue;
    const bool horizontal = tiles[p.a].row == tiles[p.b].row;  // neighbours left/right: the seam runs down the canvas
    const cv::Point2d oa = reg.offsets[p.a], ob = reg.offsets[p.b];
    const cv::Size sa = tiles[p.a].size, sb = tiles[p.b].size;
    const double lo = horizontal ? std::max(oa.x, ob.x) : std::max(oa.y, ob.y);
    const double hi = horizontal ? std::min(oa.x + sa.width, ob.x + sb.width) : std::min(oa.y + sa.height, ob.y + sb.height);
    const double alo = horizontal ? std::max(oa.y, ob.y) : std::max(oa.x, ob.x);
    const double ahi = horizontal ? std::min(oa.y + sa.height, ob.y + sb.height) : std::min(oa.x + sa.width, ob.x + sb.width);
    const int b0 = int(std::ceil(lo)), b1 = int(std::floor(hi)) - 1;
    if (b1 - b0 < 2) continue;
    const cv::Rect band = horizontal ? cv::Rect(b0, int(std::ceil(alo)), b1 - b0 + 1, int(std::floor(ahi)) - int(std::ceil(alo)))
                                     : cv::Rect(int(std::ceil(alo)), b0, int(std::floor(ahi)) - int(std::ceil(alo)), b1 - b0 + 1);
    seamBand(band & cv::Rect(0, 0, seamBand.cols, seamBand.rows)).setTo(255);
    // The seam line: the middle of the overlap, where the two tiles' feather weights cross. The step
    // is taken between kSeamHalfWidth px either side of it; the band step across the whole overlap.
    const int mid = int(std::lround((lo + hi) * 0.5 - 0.5));
    const double centre = horizontal ? oa.x + sa.width * 0.5 : oa.y + sa.height * 0.5;
    const int cmid = int(std::lround(centre - 0.5));
    // The seam line mirrored about tile a's centre: as far from a's other border, where a alone is.
    const int mirror = 2 * cmid - mid;
    const int width = b1 - b0;
    for (int a = int(std::ceil(alo)); a < int(std::floor(ahi)); ++a) {
      if (auto s = step(horizontal, a, mid - kSeamHalfWidth, mid + kSeamHalfWidth)) steps.push_back(*s);
      if (auto s = step(horizontal, a, b0, b1)) bandSteps.push_back(*s);
      // Controls: the same two distances about tile a's centre, away from any seam.
      if (auto s = step(horizontal, a, cmid - kSeamHalfWidth, cmid + kSeamHalfWidth)) controls.push_back(*s);
      if (auto s = step(horizontal, a, mirror - kSeamHalfWidth, mirror + kSeamHalfWidth)) edgeControls.push_back(*s);
      if (auto s = step(horizontal, a, cmid - width / 2, cmid - width / 2 + width)) bandControls.push_back(*s);
      // Each tile's own integration across the same line (its pixels nearest to it): the step the
      // object's content gives there without any stitching.
      for (const int t : {p.a, p.b}) {
        if (t >= int(own_heights.size()) || t >= int(truth.tile_height_um.size())) continue;
        const cv::Mat& oh = own_heights[t];
        const cv::Mat& th = truth.tile_height_um[t];
        if (oh.empty() || th.empty() || oh.size() != th.size()) continue;
        const cv::Point2d o = reg.offsets[t];
        const int la = int(std::lround(horizontal ? a - o.y : a - o.x));
        const int lm = int(std::lround(horizontal ? mid - o.x : mid - o.y));
        const int r0 = horizontal ? la : lm - kSeamHalfWidth, c0 = horizontal ? lm - kSeamHalfWidth : la;
        const int r1 = horizontal ? la : lm + kSeamHalfWidth, c1 = horizontal ? lm + kSeamHalfWidth : la;
        const cv::Rect in(1, 1, oh.cols - 2, oh.rows - 2);
        if (!in.contains({c0, r0}) || !in.contains({c1, r1})) continue;
        ownSteps.push_back(double(oh.at<float>(r1, c1) - oh.at<float>(r0, c0)) - double(th.at<float>(r1, c1) - th.at<float>(r0, c0)));
      }
    }
  }
  A.own_seam_step_rms_um = rms(ownSteps);
  A.edge_control_rms_um = rms(edgeControls);
  A.band_step_rms_um = rms(bandSteps);
  A.band_control_rms_um = rms(bandControls);
  A.seam_step_rms_um = rms(steps);
  A.control_step_rms_um = rms(controls);
  A.seam_samples = (long long)steps.size();
  A.control_samples = (long long)controls.size();
  std::vector<double> inBand, offBand;
  for (int r = 0; r < diff.rows; ++r)
    for (int c = 0; c < diff.cols; ++c) {
      if (!mask.at<uchar>(r, c)) continue;
      (seamBand.at<uchar>(r, c) ? inBand : offBand).push_back(diff.at<float>(r, c));
    }
  A.seam_band_rms_um = rms(inBand);
  A.off_seam_rms_um = rms(offBand);

  // Per tile: own integration vs the stitched heights over its footprint.
  double own = 0, foot = 0;
  for (int i = 0; i < N; ++i) {
    if (i >= int(truth.tile_height_um.size()) || i >= int(own_heights.size())) break;
    if (truth.tile_height_um[i].empty() || own_heights[i].empty() || tiles[i].normals.empty()) continue;
    const cv::Mat& th = truth.tile_height_um[i];
    const cv::Mat tmask = tiles[i].mask.empty() ? cv::Mat() : (tiles[i].mask != 0);
    cv::Mat tm = tmask.empty() ? cv::Mat(th.size(), CV_8U, cv::Scalar(255)) : tmask.clone();
    cv::erode(tm, tm, cv::Mat(), cv::Point(-1, -1), 2, cv::BORDER_CONSTANT, 0);
    const auto e = height::heightError(own_heights[i], th, tm);
    // The stitched heights resampled back onto the tile's pixels at its registered offset.
    cv::Mat back;
    const cv::Matx23d mb(1, 0, -reg.offsets[i].x, 0, 1, -reg.offsets[i].y);  // dst(u) = src(u + o)
    cv::warpAffine(height_um, back, mb, th.size(), cv::INTER_CUBIC, cv::BORDER_CONSTANT, 0);
    cv::Mat bm;
    cv::warpAffine(mask, bm, mb, th.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
    cv::erode(bm, bm, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
    bm &= tm;
    const auto s = height::heightError(back, th, bm);
    own += e.rms_um;
    foot += s.rms_um;
    ++A.tiles_height_compared;
  }
  if (A.tiles_height_compared) {
    A.tile_own_rms_um = own / A.tiles_height_compared;
    A.stitched_footprint_rms_um = foot / A.tiles_height_compared;
  }
  return A;
}

Json StitchAccuracy::toJson() const {
  Json j{{"registration",
          {{"tiles", tiles_compared},
           {"mean_px", registration_mean_px},
           {"max_px", registration_max_px},
           {"worst", registration_worst},
           {"target_px", 0.2},
           {"mosaic_shift_px", {mosaic_shift_px.x, mosaic_shift_px.y}}}}};
  if (has_heights)
    j["heights"] = {{"rms_um", height_rms_um},
                    {"relief_um", relief_um},
                    {"seam_step_rms_um", seam_step_rms_um},
                    {"control_step_rms_um", control_step_rms_um},
                    {"edge_control_rms_um", edge_control_rms_um},
                    {"own_seam_step_rms_um", own_seam_step_rms_um},
                    {"band_step_rms_um", band_step_rms_um},
                    {"band_control_rms_um", band_control_rms_um},
                    {"seam_step_target_um", 0.1},
                    {"seam_samples", seam_samples},
                    {"control_samples", control_samples},
                    {"seam_band_rms_um", seam_band_rms_um},
                    {"off_seam_rms_um", off_seam_rms_um},
                    {"tiles_compared", tiles_height_compared},
                    {"tile_own_rms_um", tile_own_rms_um},
                    {"stitched_footprint_rms_um", stitched_footprint_rms_um}};
  return j;
}

const char* sourceName(StitchSource s) { return s == StitchSource::Fit ? "fit" : "normals"; }
StitchSource parseSource(const std::string& s) {
  if (s == "normals") return StitchSource::Normals;
  if (s == "fit") return StitchSource::Fit;
  throw InputError("", "--from", "expected normals or fit, not '" + s + "'");
}

}  // namespace md::mosaic
