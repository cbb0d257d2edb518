#include "devices/sim/sim_world.hpp"

#include <algorithm>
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
  if (!scene_) scene_opt_ = scene;
}

SimWorld::SimWorld(const PhysicsSceneOptions& scene) : scene_opt_(scene), levels_(374, 0.0f) {
  clock_.start();
}

const PhysicsScene& SimWorld::scene() {
  std::call_once(scene_once_, [this] {
    try {
      scene_ = std::make_unique<PhysicsScene>(scene_opt_);
      std::lock_guard lock(m_);
      led_count_ = scene_->ledCount();
      levels_.assign(static_cast<size_t>(led_count_), 0.0f);
    } catch (const std::exception& e) {
      scene_error_ = e.what();
    }
  });
  if (!scene_) throw md::Error("simulated camera", "scene", scene_error_);
  return *scene_;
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
