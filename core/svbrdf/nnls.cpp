#include "core/svbrdf/nnls.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <vector>
#include <cmath>

#include "core/util/error.hpp"

namespace md::svbrdf {
namespace {

// Lawson-Hanson on the normal equations. MatT/VecT are Eigen dynamic types, possibly with a fixed
// maximum size so that the small per-pixel problems never allocate.
template <typename MatT, typename VecT, typename GetG, typename GetC>
int lawsonHanson(int n, GetG g, GetC cvec, double* xOut, double tol, int maxIterations, bool* converged) {
  std::vector<char> passiveStore;
  char passiveSmall[32];
  char* passive = n <= 32 ? passiveSmall : (passiveStore.resize(n), passiveStore.data());
  std::vector<char> blockedStore;
  char blockedSmall[32];
  char* blocked = n <= 32 ? blockedSmall : (blockedStore.resize(n), blockedStore.data());
  std::vector<double> xs, ws, zs;
  double xSmall[32], wSmall[32], zSmall[32];
  double* x = n <= 32 ? xSmall : (xs.resize(n), xs.data());
  double* w = n <= 32 ? wSmall : (ws.resize(n), ws.data());
  double* z = n <= 32 ? zSmall : (zs.resize(n), zs.data());
  std::vector<int> idxStore;
  int idxSmall[32];
  int* idx = n <= 32 ? idxSmall : (idxStore.resize(n), idxStore.data());

  double cmax = 0, gmax = 0;
  for (int i = 0; i < n; ++i) {
    passive[i] = 0;
    blocked[i] = 0;
    x[i] = 0;
    cmax = std::max(cmax, std::abs(cvec(i)));
    gmax = std::max(gmax, std::abs(g(i, i)));
  }
  const double thr = tol * std::max(cmax, 1e-300);
  if (maxIterations <= 0) maxIterations = 3 * n + 10;
  auto gradient = [&]() {
    for (int i = 0; i < n; ++i) {
      double s = cvec(i);
      for (int j = 0; j < n; ++j)
        if (x[j] != 0) s -= g(i, j) * x[j];
      w[i] = s;
    }
  };
  gradient();
  int it = 0;
  *converged = true;
  while (true) {
    int jmax = -1;
    double best = thr;
    for (int i = 0; i < n; ++i)
      if (!passive[i] && !blocked[i] && w[i] > best) {
        best = w[i];
        jmax = i;
      }
    if (jmax < 0) break;
    if (++it > maxIterations) {
      *converged = false;
      break;
    }
    passive[jmax] = 1;
    bool first = true;
    while (true) {
      int m = 0;
      for (int i = 0; i < n; ++i)
        if (passive[i]) idx[m++] = i;
      if (m == 0) break;
      MatT Gp(m, m);
      VecT cp(m);
      for (int a = 0; a < m; ++a) {
        cp(a) = cvec(idx[a]);
        for (int b = 0; b < m; ++b) Gp(a, b) = g(idx[a], idx[b]);
      }
      // A tiny ridge relative to each diagonal keeps rank-deficient sub-problems solvable. Relative
      // to each unknown's own scale: columns may differ by many orders of magnitude (a diffuse
      // term beside a mirror lobe's NDF), and a ridge scaled by the largest diagonal would bias the
      // small ones (the basis update would then end above its starting error).
      for (int a = 0; a < m; ++a) Gp(a, a) += 1e-13 * std::max(Gp(a, a), 1e-20 * std::max(gmax, 1e-300));
      Eigen::LDLT<MatT> ldlt(Gp);
      VecT zp = ldlt.solve(cp);
      for (int i = 0; i < n; ++i) z[i] = 0;
      bool allPos = true;
      for (int a = 0; a < m; ++a) {
        z[idx[a]] = std::isfinite(zp(a)) ? zp(a) : 0.0;
        if (!(z[idx[a]] > 0)) allPos = false;
      }
      if (allPos) {
        for (int i = 0; i < n; ++i) x[i] = z[i];
        break;
      }
      if (first && !(z[jmax] > 0)) {
        // The entering variable cannot become positive (numerical degeneracy): block it.
        passive[jmax] = 0;
        blocked[jmax] = 1;
        break;
      }
      first = false;
      double alpha = 1.0;
      int leaving = -1;
      for (int a = 0; a < m; ++a) {
        const int i = idx[a];
        if (!(z[i] > 0)) {
          const double d = x[i] - z[i];
          const double ai = d > 0 ? x[i] / d : 0.0;
          if (leaving < 0 || ai < alpha) {
            alpha = ai;
            leaving = i;
          }
        }
      }
      alpha = std::clamp(alpha, 0.0, 1.0);
      for (int a = 0; a < m; ++a) {
        const int i = idx[a];
        x[i] += alpha * (z[i] - x[i]);
        if (i == leaving || x[i] <= 0) {
          x[i] = 0;
          passive[i] = 0;
        }
      }
    }
    if (!blocked[jmax]) std::fill(blocked, blocked + n, 0);
    gradient();
  }
  for (int i = 0; i < n; ++i) xOut[i] = std::max(0.0, x[i]);
  return it;
}

}  // namespace

NnlsResult nnlsGram(const Eigen::MatrixXd& G, const Eigen::VectorXd& c, double tol, int maxIterations) {
  if (G.rows() != G.cols() || G.rows() != c.size())
    throw InputError("nnlsGram", "G", "Gram matrix must be square and match the right-hand side");
  const int n = static_cast<int>(c.size());
  NnlsResult r;
  r.x = Eigen::VectorXd::Zero(n);
  if (n == 0) return r;
  r.iterations = lawsonHanson<Eigen::MatrixXd, Eigen::VectorXd>(
      n, [&](int i, int j) { return G(i, j); }, [&](int i) { return c(i); }, r.x.data(), tol, maxIterations,
      &r.converged);
  return r;
}

NnlsResult nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double tol, int maxIterations) {
  if (A.rows() != b.size()) throw InputError("nnls", "A", "rows of A must match the size of b");
  const Eigen::MatrixXd G = A.transpose() * A;
  const Eigen::VectorXd c = A.transpose() * b;
  return nnlsGram(G, c, tol, maxIterations);
}

int nnlsSmall(int K, const double* G, const double* c, double* x) {
  using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 16, 16>;
  using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 16, 1>;
  if (K == 1) {
    x[0] = G[0] > 0 ? std::max(0.0, c[0] / G[0]) : 0.0;
    return 1;
  }
  if (K > 16) throw InputError("nnlsSmall", "K", "at most 16 unknowns");
  bool conv = true;
  return lawsonHanson<SmallMat, SmallVec>(
      K, [&](int i, int j) { return G[i * K + j]; }, [&](int i) { return c[i]; }, x, 1e-12, 0, &conv);
}

}  // namespace md::svbrdf
