#pragma once
// Autofocus and focus stacks on a rig (docs/focus.md). Both drive the rig's Z stage and camera (and
// its dome, for the lighting) through the blocking helpers of devices/api/sync.hpp, so they run in
// the thread that owns the devices, like the capture engine.
//
// Autofocus is a coarse-to-fine search: one metering frame at the start, a coarse sweep over the
// search range, halving brackets around the best Z, then a fine symmetric grid; the result is the
// middle of the focus curve's half-maximum crossings (robust to the flat top that a depth of field
// and a relief give), refined by a parabola where the curve is peaked. At most `max_frames` frames.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/focus/focus_measure.hpp"
#include "core/util/json_util.hpp"
#include "core/util/progress.hpp"
#include "devices/rig/rig_file.hpp"

namespace md::dev {
class SimWorld;
}

namespace md::focus {

// The lighting while focusing: every LED, or the oblique ring (20..60 degrees of elevation), which
// puts no glint of a flat, shiny surface into the camera.
enum class Lighting { AllOn, Oblique };
const char* lightingName(Lighting l);  // "all", "oblique"
std::optional<Lighting> parseLighting(const std::string& s);

// The measure chosen by the comparison over simulated scenes (docs/focus.md, tests/focus).
inline constexpr Measure kDefaultMeasure = Measure::Brenner;

struct AutofocusOptions {
  Measure measure = kDefaultMeasure;
  cv::Rect roi;                    // empty: the whole frame
  std::optional<double> start_um;  // default: where the stage is
  double range_um = 500;           // the focus is searched within start ± range (and the stage's limits)
  int max_frames = 25;
  double depth_of_field_um = 0;    // 0: the simulated scene's, else 50
  Lighting lighting = Lighting::AllOn;
  double level = 1.0;              // LED level in [0, 1]
  bool meter = true;               // adapt the exposure from the first frame
  const CancelToken* cancel = nullptr;
  void validate() const;           // md::InputError naming the field
};

struct AutofocusResult {
  double z_um = 0, start_um = 0;
  int frames = 0;
  std::vector<std::pair<double, double>> samples;  // (Z, measure) in the order taken
  double measure_at_focus = 0;
  double exposure_us = 0;
  double depth_of_field_um = 0;
  double wall_s = 0;
  std::string measure, lighting;
  Json toJson() const;
};

// `devices` open, with a camera and a stage with a Z axis (a dome is optional). Throws md::InputError
// (options, no stage, a start beyond the stage's limits), md::dev::DeviceFailure, md::Cancelled.
AutofocusResult autofocus(dev::RigDevices& devices, const AutofocusOptions& options, dev::SimWorld* sim = nullptr);

struct StackOptions {
  double from_um = 0, to_um = 0;
  double step_um = 0;              // 0: half the depth of field
  double depth_of_field_um = 0;    // 0: the simulated scene's, else 50
  std::filesystem::path out;       // a new folder
  Lighting lighting = Lighting::AllOn;
  double level = 1.0;
  std::optional<double> exposure_us;  // default: metered at the middle of the range
  bool truth = true;               // simulated rigs: write the truth
  const CancelToken* cancel = nullptr;
  ProgressFn progress;
  void validate() const;
};

struct StackReport {
  std::filesystem::path dir;
  int frames = 0;
  double step_um = 0, exposure_us = 0, wall_s = 0;
  bool truth = false;
  Json toJson() const;
};

// Takes frames from `from_um` to `to_um` and writes them with stack.json (core/focus/stack_file.hpp).
// Throws md::InputError (a Z beyond the stage's limits, an existing folder, too many frames),
// md::IoError, md::dev::DeviceFailure, md::Cancelled; the folder is removed on failure.
StackReport captureStack(dev::RigDevices& devices, const StackOptions& options, dev::SimWorld* sim = nullptr);

// The LED levels for a lighting (one level per LED of `led_count`).
std::vector<float> lightingLevels(Lighting l, int led_count, double level, dev::SimWorld* sim);

}  // namespace md::focus
