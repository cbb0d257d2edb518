#pragma once
// Focus planes for tall samples (docs/focus.md, "Tall samples in the capture"): the few stage Z
// planes that a sample needs, chosen from an all-on focus stack's depth map and the rig's depth of
// field, and the per-pixel blend that keeps each pixel's in-focus plane.
//
// A pixel whose in-focus Z lies within half the depth of field of a plane is sharp there, so planes
// one depth of field apart cover the measured depth range [lo, hi] (robust percentiles of the depth
// map over its confident pixels) with n = ceil((hi - lo) / DoF) planes, at most `max_planes`; they sit
// at the middles of n equal parts of the range. Each pixel takes the plane nearest its depth; the
// one-hot masks are smoothed by a small Gaussian so that plane boundaries do not alias, and a plane
// without a valid exposure at a pixel gives way to the others there.
#include <opencv2/core.hpp>
#include <vector>

#include "core/util/json_util.hpp"

namespace md::focus {

struct PlaneChoiceOptions {
  double depth_of_field_um = 50;
  int max_planes = 5;
  double low_percentile = 1, high_percentile = 99;  // of the depth over the confident pixels
  double min_confidence = 0.5;    // pixels below it are left out of the range (unless too few remain)
  void validate() const;          // md::InputError naming the field
};

struct PlaneChoice {
  std::vector<double> planes_um;  // ascending
  double depth_lo_um = 0, depth_hi_um = 0;
  int needed = 1;                 // planes the range needs at one DoF apart (before max_planes)
  double spacing_um = 0;          // between neighbouring planes (0 for one plane)
  double covered_fraction = 1;    // pixels whose depth lies within DoF/2 of a plane
  Json toJson() const;
};

// `depth_um` CV_32F (stage Z where each pixel is sharpest), `confidence` CV_32F in [0, 1] or empty.
PlaneChoice choosePlanes(const cv::Mat& depth_um, const cv::Mat& confidence, const PlaneChoiceOptions& o);

// Per plane a CV_32F weight image (summing to 1 per pixel): the nearest plane to the pixel's depth,
// its masks smoothed by a Gaussian of `smooth_px` (0: hard selection).
std::vector<cv::Mat> planeWeights(const cv::Mat& depth_um, const std::vector<double>& planes_um, double smooth_px = 1.0);

// The weighted sum of the planes' images (CV_32FC1/C3, same size) over the planes valid at each pixel.
// `valid` per plane (CV_8U, > 0 where the plane's image is valid, e.g. an HDR merge's valid exposures)
// may be empty. Where the valid planes weigh under 0.01 (the pixel's own plane is not valid), the valid
// plane nearest to its own is taken; where no plane is valid, the weighted sum of all, and `invalid`
// (optional out, CV_8U) is 255 there.
cv::Mat blendPlanes(const std::vector<cv::Mat>& images, const std::vector<cv::Mat>& weights,
                    const std::vector<cv::Mat>& valid = {}, cv::Mat* invalid = nullptr);

}  // namespace md::focus
