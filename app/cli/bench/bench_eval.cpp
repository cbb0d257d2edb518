// Evaluation benchmarks (docs/benchmarks.md, "evaluation"):
//   microdome bench 'Eval'
//   BM_EvalRoughnessR2/<size>/<lights>    the roughness experiment (Fig. 9): R^2 over roughness-s1..s4
//   BM_EvalMerl/<size>/<materials>/<lights>  the MERL experiment (Fig. 10) on <materials> materials
//                                          spread evenly over the table: median 135-degree slice error
//   BM_EvalSsim/<size>, BM_EvalRender/<size>  metric and relighting throughput
// The experiments run once (they simulate and fit whole sessions); their counters are the figures.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>
#include <unistd.h>

#include "core/evaluation/experiments.hpp"
#include "core/evaluation/image_metrics.hpp"
#include "core/relight/render.hpp"

namespace {
namespace fs = std::filesystem;

fs::path scratchDir(const std::string& tag) {
  const fs::path p = fs::temp_directory_path() / ("microdome-bench-eval-" + tag + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void BM_EvalRoughnessR2(benchmark::State& st) {
  md::eval::ExperimentOptions o;
  o.size = static_cast<int>(st.range(0));
  o.point_lights = st.range(1) > 0 ? static_cast<int>(st.range(1)) : -1;
  o.work_dir = scratchDir("roughness");
  o.keep_sessions = false;
  md::eval::RoughnessSummary sum;
  for (auto _ : st) sum = md::eval::runRoughnessExperiment(o);
  fs::remove_all(o.work_dir);
  st.counters["r2"] = sum.fit.r2;
  st.counters["slope"] = sum.fit.slope;
  for (const auto& r : sum.rows) {
    const std::string s = r.preset.substr(r.preset.size() - 2);
    st.counters["ours_deg_" + s] = r.ours_deg;
    st.counters["truth_deg_" + s] = r.truth_deg;
  }
}
BENCHMARK(BM_EvalRoughnessR2)->Args({64, 0})->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_EvalMerl(benchmark::State& st) {
  md::eval::ExperimentOptions o;
  o.size = static_cast<int>(st.range(0));
  o.point_lights = st.range(2) > 0 ? static_cast<int>(st.range(2)) : -1;
  o.work_dir = scratchDir("merl");
  const char* ndf = std::getenv("MD_BENCH_NDF");  // rgb: one NDF per colour channel
  o.fit.ndf_per_channel = ndf && std::string(ndf) == "rgb";
  o.keep_sessions = false;
  const auto& table = md::sim::merlMaterials();
  const size_t n = std::min(table.size(), static_cast<size_t>(st.range(1)));
  std::vector<std::string> names;
  for (size_t j = 0; j < n; ++j) names.push_back(table[j * table.size() / n].name);
  md::eval::MerlSummary sum;
  for (auto _ : st) sum = md::eval::runMerlExperiment(names, o);
  fs::remove_all(o.work_dir);
  st.counters["materials"] = static_cast<double>(sum.rows.size());
  st.counters["median_slice_error"] = sum.median_slice_error;
  st.counters["mean_slice_error"] = sum.mean_slice_error;
  st.counters["max_slice_error"] = sum.max_slice_error;
  st.counters["median_brdf_error"] = sum.median_brdf_error;
  st.counters["median_slice_error_central"] = sum.median_slice_error_central;
  st.counters["median_slice_error_mirror_side"] = sum.median_slice_error_mirror_side;
  double le10 = 0;
  for (const auto& r : sum.rows) le10 += r.slice_error <= 0.10 ? 1 : 0;
  st.counters["fraction_le_10pct"] = sum.rows.empty() ? 0 : le10 / static_cast<double>(sum.rows.size());
}
BENCHMARK(BM_EvalMerl)->Args({64, 10, 0})->Args({64, 100, 0})->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_EvalSsim(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  cv::Mat a(n, n, CV_32FC3), b(n, n, CV_32FC3);
  cv::RNG rng(1);
  rng.fill(a, cv::RNG::UNIFORM, 0.0, 1.0);
  rng.fill(b, cv::RNG::NORMAL, 0.0, 0.01);
  b += a;
  for (auto _ : st) benchmark::DoNotOptimize(md::eval::ssim(a, b));
  st.counters["Mpx_per_s"] = benchmark::Counter(double(n) * n * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_EvalSsim)->Arg(512)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EvalRender(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0)), K = 3;
  md::svbrdf::Svbrdf s;
  for (int k = 0; k < K; ++k) s.bases.push_back(md::svbrdf::makeBeckmannBasis({0.3, 0.2, 0.1}, 0.5, 0.1 + 0.1 * k));
  s.weights = cv::Mat(n, n, CV_32FC3, cv::Scalar(0.3, 0.3, 0.4));
  s.normals = cv::Mat(n, n, CV_32FC3, cv::Scalar(0.1, 0.05, 0.9937));
  md::Rig rig;
  rig.camera.width = rig.camera.height = n;
  md::relight::RenderLight l;
  l.position_mm = {10, 5, 35};
  for (auto _ : st) benchmark::DoNotOptimize(md::relight::render(s, rig, l).data);
  st.counters["Mpx_per_s"] = benchmark::Counter(double(n) * n * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["K"] = K;
}
BENCHMARK(BM_EvalRender)->Arg(512)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
