// `microdome inspect S --pixel X,Y`: one pixel of a fitted session, light by light - observed and
// predicted radiance, the angles against the fitted normal, held-out / saturated / cast-shadow
// flags and the pixel's error figures (core/evaluation/pixel_inspection.hpp). The studio's Fit
// Inspector shows the same data.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "core/evaluation/pixel_inspection.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace md::cli {
namespace {

const char* kUsageText =
    "usage: microdome inspect SESSION --pixel X,Y [--json] [--csv FILE] [--no-cast-shadows]\n"
    "  --pixel X,Y         the pixel (column, row from the top left) of the fitted maps\n"
    "  --json              print the whole inspection as JSON (docs/evaluation.md) instead of a table\n"
    "  --csv FILE          also write one row per light (angles, observed and predicted RGB, flags)\n"
    "  --no-cast-shadows   do not flag the observations the fitted relief shadows (skips one sweep\n"
    "                      per LED over the relief when the session is loaded)\n"
    "Flags in the table: H held out of the fit, S saturated, C cast shadow (S and C are left out of\n"
    "the pixel's error figures).\n";

std::pair<int, int> parsePixel(const std::string& s) {
  const auto comma = s.find(',');
  const std::string a = s.substr(0, comma), b = comma == std::string::npos ? "" : s.substr(comma + 1);
  char* e1 = nullptr;
  char* e2 = nullptr;
  const long x = std::strtol(a.c_str(), &e1, 10), y = std::strtol(b.c_str(), &e2, 10);
  if (comma == std::string::npos || a.empty() || b.empty() || *e1 || *e2)
    throw UsageError("--pixel expects two integers X,Y, got '" + s + "'");
  return {static_cast<int>(x), static_cast<int>(y)};
}

std::string flags(const eval::LightObservation& ob) {
  std::string f;
  if (ob.heldout) f += 'H';
  if (ob.saturated) f += 'S';
  if (ob.cast_shadow) f += 'C';
  if (!ob.valid) f += 'N';
  return f.empty() ? "-" : f;
}

void writeCsv(const std::string& path, const eval::PixelInspection& p) {
  std::ofstream f(path);
  if (!f) throw IoError(path, "", "cannot open for writing");
  f << "condition,led,theta_i_deg,theta_h_deg,theta_d_deg,observed_r,observed_g,observed_b,predicted_r,predicted_g,"
       "predicted_b,heldout,saturated,cast_shadow\n";
  f.precision(9);
  for (const eval::LightObservation& ob : p.lights)
    f << ob.condition << ',' << ob.led << ',' << ob.theta_i_deg << ',' << ob.theta_h_deg << ',' << ob.theta_d_deg << ','
      << ob.observed.x() << ',' << ob.observed.y() << ',' << ob.observed.z() << ',' << ob.predicted.x() << ','
      << ob.predicted.y() << ',' << ob.predicted.z() << ',' << int(ob.heldout) << ',' << int(ob.saturated) << ','
      << int(ob.cast_shadow) << '\n';
  f.close();
  if (!f) throw IoError(path, "", "write failed (disk full?)");
}

void printTable(const eval::PixelInspection& p) {
  char line[256];
  std::snprintf(line, sizeof line, "pixel (%d, %d)  normal (%.5f, %.5f, %.5f)\n", p.x, p.y, p.normal.x(), p.normal.y(),
                p.normal.z());
  std::cout << line << "weights";
  for (double w : p.weights) {
    std::snprintf(line, sizeof line, " %.5g", w);
    std::cout << line;
  }
  std::cout << "\n";
  auto figures = [&](const char* name, const eval::ErrorFigures& e) {
    std::snprintf(line, sizeof line, "%-8s rmse %.5g DN/s  relative %.4f  (%lld values)\n", name, e.rmse, e.rel, e.values);
    std::cout << line;
  };
  figures("train", p.train);
  figures("heldout", p.heldout);
  std::cout << "left out: " << p.saturated << " saturated, " << p.cast_shadows << " cast-shadowed\n";
  if (p.truth) {
    std::snprintf(line, sizeof line, "truth    material %d (%s), normal (%.5f, %.5f, %.5f), fitted normal off by %.3f deg\n",
                  p.truth->material_id, p.truth->material.c_str(), p.truth->normal.x(), p.truth->normal.y(),
                  p.truth->normal.z(), p.truth->normal_error_deg);
    std::cout << line;
  }
  std::cout << "condition  led  theta_i theta_h theta_d  observed (R G B)                    predicted (R G B)                   flags\n";
  for (const eval::LightObservation& ob : p.lights) {
    std::snprintf(line, sizeof line, "%-9s %4d  %7.2f %7.2f %7.2f  %11.5g %11.5g %11.5g  %11.5g %11.5g %11.5g  %s\n",
                  ob.condition.c_str(), ob.led, ob.theta_i_deg, ob.theta_h_deg, ob.theta_d_deg, ob.observed.x(),
                  ob.observed.y(), ob.observed.z(), ob.predicted.x(), ob.predicted.y(), ob.predicted.z(), flags(ob).c_str());
    std::cout << line;
  }
}

int runInspect(const std::vector<std::string>& argv) {
  const Args args(argv, {"json", "no-cast-shadows"});
  args.allowOnly({"pixel", "json", "csv", "no-cast-shadows"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one session folder");
  const auto [x, y] = parsePixel(args.require("pixel"));
  const Session s = Session::open(args.positional()[0], Session::Mode::ReadOnly);
  eval::InspectorOptions io;
  io.cast_shadows = !args.has("no-cast-shadows");
  const eval::PixelInspector inspector(s, io);
  const eval::PixelInspection p = inspector.inspect(x, y);
  if (args.has("csv")) writeCsv(args.get("csv"), p);
  if (args.has("json"))
    std::cout << eval::toJson(p).dump(2) << "\n";
  else
    printTable(p);
  return kOk;
}

const Registrar reg({"inspect", "one pixel of a fitted session, light by light (observed, predicted, angles, flags)",
                     kUsageText, runInspect});

}  // namespace
}  // namespace md::cli
