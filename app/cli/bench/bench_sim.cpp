// Benchmarks of the simulator (core/sim, docs/simulator.md): one LED render, one raw frame, one
// HDR write, and the full capture (374 point lights + SH patterns + all-on + dark, 3-exposure
// brackets, HDR merge, EXR writes) at a given size. The full capture reports per-light time and the
// process's peak RSS as counters. Target: 512² full capture <= 60 s on the 2-core machine.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <filesystem>
#include <unistd.h>

#include "core/image/exr_io.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/sim/render.hpp"
#include "core/sim/sensor.hpp"
#include "core/sim/simulate.hpp"

namespace {
namespace fs = std::filesystem;

double peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;  // Linux: kB
}

md::Rig rigFor(int n) {
  md::Rig r;
  r.lights = md::defaultDomeLayout();
  r.camera.width = n;
  r.camera.height = n;
  return r;
}

void BM_SimRenderLed(benchmark::State& state) {
  const int n = int(state.range(0));
  const md::sim::Sample s = md::sim::makeSample("coin", n, 1);
  const md::sim::Renderer R(s, rigFor(n));
  size_t k = 0;
  for (auto _ : state) {
    cv::Mat acc;
    R.addLed(k++ % 374, 1.0, acc);
    benchmark::DoNotOptimize(acc.data);
  }
  state.SetItemsProcessed(state.iterations() * n * n);
}
BENCHMARK(BM_SimRenderLed)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_SimSensorFrame(benchmark::State& state) {
  const int n = int(state.range(0));
  cv::Mat rad(n, n, CV_32FC3);
  cv::randu(rad, 0, 2e6);
  md::sim::SensorOptions so;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    cv::Mat f = md::sim::simulateFrame(rad, 2000, so, seed++);
    benchmark::DoNotOptimize(f.data);
  }
  state.SetItemsProcessed(state.iterations() * n * n * 3);
}
BENCHMARK(BM_SimSensorFrame)->Arg(512)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// One 512² HDR image written as an EXR: `float` is what the first sessions wrote, `half_scaled` what
// sessions write now (half floats with a power-of-two scale for values past the half range).
void BM_SimWriteHdr(benchmark::State& state, bool halfScaled) {
  const int n = int(state.range(0));
  cv::Mat img(n, n, CV_32FC3);
  cv::randu(img, 0, 2e6);
  const fs::path p = fs::temp_directory_path() / ("md_bench_sim_" + std::to_string(::getpid()) + ".exr");
  md::ExrWriteOptions o;
  o.half = halfScaled;
  o.scale_to_fit = halfScaled;
  for (auto _ : state) md::writeExr(p, img, o);
  fs::remove(p);
}
BENCHMARK_CAPTURE(BM_SimWriteHdr, float, false)->Arg(512)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK_CAPTURE(BM_SimWriteHdr, half_scaled, true)->Arg(512)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// Full capture into a temporary folder (removed afterwards: 512² writes ~450 MB of EXR).
void BM_SimFullCapture(benchmark::State& state) {
  const int n = int(state.range(0));
  int conditions = 0, leds = 0;
  double seconds = 0;
  for (auto _ : state) {
    const fs::path dir = fs::temp_directory_path() / ("md_bench_sim_full_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const md::sim::SimReport r = md::sim::simulateSession(dir, "coin", n, 1);
    conditions = r.conditions_written;
    leds = r.led_renders;
    seconds = r.seconds;
    state.PauseTiming();
    fs::remove_all(dir);
    state.ResumeTiming();
  }
  state.counters["conditions"] = conditions;
  state.counters["ms_per_light"] = 1000.0 * seconds / std::max(1, leds);
  state.counters["peak_rss_MB"] = peakRssMb();
}
BENCHMARK(BM_SimFullCapture)->Arg(128)->Arg(512)->Iterations(1)->Unit(benchmark::kSecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
