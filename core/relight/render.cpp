#include "core/relight/render.hpp"

#include "core/rig/cast_shadows.hpp"

#include <cmath>
#include <opencv2/core/utility.hpp>

#include "core/util/error.hpp"

namespace md::relight {

RenderLight RenderLight::fromRig(const Rig& rig, size_t index) {
  if (index >= rig.lights.size())
    throw InputError("rig", "lights", "light index " + std::to_string(index) + " out of range (" +
                                          std::to_string(rig.lights.size()) + " lights)");
  RenderLight l;
  const Light& src = rig.lights[index];
  l.kind = rig.light_model == LightModel::Point ? Kind::Point : Kind::Directional;
  l.position_mm = src.position_mm;
  l.direction = src.direction;
  l.intensity_rgb = src.intensity_rgb;
  l.reference_distance_mm = rig.reference_distance_mm;
  return l;
}

void RenderLight::validate(const std::string& where) const {
  if (!intensity_rgb.allFinite() || (intensity_rgb.array() < 0).any())
    throw InputError(where, "intensity_rgb", "must be finite and >= 0");
  if (kind == Kind::Point) {
    if (!position_mm.allFinite()) throw InputError(where, "position_mm", "not finite");
    if (position_mm.z() <= 0) throw InputError(where, "position_mm", "a point light must lie above the stage (z > 0)");
    if (!(reference_distance_mm > 0)) throw InputError(where, "reference_distance_mm", "must be positive");
  } else {
    if (!direction.allFinite() || direction.norm() < 1e-12) throw InputError(where, "direction", "zero or not finite");
    if (direction.normalized().z() <= 0) throw InputError(where, "direction", "a light must come from above the stage (z > 0)");
  }
}

Eigen::Vector3d RenderLight::directionAt(const Eigen::Vector3d& p) const {
  if (kind == Kind::Directional) return direction.normalized();
  return (position_mm - p).normalized();
}

double RenderLight::falloffAt(const Eigen::Vector3d& p) const {
  if (kind == Kind::Directional) return 1.0;
  return reference_distance_mm * reference_distance_mm / (position_mm - p).squaredNorm();
}

void validateSvbrdf(const svbrdf::Svbrdf& s, const std::string& where) {
  const int K = s.K();
  if (K <= 0) throw InputError(where, "bases", "no basis BRDFs");
  if (s.normals.empty() || s.normals.type() != CV_32FC3) throw InputError(where, "normals", "expected a CV_32FC3 normal map");
  if (s.weights.empty() || s.weights.depth() != CV_32F || s.weights.channels() != K)
    throw InputError(where, "weights", "expected " + std::to_string(K) + " float weight channels, found " +
                                           std::to_string(s.weights.channels()));
  if (s.weights.size() != s.normals.size()) throw InputError(where, "weights", "size differs from the normal map");
}

cv::Mat castShadowVisibility(const cv::Mat& height_um, const Rig& gridIn, const RenderLight& light) {
  if (height_um.type() != CV_32FC1 || height_um.empty())
    throw InputError("render", "height_um", "cast shadows need a CV_32FC1 height map");
  light.validate("render light");
  Rig grid;
  grid.camera = gridIn.camera;
  grid.camera.width = height_um.cols;
  grid.camera.height = height_um.rows;
  cv::Mat vis(height_um.size(), CV_32FC1, cv::Scalar(1.0f));
  const bool directional = light.kind == RenderLight::Kind::Directional;
  const Eigen::Vector3d P = directional ? light.direction.normalized() : light.position_mm;
  const double hl = std::hypot(P.x(), P.y());
  if (hl < 1e-9) return vis;  // straight above: no cast shadows
  auto tanElevation = [&](int r, int c) -> double {
    if (directional) return P.z() / hl;
    const Eigen::Vector3d x = grid.pixelPosition_mm(c, r, height_um.at<float>(r, c));
    return (P.z() - x.z()) / std::max(1e-9, std::hypot(P.x() - x.x(), P.y() - x.y()));
  };
  sweepCastShadows(height_um, grid.camera.pixel_pitch_um, P.x(), P.y(), tanElevation,
                   [&](int r, int c, float h, float M, double rise) {
                     const double excess = double(M) - h;
                     if (excess > 0) vis.at<float>(r, c) = float(std::clamp(1.0 - excess / std::max(1e-6, rise), 0.0, 1.0));
                   });
  return vis;
}

cv::Mat renderWeighted(const cv::Mat& weights, const cv::Mat& normals, int K, const BasisBrdfFn& brdf,
                       const Rig& gridIn, const RenderLight& light, const RenderOptions& opt) {
  if (K <= 0 || weights.channels() != K || weights.depth() != CV_32F)
    throw InputError("render", "weights", "expected CV_32FC(" + std::to_string(K) + ")");
  if (normals.type() != CV_32FC3 || normals.size() != weights.size())
    throw InputError("render", "normals", "expected CV_32FC3 of the weights' size");
  if (!opt.height_um.empty() && (opt.height_um.type() != CV_32FC1 || opt.height_um.size() != weights.size()))
    throw InputError("render", "height_um", "expected CV_32FC1 of the maps' size");
  if (!opt.view.allFinite() || opt.view.norm() < 1e-12) throw InputError("render", "view", "zero or not finite");
  light.validate("render light");
  Rig grid;  // only the camera grid matters here
  grid.camera = gridIn.camera;
  grid.camera.width = weights.cols;
  grid.camera.height = weights.rows;
  const cv::Rect full(0, 0, weights.cols, weights.rows);
  const cv::Rect roi = opt.roi.area() > 0 ? (opt.roi & full) : full;
  if (roi.area() == 0) throw InputError("render", "roi", "outside the maps");
  const Eigen::Vector3d o = opt.view.normalized();
  cv::Mat out(roi.size(), CV_32FC3, cv::Scalar::all(0));
  const cv::Mat vis =
      opt.cast_shadows && !opt.height_um.empty() ? castShadowVisibility(opt.height_um, grid, light) : cv::Mat();
  cv::parallel_for_(cv::Range(0, roi.height), [&](const cv::Range& rows) {
    for (int rr = rows.start; rr < rows.end; ++rr) {
      const int r = rr + roi.y;
      const float* w = weights.ptr<float>(r);
      const cv::Vec3f* nrow = normals.ptr<cv::Vec3f>(r);
      const float* hrow = opt.height_um.empty() ? nullptr : opt.height_um.ptr<float>(r);
      cv::Vec3f* dst = out.ptr<cv::Vec3f>(rr);
      for (int cc = 0; cc < roi.width; ++cc) {
        const int c = cc + roi.x;
        const cv::Vec3f nv = nrow[c];
        Eigen::Vector3d n(nv[0], nv[1], nv[2]);
        const double len = n.norm();
        if (!std::isfinite(len) || len < 1e-9) continue;  // no normal: black
        n /= len;
        const Eigen::Vector3d p = grid.pixelPosition_mm(c, r, hrow ? hrow[c] : 0.0);
        const Eigen::Vector3d i = light.directionAt(p);
        const double ni = n.dot(i);
        if (ni <= 0 || n.dot(o) <= 0) continue;
        Eigen::Vector3d f = Eigen::Vector3d::Zero();
        const float* wp = w + static_cast<size_t>(c) * K;
        for (int k = 0; k < K; ++k)
          if (wp[k] != 0.0f) f += static_cast<double>(wp[k]) * brdf(k, n, o, i);
        const double v = vis.empty() ? 1.0 : double(vis.at<float>(r, c));
        if (v <= 0) continue;
        const Eigen::Vector3d L = f.cwiseProduct(light.intensity_rgb) * (ni * light.falloffAt(p) * v);
        dst[cc] = cv::Vec3f(static_cast<float>(L.x()), static_cast<float>(L.y()), static_cast<float>(L.z()));
      }
    }
  });
  return out;
}

cv::Mat render(const svbrdf::Svbrdf& s, const Rig& grid, const RenderLight& light, const RenderOptions& opt) {
  validateSvbrdf(s, "render");
  const auto& bases = s.bases;
  return renderWeighted(
      s.weights, s.normals, s.K(),
      [&bases](int k, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i) {
        return svbrdf::evalBasis(bases[static_cast<size_t>(k)], n, o, i);
      },
      grid, light, opt);
}

}  // namespace md::relight
