#include "core/calibration/deconvolution.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/util/error.hpp"
#include "core/util/json_util.hpp"

namespace md::calibration {
namespace {

constexpr double kMaxSigmaPx = 20.0;  // beyond this the PSF is not an optical blur we can undo

void blur(const cv::Mat& src, cv::Mat& dst, double sigma) {
  const int half = std::max(1, int(std::ceil(4.0 * sigma)));
  cv::GaussianBlur(src, dst, cv::Size(2 * half + 1, 2 * half + 1), sigma, sigma, cv::BORDER_REFLECT);
}

// div(grad u / |grad u|_eps): forward differences for the gradient (0 across the last row and
// column), backward differences for the divergence, so that it is the adjoint pair of the discrete
// total variation's gradient.
void tvDivergence(const cv::Mat& u, cv::Mat& div, float eps) {
  const int H = u.rows, W = u.cols;
  cv::Mat nx(H, W, CV_32F), ny(H, W, CV_32F);
  const float eps2 = eps * eps;
  for (int y = 0; y < H; ++y) {
    const float* r = u.ptr<float>(y);
    const float* rn = u.ptr<float>(std::min(y + 1, H - 1));
    float* px = nx.ptr<float>(y);
    float* py = ny.ptr<float>(y);
    for (int x = 0; x < W; ++x) {
      const float gx = x + 1 < W ? r[x + 1] - r[x] : 0.0f;
      const float gy = rn[x] - r[x];
      const float inv = 1.0f / std::sqrt(gx * gx + gy * gy + eps2);
      px[x] = gx * inv;
      py[x] = gy * inv;
    }
  }
  div.create(H, W, CV_32F);
  for (int y = 0; y < H; ++y) {
    const float* px = nx.ptr<float>(y);
    const float* py = ny.ptr<float>(y);
    const float* pyu = y > 0 ? ny.ptr<float>(y - 1) : nullptr;
    float* d = div.ptr<float>(y);
    for (int x = 0; x < W; ++x) {
      const float dxv = (x + 1 < W ? px[x] : 0.0f) - (x > 0 ? px[x - 1] : 0.0f);
      const float dyv = (y + 1 < H ? py[x] : 0.0f) - (pyu ? pyu[x] : 0.0f);
      d[x] = dxv + dyv;
    }
  }
}

cv::Mat deconvolvePlane(const cv::Mat& observed, double sigma, int iterations, double tvWeight) {
  double peak = 0;
  cv::minMaxLoc(observed, nullptr, &peak);
  if (!(peak > 0)) return observed.clone();
  const float floor = float(1e-12 * peak);
  // The TV term's smoothing of |grad u|: a thousandth of the mean level, so the term is the same
  // for an image in DN/s as in [0, 1].
  const float eps = float(std::max(1e-3 * cv::mean(observed)[0], 1e-12 * peak));
  const float lambda = float(tvWeight);
  cv::Mat u = observed.clone(), est, ratio, back, div;
  for (int it = 0; it < iterations; ++it) {
    blur(u, est, sigma);
    cv::max(est, floor, est);
    cv::divide(observed, est, ratio);
    blur(ratio, back, sigma);
    if (lambda > 0) {
      tvDivergence(u, div, eps);
      for (int y = 0; y < u.rows; ++y) {
        float* pu = u.ptr<float>(y);
        const float* pb = back.ptr<float>(y);
        const float* pd = div.ptr<float>(y);
        for (int x = 0; x < u.cols; ++x) pu[x] = pu[x] * pb[x] / (1.0f - lambda * pd[x]);
      }
    } else {
      u = u.mul(back);
    }
  }
  return u;
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

void DeconvolutionOptions::validate() const {
  for (double s : sigma_px)
    if (!std::isfinite(s) || s < 0 || s > kMaxSigmaPx)
      throw InputError("deconvolution", "sigma_px", "must be in [0, 20] px, got " + fmt(s));
  if (iterations < 1) throw InputError("deconvolution", "iterations", "needs at least one iteration");
  if (iterations > 1000) throw InputError("deconvolution", "iterations", "at most 1000, got " + std::to_string(iterations));
  if (!std::isfinite(tv_weight) || tv_weight < 0 || tv_weight >= 0.25)
    throw InputError("deconvolution", "tv_weight", "must be in [0, 0.25), got " + fmt(tv_weight));
}

nlohmann::json DeconvolutionOptions::toJson() const {
  return {{"method", tv_weight > 0 ? "richardson-lucy-tv" : "richardson-lucy"},
          {"psf", "gaussian"},
          {"sigma_px", {{"r", sigma_px[0]}, {"g", sigma_px[1]}, {"b", sigma_px[2]}}},
          {"iterations", iterations},
          {"tv_weight", tv_weight}};
}

cv::Mat deconvolve(const cv::Mat& image, const DeconvolutionOptions& opt) {
  if (image.empty()) throw InputError("deconvolution", "image", "the image is empty");
  if (image.channels() != 1 && image.channels() != 3)
    throw InputError("deconvolution", "image",
                     "expected a grey or RGB image, got " + std::to_string(image.channels()) + " channels");
  opt.validate();
  cv::Mat f;
  image.convertTo(f, CV_32F);
  if (!cv::checkRange(f)) throw InputError("deconvolution", "image", "the image has non-finite values");
  std::vector<cv::Mat> planes;
  cv::split(f, planes);
  // The channels are independent: one worker each.
  cv::parallel_for_(cv::Range(0, int(planes.size())), [&](const cv::Range& r) {
    for (int c = r.start; c < r.end; ++c) {
      cv::max(planes[size_t(c)], 0.0, planes[size_t(c)]);
      const double sigma = opt.sigma_px[size_t(c)];
      if (sigma > 0) planes[size_t(c)] = deconvolvePlane(planes[size_t(c)], sigma, opt.iterations, opt.tv_weight);
    }
  });
  cv::Mat out;
  cv::merge(planes, out);
  return out;
}

cv::Mat deconvolveRichardsonLucy(const cv::Mat& image, const std::array<double, 3>& sigma_px_rgb, int iterations) {
  DeconvolutionOptions opt;
  opt.sigma_px = sigma_px_rgb;
  opt.iterations = iterations;
  opt.tv_weight = 0;
  return deconvolve(image, opt);
}

std::array<double, 3> psfSigmaFromJson(const nlohmann::json& doc, const std::string& source) {
  // Where the PSF is: the report itself, a "resolution" section, or a calibration file's
  // sections.resolution.
  const nlohmann::json* holder = &doc;
  std::string where;
  if (doc.is_object() && !doc.contains("psf_sigma_px")) {
    if (doc.contains("resolution") && doc["resolution"].is_object()) {
      holder = &doc["resolution"];
      where = "/resolution";
    } else if (doc.contains("sections") && doc["sections"].is_object() && doc["sections"].contains("resolution") &&
               doc["sections"]["resolution"].is_object()) {
      holder = &doc["sections"]["resolution"];
      where = "/sections/resolution";
    }
  }
  where += "/psf_sigma_px";
  if (!holder->is_object() || !holder->contains("psf_sigma_px"))
    throw InputError(source, where,
                     "no PSF: expected the report of `microdome calibrate mtf --json` (psf_sigma_px {lum, r, g, b}) or a "
                     "calibration file with a resolution section");
  const nlohmann::json& p = (*holder)["psf_sigma_px"];
  auto check = [&](const nlohmann::json& v, const std::string& field) {
    if (!v.is_number()) throw InputError(source, field, "must be a number of pixels");
    const double s = v.get<double>();
    if (!std::isfinite(s) || s < 0 || s > kMaxSigmaPx)
      throw InputError(source, field, "must be in [0, 20] px, got " + fmt(s));
    return s;
  };
  if (p.is_array()) {  // [r, g, b], or [sigma] for a grey image
    if (p.size() == 3) return {check(p[0], where + "/0"), check(p[1], where + "/1"), check(p[2], where + "/2")};
    if (p.size() == 1) {
      const double s = check(p[0], where + "/0");
      return {s, s, s};
    }
    throw InputError(source, where, "expected [r, g, b] or [sigma], got " + std::to_string(p.size()) + " values");
  }
  if (!p.is_object()) throw InputError(source, where, "expected {r, g, b} (and lum) or [r, g, b]");
  auto sigmaOf = [&](const char* name) -> std::optional<double> {
    if (!p.contains(name) || p[name].is_null()) return std::nullopt;
    return check(p[name], where + "/" + name);
  };
  const auto r = sigmaOf("r"), g = sigmaOf("g"), b = sigmaOf("b"), lum = sigmaOf("lum");
  if (r && g && b) return {*r, *g, *b};
  if (!r && !g && !b && lum) return {*lum, *lum, *lum};  // a grey image's report
  throw InputError(source, where, "needs r, g and b (or lum alone, for a grey image)");
}

std::array<double, 3> readPsfSigmaFile(const std::filesystem::path& path) {
  // A calibration folder stands for its calibration.json.
  const std::filesystem::path file = std::filesystem::is_directory(path) ? path / "calibration.json" : path;
  return psfSigmaFromJson(readJsonFile(file), file.string());
}

}  // namespace md::calibration
