// Focus fusion's targets (docs/benchmarks.md, Focus):
//  * BM_Focus_FusePcb: the 7-frame 2048x1536 PCB stack of ../shared/data/focus-stack-pcb (skipped when
//    absent); counters: wall time, peak RSS, PSNR against the focus-stack tool's expected.jpg and the
//    no-reference sharpness (mean Tenengrad) of ours and of expected.jpg. When `enfuse` is installed,
//    the same run fuses the stack with it in focus-stacking mode (aligned first by align_image_stack
//    when that is installed) and reports its time and the same quality figures.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <sys/resource.h>

#include "core/focus/focus_measure.hpp"
#include "core/focus/fusion.hpp"

namespace {
namespace fs = std::filesystem;

// $MICRODOME_SHARED, else ../shared next to the source tree (the binary is build/app/cli/microdome),
// else ../shared from the working folder.
fs::path pcbDir() {
  if (const char* e = std::getenv("MICRODOME_SHARED")) return fs::path(e) / "data/focus-stack-pcb";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path p = exe.parent_path() / "../../../../shared/data/focus-stack-pcb";
    if (fs::exists(p, ec)) return p;
  }
  return fs::path("../shared/data/focus-stack-pcb");
}

double peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

double sharpness(const cv::Mat& rgb) {
  cv::Mat g, f;
  cv::cvtColor(rgb, g, cv::COLOR_RGB2GRAY);
  g.convertTo(f, CV_32F);
  md::focus::MeasureOptions o;
  o.stabilise = false;
  o.clip_percentile = 100;
  o.smooth_sigma_px = 0;
  return md::focus::focusMeasure(f, md::focus::Measure::Tenengrad, {}, o);
}

bool have(const char* tool) { return std::system((std::string("command -v ") + tool + " >/dev/null 2>&1").c_str()) == 0; }

void BM_Focus_FusePcb(benchmark::State& state) {
  const fs::path dir = pcbDir();
  if (!fs::exists(dir / "pcb_001.jpg")) {
    state.SkipWithError("no ../shared/data/focus-stack-pcb");
    return;
  }
  std::vector<fs::path> files;
  for (int i = 1; i <= 7; ++i) files.push_back(dir / ("pcb_00" + std::to_string(i) + ".jpg"));
  md::focus::FuseResult r;
  for (auto _ : state) r = md::focus::fuseFiles(files, {});
  state.counters["wall_s"] = r.read_s + r.align_s + r.fuse_s;
  cv::Mat expected;
  md::focus::readSlice(dir / "expected.jpg").convertTo(expected, CV_32F);
  state.counters["peak_rss_mb"] = peakRssMb();
  state.counters["read_s"] = r.read_s;
  state.counters["align_s"] = r.align_s;
  state.counters["fuse_s"] = r.fuse_s;
  if (expected.size() == r.image.size()) state.counters["psnr_vs_expected_db"] = md::focus::psnrDb(expected, r.image);
  state.counters["sharpness"] = sharpness(r.image);
  state.counters["sharpness_expected"] = sharpness(expected);
  if (have("enfuse")) {
    const fs::path tmp = fs::temp_directory_path() / "md-bench-enfuse";
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    std::string inputs;
    const auto t0 = std::chrono::steady_clock::now();
    if (have("align_image_stack")) {
      std::string cmd = "align_image_stack -m -a " + (tmp / "a_").string();
      for (const auto& f : files) cmd += " " + f.string();
      if (std::system((cmd + " >/dev/null 2>&1").c_str()) == 0)
        for (int i = 0; i < 7; ++i) {
          char n[32];
          std::snprintf(n, sizeof n, "a_%04d.tif", i);
          inputs += " " + (tmp / n).string();
        }
    }
    if (inputs.empty())
      for (const auto& f : files) inputs += " " + f.string();
    const std::string cmd = "enfuse --exposure-weight=0 --saturation-weight=0 --contrast-weight=1 --hard-mask -o " +
                            (tmp / "enfuse.tif").string() + inputs + " >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) {
      state.counters["enfuse_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      cv::Mat e;
      md::focus::readSlice(tmp / "enfuse.tif").convertTo(e, CV_32F);
      if (e.depth() == CV_32F && e.size() == expected.size() && e.channels() == 3) {
        double mx = 0;
        cv::minMaxLoc(e.reshape(1), nullptr, &mx);
        if (mx > 256) e *= 255.0 / 65535.0;
        state.counters["enfuse_psnr_vs_expected_db"] = md::focus::psnrDb(expected, e);
        state.counters["enfuse_sharpness"] = sharpness(e);
      }
    }
    fs::remove_all(tmp);
  }
  state.SetLabel("7 x 2048x1536 JPEG");
}
BENCHMARK(BM_Focus_FusePcb)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
