#pragma once
// `mosaic fit`: one SVBRDF fit over every captured tile of a mosaic, with one set of basis BRDFs
// for the whole object (docs/mosaic-fit.md). The tiles are the parts of one fit
// (svbrdf::FitInput::part_rows): the sample, the basis update, the CV error and the K choice run
// over every tile's pixels, the per-pixel weights and normals stay per tile. Distributed, the tiles
// are spread over the processes (MPI ranks) and the fit's shared sums go through a Reducer.
#include <string>
#include <vector>

#include "core/mosaic/mosaic.hpp"
#include "core/svbrdf/fit.hpp"
#include "core/util/progress.hpp"

namespace md::mosaic {

struct MosaicFitOptions {
  svbrdf::FitOptions fit;
  std::vector<std::string> tiles;  // the tiles to fit (ids); empty: every captured tile
};

struct MosaicFitReport {
  std::vector<std::string> tiles;    // fitted, in the fit's part order (the plan's visiting order)
  std::vector<int> owner;            // per fitted tile: the process (rank) that fitted and wrote it
  std::vector<std::string> skipped;  // planned or partly captured tiles left out (holes), with why
  int processes = 1;
  svbrdf::FitReport fit;             // the shared fit's report (every process's is the same)
  std::vector<svbrdf::Basis> bases;  // the one set of bases
  double seconds = 0;
  Json toJson() const;
};

// Tiles over `processes`: contiguous runs of the part order, balanced by pixel count (each run
// ends where its share of the total is reached); the same on every process. Returns the owner of
// each tile.
std::vector<int> assignTiles(const std::vector<long long>& pixels, int processes);

// The fit of mosaic `m`'s captured tiles (those named in opt.tiles, else all). Every process calls
// it with the same arguments and its own `reducer` (a LocalReducer for one process). Each process
// reads its own tiles' observations and writes their results/svbrdf/ and results/normals.exr (as
// `microdome fit` does, with a "mosaic" member in fit.json) and a "fit" history entry in each of
// its tiles' sessions; process 0 then writes the journal's tile_fitted events and mosaic.json's
// "fit" history entry. InputError for a named tile that is not captured, a tile whose session is
// missing or invalid, tiles with different calibrations or fields, or no captured tile at all;
// a planned tile is left out as a hole (MosaicFitReport::skipped).
MosaicFitReport fitMosaic(Mosaic& m, const MosaicFitOptions& opt, const svbrdf::Reducer& reducer,
                          const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

}  // namespace md::mosaic
