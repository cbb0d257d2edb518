// `microdome mosaic capture`: captures every planned tile of a mosaic that is not complete, each as
// its own session through the capture engine (devices/mosaic's MosaicCapture, docs/capture.md
// "Mosaic capture"); --resume continues an interrupted mosaic at the tile and frame where it stopped.
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "qt_app.hpp"
#include "core/util/error.hpp"
#include "devices/capture/capture_options.hpp"
#include "devices/mosaic/mosaic_capture.hpp"

namespace md::cli {
namespace {

std::string usageText() {
  return "usage: microdome mosaic capture M --rig RIG.json [--resume] [options]\n"
         "  M                      the mosaic folder (made by `microdome mosaic plan`)\n"
         "  --rig RIG.json         the rig file (default: the rig the mosaic was captured with, recorded in\n"
         "                         mosaic.json, else the simulated rig or $MICRODOME_RIG); its stage needs X and Y\n"
         "  --resume               continue a mosaic with tiles begun or failed (without it such a mosaic is refused)\n"
         "  --plan standard|FILE   each tile's capture plan (default: the standard plan)\n"
         "  --time-scale F         simulated rig: every device wait times F (default 1; 0 = none)\n"
         "  --move-timeout-ms N    an XY move not finished by then fails the tile (default 60000)\n"
         "  --name N               the sample's name (each tile's session: \"N r00c01\")\n"
         "  --json                 print the report as JSON on stdout\n"
         "Capture engine options, applied to every tile:\n" +
         capture::engineOptionsUsage() +
         "Progress and the ETA go to stderr. Ctrl-C stops at the next frame and leaves the mosaic resumable (exit 130).\n"
         "Exit 3: bad mosaic, rig or plan (a tile beyond the stage's travel, a stage without X and Y); 4: the disk;\n"
         "5: a device (the tile is marked failed; --resume continues there).\n";
}

class StderrObserver : public mosaic::MosaicObserver {
public:
  void progress(const mosaic::MosaicProgress& p) override {
    const auto now = std::chrono::steady_clock::now();
    const bool milestone = p.step != last_step_ || p.tile != last_tile_;
    if (!milestone && now - last_ < std::chrono::milliseconds(1000)) return;
    last_ = now;
    last_step_ = p.step;
    last_tile_ = p.tile;
    std::ostringstream s;
    s << "mosaic: [" << std::setw(3) << int(std::floor(100.0 * p.tiles_done / std::max(1, p.tiles_total))) << "%] "
      << p.tiles_done << " of " << p.tiles_total << " tiles";
    if (!p.tile.empty()) s << ", tile " << p.tile << " (" << p.tile_index + 1 << ") " << p.step;
    if (p.step == "capturing" && p.capture.conditions_total > 0)
      s << " " << p.capture.conditions_done << "/" << p.capture.conditions_total << " conditions";
    if (p.eta_s >= 0) s << ", ETA " << std::fixed << std::setprecision(0) << p.eta_s << " s";
    if (p.paused) s << " (paused" << (p.pause_reason.empty() ? "" : ": " + p.pause_reason) << ")";
    std::cerr << s.str() << "\n";
  }
  void paused(const std::string& reason) override { std::cerr << "mosaic: paused" << (reason.empty() ? "" : ": " + reason) << "\n"; }
  void resumed() override { std::cerr << "mosaic: resumed\n"; }

private:
  std::chrono::steady_clock::time_point last_{};
  std::string last_step_, last_tile_;
};

int runMosaicCapture(const std::vector<std::string>& argv) {
  std::vector<std::string> flags{"json", "resume"};
  std::vector<std::string> known{"rig", "resume", "plan", "time-scale", "move-timeout-ms", "name", "json"};
  for (const auto& spec : capture::engineOptionSpecs()) {
    known.push_back(spec.name);
    if (spec.type == capture::OptionSpec::Type::Flag) flags.push_back(spec.name);
  }
  const Args args(argv, flags);
  args.allowOnly(known);
  if (args.positional().size() != 1) throw UsageError("give one mosaic folder");
  const std::filesystem::path dir = args.positional()[0];

  mosaic::MosaicCaptureOptions o;
  o.rig_file = args.get("rig", "");
  o.plan = args.get("plan", "standard");
  o.name = args.get("name", "");
  o.time_scale = args.number("time-scale", 1.0);
  if (!(o.time_scale >= 0 && o.time_scale <= 1000)) throw UsageError("--time-scale must be 0 .. 1000");
  o.move_timeout_ms = int(args.integer("move-timeout-ms", o.move_timeout_ms));
  if (o.move_timeout_ms < 100) throw UsageError("--move-timeout-ms must be at least 100");
  try {
    for (const auto& spec : capture::engineOptionSpecs())
      if (args.has(spec.name))
        capture::setEngineOption(o.engine, spec, spec.type == capture::OptionSpec::Type::Flag ? "1" : args.get(spec.name));
    o.engine.validate();
  } catch (const InputError& e) {
    throw UsageError("--" + e.field() + " " + e.reason());
  }
  o.cancel = &interruptToken();

  // Without --resume a mosaic with begun tiles is refused: say so before opening the rig.
  {
    const mosaic::Mosaic m = mosaic::Mosaic::open(dir, mosaic::Mosaic::Mode::ReadOnly);
    int begun = 0, complete = 0;
    for (const auto& s : m.status()) {
      if (s.state == mosaic::TileState::Partial || s.state == mosaic::TileState::Failed) ++begun;
      if (s.state == mosaic::TileState::Captured || s.state == mosaic::TileState::Fitted) ++complete;
    }
    if ((begun > 0 || complete > 0) && !args.has("resume"))
      throw InputError(dir.string(), {}, std::to_string(complete) + " tiles are captured and " + std::to_string(begun) +
                                             " begun; continue with --resume");
    std::cerr << "mosaic capture: " << m.tiles().size() << " tiles into " << dir.string();
    if (complete + begun > 0) std::cerr << " (" << complete << " captured, " << begun << " to resume)";
    std::cerr << "\n";
  }

  ensureApp();
  StderrObserver obs;
  mosaic::MosaicCapture mc(dir, o, &obs);
  mosaic::MosaicReport r;
  auto stopped = [&](const std::string& why, int code) {
    std::cerr << "microdome mosaic capture: " << why << "\n  the mosaic is resumable: microdome mosaic capture "
              << dir.string() << " --resume" << (o.rig_file.empty() ? "" : " --rig " + o.rig_file.string()) << "\n";
    return code;
  };
  try {
    r = mc.run();
  } catch (const Cancelled&) {
    return stopped("cancelled", kCancelled);
  } catch (const mosaic::MosaicStopped& e) {
    return stopped(std::string("stopped at tile ") + e.tile() + ": " + e.reason(), e.io() ? kIo : kDevice);
  }
  std::cerr << std::fixed << std::setprecision(1) << "mosaic capture: " << r.tiles_captured << " tiles captured ("
            << r.tiles_skipped << " already done, " << r.tiles_resumed << " resumed), " << r.frames_written
            << " frames in " << r.wall_s << " s (moves " << r.move_s << " s, focus " << r.focus_s << " s, capture "
            << r.capture_s << " s)" << (r.ground_truth ? "; ground truth written" : "") << "\n";
  if (args.has("json")) std::cout << r.toJson().dump(2) << "\n";
  else std::cout << dir.string() << "\n";
  return kOk;
}

const Registrar reg({"mosaic capture", "capture a mosaic's tiles on a rig's XY stage, each as a session (or resume)", usageText(),
                     runMosaicCapture});
}  // namespace
}  // namespace md::cli
