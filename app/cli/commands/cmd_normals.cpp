// `microdome normals S [--method sh|ps]`: initial normals (results/normals_sh.exr or normals_ps.exr
// + albedo_ps.exr, and results/normals.exr). Also the "normals" evaluator of `microdome evaluate`.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>

#include "command.hpp"
#include "core/evaluation/ground_truth.hpp"
#include "core/normals/normals_session.hpp"
#include "core/session/session.hpp"
#include "evaluate_registry.hpp"

namespace md::cli {
namespace {

int runNormals(const std::vector<std::string>& argv) {
  const Args args(argv, {"no-hole-correction", "no-outliers", "quiet", "keep-current", "ps-stray"});
  args.allowOnly({"method", "no-hole-correction", "no-outliers", "quiet", "keep-current", "ps-stray", "lm-iterations",
                  "dark-fraction", "bright-fraction", "near-field-passes", "ring-weight", "shadows",
                  "glossy-residual"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one session folder");
  Session s = Session::open(args.positional()[0]);
  const SessionLock lock = s.lockForWriting("normals");  // a second writer is refused (exit 4)
  normals::SessionNormalsOptions o;
  if (args.has("method")) o.method = normals::parseMethod(args.get("method"));
  o.sh.hole_correction = !args.has("no-hole-correction");
  o.sh.replace_outliers = !args.has("no-outliers");
  o.sh.lm_iterations = int(args.integer("lm-iterations", o.sh.lm_iterations));
  o.sh.ring_weight = args.number("ring-weight", o.sh.ring_weight);
  if (args.has("shadows")) o.sh_shadows = normals::parseShadows(args.get("shadows"));
  o.ps.dark_fraction = args.number("dark-fraction", o.ps.dark_fraction);
  o.ps.bright_fraction = args.number("bright-fraction", o.ps.bright_fraction);
  o.ps.near_field_passes = int(args.integer("near-field-passes", o.ps.near_field_passes));
  o.ps.glossy_residual = args.number("glossy-residual", o.ps.glossy_residual);
  o.ps.stray_light = args.has("ps-stray");
  o.write_current = !args.has("keep-current");
  const auto rep = normals::computeSessionNormals(s, o, args.has("quiet") ? ProgressFn{} : stderrProgress("normals"),
                                                  &interruptToken());
  std::cout << "normals (" << normals::methodName(rep.method) << ") in " << std::fixed << std::setprecision(1)
            << rep.seconds << " s -> results/normals_" << normals::methodName(rep.method) << ".exr"
            << (o.write_current ? ", results/normals.exr" : "") << "\n";
  for (auto it = rep.summary.begin(); it != rep.summary.end(); ++it)
    if (it.key() != "method" && it.key() != "seconds") std::cout << "  " << it.key() << ": " << it->dump() << "\n";
  return kOk;
}

const Registrar reg({"normals", "initial normals from the SH patterns (or Lambertian photometric stereo)",
                     "usage: microdome normals SESSION [--method sh|ps] [options]\n"
                     "  sh (default when the plan has SH patterns): shape from specular reflection with a\n"
                     "     diffuse lobe, fitted per pixel to the 16 SH responses predicted over the dome's actual\n"
                     "     LEDs; zenith-hole correction from the ring of point lights around the hole.\n"
                     "     Writes results/normals_sh.exr, and the photometric-stereo normals it computes for\n"
                     "     the cast shadows as results/normals_ps.exr (the SVBRDF fit uses both).\n"
                     "  ps: robust Lambertian photometric stereo from the point-light images (shadows and\n"
                     "     highlights rejected). Writes results/normals_ps.exr and results/albedo_ps.exr.\n"
                     "  Both also write results/normals.exr (the current best normals) unless --keep-current.\n"
                     "  --no-hole-correction   sh: skip the ring refit of hole pixels\n"
                     "  --no-outliers          sh: keep outliers (no neighbourhood replacement)\n"
                     "  --lm-iterations N      sh: Levenberg-Marquardt iterations per pixel (12)\n"
                     "  --ring-weight W        sh: weight of the ring's point-light equations (1)\n"
                     "  --shadows ps|sh|none   sh: cast-shadow visibility from the relief of the PS normals (ps,\n"
                     "                         default), of a first SH pass (sh), or no shadows (none)\n"
                     "  --dark-fraction F      ps: darkest fraction left out first (0.25)\n"
                     "  --bright-fraction F    ps: brightest fraction left out first (0.10)\n"
                     "  --near-field-passes N  ps: 2 = re-solve at the integrated heights (1)\n"
                     "  --glossy-residual R    ps: a pixel whose Lambertian fit's relative residual exceeds R\n"
                     "                         takes its specular lobe's centre as its normal (0.2; 0 = off)\n"
                     "  --ps-stray             ps: the dome's stray light as a fourth unknown (helps metals,\n"
                     "                         hurts fabrics and paints: docs/normals-and-heights.md)\n"
                     "  --quiet                no progress on stderr",
                     runNormals});

// The whole-map errors, each map's error by true slope, and with the simulator's material map
// each map's error by material.
Json evalNormals(const Session& s, const Args&) {
  const bool byMaterial = std::filesystem::exists(s.groundTruthDir() / "material_ids.png");
  std::optional<eval::GroundTruth> gt;  // read once, when a map is there to split
  return normals::evaluateSessionNormals(s, [&](const cv::Mat& n, const cv::Mat& truth, const cv::Mat& mask) {
    Json more{{"slopes", eval::normalErrorBySlope(n, truth, mask)}};
    if (byMaterial) {
      if (!gt) gt = eval::loadGroundTruth(s);
      more["materials"] = eval::normalErrorByMaterial(n, *gt, mask);
    }
    return more;
  });
}

const EvaluatorRegistrar evalReg({"normals", 30, evalNormals});

}  // namespace
}  // namespace md::cli
