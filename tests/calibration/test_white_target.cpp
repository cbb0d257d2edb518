// The stage normal, the per-LED intensities and the flat field from a white target
// (docs/calibration.md, "Stage normal" and "Intensity and flat field"): on the simulated perturbed
// rig against ground_truth/rig_truth.json (true and nominal light positions; the simulator's chrome
// ball refused as an intensity reference), on an analytic white target made here (not by the
// simulator's renderer; with and without a reference),
// the flat field applied to a session through calibratedImageSource, bad input, and the CLI.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "core/calibration/calibration_file.hpp"
#include "core/calibration/white_target.hpp"
#include "core/registration/registration.hpp"
#include "core/session/session.hpp"
#include "core/sim/simulate.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"

namespace fs = std::filesystem;
using namespace md;
using namespace md::calibration;

namespace {
constexpr double kPi = 3.14159265358979323846;

fs::path tmp(const std::string& name) { return fs::temp_directory_path() / ("md-wt-" + name + "-" + std::to_string(::getpid())); }

// The simulated captures (64 px, all 374 LEDs), made once and shared by the test processes (ctest
// runs each test alone): kept under the temp folder keyed by this test binary's time stamp (it is
// relinked whenever the simulator changes), made under a lock. Tests only read them.
fs::path cachedCapture(const std::string& preset, unsigned long long rig, const std::vector<double>& exposures_us = {}) {
  const auto stamp = fs::last_write_time("/proc/self/exe").time_since_epoch().count();
  const fs::path root = fs::temp_directory_path() / ("md-wt-sessions-" + std::to_string(stamp));
  fs::create_directories(root);
  const fs::path dir = root / (preset + "-rig" + std::to_string(rig) + (exposures_us.empty() ? "" : "-" + std::to_string(exposures_us.size()) + "x"));
  const int fd = ::open((root / "lock").c_str(), O_CREAT | O_RDWR, 0644);
  if (fd >= 0) ::flock(fd, LOCK_EX);
  if (!fs::exists(dir / "complete")) {
    // Older binaries' captures go.
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path(), ec))
      if (e.path().filename().string().rfind("md-wt-sessions-", 0) == 0 && e.path() != root) fs::remove_all(e.path(), ec);
    fs::remove_all(dir);
    sim::SimOptions o;
    o.plan.sh_patterns = false;
    o.plan.all_on_every = 0;
    o.rig_perturbation.seed = rig;
    if (!exposures_us.empty()) o.plan.exposures_us = exposures_us;
    sim::simulateSession(dir, preset, 64, 1, o);
    std::FILE* f = std::fopen((dir / "complete").c_str(), "w");
    if (f) std::fclose(f);
  }
  if (fd >= 0) {
    ::flock(fd, LOCK_UN);
    ::close(fd);
  }
  return dir;
}

// Rig 7's white target and chrome ball; the unperturbed rig's white target (its own small LED spread).
struct Captures {
  fs::path white, ball, white0;
};
const Captures& captures() {
  static const Captures c{cachedCapture("white-target", 7), cachedCapture("chrome-ball", 7), cachedCapture("white-target", 0)};
  return c;
}

Json truthOpts() { return {{"truth_lights", true}}; }

}  // namespace

TEST(StageNormal, PerturbedRigWithTrueLights) {
  const auto& c = captures();
  const fs::path cal = tmp("cal-true");
  fs::remove_all(cal);
  const Json r = calibrateStage(c.white, cal, truthOpts());
  ASSERT_TRUE(r.contains("error_deg"));
  const double err = r["error_deg"].get<double>(), sigma = r["sigma_deg"].get<double>();
  std::printf("stage, true lights, no reference: error %.4f deg (standard error %.4f per axis), tilt %.4f (true %.4f)\n", err, sigma,
              r["tilt_deg"].get<double>(), r["truth"]["tilt_deg"].get<double>());
  // The LEDs' +-10 % intensity spread limits photometric stereo alone: ~0.064 deg per axis.
  EXPECT_LT(sigma, 0.09);
  EXPECT_LT(err, 4 * sigma);
  EXPECT_NEAR(r["tilt_deg"].get<double>(), 0.75, 0.25);
  // The section is in the calibration file and is what applyCalibration reads.
  const calibration::CalibrationFile f = calibration::CalibrationFile::open(cal);
  ASSERT_TRUE(f.has("stage"));
  const auto n = JsonRef(f.section("stage"), "stage")["normal"].vec3();
  EXPECT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.0, 1e-9);
  fs::remove_all(cal);
}

// Light positions that share a rotation against the truth (a ball-centre bias does that) rotate the
// stage normal with them: against the truth it is off by the rotation, in the positions' own frame
// (what processing uses, the two together) it is as good as with the true positions.
TEST(StageNormal, ARotationCommonToTheLightsIsInvisibleInTheirFrame) {
  const auto& c = captures();
  const fs::path cal = tmp("cal-rot");
  fs::remove_all(cal);
  const Session s = Session::open(c.white, Session::Mode::ReadOnly);
  const WhiteTargetTruth t = readWhiteTargetTruth(s);
  ASSERT_TRUE(t.present);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3 * 3.14159265358979323846 / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Json leds = Json::array();
  for (const auto& [id, p] : t.position_mm) {
    const Eigen::Vector3d q = R * p;
    leds.push_back({{"id", id}, {"position_mm", {q.x(), q.y(), q.z()}}});
  }
  {
    calibration::CalibrationFile f = calibration::CalibrationFile::openOrCreate(cal, s.rig());
    f.setSection("lights", {{"leds", leds}});
  }
  const Json r = calibrateStage(c.white, cal);
  ASSERT_TRUE(r.contains("error_in_lights_frame_deg")) << r.dump();
  std::printf("stage, lights rotated by 0.3 deg: error %.4f deg against the truth, %.4f in the lights' frame\n",
              r["error_deg"].get<double>(), r["error_in_lights_frame_deg"].get<double>());
  EXPECT_NEAR(r["lights_frame_rotation_deg"].get<double>(), 0.3, 0.005);
  EXPECT_GT(r["error_deg"].get<double>(), 0.15);
  EXPECT_LT(r["error_in_lights_frame_deg"].get<double>(), 0.09);
  fs::remove_all(cal);
}

// The chrome ball as the intensity reference: the simulator integrates each highlight over its
// pixel (sub-sampled normals), so its flux measures the LED; with it the normal/intensity trade is
// broken and the stage normal is found far within the 0.05 deg target.
TEST(StageNormal, ChromeBallReferenceMeetsTheTarget) {
  const auto& c = captures();
  const fs::path cal = tmp("cal-ballref");
  fs::remove_all(cal);
  Json o = truthOpts();
  o["ball"] = c.ball.string();
  const Json r = calibrateStage(c.white, cal, o);
  const Json alone = calibrateStage(c.white, tmp("cal-ballref0"), truthOpts());
  std::printf("stage, true lights, chrome-ball reference: error %.4f deg (standard error %.4f); without it %.4f\n",
              r["error_deg"].get<double>(), r["sigma_deg"].get<double>(), alone["error_deg"].get<double>());
  EXPECT_LT(r["error_deg"].get<double>(), 0.05);
  EXPECT_LT(r["sigma_deg"].get<double>(), 0.5 * alone["sigma_deg"].get<double>());
  EXPECT_EQ(r["intensity_reference"]["highlights"].get<int>() + r["intensity_reference"]["skipped"].get<int>(), 374);
  fs::remove_all(cal);
  fs::remove_all(tmp("cal-ballref0"));
}

// A chrome ball taken with one long exposure: its highlights clip, their fluxes no longer follow
// the LEDs, and the reference is refused rather than fitted.
TEST(StageNormal, ClippedBallReferenceIsRefused) {
  const auto& c = captures();
  const fs::path cal = tmp("cal-ball");
  fs::remove_all(cal);
  Json o = truthOpts();
  const fs::path clipped = cachedCapture("chrome-ball", 7, {16000});
  o["ball"] = clipped.string();
  try {
    calibrateStage(c.white, cal, o);
    FAIL() << "a scattering chrome-ball reference accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("do not measure the LEDs' flux"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(clipped.string()), std::string::npos) << e.what();
  }
  fs::remove_all(cal);
}

TEST(StageNormal, NominalLightsAreWorse) {
  const auto& c = captures();
  const fs::path cal = tmp("cal-nom");
  fs::remove_all(cal);
  const Json r = calibrateStage(c.white, cal);
  std::printf("stage, nominal lights: error %.4f deg (standard error %.4f), %s\n", r["error_deg"].get<double>(), r["sigma_deg"].get<double>(),
              r["light_positions"].get<std::string>().c_str());
  EXPECT_EQ(r["light_positions"].get<std::string>(), "session rig (nominal)");
  // Nominal positions (1 mm off) weigh grazing LEDs down: a larger standard error.
  EXPECT_GT(r["sigma_deg"].get<double>(), 0.1);
  EXPECT_LT(r["error_deg"].get<double>(), 4 * r["sigma_deg"].get<double>());
  fs::remove_all(cal);
}

TEST(StageNormal, UnperturbedRigIsLevel) {
  const auto& c = captures();
  const fs::path cal = tmp("cal-flat");
  fs::remove_all(cal);
  const Json r = calibrateStage(c.white0, cal);
  std::printf("stage, unperturbed rig: tilt %.4f deg (true 0)\n", r["tilt_deg"].get<double>());
  EXPECT_FALSE(r.contains("error_deg"));  // no rig truth on an unperturbed rig
  // Its LEDs have a 3 % brightness spread (the nominal simulated rig) and exact positions.
  EXPECT_LT(r["tilt_deg"].get<double>(), 0.1);
  fs::remove_all(cal);
}

TEST(Intensity, PerturbedRigWithinOnePercent) {
  const auto& c = captures();
  const fs::path cal = tmp("cal-int");
  fs::remove_all(cal);
  calibrateStage(c.white, cal, truthOpts());
  const Json r = calibrateIntensity(c.white, cal, truthOpts());
  const Json& t = r["truth"];
  std::printf("intensity (camera RGB vs M x truth): rms %.3f %%, max %.3f %%; linear sRGB rms %.3f %%; flat field rms %.3f %%, max %.3f %%\n",
              100 * t["camera"]["rms"].get<double>(), 100 * t["camera"]["max"].get<double>(), 100 * t["linear_srgb"]["rms"].get<double>(),
              100 * t["flat_field"]["rms"].get<double>(), 100 * t["flat_field"]["max"].get<double>());
  EXPECT_EQ(r["stage_normal_from"].get<std::string>(), "calibration stage section");
  EXPECT_LT(t["camera"]["rms"].get<double>(), 0.005);
  EXPECT_LT(t["camera"]["max"].get<double>(), 0.01);
  EXPECT_LT(t["linear_srgb"]["rms"].get<double>(), 0.005);
  EXPECT_LT(t["flat_field"]["rms"].get<double>(), 0.004);
  EXPECT_GT(r["flat_field_max"].get<double>() - r["flat_field_min"].get<double>(), 0.04);  // the 6 % vignetting is seen
  // applyCalibration puts the intensities into the rig.
  const calibration::CalibrationFile f = calibration::CalibrationFile::open(cal);
  ASSERT_TRUE(f.has("intensity"));
  EXPECT_TRUE(fs::exists(f.mapPath("flat_field.exr")));
  const Session s = Session::open(c.white, Session::Mode::ReadOnly);
  const Rig rig = calibration::applyCalibration(s.rig(), f);
  const JsonRef leds = JsonRef(f.section("intensity"), "intensity")["leds"];
  ASSERT_EQ(leds.size(), rig.lights.size());
  const auto i5 = leds[5]["intensity_rgb"].vec3();
  EXPECT_DOUBLE_EQ(rig.lights[5].intensity_rgb.x(), i5[0]);
  // With the nominal positions the intensities of grazing LEDs are off by the positions' errors.
  const fs::path cal2 = tmp("cal-int-nom");
  fs::remove_all(cal2);
  const Json rn = calibrateIntensity(c.white, cal2);
  std::printf("intensity with nominal positions: rms %.3f %%, max %.3f %%\n", 100 * rn["truth"]["camera"]["rms"].get<double>(),
              100 * rn["truth"]["camera"]["max"].get<double>());
  EXPECT_GT(rn["truth"]["camera"]["rms"].get<double>(), t["camera"]["rms"].get<double>());
  fs::remove_all(cal);
  fs::remove_all(cal2);
}

TEST(Intensity, FlatFieldReachesTheSessionsImages) {
  const auto& c = captures();
  const fs::path cal = tmp("cal-ff");
  const fs::path copy = tmp("white-copy");
  fs::remove_all(cal);
  fs::remove_all(copy);
  fs::copy(c.white, copy, fs::copy_options::recursive);
  calibrateIntensity(copy, cal, truthOpts());
  Session s = Session::open(copy);
  const Rig nominal = s.rig();
  calibration::applyCalibrationToSession(s, calibration::CalibrationFile::open(cal));
  const Session s2 = Session::open(copy, Session::Mode::ReadOnly);
  const auto plain = reg::openImageSource(s2);
  const auto flat = calibratedImageSource(s2);
  // LED 0 (near the zenith, nearly uniform light over the field): the vignetting before, flat after.
  const auto* c0 = s2.plan().ofKind(ConditionKind::Point).front();
  const cv::Mat a = plain->read(c0->id), b = flat->read(c0->id);
  auto spread = [](const cv::Mat& full) {
    cv::Mat img;  // 8 x 8 block means: the shading, not the pixel noise
    cv::resize(full, img, cv::Size(8, 8), 0, 0, cv::INTER_AREA);
    std::vector<cv::Mat> ch;
    cv::split(img, ch);
    double mn, mx;
    cv::minMaxLoc(ch[1], &mn, &mx);
    return (mx - mn) / cv::mean(ch[1])[0];
  };
  std::printf("LED %d image spread (max - min) / mean: %.4f raw, %.4f flat-fielded\n", c0->led, spread(a), spread(b));
  EXPECT_GT(spread(a), 0.04);
  EXPECT_LT(spread(b), 0.5 * spread(a));
  // A region read gives the same pixels as the full image.
  const cv::Rect roi(10, 20, 16, 12);
  const cv::Mat br = flat->read(c0->id, roi);
  EXPECT_LT(cv::norm(br, b(roi), cv::NORM_INF), 1e-3 * cv::mean(b)[1]);
  (void)nominal;
  fs::remove_all(cal);
  fs::remove_all(copy);
}

// A white target made here from the formula (not by the simulator's renderer): a known tilt, LED
// intensities with a 10 % spread, a vignetting, and a chrome-ball reference J_l = s_l h(theta_l).
TEST(StageNormal, AnalyticTarget) {
  Rig rig = sim::simulatedRig(48, 1, [] {
    sim::SimOptions o;
    o.rig_perturbation.seed = 3;
    return o;
  }());
  const Eigen::Vector3d truth = (Eigen::AngleAxisd(0.8 * kPi / 180, Eigen::Vector3d(0.6, 0.8, 0).normalized()) * Eigen::Vector3d::UnitZ());
  WhiteTargetOptions opt;
  WhiteTargetData d;
  d.size = {48, 48};
  d.block_px = 8;
  d.blocks_x = d.blocks_y = 6;
  for (int by = 0; by < 6; ++by)
    for (int bx = 0; bx < 6; ++bx) d.block_centre_px.emplace_back(bx * 8 + 3.5, by * 8 + 3.5);
  const Rig stage = stageFrameRig(rig, truth);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.9, 1.1);
  IntensityReference ref;
  ref.sigma = 0.002;
  std::normal_distribution<double> noise(0.0, 0.001);
  for (size_t k = 0; k < rig.lights.size(); ++k) {
    const double s = u(rng);
    d.leds.push_back(int(k));
    d.ids.push_back("L" + std::to_string(k));
    std::vector<Eigen::Vector3d> vals;
    for (const auto& bc : d.block_centre_px) {
      const double r2 = (std::pow(bc.x() - 23.5, 2) + std::pow(bc.y() - 23.5, 2)) / (2 * 23.5 * 23.5);
      const double v = 1000 * s * whiteTargetModel(stage, k, bc.x(), bc.y(), opt) * (1 - 0.06 * r2) * (1 + noise(rng));
      vals.push_back(Eigen::Vector3d::Constant(v));
    }
    d.value.push_back(vals);
    const double ct = rig.lights[k].position_mm.normalized().z();
    const double fall = rig.reference_distance_mm * rig.reference_distance_mm / rig.lights[k].position_mm.squaredNorm();
    ref.flux[int(k)] = 50 * s * (0.9 + 0.2 * (1 - ct) - 0.05 * std::pow(1 - ct, 2)) * fall * (1 + noise(rng));
  }
  const StageNormalResult a = solveStageNormal(rig, d, opt);
  const StageNormalResult b = solveStageNormal(rig, d, opt, &ref);
  const double ea = normalErrorDeg(a.normal, truth), eb = normalErrorDeg(b.normal, truth);
  std::printf("analytic target: error %.4f deg alone (standard error %.4f), %.5f deg with the reference\n", ea, a.sigma_deg, eb);
  EXPECT_LT(ea, 4 * a.sigma_deg);
  EXPECT_LT(eb, 0.01);
}

TEST(WhiteTarget, BadInput) {
  const auto& c = captures();
  // A session without point lights.
  const fs::path dark = tmp("nolights");
  fs::remove_all(dark);
  {
    sim::SimOptions o;
    o.plan.sh_patterns = false;
    o.plan.point_lights = false;
    o.plan.all_on_every = 0;
    o.rig_perturbation.seed = 7;
    sim::simulateSession(dark, "white-target", 32, 1, o);
  }
  const fs::path cal = tmp("cal-bad");
  fs::remove_all(cal);
  try {
    calibrateStage(dark, cal);
    FAIL() << "no point lights accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 6 LEDs"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("hdr"), std::string::npos) << e.what();
  }
  // A calibration folder made for another rig (32 px camera) refuses the 64 px session.
  try {
    calibration::CalibrationFile::openOrCreate(cal, Session::open(dark, Session::Mode::ReadOnly).rig())
        .setSection("stray", {{"zenith", 0.1}, {"grazing", 0.03}});
    calibrateStage(c.white, cal);
    FAIL() << "a calibration of another rig accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another rig"), std::string::npos) << e.what();
  }
  // A chrome ball of another camera size.
  const fs::path cal2 = tmp("cal-bad2");
  fs::remove_all(cal2);
  Json o;
  o["ball"] = dark.string();
  EXPECT_THROW(calibrateStage(c.white, cal2, o), InputError);
  // Truth lights without a truth.
  EXPECT_THROW(calibrateStage(c.white0, cal2, truthOpts()), InputError);
  fs::remove_all(dark);
  fs::remove_all(cal);
  fs::remove_all(cal2);
}

TEST(WhiteTarget, Cli) {
  const auto& c = captures();
  const std::string cli = std::string(MICRODOME_BINARY_DIR) + "/app/cli/microdome";
  const fs::path cal = tmp("cal-cli"), out = tmp("cli-out.json");
  fs::remove_all(cal);
  auto run = [&](const std::string& args) {
    const int rc = std::system((cli + " " + args + " > " + out.string() + " 2>&1").c_str());
    return WEXITSTATUS(rc);
  };
  ASSERT_EQ(run("calibrate stage " + c.white.string() + " --out " + cal.string() + " --json"), 0);
  const Json j = readJsonFile(out);
  EXPECT_TRUE(j.contains("normal") && j.contains("tilt_deg") && j.contains("error_deg"));
  ASSERT_EQ(run("calibrate intensity " + c.white.string() + " --out " + cal.string() + " --json"), 0);
  const Json k = readJsonFile(out);
  EXPECT_TRUE(k["truth"].contains("camera"));
  EXPECT_EQ(k["stage_normal_from"].get<std::string>(), "calibration stage section");
  EXPECT_TRUE(fs::exists(cal / "maps" / "flat_field.exr"));
  EXPECT_EQ(run("calibrate stage " + c.white.string()), 2);                                  // no --out
  EXPECT_EQ(run("calibrate stage " + c.white.string() + " --out " + cal.string() + " --block-px 0"), 2);
  EXPECT_EQ(run("calibrate stage " + tmp("missing").string() + " --out " + cal.string()), 4);  // no session.json
  fs::remove_all(cal);
  fs::remove(out);
}
