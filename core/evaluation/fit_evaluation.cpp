#include "core/evaluation/fit_evaluation.hpp"

#include <opencv2/core.hpp>

#include "core/height/height.hpp"
#include "core/image/image_io.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace md::eval {
namespace {

std::set<std::string> idsFrom(const JsonRef& j) {
  std::set<std::string> out;
  j.requireArray();
  for (size_t i = 0; i < j.size(); ++i) out.insert(j[i].str());
  return out;
}

}  // namespace

std::set<std::string> heldoutConditions(const Session& s) {
  const auto dir = s.resultsDir() / "svbrdf";
  const auto heldout = dir / "heldout.json";
  if (std::filesystem::exists(heldout)) {
    const Json doc = readJsonFile(heldout);
    const JsonRef j(doc, heldout.string());
    if (doc.is_array()) return idsFrom(j);
    if (j.has("conditions")) return idsFrom(j["conditions"]);
    if (j.has("heldout_conditions")) return idsFrom(j["heldout_conditions"]);
    j.fail("expected an array of condition ids or an object with \"conditions\"");
  }
  const auto fit = dir / "fit.json";
  if (std::filesystem::exists(fit)) {
    const Json doc = readJsonFile(fit);
    const JsonRef j(doc, fit.string());
    if (j.has("heldout_conditions")) return idsFrom(j["heldout_conditions"]);
    j.fail("has no \"heldout_conditions\"");
  }
  throw InputError(dir.string(), "heldout.json", "the fit recorded no held-out lights (run `microdome fit` first)");
}

cv::Mat sessionMask(const Session& s) {
  const auto p = s.resultsDir() / "mask.png";
  if (!std::filesystem::exists(p)) return {};
  cv::Mat m = readImageAnyDepth(p);
  if (m.channels() != 1) throw InputError(p.string(), "", "the mask must be a single-channel image");
  if (m.depth() != CV_8U) {
    cv::Mat m8;
    m.convertTo(m8, CV_8U, m.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
    m = m8;
  }
  if (m.cols != s.rig().camera.width || m.rows != s.rig().camera.height)
    throw InputError(p.string(), "", "mask size differs from the camera's");
  return m;
}

void addStrayTerm(const cv::Mat& weights, const std::vector<Eigen::Vector3d>& ambient, const Eigen::Vector3d& stray,
              cv::Mat& predicted) {
  const int K = static_cast<int>(ambient.size());
  for (int r = 0; r < predicted.rows; ++r) {
    const float* w = weights.ptr<float>(r);
    cv::Vec3f* p = predicted.ptr<cv::Vec3f>(r);
    for (int c = 0; c < predicted.cols; ++c) {
      Eigen::Vector3d a = Eigen::Vector3d::Zero();
      for (int k = 0; k < K; ++k) a += double(w[size_t(c) * K + k]) * ambient[size_t(k)];
      for (int q = 0; q < 3; ++q) p[c][q] += float(a[q] * stray[q] / 3.14159265358979323846);
    }
  }
}

cv::Mat fittedRelief(const svbrdf::Svbrdf& fit, const Rig& rig) {
  height::IntegrateOptions io;
  io.pitch_um = rig.camera.pixel_pitch_um;
  return height::integrateNormals(fit.normals, io);
}

void strayFromFit(const Session& s, const svbrdf::Svbrdf& fit, FitEvaluationOptions& o) {
  o.stray_rgb.clear();
  o.ambient_rgb.clear();
  if (!s.hasResult("svbrdf/fit.json")) return;
  const Json fj = s.readResultJson("svbrdf/fit");
  if (!fj.contains("options") || !fj["options"].is_object() || !fj["options"].contains("stray_light")) return;
  const Json& sj = fj["options"]["stray_light"];
  if (!sj.is_object() || !sj.contains("zenith") || !sj.contains("grazing") || !sj["zenith"].is_number() ||
      !sj["grazing"].is_number())
    throw InputError((s.resultsDir() / "svbrdf" / "fit.json").string(), "options.stray_light",
                     "expected {\"zenith\": f, \"grazing\": f}");
  const cv::Size field(s.rig().camera.width, s.rig().camera.height);
  for (size_t j = 0; j < s.rig().lights.size(); ++j)
    o.stray_rgb.push_back(svbrdf::strayIrradiance(s.rig(), static_cast<int>(j), field, sj["zenith"].get<double>(),
                                                  sj["grazing"].get<double>()));
  for (const auto& b : fit.bases) o.ambient_rgb.push_back(b.ambient_rgb);
}

FitEvaluation evaluateRendering(const svbrdf::ObservationSource& src, const Rig& rig, const cv::Mat& weights,
                                const cv::Mat& normals, int K, const relight::BasisBrdfFn& brdf,
                                const std::set<std::string>& heldout, const FitEvaluationOptions& opt,
                                const ProgressFn& progress) {
  if (src.size() != normals.size())
    throw InputError("evaluation", "normals", "map size differs from the images' size");
  std::vector<int> train, test;
  for (int l = 0; l < src.lightCount(); ++l) (heldout.count(src.condition(l)) ? test : train).push_back(l);
  if (opt.max_train_lights > 0 && static_cast<int>(train.size()) > opt.max_train_lights) {
    std::vector<int> sub;
    const double step = static_cast<double>(train.size()) / opt.max_train_lights;
    for (int j = 0; j < opt.max_train_lights; ++j) sub.push_back(train[static_cast<size_t>(j * step)]);
    train = sub;
  }
  SetMetricsAccumulator accTrain(opt.ssim), accTest(opt.ssim), accTrainU(opt.ssim), accTestU(opt.ssim);
  const bool unclipped = !opt.saturation_per_light.empty();
  if (unclipped && static_cast<int>(opt.saturation_per_light.size()) != src.lightCount())
    throw InputError("evaluation", "saturation", "needs one level per light of the source");
  const size_t total = train.size() + test.size();
  size_t done = 0;
  const cv::Rect full(0, 0, normals.cols, normals.rows);
  relight::RenderOptions ro;
  ro.view = rig.camera.view;
  if (!opt.relief_um.empty()) {
    if (opt.relief_um.type() != CV_32FC1 || opt.relief_um.size() != normals.size())
      throw InputError("evaluation", "relief", "expected a CV_32FC1 height map of the maps' size");
    ro.height_um = opt.relief_um;
    ro.cast_shadows = true;
  }
  auto run = [&](const std::vector<int>& lights, SetMetricsAccumulator& acc, SetMetricsAccumulator& accU) {
    for (int l : lights) {
      const int led = src.led(l);
      if (led < 0 || led >= static_cast<int>(rig.lights.size()))
        throw InputError("evaluation", src.condition(l), "LED index " + std::to_string(led) + " not in the rig");
      const cv::Mat observed = src.read(l, full);
      cv::Mat predicted = relight::renderWeighted(weights, normals, K, brdf, rig,
                                                  relight::RenderLight::fromRig(rig, static_cast<size_t>(led)), ro);
      if (!opt.stray_rgb.empty() && static_cast<int>(opt.ambient_rgb.size()) == K &&
          led < static_cast<int>(opt.stray_rgb.size()))
        addStrayTerm(weights, opt.ambient_rgb, opt.stray_rgb[static_cast<size_t>(led)], predicted);
      acc.add(observed, predicted, opt.mask);
      if (unclipped)
        accU.add(observed, predicted, unclippedMask(observed, opt.saturation_per_light[static_cast<size_t>(l)], opt.mask));
      ++done;
      if (progress) progress(static_cast<double>(done) / static_cast<double>(total), "light " + src.condition(l));
    }
  };
  run(train, accTrain, accTrainU);
  run(test, accTest, accTestU);
  FitEvaluation e{accTrain.result(), accTest.result(), {}, {}};
  if (unclipped) {
    e.train_unclipped = accTrainU.result();
    e.heldout_unclipped = accTestU.result();
  }
  return e;
}

cv::Mat unclippedMask(const cv::Mat& observed, double level, const cv::Mat& base) {
  cv::Mat mask = base.empty() ? cv::Mat(observed.size(), CV_8UC1, cv::Scalar(255)) : (base != 0);
  if (!(level > 0)) return mask;
  cv::Mat peak = (observed.isContinuous() ? observed : observed.clone()).reshape(1, observed.rows * observed.cols);
  cv::reduce(peak, peak, 1, cv::REDUCE_MAX);
  mask.setTo(0, peak.reshape(1, observed.rows) >= level);
  return mask;
}

Json toJson(const SetMetrics& m) {
  auto num = [](double v) -> Json { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  return {{"rmse", num(m.rmse)},         {"psnr", num(m.psnr)}, {"psnr_robust", num(m.psnr_robust)},
          {"ssim", num(m.ssim)},         {"lights", m.images},  {"peak", num(m.peak)},
          {"peak_robust", num(m.peak_robust)}};
}

}  // namespace md::eval
