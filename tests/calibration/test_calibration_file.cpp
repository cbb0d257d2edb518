// The calibration folder (core/calibration/calibration_file): sections, revisions, the rig check,
// applying it to a rig and to a session (and re-processing with another one); the calibration
// parts' plans; the resolution part end to end on a perturbed simulated rig against its truth.
#include <gtest/gtest.h>

#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/calibration/calibrate.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/session/session.hpp"
#include "core/sim/simulate.hpp"
#include "core/util/error.hpp"

using namespace md;
namespace fs = std::filesystem;

namespace {
constexpr double kPi = 3.14159265358979323846;
fs::path tmp(const std::string& n) {
  const fs::path p = fs::temp_directory_path() / ("md_test_calfile_" + n + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}
Rig smallRig() {
  Rig r;
  r.name = "bench rig";
  r.lights = defaultDomeLayout();
  r.camera.width = r.camera.height = 32;
  return r;
}
Json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

TEST(CalibrationFile, SectionsRevisionsAndTheRigCheck) {
  const fs::path dir = tmp("sections");
  const Rig rig = smallRig();
  {
    calibration::CalibrationFile c = calibration::CalibrationFile::openOrCreate(dir, rig);
    EXPECT_EQ(c.revision(), 0);
    EXPECT_FALSE(fs::exists(c.jsonPath()));  // nothing written before the first section
    c.setSection("resolution", {{"psf_sigma_px", {1.4, 1.3, 1.1}}});
    c.setSection("stray", {{"zenith", 0.1}, {"grazing", 0.03}});
    EXPECT_EQ(c.revision(), 2);
    EXPECT_THROW(c.setSection("coffee", Json::object()), InputError);
  }
  const calibration::CalibrationFile c = calibration::CalibrationFile::open(dir);
  EXPECT_EQ(c.revision(), 2);
  EXPECT_TRUE(c.has("stray"));
  EXPECT_FALSE(c.has("lights"));
  EXPECT_THROW((void)c.section("lights"), InputError);
  EXPECT_EQ(c.doc()["history"].size(), 2u);
  // Another rig: refused, naming the file and what differs.
  Rig other = rig;
  other.lights.pop_back();
  try {
    (void)calibration::CalibrationFile::openOrCreate(dir, other);
    FAIL() << "another rig was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("calibration.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("another rig"), std::string::npos) << e.what();
  }
  // A corrupt file: a clear error naming it.
  std::ofstream(dir / "calibration.json") << "{\"format\": \"microdome-calibration\", \"version\": 1, \"rig\": 3";
  EXPECT_THROW((void)calibration::CalibrationFile::open(dir), Error);
  fs::remove_all(dir);
}

TEST(CalibrationFile, AppliedRigHasTheMeasuredLightsIntensitiesAndStageFrame) {
  const fs::path dir = tmp("apply");
  const Rig nominal = smallRig();
  calibration::CalibrationFile c = calibration::CalibrationFile::openOrCreate(dir, nominal);
  Json leds = Json::array(), ints = Json::array();
  for (const auto& l : nominal.lights) {
    leds.push_back({{"id", l.id}, {"position_mm", vec(l.position_mm + Eigen::Vector3d(0.5, 0, 0))}});
    ints.push_back({{"id", l.id}, {"intensity_rgb", {1.1, 1.0, 0.9}}});
  }
  c.setSection("lights", {{"leds", leds}});
  c.setSection("intensity", {{"leds", ints}});
  const double tilt = 0.8 * kPi / 180;
  const Eigen::Vector3d n(std::sin(tilt), 0, std::cos(tilt));
  c.setSection("stage", {{"normal", vec(n)}});
  const Rig r = calibration::applyCalibration(nominal, c);
  // The view is tilted by the stage's tilt, the other way; distances from the field centre are kept.
  EXPECT_NEAR(std::acos(r.camera.view.z()), tilt, 1e-9);
  EXPECT_LT(r.camera.view.x(), 0);
  const Eigen::Vector3d moved = nominal.lights[3].position_mm + Eigen::Vector3d(0.5, 0, 0);
  EXPECT_NEAR(r.lights[3].position_mm.norm(), moved.norm(), 1e-9);
  EXPECT_NEAR((calibration::cameraToStage(n) * moved - r.lights[3].position_mm).norm(), 0, 1e-12);
  EXPECT_EQ(r.lights[3].intensity_rgb, Eigen::Vector3d(1.1, 1.0, 0.9));
  fs::remove_all(dir);
}

TEST(CalibrationFile, SessionsAreReprocessedFromTheirNominalRig) {
  const fs::path sdir = tmp("session"), c1 = tmp("cal1"), c2 = tmp("cal2");
  const Rig nominal = smallRig();
  {
    Session s = Session::create(sdir, nominal, calibration::calibrationPlan(nominal, "color"), {{"name", "x"}});
    calibration::CalibrationFile a = calibration::CalibrationFile::openOrCreate(c1, nominal);
    a.setSection("stage", {{"normal", vec(Eigen::Vector3d(0.01, 0, 1).normalized())}});
    calibration::CalibrationFile b = calibration::CalibrationFile::openOrCreate(c2, nominal);
    b.setSection("stage", {{"normal", vec(Eigen::Vector3d(0, 0.02, 1).normalized())}});
    b.setSection("color", {{"matrix", {{1.5, -0.4, -0.1}, {-0.2, 1.4, -0.2}, {0.0, -0.5, 1.5}}}, {"space", "linear sRGB (D65)"}});
    calibration::applyCalibrationToSession(s, a);
    calibration::applyCalibrationToSession(s, b);  // from the nominal rig, not on top of a
  }
  const Session s = Session::open(sdir);
  EXPECT_NEAR(s.rig().camera.view.x(), 0.0, 1e-12);
  EXPECT_NEAR(s.rig().camera.view.y(), -0.02 / std::sqrt(1 + 0.0004), 1e-9);
  EXPECT_EQ(s.calibration()["revision"].get<int>(), 2);
  // Its images say which colour space they are in, with the matrix to linear sRGB.
  ASSERT_EQ(s.colourMatrix().size(), 9u);
  EXPECT_DOUBLE_EQ(s.colourMatrix()[4], 1.4);
  EXPECT_NE(s.colourSpace().find("sRGB"), std::string::npos);
  EXPECT_TRUE(fs::exists(sdir / s.calibration()["copy"].get<std::string>()));
  const auto h = s.history();
  ASSERT_GE(h.size(), 2u);
  EXPECT_EQ(h.back().step, "calibrate apply");
  // A calibration of another rig is refused.
  Rig other = nominal;
  other.camera.width = 64;
  other.camera.height = 64;
  const fs::path c3 = tmp("cal3");
  calibration::CalibrationFile o = calibration::CalibrationFile::openOrCreate(c3, other);
  o.setSection("stray", {{"zenith", 0.1}});
  Session rw = Session::open(sdir);
  EXPECT_THROW(calibration::applyCalibrationToSession(rw, o), InputError);
  for (const auto& d : {sdir, c1, c2, c3}) fs::remove_all(d);
}

TEST(CalibrationParts, PlansTakeWhatEachPartNeeds) {
  const Rig r = smallRig();
  EXPECT_EQ(calibration::calibrationParts().size(), 6u);
  const CapturePlan lights = calibration::calibrationPlan(r, "lights"), colour = calibration::calibrationPlan(r, "color");
  int points = 0;
  for (const auto& c : lights.conditions) points += c.kind == ConditionKind::Point;
  EXPECT_EQ(points, int(r.lights.size()));
  for (const auto& c : colour.conditions) EXPECT_NE(c.kind, ConditionKind::Point);
  EXPECT_THROW((void)calibration::partInfo("focus"), InputError);
}

TEST(CalibrationParts, ResolutionRecoversTheSimulatedPsf) {
  const fs::path sdir = tmp("edge"), cdir = tmp("edgecal");
  sim::SimOptions o;
  o.plan.point_lights = false;
  o.plan.sh_patterns = false;
  o.plan.all_on_every = 0;
  o.rig_perturbation.seed = 5;
  sim::simulateSession(sdir, "slanted-edge", 96, 1, o);
  calibration::CalibrateRequest rq;
  rq.sessions = {sdir};
  rq.calibration_dir = cdir;
  const Json rep = calibration::calibratePart("resolution", rq);
  ASSERT_TRUE(rep.contains("truth")) << rep.dump();
  // The Gaussian fitted to the edge against the Airy PSF's Gaussian equivalent (0.21 lambda/NA).
  EXPECT_LT(rep["truth"]["worst_relative_error"].get<double>(), 0.10) << rep["truth"].dump();
  const calibration::CalibrationFile c = calibration::CalibrationFile::open(cdir);
  ASSERT_TRUE(c.has("resolution"));
  EXPECT_GT(c.section("resolution")["psf_sigma_px"][0].get<double>(), c.section("resolution")["psf_sigma_px"][2].get<double>());
  fs::remove_all(sdir);
  fs::remove_all(cdir);
}
