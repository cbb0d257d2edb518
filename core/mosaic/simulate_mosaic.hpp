#pragma once
// `microdome mosaic simulate`: a simulated mosaic of one object larger than the field
// (docs/mosaic.md). Every tile is an ordinary simulated session (md::sim::simulateSession) of the
// object's window at the tile's TRUE position (the planned one plus a seeded stage positioning
// error, fractional px), with the same object, rig and calibration in every tile and each tile's
// own sensor noise. Writes the whole object's ground truth on the mosaic canvas and
// ground_truth/tiles.json (each tile's true canvas offset); resumes when interrupted.
#include <filesystem>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "core/mosaic/mosaic.hpp"
#include "core/sim/simulate.hpp"
#include "core/util/progress.hpp"

namespace md::mosaic {

struct MosaicSimOptions {
  std::string preset = "coin";
  int size = 128;                 // tile size (square, px)
  unsigned long long seed = 1;    // the object, the rig, the stage errors (each tile's noise derives from it)
  // A new plan (no mosaic.json in the folder yet): `fields` x `fields` tiles at `overlap`; the
  // object is their union (object_px = size + (fields - 1) * size * (1 - overlap), rounded up).
  int fields = 4;
  double overlap = 0.2;
  VisitOrder order = VisitOrder::Shortest;
  FocusSpec focus;                // the plan's focus (the simulated stage is at focus either way)
  // The stage's positioning error: per axis N(0, sigma) µm, clipped at 3 sigma, seeded per tile.
  double stage_error_um = 2.0;
  // Margin rendered around each tile so that relief just outside it casts its shadows into it:
  // -1 = from the object's relief and the dome's lowest LED (at most half a field), else px.
  int shadow_margin_px = -1;
  sim::SimOptions sim;            // per tile (lights, plan, noise...); its object fields are set per tile
  void validate() const;
  Json toJson() const;
};

struct TrueTileOffset {
  std::string id;
  cv::Point2d planned_px;  // nominal canvas offset of the tile's top-left
  cv::Point2d true_px;     // where it really is (planned + the stage error)
  cv::Point2d error_um;    // the stage error in the sample frame (x right, y up)
};

struct MosaicSimReport {
  int tiles_total = 0, tiles_simulated = 0, tiles_skipped = 0;
  int object_px = 0;
  int shadow_margin_px = 0;
  cv::Size canvas;
  double seconds = 0;
  std::vector<TrueTileOffset> offsets;
};

// Creates (or resumes) the simulated mosaic in `dir`: the plan when the folder has none (an
// existing plan is used as it is: square tiles of `size` at the simulation's pitch), the ground
// truth, then every tile that is not yet complete. A folder holding another simulation (preset,
// seed, size) is refused with InputError. Takes the mosaic's lock. Throws md::Cancelled when
// `cancel` fires (the tile in progress is resumable, the journal records it).
// The whole object's ground truth on the canvas (canvas pixel (0,0) = object pixel (0,0)) in `gt`:
// normals.exr, height_um.exr, material_ids.png, albedo.exr, materials.json, and the given sample.json
// and tiles.json. `mosaic simulate` and a mosaic capture on the simulated rig write it alike.
void writeObjectTruth(const std::filesystem::path& gt, const sim::Sample& obj, const cv::Size& canvas, const Json& sampleDoc,
                      const Json& tilesDoc);

MosaicSimReport simulateMosaic(const std::filesystem::path& dir, const MosaicSimOptions& options,
                               const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

// ground_truth/tiles.json of a simulated mosaic (InputError naming the file when absent or malformed).
std::vector<TrueTileOffset> readTrueOffsets(const std::filesystem::path& mosaic_dir);

}  // namespace md::mosaic
