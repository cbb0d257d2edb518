#include "devices/sim/physics_scene.hpp"

#include <cmath>
#include <list>
#include <map>
#include <mutex>

#include "core/sim/effects.hpp"
#include "core/sim/render.hpp"
#include "core/sim/rig_truth.hpp"
#include "core/sim/sample.hpp"
#include "core/sim/sensor.hpp"
#include "core/sim/simulate.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace md::dev {

struct PhysicsScene::Impl {
  PhysicsSceneOptions o;
  md::sim::Sample sample;
  md::Rig rig;
  md::sim::RigTruth truth;
  cv::Mat shear;  // the camera's view of the tilted stage (empty when untilted)
  std::unique_ptr<md::sim::Renderer> renderer;
  md::sim::SensorOptions sensor;
  md::sim::DefocusOptions defocus;
  md::sim::DriftModel drift;
  double mean_height_um = 0.0;
  mutable std::mutex m;
  // LRU cache of per-LED padded images.
  mutable std::map<size_t, std::pair<cv::Mat, std::list<size_t>::iterator>> cache;
  mutable std::list<size_t> lru;
  size_t cache_max = 0;
  mutable std::vector<float> last_levels;
  mutable cv::Mat last_sum;

  const cv::Mat& ledImage(size_t k) const {
    auto it = cache.find(k);
    if (it != cache.end()) {
      lru.erase(it->second.second);
      lru.push_front(k);
      it->second.second = lru.begin();
      return it->second.first;
    }
    cv::Mat img;
    renderer->addLed(k, 1.0, img);
    while (cache.size() >= cache_max && !lru.empty()) {
      cache.erase(lru.back());
      lru.pop_back();
    }
    lru.push_front(k);
    return cache.emplace(k, std::make_pair(img, lru.begin())).first->second.first;
  }

  cv::Mat radiance(const std::vector<float>& levels, double stage_z_um, double t_s, bool blur = true) const {
    const size_t n = rig.lights.size();
    if (levels.size() != n)
      throw md::InputError("simulated camera", "levels", "got " + std::to_string(levels.size()) + " LED levels for " + std::to_string(n) + " LEDs");
    // The sum over the LEDs is kept for the last levels: a bracket shows one pattern several times.
    if (levels != last_levels || last_sum.empty()) {
      cv::Mat sum = cv::Mat::zeros(sample.height_um.size(), CV_32FC3);
      for (size_t k = 0; k < n; ++k) {
        const float v = levels[k];
        if (!(v > 0.0f)) continue;
        cv::scaleAdd(ledImage(k), static_cast<double>(v), sum, sum);
      }
      last_sum = sum;
      last_levels = levels;
    }
    const cv::Mat& padded = last_sum;
    md::sim::DefocusOptions d = defocus;
    d.stage_z_um = stage_z_um;
    cv::Mat img = d.enabled && blur ? md::sim::applyDefocus(padded, sample.height_um, d) : padded;
    img = md::sim::applyViewShear(img, shear);
    img = md::sim::applyPsf(img, truth);
    const md::sim::DriftSample ds = o.drift_max_px > 0 ? drift.at(t_s) : md::sim::DriftSample{};
    cv::Mat out = md::sim::warpToFrame(img, sample.spec.margin_px, cv::Size(o.size, o.size), ds);
    if (out.datastart == last_sum.datastart) out = out.clone();  // an exact crop of the kept sum: callers may scale it
    md::sim::applyCameraResponse(out, truth);  // colour mixing and vignetting of a perturbed rig
    return out;
  }
};

PhysicsScene::PhysicsScene(const PhysicsSceneOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.o = options;
  if (options.size < 8 || options.size > 4096) throw md::InputError("simulated camera", "size", "must be 8..4096 pixels");
  md::sim::SimOptions simopt;
  simopt.pixel_pitch_um = options.pixel_pitch_um;
  md::sim::SampleSpec spec;
  spec.preset = options.preset;
  spec.size = options.size;
  spec.seed = options.seed;
  spec.pixel_pitch_um = options.pixel_pitch_um;
  spec.margin_px = 0;
  spec.object_px = options.object_px;
  spec.origin_px = options.origin_px;
  spec.validate();
  // Margin: room for the drift and for the widest defocus blur over the stage's travel.
  if (std::isfinite(options.focus_height_um)) {
    s.mean_height_um = options.focus_height_um;
  } else {
    md::sim::Sample probe = md::sim::makeSample(spec);
    const auto st = probe.stats();
    s.mean_height_um = 0.5 * (st.min_um + st.max_um);
  }
  s.defocus.enabled = true;
  s.defocus.focus_z_um = s.mean_height_um + options.focus_z_um;  // in focus at stage Z = focus_z_um
  s.defocus.depth_of_field_um = options.depth_of_field_um;
  s.defocus.sigma_px_per_um = options.sigma_px_per_um;
  s.defocus.validate();
  simopt.rig_perturbation.seed = options.perturbed_rig_seed;
  simopt.rig_perturbation.stage_tilt_deg = options.stage_tilt_deg;
  simopt.rig_perturbation.numerical_aperture = options.numerical_aperture;
  simopt.rig_perturbation.validate();
  s.rig = md::sim::simulatedRig(options.size, options.seed, simopt);
  s.truth = md::sim::makeRigTruth(s.rig, simopt.rig_perturbation);
  spec.margin_px = options.margin_px >= 0 ? options.margin_px
                                          : static_cast<int>(std::ceil(options.drift_max_px)) + 8 + md::sim::psfMargin(s.truth);
  s.sample = md::sim::makeSample(spec);
  md::sim::RenderOptions ro;
  ro.led_dn_per_s = options.led_dn_per_s;
  s.renderer = std::make_unique<md::sim::Renderer>(s.sample, s.truth.stage_frame, ro);
  s.shear = md::sim::viewShearMap(s.sample.height_um, s.truth.stage_frame);
  s.sensor.noise = options.noise;
  s.sensor.read_noise_dn = options.read_noise_dn;
  s.sensor.black_level_dn = options.black_level_dn;
  s.sensor.gain_e_per_dn = options.gain_e_per_dn;
  s.sensor.validate();
  if (options.drift_max_px > 0) {
    md::sim::DriftOptions dopt;
    dopt.max_px = options.drift_max_px;
    s.drift = md::sim::DriftModel(dopt, 0.0, options.drift_period_s, 0.0, md::sim::mixSeed(options.seed, 0xd71f));
  }
  const double per_led_mb = static_cast<double>(s.sample.height_um.total()) * 3 * 4 / (1024.0 * 1024.0);
  s.cache_max = static_cast<size_t>(std::max(1.0, options.cache_budget_mb / std::max(per_led_mb, 1e-6)));
}

PhysicsScene::~PhysicsScene() = default;
const PhysicsSceneOptions& PhysicsScene::options() const { return impl_->o; }

void PhysicsScene::releaseCache() const {
  std::lock_guard lock(impl_->m);
  impl_->cache.clear();
  impl_->lru.clear();
  impl_->last_levels.clear();
  impl_->last_sum.release();
}
bool PhysicsScene::available() { return true; }

double PhysicsScene::objectFocusHeight(const PhysicsSceneOptions& o) {
  md::sim::SampleSpec spec;
  spec.preset = o.preset;
  spec.size = o.object_px;
  spec.seed = o.seed;
  spec.pixel_pitch_um = o.pixel_pitch_um;
  spec.object_px = o.object_px;
  const auto st = md::sim::makeObject(spec).stats();
  return 0.5 * (st.min_um + st.max_um);
}
int PhysicsScene::ledCount() const { return static_cast<int>(impl_->rig.lights.size()); }
int PhysicsScene::size() const { return impl_->o.size; }
int PhysicsScene::bitDepth() const { return impl_->sensor.bit_depth; }
double PhysicsScene::blackLevel() const { return impl_->sensor.black_level_dn; }

md::Rig PhysicsScene::rig() const { return impl_->rig; }
md::Rig PhysicsScene::trueRig() const { return impl_->truth.stage_frame; }
bool PhysicsScene::perturbed() const { return impl_->truth.perturbed(); }

Json PhysicsScene::sensorJson() const { return impl_->sensor.toJson(); }

Json PhysicsScene::sampleJson() const { return impl_->sample.toJson(); }

void PhysicsScene::writeGroundTruth(md::Session& session, const std::vector<std::pair<std::string, double>>& condition_times) const {
  const Impl& s = *impl_;
  auto driftAt = [&](double t) { return s.o.drift_max_px > 0 ? s.drift.at(t) : md::sim::DriftSample{}; };
  const md::sim::DriftSample ref = condition_times.empty() ? md::sim::DriftSample{} : driftAt(condition_times.front().second);
  Json conds = Json::object();
  for (const auto& [id, t] : condition_times) {
    const md::sim::DriftSample d = driftAt(t);
    conds[id] = {{"dx_px", d.dx_px - ref.dx_px}, {"dy_px", d.dy_px - ref.dy_px}, {"rotation_deg", d.rotation_deg - ref.rotation_deg}, {"time_s", t}};
  }
  Json doc = {{"convention", "reference (ground truth) pixel p maps to frame pixel R(rot)(p - c) + c + (dx, dy), "
                             "c = ((w-1)/2, (h-1)/2), R = [cos sin; -sin cos] in (col,row); as md::reg::RigidTransform"},
              {"reference", condition_times.empty() ? std::string() : condition_times.front().first},
              {"max_px", s.o.drift_max_px},
              {"max_rotation_deg", 0.0},
              {"center_px", {(s.o.size - 1) * 0.5, (s.o.size - 1) * 0.5}},
              {"conditions", conds}};
  std::lock_guard lock(s.m);
  md::sim::writeGroundTruth(session, s.sample, doc, &s.truth);
}

cv::Mat PhysicsScene::radiance(const std::vector<float>& levels, double stage_z_um, double t_s) const {
  std::lock_guard lock(impl_->m);
  return impl_->radiance(levels, stage_z_um, t_s);
}

cv::Mat PhysicsScene::allInFocusRadiance(const std::vector<float>& levels, double t_s) const {
  std::lock_guard lock(impl_->m);
  return impl_->radiance(levels, 0.0, t_s, false);
}

cv::Mat PhysicsScene::heightField() const {
  const Impl& s = *impl_;
  const int m = s.sample.spec.margin_px;
  return s.sample.height_um(cv::Rect(m, m, s.o.size, s.o.size)).clone();
}

cv::Mat PhysicsScene::inFocusStageZ() const {
  // A pixel of height h is sharpest where h + stage_z = focus (md::sim::applyDefocus).
  cv::Mat z = impl_->defocus.focus_z_um - heightField();
  return z;
}

cv::Mat PhysicsScene::frame(const std::vector<float>& levels, double stage_z_um, double t_s, double exposure_us,
                            double gain_db, std::uint64_t seed) const {
  std::lock_guard lock(impl_->m);
  cv::Mat r = impl_->radiance(levels, stage_z_um, t_s);
  if (gain_db != 0.0) r *= std::pow(10.0, gain_db / 20.0);
  return md::sim::simulateFrame(r, exposure_us, impl_->sensor, seed);
}

}  // namespace md::dev
