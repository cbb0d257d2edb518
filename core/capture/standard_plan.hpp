#pragma once
// The standard capture plan: the sequence of light conditions a MicroDome session captures
// (used by the simulator and the capture engine). Contract: /work/notes/SCIENCE-CONTRACTS.md.
#include <vector>

#include "core/rig/rig.hpp"
#include "core/session/capture_plan.hpp"

namespace md {

struct StandardPlanOptions {
  bool point_lights = true;  // one condition per LED ("L000"...)
  bool sh_patterns = true;   // the level-3 SH patterns from md::sh::shPatternConditions
  int all_on_every = 10;     // an all-on frame after every this many conditions (0 = only first and last);
                             // 10 keeps time interpolation of the drift below 0.05 px (docs/hdr-and-registration.md)
  bool dark = true;          // a dark frame first
  std::vector<double> exposures_us{250, 2000, 16000};  // the bracket of every lit condition
  double seconds_per_frame = 0.5;  // capture time per frame (exposure + readout + LED switching)

  // Throws InputError when exposures are empty/non-positive/non-finite, all_on_every < 0 or
  // seconds_per_frame < 0.
  void validate() const;
};

// Order: dark, all_on, SH patterns, point lights, an all-on frame after every `all_on_every`
// conditions and at the end (ids "ALLON_000"...). time_s filled from seconds_per_frame × frames
// (time_s of a condition = the start time of its first frame plus half its bracket duration).
CapturePlan standardCapturePlan(const Rig& rig, const StandardPlanOptions& opt = {});

// Id of the k-th all-on condition: "ALLON_000"...
std::string allOnConditionId(int k);
inline constexpr const char* kDarkConditionId = "DARK";

}  // namespace md
