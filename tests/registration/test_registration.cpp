// Registration: synthetic textures moved by known sub-pixel shifts and rotations, time interpolation
// across a session, and the ImageSource's inverse warp.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/registration/registration.hpp"
#include "core/sim/simulate.hpp"
#include "core/util/json_util.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace fs = std::filesystem;
using namespace md;
using namespace md::reg;

namespace {

// A broadband positive texture that moves exactly: isotropic Gaussian blobs (sigma 0.8..5 px, amplitudes
// spanning three decades) on a constant floor. Under a rigid motion only the blob centres move, so a
// moved copy is rendered exactly, without resampling.
struct Texture {
  struct Blob { double x, y, sigma, a; };
  std::vector<Blob> blobs;
  explicit Texture(unsigned seed, double minSigma = 0.8, int extent = 320) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(0, 1);
    const int count = extent * extent / 25;
    for (int k = 0; k < count; ++k)
      blobs.push_back({-40 + (extent + 80) * U(rng), -40 + (extent + 80) * U(rng), minSigma + (5.0 - minSigma) * U(rng),
                       10.0 * std::pow(1000.0, U(rng))});
  }
};

// The frame that sees reference point q at T(q). RGB, optional multiplicative noise.
cv::Mat render(const Texture& tex, cv::Size size, const RigidTransform& t, double noiseRel, unsigned seed) {
  const cv::Mat A = toAffine(t, size);
  cv::Mat g(size, CV_64F, cv::Scalar(50.0));
  for (const auto& b : tex.blobs) {
    const double cx = A.at<double>(0, 0) * b.x + A.at<double>(0, 1) * b.y + A.at<double>(0, 2);
    const double cy = A.at<double>(1, 0) * b.x + A.at<double>(1, 1) * b.y + A.at<double>(1, 2);
    const int r = int(std::ceil(4 * b.sigma));
    const int x0 = std::max(0, int(cx) - r), x1 = std::min(size.width - 1, int(cx) + r);
    const int y0 = std::max(0, int(cy) - r), y1 = std::min(size.height - 1, int(cy) + r);
    const double k = -0.5 / (b.sigma * b.sigma);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) g.at<double>(y, x) += b.a * std::exp(k * ((x - cx) * (x - cx) + (y - cy) * (y - cy)));
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0, 1);
  cv::Mat img(size, CV_32FC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      for (int c = 0; c < 3; ++c)
        img.at<cv::Vec3f>(y, x)[c] = float(g.at<double>(y, x) * (0.8 + 0.2 * c) * (1.0 + noiseRel * N(rng)));
  return img;
}

}  // namespace

TEST(RigidTransform, AffineInverseAndConvention) {
  const cv::Size sz(101, 81);
  const RigidTransform t{3.5, -2.25, 4.0};
  const cv::Mat A = toAffine(t, sz);
  // The centre moves by exactly (dx, dy).
  EXPECT_NEAR(A.at<double>(0, 0) * 50 + A.at<double>(0, 1) * 40 + A.at<double>(0, 2), 53.5, 1e-12);
  EXPECT_NEAR(A.at<double>(1, 0) * 50 + A.at<double>(1, 1) * 40 + A.at<double>(1, 2), 37.75, 1e-12);
  // Counter-clockwise on screen: a point to the right of the centre moves up (smaller row).
  const double y = A.at<double>(1, 0) * 60 + A.at<double>(1, 1) * 40 + A.at<double>(1, 2);
  EXPECT_LT(y, 37.75);
  // inverse ∘ t = identity.
  const cv::Mat B = toAffine(inverse(t), sz);
  for (auto [px, py] : {std::pair{0.0, 0.0}, std::pair{100.0, 7.0}, std::pair{33.0, 80.0}}) {
    const double fx = A.at<double>(0, 0) * px + A.at<double>(0, 1) * py + A.at<double>(0, 2);
    const double fy = A.at<double>(1, 0) * px + A.at<double>(1, 1) * py + A.at<double>(1, 2);
    EXPECT_NEAR(B.at<double>(0, 0) * fx + B.at<double>(0, 1) * fy + B.at<double>(0, 2), px, 1e-9);
    EXPECT_NEAR(B.at<double>(1, 0) * fx + B.at<double>(1, 1) * fy + B.at<double>(1, 2), py, 1e-9);
  }
  const RigidTransform m = interpolate({0, 0, 0}, 10, {4, -2, 1}, 20, 12.5);
  EXPECT_NEAR(m.dx_px, 1.0, 1e-12);
  EXPECT_NEAR(m.dy_px, -0.5, 1e-12);
  EXPECT_NEAR(m.rotation_deg, 0.25, 1e-12);
}

TEST(DriftInterpolation, LinearAndCubicThroughAnchors) {
  // Smooth drift x(t) = 10 sin(t / 40): anchors every 20 s.
  std::vector<std::pair<double, RigidTransform>> anchors;
  for (double t = 0; t <= 200; t += 20) anchors.push_back({t, {10 * std::sin(t / 40), -5 * std::cos(t / 40), 0.01 * t}});
  double errLin = 0, errCub = 0;
  for (double t = 1; t < 200; t += 3) {
    const double truth = 10 * std::sin(t / 40);
    errLin = std::max(errLin, std::abs(interpolateDrift(anchors, t, DriftInterpolation::Linear).dx_px - truth));
    errCub = std::max(errCub, std::abs(interpolateDrift(anchors, t, DriftInterpolation::Cubic).dx_px - truth));
    // Rotation is linear in t: both are exact.
    EXPECT_NEAR(interpolateDrift(anchors, t, DriftInterpolation::Cubic).rotation_deg, 0.01 * t, 1e-9);
  }
  EXPECT_LT(errCub, 0.25 * errLin);
  EXPECT_LT(errCub, 0.1);  // linear: 0.31 px (h² x'' / 8)
  // At anchors both are exact; outside they hold the end values.
  EXPECT_NEAR(interpolateDrift(anchors, 60, DriftInterpolation::Cubic).dx_px, 10 * std::sin(1.5), 1e-12);
  EXPECT_NEAR(interpolateDrift(anchors, -5, DriftInterpolation::Cubic).dy_px, -5, 1e-12);
  EXPECT_NEAR(interpolateDrift(anchors, 500, DriftInterpolation::Linear).dx_px, 10 * std::sin(5.0), 1e-12);
  // Two anchors: the cubic is the straight line.
  const std::vector<std::pair<double, RigidTransform>> two{{0, {0, 0, 0}}, {10, {4, -2, 1}}};
  EXPECT_NEAR(interpolateDrift(two, 2.5, DriftInterpolation::Cubic).dx_px, 1.0, 1e-12);
  EXPECT_TRUE(interpolateDrift({}, 3, DriftInterpolation::Cubic).dx_px == 0);
}

struct ShiftCase { int size; double dx, dy, rot; };

namespace {
// Largest displacement error over the image corners (px) between two transforms: the rotation error
// counts by how far it moves the field's corners, as in the evaluator (docs/metrics.md).
double cornerError(const RigidTransform& est, const RigidTransform& truth, cv::Size size) {
  const cv::Mat E = toAffine(est, size), T = toAffine(truth, size);
  double worst = 0;
  for (int k = 0; k < 4; ++k) {
    const double x = (k & 1) ? size.width - 1 : 0, y = (k & 2) ? size.height - 1 : 0;
    const cv::Mat p = (cv::Mat_<double>(3, 1) << x, y, 1);
    worst = std::max(worst, cv::norm(E * p - T * p));
  }
  return worst;
}
const char* name(IntensityTransform t) { return t == IntensityTransform::Log ? "log" : "linear"; }
}  // namespace

class RegisterImagesTest : public ::testing::TestWithParam<ShiftCase> {};

// Both intensity transforms on well-sampled blobs (which move exactly, without resampling): every
// corner of the field within 0.05 px of where the true motion puts it (half the 0.1 px).
TEST_P(RegisterImagesTest, RecoversSubPixelShiftAndRotation) {
  const ShiftCase c = GetParam();
  if (std::getenv("MD_TEST_DEBUG")) {
    md::log::setThreshold(md::log::Level::Debug);
    md::log::addSink([](md::log::Level, const std::string& m, const std::string& msg) { std::fprintf(stderr, "%s: %s\n", m.c_str(), msg.c_str()); });
  }
  const Texture tex(7);
  const cv::Size sz(c.size, c.size);
  const cv::Mat ref = render(tex, sz, {}, 0.01, 1);
  const RigidTransform truth{c.dx, c.dy, c.rot};
  const cv::Mat frame = render(tex, sz, truth, 0.01, 2);
  for (IntensityTransform tf : {IntensityTransform::Linear, IntensityTransform::Log}) {
    SCOPED_TRACE(name(tf));
    RegistrationOptions opt;
    opt.intensity = tf;
    double ecc = 0;
    const RigidTransform est = registerImages(ref, frame, opt, &ecc);
    EXPECT_NEAR(est.dx_px, c.dx, 0.05);
    EXPECT_NEAR(est.dy_px, c.dy, 0.05);
    EXPECT_LT(cornerError(est, truth, sz), 0.05) << "rotation " << est.rotation_deg << " deg, true " << c.rot;
    EXPECT_GT(ecc, 0.9);
  }
}

INSTANTIATE_TEST_SUITE_P(Synthetic, RegisterImagesTest,
                         ::testing::Values(ShiftCase{64, 2.37, -1.81, 0}, ShiftCase{64, -6.6, 4.25, 0.7},
                                           ShiftCase{128, 11.43, -7.62, 0}, ShiftCase{128, -3.1, 9.7, 2.5},
                                           ShiftCase{256, 15.0, -0.35, 0}, ShiftCase{256, -12.27, 8.91, -4.0}));

// What the simulator does to a drifted frame: a pixel-sharp image (isolated bright glints, hard-edged
// dark shadows, as a point-sampled render of a relief has) resampled at a sub-pixel offset with a
// Lanczos kernel, negative ringing clipped. The result is not an exact shift next to the sharp
// features, least of all in the dark pixels beside the glints; the default (linear) estimate must
// still be unbiased across the fractional offsets. (On this image the log transform is biased by
// up to 0.3 px: the cause of the simulated coin's 0.16 px anchor error, docs/hdr-and-registration.md.)
TEST(RegisterImages, PixelSharpImageResampledAtSubPixelOffsets) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  const int n = 160, b = 16;
  cv::Mat src(n, n, CV_32FC3);
  const Texture tex(9, 1.5, n);
  const cv::Mat smooth = render(tex, cv::Size(n, n), {}, 0, 1);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      double v = 0.05 * smooth.at<cv::Vec3f>(y, x)[0];
      if (((x / 9) + (y / 13)) % 3 == 0) v *= 0.02;   // hard-edged shadows
      if (U(rng) < 0.02) v += 2000 * U(rng);          // one-pixel glints
      src.at<cv::Vec3f>(y, x) = cv::Vec3f(float(v), float(0.9 * v), float(0.8 * v));
    }
  const cv::Rect inner(b, b, n - 2 * b, n - 2 * b);
  const cv::Mat ref = src(inner).clone();
  RegistrationOptions opt;
  opt.estimate_rotation = false;
  double worst = 0;
  for (double f = 0.1; f < 0.95; f += 0.2) {
    const RigidTransform truth{f, -0.7 * f, 0};
    cv::Mat frame;  // frame(T(p)) = src(p), as the simulator's warpToFrame
    cv::warpAffine(src, frame, toAffine(truth, src.size()), src.size(), cv::INTER_LANCZOS4, cv::BORDER_REFLECT);
    cv::max(frame, 0.0, frame);
    const RigidTransform est = registerImages(ref, frame(inner).clone(), opt);
    worst = std::max(worst, std::hypot(est.dx_px - truth.dx_px, est.dy_px - truth.dy_px));
  }
  EXPECT_LT(worst, 0.05);
}

TEST(RegisterImages, TranslationOnlyMode) {
  const Texture tex(3);
  const cv::Size sz(96, 96);
  const cv::Mat ref = render(tex, sz, {}, 0.01, 1), frame = render(tex, sz, {5.55, -2.2, 0}, 0.01, 2);
  RegistrationOptions opt;
  opt.estimate_rotation = false;
  const RigidTransform est = registerImages(ref, frame, opt);
  EXPECT_NEAR(est.dx_px, 5.55, 0.05);
  EXPECT_NEAR(est.dy_px, -2.2, 0.05);
  EXPECT_EQ(est.rotation_deg, 0.0);
}

TEST(RegisterImages, BadInput) {
  const cv::Mat a(64, 64, CV_32FC3, cv::Scalar::all(1)), b(64, 65, CV_32FC3, cv::Scalar::all(1));
  EXPECT_THROW(registerImages(a, b), InputError);
  EXPECT_THROW(registerImages(a, cv::Mat()), InputError);
  EXPECT_THROW(registerImages(cv::Mat(16, 16, CV_32FC3), cv::Mat(16, 16, CV_32FC3)), InputError);
  RegistrationOptions o;
  o.max_rotation_deg = 120;
  EXPECT_THROW(registerImages(a, a, o), InputError);
}

// ---- sessions ----
namespace {
struct TempDir {
  fs::path path;
  TempDir() {
    static int n = 0;
    path = fs::temp_directory_path() / ("md_reg_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

// Plan: ALLON_000 (t=0), L000 (t=25), L001 (t=75), ALLON_001 (t=100), L002 (t=150), ALLON_002 (t=200), L003 (t=250).
Session makeSession(const fs::path& dir, cv::Size sz) {
  Rig rig;
  rig.camera.width = sz.width;
  rig.camera.height = sz.height;
  for (int i = 0; i < 4; ++i) {
    Light l;
    l.id = i;
    l.position_mm = {10.0 * std::cos(i), 10.0 * std::sin(i), 30};
    rig.lights.push_back(l);
  }
  CapturePlan plan;
  auto add = [&](const std::string& id, ConditionKind k, int led, double t) {
    LightCondition c;
    c.id = id, c.kind = k, c.led = led, c.time_s = t;
    plan.conditions.push_back(c);
  };
  add("ALLON_000", ConditionKind::AllOn, -1, 0);
  add("L000", ConditionKind::Point, 0, 25);
  add("L001", ConditionKind::Point, 1, 75);
  add("ALLON_001", ConditionKind::AllOn, -1, 100);
  add("L002", ConditionKind::Point, 2, 150);
  add("ALLON_002", ConditionKind::AllOn, -1, 200);
  add("L003", ConditionKind::Point, 3, 250);
  return Session::create(dir / "S", rig, plan);
}
}  // namespace

TEST(RegisterSession, AnchorsOnAllOnFramesAndInterpolatesInTime) {
  TempDir tmp;
  const cv::Size sz(128, 128);
  Session s = makeSession(tmp.path, sz);
  const Texture tex(11);
  // Drift: linear 0 -> (6, -3, 0.4°) at t = 100, then -> (9, 2, 0.6°) at t = 200.
  auto drift = [](double t) -> RigidTransform {
    if (t <= 100) return {0.06 * t, -0.03 * t, 0.004 * t};
    const double u = (t - 100) / 100;
    return {6 + 3 * u, -3 + 5 * u, 0.4 + 0.2 * u};
  };
  for (const auto& c : s.plan().conditions) {
    const RigidTransform d = drift(std::min(c.time_s, 200.0));
    // Point-light frames: same texture, different brightness (the registration never uses them).
    const double gain = c.kind == ConditionKind::AllOn ? 1.0 : 0.3 + 0.1 * c.led;
    // The HDR time attribute differs from the plan's for L001: the attribute wins.
    const double t = c.id == "L001" ? 50.0 : c.time_s;
    s.writeHdr({c.id, {1000}, t, 60, 0}, render(tex, sz, d, 0.005, unsigned(c.time_s) + 3) * gain, false);
  }
  int calls = 0;
  RegistrationOptions ro;
  ro.interpolation = DriftInterpolation::Linear;  // the drift above is piecewise linear
  const Registration r = registerSession(s, ro, [&](double, const std::string&) { ++calls; });
  EXPECT_GT(calls, 2);
  EXPECT_EQ(r.reference, "ALLON_000");
  ASSERT_EQ(r.anchors.size(), 3u);
  ASSERT_EQ(r.conditions.size(), 7u);
  auto expectNear = [](const RigidTransform& a, const RigidTransform& b, const std::string& what) {
    EXPECT_NEAR(a.dx_px, b.dx_px, 0.05) << what;
    EXPECT_NEAR(a.dy_px, b.dy_px, 0.05) << what;
    EXPECT_NEAR(a.rotation_deg, b.rotation_deg, 0.02) << what;
  };
  expectNear(r.conditions.at("ALLON_000"), {}, "reference");
  expectNear(r.conditions.at("ALLON_001"), drift(100), "ALLON_001");
  expectNear(r.conditions.at("ALLON_002"), drift(200), "ALLON_002");
  expectNear(r.conditions.at("L000"), drift(25), "L000");
  expectNear(r.conditions.at("L001"), drift(50), "L001 (time from the HDR attribute)");
  expectNear(r.conditions.at("L002"), drift(150), "L002");
  expectNear(r.conditions.at("L003"), drift(200), "L003 after the last anchor: held");

  // Written to results/registration.json with a history entry, and read back.
  ASSERT_TRUE(s.hasResult("registration.json"));
  const auto back = loadRegistration(s);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->reference, "ALLON_000");
  EXPECT_NEAR(back->conditions.at("L002").dx_px, r.conditions.at("L002").dx_px, 1e-12);
  EXPECT_EQ(s.history().back().step, "register");

  // ImageSource: every condition read back aligns with the reference to < 0.1 px.
  const auto src = openImageSource(s);
  ASSERT_TRUE(src->registered());
  EXPECT_EQ(src->size(), sz);
  const cv::Mat ref = src->read("ALLON_000");
  // Compare on the interior (the borders are replicated).
  const cv::Rect inner(20, 20, 88, 88);
  for (const char* id : {"L000", "L002", "ALLON_002"}) {
    const cv::Mat reg = src->read(id);
    ASSERT_EQ(reg.type(), CV_32FC3);
    RegistrationOptions o;
    const RigidTransform residual = registerImages(ref(inner).clone(), reg(inner).clone(), o);
    EXPECT_LT(std::hypot(residual.dx_px, residual.dy_px), 0.1) << id;
    // Rotation as the displacement it causes at the crop's border.
    EXPECT_LT(std::abs(residual.rotation_deg) * std::numbers::pi / 180 * 44, 0.1) << id;
  }
  // ROI read equals the same region of the full read.
  const cv::Mat full = src->read("L002");
  const cv::Mat part = src->read("L002", cv::Rect(5, 70, 40, 30));
  // (equal up to OpenCV's 1/32 px resolution of the warp coordinates, which differ by the read offsets)
  EXPECT_LT(cv::norm(part, full(cv::Rect(5, 70, 40, 30)), cv::NORM_INF), 5e-3 * cv::norm(full, cv::NORM_INF));
  EXPECT_LT(cv::norm(part, full(cv::Rect(5, 70, 40, 30)), cv::NORM_L1) / double(part.total() * 3),
            1e-3 * cv::mean(full)[0]);
  EXPECT_THROW(src->read("L002", cv::Rect(100, 100, 40, 40)), InputError);
}

TEST(RegisterSession, ImageSourceShiftedFrameAlignsWithReference) {
  TempDir tmp;
  const cv::Size sz(96, 96);
  Session s = makeSession(tmp.path, sz);
  const Texture tex(5, 2.0);  // well-sampled blobs: pixel-wise comparison after bicubic resampling
  const RigidTransform shift{7.3, -4.6, 0};
  s.writeHdr({"ALLON_000", {1000}, 0, 0, 0}, render(tex, sz, {}, 0, 1), false);
  s.writeHdr({"L000", {1000}, 25, 0, 0}, render(tex, sz, shift, 0, 1), false);
  // Hand-written registration: the ImageSource must apply its inverse.
  Registration r;
  r.reference = "ALLON_000";
  r.conditions["ALLON_000"] = {};
  r.conditions["L000"] = shift;
  s.writeResultJson("registration", r.toJson());
  const auto src = openImageSource(s);
  const cv::Mat ref = render(tex, sz, {}, 0, 1);
  const cv::Mat aligned = src->read("L000");
  // Pixel-wise: interior equals the reference up to the bicubic interpolation error.
  const cv::Rect inner(12, 12, 72, 72);
  cv::Mat rel;
  cv::divide(aligned(inner) - ref(inner), ref(inner), rel);
  double mx;
  cv::Mat absRel = cv::abs(rel);
  cv::minMaxLoc(absRel.reshape(1), nullptr, &mx);
  EXPECT_LT(mx, 0.1);                       // steep flanks: bicubic + 1/32 px coordinate resolution
  EXPECT_LT(cv::mean(absRel)[0], 0.02);     // typical pixel (a 0.1 px misalignment gives ~5 % here)
  const RigidTransform residual = registerImages(ref(inner).clone(), aligned(inner).clone());
  EXPECT_LT(std::hypot(residual.dx_px, residual.dy_px), 0.1);
  // Without registration.json: pass-through.
  fs::remove(s.resultsDir() / "registration.json");
  const auto plain = openImageSource(s);
  EXPECT_FALSE(plain->registered());
  EXPECT_EQ(cv::norm(plain->read("L000"), s.readHdr("L000"), cv::NORM_INF), 0.0);
}

TEST(RegisterSession, NeedsAnAllOnImage) {
  TempDir tmp;
  Session s = makeSession(tmp.path, {64, 64});
  s.writeHdr({"L000", {1000}, 25, 0, 0}, cv::Mat(64, 64, CV_32FC3, cv::Scalar::all(5)), false);
  try {
    registerSession(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("all-on"), std::string::npos);
  }
  EXPECT_FALSE(s.hasResult("registration.json"));
}

TEST(RegisterSession, CorruptRegistrationFileIsReported) {
  TempDir tmp;
  Session s = makeSession(tmp.path, {64, 64});
  s.writeResultJson("registration", Json{{"reference", "ALLON_000"}, {"conditions", {{"L000", {{"dx_px", "x"}}}}}});
  try {
    openImageSource(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("registration.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("dx_px"), std::string::npos) << e.what();
  }
}

TEST(RegistrationError, MeasuresAgainstGroundTruthDrift) {
  const cv::Size sz(101, 101);
  Registration est;
  est.reference = "ALLON_000";
  est.conditions["ALLON_000"] = {};
  est.conditions["ALLON_001"] = {5.0, -2.0, 0.0};
  est.conditions["L000"] = {2.6, -1.0, 0.0};
  est.anchors["ALLON_000"] = {};
  est.anchors["ALLON_001"] = {10, {5.0, -2.0, 0.0}, 0.99};
  // Truth: the reference itself drifted by (1, 1); the frames by (1,1) more than the estimates say,
  // except L000, which is off by (0.3, -0.4) -> 0.5 px after removing the reference's drift.
  const Json drift = {{"conditions",
                       {{"ALLON_000", {{"dx_px", 1.0}, {"dy_px", 1.0}, {"rotation_deg", 0.0}}},
                        {"ALLON_001", {{"dx_px", 6.0}, {"dy_px", -1.0}, {"rotation_deg", 0.0}}},
                        {"L000", {{"dx_px", 3.9}, {"dy_px", -0.4}, {"rotation_deg", 0.0}}},
                        {"L999", {{"dx_px", 0.0}, {"dy_px", 0.0}}}}}};
  RegistrationError e = registrationError(est, JsonRef(drift, "drift.json"), sz);
  EXPECT_EQ(e.conditions, 3);
  EXPECT_EQ(e.anchors, 2);
  EXPECT_NEAR(e.anchors_rms_px, 0.0, 1e-9);
  EXPECT_NEAR(e.interpolated_rms_px, 0.5, 1e-9);
  EXPECT_NEAR(e.max_px, 0.5, 1e-9);
  EXPECT_EQ(e.worst, "L000");
  EXPECT_NEAR(e.rms_px, std::sqrt(0.25 / 3), 1e-9);
  // A rotation error of 0.1° about the centre: RMS displacement over the 9x9 grid spanning the field.
  Registration rot;
  rot.reference = "ALLON_000";
  rot.conditions["L000"] = {0, 0, 0.1};
  const Json d2 = {{"conditions", {{"L000", {{"dx_px", 0.0}, {"dy_px", 0.0}, {"rotation_deg", 0.0}}}}}};
  e = registrationError(rot, JsonRef(d2, "drift.json"), sz);
  double s2 = 0;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) s2 += std::pow(-50 + 12.5 * i, 2) + std::pow(-50 + 12.5 * j, 2);
  EXPECT_NEAR(e.rms_px, 0.1 * std::numbers::pi / 180 * std::sqrt(s2 / 81), 1e-6);
  EXPECT_THROW(registrationError(rot, JsonRef(Json::object(), "drift.json"), sz), InputError);
}

// End to end against the simulator's ground truth (ground_truth/drift.json): a 128² coin capture with
// 15 px of drift and 0.3° of rotation, 8 point lights, an all-on frame after every 10 conditions of the
// 374-LED plan (the simulated drift has 12 random-walk knots over the capture: with all-on frames this
// dense the time interpolation alone errs by about 0.03 px; after every 25 conditions, the plan's
// default, by about 0.5 px, docs/hdr-and-registration.md).
TEST(RegisterSession, SimulatedCaptureWithDriftMeetsTheTarget) {
  TempDir tmp;
  sim::SimOptions o;
  o.plan.sh_patterns = false;
  o.plan.all_on_every = 10;
  o.point_lights = 8;
  o.drift.max_px = 15;
  o.drift.max_rotation_deg = 0.3;
  sim::simulateSession(tmp.path / "S", "coin", 128, 3, o);
  Session s = Session::open(tmp.path / "S");
  const Registration r = registerSession(s);
  const Json drift = readJsonFile(s.groundTruthDir() / "drift.json");
  const RegistrationError e = registrationError(r, JsonRef(drift, "drift.json"), cv::Size(128, 128));
  std::printf("simulated coin 128²: anchors %d, RMS %.3f px (anchors %.3f, interpolated %.3f), max %.3f px, true drift %.1f px\n",
              e.anchors, e.rms_px, e.anchors_rms_px, e.interpolated_rms_px, e.max_px, e.true_max_shift_px);
  EXPECT_GT(e.true_max_shift_px, 14.0);
  EXPECT_LT(e.anchors_rms_px, 0.1);
  EXPECT_LT(e.rms_px, 0.1);
}
