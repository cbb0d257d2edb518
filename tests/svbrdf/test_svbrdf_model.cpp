// The reflectance model and the NNLS solver.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "core/rig/dome_layout.hpp"
#include "core/rig/rig.hpp"
#include "core/svbrdf/kernel.hpp"
#include "core/svbrdf/model.hpp"
#include "core/svbrdf/nnls.hpp"
#include "core/util/error.hpp"
#include "svbrdf_test_util.hpp"

using namespace md::svbrdf;

namespace {

// Brute force: every subset as the passive set, unconstrained LS on it, keep the best feasible.
Eigen::VectorXd bruteForceNnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const int n = static_cast<int>(A.cols());
  double best = 1e300;
  Eigen::VectorXd bx = Eigen::VectorXd::Zero(n);
  for (int mask = 0; mask < (1 << n); ++mask) {
    std::vector<int> idx;
    for (int i = 0; i < n; ++i)
      if (mask & (1 << i)) idx.push_back(i);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    if (!idx.empty()) {
      Eigen::MatrixXd As(A.rows(), idx.size());
      for (size_t j = 0; j < idx.size(); ++j) As.col(j) = A.col(idx[j]);
      const Eigen::VectorXd xs = As.colPivHouseholderQr().solve(b);
      bool feasible = true;
      for (size_t j = 0; j < idx.size(); ++j) {
        if (xs(j) < -1e-12) feasible = false;
        x(idx[j]) = xs(j);
      }
      if (!feasible) continue;
    }
    const double r = (A * x - b).squaredNorm();
    if (r < best) {
      best = r;
      bx = x;
    }
  }
  return bx;
}

}  // namespace

TEST(SvbrdfNnls, MatchesBruteForceOnRandomProblems) {
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0, 1);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + trial % 7, m = 12 + trial % 5;
    Eigen::MatrixXd A(m, n);
    Eigen::VectorXd b(m);
    for (int i = 0; i < m; ++i) {
      b(i) = N(rng);
      for (int j = 0; j < n; ++j) A(i, j) = N(rng);
    }
    const Eigen::VectorXd ref = bruteForceNnls(A, b);
    const NnlsResult r = nnls(A, b);
    ASSERT_TRUE(r.converged);
    EXPECT_NEAR((A * r.x - b).squaredNorm(), (A * ref - b).squaredNorm(), 1e-9) << "trial " << trial;
    EXPECT_LT((r.x - ref).norm(), 1e-6) << "trial " << trial;
    EXPECT_GE(r.x.minCoeff(), 0.0);
    // The small fixed-size solver agrees.
    const Eigen::MatrixXd G = A.transpose() * A;
    const Eigen::VectorXd c = A.transpose() * b;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Gr = G;
    std::vector<double> xs(n);
    nnlsSmall(n, Gr.data(), c.data(), xs.data());
    for (int j = 0; j < n; ++j) EXPECT_NEAR(xs[j], ref(j), 1e-6);
  }
}

TEST(SvbrdfNnls, RecoversExactNonNegativeSolution) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(40, 8);
  Eigen::VectorXd x0(8);
  x0 << 0.5, 0, 1.2, 0, 0, 3.0, 0.1, 0;
  const NnlsResult r = nnls(A, A * x0);
  EXPECT_LT((r.x - x0).norm(), 1e-8);
}

// Columns of very different scale (a diffuse term beside a mirror lobe's NDF nodes in the basis
// update): the solution must be exact in every column, the small ones included. A ridge scaled by
// the largest diagonal would bias the small column by tens of percent.
TEST(SvbrdfNnls, ExactWhenColumnScalesDifferByManyOrders) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0.1, 1.0);
  const int m = 200;
  Eigen::MatrixXd A(m, 3);
  for (int i = 0; i < m; ++i) {
    A(i, 0) = U(rng);          // diffuse-like
    A(i, 1) = 1e6 * U(rng);    // a sharp lobe's node, in the same units
    A(i, 2) = 1e3 * U(rng);
  }
  Eigen::VectorXd x0(3);
  x0 << 0.8, 2e-6, 3e-4;
  const Eigen::VectorXd b = A * x0;
  const NnlsResult r = nnls(A, b);
  ASSERT_TRUE(r.converged);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(r.x(j) / x0(j), 1.0, 1e-6) << "column " << j;
  // and the fixed-size per-pixel solver
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> G = A.transpose() * A;
  const Eigen::VectorXd c = A.transpose() * b;
  double xs[3];
  nnlsSmall(3, G.data(), c.data(), xs);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(xs[j] / x0(j), 1.0, 1e-6) << "column " << j;
}

TEST(SvbrdfNnls, RejectsMismatchedSizes) {
  EXPECT_THROW(nnlsGram(Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Ones(2)), md::InputError);
}

TEST(SvbrdfModel, TableInterpolatesBetweenBinCentres) {
  Basis b;
  for (int k = 0; k < kNdfBins; ++k) b.ndf[k] = 100.0 - k;
  const double deg = M_PI / 180;
  EXPECT_DOUBLE_EQ(ndfAt(b, 0.5 * deg), 100.0);
  EXPECT_NEAR(ndfAt(b, 1.0 * deg), 99.5, 1e-9);
  EXPECT_NEAR(ndfAt(b, 10.25 * deg), 100 - 9.75, 1e-9);
  EXPECT_DOUBLE_EQ(ndfAt(b, 0.1 * deg), 100.0);  // constant below the first centre
  EXPECT_NEAR(ndfAt(b, 90 * deg), 0.0, 1e-9);     // to zero at the horizon
}

TEST(SvbrdfModel, NormalisedNdfHasUnitProjectedIntegral) {
  for (double alpha : {0.05, 0.2, 0.5}) {
    Basis b = makeBeckmannBasis({0, 0, 0}, 0.7, alpha);
    EXPECT_NEAR(ndfProjectedIntegral(b.ndf), 1.0, 1e-9);
    // the analytic Beckmann is normalised too: the tabulation is close to it
    std::array<double, kNdfBins> raw{};
    for (int k = 0; k < kNdfBins; ++k) raw[k] = beckmannNdf(ndfBinCentre_rad(k), alpha);
    EXPECT_NEAR(ndfProjectedIntegral(raw), 1.0, alpha < 0.1 ? 0.05 : 0.01) << alpha;
    // normaliseNdf keeps specular * D
    Basis c = b;
    for (double& v : c.ndf) v *= 3.0;
    c.specular = 0.7 / 3.0;
    normaliseNdf(c);
    EXPECT_NEAR(c.specular, 0.7, 1e-9);
    EXPECT_NEAR(c.ndf[3], b.ndf[3], 1e-9 * b.ndf[3]);
  }
}

TEST(SvbrdfModel, ApsShadowingOfBeckmannEqualsSmith) {
  // For a normalised NDF, G1(k) = cos(theta_k) / integral <k.h> D dw equals the Smith masking
  // 1 / (1 + Lambda) (Heitz 2014): so the table built from a Beckmann NDF must match the analytic
  // Smith-Beckmann G1 - a check of the integral, independent of our code's derivation.
  for (double alpha : {0.15, 0.3, 0.6}) {
    const Basis b = makeBeckmannBasis({0, 0, 0}, 1.0, alpha);
    ASSERT_TRUE(b.shadowing_from_ndf);
    for (int k = 0; k < kNdfBins; k += 5) {
      const double th = ndfBinCentre_rad(k);
      EXPECT_NEAR(b.shadowing_table[k], beckmannSmithG1(th, alpha), 0.01) << "alpha " << alpha << " bin " << k;
    }
    EXPECT_NEAR(b.shadowing_table[0], 1.0, 1e-3);
    for (int k = 1; k < kNdfBins; ++k) EXPECT_LE(b.shadowing_table[k], b.shadowing_table[k - 1] + 1e-9);
  }
}

TEST(SvbrdfModel, ApsAndVGrooveAgreeNearNormalIncidenceAndDifferAtGrazing) {
  const Basis rough = makeBeckmannBasis({0, 0, 0}, 1.0, 0.5);
  const Eigen::Vector3d n(0, 0, 1), o(0, 0, 1);
  auto dir = [](double deg) { return Eigen::Vector3d(std::sin(deg * M_PI / 180), 0, std::cos(deg * M_PI / 180)); };
  // Both are 1 at normal incidence.
  EXPECT_NEAR(shadowingG(rough, n, o, dir(0.1)), 1.0, 2e-3);
  EXPECT_NEAR(vgrooveG(n, o, dir(0.1)), 1.0, 1e-9);
  // Both fall toward grazing light, differently: with the view along the normal the V-groove term
  // (which ignores the NDF) is 2 cos(theta_i) = 0.35 at 80 deg; APS for alpha = 0.5 gives about 0.72.
  const double gAps = shadowingG(rough, n, o, dir(80));
  const double gV = vgrooveG(n, o, dir(80));
  EXPECT_NEAR(gAps, beckmannSmithG1(80 * M_PI / 180, 0.5), 0.02);
  EXPECT_NEAR(gV, 2 * std::cos(80 * M_PI / 180), 1e-9);
  EXPECT_GT(std::abs(gAps - gV), 0.05);
  // A smooth NDF shadows much less than a rough one.
  const Basis smooth = makeBeckmannBasis({0, 0, 0}, 1.0, 0.1);
  EXPECT_GT(shadowingG(smooth, n, o, dir(80)), gAps);
}

TEST(SvbrdfModel, EvalIsReciprocalAndEnergyBounded) {
  const Basis b = makeBeckmannBasis({0.3, 0.2, 0.1}, 1.0, 0.3, {1, 0.8, 0.6});
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.05, 1).normalized();
  const Eigen::Vector3d o = Eigen::Vector3d(0.3, 0.2, 1).normalized(), i = Eigen::Vector3d(-0.6, 0.1, 0.7).normalized();
  EXPECT_LT((evalBasis(b, n, o, i) - evalBasis(b, n, i, o)).norm(), 1e-9);
  EXPECT_EQ(evalBasis(b, n, o, Eigen::Vector3d(0, 0, -1)).norm(), 0.0);
  // Directional albedo of the specular part (rho_s = 1, F = 1) at normal view is <= 1.
  Basis s = makeBeckmannBasis({0, 0, 0}, 1.0, 0.3);
  const Eigen::Vector3d nz(0, 0, 1);
  double albedo = 0;
  const int nt = 200, np = 64;
  for (int a = 0; a < nt; ++a)
    for (int p = 0; p < np; ++p) {
      const double th = (a + 0.5) * (M_PI / 2) / nt, ph = (p + 0.5) * 2 * M_PI / np;
      const Eigen::Vector3d i2(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      albedo += evalBasis(s, nz, nz, i2)[0] * std::cos(th) * std::sin(th) * (M_PI / 2 / nt) * (2 * M_PI / np);
    }
  EXPECT_LT(albedo, 1.0);
  EXPECT_GT(albedo, 0.7);
  // Diffuse part: albedo rho_d exactly.
  Basis d;
  d.diffuse_rgb = {0.5, 0.5, 0.5};
  double ad = 0;
  for (int a = 0; a < nt; ++a) {
    const double th = (a + 0.5) * (M_PI / 2) / nt;
    const Eigen::Vector3d i2(std::sin(th), 0, std::cos(th));
    ad += evalBasis(d, nz, nz, i2)[0] * std::cos(th) * std::sin(th) * (M_PI / 2 / nt) * 2 * M_PI;
  }
  EXPECT_NEAR(ad, 0.5, 1e-3);
}

TEST(SvbrdfModel, JsonRoundTripAndValidation) {
  std::vector<Basis> bases{makeBeckmannBasis({0.1, 0.2, 0.3}, 0.4, 0.2, {1, 0.5, 0.25}),
                           makeBeckmannBasis({0.5, 0.5, 0.5}, 0.0, 0.3, {1, 1, 1}, false)};
  bases[0].ambient_rgb = {0.2, 0.3, 0.4};
  const md::Json j = basesToJson(bases);
  const auto back = basesFromJson(md::JsonRef(j, "bases.json"));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].shadowing_from_ndf, true);
  EXPECT_EQ(back[1].shadowing_from_ndf, false);
  EXPECT_NEAR(back[0].ndf[7], bases[0].ndf[7], 1e-12);
  EXPECT_NEAR(back[0].fresnel_rgb[2], 0.25, 1e-12);
  EXPECT_NEAR(back[0].ambient_rgb[1], 0.3, 1e-12);
  EXPECT_EQ(back[1].ambient_rgb, Eigen::Vector3d::Zero());
  md::Json old = j;  // files written before the stray-light model: no ambient_rgb, read as 0
  old["bases"][0].erase("ambient_rgb");
  EXPECT_EQ(basesFromJson(md::JsonRef(old, "bases.json"))[0].ambient_rgb, Eigen::Vector3d::Zero());
  md::Json bad = j;
  bad["bases"][0]["ambient_rgb"] = {0.1, -0.2, 0.1};
  EXPECT_THROW(basesFromJson(md::JsonRef(bad, "bases.json")), md::InputError);
  bad = j;
  bad["bases"][0]["ndf"].erase(0);
  try {
    basesFromJson(md::JsonRef(bad, "bases.json"));
    FAIL() << "expected an error";
  } catch (const md::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/bases/0/ndf"), std::string::npos) << e.what();
  }
  bad = j;
  bad["bases"][1]["specular"] = -1;
  EXPECT_THROW(basesFromJson(md::JsonRef(bad, "bases.json")), md::InputError);
}

namespace {
// The default dome's point lights as the fit's kernel takes them.
md::svbrdf::detail::LightTable domeLightTable() {
  md::svbrdf::detail::LightTable lt;
  for (const auto& l : md::defaultDomeLayout()) {
    lt.pos_or_dir.push_back(l.position_mm);
    lt.intensity.push_back(l.intensity_rgb.cast<float>());
  }
  lt.prepare();
  return lt;
}

// The fit's tabulated kernel against the reference evalMixture for one pixel at (0.2, -0.1) mm with
// normal n, over the whole dome: the largest deviation of a light's radiance relative to the largest
// radiance.
double kernelDeviation(const std::vector<Basis>& bases, const Eigen::Vector3f& n, const std::vector<double>& w) {
  using namespace md::svbrdf::detail;
  const LutSet luts(bases);
  const LightTable lt = domeLightTable();
  PixelGeometry g;
  computeGeometry(lt, Eigen::Vector3d(0.2, -0.1, 0.0), g);
  const Eigen::Vector3f o(0, 0, 1);
  Shading s;
  shadeBases(luts, g, n, o, s);
  std::vector<float> wf(w.begin(), w.end());
  ArrayXf pred[3];
  mixturePrediction(luts, g, s, w.data(), pred);
  double worst = 0, peak = 0;
  for (int l = 0; l < g.L; ++l) {
    const Eigen::Vector3d i(g.ix[l], g.iy[l], g.iz[l]);
    const double ni = n.cast<double>().dot(i);
    const Eigen::Vector3d ref =
        ni > 0 ? Eigen::Vector3d(evalMixture(bases, wf.data(), n.cast<double>(), o.cast<double>(), i) * ni) : Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c) {
      const double r = ref[c] * g.EPhi[c][l];
      peak = std::max(peak, std::abs(r));
      worst = std::max(worst, std::abs(pred[c][l] - r));
    }
  }
  return peak > 0 ? worst / peak : 1.0;
}
}  // namespace

// A basis with one NDF per colour channel (Basis::ndf_per_channel): channel c of it is channel c of
// the paper-model basis with that channel's lobe; normalising moves each table's scale into
// specular * fresnel_rgb without changing the BRDF; bases.json keeps the three tables.
TEST(SvbrdfModel, PerChannelNdfEvaluatesEachChannelsOwnLobe) {
  using md::svbrdf::testing::perChannelBeckmann;
  const Eigen::Vector3d diffuse(0.3, 0.2, 0.1), alpha(0.1, 0.25, 0.5), fresnel(1.0, 0.8, 0.6);
  const Basis b = perChannelBeckmann(diffuse, 0.4, alpha, fresnel);
  ASSERT_TRUE(b.ndf_per_channel);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(ndfProjectedIntegral(b.ndf_rgb[c]), 1.0, 1e-9) << c;
  EXPECT_NEAR(ndfProjectedIntegral(b.ndf), 1.0, 1e-9);  // the mean kept for display
  EXPECT_NEAR(b.specular, 0.4, 1e-9);
  EXPECT_NEAR(b.fresnel_rgb[2], 0.6, 1e-9);
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.05, 1).normalized(), o(0, 0, 1);
  int compared = 0;
  for (double th : {0.05, 0.2, 0.4, 0.7, 1.1})
    for (double ph : {0.3, 2.0, 4.0}) {
      const Eigen::Vector3d i(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      const Eigen::Vector3d f = evalBasis(b, n, o, i);
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector3d ref = evalBasis(makeBeckmannBasis(diffuse, 0.4, alpha[c], fresnel), n, o, i);
        EXPECT_NEAR(f[c], ref[c], 1e-9 * (1 + ref[c])) << "theta " << th << " phi " << ph << " channel " << c;
        ++compared;
      }
      // reciprocity holds per channel as well
      EXPECT_LT((f - evalBasis(b, n, i, o)).norm(), 1e-9 * (1 + f.norm()));
    }
  EXPECT_EQ(compared, 45);
  // the widest lobe (blue) reflects more at wide half-angles than the narrowest (red) would
  const Eigen::Vector3d wide(std::sin(0.9), 0, std::cos(0.9));
  const Eigen::Vector3d fw = evalBasis(b, Eigen::Vector3d(0, 0, 1), o, wide) - diffuse / M_PI;
  EXPECT_GT(fw[2] / fresnel[2], 10 * fw[0] / fresnel[0]);
  // normalising an unnormalised table leaves the BRDF unchanged
  Basis u = b;
  for (double& v : u.ndf_rgb[1]) v *= 3.0;
  u.specular = 0.4;
  u.fresnel_rgb = fresnel;
  const Eigen::Vector3d i(0.3, 0.1, 0.95);
  const Eigen::Vector3d before = evalBasis(u, n, o, i.normalized());
  normaliseNdf(u);
  EXPECT_LT((evalBasis(u, n, o, i.normalized()) - before).norm(), 1e-9 * before.norm());
  EXPECT_NEAR(u.fresnel_rgb.maxCoeff(), 1.0, 1e-12);
  // bases.json keeps the three tables and their shadowing
  const md::Json j = basesToJson({b});
  ASSERT_TRUE(j["bases"][0].contains("ndf_rgb"));
  const auto back = basesFromJson(md::JsonRef(j, "bases.json"));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_TRUE(back[0].ndf_per_channel);
  EXPECT_LT((evalBasis(back[0], n, o, i.normalized()) - evalBasis(b, n, o, i.normalized())).norm(), 1e-12);
  md::Json bad = j;
  bad["bases"][0]["ndf_rgb"].erase(2);
  EXPECT_THROW(basesFromJson(md::JsonRef(bad, "bases.json")), md::InputError);
}

// The fit's tabulated kernel (lobes: one per paper-model basis, three per per-channel basis) predicts
// what the reference evalBasis does, for a mixture of both kinds.
TEST(SvbrdfKernel, MixturePredictionMatchesEvalBasisWithPerChannelLobes) {
  using namespace md::svbrdf::detail;
  using md::svbrdf::testing::perChannelBeckmann;
  const std::vector<Basis> bases = {makeBeckmannBasis({0.5, 0.3, 0.2}, 0.4, 0.15, {1, 0.9, 0.7}),
                                    perChannelBeckmann({0.1, 0.2, 0.3}, 0.6, {0.08, 0.2, 0.45}, {0.7, 1.0, 0.5})};
  ASSERT_EQ(LutSet(bases).nLobes, 4);
  // the tables' resampling and float arithmetic
  EXPECT_LT(kernelDeviation(bases, Eigen::Vector3f(0.15f, -0.1f, 1.0f).normalized(), {0.4, 0.6}), 2e-3);
}

// The normal step's analytic Jacobian (kernel.hpp shadeBasesD) against central differences of the
// plain shading, for APS and V-groove bases, over the whole dome.
TEST(SvbrdfKernel, AnalyticNormalDerivativesMatchFiniteDifferences) {
  using namespace md::svbrdf::detail;
  std::vector<Basis> bases = {makeBeckmannBasis({0.5, 0.3, 0.2}, 0.4, 0.15), makeBeckmannBasis({0.1, 0.1, 0.4}, 0.6, 0.35),
                              makeBeckmannBasis({0.6, 0.6, 0.6}, 0.2, 0.5, Eigen::Vector3d::Ones(), /*derive_g=*/false)};
  bases[1].fresnel_slope = 1.5;  // Fresnel's theta_d factor does not depend on the normal
  const LutSet luts(bases);
  ASSERT_TRUE(luts.anyVgroove);
  ASSERT_TRUE(luts.anySlope);
  const LightTable lt = domeLightTable();
  PixelGeometry g;
  computeGeometry(lt, Eigen::Vector3d(0.2, -0.1, 0.0), g);
  const Eigen::Vector3f o(0, 0, 1);
  int checked = 0;
  for (const Eigen::Vector3f& n0 : {Eigen::Vector3f(0.15f, -0.1f, 1.0f), Eigen::Vector3f(-0.4f, 0.3f, 1.0f)}) {
    const Eigen::Vector3f n = n0.normalized();
    const Eigen::Vector3f t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    ShadingD d;
    shadeBasesD(luts, g, n, o, t1, t2, d);
    const float h = 2e-4f;
    Shading sp, sm, spb, smb;
    shadeBases(luts, g, (n + h * t1).normalized(), o, sp);
    shadeBases(luts, g, (n - h * t1).normalized(), o, sm);
    shadeBases(luts, g, (n + h * t2).normalized(), o, spb);
    shadeBases(luts, g, (n - h * t2).normalized(), o, smb);
    Shading s0;
    shadeBases(luts, g, n, o, s0);
    for (int k = 0; k < luts.K; ++k)
      for (int l = 0; l < g.L; ++l) {
        const size_t j = size_t(k) * g.L + l;
        EXPECT_FLOAT_EQ(d.spec[j], s0.spec[j]);
        // skip lights where a kink (a table cell edge, the V-groove's min, n.i = 0) lies between the
        // two difference points: there the one-sided slopes differ
        const float fa = (sp.spec[j] - sm.spec[j]) / (2 * h), fb = (spb.spec[j] - smb.spec[j]) / (2 * h);
        const float oneA = (sp.spec[j] - s0.spec[j]) / h, twoA = (s0.spec[j] - sm.spec[j]) / h;
        const float oneB = (spb.spec[j] - s0.spec[j]) / h, twoB = (s0.spec[j] - smb.spec[j]) / h;
        const float scale = std::max(1e-3f, std::abs(fa)) + std::max(1e-3f, std::abs(fb));
        if (std::abs(oneA - twoA) > 0.05f * scale || std::abs(oneB - twoB) > 0.05f * scale || d.ni[l] < 0.02f)
          continue;
        EXPECT_NEAR(d.dspec_a[j], fa, 0.03f * scale + 1e-4f) << "basis " << k << " light " << l;
        EXPECT_NEAR(d.dspec_b[j], fb, 0.03f * scale + 1e-4f) << "basis " << k << " light " << l;
        ++checked;
      }
    for (int l = 0; l < g.L; ++l)
      if (d.ni[l] > 0.02f) {
        EXPECT_NEAR(d.dni_a[l], (sp.ni[l] - sm.ni[l]) / (2 * h), 1e-3f);
        EXPECT_NEAR(d.dni_b[l], (spb.ni[l] - smb.ni[l]) / (2 * h), 1e-3f);
      }
  }
  EXPECT_GT(checked, 3 * 374);  // most lights of both normals were compared
}

// The light geometry (computeGeometry) against the formulas evaluated here in double: unit light
// direction, half vector, o.h, (r0 / r)^2 falloff x intensity, stray copied; near and directional.
// A table whose structure-of-arrays copies are stale is refused.
TEST(SvbrdfKernel, LightGeometryMatchesTheFormulas) {
  using namespace md::svbrdf::detail;
  const auto leds = md::defaultDomeLayout();
  for (bool directional : {false, true}) {
    LightTable lt;
    lt.directional = directional;
    lt.view = Eigen::Vector3d(0.05, -0.02, 1.0).normalized();
    for (const auto& l : leds) {
      lt.pos_or_dir.push_back(directional ? Eigen::Vector3d(l.position_mm.normalized()) : l.position_mm);
      lt.intensity.push_back(l.intensity_rgb.cast<float>());
      lt.stray.push_back(Eigen::Vector3f(0.1f, 0.2f, 0.3f) * float(l.position_mm.z()));
    }
    PixelGeometry g;
    const Eigen::Vector3d p(0.6, -0.4, 0.002);
    EXPECT_THROW(computeGeometry(lt, p, g), std::logic_error);
    lt.prepare();
    computeGeometry(lt, p, g);
    ASSERT_EQ(g.L, static_cast<int>(leds.size()));
    for (int l = 0; l < g.L; ++l) {
      const Eigen::Vector3d d = directional ? lt.pos_or_dir[l] : Eigen::Vector3d(lt.pos_or_dir[l] - p);
      const Eigen::Vector3d i = d.normalized();
      const Eigen::Vector3d h = (i + lt.view).normalized();
      const double E = directional ? 1.0 : lt.ref2 / d.squaredNorm();
      EXPECT_NEAR(g.ix[l], i.x(), 1e-6);
      EXPECT_NEAR(g.iz[l], i.z(), 1e-6);
      EXPECT_NEAR(g.hx[l], h.x(), 1e-6);
      EXPECT_NEAR(g.hy[l], h.y(), 1e-6);
      EXPECT_NEAR(g.oh[l], lt.view.dot(h), 1e-6);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(g.EPhi[c][l], E * lt.intensity[l][c], 2e-6 * E * lt.intensity[l][c]);
        EXPECT_EQ(g.S[c][l], lt.stray[l][c]);
      }
    }
  }
}

// The directional albedo at o = n (the fit's stray-light response of a basis) is the hemisphere
// integral of the BRDF times the cosine, here by brute force over (theta, phi), for a rough and a
// glossy lobe, with and without a diffuse part.
TEST(SvbrdfModel, DirectionalAlbedoIsTheHemisphereIntegral) {
  for (const double alpha : {0.35, 0.08}) {
    const Basis b = makeBeckmannBasis({0.2, 0.3, 0.1}, 0.6, alpha, {1.0, 0.7, 0.4}, true);
    const Eigen::Vector3d n(0, 0, 1);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const int NT = 4000, NP = 8;
    for (int a = 0; a < NT; ++a) {
      const double th = (a + 0.5) * (0.5 * M_PI / NT);
      for (int p = 0; p < NP; ++p) {  // isotropic: a few azimuths suffice
        const double ph = 2 * M_PI * (p + 0.5) / NP;
        const Eigen::Vector3d i(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
        sum += evalBasis(b, n, n, i) * std::cos(th) * std::sin(th) * (0.5 * M_PI / NT) * (2 * M_PI / NP);
      }
    }
    const Eigen::Vector3d a = directionalAlbedo(b);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], sum[c], 0.01 * sum[c]) << "alpha " << alpha << " channel " << c;
    EXPECT_GT(a[0], b.diffuse_rgb[0] + 0.3);  // the lobe's part is large (specular 0.6)
    Basis diffuseOnly = b;
    diffuseOnly.specular = 0;
    EXPECT_EQ(directionalAlbedo(diffuseOnly), diffuseOnly.diffuse_rgb);
  }
}


// Fresnel's theta_d factor (Basis::fresnel_slope): the lobe scales by 1 + s (1 - o.h) and the diffuse
// term not at all; the fit's kernel predicts the same; the directional albedo integrates it; bases.json
// keeps it, names the Fresnel form and refuses a slope out of range.
TEST(SvbrdfModel, FresnelSlopeScalesTheLobeByThetaD) {
  Basis flat = makeBeckmannBasis({0.3, 0.2, 0.1}, 0.7, 0.12, {1.0, 0.8, 0.6});
  Basis sloped = flat;
  sloped.fresnel_slope = 2.5;
  const Eigen::Vector3d o(0, 0, 1);
  int compared = 0;
  for (const Eigen::Vector3d& n0 : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.2, -0.1, 1.0)})
    for (double t = 5; t < 85; t += 10)
      for (double p = 0; p < 360; p += 45) {
        const Eigen::Vector3d n = n0.normalized();
        const double tr = t * M_PI / 180, pr = p * M_PI / 180;
        const Eigen::Vector3d i(std::sin(tr) * std::cos(pr), std::sin(tr) * std::sin(pr), std::cos(tr));
        if (n.dot(i) <= 0) continue;
        const double cd = o.dot((o + i).normalized());
        const Eigen::Vector3d diffuse = flat.diffuse_rgb / M_PI;
        const Eigen::Vector3d lobe0 = evalBasis(flat, n, o, i) - diffuse, lobe1 = evalBasis(sloped, n, o, i) - diffuse;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(lobe1[c], lobe0[c] * (1 + 2.5 * (1 - cd)), 1e-12 * (1 + lobe0[c]));
        ++compared;
      }
  EXPECT_GT(compared, 100);

  // the kernel against the reference, for a sloped and an unsloped basis together
  EXPECT_LT(kernelDeviation({sloped, makeBeckmannBasis({0.1, 0.2, 0.3}, 0.5, 0.3)},
                            Eigen::Vector3f(0.15f, -0.1f, 1.0f).normalized(), {0.7, 0.3}),
            2e-3);

  // directional albedo at o = n: theta_d = theta_i / 2, so a positive slope raises it
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const int NT = 4000;
  for (int a = 0; a < NT; ++a) {
    const double th = (a + 0.5) * (0.5 * M_PI / NT);
    const Eigen::Vector3d i(std::sin(th), 0, std::cos(th));
    sum += evalBasis(sloped, o, o, i) * std::cos(th) * std::sin(th) * (0.5 * M_PI / NT) * 2 * M_PI;
  }
  const Eigen::Vector3d a1 = directionalAlbedo(sloped), a0 = directionalAlbedo(flat);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(a1[c], sum[c], 0.01 * sum[c]) << "channel " << c;
    EXPECT_GT(a1[c], a0[c]);
  }

  md::Json j = basesToJson({sloped, flat});
  EXPECT_EQ(j["fresnel"].get<std::string>(), "rgb-linear-in-cos-theta-d");
  EXPECT_EQ(basesToJson({flat})["fresnel"].get<std::string>(), "constant-rgb");
  const auto back = basesFromJson(md::JsonRef(j, "bases.json"));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].fresnel_slope, 2.5);
  EXPECT_EQ(back[1].fresnel_slope, 0.0);
  md::Json old = j;
  old["bases"][0].erase("fresnel_slope");  // bases.json of earlier versions: constant Fresnel
  EXPECT_EQ(basesFromJson(md::JsonRef(old, "bases.json"))[0].fresnel_slope, 0.0);
  md::Json bad = j;
  bad["bases"][0]["fresnel_slope"] = 25.0;
  try {
    basesFromJson(md::JsonRef(bad, "bases.json"));
    ADD_FAILURE() << "a slope of 25 was accepted";
  } catch (const md::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fresnel_slope"), std::string::npos) << e.what();
  }
}
