#pragma once
// The chrome ball as a light probe (paper Section 3.2, docs/calibration.md "Light positions"):
// the ball found with a sub-pixel circle fit on an all-on image, one LED's highlight located to
// sub-pixel accuracy on its point-light image, and the mirror reflection that turns the highlight
// into the LED's direction. Image coordinates are pixel indices (the centre of pixel (col, row) is
// (col, row)); directions are in the camera frame (x along columns, y up = -row, z toward the
// camera), with the orthographic view along +z.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

namespace md::calibration {

// The mean of an image's channels as CV_32F (a grey image is converted as it is).
cv::Mat channelMean(const cv::Mat& image);

struct BallFit {
  double cx_px = 0, cy_px = 0;  // centre (pixel indices)
  double radius_px = 0;
  double rms_px = 0;       // RMS distance of the edge points kept from the circle
  int edge_points = 0;     // edge points kept by the robust fit
  int rays = 0;            // radial rays searched
};

// Finds the one chrome ball in an all-on image (RGB or grey, linear): the highlights' bright blob
// gives a first centre and size, the ball's outline is the outermost strong radial edge around it,
// located on each of 360 rays to sub-pixel accuracy (parabola through the gradient's peak), and a
// circle is fitted to those points by robust least squares (Ceres, Cauchy loss). InputError naming
// `where`: no ball (no bright blob, or no consistent outline), two balls (two blobs of a ball's size).
BallFit detectChromeBall(const cv::Mat& image, const std::string& where);

struct Highlight {
  double x_px = 0, y_px = 0;  // sub-pixel position (pixel indices)
  double peak = 0;            // brightest value (channel mean, after a 3x3 median)
  double background = 0;      // the ball's level around the highlight
  int core_pixels = 0;        // pixels in the highlight's core (above core_fraction of the peak)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();     // the ball's normal at the highlight
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // toward the LED (mirror reflection of the view)
};

struct HighlightOptions {
  // The core: the connected pixels around the peak above this fraction of (peak - background).
  // Diffraction rings and spikes (a few % of the peak) stay outside it.
  double core_fraction = 0.2;
  // The clipping level of the image (its largest representable value: (full scale - black) / the
  // shortest exposure); 0: unknown. A peak within 3 % of it is a saturated highlight.
  double clip_level = 0;
  bool hdr = true;  // the image is an HDR merge (else a single exposure)
};

// Locates the LED's highlight on `image` (its point-light image) on `ball`: the brightest point of
// the 3x3-median-filtered image (single hot pixels do not count), then the centroid in the ball's
// normal space of the core's pixels weighted by (value - threshold) / n_z (each pixel's solid angle
// of normals), reflected into the LED's direction. InputError naming `where` and `led`: no
// highlight (nothing above the ball's level), a highlight outside the ball, a saturated one.
Highlight locateHighlight(const cv::Mat& image, const BallFit& ball, const std::string& where, const std::string& led,
                          const HighlightOptions& opt = {});

// The ball's unit normal at image point (x, y) in the camera frame (clamped to the rim).
Eigen::Vector3d ballNormal(const BallFit& ball, double x_px, double y_px);
// The mirror direction of the view (0, 0, 1) about unit normal n: 2 (n . o) n - o.
Eigen::Vector3d mirrorOfView(const Eigen::Vector3d& n);

}  // namespace md::calibration
