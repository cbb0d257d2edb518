#include "core/relight/enhance.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/relight/edits.hpp"
#include "core/relight/render.hpp"
#include "core/util/error.hpp"

namespace md::relight {
namespace {

void checkBlur(const char* where, double sigma_px, double amount, const char* amountName) {
  if (!(sigma_px > 0) || sigma_px > 200) throw InputError(where, "radius", "sigma must be in (0, 200] pixels");
  if (!std::isfinite(amount) || amount < 0 || amount > 100) throw InputError(where, amountName, "must be in [0, 100]");
}

cv::Mat blur(const cv::Mat& m, double sigma) {
  cv::Mat out;
  cv::GaussianBlur(m, out, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
  return out;
}

void checkNormals(const char* where, const cv::Mat& n) {
  if (n.empty() || n.type() != CV_32FC3) throw InputError(where, "normals", "expected a CV_32FC3 normal map");
}

}  // namespace

svbrdf::Svbrdf specularEnhance(const svbrdf::Svbrdf& s, const SpecularEnhancement& opt) {
  validateSvbrdf(s, "specular enhancement");
  if (opt.basis < -1 || opt.basis >= s.K())
    throw InputError("specular enhancement", "basis", "basis " + std::to_string(opt.basis) + " out of range (" + std::to_string(s.K()) + " bases)");
  if (!(opt.sharpen > 0) || opt.sharpen > 50) throw InputError("specular enhancement", "sharpen", "must be in (0, 50]");
  if (!(opt.specular_gain > 0) || !std::isfinite(opt.specular_gain)) throw InputError("specular enhancement", "specular_gain", "must be positive");
  if (!(opt.min_specular >= 0) || !std::isfinite(opt.min_specular)) throw InputError("specular enhancement", "min_specular", "must be >= 0");
  if (!(opt.diffuse_scale >= 0 && opt.diffuse_scale <= 1)) throw InputError("specular enhancement", "diffuse_scale", "must be in [0, 1]");
  svbrdf::Svbrdf out = s;
  for (int k = 0; k < s.K(); ++k) {
    if (opt.basis >= 0 && k != opt.basis) continue;
    svbrdf::Basis& b = out.bases[size_t(k)];
    const bool matte = b.specular <= 0 || svbrdf::ndfProjectedIntegral(b.ndf) <= 0;
    if (matte) {
      const svbrdf::Basis lobe = svbrdf::makeBeckmannBasis(b.diffuse_rgb, 0.0, 0.2);
      b.ndf = lobe.ndf;
      b.shadowing_table = lobe.shadowing_table;
      b.shadowing_from_ndf = true;
      b.ndf_per_channel = false;
    }
    editNdf(b, 1.0 / opt.sharpen, 0.0);
    b.specular = std::max(opt.min_specular, b.specular * opt.specular_gain);
    b.fresnel_rgb = Eigen::Vector3d::Ones();
    b.fresnel_slope = 0;
    b.diffuse_rgb *= opt.diffuse_scale;
    if (b.ndf_per_channel) {  // a white mirror: one lobe, the mean of the channels'
      b.ndf_per_channel = false;
      if (b.shadowing_from_ndf) svbrdf::refreshShadowing(b);
    }
  }
  return out;
}

cv::Mat unsharpLuminance(const cv::Mat& rgb, double sigma_px, double amount) {
  if (rgb.empty() || rgb.type() != CV_32FC3) throw InputError("unsharp luminance", "image", "expected a CV_32FC3 image");
  checkBlur("unsharp luminance", sigma_px, amount, "amount");
  cv::Mat Y;
  cv::transform(rgb, Y, cv::Matx13f(0.2126f, 0.7152f, 0.0722f));
  const cv::Mat Yb = blur(Y, sigma_px);
  cv::Mat out(rgb.size(), CV_32FC3);
  const float a = float(amount);
  for (int r = 0; r < rgb.rows; ++r) {
    const cv::Vec3f* src = rgb.ptr<cv::Vec3f>(r);
    const float* y = Y.ptr<float>(r);
    const float* yb = Yb.ptr<float>(r);
    cv::Vec3f* dst = out.ptr<cv::Vec3f>(r);
    for (int c = 0; c < rgb.cols; ++c) {
      const float y2 = std::max(0.0f, y[c] + a * (y[c] - yb[c]));
      dst[c] = y[c] > 1e-12f ? src[c] * (y2 / y[c]) : cv::Vec3f(y2, y2, y2);
    }
  }
  return out;
}

cv::Mat unsharpNormals(const cv::Mat& normals, double sigma_px, double amount) {
  checkNormals("unsharp normals", normals);
  checkBlur("unsharp normals", sigma_px, amount, "amount");
  const cv::Mat nb = blur(normals, sigma_px);
  cv::Mat out(normals.size(), CV_32FC3);
  const float a = float(amount);
  for (int r = 0; r < normals.rows; ++r) {
    const cv::Vec3f* n = normals.ptr<cv::Vec3f>(r);
    const cv::Vec3f* b = nb.ptr<cv::Vec3f>(r);
    cv::Vec3f* dst = out.ptr<cv::Vec3f>(r);
    for (int c = 0; c < normals.cols; ++c) {
      if (cv::norm(n[c]) < 1e-9) {
        dst[c] = cv::Vec3f(0, 0, 0);
        continue;
      }
      cv::Vec3f v = n[c] + a * (n[c] - b[c]);
      v[2] = std::max(v[2], 0.05f * float(cv::norm(v)));
      const double len = cv::norm(v);
      dst[c] = len > 1e-9 ? v * float(1.0 / len) : n[c];
    }
  }
  return out;
}

cv::Mat diffuseGainNormals(const cv::Mat& normals, double sigma_px, double gain) {
  checkNormals("diffuse gain", normals);
  checkBlur("diffuse gain", sigma_px, gain, "gain");
  cv::Mat p(normals.size(), CV_32FC2);
  for (int r = 0; r < normals.rows; ++r) {
    const cv::Vec3f* n = normals.ptr<cv::Vec3f>(r);
    cv::Vec2f* d = p.ptr<cv::Vec2f>(r);
    for (int c = 0; c < normals.cols; ++c) {
      const float z = std::max(n[c][2], 0.05f);
      d[c] = cv::Vec2f(-n[c][0] / z, -n[c][1] / z);
    }
  }
  const cv::Mat pm = blur(p, sigma_px);
  cv::Mat out(normals.size(), CV_32FC3);
  const float g = float(gain);
  for (int r = 0; r < normals.rows; ++r) {
    const cv::Vec3f* n = normals.ptr<cv::Vec3f>(r);
    const cv::Vec2f* s = p.ptr<cv::Vec2f>(r);
    const cv::Vec2f* m = pm.ptr<cv::Vec2f>(r);
    cv::Vec3f* dst = out.ptr<cv::Vec3f>(r);
    for (int c = 0; c < normals.cols; ++c) {
      if (cv::norm(n[c]) < 1e-9) {
        dst[c] = cv::Vec3f(0, 0, 0);
        continue;
      }
      const cv::Vec2f q = m[c] + g * (s[c] - m[c]);
      const cv::Vec3f v(-q[0], -q[1], 1.0f);
      dst[c] = v * float(1.0 / cv::norm(v));
    }
  }
  return out;
}

svbrdf::Svbrdf diffuseGainView(const svbrdf::Svbrdf& s, double sigma_px, double gain) {
  validateSvbrdf(s, "diffuse gain");
  svbrdf::Svbrdf out = s;
  out.normals = diffuseGainNormals(s.normals, sigma_px, gain);
  for (svbrdf::Basis& b : out.bases) b.specular = 0;
  return out;
}

}  // namespace md::relight
