#pragma once
// Shared helpers for the svbrdf tests: a small rig and known bases, weights and normals.
#include <cmath>
#include <opencv2/core.hpp>
#include <random>

#include "core/rig/dome_layout.hpp"
#include "core/rig/rig.hpp"
#include "core/svbrdf/model.hpp"

namespace md::svbrdf::testing {

inline Rig smallRig(int size) {
  Rig r;
  r.lights = defaultDomeLayout();
  r.camera.width = size;
  r.camera.height = size;
  r.camera.pixel_pitch_um = 2.0;
  return r;
}

inline std::vector<Basis> twoBases() {
  Basis a = makeBeckmannBasis({0.6, 0.25, 0.1}, 0.3, 0.15, {1.0, 0.9, 0.8});
  Basis b = makeBeckmannBasis({0.1, 0.3, 0.55}, 0.8, 0.35, {1.0, 1.0, 1.0});
  a.name = "A";
  b.name = "B";
  return {a, b};
}

// A basis with one Beckmann lobe per colour channel (Basis::ndf_per_channel), slope RMS alpha[c].
inline Basis perChannelBeckmann(const Eigen::Vector3d& diffuse, double specular, const Eigen::Vector3d& alpha,
                                const Eigen::Vector3d& fresnel) {
  Basis b = makeBeckmannBasis(diffuse, specular, alpha[0], fresnel);
  makePerChannel(b);
  for (int c = 1; c < 3; ++c) b.ndf_rgb[c] = makeBeckmannBasis(diffuse, specular, alpha[c]).ndf;
  normaliseNdf(b);
  refreshShadowing(b);
  return b;
}

// Left third basis 0, right third basis 1, middle third a 0.7/0.3 mixture.
inline cv::Mat twoWeights(int size) {
  cv::Mat w(size, size, CV_32FC2);
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      cv::Vec2f v = c < size / 3 ? cv::Vec2f(1, 0) : c >= 2 * size / 3 ? cv::Vec2f(0, 1) : cv::Vec2f(0.7f, 0.3f);
      w.at<cv::Vec2f>(r, c) = v;
    }
  return w;
}

// Smooth bumps with slopes up to about 20 degrees.
inline cv::Mat bumpyNormals(int size) {
  cv::Mat n(size, size, CV_32FC3);
  const double P = size / 2.0, A = 0.35;
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      const double x = 2 * M_PI * c / P, y = 2 * M_PI * r / P;
      const double gx = A * std::cos(x) * std::sin(y), gy = -A * std::sin(x) * std::cos(y);
      cv::Vec3f v(float(-gx), float(-gy), 1.0f);
      n.at<cv::Vec3f>(r, c) = v / float(cv::norm(v));
    }
  return n;
}

inline cv::Mat perturbNormals(const cv::Mat& n, double deg, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0, deg * M_PI / 180.0);
  cv::Mat out = n.clone();
  for (int r = 0; r < n.rows; ++r)
    for (int c = 0; c < n.cols; ++c) {
      cv::Vec3f v = n.at<cv::Vec3f>(r, c);
      v[0] += float(N(rng));
      v[1] += float(N(rng));
      out.at<cv::Vec3f>(r, c) = v / float(cv::norm(v));
    }
  return out;
}

}  // namespace md::svbrdf::testing
