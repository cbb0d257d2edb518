#pragma once
// Synthetic slanted edges: a straight step blurred by a Gaussian of known sigma per channel,
// point-sampled at the pixel centres, so the ESF is exactly low + (high - low) Phi(d / sigma).
#include <array>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <random>

namespace md::test {

struct EdgeSpec {
  int width = 120;
  int height = 200;
  double angle_deg = 5.0;                  // from the vertical, clockwise
  std::array<double, 3> sigma_px{1, 1, 1};
  double low = 0.1, high = 0.9;
  double noise = 0;                        // Gaussian noise sigma, same units as low/high
  int channels = 1;
  unsigned seed = 1;
};

// The analytic MTF50 of a Gaussian PSF of `sigma` px: exp(-2 pi^2 sigma^2 f^2) = 1/2.
inline double gaussianMtf50(double sigma) { return std::sqrt(std::log(2.0) / 2.0) / (std::numbers::pi * sigma); }

inline cv::Mat renderEdge(const EdgeSpec& e) {
  cv::Mat img(e.height, e.width, CV_32FC(e.channels));
  const double t = e.angle_deg * std::numbers::pi / 180.0;
  const double cx = 0.5 * (e.width - 1) + 0.3, cy = 0.5 * (e.height - 1) + 0.2;
  std::mt19937 rng(e.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x) {
      const double d = (x - cx) * std::cos(t) - (y - cy) * std::sin(t);
      for (int c = 0; c < e.channels; ++c) {
        const double s = e.sigma_px[size_t(c)];
        const double phi = 0.5 * std::erfc(-d / (s * std::numbers::sqrt2));
        double v = e.low + (e.high - e.low) * phi;
        if (e.noise > 0) v += e.noise * n01(rng);
        img.ptr<float>(y)[x * e.channels + c] = float(v);
      }
    }
  return img;
}

}  // namespace md::test
