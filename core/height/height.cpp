#include <chrono>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/height/height.hpp"
#include "core/height/weighted_ls.hpp"
#include "core/util/error.hpp"

namespace md::height {

const char* methodName(Method m) { return m == Method::Dct ? "dct" : "bni"; }

Method parseMethod(const std::string& s) {
  if (s == "dct") return Method::Dct;
  if (s == "bni") return Method::Bni;
  throw InputError("integrate", "method", "expected \"dct\" or \"bni\", got \"" + s + "\"");
}

void IntegrateOptions::validate() const {
  auto bad = [](const char* f, const std::string& r) { throw InputError("integrate options", f, r); };
  if (!(pitch_um > 0) || !std::isfinite(pitch_um)) bad("pitch_um", "must be positive and finite");
  if (!(max_slope > 0)) bad("max_slope", "must be positive");
  if (!mask.empty() && mask.type() != CV_8UC1) bad("mask", "must be an 8-bit single-channel image");
  if (!(bni_k > 0)) bad("bni_k", "must be positive");
  if (bni_iterations < 1 || bni_iterations > 1000) bad("bni_iterations", "must be in 1..1000");
  if (cg_iterations < 1 || cg_iterations > 100000) bad("cg_iterations", "must be in 1..100000");
  if (!(cg_tolerance > 0)) bad("cg_tolerance", "must be positive");
  if (!(bni_stop >= 0)) bad("bni_stop", "must be >= 0");
}

void gradientsFromNormals(const cv::Mat& normals, double max_slope, cv::Mat& p, cv::Mat& q, cv::Mat* bad) {
  if (normals.empty() || normals.type() != CV_32FC3) throw InputError("normals", "", "expected a CV_32FC3 normal map");
  p.create(normals.size(), CV_32F);
  q.create(normals.size(), CV_32F);
  if (bad) bad->create(normals.size(), CV_8U);
  const float ms = static_cast<float>(max_slope);
  cv::parallel_for_(cv::Range(0, normals.rows), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      const cv::Vec3f* n = normals.ptr<cv::Vec3f>(r);
      float* pr = p.ptr<float>(r);
      float* qr = q.ptr<float>(r);
      uint8_t* br = bad ? bad->ptr<uint8_t>(r) : nullptr;
      for (int c = 0; c < normals.cols; ++c) {
        const cv::Vec3f v = n[c];
        const bool ok = std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) && v[2] > 1e-6f;
        if (!ok) {
          pr[c] = qr[c] = 0.f;
        } else {
          pr[c] = std::clamp(-v[0] / v[2], -ms, ms);
          qr[c] = std::clamp(v[1] / v[2], -ms, ms);
        }
        if (br) br[c] = ok ? 0 : 255;
      }
    }
  });
}

cv::Mat integrateNormals(const cv::Mat& normals, const IntegrateOptions& opt, IntegrateReport* report,
                         const ProgressFn& progress, const CancelToken* cancel) {
  opt.validate();
  const auto t0 = std::chrono::steady_clock::now();
  if (!opt.mask.empty() && opt.mask.size() != normals.size())
    throw InputError("integrate", "mask", "mask size differs from the normal map's");
  cv::Mat p, q, bad;
  gradientsFromNormals(normals, opt.max_slope, p, q, &bad);
  IntegrateReport rep;
  rep.bad_normals = cv::countNonZero(bad);
  if (progress) progress(0.05, "poisson (dct)");
  cv::Mat z = poissonDct(p, q);
  const bool masked = !opt.mask.empty() && static_cast<size_t>(cv::countNonZero(opt.mask)) < opt.mask.total();
  if (masked || opt.method == Method::Bni) {
    detail::WeightedOptions w;
    w.bni_k = opt.bni_k;
    w.cg_tolerance = opt.cg_tolerance;
    w.stop = opt.bni_stop;
    if (opt.method == Method::Bni) {
      w.reweight = true;
      w.reweight_first = !masked;  // the unmasked DCT solution is already the uniform solve
      w.rounds = opt.bni_iterations;
      w.cg_iterations = opt.cg_iterations;
    } else {
      w.rounds = 1;
      w.cg_iterations = std::max(opt.cg_iterations, 200);
    }
    if (progress) progress(0.2, opt.method == Method::Bni ? "bilateral re-weighting" : "masked solve");
    detail::WeightedReport wr;
    z = detail::weightedIntegrate(p, q, masked ? opt.mask : cv::Mat(), z, w, &wr, cancel);
    rep.iterations = opt.method == Method::Bni ? wr.rounds : 0;
    rep.cg_iterations = wr.cg_iterations;
  }
  // To µm, zero mean inside the mask, 0 outside.
  cv::Mat out = z * opt.pitch_um;
  cv::Mat m = masked ? (opt.mask != 0) : cv::Mat(out.size(), CV_8U, cv::Scalar(255));
  const double mean = cv::mean(out, m)[0];
  out -= mean;
  if (masked) out.setTo(0, opt.mask == 0);
  double lo = 0, hi = 0;
  cv::minMaxLoc(out, &lo, &hi, nullptr, nullptr, m);
  rep.relief_um = hi - lo;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (progress) progress(1.0, "done");
  if (report) *report = rep;
  return out;
}

HeightError heightError(const cv::Mat& h, const cv::Mat& gt, const cv::Mat& mask) {
  if (h.type() != CV_32FC1 || gt.type() != CV_32FC1 || h.size() != gt.size())
    throw InputError("height error", "", "needs two single-channel float height maps of one size");
  if (!mask.empty() && (mask.size() != h.size() || mask.type() != CV_8UC1))
    throw InputError("height error", "mask", "mask must be CV_8UC1 of the height map's size");
  HeightError e;
  double sum = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
  long long n = 0;
  for (int r = 0; r < h.rows; ++r)
    for (int c = 0; c < h.cols; ++c) {
      if (!mask.empty() && !mask.at<uint8_t>(r, c)) continue;
      const double t = gt.at<float>(r, c);
      sum += h.at<float>(r, c) - t;
      lo = std::min(lo, t);
      hi = std::max(hi, t);
      ++n;
    }
  e.pixels = n;
  if (n == 0) return e;
  e.offset_um = sum / double(n);
  double ss = 0;
  for (int r = 0; r < h.rows; ++r)
    for (int c = 0; c < h.cols; ++c) {
      if (!mask.empty() && !mask.at<uint8_t>(r, c)) continue;
      const double d = h.at<float>(r, c) - gt.at<float>(r, c) - e.offset_um;
      ss += d * d;
    }
  e.rms_um = std::sqrt(ss / double(n));
  e.relief_um = hi - lo;
  e.rms_percent = e.relief_um > 0 ? 100.0 * e.rms_um / e.relief_um : 0.0;
  return e;
}

cv::Mat normalsFromHeight(const cv::Mat& height_um, double pitch_um) {
  if (height_um.empty() || height_um.type() != CV_32FC1) throw InputError("normalsFromHeight", "", "expected CV_32FC1");
  cv::Mat n(height_um.size(), CV_32FC3);
  const int H = height_um.rows, W = height_um.cols;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const int cl = std::max(c - 1, 0), cr = std::min(c + 1, W - 1);
      const int ru = std::max(r - 1, 0), rd = std::min(r + 1, H - 1);
      const double dzdc = (height_um.at<float>(r, cr) - height_um.at<float>(r, cl)) / ((cr - cl) * pitch_um);
      const double dzdr = (height_um.at<float>(rd, c) - height_um.at<float>(ru, c)) / ((rd - ru) * pitch_um);
      // dz/dx = dz/dcol, dz/dy = -dz/drow
      Eigen::Vector3d v(-dzdc, dzdr, 1.0);
      v.normalize();
      n.at<cv::Vec3f>(r, c) = cv::Vec3f(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
    }
  return n;
}

}  // namespace md::height
