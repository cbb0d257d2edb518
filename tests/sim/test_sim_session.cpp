// Simulator: whole sessions (small): structure, ground truth, drift, resume, cancel.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/session/session.hpp"
#include "core/sim/simulate.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::sim;
namespace fs = std::filesystem;

namespace {
fs::path tmpDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("md_test_sim_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

SimOptions smallOptions() {
  SimOptions o;
  o.point_lights = 6;
  o.plan.sh_patterns = false;
  o.plan.all_on_every = 3;
  return o;
}
}  // namespace

TEST(SimSession, WritesACompleteSessionThatOpensCleanly) {
  const fs::path dir = tmpDir("complete");
  SimOptions o = smallOptions();
  o.plan.sh_patterns = true;
  o.keep_frames = true;
  const SimReport r = simulateSession(dir, "coin", 32, 3, o);
  EXPECT_EQ(r.conditions_written, r.conditions_total);
  // A clean simulation has nothing to warn about; the dark frame is dark by design.
  for (const auto& w : r.warnings) ADD_FAILURE() << w;
  const Session s = Session::open(dir, Session::Mode::ReadOnly);
  const auto problems = s.check();
  for (const auto& p : problems) ADD_FAILURE() << p.file << ": " << p.field << ": " << p.reason;
  EXPECT_EQ(s.rig().lights.size(), 374u);
  EXPECT_EQ(s.rig().camera.width, 32);
  EXPECT_DOUBLE_EQ(s.rig().camera.pixel_pitch_um, 0.62);
  int sh = 0;
  for (const auto& c : s.plan().conditions) {
    EXPECT_TRUE(s.hasHdr(c.id)) << c.id;
    if (c.kind == ConditionKind::Pattern) ++sh;
    for (double e : s.plan().exposuresFor(c)) EXPECT_TRUE(s.hasFrame(c.id, e)) << c.id;
  }
  EXPECT_GE(sh, 30);
  // HDR values are DN/s: a lit condition's median is well above the dark one.
  const cv::Mat allon = s.readHdr("ALLON_000");
  EXPECT_GT(cv::mean(allon)[1], 1e4);
  EXPECT_LT(std::abs(cv::mean(s.readHdr("DARK"))[1]), 0.01 * cv::mean(allon)[1]);
  // Ground truth per the contract.
  const fs::path gt = s.groundTruthDir();
  for (const char* f : {"normals.exr", "height_um.exr", "material_ids.png", "materials.json", "drift.json", "sample.json",
                        "albedo.exr"})
    EXPECT_TRUE(fs::exists(gt / f)) << f;
  const Json mats = readJsonFile(gt / "materials.json");
  EXPECT_EQ(mats["materials"].size(), 3u);
  EXPECT_EQ(mats["materials"][0]["model"], "merl-sgd");
  const Json sj = readJsonFile(gt / "sample.json");
  EXPECT_EQ(sj["preset"], "coin");
  EXPECT_EQ(sj["seed"], 3);
  EXPECT_GT(sj["Ra_um"].get<double>(), 0.0);
  // Ground truth normals match finite differences of the ground truth height (interior pixels).
  const cv::Mat N = readExr(gt / "normals.exr"), H = readExr(gt / "height_um.exr");
  ASSERT_EQ(N.size(), cv::Size(32, 32));
  for (int r = 1; r < 31; ++r)
    for (int c = 1; c < 31; ++c) {
      const double gx = (H.at<float>(r, c + 1) - H.at<float>(r, c - 1)) / (2 * 0.62);
      const double gy = -(H.at<float>(r + 1, c) - H.at<float>(r - 1, c)) / (2 * 0.62);
      const cv::Vec3f n = N.at<cv::Vec3f>(r, c);
      EXPECT_NEAR(-n[0] / n[2], gx, 1e-3 * (1 + std::abs(gx)));
      EXPECT_NEAR(-n[1] / n[2], gy, 1e-3 * (1 + std::abs(gy)));
    }
  const cv::Mat ids = readImageAnyDepth(gt / "material_ids.png");
  EXPECT_EQ(ids.type(), CV_8UC1);
  // Sensor model recorded for the HDR merge.
  EXPECT_EQ(s.devices()["camera"]["bit_depth"], 12);
  ASSERT_FALSE(s.history().empty());
  EXPECT_EQ(s.history().back().step, "simulate");
  fs::remove_all(dir);
}

TEST(SimSession, ResumesAndRefusesADifferentSimulation) {
  const fs::path dir = tmpDir("resume");
  const SimOptions o = smallOptions();
  const SimReport a = simulateSession(dir, "printout", 24, 1, o);
  EXPECT_GT(a.conditions_written, 0);
  // Remove one HDR image: a rerun renders only that one.
  {
    const Session s = Session::open(dir);
    fs::remove(s.hdrPath(s.plan().ofKind(ConditionKind::Point)[0]->id));
  }
  const SimReport b = simulateSession(dir, "printout", 24, 1, o);
  EXPECT_EQ(b.conditions_written, 1);
  EXPECT_EQ(b.conditions_skipped, a.conditions_total - 1);
  EXPECT_THROW(simulateSession(dir, "printout", 24, 2, o), InputError);
  EXPECT_THROW(simulateSession(dir, "leather", 24, 1, o), InputError);
  fs::remove_all(dir);
}

TEST(SimSession, CancelStopsAndLeavesAResumableSession) {
  const fs::path dir = tmpDir("cancel");
  CancelToken tok;
  int calls = 0;
  auto progress = [&](double, const std::string&) {
    if (++calls == 4) tok.cancel();
  };
  EXPECT_THROW(simulateSession(dir, "leather", 24, 1, smallOptions(), progress, &tok), Cancelled);
  const Session s = Session::open(dir, Session::Mode::ReadOnly);
  EXPECT_TRUE(s.check().empty());
  const SimReport r = simulateSession(dir, "leather", 24, 1, smallOptions());
  EXPECT_GT(r.conditions_skipped, 0);
  EXPECT_EQ(r.conditions_skipped + r.conditions_written, r.conditions_total);
  fs::remove_all(dir);
}

TEST(SimSession, DriftInGroundTruthMatchesTheImages) {
  const fs::path dir = tmpDir("drift");
  SimOptions o = smallOptions();
  o.drift.max_px = 6;
  o.sensor.noise = false;
  o.render.stray_light = false;
  simulateSession(dir, "leather", 64, 4, o);
  const Session s = Session::open(dir, Session::Mode::ReadOnly);
  const Json d = readJsonFile(s.groundTruthDir() / "drift.json");
  const auto allon = s.plan().ofKind(ConditionKind::AllOn);
  ASSERT_GE(allon.size(), 2u);
  EXPECT_EQ(d["reference"], allon.front()->id);
  EXPECT_NEAR(d["conditions"][allon.front()->id]["dx_px"].get<double>(), 0.0, 1e-9);
  double maxd = 0;
  for (const auto& c : s.plan().conditions) {
    const Json& e = d["conditions"][c.id];
    maxd = std::max(maxd, std::hypot(e["dx_px"].get<double>(), e["dy_px"].get<double>()));
  }
  EXPECT_LE(maxd, 6.0 + 1e-9);
  EXPECT_GT(maxd, 1.0);
  // The all-on frames differ only by the drift (no noise): shifting the reference frame by the
  // recorded (dx, dy) reproduces the last all-on frame; the opposite shift does not.
  const std::string last = allon.back()->id;
  const cv::Mat a = s.readHdr(allon.front()->id), b = s.readHdr(last);
  const double dx = d["conditions"][last]["dx_px"].get<double>(), dy = d["conditions"][last]["dy_px"].get<double>();
  ASSERT_GT(std::hypot(dx, dy), 0.5);
  auto residual = [&](double sx, double sy) {
    cv::Mat w;
    const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, sx, 0, 1, sy);
    cv::warpAffine(a, w, M, a.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
    const cv::Rect in(10, 10, 44, 44);
    return cv::norm(w(in), b(in), cv::NORM_L2) / cv::norm(b(in), cv::NORM_L2);
  };
  const double good = residual(dx, dy), bad = residual(-dx, -dy), none = residual(0, 0);
  EXPECT_LT(good, 0.02);
  EXPECT_GT(bad, 3 * good);
  EXPECT_GT(none, 3 * good);
  fs::remove_all(dir);
}
