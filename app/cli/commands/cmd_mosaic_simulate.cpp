// `microdome mosaic simulate M`: a simulated mosaic of one object larger than the field
// (core/mosaic/simulate_mosaic.hpp, docs/mosaic.md).
#include <cmath>
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "core/mosaic/simulate_mosaic.hpp"
#include "core/util/error.hpp"

namespace md::cli {
namespace {

const char* kUsageText =
    "usage: microdome mosaic simulate MOSAIC [options]\n"
    "  Simulates every tile of a mosaic as an ordinary simulated session of one object's window at\n"
    "  the tile's true position (planned + the stage's positioning error), with the whole object's\n"
    "  ground truth (MOSAIC/ground_truth/, tiles.json: the true canvas offsets). Without a plan in\n"
    "  MOSAIC it makes one: --fields x --fields tiles over the object. Complete tiles are kept when\n"
    "  it runs again (resume); Ctrl-C stops after the condition in progress.\n"
    "  --preset NAME        sample preset (default coin: the coin scaled to the object)\n"
    "  --fields N           tiles across and down for a new plan (default 4)\n"
    "  --size PX            tile size, square (default 128; pitch 0.62 um/px)\n"
    "  --overlap F          for a new plan (default 0.2, or the 32 px registration needs where 0.2\n"
    "                       of --size is less)\n"
    "  --order serpentine|shortest  visiting order of a new plan (default shortest)\n"
    "  --seed N             the object, the rig and the stage errors (default 1)\n"
    "  --stage-error-um S   the stage's positioning error per axis, N(0, S) clipped at 3 S (default 2)\n"
    "  --shadow-margin-px N relief rendered around each tile for the shadows it casts in (default:\n"
    "                       from the relief and the lowest LED, at most half a tile)\n"
    "  --point-lights N     point lights per tile: all 374 (default) or N spread over the dome\n"
    "  --plan full|points   conditions per tile: everything (default), or point lights only\n"
    "                       (dark and all-on frames are always included)\n"
    "  --no-noise  --no-shadows  --no-stray   as `microdome simulate`\n"
    "  --drift-px PX        drift within each tile's capture (default 0)\n"
    "  --perturbed-rig SEED a rig that needs calibrating, the same in every tile (as `microdome simulate`)\n";

int runSimulate(const std::vector<std::string>& argv) {
  const Args a(argv, {"no-noise", "no-shadows", "no-stray"});
  a.allowOnly({"preset", "fields", "size", "overlap", "order", "seed", "stage-error-um", "shadow-margin-px", "point-lights", "plan",
               "no-noise", "no-shadows", "no-stray", "drift-px", "perturbed-rig"});
  if (a.positional().size() != 1) throw UsageError("expected exactly one mosaic folder");
  mosaic::MosaicSimOptions o;
  o.preset = a.get("preset", "coin");
  o.fields = int(a.integer("fields", 4));
  o.size = int(a.integer("size", 128));
  if (o.size < 8 || o.size > 8192) throw UsageError("--size must be 8 .. 8192 pixels");
  o.overlap = a.has("overlap") ? a.number("overlap", 0.2) : std::max(0.2, std::ceil(32.0 / o.size * 1000) / 1000);
  o.order = mosaic::visitOrderFromName(a.oneOf("order", {"serpentine", "shortest"}, "shortest"));
  const long long seed = a.integer("seed", 1);
  if (seed < 0) throw UsageError("--seed must be >= 0");
  o.seed = static_cast<unsigned long long>(seed);
  o.stage_error_um = a.number("stage-error-um", 2.0);
  o.shadow_margin_px = int(a.integer("shadow-margin-px", -1));
  if (a.has("point-lights")) {
    const long long n = a.integer("point-lights", 0);
    if (n <= 0) throw UsageError("--point-lights expects a positive number");
    o.sim.point_lights = int(n);
  }
  const std::string plan = a.oneOf("plan", {"full", "points"}, "full");
  if (plan == "points") o.sim.plan.sh_patterns = false;
  o.sim.sensor.noise = !a.has("no-noise");
  o.sim.render.shadows = !a.has("no-shadows");
  o.sim.render.stray_light = !a.has("no-stray");
  o.sim.drift.max_px = a.number("drift-px", 0);
  if (a.has("perturbed-rig")) {
    const long long rs = a.integer("perturbed-rig", 0);
    if (rs <= 0) throw UsageError("--perturbed-rig expects a positive seed (the rig's serial), got " + a.get("perturbed-rig"));
    o.sim.rig_perturbation.seed = static_cast<unsigned long long>(rs);
  }

  const std::string dir = a.positional()[0];
  const mosaic::MosaicSimReport r = mosaic::simulateMosaic(dir, o, stderrProgress("mosaic simulate"), &interruptToken());
  std::cerr << "mosaic simulate: " << r.tiles_simulated << " tiles simulated, " << r.tiles_skipped << " already complete, of "
            << r.tiles_total << "; object " << r.object_px << " px, canvas " << r.canvas.width << "x" << r.canvas.height
            << " px, shadow margin " << r.shadow_margin_px << " px, " << std::fixed << std::setprecision(1) << r.seconds << " s\n";
  std::cout << dir << "\n";
  return kOk;
}

const Registrar reg({"mosaic simulate", "simulate every tile of a mosaic of one object (with its ground truth)", kUsageText,
                     runSimulate});
}  // namespace
}  // namespace md::cli
