// `microdome mosaic plan M`: lays out a mosaic's tiles over a region and writes mosaic.json
// (core/mosaic, docs/mosaic.md).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "core/mosaic/mosaic.hpp"
#include "core/util/error.hpp"
#include "devices/rig/rig_file.hpp"

namespace md::cli {
namespace {

const char* kUsageText =
    "usage: microdome mosaic plan MOSAIC (--rect X0,Y0,X1,Y1 | --polygon \"X,Y;X,Y;...\") [options]\n"
    "  Lays out tiles over the region (mm, the sample frame: x right, y up) and writes MOSAIC/mosaic.json.\n"
    "  A mosaic whose tiles have sessions keeps its plan (refused); one with none is planned again.\n"
    "  --rect X0,Y0,X1,Y1     a rectangle (mm)\n"
    "  --polygon \"X,Y;...\"    a polygon of 3 or more vertices (mm), not self-intersecting\n"
    "  --size W[xH]           tile size in px, the camera's (default 512)\n"
    "  --pitch-um P           pixel pitch on the sample (default 0.62)\n"
    "  --overlap F            fraction of the field shared by neighbours (default 0.2; registration\n"
    "                         needs at least 0.10 and 32 px)\n"
    "  --order serpentine|shortest  visiting order: serpentine rows, or those improved by 2-opt\n"
    "                         on the travel (default shortest)\n"
    "  --focus fixed|map|autofocus  one Z for every tile (--z-um), a focus map through\n"
    "                         --focus-points \"X,Y,Z;...\" (mm, mm, um; 3-5 points: a least-squares\n"
    "                         plane, 2: inverse distance, 6+: thin-plate spline; --focus-method\n"
    "                         plane|idw|tps chooses), or autofocus per tile at capture (from --z-um)\n"
    "  --z-um Z               the fixed Z, or where each autofocus starts (default 0)\n"
    "  --travel-mm X0,X1,Y0,Y1  the stage's XY travel (default -12.5,12.5,-12.5,12.5: a 25 mm\n"
    "                         Zaber stage centred on home)\n"
    "  --rig FILE             take the travel from the rig file's stage (settings x_min_um, x_max_um,\n"
    "                         y_min_um, y_max_um) and the tile size and pitch from its camera\n"
    "                         (settings width, height, pixel_pitch_um, or a simulated camera's\n"
    "                         scene size and pixel_pitch_um) where given; --size and --pitch-um win\n"
    "  --json                 print the plan (tiles in visiting order) as JSON\n";

std::vector<double> numbers(const std::string& opt, const std::string& s, char sep) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, sep)) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (tok.empty() || *end != '\0' || !std::isfinite(x))
      throw UsageError("--" + opt + ": '" + tok + "' is not a number (in '" + s + "')");
    v.push_back(x);
  }
  return v;
}

std::vector<std::vector<double>> groups(const std::string& opt, const std::string& s, size_t each) {
  std::vector<std::vector<double>> out;
  std::stringstream ss(s);
  std::string g;
  int k = 0;
  while (std::getline(ss, g, ';')) {
    ++k;
    if (g.empty()) continue;
    const auto v = numbers(opt, g, ',');
    if (v.size() != each)
      throw UsageError("--" + opt + ": item " + std::to_string(k) + " '" + g + "' needs " + std::to_string(each) + " numbers");
    out.push_back(v);
  }
  return out;
}

std::string f3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

int runPlan(const std::vector<std::string>& argv) {
  const Args a(argv, {"json"});
  a.allowOnly({"rect", "polygon", "size", "pitch-um", "overlap", "order", "focus", "z-um", "focus-points", "focus-method",
               "travel-mm", "rig", "json"});
  if (a.positional().size() != 1) throw UsageError("expected exactly one mosaic folder");
  const std::filesystem::path dir = a.positional()[0];
  mosaic::PlanOptions o;
  if (a.has("rect") == a.has("polygon")) throw UsageError("give the region as --rect X0,Y0,X1,Y1 or --polygon \"X,Y;X,Y;...\"");
  if (a.has("rect")) {
    const auto v = numbers("rect", a.get("rect"), ',');
    if (v.size() != 4) throw UsageError("--rect expects X0,Y0,X1,Y1 (mm)");
    o.region = mosaic::Region::rect(v[0], v[1], v[2], v[3]);
  } else {
    std::vector<cv::Point2d> pts;
    for (const auto& g : groups("polygon", a.get("polygon"), 2)) pts.push_back({g[0], g[1]});
    o.region = mosaic::Region::polygon(std::move(pts));
  }
  if (a.has("rig")) {
    dev::registerBuiltinDrivers();
    const dev::RigFile rig = dev::RigFile::load(a.get("rig"));
    if (const dev::DeviceSpec* st = rig.find(dev::DeviceKind::Stage)) {
      const JsonRef s = st->settingsRef();
      o.travel.x_min_mm = s.numOr("x_min_um", o.travel.x_min_mm * 1000) / 1000;
      o.travel.x_max_mm = s.numOr("x_max_um", o.travel.x_max_mm * 1000) / 1000;
      o.travel.y_min_mm = s.numOr("y_min_um", o.travel.y_min_mm * 1000) / 1000;
      o.travel.y_max_mm = s.numOr("y_max_um", o.travel.y_max_mm * 1000) / 1000;
    }
    if (const dev::DeviceSpec* cam = rig.find(dev::DeviceKind::Camera)) {
      // A camera's own settings (width, height; 0 = the sensor's), or a simulated camera's scene.
      const JsonRef s = cam->settingsRef();
      const int w = int(s.numOr("width", 0)), h = int(s.numOr("height", 0));
      if (w > 0) o.field_w = w;
      if (h > 0) o.field_h = h;
      if (s.has("scene")) {
        const int n = int(s["scene"].numOr("size", 0));
        if (n > 0) o.field_w = o.field_h = n;
        o.pitch_um = s["scene"].numOr("pixel_pitch_um", o.pitch_um);
      }
      o.pitch_um = s.numOr("pixel_pitch_um", o.pitch_um);
    }
  }
  if (a.has("size")) {
    const std::string s = a.get("size");
    const size_t x = s.find('x');
    const auto w = numbers("size", s.substr(0, x), ',');
    const auto h = x == std::string::npos ? w : numbers("size", s.substr(x + 1), ',');
    if (w.size() != 1 || h.size() != 1 || w[0] != std::floor(w[0]) || h[0] != std::floor(h[0]))
      throw UsageError("--size expects W or WxH in whole pixels, got '" + s + "'");
    o.field_w = int(w[0]);
    o.field_h = int(h[0]);
  }
  o.pitch_um = a.number("pitch-um", o.pitch_um);
  o.overlap = a.number("overlap", o.overlap);
  o.order = mosaic::visitOrderFromName(a.oneOf("order", {"serpentine", "shortest"}, "shortest"));
  o.focus.mode = mosaic::focusModeFromName(a.oneOf("focus", {"fixed", "map", "autofocus"}, "fixed"));
  o.focus.z_um = a.number("z-um", 0);
  o.focus.method = a.oneOf("focus-method", {"auto", "plane", "idw", "tps"}, "auto");
  if (a.has("focus-points")) {
    if (o.focus.mode != mosaic::FocusSpec::Mode::Map) throw UsageError("--focus-points belong to --focus map");
    for (const auto& g : groups("focus-points", a.get("focus-points"), 3)) o.focus.points.push_back({g[0], g[1], g[2]});
  }
  if (a.has("travel-mm")) {
    const auto v = numbers("travel-mm", a.get("travel-mm"), ',');
    if (v.size() != 4) throw UsageError("--travel-mm expects X0,X1,Y0,Y1 (mm)");
    o.travel = {v[0], v[1], v[2], v[3]};
  }

  const mosaic::Plan plan = mosaic::makePlan(o);
  const bool existed = mosaic::Mosaic::exists(dir);
  std::optional<mosaic::Mosaic> m;
  if (existed) {
    m.emplace(mosaic::Mosaic::open(dir));
    const auto lock = m->lockForWriting("mosaic plan");
    m->replan(plan);
  } else {
    m.emplace(mosaic::Mosaic::create(dir, plan));
  }
  m->addHistory("mosaic plan", {{"plan", o.toJson()}, {"tiles", plan.tiles.size()}, {"replanned", existed}});
  const mosaic::CanvasGeometry cg = m->canvas();
  if (a.has("json")) {
    Json out = m->document();
    out["canvas_px"] = {cg.width, cg.height};
    std::cout << out.dump(2) << "\n";
    return kOk;
  }
  char line[256];
  std::snprintf(line, sizeof line, "%zu tiles (%d rows x %d columns of %dx%d px), overlap %.1f x %.1f px, canvas %dx%d px\n",
                plan.tiles.size(), plan.rows, plan.cols, o.field_w, o.field_h, o.overlap * o.field_w, o.overlap * o.field_h,
                cg.width, cg.height);
  std::cout << line;
  std::cout << "travel " << f3(plan.travel_mm) << " mm in " << mosaic::visitOrderName(o.order) << " order (serpentine "
            << f3(plan.serpentine_travel_mm) << " mm); focus " << mosaic::focusModeName(o.focus.mode) << "\n"
            << (existed ? "planned again: " : "created: ") << (dir / "mosaic.json").string() << "\n";
  return kOk;
}

const Registrar reg({"mosaic plan", "lay out a mosaic's tiles over a region (mosaic.json)", kUsageText, runPlan});
}  // namespace
}  // namespace md::cli
