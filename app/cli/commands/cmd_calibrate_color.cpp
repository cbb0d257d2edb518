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
#include "core/registration/registration.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"

namespace fs = std::filesystem;

namespace md::cli {
namespace {

nlohmann::json pt(const Eigen::Vector2d& p) { return {p.x(), p.y()}; }
nlohmann::json rect(const cv::Rect& r) { return {r.x, r.y, r.width, r.height}; }

// The mean of the session's all-on HDR images (registered when the session has a registration).
cv::Mat allOnImage(const Session& s, std::vector<std::string>& used) {
  const auto src = reg::openImageSource(s);
  cv::Mat sum;
  for (const LightCondition* c : s.plan().ofKind(ConditionKind::AllOn)) {
    if (!s.hasHdr(c->id)) continue;
    const cv::Mat img = src->read(c->id);
    if (sum.empty())
      sum = img.clone();
    else
      sum += img;
    used.push_back(c->id);
  }
  if (used.empty())
    throw InputError((s.dir() / "session.json").string(), "/plan", "the session has no all-on HDR image (hdr/ALLON_*.exr) to find the chart in");
  return sum / double(used.size());
}

// What the simulator's truth says about this capture: the camera's mixing matrix and the patches' places.
nlohmann::json truthComparison(const Session& s, const calibration::ChartDetection& det,
                               const calibration::ColourCalibration& cal) {
  nlohmann::json t = nlohmann::json::object();
  const fs::path rt = s.groundTruthDir() / "rig_truth.json";
  Eigen::Matrix3d mixing = Eigen::Matrix3d::Identity();
  if (fs::exists(rt)) {
    const Json j = readJsonFile(rt);
    const JsonRef m = JsonRef(j, rt.string())["colour_matrix"];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) mixing(r, c) = m[size_t(r)][size_t(c)].num();
    t["rig_truth"] = rt.string();
  } else if (!s.hasGroundTruth()) {
    return t;
  }
  const calibration::MatrixComparison mc = calibration::compareWithInverse(cal.matrix, mixing);
  nlohmann::json mj = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) mj.push_back({mixing(r, 0), mixing(r, 1), mixing(r, 2)});
  const Eigen::Matrix3d inv = mixing.inverse(), scaled = cal.matrix / mc.scale;
  nlohmann::json ij = nlohmann::json::array(), sj = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) ij.push_back({inv(r, 0), inv(r, 1), inv(r, 2)}), sj.push_back({scaled(r, 0), scaled(r, 1), scaled(r, 2)});
  t["colour_matrix"] = mj;
  t["colour_matrix_inverse"] = ij;
  t["matrix_over_scale"] = sj;
  t["matrix_times_mixing_frobenius_from_identity"] = mc.frobenius;
  t["matrix_max_element_error_vs_inverse"] = mc.max_element_error;
  t["exposure_scale"] = mc.scale;
  const fs::path sp = s.groundTruthDir() / "sample.json";
  if (fs::exists(sp)) {
    const Json j = readJsonFile(sp);
    if (j.contains("target") && j["target"].value("kind", "") == "colorchecker") {
      double sum = 0, worst = 0;
      int n = 0;
      for (const auto& p : j["target"]["patches"]) {
        const int idx = p.at("index").get<int>();
        const auto& r = p.at("rect_px");
        // The truth's rect covers pixels x .. x + w - 1: its centre in pixel coordinates.
        const Eigen::Vector2d c(r[0].get<double>() + 0.5 * (r[2].get<double>() - 1), r[1].get<double>() + 0.5 * (r[3].get<double>() - 1));
        if (idx < 1 || idx > 24) continue;
        const double e = (det.patches[size_t(idx - 1)].centre_px - c).norm();
        sum += e, worst = std::max(worst, e), ++n;
      }
      if (n) t["patch_centre_error_px"] = {{"mean", sum / n}, {"max", worst}};
    }
  }
  return t;
}

int runCalibrateColor(const std::vector<std::string>& argv) {
  const Args args(argv, {"json", "no-refine"});
  args.allowOnly({"out", "json", "session", "sample-fraction", "no-refine", "exclude"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one session folder or image file");
  const fs::path input = args.positional()[0];
  calibration::ChartOptions copt;
  if (args.has("sample-fraction")) {
    copt.sample_fraction = args.number("sample-fraction", 0.5);
    if (!(copt.sample_fraction > 0.05 && copt.sample_fraction <= 1))
      throw UsageError("--sample-fraction expects a fraction of the patch side in (0.05, 1]");
  }
  calibration::ColourFitOptions fopt;
  fopt.perceptual = !args.has("no-refine");
  if (args.has("exclude")) {
    std::stringstream ss(args.get("exclude"));
    std::string tok;
    while (std::getline(ss, tok, ',')) {
      try {
        const int k = std::stoi(tok);
        if (k < 1 || k > 24) throw std::out_of_range("patch");
        fopt.excluded_patches.push_back(k);
      } catch (const std::exception&) {
        throw UsageError("--exclude expects patch numbers 1..24 separated by commas, got " + args.get("exclude"));
      }
    }
  }

  std::optional<Session> session;
  cv::Mat image;
  std::string where;
  std::vector<std::string> used;
  if (!fs::exists(input)) throw IoError(input.string(), "", "no such session folder or image file");
  if (fs::is_directory(input)) {
    session.emplace(Session::open(input, Session::Mode::ReadOnly));
    image = allOnImage(*session, used);
    where = session->hdrPath(used.front()).string();
  } else {
    image = calibration::readLinearColourImage(input);
    where = input.string();
    used.push_back(input.string());
  }
  const calibration::ChartDetection det = calibration::detectColorChecker(image, where, copt);
  std::vector<Eigen::Vector3d> cam;
  for (const auto& p : det.patches) cam.push_back(p.rgb);
  const calibration::ColourCalibration cal =
      calibration::fitColourCorrection(cam, calibration::colorChecker24Lab(), where, fopt);

  nlohmann::json section = calibration::toJson(cal);
  section["source"] = session ? session->dir().string() : input.string();
  section["images"] = used;
  section["reference"] = "X-Rite ColorChecker Classic, after November 2014 (L*a*b* D50)";
  for (size_t k = 0; k < 24; ++k) {
    const auto& p = det.patches[k];
    auto& e = section["patches"][k];
    e["rect_px"] = rect(p.rect_px);
    e["sample_rect_px"] = rect(p.sample_rect_px);
    e["centre_px"] = pt(p.centre_px);
    e["corners_px"] = {pt(p.corners_px[0]), pt(p.corners_px[1]), pt(p.corners_px[2]), pt(p.corners_px[3])};
    e["found"] = p.found;
    e["camera_spread"] = {p.spread[0], p.spread[1], p.spread[2]};
    e["pixels"] = p.pixels;
  }
  section["chart"] = {{"found_patches", det.found},
                      {"rotation_deg", det.rotation_deg},
                      {"mirrored", det.mirrored},
                      {"pitch_px", det.pitch_px},
                      {"patch_side_px", det.patch_side_px},
                      {"grid_rms_px", det.grid_rms_px},
                      {"orientation_margin", det.orientation_margin},
                      {"sample_fraction", copt.sample_fraction}};
  std::vector<std::string> warnings = det.warnings;
  warnings.insert(warnings.end(), cal.warnings.begin(), cal.warnings.end());
  nlohmann::json oog_names = nlohmann::json::array();
  for (const auto& p : cal.patches)
    if (p.out_of_gamut) oog_names.push_back(std::to_string(p.index) + " " + p.name);
  if (!oog_names.empty()) {
    std::string w = "patches outside the sRGB gamut (linear sRGB outside [0, 1]; a simulated chart clips them): ";
    for (size_t k = 0; k < oog_names.size(); ++k) w += (k ? ", " : "") + oog_names[k].get<std::string>();
    warnings.push_back(w);
  }
  section["warnings"] = warnings;
  nlohmann::json truth;
  if (session) truth = truthComparison(*session, det, cal);

  fs::path caldir;
  int revision = 0;
  if (args.has("out")) {
    caldir = args.get("out");
    if (session) {
      auto f = calib::CalibrationFile::openOrCreate(caldir, session->rig());
      f.setSection("color", section);
      revision = f.revision();
    } else if (args.has("session")) {
      const Session rs = Session::open(args.get("session"), Session::Mode::ReadOnly);
      auto f = calib::CalibrationFile::openOrCreate(caldir, rs.rig());
      f.setSection("color", section);
      revision = f.revision();
    } else if (fs::exists(caldir / "calibration.json")) {
      auto f = calib::CalibrationFile::open(caldir);
      f.setSection("color", section);
      revision = f.revision();
    } else {
      throw UsageError("an image file has no rig: give --session S (a session of the rig) or --out an existing calibration folder");
    }
  } else if (args.has("session")) {
    throw UsageError("--session names the rig for --out; give --out CALDIR too");
  }

  if (args.has("json")) {
    nlohmann::json j = section;
    j["input"] = input.string();
    if (!caldir.empty()) j["calibration"] = {{"dir", caldir.string()}, {"revision", revision}};
    if (!truth.is_null() && !truth.empty()) j["truth"] = truth;
    std::cout << j.dump(2) << "\n";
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
  if (!caldir.empty()) std::cout << "wrote " << (caldir / "calibration.json").string() << " (color, revision " << revision << ")\n";
  for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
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
