#pragma once
// The mosaic capture loop (docs/capture.md, "Mosaic capture"): for each planned tile of a mosaic not
// yet complete, in the plan's visiting order, the stage moves X and Y there (waiting for each move to
// finish), the tile is focused (the plan's Z: fixed, or its focus map's; or an autofocus per tile,
// devices/focus, from the plan's Z), and the capture engine (devices/capture) takes the capture plan
// into MOSAIC/tiles/<id>/ as an ordinary session. The mosaic's journal records tile_started (with the
// Z chosen, so a resumed tile keeps it), tile_captured and tile_failed (with the reason).
//
// Before the first move every tile left to capture is checked against the stage's travel (and the
// plan's field and pitch against the camera's); a refusal names the tile and the axis limit. A
// device that fails mid-mosaic (a move that never ends, a capture the engine stops) marks the tile
// failed and stops the run; nothing captured is lost, and running again resumes at that tile and,
// through the engine's own journal, at the frame where it stopped.
//
// On the simulated rig each tile's session gets its window's ground truth (the engine writes it
// from the scene at the stage's true XY) and ground_truth/stage.json (planned and true XY, the
// stage's error, the window's origin in the object); when every tile is captured the mosaic gets the
// whole object's ground truth and ground_truth/tiles.json (core/mosaic, as `mosaic simulate`).
//
// Threads: run() blocks in the thread that owns the rig's devices (it opens them there) like the
// capture engine; pause(), resume() and cancel() may be called from any thread; observer callbacks
// come from run()'s thread.
#include <atomic>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/mosaic/mosaic.hpp"
#include "core/util/json_util.hpp"
#include "core/util/progress.hpp"
#include "devices/capture/capture_engine.hpp"
#include "devices/focus/focus_control.hpp"

namespace md::mosaic {

struct MosaicCaptureOptions {
  std::filesystem::path rig_file;      // empty: the default rig
  std::string plan = "standard";       // each tile's capture plan: "standard" or a plan JSON file
  std::string name;                    // the sample's name (each tile's is "<name> <tile id>")
  double time_scale = 1.0;             // simulated rig: every device wait times this (0 = none)
  capture::EngineOptions engine;       // per tile (z_um and cancel are set by the mosaic)
  focus::AutofocusOptions autofocus;   // the plan's focus mode "autofocus" (start_um: the tile's Z)
  int move_timeout_ms = 60000;         // an XY move without an answer by then fails the tile
  const CancelToken* cancel = nullptr; // polled like cancel()
  void validate() const;
};

struct MosaicProgress {
  int tile_index = -1;                 // in the plan's order
  std::string tile;
  std::string step;                    // "moving", "focusing", "capturing", "done"
  int tiles_done = 0, tiles_total = 0; // complete tiles (this run and before)
  capture::CaptureProgress capture;    // the tile's capture (while capturing)
  double elapsed_s = 0;                // this run, wall
  double seconds_per_tile = 0;         // measured over the tiles of this run
  double eta_s = -1;                   // < 0: not known yet
  bool paused = false;
  std::string pause_reason;
};

struct MosaicReport {
  int tiles_total = 0;
  int tiles_captured = 0;   // this run
  int tiles_skipped = 0;    // complete before this run
  int tiles_resumed = 0;    // begun before this run, finished in it
  int frames_written = 0, frames_reused = 0, autofocus_frames = 0;
  int conditions_captured = 0, conditions_skipped = 0;  // over the tiles of this run (skipped: done before)
  double wall_s = 0, move_s = 0, focus_s = 0, capture_s = 0;
  bool ground_truth = false;  // the mosaic's whole-object truth written (simulated rig)
  Json tiles = Json::array(); // per tile of this run: id, x_mm, y_mm, z_um, wall_s, frames, resumed
  Json toJson() const;
};

class MosaicObserver {
public:
  virtual ~MosaicObserver() = default;
  virtual void progress(const MosaicProgress&) {}
  virtual void tileState(int /*index*/, const std::string& /*id*/, TileState) {}
  virtual void paused(const std::string& /*reason*/) {}
  virtual void resumed() {}
};

// Stopped by a device: the tile was marked failed in the journal; the mosaic is resumable.
class MosaicStopped : public md::Error {
public:
  MosaicStopped(const std::string& tile, const std::string& reason, bool io)
      : md::Error("mosaic capture", tile, reason), tile_(tile), io_(io) {}
  const std::string& tile() const { return tile_; }
  bool io() const { return io_; }  // the disk (else a device)

private:
  std::string tile_;
  bool io_ = false;
};

class MosaicCapture {
public:
  MosaicCapture(const std::filesystem::path& mosaic_dir, MosaicCaptureOptions options, MosaicObserver* observer = nullptr);
  ~MosaicCapture();
  MosaicCapture(const MosaicCapture&) = delete;
  MosaicCapture& operator=(const MosaicCapture&) = delete;

  // Opens the rig, checks every tile left against the stage, captures them; returns when every tile
  // is complete. Takes the mosaic's lock for the run. Throws md::InputError (plan, rig, travel, no
  // XY axes) before the first move, MosaicStopped (a device or the disk, the tile marked failed),
  // md::Cancelled (the tile stays resumable), md::dev::DeviceFailure (a device that does not open).
  MosaicReport run();

  void pause();   // the tile's capture at its next frame boundary; between tiles before the next
  void resume();
  void cancel();
  bool isPaused() const { return paused_.load(); }

  // Checks a mosaic's tiles that are not complete against a stage's travel: InputError naming the
  // first tile outside it and the axis limit ("tile r00c03 at x = 13.20 mm is beyond the stage's X
  // travel -12.50 .. 12.50 mm"), or the stage without X and Y axes.
  static void checkTravel(const Mosaic& m, const dev::Stage* stage, const std::string& where);

private:
  struct Impl;
  std::filesystem::path dir_;
  MosaicCaptureOptions o_;
  MosaicObserver* obs_;
  std::mutex engine_m_;
  capture::CaptureEngine* engine_ = nullptr;  // the tile's, while it runs (engine_m_)
  std::atomic<bool> pause_requested_{false}, cancel_requested_{false}, paused_{false};
};

}  // namespace md::mosaic
