// `microdome calibrate stray SESSION --out CALDIR`: the dome's stray light against each LED's polar
// angle from a chrome-ball capture (the paper's Fig. 7b; docs/calibration.md, "Stray light"); writes
// the calibration's "stray" section {zenith, grazing, samples}.
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "core/calibration/stray_calibration.hpp"
#include "core/session/session.hpp"

namespace md::cli {
namespace {

int runCalibrateStray(const std::vector<std::string>& argv) {
  const Args args(argv, {"json"});
  args.allowOnly({"out", "json", "ball-margin-px"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one session folder (a chrome-ball capture)");
  const std::string out = args.require("out");
  Json opt = Json::object();
  if (args.has("ball-margin-px")) {
    const double m = args.number("ball-margin-px", 0);
    if (!(m > 0)) throw UsageError("--ball-margin-px expects a positive number of pixels");
    opt["ball_margin_px"] = m;
  }
  const Session s = Session::open(args.positional()[0], Session::Mode::ReadOnly);
  const Json r = calibration::runStrayCalibration(s, out, opt, args.has("json") ? ProgressFn() : stderrProgress("calibrate stray"), &interruptToken());
  if (args.has("json")) {
    std::cout << r.dump(2) << "\n";
    return kOk;
  }
  std::cout << std::fixed << std::setprecision(4) << "stray light: " << r["zenith"].get<double>() << " of the direct light at the zenith, "
            << r["grazing"].get<double>() << " at grazing (RMS " << r["rms"].get<double>() << ", " << r["sample_count"].get<int>() << " LEDs, "
            << r["skipped_leds"].get<int>() << " without a visible shadow)\n";
  if (r.contains("truth"))
    std::cout << "the simulator's model: " << r["truth"]["zenith"].get<double>() << " / " << r["truth"]["grazing"].get<double>() << "\n";
  std::cout << "wrote the stray section of " << r["calibration"].get<std::string>() << " (revision " << r["revision"].get<int>() << ")\n";
  return kOk;
}

const Registrar reg({"calibrate stray", "the dome's stray light against the LEDs' polar angle, from a chrome ball",
                     "usage: microdome calibrate stray SESSION --out CALDIR [--json] [--ball-margin-px M]\n"
                     "  SESSION is a chrome-ball capture with an all-on and the point-light HDR images (the light-position\n"
                     "  capture will do). Per LED, the matte stage in the ball's cast shadow (scattered light only) against\n"
                     "  the stage beside it (direct + scattered) gives the stray fraction of the direct light; a robust\n"
                     "  line in the polar angle gives the model's zenith and grazing fractions (docs/calibration.md).\n"
                     "  --out CALDIR        the calibration folder (created when absent); its stray section is written\n"
                     "  --json              print the report (zenith, grazing, samples; the simulator's values as truth)\n"
                     "  --ball-margin-px M  leave out the stage this close to the ball (default max(10, 0.2 radius))\n"
                     "  Exit 2: bad options; 3: no ball or two balls, too few LEDs casting a visible shadow, a calibration\n"
                     "  of another rig; 4: no session there, a folder that cannot be written.",
                     runCalibrateStray});
}  // namespace
}  // namespace md::cli
