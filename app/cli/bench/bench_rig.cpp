// LED visibility over a relief (core/rig/led_visibility.hpp): the cast-shadow map the SH normals and
// the SVBRDF fit (FitOptions::cast_shadows, refreshed after every kept iteration) compute.
//   microdome bench --benchmark_filter=LedVisibility
// Arguments: the field's size in pixels (the paper's 1.5 mm field at every size, so the pitch is
// 0.62 * 2424 / size µm) and the maps: 1 = the lit map only, 2 = the lit map and the map of the LEDs
// that clear the horizon by 10 degrees (what the fit computes with shadow_ratio_horizon_deg 10).
// Times are wall clock over all cores.
#include <benchmark/benchmark.h>

#include <cmath>

#include "core/rig/dome_layout.hpp"
#include "core/rig/led_visibility.hpp"
#include "core/rig/rig.hpp"

namespace {
constexpr double kPi = 3.14159265358979323846;

// Ridges 10 µm high every 100 µm (slopes up to 32 degrees: the low LEDs are hidden on their far
// sides) over a gentle 40 µm dome across the field.
cv::Mat testRelief(int n, double pitch_um) {
  cv::Mat h(n, n, CV_32F);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double x = (c - n / 2.0) * pitch_um, y = (n / 2.0 - r) * pitch_um;
      const double field = n * pitch_um;
      h.at<float>(r, c) = float(5 * std::sin(2 * kPi * x / 100) * std::cos(2 * kPi * y / 130) +
                                40 * (1 - (x * x + y * y) / (field * field)));
    }
  return h;
}

void BM_LedVisibility(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const bool pair = st.range(1) == 2;
  md::Rig rig;
  rig.lights = md::defaultDomeLayout();
  rig.camera.width = rig.camera.height = n;
  rig.camera.pixel_pitch_um = 0.62 * 2424.0 / n;
  const cv::Mat h = testRelief(n, rig.camera.pixel_pitch_um);
  double lit = 0;
  for (auto _ : st) {
    md::LedVisibilityMaps maps = md::ledVisibilityMaps(rig, h, 0.05, pair ? 10.0 : 0.0);
    const md::LedVisibility& v = maps.lit;
    benchmark::DoNotOptimize(maps.clear.bits.data());
    benchmark::DoNotOptimize(v.bits.data());
    size_t set = 0;
    for (uint64_t w : v.bits) set += static_cast<size_t>(__builtin_popcountll(w));
    lit = double(set) / (double(n) * n * v.leds);
  }
  st.counters["Mpixel_leds_per_s"] =
      benchmark::Counter(double(n) * n * double(rig.lights.size()) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["lit_share"] = lit;
}
BENCHMARK(BM_LedVisibility)->Args({512, 2})->Args({1024, 1})->Args({1024, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
}  // namespace
