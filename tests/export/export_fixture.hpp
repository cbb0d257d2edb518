#pragma once
// A small session for the export tests: results written directly through md::Session (heights in
// um, normals, PS albedo and optionally a two-basis fit) on a 20 x 14 grid of pitch 1.5 um.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <unistd.h>

#include "core/rig/dome_layout.hpp"
#include "core/export/pbr.hpp"
#include "core/session/session.hpp"
#include "core/svbrdf/model.hpp"

namespace md::test_export {
namespace fs = std::filesystem;

constexpr int W = 20, H = 14;
constexpr double kPitch = 1.5;

struct TempDir {
  TempDir() {
    path = fs::temp_directory_path() / ("md_export_" + std::to_string(::getpid()) + "_" + std::to_string(std::random_device{}()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path path;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline float heightAt(int r, int c) { return float(3.0 * std::sin(0.4 * c) * std::cos(0.3 * r) + 0.1 * r); }

// A session with results written directly: heights (um), normals, PS albedo and, with `fit`, a
// two-basis fit.
inline Session makeSession(const fs::path& dir, bool heights, bool fit) {
  Rig rig;
  rig.lights = defaultDomeLayout();
  rig.camera.width = W;
  rig.camera.height = H;
  rig.camera.pixel_pitch_um = kPitch;
  CapturePlan plan;
  LightCondition c;
  c.id = "L000";
  c.kind = ConditionKind::Point;
  c.led = 0;
  plan.conditions.push_back(c);
  Session s = Session::create(dir, rig, plan);
  cv::Mat h(H, W, CV_32F), n(H, W, CV_32FC3), a(H, W, CV_32FC3), w0(H, W, CV_32F), w1(H, W, CV_32F);
  for (int r = 0; r < H; ++r)
    for (int cc = 0; cc < W; ++cc) {
      h.at<float>(r, cc) = heightAt(r, cc);
      cv::Vec3f v(0.02f * float(cc - W / 2), -0.03f * float(r - H / 2), 1.0f);
      n.at<cv::Vec3f>(r, cc) = v / std::sqrt(v.dot(v));
      a.at<cv::Vec3f>(r, cc) = cv::Vec3f(100.f + float(cc), 50.f + float(r), 10.f);
      w0.at<float>(r, cc) = float(cc) / float(W - 1);
      w1.at<float>(r, cc) = 1.0f - float(cc) / float(W - 1);
    }
  if (heights) s.writeResultExr("height_um", h);
  s.writeResultExr("normals", n);
  s.writeResultExr("albedo_ps", a);
  if (fit) {
    fs::create_directories(s.resultsDir() / "svbrdf");
    s.writeResultExr("svbrdf/weights_0", w0);
    s.writeResultExr("svbrdf/weights_1", w1);
    Json b;
    b["bases"] = Json::array({Json{{"name", "basis 0"}, {"diffuse_rgb", {200.0, 100.0, 50.0}}},
                              Json{{"name", "basis 1"}, {"diffuse_rgb", {20.0, 40.0, 80.0}}}});
    s.writeResultJson("svbrdf/bases", b);
  }
  return s;
}

// The GGX alphas and specular weights of the two bases of makeFitSession.
constexpr double kAlpha0 = 0.15, kAlpha1 = 0.4, kSpec0 = 0.5, kSpec1 = 0.1;

// A basis whose tabulated NDF is GGX of `alpha` (normalised, shadowing derived from it).
inline svbrdf::Basis ggxBasis(const Eigen::Vector3d& diffuse, double specular, double alpha) {
  svbrdf::Basis b;
  b.diffuse_rgb = diffuse;
  b.specular = specular;
  for (int k = 0; k < svbrdf::kNdfBins; ++k) b.ndf[size_t(k)] = exporting::ggxNdf(svbrdf::ndfBinCentre_rad(k), alpha);
  const double s = b.specular;
  svbrdf::normaliseNdf(b);
  b.specular = s;  // the table was normalised analytically; keep the chosen weight
  svbrdf::refreshShadowing(b);
  return b;
}

// makeSession with heights and a complete two-basis fit written by saveSvbrdf: basis 0 (GGX
// kAlpha0, specular kSpec0, reddish) has weight c / (W - 1), basis 1 (GGX kAlpha1, kSpec1, bluish)
// the rest; the fit's normals are the session's.
inline Session makeFitSession(const fs::path& dir) {
  Session s = makeSession(dir, true, false);
  svbrdf::Svbrdf f;
  f.bases = {ggxBasis({0.6, 0.3, 0.1}, kSpec0, kAlpha0), ggxBasis({0.1, 0.2, 0.5}, kSpec1, kAlpha1)};
  f.bases[1].fresnel_rgb = Eigen::Vector3d(0.8, 0.9, 1.0);
  f.weights.create(H, W, CV_32FC2);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const float w0 = float(c) / float(W - 1);
      f.weights.at<cv::Vec2f>(r, c) = cv::Vec2f(w0, 1.0f - w0);
    }
  f.normals = s.readResultExr("normals");
  svbrdf::saveSvbrdf(s, f);
  return s;
}

}  // namespace md::test_export
