// Material edits of weight maps and normals (core/relight/edits.hpp), and the session's edit list
// (results/edits.json) shared with `microdome render --edit`.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <unistd.h>

#include "core/relight/edits.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::relight;
namespace fs = std::filesystem;

namespace {

constexpr int N = 48;

// Three bases; noisy, non-normalised weights (sums between 0.5 and 1.5), bumpy normals.
svbrdf::Svbrdf noisyFit(unsigned seed = 7) {
  svbrdf::Svbrdf s;
  s.bases = {svbrdf::makeBeckmannBasis({0.5, 0.3, 0.2}, 0.4, 0.1), svbrdf::makeBeckmannBasis({0.1, 0.2, 0.6}, 0.1, 0.3),
             svbrdf::makeBeckmannBasis({0.3, 0.3, 0.3}, 0.0, 0.2)};
  s.weights.create(N, N, CV_32FC3);
  s.normals.create(N, N, CV_32FC3);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::normal_distribution<double> g(0, 0.2);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      cv::Vec3f w(u(rng), u(rng), u(rng));
      w *= (0.5f + u(rng)) / (w[0] + w[1] + w[2]);
      if (c < 4) w = cv::Vec3f(0.05f, 0, 0);  // a strip with weight only in basis 0, and little
      s.weights.at<cv::Vec3f>(r, c) = w;
      Eigen::Vector3d n(0.2 * std::sin(0.3 * c) + g(rng), 0.1 * std::cos(0.2 * r) + g(rng), 1.0);
      n.normalize();
      s.normals.at<cv::Vec3f>(r, c) = cv::Vec3f(float(n.x()), float(n.y()), float(n.z()));
    }
  return s;
}

// A deep copy (Svbrdf's copy shares the maps' pixels).
svbrdf::Svbrdf clone(const svbrdf::Svbrdf& s) {
  svbrdf::Svbrdf c = s;
  c.weights = s.weights.clone();
  c.normals = s.normals.clone();
  return c;
}

cv::Mat sums(const cv::Mat& w) {
  cv::Mat s;
  cv::transform(w, s, cv::Matx13f(1, 1, 1));
  return s;
}

double maxAbsDiff(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); }

Json editsOf(const Json& op) { return Json{{"edits", Json::array({op})}}; }

// The energy of the slopes' Laplacian (high frequencies).
double slopeLaplacianEnergy(const cv::Mat& normals) {
  std::vector<cv::Mat> ch;
  cv::split(normals, ch);
  cv::Mat p = -ch[0] / ch[2], q = -ch[1] / ch[2], lp, lq;
  cv::Laplacian(p, lp, CV_32F);
  cv::Laplacian(q, lq, CV_32F);
  return cv::norm(lp, cv::NORM_L2SQR) + cv::norm(lq, cv::NORM_L2SQR);
}

struct TempDir {
  TempDir() : path(fs::temp_directory_path() / ("md_edits_" + std::to_string(::getpid()) + "_" + std::to_string(std::random_device{}()))) {
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path path;
};

}  // namespace

TEST(EditsWeights, ThresholdLeavesNoWeightBelowAndKeepsTheSums) {
  const svbrdf::Svbrdf before = noisyFit();
  svbrdf::Svbrdf s = clone(before);
  applyEdits(s, editsOf({{"op", "weights"}, {"mode", "threshold"}, {"basis", 1}, {"below", 0.3}}), "t.json", ".");
  std::vector<cv::Mat> w, w0;
  cv::split(s.weights, w);
  cv::split(before.weights, w0);
  int zeroed = 0, kept = 0;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const float v = w[1].at<float>(r, c), v0 = w0[1].at<float>(r, c);
      EXPECT_TRUE(v == 0.0f || v >= 0.3f) << r << "," << c << ": " << v;
      if (v0 < 0.3f && v0 > 0) ++zeroed;
      if (v0 >= 0.3f) {
        EXPECT_EQ(v, v0);  // above the threshold nothing changes
        ++kept;
      }
    }
  EXPECT_GT(zeroed, 200);
  EXPECT_GT(kept, 200);
  EXPECT_LT(maxAbsDiff(sums(s.weights), sums(before.weights)), 1e-5);  // every pixel keeps its sum
  // The removed weight went to the other bases in proportion: their ratio is unchanged.
  const float a = w0[0].at<float>(10, 20), b = w0[2].at<float>(10, 20);
  if (w0[1].at<float>(10, 20) < 0.3f && b > 1e-3f) {
    EXPECT_NEAR(w[0].at<float>(10, 20) / w[2].at<float>(10, 20), a / b, 1e-4);
  }
  // "above" makes the pixels where basis 1 dominates pure.
  svbrdf::Svbrdf t = clone(before);
  thresholdWeights(t, 1, 0.1, 0.6);
  cv::split(t.weights, w);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c)
      if (w0[1].at<float>(r, c) > 0.6f) {
        EXPECT_EQ(w[0].at<float>(r, c), 0.0f);
        EXPECT_EQ(w[2].at<float>(r, c), 0.0f);
      }
  EXPECT_LT(maxAbsDiff(sums(t.weights), sums(before.weights)), 1e-5);
}

TEST(EditsWeights, PaintSetsTheDiscAndKeepsTheSums) {
  const svbrdf::Svbrdf before = noisyFit();
  svbrdf::Svbrdf s = clone(before);
  const Json op = {{"op", "weights"}, {"mode", "paint"}, {"basis", 2},
                   {"strokes", Json::array({Json{{"x", 20}, {"y", 15}, {"radius_px", 6}, {"value", 0.8}},
                                            Json{{"x", 2}, {"y", 40}, {"radius_px", 3}, {"value", 0.25}}})}};
  applyEdits(s, editsOf(op), "p.json", ".");
  const cv::Mat S0 = sums(before.weights);
  int inside = 0;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const cv::Vec3f w = s.weights.at<cv::Vec3f>(r, c), w0 = before.weights.at<cv::Vec3f>(r, c);
      const float S = S0.at<float>(r, c);
      const bool in1 = (c - 20) * (c - 20) + (r - 15) * (r - 15) <= 36, in2 = (c - 2) * (c - 2) + (r - 40) * (r - 40) <= 9;
      if (in1) {
        EXPECT_NEAR(w[2], 0.8f * S, 1e-5f);
      }
      if (in2) {
        EXPECT_NEAR(w[2], 0.25f * S, 1e-5f);
      }
      if (in1 || in2) {
        ++inside;
      } else {
        EXPECT_EQ(w, w0) << "outside the discs nothing changes";
      }
      EXPECT_NEAR(w[0] + w[1] + w[2], S, 1e-5f);
    }
  EXPECT_EQ(inside, 113 + 28);  // lattice points in discs of radius 6 and 3 (one of the latter is off the map)
  // In the strip with weight only in basis 0 (x < 4), the others' share went to basis 1 alone.
  const cv::Vec3f strip = s.weights.at<cv::Vec3f>(40, 2);
  EXPECT_NEAR(strip[0], 0.75f * 0.05f, 1e-6f);
  EXPECT_NEAR(strip[2], 0.25f * 0.05f, 1e-6f);
}

TEST(EditsNormals, SmoothingLowersHighFrequenciesAndLeavesAPlane) {
  const svbrdf::Svbrdf before = noisyFit();
  svbrdf::Svbrdf s = clone(before);
  applyEdits(s, editsOf({{"op", "normals"}, {"mode", "smooth"}, {"sigma_px", 2.0}}), "s.json", ".");
  const double e0 = slopeLaplacianEnergy(before.normals), e1 = slopeLaplacianEnergy(s.normals);
  EXPECT_LT(e1, 0.1 * e0) << e0 << " -> " << e1;
  // Still unit normals facing up.
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const cv::Vec3f n = s.normals.at<cv::Vec3f>(r, c);
      EXPECT_NEAR(n.dot(n), 1.0f, 1e-5f);
      EXPECT_GT(n[2], 0.0f);
    }
  // The low frequencies stay: the mean slope is kept.
  EXPECT_NEAR(cv::mean(s.normals)[0], cv::mean(before.normals)[0], 0.01);
  // A tilted plane is unchanged.
  svbrdf::Svbrdf plane = clone(before);
  const cv::Vec3f n = cv::normalize(cv::Vec3f(0.3f, -0.2f, 1.0f));
  plane.normals.setTo(cv::Scalar(n[0], n[1], n[2]));
  const cv::Mat flat = plane.normals.clone();
  smoothNormals(plane, 5.0);
  EXPECT_LT(maxAbsDiff(plane.normals, flat), 1e-6);
  // The relief scale (scale_slopes) is kept: doubling the slopes doubles p.
  svbrdf::Svbrdf rel = clone(before);
  applyEdits(rel, editsOf({{"op", "normals"}, {"mode", "scale_slopes"}, {"scale_x", 2}, {"scale_y", 2}}), "r.json", ".");
  const cv::Vec3f a = before.normals.at<cv::Vec3f>(5, 9), b = rel.normals.at<cv::Vec3f>(5, 9);
  EXPECT_NEAR(b[0] / b[2], 2 * a[0] / a[2], 1e-5);
}

TEST(EditsErrors, NameTheFileAndThePointer) {
  svbrdf::Svbrdf s = noisyFit();
  auto message = [&](const Json& op) {
    try {
      svbrdf::Svbrdf t = clone(s);
      applyEdits(t, Json{{"edits", Json::array({Json{{"op", "tile"}, {"nx", 1}, {"ny", 1}}, op})}}, "edits.json", ".");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string m1 = message({{"op", "weights"}, {"mode", "threshold"}, {"basis", 5}, {"below", 0.1}});
  EXPECT_NE(m1.find("edits.json"), std::string::npos) << m1;
  EXPECT_NE(m1.find("/edits/1/basis"), std::string::npos) << m1;
  const std::string m2 = message({{"op", "weights"}, {"mode", "paint"}, {"basis", 0},
                                  {"strokes", Json::array({Json{{"x", 1}, {"y", 1}, {"radius_px", -2}}})}});
  EXPECT_NE(m2.find("/edits/1/strokes/0/radius_px"), std::string::npos) << m2;
  const std::string m3 = message({{"op", "normals"}, {"mode", "smooth"}, {"sigma_px", 0}});
  EXPECT_NE(m3.find("/edits/1/sigma_px"), std::string::npos) << m3;
  const std::string m4 = message({{"op", "weights"}, {"mode", "blur"}, {"basis", 0}});
  EXPECT_NE(m4.find("/edits/1/mode"), std::string::npos) << m4;
  const std::string m5 = message({{"op", "weights"}, {"mode", "threshold"}, {"basis", 0}, {"below", 0.5}, {"above", 0.2}});
  EXPECT_NE(m5.find("/edits/1/above"), std::string::npos) << m5;
  // One basis: weight edits are refused.
  svbrdf::Svbrdf one;
  one.bases = {s.bases[0]};
  one.weights = cv::Mat(4, 4, CV_32FC1, cv::Scalar(1));
  one.normals = cv::Mat(4, 4, CV_32FC3, cv::Scalar(0, 0, 1));
  EXPECT_THROW(thresholdWeights(one, 0, 0.1, std::numeric_limits<double>::quiet_NaN()), InputError);
}

TEST(EditList, RoundTripsThroughTheSessionUnderItsLock) {
  TempDir tmp;
  Rig rig;
  rig.camera.width = rig.camera.height = 8;
  CapturePlan plan;
  LightCondition c;
  c.id = "L000";
  c.kind = ConditionKind::Point;
  c.led = 0;
  rig.lights = defaultDomeLayout();
  plan.conditions.push_back(c);
  const fs::path dir = tmp.path / "S";
  Session::create(dir, rig, plan);
  EXPECT_EQ(loadEditList(sessionEditsPath(dir)), Json({{"edits", Json::array()}}));  // none yet
  const Json doc = {{"edits", Json::array({Json{{"op", "normals"}, {"mode", "smooth"}, {"sigma_px", 1.5}},
                                           Json{{"op", "swap_bases"}, {"a", 0}, {"b", 2}}})}};
  saveSessionEdits(dir, doc);
  EXPECT_EQ(loadEditList(sessionEditsPath(dir)), doc);
  // The file gives the same SVBRDF as the document.
  svbrdf::Svbrdf a = noisyFit(), b = noisyFit();
  applyEdits(a, doc, "doc", ".");
  applyEditFile(b, sessionEditsPath(dir));
  EXPECT_EQ(maxAbsDiff(a.normals, b.normals), 0.0);
  EXPECT_EQ(a.bases[0].diffuse_rgb, b.bases[0].diffuse_rgb);
  // Another writer holds the lock: refused, naming it; the file is unchanged.
  {
    const SessionLock held = SessionLock::acquire(dir, "fit");
    try {
      saveSessionEdits(dir, Json{{"edits", Json::array()}});
      FAIL() << "saved while the session was locked";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("fit"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(loadEditList(sessionEditsPath(dir)), doc);
  // A bad shape is refused on load and on save, naming the pointer.
  writeJsonFile(sessionEditsPath(dir), Json{{"edits", Json::array({Json{{"op", "recolour"}}})}});
  try {
    loadEditList(sessionEditsPath(dir));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/edits/0/op"), std::string::npos) << e.what();
  }
  EXPECT_THROW(saveSessionEdits(dir, Json{{"edit", 1}}), InputError);
}
