// Relighting and material edits of a fitted SVBRDF.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>

#include "core/relight/edits.hpp"
#include "core/relight/render.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::relight;

namespace {

Rig smallRig(int size) {
  Rig rig;
  rig.camera.width = size;
  rig.camera.height = size;
  rig.camera.pixel_pitch_um = 5.0;  // a 0.16 mm field at 32 px: light directions vary across it
  rig.reference_distance_mm = 40.0;
  Light l;
  l.position_mm = {10, -5, 30};
  rig.lights.push_back(l);
  return rig;
}

// Normals: a bumpy but smooth field with slopes up to about 0.3.
cv::Mat bumpyNormals(int size) {
  cv::Mat n(size, size, CV_32FC3);
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      const double p = 0.3 * std::sin(0.4 * c), q = 0.25 * std::cos(0.3 * r);
      Eigen::Vector3d v(-p, -q, 1);
      v.normalize();
      n.at<cv::Vec3f>(r, c) = cv::Vec3f(float(v.x()), float(v.y()), float(v.z()));
    }
  return n;
}

svbrdf::Basis lambert(const Eigen::Vector3d& rho) {
  svbrdf::Basis b;
  b.diffuse_rgb = rho;
  b.specular = 0;
  return b;
}

svbrdf::Svbrdf oneBasis(int size, const svbrdf::Basis& b) {
  svbrdf::Svbrdf s;
  s.bases = {b};
  s.weights = cv::Mat(size, size, CV_32FC1, cv::Scalar(1.0));
  s.normals = bumpyNormals(size);
  return s;
}

double stddevY(const cv::Mat& img) {
  cv::Scalar mean, sd;
  cv::meanStdDev(img.reshape(1), mean, sd);
  return sd[0];
}

}  // namespace

TEST(Relight, LambertianPointLightMatchesAnalyticCosineImage) {
  const int N = 32;
  const Rig rig = smallRig(N);
  const Eigen::Vector3d rho(0.8, 0.5, 0.2);
  const svbrdf::Svbrdf s = oneBasis(N, lambert(rho));
  RenderLight light = RenderLight::fromRig(rig, 0);
  light.intensity_rgb = {2.0, 1.0, 0.5};
  const cv::Mat img = render(s, rig, light);
  ASSERT_EQ(img.type(), CV_32FC3);
  double maxRel = 0;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const cv::Vec3f nv = s.normals.at<cv::Vec3f>(r, c);
      const Eigen::Vector3d n(nv[0], nv[1], nv[2]);
      const Eigen::Vector3d p = rig.pixelPosition_mm(c, r);
      const Eigen::Vector3d d = rig.lights[0].position_mm - p;
      const Eigen::Vector3d i = d.normalized();
      const double E = 40.0 * 40.0 / d.squaredNorm();
      for (int k = 0; k < 3; ++k) {
        const double expect = rho[k] / std::numbers::pi * std::max(0.0, n.dot(i)) * E * light.intensity_rgb[k];
        maxRel = std::max(maxRel, std::abs(img.at<cv::Vec3f>(r, c)[k] - expect) / expect);
      }
    }
  EXPECT_LT(maxRel, 1e-5);
}

TEST(Relight, DirectionalLightAndFlatNormalsGiveAConstantImage) {
  const int N = 24;
  const Rig rig = smallRig(N);
  svbrdf::Svbrdf s = oneBasis(N, lambert({0.5, 0.5, 0.5}));
  RenderLight light;
  light.kind = RenderLight::Kind::Directional;
  light.direction = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();
  const cv::Mat bumpy = render(s, rig, light);
  EXPECT_GT(stddevY(bumpy), 1e-3);  // the micro-geometry shades the image
  flattenNormals(s);
  const cv::Mat flat = render(s, rig, light);
  EXPECT_LT(stddevY(flat), 1e-6);   // no shading variation left
  EXPECT_NEAR(flat.at<cv::Vec3f>(5, 5)[1], 0.5 / std::numbers::pi * light.direction.z(), 1e-6);
}

TEST(Relight, ViewDirectionMattersForSpecularBases) {
  const int N = 16;
  const Rig rig = smallRig(N);
  svbrdf::Svbrdf s = oneBasis(N, svbrdf::makeBeckmannBasis({0.1, 0.1, 0.1}, 0.8, 0.15));
  flattenNormals(s);
  RenderLight light;
  light.kind = RenderLight::Kind::Directional;
  light.direction = Eigen::Vector3d(-0.5, 0, 0.866).normalized();
  RenderOptions mirror, away;
  mirror.view = Eigen::Vector3d(0.5, 0, 0.866).normalized();
  away.view = Eigen::Vector3d(-0.5, 0, 0.866).normalized();
  const double a = render(s, rig, light, mirror).at<cv::Vec3f>(8, 8)[1];
  const double b = render(s, rig, light, away).at<cv::Vec3f>(8, 8)[1];
  EXPECT_GT(a, 5 * b);  // the highlight sits at the mirror view
}

TEST(Relight, ReplacingABasisChangesOnlyItsPixels) {
  const int N = 20;
  const Rig rig = smallRig(N);
  svbrdf::Svbrdf s;
  s.bases = {lambert({0.7, 0.2, 0.2}), lambert({0.2, 0.7, 0.2})};
  s.weights = cv::Mat(N, N, CV_32FC2, cv::Scalar(1, 0));
  for (int r = 0; r < N; ++r)
    for (int c = N / 2; c < N; ++c) s.weights.at<cv::Vec2f>(r, c) = cv::Vec2f(0, 1);
  s.normals = bumpyNormals(N);
  const RenderLight light = RenderLight::fromRig(rig, 0);
  const cv::Mat before = render(s, rig, light);
  const Json edits = Json::parse(R"({"edits": [{"op": "basis", "index": 1, "diffuse_rgb": [0.1, 0.1, 0.9]}]})");
  applyEdits(s, edits, "inline", ".");
  const cv::Mat after = render(s, rig, light);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const cv::Vec3f a = before.at<cv::Vec3f>(r, c), b = after.at<cv::Vec3f>(r, c);
      if (c < N / 2) {
        EXPECT_EQ(a, b) << "pixel " << c << "," << r << " of the untouched basis changed";
      } else {
        EXPECT_GT(b[2], 2 * a[2]);
        EXPECT_LT(b[1], a[1]);
      }
    }
  // Swapping the two bases swaps the colours of the halves.
  applyEdits(s, Json::parse(R"({"edits": [{"op": "swap_bases", "a": 0, "b": 1}]})"), "inline", ".");
  const cv::Mat swapped = render(s, rig, light);
  EXPECT_GT(swapped.at<cv::Vec3f>(3, 2)[2], swapped.at<cv::Vec3f>(3, 2)[0]);
}

TEST(Relight, TilingSizeAndMirroredSeams) {
  const int N = 10;
  svbrdf::Svbrdf s = oneBasis(N, lambert({0.5, 0.5, 0.5}));
  s.bases.push_back(lambert({0.1, 0.1, 0.1}));
  s.weights = cv::Mat(N, N, CV_32FC2);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) s.weights.at<cv::Vec2f>(r, c) = cv::Vec2f(float(c) / N, float(r) / N);
  const svbrdf::Svbrdf t = tile(s, 3, 2, true);
  EXPECT_EQ(t.weights.cols, 3 * N);
  EXPECT_EQ(t.weights.rows, 2 * N);
  EXPECT_EQ(t.normals.size(), t.weights.size());
  for (int r = 0; r < N; ++r) {
    // Across the vertical seam between tiles 0 and 1 the maps continue mirrored.
    EXPECT_EQ(t.weights.at<cv::Vec2f>(r, N), s.weights.at<cv::Vec2f>(r, N - 1));
    EXPECT_EQ(t.weights.at<cv::Vec2f>(r, N - 1), t.weights.at<cv::Vec2f>(r, N));
    const cv::Vec3f a = s.normals.at<cv::Vec3f>(r, N - 1), b = t.normals.at<cv::Vec3f>(r, N);
    EXPECT_FLOAT_EQ(b[0], -a[0]);  // mirrored geometry: x slope flips
    EXPECT_FLOAT_EQ(b[1], a[1]);
    // Tile 2 repeats tile 0.
    EXPECT_EQ(t.weights.at<cv::Vec2f>(r, 2 * N + 3), s.weights.at<cv::Vec2f>(r, 3));
  }
  for (int c = 0; c < N; ++c) {
    EXPECT_EQ(t.weights.at<cv::Vec2f>(N, c), s.weights.at<cv::Vec2f>(N - 1, c));
    EXPECT_FLOAT_EQ(t.normals.at<cv::Vec3f>(N, c)[1], -s.normals.at<cv::Vec3f>(N - 1, c)[1]);
  }
  // Plain repetition: the seam jumps.
  const svbrdf::Svbrdf rep = tile(s, 2, 1, false);
  EXPECT_EQ(rep.weights.at<cv::Vec2f>(0, N), s.weights.at<cv::Vec2f>(0, 0));
  EXPECT_THROW(tile(s, 0, 1, true), InputError);
}

TEST(Relight, AnisotropicSlopeScaling) {
  const int N = 8;
  svbrdf::Svbrdf s = oneBasis(N, lambert({0.5, 0.5, 0.5}));
  const cv::Mat before = s.normals.clone();
  scaleNormalSlopes(s, 3.0, 0.5);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const cv::Vec3f a = before.at<cv::Vec3f>(r, c), b = s.normals.at<cv::Vec3f>(r, c);
      EXPECT_NEAR(b[0] / b[2], 3.0 * a[0] / a[2], 1e-5);
      EXPECT_NEAR(b[1] / b[2], 0.5 * a[1] / a[2], 1e-5);
      EXPECT_NEAR(cv::norm(b), 1.0, 1e-5);
    }
}

TEST(Relight, NdfEditKeepsAlbedoAndMonotonicity) {
  svbrdf::Basis b = svbrdf::makeBeckmannBasis({0.1, 0.1, 0.1}, 0.5, 0.1);
  const double before = svbrdf::ndfProjectedIntegral(b.ndf);
  const double at10 = svbrdf::ndfAt(b, 10 * std::numbers::pi / 180), at0 = b.ndf[0];
  editNdf(b, 2.0, 0.0);
  EXPECT_NEAR(svbrdf::ndfProjectedIntegral(b.ndf), before, 1e-9 * before + 1e-9);
  for (int i = 1; i < svbrdf::kNdfBins; ++i) EXPECT_LE(b.ndf[size_t(i)], b.ndf[size_t(i - 1)]);
  EXPECT_GT(svbrdf::ndfAt(b, 10 * std::numbers::pi / 180), at10);  // a wider lobe
  EXPECT_LT(b.ndf[0], at0);                                          // with a lower peak
  EXPECT_THROW(editNdf(b, -1.0, 0.0), InputError);
  // a basis with one NDF per colour channel: every channel's lobe is widened the same way
  svbrdf::Basis pc = svbrdf::makeBeckmannBasis({0.1, 0.1, 0.1}, 1.0, 0.1);
  svbrdf::makePerChannel(pc);
  pc.ndf_rgb[2] = svbrdf::makeBeckmannBasis({0.1, 0.1, 0.1}, 1.0, 0.3).ndf;
  svbrdf::refreshShadowing(pc);
  const double peakR = pc.ndf_rgb[0][0], peakB = pc.ndf_rgb[2][0];
  editNdf(pc, 2.0, 0.0);
  EXPECT_LT(pc.ndf_rgb[0][0], peakR);
  EXPECT_LT(pc.ndf_rgb[2][0], peakB);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(svbrdf::ndfProjectedIntegral(pc.ndf_rgb[size_t(c)]), 1.0, 1e-3) << c;
  EXPECT_GT(pc.ndf_rgb[0][0], pc.ndf_rgb[2][0]);  // red stays the narrower lobe
}

TEST(Relight, BadEditFilesGiveClearErrors) {
  svbrdf::Svbrdf s = oneBasis(4, lambert({0.5, 0.5, 0.5}));
  try {
    applyEdits(s, Json::parse(R"({"edits": [{"op": "melt"}]})"), "e.json", ".");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("e.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("/edits/0/op"), std::string::npos);
  }
  EXPECT_THROW(applyEdits(s, Json::parse(R"({"edits": [{"op": "basis", "index": 3}]})"), "e.json", "."), InputError);
  EXPECT_THROW(applyEdits(s, Json::parse(R"({"edits": [{"op": "normals", "mode": "wobbly"}]})"), "e.json", "."), InputError);
  EXPECT_THROW(applyEdits(s, Json::parse(R"({"edits": [{"op": "replace_basis", "index": 0, "from": "nope.json"}]})"), "e.json", "."), InputError);
  EXPECT_THROW(applyEditFile(s, "/nonexistent/edits.json"), IoError);
}

TEST(Relight, BadLightsAndMapsAreRefused) {
  const Rig rig = smallRig(4);
  svbrdf::Svbrdf s = oneBasis(4, lambert({0.5, 0.5, 0.5}));
  RenderLight below;
  below.position_mm = {0, 0, -1};
  EXPECT_THROW(render(s, rig, below), InputError);
  RenderLight nan;
  nan.position_mm = {std::nan(""), 0, 10};
  EXPECT_THROW(render(s, rig, nan), InputError);
  svbrdf::Svbrdf bad = s;
  bad.weights = cv::Mat(4, 4, CV_32FC2, cv::Scalar(1, 1));
  EXPECT_THROW(render(bad, rig, RenderLight{}), InputError);
}

// Cast shadows of the relief: a 40 um wall across the field, lit from a low directional light on
// its +x side, shades a band on its far side whose width is the wall height / tan(elevation); flat
// normals so only the shadow changes the image. A light straight above casts none.
TEST(Relight, CastShadowsBehindAWallHaveTheGeometricLength) {
  const int N = 64;
  const Rig rig = smallRig(N);  // 5 um pixels
  svbrdf::Svbrdf s = oneBasis(N, lambert({0.5, 0.5, 0.5}));
  flattenNormals(s);
  cv::Mat h(N, N, CV_32FC1, cv::Scalar(0.0f));
  h.colRange(40, 42).setTo(40.0f);  // the wall, columns 40-41
  RenderLight light;
  light.kind = RenderLight::Kind::Directional;
  const double elev = 30.0 * std::numbers::pi / 180.0;
  light.direction = Eigen::Vector3d(std::cos(elev), 0.0, std::sin(elev));  // from +x (the right)
  RenderOptions ro;
  ro.height_um = h;
  const cv::Mat lit = render(s, rig, light, ro);
  ro.cast_shadows = true;
  const cv::Mat shadowed = render(s, rig, light, ro);
  const cv::Mat vis = castShadowVisibility(h, rig, light);
  // expected shadow length: 40 um / tan(30 deg) = 69.3 um = 13.9 px to the left of the wall
  const int row = N / 2;
  int dark = 0;
  for (int c = 0; c < 40; ++c)
    if (vis.at<float>(row, c) < 0.5f) ++dark;
  EXPECT_NEAR(dark, 13.9, 1.5);
  EXPECT_FLOAT_EQ(vis.at<float>(row, 45), 1.0f);  // the lit side
  EXPECT_FLOAT_EQ(vis.at<float>(row, 10), 1.0f);  // beyond the shadow
  EXPECT_EQ(shadowed.at<cv::Vec3f>(row, 35)[0], 0.0f);
  EXPECT_GT(lit.at<cv::Vec3f>(row, 35)[0], 0.0f);
  EXPECT_FLOAT_EQ(shadowed.at<cv::Vec3f>(row, 10)[0], lit.at<cv::Vec3f>(row, 10)[0]);
  // straight above: nothing shadowed
  light.direction = Eigen::Vector3d(0, 0, 1);
  EXPECT_EQ(cv::countNonZero(castShadowVisibility(h, rig, light) < 1.0f), 0);
  // without a height map the option has no effect
  RenderOptions noH;
  noH.cast_shadows = true;
  light.direction = Eigen::Vector3d(std::cos(elev), 0.0, std::sin(elev));
  EXPECT_EQ(cv::norm(render(s, rig, light, noH), lit, cv::NORM_INF), 0.0);
}
