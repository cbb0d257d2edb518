#pragma once
// The height view's measurements, without Qt or VTK: the map's coordinates in µm, plane fits for
// tilt removal, bilinear samples, height profiles along a line and the ray/surface intersection that
// picking uses.
//
// Coordinates follow the session's stage frame (core/rig/rig.hpp, core/export): pixel (row r,
// column c) of a W x H map at pitch p has its centre at x = (c + 0.5 - W/2) p, y = (H/2 - r - 0.5) p
// (rows grow toward -y), and its height z in µm. Everything here is in µm.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace md::widgets::heightfield {

// The map's grid: size and pitch (µm per pixel on the sample).
struct Grid {
  int rows = 0, cols = 0;
  double pitch_um = 1.0;
  // Continuous pixel coordinates (column, row; pixel centres at integers) <-> x, y in µm.
  Eigen::Vector2d toUm(double col, double row) const {
    return {(col + 0.5 - cols * 0.5) * pitch_um, (rows * 0.5 - row - 0.5) * pitch_um};
  }
  Eigen::Vector2d toPixel(double x_um, double y_um) const {
    return {x_um / pitch_um - 0.5 + cols * 0.5, rows * 0.5 - 0.5 - y_um / pitch_um};
  }
};

// Checks a height map (non-empty CV_32FC1) and its pitch (finite, > 0); throws md::InputError
// naming `what` otherwise.
void validateHeights(const cv::Mat& height_um, double pitch_um, const char* what = "height map");

// z = a x + b y + c (x, y, z in µm).
struct Plane {
  double a = 0, b = 0, c = 0;
  double at(double x_um, double y_um) const { return a * x_um + b * y_um + c; }
  // The plane's tilt from horizontal, degrees.
  double tiltDeg() const;
};

// Least-squares plane through the finite heights (and mask != 0 where a mask is given), solved with
// Eigen. Throws md::InputError with fewer than three usable pixels or when they are collinear.
Plane fitPlane(const cv::Mat& height_um, double pitch_um, const cv::Mat& mask = cv::Mat());
// The plane through three points (x, y, z in µm). Throws md::InputError when they are collinear in
// x-y (the plane would be vertical or undefined).
Plane planeThrough(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);
// height - plane, per pixel (non-finite heights stay as they are).
cv::Mat subtractPlane(const cv::Mat& height_um, double pitch_um, const Plane& plane);
// Root mean square of the finite heights about their mean, µm.
double rmsAboutMean(const cv::Mat& height_um);

// Bilinear sample at continuous pixel coordinates; nullopt outside the pixel centres' rectangle
// or where a neighbour is not finite.
std::optional<double> sampleBilinear(const cv::Mat& height_um, double col, double row);
// The height at x, y (µm), bilinear; nullopt outside the map.
std::optional<double> heightAt(const cv::Mat& height_um, double pitch_um, double x_um, double y_um);

// Heights along the segment from `from` to `to` (x, y in µm): `samples` evenly spaced points
// (0: one per pixel of length, at least 2). Points outside the map are left out.
struct Profile {
  std::vector<double> distance_um;  // from `from`, along the segment
  std::vector<double> height_um;
  std::vector<Eigen::Vector2d> xy_um;
  Eigen::Vector2d from_um{0, 0}, to_um{0, 0};
  double length_um() const { return (to_um - from_um).norm(); }
};
Profile profile(const cv::Mat& height_um, double pitch_um, const Eigen::Vector2d& from_um, const Eigen::Vector2d& to_um,
                int samples = 0);

// The first intersection of a ray with the surface z = exaggeration * h(x, y): origin and
// direction in the view's world frame (x, y in µm, z in exaggerated µm). Returns x, y and the
// map's height h (not exaggerated) there, or nullopt when the ray misses the map.
std::optional<Eigen::Vector3d> intersectRay(const cv::Mat& height_um, double pitch_um, double exaggeration,
                                            const Eigen::Vector3d& origin, const Eigen::Vector3d& direction);

// A grid that keeps every `stride`-th row and column of a rows x cols map, always with the last
// one: the indices kept along one axis.
std::vector<int> strideIndices(int n, int stride);

}  // namespace md::widgets::heightfield
