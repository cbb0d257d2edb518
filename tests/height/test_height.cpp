// Normal integration: exactness of the DCT Poisson solver, analytic surfaces, BNI at discontinuities,
// masks, bad normals, and the session step.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "core/height/height.hpp"
#include "core/height/height_session.hpp"
#include "core/height/poisson_solver.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::height;
namespace fs = std::filesystem;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Analytic surface (µm) on a W x H grid of pitch `pitch`, and its exact normals.
void analytic(int W, int H, double pitch, cv::Mat& z, cv::Mat& n) {
  z.create(H, W, CV_32F);
  n.create(H, W, CV_32FC3);
  const double A = 6.0, L = W * pitch * 0.7;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const double x = (c + 0.5 - W / 2.0) * pitch, y = (H / 2.0 - r - 0.5) * pitch;
      const double h = A * std::sin(2 * kPi * x / L) * std::cos(2 * kPi * y / L) + 0.002 * x * x - 0.05 * y;
      const double hx = A * 2 * kPi / L * std::cos(2 * kPi * x / L) * std::cos(2 * kPi * y / L) + 0.004 * x;
      const double hy = -A * 2 * kPi / L * std::sin(2 * kPi * x / L) * std::sin(2 * kPi * y / L) - 0.05;
      z.at<float>(r, c) = static_cast<float>(h);
      Eigen::Vector3d v(-hx, -hy, 1.0);
      v.normalize();
      n.at<cv::Vec3f>(r, c) = cv::Vec3f(float(v.x()), float(v.y()), float(v.z()));
    }
}

double rmsAfterOffset(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask = cv::Mat()) {
  cv::Mat d = a - b;
  const double m = cv::mean(d, mask.empty() ? cv::noArray() : mask)[0];
  d -= m;
  cv::Mat d2 = d.mul(d);
  return std::sqrt(cv::mean(d2, mask.empty() ? cv::noArray() : mask)[0]);
}

double range(const cv::Mat& z, const cv::Mat& mask = cv::Mat()) {
  double lo, hi;
  if (mask.empty()) cv::minMaxLoc(z, &lo, &hi);
  else cv::minMaxLoc(z, &lo, &hi, nullptr, nullptr, mask);
  return hi - lo;
}

// Dense least-squares reference for the same link equations as poissonDct.
cv::Mat denseReference(const cv::Mat& p, const cv::Mat& q) {
  const int H = p.rows, W = p.cols, n = H * W;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n + 1, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * n + 1);
  int row = 0;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const int i = r * W + c;
      if (c + 1 < W) { A(row, i + 1) = 1; A(row, i) = -1; b[row++] = 0.5 * (p.at<float>(r, c) + p.at<float>(r, c + 1)); }
      if (r + 1 < H) { A(row, i + W) = 1; A(row, i) = -1; b[row++] = 0.5 * (q.at<float>(r, c) + q.at<float>(r + 1, c)); }
    }
  A.row(row).setConstant(1.0);  // zero mean gauge
  b[row++] = 0;
  const Eigen::VectorXd z = A.topRows(row).colPivHouseholderQr().solve(b.head(row));
  cv::Mat out(H, W, CV_32F);
  for (int i = 0; i < n; ++i) out.at<float>(i / W, i % W) = float(z[i]);
  return out;
}

// Dense least squares of the masked problem the weighted solver solves with uniform weights: one
// equation per link between two mask pixels (target the mean of their gradients), gauge: zero mean
// inside the mask. Outside pixels are 0.
cv::Mat denseMaskedReference(const cv::Mat& p, const cv::Mat& q, const cv::Mat& mask) {
  const int H = p.rows, W = p.cols, n = H * W;
  auto in = [&](int r, int c) { return mask.at<uint8_t>(r, c) != 0; };
  std::vector<int> idx(static_cast<size_t>(n), -1);
  int m = 0;
  for (int i = 0; i < n; ++i)
    if (in(i / W, i % W)) idx[static_cast<size_t>(i)] = m++;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n + 1, m);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * n + 1);
  int row = 0;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      if (!in(r, c)) continue;
      const int i = idx[static_cast<size_t>(r * W + c)];
      if (c + 1 < W && in(r, c + 1)) { A(row, idx[static_cast<size_t>(r * W + c + 1)]) = 1; A(row, i) = -1; b[row++] = 0.5 * (p.at<float>(r, c) + p.at<float>(r, c + 1)); }
      if (r + 1 < H && in(r + 1, c)) { A(row, idx[static_cast<size_t>((r + 1) * W + c)]) = 1; A(row, i) = -1; b[row++] = 0.5 * (q.at<float>(r, c) + q.at<float>(r + 1, c)); }
    }
  A.row(row).setConstant(1.0);
  b[row++] = 0;
  const Eigen::VectorXd z = A.topRows(row).colPivHouseholderQr().solve(b.head(row));
  cv::Mat out(H, W, CV_32F, cv::Scalar(0));
  for (int i = 0; i < n; ++i)
    if (idx[static_cast<size_t>(i)] >= 0) out.at<float>(i / W, i % W) = float(z[idx[static_cast<size_t>(i)]]);
  return out;
}

struct TempDir {
  TempDir() {
    path = fs::temp_directory_path() / ("md_height_" + std::to_string(std::random_device{}()));
    fs::create_directories(path);
  }
  ~TempDir() { std::error_code ec; fs::remove_all(path, ec); }
  fs::path path;
};
}  // namespace

TEST(PoissonDct, MatchesDenseLeastSquaresEvenAndOddSizes) {
  std::mt19937 rng(3);
  std::normal_distribution<float> nd(0.f, 1.f);
  for (auto [W, H] : {std::pair{12, 10}, std::pair{11, 9}, std::pair{1, 7}, std::pair{8, 1}}) {
    cv::Mat p(H, W, CV_32F), q(H, W, CV_32F);
    for (int i = 0; i < H * W; ++i) { p.at<float>(i / W, i % W) = nd(rng); q.at<float>(i / W, i % W) = nd(rng); }
    const cv::Mat z = poissonDct(p, q);
    const cv::Mat ref = denseReference(p, q);
    EXPECT_LT(cv::norm(z, ref, cv::NORM_INF), 2e-4) << W << "x" << H;
  }
}

// The DCT the solver uses (FFTW's where built in) is the orthonormal DCT-II: equal to the explicit
// basis sum, and its inverse undoes it, for even and odd lengths, and the solve agrees with the
// one transformed by OpenCV's cv::dct.
TEST(PoissonDct, RowTransformIsTheOrthonormalDctII) {
  for (int n : {2, 7, 48, 101, 242}) {
    cv::Mat m(3, n, CV_32F);
    cv::randu(m, -1, 1);
    cv::Mat t = m.clone();
    md::height::detail::dctRowsInPlace(t, false);
    for (int r = 0; r < m.rows; ++r)
      for (int k = 0; k < n; ++k) {
        double sum = 0;
        for (int j = 0; j < n; ++j) sum += m.at<float>(r, j) * std::cos(M_PI * k * (2 * j + 1) / (2.0 * n));
        const double expected = (k == 0 ? std::sqrt(1.0 / n) : std::sqrt(2.0 / n)) * sum;
        ASSERT_NEAR(t.at<float>(r, k), expected, 2e-5 * std::sqrt(double(n))) << "n " << n << " k " << k;
      }
    md::height::detail::dctRowsInPlace(t, true);
    EXPECT_LT(cv::norm(t, m, cv::NORM_INF), 1e-5) << "n " << n;
  }
  cv::Mat f(64, 90, CV_32F);
  cv::randu(f, -1, 1);
  f -= cv::mean(f)[0];
  cv::Mat a = f.clone(), b = f.clone();
  md::height::detail::NeumannPoissonSolver(64, 90).solveInPlace(a);
  md::height::detail::NeumannPoissonSolver(64, 90, true).solveInPlace(b);
  EXPECT_LT(cv::norm(a, b, cv::NORM_INF), 1e-4 * cv::norm(b, cv::NORM_INF));
}

TEST(PoissonDct, PlaneIsExact) {
  cv::Mat p(40, 64, CV_32F, cv::Scalar(0.3)), q(40, 64, CV_32F, cv::Scalar(-0.7));
  const cv::Mat z = poissonDct(p, q);
  for (int r = 0; r < 40; ++r)
    for (int c = 1; c < 64; ++c) ASSERT_NEAR(z.at<float>(r, c) - z.at<float>(r, c - 1), 0.3, 1e-4);
  for (int r = 1; r < 40; ++r) ASSERT_NEAR(z.at<float>(r, 5) - z.at<float>(r - 1, 5), -0.7, 1e-4);
}

TEST(Integrate, DctRecoversAnalyticSurfaceWithinOnePercent) {
  cv::Mat z, n;
  analytic(64, 64, 0.62, z, n);
  IntegrateOptions o;
  o.pitch_um = 0.62;
  IntegrateReport rep;
  const cv::Mat h = integrateNormals(n, o, &rep);
  const double err = rmsAfterOffset(h, z), rg = range(z);
  EXPECT_LT(err / rg, 0.01) << "rms " << err << " range " << rg;
  EXPECT_NEAR(rep.relief_um, rg, 0.05 * rg);
  EXPECT_EQ(rep.bad_normals, 0);
}

TEST(Integrate, BniAlsoRecoversSmoothSurface) {
  cv::Mat z, n;
  analytic(64, 48, 0.62, z, n);
  IntegrateOptions o;
  o.method = Method::Bni;
  const cv::Mat h = integrateNormals(n, o);
  EXPECT_LT(rmsAfterOffset(h, z) / range(z), 0.01);
}

TEST(Integrate, BniKeepsStepEdgeSharperThanDct) {
  // Left half flat; right half a plane rising along y: the height jump at the border varies along
  // the edge, so the gradient field is not integrable across it. A continuous solution (DCT) bends
  // both sides near the edge; BNI should cut the links there and keep both planes flat.
  const int W = 64, H = 64;
  const double pitch = 1.0;
  cv::Mat n(H, W, CV_32FC3);
  Eigen::Vector3d right(0, -0.5, 1.0);  // dz/dy = 0.5 -> n ∝ (0, -0.5, 1)
  right.normalize();
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c)
      n.at<cv::Vec3f>(r, c) = c < W / 2 ? cv::Vec3f(0, 0, 1) : cv::Vec3f(0, float(right.y()), float(right.z()));
  auto planeResidual = [&](const cv::Mat& h, int c0, int c1) {
    // RMS deviation of h over columns [c0, c1) from the true plane of that side (up to an offset)
    cv::Mat truth(H, c1 - c0, CV_32F);
    for (int r = 0; r < H; ++r)
      for (int c = c0; c < c1; ++c) truth.at<float>(r, c - c0) = c < W / 2 ? 0.f : float(0.5 * (H - r));
    return rmsAfterOffset(h.colRange(c0, c1), truth);
  };
  IntegrateOptions o;
  o.pitch_um = pitch;
  const cv::Mat hd = integrateNormals(n, o);
  o.method = Method::Bni;
  IntegrateReport rep;
  const cv::Mat hb = integrateNormals(n, o, &rep);
  const double dctL = planeResidual(hd, 0, W / 2), dctR = planeResidual(hd, W / 2, W);
  const double bniL = planeResidual(hb, 0, W / 2), bniR = planeResidual(hb, W / 2, W);
  EXPECT_GT(dctL, 1.0);  // the continuous solution is visibly bent
  EXPECT_LT(bniL, 0.2 * dctL) << "bni " << bniL << " dct " << dctL;
  EXPECT_LT(bniR, 0.2 * dctR) << "bni " << bniR << " dct " << dctR;
  EXPECT_GE(rep.iterations, 2);
}

TEST(Integrate, MaskIgnoresGarbageOutside) {
  cv::Mat z, n;
  analytic(64, 64, 0.62, z, n);
  cv::Mat mask(64, 64, CV_8U, cv::Scalar(0));
  cv::circle(mask, {32, 32}, 24, cv::Scalar(255), -1);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c)
      if (!mask.at<uint8_t>(r, c)) {
        cv::Vec3f v(u(rng), u(rng), 0.2f + std::abs(u(rng)));
        n.at<cv::Vec3f>(r, c) = v / cv::norm(v);
      }
  IntegrateOptions o;
  o.mask = mask;
  IntegrateReport rep;
  const cv::Mat h = integrateNormals(n, o, &rep);
  EXPECT_LT(rmsAfterOffset(h, z, mask) / range(z, mask), 0.01) << "cg iterations " << rep.cg_iterations;
  cv::Mat outside;
  h.copyTo(outside, mask == 0);
  EXPECT_EQ(cv::countNonZero(outside != 0), 0) << "outside the mask heights are 0";
  // Without the mask the garbage leaks in.
  o.mask = cv::Mat();
  const cv::Mat hu = integrateNormals(n, o);
  EXPECT_GT(rmsAfterOffset(hu, z, mask), 3 * rmsAfterOffset(h, z, mask));
}

TEST(Integrate, BadNormalsAreCountedNotFatal) {
  cv::Mat n(16, 16, CV_32FC3, cv::Scalar(0, 0, 1));
  n.at<cv::Vec3f>(3, 4) = cv::Vec3f(std::nanf(""), 0, 1);
  n.at<cv::Vec3f>(5, 5) = cv::Vec3f(0, 1, -0.5f);
  IntegrateReport rep;
  const cv::Mat h = integrateNormals(n, IntegrateOptions{}, &rep);
  EXPECT_EQ(rep.bad_normals, 2);
  EXPECT_TRUE(cv::checkRange(h));
  IntegrateOptions bad;
  bad.pitch_um = -1;
  EXPECT_THROW(integrateNormals(n, bad), InputError);
  EXPECT_THROW(parseMethod("fft"), InputError);
  cv::Mat one(4, 4, CV_32F);
  EXPECT_THROW(integrateNormals(one, IntegrateOptions{}), InputError);
}

TEST(Integrate, MaskedDctMatchesDenseLeastSquaresOnPaddedWidth) {
  // Width 98: the CG preconditioner runs on a grid padded to 100 columns, so this checks that the
  // matrix-free weighted solver (its links, right-hand side and pinned pixels) converges to the
  // exact masked least squares. Rough (non-integrable) gradients and a disc mask: the DCT
  // preconditioner knows nothing of the mask, so CG needs many iterations here (at the default
  // 200 the error is still ~0.03 px); they are allowed so the comparison can be tight.
  const int W = 98, H = 40;
  std::mt19937 rng(7);
  std::normal_distribution<float> nd(0.f, 1.f);
  cv::Mat p(H, W, CV_32F), q(H, W, CV_32F);
  for (int i = 0; i < H * W; ++i) { p.at<float>(i / W, i % W) = nd(rng); q.at<float>(i / W, i % W) = nd(rng); }
  cv::Mat mask(H, W, CV_8U, cv::Scalar(0));
  cv::circle(mask, {49, 20}, 17, cv::Scalar(255), -1);
  // Normals whose gradients are p, q (no clamping: |p|, |q| < 50).
  cv::Mat n(H, W, CV_32FC3);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      Eigen::Vector3d v(-p.at<float>(r, c), q.at<float>(r, c), 1.0);
      v.normalize();
      n.at<cv::Vec3f>(r, c) = cv::Vec3f(float(v.x()), float(v.y()), float(v.z()));
    }
  cv::Mat pn, qn;
  gradientsFromNormals(n, 50, pn, qn);
  IntegrateOptions o;
  o.pitch_um = 1.0;
  o.mask = mask;
  o.cg_tolerance = 1e-6;
  o.cg_iterations = 3000;
  IntegrateReport rep;
  const cv::Mat h = integrateNormals(n, o, &rep);
  const cv::Mat ref = denseMaskedReference(pn, qn, mask);
  cv::Mat d = h - ref;
  d -= cv::mean(d, mask)[0];
  d.setTo(0, mask == 0);
  EXPECT_LT(cv::norm(d, cv::NORM_INF), 2e-3) << "cg iterations " << rep.cg_iterations;
  EXPECT_GT(rep.cg_iterations, 0);
}

TEST(Integrate, BniOnPaddedOddSizedGridRecoversSmoothSurface) {
  cv::Mat z, n;
  analytic(98, 37, 0.62, z, n);  // preconditioner padded to 100 columns; odd height
  IntegrateOptions o;
  o.method = Method::Bni;
  IntegrateReport rep;
  const cv::Mat h = integrateNormals(n, o, &rep);
  EXPECT_LT(rmsAfterOffset(h, z) / range(z), 0.01);
  EXPECT_GE(rep.iterations, 1);
}

TEST(Integrate, ResultDoesNotDependOnThreadCount) {
  // The solvers split work over a fixed number of row pieces and add partial sums in order, so
  // one thread and several give the same heights (bit for bit).
  cv::Mat z, n;
  analytic(96, 80, 0.62, z, n);
  cv::Mat mask(80, 96, CV_8U, cv::Scalar(255));
  cv::circle(mask, {20, 20}, 12, cv::Scalar(0), -1);
  const int threads = cv::getNumThreads();
  for (Method m : {Method::Dct, Method::Bni}) {
    IntegrateOptions o;
    o.method = m;
    o.mask = mask;
    cv::setNumThreads(1);
    const cv::Mat one = integrateNormals(n, o);
    cv::setNumThreads(4);
    const cv::Mat four = integrateNormals(n, o);
    cv::setNumThreads(threads);
    EXPECT_EQ(cv::norm(one, four, cv::NORM_INF), 0.0) << methodName(m);
  }
}

TEST(IntegrateSession, FromGroundTruthWritesHeightPreviewAndHistory) {
  TempDir tmp;
  Rig rig;
  rig.lights = defaultDomeLayout();
  rig.camera.width = 48;
  rig.camera.height = 32;
  CapturePlan plan;
  LightCondition c;
  c.id = "L000";
  c.kind = ConditionKind::Point;
  c.led = 0;
  plan.conditions.push_back(c);
  Session s = Session::create(tmp.path / "S", rig, plan);
  cv::Mat z, n;
  analytic(48, 32, rig.camera.pixel_pitch_um, z, n);
  fs::create_directories(s.groundTruthDir());
  writeExr(s.groundTruthDir() / "normals.exr", n, ExrWriteOptions{.half = false});
  SessionIntegrateOptions so;
  so.from_ground_truth = true;
  EXPECT_THROW(integrateSession(s, SessionIntegrateOptions{}), InputError);  // no results/normals.exr yet
  integrateSession(s, so);
  const cv::Mat h = s.readResultExr("height_um");
  EXPECT_LT(rmsAfterOffset(h, z) / range(z), 0.01);
  const cv::Mat prev = readImageAnyDepth(s.resultsDir() / "height_preview.png");
  EXPECT_EQ(prev.depth(), CV_16U);
  EXPECT_EQ(s.history().back().step, "integrate");
  // A mask of the wrong size is a clear input error.
  writePng8(s.resultsDir() / "mask.png", cv::Mat(10, 10, CV_8U, cv::Scalar(255)));
  EXPECT_THROW(integrateSession(s, so), InputError);
}

TEST(HeightError, RemovesOffsetAndReportsPercentOfRelief) {
  cv::Mat gt(8, 8, CV_32F), h(8, 8, CV_32F);
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 8; ++c) {
      gt.at<float>(r, c) = float(c);  // relief 7 µm
      h.at<float>(r, c) = float(c) + 100.f + ((r + c) % 2 ? 0.07f : -0.07f);
    }
  const HeightError e = heightError(h, gt);
  EXPECT_NEAR(e.offset_um, 100.0, 1e-4);
  EXPECT_NEAR(e.rms_um, 0.07, 1e-5);
  EXPECT_NEAR(e.relief_um, 7.0, 1e-6);
  EXPECT_NEAR(e.rms_percent, 1.0, 1e-3);
  EXPECT_EQ(e.pixels, 64);
  cv::Mat mask(8, 8, CV_8U, cv::Scalar(0));
  mask.colRange(0, 4).setTo(255);
  EXPECT_NEAR(heightError(h, gt, mask).relief_um, 3.0, 1e-6);
  EXPECT_THROW(heightError(h, gt.colRange(0, 4).clone()), InputError);
}
