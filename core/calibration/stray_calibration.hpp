#pragma once
// The dome's stray light from chrome-ball captures (`microdome calibrate stray`, the paper's
// Section 3.2 and Fig. 7b; docs/calibration.md "Stray light"): per LED, the matte stage in the
// ball's cast shadow sees only the light the dome scatters, the stage beside it that plus the LED's
// direct light, so their ratio is the stray fraction of the direct light on a flat surface
// (Rig::strayIrradiance's definition). The fractions against the LEDs' polar angles give the
// model's zenith and grazing values by a robust straight-line fit in the polar angle.
#include <filesystem>
#include <string>
#include <vector>

#include "core/calibration/chrome_ball.hpp"
#include "core/util/json_util.hpp"
#include "core/util/progress.hpp"

namespace md {
class Session;
}

namespace md::calibration {

struct StrayOptions {
  double ball_margin_px = 0;      // stage pixels this close to the ball are left out (its glow through the PSF); 0: max(10, 0.2 R)
  double shadow_margin_px = 3;    // and this close to the shadow's edge
  int min_shadow_pixels = 30;     // an LED whose shadow shows fewer stage pixels is skipped
};

struct StraySample {
  int id = 0;
  std::string condition;
  double polar_deg = 0;    // the LED's polar angle (its highlight's mirror direction)
  double ratio = 0;        // stray / direct on the stage
  int shadow_pixels = 0, lit_pixels = 0;
};

struct StrayCalibration {
  double zenith = 0, grazing = 0;  // fraction(theta) = zenith + (grazing - zenith) theta / 90°
  double rms = 0;                  // RMS of the samples about the line
  std::vector<StraySample> samples;
  int skipped = 0;                 // LEDs without enough shadow on the stage
  BallFit ball;
  std::string session;
  bool has_truth = false;
  double truth_zenith = 0, truth_grazing = 0;
};

StrayCalibration calibrateStray(const Session& s, const StrayOptions& opt = {}, const ProgressFn& progress = {},
                                const CancelToken* cancel = nullptr);
Json straySection(const StrayCalibration& c);
Json strayReport(const StrayCalibration& c);
// calibrate stray: measures, writes the calibration's "stray" section, returns the report.
Json runStrayCalibration(const Session& s, const std::filesystem::path& calibration_dir, const Json& options,
                         const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

}  // namespace md::calibration
