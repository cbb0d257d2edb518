#pragma once
// A second, independent multi-light renderer for testing MicroDome on data that is not its own
// simulator's. Written apart from core/sim and sharing no code with it, nor with any
// other part of MicroDome: it uses only the C++ standard library and OpenCV (images, text, PNG).
//
// Surfaces are height fields (micrometres over a pixel grid, orthographic camera looking down -z);
// BRDF families: GGX and Beckmann microfacets (isotropic or anisotropic) with height-correlated Smith
// shadowing-masking and exact Fresnel (dielectric or conductor with complex index per channel), an
// ABC lobe (Low et al. 2012 shape A / (1 + B (1 - n.h))^C with exact Fresnel), anisotropic Ward
// (1992), and Lambert; lights directional or near-field points; cast shadows by marching a ray
// from every pixel toward every light over the bilinearly interpolated height field.
// Output: 16-bit linear PNG in the DiLiGenT layout, or 8-bit sRGB / 16-bit linear PNG with an RTI
// .lp file; the truth (normals, material map, regions) beside it.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace indep {

struct V3 {
  double x = 0, y = 0, z = 0;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V3 normalized(V3 a);

using RGB = std::array<double, 3>;

// Fresnel reflectance, exact (unpolarised mean of s and p).
double fresnelDielectric(double cos_i, double eta);             // from outside (index 1) into eta
double fresnelConductor(double cos_i, double eta, double k);     // complex index eta + i k

enum class Family { Lambert, GGX, Beckmann, ABC, Ward };

struct Material {
  std::string name;
  Family family = Family::Lambert;
  RGB diffuse{0, 0, 0};        // Lambertian albedo (any family may have one)
  double alpha_x = 0.2, alpha_y = 0.2;  // microfacet / Ward roughness along the tangent and the bitangent
  bool conductor = false;
  RGB eta{1.5, 1.5, 1.5}, k{0, 0, 0};   // index of refraction (conductor: eta + i k per channel)
  RGB specular{1, 1, 1};       // scale of the specular term (Ward: rho_s; others: 1)
  double abc_a = 1, abc_b = 100, abc_c = 1.5;  // ABC lobe
  bool glossy = false;         // for scoring: a glossy metal / metallic ink
};

// BRDF (1/sr) per channel, for unit vectors in the local frame given by n, tangent t.
RGB evalBrdf(const Material& m, V3 n, V3 t, V3 wi, V3 wo);

// The pieces, public for the tests.
double ggxD(V3 h_local, double ax, double ay);
double ggxLambda(V3 w_local, double ax, double ay);
double beckmannD(V3 h_local, double ax, double ay);
double beckmannLambda(V3 w_local, double ax, double ay);

struct Light {
  V3 dir;                 // unit vector from the field centre toward the light
  double distance_mm = 0; // 0: directional; else a point at distance_mm along dir (irradiance (d/r)^2)
  RGB intensity{1, 1, 1};
};

// A dome-like set: rings of lights from `min_zenith_deg` to `max_zenith_deg` zenith angle, about
// `count` in all, with mildly varying known intensities (deterministic from `seed`).
std::vector<Light> ringLights(int count, double min_zenith_deg, double max_zenith_deg, double distance_mm, unsigned seed);

struct Scene {
  std::string name;
  int width = 0, height = 0;
  double pitch_um = 10;
  cv::Mat height_um;   // CV_64F
  cv::Mat normals;     // CV_64FC3, unit (x right, y up, z toward the camera)
  cv::Mat material;    // CV_8U ids into materials
  cv::Mat mask;        // CV_8U, 255 valid
  std::vector<Material> materials;
};

// Samples: "coin" (glossy metal field with recessed letters), "banknote" (paper, metallic ink, raised
// print), "sphere" (a glossy dielectric sphere; its normals are analytic, not differentiated).
Scene makeScene(const std::string& name, int size, unsigned seed = 1);

struct RenderOptions {
  bool cast_shadows = true;
  double noise_full_well = 20000;   // shot noise (electrons at full scale; 0 = no noise)
  double read_noise = 2e-4;         // of full scale
  double exposure_percentile = 99.0;  // this percentile of all values is mapped to exposure_level
  double exposure_level = 0.6;      // (values above 1 clip: saturated highlights)
  unsigned seed = 1;
};

// Linear radiance images (CV_64FC3, RGB order, unit = the light's intensity x BRDF x cosine), one per
// light, with shadows.
std::vector<cv::Mat> renderLinear(const Scene& s, const std::vector<Light>& lights, const RenderOptions& o);

// Is the ray from pixel (r, c) at its height toward `l` blocked by the height field?
bool castShadow(const Scene& s, int r, int c, const Light& l);

enum class Layout { Diligent16, Lp16, Lp8 };

struct WriteReport {
  double scale = 1;               // linear value x scale = full-scale fraction before clipping
  double saturated_fraction = 0;  // of all pixel-channels
  int images = 0;
};

// Writes the capture to `dir` (created): images, lights, mask.png, Normal_gt.txt / Normal_gt.png, and
// truth/ (material_ids.png, regions.json, height_um.txt is not written: normals_gt.txt suffices).
WriteReport writeCapture(const std::filesystem::path& dir, const Scene& s, const std::vector<Light>& lights,
                         const std::vector<cv::Mat>& linear, Layout layout, const RenderOptions& o);

}  // namespace indep
