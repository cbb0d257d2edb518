// Session glue for the fit: the observation sources (session HDR images, synthetic renders of the
// model) and fitSession (initial normals, result files, resume, provenance).
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <algorithm>
#include <cmath>
#include <random>

#include "core/session/session.hpp"
#include "core/svbrdf/fit.hpp"
#include "core/svbrdf/kernel.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#ifdef MICRODOME_HAVE_REGISTRATION
#include "core/calibration/white_target.hpp"
#include "core/registration/registration.hpp"
#endif

namespace md::svbrdf {
namespace fs = std::filesystem;

namespace {

class SessionSource : public ObservationSource {
public:
  explicit SessionSource(const Session& s) : s_(s) {
    for (const LightCondition* c : s.plan().ofKind(ConditionKind::Point))
      if (s.hasHdr(c->id)) {
        ids_.push_back(c->id);
        leds_.push_back(c->led);
      }
    if (ids_.empty())
      throw InputError(s.dir().string(), "hdr/",
                       "the session has no HDR images of point-light conditions: merge the frames first "
                       "(microdome hdr) or capture/simulate them");
#ifdef MICRODOME_HAVE_REGISTRATION
    src_ = calibration::calibratedImageSource(s);  // registered, and divided by the calibrated flat field
#endif
  }
  cv::Size size() const override { return {s_.rig().camera.width, s_.rig().camera.height}; }
  int lightCount() const override { return static_cast<int>(ids_.size()); }
  std::string condition(int l) const override { return ids_.at(l); }
  int led(int l) const override { return leds_.at(l); }
  cv::Mat read(int l, const cv::Rect& roi) const override {
    cv::Mat m;
#ifdef MICRODOME_HAVE_REGISTRATION
    m = src_->read(ids_.at(l), roi);
#else
    m = s_.readHdr(ids_.at(l), roi);
#endif
    if (m.type() == CV_32FC1) cv::cvtColor(m, m, cv::COLOR_GRAY2RGB);
    if (m.type() != CV_32FC3)
      throw InputError(s_.hdrPath(ids_.at(l)).string(), {}, "expected an RGB or grey float HDR image");
    return m;
  }

private:
  const Session& s_;
  std::vector<std::string> ids_;
  std::vector<int> leds_;
#ifdef MICRODOME_HAVE_REGISTRATION
  std::unique_ptr<reg::ImageSource> src_;
#endif
};

class SyntheticSource : public ObservationSource {
public:
  SyntheticSource(const Rig& rig, std::vector<Basis> bases, cv::Mat w, cv::Mat n, double noise, std::uint64_t seed,
                  bool fast, std::vector<Eigen::Vector3d> stray)
      : rig_(rig), bases_(std::move(bases)), w_(std::move(w)), n_(std::move(n)), noise_(noise), seed_(seed),
        fast_(fast), stray_(std::move(stray)) {
    if (!stray_.empty() && stray_.size() != rig.lights.size())
      throw InputError("synthetic source", "stray", "needs one stray irradiance per rig light");
    if (w_.channels() != static_cast<int>(bases_.size()) || w_.depth() != CV_32F)
      throw InputError("synthetic source", "weights", "need CV_32FC(K) weights for K bases");
    if (n_.type() != CV_32FC3 || n_.size() != w_.size())
      throw InputError("synthetic source", "normals", "need CV_32FC3 normals of the weights' size");
    if (w_.cols != rig.camera.width || w_.rows != rig.camera.height)
      throw InputError("synthetic source", "size", "maps must have the rig camera's size");
    luts_ = detail::LutSet(bases_);
    lt_.directional = rig.light_model == LightModel::Directional;
    lt_.ref2 = rig.reference_distance_mm * rig.reference_distance_mm;
    lt_.view = rig.camera.view.normalized();
    all_ = lt_;
    for (const Light& li : rig.lights) {
      all_.pos_or_dir.push_back(lt_.directional ? li.direction.normalized() : li.position_mm);
      all_.intensity.push_back(li.intensity_rgb.cast<float>());
    }
    for (const auto& s : stray_) all_.stray.push_back(s.cast<float>());
    all_.prepare();
  }
  cv::Size size() const override { return w_.size(); }
  int lightCount() const override { return static_cast<int>(rig_.lights.size()); }
  std::string condition(int l) const override { return pointConditionId(l); }
  int led(int l) const override { return l; }
  cv::Mat read(int l, const cv::Rect& roi) const override {
    cv::Mat out(roi.size(), CV_32FC3);
    const Eigen::Vector3d o = rig_.camera.view.normalized();
    const Light& li = rig_.lights.at(l);
    const int K = static_cast<int>(bases_.size());
    detail::LightTable one = lt_;
    one.pos_or_dir = {lt_.directional ? li.direction.normalized() : li.position_mm};
    one.intensity = {li.intensity_rgb.cast<float>()};
    if (!stray_.empty()) one.stray = {stray_[size_t(l)].cast<float>()};
    one.prepare();
    Scratch sc;
    forPixels(roi, [&](int r, int c, int x, int y) {
      const cv::Vec3f nv = n_.at<cv::Vec3f>(y, x);
      const float* w = w_.ptr<float>(y, x);
      const Eigen::Vector3d p = rig_.pixelPosition_mm(x, y, 0);
      float rad[3] = {0, 0, 0};
      if (!fast_) {
        const Eigen::Vector3d n = Eigen::Vector3d(nv[0], nv[1], nv[2]).normalized();
        const Eigen::Vector3d i = rig_.lightDirection(l, p);
        const double ni = n.dot(i);
        Eigen::Vector3d v = Eigen::Vector3d::Zero();
        if (ni > 0) v = evalMixture(bases_, w, n, o, i).cwiseProduct(li.intensity_rgb) * (rig_.falloff(l, p) * ni);
        if (!stray_.empty())
          for (int k = 0; k < K; ++k)
            if (w[k] != 0) v += double(w[k]) * bases_[k].ambient_rgb.cwiseProduct(stray_[size_t(l)]) / kPiD;
        for (int ch = 0; ch < 3; ++ch) rad[ch] = float(v[ch]);
      } else {
        renderFast(one, p, nv, w, sc);
        for (int ch = 0; ch < 3; ++ch) rad[ch] = sc.pred[ch][0];
      }
      for (int ch = 0; ch < 3; ++ch) rad[ch] *= noiseFactor(l, x, y, ch);
      out.at<cv::Vec3f>(r, c) = cv::Vec3f(rad[0], rad[1], rad[2]);
    });
    return out;
  }

  bool providesAllLights() const override { return fast_; }
  bool readAllLights(const cv::Rect& roi, float* obs) const override {
    if (!fast_) return false;
    const int L = lightCount();
    Scratch sc;
    forPixels(roi, [&](int r, int c, int x, int y) {
      renderFast(all_, rig_.pixelPosition_mm(x, y, 0), n_.at<cv::Vec3f>(y, x), w_.ptr<float>(y, x), sc);
      float* dst = obs + (size_t(r) * roi.width + c) * L * 3;
      for (int ch = 0; ch < 3; ++ch)
        for (int l = 0; l < L; ++l) dst[size_t(ch) * L + l] = sc.pred[ch][l] * noiseFactor(l, x, y, ch);
    });
    return true;
  }

private:
  Rig rig_;
  std::vector<Basis> bases_;
  cv::Mat w_, n_;
  double noise_;
  std::uint64_t seed_;
  bool fast_;
  std::vector<Eigen::Vector3d> stray_;
  detail::LutSet luts_;
  detail::LightTable lt_;   // geometry settings (no lights)
  detail::LightTable all_;  // every rig light, for readAllLights

  static constexpr double kPiD = 3.14159265358979323846;
  using ArrayXf = Eigen::ArrayXf;

  struct Scratch {
    detail::PixelGeometry g;
    detail::Shading sh;
    ArrayXf pred[3];
  };
  // fn(r, c, x, y) for every pixel of roi: (r, c) in the roi, (x, y) in the image
  template <class Fn>
  static void forPixels(const cv::Rect& roi, Fn&& fn) {
    for (int r = 0; r < roi.height; ++r)
      for (int c = 0; c < roi.width; ++c) fn(r, c, roi.x + c, roi.y + r);
  }

  // The fit's own tabulated kernel over the lights of `lt` for one pixel: sc.pred[channel][light].
  void renderFast(const detail::LightTable& lt, const Eigen::Vector3d& p, const cv::Vec3f& nv, const float* w,
                  Scratch& sc) const {
    detail::computeGeometry(lt, p, sc.g);
    const Eigen::Vector3f n = Eigen::Vector3f(nv[0], nv[1], nv[2]).normalized();
    detail::shadeBases(luts_, sc.g, n, lt_.view.cast<float>(), sc.sh);
    double wd[detail::kMaxK];
    for (size_t k = 0; k < bases_.size(); ++k) wd[k] = w[k];
    detail::mixturePrediction(luts_, sc.g, sc.sh, wd, sc.pred);
  }

  // Multiplicative sensor noise 1 + noise_ N(0, 1), deterministic per (light, pixel, channel): a
  // splitmix64 hash of them, its four 16-bit quarters summed (Irwin-Hall, scaled to unit variance,
  // tails cut at 3.5 sigma): no transcendental function per observation.
  float noiseFactor(int l, int x, int y, int ch) const {
    if (noise_ <= 0) return 1.0f;
    std::uint64_t z = seed_ ^ (std::uint64_t(l) * 0x9E3779B97F4A7C15ull) ^
                      (std::uint64_t(y) * 73856093ull + std::uint64_t(x) * 19349663ull);
    z += 0x9E3779B97F4A7C15ull * std::uint64_t(ch + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    const float s = float(z & 0xFFFF) + float((z >> 16) & 0xFFFF) + float((z >> 32) & 0xFFFF) + float(z >> 48);
    // sum of 4 uniforms on [0, 65535]: mean 2 x 65535, variance 4 x 65536^2 / 12
    const float gauss = (s - 131070.0f) * (1.7320508f / 65536.0f);
    return 1.0f + float(noise_) * gauss;
  }
};

cv::Mat readNormalsIfUsable(const Session& s, const std::string& name) {
  if (!s.hasResult(name + ".exr")) return {};
  cv::Mat n = s.readResultExr(name);
  if (n.type() != CV_32FC3 || n.cols != s.rig().camera.width || n.rows != s.rig().camera.height) {
    log::warning("svbrdf", "results/" + name + ".exr is not an RGB normal map of the camera's size: ignored");
    return {};
  }
  return n;
}

// Resume: the kept iterations of an interrupted run, from its fit.json (`where` names the file).
std::vector<IterationReport> iterationsFromJson(const Json& fj, const std::string& where) {
  if (!fj.contains("iterations") || !fj["iterations"].is_array() || fj["iterations"].empty())
    throw InputError(where, "iterations", "no completed iteration to resume from");
  std::vector<IterationReport> its;
  try {
    for (const Json& j : fj["iterations"]) {
      const IterationReport r = IterationReport::fromJson(j);
      if (r.iteration != int(its.size()) + 1 || !std::isfinite(r.cv_rmse))
        throw InputError(where, "iterations/" + std::to_string(its.size()),
                         "iteration " + std::to_string(r.iteration) + " with CV RMSE " + std::to_string(r.cv_rmse) +
                             ": expected iteration " + std::to_string(its.size() + 1) + " with a finite CV error");
      if (!r.kept)
        throw InputError(where, "iterations/" + std::to_string(its.size()),
                         "the fit ended when its cross-validation error rose at iteration " +
                             std::to_string(r.iteration) + ": nothing to resume (fit again without --resume)");
      its.push_back(r);
    }
  } catch (const Json::exception& e) {
    throw InputError(where, "iterations", std::string("unreadable: ") + e.what());
  }
  return its;
}

// Resume: the options may differ from the interrupted run's only where the result does not depend
// on them. The first option that differs is named.
void checkResumeOptions(const FitOptions& opt, const Json& previous, const std::string& where) {
  const FitOptions recorded = fitOptionsFromJson(previous.value("options", Json::object()), where);
  Json a = fitOptionsToJson(opt), b = fitOptionsToJson(recorded);
  for (const char* free : {"resume", "max_iterations", "tile_px"}) {
    a.erase(free);
    b.erase(free);
  }
  // "auto" resumed keeps the K of the saved bases; a number must be that K
  if (a["K"] == "auto" || b["K"] == "auto") a["K"] = b["K"];
  for (auto it = b.begin(); it != b.end(); ++it)
    if (!a.contains(it.key()) || a[it.key()] != it.value())
      throw InputError(where, "options/" + it.key(),
                       "the interrupted fit ran with " + it.key() + " = " + it.value().dump() + ", this one asks for " +
                           (a.contains(it.key()) ? a[it.key()].dump() : std::string("nothing")) +
                           ": a resume continues with the fit's own options (leave them out, or fit again without resuming)");
}

// Resume: the record of the interrupted run carried into the resumed run's fit.json. The K sweep,
// the small-material checks and the stray-light decision by CV ran before the interruption only;
// the time adds up, warnings are kept, and `resumed` lists each resumption.
void continueRecord(Json& fj, const Json& previous) {
  for (const char* key : {"k_selection", "k_small_materials"})
    if ((!fj.contains(key) || fj[key].empty()) && previous.contains(key)) fj[key] = previous[key];
  if (previous.contains("stray_light_choice") && previous["stray_light_choice"].value("from", "") == "cross-validation")
    fj["stray_light_choice"] = previous["stray_light_choice"];
  const double before = previous.value("seconds_total", 0.0);
  fj["seconds_total"] = before + fj.value("seconds_total", 0.0);
  Json warnings = previous.value("warnings", Json::array());
  for (const Json& w : fj.value("warnings", Json::array()))
    if (std::find(warnings.begin(), warnings.end(), w) == warnings.end()) warnings.push_back(w);
  fj["warnings"] = warnings;
  Json resumed = previous.value("resumed", Json::array());
  const Json& its = previous["iterations"];
  resumed.push_back({{"after_iteration", its.empty() ? 0 : its.back().value("iteration", 0)}, {"seconds_before", before}});
  fj["resumed"] = resumed;
}

}  // namespace

std::unique_ptr<ObservationSource> openSessionSource(const Session& s) { return std::make_unique<SessionSource>(s); }

std::vector<double> sessionSaturationLevels(const Session& s, const ObservationSource& src) {
  int bits = s.rig().camera.bit_depth;
  double black = 0;
  const Json& dev = s.devices();
  if (dev.is_object() && dev.contains("camera") && dev["camera"].is_object()) {
    const Json& cam = dev["camera"];
    if (cam.contains("bit_depth") && cam["bit_depth"].is_number()) bits = cam["bit_depth"].get<int>();
    if (cam.contains("black_level_dn") && cam["black_level_dn"].is_number()) black = cam["black_level_dn"].get<double>();
  }
  const double fullScale = double((1 << std::clamp(bits, 1, 24)) - 1);
  std::vector<double> out(size_t(src.lightCount()), 0.0);
  for (int l = 0; l < src.lightCount(); ++l) {
    const HdrInfo info = s.readHdrInfo(src.condition(l));
    if (info.exposures_us.empty()) continue;
    const double tmin = *std::min_element(info.exposures_us.begin(), info.exposures_us.end()) * 1e-6;
    if (tmin > 0) out[size_t(l)] = 0.97 * (0.98 * fullScale - black) / tmin;
  }
  return out;
}

std::unique_ptr<ObservationSource> makeSyntheticSource(const Rig& rig, std::vector<Basis> bases, cv::Mat weights,
                                                       cv::Mat normals, double noise_rel, std::uint64_t seed,
                                                       bool fast, std::vector<Eigen::Vector3d> stray) {
  return std::make_unique<SyntheticSource>(rig, std::move(bases), std::move(weights), std::move(normals), noise_rel,
                                           seed, fast, std::move(stray));
}

namespace {

// Parts of one size and the same lights stacked one below the other (makeStackedSource).
class StackedSource : public ObservationSource {
public:
  explicit StackedSource(std::vector<const ObservationSource*> parts) : parts_(std::move(parts)) {
    if (parts_.empty() || !parts_[0]) throw InputError("stacked source", "parts", "needs at least one part");
    const ObservationSource& a = *parts_[0];
    for (size_t p = 1; p < parts_.size(); ++p) {
      const std::string where = "part " + std::to_string(p);
      if (!parts_[p]) throw InputError("stacked source", where, "is missing");
      const ObservationSource& b = *parts_[p];
      if (b.size() != a.size())
        throw InputError("stacked source", where, "is " + std::to_string(b.size().width) + "x" + std::to_string(b.size().height) +
                                                      " px, part 0 " + std::to_string(a.size().width) + "x" +
                                                      std::to_string(a.size().height));
      if (b.lightCount() != a.lightCount())
        throw InputError("stacked source", where, "has " + std::to_string(b.lightCount()) + " point-light images, part 0 " +
                                                      std::to_string(a.lightCount()));
      for (int l = 0; l < a.lightCount(); ++l)
        if (b.condition(l) != a.condition(l) || b.led(l) != a.led(l))
          throw InputError("stacked source", where, "light " + std::to_string(l) + " is " + b.condition(l) + ", part 0's " +
                                                        a.condition(l) + ": the parts need the same lights");
    }
    all_ = true;
    for (const ObservationSource* p : parts_) all_ = all_ && p->providesAllLights();
  }
  cv::Size size() const override { return {parts_[0]->size().width, parts_[0]->size().height * int(parts_.size())}; }
  int lightCount() const override { return parts_[0]->lightCount(); }
  std::string condition(int l) const override { return parts_[0]->condition(l); }
  int led(int l) const override { return parts_[0]->led(l); }
  cv::Mat read(int l, const cv::Rect& roi) const override {
    const int h = parts_[0]->size().height;
    cv::Mat out(roi.size(), CV_32FC3);
    for (int y = roi.y; y < roi.y + roi.height;) {  // the piece of roi in each part it spans
      const int p = y / h, end = std::min(roi.y + roi.height, (p + 1) * h);
      parts_.at(size_t(p))->read(l, cv::Rect(roi.x, y - p * h, roi.width, end - y)).copyTo(out.rowRange(y - roi.y, end - roi.y));
      y = end;
    }
    return out;
  }
  bool readAllLights(const cv::Rect& roi, float* obs) const override {
    const int h = parts_[0]->size().height;
    const size_t rowValues = size_t(roi.width) * size_t(lightCount()) * 3;
    for (int y = roi.y; y < roi.y + roi.height;) {
      const int p = y / h, end = std::min(roi.y + roi.height, (p + 1) * h);
      if (!parts_.at(size_t(p))->readAllLights(cv::Rect(roi.x, y - p * h, roi.width, end - y), obs + size_t(y - roi.y) * rowValues))
        return false;
      y = end;
    }
    return true;
  }
  bool providesAllLights() const override { return all_; }

private:
  std::vector<const ObservationSource*> parts_;
  bool all_ = false;
};

}  // namespace

std::unique_ptr<ObservationSource> makeStackedSource(std::vector<const ObservationSource*> parts) {
  return std::make_unique<StackedSource>(std::move(parts));
}

void loadSessionStartNormals(const Session& s, const FitOptions& opt, FitInput& in) {
  for (const char* name : {"normals_sh", "normals_ps", "normals"}) {
    cv::Mat n = readNormalsIfUsable(s, name);
    if (!n.empty()) {
      in.initial_normals = n;
      in.initial_normals_name = std::string("results/") + name + ".exr";
      break;
    }
  }
  // The PS normals alone: their residual widens the prior (FitOptions::normal_prior_residual_deg).
  if (in.initial_normals_name == "results/normals_ps.exr" && s.hasResult("residual_ps.exr")) {
    cv::Mat r = s.readResultExr("residual_ps");
    if (r.type() == CV_32FC3) cv::extractChannel(r, r, 0);
    if (r.type() == CV_32F && r.size() == in.initial_normals.size()) in.initial_residual = r;
  }
  // Lambertian photometric stereo beside the SH normals: the second map, weighted by its residual.
  if (opt.fuse_ps_normals && in.initial_normals_name == "results/normals_sh.exr") {
    cv::Mat n = readNormalsIfUsable(s, "normals_ps");
    if (!n.empty()) {
      in.alternative_normals = n;
      in.alternative_normals_name = "results/normals_ps.exr";
      if (s.hasResult("residual_ps.exr")) {
        cv::Mat r = s.readResultExr("residual_ps");
        if (r.type() == CV_32FC3) cv::extractChannel(r, r, 0);
        if (r.type() == CV_32F && r.size() == n.size()) in.alternative_residual = r;
      }
    }
  }
}

void writeFitState(Session& s, const Svbrdf& v, const FitReport& rep, const FitOptions& opt, int lights,
                   const std::string& status, const std::function<void(Json&)>& amend) {
  Json fj = rep.toJson();
  if (amend) amend(fj);
  fj["status"] = status;
  fj["options"] = fitOptionsToJson(opt);
  if (rep.stray_choice.used)  // decided by the fit (auto)
    fj["options"]["stray_light"] = {{"zenith", opt.stray_zenith}, {"grazing", opt.stray_grazing}};
  fj["lights_used"] = lights;
  saveSvbrdf(s, v);
  s.writeResultExr("normals", v.normals, {{"microdome.source", "svbrdf fit"}}, false);
  s.writeResultJson("svbrdf/heldout", {{"conditions", rep.heldout_conditions},
                                       {"fraction", opt.heldout_fraction},
                                       {"seed", opt.seed}});
  s.writeResultJson("svbrdf/fit", fj);  // last
}

FitResult fitSession(Session& s, const FitOptions& optIn, const ProgressFn& progress, const CancelToken* cancel) {
  FitOptions opt = optIn;
  // The dome's measured stray light (calibrate stray, applied with the session's calibration)
  // replaces the default model.
  if (s.calibration().is_object() && s.calibration().contains("stray") && s.calibration()["stray"].is_object()) {
    const Json& st = s.calibration()["stray"];
    opt.stray_zenith = st.value("zenith", opt.stray_zenith);
    opt.stray_grazing = st.value("grazing", opt.stray_grazing);
  }
  opt.validate();
  auto src = openSessionSource(s);
  FitInput in;
  in.source = src.get();
  in.rig = &s.rig();
  if (opt.saturation_dn_per_s <= 0) in.saturation_per_light = sessionSaturationLevels(s, *src);
  loadSessionStartNormals(s, opt, in);
  Json previous;  // resume: the interrupted run's fit.json
  // Resume: a fit.json with status "running" or "stopped" and a complete saved state.
  if (opt.resume) {
    if (!s.hasResult("svbrdf/fit.json") || !s.hasResult("svbrdf/bases.json"))
      throw InputError((s.resultsDir() / "svbrdf").string(), {}, "nothing to resume: no saved fit state");
    previous = s.readResultJson("svbrdf/fit");
    in.resume_state = loadSvbrdf(s);
    if (previous.contains("heldout_conditions"))
      in.heldout_conditions = previous["heldout_conditions"].get<std::vector<std::string>>();
    in.resumed_iterations = iterationsFromJson(previous, (s.resultsDir() / "svbrdf" / "fit.json").string());
  }
  const Json params = fitOptionsToJson(opt);
  if (opt.resume) checkResumeOptions(opt, previous, (s.resultsDir() / "svbrdf" / "fit.json").string());
  auto writeState = [&](const Svbrdf& v, const FitReport& rep, const std::string& status) {
    writeFitState(s, v, rep, opt, src->lightCount(), status, [&](Json& fj) {
      if (opt.resume) continueRecord(fj, previous);
    });
  };
  IterationCallback cb;
  if (opt.write_results) cb = [&](const Svbrdf& v, const FitReport& rep) { writeState(v, rep, "running"); };
  // A half-written capture or simulation, or a deleted HDR image: the fit runs on the point
  // lights that have an image, and says how many of the plan's it left out.
  std::string missingWarning;
  {
    const auto points = s.plan().ofKind(ConditionKind::Point);
    std::vector<std::string> missing;
    for (const LightCondition* c : points)
      if (!s.hasHdr(c->id)) missing.push_back(c->id);
    if (!missing.empty()) {
      missingWarning = std::to_string(missing.size()) + " of the plan's " + std::to_string(points.size()) +
                       " point-light conditions have no HDR image (first: hdr/" + missing.front() +
                       ".exr): fitted from the other " + std::to_string(points.size() - missing.size()) +
                       "; complete the capture (or run `microdome hdr`) for the full fit";
      log::warning("svbrdf", missingWarning);
    }
  }
  FitResult r = fitSvbrdf(in, opt, progress, cancel, cb);
  if (!missingWarning.empty()) r.report.warnings.insert(r.report.warnings.begin(), missingWarning);
  if (opt.write_results) {
    writeState(r.svbrdf, r.report, "complete");
    Json hp = params;
    hp["K_chosen"] = r.report.K;
    hp["iterations"] = r.report.iterations.size();
    hp["normals_init"] = r.report.normals_init;
    hp["outputs"] = {"results/svbrdf/", "results/normals.exr"};
    s.addHistory("fit", hp);
  }
  return r;
}

FitOptions recordedFitOptions(const Session& s) {
  const std::string where = (s.resultsDir() / "svbrdf" / "fit.json").string();
  if (!s.hasResult("svbrdf/fit.json")) throw InputError(where, {}, "no fit to resume: the file does not exist");
  const Json fj = s.readResultJson("svbrdf/fit");
  if (!fj.contains("options")) throw InputError(where, "options", "the fit's options are not recorded");
  FitOptions o = fitOptionsFromJson(fj["options"], where);
  o.resume = false;
  return o;
}

}  // namespace md::svbrdf
