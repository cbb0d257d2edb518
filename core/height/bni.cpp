// Weighted least-squares integration on the pixel grid: the masked solver and bilateral normal
// integration (BNI, after Cao, Santo, Shi, Okura, Matsushita, "Bilateral Normal Integration",
// ECCV 2022; our own formulation of its orthographic case).
//
// Hand-written, matrix-free: the weighted 5-point Laplacian is kept as two link-weight images (to
// the right, downward) and a diagonal, so a product reads ~16 bytes per pixel where a CSR matrix
// reads ~48, and re-weighting refills three arrays instead of re-assembling a sparse matrix. The
// solver is a preconditioned conjugate gradient (the textbook algorithm, as Eigen's
// ConjugateGradient) whose products, updates and dot products are fused passes split over rows on
// all cores (cv::parallel_for_; Eigen's CG runs its vector operations on one core), and whose
// preconditioner is the DCT Poisson solver with its work space allocated once. The dot products
// are vectorised with `omp simd reduction` (built with -fopenmp-simd: no OpenMP runtime; a fixed
// summation order, so results do not depend on the machine's thread count).
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "core/height/height.hpp"
#include "core/height/poisson_solver.hpp"
#include "core/height/weighted_ls.hpp"
#include "core/util/error.hpp"

namespace md::height::detail {

namespace {

// Row pieces for the fused passes: a fixed count for a given height (not the thread count), so
// the double partial sums, added in order, give the same result on any machine.
int rowChunks(int H) { return std::max(1, std::min(64, H / 8)); }

// Runs fn(r0, r1) over row pieces in parallel and returns the sum of its (double) results.
template <typename Fn> double parallelRows(int H, Fn&& fn) {
  const int chunks = rowChunks(H);
  std::vector<double> part(static_cast<size_t>(chunks), 0.0);
  cv::parallel_for_(cv::Range(0, chunks), [&](const cv::Range& r) {
    for (int c = r.start; c < r.end; ++c) {
      const int r0 = static_cast<int>(static_cast<long long>(H) * c / chunks);
      const int r1 = static_cast<int>(static_cast<long long>(H) * (c + 1) / chunks);
      part[static_cast<size_t>(c)] = r1 > r0 ? fn(r0, r1) : 0.0;
    }
  });
  double s = 0;
  for (double v : part) s += v;
  return s;
}

// The Neumann Poisson solver as a CG preconditioner: M = -laplacian (uniform unit link weights),
// M^-1 r = z with lap(z) = -r, solved on a grid padded in x to a width with small prime factors (an
// approximate inverse is enough for a preconditioner, and the exact width may have a large prime
// factor: 2424 = 8*3*101 makes OpenCV's DCT 4x slower). The constant mode (the Neumann null space)
// is mapped to itself with a positive factor so the preconditioner is SPD; a singular one stalls CG
// when the residual has a mean (e.g. pinned pixels outside a mask).
class DctPreconditioner {
public:
  DctPreconditioner(int rows, int cols)
      : H_(rows), W_(cols), solver_(rows, paddedWidth(cols)), buf_(rows, paddedWidth(cols), CV_32F, cv::Scalar(0)) {}

  // z = M^-1 r; returns r . z.
  double apply(const float* r, float* z) {
    const int H = H_, W = W_, Wp = buf_.cols;
    const double mean = parallelRows(H, [&](int r0, int r1) {
      double s = 0;
#pragma omp simd reduction(+ : s)
      for (size_t i = static_cast<size_t>(r0) * W; i < static_cast<size_t>(r1) * W; ++i) s += r[i];
      return s;
    }) / (static_cast<double>(H) * W);
    const float m = static_cast<float>(mean);
    parallelRows(H, [&](int r0, int r1) {
      for (int i = r0; i < r1; ++i) {
        const float* ri = r + static_cast<size_t>(i) * W;
        float* fr = buf_.ptr<float>(i);
        for (int c = 0; c < W; ++c) fr[c] = m - ri[c];
        std::fill(fr + W, fr + Wp, 0.f);
      }
      return 0.0;
    });
    solver_.solveInPlace(buf_);
    return parallelRows(H, [&](int r0, int r1) {
      double s = 0;
      for (int i = r0; i < r1; ++i) {
        const float* ri = r + static_cast<size_t>(i) * W;
        float* zi = z + static_cast<size_t>(i) * W;
        const float* br = buf_.ptr<float>(i);
        float rowsum = 0;
#pragma omp simd reduction(+ : rowsum)
        for (int c = 0; c < W; ++c) {
          zi[c] = br[c] + m;
          rowsum += ri[c] * zi[c];
        }
        s += rowsum;
      }
      return s;
    });
  }
  // cv::dct of an even length n runs a complex DFT of n/2 points; of the sizes OpenCV factors
  // well, 2^a 5^b are the fastest (2424 -> 2500: 27 ms for 2424 rows against 31 ms at 2430 = 2*3^5*5).
  static int paddedWidth(int w) {
    if (w < 64) return w;
    for (int m = (w + 1) / 2;; ++m) {
      int t = m;
      while (t % 2 == 0) t /= 2;
      while (t % 5 == 0) t /= 5;
      if (t == 1) return 2 * m;
    }
  }

private:
  int H_, W_;
  NeumannPoissonSolver solver_;
  cv::Mat buf_;
};

// A float array left uninitialised: std::vector would zero it in the calling thread (~280 MB of
// work arrays at 2424^2, every page first touched by one core). Every array below is first written
// by a parallel pass.
class FloatArray {
public:
  explicit FloatArray(size_t n) : p_(new float[n]) {}
  float& operator[](size_t i) { return p_[i]; }
  const float& operator[](size_t i) const { return p_[i]; }
  float* data() { return p_.get(); }
  const float* data() const { return p_.get(); }

private:
  std::unique_ptr<float[]> p_;
};

// The weighted 5-point operator: (A x)_i = d_i x_i - sum over links l = (i, j) of a_l x_j, with
// ax_i the weight of the link (i, i+1), ay_i of (i, i+W) (0 where the link does not exist) and d_i
// the sum of the links at i, formed on the fly from the same four weights; where that sum is 0 (a
// pixel outside the mask, or one without links) the pixel is pinned: d_i = 1. Returns x . (A x).
// `zeros` (W zeros) stands in for the missing row above the first and below the last row.
inline float diagonal(float s) { return s > 0.f ? s : 1.f; }
double applyOperator(int H, int W, const FloatArray& ax, const FloatArray& ay, const std::vector<float>& zeros,
                     const float* x, float* y) {
  return parallelRows(H, [&](int r0, int r1) {
    double s = 0;
    for (int r = r0; r < r1; ++r) {
      const size_t o = static_cast<size_t>(r) * W;
      const float* xr = x + o;
      const float* axr = ax.data() + o;
      const float* ayr = ay.data() + o;
      const float* xu = r > 0 ? xr - W : zeros.data();
      const float* ayu = r > 0 ? ayr - W : zeros.data();
      const float* xd = r + 1 < H ? xr + W : zeros.data();
      float* yr = y + o;
      float rowsum = 0;
      if (W == 1) {
        yr[0] = diagonal(ayu[0] + ayr[0]) * xr[0] - ayu[0] * xu[0] - ayr[0] * xd[0];
        rowsum = xr[0] * yr[0];
      } else {
        yr[0] = diagonal(axr[0] + ayu[0] + ayr[0]) * xr[0] - axr[0] * xr[1] - ayu[0] * xu[0] - ayr[0] * xd[0];
        for (int c = 1; c + 1 < W; ++c)
          yr[c] = diagonal(axr[c] + axr[c - 1] + ayu[c] + ayr[c]) * xr[c] - axr[c] * xr[c + 1] - axr[c - 1] * xr[c - 1] -
                  ayu[c] * xu[c] - ayr[c] * xd[c];
        const int l = W - 1;
        yr[l] = diagonal(axr[l - 1] + ayu[l] + ayr[l]) * xr[l] - axr[l - 1] * xr[l - 1] - ayu[l] * xu[l] - ayr[l] * xd[l];
#pragma omp simd reduction(+ : rowsum)
        for (int c = 0; c < W; ++c) rowsum += xr[c] * yr[c];
      }
      s += rowsum;
    }
    return s;
  });
}

}  // namespace

cv::Mat weightedIntegrate(const cv::Mat& p, const cv::Mat& q, const cv::Mat& validMask, const cv::Mat& init,
                          const WeightedOptions& opt, WeightedReport* report, const CancelToken* cancel) {
  const int H = p.rows, W = p.cols;
  const size_t n = static_cast<size_t>(H) * W;
  cv::Mat valid8;
  if (validMask.empty()) valid8 = cv::Mat(H, W, CV_8U, cv::Scalar(1));
  else valid8 = validMask != 0, valid8 /= 255;
  if (!valid8.isContinuous()) valid8 = valid8.clone();
  const uint8_t* valid = valid8.ptr<uint8_t>();
  const cv::Mat pc = p.isContinuous() ? p : p.clone(), qc = q.isContinuous() ? q : q.clone();
  const float* P = pc.ptr<float>();
  const float* Q = qc.ptr<float>();
  // Link existence: both ends valid.
  auto linkX = [&](int r, int c) { return c + 1 < W && valid[static_cast<size_t>(r) * W + c] && valid[static_cast<size_t>(r) * W + c + 1]; };
  auto linkY = [&](int r, int c) { return r + 1 < H && valid[static_cast<size_t>(r) * W + c] && valid[static_cast<size_t>(r + 1) * W + c]; };

  // The heights live in the returned image itself.
  cv::Mat out(H, W, CV_32F);
  float* z = out.ptr<float>();
  const cv::Mat zi = init.isContinuous() ? init : init.clone();
  const float* Z0 = zi.ptr<float>();
  // One-sided weights per pixel: wxp (forward, to c+1) and wyp; the backward ones are always
  // 1 - wxp, 1 - wyp (BNI's pair sums to 1; 0.5 and 0.5 where a pixel has one side), so they are
  // not stored. 0.5 at the start: the uniform problem (the Neumann least squares of the DCT solver).
  FloatArray wxp(n), wyp(n);
  // The operator and right-hand side, and the CG vectors.
  FloatArray ax(n), ay(n), b(n), res(n), pre(n), dir(n), Ad(n);
  const std::vector<float> zeros(static_cast<size_t>(W), 0.f);

  // Link flags (1 = the link exists: both ends valid), as floats so the passes below multiply by
  // them instead of branching: lx_i for (i, i+1), ly_i for (i, i+W). A link leaving the grid is 0,
  // so in the rows that have both neighbour rows, every index a pass touches is inside the arrays
  // and every missing link contributes 0; the first and last rows take the checked path.
  FloatArray lx(n), ly(n);
  parallelRows(H, [&](int r0, int r1) {
    for (int r = r0; r < r1; ++r)
      for (int c = 0; c < W; ++c) {
        const size_t i = static_cast<size_t>(r) * W + c;
        lx[i] = linkX(r, c) ? 1.f : 0.f;
        ly[i] = linkY(r, c) ? 1.f : 0.f;
        wxp[i] = wyp[i] = 0.5f;
        z[i] = valid[i] ? Z0[i] : 0.f;  // pinned pixels start at their solution
      }
    return 0.0;
  });

  // Fills ax, ay and b from the current one-sided weights. The weighted link target
  // (wxp_i P_i + wxm_j P_j for the link i -> j = i+1, wxm = 1 - wxp) goes to `gx` and `gy`
  // (scratch: the CG direction and product vectors, unused between solves). Returns |b|^2.
  auto assemble = [&]() {
    float* gx = dir.data();
    float* gy = Ad.data();
    parallelRows(H, [&](int r0, int r1) {
      for (int r = r0; r < r1; ++r) {
        const size_t o = static_cast<size_t>(r) * W;
        if (r + 1 < H) {
          for (size_t i = o; i < o + W; ++i) {  // i + 1 and i + W are inside the arrays here
            const float wxmj = 1.f - wxp[i + 1], wymj = 1.f - wyp[i + W];
            ax[i] = lx[i] * (wxp[i] + wxmj);
            gx[i] = lx[i] * (wxp[i] * P[i] + wxmj * P[i + 1]);
            ay[i] = ly[i] * (wyp[i] + wymj);
            gy[i] = ly[i] * (wyp[i] * Q[i] + wymj * Q[i + W]);
          }
        } else {
          for (size_t i = o; i < o + W; ++i) {
            const bool hasX = lx[i] != 0.f;
            ax[i] = hasX ? wxp[i] + (1.f - wxp[i + 1]) : 0.f;
            gx[i] = hasX ? wxp[i] * P[i] + (1.f - wxp[i + 1]) * P[i + 1] : 0.f;
            ay[i] = gy[i] = 0.f;
          }
        }
      }
      return 0.0;
    });
    return parallelRows(H, [&](int r0, int r1) {
      double s = 0;
      for (int r = r0; r < r1; ++r) {
        const size_t o = static_cast<size_t>(r) * W;
        float rowsum = 0;
        for (int c = 0; c < W; ++c) {
          const size_t i = o + c;
          float d = ax[i] + ay[i], rhs = -gx[i] - gy[i];
          if (i > 0) { d += ax[i - 1]; rhs += gx[i - 1]; }  // ax of the previous row's last pixel is 0
          if (r > 0) { d += ay[i - W]; rhs += gy[i - W]; }
          // A pinned pixel (outside the mask) or an isolated valid pixel (no link): diag 1, rhs 0.
          const bool pin = !valid[i] || !(d > 0);
          b[i] = pin ? 0.f : rhs;
          rowsum += b[i] * b[i];
        }
        s += rowsum;
      }
      return s;
    });
  };

  // Energy of the one-sided equations with the current weights and heights, and (when `reweight`)
  // the BNI weights for the next round from the same residuals, in one pass:
  // w_plus = sigmoid(k (r_minus^2 - r_plus^2)), w_minus = 1 - w_plus, where r are the residuals of
  // the two one-sided equations; a pixel trusts the side on which it is continuous. Pixels with
  // only one side keep 0.5 (as in the uniform problem). The sigmoids of a row go through
  // cv::exp (vectorised) at once.
  const float kk = static_cast<float>(opt.bni_k);
  auto energyAndReweight = [&](bool reweight) {
    return parallelRows(H, [&](int r0, int r1) {
      double e = 0;
      std::vector<float> argx(static_cast<size_t>(W)), argy(static_cast<size_t>(W));
      std::vector<float> bothx(static_cast<size_t>(W)), bothy(static_cast<size_t>(W));
      for (int r = r0; r < r1; ++r) {
        const size_t o = static_cast<size_t>(r) * W;
        float erow = 0;
        if (r > 0 && r + 1 < H) {
          // Every neighbour index is inside the arrays; missing links have flag 0.
#pragma omp simd reduction(+ : erow)
          for (int c = 0; c < W; ++c) {
            const size_t i = o + c;
            const float fxp = lx[i], fxm = lx[i - 1], fyp = ly[i], fym = ly[i - W];
            const float rxp = z[i + 1] - z[i] - P[i], rxm = z[i] - z[i - 1] - P[i];
            const float ryp = z[i + W] - z[i] - Q[i], rym = z[i] - z[i - W] - Q[i];
            erow += fxp * wxp[i] * rxp * rxp + fxm * (1.f - wxp[i]) * rxm * rxm + fyp * wyp[i] * ryp * ryp +
                    fym * (1.f - wyp[i]) * rym * rym;
            argx[static_cast<size_t>(c)] = -kk * (rxm * rxm - rxp * rxp);
            argy[static_cast<size_t>(c)] = -kk * (rym * rym - ryp * ryp);
            bothx[static_cast<size_t>(c)] = fxp * fxm;
            bothy[static_cast<size_t>(c)] = fyp * fym;
          }
        } else {
          for (int c = 0; c < W; ++c) {
            const size_t i = o + c;
            const bool xp = lx[i] != 0.f, xm = c > 0 && lx[i - 1] != 0.f;
            const bool yp = r + 1 < H && ly[i] != 0.f, ym = r > 0 && ly[i - W] != 0.f;
            const float rxp = xp ? z[i + 1] - z[i] - P[i] : 0.f, rxm = xm ? z[i] - z[i - 1] - P[i] : 0.f;
            const float ryp = yp ? z[i + W] - z[i] - Q[i] : 0.f, rym = ym ? z[i] - z[i - W] - Q[i] : 0.f;
            if (xp) erow += wxp[i] * rxp * rxp;
            if (xm) erow += (1.f - wxp[i]) * rxm * rxm;
            if (yp) erow += wyp[i] * ryp * ryp;
            if (ym) erow += (1.f - wyp[i]) * rym * rym;
            argx[static_cast<size_t>(c)] = -kk * (rxm * rxm - rxp * rxp);
            argy[static_cast<size_t>(c)] = -kk * (rym * rym - ryp * ryp);
            bothx[static_cast<size_t>(c)] = xp && xm ? 1.f : 0.f;
            bothy[static_cast<size_t>(c)] = yp && ym ? 1.f : 0.f;
          }
        }
        e += erow;
        if (!reweight) continue;
        cv::Mat ex(1, W, CV_32F, argx.data()), ey(1, W, CV_32F, argy.data());
        cv::exp(ex, ex);
        cv::exp(ey, ey);
        for (int c = 0; c < W; ++c) {
          const size_t i = o + c;
          const float w = 1.f / (1.f + argx[static_cast<size_t>(c)]);
          const float v = 1.f / (1.f + argy[static_cast<size_t>(c)]);
          const bool bx = bothx[static_cast<size_t>(c)] != 0.f, by = bothy[static_cast<size_t>(c)] != 0.f;
          wxp[i] = bx ? w : wxp[i];
          wyp[i] = by ? v : wyp[i];
        }
      }
      return e;
    });
  };

  DctPreconditioner precond(H, W);
  // Preconditioned CG on A z = b, warm-started from z; stops when |r| <= tol |b| or after
  // maxIter iterations. Returns the iterations done.
  auto solve = [&](double bnorm2, int maxIter) {
    if (bnorm2 == 0) {
      std::fill(z, z + n, 0.f);
      return 0;
    }
    const double threshold = std::max(opt.cg_tolerance * opt.cg_tolerance * bnorm2, 1e-30);
    applyOperator(H, W, ax, ay, zeros, z, Ad.data());
    double rr = parallelRows(H, [&](int r0, int r1) {
      double s = 0;
#pragma omp simd reduction(+ : s)
      for (size_t i = static_cast<size_t>(r0) * W; i < static_cast<size_t>(r1) * W; ++i) {
        res[i] = b[i] - Ad[i];
        s += static_cast<double>(res[i]) * res[i];
      }
      return s;
    });
    if (rr < threshold) return 0;
    double rz = precond.apply(res.data(), pre.data());
    parallelRows(H, [&](int r0, int r1) {
      std::copy(pre.data() + static_cast<size_t>(r0) * W, pre.data() + static_cast<size_t>(r1) * W, dir.data() + static_cast<size_t>(r0) * W);
      return 0.0;
    });
    int it = 0;
    while (it < maxIter) {
      const double dAd = applyOperator(H, W, ax, ay, zeros, dir.data(), Ad.data());
      if (!(dAd > 0)) break;  // converged to round-off (or a direction in the null space)
      const float alpha = static_cast<float>(rz / dAd);
      rr = parallelRows(H, [&](int r0, int r1) {
        double s = 0;
        for (int r = r0; r < r1; ++r) {
          float rowsum = 0;
#pragma omp simd reduction(+ : rowsum)
          for (size_t i = static_cast<size_t>(r) * W; i < static_cast<size_t>(r + 1) * W; ++i) {
            z[i] += alpha * dir[i];
            res[i] -= alpha * Ad[i];
            rowsum += res[i] * res[i];
          }
          s += rowsum;
        }
        return s;
      });
      ++it;
      // Converged, or out of iterations: the next direction would be computed for nothing.
      if (rr < threshold || it >= maxIter) break;
      const double rzNew = precond.apply(res.data(), pre.data());
      const float beta = static_cast<float>(rzNew / rz);
      rz = rzNew;
      parallelRows(H, [&](int r0, int r1) {
        for (size_t i = static_cast<size_t>(r0) * W; i < static_cast<size_t>(r1) * W; ++i) dir[i] = pre[i] + beta * dir[i];
        return 0.0;
      });
    }
    return it;
  };

  WeightedReport rep;
  double lastE = -1;
  const int rounds = std::max(1, opt.rounds);
  if (opt.reweight && opt.reweight_first) energyAndReweight(true);
  for (int t = 0; t < rounds; ++t) {
    if (cancel) cancel->check();
    const double bnorm2 = assemble();
    rep.cg_iterations += solve(bnorm2, opt.cg_iterations);
    rep.rounds = t + 1;
    if (!opt.reweight) break;
    // The energy of this round's weights at the new heights; the next round's weights from the
    // same residuals (not needed, and not computed, after the last round).
    const double e = energyAndReweight(t + 1 < rounds);
    if (lastE > 0 && std::abs(lastE - e) <= opt.stop * lastE) break;
    lastE = e;
  }
  if (report) *report = rep;
  return out;
}

}  // namespace md::height::detail
