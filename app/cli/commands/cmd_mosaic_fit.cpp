// `microdome mosaic fit M [fit options] [--tiles ID,...] [--json]`: one SVBRDF fit over every
// captured tile of a mosaic, one set of bases for the whole object (core/mosaic/mosaic_fit.hpp,
// docs/mosaic-fit.md). Under `mpirun -n N` (a MICRODOME_MPI build) the tiles are spread over the
// ranks and the fit's shared sums are all-reduced.
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "core/mosaic/mosaic_fit.hpp"
#include "core/svbrdf/fit_options.hpp"
#include "core/util/error.hpp"
#ifdef MICRODOME_MPI
#include "mpi/mpi_reducer.hpp"
#endif

namespace md::cli {
namespace {

std::string usageText() {
  return "usage: microdome mosaic fit MOSAIC [options]\n"
         "       mpirun -n N microdome mosaic fit MOSAIC [options]\n"
         "  Fits one set of K basis BRDFs to every captured tile of the mosaic (the basis update sums over\n"
         "  all tiles: a material has the same basis in every tile), and each tile's per-pixel weights and\n"
         "  normals. Writes each tile's results/svbrdf/ and results/normals.exr (as `microdome fit`), the\n"
         "  journal's tile_fitted events and a \"fit\" history entry in mosaic.json. Planned tiles that are\n"
         "  not captured are left out as holes (listed). Under mpirun (an MPI build) the tiles are spread\n"
         "  over the ranks, balanced by pixel count; each rank writes its own tiles, rank 0 the mosaic's\n"
         "  records. The results do not depend on the number of ranks (docs/mosaic-fit.md).\n"
         "  --tiles ID,ID,...       fit these tiles only (each must be captured)\n"
         "  --paper                 the paper's model and protocol alone (as `microdome fit --paper`)\n" +
         svbrdf::fitOptionsHelp() +
         "  --json                  print the report as JSON on stdout\n"
         "  --quiet                 no progress on stderr\n"
         "  (--resume is refused: a mosaic fit runs again from the start)\n";
}

std::vector<std::string> splitIds(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string id; std::getline(ss, id, ',');)
    if (!id.empty()) out.push_back(id);
  if (out.empty()) throw UsageError("--tiles expects tile ids, e.g. r00c00,r00c01");
  return out;
}

int runOnce(const std::vector<std::string>& argv, const svbrdf::Reducer& reducer) {
  svbrdf::FitCliNames names = svbrdf::fitCliNames();
  names.value_less.insert(names.value_less.end(), {"quiet", "paper", "json"});
  names.known.insert(names.known.end(), {"quiet", "paper", "json", "tiles"});
  const Args args(argv, names.value_less);
  args.allowOnly(names.known);
  if (args.positional().size() != 1) throw UsageError("expected one mosaic folder");
  if (args.has("resume")) throw UsageError("--resume: a mosaic fit does not resume (run it again)");
  mosaic::MosaicFitOptions o;
  if (args.has("paper")) svbrdf::applyPaperSettings(o.fit);
  try {
    svbrdf::setFitOptionsFromCli(
        o.fit, [&](const std::string& f) { return args.has(f); }, [&](const std::string& f) { return args.get(f); });
    o.fit.validate();
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
  if (args.has("tiles")) o.tiles = splitIds(args.get("tiles"));
  const bool root = reducer.rank() == 0;
  // Rank 0 writes the mosaic's records (and holds its lock); every rank writes its own tiles.
  mosaic::Mosaic m = mosaic::Mosaic::open(args.positional()[0], root ? mosaic::Mosaic::Mode::ReadWrite
                                                                     : mosaic::Mosaic::Mode::ReadOnly);
  mosaic::MosaicLock lock;
  if (root) lock = m.lockForWriting("mosaic fit");
  const bool quiet = args.has("quiet") || !root;
  const mosaic::MosaicFitReport r =
      mosaic::fitMosaic(m, o, reducer, quiet ? ProgressFn{} : stderrProgress("mosaic fit "), &interruptToken());
  if (!root) return kOk;
  const auto& rep = r.fit;
  if (args.has("json")) {
    std::cout << r.toJson().dump(2) << "\n";
  } else {
    std::cerr << "mosaic fit: " << r.tiles.size() << " tiles, " << r.processes << " process(es), K = " << rep.K << ", "
              << rep.iterations.size() << " iterations in " << std::fixed << std::setprecision(1) << r.seconds << " s; "
              << rep.stopped_because << "\n";
    for (const auto& it : rep.iterations)
      std::cerr << "  iteration " << it.iteration << ": train RMSE " << std::setprecision(5) << it.train_rmse
                << ", CV RMSE " << it.cv_rmse << ", held-out RMSE " << it.heldout_rmse << (it.kept ? "" : " (discarded)")
                << "\n";
    for (const auto& w : rep.warnings) std::cerr << "mosaic fit: warning: " << w << "\n";
    for (size_t t = 0; t < r.tiles.size(); ++t)
      std::cout << (m.tileSessionPath(r.tiles[t]) / "results" / "svbrdf").string() << "\n";
  }
  return kOk;
}

int runMosaicFit(const std::vector<std::string>& argv) {
#ifdef MICRODOME_MPI
  MpiContext mpi;
  if (!mpi.active() || mpi.reducer().size() == 1) return runOnce(argv, mpi.reducer());
  // Several ranks: an error on one of them (whatever the others do) ends the whole run, or the
  // others would wait for it in their next all-reduce.
  try {
    return runOnce(argv, mpi.reducer());
  } catch (const UsageError& e) {
    if (mpi.reducer().rank() == 0) std::cerr << "mosaic fit: " << e.what() << "\n";
    mpi.abort(kUsage);
  } catch (const InputError& e) {
    std::cerr << "mosaic fit (rank " << mpi.reducer().rank() << "): " << e.what() << "\n";
    mpi.abort(kBadInput);
  } catch (const IoError& e) {
    std::cerr << "mosaic fit (rank " << mpi.reducer().rank() << "): " << e.what() << "\n";
    mpi.abort(kIo);
  } catch (const Cancelled&) {
    mpi.abort(kCancelled);
  } catch (const std::exception& e) {
    std::cerr << "mosaic fit (rank " << mpi.reducer().rank() << "): " << e.what() << "\n";
    mpi.abort(kFailure);
  }
#else
  const svbrdf::LocalReducer local;
  return runOnce(argv, local);
#endif
}

const Registrar reg({"mosaic fit", "fit one set of basis BRDFs over every tile of a mosaic (mpirun: distributed)",
                     usageText(), runMosaicFit});

}  // namespace
}  // namespace md::cli
