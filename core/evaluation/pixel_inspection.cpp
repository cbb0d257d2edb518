#include "core/evaluation/pixel_inspection.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/evaluation/fit_evaluation.hpp"
#include "core/evaluation/ground_truth.hpp"
#include "core/relight/render.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::eval {

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * kDeg;
}

// Sums of one set (training or held-out lights).
struct Sums {
  double sse = 0, sum = 0;
  long long n = 0;
  ErrorFigures figures() const {
    ErrorFigures e;
    e.values = n;
    if (n == 0) return e;
    e.rmse = std::sqrt(sse / double(n));
    const double mean = sum / double(n);
    e.rel = mean > 0 ? e.rmse / mean : 0.0;
    return e;
  }
};

}  // namespace

PixelInspector::PixelInspector(const Session& session, const InspectorOptions& opt)
    : session_(std::make_unique<Session>(session)), where_(session.dir().string()), rig_(session.rig()) {
  const Session& s = *session_;
  if (!std::filesystem::exists(s.resultsDir() / "svbrdf" / "bases.json"))
    throw InputError(where_, "results/svbrdf/bases.json", "the session has no fitted SVBRDF (run `microdome fit` first)");
  fit_ = svbrdf::loadSvbrdf(s);
  relight::validateSvbrdf(fit_, (s.resultsDir() / "svbrdf").string());
  src_ = svbrdf::openSessionSource(s);
  if (src_->size() != fit_.normals.size())
    throw InputError((s.resultsDir() / "svbrdf" / "normals.exr").string(), "",
                     "the fitted maps are " + std::to_string(fit_.normals.cols) + "x" + std::to_string(fit_.normals.rows) +
                         " px, the session's images " + std::to_string(src_->size().width) + "x" +
                         std::to_string(src_->size().height));
  if (s.hasResult("svbrdf/heldout.json") || s.hasResult("svbrdf/fit.json")) {
    try {
      heldout_ = eval::heldoutConditions(s);
    } catch (const InputError&) {
      // a fit.json without a held-out list (an older fit): no light is marked held out
      if (s.hasResult("svbrdf/heldout.json")) throw;
    }
  }
  if (s.hasResult("svbrdf/fit.json")) report_ = s.readResultJson("svbrdf/fit");
  saturation_ = svbrdf::sessionSaturationLevels(s, *src_);
  FitEvaluationOptions eo;
  strayFromFit(s, fit_, eo);
  stray_rgb_ = eo.stray_rgb;
  ambient_rgb_ = eo.ambient_rgb;
  if (opt.cast_shadows) {
    visibility_ = ledVisibility(rig_, fittedRelief(fit_, rig_));
    haveVisibility_ = true;
  }
  if (s.hasGroundTruth() && hasMaterialMap(s)) {
    // optional: unreadable ground truth is reported and the inspection goes on without it
    try {
      const GroundTruth gt = loadGroundTruth(s);
      if (gt.material_ids.size() != size() || gt.normals.size() != size())
        throw InputError(s.groundTruthDir().string(), "", "its maps differ in size from the fitted ones");
      truth_ids_ = gt.material_ids;
      truth_normals_ = gt.normals;
      for (const auto& m : gt.materials) truth_names_.push_back(m.name);
    } catch (const Error& e) {
      md::log::warning("inspect", std::string("ground truth left out: ") + e.what());
    }
  }
}

PixelInspector::~PixelInspector() = default;

int PixelInspector::lightCount() const { return src_->lightCount(); }

PixelInspection PixelInspector::inspect(int x, int y) const {
  const cv::Size sz = size();
  if (x < 0 || y < 0 || x >= sz.width || y >= sz.height)
    throw InputError(where_, "pixel",
                     "(" + std::to_string(x) + ", " + std::to_string(y) + ") is outside the " + std::to_string(sz.width) + "x" +
                         std::to_string(sz.height) + " px maps");
  PixelInspection p;
  p.x = x;
  p.y = y;
  const int K = fit_.K();
  const float* w = fit_.weights.ptr<float>(y) + static_cast<size_t>(x) * K;
  for (int k = 0; k < K; ++k) p.weights.push_back(w[k]);
  const cv::Vec3f nv = fit_.normals.at<cv::Vec3f>(y, x);
  p.normal = Eigen::Vector3d(nv[0], nv[1], nv[2]).normalized();
  const Eigen::Vector3d o = rig_.camera.view.normalized();
  const Eigen::Vector3d pos = rig_.pixelPosition_mm(x, y);
  const cv::Rect roi(x, y, 1, 1);
  relight::RenderOptions ro;
  ro.view = o;
  ro.roi = roi;
  const auto& bases = fit_.bases;
  const relight::BasisBrdfFn brdf = [&bases](int k, const Eigen::Vector3d& n, const Eigen::Vector3d& v, const Eigen::Vector3d& i) {
    return svbrdf::evalBasis(bases[static_cast<size_t>(k)], n, v, i);
  };
  Sums train, held;
  for (int l = 0; l < src_->lightCount(); ++l) {
    LightObservation ob;
    ob.light = l;
    ob.led = src_->led(l);
    ob.condition = src_->condition(l);
    const relight::RenderLight light = relight::RenderLight::fromRig(rig_, static_cast<size_t>(ob.led));
    ob.direction = light.directionAt(pos);
    const Eigen::Vector3d h = (ob.direction + o).normalized();
    ob.theta_i_deg = angleDeg(p.normal, ob.direction);
    ob.theta_h_deg = angleDeg(p.normal, h);
    ob.theta_d_deg = angleDeg(ob.direction, h);
    const cv::Mat img = src_->read(l, roi);
    const cv::Vec3f a = img.at<cv::Vec3f>(0, 0);
    ob.observed = Eigen::Vector3d(a[0], a[1], a[2]);
    const cv::Vec3f b = relight::renderWeighted(fit_.weights, fit_.normals, K, brdf, rig_, light, ro).at<cv::Vec3f>(0, 0);
    ob.predicted = Eigen::Vector3d(b[0], b[1], b[2]);
    if (!stray_rgb_.empty() && static_cast<int>(ambient_rgb_.size()) == K &&
        ob.led < static_cast<int>(stray_rgb_.size()))
      for (int k = 0; k < K; ++k)
        ob.predicted += p.weights[size_t(k)] / 3.14159265358979323846 *
                        ambient_rgb_[size_t(k)].cwiseProduct(stray_rgb_[size_t(ob.led)]);
    ob.heldout = heldout_.count(ob.condition) > 0;
    ob.valid = ob.observed.allFinite();
    const double level = saturation_.empty() ? 0.0 : saturation_[size_t(l)];
    ob.saturated = ob.valid && level > 0 && ob.observed.maxCoeff() >= level;
    ob.cast_shadow = haveVisibility_ && ob.led < visibility_.leds && !visibility_.visible(y, x, ob.led);
    p.saturated += ob.saturated;
    p.cast_shadows += ob.cast_shadow && !ob.saturated;
    if (ob.valid && !ob.saturated && !ob.cast_shadow) {
      Sums& acc = ob.heldout ? held : train;
      acc.sse += (ob.observed - ob.predicted).squaredNorm();
      acc.sum += ob.observed.sum();
      acc.n += 3;
    }
    p.lights.push_back(std::move(ob));
  }
  p.train = train.figures();
  p.heldout = held.figures();
  if (!truth_ids_.empty()) {
    PixelTruth t;
    t.material_id = truth_ids_.at<uchar>(y, x);
    if (t.material_id < static_cast<int>(truth_names_.size())) t.material = truth_names_[size_t(t.material_id)];
    const cv::Vec3f g = truth_normals_.at<cv::Vec3f>(y, x);
    t.normal = Eigen::Vector3d(g[0], g[1], g[2]).normalized();
    t.normal_error_deg = angleDeg(p.normal, t.normal);
    p.truth = t;
  }
  return p;
}

Json toJson(const ErrorFigures& e) { return {{"values", e.values}, {"rmse", e.rmse}, {"rel", e.rel}}; }

Json toJson(const PixelInspection& p) {
  auto vec = [](const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); };
  Json lights = Json::array();
  for (const LightObservation& ob : p.lights)
    lights.push_back({{"condition", ob.condition},
                      {"led", ob.led},
                      {"direction", vec(ob.direction)},
                      {"theta_i_deg", ob.theta_i_deg},
                      {"theta_h_deg", ob.theta_h_deg},
                      {"theta_d_deg", ob.theta_d_deg},
                      {"observed", ob.valid ? vec(ob.observed) : Json(nullptr)},
                      {"predicted", vec(ob.predicted)},
                      {"heldout", ob.heldout},
                      {"saturated", ob.saturated},
                      {"cast_shadow", ob.cast_shadow}});
  Json truth = nullptr;
  if (p.truth)
    truth = {{"material_id", p.truth->material_id},
             {"material", p.truth->material},
             {"normal", vec(p.truth->normal)},
             {"normal_error_deg", p.truth->normal_error_deg}};
  return {{"pixel", Json::array({p.x, p.y})},
          {"truth", truth},
          {"normal", vec(p.normal)},
          {"weights", p.weights},
          {"train", toJson(p.train)},
          {"heldout", toJson(p.heldout)},
          {"saturated", p.saturated},
          {"cast_shadows", p.cast_shadows},
          {"lights", lights}};
}

}  // namespace md::eval
