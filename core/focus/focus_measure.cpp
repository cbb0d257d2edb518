#include "core/focus/focus_measure.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/util/error.hpp"

namespace md::focus {

const char* measureName(Measure m) {
  switch (m) {
    case Measure::Tenengrad: return "tenengrad";
    case Measure::Laplacian: return "laplacian";
    case Measure::Brenner: return "brenner";
  }
  return "?";
}

std::optional<Measure> parseMeasure(const std::string& s) {
  for (Measure m : allMeasures())
    if (s == measureName(m)) return m;
  return std::nullopt;
}

std::vector<Measure> allMeasures() { return {Measure::Tenengrad, Measure::Laplacian, Measure::Brenner}; }

namespace {

double percentile(const cv::Mat& img, double p) {
  std::vector<float> v;
  const int step = std::max(1, static_cast<int>(std::sqrt(double(img.total()) / 40000.0)));
  v.reserve(img.total() / (step * step) + 1);
  for (int y = 0; y < img.rows; y += step) {
    const float* r = img.ptr<float>(y);
    for (int x = 0; x < img.cols; x += step) v.push_back(r[x]);
  }
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(std::floor(p / 100.0 * double(v.size() - 1))));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

}  // namespace

double focusMeasure(const cv::Mat& grey, Measure m, cv::Rect roi, const MeasureOptions& opt) {
  if (grey.empty() || grey.channels() != 1) throw InputError("focus measure", "image", "needs a non-empty single-channel image");
  const cv::Rect full(0, 0, grey.cols, grey.rows);
  const cv::Rect r = roi.empty() ? full : (roi & full);
  if (r.width < 8 || r.height < 8)
    throw InputError("focus measure", "roi", "the region must overlap the image by at least 8 x 8 pixels");
  cv::Mat g;
  grey(r).convertTo(g, CV_32F);
  cv::max(g, 0.0, g);
  if (opt.stabilise) cv::sqrt(g, g);
  if (opt.clip_percentile < 100.0) {
    const double hi = percentile(g, opt.clip_percentile);
    if (hi > 0) cv::min(g, hi, g);
  }
  const double mean = cv::mean(g)[0];
  if (!(mean > 0)) return 0.0;
  g *= 1.0 / mean;
  if (opt.smooth_sigma_px > 0) cv::GaussianBlur(g, g, cv::Size(0, 0), opt.smooth_sigma_px, opt.smooth_sigma_px, cv::BORDER_REFLECT);
  // Leave out a border where the smoothing and the derivatives see the region's edge.
  const int b = 2 + static_cast<int>(std::ceil(2 * opt.smooth_sigma_px));
  const cv::Rect inner(b, b, std::max(1, g.cols - 2 * b), std::max(1, g.rows - 2 * b));
  switch (m) {
    case Measure::Tenengrad: {
      cv::Mat gx, gy;
      cv::Sobel(g, gx, CV_32F, 1, 0, 3);
      cv::Sobel(g, gy, CV_32F, 0, 1, 3);
      cv::Mat e = gx.mul(gx) + gy.mul(gy);
      return cv::mean(e(inner))[0];
    }
    case Measure::Laplacian: {
      cv::Mat l;
      cv::Laplacian(g, l, CV_32F, 1);
      cv::Scalar mu, sd;
      cv::meanStdDev(l(inner), mu, sd);
      return sd[0] * sd[0];
    }
    case Measure::Brenner: {
      const cv::Mat c = g(inner);
      double s = 0;
      long n = 0;
      if (c.cols > 2) {
        cv::Mat d = g(cv::Rect(inner.x + 2, inner.y, inner.width - 2, inner.height)) - g(cv::Rect(inner.x, inner.y, inner.width - 2, inner.height));
        s += d.dot(d);
        n += long(d.total());
      }
      if (c.rows > 2) {
        cv::Mat d = g(cv::Rect(inner.x, inner.y + 2, inner.width, inner.height - 2)) - g(cv::Rect(inner.x, inner.y, inner.width, inner.height - 2));
        s += d.dot(d);
        n += long(d.total());
      }
      return n > 0 ? s / double(n) : 0.0;
    }
  }
  return 0.0;
}

}  // namespace md::focus
