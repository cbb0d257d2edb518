// The live view's display conversion (widgets/liveview/frame_converter.hpp): one raw 2048x2048
// frame to the 8-bit picture, histogram, clipped count and focus measures of the central quarter,
// drawn zoomed out (1024x1024 on screen: decimated) or at 1:1 (full size). Target: <= 33 ms a frame
// (30 fps) on the 2-core build machine.
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "devices/api/frame.hpp"
#include "widgets/liveview/frame_converter.hpp"

namespace {

using md::dev::PixelFormat;

// A smooth scene with noise and a bright spot that clips (about 1 % of the pixels).
md::dev::Frame sceneFrame(PixelFormat format, int n) {
  const double max = md::dev::pixelFormatMaxCode(format);
  cv::Mat scene(n, n, CV_32FC1);
  for (int y = 0; y < n; ++y) {
    float* p = scene.ptr<float>(y);
    for (int x = 0; x < n; ++x) {
      const double u = double(x) / n, v = double(y) / n;
      const double r2 = (u - 0.7) * (u - 0.7) + (v - 0.3) * (v - 0.3);
      p[x] = static_cast<float>(0.15 + 0.5 * u * (1.0 - v) + 0.25 * std::sin(40.0 * u) * std::cos(31.0 * v) + (r2 < 0.003 ? 2.0 : 0.0));
    }
  }
  cv::Mat noise(n, n, CV_32FC1);
  cv::randn(noise, 0.0, 0.01);
  scene += noise;
  const bool rgb = format == PixelFormat::RGB8 || format == PixelFormat::RGB12;
  const int depth = md::dev::pixelFormatBits(format) == 8 ? CV_8U : CV_16U;
  md::dev::Frame f;
  f.camera = "bench";
  f.format = format;
  if (rgb) {
    cv::Mat c;
    cv::merge(std::vector<cv::Mat>{scene * 0.9, scene, scene * 0.7}, c);
    c.convertTo(f.data, CV_MAKETYPE(depth, 3), max);
  } else {
    scene.convertTo(f.data, depth, max);
  }
  return f;
}

// Args: pixel format (PixelFormat as int), displayed size in device pixels (0 = 1:1).
void BM_LiveView_Convert(benchmark::State& state) {
  const auto format = static_cast<PixelFormat>(state.range(0));
  const int display = static_cast<int>(state.range(1));
  const int n = 2048;
  const md::dev::Frame frame = sceneFrame(format, n);
  md::widgets::ConvertOptions o;
  o.display_width = display;
  o.display_height = display;
  o.clipped_overlay = true;
  o.focus = true;
  double clipped = 0.0;
  int out = 0;
  for (auto _ : state) {
    const md::widgets::LiveImage live = md::widgets::LiveFrameConverter::convert(frame, o);
    benchmark::DoNotOptimize(live.bgra.data);
    clipped = live.clipped_fraction;
    out = live.bgra.cols;
  }
  state.SetItemsProcessed(state.iterations());  // frames
  state.counters["clipped"] = clipped;
  state.SetLabel(std::string(md::dev::pixelFormatName(format)) + " 2048^2 -> " + std::to_string(out) + "^2" +
                 (display > 0 ? " (zoomed out)" : " (1:1)"));
}
BENCHMARK(BM_LiveView_Convert)
    ->ArgNames({"format", "display"})
    ->Args({static_cast<int>(PixelFormat::BayerRG12), 1024})
    ->Args({static_cast<int>(PixelFormat::RGB12), 1024})
    ->Args({static_cast<int>(PixelFormat::Mono8), 1024})
    ->Args({static_cast<int>(PixelFormat::BayerRG12), 0})
    ->Args({static_cast<int>(PixelFormat::RGB12), 0})
    ->Args({static_cast<int>(PixelFormat::Mono8), 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// For comparison: the path through Frame::toLinearRgb (float demosaicing) that the live view avoids.
void BM_LiveView_ToLinearRgbBaseline(benchmark::State& state) {
  const md::dev::Frame frame = sceneFrame(PixelFormat::BayerRG12, 2048);
  for (auto _ : state) {
    cv::Mat rgb = frame.toLinearRgb();
    cv::Mat out;
    rgb.convertTo(out, CV_8UC3, 255.0);
    benchmark::DoNotOptimize(out.data);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("BayerRG12 2048^2 -> 2048^2 via toLinearRgb + convertTo");
}
BENCHMARK(BM_LiveView_ToLinearRgbBaseline)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

}  // namespace
