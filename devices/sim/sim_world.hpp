#pragma once
// The state the simulated devices share: what the dome's LEDs show, where the stage's Z is (also
// while it moves), and the clock of the scene. The simulated camera reads it at each exposure.
// Devices of one rig share one world (by name, "default" unless the rig file says otherwise).
#include <QElapsedTimer>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "devices/sim/physics_scene.hpp"

namespace md::dev {

class SimWorld {
public:
  // The world called `name`, made with `scene` options the first time (later calls share it).
  static std::shared_ptr<SimWorld> shared(const std::string& name, const PhysicsSceneOptions& scene);
  static std::shared_ptr<SimWorld> shared(const std::string& name);  // default scene options

  explicit SimWorld(const PhysicsSceneOptions& scene);
  // Replaces the scene options if the scene has not been built yet (the camera's settings win over
  // the defaults a dome or stage created the world with).
  void configure(const PhysicsSceneOptions& scene);

  const PhysicsSceneOptions& sceneOptions() const { return scene_opt_; }
  // The renderer, built on first use (a few hundred ms); throws md::Error when unavailable.
  const PhysicsScene& scene();

  int ledCount() const { return led_count_; }
  void setLevels(std::vector<float> levels);  // normalised [0,1], as latched on the LEDs
  std::vector<float> levels() const;

  // Stage Z: a motion from `from` to `to` between now and now + duration_s.
  void startZMotion(double from_um, double to_um, double duration_s);
  void setZ(double um);
  double z_um() const;  // interpolated during a motion

  double now_s() const;  // seconds since the world was made (wall clock)

  // Every wait of the simulated devices (exposure, readout, dome latch, stage travel, open) is
  // multiplied by this: 1 = the real devices' timing, 0 = no waiting. Thread-safe.
  void setTimeScale(double f);
  double timeScale() const;
  // While set, the scene's time (its drift) and each frame's noise follow this clock instead of the
  // wall clock, and the noise seed is a function of the scene seed, the LED levels, the exposure, the
  // gain, the stage Z and this time alone. The capture engine pins it to its schedule before every
  // frame, so a capture of a seed is the same frame for frame however often it is interrupted.
  void setSceneTime(std::optional<double> t_s);
  std::optional<double> sceneTime() const;

private:
  PhysicsSceneOptions scene_opt_;
  std::once_flag scene_once_;
  std::unique_ptr<PhysicsScene> scene_;
  std::string scene_error_;
  int led_count_ = 374;
  mutable std::mutex m_;
  std::vector<float> levels_;
  double z_from_ = 0, z_to_ = 0, z_t0_ = 0, z_t1_ = 0;
  QElapsedTimer clock_;
  double time_scale_ = 1.0;
  std::optional<double> scene_time_;
};

}  // namespace md::dev
