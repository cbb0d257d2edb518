// The independent renderer's physics (tests/indep/indep_render.hpp): normalised NDFs, Smith's
// white-furnace identity, exact Fresnel, reciprocity, ray-marched cast shadows against a step, and
// the samples' truth.
#include <gtest/gtest.h>

#include <cmath>

#include "indep_render.hpp"

using namespace indep;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Integral over the hemisphere of f(h) d omega, on a (theta, phi) grid fine enough for alpha >= 0.1.
template <class F>
double hemisphere(F&& f, int nt = 3000, int np = 256) {
  double s = 0;
  for (int i = 0; i < nt; ++i) {
    const double th = (i + 0.5) * (kPi / 2) / nt;
    for (int j = 0; j < np; ++j) {
      const double ph = (j + 0.5) * 2 * kPi / np;
      const V3 h{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
      s += f(h) * std::sin(th);
    }
  }
  return s * (kPi / 2 / nt) * (2 * kPi / np);
}
}  // namespace

TEST(IndepRender, MicrofacetNdfsAreNormalised) {
  EXPECT_NEAR(hemisphere([](V3 h) { return ggxD(h, 0.10, 0.14) * h.z; }), 1.0, 2e-3);
  EXPECT_NEAR(hemisphere([](V3 h) { return ggxD(h, 0.3, 0.3) * h.z; }), 1.0, 2e-3);
  EXPECT_NEAR(hemisphere([](V3 h) { return beckmannD(h, 0.20, 0.20) * h.z; }), 1.0, 2e-3);
  EXPECT_NEAR(hemisphere([](V3 h) { return beckmannD(h, 0.15, 0.25) * h.z; }), 1.0, 2e-3);
}

// Smith: the projected area of the visible microfacets is the macro-surface's, for any direction.
TEST(IndepRender, SmithMaskingPassesTheWhiteFurnace) {
  for (double deg : {0.0, 30.0, 55.0, 70.0}) {
    const V3 wo{std::sin(deg * kPi / 180) * 0.8, std::sin(deg * kPi / 180) * 0.6, std::cos(deg * kPi / 180)};
    const double g1 = 1 / (1 + ggxLambda(wo, 0.10, 0.14));
    const double v = hemisphere([&](V3 h) { return ggxD(h, 0.10, 0.14) * std::max(0.0, dot(wo, h)); });
    EXPECT_NEAR(g1 * v, wo.z, 3e-3) << deg;
    const double g1b = 1 / (1 + beckmannLambda(wo, 0.2, 0.2));
    const double vb = hemisphere([&](V3 h) { return beckmannD(h, 0.2, 0.2) * std::max(0.0, dot(wo, h)); });
    EXPECT_NEAR(g1b * vb, wo.z, 3e-3) << deg;
  }
}

TEST(IndepRender, FresnelIsExact) {
  EXPECT_NEAR(fresnelDielectric(1.0, 1.5), 0.04, 1e-12);
  EXPECT_NEAR(fresnelDielectric(0.0, 1.5), 1.0, 1e-12);
  // Brewster's angle: p vanishes, F = rs^2 / 2
  const double tb = std::atan(1.5), ci = std::cos(tb), ct = std::cos(std::asin(std::sin(tb) / 1.5));
  const double rs = (ci - 1.5 * ct) / (ci + 1.5 * ct);
  EXPECT_NEAR(fresnelDielectric(ci, 1.5), 0.5 * rs * rs, 1e-12);
  // a conductor without absorption is a dielectric
  for (double c : {1.0, 0.8, 0.5, 0.2, 0.05}) EXPECT_NEAR(fresnelConductor(c, 1.7, 0.0), fresnelDielectric(c, 1.7), 1e-12) << c;
  // gold (red channel) at normal incidence: ((n-1)^2 + k^2) / ((n+1)^2 + k^2)
  const double n = 0.143, k = 3.983;
  EXPECT_NEAR(fresnelConductor(1.0, n, k), ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k), 1e-12);
  EXPECT_NEAR(fresnelConductor(1e-9, n, k), 1.0, 1e-6);
}

TEST(IndepRender, EveryFamilyIsReciprocalAndZeroBelowTheHorizon) {
  for (const char* name : {"coin", "banknote", "sphere"}) {
    const Scene s = makeScene(name, 32);
    for (const Material& m : s.materials) {
      const V3 n = normalized({0.1, -0.2, 1}), t = normalized(V3{1, 0, 0} - n.x * n);
      const V3 a = normalized({0.5, 0.2, 0.8}), b = normalized({-0.3, 0.4, 0.9});
      const RGB f1 = evalBrdf(m, n, t, a, b), f2 = evalBrdf(m, n, t, b, a);
      for (int c = 0; c < 3; ++c) {
        EXPECT_GT(f1[size_t(c)], 0) << m.name;
        EXPECT_NEAR(f1[size_t(c)], f2[size_t(c)], 1e-12 * (1 + f1[size_t(c)])) << m.name;
      }
      EXPECT_EQ(evalBrdf(m, n, t, normalized({1, 0, -0.5}), b)[0], 0.0) << m.name;
    }
  }
}

// A plateau of height 50 um starting at column 40, lit from +x... the plateau shadows the floor on the
// side away from the light: light from -x at 30 degrees of elevation leaves a shadow of
// 50 / (pitch tan 30) = 8.66 px on the floor beyond the plateau's edge.
TEST(IndepRender, RayMarchedShadowOfAStep) {
  Scene s;
  s.width = 80;
  s.height = 8;
  s.pitch_um = 10;
  s.height_um = cv::Mat::zeros(8, 80, CV_64F);
  s.height_um(cv::Rect(0, 0, 40, 8)).setTo(50.0);  // plateau on the left, floor from column 40
  const double e = 30 * kPi / 180;
  Light l;
  l.dir = {-std::cos(e), 0, std::sin(e)};  // toward -x, i.e. toward the plateau
  int shadowed = 0;
  for (int c = 40; c < 80; ++c) shadowed += castShadow(s, 4, c, l) ? 1 : 0;
  EXPECT_NEAR(shadowed, 50 / (10 * std::tan(e)), 1.0);
  for (int c = 0; c < 40; ++c) EXPECT_FALSE(castShadow(s, 4, c, l)) << c;  // the plateau itself is lit
  l.dir = {std::cos(e), 0, std::sin(e)};                                     // from the floor's side: no shadow
  for (int c = 40; c < 80; ++c) EXPECT_FALSE(castShadow(s, 4, c, l)) << c;
  // a near-field light straight above the edge: nothing shadowed
  l.dir = {0, 0, 1};
  l.distance_mm = 40;
  for (int c = 0; c < 80; ++c) EXPECT_FALSE(castShadow(s, 4, c, l)) << c;
}

TEST(IndepRender, SamplesHaveTheirMaterialsAndAnalyticSphereNormals) {
  const Scene coin = makeScene("coin", 128);
  std::vector<int> count(coin.materials.size(), 0);
  for (int r = 0; r < 128; ++r)
    for (int c = 0; c < 128; ++c)
      if (coin.mask.at<uchar>(r, c)) ++count[coin.material.at<uchar>(r, c)];
  for (size_t m = 0; m < count.size(); ++m) EXPECT_GT(count[m], 40) << coin.materials[m].name;
  const Scene note = makeScene("banknote", 128);
  std::vector<int> nc(note.materials.size(), 0);
  for (int r = 0; r < 128; ++r)
    for (int c = 0; c < 128; ++c) ++nc[note.material.at<uchar>(r, c)];
  for (size_t m = 0; m < nc.size(); ++m) EXPECT_GT(nc[m], 500) << note.materials[m].name;
  const Scene sp = makeScene("sphere", 64);
  const double R = 0.45 * 64;
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) {
      if (!sp.mask.at<uchar>(r, c)) continue;
      const cv::Vec3d n = sp.normals.at<cv::Vec3d>(r, c);
      EXPECT_NEAR(n.dot(n), 1.0, 1e-12);
      EXPECT_NEAR(n[0], (c + 0.5 - 32) / R, 1e-12);
      EXPECT_NEAR(n[1], (32 - r - 0.5) / R, 1e-12);
    }
  const auto L = ringLights(96, 8, 60, 0, 1);
  EXPECT_NEAR(double(L.size()), 96, 8);
  for (const Light& l : L) EXPECT_NEAR(dot(l.dir, l.dir), 1.0, 1e-12);
}
