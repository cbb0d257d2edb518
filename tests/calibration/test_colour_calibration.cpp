// Colour calibration from a ColorChecker (docs/calibration.md, "Colour"): the chart found and sampled
// on the simulated perturbed rig against the simulator's truth (patch places, the camera's mixing
// matrix), the same chart with the unperturbed rig, charts rendered here (turned, upside down,
// scaled, through another camera matrix; and from the BabelColor spectra in ../shared through a
// spectral camera, tuned on nothing), bad input, and `microdome calibrate color` end to end.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <unistd.h>

#include "core/calibration/colour_chart.hpp"
#include "core/calibration/colour_correction.hpp"
#include "core/color/colour.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/session/session.hpp"
#include "core/sim/simulate.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"

namespace fs = std::filesystem;
using namespace md;
using namespace md::calibration;

namespace {

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) : path(fs::temp_directory_path() / ("md-colour-" + name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

cv::Mat allOn(const Session& s) {
  for (const auto* c : s.plan().ofKind(ConditionKind::AllOn))
    if (s.hasHdr(c->id)) return s.readHdr(c->id);
  return {};
}

// A colorchecker session at 128 px, 4 point lights (the all-on image is what counts).
void simulateChart(const fs::path& dir, unsigned long long rig_seed) {
  sim::SimOptions o;
  o.point_lights = 4;
  o.plan.sh_patterns = false;
  o.plan.all_on_every = 0;
  o.rig_perturbation.seed = rig_seed;
  sim::simulateSession(dir, "colorchecker", 128, 1, o);
}

// The mean distance of the found centres from the simulator's patch rectangles' centres. The
// simulator rounds each patch to whole pixels (at 128 px the columns are 21 or 22 px apart), so a
// regular grid cannot come nearer than about 0.3 px. Also checks that every sampled inner part lies
// inside its patch's true rectangle.
double meanCentreError(const ChartDetection& det, const Json& sample) {
  double sum = 0;
  int n = 0;
  for (const auto& p : sample["target"]["patches"]) {
    const int idx = p["index"].get<int>();
    const auto& r = p["rect_px"];
    const cv::Rect truth(r[0].get<int>(), r[1].get<int>(), r[2].get<int>(), r[3].get<int>());
    const Eigen::Vector2d c(truth.x + 0.5 * (truth.width - 1), truth.y + 0.5 * (truth.height - 1));
    const auto& d = det.patches[size_t(idx - 1)];
    sum += (d.centre_px - c).norm();
    EXPECT_EQ(d.sample_rect_px & truth, d.sample_rect_px) << "patch " << idx << " samples outside its rectangle";
    ++n;
  }
  return sum / n;
}

std::vector<Eigen::Vector3d> samples(const ChartDetection& d) {
  std::vector<Eigen::Vector3d> v;
  for (const auto& p : d.patches) v.push_back(p.rgb);
  return v;
}

// A chart rendered here: patch colours `rgb` (reading order) on a frame of `frame` reflectance, the
// chart's centre at `centre`, turned by `angle_deg`, `pitch` px per patch, on a grey background;
// 4 x 4 supersampled, blurred (sigma 0.7 px) and with 0.3 % noise. `centres` gets the true centres.
cv::Mat renderChart(const std::vector<Eigen::Vector3d>& rgb, cv::Size size, Eigen::Vector2d centre, double angle_deg, double pitch,
                    bool upside_down, std::vector<Eigen::Vector2d>* centres, double frame = 0.03, unsigned seed = 5) {
  const double a = angle_deg * M_PI / 180, ca = std::cos(a), sa = std::sin(a);
  const double side = 0.7;  // patch side / pitch
  cv::Mat img(size, CV_32FC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      Eigen::Vector3d acc(0, 0, 0);
      for (int sy = 0; sy < 4; ++sy)
        for (int sx = 0; sx < 4; ++sx) {
          const double qx = x + (sx + 0.5) / 4 - 0.5 - centre.x(), qy = y + (sy + 0.5) / 4 - 0.5 - centre.y();
          const double u = (ca * qx + sa * qy) / pitch + 3.0, v = (-sa * qx + ca * qy) / pitch + 2.0;
          Eigen::Vector3d c(0.15, 0.15, 0.15);  // background
          if (u > -0.4 && u < 6.4 && v > -0.4 && v < 4.4) {
            c = Eigen::Vector3d::Constant(frame);
            const int i = int(std::floor(u)), j = int(std::floor(v));
            if (i >= 0 && i < 6 && j >= 0 && j < 4 && std::abs(u - i - 0.5) < side / 2 && std::abs(v - j - 0.5) < side / 2) {
              const int idx = upside_down ? (3 - j) * 6 + (5 - i) : j * 6 + i;
              c = rgb[size_t(idx)];
            }
          }
          acc += c;
        }
      acc /= 16;
      img.at<cv::Vec3f>(y, x) = cv::Vec3f(float(acc[0]), float(acc[1]), float(acc[2]));
    }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.f, 1.f);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      auto& p = img.at<cv::Vec3f>(y, x);
      for (int c = 0; c < 3; ++c) p[c] *= 1.0f + 0.003f * n(rng);
    }
  if (centres) {
    centres->assign(24, {0, 0});
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 6; ++i) {
        const double u = (i + 0.5 - 3) * pitch, v = (j + 0.5 - 2) * pitch;
        const int idx = upside_down ? (3 - j) * 6 + (5 - i) : j * 6 + i;
        (*centres)[size_t(idx)] = centre + Eigen::Vector2d(ca * u - sa * v, sa * u + ca * v);
      }
  }
  return img;
}

std::vector<std::vector<double>> readCsv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::vector<double>> rows;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string tok;
    std::vector<double> row;
    while (std::getline(ss, tok, ',')) {
      try {
        row.push_back(std::stod(tok));
      } catch (...) {
        row.push_back(std::nan(""));
      }
    }
    rows.push_back(row);
  }
  return rows;
}

std::string cli() { return std::string(MICRODOME_BINARY_DIR) + "/app/cli/microdome"; }
int run(const std::string& args, const fs::path& out) {
  const int rc = std::system((cli() + " " + args + " > " + out.string() + " 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

// The simulated perturbed rig: chart places against sample.json, ΔE00 against the reference and the
// fitted matrix against the inverse of the camera's mixing matrix (rig_truth.json).
TEST(ColourCalibration, PerturbedRigMeetsTheTarget) {
  TempDir tmp("perturbed");
  simulateChart(tmp.path / "S", 7);
  const Session s = Session::open(tmp.path / "S", Session::Mode::ReadOnly);
  const cv::Mat img = allOn(s);
  ASSERT_FALSE(img.empty());
  const ChartDetection det = detectColorChecker(img, "all-on");
  const Json sample = readJsonFile(s.groundTruthDir() / "sample.json");
  const double centre_err = meanCentreError(det, sample);
  EXPECT_LT(centre_err, 0.5);
  EXPECT_GE(det.found, 20);
  EXPECT_NEAR(det.rotation_deg, 0.0, 0.5);
  EXPECT_FALSE(det.mirrored);
  for (const auto& p : det.patches) EXPECT_GE(p.pixels, 9) << p.index;

  const ColourCalibration cal = fitColourCorrection(samples(det), colorChecker24Lab(), "all-on");
  const Json truth = readJsonFile(s.groundTruthDir() / "rig_truth.json");
  Eigen::Matrix3d mix;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) mix(r, c) = truth["colour_matrix"][size_t(r)][size_t(c)].get<double>();
  EXPECT_GT((mix - Eigen::Matrix3d::Identity()).norm(), 0.3);  // a real mixing to undo
  const MatrixComparison mc = compareWithInverse(cal.matrix, mix);
  std::printf("perturbed rig 7, 128 px: centres %.3f px, found %d; 3x3 mean %.2f max %.2f (LOO %.2f); root-poly mean %.2f max %.2f "
              "(LOO %.2f); chosen %s: mean %.2f max %.2f, in gamut %.2f; |M mix / s - I| = %.4f, max |M/s - mix^-1| = %.4f\n",
              centre_err, det.found, cal.matrix3.mean_delta_e, cal.matrix3.max_delta_e, cal.matrix3.loo_mean_delta_e,
              cal.root_poly.mean_delta_e, cal.root_poly.max_delta_e, cal.root_poly.loo_mean_delta_e, colourModelName(cal.chosen),
              cal.mean_delta_e, cal.max_delta_e, cal.mean_delta_e_in_gamut, mc.frobenius, mc.max_element_error);
  for (const auto& p : cal.patches)
    std::printf("  %2d %-14s dE %.2f%s\n", p.index, p.name.c_str(), p.delta_e, p.out_of_gamut ? " (outside sRGB)" : "");
  EXPECT_LE(cal.mean_delta_e, 2.0);
  EXPECT_LE(cal.matrix3.mean_delta_e, 2.0);
  EXPECT_LT(mc.frobenius, 0.1);
  // Without any correction (the camera's values white-balanced only) the chart is far off.
  double raw = 0;
  for (int k = 0; k < 24; ++k)
    raw += color::deltaE2000(color::linearSrgbToLabD50(cal.white_balance.cwiseProduct(det.patches[size_t(k)].rgb)),
                             colorChecker24Lab()[size_t(k)]);
  std::printf("  white balance only: mean dE00 %.2f\n", raw / 24);
  EXPECT_GT(raw / 24, 2 * cal.mean_delta_e);
  // Cyan (18) is outside sRGB and clipped by the simulator: left out, the matrix comes nearer the truth.
  ColourFitOptions no_cyan;
  no_cyan.excluded_patches = {18};
  no_cyan.leave_one_out = false;
  const ColourCalibration cal2 = fitColourCorrection(samples(det), colorChecker24Lab(), "all-on", no_cyan);
  const MatrixComparison mc2 = compareWithInverse(cal2.matrix, mix);
  std::printf("  without cyan: 3x3 mean %.2f max %.2f, |M mix / s - I| = %.4f\n", cal2.matrix3.mean_delta_e, cal2.matrix3.max_delta_e,
              mc2.frobenius);
  // The entry point the wizard calls: the same figures, the section written.
  const Json report = calibrateColourSession(s, tmp.path / "cal", ColourCalibrateOptions::fromJson({{"sample_fraction", 0.5}}));
  EXPECT_EQ(report["part"], "color");
  EXPECT_LE(report["delta_e00"]["mean"].get<double>(), 2.0);
  EXPECT_LT(report["truth"]["matrix_times_mixing_frobenius_from_identity"].get<double>(), 0.1);
  EXPECT_EQ(readJsonFile(tmp.path / "cal" / "calibration.json")["sections"]["color"]["space"], "linear sRGB (D65)");
  EXPECT_THROW(ColourCalibrateOptions::fromJson({{"exclude", {25}}}), InputError);
  EXPECT_THROW(ColourCalibrateOptions::fromJson({{"sample_fraction", 0.0}}), InputError);
  bool cyan_flagged = false;
  for (const auto& p : cal.patches)
    if (p.index == 18) cyan_flagged = p.out_of_gamut;
  EXPECT_TRUE(cyan_flagged);
}

// The unperturbed rig (identity mixing): the matrix is a multiple of the identity.
TEST(ColourCalibration, UnperturbedRig) {
  TempDir tmp("nominal");
  simulateChart(tmp.path / "S", 0);
  const Session s = Session::open(tmp.path / "S", Session::Mode::ReadOnly);
  const ChartDetection det = detectColorChecker(allOn(s), "all-on");
  const double centre_err = meanCentreError(det, readJsonFile(s.groundTruthDir() / "sample.json"));
  const ColourCalibration cal = fitColourCorrection(samples(det), colorChecker24Lab(), "all-on");
  const MatrixComparison mc = compareWithInverse(cal.matrix, Eigen::Matrix3d::Identity());
  std::printf("unperturbed rig, 128 px: centres %.3f px; chosen %s mean %.2f max %.2f (3x3 %.2f, LOO %.2f); |M / s - I| = %.4f\n",
              centre_err, colourModelName(cal.chosen), cal.mean_delta_e, cal.max_delta_e, cal.matrix3.mean_delta_e,
              cal.matrix3.loo_mean_delta_e, mc.frobenius);
  EXPECT_LT(centre_err, 0.5);
  EXPECT_LE(cal.mean_delta_e, 2.0);
  EXPECT_LT(mc.frobenius, 0.1);
}

// A chart rendered here through another camera (a stronger mixing than the simulator's), turned by
// -4 degrees, upside down, at another scale and place: orientation, places and an exact fit.
TEST(ColourCalibration, RenderedChartAnyOrientation) {
  Eigen::Matrix3d cam;
  cam << 0.60, 0.30, 0.10,  //
      0.20, 0.65, 0.15,      //
      0.05, 0.35, 0.60;
  std::vector<Eigen::Vector3d> rgb;
  for (const auto& lab : colorChecker24Lab()) rgb.push_back(0.5 * cam * color::labD50ToLinearSrgb(lab));  // unclipped
  for (bool upside : {false, true})
    for (double angle : {-4.0, 3.0}) {
      std::vector<Eigen::Vector2d> centres;
      const cv::Mat img = renderChart(rgb, {200, 150}, {104.3, 77.8}, angle, 27.0, upside, &centres, 0.015);
      const ChartDetection det = detectColorChecker(img, "rendered");
      double err = 0;
      for (int k = 0; k < 24; ++k) err = std::max(err, (det.patches[size_t(k)].centre_px - centres[size_t(k)]).norm());
      const ColourCalibration cal = fitColourCorrection(samples(det), colorChecker24Lab(), "rendered");
      const MatrixComparison mc = compareWithInverse(cal.matrix, cam);
      std::printf("rendered %s %+.0f deg: max centre error %.3f px, rotation %.2f deg, 3x3 mean %.3f max %.3f, |M cam / s - I| %.4f\n",
                  upside ? "upside down" : "upright", angle, err, det.rotation_deg, cal.matrix3.mean_delta_e, cal.matrix3.max_delta_e,
                  mc.frobenius);
      EXPECT_LT(err, 0.3);
      EXPECT_NEAR(det.rotation_deg, upside ? (angle > 0 ? angle - 180 : angle + 180) : angle, 0.3);
      EXPECT_LT(cal.matrix3.mean_delta_e, 0.3);
      EXPECT_LT(mc.frobenius, 0.01);
    }
  // Turned by a quarter (the grid is 4 x 6 in the image) and small: 8.4 px patches.
  std::vector<Eigen::Vector2d> centres;
  const cv::Mat img = renderChart(rgb, {120, 130}, {61.0, 64.0}, 92.0, 12.0, false, &centres, 0.015);
  const ChartDetection det = detectColorChecker(img, "quarter");
  double err = 0;
  for (int k = 0; k < 24; ++k) err = std::max(err, (det.patches[size_t(k)].centre_px - centres[size_t(k)]).norm());
  const ColourCalibration cal = fitColourCorrection(samples(det), colorChecker24Lab(), "quarter");
  std::printf("rendered, turned 92 deg, 12 px pitch: max centre error %.3f px, rotation %.2f deg, 3x3 mean %.3f\n", err, det.rotation_deg,
              cal.matrix3.mean_delta_e);
  EXPECT_LT(err, 0.3);
  EXPECT_NEAR(det.rotation_deg, 92.0, 0.5);
  EXPECT_LT(cal.matrix3.mean_delta_e, 0.5);
}

// The BabelColor average spectra (../shared/data/colorchecker) through a spectral camera (Gaussian
// sensitivities, under a 5000 K blackbody): not the sRGB-linear world of the simulator, so a 3x3
// cannot be exact. The reference is BabelColor's own xyY (D50). Nothing is tuned on this chart.
TEST(ColourCalibration, SpectralChartFromBabelColor) {
  const fs::path dir = fs::path(MICRODOME_SHARED_DIR) / "data" / "colorchecker";
  if (!fs::exists(dir / "babelcolor_average_spectral_380-730nm.csv")) GTEST_SKIP() << "no " << dir;
  const auto spec = readCsv(dir / "babelcolor_average_spectral_380-730nm.csv");
  const auto xyy = readCsv(dir / "babelcolor_average_xyY_D50.csv");
  ASSERT_EQ(spec.size(), 36u);
  ASSERT_EQ(xyy.size(), 24u);
  auto gauss = [](double l, double mu, double s) { return std::exp(-0.5 * (l - mu) * (l - mu) / (s * s)); };
  auto planck = [](double l_nm, double t) {
    const double l = l_nm * 1e-9;
    return 1.0 / (std::pow(l, 5) * (std::exp(1.4388e-2 / (l * t)) - 1.0));
  };
  std::vector<Eigen::Vector3d> cam(24, Eigen::Vector3d::Zero());
  for (const auto& row : spec) {
    const double l = row[0], e = planck(l, 5000);
    const Eigen::Vector3d s(gauss(l, 600, 30) + 0.1 * gauss(l, 450, 25), gauss(l, 535, 38), gauss(l, 455, 28));
    for (int k = 0; k < 24; ++k) cam[size_t(k)] += e * row[size_t(k + 1)] * s;
  }
  const double norm = cam[18].maxCoeff();
  for (auto& c : cam) c *= 0.8 / norm;
  std::vector<Eigen::Vector3d> ref;
  // xyY file columns: index, label (not a number), x, y, Y (Y in percent or [0, 1]).
  for (const auto& r : xyy) {
    const double x = r[2], y = r[3], Y = r[4] > 1.5 ? r[4] / 100 : r[4];
    ref.push_back(color::xyzToLab({x * Y / y, Y, (1 - x - y) * Y / y}, color::whiteD50()));
  }
  std::vector<Eigen::Vector2d> centres;
  const cv::Mat img = renderChart(cam, {180, 140}, {91.0, 69.5}, 2.0, 25.0, false, &centres);
  const ChartDetection det = detectColorChecker(img, "spectral");
  double err = 0;
  for (int k = 0; k < 24; ++k) err = std::max(err, (det.patches[size_t(k)].centre_px - centres[size_t(k)]).norm());
  const ColourCalibration cal = fitColourCorrection(samples(det), ref, "spectral");
  double xrite = 0;  // BabelColor's average against X-Rite's reference: how far the two references are apart
  for (int k = 0; k < 24; ++k) xrite += color::deltaE2000(ref[size_t(k)], colorChecker24Lab()[size_t(k)]);
  std::printf("BabelColor spectra, spectral camera: max centre error %.3f px; 3x3 mean %.2f max %.2f (LOO %.2f); root-poly mean %.2f "
              "max %.2f (LOO %.2f); chosen %s; (BabelColor vs X-Rite reference: mean dE00 %.2f)\n",
              err, cal.matrix3.mean_delta_e, cal.matrix3.max_delta_e, cal.matrix3.loo_mean_delta_e, cal.root_poly.mean_delta_e,
              cal.root_poly.max_delta_e, cal.root_poly.loo_mean_delta_e, colourModelName(cal.chosen), xrite / 24);
  EXPECT_LT(err, 0.3);
  EXPECT_LT(cal.chosenFit().loo_mean_delta_e, 4.0);
  EXPECT_LT(cal.mean_delta_e, 3.0);
}

TEST(ColourCalibration, BadInput) {
  TempDir tmp("bad");
  // No chart: smooth noise.
  cv::Mat noise(120, 160, CV_32FC3);
  cv::randu(noise, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 6);
  try {
    detectColorChecker(noise, "noise.exr");
    FAIL() << "a chart was found in noise";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "noise.exr");
    EXPECT_NE(std::string(e.what()).find("no ColorChecker found"), std::string::npos) << e.what();
  }
  // Half a chart (cut by the image's edge).
  std::vector<Eigen::Vector3d> rgb;
  for (const auto& lab : colorChecker24Lab()) rgb.push_back(color::labD50ToLinearSrgb(lab).cwiseMax(0.0));
  const cv::Mat cut = renderChart(rgb, {100, 120}, {100, 60}, 0, 25.0, false, nullptr);
  EXPECT_THROW(detectColorChecker(cut, "cut.exr"), InputError);
  // 8-bit and grey images.
  writePng8(tmp.path / "eight.png", cv::Mat(32, 32, CV_8UC3, cv::Scalar(10, 20, 30)));
  EXPECT_THROW(readLinearColourImage(tmp.path / "eight.png"), InputError);
  writeExr(tmp.path / "grey.exr", cv::Mat(32, 32, CV_32FC1, cv::Scalar(0.5)));
  EXPECT_THROW(readLinearColourImage(tmp.path / "grey.exr"), InputError);
  EXPECT_THROW(readLinearColourImage(tmp.path / "missing.exr"), IoError);
  // Black neutrals: no white balance.
  std::vector<Eigen::Vector3d> black(24, Eigen::Vector3d::Zero());
  EXPECT_THROW(fitColourCorrection(black, colorChecker24Lab(), "black"), InputError);
}

// `microdome calibrate color` on a simulated session and on an image file, and its exit codes.
TEST(ColourCalibration, Cli) {
  TempDir tmp("cli");
  simulateChart(tmp.path / "S", 7);
  const fs::path cal = tmp.path / "cal";
  ASSERT_EQ(run("calibrate color " + (tmp.path / "S").string() + " --out " + cal.string() + " --json", tmp.path / "out.json"), 0)
      << slurp(tmp.path / "out.json");
  const Json j = Json::parse(slurp(tmp.path / "out.json"));
  EXPECT_LE(j["delta_e00"]["mean"].get<double>(), 2.0);
  EXPECT_EQ(j["space"], "linear sRGB (D65)");
  EXPECT_EQ(j["patches"].size(), 24u);
  EXPECT_EQ(j["patches"][0]["rect_px"].size(), 4u);
  EXPECT_LT(j["truth"]["patch_centre_error_px"]["mean"].get<double>(), 0.5);
  EXPECT_LT(j["truth"]["matrix_times_mixing_frobenius_from_identity"].get<double>(), 0.1);
  const Json file = readJsonFile(cal / "calibration.json");
  const Json& sec = file["sections"]["color"];
  EXPECT_EQ(sec["matrix"].size(), 3u);
  EXPECT_TRUE(sec["model"] == "matrix-3x3" || sec["model"] == "root-polynomial-2");
  EXPECT_EQ(sec["delta_e00"]["per_patch"].size(), 24u);

  // An image file: the all-on HDR written as EXR, into the existing calibration.
  const Session s = Session::open(tmp.path / "S", Session::Mode::ReadOnly);
  writeExr(tmp.path / "chart.exr", allOn(s), {.half = false});
  EXPECT_EQ(run("calibrate color " + (tmp.path / "chart.exr").string() + " --out " + cal.string(), tmp.path / "out.txt"), 0)
      << slurp(tmp.path / "out.txt");
  EXPECT_EQ(readJsonFile(cal / "calibration.json")["revision"].get<int>(), 2);
  // No chart: exit 3 naming the file; a missing file: 4; an image without a rig for a new folder: 2.
  cv::Mat flat(64, 64, CV_32FC3, cv::Scalar(0.2, 0.2, 0.2));
  writeExr(tmp.path / "flat.exr", flat);
  EXPECT_EQ(run("calibrate color " + (tmp.path / "flat.exr").string(), tmp.path / "err.txt"), 3);
  EXPECT_NE(slurp(tmp.path / "err.txt").find("flat.exr"), std::string::npos) << slurp(tmp.path / "err.txt");
  EXPECT_NE(slurp(tmp.path / "err.txt").find("no ColorChecker"), std::string::npos) << slurp(tmp.path / "err.txt");
  EXPECT_EQ(run("calibrate color " + (tmp.path / "missing.exr").string(), tmp.path / "err.txt"), 4);
  EXPECT_EQ(run("calibrate color " + (tmp.path / "chart.exr").string() + " --out " + (tmp.path / "new").string(), tmp.path / "err.txt"), 2);
}
