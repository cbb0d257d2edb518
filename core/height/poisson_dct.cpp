// Fast exact Neumann Poisson solver (see height.hpp). Hand-written on top of a library DCT (no
// library in the stack has the solver): FFTW's real-to-real DCT-II/III where the build found
// libfftw3 (MICRODOME_HAVE_FFTW), else OpenCV's cv::dct, which is slow for lengths with a large prime
// factor (2424 = 8 x 3 x 101).
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <vector>
#if defined(MICRODOME_HAVE_FFTW)
#include <fftw3.h>
#endif

#include "core/height/height.hpp"
#include "core/height/poisson_solver.hpp"
#include "core/util/error.hpp"

namespace md::height {

namespace detail {

namespace {
constexpr double kPi = 3.14159265358979323846;
// Columns per tridiagonal task block: the double sweep buffers of one block (2 x rows x kBlock)
// stay in a core's cache, and a block row is a few cache lines of the float image.
constexpr int kBlock = 32;

// Splits [0, n) into `chunks` static pieces and runs fn(begin, end) on each, in parallel.
template <typename Fn> void parallelChunks(int n, int chunks, Fn&& fn) {
  chunks = std::max(1, std::min(chunks, n));
  cv::parallel_for_(cv::Range(0, chunks), [&](const cv::Range& r) {
    for (int c = r.start; c < r.end; ++c) {
      const int a = static_cast<int>(static_cast<long long>(n) * c / chunks);
      const int b = static_cast<int>(static_cast<long long>(n) * (c + 1) / chunks);
      if (b > a) fn(a, b);
    }
  });
}
}  // namespace

#if defined(MICRODOME_HAVE_FFTW)
namespace {
// The orthonormal DCT-II of a row and its inverse through one real FFT of the row's length
// (Makhoul 1980): v = (x_0, x_2, x_4, ..., x_5, x_3, x_1), V = FFT(v), and the unnormalised DCT-II
// is Y_k = Re(exp(-i pi k / 2n) V_k); back, V_k = exp(i pi k / 2n) (Y_k - i Y_{n-k}) (Y_n = 0) and
// v = IFFT(V). FFTW's own REDFT10/REDFT01 take about four times as long as its real FFT at lengths
// with a large prime factor (2424 = 8 x 3 x 101), hence this form.
class FftwDct {
public:
  explicit FftwDct(int n) : n_(n), wr_(static_cast<size_t>(n)), wi_(static_cast<size_t>(n)) {
    for (int k = 0; k < n; ++k) {
      const double a = kPi * k / (2.0 * n);
      wr_[static_cast<size_t>(k)] = static_cast<float>(std::cos(a));
      wi_[static_cast<size_t>(k)] = static_cast<float>(std::sin(a));
    }
    Buffers b(n);
    // FFTW_ESTIMATE: the plan does not depend on timing, so results are the same from run to run.
    // Buffers from fftwf_malloc share the planning arrays' alignment, as new-array execution needs.
    r2c_ = fftwf_plan_dft_r2c_1d(n, b.v, b.spec, FFTW_ESTIMATE);
    c2r_ = fftwf_plan_dft_c2r_1d(n, b.spec, b.v, FFTW_ESTIMATE);
  }
  FftwDct(const FftwDct&) = delete;
  FftwDct& operator=(const FftwDct&) = delete;

  // Per-thread work space (SIMD-aligned by FFTW).
  struct Buffers {
    explicit Buffers(int n) : v(fftwf_alloc_real(static_cast<size_t>(n))), spec(fftwf_alloc_complex(static_cast<size_t>(n / 2 + 1))) {}
    ~Buffers() {
      fftwf_free(v);
      fftwf_free(spec);
    }
    Buffers(const Buffers&) = delete;
    Buffers& operator=(const Buffers&) = delete;
    float* v;
    fftwf_complex* spec;
  };

  void forward(float* row, Buffers& b) const {
    const int n = n_, h = (n + 1) / 2;
    for (int j = 0; j < h; ++j) b.v[j] = row[2 * j];
    for (int j = 0; 2 * j + 1 < n; ++j) b.v[n - 1 - j] = row[2 * j + 1];
    fftwf_execute_dft_r2c(r2c_, b.v, b.spec);
    const float c0 = static_cast<float>(std::sqrt(1.0 / n)), ck = static_cast<float>(std::sqrt(2.0 / n));
    for (int k = 0; k < n; ++k) {
      // V_k, or conj(V_{n-k}) above the half spectrum
      const bool upper = k > n / 2;
      const float re = upper ? b.spec[n - k][0] : b.spec[k][0];
      const float im = upper ? -b.spec[n - k][1] : b.spec[k][1];
      row[k] = (k == 0 ? c0 : ck) * (wr_[static_cast<size_t>(k)] * re + wi_[static_cast<size_t>(k)] * im);
    }
  }

  void inverse(float* row, Buffers& b) const {
    const int n = n_, h = (n + 1) / 2;
    const float i0 = static_cast<float>(std::sqrt(double(n))), ik = static_cast<float>(std::sqrt(n / 2.0));
    for (int k = 0; k <= n / 2; ++k) {
      const float yk = row[k] * (k == 0 ? i0 : ik);
      const float yn = k == 0 ? 0.f : row[n - k] * ik;
      // exp(i a) (yk - i yn)
      const float c = wr_[static_cast<size_t>(k)], s = wi_[static_cast<size_t>(k)];
      b.spec[k][0] = c * yk + s * yn;
      b.spec[k][1] = s * yk - c * yn;
    }
    fftwf_execute_dft_c2r(c2r_, b.spec, b.v);
    const float inv = 1.0f / static_cast<float>(n);
    for (int j = 0; j < h; ++j) row[2 * j] = b.v[j] * inv;
    for (int j = 0; 2 * j + 1 < n; ++j) row[2 * j + 1] = b.v[n - 1 - j] * inv;
  }

private:
  int n_;
  std::vector<float> wr_, wi_;
  fftwf_plan r2c_ = nullptr, c2r_ = nullptr;
};

// One per length, made once (FFTW's planner is not thread-safe; executing a plan is).
const FftwDct& fftwDct(int n) {
  static std::mutex m;
  static std::map<int, std::unique_ptr<FftwDct>> dcts;
  const std::lock_guard<std::mutex> lock(m);
  auto& d = dcts[n];
  if (!d) d = std::make_unique<FftwDct>(n);
  return *d;
}

void fftwDctRows(cv::Mat& m, bool inverse) {
  const FftwDct& dct = fftwDct(m.cols);
  parallelChunks(m.rows, std::min(4 * cv::getNumThreads(), std::max(1, m.rows / 16)), [&](int r0, int r1) {
    FftwDct::Buffers b(m.cols);
    for (int r = r0; r < r1; ++r) {
      if (inverse) dct.inverse(m.ptr<float>(r), b);
      else dct.forward(m.ptr<float>(r), b);
    }
  });
}
}  // namespace
#endif

bool dctUsesFftw() {
#if defined(MICRODOME_HAVE_FFTW)
  return true;
#else
  return false;
#endif
}

void dctRowsInPlace(cv::Mat& m, bool inverse, bool opencv) {
  if (m.cols == 1) return;  // the 1-point orthonormal DCT is the identity
#if defined(MICRODOME_HAVE_FFTW)
  if (!opencv) {
    fftwDctRows(m, inverse);
    return;
  }
#else
  (void)opencv;
#endif
  if (m.cols % 2 != 0) {
    // cv::dct needs an even length; fall back to an explicit (slow, O(N^2)) transform for odd
    // widths: only tiny or unusual images take this path.
    const int n = m.cols;
    cv::Mat basis(n, n, CV_64F);
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < n; ++i)
        basis.at<double>(k, i) = (k == 0 ? std::sqrt(1.0 / n) : std::sqrt(2.0 / n)) * std::cos(kPi * k * (2 * i + 1) / (2.0 * n));
    cv::Mat s64;
    m.convertTo(s64, CV_64F);
    const cv::Mat d64 = inverse ? cv::Mat(s64 * basis) : cv::Mat(s64 * basis.t());
    d64.convertTo(m, CV_32F);
    return;
  }
  const int flags = cv::DCT_ROWS | (inverse ? cv::DCT_INVERSE : 0);
  // More pieces than threads so a core slowed by other load does not hold the others up; each
  // piece is >= 16 rows so cv::dct's per-call set-up stays negligible.
  parallelChunks(m.rows, std::min(4 * cv::getNumThreads(), m.rows / 16), [&](int r0, int r1) {
    cv::Mat part = m.rowRange(r0, r1);
    cv::dct(part, part, flags);  // in place
  });
}

NeumannPoissonSolver::NeumannPoissonSolver(int rows, int cols, bool opencv) : H_(rows), W_(cols), opencv_(opencv) {
  if (rows < 1 || cols < 1) throw InputError("solveNeumannPoisson", "size", "needs a non-empty grid");
  // Eigenvalues of the 1-D Neumann second difference along x for the DCT-II basis.
  // Written as -4 sin^2(pi k / 2W) rather than the equal 2 cos(pi k / W) - 2: for the lowest k the
  // cosine is within 1e-7 of 1, so in single precision 2cos - 2 cancels to 0 (or to garbage) and
  // the smoothest, largest components of the surface would be divided by ~0.
  lambda_.resize(static_cast<size_t>(W_));
  for (int k = 0; k < W_; ++k) {
    const double s = std::sin(kPi * k / (2.0 * W_));
    lambda_[static_cast<size_t>(k)] = -4.0 * s * s;
  }
  // k = 0 is the singular constant mode, solved apart (tridiagonalSweeps); this stand-in value
  // only keeps the vectorised sweep free of a division by zero.
  lambda_[0] = -1.0;
  const int blocks = (W_ + kBlock - 1) / kBlock;
  const int tasks = std::max(1, std::min(blocks, 2 * cv::getNumThreads()));
  work_.assign(static_cast<size_t>(tasks), std::vector<double>(static_cast<size_t>(2) * H_ * kBlock));
}

void NeumannPoissonSolver::tridiagonalSweeps(cv::Mat& F) {
  // Along y: for each k solve (T + lambda_k) z = F(:, k) exactly, T = tridiag(1, -2, 1) with -1 in
  // the corners (Neumann). Thomas algorithm in double (low k are ill-conditioned), vectorised over k
  // by sweeping rows, in place, blocks of kBlock columns spread over the tasks.
  const int H = H_, W = W_;
  // The constant mode in x (k = 0) by two cumulative sums: flux d_{i+1/2} = sum_{j<=i} F(j,0);
  // z(i+1) = z(i) + flux. Computed first, from the untouched column, and written back after the
  // sweep over its block. Its free constant is the result's mean: every other DCT mode sums to 0
  // over a row, so the image mean is mean_i(z(i)) / sqrt(W) (orthonormal DCT), and subtracting
  // mean_i(z(i)) here gives the zero-mean solution without two more passes over the image.
  std::vector<float> z0(static_cast<size_t>(H));
  {
    std::vector<double> zc(static_cast<size_t>(H));
    double flux = 0, z = 0, sum = 0;
    for (int i = 0; i < H; ++i) {
      zc[static_cast<size_t>(i)] = z;
      sum += z;
      flux += F.at<float>(i, 0);
      z += flux;
    }
    const double mean = sum / H;
    for (int i = 0; i < H; ++i) z0[static_cast<size_t>(i)] = static_cast<float>(zc[static_cast<size_t>(i)] - mean);
  }
  const int blocks = (W + kBlock - 1) / kBlock;
  const int tasks = static_cast<int>(work_.size());
  cv::parallel_for_(cv::Range(0, tasks), [&](const cv::Range& tr) {
    for (int t = tr.start; t < tr.end; ++t) {
      double* cp = work_[static_cast<size_t>(t)].data();
      double* fp = cp + static_cast<size_t>(H) * kBlock;
      for (int blk = t; blk < blocks; blk += tasks) {
        const int k0 = blk * kBlock, n = std::min(W, k0 + kBlock) - k0;
        const double* lam = lambda_.data() + k0;
        for (int i = 0; i < H; ++i) {
          const float* frow = F.ptr<float>(i) + k0;
          double* cpi = cp + static_cast<size_t>(i) * n;
          double* fpi = fp + static_cast<size_t>(i) * n;
          const double base = (H == 1) ? 0.0 : ((i == 0 || i == H - 1) ? -1.0 : -2.0);
          if (i == 0) {
            for (int j = 0; j < n; ++j) {
              const double m = 1.0 / (base + lam[j]);
              cpi[j] = m;
              fpi[j] = frow[j] * m;
            }
          } else {
            const double* cpm = cpi - n;
            const double* fpm = fpi - n;
            for (int j = 0; j < n; ++j) {
              const double m = 1.0 / (base + lam[j] - cpm[j]);
              cpi[j] = m;
              fpi[j] = (frow[j] - fpm[j]) * m;
            }
          }
        }
        // Back substitution; fp(i) becomes z(i) in double, written over F in float.
        for (int i = H - 1; i >= 0; --i) {
          float* zrow = F.ptr<float>(i) + k0;
          const double* cpi = cp + static_cast<size_t>(i) * n;
          double* fpi = fp + static_cast<size_t>(i) * n;
          if (i < H - 1) {
            const double* znext = fpi + n;
            for (int j = 0; j < n; ++j) fpi[j] -= cpi[j] * znext[j];
          }
          for (int j = 0; j < n; ++j) zrow[j] = static_cast<float>(fpi[j]);
        }
        if (k0 == 0)
          for (int i = 0; i < H; ++i) F.at<float>(i, 0) = z0[static_cast<size_t>(i)];
      }
    }
  });
}

void NeumannPoissonSolver::solveInPlace(cv::Mat& buf) {
  if (buf.rows != H_ || buf.cols != W_ || buf.type() != CV_32FC1)
    throw InputError("solveNeumannPoisson", "buffer", "size or type differs from the solver's grid");
  dctRowsInPlace(buf, false, opencv_);  // F(i, k): x part diagonalised
  tridiagonalSweeps(buf);               // also sets the mean to 0 (through the k = 0 column)
  dctRowsInPlace(buf, true, opencv_);
}

}  // namespace detail

cv::Mat solveNeumannPoisson(const cv::Mat& f) {
  if (f.empty() || f.type() != CV_32FC1) throw InputError("solveNeumannPoisson", "f", "expected a non-empty CV_32FC1 image");
  cv::Mat out = f.clone();
  detail::NeumannPoissonSolver(f.rows, f.cols).solveInPlace(out);
  return out;
}

cv::Mat poissonDct(const cv::Mat& p, const cv::Mat& q) {
  if (p.empty() || p.type() != CV_32FC1 || q.size() != p.size() || q.type() != CV_32FC1)
    throw InputError("poissonDct", "p,q", "expected two CV_32FC1 gradient images of one size");
  const int H = p.rows, W = p.cols;
  // Divergence of the link targets: gx at (i, c+1/2) = (p(i,c) + p(i,c+1))/2, zero flux outside.
  // Computed into the one buffer that the solver then transforms in place and returns.
  cv::Mat f(H, W, CV_32F);
  cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      const float* pr = p.ptr<float>(i);
      const float* qr = q.ptr<float>(i);
      const float* qu = i > 0 ? q.ptr<float>(i - 1) : nullptr;
      const float* qd = i < H - 1 ? q.ptr<float>(i + 1) : nullptr;
      float* fr = f.ptr<float>(i);
      for (int c = 0; c < W; ++c) {
        const float gxr = c < W - 1 ? 0.5f * (pr[c] + pr[c + 1]) : 0.f;
        const float gxl = c > 0 ? 0.5f * (pr[c - 1] + pr[c]) : 0.f;
        const float gyd = qd ? 0.5f * (qr[c] + qd[c]) : 0.f;
        const float gyu = qu ? 0.5f * (qu[c] + qr[c]) : 0.f;
        fr[c] = (gxr - gxl) + (gyd - gyu);
      }
    }
  });
  detail::NeumannPoissonSolver(H, W).solveInPlace(f);
  return f;
}

}  // namespace md::height
