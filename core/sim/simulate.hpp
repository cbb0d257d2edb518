#pragma once
// `microdome simulate`: a complete simulated session (docs/simulator.md). Renders every condition
// of the standard capture plan for a preset sample, simulates each exposure bracket as 16-bit raw
// frames (noise, saturation), merges them with md::hdr::mergeBracket into hdr/, and writes the
// ground truth (ground_truth/: normals.exr, height_um.exr, material_ids.png, materials.json,
// albedo.exr, drift.json, sample.json). Memory is bounded by the image size and the number of
// pattern conditions (never by the number of lights); resumable; cancellable.
#include <filesystem>
#include <string>

#include "core/capture/standard_plan.hpp"
#include "core/session/session.hpp"
#include "core/sim/effects.hpp"
#include "core/sim/render.hpp"
#include "core/sim/rig_truth.hpp"
#include "core/sim/sample.hpp"
#include "core/sim/sensor.hpp"
#include "core/util/progress.hpp"

namespace md::sim {

struct SimOptions {
  StandardPlanOptions plan;       // which conditions (dark, all-on, SH patterns, point lights), brackets
  int point_lights = -1;          // -1: all LEDs; N > 0: N point-light conditions evenly spread over the LEDs
  RenderOptions render;
  SensorOptions sensor;
  DriftOptions drift;             // default none; the CLI's --drift-px sets max_px
  DefocusOptions defocus;
  double led_intensity_spread = 0.03;  // coefficient of variation of the LEDs' brightness
  double led_colour_spread = 0.01;     // per-channel relative variation of the LEDs' colour
  // A rig that needs calibrating (seed != 0): the session records the nominal rig, the renderer
  // uses the perturbed truth (LED positions, stage tilt, intensities, PSF, colour mixing,
  // vignetting; ground_truth/rig_truth.json). The LED spreads above then do not apply.
  RigPerturbation rig_perturbation;
  double pixel_pitch_um = 0.62;
  // A window of a larger object (a mosaic's tile, SampleSpec::object_px / origin_px): 0 = the field
  // is the object.
  int object_px = 0;
  cv::Point2d origin_px{0, 0};
  int extra_margin_px = 0;             // more margin around the field (cast shadows from beyond it)
  // Seeds the capture's noise and drift (0: `seed`). The sample and the rig come from `seed`, so
  // tiles of one mosaic share the object and the rig, each with its own noise.
  unsigned long long capture_seed = 0;
  std::string material_override;       // MERL material replacing the preset's materials ("" = none)
  bool keep_frames = false;            // also write frames/ (large)
  double accumulator_budget_mb = 1024; // pattern accumulators beyond this are done in extra passes
  void validate() const;
  Json toJson() const;                 // recorded in the session's history
};

struct SimReport {
  int conditions_total = 0;
  int conditions_written = 0;
  int conditions_skipped = 0;  // HDR already present (resume)
  int led_renders = 0;
  double seconds = 0;
  double render_seconds = 0, sensor_seconds = 0, merge_seconds = 0, write_seconds = 0;
  int passes = 0;
  std::vector<std::string> warnings;
};

// The rig a simulated session records: the default 374-LED dome, camera size x size at the given
// pitch, and LED brightness/colour spread drawn from `seed` (none when the rig is perturbed: the
// nominal rig then has every LED at 1).
Rig simulatedRig(int size, unsigned long long seed, const SimOptions& opt = {});
// The rig's true state for these options (unperturbed: equal to simulatedRig).
RigTruth simulatedRigTruth(int size, unsigned long long seed, const SimOptions& opt = {});

// Writes ground_truth/ (normals.exr, height_um.exr, material_ids.png, albedo.exr, materials.json,
// sample.json, drift.json = `driftDoc`) of the sample's field into the session. Used by `simulate` and
// by captures on the simulated rig.
// With a perturbed `truth`, also ground_truth/rig_truth.json.
void writeGroundTruth(Session& s, const Sample& sample, const Json& driftDoc, const RigTruth* truth = nullptr);

// Creates (or resumes) the session in `out_dir`. A folder holding a different simulation (preset,
// seed, size) is refused with InputError. Throws md::Cancelled when `cancel` fires (what was
// written stays valid; run again to resume).
SimReport simulateSession(const std::filesystem::path& out_dir, const std::string& preset, int size,
                          unsigned long long seed, const SimOptions& options = {}, const ProgressFn& progress = {},
                          const CancelToken* cancel = nullptr);

}  // namespace md::sim
