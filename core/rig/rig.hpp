#pragma once
// The rig as the science sees it: lights (near-field points or directions), the camera's
// orthographic view and pixel grid on the sample. Frames and units follow docs/architecture.md:
// stage frame, right-handed, millimetres, origin at the field centre on the stage surface, z toward
// the camera, x along image columns to the right, y up in the image (row index grows toward -y).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/util/json_util.hpp"

namespace md {

enum class LightModel { Point, Directional };

struct Light {
  int id = 0;
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();  // Point: position in the stage frame
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();    // Directional: unit vector toward the light
  // Relative RGB radiant intensity. For a point light the irradiance on a surface facing it at
  // distance r is intensity_rgb * (reference_distance_mm / r)^2; for a directional light it is
  // intensity_rgb. 1.0 is the nominal LED.
  Eigen::Vector3d intensity_rgb = Eigen::Vector3d::Ones();
};

struct CameraModel {
  int width = 512;
  int height = 512;
  double pixel_pitch_um = 0.62;    // on the sample
  double magnification = 5.0;
  double sensor_pitch_um = 3.1;
  int bit_depth = 12;
  Eigen::Vector3d view = Eigen::Vector3d::UnitZ();  // unit vector from the sample toward the camera
};

struct Rig {
  std::string name = "simulated";
  LightModel light_model = LightModel::Point;
  double reference_distance_mm = 40.0;  // distance at which a point light's intensity is defined
  std::vector<Light> lights;
  CameraModel camera;

  // Stage-frame position (mm) of pixel centre (col, row) at height `height_um` above the stage
  // (inline: the LED visibility calls it per pixel and LED).
  Eigen::Vector3d pixelPosition_mm(double col, double row, double height_um = 0.0) const {
    const double pitch_mm = camera.pixel_pitch_um * 1e-3;
    return {(col + 0.5 - camera.width * 0.5) * pitch_mm, (camera.height * 0.5 - row - 0.5) * pitch_mm, height_um * 1e-3};
  }
  // Unit vector from `point_mm` toward light `index` (for directional lights, its direction).
  Eigen::Vector3d lightDirection(size_t index, const Eigen::Vector3d& point_mm) const;
  // Irradiance per unit of intensity_rgb on a surface facing the light at `point_mm`
  // (the 1/r^2 falloff relative to the reference distance; 1 for directional lights).
  double falloff(size_t index, const Eigen::Vector3d& point_mm) const;
  // The dome's diffuse stray light per unit of intensity_rgb at `point_mm` (paper Section 3.2,
  // Fig. 7b: about 10 % of an LED's direct light at the zenith down to about 3 % at grazing):
  // fraction(theta) cos(theta) falloff, the fraction linear in the LED's polar angle theta from
  // `zenith` to `grazing`. Unshadowed and independent of the surface normal. Shared by the normal
  // estimators (SH, photometric stereo) and the SVBRDF fit's optional stray term.
  double strayIrradiance(size_t index, const Eigen::Vector3d& point_mm, double zenith, double grazing) const;

  Json toJson() const;
  // Parses and validates (positions finite, directions non-zero, intensities >= 0, sizes > 0).
  static Rig fromJson(const JsonRef& j);
};

}  // namespace md
