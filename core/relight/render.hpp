#pragma once
// Relighting: renders a fitted SVBRDF (bases, per-pixel weights, normals) under any light - a
// near-field point light in the stage frame (mm, with 1/r^2 falloff) or a directional light - and
// any orthographic view direction, with the image model of PIPELINE-NOTES / core/svbrdf/model.hpp:
//
//   L(x) = sum_k w_k(x) f_k(n(x), o, i(x)) * max(0, n(x).i(x)) * E(x)
//   E(x) = intensity_rgb * (reference_distance_mm / |p - x|)^2   (point)   or   intensity_rgb (directional)
//
// The render stays in the sample's texture space: pixel (c, r) of the output is pixel (c, r) of the
// maps, at stage position Rig::pixelPosition_mm(c, r) (height 0, or the given height map). A
// different view direction changes o for every pixel (orthographic) but does not re-project the
// image (no parallax from the height field; at the microscale the relief is tens of microns).
//
// The per-basis BRDF is pluggable (BasisBrdfFn), so the same renderer serves the fitted Nam et al.
// bases and the Cook-Torrance / Oren-Nayar baselines (core/baselines).
#include <Eigen/Core>
#include <functional>
#include <opencv2/core.hpp>

#include "core/rig/rig.hpp"
#include "core/svbrdf/model.hpp"

namespace md::relight {

struct RenderLight {
  enum class Kind { Point, Directional };
  Kind kind = Kind::Point;
  Eigen::Vector3d position_mm{0, 0, 40};  // Point: stage frame
  Eigen::Vector3d direction{0, 0, 1};      // Directional: unit vector toward the light
  Eigen::Vector3d intensity_rgb{1, 1, 1};
  double reference_distance_mm = 40.0;     // Point: irradiance = intensity at this distance

  // Light `index` of a rig (its model, position/direction, intensity and reference distance).
  static RenderLight fromRig(const Rig& rig, size_t index);
  // Throws InputError (where = `where`) for non-finite values, a zero direction, a point light
  // at or below the stage, or negative intensities.
  void validate(const std::string& where = "light") const;
  // Unit vector toward the light and irradiance factor (falloff) at `point_mm`.
  Eigen::Vector3d directionAt(const Eigen::Vector3d& point_mm) const;
  double falloffAt(const Eigen::Vector3d& point_mm) const;
};

// BRDF (RGB, 1/sr) of basis `k` for normal n, view o, light i.
using BasisBrdfFn = std::function<Eigen::Vector3d(int k, const Eigen::Vector3d& n, const Eigen::Vector3d& o,
                                                  const Eigen::Vector3d& i)>;

struct RenderOptions {
  Eigen::Vector3d view{0, 0, 1};  // unit vector from the sample toward the camera (orthographic)
  cv::Mat height_um;              // optional CV_32FC1 height map (µm) for the pixel positions
  cv::Rect roi;                   // optional: render only this part (output has the roi's size)
  // With height_um: cast shadows of the relief (the horizon sweep of core/rig/cast_shadows.hpp,
  // over the whole map, with the simulator's soft edge: visibility falls from 1 to 0 as the
  // occluder rises one sweep step's worth above the pixel). Without height_um it has no effect.
  bool cast_shadows = false;
};

// The cast-shadow visibility (CV_32FC1 in [0, 1], the maps' size) of `light` over the relief
// `height_um` on the pixel grid of `grid` (its pitch; width and height from the map).
cv::Mat castShadowVisibility(const cv::Mat& height_um, const Rig& grid, const RenderLight& light);

// Renders the weighted sum of K bases. `weights`: CV_32FC(K) (or CV_32FC1 for K = 1); `normals`:
// CV_32FC3; both of one size. `grid` gives the pixel pitch (its camera width/height are replaced
// by the maps' size, so tiled maps render over a correspondingly larger field). Output CV_32FC3.
cv::Mat renderWeighted(const cv::Mat& weights, const cv::Mat& normals, int K, const BasisBrdfFn& brdf,
                       const Rig& grid, const RenderLight& light, const RenderOptions& opt = {});

// The fitted SVBRDF with evalBasis.
cv::Mat render(const svbrdf::Svbrdf& s, const Rig& grid, const RenderLight& light, const RenderOptions& opt = {});

// Checks maps (sizes, channel counts, finite unit normals) and throws InputError naming `where`.
void validateSvbrdf(const svbrdf::Svbrdf& s, const std::string& where);

}  // namespace md::relight
