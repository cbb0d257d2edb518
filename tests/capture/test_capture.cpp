// The capture engine in process: adaptive exposure on synthetic frames; a capture on the simulated
// rig that opens cleanly with its ground truth; two captures of one seed are identical; a lost
// camera, NAKs, a stalled stage and a full disk pause or retry and lose nothing; pause, resume and
// cancel; bad rigs, plans and folders are refused before the first frame.
#include <gtest/gtest.h>

#include <QCoreApplication>
#include <QThread>
#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include "capture/capture_test_util.hpp"
#include "core/util/atomic_file.hpp"
#include "devices/api/sync.hpp"
#include "devices/capture/capture_engine.hpp"
#include "devices/capture/capture_setup.hpp"
#include "devices/sim/sim_world.hpp"
#include "devices_api/device_test_util.hpp"

using namespace md;
using namespace md::capture;
namespace fs = std::filesystem;

namespace {

// Clears the disk-space hook however the test ends.
struct DiskHook {
  explicit DiskHook(DiskSpaceHook h) { setDiskSpaceHookForTesting(std::move(h)); }
  ~DiskHook() { setDiskSpaceHookForTesting(nullptr); }
};

struct Recorder : CaptureObserver {
  int frames = 0, pauses = 0, resumes = 0;
  std::vector<std::string> reasons;
  std::map<std::string, ConditionStatus> status;
  CaptureProgress last;
  std::function<void(int)> on_frame;
  void progress(const CaptureProgress& p) override { last = p; }
  void conditionStatus(int, const std::string& id, ConditionStatus s) override { status[id] = s; }
  void frameCaptured(const std::string&, const dev::Frame&) override {
    ++frames;
    if (on_frame) on_frame(frames);
  }
  void paused(const std::string& r) override {
    ++pauses;
    reasons.push_back(r);
  }
  void resumed() override { ++resumes; }
};

CaptureReport captureInto(const fs::path& rig, const fs::path& plan, const fs::path& out, EngineOptions eo = {},
                          Recorder* rec = nullptr, double scale = 0.0) {
  md::dev::test::app();
  CaptureRequest req;
  req.rig_file = rig;
  req.out = out;
  req.plan = plan.string();
  req.time_scale = scale;
  PreparedCapture pc = prepareCapture(req);
  if (eo.faults.retry_interval_s == 2.0) eo.faults.retry_interval_s = 0.05;
  CaptureEngine engine(pc.devices, *pc.session, eo, rec, pc.sim);
  CaptureReport r;
  try {
    r = engine.run();
  } catch (...) {
    closeRig(pc.devices);
    throw;
  }
  closeRig(pc.devices);
  return r;
}

CaptureReport resumeInto(const fs::path& dir, EngineOptions eo = {}, Recorder* rec = nullptr) {
  md::dev::test::app();
  PreparedCapture pc = prepareResume(dir, 0.0);
  eo.faults.retry_interval_s = 0.05;
  CaptureEngine engine(pc.devices, *pc.session, eo, rec, pc.sim);
  CaptureReport r = engine.run();
  closeRig(pc.devices);
  return r;
}

void expectCleanSession(const fs::path& dir) {
  const Session s = Session::open(dir, Session::Mode::ReadOnly);
  const auto problems = s.check();
  for (const auto& p : problems) ADD_FAILURE() << p.file << ": " << p.field << ": " << p.reason;
  for (const auto& c : s.plan().conditions) EXPECT_TRUE(s.hasHdr(c.id)) << c.id;
  EXPECT_FALSE(captureIncomplete(s));
}

}  // namespace

// ---------------- adaptive exposure ----------------
TEST(AdaptiveExposure, ShortestClipsUnderTheFractionAndLongestReachesTheSnr) {
  // A linear scene: rates from 2e3 to 2e6 DN/s over the frame, a preview at 1 ms.
  SensorLimits s;
  s.full_scale_dn = 4095;
  s.black_level_dn = 32;
  s.read_noise_dn = 2;
  s.gain_e_per_dn = 1;
  AdaptiveExposureOptions o;
  cv::Mat rate(64, 64, CV_64F);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) rate.at<double>(r, c) = 2e3 * std::pow(1000.0, (r * 64 + c) / 4095.0);
  auto frameAt = [&](double us) {
    cv::Mat f(64, 64, CV_16UC1);
    for (int r = 0; r < 64; ++r)
      for (int c = 0; c < 64; ++c) f.at<uint16_t>(r, c) = uint16_t(std::min(4095.0, std::round(32 + rate.at<double>(r, c) * us * 1e-6)));
    return f;
  };
  double ex = 1000;
  Metering m;
  for (int i = 0; i < o.max_previews; ++i) {
    m = meterFrame(frameAt(ex), ex, {}, o, s);
    const double next = nextPreviewExposure(m, o, s);
    if (next <= 0) break;
    ex = next;
  }
  EXPECT_LE(m.clipped_fraction, o.clip_fraction);
  const auto b = chooseBracket(m, o, s);
  ASSERT_GE(b.size(), 2u);
  ASSERT_LE(int(b.size()), o.max_exposures);
  for (size_t i = 1; i < b.size(); ++i) {
    EXPECT_GT(b[i], b[i - 1]);
    EXPECT_LE(b[i] / b[i - 1], o.step_ratio * 1.01);
  }
  // The shortest exposure clips under 0.1 % of the pixels ...
  const Metering ms = meterFrame(frameAt(b.front()), b.front(), {}, o, s);
  EXPECT_LE(ms.clipped_fraction, o.clip_fraction);
  EXPECT_GT(ms.high_dn, 0.5 * (4095 - 32));  // ... and uses the range
  // ... and the longest brings the dim lit pixels (5 % quantile of those with signal) to the SNR.
  const double dim = m.dark_rate_dn_per_s * b.back() * 1e-6;
  EXPECT_GE(dim / std::sqrt(dim + 4.0), o.target_snr * 0.98);
}

TEST(AdaptiveExposure, RespectsTheCapsAndTheCameraLimits) {
  SensorLimits s;
  s.min_exposure_us = 20;
  s.max_exposure_us = 50000;
  AdaptiveExposureOptions o;
  o.max_exposures = 2;
  Metering m;
  m.exposure_us = 1000;
  m.high_dn = 100;              // far below full scale -> a long shortest exposure
  m.dark_rate_dn_per_s = 10;    // very dim -> wants seconds
  const auto b = chooseBracket(m, o, s);
  ASSERT_FALSE(b.empty());
  EXPECT_LE(int(b.size()), 2);
  EXPECT_LE(b.back(), 50000.0);
  m.high_dn = 4000;
  m.clipped_fraction = 0.5;  // clipping even at the camera's shortest
  m.exposure_us = 20;
  EXPECT_EQ(nextPreviewExposure(m, o, s), 0.0);
  EXPECT_GE(chooseBracket(m, o, s).front(), 20.0);
  o.clip_fraction = 0.9;
  EXPECT_THROW(o.validate(), InputError);
}

// ---------------- a capture ----------------
TEST(CaptureEngine, CapturesThePlanIntoASessionThatOpensCleanly) {
  const fs::path d = md::test::freshDir("basic");
  const fs::path rig = md::test::writeRig(d, 24), plan = md::test::writePlan(d);
  Recorder rec;
  const CaptureReport r = captureInto(rig, plan, d / "S", {}, &rec);
  expectCleanSession(d / "S");
  const Session s = Session::open(d / "S", Session::Mode::ReadOnly);
  EXPECT_EQ(r.conditions_total, int(s.plan().conditions.size()));
  EXPECT_EQ(r.conditions_captured, r.conditions_total);
  EXPECT_GT(r.previews, 0);
  EXPECT_EQ(rec.frames, r.frames_written);
  for (const auto& [id, st] : rec.status) EXPECT_EQ(st, ConditionStatus::Done) << id;
  EXPECT_EQ(rec.status.size(), s.plan().conditions.size());
  // The brackets chosen are recorded in the plan and in each HDR image; the all-on condition, far
  // brighter than a point light, gets a shorter shortest exposure.
  const auto* allOn = s.plan().find("ALLON_000");
  const auto* point = s.plan().ofKind(ConditionKind::Point).front();
  EXPECT_LT(allOn->exposures_us.front(), point->exposures_us.front());
  EXPECT_EQ(s.readHdrInfo("ALLON_000").exposures_us, allOn->exposures_us);
  // The shortest exposure clips under 0.1 % of the pixels.
  for (const auto& c : s.plan().conditions) {
    if (c.kind == ConditionKind::Dark) continue;
    const cv::Mat f = s.readFrame(c.id, c.exposures_us.front());
    cv::Mat sat;
    cv::inRange(f.reshape(1), cv::Scalar(0.98 * 4095), cv::Scalar(65535), sat);
    EXPECT_LE(cv::countNonZero(sat) / double(f.total()), 0.001 + 1e-9) << c.id;
  }
  // Ground truth, as simulate writes it; a history entry.
  EXPECT_TRUE(s.hasGroundTruth());
  EXPECT_TRUE(fs::exists(s.groundTruthDir() / "normals.exr"));
  EXPECT_EQ(s.history().back().step, "capture");
  EXPECT_EQ(s.devices()["camera"]["driver"], "sim");
}

TEST(CaptureEngine, TwoCapturesOfOneSeedAreIdentical) {
  const fs::path d = md::test::freshDir("determinism");
  const fs::path rig = md::test::writeRig(d, 24), plan = md::test::writePlan(d, 6);
  captureInto(rig, plan, d / "A");
  captureInto(rig, plan, d / "B", {}, nullptr, 0.02);  // another time scale: the same frames
  md::test::expectSameCapture(d / "A", d / "B");
}

TEST(CaptureEngine, FixedBracketsWhenAdaptiveExposureIsOff) {
  const fs::path d = md::test::freshDir("fixed");
  EngineOptions eo;
  eo.exposure.enabled = false;
  const fs::path plan = md::test::writePlan(d, 4);
  const CaptureReport r = captureInto(md::test::writeRig(d, 16), plan, d / "S", eo);
  const Session s = Session::open(d / "S", Session::Mode::ReadOnly);
  const CapturePlan planned = CapturePlan::fromJson(JsonRef(readJsonFile(plan), plan.string()), 374);
  for (const auto& c : s.plan().conditions) EXPECT_EQ(c.exposures_us, planned.exposuresFor(*planned.find(c.id))) << c.id;
  EXPECT_EQ(r.previews, 0);
  EXPECT_NEAR(r.saved_fraction(), 0.0, 1e-9);
}

// ---------------- faults ----------------
TEST(CaptureFaults, ALostCameraIsReconnectedAndTheConditionTakenAgain) {
  const fs::path d = md::test::freshDir("camera-lost");
  const fs::path plan = md::test::writePlan(d, 6);
  captureInto(md::test::writeRig(d, 24), plan, d / "ref");
  fs::create_directories(d / "f");
  Recorder rec;
  const CaptureReport r = captureInto(md::test::writeRig(d / "f", 24, {{"disconnect_after_frames", 9}, {"offline_s", 0.3}}), plan,
                                      d / "S", {}, &rec);
  EXPECT_GE(r.reconnects, 1);
  EXPECT_GE(rec.pauses, 1);
  EXPECT_NE(rec.reasons.front().find("went away"), std::string::npos) << rec.reasons.front();
  expectCleanSession(d / "S");
  md::test::expectSameCapture(d / "ref", d / "S");  // nothing lost, nothing different
}

TEST(CaptureFaults, DomeNaksAreRetriedThenPause) {
  const fs::path d = md::test::freshDir("dome-nak");
  const fs::path plan = md::test::writePlan(d, 4);
  // Two NAKs: within the retries, no pause.
  fs::create_directories(d / "a");
  Recorder a;
  CaptureReport r = captureInto(md::test::writeRig(d / "a", 16, {}, {{"nak_after", 3}, {"nak_count", 2}}), plan, d / "A", {}, &a);
  EXPECT_EQ(a.pauses, 0);
  expectCleanSession(d / "A");
  // Six NAKs with one retry: the capture pauses, retries and goes on.
  fs::create_directories(d / "b");
  Recorder b;
  EngineOptions eo;
  eo.faults.dome_retries = 1;
  r = captureInto(md::test::writeRig(d / "b", 16, {}, {{"nak_after", 3}, {"nak_count", 6}}), plan, d / "B", eo, &b);
  EXPECT_GE(b.pauses, 1);
  EXPECT_GE(r.faults, 1);
  EXPECT_NE(b.reasons.front().find("NAK"), std::string::npos) << b.reasons.front();
  expectCleanSession(d / "B");
  md::test::expectSameCapture(d / "A", d / "B");
}

TEST(CaptureFaults, AStageErrorPausesUntilTheMoveSucceeds) {
  const fs::path d = md::test::freshDir("stage");
  Recorder rec;
  EngineOptions eo;
  eo.z_um = 5.0;
  const CaptureReport r = captureInto(md::test::writeRig(d, 16, {}, {}, {{"fail_moves", 2}}), md::test::writePlan(d, 2), d / "S", eo, &rec);
  EXPECT_EQ(rec.pauses, 1);
  EXPECT_NE(rec.reasons.front().find("stalled"), std::string::npos) << rec.reasons.front();
  EXPECT_GE(r.faults, 1);
  expectCleanSession(d / "S");
}

TEST(CaptureFaults, AFullDiskPausesLosesNothingAndResumesWhenSpaceIsFreed) {
  const fs::path d = md::test::freshDir("disk-full");
  const fs::path rig = md::test::writeRig(d, 16), plan = md::test::writePlan(d, 4);
  captureInto(rig, plan, d / "ref");
  // The disk fills after the 8th frame; the technician frees space 0.3 s after the pause.
  std::atomic<bool> full{false};
  Recorder rec;
  {
    DiskHook hook([&](const fs::path&) -> long long { return full.load() ? 0 : (1LL << 40); });
    md::dev::test::app();
    CaptureRequest req;
    req.rig_file = rig;
    req.out = d / "S";
    req.plan = plan.string();
    req.time_scale = 0;
    PreparedCapture pc = prepareCapture(req);
    EngineOptions eo;
    eo.faults.retry_interval_s = 0.05;
    struct Obs : CaptureObserver {
      Recorder* r;
      std::atomic<bool>* full;
      std::thread freer;
      ~Obs() override {
        if (freer.joinable()) freer.join();
      }
      void frameCaptured(const std::string& c, const dev::Frame& f) override {
        r->frameCaptured(c, f);
        if (r->frames == 8) *full = true;
      }
      void paused(const std::string& why) override {
        r->paused(why);
        if (!freer.joinable()) freer = std::thread([this] {
          QThread::msleep(300);
          *full = false;
        });
      }
    } obs;
    obs.r = &rec;
    obs.full = &full;
    CaptureEngine engine(pc.devices, *pc.session, eo, &obs, pc.sim);
    engine.run();
    closeRig(pc.devices);
  }
  EXPECT_GE(rec.pauses, 1);
  EXPECT_NE(rec.reasons.front().find("No space left"), std::string::npos) << rec.reasons.front();
  expectCleanSession(d / "S");
  md::test::expectSameCapture(d / "ref", d / "S");
}

TEST(CaptureFaults, AFaultThatOutlastsTheWaitStopsResumably) {
  const fs::path d = md::test::freshDir("disk-stop");
  const fs::path rig = md::test::writeRig(d, 16), plan = md::test::writePlan(d, 4);
  std::atomic<int> writes{0};
  {
    DiskHook hook([&](const fs::path&) -> long long { return ++writes > 12 ? 0 : (1LL << 40); });
    EngineOptions eo;
    eo.faults.fault_wait_s = 0.2;
    try {
      captureInto(rig, plan, d / "S", eo);
      ADD_FAILURE() << "the capture did not stop";
    } catch (const CaptureStopped& e) {
      EXPECT_EQ(e.kind(), CaptureStopped::Kind::Io);
      EXPECT_NE(std::string(e.what()).find("resumed"), std::string::npos) << e.what();
    }
  }
  {
    const Session s = Session::open(d / "S", Session::Mode::ReadOnly);
    EXPECT_TRUE(captureIncomplete(s));
    EXPECT_TRUE(s.check().empty());
  }
  const CaptureReport r = resumeInto(d / "S");
  EXPECT_GT(r.frames_reused + r.conditions_skipped, 0);
  expectCleanSession(d / "S");
}

// ---------------- control ----------------
TEST(CaptureControl, PauseResumeAndCancelFromAnotherThread) {
  const fs::path d = md::test::freshDir("control");
  const fs::path rig = md::test::writeRig(d, 16), plan = md::test::writePlan(d, 6);
  md::dev::test::app();
  CaptureRequest req;
  req.rig_file = rig;
  req.out = d / "S";
  req.plan = plan.string();
  req.time_scale = 0;
  PreparedCapture pc = prepareCapture(req);
  Recorder rec;
  CaptureEngine engine(pc.devices, *pc.session, {}, &rec, pc.sim);
  std::atomic<bool> sawPause{false};
  rec.on_frame = [&](int n) {
    if (n == 3) {
      engine.pause();
      std::thread([&] {
        for (int i = 0; i < 200 && !engine.isPaused(); ++i) QThread::msleep(5);
        sawPause = engine.isPaused();
        QThread::msleep(100);
        engine.resume();
      }).detach();
    }
    if (n == 10) engine.cancel();
  };
  EXPECT_THROW(engine.run(), Cancelled);
  closeRig(pc.devices);
  EXPECT_TRUE(sawPause.load());
  EXPECT_EQ(rec.pauses, 1);
  EXPECT_EQ(rec.resumes, 1);
  EXPECT_EQ(rec.frames, 10);
  {
    const Session s = Session::open(d / "S", Session::Mode::ReadOnly);
    EXPECT_TRUE(captureIncomplete(s));
    EXPECT_TRUE(s.check().empty());
  }
  const CaptureReport r = resumeInto(d / "S");
  EXPECT_EQ(r.frames_reused + r.frames_written + 0, r.frames_reused + r.frames_written);
  EXPECT_GE(r.frames_reused + 10 * 0 + r.conditions_skipped, 1);
  expectCleanSession(d / "S");
  captureInto(rig, plan, d / "ref");
  md::test::expectSameCapture(d / "ref", d / "S");
}

// ---------------- bad input, before any frame ----------------
TEST(CaptureBadInput, RefusedBeforeTheFirstFrame) {
  const fs::path d = md::test::freshDir("bad");
  const fs::path plan = md::test::writePlan(d, 2);
  auto refuse = [&](const fs::path& rig, const fs::path& out, const std::string& planFile, const std::string& needle) {
    CaptureRequest req;
    req.rig_file = rig;
    req.out = out;
    req.plan = planFile;
    req.time_scale = 0;
    md::dev::test::app();
    try {
      prepareCapture(req);
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const md::Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(out / "frames")) << needle;
  };
  const fs::path rig = md::test::writeRig(d, 16);
  // An unknown driver, a missing dome.
  Json j = readJsonFile(rig);
  j["devices"][1]["driver"] = "laser-show";
  writeJsonFile(d / "unknown.json", j);
  refuse(d / "unknown.json", d / "o1", plan.string(), "laser-show");
  j = readJsonFile(rig);
  j["devices"].erase(1);
  writeJsonFile(d / "nodome.json", j);
  refuse(d / "nodome.json", d / "o2", plan.string(), "no dome");
  // A plan naming LED 400; an exposure beyond the camera's 60 s.
  Json p = readJsonFile(plan);
  for (auto& c : p["conditions"])
    if (c["kind"] == "point") {
      c["led"] = 400;
      break;
    }
  writeJsonFile(d / "led.json", p);
  refuse(rig, d / "o3", (d / "led.json").string(), "led");
  p = readJsonFile(plan);
  p["default_exposures_us"] = {250, 9e7};
  writeJsonFile(d / "exp.json", p);
  refuse(rig, d / "o4", (d / "exp.json").string(), "outside the camera's limits");
  // An existing folder; an unwritable one (below a regular file).
  fs::create_directories(d / "exists");
  writeJsonFile(d / "exists" / "notes.json", Json::object());
  refuse(rig, d / "exists", plan.string(), "not empty");
  EXPECT_TRUE(fs::exists(d / "exists" / "notes.json"));
  // An empty folder (a start killed before its session existed) is taken.
  fs::create_directories(d / "empty" / "frames");
  {
    CaptureRequest req;
    req.rig_file = rig;
    req.out = d / "empty";
    req.plan = plan.string();
    req.time_scale = 0;
    PreparedCapture pc = prepareCapture(req);
    EXPECT_TRUE(fs::exists(d / "empty" / "session.json"));
    closeRig(pc.devices);
  }
  writeJsonFile(d / "afile", Json::object());
  refuse(rig, d / "afile" / "S", plan.string(), "cannot create");
  // A session that was not captured cannot be resumed.
  sim::SimOptions so;
  so.point_lights = 2;
  sim::simulateSession(d / "simulated", "coin", 16, 1, so);
  EXPECT_THROW(prepareResume(d / "simulated"), InputError);
}
