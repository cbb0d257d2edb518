#include "widgets/brdfview/brdf_plots.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "core/evaluation/brdf_compare.hpp"

namespace md::widgets::brdfplot {

namespace {
constexpr double kDeg = M_PI / 180.0;
const Eigen::Vector3d kNormal(0, 0, 1);
}  // namespace

Eigen::Vector3d direction(double theta_deg, double phi_deg) {
  const double t = theta_deg * kDeg, p = phi_deg * kDeg;
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

double brdfValue(const svbrdf::Basis& b, const Eigen::Vector3d& o, const Eigen::Vector3d& i, int channel) {
  const Eigen::Vector3d f = svbrdf::evalBasis(b, kNormal, o, i);
  return channel >= 0 && channel < 3 ? f[channel] : f.mean();
}

Lobe lobe(const svbrdf::Basis& b, const Eigen::Vector3d& incident, int thetaSteps, int phiSteps, int channel) {
  Lobe l;
  l.thetaSteps = std::max(2, thetaSteps);
  l.phiSteps = std::max(4, phiSteps);
  const Eigen::Vector3d i = incident.normalized();
  for (int t = 0; t <= l.thetaSteps; ++t)
    for (int p = 0; p < l.phiSteps; ++p) {
      // Just above the horizon at the last ring, where the model's cosines are still positive.
      const double theta = std::min(89.5, 90.0 * t / l.thetaSteps);
      const Eigen::Vector3d o = direction(theta, 360.0 * p / l.phiSteps);
      const double v = std::max(0.0, brdfValue(b, o, i, channel));
      l.directions.push_back(o);
      l.values.push_back(v);
      if (v > l.maxValue) {
        l.maxValue = v;
        l.maxDirection = o;
      }
    }
  return l;
}

Slice slice135(const svbrdf::Basis& b, int channel) {
  eval::SliceSpec spec;
  spec.channel = std::clamp(channel, 0, 2);
  const auto values = eval::sliceValues(
      [&](const Eigen::Vector3d& o, const Eigen::Vector3d& i) { return svbrdf::evalBasis(b, kNormal, o, i); }, spec);
  Slice s;
  for (size_t k = 0; k < values.size(); ++k) {
    s.angle_deg.push_back(90.0 + spec.from_deg + spec.step_deg * double(k));
    s.value.push_back(values[k]);
  }
  return s;
}

void halfDiffToLightView(double theta_h_deg, double theta_d_deg, double phi_d_deg, Eigen::Vector3d& i,
                         Eigen::Vector3d& o) {
  // The difference vector in the half-vector's frame, rotated by theta_h about y (phi_h = 0).
  const Eigen::Vector3d d = direction(theta_d_deg, phi_d_deg);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(theta_h_deg * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d h = R * kNormal;
  i = R * d;
  o = 2.0 * h.dot(i) * h - i;
}

cv::Mat thetaHThetaD(const svbrdf::Basis& b, int n, double phi_d_deg, int channel) {
  n = std::max(2, n);
  cv::Mat img(n, n, CV_64FC1, cv::Scalar(0));
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      Eigen::Vector3d i, o;
      halfDiffToLightView((c + 0.5) * 90.0 / n, (r + 0.5) * 90.0 / n, phi_d_deg, i, o);
      if (i.z() <= 0 || o.z() <= 0) continue;
      img.at<double>(r, c) = std::max(0.0, brdfValue(b, o, i, channel));
    }
  return img;
}

}  // namespace md::widgets::brdfplot
