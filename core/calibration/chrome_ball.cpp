#include "core/calibration/chrome_ball.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "core/util/error.hpp"

namespace md::calibration {
namespace {
constexpr double kPi = 3.14159265358979323846;

std::string fmt(double v, int prec = 1) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(prec) << v;
  return o.str();
}

double bilinear(const cv::Mat& m, double x, double y) {
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= m.cols || y0 + 1 >= m.rows) return std::numeric_limits<double>::quiet_NaN();
  const double fx = x - x0, fy = y - y0;
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y0 + 1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

struct CircleResidual {
  double x, y;
  template <typename T>
  bool operator()(const T* c, T* r) const {
    const T dx = T(x) - c[0], dy = T(y) - c[1];
    r[0] = ceres::sqrt(dx * dx + dy * dy + T(1e-12)) - c[2];
    return true;
  }
};

// RMS distance of `pts` from the circle c = (cx, cy, r).
double outlineRms(const std::vector<Eigen::Vector2d>& pts, const double c[3]) {
  double ss = 0;
  for (const auto& p : pts) {
    const double r = std::hypot(p.x() - c[0], p.y() - c[1]) - c[2];
    ss += r * r;
  }
  return pts.empty() ? 0 : std::sqrt(ss / double(pts.size()));
}

// Robust geometric circle fit: Kasa's algebraic fit to start, then Ceres with a Cauchy loss; points
// further than 3 robust sigmas are dropped and the circle refitted. Returns the points kept.
std::vector<Eigen::Vector2d> fitCircle(std::vector<Eigen::Vector2d> pts, double c[3], double& rms) {
  // Kasa: x^2 + y^2 + D x + E y + F = 0
  Eigen::MatrixXd A(pts.size(), 3);
  Eigen::VectorXd b(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    A(long(i), 0) = pts[i].x();
    A(long(i), 1) = pts[i].y();
    A(long(i), 2) = 1;
    b(long(i)) = -(pts[i].squaredNorm());
  }
  const Eigen::Vector3d s = A.colPivHouseholderQr().solve(b);
  c[0] = -s[0] / 2;
  c[1] = -s[1] / 2;
  c[2] = std::sqrt(std::max(1e-9, c[0] * c[0] + c[1] * c[1] - s[2]));
  for (int pass = 0; pass < 2; ++pass) {
    ceres::Problem problem;
    for (const auto& p : pts)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CircleResidual, 1, 3>(new CircleResidual{p.x(), p.y()}),
                               new ceres::CauchyLoss(0.5), c);
    ceres::Solver::Options o;
    o.linear_solver_type = ceres::DENSE_QR;
    o.max_num_iterations = 50;
    ceres::Solver::Summary sum;
    ceres::Solve(o, &problem, &sum);
    std::vector<double> res;
    for (const auto& p : pts) res.push_back(std::abs(std::hypot(p.x() - c[0], p.y() - c[1]) - c[2]));
    const double sig = std::max(0.1, 1.4826 * median(res));
    std::vector<Eigen::Vector2d> kept;
    for (size_t i = 0; i < pts.size(); ++i)
      if (res[i] <= 3 * sig) kept.push_back(pts[i]);
    if (kept.size() == pts.size() || kept.size() < 8) break;
    pts = kept;
  }
  rms = outlineRms(pts, c);
  return pts;
}

// The outline's inner envelope: a geometric circle fit with a quantile loss (IRLS), where a point
// outside the circle weighs `tau` and one inside 1 - tau. Edge points that lie too far out come from
// the stage under the ball's overhang: on a tilted stage the camera sees, on one side, the shadowed
// stage beneath the ball's equator, and that crescent's outer edge is darker-to-lit like the
// outline. Points are never too far in, so the inner envelope is the silhouette.
void fitInnerEnvelope(const std::vector<Eigen::Vector2d>& pts, double c[3], double tau) {
  for (int it = 0; it < 30; ++it) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const auto& p : pts) {
      const double dx = p.x() - c[0], dy = p.y() - c[1], d = std::max(1e-9, std::hypot(dx, dy));
      const double r = d - c[2];
      const double w = (r > 0 ? tau : 1.0 - tau) / std::max(std::abs(r), 0.05);
      const Eigen::Vector3d J(-dx / d, -dy / d, -1.0);
      A += w * J * J.transpose();
      b -= w * r * J;
    }
    const Eigen::Vector3d step = A.ldlt().solve(b);
    if (!step.allFinite()) return;
    c[0] += step[0];
    c[1] += step[1];
    c[2] += step[2];
    if (step.norm() < 1e-5) break;
  }
}


// Edge points of the ball along `rays` rays from (cx, cy): the peak of the signed radial derivative
// (sign `sign`) of `img` within [r_lo, r_hi], to sub-pixel accuracy by a parabola.
std::vector<Eigen::Vector2d> radialEdges(const cv::Mat& img, double cx, double cy, double r_lo, double r_hi, int sign, int rays) {
  std::vector<Eigen::Vector2d> pts;
  std::vector<double> strength;
  constexpr double step = 0.25;
  for (int k = 0; k < rays; ++k) {
    const double a = 2 * kPi * k / rays, ca = std::cos(a), sa = std::sin(a);
    std::vector<double> v;
    for (double r = r_lo - step; r <= r_hi + step + 1e-9; r += step) v.push_back(bilinear(img, cx + r * ca, cy + r * sa));
    int best = -1;
    double bestG = 0;
    std::vector<double> g(v.size(), 0.0);
    for (size_t i = 1; i + 1 < v.size(); ++i) g[i] = sign * (v[i + 1] - v[i - 1]) / (2 * step);
    for (size_t i = 2; i + 2 < v.size(); ++i) {
      if (!std::isfinite(g[i - 1]) || !std::isfinite(g[i]) || !std::isfinite(g[i + 1])) continue;
      if (g[i] > bestG && g[i] >= g[i - 1] && g[i] >= g[i + 1]) {
        bestG = g[i];
        best = int(i);
      }
    }
    if (best < 0) continue;
    const double gm = g[size_t(best) - 1], g0 = g[size_t(best)], gp = g[size_t(best) + 1];
    const double den = gm - 2 * g0 + gp;
    const double off = std::abs(den) > 1e-30 ? std::clamp(0.5 * (gm - gp) / den, -0.5, 0.5) : 0.0;
    const double r = r_lo - step + (best + off) * step;
    pts.emplace_back(cx + r * ca, cy + r * sa);
    strength.push_back(bestG);
  }
  // Weak peaks (rays where the outline is hidden or absent) are not the outline.
  const double ms = median(strength);
  std::vector<Eigen::Vector2d> kept;
  for (size_t i = 0; i < pts.size(); ++i)
    if (strength[i] >= 0.3 * ms) kept.push_back(pts[i]);
  return kept;
}
}  // namespace

cv::Mat channelMean(const cv::Mat& image) {
  if (image.empty()) throw InputError("chrome ball", "image", "empty image");
  cv::Mat f;
  image.convertTo(f, CV_MAKETYPE(CV_32F, image.channels()));
  if (f.channels() == 1) return f;
  std::vector<cv::Mat> ch;
  cv::split(f, ch);
  cv::Mat s = ch[0].clone();
  for (size_t i = 1; i < ch.size(); ++i) s += ch[i];
  s /= double(ch.size());
  cv::patchNaNs(s, 0.0);
  return s;
}

Eigen::Vector3d ballNormal(const BallFit& b, double x, double y) {
  double nx = (x - b.cx_px) / b.radius_px, ny = -(y - b.cy_px) / b.radius_px;
  const double s = nx * nx + ny * ny;
  if (s > 1) {
    nx /= std::sqrt(s);
    ny /= std::sqrt(s);
  }
  return {nx, ny, std::sqrt(std::max(0.0, 1 - nx * nx - ny * ny))};
}

Eigen::Vector3d mirrorOfView(const Eigen::Vector3d& n) { return (2 * n.z() * n - Eigen::Vector3d::UnitZ()).normalized(); }

BallFit detectChromeBall(const cv::Mat& image, const std::string& where) {
  const cv::Mat L = channelMean(image);
  if (L.rows < 16 || L.cols < 16) throw InputError(where, {}, "no ball found: the image is too small");
  const int minDim = std::min(L.rows, L.cols);
  double mn, mx;
  cv::minMaxLoc(L, &mn, &mx);
  if (!(mx > 0)) throw InputError(where, {}, "no ball found: the image is black");
  // A blurred log image: the highlights merge into one blob per ball.
  cv::Mat lg;
  cv::max(L, mx * 1e-6, lg);
  cv::log(lg, lg);
  cv::Mat blob;
  const double bs = std::max(2.0, 0.02 * minDim);
  cv::GaussianBlur(lg, blob, cv::Size(0, 0), bs);
  double bmin, bmax;
  cv::minMaxLoc(blob, &bmin, &bmax);
  if (bmax - bmin < std::log(1.5)) throw InputError(where, {}, "no ball found: the image has no bright ball (contrast below 1.5:1)");
  cv::Mat u8;
  blob.convertTo(u8, CV_8U, 255.0 / (bmax - bmin), -bmin * 255.0 / (bmax - bmin));
  cv::Mat mask;
  cv::threshold(u8, mask, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  cv::Mat labels, stats, cents;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, cents, 8, CV_32S);
  std::vector<int> order;
  for (int i = 1; i < n; ++i) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return stats.at<int>(a, cv::CC_STAT_AREA) > stats.at<int>(b, cv::CC_STAT_AREA); });
  const double minArea = kPi * std::pow(0.03 * minDim, 2);
  if (order.empty() || stats.at<int>(order[0], cv::CC_STAT_AREA) < minArea)
    throw InputError(where, {}, "no ball found: no bright blob of a ball's size");
  const int a0 = stats.at<int>(order[0], cv::CC_STAT_AREA);
  // The blob must stand out of its surroundings (a flat target's vignetting is not a ball).
  {
    cv::Scalar inMean = cv::mean(L, mask);
    cv::Mat out;
    cv::bitwise_not(mask, out);
    cv::Scalar outMean = cv::mean(L, out);
    if (!(inMean[0] > 1.5 * outMean[0])) throw InputError(where, {}, "no ball found: nothing in the image stands out as a ball");
  }
  if (order.size() >= 2 && stats.at<int>(order[1], cv::CC_STAT_AREA) >= 0.3 * a0) {
    const cv::Point2d p0(cents.at<double>(order[0], 0), cents.at<double>(order[0], 1));
    const cv::Point2d p1(cents.at<double>(order[1], 0), cents.at<double>(order[1], 1));
    throw InputError(where, {}, "two balls: bright blobs of a ball's size at (" + fmt(p0.x) + ", " + fmt(p0.y) + ") and (" + fmt(p1.x) +
                                    ", " + fmt(p1.y) + "); leave one chrome ball in the field");
  }
  double cx = cents.at<double>(order[0], 0), cy = cents.at<double>(order[0], 1);
  const double r0 = std::sqrt(a0 / kPi);

  // The outline: the outermost strong radial edge of the log image (the highlights' blob may be the
  // ball's inner part only: a chrome ball reflects no LED beyond sin 45° of its radius).
  cv::Mat lgs;
  cv::GaussianBlur(lg, lgs, cv::Size(0, 0), 1.0);
  const double rMax = std::min(2.4 * r0, 0.75 * std::hypot(L.cols, L.rows));
  const double step = 0.5;
  std::vector<double> prof;
  for (double r = 0.8 * r0; r <= rMax; r += step) {
    double s = 0;
    int cnt = 0;
    for (int k = 0; k < 180; ++k) {
      const double a = 2 * kPi * k / 180;
      const double v1 = bilinear(lgs, cx + (r + step) * std::cos(a), cy + (r + step) * std::sin(a));
      const double v0 = bilinear(lgs, cx + (r - step) * std::cos(a), cy + (r - step) * std::sin(a));
      if (std::isfinite(v0) && std::isfinite(v1)) {
        s += std::abs(v1 - v0) / (2 * step);
        ++cnt;
      }
    }
    prof.push_back(cnt >= 30 ? s / cnt : 0.0);
  }
  if (prof.size() < 5) throw InputError(where, {}, "no ball found: the bright blob fills the image");
  const double pmax = *std::max_element(prof.begin(), prof.end());
  const double pmed = median(prof);
  int pick = -1;
  for (int i = int(prof.size()) - 2; i >= 1; --i) {
    const double r = 0.8 * r0 + i * step;
    if (r < 1.05 * r0) break;
    if (prof[size_t(i)] >= prof[size_t(i) - 1] && prof[size_t(i)] >= prof[size_t(i) + 1] && prof[size_t(i)] >= 0.2 * pmax &&
        prof[size_t(i)] >= 3 * pmed) {
      pick = i;
      break;
    }
  }
  if (pick < 0) pick = int(std::max_element(prof.begin(), prof.end()) - prof.begin());
  double R0 = 0.8 * r0 + pick * step;
  // The edge's sign (ball brighter or darker than the stage) from the mean signed derivative there.
  double signedSum = 0;
  for (int k = 0; k < 180; ++k) {
    const double a = 2 * kPi * k / 180;
    const double v1 = bilinear(lgs, cx + (R0 + 1) * std::cos(a), cy + (R0 + 1) * std::sin(a));
    const double v0 = bilinear(lgs, cx + (R0 - 1) * std::cos(a), cy + (R0 - 1) * std::sin(a));
    if (std::isfinite(v0) && std::isfinite(v1)) signedSum += v1 - v0;
  }
  const int sign = signedSum >= 0 ? 1 : -1;

  // Sub-pixel edge points on the linear image (its gradient peak is the blurred step's middle).
  cv::Mat Ls;
  cv::GaussianBlur(L, Ls, cv::Size(0, 0), 0.7);
  constexpr int kRays = 360;
  BallFit fit;
  fit.rays = kRays;
  double c[3] = {cx, cy, R0};
  for (int pass = 0; pass < 2; ++pass) {
    const double w = pass == 0 ? std::max(3.0, 0.08 * R0) : 2.5;
    std::vector<Eigen::Vector2d> pts = radialEdges(Ls, c[0], c[1], std::max(1.0, c[2] - w), c[2] + w, sign, kRays);
    if (int(pts.size()) < kRays / 3)
      throw InputError(where, {}, "no ball found: no consistent circular outline (" + std::to_string(pts.size()) + " of " +
                                      std::to_string(kRays) + " rays found an edge)");
    double rms = 0;
    const auto kept = fitCircle(pts, c, rms);
    fit.edge_points = int(kept.size());
    fit.rms_px = rms;
    if (pass == 1) {
      fitInnerEnvelope(pts, c, 0.1);
      fit.rms_px = outlineRms(kept, c);
    }
  }
  fit.cx_px = c[0];
  fit.cy_px = c[1];
  fit.radius_px = c[2];
  if (!(fit.radius_px > 0.03 * minDim) || fit.rms_px > std::max(1.0, 0.05 * fit.radius_px))
    throw InputError(where, {}, "no ball found: the outline is not a circle (radius " + fmt(fit.radius_px) + " px, RMS " + fmt(fit.rms_px, 2) + " px)");
  return fit;
}

Highlight locateHighlight(const cv::Mat& image, const BallFit& ball, const std::string& where, const std::string& led,
                          const HighlightOptions& opt) {
  const cv::Mat L = channelMean(image);
  cv::Mat M;
  cv::medianBlur(L, M, 3);
  double mx;
  cv::Point p;
  cv::minMaxLoc(M, nullptr, &mx, nullptr, &p);
  const double dist = std::hypot(p.x - ball.cx_px, p.y - ball.cy_px);
  const std::string ballText = "the ball: centre (" + fmt(ball.cx_px) + ", " + fmt(ball.cy_px) + "), radius " + fmt(ball.radius_px) + " px";
  if (dist > ball.radius_px - 1.0)
    throw InputError(where, led, "the highlight of LED " + led + " lies outside the ball, at (" + std::to_string(p.x) + ", " +
                                     std::to_string(p.y) + ") (" + ballText + "); is the ball where the all-on image shows it?");
  // The ball's level around the highlight.
  const int W = std::max(8, int(std::lround(0.12 * ball.radius_px)));
  std::vector<double> ring;
  for (int r = p.y - 2 * W; r <= p.y + 2 * W; ++r)
    for (int c = p.x - 2 * W; c <= p.x + 2 * W; ++c) {
      if (r < 0 || c < 0 || r >= L.rows || c >= L.cols) continue;
      const double d = std::hypot(c - p.x, r - p.y);
      if (d < W || d > 2 * W || std::hypot(c - ball.cx_px, r - ball.cy_px) > 0.97 * ball.radius_px) continue;
      ring.push_back(L.at<float>(r, c));
    }
  Highlight h;
  h.peak = mx;
  h.background = median(ring);
  if (!(mx > 4 * std::max(h.background, 1e-12)))
    throw InputError(where, led, "no highlight of LED " + led + " on the ball (its brightest point is only " +
                                     fmt(mx / std::max(h.background, 1e-12), 2) + "x the ball's level); is the LED lit?");
  // Saturation: the raw peak at the image's clipping level, or a flat top in a single exposure.
  double rawPeak = 0;
  int nearPeak = 0;
  for (int r = std::max(0, p.y - 2); r <= std::min(L.rows - 1, p.y + 2); ++r)
    for (int c = std::max(0, p.x - 2); c <= std::min(L.cols - 1, p.x + 2); ++c) rawPeak = std::max(rawPeak, double(L.at<float>(r, c)));
  for (int r = std::max(0, p.y - 2); r <= std::min(L.rows - 1, p.y + 2); ++r)
    for (int c = std::max(0, p.x - 2); c <= std::min(L.cols - 1, p.x + 2); ++c)
      if (L.at<float>(r, c) >= 0.995 * rawPeak) ++nearPeak;
  if ((opt.clip_level > 0 && rawPeak >= 0.97 * opt.clip_level) || (!opt.hdr && nearPeak >= 3))
    throw InputError(where, led, "the highlight of LED " + led + " is saturated (peak " + fmt(rawPeak, 0) +
                                     (opt.clip_level > 0 ? ", clipping level " + fmt(opt.clip_level, 0) : std::string(", a flat top")) +
                                     "); capture it with HDR (an exposure short enough for the highlight)");
  // The core: connected pixels above the threshold (flood fill from the peak within W).
  const double thr = h.background + opt.core_fraction * (mx - h.background);
  std::vector<cv::Point> stack{p}, core;
  cv::Mat seen(L.size(), CV_8U, cv::Scalar(0));
  seen.at<uint8_t>(p) = 1;
  while (!stack.empty()) {
    const cv::Point q = stack.back();
    stack.pop_back();
    core.push_back(q);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const cv::Point t(q.x + dx, q.y + dy);
        if (t.x < 0 || t.y < 0 || t.x >= L.cols || t.y >= L.rows || seen.at<uint8_t>(t)) continue;
        if (std::abs(t.x - p.x) > W || std::abs(t.y - p.y) > W) continue;
        seen.at<uint8_t>(t) = 1;
        if (M.at<float>(t) > thr && L.at<float>(t) > thr) stack.push_back(t);
      }
  }
  double sw = 0, sx = 0, sy = 0;
  for (const auto& q : core) {
    const double w = std::max(0.0, double(L.at<float>(q)) - thr);
    sw += w;
    sx += w * q.x;
    sy += w * q.y;
  }
  if (!(sw > 0)) throw InputError(where, led, "no highlight of LED " + led + " on the ball (an empty core)");
  h.x_px = sx / sw;
  h.y_px = sy / sw;
  h.core_pixels = int(core.size());
  if (std::hypot(h.x_px - ball.cx_px, h.y_px - ball.cy_px) > ball.radius_px - 0.5)
    throw InputError(where, led, "the highlight of LED " + led + " lies outside the ball, at (" + fmt(h.x_px) + ", " + fmt(h.y_px) + ") (" +
                                     ballText + ")");
  h.normal = ballNormal(ball, h.x_px, h.y_px);
  h.direction = mirrorOfView(h.normal);
  return h;
}

}  // namespace md::calibration
