#pragma once
// The reflectance model of Nam et al. 2016 (Section 4.1, eq. 1-2), as MicroDome fits it.
//
//   L(x, o, i) = R(x, o, i) (n.i) E_i(x)
//   R = rho_d / pi + rho_s D(h) G(n, o, i) F / (4 (n.o)(n.i)),     h = normalize(o + i)
//
// Per basis: RGB diffuse albedo rho_d (`diffuse_rgb`), a monochrome specular weight rho_s
// (`specular`), one RGB Fresnel colour F (`fresnel_rgb`, CONSTANT per basis - not Schlick; the fit
// keeps its largest channel at 1 so that `specular` carries the magnitude), and a non-parametric NDF
// D tabulated in kNdfBins = 90 bins over theta_h (1 degree each, values at the bin centres 0.5, 1.5,
// ... 89.5 degrees, linear interpolation between centres; constant below 0.5 degrees; linear to 0 at
// 90 degrees). The fit keeps D non-negative and non-increasing and normalised so that
// integral D(h) (h.n) dw_h = 1 over the hemisphere (ndfProjectedIntegral() == 1); `specular` then is
// the specular albedo scale.
//
// Fresnel's dependence on theta_d (an extension of the paper's model, FitOptions::fresnel_theta_d;
// Basis::fresnel_slope, 0 = the paper's constant colour): F_c(theta_d) = fresnel_rgb[c] * (1 +
// fresnel_slope * (1 - cos theta_d)), cos theta_d = o.h = i.h - the first-order term of a Fresnel
// curve in cos theta_d. theta_d depends on the light and the view only, not on the normal.
// fresnel_slope >= -1 keeps F >= 0 up to grazing.
//
// Shadowing/masking G: either the V-groove term of Cook-Torrance (shadowing_from_ndf == false, the
// starting point of the fit) or, once derived from the NDF (shadowing_from_ndf == true), the
// Ashikhmin-Premoze-Shirley (2000) term G = G1(o) G1(i) with
//   G1(k) = (k.n) / integral <k.h> D(h) dw_h        (<.> clamps at 0; D normalised as above)
// tabulated in `shadowing_table` over the angle theta_k of k from n at the same 90 bin centres
// (linear interpolation; 1 at normal incidence by construction of the normalisation).
// A pixel's BRDF is the non-negative weighted sum of the bases (Svbrdf::weights).
#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/util/json_util.hpp"

namespace md {
class Session;
}

namespace md::svbrdf {

inline constexpr int kNdfBins = 90;  // theta_h bins of 1 degree, values at bin centres (0.5, 1.5, ...)

struct Basis {
  Eigen::Vector3d diffuse_rgb = Eigen::Vector3d::Zero();  // rho_d (albedo; BRDF term rho_d / pi)
  double specular = 0;                                     // rho_s
  Eigen::Vector3d fresnel_rgb{1, 1, 1};                    // F at theta_d = 0 (constant when fresnel_slope = 0)
  double fresnel_slope = 0;                                // F's relative rise per unit of (1 - cos theta_d)
  std::array<double, kNdfBins> ndf{};                      // D at bin centres (1/sr)
  std::array<double, kNdfBins> shadowing_table{};          // derived: G1 at theta = bin centres
  bool shadowing_from_ndf = false;                         // false: V-groove G; true: shadowing_table
  // Response to the dome's stray light (not part of the BRDF): the basis' albedo for diffuse,
  // unshadowed ambient light, in the units of diffuse_rgb (a Lambertian basis has ambient = diffuse).
  // The fit predicts ambient_rgb / pi * stray_l per light (FitOptions::stray_*; docs/svbrdf-fit.md).
  Eigen::Vector3d ambient_rgb = Eigen::Vector3d::Zero();
  std::string name;                                        // optional label ("basis 0", material name)
  // Extension beyond the paper's model (FitOptions::ndf_per_channel): one NDF per colour channel.
  // When set, channel c has the lobe specular * fresnel_rgb[c] * ndf_rgb[c] (each table normalised
  // like `ndf`, so fresnel_rgb carries each channel's lobe scale) and the APS shadowing derived from
  // it (shadowing_rgb[c]); `ndf` and `shadowing_table` then hold the mean of the three (for display
  // and for code that wants one lobe). Measured materials (MERL) have lobes of different widths per
  // channel, which one monochrome NDF cannot represent: docs/svbrdf-fit.md.
  bool ndf_per_channel = false;
  std::array<std::array<double, kNdfBins>, 3> ndf_rgb{};
  std::array<std::array<double, kNdfBins>, 3> shadowing_rgb{};
};

// The NDF table and the shadowing table a basis uses for channel c (ndf / shadowing_table unless
// ndf_per_channel).
const std::array<double, kNdfBins>& ndfTable(const Basis& b, int c);
const std::array<double, kNdfBins>& shadowingTable(const Basis& b, int c);
// A paper-model basis as a per-channel one (the three channels start equal to `ndf`).
void makePerChannel(Basis& b);

// The Fresnel factor of a basis relative to fresnel_rgb: 1 + fresnel_slope (1 - cos theta_d).
inline double fresnelFactor(const Basis& b, double cos_theta_d) {
  return 1.0 + b.fresnel_slope * (1.0 - cos_theta_d);
}
inline constexpr double kFresnelSlopeMin = -1.0, kFresnelSlopeMax = 20.0;

// Bin centre of bin b in radians.
double ndfBinCentre_rad(int b);
// D(theta_h): linear interpolation between bin centres.
double ndfAt(const Basis& b, double theta_h_rad);
double tableAt(const std::array<double, kNdfBins>& table, double theta_rad);
// G1(theta) of a basis: from shadowing_table when derived, else (for diagnostics) the V-groove G1
// towards the normal half-vector (1 for all theta < 90 deg).
double shadowingAt(const Basis& b, double theta_rad);
// The V-groove (Cook-Torrance) G: min(1, 2(n.h)(n.o)/(o.h), 2(n.h)(n.i)/(o.h)).
double vgrooveG(const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i);
// The full G used by evalBasis (V-groove or APS product, per shadowing_from_ndf).
double shadowingG(const Basis& b, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i);
// The same for channel c (differs only for a per-channel basis).
double shadowingG(const Basis& b, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i, int c);
// The specular lobe's albedo under uniform diffuse light, seen along the normal (o = n), as weights on
// the NDF's bin-centre values of channel c: integral over the hemisphere of D(theta_i / 2)
// G(n, n, i) / 4 dw_i = sum_b q_b D_b (D interpolated as tableAt; G from the basis' current
// shadowing). Only bins up to 45 degrees carry weight (theta_h = theta_i / 2).
std::array<double, kNdfBins> lobeAlbedoWeights(const Basis& b, int c);
// The basis' directional albedo at o = n per channel: rho_d + specular * fresnel_c * sum_b q_b D_b.
// It is the basis' response to the dome's stray light (uniform, diffuse), which the fit uses for
// ambient_rgb when it models the stray light (FitOptions::stray_light; docs/svbrdf-fit.md).
Eigen::Vector3d directionalAlbedo(const Basis& b);

// integral D(h) (h.n) dw_h over the hemisphere (numerically, with the table's interpolation).
double ndfProjectedIntegral(const std::array<double, kNdfBins>& ndf);
// Scales the NDF so that ndfProjectedIntegral == 1 and folds the factor into `specular`
// (the product specular * D is unchanged). A zero NDF becomes specular = 0, D = 0.
// A per-channel basis: each channel's table is normalised, the factors go into specular *
// fresnel_rgb (largest channel of fresnel_rgb 1), and `ndf` becomes the mean of the three.
void normaliseNdf(Basis& b);
// APS 2000 G1 table from an NDF (normalised internally): G1(theta_k) at the 90 bin centres.
std::array<double, kNdfBins> shadowingFromNdf(const std::array<double, kNdfBins>& ndf);
// Recomputes b.shadowing_table from b.ndf (and shadowing_rgb from ndf_rgb) and sets
// shadowing_from_ndf = true.
void refreshShadowing(Basis& b);

// Beckmann NDF (normalised: integral D cos = 1), slope RMS `alpha`; and the Smith G1 that
// belongs to it (analytic) - references for tests and for synthetic data.
double beckmannNdf(double theta_h_rad, double alpha);
double beckmannSmithG1(double theta_rad, double alpha);
// A basis with a tabulated Beckmann NDF (normalised), shadowing derived from it when `derive_g`.
Basis makeBeckmannBasis(const Eigen::Vector3d& diffuse_rgb, double specular, double alpha,
                        const Eigen::Vector3d& fresnel_rgb = Eigen::Vector3d::Ones(), bool derive_g = true);

// BRDF value (RGB, 1/sr) of basis b for normal n, view o, light i (unit vectors, same frame).
// Zero when n.o <= 0 or n.i <= 0.
Eigen::Vector3d evalBasis(const Basis& b, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i);
// Diffuse and specular parts separately (specular part WITHOUT rho_s and F: D G / (4 (n.o)(n.i))).
struct BasisTerms { double diffuse = 0; double specular_shape = 0; };
BasisTerms basisTerms(const Basis& b, const Eigen::Vector3d& n, const Eigen::Vector3d& o, const Eigen::Vector3d& i);
// Weighted sum over bases (weights: K values).
Eigen::Vector3d evalMixture(const std::vector<Basis>& bases, const float* weights, const Eigen::Vector3d& n,
                            const Eigen::Vector3d& o, const Eigen::Vector3d& i);

struct Svbrdf {
  std::vector<Basis> bases;
  cv::Mat weights;  // CV_32FC(K) per pixel
  cv::Mat normals;  // CV_32FC3, unit normals, stage frame
  int K() const { return static_cast<int>(bases.size()); }
};

// bases.json: {"model": "microdome-nam2016", "ndf_bins": 90, "ndf_bin_deg": 1,
//              "fresnel": "constant-rgb" | "rgb-linear-in-cos-theta-d" (some fresnel_slope != 0),
//              "bases": [{"name", "diffuse_rgb": [3], "specular", "fresnel_rgb": [3], "fresnel_slope", "ndf": [90],
//                         "shadowing": "vgroove" | "aps2000", "shadowing_table": [90]
//                         [, "ndf_rgb": [[90] x 3], "shadowing_rgb": [[90] x 3]]}]}   (per-channel bases)
Json basesToJson(const std::vector<Basis>&);
std::vector<Basis> basesFromJson(const JsonRef&);
// results/svbrdf/: bases.json, weights_<k>.exr (Y, float), normals.exr (RGB, float).
Svbrdf loadSvbrdf(const Session&);
void saveSvbrdf(Session&, const Svbrdf&);

}  // namespace md::svbrdf
