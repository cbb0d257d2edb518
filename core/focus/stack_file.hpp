#pragma once
// The focus-stack folder that `microdome focus stack` writes and `microdome focus fuse DIR` reads:
//   DIR/stack.json       {"format": "microdome-focus-stack", "version": 1, "step_um", "depth_of_field_um",
//                         "exposure_us", "black_level_dn", "white_level_dn",
//                         "frames": [{"file": "frames/slice_000.png", "z_um": -40}, ...],
//                         "truth": {"all_in_focus": "truth/all_in_focus.exr", "focus_z_um": "truth/focus_z_um.exr",
//                                   "height_um": "truth/height_um.exr"}}   (simulated rigs only)
//   DIR/frames/*.png     the raw frames (16-bit, the camera's codes)
//   DIR/truth/*.exr      simulated rigs: the all-in-focus render in the frames' codes (noiseless), the
//                        stage Z at which each pixel is in focus, the sample's height
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/util/json_util.hpp"

namespace md::focus {

struct StackFrame {
  std::string file;  // relative to the folder
  double z_um = 0;
};

struct StackFile {
  std::vector<StackFrame> frames;
  double step_um = 0, depth_of_field_um = 0, exposure_us = 0, black_level_dn = 0, white_level_dn = 0;
  std::optional<std::string> truth_all_in_focus, truth_focus_z, truth_height;
  Json extra = Json::object();  // anything else the writer records (rig, lighting, timings)

  Json toJson() const;
  // Throws md::InputError naming the file and field: unknown format, no frames, a repeated Z.
  static StackFile parse(const Json& doc, const std::string& where);
  static StackFile load(const std::filesystem::path& dir);  // DIR/stack.json
  void save(const std::filesystem::path& dir) const;        // atomically
};

inline constexpr const char* kStackFileName = "stack.json";

}  // namespace md::focus
