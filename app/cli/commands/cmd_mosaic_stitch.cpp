// `microdome mosaic stitch M [--from normals|fit] [--integrator poisson|bni] [--json]`: registers the
// mosaic's tiles, blends their maps, integrates one height field and writes MOSAIC/stitched/
// (docs/mosaic-stitch.md). With a simulated mosaic's ground truth, prints the accuracy figures.
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "core/mosaic/stitch.hpp"
#include "core/util/error.hpp"

namespace md::cli {
namespace {

int runStitch(const std::vector<std::string>& argv) {
  const Args args(argv, {"json", "quiet", "no-dzi", "no-evaluate"});
  args.allowOnly({"json", "quiet", "no-dzi", "no-evaluate", "from", "integrator", "register-on", "intensity",
                  "refine", "smooth-px", "min-correlation", "min-response",
                  "max-departure-px", "min-overlap-px", "prior-sigma-px"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one mosaic folder");
  mosaic::StitchOptions o;
  o.from = mosaic::parseSource(args.oneOf("from", {"normals", "fit"}, "normals"));
  const std::string integ = args.oneOf("integrator", {"poisson", "dct", "bni"}, "poisson");
  o.integrator = integ == "bni" ? height::Method::Bni : height::Method::Dct;
  o.register_on = mosaic::parseRegisterOn(args.oneOf("register-on", {"normals", "allon", "albedo"}, "normals"));
  o.registration.intensity = mosaic::parseIntensity(args.oneOf("intensity", {"linear", "log"}, "linear"));
  o.registration.refine = mosaic::parseRefine(args.oneOf("refine", {"ecc", "phase", "none"}, "ecc"));
  o.registration.smooth_px = args.number("smooth-px", o.registration.smooth_px);
  o.registration.min_correlation = args.number("min-correlation", o.registration.min_correlation);
  o.registration.min_response = args.number("min-response", o.registration.min_response);
  o.registration.max_departure_px = args.number("max-departure-px", o.registration.max_departure_px);
  o.registration.min_overlap_px = int(args.integer("min-overlap-px", o.registration.min_overlap_px));
  o.registration.prior_sigma_px = args.number("prior-sigma-px", o.registration.prior_sigma_px);
  o.write_dzi = !args.has("no-dzi");
  o.evaluate = !args.has("no-evaluate");
  const bool quiet = args.has("quiet") || args.has("json");
  const auto r = mosaic::stitchMosaic(args.positional()[0], o, quiet ? ProgressFn{} : stderrProgress("stitch"),
                                      &interruptToken());
  if (args.has("json")) {
    std::cout << r.toJson().dump(2) << "\n";
    return kOk;
  }
  std::cout << std::fixed << std::setprecision(3);
  std::cout << "stitched " << r.tiles_present << " of " << r.tiles << " tiles onto " << r.canvas.width << "x"
            << r.canvas.height << " px in " << std::setprecision(2) << r.seconds << " s -> " << r.stitched.string() << "\n"
            << std::setprecision(3);
  std::cout << "  registration: " << r.registration.accepted << " of " << r.registration.pairs.size()
            << " overlaps accepted, residual mean " << r.registration.mean_residual_px << " px, max "
            << r.registration.max_residual_px << " px\n";
  for (const auto& m : r.missing) std::cout << "  hole: " << m << "\n";
  if (r.hole_pixels > 0) std::cout << "  " << r.hole_pixels << " canvas pixels are holes (mask 0)\n";
  std::cout << "  heights (" << height::methodName(o.integrator) << "): relief " << r.integration.relief_um << " um in "
            << std::setprecision(2) << r.integration.seconds << " s\n"
            << std::setprecision(3);
  for (const auto& w : r.warnings) std::cout << "  warning: " << w << "\n";
  if (r.evaluated) {
    const auto& a = r.accuracy;
    std::cout << "  against the truth: registration mean " << a.registration_mean_px << " px, max " << a.registration_max_px
              << " px (" << a.registration_worst << "; target 0.2)\n";
    if (a.has_heights)
      std::cout << "    heights rms " << a.height_rms_um << " um of " << a.relief_um << " um relief; seam step rms "
                << std::setprecision(4) << a.seam_step_rms_um << " um (control " << a.control_step_rms_um
                << "; target 0.1); per tile: own integration " << a.tile_own_rms_um << " um, stitched "
                << a.stitched_footprint_rms_um << " um\n";
  }
  return kOk;
}

const Registrar reg({"mosaic stitch", "register, blend and integrate a mosaic's tiles into MOSAIC/stitched",
                     "usage: microdome mosaic stitch MOSAIC [--from normals|fit] [--integrator poisson|bni] [--json]\n"
                     "  Registers neighbouring tiles by phase correlation of their overlaps, solves all\n"
                     "  offsets by least squares with the stage positions as a weak prior, blends the maps\n"
                     "  with feathered weights and integrates the stitched normals once. Writes MOSAIC/stitched/\n"
                     "  (an ordinary session: results/normals.exr, height_um.exr, albedo_ps.exr, mask.png with\n"
                     "  0 where a tile is missing, stitch.json; registration.json; dzi/albedo.dzi).\n"
                     "  --from normals|fit       results/normals.exr + albedo_ps.exr (default), or the fit's\n"
                     "                           normals, albedo and (with one basis for all tiles) weights\n"
                     "  --integrator poisson|bni the DCT Poisson solver (default) or bilateral integration\n"
                     "  --register-on normals|allon|albedo  the image registered: the normals shaded by an\n"
                     "                           oblique light (default), the first all-on HDR image, the albedo\n"
                     "  --intensity linear|log   linear or log grey (linear)\n"
                     "  --refine ecc|phase|none  sub-pixel refinement of the phase-correlation peak (ecc)\n"
                     "  --smooth-px S            Gaussian smoothing of the overlaps before correlating (1)\n"
                     "  --min-correlation C      reject overlaps whose aligned correlation is below C (0.5)\n"
                     "  --min-response R         reject overlaps whose correlation peak is below R (0.05)\n"
                     "  --max-departure-px D     reject overlaps measured more than D px from the stage's (20)\n"
                     "  --min-overlap-px N       neighbours overlapping less are an error (12)\n"
                     "  --prior-sigma-px S       the stage positions' expected error (5)\n"
                     "  --no-dzi                 no DeepZoom pyramid\n"
                     "  --no-evaluate            skip the comparison with ground_truth/ (simulated mosaics)\n"
                     "  --json                   print the report as JSON",
                     runStitch});

}  // namespace
}  // namespace md::cli
