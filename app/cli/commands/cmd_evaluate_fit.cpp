// Evaluators of the SVBRDF fit for `microdome evaluate S [--json]` (docs/evaluation.md, docs/metrics.md):
//   train, heldout   RMSE / PSNR / robust PSNR / SSIM of the fitted model rendered for the training and
//                    held-out point lights against the captured HDR images (paper Table 2)
//   brdf             against simulator ground truth: basis-material matching, weight-map agreement,
//                    per-material BRDF errors and the 135 degree slice
//   roughness        normal deviation of the fitted vs the true normals (roughness-s1..s4 presets)
//   baselines        (with --baselines) Cook-Torrance and Oren-Nayar fits sharing our weights and normals,
//                    on the same train/held-out metrics
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>

#include "core/baselines/fit.hpp"
#include "core/evaluation/experiments.hpp"
#include "core/evaluation/fit_evaluation.hpp"
#include "core/evaluation/ground_truth.hpp"
#include "core/session/session.hpp"
#include "core/svbrdf/fit.hpp"
#include "core/util/error.hpp"
#include "evaluate_registry.hpp"

namespace md::cli {
namespace {

bool hasFit(const Session& s) { return std::filesystem::exists(s.resultsDir() / "svbrdf" / "bases.json"); }

eval::FitEvaluationOptions evalOptions(const Session& s, const Args& args, const svbrdf::Svbrdf& fit) {
  eval::FitEvaluationOptions o;
  o.mask = eval::sessionMask(s);
  const long long n = args.integer("train-lights", 0);
  if (n < 0) throw UsageError("--train-lights must be >= 0 (0 = all)");
  o.max_train_lights = static_cast<int>(n);
  // the rendering casts the shadows of the fitted relief, as the captured images have them
  if (!args.has("no-cast-shadows")) o.relief_um = eval::fittedRelief(fit, s.rig());
  return o;
}

// train and heldout come from one rendering pass: cache it per session folder (with the true
// materials' names when the evaluation split by them).
struct OurEvaluation {
  eval::FitEvaluation e;
  std::vector<std::string> material_names;
};

const OurEvaluation& ourEvaluation(const Session& s, const Args& args) {
  static std::map<std::string, OurEvaluation> cache;
  const std::string key = s.dir().string();
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const svbrdf::Svbrdf fit = svbrdf::loadSvbrdf(s);
  const auto src = svbrdf::openSessionSource(s);
  const auto heldout = eval::heldoutConditions(s);
  const auto& bases = fit.bases;
  eval::FitEvaluationOptions eo = evalOptions(s, args, fit);
  eval::strayFromFit(s, fit, eo);  // the fit's own stray-light term, when it had one
  OurEvaluation out;
  // errors by true material too, where the session has the simulator's material map
  if (s.hasGroundTruth() && eval::hasMaterialMap(s)) {
    const eval::GroundTruth gt = eval::loadGroundTruth(s);
    if (gt.material_ids.size() != fit.normals.size())
      throw InputError((s.groundTruthDir() / "material_ids.png").string(), "", "size differs from the fitted maps");
    eo.labels = gt.material_ids;
    for (const auto& m : gt.materials) out.material_names.push_back(m.name);
    eo.saturation_per_light = svbrdf::sessionSaturationLevels(s, *src);  // the split leaves clipped highlights out
    eo.unclipped_sets = false;
  }
  out.e = eval::evaluateRendering(
      *src, s.rig(), fit.weights, fit.normals, fit.K(),
      [&bases](int k, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i) {
        return svbrdf::evalBasis(bases[static_cast<size_t>(k)], n, o, i);
      },
      heldout, eo, stderrProgress("evaluate fit"));
  return cache.emplace(key, std::move(out)).first->second;
}

// A set's metrics with, when the evaluation split them by true material, that split.
Json withMaterials(Json j, const std::vector<eval::GroupMetrics>& groups, const std::vector<std::string>& names) {
  if (groups.empty()) return j;
  Json arr = Json::array();
  for (const eval::GroupMetrics& g : groups) {
    Json m = eval::toJson(g);
    if (g.id >= 0 && static_cast<size_t>(g.id) < names.size()) m["name"] = names[size_t(g.id)];
    arr.push_back(m);
  }
  j["materials"] = arr;
  return j;
}

Json evalTrain(const Session& s, const Args& args) {
  if (!hasFit(s)) return nullptr;
  const OurEvaluation& o = ourEvaluation(s, args);
  return withMaterials(eval::toJson(o.e.train), o.e.train_groups, o.material_names);
}

Json evalHeldout(const Session& s, const Args& args) {
  if (!hasFit(s)) return nullptr;
  const OurEvaluation& o = ourEvaluation(s, args);
  return withMaterials(eval::toJson(o.e.heldout), o.e.heldout_groups, o.material_names);
}

// Only where the truth has materials: an imported session's ground truth may hold normals alone.
Json evalBrdf(const Session& s, const Args&) {
  if (!hasFit(s) || !s.hasGroundTruth() || !eval::hasMaterialMap(s)) return nullptr;
  const svbrdf::Svbrdf fit = svbrdf::loadSvbrdf(s);
  const eval::GroundTruth gt = eval::loadGroundTruth(s);
  std::string source;
  const double scale = eval::radiometricScale(s, &source);
  eval::BrdfReport rep = eval::compareBrdfs(fit, gt, scale, eval::sessionMask(s));
  rep.scale_source = source;
  return rep.toJson();
}

Json evalRoughness(const Session& s, const Args&) {
  if (!s.hasGroundTruth()) return nullptr;
  if (!hasFit(s) && !s.hasResult("normals.exr")) return nullptr;
  if (eval::groundTruthPreset(s).rfind("roughness-", 0) != 0) return nullptr;
  const eval::RoughnessRow row = eval::roughnessRow(s);
  return {{"preset", row.preset},
          {"target_ra_um", row.target_ra_um},
          {"ra_um", row.ra_um},
          {"normal_deviation_deg", row.ours_deg},
          {"truth_normal_deviation_deg", row.truth_deg},
          {"mean_angular_error_deg", row.mean_angular_error_deg}};
}

Json fitReportJson(const baselines::BaselineFitReport& r) {
  return {{"iterations", r.iterations}, {"observations", r.observations}, {"seconds", r.seconds},
          {"initial_cost", r.initial_cost}, {"final_cost", r.final_cost}, {"converged", r.converged}};
}

Json evalBaselines(const Session& s, const Args& args) {
  if (!args.has("baselines") || !hasFit(s)) return nullptr;
  const svbrdf::Svbrdf fit = svbrdf::loadSvbrdf(s);
  const auto src = svbrdf::openSessionSource(s);
  const auto heldout = eval::heldoutConditions(s);
  const eval::FitEvaluationOptions eo = evalOptions(s, args, fit);
  const Rig& rig = s.rig();
  // Observations from the training lights only.
  std::vector<int> train;
  for (int l = 0; l < src->lightCount(); ++l)
    if (!heldout.count(src->condition(l))) train.push_back(l);
  if (train.empty()) throw InputError(s.dir().string(), "heldout.json", "no training lights left");
  std::vector<relight::RenderLight> lights;
  for (int l : train) lights.push_back(relight::RenderLight::fromRig(rig, static_cast<size_t>(src->led(l))));
  baselines::SampleOptions so;
  const long long total = args.integer("baseline-observations", 40000);
  if (total < 100) throw UsageError("--baseline-observations must be >= 100");
  so.per_light = static_cast<int>(std::max<long long>(8, total / static_cast<long long>(train.size())));
  so.mask = eo.mask;
  const cv::Rect full(0, 0, src->size().width, src->size().height);
  std::cerr << "evaluate: sampling " << so.per_light << " observations from each of " << train.size()
            << " training lights for the baselines\n";
  const baselines::ObservationSet obs = baselines::sampleObservations(
      fit, rig, lights, [&](size_t j) { return src->read(train[j], full); }, rig.camera.view, so);
  baselines::BaselineFitOptions fo;
  baselines::BaselineFitReport ctRep, onRep;
  const auto ct = baselines::fitCookTorrance(obs, baselines::initialCookTorrance(fit.bases, fo.f0), fo, &ctRep);
  const auto on = baselines::fitOrenNayar(obs, baselines::initialOrenNayar(fit.bases), fo, &onRep);
  const eval::FitEvaluation ctE = eval::evaluateRendering(*src, rig, fit.weights, fit.normals, fit.K(),
                                                          baselines::brdfFn(ct), heldout, eo, stderrProgress("evaluate cook-torrance"));
  const eval::FitEvaluation onE = eval::evaluateRendering(*src, rig, fit.weights, fit.normals, fit.K(),
                                                          baselines::brdfFn(on), heldout, eo, stderrProgress("evaluate oren-nayar"));
  Json ctParams = Json::array(), onParams = Json::array();
  for (const auto& c : ct) ctParams.push_back(c.toJson());
  for (const auto& o : on) onParams.push_back(o.toJson());
  const eval::FitEvaluation& ours = ourEvaluation(s, args).e;
  return {{"ours", {{"train", eval::toJson(ours.train)}, {"heldout", eval::toJson(ours.heldout)}}},
          {"cook_torrance",
           {{"train", eval::toJson(ctE.train)}, {"heldout", eval::toJson(ctE.heldout)}, {"bases", ctParams}, {"fit", fitReportJson(ctRep)}}},
          {"oren_nayar",
           {{"train", eval::toJson(onE.train)}, {"heldout", eval::toJson(onE.heldout)}, {"bases", onParams}, {"fit", fitReportJson(onRep)}}}};
}

const EvaluatorRegistrar regTrain({"train", 40, evalTrain, {"no-cast-shadows"}});
const EvaluatorRegistrar regHeldout({"heldout", 41, evalHeldout, {}});
const EvaluatorRegistrar regBrdf({"brdf", 42, evalBrdf, {}});
const EvaluatorRegistrar regRoughness({"roughness", 43, evalRoughness, {}});
const EvaluatorRegistrar regBaselines({"baselines", 44, evalBaselines, {"baselines"}});

}  // namespace
}  // namespace md::cli
