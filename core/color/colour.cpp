#include "core/color/colour.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace md::color {
namespace {
constexpr double kPi = 3.14159265358979323846;
double f(double t) {
  constexpr double d = 6.0 / 29.0;
  return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29.0;
}
double finv(double t) {
  constexpr double d = 6.0 / 29.0;
  return t > d ? t * t * t : 3 * d * d * (t - 4.0 / 29.0);
}
}  // namespace

Eigen::Vector3d whiteD50() { return {0.96422, 1.0, 0.82521}; }
Eigen::Vector3d whiteD65() { return {0.95047, 1.0, 1.08883}; }

Eigen::Vector3d labToXyz(const Eigen::Vector3d& lab, const Eigen::Vector3d& w) {
  const double fy = (lab[0] + 16) / 116.0, fx = fy + lab[1] / 500.0, fz = fy - lab[2] / 200.0;
  return {w[0] * finv(fx), w[1] * finv(fy), w[2] * finv(fz)};
}

Eigen::Vector3d xyzToLab(const Eigen::Vector3d& xyz, const Eigen::Vector3d& w) {
  const double fx = f(xyz[0] / w[0]), fy = f(xyz[1] / w[1]), fz = f(xyz[2] / w[2]);
  return {116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)};
}

Eigen::Matrix3d bradfordD50toD65() {
  Eigen::Matrix3d m;
  m << 0.9555766, -0.0230393, 0.0631636, -0.0282895, 1.0099416, 0.0210077, 0.0122982, -0.0204830, 1.3299098;
  return m;
}
Eigen::Matrix3d bradfordD65toD50() {
  Eigen::Matrix3d m;
  m << 1.0478112, 0.0228866, -0.0501270, 0.0295424, 0.9904844, -0.0170491, -0.0092345, 0.0150436, 0.7521316;
  return m;
}
Eigen::Matrix3d xyzD65ToLinearSrgb() {
  Eigen::Matrix3d m;
  m << 3.2404542, -1.5371385, -0.4985314, -0.9692660, 1.8760108, 0.0415560, 0.0556434, -0.2040259, 1.0572252;
  return m;
}
Eigen::Matrix3d linearSrgbToXyzD65() {
  Eigen::Matrix3d m;
  m << 0.4124564, 0.3575761, 0.1804375, 0.2126729, 0.7151522, 0.0721750, 0.0193339, 0.1191920, 0.9503041;
  return m;
}

Eigen::Vector3d linearSrgbToLabD50(const Eigen::Vector3d& rgb) {
  return xyzToLab(bradfordD65toD50() * (linearSrgbToXyzD65() * rgb), whiteD50());
}
Eigen::Vector3d labD50ToLinearSrgb(const Eigen::Vector3d& lab) {
  return xyzD65ToLinearSrgb() * (bradfordD50toD65() * labToXyz(lab, whiteD50()));
}

double srgbEncode(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
}
double srgbDecode(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

double deltaE2000(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // Sharma, Wu and Dalal (2005), "The CIEDE2000 color-difference formula: implementation notes".
  const double L1 = a[0], a1 = a[1], b1 = a[2], L2 = b[0], a2 = b[1], b2 = b[2];
  const double C1 = std::hypot(a1, b1), C2 = std::hypot(a2, b2), Cb = 0.5 * (C1 + C2);
  const double Cb7 = std::pow(Cb, 7), G = 0.5 * (1 - std::sqrt(Cb7 / (Cb7 + std::pow(25.0, 7))));
  const double a1p = (1 + G) * a1, a2p = (1 + G) * a2;
  const double C1p = std::hypot(a1p, b1), C2p = std::hypot(a2p, b2);
  auto hue = [](double bb, double ap) {
    if (bb == 0 && ap == 0) return 0.0;
    double h = std::atan2(bb, ap) * 180 / kPi;
    return h < 0 ? h + 360 : h;
  };
  const double h1p = hue(b1, a1p), h2p = hue(b2, a2p);
  const double dLp = L2 - L1, dCp = C2p - C1p;
  double dhp = 0;
  if (C1p * C2p != 0) {
    dhp = h2p - h1p;
    if (dhp > 180) dhp -= 360;
    else if (dhp < -180) dhp += 360;
  }
  const double dHp = 2 * std::sqrt(C1p * C2p) * std::sin(dhp * kPi / 360);
  const double Lbp = 0.5 * (L1 + L2), Cbp = 0.5 * (C1p + C2p);
  double hbp = h1p + h2p;
  if (C1p * C2p != 0) {
    if (std::abs(h1p - h2p) <= 180) hbp = 0.5 * (h1p + h2p);
    else hbp = (h1p + h2p < 360) ? 0.5 * (h1p + h2p + 360) : 0.5 * (h1p + h2p - 360);
  }
  const double d2r = kPi / 180;
  const double T = 1 - 0.17 * std::cos((hbp - 30) * d2r) + 0.24 * std::cos(2 * hbp * d2r) + 0.32 * std::cos((3 * hbp + 6) * d2r) -
                   0.20 * std::cos((4 * hbp - 63) * d2r);
  const double dTheta = 30 * std::exp(-std::pow((hbp - 275) / 25, 2));
  const double Cbp7 = std::pow(Cbp, 7), Rc = 2 * std::sqrt(Cbp7 / (Cbp7 + std::pow(25.0, 7)));
  const double Sl = 1 + 0.015 * (Lbp - 50) * (Lbp - 50) / std::sqrt(20 + (Lbp - 50) * (Lbp - 50));
  const double Sc = 1 + 0.045 * Cbp, Sh = 1 + 0.015 * Cbp * T;
  const double Rt = -std::sin(2 * dTheta * d2r) * Rc;
  const double x = dLp / Sl, y = dCp / Sc, z = dHp / Sh;
  return std::sqrt(x * x + y * y + z * z + Rt * y * z);
}

const std::array<ChartPatch, 24>& colorChecker24() {
  static const std::array<ChartPatch, 24> patches{{
      {1, "dark skin", {37.54, 14.37, 14.92}},
      {2, "light skin", {64.66, 19.27, 17.5}},
      {3, "blue sky", {49.32, -3.82, -22.54}},
      {4, "foliage", {43.46, -12.74, 22.72}},
      {5, "blue flower", {54.94, 9.61, -24.79}},
      {6, "bluish green", {70.48, -32.26, -0.37}},
      {7, "orange", {62.73, 35.83, 56.5}},
      {8, "purplish blue", {39.43, 10.75, -45.17}},
      {9, "moderate red", {50.57, 48.64, 16.67}},
      {10, "purple", {30.1, 22.54, -20.87}},
      {11, "yellow green", {71.77, -24.13, 58.19}},
      {12, "orange yellow", {71.51, 18.24, 67.37}},
      {13, "blue", {28.37, 15.42, -49.8}},
      {14, "green", {54.38, -39.72, 32.27}},
      {15, "red", {42.43, 51.05, 28.62}},
      {16, "yellow", {81.8, 2.67, 80.41}},
      {17, "magenta", {50.63, 51.28, -14.12}},
      {18, "cyan", {49.57, -29.71, -28.32}},
      {19, "white 9.5 (.05 D)", {95.19, -1.03, 2.93}},
      {20, "neutral 8 (.23 D)", {81.29, -0.57, 0.44}},
      {21, "neutral 6.5 (.44 D)", {66.89, -0.75, -0.06}},
      {22, "neutral 5 (.70 D)", {50.76, -0.13, 0.14}},
      {23, "neutral 3.5 (1.05 D)", {35.63, -0.46, -0.48}},
      {24, "black 2 (1.5 D)", {20.64, 0.07, -0.46}},
  }};
  return patches;
}

}  // namespace md::color
