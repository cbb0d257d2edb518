#pragma once
// Focus measures of a grey image over a region (docs/focus.md): Tenengrad (Sobel gradient energy),
// variance of the Laplacian and Brenner (squared differences two pixels apart). Each is computed on
// a variance-stabilised, highlight-clipped and lightly smoothed copy of the region, and normalised
// by its mean brightness, so that sensor noise, glints and the exposure weigh little.
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace md::focus {

enum class Measure { Tenengrad, Laplacian, Brenner };
const char* measureName(Measure m);                         // "tenengrad", "laplacian", "brenner"
std::optional<Measure> parseMeasure(const std::string& s);  // the names above
std::vector<Measure> allMeasures();

struct MeasureOptions {
  bool stabilise = true;         // square root of the intensities (shot noise becomes uniform)
  double clip_percentile = 99.0; // intensities above this percentile of the region are clipped (glints); >= 100: none
  double smooth_sigma_px = 1.0;  // Gaussian pre-smoothing against pixel noise (0 = none)
};

// `grey`: CV_32FC1 / CV_8UC1 / CV_16UC1, any scale; `roi` empty = the whole image (clipped to it).
// Larger is sharper. Throws md::InputError for an empty image or a region outside it.
double focusMeasure(const cv::Mat& grey, Measure m, cv::Rect roi = {}, const MeasureOptions& opt = {});

}  // namespace md::focus
