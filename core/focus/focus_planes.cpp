#include "core/focus/focus_planes.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/util/error.hpp"

namespace md::focus {

void PlaneChoiceOptions::validate() const {
  if (!(depth_of_field_um > 0 && std::isfinite(depth_of_field_um))) throw InputError("focus planes", "depth_of_field_um", "must be positive");
  if (max_planes < 1 || max_planes > 64) throw InputError("focus planes", "max_planes", "must be 1 .. 64");
  if (!(low_percentile >= 0 && low_percentile < high_percentile && high_percentile <= 100))
    throw InputError("focus planes", "low_percentile", "must satisfy 0 <= low < high <= 100");
  if (!(min_confidence >= 0 && min_confidence <= 1)) throw InputError("focus planes", "min_confidence", "must be 0 .. 1");
}

Json PlaneChoice::toJson() const {
  return {{"planes_um", planes_um}, {"depth_lo_um", depth_lo_um}, {"depth_hi_um", depth_hi_um}, {"needed", needed},
          {"spacing_um", spacing_um}, {"covered_fraction", covered_fraction}};
}

namespace {
double quantile(std::vector<float>& v, double p) {
  const size_t k = std::min(v.size() - 1, size_t(std::lround(p / 100.0 * double(v.size() - 1))));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}
}  // namespace

PlaneChoice choosePlanes(const cv::Mat& depth_um, const cv::Mat& confidence, const PlaneChoiceOptions& o) {
  o.validate();
  if (depth_um.empty() || depth_um.type() != CV_32FC1) throw InputError("focus planes", "depth_um", "needs a CV_32F depth map");
  if (!confidence.empty() && (confidence.size() != depth_um.size() || confidence.type() != CV_32FC1))
    throw InputError("focus planes", "confidence", "must be CV_32F of the depth map's size");
  std::vector<float> all, sure;
  all.reserve(depth_um.total());
  for (int r = 0; r < depth_um.rows; ++r) {
    const float* d = depth_um.ptr<float>(r);
    const float* c = confidence.empty() ? nullptr : confidence.ptr<float>(r);
    for (int x = 0; x < depth_um.cols; ++x) {
      if (!std::isfinite(d[x])) continue;
      all.push_back(d[x]);
      if (!c || c[x] >= o.min_confidence) sure.push_back(d[x]);
    }
  }
  if (all.empty()) throw InputError("focus planes", "depth_um", "the depth map has no finite value");
  // Too few confident pixels (a nearly textureless sample): the whole map.
  std::vector<float>& v = sure.size() >= std::max<size_t>(16, all.size() / 10) ? sure : all;
  PlaneChoice pc;
  pc.depth_lo_um = quantile(v, o.low_percentile);
  pc.depth_hi_um = quantile(v, o.high_percentile);
  const double range = pc.depth_hi_um - pc.depth_lo_um;
  pc.needed = std::max(1, int(std::ceil(range / o.depth_of_field_um - 1e-9)));
  const int n = std::min(pc.needed, o.max_planes);
  const double part = range / n;
  for (int k = 0; k < n; ++k) pc.planes_um.push_back(pc.depth_lo_um + part * (k + 0.5));
  pc.spacing_um = n > 1 ? part : 0.0;
  size_t in = 0;
  for (float d : all) {
    double best = 1e300;
    for (double z : pc.planes_um) best = std::min(best, std::abs(d - z));
    in += best <= 0.5 * o.depth_of_field_um + 1e-9;
  }
  pc.covered_fraction = double(in) / double(all.size());
  return pc;
}

std::vector<cv::Mat> planeWeights(const cv::Mat& depth_um, const std::vector<double>& planes, double smooth_px) {
  if (planes.empty()) throw InputError("focus planes", "planes_um", "no planes");
  if (depth_um.empty() || depth_um.type() != CV_32FC1) throw InputError("focus planes", "depth_um", "needs a CV_32F depth map");
  const size_t n = planes.size();
  std::vector<cv::Mat> w(n);
  for (auto& m : w) m = cv::Mat::zeros(depth_um.size(), CV_32F);
  for (int r = 0; r < depth_um.rows; ++r) {
    const float* d = depth_um.ptr<float>(r);
    for (int x = 0; x < depth_um.cols; ++x) {
      size_t best = n / 2;
      if (std::isfinite(d[x])) {
        double bd = 1e300;
        for (size_t k = 0; k < n; ++k)
          if (std::abs(d[x] - planes[k]) < bd) bd = std::abs(d[x] - planes[k]), best = k;
      }
      w[best].ptr<float>(r)[x] = 1.0f;
    }
  }
  if (n == 1 || smooth_px <= 0) return w;
  cv::Mat sum = cv::Mat::zeros(depth_um.size(), CV_32F);
  for (auto& m : w) {
    cv::GaussianBlur(m, m, cv::Size(0, 0), smooth_px, smooth_px, cv::BORDER_REFLECT);
    sum += m;
  }
  for (auto& m : w) cv::divide(m, sum, m);
  return w;
}

cv::Mat blendPlanes(const std::vector<cv::Mat>& images, const std::vector<cv::Mat>& weights, const std::vector<cv::Mat>& valid,
                    cv::Mat* invalid) {
  if (images.empty() || images.size() != weights.size() || (!valid.empty() && valid.size() != images.size()))
    throw InputError("focus planes", "images", "one image and one weight map per plane");
  const cv::Size sz = images[0].size();
  const int ch = images[0].channels();
  for (size_t k = 0; k < images.size(); ++k) {
    if (images[k].size() != sz || images[k].type() != images[0].type() || images[0].depth() != CV_32F)
      throw InputError("focus planes", "images", "the planes' images must be CV_32F of one size and type");
    if (weights[k].size() != sz || weights[k].type() != CV_32FC1) throw InputError("focus planes", "weights", "must be CV_32F of the images' size");
    if (!valid.empty() && !valid[k].empty() && (valid[k].size() != sz || valid[k].type() != CV_8UC1))
      throw InputError("focus planes", "valid", "must be CV_8U of the images' size");
  }
  cv::Mat out(sz, images[0].type());
  if (invalid) invalid->create(sz, CV_8U);
  const size_t n = images.size();
  cv::parallel_for_(cv::Range(0, sz.height), [&](const cv::Range& rows) {
    std::vector<double> acc(static_cast<size_t>(ch), 0.0);
    auto isValid = [&](size_t k, int r, int x) { return valid.empty() || valid[k].empty() || valid[k].ptr<uchar>(r)[x] > 0; };
    for (int r = rows.start; r < rows.end; ++r) {
      float* o = out.ptr<float>(r);
      uchar* inv = invalid ? invalid->ptr<uchar>(r) : nullptr;
      for (int x = 0; x < sz.width; ++x) {
        // The valid planes with their weights; where they weigh too little (the pixel's own plane has
        // no valid exposure), the valid plane nearest to the heaviest one; where none is valid, all.
        std::fill(acc.begin(), acc.end(), 0.0);
        double ws = 0, wmax = -1;
        size_t kmax = 0;
        for (size_t k = 0; k < n; ++k) {
          const double w = weights[k].ptr<float>(r)[x];
          if (w > wmax) wmax = w, kmax = k;
          if (w <= 0 || !isValid(k, r, x)) continue;
          const float* p = images[k].ptr<float>(r) + x * ch;
          for (int c = 0; c < ch; ++c) acc[size_t(c)] += w * p[c];
          ws += w;
        }
        bool ok = ws >= 0.01;
        if (!ok) {
          std::fill(acc.begin(), acc.end(), 0.0);
          ws = 0;
          for (size_t d = 1; d < n && !ok; ++d)
            for (long k : {long(kmax) - long(d), long(kmax) + long(d)})
              if (!ok && k >= 0 && k < long(n) && isValid(size_t(k), r, x)) {
                const float* p = images[size_t(k)].ptr<float>(r) + x * ch;
                for (int c = 0; c < ch; ++c) acc[size_t(c)] = p[c];
                ws = 1;
                ok = true;
              }
          if (!ok)
            for (size_t k = 0; k < n; ++k) {
              const double w = weights[k].ptr<float>(r)[x];
              const float* p = images[k].ptr<float>(r) + x * ch;
              for (int c = 0; c < ch; ++c) acc[size_t(c)] += w * p[c];
              ws += w;
            }
        }
        for (int c = 0; c < ch; ++c) o[x * ch + c] = ws > 0 ? float(acc[size_t(c)] / ws) : 0.0f;
        if (inv) inv[x] = ok ? 0 : 255;
      }
    }
  });
  return out;
}

}  // namespace md::focus
