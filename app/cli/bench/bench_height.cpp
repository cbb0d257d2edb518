// Height-integration benchmarks at the paper's full field (2424 x 2424 px, 1.5 mm at 620 nm/px).
//   microdome bench --benchmark_filter=Height --benchmark_repetitions=5
// Times are wall clock (UseRealTime); the CPU column is the whole process's CPU time
// (MeasureProcessCPUTime: both solvers run on all cores, the main thread's alone would undercount).
#include <benchmark/benchmark.h>

#include <cmath>

#include "core/height/height.hpp"
#include "core/height/poisson_solver.hpp"

namespace {
constexpr double kPi = 3.14159265358979323846;

// A coin-like test surface: smooth relief, plus a raised disc whose rim is a discontinuity
// (the normals there are those of the plateau, not of the wall).
cv::Mat testNormals(int n) {
  cv::Mat nm(n, n, CV_32FC3);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double x = (c - n / 2.0) / n, y = (n / 2.0 - r) / n;
      double hx = 2 * kPi * 0.3 * std::cos(2 * kPi * 3 * x) * std::cos(2 * kPi * 2 * y);
      double hy = -2 * kPi * 0.2 * std::sin(2 * kPi * 3 * x) * std::sin(2 * kPi * 2 * y);
      if (x * x + y * y < 0.09) hy += 0.4;  // tilted plateau inside the disc
      const double len = std::sqrt(hx * hx + hy * hy + 1);
      nm.at<cv::Vec3f>(r, c) = cv::Vec3f(float(-hx / len), float(-hy / len), float(1 / len));
    }
  return nm;
}

void BM_HeightPoissonDct(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const cv::Mat nm = testNormals(n);
  cv::Mat p, q;
  md::height::gradientsFromNormals(nm, 50, p, q);
  for (auto _ : st) {
    cv::Mat z = md::height::poissonDct(p, q);
    benchmark::DoNotOptimize(z.data);
  }
  st.counters["pixels"] = double(n) * n;
}
BENCHMARK(BM_HeightPoissonDct)->Arg(512)->Arg(2424)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// The solve alone (forward DCT of the rows, the tridiagonal sweeps, inverse DCT) on a prepared
// divergence image, as scripts/bench-peers times SciPy's DCT-II Poisson solve of the same size:
// arg 1 = 1 transforms with FFTW (where built in), 0 with OpenCV's cv::dct.
void BM_HeightPoissonSolve(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const bool fftw = st.range(1) != 0;
  if (fftw && !md::height::detail::dctUsesFftw()) {
    st.SkipWithError("built without FFTW");
    return;
  }
  const cv::Mat nm = testNormals(n);
  cv::Mat p, q;
  md::height::gradientsFromNormals(nm, 50, p, q);
  cv::Mat f(n, n, CV_32F);
  cv::randu(f, -1, 1);
  f -= cv::mean(f)[0];
  md::height::detail::NeumannPoissonSolver solver(n, n, !fftw);
  cv::Mat buf(n, n, CV_32F);
  for (auto _ : st) {
    st.PauseTiming();
    f.copyTo(buf);
    st.ResumeTiming();
    solver.solveInPlace(buf);
    benchmark::DoNotOptimize(buf.data);
  }
  st.SetLabel(fftw ? "fftw" : "opencv");
}
BENCHMARK(BM_HeightPoissonSolve)->Args({2424, 1})->Args({2424, 0})->Args({512, 1})->Args({512, 0})
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_HeightIntegrateBni(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const cv::Mat nm = testNormals(n);
  md::height::IntegrateOptions o;
  o.method = md::height::Method::Bni;
  md::height::IntegrateReport rep;
  for (auto _ : st) {
    cv::Mat z = md::height::integrateNormals(nm, o, &rep);
    benchmark::DoNotOptimize(z.data);
  }
  st.counters["pixels"] = double(n) * n;
  st.counters["rounds"] = rep.iterations;
  st.counters["cg_iterations"] = rep.cg_iterations;
}
BENCHMARK(BM_HeightIntegrateBni)->Arg(512)->Arg(2424)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()->Iterations(1);
}  // namespace
