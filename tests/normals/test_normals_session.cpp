// The session step: method choice, outputs, history, evaluator.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "core/image/exr_io.hpp"
#include "core/normals/normals_session.hpp"
#include "core/sh/sh.hpp"
#include "core/util/error.hpp"
#include "scene.hpp"

using namespace md;
using namespace md::normals;
namespace fs = std::filesystem;

namespace {
struct TempDir {
  TempDir() {
    path = fs::temp_directory_path() / ("md_normals_" + std::to_string(std::random_device{}()));
    fs::create_directories(path);
  }
  ~TempDir() { std::error_code ec; fs::remove_all(path, ec); }
  fs::path path;
};
}  // namespace

TEST(NormalsSession, ShAndPsWriteResultsHistoryAndEvaluate) {
  TempDir tmp;
  const int n = 16;
  Rig rig = mdtest::domeRig(n);
  CapturePlan plan;
  plan.conditions = sh::shPatternConditions(rig);
  for (size_t k = 0; k < rig.lights.size(); k += 6) {
    LightCondition c;
    c.id = pointConditionId(static_cast<int>(k));
    c.kind = ConditionKind::Point;
    c.led = static_cast<int>(k);
    plan.conditions.push_back(c);
  }
  Session s = Session::create(tmp.path / "S", rig, plan);
  const cv::Mat truth = mdtest::bumpNormals(n, 25);
  std::vector<cv::Mat> led(rig.lights.size());
  for (size_t k = 0; k < led.size(); ++k) led[k] = mdtest::renderLed(rig, k, truth, mdtest::Material{0.5, 0.1, 0.2});
  EXPECT_THROW(computeSessionNormals(s, {}), InputError);  // no HDR yet
  for (const auto& c : plan.conditions) {
    HdrInfo info;
    info.condition = c.id;
    info.exposures_us = {1000};
    s.writeHdr(info, mdtest::renderCondition(rig, c, led), false);
  }
  EXPECT_TRUE(evaluateSessionNormals(s).is_null());
  const auto rsh = computeSessionNormals(s, {});
  EXPECT_EQ(rsh.method, Method::Sh);
  EXPECT_EQ(rsh.summary["shadows"], "ps");  // cast shadows from the PS relief by default
  EXPECT_TRUE(rsh.summary.contains("shadow_relief_seconds"));
  EXPECT_TRUE(s.hasResult("normals_sh.exr"));
  EXPECT_TRUE(s.hasResult("normals.exr"));
  // the photometric-stereo normals computed for the cast shadows are kept for the SVBRDF fit
  EXPECT_TRUE(s.hasResult("normals_ps.exr"));
  EXPECT_TRUE(s.hasResult("residual_ps.exr"));
  EXPECT_TRUE(rsh.summary.value("ps_normals_written", false));
  const cv::Mat psBySh = s.readResultExr("normals_ps");
  SessionNormalsOptions ps;
  ps.method = Method::Ps;
  computeSessionNormals(s, ps);
  EXPECT_TRUE(s.hasResult("normals_ps.exr"));
  EXPECT_TRUE(s.hasResult("albedo_ps.exr"));
  EXPECT_EQ(cv::norm(s.readResultExr("normals_ps"), psBySh, cv::NORM_INF), 0.0);  // the same PS either way
  EXPECT_EQ(s.history().back().step, "normals");
  EXPECT_EQ(s.history().back().parameters["method"], "ps");

  fs::create_directories(s.groundTruthDir());
  writeExr(s.groundTruthDir() / "normals.exr", truth, ExrWriteOptions{.half = false});
  const Json e = evaluateSessionNormals(s);
  ASSERT_TRUE(e.is_object());
  EXPECT_TRUE(e.contains("mean_deg"));
  EXPECT_LT(e["sh"]["mean_deg"].get<double>(), 3.0);
  EXPECT_LT(e["ps"]["mean_deg"].get<double>(), 8.0);
  EXPECT_EQ(e["pixels"].get<long long>(), n * n);
  EXPECT_THROW(parseMethod("lambert"), InputError);
  EXPECT_EQ(parseShadows("sh"), ShShadows::FromSh);
  EXPECT_THROW(parseShadows("maybe"), InputError);
  // Without the relief and with it from a first SH pass: both still fit this unshadowed bump.
  for (ShShadows sh : {ShShadows::None, ShShadows::FromSh}) {
    SessionNormalsOptions o;
    o.method = Method::Sh;
    o.sh_shadows = sh;
    const auto r = computeSessionNormals(s, o);
    EXPECT_EQ(r.summary["shadows"], shadowsName(sh));
    EXPECT_LT(evaluateSessionNormals(s)["sh"]["mean_deg"].get<double>(), 3.0) << shadowsName(sh);
  }
}
