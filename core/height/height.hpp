#pragma once
// Normal integration: normals (stage frame, unit, z toward the camera) -> height field in µm.
//
// Two methods (docs/normals-and-heights.md):
//  - Dct: the exact least-squares solution of the discrete gradient equations with Neumann
//    (free) boundaries, by a fast Poisson solver: a DCT-II along rows diagonalises the x part,
//    a tridiagonal (Thomas) solve along columns handles the y part exactly. O(N log N).
//  - Bni: bilateral normal integration (after Cao et al. 2022, orthographic case): every pixel has
//    one-sided forward and backward difference equations in x and y, weighted by a sigmoid of the
//    difference of their squared residuals, so a link across a depth discontinuity gets weight ~0.
//    Re-weighted least squares; each weighted solve is a matrix-free, multithreaded preconditioned
//    CG (bni.cpp) with the Dct Poisson solver as preconditioner, warm-started from the previous
//    iterate.
// Masks: only pixels with mask != 0 are integrated (links touching an outside pixel are dropped;
// outside pixels get height 0). With a mask, Dct solves the masked least-squares problem exactly by
// the same preconditioned CG (uniform weights), warm-started from the unmasked DCT solution.
#include <opencv2/core.hpp>
#include <string>

#include "core/util/progress.hpp"

namespace md::height {

enum class Method { Dct, Bni };
const char* methodName(Method m);
Method parseMethod(const std::string& s);  // "dct" | "bni"; throws InputError

struct IntegrateOptions {
  Method method = Method::Dct;
  double pitch_um = 0.62;    // pixel pitch on the sample
  cv::Mat mask;              // optional CV_8UC1, non-zero = integrate; empty = every pixel
  double max_slope = 50.0;   // |dz/dx| clamp for grazing normals (n_z -> 0)
  // Bni
  double bni_k = 10.0;           // sigmoid sharpness, 1/px^2 (residuals in pixel-height units)
  int bni_iterations = 20;       // re-weighting rounds (stops earlier when the energy settles)
  int cg_iterations = 3;         // CG iterations per weighted solve (warm-started)
  double cg_tolerance = 1e-5;    // relative residual at which a weighted solve stops early
  double bni_stop = 1e-4;        // stop when the relative energy change falls below this
  void validate() const;         // throws InputError naming the field
};

// Gradients of the height in pixel units (height measured in pixels of `pitch`):
// p = dz/dcol = -n_x/n_z, q = dz/drow = +n_y/n_z (rows grow toward -y). Non-finite normals or
// n_z <= 0 give 0 and are reported in `bad` (CV_8U, 255 = bad) when given.
void gradientsFromNormals(const cv::Mat& normals, double max_slope, cv::Mat& p, cv::Mat& q, cv::Mat* bad = nullptr);

// The exact Neumann least-squares integration of (p, q) (CV_32F, pixel units) over the full grid:
// minimises sum over neighbour links of (z_j - z_i - g_ij)^2 with g the mean of the two pixels'
// gradients. Returns CV_32F heights in pixel units with zero mean.
cv::Mat poissonDct(const cv::Mat& p, const cv::Mat& q);

// Solves the Poisson equation  lap(z) = f  (5-point, Neumann) for CV_32F f whose sum is ~0;
// zero-mean result. The building block of poissonDct and the CG preconditioner.
cv::Mat solveNeumannPoisson(const cv::Mat& f);

struct IntegrateReport {
  int iterations = 0;        // Bni re-weighting rounds done (0 for Dct)
  int cg_iterations = 0;     // total CG iterations
  double seconds = 0;
  int bad_normals = 0;       // normals that were not usable (set to a flat gradient)
  double relief_um = 0;      // max - min of the result inside the mask
};

// Normals (CV_32FC3) -> heights in µm (CV_32FC1, mean 0 inside the mask, 0 outside).
cv::Mat integrateNormals(const cv::Mat& normals, const IntegrateOptions& opt, IntegrateReport* report = nullptr,
                         const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

// Height error against ground truth (docs/metrics.md "height"): both maps are compared after
// removing the unknown constant offset (the mean difference over the mask); rms_um is the RMS of
// the remaining difference, relief_um the ground truth's max - min over the mask, rms_percent =
// 100 * rms_um / relief_um. Mask: non-zero = counted, empty = all.
struct HeightError {
  double rms_um = 0, relief_um = 0, rms_percent = 0, offset_um = 0;
  long long pixels = 0;
};
HeightError heightError(const cv::Mat& height_um, const cv::Mat& truth_um, const cv::Mat& mask = cv::Mat());

// Normals of a height field (µm) by central differences (for tests and the simulator-free checks).
cv::Mat normalsFromHeight(const cv::Mat& height_um, double pitch_um);

}  // namespace md::height
