// Stray light from a chrome ball (core/calibration/stray_calibration): the simulated rig's stray
// model (10 % at the zenith, 3 % at grazing) recovered from the ball's cast shadow on the stage, a
// simulation without stray light measured as (almost) none, the stray section and its CLI.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "core/calibration/calibration_file.hpp"
#include "core/calibration/stray_calibration.hpp"
#include "core/session/session.hpp"
#include "core/sim/simulate.hpp"

namespace fs = std::filesystem;
using namespace md;

namespace {
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) : path(fs::temp_directory_path() / ("md-stray-" + name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

fs::path simulateBall(const fs::path& dir, bool stray, double zenith = 0.10, double grazing = 0.03) {
  sim::SimOptions o;
  o.plan.sh_patterns = false;
  o.plan.all_on_every = 0;
  o.plan.exposures_us = {20, 250, 2000, 16000};
  o.point_lights = 60;
  o.rig_perturbation.seed = 7;
  o.render.stray_light = stray;
  o.render.stray_zenith = zenith;
  o.render.stray_grazing = grazing;
  sim::simulateSession(dir, "chrome-ball", 128, 1, o);
  return dir;
}
}  // namespace

TEST(StrayCalibration, RecoversTheSimulatorsModel) {
  TempDir tmp("model");
  const Session s = Session::open(simulateBall(tmp.path / "s", true), Session::Mode::ReadOnly);
  const calibration::StrayCalibration c = calibration::calibrateStray(s);
  ASSERT_TRUE(c.has_truth);
  EXPECT_DOUBLE_EQ(c.truth_zenith, 0.10);
  EXPECT_DOUBLE_EQ(c.truth_grazing, 0.03);
  EXPECT_GE(c.samples.size(), 50u);
  // The method's floor is about +0.01 (a simulation without stray light measures 0.009 at the
  // zenith); on the tilted stage's camera view it reads 0.110.
  EXPECT_NEAR(c.zenith, 0.10, 0.015);
  EXPECT_NEAR(c.grazing, 0.03, 0.006);
  // Another model (20 % / 5 %) is followed, not assumed.
  const Session s2 = Session::open(simulateBall(tmp.path / "s2", true, 0.20, 0.05), Session::Mode::ReadOnly);
  const calibration::StrayCalibration c2 = calibration::calibrateStray(s2);
  EXPECT_NEAR(c2.zenith, 0.20, 0.02);  // 0.215 with the floor above
  EXPECT_NEAR(c2.grazing, 0.05, 0.008);
}

TEST(StrayCalibration, NoStrayLightMeasuresAlmostNone) {
  TempDir tmp("none");
  const Session s = Session::open(simulateBall(tmp.path / "s", false), Session::Mode::ReadOnly);
  const calibration::StrayCalibration c = calibration::calibrateStray(s);
  EXPECT_LT(std::abs(c.zenith), 0.015);
  EXPECT_LT(std::abs(c.grazing), 0.012);
}

TEST(StrayCalibration, SectionAndCli) {
  TempDir tmp("cli");
  simulateBall(tmp.path / "s", true);
  const std::string cli = std::string(MICRODOME_BINARY_DIR) + "/app/cli/microdome";
  auto run = [&](const std::string& a) {
    const int rc = std::system((cli + " " + a + " > " + (tmp.path / "out.txt").string() + " 2>&1").c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  EXPECT_EQ(run("calibrate stray"), 2);
  EXPECT_EQ(run("calibrate stray " + tmp.path.string() + " --out " + (tmp.path / "cal").string()), 4);  // no session.json
  EXPECT_EQ(run("calibrate stray " + (tmp.path / "s").string() + " --out " + (tmp.path / "cal").string() + " --json"), 0);
  const auto cal = calibration::CalibrationFile::open(tmp.path / "cal");
  ASSERT_TRUE(cal.has("stray"));
  const Json& st = cal.section("stray");
  EXPECT_NEAR(st["zenith"].get<double>(), 0.10, 0.015);
  EXPECT_NEAR(st["grazing"].get<double>(), 0.03, 0.006);
  EXPECT_GE(st["samples"].size(), 50u);
}
