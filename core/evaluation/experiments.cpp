#include "core/evaluation/experiments.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "core/evaluation/ground_truth.hpp"
#include "core/image/exr_io.hpp"
#include "core/normals/normals.hpp"
#include "core/normals/normals_session.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::eval {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double medianOf(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string safeName(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return out;
}

// Simulates one session (fresh folder) and fits it; returns the opened session.
Session simulateAndFit(const fs::path& dir, const std::string& preset, const ExperimentOptions& opt,
                       const std::string& material, svbrdf::FitReport* report, const CancelToken* cancel) {
  std::error_code ec;
  if (fs::exists(dir / "session.json")) fs::remove_all(dir, ec);  // a previous run's session: start afresh
  sim::SimOptions so = opt.sim;
  so.point_lights = opt.point_lights;
  so.material_override = material;
  so.plan.sh_patterns = opt.initial_normals == "sh";
  sim::simulateSession(dir, preset, opt.size, opt.seed, so, {}, cancel);
  Session s = Session::open(dir);
  if (opt.initial_normals == "sh") {
    normals::SessionNormalsOptions no;
    no.method = normals::Method::Sh;
    normals::computeSessionNormals(s, no, {}, cancel);
  } else if (opt.initial_normals == "truth") {
    // a diagnostic: the simulator's own normals as the fit's start (results/normals.exr)
    s.writeResultExr("normals", loadGroundTruth(s).normals);
  }
  svbrdf::FitOptions fo = opt.fit;
  fo.resume = false;
  const svbrdf::FitResult r = svbrdf::fitSession(s, fo, {}, cancel);
  if (report) *report = r.report;
  return s;
}

cv::Mat fittedNormals(const Session& s) {
  if (s.hasResult("svbrdf/normals.exr")) return s.readResultExr("svbrdf/normals");
  return s.readResultExr("normals");
}

}  // namespace

ExperimentOptions::ExperimentOptions() { fit.K = 1; }

void applyIdealSettings(ExperimentOptions& o) {
  o.sim.sensor.noise = false;
  o.sim.render.stray_light = false;
  o.sim.render.shadows = false;
  o.sim.led_intensity_spread = 0;
  o.sim.led_colour_spread = 0;
  o.sim.drift = sim::DriftOptions{};
  o.initial_normals = "truth";
  svbrdf::applyPaperSettings(o.fit);
  o.fit.refine_normals = false;
}

void ExperimentOptions::validate() const {
  if (size < 16 || size > 4096) throw InputError("experiment", "size", "must be 16..4096 pixels");
  if (work_dir.empty()) throw InputError("experiment", "out", "a work folder is required");
  if (initial_normals != "sh" && initial_normals != "ps" && initial_normals != "truth")
    throw InputError("experiment", "initial_normals",
                     "expected \"sh\", \"ps\" or \"truth\", found \"" + initial_normals + "\"");
  sim.validate();
  fit.validate();
}

MerlSummary runMerlExperiment(const std::vector<std::string>& materialsIn, const ExperimentOptions& opt,
                              const ProgressFn& progress, const CancelToken* cancel) {
  opt.validate();
  std::vector<std::string> materials = materialsIn;
  if (materials.empty())
    for (const auto& m : sim::merlMaterials()) materials.push_back(m.name);
  for (const auto& m : materials) (void)sim::merlMaterial(m);  // unknown names fail before any work
  MerlSummary sum;
  for (size_t j = 0; j < materials.size(); ++j) {
    if (cancel) cancel->check();
    const std::string& name = materials[j];
    if (progress) progress(static_cast<double>(j) / static_cast<double>(materials.size()), "material " + name);
    const auto t0 = Clock::now();
    const fs::path dir = opt.work_dir / ("merl-" + safeName(name));
    MerlRow row;
    row.material = name;
    try {
      svbrdf::FitReport rep;
      const Session s = simulateAndFit(dir, "roughness-s3", opt, name, &rep, cancel);
      const svbrdf::Svbrdf fit = svbrdf::loadSvbrdf(s);
      const GroundTruth gt = loadGroundTruth(s);
      const double scale = radiometricScale(s);
      // The recovered BRDF: the pixel-mean weights times the bases, in BRDF units.
      const cv::Mat meanW = meanWeightsPerMaterial(fit.weights, gt.material_ids, static_cast<int>(gt.materials.size()));
      std::vector<double> w(static_cast<size_t>(fit.K()));
      for (int k = 0; k < fit.K(); ++k) w[static_cast<size_t>(k)] = meanW.at<double>(k, 0);
      const LocalBrdf est = localMixture(fit.bases, w, 1.0 / scale);
      const LocalBrdf truth = localBrdf(sim::merlMaterial(name));
      const SliceError se = sliceError(est, truth);
      row.slice_error = se.relative_rms;
      row.slice_log_rms = se.log_rms;
      row.slice_error_central = se.central_relative_rms;
      row.slice_error_mirror_side = se.mirror_side_relative_rms;
      row.brdf_error = relativeRmsError(est, truth, comparisonDirections());
      row.slice_truth = sliceValues(truth);
      row.slice_fit = sliceValues(est);
      if (!rep.iterations.empty()) row.heldout_rmse = rep.iterations.back().heldout_rmse;
    } catch (const Cancelled&) {
      throw;
    } catch (const Error& e) {
      throw InputError("MERL experiment", name, e.what());
    }
    row.seconds = since(t0);
    if (!opt.keep_sessions) {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
    log::info("evaluation", "MERL " + name + ": slice error " + std::to_string(row.slice_error));
    sum.rows.push_back(std::move(row));
  }
  std::vector<double> se, be, sc, sm;
  for (const auto& r : sum.rows) {
    se.push_back(r.slice_error);
    be.push_back(r.brdf_error);
    sc.push_back(r.slice_error_central);
    sm.push_back(r.slice_error_mirror_side);
  }
  sum.median_slice_error_central = medianOf(sc);
  sum.median_slice_error_mirror_side = medianOf(sm);
  sum.median_slice_error = medianOf(se);
  sum.median_brdf_error = medianOf(be);
  sum.mean_slice_error = se.empty() ? std::nan("") : std::accumulate(se.begin(), se.end(), 0.0) / static_cast<double>(se.size());
  sum.max_slice_error = se.empty() ? std::nan("") : *std::max_element(se.begin(), se.end());
  if (progress) progress(1.0, "MERL experiment done");
  return sum;
}

Json MerlSummary::toJson(bool with_slices) const {
  Json rs = Json::array();
  for (const auto& r : rows) {
    Json j{{"material", r.material},         {"slice_error", r.slice_error}, {"slice_log_rms", r.slice_log_rms},
           {"slice_error_central", r.slice_error_central}, {"slice_error_mirror_side", r.slice_error_mirror_side},
           {"brdf_error", r.brdf_error},     {"heldout_rmse", r.heldout_rmse}, {"seconds", r.seconds}};
    if (with_slices) {
      j["slice_truth"] = r.slice_truth;
      j["slice_fit"] = r.slice_fit;
    }
    rs.push_back(j);
  }
  return {{"experiment", "merl"},
          {"slice", "light at theta_i = 45 deg in the x-z plane; view swept in that plane, t = -80..80 deg (mirror at "
                    "t = 45, i.e. 135 deg from the surface on the light's side); green channel; relative RMS"},
          {"materials", static_cast<int>(rows.size())},
          {"median_slice_error", median_slice_error},
          {"mean_slice_error", mean_slice_error},
          {"max_slice_error", max_slice_error},
          {"median_slice_error_central", median_slice_error_central},
          {"median_slice_error_mirror_side", median_slice_error_mirror_side},
          {"slice_parts", "central: |t| <= 10 deg (close to theta_h = theta_d, what the dome shows a flat pixel); "
                          "mirror_side: t > 20 deg (theta_h 0-18 deg at theta_d 32-62 deg, never observed: extrapolated)"},
          {"median_brdf_error", median_brdf_error},
          {"rows", rs}};
}

RoughnessRow roughnessRow(const Session& s) {
  const GroundTruth gt = loadGroundTruth(s);
  if (gt.normals.empty()) throw InputError(s.groundTruthDir().string(), "normals.exr", "missing");
  const cv::Mat ours = fittedNormals(s);
  RoughnessRow row;
  row.preset = gt.preset;
  row.target_ra_um = sim::presetTargetRa_um(gt.preset);
  const RoughnessReport r = compareRoughness(ours, gt.normals);
  row.ours_deg = r.ours_deg;
  row.truth_deg = r.truth_deg;
  // Per-pixel angular error: the normals module's statistics (not duplicated here).
  row.mean_angular_error_deg = normals::angularError(ours, gt.normals).mean_deg;
  const auto sp = s.groundTruthDir() / "sample.json";
  if (fs::exists(sp)) {
    const Json sd = readJsonFile(sp);
    if (sd.contains("Ra_um") && sd["Ra_um"].is_number()) row.ra_um = sd["Ra_um"].get<double>();
  }
  return row;
}

RoughnessSummary runRoughnessExperiment(const ExperimentOptions& opt, const ProgressFn& progress, const CancelToken* cancel) {
  opt.validate();
  RoughnessSummary sum;
  const std::vector<std::string> presets{"roughness-s1", "roughness-s2", "roughness-s3", "roughness-s4"};
  std::vector<double> x, y;
  for (size_t j = 0; j < presets.size(); ++j) {
    if (cancel) cancel->check();
    if (progress) progress(static_cast<double>(j) / 4.0, presets[j]);
    const auto t0 = Clock::now();
    const fs::path dir = opt.work_dir / presets[j];
    RoughnessRow row;
    try {
      const Session s = simulateAndFit(dir, presets[j], opt, opt.sim.material_override, nullptr, cancel);
      row = roughnessRow(s);
    } catch (const Cancelled&) {
      throw;
    } catch (const Error& e) {
      throw InputError("roughness experiment", presets[j], e.what());
    }
    row.preset = presets[j];
    row.seconds = since(t0);
    if (!opt.keep_sessions) {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
    x.push_back(row.truth_deg);
    y.push_back(row.ours_deg);
    sum.rows.push_back(row);
  }
  sum.fit = linearFit(x, y);
  if (progress) progress(1.0, "roughness experiment done");
  return sum;
}

Json RoughnessSummary::toJson() const {
  Json rs = Json::array();
  for (const auto& r : rows)
    rs.push_back({{"preset", r.preset},
                  {"target_ra_um", r.target_ra_um},
                  {"ra_um", r.ra_um},
                  {"normal_deviation_deg", r.ours_deg},
                  {"truth_normal_deviation_deg", r.truth_deg},
                  {"mean_angular_error_deg", r.mean_angular_error_deg},
                  {"seconds", r.seconds}});
  return {{"experiment", "roughness"},
          {"normal_deviation", "RMS angle between each normal and the mean normal (degrees)"},
          {"r2", fit.r2},
          {"slope", fit.slope},
          {"intercept", fit.intercept},
          {"rows", rs}};
}

}  // namespace md::eval
