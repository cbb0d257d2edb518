// The interactive relighting cache against the exact renderer, environment lighting against its
// analytic values, and the enhancement modes' effects.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/relight/edits.hpp"
#include "core/relight/enhance.hpp"
#include "core/relight/interactive.hpp"
#include "core/relight/render.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::relight;

namespace {

constexpr double kPi = std::numbers::pi;

Rig grid(int size, double pitch_um = 5.0) {
  Rig rig;
  rig.camera.width = size;
  rig.camera.height = size;
  rig.camera.pixel_pitch_um = pitch_um;
  rig.reference_distance_mm = 40.0;
  return rig;
}

// Varied normals: slopes up to about 0.9 (42 degrees), in every azimuth.
cv::Mat variedNormals(int size) {
  cv::Mat n(size, size, CV_32FC3);
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      const double p = 0.6 * std::sin(0.21 * c + 0.4 * std::cos(0.13 * r)), q = 0.65 * std::cos(0.17 * r - 0.3 * std::sin(0.11 * c));
      Eigen::Vector3d v(-p, -q, 1);
      v.normalize();
      n.at<cv::Vec3f>(r, c) = cv::Vec3f(float(v.x()), float(v.y()), float(v.z()));
    }
  return n;
}

// K = 3: a sharp APS lobe, a broad coloured one with a Fresnel slope, and a basis with one NDF per
// colour channel; smooth mixtures of them.
svbrdf::Svbrdf syntheticSvbrdf(int size) {
  svbrdf::Svbrdf s;
  s.bases.push_back(svbrdf::makeBeckmannBasis({0.25, 0.2, 0.15}, 0.8, 0.07));
  svbrdf::Basis b1 = svbrdf::makeBeckmannBasis({0.5, 0.35, 0.1}, 0.4, 0.3, {1.0, 0.8, 0.5});
  b1.fresnel_slope = 1.5;
  s.bases.push_back(b1);
  svbrdf::Basis b2 = svbrdf::makeBeckmannBasis({0.1, 0.3, 0.4}, 0.6, 0.15);
  svbrdf::makePerChannel(b2);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < svbrdf::kNdfBins; ++k) b2.ndf_rgb[size_t(c)][size_t(k)] = svbrdf::beckmannNdf(svbrdf::ndfBinCentre_rad(k), 0.1 + 0.08 * c);
  svbrdf::normaliseNdf(b2);
  svbrdf::refreshShadowing(b2);
  s.bases.push_back(b2);
  s.weights.create(size, size, CV_32FC3);
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      const double a = 0.5 + 0.5 * std::sin(0.09 * c + 0.05 * r), b = 0.5 + 0.5 * std::cos(0.07 * r);
      s.weights.at<cv::Vec3f>(r, c) = cv::Vec3f(float(a * b), float((1 - a) * b), float(1 - b));
    }
  s.normals = variedNormals(size);
  return s;
}

double psnr(const cv::Mat& ref, const cv::Mat& test) {
  double peak = 0;
  cv::minMaxLoc(ref.reshape(1), nullptr, &peak);
  cv::Mat d;
  cv::absdiff(ref, test, d);
  d = d.mul(d);
  const cv::Scalar m = cv::mean(d);
  const double mse = (m[0] + m[1] + m[2]) / 3;
  return 10 * std::log10(peak * peak / std::max(mse, 1e-300));
}

RenderLight directional(double elev_deg, double az_deg, double intensity = 1.0) {
  RenderLight l;
  l.kind = RenderLight::Kind::Directional;
  const double e = elev_deg * kPi / 180, a = az_deg * kPi / 180;
  l.direction = {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
  l.intensity_rgb = Eigen::Vector3d::Constant(intensity);
  return l;
}

}  // namespace

TEST(RelightCache, DirectionalAgreesWithExactRender) {
  const int N = 96;
  const svbrdf::Svbrdf s = syntheticSvbrdf(N);
  const Rig g = grid(N);
  const RelightCache cache(s, g);
  ASSERT_EQ(cache.size(), cv::Size(N, N));
  double worst = 1e9;
  for (const auto& [elev, az] : std::vector<std::pair<double, double>>{{20, 10}, {45, 130}, {70, -60}, {88, 0}}) {
    const RenderLight l = directional(elev, az, 2.0);
    const cv::Mat ref = render(s, g, l);
    const cv::Mat fast = cache.render(l);
    double peak = 0;
    cv::minMaxLoc(ref.reshape(1), nullptr, &peak);
    ASSERT_GT(peak, 0.1);  // lit: the comparison means something
    worst = std::min(worst, psnr(ref, fast));
  }
  EXPECT_GE(worst, 45.0);
  RecordProperty("worst_psnr_db", std::to_string(worst));
}

TEST(RelightCache, PointLightAndObliqueViewAgreeWithExactRender) {
  const int N = 80;
  const svbrdf::Svbrdf s = syntheticSvbrdf(N);
  const Rig g = grid(N, 10.0);  // a 0.8 mm field
  RenderLight near;
  near.kind = RenderLight::Kind::Point;
  near.position_mm = {0.3, -0.2, 1.0};  // 1 mm above: the direction turns by about 40 degrees across the field
  near.reference_distance_mm = 1.0;
  RenderLight far = near;
  far.position_mm = {15, 20, 25};
  far.reference_distance_mm = 40;
  for (const Eigen::Vector3d& view : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.2, -0.1, 1).normalized()}) {
    InteractiveOptions io;
    io.view = view;
    RenderOptions ro;
    ro.view = view;
    const RelightCache cache(s, g, io);
    for (const RenderLight& l : {near, far}) {
      const double p = psnr(render(s, g, l, ro), cache.render(l));
      EXPECT_GE(p, 45.0) << "light at " << l.position_mm.transpose() << ", view " << view.transpose();
    }
  }
}

TEST(RelightCache, PointLightOverAReliefAgreesWithExactRender) {
  // heights change the pixels' positions, hence a near light's direction and fall-off
  const int N = 64;
  const svbrdf::Svbrdf s = syntheticSvbrdf(N);
  const Rig g = grid(N, 10.0);
  cv::Mat h(N, N, CV_32FC1);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) h.at<float>(r, c) = float(300.0 * std::sin(0.1 * c) * std::cos(0.08 * r));  // +-300 um
  RenderLight near;
  near.position_mm = {-0.2, 0.3, 0.8};
  near.reference_distance_mm = 1.0;
  InteractiveOptions io;
  io.height_um = h;
  RenderOptions ro;
  ro.height_um = h;
  const cv::Mat ref = render(s, g, near, ro);
  const double withHeights = psnr(ref, RelightCache(s, g, io).render(near));
  EXPECT_GE(withHeights, 45.0);
  EXPECT_LT(psnr(ref, RelightCache(s, g).render(near)), withHeights - 20);  // the heights matter here
}

TEST(RelightCache, VgrooveBasisAgreesWithExactRender) {
  const int N = 64;
  svbrdf::Svbrdf s;
  s.bases.push_back(svbrdf::makeBeckmannBasis({0.3, 0.3, 0.3}, 0.7, 0.12, Eigen::Vector3d::Ones(), false));
  s.weights = cv::Mat(N, N, CV_32FC1, cv::Scalar(1.0f));
  s.normals = variedNormals(N);
  const Rig g = grid(N);
  const RelightCache cache(s, g);
  for (double elev : {30.0, 75.0}) {
    const RenderLight l = directional(elev, 40);
    EXPECT_GE(psnr(render(s, g, l), cache.render(l)), 45.0) << elev;
  }
}

TEST(RelightCache, DownsampledCacheIsSmallerAndAgreesOnAverage) {
  const int N = 96;
  const svbrdf::Svbrdf s = syntheticSvbrdf(N);
  InteractiveOptions io;
  io.downsample = 2;
  const RelightCache small(s, grid(N), io);
  EXPECT_EQ(small.size(), cv::Size(N / 2, N / 2));
  EXPECT_DOUBLE_EQ(small.grid().camera.pixel_pitch_um, 10.0);
  const RenderLight l = directional(50, 30);
  const cv::Scalar a = cv::mean(small.render(l)), b = cv::mean(render(s, grid(N), l));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 0.05 * b[c]);
}

TEST(RelightCache, RejectsBadInput) {
  svbrdf::Svbrdf s = syntheticSvbrdf(8);
  InteractiveOptions io;
  io.downsample = 0;
  EXPECT_THROW(RelightCache(s, grid(8), io), InputError);
  s.weights = cv::Mat(8, 8, CV_32FC2, cv::Scalar::all(0.5));
  EXPECT_THROW(RelightCache(s, grid(8)), InputError);
  const RelightCache ok(syntheticSvbrdf(8), grid(8));
  RenderLight below = directional(-10, 0);
  EXPECT_THROW(ok.render(below), InputError);
  EXPECT_THROW(RelightCache().render(directional(40, 0)), InputError);
}

// ---- environment maps ----

namespace {
svbrdf::Svbrdf lambertian(int size, const Eigen::Vector3d& n) {
  svbrdf::Svbrdf s;
  svbrdf::Basis b;
  b.diffuse_rgb = {0.5, 0.5, 0.5};
  s.bases.push_back(b);
  s.weights = cv::Mat(size, size, CV_32FC1, cv::Scalar(1.0f));
  s.normals = cv::Mat(size, size, CV_32FC3, cv::Scalar(n.x(), n.y(), n.z()));
  return s;
}
}  // namespace

TEST(Environment, UniformSkyGivesTheSkyViewFactor) {
  // A Lambertian plane of albedo 0.5 under a uniform sky (radiance 1 above the horizon): radiance
  // 0.5 facing up, 0.5 (1 + cos a) / 2 tilted by a (the part of its hemisphere the stage hides).
  const cv::Mat sky(128, 256, CV_32FC3, cv::Scalar::all(1.0));
  const auto lights = environmentLights(sky, 400);
  ASSERT_FALSE(lights.empty());
  for (double tilt_deg : {0.0, 35.0}) {
    const double a = tilt_deg * kPi / 180;
    const RelightCache cache(lambertian(4, {std::sin(a), 0, std::cos(a)}), grid(4));
    const cv::Mat img = renderLights(cache, lights);
    EXPECT_NEAR(img.at<cv::Vec3f>(1, 1)[1], 0.5 * (1 + std::cos(a)) / 2, 0.01) << tilt_deg;
  }
}

TEST(Environment, OneBrightTexelIsADirectionalLight) {
  cv::Mat env(128, 256, CV_32FC3, cv::Scalar::all(0));
  const int row = 30, col = 50;  // theta = 42.9 deg, phi = 70.3 deg
  env.at<cv::Vec3f>(row, col) = cv::Vec3f(2000, 1000, 500);
  const auto lights = environmentLights(env, 64, 0);
  ASSERT_EQ(lights.size(), 1u);
  const double theta = (row + 0.5) * kPi / 128, phi = (col + 0.5) * 2 * kPi / 256;
  EXPECT_NEAR(lights[0].direction.z(), std::cos(theta), 1e-9);
  EXPECT_NEAR(std::atan2(lights[0].direction.y(), lights[0].direction.x()), phi, 1e-9);
  const double omega = (2 * kPi / 256) * (std::cos(row * kPi / 128) - std::cos((row + 1) * kPi / 128));
  EXPECT_NEAR(lights[0].intensity_rgb.x(), 2000 * omega, 1e-3 * 2000 * omega);
  const int N = 48;
  const svbrdf::Svbrdf s = syntheticSvbrdf(N);
  const RelightCache cache(s, grid(N));
  RenderLight d = lights[0];
  EXPECT_GE(psnr(render(s, grid(N), d), renderLights(cache, lights)), 45.0);
  // rotating the map turns the light about +z
  const auto turned = environmentLights(env, 64, 90);
  ASSERT_EQ(turned.size(), 1u);
  EXPECT_NEAR(turned[0].direction.x(), -lights[0].direction.y(), 1e-9);
}

TEST(Environment, RejectsBadMaps) {
  EXPECT_THROW(environmentLights(cv::Mat(), 10), InputError);
  EXPECT_THROW(environmentLights(cv::Mat(8, 16, CV_32FC3, cv::Scalar::all(1)), 0), InputError);
  EXPECT_THROW(readEnvironmentMap("/nonexistent/sky.exr"), Error);
}

// ---- enhancement ----

TEST(Enhance, SpecularEnhancementSharpensAndRaisesTheChosenLobe) {
  const int N = 64;
  svbrdf::Svbrdf s = syntheticSvbrdf(N);
  SpecularEnhancement opt;
  opt.basis = 1;
  opt.sharpen = 3;
  opt.specular_gain = 2;
  const svbrdf::Svbrdf e = specularEnhance(s, opt);
  const svbrdf::Basis &before = s.bases[1], &after = e.bases[1];
  // the peak of the lobe rises by about sharpen^2 (the projected integral is kept) ...
  EXPECT_NEAR(after.ndf[0] / before.ndf[0], 9.0, 1.5);
  // ... and its half width at half maximum shrinks by sharpen
  auto hwhm = [](const svbrdf::Basis& b) {
    for (int k = 0; k < svbrdf::kNdfBins; ++k)
      if (b.ndf[size_t(k)] < 0.5 * b.ndf[0]) return double(k);
    return 90.0;
  };
  EXPECT_NEAR(hwhm(before) / hwhm(after), 3.0, 0.6);
  EXPECT_DOUBLE_EQ(after.specular, before.specular * 2);
  EXPECT_EQ(after.fresnel_rgb, Eigen::Vector3d::Ones());
  EXPECT_NEAR(after.diffuse_rgb.x(), 0.3 * before.diffuse_rgb.x(), 1e-12);
  // the other bases are as they were
  EXPECT_EQ(e.bases[0].ndf, s.bases[0].ndf);
  EXPECT_EQ(e.bases[2].specular, s.bases[2].specular);
  // a pixel of pure basis 1 seen in the mirror direction gets much brighter, one 25 degrees off darker
  svbrdf::Svbrdf one;
  one.bases = {before};
  one.weights = cv::Mat(2, 2, CV_32FC1, cv::Scalar(1.0f));
  one.normals = cv::Mat(2, 2, CV_32FC3, cv::Scalar(0, 0, 1));
  svbrdf::Svbrdf oneE = one;
  oneE.bases = {after};
  const RenderLight mirror = directional(89.9, 0), off = directional(40, 0);  // h 25 degrees from n
  const double m0 = render(one, grid(2), mirror).at<cv::Vec3f>(0, 0)[0], m1 = render(oneE, grid(2), mirror).at<cv::Vec3f>(0, 0)[0];
  const double o0 = render(one, grid(2), off).at<cv::Vec3f>(0, 0)[0], o1 = render(oneE, grid(2), off).at<cv::Vec3f>(0, 0)[0];
  EXPECT_GT(m1, 8 * m0);
  EXPECT_LT(o1, o0);
  // a matte basis gets a lobe; bad options are refused
  svbrdf::Svbrdf matte = lambertian(2, {0, 0, 1});
  const svbrdf::Svbrdf me = specularEnhance(matte, SpecularEnhancement{});
  EXPECT_GE(me.bases[0].specular, 0.5);
  EXPECT_GT(svbrdf::ndfProjectedIntegral(me.bases[0].ndf), 0.99);
  opt.basis = 3;
  EXPECT_THROW(specularEnhance(s, opt), InputError);
}

TEST(Enhance, UnsharpLuminanceRaisesAStepsContrastByTheExpectedFactor) {
  // A vertical step from 0.4 to 0.6 (grey) in a coloured image: the two pixels beside the edge move
  // apart by amount x (1 - P0) each, P0 = the share of the blur kernel on the step's own side
  // (0.5 + g0 / 2 for a sampled Gaussian: Phi(0.5 / sigma) for sigma >> 1).
  const double sigma = 3, amount = 1.5, a = 0.4, b = 0.6;
  cv::Mat img(20, 60, CV_32FC3);
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      const float v = float(c < 30 ? a : b);
      img.at<cv::Vec3f>(r, c) = cv::Vec3f(v * 1.2f, v, v * 0.5f);
    }
  const cv::Mat out = unsharpLuminance(img, sigma, amount);
  auto Y = [](const cv::Vec3f& v) { return 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2]; };
  const double P0 = 0.5 * (1 + std::erf(0.5 / sigma / std::sqrt(2.0)));
  const double expected = 1 + 2 * amount * (1 - P0);
  const double before = Y(img.at<cv::Vec3f>(10, 30)) - Y(img.at<cv::Vec3f>(10, 29));
  const double after = Y(out.at<cv::Vec3f>(10, 30)) - Y(out.at<cv::Vec3f>(10, 29));
  EXPECT_NEAR(after / before, expected, 0.02 * expected);
  EXPECT_GT(after / before, 2.0);
  // far from the edge: unchanged; colour ratios kept
  EXPECT_NEAR(out.at<cv::Vec3f>(10, 2)[1], img.at<cv::Vec3f>(10, 2)[1], 1e-5);
  EXPECT_NEAR(out.at<cv::Vec3f>(10, 31)[0] / out.at<cv::Vec3f>(10, 31)[1], 1.2, 1e-4);
  EXPECT_THROW(unsharpLuminance(img, 0, 1), InputError);
}

TEST(Enhance, UnsharpNormalsExaggeratesAStepAndKeepsAPlane) {
  const double sigma = 3, amount = 1.0;
  auto tilted = [](double deg) {
    const double t = deg * kPi / 180;
    return cv::Vec3f(float(std::sin(t)), 0.0f, float(std::cos(t)));
  };
  cv::Mat plane(16, 16, CV_32FC3, cv::Scalar(tilted(20)[0], 0, tilted(20)[2]));
  const cv::Mat same = unsharpNormals(plane, sigma, amount);
  EXPECT_LT(cv::norm(same, plane, cv::NORM_INF), 1e-5);
  cv::Mat step(16, 40, CV_32FC3);
  for (int r = 0; r < step.rows; ++r)
    for (int c = 0; c < step.cols; ++c) step.at<cv::Vec3f>(r, c) = tilted(c < 20 ? 0.0 : 4.0);
  const cv::Mat out = unsharpNormals(step, sigma, amount);
  auto angle = [](const cv::Vec3f& x, const cv::Vec3f& y) { return std::acos(std::clamp(double(x.dot(y)), -1.0, 1.0)); };
  const double P0 = 0.5 * (1 + std::erf(0.5 / sigma / std::sqrt(2.0)));
  const double ratio = angle(out.at<cv::Vec3f>(8, 20), out.at<cv::Vec3f>(8, 19)) / angle(step.at<cv::Vec3f>(8, 20), step.at<cv::Vec3f>(8, 19));
  EXPECT_NEAR(ratio, 1 + 2 * amount * (1 - P0), 0.05);
  EXPECT_NEAR(cv::norm(out.at<cv::Vec3f>(8, 21)), 1.0, 1e-5);
}

TEST(Enhance, DiffuseGainKeepsFlatFieldsAndMultipliesDeviations) {
  const int N = 64;
  // a flat field and a uniformly tilted one are left as they are
  for (const Eigen::Vector3d& n : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.3, -0.2, 0.9).normalized()}) {
    const svbrdf::Svbrdf s = lambertian(N, n);
    const svbrdf::Svbrdf v = diffuseGainView(s, 6, 4);
    EXPECT_LT(cv::norm(v.normals, s.normals, cv::NORM_INF), 1e-5);
    const RenderLight l = directional(35, 20);
    EXPECT_LT(cv::norm(render(v, grid(N), l), render(s, grid(N), l), cv::NORM_INF), 1e-5);
  }
  // a fine ripple on a tilt: the ripple's slope amplitude is multiplied by the gain, the tilt kept
  cv::Mat rip(N, N, CV_32FC3);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const double p = 0.2 + 0.05 * std::sin(2 * kPi * c / 16.0);
      Eigen::Vector3d v(-p, 0, 1);
      v.normalize();
      rip.at<cv::Vec3f>(r, c) = cv::Vec3f(float(v.x()), float(v.y()), float(v.z()));
    }
  const cv::Mat g = diffuseGainNormals(rip, 8, 3);
  double lo = 1e9, hi = -1e9, mean = 0;
  for (int c = 16; c < 48; ++c) {
    const cv::Vec3f v = g.at<cv::Vec3f>(32, c);
    const double p = -v[0] / v[2];
    lo = std::min(lo, p);
    hi = std::max(hi, p);
    mean += p / 32;
  }
  EXPECT_NEAR((hi - lo) / 2, 3 * 0.05, 0.01);
  EXPECT_NEAR(mean, 0.2, 0.01);
  // the view has no specular lobe
  const svbrdf::Svbrdf v = diffuseGainView(syntheticSvbrdf(16), 4, 2);
  for (const auto& b : v.bases) EXPECT_EQ(b.specular, 0.0);
}
