#pragma once
// Helpers for the focus tests: synthetic textures and defocused copies, a small simulated rig.
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/util/json_util.hpp"

namespace md::test {

namespace fs = std::filesystem;

inline fs::path focusDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("md-focus-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A random texture with detail at several scales, CV_32FC3 in [0.05, 0.95].
inline cv::Mat texture(int w, int h, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat acc(h, w, CV_32FC3, cv::Scalar::all(0));
  for (int s : {1, 3, 9}) {
    cv::Mat n((h + s - 1) / s + 1, (w + s - 1) / s + 1, CV_32FC3);
    rng.fill(n, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::Mat up;
    cv::resize(n, up, cv::Size(), s, s, s == 1 ? cv::INTER_NEAREST : cv::INTER_CUBIC);
    acc += up(cv::Rect(0, 0, w, h)) * (1.0 / 3.0);
  }
  cv::Mat out;
  cv::normalize(acc, out, 0.05, 0.95, cv::NORM_MINMAX);
  return out;
}

inline cv::Mat blurred(const cv::Mat& img, double sigma) {
  if (sigma <= 0.05) return img.clone();
  cv::Mat b;
  cv::GaussianBlur(img, b, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
  return b;
}

// The shipped simulated rig with a small scene for focusing: no drift, its own world.
inline fs::path writeFocusRig(const fs::path& dir, const std::string& world, const std::string& preset, unsigned long long seed,
                              int size, double dof_um, double focus_z_um, double sigma_px_per_um = 0.08,
                              double pixel_pitch_um = 0.62) {
  Json rig = readJsonFile(fs::path(MICRODOME_SOURCE_DIR) / "resources/rigs/simulated.json");
  for (auto& d : rig["devices"]) {
    Json& s = d["settings"];
    s["world"] = world;
    if (d["kind"] == "camera") {
      s["scene"]["preset"] = preset;
      s["scene"]["seed"] = seed;
      s["scene"]["size"] = size;
      s["scene"]["depth_of_field_um"] = dof_um;
      s["scene"]["focus_z_um"] = focus_z_um;
      s["scene"]["sigma_px_per_um"] = sigma_px_per_um;
      s["scene"]["pixel_pitch_um"] = pixel_pitch_um;
      s["scene"]["drift_max_px"] = 0.0;
    }
  }
  const fs::path p = dir / (world + ".json");
  writeJsonFile(p, rig);
  return p;
}

inline std::string cli() { return std::string(MICRODOME_BINARY_DIR) + "/app/cli/microdome"; }

}  // namespace md::test
