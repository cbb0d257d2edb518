// Robust Lambertian photometric stereo: exactness, outliers, near field vs directional, bad input.
#include <gtest/gtest.h>

#include <random>

#include "core/normals/ps.hpp"
#include "core/util/error.hpp"
#include "scene.hpp"

using namespace md;
using namespace md::normals;
using mdtest::ImageStore;
using mdtest::Material;

namespace {
// Every 4th dome LED as point-light conditions (94 lights).
void pointLights(const Rig& rig, std::vector<int>& leds, std::vector<std::string>& ids) {
  for (size_t k = 0; k < rig.lights.size(); k += 4) {
    leds.push_back(static_cast<int>(k));
    ids.push_back(pointConditionId(static_cast<int>(k)));
  }
}

ImageStore render(const Rig& rig, const std::vector<int>& leds, const cv::Mat& normals, const Material& m,
                  double noise = 0, unsigned seed = 1) {
  ImageStore st;
  std::mt19937 rng(seed);
  for (int k : leds) {
    cv::Mat img = mdtest::renderLed(rig, static_cast<size_t>(k), normals, m);
    if (noise > 0) {
      cv::Mat nz(img.size(), CV_32FC3);
      cv::randn(nz, 0, noise);
      img += nz;
    }
    st.images[pointConditionId(k)] = img;
  }
  return st;
}
}  // namespace

TEST(PhotometricStereo, RecoversLambertianSphereExactlyWithoutNoise) {
  const Rig rig = mdtest::domeRig(64);
  const cv::Mat truth = mdtest::sphereNormals(64, 60);
  std::vector<int> leds;
  std::vector<std::string> ids;
  pointLights(rig, leds, ids);
  const ImageStore st = render(rig, leds, truth, Material{0.6, 0, 0});
  const PsResult r = photometricStereo(rig, leds, ids, st.reader(), {64, 64});
  const AngularStats e = angularError(r.normals, truth);
  EXPECT_LT(e.mean_deg, 0.01);
  EXPECT_LT(e.p95_deg, 0.02);
  EXPECT_EQ(r.failed, 0);
  // a Lambertian surface: the fit's relative residual is at rounding level
  EXPECT_LT(cv::norm(r.residual, cv::NORM_INF), 1e-3);
  // albedo: the rendered scale is 1000 * rho / pi per unit irradiance
  EXPECT_NEAR(r.albedo.at<cv::Vec3f>(32, 32)[1], 1000 * 0.6 / 3.14159265, 0.5);
}

TEST(PhotometricStereo, RobustToSpecularHighlightsAndNoise) {
  const Rig rig = mdtest::domeRig(48);
  const cv::Mat truth = mdtest::bumpNormals(48, 35);
  std::vector<int> leds;
  std::vector<std::string> ids;
  pointLights(rig, leds, ids);
  const ImageStore st = render(rig, leds, truth, Material{0.5, 0.4, 0.08}, 0.3);
  const PsResult robust = photometricStereo(rig, leds, ids, st.reader(), {48, 48});
  PsOptions plain;
  plain.dark_fraction = 0;
  plain.bright_fraction = 0;
  plain.refits = 0;
  plain.glossy_residual = 0;
  const PsResult ls = photometricStereo(rig, leds, ids, st.reader(), {48, 48}, plain);
  const AngularStats er = angularError(robust.normals, truth), el = angularError(ls.normals, truth);
  EXPECT_LT(er.mean_deg, 1.5) << "plain least squares: " << el.mean_deg;
  EXPECT_LT(er.mean_deg, 0.5 * el.mean_deg);
}

TEST(PhotometricStereo, NearFieldGeometryMattersAndDirectionalRigsWork) {
  // A 2.5 mm field (40 µm/px) under the 40 mm dome: the direction to one LED changes by several
  // degrees across the field, so treating the lights as directional is visibly wrong.
  Rig rig = mdtest::domeRig(64, 40.0);
  const cv::Mat truth = mdtest::bumpNormals(64, 25);
  std::vector<int> leds;
  std::vector<std::string> ids;
  pointLights(rig, leds, ids);
  const ImageStore st = render(rig, leds, truth, Material{0.6, 0, 0});
  const PsResult near = photometricStereo(rig, leds, ids, st.reader(), {64, 64});
  Rig dir = rig;
  dir.light_model = LightModel::Directional;
  for (auto& l : dir.lights) l.direction = l.position_mm.normalized();
  const PsResult far = photometricStereo(dir, leds, ids, st.reader(), {64, 64});
  const double en = angularError(near.normals, truth).mean_deg, ef = angularError(far.normals, truth).mean_deg;
  EXPECT_LT(en, 0.05);
  EXPECT_GT(ef, 10 * en + 0.5) << "near " << en << " directional " << ef;

  // Data rendered with directional lights (DiLiGenT-like) is recovered with the directional model.
  const ImageStore sd = render(dir, leds, truth, Material{0.6, 0, 0});
  const PsResult d = photometricStereo(dir, leds, ids, sd.reader(), {64, 64});
  EXPECT_LT(angularError(d.normals, truth).mean_deg, 0.05);
}

TEST(PhotometricStereo, NearFieldSecondPassUsesIntegratedHeights) {
  Rig rig = mdtest::domeRig(32, 40.0);
  const cv::Mat truth = mdtest::bumpNormals(32, 20);
  std::vector<int> leds;
  std::vector<std::string> ids;
  pointLights(rig, leds, ids);
  const ImageStore st = render(rig, leds, truth, Material{0.6, 0, 0});
  PsOptions o;
  o.near_field_passes = 2;
  const PsResult r = photometricStereo(rig, leds, ids, st.reader(), {32, 32}, o);
  // Rendered on the stage plane, so the second pass (at the integrated heights) must stay accurate.
  EXPECT_LT(angularError(r.normals, truth).mean_deg, 1.0);
}

TEST(PhotometricStereo, PixelSolverAndBadInput) {
  Eigen::Matrix3Xf s(3, 6);
  s << 1, 0, 0, 0.6f, 0, -0.6f, 0, 1, 0, 0, 0.6f, 0, 1, 1, 1, 0.8f, 0.8f, 0.8f;
  const Eigen::Vector3f b0(0.2f, -0.1f, 0.9f);
  Eigen::VectorXf v = (s.transpose() * b0).cwiseMax(0.f);
  Eigen::Vector3f b;
  std::vector<uint8_t> used;
  PsOptions o;
  o.dark_fraction = 0;
  o.bright_fraction = 0;
  ASSERT_TRUE(solvePixelLambertian(v, s, o, b, used));
  EXPECT_LT((b - b0).norm(), 1e-4);
  Eigen::VectorXf dark = Eigen::VectorXf::Zero(6);
  EXPECT_FALSE(solvePixelLambertian(dark.head(2), s.leftCols(2), o, b, used));

  const Rig rig = mdtest::domeRig(16);
  ImageStore st;
  st.images["L000"] = cv::Mat(8, 8, CV_32FC3, cv::Scalar(1, 1, 1));  // wrong size
  std::vector<int> leds{0, 1, 2, 3};
  std::vector<std::string> ids{"L000", "L001", "L002", "L003"};
  for (int k = 1; k < 4; ++k) st.images[ids[static_cast<size_t>(k)]] = cv::Mat(16, 16, CV_32FC3, cv::Scalar(1, 1, 1));
  const ImageReader wrongSize = [&](const std::string& id, const cv::Rect& roi) {
    return id == "L000" ? st.images.at(id) : st.images.at(id)(roi).clone();  // ignores the ROI: 8x8
  };
  EXPECT_THROW(photometricStereo(rig, leds, ids, wrongSize, {16, 16}), InputError);
  EXPECT_THROW(photometricStereo(rig, {0, 1, 2}, ids, st.reader(), {16, 16}), InputError);
  EXPECT_THROW(photometricStereo(rig, {0, 1, 2, 999}, ids, st.reader(), {16, 16}), InputError);
  PsOptions bad;
  bad.min_lights = 2;
  EXPECT_THROW(photometricStereo(rig, leds, ids, st.reader(), {16, 16}, bad), InputError);
}

// The dome's stray light (normal-independent, Rig::strayIrradiance) pulls Lambertian photometric
// stereo's slopes toward the zenith; with PsOptions::stray_light the fourth unknown removes it.
TEST(PhotometricStereo, StrayLightTermRemovesTheTiltBias) {
  const Rig rig = mdtest::domeRig(48);
  const cv::Mat truth = mdtest::sphereNormals(48, 50);
  std::vector<int> leds;
  std::vector<std::string> ids;
  pointLights(rig, leds, ids);
  ImageStore st = render(rig, leds, truth, Material{0.6, 0, 0});
  for (size_t i = 0; i < leds.size(); ++i) {
    cv::Mat& img = st.images[ids[i]];
    const size_t k = static_cast<size_t>(leds[i]);
    for (int r = 0; r < img.rows; ++r)
      for (int c = 0; c < img.cols; ++c) {
        // the stray light returned with the Lambertian albedo: 1000 rho / pi per unit irradiance
        const double E = rig.lights[k].intensity_rgb.mean() * rig.strayIrradiance(k, rig.pixelPosition_mm(c, r), 0.10, 0.027);
        img.at<cv::Vec3f>(r, c) += cv::Vec3f::all(static_cast<float>(1000.0 * 0.6 / 3.14159265 * E));
      }
  }
  PsOptions plain;
  PsOptions stray;
  stray.stray_light = true;
  const PsResult r0 = photometricStereo(rig, leds, ids, st.reader(), {48, 48}, plain);
  const PsResult r1 = photometricStereo(rig, leds, ids, st.reader(), {48, 48}, stray);
  // Tilt bias without the term: the estimated normals lean toward the zenith.
  double tiltTruth = 0, tiltPlain = 0;
  for (int r = 0; r < 48; ++r)
    for (int c = 0; c < 48; ++c) {
      tiltTruth += std::acos(truth.at<cv::Vec3f>(r, c)[2]);
      tiltPlain += std::acos(r0.normals.at<cv::Vec3f>(r, c)[2]);
    }
  EXPECT_LT(tiltPlain, 0.97 * tiltTruth);
  const double e0 = angularError(r0.normals, truth).mean_deg, e1 = angularError(r1.normals, truth).mean_deg;
  EXPECT_GT(e0, 0.5);
  EXPECT_LT(e1, 0.05);
  EXPECT_LT(e1, 0.1 * e0);
}

// The relative residual tells a pixel that behaves like a Lambertian surface on the lights PS used
// from a glossy one (the fit uses it to weigh PS against SH normals).
TEST(PhotometricStereo, ResidualIsHighWhereTheSurfaceIsGlossy) {
  const Rig rig = mdtest::domeRig(32);
  const cv::Mat truth = mdtest::bumpNormals(32, 20);
  std::vector<int> leds;
  std::vector<std::string> ids;
  pointLights(rig, leds, ids);
  const PsResult matte = photometricStereo(rig, leds, ids, render(rig, leds, truth, Material{0.6, 0, 0}, 0.5).reader(), {32, 32});
  const PsResult glossy =
      photometricStereo(rig, leds, ids, render(rig, leds, truth, Material{0.2, 0.6, 0.3}, 0.5).reader(), {32, 32});
  const double m = cv::mean(matte.residual)[0], g = cv::mean(glossy.residual)[0];
  EXPECT_LT(m, 0.02);
  EXPECT_GT(g, 0.06);
  EXPECT_GT(g, 4 * m);
}

// A conductor (a GGX lobe and no diffuse part): Lambertian PS fits a cosine to the lobe and tilts
// the normal away from it; the glossy pixels' lobe centre (PsOptions::glossy_residual) finds it.
TEST(PhotometricStereo, GlossyPixelsTakeTheSpecularLobesCentre) {
  const Rig rig = mdtest::domeRig(32);
  const cv::Mat truth = mdtest::bumpNormals(32, 20);
  std::vector<int> leds;
  std::vector<std::string> ids;
  pointLights(rig, leds, ids);
  const ImageStore st = render(rig, leds, truth, Material{0.0, 1.0, 0.15}, 0.5);
  PsOptions lo;
  lo.glossy_residual = 0;
  const PsResult lambert = photometricStereo(rig, leds, ids, st.reader(), {32, 32}, lo);
  const PsOptions o;  // glossy_residual 0.2
  const PsResult spec = photometricStereo(rig, leds, ids, st.reader(), {32, 32}, o);
  const AngularStats el = angularError(lambert.normals, truth), es = angularError(spec.normals, truth);
  EXPECT_EQ(lambert.glossy, 0);
  EXPECT_EQ(spec.glossy, 32 * 32);  // every pixel is glossy
  EXPECT_GT(el.mean_deg, 3.0);
  EXPECT_LT(es.mean_deg, 0.6) << "Lambertian: " << el.mean_deg;  // 0.45 against 11.0
  // a Lambertian surface keeps its Lambertian normals
  const ImageStore matte = render(rig, leds, truth, Material{0.6, 0, 0}, 0.5);
  const PsResult m = photometricStereo(rig, leds, ids, matte.reader(), {32, 32}, o);
  EXPECT_EQ(m.glossy, 0);
  // the pixel function: a lobe around a known normal, and too few bright lights
  Eigen::Matrix3Xf s(3, 0);
  Eigen::VectorXf v(0);
  Eigen::Vector3f n;
  EXPECT_FALSE(specularNormal(v, s, n));
}
