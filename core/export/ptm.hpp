#pragma once
// Polynomial texture maps (Malzbender et al. 2001; HP Labs' PTM format 1.2): the PTM_FORMAT_LRGB
// and PTM_FORMAT_RGB variants without compression, as RTIViewer opens them.
//
// File: the lines "PTM_1.2", "PTM_FORMAT_LRGB" (or _RGB), width, height, six scales, six integer
// biases; then the coefficients as bytes, rows from the BOTTOM of the image up: LRGB: 6 bytes a0..a5
// per pixel, then 3 bytes R, G, B per pixel; RGB: three planes (R, G, B) of 6 bytes per pixel.
// A coefficient is a_i = (byte - bias_i) * scale_i, and at light (lu, lv) (the light direction's
// components along the image's x (right) and y (up))
//   L(lu, lv) = a0 lu^2 + a1 lv^2 + a2 lu lv + a3 lu + a4 lv + a5        (0..255)
// LRGB shows R,G,B * L / 255; RGB shows each channel's own L.
#include <array>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "core/rig/rig.hpp"
#include "core/svbrdf/model.hpp"

namespace md::rti {

struct Ptm {
  enum class Kind { Lrgb, Rgb };
  Kind kind = Kind::Lrgb;
  int width = 0, height = 0;
  // LRGB: one CV_32FC(6) image of the luminance coefficients; RGB: three (R, G, B). Rows top-down,
  // values a_i (after scale and bias when read from a file).
  std::vector<cv::Mat> coeffs;
  cv::Mat rgb;  // LRGB: CV_8UC3, R, G, B, rows top-down
  std::array<double, 6> scale{}, bias{};  // as read (or as written by writePtm)
};

// Reads a PTM_1.2 (or PTM_1.1) LRGB or RGB file. InputError naming the file and what is wrong
// (the version line, an unsupported format such as JPEG compression, a short header, a truncated
// payload); IoError when it cannot be read.
Ptm readPtm(const std::filesystem::path& path);
// Writes `ptm` as PTM_1.2, quantising each coefficient with its own scale and bias over the image
// (fills ptm.scale / ptm.bias). IoError naming the path.
void writePtm(const std::filesystem::path& path, Ptm& ptm);
// The colour the viewer shows at light (lu, lv), in [0, 1] per channel (not clamped), CV_32FC3 RGB.
cv::Mat evaluatePtm(const Ptm& ptm, double lu, double lv);

// An LRGB PTM fitted to the fit rendered under `lights` (unit directions toward the light, stage
// frame, z > 0) by least squares per pixel: colour = the mean over the lights of the render with
// its largest channel at 255; luminance (Rec. 709 weights of the linear render) times one exposure
// for the whole image that puts the 99.5th percentile of the head-on picture at 0.9 (linear values,
// no sRGB curve). `exposure` receives that factor (display value = exposure x render).
Ptm fitLrgbPtm(const svbrdf::Svbrdf& fit, const Rig& grid, const std::vector<cv::Vec3d>& lights, double* exposure = nullptr,
               const std::function<void(int done, int total)>& progress = {});
// `n` directions spread over the hemisphere above `min_elevation_deg` (a Fibonacci spiral).
std::vector<cv::Vec3d> hemisphereLights(int n, double min_elevation_deg = 10.0);

}  // namespace md::rti

namespace md::rti {

// RTI files with hemispherical harmonics (RTIBuilder's HSH `.rti`, type 3, as RTIViewer opens
// them): comment lines starting with '#', then the lines "3", "W H bands", "terms basis_type
// element_size" (terms 1, 4, 9 or 16: orders 1 to 4; element size 1), `terms` little-endian float32
// scales and `terms` biases, then per pixel (top row first) per band `terms` bytes; a coefficient
// is byte / 255 * scale + bias, and a band's value at light (theta, phi) (polar angle from the
// image's normal, azimuth from its x axis toward y) is sum_k c_k H_k(theta, phi) in 0..1, with the
// hemispherical harmonics H_k of Gautron et al. 2004 (orthonormal over the upper hemisphere).
struct Hsh {
  int width = 0, height = 0, bands = 0, terms = 0;
  std::vector<cv::Mat> coeffs;  // one CV_32FC(terms) image per band, rows top-down
};
// Reads an HSH .rti; InputError naming the file and what is wrong, IoError when it cannot be read.
Hsh readHsh(const std::filesystem::path& path);
// H_0 .. H_{terms-1} at a light (unit vector toward it, z along the image normal; z <= 0 gives
// the horizon).
std::vector<double> hshBasis(int terms, const cv::Vec3d& light);
// The image at a light: CV_32FC3 for three bands (grey bands repeated), values not clamped.
cv::Mat evaluateHsh(const Hsh& h, const cv::Vec3d& light);

}  // namespace md::rti
