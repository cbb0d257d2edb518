#pragma once
// Helpers for the capture tests: a small simulated rig file, a short plan, session comparison.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>

#include "core/capture/standard_plan.hpp"
#include "core/session/session.hpp"
#include "core/sim/simulate.hpp"
#include "core/util/json_util.hpp"

namespace md::test {

namespace fs = std::filesystem;

inline fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("md-capture-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The shipped simulated rig (its scene drifts by up to 0.5 px over 600 s) with a `size` px scene (no
// defocus blur unless dof_um is small), `scene` merged into the scene's settings and the given
// extra settings merged into the camera's, dome's and stage's.
inline fs::path writeRig(const fs::path& dir, int size, const Json& camera = Json::object(), const Json& dome = Json::object(),
                         const Json& stage = Json::object(), double dof_um = 10000, const std::string& preset = "coin",
                         const Json& scene = Json::object()) {
  Json rig = readJsonFile(fs::path(MICRODOME_SOURCE_DIR) / "resources/rigs/simulated.json");
  for (auto& d : rig["devices"]) {
    const std::string kind = d["kind"];
    Json& s = d["settings"];
    if (kind == "camera") {
      s["scene"]["size"] = size;
      s["scene"]["preset"] = preset;
      s["scene"]["depth_of_field_um"] = dof_um;
      for (auto it = scene.begin(); it != scene.end(); ++it) s["scene"][it.key()] = it.value();
      s["world"] = "capture-test";
      for (auto it = camera.begin(); it != camera.end(); ++it) s[it.key()] = it.value();
    } else {
      s["world"] = "capture-test";
      for (auto it = (kind == "dome" ? dome : stage).begin(); it != (kind == "dome" ? dome : stage).end(); ++it) s[it.key()] = it.value();
    }
  }
  const fs::path p = dir / "rig.json";
  writeJsonFile(p, rig);
  return p;
}

// A short plan over the simulated dome: dark, all-on, two SH halves, `points` point lights spread
// over the dome, a closing all-on.
inline fs::path writePlan(const fs::path& dir, int points = 10) {
  const Rig rig = sim::simulatedRig(16, 1);
  const CapturePlan full = standardCapturePlan(rig);
  CapturePlan p;
  p.default_exposures_us = {250, 2000, 16000};
  int sh = 0, pts = 0;
  for (const auto& c : full.conditions) {
    if (c.kind == ConditionKind::Dark || c.id == "ALLON_000") p.conditions.push_back(c);
    else if (c.kind == ConditionKind::Pattern && sh < 2) p.conditions.push_back(c), ++sh;
    else if (c.kind == ConditionKind::Point && c.led % (374 / points) == 0 && pts < points) p.conditions.push_back(c), ++pts;
  }
  LightCondition last;
  last.id = "ALLON_001";
  last.kind = ConditionKind::AllOn;
  p.conditions.push_back(last);
  const fs::path f = dir / "plan.json";
  writeJsonFile(f, p.toJson());
  return f;
}

// Every frame and HDR image of `a` equals `b`'s, pixel for pixel; the same conditions and brackets.
inline void expectSameCapture(const fs::path& a, const fs::path& b) {
  const Session A = Session::open(a, Session::Mode::ReadOnly), B = Session::open(b, Session::Mode::ReadOnly);
  ASSERT_EQ(A.plan().conditions.size(), B.plan().conditions.size());
  int frames = 0;
  for (size_t i = 0; i < A.plan().conditions.size(); ++i) {
    const auto& ca = A.plan().conditions[i];
    const auto& cb = B.plan().conditions[i];
    ASSERT_EQ(ca.id, cb.id);
    ASSERT_EQ(ca.exposures_us, cb.exposures_us) << ca.id;
    for (double e : ca.exposures_us) {
      const cv::Mat fa = A.readFrame(ca.id, e), fb = B.readFrame(cb.id, e);
      ASSERT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0) << ca.id << " " << e << " us";
      ++frames;
    }
    const cv::Mat ha = A.readHdr(ca.id), hb = B.readHdr(cb.id);
    ASSERT_EQ(cv::norm(ha, hb, cv::NORM_INF), 0.0) << ca.id;
  }
  EXPECT_GT(frames, int(A.plan().conditions.size()));
}

inline std::string cli() { return std::string(MICRODOME_BINARY_DIR) + "/app/cli/microdome"; }

}  // namespace md::test
