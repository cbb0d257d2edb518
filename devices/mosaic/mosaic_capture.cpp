#include "devices/mosaic/mosaic_capture.hpp"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <functional>
#include <thread>

#include "core/mosaic/simulate_mosaic.hpp"
#include "core/sim/sample.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "devices/api/sync.hpp"
#include "devices/capture/capture_options.hpp"
#include "devices/capture/capture_setup.hpp"
#include "devices/sim/sim_stage.hpp"
#include "devices/sim/sim_world.hpp"

namespace md::mosaic {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string mm(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

// The Z the journal's last tile_started gave a tile (a resumed tile keeps its focus).
std::optional<double> journalledZ(const Mosaic& m, const std::string& id) {
  std::optional<double> z;
  for (const Json& e : m.journal())
    if (e.value("event", std::string()) == "tile_started" && e.value("tile", std::string()) == id && e.contains("z_um") &&
        e["z_um"].is_number())
      z = e["z_um"].get<double>();
  return z;
}

bool complete(TileState s) { return s == TileState::Captured || s == TileState::Fitted; }

// The simulated mosaic's truth, in `mosaic simulate`'s files and frame (core/mosaic/simulate_mosaic):
// the whole object on the canvas (canvas pixel (0,0) = object pixel (0,0)) and tiles.json with each
// tile's planned and true canvas offsets (the true one from the tile's ground_truth/stage.json).
bool writeMosaicTruth(const Mosaic& m, dev::SimWorld& sim) {
  const CanvasGeometry cg = m.canvas();
  const double p = cg.pitch_um;
  Json list = Json::array();
  for (const Tile& t : m.tiles()) {
    const fs::path f = m.tileSessionPath(t.id) / "ground_truth" / "stage.json";
    if (!fs::exists(f)) return false;  // a tile captured elsewhere: no truth for the whole
    const Json s = readJsonFile(f);
    const cv::Point2d planned = cg.nominalOffset(t);
    const double ex = s["error_um"][0].get<double>(), ey = s["error_um"][1].get<double>();
    list.push_back({{"id", t.id},
                    {"planned_offset_px", {planned.x, planned.y}},
                    {"true_offset_px", {planned.x + ex / p, planned.y - ey / p}},
                    {"stage_error_um", {ex, ey}}});
  }
  const dev::PhysicsSceneOptions so = sim.sceneOptions();
  sim::SampleSpec spec;
  spec.preset = so.preset;
  spec.seed = so.seed;
  spec.size = so.size;
  spec.pixel_pitch_um = so.pixel_pitch_um;
  spec.object_px = so.object_px;
  const sim::Sample obj = sim::makeObject(spec);
  Json sample = obj.toJson();
  sample["object_px"] = so.object_px;
  sample["object_pad_px"] = obj.spec.margin_px;
  sample["canvas_px"] = {cg.width, cg.height};
  sample["frame"] = "canvas pixel (0,0) is object pixel (0,0); heights in um, normals in the stage frame";
  sample["captured"] = true;
  const Json tiles = {{"convention", "a tile's pixel (c, r) shows canvas pixel true_offset_px + (c, r); planned_offset_px is "
                                     "the plan's nominal offset, stage_error_um the simulated stage's positioning error "
                                     "(x right, y up)"},
                      {"pitch_um", p},
                      {"field_px", {so.size, so.size}},
                      {"canvas_px", {cg.width, cg.height}},
                      {"object_px", so.object_px},
                      {"interpolation", "heights bicubic (Keys, a = -0.5), materials nearest"},
                      {"tiles", list}};
  writeObjectTruth(m.groundTruthDir(), obj, cg.size(), sample, tiles);
  return true;
}

}  // namespace

void MosaicCaptureOptions::validate() const {
  engine.validate();
  if (!(time_scale >= 0 && time_scale <= 1000)) throw InputError("mosaic capture", "time_scale", "must be in [0, 1000]");
  if (move_timeout_ms < 100) throw InputError("mosaic capture", "move_timeout_ms", "must be at least 100 ms");
  if (plan != "standard" && !fs::exists(plan)) throw InputError(plan, {}, "no such capture plan file");
}

Json MosaicReport::toJson() const {
  return {{"tiles_total", tiles_total}, {"tiles_captured", tiles_captured}, {"tiles_skipped", tiles_skipped},
          {"tiles_resumed", tiles_resumed}, {"frames_written", frames_written}, {"frames_reused", frames_reused},
          {"conditions_captured", conditions_captured}, {"conditions_skipped", conditions_skipped}, {"autofocus_frames", autofocus_frames}, {"wall_s", wall_s}, {"move_s", move_s}, {"focus_s", focus_s},
          {"capture_s", capture_s}, {"ground_truth", ground_truth}, {"tiles", tiles}};
}

MosaicCapture::MosaicCapture(const fs::path& dir, MosaicCaptureOptions options, MosaicObserver* observer)
    : dir_(dir), o_(std::move(options)), obs_(observer) {}

MosaicCapture::~MosaicCapture() = default;

void MosaicCapture::pause() {
  pause_requested_ = true;
  std::lock_guard lock(engine_m_);
  if (engine_) engine_->pause();
}

void MosaicCapture::resume() {
  pause_requested_ = false;
  std::lock_guard lock(engine_m_);
  if (engine_) engine_->resume();
}

void MosaicCapture::cancel() {
  cancel_requested_ = true;
  std::lock_guard lock(engine_m_);
  if (engine_) engine_->cancel();
}

void MosaicCapture::checkTravel(const Mosaic& m, const dev::Stage* stage, const std::string& where) {
  if (!stage)
    throw InputError(where, "/devices", "the rig has no stage; a mosaic moves the sample under the camera with the stage's X and Y axes");
  if (!stage->hasAxis(dev::Axis::X) || !stage->hasAxis(dev::Axis::Y)) {
    std::string axes;
    for (dev::Axis a : stage->axes()) axes += std::string(axes.empty() ? "" : ", ") + dev::axisName(a);
    throw InputError(where, "/devices/stage",
                     "the stage \"" + stage->name().toStdString() + "\" (driver " + stage->driver().toStdString() +
                         ") has no X and Y axes (only " + axes + "); a mosaic needs a stage that moves the sample in X and Y");
  }
  const dev::AxisLimits lx = stage->limits(dev::Axis::X), ly = stage->limits(dev::Axis::Y);
  const dev::AxisLimits lz = stage->hasAxis(dev::Axis::Z) ? stage->limits(dev::Axis::Z) : dev::AxisLimits{-INFINITY, INFINITY};
  const bool autofocus = m.planOptions().focus.mode == FocusSpec::Mode::Autofocus;
  for (const Tile& t : m.tiles()) {
    if (complete(m.tileState(t))) continue;
    auto beyond = [&](const char* axis, double v_mm, const dev::AxisLimits& l) {
      throw InputError(m.dir() / "mosaic.json", "/tiles/" + t.id,
                       "tile " + t.id + " at " + axis + " = " + mm(v_mm) + " mm is beyond the stage's " +
                           std::string(1, char(std::toupper(axis[0]))) + " travel " + mm(l.min_um / 1000.0) + " .. " +
                           mm(l.max_um / 1000.0) + " mm");
    };
    if (!lx.contains(t.x_mm * 1000.0)) beyond("x", t.x_mm, lx);
    if (!ly.contains(t.y_mm * 1000.0)) beyond("y", t.y_mm, ly);
    if (!autofocus && !lz.contains(t.z_um))
      throw InputError(m.dir() / "mosaic.json", "/tiles/" + t.id,
                       "tile " + t.id + " is focused at z = " + mm(t.z_um) + " um, beyond the stage's Z travel " + mm(lz.min_um) +
                           " .. " + mm(lz.max_um) + " um");
  }
}

MosaicReport MosaicCapture::run() {
  const auto t_run = Clock::now();
  o_.validate();
  Mosaic m = Mosaic::open(dir_);
  const MosaicLock mosaic_lock = m.lockForWriting("mosaic capture");
  // The rig: the one given, else the one this mosaic was captured with (recorded whole in
  // mosaic.json's capture_rig, so a resume needs only the folder), else the default rig.
  const Json& recorded = m.document().contains("capture_rig") ? m.document()["capture_rig"] : Json();
  const dev::RigFile rig_file =
      !o_.rig_file.empty()       ? dev::RigFile::load(o_.rig_file)
      : recorded.is_object() && recorded.contains("rig")
          ? dev::RigFile::parse(recorded["rig"], recorded.value("path", (dir_ / "mosaic.json").string()))
          : dev::RigFile::load(dev::defaultRigPath());
  m.setMember("capture_rig", {{"path", rig_file.file}, {"rig", rig_file.toJson()}});
  if (!rig_file.find(dev::DeviceKind::Stage))
    throw InputError(rig_file.file, "/devices", "the rig has no stage; a mosaic moves the sample under the camera with the stage's X and Y axes");

  capture::PreparedCapture pc = capture::openCaptureRig(rig_file, o_.time_scale);
  struct Closer {
    capture::PreparedCapture& pc;
    ~Closer() { capture::closeRig(pc.devices); }
  } closer{pc};
  dev::Stage& stage = *pc.devices.stage;
  checkTravel(m, &stage, rig_file.file);

  // The plan's field and pitch are the camera's (the canvas and the neighbours' overlaps use them).
  const PlanOptions& po = m.planOptions();
  const int cam_w = int(pc.devices.camera->propertyValue(dev::Camera::kWidth, 0).toLongLong());
  const int cam_h = int(pc.devices.camera->propertyValue(dev::Camera::kHeight, 0).toLongLong());
  if (cam_w != po.field_w || cam_h != po.field_h)
    throw InputError(m.dir() / "mosaic.json", "/plan/field_px",
                     "the plan's field is " + std::to_string(po.field_w) + " x " + std::to_string(po.field_h) + " px but the camera gives " +
                         std::to_string(cam_w) + " x " + std::to_string(cam_h) + " px; plan the mosaic for this camera");
  if (pc.sim) {
    const double p = pc.sim->sceneOptions().pixel_pitch_um;
    if (std::abs(p - po.pitch_um) > 1e-3 * po.pitch_um)
      throw InputError(m.dir() / "mosaic.json", "/plan/pitch_um",
                       "the plan's pitch is " + std::to_string(po.pitch_um) + " um/px but the simulated camera's is " + std::to_string(p));
  }
  auto* sim_stage = dynamic_cast<dev::SimStage*>(&stage);
  if (pc.sim) {
    // The simulated object lies on the planned region as `mosaic simulate` puts it: as large as the
    // canvas's longer side, object pixel (0,0) at canvas pixel (0,0).
    const CanvasGeometry cg = m.canvas();
    const int N = std::max(cg.width, cg.height);
    pc.sim->placeObject(N, po.pitch_um * (0.5 * N + cg.min_x_px) / 1000.0, -po.pitch_um * (0.5 * N + cg.min_y_px) / 1000.0);
  }

  MosaicReport rep;
  const std::vector<Tile>& tiles = m.tiles();
  rep.tiles_total = int(tiles.size());
  int done = 0;
  for (const Tile& t : tiles)
    if (complete(m.tileState(t))) ++done;
  rep.tiles_skipped = done;
  MosaicProgress prog;
  prog.tiles_total = rep.tiles_total;
  prog.tiles_done = done;
  auto report = [&](int index, const std::string& id, const std::string& step) {
    prog.tile_index = index;
    prog.tile = id;
    prog.step = step;
    prog.tiles_done = done;
    prog.elapsed_s = since(t_run);
    if (rep.tiles_captured > 0) {
      prog.seconds_per_tile = prog.elapsed_s / rep.tiles_captured;
      prog.eta_s = prog.seconds_per_tile * (rep.tiles_total - done);
    }
    prog.paused = paused_;
    if (obs_) obs_->progress(prog);
  };
  auto checkCancel = [&] {
    if (cancel_requested_ || (o_.cancel && o_.cancel->cancelled())) throw Cancelled();
  };
  auto waitWhilePaused = [&] {
    if (!pause_requested_) return;
    paused_ = true;
    if (obs_) obs_->paused("");
    while (pause_requested_ && !cancel_requested_ && !(o_.cancel && o_.cancel->cancelled())) {
      dev::waitUntil([] { return false; }, 50);
    }
    paused_ = false;
    if (obs_) obs_->resumed();
  };
  auto failTile = [&](const Tile& t, int index, const std::string& reason, bool io) {
    m.appendJournal("tile_failed", t.id, {{"reason", reason}});
    if (obs_) obs_->tileState(index, t.id, TileState::Failed);
    throw MosaicStopped(t.id, reason, io);
  };

  for (size_t i = 0; i < tiles.size(); ++i) {
    const Tile& t = tiles[i];
    const int index = int(i);
    const TileStatus st = m.tileStatus(t);
    if (complete(st.state)) continue;
    if (st.state == TileState::Invalid)
      throw InputError(m.tileSessionPath(t.id) / "session.json", {},
                       "tile " + t.id + "'s session does not open (" + st.detail + "); move it away to capture the tile again");
    checkCancel();
    waitWhilePaused();
    const auto t_tile = Clock::now();
    prog.capture = {};
    prog.pause_reason.clear();

    // XY: one axis after the other, each move waited for.
    report(index, t.id, "moving");
    const auto t_move = Clock::now();
    try {
      dev::moveAbsoluteSync(stage, dev::Axis::X, t.x_mm * 1000.0, o_.move_timeout_ms);
      dev::moveAbsoluteSync(stage, dev::Axis::Y, t.y_mm * 1000.0, o_.move_timeout_ms);
    } catch (const dev::DeviceFailure& e) {
      failTile(t, index, "the stage did not reach the tile: " + std::string(e.what()), false);
    }
    rep.move_s += since(t_move);
    checkCancel();

    // Focus: a resumed tile keeps the Z its frames were taken at.
    const bool resumed = fs::exists(m.tileSessionPath(t.id) / "session.json");
    std::optional<double> z = resumed ? journalledZ(m, t.id) : std::nullopt;
    int af_frames = 0;
    if (!z && po.focus.mode == FocusSpec::Mode::Autofocus) {
      report(index, t.id, "focusing");
      const auto t_focus = Clock::now();
      focus::AutofocusOptions afo = o_.autofocus;
      afo.start_um = t.z_um;
      afo.cancel = o_.cancel;
      try {
        const focus::AutofocusResult af = focus::autofocus(pc.devices, afo, pc.sim);
        z = af.z_um;
        af_frames = af.frames;
      } catch (const dev::DeviceFailure& e) {
        failTile(t, index, "autofocus failed: " + std::string(e.what()), false);
      }
      rep.focus_s += since(t_focus);
      rep.autofocus_frames += af_frames;
    }
    if (!z) z = t.z_um;

    Json started = {{"x_mm", t.x_mm}, {"y_mm", t.y_mm}, {"z_um", *z}, {"focus", focusModeName(po.focus.mode)},
                    {"resumed", resumed}, {"index", index}};
    if (af_frames > 0) started["autofocus_frames"] = af_frames;
    m.appendJournal("tile_started", t.id, started);
    if (obs_) obs_->tileState(index, t.id, st.state);

    // The tile's session: new, or the interrupted one.
    const fs::path tdir = m.tileSessionPath(t.id);
    if (resumed) {
      capture::openCaptureSession(pc, tdir);
    } else {
      capture::CaptureRequest req;
      req.out = tdir;
      req.plan = o_.plan;
      req.name = (o_.name.empty() ? std::string("mosaic") : o_.name) + " " + t.id;
      req.description = "tile " + t.id + " of the mosaic " + m.dir().filename().string() + " at x = " + mm(t.x_mm) +
                        " mm, y = " + mm(t.y_mm) + " mm";
      req.time_scale = o_.time_scale;
      capture::createCaptureSession(pc, req);
    }
    const SessionLock session_lock = pc.session->lockForWriting("mosaic capture");

    // The capture, with the tile's Z; its progress and pauses go to the mosaic's observer.
    struct Forward : capture::CaptureObserver {
      std::function<void(const capture::CaptureProgress&)> fn;
      MosaicObserver* obs = nullptr;
      void progress(const capture::CaptureProgress& p) override { fn(p); }
      void paused(const std::string& r) override {
        if (obs) obs->paused(r);
      }
      void resumed() override {
        if (obs) obs->resumed();
      }
    } fw;
    fw.obs = obs_;
    fw.fn = [&](const capture::CaptureProgress& p) {
      prog.capture = p;
      prog.pause_reason = p.pause_reason;
      report(index, t.id, "capturing");
      prog.paused = p.paused;
    };
    capture::EngineOptions eo = o_.engine;
    eo.z_um = *z;
    eo.cancel = o_.cancel;
    capture::CaptureReport cr;
    report(index, t.id, "capturing");
    const auto t_capture = Clock::now();
    {
      capture::CaptureEngine engine(pc.devices, *pc.session, eo, &fw, pc.sim);
      {
        std::lock_guard lock(engine_m_);
        engine_ = &engine;
        if (pause_requested_) engine.pause();
        if (cancel_requested_) engine.cancel();
      }
      struct Clear {
        MosaicCapture* self;
        ~Clear() {
          std::lock_guard lock(self->engine_m_);
          self->engine_ = nullptr;
        }
      } clear{this};
      try {
        cr = engine.run();
      } catch (const capture::CaptureStopped& e) {
        failTile(t, index, e.what(), e.kind() == capture::CaptureStopped::Kind::Io);
      } catch (const dev::DeviceFailure& e) {
        failTile(t, index, e.what(), false);
      } catch (const IoError& e) {
        failTile(t, index, e.what(), true);
      }
    }
    rep.capture_s += since(t_capture);
    rep.frames_written += cr.frames_written;
    rep.frames_reused += cr.frames_reused;
    rep.conditions_captured += cr.conditions_captured;
    rep.conditions_skipped += cr.conditions_skipped;

    // The rig and calibration every tile shares.
    const Json identity = calibrationIdentity(Session::open(tdir, Session::Mode::ReadOnly));  // as the stitch reads it
    if (!m.calibration().is_object() || m.calibration().empty()) {
      m.setCalibration(identity);
    } else if (const std::string diff = identityDifference(m.calibration(), identity); !diff.empty()) {
      failTile(t, index, "tile " + t.id + " was captured with another rig or calibration than the mosaic's: " + diff, false);
    }

    Json captured = {{"wall_s", since(t_tile)}, {"frames_written", cr.frames_written}, {"frames_reused", cr.frames_reused},
                     {"z_um", *z}, {"resumed", resumed}};
    if (pc.sim && sim_stage) {
      // The truth of the tile's position: where the stage really was, and the window it showed.
      const auto [xt, yt] = pc.sim->xy_um();
      const cv::Point2d origin = pc.sim->windowOrigin();
      const Json truth = {{"planned_mm", {t.x_mm, t.y_mm}},
                          {"true_mm", {xt / 1000.0, yt / 1000.0}},
                          {"error_um", {xt - t.x_mm * 1000.0, yt - t.y_mm * 1000.0}},
                          {"pitch_um", po.pitch_um},
                          {"object_px", pc.sim->sceneOptions().object_px},
                          {"origin_px", {origin.x, origin.y}}};
      writeFileAtomic(tdir / "ground_truth" / "stage.json", truth.dump(2) + "\n");
      captured["true_mm"] = truth["true_mm"];
    }
    m.appendJournal("tile_captured", t.id, captured);
    ++done;
    ++rep.tiles_captured;
    if (resumed) ++rep.tiles_resumed;
    rep.tiles.push_back({{"id", t.id}, {"x_mm", t.x_mm}, {"y_mm", t.y_mm}, {"z_um", *z}, {"wall_s", since(t_tile)},
                         {"frames_written", cr.frames_written}, {"frames_reused", cr.frames_reused}, {"resumed", resumed}});
    if (obs_) obs_->tileState(index, t.id, TileState::Captured);
    report(index, t.id, "done");
  }

  rep.wall_s = since(t_run);
  if (pc.sim && sim_stage && rep.tiles_captured > 0) rep.ground_truth = writeMosaicTruth(m, *pc.sim);
  m.addHistory("mosaic capture", {{"rig_file", rig_file.file}, {"plan", o_.plan}, {"time_scale", o_.time_scale},
                                  {"engine", capture::engineOptionsToJson(o_.engine)}, {"report", rep.toJson()}});
  return rep;
}

}  // namespace md::mosaic
