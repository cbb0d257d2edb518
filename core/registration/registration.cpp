#include "core/registration/registration.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <sstream>

#include "core/image/exr_io.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::reg {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

std::string fmt(double v, int prec = 4) {
  std::ostringstream s;
  s << std::setprecision(prec) << v;
  return s.str();
}

cv::Point2d centre(cv::Size size) { return {(size.width - 1) * 0.5, (size.height - 1) * 0.5}; }

// 2x3 affine (CV_64F) -> 3x3.
cv::Matx33d to33(const cv::Mat& a) {
  return {a.at<double>(0, 0), a.at<double>(0, 1), a.at<double>(0, 2), a.at<double>(1, 0), a.at<double>(1, 1),
          a.at<double>(1, 2), 0, 0, 1};
}
cv::Mat to23(const cv::Matx33d& m) {
  cv::Mat a(2, 3, CV_64F);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) a.at<double>(r, c) = m(r, c);
  return a;
}

// Rigid transform from a 2x3 matrix mapping reference -> frame (for an image of `size`).
RigidTransform fromAffine(const cv::Matx33d& m, cv::Size size) {
  RigidTransform t;
  // Our matrix is [cos a, sin a; -sin a, cos a].
  t.rotation_deg = std::atan2(m(0, 1), m(0, 0)) * kDegPerRad;
  const cv::Point2d c = centre(size);
  // p_f = M p + b = M (p - c) + c + d  ->  d = b + M c - c
  t.dx_px = m(0, 2) + m(0, 0) * c.x + m(0, 1) * c.y - c.x;
  t.dy_px = m(1, 2) + m(1, 0) * c.x + m(1, 1) * c.y - c.y;
  return t;
}

// Single-channel float image for the estimate: the grey mean of the channels, negative values clipped
// to 0; with IntensityTransform::Log, log(x + eps) with eps = 1 % of the mean.
cv::Mat intensityImage(const cv::Mat& img, IntensityTransform tf) {
  cv::Mat g;
  if (img.channels() == 3) cv::transform(img, g, cv::Matx13f(1.f / 3, 1.f / 3, 1.f / 3));
  else if (img.channels() == 1) img.convertTo(g, CV_32F);  // a copy: the clipping below must not touch the caller's image
  else throw InputError("registration", "image", "needs a 1- or 3-channel image");
  if (g.depth() != CV_32F) g.convertTo(g, CV_32F);
  cv::max(g, 0.0, g);
  if (tf == IntensityTransform::Linear) return g;
  const double m = cv::mean(g)[0];
  const double eps = std::max(m * 0.01, 1e-12);
  cv::Mat l;
  cv::log(g + eps, l);
  return l;
}

// Normalised (zero mean, unit std) copy, for ECC and phase correlation.
cv::Mat normalised(const cv::Mat& a) {
  cv::Scalar mean, sd;
  cv::meanStdDev(a, mean, sd);
  cv::Mat out = (a - mean[0]) / std::max(sd[0], 1e-12);
  return out;
}

// Translation of `b` relative to `a` (content of a at p appears in b at p + shift), sub-pixel.
cv::Point2d phaseShift(const cv::Mat& a, const cv::Mat& b, double* response = nullptr) {
  cv::Mat win;
  cv::createHanningWindow(win, a.size(), CV_64F);
  cv::Mat a64, b64;
  a.convertTo(a64, CV_64F);
  b.convertTo(b64, CV_64F);
  return cv::phaseCorrelate(a64, b64, win, response);
}

// Rotation of b relative to a (degrees, our convention): the candidate angle whose de-rotated and
// phase-correlation-shifted frame correlates best with the reference (ECC coefficient on the central
// part), searched on a copy of at most 128 px over [-maxDeg, maxDeg] with a
// step of about one pixel of arc at the border, refined by a parabola through the best three.
// (A Fourier-Mellin / polar-spectrum estimate was tried first: the spectrum's boundary cross does not
// rotate with the image and biased small angles toward 0, so the direct search is used.)
double rotationSearch(const cv::Mat& a, const cv::Mat& b, double maxDeg) {
  if (maxDeg <= 0) return 0;
  const double scale = std::min(1.0, 128.0 / std::min(a.cols, a.rows));
  cv::Mat sa, sb;
  if (scale < 1) {
    cv::resize(a, sa, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::resize(b, sb, cv::Size(), scale, scale, cv::INTER_AREA);
  } else {
    sa = a.clone(), sb = b.clone();
  }
  const cv::Size sz = sa.size();
  const double radius = std::min(sz.width, sz.height) / 2.0;
  const double step = std::clamp(kDegPerRad / radius, 0.2, 1.0);
  const int n = int(std::ceil(maxDeg / step));
  std::vector<double> score(size_t(2 * n + 1), -2.0);
  cv::Mat win;
  cv::createHanningWindow(win, sz, CV_64F);
  cv::Mat a64;
  sa.convertTo(a64, CV_64F);
  // Interior mask: the central part that stays inside the frame for any candidate.
  cv::Mat mask = cv::Mat::zeros(sz, CV_8U);
  const int mx = sz.width / 5, my = sz.height / 5;
  mask(cv::Rect(mx, my, sz.width - 2 * mx, sz.height - 2 * my)).setTo(255);
  int best = n;
  for (int i = -n; i <= n; ++i) {
    const double ang = i * step;
    cv::Mat d, d64;
    cv::warpAffine(sb, d, toAffine({0, 0, ang}, sz), sz, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
    d.convertTo(d64, CV_64F);
    const cv::Point2d sh = cv::phaseCorrelate(a64, d64, win);
    const double ra = ang / kDegPerRad;
    const RigidTransform cand{std::cos(ra) * sh.x + std::sin(ra) * sh.y, -std::sin(ra) * sh.x + std::cos(ra) * sh.y, ang};
    cv::Mat aligned;
    cv::warpAffine(sb, aligned, toAffine(cand, sz), sz, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
    score[size_t(i + n)] = cv::computeECC(sa, aligned, mask);
    if (score[size_t(i + n)] > score[size_t(best)]) best = i + n;
  }
  double off = 0;
  if (best > 0 && best < 2 * n) {
    const double y0 = score[size_t(best - 1)], y1 = score[size_t(best)], y2 = score[size_t(best + 1)];
    const double den = y0 - 2 * y1 + y2;
    if (den < 0) off = std::clamp(0.5 * (y0 - y2) / den, -0.5, 0.5);
  }
  return (best - n + off) * step;
}

cv::Rect centreCrop(cv::Size size, int maxSize) {
  const int w = std::min(size.width, maxSize), h = std::min(size.height, maxSize);
  return {(size.width - w) / 2, (size.height - h) / 2, w, h};
}

}  // namespace

cv::Mat toAffine(const RigidTransform& t, cv::Size size) {
  const double a = t.rotation_deg / kDegPerRad;
  const double ca = std::cos(a), sa = std::sin(a);
  const cv::Point2d c = centre(size);
  cv::Mat m(2, 3, CV_64F);
  m.at<double>(0, 0) = ca;
  m.at<double>(0, 1) = sa;
  m.at<double>(1, 0) = -sa;
  m.at<double>(1, 1) = ca;
  // p_f = M (p - c) + c + d
  m.at<double>(0, 2) = c.x + t.dx_px - (ca * c.x + sa * c.y);
  m.at<double>(1, 2) = c.y + t.dy_px - (-sa * c.x + ca * c.y);
  return m;
}

RigidTransform inverse(const RigidTransform& t) {
  // p_r = M^T (p_f - c - d) + c = M^T (p_f - c) + c - M^T d
  const double a = t.rotation_deg / kDegPerRad;
  const double ca = std::cos(a), sa = std::sin(a);
  RigidTransform r;
  r.rotation_deg = -t.rotation_deg;
  // M^T = [ca, -sa; sa, ca]
  r.dx_px = -(ca * t.dx_px - sa * t.dy_px);
  r.dy_px = -(sa * t.dx_px + ca * t.dy_px);
  return r;
}

RigidTransform interpolate(const RigidTransform& a, double t0, const RigidTransform& b, double t1, double t) {
  if (!(t1 > t0)) return t <= t0 ? a : b;
  const double u = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
  return {a.dx_px + u * (b.dx_px - a.dx_px), a.dy_px + u * (b.dy_px - a.dy_px),
          a.rotation_deg + u * (b.rotation_deg - a.rotation_deg)};
}

RigidTransform interpolateDrift(const std::vector<std::pair<double, RigidTransform>>& anchors, double t,
                                DriftInterpolation mode) {
  if (anchors.empty()) return {};
  if (t <= anchors.front().first) return anchors.front().second;
  if (t >= anchors.back().first) return anchors.back().second;
  size_t k = 1;
  while (k < anchors.size() && anchors[k].first < t) ++k;
  const auto& [t0, a] = anchors[k - 1];
  const auto& [t1, b] = anchors[k];
  if (mode == DriftInterpolation::Linear || !(t1 > t0)) return interpolate(a, t0, b, t1, t);
  // Bessel tangents: the derivative at anchor i of the parabola through it and its two neighbours
  // (at the ends, through the first/last three anchors); the straight slope with only two anchors.
  auto tangent = [&](size_t i) -> std::array<double, 3> {
    const size_t n = anchors.size();
    auto vec = [&](size_t j) {
      const RigidTransform& r = anchors[j].second;
      return std::array<double, 3>{r.dx_px, r.dy_px, r.rotation_deg};
    };
    std::array<double, 3> out{0, 0, 0};
    if (n == 2) {
      const double dt = anchors[1].first - anchors[0].first;
      for (int c = 0; c < 3; ++c) out[size_t(c)] = (vec(1)[size_t(c)] - vec(0)[size_t(c)]) / dt;
      return out;
    }
    const size_t j = std::clamp<size_t>(i, 1, n - 2);  // centre of the three anchors used
    const double ta = anchors[j - 1].first, tb = anchors[j].first, tc = anchors[j + 1].first, x = anchors[i].first;
    if (!(tb > ta) || !(tc > tb)) return out;
    // Derivative of the Lagrange parabola through (ta, A), (tb, B), (tc, C) at x.
    const double wa = ((x - tb) + (x - tc)) / ((ta - tb) * (ta - tc));
    const double wb = ((x - ta) + (x - tc)) / ((tb - ta) * (tb - tc));
    const double wc = ((x - ta) + (x - tb)) / ((tc - ta) * (tc - tb));
    const auto A = vec(j - 1), B = vec(j), C = vec(j + 1);
    for (size_t c = 0; c < 3; ++c) out[c] = wa * A[c] + wb * B[c] + wc * C[c];
    return out;
  };
  const auto m0 = tangent(k - 1), m1 = tangent(k);
  const double h = t1 - t0, u = (t - t0) / h;
  const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u, h01 = -2 * u * u * u + 3 * u * u,
               h11 = u * u * u - u * u;
  auto mix = [&](double p0, double p1, double d0, double d1) { return h00 * p0 + h10 * h * d0 + h01 * p1 + h11 * h * d1; };
  return {mix(a.dx_px, b.dx_px, m0[0], m1[0]), mix(a.dy_px, b.dy_px, m0[1], m1[1]),
          mix(a.rotation_deg, b.rotation_deg, m0[2], m1[2])};
}

void RegistrationOptions::validate() const {
  if (max_size_px < 32) throw InputError("registration options", "max_size_px", "must be >= 32");
  if (ecc_iterations < 1) throw InputError("registration options", "ecc_iterations", "must be >= 1");
  if (!(ecc_epsilon > 0)) throw InputError("registration options", "ecc_epsilon", "must be > 0");
  if (!(max_rotation_deg >= 0 && max_rotation_deg < 90))
    throw InputError("registration options", "max_rotation_deg", "must be in [0, 90)");
}

RigidTransform registerImages(const cv::Mat& reference, const cv::Mat& frame, const RegistrationOptions& opt,
                              double* score) {
  opt.validate();
  if (reference.empty() || frame.empty()) throw InputError("registration", "image", "empty image");
  if (reference.size() != frame.size())
    throw InputError("registration", "image",
                     "frame is " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + " but the reference is " +
                         std::to_string(reference.cols) + "x" + std::to_string(reference.rows));
  if (reference.cols < 32 || reference.rows < 32)
    throw InputError("registration", "image", "images smaller than 32x32 cannot be registered");

  const cv::Rect crop = centreCrop(reference.size(), opt.max_size_px);
  const cv::Mat a = normalised(intensityImage(reference(crop), opt.intensity));
  const cv::Mat b = normalised(intensityImage(frame(crop), opt.intensity));
  const cv::Size cs = crop.size();
  const cv::Point2d cc = centre(cs);

  // 1. rotation (search), 2. translation by phase correlation of the de-rotated frame.
  const double searched = opt.estimate_rotation ? rotationSearch(a, b, opt.max_rotation_deg) : 0.0;
  const int motion = opt.estimate_rotation ? cv::MOTION_EUCLIDEAN : cv::MOTION_TRANSLATION;
  // Starting points for ECC: no rotation (the usual drift), and the searched rotation when it differs.
  // ECC runs from each; the one with the higher correlation wins (the search alone can be fooled by
  // smooth, low-texture regions).
  std::vector<double> starts{0.0};
  if (std::abs(searched) > 1e-6) starts.push_back(searched);
  double ecc = -2;
  cv::Mat warp;
  for (double rot : starts) {
    cv::Mat bDerot = b;
    if (rot != 0) {
      bDerot = cv::Mat();  // a fresh buffer: warpAffine into b's own data would corrupt b
      cv::warpAffine(b, bDerot, toAffine({0, 0, rot}, cs), cs, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
    }
    double response = 0;
    const cv::Point2d shift = phaseShift(a, bDerot, &response);
    // bDerot(p) = b(R(p - c) + c) = a(p - R^-1 d) for the frame's rotation R and shift d: d = R · shift.
    const double ra = rot / kDegPerRad;
    const RigidTransform init{std::cos(ra) * shift.x + std::sin(ra) * shift.y, -std::sin(ra) * shift.x + std::cos(ra) * shift.y,
                              rot};
    log::debug("registration", "start: rotation " + fmt(rot) + "°, shift (" + fmt(init.dx_px) + ", " + fmt(init.dy_px) +
                                   ") px, phase-correlation response " + fmt(response, 3));
    // ECC refinement (OpenCV's warp maps template (reference) coordinates to input (frame) coordinates).
    cv::Mat w = toAffine(init, cs);
    w.convertTo(w, CV_32F);
    double e = -1;
    try {
      e = cv::findTransformECC(a, b, w, motion,
                               cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, opt.ecc_iterations,
                                                opt.ecc_epsilon),
                               cv::noArray(), 3);
    } catch (const cv::Exception& ex) {
      log::warning("registration", std::string("ECC refinement did not converge; keeping the phase-correlation estimate (") +
                                       ex.what() + ")");
      w = toAffine(init, cs);
      w.convertTo(w, CV_32F);
    }
    if (e > ecc) ecc = e, warp = w;
  }
  cv::Mat w64;
  warp.convertTo(w64, CV_64F);
  {
    std::ostringstream o;
    o << "ECC " << ecc << " warp " << w64.reshape(1, 1);
    log::debug("registration", o.str());
  }
  // Back to full-image coordinates: full = T(crop.tl) · W · T(-crop.tl).
  const cv::Matx33d W = to33(w64);
  const cv::Matx33d T(1, 0, crop.x, 0, 1, crop.y, 0, 0, 1), Ti(1, 0, -crop.x, 0, 1, -crop.y, 0, 0, 1);
  (void)cc;
  const RigidTransform out = fromAffine(T * W * Ti, reference.size());
  if (score) *score = ecc;
  return out;
}

// ---------------------------------------------------------------------------------------------
Json Registration::toJson() const {
  Json j;
  j["reference"] = reference;
  Json c = Json::object();
  for (const auto& [id, t] : conditions) c[id] = {{"dx_px", t.dx_px}, {"dy_px", t.dy_px}, {"rotation_deg", t.rotation_deg}};
  j["conditions"] = c;
  Json a = Json::object();
  for (const auto& [id, an] : anchors)
    a[id] = {{"time_s", an.time_s},
             {"dx_px", an.t.dx_px},
             {"dy_px", an.t.dy_px},
             {"rotation_deg", an.t.rotation_deg},
             {"ecc", an.ecc}};
  j["anchors"] = a;
  return j;
}

Registration Registration::fromJson(const JsonRef& j) {
  j.requireObject();
  Registration r;
  r.reference = j["reference"].str();
  const JsonRef c = j["conditions"];
  c.requireObject();
  auto rigid = [](const JsonRef& e) {
    RigidTransform t;
    t.dx_px = e["dx_px"].num();
    t.dy_px = e["dy_px"].num();
    t.rotation_deg = e.numOr("rotation_deg", 0.0);
    if (std::abs(t.rotation_deg) >= 90) e["rotation_deg"].fail("rotation of " + fmt(t.rotation_deg) + "° is not a drift");
    return t;
  };
  for (auto it = c.raw().begin(); it != c.raw().end(); ++it) r.conditions[it.key()] = rigid(c[it.key()]);
  if (j.has("anchors")) {
    const JsonRef a = j["anchors"];
    a.requireObject();
    for (auto it = a.raw().begin(); it != a.raw().end(); ++it) {
      const JsonRef e = a[it.key()];
      Anchor an;
      an.time_s = e.numOr("time_s", 0.0);
      an.t = rigid(e);
      an.ecc = e.numOr("ecc", 0.0);
      r.anchors[it.key()] = an;
    }
  }
  return r;
}

namespace {
// Capture time of a condition: the HDR image's time_s attribute when present, else the plan's.
double conditionTime(const Session& s, const LightCondition& c) {
  if (s.hasHdr(c.id)) {
    const ExrHeaderInfo h = readExrHeader(s.hdrPath(c.id));
    auto it = h.numbers.find("microdome.time_s");
    if (it != h.numbers.end() && std::isfinite(it->second)) return it->second;
  }
  return c.time_s;
}
}  // namespace

Registration registerSession(Session& s, const RegistrationOptions& opt, const ProgressFn& progress,
                             const CancelToken* cancel) {
  opt.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const CapturePlan& plan = s.plan();
  std::vector<const LightCondition*> allOn;
  for (const LightCondition* c : plan.ofKind(ConditionKind::AllOn))
    if (s.hasHdr(c->id)) allOn.push_back(c);
  if (allOn.empty())
    throw InputError(s.dir().string(), "capture_plan",
                     "registration needs the HDR image of at least one all-on condition (kind all_on); run `microdome hdr` "
                     "first or capture all-on frames");

  Registration reg;
  reg.reference = allOn.front()->id;
  const cv::Mat ref = s.readHdr(reg.reference);
  std::vector<std::pair<double, RigidTransform>> timeline;  // anchors by time
  const size_t steps = allOn.size() + 1;
  for (size_t i = 0; i < allOn.size(); ++i) {
    if (cancel) cancel->check();
    if (progress) progress(double(i) / double(steps), "registering " + allOn[i]->id);
    Registration::Anchor an;
    an.time_s = conditionTime(s, *allOn[i]);
    if (i == 0) {
      an.ecc = 1.0;
    } else {
      an.t = registerImages(ref, s.readHdr(allOn[i]->id), opt, &an.ecc);
      if (an.ecc < 0.5)
        log::warning("registration", allOn[i]->id + ": low ECC correlation " + fmt(an.ecc, 3) +
                                         " against " + reg.reference + "; the estimate may be wrong");
    }
    log::debug("registration", allOn[i]->id + ": dx " + fmt(an.t.dx_px) + " px, dy " + fmt(an.t.dy_px) + " px, rot " +
                                   fmt(an.t.rotation_deg) + "°");
    reg.anchors[allOn[i]->id] = an;
    timeline.emplace_back(an.time_s, an.t);
  }
  std::stable_sort(timeline.begin(), timeline.end(), [](const auto& x, const auto& y) { return x.first < y.first; });

  if (progress) progress(double(allOn.size()) / double(steps), "interpolating drift");
  for (const LightCondition& c : plan.conditions) {
    if (!s.hasHdr(c.id)) continue;
    auto an = reg.anchors.find(c.id);
    if (an != reg.anchors.end()) {
      reg.conditions[c.id] = an->second.t;
      continue;
    }
    reg.conditions[c.id] = interpolateDrift(timeline, conditionTime(s, c), opt.interpolation);
  }

  Json doc = reg.toJson();
  doc["method"] = std::string("all-on anchors: ") + (opt.intensity == IntensityTransform::Log ? "log" : "linear") +
                  "-intensity phase correlation (Hann window) + rotation search by phase-correlation peak + ECC " +
                  std::string(opt.estimate_rotation ? "MOTION_EUCLIDEAN" : "MOTION_TRANSLATION") +
                  "; other conditions interpolated in time between the anchors (" +
                  (opt.interpolation == DriftInterpolation::Linear ? "linear" : "cubic Hermite, Bessel tangents") + ")";
  doc["convention"] = "transform maps reference pixel (col,row) to frame pixel: R(rot)(p - c) + c + (dx, dy), "
                      "c = ((w-1)/2, (h-1)/2), rot counter-clockwise on screen";
  s.writeResultJson("registration", doc);
  double maxShift = 0;
  for (const auto& [id, an] : reg.anchors) maxShift = std::max(maxShift, std::hypot(an.t.dx_px, an.t.dy_px));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.addHistory("register", {{"reference", reg.reference},
                            {"anchors", reg.anchors.size()},
                            {"conditions", reg.conditions.size()},
                            {"estimate_rotation", opt.estimate_rotation},
                            {"intensity", opt.intensity == IntensityTransform::Log ? "log" : "linear"},
                            {"interpolation", opt.interpolation == DriftInterpolation::Linear ? "linear" : "cubic"},
                            {"max_anchor_shift_px", maxShift},
                            {"seconds", secs}});
  if (progress) progress(1.0, "registration done");
  return reg;
}

Json RegistrationError::toJson() const {
  return {{"conditions", conditions},       {"anchors", anchors},
          {"mean_px", mean_px},             {"rms_px", rms_px},
          {"p95_px", p95_px},               {"max_px", max_px},
          {"anchors_rms_px", anchors_rms_px}, {"interpolated_rms_px", interpolated_rms_px},
          {"true_max_shift_px", true_max_shift_px}, {"worst", worst}};
}

RegistrationError registrationError(const Registration& est, const JsonRef& drift, cv::Size size) {
  const JsonRef conds = drift["conditions"];
  conds.requireObject();
  auto rigid = [](const JsonRef& e) {
    return RigidTransform{e["dx_px"].num(), e["dy_px"].num(), e.numOr("rotation_deg", 0.0)};
  };
  cv::Matx33d refInv = cv::Matx33d::eye();
  if (conds.has(est.reference)) refInv = to33(toAffine(inverse(rigid(conds[est.reference])), size));
  RegistrationError r;
  std::vector<double> all, anchors, interp;
  for (const auto& [id, t] : est.conditions) {
    if (!conds.has(id)) continue;
    const RigidTransform truth = rigid(conds[id]);
    r.true_max_shift_px = std::max(r.true_max_shift_px, std::hypot(truth.dx_px, truth.dy_px));
    const cv::Matx33d T = to33(toAffine(truth, size)) * refInv;
    const cv::Matx33d E = to33(toAffine(t, size));
    double sum = 0;
    int n = 0;
    for (int i = 0; i < 9; ++i)
      for (int j = 0; j < 9; ++j) {
        const cv::Vec3d p((size.width - 1) * i / 8.0, (size.height - 1) * j / 8.0, 1);
        const cv::Vec3d a = T * p, b = E * p;
        sum += (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]);
        ++n;
      }
    const double e = std::sqrt(sum / n);
    all.push_back(e);
    (est.anchors.count(id) ? anchors : interp).push_back(e);
    if (e > r.max_px) r.max_px = e, r.worst = id;
  }
  auto rms = [](const std::vector<double>& v) {
    double s2 = 0;
    for (double x : v) s2 += x * x;
    return v.empty() ? 0.0 : std::sqrt(s2 / double(v.size()));
  };
  r.conditions = int(all.size());
  r.anchors = int(anchors.size());
  if (!all.empty()) {
    double s1 = 0;
    for (double x : all) s1 += x;
    r.mean_px = s1 / double(all.size());
    r.rms_px = rms(all);
    std::vector<double> sorted = all;
    std::sort(sorted.begin(), sorted.end());
    r.p95_px = sorted[std::min(sorted.size() - 1, size_t(std::ceil(0.95 * double(sorted.size()))) - 1)];
  }
  r.anchors_rms_px = rms(anchors);
  r.interpolated_rms_px = rms(interp);
  return r;
}

std::optional<Registration> loadRegistration(const Session& s) {
  if (!s.hasResult("registration.json")) return std::nullopt;
  const Json doc = s.readResultJson("registration");
  return Registration::fromJson(JsonRef(doc, (s.resultsDir() / "registration.json").string()));
}

// ---------------------------------------------------------------------------------------------
namespace {

cv::Mat toRgb(cv::Mat m) {
  if (m.channels() == 3) return m;
  cv::Mat out;
  cv::merge(std::vector<cv::Mat>{m, m, m}, out);
  return out;
}

class SessionImageSource final : public ImageSource {
public:
  explicit SessionImageSource(const Session& s) : s_(s), reg_(loadRegistration(s)) {
    size_ = {s.rig().camera.width, s.rig().camera.height};
  }

  cv::Size size() const override { return size_; }
  bool registered() const override { return reg_.has_value(); }

  cv::Mat read(const std::string& condition, const cv::Rect& roi) const override {
    if (roi.width <= 0 || roi.height <= 0 || roi.x < 0 || roi.y < 0 || roi.x + roi.width > size_.width ||
        roi.y + roi.height > size_.height)
      throw InputError(s_.dir().string(), "roi",
                       "region " + std::to_string(roi.width) + "x" + std::to_string(roi.height) + "+" + std::to_string(roi.x) +
                           "+" + std::to_string(roi.y) + " is not inside the " + std::to_string(size_.width) + "x" +
                           std::to_string(size_.height) + " image");
    RigidTransform t;
    if (reg_) {
      auto it = reg_->conditions.find(condition);
      if (it != reg_->conditions.end()) t = it->second;
    }
    if (std::abs(t.dx_px) < 1e-6 && std::abs(t.dy_px) < 1e-6 && std::abs(t.rotation_deg) < 1e-9)
      return toRgb(s_.readHdr(condition, roi));

    // Registered pixel p (reference coords) = frame(A p). Read the frame's bounding box of A(roi).
    const cv::Matx33d A = to33(toAffine(t, size_));
    double minx = 1e300, miny = 1e300, maxx = -1e300, maxy = -1e300;
    for (int k = 0; k < 4; ++k) {
      const double x = roi.x + ((k & 1) ? roi.width - 1 : 0), y = roi.y + ((k & 2) ? roi.height - 1 : 0);
      const double fx = A(0, 0) * x + A(0, 1) * y + A(0, 2), fy = A(1, 0) * x + A(1, 1) * y + A(1, 2);
      minx = std::min(minx, fx), maxx = std::max(maxx, fx), miny = std::min(miny, fy), maxy = std::max(maxy, fy);
    }
    const int margin = 3;  // bicubic support (2) + rounding
    auto clampi = [](double v, int lo, int hi) { return std::clamp(int(v), lo, hi); };
    const int x0 = clampi(std::floor(minx) - margin, 0, size_.width - 1), x1 = clampi(std::ceil(maxx) + margin, 0, size_.width - 1);
    const int y0 = clampi(std::floor(miny) - margin, 0, size_.height - 1), y1 = clampi(std::ceil(maxy) + margin, 0, size_.height - 1);
    const cv::Rect region(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
    const cv::Mat src = toRgb(s_.readHdr(condition, region));
    // Output pixel q (roi-local) -> source-local: A (q + roi.tl) - region.tl.
    const cv::Matx33d Tin(1, 0, roi.x, 0, 1, roi.y, 0, 0, 1), Tout(1, 0, -region.x, 0, 1, -region.y, 0, 0, 1);
    const cv::Mat M = to23(Tout * A * Tin);
    cv::Mat out;
    cv::warpAffine(src, out, M, roi.size(), cv::INTER_CUBIC | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
    cv::max(out, 0.0, out);  // bicubic overshoot next to highlights; HDR data are non-negative
    return out;
  }

private:
  const Session& s_;
  std::optional<Registration> reg_;
  cv::Size size_;
};

}  // namespace

std::unique_ptr<ImageSource> openImageSource(const Session& s) { return std::make_unique<SessionImageSource>(s); }

}  // namespace md::reg
