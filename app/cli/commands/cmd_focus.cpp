// `microdome focus auto|stack|fuse`: autofocus on a rig's Z stage, focus stacks (with the simulated
// rig's truth) and all-in-focus fusion with a depth map (docs/focus.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "qt_app.hpp"
#include "core/focus/fusion.hpp"
#include "core/focus/stack_file.hpp"
#include "core/image/exr_io.hpp"
#include "core/util/error.hpp"
#include "devices/api/sync.hpp"
#include "devices/capture/capture_setup.hpp"
#include "devices/focus/focus_control.hpp"
#include "devices/sim/sim_world.hpp"

namespace md::cli {
namespace {

namespace fs = std::filesystem;
using namespace md::focus;

double peakRssMb() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  double kb = 0;
  if (!f) return 0;
  char line[256];
  while (std::fgets(line, sizeof line, f))
    if (std::sscanf(line, "VmHWM: %lf kB", &kb) == 1) break;
  std::fclose(f);
  return kb / 1024.0;
}

// Opens the rig's devices (camera and stage needed; the dome when there is one).
struct FocusRig {
  dev::RigDevices devices;
  dev::SimWorld* sim = nullptr;
  FocusRig(const std::string& rig_arg, double time_scale) {
    ensureApp();
    dev::registerBuiltinDrivers();
    const fs::path path = rig_arg.empty() ? dev::defaultRigPath() : fs::path(rig_arg);
    const dev::RigFile rf = dev::RigFile::load(path);
    if (!rf.find(dev::DeviceKind::Camera)) throw InputError(path.string(), "/devices", "the rig has no camera");
    if (!rf.find(dev::DeviceKind::Stage)) throw InputError(path.string(), "/devices", "the rig has no stage");
    devices = dev::createRig(rf);
    sim = capture::simulatedWorld(devices);
    if (sim) sim->setTimeScale(time_scale);
    try {
      for (dev::Device* d : devices.all())
        if (d) dev::openSync(*d, 15000);
    } catch (...) {
      capture::closeRig(devices);
      throw;
    }
  }
  ~FocusRig() { capture::closeRig(devices); }
};

double timeScale(const Args& a) {
  const double s = a.number("time-scale", 1.0);
  if (!(s >= 0 && s <= 1000)) throw UsageError("--time-scale must be 0 .. 1000");
  return s;
}

Lighting lighting(const Args& a) { return *parseLighting(a.oneOf("lighting", {"all", "oblique"}, "all")); }

const char* kAutoUsage =
    "usage: microdome focus auto [--rig R] [--roi X,Y,W,H] [--measure tenengrad|laplacian|brenner] [options]\n"
    "  --rig R            the rig file (default: the simulated rig, $MICRODOME_RIG)\n"
    "  --roi X,Y,W,H      the region the focus measure looks at (default: the whole frame)\n"
    "  --measure M        brenner (default, chosen by measurement: docs/focus.md), tenengrad or laplacian\n"
    "  --start-um Z       start here (default: where the stage is); the focus is searched within +-range\n"
    "  --range-um R       default 500\n"
    "  --max-frames N     default 25\n"
    "  --dof-um D         the depth of field (default: the simulated scene's, else 50)\n"
    "  --lighting all|oblique   every LED (default) or the oblique ring that puts no glint into the camera\n"
    "  --time-scale F     simulated rig: device waits times F (0 = none)\n"
    "  --json             print the result (Z, frames, the measured curve) as JSON\n"
    "The stage is left at the focus. Exit 3: bad rig or a start beyond the stage's limits; 5: a device failed.\n";

int runAuto(const std::vector<std::string>& argv) {
  const Args args(argv, {"json"});
  args.allowOnly({"rig", "roi", "measure", "start-um", "range-um", "max-frames", "dof-um", "lighting", "time-scale", "json"});
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  AutofocusOptions o;
  o.measure = *parseMeasure(args.oneOf("measure", {"tenengrad", "laplacian", "brenner"}, measureName(kDefaultMeasure)));
  o.roi = args.rect("roi", o.roi, 8);
  if (args.has("start-um")) o.start_um = args.number("start-um", 0);
  o.range_um = args.number("range-um", o.range_um);
  o.max_frames = int(args.integer("max-frames", o.max_frames));
  o.depth_of_field_um = args.number("dof-um", 0);
  o.lighting = lighting(args);
  o.cancel = &interruptToken();
  try {
    o.validate();
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
  FocusRig rig(args.get("rig", ""), timeScale(args));
  const AutofocusResult r = autofocus(rig.devices, o, rig.sim);
  Json doc = r.toJson();
  if (rig.sim) {
    doc["sim"] = Json{{"focus_z_um", rig.sim->sceneOptions().focus_z_um}, {"error_um", r.z_um - rig.sim->sceneOptions().focus_z_um}};
  }
  std::cerr << "focus: z = " << r.z_um << " um after " << r.frames << " frames (" << r.measure << ", " << r.wall_s << " s)\n";
  if (args.has("json")) std::cout << doc.dump(2) << "\n";
  else std::cout << r.z_um << "\n";
  return kOk;
}

const char* kStackUsage =
    "usage: microdome focus stack --rig R --from-um A --to-um B [--step-um S] --out DIR [options]\n"
    "  --from-um A, --to-um B   the stage Z range (both ends inside the stage's limits)\n"
    "  --step-um S        default: half the depth of field (the simulated scene's, or --dof-um, else 50 um)\n"
    "  --out DIR          a new folder: frames/slice_NNN.png and stack.json (Z of each frame); on the simulated\n"
    "                     rig also truth/ (the all-in-focus render, the in-focus Z and the height per pixel)\n"
    "  --exposure-us E    default: metered at the middle of the range\n"
    "  --lighting all|oblique,  --dof-um D,  --time-scale F (simulated rig; 0 = no waits),  --json\n"
    "Exit 3: a Z beyond the stage's limits or an existing folder; 4: disk; 5: a device failed.\n";

int runStack(const std::vector<std::string>& argv) {
  const Args args(argv, {"json", "no-truth"});
  args.allowOnly({"rig", "from-um", "to-um", "step-um", "out", "exposure-us", "lighting", "dof-um", "time-scale", "json", "no-truth"});
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  StackOptions o;
  o.from_um = std::stod(args.require("from-um"));
  o.to_um = std::stod(args.require("to-um"));
  o.step_um = args.number("step-um", 0);
  o.out = args.require("out");
  if (args.has("exposure-us")) o.exposure_us = args.number("exposure-us", 0);
  o.depth_of_field_um = args.number("dof-um", 0);
  o.lighting = lighting(args);
  o.truth = !args.has("no-truth");
  o.cancel = &interruptToken();
  try {
    o.validate();
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
  FocusRig rig(args.get("rig", ""), timeScale(args));
  o.progress = [](double f, const std::string& t) { std::cerr << "focus stack: " << int(std::round(100 * f)) << " % " << t << "\n"; };
  const StackReport r = captureStack(rig.devices, o, rig.sim);
  if (args.has("json")) std::cout << r.toJson().dump(2) << "\n";
  else std::cout << r.dir.string() << "\n";
  return kOk;
}

const char* kFuseUsage =
    "usage: microdome focus fuse (DIR | IMAGES...) --out F.png|tif|exr [--depth D.exr] [--json]\n"
    "  DIR                a focus stack folder (stack.json gives each frame's Z; the depth is then in um)\n"
    "  IMAGES...          two or more images (8-bit JPEG, 16-bit PNG/TIFF, EXR); the depth is then a slice index\n"
    "  --out F            the all-in-focus image (.png, .tif, .exr)\n"
    "  --depth D.exr      the depth map; its confidence goes to D_confidence.exr\n"
    "  --no-align         the slices are registered already\n"
    "  --reference K      align to slice K (Z order; default the middle one)\n"
    "  --tile-rows N      rows per band (default about a megapixel per band)\n"
    "  --json             timings, peak memory, alignment; for a simulated stack truth.psnr_db (against the\n"
    "                     all-in-focus render) and truth.depth_rmse_um\n"
    "Exit 3: unreadable or mismatched images, a repeated Z, a single image, not enough overlap to align.\n";

int runFuse(const std::vector<std::string>& argv) {
  const auto t0 = std::chrono::steady_clock::now();
  const Args args(argv, {"json", "no-align"});
  args.allowOnly({"out", "depth", "json", "no-align", "reference", "tile-rows", "levels"});
  const fs::path out = args.require("out");
  if (args.positional().empty()) throw UsageError("give a focus stack folder or two or more images");
  FuseOptions o;
  o.align = !args.has("no-align");
  o.reference = int(args.integer("reference", -1));
  o.tile_rows = int(args.integer("tile-rows", 0));
  o.levels = int(args.integer("levels", 0));
  o.cancel = &interruptToken();
  std::vector<fs::path> files;
  std::vector<double> z;
  std::optional<StackFile> stack;
  fs::path dir;
  if (args.positional().size() == 1 && fs::is_directory(args.positional()[0])) {
    dir = args.positional()[0];
    stack = StackFile::load(dir);
    for (const auto& f : stack->frames) files.push_back(dir / f.file), z.push_back(f.z_um);
  } else {
    for (const auto& p : args.positional()) files.push_back(p);
  }
  const FuseResult r = fuseFiles(files, z, o);
  const auto tw = std::chrono::steady_clock::now();
  writeFused(out, r);
  if (args.has("depth")) {
    const fs::path d = args.get("depth");
    ExrWriteOptions eo;
    eo.half = false;
    writeExr(d, r.depth_um, eo);
    writeExr(d.parent_path() / (d.stem().string() + "_confidence.exr"), r.confidence, eo);
  }
  const double write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tw).count();
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Json doc = {{"slices", int(files.size())}, {"width", r.image.cols}, {"height", r.image.rows}, {"out", out.string()},
              {"levels", r.levels}, {"tiles", r.tiles}, {"tile_rows", r.tile_rows}, {"reference", r.reference},
              {"timings", {{"read_s", r.read_s}, {"align_s", r.align_s}, {"fuse_s", r.fuse_s}, {"write_s", write_s}, {"total_s", total_s}}},
              {"memory", {{"peak_rss_mb", peakRssMb()}}}};
  Json al = Json::array();
  for (size_t i = 0; i < r.alignment.size(); ++i)
    al.push_back({{"slice", r.names[i]}, {"z", r.z_um[i]}, {"scale", r.alignment[i].scale}, {"dx_px", r.alignment[i].dx_px},
                  {"dy_px", r.alignment[i].dy_px}, {"correlation", r.alignment[i].correlation}, {"identity", r.alignment[i].identity}});
  doc["alignment"] = al;
  if (stack && stack->truth_all_in_focus && stack->truth_focus_z) {
    const cv::Mat truth = readExr(dir / *stack->truth_all_in_focus);
    const cv::Mat fz = readExr(dir / *stack->truth_focus_z);
    Json t = Json::object();
    if (truth.size() == r.image.size() && truth.type() == r.image.type()) t["psnr_db"] = psnrDb(truth, r.image);
    if (fz.size() == r.depth_um.size()) {
      cv::Mat e = r.depth_um - fz;
      e = e.mul(e);
      t["depth_rmse_um"] = std::sqrt(cv::mean(e)[0]);
      cv::Mat conf = r.confidence >= 0.5;
      if (cv::countNonZero(conf) > 0) t["depth_rmse_confident_um"] = std::sqrt(cv::mean(e, conf)[0]);
      t["confident_fraction"] = double(cv::countNonZero(conf)) / double(conf.total());
    }
    doc["truth"] = t;
  }
  std::cerr << "focus fuse: " << files.size() << " slices " << r.image.cols << " x " << r.image.rows << " in " << total_s << " s (read "
            << r.read_s << ", align " << r.align_s << ", fuse " << r.fuse_s << ", write " << write_s << "), peak " << peakRssMb() << " MB\n";
  if (args.has("json")) std::cout << doc.dump(2) << "\n";
  else std::cout << out.string() << "\n";
  return kOk;
}

const Registrar reg_auto({"focus auto", "autofocus: a coarse-to-fine search over the stage's Z", kAutoUsage, runAuto});
const Registrar reg_stack({"focus stack", "take a focus stack (frames and their Z) over a Z range", kStackUsage, runStack});
const Registrar reg_fuse({"focus fuse", "fuse a focus stack into an all-in-focus image and a depth map", kFuseUsage, runFuse});

}  // namespace
}  // namespace md::cli
