#include "core/evaluation/fit_evaluation.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <map>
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

// Sums of one label's observations and predictions per band of the light's zenith angle.
constexpr double kBandEdges[] = {0, 30, 60, 90};
constexpr int kBands = 3;

struct GroupSums {
  long long pixels = 0;
  double peak = 0;
  std::array<double, kBands> sse{}, obs{}, pred{};
  std::array<long long, kBands> n{};
};

class GroupAccumulator {
public:
  explicit GroupAccumulator(const cv::Mat& labels) : labels_(labels) {
    if (labels.empty()) return;
    for (int r = 0; r < labels.rows; ++r)
      for (int c = 0; c < labels.cols; ++c) sums_[labels.at<uint8_t>(r, c)].pixels++;
  }
  bool active() const { return !labels_.empty(); }
  // level > 0: pixels whose largest observed channel reaches it (clipped highlights) are left out
  void add(const cv::Mat& observed, const cv::Mat& predicted, const cv::Mat& mask, double zenith_deg, double level) {
    if (labels_.empty()) return;
    int band = 0;
    while (band + 1 < kBands && zenith_deg >= kBandEdges[band + 1]) ++band;
    const int ch = observed.channels();
    for (int r = 0; r < observed.rows; ++r) {
      const float* o = observed.ptr<float>(r);
      const float* p = predicted.ptr<float>(r);
      const uint8_t* l = labels_.ptr<uint8_t>(r);
      const uint8_t* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(r);
      for (int c = 0; c < observed.cols; ++c) {
        if (m && m[c] == 0) continue;
        bool finite = true;
        for (int q = 0; q < ch; ++q) finite &= std::isfinite(o[c * ch + q]) && std::isfinite(p[c * ch + q]);
        if (!finite) continue;
        if (level > 0) {
          float mx = o[c * ch];
          for (int q = 1; q < ch; ++q) mx = std::max(mx, o[c * ch + q]);
          if (mx >= level) continue;
        }
        GroupSums& g = sums_[l[c]];
        for (int q = 0; q < ch; ++q) {
          const double ov = o[c * ch + q], pv = p[c * ch + q];
          g.sse[size_t(band)] += (pv - ov) * (pv - ov);
          g.obs[size_t(band)] += ov;
          g.pred[size_t(band)] += pv;
          g.peak = std::max(g.peak, ov);
        }
        g.n[size_t(band)] += ch;
      }
    }
  }
  std::vector<GroupMetrics> result() const {
    std::vector<GroupMetrics> out;
    const double total = double(labels_.total());
    for (const auto& [id, g] : sums_) {
      GroupMetrics m;
      m.id = id;
      m.pixels = g.pixels;
      m.pixel_fraction = total > 0 ? double(g.pixels) / total : 0.0;
      m.peak = g.peak;
      double sse = 0, so = 0, sp = 0;
      for (int b = 0; b < kBands; ++b) {
        BandMetrics bm;
        bm.from_deg = kBandEdges[b];
        bm.to_deg = kBandEdges[b + 1];
        bm.values = g.n[size_t(b)];
        if (bm.values > 0) {
          bm.rmse = std::sqrt(g.sse[size_t(b)] / double(bm.values));
          bm.mean_observed = g.obs[size_t(b)] / double(bm.values);
          bm.bias_rel = g.obs[size_t(b)] != 0 ? (g.pred[size_t(b)] - g.obs[size_t(b)]) / g.obs[size_t(b)] : 0.0;
        }
        m.bands.push_back(bm);
        m.values += bm.values;
        sse += g.sse[size_t(b)];
        so += g.obs[size_t(b)];
        sp += g.pred[size_t(b)];
      }
      if (m.values > 0) {
        m.rmse = std::sqrt(sse / double(m.values));
        m.mean_observed = so / double(m.values);
        m.bias_rel = so != 0 ? (sp - so) / so : 0.0;
        m.psnr = m.rmse > 0 && m.peak > 0 ? 20 * std::log10(m.peak / m.rmse) : std::numeric_limits<double>::infinity();
      }
      out.push_back(m);
    }
    return out;
  }

private:
  cv::Mat labels_;
  std::map<int, GroupSums> sums_;
};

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
  if (!opt.labels.empty() && (opt.labels.type() != CV_8UC1 || opt.labels.size() != normals.size()))
    throw InputError("evaluation", "labels", "expected a CV_8UC1 label map of the maps' size");
  if (!opt.labels.empty() && !opt.mask.empty() && (opt.mask.type() != CV_8UC1 || opt.mask.size() != normals.size()))
    throw InputError("evaluation", "mask", "expected a CV_8UC1 mask of the maps' size");
  GroupAccumulator grpTrain(opt.labels), grpTest(opt.labels);
  const Eigen::Vector3d centre = rig.pixelPosition_mm((normals.cols - 1) / 2.0, (normals.rows - 1) / 2.0, 0);
  const bool levels = !opt.saturation_per_light.empty();
  const bool unclipped = levels && opt.unclipped_sets;
  if (levels && static_cast<int>(opt.saturation_per_light.size()) != src.lightCount())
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
  auto run = [&](const std::vector<int>& lights, SetMetricsAccumulator& acc, SetMetricsAccumulator& accU,
                 GroupAccumulator& grp) {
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
      if (grp.active()) {
        const Eigen::Vector3d d = rig.lightDirection(static_cast<size_t>(led), centre);
        grp.add(observed, predicted, opt.mask, std::acos(std::clamp(d.z(), -1.0, 1.0)) * 180.0 / 3.14159265358979323846,
                levels ? opt.saturation_per_light[static_cast<size_t>(l)] : 0.0);
      }
      if (unclipped)
        accU.add(observed, predicted, unclippedMask(observed, opt.saturation_per_light[static_cast<size_t>(l)], opt.mask));
      ++done;
      if (progress) progress(static_cast<double>(done) / static_cast<double>(total), "light " + src.condition(l));
    }
  };
  run(train, accTrain, accTrainU, grpTrain);
  run(test, accTest, accTestU, grpTest);
  FitEvaluation e{accTrain.result(), accTest.result(), {}, {}, grpTrain.result(), grpTest.result()};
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

Json toJson(const GroupMetrics& g) {
  auto num = [](double v) -> Json { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  Json bands = Json::array();
  for (const BandMetrics& b : g.bands)
    bands.push_back({{"from_deg", b.from_deg}, {"to_deg", b.to_deg}, {"values", b.values}, {"rmse", num(b.rmse)},
                     {"bias_rel", num(b.bias_rel)}, {"mean_observed", num(b.mean_observed)}});
  return {{"id", g.id},         {"pixels", g.pixels},     {"pixel_fraction", g.pixel_fraction},
          {"values", g.values}, {"rmse", num(g.rmse)},    {"psnr", num(g.psnr)},
          {"peak", num(g.peak)}, {"bias_rel", num(g.bias_rel)}, {"mean_observed", num(g.mean_observed)},
          {"zenith_bands", bands}};
}

}  // namespace md::eval
