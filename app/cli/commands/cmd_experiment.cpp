// `microdome experiment merl|roughness`: the paper's synthetic experiments end to end (simulate,
// fit, compare with the ground truth). docs/evaluation.md
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "core/evaluation/experiments.hpp"
#include "core/util/error.hpp"

namespace md::cli {
namespace {

const char* kMerlUsage =
    "usage: microdome experiment merl --out DIR [--materials all|N|NAME,NAME...] [--size PX] [options]\n"
    "  For each MERL material: simulate roughness-s3 with that single material, fit one basis (K=1),\n"
    "  and compare the recovered BRDF with the true SGD BRDF along the 135 degree slice (paper Fig. 10).\n"
    "  --out DIR          work folder (one session per material) and DIR/merl.json with the results\n"
    "  --materials M      all (default, 100), the first N of the table, or names separated by commas\n"
    "  --size PX          field size (default 64)\n"
    "  --lights all|N     point lights (default all 374)\n"
    "  --seed N           simulation seed (default 1)\n"
    "  --iterations N     fit iterations (default the fit's)\n"
    "  --init sh|ps|truth initial normals: SH-pattern normals (default, the paper's pipeline), the\n"
    "                     fit's own photometric stereo (no SH patterns simulated; faster) or the\n"
    "                     simulator's true normals (a diagnostic)\n"
    "  --ndf mono|rgb     one NDF per basis (the paper's model, default) or one per colour channel\n"
    "  --paper, --fresnel constant|theta-d, --stray-light on|off|auto, --cast-shadows on|off,\n"
    "  --shadow-ratio F, --normal-prior-deg D\n"
    "                     the fit's options of the same names (microdome fit --help; defaults the fit's)\n"
    "  --no-stray, --no-shadows  simulate without stray light / cast shadows (diagnostics)\n"
    "  --no-noise         simulate without sensor noise (a diagnostic)\n"
    "  --fixed-normals    the fit keeps its initial normals (a diagnostic; with --init truth)\n"
    "  --ideal            what the model alone can recover: no noise, stray light, cast shadows,\n"
    "                     LED spread or drift; the fit keeps the true normals and fits the paper's\n"
    "                     model (a diagnostic; docs/evaluation.md)\n"
    "  --discard-sessions remove each session after measuring it\n";

const char* kRoughUsage =
    "usage: microdome experiment roughness --out DIR [--size PX] [options]\n"
    "  Simulates roughness-s1..s4, fits each, and compares the normal deviation of the fitted normals\n"
    "  with that of the true normals; reports R^2 of the linear fit (paper Fig. 9).\n"
    "  --out DIR          work folder (one session per preset) and DIR/roughness.json\n"
    "  --size PX          field size (default 64)\n"
    "  --lights all|N     point lights (default all 374)\n"
    "  --seed N           simulation seed (default 1)\n"
    "  --k K              bases of the fit (default 1)\n"
    "  --iterations N     fit iterations (default the fit's)\n"
    "  --init sh|ps|truth initial normals: SH-pattern normals (default, the paper's pipeline), the\n"
    "                     fit's own photometric stereo (no SH patterns simulated; faster) or the\n"
    "                     simulator's true normals (a diagnostic)\n"
    "  --ndf mono|rgb     one NDF per basis (the paper's model, default) or one per colour channel\n"
    "  --paper, --fresnel constant|theta-d, --stray-light on|off|auto, --cast-shadows on|off,\n"
    "  --shadow-ratio F, --normal-prior-deg D\n"
    "                     the fit's options of the same names (microdome fit --help; defaults the fit's)\n"
    "  --no-stray, --no-shadows  simulate without stray light / cast shadows (diagnostics)\n"
    "  --discard-sessions remove each session after measuring it\n";

eval::ExperimentOptions commonOptions(const Args& args) {
  eval::ExperimentOptions o;
  o.work_dir = args.require("out");
  o.size = static_cast<int>(args.integer("size", 64));
  if (o.size < 16 || o.size > 4096) throw UsageError("--size must be 16..4096");
  const long long seed = args.integer("seed", 1);
  if (seed < 0) throw UsageError("--seed must be >= 0");
  o.seed = static_cast<unsigned long long>(seed);
  const std::string lights = args.get("lights", "all");
  if (lights != "all") {
    const long long n = args.integer("lights", 0);
    if (n <= 0) throw UsageError("--lights expects 'all' or a positive number");
    o.point_lights = static_cast<int>(n);
  }
  if (args.has("iterations")) {
    const long long n = args.integer("iterations", 0);
    if (n < 1) throw UsageError("--iterations must be >= 1");
    o.fit.max_iterations = static_cast<int>(n);
  }
  o.keep_sessions = !args.has("discard-sessions");
  o.sim.render.stray_light = !args.has("no-stray");
  o.sim.render.shadows = !args.has("no-shadows");
  if (args.has("ideal")) eval::applyIdealSettings(o);  // the flags below still override it
  if (args.has("paper")) svbrdf::applyPaperSettings(o.fit);
  if (args.has("no-noise")) o.sim.sensor.noise = false;
  if (args.has("fixed-normals")) o.fit.refine_normals = false;
  o.initial_normals = args.oneOf("init", {"sh", "ps", "truth"}, o.initial_normals);
  o.fit.ndf_per_channel = args.oneOf("ndf", {"mono", "rgb"}, o.fit.ndf_per_channel ? "rgb" : "mono") == "rgb";
  o.fit.fresnel_theta_d =
      args.oneOf("fresnel", {"constant", "theta-d"}, o.fit.fresnel_theta_d ? "theta-d" : "constant") == "theta-d";
  {
    const std::string stray = args.oneOf("stray-light", {"on", "off", "auto"},
                                         o.fit.stray_light ? "on" : o.fit.stray_light_auto ? "auto" : "off");
    o.fit.stray_light = stray == "on";
    o.fit.stray_light_auto = stray == "auto";
  }
  o.fit.cast_shadows = args.oneOf("cast-shadows", {"on", "off"}, o.fit.cast_shadows ? "on" : "off") == "on";
  o.fit.shadow_ratio = args.number("shadow-ratio", o.fit.shadow_ratio);
  if (!(o.fit.shadow_ratio >= 0 && o.fit.shadow_ratio < 1)) throw UsageError("--shadow-ratio must be in [0, 1)");
  o.fit.normal_prior_deg = args.number("normal-prior-deg", o.fit.normal_prior_deg);
  if (!(o.fit.normal_prior_deg >= 0 && o.fit.normal_prior_deg <= 90)) throw UsageError("--normal-prior-deg must be 0..90");
  return o;
}

std::vector<std::string> parseMaterials(const std::string& s) {
  std::vector<std::string> out;
  if (s == "all") return out;
  char* end = nullptr;
  const long n = std::strtol(s.c_str(), &end, 10);
  if (!s.empty() && *end == '\0') {
    if (n < 1 || n > static_cast<long>(sim::merlMaterials().size())) throw UsageError("--materials N must be 1..100");
    for (long i = 0; i < n; ++i) out.push_back(sim::merlMaterials()[static_cast<size_t>(i)].name);
    return out;
  }
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ','))
    if (!tok.empty()) out.push_back(tok);
  if (out.empty()) throw UsageError("--materials expects all, a count or names");
  return out;
}

int runMerl(const std::vector<std::string>& argv) {
  const Args args(argv, {"discard-sessions", "no-stray", "no-shadows", "paper", "ideal", "no-noise", "fixed-normals"});
  args.allowOnly({"out", "materials", "size", "lights", "seed", "iterations", "discard-sessions", "init", "no-stray", "no-shadows",
                  "ndf", "stray-light", "cast-shadows", "shadow-ratio", "fresnel", "paper", "ideal", "no-noise", "fixed-normals", "normal-prior-deg"});
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  const eval::ExperimentOptions o = commonOptions(args);
  const auto materials = parseMaterials(args.get("materials", "all"));
  std::filesystem::create_directories(o.work_dir);
  const eval::MerlSummary sum = eval::runMerlExperiment(materials, o, stderrProgress("experiment merl"), &interruptToken());
  writeJsonFile(o.work_dir / "merl.json", sum.toJson(true));
  std::cout << std::left << std::setw(28) << "material" << std::right << std::setw(12) << "slice_err" << std::setw(12)
            << "brdf_err" << std::setw(10) << "seconds" << "\n";
  for (const auto& r : sum.rows)
    std::cout << std::left << std::setw(28) << r.material << std::right << std::fixed << std::setprecision(4) << std::setw(12)
              << r.slice_error << std::setw(12) << r.brdf_error << std::setprecision(1) << std::setw(10) << r.seconds << "\n";
  std::cout << "median slice error " << std::setprecision(4) << sum.median_slice_error << " over " << sum.rows.size()
            << " materials (mean " << sum.mean_slice_error << ", max " << sum.max_slice_error << "); views within 10 deg of the normal "
            << sum.median_slice_error_central << ", mirror side beyond 20 deg " << sum.median_slice_error_mirror_side << "; results in "
            << (o.work_dir / "merl.json").string() << "\n";
  return kOk;
}

int runRoughness(const std::vector<std::string>& argv) {
  const Args args(argv, {"discard-sessions", "no-stray", "no-shadows", "paper"});
  args.allowOnly({"out", "size", "lights", "seed", "k", "iterations", "discard-sessions", "init", "no-stray", "no-shadows", "ndf", "stray-light", "cast-shadows", "shadow-ratio", "fresnel", "paper", "normal-prior-deg"});
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  eval::ExperimentOptions o = commonOptions(args);
  const long long k = args.integer("k", 1);
  if (k < 1 || k > 16) throw UsageError("--k must be 1..16");
  o.fit.K = static_cast<int>(k);
  std::filesystem::create_directories(o.work_dir);
  const eval::RoughnessSummary sum = eval::runRoughnessExperiment(o, stderrProgress("experiment roughness"), &interruptToken());
  writeJsonFile(o.work_dir / "roughness.json", sum.toJson());
  std::cout << std::left << std::setw(16) << "preset" << std::right << std::setw(10) << "Ra_um" << std::setw(12) << "ours_deg"
            << std::setw(12) << "truth_deg" << std::setw(12) << "err_deg" << "\n";
  for (const auto& r : sum.rows)
    std::cout << std::left << std::setw(16) << r.preset << std::right << std::fixed << std::setprecision(3) << std::setw(10)
              << r.ra_um << std::setw(12) << r.ours_deg << std::setw(12) << r.truth_deg << std::setw(12)
              << r.mean_angular_error_deg << "\n";
  std::cout << "R^2 = " << std::setprecision(5) << sum.fit.r2 << " (slope " << sum.fit.slope << ", intercept "
            << sum.fit.intercept << "); results in " << (o.work_dir / "roughness.json").string() << "\n";
  return kOk;
}

const Registrar regMerl({"experiment merl", "MERL experiment (Fig. 10): 135-degree slice error per material", kMerlUsage, runMerl});
const Registrar regRough({"experiment roughness", "roughness experiment (Fig. 9): normal deviation R^2 over s1..s4", kRoughUsage,
                          runRoughness});

}  // namespace
}  // namespace md::cli
