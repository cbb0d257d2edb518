#include "core/calibration/white_target.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/core.hpp>

#include "core/calibration/calibration_file.hpp"
#include "core/image/exr_io.hpp"
#include "core/registration/registration.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace fs = std::filesystem;

namespace md::calibration {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

double median(std::vector<double>& v) {
  if (v.empty()) return 0;
  const size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(h), v.end());
  double m = v[h];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + long(h)));
  return m;
}

Eigen::Vector3d readVec(const JsonRef& j) {
  const auto a = j.vec3();
  return {a[0], a[1], a[2]};
}

// The log residual of one LED and block: log Y - v_b - log m(n) + log h, m = falloff · c · (1 +
// frac(acos c)), c = n·d, n = normalise(t0, t1, 1), log h = sum a_j x^j (x = 1 - cos of the LED's
// angle from the camera axis; only with an intensity reference, else a = 0); divided by the LED's
// standard deviation.
constexpr int kRefDegree = 4;
struct LogShading {
  Eigen::Vector3d d;
  double log_fall, log_y, inv_sigma, zen, gra, x;
  template <typename T>
  bool operator()(const T* t, const T* v, const T* a, T* res) const {
    using std::acos;
    using std::log;
    using std::sqrt;
    const T norm = sqrt(t[0] * t[0] + t[1] * t[1] + T(1));
    T c = (t[0] * d.x() + t[1] * d.y() + T(d.z())) / norm;
    if (c < T(1e-4)) c = T(1e-4);
    const T theta = acos(c);
    const T frac = T(zen) + T(gra - zen) * theta / T(0.5 * kPi);
    T logh = T(0);
    double xp = 1;
    for (int j = 0; j < kRefDegree; ++j) {
      xp *= x;
      logh += a[j] * xp;
    }
    res[0] = (T(log_y) - v[0] - log(c * (T(1) + frac)) - T(log_fall) + logh) * T(inv_sigma);
    return true;
  }
};

Eigen::Vector3d normalFromT(const double* t) { return Eigen::Vector3d(t[0], t[1], 1.0).normalized(); }

double signal(const Eigen::Vector3d& rgb) { return rgb.x() + rgb.y() + rgb.z(); }
}  // namespace

void WhiteTargetOptions::validate() const {
  auto need = [](bool ok, const char* f, const std::string& why) {
    if (!ok) throw InputError("white-target options", f, why);
  };
  need(block_px >= 1 && block_px <= 256, "block_px", "must be 1 .. 256");
  need(stray_zenith >= 0 && stray_zenith < 1 && stray_grazing >= 0 && stray_grazing < 1, "stray", "stray fractions must be in [0, 1)");
  need(max_zenith_deg > 10 && max_zenith_deg < 90, "max_zenith_deg", "must be 10 .. 90°");
  need(min_signal >= 0 && min_signal < 1, "min_signal", "must be 0 .. 1");
  need(position_sigma_mm >= 0 && position_sigma_mm < 20, "position_sigma_mm", "must be 0 .. 20 mm");
  need(intensity_spread > 0 && intensity_spread < 1, "intensity_spread", "must be in (0, 1)");
  need(huber_sigmas > 0, "huber_sigmas", "must be positive");
  need(poly_degree >= 0 && poly_degree <= 4, "poly_degree", "must be 0 .. 4");
}

WhiteTargetData readWhiteTarget(const Session& s, const reg::ImageSource& src, int block_px) {
  WhiteTargetData d;
  d.where = s.dir().string();
  d.size = src.size();
  d.block_px = std::max(1, block_px);
  const Rig& rig = s.rig();
  if (d.size.width != rig.camera.width || d.size.height != rig.camera.height)
    throw InputError((s.dir() / "session.json").string(), "rig/camera", "the HDR images are not the camera's size");
  for (const auto* c : s.plan().ofKind(ConditionKind::Point)) {
    if (!s.hasHdr(c->id)) continue;
    if (c->led < 0 || size_t(c->led) >= rig.lights.size()) continue;
    d.leds.push_back(c->led);
    d.ids.push_back(c->id);
  }
  if (d.leds.size() < 6)
    throw InputError((s.dir() / "hdr").string(), "",
                     "a white-target calibration needs point-light HDR images of at least 6 LEDs (found " + std::to_string(d.leds.size()) +
                         "); capture the white target with the points plan (simulate --preset white-target --plan points)");
  const int B = d.block_px, W = d.size.width, H = d.size.height;
  d.blocks_x = (W + B - 1) / B;
  d.blocks_y = (H + B - 1) / B;
  for (int by = 0; by < d.blocks_y; ++by)
    for (int bx = 0; bx < d.blocks_x; ++bx) {
      const int x0 = bx * B, y0 = by * B, x1 = std::min(W, x0 + B), y1 = std::min(H, y0 + B);
      d.block_centre_px.emplace_back(0.5 * (x0 + x1 - 1), 0.5 * (y0 + y1 - 1));
    }
  d.value.resize(d.leds.size());
  std::vector<double> buf;
  for (size_t i = 0; i < d.leds.size(); ++i) {
    const cv::Mat img = src.read(d.ids[i]);
    if (img.type() != CV_32FC3 || img.size() != d.size)
      throw InputError(s.hdrPath(d.ids[i]).string(), "", "expected an RGB HDR image of the camera's size");
    auto& out = d.value[i];
    out.reserve(d.block_centre_px.size());
    for (int by = 0; by < d.blocks_y; ++by)
      for (int bx = 0; bx < d.blocks_x; ++bx) {
        const int x0 = bx * B, y0 = by * B, x1 = std::min(W, x0 + B), y1 = std::min(H, y0 + B);
        Eigen::Vector3d m;
        for (int k = 0; k < 3; ++k) {
          buf.clear();
          for (int y = y0; y < y1; ++y) {
            const auto* p = img.ptr<cv::Vec3f>(y);
            for (int x = x0; x < x1; ++x)
              if (std::isfinite(p[x][k])) buf.push_back(p[x][k]);
          }
          m[k] = median(buf);
        }
        out.push_back(m);
      }
  }
  return d;
}

Rig stageFrameRig(const Rig& camera_rig, const Eigen::Vector3d& normal) {
  const Eigen::Matrix3d R = calibration::cameraToStage(normal);
  Rig r = camera_rig;
  for (auto& l : r.lights) {
    l.position_mm = R * l.position_mm;
    l.direction = (R * l.direction).normalized();
  }
  r.camera.view = (R * camera_rig.camera.view).normalized();
  return r;
}

double whiteTargetModel(const Rig& stage_rig, size_t led, double col, double row, const WhiteTargetOptions& opt) {
  const Eigen::Vector3d p = stage_rig.pixelPosition_mm(col, row, 0.0);
  const Eigen::Vector3d d = stage_rig.lightDirection(led, p);
  return std::max(0.0, d.z()) * stage_rig.falloff(led, p) + stage_rig.strayIrradiance(led, p, opt.stray_zenith, opt.stray_grazing);
}

Json StageNormalResult::toJson() const {
  return {{"normal", {normal.x(), normal.y(), normal.z()}},
          {"tilt_deg", tilt_deg},
          {"azimuth_deg", azimuth_deg},
          {"view_stage_frame", {view_stage.x(), view_stage.y(), view_stage.z()}},
          {"leds_used", leds_used},
          {"leds_rejected", leds_rejected},
          {"rejected_ids", rejected},
          {"residual_rms", residual_rms},
          {"sigma_deg", sigma_deg},
          {"iterations", iterations}};
}

StageNormalResult solveStageNormal(const Rig& camera_rig, const WhiteTargetData& data, const WhiteTargetOptions& opt,
                                   const IntensityReference* reference) {
  opt.validate();
  const size_t L = data.leds.size(), NB = data.block_centre_px.size();
  const std::string where = data.where;
  if (camera_rig.light_model != LightModel::Point)
    throw InputError(where, "rig/light_model", "the stage normal from a white target needs near-field point lights");
  // The LEDs to use: inside the zenith limit (camera frame) with enough signal.
  std::vector<double> mean(L, 0.0);
  for (size_t i = 0; i < L; ++i) {
    double s = 0;
    for (const auto& v : data.value[i]) s += signal(v);
    mean[i] = s / double(NB);
  }
  std::vector<double> tmp = mean;
  const double med = median(tmp);
  std::vector<char> use(L, 0);
  for (size_t i = 0; i < L; ++i) {
    const Eigen::Vector3d u = camera_rig.lights[size_t(data.leds[i])].position_mm.normalized();
    use[i] = std::acos(std::clamp(u.z(), -1.0, 1.0)) * kDeg <= opt.max_zenith_deg && mean[i] > opt.min_signal * med;
    for (const auto& v : data.value[i])
      if (!(signal(v) > 0)) use[i] = 0;
  }
  // With a reference: log J_l - log falloff_l (field centre) per LED, and x_l = 1 - cos θ_l.
  std::vector<double> logRef(L, 0.0), xRef(L, 0.0);
  for (size_t i = 0; i < L; ++i) {
    const Eigen::Vector3d Lp = camera_rig.lights[size_t(data.leds[i])].position_mm;
    xRef[i] = 1.0 - Lp.normalized().dot(camera_rig.camera.view.normalized());
    if (!reference) continue;
    auto it = reference->flux.find(data.leds[i]);
    if (it == reference->flux.end() || !(it->second > 0)) {
      use[i] = 0;
      continue;
    }
    logRef[i] = std::log(it->second) - std::log(camera_rig.reference_distance_mm * camera_rig.reference_distance_mm / Lp.squaredNorm());
  }
  const double spread = reference ? reference->sigma : opt.intensity_spread;
  double a[kRefDegree] = {0, 0, 0, 0};
  double t[2] = {0, 0};
  std::vector<double> v(NB, 0.0);
  StageNormalResult res;
  // Each pass: geometry in the camera frame at the current normal (pixel positions on the tilted
  // stage), then a robust weighted least squares for the normal and the blocks' scales; LEDs whose
  // mean residual is beyond 4 standard deviations are dropped for the next pass.
  for (int pass = 0; pass < 3; ++pass) {
    const Eigen::Vector3d n0 = normalFromT(t);
    const Eigen::Matrix3d Rt = calibration::cameraToStage(n0).transpose();  // stage -> camera
    struct Geo { Eigen::Vector3d d; double log_fall; };
    std::vector<std::vector<Geo>> geo(L, std::vector<Geo>(NB));
    std::vector<double> inv_sigma(L, 0.0);
    for (size_t i = 0; i < L; ++i) {
      if (!use[i]) continue;
      const Eigen::Vector3d Lp = camera_rig.lights[size_t(data.leds[i])].position_mm;
      for (size_t b = 0; b < NB; ++b) {
        const Eigen::Vector3d x = Rt * camera_rig.pixelPosition_mm(data.block_centre_px[b].x(), data.block_centre_px[b].y(), 0.0);
        const Eigen::Vector3d dv = Lp - x;
        geo[i][b] = {dv.normalized(), std::log(camera_rig.reference_distance_mm * camera_rig.reference_distance_mm / dv.squaredNorm())};
      }
      const double c = std::max(0.05, geo[i][NB / 2].d.dot(n0));
      const double tan_t = std::sqrt(std::max(0.0, 1 - c * c)) / c;
      const double sp = tan_t * opt.position_sigma_mm / Lp.norm();
      inv_sigma[i] = 1.0 / std::sqrt(spread * spread + sp * sp);
    }
    // Start the blocks' scales at their mean residual.
    for (size_t b = 0; b < NB; ++b) {
      double s = 0, w = 0;
      for (size_t i = 0; i < L; ++i) {
        if (!use[i]) continue;
        const double c = std::max(1e-4, geo[i][b].d.dot(n0));
        const double frac = opt.stray_zenith + (opt.stray_grazing - opt.stray_zenith) * std::acos(c) / (0.5 * kPi);
        double logh = 0, xp = 1;
        for (int j = 0; j < kRefDegree; ++j) logh += a[j] * (xp *= xRef[i]);
        s += std::log(signal(data.value[i][b])) - logRef[i] - std::log(c * (1 + frac)) - geo[i][b].log_fall + logh;
        w += 1;
      }
      v[b] = w > 0 ? s / w : 0;
    }
    ceres::Problem problem;
    for (size_t i = 0; i < L; ++i) {
      if (!use[i]) continue;
      for (size_t b = 0; b < NB; ++b) {
        auto* f = new ceres::AutoDiffCostFunction<LogShading, 1, 2, 1, kRefDegree>(
            new LogShading{geo[i][b].d, geo[i][b].log_fall, std::log(signal(data.value[i][b])) - logRef[i], inv_sigma[i], opt.stray_zenith,
                           opt.stray_grazing, xRef[i]});
        problem.AddResidualBlock(f, new ceres::HuberLoss(opt.huber_sigmas), t, &v[b], a);
      }
    }
    if (!reference && problem.HasParameterBlock(a)) problem.SetParameterBlockConstant(a);
    if (problem.NumResidualBlocks() == 0)
      throw InputError(where, "hdr", "no LED lights the white target usably (every image dark, saturated or beyond the zenith limit)");
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_SCHUR;
    so.max_num_iterations = 100;
    so.function_tolerance = 1e-12;
    so.parameter_tolerance = 1e-12;
    so.num_threads = 2;
    ceres::Solver::Summary sum;
    ceres::Solve(so, &problem, &sum);
    res.iterations += int(sum.iterations.size());
    // Per-LED mean residuals (log), the rejection, and the standard error from the per-LED
    // residuals (their noise is common to the LED's blocks, so the LEDs are the samples).
    const Eigen::Vector3d n = normalFromT(t);
    std::vector<double> e(L, 0.0);
    Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
    double ss = 0;
    int used = 0;
    for (size_t i = 0; i < L; ++i) {
      if (!use[i]) continue;
      double s = 0;
      Eigen::Vector2d g = Eigen::Vector2d::Zero();
      for (size_t b = 0; b < NB; ++b) {
        const LogShading r{geo[i][b].d, geo[i][b].log_fall, std::log(signal(data.value[i][b])) - logRef[i], 1.0, opt.stray_zenith,
                           opt.stray_grazing, xRef[i]};
        double out = 0;
        r(t, &v[b], a, &out);
        s += out;
        for (int k = 0; k < 2; ++k) {
          double tp[2] = {t[0], t[1]}, tm[2] = {t[0], t[1]};
          tp[k] += 1e-6;
          tm[k] -= 1e-6;
          double op = 0, om = 0;
          r(tp, &v[b], a, &op);
          r(tm, &v[b], a, &om);
          g[k] += (op - om) / 2e-6;
        }
      }
      e[i] = s / double(NB);
      g /= double(NB);
      JtJ += inv_sigma[i] * inv_sigma[i] * g * g.transpose();
      ss += e[i] * e[i] * inv_sigma[i] * inv_sigma[i];
      ++used;
    }
    const double chi = used > 3 ? std::sqrt(ss / (used - 2)) : 1.0;
    const Eigen::Matrix2d cov = JtJ.inverse() * chi * chi;
    res.sigma_deg = std::sqrt(0.5 * (cov(0, 0) + cov(1, 1))) * kDeg;
    double rr = 0;
    for (size_t i = 0; i < L; ++i)
      if (use[i]) rr += e[i] * e[i];
    res.residual_rms = used > 0 ? std::sqrt(rr / used) : 0;
    int dropped = 0;
    if (pass < 2)
      for (size_t i = 0; i < L; ++i)
        if (use[i] && std::abs(e[i]) * inv_sigma[i] > 4.0 * std::max(1.0, chi)) {
          use[i] = 0;
          ++dropped;
        }
    res.normal = n;
    if (pass >= 1 && dropped == 0) break;
  }
  res.used.clear();
  for (size_t i = 0; i < L; ++i)
    if (use[i]) res.used.push_back(data.leds[i]);
    else res.rejected.push_back(camera_rig.lights[size_t(data.leds[i])].id);
  res.leds_used = int(res.used.size());
  res.leds_rejected = int(L) - res.leds_used;
  res.tilt_deg = std::acos(std::clamp(res.normal.z(), -1.0, 1.0)) * kDeg;
  res.azimuth_deg = std::atan2(res.normal.y(), res.normal.x()) * kDeg;
  res.view_stage = (calibration::cameraToStage(res.normal) * camera_rig.camera.view).normalized();
  return res;
}

IntensityReference chromeBallReference(const Session& ball, const reg::ImageSource& src, const FlatField* ff, const BallFluxOptions& o) {
  if (!(o.window_px >= 1 && o.annulus_inner_px > o.window_px && o.annulus_outer_px > o.annulus_inner_px))
    throw InputError("chrome-ball reference", "window_px", "needs 1 <= window < inner annulus < outer annulus");
  IntensityReference ref;
  ref.source = fs::absolute(ball.dir()).lexically_normal().string();
  const cv::Size sz = src.size();
  const int R = o.annulus_outer_px;
  std::vector<double> ring[3];
  for (const auto* c : ball.plan().ofKind(ConditionKind::Point)) {
    if (!ball.hasHdr(c->id) || c->led < 0 || size_t(c->led) >= ball.rig().lights.size()) continue;
    cv::Mat img = src.read(c->id);
    if (ff && !ff->empty()) ff->apply(img, cv::Rect(cv::Point(0, 0), sz), ball.rig().lights[size_t(c->led)].id);
    // The highlight: the brightest pixel (R + G + B).
    double best = -1;
    cv::Point at(-1, -1);
    for (int y = 0; y < sz.height; ++y) {
      const auto* p = img.ptr<cv::Vec3f>(y);
      for (int x = 0; x < sz.width; ++x) {
        const double v = double(p[x][0]) + p[x][1] + p[x][2];
        if (v > best) best = v, at = {x, y};
      }
    }
    if (at.x < R || at.y < R || at.x >= sz.width - R || at.y >= sz.height - R || !(best > 0)) {
      ++ref.skipped;
      continue;
    }
    for (auto& r : ring) r.clear();
    double sum[3] = {0, 0, 0};
    int n = 0;
    for (int dy = -R; dy <= R; ++dy)
      for (int dx = -R; dx <= R; ++dx) {
        const int r2 = dx * dx + dy * dy;
        const cv::Vec3f v = img.at<cv::Vec3f>(at.y + dy, at.x + dx);
        if (r2 <= o.window_px * o.window_px) {
          for (int k = 0; k < 3; ++k) sum[k] += v[k];
          ++n;
        } else if (r2 >= o.annulus_inner_px * o.annulus_inner_px && r2 <= R * R)
          for (int k = 0; k < 3; ++k) ring[k].push_back(v[k]);
      }
    double flux = 0;
    for (int k = 0; k < 3; ++k) flux += sum[k] - n * median(ring[k]);
    if (!(flux > 0)) {
      ++ref.skipped;
      continue;
    }
    ref.flux[c->led] = flux;
    ++ref.found;
  }
  if (ref.found < 6)
    throw InputError((ball.dir() / "hdr").string(), "",
                     "the chrome-ball reference needs highlights of at least 6 LEDs (found " + std::to_string(ref.found) + ")");
  return ref;
}

std::vector<double> polyTerms(double u, double v, int degree) {
  std::vector<double> t;
  for (int total = 0; total <= degree; ++total)
    for (int j = 0; j <= total; ++j) t.push_back(std::pow(u, total - j) * std::pow(v, j));
  return t;
}

Eigen::Vector2d polyCoords(double col, double row, int w, int h) {
  return {w > 1 ? 2.0 * col / (w - 1) - 1.0 : 0.0, h > 1 ? 2.0 * row / (h - 1) - 1.0 : 0.0};
}

IntensityResult measureIntensities(const Rig& camera_rig, const Eigen::Vector3d& normal, const WhiteTargetData& data,
                                   const reg::ImageSource& src, const WhiteTargetOptions& opt) {
  opt.validate();
  const Rig stage = stageFrameRig(camera_rig, normal);
  const size_t L = data.leds.size(), NB = data.block_centre_px.size();
  const int W = data.size.width, H = data.size.height;
  IntensityResult out;
  out.poly_degree = opt.poly_degree;
  // Block ratios to the model and each LED's field mean.
  std::vector<std::vector<Eigen::Vector3d>> ratio(L, std::vector<Eigen::Vector3d>(NB));
  std::vector<Eigen::Vector3d> s(L, Eigen::Vector3d::Zero());
  std::vector<char> ok(L, 1);
  for (size_t i = 0; i < L; ++i) {
    for (size_t b = 0; b < NB; ++b) {
      const double m = whiteTargetModel(stage, size_t(data.leds[i]), data.block_centre_px[b].x(), data.block_centre_px[b].y(), opt);
      if (!(m > 1e-6)) ok[i] = 0;
      ratio[i][b] = data.value[i][b] / std::max(m, 1e-12);
      s[i] += ratio[i][b];
    }
    s[i] /= double(NB);
    if (!(s[i].minCoeff() > 0)) ok[i] = 0;
  }
  // The common flat field at full resolution: the mean over the LEDs of the image over the model,
  // each divided by its field mean.
  cv::Mat acc(data.size, CV_64FC3, cv::Scalar::all(0));
  int n_ok = 0;
  for (size_t i = 0; i < L; ++i) {
    if (!ok[i]) continue;
    const cv::Mat img = src.read(data.ids[i]);
    const size_t k = size_t(data.leds[i]);
    const Eigen::Vector3d inv = s[i].cwiseInverse();
    cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
      for (int r = rows.start; r < rows.end; ++r) {
        const auto* p = img.ptr<cv::Vec3f>(r);
        auto* a = acc.ptr<cv::Vec3d>(r);
        for (int c = 0; c < W; ++c) {
          const double m = std::max(1e-12, whiteTargetModel(stage, k, c, r, opt));
          for (int q = 0; q < 3; ++q) a[c][q] += double(p[c][q]) / m * inv[q];
        }
      }
    });
    ++n_ok;
  }
  if (n_ok == 0) throw InputError(data.where, "hdr", "no LED lights the white target usably");
  acc /= double(n_ok);
  const cv::Scalar mu = cv::mean(acc);
  cv::Mat ff;
  acc.convertTo(ff, CV_32FC3);
  std::vector<cv::Mat> ch;
  cv::split(ff, ch);
  for (int q = 0; q < 3; ++q) ch[size_t(q)] /= mu[q];
  cv::merge(ch, out.flat_field);
  double mn = 1e30, mx = -1e30;
  for (int q = 0; q < 3; ++q) {
    double a, b;
    cv::minMaxLoc(ch[size_t(q)], &a, &b);
    mn = std::min(mn, a);
    mx = std::max(mx, b);
  }
  out.flat_field_min = mn;
  out.flat_field_max = mx;
  // The flat field per block (its mean over the block), then each LED's residual polynomial.
  const int B = data.block_px;
  std::vector<Eigen::Vector3d> Fb(NB);
  std::vector<std::vector<double>> terms(NB);
  for (int by = 0, b = 0; by < data.blocks_y; ++by)
    for (int bx = 0; bx < data.blocks_x; ++bx, ++b) {
      const cv::Rect rr(bx * B, by * B, std::min(B, W - bx * B), std::min(B, H - by * B));
      const cv::Scalar m = cv::mean(out.flat_field(rr));
      Fb[size_t(b)] = {m[0], m[1], m[2]};
      const Eigen::Vector2d uv = polyCoords(data.block_centre_px[size_t(b)].x(), data.block_centre_px[size_t(b)].y(), W, H);
      terms[size_t(b)] = polyTerms(uv.x(), uv.y(), opt.poly_degree);
    }
  const int T = int(terms[0].size());
  Eigen::MatrixXd A(static_cast<Eigen::Index>(NB), T);
  for (size_t b = 0; b < NB; ++b)
    for (int j = 0; j < T; ++j) A(long(b), j) = terms[b][size_t(j)];
  const auto qr = A.colPivHouseholderQr();
  const bool polyOk = long(NB) >= T && qr.rank() == T;
  Eigen::Vector3d meanS = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < L; ++i)
    if (ok[i]) meanS += s[i];
  meanS /= double(n_ok);
  for (size_t i = 0; i < L; ++i) {
    if (!ok[i]) continue;
    LedIntensity li;
    li.index = size_t(data.leds[i]);
    li.id = camera_rig.lights[li.index].id;
    li.raw = s[i];
    li.intensity_rgb = s[i].cwiseQuotient(meanS);
    double rr = 0;
    for (int q = 0; q < 3; ++q) {
      Eigen::VectorXd y(static_cast<Eigen::Index>(NB));
      for (size_t b = 0; b < NB; ++b) y[long(b)] = ratio[i][b][q] / (s[i][q] * Fb[b][q]) - 1.0;
      Eigen::VectorXd c = polyOk ? Eigen::VectorXd(qr.solve(y)) : Eigen::VectorXd::Zero(T);
      li.poly[size_t(q)].assign(c.data(), c.data() + T);
      const Eigen::VectorXd e = y - A * c;
      rr += e.squaredNorm();
    }
    li.residual_rms = std::sqrt(rr / (3.0 * double(NB)));
    out.leds.push_back(std::move(li));
  }
  return out;
}

void FlatField::apply(cv::Mat& image, const cv::Rect& roi, int led_id) const {
  if (empty()) return;
  CV_Assert(image.type() == CV_32FC3 && image.size() == roi.size());
  const cv::Rect full(0, 0, common.cols, common.rows);
  if ((roi & full) != roi) throw InputError("flat field", "roi", "the region lies outside the flat field's map");
  const std::array<std::vector<double>, 3>* q = nullptr;
  if (led_id >= 0) {
    auto it = poly.find(led_id);
    if (it != poly.end()) q = &it->second;
  }
  for (int r = 0; r < roi.height; ++r) {
    auto* p = image.ptr<cv::Vec3f>(r);
    const auto* f = common.ptr<cv::Vec3f>(roi.y + r);
    for (int c = 0; c < roi.width; ++c) {
      double corr[3] = {1, 1, 1};
      if (q) {
        const Eigen::Vector2d uv = polyCoords(roi.x + c, roi.y + r, common.cols, common.rows);
        const std::vector<double> t = polyTerms(uv.x(), uv.y(), degree);
        for (int k = 0; k < 3; ++k)
          for (size_t j = 0; j < t.size() && j < (*q)[size_t(k)].size(); ++j) corr[k] += (*q)[size_t(k)][j] * t[j];
      }
      for (int k = 0; k < 3; ++k) {
        const double div = double(f[roi.x + c][k]) * corr[k];
        p[c][k] = div > 1e-6 ? float(p[c][k] / div) : p[c][k];
      }
    }
  }
}

FlatField loadFlatField(const fs::path& dir) {
  const calibration::CalibrationFile cal = calibration::CalibrationFile::open(dir);
  const std::string file = cal.jsonPath().string();
  const JsonRef sec = JsonRef(cal.doc(), file)["sections"]["intensity"];
  FlatField ff;
  if (!sec.has("flat_field")) return ff;
  const fs::path map = cal.dir() / sec["flat_field"].str();
  if (!fs::exists(map)) throw InputError(file, "/sections/intensity/flat_field", "the flat field's map " + map.string() + " is missing");
  ff.common = readExr(map);
  if (ff.common.type() != CV_32FC3) throw InputError(map.string(), "", "the flat field must be an RGB image");
  ff.degree = int(sec.has("flat_field_poly_degree") ? sec["flat_field_poly_degree"].integer() : 2);
  const JsonRef leds = sec["leds"];
  for (size_t i = 0; i < leds.size(); ++i) {
    if (!leds[i].has("flat_field_poly")) continue;
    std::array<std::vector<double>, 3> c;
    const JsonRef p = leds[i]["flat_field_poly"];
    if (p.size() != 3) p.fail("expected three lists of coefficients (R, G, B)");
    for (size_t k = 0; k < 3; ++k) c[k] = p[k].numbers();
    ff.poly[int(leds[i]["id"].integer())] = std::move(c);
  }
  return ff;
}

namespace {
class FlatFieldSource : public reg::ImageSource {
public:
  FlatFieldSource(const Session& s, std::unique_ptr<reg::ImageSource> inner, FlatField ff) : inner_(std::move(inner)), ff_(std::move(ff)) {
    if (!ff_.empty() && (ff_.common.cols != inner_->size().width || ff_.common.rows != inner_->size().height))
      throw InputError((s.dir() / "session.json").string(), "calibration",
                       "the flat field is " + std::to_string(ff_.common.cols) + "x" + std::to_string(ff_.common.rows) +
                           " but the session's images are " + std::to_string(inner_->size().width) + "x" + std::to_string(inner_->size().height));
    for (const auto& c : s.plan().conditions)
      led_[c.id] = c.kind == ConditionKind::Point && c.led >= 0 && size_t(c.led) < s.rig().lights.size() ? s.rig().lights[size_t(c.led)].id : -1;
  }
  cv::Mat read(const std::string& condition, const cv::Rect& roi) const override {
    cv::Mat img = inner_->read(condition, roi).clone();
    auto it = led_.find(condition);
    ff_.apply(img, roi, it == led_.end() ? -1 : it->second);
    return img;
  }
  cv::Size size() const override { return inner_->size(); }
  bool registered() const override { return inner_->registered(); }

private:
  std::unique_ptr<reg::ImageSource> inner_;
  FlatField ff_;
  std::map<std::string, int> led_;
};
}  // namespace

std::unique_ptr<reg::ImageSource> flatFieldedSource(const Session& s, std::unique_ptr<reg::ImageSource> inner, FlatField ff) {
  return std::make_unique<FlatFieldSource>(s, std::move(inner), std::move(ff));
}

std::unique_ptr<reg::ImageSource> calibratedImageSource(const Session& s) {
  auto src = reg::openImageSource(s);
  const Json& rec = s.calibration();
  if (!rec.is_object() || !rec.contains("file") || !rec["file"].is_string()) return src;
  const JsonRef r(rec, (s.dir() / "session.json").string(), "/calibration");
  if (!r.has("sections")) return src;
  bool hasIntensity = false;
  for (const auto& n : rec["sections"])
    if (n.is_string() && n.get<std::string>() == "intensity") hasIntensity = true;
  if (!hasIntensity) return src;
  // The session's own copy of the calibration (calibration/r<N>/), else the calibration folder.
  fs::path dir;
  if (r.has("copy_dir") && fs::exists(s.dir() / r["copy_dir"].str() / "calibration.json")) {
    dir = s.dir() / r["copy_dir"].str();
  } else {
    const fs::path file = r["file"].str();
    if (!fs::exists(file))
      throw InputError((s.dir() / "session.json").string(), "/calibration/file",
                       "the calibration applied to this session (" + file.string() + ") is missing; its flat field cannot be applied");
    dir = file.parent_path();
  }
  FlatField ff = loadFlatField(dir);
  if (ff.empty()) return src;
  return flatFieldedSource(s, std::move(src), std::move(ff));
}

WhiteTargetTruth readWhiteTargetTruth(const Session& s) {
  WhiteTargetTruth t;
  const fs::path p = s.groundTruthDir() / "rig_truth.json";
  if (!fs::exists(p)) return t;
  t.file = p.string();
  const Json doc = readJsonFile(p);
  const JsonRef j(doc, t.file);
  if (j.strOr("format", "") != "microdome-rig-truth") j.fail("not a MicroDome rig truth (format \"microdome-rig-truth\")");
  t.present = j.has("perturbed") ? j["perturbed"].boolean() : true;
  t.stage_normal = readVec(j["stage_normal"]).normalized();
  const JsonRef M = j["colour_matrix"];
  if (M.size() != 3) M.fail("expected a 3x3 matrix");
  for (size_t r = 0; r < 3; ++r) {
    const auto row = M[r].vec3();
    for (int c = 0; c < 3; ++c) t.colour_matrix(long(r), c) = row[size_t(c)];
  }
  t.vignetting = j.numOr("vignetting", 0.0);
  const JsonRef leds = j["leds"];
  for (size_t i = 0; i < leds.size(); ++i) {
    const int id = int(leds[i]["id"].integer());
    t.intensity_rgb[id] = readVec(leds[i]["intensity_rgb"]);
    if (leds[i].has("position_mm")) t.position_mm[id] = readVec(leds[i]["position_mm"]);
  }
  return t;
}

Rig withTrueLightPositions(const Rig& camera_rig, const WhiteTargetTruth& t) {
  Rig r = camera_rig;
  for (auto& l : r.lights) {
    auto it = t.position_mm.find(l.id);
    if (it != t.position_mm.end()) l.position_mm = it->second;
  }
  return r;
}

double normalErrorDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.normalized().cross(b.normalized()).norm(), a.normalized().dot(b.normalized())) * kDeg;
}

Json intensityErrors(const IntensityResult& r, const WhiteTargetTruth& t, cv::Size size) {
  struct Stat {
    double ss = 0, sa = 0, mx = 0;
    int n = 0;
    void add(double e) { ss += e * e; sa += std::abs(e); mx = std::max(mx, std::abs(e)); ++n; }
    Json json() const { return {{"rms", n ? std::sqrt(ss / n) : 0.0}, {"mean_abs", n ? sa / n : 0.0}, {"max", mx}, {"values", n}}; }
  };
  std::vector<Eigen::Vector3d> meas, truthCam, truthLin, measLin;
  for (const auto& l : r.leds) {
    auto it = t.intensity_rgb.find(l.id);
    if (it == t.intensity_rgb.end()) continue;
    meas.push_back(l.intensity_rgb);
    truthCam.push_back(t.colour_matrix * it->second);
    truthLin.push_back(it->second);
    measLin.push_back(t.colour_matrix.inverse() * l.intensity_rgb);
  }
  auto normalise = [](std::vector<Eigen::Vector3d>& v) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& x : v) m += x;
    if (v.empty()) return;
    m /= double(v.size());
    for (auto& x : v) x = x.cwiseQuotient(m);
  };
  normalise(meas);
  normalise(truthCam);
  normalise(truthLin);
  normalise(measLin);
  Stat cam, lin;
  for (size_t i = 0; i < meas.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      cam.add(meas[i][k] / truthCam[i][k] - 1.0);
      lin.add(measLin[i][k] / truthLin[i][k] - 1.0);
    }
  Json j = {{"camera", cam.json()}, {"linear_srgb", lin.json()}};
  // The flat field against the truth's vignetting 1 - v r² / r_corner², both mean 1.
  if (!r.flat_field.empty() && r.flat_field.size() == size) {
    const int w = size.width, h = size.height;
    cv::Mat tv(size, CV_64F);
    const double cx = (w - 1) * 0.5, cy = (h - 1) * 0.5;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        tv.at<double>(y, x) = 1.0 - t.vignetting * ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (cx * cx + cy * cy + 1e-12);
    tv /= cv::mean(tv)[0];
    Stat ff;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const cv::Vec3f f = r.flat_field.at<cv::Vec3f>(y, x);
        for (int k = 0; k < 3; ++k) ff.add(double(f[k]) / tv.at<double>(y, x) - 1.0);
      }
    Json fj = ff.json();
    fj.erase("values");
    j["flat_field"] = fj;
  }
  return j;
}

namespace {
struct Setup {
  Session session;
  calibration::CalibrationFile cal;
  Rig nominal, camera_rig;
  std::string positions;      // where the light positions came from
  WhiteTargetOptions opt;
  WhiteTargetTruth truth;
};

Setup setUp(const fs::path& session_dir, const fs::path& cal_dir, const Json& options) {
  Session s = Session::open(session_dir, Session::Mode::ReadOnly);
  const std::string sj = (s.dir() / "session.json").string();
  Rig nominal = s.rig();
  const Json& prev = s.calibration();
  if (prev.is_object() && prev.contains("nominal_rig")) nominal = Rig::fromJson(JsonRef(prev["nominal_rig"], sj, "/calibration/nominal_rig"));
  if (nominal.light_model != LightModel::Point)
    throw InputError(sj, "rig/light_model", "the white-target calibration needs near-field point lights (this rig has directional lights)");
  calibration::CalibrationFile cal = calibration::CalibrationFile::openOrCreate(cal_dir, nominal);
  Setup st{std::move(s), std::move(cal), nominal, nominal, "session rig (nominal)", {}, {}};
  const JsonRef o(options, "options");
  st.opt.block_px = int(o.has("block_px") ? o["block_px"].integer() : std::max(8, std::max(nominal.camera.width, nominal.camera.height) / 32));
  st.opt.max_zenith_deg = o.numOr("max_zenith_deg", st.opt.max_zenith_deg);
  st.opt.poly_degree = int(o.has("poly_degree") ? o["poly_degree"].integer() : st.opt.poly_degree);
  st.truth = readWhiteTargetTruth(st.session);
  double sigma = 1.0;  // nominal positions: the dome's assembly tolerance
  if (st.cal.has("lights")) {
    const std::string file = st.cal.jsonPath().string();
    const JsonRef leds = JsonRef(st.cal.doc(), file)["sections"]["lights"]["leds"];
    std::map<int, Eigen::Vector3d> pos;
    for (size_t i = 0; i < leds.size(); ++i)
      if (leds[i].has("position_mm")) pos[int(leds[i]["id"].integer())] = readVec(leds[i]["position_mm"]);
    int n = 0;
    for (auto& l : st.camera_rig.lights) {
      auto it = pos.find(l.id);
      if (it != pos.end()) { l.position_mm = it->second; ++n; }
    }
    st.positions = "calibration lights section (" + std::to_string(n) + " LEDs measured)";
    sigma = 0.3;
  }
  if (o.has("truth_lights") && o["truth_lights"].boolean()) {
    if (!st.truth.present)
      throw InputError((st.session.groundTruthDir() / "rig_truth.json").string(), "",
                       "--truth-lights needs a simulated session with a perturbed rig (ground_truth/rig_truth.json)");
    st.camera_rig = withTrueLightPositions(st.camera_rig, st.truth);
    st.positions = "simulator's truth (evaluation)";
    sigma = 0.0;
  }
  st.opt.position_sigma_mm = o.has("position_sigma_mm") && o["position_sigma_mm"].raw().is_number() ? o["position_sigma_mm"].num() : sigma;
  if (st.cal.has("stray")) {
    const Json& sec = st.cal.section("stray");
    st.opt.stray_zenith = sec.value("zenith", st.opt.stray_zenith);
    st.opt.stray_grazing = sec.value("grazing", st.opt.stray_grazing);
  }
  st.opt.validate();
  return st;
}

Json vecJson(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json stageSection(const StageNormalResult& r, const Setup& st) {
  Json sec = r.toJson();
  const Eigen::Matrix3d R = calibration::cameraToStage(r.normal);
  Json m = Json::array();
  for (int i = 0; i < 3; ++i) m.push_back(Json::array({R(i, 0), R(i, 1), R(i, 2)}));
  sec["camera_to_stage"] = m;
  sec["source"] = fs::absolute(st.session.dir()).lexically_normal().string();
  sec["method"] = "photometric stereo on a flat white target: weighted robust least squares on log signals over LEDs and blocks, "
                  "the LEDs' intensity spread as noise (docs/calibration.md)";
  sec["light_positions"] = st.positions;
  sec["position_sigma_mm"] = st.opt.position_sigma_mm;
  sec["stray"] = {{"zenith", st.opt.stray_zenith}, {"grazing", st.opt.stray_grazing}};
  return sec;
}
}  // namespace

namespace {
// The stage normal for a calibration run: photometric stereo alone, or with the chrome-ball
// reference when options name a ball session ("ball"): a first solve gives the flat field that the
// ball's images are divided by, then the solve on W / J.
StageNormalResult solveNormal(Setup& st, const WhiteTargetData& data, const reg::ImageSource& src, const Json& options, Json& note) {
  StageNormalResult r = solveStageNormal(st.camera_rig, data, st.opt);
  if (!options.contains("ball") || !options["ball"].is_string() || options["ball"].get<std::string>().empty()) return r;
  const Session ball = Session::open(options["ball"].get<std::string>(), Session::Mode::ReadOnly);
  Rig ballNominal = ball.rig();
  const Json& prev = ball.calibration();
  if (prev.is_object() && prev.contains("nominal_rig"))
    ballNominal = Rig::fromJson(JsonRef(prev["nominal_rig"], (ball.dir() / "session.json").string(), "/calibration/nominal_rig"));
  st.cal.checkRig(ballNominal, (ball.dir() / "session.json").string());
  const IntensityResult first = measureIntensities(st.camera_rig, r.normal, data, src, st.opt);
  FlatField ff;
  ff.common = first.flat_field;
  ff.degree = first.poly_degree;
  for (const auto& l : first.leds) ff.poly[l.id] = l.poly;
  if (ball.rig().camera.width != data.size.width || ball.rig().camera.height != data.size.height)
    throw InputError((ball.dir() / "session.json").string(), "rig/camera", "the chrome-ball capture has another image size than the white target's");
  const auto bsrc = reg::openImageSource(ball);
  const IntensityReference ref = chromeBallReference(ball, *bsrc, &ff);
  const double without = r.tilt_deg;
  const double spreadAlone = r.residual_rms;
  r = solveStageNormal(st.camera_rig, data, st.opt, &ref);
  // A reference that scatters as much as the LEDs' own intensities carries no information (a
  // saturated or under-resolved highlight): refuse it rather than fit the scatter.
  if (r.residual_rms > 0.5 * spreadAlone)
    throw InputError((ball.dir() / "hdr").string(), "",
                     "the chrome ball's highlights do not measure the LEDs' flux: after the fit their ratios to the white target scatter by " +
                         std::to_string(100 * r.residual_rms).substr(0, 4) + " %, against the LEDs' own spread of " +
                         std::to_string(100 * spreadAlone).substr(0, 4) +
                         " % (saturated highlights, or a ball too coarsely resolved for its highlight; docs/calibration.md)");
  note = {{"source", ref.source}, {"highlights", ref.found}, {"skipped", ref.skipped}, {"sigma", ref.sigma},
          {"tilt_deg_without_reference", without},
          {"model", "W_l / J_l with J_l the LED's highlight flux on the chrome ball = s_l h(theta_l) falloff_l, h a polynomial of degree 4 in 1 - cos theta"}};
  return r;
}
}  // namespace

Json calibrateStage(const fs::path& session_dir, const fs::path& cal_dir, const Json& options) {
  Setup st = setUp(session_dir, cal_dir, options);
  const auto src = reg::openImageSource(st.session);
  const WhiteTargetData data = readWhiteTarget(st.session, *src, st.opt.block_px);
  Json note;
  const StageNormalResult r = solveNormal(st, data, *src, options, note);
  Json sec = stageSection(r, st);
  sec["intensity_reference"] = note.is_null() ? Json("none: the LEDs' intensity spread is treated as noise") : note;
  st.cal.setSection("stage", sec);
  Json rep = sec;
  rep["calibration"] = st.cal.jsonPath().string();
  rep["revision"] = st.cal.revision();
  if (st.truth.present) {
    rep["truth"] = {{"stage_normal", vecJson(st.truth.stage_normal)},
                    {"tilt_deg", std::acos(std::clamp(st.truth.stage_normal.z(), -1.0, 1.0)) * kDeg},
                    {"file", st.truth.file}};
    rep["error_deg"] = normalErrorDeg(r.normal, st.truth.stage_normal);
    // Processing uses the stage normal together with the light positions: a rotation common to
    // both is invisible to it. The error in the frame of the light positions used (the truth
    // rotated by the positions' common rotation against the truth, a small-angle least squares).
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    int n = 0;
    for (const auto& l : st.camera_rig.lights) {
      const auto it = st.truth.position_mm.find(l.id);
      if (it == st.truth.position_mm.end() || l.position_mm.norm() < 1e-9) continue;
      const Eigen::Vector3d a = l.position_mm.normalized(), b = it->second.normalized();
      A += Eigen::Matrix3d::Identity() - b * b.transpose();
      rhs += b.cross(a);
      ++n;
    }
    if (n >= 3) {
      const Eigen::Vector3d w = A.ldlt().solve(rhs);
      const Eigen::Vector3d nt = (st.truth.stage_normal + w.cross(st.truth.stage_normal)).normalized();
      rep["lights_frame_rotation_deg"] = w.norm() * kDeg;
      rep["error_in_lights_frame_deg"] = normalErrorDeg(r.normal, nt);
    }
  }
  return rep;
}

Json calibrateIntensity(const fs::path& session_dir, const fs::path& cal_dir, const Json& options) {
  Setup st = setUp(session_dir, cal_dir, options);
  const auto src = reg::openImageSource(st.session);
  const WhiteTargetData data = readWhiteTarget(st.session, *src, st.opt.block_px);
  Eigen::Vector3d normal;
  std::string normalFrom;
  if (st.cal.has("stage")) {
    normal = readVec(JsonRef(st.cal.doc(), st.cal.jsonPath().string())["sections"]["stage"]["normal"]).normalized();
    normalFrom = "calibration stage section";
  } else {
    Json note;
    normal = solveNormal(st, data, *src, options, note).normal;
    normalFrom = note.is_null() ? "solved from this white target (no stage section yet)" : "solved from this white target and the chrome-ball reference (no stage section yet)";
  }
  const IntensityResult r = measureIntensities(st.camera_rig, normal, data, *src, st.opt);
  ExrWriteOptions eo;
  eo.half = false;
  std::error_code ec;
  fs::create_directories(st.cal.mapPath("flat_field.exr").parent_path(), ec);
  if (ec) throw IoError(st.cal.mapPath("").string(), "", "cannot create the maps folder: " + ec.message());
  eo.strings["microdome.meaning"] = "flat field common to every LED, mean 1 per channel";
  writeExr(st.cal.mapPath("flat_field.exr"), r.flat_field, eo);
  Json leds = Json::array();
  double rr = 0;
  for (const auto& l : r.leds) {
    leds.push_back({{"id", l.id},
                    {"intensity_rgb", vecJson(l.intensity_rgb)},
                    {"flat_field_poly", {l.poly[0], l.poly[1], l.poly[2]}},
                    {"residual_rms", l.residual_rms}});
    rr += l.residual_rms * l.residual_rms;
  }
  Json sec = {{"leds", leds},
              {"space", "camera RGB"},
              {"normalisation", "per channel, mean 1 over the LEDs measured"},
              {"flat_field", "maps/flat_field.exr"},
              {"flat_field_poly_degree", r.poly_degree},
              {"flat_field_model",
               "a point-light image of LED l is its model times F(p) (1 + q_l(p)): F = maps/flat_field.exr (RGB, mean 1), "
               "q_l per channel = sum c_j u^a v^b over a + b <= degree in the order (1; u, v; u^2, uv, v^2; ...), "
               "u = 2 col / (w - 1) - 1, v = 2 row / (h - 1) - 1"},
              {"flat_field_min", r.flat_field_min},
              {"flat_field_max", r.flat_field_max},
              {"residual_rms", r.leds.empty() ? 0.0 : std::sqrt(rr / double(r.leds.size()))},
              {"stage_normal", vecJson(normal)},
              {"stage_normal_from", normalFrom},
              {"light_positions", st.positions},
              {"stray", {{"zenith", st.opt.stray_zenith}, {"grazing", st.opt.stray_grazing}}},
              {"source", fs::absolute(st.session.dir()).lexically_normal().string()}};
  st.cal.setSection("intensity", sec);
  Json rep = sec;
  rep.erase("leds");
  rep["leds_measured"] = r.leds.size();
  rep["calibration"] = st.cal.jsonPath().string();
  rep["revision"] = st.cal.revision();
  Json per = Json::array();
  for (const auto& l : r.leds) per.push_back({{"id", l.id}, {"intensity_rgb", vecJson(l.intensity_rgb)}});
  rep["intensities"] = per;
  if (st.truth.present) rep["truth"] = intensityErrors(r, st.truth, data.size);
  return rep;
}

}  // namespace md::calibration
