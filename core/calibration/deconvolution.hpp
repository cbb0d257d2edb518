#pragma once
// Richardson-Lucy deconvolution with a Gaussian PSF per colour channel, the PSF that
// measureSlantedEdge fits (docs/calibration.md).
#include <array>
#include <opencv2/core.hpp>

namespace md::calibration {

// Deconvolves a linear image (CV_32FC1 or CV_32FC3, RGB) with an isotropic Gaussian PSF of
// sigma_px_rgb[c] pixels in channel c (a grey image uses sigma_px_rgb[0]; a sigma of 0 leaves the
// channel as it is), for `iterations` multiplicative Richardson-Lucy updates started from the image.
// Negative values are treated as 0 (the method is for non-negative intensities); borders are
// mirrored. Returns CV_32F with the input's channels. Throws md::InputError for an empty or
// non-finite image, a negative or non-finite sigma or fewer than one iteration.
cv::Mat deconvolveRichardsonLucy(const cv::Mat& image, const std::array<double, 3>& sigma_px_rgb, int iterations);

}  // namespace md::calibration
