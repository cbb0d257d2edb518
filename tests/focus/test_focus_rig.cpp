// devices/focus on the simulated rig: the three focus measures compared by autofocus over 12
// simulated scenes and starts (the default must land within a quarter of the depth of field of the
// true focus, in at most 25 frames); a focus stack with its truth, fused by the CLI within the
// targets; moves beyond the stage's limits are refused clearly; the CLI's autofocus.
#include <gtest/gtest.h>

#include <QCoreApplication>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "core/focus/stack_file.hpp"
#include "core/util/error.hpp"
#include "devices/api/sync.hpp"
#include "devices/capture/capture_setup.hpp"
#include "devices/focus/focus_control.hpp"
#include "devices/rig/rig_file.hpp"
#include "devices/sim/sim_world.hpp"
#include "devices_api/device_test_util.hpp"
#include "focus/focus_test_util.hpp"

using namespace md;
using namespace md::focus;
namespace fs = std::filesystem;

namespace {

struct OpenRig {
  dev::RigDevices devices;
  dev::SimWorld* sim = nullptr;
  explicit OpenRig(const fs::path& rig) {
    dev::test::app();
    dev::registerBuiltinDrivers();
    devices = dev::createRig(dev::RigFile::load(rig));
    sim = capture::simulatedWorld(devices);
    if (sim) sim->setTimeScale(0.0);
    for (dev::Device* d : devices.all())
      if (d) dev::openSync(*d, 15000);
  }
  ~OpenRig() { capture::closeRig(devices); }
};

std::string run(const std::string& cmd, int* rc) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  const int st = p ? pclose(p) : -1;
  *rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

}  // namespace

TEST(Autofocus, MeasuresComparedOverSimulatedScenes) {
  const fs::path dir = test::focusDir("af");
  const double dof = 20.0;
  const std::vector<std::string> presets{"coin", "banknote", "printout", "leather"};
  std::map<Measure, std::vector<double>> errors;
  std::map<Measure, int> max_frames;
  std::ostringstream table;
  table << std::fixed << std::setprecision(1);
  int scene = 0;
  for (unsigned long long seed = 1; seed <= 3; ++seed)
    for (const auto& preset : presets) {
      ++scene;
      const double focus = -300.0 + 53.0 * scene;           // the true focus (stage Z)
      const double start = focus + ((scene % 2) ? 1 : -1) * (120.0 + 29.0 * scene);  // up to 470 um away
      const fs::path rig = test::writeFocusRig(dir, "af-" + std::to_string(scene), preset, seed, 80, dof, focus);
      OpenRig r(rig);
      table << preset << " seed " << seed << " focus " << focus << " start " << start << ":";
      for (Measure m : allMeasures()) {
        dev::moveAbsoluteSync(*r.devices.stage, dev::Axis::Z, start);
        AutofocusOptions o;
        o.measure = m;
        const AutofocusResult a = autofocus(r.devices, o, r.sim);
        errors[m].push_back(a.z_um - focus);
        max_frames[m] = std::max(max_frames[m], a.frames);
        table << "  " << measureName(m) << " " << std::showpos << a.z_um - focus << std::noshowpos << " (" << a.frames << ")";
      }
      table << "\n";
    }
  std::cout << table.str();
  for (Measure m : allMeasures()) {
    double worst = 0, ss = 0;
    for (double e : errors[m]) worst = std::max(worst, std::abs(e)), ss += e * e;
    std::cout << measureName(m) << ": worst " << worst << " um, RMS " << std::sqrt(ss / errors[m].size()) << " um, at most "
              << max_frames[m] << " frames over " << errors[m].size() << " scenes\n";
    RecordProperty(std::string(measureName(m)) + "_worst_um", std::to_string(worst));
  }
  EXPECT_GE(errors[kDefaultMeasure].size(), 10u);
  for (double e : errors[kDefaultMeasure]) EXPECT_LE(std::abs(e), dof / 4) << "default measure " << measureName(kDefaultMeasure);
  EXPECT_LE(max_frames[kDefaultMeasure], 25);
  fs::remove_all(dir);
}

TEST(FocusStack, SimulatedStackFusesWithinTheTargets) {
  const fs::path dir = test::focusDir("stack");
  // The coin's relief spans more than the depth of field (4 um here), so every slice is partly blurred.
  const fs::path rig = test::writeFocusRig(dir, "stack", "coin", 2, 96, 4.0, 0.0, 0.15, 8.0);
  fs::path out = dir / "S";
  {
    OpenRig r(rig);
    cv::Mat z = r.sim->scene().inFocusStageZ();
    double zmin = 0, zmax = 0;
    cv::minMaxLoc(z, &zmin, &zmax);
    std::cout << "in-focus Z spans " << zmin << " .. " << zmax << " um\n";
    EXPECT_GT(zmax - zmin, 4.0 * 3);
    StackOptions so;
    so.from_um = std::floor(zmin / 10) * 10 - 10;
    so.to_um = std::ceil(zmax / 10) * 10 + 10;
    so.step_um = 10;
    so.out = out;
    const StackReport rep = captureStack(r.devices, so, r.sim);
    EXPECT_TRUE(rep.truth);
    EXPECT_GE(rep.frames, 4);
    const StackFile sf = StackFile::load(out);
    EXPECT_EQ(int(sf.frames.size()), rep.frames);
    EXPECT_TRUE(sf.truth_all_in_focus.has_value());
    EXPECT_TRUE(fs::exists(out / *sf.truth_focus_z));
  }
  int rc = 0;
  const std::string text = run(test::cli() + " focus fuse " + out.string() + " --out " + (dir / "fused.png").string() + " --depth " +
                                   (dir / "depth.exr").string() + " --json",
                               &rc);
  ASSERT_EQ(rc, 0) << text;
  const auto j = text.find('{');
  ASSERT_NE(j, std::string::npos) << text;
  const Json doc = Json::parse(text.substr(j));
  std::cout << doc.dump(2) << "\n";
  EXPECT_GE(doc["truth"]["psnr_db"].get<double>(), 35.0);
  EXPECT_LE(doc["truth"]["depth_rmse_um"].get<double>(), 5.0);
  EXPECT_TRUE(fs::exists(dir / "fused.png"));
  EXPECT_TRUE(fs::exists(dir / "depth.exr"));
  fs::remove_all(dir);
}

TEST(FocusStack, MovesBeyondTheStageLimitsAreRefused) {
  const fs::path dir = test::focusDir("limits");
  const fs::path rig = test::writeFocusRig(dir, "limits", "coin", 1, 48, 20.0, 0.0);
  OpenRig r(rig);
  StackOptions so;
  so.from_um = 0;
  so.to_um = 2500;  // the simulated stage ends at 2000 um
  so.step_um = 100;
  so.out = dir / "S";
  try {
    captureStack(r.devices, so, r.sim);
    FAIL() << "a stack beyond the limits was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("beyond the stage's limits"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "S"));
  AutofocusOptions ao;
  ao.start_um = -3000;
  try {
    autofocus(r.devices, ao, r.sim);
    FAIL() << "an autofocus from beyond the limits ran";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("beyond the stage's limits"), std::string::npos) << e.what();
  }
  // The stage itself refuses too, with its reason.
  EXPECT_THROW(dev::moveAbsoluteSync(*r.devices.stage, dev::Axis::Z, 2100), dev::DeviceFailure);
  fs::remove_all(dir);
}

TEST(FocusCli, AutoFindsTheFocusAndStackRefusesBadRanges) {
  const fs::path dir = test::focusDir("cli");
  const fs::path rig = test::writeFocusRig(dir, "cli", "printout", 4, 64, 20.0, 120.0);
  int rc = 0;
  std::string text = run(test::cli() + " focus auto --rig " + rig.string() + " --time-scale 0 --json", &rc);
  ASSERT_EQ(rc, 0) << text;
  const Json doc = Json::parse(text.substr(text.find('{')));
  EXPECT_NEAR(doc["z_um"].get<double>(), 120.0, 5.0);
  EXPECT_LE(doc["frames"].get<int>(), 25);
  text = run(test::cli() + " focus auto --rig " + rig.string() + " --measure sobel", &rc);
  EXPECT_EQ(rc, 2) << text;
  text = run(test::cli() + " focus stack --rig " + rig.string() + " --from-um 0 --to-um 9000 --out " + (dir / "S").string() + " --time-scale 0", &rc);
  EXPECT_EQ(rc, 3) << text;
  EXPECT_NE(text.find("beyond the stage's limits"), std::string::npos) << text;
  text = run(test::cli() + " focus fuse " + (dir / "nothing.png").string() + " --out " + (dir / "f.png").string(), &rc);
  EXPECT_EQ(rc, 3) << text;
  fs::remove_all(dir);
}
