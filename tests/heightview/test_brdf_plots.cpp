// What the basis BRDF views draw, checked against the model evaluated directly and against the
// closed forms of a Lambertian and a Beckmann basis.
#include <gtest/gtest.h>

#include <cmath>

#include "widgets/brdfview/brdf_plots.hpp"

namespace bp = md::widgets::brdfplot;
using md::svbrdf::Basis;

namespace {
const Eigen::Vector3d kN(0, 0, 1);

Basis lambertian() {
  Basis b;
  b.diffuse_rgb = Eigen::Vector3d(0.2, 0.5, 0.3);
  b.specular = 0;
  return b;
}
}  // namespace

TEST(BrdfPlots, LobeOfAGlossyBasisPeaksAtTheMirrorDirection) {
  const Basis b = md::svbrdf::makeBeckmannBasis({0.05, 0.05, 0.05}, 1.0, 0.08);
  const Eigen::Vector3d light = bp::direction(40, 30);
  const bp::Lobe l = bp::lobe(b, light, 90, 144);  // 1 degree x 2.5 degree grid
  ASSERT_EQ(l.directions.size(), size_t(91 * 144));
  const Eigen::Vector3d mirror = bp::direction(40, 210);
  EXPECT_LT(std::acos(std::clamp(l.maxDirection.dot(mirror), -1.0, 1.0)) * 180 / M_PI, 3.0);
  // Every value is the model's.
  for (size_t k = 0; k < l.directions.size(); k += 997)
    EXPECT_NEAR(l.values[k], std::max(0.0, md::svbrdf::evalBasis(b, kN, l.directions[k], light)[1]), 1e-12);
}

TEST(BrdfPlots, LambertianLobeIsAHemisphereOfAlbedoOverPi) {
  const bp::Lobe l = bp::lobe(lambertian(), bp::direction(60, 0));
  for (double v : l.values) EXPECT_NEAR(v, 0.5 / M_PI, 1e-12);
}

TEST(BrdfPlots, SliceIsTheFigure10Geometry) {
  const Basis b = md::svbrdf::makeBeckmannBasis({0.1, 0.2, 0.1}, 0.8, 0.15);
  const bp::Slice s = bp::slice135(b);
  ASSERT_EQ(s.angle_deg.size(), 161u);
  EXPECT_DOUBLE_EQ(s.angle_deg.front(), 10.0);
  EXPECT_DOUBLE_EQ(s.angle_deg.back(), 170.0);
  // A narrow lobe peaks at the mirror direction, 135 degrees (a wide one a little beyond it, toward
  // grazing: the 1 / (4 cos theta_o cos theta_i) factor).
  const bp::Slice narrow = bp::slice135(md::svbrdf::makeBeckmannBasis({0.1, 0.2, 0.1}, 0.8, 0.04));
  const auto peak = std::max_element(narrow.value.begin(), narrow.value.end()) - narrow.value.begin();
  EXPECT_NEAR(narrow.angle_deg[size_t(peak)], 135.0, 1.0);
  const auto widePeak = std::max_element(s.value.begin(), s.value.end()) - s.value.begin();
  EXPECT_GE(s.angle_deg[size_t(widePeak)], 135.0);
  // At 135 degrees: light at 45 degrees on -x, view at 45 degrees on +x.
  const Eigen::Vector3d i(-std::sin(M_PI / 4), 0, std::cos(M_PI / 4)), o(std::sin(M_PI / 4), 0, std::cos(M_PI / 4));
  EXPECT_NEAR(s.value[125], md::svbrdf::evalBasis(b, kN, o, i)[1], 1e-12);
}

TEST(BrdfPlots, HalfDifferenceAnglesGiveTheRightLightAndView) {
  Eigen::Vector3d i, o;
  bp::halfDiffToLightView(0, 30, 90, i, o);  // h = n: light and view mirror each other about n
  EXPECT_NEAR(i.y(), std::sin(M_PI / 6), 1e-12);
  EXPECT_NEAR(o.y(), -std::sin(M_PI / 6), 1e-12);
  EXPECT_NEAR(i.z(), o.z(), 1e-12);
  bp::halfDiffToLightView(25, 40, 90, i, o);
  const Eigen::Vector3d h = (i + o).normalized();
  EXPECT_NEAR(std::acos(h.z()) * 180 / M_PI, 25, 1e-9);
  EXPECT_NEAR(std::acos(std::clamp(h.dot(i), -1.0, 1.0)) * 180 / M_PI, 40, 1e-9);
}

TEST(BrdfPlots, ThetaHThetaDImage) {
  const Basis b = md::svbrdf::makeBeckmannBasis({0.1, 0.2, 0.1}, 0.8, 0.2);
  const cv::Mat img = bp::thetaHThetaD(b, 30);
  ASSERT_EQ(img.rows, 30);
  ASSERT_EQ(img.cols, 30);
  // A value is the model's at its angles.
  Eigen::Vector3d i, o;
  bp::halfDiffToLightView(4.5, 10.5, 90, i, o);  // column 1, row 3 at 3 degrees a bin
  EXPECT_NEAR(img.at<double>(3, 1), md::svbrdf::evalBasis(b, kN, o, i)[1], 1e-12);
  // The specular peak is at small theta_h; it falls along theta_h.
  EXPECT_GT(img.at<double>(5, 0), 10 * img.at<double>(5, 15));
  // With phi_d = 90 degrees light and view stay above the horizon; with phi_d = 0 large theta_h
  // and theta_d put the light below it: zero there.
  EXPECT_GT(img.at<double>(29, 29), 0.0);
  EXPECT_EQ(bp::thetaHThetaD(b, 30, 0.0).at<double>(29, 29), 0.0);
  EXPECT_GT(bp::thetaHThetaD(b, 30, 0.0).at<double>(3, 3), 0.0);
  // A Lambertian basis is flat wherever both are above the horizon.
  const cv::Mat flat = bp::thetaHThetaD(lambertian(), 30);
  EXPECT_NEAR(flat.at<double>(0, 0), 0.5 / M_PI, 1e-12);
  EXPECT_NEAR(flat.at<double>(10, 10), 0.5 / M_PI, 1e-12);
}
