// Benchmarks of the SVBRDF fit (core/svbrdf): speed, memory and accuracy. docs/benchmarks.md.
//   FitSynthetic/<size>   whole fit (K = 3, 374 lights, 3 iterations) of data rendered on the fly by
//                         the model itself (no session on disk): seconds per iteration, pixel-lights
//                         per second, peak RSS.
//   FitSimulated/<preset>/<size>  simulated session (core/sim: MERL materials, noise, shadows, stray
//                         light, 2 px drift, registered; SH initial normals) at <size>^2 x 374 lights,
//                         fit with K chosen by CV: normal error vs ground truth (and the SH start's),
//                         K vs the materials present in the field, held-out PSNR/SSIM (core/evaluation).
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <random>
#include <string>
#include <set>

#include "core/evaluation/fit_evaluation.hpp"
#include "core/evaluation/ground_truth.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/normals/normals_session.hpp"
#include "core/registration/registration.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/session/session.hpp"
#include "core/sim/render.hpp"
#include "core/sim/sample.hpp"
#include "core/sim/simulate.hpp"
#include "core/svbrdf/fit.hpp"
#include "core/util/json_util.hpp"

namespace {

using namespace md;
using namespace md::svbrdf;

// MD_BENCH_NDF=rgb: the fits use one NDF per colour channel (FitOptions::ndf_per_channel).
bool benchNdfPerChannel() {
  const char* e = std::getenv("MD_BENCH_NDF");
  return e && std::string(e) == "rgb";
}

double peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // kB on Linux
}

// Three materials in blobs, bumpy normals; weights pure with soft edges.
struct SyntheticScene {
  Rig rig;
  std::vector<Basis> bases;
  cv::Mat w, n;
  explicit SyntheticScene(int size) {
    rig.lights = defaultDomeLayout();
    rig.camera.width = rig.camera.height = size;
    rig.camera.pixel_pitch_um = 0.62 * 2424.0 / size;  // the paper's 1.5 mm field at every size
    bases = {makeBeckmannBasis({0.55, 0.3, 0.15}, 0.25, 0.12, {1.0, 0.85, 0.6}),
             makeBeckmannBasis({0.1, 0.12, 0.5}, 0.6, 0.3), makeBeckmannBasis({0.7, 0.7, 0.65}, 0.05, 0.5)};
    w = cv::Mat(size, size, CV_32FC3);
    n = cv::Mat(size, size, CV_32FC3);
    for (int r = 0; r < size; ++r)
      for (int c = 0; c < size; ++c) {
        const double x = double(c) / size, y = double(r) / size;
        const double f = std::sin(9 * x + 2) * std::cos(7 * y - 1);
        cv::Vec3f wv = f > 0.3 ? cv::Vec3f(1, 0, 0) : f < -0.3 ? cv::Vec3f(0, 1, 0) : cv::Vec3f(0, 0, 1);
        w.at<cv::Vec3f>(r, c) = wv;
        const double gx = 0.25 * std::cos(40 * x) * std::sin(33 * y), gy = -0.2 * std::sin(37 * x) * std::cos(29 * y);
        cv::Vec3f nv(float(-gx), float(-gy), 1.0f);
        n.at<cv::Vec3f>(r, c) = nv / float(cv::norm(nv));
      }
  }
};

void BM_FitSynthetic(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  SyntheticScene scene(size);
  auto src = makeSyntheticSource(scene.rig, scene.bases, scene.w, scene.n, 0.005, 1, /*fast=*/true);
  // initial normals: the truth perturbed (as from the SH step)
  cv::Mat init = scene.n.clone();
  std::mt19937 rng(3);
  std::normal_distribution<float> N(0, 0.03f);
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      cv::Vec3f v = init.at<cv::Vec3f>(r, c);
      v[0] += N(rng);
      v[1] += N(rng);
      init.at<cv::Vec3f>(r, c) = v / float(cv::norm(v));
    }
  FitOptions opt;
  opt.K = 3;
  opt.max_iterations = 3;
  if (const char* e = std::getenv("MD_BENCH_NOISE_REL")) opt.observation_noise_rel = std::atof(e);
  if (std::getenv("MD_BENCH_PAPER")) applyPaperSettings(opt);  // fit --paper; the switches below override
  if (const char* p = std::getenv("MD_BENCH_PRIOR_DEG")) opt.normal_prior_deg = std::atof(p);
  if (const char* p = std::getenv("MD_BENCH_PRIOR_SPREAD")) opt.normal_prior_spread = std::atof(p);
  if (const char* p = std::getenv("MD_BENCH_SHADOW_RATIO")) opt.shadow_ratio = std::atof(p);
  if (const char* p = std::getenv("MD_BENCH_CAST_SHADOWS")) opt.cast_shadows = std::atoi(p) != 0;
  if (const char* p = std::getenv("MD_BENCH_FRESNEL")) opt.fresnel_theta_d = std::string(p) == "theta-d";
  if (const char* p = std::getenv("MD_BENCH_RATIO_HORIZON_DEG")) opt.shadow_ratio_horizon_deg = std::atof(p);
  if (const char* p = std::getenv("MD_BENCH_STRAY_AUTO")) opt.stray_light_auto = std::atoi(p) != 0;
  opt.ndf_per_channel = benchNdfPerChannel();
  FitResult res;
  for (auto _ : state) {
    FitInput in;
    in.source = src.get();
    in.rig = &scene.rig;
    in.initial_normals = init;
    res = fitSvbrdf(in, opt);
  }
  const auto& rep = res.report;
  double perIt = 0;
  for (const auto& it : rep.iterations) perIt += it.seconds;
  perIt /= std::max<size_t>(1, rep.iterations.size());
  state.counters["seconds_total"] = rep.seconds_total;
  state.counters["seconds_per_iteration"] = perIt;
  state.counters["iterations"] = double(rep.iterations.size());
  state.counters["Mpixel_lights_per_s"] = rep.pixel_lights_per_second / 1e6;
  state.counters["peak_rss_MB"] = peakRssMb();
  state.counters["normal_err_mean_deg"] = normalError(res.svbrdf.normals, scene.n).mean_deg;
  state.counters["heldout_rmse"] = rep.iterations.empty() ? 0 : rep.iterations.back().heldout_rmse;
  if (rep.stray_choice.decided) state.counters["stray_used"] = rep.stray_choice.used;
}
BENCHMARK(BM_FitSynthetic)->Arg(256)->Arg(512)->Arg(1024)->Arg(2048)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// The issue-4 accuracy protocol: a simulated session (MERL materials, sensor noise, cast shadows,
// stray light, drift of MD_BENCH_DRIFT_PX pixels, default 2), registered (core/registration), SH
// initial normals (core/normals), then the fit with K chosen by cross-validation.
void BM_FitSimulated(benchmark::State& state, const std::string& preset) {
  const int size = static_cast<int>(state.range(0));
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("md_bench_fit_" + preset + "_" + std::to_string(size) + "_" +
                                                    std::to_string(::getpid()));
  fs::remove_all(dir);
  sim::SimOptions so;
  const char* drift = std::getenv("MD_BENCH_DRIFT_PX");
  so.drift.max_px = drift ? std::atof(drift) : 2.0;
  if (std::getenv("MD_BENCH_SIM_NO_STRAY")) so.render.stray_light = false;  // diagnostics (docs/benchmarks.md)
  sim::simulateSession(dir, preset, size, 1, so);
  Session s = Session::open(dir);
  if (so.drift.enabled()) reg::registerSession(s);
  normals::computeSessionNormals(s);
  const cv::Mat gtN = readExr(s.groundTruthDir() / "normals.exr");
  FitOptions opt;
  FitInput start;  // the starting maps as fitSession reads them (both, for the counters)
  loadSessionStartNormals(s, opt, start);
  const cv::Mat initN = start.initial_normals_name == "results/normals_sh.exr" ? start.initial_normals : cv::Mat();
  const cv::Mat& psN = start.alternative_normals;
  opt.fuse_ps_normals = std::getenv("MD_BENCH_NO_FUSE") == nullptr;  // diagnostics: the SH start alone
  opt.K = 0;
  if (const char* k = std::getenv("MD_BENCH_K")) opt.K = std::atoi(k);
  opt.stray_light = std::getenv("MD_BENCH_FIT_STRAY") != nullptr;
  opt.ndf_per_channel = benchNdfPerChannel();
  if (std::getenv("MD_BENCH_PAPER")) applyPaperSettings(opt);  // fit --paper; the switches below override
  if (const char* p = std::getenv("MD_BENCH_PRIOR_DEG")) opt.normal_prior_deg = std::atof(p);
  if (const char* p = std::getenv("MD_BENCH_PRIOR_SPREAD")) opt.normal_prior_spread = std::atof(p);
  if (const char* p = std::getenv("MD_BENCH_SHADOW_RATIO")) opt.shadow_ratio = std::atof(p);
  if (const char* p = std::getenv("MD_BENCH_CAST_SHADOWS")) opt.cast_shadows = std::atoi(p) != 0;
  if (const char* p = std::getenv("MD_BENCH_FRESNEL")) opt.fresnel_theta_d = std::string(p) == "theta-d";
  if (const char* p = std::getenv("MD_BENCH_RATIO_HORIZON_DEG")) opt.shadow_ratio_horizon_deg = std::atof(p);
  if (const char* p = std::getenv("MD_BENCH_PS_SHARE")) opt.ps_share_max = std::atof(p);
  if (const char* p = std::getenv("MD_BENCH_SH_MARGIN")) opt.sh_choice_margin = std::atof(p);
  if (const char* p = std::getenv("MD_BENCH_STRAY_AUTO")) opt.stray_light_auto = std::atoi(p) != 0;
  if (const char* p = std::getenv("MD_BENCH_K_SMALL_SHARE")) opt.k_small_share = std::atof(p);
  if (const char* p = std::getenv("MD_BENCH_K_SMALL_FACTOR")) opt.k_small_factor = std::atof(p);
  FitResult res;
  for (auto _ : state) res = fitSession(s, opt);
  state.counters["K_chosen"] = res.report.K;
  if (res.report.stray_choice.decided) {
    state.counters["stray_used"] = res.report.stray_choice.used;
    state.counters["stray_cv_ratio"] = res.report.stray_choice.cv_with / res.report.stray_choice.cv_without;
  }
  for (const auto& [k, e] : res.report.k_cv)  // the automatic K's CV error per K (docs/svbrdf-fit.md)
    state.counters["k_cv_" + std::to_string(k)] = e;
  for (size_t i = 0; i < res.report.k_small.size(); ++i) {  // the small-material check's candidates
    const auto& m = res.report.k_small[i];
    const std::string key = "k_small" + std::to_string(i);
    state.counters[key + "_K"] = m.K;
    state.counters[key + "_accepted"] = m.accepted;
    state.counters[key + "_share"] = m.share;
    state.counters[key + "_gain"] = m.error_before > 0 ? 1 - m.error_after / m.error_before : 0;
    state.counters[key + "_cv_ratio"] = m.cv_before > 0 ? m.cv_after / m.cv_before : 0;
  }
  // Per material (ground-truth ids, as `microdome evaluate`'s normals member): the start's and the
  // fit's mean normal error and the share of the field, named by material index (the preset's
  // materials.json names them). True K: the materials present in the field.
  const eval::GroundTruth truth = eval::loadGroundTruth(s);
  const Json fitByMaterial = eval::normalErrorByMaterial(res.svbrdf.normals, truth);
  state.counters["K_true"] = double(fitByMaterial.size());
  cv::Mat fused;  // the fit's start with two maps: their weighted mean
  if (!initN.empty() && !psN.empty() && opt.fuse_ps_normals) {
    fused = initN.clone();
    fuseNormals(fused, psN, start.alternative_residual, opt.ps_residual_full, opt.ps_residual_none, opt.ps_share_max);
  }
  const Json startByMaterial = fused.empty() ? Json::array() : eval::normalErrorByMaterial(fused, truth);
  for (size_t i = 0; i < fitByMaterial.size(); ++i) {
    const Json& m = fitByMaterial[i];
    const std::string tag = "mat" + std::to_string(m["id"].get<int>());
    state.counters[tag + "_share"] = m["pixel_fraction"].get<double>();
    state.counters[tag + "_fit_deg"] = m["mean_deg"].get<double>();
    if (i < startByMaterial.size()) state.counters[tag + "_start_deg"] = startByMaterial[i]["mean_deg"].get<double>();
  }
  const NormalError ne = normalError(res.svbrdf.normals, gtN);
  state.counters["normal_err_mean_deg"] = ne.mean_deg;
  state.counters["normal_err_median_deg"] = ne.median_deg;
  state.counters["normal_err_p95_deg"] = ne.p95_deg;
  if (!initN.empty()) state.counters["sh_normal_err_mean_deg"] = normalError(initN, gtN).mean_deg;
  if (!psN.empty()) state.counters["ps_normal_err_mean_deg"] = normalError(psN, gtN).mean_deg;
  if (!fused.empty()) state.counters["mean_start_normal_err_mean_deg"] = normalError(fused, gtN).mean_deg;
  state.counters["fit_seconds"] = res.report.seconds_total;
  state.counters["excluded_saturated"] = double(res.report.excluded_saturated);
  // Held-out PSNR/SSIM with the evaluation module (Table 2 protocol).
  auto src = openSessionSource(s);
  const std::vector<Basis>& bases = res.svbrdf.bases;
  const relight::BasisBrdfFn brdf = [&](int k, const Eigen::Vector3d& n, const Eigen::Vector3d& o,
                                        const Eigen::Vector3d& i) { return evalBasis(bases[k], n, o, i); };
  eval::FitEvaluationOptions eo;
  eo.max_train_lights = 40;
  eval::strayFromFit(s, res.svbrdf, eo);                   // as microdome evaluate does:
  eo.relief_um = eval::fittedRelief(res.svbrdf, s.rig());  // the fit's stray term and cast shadows
  eo.saturation_per_light = sessionSaturationLevels(s, *src);  // also without clipped highlights
  eo.labels = truth.material_ids;                              // and by true material
  const eval::FitEvaluation ev = eval::evaluateRendering(*src, s.rig(), res.svbrdf.weights, res.svbrdf.normals,
                                                         res.svbrdf.K(), brdf, eval::heldoutConditions(s), eo);
  state.counters["heldout_psnr_db"] = ev.heldout.psnr;
  state.counters["heldout_psnr_robust_db"] = ev.heldout.psnr_robust;
  state.counters["heldout_ssim"] = ev.heldout.ssim;
  state.counters["train_psnr_db"] = ev.train.psnr;
  state.counters["unclipped_heldout_psnr_db"] = ev.heldout_unclipped.psnr;
  state.counters["unclipped_heldout_ssim"] = ev.heldout_unclipped.ssim;
  // by true material: the training PSNR (against the material's own peak), the signed bias and
  // the bias under lights beyond 60 degrees from the zenith (where the stray light weighs most)
  for (const eval::GroupMetrics& g : ev.train_groups) {
    const std::string tag = "mat" + std::to_string(g.id);
    state.counters[tag + "_train_psnr_db"] = g.psnr;
    state.counters[tag + "_train_bias"] = g.bias_rel;
    if (g.bands.size() == 3) state.counters[tag + "_train_bias_60_90"] = g.bands[2].bias_rel;
  }
  // The noise ceiling: the simulator's own noise-free render (the exact model, true normals, stray
  // light and shadows included) against the same held-out images on the same pixels as the fit's
  // unclipped figures (clipped highlights, which no unclipped render can match, left out). No model
  // can do better on average than the ceiling, so the fit's figures are to be read against it.
  {
    const sim::Sample smp = sim::makeSample(preset, size, 1);
    const sim::Renderer truth(smp, s.rig(), so.render);
    eval::SetMetricsAccumulator accTruth(eo.ssim);
    const std::set<std::string> held = eval::heldoutConditions(s);
    const cv::Rect full(0, 0, size, size);
    const bool verbose = std::getenv("MD_BENCH_VERBOSE") != nullptr;
    relight::RenderOptions ro;  // (verbose only) the rendering of evaluateRendering
    ro.view = s.rig().camera.view;
    ro.height_um = eo.relief_um;
    ro.cast_shadows = true;
    for (int l = 0; l < src->lightCount(); ++l) {
      if (!held.count(src->condition(l))) continue;
      const LightCondition* c = s.plan().find(src->condition(l));
      if (!c) continue;
      const cv::Mat obs = src->read(l, full);
      const cv::Mat mask = eval::unclippedMask(obs, eo.saturation_per_light[size_t(l)], eo.mask);
      const cv::Mat tr = truth.render(*c);
      accTruth.add(obs, tr, mask);
      if (verbose) {
        cv::Mat fit = relight::renderWeighted(res.svbrdf.weights, res.svbrdf.normals, res.svbrdf.K(), brdf, s.rig(),
                                              relight::RenderLight::fromRig(s.rig(), size_t(src->led(l))), ro);
        if (!eo.stray_rgb.empty())
          eval::addStrayTerm(res.svbrdf.weights, eo.ambient_rgb, eo.stray_rgb[size_t(src->led(l))], fit);
        const Light& li = s.rig().lights[size_t(src->led(l))];
        std::printf("held-out %s elevation %.1f deg: SSIM fit %.3f truth %.3f, PSNR fit %.1f truth %.1f dB\n",
                    src->condition(l).c_str(), 90.0 - std::acos(li.position_mm.normalized().z()) * 180.0 / 3.14159265,
                    eval::ssim(obs, fit, mask, eo.ssim), eval::ssim(obs, tr, mask, eo.ssim), eval::psnr(obs, fit, mask),
                    eval::psnr(obs, tr, mask));
      }
    }
    const eval::SetMetrics mt = accTruth.result();
    state.counters["ceiling_heldout_psnr_db"] = mt.psnr;
    state.counters["ceiling_heldout_ssim"] = mt.ssim;
  }
  if (std::getenv("MD_BENCH_KEEP_SESSION")) {  // diagnostics: keep the simulated, fitted session
    std::cerr << "FitSimulated: session kept in " << dir << "\n";
    return;
  }
  fs::remove_all(dir);
}
BENCHMARK_CAPTURE(BM_FitSimulated, coin, std::string("coin"))->Arg(48)->Arg(128)->Arg(512)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK_CAPTURE(BM_FitSimulated, banknote, std::string("banknote"))->Arg(128)->Arg(512)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK_CAPTURE(BM_FitSimulated, printout, std::string("printout"))->Arg(128)->Arg(512)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
