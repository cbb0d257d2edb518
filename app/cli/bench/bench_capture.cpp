// The capture engine's targets (docs/benchmarks.md, Capture):
//  * BM_Capture_StandardPlan/<px>/<time scale x100>: the standard plan (447 conditions) on the
//    simulated rig; counters: the plan's device time on the capture clock (clock_h), wall time,
//    the engine's overhead beyond exposure, readout and dome latches (at time scale 1), adaptive
//    exposure's time against the fixed brackets.
//  * BM_Capture_HdrMerge/<px>: one condition's merge (3 exposures, RGB) against the time the
//    camera takes to capture a condition (capture_s counter: exposures + readouts + dome latch).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/core.hpp>

#include "core/hdr/hdr_merge.hpp"
#include "core/util/json_util.hpp"
#include "devices/capture/capture_engine.hpp"
#include "devices/capture/capture_setup.hpp"
#include "qt_app.hpp"

namespace {
namespace fs = std::filesystem;

void BM_Capture_StandardPlan(benchmark::State& state) {
  const int size = int(state.range(0));
  const double scale = double(state.range(1)) / 100.0;
  md::cli::ensureApp();
  const fs::path dir = fs::temp_directory_path() / "md-bench-capture";
  fs::remove_all(dir);
  fs::create_directories(dir);
  md::Json rig = md::readJsonFile(md::dev::defaultRigPath());
  for (auto& d : rig["devices"])
    if (d["kind"] == "camera") d["settings"]["scene"]["size"] = size;
  md::writeJsonFile(dir / "rig.json", rig);
  md::capture::CaptureReport r;
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove_all(dir / "S");
    md::capture::CaptureRequest req;
    req.rig_file = dir / "rig.json";
    req.out = dir / "S";
    req.time_scale = scale;
    md::capture::PreparedCapture pc = md::capture::prepareCapture(req);
    state.ResumeTiming();
    md::capture::CaptureEngine engine(pc.devices, *pc.session, {}, nullptr, pc.sim);
    r = engine.run();
    state.PauseTiming();
    md::capture::closeRig(pc.devices);
    state.ResumeTiming();
  }
  state.counters["conditions"] = r.conditions_total;
  state.counters["frames"] = r.frames_written;
  state.counters["previews"] = r.previews;
  state.counters["clock_h"] = r.clock_s / 3600.0;
  state.counters["wall_s"] = r.wall_s;
  state.counters["device_s"] = r.device_s;
  state.counters["overhead"] = r.overhead_fraction();
  state.counters["fixed_bracket_s"] = r.fixed_bracket_s;
  state.counters["adaptive_s"] = r.adaptive_s;
  state.counters["merge_max_s"] = r.merge_max_s;
  state.counters["capture_max_s"] = r.capture_max_s;
  state.counters["waited_for_merge_s"] = r.waited_for_merge_s;
  state.SetLabel(std::to_string(size) + "^2 px, time scale " + std::to_string(scale));
  fs::remove_all(dir);
}
BENCHMARK(BM_Capture_StandardPlan)->Args({64, 0})->Args({128, 100})->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void BM_Capture_HdrMerge(benchmark::State& state) {
  const int n = int(state.range(0));
  const std::vector<double> ex{250, 2000, 16000};
  std::vector<cv::Mat> frames;
  cv::Mat rate(n, n, CV_32FC3);
  cv::randu(rate, 1e4, 2e6);
  for (double e : ex) {
    cv::Mat f;
    cv::Mat(rate * (e * 1e-6) + 32.0).convertTo(f, CV_16UC3);
    cv::min(f, 4095, f);
    frames.push_back(f);
  }
  md::hdr::MergeOptions o;
  o.sensor.black_level_dn = 32;
  for (auto _ : state) {
    auto r = md::hdr::mergeBracket(frames, ex, o);
    benchmark::DoNotOptimize(r.image.data);
  }
  // What the simulated camera and dome take for one condition of this bracket: exposures, an 8 ms
  // readout per frame, the 66 ms pattern latch.
  state.counters["capture_s"] = (250 + 2000 + 16000) * 1e-6 + 3 * 0.008 + 0.066;
  state.SetLabel(std::to_string(n) + "^2 px RGB, 3 exposures");
}
BENCHMARK(BM_Capture_HdrMerge)->Arg(1024)->Arg(2424)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
