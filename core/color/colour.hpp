#pragma once
// Colour science the calibration and the simulator share (docs/calibration.md, "Colour"): CIE L*a*b*
// and XYZ with the D50 and D65 whites, linear sRGB (D65), the Bradford adaptation between the two
// whites, CIEDE2000, and the ColorChecker Classic's reference L*a*b*. Matrices and white points are
// the published ones (IEC 61966-2-1 for sRGB; Bradford as tabulated by B. Lindbloom); the chart's
// values are X-Rite's reference L*a*b* for charts made after November 2014 (D50, 2° observer), as
// the colour-science package tabulates them.
#include <Eigen/Core>
#include <array>
#include <string>

namespace md::color {

// Reference whites (Y = 1).
Eigen::Vector3d whiteD50();
Eigen::Vector3d whiteD65();

Eigen::Vector3d labToXyz(const Eigen::Vector3d& lab, const Eigen::Vector3d& white);
Eigen::Vector3d xyzToLab(const Eigen::Vector3d& xyz, const Eigen::Vector3d& white);
// Bradford chromatic adaptation D50 -> D65 and back.
Eigen::Matrix3d bradfordD50toD65();
Eigen::Matrix3d bradfordD65toD50();
// Linear sRGB (D65) <-> XYZ (D65).
Eigen::Matrix3d xyzD65ToLinearSrgb();
Eigen::Matrix3d linearSrgbToXyzD65();
// Convenience: linear sRGB <-> L*a*b* relative to D50 (adapted with Bradford), as charts are specified.
Eigen::Vector3d linearSrgbToLabD50(const Eigen::Vector3d& rgb);
Eigen::Vector3d labD50ToLinearSrgb(const Eigen::Vector3d& lab);
// sRGB transfer function (per component, input clamped to [0, 1]).
double srgbEncode(double linear);
double srgbDecode(double encoded);
// CIEDE2000 colour difference (kL = kC = kH = 1).
double deltaE2000(const Eigen::Vector3d& lab1, const Eigen::Vector3d& lab2);

struct ChartPatch {
  int index;            // 1..24, the chart's reading order (row by row from dark skin)
  const char* name;
  Eigen::Vector3d lab;  // D50
};
// The ColorChecker Classic's 24 patches (after November 2014), 6 columns × 4 rows in reading order.
const std::array<ChartPatch, 24>& colorChecker24();

}  // namespace md::color
