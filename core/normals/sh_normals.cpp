#include "core/normals/sh_normals.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <opencv2/imgproc.hpp>

#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::normals {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Eigen::Vector3d ledDir0(const Rig& rig, size_t k) {
  return rig.light_model == LightModel::Directional ? rig.lights[k].direction.normalized()
                                                    : rig.lights[k].position_mm.normalized();
}
}  // namespace

void ShOptions::validate() const {
  auto bad = [](const char* f, const std::string& r) { throw InputError("SH normal options", f, r); };
  if (max_band < 1 || max_band > 3) bad("max_band", "must be 1..3");
  if (lm_iterations < 0 || lm_iterations > 200) bad("lm_iterations", "must be 0..200");
  if (!(min_alpha > 0 && max_alpha > min_alpha)) bad("min_alpha", "need 0 < min_alpha < max_alpha");
  if (!(max_tilt_deg > 0 && max_tilt_deg < 89)) bad("max_tilt_deg", "must be in (0, 89)");
  if (!(hole_margin_deg >= 0)) bad("hole_margin_deg", "must be >= 0");
  if (!(ring_weight >= 0)) bad("ring_weight", "must be >= 0");
  if (!(outlier_deg > 0)) bad("outlier_deg", "must be positive");
  if (tile_rows < 1) bad("tile_rows", "must be positive");
}

HoleRing holeRing(const Rig& rig) {
  HoleRing h;
  if (rig.lights.empty()) return h;
  std::vector<double> polar(rig.lights.size());
  for (size_t k = 0; k < rig.lights.size(); ++k) polar[k] = std::acos(std::clamp(ledDir0(rig, k).z(), -1.0, 1.0)) / kDeg;
  const double pmin = *std::min_element(polar.begin(), polar.end());
  if (pmin < 3.0) return h;  // an LED (nearly) at the zenith: no hole
  double next = 90;
  for (size_t k = 0; k < polar.size(); ++k) {
    if (polar[k] <= pmin + 2.0) h.leds.push_back(static_cast<int>(k));
    else next = std::min(next, polar[k]);
  }
  h.ring_polar_deg = pmin;
  const double spacing = next < 90 ? next - pmin : pmin * 0.5;
  h.hole_deg = std::max(0.5, pmin - 0.5 * spacing);
  return h;
}

namespace {

// Per-pixel light tables and the model evaluation (float, vectorised by Eigen arrays).
struct PixelModel {
  const Eigen::MatrixXf* W = nullptr;  // F x K plan weights
  int K = 0;
  Eigen::ArrayXf lx, ly, lz, hx, hy, hz, pf;  // light dir, half vector, power*falloff (x visibility)
  Eigen::ArrayXf T;                           // stray-light response per LED (unshadowed)
  bool strayOn = false;
  std::vector<int> ring;                      // LED indices with point-light rows
  // Measurements and normalisation
  Eigen::VectorXf m;       // F
  Eigen::VectorXf mring;   // ring rows
  float shNorm = 1, ringNorm = 1, ringW = 0;

  void setup(const Rig& rig, const Eigen::Vector3d& x, const std::vector<double>& power,
             const LedVisibility* vis = nullptr, int row = 0, int col = 0, bool stray = false) {
    K = static_cast<int>(rig.lights.size());
    lx.resize(K); ly.resize(K); lz.resize(K); hx.resize(K); hy.resize(K); hz.resize(K); pf.resize(K); T.resize(K);
    strayOn = stray;
    const Eigen::Vector3d o = rig.camera.view.normalized();
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d l = rig.lightDirection(static_cast<size_t>(k), x);
      const Eigen::Vector3d h = (l + o).normalized();
      lx[k] = float(l.x()); ly[k] = float(l.y()); lz[k] = float(l.z());
      hx[k] = float(h.x()); hy[k] = float(h.y()); hz[k] = float(h.z());
      pf[k] = float(power[static_cast<size_t>(k)] * rig.falloff(static_cast<size_t>(k), x));
      // Stray light (PIPELINE-NOTES, paper Section 3.2): a diffuse ambient of 10 % of the direct
      // light for an LED at the zenith down to 2.7 % at grazing, in proportion to its irradiance on
      // the stage; its amplitude (the albedo) is free.
      T[k] = float(power[static_cast<size_t>(k)] * rig.strayIrradiance(static_cast<size_t>(k), x, 0.10, 0.027));
      if (vis && !vis->visible(row, col, k)) pf[k] = 0;
    }
  }

  static Eigen::Vector3f normalOf(const Eigen::Vector3f& th) { return Eigen::Vector3f(th[0], th[1], 1.f).normalized(); }

  // Bases for normal n and width alpha: the diffuse and specular per-LED responses (times power).
  void bases(const Eigen::Vector3f& n, float alpha, Eigen::ArrayXf& D, Eigen::ArrayXf& S) const {
    D = ((lx * n.x() + ly * n.y() + lz * n.z()).max(0.f)) * pf;
    const Eigen::ArrayXf c = (hx * n.x() + hy * n.y() + hz * n.z()).max(1e-3f);
    const Eigen::ArrayXf c2 = c * c;
    const Eigen::ArrayXf t2 = (1.f - c2) / c2;
    S = (-t2 * (1.f / (alpha * alpha))).exp() * pf;
  }

  int rows() const { return static_cast<int>(m.size() + (ringW > 0 ? mring.size() : 0)); }

  // Residual for parameters th = (u, v, log alpha); amplitudes solved inside (non-negative): the
  // diffuse and specular lobes and, with `strayOn`, the stray-light term (unshadowed, independent of n).
  void residual(const Eigen::Vector3f& th, Eigen::VectorXf& r, float& ad, float& as) const {
    Eigen::ArrayXf D, S;
    bases(normalOf(th), std::exp(th[2]), D, S);
    const int F = static_cast<int>(m.size());
    const int R = rows();
    const int nb = strayOn ? 3 : 2;
    Eigen::MatrixXf A(R, nb);
    Eigen::VectorXf y(R);
    A.col(0).head(F) = (*W) * D.matrix() / shNorm;
    A.col(1).head(F) = (*W) * S.matrix() / shNorm;
    if (strayOn) A.col(2).head(F) = (*W) * T.matrix() / shNorm;
    y.head(F) = m / shNorm;
    if (R > F) {
      const float w = ringW / ringNorm;
      for (size_t j = 0; j < ring.size(); ++j) {
        const int i = F + static_cast<int>(j);
        A(i, 0) = D[ring[j]] * w;
        A(i, 1) = S[ring[j]] * w;
        if (strayOn) A(i, 2) = T[ring[j]] * w;
        y[i] = mring[static_cast<int>(j)] * w;
      }
    }
    // Small NNLS by enumerating the active sets (at most 7 subsets of 3 amplitudes).
    const Eigen::MatrixXf G = A.transpose() * A;
    const Eigen::VectorXf b = A.transpose() * y;
    Eigen::Vector3f best = Eigen::Vector3f::Zero();
    float bestCost = std::numeric_limits<float>::infinity();
    for (int mask = (1 << nb) - 1; mask >= 1; --mask) {
      int idx[3], n = 0;
      for (int j = 0; j < nb; ++j)
        if (mask & (1 << j)) idx[n++] = j;
      Eigen::MatrixXf Gs(n, n);
      Eigen::VectorXf bs(n);
      for (int i = 0; i < n; ++i) {
        bs[i] = b[idx[i]];
        for (int j = 0; j < n; ++j) Gs(i, j) = G(idx[i], idx[j]);
      }
      const Eigen::LDLT<Eigen::MatrixXf> ldlt(Gs);
      if (ldlt.info() != Eigen::Success) continue;
      const Eigen::VectorXf xs = ldlt.solve(bs);
      if (!xs.allFinite() || xs.minCoeff() < 0) continue;
      const float c = -2.f * xs.dot(bs) + xs.dot(Gs * xs);  // cost up to the constant y'y
      if (c < bestCost) {
        bestCost = c;
        best.setZero();
        for (int i = 0; i < n; ++i) best[idx[i]] = xs[i];
      }
    }
    ad = best[0];
    as = best[1];
    r = A * best.head(nb) - y;
  }

  float cost(const Eigen::Vector3f& th) const {
    Eigen::VectorXf r;
    float ad, as;
    residual(th, r, ad, as);
    return 0.5f * r.squaredNorm();
  }
};

struct FitOut {
  Eigen::Vector3f th;
  float cost = 0, ad = 0, as = 0;
};

Eigen::Vector3f thetaFor(const Eigen::Vector3d& n, double alpha, double maxTan) {
  const double nz = std::max(n.z(), 1e-3);
  double u = n.x() / nz, v = n.y() / nz;
  const double t = std::hypot(u, v);
  if (t > maxTan) { u *= maxTan / t; v *= maxTan / t; }
  return Eigen::Vector3f(float(u), float(v), float(std::log(alpha)));
}

FitOut fitPixel(const PixelModel& pm, const std::vector<Eigen::Vector3f>& starts, const ShOptions& opt) {
  const float maxTan = float(std::tan(opt.max_tilt_deg * kDeg));
  const float la0 = float(std::log(opt.min_alpha)), la1 = float(std::log(opt.max_alpha));
  auto clampTh = [&](Eigen::Vector3f t) {
    const float n = std::hypot(t[0], t[1]);
    if (n > maxTan) { t[0] *= maxTan / n; t[1] *= maxTan / n; }
    t[2] = std::clamp(t[2], la0, la1);
    return t;
  };
  FitOut best;
  best.cost = std::numeric_limits<float>::infinity();
  for (const auto& s : starts) {
    const float c = pm.cost(clampTh(s));
    if (c < best.cost) { best.cost = c; best.th = clampTh(s); }
  }
  Eigen::Vector3f th = best.th;
  Eigen::VectorXf r, rp;
  float ad, as;
  pm.residual(th, r, ad, as);
  float cost = 0.5f * r.squaredNorm();
  float mu = 1e-2f;
  const int R = static_cast<int>(r.size());
  Eigen::MatrixXf J(R, 3);
  const float hstep[3] = {1e-3f, 1e-3f, 1e-2f};
  for (int it = 0; it < opt.lm_iterations; ++it) {
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3f tp = th;
      tp[j] += hstep[j];
      float a, b;
      pm.residual(tp, rp, a, b);
      J.col(j) = (rp - r) / hstep[j];
    }
    const Eigen::Matrix3f JtJ = J.transpose() * J;
    const Eigen::Vector3f g = J.transpose() * r;
    if (g.norm() < 1e-9f) break;
    bool improved = false;
    for (int tries = 0; tries < 6; ++tries) {
      Eigen::Matrix3f Aug = JtJ;
      for (int j = 0; j < 3; ++j) Aug(j, j) += mu * (JtJ(j, j) + 1e-6f);
      const Eigen::Vector3f step = Aug.ldlt().solve(-g);
      const Eigen::Vector3f tn = clampTh(th + step);
      Eigen::VectorXf rn;
      float an, bn;
      pm.residual(tn, rn, an, bn);
      const float cn = 0.5f * rn.squaredNorm();
      if (cn < cost) {
        const float rel = (cost - cn) / std::max(cost, 1e-30f);
        th = tn; r = rn; cost = cn; ad = an; as = bn;
        mu = std::max(mu * 0.3f, 1e-6f);
        improved = true;
        if (rel < 1e-6f) it = opt.lm_iterations;  // converged
        break;
      }
      mu *= 4.f;
    }
    if (!improved) break;
  }
  best.th = th;
  best.cost = cost;
  best.ad = ad;
  best.as = as;
  return best;
}

// Starts from band 1: the lobe's mean direction a = (m_11, m_1-1, m_10); diffuse reading n = a,
// specular reading n = halfway(a, o), and the zenith; each with three lobe widths.
std::vector<Eigen::Vector3f> bandOneStarts(const Eigen::VectorXf& m, const ShOptions& opt,
                                           const std::vector<Eigen::Vector3d>& extra = {}) {
  const float maxTan = float(std::tan(opt.max_tilt_deg * kDeg));
  Eigen::Vector3d a(m[sh::shIndex(1, 1)], m[sh::shIndex(1, -1)], m[sh::shIndex(1, 0)]);
  std::vector<Eigen::Vector3d> ns{Eigen::Vector3d::UnitZ()};
  if (a.norm() > 0 && a.z() > 0) {
    a.normalize();
    ns.push_back(a);
    ns.push_back((a + Eigen::Vector3d::UnitZ()).normalized());
  }
  for (const auto& e : extra) ns.push_back(e);
  std::vector<Eigen::Vector3f> out;
  for (const auto& n : ns)
    for (double al : {0.05, 0.15, 0.4})
      out.push_back(thetaFor(n, std::clamp(al, opt.min_alpha, opt.max_alpha), maxTan));
  return out;
}

double mirrorPolarDeg(const Eigen::Vector3d& n) {
  const Eigen::Vector3d o = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d r = 2 * n.dot(o) * n - o;
  return std::acos(std::clamp(r.z(), -1.0, 1.0)) / kDeg;
}

}  // namespace

Eigen::VectorXd predictShResponses(const Rig& rig, const std::vector<sh::PlanFunction>& functions,
                                   const Eigen::Vector3d& x_mm, const LobeParams& p) {
  const Eigen::Vector3d o = rig.camera.view.normalized();
  Eigen::VectorXd out = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(functions.size()));
  for (size_t k = 0; k < rig.lights.size(); ++k) {
    const double v = predictLedResponse(rig, static_cast<int>(k), x_mm, p);
    (void)o;
    for (size_t f = 0; f < functions.size(); ++f) out[static_cast<Eigen::Index>(f)] += functions[f].led_weights[static_cast<Eigen::Index>(k)] * v;
  }
  return out;
}

double predictLedResponse(const Rig& rig, int led, const Eigen::Vector3d& x_mm, const LobeParams& p) {
  const size_t k = static_cast<size_t>(led);
  const Eigen::Vector3d o = rig.camera.view.normalized();
  const Eigen::Vector3d l = rig.lightDirection(k, x_mm);
  const Eigen::Vector3d h = (l + o).normalized();
  const double pf = ledPower(rig.lights[k]) * rig.falloff(k, x_mm);
  const Eigen::Vector3d n = p.n.normalized();
  const double c = std::max(n.dot(h), 1e-3);
  const double t2 = (1 - c * c) / (c * c);
  return pf * (p.diffuse * std::max(0.0, n.dot(l)) + p.specular * std::exp(-t2 / (p.alpha * p.alpha)));
}

std::vector<cv::Mat> recombineSh(const std::vector<sh::PlanFunction>& functions, const ImageReader& read,
                                 const cv::Rect& roi) {
  std::vector<cv::Mat> out;
  out.reserve(functions.size());
  for (const auto& f : functions) {
    cv::Mat pos = read(f.pos_id, roi);
    if (pos.size() != roi.size()) throw InputError(f.pos_id, "", "image part has the wrong size");
    cv::Mat y = toGray(pos) * f.scale_pos;
    if (!f.neg_id.empty()) {
      cv::Mat neg = read(f.neg_id, roi);
      if (neg.size() != roi.size()) throw InputError(f.neg_id, "", "image part has the wrong size");
      y -= toGray(neg) * f.scale_neg;
    }
    out.push_back(y);
  }
  return out;
}

ShResult shNormals(const Rig& rig, const CapturePlan& plan, const ImageReader& read, cv::Size size,
                   const ShOptions& opt, const ProgressFn& progress, const CancelToken* cancel, const cv::Mat& height_um) {
  opt.validate();
  if (!height_um.empty() && (height_um.size() != size || height_um.type() != CV_32FC1))
    throw InputError("SH normals", "height_um", "must be CV_32FC1 of the image size");
  std::optional<LedVisibility> visStore;
  if (!height_um.empty()) visStore = ledVisibility(rig, height_um);
  const LedVisibility* vis = visStore ? &*visStore : nullptr;
  auto position = [&](int c, int r) {
    return rig.pixelPosition_mm(c, r, height_um.empty() ? 0.0 : double(height_um.at<float>(r, c)));
  };
  const auto functions = sh::planFunctions(plan, rig, opt.max_band);
  const int F = static_cast<int>(functions.size());
  const int K = static_cast<int>(rig.lights.size());
  Eigen::MatrixXf W(F, K);
  for (int f = 0; f < F; ++f) W.row(f) = functions[static_cast<size_t>(f)].led_weights.cast<float>().transpose();
  std::vector<double> power(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) power[static_cast<size_t>(k)] = ledPower(rig.lights[static_cast<size_t>(k)]);

  ShResult res;
  res.normals.create(size, CV_32FC3);
  res.diffuse.create(size, CV_32F);
  res.specular.create(size, CV_32F);
  res.alpha.create(size, CV_32F);
  res.residual.create(size, CV_32F);
  res.flags = cv::Mat::zeros(size, CV_8U);
  cv::Mat m00map(size, CV_32F);

  // The ring around the hole and its point-light conditions.
  const HoleRing ring = holeRing(rig);
  std::vector<int> ringLeds;
  std::vector<std::string> ringIds;
  if (opt.hole_correction && ring.hole_deg > 0) {
    for (int led : ring.leds) {
      for (const auto& c : plan.conditions)
        if (c.kind == ConditionKind::Point && c.led == led) {
          ringLeds.push_back(led);
          ringIds.push_back(c.id);
          break;
        }
    }
    if (ringLeds.size() < 3) {
      res.warnings.push_back("zenith-hole correction: the plan has " + std::to_string(ringLeds.size()) +
                             " point-light images of the ring around the hole (need 3); hole pixels keep their SH fit");
      ringLeds.clear();
      ringIds.clear();
    }
  }
  const double holeLimit = ring.hole_deg + opt.hole_margin_deg;

  std::atomic<long long> holes{0}, refits{0};
  const auto tiles = rowTiles(size.height, opt.tile_rows);
  for (size_t t = 0; t < tiles.size(); ++t) {
    if (cancel) cancel->check();
    const cv::Range rows = tiles[t];
    const cv::Rect roi(0, rows.start, size.width, rows.size());
    const std::vector<cv::Mat> Y = recombineSh(functions, read, roi);
    cv::parallel_for_(cv::Range(rows.start, rows.end), [&](const cv::Range& rr) {
      PixelModel pm;
      pm.W = &W;
      pm.m.resize(F);
      for (int r = rr.start; r < rr.end; ++r) {
        const int lr = r - rows.start;
        for (int c = 0; c < size.width; ++c) {
          for (int f = 0; f < F; ++f) pm.m[f] = Y[static_cast<size_t>(f)].at<float>(lr, c);
          const float m00 = pm.m[0];
          m00map.at<float>(r, c) = m00;
          if (!(m00 > 0) || !pm.m.allFinite()) {
            res.normals.at<cv::Vec3f>(r, c) = cv::Vec3f(0, 0, 1);
            res.diffuse.at<float>(r, c) = res.specular.at<float>(r, c) = res.alpha.at<float>(r, c) = 0;
            res.residual.at<float>(r, c) = 1;
            res.flags.at<uint8_t>(r, c) = kShFailed;
            continue;
          }
          pm.setup(rig, position(c, r), power, vis, r, c, opt.stray_light);
          pm.shNorm = m00;
          pm.ringW = 0;
          pm.ring.clear();
          FitOut fit = fitPixel(pm, bandOneStarts(pm.m, opt), opt);
          Eigen::Vector3f n = PixelModel::normalOf(fit.th);
          uint8_t flags = 0;
          if (ring.hole_deg > 0 && mirrorPolarDeg(n.cast<double>()) < holeLimit) {
            flags |= kShHole;
            holes.fetch_add(1);
          }
          res.normals.at<cv::Vec3f>(r, c) = cv::Vec3f(n.x(), n.y(), n.z());
          res.diffuse.at<float>(r, c) = fit.ad;
          res.specular.at<float>(r, c) = fit.as;
          res.alpha.at<float>(r, c) = std::exp(fit.th[2]);
          res.residual.at<float>(r, c) = std::sqrt(2.f * fit.cost / float(pm.rows()));
          res.flags.at<uint8_t>(r, c) = flags;
        }
      }
    });
    if (progress)
      progress(0.95 * (t + 1.0) / tiles.size(), "SH normals: rows " + std::to_string(rows.end) + " of " + std::to_string(size.height));
  }
  res.hole_pixels = holes.load();

  // Zenith-hole correction, second pass: hole pixels whose SH fit is poor (residual above
  // outlier_residual x the median: clamped or corrupted responses) are re-fitted with the ring's
  // point-light images as extra equations, starting also from the mirror vector the ring sees.
  float medResidual = 0;
  {
    std::vector<float> rv;
    for (int r = 0; r < size.height; ++r)
      for (int c = 0; c < size.width; ++c)
        if (!(res.flags.at<uint8_t>(r, c) & kShFailed)) rv.push_back(res.residual.at<float>(r, c));
    if (!rv.empty()) {
      std::nth_element(rv.begin(), rv.begin() + static_cast<long>(rv.size() / 2), rv.end());
      medResidual = rv[rv.size() / 2];
    }
  }
  if (!ringLeds.empty() && res.hole_pixels > 0) {
    const float poorLimit = float(opt.outlier_residual) * medResidual;
    for (size_t t = 0; t < tiles.size(); ++t) {
      if (cancel) cancel->check();
      const cv::Range rows = tiles[t];
      bool any = false;
      for (int r = rows.start; r < rows.end && !any; ++r)
        for (int c = 0; c < size.width && !any; ++c)
          any = (res.flags.at<uint8_t>(r, c) & kShHole) && res.residual.at<float>(r, c) > poorLimit;
      if (!any) continue;
      const cv::Rect roi(0, rows.start, size.width, rows.size());
      const std::vector<cv::Mat> Y = recombineSh(functions, read, roi);
      std::vector<cv::Mat> ringImg;
      for (const auto& id : ringIds) ringImg.push_back(toGray(read(id, roi)));
      cv::parallel_for_(cv::Range(rows.start, rows.end), [&](const cv::Range& rr) {
        PixelModel pm;
        pm.W = &W;
        pm.m.resize(F);
        for (int r = rr.start; r < rr.end; ++r) {
          const int lr = r - rows.start;
          for (int c = 0; c < size.width; ++c) {
            uint8_t& flags = res.flags.at<uint8_t>(r, c);
            if (!(flags & kShHole) || (flags & kShFailed) || !(res.residual.at<float>(r, c) > poorLimit)) continue;
            for (int f = 0; f < F; ++f) pm.m[f] = Y[static_cast<size_t>(f)].at<float>(lr, c);
            const Eigen::Vector3d x = position(c, r);
            pm.setup(rig, x, power, vis, r, c, opt.stray_light);
            pm.shNorm = pm.m[0];
            pm.ring = ringLeds;
            pm.mring.resize(static_cast<int>(ringLeds.size()));
            float mx = 0;
            for (size_t j = 0; j < ringLeds.size(); ++j) {
              pm.mring[static_cast<int>(j)] = ringImg[j].at<float>(lr, c);
              mx = std::max(mx, pm.mring[static_cast<int>(j)]);
            }
            if (!(mx > 0) || !pm.mring.allFinite()) continue;
            pm.ringNorm = mx;
            pm.ringW = float(opt.ring_weight);
            // The mirror vector the ring sees: the brightest ring LED and its neighbours in azimuth,
            // interpolated by their response above the ring's minimum.
            const float mn = pm.mring.minCoeff();
            int jb = 0;
            pm.mring.maxCoeff(&jb);
            Eigen::Vector3d rdir = Eigen::Vector3d::Zero();
            const Eigen::Vector3d lb = rig.lightDirection(static_cast<size_t>(ringLeds[static_cast<size_t>(jb)]), x);
            for (size_t j = 0; j < ringLeds.size(); ++j) {
              const Eigen::Vector3d lj = rig.lightDirection(static_cast<size_t>(ringLeds[j]), x);
              if (lj.dot(lb) < std::cos(40 * kDeg)) continue;
              rdir += double(pm.mring[static_cast<int>(j)] - mn) * lj;
            }
            std::vector<Eigen::Vector3d> extra;
            if (rdir.norm() > 0) {
              rdir.normalize();
              // On the ring, and between the ring and the zenith (inside the hole).
              extra.push_back((rdir + Eigen::Vector3d::UnitZ()).normalized());
              extra.push_back((rdir + 3 * Eigen::Vector3d::UnitZ()).normalized());
            }
            std::vector<Eigen::Vector3f> starts = bandOneStarts(pm.m, opt, extra);
            const cv::Vec3f n0 = res.normals.at<cv::Vec3f>(r, c);
            starts.push_back(thetaFor(Eigen::Vector3d(n0[0], n0[1], n0[2]), std::clamp(double(res.alpha.at<float>(r, c)), opt.min_alpha, opt.max_alpha),
                                      std::tan(opt.max_tilt_deg * kDeg)));
            const FitOut fit = fitPixel(pm, starts, opt);
            const Eigen::Vector3f n = PixelModel::normalOf(fit.th);
            res.normals.at<cv::Vec3f>(r, c) = cv::Vec3f(n.x(), n.y(), n.z());
            res.diffuse.at<float>(r, c) = fit.ad;
            res.specular.at<float>(r, c) = fit.as;
            res.alpha.at<float>(r, c) = std::exp(fit.th[2]);
            pm.ringW = 0;  // the SH-block residual of the new fit, for the outlier test
            res.residual.at<float>(r, c) = std::sqrt(2.f * pm.cost(fit.th) / float(F));
            flags |= kShRingRefit;
            refits.fetch_add(1);
          }
        }
      });
    }
  }
  res.ring_refits = refits.load();

  // Failed (dark) pixels: also those far darker than the image's typical response.
  {
    std::vector<float> v;
    for (int r = 0; r < size.height; ++r)
      for (int c = 0; c < size.width; ++c)
        if (!(res.flags.at<uint8_t>(r, c) & kShFailed)) v.push_back(m00map.at<float>(r, c));
    if (!v.empty()) {
      std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
      const float med = v[v.size() / 2];
      for (int r = 0; r < size.height; ++r)
        for (int c = 0; c < size.width; ++c)
          if (m00map.at<float>(r, c) < 1e-3f * med) res.flags.at<uint8_t>(r, c) |= kShFailed;
    }
  }

  // Outliers: far from the 5x5 median normal with a poor fit (or a hole pixel without ring help).
  if (opt.replace_outliers && size.width >= 5 && size.height >= 5) {
    const float medRes = medResidual;
    std::vector<cv::Mat> ch;
    cv::split(res.normals, ch);
    for (auto& m : ch) cv::medianBlur(m, m, 5);
    cv::Mat med;
    cv::merge(ch, med);
    const float cosLim = float(std::cos(opt.outlier_deg * kDeg));
    long long replaced = 0;
    for (int r = 0; r < size.height; ++r)
      for (int c = 0; c < size.width; ++c) {
        uint8_t& fl = res.flags.at<uint8_t>(r, c);
        if (fl & kShFailed) continue;
        cv::Vec3f md = med.at<cv::Vec3f>(r, c);
        const float len = float(cv::norm(md));
        if (!(len > 0)) continue;
        md /= len;
        const cv::Vec3f n = res.normals.at<cv::Vec3f>(r, c);
        const bool poor = res.residual.at<float>(r, c) > opt.outlier_residual * medRes;
        if (n.dot(md) < cosLim && poor) {
          res.normals.at<cv::Vec3f>(r, c) = md;
          fl |= kShOutlier;
          ++replaced;
        }
      }
    res.outliers_replaced = replaced;
  }

  // Failed pixels: filled from valid neighbours (repeated 3x3 averaging of the valid normals).
  {
    cv::Mat valid = (res.flags & kShFailed) == 0;
    res.failed = static_cast<long long>(size.area()) - cv::countNonZero(valid);
    if (res.failed > 0 && res.failed < size.area()) {
      cv::Mat vf;
      valid.convertTo(vf, CV_32F, 1.0 / 255);
      cv::Mat acc = res.normals.clone();
      for (int r = 0; r < size.height; ++r)
        for (int c = 0; c < size.width; ++c)
          if (!valid.at<uint8_t>(r, c)) acc.at<cv::Vec3f>(r, c) = cv::Vec3f(0, 0, 0);
      for (int it = 0; it < 200 && cv::countNonZero(vf > 0) < size.area(); ++it) {
        cv::Mat a2, w2;
        cv::Mat wacc;
        cv::boxFilter(acc, a2, -1, {3, 3}, {-1, -1}, false);
        cv::boxFilter(vf, w2, -1, {3, 3}, {-1, -1}, false);
        for (int r = 0; r < size.height; ++r)
          for (int c = 0; c < size.width; ++c)
            if (vf.at<float>(r, c) == 0 && w2.at<float>(r, c) > 0) {
              acc.at<cv::Vec3f>(r, c) = a2.at<cv::Vec3f>(r, c) / w2.at<float>(r, c);
              vf.at<float>(r, c) = 1;
            }
      }
      for (int r = 0; r < size.height; ++r)
        for (int c = 0; c < size.width; ++c)
          if (!valid.at<uint8_t>(r, c)) {
            cv::Vec3f v = acc.at<cv::Vec3f>(r, c);
            const double l = cv::norm(v);
            res.normals.at<cv::Vec3f>(r, c) = l > 0 ? v / l : cv::Vec3f(0, 0, 1);
          }
    }
  }
  if (progress) progress(1.0, "SH normals: done");
  for (const auto& w : res.warnings) log::warning("normals", w);
  return res;
}

}  // namespace md::normals
