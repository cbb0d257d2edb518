#pragma once
// Richardson-Lucy deconvolution with a Gaussian PSF per colour channel, the PSF that
// measureSlantedEdge fits (docs/calibration.md), plain or with total-variation regularisation
// (RL-TV, Dey et al. 2006), which bounds the ringing at edges.
#include <array>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <string>

namespace md::calibration {

struct DeconvolutionOptions {
  // Gaussian PSF sigma per channel (R, G, B) in pixels; a grey image uses [0]; 0 leaves a channel.
  std::array<double, 3> sigma_px{0, 0, 0};
  int iterations = 30;
  // lambda of RL-TV: u <- u * G(d / G(u)) / (1 - lambda * div(grad u / |grad u|)). Dimensionless (the
  // term is the same for any scale of the image); 0 is plain Richardson-Lucy (Dey et al. use 0.002;
  // 0.005 halves the edge overshoot of plain RL at 30 iterations and sharpens more, docs/calibration.md);
  // must be below 0.25 (the discrete divergence of unit vectors is at most 4 in magnitude).
  double tv_weight = 0.005;

  void validate() const;  // throws md::InputError
  nlohmann::json toJson() const;  // sigma_px {r, g, b}, iterations, tv_weight, method
};

// Deconvolves a linear image (CV_32FC1 or CV_32FC3, RGB) for `iterations` multiplicative updates
// started from the image. Negative values are treated as 0 (the method is for non-negative
// intensities); borders are mirrored. Returns CV_32F with the input's channels. Throws
// md::InputError for an empty or non-finite image or invalid options.
cv::Mat deconvolve(const cv::Mat& image, const DeconvolutionOptions& opt);

// Plain Richardson-Lucy (tv_weight 0): deconvolve(image, {sigma_px_rgb, iterations, 0}).
cv::Mat deconvolveRichardsonLucy(const cv::Mat& image, const std::array<double, 3>& sigma_px_rgb, int iterations);

// The PSF sigmas (R, G, B, px) from a JSON document: the report of `microdome calibrate mtf --json`
// (member psf_sigma_px {lum, r, g, b}; a grey image's report has only lum, which then serves all
// three channels), or a document whose "resolution" section, or a calibration file whose
// sections.resolution, holds psf_sigma_px (as that object or as [r, g, b]). `source` names the
// document in errors. Throws md::InputError when there is no PSF or a sigma is not a number in
// [0, 20] px. readPsfSigmaFile reads a file, or a calibration folder's calibration.json.
std::array<double, 3> psfSigmaFromJson(const nlohmann::json& doc, const std::string& source);
std::array<double, 3> readPsfSigmaFile(const std::filesystem::path& path);

}  // namespace md::calibration
