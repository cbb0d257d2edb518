#pragma once
// Stitching a mosaic's tiles (docs/mosaic-stitch.md): registration of overlapping tiles by phase
// correlation refined by a global least squares with the stage positions as a weak prior, feathered
// blending of the per-pixel maps onto the canvas at the registered (fractional) offsets, one global
// integration of the stitched normals, and the accuracy figures against a simulated mosaic's truth.
//
// The functions on cv::Mat (registerTiles, blendTiles, evaluateStitch) know nothing of folders;
// stitchMosaic (stitch_mosaic.cpp) reads a MOSAIC folder's tiles and writes MOSAIC/stitched/.
//
// Canvas convention (docs/mosaic-spec.md): a tile's offset is the canvas position of its pixel
// (0,0)'s top-left corner, so tile pixel (u, v) lies at canvas (u + ox, v + oy). Offsets may be fractional.
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/height/height.hpp"
#include "core/util/json_util.hpp"
#include "core/util/progress.hpp"

namespace md::mosaic {

// One tile as the stitcher sees it. A tile with no `normals` (and no `grey`) is missing: it takes
// part in nothing and leaves a hole in the canvas.
struct StitchTile {
  std::string id;                // "r00c01"
  int row = 0, col = 0;          // grid position; neighbours are the tiles one row or column apart
  cv::Point2d nominal_px;        // planned canvas offset (from the stage position)
  cv::Size size;                 // tile size in pixels
  cv::Mat grey;                  // CV_32F all-on grey image (registration); empty: not registered
  cv::Mat normals;               // CV_32FC3 unit normals (stage frame)
  cv::Mat albedo;                // CV_32FC3 (or C1); optional
  std::vector<cv::Mat> extra;    // further CV_32FC1 maps blended alike (the fit's weights); optional
  cv::Mat mask;                  // CV_8U, non-zero = valid pixel; empty: every pixel
  bool present() const { return !normals.empty() || !grey.empty(); }
};

enum class Intensity { Linear, Log };
const char* intensityName(Intensity i);
Intensity parseIntensity(const std::string& s);  // "linear" | "log"; InputError otherwise
// How the phase-correlation peak is refined: not at all, by repeated phase correlation of the
// symmetrically resampled overlaps, or by ECC (cv::findTransformECC, translation) started from it.
enum class Refine { None, PhaseCorrelation, Ecc };
const char* refineName(Refine r);
Refine parseRefine(const std::string& s);  // "none" | "phase" | "ecc"

struct RegisterOptions {
  Intensity intensity = Intensity::Linear;  // what phase correlation sees (docs/mosaic-stitch.md: measured)
  int min_overlap_px = 12;        // neighbours overlapping less than this (either extent) cannot be registered
  double min_response = 0.05;     // phase-correlation peaks below this are rejected
  double min_correlation = 0.5;   // overlaps whose normalised cross-correlation once aligned is below this are rejected
  double max_departure_px = 20;   // measured offsets further than this from the stage's are rejected
  Refine refine = Refine::Ecc;
  // Gaussian smoothing (sigma, px) of both overlaps before correlating: texture near the pixel scale
  // is aliased differently in each tile (their pixel grids sit at different fractional positions).
  double smooth_px = 1.0;
  int refine_iterations = 3;      // Refine::PhaseCorrelation: rounds
  double pair_sigma_px = 0.05;    // expected error of one accepted pair offset
  double prior_sigma_px = 5.0;    // expected error of the stage position (the weak prior)
  double outlier_px = 1.0;        // after the solve, pairs whose residual exceeds this are dropped (worst first)
  void validate() const;          // InputError naming the field
};

// One pair of neighbouring tiles. Offsets are b's offset minus a's (px).
struct PairOffset {
  int a = -1, b = -1;             // indices into the tile list
  std::string id_a, id_b;
  cv::Rect overlap;               // the nominal overlap on the canvas (integer pixels used)
  cv::Point2d nominal;            // from the stage positions
  cv::Point2d measured;           // phase correlation
  cv::Point2d fitted;             // after the global solve
  double response = 0;            // phase-correlation peak (0..1)
  double correlation = 0;         // normalised cross-correlation of the aligned overlaps (-1..1)
  bool accepted = false;
  std::string note;               // why rejected ("" when accepted)
  double residual_px = 0;         // |fitted - measured| (accepted pairs)
};

struct TileRegistration {
  std::vector<cv::Point2d> offsets;   // per tile (missing tiles: their nominal offset)
  std::vector<PairOffset> pairs;
  int accepted = 0;
  double mean_residual_px = 0, max_residual_px = 0;  // over accepted pairs
  std::vector<std::string> warnings;  // rejected pairs, tiles held by the prior alone
  double seconds = 0;
  Json toJson(const std::vector<StitchTile>& tiles) const;  // registration.json
};

// Registers every pair of present neighbouring tiles (phase correlation of their nominal overlap,
// Hann window, sub-pixel peak, refined on symmetric resampling), rejects weak or implausible pairs
// with a warning naming them, then solves all tiles' offsets by least squares over the accepted pair
// offsets plus the stage positions as a weak prior (the mean offset stays the stage's). Throws
// InputError naming the two tiles and the overlap in px when neighbours overlap too little.
TileRegistration registerTiles(const std::vector<StitchTile>& tiles, const RegisterOptions& opt = {},
                               const CancelToken* cancel = nullptr);

struct BlendOptions {
  double min_weight = 0.5;        // canvas pixels with less total feather weight are holes (mask 0)
  int interpolation = 2;          // cv::INTER_CUBIC for the maps (weights are always linear)
  double feather_power = 1.0;     // weight = (distance to the border)^power
};

struct Blended {
  cv::Mat normals;                // CV_32FC3, renormalised; (0,0,1) in holes
  cv::Mat albedo;                 // CV_32FC3 (empty when no tile had one)
  std::vector<cv::Mat> extra;     // CV_32FC1 each (empty when the tiles' counts differ)
  cv::Mat mask;                   // CV_8U, 255 = covered, 0 = hole
  cv::Mat tiles_covering;         // CV_8U, number of tiles contributing to each pixel
  long long hole_pixels = 0;
};

// Feather weights of one tile: distance (px) to the nearest border or invalid pixel (cv::distanceTransform).
cv::Mat featherWeights(const cv::Size& size, const cv::Mat& mask);

// Resamples every present tile's maps onto a canvas of `canvas` pixels at `offsets` and blends them
// with feather weights; normals are renormalised after blending.
Blended blendTiles(const std::vector<StitchTile>& tiles, const std::vector<cv::Point2d>& offsets, cv::Size canvas,
                   const BlendOptions& opt = {});

// The canvas that holds every tile at its nominal offset: (ceil max(ox + w), ceil max(oy + h)).
cv::Size canvasSize(const std::vector<StitchTile>& tiles);

// ---- accuracy against a simulated mosaic's truth ----
struct StitchTruth {
  std::vector<cv::Point2d> offsets;     // each tile's true canvas offset (ground_truth/tiles.json)
  cv::Mat height_um;                    // the whole object's heights on the true canvas (optional)
  std::vector<cv::Mat> tile_height_um;  // each tile's own true heights (optional; empty entries skipped)
};

struct StitchAccuracy {
  // Registration: |registered - true| per tile after removing their mean difference (a shift of the
  // whole mosaic is not observable from the images); over registered tiles.
  int tiles_compared = 0;
  double registration_mean_px = 0, registration_max_px = 0;
  std::string registration_worst;
  cv::Point2d mosaic_shift_px;          // mean(true - registered): the truth is resampled by it
  // Heights (when the truth has them).
  bool has_heights = false;
  double height_rms_um = 0, relief_um = 0;  // stitched vs whole truth over the mask (offset removed)
  // Seam step: along every row (left/right neighbours) or column (top/bottom) crossing the seam line
  // of two accepted neighbours (the middle of their overlap, where the feather weights cross), the
  // stitched height 1 px past the line minus 1 px before it, less the truth's same difference; RMS
  // over all rows/columns of every seam. Controls, where no seam is: the same at tile centres, and
  // on the seam line mirrored about the tile's centre (as far from the tile's other border: the
  // tile's own edge error without a neighbour). Band step and its control (at tile centres): the
  // same across the whole overlap's width.
  double edge_control_rms_um = 0;
  // The same step on each of the two tiles' own integrations (against the tile's own truth), at
  // their pixels nearest to the seam line: what the content there gives without any stitching.
  double own_seam_step_rms_um = 0;
  double seam_step_rms_um = 0, control_step_rms_um = 0;
  double band_step_rms_um = 0, band_control_rms_um = 0;
  long long seam_samples = 0, control_samples = 0;
  // RMS of (stitched - truth) inside seam bands and elsewhere (one offset removed over the mask).
  double seam_band_rms_um = 0, off_seam_rms_um = 0;
  // Per tile: the tile's own integration error against its truth, and the stitched heights' error
  // over that tile's footprint (each with its own offset removed); means over the tiles compared.
  int tiles_height_compared = 0;
  double tile_own_rms_um = 0, stitched_footprint_rms_um = 0;
  Json toJson() const;
};

// `own_heights`: each tile's own integration of its normals (empty entries skipped).
StitchAccuracy evaluateStitch(const std::vector<StitchTile>& tiles, const TileRegistration& reg, const Blended& blended,
                              const cv::Mat& height_um, const StitchTruth& truth,
                              const std::vector<cv::Mat>& own_heights = {});

// ---- the MOSAIC folder ----
// What the tiles are registered on: the first all-on HDR image (grey), the albedo (grey), or the
// normals shaded by an oblique light (0.5 n_x + 0.5 n_y + 0.71 n_z).
enum class RegisterOn { AllOn, Albedo, Normals };
const char* registerOnName(RegisterOn r);
RegisterOn parseRegisterOn(const std::string& s);  // "allon" | "albedo" | "normals"

enum class StitchSource { Normals, Fit };  // results/normals.exr + albedo_ps.exr, or the fit's normals/albedo/weights
const char* sourceName(StitchSource s);
StitchSource parseSource(const std::string& s);  // "normals" | "fit"

struct StitchOptions {
  StitchSource from = StitchSource::Normals;
  height::Method integrator = height::Method::Dct;
  RegisterOn register_on = RegisterOn::Normals;  // measured best (docs/mosaic-stitch.md)
  RegisterOptions registration;
  BlendOptions blend;
  bool write_dzi = true;
  bool evaluate = true;            // with ground_truth/: the accuracy figures (and each tile's own integration)
};

struct StitchReport {
  std::filesystem::path stitched;  // MOSAIC/stitched
  cv::Size canvas;
  int tiles = 0, tiles_present = 0;
  std::vector<std::string> missing;  // tiles left as holes, with why ("r01c00: no session")
  TileRegistration registration;
  long long hole_pixels = 0;
  height::IntegrateReport integration;
  bool evaluated = false;
  StitchAccuracy accuracy;
  std::vector<std::string> warnings;
  double seconds = 0;
  Json toJson() const;
};

// Reads the mosaic's tiles, registers, blends, integrates and writes MOSAIC/stitched/ (an ordinary
// session: results/normals.exr, height_um.exr, albedo_ps.exr, mask.png, registration.json,
// stitch.json; dzi/ with a DeepZoom pyramid of the albedo). Takes the mosaic's lock.
StitchReport stitchMosaic(const std::filesystem::path& mosaic, const StitchOptions& opt = {},
                          const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

}  // namespace md::mosaic
