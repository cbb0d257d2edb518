#pragma once
// Enhancement modes for reading worn coins and faded prints, after the RTI viewers' (RTIViewer:
// specular enhancement, diffuse gain, unsharp masking), applied to a fitted SVBRDF or to its render.
// Each is a plain function over OpenCV images; the Relight view (widgets/relightview) combines them
// with the interactive cache (interactive.hpp).
#include <opencv2/core.hpp>

#include "core/svbrdf/model.hpp"

namespace md::relight {

// Specular enhancement: basis `basis` (or every basis for -1) becomes a strong, mirror-like lobe.
// Its NDF is sharpened (relight::editNdf with theta scale 1 / sharpen, projected integral kept, so
// the peak rises by about sharpen^2), its specular weight multiplied by `specular_gain` (at least
// `min_specular`: a matte basis gets a lobe of that weight, on a Beckmann NDF of slope RMS 0.2
// before sharpening), its Fresnel colour set to white and its diffuse albedo multiplied by
// `diffuse_scale`. InputError naming "specular enhancement" for a basis out of range or a
// non-positive sharpen / gain, or a diffuse_scale outside [0, 1].
struct SpecularEnhancement {
  int basis = -1;
  double sharpen = 3.0;
  double specular_gain = 3.0;
  double min_specular = 0.5;
  double diffuse_scale = 0.3;
};
svbrdf::Svbrdf specularEnhance(const svbrdf::Svbrdf& s, const SpecularEnhancement& opt);

// Unsharp masking of luminance: Y' = Y + amount (Y - G_sigma * Y) with Y the Rec. 709 luminance of
// linear RGB and G_sigma a Gaussian blur (cv::GaussianBlur, sigma in pixels, reflected borders);
// each pixel's RGB is scaled by Y' / Y (a black pixel gets the grey Y'), negative Y' clamps to 0.
// CV_32FC3 in and out.
cv::Mat unsharpLuminance(const cv::Mat& rgb, double sigma_px, double amount);

// Unsharp masking of normals: n' = normalize(n + amount (n - G_sigma * n)), kept above the
// horizon (n'.z >= 0.05). CV_32FC3 unit normals in and out; zero normals stay zero.
cv::Mat unsharpNormals(const cv::Mat& normals, double sigma_px, double amount);

// Diffuse gain on normals: in slope space (p, q) = (-n.x / n.z, -n.y / n.z), a pixel's deviation
// from the local mean slope (G_sigma * p, G_sigma * q) is multiplied by `gain`:
// p' = mean + gain (p - mean). A flat or uniformly tilted field is left as it is.
cv::Mat diffuseGainNormals(const cv::Mat& normals, double sigma_px, double gain);
// The diffuse-gain view of a fit: diffuseGainNormals, and every basis' specular lobe removed, so
// that the picture is the diffuse colour shaded by the exaggerated relief.
svbrdf::Svbrdf diffuseGainView(const svbrdf::Svbrdf& s, double sigma_px, double gain);

}  // namespace md::relight
