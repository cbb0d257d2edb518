// `microdome calibrate lights SESSION [SESSION2 ...] --out CALDIR`: the LEDs' 3D positions from a
// chrome ball (one session per ball placement): the ball's outline on the all-on image, each LED's
// highlight on its point-light image, the mirror reflection of the view, and rays from the ball's
// centre onto the dome's radius by robust least squares (docs/calibration.md, "Light positions");
// writes the calibration's "lights" section and a map of measured against nominal positions.
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "core/calibration/light_calibration.hpp"
#include "core/session/session.hpp"

namespace md::cli {
namespace {

int runCalibrateLights(const std::vector<std::string>& argv) {
  const Args args(argv, {"json"});
  args.allowOnly({"out", "json", "plot", "dome-radius-mm", "ball-radius-um"});
  if (args.positional().empty()) throw UsageError("expected one or more session folders (chrome-ball captures, one per placement)");
  const std::string out = args.require("out");
  Json opt = Json::object();
  if (args.has("plot")) opt["plot"] = args.get("plot");
  if (args.has("dome-radius-mm")) {
    const double r = args.number("dome-radius-mm", 0);
    if (!(r > 0)) throw UsageError("--dome-radius-mm expects a positive radius in mm");
    opt["dome_radius_mm"] = r;
  }
  if (args.has("ball-radius-um")) {
    const double r = args.number("ball-radius-um", 0);
    if (!(r > 0)) throw UsageError("--ball-radius-um expects the ball's positive radius in µm");
    opt["ball_radius_um"] = r;
  }
  std::vector<Session> ss;
  for (const auto& p : args.positional()) ss.push_back(Session::open(p, Session::Mode::ReadOnly));
  std::vector<const Session*> ptrs;
  for (const auto& s : ss) ptrs.push_back(&s);
  const Json r = calibration::runLightCalibration(ptrs, out, opt, args.has("json") ? ProgressFn() : stderrProgress("calibrate lights"),
                                                  &interruptToken());
  if (args.has("json")) {
    std::cout << r.dump(2) << "\n";
    return kOk;
  }
  std::cout << std::fixed << std::setprecision(3);
  for (const auto& p : r["placements"])
    std::cout << p["session"].get<std::string>() << ": ball at (" << p["centre_px"][0].get<double>() << ", " << p["centre_px"][1].get<double>()
              << ") px, radius " << p["radius_px"].get<double>() << " px (outline RMS " << p["outline_rms_px"].get<double>() << " px), "
              << p["highlights"].get<int>() << " highlights\n";
  std::cout << r["led_count"].get<int>() << " LEDs on a dome of radius " << r["dome_radius_mm"].get<double>() << " mm; mean offset from nominal "
            << r.value("mean_offset_from_nominal_deg", 0.0) << " deg, " << r.value("mean_offset_from_nominal_mm", 0.0) << " mm; mean ray residual "
            << r["mean_residual_deg"].get<double>() << " deg\n";
  if (r.contains("truth"))
    std::cout << "against the simulator's truth: mean " << r["mean_error_deg"].get<double>() << " deg, " << r["mean_error_mm"].get<double>()
              << " mm (nominal rig: " << r["truth"]["nominal"]["mean_error_deg"].get<double>() << " deg, "
              << r["truth"]["nominal"]["mean_error_mm"].get<double>() << " mm)\n";
  for (const auto& w : r["warnings"]) std::cerr << "warning: " << w.get<std::string>() << "\n";
  std::cout << "plot: " << r["plot"].get<std::string>() << "\nwrote the lights section of " << r["calibration"].get<std::string>()
            << " (revision " << r["revision"].get<int>() << ")\n";
  return kOk;
}

const Registrar reg({"calibrate lights", "LED positions from a chrome ball (one session per ball placement)",
                     "usage: microdome calibrate lights SESSION [SESSION2 ...] --out CALDIR [--json] [--plot FILE.svg]\n"
                     "                                  [--dome-radius-mm R] [--ball-radius-um R]\n"
                     "  Each SESSION holds a chrome ball resting on the stage: an all-on HDR image and the LEDs' point-light\n"
                     "  HDR images (on the simulated rig: simulate --preset chrome-ball --perturbed-rig SEED --plan points;\n"
                     "  another --seed moves the ball). The ball is found by a sub-pixel circle fit on the all-on image, each\n"
                     "  highlight to sub-pixel accuracy, its mirror direction from the ball's normal, and the LED's position\n"
                     "  where the rays of every placement meet the dome's radius (robust least squares; docs/calibration.md).\n"
                     "  --out CALDIR        the calibration folder (created when absent); its lights section is written\n"
                     "  --json              print the report: per LED position_mm (camera frame), residual_deg, residual_mm;\n"
                     "                      mean_error_deg and mean_error_mm against the simulator's truth (and the nominal\n"
                     "                      rig's) when the session has ground_truth/rig_truth.json\n"
                     "  --plot FILE.svg     the measured-against-nominal map (default CALDIR/maps/lights.svg)\n"
                     "  --dome-radius-mm R  the dome's radius about the field centre (default: the nominal rig's)\n"
                     "  --ball-radius-um R  the ball's known radius in µm (its specification) instead of the outline's\n"
                     "  Exit 2: bad options; 3: no ball or two balls, a highlight saturated or outside the ball, sessions of\n"
                     "  different rigs, a calibration of another rig; 4: no session there, a folder that cannot be written.",
                     runCalibrateLights});
}  // namespace
}  // namespace md::cli
