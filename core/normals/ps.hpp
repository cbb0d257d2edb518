#pragma once
// Robust Lambertian photometric stereo from the point-light images (docs/normals-and-heights.md).
// Per pixel: I_k = rho * Phi_k * falloff_k(x) * (n . l_k(x)), solved as least squares on b = rho n
// over the lights that are neither shadowed (darkest fraction, or n.l <= 0 for the current
// estimate) nor highlights (brightest fraction, or residual outliers by a robust scale), re-fitted
// a few times. Near-field point lights use each pixel's own light directions and 1/r^2 falloff at
// its 3-D position (stage plane first; with near_field_passes = 2 the normals are integrated to
// heights and the pixels' positions updated); directional rigs (other domes, DiLiGenT) use the
// lights' directions. Albedo is per channel, from the same lights with the fitted normal.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/normals/normals.hpp"
#include "core/util/progress.hpp"

namespace md::normals {

struct PsOptions {
  double dark_fraction = 0.25;    // darkest (relative to the light's power) fraction left out first
  double bright_fraction = 0.10;  // brightest fraction left out first (highlights)
  int refits = 3;                 // re-selection rounds after the first fit
  double outlier_scale = 2.5;     // residual > outlier_scale * robust sigma -> out (highlights)
  int min_lights = 4;             // fewer usable lights -> the pixel fails (normal 0,0,1, albedo 0)
  int near_field_passes = 1;      // 2: re-solve at the integrated heights (point rigs only)
  int tile_rows = 64;             // rows read at a time (memory ~ lights x tile)
  // The dome's stray light (Rig::strayIrradiance, paper Section 3.2) as a fourth, non-negative
  // unknown: I_k = b . s_k + a t_k. Unmodelled, this normal-independent light pulls the normals of
  // slopes toward the zenith (docs/normals-and-heights.md).
  bool stray_light = false;
  double stray_zenith = 0.10, stray_grazing = 0.027;
  // Glossy pixels: where the Lambertian fit's relative residual (PsResult::residual) exceeds this,
  // the pixel does not behave like a Lambertian surface (a conductor's lobe, a highlight over a dark
  // base) and its normal is the specular lobe's centre instead (specularNormal); 0 = Lambertian
  // normals everywhere.
  double glossy_residual = 0.2;
  void validate() const;          // InputError naming the field
};

struct PsResult {
  cv::Mat normals;   // CV_32FC3
  cv::Mat albedo;    // CV_32FC3 (RGB albedo x the rig's radiometric scale)
  cv::Mat lights_used;  // CV_16U: lights in the final fit
  // CV_32F: RMS residual of the Lambertian fit over the lights used, relative to their mean value
  // (how well the pixel behaves like a Lambertian surface on those lights; 1 where it failed)
  cv::Mat residual;
  long long failed = 0;  // pixels without enough usable lights
  long long glossy = 0;  // pixels whose normal is the specular lobe's centre (PsOptions::glossy_residual)
};

// One pixel (exposed for tests): values[k] of light k with unit-power direction vectors s_k
// (3 x K: Phi_k falloff_k l_k). Returns false when too few lights are usable.
// With `t` (the stray light's response per light, or null) the fit has the fourth unknown `a`.
bool solvePixelLambertian(const Eigen::VectorXf& values, const Eigen::Matrix3Xf& s, const PsOptions& opt,
                          Eigen::Vector3f& b, std::vector<uint8_t>& used, const Eigen::VectorXf* t = nullptr,
                          float* a = nullptr);

// The normal of a glossy pixel as the centre of its specular lobe, seen by an orthographic camera
// looking down (0, 0, 1): the half-vectors h_k of the lights brighter than half the brightest
// (brightness relative to each light's power, values[k] / |s_k|; at least the three brightest, below
// which the level drops to half the third's), averaged with the brightness above
// that level as the weight, then refined by a least-squares paraboloid fitted to the logarithm of the
// brightness over the half-vectors' slopes (the peak of a lobe sampled unevenly by the dome), kept
// only where the paraboloid is concave and its peak lies within the bright lights' half-vectors.
// False when fewer than 3 lights are bright.
bool specularNormal(const Eigen::VectorXf& values, const Eigen::Matrix3Xf& s, Eigen::Vector3f& n);

// `leds[i]` is the rig light of condition `conditions[i]`. `height_um` (optional, CV_32F) gives the
// pixels' heights for the near-field geometry. Throws InputError for mismatched inputs.
PsResult photometricStereo(const Rig& rig, const std::vector<int>& leds, const std::vector<std::string>& conditions,
                           const ImageReader& read, cv::Size size, const PsOptions& opt = {},
                           const cv::Mat& height_um = cv::Mat(), const ProgressFn& progress = {},
                           const CancelToken* cancel = nullptr);

}  // namespace md::normals
