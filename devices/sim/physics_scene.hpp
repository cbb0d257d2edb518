#pragma once
// The simulated sample under the simulated rig, rendered by core/sim (no second renderer here):
// md::sim::makeSample + md::sim::simulatedRig + md::sim::Renderer for the LEDs' images,
// md::sim::applyDefocus for the stage's Z against the depth of field, md::sim::DriftModel and
// warpToFrame for drift, md::sim::simulateFrame for exposure, noise, black level and 12-bit
// quantisation. Thread-safe (one render at a time).
#include <cstdint>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/rig/rig.hpp"
#include "core/util/json_util.hpp"

namespace md {
class Session;
}

namespace md::dev {

struct PhysicsSceneOptions {
  std::string preset = "coin";
  int size = 128;                  // field size in pixels (square)
  unsigned long long seed = 1;
  double pixel_pitch_um = 0.62;
  double drift_max_px = 0.0;       // largest drift over drift_period_s
  double drift_period_s = 600.0;
  double focus_z_um = 0.0;         // stage Z where the sample's mean height is in focus
  double depth_of_field_um = 20.0;
  double sigma_px_per_um = 0.08;
  bool noise = true;
  double read_noise_dn = 2.0;
  double black_level_dn = 32.0;
  double gain_e_per_dn = 1.0;
  double led_dn_per_s = 6.0e6;
  double cache_budget_mb = 256.0;  // per-LED images kept for one-light-at-a-time captures
  int margin_px = -1;              // the sample's margin around the field; -1 = room for the drift and defocus blur
  // A rig that needs calibrating (core/sim/rig_truth.hpp): > 0 names the physical rig. rig() stays
  // the nominal rig; the light comes from the perturbed truth (written as ground_truth/rig_truth.json).
  unsigned long long perturbed_rig_seed = 0;
  double stage_tilt_deg = 0.75;
  double numerical_aperture = 0.14;
  // An object larger than one field (mosaics): object_px x object_px px (0: the object is the field),
  // its centre at (object_center_x_mm, object_center_y_mm) of the stage's XY (the sample frame). The
  // scene is then the window whose top-left lies at origin_px inside the object (SampleSpec::origin_px;
  // SimWorld sets it from the stage's true XY, windowOrigin()).
  int object_px = 0;
  double object_center_x_mm = 0.0, object_center_y_mm = 0.0;
  cv::Point2d origin_px{0.0, 0.0};
  // The sample height (um) in focus at stage Z = focus_z_um; NaN: the middle of this scene's relief
  // (SimWorld gives a window the middle of the whole object's, so every window focuses alike).
  double focus_height_um = std::numeric_limits<double>::quiet_NaN();
};

// The top-left (object px, fractional) of the field whose centre is at stage XY (um) for an object
// placed as `o` says: column (x - cx) / pitch + (object_px - size) / 2, row -(y - cy) / pitch +
// (object_px - size) / 2, with (cx, cy) the object's centre (docs/devices.md, simulated stage).
cv::Point2d windowOrigin(const PhysicsSceneOptions& o, double x_um, double y_um);

class PhysicsScene {
public:
  // Throws md::InputError (bad preset, size) or, when MicroDome was built without core/sim,
  // md::Error saying so.
  explicit PhysicsScene(const PhysicsSceneOptions& options);
  ~PhysicsScene();
  PhysicsScene(const PhysicsScene&) = delete;
  PhysicsScene& operator=(const PhysicsScene&) = delete;

  static bool available();  // false when built without core/sim
  // The middle of the whole object's relief (um) for an object larger than the field (o.object_px).
  static double objectFocusHeight(const PhysicsSceneOptions& o);
  int ledCount() const;
  int size() const;
  int bitDepth() const;     // 12
  double blackLevel() const;

  // One raw frame (CV_16UC3, RGB, 0..4095) for LED levels in [0,1], stage Z, time since the
  // scene was made, exposure and analogue gain (dB, scales the signal before the noise).
  cv::Mat frame(const std::vector<float>& levels, double stage_z_um, double t_s, double exposure_us,
                double gain_db, std::uint64_t seed) const;
  // The rig the scene's description gives: the default dome with the seed's LED spread, a size x
  // size camera at the scene's pitch (as `simulate` makes it). With a perturbed rig this is the
  // nominal rig, and the light comes from its true state (trueRig()).
  md::Rig rig() const;
  // The rig the scene really renders with, in the stage frame (equal to rig() unless perturbed).
  md::Rig trueRig() const;
  bool perturbed() const;
  // The sensor as md::hdr::sensorFromSession reads it from session.json /devices/camera.
  Json sensorJson() const;
  // The sample's description (preset, seed, size, pitch, relief, materials), as `simulate` records it.
  Json sampleJson() const;
  // Writes the scene's ground truth into `session` (core/sim's writeGroundTruth), with the drift of
  // each condition at its capture time (condition id, seconds on the scene's clock); the drift is
  // given relative to the first condition listed.
  void writeGroundTruth(md::Session& session, const std::vector<std::pair<std::string, double>>& condition_times) const;

  // The noiseless radiance (DN/s, CV_32FC3, field size) for the same inputs, for tests.
  cv::Mat radiance(const std::vector<float>& levels, double stage_z_um, double t_s) const;
  // The same radiance with every pixel in focus (no defocus blur): a focus stack's all-in-focus truth.
  cv::Mat allInFocusRadiance(const std::vector<float>& levels, double t_s) const;
  // The stage Z (um) at which each pixel of the field is in focus (the middle of its depth of field),
  // and the sample's height (um) there; CV_32FC1, field size, without drift.
  cv::Mat inFocusStageZ() const;
  cv::Mat heightField() const;
  // The options the scene was built with (origin_px: its window of the object).
  const PhysicsSceneOptions& options() const;
  // Drops the per-LED images kept for one-light-at-a-time captures (the world does it for windows
  // the stage has left; they are rendered again when needed).
  void releaseCache() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace md::dev
