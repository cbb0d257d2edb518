// Normal-map utilities of the fit: the prior's width from two maps' disagreement, the weighted
// mean of two maps, and the angular error between maps.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "core/svbrdf/fit.hpp"
#include "core/util/error.hpp"

namespace md::svbrdf {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

cv::Mat priorWidthMap(const cv::Mat& a, const cv::Mat& b, double base_deg, double spread) {
  if (a.size() != b.size() || a.type() != CV_32FC3 || b.type() != CV_32FC3)
    throw InputError("priorWidthMap", {}, "the normal maps must be RGB float maps of the same size");
  cv::Mat out(a.size(), CV_32F);
  for (int r = 0; r < a.rows; ++r)
    for (int c = 0; c < a.cols; ++c) {
      const cv::Vec3f x = a.at<cv::Vec3f>(r, c), y = b.at<cv::Vec3f>(r, c);
      const double nx = cv::norm(x), ny = cv::norm(y);
      double ang = 0;  // an unusable normal in either map: no disagreement measured
      if (nx > 0.5 && ny > 0.5 && std::isfinite(nx) && std::isfinite(ny))
        ang = std::acos(std::clamp(double(x.dot(y)) / (nx * ny), -1.0, 1.0)) * 180.0 / kPi;
      out.at<float>(r, c) = float(std::max(base_deg, spread * ang));
    }
  return out;
}

long long fuseNormals(cv::Mat& n, const cv::Mat& other, const cv::Mat& residual, double full, double none,
                      double share_max) {
  if (other.size() != n.size() || other.type() != CV_32FC3 || n.type() != CV_32FC3 ||
      (!residual.empty() && (residual.size() != n.size() || residual.type() != CV_32F)))
    throw InputError("fuseNormals", {}, "the normal maps (and the residual) must be float maps of the same size");
  long long fused = 0;
  for (int r = 0; r < n.rows; ++r) {
    cv::Vec3f* a = n.ptr<cv::Vec3f>(r);
    const cv::Vec3f* b = other.ptr<cv::Vec3f>(r);
    const float* res = residual.empty() ? nullptr : residual.ptr<float>(r);
    for (int c = 0; c < n.cols; ++c) {
      const Eigen::Vector3f u(a[c][0], a[c][1], a[c][2]), v(b[c][0], b[c][1], b[c][2]);
      const bool okU = u.allFinite() && u.norm() > 0.5f, okV = v.allFinite() && v.norm() > 0.5f;
      if (!okV) continue;
      float share = 0.5f;  // no residual: no evidence for either map, their mean
      if (res && okU) {
        const double q = std::isfinite(res[c]) ? (none - res[c]) / std::max(1e-9, none - full) : 0.0;
        share = float(share_max * std::clamp(q, 0.0, 1.0));
        if (share <= 0) continue;
      }
      const Eigen::Vector3f m = okU ? ((1 - share) * u.normalized() + share * v.normalized()) : v.normalized();
      if (!(m.norm() > 1e-3f)) continue;
      const Eigen::Vector3f mn = m.normalized();
      a[c] = cv::Vec3f(mn.x(), mn.y(), mn.z());
      fused += okU;
    }
  }
  return fused;
}

NormalError normalError(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  if (a.size() != b.size() || a.type() != CV_32FC3 || b.type() != CV_32FC3)
    throw InputError("normalError", {}, "normal maps must be CV_32FC3 of the same size");
  std::vector<double> e;
  e.reserve(size_t(a.total()));
  for (int r = 0; r < a.rows; ++r)
    for (int c = 0; c < a.cols; ++c) {
      if (!mask.empty() && mask.at<uchar>(r, c) == 0) continue;
      const cv::Vec3f x = a.at<cv::Vec3f>(r, c), y = b.at<cv::Vec3f>(r, c);
      const double nx = cv::norm(x), ny = cv::norm(y);
      if (nx <= 0 || ny <= 0) continue;
      e.push_back(std::acos(std::clamp(double(x.dot(y)) / (nx * ny), -1.0, 1.0)) * 180.0 / kPi);
    }
  NormalError out;
  if (e.empty()) return out;
  out.mean_deg = std::accumulate(e.begin(), e.end(), 0.0) / e.size();
  std::sort(e.begin(), e.end());
  out.median_deg = e[e.size() / 2];
  out.p95_deg = e[std::min(e.size() - 1, size_t(0.95 * e.size()))];
  return out;
}

}  // namespace md::svbrdf
