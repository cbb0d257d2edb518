// The capture engine's targets (docs/benchmarks.md, Capture):
//  * BM_Capture_StandardPlan/<px>/<time scale x100>: the standard plan (447 conditions) on the
//    simulated rig; counters: the plan's device time on the capture clock (clock_h), wall time,
//    the engine's overhead beyond exposure, readout and dome latches (at time scale 1), adaptive
//    exposure's time against the fixed brackets.
//  * BM_Capture_HdrMerge/<px>: one condition's merge (3 exposures, RGB) against the time the
//    camera takes to capture a condition (capture_s counter: exposures + readouts + dome latch).
//  * BM_Capture_Soak3000: 3000 frames; RSS and open files after 300 frames and at the end.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>

#include "core/capture/standard_plan.hpp"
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
  o.check_exposures = state.range(1) != 0;
  md::hdr::MergeResult r;  // reused, as the capture engine's worker does
  for (auto _ : state) {
    md::hdr::mergeBracketInto(frames, ex, o, {}, r);
    benchmark::DoNotOptimize(r.image.data);
  }
  // What the simulated camera and dome take for one condition of this bracket: exposures, an 8 ms
  // readout per frame, the 66 ms pattern latch.
  state.counters["capture_s"] = (250 + 2000 + 16000) * 1e-6 + 3 * 0.008 + 0.066;
  state.SetLabel(std::to_string(n) + "^2 px RGB, 3 exposures" + (o.check_exposures ? "" : ", no exposure check"));
}
BENCHMARK(BM_Capture_HdrMerge)->Args({1024, 1})->Args({2424, 1})->Args({2424, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

namespace {

long rssKb() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  long pages = 0, resident = 0;
  if (f) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

long openFiles() {
  long n = 0;
  std::error_code ec;
  for (auto it = fs::directory_iterator("/proc/self/fd", ec); !ec && it != fs::directory_iterator(); ++it) ++n;
  return n;
}

// A 3000-frame soak: dark + 374 point-light conditions cycling over 37 LEDs (so the simulated
// camera's per-LED render cache is full by frame 300), 8 fixed exposures each, on a 32^2 scene
// without waiting. Counters: RSS and open files after the first 300 frames and at the end.
void BM_Capture_Soak3000(benchmark::State& state) {
  md::cli::ensureApp();
  const fs::path dir = fs::temp_directory_path() / "md-bench-soak";
  fs::remove_all(dir);
  fs::create_directories(dir);
  md::Json rig = md::readJsonFile(md::dev::defaultRigPath());
  for (auto& d : rig["devices"])
    if (d["kind"] == "camera") d["settings"]["scene"]["size"] = 32;
  md::writeJsonFile(dir / "rig.json", rig);
  md::CapturePlan plan;
  plan.default_exposures_us = {100, 200, 400, 800, 1600, 3200, 6400, 12800};
  plan.conditions.push_back({md::kDarkConditionId, md::ConditionKind::Dark});
  for (int k = 0; k < 374; ++k) {
    md::LightCondition c;
    c.id = "P" + std::to_string(1000 + k);
    c.kind = md::ConditionKind::Point;
    c.led = (k * 10) % 370;
    plan.conditions.push_back(c);
  }
  md::writeJsonFile(dir / "plan.json", plan.toJson());
  struct Obs : md::capture::CaptureObserver {
    int frames = 0;
    long rss0 = 0, fd0 = 0;
    void frameCaptured(const std::string&, const md::dev::Frame&) override {
      if (++frames == 300) {
        rss0 = rssKb();
        fd0 = openFiles();
      }
    }
  } obs;
  md::capture::CaptureReport r;
  for (auto _ : state) {
    md::capture::CaptureRequest req;
    req.rig_file = dir / "rig.json";
    req.out = dir / "S";
    req.plan = (dir / "plan.json").string();
    req.time_scale = 0;
    md::capture::PreparedCapture pc = md::capture::prepareCapture(req);
    md::capture::EngineOptions eo;
    eo.exposure.enabled = false;
    md::capture::CaptureEngine engine(pc.devices, *pc.session, eo, &obs, pc.sim);
    r = engine.run();
    md::capture::closeRig(pc.devices);
  }
  const long rss1 = rssKb(), fd1 = openFiles();
  state.counters["frames"] = r.frames_written;
  state.counters["rss_300_mb"] = obs.rss0 / 1024.0;
  state.counters["rss_end_mb"] = rss1 / 1024.0;
  state.counters["rss_growth"] = obs.rss0 > 0 ? double(rss1 - obs.rss0) / double(obs.rss0) : 0.0;
  state.counters["fds_300"] = double(obs.fd0);
  state.counters["fds_end"] = double(fd1);
  state.SetLabel("3000 frames, 32^2 px, time scale 0");
  fs::remove_all(dir);
}
BENCHMARK(BM_Capture_Soak3000)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
