#include "core/export/pbr.hpp"

#include <algorithm>
#include <cmath>

namespace md::exporting {

double ggxNdf(double theta, double alpha) {
  const double c = std::cos(theta);
  if (c <= 0) return 0;
  const double a2 = alpha * alpha, t2 = std::tan(theta) * std::tan(theta);
  const double d = a2 + t2;
  return a2 / (M_PI * c * c * c * c * d * d);
}

namespace {
double misfit(const std::array<double, svbrdf::kNdfBins>& ndf, double alpha) {
  double e = 0;
  for (int b = 0; b < svbrdf::kNdfBins; ++b) {
    const double th = svbrdf::ndfBinCentre_rad(b);
    const double d = ndf[size_t(b)] - ggxNdf(th, alpha);
    e += std::sin(th) * std::cos(th) * d * d;
  }
  return e;
}
}  // namespace

double effectiveGgxAlpha(const std::array<double, svbrdf::kNdfBins>& ndf) {
  const double lo = std::log(0.005), hi = std::log(1.5);
  constexpr int n = 64;
  int best = 0;
  double be = 1e300;
  for (int i = 0; i <= n; ++i) {
    const double e = misfit(ndf, std::exp(lo + (hi - lo) * i / n));
    if (e < be) be = e, best = i;
  }
  // golden-section search in log alpha around the best sample
  double a = lo + (hi - lo) * std::max(0, best - 1) / n, b = lo + (hi - lo) * std::min(n, best + 1) / n;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = misfit(ndf, std::exp(x1)), f2 = misfit(ndf, std::exp(x2));
  for (int it = 0; it < 60; ++it) {
    if (f1 < f2) {
      b = x2, x2 = x1, f2 = f1;
      x1 = b - g * (b - a);
      f1 = misfit(ndf, std::exp(x1));
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = a + g * (b - a);
      f2 = misfit(ndf, std::exp(x2));
    }
  }
  return std::exp(0.5 * (a + b));
}

cv::Mat specularMap(const svbrdf::Svbrdf& fit) {
  const int K = fit.K();
  cv::Mat out = cv::Mat::zeros(fit.weights.size(), CV_32FC3);
  for (int r = 0; r < out.rows; ++r) {
    const float* w = fit.weights.ptr<float>(r);
    auto* o = out.ptr<cv::Vec3f>(r);
    for (int c = 0; c < out.cols; ++c)
      for (int k = 0; k < K; ++k) {
        const auto& b = fit.bases[size_t(k)];
        for (int ch = 0; ch < 3; ++ch) o[c][ch] += float(w[c * K + k] * b.specular * b.fresnel_rgb[ch]);
      }
  }
  return out;
}

cv::Mat roughnessMap(const svbrdf::Svbrdf& fit) {
  const int K = fit.K();
  std::vector<double> alpha(static_cast<size_t>(K)), s(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) {
    const auto& b = fit.bases[size_t(k)];
    alpha[size_t(k)] = effectiveGgxAlpha(b.ndf);
    s[size_t(k)] = b.specular * b.fresnel_rgb.mean();
  }
  cv::Mat out(fit.weights.size(), CV_32FC1);
  for (int r = 0; r < out.rows; ++r) {
    const float* w = fit.weights.ptr<float>(r);
    float* o = out.ptr<float>(r);
    for (int c = 0; c < out.cols; ++c) {
      double num = 0, den = 0;
      for (int k = 0; k < K; ++k) {
        const double e = std::max(0.0f, w[c * K + k]) * s[size_t(k)];
        num += e * alpha[size_t(k)];
        den += e;
      }
      o[c] = den > 0 ? float(num / den) : 1.0f;
    }
  }
  return out;
}

}  // namespace md::exporting
