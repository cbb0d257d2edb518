#pragma once
// Adaptive exposure: the bracket of a light condition chosen from a metered preview frame.
//  * The shortest exposure puts the ROI's brightest pixel, metered on a preview in which no pixel
//    clips, at `headroom` of full scale: specular highlights, which carry the lobe's peak, are kept
//    (and far fewer than clip_fraction of the pixels clip). Only when the camera's shortest exposure
//    still clips is clipping accepted there.
//  * The longest exposure brings the dim lit parts (the `dark_quantile` of the pixels with signal)
//    to `target_snr` under the sensor's shot and read noise.
//  * In between, exposures are spaced geometrically, at most `step_ratio` apart, and there are at
//    most `max_exposures`; all lie within the camera's limits.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/util/json_util.hpp"

namespace md::capture {

struct AdaptiveExposureOptions {
  bool enabled = true;
  double clip_fraction = 0.001;  // the share of the ROI's pixels the shortest exposure may clip at most
  double headroom = 0.85;        // the brightest pixel sits at this share of full scale in the shortest
  double dark_quantile = 0.05;   // "the dark parts": this quantile of the pixels that have signal
  double target_snr = 30.0;      // ... reach this signal-to-noise ratio in the longest exposure
  double step_ratio = 8.0;       // neighbouring exposures differ by at most this factor
  int max_exposures = 4;
  double max_exposure_us = 100000.0;  // never longer (besides the camera's own limit)
  int max_previews = 6;          // metering frames per condition at most
  // Throws md::InputError naming the field.
  void validate() const;
  Json toJson() const;
};

struct SensorLimits {
  double full_scale_dn = 4095;   // largest raw code
  double black_level_dn = 0;
  double gain_e_per_dn = 1.0;
  double read_noise_dn = 2.0;
  double min_exposure_us = 1.0;  // the camera's limits
  double max_exposure_us = 1e7;
};

// What one preview frame says about its exposure.
struct Metering {
  double exposure_us = 0;
  double clipped_fraction = 0;   // ROI pixels at or above 98 % of full scale (any channel)
  double high_dn = 0;            // the brightest pixel's signal (above black), max over channels
  double dark_rate_dn_per_s = 0; // the dark_quantile of the lit pixels' signal, per second
  int lit_pixels = 0;            // pixels with signal above 5 read-noise sigmas
  Json toJson() const;
};

// Meters a raw frame (CV_16UC1 or CV_16UC3, or 8-bit) over `roi` (empty = whole frame).
Metering meterFrame(const cv::Mat& raw, double exposure_us, const cv::Rect& roi, const AdaptiveExposureOptions& o,
                    const SensorLimits& s);

// The next preview exposure when `m` clips too much (shorter) or has no usable signal (longer);
// 0 when `m` is good enough to choose a bracket from.
double nextPreviewExposure(const Metering& m, const AdaptiveExposureOptions& o, const SensorLimits& s);

// The bracket (ascending, µs) from a good metering.
std::vector<double> chooseBracket(const Metering& m, const AdaptiveExposureOptions& o, const SensorLimits& s);

}  // namespace md::capture
