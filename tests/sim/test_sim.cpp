// Simulator: samples, materials, rendering, shadows, sensor noise, linearity, drift, plan.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/capture/standard_plan.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/sim/effects.hpp"
#include "core/sim/materials.hpp"
#include "core/sim/render.hpp"
#include "core/sim/sample.hpp"
#include "core/sim/sensor.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::sim;

namespace {
constexpr double kPi = 3.14159265358979323846;

Rig rigFor(int size, std::vector<Light> lights = defaultDomeLayout()) {
  Rig r;
  r.lights = std::move(lights);
  r.camera.width = size;
  r.camera.height = size;
  r.camera.pixel_pitch_um = 0.62;
  return r;
}

Material lambert(double albedo) {
  Material m;
  m.name = "test-lambert";
  for (auto& c : m.rgb) {
    c.rhoD = albedo;
    c.rhoS = 0;
  }
  return m;
}

Sample flatSample(int size, const Material& m) {
  Sample s;
  s.spec.preset = "flat";
  s.spec.size = size;
  s.height_um = cv::Mat(size, size, CV_32F, cv::Scalar(0));
  s.material_id = cv::Mat(size, size, CV_8U, cv::Scalar(0));
  s.materials = {m};
  return s;
}

LightCondition point(int k) {
  LightCondition c;
  c.id = pointConditionId(k);
  c.kind = ConditionKind::Point;
  c.led = k;
  return c;
}
}  // namespace

TEST(SimSample, SameSeedGivesIdenticalSample) {
  for (const auto& p : presetNames()) {
    const Sample a = makeSample(p, 48, 7), b = makeSample(p, 48, 7);
    EXPECT_EQ(cv::norm(a.height_um, b.height_um, cv::NORM_INF), 0.0) << p;
    EXPECT_EQ(cv::norm(a.material_id, b.material_id, cv::NORM_INF), 0.0) << p;
    ASSERT_EQ(a.materials.size(), b.materials.size());
  }
}

TEST(SimSample, DifferentSeedsDiffer) {
  for (const auto& p : presetNames()) {
    // Calibration targets are made objects: flat targets are the same whatever the seed.
    if (presetDescription(p).rfind("calibration target", 0) == 0 && p != "chrome-ball") continue;
    const Sample a = makeSample(p, 48, 1), b = makeSample(p, 48, 2);
    EXPECT_GT(cv::norm(a.height_um, b.height_um, cv::NORM_L1), 0.0) << p;
  }
}

TEST(SimSample, UnknownPresetListsValidOnes) {
  try {
    (void)makeSample("dragon", 32, 1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("dragon"), std::string::npos);
    for (const auto& p : presetNames()) EXPECT_NE(w.find(p), std::string::npos) << w;
  }
}

TEST(SimSample, RoughnessStandardsHaveTheirRa) {
  const double targets[] = {0.1, 0.4, 0.8, 3.2};
  for (int i = 0; i < 4; ++i) {
    const std::string p = "roughness-s" + std::to_string(i + 1);
    EXPECT_DOUBLE_EQ(presetTargetRa_um(p), targets[i]);
    const Sample s = makeSample(p, 64, 3);
    // Ra computed here independently of the generator: mean |h - mean| over the field.
    const double mean = cv::mean(s.height_um)[0];
    double ra = 0;
    for (int r = 0; r < 64; ++r)
      for (int c = 0; c < 64; ++c) ra += std::abs(s.height_um.at<float>(r, c) - mean);
    ra /= 64.0 * 64.0;
    EXPECT_NEAR(ra, targets[i], 0.1 * targets[i]) << p;
    EXPECT_EQ(s.materials.size(), 1u);
    // Isotropic random surface: both gradient directions carry similar energy.
    cv::Mat gx, gy;
    cv::Sobel(s.height_um, gx, CV_32F, 1, 0);
    cv::Sobel(s.height_um, gy, CV_32F, 0, 1);
    const double ex = cv::norm(gx), ey = cv::norm(gy);
    EXPECT_LT(std::max(ex, ey) / std::min(ex, ey), 2.5) << p;
  }
}

TEST(SimSample, PresetReliefIsRealistic) {
  // Relief ranges in µm at 0.62 µm/px (docs/simulator.md). The coin is a 1.5 mm design scaled to the
  // field (its letters are 24 µm high at 1.5 mm), the others are stationary textures in absolute µm.
  const int n = 128;
  const double F = n * 0.62;
  struct Spec { const char* p; double lo, hi; size_t mats; };
  const Spec specs[] = {{"coin", 0.8 * 24 * F / 1500, 2.5 * 24 * F / 1500, 3}, {"banknote", 6, 25, 6},
                        {"printout", 2, 12, 5}, {"leather", 8, 30, 2}};
  for (const auto& sp : specs) {
    const Sample s = makeSample(sp.p, n, 5);
    const auto st = s.stats();
    EXPECT_GE(st.max_um - st.min_um, sp.lo) << sp.p;
    EXPECT_LE(st.max_um - st.min_um, sp.hi) << sp.p;
    EXPECT_EQ(s.materials.size(), sp.mats) << sp.p;
    double mx = 0;
    cv::minMaxLoc(s.material_id, nullptr, &mx);
    EXPECT_LT(mx, double(s.materials.size())) << sp.p;
    EXPECT_GT(mx, 0.0) << sp.p << ": more than one material in the field";
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) ASSERT_TRUE(std::isfinite(s.height_um.at<float>(r, c)));
  }
}

TEST(SimSample, NormalsAreFiniteDifferencesOfHeight) {
  const Sample s = makeSample("coin", 64, 1);
  const cv::Mat N = s.normals();
  const double p = s.spec.pixel_pitch_um;
  for (int r = 1; r < 63; ++r)
    for (int c = 1; c < 63; ++c) {
      const double gx = (s.height_um.at<float>(r, c + 1) - s.height_um.at<float>(r, c - 1)) / (2 * p);
      const double gy = -(s.height_um.at<float>(r + 1, c) - s.height_um.at<float>(r - 1, c)) / (2 * p);
      const cv::Vec3f n = N.at<cv::Vec3f>(r, c);
      EXPECT_NEAR(-n[0] / n[2], gx, 1e-4 * (1 + std::abs(gx)));
      EXPECT_NEAR(-n[1] / n[2], gy, 1e-4 * (1 + std::abs(gy)));
      EXPECT_NEAR(cv::norm(n), 1.0, 1e-5);
    }
}

TEST(SimMaterials, EmbeddedTableHasAllMerlMaterialsWithSaneValues) {
  const auto& t = merlMaterials();
  ASSERT_EQ(t.size(), 100u);
  EXPECT_EQ(merlMaterial("brass").name, "brass");
  EXPECT_THROW(merlMaterial("unobtainium"), InputError);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (const auto& m : t) {
    for (int k = 0; k < 200; ++k) {
      auto dir = [&]() {
        const double z = U(rng), ph = 2 * kPi * U(rng), s = std::sqrt(1 - z * z);
        return Eigen::Vector3d(s * std::cos(ph), s * std::sin(ph), z);
      };
      const Eigen::Vector3d i = dir(), o = dir(), n = Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d f = m.eval(n, o, i);
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(std::isfinite(f[c])) << m.name;
        ASSERT_GE(f[c], 0.0) << m.name;
        const double g = m.g1(c, std::acos(i.z()));
        ASSERT_GE(g, 0.0);
        ASSERT_LE(g, 1.0);
      }
      // Below the horizon: zero.
      EXPECT_EQ(m.eval(n, o, Eigen::Vector3d(i.x(), i.y(), -i.z())).norm(), 0.0);
    }
    const Eigen::Vector3d a = m.hemisphericalAlbedo();
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(a[c] >= 0 && a[c] <= 1) << m.name;
  }
}

TEST(SimMaterials, JsonRoundTrip) {
  const Material& m = merlMaterial("nickel");
  const Json j = m.toJson();
  const Material b = Material::fromJson(JsonRef(j, "test"));
  EXPECT_EQ(b.name, "nickel");
  for (int c = 0; c < 3; ++c) {
    EXPECT_DOUBLE_EQ(b.rgb[size_t(c)].alpha, m.rgb[size_t(c)].alpha);
    EXPECT_DOUBLE_EQ(b.rgb[size_t(c)].theta0, m.rgb[size_t(c)].theta0);
  }
}

TEST(SimRender, FlatLambertianMatchesAnalyticRadiance) {
  const int n = 32;
  const Sample s = flatSample(n, lambert(0.5));
  const Rig rig = rigFor(n);
  RenderOptions ro;
  ro.stray_light = false;
  const Renderer R(s, rig, ro);
  for (int k : {0, 100, 373}) {
    const cv::Mat img = R.render(point(k));
    for (int r = 0; r < n; r += 3)
      for (int c = 0; c < n; c += 3) {
        const Eigen::Vector3d p = rig.pixelPosition_mm(c, r, 0.0);
        const Eigen::Vector3d l = rig.lightDirection(size_t(k), p);
        const double expected = ro.led_dn_per_s * std::max(0.0, l.z()) * rig.falloff(size_t(k), p) * 0.5 / kPi *
                                rig.lights[size_t(k)].intensity_rgb[0];
        EXPECT_NEAR(img.at<cv::Vec3f>(r, c)[0], expected, 0.01 * expected) << "LED " << k;
      }
  }
  // Units: an albedo-0.5 pixel under one LED at ~45° gives about 1/3 of full scale in 2 ms.
  size_t best = 0;
  for (size_t k = 0; k < rig.lights.size(); ++k)
    if (std::abs(rig.lights[k].position_mm.normalized().z() - std::cos(kPi / 4)) <
        std::abs(rig.lights[best].position_mm.normalized().z() - std::cos(kPi / 4)))
      best = k;
  const double dn = R.render(point(int(best))).at<cv::Vec3f>(n / 2, n / 2)[1] * 2e-3;
  EXPECT_GT(dn, 4095.0 / 3 * 0.8);
  EXPECT_LT(dn, 4095.0 / 3 * 1.25);
}

TEST(SimRender, StepCastsShadowAwayFromGrazingLightOnly) {
  const int n = 64;
  Sample s = flatSample(n, lambert(0.6));
  for (int r = 0; r < n; ++r)
    for (int c = n / 2; c < n; ++c) s.height_um.at<float>(r, c) = 10.0f;  // plateau on the right
  std::vector<Light> lights(3);
  const double el = 5.0 * kPi / 180;
  lights[0].position_mm = {40 * std::cos(el), 0, 40 * std::sin(el)};   // grazing, from +x (right)
  lights[1].position_mm = {0, 0, 40};                                  // zenith
  lights[2].position_mm = {-40 * std::cos(el), 0, 40 * std::sin(el)};  // grazing, from -x (left)
  for (int i = 0; i < 3; ++i) lights[size_t(i)].id = i;
  const Rig rig = rigFor(n, lights);
  RenderOptions ro;
  ro.stray_light = false;
  const Renderer R(s, rig, ro);
  const cv::Mat right = R.render(point(0)), top = R.render(point(1)), left = R.render(point(2));
  for (int r = 0; r < n; r += 5) {
    for (int c = 0; c < n / 2 - 3; ++c) {
      EXPECT_EQ(right.at<cv::Vec3f>(r, c)[0], 0.0f) << "low side must be in the plateau's shadow, col " << c;
      EXPECT_GT(left.at<cv::Vec3f>(r, c)[0], 0.0f) << "col " << c;
      EXPECT_GT(top.at<cv::Vec3f>(r, c)[0], 0.0f);
    }
    for (int c = n / 2 + 2; c < n; ++c) {
      EXPECT_GT(right.at<cv::Vec3f>(r, c)[0], 0.0f);
      EXPECT_GT(left.at<cv::Vec3f>(r, c)[0], 0.0f) << "plateau top is never shadowed";
    }
    // Zenith light: the flat parts are evenly lit (no cast shadow at all).
    EXPECT_NEAR(top.at<cv::Vec3f>(r, 5)[0], top.at<cv::Vec3f>(r, n - 5)[0], 1e-3 * top.at<cv::Vec3f>(r, 5)[0]);
  }
  RenderOptions noShadow = ro;
  noShadow.shadows = false;
  const Renderer R2(s, rig, noShadow);
  EXPECT_GT(R2.render(point(0)).at<cv::Vec3f>(10, 10)[0], 0.0f);
}

TEST(SimRender, PatternIsTheWeightedSumOfItsLeds) {
  const Sample s = makeSample("coin", 32, 2);
  const Rig rig = rigFor(32);
  const Renderer R(s, rig);
  LightCondition pat;
  pat.id = "P";
  pat.kind = ConditionKind::Pattern;
  pat.levels.assign(rig.lights.size(), 0.0f);
  std::mt19937_64 rng(5);
  for (int i = 0; i < 12; ++i) pat.levels[rng() % rig.lights.size()] = float((rng() % 1000) / 1000.0 + 0.01);
  const cv::Mat p = R.render(pat);
  cv::Mat sum(p.size(), CV_32FC3, cv::Scalar::all(0));
  for (size_t k = 0; k < rig.lights.size(); ++k)
    if (pat.levels[k] > 0) sum += R.render(point(int(k))) * double(pat.levels[k]);
  EXPECT_LT(cv::norm(p, sum, cv::NORM_L2) / cv::norm(sum, cv::NORM_L2), 1e-4);
  EXPECT_GT(cv::norm(sum), 0.0);
}

TEST(SimRender, StrayLightFollowsTheStatedFractions) {
  const int n = 16;
  const Sample s = flatSample(n, lambert(0.5));
  const Rig rig = rigFor(n);
  const Renderer R(s, rig);
  RenderOptions off;
  off.stray_light = false;
  const Renderer R0(s, rig, off);
  for (size_t k : {size_t(0), rig.lights.size() - 1}) {
    const double with = R.render(point(int(k))).at<cv::Vec3f>(n / 2, n / 2)[0];
    const double without = R0.render(point(int(k))).at<cv::Vec3f>(n / 2, n / 2)[0];
    const double theta = std::acos(rig.lights[k].position_mm.normalized().z());
    const double frac = 0.10 + (0.03 - 0.10) * theta / (kPi / 2);
    EXPECT_NEAR((with - without) / without, frac, 0.01) << "LED " << k;
  }
}

TEST(SimSensor, NoiseVarianceIsShotPlusRead) {
  for (double gain : {1.0, 2.5}) {
    SensorOptions so;
    so.gain_e_per_dn = gain;
    so.read_noise_dn = 3.0;
    so.black_level_dn = 40;
    for (double meanDn : {6.0, 900.0}) {
      const cv::Mat rad(128, 128, CV_32FC3, cv::Scalar::all(meanDn / 1e-3));  // 1 ms exposure
      const cv::Mat f = simulateFrame(rad, 1000.0, so, 42);
      cv::Mat d;
      f.convertTo(d, CV_64F);
      cv::Scalar m, sd;
      cv::meanStdDev(d.reshape(1), m, sd);
      const double var = sd[0] * sd[0] - 1.0 / 12.0;  // minus the quantisation variance
      EXPECT_NEAR(m[0] - 40, meanDn, 0.02 * meanDn + 0.1) << gain;
      const double expect = meanDn / gain + 9.0;
      EXPECT_NEAR(var, expect, 0.1 * expect) << "gain " << gain << " mean " << meanDn;
    }
  }
}

TEST(SimSensor, SaturatesAtFullScaleAndIsDeterministic) {
  SensorOptions so;
  const cv::Mat rad(32, 32, CV_32FC3, cv::Scalar::all(1e9));
  const cv::Mat f = simulateFrame(rad, 1000, so, 1);
  double lo = 0, hi = 0;
  cv::minMaxLoc(f.reshape(1), &lo, &hi);
  EXPECT_EQ(lo, 4095.0);
  EXPECT_EQ(hi, 4095.0);
  const cv::Mat r2(32, 32, CV_32FC3, cv::Scalar::all(5e5));
  EXPECT_EQ(cv::norm(simulateFrame(r2, 1000, so, 9), simulateFrame(r2, 1000, so, 9), cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(simulateFrame(r2, 1000, so, 9), simulateFrame(r2, 1000, so, 10), cv::NORM_INF), 0.0);
  so.noise = false;
  const cv::Mat q = simulateFrame(cv::Mat(4, 4, CV_32FC3, cv::Scalar::all(1234.4e3)), 1000, so, 1);
  EXPECT_EQ(q.at<cv::Vec3w>(0, 0)[0], uint16_t(1234 + 32));
}

TEST(SimEffects, DriftIsSmoothZeroAtReferenceAndBounded) {
  DriftOptions o;
  o.max_px = 15;
  o.max_rotation_deg = 0.2;
  const DriftModel d(o, 0, 1000, 2.0, 77);
  EXPECT_NEAR(d.at(2.0).dx_px, 0, 1e-9);
  EXPECT_NEAR(d.at(2.0).rotation_deg, 0, 1e-9);
  double mx = 0, mr = 0, jump = 0;
  DriftSample prev = d.at(0);
  for (int i = 0; i <= 1000; ++i) {
    const DriftSample s = d.at(i);
    mx = std::max(mx, std::hypot(s.dx_px, s.dy_px));
    mr = std::max(mr, std::abs(s.rotation_deg));
    jump = std::max(jump, std::hypot(s.dx_px - prev.dx_px, s.dy_px - prev.dy_px));
    prev = s;
  }
  EXPECT_NEAR(mx, 15, 0.2);
  EXPECT_NEAR(mr, 0.2, 0.01);
  EXPECT_LT(jump, 0.5) << "drift must be smooth in time";
}

TEST(SimEffects, WarpAppliesTheStatedTranslation) {
  // A smooth blob rendered on a padded grid; the warped frame's content moves by (dx, dy).
  const int n = 64, m = 12;
  cv::Mat pad(n + 2 * m, n + 2 * m, CV_32FC3);
  for (int r = 0; r < pad.rows; ++r)
    for (int c = 0; c < pad.cols; ++c) {
      const double v = 100 + 50 * std::sin(c * 0.21) * std::cos(r * 0.17) + 30 * std::sin((c + 2 * r) * 0.09);
      pad.at<cv::Vec3f>(r, c) = cv::Vec3f(float(v), float(v), float(v));
    }
  const cv::Mat ref = warpToFrame(pad, m, {n, n}, {});
  const DriftSample d{3.3, -2.6, 0};
  const cv::Mat fr = warpToFrame(pad, m, {n, n}, d);
  // frame(p + t) == ref(p)
  for (int r = 10; r < 50; r += 7)
    for (int c = 10; c < 50; c += 7) {
      cv::Mat patch;
      cv::getRectSubPix(fr, {1, 1}, cv::Point2f(float(c + d.dx_px), float(r + d.dy_px)), patch);
      EXPECT_NEAR(patch.at<cv::Vec3f>(0, 0)[0], ref.at<cv::Vec3f>(r, c)[0], 1.5);
    }
  // A rotation turns the content about the image centre, counter-clockwise as displayed.
  const DriftSample rot{0, 0, 2.0};
  const cv::Mat frr = warpToFrame(pad, m, {n, n}, rot);
  const double th = 2.0 * kPi / 180, cx = (n - 1) * 0.5, cy = (n - 1) * 0.5;
  for (int r = 12; r < 52; r += 9)
    for (int c = 12; c < 52; c += 9) {
      const double x = std::cos(th) * (c - cx) + std::sin(th) * (r - cy) + cx;
      const double y = -std::sin(th) * (c - cx) + std::cos(th) * (r - cy) + cy;
      cv::Mat patch;
      cv::getRectSubPix(frr, {1, 1}, cv::Point2f(float(x), float(y)), patch);
      EXPECT_NEAR(patch.at<cv::Vec3f>(0, 0)[0], ref.at<cv::Vec3f>(r, c)[0], 1.5);
    }
}

TEST(SimEffects, DefocusBlursOnlyBeyondTheDepthOfField) {
  cv::Mat img(32, 32, CV_32FC3, cv::Scalar::all(0));
  img.at<cv::Vec3f>(16, 16) = cv::Vec3f(100, 100, 100);
  const cv::Mat h(32, 32, CV_32F, cv::Scalar(0));
  DefocusOptions o;
  o.enabled = true;
  o.stage_z_um = 40;  // within DoF/2 = 50
  EXPECT_EQ(cv::norm(applyDefocus(img, h, o), img, cv::NORM_INF), 0.0);
  o.stage_z_um = 80;  // 30 µm beyond: sigma = 2.4 px
  const cv::Mat b = applyDefocus(img, h, o);
  EXPECT_LT(b.at<cv::Vec3f>(16, 16)[0], 10.0f);
  EXPECT_NEAR(cv::sum(b)[0], 100.0, 0.5);  // energy kept
}

TEST(SimPlan, StandardPlanOrderAndBrackets) {
  Rig rig = rigFor(16);
  StandardPlanOptions o;
  const CapturePlan p = standardCapturePlan(rig, o);
  ASSERT_GT(p.conditions.size(), 374u + 30u);
  EXPECT_EQ(p.conditions[0].kind, ConditionKind::Dark);
  EXPECT_EQ(p.conditions[1].id, "ALLON_000");
  EXPECT_EQ(p.conditions[2].kind, ConditionKind::Pattern);
  EXPECT_EQ(p.conditions.back().kind, ConditionKind::AllOn);
  int points = 0, since = 0, maxSince = 0;
  double lastT = -1;
  for (const auto& c : p.conditions) {
    EXPECT_GT(c.time_s, lastT);
    lastT = c.time_s;
    if (c.kind == ConditionKind::Point) ++points;
    if (c.kind == ConditionKind::AllOn) since = 0;
    else maxSince = std::max(maxSince, ++since);
    if (c.kind == ConditionKind::Pattern || c.kind == ConditionKind::AllOn) {
      ASSERT_FALSE(c.exposures_us.empty());
      EXPECT_LT(c.exposures_us.back(), 16000.0);  // patterns are brighter: shorter brackets
    }
  }
  EXPECT_EQ(points, 374);
  EXPECT_LE(maxSince, 25 + 2);
  // Round trip through the plan's own validation.
  const Json j = p.toJson();
  EXPECT_NO_THROW(CapturePlan::fromJson(JsonRef(j, "plan"), rig.lights.size()));
  o.exposures_us = {};
  EXPECT_THROW(standardCapturePlan(rig, o), InputError);
}
