#include "devices/sim/sim_world.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/util/error.hpp"

namespace md::dev {

namespace {
std::mutex& worldsMutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, std::weak_ptr<SimWorld>>& worlds() {
  static std::map<std::string, std::weak_ptr<SimWorld>> w;
  return w;
}
}  // namespace

std::shared_ptr<SimWorld> SimWorld::shared(const std::string& name, const PhysicsSceneOptions& scene) {
  std::lock_guard lock(worldsMutex());
  if (auto w = worlds()[name].lock()) {
    w->configure(scene);
    return w;
  }
  auto w = std::make_shared<SimWorld>(scene);
  worlds()[name] = w;
  return w;
}

std::shared_ptr<SimWorld> SimWorld::shared(const std::string& name) {
  std::lock_guard lock(worldsMutex());
  if (auto w = worlds()[name].lock()) return w;
  auto w = std::make_shared<SimWorld>(PhysicsSceneOptions{});
  worlds()[name] = w;
  return w;
}

void SimWorld::configure(const PhysicsSceneOptions& scene) {
  std::lock_guard lock(m_);
  if (scene_) return;
  scene_opt_ = scene;
  if (placed_) {  // a sample placed before the scene was built stays on the stage
    scene_opt_.preset = placed_->first;
    scene_opt_.seed = placed_->second;
  }
}

SimWorld::SimWorld(const PhysicsSceneOptions& scene) : scene_opt_(scene), levels_(374, 0.0f) {
  clock_.start();
}

cv::Point2d windowOrigin(const PhysicsSceneOptions& o, double x_um, double y_um) {
  if (o.object_px <= 0) return {0.0, 0.0};
  const double p = o.pixel_pitch_um;
  const double half = 0.5 * (o.object_px - o.size);
  return {(x_um - o.object_center_x_mm * 1000.0) / p + half, -(y_um - o.object_center_y_mm * 1000.0) / p + half};
}

SimWorld::SceneKey SimWorld::currentKey() const {
  return {scene_opt_.preset, scene_opt_.seed, scene_opt_.object_px, md::dev::windowOrigin(scene_opt_, x_um_, y_um_)};
}

double SimWorld::objectFocusHeight(const PhysicsSceneOptions& o) {
  const std::string key = o.preset + "/" + std::to_string(o.seed) + "/" + std::to_string(o.object_px);
  auto it = object_focus_height_.find(key);
  if (it == object_focus_height_.end()) it = object_focus_height_.emplace(key, PhysicsScene::objectFocusHeight(o)).first;
  return it->second;
}

void SimWorld::selectScene(const SceneKey& key) {
  PhysicsSceneOptions o;
  const PhysicsScene* left = nullptr;
  bool found = false;
  {
    std::lock_guard lock(m_);
    for (size_t i = 0; i < scene_keys_.size() && !found; ++i)
      if (scene_keys_[i] == key) {
        found = true;
        if (scene_ != scenes_[i].get()) left = scene_;
        scene_ = scenes_[i].get();
        scene_opt_.preset = key.preset;
        scene_opt_.seed = key.seed;
      }
    o = scene_opt_;
  }
  if (!found) {
    o.preset = key.preset;
    o.seed = key.seed;
    o.object_px = key.object_px;
    o.origin_px = key.origin;
    if (o.object_px > 0) o.focus_height_um = objectFocusHeight(o);
    auto built = std::make_unique<PhysicsScene>(o);  // outside m_: frames go on meanwhile
    std::lock_guard lock(m_);
    if (scene_ && built->ledCount() != led_count_)
      throw md::InputError("simulated rig", "preset", "the sample \"" + key.preset + "\" gives another rig");
    if (!scene_) {
      led_count_ = built->ledCount();
      levels_.assign(static_cast<size_t>(led_count_), 0.0f);
    }
    left = scene_;
    scene_ = built.get();
    scenes_.push_back(std::move(built));
    scene_keys_.push_back(key);
    scene_opt_.preset = key.preset;
    scene_opt_.seed = key.seed;
  }
  // A window the stage has left keeps its sample but not its per-LED images.
  if (left && o.object_px > 0) left->releaseCache();
}

const PhysicsScene& SimWorld::scene() {
  std::call_once(scene_once_, [this] {
    const std::lock_guard build(build_m_);  // a placeSample meanwhile waits, then replaces this scene
    SceneKey key;
    {
      std::lock_guard lock(m_);
      key = currentKey();
    }
    try {
      selectScene(key);
    } catch (const std::exception& e) {
      scene_error_ = e.what();
    }
  });
  {
    std::lock_guard lock(m_);
    if (!scene_) throw md::Error("simulated camera", "scene", scene_error_);
    const SceneKey now = currentKey();
    if (scene_->options().object_px == now.object_px && (now.object_px <= 0 || scene_->options().origin_px == now.origin))
      return *scene_;
  }
  // The stage has moved to another window of the object.
  const std::lock_guard build(build_m_);
  SceneKey key;
  {
    std::lock_guard lock(m_);
    key = currentKey();
  }
  selectScene(key);
  std::lock_guard lock(m_);
  return *scene_;
}

void SimWorld::placeSample(const std::string& preset, unsigned long long seed) {
  // One build at a time: a first build running now (with the sample that was there) ends before
  // this one decides whether to record the sample or to build the scene again.
  const std::lock_guard build(build_m_);
  SceneKey key;
  {
    std::lock_guard lock(m_);
    if (seed == 0) seed = scene_opt_.seed;
    if (!scene_) {
      // not built yet: the first build (with the camera's settings) takes it
      scene_opt_.preset = preset;
      scene_opt_.seed = seed;
      placed_.emplace(preset, seed);
      return;
    }
    key = currentKey();
  }
  key.preset = preset;
  key.seed = seed;
  selectScene(key);
}

void SimWorld::placeObject(int object_px, double center_x_mm, double center_y_mm) {
  if (object_px < 0 || !std::isfinite(center_x_mm) || !std::isfinite(center_y_mm))
    throw md::InputError("simulated rig", "object_px", "an object needs a size >= 0 px and a finite centre");
  std::lock_guard lock(m_);
  scene_opt_.object_px = object_px;
  scene_opt_.object_center_x_mm = center_x_mm;
  scene_opt_.object_center_y_mm = center_y_mm;
}

void SimWorld::setXY(double x_um, double y_um) {
  std::lock_guard lock(m_);
  x_um_ = x_um;
  y_um_ = y_um;
}

std::pair<double, double> SimWorld::xy_um() const {
  std::lock_guard lock(m_);
  return {x_um_, y_um_};
}

cv::Point2d SimWorld::windowOrigin() const {
  std::lock_guard lock(m_);
  return currentKey().origin;
}

int SimWorld::windowsBuilt() const {
  std::lock_guard lock(m_);
  return static_cast<int>(scenes_.size());
}

std::string SimWorld::samplePreset() const {
  std::lock_guard lock(m_);
  return scene_opt_.preset;
}

void SimWorld::setLevels(std::vector<float> levels) {
  std::lock_guard lock(m_);
  levels_ = std::move(levels);
}

std::vector<float> SimWorld::levels() const {
  std::lock_guard lock(m_);
  return levels_;
}

double SimWorld::now_s() const { return static_cast<double>(clock_.nsecsElapsed()) * 1e-9; }

void SimWorld::setTimeScale(double f) {
  if (!(f >= 0.0 && f <= 1000.0)) throw md::InputError("simulated rig", "time_scale", "must be in [0, 1000]");
  std::lock_guard lock(m_);
  time_scale_ = f;
}

double SimWorld::timeScale() const {
  std::lock_guard lock(m_);
  return time_scale_;
}

void SimWorld::setSceneTime(std::optional<double> t_s) {
  std::lock_guard lock(m_);
  scene_time_ = t_s;
}

std::optional<double> SimWorld::sceneTime() const {
  std::lock_guard lock(m_);
  return scene_time_;
}

void SimWorld::startZMotion(double from_um, double to_um, double duration_s) {
  const double t = now_s();
  std::lock_guard lock(m_);
  z_from_ = from_um;
  z_to_ = to_um;
  z_t0_ = t;
  z_t1_ = t + std::max(0.0, duration_s);
}

void SimWorld::setZ(double um) {
  std::lock_guard lock(m_);
  z_from_ = z_to_ = um;
  z_t0_ = z_t1_ = 0;
}

double SimWorld::z_um() const {
  const double t = now_s();
  std::lock_guard lock(m_);
  if (t >= z_t1_ || z_t1_ <= z_t0_) return z_to_;
  const double f = std::clamp((t - z_t0_) / (z_t1_ - z_t0_), 0.0, 1.0);
  return z_from_ + f * (z_to_ - z_from_);
}

}  // namespace md::dev
