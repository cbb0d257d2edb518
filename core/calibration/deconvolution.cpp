#include "core/calibration/deconvolution.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/util/error.hpp"

namespace md::calibration {
namespace {

void blur(const cv::Mat& src, cv::Mat& dst, double sigma) {
  const int half = std::max(1, int(std::ceil(4.0 * sigma)));
  cv::GaussianBlur(src, dst, cv::Size(2 * half + 1, 2 * half + 1), sigma, sigma, cv::BORDER_REFLECT);
}

cv::Mat deconvolvePlane(const cv::Mat& observed, double sigma, int iterations) {
  double peak = 0;
  cv::minMaxLoc(observed, nullptr, &peak);
  if (!(peak > 0)) return observed.clone();
  const double floor = 1e-12 * peak;
  cv::Mat u = observed.clone(), est, ratio, back;
  for (int it = 0; it < iterations; ++it) {
    blur(u, est, sigma);
    cv::max(est, floor, est);
    cv::divide(observed, est, ratio);
    blur(ratio, back, sigma);
    u = u.mul(back);
  }
  return u;
}

}  // namespace

cv::Mat deconvolveRichardsonLucy(const cv::Mat& image, const std::array<double, 3>& sigma_px_rgb, int iterations) {
  if (image.empty()) throw InputError("deconvolution", "image", "the image is empty");
  if (image.channels() != 1 && image.channels() != 3)
    throw InputError("deconvolution", "image",
                     "expected a grey or RGB image, got " + std::to_string(image.channels()) + " channels");
  if (iterations < 1) throw InputError("deconvolution", "iterations", "needs at least one iteration");
  for (double s : sigma_px_rgb)
    if (!std::isfinite(s) || s < 0) throw InputError("deconvolution", "sigma_px", "must be finite and not negative");
  cv::Mat d;
  image.convertTo(d, CV_64F);
  if (!cv::checkRange(d)) throw InputError("deconvolution", "image", "the image has non-finite values");
  std::vector<cv::Mat> planes;
  cv::split(d, planes);
  for (size_t c = 0; c < planes.size(); ++c) {
    cv::max(planes[c], 0.0, planes[c]);
    const double sigma = sigma_px_rgb[c];
    if (sigma > 0) planes[c] = deconvolvePlane(planes[c], sigma, iterations);
  }
  cv::Mat merged, out;
  cv::merge(planes, merged);
  merged.convertTo(out, CV_32F);
  return out;
}

}  // namespace md::calibration
