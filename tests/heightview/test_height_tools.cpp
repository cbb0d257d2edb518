// The height view's measurements: coordinates, plane fits and tilt removal, profiles across known
// shapes, and the ray/surface intersection behind picking.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/util/error.hpp"
#include "widgets/heightview/height_tools.hpp"

namespace hf = md::widgets::heightfield;

namespace {

// z = a x + b y + c over a rows x cols map at `pitch`, with optional Gaussian noise.
cv::Mat planeMap(int rows, int cols, double pitch, double a, double b, double c, double noise = 0, unsigned seed = 1) {
  const hf::Grid g{rows, cols, pitch};
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  cv::Mat h(rows, cols, CV_32FC1);
  for (int r = 0; r < rows; ++r)
    for (int col = 0; col < cols; ++col) {
      const auto xy = g.toUm(col, r);
      h.at<float>(r, col) = static_cast<float>(a * xy.x() + b * xy.y() + c + (noise > 0 ? n(rng) : 0.0));
    }
  return h;
}

}  // namespace

TEST(HeightTools, CoordinatesAreTheStageFrame) {
  const hf::Grid g{100, 200, 0.5};
  // Pixel centres: column 0 at x = -(W/2 - 0.5) pitch, row 0 at the top (+y).
  EXPECT_DOUBLE_EQ(g.toUm(0, 0).x(), -49.75);
  EXPECT_DOUBLE_EQ(g.toUm(0, 0).y(), 24.75);
  EXPECT_DOUBLE_EQ(g.toUm(199, 99).x(), 49.75);
  EXPECT_DOUBLE_EQ(g.toUm(199, 99).y(), -24.75);
  const auto px = g.toPixel(12.3, -4.5);
  EXPECT_NEAR(g.toUm(px.x(), px.y()).x(), 12.3, 1e-12);
  EXPECT_NEAR(g.toUm(px.x(), px.y()).y(), -4.5, 1e-12);
}

TEST(HeightTools, PlaneFitRemovesATiltToBelowAThousandthOfAMicron) {
  // 2 % slope in x, -1 % in y, 3 um offset: 10 um of tilt across a 512 px map at 0.62 um.
  const cv::Mat h = planeMap(512, 480, 0.62, 0.02, -0.01, 3.0);
  EXPECT_GT(hf::rmsAboutMean(h), 1.0);
  const hf::Plane p = hf::fitPlane(h, 0.62);
  EXPECT_NEAR(p.a, 0.02, 1e-7);
  EXPECT_NEAR(p.b, -0.01, 1e-7);
  EXPECT_NEAR(p.c, 3.0, 1e-5);
  EXPECT_NEAR(p.tiltDeg(), std::atan(std::hypot(0.02, 0.01)) * 180 / M_PI, 1e-6);
  const cv::Mat flat = hf::subtractPlane(h, 0.62, p);
  EXPECT_LT(hf::rmsAboutMean(flat), 1e-3);
}

TEST(HeightTools, MaskedPitDoesNotBiasThePlane) {
  // A pit in a noisy tilted plane: with the pit masked out the fit finds the plane; without the mask it does not.
  cv::Mat h = planeMap(200, 200, 1.0, 0.05, 0.03, 0.0, 0.01);
  cv::Mat mask(200, 200, CV_8UC1, cv::Scalar(255));
  h(cv::Rect(80, 80, 40, 40)).setTo(-30.0f);  // a deep pit, masked out of the fit
  mask(cv::Rect(78, 78, 44, 44)).setTo(0);
  const hf::Plane p = hf::fitPlane(h, 1.0, mask);
  EXPECT_NEAR(p.a, 0.05, 2e-4);
  EXPECT_NEAR(p.b, 0.03, 2e-4);
  EXPECT_GT(std::abs(hf::fitPlane(h, 1.0).c - p.c), 0.5);
}

TEST(HeightTools, PlaneThroughThreePoints) {
  const hf::Plane p = hf::planeThrough({0, 0, 1}, {10, 0, 2}, {0, 10, -1});
  EXPECT_NEAR(p.a, 0.1, 1e-12);
  EXPECT_NEAR(p.b, -0.2, 1e-12);
  EXPECT_NEAR(p.c, 1.0, 1e-12);
  EXPECT_THROW(hf::planeThrough({0, 0, 0}, {1, 1, 5}, {2, 2, 3}), md::InputError);  // collinear in x-y
}

TEST(HeightTools, BadInputIsNamed) {
  EXPECT_THROW(hf::fitPlane(cv::Mat(), 1.0), md::InputError);
  EXPECT_THROW(hf::fitPlane(cv::Mat(4, 4, CV_32FC3), 1.0), md::InputError);
  EXPECT_THROW(hf::fitPlane(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0)), -1.0), md::InputError);
  cv::Mat line(1, 10, CV_32FC1, cv::Scalar(1));
  try {
    hf::fitPlane(line, 1.0);
    FAIL() << "a single row has no plane";
  } catch (const md::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one line"), std::string::npos) << e.what();
  }
}

TEST(HeightTools, ProfileAcrossAStepHasTheStepsHeights) {
  // Left half 0 um, right half 5 um, pitch 0.5 um: a profile along y = 0 from x = -40 to x = 40.
  const hf::Grid g{64, 200, 0.5};
  cv::Mat h(64, 200, CV_32FC1, cv::Scalar(0));
  h(cv::Rect(100, 0, 100, 64)).setTo(5.0f);
  const hf::Profile p = hf::profile(h, g.pitch_um, {-40, 0}, {40, 0});
  ASSERT_GE(p.distance_um.size(), 150u);
  EXPECT_DOUBLE_EQ(p.distance_um.front(), 0.0);
  EXPECT_NEAR(p.distance_um.back(), 80.0, 1e-9);
  EXPECT_NEAR(p.length_um(), 80.0, 1e-12);
  for (size_t i = 0; i < p.distance_um.size(); ++i) {
    const double x = -40 + p.distance_um[i];
    if (x < -0.5) {
      EXPECT_NEAR(p.height_um[i], 0.0, 1e-6) << "x " << x;
    }
    if (x > 0.5) {
      EXPECT_NEAR(p.height_um[i], 5.0, 1e-6) << "x " << x;
    }
  }
}

TEST(HeightTools, ProfileOfAPlaneFollowsItsSlope) {
  const cv::Mat h = planeMap(100, 100, 0.62, 0.1, 0.0, 2.0);
  const hf::Profile p = hf::profile(h, 0.62, {-20, -10}, {20, 20}, 51);  // 50 um long
  ASSERT_EQ(p.distance_um.size(), 51u);
  for (size_t i = 0; i < p.distance_um.size(); ++i)
    EXPECT_NEAR(p.height_um[i], 0.1 * p.xy_um[i].x() + 2.0, 1e-5);
  EXPECT_NEAR(p.distance_um.back(), 50.0, 1e-9);
  // Outside the map: left out.
  EXPECT_TRUE(hf::profile(h, 0.62, {100, 100}, {200, 200}).distance_um.empty());
}

TEST(HeightTools, RayHitsTheSurfaceWhereItIs) {
  // A ramp z = 0.2 x; a vertical ray at (5, 3) hits it at z = 1; with exaggeration 10 the world
  // surface is 10 z but the returned height stays the map's.
  const cv::Mat h = planeMap(80, 80, 0.5, 0.2, 0.0, 0.0);
  auto hit = hf::intersectRay(h, 0.5, 1.0, {5, 3, 100}, {0, 0, -1});
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->x(), 5, 1e-9);
  EXPECT_NEAR(hit->y(), 3, 1e-9);
  EXPECT_NEAR(hit->z(), 1.0, 1e-5);
  // An oblique ray: from above (0, 0) toward +x, descending 1 in 1 (exaggeration 10: surface 2 x).
  hit = hf::intersectRay(h, 0.5, 10.0, {-15, 0, 30}, Eigen::Vector3d(1, 0, -1));
  ASSERT_TRUE(hit);
  // -15 + t = x, 30 - t = 2 x -> x = 5.
  EXPECT_NEAR(hit->x(), 5.0, 1e-4);
  EXPECT_NEAR(hit->z(), 1.0, 1e-4);
  EXPECT_FALSE(hf::intersectRay(h, 0.5, 1.0, {100, 100, 10}, {0, 0, -1}));  // misses the map
  EXPECT_FALSE(hf::intersectRay(h, 0.5, 1.0, {0, 0, 10}, {0, 0, 1}));     // looks away
}

TEST(HeightTools, StrideKeepsTheLastIndex) {
  EXPECT_EQ(hf::strideIndices(10, 4), (std::vector<int>{0, 4, 8, 9}));
  EXPECT_EQ(hf::strideIndices(9, 4), (std::vector<int>{0, 4, 8}));
  EXPECT_EQ(hf::strideIndices(3, 1), (std::vector<int>{0, 1, 2}));
}
