#pragma once
// All-in-focus fusion of a focus stack, with a depth map and its confidence (docs/focus.md).
//
//  1. The slices are read at their own bit depth (8-bit JPEG, 16-bit PNG/TIFF, EXR) and kept so.
//  2. Each is aligned to the reference slice (the middle one by default) by a magnification and a
//     shift, between neighbouring slices on reduced grey copies, chained to the reference: phase
//     correlation seeds a Gauss-Newton fit of magnification and shift on a pyramid of band-passed
//     copies. A pair
//     that does not correlate, or a slice that would cover too little of the reference frame, is
//     refused ("not enough overlap to align").
//  3. The image is processed in overlapping bands of whole rows (tiles), so memory grows with the
//     band and the slice count, not with slices x image at float size. Per band: a multi-scale
//     focus energy per pixel and slice (squared difference-of-Gaussian bands, locally averaged), the
//     sharpest slice per pixel, its one-hot masks smoothed by a guided filter (edge-aware, guided by
//     the sharpest grey), Laplacian-pyramid blending with those weights; the depth from each pixel's
//     focus curve (a Gaussian fitted through the peak and its neighbours, to sub-step accuracy) and
//     a confidence from the curve's contrast.
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/util/progress.hpp"

namespace md::focus {

// The alignment's model: Scale fits a magnification and a shift per pair of neighbouring slices;
// Shift fits the shift alone (telecentric optics, or the simulated rig); Auto fits both, then takes the
// magnification from one change per µm of Z fitted to all pairs (a magnification that changes with
// focus is linear in Z) and refits the shift of each pair whose own scale that does not explain
// (within 0.25 px at the corners of the reduced copy).
enum class AlignModel { Auto, Scale, Shift };

struct FuseOptions {
  bool align = true;               // false: the slices are used as they are
  AlignModel align_model = AlignModel::Scale;
  int reference = -1;              // slice (in Z order) the others are aligned to; -1 = the middle one
  int align_max_px = 512;          // alignment runs on copies reduced to this many pixels on the long side
  double min_correlation = 0.5;    // aligned pair's correlation below this: not enough overlap
  double min_overlap = 0.5;        // fraction of the reference frame each aligned slice must cover
  int levels = 0;                  // Laplacian pyramid levels below full resolution; 0 = from the size
  int tile_rows = 0;               // rows per band (before the overlap); 0 = about a megapixel per band
  int guided_radius_px = 0;        // guided filter radius of the weights; 0 = from the size
  double guided_eps = 1e-3;        // its regulariser (grey normalised to the reference's white)
  double energy_sigma_px = 0;      // local averaging of the focus energy; 0 = from the size
  bool depth = true;               // compute the depth and confidence maps
  double depth_smooth_px = 0;      // confidence-weighted smoothing of the depth (Gaussian sigma); 0 = from the size
  const CancelToken* cancel = nullptr;
  ProgressFn progress;
  void validate() const;           // md::InputError naming the field
};

// Reference pixel p (col,row) is slice pixel scale * p + (dx, dy).
struct SliceAlignment {
  double scale = 1.0, dx_px = 0.0, dy_px = 0.0;
  double correlation = 1.0;  // band-passed correlation with the neighbour it was aligned to (1 for the reference)
  bool identity = true;      // within 0.1 px of no motion: used unwarped
};

struct FuseResult {
  cv::Mat image;        // CV_32FC1 or CV_32FC3 (RGB), in the reference slice's codes (0..255, 0..65535, or as read)
  int source_depth = 0; // CV_8U, CV_16U or CV_32F: the reference slice's
  double white = 1.0;   // the code of full scale for the source depth (255, 65535, 1)
  cv::Mat depth_um;     // CV_32F: the Z (stage µm, or slice index when no Z is known) where each pixel is sharpest
  cv::Mat confidence;   // CV_32F in [0, 1]
  cv::Mat index;        // CV_8U: the sharpest slice per pixel (Z order)
  std::vector<double> z_um;              // the slices' Z in the order used (ascending)
  std::vector<std::string> names;        // their names in that order
  std::vector<SliceAlignment> alignment; // per slice, in that order
  int levels = 0, tiles = 0, tile_rows = 0, reference = 0;
  double read_s = 0, align_s = 0, fuse_s = 0;
};

// In-memory slices (CV_8U/16U/32F, 1 or 3 channels, RGB order; same size). `z_um` empty: the slice
// index. Throws md::InputError (fewer than 2 slices, different sizes, repeated Z, no overlap),
// md::Cancelled.
FuseResult fuseImages(std::vector<cv::Mat> slices, std::vector<double> z_um, const FuseOptions& opt = {},
                      std::vector<std::string> names = {});

// Reads the files (8-bit JPEG, 16-bit PNG/TIFF, EXR) and fuses them. Throws md::InputError naming the
// file that cannot be read or whose size differs.
FuseResult fuseFiles(const std::vector<std::filesystem::path>& files, std::vector<double> z_um, const FuseOptions& opt = {});

// Reads one slice at its own depth (RGB order; EXR through core/image). md::InputError naming the file.
cv::Mat readSlice(const std::filesystem::path& file);

// Writes the fused image: .png (8-bit for 8-bit sources, else 16-bit), .tif/.tiff (the same), .exr
// (float, the source's codes divided by its white level for integer sources). Atomically.
void writeFused(const std::filesystem::path& file, const FuseResult& r);

// PSNR (dB) of `test` against `reference` with the reference's largest value as the peak, over the
// pixels of `mask` (empty: all). Both CV_32F with the same channels.
double psnrDb(const cv::Mat& reference, const cv::Mat& test, const cv::Mat& mask = {});

}  // namespace md::focus
