// `microdome calibrate color SESSION_OR_IMAGE`: the camera's colour from a ColorChecker: the chart
// found and sampled, white balance, a 3x3 matrix and a root-polynomial fitted (ΔE00 against the
// reference), the better by leave-one-out, and the calibration file's "color" section
// (docs/calibration.md, "Colour").
#include <Eigen/Dense>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "command.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/calibration/colour_chart.hpp"
#include "core/calibration/colour_correction.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"

namespace fs = std::filesystem;

namespace md::cli {
namespace {

int runCalibrateColor(const std::vector<std::string>& argv) {
  const Args args(argv, {"json", "no-refine"});
  args.allowOnly({"out", "json", "session", "sample-fraction", "no-refine", "exclude"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one session folder or image file");
  const fs::path input = args.positional()[0];
  nlohmann::json options = nlohmann::json::object();
  if (args.has("sample-fraction")) {
    const double f = args.number("sample-fraction", 0.5);
    if (!(f > 0.05 && f <= 1)) throw UsageError("--sample-fraction expects a fraction of the patch side in (0.05, 1]");
    options["sample_fraction"] = f;
  }
  if (args.has("exclude")) {
    std::stringstream ss(args.get("exclude"));
    std::string tok;
    options["exclude"] = nlohmann::json::array();
    while (std::getline(ss, tok, ',')) {
      try {
        size_t used = 0;
        const int k = std::stoi(tok, &used);
        if (used != tok.size() || k < 1 || k > 24) throw std::out_of_range("patch");
        options["exclude"].push_back(k);
      } catch (const std::exception&) {
        throw UsageError("--exclude expects patch numbers 1..24 separated by commas, got " + args.get("exclude"));
      }
    }
  }
  if (args.has("no-refine")) options["no_refine"] = true;
  const auto opt = calibration::ColourCalibrateOptions::fromJson(options);
  if (args.has("session") && !args.has("out")) throw UsageError("--session names the rig for --out; give --out CALDIR too");
  if (!fs::exists(input)) throw IoError(input.string(), "", "no such session folder or image file");

  calibration::ColourRun run;
  nlohmann::json report;
  std::string where;
  if (fs::is_directory(input)) {
    const Session s = Session::open(input, Session::Mode::ReadOnly);
    report = calibration::calibrateColourSession(s, args.has("out") ? fs::path(args.get("out")) : fs::path(), opt, &run);
    where = report["images"][0].get<std::string>();
  } else {
    where = input.string();
    const cv::Mat image = calibration::readLinearColourImage(input);
    std::optional<calibration::CalibrationFile> f;
    if (args.has("out")) {
      const fs::path caldir = args.get("out");
      if (args.has("session"))
        f.emplace(calibration::CalibrationFile::openOrCreate(caldir, Session::open(args.get("session"), Session::Mode::ReadOnly).rig()));
      else if (fs::exists(caldir / "calibration.json"))
        f.emplace(calibration::CalibrationFile::open(caldir));
      else
        throw UsageError("an image file has no rig: give --session S (a session of the rig) or --out an existing calibration folder");
    }
    const nlohmann::json section = calibration::colourSection(image, where, input.string(), {input.string()}, opt, &run);
    report = section;
    report["part"] = "color";
    report["input"] = input.string();
    if (f) {
      f->setSection("color", section);
      report["calibration"] = {{"dir", f->dir().string()}, {"file", f->jsonPath().string()}, {"revision", f->revision()}};
    }
  }
  const calibration::ChartDetection& det = run.chart;
  const calibration::ColourCalibration& cal = run.fit;
  const nlohmann::json truth = report.value("truth", nlohmann::json());

  if (args.has("json")) {
    std::cout << report.dump(2) << "\n";
    return kOk;
  }
  std::cout << std::fixed << std::setprecision(2);
  std::cout << where << ": chart found (" << det.found << " of 24 patches as regions, pitch " << det.pitch_px << " px, rotation "
            << det.rotation_deg << " deg" << (det.mirrored ? ", mirrored" : "") << ")\n";
  std::cout << std::defaultfloat << std::setprecision(5) << "white balance " << cal.white_balance.transpose() << "\n"
            << std::fixed << std::setprecision(2);
  std::cout << "model                mean dE00  max dE00  held-out mean  held-out max\n";
  for (const auto* f : {&cal.matrix3, &cal.root_poly})
    std::cout << std::left << std::setw(20) << calibration::colourModelName(f->model) << std::right << std::setw(11)
              << f->mean_delta_e << std::setw(10) << f->max_delta_e << std::setw(15) << f->loo_mean_delta_e << std::setw(14)
              << f->loo_max_delta_e << (f->model == cal.chosen ? "  (chosen)" : "") << "\n";
  std::cout << "camera RGB -> linear sRGB (D65), white-balanced (matrix_balanced):\n" << std::setprecision(4) << cal.matrix3.coefficients
            << "\n" << std::setprecision(2);
  std::cout << "patch  name                   dE00\n";
  for (const auto& p : cal.patches)
    std::cout << std::setw(5) << p.index << "  " << std::left << std::setw(20) << p.name << std::right << std::setw(7) << p.delta_e
              << (p.out_of_gamut ? "  (outside sRGB)" : "") << (p.excluded ? "  (excluded)" : "") << "\n";
  if (!truth.is_null() && truth.contains("matrix_times_mixing_frobenius_from_identity"))
    std::cout << "truth: |matrix * mixing / s - I| = " << std::setprecision(4)
              << truth["matrix_times_mixing_frobenius_from_identity"].get<double>() << "\n";
  if (report.contains("calibration"))
    std::cout << "wrote " << report["calibration"]["file"].get<std::string>() << " (color, revision "
              << report["calibration"]["revision"].get<int>() << ")\n";
  for (const auto& w : report["warnings"]) std::cerr << "warning: " << w.get<std::string>() << "\n";
  return kOk;
}

const Registrar reg({"calibrate color",
                     "camera colour from a ColorChecker: chart found, 3x3 and root-polynomial fits, dE00 per patch",
                     "usage: microdome calibrate color SESSION_OR_IMAGE [--out CALDIR [--session S]] [--json]\n"
                     "                                 [--sample-fraction F] [--exclude I,J,...] [--no-refine]\n"
                     "  The camera's RGB -> linear sRGB (D65) from a ColorChecker Classic (docs/calibration.md, Colour).\n"
                     "  SESSION: the mean of its all-on HDR images (hdr/ALLON_*.exr, registered when it has a\n"
                     "  registration); or a linear image file: OpenEXR, 16-bit PNG or TIFF (8-bit is refused).\n"
                     "  The chart (24 patches, 6 x 4 on a dark frame, any place, scale and rotation) is found\n"
                     "  automatically and each patch sampled (robust mean of its inner part). White balance from\n"
                     "  the neutral patches 19-23, then a 3x3 matrix and a degree-2 root-polynomial fitted to\n"
                     "  minimise dE00 (CIEDE2000 against X-Rite's L*a*b* D50); the one with the lower\n"
                     "  leave-one-out dE00 is the model. Patches outside the sRGB gamut are named.\n"
                     "  --out CALDIR         write the calibration's \"color\" section (matrix, model, space,\n"
                     "                       delta_e00 {mean, max, per_patch}, patches[] with rect_px)\n"
                     "  --session S          for an image: the session whose rig the calibration is for\n"
                     "                       (else CALDIR must already hold a calibration)\n"
                     "  --sample-fraction F  side of the sampled inner square, fraction of a patch (default 0.5)\n"
                     "  --exclude I,J        patches left out of the fit (still reported)\n"
                     "  --no-refine          linear least squares only (no dE00 refinement)\n"
                     "  --json               print the section as JSON (with \"truth\" for a simulated session:\n"
                     "                       the camera's mixing matrix, the fitted matrix against its inverse,\n"
                     "                       patch centre errors)\n"
                     "  Exit 3: no chart found, an 8-bit or grey image, a session without all-on images, a\n"
                     "  calibration of another rig; 4: a missing file.",
                     runCalibrateColor});

}  // namespace
}  // namespace md::cli
