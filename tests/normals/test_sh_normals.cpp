// SH normals: accuracy on glossy and matte scenes rendered with an independent lobe (GGX), the
// zenith-hole correction, failed-pixel filling, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/normals/sh_normals.hpp"
#include "core/rig/cast_shadows.hpp"
#include "core/rig/led_visibility.hpp"
#include "core/sh/sh.hpp"
#include "core/util/error.hpp"
#include "scene.hpp"

using namespace md;
using namespace md::normals;
using mdtest::ImageStore;
using mdtest::Material;

namespace {
constexpr double kPiT = 3.14159265358979323846;
struct Scene {
  Rig rig;
  CapturePlan plan;
  ImageStore store;
};

// SH pattern conditions (+ the ring's point lights) rendered over `normals`.
Scene shScene(int n, const cv::Mat& normals, const Material& m, double noise_rel = 0, bool ringLights = true) {
  Scene s;
  s.rig = mdtest::domeRig(n);
  s.plan.conditions = sh::shPatternConditions(s.rig);
  if (ringLights)
    for (int led : holeRing(s.rig).leds) {
      LightCondition c;
      c.id = pointConditionId(led);
      c.kind = ConditionKind::Point;
      c.led = led;
      s.plan.conditions.push_back(c);
    }
  std::vector<cv::Mat> led(s.rig.lights.size());
  for (size_t k = 0; k < led.size(); ++k) led[k] = mdtest::renderLed(s.rig, k, normals, m);
  std::mt19937 rng(7);
  for (const auto& c : s.plan.conditions) {
    cv::Mat img = mdtest::renderCondition(s.rig, c, led);
    if (noise_rel > 0) {
      // Shot-like noise: sigma proportional to sqrt(signal), scaled so a typical pixel gets noise_rel.
      const double mean = cv::mean(img)[0];
      cv::Mat sd;
      cv::sqrt(cv::max(img, 0.0) * mean, sd);
      cv::Mat nz(img.size(), CV_32FC3);
      cv::randn(nz, 0, 1);
      img += nz.mul(sd) * noise_rel;
    }
    s.store.images[c.id] = img;
  }
  return s;
}
}  // namespace

TEST(ShNormals, PredictionMatchesLedSum) {
  const Rig rig = mdtest::domeRig(8);
  CapturePlan plan;
  plan.conditions = sh::shPatternConditions(rig);
  const auto fns = sh::planFunctions(plan, rig);
  LobeParams p;
  p.n = Eigen::Vector3d(0.1, -0.2, 1).normalized();
  p.diffuse = 0.3;
  p.specular = 2.0;
  p.alpha = 0.1;
  const Eigen::Vector3d x = rig.pixelPosition_mm(2, 5);
  const Eigen::VectorXd m = predictShResponses(rig, fns, x, p);
  double y00 = 0;
  for (size_t k = 0; k < rig.lights.size(); ++k) y00 += fns[0].led_weights[static_cast<Eigen::Index>(k)] * predictLedResponse(rig, static_cast<int>(k), x, p);
  EXPECT_NEAR(m[0], y00, 1e-9 * std::abs(y00));
  // Band 1 points toward the lobes: the x and y components follow the normal's tilt.
  EXPECT_GT(m[sh::shIndex(1, 1)], 0);
  EXPECT_LT(m[sh::shIndex(1, -1)], 0);
}

TEST(ShNormals, GlossySceneWithinThreeDegrees) {
  const cv::Mat truth = mdtest::bumpNormals(40, 35);
  const Scene s = shScene(40, truth, Material{0.25, 0.5, 0.15}, 0.002);
  const ShResult r = shNormals(s.rig, s.plan, s.store.reader(), {40, 40});
  const AngularStats e = angularError(r.normals, truth);
  EXPECT_LT(e.mean_deg, 3.0) << "median " << e.median_deg << " p95 " << e.p95_deg;
  EXPECT_EQ(r.failed, 0);
  EXPECT_GT(cv::mean(r.specular)[0], 0);
}

TEST(ShNormals, MatteSceneWithinThreeDegrees) {
  const cv::Mat truth = mdtest::bumpNormals(32, 40);
  const Scene s = shScene(32, truth, Material{0.7, 0.0, 0.3});
  const ShResult r = shNormals(s.rig, s.plan, s.store.reader(), {32, 32});
  EXPECT_LT(angularError(r.normals, truth).mean_deg, 3.0);
}

TEST(ShNormals, ZenithHoleCorrectionFromTheRingLights) {
  // A nearly flat, mirror-like surface: the mirror directions fall into the zenith hole, where the
  // SH responses see only the lobe's tails on the innermost ring. In a block of pixels the band-1
  // responses are clamped: the SH fit there is poor, and the ring's
  // point-light images must bring those normals back.
  const int n = 24;
  const cv::Mat truth = mdtest::bumpNormals(n, 4);
  Scene s = shScene(n, truth, Material{0.02, 1.0, 0.06}, 0.005);
  const cv::Rect block(8, 8, 6, 6);
  // Corrupted: in the block every SH half reads a wrong level (x0.2 .. x1.8, as from clamping or a
  // glitch); the ring's point-light images are intact.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> factor(0.2, 1.8);
  for (auto& [id, img] : s.store.images)
    if (id.rfind("SH_", 0) == 0) {
      cv::Mat b = img(block);
      b *= factor(rng);
    }
  cv::Mat inBlock = cv::Mat::zeros(n, n, CV_8U);
  inBlock(block).setTo(255);
  ShOptions off;
  off.hole_correction = false;
  off.replace_outliers = false;
  const ShResult r0 = shNormals(s.rig, s.plan, s.store.reader(), {n, n}, off);
  ShOptions ringOnly;
  ringOnly.replace_outliers = false;
  const ShResult r1 = shNormals(s.rig, s.plan, s.store.reader(), {n, n}, ringOnly);
  const ShResult r2 = shNormals(s.rig, s.plan, s.store.reader(), {n, n});
  const double e0 = angularError(r0.normals, truth, inBlock).mean_deg;
  const double e1 = angularError(r1.normals, truth, inBlock).mean_deg;
  const double e2 = angularError(r2.normals, truth, inBlock).mean_deg;
  EXPECT_GT(r1.hole_pixels, n * n / 2);
  EXPECT_GE(r1.ring_refits, 30);
  // The corrupted pixels are the poorly fitted ones: exactly they get the ring refit.
  cv::Mat refit = (r1.flags & kShRingRefit) != 0;
  EXPECT_GT(cv::countNonZero(refit & inBlock), 30);
  EXPECT_LT(cv::countNonZero(refit & ~inBlock), 10);
  // On this scene the actual-LED SH fit is already good inside the hole (mirror directions there are
  // within ~8° of the zenith), so the ring refit must simply not spoil it.
  EXPECT_LT(e0, 2.0);
  EXPECT_LT(e1, 2.0) << "ring refit " << e1 << " uncorrected " << e0;
  EXPECT_LT(e2, 2.0) << "with outlier replacement " << e2;
  // Outside the block the correction changes little.
  cv::Mat outside = 255 - inBlock;
  EXPECT_LT(angularError(r2.normals, truth, outside).mean_deg, 1.0);
  // Without the ring's point lights the step warns and keeps the SH fit.
  const Scene s2 = shScene(16, mdtest::bumpNormals(16, 5), Material{0.01, 1.0, 0.06}, 0, false);
  const ShResult r3 = shNormals(s2.rig, s2.plan, s2.store.reader(), {16, 16});
  EXPECT_FALSE(r3.warnings.empty());
  EXPECT_EQ(r3.ring_refits, 0);
}

// Brute-force cast-shadow test (independent of ledVisibility's sweep): march from the pixel toward
// LED k in quarter-pixel steps; shadowed when the relief rises above the ray.
bool marchedVisible(const Rig& rig, const cv::Mat& h_um, int r, int c, size_t k) {
  const double pitch = rig.camera.pixel_pitch_um;
  const Eigen::Vector3d x = rig.pixelPosition_mm(c, r, h_um.at<float>(r, c));
  const Eigen::Vector3d l = rig.lightDirection(k, x);
  const double hl = std::hypot(l.x(), l.y());
  if (hl < 1e-9) return true;
  const double tanE = l.z() / hl, dc = l.x() / hl, dr = -l.y() / hl;
  for (double t = 0.25;; t += 0.25) {
    const double cc = c + dc * t, rr = r + dr * t;
    if (cc < 0 || rr < 0 || cc > h_um.cols - 1 || rr > h_um.rows - 1) return true;
    // Bilinear height under the ray.
    const int c0 = std::min(static_cast<int>(cc), h_um.cols - 2), r0 = std::min(static_cast<int>(rr), h_um.rows - 2);
    const double fc = cc - c0, fr = rr - r0;
    const double hq = (1 - fr) * ((1 - fc) * h_um.at<float>(r0, c0) + fc * h_um.at<float>(r0, c0 + 1)) +
                      fr * ((1 - fc) * h_um.at<float>(r0 + 1, c0) + fc * h_um.at<float>(r0 + 1, c0 + 1));
    if (hq > h_um.at<float>(r, c) + t * pitch * tanE + 0.05) return false;
  }
}

TEST(ShNormals, LedVisibilityOfAWall) {
  // Flat stage with a 6 µm wall from column 30 on: pixel (20, 25) sees the LEDs on the wall's side
  // only above the wall's elevation; every LED is visible on the flat part far from it and on top.
  const int n = 40;
  const Rig rig = mdtest::domeRig(n);
  cv::Mat h(n, n, CV_32F, cv::Scalar(0));
  h(cv::Rect(30, 0, 10, n)).setTo(6.0);
  const LedVisibility v = ledVisibility(rig, h);
  EXPECT_EQ(v.leds, static_cast<int>(rig.lights.size()));
  int shadowed = 0, checked = 0;
  for (size_t k = 0; k < rig.lights.size(); ++k) {
    const int led = static_cast<int>(k);
    EXPECT_TRUE(v.visible(20, 35, led));  // on top of the wall
    const Eigen::Vector3d l = rig.lightDirection(k, rig.pixelPosition_mm(25, 20));
    const double hl = std::hypot(l.x(), l.y());
    const double az = std::atan2(l.y(), l.x());
    if (std::abs(az) < 40 * kPiT / 180) {
      const double d = (30 - 25 - 0.5) * 0.62 / std::cos(az);  // horizontal run to the wall's face
      const double rise = d * l.z() / hl;
      if (6.0 > 1.2 * rise) { EXPECT_FALSE(v.visible(20, 25, led)) << "LED " << k; ++shadowed; ++checked; }
      else if (6.0 < 0.8 * rise) { EXPECT_TRUE(v.visible(20, 25, led)) << "LED " << k; ++checked; }
    } else if (l.x() < 0) {
      EXPECT_TRUE(v.visible(20, 25, led)) << "LED " << k << " faces away from the wall";
    }
  }
  EXPECT_GT(shadowed, 10);
  EXPECT_GT(checked, shadowed);
  // Agreement with a brute-force ray march over every pixel and LED of a random relief.
  cv::Mat rnd(24, 24, CV_32F);
  cv::randu(rnd, 0, 1);
  cv::GaussianBlur(rnd, rnd, cv::Size(0, 0), 2.0);
  rnd *= 40.0;
  const Rig rig24 = mdtest::domeRig(24);
  const LedVisibility v24 = ledVisibility(rig24, rnd);
  long long agree = 0, total = 0;
  for (int r = 0; r < 24; ++r)
    for (int c = 0; c < 24; ++c)
      for (size_t k = 0; k < rig24.lights.size(); ++k) {
        agree += v24.visible(r, c, static_cast<int>(k)) == marchedVisible(rig24, rnd, r, c, k);
        ++total;
      }
  EXPECT_GT(double(agree) / double(total), 0.97);
  cv::Mat bad(8, 8, CV_8U, cv::Scalar(0));
  EXPECT_THROW(ledVisibility(rig, bad), InputError);
}

// With an elevation margin (the fit's horizon-limited ratio test) a bit says the LED stands at least
// that far above the pixel's horizon: a subset of the plain visibility; on the flat part, exactly
// the LEDs higher than the margin; beside the wall, also fewer of the LEDs just above its top.
TEST(ShNormals, LedVisibilityWithAnElevationMargin) {
  const int n = 40;
  const Rig rig = mdtest::domeRig(n);
  cv::Mat h(n, n, CV_32F, cv::Scalar(0));
  h(cv::Rect(30, 0, 10, n)).setTo(6.0);
  const LedVisibility v = ledVisibility(rig, h);
  const LedVisibility m = ledVisibility(rig, h, 0.05, 10.0);
  int lost = 0;
  for (int r = 0; r < n; r += 3)
    for (int c = 0; c < n; c += 3)
      for (int k = 0; k < v.leds; ++k)
        if (m.visible(r, c, k)) {
          EXPECT_TRUE(v.visible(r, c, k)) << r << "," << c << " LED " << k;
        }
  for (size_t k = 0; k < rig.lights.size(); ++k) {
    const Eigen::Vector3d l = rig.lightDirection(k, rig.pixelPosition_mm(5, 20));
    const double elev = std::atan2(l.z(), std::hypot(l.x(), l.y())) * 180 / kPiT;
    if (elev > 11 && l.x() < 0) {
      EXPECT_TRUE(m.visible(20, 5, static_cast<int>(k))) << "LED " << k << " at " << elev << " deg";
    }
    if (elev < 9) {
      EXPECT_FALSE(m.visible(20, 5, static_cast<int>(k))) << "LED " << k << " at " << elev << " deg";
    }
    lost += v.visible(20, 25, static_cast<int>(k)) && !m.visible(20, 25, static_cast<int>(k)) && elev > 15;
  }
  EXPECT_GT(lost, 0);  // LEDs above the wall's top but within 10 degrees of it
  EXPECT_THROW(ledVisibility(rig, h, 0.05, -1.0), InputError);
}

// ledVisibilityMaps computes both maps in one sweep per LED and skips the sweep of an LED that
// stands above every slope of the relief. Both must give exactly what one plain sweep per LED and
// map gives (the reference below: sweepCastShadows with the margin applied through atan / tan), on a
// steep relief (few LEDs skipped), a gentle one (most skipped) and with directional lights.
TEST(ShNormals, LedVisibilityMapsEqualOneSweepPerLedAndMap) {
  // The reference map of LED k (one plain sweep).
  auto reference = [](const Rig& rig, const cv::Mat& h, double margin_deg, size_t k) {
    const double m = margin_deg * kPiT / 180;
    const bool dir = rig.light_model == LightModel::Directional;
    const Eigen::Vector3d P = dir ? rig.lights[k].direction.normalized() : rig.lights[k].position_mm;
    const double hl = std::hypot(P.x(), P.y());
    cv::Mat lit(h.size(), CV_8U, cv::Scalar(0));
    if (m > 0 && std::atan2(P.z(), hl) <= m) return lit;
    if (hl < 1e-9) return cv::Mat(h.size(), CV_8U, cv::Scalar(1));
    sweepCastShadows(
        h, rig.camera.pixel_pitch_um, P.x(), P.y(),
        [&](int r, int c) {
          const Eigen::Vector3d x = rig.pixelPosition_mm(c, r, h.at<float>(r, c));
          const double t = dir ? P.z() / hl : (P.z() - x.z()) / std::hypot(P.x() - x.x(), P.y() - x.y());
          return m == 0 ? t : std::tan(std::atan(t) - m);
        },
        [&](int r, int c, float hv, float M, double) { lit.at<uint8_t>(r, c) = double(hv) >= double(M) - 0.05; });
    return lit;
  };
  const int n = 28;
  cv::Mat steep(n, n, CV_32F), gentle(n, n, CV_32F);
  cv::randu(steep, 0, 1);
  cv::GaussianBlur(steep, steep, cv::Size(0, 0), 2.0);
  steep *= 40.0;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) gentle.at<float>(r, c) = float(0.2 * std::sin(0.3 * c) * std::cos(0.2 * r) + 0.01 * c);  // slopes under 6 degrees
  Rig directional = mdtest::domeRig(n);
  directional.light_model = LightModel::Directional;
  for (Light& l : directional.lights) l.direction = l.position_mm.normalized();
  int cases = 0;
  for (const Rig& rig : {mdtest::domeRig(n), directional})
    for (int relief = 0; relief < 2; ++relief) {
      const cv::Mat& h = relief == 0 ? steep : gentle;
      const LedVisibilityMaps maps = ledVisibilityMaps(rig, h, 0.05, 10.0);
      const LedVisibility lit = ledVisibility(rig, h), clear = ledVisibility(rig, h, 0.05, 10.0);
      long long mismatch = 0, litBits = 0, clearBits = 0;
      for (size_t k = 0; k < rig.lights.size(); ++k) {
        const cv::Mat refLit = reference(rig, h, 0, k), refClear = reference(rig, h, 10.0, k);
        for (int r = 0; r < n; ++r)
          for (int c = 0; c < n; ++c) {
            const int led = static_cast<int>(k);
            const bool a = refLit.at<uint8_t>(r, c) != 0, b = refClear.at<uint8_t>(r, c) != 0;
            mismatch += (maps.lit.visible(r, c, led) != a) + (maps.clear.visible(r, c, led) != b);
            mismatch += (lit.visible(r, c, led) != a) + (clear.visible(r, c, led) != b);
            litBits += a;
            clearBits += b;
          }
      }
      EXPECT_EQ(mismatch, 0) << "case " << cases;
      const double all = double(n) * n * double(rig.lights.size());
      EXPECT_GT(litBits, 0.5 * all);
      EXPECT_LT(clearBits, litBits);  // the margin takes LEDs away
      if (relief == 0) {
        EXPECT_LT(litBits, 0.99 * all) << "case " << cases;  // the steep relief casts shadows
      } else {
        EXPECT_LT(maps.lit.swept, static_cast<int>(rig.lights.size()) / 2) << "case " << cases;  // most LEDs stand above the gentle slopes
      }
      EXPECT_GT(maps.lit.swept, 0) << "case " << cases;  // the lowest LEDs are swept on both reliefs
      ++cases;
    }
  EXPECT_EQ(cases, 4);
}

TEST(ShNormals, CastShadowsFromTheRelief) {
  // Ridges 5 µm high, 16 px apart (slopes up to about 40°): the grooves' pixels see part of the dome
  // shadowed. Rendered with a brute-force visibility; the fit given the relief must take the shadows
  // out, the fit without it is pulled toward the open sky.
  const int n = 32;
  const Rig rig = mdtest::domeRig(n);
  cv::Mat h(n, n, CV_32F);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double u = std::cos(kPiT * c / 16.0);
      h.at<float>(r, c) = float(5.0 * u * u + 0.5 * std::sin(2 * kPiT * r / 32.0));
    }
  cv::Mat truth(n, n, CV_32FC3);
  const double p = rig.camera.pixel_pitch_um;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const int c0 = std::max(0, c - 1), c1 = std::min(n - 1, c + 1), r0 = std::max(0, r - 1), r1 = std::min(n - 1, r + 1);
      const double gx = (h.at<float>(r, c1) - h.at<float>(r, c0)) / ((c1 - c0) * p);
      const double gy = -(h.at<float>(r1, c) - h.at<float>(r0, c)) / ((r1 - r0) * p);  // rows grow toward -y
      const Eigen::Vector3d nv = Eigen::Vector3d(-gx, -gy, 1).normalized();
      truth.at<cv::Vec3f>(r, c) = cv::Vec3f(float(nv.x()), float(nv.y()), float(nv.z()));
    }
  Scene s;
  s.rig = rig;
  s.plan.conditions = sh::shPatternConditions(rig);
  std::vector<cv::Mat> led(rig.lights.size());
  const Material m{0.6, 0.1, 0.3};
  for (size_t k = 0; k < led.size(); ++k) {
    led[k] = mdtest::renderLed(rig, k, truth, m);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        if (!marchedVisible(rig, h, r, c, k)) led[k].at<cv::Vec3f>(r, c) = cv::Vec3f(0, 0, 0);
  }
  for (const auto& c : s.plan.conditions) s.store.images[c.id] = mdtest::renderCondition(rig, c, led);
  const ShResult without = shNormals(s.rig, s.plan, s.store.reader(), {n, n});
  const ShResult with = shNormals(s.rig, s.plan, s.store.reader(), {n, n}, {}, {}, nullptr, h);
  const double e0 = angularError(without.normals, truth).mean_deg, e1 = angularError(with.normals, truth).mean_deg;
  EXPECT_LT(e1, 2.0) << "without the relief " << e0;
  EXPECT_LT(e1, 0.6 * e0) << "without the relief " << e0;
  EXPECT_THROW(shNormals(s.rig, s.plan, s.store.reader(), {n, n}, {}, {}, nullptr, cv::Mat(4, 4, CV_32F)), InputError);
}

TEST(ShNormals, DarkPixelsAreFilledFromNeighbours) {
  const cv::Mat truth = mdtest::bumpNormals(32, 20);
  Scene s = shScene(32, truth, Material{0.5, 0.2, 0.2});
  for (auto& [id, img] : s.store.images) img(cv::Rect(10, 10, 3, 3)).setTo(cv::Scalar(0, 0, 0));
  const ShResult r = shNormals(s.rig, s.plan, s.store.reader(), {32, 32});
  EXPECT_EQ(r.failed, 9);
  EXPECT_TRUE(r.flags.at<uint8_t>(11, 11) & kShFailed);
  const cv::Mat a = angleMap(r.normals, truth);
  EXPECT_LT(a.at<float>(11, 11), 5.0);
}

TEST(ShNormals, MissingHalfOrBadOptionsAreClearErrors) {
  Scene s = shScene(8, mdtest::bumpNormals(8, 10), Material{});
  CapturePlan p = s.plan;
  p.conditions.erase(p.conditions.begin() + 2);
  EXPECT_THROW(shNormals(s.rig, p, s.store.reader(), {8, 8}), InputError);
  ShOptions bad;
  bad.max_alpha = 0.001;
  EXPECT_THROW(shNormals(s.rig, s.plan, s.store.reader(), {8, 8}, bad), InputError);
  s.store.images["SH_l2_m1_neg"] = cv::Mat(4, 4, CV_32FC3, cv::Scalar(1, 1, 1));
  EXPECT_ANY_THROW(shNormals(s.rig, s.plan, s.store.reader(), {8, 8}));
}

TEST(ShNormals, HoleRingOfTheDefaultDome) {
  const HoleRing h = holeRing(mdtest::domeRig(8));
  EXPECT_NEAR(h.ring_polar_deg, 13.5, 0.01);
  EXPECT_NEAR(h.hole_deg, 10.0, 0.01);
  EXPECT_GE(h.leds.size(), 8u);
  Rig flat = mdtest::domeRig(8);
  flat.lights[0].position_mm = Eigen::Vector3d(0, 0, 40);
  EXPECT_EQ(holeRing(flat).hole_deg, 0);
}
