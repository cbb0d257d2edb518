// The calibration as a technician uses it from the command line: a rig file that references a
// calibration makes every capture's session calibrated (with provenance), `calibrate apply`
// re-processes a simulated session, and a calibration of another rig is refused with exit 3.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/calibration/calibration_file.hpp"
#include "core/capture/standard_plan.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/session/session.hpp"
#include "core/util/json_util.hpp"

namespace fs = std::filesystem;
using namespace md;

namespace {
std::string cli() { return std::string(MICRODOME_BINARY_DIR) + "/app/cli/microdome"; }
int run(const std::string& args, const fs::path& out) {
  const int rc = std::system((cli() + " " + args + " > " + out.string() + " 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
Json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

TEST(CalibrationCli, RigFileCalibrationReachesEveryCaptureAndApplyReprocesses) {
  const fs::path d = fs::temp_directory_path() / ("md-calcap-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  // A small simulated rig with a perturbed truth, its calibration beside it.
  Json rig = readJsonFile(fs::path(MICRODOME_SOURCE_DIR) / "resources/rigs/simulated.json");
  for (auto& dev : rig["devices"])
    if (dev["kind"] == "camera") {
      dev["settings"]["scene"]["size"] = 32;
      dev["settings"]["scene"]["perturbed_rig_seed"] = 3;
      dev["settings"]["scene"]["drift_max_px"] = 0;
    }
  rig["calibration"] = "cal";
  writeJsonFile(d / "rig.json", rig);
  Rig nominal;
  nominal.name = "simulated";
  nominal.lights = defaultDomeLayout();
  nominal.camera.width = nominal.camera.height = 32;
  {
    calibration::CalibrationFile c = calibration::CalibrationFile::openOrCreate(d / "cal", nominal);
    c.setSection("stage", {{"normal", vec(Eigen::Vector3d(0.01, -0.005, 1).normalized())}});
  }
  StandardPlanOptions po;
  po.point_lights = false;
  po.sh_patterns = false;
  po.all_on_every = 0;
  writeJsonFile(d / "plan.json", standardCapturePlan(nominal, po).toJson());

  ASSERT_EQ(run("capture --rig " + (d / "rig.json").string() + " --plan " + (d / "plan.json").string() + " --out " +
                    (d / "s").string() + " --time-scale 0 --fixed-exposures",
                d / "cap.txt"),
            0)
      << slurp(d / "cap.txt");
  {
    const Session s = Session::open(d / "s");
    EXPECT_EQ(s.calibration()["revision"].get<int>(), 1) << s.calibration().dump();
    EXPECT_NEAR(s.rig().camera.view.x(), -0.01 / std::sqrt(1 + 1e-4 + 2.5e-5), 1e-9);
    EXPECT_TRUE(fs::exists(d / "s" / "ground_truth" / "rig_truth.json"));  // the simulated scene's truth
    bool applied = false;
    for (const auto& h : s.history()) applied = applied || h.step == "calibrate apply";
    EXPECT_TRUE(applied);
  }
  // Re-processing with another calibration: from the nominal rig.
  {
    calibration::CalibrationFile c2 = calibration::CalibrationFile::openOrCreate(d / "cal2", nominal);
    c2.setSection("stage", {{"normal", {0.0, 0.0, 1.0}}});
  }
  ASSERT_EQ(run("calibrate apply " + (d / "s").string() + " " + (d / "cal2").string() + " --json", d / "apply.json"), 0)
      << slurp(d / "apply.json");
  EXPECT_NEAR(Session::open(d / "s").rig().camera.view.x(), 0.0, 1e-12);
  EXPECT_EQ(run("calibrate show " + (d / "cal2").string(), d / "show.txt"), 0);
  EXPECT_NE(slurp(d / "show.txt").find("stage"), std::string::npos);

  // A calibration of another rig (64 px camera): refused by capture and by apply, naming the files.
  Rig big = nominal;
  big.camera.width = big.camera.height = 64;
  {
    calibration::CalibrationFile c3 = calibration::CalibrationFile::openOrCreate(d / "cal3", big);
    c3.setSection("stray", {{"zenith", 0.1}, {"grazing", 0.03}});
  }
  EXPECT_EQ(run("calibrate apply " + (d / "s").string() + " " + (d / "cal3").string(), d / "bad.txt"), 3);
  EXPECT_NE(slurp(d / "bad.txt").find("another rig"), std::string::npos) << slurp(d / "bad.txt");
  rig["calibration"] = "cal3";
  writeJsonFile(d / "rig3.json", rig);
  EXPECT_EQ(run("capture --rig " + (d / "rig3.json").string() + " --plan " + (d / "plan.json").string() + " --out " +
                    (d / "s3").string() + " --time-scale 0 --fixed-exposures",
                d / "cap3.txt"),
            3);
  EXPECT_NE(slurp(d / "cap3.txt").find("rig3.json"), std::string::npos) << slurp(d / "cap3.txt");
  EXPECT_FALSE(fs::exists(d / "s3" / "session.json"));
  fs::remove_all(d);
}
