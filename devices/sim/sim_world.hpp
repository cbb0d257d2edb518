#pragma once
// The state the simulated devices share: what the dome's LEDs show, where the stage's Z is (also
// while it moves) and its true XY, and the clock of the scene. With an object larger than one field
// (PhysicsSceneOptions::object_px) scene() is the window of the object at the stage's true XY, built
// on first use there (in the thread that asks: the camera's worker) and kept, like placeSample's
// scenes; the windows the stage has left drop their per-LED images. The simulated camera reads it at each exposure.
// Devices of one rig share one world (by name, "default" unless the rig file says otherwise).
#include <QElapsedTimer>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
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
  // The renderer, built on first use (a few hundred ms); throws md::Error when unavailable. With an
  // object larger than the field: the window at the stage's XY now.
  const PhysicsScene& scene();

  // Puts `preset` on the stage (a calibration target: "chrome-ball", "white-target",
  // "colorchecker", "slanted-edge", or any other of core/sim's presets), as a technician would:
  // the scene is built again with that sample and `seed` (0 keeps the scene's seed) and every
  // other option as it was, the rig's perturbation (perturbed_rig_seed) and so the physical rig
  // included. Before the scene has been built this only records the choice (the camera's scene
  // settings, which configure() takes later, keep it). Takes as long as building a scene (call it
  // off the GUI thread); throws md::InputError for an unknown preset, leaving the sample as it was.
  // A scene that is replaced stays alive as long as the world (a frame being rendered on it ends
  // normally, and references from scene() stay valid), and placing a sample placed before takes its
  // scene again: the world holds one scene per distinct sample placed. Changing the seed while the
  // camera streams is not supported (the camera reads it for each frame's noise).
  void placeSample(const std::string& preset, unsigned long long seed = 0);
  // The preset on the stage now (the scene's, or the one placed).
  std::string samplePreset() const;

  int ledCount() const { return led_count_; }
  void setLevels(std::vector<float> levels);  // normalised [0,1], as latched on the LEDs
  std::vector<float> levels() const;

  // Stage Z: a motion from `from` to `to` between now and now + duration_s.
  void startZMotion(double from_um, double to_um, double duration_s);
  void setZ(double um);
  double z_um() const;  // interpolated during a motion

  // Stage XY (um, the sample frame): where the stage really is (its positioning error included),
  // set by the simulated stage when a move has settled.
  void setXY(double x_um, double y_um);
  std::pair<double, double> xy_um() const;
  // The object's window at the stage's XY now (object px; (0,0) when the object is the field).
  cv::Point2d windowOrigin() const;
  // Places an object of object_px x object_px px with its centre at (center_x_mm, center_y_mm) of the
  // stage's XY (what the scene's object_px and object_center_*_mm say when the world is made): a
  // mosaic capture puts the object on its planned region this way. Thread-safe; the next frame
  // renders the window of the placed object.
  void placeObject(int object_px, double center_x_mm, double center_y_mm);
  // Windows built so far (one scene each), for tests.
  int windowsBuilt() const;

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
  PhysicsScene* scene_ = nullptr;                       // the current one, in scenes_ (guarded by m_)
  std::vector<std::unique_ptr<PhysicsScene>> scenes_;   // every scene built, kept (see placeSample)
  struct SceneKey {
    std::string preset;
    unsigned long long seed = 0;
    int object_px = 0;
    cv::Point2d origin;
    bool operator==(const SceneKey& o) const {
      return preset == o.preset && seed == o.seed && object_px == o.object_px && origin == o.origin;
    }
  };
  SceneKey currentKey() const;  // with m_ held
  // Makes the scene of `key` current (built if needed; m_ not held, build_m_ held).
  void selectScene(const SceneKey& key);
  double objectFocusHeight(const PhysicsSceneOptions& o);  // the whole object's mid relief (build_m_ held)
  std::vector<SceneKey> scene_keys_;  // preset, seed and window of each
  std::optional<std::pair<std::string, unsigned long long>> placed_;    // placed before the first build
  std::string scene_error_;
  std::mutex build_m_;  // held while a scene is built (the first one, or placeSample's)
  int led_count_ = 374;
  mutable std::mutex m_;
  std::vector<float> levels_;
  double z_from_ = 0, z_to_ = 0, z_t0_ = 0, z_t1_ = 0;
  double x_um_ = 0, y_um_ = 0;
  std::map<std::string, double> object_focus_height_;
  QElapsedTimer clock_;
  double time_scale_ = 1.0;
  std::optional<double> scene_time_;
};

}  // namespace md::dev
