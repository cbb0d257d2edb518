#pragma once
// The LEDs' cast-shadow visibility over a relief, one bit per (pixel, LED): the SH normals' shadow-
// aware model and the SVBRDF fit's exclusion of cast-shadowed observations both use it. The sweep
// itself is core/rig/cast_shadows.hpp (shared with the simulator's soft shadows).
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "core/rig/rig.hpp"

namespace md {

// Cast-shadow visibility of every LED at every pixel of a height field (µm, CV_32F, the camera's
// grid), one bit per (pixel, LED). Per LED a sweep away from the light carries the highest
// "horizon" M(p) = max over the ray toward the light of (h(q) - |q - p| tan e(p)), e(p) the LED's
// elevation seen from p (near field: from p's own 3-D position); p is lit when h(p) >= M(p) - tol.
struct LedVisibility {
  cv::Size size;
  int leds = 0, words = 0;
  int swept = 0;  // the LEDs that needed a sweep (the others stand above every slope of the relief)
  std::vector<uint64_t> bits;
  bool visible(int row, int col, int led) const {
    return (bits[(static_cast<size_t>(row) * static_cast<size_t>(size.width) + static_cast<size_t>(col)) * static_cast<size_t>(words) +
                 static_cast<size_t>(led >> 6)] >> (led & 63)) & 1u;
  }
};
// `elevation_margin_deg` > 0 lowers every LED by that angle first: a bit then says the LED stands at
// least that far above the pixel's horizon (LEDs lower than the margin are never set).
LedVisibility ledVisibility(const Rig& rig, const cv::Mat& height_um, double tol_um = 0.05, double elevation_margin_deg = 0.0);

// Both maps of one relief in one sweep per LED: `lit` as ledVisibility(rig, h, tol) and, when
// `elevation_margin_deg` > 0, `clear` as ledVisibility(rig, h, tol, elevation_margin_deg) (else empty).
// The SVBRDF fit's cast shadows with the ratio test near the horizon need both.
struct LedVisibilityMaps {
  LedVisibility lit, clear;
};
LedVisibilityMaps ledVisibilityMaps(const Rig& rig, const cv::Mat& height_um, double tol_um, double elevation_margin_deg);

}  // namespace md
