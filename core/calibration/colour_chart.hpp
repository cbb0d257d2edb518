#pragma once
// Finding and sampling a ColorChecker Classic (24 patches, 6 columns x 4 rows on a dark frame) in a
// linear RGB image (docs/calibration.md, "Colour"). The chart may be anywhere in the image, at any
// scale where a patch spans at least a few pixels, turned by any angle (the grid is found from the
// patches' neighbours, so a few degrees are as easy as 90) and upside down: the reading order is the
// one of the eight grid orientations whose colours a linear 3x3 map explains best.
//
// How: candidate patches are the roughly square connected regions brighter than a ladder of
// thresholds (half-stop steps below the image's bright end; the black patch is as dark as the frame
// and is never one); a grid (an affine map from column/row to pixels) is fitted to their centres
// from the nearest-neighbour spacing and direction, refined by least squares with outliers dropped,
// and must hold a 6 x 4 (or 4 x 6) window with at least `min_found` candidates in it. Every patch,
// found or not, is then sampled on the grid: a robust mean (per channel, the mean of the middle 60 %
// of the values) over the inner part of the patch.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace md::calibration {

struct ChartOptions {
  double sample_fraction = 0.5;  // side of the sampled square, as a fraction of the patch side
  int min_patch_px = 4;          // smallest patch side (pixels) looked for
  int min_found = 12;            // patches that must be found as regions (of 24) for a chart
};

struct ChartPatchSample {
  int index = 0;                         // 1..24, the chart's reading order (1 dark skin .. 24 black)
  Eigen::Vector2d centre_px{0, 0};       // pixel coordinates (x right, y down; pixel centres at integers)
  std::array<Eigen::Vector2d, 4> corners_px;  // the patch's outline (grid-fitted), clockwise in the image
  cv::Rect rect_px;                      // the outline's bounding box
  cv::Rect sample_rect_px;               // the bounding box of the sampled inner part
  Eigen::Vector3d rgb{0, 0, 0};          // robust mean of the inner part (the image's units)
  Eigen::Vector3d spread{0, 0, 0};       // robust standard deviation per channel (1.4826 MAD)
  int pixels = 0;                        // pixels sampled
  bool found = false;                    // found as a region (else placed by the grid alone)
};

struct ChartDetection {
  std::vector<ChartPatchSample> patches;  // 24, reading order
  int found = 0;                          // patches found as regions
  double rotation_deg = 0;                // of the chart's rows against the image's x axis (-180 .. 180)
  bool mirrored = false;                  // the image shows the chart mirrored
  double pitch_px = 0;                    // patch to patch, along the rows
  double patch_side_px = 0;               // a patch's side
  double grid_rms_px = 0;                 // RMS distance of the found centres from the fitted grid
  double orientation_margin = 0;          // second-best orientation's residual over the best one's
  std::vector<std::string> warnings;
};

// Finds the chart in a linear CV_32FC3 (RGB) image. `where` names the image in errors: an
// InputError "no ColorChecker found" (with what was seen) when no grid of patches fits.
ChartDetection detectColorChecker(const cv::Mat& rgb, const std::string& where, const ChartOptions& opt = {});

// Reads a linear image for the chart: OpenEXR, or a 16-bit PNG or TIFF (scaled to [0, 1]). Refuses a
// missing file (IoError), an 8-bit image (gamma-encoded, not linear) and a grey one (InputError).
cv::Mat readLinearColourImage(const std::filesystem::path& path);

}  // namespace md::calibration
