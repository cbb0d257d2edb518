#pragma once
// Specular and roughness maps from the fitted bases and weights, and the GGX roughness of a basis.
//
//   specular(x) (RGB)  = sum_k w_k(x) rho_s,k F_k                (F_k: fresnel_rgb at theta_d = 0)
//   alpha(x)           = sum_k w_k(x) s_k alpha_k / sum_k w_k(x) s_k,   s_k = rho_s,k mean(F_k)
//                        (1 where no basis has a specular lobe)
//
// alpha_k is the GGX (Trowbridge-Reitz) alpha whose normalised NDF
//   D(theta) = alpha^2 / (pi cos^4 theta (alpha^2 + tan^2 theta)^2)
// is closest, in least squares over the 90 bin centres weighted by each bin's projected solid angle
// (sin theta cos theta), to the basis' tabulated NDF (the table is normalised the same way:
// integral D cos dw = 1). The roughness map is this alpha; glTF's perceptual roughness is
// sqrt(alpha) (glTF 2.0: alpha = roughness^2).
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "core/svbrdf/model.hpp"

namespace md::exporting {

double ggxNdf(double theta_rad, double alpha);
// In [0.005, 1.5].
double effectiveGgxAlpha(const std::array<double, svbrdf::kNdfBins>& ndf);
// The fit's specular map (CV_32FC3, in the units of rho_s) and roughness map (CV_32FC1, GGX alpha).
cv::Mat specularMap(const svbrdf::Svbrdf& fit);
cv::Mat roughnessMap(const svbrdf::Svbrdf& fit);

}  // namespace md::exporting
