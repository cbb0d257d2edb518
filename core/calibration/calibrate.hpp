#pragma once
// One entry point for every calibration part (docs/calibration.md): what each part needs on the
// stage and in its capture plan, and running it on captured sessions into a calibration folder.
// `microdome calibrate <part>` and the studio's calibration wizard both call calibratePart, so the
// CLI and the wizard compute the same thing and report the same JSON.
#include <filesystem>
#include <string>
#include <vector>

#include "core/rig/rig.hpp"
#include "core/session/capture_plan.hpp"
#include "core/util/json_util.hpp"
#include "core/util/progress.hpp"

namespace md::calibration {

struct PartInfo {
  std::string part;          // "lights", "stage", "intensity", "color", "resolution", "stray"
  std::string title;         // "Light positions"
  std::string target;        // the simulator's preset for the target: "chrome-ball", "white-target", ...
  std::string instructions;  // one paragraph for the technician: what goes where
  bool point_lights = false; // the plan takes every LED alone (else dark + all-on only)
};
// The parts in the wizard's order.
const std::vector<PartInfo>& calibrationParts();
const PartInfo& partInfo(const std::string& part);  // InputError listing the parts when unknown

// The capture plan a part needs on `rig` (dark, all-on, and the point lights when the part uses them).
CapturePlan calibrationPlan(const Rig& rig, const std::string& part);

struct CalibrateRequest {
  std::vector<std::filesystem::path> sessions;  // the part's capture(s) (lights: one per ball placement)
  std::filesystem::path calibration_dir;        // where the section is written (created when absent)
  Json options = Json::object();                // part-specific options, as the CLI's flags
};

// Runs `part` on the request's sessions, writes its section into the calibration folder and returns
// the report `microdome calibrate <part> --json` prints (with "truth" figures when the sessions are
// simulated and carry ground_truth/rig_truth.json). Errors are md::Error kinds naming the file.
Json calibratePart(const std::string& part, const CalibrateRequest& request, const ProgressFn& progress = {},
                   const CancelToken* cancel = nullptr);

}  // namespace md::calibration
