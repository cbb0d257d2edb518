// `microdome calibrate stage SESSION --out CALDIR` and `calibrate intensity SESSION --out CALDIR`,
// both from a flat white target captured under every LED (docs/calibration.md, "Stage normal" and
// "Intensity and flat field"): the stage normal (and so the camera axis in the stage frame), and
// each LED's RGB intensity with the flat field (maps/flat_field.exr); each writes its section.
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "core/calibration/white_target.hpp"

namespace md::cli {
namespace {

// The options both commands share (the white target's reduction, the LEDs used, the positions'
// uncertainty, the intensity reference), after the one positional session folder is checked.
Json whiteTargetOptions(const Args& args) {
  if (args.positional().size() != 1) throw UsageError("expected exactly one session folder (the white-target capture)");
  Json opt = Json::object();
  if (args.has("block-px")) {
    const long long b = args.integer("block-px", 8);
    if (b < 1 || b > 256) throw UsageError("--block-px expects 1 .. 256");
    opt["block_px"] = b;
  }
  if (args.has("max-zenith-deg")) opt["max_zenith_deg"] = args.number("max-zenith-deg", 86);
  if (args.has("position-sigma-mm")) opt["position_sigma_mm"] = args.number("position-sigma-mm", 0);
  if (args.has("truth-lights")) opt["truth_lights"] = true;
  if (args.has("ball")) opt["ball"] = args.require("ball");
  return opt;
}

int runCalibrateStage(const std::vector<std::string>& argv) {
  const Args args(argv, {"json", "truth-lights"});
  args.allowOnly({"out", "json", "ball", "block-px", "max-zenith-deg", "position-sigma-mm", "truth-lights"});
  const std::string out = args.require("out");
  const Json opt = whiteTargetOptions(args);
  const Json r = calibration::calibrateStage(args.positional()[0], out, opt);
  if (args.has("json")) {
    std::cout << r.dump(2) << "\n";
    return kOk;
  }
  std::cout << std::fixed << std::setprecision(6) << "stage normal (camera frame): " << r["normal"][0].get<double>() << " "
            << r["normal"][1].get<double>() << " " << r["normal"][2].get<double>() << "\n"
            << std::setprecision(4) << "tilt " << r["tilt_deg"].get<double>() << " deg at azimuth " << r["azimuth_deg"].get<double>()
            << " deg (standard error " << r["sigma_deg"].get<double>() << " deg per axis), " << r["leds_used"].get<int>()
            << " LEDs used, light positions: " << r["light_positions"].get<std::string>() << "\n";
  if (r.contains("error_deg")) std::cout << "error against the simulator's truth: " << r["error_deg"].get<double>() << " deg\n";
  std::cout << "wrote the stage section of " << r["calibration"].get<std::string>() << " (revision " << r["revision"].get<int>() << ")\n";
  return kOk;
}

int runCalibrateIntensity(const std::vector<std::string>& argv) {
  const Args args(argv, {"json", "truth-lights"});
  args.allowOnly({"out", "json", "ball", "block-px", "max-zenith-deg", "position-sigma-mm", "poly-degree", "truth-lights"});
  const std::string out = args.require("out");
  Json opt = whiteTargetOptions(args);
  if (args.has("poly-degree")) {
    const long long d = args.integer("poly-degree", 2);
    if (d < 0 || d > 4) throw UsageError("--poly-degree expects 0 .. 4");
    opt["poly_degree"] = d;
  }
  const Json r = calibration::calibrateIntensity(args.positional()[0], out, opt);
  if (args.has("json")) {
    std::cout << r.dump(2) << "\n";
    return kOk;
  }
  std::cout << std::fixed << std::setprecision(4) << r["leds_measured"].get<size_t>() << " LEDs measured (camera RGB, mean 1 per channel); flat field "
            << r["flat_field_min"].get<double>() << " .. " << r["flat_field_max"].get<double>() << " in " << r["flat_field"].get<std::string>()
            << "; stage normal from the " << r["stage_normal_from"].get<std::string>() << "\n";
  if (r.contains("truth")) {
    const Json& t = r["truth"];
    std::cout << "against the simulator's truth (camera RGB, M x LED rgb): rms " << 100 * t["camera"]["rms"].get<double>() << " %, max "
              << 100 * t["camera"]["max"].get<double>() << " %";
    if (t.contains("flat_field")) std::cout << "; flat field rms " << 100 * t["flat_field"]["rms"].get<double>() << " %";
    std::cout << "\n";
  }
  std::cout << "wrote the intensity section of " << r["calibration"].get<std::string>() << " (revision " << r["revision"].get<int>() << ")\n";
  return kOk;
}

const Registrar regStage({"calibrate stage", "stage normal and camera axis from a white target (photometric stereo)",
                     "usage: microdome calibrate stage SESSION --out CALDIR [--ball BALL_SESSION] [--json] [--block-px N]\n"
                     "                                 [--max-zenith-deg D] [--position-sigma-mm S] [--truth-lights]\n"
                     "  SESSION holds a flat diffuse white target under every LED (point-light HDR images; on the\n"
                     "  simulated rig: simulate --preset white-target --perturbed-rig SEED --plan points). The normal\n"
                     "  of the stage in the camera frame is solved by robust weighted least squares over every LED and\n"
                     "  block of pixels with the near-field light directions (docs/calibration.md); the LEDs' unknown\n"
                     "  intensity spread is treated as noise. The light positions come from CALDIR's lights section when\n"
                     "  it has one (microdome calibrate lights), else from the session's nominal rig.\n"
                     "  --out CALDIR            the calibration folder (created when absent); its stage section is written\n"
                     "  --ball BALL_SESSION     a chrome-ball capture of the same rig under every LED: its highlights' fluxes\n"
                     "                          are the intensity reference that lets the tilt be told from the LEDs'\n"
                     "                          intensity spread (about 10x more accurate; docs/calibration.md)\n"
                     "  --json                  print the report as JSON (normal, tilt_deg, error_deg against the truth)\n"
                     "  --block-px N            block size of the medians the images are reduced to (default size/32, >= 8)\n"
                     "  --max-zenith-deg D      leave out LEDs beyond this zenith angle (default 86)\n"
                     "  --position-sigma-mm S   the light positions' uncertainty that weighs grazing LEDs down (default\n"
                     "                          1 for nominal positions, 0.3 for measured ones)\n"
                     "  --truth-lights          evaluation only: use the simulator's true LED positions\n"
                     "  Exit 2: bad options; 3: not a white-target session, too few LEDs, a calibration of another rig;\n"
                     "  4: a folder that cannot be written.",
                     runCalibrateStage});
const Registrar regIntensity({"calibrate intensity", "per-LED RGB intensity and flat field from a white target",
                     "usage: microdome calibrate intensity SESSION --out CALDIR [--json] [--block-px N] [--poly-degree D]\n"
                     "                                     [--max-zenith-deg D] [--position-sigma-mm S] [--truth-lights]\n"
                     "  SESSION holds a flat diffuse white target under every LED (as for calibrate stage). Each image is\n"
                     "  divided by the rig's model of it (cosine, 1/r^2 and stray light in the stage frame, with the stage\n"
                     "  normal from CALDIR's stage section, else solved here first); the result gives each LED's\n"
                     "  intensity (camera RGB, relative, mean 1 per channel), a flat field common to every LED\n"
                     "  (maps/flat_field.exr, mean 1) and per LED a low-order polynomial residual (docs/calibration.md).\n"
                     "  --out CALDIR          the calibration folder (created when absent); its intensity section is written\n"
                     "  --json                print the report as JSON (with the errors against the truth when simulated)\n"
                     "  --block-px N          block size for the intensities and residuals (default size/32, >= 8)\n"
                     "  --poly-degree D       degree of the per-LED residual polynomial (default 2; 0 .. 4)\n"
                     "  --ball B, --max-zenith-deg D, --position-sigma-mm S, --truth-lights: as for calibrate stage (when the\n"
                     "                        stage normal is solved here)\n"
                     "  Exit 2: bad options; 3: not a white-target session, too few LEDs, a calibration of another rig;\n"
                     "  4: a folder that cannot be written.",
                     runCalibrateIntensity});
}  // namespace
}  // namespace md::cli
