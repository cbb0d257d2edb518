// The fit: recovery of known bases/weights/normals from renders of the model itself, the NDF
// constraints, bad input, interruption and resume on a session.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <algorithm>

#include "core/session/session.hpp"
#include "core/svbrdf/fit.hpp"
#include "core/util/error.hpp"
#include "svbrdf_test_util.hpp"

using namespace md;
using namespace md::svbrdf;
using namespace md::svbrdf::testing;
namespace fs = std::filesystem;

namespace {

constexpr int kSize = 40;

struct Truth {
  Rig rig = smallRig(kSize);
  std::vector<Basis> bases = twoBases();
  cv::Mat w = twoWeights(kSize);
  cv::Mat n = bumpyNormals(kSize);
};

FitOptions quickOptions() {
  FitOptions o;
  o.K = 2;
  o.max_iterations = 4;
  o.tile_px = 16;
  o.threads = 2;
  o.basis_sample_pixels = 800;
  o.cv_sample_pixels = 300;
  return o;
}

// Matches fitted bases to true ones by diffuse colour.
std::vector<int> matchBases(const std::vector<Basis>& fit, const std::vector<Basis>& truth) {
  std::vector<int> m(truth.size(), -1);
  for (size_t t = 0; t < truth.size(); ++t) {
    double best = 1e300;
    for (size_t f = 0; f < fit.size(); ++f) {
      const double d = (fit[f].diffuse_rgb - truth[t].diffuse_rgb).norm();
      if (d < best) best = d, m[t] = static_cast<int>(f);
    }
  }
  return m;
}

fs::path tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("md_svbrdf_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

CapturePlan pointPlan(size_t n) {
  CapturePlan plan;
  for (size_t l = 0; l < n; ++l) {
    LightCondition c;
    c.id = pointConditionId(static_cast<int>(l));
    c.kind = ConditionKind::Point;
    c.led = static_cast<int>(l);
    plan.conditions.push_back(c);
  }
  return plan;
}

// The dome's stray irradiance per light as the fit models it (FitOptions::stray_zenith, _grazing).
std::vector<Eigen::Vector3d> domeStray(const Rig& rig, const FitOptions& o) {
  std::vector<Eigen::Vector3d> stray;
  for (int l = 0; l < int(rig.lights.size()); ++l)
    stray.push_back(strayIrradiance(rig, l, {kSize, kSize}, o.stray_zenith, o.stray_grazing));
  return stray;
}

// A session with HDR images rendered from the truth (exact model; optional stray irradiance per
// light, answered by the bases' ambient_rgb).
Session makeSession(const fs::path& dir, const Truth& t, std::vector<Eigen::Vector3d> stray = {}) {
  Session s = Session::create(dir, t.rig, pointPlan(t.rig.lights.size()), {{"name", "svbrdf test"}});
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n, 0.0, 1, false, std::move(stray));
  for (int l = 0; l < src->lightCount(); ++l) {
    HdrInfo info;
    info.condition = src->condition(l);
    info.exposures_us = {1000};
    s.writeHdr(info, src->read(l, cv::Rect(0, 0, kSize, kSize)), false);
  }
  return s;
}

}  // namespace

TEST(SvbrdfFit, RecoversKnownBasesAndWeightsFromNoiselessRenders) {
  Truth t;
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  in.initial_normals = t.n;
  FitOptions opt = quickOptions();
  opt.refine_normals = false;
  opt.max_iterations = 5;
  const FitResult r = fitSvbrdf(in, opt);
  ASSERT_EQ(r.svbrdf.K(), 2);
  const auto m = matchBases(r.svbrdf.bases, t.bases);
  ASSERT_NE(m[0], m[1]);
  // Weights: mean absolute error below 1e-2.
  double err = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      for (int k = 0; k < 2; ++k)
        err += std::abs(r.svbrdf.weights.ptr<float>(y, x)[m[k]] - t.w.ptr<float>(y, x)[k]);
  err /= kSize * kSize * 2;
  EXPECT_LT(err, 1e-2);
  for (int k = 0; k < 2; ++k) {
    const Basis& f = r.svbrdf.bases[m[k]];
    const Basis& g = t.bases[k];
    EXPECT_LT((f.diffuse_rgb - g.diffuse_rgb).norm(), 0.02) << k;
    EXPECT_NEAR(f.specular, g.specular, 0.1 * g.specular) << k;
    EXPECT_LT((f.fresnel_rgb - g.fresnel_rgb).norm(), 0.03) << k;
    // NDF shape (specular * D) over the well-observed theta_h range (0..25 deg).
    const double peak = g.specular * g.ndf[0];
    for (int b = 0; b < 25; ++b)
      EXPECT_NEAR(f.specular * f.ndf[b], g.specular * g.ndf[b], 0.05 * peak) << "basis " << k << " bin " << b;
    // Constraints hold exactly.
    for (int b = 0; b < kNdfBins; ++b) EXPECT_GE(f.ndf[b], 0.0);
    for (int b = 1; b < kNdfBins; ++b) EXPECT_LE(f.ndf[b], f.ndf[b - 1] + 1e-12);
    EXPECT_NEAR(ndfProjectedIntegral(f.ndf), 1.0, 1e-6);
    EXPECT_TRUE(f.shadowing_from_ndf);
  }
  ASSERT_FALSE(r.report.iterations.empty());
  const auto& last = r.report.iterations.back();
  EXPECT_GT(last.train_rmse, 0.0);
  EXPECT_LT(r.report.iterations.front().train_rmse, 0.02);  // noiseless data: a near-exact fit
  EXPECT_EQ(r.report.heldout_conditions.size(), 37u);      // 10 % of 374
}

// A glossy basis (a lobe under one degree, alpha 0.008) beside a matte one: the basis update's
// columns differ by orders of magnitude. With the normals fixed, every step of an iteration
// (weights, bases) is a least-squares descent, so the training error must not rise from iteration
// to iteration. (A ridge scaled by the largest diagonal would break this on the simulated sessions;
// SvbrdfNnls.ExactWhenColumnScalesDifferByManyOrders checks it; at this test's size its bias stays small.)
TEST(SvbrdfFit, BasisUpdateLowersTheTrainingErrorWithAGlossyLobe) {
  Truth t;
  t.bases[0] = makeBeckmannBasis({0.05, 0.04, 0.03}, 1.0, 0.008, {1.0, 0.85, 0.6});
  t.bases[1] = makeBeckmannBasis({0.5, 0.45, 0.4}, 0.05, 0.4, {1.0, 1.0, 1.0});
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n, 0.005, 5);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  in.initial_normals = t.n;
  FitOptions opt = quickOptions();
  opt.refine_normals = false;
  opt.max_iterations = 4;
  const FitResult r = fitSvbrdf(in, opt);
  const auto& its = r.report.iterations;
  ASSERT_GE(its.size(), 2u);
  for (size_t i = 1; i < its.size(); ++i)
    EXPECT_LE(its[i].train_rmse, its[i - 1].train_rmse * (1 + 1e-3)) << "iteration " << its[i].iteration;
  EXPECT_LT(its.back().train_rmse, its.front().train_rmse);
}

// Bases whose lobes differ per colour channel (as the MERL fits' do): the paper's model (one NDF per
// basis) cannot fit them and its refined normals drift to absorb the misfit; with one NDF per
// channel (FitOptions::ndf_per_channel) the fit recovers each channel's lobe and keeps the normals.
TEST(SvbrdfFit, PerChannelNdfsFitLobesThatDifferPerChannel) {
  Truth t;
  t.bases[0] = perChannelBeckmann({0.3, 0.15, 0.08}, 0.5, {0.07, 0.2, 0.4}, {1.0, 0.9, 0.8});
  t.bases[1] = perChannelBeckmann({0.08, 0.2, 0.35}, 0.7, {0.35, 0.15, 0.1}, {0.8, 1.0, 0.9});
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  in.initial_normals = t.n;
  FitOptions opt = quickOptions();
  opt.max_iterations = 6;
  const FitResult mono = fitSvbrdf(in, opt);
  opt.ndf_per_channel = true;
  const FitResult rgb = fitSvbrdf(in, opt);
  ASSERT_EQ(rgb.svbrdf.K(), 2);
  const double eMono = mono.report.iterations.back().train_rmse, eRgb = rgb.report.iterations.back().train_rmse;
  // measured: 0.00034 against 0.065 (the per-channel fit still converging at iteration 6)
  EXPECT_LT(eRgb, 0.02 * eMono) << "train RMSE: per channel " << eRgb << ", one NDF " << eMono;
  const double nMono = normalError(mono.svbrdf.normals, t.n).mean_deg;
  const double nRgb = normalError(rgb.svbrdf.normals, t.n).mean_deg;
  EXPECT_LT(nRgb, 0.05) << "normal error: per channel " << nRgb << ", one NDF " << nMono;

  const auto m = matchBases(rgb.svbrdf.bases, t.bases);
  ASSERT_NE(m[0], m[1]);
  for (int k = 0; k < 2; ++k) {
    const Basis& f = rgb.svbrdf.bases[m[k]];
    const Basis& g = t.bases[k];
    ASSERT_TRUE(f.ndf_per_channel);
    for (int c = 0; c < 3; ++c) {
      // each channel's lobe (specular * F_c * D_c) over the well-observed theta_h range (the first
      // bins, theta_h < 4 degrees, are seen by few pixel-light pairs: a broad lobe's peak there trades
      // with the diffuse term, 9 % on the red lobe of alpha 0.35)
      const double peak = g.specular * g.fresnel_rgb[c] * g.ndf_rgb[c][0];
      for (int b = 4; b < 30; ++b)
        EXPECT_NEAR(f.specular * f.fresnel_rgb[c] * f.ndf_rgb[c][b], g.specular * g.fresnel_rgb[c] * g.ndf_rgb[c][b],
                    0.05 * peak)
            << "basis " << k << " channel " << c << " bin " << b;
      for (int b = 1; b < kNdfBins; ++b) EXPECT_LE(f.ndf_rgb[c][b], f.ndf_rgb[c][b - 1] + 1e-12);
      EXPECT_NEAR(ndfProjectedIntegral(f.ndf_rgb[c]), 1.0, 1e-6);
    }
  }
}

// The stray-light model's plumbing (FitOptions::stray_light): renders with the stray-light
// response of each basis (its directional albedo, as the fit ties it); started from the true
// state, the fit's first pass (weights re-solved with the model's stray term) reproduces the data
// exactly, and without the stray term it cannot.
TEST(SvbrdfFit, StrayLightModelPredictsStrayRenders) {
  Truth t;
  for (auto& b : t.bases) b.ambient_rgb = directionalAlbedo(b);
  EXPECT_GT(t.bases[0].ambient_rgb[0], t.bases[0].diffuse_rgb[0]);  // the lobe adds to the albedo
  FitOptions opt = quickOptions();
  opt.stray_light = true;
  opt.refine_normals = false;
  opt.max_iterations = 1;
  const std::vector<Eigen::Vector3d> stray = domeStray(t.rig, opt);
  EXPECT_NEAR(stray[0].norm() / t.rig.lights[0].intensity_rgb.norm(), 0.1, 0.05);  // near the zenith: ~10 %
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n, 0.0, 1, false, stray);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  in.resume_state = Svbrdf{t.bases, t.w, t.n};
  const FitResult r = fitSvbrdf(in, opt);
  ASSERT_FALSE(r.report.iterations.empty());
  EXPECT_LT(r.report.iterations.front().train_rmse, 2e-4);
  EXPECT_LT(r.report.iterations.front().heldout_rmse, 2e-4);
  opt.stray_light = false;
  opt.stray_light_auto = false;
  const FitResult r0 = fitSvbrdf(in, opt);
  EXPECT_GT(r0.report.iterations.front().train_rmse, 20 * r.report.iterations.front().train_rmse);
}

// `--stray-light auto` (FitOptions::stray_light_auto, the default): on renders with the dome's stray light the
// sub-sample's CV error is clearly lower with the model, and the fit uses it (the bases answer stray
// light with their directional albedo); on renders without stray light the model makes the CV
// error worse, and the fit leaves it out (no ambient response), with K given or chosen.
TEST(SvbrdfFit, StrayLightAutoModelsItOnlyWhereTheDataShowIt) {
  Truth t;
  FitOptions opt = quickOptions();
  ASSERT_TRUE(opt.stray_light_auto && !opt.stray_light);  // the default
  opt.max_iterations = 2;
  const std::vector<Eigen::Vector3d> stray = domeStray(t.rig, opt);
  std::vector<Basis> withAmbient = t.bases;
  for (auto& b : withAmbient) b.ambient_rgb = directionalAlbedo(b);
  auto strayRenders = makeSyntheticSource(t.rig, withAmbient, t.w, t.n, 0.01, 3, false, stray);
  auto plainRenders = makeSyntheticSource(t.rig, t.bases, t.w, t.n, 0.01, 3);
  FitInput in;
  in.rig = &t.rig;
  in.initial_normals = t.n;
  in.source = strayRenders.get();
  const FitResult a = fitSvbrdf(in, opt);
  ASSERT_TRUE(a.report.stray_choice.decided);
  EXPECT_TRUE(a.report.stray_choice.used);
  EXPECT_LT(a.report.stray_choice.cv_with, 0.9 * a.report.stray_choice.cv_without);
  for (const Basis& b : a.svbrdf.bases) EXPECT_NEAR((b.ambient_rgb - directionalAlbedo(b)).norm(), 0.0, 1e-9);
  in.source = plainRenders.get();
  const FitResult b = fitSvbrdf(in, opt);
  ASSERT_TRUE(b.report.stray_choice.decided);
  EXPECT_FALSE(b.report.stray_choice.used);
  EXPECT_GT(b.report.stray_choice.cv_with, b.report.stray_choice.cv_without);
  for (const Basis& basis : b.svbrdf.bases) EXPECT_EQ(basis.ambient_rgb.sum(), 0.0);
  opt.K = 0;  // the same decision after the automatic K
  opt.k_max = 3;
  const FitResult c = fitSvbrdf(in, opt);
  EXPECT_EQ(c.report.K, 2);
  EXPECT_TRUE(c.report.stray_choice.decided);
  EXPECT_FALSE(c.report.stray_choice.used);
  const Json j = c.report.toJson();
  ASSERT_TRUE(j.contains("stray_light_choice"));
  EXPECT_FALSE(j["stray_light_choice"]["used"].get<bool>());
  opt.stray_light_auto = false;  // off: no choice made, none recorded
  EXPECT_FALSE(fitSvbrdf(in, opt).report.toJson().contains("stray_light_choice"));
  opt.stray_light_auto = true;  // forced on: the same
  opt.stray_light = true;
  EXPECT_FALSE(fitSvbrdf(in, opt).report.stray_choice.decided);
}

// Unmodelled stray light tilts the refined normals: it lights a tilted pixel from all sides, which
// the fit explains by turning the normal toward the zenith. Started from the true normals without
// the prior, the fit with the stray model (the ambient albedo tied to the bases' directional
// albedo) stays near the truth and recovers the ambient albedos; without it the normals move.
TEST(SvbrdfFit, StrayLightModelKeepsTiltedNormals) {
  Truth t;
  for (auto& b : t.bases) b.ambient_rgb = directionalAlbedo(b);
  FitOptions opt = quickOptions();
  opt.normal_prior_deg = 0;
  const std::vector<Eigen::Vector3d> stray = domeStray(t.rig, opt);
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n, 0.0, 1, false, stray);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  in.initial_normals = t.n.clone();
  opt.stray_light = true;
  const FitResult with = fitSvbrdf(in, opt);
  opt.stray_light = false;
  opt.stray_light_auto = false;
  const FitResult without = fitSvbrdf(in, opt);
  const double eWith = normalError(with.svbrdf.normals, t.n).mean_deg;
  const double eWithout = normalError(without.svbrdf.normals, t.n).mean_deg;
  RecordProperty("normal_err_with_stray_model_deg", std::to_string(eWith));
  RecordProperty("normal_err_without_deg", std::to_string(eWithout));
  EXPECT_LT(eWith, 0.5);
  EXPECT_LT(eWith, 0.5 * eWithout) << "with " << eWith << " without " << eWithout;
  const std::vector<int> m = matchBases(with.svbrdf.bases, t.bases);
  for (size_t k = 0; k < t.bases.size(); ++k) {
    const Basis& f = with.svbrdf.bases[size_t(m[k])];
    EXPECT_NEAR((f.ambient_rgb - directionalAlbedo(f)).norm(), 0.0, 1e-9);  // tied, not fitted apart
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(f.ambient_rgb[c], t.bases[k].ambient_rgb[c], 0.05 * t.bases[k].ambient_rgb.maxCoeff() + 0.01);
  }
}

// Fresnel varying with theta_d (FitOptions::fresnel_theta_d): renders of a glossy basis whose
// Fresnel rises 2.5 x (1 - cos theta_d) beside a broad one with a constant Fresnel. From the true
// normals the fit recovers the glossy basis' slope and renders the data far better than the paper's
// constant Fresnel can.
TEST(SvbrdfFit, FresnelSlopeIsRecoveredFromRenders) {
  Truth t;
  t.bases[0] = makeBeckmannBasis({0.05, 0.04, 0.03}, 1.0, 0.1, {1.0, 0.85, 0.6});
  t.bases[0].fresnel_slope = 2.5;
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  in.initial_normals = t.n;
  FitOptions opt = quickOptions();
  opt.refine_normals = false;
  opt.max_iterations = 6;
  const FitResult constant = fitSvbrdf(in, opt);
  opt.fresnel_theta_d = true;
  const FitResult sloped = fitSvbrdf(in, opt);
  const auto m = matchBases(sloped.svbrdf.bases, t.bases);
  ASSERT_NE(m[0], m[1]);
  const double s0 = sloped.svbrdf.bases[size_t(m[0])].fresnel_slope, s1 = sloped.svbrdf.bases[size_t(m[1])].fresnel_slope;
  RecordProperty("glossy_slope", std::to_string(s0));
  RecordProperty("broad_slope", std::to_string(s1));
  EXPECT_NEAR(s0, 2.5, 0.4) << "the glossy basis' slope";
  EXPECT_NEAR(s1, 0.0, 0.6) << "the broad basis' slope";
  for (const Basis& b : constant.svbrdf.bases) EXPECT_EQ(b.fresnel_slope, 0.0);
  const double eC = constant.report.iterations.back().heldout_rmse, eS = sloped.report.iterations.back().heldout_rmse;
  RecordProperty("heldout_rmse_constant", std::to_string(eC));
  RecordProperty("heldout_rmse_sloped", std::to_string(eS));
  EXPECT_LT(eS, 0.3 * eC) << "held-out RMSE with the slope " << eS << ", constant Fresnel " << eC;
}

TEST(SvbrdfFit, RefinesPerturbedNormals) {
  Truth t;
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  in.initial_normals = perturbNormals(t.n, 3.0, 5);
  const NormalError before = normalError(in.initial_normals, t.n);
  EXPECT_GT(before.mean_deg, 2.0);
  // The refinement itself, without the prior toward the (here deliberately noisy) start.
  FitOptions opt = quickOptions();
  opt.normal_prior_deg = 0;
  const FitResult r = fitSvbrdf(in, opt);
  const NormalError after = normalError(r.svbrdf.normals, t.n);
  EXPECT_LT(after.mean_deg, 0.5) << "before " << before.mean_deg;
  EXPECT_LT(after.p95_deg, 1.5);
  // With the default prior (moving 1 degree costs the whole starting misfit) the normals still
  // improve but stay nearer their start: the prior trusts the measured normals.
  const FitResult rp = fitSvbrdf(in, quickOptions());
  const NormalError afterP = normalError(rp.svbrdf.normals, t.n);
  EXPECT_LT(afterP.mean_deg, before.mean_deg);
  EXPECT_GT(afterP.mean_deg, after.mean_deg);
  EXPECT_LT(normalError(rp.svbrdf.normals, in.initial_normals).mean_deg,
            normalError(r.svbrdf.normals, in.initial_normals).mean_deg);
}

namespace {
// The mirror image of each normal of `a` about the true normal: errors of the same size, opposite.
cv::Mat mirrorAbout(const cv::Mat& a, const cv::Mat& truth) {
  cv::Mat out(a.size(), CV_32FC3);
  for (int r = 0; r < a.rows; ++r)
    for (int c = 0; c < a.cols; ++c) {
      const cv::Vec3f u = a.at<cv::Vec3f>(r, c), n = truth.at<cv::Vec3f>(r, c);
      out.at<cv::Vec3f>(r, c) = cv::normalize(2.f * u.dot(n) * n - u);
    }
  return out;
}
// The truth, its rendering and a fit input reading it.
struct Synthetic {
  Truth t;
  std::unique_ptr<ObservationSource> src = makeSyntheticSource(t.rig, t.bases, t.w, t.n);
  FitInput in;
  Synthetic() {
    in.source = src.get();
    in.rig = &t.rig;
  }
};
}  // namespace

// Two measured maps (SH and photometric stereo): the fit starts from their per-pixel mean, so
// errors of opposite sign cancel; a pixel with one unusable map takes the other.
TEST(SvbrdfFit, TwoMeasuredNormalMapsStartFromTheirMean) {
  Synthetic x;
  const Truth& t = x.t;
  FitInput& in = x.in;
  in.initial_normals = perturbNormals(t.n, 3.0, 5);
  in.alternative_normals = mirrorAbout(in.initial_normals, t.n);
  in.initial_normals.at<cv::Vec3f>(3, 4) = cv::Vec3f(0, 0, 0);  // unusable in the first map
  EXPECT_GT(normalError(in.initial_normals, t.n).mean_deg, 2.0);
  EXPECT_GT(normalError(in.alternative_normals, t.n).mean_deg, 2.0);
  FitOptions opt = quickOptions();
  opt.refine_normals = false;  // the start itself is the result
  opt.max_iterations = 1;
  const FitResult r = fitSvbrdf(in, opt);
  EXPECT_LT(normalError(r.svbrdf.normals, t.n).mean_deg, 0.01);
  EXPECT_EQ(r.report.normals_fused, (long long)kSize * kSize - 1);
  EXPECT_NE(r.report.normals_init.find("mean of"), std::string::npos) << r.report.normals_init;
  // A second map of the wrong size is a clear error.
  in.alternative_normals = cv::Mat(8, 8, CV_32FC3, cv::Scalar(0, 0, 1));
  EXPECT_THROW(fitSvbrdf(in, opt), InputError);
}

// The same input gives the same fit, bit for bit, for a given thread count: the reductions that
// feed the fit (the basis Gram, the CV errors) and the pass's error sums do not depend on how the
// threads were scheduled. Four threads share this machine's cores, so the chunks' hand-out differs
// from run to run (before the fix, three CLI fits of a 64^2 coin gave three different bases.json).
TEST(SvbrdfFit, RepeatedFitsAreIdentical) {
  Truth t;
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  in.initial_normals = perturbNormals(t.n, 2.0, 3);
  FitOptions opt = quickOptions();
  opt.threads = 4;
  opt.max_iterations = 2;
  const FitResult a = fitSvbrdf(in, opt);
  for (int run = 0; run < 3; ++run) {
    const FitResult b = fitSvbrdf(in, opt);
    ASSERT_EQ(b.svbrdf.K(), a.svbrdf.K());
    EXPECT_EQ(cv::norm(a.svbrdf.normals, b.svbrdf.normals, cv::NORM_INF), 0.0) << "run " << run;
    EXPECT_EQ(cv::norm(a.svbrdf.weights, b.svbrdf.weights, cv::NORM_INF), 0.0) << "run " << run;
    EXPECT_EQ(basesToJson(a.svbrdf.bases).dump(), basesToJson(b.svbrdf.bases).dump()) << "run " << run;
    ASSERT_EQ(a.report.iterations.size(), b.report.iterations.size());
    EXPECT_EQ(a.report.iterations.back().heldout_rmse, b.report.iterations.back().heldout_rmse);
  }
}

// The prior's width from the two maps' disagreement (FitOptions::normal_prior_spread): the first map
// is 4 degrees off in the left half and right in the right half, the second right everywhere, and
// the bases' lobes differ per channel, which the paper's model cannot fit (so the prior holds the
// normals near their start). With the spread the left half moves toward the truth; the right half,
// where the maps agree, keeps the same prior and the same result.
TEST(SvbrdfFit, PriorWidthFollowsTheDisagreementOfTheTwoMaps) {
  Truth t;
  t.bases[0] = perChannelBeckmann({0.3, 0.15, 0.08}, 0.5, {0.07, 0.2, 0.4}, {1.0, 0.9, 0.8});
  t.bases[1] = perChannelBeckmann({0.08, 0.2, 0.35}, 0.7, {0.35, 0.15, 0.1}, {0.8, 1.0, 0.9});
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  const cv::Mat off = perturbNormals(t.n, 4.0, 7);
  in.initial_normals = t.n.clone();
  off(cv::Rect(0, 0, kSize / 2, kSize)).copyTo(in.initial_normals(cv::Rect(0, 0, kSize / 2, kSize)));
  in.alternative_normals = t.n.clone();
  FitOptions opt = quickOptions();
  opt.max_iterations = 3;
  opt.sh_choice_margin = 1;  // the mean of the two maps is the centre everywhere
  opt.normal_prior_spread = 0;  // one width everywhere (the default is 3)
  const FitResult fixedWidth = fitSvbrdf(in, opt);
  opt.normal_prior_spread = 3;
  const FitResult spread = fitSvbrdf(in, opt);
  const cv::Rect left(0, 0, kSize / 2, kSize), right(kSize / 2, 0, kSize / 2, kSize);
  const double l0 = normalError(fixedWidth.svbrdf.normals(left), t.n(left)).mean_deg;
  const double l1 = normalError(spread.svbrdf.normals(left), t.n(left)).mean_deg;
  const double r0 = normalError(fixedWidth.svbrdf.normals(right), t.n(right)).mean_deg;
  const double r1 = normalError(spread.svbrdf.normals(right), t.n(right)).mean_deg;
  RecordProperty("left_fixed_deg", std::to_string(l0));
  RecordProperty("left_spread_deg", std::to_string(l1));
  RecordProperty("right_fixed_deg", std::to_string(r0));
  RecordProperty("right_spread_deg", std::to_string(r1));
  EXPECT_LT(l1, 0.7 * l0) << "left half: " << l1 << " with the spread, " << l0 << " without";
  EXPECT_NEAR(r1, r0, 0.1 + 0.2 * r0) << "right half";
  opt.normal_prior_spread = -1;
  EXPECT_THROW(fitSvbrdf(in, opt), InputError);
}

// The prior's width from the PS fit's residual with a PS-only start
// (FitOptions::normal_prior_residual_deg): the start is 4 degrees off in the left half, whose
// residual is high (0.5: a pixel PS could not explain), and right in the right half (residual
// 0.01), under lobes the paper's model cannot fit. With the residual width the left half moves
// toward the truth; the right half keeps its 1-degree prior and its result.
TEST(SvbrdfFit, PriorWidthFollowsThePsResidualWithAPsOnlyStart) {
  Truth t;
  t.bases[0] = perChannelBeckmann({0.3, 0.15, 0.08}, 0.5, {0.07, 0.2, 0.4}, {1.0, 0.9, 0.8});
  t.bases[1] = perChannelBeckmann({0.08, 0.2, 0.35}, 0.7, {0.35, 0.15, 0.1}, {0.8, 1.0, 0.9});
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  const cv::Rect left(0, 0, kSize / 2, kSize), right(kSize / 2, 0, kSize / 2, kSize);
  in.initial_normals = t.n.clone();
  perturbNormals(t.n, 4.0, 7)(left).copyTo(in.initial_normals(left));
  in.initial_residual = cv::Mat(kSize, kSize, CV_32F, cv::Scalar(0.01));
  in.initial_residual(left).setTo(0.5);
  FitOptions opt = quickOptions();
  opt.max_iterations = 3;
  opt.normal_prior_residual_deg = 0;  // one width everywhere
  const FitResult fixedWidth = fitSvbrdf(in, opt);
  opt.normal_prior_residual_deg = 90;
  const FitResult wide = fitSvbrdf(in, opt);
  const double l0 = normalError(fixedWidth.svbrdf.normals(left), t.n(left)).mean_deg;
  const double l1 = normalError(wide.svbrdf.normals(left), t.n(left)).mean_deg;
  const double r0 = normalError(fixedWidth.svbrdf.normals(right), t.n(right)).mean_deg;
  const double r1 = normalError(wide.svbrdf.normals(right), t.n(right)).mean_deg;
  RecordProperty("left_fixed_deg", std::to_string(l0));
  RecordProperty("left_residual_deg", std::to_string(l1));
  EXPECT_LT(l1, 0.7 * l0) << "left half: " << l1 << " with the residual width, " << l0 << " without";
  EXPECT_NEAR(r1, r0, 0.1 + 0.2 * r0) << "right half";
  in.initial_residual = cv::Mat(3, 3, CV_32F, cv::Scalar(0));
  EXPECT_THROW(fitSvbrdf(in, opt), InputError);  // a residual map of the wrong size
  opt.normal_prior_residual_deg = -1;
  EXPECT_THROW(fitSvbrdf(in, opt), InputError);
}

// Where the SH map explains the data clearly better than the mean of the two maps, it becomes the
// prior's centre (FitOptions::sh_choice_margin); where the mean is right, the mean stays.
TEST(SvbrdfFit, ShMapReplacesTheMeanWhereItExplainsTheDataClearlyBetter) {
  Synthetic x;
  const Truth& t = x.t;
  FitInput& in = x.in;
  FitOptions opt = quickOptions();
  opt.max_iterations = 1;
  // The true bases and weights, the normals at the maps' mean: the misfit is a fair judge.
  auto setMaps = [&](const cv::Mat& sh, const cv::Mat& ps) {
    in.initial_normals = sh;
    in.alternative_normals = ps;
    cv::Mat mean = sh.clone();
    fuseNormals(mean, ps);
    in.resume_state = Svbrdf{t.bases, t.w, mean};
  };
  const cv::Mat off = perturbNormals(t.n, 3.0, 5);
  const long long P = (long long)kSize * kSize;
  // The SH map is right, the PS map 3 degrees off: the mean is 1.5 degrees off.
  setMaps(t.n, off);
  const FitResult right = fitSvbrdf(in, opt);
  EXPECT_GT(right.report.iterations.front().centre_sh_pixels, P * 9 / 10);
  EXPECT_LT(normalError(right.svbrdf.normals, t.n).mean_deg, 0.05);
  opt.sh_choice_margin = 1.0;  // never: the mean is the centre everywhere
  const FitResult never = fitSvbrdf(in, opt);
  EXPECT_EQ(never.report.iterations.front().centre_sh_pixels, 0);
  // The SH map is off, the PS map its mirror about the truth: the mean is right and stays.
  opt.sh_choice_margin = 0.3;
  setMaps(off, mirrorAbout(off, t.n));
  const FitResult wrong = fitSvbrdf(in, opt);
  EXPECT_LT(wrong.report.iterations.front().centre_sh_pixels, P / 10);
  EXPECT_LT(normalError(wrong.svbrdf.normals, t.n).mean_deg, 0.05);
}

TEST(SvbrdfFit, PhotometricStereoInitialisationWithoutGivenNormals) {
  Truth t;
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  const FitResult r = fitSvbrdf(in, quickOptions());
  EXPECT_NE(r.report.normals_init.find("photometric"), std::string::npos);
  EXPECT_LT(normalError(r.svbrdf.normals, t.n).mean_deg, 1.5);
}

TEST(SvbrdfFit, TooLargeKIsReducedWithAWarning) {
  Truth t;
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  in.initial_normals = t.n;
  FitOptions opt = quickOptions();
  opt.K = 6;
  opt.max_iterations = 2;
  const FitResult r = fitSvbrdf(in, opt);
  EXPECT_LT(r.svbrdf.K(), 6);
  EXPECT_GE(r.svbrdf.K(), 2);
  ASSERT_FALSE(r.report.warnings.empty());
  EXPECT_NE(r.report.warnings[0].find("more than the data supports"), std::string::npos);
}

TEST(SvbrdfFit, AutomaticKFindsTheTwoMaterials) {
  Truth t;
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n, 0.01, 3);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  in.initial_normals = t.n;
  FitOptions opt = quickOptions();
  opt.K = 0;
  opt.k_max = 4;
  opt.max_iterations = 2;
  const FitResult r = fitSvbrdf(in, opt);
  std::string cv;
  for (auto& [k, e] : r.report.k_cv) cv += " K=" + std::to_string(k) + ": " + std::to_string(e);
  EXPECT_EQ(r.report.K, 2) << cv;
  EXPECT_GE(r.report.k_cv.size(), 2u);
}

// A material of under 1 % of the field (spots of a dark green gloss on the two materials' field,
// like a banknote's security fibres) moves the global CV error by less than the 3 % tolerance: the global
// curve stops at K = 2. The small-material check (FitOptions::k_small_share) finds the pixels the
// two bases explain worst, gives them a basis, and keeps it because it halves their error.
TEST(SvbrdfFit, AutomaticKFindsASmallMaterialTheGlobalCurveMisses) {
  Truth t;
  // dark: its misfit under the two bases is 2.2 % of the global CV error, under the 3 % tolerance
  Basis green = makeBeckmannBasis({0.001, 0.009, 0.0016}, 0.02, 0.12, {1.0, 1.0, 1.0});
  green.name = "C";
  t.bases.push_back(green);
  cv::Mat w(kSize, kSize, CV_32FC3, cv::Scalar(0, 0, 0));
  cv::Mat spot(kSize, kSize, CV_8U, cv::Scalar(0));
  for (int r = 0; r < kSize; ++r)
    for (int c = 0; c < kSize; ++c) w.at<cv::Vec3f>(r, c) = c < kSize / 2 ? cv::Vec3f(1, 0, 0) : cv::Vec3f(0, 1, 0);
  for (const cv::Point p : {cv::Point(6, 6), cv::Point(30, 9), cv::Point(12, 31)})
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        w.at<cv::Vec3f>(p.y + dy, p.x + dx) = cv::Vec3f(0, 0, 1);
        spot.at<uint8_t>(p.y + dy, p.x + dx) = 1;
      }
  auto src = makeSyntheticSource(t.rig, t.bases, w, t.n, 0.01, 3);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  in.initial_normals = t.n;
  FitOptions opt = quickOptions();
  opt.K = 0;
  opt.k_max = 4;
  opt.max_iterations = 2;
  opt.basis_sample_pixels = kSize * kSize;
  opt.k_small_share = 0;  // the paper's global curve alone
  const FitResult global = fitSvbrdf(in, opt);
  std::string cv;
  for (auto& [k, e] : global.report.k_cv) cv += " K=" + std::to_string(k) + ": " + std::to_string(e);
  EXPECT_EQ(global.report.K, 2) << cv;
  EXPECT_TRUE(global.report.k_small.empty());
  opt.k_small_share = FitOptions{}.k_small_share;  // the default
  const FitResult r = fitSvbrdf(in, opt);
  std::string small;
  for (const auto& m : r.report.k_small)
    small += " K=" + std::to_string(m.K) + " share " + std::to_string(m.share) + " error " + std::to_string(m.error_before) +
             " -> " + std::to_string(m.error_after) + " CV " + std::to_string(m.cv_before) + " -> " + std::to_string(m.cv_after);
  ASSERT_EQ(r.report.K, 3) << cv << small;
  ASSERT_FALSE(r.report.k_small.empty());
  const auto accepted = std::find_if(r.report.k_small.begin(), r.report.k_small.end(), [](const auto& m) { return m.accepted; });
  ASSERT_NE(accepted, r.report.k_small.end());
  EXPECT_EQ(accepted->K, 3);
  EXPECT_LT(accepted->error_after, 0.5 * accepted->error_before);
  EXPECT_LE(accepted->cv_after, accepted->cv_before);
  // The added basis is the green one: it carries the spots' weight and little of the rest.
  const std::vector<int> m = matchBases(r.svbrdf.bases, t.bases);
  ASSERT_EQ(std::set<int>(m.begin(), m.end()).size(), 3u);
  double onSpots = 0, offSpots = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const float* wv = r.svbrdf.weights.ptr<float>(y, x);
      double sum = 0;
      for (int k = 0; k < 3; ++k) sum += wv[k];
      const double share = sum > 0 ? wv[m[2]] / sum : 0;
      (spot.at<uint8_t>(y, x) ? onSpots : offSpots) += share;
    }
  EXPECT_GT(onSpots / 12, 0.8);
  EXPECT_LT(offSpots / (kSize * kSize - 12), 0.05);
}

// The automatic K with the fit's extensions on (stray model, Fresnel slope): the sweep fits the
// paper's model (FitOptions::k_sweep_paper_model) and the full fit gets the extensions back. On
// renders with stray light, the sweep with the stray model finds the two materials; the sweep of the
// paper's model has no stray term, so its CV errors are higher (here its K = 2 is 3.2 % above its
// best, K = 4, just outside the 3 % tolerance, and it picks 3: the option trades this case for the
// presets', docs/benchmarks.md "svbrdf"). After either sweep the bases carry the stray response
// tied to their albedo: the stray model was on in the full fit.
TEST(SvbrdfFit, AutomaticKSweepsThePaperModelAndFitsWithTheExtensions) {
  Truth t;
  for (auto& b : t.bases) b.ambient_rgb = directionalAlbedo(b);
  FitOptions opt = quickOptions();
  const std::vector<Eigen::Vector3d> stray = domeStray(t.rig, opt);
  auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n, 0.01, 3, false, stray);
  FitInput in;
  in.source = src.get();
  in.rig = &t.rig;
  in.initial_normals = t.n;
  opt.K = 0;
  opt.k_max = 4;
  opt.max_iterations = 2;
  opt.stray_light = true;
  opt.fresnel_theta_d = true;
  ASSERT_TRUE(opt.k_sweep_paper_model);  // the default
  const FitResult paper = fitSvbrdf(in, opt);
  opt.k_sweep_paper_model = false;
  const FitResult same = fitSvbrdf(in, opt);
  EXPECT_EQ(same.report.K, 2);
  EXPECT_GE(paper.report.K, 2);
  ASSERT_GE(paper.report.k_cv.size(), 2u);
  ASSERT_GE(same.report.k_cv.size(), 2u);
  EXPECT_GT(paper.report.k_cv[1].second, 1.2 * same.report.k_cv[1].second);  // no stray term in its sweep
  for (const FitResult* r : {&paper, &same})
    for (const Basis& b : r->svbrdf.bases) {
      EXPECT_GT(b.ambient_rgb.sum(), 0.0);
      EXPECT_NEAR((b.ambient_rgb - directionalAlbedo(b)).norm(), 0.0, 1e-9);
    }
}

TEST(SvbrdfFit, LightsAllOnOneSideAreRefused) {
  Truth t;
  Rig oneSided = t.rig;
  std::vector<Light> keep;
  for (const Light& l : oneSided.lights)
    if (l.position_mm.x() > 5 && l.position_mm.y() > 5) keep.push_back(l);
  ASSERT_GT(keep.size(), 20u);
  oneSided.lights = keep;
  auto src = makeSyntheticSource(oneSided, t.bases, t.w, t.n);
  FitInput in;
  in.source = src.get();
  in.rig = &oneSided;
  try {
    fitSvbrdf(in, quickOptions());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one side"), std::string::npos) << e.what();
  }
}

namespace {
class NanSource : public ObservationSource {
public:
  explicit NanSource(std::unique_ptr<ObservationSource> s) : s_(std::move(s)) {}
  cv::Size size() const override { return s_->size(); }
  int lightCount() const override { return s_->lightCount(); }
  std::string condition(int l) const override { return s_->condition(l); }
  int led(int l) const override { return s_->led(l); }
  cv::Mat read(int l, const cv::Rect& roi) const override {
    cv::Mat m = s_->read(l, roi);
    const cv::Point p(3, 4);
    if (l == 7 && roi.contains(p)) m.at<cv::Vec3f>(p.y - roi.y, p.x - roi.x) = cv::Vec3f(NAN, NAN, NAN);
    return m;
  }

private:
  std::unique_ptr<ObservationSource> s_;
};
}  // namespace

TEST(SvbrdfFit, NaNObservationsAreNamedAndExcluded) {
  Truth t;
  NanSource src(makeSyntheticSource(t.rig, t.bases, t.w, t.n));
  FitInput in;
  in.source = &src;
  in.rig = &t.rig;
  in.initial_normals = t.n;
  FitOptions opt = quickOptions();
  opt.max_iterations = 2;
  const FitResult r = fitSvbrdf(in, opt);
  EXPECT_EQ(r.report.excluded_nonfinite, 3);
  ASSERT_FALSE(r.report.warnings.empty());
  EXPECT_NE(r.report.warnings[0].find("L007"), std::string::npos) << r.report.warnings[0];
  EXPECT_NE(r.report.warnings[0].find("(3, 4)"), std::string::npos) << r.report.warnings[0];
  const float* w = r.svbrdf.weights.ptr<float>(4, 3);
  EXPECT_TRUE(std::isfinite(w[0]) && std::isfinite(w[1]));
}

TEST(SvbrdfFit, OptionsAreValidated) {
  FitOptions o;
  o.heldout_fraction = 0.7;
  EXPECT_THROW(o.validate(), InputError);
  o = FitOptions{};
  o.tile_px = 2;
  EXPECT_THROW(o.validate(), InputError);
  o = FitOptions{};
  EXPECT_NO_THROW(o.validate());
  o.ps_share_max = 1.5;  // a share of the weighted mean
  EXPECT_THROW(o.validate(), InputError);
  o.ps_share_max = std::nan("");
  EXPECT_THROW(o.validate(), InputError);
}

TEST(SvbrdfFit, AbsurdThreadCountIsRefusedWithAReason) {
  // --threads 100000 grew to 16 GB in the initialisation; it is refused before any work.
  FitOptions o;
  o.threads = 100000;
  try {
    o.validate();
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("threads"), std::string::npos) << msg;
    EXPECT_NE(msg.find("0..256"), std::string::npos) << msg;
  }
  o.threads = 256;
  EXPECT_NO_THROW(o.validate());
  o.threads = 0;
  EXPECT_NO_THROW(o.validate());
}

TEST(SvbrdfSession, SessionWithoutHdrImagesIsAClearError) {
  Truth t;
  const fs::path dir = tempDir("nohdr");
  Session s = Session::create(dir, t.rig, pointPlan(t.rig.lights.size()));
  try {
    fitSession(s, quickOptions());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no HDR images"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// With the photometric-stereo residual the second map's share falls from 1/2 to 0 between the two
// residual levels (glossy or dark pixels keep the SH normal).
TEST(SvbrdfFit, FuseNormalsWeighsTheSecondMapByItsResidual) {
  const float d = float(4.0 * 3.14159265 / 180.0);
  cv::Mat a(1, 4, CV_32FC3, cv::Scalar(0, 0, 1)), b(1, 4, CV_32FC3, cv::Scalar(std::sin(d), 0, std::cos(d)));
  cv::Mat res = (cv::Mat_<float>(1, 4) << 0.02f, 0.075f, 0.2f, std::numeric_limits<float>::quiet_NaN());
  const long long n = fuseNormals(a, b, res, 0.06, 0.09);
  auto tiltDeg = [&](int c) { return std::acos(double(a.at<cv::Vec3f>(0, c)[2])) * 180.0 / 3.14159265; };
  EXPECT_NEAR(tiltDeg(0), 2.0, 1e-3);   // low residual: the plain mean
  EXPECT_NEAR(tiltDeg(1), 1.0, 0.02);   // half-way: a quarter share
  EXPECT_NEAR(tiltDeg(2), 0.0, 1e-6);   // glossy: the first map as it was
  EXPECT_NEAR(tiltDeg(3), 0.0, 1e-6);   // no residual known: not trusted
  EXPECT_EQ(n, 2);
  EXPECT_THROW(fuseNormals(a, b, cv::Mat(2, 2, CV_32F, cv::Scalar(0))), InputError);
  // A larger largest share (FitOptions::ps_share_max): 1 takes the second map whole at low residual.
  a.setTo(cv::Scalar(0, 0, 1));
  EXPECT_EQ(fuseNormals(a, b, res, 0.06, 0.09, 1.0), 2);
  EXPECT_NEAR(tiltDeg(0), 4.0, 1e-3);  // low residual: the second map
  EXPECT_NEAR(tiltDeg(1), 2.0, 0.02);  // half-way: half of it
  EXPECT_NEAR(tiltDeg(2), 0.0, 1e-6);
  a.setTo(cv::Scalar(0, 0, 1));
  EXPECT_EQ(fuseNormals(a, b, res, 0.06, 0.09, 0.0), 0);  // share 0: the first map everywhere
  EXPECT_NEAR(tiltDeg(0), 0.0, 1e-6);
}

// fitSession takes results/normals_ps.exr beside normals_sh.exr (FitOptions::fuse_ps_normals).
TEST(SvbrdfSession, MissingHdrImagesAreAWarning) {
  // a fit on a half-written session (66 of 374 lights) or with a deleted HDR image exited 0 silently
  Truth t;
  const fs::path dir = tempDir("missinghdr");
  Session s = makeSession(dir, t);
  const auto points = s.plan().ofKind(ConditionKind::Point);
  ASSERT_GT(points.size(), 6u);
  fs::remove(s.hdrPath(points[2]->id));
  fs::remove(s.hdrPath(points[5]->id));
  FitOptions opt = quickOptions();
  opt.max_iterations = 1;
  const FitResult r = fitSession(s, opt);
  ASSERT_FALSE(r.report.warnings.empty());
  const std::string& w = r.report.warnings.front();
  EXPECT_NE(w.find("2 of the plan's " + std::to_string(points.size()) + " point-light conditions have no HDR image"),
            std::string::npos) << w;
  EXPECT_NE(w.find("hdr/" + points[2]->id + ".exr"), std::string::npos) << w;
  const Json fj = s.readResultJson("svbrdf/fit");
  ASSERT_TRUE(fj.contains("warnings"));
  EXPECT_EQ(fj["warnings"][0], w);
  fs::remove_all(dir);
}

TEST(SvbrdfSession, SmallerKFitLeavesNoStaleWeightMaps) {
  // weights_2 and weights_3 of a larger-K fit stayed beside a smaller-K fit
  Truth t;
  const fs::path dir = tempDir("stalek");
  Session s = makeSession(dir, t);
  FitOptions opt = quickOptions();
  opt.max_iterations = 1;
  fitSession(s, opt);  // K = 2
  const fs::path w1 = s.resultsDir() / "svbrdf" / "weights_1.exr";
  ASSERT_TRUE(fs::exists(w1));
  opt.K = 1;
  fitSession(s, opt);
  EXPECT_TRUE(fs::exists(s.resultsDir() / "svbrdf" / "weights_0.exr"));
  EXPECT_FALSE(fs::exists(w1));
  EXPECT_EQ(loadSvbrdf(s).K(), 1);
  fs::remove_all(dir);
}

TEST(SvbrdfSession, UsesThePhotometricStereoNormalsBesideTheShNormals) {
  Truth t;
  const fs::path dir = tempDir("fuse");
  Session s = makeSession(dir, t);
  const cv::Mat sh = perturbNormals(t.n, 3.0, 9);
  s.writeResultExr("normals_sh", sh);
  s.writeResultExr("normals_ps", mirrorAbout(sh, t.n));
  FitOptions opt = quickOptions();
  opt.refine_normals = false;
  opt.max_iterations = 1;
  const FitResult fused = fitSession(s, opt);
  EXPECT_EQ(fused.report.normals_init, "mean of results/normals_sh.exr and results/normals_ps.exr");
  EXPECT_LT(normalError(fused.svbrdf.normals, t.n).mean_deg, 0.05);
  EXPECT_TRUE(s.readResultJson("svbrdf/fit")["options"]["fuse_ps_normals"].get<bool>());
  opt.fuse_ps_normals = false;
  const FitResult alone = fitSession(s, opt);
  EXPECT_EQ(alone.report.normals_init, "results/normals_sh.exr");
  EXPECT_GT(normalError(alone.svbrdf.normals, t.n).mean_deg, 2.0);
  fs::remove_all(dir);
}

// The stray-light decision survives an interruption: the first run decides by CV (the renders
// have the dome's stray light, so the model is used and fit.json names it for `evaluate`); the
// resumed run takes the decision over from the saved bases and records it the same way.
TEST(SvbrdfSession, ResumedFitKeepsTheStrayLightDecision) {
  Truth t;
  for (auto& b : t.bases) b.ambient_rgb = directionalAlbedo(b);
  const std::vector<Eigen::Vector3d> stray = domeStray(t.rig, FitOptions{});
  const fs::path dir = tempDir("resume_stray");
  {
    Session s = makeSession(dir, t, stray);
    s.writeResultExr("normals_sh", t.n);
    CancelToken cancel;
    FitOptions opt = quickOptions();
    opt.max_iterations = 4;
    auto progress = [&](double, const std::string&) {
      if (fs::exists(dir / "results/svbrdf/fit.json")) cancel.cancel();
    };
    EXPECT_THROW(fitSession(s, opt, progress, &cancel), Cancelled);
  }
  Session s = Session::open(dir);
  const Json first = s.readResultJson("svbrdf/fit");
  ASSERT_TRUE(first.contains("stray_light_choice"));
  EXPECT_EQ(first["stray_light_choice"]["from"].get<std::string>(), "cross-validation");
  EXPECT_TRUE(first["stray_light_choice"]["used"].get<bool>());
  EXPECT_TRUE(first["options"].contains("stray_light"));
  FitOptions opt = quickOptions();
  opt.resume = true;
  opt.max_iterations = 2;
  const FitResult r = fitSession(s, opt);
  EXPECT_TRUE(r.report.stray_choice.resumed);
  EXPECT_TRUE(r.report.stray_choice.used);
  for (const Basis& b : r.svbrdf.bases) EXPECT_NEAR((b.ambient_rgb - directionalAlbedo(b)).norm(), 0.0, 1e-9);
  const Json done = s.readResultJson("svbrdf/fit");
  EXPECT_EQ(done["status"], "complete");
  // the first run's decision by CV, carried over
  EXPECT_EQ(done["stray_light_choice"]["from"].get<std::string>(), "cross-validation");
  EXPECT_TRUE(done["stray_light_choice"]["used"].get<bool>());
  EXPECT_TRUE(done["options"].contains("stray_light"));
  fs::remove_all(dir);
}

// A resumed fit goes on as if it had never stopped: the same iterations (numbered on), the same
// stopping decision and the same bases, weights and normals as one run without the interruption.
TEST(SvbrdfSession, ResumedFitEqualsTheUninterruptedFit) {
  Truth t;
  FitOptions opt = quickOptions();
  opt.max_iterations = 3;
  opt.normal_prior_deg = 0;
  auto start = [&](const fs::path& dir) {
    Session s = makeSession(dir, t);
    s.writeResultExr("normals_sh", perturbNormals(t.n, 2.0, 9));
    return s;
  };
  const fs::path a = tempDir("resume_equal_a"), b = tempDir("resume_equal_b");
  Session sa = start(a);
  const FitResult whole = fitSession(sa, opt);
  ASSERT_GE(whole.report.iterations.size(), 2u);
  {
    Session sb = start(b);
    CancelToken cancel;
    auto progress = [&](double, const std::string&) {
      if (fs::exists(b / "results/svbrdf/fit.json")) cancel.cancel();
    };
    EXPECT_THROW(fitSession(sb, opt, progress, &cancel), Cancelled);
  }
  Session sb = Session::open(b);
  ASSERT_EQ(sb.readResultJson("svbrdf/fit")["iterations"].size(), 1u);
  FitOptions ro = opt;
  ro.resume = true;
  const FitResult resumed = fitSession(sb, ro);
  ASSERT_EQ(resumed.report.iterations.size(), whole.report.iterations.size());
  for (size_t i = 0; i < whole.report.iterations.size(); ++i) {
    EXPECT_EQ(resumed.report.iterations[i].iteration, int(i) + 1);
    EXPECT_EQ(resumed.report.iterations[i].kept, whole.report.iterations[i].kept) << i;
    EXPECT_DOUBLE_EQ(resumed.report.iterations[i].cv_rmse, whole.report.iterations[i].cv_rmse) << i;
  }
  EXPECT_EQ(resumed.report.stopped_because, whole.report.stopped_because);
  EXPECT_EQ(basesToJson(resumed.svbrdf.bases).dump(), basesToJson(whole.svbrdf.bases).dump());
  EXPECT_EQ(cv::norm(resumed.svbrdf.normals, whole.svbrdf.normals, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(resumed.svbrdf.weights, whole.svbrdf.weights, cv::NORM_INF), 0.0);
  // fit.json: every iteration, the first run's time included, and the resumption recorded.
  const Json fj = sb.readResultJson("svbrdf/fit");
  EXPECT_EQ(fj["status"], "complete");
  EXPECT_EQ(fj["iterations"].size(), whole.report.iterations.size());
  ASSERT_EQ(fj["resumed"].size(), 1u);
  EXPECT_EQ(fj["resumed"][0]["after_iteration"].get<int>(), 1);
  EXPECT_GT(fj["seconds_total"].get<double>(), fj["resumed"][0]["seconds_before"].get<double>());
  // fit.json records the options, and a resume with an option that changes the result is refused
  // with the option named (the Fresnel slope here); the number of iterations may differ.
  EXPECT_EQ(fitOptionsToJson(recordedFitOptions(sb)).dump(), fitOptionsToJson(opt).dump());
  FitOptions other = ro;
  other.fresnel_theta_d = true;
  try {
    fitSession(sb, other);
    ADD_FAILURE() << "a resume with another Fresnel model was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("options/fresnel"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fit.json"), std::string::npos) << e.what();
  }
  // A fit whose CV error rose has ended: resuming it is refused with the reason (here the first
  // run reached its limit, so its record is edited to say the last iteration was discarded).
  Json ended = sa.readResultJson("svbrdf/fit");
  ended["iterations"].back()["kept"] = false;
  sa.writeResultJson("svbrdf/fit", ended);
  ro.max_iterations = 6;
  try {
    fitSession(sa, ro);
    ADD_FAILURE() << "resuming an ended fit was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing to resume"), std::string::npos) << e.what();
  }
  // A fit.json whose iterations are unreadable is named in the error.
  ended["iterations"][0].erase("cv_rmse");
  sa.writeResultJson("svbrdf/fit", ended);
  try {
    fitSession(sa, ro);
    ADD_FAILURE() << "a fit.json without CV errors was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fit.json"), std::string::npos) << e.what();
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

// A fit killed right after its last kept iteration (the next one's CV error rises) and resumed
// ends with the uninterrupted fit's result: the resumed run's discarded iteration leaves the saved
// state alone (it overwrote the weights and normals in place).
TEST(SvbrdfSession, ResumeAfterTheLastKeptIterationKeepsItsResult) {
  Truth t;
  FitOptions opt = quickOptions();
  opt.max_iterations = 8;
  opt.normal_prior_deg = 0;
  auto start = [&](const fs::path& dir) {
    Session s = Session::create(dir, t.rig, pointPlan(t.rig.lights.size()), {{"name", "svbrdf test"}});
    auto src = makeSyntheticSource(t.rig, t.bases, t.w, t.n, 0.05, 3);
    for (int l = 0; l < src->lightCount(); ++l) {
      HdrInfo info;
      info.condition = src->condition(l);
      info.exposures_us = {1000};
      s.writeHdr(info, src->read(l, cv::Rect(0, 0, kSize, kSize)), false);
    }
    s.writeResultExr("normals_sh", perturbNormals(t.n, 2.0, 9));
    return s;
  };
  const fs::path a = tempDir("resume_last_a"), b = tempDir("resume_last_b");
  Session sa = start(a);
  const FitResult whole = fitSession(sa, opt);
  ASSERT_FALSE(whole.report.iterations.back().kept) << "the setup must stop on a rising CV error";
  const size_t keptCount = whole.report.iterations.size() - 1;
  {
    Session sb = start(b);
    CancelToken cancel;
    auto progress = [&](double, const std::string&) {
      if (fs::exists(b / "results/svbrdf/fit.json") &&
          Session::open(b).readResultJson("svbrdf/fit")["iterations"].size() == keptCount)
        cancel.cancel();
    };
    EXPECT_THROW(fitSession(sb, opt, progress, &cancel), Cancelled);
  }
  Session sb = Session::open(b);
  ASSERT_EQ(sb.readResultJson("svbrdf/fit")["iterations"].size(), keptCount);
  FitOptions ro = opt;
  ro.resume = true;
  const FitResult resumed = fitSession(sb, ro);
  ASSERT_EQ(resumed.report.iterations.size(), whole.report.iterations.size());
  EXPECT_FALSE(resumed.report.iterations.back().kept);
  EXPECT_EQ(resumed.report.stopped_because, whole.report.stopped_because);
  EXPECT_EQ(basesToJson(resumed.svbrdf.bases).dump(), basesToJson(whole.svbrdf.bases).dump());
  EXPECT_EQ(cv::norm(resumed.svbrdf.weights, whole.svbrdf.weights, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(resumed.svbrdf.normals, whole.svbrdf.normals, cv::NORM_INF), 0.0);
  // and what is on disk is the uninterrupted fit's
  const Svbrdf onDisk = loadSvbrdf(sb), wholeOnDisk = loadSvbrdf(sa);
  EXPECT_EQ(cv::norm(onDisk.weights, wholeOnDisk.weights, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(onDisk.normals, wholeOnDisk.normals, cv::NORM_INF), 0.0);
  fs::remove_all(a);
  fs::remove_all(b);
}

// fit.json's record of the options gives back every option it records; a member of the wrong type
// or value is named; a missing member (an older record) is the default.
TEST(SvbrdfFitOptions, RecordRoundTripsAndNamesBadMembers) {
  FitOptions o;
  o.K = 4;
  o.k_max = 7;
  o.max_iterations = 9;
  o.heldout_fraction = 0.15;
  o.seed = 12345678901ULL;
  o.basis_sample_pixels = 777;
  o.refine_normals = false;
  o.normal_prior_deg = 2.5;
  o.normal_prior_spread = 0;
  o.fuse_ps_normals = false;
  o.ps_residual_full = 0.01;
  o.ps_residual_none = 0.2;
  o.ndf_per_channel = true;
  o.fresnel_theta_d = true;
  o.cast_shadows = false;
  o.shadow_ratio_horizon_deg = 0;
  o.saturation_dn_per_s = 5e6;
  o.stray_light = true;
  o.stray_light_auto = false;
  o.stray_zenith = 0.2;
  o.k_small_share = 0;
  o.k_sweep_paper_model = false;
  const Json j = fitOptionsToJson(o);
  const FitOptions back = fitOptionsFromJson(j, "fit.json");
  EXPECT_EQ(fitOptionsToJson(back).dump(), j.dump());
  EXPECT_EQ(back.seed, o.seed);
  EXPECT_TRUE(back.fresnel_theta_d);
  EXPECT_TRUE(back.stray_light);
  EXPECT_DOUBLE_EQ(back.stray_zenith, 0.2);
  EXPECT_EQ(back.K, 4);
  // an older record without most members: the defaults
  const FitOptions old = fitOptionsFromJson(Json{{"K", "auto"}}, "fit.json");
  EXPECT_EQ(fitOptionsToJson(old).dump(), fitOptionsToJson(FitOptions{}).dump());
  auto refused = [](Json bad, const std::string& member) {
    try {
      fitOptionsFromJson(bad, "S/results/svbrdf/fit.json");
      ADD_FAILURE() << bad.dump() << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(member), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("S/results/svbrdf/fit.json"), std::string::npos) << e.what();
    }
  };
  Json bad = j;
  bad["fresnel"] = "quadratic";
  refused(bad, "options/fresnel");
  bad = j;
  bad["max_iterations"] = 2.5;
  refused(bad, "options/max_iterations");
  bad = j;
  bad["cast_shadows"] = "yes";
  refused(bad, "options/cast_shadows");
  bad = j;
  bad["K"] = 0;
  refused(bad, "options/K");
  bad = j;
  bad["heldout_fraction"] = 0.9;  // fails FitOptions::validate
  refused(bad, "heldout_fraction");
  refused(Json::array(), "options");
}

TEST(SvbrdfSession, InterruptedFitLeavesAValidSessionAndResumes) {
  Truth t;
  const fs::path dir = tempDir("resume");
  {
    Session s = makeSession(dir, t);
    // initial normals as the normals module would leave them
    s.writeResultExr("normals_sh", perturbNormals(t.n, 2.0, 9));
    CancelToken cancel;
    FitOptions opt = quickOptions();
    opt.max_iterations = 4;
    opt.normal_prior_deg = 0;  // the deliberately noisy start is not to be trusted here
    // Cancel as soon as the first iteration's results are on disk.
    auto progress = [&](double, const std::string&) {
      if (fs::exists(dir / "results/svbrdf/fit.json")) cancel.cancel();
    };
    EXPECT_THROW(fitSession(s, opt, progress, &cancel), Cancelled);
  }
  {
    Session s = Session::open(dir);
    EXPECT_TRUE(s.check().empty());
    const Json fj = s.readResultJson("svbrdf/fit");
    EXPECT_EQ(fj["status"], "running");
    EXPECT_EQ(fj["heldout_conditions"].size(), 37u);
    const Svbrdf v = loadSvbrdf(s);
    EXPECT_EQ(v.K(), 2);
    EXPECT_TRUE(s.hasResult("normals.exr"));
    // Resume: same held-out lights, completes.
    FitOptions opt = quickOptions();
    opt.resume = true;
    opt.max_iterations = 2;
    opt.normal_prior_deg = 0;
    const FitResult r = fitSession(s, opt);
    EXPECT_EQ(r.report.heldout_conditions, fj["heldout_conditions"].get<std::vector<std::string>>());
    const Json done = s.readResultJson("svbrdf/fit");
    EXPECT_EQ(done["status"], "complete");
    EXPECT_FALSE(done["iterations"].empty());
    EXPECT_TRUE(done["iterations"][0].contains("cv_rmse"));
    const Json held = s.readResultJson("svbrdf/heldout");
    EXPECT_EQ(held["conditions"].size(), 37u);
    bool haveFit = false;
    for (const auto& h : s.history()) haveFit |= h.step == "fit";
    EXPECT_TRUE(haveFit);
    EXPECT_EQ(fj["normals_init"], "results/normals_sh.exr");
    EXPECT_LT(normalError(loadSvbrdf(s).normals, t.n).mean_deg, 0.5);
  }
  fs::remove_all(dir);
}
