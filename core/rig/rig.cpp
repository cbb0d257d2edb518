#include "core/rig/rig.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/util/error.hpp"

namespace md {

Eigen::Vector3d Rig::lightDirection(size_t index, const Eigen::Vector3d& point_mm) const {
  const Light& l = lights.at(index);
  if (light_model == LightModel::Directional) return l.direction;
  return (l.position_mm - point_mm).normalized();
}

double Rig::falloff(size_t index, const Eigen::Vector3d& point_mm) const {
  if (light_model == LightModel::Directional) return 1.0;
  const double r2 = (lights.at(index).position_mm - point_mm).squaredNorm();
  return reference_distance_mm * reference_distance_mm / r2;
}

double Rig::strayIrradiance(size_t index, const Eigen::Vector3d& point_mm, double zenith, double grazing) const {
  const Eigen::Vector3d d = lightDirection(index, point_mm);
  const double theta = std::acos(std::clamp(d.z(), -1.0, 1.0));
  const double frac = zenith + (grazing - zenith) * std::min(1.0, theta / (0.5 * 3.14159265358979323846));
  return frac * std::max(0.0, d.z()) * falloff(index, point_mm);
}

namespace {
Json vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Eigen::Vector3d toEigen(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
}  // namespace

Json Rig::toJson() const {
  Json j;
  j["name"] = name;
  j["light_model"] = light_model == LightModel::Point ? "point" : "directional";
  j["reference_distance_mm"] = reference_distance_mm;
  Json ls = Json::array();
  for (const auto& l : lights) {
    Json lj{{"id", l.id}, {"intensity_rgb", vec(l.intensity_rgb)}};
    if (light_model == LightModel::Point) lj["position_mm"] = vec(l.position_mm);
    else lj["direction"] = vec(l.direction);
    ls.push_back(lj);
  }
  j["lights"] = ls;
  j["camera"] = {{"width", camera.width},
                 {"height", camera.height},
                 {"pixel_pitch_um", camera.pixel_pitch_um},
                 {"magnification", camera.magnification},
                 {"sensor_pitch_um", camera.sensor_pitch_um},
                 {"bit_depth", camera.bit_depth},
                 {"view", vec(camera.view)}};
  return j;
}

Rig Rig::fromJson(const JsonRef& j) {
  Rig r;
  r.name = j.strOr("name", "unnamed");
  const std::string model = j.strOr("light_model", "point");
  if (model == "point") r.light_model = LightModel::Point;
  else if (model == "directional") r.light_model = LightModel::Directional;
  else j["light_model"].fail("expected \"point\" or \"directional\", found \"" + model + "\"");
  r.reference_distance_mm = j.numOr("reference_distance_mm", 40.0);
  if (r.reference_distance_mm <= 0) j["reference_distance_mm"].fail("must be positive");
  const JsonRef ls = j["lights"];
  ls.requireArray();
  if (ls.size() == 0) ls.fail("a rig needs at least one light");
  for (size_t i = 0; i < ls.size(); ++i) {
    const JsonRef lj = ls[i];
    Light l;
    l.id = static_cast<int>(lj["id"].integer());
    if (r.light_model == LightModel::Point) {
      l.position_mm = toEigen(lj["position_mm"].vec3());
      if (l.position_mm.z() <= 0) lj["position_mm"].fail("a light must lie above the stage (z > 0)");
    } else {
      const Eigen::Vector3d d = toEigen(lj["direction"].vec3());
      if (d.norm() < 1e-9) lj["direction"].fail("zero-length light direction");
      l.direction = d.normalized();
    }
    if (lj.has("intensity_rgb")) {
      l.intensity_rgb = toEigen(lj["intensity_rgb"].vec3());
      if (l.intensity_rgb.minCoeff() < 0) lj["intensity_rgb"].fail("intensities must be >= 0");
    }
    r.lights.push_back(l);
  }
  const JsonRef c = j["camera"];
  for (const char* side : {"width", "height"}) {
    const long long v = c[side].integer();  // checked before it is narrowed to int
    if (v < 1 || v > 65536) c[side].fail("must be 1..65536 pixels, got " + std::to_string(v));
  }
  r.camera.width = static_cast<int>(c["width"].integer());
  r.camera.height = static_cast<int>(c["height"].integer());
  r.camera.pixel_pitch_um = c["pixel_pitch_um"].num();
  if (r.camera.pixel_pitch_um <= 0) c["pixel_pitch_um"].fail("must be positive");
  r.camera.magnification = c.numOr("magnification", 5.0);
  r.camera.sensor_pitch_um = c.numOr("sensor_pitch_um", 3.1);
  r.camera.bit_depth = c.has("bit_depth") ? static_cast<int>(c["bit_depth"].integer()) : 12;
  if (r.camera.bit_depth < 8 || r.camera.bit_depth > 16) c["bit_depth"].fail("must be between 8 and 16");
  if (c.has("view")) {
    const Eigen::Vector3d v = toEigen(c["view"].vec3());
    if (v.norm() < 1e-9) c["view"].fail("zero-length view vector");
    r.camera.view = v.normalized();
  }
  return r;
}

}  // namespace md
