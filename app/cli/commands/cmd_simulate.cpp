// `microdome simulate`: writes a complete simulated session (core/sim, docs/simulator.md).
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "core/sim/simulate.hpp"
#include "core/util/error.hpp"

namespace md::cli {
namespace {

const char* kUsageText =
    "usage: microdome simulate --preset NAME --out DIR [options]\n"
    "       microdome simulate --list-presets\n"
    "  --preset NAME        sample preset (see --list-presets)\n"
    "  --out DIR            session folder to create (an existing simulation of the same preset,\n"
    "                       seed and size is resumed: conditions with HDR images are skipped)\n"
    "  --size PX            field size in pixels, square (default 512; pitch 0.62 um/px)\n"
    "  --seed N             random seed (default 1): same seed, same sample and noise\n"
    "  --lights all|N       point lights: all 374 (default) or N spread over the dome\n"
    "  --plan full|points|sh  conditions: everything (default), point lights only, SH patterns only\n"
    "                       (dark and all-on frames are always included)\n"
    "  --all-on-every N     an all-on frame (registration anchor) after every N conditions (default 10)\n"
    "  --no-noise           no shot or read noise (quantisation and saturation remain)\n"
    "  --no-shadows         no cast shadows\n"
    "  --no-stray           no stray light\n"
    "  --drift-px PX        sample drift over the capture, largest displacement (default 0)\n"
    "  --drift-rotation-deg D  largest rotation over the capture (default 0)\n"
    "  --stage-z-um Z       stage Z offset from focus: enables defocus beyond the depth of field\n"
    "  --dof-um D           depth of field (default 100 um)\n"
    "  --material NAME      replace the preset's materials by one MERL material\n"
    "  --keep-frames        also write the raw 16-bit frames (frames/, large)\n"
    "  --exposures-us A,B,C the point-light bracket (default 250,2000,16000)\n"
    "  --perturbed-rig SEED a rig that needs calibrating (SEED > 0 names one physical rig): the session\n"
    "                       records the nominal rig; the light comes from LEDs displaced by 1-2 mm\n"
    "                       with a +-10 % intensity and 3 % colour spread, a stage tilted by\n"
    "                       --stage-tilt-deg (default 0.75), the objective's Airy PSF (NA\n"
    "                       --na, default 0.14; 0: none), the camera's colour mixing and vignetting;\n"
    "                       ground_truth/rig_truth.json holds the truth\n";

int listPresets() {
  for (const auto& p : sim::presetNames()) std::cout << std::left << std::setw(14) << p << " " << sim::presetDescription(p) << "\n";
  return kOk;
}

std::vector<double> parseList(const std::string& s) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (tok.empty() || *end != '\0') throw UsageError("--exposures-us expects numbers separated by commas, got '" + s + "'");
    v.push_back(x);
  }
  return v;
}

int runSimulate(const std::vector<std::string>& argv) {
  const Args args(argv, {"list-presets", "no-noise", "no-shadows", "no-stray", "keep-frames"});
  args.allowOnly({"list-presets", "preset", "out", "size", "seed", "lights", "plan", "all-on-every", "no-noise", "no-shadows", "no-stray",
                  "drift-px", "drift-rotation-deg", "stage-z-um", "dof-um", "material", "keep-frames", "exposures-us", "perturbed-rig", "stage-tilt-deg", "na"});
  if (args.has("list-presets")) return listPresets();
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  const std::string preset = args.require("preset");
  const std::string out = args.require("out");
  const long long size = args.integer("size", 512);
  const long long seed = args.integer("seed", 1);
  if (size < 8 || size > 8192) throw UsageError("--size must be 8 .. 8192 pixels");
  if (seed < 0) throw UsageError("--seed must be >= 0");
  sim::SimOptions o;
  const std::string lights = args.get("lights", "all");
  if (lights != "all") {
    const long long n = args.integer("lights", 0);
    if (n <= 0) throw UsageError("--lights expects 'all' or a positive number");
    o.point_lights = int(n);
  }
  const std::string plan = args.get("plan", "full");
  if (plan == "points") o.plan.sh_patterns = false;
  else if (plan == "sh") o.plan.point_lights = false;
  else if (plan != "full") throw UsageError("--plan expects full, points or sh, got '" + plan + "'");
  if (args.has("all-on-every")) {
    const long long every = args.integer("all-on-every", 10);
    if (every < 0 || every > 100000) throw UsageError("--all-on-every must be 0 .. 100000 (0: only the first and last)");
    o.plan.all_on_every = int(every);
  }
  o.sensor.noise = !args.has("no-noise");
  o.render.shadows = !args.has("no-shadows");
  o.render.stray_light = !args.has("no-stray");
  o.drift.max_px = args.number("drift-px", 0);
  o.drift.max_rotation_deg = args.number("drift-rotation-deg", 0);
  if (args.has("stage-z-um")) {
    o.defocus.enabled = true;
    o.defocus.stage_z_um = args.number("stage-z-um", 0);
  }
  o.defocus.depth_of_field_um = args.number("dof-um", 100);
  o.material_override = args.get("material", "");
  o.keep_frames = args.has("keep-frames");
  if (args.has("exposures-us")) o.plan.exposures_us = parseList(args.get("exposures-us"));
  if (args.has("perturbed-rig")) {
    const long long rs = args.integer("perturbed-rig", 0);
    if (rs <= 0) throw UsageError("--perturbed-rig expects a positive seed (the rig's serial), got " + args.get("perturbed-rig"));
    o.rig_perturbation.seed = static_cast<unsigned long long>(rs);
    o.rig_perturbation.stage_tilt_deg = args.number("stage-tilt-deg", o.rig_perturbation.stage_tilt_deg);
    o.rig_perturbation.numerical_aperture = args.number("na", o.rig_perturbation.numerical_aperture);
  } else if (args.has("stage-tilt-deg") || args.has("na")) {
    throw UsageError("--stage-tilt-deg and --na describe a perturbed rig: add --perturbed-rig SEED");
  }

  const sim::SimReport r = sim::simulateSession(out, preset, int(size), static_cast<unsigned long long>(seed), o,
                                                stderrProgress("simulate"), &interruptToken());
  std::cerr << "simulate: " << r.conditions_written << " conditions written, " << r.conditions_skipped
            << " already present, " << r.led_renders << " LED renders in " << std::fixed << std::setprecision(1)
            << r.seconds << " s (render " << r.render_seconds << ", sensor " << r.sensor_seconds << ", merge "
            << r.merge_seconds << ", write " << r.write_seconds << ")\n";
  if (!r.warnings.empty()) {
    std::cerr << "simulate: " << r.warnings.size() << " HDR merge warnings (recorded per image as invalid_fraction):\n";
    for (size_t i = 0; i < std::min<size_t>(5, r.warnings.size()); ++i) std::cerr << "  " << r.warnings[i] << "\n";
    if (r.warnings.size() > 5) std::cerr << "  ...\n";
  }
  std::cout << out << "\n";
  return kOk;
}

const Registrar reg({"simulate", "write a simulated capture session (physically based rig)", kUsageText, runSimulate});
}  // namespace
}  // namespace md::cli
