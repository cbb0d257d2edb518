#pragma once
// The capture engine: runs a session's capture plan on a rig (docs/capture.md).
//
// For each light condition it sets the dome and waits for the dome's confirmation that the levels
// are latched, meters a preview and chooses the exposure bracket (adaptive exposure, exposure.hpp)
// and takes the bracket with software-triggered grabs. A worker thread writes each raw frame
// atomically into frames/, appends the journal durably (fsync) after each one and merges the
// condition's HDR image, while the camera goes on with the next condition.
//
// Everything durable is in the journal: a capture killed at any instant is resumed by running the
// engine again on the same session; it skips what the journal records and the disk holds and retakes
// the rest. On the simulated rig the scene's clock follows the engine's schedule, so the frames of a
// resumed capture are identical to those of an uninterrupted one.
//
// Faults: a camera that goes away is reopened (for faults.reconnect_timeout_s) and the interrupted
// condition taken again; a dome that NAKs or times out is retried faults.dome_retries times; a stage
// error, a full disk or a camera that stays away pause the capture. A paused capture retries every
// faults.retry_interval_s (and at once on resume()); after faults.fault_wait_s it stops with
// CaptureStopped, and the session stays resumable.
//
// Threads: run() blocks in the thread that owns the rig's devices (they are driven through the
// blocking helpers of devices/api/sync.hpp, which run that thread's event loop). pause(), resume()
// and cancel() may be called from any thread. Observer callbacks come from the engine's thread.
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "core/util/progress.hpp"
#include "devices/api/frame.hpp"
#include "devices/capture/exposure.hpp"
#include "devices/rig/rig_file.hpp"

namespace md::dev {
class SimWorld;
}

namespace md::capture {

enum class ConditionStatus { Pending, Metering, Capturing, Merging, Done, Failed };
const char* conditionStatusName(ConditionStatus s);  // "pending", "metering", ...

struct FaultPolicy {
  double reconnect_timeout_s = 30.0;  // a lost camera is reopened for this long before the capture pauses
  int dome_retries = 3;               // a NAK or timeout of the dome is retried this often, then a pause
  double retry_interval_s = 2.0;      // a capture paused by a fault retries this often
  double fault_wait_s = 600.0;        // ... for at most this long, then stops (CaptureStopped); < 0 = forever
  void validate() const;
};

// Tall samples (docs/focus.md, "Tall samples in the capture"): before the first condition an all-on
// focus stack over the start Z +- range_um (steps of half the depth of field) is fused into a depth
// map; the planes the measured depth range needs at one depth of field apart (at most max_planes)
// are chosen from it, and every lit condition is taken at each of them with one bracket. Each
// plane's bracket is merged, and the condition's HDR image keeps every pixel's in-focus plane (the
// nearest to the pixel's depth, from the all-on stack). Written into the session: focus/ (the stack
// as a `microdome focus fuse` folder, its fused image, depth and confidence) and
// frames/plane_<k>/ (the raw frames of each plane).
struct FocusPlaneOptions {
  int max_planes = 0;            // 0: off (one plane, where the stage is)
  double range_um = 100;         // the all-on stack spans the start Z +- this (within the stage's limits)
  double depth_of_field_um = 0;  // 0: the simulated scene's, else 50
  void validate() const;
};

struct EngineOptions {
  AdaptiveExposureOptions exposure;  // exposure.enabled = false: the plan's brackets as they are
  FaultPolicy faults;
  FocusPlaneOptions focus;
  cv::Rect roi;                      // metering region in pixels (empty = the whole frame)
  double dome_settle_ms = 0.0;       // extra wait after the dome confirms, before the exposure
  int merge_queue = 4;               // conditions waiting for the merge at most; then the camera waits
  std::optional<double> z_um;        // move the stage here before the first frame
  const CancelToken* cancel = nullptr;  // polled like cancel() (the CLI's Ctrl-C)
  void validate() const;
};

struct CaptureProgress {
  int condition_index = -1;  // in the plan
  std::string condition;
  int conditions_done = 0, conditions_total = 0;
  int frames_done = 0;       // this run
  int frames_left = 0;       // estimated
  double elapsed_s = 0;      // this run, wall
  double seconds_per_frame = 0;  // measured (wall, including the condition's overheads)
  double eta_s = -1;         // < 0: not known yet
  bool paused = false;
  std::string pause_reason;  // "" when paused by the user
};

struct CaptureReport {
  int conditions_total = 0;
  int conditions_captured = 0;   // this run
  int conditions_skipped = 0;    // already complete in the journal
  int frames_written = 0, frames_reused = 0, previews = 0;
  double wall_s = 0;             // this run
  double device_s = 0;           // exposure + readout + dome latch, as the devices took them (wall)
  double exposure_readout_s = 0; // exposure + readout of the frames alone (nominal)
  double fixed_bracket_s = 0;    // what the plan's fixed brackets would have taken (exposure + readout)
  double adaptive_s = 0;         // what the chosen brackets and previews took (exposure + readout)
  double merge_s = 0, merge_max_s = 0;  // the HDR worker's time in total and for the slowest condition
  double capture_max_s = 0;      // the slowest condition's capture (wall)
  double waited_for_merge_s = 0; // time the camera waited for a full merge queue
  int faults = 0, reconnects = 0, pauses = 0;
  double clock_s = 0;            // the capture clock at the end: the whole plan's device time on the simulated rig
  // Tall samples (FocusPlaneOptions): the planes taken, the all-on stack's frames, wall and schedule
  // time, the stage's moves and the frames taken at the planes beyond the first.
  std::vector<double> focus_planes_um;
  int focus_stack_frames = 0, stage_moves = 0, extra_plane_frames = 0;
  double focus_stack_s = 0, focus_stack_clock_s = 0, stage_s = 0;
  double overhead_fraction() const { return wall_s > 0 ? std::max(0.0, wall_s - device_s) / wall_s : 0.0; }
  double saved_fraction() const { return fixed_bracket_s > 0 ? 1.0 - adaptive_s / fixed_bracket_s : 0.0; }
  Json toJson() const;
};

// A capture stopped by a fault that outlasted FaultPolicy::fault_wait_s. The session is resumable.
class CaptureStopped : public md::Error {
public:
  enum class Kind { Device, Io };
  CaptureStopped(Kind kind, const std::string& reason) : md::Error("capture", {}, reason), kind_(kind) {}
  Kind kind() const { return kind_; }

private:
  Kind kind_;
};

class CaptureObserver {
public:
  virtual ~CaptureObserver() = default;
  virtual void progress(const CaptureProgress&) {}
  virtual void conditionStatus(int /*index*/, const std::string& /*id*/, ConditionStatus) {}
  // A frame of the bracket (not the previews), after it was written.
  virtual void frameCaptured(const std::string& /*condition*/, const dev::Frame&) {}
  virtual void paused(const std::string& /*reason: "" = by the user*/) {}
  virtual void resumed() {}
};

class CaptureEngine {
public:
  // `devices` must be open; `session` is the capture's (new or resumed). `sim` is the simulated
  // rig's world when the rig is simulated (its scene clock then follows the schedule).
  CaptureEngine(dev::RigDevices& devices, Session& session, EngineOptions options = {},
                CaptureObserver* observer = nullptr, dev::SimWorld* sim = nullptr);
  ~CaptureEngine();
  CaptureEngine(const CaptureEngine&) = delete;
  CaptureEngine& operator=(const CaptureEngine&) = delete;

  // Captures what the journal does not have; returns when every condition has its HDR image.
  // Throws md::Cancelled (cancel()), CaptureStopped, md::InputError / md::IoError; in every case
  // what was written stays valid and the capture resumable.
  CaptureReport run();

  void pause();   // at the next frame boundary
  void resume();  // also retries a fault at once
  void cancel();  // at the next frame boundary
  bool isPaused() const { return paused_.load(); }

  // Conditions whose HDR image the journal records, and the number of plan conditions.
  static int completedConditions(const Session& s);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> pause_requested_{false}, resume_requested_{false}, cancel_requested_{false}, paused_{false};
  friend struct Impl;
};

}  // namespace md::capture
