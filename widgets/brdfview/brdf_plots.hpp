#pragma once
// What the basis BRDF views draw, without Qt or VTK, from the fitted model (core/svbrdf/model.hpp)
// in the local frame (normal = +z):
//  - the lobe for one incident direction: the BRDF over the outgoing hemisphere as a polar surface
//    (radius proportional to the BRDF, along each outgoing direction);
//  - the 135 degree slice of the paper's Fig. 10 (core/evaluation/brdf_compare.hpp: light at 45
//    degrees, the view sweeping the plane of incidence; the mirror direction at 135 degrees);
//  - the theta_h - theta_d image (Rusinkiewicz's half/difference angles, phi_d fixed).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "core/svbrdf/model.hpp"

namespace md::widgets::brdfplot {

// Unit vector at polar angle theta (from +z) and azimuth phi (from +x toward +y), degrees.
Eigen::Vector3d direction(double theta_deg, double phi_deg);

// One channel of a basis' BRDF (1/sr) for view o and light i in the local frame; channel 3 is the
// mean of R, G, B.
double brdfValue(const svbrdf::Basis& b, const Eigen::Vector3d& o, const Eigen::Vector3d& i, int channel);

// The lobe for light direction `incident`: (thetaSteps + 1) x phiSteps outgoing directions,
// theta 0..90 degrees (row-major by theta), with the BRDF value at each.
struct Lobe {
  int thetaSteps = 0, phiSteps = 0;
  std::vector<Eigen::Vector3d> directions;  // outgoing, unit
  std::vector<double> values;               // BRDF, 1/sr
  double maxValue = 0;
  Eigen::Vector3d maxDirection{0, 0, 1};
};
Lobe lobe(const svbrdf::Basis& b, const Eigen::Vector3d& incident, int thetaSteps = 45, int phiSteps = 96,
          int channel = 1);

// The 135 degree slice: x = the view's angle from the surface on the light's side (10..170
// degrees, the mirror direction at 135), y = the BRDF (green by default, like the figure).
struct Slice {
  std::vector<double> angle_deg, value;
};
Slice slice135(const svbrdf::Basis& b, int channel = 1);

// The light and view for half-vector angle theta_h (phi_h = 0) and difference angles theta_d, phi_d
// (degrees). Either may lie below the horizon.
void halfDiffToLightView(double theta_h_deg, double theta_d_deg, double phi_d_deg, Eigen::Vector3d& i,
                         Eigen::Vector3d& o);
// n x n CV_64F image: row = theta_d, column = theta_h, each 0..90 degrees at bin centres
// ((k + 0.5) * 90 / n), phi_d fixed; 0 where light or view is below the horizon.
cv::Mat thetaHThetaD(const svbrdf::Basis& b, int n = 90, double phi_d_deg = 90, int channel = 1);

}  // namespace md::widgets::brdfplot
