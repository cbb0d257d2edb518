#include "devices/capture/capture_engine.hpp"

#include <QCoreApplication>
#include <QThread>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <thread>

#include "core/capture/standard_plan.hpp"
#include "core/focus/focus_planes.hpp"
#include "core/focus/fusion.hpp"
#include "core/focus/stack_file.hpp"
#include "core/hdr/hdr_merge.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/log.hpp"
#include "devices/api/sync.hpp"
#include "devices/capture/capture_options.hpp"
#include "devices/sim/sim_dome.hpp"
#include "devices/sim/sim_world.hpp"

namespace md::capture {

namespace fs = std::filesystem;

const char* conditionStatusName(ConditionStatus s) {
  switch (s) {
    case ConditionStatus::Pending: return "pending";
    case ConditionStatus::Metering: return "metering";
    case ConditionStatus::Capturing: return "capturing";
    case ConditionStatus::Merging: return "merging";
    case ConditionStatus::Done: return "done";
    case ConditionStatus::Failed: return "failed";
  }
  return "?";
}

void FaultPolicy::validate() const {
  if (!(reconnect_timeout_s >= 0)) throw InputError("capture", "reconnect_timeout_s", "must be >= 0");
  if (dome_retries < 0 || dome_retries > 100) throw InputError("capture", "dome_retries", "must be 0..100");
  if (!(retry_interval_s > 0)) throw InputError("capture", "retry_interval_s", "must be positive");
  if (std::isnan(fault_wait_s)) throw InputError("capture", "fault_wait_s", "must be a number");
}

void FocusPlaneOptions::validate() const {
  if (max_planes < 0 || max_planes > 64) throw InputError("capture", "focus-planes", "must be 0 .. 64");
  if (!(range_um > 0 && range_um <= 1e5)) throw InputError("capture", "focus-range-um", "must be in (0, 100000] um");
  if (!(depth_of_field_um >= 0 && depth_of_field_um <= 1e5)) throw InputError("capture", "depth-of-field-um", "must be >= 0 (0 = automatic)");
}

void EngineOptions::validate() const {
  exposure.validate();
  faults.validate();
  focus.validate();
  if (roi.width < 0 || roi.height < 0 || roi.x < 0 || roi.y < 0) throw InputError("capture", "roi", "must be X,Y,W,H with non-negative values");
  if (!(dome_settle_ms >= 0 && dome_settle_ms < 60000)) throw InputError("capture", "dome_settle_ms", "must be 0..60000");
  if (merge_queue < 1) throw InputError("capture", "merge_queue", "must be at least 1");
  if (z_um && !std::isfinite(*z_um)) throw InputError("capture", "z_um", "must be finite");
}

Json CaptureReport::toJson() const {
  return {{"conditions_total", conditions_total}, {"conditions_captured", conditions_captured},
          {"conditions_skipped", conditions_skipped}, {"frames_written", frames_written},
          {"frames_reused", frames_reused}, {"previews", previews}, {"wall_s", wall_s}, {"device_s", device_s},
          {"exposure_readout_s", exposure_readout_s}, {"overhead_fraction", overhead_fraction()},
          {"fixed_bracket_s", fixed_bracket_s}, {"adaptive_s", adaptive_s}, {"saved_fraction", saved_fraction()},
          {"merge_s", merge_s}, {"merge_max_s", merge_max_s}, {"capture_max_s", capture_max_s},
          {"waited_for_merge_s", waited_for_merge_s}, {"clock_s", clock_s}, {"faults", faults}, {"reconnects", reconnects}, {"pauses", pauses},
          {"focus_planes_um", focus_planes_um}, {"focus_stack_frames", focus_stack_frames}, {"focus_stack_s", focus_stack_s},
          {"focus_stack_clock_s", focus_stack_clock_s}, {"stage_moves", stage_moves}, {"stage_s", stage_s},
          {"extra_plane_frames", extra_plane_frames}};
}

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// A fault that the condition loop answers by taking the condition again from its first frame.
struct RetakeCondition {};

bool isLostCamera(const dev::DeviceError& e) {
  return e.kind == dev::DeviceError::Kind::Disconnected || e.kind == dev::DeviceError::Kind::Timeout;
}

// The frame as the session stores it: 16-bit containers at the camera's bit depth, Bayer demosaiced
// to RGB, mono kept mono.
cv::Mat toRaw16(const dev::Frame& f) {
  cv::Mat m = f.data;
  if (dev::pixelFormatIsBayer(f.format)) m = dev::demosaicBayer(m, f.format);
  if (m.depth() != CV_16U) {
    cv::Mat w;
    m.convertTo(w, CV_16U);
    m = w;
  }
  return m;
}

int conditionsWithHdr(const Session& s) {
  const auto done = s.journal().hdrDone();
  int n = 0;
  for (const auto& c : s.plan().conditions)
    if (done.count(c.id) && s.hasHdr(c.id)) ++n;
  return n;
}
}  // namespace

int CaptureEngine::completedConditions(const Session& s) { return conditionsWithHdr(s); }

// ---------------------------------------------------------------------------------------------
struct CaptureEngine::Impl {
  CaptureEngine& self;
  dev::RigDevices& dev;
  Session& S;
  EngineOptions o;
  CaptureObserver* obs;
  dev::SimWorld* sim;
  CaptureReport rep;
  Clock::time_point t_run;
  std::mutex session_m;  // the session (journal, files) is written by the engine and the merge worker
  hdr::MergeOptions merge_opt;
  SensorLimits sensor;
  double readout_s = 0;
  double dome_latency_s = 0;  // nominal, for the schedule
  double start_epoch_s = 0;   // real rigs: the capture clock is wall time since the first start

  // Per condition: the bracket chosen and its place on the capture clock (from the journal on resume).
  struct Record {
    std::vector<double> exposures;
    double time_s = 0, duration_s = 0;
    int previews = 0;
  };
  std::map<std::string, Record> records;
  std::set<std::string> frames_on_record;  // frames the journal recorded when this run started
  std::vector<ConditionStatus> status;
  int frames_this_run = 0;
  double frame_wall_s = 0;  // wall seconds spent per frame (capture loop incl. dome and previews)

  // ---- the merge worker ----
  struct Job {
    int index = 0;
    const LightCondition* c = nullptr;
    std::vector<double> exposures;
    std::vector<cv::Mat> frames;
    std::vector<std::pair<size_t, FrameInfo>> to_write;  // frames (by index) still to write and journal
    double time_s = 0;
    // Tall samples: the plane (index into the focus planes) of each frame's group, in the order taken;
    // empty for a condition taken at one plane.
    std::vector<int> planes;
  };
  std::thread worker;
  std::mutex qm;
  std::condition_variable qcv;
  std::deque<Job> queue;
  bool worker_busy = false, worker_stop = false, worker_retry = false;
  std::string worker_error;  // a failed write (the job stays at the front)
  hdr::MergeResult merged;   // the worker's merge buffers, reused condition after condition
  std::vector<hdr::MergeResult> plane_merged;  // ... per focus plane

  // ---- tall samples (FocusPlaneOptions) ----
  std::vector<double> planes_um;    // ascending; empty: off; one: every condition there
  std::vector<cv::Mat> plane_w;     // per plane, the pixels' weights (sum 1)
  double stage_speed_um_s = 0;      // nominal, for the schedule (0: moves take no time on it)
  bool tall() const { return planes_um.size() > 1; }

  Impl(CaptureEngine& e, dev::RigDevices& d, Session& s, EngineOptions opt, CaptureObserver* ob, dev::SimWorld* w)
      : self(e), dev(d), S(s), o(std::move(opt)), obs(ob), sim(w) {}

  // ---------------- control ----------------
  void pumpEvents(int ms) {
    if (QCoreApplication::instance()) dev::waitUntil([] { return false; }, ms);
    else std::this_thread::sleep_for(std::chrono::milliseconds(ms));
  }
  bool cancelled() const { return self.cancel_requested_.load() || (o.cancel && o.cancel->cancelled()); }

  void checkpoint() {
    if (cancelled()) throw Cancelled();
    if (self.pause_requested_.exchange(false)) {
      self.resume_requested_ = false;
      self.paused_ = true;
      ++rep.pauses;
      log::info("capture", "paused");
      journal("pause", {{"reason", "user"}});
      if (obs) obs->paused("");
      reportProgress(-1, "", "");
      while (!self.resume_requested_.load() && !cancelled()) pumpEvents(20);
      self.paused_ = false;
      self.resume_requested_ = false;
      if (cancelled()) throw Cancelled();
      journal("resume", {});
      log::info("capture", "resumed");
      if (obs) obs->resumed();
    }
  }

  // Pauses for a fault: retries `retry` every retry_interval_s (or at once on resume()) until it
  // succeeds; stops with CaptureStopped after fault_wait_s.
  template <class F>
  void faultPause(std::string reason, CaptureStopped::Kind kind, F&& retry) {
    ++rep.faults;
    ++rep.pauses;
    self.paused_ = true;
    self.resume_requested_ = false;
    log::error("capture", "paused: " + reason);
    journalBestEffort("pause", {{"reason", reason}});
    if (obs) obs->paused(reason);
    reportProgress(-1, "", reason);
    const auto t0 = Clock::now();
    for (;;) {
      const auto tw = Clock::now();
      while (!self.resume_requested_.load() && !cancelled() && since(tw) < o.faults.retry_interval_s) pumpEvents(10);
      self.resume_requested_ = false;
      if (cancelled()) {
        self.paused_ = false;
        throw Cancelled();
      }
      try {
        retry();
        break;
      } catch (const dev::DeviceFailure& e) {
        reason = e.error().message().toStdString();
      } catch (const IoError& e) {
        reason = e.what();
      }
      if (o.faults.fault_wait_s >= 0 && since(t0) >= o.faults.fault_wait_s) {
        self.paused_ = false;
        throw CaptureStopped(kind, reason + " (still failing after " + std::to_string(int(std::round(since(t0)))) +
                                       " s; the capture can be resumed)");
      }
      log::warning("capture", "still paused: " + reason);
    }
    self.paused_ = false;
    journalBestEffort("resume", {{"after", reason}});
    log::info("capture", "fault cleared, resuming");
    if (obs) obs->resumed();
  }

  // Appends to the journal; a failing disk pauses the capture until the line is written.
  void journal(const std::string& event, const Json& fields) {
    auto append = [&] {
      std::lock_guard lk(session_m);
      S.journal().append(event, fields);
    };
    try {
      append();
    } catch (const IoError& e) {
      faultPause(std::string("cannot append to the journal (") + e.what() + "); free some space or fix the folder, then resume",
                 CaptureStopped::Kind::Io, append);
    }
  }
  void journalBestEffort(const std::string& event, const Json& fields) {
    try {
      std::lock_guard lk(session_m);
      S.journal().append(event, fields);
    } catch (const std::exception&) {
      // a full disk cannot take this line either; the pause is still reported
    }
  }

  void setStatus(int i, ConditionStatus st) {
    status[size_t(i)] = st;
    if (obs) obs->conditionStatus(i, S.plan().conditions[size_t(i)].id, st);
  }

  void reportProgress(int index, const std::string& id, const std::string& pause_reason) {
    if (!obs) return;
    CaptureProgress p;
    p.condition_index = index;
    p.condition = id;
    p.conditions_total = int(status.size());
    p.conditions_done = int(std::count(status.begin(), status.end(), ConditionStatus::Done));
    p.frames_done = frames_this_run;
    int left = 0;
    const CapturePlan& plan = S.plan();
    for (size_t i = 0; i < status.size(); ++i)
      if (status[i] != ConditionStatus::Done && status[i] != ConditionStatus::Merging)
        left += int(records.count(plan.conditions[i].id) ? records[plan.conditions[i].id].exposures.size()
                                                          : plan.exposuresFor(plan.conditions[i]).size()) *
                (tall() && plan.conditions[i].kind != ConditionKind::Dark ? int(planes_um.size()) : 1);
    p.frames_left = left;
    p.elapsed_s = since(t_run);
    p.seconds_per_frame = frames_this_run > 0 ? frame_wall_s / frames_this_run : 0.0;
    p.eta_s = frames_this_run >= 3 ? p.seconds_per_frame * left : -1.0;
    p.paused = self.paused_.load();
    p.pause_reason = pause_reason;
    obs->progress(p);
  }

  // ---------------- devices ----------------
  double captureClock() const {
    return sim ? 0.0 : std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() - start_epoch_s;
  }

  void setDome(const LightCondition& c) {
    auto apply = [&] {
      dev::LightDome& d = *dev.dome;
      const auto t = Clock::now();
      switch (c.kind) {
        case ConditionKind::Dark: dev::allOffSync(d); break;
        case ConditionKind::AllOn: dev::setLevelsSync(d, dev::LedLevels(d.ledCount(), dev::kDomeLevelMax)); break;
        case ConditionKind::Point: {
          dev::LedLevels l(d.ledCount(), 0);
          l[c.led] = dev::kDomeLevelMax;
          dev::setLevelsSync(d, l);
          break;
        }
        case ConditionKind::Pattern: {
          dev::LedLevels l(d.ledCount(), 0);
          for (int k = 0; k < d.ledCount() && k < int(c.levels.size()); ++k)
            l[k] = quint16(std::lround(std::clamp(c.levels[size_t(k)], 0.0f, 1.0f) * dev::kDomeLevelMax));
          dev::setLevelsSync(d, l);
          break;
        }
      }
      if (o.dome_settle_ms > 0) pumpEvents(int(std::ceil(o.dome_settle_ms)));
      rep.device_s += since(t);
    };
    for (int attempt = 0;; ++attempt) {
      try {
        apply();
        return;
      } catch (const dev::DeviceFailure& e) {
        if (attempt < o.faults.dome_retries) {
          log::warning("capture", c.id + ": " + e.error().message().toStdString() + "; retrying (" +
                                      std::to_string(attempt + 1) + " of " + std::to_string(o.faults.dome_retries) + ")");
          continue;
        }
        faultPause(c.id + ": the dome failed " + std::to_string(attempt + 1) + " times: " + e.error().message().toStdString(),
                   CaptureStopped::Kind::Device, apply);
        return;
      }
    }
  }

  void applyCameraSettings() {
    dev::Camera& cam = *dev.camera;
    if (auto p = cam.findProperty(dev::Camera::kTriggerMode); p && !p->read_only && p->choices.contains("software"))
      dev::setPropertySync(cam, dev::Camera::kTriggerMode, QString("software"));
  }

  void reconnectCamera() {
    dev::Camera& cam = *dev.camera;
    ++rep.reconnects;
    try {
      dev::closeSync(cam);
    } catch (const dev::DeviceFailure&) {
    }
    dev::openSync(cam, 5000);
    applyCameraSettings();
  }

  // Reopens a lost camera for reconnect_timeout_s, then pauses; throws RetakeCondition once it is back.
  [[noreturn]] void recoverCamera(const std::string& cond, const dev::DeviceError& e) {
    ++rep.faults;
    const std::string why = cond + ": " + e.message().toStdString();
    log::error("capture", why + "; waiting for the camera to come back");
    journalBestEffort("fault", {{"condition", cond}, {"reason", e.message().toStdString()}, {"device", "camera"}});
    if (obs) obs->paused(why + " (reconnecting)");
    const auto t0 = Clock::now();
    std::string last = why;
    for (;;) {
      if (cancelled()) throw Cancelled();
      try {
        reconnectCamera();
        log::info("capture", "the camera is back; taking " + cond + " again");
        if (obs) obs->resumed();
        throw RetakeCondition{};
      } catch (const dev::DeviceFailure& f) {
        last = f.error().message().toStdString();
      }
      if (since(t0) >= o.faults.reconnect_timeout_s) break;
      pumpEvents(int(std::min(500.0, o.faults.retry_interval_s * 1000.0)));
    }
    faultPause(cond + ": the camera did not come back within " + std::to_string(int(o.faults.reconnect_timeout_s)) +
                   " s (" + last + ")",
               CaptureStopped::Kind::Device, [&] { reconnectCamera(); });
    throw RetakeCondition{};
  }

  dev::Frame grab(const std::string& cond, double exposure_us, double clock_s) {
    dev::Camera& cam = *dev.camera;
    const auto t = Clock::now();
    try {
      if (std::abs(cam.exposure_us() - exposure_us) > 1e-6 * exposure_us)
        dev::setPropertySync(cam, dev::Camera::kExposure, exposure_us);
      if (sim) sim->setSceneTime(clock_s);
      const int timeout = int(std::ceil((exposure_us * 1e-3 + readout_s * 1e3) * (sim ? std::max(1.0, sim->timeScale()) : 1.0))) + 3000;
      dev::Frame f = dev::grabSync(cam, timeout);
      if (sim) sim->setSceneTime(std::nullopt);
      rep.device_s += std::min(since(t), (exposure_us * 1e-6 + readout_s) * (sim ? sim->timeScale() : 1.0) + 1e-9);
      return f;
    } catch (const dev::DeviceFailure& e) {
      if (sim) sim->setSceneTime(std::nullopt);
      if (isLostCamera(e.error())) recoverCamera(cond, e.error());
      throw;
    }
  }

  // ---------------- tall samples ----------------
  // Each pixel from its nearest plane alone: on the tall-sample test smoothing the selection masks by
  // a Gaussian of 1 px costs 0.7 dB of the gain against the all-in-focus truth, 2 px 2.1 dB.
  static constexpr double kPlaneBlendPx = 0.0;

  // Moves the stage's Z (a failing stage pauses the capture until the move succeeds).
  void moveZ(double z) {
    dev::Stage& st = *dev.stage;
    if (std::abs(st.position_um(dev::Axis::Z) - z) < 1e-3) return;
    const auto t = Clock::now();
    auto move = [&] { dev::moveAbsoluteSync(st, dev::Axis::Z, z); };
    try {
      move();
    } catch (const dev::DeviceFailure& e) {
      faultPause("the stage failed: " + e.error().message().toStdString(), CaptureStopped::Kind::Device, move);
    }
    ++rep.stage_moves;
    rep.stage_s += since(t);
    rep.device_s += since(t);
  }
  double moveTime(double a, double b) const { return stage_speed_um_s > 0 ? std::abs(a - b) / stage_speed_um_s : 0.0; }

  // The planes of a condition's frames in the order taken: descending, after the previews went up
  // through them in ascending order, so each condition starts at the lowest plane where the last one
  // ended. Empty for a condition taken at one plane (no tall-sample capture, one plane, or a dark
  // condition, which focus does not change).
  std::vector<int> planeOrder(const LightCondition& c) const {
    std::vector<int> v;
    if (!tall() || c.kind == ConditionKind::Dark) return v;
    for (int k = int(planes_um.size()) - 1; k >= 0; --k) v.push_back(k);
    return v;
  }
  // The schedule's time for a condition's frames: the bracket at each plane and the moves between them.
  double framesSpan(const std::vector<double>& ex, const std::vector<int>& order) const {
    double one = 0;
    for (double e : ex) one += e * 1e-6 + readout_s;
    if (order.empty()) return one;
    double span = one * double(order.size());
    for (size_t g = 1; g < order.size(); ++g) span += moveTime(planes_um[size_t(order[g - 1])], planes_um[size_t(order[g])]);
    return span;
  }

  // Tall samples: the all-on focus stack, its depth map and the planes chosen from it (FocusPlaneOptions).
  // A capture whose journal records its planes keeps them, whatever the options of the resume say.
  void prepareFocusPlanes(double& clock) {
    const fs::path dir = S.dir() / "focus";
    std::optional<Json> recorded;
    for (const Json& e : S.journal().entries())
      if (e.value("event", "") == "focus_planes") recorded = e;
    if (!recorded && o.focus.max_planes <= 0) return;
    if (!dev.stage || !dev.stage->hasAxis(dev::Axis::Z))
      throw InputError("capture", "focus-planes", "taking the conditions at several focus planes needs a stage with a Z axis");
    stage_speed_um_s = dev.stage->propertyValue(QStringLiteral("speed_um_s"), 0.0).toDouble();
    if (recorded && fs::exists(dir / "depth_um.exr")) {
      planes_um = (*recorded)["planes_um"].get<std::vector<double>>();
      cv::Mat depth = readExr(dir / "depth_um.exr");
      if (depth.channels() != 1) cv::extractChannel(depth, depth, 0);
      plane_w = focus::planeWeights(depth, planes_um, kPlaneBlendPx);
      clock = recorded->value("clock_end_s", 0.0);
      rep.focus_planes_um = planes_um;
      log::info("capture", "focus planes from the journal: " + Json(planes_um).dump() + " um");
      if (planes_um.size() == 1) moveZ(planes_um[0]);
      return;
    }
    const auto t0 = Clock::now();
    const double clock0 = clock;
    const double dof = o.focus.depth_of_field_um > 0 ? o.focus.depth_of_field_um : sim ? sim->sceneOptions().depth_of_field_um : 50.0;
    const dev::AxisLimits lim = dev.stage->limits(dev::Axis::Z);
    const double z0 = dev.stage->position_um(dev::Axis::Z);
    const double lo = std::max(lim.min_um, z0 - o.focus.range_um), hi = std::min(lim.max_um, z0 + o.focus.range_um);
    const double step = 0.5 * dof;
    const int n = int(std::floor((hi - lo) / step + 1e-9)) + 1;
    if (n < 2) throw InputError("capture", "focus-range-um", "the all-on focus stack's range holds a single plane; give a larger range");
    if (n > 401)
      throw InputError("capture", "focus-range-um", "the all-on focus stack would take " + std::to_string(n) +
                                                        " frames (at most 401); give a smaller range or a larger depth of field");
    std::vector<double> zs;
    for (int k = 0; k < n; ++k) zs.push_back(0.5 * (lo + hi) + step * (k - 0.5 * (n - 1)));
    std::error_code ec;
    fs::remove_all(dir, ec);  // a stack a kill interrupted is taken again
    fs::create_directories(dir / "stack" / "frames", ec);
    if (ec) throw IoError((dir / "stack").string(), {}, "cannot create the folder: " + ec.message());
    log::info("capture", "all-on focus stack: " + std::to_string(n) + " frames from " + std::to_string(zs.front()) + " to " +
                             std::to_string(zs.back()) + " um");

    LightCondition allon;
    allon.id = "focus-stack";
    allon.kind = ConditionKind::AllOn;
    setDome(allon);
    clock += dome_latency_s;
    // One exposure for the stack, metered at the start Z: its brightest pixel at the headroom.
    std::vector<double> planned = S.plan().default_exposures_us;
    if (planned.empty()) planned = {2000.0};
    int previews = 0;
    Json metering = Json::array();
    const double ex = meter(allon, planned, clock, previews, metering, nullptr).front();
    focus::StackFile sf;
    sf.step_um = step;
    sf.depth_of_field_um = dof;
    sf.exposure_us = ex;
    sf.black_level_dn = sensor.black_level_dn;
    sf.white_level_dn = sensor.full_scale_dn;
    sf.extra["lighting"] = "all";
    sf.extra["start_um"] = z0;
    std::vector<cv::Mat> slices;
    double zprev = z0;
    const double stack_t0 = clock;
    for (int k = 0; k < n; ++k) {
      checkpoint();
      moveZ(zs[size_t(k)]);
      clock += moveTime(zprev, zs[size_t(k)]);
      zprev = zs[size_t(k)];
      const dev::Frame f = grab(allon.id, ex, sim ? clock : captureClock());
      clock += ex * 1e-6 + readout_s;
      cv::Mat raw = toRaw16(f);
      char name[48];
      std::snprintf(name, sizeof name, "frames/slice_%03d.png", k);
      writePng16(dir / "stack" / name, raw);
      sf.frames.push_back({name, zs[size_t(k)]});
      slices.push_back(std::move(raw));
      ++rep.focus_stack_frames;
    }
    if (sim) {
      // The simulated rig's truth, as `microdome focus stack` writes it: the noiseless all-in-focus
      // render in the frames' codes, the stage Z at which each pixel is in focus, the height.
      const dev::PhysicsScene& scene = sim->scene();
      fs::create_directories(dir / "stack" / "truth");
      const cv::Mat rad = scene.allInFocusRadiance(sim->levels(), stack_t0);
      cv::Mat codes;
      rad.convertTo(codes, CV_32F, ex * 1e-6 * std::pow(10.0, dev.camera->gain() / 20.0), sensor.black_level_dn);
      cv::min(codes, sensor.full_scale_dn, codes);
      ExrWriteOptions teo;
      teo.half = false;
      writeExr(dir / "stack/truth/all_in_focus.exr", codes, teo);
      writeExr(dir / "stack/truth/focus_z_um.exr", scene.inFocusStageZ(), teo);
      writeExr(dir / "stack/truth/height_um.exr", scene.heightField(), teo);
      sf.truth_all_in_focus = "truth/all_in_focus.exr";
      sf.truth_focus_z = "truth/focus_z_um.exr";
      sf.truth_height = "truth/height_um.exr";
    }
    sf.save(dir / "stack");
    focus::FuseOptions fo;
    fo.align = false;  // the slices are the camera's frames at one drift; the planes are taken unaligned too
    // The depth hardly smoothed (0.5 px): the planes need the relief's extremes and the selection its
    // small features. On the tall-sample test (the 64 px coin) smoothing by 2 px narrows the measured
    // range from -8.5 .. 6.6 um (1 px) to -5.5 .. 4.6 um against the true -9.6 .. 7.3 um, and the HDR
    // images' mean gain against the all-in-focus truth falls from 5.4 dB (0.5 px) to 4.1 (1 px) and 2.3 dB (2 px).
    fo.depth_smooth_px = 0.5;
    fo.cancel = o.cancel;
    const focus::FuseResult fr = focus::fuseImages(std::move(slices), zs, fo);
    ExrWriteOptions eo;
    eo.half = false;
    writeExr(dir / "depth_um.exr", fr.depth_um, eo);
    writeExr(dir / "confidence.exr", fr.confidence, eo);
    focus::writeFused(dir / "all_in_focus.exr", fr);
    focus::PlaneChoiceOptions pco;
    pco.depth_of_field_um = dof;
    pco.max_planes = o.focus.max_planes;
    const focus::PlaneChoice pc = focus::choosePlanes(fr.depth_um, fr.confidence, pco);
    planes_um = pc.planes_um;
    plane_w = focus::planeWeights(fr.depth_um, planes_um, kPlaneBlendPx);
    Json ev = pc.toJson();
    ev["depth_of_field_um"] = dof;
    ev["start_um"] = z0;
    ev["stack_frames"] = n;
    ev["stack_step_um"] = step;
    ev["stack_exposure_us"] = ex;
    ev["previews"] = previews;
    ev["clock_end_s"] = clock;
    ev["max_planes"] = o.focus.max_planes;
    journal("focus_planes", ev);
    rep.focus_planes_um = planes_um;
    rep.focus_stack_s = since(t0);
    rep.focus_stack_clock_s = clock - clock0;
    std::ostringstream msg;
    msg << "focus planes " << Json(planes_um).dump() << " um for depths " << pc.depth_lo_um << " .. " << pc.depth_hi_um
        << " um (depth of field " << dof << " um; " << pc.needed << " needed, " << int(std::lround(100 * pc.covered_fraction))
        << " % of the pixels within half of it)";
    log::info("capture", msg.str());
    if (planes_um.size() == 1) moveZ(planes_um[0]);
  }

  // ---------------- files ----------------
  void startWorker() {
    worker = std::thread([this] { workerLoop(); });
  }

  void workerLoop() {
    for (;;) {
      Job job;
      {
        std::unique_lock lk(qm);
        qcv.wait(lk, [&] { return worker_stop || (!queue.empty() && worker_error.empty()) || worker_retry; });
        if (worker_retry) {
          worker_retry = false;
          worker_error.clear();
        }
        if (queue.empty() || !worker_error.empty()) {
          if (worker_stop) return;
          continue;
        }
        job = queue.front();  // stays queued until written
        worker_busy = true;
      }
      std::string err;
      const auto t = Clock::now();
      try {
        if (!job.planes.empty()) {
          writePlanesJob(job);
        } else {
          // The frames first, each written atomically and journalled, then the merge.
          for (const auto& [k, info] : job.to_write) {
            std::lock_guard lk(session_m);
            S.writeFrame(info, job.frames[k]);
          }
          hdr::MergeOptions m = merge_opt;
          m.condition = job.c->id;
          m.dark_bracket = job.c->kind == ConditionKind::Dark;
          hdr::mergeBracketInto(job.frames, job.exposures, m, {}, merged);
          const hdr::MergeResult& mr = merged;
          for (const auto& w : mr.warnings) log::warning("hdr", job.c->id + ": " + w);
          HdrInfo info;
          info.condition = job.c->id;
          info.exposures_us = job.exposures;
          info.time_s = job.time_s;
          info.dynamic_range_db = mr.dynamic_range_db;
          info.invalid_fraction = mr.invalid_fraction;
          std::lock_guard lk(session_m);
          S.writeHdr(info, mr.image);
        }
      } catch (const std::exception& e) {
        err = std::string("cannot write the frames or the HDR image of ") + job.c->id + " (" + e.what() + ")";
      }
      const double dt = since(t);
      {
        std::lock_guard lk(qm);
        worker_busy = false;
        if (err.empty()) {
          queue.pop_front();
          rep.merge_s += dt;
          rep.merge_max_s = std::max(rep.merge_max_s, dt);
          doneIndex.push_back(job.index);
        } else {
          worker_error = err;
        }
      }
      qcv.notify_all();
    }
  }
  std::vector<int> doneIndex;  // merged conditions not yet reported (guarded by qm)

  // A condition taken at several focus planes: each plane's frames written into frames/plane_<k>/
  // and journalled ("plane_frame"), each plane's bracket merged, and the planes blended per pixel
  // with the weights from the all-on stack's depth map (the pixel's in-focus plane).
  void writePlanesJob(const Job& job) {
    const size_t ne = job.exposures.size();
    for (const auto& [k, info] : job.to_write) {
      const int plane = job.planes[k / ne];
      const fs::path rel = fs::path("frames") / ("plane_" + std::to_string(plane)) /
                           fs::path(S.framePath(info.condition, info.exposure_us)).filename();
      std::lock_guard lk(session_m);
      fs::create_directories(S.dir() / rel.parent_path());
      writePng16(S.dir() / rel, job.frames[k]);
      S.journal().append("plane_frame", {{"condition", info.condition}, {"plane", plane}, {"z_um", planes_um[size_t(plane)]},
                                         {"exposure_us", info.exposure_us}, {"time_s", info.time_s}, {"file", rel.string()}});
    }
    if (plane_merged.size() < job.planes.size()) plane_merged.resize(job.planes.size());
    hdr::MergeOptions m = merge_opt;
    m.condition = job.c->id;
    m.dark_bracket = false;
    std::vector<cv::Mat> images(planes_um.size()), valid(planes_um.size());
    std::vector<cv::Mat> weights(planes_um.size());
    double dr = 0;
    for (size_t g = 0; g < job.planes.size(); ++g) {
      const std::vector<cv::Mat> frames(job.frames.begin() + long(g * ne), job.frames.begin() + long((g + 1) * ne));
      hdr::mergeBracketInto(frames, job.exposures, m, {}, plane_merged[g]);
      for (const auto& w : plane_merged[g].warnings)
        log::warning("hdr", job.c->id + " at " + std::to_string(planes_um[size_t(job.planes[g])]) + " um: " + w);
      const size_t p = size_t(job.planes[g]);
      images[p] = plane_merged[g].image;
      valid[p] = plane_merged[g].valid_exposures;
      dr = std::max(dr, plane_merged[g].dynamic_range_db);
    }
    for (size_t p = 0; p < planes_um.size(); ++p) {
      weights[p] = plane_w[p];
      if (images[p].empty()) throw md::Error("capture", {}, job.c->id + ": plane " + std::to_string(p) + " was not taken");
    }
    cv::Mat invalid;
    const cv::Mat blended = focus::blendPlanes(images, weights, valid, &invalid);
    HdrInfo info;
    info.condition = job.c->id;
    info.exposures_us = job.exposures;
    info.time_s = job.time_s;
    info.dynamic_range_db = dr;
    info.invalid_fraction = double(cv::countNonZero(invalid)) / double(std::max<size_t>(1, invalid.total()));
    std::lock_guard lk(session_m);
    S.writeHdr(info, blended);
  }

  // Reports merged conditions; pauses when the worker failed to write. Waits while more than
  // `max_queued` conditions are queued.
  void serviceWorker(size_t max_queued) {
    const auto t = Clock::now();
    for (;;) {
      std::vector<int> done;
      std::string err;
      size_t queued;
      {
        std::lock_guard lk(qm);
        done.swap(doneIndex);
        err = worker_error;
        queued = queue.size();
      }
      for (int i : done) setStatus(i, ConditionStatus::Done);
      if (!err.empty()) {
        faultPause(err + "; free some space or fix the folder, then resume", CaptureStopped::Kind::Io, [&] {
          {
            std::lock_guard lk(qm);
            worker_retry = true;
          }
          qcv.notify_all();
          // Wait for the retried write's outcome.
          for (;;) {
            {
              std::lock_guard lk(qm);
              if (!worker_retry && !worker_busy) {
                if (!worker_error.empty()) throw IoError(worker_error);
                break;
              }
            }
            pumpEvents(5);
          }
        });
        continue;
      }
      if (queued <= max_queued) break;
      if (cancelled()) throw Cancelled();
      std::unique_lock lk(qm);
      qcv.wait_for(lk, std::chrono::milliseconds(20));
    }
    if (max_queued > 0) rep.waited_for_merge_s += since(t) > 1e-3 ? since(t) : 0.0;
  }

  void enqueue(Job job) {
    {
      std::lock_guard lk(qm);
      queue.push_back(std::move(job));
    }
    qcv.notify_all();
  }

  void stopWorker() {
    {
      std::lock_guard lk(qm);
      worker_stop = true;
      if (!worker_error.empty()) queue.clear();  // a failing disk: frames stay on disk, resume merges them
    }
    qcv.notify_all();
    if (worker.joinable()) worker.join();
  }

  // ---------------- the schedule ----------------
  void readJournal() {
    frames_on_record = S.journal().framesDone();
    for (const Json& e : S.journal().entries()) {
      const std::string ev = e.value("event", "");
      if (ev == "condition" && e.contains("condition")) {
        Record r;
        r.exposures = e.value("exposures_us", std::vector<double>{});
        r.time_s = e.value("time_s", 0.0);
        r.duration_s = e.value("duration_s", 0.0);
        r.previews = e.value("previews", 0);
        records[e["condition"].get<std::string>()] = r;
      } else if (ev == "capture_start" && e.contains("start_epoch_s") && start_epoch_s == 0) {
        start_epoch_s = e["start_epoch_s"].get<double>();
      }
    }
  }

  // Removes the temporary files of writes that a kill interrupted (they never became a file).
  void removeTornTemporaries() {
    std::vector<std::string> subs{"frames", "hdr", "ground_truth", "results", "calibration", ""};
    std::error_code ec0;
    for (const auto& f : fs::directory_iterator(S.dir() / "frames", ec0))
      if (f.is_directory() && f.path().filename().string().rfind("plane_", 0) == 0) subs.push_back("frames/" + f.path().filename().string());
    for (const std::string& sub : subs) {
      std::error_code ec;
      for (const auto& f : fs::directory_iterator(S.dir() / sub, ec)) {
        const std::string n = f.path().filename().string();
        if (isAtomicWriteTemporary(f.path())) {
          fs::remove(f.path(), ec);
          log::info("capture", "removed " + (S.dir() / sub / n).string() + " (an interrupted write)");
        }
      }
    }
  }

  // A journal whose last line a kill cut short gets that line removed before anything is appended
  // (it would otherwise stand before the next line).
  void repairJournalTail() {
    bool torn = false;
    (void)S.journal().entries(&torn);
    if (!torn) return;
    const fs::path f = S.journal().file();
    std::string text = readFile(f);
    const size_t keep = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
    writeFileAtomic(f, std::string_view(text).substr(0, keep));
    log::warning("capture", f.string() + ": removed the incomplete last line an interrupted write left");
  }

  // The bracket of a lit condition from metered previews, starting from the previous similar one's.
  std::vector<double> meter(const LightCondition& c, const std::vector<double>& planned, double& clock, int& previews,
                            Json& metering, const std::vector<double>* previous) {
    const double ex = previous && !previous->empty() ? previous->front() : planned[planned.size() / 2];
    return chooseBracket(meterAt(c, ex, clock, previews, metering), o.exposure, sensor);
  }

  // Tall samples: metered at every plane (ascending), each from the last one's exposure; the bracket
  // covers the brightest pixel of any plane (a glint is brighter where it is sharp) and the dimmest
  // lit parts of any.
  std::vector<double> meterPlanes(const LightCondition& c, const std::vector<double>& planned, double& clock, int& previews,
                                  Json& metering, const std::vector<double>* previous) {
    double ex = previous && !previous->empty() ? previous->front() : planned[planned.size() / 2];
    std::vector<Metering> ms;
    for (size_t k = 0; k < planes_um.size(); ++k) {
      if (k > 0) clock += moveTime(planes_um[k - 1], planes_um[k]);
      moveZ(planes_um[k]);
      const size_t first = metering.size();
      ms.push_back(meterAt(c, ex, clock, previews, metering));
      for (size_t j = first; j < metering.size(); ++j) metering[j]["z_um"] = planes_um[k];
      ex = ms.back().exposure_us;
    }
    size_t ref = 0;
    for (size_t k = 1; k < ms.size(); ++k)
      if (ms[k].high_dn / ms[k].exposure_us > ms[ref].high_dn / ms[ref].exposure_us) ref = k;
    Metering m = ms[ref];
    for (const Metering& mk : ms) {
      if (mk.dark_rate_dn_per_s > 0 && (m.dark_rate_dn_per_s <= 0 || mk.dark_rate_dn_per_s < m.dark_rate_dn_per_s))
        m.dark_rate_dn_per_s = mk.dark_rate_dn_per_s;
      m.lit_pixels = std::max(m.lit_pixels, mk.lit_pixels);
    }
    return chooseBracket(m, o.exposure, sensor);
  }

  // Previews from `ex` until one is good to choose a bracket from; returns its metering.
  Metering meterAt(const LightCondition& c, double ex, double& clock, int& previews, Json& metering) {
    ex = std::clamp(ex, sensor.min_exposure_us, std::min(sensor.max_exposure_us, o.exposure.max_exposure_us));
    Metering m;
    for (int i = 0; i < o.exposure.max_previews; ++i) {
      checkpoint();
      const dev::Frame f = grab(c.id, ex, clock);
      clock += ex * 1e-6 + readout_s;
      rep.adaptive_s += ex * 1e-6 + readout_s;
      ++rep.previews;
      ++previews;
      m = meterFrame(toRaw16(f), ex, o.roi, o.exposure, sensor);
      metering.push_back(m.toJson());
      const double next = nextPreviewExposure(m, o.exposure, sensor);
      if (next <= 0) break;
      ex = next;
    }
    return m;
  }

  void captureCondition(int i, double& clock) {
    const CapturePlan& plan = S.plan();
    const LightCondition& c = plan.conditions[size_t(i)];
    const auto tc = Clock::now();
    const std::vector<double> planned = plan.exposuresFor(c);
    const auto& framesDone = frames_on_record;
    for (double e : planned) rep.fixed_bracket_s += e * 1e-6 + readout_s;

    Record rec;
    const bool known = records.count(c.id) > 0;
    if (known) rec = records[c.id];
    bool allOnDisk = known;
    if (known)
      for (double e : rec.exposures) allOnDisk = allOnDisk && framesDone.count(Journal::frameKey(c.id, e)) && S.hasFrame(c.id, e);

    const std::vector<int> order = planeOrder(c);
    if (!order.empty()) allOnDisk = false;
    for (int attempt = 0;; ++attempt) {
      try {
        double t = known ? rec.time_s : clock;
        if (!allOnDisk) {
          setStatus(i, known || !o.exposure.enabled || c.kind == ConditionKind::Dark ? ConditionStatus::Capturing
                                                                                       : ConditionStatus::Metering);
          reportProgress(i, c.id, "");
          setDome(c);
          // Metered at every plane from the lowest; with fixed brackets the frames start at the highest.
          if (!order.empty()) moveZ(o.exposure.enabled && !known ? planes_um.front() : planes_um[size_t(order[0])]);
        }
        t += dome_latency_s;
        if (!known) {
          int previews = 0;
          Json metering = Json::array();
          std::vector<double> ex = planned;
          if (o.exposure.enabled && c.kind != ConditionKind::Dark) {
            const std::vector<double>* prev = nullptr;
            for (int j = i - 1; j >= 0; --j) {
              const LightCondition& p = plan.conditions[size_t(j)];
              if (p.kind == c.kind && records.count(p.id)) {
                prev = &records[p.id].exposures;
                break;
              }
            }
            ex = order.empty() ? meter(c, planned, t, previews, metering, prev) : meterPlanes(c, planned, t, previews, metering, prev);
          }
          rec.exposures = ex;
          rec.previews = previews;
          rec.time_s = clock;
          rec.duration_s = (t - clock) + framesSpan(ex, order);
          journal("condition", {{"condition", c.id}, {"index", i}, {"exposures_us", ex}, {"time_s", rec.time_s},
                                {"duration_s", rec.duration_s}, {"previews", previews}, {"metering", metering}});
          records[c.id] = rec;
        } else {
          t = rec.time_s + (rec.duration_s - framesSpan(rec.exposures, order));
        }
        setStatus(i, ConditionStatus::Capturing);
        Job job;
        job.index = i;
        job.c = &c;
        job.exposures = rec.exposures;
        double tsum = 0;
        const auto& fd = frames_on_record;
        // Tall samples: the bracket at each plane in turn (a condition at one plane: one group).
        const size_t groups = order.empty() ? 1 : order.size();
        for (size_t g = 0; g < groups; ++g) {
          if (!order.empty()) {
            if (g > 0) t += moveTime(planes_um[size_t(order[g - 1])], planes_um[size_t(order[g])]);
            moveZ(planes_um[size_t(order[g])]);
            job.planes.push_back(order[g]);
          }
          for (double e : rec.exposures) {
            checkpoint();
            const double tf = t;
            t += e * 1e-6 + readout_s;
            tsum += tf + 0.5 * e * 1e-6;
            if (order.empty() && attempt == 0 && fd.count(Journal::frameKey(c.id, e)) && S.hasFrame(c.id, e)) {
              job.frames.push_back(S.readFrame(c.id, e));
              ++rep.frames_reused;
              continue;
            }
            const auto tw = Clock::now();
            const dev::Frame f = grab(c.id, e, sim ? tf : captureClock());
            const cv::Mat raw = toRaw16(f);
            job.to_write.push_back({job.frames.size(), FrameInfo{c.id, e, sim ? tf + 0.5 * e * 1e-6 : captureClock()}});
            job.frames.push_back(raw);
            rep.adaptive_s += e * 1e-6 + readout_s;
            rep.exposure_readout_s += e * 1e-6 + readout_s;
            ++rep.frames_written;
            if (g > 0) ++rep.extra_plane_frames;
            ++frames_this_run;
            frame_wall_s += since(tw);
            if (obs) obs->frameCaptured(c.id, f);
            reportProgress(i, c.id, "");
          }
        }
        job.time_s = tsum / double(std::max<size_t>(1, rec.exposures.size() * groups));
        clock = rec.time_s + rec.duration_s;
        setStatus(i, ConditionStatus::Merging);
        serviceWorker(size_t(o.merge_queue));
        enqueue(std::move(job));
        rep.capture_max_s = std::max(rep.capture_max_s, since(tc));
        ++rep.conditions_captured;
        return;
      } catch (const RetakeCondition&) {
        log::info("capture", "taking " + c.id + " again from its first frame");
        if (attempt > 20) throw CaptureStopped(CaptureStopped::Kind::Device, c.id + ": the camera keeps going away");
        allOnDisk = false;
      }
    }
  }

  CaptureReport run() {
    t_run = Clock::now();
    o.validate();
    if (!dev.camera || !dev.dome) throw InputError("capture", "rig", "a capture needs a camera and a dome");
    if (o.focus.max_planes > 0 && (!dev.stage || !dev.stage->hasAxis(dev::Axis::Z)))
      throw InputError("capture", "focus-planes", "taking the conditions at several focus planes needs a stage with a Z axis");
    const CapturePlan& plan = S.plan();
    rep.conditions_total = int(plan.conditions.size());
    status.assign(plan.conditions.size(), ConditionStatus::Pending);

    merge_opt.sensor = hdr::sensorFromSession(S);
    sensor.full_scale_dn = merge_opt.sensor.full_well_dn();
    sensor.black_level_dn = merge_opt.sensor.black_level_dn;
    sensor.gain_e_per_dn = merge_opt.sensor.gain_e_per_dn;
    sensor.read_noise_dn = merge_opt.sensor.read_noise_dn;
    if (auto p = dev.camera->findProperty(dev::Camera::kExposure)) {
      if (p->minimum.isValid()) sensor.min_exposure_us = p->minimum.toDouble();
      if (p->maximum.isValid()) sensor.max_exposure_us = p->maximum.toDouble();
    }
    readout_s = dev.camera->propertyValue(dev::Camera::kReadout, 0.0).toDouble() * 1e-6;
    if (auto* sd = dynamic_cast<dev::SimDome*>(dev.dome.get())) dome_latency_s = sd->patternLatency_s();
    dome_latency_s += o.dome_settle_ms * 1e-3;

    removeTornTemporaries();
    repairJournalTail();
    readJournal();
    const bool resumed = !records.empty();
    if (start_epoch_s == 0)
      start_epoch_s = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    journal("capture_start", {{"resumed", resumed}, {"start_epoch_s", start_epoch_s},
                              {"options", engineOptionsToJson(o)}, {"simulated", sim != nullptr},
                              {"time_scale", sim ? sim->timeScale() : 1.0}});
    applyCameraSettings();
    if (o.z_um && dev.stage) {
      auto move = [&] { dev::moveAbsoluteSync(*dev.stage, dev::Axis::Z, *o.z_um); };
      try {
        move();
      } catch (const dev::DeviceFailure& e) {
        faultPause("the stage failed: " + e.error().message().toStdString(), CaptureStopped::Kind::Device, move);
      }
    }

    double clock = 0;
    prepareFocusPlanes(clock);
    const auto hdrDone = S.journal().hdrDone();
    startWorker();
    try {
      for (size_t i = 0; i < plan.conditions.size(); ++i) {
        const LightCondition& c = plan.conditions[i];
        if (hdrDone.count(c.id) && S.hasHdr(c.id)) {
          ++rep.conditions_skipped;
          if (records.count(c.id)) clock = records[c.id].time_s + records[c.id].duration_s;
          setStatus(int(i), ConditionStatus::Done);
          continue;
        }
        captureCondition(int(i), clock);
      }
      serviceWorker(0);
      rep.clock_s = clock;
    } catch (...) {
      stopWorker();
      savePlan();
      throw;
    }
    stopWorker();
    {
      std::vector<int> done;
      std::swap(done, doneIndex);
      for (int i : done) setStatus(i, ConditionStatus::Done);
    }
    savePlan();
    if (sim) writeGroundTruth();
    rep.wall_s = since(t_run);
    journal("capture_done", {{"report", rep.toJson()}});
    S.addHistory("capture", {{"report", rep.toJson()}, {"options", engineOptionsToJson(o)}, {"resumed", resumed}});
    reportProgress(-1, "", "");
    return rep;
  }

  // session.json's plan with the brackets chosen and the conditions' times on the capture clock.
  void savePlan() {
    CapturePlan p = S.plan();
    bool changed = false;
    for (auto& c : p.conditions) {
      auto it = records.find(c.id);
      if (it == records.end()) continue;
      if (c.exposures_us != it->second.exposures) {
        c.exposures_us = it->second.exposures;
        changed = true;
      }
      const double t = it->second.time_s + 0.5 * it->second.duration_s;
      if (std::abs(c.time_s - t) > 1e-9) {
        c.time_s = t;
        changed = true;
      }
    }
    if (!changed) return;
    try {
      std::lock_guard lk(session_m);
      S.setPlan(p);
    } catch (const std::exception& e) {
      log::warning("capture", std::string("session.json keeps the planned brackets for now (") + e.what() +
                                  "); the journal has the chosen ones");
    }
  }

  void writeGroundTruth() {
    std::vector<std::pair<std::string, double>> times;
    const CapturePlan& plan = S.plan();
    for (const auto& c : plan.conditions)
      if (c.kind == ConditionKind::AllOn && records.count(c.id)) {
        times.push_back({c.id, records[c.id].time_s + 0.5 * records[c.id].duration_s});
        break;
      }
    for (const auto& c : plan.conditions)
      if (records.count(c.id)) times.push_back({c.id, records[c.id].time_s + 0.5 * records[c.id].duration_s});
    std::lock_guard lk(session_m);
    sim->scene().writeGroundTruth(S, times);
  }
};

CaptureEngine::CaptureEngine(dev::RigDevices& devices, Session& session, EngineOptions options, CaptureObserver* observer,
                             dev::SimWorld* sim)
    : impl_(std::make_unique<Impl>(*this, devices, session, std::move(options), observer, sim)) {}

CaptureEngine::~CaptureEngine() {
  if (impl_) impl_->stopWorker();
}

CaptureReport CaptureEngine::run() { return impl_->run(); }
void CaptureEngine::pause() { pause_requested_ = true; }
void CaptureEngine::resume() {
  pause_requested_ = false;
  resume_requested_ = true;
}
void CaptureEngine::cancel() { cancel_requested_ = true; }

}  // namespace md::capture
