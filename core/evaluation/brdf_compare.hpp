#pragma once
// Comparisons with the simulator's ground truth (docs/evaluation.md):
//  - matching fitted bases to the true materials by their weight maps (optimal one-to-one
//    assignment maximising the pixels whose largest weight is the matched basis),
//  - BRDF error over a fixed set of in-plane and out-of-plane directions, and along the
//    "135 degree slice" of the paper's Fig. 10,
//  - the normal deviation (roughness) of a normal map and the linear fit (R^2) across samples.
// All BRDF comparisons are in the local frame (normal = +z).
#include <Eigen/Core>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "core/util/json_util.hpp"

namespace md::eval {

// BRDF in the local frame (n = z): view o, light i (unit vectors) -> RGB (1/sr).
using LocalBrdf = std::function<Eigen::Vector3d(const Eigen::Vector3d& o, const Eigen::Vector3d& i)>;

// ---- matching bases to materials ----
struct Matching {
  std::vector<int> basis_to_material;   // -1 = unmatched
  std::vector<int> material_to_basis;   // -1 = unmatched
  cv::Mat overlap;                      // CV_64F K x M: pixels with argmax basis k and true id m
  double agreement = 0;                 // fraction of pixels whose argmax basis is matched to their id
  double agreement_majority = 0;        // same with each basis mapped to its majority material
  long long pixels = 0;
};
// `weights` CV_32FC(K) (or C1), `ids` CV_8UC1 with values < M, optional mask CV_8UC1.
// The assignment is exact (dynamic programming over subsets) for min(K, M) <= 12, greedy beyond.
Matching matchBasesToMaterials(const cv::Mat& weights, const cv::Mat& ids, int M, const cv::Mat& mask = cv::Mat());

// Mean of each weight channel over the pixels of each material: CV_64F K x M.
cv::Mat meanWeightsPerMaterial(const cv::Mat& weights, const cv::Mat& ids, int M, const cv::Mat& mask = cv::Mat());

// ---- BRDF errors ----
struct DirectionPair {
  Eigen::Vector3d o, i;
};
// The comparison set: theta_i, theta_o in {0, 10, ..., 70} degrees, relative azimuth
// phi in {0, 45, 90, 135, 180} degrees (phi = 180: in the plane of incidence, forward), duplicates
// at theta = 0 removed.
const std::vector<DirectionPair>& comparisonDirections();

// sqrt( sum |est - truth|^2 / sum |truth|^2 ) over the pairs and the channels in `channels`
// (0 = R, 1 = G, 2 = B; empty = all three).
double relativeRmsError(const LocalBrdf& est, const LocalBrdf& truth, const std::vector<DirectionPair>& pairs,
                        const std::vector<int>& channels = {});

// The 135 degree slice (Fig. 10): the light at theta_i = 45 degrees in the x-z plane,
// i = (-sin 45, 0, cos 45); the view sweeps that plane, o(t) = (sin t, 0, cos t) for
// t = -80 .. 80 degrees in 1 degree steps. Measured from the surface on the light's side the view
// angle is 90 + t, so the mirror direction (t = 45) sits at 135 degrees.
struct SliceSpec {
  double theta_i_deg = 45;
  double from_deg = -80, to_deg = 80, step_deg = 1;
  int channel = 1;  // green, like the paper's figure
};
std::vector<DirectionPair> slicePairs(const SliceSpec& spec = {});
// One channel of a BRDF along the slice.
std::vector<double> sliceValues(const LocalBrdf& f, const SliceSpec& spec = {});
// Relative RMS error along the slice (the experiment's figure of merit) and the RMS of the
// difference of log10(f + eps), eps = 1e-3 (a secondary, shape-oriented figure).
// Also the relative RMS over two parts of the slice: views within 10 degrees of the normal
// (`central`: theta_h and theta_d close to the theta_h = theta_d a flat pixel shows the dome's fixed
// camera, which the fit observes) and views beyond 20 degrees on the mirror side
// (`mirror_side`: theta_d 32-62 degrees with theta_h 0-18 degrees, a combination the dome never shows a
// near-flat pixel, so the model extrapolates there). docs/evaluation.md
struct SliceError {
  double relative_rms = 0;
  double log_rms = 0;
  double central_relative_rms = 0;
  double mirror_side_relative_rms = 0;
};
SliceError sliceError(const LocalBrdf& est, const LocalBrdf& truth, const SliceSpec& spec = {});

// ---- roughness ----
// Normal deviation (degrees): the RMS over the valid pixels of the angle between each normal and
// the mean normal (the normalised sum of the normals). Pixels with non-finite or zero normals, or
// masked out, are left out.
double normalDeviationDeg(const cv::Mat& normals, const cv::Mat& mask = cv::Mat());

struct LinearFit {
  double slope = 0, intercept = 0, r2 = 0;
  int n = 0;
};
// Least-squares line y = slope x + intercept and its coefficient of determination.
LinearFit linearFit(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace md::eval
