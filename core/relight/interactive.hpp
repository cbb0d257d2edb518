#pragma once
// Interactive relighting: a per-pixel cache of a fitted SVBRDF for the fixed orthographic view, so
// that a new light costs a few table lookups per pixel instead of evalBasis' trigonometry.
//
// For the model of core/svbrdf/model.hpp and render.hpp's image model, basis k's contribution at a
// pixel with unit normal n, view o and light i is
//   w_k [ rho_d/pi (n.i) + rho_s F_k(theta_d) D_k(n.h) G1_k(n.o) G1_k(n.i) / (4 n.o) ] E
// (APS shadowing; the (n.i) of the image model cancels the BRDF's). n.o and hence G1_k(n.o) / (4 n.o)
// are fixed per pixel: the cache holds per pixel the normal, the diffuse colour sum_k w_k rho_d/pi
// and per lobe (one per basis, three for a basis with one NDF per colour channel) the factor
// w_k G1(n.o) / (4 n.o). D and G1 are tabulated once per lobe over u = sqrt(1 - cos theta) (2048
// entries, linear interpolation; u keeps the table fine near theta = 0 where sharp lobes live). A
// frame evaluates F at the frame's theta_d (directional light; per pixel for a point light, whose
// direction and half vector vary over the field) and shades every row band on all cores
// (cv::parallel_for_). A V-groove basis (shadowing not derived from its NDF) computes its G per
// pixel instead.
//
// The reference is relight::render (exact evalBasis per pixel): tests/relight asserts the cache
// agrees with it (PSNR, docs/benchmarks.md "Interactive relighting"). Not covered: cast shadows of
// a relief (RenderOptions::cast_shadows) and the roi; a height map changes only the pixel positions
// of a point light, as in render().
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "core/relight/render.hpp"

namespace md::relight {

struct InteractiveOptions {
  Eigen::Vector3d view{0, 0, 1};  // unit vector toward the camera (orthographic), as RenderOptions::view
  cv::Mat height_um;               // optional CV_32FC1 height map: pixel positions for point lights
  int downsample = 1;              // >= 1: the cache works on the maps reduced by this factor (dragging)
};

class RelightCache {
 public:
  RelightCache() = default;
  // Validates `s` (validateSvbrdf) and the options (InputError naming "relight cache"), then
  // precomputes. With downsample f > 1 the weights and normals are averaged over f x f blocks
  // (cv::resize INTER_AREA, normals renormalised) and the grid's pitch is multiplied by f.
  RelightCache(const svbrdf::Svbrdf& s, const Rig& grid, const InteractiveOptions& opt = {});

  // The image under `light` (CV_32FC3, size()), radiance as relight::render gives it.
  cv::Mat render(const RenderLight& light) const;
  void render(const RenderLight& light, cv::Mat& out) const;  // reuses `out` when it fits

  cv::Size size() const { return size_; }
  int downsample() const { return downsample_; }
  bool empty() const { return size_.area() == 0; }
  const Rig& grid() const { return grid_; }

  static constexpr int kTableSize = 2048;

 private:
  struct Lobe {
    Eigen::Vector3f colour = Eigen::Vector3f::Zero();  // rho_s * fresnel_rgb (per-channel lobe: one channel)
    float fresnel_slope = 0;
    bool vgroove = false;
    std::vector<float> D, G1;  // over u = sqrt(1 - cos theta), kTableSize entries
  };
  cv::Size size_;
  int downsample_ = 1;
  Rig grid_;
  Eigen::Vector3f view_{0, 0, 1};
  std::vector<Lobe> lobes_;
  cv::Mat normals_;  // CV_32FC3 unit normals; zero where the pixel renders black
  cv::Mat diffuse_;  // CV_32FC3: sum_k w_k rho_d / pi
  cv::Mat lobeFactor_;  // CV_32FC(lobes): w G1(n.o) / (4 n.o) (APS), w / (4 n.o) (V-groove)
  cv::Mat heightMm_;    // CV_32FC1 heights in mm (point lights), empty: the stage plane
};

// ---- Environment lighting (object-scale renders; offline) ----

// An equirectangular map: column c is the azimuth phi = 2 pi (c + 0.5) / W measured from the stage's
// +x toward +y, row r the polar angle theta = pi (r + 0.5) / H from the stage normal (+z, the top
// row); radiance in linear RGB (CV_32FC3). Only the upper half (theta < 90 degrees) lights the
// sample: the stage hides the rest.
// Reads one with core/image (OpenEXR; RGB or grey). InputError naming the file when it is not an
// image of at least 8 x 4 pixels with finite, non-negative values.
cv::Mat readEnvironmentMap(const std::filesystem::path& path);

// `samples` directional lights drawn from the upper hemisphere of `equirect` with probability
// proportional to luminance times solid angle (stratified inverse-CDF over the texels of the map
// reduced to at most 512 x 256, lights on one texel merged), each with intensity L / (N pdf) so that
// the sum of their renders estimates integral f L cos dw. `rotation_deg` turns the map about +z.
std::vector<RenderLight> environmentLights(const cv::Mat& equirect, int samples = 256, double rotation_deg = 0);

// The sum of the cache's renders under `lights` (CV_32FC3).
cv::Mat renderLights(const RelightCache& cache, const std::vector<RenderLight>& lights);

}  // namespace md::relight
