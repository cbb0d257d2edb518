#include "core/export/ptm.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/relight/render.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"

namespace md::rti {
namespace fs = std::filesystem;

namespace {

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw IoError(p.string(), "", "cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Cursor {
  const std::string& b;
  size_t at = 0;
  const fs::path& path;
  std::string line(const std::string& what) {
    // a header line; PTM writers end them with "\n" (some with "\r\n" or trailing blanks)
    const size_t e = b.find('\n', at);
    if (e == std::string::npos || e - at > 4096)
      throw InputError(path.string(), what, "the header ends before its " + what + " line");
    std::string l = b.substr(at, e - at);
    at = e + 1;
    while (!l.empty() && (l.back() == '\r' || l.back() == ' ' || l.back() == '\t')) l.pop_back();
    return l;
  }
};

std::vector<double> numbers(const std::string& l) {
  std::istringstream ss(l);
  std::vector<double> v;
  double x;
  while (ss >> x) v.push_back(x);
  return v;
}

}  // namespace

Ptm readPtm(const fs::path& path) {
  const std::string b = readAll(path);
  Cursor cur{b, 0, path};
  const std::string version = cur.line("version");
  if (version != "PTM_1.2" && version != "PTM_1.1")
    throw InputError(path.string(), "version", "is not a PTM file (its first line is not PTM_1.2 or PTM_1.1)");
  const std::string fmt = cur.line("format");
  Ptm p;
  if (fmt == "PTM_FORMAT_LRGB") p.kind = Ptm::Kind::Lrgb;
  else if (fmt == "PTM_FORMAT_RGB") p.kind = Ptm::Kind::Rgb;
  else
    throw InputError(path.string(), "format",
                     "'" + fmt + "' is not supported (PTM_FORMAT_LRGB and PTM_FORMAT_RGB without compression are)");
  auto dim = [&](const std::string& what) {
    const auto v = numbers(cur.line(what));
    if (v.size() != 1 || v[0] < 1 || v[0] > 1e6 || v[0] != std::floor(v[0]))
      throw InputError(path.string(), what, "expected a positive integer");
    return int(v[0]);
  };
  p.width = dim("width");
  p.height = dim("height");
  auto sc = numbers(cur.line("scale"));
  std::vector<double> bi;
  if (sc.size() == 12) {  // scales and biases on one line
    bi.assign(sc.begin() + 6, sc.end());
    sc.resize(6);
  } else {
    bi = numbers(cur.line("bias"));
  }
  if (sc.size() != 6 || bi.size() != 6) throw InputError(path.string(), "scale", "expected 6 scales and 6 biases");
  for (int i = 0; i < 6; ++i) p.scale[size_t(i)] = sc[size_t(i)], p.bias[size_t(i)] = bi[size_t(i)];
  const size_t W = size_t(p.width), H = size_t(p.height), n = W * H;
  const bool v12 = version == "PTM_1.2";
  const size_t need = p.kind == Ptm::Kind::Lrgb ? n * 9 : n * 18;
  if (b.size() - cur.at < need)
    throw InputError(path.string(), "payload",
                     "is truncated: " + std::to_string(b.size() - cur.at) + " bytes for " + std::to_string(need) +
                         " (" + std::to_string(p.width) + "x" + std::to_string(p.height) + ")");
  const auto* u = reinterpret_cast<const unsigned char*>(b.data() + cur.at);
  auto coef = [&](unsigned char raw, int i) { return float((double(raw) - p.bias[size_t(i)]) * p.scale[size_t(i)]); };
  if (p.kind == Ptm::Kind::Lrgb) {
    cv::Mat c(p.height, p.width, CV_32FC(6));
    p.rgb.create(p.height, p.width, CV_8UC3);
    const size_t stride = v12 ? 6 : 9;  // PTM_1.1 interleaves the RGB bytes with the coefficients
    for (size_t fr = 0; fr < H; ++fr) {
      const int r = int(H - 1 - fr);
      for (size_t x = 0; x < W; ++x) {
        const unsigned char* px = u + (fr * W + x) * stride;
        float* dst = c.ptr<float>(r) + 6 * x;
        for (int i = 0; i < 6; ++i) dst[i] = coef(px[i], i);
        const unsigned char* rgb = v12 ? u + n * 6 + (fr * W + x) * 3 : px + 6;
        p.rgb.at<cv::Vec3b>(r, int(x)) = cv::Vec3b(rgb[0], rgb[1], rgb[2]);
      }
    }
    p.coeffs = {c};
  } else {
    for (int ch = 0; ch < 3; ++ch) {
      cv::Mat c(p.height, p.width, CV_32FC(6));
      for (size_t fr = 0; fr < H; ++fr) {
        const int r = int(H - 1 - fr);
        for (size_t x = 0; x < W; ++x) {
          const unsigned char* px = u + size_t(ch) * n * 6 + (fr * W + x) * 6;
          float* dst = c.ptr<float>(r) + 6 * x;
          for (int i = 0; i < 6; ++i) dst[i] = coef(px[i], i);
        }
      }
      p.coeffs.push_back(c);
    }
  }
  return p;
}

void writePtm(const fs::path& path, Ptm& p) {
  const bool lrgb = p.kind == Ptm::Kind::Lrgb;
  if (p.coeffs.size() != (lrgb ? 1u : 3u)) throw InputError(path.string(), "", "a PTM needs 1 (LRGB) or 3 (RGB) coefficient images");
  const size_t W = size_t(p.width), H = size_t(p.height), n = W * H;
  // one scale and bias per coefficient over the image (and the three channels)
  std::array<double, 6> lo, hi;
  lo.fill(1e300);
  hi.fill(-1e300);
  for (const auto& c : p.coeffs)
    for (int r = 0; r < p.height; ++r) {
      const float* a = c.ptr<float>(r);
      for (size_t x = 0; x < W * 6; ++x) {
        lo[x % 6] = std::min(lo[x % 6], double(a[x]));
        hi[x % 6] = std::max(hi[x % 6], double(a[x]));
      }
    }
  for (int i = 0; i < 6; ++i) {
    const double span = std::max(hi[size_t(i)] - lo[size_t(i)], 1e-6);
    p.scale[size_t(i)] = span / 254.0;
    p.bias[size_t(i)] = std::round(-lo[size_t(i)] / p.scale[size_t(i)]);
  }
  std::ostringstream hd;
  hd.precision(9);
  hd << "PTM_1.2\n" << (lrgb ? "PTM_FORMAT_LRGB" : "PTM_FORMAT_RGB") << "\n" << W << "\n" << H << "\n";
  for (int i = 0; i < 6; ++i) hd << p.scale[size_t(i)] << (i < 5 ? " " : "\n");
  for (int i = 0; i < 6; ++i) hd << int(p.bias[size_t(i)]) << (i < 5 ? " " : "\n");
  std::string out = hd.str();
  out.reserve(out.size() + n * (lrgb ? 9 : 18));
  for (const auto& c : p.coeffs)
    for (size_t fr = 0; fr < H; ++fr) {
      const float* a = c.ptr<float>(int(H - 1 - fr));
      for (size_t x = 0; x < W * 6; ++x) {
        const int i = int(x % 6);
        const double raw = std::round(a[x] / p.scale[size_t(i)] + p.bias[size_t(i)]);
        out.push_back(char(static_cast<unsigned char>(std::clamp(raw, 0.0, 255.0))));
      }
    }
  if (lrgb)
    for (size_t fr = 0; fr < H; ++fr)
      for (size_t x = 0; x < W; ++x) {
        const auto v = p.rgb.at<cv::Vec3b>(int(H - 1 - fr), int(x));
        out.push_back(char(v[0]));
        out.push_back(char(v[1]));
        out.push_back(char(v[2]));
      }
  writeFileAtomic(path, out);
}

cv::Mat evaluatePtm(const Ptm& p, double lu, double lv) {
  const float m[6] = {float(lu * lu), float(lv * lv), float(lu * lv), float(lu), float(lv), 1.0f};
  cv::Mat out(p.height, p.width, CV_32FC3);
  for (int r = 0; r < p.height; ++r)
    for (int x = 0; x < p.width; ++x) {
      auto& o = out.at<cv::Vec3f>(r, x);
      if (p.kind == Ptm::Kind::Lrgb) {
        const float* a = p.coeffs[0].ptr<float>(r) + 6 * x;
        float L = 0;
        for (int i = 0; i < 6; ++i) L += a[i] * m[i];
        const auto c = p.rgb.at<cv::Vec3b>(r, x);
        for (int k = 0; k < 3; ++k) o[k] = float(c[k]) * L / (255.0f * 255.0f);
      } else {
        for (int k = 0; k < 3; ++k) {
          const float* a = p.coeffs[size_t(k)].ptr<float>(r) + 6 * x;
          float L = 0;
          for (int i = 0; i < 6; ++i) L += a[i] * m[i];
          o[k] = L / 255.0f;
        }
      }
    }
  return out;
}

std::vector<cv::Vec3d> hemisphereLights(int n, double min_el_deg) {
  std::vector<cv::Vec3d> v;
  const double zmin = std::sin(min_el_deg * M_PI / 180), ga = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (1 - zmin) * (i + 0.5) / n;  // uniform in solid angle above min elevation
    const double rr = std::sqrt(std::max(0.0, 1 - z * z));
    v.emplace_back(rr * std::cos(ga * i), rr * std::sin(ga * i), z);
  }
  return v;
}

Ptm fitLrgbPtm(const svbrdf::Svbrdf& fit, const Rig& grid, const std::vector<cv::Vec3d>& lights, double* exposure,
               const std::function<void(int, int)>& progress) {
  const int nl = int(lights.size());
  if (nl < 6) throw InputError("", "--ptm-lights", "a PTM needs at least 6 lights");
  Eigen::MatrixXd A(nl, 6);
  for (int l = 0; l < nl; ++l) {
    const double u = lights[size_t(l)][0], v = lights[size_t(l)][1];
    A.row(l) << u * u, v * v, u * v, u, v, 1;
  }
  const Eigen::MatrixXd P = (A.transpose() * A).ldlt().solve(A.transpose());  // 6 x nl
  const int W = fit.normals.cols, H = fit.normals.rows;
  cv::Mat a = cv::Mat::zeros(H, W, CV_32FC(6)), mean = cv::Mat::zeros(H, W, CV_32FC3);
  for (int l = 0; l < nl; ++l) {
    relight::RenderLight L;
    L.kind = relight::RenderLight::Kind::Directional;
    L.direction = Eigen::Vector3d(lights[size_t(l)][0], lights[size_t(l)][1], lights[size_t(l)][2]).normalized();
    const cv::Mat img = relight::render(fit, grid, L);
    for (int r = 0; r < H; ++r) {
      const auto* px = img.ptr<cv::Vec3f>(r);
      float* ar = a.ptr<float>(r);
      auto* mr = mean.ptr<cv::Vec3f>(r);
      for (int x = 0; x < W; ++x) {
        const double Y = 0.2126 * px[x][0] + 0.7152 * px[x][1] + 0.0722 * px[x][2];
        for (int i = 0; i < 6; ++i) ar[6 * x + i] += float(P(i, l) * Y);
        mr[x] += px[x] / float(nl);
      }
    }
    if (progress) progress(l + 1, nl);
  }
  // head-on value of the largest channel, per pixel: a5 * max(mean) / Y(mean)
  std::vector<float> head;
  head.reserve(size_t(W) * size_t(H));
  cv::Mat gain(H, W, CV_32F);
  for (int r = 0; r < H; ++r)
    for (int x = 0; x < W; ++x) {
      const auto c = mean.at<cv::Vec3f>(r, x);
      const double Y = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
      const double mx = std::max({c[0], c[1], c[2]});
      const float g = Y > 0 ? float(mx / Y) : 0.0f;
      gain.at<float>(r, x) = g;
      head.push_back(a.ptr<float>(r)[6 * x + 5] * g);
    }
  const size_t k = std::min(head.size() - 1, size_t(0.995 * double(head.size())));
  std::nth_element(head.begin(), head.begin() + long(k), head.end());
  const double expo = head[k] > 0 ? 0.9 / head[k] : 1.0;
  if (exposure) *exposure = expo;
  Ptm p;
  p.kind = Ptm::Kind::Lrgb;
  p.width = W;
  p.height = H;
  p.rgb.create(H, W, CV_8UC3);
  for (int r = 0; r < H; ++r)
    for (int x = 0; x < W; ++x) {
      const auto c = mean.at<cv::Vec3f>(r, x);
      const float mx = std::max({c[0], c[1], c[2]});
      for (int ch = 0; ch < 3; ++ch)
        p.rgb.at<cv::Vec3b>(r, x)[ch] = mx > 0 ? cv::saturate_cast<uchar>(std::lround(255.0 * c[ch] / mx)) : 0;
      // L = 255 * exposure * max(mean) / Y(mean) * Y(render), so that rgb * L / 255^2 = exposure * render
      float* ar = a.ptr<float>(r) + 6 * x;
      for (int i = 0; i < 6; ++i) ar[i] = float(255.0 * expo * gain.at<float>(r, x) * ar[i]);
    }
  p.coeffs = {a};
  return p;
}

}  // namespace md::rti

namespace md::rti {

std::vector<double> hshBasis(int terms, const cv::Vec3d& light) {
  const double n = cv::norm(light);
  const cv::Vec3d l = n > 0 ? light / n : cv::Vec3d(0, 0, 1);
  double phi = std::atan2(l[1], l[0]);
  if (phi < 0) phi += 2 * M_PI;
  const double c = std::clamp(l[2], 0.0, 1.0);  // cos theta
  const double s = std::sqrt(std::max(0.0, c - c * c));  // sqrt(cos theta - cos^2 theta)
  const double q = c * c - c;                              // -(cos theta - cos^2 theta)
  const double t = 2 * c - 1;
  std::vector<double> h(16);
  h[0] = 1 / std::sqrt(2 * M_PI);
  h[1] = std::sqrt(6 / M_PI) * std::cos(phi) * s;
  h[2] = std::sqrt(3 / (2 * M_PI)) * t;
  h[3] = std::sqrt(6 / M_PI) * std::sin(phi) * s;
  h[4] = std::sqrt(30 / M_PI) * std::cos(2 * phi) * q;
  h[5] = std::sqrt(30 / M_PI) * std::cos(phi) * t * s;
  h[6] = std::sqrt(5 / (2 * M_PI)) * (1 - 6 * c + 6 * c * c);
  h[7] = std::sqrt(30 / M_PI) * std::sin(phi) * t * s;
  h[8] = std::sqrt(30 / M_PI) * std::sin(2 * phi) * q;
  const double s3 = s * s * s, p2 = 1 - 5 * c + 5 * c * c;
  h[9] = 2 * std::sqrt(35 / M_PI) * std::cos(3 * phi) * s3;
  h[10] = std::sqrt(210 / M_PI) * std::cos(2 * phi) * t * q;
  h[11] = 2 * std::sqrt(21 / M_PI) * std::cos(phi) * s * p2;
  h[12] = std::sqrt(7 / (2 * M_PI)) * (-1 + 12 * c - 30 * c * c + 20 * c * c * c);
  h[13] = 2 * std::sqrt(21 / M_PI) * std::sin(phi) * s * p2;
  h[14] = std::sqrt(210 / M_PI) * std::sin(2 * phi) * t * q;
  h[15] = 2 * std::sqrt(35 / M_PI) * std::sin(3 * phi) * s3;
  h.resize(size_t(std::clamp(terms, 0, 16)));
  return h;
}

Hsh readHsh(const fs::path& path) {
  const std::string b = readAll(path);
  Cursor cur{b, 0, path};
  std::string l = cur.line("type");
  while (!l.empty() && l[0] == '#') l = cur.line("type");
  if (numbers(l) != std::vector<double>{3})
    throw InputError(path.string(), "type", "'" + l + "' is not an HSH RTI (type 3)");
  const auto dims = numbers(cur.line("size"));
  if (dims.size() != 3 || dims[0] < 1 || dims[1] < 1 || dims[0] > 1e6 || dims[1] > 1e6 || dims[2] < 1 || dims[2] > 3)
    throw InputError(path.string(), "size", "expected 'width height bands' (1 to 3 bands)");
  const auto basis = numbers(cur.line("basis"));
  if (basis.size() != 3) throw InputError(path.string(), "basis", "expected 'terms basis_type element_size'");
  const int terms = int(basis[0]);
  if (terms != 1 && terms != 4 && terms != 9 && terms != 16)
    throw InputError(path.string(), "terms", "expected 1, 4, 9 or 16 HSH terms, not " + std::to_string(terms));
  if (basis[2] != 1) throw InputError(path.string(), "element_size", "only 1-byte coefficients are supported");
  Hsh h;
  h.width = int(dims[0]);
  h.height = int(dims[1]);
  h.bands = int(dims[2]);
  h.terms = terms;
  const size_t W = size_t(h.width), H = size_t(h.height), T = size_t(terms), Bn = size_t(h.bands);
  const size_t need = 8 * T + W * H * Bn * T;
  if (b.size() - cur.at < need)
    throw InputError(path.string(), "payload",
                     "is truncated: " + std::to_string(b.size() - cur.at) + " bytes for " + std::to_string(need));
  std::vector<float> scale(T), bias(T);
  std::memcpy(scale.data(), b.data() + cur.at, 4 * T);
  std::memcpy(bias.data(), b.data() + cur.at + 4 * T, 4 * T);
  const auto* u = reinterpret_cast<const unsigned char*>(b.data() + cur.at + 8 * T);
  for (size_t band = 0; band < Bn; ++band) h.coeffs.emplace_back(h.height, h.width, CV_32FC(terms));
  for (size_t r = 0; r < H; ++r)
    for (size_t x = 0; x < W; ++x)
      for (size_t band = 0; band < Bn; ++band) {
        float* dst = h.coeffs[band].ptr<float>(int(r)) + T * x;
        const unsigned char* src = u + ((r * W + x) * Bn + band) * T;
        for (size_t k = 0; k < T; ++k) dst[k] = float(src[k]) / 255.0f * scale[k] + bias[k];
      }
  return h;
}

cv::Mat evaluateHsh(const Hsh& h, const cv::Vec3d& light) {
  const auto w = hshBasis(h.terms, light);
  cv::Mat out(h.height, h.width, CV_32FC3);
  for (int r = 0; r < h.height; ++r)
    for (int x = 0; x < h.width; ++x) {
      float v[3] = {0, 0, 0};
      for (int band = 0; band < h.bands; ++band) {
        const float* c = h.coeffs[size_t(band)].ptr<float>(r) + size_t(h.terms) * size_t(x);
        double s = 0;
        for (int k = 0; k < h.terms; ++k) s += c[k] * w[size_t(k)];
        v[band] = float(s);
      }
      if (h.bands == 1) v[1] = v[2] = v[0];
      out.at<cv::Vec3f>(r, x) = cv::Vec3f(v[0], v[1], v[2]);
    }
  return out;
}

}  // namespace md::rti
