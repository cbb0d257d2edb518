#include "widgets/heightview/height_tools.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/util/error.hpp"

namespace md::widgets::heightfield {

void validateHeights(const cv::Mat& height_um, double pitch_um, const char* what) {
  if (height_um.empty()) throw InputError(what, "", "the height map is empty");
  if (height_um.type() != CV_32FC1)
    throw InputError(what, "", "expects one float channel (CV_32FC1) of heights in um, got " +
                                   std::to_string(height_um.channels()) + " channel(s) of depth " +
                                   std::to_string(height_um.depth()));
  if (!std::isfinite(pitch_um) || pitch_um <= 0)
    throw InputError(what, "pixel_pitch_um", "the pixel pitch must be a positive number of um, got " + std::to_string(pitch_um));
}

double Plane::tiltDeg() const { return std::atan(std::hypot(a, b)) * 180.0 / M_PI; }

Plane fitPlane(const cv::Mat& height_um, double pitch_um, const cv::Mat& mask) {
  validateHeights(height_um, pitch_um);
  if (!mask.empty() && (mask.size() != height_um.size() || mask.type() != CV_8UC1))
    throw InputError("tilt removal", "mask", "the mask must be 8-bit and of the height map's size");
  const Grid g{height_um.rows, height_um.cols, pitch_um};
  // Normal equations of z = a x + b y + c, accumulated in double per row (x, y are centred, so the
  // system is well conditioned even for large maps).
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  long long n = 0;
  for (int r = 0; r < height_um.rows; ++r) {
    const float* h = height_um.ptr<float>(r);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(r);
    const double y = g.toUm(0, r).y();
    double sx = 0, sxx = 0, sz = 0, sxz = 0;
    long long k = 0;
    for (int c = 0; c < height_um.cols; ++c) {
      if ((m && !m[c]) || !std::isfinite(h[c])) continue;
      const double x = g.toUm(c, r).x();
      sx += x;
      sxx += x * x;
      sz += h[c];
      sxz += x * h[c];
      ++k;
    }
    if (k == 0) continue;
    const double kd = double(k);
    A(0, 0) += sxx;
    A(0, 1) += sx * y;
    A(0, 2) += sx;
    A(1, 1) += kd * y * y;
    A(1, 2) += kd * y;
    A(2, 2) += kd;
    rhs(0) += sxz;
    rhs(1) += y * sz;
    rhs(2) += sz;
    n += k;
  }
  if (n < 3) throw InputError("tilt removal", "", "fewer than three usable heights to fit a plane to");
  A(1, 0) = A(0, 1);
  A(2, 0) = A(0, 2);
  A(2, 1) = A(1, 2);
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(A);
  if (lu.rank() < 3) throw InputError("tilt removal", "", "the usable heights lie on one line: no plane fits them");
  const Eigen::Vector3d s = lu.solve(rhs);
  return {s(0), s(1), s(2)};
}

Plane planeThrough(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  const Eigen::Vector3d nrm = (p1 - p0).cross(p2 - p0);
  const double span = std::max({(p1 - p0).norm(), (p2 - p0).norm(), (p2 - p1).norm(), 1e-12});
  if (std::abs(nrm.z()) <= 1e-9 * span * span)
    throw InputError("tilt removal", "points", "the three points lie on one line in x-y: they define no plane");
  // n . (p - p0) = 0  ->  z = z0 - (nx (x - x0) + ny (y - y0)) / nz
  const double a = -nrm.x() / nrm.z(), b = -nrm.y() / nrm.z();
  return {a, b, p0.z() - a * p0.x() - b * p0.y()};
}

cv::Mat subtractPlane(const cv::Mat& height_um, double pitch_um, const Plane& plane) {
  validateHeights(height_um, pitch_um);
  const Grid g{height_um.rows, height_um.cols, pitch_um};
  cv::Mat out(height_um.size(), CV_32FC1);
  cv::parallel_for_(cv::Range(0, height_um.rows), [&](const cv::Range& rr) {
    for (int r = rr.start; r < rr.end; ++r) {
      const float* h = height_um.ptr<float>(r);
      float* o = out.ptr<float>(r);
      const double y = g.toUm(0, r).y();
      for (int c = 0; c < height_um.cols; ++c) o[c] = static_cast<float>(h[c] - plane.at(g.toUm(c, r).x(), y));
    }
  });
  return out;
}

double rmsAboutMean(const cv::Mat& height_um) {
  double s = 0, ss = 0;
  long long n = 0;
  for (int r = 0; r < height_um.rows; ++r) {
    const float* h = height_um.ptr<float>(r);
    for (int c = 0; c < height_um.cols; ++c)
      if (std::isfinite(h[c])) {
        s += h[c];
        ++n;
      }
  }
  if (n == 0) return 0;
  const double mean = s / double(n);
  for (int r = 0; r < height_um.rows; ++r) {
    const float* h = height_um.ptr<float>(r);
    for (int c = 0; c < height_um.cols; ++c)
      if (std::isfinite(h[c])) ss += (h[c] - mean) * (h[c] - mean);
  }
  return std::sqrt(ss / double(n));
}

std::optional<double> sampleBilinear(const cv::Mat& h, double col, double row) {
  if (!(col >= 0 && row >= 0 && col <= h.cols - 1 && row <= h.rows - 1)) return std::nullopt;
  const int c0 = std::min(static_cast<int>(col), std::max(0, h.cols - 2));
  const int r0 = std::min(static_cast<int>(row), std::max(0, h.rows - 2));
  const int c1 = std::min(c0 + 1, h.cols - 1), r1 = std::min(r0 + 1, h.rows - 1);
  const double fx = col - c0, fy = row - r0;
  const double v00 = h.at<float>(r0, c0), v01 = h.at<float>(r0, c1), v10 = h.at<float>(r1, c0),
               v11 = h.at<float>(r1, c1);
  const double v = (1 - fy) * ((1 - fx) * v00 + fx * v01) + fy * ((1 - fx) * v10 + fx * v11);
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<double> heightAt(const cv::Mat& height_um, double pitch_um, double x_um, double y_um) {
  const Grid g{height_um.rows, height_um.cols, pitch_um};
  const Eigen::Vector2d px = g.toPixel(x_um, y_um);
  return sampleBilinear(height_um, px.x(), px.y());
}

Profile profile(const cv::Mat& height_um, double pitch_um, const Eigen::Vector2d& from_um, const Eigen::Vector2d& to_um,
                int samples) {
  validateHeights(height_um, pitch_um);
  Profile p;
  p.from_um = from_um;
  p.to_um = to_um;
  const double len = (to_um - from_um).norm();
  const int n = samples > 0 ? std::max(2, samples) : std::max(2, static_cast<int>(std::ceil(len / pitch_um)) + 1);
  p.distance_um.reserve(static_cast<size_t>(n));
  p.height_um.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double t = double(i) / (n - 1);
    const Eigen::Vector2d xy = from_um + t * (to_um - from_um);
    if (const auto z = heightAt(height_um, pitch_um, xy.x(), xy.y())) {
      p.distance_um.push_back(t * len);
      p.height_um.push_back(*z);
      p.xy_um.push_back(xy);
    }
  }
  return p;
}

std::optional<Eigen::Vector3d> intersectRay(const cv::Mat& height_um, double pitch_um, double exaggeration,
                                            const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  validateHeights(height_um, pitch_um);
  if (!(exaggeration > 0) || direction.norm() == 0) return std::nullopt;
  const Grid g{height_um.rows, height_um.cols, pitch_um};
  double lo = 0, hi = 0;
  cv::minMaxLoc(height_um, &lo, &hi, nullptr, nullptr, height_um == height_um);  // finite values only
  const Eigen::Vector2d a = g.toUm(0, height_um.rows - 1), b = g.toUm(height_um.cols - 1, 0);
  const Eigen::Vector3d boxLo(a.x(), a.y(), exaggeration * lo - 1e-6), boxHi(b.x(), b.y(), exaggeration * hi + 1e-6);
  const Eigen::Vector3d d = direction.normalized();
  // Slab clipping of the ray against the map's bounding box.
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d(k)) < 1e-15) {
      if (origin(k) < boxLo(k) || origin(k) > boxHi(k)) return std::nullopt;
      continue;
    }
    double ta = (boxLo(k) - origin(k)) / d(k), tb = (boxHi(k) - origin(k)) / d(k);
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 <= t1)) return std::nullopt;
  // March in steps of at most half a pixel in x-y, then bisect the first crossing.
  const double xyLen = (t1 - t0) * std::hypot(d.x(), d.y());
  const int steps = std::clamp(static_cast<int>(std::ceil(xyLen / (0.5 * pitch_um))), 1, 200000);
  auto above = [&](double t) -> std::optional<double> {
    const Eigen::Vector3d p = origin + t * d;
    const auto z = heightAt(height_um, pitch_um, p.x(), p.y());
    if (!z) return std::nullopt;
    return p.z() - exaggeration * *z;
  };
  double tPrev = t0;
  std::optional<double> fPrev = above(t0);
  if (fPrev && *fPrev <= 0) {
    const Eigen::Vector3d p = origin + t0 * d;
    return Eigen::Vector3d(p.x(), p.y(), *heightAt(height_um, pitch_um, p.x(), p.y()));
  }
  for (int i = 1; i <= steps; ++i) {
    const double t = t0 + (t1 - t0) * double(i) / steps;
    const std::optional<double> f = above(t);
    if (f && *f <= 0 && fPrev) {
      double l = tPrev, r = t;
      for (int it = 0; it < 60; ++it) {
        const double m = 0.5 * (l + r);
        const auto fm = above(m);
        if (fm && *fm > 0) l = m;
        else r = m;
      }
      const Eigen::Vector3d p = origin + r * d;
      const auto z = heightAt(height_um, pitch_um, p.x(), p.y());
      if (z) return Eigen::Vector3d(p.x(), p.y(), *z);
    }
    tPrev = t;
    fPrev = f;
  }
  return std::nullopt;
}

std::vector<int> strideIndices(int n, int stride) {
  std::vector<int> idx;
  stride = std::max(1, stride);
  for (int i = 0; i < n; i += stride) idx.push_back(i);
  if (n > 0 && idx.back() != n - 1) idx.push_back(n - 1);
  return idx;
}

}  // namespace md::widgets::heightfield
