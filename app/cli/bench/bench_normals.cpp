// Normal-estimation accuracy and speed on simulated captures (docs/benchmarks.md, "normals").
//   microdome bench 'Normals'
// Each case simulates (once; reused from the temp folder on later runs) a noisy capture of a preset
// at 512² (SH patterns + 94 point lights spread over the dome, HDR brackets merged with the sensor
// noise of md::sim), runs the SH normals (default options: cast shadows from the PS relief) and the
// Lambertian baseline and reports their angular error against the simulator's ground truth as
// counters (degrees).
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

#include "core/normals/normals_session.hpp"
#include "core/sim/simulate.hpp"

namespace {
namespace fs = std::filesystem;

const char* kPresets[] = {"coin", "banknote", "printout"};

void BM_NormalsShVsPs(benchmark::State& st) {
  const std::string preset = kPresets[st.range(0)];
  const int size = static_cast<int>(st.range(1));
  const fs::path dir = fs::temp_directory_path() / ("microdome-bench-normals-" + preset + "-" + std::to_string(size));
  md::sim::SimOptions so;
  so.point_lights = 94;
  if (!fs::exists(dir / "session.json") || !fs::exists(dir / "ground_truth" / "normals.exr")) {
    std::error_code ec;
    fs::remove_all(dir, ec);
    md::sim::simulateSession(dir, preset, size, 1, so);
  }
  md::Session s = md::Session::open(dir);
  double shSeconds = 0, psSeconds = 0, reliefSeconds = 0;
  for (auto _ : st) {
    md::normals::SessionNormalsOptions ps;
    ps.method = md::normals::Method::Ps;
    ps.write_current = false;
    psSeconds = md::normals::computeSessionNormals(s, ps).seconds;
    md::normals::SessionNormalsOptions sh;
    sh.method = md::normals::Method::Sh;
    const auto rep = md::normals::computeSessionNormals(s, sh);
    shSeconds = rep.seconds;
    reliefSeconds = rep.summary.value("shadow_relief_seconds", 0.0);
  }
  const md::Json e = md::normals::evaluateSessionNormals(s);
  st.counters["sh_mean_deg"] = e["sh"]["mean_deg"].get<double>();
  st.counters["sh_median_deg"] = e["sh"]["median_deg"].get<double>();
  st.counters["sh_p95_deg"] = e["sh"]["p95_deg"].get<double>();
  st.counters["ps_mean_deg"] = e["ps"]["mean_deg"].get<double>();
  st.counters["ps_median_deg"] = e["ps"]["median_deg"].get<double>();
  st.counters["sh_seconds"] = shSeconds;
  st.counters["ps_seconds"] = psSeconds;
  st.counters["sh_relief_seconds"] = reliefSeconds;  // part of sh_seconds: the PS relief for the cast shadows
  st.counters["pixels"] = double(size) * size;
  st.SetLabel(preset);
}
BENCHMARK(BM_NormalsShVsPs)
    ->ArgsProduct({{0, 1, 2}, {512}})
    ->ArgNames({"preset", "size"})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);
}  // namespace
