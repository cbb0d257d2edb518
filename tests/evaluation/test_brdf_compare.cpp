// Ground-truth comparisons: matching bases to materials, BRDF errors, the 135 degree slice,
// normal deviation and R^2.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/evaluation/ground_truth.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::eval;

TEST(BrdfCompare, SliceOfAMaterialWithItselfIsZeroAndWithAnotherIsNot) {
  const sim::Material& steel = sim::merlMaterial("steel");
  const sim::Material& latex = sim::merlMaterial("green-latex");
  const SliceError self = sliceError(localBrdf(steel), localBrdf(steel));
  EXPECT_EQ(self.relative_rms, 0.0);
  EXPECT_EQ(self.log_rms, 0.0);
  const SliceError other = sliceError(localBrdf(latex), localBrdf(steel));
  EXPECT_GT(other.relative_rms, 0.5);
  EXPECT_GT(other.log_rms, 0.1);
  // A BRDF 10 % too bright everywhere has a relative error of exactly 0.1.
  const LocalBrdf bright = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& i) -> Eigen::Vector3d {
    return 1.1 * steel.eval(Eigen::Vector3d(0, 0, 1), o, i);
  };
  EXPECT_NEAR(sliceError(bright, localBrdf(steel)).relative_rms, 0.1, 1e-12);
  EXPECT_NEAR(relativeRmsError(bright, localBrdf(steel), comparisonDirections()), 0.1, 1e-12);
  // The parts of the slice: a BRDF wrong only on the mirror side (views beyond 20 degrees there)
  // keeps its central error (views within 10 degrees of the normal) at 0.
  const LocalBrdf mirrorOff = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& i) -> Eigen::Vector3d {
    const double t = std::atan2(o.x(), o.z()) * 180 / std::numbers::pi;
    return (t > 15 ? 2.0 : 1.0) * steel.eval(Eigen::Vector3d(0, 0, 1), o, i);
  };
  const SliceError part = sliceError(mirrorOff, localBrdf(steel));
  EXPECT_EQ(part.central_relative_rms, 0.0);
  EXPECT_NEAR(part.mirror_side_relative_rms, 1.0, 1e-12);
  EXPECT_GT(part.relative_rms, 0.5);
  EXPECT_NEAR(sliceError(bright, localBrdf(steel)).central_relative_rms, 0.1, 1e-12);
}

TEST(BrdfCompare, SliceGeometryPutsTheMirrorAt135Degrees) {
  const auto pairs = slicePairs();
  ASSERT_EQ(pairs.size(), 161u);  // -80 .. 80 in 1 degree steps
  // The sample at t = 45 (index 125) is the mirror direction of the light.
  const auto& d = pairs[125];
  const Eigen::Vector3d mirror(-d.i.x(), -d.i.y(), d.i.z());
  EXPECT_NEAR((d.o - mirror).norm(), 0.0, 1e-12);
  // A specular material peaks there.
  const auto v = sliceValues(localBrdf(sim::merlMaterial("chrome")));
  EXPECT_EQ(std::max_element(v.begin(), v.end()) - v.begin(), 125);
  // Its plot angle measured from the surface on the light's side: 90 + 45 = 135.
  EXPECT_NEAR(90.0 + std::atan2(d.o.x(), d.o.z()) * 180 / std::numbers::pi, 135.0, 1e-9);
}

TEST(BrdfCompare, FittedBasisOfAKnownMaterialHasASmallError) {
  // A Beckmann basis against itself through the two code paths (basis and mixture).
  const svbrdf::Basis b = svbrdf::makeBeckmannBasis({0.3, 0.2, 0.1}, 0.4, 0.2);
  EXPECT_EQ(relativeRmsError(localBrdf(b), localBrdf(b), comparisonDirections()), 0.0);
  const LocalBrdf half = localMixture({b, b}, {0.25, 0.25});
  EXPECT_NEAR(relativeRmsError(half, localBrdf(b, 0.5), comparisonDirections()), 0.0, 1e-12);
}

TEST(BrdfCompare, MatchingFindsThePermutationAndCountsAgreement) {
  const int N = 20;
  cv::Mat ids(N, N, CV_8UC1), w(N, N, CV_32FC3);
  // Three materials in vertical bands; bases are a permutation (basis 2 = material 0, ...),
  // with a few pixels wrong.
  const int perm[3] = {2, 0, 1};  // material -> basis
  int wrong = 0;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const int m = std::min(2, c * 3 / N);
      ids.at<uchar>(r, c) = static_cast<uchar>(m);
      cv::Vec3f v(0.1f, 0.1f, 0.1f);
      int k = perm[m];
      if (r == 0 && c < 10) {
        k = (k + 1) % 3;
        ++wrong;
      }
      v[k] = 0.9f;
      w.at<cv::Vec3f>(r, c) = v;
    }
  const Matching m = matchBasesToMaterials(w, ids, 3);
  EXPECT_EQ(m.basis_to_material, (std::vector<int>{1, 2, 0}));
  EXPECT_EQ(m.material_to_basis, (std::vector<int>{2, 0, 1}));
  EXPECT_NEAR(m.agreement, 1.0 - double(wrong) / (N * N), 1e-12);
  // More bases than materials: the extra basis stays unmatched.
  cv::Mat w4(N, N, CV_32FC4, cv::Scalar(0, 0, 0, 0));
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) w4.at<cv::Vec4f>(r, c)[perm[ids.at<uchar>(r, c)]] = 1.0f;
  const Matching m4 = matchBasesToMaterials(w4, ids, 3);
  EXPECT_EQ(m4.basis_to_material[3], -1);
  EXPECT_EQ(m4.agreement, 1.0);
  EXPECT_THROW(matchBasesToMaterials(w, cv::Mat(3, 3, CV_8UC1), 3), InputError);
}

TEST(BrdfCompare, NormalDeviationOfKnownTilts) {
  // Half the pixels tilted +a about y, half -a: the mean normal is z and the deviation is a.
  const double a = 5.0 * std::numbers::pi / 180;
  cv::Mat n(10, 10, CV_32FC3);
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 10; ++c) {
      const double s = (c % 2 ? 1 : -1) * std::sin(a);
      n.at<cv::Vec3f>(r, c) = cv::Vec3f(float(s), 0.0f, float(std::cos(a)));
    }
  EXPECT_NEAR(normalDeviationDeg(n), 5.0, 1e-4);
  // A constant tilt has no deviation (it is measured from the mean normal).
  cv::Mat t(10, 10, CV_32FC3, cv::Scalar(std::sin(a), 0, std::cos(a)));
  EXPECT_NEAR(normalDeviationDeg(t), 0.0, 1e-3);
  EXPECT_THROW(normalDeviationDeg(cv::Mat(4, 4, CV_32FC3, cv::Scalar(0, 0, 0))), InputError);
}

TEST(BrdfCompare, LinearFitAndR2) {
  const LinearFit exact = linearFit({1, 2, 3, 4}, {3, 5, 7, 9});
  EXPECT_NEAR(exact.slope, 2.0, 1e-12);
  EXPECT_NEAR(exact.intercept, 1.0, 1e-12);
  EXPECT_NEAR(exact.r2, 1.0, 1e-12);
  // By hand: x = 0,1,2,3; y = 0,1,3,2 -> slope 0.8, intercept 0.3, SSres = 0.8*... computed here.
  const LinearFit f = linearFit({0, 1, 2, 3}, {0, 1, 3, 2});
  EXPECT_NEAR(f.slope, 0.8, 1e-12);
  EXPECT_NEAR(f.intercept, 0.3, 1e-12);
  double ssr = 0, sst = 0;
  const double ys[4] = {0, 1, 3, 2};
  for (int i = 0; i < 4; ++i) {
    ssr += std::pow(ys[i] - (0.8 * i + 0.3), 2);
    sst += std::pow(ys[i] - 1.5, 2);
  }
  EXPECT_NEAR(f.r2, 1 - ssr / sst, 1e-12);
  EXPECT_THROW(linearFit({1, 1}, {2, 3}), InputError);
}
