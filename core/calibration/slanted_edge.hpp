#pragma once
// Resolution from a slanted edge: the ISO 12233 edge-SFR method in the form of Burns' sfrmat3
// (docs/calibration.md). Per channel (R, G, B and a luminance record, or the one channel of a grey
// image): the edge located row by row by the centroid of the windowed row derivative, a straight-line
// fit, the pixels projected along the edge into 4x oversampled bins across it (the ESF), its
// derivative (the LSF), a Hamming window, the DFT and sfrmat's correction for the derivative filter.
// Frequencies are in cycles per pixel measured across the edge. On top of sfrmat: MTF50, a Gaussian
// PSF fitted to each LSF and the Sparrow limit of that Gaussian.
#include <array>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace md::calibration {

struct SlantedEdgeOptions {
  std::optional<cv::Rect> roi;  // pixels of the image; the whole image without one
  double pitch_um = 0;          // sampling pitch (µm per pixel); 0 leaves the µm figures out
  std::array<double, 3> luminance_weights{0.213, 0.715, 0.072};  // sfrmat3's BT.709 weights
  int oversampling = 4;         // bins per pixel across the edge (sfrmat: 4)
  // The edge's angle from the nearer image axis must lie in this range (degrees). Below it the rows
  // do not sample enough phases of the edge; above it the 4x bins fill unevenly.
  double min_angle_deg = 2.0;
  double max_angle_deg = 20.0;
};

// A Gaussian fitted to one line-spread function (sigma across the edge).
struct GaussianPsf {
  double sigma_px = 0;
  double centre_px = 0;   // across the edge, in the ESF's coordinate
  double amplitude = 0;   // the step height of the edge
  double rms_residual = 0;
};

struct ChannelResponse {
  std::string name;          // "r", "g", "b", "lum" (a grey image has only "lum")
  std::vector<double> mtf;   // one value per SlantedEdgeResult::frequency
  std::optional<double> mtf50;  // cycles/pixel; empty when the MTF stays above 0.5 up to 1.1x Nyquist
  std::vector<double> esf;   // oversampled edge-spread function, spacing SlantedEdgeResult::esf_spacing_px
  std::vector<double> lsf;   // its derivative (before the window)
  GaussianPsf psf;
  double edge_slope = 0;     // columns per row of the fitted edge (after the rotation for horizontal edges)
  double edge_offset = 0;    // its column at row 0
};

struct SlantedEdgeResult {
  std::vector<double> frequency;         // cycles/pixel, 0 up to about 1
  std::vector<ChannelResponse> channels;  // r, g, b, lum; or lum alone
  double edge_angle_deg = 0;             // from the nearer image axis
  bool horizontal_edge = false;          // the edge runs along the rows (the ROI was turned by 90°)
  cv::Rect roi;                          // the part of the image that was measured
  int rows_used = 0;                     // lines kept: a whole number of phase cycles (ISO 12233)
  double esf_spacing_px = 0;             // bin spacing across the edge (sfrmat's del2)
  double pitch_um = 0;
  double edge_contrast = 0;              // |left - right| / (left + right), sfrmat's test
  std::vector<std::string> warnings;

  const ChannelResponse& channel(const std::string& name) const;  // throws std::out_of_range
  // 2 sigma of the channel's Gaussian PSF (the separation at which two Gaussians' sum has a flat
  // middle), in pixels; times pitch_um for µm.
  double sparrowPx(const std::string& name) const;
};

// Measures a CV_8U/16U/32F image of 1 or 3 channels (RGB order). Values are used as they are (like
// sfrmat without an OECF table): give linear data for a physical PSF. `source` names the image in
// errors. Throws md::InputError for a ROI outside the image, a ROI without an edge, or an edge whose
// angle is outside [min_angle_deg, max_angle_deg] (the message gives the measured angle).
SlantedEdgeResult measureSlantedEdge(const cv::Mat& image, const SlantedEdgeOptions& opt = {},
                                     const std::string& source = "image");

// Reads the file (OpenEXR through core/image, else OpenCV imgcodecs) and measures it; errors name it.
SlantedEdgeResult measureSlantedEdgeFile(const std::filesystem::path& path, const SlantedEdgeOptions& opt = {});

// The first frequency where `mtf` falls below `level`, linearly interpolated (sfrmat's findfreq);
// searched up to `max_frequency`.
std::optional<double> frequencyAtLevel(const std::vector<double>& frequency, const std::vector<double>& mtf,
                                       double level, double max_frequency);

// Fits a Gaussian step derivative to an LSF made by sfrmat's 3-tap derivative of an ESF binned at
// `spacing_px` (the model includes that filter and the bin width, so sigma is the edge's own blur).
GaussianPsf fitGaussianLsf(const std::vector<double>& lsf, double spacing_px);

// The report of `microdome calibrate mtf --json` (docs/calibration.md).
nlohmann::json toJson(const SlantedEdgeResult& r);

}  // namespace md::calibration
