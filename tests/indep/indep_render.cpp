// The independent test renderer (see indep_render.hpp). Standard library and OpenCV only.
#include "indep_render.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace indep {
namespace {
constexpr double kPi = 3.14159265358979323846;
double sq(double x) { return x * x; }
}  // namespace

V3 normalized(V3 a) {
  const double l = std::sqrt(dot(a, a));
  return l > 0 ? (1.0 / l) * a : V3{0, 0, 1};
}

double fresnelDielectric(double cos_i, double eta) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const double sin_t2 = (1 - cos_i * cos_i) / (eta * eta);
  if (sin_t2 >= 1) return 1;
  const double cos_t = std::sqrt(1 - sin_t2);
  const double rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const double rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5 * (rs * rs + rp * rp);
}

// The exact reflectance of a conductor (complex index eta + i k) from a medium of index 1.
double fresnelConductor(double cos_i, double eta, double k) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const double c2 = cos_i * cos_i, s2 = 1 - c2;
  const double t0 = eta * eta - k * k - s2;
  const double a2b2 = std::sqrt(t0 * t0 + 4 * eta * eta * k * k);
  const double a = std::sqrt(std::max(0.0, 0.5 * (a2b2 + t0)));
  const double t1 = a2b2 + c2, t2 = 2 * cos_i * a;
  const double rs = (t1 - t2) / (t1 + t2);
  const double t3 = c2 * a2b2 + s2 * s2, t4 = t2 * s2;
  const double rp = rs * (t3 - t4) / (t3 + t4);
  return 0.5 * (rs + rp);
}

double ggxD(V3 h, double ax, double ay) {
  if (h.z <= 0) return 0;
  const double d = sq(h.x / ax) + sq(h.y / ay) + sq(h.z);
  return 1.0 / (kPi * ax * ay * d * d);
}

double ggxLambda(V3 w, double ax, double ay) {
  if (w.z <= 0) return 1e30;
  const double t2a2 = (sq(w.x * ax) + sq(w.y * ay)) / sq(w.z);
  return 0.5 * (-1 + std::sqrt(1 + t2a2));
}

double beckmannD(V3 h, double ax, double ay) {
  if (h.z <= 0) return 0;
  const double z2 = h.z * h.z;
  return std::exp(-(sq(h.x / ax) + sq(h.y / ay)) / z2) / (kPi * ax * ay * z2 * z2);
}

double beckmannLambda(V3 w, double ax, double ay) {
  if (w.z <= 0) return 1e30;
  const double s = std::sqrt(sq(w.x * ax) + sq(w.y * ay));
  if (s < 1e-12) return 0;
  const double a = w.z / s;
  return 0.5 * (std::erf(a) - 1) + std::exp(-a * a) / (2 * a * std::sqrt(kPi));
}

RGB evalBrdf(const Material& m, V3 n, V3 t, V3 wi, V3 wo) {
  const V3 b = cross(n, t);
  auto local = [&](V3 v) { return V3{dot(v, t), dot(v, b), dot(v, n)}; };
  const V3 li = local(wi), lo = local(wo);
  RGB f{m.diffuse[0] / kPi, m.diffuse[1] / kPi, m.diffuse[2] / kPi};
  if (li.z <= 0 || lo.z <= 0) return {0, 0, 0};
  if (m.family == Family::Lambert) return f;
  const V3 h = normalized(li + lo);
  const double cos_d = dot(li, h);
  auto fresnel = [&](int c) {
    return m.conductor ? fresnelConductor(cos_d, m.eta[size_t(c)], m.k[size_t(c)]) : fresnelDielectric(cos_d, m.eta[size_t(c)]);
  };
  double lobe = 0;
  bool withFresnel = true;
  switch (m.family) {
    case Family::GGX:
    case Family::Beckmann: {
      const bool ggx = m.family == Family::GGX;
      const double D = ggx ? ggxD(h, m.alpha_x, m.alpha_y) : beckmannD(h, m.alpha_x, m.alpha_y);
      const double Li = ggx ? ggxLambda(li, m.alpha_x, m.alpha_y) : beckmannLambda(li, m.alpha_x, m.alpha_y);
      const double Lo = ggx ? ggxLambda(lo, m.alpha_x, m.alpha_y) : beckmannLambda(lo, m.alpha_x, m.alpha_y);
      const double G = 1.0 / (1 + Li + Lo);  // height-correlated Smith
      lobe = D * G / (4 * li.z * lo.z);
      break;
    }
    case Family::ABC:
      lobe = m.abc_a / std::pow(1 + m.abc_b * (1 - h.z), m.abc_c);
      break;
    case Family::Ward: {
      const double e = (sq(h.x / m.alpha_x) + sq(h.y / m.alpha_y)) / sq(h.z);
      lobe = std::exp(-e) / (4 * kPi * m.alpha_x * m.alpha_y * std::sqrt(li.z * lo.z));
      withFresnel = false;
      break;
    }
    case Family::Lambert:
      break;
  }
  for (int c = 0; c < 3; ++c) f[size_t(c)] += m.specular[size_t(c)] * lobe * (withFresnel ? fresnel(c) : 1.0);
  return f;
}

std::vector<Light> ringLights(int count, double min_zenith_deg, double max_zenith_deg, double distance_mm, unsigned seed) {
  const int rings = std::max(2, int(std::round(std::sqrt(count / 2.5))));
  std::vector<double> zen(static_cast<size_t>(rings)), weight(static_cast<size_t>(rings));
  double wsum = 0;
  for (int k = 0; k < rings; ++k) {
    zen[size_t(k)] = (min_zenith_deg + (max_zenith_deg - min_zenith_deg) * k / (rings - 1)) * kPi / 180;
    weight[size_t(k)] = std::sin(zen[size_t(k)]) + 0.05;
    wsum += weight[size_t(k)];
  }
  std::mt19937 rng(seed * 7919u + 3u);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Light> out;
  for (int k = 0; k < rings; ++k) {
    const int m = std::max(3, int(std::round(count * weight[size_t(k)] / wsum)));
    const double off = 0.5 * k;  // stagger the rings
    for (int j = 0; j < m; ++j) {
      const double ph = 2 * kPi * (j + off) / m;
      Light l;
      l.dir = {std::sin(zen[size_t(k)]) * std::cos(ph), std::sin(zen[size_t(k)]) * std::sin(ph), std::cos(zen[size_t(k)])};
      l.distance_mm = distance_mm;
      const double g = 1 + 0.12 * u(rng);
      for (int c = 0; c < 3; ++c) l.intensity[size_t(c)] = g * (1 + 0.03 * u(rng));
      out.push_back(l);
    }
  }
  return out;
}

namespace {

// Heights in units of the field width (so shapes and slopes do not depend on the pixel count);
// normals from central differences of the height grid (one-sided at the border).
void finishFromHeights(Scene& s) {
  const int H = s.height, W = s.width;
  s.normals.create(H, W, CV_64FC3);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const int c0 = std::max(0, c - 1), c1 = std::min(W - 1, c + 1), r0 = std::max(0, r - 1), r1 = std::min(H - 1, r + 1);
      const double dhdx = (s.height_um.at<double>(r, c1) - s.height_um.at<double>(r, c0)) / ((c1 - c0) * s.pitch_um);
      // y is up and rows grow toward -y
      const double dhdy = (s.height_um.at<double>(r0, c) - s.height_um.at<double>(r1, c)) / ((r1 - r0) * s.pitch_um);
      const V3 n = normalized({-dhdx, -dhdy, 1});
      s.normals.at<cv::Vec3d>(r, c) = cv::Vec3d(n.x, n.y, n.z);
    }
}

Material metal(const std::string& name, Family f, double ax, double ay, RGB eta, RGB k) {
  Material m;
  m.name = name;
  m.family = f;
  m.alpha_x = ax;
  m.alpha_y = ay;
  m.conductor = true;
  m.eta = eta;
  m.k = k;
  m.glossy = true;
  return m;
}

// A smooth random field (sum of Gaussian-blurred white noise), zero mean, unit RMS.
cv::Mat smoothNoise(int H, int W, double sigma_px, unsigned seed) {
  cv::Mat n(H, W, CV_64F);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) n.at<double>(r, c) = g(rng);
  cv::GaussianBlur(n, n, cv::Size(), std::max(0.3, sigma_px), 0, cv::BORDER_REFLECT);
  cv::Scalar mean, sd;
  cv::meanStdDev(n, mean, sd);
  n = (n - mean[0]) / std::max(1e-12, sd[0]);
  return n;
}

// Text as a filled 8-bit mask, scaled to fill `box` (a fraction of the field).
cv::Mat textMask(int N, const std::string& text, cv::Rect2d box, double stroke) {
  cv::Mat m = cv::Mat::zeros(N, N, CV_8U);
  const int base = 0;
  int baseline = 0;
  const double scale0 = 1.0;
  const int thick = std::max(1, int(std::round(stroke * N)));
  const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale0, thick, &baseline);
  const double sc = std::min(box.width * N / ts.width, box.height * N / ts.height);
  const cv::Size ts2 = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, sc, thick, &baseline);
  const cv::Point org(int(box.x * N + (box.width * N - ts2.width) / 2), int(box.y * N + (box.height * N + ts2.height) / 2) + base);
  cv::putText(m, text, org, cv::FONT_HERSHEY_SIMPLEX, sc, cv::Scalar(255), thick, cv::LINE_AA);
  cv::threshold(m, m, 127, 255, cv::THRESH_BINARY);
  return m;
}

Scene makeCoin(int N, unsigned seed) {
  Scene s;
  s.name = "coin";
  s.width = s.height = N;
  s.pitch_um = 2560.0 / N;
  const double L = N * s.pitch_um;  // field width, um
  s.materials = {
      // gold field, mildly anisotropic GGX (brushed along x)
      metal("gold-ggx-aniso", Family::GGX, 0.10, 0.14, {0.143, 0.374, 1.442}, {3.983, 2.385, 1.603}),
      // silver in the recessed letters, Beckmann
      metal("silver-beckmann", Family::Beckmann, 0.20, 0.20, {0.155, 0.117, 0.138}, {4.828, 3.122, 2.147}),
      // copper rim, isotropic GGX
      metal("copper-ggx", Family::GGX, 0.16, 0.16, {0.200, 0.924, 1.102}, {3.912, 2.452, 2.142}),
  };
  Material patina;
  patina.name = "patina-abc";
  patina.family = Family::ABC;
  patina.diffuse = {0.10, 0.16, 0.12};
  patina.eta = {1.6, 1.6, 1.6};
  patina.abc_a = 0.6;
  patina.abc_b = 250;
  patina.abc_c = 1.3;
  s.materials.push_back(patina);

  s.height_um = cv::Mat::zeros(N, N, CV_64F);
  s.material = cv::Mat::zeros(N, N, CV_8U);
  s.mask = cv::Mat::zeros(N, N, CV_8U);
  // the seed varies the legend and the portrait (the test set's halves differ in shape, not only in noise)
  const cv::Mat letters = textMask(N, seed % 2 ? "MD24" : "RX07", cv::Rect2d(0.22, 0.56, 0.56, 0.20), 0.035);
  const double du = 0.04 * std::sin(1.7 * seed), dv = 0.04 * std::cos(2.3 * seed);
  cv::Mat dist;
  cv::distanceTransform(letters, dist, cv::DIST_L2, 5, CV_64F);
  const double wall_px = 0.010 * N, depth = 0.0055 * L;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const double u = (c + 0.5) / N - 0.5, v = 0.5 - (r + 0.5) / N, rad = std::hypot(u, v);
      double h = 0.020 * std::exp(-(sq(u + 0.08 + du) + sq(v - 0.10 - dv)) / (2 * sq(0.12))) +
                 0.010 * std::exp(-(sq(u - 0.12 - dv) + sq(v - 0.14 + du)) / (2 * sq(0.06))) +
                 0.008 * std::exp(-sq(rad - 0.44) / (2 * sq(0.018)));
      h *= L;
      int mat = rad > 0.41 ? 2 : 0;
      const double d = dist.at<double>(r, c);
      if (d > 0) {
        h -= depth * std::min(1.0, d / wall_px);
        mat = d > 1.8 * wall_px ? 3 : 1;
      }
      s.height_um.at<double>(r, c) = h;
      s.material.at<uchar>(r, c) = uchar(mat);
      s.mask.at<uchar>(r, c) = rad < 0.48 ? 255 : 0;
    }
  finishFromHeights(s);
  return s;
}

Scene makeBanknote(int N, unsigned seed) {
  Scene s;
  s.name = "banknote";
  s.width = s.height = N;
  s.pitch_um = 2560.0 / N;
  const double L = N * s.pitch_um;
  Material paper;
  paper.name = "paper-abc";
  paper.family = Family::ABC;
  paper.diffuse = {0.80, 0.77, 0.68};
  paper.eta = {1.5, 1.5, 1.5};
  paper.abc_a = 0.04;
  paper.abc_b = 15;
  paper.abc_c = 1.0;
  Material ink;
  ink.name = "intaglio-ink-beckmann";
  ink.family = Family::Beckmann;
  ink.diffuse = {0.05, 0.09, 0.28};
  ink.alpha_x = ink.alpha_y = 0.30;
  ink.eta = {1.5, 1.5, 1.5};
  Material foil;
  foil.name = "metallic-ink-ward";
  foil.family = Family::Ward;
  foil.diffuse = {0.03, 0.035, 0.03};
  foil.specular = {0.30, 0.36, 0.26};
  foil.alpha_x = 0.12;
  foil.alpha_y = 0.17;
  foil.glossy = true;
  s.materials = {paper, ink, foil};

  s.height_um = cv::Mat::zeros(N, N, CV_64F);
  s.material = cv::Mat::zeros(N, N, CV_8U);
  s.mask = cv::Mat(N, N, CV_8U, cv::Scalar(255));
  const cv::Mat fibres = smoothNoise(N, N, 0.006 * N, seed * 31 + 5);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const double u = (c + 0.5) / N - 0.5, v = 0.5 - (r + 0.5) / N;
      double h = 0.0006 * fibres.at<double>(r, c);  // paper fibres (1.5 um RMS)
      int mat = 0;
      // raised print: wavy intaglio lines in the left half, ridges with a smooth profile
      if (u < -0.04 && std::abs(v) < 0.40) {
        const double phase = (v + 0.03 * std::sin(12 * u)) / 0.055;
        const double f = phase - std::floor(phase);       // 0..1 across one line period
        const double w = std::abs(f - 0.5) / 0.30;        // ridge half-width 30 % of the period
        if (w < 1) {
          h += 0.0045 * L * sq(std::cos(0.5 * kPi * w));
          mat = 1;
        }
      }
      // metallic ink: a round patch, slightly domed, on the right
      const double pr = std::hypot(u - 0.24, v + 0.02);
      if (pr < 0.19) {
        h += 0.0004 * L + 0.009 * L * (1 - sq(pr / 0.19));
        mat = 2;
      }
      s.height_um.at<double>(r, c) = h;
      s.material.at<uchar>(r, c) = uchar(mat);
    }
  finishFromHeights(s);
  return s;
}

Scene makeSphere(int N) {
  Scene s;
  s.name = "sphere";
  s.width = s.height = N;
  s.pitch_um = 2560.0 / N;
  Material plastic;
  plastic.name = "plastic-ggx";
  plastic.family = Family::GGX;
  plastic.diffuse = {0.45, 0.28, 0.18};
  plastic.alpha_x = plastic.alpha_y = 0.12;
  plastic.eta = {1.5, 1.5, 1.5};
  s.materials = {plastic};
  s.height_um = cv::Mat::zeros(N, N, CV_64F);
  s.normals = cv::Mat(N, N, CV_64FC3, cv::Scalar(0, 0, 1));
  s.material = cv::Mat::zeros(N, N, CV_8U);
  s.mask = cv::Mat::zeros(N, N, CV_8U);
  const double R = 0.45 * N;  // px
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const double x = c + 0.5 - N / 2.0, y = N / 2.0 - (r + 0.5);
      const double q = (x * x + y * y) / (R * R);
      if (q >= 1) continue;
      const double z = std::sqrt(1 - q);
      s.normals.at<cv::Vec3d>(r, c) = cv::Vec3d(x / R, y / R, z);  // analytic
      s.height_um.at<double>(r, c) = z * R * s.pitch_um;
      if (q < sq(0.95)) s.mask.at<uchar>(r, c) = 255;  // up to 72 degrees of slope
    }
  return s;
}

}  // namespace

Scene makeScene(const std::string& name, int size, unsigned seed) {
  if (size < 16) throw std::invalid_argument("scene size below 16 px");
  if (name == "coin") return makeCoin(size, seed);
  if (name == "banknote") return makeBanknote(size, seed);
  if (name == "sphere") return makeSphere(size);
  throw std::invalid_argument("unknown sample '" + name + "' (coin, banknote, sphere)");
}

namespace {
V3 pixelPosUm(const Scene& s, int r, int c) {
  return {(c + 0.5 - s.width / 2.0) * s.pitch_um, (s.height / 2.0 - (r + 0.5)) * s.pitch_um, s.height_um.at<double>(r, c)};
}

double bilinearHeight(const Scene& s, double col, double row) {
  // col/row in pixel-centre coordinates (pixel (r, c) at (c, r))
  const int c0 = int(std::floor(col)), r0 = int(std::floor(row));
  const double fc = col - c0, fr = row - r0;
  auto at = [&](int rr, int cc) {
    rr = std::clamp(rr, 0, s.height - 1);
    cc = std::clamp(cc, 0, s.width - 1);
    return s.height_um.at<double>(rr, cc);
  };
  return (1 - fr) * ((1 - fc) * at(r0, c0) + fc * at(r0, c0 + 1)) + fr * ((1 - fc) * at(r0 + 1, c0) + fc * at(r0 + 1, c0 + 1));
}

V3 lightDirAt(const Light& l, V3 p_um, double* falloff) {
  if (l.distance_mm <= 0) {
    *falloff = 1;
    return l.dir;
  }
  const V3 lp = (l.distance_mm * 1000.0) * l.dir;
  const V3 d = lp - p_um;
  const double r = std::sqrt(dot(d, d));
  *falloff = sq(l.distance_mm * 1000.0 / r);
  return (1.0 / r) * d;
}
}  // namespace

bool castShadow(const Scene& s, int r, int c, const Light& l) {
  const V3 p = pixelPosUm(s, r, c);
  double fall = 1;
  const V3 w = lightDirAt(l, p, &fall);
  const double horiz = std::hypot(w.x, w.y);
  if (horiz < 1e-9) return false;
  double hmax = 0;
  cv::minMaxLoc(s.height_um, nullptr, &hmax);
  const double step_px = 0.5;
  const double dc = step_px * w.x / horiz, dr = -step_px * w.y / horiz;  // rows grow toward -y
  const double dz = step_px * s.pitch_um * w.z / horiz;
  const double tol = 0.02 * s.pitch_um;
  double col = c, row = r, z = p.z;
  for (int k = 1;; ++k) {
    col += dc;
    row += dr;
    z += dz;
    if (z > hmax || col < 0 || row < 0 || col > s.width - 1 || row > s.height - 1) return false;
    if (bilinearHeight(s, col, row) > z + tol) return true;
  }
}

std::vector<cv::Mat> renderLinear(const Scene& s, const std::vector<Light>& lights, const RenderOptions& o) {
  std::vector<cv::Mat> out;
  const V3 wo{0, 0, 1};
  for (const Light& l : lights) {
    cv::Mat img(s.height, s.width, CV_64FC3, cv::Scalar(0, 0, 0));
    cv::parallel_for_(cv::Range(0, s.height), [&](const cv::Range& rows) {
      for (int r = rows.start; r < rows.end; ++r)
        for (int c = 0; c < s.width; ++c) {
          const cv::Vec3d nv = s.normals.at<cv::Vec3d>(r, c);
          const V3 n{nv[0], nv[1], nv[2]};
          double fall = 1;
          const V3 wi = lightDirAt(l, pixelPosUm(s, r, c), &fall);
          const double cos_i = dot(n, wi);
          if (cos_i <= 0) continue;
          if (o.cast_shadows && castShadow(s, r, c, l)) continue;
          const V3 t = normalized(V3{1, 0, 0} - nv[0] * n);
          const RGB f = evalBrdf(s.materials[s.material.at<uchar>(r, c)], n, t, wi, wo);
          cv::Vec3d& px = img.at<cv::Vec3d>(r, c);
          for (int ch = 0; ch < 3; ++ch) px[ch] = f[size_t(ch)] * cos_i * fall * l.intensity[size_t(ch)];
        }
    });
    out.push_back(img);
  }
  return out;
}

namespace {
double srgbEncode(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
}

void writeText(const std::filesystem::path& p, const std::string& s) {
  std::ofstream f(p);
  f << s;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

void writePng(const std::filesystem::path& p, const cv::Mat& m) {
  if (!cv::imwrite(p.string(), m)) throw std::runtime_error("cannot write " + p.string());
}

std::string familyName(Family f) {
  switch (f) {
    case Family::Lambert: return "lambert";
    case Family::GGX: return "ggx-smith";
    case Family::Beckmann: return "beckmann-smith";
    case Family::ABC: return "abc";
    case Family::Ward: return "ward";
  }
  return "?";
}

std::string normalsText(const Scene& s) {
  std::ostringstream t;
  t << std::setprecision(9);
  for (int r = 0; r < s.height; ++r)
    for (int c = 0; c < s.width; ++c) {
      const cv::Vec3d n = s.normals.at<cv::Vec3d>(r, c);
      t << n[0] << " " << n[1] << " " << n[2] << "\n";
    }
  return t.str();
}
}  // namespace

WriteReport writeCapture(const std::filesystem::path& dir, const Scene& s, const std::vector<Light>& lights,
                         const std::vector<cv::Mat>& linear, Layout layout, const RenderOptions& o) {
  namespace fs = std::filesystem;
  if (fs::exists(dir)) throw std::runtime_error(dir.string() + " exists");
  fs::create_directories(dir / "truth");
  WriteReport rep;
  // exposure: a percentile of all values inside the mask maps to exposure_level
  std::vector<float> vals;
  for (const cv::Mat& img : linear)
    for (int r = 0; r < s.height; r += 2)
      for (int c = 0; c < s.width; c += 2)
        if (s.mask.at<uchar>(r, c)) {
          const cv::Vec3d v = img.at<cv::Vec3d>(r, c);
          for (int ch = 0; ch < 3; ++ch) vals.push_back(float(v[ch]));
        }
  if (vals.empty()) throw std::runtime_error("empty mask");
  const size_t q = std::min(vals.size() - 1, size_t(o.exposure_percentile / 100.0 * double(vals.size())));
  std::nth_element(vals.begin(), vals.begin() + std::ptrdiff_t(q), vals.end());
  rep.scale = o.exposure_level / std::max(1e-12f, vals[q]);

  std::ostringstream names, dirs, ints, lp;
  lp << lights.size() << "\n";
  long long sat = 0, total = 0;
  for (size_t i = 0; i < linear.size(); ++i) {
    std::mt19937 rng(o.seed * 1000003u + unsigned(i));
    std::normal_distribution<double> g(0, 1);
    const bool eight = layout == Layout::Lp8;
    cv::Mat out(s.height, s.width, eight ? CV_8UC3 : CV_16UC3);
    for (int r = 0; r < s.height; ++r)
      for (int c = 0; c < s.width; ++c) {
        const cv::Vec3d v = linear[i].at<cv::Vec3d>(r, c);
        for (int ch = 0; ch < 3; ++ch) {
          double x = v[ch] * rep.scale;
          if (o.noise_full_well > 0) x += g(rng) * std::sqrt(std::max(0.0, x) / o.noise_full_well + o.read_noise * o.read_noise);
          if (x >= 1) ++sat;
          ++total;
          x = std::clamp(x, 0.0, 1.0);
          const int bgr = 2 - ch;  // OpenCV writes BGR
          if (eight) out.at<cv::Vec3b>(r, c)[bgr] = uchar(std::lround(255 * srgbEncode(x)));
          else out.at<cv::Vec3w>(r, c)[bgr] = ushort(std::lround(65535 * x));
        }
      }
    char f[32];
    std::snprintf(f, sizeof f, "%03zu.png", i + 1);
    writePng(dir / f, out);
    names << f << "\n";
    const Light& l = lights[i];
    std::ostringstream d;
    d << std::setprecision(9) << l.dir.x << " " << l.dir.y << " " << l.dir.z;
    dirs << d.str() << "\n";
    lp << f << " " << d.str() << "\n";
    ints << std::setprecision(9) << l.intensity[0] << " " << l.intensity[1] << " " << l.intensity[2] << "\n";
  }
  rep.images = int(linear.size());
  rep.saturated_fraction = total ? double(sat) / double(total) : 0;
  writePng(dir / "mask.png", s.mask);
  const std::string ntext = normalsText(s);
  if (layout == Layout::Diligent16) {
    writeText(dir / "filenames.txt", names.str());
    writeText(dir / "light_directions.txt", dirs.str());
    writeText(dir / "light_intensities.txt", ints.str());
    writeText(dir / "Normal_gt.txt", ntext);
    cv::Mat nb(s.height, s.width, CV_16UC3);
    for (int r = 0; r < s.height; ++r)
      for (int c = 0; c < s.width; ++c) {
        const cv::Vec3d n = s.normals.at<cv::Vec3d>(r, c);
        for (int ch = 0; ch < 3; ++ch) nb.at<cv::Vec3w>(r, c)[2 - ch] = ushort(std::lround(65535 * (n[ch] + 1) / 2));
      }
    writePng(dir / "Normal_gt.png", nb);
  } else {
    writeText(dir / (s.name + ".lp"), lp.str());
    writeText(dir / "truth" / "light_intensities.txt", ints.str());
  }
  writeText(dir / "truth" / "Normal_gt.txt", ntext);
  writePng(dir / "truth" / "material_ids.png", s.material);
  std::ostringstream j;
  j << std::setprecision(9) << "{\n  \"renderer\": \"microdome tests/indep (independent of core/sim)\",\n"
    << "  \"sample\": \"" << s.name << "\",\n  \"width\": " << s.width << ",\n  \"height\": " << s.height
    << ",\n  \"pitch_um\": " << s.pitch_um << ",\n  \"lights\": " << lights.size()
    << ",\n  \"near_field_mm\": " << (lights.empty() ? 0.0 : lights[0].distance_mm) << ",\n  \"cast_shadows\": "
    << (o.cast_shadows ? "true" : "false") << ",\n  \"noise_full_well\": " << o.noise_full_well << ",\n  \"read_noise\": " << o.read_noise
    << ",\n  \"scale\": " << rep.scale << ",\n  \"saturated_fraction\": " << rep.saturated_fraction
    << ",\n  \"layout\": \"" << (layout == Layout::Diligent16 ? "diligent16" : layout == Layout::Lp16 ? "lp16" : "lp8")
    << "\",\n  \"regions\": [\n";
  for (size_t m = 0; m < s.materials.size(); ++m) {
    const Material& mt = s.materials[m];
    j << "    {\"id\": " << m << ", \"name\": \"" << mt.name << "\", \"family\": \"" << familyName(mt.family) << "\", \"glossy\": "
      << (mt.glossy ? "true" : "false") << "}" << (m + 1 < s.materials.size() ? "," : "") << "\n";
  }
  j << "  ]\n}\n";
  writeText(dir / "truth" / "render.json", j.str());
  return rep;
}

}  // namespace indep
