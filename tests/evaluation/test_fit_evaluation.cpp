// The evaluation of a fitted session end to end: a small simulated session (core/sim), fitted
// (core/svbrdf), measured with the Table 2 protocol and against the ground truth; and the CLI's
// evaluate members when the microdome binary is built.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>

#include "core/evaluation/experiments.hpp"
#include "core/evaluation/fit_evaluation.hpp"
#include "core/evaluation/ground_truth.hpp"
#include "core/evaluation/pixel_inspection.hpp"
#include "core/relight/render.hpp"
#include "core/normals/normals.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"

namespace fs = std::filesystem;
using namespace md;

namespace {

// Simulated + fitted sessions shared by the tests of this file. ctest runs every TEST in its own
// process, so the sessions are built once into the build folder (into a temporary folder renamed
// into place: concurrent test processes never see half a data set) and reused.
struct Fixture {
  fs::path dir;      // the cached, read-only data sets
  fs::path scratch;  // per-process scratch space
  Fixture() {
    // The version names the fit's defaults the cached fits were made with (v3: the stray-light
    // decision, cast shadows and the prior spread); a build folder keeps older versions' data, so
    // bump it when the defaults change.
    dir = fs::path(MICRODOME_BINARY_DIR) / "test-data" / "fit-evaluation-v3";
    scratch = fs::temp_directory_path() / ("md-test-fit-eval-" + std::to_string(::getpid()));
    fs::remove_all(scratch);
    fs::create_directories(scratch);
    if (fs::exists(dir / "complete")) return;
    const fs::path tmp = dir.string() + ".tmp-" + std::to_string(::getpid());
    fs::remove_all(tmp);
    sim::SimOptions so;
    so.plan.sh_patterns = false;
    so.point_lights = 120;
    // A diffuse-dominated material: the fit's photometric-stereo start is good and the stray light
    // (which the model has no term for) stays small next to the direct reflection.
    so.material_override = "green-latex";
    sim::simulateSession(tmp / "s3", "roughness-s3", 32, 3, so);
    so.material_override.clear();
    Session s = Session::open(tmp / "s3");
    svbrdf::FitOptions fo;
    fo.K = 1;
    fo.max_iterations = 2;
    svbrdf::fitSession(s, fo);
    // A multi-material sample for the matching (the coin: brass, nickel, patina).
    sim::simulateSession(tmp / "coin", "coin", 32, 3, so);
    Session c = Session::open(tmp / "coin");
    fo.K = 3;
    svbrdf::fitSession(c, fo);
    std::ofstream(tmp / "complete") << "ok\n";
    fs::create_directories(dir.parent_path());
    std::error_code ec;
    fs::rename(tmp, dir, ec);  // fails when another process got there first: use theirs
    if (ec) fs::remove_all(tmp);
  }
  ~Fixture() { fs::remove_all(scratch); }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}
}  // namespace

TEST(FitEvaluation, TrainAndHeldoutMetricsOfAFittedSession) {
  const Session s = Session::open(fixture().dir / "s3", Session::Mode::ReadOnly);
  const auto heldout = eval::heldoutConditions(s);
  EXPECT_EQ(heldout.size(), 12u);  // 10 % of 120 lights
  const svbrdf::Svbrdf fit = svbrdf::loadSvbrdf(s);
  const auto src = svbrdf::openSessionSource(s);
  const auto& bases = fit.bases;
  const eval::FitEvaluation e = eval::evaluateRendering(
      *src, s.rig(), fit.weights, fit.normals, fit.K(),
      [&](int k, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i) {
        return svbrdf::evalBasis(bases[size_t(k)], n, o, i);
      },
      heldout);
  EXPECT_EQ(e.train.images, 108);
  EXPECT_EQ(e.heldout.images, 12);
  for (const auto* m : {&e.train, &e.heldout}) {
    EXPECT_GT(m->psnr, 25.0);     // a good fit of a one-material sample
    EXPECT_LT(m->psnr, 80.0);     // but not a copy of the data (noise, shadows, stray light)
    EXPECT_GT(m->ssim, 0.5);
    EXPECT_LE(m->ssim, 1.0);
    EXPECT_LT(m->psnr_robust, m->psnr + 1e-9);  // the 99.9th percentile is at most the maximum
    EXPECT_GT(m->rmse, 0.0);
  }
  const Json j = eval::toJson(e.heldout);
  for (const char* k : {"rmse", "psnr", "psnr_robust", "ssim", "lights"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["lights"], 12);
  // A deliberately wrong model (twice as bright) is measurably worse.
  const eval::FitEvaluation bad = eval::evaluateRendering(
      *src, s.rig(), fit.weights, fit.normals, fit.K(),
      [&](int k, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i) -> Eigen::Vector3d {
        return 2.0 * svbrdf::evalBasis(bases[size_t(k)], n, o, i);
      },
      heldout);
  EXPECT_LT(bad.heldout.psnr, e.heldout.psnr - 3.0);
}

TEST(FitEvaluation, ErrorsByLabelAndZenithBand) {
  // The coin's fit split by its true materials: the groups partition the set (their pooled RMSE is
  // the set's), and a model twice as bright shows a bias near +1 in every group and band.
  const Session s = Session::open(fixture().dir / "coin", Session::Mode::ReadOnly);
  const svbrdf::Svbrdf fit = svbrdf::loadSvbrdf(s);
  const auto src = svbrdf::openSessionSource(s);
  const auto heldout = eval::heldoutConditions(s);
  const eval::GroundTruth gt = eval::loadGroundTruth(s);
  const auto& bases = fit.bases;
  auto brdfScaled = [&](double f) {
    return [&bases, f](int k, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i) -> Eigen::Vector3d {
      return f * svbrdf::evalBasis(bases[size_t(k)], n, o, i);
    };
  };
  eval::FitEvaluationOptions o;
  o.labels = gt.material_ids;
  const eval::FitEvaluation e = eval::evaluateRendering(*src, s.rig(), fit.weights, fit.normals, fit.K(), brdfScaled(1.0), heldout, o);
  ASSERT_EQ(e.train_groups.size(), 3u);  // brass, nickel, patina
  ASSERT_EQ(e.heldout_groups.size(), 3u);
  double frac = 0, sse = 0;
  long long values = 0;
  for (const eval::GroupMetrics& g : e.train_groups) {
    EXPECT_EQ(g.pixels, cv::countNonZero(gt.material_ids == g.id));
    frac += g.pixel_fraction;
    ASSERT_EQ(g.bands.size(), 3u);
    long long bandValues = 0;
    for (const eval::BandMetrics& b : g.bands) bandValues += b.values;
    EXPECT_EQ(bandValues, g.values);
    EXPECT_EQ(g.values, g.pixels * 3 * e.train.images);  // every pixel-channel of every light
    EXPECT_GT(g.psnr, 15.0);
    EXPECT_LT(std::abs(g.bias_rel), 0.6);
    sse += g.rmse * g.rmse * double(g.values);
    values += g.values;
  }
  EXPECT_NEAR(frac, 1.0, 1e-12);
  EXPECT_NEAR(std::sqrt(sse / double(values)), e.train.rmse, 1e-6 * e.train.rmse);
  // the dome's lights fall in all three zenith bands
  for (const eval::BandMetrics& b : e.train_groups[0].bands) EXPECT_GT(b.values, 0);
  const eval::FitEvaluation bright =
      eval::evaluateRendering(*src, s.rig(), fit.weights, fit.normals, fit.K(), brdfScaled(2.0), heldout, o);
  for (size_t i = 0; i < bright.train_groups.size(); ++i) {
    const eval::GroupMetrics& g = bright.train_groups[i];
    EXPECT_GT(g.bias_rel, e.train_groups[i].bias_rel + 0.5) << g.id;
    for (const eval::BandMetrics& b : g.bands) EXPECT_GT(b.bias_rel, 0.4) << g.id << " " << b.from_deg;
  }
  const Json j = eval::toJson(e.train_groups[0]);
  for (const char* k : {"id", "pixels", "pixel_fraction", "rmse", "psnr", "bias_rel", "zenith_bands"}) EXPECT_TRUE(j.contains(k)) << k;
  // Clipped observations leave the split (but not the set) when the levels are given.
  eval::FitEvaluationOptions lv = o;
  lv.saturation_per_light.assign(size_t(src->lightCount()), 1e-30);  // everything is "clipped"
  lv.unclipped_sets = false;
  const eval::FitEvaluation c = eval::evaluateRendering(*src, s.rig(), fit.weights, fit.normals, fit.K(), brdfScaled(1.0), heldout, lv);
  EXPECT_EQ(c.train.images, e.train.images);
  EXPECT_EQ(c.train_unclipped.images, 0);  // not computed
  for (const eval::GroupMetrics& g : c.train_groups) EXPECT_EQ(g.values, 0);
  // A label map of the wrong size is refused.
  eval::FitEvaluationOptions badLabels;
  badLabels.labels = cv::Mat(3, 3, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(eval::evaluateRendering(*src, s.rig(), fit.weights, fit.normals, fit.K(), brdfScaled(1.0), heldout, badLabels),
               InputError);
}

TEST(FitEvaluation, GroundTruthBrdfAndRoughness) {
  const Session s = Session::open(fixture().dir / "s3", Session::Mode::ReadOnly);
  const eval::GroundTruth gt = eval::loadGroundTruth(s);
  ASSERT_EQ(gt.materials.size(), 1u);
  EXPECT_EQ(gt.preset, "roughness-s3");
  std::string src;
  const double scale = eval::radiometricScale(s, &src);
  EXPECT_GT(scale, 1.0);  // the simulator's DN/s scale, recorded in its history
  const eval::BrdfReport rep = eval::compareBrdfs(svbrdf::loadSvbrdf(s), gt, scale);
  EXPECT_EQ(rep.matching.agreement, 1.0);
  ASSERT_EQ(rep.materials.size(), 1u);
  EXPECT_TRUE(std::isfinite(rep.materials[0].slice.relative_rms));
  EXPECT_GE(rep.materials[0].mixture_error, 0.0);
  const Json j = rep.toJson();
  for (const char* k : {"weight_map_agreement", "median_basis_error", "median_slice_error", "materials", "radiometric_scale"})
    EXPECT_TRUE(j.contains(k)) << k;
  const eval::RoughnessRow row = eval::roughnessRow(s);
  EXPECT_GT(row.truth_deg, 0.5);
  EXPECT_NEAR(row.ours_deg, row.truth_deg, 0.5 * row.truth_deg);
  EXPECT_LT(row.mean_angular_error_deg, 5.0);
}

TEST(FitEvaluation, MatchingOnAMultiMaterialSample) {
  const Session s = Session::open(fixture().dir / "coin", Session::Mode::ReadOnly);
  const eval::GroundTruth gt = eval::loadGroundTruth(s);
  const svbrdf::Svbrdf fit = svbrdf::loadSvbrdf(s);
  const eval::BrdfReport rep = eval::compareBrdfs(fit, gt, eval::radiometricScale(s));
  EXPECT_EQ(rep.matching.basis_to_material.size(), size_t(fit.K()));
  // Better than assigning every pixel to the most common material.
  double largest = 0;
  for (const auto& m : rep.materials) largest = std::max(largest, m.pixel_fraction);
  EXPECT_GE(rep.matching.agreement_majority, rep.matching.agreement - 1e-12);
  EXPECT_GT(rep.matching.agreement, 0.5);
  EXPECT_GE(rep.matching.agreement_majority + 1e-12, largest * 0.999);
  // Per material, the shares of its pixels by largest-weight basis: they add to one, and the
  // matched basis's share is the fraction of the material's pixels that agree.
  const Json j = rep.toJson();
  double agreeing = 0;
  for (const auto& m : j["materials"]) {
    ASSERT_EQ(m["argmax_basis_share"].size(), size_t(fit.K()));
    double sum = 0;
    for (const auto& v : m["argmax_basis_share"]) sum += v.get<double>();
    EXPECT_NEAR(sum, 1.0, 1e-9);
    const int b = m["basis"].get<int>();
    if (b >= 0) agreeing += m["pixel_fraction"].get<double>() * m["argmax_basis_share"][size_t(b)].get<double>();
  }
  EXPECT_NEAR(agreeing, rep.matching.agreement, 1e-9);
}

// The per-material normal errors partition the whole map's: fractions add to one, and the
// pixel-weighted mean of the materials' means is the map's mean; a mask keeps only its materials.
TEST(FitEvaluation, NormalErrorByMaterialPartitionsTheMap) {
  const Session s = Session::open(fixture().dir / "coin", Session::Mode::ReadOnly);
  const eval::GroundTruth gt = eval::loadGroundTruth(s);
  const cv::Mat n = svbrdf::loadSvbrdf(s).normals;
  const Json j = eval::normalErrorByMaterial(n, gt);
  ASSERT_TRUE(j.is_array());
  ASSERT_GE(j.size(), 2u);
  const normals::AngularStats whole = normals::angularError(n, gt.normals);
  double frac = 0, weighted = 0;
  long long pixels = 0;
  for (const auto& m : j) {
    const int id = m["id"].get<int>();
    EXPECT_EQ(m["name"].get<std::string>(), gt.materials[size_t(id)].name);
    EXPECT_EQ(m["pixels"].get<long long>(), cv::countNonZero(gt.material_ids == id));
    EXPECT_LE(m["median_deg"].get<double>(), m["p95_deg"].get<double>());
    frac += m["pixel_fraction"].get<double>();
    weighted += m["pixel_fraction"].get<double>() * m["mean_deg"].get<double>();
    pixels += m["pixels"].get<long long>();
  }
  EXPECT_NEAR(frac, 1.0, 1e-12);
  EXPECT_EQ(pixels, whole.pixels);
  EXPECT_GT(whole.mean_deg, 0.0);
  EXPECT_NEAR(weighted, whole.mean_deg, 1e-6 * whole.mean_deg);
  // The truth against itself: no error anywhere.
  for (const auto& m : eval::normalErrorByMaterial(gt.normals, gt)) EXPECT_LT(m["mean_deg"].get<double>(), 1e-3);
  // A mask of one material's pixels: only that material, all of the compared pixels.
  const int first = j[0]["id"].get<int>();
  const Json one = eval::normalErrorByMaterial(n, gt, gt.material_ids == first);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0]["id"].get<int>(), first);
  EXPECT_DOUBLE_EQ(one[0]["pixel_fraction"].get<double>(), 1.0);
  EXPECT_NEAR(one[0]["mean_deg"].get<double>(), j[0]["mean_deg"].get<double>(), 1e-9);
  EXPECT_THROW(eval::normalErrorByMaterial(cv::Mat(4, 4, CV_32FC3, cv::Scalar(0, 0, 1)), gt), InputError);
}

// The error by true slope: a map flat where the truth is flat and 3 degrees flatter than the truth
// where it is tilted 55 degrees puts all the error, with a bias of -3 degrees, in the steepest bin.
TEST(FitEvaluation, NormalErrorBySlopeFindsAFlatteningBias) {
  const int n = 40;
  cv::Mat truth(n, n, CV_32FC3), est(n, n, CV_32FC3);
  auto tilted = [](double deg) {
    const double a = deg * M_PI / 180.0;
    return cv::Vec3f(float(std::sin(a)), 0.f, float(std::cos(a)));
  };
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const bool steep = c >= n / 4;  // three quarters of the field
      truth.at<cv::Vec3f>(r, c) = steep ? tilted(55) : tilted(0);
      est.at<cv::Vec3f>(r, c) = steep ? tilted(52) : tilted(0);
    }
  const Json j = eval::normalErrorBySlope(est, truth);
  ASSERT_EQ(j.size(), 2u);
  EXPECT_DOUBLE_EQ(j[0]["from_deg"].get<double>(), 0.0);
  EXPECT_NEAR(j[0]["pixel_fraction"].get<double>(), 0.25, 1e-12);
  EXPECT_LT(j[0]["mean_deg"].get<double>(), 1e-3);
  EXPECT_DOUBLE_EQ(j[1]["from_deg"].get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(j[1]["to_deg"].get<double>(), 90.0);
  EXPECT_NEAR(j[1]["pixel_fraction"].get<double>(), 0.75, 1e-12);
  EXPECT_NEAR(j[1]["mean_deg"].get<double>(), 3.0, 1e-3);
  EXPECT_NEAR(j[1]["slope_bias_deg"].get<double>(), -3.0, 1e-3);
  EXPECT_EQ(j[1]["pixels"].get<long long>(), 3 * n * n / 4);
  // a mask keeps its bins only; a wrong size is an input error
  cv::Mat flatOnly(n, n, CV_8U, cv::Scalar(0));
  flatOnly(cv::Rect(0, 0, n / 4, n)).setTo(255);
  const Json m = eval::normalErrorBySlope(est, truth, flatOnly);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_DOUBLE_EQ(m[0]["pixel_fraction"].get<double>(), 1.0);
  EXPECT_THROW(eval::normalErrorBySlope(est(cv::Rect(0, 0, 4, 4)).clone(), truth), InputError);
}

TEST(FitEvaluation, MissingFitOrGroundTruthIsAClearError) {
  const fs::path dir = fixture().scratch / "empty";
  Rig rig;
  rig.lights.resize(1);
  rig.lights[0].position_mm = {0, 0, 40};
  rig.camera.width = rig.camera.height = 8;
  Session::create(dir, rig, CapturePlan{});
  const Session s = Session::open(dir, Session::Mode::ReadOnly);
  EXPECT_THROW(eval::heldoutConditions(s), InputError);
  EXPECT_THROW(eval::loadGroundTruth(s), InputError);
}

// One pixel, light by light (the Fit Inspector's and `microdome inspect`'s data): the observations
// are the registered HDR images' values, the predictions the Table 2 rendering's, the flags and the
// pixel's error figures follow from them.
TEST(FitEvaluation, PixelInspectionAgreesWithTheImagesAndTheRendering) {
  const Session s = Session::open(fixture().dir / "coin", Session::Mode::ReadOnly);
  const eval::PixelInspector insp(s);
  const svbrdf::Svbrdf fit = svbrdf::loadSvbrdf(s);
  const auto src = svbrdf::openSessionSource(s);
  ASSERT_EQ(insp.lightCount(), src->lightCount());
  EXPECT_EQ(insp.size(), cv::Size(32, 32));
  EXPECT_EQ(insp.fitReport()["K"], 3);
  EXPECT_GE(insp.fitReport()["iterations"].size(), 1u);
  const auto heldout = eval::heldoutConditions(s);
  const eval::GroundTruth gt = eval::loadGroundTruth(s);
  const cv::Rect full(0, 0, 32, 32);
  for (const cv::Point px : {cv::Point(10, 12), cv::Point(0, 31), cv::Point(25, 3)}) {
    const eval::PixelInspection p = insp.inspect(px.x, px.y);
    ASSERT_EQ(p.lights.size(), size_t(src->lightCount()));
    ASSERT_EQ(p.weights.size(), 3u);
    for (int k = 0; k < 3; ++k)
      EXPECT_FLOAT_EQ(float(p.weights[size_t(k)]), fit.weights.ptr<float>(px.y)[px.x * 3 + k]);
    const cv::Vec3f nv = fit.normals.at<cv::Vec3f>(px);
    EXPECT_NEAR(p.normal.dot(Eigen::Vector3d(nv[0], nv[1], nv[2])), 1.0, 1e-6);
    int nHeld = 0;
    double sse = 0, sum = 0;
    long long n = 0;
    for (const eval::LightObservation& ob : p.lights) {
      const cv::Vec3f a = src->read(ob.light, full).at<cv::Vec3f>(px);
      EXPECT_EQ(ob.observed, Eigen::Vector3d(a[0], a[1], a[2])) << ob.condition;
      EXPECT_EQ(ob.condition, src->condition(ob.light));
      const relight::RenderLight light = relight::RenderLight::fromRig(s.rig(), size_t(ob.led));
      const cv::Vec3f r = relight::render(fit, s.rig(), light).at<cv::Vec3f>(px);  // no stray term in this fit
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(ob.predicted[c], r[c], 1e-5 * std::max(1.0f, r[c])) << ob.condition;
      EXPECT_NEAR(ob.theta_i_deg, std::acos(p.normal.dot(ob.direction)) * 180 / M_PI, 1e-9);
      const Eigen::Vector3d h = (ob.direction + s.rig().camera.view).normalized();
      EXPECT_NEAR(ob.theta_h_deg, std::acos(std::min(1.0, p.normal.dot(h))) * 180 / M_PI, 1e-9);
      EXPECT_NEAR(ob.theta_d_deg, std::acos(std::min(1.0, ob.direction.dot(h))) * 180 / M_PI, 1e-9);
      EXPECT_EQ(ob.heldout, heldout.count(ob.condition) > 0);
      nHeld += ob.heldout;
      if (!ob.heldout && !ob.saturated && !ob.cast_shadow) {
        sse += (ob.observed - ob.predicted).squaredNorm();
        sum += ob.observed.sum();
        n += 3;
      }
    }
    EXPECT_EQ(nHeld, int(heldout.size()));
    ASSERT_EQ(p.train.values, n);
    EXPECT_NEAR(p.train.rmse, std::sqrt(sse / double(n)), 1e-9 * p.train.rmse);
    EXPECT_NEAR(p.train.rel, p.train.rmse / (sum / double(n)), 1e-12);
    // the fit explains its own pixel to within a fraction of the signal, held-out lights too
    EXPECT_LT(p.train.rel, 0.35) << px;
    EXPECT_GT(p.heldout.values, 0);
    EXPECT_LT(p.heldout.rel, 0.5) << px;
    // the simulator's truth at the pixel: its material and how far the fitted normal is off
    ASSERT_TRUE(p.truth.has_value());
    const int id = gt.material_ids.at<uchar>(px);
    EXPECT_EQ(p.truth->material_id, id);
    EXPECT_EQ(p.truth->material, gt.materials[size_t(id)].name);
    const cv::Vec3f tn = gt.normals.at<cv::Vec3f>(px);
    const Eigen::Vector3d tv = Eigen::Vector3d(tn[0], tn[1], tn[2]).normalized();
    EXPECT_NEAR(p.truth->normal_error_deg, std::acos(std::min(1.0, p.normal.dot(tv))) * 180 / M_PI, 1e-6);
    EXPECT_LT(p.truth->normal_error_deg, 15.0);
    const Json j = eval::toJson(p);
    EXPECT_EQ(j["truth"]["material"], p.truth->material);
    EXPECT_EQ(j["lights"].size(), p.lights.size());
    EXPECT_EQ(j["pixel"][0], px.x);
    EXPECT_EQ(j["weights"].size(), 3u);
  }
  try {
    insp.inspect(32, 0);
    ADD_FAILURE() << "a pixel outside the maps was inspected";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("(32, 0) is outside the 32x32 px maps"), std::string::npos) << e.what();
  }
  EXPECT_THROW(insp.inspect(0, -1), InputError);
}

// The roughness relief shadows the low LEDs at some pixels: those observations are flagged and
// left out of the figures; without the sweep nothing is flagged.
TEST(FitEvaluation, PixelInspectionFlagsCastShadowsOfTheFittedRelief) {
  const Session s = Session::open(fixture().dir / "s3", Session::Mode::ReadOnly);
  const eval::PixelInspector with(s);
  eval::InspectorOptions off;
  off.cast_shadows = false;
  const eval::PixelInspector without(s, off);
  const LedVisibility vis = ledVisibility(s.rig(), eval::fittedRelief(with.fit(), s.rig()));
  long long flagged = 0;
  for (int y = 0; y < 32; y += 3)
    for (int x = 0; x < 32; x += 3) {
      const eval::PixelInspection a = with.inspect(x, y), b = without.inspect(x, y);
      EXPECT_EQ(b.cast_shadows, 0);
      int shadowed = 0;
      for (const eval::LightObservation& ob : a.lights) {
        EXPECT_EQ(ob.cast_shadow, !vis.visible(y, x, ob.led));
        shadowed += ob.cast_shadow && !ob.saturated;
      }
      EXPECT_EQ(a.cast_shadows, shadowed);
      EXPECT_LE(a.train.values + a.heldout.values, b.train.values + b.heldout.values - 3LL * shadowed);
      flagged += shadowed;
    }
  EXPECT_GT(flagged, 0) << "no LED is shadowed anywhere on the roughness relief";
}

// A session without a fit is refused, naming the file that is missing.
TEST(FitEvaluation, PixelInspectionOfAnUnfittedSessionIsRefused) {
  const fs::path dir = fixture().scratch / "unfitted";
  fs::copy(fixture().dir / "coin", dir, fs::copy_options::recursive);
  fs::remove_all(dir / "results" / "svbrdf");
  const Session s = Session::open(dir, Session::Mode::ReadOnly);
  try {
    eval::PixelInspector insp(s);
    ADD_FAILURE() << "an unfitted session was inspected";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("results/svbrdf/bases.json"), std::string::npos) << e.what();
  }
}

TEST(FitEvaluation, MerlExperimentOnTwoMaterials) {
  eval::ExperimentOptions o;
  o.size = 32;
  o.point_lights = 120;
  o.fit.max_iterations = 2;
  o.work_dir = fixture().scratch / "merl";
  o.keep_sessions = false;
  o.initial_normals = "ps";  // diffuse materials: the fit's own photometric stereo suffices (faster)
  const eval::MerlSummary sum = eval::runMerlExperiment({"green-latex", "beige-fabric"}, o);
  ASSERT_EQ(sum.rows.size(), 2u);
  for (const auto& r : sum.rows) {
    EXPECT_TRUE(std::isfinite(r.slice_error));
    EXPECT_LT(r.slice_error, 0.4) << r.material;  // diffuse-dominated materials are recovered well
    EXPECT_GT(r.slice_error, 0.0) << r.material;  // but not exactly (noise, stray light, model)
    EXPECT_EQ(r.slice_truth.size(), 161u);
  }
  EXPECT_NEAR(sum.median_slice_error, 0.5 * (sum.rows[0].slice_error + sum.rows[1].slice_error), 1e-12);
  EXPECT_FALSE(fs::exists(o.work_dir / "merl-green-latex"));  // discarded
  EXPECT_THROW(eval::runMerlExperiment({"no-such-material"}, o), InputError);
}

// The ideal diagnostic: noise-free data and the true normals, kept. What is left is the model's and
// the geometry's part of the slice error: a zenith camera sees theta_h close to theta_d on a
// near-flat sample, so the slice's mirror side (theta_h small at theta_d near 45 degrees) is an
// extrapolation, exact only where the model's theta_d dependence is the truth's.
TEST(FitEvaluation, MerlIdealSeparatesTheModelFromTheData) {
  eval::ExperimentOptions o;
  o.size = 24;
  o.work_dir = fixture().scratch / "merl-ideal";
  eval::applyIdealSettings(o);
  EXPECT_EQ(o.initial_normals, "truth");
  EXPECT_FALSE(o.fit.refine_normals);
  EXPECT_FALSE(o.sim.sensor.noise);
  const eval::MerlSummary paper = eval::runMerlExperiment({"white-fabric", "silver-metallic-paint"}, o);
  ASSERT_EQ(paper.rows.size(), 2u);
  // the fit kept the simulator's normals
  for (const char* m : {"white-fabric", "silver-metallic-paint"}) {
    const Session s = Session::open(o.work_dir / (std::string("merl-") + m), Session::Mode::ReadOnly);
    const svbrdf::NormalError e = svbrdf::normalError(s.readResultExr("svbrdf/normals"), eval::loadGroundTruth(s).normals);
    EXPECT_LT(e.mean_deg, 0.05) << m;  // the EXR's storage precision (a PS start is ~0.5 deg off)
  }
  // a diffuse fabric: the paper's model recovers the whole slice
  EXPECT_LT(paper.rows[0].slice_error, 0.06);
  // a metallic paint: right where the dome observes, wrong on the mirror side (the SGD Fresnel
  // rises with theta_d; the constant Fresnel colour extrapolates it flat)
  EXPECT_LT(paper.rows[1].slice_error_central, 0.08);
  EXPECT_GT(paper.rows[1].slice_error_mirror_side, 0.3);
  // with a Fresnel that varies with theta_d, ideal data identify it
  o.fit.fresnel_theta_d = true;
  const eval::MerlSummary slope = eval::runMerlExperiment({"silver-metallic-paint"}, o);
  ASSERT_EQ(slope.rows.size(), 1u);
  EXPECT_LT(slope.rows[0].slice_error, 0.1);
  EXPECT_LT(slope.rows[0].slice_error, 0.5 * paper.rows[1].slice_error);
}

TEST(FitEvaluation, CliEvaluateMembers) {
  const fs::path bin = fs::path(MICRODOME_BINARY_DIR) / "app" / "cli" / "microdome";
  if (!fs::exists(bin)) GTEST_SKIP() << "the microdome CLI is not built at " << bin;
  const fs::path out = fixture().scratch / "evaluate.json";
  const std::string cmd = bin.string() + " evaluate " + (fixture().dir / "s3").string() + " --json > " + out.string() + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Json j = readJsonFile(out);
  for (const char* m : {"train", "heldout"}) {
    ASSERT_TRUE(j.contains(m)) << m;
    for (const char* k : {"rmse", "psnr", "psnr_robust", "ssim"}) EXPECT_TRUE(j[m].contains(k)) << m << "." << k;
    // split by the true material (one here) and by the light's zenith angle
    ASSERT_TRUE(j[m].contains("materials")) << m;
    ASSERT_EQ(j[m]["materials"].size(), 1u);
    EXPECT_EQ(j[m]["materials"][0]["name"].get<std::string>(), "green-latex");
    EXPECT_EQ(j[m]["materials"][0]["zenith_bands"].size(), 3u);
    EXPECT_GT(j[m]["materials"][0]["values"].get<long long>(), 0);
  }
  ASSERT_TRUE(j.contains("brdf"));
  EXPECT_TRUE(j["brdf"].contains("weight_map_agreement"));
  ASSERT_TRUE(j.contains("roughness"));
  EXPECT_TRUE(j["roughness"].contains("normal_deviation_deg"));
  ASSERT_TRUE(j.contains("normals"));  // the fit's normals, by ground-truth material
  ASSERT_TRUE(j["normals"].contains("materials"));
  ASSERT_EQ(j["normals"]["materials"].size(), 1u);
  EXPECT_EQ(j["normals"]["materials"][0]["name"].get<std::string>(), "green-latex");
  EXPECT_NEAR(j["normals"]["materials"][0]["mean_deg"].get<double>(), j["normals"]["mean_deg"].get<double>(), 1e-9);
  ASSERT_TRUE(j["normals"].contains("slopes"));  // ... and by true slope
  long long slopePixels = 0;
  for (const auto& b : j["normals"]["slopes"]) slopePixels += b["pixels"].get<long long>();
  EXPECT_EQ(slopePixels, j["normals"]["pixels"].get<long long>());
  EXPECT_FALSE(j.contains("baselines"));  // only with --baselines
}

// The CLI fit tests: the built binary (or empty: the test skips), a private copy of the fixture's s3
// session, and a command that must be refused (non-zero exit).
namespace {
fs::path cliBinary() {
  const fs::path bin = fs::path(MICRODOME_BINARY_DIR) / "app" / "cli" / "microdome";
  return fs::exists(bin) ? bin : fs::path();
}
fs::path copyOfS3(const std::string& name) {
  const fs::path copy = fixture().scratch / name;
  fs::copy(fixture().dir / "s3", copy, fs::copy_options::recursive);
  return copy;
}
void expectRefused(const std::string& cmd) {
  const int rc = std::system((cmd + " 2>/dev/null >/dev/null").c_str());
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) != 0) << cmd;
}
}  // namespace

// The fit command's shadow options reach the fit and its record: --cast-shadows and --shadow-ratio
// (a copy of the cached one-material session, refitted for one iteration); a ratio out of range is
// a usage error.
TEST(FitEvaluation, CliFitShadowOptions) {
  const fs::path bin = cliBinary();
  if (bin.empty()) GTEST_SKIP() << "the microdome CLI is not built";
  const fs::path copy = copyOfS3("s3-fit");
  const std::string base = bin.string() + " fit " + copy.string() + " --k 1 --max-iterations 1 --quiet";
  auto fit = [&](const std::string& extra) {
    const std::string cmd = base + extra + " 2>/dev/null >/dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return readJsonFile(copy / "results" / "svbrdf" / "fit.json");
  };
  const Json j = fit(" --cast-shadows on --shadow-ratio 0 --shadow-ratio-horizon 5");
  ASSERT_TRUE(j.contains("options"));
  EXPECT_TRUE(j["options"]["cast_shadows"].get<bool>());
  EXPECT_EQ(j["options"]["shadow_ratio"].get<double>(), 0.0);
  EXPECT_EQ(j["options"]["shadow_ratio_horizon_deg"].get<double>(), 5.0);
  EXPECT_EQ(j["excluded"]["shadow"].get<long long>(), 0);  // no ratio test
  EXPECT_GT(j["excluded"]["cast_shadow"].get<long long>(), 0);  // the relief of roughness-s3 hides some LEDs
  const Json off = fit(" --cast-shadows off");
  EXPECT_FALSE(off["options"]["cast_shadows"].get<bool>());
  EXPECT_EQ(off["excluded"]["cast_shadow"].get<long long>(), 0);
  EXPECT_GT(off["excluded"]["shadow"].get<long long>(), 0);  // the ratio test for every LED
  expectRefused(base + " --shadow-ratio 2");
  expectRefused(base + " --shadow-ratio-horizon 90");
}

// `microdome inspect`: the table, --json with every light, --csv with one row per light, and a
// pixel outside the maps refused.
TEST(FitEvaluation, CliInspectPixel) {
  const fs::path bin = cliBinary();
  if (bin.empty()) GTEST_SKIP() << "the microdome CLI is not built";
  const std::string base = bin.string() + " inspect " + (fixture().dir / "coin").string();
  const fs::path json = fixture().scratch / "inspect.json", csv = fixture().scratch / "inspect.csv",
                 table = fixture().scratch / "inspect.txt";
  std::string cmd = base + " --pixel 10,12 --json --csv " + csv.string() + " > " + json.string() + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Json j = readJsonFile(json);
  EXPECT_EQ(j["pixel"], Json::array({10, 12}));
  EXPECT_EQ(j["weights"].size(), 3u);
  ASSERT_EQ(j["lights"].size(), 120u);
  int held = 0;
  for (const auto& l : j["lights"]) held += l["heldout"].get<bool>();
  EXPECT_EQ(held, 12);
  EXPECT_GT(j["train"]["values"].get<long long>(), 0);
  EXPECT_FALSE(j["truth"]["material"].get<std::string>().empty());  // a simulated session
  std::ifstream f(csv);
  std::string line;
  int rows = 0;
  std::getline(f, line);
  EXPECT_EQ(line.rfind("condition,led,theta_i_deg", 0), 0u) << line;
  while (std::getline(f, line)) ++rows;
  EXPECT_EQ(rows, 120);
  cmd = base + " --pixel 10,12 > " + table.string() + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream t(table);
  const std::string text((std::istreambuf_iterator<char>(t)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("pixel (10, 12)"), std::string::npos) << text.substr(0, 400);
  EXPECT_NE(text.find("heldout  rmse"), std::string::npos);
  expectRefused(base + " --pixel 40,2");
  expectRefused(base + " --pixel 10");
  expectRefused(bin.string() + " inspect " + (fixture().scratch / "no-such-session").string() + " --pixel 1,1");
}

// `fit --resume` from the CLI: the resumed fit.json lists the resumption and adds up the time, and
// the closing line gives the whole fit's time with this run's beside it.
TEST(FitEvaluation, CliFitResumeReportsTheWholeFit) {
  const fs::path bin = cliBinary();
  if (bin.empty()) GTEST_SKIP() << "the microdome CLI is not built";
  const fs::path copy = copyOfS3("s3-resume");
  const std::string base = bin.string() + " fit " + copy.string() + " --k 1 --quiet";
  // started with an option beside the defaults; the resume is given none of them
  std::string cmd = base + " --fresnel theta-d --max-iterations 1 2>/dev/null >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  // a resume that would change the model is refused (exit 3), naming the option and the file
  const fs::path refusal = fixture().scratch / "resume-refused.log";
  cmd = base + " --resume --fresnel constant 2>" + refusal.string() + " >/dev/null";
  int rc = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 3) << cmd << " gave " << rc;
  {
    std::ifstream r(refusal);
    const std::string text((std::istreambuf_iterator<char>(r)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("options/fresnel"), std::string::npos) << text;
    EXPECT_NE(text.find("fit.json"), std::string::npos) << text;
  }
  EXPECT_EQ(readJsonFile(copy / "results" / "svbrdf" / "fit.json")["iterations"].size(), 1u) << "the refusal changed the fit";
  const double first = readJsonFile(copy / "results" / "svbrdf" / "fit.json")["seconds_total"].get<double>();
  const fs::path log = fixture().scratch / "resume.log";
  cmd = base + " --resume --max-iterations 2 2>" + log.string() + " >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Json j = readJsonFile(copy / "results" / "svbrdf" / "fit.json");
  ASSERT_TRUE(j.contains("resumed"));
  EXPECT_EQ(j["resumed"][0]["after_iteration"], 1);
  EXPECT_EQ(j["options"]["fresnel"], "linear-in-cos-theta-d") << "the resume did not keep the fit's own options";
  EXPECT_EQ(j["iterations"].size(), 2u);
  const double total = j["seconds_total"].get<double>();
  EXPECT_GT(total, first);
  std::ifstream f(log);
  std::string line, closing;
  while (std::getline(f, line))
    if (line.rfind("fit: K = ", 0) == 0) closing = line;
  ASSERT_FALSE(closing.empty());
  char expected[64];
  std::snprintf(expected, sizeof expected, "2 iterations in %.1f s (", total);
  EXPECT_NE(closing.find(expected), std::string::npos) << closing << " | expected " << expected;
  EXPECT_NE(closing.find(" s in this run, "), std::string::npos) << closing;
}

// `fit --stray-light auto` lets the fit decide: fit.json records the mode and the choice, and names
// the stray term in its options (which `evaluate` adds) exactly when the fit used it.
TEST(FitEvaluation, CliFitStrayLightAuto) {
  const fs::path bin = cliBinary();
  if (bin.empty()) GTEST_SKIP() << "the microdome CLI is not built";
  const fs::path copy = copyOfS3("s3-stray-auto");
  const std::string base = bin.string() + " fit " + copy.string() + " --k 1 --max-iterations 1 --quiet";
  const std::string cmd = base + " --stray-light auto 2>/dev/null >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Json j = readJsonFile(copy / "results" / "svbrdf" / "fit.json");
  EXPECT_EQ(j["options"]["stray_light_mode"].get<std::string>(), "auto");
  ASSERT_TRUE(j.contains("stray_light_choice"));
  const Json& c = j["stray_light_choice"];
  EXPECT_GT(c["cv_without"].get<double>(), 0.0);
  EXPECT_GT(c["cv_with"].get<double>(), 0.0);
  EXPECT_EQ(j["options"].contains("stray_light"), c["used"].get<bool>());
  expectRefused(base + " --stray-light maybe");
}

// `fit --k auto --k-small F` records the small-material check's setting and its candidates (none
// with the check off); a share out of range is refused.
TEST(FitEvaluation, CliFitSmallMaterialOption) {
  const fs::path bin = cliBinary();
  if (bin.empty()) GTEST_SKIP() << "the microdome CLI is not built";
  const fs::path copy = copyOfS3("s3-small");
  const std::string base = bin.string() + " fit " + copy.string() + " --k auto --k-max 2 --max-iterations 1 --quiet";
  auto record = [&](const std::string& extra) {
    const std::string cmd = base + extra + " 2>/dev/null >/dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return readJsonFile(copy / "results" / "svbrdf" / "fit.json");
  };
  const Json off = record(" --k-small 0");
  EXPECT_EQ(off["options"]["k_small"]["share"].get<double>(), 0.0);
  ASSERT_TRUE(off.contains("k_small_materials"));
  EXPECT_TRUE(off["k_small_materials"].empty());
  const Json on = record("");
  EXPECT_EQ(on["options"]["k_small"]["share"].get<double>(), svbrdf::FitOptions{}.k_small_share);
  ASSERT_TRUE(on.contains("k_small_materials"));
  for (const auto& m : on["k_small_materials"]) {  // any candidate tried is recorded in full
    EXPECT_GE(m["K"].get<int>(), 2);
    EXPECT_LE(m["K"].get<int>(), on["K"].get<int>() + 1);
    EXPECT_GT(m["share"].get<double>(), 0.0);
    EXPECT_TRUE(m.contains("error_before") && m.contains("error_after") && m.contains("accepted"));
  }
  expectRefused(base + " --k-small 0.6");
}

// `fit --fresnel theta-d` fits a Fresnel slope per basis: fit.json records the option, bases.json
// names the Fresnel form and carries a slope in range for every basis; a bad value is refused, and
// so are the experiments' bad fit options.
TEST(FitEvaluation, CliFitFresnelOption) {
  const fs::path bin = cliBinary();
  if (bin.empty()) GTEST_SKIP() << "the microdome CLI is not built";
  const fs::path copy = copyOfS3("s3-fresnel");
  const std::string base = bin.string() + " fit " + copy.string() + " --k 1 --max-iterations 2 --quiet";
  const std::string cmd = base + " --fresnel theta-d 2>/dev/null >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Json fj = readJsonFile(copy / "results" / "svbrdf" / "fit.json");
  EXPECT_EQ(fj["options"]["fresnel"].get<std::string>(), "linear-in-cos-theta-d");
  const Json bj = readJsonFile(copy / "results" / "svbrdf" / "bases.json");
  ASSERT_EQ(bj["bases"].size(), 1u);
  const double slope = bj["bases"][0]["fresnel_slope"].get<double>();
  EXPECT_TRUE(slope >= -1 && slope <= 20) << slope;
  EXPECT_EQ(bj["fresnel"].get<std::string>(), slope != 0 ? "rgb-linear-in-cos-theta-d" : "constant-rgb");
  expectRefused(base + " --fresnel schlick");
  expectRefused(bin.string() + " experiment merl --out " + (fixture().scratch / "merl-bad").string() +
                " --materials 1 --shadow-ratio 2");
}

// `experiment merl --ideal` runs the diagnostic from the command line: the fit starts from the true
// normals and keeps them, with the paper's model, and merl.json holds the row.
TEST(FitEvaluation, CliExperimentMerlIdeal) {
  const fs::path bin = cliBinary();
  if (bin.empty()) GTEST_SKIP() << "the microdome CLI is not built";
  const fs::path out = fixture().scratch / "merl-ideal-cli";
  const std::string cmd = bin.string() + " experiment merl --ideal --materials white-fabric --size 16 --out " + out.string() +
                          " 2>/dev/null >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Json mj = readJsonFile(out / "merl.json");
  ASSERT_EQ(mj["rows"].size(), 1u);
  EXPECT_LT(mj["rows"][0]["slice_error"].get<double>(), 0.1);
  const Json fj = readJsonFile(out / "merl-white-fabric" / "results" / "svbrdf" / "fit.json");
  EXPECT_EQ(fj["normals_init"].get<std::string>(), "results/normals.exr");
  EXPECT_FALSE(fj["options"]["refine_normals"].get<bool>());
  EXPECT_EQ(fj["options"]["stray_light_mode"].get<std::string>(), "off");
  expectRefused(bin.string() + " experiment merl --out " + (fixture().scratch / "merl-bad").string() +
                " --materials 1 --init exact");
}

// `fit --paper` switches the defaults' extensions off (svbrdf::applyPaperSettings, recorded in
// fit.json), a flag given beside it overrides its part, and without it the defaults are recorded.
TEST(FitEvaluation, CliFitPaper) {
  const fs::path bin = cliBinary();
  if (bin.empty()) GTEST_SKIP() << "the microdome CLI is not built";
  const fs::path copy = copyOfS3("s3-paper");
  auto options = [&](const std::string& extra) {
    const std::string cmd = bin.string() + " fit " + copy.string() + " --k 1 --max-iterations 1 --quiet" + extra +
                            " 2>/dev/null >/dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return readJsonFile(copy / "results" / "svbrdf" / "fit.json")["options"];
  };
  const Json d = options("");
  {
    // The fit's log reaches stderr once (through the CLI's log sink), not once more as "fit: ...".
    const fs::path err = copy / "fit-stderr.txt";
    const std::string cmd = bin.string() + " fit " + copy.string() + " --k 1 --max-iterations 1 --quiet 2>" +
                            err.string() + " >/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::ifstream in(err);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    int logged = 0;
    for (const std::string& line : lines) {
      const std::string prefix = "info: svbrdf: ";
      if (line.rfind(prefix, 0) != 0) continue;
      ++logged;
      const std::string again = "fit: " + line.substr(prefix.size());
      EXPECT_EQ(std::count(lines.begin(), lines.end(), again), 0) << "printed twice: " << line;
    }
    EXPECT_GT(logged, 0) << "the fit logged nothing to stderr";
  }
  EXPECT_EQ(d["stray_light_mode"].get<std::string>(), "auto");
  EXPECT_TRUE(d["cast_shadows"].get<bool>());
  EXPECT_EQ(d["shadow_ratio_horizon_deg"].get<double>(), 10.0);
  EXPECT_EQ(d["normal_prior_spread"].get<double>(), 3.0);
  EXPECT_EQ(d["k_sweep"].get<std::string>(), "paper-model");
  const Json a = options(" --paper");
  EXPECT_EQ(a["stray_light_mode"].get<std::string>(), "off");
  EXPECT_FALSE(a.contains("stray_light"));
  EXPECT_FALSE(a["cast_shadows"].get<bool>());
  EXPECT_EQ(a["shadow_ratio_horizon_deg"].get<double>(), 0.0);
  EXPECT_EQ(a["normal_prior_spread"].get<double>(), 0.0);
  const Json b = options(" --paper --cast-shadows on --normal-prior-spread 2");
  EXPECT_TRUE(b["cast_shadows"].get<bool>());
  EXPECT_EQ(b["normal_prior_spread"].get<double>(), 2.0);
  EXPECT_EQ(b["stray_light_mode"].get<std::string>(), "off");
}

// A fit with the stray-light model records it in fit.json, and the evaluation adds the same term:
// on a simulated session (which has stray light) the held-out images are then matched better.
TEST(FitEvaluation, StrayTermOfAFitIsUsedByTheEvaluation) {
  const fs::path dir = fixture().scratch / "stray";
  sim::SimOptions so;
  so.plan.sh_patterns = false;
  so.point_lights = 120;
  so.material_override = "green-latex";
  sim::simulateSession(dir, "roughness-s3", 32, 3, so);
  Session s = Session::open(dir);
  svbrdf::FitOptions fo;
  fo.K = 1;
  fo.max_iterations = 2;
  fo.stray_light = true;
  svbrdf::fitSession(s, fo);
  const Json fj = s.readResultJson("svbrdf/fit");
  ASSERT_TRUE(fj["options"].contains("stray_light"));
  const svbrdf::Svbrdf fit = svbrdf::loadSvbrdf(s);
  eval::FitEvaluationOptions with;
  eval::strayFromFit(s, fit, with);
  ASSERT_EQ(with.stray_rgb.size(), s.rig().lights.size());
  ASSERT_EQ(with.ambient_rgb.size(), 1u);
  EXPECT_GT(with.ambient_rgb[0].sum(), 0.0);  // the fit found the stray light
  const auto src = svbrdf::openSessionSource(s);
  const auto& bases = fit.bases;
  auto brdf = [&](int k, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i) {
    return svbrdf::evalBasis(bases[size_t(k)], n, o, i);
  };
  const auto heldout = eval::heldoutConditions(s);
  const eval::FitEvaluation a = eval::evaluateRendering(*src, s.rig(), fit.weights, fit.normals, 1, brdf, heldout, with);
  const eval::FitEvaluation b = eval::evaluateRendering(*src, s.rig(), fit.weights, fit.normals, 1, brdf, heldout, {});
  EXPECT_LT(a.heldout.rmse, b.heldout.rmse);
  // An inspected pixel's prediction carries the same term.
  {
    const eval::PixelInspection p = eval::PixelInspector(s).inspect(7, 9);
    double strayPart = 0;
    for (const eval::LightObservation& ob : p.lights) {
      cv::Mat r = relight::render(fit, s.rig(), relight::RenderLight::fromRig(s.rig(), size_t(ob.led)));
      const cv::Vec3f direct = r.at<cv::Vec3f>(9, 7);
      eval::addStrayTerm(fit.weights, with.ambient_rgb, with.stray_rgb[size_t(ob.led)], r);
      const cv::Vec3f v = r.at<cv::Vec3f>(9, 7);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(ob.predicted[c], v[c], 1e-5 * std::max(1.0f, v[c])) << ob.condition;
      strayPart = std::max(strayPart, double(v[1] - direct[1]) / std::max(1.0f, v[1]));
    }
    EXPECT_GT(strayPart, 1e-3);  // the term is there to be checked
  }
  // The term itself: w . ambient / pi * stray per channel.
  cv::Mat w(1, 2, CV_32FC2, cv::Scalar(0.5, 2.0));
  cv::Mat pred(1, 2, CV_32FC3, cv::Scalar::all(1.0));
  eval::addStrayTerm(w, {Eigen::Vector3d(0.2, 0.4, 0.6), Eigen::Vector3d(1.0, 0.0, 0.0)}, Eigen::Vector3d(3.14159265358979, 1, 2), pred);
  EXPECT_NEAR(pred.at<cv::Vec3f>(0, 1)[0], 1.0 + (0.5 * 0.2 + 2.0 * 1.0), 1e-5);
  EXPECT_NEAR(pred.at<cv::Vec3f>(0, 0)[2], 1.0 + (0.5 * 0.6) * 2 / 3.14159265358979, 1e-5);
  // A fit without the stray model gives none (neither forced on nor decided: --stray-light off).
  fo.stray_light = false;
  fo.stray_light_auto = false;
  svbrdf::fitSession(s, fo);
  EXPECT_FALSE(s.readResultJson("svbrdf/fit")["options"].contains("stray_light"));
  eval::FitEvaluationOptions none;
  eval::strayFromFit(s, svbrdf::loadSvbrdf(s), none);
  EXPECT_TRUE(none.stray_rgb.empty());
}

// Clipped highlights: a pixel whose largest channel reaches the level leaves the mask; the base
// mask is kept; no level, no change. With levels, the evaluation reports the unclipped metrics too.
TEST(FitEvaluation, UnclippedMaskAndMetrics) {
  cv::Mat img(2, 2, CV_32FC3, cv::Scalar(1, 2, 3));
  img.at<cv::Vec3f>(0, 1) = cv::Vec3f(1, 9, 3);
  cv::Mat base(2, 2, CV_8UC1, cv::Scalar(255));
  base.at<uint8_t>(1, 1) = 0;
  const cv::Mat m = eval::unclippedMask(img, 5.0, base);
  EXPECT_EQ(m.at<uint8_t>(0, 0), 255);
  EXPECT_EQ(m.at<uint8_t>(0, 1), 0);
  EXPECT_EQ(m.at<uint8_t>(1, 1), 0);
  EXPECT_EQ(cv::countNonZero(eval::unclippedMask(img, 0.0)), 4);
  const Session s = Session::open(fixture().dir / "s3", Session::Mode::ReadOnly);
  const svbrdf::Svbrdf fit = svbrdf::loadSvbrdf(s);
  const auto src = svbrdf::openSessionSource(s);
  eval::FitEvaluationOptions o;
  o.saturation_per_light = svbrdf::sessionSaturationLevels(s, *src);
  const auto& bases = fit.bases;
  const eval::FitEvaluation e = eval::evaluateRendering(
      *src, s.rig(), fit.weights, fit.normals, fit.K(),
      [&](int k, const Eigen::Vector3d& n, const Eigen::Vector3d& v, const Eigen::Vector3d& i) {
        return svbrdf::evalBasis(bases[size_t(k)], n, v, i);
      },
      eval::heldoutConditions(s), o);
  EXPECT_EQ(e.heldout_unclipped.images, e.heldout.images);
  EXPECT_GT(e.heldout_unclipped.psnr, 0.0);
  o.saturation_per_light.pop_back();
  EXPECT_THROW(eval::evaluateRendering(*src, s.rig(), fit.weights, fit.normals, fit.K(),
                                       [&](int k, const Eigen::Vector3d& n, const Eigen::Vector3d& v,
                                           const Eigen::Vector3d& i) { return svbrdf::evalBasis(bases[size_t(k)], n, v, i); },
                                       eval::heldoutConditions(s), o),
               InputError);
}
