// The height view (widgets/heightview): frames per second while the camera rotates, for maps of
// 1024^2 and 2424^2 (the full sensor), with the level of detail (the reduced grid drawn while the
// camera moves, without multisampling, as during a drag) and without it (the full map every frame,
// multisampled, as when still), in an 800 x 600 view, and the time to build the surface from a map.
// Built as its own executable, microdome-bench-gui (the CLI stays free of GUI libraries). Needs a
// display: run under Xvfb,
//   xvfb-run -a -s "-screen 0 1280x1024x24" build/app/cli/microdome-bench-gui
// Target: >= 30 fps at 1024^2 while rotating.
#include <benchmark/benchmark.h>

#include <QApplication>
#include <QElapsedTimer>
#include <cmath>
#include <memory>
#include <opencv2/core.hpp>
#include <vtkCamera.h>
#include <vtkRenderer.h>

#include "widgets/heightview/height_view.hpp"

namespace {

constexpr int kViewWidth = 800, kViewHeight = 600;
constexpr double kPitch = 0.62;

// A relief of a few µm: crossed waves and a raised disc, so shading has detail everywhere.
cv::Mat relief(int n) {
  cv::Mat h(n, n, CV_32FC1);
  for (int r = 0; r < n; ++r) {
    float* p = h.ptr<float>(r);
    for (int c = 0; c < n; ++c) {
      const double u = double(c) / n, v = double(r) / n;
      const double d = std::hypot(u - 0.5, v - 0.5);
      p[c] = static_cast<float>(0.4 * std::sin(60 * u) * std::cos(47 * v) + (d < 0.3 ? 2.0 : 0.0));
    }
  }
  return h;
}

// The GUI application, created on first use; nullptr (with the reason) when it cannot be.
QApplication* guiApp(std::string& why) {
  if (auto* existing = QCoreApplication::instance()) {
    if (auto* a = qobject_cast<QApplication*>(existing)) return a;
    why = "a console application exists already";
    return nullptr;
  }
  if (qEnvironmentVariableIsEmpty("DISPLAY") && qEnvironmentVariableIsEmpty("WAYLAND_DISPLAY")) {
    why = "needs a display: run under xvfb-run -a";
    return nullptr;
  }
  md::widgets::VtkView::setDefaultSurfaceFormat();
  static int argc = 1;
  static char name[] = "microdome-bench";
  static char* argv[] = {name, nullptr};
  return new QApplication(argc, argv);  // lives until the process ends
}

bool waitForFrame(md::widgets::HeightView& v, int before) {
  QElapsedTimer t;
  t.start();
  while (v.framesRendered() <= before) {
    if (t.elapsed() > 60000) return false;
    QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
  }
  return true;
}

// Args: map size (pixels a side), level of detail (1: the reduced grid, as while dragging).
void BM_HeightView_Rotate(benchmark::State& state) {
  std::string why;
  if (!guiApp(why)) {
    state.SkipWithError(why.c_str());
    return;
  }
  const int n = static_cast<int>(state.range(0));
  md::widgets::HeightView view;
  view.resize(kViewWidth, kViewHeight);
  view.setHeights(relief(n), kPitch);
  view.setExaggeration(20);
  view.show();
  if (!waitForFrame(view, 0)) {
    state.SkipWithError("the view never drew a frame");
    return;
  }
  view.setInteracting(state.range(1) != 0);
  int before = view.framesRendered();
  view.requestRender();
  waitForFrame(view, before);
  vtkCamera* cam = view.renderer()->GetActiveCamera();
  for (auto _ : state) {
    cam->Azimuth(2.0);
    view.renderer()->ResetCameraClippingRange();
    before = view.framesRendered();
    view.requestRender();
    if (!waitForFrame(view, before)) {
      state.SkipWithError("a frame took more than a minute");
      break;
    }
  }
  const auto grid = view.drawnGrid();
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["grid"] = grid[0];
  state.counters["triangles"] = 2.0 * (grid[0] - 1) * (grid[1] - 1);
}
BENCHMARK(BM_HeightView_Rotate)
    ->ArgsProduct({{1024, 2424}, {1, 0}})
    ->ArgNames({"size", "lod"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(3.0);

// Building the surfaces (full and reduced grids) from a map.
void BM_HeightView_SetHeights(benchmark::State& state) {
  std::string why;
  if (!guiApp(why)) {
    state.SkipWithError(why.c_str());
    return;
  }
  const int n = static_cast<int>(state.range(0));
  const cv::Mat h = relief(n);
  md::widgets::HeightView view;
  for (auto _ : state) view.setHeights(h, kPitch);
}
BENCHMARK(BM_HeightView_SetHeights)->Arg(1024)->Arg(2424)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
