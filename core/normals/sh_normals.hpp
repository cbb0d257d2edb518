#pragma once
// Initial normals from the SH pattern images: shape from specular reflection with a diffuse part
// (paper Section 4.1; docs/normals-and-heights.md).
//
// Per pixel the 16 SH responses are recombined from the pattern halves (I = s+ I+ - s- I-, scales
// from the plan). The model predicts each response as the weighted sum over the dome's ACTUAL LEDs,
// with the pixel's own light directions l_k(x), half vectors h_k and 1/r^2 falloff:
//   m_f = sum_k W_fk Phi_k falloff_k(x) [ a_d max(0, n.l_k) + a_s exp(-tan^2(theta_hk) / alpha^2) ],
// theta_hk = angle(n, h_k): a Lambertian lobe about n plus a specular lobe about the mirror
// direction r = 2(n.o)n - o (a lobe in the half-vector angle). Unknowns per pixel: n (2), the two
// amplitudes (linear: solved in closed form, non-negative, inside each evaluation) and the width
// alpha; Levenberg-Marquardt (hand-written, 3 parameters, forward differences) from starts given by
// band 1 (gradient illumination): the band-1 response is the lobe's mean direction.
//
// Cast shadows: given a relief (height_um), each LED's visibility at each pixel (ledVisibility) is
// part of the prediction, so shadowed LEDs drop out of the pixel's pattern sums; the session step
// takes the relief from the photometric-stereo normals by default (normals_session.hpp).
//
// Zenith hole: where the mirror direction falls in or near the hole, the SH responses are clamped
// (no LED there). Those pixels are re-fitted with the point-light images of the ring of LEDs around
// the hole as extra equations (a start at the response-weighted interpolation of the brightest ring
// LEDs' directions, i.e. the mirror vector the ring sees); then outliers (normals far from their
// neighbourhood's median with a poor fit) and failed pixels are replaced from their neighbours.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/normals/normals.hpp"
#include "core/rig/led_visibility.hpp"
#include "core/session/capture_plan.hpp"
#include "core/sh/sh.hpp"
#include "core/util/progress.hpp"

namespace md::normals {

struct ShOptions {
  int max_band = 3;
  int lm_iterations = 12;
  // Specular lobe width range (tan-space roughness). The upper bound keeps a wide "specular" lobe
  // about the mirror direction from standing in for the diffuse lobe about n: the two are nearly
  // alike in the 16 band-limited responses, and a diffuse pixel read as specular has half its tilt.
  double min_alpha = 0.02, max_alpha = 0.15;
  double max_tilt_deg = 72.0;
  bool stray_light = false;       // a third, unshadowed stray-light term in the model (free amplitude)
  bool hole_correction = true;
  double hole_margin_deg = 2.0;   // mirror directions within the hole's edge + this are flagged
  double ring_weight = 1.0;       // weight of the ring point-light equations against the SH block
  bool replace_outliers = true;
  double outlier_deg = 15.0;      // angle to the 5x5 median beyond which a poorly fitted normal is replaced
  double outlier_residual = 3.0;  // ... if its residual is above this multiple of the median residual
  int tile_rows = 64;
  void validate() const;
};

// Flags per pixel (ShResult::flags).
enum ShFlag : uint8_t { kShHole = 1, kShRingRefit = 2, kShOutlier = 4, kShFailed = 8 };

struct ShResult {
  cv::Mat normals;                         // CV_32FC3
  cv::Mat diffuse, specular, alpha, residual;  // CV_32F fitted parameters; residual relative to m_00
  cv::Mat flags;                           // CV_8U, ShFlag bits
  long long hole_pixels = 0, ring_refits = 0, outliers_replaced = 0, failed = 0;
  std::vector<std::string> warnings;
};

// The LEDs around the zenith hole: the innermost ring (polar angle within 2° of the smallest) and
// the hole's edge (polar angle, degrees) estimated half a ring spacing inside it. `hole_deg` is 0
// when the rig has an LED near the zenith (no hole).
struct HoleRing {
  double hole_deg = 0;
  double ring_polar_deg = 0;
  std::vector<int> leds;
};
HoleRing holeRing(const Rig& rig);

struct LobeParams {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double diffuse = 0, specular = 0, alpha = 0.1;
};
// The model's response of one pixel (at stage position x_mm) to each plan function, and to each LED
// alone (for the point-light rows). For tests and diagnostics.
Eigen::VectorXd predictShResponses(const Rig& rig, const std::vector<sh::PlanFunction>& functions,
                                   const Eigen::Vector3d& x_mm, const LobeParams& p);
double predictLedResponse(const Rig& rig, int led, const Eigen::Vector3d& x_mm, const LobeParams& p);

// Recombined SH responses of `roi` (gray, CV_32F per function, shIndex order).
std::vector<cv::Mat> recombineSh(const std::vector<sh::PlanFunction>& functions, const ImageReader& read,
                                 const cv::Rect& roi);

// The LEDs' cast-shadow visibility of a relief (core/rig/led_visibility.hpp), used by the
// shadow-aware SH model.
using md::LedVisibility;
using md::ledVisibility;

// The whole estimator. The plan must hold every SH half (InputError otherwise); the ring's point-light
// conditions are used when the plan has them (else a warning, and no ring refit).
// With `height_um` (CV_32F of `size`, optional), the model uses each pixel's 3-D position and the
// LEDs' cast-shadow visibility from that relief (ledVisibility): shadowed LEDs drop out of the
// pixel's predicted pattern responses.
ShResult shNormals(const Rig& rig, const CapturePlan& plan, const ImageReader& read, cv::Size size,
                   const ShOptions& opt = {}, const ProgressFn& progress = {}, const CancelToken* cancel = nullptr,
                   const cv::Mat& height_um = cv::Mat());

}  // namespace md::normals
