// Interactive relighting (core/relight/interactive.hpp): frames per second of the per-pixel cache at
// 1024^2 with K = 3 bases, against the exact relight::render of the same SVBRDF and light in the
// same run (counter speedup_vs_exact; the exact render is timed once before the loop).
//   microdome bench RelightInteractive
// Wall-clock times (UseRealTime): the frame is shaded on all cores.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "core/relight/interactive.hpp"
#include "core/relight/render.hpp"

namespace {

// K = 3 (sharp, broad with a Fresnel slope, one NDF per colour channel) over varied normals.
md::svbrdf::Svbrdf benchSvbrdf(int n) {
  namespace sv = md::svbrdf;
  sv::Svbrdf s;
  s.bases.push_back(sv::makeBeckmannBasis({0.25, 0.2, 0.15}, 0.8, 0.07));
  sv::Basis b1 = sv::makeBeckmannBasis({0.5, 0.35, 0.1}, 0.4, 0.3, {1.0, 0.8, 0.5});
  b1.fresnel_slope = 1.5;
  s.bases.push_back(b1);
  s.bases.push_back(sv::makeBeckmannBasis({0.1, 0.3, 0.4}, 0.6, 0.15));
  s.weights.create(n, n, CV_32FC3);
  s.normals.create(n, n, CV_32FC3);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double a = 0.5 + 0.5 * std::sin(0.009 * c + 0.005 * r), b = 0.5 + 0.5 * std::cos(0.007 * r);
      s.weights.at<cv::Vec3f>(r, c) = cv::Vec3f(float(a * b), float((1 - a) * b), float(1 - b));
      const double p = 0.6 * std::sin(0.021 * c + 0.4 * std::cos(0.013 * r)), q = 0.65 * std::cos(0.017 * r);
      const double len = std::sqrt(p * p + q * q + 1);
      s.normals.at<cv::Vec3f>(r, c) = cv::Vec3f(float(-p / len), float(-q / len), float(1 / len));
    }
  return s;
}

md::Rig benchGrid(int n) {
  md::Rig g;
  g.camera.width = g.camera.height = n;
  g.camera.pixel_pitch_um = 1.0;
  return g;
}

md::relight::RenderLight lightAt(int frame, bool point) {
  md::relight::RenderLight l;
  const double az = 0.05 * frame, el = 0.5 + 0.3 * std::sin(0.03 * frame);  // a light being dragged
  l.direction = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  if (point) {
    l.kind = md::relight::RenderLight::Kind::Point;
    l.position_mm = l.direction * 5.0;  // 5 mm away over a 1 mm field
    l.reference_distance_mm = 5.0;
  } else {
    l.kind = md::relight::RenderLight::Kind::Directional;
  }
  return l;
}

void runFrames(benchmark::State& st, bool point, int downsample) {
  const int n = static_cast<int>(st.range(0));
  const auto s = benchSvbrdf(n);
  const md::Rig g = benchGrid(n);
  md::relight::InteractiveOptions io;
  io.downsample = downsample;
  const auto t0 = std::chrono::steady_clock::now();
  const md::relight::RelightCache cache(s, g, io);
  const double buildS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto t1 = std::chrono::steady_clock::now();
  cv::Mat exact = md::relight::render(s, g, lightAt(0, point));
  const double exactS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  benchmark::DoNotOptimize(exact.data);
  cv::Mat out;
  int frame = 0;
  const auto t2 = std::chrono::steady_clock::now();
  for (auto _ : st) {
    cache.render(lightAt(++frame, point), out);
    benchmark::DoNotOptimize(out.data);
  }
  const double frameS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count() / double(frame);
  st.counters["fps"] = 1.0 / frameS;
  st.counters["exact_ms"] = exactS * 1e3;
  st.counters["speedup_vs_exact"] = exactS / frameS;
  st.counters["cache_build_ms"] = buildS * 1e3;
}

void BM_RelightInteractiveDirectional(benchmark::State& st) { runFrames(st, false, 1); }
void BM_RelightInteractivePoint(benchmark::State& st) { runFrames(st, true, 1); }
void BM_RelightInteractiveDragHalf(benchmark::State& st) { runFrames(st, false, 2); }
BENCHMARK(BM_RelightInteractiveDirectional)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_RelightInteractivePoint)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_RelightInteractiveDragHalf)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace
