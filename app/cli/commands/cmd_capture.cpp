// `microdome capture`: runs a capture plan on a rig through the capture engine (devices/capture,
// docs/capture.md), or resumes an interrupted capture from its journal.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "qt_app.hpp"
#include "core/util/error.hpp"
#include "devices/capture/capture_engine.hpp"
#include "devices/capture/capture_options.hpp"
#include "devices/capture/capture_setup.hpp"
#include "devices/sim/sim_world.hpp"

namespace md::cli {
namespace {

std::string usageText() {
  return "usage: microdome capture --rig RIG.json --out S [options]\n"
         "       microdome capture --resume S [--time-scale F] [options]\n"
         "  --rig RIG.json         the rig file (default: the simulated rig, $MICRODOME_RIG)\n"
         "  --out S                the session folder to create (refused if it holds files)\n"
         "  --plan standard|FILE   the capture plan: the standard plan (default) or a plan JSON file\n"
         "  --resume S             continue an interrupted capture from its journal\n"
         "  --time-scale F         simulated rig: every device wait times F (default 1 = real timing; 0 = none)\n"
         "  --roi X,Y,W,H          the region the adaptive exposure meters (default: the whole frame)\n"
         "  --name N               the sample's name;  --description TEXT  its description\n"
         "  --z-um Z               move the stage to Z before the first frame\n"
         "  --json                 print the capture's report as JSON on stdout\n" +
         capture::engineOptionsUsage() +
         "Progress and the ETA go to stderr. Ctrl-C stops at the next frame and leaves the capture resumable\n"
         "(exit 130). Exit 3: bad rig, plan or folder; 4: a missing file, the disk or the folder; 5: a device.\n";
}

// Progress lines on stderr, at most two a second, and every pause.
class StderrObserver : public capture::CaptureObserver {
public:
  void progress(const capture::CaptureProgress& p) override {
    const auto now = std::chrono::steady_clock::now();
    if (!p.paused && now - last_ < std::chrono::milliseconds(500) && p.conditions_done < p.conditions_total) return;
    last_ = now;
    std::ostringstream s;
    s << "capture: [" << std::setw(3) << int(std::floor(100.0 * p.conditions_done / std::max(1, p.conditions_total))) << "%] "
      << p.conditions_done << " of " << p.conditions_total << " conditions";
    if (!p.condition.empty()) s << ", " << p.condition;
    if (p.seconds_per_frame > 0) s << ", " << std::fixed << std::setprecision(2) << p.seconds_per_frame << " s/frame";
    if (p.eta_s >= 0) s << ", ETA " << formatSeconds(p.eta_s);
    if (p.paused) s << " (paused" << (p.pause_reason.empty() ? "" : ": " + p.pause_reason) << ")";
    std::cerr << s.str() << "\n";
  }
  void paused(const std::string& reason) override {
    std::cerr << "capture: paused" << (reason.empty() ? "" : ": " + reason) << "\n";
  }
  void resumed() override { std::cerr << "capture: resumed\n"; }

  static std::string formatSeconds(double s) {
    std::ostringstream o;
    if (s < 90) o << int(std::round(s)) << " s";
    else if (s < 5400) o << int(std::round(s / 60)) << " min";
    else o << std::fixed << std::setprecision(1) << s / 3600 << " h";
    return o.str();
  }

private:
  std::chrono::steady_clock::time_point last_{};
};

int runCapture(const std::vector<std::string>& argv) {
  std::vector<std::string> flags{"json"}, known{"rig", "out", "plan", "resume", "time-scale", "roi", "name", "description", "z-um", "json"};
  for (const auto& spec : capture::engineOptionSpecs()) {
    known.push_back(spec.name);
    if (spec.type == capture::OptionSpec::Type::Flag) flags.push_back(spec.name);
  }
  const Args args(argv, flags);
  args.allowOnly(known);
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  const bool resume = args.has("resume");
  if (resume && (args.has("out") || args.has("rig") || args.has("plan")))
    throw UsageError("--resume takes the rig and the plan from the session; give no --out, --rig or --plan");
  if (!resume && !args.has("out")) throw UsageError("give --out S (a new session folder) or --resume S");
  const double scale = args.number("time-scale", 1.0);
  if (!(scale >= 0 && scale <= 1000)) throw UsageError("--time-scale must be 0 .. 1000");

  capture::EngineOptions eo;
  try {
    for (const auto& spec : capture::engineOptionSpecs())
      if (args.has(spec.name))
        capture::setEngineOption(eo, spec, spec.type == capture::OptionSpec::Type::Flag ? "1" : args.get(spec.name));
  } catch (const InputError& e) {
    throw UsageError("--" + e.field() + " " + e.reason());
  }
  eo.roi = args.rect("roi", eo.roi);
  if (args.has("z-um")) {
    eo.z_um = args.number("z-um", 0);
    if (!std::isfinite(*eo.z_um)) throw UsageError("--z-um must be a number (micrometres)");
  }
  eo.cancel = &interruptToken();
  try {
    eo.validate();
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }

  ensureApp();
  capture::PreparedCapture pc;
  if (resume) {
    pc = capture::prepareResume(args.get("resume"), scale);
  } else {
    capture::CaptureRequest req;
    req.rig_file = args.get("rig", "");
    req.out = args.get("out");
    req.plan = args.get("plan", "standard");
    req.name = args.get("name", "");
    req.description = args.get("description", "");
    req.time_scale = scale;
    pc = capture::prepareCapture(req);
  }
  const std::string dir = pc.session->dir().string();
  // A resumed capture writes into an existing session; a new one holds its session too.
  const SessionLock lock = pc.session->lockForWriting("capture");
  std::cerr << "capture: " << pc.session->plan().conditions.size() << " conditions into " << dir
            << (pc.resumed ? " (resumed: " + std::to_string(capture::CaptureEngine::completedConditions(*pc.session)) + " done)" : "")
            << "\n";
  StderrObserver obs;
  capture::CaptureEngine engine(pc.devices, *pc.session, eo, &obs, pc.sim);
  auto stopped = [&](const std::string& why, int code) {
    capture::closeRig(pc.devices);
    std::cerr << "microdome capture: " << why << "\n  the capture is resumable: microdome capture --resume " << dir << "\n";
    return code;
  };
  capture::CaptureReport r;
  try {
    r = engine.run();
  } catch (const Cancelled&) {
    return stopped("cancelled", kCancelled);
  } catch (const capture::CaptureStopped& e) {
    return stopped(std::string("stopped: ") + e.what(), e.kind() == capture::CaptureStopped::Kind::Io ? kIo : kDevice);
  } catch (const dev::DeviceFailure& e) {
    return stopped(std::string("error: ") + e.what(), kDevice);
  } catch (const IoError& e) {
    return stopped(std::string("error: ") + e.what(), kIo);
  }
  capture::closeRig(pc.devices);
  std::cerr << std::fixed << std::setprecision(1) << "capture: " << r.conditions_captured << " conditions captured ("
            << r.conditions_skipped << " already done), " << r.frames_written << " frames written, " << r.frames_reused
            << " reused, " << r.previews << " previews in " << r.wall_s << " s; adaptive exposure "
            << r.adaptive_s << " s of exposure and readout against " << r.fixed_bracket_s << " s for the fixed brackets ("
            << std::setprecision(0) << 100.0 * r.saved_fraction() << " % saved)\n";
  if (args.has("json")) std::cout << r.toJson().dump(2) << "\n";
  else std::cout << dir << "\n";
  return kOk;
}

const Registrar reg({"capture", "capture a session on a rig (or resume one) through the capture engine", usageText(), runCapture});
}  // namespace
}  // namespace md::cli
