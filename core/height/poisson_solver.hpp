#pragma once
// Internal: the reusable Neumann Poisson solver behind poissonDct, solveNeumannPoisson and the
// CG preconditioner of the weighted solver (see height.hpp). Its work space is allocated once, so
// a preconditioner that runs it every CG iteration allocates (and page-faults) nothing per call.
#include <opencv2/core.hpp>
#include <vector>

namespace md::height::detail {

class NeumannPoissonSolver {
public:
  // opencv: transform with cv::dct even where FFTW is built in (benchmarks compare the two).
  NeumannPoissonSolver(int rows, int cols, bool opencv = false);
  // buf: rows x cols, CV_32FC1, continuous rows not required. On entry f (sum ~0), on exit the
  // zero-mean z with lap(z) = f (5-point, Neumann). Rows of buf are DCT-transformed in place.
  void solveInPlace(cv::Mat& buf);
  int rows() const { return H_; }
  int cols() const { return W_; }

private:
  void tridiagonalSweeps(cv::Mat& F);
  int H_ = 0, W_ = 0;
  bool opencv_ = false;
  std::vector<double> lambda_;             // eigenvalues of the x second difference, per DCT index
  std::vector<std::vector<double>> work_;  // per column-block task: forward-sweep factors and values
};

// Row-wise orthonormal DCT-II (or its inverse) of a CV_32FC1 matrix in place, rows split over
// threads: FFTW's REDFT10/REDFT01 where built with it (dctUsesFftw), else (or with `opencv`) cv::dct.
void dctRowsInPlace(cv::Mat& m, bool inverse, bool opencv = false);
bool dctUsesFftw();

}  // namespace md::height::detail
