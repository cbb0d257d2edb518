// `microdome calibrate mtf IMAGE`: the resolution of the optics from a slanted edge (ISO 12233 as
// sfrmat3 does it): MTF per channel, MTF50, a Gaussian PSF per channel and the Sparrow limit
// (docs/calibration.md).
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "core/calibration/calibrate.hpp"
#include "core/calibration/slanted_edge.hpp"

namespace md::cli {
namespace {

// A session folder: its all-on HDR image through md::calibration::calibratePart, which also writes the
// resolution section of the calibration folder given with --out.
int runOnSession(const Args& args, const std::string& dir) {
  if (!args.has("out")) throw UsageError("a session needs --out CALDIR (the calibration folder the resolution section goes to)");
  if (args.has("pitch-um")) throw UsageError("--pitch-um is the session rig's pixel pitch for a session; leave it out");
  calibration::CalibrateRequest rq;
  rq.sessions = {dir};
  rq.calibration_dir = args.get("out");
  if (args.has("roi")) {
    const cv::Rect r = args.rect("roi");
    rq.options["roi"] = {r.x, r.y, r.width, r.height};
  }
  const Json rep = calibration::calibratePart("resolution", rq);
  if (args.has("json")) {
    std::cout << rep.dump(2) << "\n";
    return kOk;
  }
  std::cout << rep["image"].get<std::string>() << ": edge " << std::fixed << std::setprecision(2)
            << rep["edge"].value("angle_deg", 0.0) << " deg off axis\n";
  std::cout << "channel  MTF50 (cy/px)  PSF sigma (px)\n";
  for (const char* ch : {"r", "g", "b", "lum"}) {
    const Json m = rep["mtf50"].value(ch, Json());
    std::cout << std::left << std::setw(9) << ch << std::right << std::setprecision(4) << std::setw(13)
              << (m.is_number() ? std::to_string(m.get<double>()).substr(0, 6) : std::string("-")) << std::setw(16)
              << rep["psf_sigma_px"].value(ch, 0.0) << "\n";
  }
  if (rep.contains("truth"))
    std::cout << "against the simulator's PSF: worst relative error of sigma " << std::setprecision(1)
              << 100 * rep["truth"]["worst_relative_error"].get<double>() << " %\n";
  std::cout << "resolution section written to " << rep["calibration"].get<std::string>() << " (revision " << rep["revision"] << ")\n";
  return kOk;
}

int runCalibrateMtf(const std::vector<std::string>& argv) {
  const Args args(argv, {"json"});
  args.allowOnly({"roi", "pitch-um", "json", "out"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one image file or session folder");
  const std::string file = args.positional()[0];
  if (std::filesystem::is_directory(file)) return runOnSession(args, file);
  if (args.has("out")) throw UsageError("--out needs a session (its rig identifies the calibration); give a session folder");
  calibration::SlantedEdgeOptions opt;
  if (args.has("roi")) opt.roi = args.rect("roi");
  if (args.has("pitch-um")) {
    opt.pitch_um = args.number("pitch-um", 0);
    if (!(opt.pitch_um > 0)) throw UsageError("--pitch-um expects a positive pixel pitch in µm");
  }
  const calibration::SlantedEdgeResult r = calibration::measureSlantedEdgeFile(file, opt);
  if (args.has("json")) {
    nlohmann::json j = calibration::toJson(r);
    j["image"] = file;
    std::cout << j.dump(2) << "\n";
    return kOk;
  }
  std::cout << std::fixed;
  std::cout << file << ": " << r.roi.width << "x" << r.roi.height << " at " << r.roi.x << "," << r.roi.y << ", "
            << (r.horizontal_edge ? "horizontal" : "vertical") << " edge " << std::setprecision(2) << r.edge_angle_deg
            << " deg off axis, " << r.rows_used << " lines used\n";
  std::cout << "channel  MTF50 (cy/px)  PSF sigma (px)  Sparrow (px)";
  if (r.pitch_um > 0) std::cout << "  PSF sigma (um)  Sparrow (um)";
  std::cout << "\n";
  for (const auto& ch : r.channels) {
    std::cout << std::left << std::setw(9) << ch.name << std::right << std::setprecision(4) << std::setw(13);
    if (ch.mtf50)
      std::cout << *ch.mtf50;
    else
      std::cout << "-";
    std::cout << std::setw(16) << ch.psf.sigma_px << std::setw(14) << 2 * ch.psf.sigma_px;
    if (r.pitch_um > 0)
      std::cout << std::setprecision(3) << std::setw(16) << ch.psf.sigma_px * r.pitch_um << std::setw(14)
                << 2 * ch.psf.sigma_px * r.pitch_um;
    std::cout << "\n";
  }
  for (const auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
  return kOk;
}

const Registrar reg({"calibrate mtf", "resolution from a slanted edge: MTF per channel, MTF50, Gaussian PSF, Sparrow limit",
                     "usage: microdome calibrate mtf IMAGE [--roi X,Y,W,H] [--pitch-um P] [--json]\n"
                     "       microdome calibrate mtf SESSION --out CALDIR [--roi X,Y,W,H] [--json]\n"
                     "  A session (a slanted-edge capture) is measured on its all-on HDR image at its rig's pitch and\n"
                     "  the PSF per channel goes into CALDIR's resolution section (with the truth's PSF and the\n"
                     "  relative error when the session is simulated on a perturbed rig).\n"
                     "  The ISO 12233 slanted-edge method as sfrmat3 implements it (docs/calibration.md), per channel\n"
                     "  R, G, B and luminance (one channel for a grey image). IMAGE is OpenEXR, PNG, TIFF or JPEG;\n"
                     "  values are used as they are, so give linear data for a physical PSF. The edge must be 2 to 20\n"
                     "  degrees off the vertical or horizontal and cross the whole region.\n"
                     "  --roi X,Y,W,H   the region holding one edge (default: the whole image)\n"
                     "  --pitch-um P    pixel pitch in µm: adds the PSF sigma and the Sparrow limit in µm and MTF50 in cycles/mm\n"
                     "  --json          print the report as JSON: mtf50.{lum,r,g,b} in cycles/pixel, the curves,\n"
                     "                  the edge angle, psf_sigma_px, sparrow_px (and _um with --pitch-um)\n"
                     "  Exit 3: no edge in the region, an edge too close to an axis, a region outside the image or an\n"
                     "  unreadable image; 4: a missing file.",
                     runCalibrateMtf});
}  // namespace
}  // namespace md::cli
