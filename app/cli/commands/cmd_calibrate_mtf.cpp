// `microdome calibrate mtf IMAGE`: the resolution of the optics from a slanted edge (ISO 12233 as
// sfrmat3 does it): MTF per channel, MTF50, a Gaussian PSF per channel and the Sparrow limit
// (docs/calibration.md).
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "core/calibration/slanted_edge.hpp"

namespace md::cli {
namespace {

int runCalibrateMtf(const std::vector<std::string>& argv) {
  const Args args(argv, {"json"});
  args.allowOnly({"roi", "pitch-um", "json"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one image file");
  const std::string file = args.positional()[0];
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
