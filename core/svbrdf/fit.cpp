#include "core/svbrdf/fit.hpp"
#include "core/svbrdf/fit_options.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numeric>
#include <opencv2/core.hpp>
#include <random>
#include <thread>

#include "core/height/height.hpp"
#include "core/rig/led_visibility.hpp"
#include "core/svbrdf/kernel.hpp"
#include "core/svbrdf/nnls.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "core/util/parallel.hpp"

namespace md::svbrdf {

using detail::LutSet;
using detail::ArrayXf;
using detail::kMaxK;
using detail::LightTable;
using detail::PixelGeometry;
using detail::Shading;
using util::defaultChunk;
using util::parallelFor;
using util::threadCount;

namespace {

constexpr double kPi = 3.14159265358979323846;
const char* kLog = "svbrdf";
// per basis per channel: diffuse, ambient (stray), 90 NDF nodes and the Fresnel slope's column
// (FitOptions::fresnel_theta_d; zero otherwise)
constexpr int kNodeCols = 3 + kNdfBins;
constexpr int kSlopeCol = 2 + kNdfBins;
// per basis unknowns: diffuse RGB, ambient RGB, 90 NDF steps and the Fresnel slope's change as two
// non-negative parts (up and down; FitOptions::fresnel_theta_d, else 0)
constexpr int kUnk = 8 + kNdfBins;
constexpr int kSlopeUp = 6 + kNdfBins, kSlopeDown = 7 + kNdfBins;

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// ---------------------------------------------------------------------------------------------
// Observations of a block of pixels: obs[(p * 3 + c) * L + l] (channel planes per pixel).
struct Block {
  std::vector<cv::Point> px;  // full-image pixel coordinates
  std::vector<float> obs;
  int L = 0;
  const float* pixelObs(size_t p) const { return obs.data() + p * size_t(L) * 3; }
};

void loadBlockRoi(const ObservationSource& src, const cv::Rect& roi, int threads, Block& blk,
                  const CancelToken* cancel) {
  const int L = src.lightCount();
  blk.L = L;
  blk.px.clear();
  for (int r = roi.y; r < roi.y + roi.height; ++r)
    for (int c = roi.x; c < roi.x + roi.width; ++c) blk.px.emplace_back(c, r);
  const size_t P = blk.px.size();
  blk.obs.assign(P * L * 3, 0.0f);
  if (src.providesAllLights()) {
    // the source renders all lights per pixel: hand out rows
    parallelFor(
        roi.height, threads,
        [&](int b, int e, int) {
          for (int r = b; r < e; ++r) {
            if (cancel) cancel->check();
            const cv::Rect row(roi.x, roi.y + r, roi.width, 1);
            if (!src.readAllLights(row, blk.obs.data() + size_t(r) * roi.width * L * 3))
              throw InputError("observation source", {}, "readAllLights failed");
          }
        },
        1);
    return;
  }
  parallelFor(
      L, threads,
      [&](int b, int e, int) {
        for (int l = b; l < e; ++l) {
          if (cancel) cancel->check();
          cv::Mat m = src.read(l, roi);
          if (m.type() != CV_32FC3 || m.rows != roi.height || m.cols != roi.width)
            throw InputError(src.condition(l), {}, "expected a " + std::to_string(roi.width) + "x" +
                                                       std::to_string(roi.height) + " RGB float image region");
          for (int r = 0; r < roi.height; ++r) {
            const float* row = m.ptr<float>(r);
            for (int c = 0; c < roi.width; ++c) {
              float* dst = blk.obs.data() + (size_t(r) * roi.width + c) * L * 3 + l;
              dst[0] = row[3 * c];
              dst[L] = row[3 * c + 1];
              dst[2 * L] = row[3 * c + 2];
            }
          }
        }
      },
      1);
}

// ---------------------------------------------------------------------------------------------
struct Problem {
  LightTable lights;        // per source light
  std::vector<int> role;    // -1 held out, else CV fold 0..folds-1
  ArrayXf train, held;      // 0/1 per light
  std::vector<ArrayXf> foldMask;  // 0/1 per light, per fold
  int folds = 10;
  const FitOptions* opt = nullptr;
  Eigen::Vector3f view{0, 0, 1};
  const Rig* rig = nullptr;
  const cv::Mat* prior_normals = nullptr;  // the initial normals (CV_32FC3), the normal prior's centre
  const cv::Mat* sh_normals = nullptr;     // with two measured maps: the SH map, the centre where it fits clearly better
  const cv::Mat* prior_deg = nullptr;      // FitOptions::normal_prior_spread: each pixel's prior width (CV_32F, degrees)
  std::vector<float> saturation;           // per light, DN/s (0 = none); with parts, per part and light
  int part_rows = 0;                       // FitInput::part_rows (0: one field)
  std::vector<int> led;                    // per light: its rig LED
  const LedVisibility* vis = nullptr;      // FitOptions::cast_shadows: the relief's visibility (else none)
  const LedVisibility* clear = nullptr;    // ... and where the LED clears its horizon by shadow_ratio_horizon_deg
};

struct ThreadScratch {
  PixelGeometry geom;
  detail::ShadingD sh, sh2;  // sh: at the pixel's current normal; sh2: the normal step's trial
  ArrayXf Y[3];      // observations with non-finite values replaced by 0
  ArrayXf valid[3];  // finite and not saturated (all lights)
  ArrayXf fit[3];    // used for fitting: (valid or censored), training light, not a shadow
  ArrayXf cens[3];   // saturated (censored): Y holds the saturation level, a lower bound
  ArrayXf ratioTest;  // with Problem::clear: 1 where the ratio shadow test applies
  ArrayXf rw[3];     // residual weights of the normal refinement (= fit)
  ArrayXf A[kMaxK][3];
  ArrayXf pred[3];
  ArrayXf r0[3], ra[3], rb[3];
  ArrayXf ja0[3], jb0[3], jaT[3], jbT[3];  // analytic Jacobian of the residuals (current, trial)
  ArrayXf q0, q1, q2, q3;                  // temporaries of residualsD
};

struct PassStats {
  double train_sse = 0;
  long long train_n = 0;
  double held_sse = 0;
  long long held_n = 0;
  double normal_change_deg = 0;
  long long normal_n = 0;
  long long nonfinite = 0, shadow = 0, saturated = 0, cast_shadow = 0;
  long long centre_sh = 0;  // pixels whose prior centre was the SH map (choosePriorCentre)
  void add(const PassStats& o) {
    centre_sh += o.centre_sh;
    train_sse += o.train_sse;
    train_n += o.train_n;
    held_sse += o.held_sse;
    held_n += o.held_n;
    normal_change_deg += o.normal_change_deg;
    normal_n += o.normal_n;
    nonfinite += o.nonfinite;
    shadow += o.shadow;
    saturated += o.saturated;
    cast_shadow += o.cast_shadow;
  }
};

// With parts (FitInput::part_rows) a pixel's geometry is that of its row within its part.
Eigen::Vector3d pixelPos(const Problem& pb, const cv::Point& p) {
  return pb.rig->pixelPosition_mm(p.x, pb.part_rows > 0 ? p.y % pb.part_rows : p.y, 0.0);
}

// Observations (channel planes obs[c * L + l]) -> Y, valid, fit (= valid x training, less the
// LEDs the relief hides from pixel px when the fit has a visibility map).
void prepareObs(const Problem& pb, const cv::Point& px, const float* obs, ThreadScratch& ts, PassStats* st) {
  const int L = static_cast<int>(pb.role.size());
  const float satAll = float(pb.opt->saturation_dn_per_s);
  const bool perLight = satAll <= 0 && !pb.saturation.empty();
  const size_t satPart = perLight && pb.saturation.size() > size_t(L) ? size_t(px.y / pb.part_rows) * size_t(L) : 0;
  for (int c = 0; c < 3; ++c) {
    ts.Y[c].resize(L);
    ts.valid[c].resize(L);
    ts.cens[c] = ArrayXf::Zero(L);
    const float* o = obs + size_t(c) * L;
    for (int l = 0; l < L; ++l) {
      const float v = o[l];
      const float sat = perLight ? pb.saturation[satPart + size_t(l)] : satAll;
      float m = 1;
      if (!std::isfinite(v)) {
        m = 0;
        if (st) st->nonfinite++;
      } else if (sat > 0 && v >= sat) {
        m = 0;
        if (st) st->saturated++;
        if (pb.opt->censor_saturated) ts.cens[c][l] = 1;
      }
      ts.valid[c][l] = m;
      ts.Y[c][l] = m != 0 ? v : (ts.cens[c][l] != 0 ? sat : 0.0f);
    }
    ts.fit[c] = (ts.valid[c] + ts.cens[c]) * pb.train;
  }
  if (pb.clear) {  // FitOptions::shadow_ratio_horizon_deg: no ratio test where the LED clears the horizon
    ts.ratioTest = ArrayXf::Ones(L);
    for (int l = 0; l < L; ++l)
      if (pb.clear->visible(px.y, px.x, pb.led[size_t(l)])) ts.ratioTest[l] = 0;
  }
  if (pb.vis) {
    for (int l = 0; l < L; ++l) {
      if (pb.vis->visible(px.y, px.x, pb.led[size_t(l)])) continue;
      for (int c = 0; c < 3; ++c) {
        if (st && ts.fit[c][l] != 0) st->cast_shadow++;
        ts.fit[c][l] = 0;
        ts.cens[c][l] = 0;
      }
    }
  }
}

// Design of the weights: A[k][c][l] = radiance of basis k (unit weight).
void buildDesign(const LutSet& luts, const PixelGeometry& g, const Shading& sh, ThreadScratch& ts) {
  const int L = g.L;
  for (int k = 0; k < luts.K; ++k) {
    for (int c = 0; c < 3; ++c) {
      const Eigen::Map<const ArrayXf> sp(sh.spec.data() + size_t(luts.lobeOf[k][c]) * L, L);
      ts.A[k][c] = g.EPhi[c] * (luts.diffuse[k][c] * sh.ni + luts.fresnel[k][c] * sp);
      if (luts.ambient[k][c] != 0) ts.A[k][c] += luts.ambient[k][c] * g.S[c];
    }
  }
}

// Normal equations of the weights over observations weighted by M[c] (0/1); NNLS.
// The sums are float reductions (Eigen's, in SIMD partial sums: relative error ~1e-7, three orders
// below the observations' noise); the solve is in double.
void solveWeights(int K, ThreadScratch& ts, const ArrayXf* M, double* w) {
  double G[kMaxK * kMaxK] = {0}, cv[kMaxK] = {0};
  ArrayXf& my = ts.q0;
  ArrayXf& ma = ts.q1;
  for (int c = 0; c < 3; ++c) {
    my = M[c] * ts.Y[c];
    for (int i = 0; i < K; ++i) {
      cv[i] += double((ts.A[i][c] * my).sum());
      ma = M[c] * ts.A[i][c];
      for (int j = i; j < K; ++j) G[i * K + j] += double((ma * ts.A[j][c]).sum());
    }
  }
  for (int i = 0; i < K; ++i)
    for (int j = 0; j < i; ++j) G[i * K + j] = G[j * K + i];
  nnlsSmall(K, G, cv, w);
}

void predict(int K, const ThreadScratch& ts, const double* w, ArrayXf* pred) {
  for (int c = 0; c < 3; ++c) {
    pred[c] = ArrayXf::Zero(ts.Y[c].size());
    for (int k = 0; k < K; ++k)
      if (w[k] != 0) pred[c] += float(w[k]) * ts.A[k][c];
  }
}

// Censored (saturated) observations bound the radiance from below: one the prediction already
// exceeds carries no error and is left out of the linear solves. Returns how many were left out.
long long dropOvershoot(const ThreadScratch& ts, const ArrayXf* pred, ArrayXf* M) {
  long long n = 0;
  for (int c = 0; c < 3; ++c)
    for (int l = 0; l < ts.cens[c].size(); ++l)
      if (ts.cens[c][l] != 0 && M[c][l] != 0 && pred[c][l] >= ts.Y[c][l]) {
        M[c][l] = 0;
        ++n;
      }
  return n;
}

// The stray-light part of the prediction of weights w, summed over channels.
ArrayXf strayPrediction(const LutSet& luts, const PixelGeometry& g, const double* w) {
  ArrayXf s = ArrayXf::Zero(g.L);
  if (!luts.anyAmbient) return s;
  for (int c = 0; c < 3; ++c) {
    float wa = 0;
    for (int k = 0; k < luts.K; ++k) wa += float(w[k]) * luts.ambient[k][c];
    if (wa != 0) s += wa * g.S[c];
  }
  return s;
}

// Observations far below the prediction (summed over channels) are cast shadows: removed from M.
// The stray light is not shadowed: the test compares the direct parts (observation and prediction
// less the predicted stray light).
long long shadowTest(const Problem& pb, const ThreadScratch& ts, const ArrayXf* pred, const ArrayXf& stray,
                     ArrayXf* M) {
  const float ratio = float(pb.opt->shadow_ratio);
  if (ratio <= 0) return 0;
  const ArrayXf p = pred[0] + pred[1] + pred[2] - stray;
  const ArrayXf y = ts.Y[0] + ts.Y[1] + ts.Y[2] - stray;
  const float floor3 = 3 * float(pb.opt->noise_floor);
  long long n = 0;
  for (int l = 0; l < p.size(); ++l)
    if ((!pb.clear || ts.ratioTest[l] != 0) && p[l] > floor3 && y[l] < ratio * p[l])
      for (int c = 0; c < 3; ++c)
        if (M[c][l] != 0) {
          M[c][l] = 0;
          ++n;
        }
  return n;
}

// Masked residuals r_c = (Y_c - prediction_c) rw_c of the mixture with weights w for the shading
// `sh` (and, with `sh` a ShadingD, their derivatives along the tangent parameters a, b: ja, jb);
// censored observations count only while the prediction is below them. Returns the sum of squares.
double residualsD(const LutSet& luts, const Problem& pb, ThreadScratch& ts, const detail::ShadingD& sh,
                  const double* w, ArrayXf* r, ArrayXf* ja, ArrayXf* jb) {
  const PixelGeometry& g = ts.geom;
  const int L = g.L;
  const int K = luts.K;
  double sse = 0;
  for (int c = 0; c < 3; ++c) {
    float wd = 0;
    for (int k = 0; k < K; ++k) wd += float(w[k]) * luts.diffuse[k][c];
    ArrayXf& pred = ts.q0;
    ArrayXf& dA = ts.q1;
    ArrayXf& dB = ts.q2;
    pred = wd * sh.ni;
    dA = wd * sh.dni_a;
    dB = wd * sh.dni_b;
    for (int k = 0; k < K; ++k) {
      const float wf = float(w[k]) * luts.fresnel[k][c];
      if (wf == 0) continue;
      const size_t j = size_t(luts.lobeOf[k][c]);
      pred += wf * Eigen::Map<const ArrayXf>(sh.spec.data() + j * L, L);
      dA += wf * Eigen::Map<const ArrayXf>(sh.dspec_a.data() + j * L, L);
      dB += wf * Eigen::Map<const ArrayXf>(sh.dspec_b.data() + j * L, L);
    }
    pred *= g.EPhi[c];
    if (luts.anyAmbient) {
      float wa = 0;
      for (int k = 0; k < K; ++k) wa += float(w[k]) * luts.ambient[k][c];
      if (wa != 0) pred += wa * g.S[c];
    }
    ArrayXf& erw = ts.q3;
    erw = -(g.EPhi[c] * ts.rw[c]);
    r[c] = (ts.Y[c] - pred) * ts.rw[c];
    ja[c] = dA * erw;
    jb[c] = dB * erw;
    if (pb.opt->censor_saturated) {
      // a censored observation the prediction exceeds carries neither error nor slope
      const auto off = (ts.cens[c] > 0.0f) && (r[c] < 0.0f);
      r[c] = off.select(0.0f, r[c]);
      ja[c] = off.select(0.0f, ja[c]);
      jb[c] = off.select(0.0f, jb[c]);
    }
    sse += r[c].square().template cast<double>().sum();
  }
  return sse;
}

void tangentFrame(const Eigen::Vector3f& n, Eigen::Vector3f& t1, Eigen::Vector3f& t2) {
  t1 = n.unitOrthogonal();
  t2 = n.cross(t1);
}

// Levenberg-Marquardt on the 2 tangent-plane parameters (a, b) of the normal,
// n(a, b) = normalize(n + a t1 + b t2), with the analytic Jacobian of shadeBasesD. On entry ts.sh
// holds the shading (with derivatives, frame tangentFrame(n0)) at n0; on return, at the result.
// f_start / f_end: the weighted data misfit (sum of squares) at n0 and at the result.
constexpr double kNormalStepTol = 1e-4;  // radians (0.006 degrees)

Eigen::Vector3f refineNormal(const LutSet& luts, const Problem& pb, const Eigen::Vector3f& n0in, const double* w,
                             ThreadScratch& ts, int iterations, double* f_start, double* f_end) {
  Eigen::Vector3f n = n0in, t1, t2;
  tangentFrame(n, t1, t2);
  double lambda = 1e-3;
  double f0 = residualsD(luts, pb, ts, ts.sh, w, ts.r0, ts.ja0, ts.jb0);
  if (f_start) *f_start = f0;
  for (int it = 0; it < iterations; ++it) {
    double JtJ00 = 0, JtJ01 = 0, JtJ11 = 0, Jtr0 = 0, Jtr1 = 0;
    for (int c = 0; c < 3; ++c) {
      const ArrayXf& ja = ts.ja0[c];
      const ArrayXf& jb = ts.jb0[c];
      JtJ00 += ja.square().template cast<double>().sum();
      JtJ01 += (ja * jb).template cast<double>().sum();
      JtJ11 += jb.square().template cast<double>().sum();
      Jtr0 += (ja * ts.r0[c]).template cast<double>().sum();
      Jtr1 += (jb * ts.r0[c]).template cast<double>().sum();
    }
    if (JtJ00 + JtJ11 <= 0) break;
    bool improved = false, converged = false;
    double lastStep = 0;
    for (int tries = 0; tries < 4; ++tries) {
      const double d = lambda * (JtJ00 + JtJ11) * 0.5;
      const double a00 = JtJ00 + d, a11 = JtJ11 + d, a01 = JtJ01;
      const double det = a00 * a11 - a01 * a01;
      if (!(det > 0)) {
        lambda *= 10;
        continue;
      }
      // minimise |r0 + J delta|^2: delta = -(J'J + lambda)^-1 J'r0
      double da = -(a11 * Jtr0 - a01 * Jtr1) / det;
      double db = -(-a01 * Jtr0 + a00 * Jtr1) / det;
      const double step = std::sqrt(da * da + db * db);
      if (step < kNormalStepTol) {
        // converged: the model's own step is negligible, no trial shading needed
        converged = true;
        break;
      }
      const double maxStep = 0.2;  // radians (about 11 degrees) per step
      if (step > maxStep) {
        da *= maxStep / step;
        db *= maxStep / step;
      }
      const Eigen::Vector3f nn = (n + float(da) * t1 + float(db) * t2).normalized();
      if (nn.dot(pb.view) <= 0.02f) {
        lambda *= 10;
        continue;
      }
      Eigen::Vector3f u1, u2;
      tangentFrame(nn, u1, u2);
      detail::shadeBasesD(luts, ts.geom, nn, pb.view, u1, u2, ts.sh2);
      const double fn = residualsD(luts, pb, ts, ts.sh2, w, ts.ra, ts.jaT, ts.jbT);
      if (fn < f0) {
        n = nn;
        t1 = u1;
        t2 = u2;
        f0 = fn;
        std::swap(ts.sh, ts.sh2);
        for (int c = 0; c < 3; ++c) {
          std::swap(ts.r0[c], ts.ra[c]);
          std::swap(ts.ja0[c], ts.jaT[c]);
          std::swap(ts.jb0[c], ts.jbT[c]);
        }
        lambda = std::max(1e-7, lambda * 0.3);
        improved = true;
        lastStep = std::min(step, maxStep);
        break;
      }
      lambda *= 8;
    }
    if (!improved || converged) break;
    // Converged: a step below kNormalStepTol (radians) leaves the normal where it is to well under
    // the fit's accuracy; the remaining steps (each a shading of all lights) are skipped.
    if (lastStep < kNormalStepTol) break;
  }
  if (f_end) *f_end = f0;
  return n;
}

// The weighted misfit of a prediction (censored observations count only while under-predicted).
double weightedMisfit(const Problem& pb, ThreadScratch& ts, const ArrayXf* pred) {
  double sse = 0;
  for (int c = 0; c < 3; ++c) {
    ArrayXf& r = ts.q0;
    r = (ts.Y[c] - pred[c]) * ts.rw[c];
    if (pb.opt->censor_saturated) r = ((ts.cens[c] > 0.0f) && (r < 0.0f)).select(0.0f, r);
    sse += double(r.square().sum());
  }
  return sse;
}

// The weighted data misfit of the plain shading at n, in ts.sh2 (as residualsD, without derivatives).
double misfitAt(const LutSet& luts, const Problem& pb, ThreadScratch& ts, const Eigen::Vector3f& n, const double* w) {
  detail::shadeBases(luts, ts.geom, n, pb.view, ts.sh2);
  detail::mixturePrediction(luts, ts.geom, ts.sh2, w, ts.ra);
  return weightedMisfit(pb, ts, ts.ra);
}

// The prior toward the measured normal n_m (docs/svbrdf-fit.md): with f_m the misfit there, f_b
// the misfit at the best-fitting normal n_b (angle D from n_m) and e_b = f_b less the part the
// sensor's noise accounts for (FitOptions::observation_noise_rel: the model mismatch left), the
// data misfit is taken as the bowl f_b + gain (1 - t)^2 along the arc n_m -> n_b (gain = f_m - f_b)
// and the prior as e_b t^2 (D / sigma)^2 (moving by sigma costs the mismatch the best normal
// leaves); the minimum is at t = gain / (gain + e_b (D / sigma)^2). A move that leaves no mismatch
// (a wrong normal under the right model) is taken whole; one that leaves much of it is taken in part.
double priorFraction(double gain, double f_b, double D_rad, double sigma_rad) {
  if (!(gain > 0)) return 0.0;
  if (!(sigma_rad > 0)) return 1.0;
  const double q = D_rad / sigma_rad;
  return gain / (gain + std::max(0.0, f_b) * q * q);
}

// The misfit of shading `sh` with the weights re-solved for it (on the current fitting mask);
// leaves ts.A at that shading and the weights in w.
double misfitWithWeights(const LutSet& luts, const Problem& pb, ThreadScratch& ts, const detail::Shading& sh, double* w) {
  buildDesign(luts, ts.geom, sh, ts);
  solveWeights(luts.K, ts, ts.fit, w);
  predict(luts.K, ts, w, ts.pred);  // from the design just built: no second shading
  return weightedMisfit(pb, ts, ts.pred);
}

// The same at normal n (shaded into ts.sh2).
double misfitWithWeights(const LutSet& luts, const Problem& pb, ThreadScratch& ts, const Eigen::Vector3f& n, double* w) {
  detail::shadeBases(luts, ts.geom, n, pb.view, ts.sh2);
  return misfitWithWeights(luts, pb, ts, ts.sh2, w);
}

// Two measured normal maps: the prior's centre (their mean, pb.prior_normals) gives way to the SH
// normal (pb.sh_normals) where the current model explains the data with it by the fraction
// sh_choice_margin better (weights re-solved at each); when the centre also explains the data better
// than the current normal, the refinement starts from it. Returns whether the SH normal was chosen.
// On entry ts.sh holds the shading (with derivatives) at n; on return again, at the new n.
bool choosePriorCentre(const LutSet& luts, const Problem& pb, const cv::Point& px, ThreadScratch& ts,
                       Eigen::Vector3f& prior, Eigen::Vector3f& n, double* w) {
  const int K = luts.K;
  double wBest[kMaxK], wTry[kMaxK];
  for (int k = 0; k < K; ++k) wBest[k] = wTry[k] = w[k];
  Eigen::Vector3f centre = prior;
  const bool atPrior = (n - prior).squaredNorm() < 1e-12f;
  double fCentre = atPrior ? misfitWithWeights(luts, pb, ts, ts.sh, wBest) : misfitWithWeights(luts, pb, ts, prior, wBest);
  const cv::Vec3f a = pb.sh_normals->at<cv::Vec3f>(px.y, px.x);
  Eigen::Vector3f sh(a[0], a[1], a[2]);
  bool useSh = false;
  if (sh.allFinite() && sh.norm() > 0.5f) {
    sh.normalize();
    const double f = misfitWithWeights(luts, pb, ts, sh, wTry);
    if (f < (1.0 - pb.opt->sh_choice_margin) * fCentre) {
      fCentre = f;
      centre = sh;
      useSh = true;
      for (int k = 0; k < K; ++k) wBest[k] = wTry[k];
    }
  }
  prior = centre;
  for (int k = 0; k < K; ++k) wTry[k] = w[k];
  const bool atCentre = (n - centre).squaredNorm() < 1e-12f;
  const double fCur = atCentre ? fCentre : misfitWithWeights(luts, pb, ts, ts.sh, wTry);
  const bool move = !atCentre && fCentre <= fCur;
  for (int k = 0; k < K; ++k) w[k] = fCentre <= fCur ? wBest[k] : wTry[k];
  // the refinement starts from n: its shading with derivatives (kept in ts.sh when n stays) and
  // the design there (the candidates' designs overwrote it)
  if (move) {
    n = centre;
    Eigen::Vector3f t1, t2;
    tangentFrame(n, t1, t2);
    detail::shadeBasesD(luts, ts.geom, n, pb.view, t1, t2, ts.sh);
  }
  buildDesign(luts, ts.geom, ts.sh, ts);
  return useSh;
}

struct PixelUpdate {
  bool update_weights = true;
  bool update_normals = true;
  bool shadow_test = true;
};

Eigen::Vector3f readNormal(const float* nIn, const Eigen::Vector3f& view) {
  Eigen::Vector3f n(nIn[0], nIn[1], nIn[2]);
  if (!n.allFinite() || !(n.norm() > 0.5f)) n = view;
  return n.normalized();
}

// Per-pixel update: weights (with shadow exclusion), normal, weights again; accumulates errors.
void updatePixel(const LutSet& luts, const Problem& pb, const cv::Point& px, const float* obs, float* wOut,
                 float* nOut, const PixelUpdate& mode, ThreadScratch& ts, PassStats& st) {
  const int K = luts.K;
  detail::computeGeometry(pb.lights, pixelPos(pb, px), ts.geom);
  Eigen::Vector3f n = readNormal(nOut, pb.view);
  const Eigen::Vector3f nStart = n;
  double w[kMaxK];
  for (int k = 0; k < K; ++k) w[k] = std::max(0.0f, wOut[k]);
  prepareObs(pb, px, obs, ts, &st);
  const bool refine = mode.update_normals && pb.opt->normal_iterations > 0;
  if (refine) {
    // with the derivatives the normal step starts from (the same shading serves the weights)
    Eigen::Vector3f t1, t2;
    tangentFrame(n, t1, t2);
    detail::shadeBasesD(luts, ts.geom, n, pb.view, t1, t2, ts.sh);
  } else {
    detail::shadeBases(luts, ts.geom, n, pb.view, ts.sh);
  }
  buildDesign(luts, ts.geom, ts.sh, ts);
  if (mode.update_weights) solveWeights(K, ts, ts.fit, w);
  if (mode.shadow_test) {
    predict(K, ts, w, ts.pred);
    const long long ns = shadowTest(pb, ts, ts.pred, strayPrediction(luts, ts.geom, w), ts.fit);
    st.shadow += ns;
    const long long no = dropOvershoot(ts, ts.pred, ts.fit);
    if (ns + no > 0 && mode.update_weights) solveWeights(K, ts, ts.fit, w);
  } else {
    predict(K, ts, w, ts.pred);
    if (dropOvershoot(ts, ts.pred, ts.fit) > 0 && mode.update_weights) solveWeights(K, ts, ts.fit, w);
  }
  bool anyW = false;
  for (int k = 0; k < K; ++k) anyW |= w[k] > 0;
  if (refine && anyW) {
    for (int c = 0; c < 3; ++c) ts.rw[c] = ts.fit[c].max(ts.cens[c] * pb.train);
    Eigen::Vector3f prior;
    const Eigen::Vector3f* pp = nullptr;
    if (pb.prior_normals && !pb.prior_normals->empty()) {
      const cv::Vec3f v = pb.prior_normals->at<cv::Vec3f>(px.y, px.x);
      prior = Eigen::Vector3f(v[0], v[1], v[2]);
      if (prior.allFinite() && prior.norm() > 0.5f) {
        prior.normalize();
        pp = &prior;
      }
    }
    if (pp && pb.sh_normals) st.centre_sh += choosePriorCentre(luts, pb, px, ts, prior, n, w);
    double fStart = 0, fBest = 0;
    const Eigen::Vector3f nCur = n;
    n = refineNormal(luts, pb, n, w, ts, pb.opt->normal_iterations, &fStart, &fBest);  // leaves ts.sh at n
    if (pp && pb.opt->normal_prior_deg > 0) {
      const double D = std::acos(std::clamp(double(n.dot(*pp)), -1.0, 1.0));
      if (D > 1e-6) {
        // the misfit at the measured normal: known when the step started there (iteration 1)
        const double fM = (nCur - *pp).squaredNorm() < 1e-12f ? fStart : misfitAt(luts, pb, ts, *pp, w);
        // the misfit the sensor's noise explains is not model mismatch: only the excess counts
        double yy = 0;
        for (int c = 0; c < 3; ++c) yy += double((ts.Y[c] * ts.rw[c]).square().sum());
        const double noise = pb.opt->observation_noise_rel * pb.opt->observation_noise_rel * yy;
        const double width = pb.prior_deg ? double(pb.prior_deg->at<float>(px.y, px.x)) : pb.opt->normal_prior_deg;
        const double t = priorFraction(fM - fBest, std::max(0.0, fBest - noise), D, width * kPi / 180.0);
        if (t < 0.999) {
          n = (*pp + float(t) * (n - *pp)).normalized();  // along the arc (D is small)
          detail::shadeBases(luts, ts.geom, n, pb.view, ts.sh);
        }
      }
    }
    buildDesign(luts, ts.geom, ts.sh, ts);
    if (mode.update_weights) solveWeights(K, ts, ts.fit, w);
    st.normal_change_deg += std::acos(std::clamp(double(n.dot(nStart)), -1.0, 1.0)) * 180.0 / kPi;
    st.normal_n++;
  }
  predict(K, ts, w, ts.pred);
  for (int c = 0; c < 3; ++c) {
    ArrayXf& r2 = ts.q0;
    r2 = (ts.Y[c] - ts.pred[c]).square() * ts.valid[c];
    st.train_sse += double((r2 * ts.fit[c]).sum());
    st.train_n += static_cast<long long>((ts.fit[c] * ts.valid[c]).sum());
    st.held_sse += double((r2 * pb.held).sum());
    st.held_n += static_cast<long long>((ts.valid[c] * pb.held).sum());
  }
  for (int k = 0; k < K; ++k) wOut[k] = float(w[k]);
  nOut[0] = n.x();
  nOut[1] = n.y();
  nOut[2] = n.z();
}

// 10-fold CV error of one pixel: weights refitted without each fold, error on that fold (all valid
// observations of the fold, shadows included).
void cvPixel(const LutSet& luts, const Problem& pb, const cv::Point& px, const float* obs, const float* wIn,
             const float* nIn, ThreadScratch& ts, double& sse, double& sae, long long& cnt) {
  const int K = luts.K;
  detail::computeGeometry(pb.lights, pixelPos(pb, px), ts.geom);
  const Eigen::Vector3f n = readNormal(nIn, pb.view);
  prepareObs(pb, px, obs, ts, nullptr);
  detail::shadeBases(luts, ts.geom, n, pb.view, ts.sh);
  buildDesign(luts, ts.geom, ts.sh, ts);
  double w[kMaxK];
  for (int k = 0; k < K; ++k) w[k] = wIn[k];
  predict(K, ts, w, ts.pred);
  shadowTest(pb, ts, ts.pred, strayPrediction(luts, ts.geom, w), ts.fit);
  dropOvershoot(ts, ts.pred, ts.fit);
  ArrayXf M[3];
  for (int f = 0; f < pb.folds; ++f) {
    for (int c = 0; c < 3; ++c) M[c] = ts.fit[c] * (1.0f - pb.foldMask[f]);
    double wf[kMaxK];
    solveWeights(K, ts, M, wf);
    predict(K, ts, wf, ts.pred);
    for (int c = 0; c < 3; ++c) {
      const ArrayXf m = ts.valid[c] * pb.foldMask[f];
      sse += ((ts.Y[c] - ts.pred[c]).square() * m).template cast<double>().sum();
      sae += ((ts.Y[c] - ts.pred[c]).abs() * m).template cast<double>().sum();
      cnt += static_cast<long long>(m.sum());
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Basis update: normal equations in "node space" per channel (diffuse + 90 NDF node values per
// basis, Fresnel = 1), accumulated over the sample pixels; solved as NNLS in "step space"
// (D_b = sum_{j>=b} delta_j, delta >= 0) with the Fresnel colour alternated.
struct BasisGram {
  int K = 0;
  Eigen::MatrixXd G[3];
  Eigen::VectorXd r[3];
  double yy = 0;
  long long n = 0;
  void init(int k) {
    K = k;
    for (int c = 0; c < 3; ++c) {
      G[c] = Eigen::MatrixXd::Zero(k * kNodeCols, k * kNodeCols);
      r[c] = Eigen::VectorXd::Zero(k * kNodeCols);
    }
    yy = 0;
    n = 0;
  }
  void add(const BasisGram& o) {
    for (int c = 0; c < 3; ++c) {
      G[c] += o.G[c];
      r[c] += o.r[c];
    }
    yy += o.yy;
    n += o.n;
  }
  // accumulatePixel fills the lower triangles only (half the work); the solves need the whole Gram
  void symmetrise() {
    for (int c = 0; c < 3; ++c) G[c].triangularView<Eigen::StrictlyUpper>() = G[c].transpose();
  }
};

// Accumulates one pixel's training observations. `luts` give the current G (and the previous
// NDF, which only matters through G).
void accumulatePixel(const std::vector<Basis>& bases, const Problem& pb, const cv::Point& px, const float* obs,
                     const float* wIn, const float* nIn, ThreadScratch& ts, BasisGram& gram) {
  const int K = static_cast<int>(bases.size());
  const int L = static_cast<int>(pb.role.size());
  detail::computeGeometry(pb.lights, pixelPos(pb, px), ts.geom);
  Eigen::Vector3f nf(nIn[0], nIn[1], nIn[2]);
  if (!(nf.norm() > 0.5f) || !nf.allFinite()) nf = pb.view;
  nf.normalize();
  const Eigen::Vector3d n = nf.cast<double>();
  const Eigen::Vector3d o = pb.view.cast<double>();
  prepareObs(pb, px, obs, ts, nullptr);
  const double no = std::max(1e-3, n.dot(o));
  int active[16], na = 0;
  for (int k = 0; k < K; ++k)
    if (wIn[k] > 0) active[na++] = k;
  if (na == 0) return;
  // Observations far below the current model's prediction are shadows and left out.
  int idx[5 * kMaxK];
  double val[5 * kMaxK][3];
  const bool fitSlope = pb.opt->fresnel_theta_d;
  for (int l = 0; l < L; ++l) {
    if (pb.role[l] < 0) continue;
    const Eigen::Vector3d i(ts.geom.ix[l], ts.geom.iy[l], ts.geom.iz[l]);
    const double ni = n.dot(i);
    if (ni <= 0) continue;
    const Eigen::Vector3d h(ts.geom.hx[l], ts.geom.hy[l], ts.geom.hz[l]);
    const double th = std::acos(std::clamp(n.dot(h), -1.0, 1.0));
    const double x = th / (kPi / 180.0) - 0.5;
    int b0;
    double t;
    if (x <= 0) {
      b0 = 0;
      t = 0;
    } else if (x >= kNdfBins - 1) {
      b0 = kNdfBins - 1;
      t = 0;  // beyond the last centre: tail handled as the last node (small)
    } else {
      b0 = static_cast<int>(x);
      t = x - b0;
    }
    int m = 0;
    double pred[3] = {0, 0, 0}, strayPred = 0;
    // stray irradiance relative to the direct one (the same for all channels: both carry the LED's colour)
    const double sRel = ts.geom.EPhi[0][l] > 0 ? double(ts.geom.S[0][l]) / ts.geom.EPhi[0][l] : 0.0;
    for (int a = 0; a < na; ++a) {
      const int k = active[a];
      const Basis& B = bases[k];
      const double w = wIn[k];
      // the NDF node columns of channel c: w G_c / (4 n.o) (times D nodes, times E Phi); G_c is the
      // same for all channels unless the basis has one NDF per channel
      // the NDF node columns of channel c also carry the Fresnel factor of theta_d (1 without a slope)
      const double cosd = std::clamp(double(ts.geom.oh[l]), 0.0, 1.0);
      const double phi = fresnelFactor(B, cosd);
      double spec[3];
      if (B.ndf_per_channel)
        for (int c = 0; c < 3; ++c) spec[c] = w * shadowingG(B, n, o, i, c) * phi / (4 * no);
      else
        spec[0] = spec[1] = spec[2] = w * shadowingG(B, n, o, i) * phi / (4 * no);
      for (int c = 0; c < 3; ++c) val[m][c] = w * ni / kPi;
      idx[m++] = k * kNodeCols;
      if (sRel > 0) {
        for (int c = 0; c < 3; ++c) val[m][c] = w * sRel / kPi;
        idx[m++] = k * kNodeCols + 1;
      }
      for (int c = 0; c < 3; ++c) val[m][c] = spec[c] * (1 - t);
      idx[m++] = k * kNodeCols + 2 + b0;
      if (t > 0 && b0 + 1 < kNdfBins) {
        for (int c = 0; c < 3; ++c) val[m][c] = spec[c] * t;
        idx[m++] = k * kNodeCols + 3 + b0;
      }
      double Dc[3];
      for (int c = 0; c < 3; ++c) {
        const auto& nd = ndfTable(B, c);
        Dc[c] = (1 - t) * nd[b0] + (t > 0 && b0 + 1 < kNdfBins ? t * nd[b0 + 1] : 0.0);
        pred[c] += w * B.diffuse_rgb[c] * ni / kPi + B.fresnel_rgb[c] * B.specular * Dc[c] * spec[c];
        strayPred += w * B.ambient_rgb[c] / kPi * ts.geom.S[c][l];
      }
      // the slope's column: d(radiance)/d(slope) per unit Fresnel colour, with the previous NDF in
      // the units of the basis solve's nodes (specular times the largest Fresnel channel)
      if (fitSlope && !B.ndf_per_channel && phi > 0) {
        const double scale = B.specular * B.fresnel_rgb.maxCoeff() * (1.0 - cosd) / phi;
        if (scale > 0) {
          for (int c = 0; c < 3; ++c) val[m][c] = spec[c] * Dc[c] * scale;
          idx[m++] = k * kNodeCols + kSlopeCol;
        }
      }
    }
    double pl = 0, yl = 0;
    for (int c = 0; c < 3; ++c) {
      pl += ts.geom.EPhi[c][l] * pred[c];
      yl += ts.Y[c][l];
    }
    // cast shadows: the direct part of the observation far below the direct prediction
    if (pb.opt->shadow_ratio > 0 && (!pb.clear || ts.ratioTest[l] != 0) && pl > 3 * pb.opt->noise_floor &&
        yl - strayPred < pb.opt->shadow_ratio * pl)
      continue;
    for (int c = 0; c < 3; ++c) {
      if (ts.fit[c][l] == 0) continue;
      if (ts.cens[c][l] != 0 && ts.geom.EPhi[c][l] * pred[c] + strayPred / 3 >= ts.Y[c][l]) continue;
      const double s = ts.geom.EPhi[c][l];
      const double y = ts.Y[c][l];
      Eigen::MatrixXd& G = gram.G[c];
      Eigen::VectorXd& r = gram.r[c];
      // idx is ascending (bases in order; within one: diffuse, ambient, NDF nodes, slope), so this
      // fills the lower triangle, down each column; symmetrise() mirrors it once per update
      for (int p = 0; p < m; ++p) {
        const double vp = val[p][c] * s;
        r(idx[p]) += vp * y;
        for (int q = p; q < m; ++q) G(idx[q], idx[p]) += vp * val[q][c] * s;
      }
      gram.yy += y * y;
      gram.n++;
    }
  }
}

// A ridge relative to each unknown's own diagonal (floored at 1e-20 of the largest): the basis
// update's columns differ by many orders of magnitude (diffuse against sharp NDF steps), so one
// ridge scaled by the largest diagonal would bias the small ones.
void addRelativeRidge(Eigen::MatrixXd& H, double rel) {
  const double dmax = std::max(1e-300, H.diagonal().maxCoeff());
  for (Eigen::Index i = 0; i < H.rows(); ++i) H(i, i) += rel * std::max(H(i, i), 1e-20 * dmax);
}

// Minimises u'Hu - 2u'r over u >= 0 by block Gauss-Seidel over K blocks of n unknowns (one per
// basis), each block an exact NNLS, starting from u and sweeping until the objective settles
// (relative to yy, the data's sum of squares). Every block step is an exact minimisation, so the
// result never ends above the start's objective.
void solveBlocksNnls(const Eigen::MatrixXd& H, const Eigen::VectorXd& r, int K, int n, double yy, Eigen::VectorXd& u) {
  auto quad = [&] { return u.dot(H * u) - 2 * u.dot(r); };
  double fPrev = quad();
  for (int sweep = 0; sweep < (K == 1 ? 1 : 60); ++sweep) {
    for (int k = 0; k < K; ++k) {
      Eigen::VectorXd rk = r.segment(k * n, n);
      for (int j = 0; j < K; ++j)
        if (j != k) rk -= H.block(k * n, j * n, n, n) * u.segment(j * n, n);
      u.segment(k * n, n) = nnlsGram(H.block(k * n, k * n, n, n), rk, 1e-12).x;
    }
    const double f = quad();
    const bool settled = fPrev - f <= 1e-7 * (std::abs(f) + yy);
    fPrev = f;
    if (settled) break;
  }
}

// The stray-light response tied to the BRDF (FitOptions::stray_light): a basis' ambient albedo is
// its directional albedo at o = n, rho_d + (the lobe's albedo), linear in the diffuse and in the NDF:
// sum_b q_b D_b with the node weights q of lobeAlbedoWeights (from the previous bases' shadowing).
// In step space, step j raises the nodes 0..j, so its weight is q_0 + ... + q_j.
Eigen::VectorXd stepWeights(const std::array<double, kNdfBins>& q) {
  Eigen::VectorXd Q(kNdfBins);
  std::partial_sum(q.begin(), q.end(), Q.data());
  return Q;
}

// Per-channel bases (Basis::ndf_per_channel): the channels decouple, and each channel's unknowns per
// basis are its diffuse and ambient albedo and its own NDF steps (specular * Fresnel folded in):
// the node-space Gram of the channel itself, solved in step space by exact block NNLS, warm-started
// from `prev`.
std::vector<Basis> solveBasesPerChannel(const BasisGram& gram, const std::vector<Basis>& prev,
                                        const Eigen::MatrixXd* Gs, const Eigen::VectorXd* rs, bool tieAmbient) {
  const int K = gram.K;
  const int NC = K * kNodeCols;
  std::vector<Basis> out(K);
  for (int k = 0; k < K; ++k) {
    out[k].name = prev[k].name;
    out[k].ndf_per_channel = true;
    out[k].fresnel_slope = prev[k].fresnel_slope;  // not fitted with per-channel lobes
    out[k].specular = 1.0;
    out[k].fresnel_rgb.setOnes();
  }
  for (int c = 0; c < 3; ++c) {
    Eigen::MatrixXd H = Gs[c];
    Eigen::VectorXd rc = rs[c];
    if (tieAmbient) {
      // the ambient column folds into the diffuse and the NDF steps (its own unknown stays 0):
      // H = P' Gs P with P the identity but for the ambient rows
      std::vector<Eigen::Triplet<double>> tr;
      tr.reserve(size_t(NC) + size_t(K * kNdfBins));
      for (int i = 0; i < NC; ++i)
        if (i % kNodeCols != 1 && i % kNodeCols != kSlopeCol) tr.emplace_back(i, i, 1.0);
      for (int k = 0; k < K; ++k) {
        const int a = k * kNodeCols + 1;
        tr.emplace_back(a, k * kNodeCols, 1.0);
        const Eigen::VectorXd Q = stepWeights(lobeAlbedoWeights(prev[k], c));
        for (int j = 0; j < kNdfBins; ++j) tr.emplace_back(a, k * kNodeCols + 2 + j, Q(j));
      }
      Eigen::SparseMatrix<double> P(NC, NC);
      P.setFromTriplets(tr.begin(), tr.end());
      const Eigen::MatrixXd GP = Gs[c] * P;
      H = P.transpose() * GP;
      rc = P.transpose() * rs[c];
    }
    addRelativeRidge(H, 1e-10);
    Eigen::VectorXd u = Eigen::VectorXd::Zero(NC);
    for (int k = 0; k < K; ++k) {
      u(k * kNodeCols) = std::max(0.0, prev[k].diffuse_rgb[c]);
      u(k * kNodeCols + 1) = tieAmbient ? 0.0 : std::max(0.0, prev[k].ambient_rgb[c]);
      const auto& nd = ndfTable(prev[k], c);
      const double sc = std::max(0.0, prev[k].specular * prev[k].fresnel_rgb[c]);
      for (int j = 0; j < kNdfBins; ++j) {
        const double next = j + 1 < kNdfBins ? nd[j + 1] : 0.0;
        u(k * kNodeCols + 2 + j) = std::max(0.0, sc * (nd[j] - next));
      }
    }
    solveBlocksNnls(H, rc, K, kNodeCols, gram.yy, u);
    for (int k = 0; k < K; ++k) {
      Basis& b = out[k];
      b.diffuse_rgb[c] = u(k * kNodeCols);
      b.ambient_rgb[c] = u(k * kNodeCols + 1);
      double acc = 0;
      for (int j = kNdfBins - 1; j >= 0; --j) {
        acc += u(k * kNodeCols + 2 + j);
        b.ndf_rgb[c][j] = acc;
      }
    }
  }
  for (auto& b : out) {
    normaliseNdf(b);
    refreshShadowing(b);
    if (tieAmbient) b.ambient_rgb = directionalAlbedo(b);
  }
  return out;
}

// Solves the bases from the accumulated Gram. `prev` gives the Fresnel colours to start from.
std::vector<Basis> solveBases(const BasisGram& gram, const std::vector<Basis>& prev, bool tieAmbient, bool fitSlope) {
  const int K = gram.K;
  const int NC = K * kNodeCols;
  // Node -> step transform within each basis block: step column j = sum_{b<=j} node column b.
  auto toSteps = [&](const Eigen::MatrixXd& G, Eigen::MatrixXd& out, const Eigen::VectorXd& r, Eigen::VectorXd& ro) {
    out = G;
    ro = r;
    // columns
    for (int k = 0; k < K; ++k) {
      const int base = k * kNodeCols + 2;
      for (int j = 1; j < kNdfBins; ++j) {
        out.col(base + j) += out.col(base + j - 1);
        ro(base + j) += ro(base + j - 1);
      }
    }
    for (int k = 0; k < K; ++k) {
      const int base = k * kNodeCols + 2;
      for (int j = 1; j < kNdfBins; ++j) out.row(base + j) += out.row(base + j - 1);
    }
  };
  Eigen::MatrixXd Gs[3];
  Eigen::VectorXd rs[3];
  for (int c = 0; c < 3; ++c) toSteps(gram.G[c], Gs[c], gram.r[c], rs[c]);
  if (K > 0 && prev[0].ndf_per_channel) return solveBasesPerChannel(gram, prev, Gs, rs, tieAmbient);
  // lobe-albedo node and step weights per basis (one lobe for all channels in the paper's model)
  std::vector<std::array<double, kNdfBins>> q(size_t(tieAmbient ? K : 0));
  std::vector<Eigen::VectorXd> Q(q.size());
  for (size_t k = 0; k < q.size(); ++k) {
    q[k] = lobeAlbedoWeights(prev[k], 0);
    Q[k] = stepWeights(q[k]);
  }

  Eigen::MatrixXd F(K, 3);
  for (int k = 0; k < K; ++k)
    for (int c = 0; c < 3; ++c) F(k, c) = prev[k].fresnel_rgb[c];
  // [d_r d_g d_b a_r a_g a_b delta(90)] per basis, warm-started from `prev` (Fresnel's largest
  // channel carries the NDF scale): every block step below is an exact minimisation, so the solve
  // never ends above the previous bases' error.
  Eigen::VectorXd u = Eigen::VectorXd::Zero(K * kUnk);
  for (int k = 0; k < K; ++k) {
    const double m = F.row(k).maxCoeff();
    if (m > 0) F.row(k) /= m;
    else F.row(k).setOnes();
    for (int c = 0; c < 3; ++c) {
      u(k * kUnk + c) = std::max(0.0, prev[k].diffuse_rgb[c]);
      u(k * kUnk + 3 + c) = tieAmbient ? 0.0 : std::max(0.0, prev[k].ambient_rgb[c]);
    }
    const double sc = std::max(0.0, prev[k].specular) * std::max(0.0, m);
    for (int j = 0; j < kNdfBins; ++j) {
      const double next = j + 1 < kNdfBins ? prev[k].ndf[j + 1] : 0.0;
      u(k * kUnk + 6 + j) = std::max(0.0, sc * (prev[k].ndf[j] - next));
    }
  }
  // unknown index of channel column i' (and its Fresnel scale)
  auto mapCol = [&](int ip, int c, double& scale) {
    const int k = ip / kNodeCols, rr = ip % kNodeCols;
    if (rr < 2) {
      scale = 1;
      return k * kUnk + 3 * rr + c;
    }
    if (rr == kSlopeCol) {  // not an unknown of this solve (the slope step below)
      scale = 0;
      return -1;
    }
    scale = F(k, c);
    return k * kUnk + 6 + (rr - 2);
  };
  // channel column -> unknowns (P sparse: one entry per column, and with the tied ambient its column
  // spread over the diffuse and the NDF steps); the model's step-space coefficients are P u
  auto columnsToUnknowns = [&](int c) {
    std::vector<Eigen::Triplet<double>> tr;
    tr.reserve(size_t(NC) + size_t(tieAmbient ? K * kNdfBins : 0));
    for (int i = 0; i < NC; ++i) {
      double scale = 0;
      const int m = mapCol(i, c, scale);
      const int k = i / kNodeCols;
      if (tieAmbient && i % kNodeCols == 1) {
        tr.emplace_back(i, k * kUnk + c, 1.0);
        if (F(k, c) != 0)
          for (int j = 0; j < kNdfBins; ++j) tr.emplace_back(i, k * kUnk + 6 + j, F(k, c) * Q[size_t(k)](j));
      } else if (i % kNodeCols == kSlopeCol) {
        if (fitSlope && F(k, c) != 0) {
          tr.emplace_back(i, k * kUnk + kSlopeUp, F(k, c));
          tr.emplace_back(i, k * kUnk + kSlopeDown, -F(k, c));
        }
      } else if (scale != 0) {
        tr.emplace_back(i, m, scale);
      }
    }
    Eigen::SparseMatrix<double> P(NC, K * kUnk);
    P.setFromTriplets(tr.begin(), tr.end());
    return P;
  };
  Eigen::MatrixXd H;
  Eigen::VectorXd rh;
  for (int round = 0; round < 3; ++round) {
    // --- NDF (steps) and diffuse with Fresnel fixed: H = sum_c P' Gs P, rh = sum_c P' rs ---
    H = Eigen::MatrixXd::Zero(K * kUnk, K * kUnk);
    rh = Eigen::VectorXd::Zero(K * kUnk);
    for (int c = 0; c < 3; ++c) {
      const Eigen::SparseMatrix<double> P = columnsToUnknowns(c);
      const Eigen::MatrixXd GP = Gs[c] * P;
      H += P.transpose() * GP;
      rh += P.transpose() * rs[c];
    }
    addRelativeRidge(H, 1e-10);
    solveBlocksNnls(H, rh, K, kUnk, gram.yy, u);
    // --- Fresnel colour (and diffuse) with the NDF shape fixed, per channel ---
    Eigen::MatrixXd S(K, kNdfBins);  // node values D_b = sum_{j>=b} delta_j
    for (int k = 0; k < K; ++k) {
      double acc = 0;
      for (int b = kNdfBins - 1; b >= 0; --b) {
        acc += u(k * kUnk + 6 + b);
        S(k, b) = acc;
      }
    }
    for (int c = 0; c < 3; ++c) {
      // reduced columns: [diffuse_k, ambient_k, spec_k = sum_b S_kb node_kb]
      Eigen::MatrixXd P = Eigen::MatrixXd::Zero(NC, 3 * K);
      for (int k = 0; k < K; ++k) {
        P(k * kNodeCols, 3 * k) = 1;
        for (int b = 0; b < kNdfBins; ++b) P(k * kNodeCols + 2 + b, 3 * k + 2) = S(k, b);
        // the slope's change scales with the Fresnel colour like the lobe it belongs to
        P(k * kNodeCols + kSlopeCol, 3 * k + 2) = u(k * kUnk + kSlopeUp) - u(k * kUnk + kSlopeDown);
        if (tieAmbient) {  // ambient = diffuse + F (lobe albedo of the current shape)
          double qS = 0;
          for (int b = 0; b < kNdfBins; ++b) qS += q[size_t(k)][size_t(b)] * S(k, b);
          P(k * kNodeCols + 1, 3 * k) = 1;
          P(k * kNodeCols + 1, 3 * k + 2) = qS;
        } else {
          P(k * kNodeCols + 1, 3 * k + 1) = 1;
        }
      }
      Eigen::MatrixXd Gr = P.transpose() * gram.G[c] * P;
      Eigen::VectorXd rr = P.transpose() * gram.r[c];
      addRelativeRidge(Gr, 1e-12);
      const Eigen::VectorXd x = nnlsGram(Gr, rr, 1e-12).x;
      for (int k = 0; k < K; ++k) {
        u(k * kUnk + c) = x(3 * k);
        u(k * kUnk + 3 + c) = x(3 * k + 1);
        F(k, c) = x(3 * k + 2);  // relative to the current shape
      }
    }
    for (int k = 0; k < K; ++k) {
      const double m = F.row(k).maxCoeff();
      if (m > 0) {
        F.row(k) /= m;
        u.segment(k * kUnk + 6, kNdfBins + 2) *= m;
      } else {
        F.row(k).setOnes();
        u.segment(k * kUnk + 6, kNdfBins + 2).setZero();
      }
    }
  }
  std::vector<Basis> out(K);
  for (int k = 0; k < K; ++k) {
    Basis& b = out[k];
    b.name = prev[k].name;
    for (int c = 0; c < 3; ++c) {
      b.diffuse_rgb[c] = u(k * kUnk + c);
      b.ambient_rgb[c] = u(k * kUnk + 3 + c);
      b.fresnel_rgb[c] = F(k, c);
    }
    double acc = 0;
    for (int j = kNdfBins - 1; j >= 0; --j) {
      acc += u(k * kUnk + 6 + j);
      b.ndf[j] = acc;
    }
    b.specular = 1.0;
    // Fresnel slope (FitOptions::fresnel_theta_d), solved with the NDF above as a Gauss-Newton step.
    // Its column holds the previous NDF, so its change relative to the new NDF is the solved change
    // over lambda, the ratio of the new NDF's scale (b.ndf, not yet normalised) to the previous one's.
    b.fresnel_slope = prev[k].fresnel_slope;
    const double d = u(k * kUnk + kSlopeUp) - u(k * kUnk + kSlopeDown);
    if (fitSlope && d != 0) {
      const double Iprev = prev[k].specular * prev[k].fresnel_rgb.maxCoeff() * ndfProjectedIntegral(prev[k].ndf);
      const double lam = Iprev > 0 ? ndfProjectedIntegral(b.ndf) / Iprev : 0.0;
      if (lam > 0 && std::isfinite(d / lam))
        b.fresnel_slope = std::clamp(b.fresnel_slope + d / lam, kFresnelSlopeMin, kFresnelSlopeMax);
    }
  }
  for (auto& b : out) {
    normaliseNdf(b);
    refreshShadowing(b);
    if (tieAmbient) b.ambient_rgb = directionalAlbedo(b);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Initial normals by Lambertian photometric stereo on the luminance of the mid-range observations.
Eigen::Vector3f psNormal(const Problem& pb, const PixelGeometry& g, const float* obs) {
  const int L = g.L;
  std::vector<std::pair<float, int>> v;
  v.reserve(L);
  for (int l = 0; l < L; ++l) {
    if (pb.role[l] < 0) continue;
    const float y = obs[l] + obs[L + l] + obs[2 * L + l];
    if (!std::isfinite(y)) continue;
    const float e = g.EPhi[0][l] + g.EPhi[1][l] + g.EPhi[2][l];
    if (e <= 0) continue;
    v.emplace_back(y / e, l);
  }
  if (v.size() < 6) return pb.view;
  // Partial selection (O(L)): the lights between the 35th and 85th percentile in [lo, hi).
  const size_t lo = v.size() * 35 / 100, hi = v.size() * 85 / 100;
  std::nth_element(v.begin(), v.begin() + lo, v.end());
  std::nth_element(v.begin() + lo, v.begin() + hi, v.end());
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t j = lo; j < hi; ++j) {
    const int l = v[j].second;
    const Eigen::Vector3d i(g.ix[l], g.iy[l], g.iz[l]);
    M += i * i.transpose();
    b += i * v[j].first;
  }
  const Eigen::Vector3d gsol = M.ldlt().solve(b);
  if (!gsol.allFinite() || gsol.norm() <= 0) return pb.view;
  Eigen::Vector3f n = gsol.normalized().cast<float>();
  if (n.dot(pb.view) < 0.05f) return pb.view;
  return n;
}

constexpr int kFeat = 5;
constexpr size_t kSweepPixels = 6000;  // the automatic K's sub-sample (a stride of the sample)
// The small-material check's candidate fits: a basis that halves its group's error does so within a
// few iterations (and fewer iterations than the chosen fit's only make the global CV test stricter).
constexpr int kSmallIterations = 4;
// The stray-light decision's two fits (FitOptions::stray_light_auto): the difference shows at once.
constexpr int kStrayIterations = 2;
// Appearance features for clustering: log luminance albedo, 2 chromaticities, log specular ratio,
// specular sharpness proxy (fraction of lights above half the peak).
void pixelFeatures(const Problem& pb, const PixelGeometry& g, const Eigen::Vector3f& n, const float* obs, float* f) {
  const int L = g.L;
  std::vector<std::pair<float, int>> v;
  v.reserve(L);
  for (int l = 0; l < L; ++l) {
    if (pb.role[l] < 0) continue;
    const float ni = n.x() * g.ix[l] + n.y() * g.iy[l] + n.z() * g.iz[l];
    if (ni < 0.2f) continue;
    const float y = obs[l] + obs[L + l] + obs[2 * L + l];
    if (!std::isfinite(y)) continue;
    const float e = (g.EPhi[0][l] + g.EPhi[1][l] + g.EPhi[2][l]) / 3.0f * ni;
    v.emplace_back(y / (3.0f * e), l);
  }
  for (int k = 0; k < kFeat; ++k) f[k] = 0;
  if (v.size() < 4) return;
  const size_t half = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + half, v.end());  // [0, half) is the darker half
  const float peakVal = std::max_element(v.begin() + half, v.end())->first;
  double rgb[3] = {0, 0, 0};
  for (size_t j = 0; j < half; ++j) {
    const int l = v[j].second;
    const float ni = n.x() * g.ix[l] + n.y() * g.iy[l] + n.z() * g.iz[l];
    for (int c = 0; c < 3; ++c) rgb[c] += obs[c * L + l] / (g.EPhi[c][l] * ni);
  }
  const double sum = rgb[0] + rgb[1] + rgb[2] + 1e-12;
  const float med = v[half].first, peak = peakVal;
  f[0] = float(std::log(std::max(1e-6, sum / (3.0 * half))));
  f[1] = float(rgb[0] / sum);
  f[2] = float(rgb[1] / sum);
  f[3] = float(std::log1p(std::max(0.0f, peak - med) / std::max(1e-6f, med)));
  int above = 0;
  for (const auto& e : v)
    if (e.first - med > 0.5f * (peak - med)) ++above;
  f[4] = float(double(above) / v.size());
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The limits are the option table's (fit_options.cpp), declared once with the flags and the record.
void FitOptions::validate() const { validateFitOptions(*this); }

Eigen::Vector3d strayIrradiance(const Rig& rig, int led, cv::Size field, double zenith, double grazing) {
  // Uniform over the field: evaluated at the field centre (as the paper's calibration and the simulator).
  const Eigen::Vector3d centre = rig.pixelPosition_mm((field.width - 1) / 2.0, (field.height - 1) / 2.0, 0);
  return rig.strayIrradiance(size_t(led), centre, zenith, grazing) * rig.lights.at(size_t(led)).intensity_rgb;
}

// ---------------------------------------------------------------------------------------------
namespace {

struct State {
  std::vector<Basis> bases;
  cv::Mat W;  // CV_32FC(K)
  cv::Mat N;  // CV_32FC3
};

// The in-memory sample of pixels (their observations) for the basis update, CV and K choice.
struct Sample {
  Block blk;
  std::vector<float> w;  // per pixel K weights (sample-only fits)
  std::vector<float> n;  // per pixel normal
  std::vector<char> cv;  // pixel takes part in the CV estimate
};

class Fitter {
public:
  Fitter(const FitInput& in, const FitOptions& opt, const ProgressFn& progress, const CancelToken* cancel)
      : in_(in), opt_(opt), progress_(progress), cancel_(cancel) {
    threads_ = threadCount(opt.threads);
  }

  FitResult run(const IterationCallback& onIteration);

private:
  void setupLights();
  void checkLightSpread();
  std::vector<cv::Rect> tiles() const;
  void pass0();
  // FitOptions::cast_shadows: vis_ from the relief of `normals` (DCT integration), pb_.vis set.
  void updateVisibility(const cv::Mat& normals);
  std::vector<Basis> initBasesFromLabels(int K, const std::vector<int>& sampleLabels, int nClusters);
  std::vector<int> cluster(int K, int& nClusters, cv::Mat& centres);
  // The sample's features standardised (each minus its mean over the sample, over its standard
  // deviation, floored at 1e-3): the k-means input, and the scale the full image is labelled in.
  struct FeatureScale {
    std::vector<double> mu, sd;
  };
  FeatureScale featureScale() const;
  cv::Mat sampleFeatures() const;
  // sampleFeatures()' rows of the given sample pixels.
  cv::Mat sampleFeatureRows(const std::vector<int>& rows) const;
  // cv::kmeans of the rows of F into K clusters (k-means++, 4 attempts, seeded by FitOptions::seed
  // so every call is reproducible): the label per row.
  std::vector<int> kmeansLabels(const cv::Mat& F, int K, cv::Mat& centres) const;
  // 10-fold CV error on the CV pixels: RMSE and mean absolute error.
  struct CvError {
    double rmse = 0, mae = 0;
  };
  CvError sampleCv(const std::vector<Basis>& bases, const float* W, const float* N) const;
  std::vector<Basis> sampleBasisUpdate(const std::vector<Basis>& bases, const float* W, const float* N) const;
  void sampleUpdate(const std::vector<Basis>& bases, std::vector<float>& W, std::vector<float>& N, bool normals,
                    bool shadow) const;
  void normaliseScale(std::vector<Basis>& bases, std::vector<float>& Wsample, cv::Mat* Wfull, std::vector<std::string>& warn);
  // The automatic K's fit on (a stride of) the sample: from k-means labels, or from the previous
  // K's result with its worst-fitting cluster split in two; the better by CV.
  struct SampleFit {
    double cv = 1e300;
    int nc = 0;                 // distinct clusters (bases)
    std::vector<int> labels;    // per subsample pixel: the basis of largest weight
    std::vector<Basis> bases;
    std::vector<float> W, N;    // the subsample's weights and normals for `bases`
    bool split = false;         // this fit started from the split of the previous K's clusters
  };
  SampleFit fitOnSample(int K, const SampleFit* previous);
  SampleFit fitSampleFrom(const std::vector<int>& labels, int nc, int maxIterations = 10);
  std::vector<int> splitWorstCluster(const SampleFit& prev) const;
  // Per sample pixel: its 10-fold CV mean absolute error relative to its mean observation (NaN
  // where it has no held-out observation or no signal).
  std::vector<double> pixelRelativeErrors(const std::vector<Basis>& bases, const float* W, const float* N) const;
  // FitOptions::k_small_share: the chosen fit plus one basis for the pixels it explains far worse
  // than the rest of their cluster, when that basis halves their error; nullopt when none is needed.
  std::optional<SampleFit> addSmallMaterial(const SampleFit& chosen);
  // FitOptions::stray_light_auto: fits the sweep's sub-sample from `labels` (nc clusters) without
  // and with the stray model and leaves it on (opt_.stray_light, the lights' stray irradiance) or
  // off accordingly; empty labels: k-means labels for K.
  void chooseStrayLight(std::vector<int> labels, int K);
  // The stray model on or off: opt_.stray_light and the lights' stray irradiance (straySa_ or zero).
  void setStrayLight(bool on);
  // Every m-th pixel of the sample, at most about `maxPixels` (the sample is in tile order, so a
  // stride keeps it spread over the image), all of them CV pixels; the sample itself when small.
  Sample strideSample(size_t maxPixels) const;
  // Parts (FitInput::part_rows): the part of an image row, and whether this process owns it.
  int partOf(int row) const { return in_.part_rows > 0 ? row / in_.part_rows : 0; }
  bool owns(int row) const { return in_.parts_owned.empty() || in_.parts_owned[size_t(partOf(row))] != 0; }
  // Distributed (sharing_): the values of map m (CV_32FC(n)) at the sample pixels, on every process
  // as the process that owns each pixel's part has them (an exact sum: the others add zeros).
  void shareAtSample(cv::Mat& m) const;
  // ... and of the visibility bits at the sample pixels.
  void shareAtSample(LedVisibility& v) const;
  void progress(double f, const std::string& t) const {
    if (progress_) progress_(std::clamp(f, 0.0, 1.0), t);
  }
  void checkCancel() const {
    if (cancel_) cancel_->check();
  }

  const FitInput& in_;
  FitOptions opt_;
  ProgressFn progress_;
  const CancelToken* cancel_;
  int threads_ = 1;
  Problem pb_;
  cv::Size size_;
  cv::Size field_;        // one part's size (the image's without parts)
  bool sharing_ = false;  // distributed: FitInput::reducer with parts owned by other processes
  Sample sample_;
  cv::Mat init_normals_;  // CV_32FC3
  // FitOptions::cast_shadows: the LEDs' visibility over the relief of the current normals.
  LedVisibility vis_, clear_;
  cv::Mat prior_deg_;  // FitOptions::normal_prior_spread
  cv::Mat features_;      // CV_32FC(kFeat) full image
  std::vector<Basis> sweepBases_;  // automatic K: the chosen split fit's bases (else empty)
  bool strayAuto_ = false;         // FitOptions::stray_light_auto applies (stray_light not forced on)
  Eigen::ArrayXf straySa_[3];      // the lights' stray irradiance (zero without the model), for setStrayLight
  // Swaps the sample for `sub` for the scope's life (the automatic K's sub-samples).
  struct SampleSwap {
    Fitter& f;
    Sample full;
    SampleSwap(Fitter& fitter, Sample sub) : f(fitter), full(std::move(fitter.sample_)) { f.sample_ = std::move(sub); }
    ~SampleSwap() { f.sample_ = std::move(full); }
    SampleSwap(const SampleSwap&) = delete;
    SampleSwap& operator=(const SampleSwap&) = delete;
  };
  // Switches the fit's extensions beyond the paper's model off for its lifetime (the K sweep with
  // FitOptions::k_sweep_paper_model) and restores them after.
  struct PaperModelSweep {
    Fitter& f;
    bool on;
    FitOptions keep;
    const LedVisibility* vis;
    const LedVisibility* clear;
    const cv::Mat* priorDeg;
    PaperModelSweep(Fitter& fitter, bool enable)
        : f(fitter), on(enable), keep(fitter.opt_), vis(fitter.pb_.vis), clear(fitter.pb_.clear), priorDeg(fitter.pb_.prior_deg) {
      if (!on) return;
      applyPaperSettings(f.opt_);
      f.opt_.ndf_per_channel = keep.ndf_per_channel;  // the bases' form stays what the fit returns
      f.pb_.vis = nullptr;
      f.pb_.clear = nullptr;
      f.pb_.prior_deg = nullptr;
      f.setStrayLight(false);
    }
    ~PaperModelSweep() {
      if (!on) return;
      f.opt_ = keep;
      f.pb_.vis = vis;
      f.pb_.clear = clear;
      f.pb_.prior_deg = priorDeg;
      f.setStrayLight(keep.stray_light);
    }
    PaperModelSweep(const PaperModelSweep&) = delete;
    PaperModelSweep& operator=(const PaperModelSweep&) = delete;
  };
  FitReport report_;
  double pixelLights_ = 0;
};

void Fitter::shareAtSample(cv::Mat& m) const {
  if (!sharing_) return;
  const size_t P = sample_.blk.px.size(), n = size_t(m.channels());
  std::vector<double> v(P * n, 0.0);
  for (size_t i = 0; i < P; ++i)
    if (owns(sample_.blk.px[i].y)) std::copy_n(m.ptr<float>(sample_.blk.px[i].y, sample_.blk.px[i].x), n, v.begin() + std::ptrdiff_t(i * n));
  in_.reducer->sum(v.data(), v.size());
  for (size_t i = 0; i < P; ++i)
    if (!owns(sample_.blk.px[i].y)) {
      float* f = m.ptr<float>(sample_.blk.px[i].y, sample_.blk.px[i].x);
      for (size_t c = 0; c < n; ++c) f[c] = float(v[i * n + c]);
    }
}

void Fitter::shareAtSample(LedVisibility& vis) const {
  if (!sharing_) return;
  const size_t P = sample_.blk.px.size(), words = size_t(vis.words);
  auto at = [&](size_t i) { return (size_t(sample_.blk.px[i].y) * size_t(vis.size.width) + size_t(sample_.blk.px[i].x)) * words; };
  std::vector<double> v(P * words * 2, 0.0);  // 32 bits per value: exact in a double
  for (size_t i = 0; i < P; ++i)
    if (owns(sample_.blk.px[i].y))
      for (size_t w = 0; w < words; ++w) {
        v[(i * words + w) * 2] = double(vis.bits[at(i) + w] & 0xffffffffu);
        v[(i * words + w) * 2 + 1] = double(vis.bits[at(i) + w] >> 32);
      }
  in_.reducer->sum(v.data(), v.size());
  for (size_t i = 0; i < P; ++i)
    if (!owns(sample_.blk.px[i].y))
      for (size_t w = 0; w < words; ++w)
        vis.bits[at(i) + w] = uint64_t(v[(i * words + w) * 2]) | (uint64_t(v[(i * words + w) * 2 + 1]) << 32);
}

void Fitter::updateVisibility(const cv::Mat& normals) {
  if (!opt_.cast_shadows) return;
  const auto t = Clock::now();
  height::IntegrateOptions io;
  io.pitch_um = in_.rig->camera.pixel_pitch_um;
  const bool horizon = opt_.shadow_ratio_horizon_deg > 0 && opt_.shadow_ratio > 0;
  // The old maps go first: four maps at once were the fit's peak memory (48 bytes per pixel each).
  pb_.vis = nullptr;
  pb_.clear = nullptr;
  vis_ = LedVisibility{};
  clear_ = LedVisibility{};
  if (in_.part_rows <= 0) {
    const cv::Mat relief = height::integrateNormals(normals, io);
    LedVisibilityMaps maps = ledVisibilityMaps(*in_.rig, relief, opt_.cast_shadow_tol_um, horizon ? opt_.shadow_ratio_horizon_deg : 0.0);
    vis_ = std::move(maps.lit);
    if (horizon) clear_ = std::move(maps.clear);
  } else {
    // Parts: each owned part's own relief, its maps stacked (the others' bits from their owners at
    // the sample pixels, zero elsewhere).
    for (LedVisibility* v : {&vis_, &clear_}) {
      v->size = size_;
      v->leds = static_cast<int>(in_.rig->lights.size());
      v->words = (v->leds + 63) / 64;
      v->bits.assign(size_t(size_.area()) * size_t(v->words), 0);
    }
    for (int y0 = 0; y0 < size_.height; y0 += field_.height) {
      if (!owns(y0)) continue;
      const cv::Mat relief = height::integrateNormals(normals.rowRange(y0, y0 + field_.height), io);
      const LedVisibilityMaps maps =
          ledVisibilityMaps(*in_.rig, relief, opt_.cast_shadow_tol_um, horizon ? opt_.shadow_ratio_horizon_deg : 0.0);
      const size_t at = size_t(y0) * size_t(size_.width) * size_t(vis_.words);
      std::copy(maps.lit.bits.begin(), maps.lit.bits.end(), vis_.bits.begin() + std::ptrdiff_t(at));
      if (horizon) std::copy(maps.clear.bits.begin(), maps.clear.bits.end(), clear_.bits.begin() + std::ptrdiff_t(at));
      vis_.swept = std::max(vis_.swept, maps.lit.swept);
    }
    shareAtSample(vis_);
    if (horizon) shareAtSample(clear_);
    else clear_ = LedVisibility{};
  }
  pb_.vis = &vis_;
  if (horizon) pb_.clear = &clear_;
  log::info(kLog, "cast shadows: visibility of " + std::to_string(vis_.leds) + " LEDs over the relief of the current normals (" +
                      std::to_string(vis_.swept) + " swept, the others above every slope; " + std::to_string(secondsSince(t)) + " s)");
}

void Fitter::setupLights() {
  const ObservationSource& src = *in_.source;
  const Rig& rig = *in_.rig;
  const int L = src.lightCount();
  if (L < 3) throw InputError("fit", "lights", "need at least 3 point-light images, found " + std::to_string(L));
  pb_.rig = &rig;
  pb_.opt = &opt_;
  pb_.part_rows = in_.part_rows;
  pb_.folds = opt_.cv_folds;
  pb_.lights.directional = rig.light_model == LightModel::Directional;
  pb_.lights.ref2 = rig.reference_distance_mm * rig.reference_distance_mm;
  pb_.lights.view = rig.camera.view.normalized();
  pb_.view = pb_.lights.view.cast<float>();
  for (int l = 0; l < L; ++l) {
    const int led = src.led(l);
    if (led < 0 || led >= int(rig.lights.size()))
      throw InputError(src.condition(l), "led", "LED index " + std::to_string(led) + " is not in the rig");
    const Light& li = rig.lights[led];
    pb_.led.push_back(led);
    pb_.lights.pos_or_dir.push_back(pb_.lights.directional ? li.direction.normalized() : li.position_mm);
    pb_.lights.intensity.push_back(li.intensity_rgb.cast<float>());
    if (opt_.stray_light || opt_.stray_light_auto)
      pb_.lights.stray.push_back(
          strayIrradiance(rig, led, field_, opt_.stray_zenith, opt_.stray_grazing).cast<float>());
  }
  pb_.lights.prepare();
  for (int c = 0; c < 3; ++c) straySa_[c] = pb_.lights.Sa[c];  // for setStrayLight
  // Held-out lights: a fixed set (resume) or a random fraction; folds over the rest.
  pb_.role.assign(L, 0);
  std::mt19937_64 rng(opt_.seed);
  std::vector<int> perm(L);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<char> held(L, 0);
  if (!in_.heldout_conditions.empty()) {
    for (int l = 0; l < L; ++l)
      if (std::find(in_.heldout_conditions.begin(), in_.heldout_conditions.end(), src.condition(l)) !=
          in_.heldout_conditions.end())
        held[l] = 1;
  } else {
    const int nh = static_cast<int>(std::floor(opt_.heldout_fraction * L + 0.5));
    for (int j = 0; j < nh; ++j) held[perm[j]] = 1;
  }
  int f = 0;
  for (int j = 0; j < L; ++j) {
    const int l = perm[j];
    if (held[l]) {
      pb_.role[l] = -1;
      report_.heldout_conditions.push_back(src.condition(l));
    } else {
      pb_.role[l] = f++ % opt_.cv_folds;
    }
  }
  std::sort(report_.heldout_conditions.begin(), report_.heldout_conditions.end());
  pb_.train = ArrayXf::Zero(L);
  pb_.held = ArrayXf::Zero(L);
  pb_.foldMask.assign(opt_.cv_folds, ArrayXf::Zero(L));
  for (int l = 0; l < L; ++l) {
    if (pb_.role[l] < 0) {
      pb_.held[l] = 1;
    } else {
      pb_.train[l] = 1;
      pb_.foldMask[pb_.role[l]][l] = 1;
    }
  }
  if (!in_.saturation_per_light.empty()) {
    const int parts = size_.height / field_.height;
    if (int(in_.saturation_per_light.size()) != L && (parts == 1 || int(in_.saturation_per_light.size()) != L * parts))
      throw InputError("fit", "saturation_per_light", "needs one level per light (or per part and light)");
    for (double v : in_.saturation_per_light) pb_.saturation.push_back(float(std::max(0.0, v)));
  }
  if (f < std::max(6, opt_.cv_folds))
    throw InputError("fit", "lights", "only " + std::to_string(f) + " training lights: need at least " +
                                          std::to_string(std::max(6, opt_.cv_folds)));
}

void Fitter::checkLightSpread() {
  const Eigen::Vector3d centre = in_.rig->pixelPosition_mm((field_.width - 1) / 2.0, (field_.height - 1) / 2.0, 0);
  PixelGeometry g;
  detail::computeGeometry(pb_.lights, centre, g);
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  std::vector<double> az;
  int n = 0;
  double maxAngle = 0;
  std::vector<Eigen::Vector3d> dirs;
  for (int l = 0; l < g.L; ++l) {
    if (pb_.role[l] < 0) continue;
    const Eigen::Vector3d i(g.ix[l], g.iy[l], g.iz[l]);
    dirs.push_back(i);
    M += i * i.transpose();
    ++n;
    const double el = std::asin(std::clamp(i.z(), -1.0, 1.0));
    if (el < 80.0 * kPi / 180) az.push_back(std::atan2(i.y(), i.x()));
  }
  for (size_t a = 0; a < dirs.size(); ++a)
    for (size_t b = a + 1; b < dirs.size(); b += std::max<size_t>(1, dirs.size() / 64))
      maxAngle = std::max(maxAngle, std::acos(std::clamp(dirs[a].dot(dirs[b]), -1.0, 1.0)));
  const double spread = maxAngle * 180 / kPi;
  const double minEig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M / std::max(1, n)).eigenvalues()(0);
  if (spread < opt_.min_light_spread_deg || minEig < 1e-4)
    throw InputError("fit", "lights",
                     "the light directions span only " + std::to_string(int(std::lround(spread))) +
                         " degrees (smallest eigenvalue of the direction scatter " + std::to_string(minEig) +
                         "): normals cannot be determined; need lights from several directions");
  std::sort(az.begin(), az.end());
  double gap = az.empty() ? 360.0 : 0.0;
  for (size_t j = 0; j < az.size(); ++j) {
    const double next = j + 1 < az.size() ? az[j + 1] : az[0] + 2 * kPi;
    gap = std::max(gap, (next - az[j]) * 180 / kPi);
  }
  if (gap > 180.0)
    throw InputError("fit", "lights",
                     "all lights lie on one side of the sample (an azimuth gap of " +
                         std::to_string(int(std::lround(gap))) +
                         " degrees): normals tilted away from the lights are ill-conditioned; capture lights "
                         "from all around");
}

// Tiles are bands of whole rows holding about tile_px^2 pixels, a multiple of 16 rows: the session's
// HDR images are scanline OpenEXR files whose ZIP blocks hold 16 rows, and a region read decodes
// every block it touches over the whole width, so square tiles decoded each block width / tile_px
// times per pass (19 times at 2424 px); bands decode it once.
std::vector<cv::Rect> Fitter::tiles() const {
  std::vector<cv::Rect> out;
  const long long want = (static_cast<long long>(opt_.tile_px) * opt_.tile_px + size_.width - 1) / size_.width;
  const int rows = static_cast<int>(std::max<long long>(16, (want + 15) / 16 * 16));
  // with parts: the bands of each part in turn (a band never spans two parts)
  for (int y0 = 0; y0 < size_.height; y0 += field_.height)
    for (int y = y0; y < y0 + field_.height; y += rows)
      out.emplace_back(0, y, size_.width, std::min(rows, y0 + field_.height - y));
  return out;
}

// Pass 0: initial normals (given or photometric stereo), appearance features of every pixel, and
// the in-memory sample of pixels. Also reports non-finite observations (the first one by name).
void Fitter::pass0() {
  const int L = in_.source->lightCount();
  const long long total = (long long)size_.width * size_.height;
  const double p = std::min(1.0, double(opt_.basis_sample_pixels) / double(total));
  const double pcv = std::min(1.0, double(opt_.cv_sample_pixels) / double(total));
  std::mt19937_64 rng(opt_.seed ^ 0x9e3779b97f4a7c15ull);
  std::uniform_real_distribution<double> U(0, 1);
  // Choose the sample up front (deterministic in the seed).
  cv::Mat pick(size_, CV_8U, cv::Scalar(0));
  for (int r = 0; r < size_.height; ++r)
    for (int c = 0; c < size_.width; ++c) {
      const double u = U(rng);
      if (u < p) pick.at<uchar>(r, c) = u < pcv * (p > 0 ? 1.0 : 0.0) ? 2 : 1;
    }
  features_ = cv::Mat(size_, CV_32FC(kFeat), cv::Scalar::all(0));
  const bool haveInit = !in_.initial_normals.empty();
  if (haveInit) {
    if (in_.initial_normals.size() != size_ || in_.initial_normals.type() != CV_32FC3)
      throw InputError(in_.initial_normals_name, {}, "initial normals must be an RGB float map of the image size");
    init_normals_ = in_.initial_normals.clone();
    if (!in_.alternative_normals.empty()) {
      if (in_.alternative_normals.size() != size_ || in_.alternative_normals.type() != CV_32FC3)
        throw InputError(in_.alternative_normals_name, {}, "the second normal map must be an RGB float map of the image size");
      report_.normals_fused = fuseNormals(init_normals_, in_.alternative_normals, in_.alternative_residual,
                                          opt_.ps_residual_full, opt_.ps_residual_none, opt_.ps_share_max);
    }
  } else {
    init_normals_ = cv::Mat(size_, CV_32FC3, cv::Scalar(0, 0, 1));
  }
  sample_.blk.L = L;
  const auto tl = tiles();
  Block blk;
  std::mutex m;
  bool reportedNan = false;
  for (size_t ti = 0; ti < tl.size(); ++ti) {
    checkCancel();
    const cv::Rect roi = tl[ti];
    if (!owns(roi.y)) {
      // another process's part: its sample pixels' observations are shared after the loop
      for (int r = roi.y; r < roi.y + roi.height; ++r)
        for (int c = roi.x; c < roi.x + roi.width; ++c)
          if (const uchar s = pick.at<uchar>(r, c)) {
            sample_.blk.px.emplace_back(c, r);
            sample_.blk.obs.resize(sample_.blk.obs.size() + size_t(L) * 3, 0.0f);
            sample_.cv.push_back(s == 2);
          }
      continue;
    }
    loadBlockRoi(*in_.source, roi, threads_, blk, cancel_);
    std::vector<ThreadScratch> ts(threads_);
    std::vector<long long> nonfinite(threads_, 0);
    parallelFor(static_cast<int>(blk.px.size()), threads_, [&](int b, int e, int t) {
      for (int i = b; i < e; ++i) {
        const cv::Point px = blk.px[i];
        const float* obs = blk.pixelObs(i);
        detail::computeGeometry(pb_.lights, pixelPos(pb_, px), ts[t].geom);
        for (int o = 0; o < L * 3; ++o)
          if (!std::isfinite(obs[o])) {
            const int lo = o % L;
            nonfinite[t]++;
            std::lock_guard lock(m);
            if (!reportedNan) {
              reportedNan = true;
              report_.warnings.push_back("non-finite value (NaN/Inf) in " + in_.source->condition(lo) +
                                         " at pixel (" + std::to_string(px.x) + ", " + std::to_string(px.y) +
                                         "): such observations are excluded");
              log::warning(kLog, report_.warnings.back());
            }
          }
        cv::Vec3f& nn = init_normals_.at<cv::Vec3f>(px.y, px.x);
        Eigen::Vector3f n(nn[0], nn[1], nn[2]);
        if (!haveInit || !n.allFinite() || n.norm() < 0.5f) n = psNormal(pb_, ts[t].geom, obs);
        n.normalize();
        nn = cv::Vec3f(n.x(), n.y(), n.z());
        pixelFeatures(pb_, ts[t].geom, n, obs, features_.ptr<float>(px.y, px.x));
      }
    });
    for (long long v : nonfinite) report_.excluded_nonfinite += v;
    for (size_t i = 0; i < blk.px.size(); ++i) {
      const cv::Point px = blk.px[i];
      const uchar s = pick.at<uchar>(px.y, px.x);
      if (!s) continue;
      sample_.blk.px.push_back(px);
      sample_.blk.obs.insert(sample_.blk.obs.end(), blk.pixelObs(i), blk.pixelObs(i) + size_t(L) * 3);
      sample_.cv.push_back(s == 2);
    }
    pixelLights_ += double(blk.px.size()) * L;
    progress(0.1 * double(ti + 1) / tl.size(), "reading and initialising: tile " + std::to_string(ti + 1) + " of " +
                                                  std::to_string(tl.size()));
  }
  if (sharing_) {
    // Distributed: the other processes' sample pixels (observations, appearance features, start
    // normals) and the count of non-finite observations, from the processes that read them.
    const size_t L3 = size_t(L) * 3;
    std::vector<double> v(sample_.blk.obs.size() + 1, 0.0);
    for (size_t i = 0; i < sample_.blk.px.size(); ++i)
      if (owns(sample_.blk.px[i].y))
        std::copy(sample_.blk.pixelObs(i), sample_.blk.pixelObs(i) + L3, v.begin() + std::ptrdiff_t(i * L3));
    v.back() = double(report_.excluded_nonfinite);
    in_.reducer->sum(v.data(), v.size());
    for (size_t i = 0; i < sample_.blk.px.size(); ++i)
      if (!owns(sample_.blk.px[i].y))
        for (size_t j = 0; j < L3; ++j) sample_.blk.obs[i * L3 + j] = float(v[i * L3 + j]);
    report_.excluded_nonfinite = std::llround(v.back());
    shareAtSample(features_);
    shareAtSample(init_normals_);
  }
  // Whole images without one finite value are an error naming the condition.
  if (report_.excluded_nonfinite > 0) {
    const size_t P = sample_.blk.px.size();
    for (int l = 0; l < L && P > 0; ++l) {
      size_t bad = 0;
      for (size_t i = 0; i < P; ++i)
        if (!std::isfinite(sample_.blk.pixelObs(i)[l])) ++bad;
      if (bad == P)
        throw InputError(in_.source->condition(l), {}, "the image holds no finite values (NaN/Inf everywhere)");
    }
  }
  if (sample_.blk.px.empty()) throw InputError("fit", {}, "no pixels to fit");
  bool anyCv = false;
  for (char c : sample_.cv) anyCv |= c != 0;
  if (!anyCv) std::fill(sample_.cv.begin(), sample_.cv.end(), 1);
  sample_.n.resize(sample_.blk.px.size() * 3);
  for (size_t i = 0; i < sample_.blk.px.size(); ++i) {
    const cv::Vec3f v = init_normals_.at<cv::Vec3f>(sample_.blk.px[i].y, sample_.blk.px[i].x);
    for (int c = 0; c < 3; ++c) sample_.n[i * 3 + c] = v[c];
  }
}

// The sample pixels' appearance features, each standardised over the sample (one row per pixel).
Fitter::FeatureScale Fitter::featureScale() const {
  const int P = static_cast<int>(sample_.blk.px.size());
  FeatureScale fs;
  fs.mu.assign(kFeat, 0.0);
  fs.sd.assign(kFeat, 0.0);
  for (int i = 0; i < P; ++i) {
    const float* f = features_.ptr<float>(sample_.blk.px[i].y, sample_.blk.px[i].x);
    for (int k = 0; k < kFeat; ++k) fs.mu[k] += f[k];
  }
  for (auto& v : fs.mu) v /= std::max(1, P);
  for (int i = 0; i < P; ++i) {
    const float* f = features_.ptr<float>(sample_.blk.px[i].y, sample_.blk.px[i].x);
    for (int k = 0; k < kFeat; ++k) fs.sd[k] += (f[k] - fs.mu[k]) * (f[k] - fs.mu[k]);
  }
  for (auto& v : fs.sd) v = std::max(1e-3, std::sqrt(v / std::max(1, P)));
  return fs;
}

cv::Mat Fitter::sampleFeatures() const {
  const int P = static_cast<int>(sample_.blk.px.size());
  const FeatureScale fs = featureScale();
  cv::Mat F(P, kFeat, CV_32F);
  for (int i = 0; i < P; ++i) {
    const float* f = features_.ptr<float>(sample_.blk.px[i].y, sample_.blk.px[i].x);
    for (int k = 0; k < kFeat; ++k) F.at<float>(i, k) = static_cast<float>((f[k] - fs.mu[k]) / fs.sd[k]);
  }
  return F;
}

cv::Mat Fitter::sampleFeatureRows(const std::vector<int>& rows) const {
  const cv::Mat F = sampleFeatures();
  cv::Mat out(static_cast<int>(rows.size()), kFeat, CV_32F);
  for (size_t j = 0; j < rows.size(); ++j) F.row(rows[j]).copyTo(out.row(static_cast<int>(j)));
  return out;
}

std::vector<int> Fitter::kmeansLabels(const cv::Mat& F, int K, cv::Mat& centres) const {
  cv::Mat lab;
  cv::setRNGSeed(static_cast<int>(opt_.seed & 0x7fffffff));
  cv::kmeans(F, K, lab, cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4), 4,
             cv::KMEANS_PP_CENTERS, centres);
  return std::vector<int>(lab.begin<int>(), lab.end<int>());
}

// k-means (cv::kmeans) on standardised features of the sample; clusters with under 0.5 % of the
// pixels or centres closer than 0.35 standard deviations are merged away: K shrinks.
std::vector<int> Fitter::cluster(int K, int& nClusters, cv::Mat& centres) {
  const int P = static_cast<int>(sample_.blk.px.size());
  const cv::Mat F = sampleFeatures();
  std::vector<int> labels(P, 0);
  nClusters = 1;
  if (K <= 1 || P < 2 * K) {
    centres = cv::Mat::zeros(1, kFeat, CV_32F);
    return labels;
  }
  labels = kmeansLabels(F, K, centres);
  // merge tiny / duplicate clusters
  std::vector<int> count(K, 0);
  for (int l : labels) count[l]++;
  std::vector<int> remap(K);
  std::iota(remap.begin(), remap.end(), 0);
  for (int a = 0; a < K; ++a) {
    if (count[a] < std::max(4, P / 200)) {
      // to the nearest other cluster
      double best = 1e300;
      int bi = a;
      for (int b = 0; b < K; ++b)
        if (b != a && count[b] >= std::max(4, P / 200)) {
          const double d = cv::norm(centres.row(a), centres.row(b));
          if (d < best) best = d, bi = b;
        }
      remap[a] = bi;
      continue;
    }
    for (int b = 0; b < a; ++b)
      if (remap[b] == b && count[b] >= std::max(4, P / 200) && cv::norm(centres.row(a), centres.row(b)) < 0.35) {
        remap[a] = b;
        break;
      }
  }
  for (int a = 0; a < K; ++a) {
    int r = remap[a];
    while (remap[r] != r) r = remap[r];
    remap[a] = r;
  }
  std::vector<int> dense(K, -1);
  nClusters = 0;
  for (int a = 0; a < K; ++a)
    if (remap[a] == a) dense[a] = nClusters++;
  for (int& l : labels) l = dense[remap[l]];
  cv::Mat c2(nClusters, kFeat, CV_32F);
  for (int a = 0; a < K; ++a)
    if (remap[a] == a) centres.row(a).copyTo(c2.row(dense[a]));
  centres = c2;
  return labels;
}

std::vector<Basis> Fitter::initBasesFromLabels(int K, const std::vector<int>& labels, int) {
  const size_t P = sample_.blk.px.size();
  sample_.w.assign(P * K, 0.0f);
  for (size_t i = 0; i < P; ++i) sample_.w[i * K + labels[i]] = 1.0f;
  std::vector<Basis> start(K);
  for (int k = 0; k < K; ++k) {
    start[k] = makeBeckmannBasis(Eigen::Vector3d::Constant(0.5), 0.0, 0.3, Eigen::Vector3d::Ones(), false);
    if (opt_.ndf_per_channel) makePerChannel(start[k]);
    start[k].name = "basis " + std::to_string(k);
  }
  // First basis solve with the V-groove G (shadowing_from_ndf == false); no shadow test yet
  // (the starting bases predict nothing).
  const double keepRatio = opt_.shadow_ratio;
  opt_.shadow_ratio = 0;
  std::vector<Basis> b = sampleBasisUpdate(start, sample_.w.data(), sample_.n.data());
  opt_.shadow_ratio = keepRatio;
  return b;
}

std::vector<Basis> Fitter::sampleBasisUpdate(const std::vector<Basis>& bases, const float* W, const float* N) const {
  const int K = static_cast<int>(bases.size());
  const int P = static_cast<int>(sample_.blk.px.size());
  std::vector<BasisGram> grams(threads_);
  for (auto& g : grams) g.init(K);
  std::vector<ThreadScratch> ts(threads_);
  parallelFor(
      P, threads_,
      [&](int b, int e, int t) {
        for (int i = b; i < e; ++i)
          accumulatePixel(bases, pb_, sample_.blk.px[i], sample_.blk.pixelObs(i), W + size_t(i) * K,
                          N + size_t(i) * 3, ts[t], grams[t]);
      },
      0, true);
  for (int t = 1; t < threads_; ++t) grams[0].add(grams[t]);
  grams[0].symmetrise();
  return solveBases(grams[0], bases, opt_.stray_light, opt_.fresnel_theta_d);
}

Fitter::CvError Fitter::sampleCv(const std::vector<Basis>& bases, const float* W, const float* N) const {
  const int K = static_cast<int>(bases.size());
  const LutSet luts(bases);
  const int P = static_cast<int>(sample_.blk.px.size());
  std::vector<ThreadScratch> ts(threads_);
  std::vector<double> sse(threads_, 0), sae(threads_, 0);
  std::vector<long long> cnt(threads_, 0);
  parallelFor(
      P, threads_,
      [&](int b, int e, int t) {
        for (int i = b; i < e; ++i)
          if (sample_.cv[i])
            cvPixel(luts, pb_, sample_.blk.px[i], sample_.blk.pixelObs(i), W + size_t(i) * K, N + size_t(i) * 3,
                    ts[t], sse[t], sae[t], cnt[t]);
      },
      0, true);
  double s = 0, a = 0;
  long long n = 0;
  for (int t = 0; t < threads_; ++t) {
    s += sse[t];
    a += sae[t];
    n += cnt[t];
  }
  if (n == 0) return {};
  return {std::sqrt(s / n), a / n};
}

void Fitter::sampleUpdate(const std::vector<Basis>& bases, std::vector<float>& W, std::vector<float>& N, bool normals,
                          bool shadow) const {
  const LutSet luts(bases);
  const int K = static_cast<int>(bases.size());
  const int P = static_cast<int>(sample_.blk.px.size());
  std::vector<ThreadScratch> ts(threads_);
  std::vector<PassStats> st(threads_);
  PixelUpdate mode;
  mode.update_normals = normals && opt_.refine_normals;
  mode.shadow_test = shadow;
  parallelFor(P, threads_, [&](int b, int e, int t) {
    for (int i = b; i < e; ++i)
      updatePixel(luts, pb_, sample_.blk.px[i], sample_.blk.pixelObs(i), W.data() + size_t(i) * K,
                  N.data() + size_t(i) * 3, mode, ts[t], st[t]);
  });
}

// Resolves the scale ambiguity weight x basis: each basis is scaled so that the median weight of
// the sample pixels it dominates is 1; bases nobody uses are dropped (K shrinks, with a warning).
void Fitter::normaliseScale(std::vector<Basis>& bases, std::vector<float>& Ws, cv::Mat* Wfull,
                            std::vector<std::string>& warn) {
  const int K = static_cast<int>(bases.size());
  const size_t P = sample_.blk.px.size();
  std::vector<double> scale(K, 1.0);
  for (int k = 0; k < K; ++k) {
    std::vector<float> v;
    for (size_t i = 0; i < P; ++i) {
      float sum = 0;
      for (int j = 0; j < K; ++j) sum += Ws[i * K + j];
      if (sum > 0 && Ws[i * K + k] >= 0.6f * sum) v.push_back(Ws[i * K + k]);
    }
    if (v.size() >= 3) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      if (v[v.size() / 2] > 0) scale[k] = v[v.size() / 2];
    }
  }
  for (int k = 0; k < K; ++k) {
    bases[k].diffuse_rgb *= scale[k];
    bases[k].ambient_rgb *= scale[k];
    bases[k].specular *= scale[k];
    for (size_t i = 0; i < P; ++i) Ws[i * K + k] /= float(scale[k]);
  }
  if (Wfull) {
    std::vector<cv::Mat> planes;
    cv::split(*Wfull, planes);
    for (int k = 0; k < K; ++k) planes[k] /= scale[k];
    cv::merge(planes, *Wfull);
    // The sample's weights are the full map's at its pixels, to the bit: the two divisions round
    // differently, and a resumed fit reads the sample's weights back from the saved map.
    for (size_t i = 0; i < P; ++i) {
      const float* w = Wfull->ptr<float>(sample_.blk.px[i].y, sample_.blk.px[i].x);
      for (int k = 0; k < K; ++k) Ws[i * K + k] = w[k];
    }
  }
  (void)warn;
}

// A fit on the sample only (for the automatic K): from the given labels, iterated until its CV error
// (MAE or RMSE, FitOptions::k_auto_mae) settles; the state of the best CV.
Fitter::SampleFit Fitter::fitSampleFrom(const std::vector<int>& labels, int nc, int maxIterations) {
  SampleFit r;
  r.nc = nc;
  std::vector<Basis> bases = initBasesFromLabels(nc, labels, nc);
  std::vector<float> W = sample_.w, N = sample_.n;
  // Sample-only iterations are cheap: run until the CV error stops improving by 0.5 %.
  for (int it = 0; it < maxIterations; ++it) {
    checkCancel();
    sampleUpdate(bases, W, N, true, true);
    const CvError ce = sampleCv(bases, W.data(), N.data());
    const double cv = opt_.k_auto_mae ? ce.mae : ce.rmse;
    if (cv >= r.cv) break;
    const bool settled = cv > r.cv * 0.995;
    r.cv = cv;
    r.bases = bases;
    r.W = W;
    r.N = N;
    r.labels.assign(sample_.blk.px.size(), 0);
    for (size_t i = 0; i < r.labels.size(); ++i)
      r.labels[i] = int(std::max_element(W.begin() + i * nc, W.begin() + (i + 1) * nc) - (W.begin() + i * nc));
    if (settled) break;
    bases = sampleBasisUpdate(bases, W.data(), N.data());
  }
  return r;
}

std::vector<double> Fitter::pixelRelativeErrors(const std::vector<Basis>& bases, const float* W, const float* N) const {
  const int K = static_cast<int>(bases.size());
  const int P = static_cast<int>(sample_.blk.px.size());
  const LutSet luts(bases);
  std::vector<double> rel(P, std::numeric_limits<double>::quiet_NaN());
  std::vector<ThreadScratch> ts(threads_);
  const size_t L3 = size_t(sample_.blk.L) * 3;
  parallelFor(P, threads_, [&](int b, int e, int t) {
    for (int i = b; i < e; ++i) {
      double sse = 0, sae = 0;
      long long cnt = 0;
      cvPixel(luts, pb_, sample_.blk.px[i], sample_.blk.pixelObs(i), W + size_t(i) * K, N + size_t(i) * 3, ts[t], sse,
              sae, cnt);
      const float* o = sample_.blk.pixelObs(i);
      double m = 0;
      for (size_t j = 0; j < L3; ++j)
        if (std::isfinite(o[j])) m += std::abs(o[j]);
      m /= double(L3);
      if (cnt > 0 && m > 0) rel[i] = sae / cnt / m;
    }
  });
  return rel;
}

Sample Fitter::strideSample(size_t maxPixels) const {
  const Sample& full = sample_;
  const size_t P = full.blk.px.size();
  const size_t m = std::max<size_t>(1, P / std::max<size_t>(1, maxPixels));
  if (m == 1) return full;  // small enough: the sample itself, with its CV pixels
  Sample sub;
  sub.blk.L = full.blk.L;
  const size_t L3 = size_t(full.blk.L) * 3;
  for (size_t i = 0; i < P; i += m) {
    sub.blk.px.push_back(full.blk.px[i]);
    sub.blk.obs.insert(sub.blk.obs.end(), full.blk.obs.begin() + i * L3, full.blk.obs.begin() + (i + 1) * L3);
    sub.n.insert(sub.n.end(), full.n.begin() + i * 3, full.n.begin() + i * 3 + 3);
    sub.cv.push_back(1);
  }
  return sub;
}

// Labels for K = previous K + 1: the previous fit's clusters (largest weight), with the one whose
// pixels the model explains worst (sum of the pixels' CV mean absolute error relative to their mean
// observation) split in two by k-means on the appearance features. Empty when nothing can be split.
std::vector<int> Fitter::splitWorstCluster(const SampleFit& prev) const {
  const int K = prev.nc;
  const int P = static_cast<int>(sample_.blk.px.size());
  if (prev.labels.size() != size_t(P) || prev.bases.empty()) return {};
  // weights of the previous fit, re-solved (the CV pass below needs them)
  std::vector<float> W(size_t(P) * K, 0.0f), N = sample_.n;
  for (int i = 0; i < P; ++i) W[size_t(i) * K + prev.labels[i]] = 1.0f;
  sampleUpdate(prev.bases, W, N, false, true);
  const std::vector<double> rel = pixelRelativeErrors(prev.bases, W.data(), N.data());
  std::vector<double> score(K, 0.0);
  std::vector<int> count(K, 0);
  for (int i = 0; i < P; ++i)
    if (std::isfinite(rel[i])) score[prev.labels[i]] += rel[i];
  for (int l : prev.labels) count[l]++;
  const int minCount = std::max(8, P / 100);
  int worst = -1;
  for (int k = 0; k < K; ++k)
    if (count[k] >= 2 * minCount && (worst < 0 || score[k] > score[worst])) worst = k;
  if (worst < 0) return {};
  // k-means (2) on the worst cluster's standardised features
  std::vector<int> rows;
  for (int i = 0; i < P; ++i)
    if (prev.labels[i] == worst) rows.push_back(i);
  cv::Mat centres;
  const std::vector<int> half = kmeansLabels(sampleFeatureRows(rows), 2, centres);
  std::vector<int> labels = prev.labels;
  int moved = 0;
  for (size_t j = 0; j < rows.size(); ++j)
    if (half[j] == 1) labels[rows[j]] = K, ++moved;
  if (moved < minCount || int(rows.size()) - moved < minCount) return {};
  return labels;
}

Fitter::SampleFit Fitter::fitOnSample(int K, const SampleFit* previous) {
  // The sweep over K uses a stride of the sample.
  const SampleSwap scope(*this, strideSample(kSweepPixels));
  int nc = 0;
  cv::Mat centres;
  const std::vector<int> labels = cluster(K, nc, centres);
  SampleFit best = fitSampleFrom(labels, nc);
  // (From K = 1 the split is k-means (2) over all pixels: the first start already.)
  if (previous && previous->nc == K - 1 && K > 2) {
    const std::vector<int> split = splitWorstCluster(*previous);
    if (!split.empty()) {
      SampleFit s = fitSampleFrom(split, K);
      s.split = true;
      if (s.cv < best.cv) best = std::move(s);
    }
  }
  return best;
}

// The small-material check (FitOptions::k_small_share), on the K sweep's sub-sample: each pixel's
// relative CV error under the chosen fit is compared with its cluster's (largest weight) median.
// The pixels above k_small_factor times it, split by appearance into up to three groups, are each
// tried as a cluster of their own; the K + 1 fit from those labels is kept when it lowers the
// group's mean error by k_small_gain without raising the global CV error (the best such group).
std::optional<Fitter::SampleFit> Fitter::addSmallMaterial(const SampleFit& chosen) {
  const int K = chosen.nc;
  const int P = static_cast<int>(sample_.blk.px.size());
  if (K < 1 || K >= opt_.k_max || chosen.bases.empty() || chosen.labels.size() != size_t(P)) return std::nullopt;
  const std::vector<int>& labels = chosen.labels;
  const std::vector<double> rel = pixelRelativeErrors(chosen.bases, chosen.W.data(), chosen.N.data());
  std::vector<std::vector<double>> byLabel(K);
  for (int i = 0; i < P; ++i)
    if (std::isfinite(rel[i])) byLabel[labels[i]].push_back(rel[i]);
  std::vector<double> median(K, std::numeric_limits<double>::infinity());
  for (int k = 0; k < K; ++k)
    if (!byLabel[k].empty()) {
      auto mid = byLabel[k].begin() + byLabel[k].size() / 2;
      std::nth_element(byLabel[k].begin(), mid, byLabel[k].end());
      median[k] = *mid;
    }
  std::vector<int> outliers;
  for (int i = 0; i < P; ++i)
    if (std::isfinite(rel[i]) && rel[i] > opt_.k_small_factor * median[labels[i]]) outliers.push_back(i);
  const int minCount = std::max(8, int(std::ceil(opt_.k_small_share * P)));
  if (int(outliers.size()) < minCount || P - int(outliers.size()) < 2 * minCount) return std::nullopt;
  // The outliers are of several kinds (a small material, but also shadow edges or highlights of
  // the large ones): k-means on their appearance features, each part a candidate of its own.
  const int G = std::clamp(int(outliers.size()) / minCount, 1, 3);
  std::vector<std::vector<int>> groups(G);
  if (G == 1) {
    groups[0] = outliers;
  } else {
    cv::Mat centres;
    const std::vector<int> part = kmeansLabels(sampleFeatureRows(outliers), G, centres);
    for (size_t j = 0; j < outliers.size(); ++j) groups[part[j]].push_back(outliers[j]);
  }
  std::optional<SampleFit> best;
  double bestGain = 0;
  for (const std::vector<int>& group : groups) {
    if (int(group.size()) < minCount) continue;
    checkCancel();
    std::vector<int> split = labels;
    for (int i : group) split[i] = K;
    SampleFit cand = fitSampleFrom(split, K + 1, kSmallIterations);
    if (cand.bases.empty()) continue;
    const std::vector<double> relCand = pixelRelativeErrors(cand.bases, cand.W.data(), cand.N.data());
    double before = 0, after = 0;
    int n = 0;
    for (int i : group)
      if (std::isfinite(rel[i]) && std::isfinite(relCand[i])) before += rel[i], after += relCand[i], ++n;
    if (n == 0 || before <= 0) continue;
    FitReport::SmallMaterial rec;
    rec.K = K + 1;
    rec.share = double(group.size()) / P;
    rec.error_before = before / n;
    rec.error_after = after / n;
    rec.cv_before = chosen.cv;
    rec.cv_after = cand.cv;
    const double gain = 1 - rec.error_after / rec.error_before;
    rec.accepted = cand.cv <= chosen.cv && gain >= opt_.k_small_gain;
    log::info(kLog, "small-material check at K = " + std::to_string(K + 1) + ": " + std::to_string(group.size()) +
                        " of " + std::to_string(P) + " pixels, their relative CV error " + std::to_string(rec.error_before) +
                        " -> " + std::to_string(rec.error_after) + ", CV " + std::to_string(chosen.cv) + " -> " +
                        std::to_string(cand.cv) + (rec.accepted ? ": a candidate" : ": kept out"));
    report_.k_small.push_back(rec);
    if (rec.accepted && gain > bestGain) {
      bestGain = gain;
      cand.split = true;
      best = std::move(cand);
    }
  }
  return best;
}

void Fitter::setStrayLight(bool on) {
  opt_.stray_light = on;
  for (int c = 0; c < 3; ++c) {
    if (on)
      pb_.lights.Sa[c] = straySa_[c];
    else
      pb_.lights.Sa[c].setZero();
  }
}

void Fitter::chooseStrayLight(std::vector<int> labels, int K) {
  const auto t = Clock::now();
  const SampleSwap sub(*this, strideSample(kSweepPixels));
  int nc = K;
  if (labels.size() != sample_.blk.px.size()) {
    cv::Mat centres;
    labels = cluster(K, nc, centres);
  }
  setStrayLight(false);
  const SampleFit without = fitSampleFrom(labels, nc, kStrayIterations);
  setStrayLight(true);
  const SampleFit with = fitSampleFrom(labels, nc, kStrayIterations);
  FitReport::StrayChoice& c = report_.stray_choice;
  c.decided = true;
  c.cv_without = without.cv;
  c.cv_with = with.cv;
  c.used = with.cv < without.cv * (1 - opt_.stray_auto_margin);
  setStrayLight(c.used);
  log::info(kLog, std::string("stray light: CV ") + std::to_string(without.cv) + " without the model, " +
                      std::to_string(with.cv) + " with it: " + (c.used ? "modelled" : "not modelled") + " (" +
                      std::to_string(secondsSince(t)) + " s)");
}

FitResult Fitter::run(const IterationCallback& onIteration) {
  const auto t0 = Clock::now();
  opt_.validate();
  if (!in_.source || !in_.rig) throw InputError("fit", {}, "no observations or rig");
  if (!in_.resumed_iterations.empty() && !in_.resume_state) throw InputError("fit", {}, "resumed iterations without a resume state");
  for (const IterationReport& r : in_.resumed_iterations)
    if (!r.kept)
      throw InputError("fit", "resumed_iterations", "iteration " + std::to_string(r.iteration) +
                                                        " was discarded (its CV error rose): nothing to resume");
  size_ = in_.source->size();
  if (size_.width <= 0 || size_.height <= 0) throw InputError("fit", {}, "empty images");
  field_ = size_;
  if (in_.part_rows > 0) {
    if (size_.height % in_.part_rows != 0)
      throw InputError("fit", "part_rows", "the stacked image's " + std::to_string(size_.height) +
                                               " rows are not a whole number of parts of " + std::to_string(in_.part_rows));
    if (in_.resume_state) throw InputError("fit", "resume", "a fit over several parts does not resume");
    field_.height = in_.part_rows;
  }
  if (!in_.parts_owned.empty()) {
    if (int(in_.parts_owned.size()) != size_.height / field_.height)
      throw InputError("fit", "parts_owned", "needs one entry per part (" + std::to_string(size_.height / field_.height) + ")");
    sharing_ = std::find(in_.parts_owned.begin(), in_.parts_owned.end(), 0) != in_.parts_owned.end();
    if (sharing_ && !in_.reducer) throw InputError("fit", "parts_owned", "parts left to other processes need a reducer");
  }
  setupLights();
  checkLightSpread();
  strayAuto_ = opt_.stray_light_auto && !opt_.stray_light;
  if (strayAuto_) {
    // Off until decided (chooseStrayLight); a resumed fit keeps its decision: its bases answer
    // stray light (ambient_rgb) only if it was modelled.
    bool resumedWith = false;
    if (in_.resume_state) {
      for (const Basis& b : in_.resume_state->bases) resumedWith = resumedWith || b.ambient_rgb.sum() > 0;
      report_.stray_choice.decided = report_.stray_choice.resumed = true;
      report_.stray_choice.used = resumedWith;
    }
    setStrayLight(resumedWith);
  }
  report_.K_requested = opt_.K;
  report_.normals_init = in_.initial_normals.empty() ? "photometric stereo (Lambertian, mid-range lights)"
                       : in_.alternative_normals.empty()
                           ? in_.initial_normals_name
                           : "mean of " + in_.initial_normals_name + " and " + in_.alternative_normals_name;
  pass0();
  // Cast shadows by geometry: from the relief of the start (or of the resumed state's) normals.
  updateVisibility(in_.resume_state ? in_.resume_state->normals : init_normals_);
  // The prior applies to given (measured) initial normals, not to the crude photometric-stereo start.
  if (!in_.initial_normals.empty()) pb_.prior_normals = &init_normals_;
  // With two measured maps the centre is their mean, or the first (SH) map where it explains the
  // data clearly better (FitOptions::sh_choice_margin).
  if (pb_.prior_normals && !in_.alternative_normals.empty() && opt_.sh_choice_margin < 1)
    pb_.sh_normals = &in_.initial_normals;
  // The prior's width per pixel from the two maps' disagreement (FitOptions::normal_prior_spread).
  if (pb_.prior_normals && !in_.alternative_normals.empty() && opt_.normal_prior_spread > 0 && opt_.normal_prior_deg > 0) {
    prior_deg_ = priorWidthMap(in_.initial_normals, in_.alternative_normals, opt_.normal_prior_deg, opt_.normal_prior_spread);
    pb_.prior_deg = &prior_deg_;
    log::info(kLog, "normal prior: width from the SH and PS maps' disagreement (mean " +
                        std::to_string(cv::mean(prior_deg_)[0]) + " deg)");
  }
  // The PS normals alone: the width from the PS fit's residual (FitOptions::normal_prior_residual_deg).
  if (pb_.prior_normals && in_.alternative_normals.empty() && !in_.initial_residual.empty() &&
      opt_.normal_prior_residual_deg > 0 && opt_.normal_prior_deg > 0) {
    if (in_.initial_residual.size() != size_ || in_.initial_residual.type() != CV_32F)
      throw InputError("fit", "initial_residual", "must be a float map of the image size");
    cv::Mat r;
    cv::patchNaNs(r = in_.initial_residual.clone(), 0);
    prior_deg_ = cv::max(r * opt_.normal_prior_residual_deg, opt_.normal_prior_deg);
    pb_.prior_deg = &prior_deg_;
    log::info(kLog, "normal prior: width from the PS fit's residual (mean " + std::to_string(cv::mean(prior_deg_)[0]) +
                        " deg)");
  }

  State st;
  int K = opt_.K;
  const size_t P = sample_.blk.px.size();
  int firstIteration = 1;
  if (in_.resume_state) {
    st.bases = in_.resume_state->bases;
    st.W = in_.resume_state->weights.clone();
    st.N = in_.resume_state->normals.clone();
    K = static_cast<int>(st.bases.size());
    if (st.W.size() != size_ || st.W.channels() != K || st.N.size() != size_)
      throw InputError("results/svbrdf", {}, "the saved state does not match the session's image size or K");
    sample_.w.assign(P * K, 0);
    for (size_t i = 0; i < P; ++i) {
      const float* w = st.W.ptr<float>(sample_.blk.px[i].y, sample_.blk.px[i].x);
      for (int k = 0; k < K; ++k) sample_.w[i * K + k] = w[k];
      const cv::Vec3f n = st.N.at<cv::Vec3f>(sample_.blk.px[i].y, sample_.blk.px[i].x);
      for (int c = 0; c < 3; ++c) sample_.n[i * 3 + c] = n[c];
    }
    if (!in_.resumed_iterations.empty()) {
      report_.iterations = in_.resumed_iterations;
      firstIteration = in_.resumed_iterations.back().iteration + 1;
    }
    report_.K = K;
  } else {
    std::vector<int> chosenLabels;  // automatic K: the chosen fit's labels on the sweep's sub-sample
    if (K == 0) {
      // Automatic K by 10-fold CV on the sample: the smallest K within tolerance of the best.
      // FitOptions::k_sweep_paper_model: the sweep fits the paper's model (the extensions are
      // switched off for it and back on for the full fit).
      const PaperModelSweep scope(*this, opt_.k_sweep_paper_model);
      std::vector<double> errs;
      std::vector<SampleFit> fits;
      for (int k = 1; k <= opt_.k_max; ++k) {
        progress(0.1 + 0.2 * (k - 1) / opt_.k_max, "choosing K: trying K = " + std::to_string(k));
        SampleFit f = fitOnSample(k, fits.empty() ? nullptr : &fits.back());
        report_.k_cv.emplace_back(f.nc, f.cv);
        report_.k_split.push_back(f.split);
        errs.push_back(f.cv);
        log::info(kLog, "K = " + std::to_string(k) + " (" + std::to_string(f.nc) + " distinct clusters" +
                            (f.split ? ", from the previous K's split" : "") + "): CV " +
                            (opt_.k_auto_mae ? "MAE " : "RMSE ") + std::to_string(f.cv));
        const bool more = f.nc >= k;
        fits.push_back(std::move(f));
        if (!more) break;  // the data holds no more distinct clusters
      }
      double best = *std::min_element(errs.begin(), errs.end());
      size_t chosen = 0;
      for (size_t j = 0; j < errs.size(); ++j)
        if (errs[j] <= best * (1 + opt_.k_auto_tolerance)) {
          chosen = j;
          break;
        }
      K = report_.k_cv[chosen].first;
      // The full fit starts from the chosen fit's bases (the first pixel pass solves the weights).
      if (fits[chosen].split) sweepBases_ = fits[chosen].bases;
      // Materials too small to move the global CV error (FitOptions::k_small_share).
      if (opt_.k_small_share > 0) {
        progress(0.3, "choosing K: looking for small materials");
        const SampleSwap sub(*this, strideSample(kSweepPixels));
        SampleFit cur = std::move(fits[chosen]);
        while (std::optional<SampleFit> more = addSmallMaterial(cur)) {
          cur = std::move(*more);
          K = cur.nc;
          sweepBases_ = cur.bases;
        }
        chosenLabels = std::move(cur.labels);
      } else {
        chosenLabels = std::move(fits[chosen].labels);
      }
    }
    if (strayAuto_) {
      progress(0.3, "deciding whether to model stray light");
      chooseStrayLight(std::move(chosenLabels), K);
    }
    if (!sweepBases_.empty()) {
      // The automatic K chose a fit that started from the previous K's split: its bases (fitted on
      // the subsample) start the full fit; the first pixel pass solves every pixel's weights.
      K = static_cast<int>(sweepBases_.size());
      report_.K = K;
      st.bases = sweepBases_;
      sample_.w.assign(P * K, 0.0f);
      st.W = cv::Mat(size_, CV_32FC(K), cv::Scalar::all(0));
      st.N = init_normals_.clone();
    } else {
    int nc = 0;
    cv::Mat centres;
    const std::vector<int> labels = cluster(K, nc, centres);
    if (nc < K) {
      report_.warnings.push_back("K = " + std::to_string(K) + " is more than the data supports: only " +
                                 std::to_string(nc) + " distinct appearance clusters; using K = " + std::to_string(nc));
      log::warning(kLog, report_.warnings.back());
      K = nc;
    }
    report_.K = K;
    st.bases = initBasesFromLabels(K, labels, nc);
    // Full-image initial weights: one-hot of the nearest centre in feature space.
    st.W = cv::Mat(size_, CV_32FC(K), cv::Scalar::all(0));
    {
      // the features standardised as the clustering's were (featureScale)
      const FeatureScale fs = featureScale();
      const std::vector<double>& mu = fs.mu;
      const std::vector<double>& sd = fs.sd;
      for (int r = 0; r < size_.height; ++r)
        for (int c = 0; c < size_.width; ++c) {
          const float* f = features_.ptr<float>(r, c);
          int bi = 0;
          double bd = 1e300;
          for (int k = 0; k < centres.rows; ++k) {
            double d = 0;
            for (int j = 0; j < kFeat; ++j) {
              const double z = (f[j] - mu[j]) / sd[j] - centres.at<float>(k, j);
              d += z * z;
            }
            if (d < bd) bd = d, bi = k;
          }
          st.W.ptr<float>(r, c)[bi] = 1.0f;
        }
    }
    st.N = init_normals_.clone();
    }
  }
  features_.release();

  LutSet luts;
  // The last kept state (what is on disk): its own copy of the maps, since each pass updates st's
  // weights and normals in place and a discarded pass must leave the kept ones as they were.
  State kept{st.bases, st.W.clone(), st.N.clone()};
  bool haveKept = false;
  double prevCv = 1e300;
  if (in_.resume_state && !in_.resumed_iterations.empty()) {
    // Resume: the loaded state is the last kept one; what the uninterrupted loop did after keeping
    // it (the visibility of its relief, set up above, and the basis update) comes first.
    haveKept = true;
    prevCv = in_.resumed_iterations.back().cv_rmse;
    if (firstIteration <= opt_.max_iterations) st.bases = sampleBasisUpdate(st.bases, sample_.w.data(), sample_.n.data());
  }
  const auto tl = tiles();
  const int L = in_.source->lightCount();
  Block blk;
  for (int it = firstIteration; it <= opt_.max_iterations; ++it) {
    const auto ti0 = Clock::now();
    luts = LutSet(st.bases);
    PassStats total;
    // the pass's sums per part (its chunks' in order), then the parts' in order: the same grouping
    // whichever process fitted a part (one part: the chunks' sums in order, as one total)
    std::vector<PassStats> partStats(size_t(size_.height / field_.height));
    for (size_t tIdx = 0; tIdx < tl.size(); ++tIdx) {
      checkCancel();
      const cv::Rect roi = tl[tIdx];
      if (!owns(roi.y)) continue;  // another process's band (its part's sums come from that process)
      loadBlockRoi(*in_.source, roi, threads_, blk, cancel_);
      std::vector<ThreadScratch> ts(threads_);
      // the pass's error sums per chunk (not per thread), added in chunk order: the same whatever
      // the scheduling, while the chunks stay handed out dynamically (per-pixel work varies)
      const int np = static_cast<int>(blk.px.size());
      const int chunk = defaultChunk(np, threads_);
      std::vector<PassStats> pst(static_cast<size_t>((np + chunk - 1) / chunk));
      PixelUpdate mode;
      mode.update_normals = opt_.refine_normals;
      parallelFor(
          np, threads_,
          [&](int b, int e, int t) {
            for (int i = b; i < e; ++i) {
              const cv::Point px = blk.px[i];
              updatePixel(luts, pb_, px, blk.pixelObs(i), st.W.ptr<float>(px.y, px.x), st.N.ptr<float>(px.y, px.x),
                          mode, ts[t], pst[static_cast<size_t>(b / chunk)]);
            }
          },
          chunk);
      for (const auto& p : pst) partStats[size_t(partOf(roi.y))].add(p);
      pixelLights_ += double(blk.px.size()) * L;
      const double f = 0.3 + 0.7 * ((it - 1) + double(tIdx + 1) / tl.size()) / opt_.max_iterations;
      progress(f, "iteration " + std::to_string(it) + ": tile " + std::to_string(tIdx + 1) + " of " +
                      std::to_string(tl.size()));
    }
    if (sharing_) {
      // Distributed: each part's sums and the sample pixels' weights and normals, from the
      // processes that own them.
      constexpr size_t F = 11;
      std::vector<double> v(partStats.size() * F, 0.0);
      for (size_t j = 0; j < partStats.size(); ++j) {
        if (!owns(int(j) * field_.height)) continue;
        const PassStats& p = partStats[j];
        const double f[F] = {p.train_sse, double(p.train_n), p.held_sse, double(p.held_n), p.normal_change_deg,
                             double(p.normal_n), double(p.nonfinite), double(p.shadow), double(p.saturated),
                             double(p.cast_shadow), double(p.centre_sh)};
        std::copy_n(f, F, v.begin() + std::ptrdiff_t(j * F));
      }
      in_.reducer->sum(v.data(), v.size());
      for (size_t j = 0; j < partStats.size(); ++j) {
        const double* f = v.data() + j * F;
        PassStats& p = partStats[j];
        p.train_sse = f[0], p.train_n = std::llround(f[1]), p.held_sse = f[2], p.held_n = std::llround(f[3]);
        p.normal_change_deg = f[4], p.normal_n = std::llround(f[5]), p.nonfinite = std::llround(f[6]);
        p.shadow = std::llround(f[7]), p.saturated = std::llround(f[8]), p.cast_shadow = std::llround(f[9]);
        p.centre_sh = std::llround(f[10]);
      }
      shareAtSample(st.W);
      shareAtSample(st.N);
    }
    for (const PassStats& p : partStats) total.add(p);
    // Sample pixels take their updated weights and normals from the full maps.
    for (size_t i = 0; i < P; ++i) {
      const cv::Point px = sample_.blk.px[i];
      const float* w = st.W.ptr<float>(px.y, px.x);
      for (int k = 0; k < K; ++k) sample_.w[i * K + k] = w[k];
      const float* n = st.N.ptr<float>(px.y, px.x);
      for (int c = 0; c < 3; ++c) sample_.n[i * 3 + c] = n[c];
    }
    IterationReport ir;
    ir.iteration = it;
    ir.train_rmse = total.train_n ? std::sqrt(total.train_sse / total.train_n) : 0;
    ir.heldout_rmse = total.held_n ? std::sqrt(total.held_sse / total.held_n) : 0;
    const CvError ce = sampleCv(st.bases, sample_.w.data(), sample_.n.data());
    ir.cv_rmse = ce.rmse;
    ir.cv_mae = ce.mae;
    // Stopping compares CV RMSE (the held-out PSNR's measure). Stopping on the CV MAE was measured
    // (printout 256^2, K 5): two iterations more, held-out 49.2 -> 47.4 dB, normals unchanged.
    const double cvStop = ce.rmse;
    ir.mean_normal_change_deg = total.normal_n ? total.normal_change_deg / total.normal_n : 0;
    ir.centre_sh_pixels = total.centre_sh;
    report_.excluded_shadow = total.shadow;
    report_.excluded_cast_shadow = total.cast_shadow;
    report_.excluded_saturated = total.saturated;
    if (cvStop > prevCv * (1 + 1e-6) && haveKept) {
      ir.kept = false;
      ir.seconds = secondsSince(ti0);
      report_.iterations.push_back(ir);
      report_.stopped_because = "cross-validation error rose at iteration " + std::to_string(it);
      log::info(kLog, report_.stopped_because);
      break;
    }
    // Keep this state (bases used in this pass, weights and normals fitted to them).
    std::vector<std::string> warn;
    normaliseScale(st.bases, sample_.w, &st.W, warn);
    kept.bases = st.bases;
    kept.W = st.W.clone();
    kept.N = st.N.clone();
    haveKept = true;
    prevCv = cvStop;
    if (it < opt_.max_iterations) {
      // The next pass sees the cast shadows of the relief of the normals just fitted, and the
      // bases updated from the sample (weights and normals just fitted).
      updateVisibility(st.N);
      st.bases = sampleBasisUpdate(st.bases, sample_.w.data(), sample_.n.data());
    }
    ir.seconds = secondsSince(ti0);
    report_.iterations.push_back(ir);
    log::info(kLog, "iteration " + std::to_string(it) + ": train RMSE " + std::to_string(ir.train_rmse) +
                        ", CV RMSE " + std::to_string(ir.cv_rmse) + ", held-out RMSE " +
                        std::to_string(ir.heldout_rmse) + " (" + std::to_string(ir.seconds) + " s)");
    report_.seconds_total = secondsSince(t0);
    report_.pixel_lights_per_second = pixelLights_ / std::max(1e-9, report_.seconds_total);
    if (onIteration) {
      Svbrdf s{kept.bases, kept.W, kept.N};
      onIteration(s, report_);
    }
  }
  if (report_.stopped_because.empty()) report_.stopped_because = "reached the iteration limit";
  report_.seconds_total = secondsSince(t0);
  report_.pixel_lights_per_second = pixelLights_ / std::max(1e-9, report_.seconds_total);
  progress(1.0, "fit done");
  FitResult res;
  res.svbrdf = Svbrdf{kept.bases, kept.W, kept.N};
  res.report = report_;
  return res;
}

}  // namespace

FitResult fitSvbrdf(const FitInput& in, const FitOptions& opt, const ProgressFn& progress, const CancelToken* cancel,
                    const IterationCallback& onIteration) {
  Fitter f(in, opt, progress, cancel);
  return f.run(onIteration);
}

}  // namespace md::svbrdf
