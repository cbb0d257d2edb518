#pragma once
// A fitted SVBRDF against the simulator's ground truth (ground_truth/ of a simulated session):
// basis-to-material matching and weight-map agreement, per-material BRDF errors, the 135 degree
// slice, and the normal deviation (roughness). Definitions in docs/evaluation.md and docs/metrics.md.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/evaluation/brdf_compare.hpp"
#include "core/sim/materials.hpp"
#include "core/svbrdf/model.hpp"
#include "core/util/json_util.hpp"

namespace md {
class Session;
}

namespace md::eval {

struct GroundTruth {
  cv::Mat material_ids;                 // CV_8UC1
  std::vector<sim::Material> materials; // by id
  cv::Mat normals;                      // CV_32FC3
  std::string preset;                   // from sample.json ("" if absent)
};
// Reads ground_truth/{material_ids.png, materials.json, normals.exr, sample.json}. InputError names
// the file when one is missing or malformed.
GroundTruth loadGroundTruth(const Session& s);

// What a session's ground truth holds. A simulated session has all of it; an imported one (DiLiGenT
// with Normal_gt) only ground_truth/normals.exr, so the members that need a material map skip it.
bool hasMaterialMap(const Session& s);    // ground_truth/material_ids.png (and so materials.json)
bool hasTrueNormals(const Session& s);    // ground_truth/normals.exr
std::string groundTruthPreset(const Session& s);  // ground_truth/sample.json "preset", "" if absent

// The radiometric scale (DN/s per unit of BRDF x cosine x rig intensity x falloff) that turns the
// fitted bases into BRDF units (1/sr): session.json calibration "radiometric_scale_dn_per_s" when
// present, else the simulator's render option led_dn_per_s recorded in the "simulate" history
// entry, else 1 (and `source` says which).
double radiometricScale(const Session& s, std::string* source = nullptr);

// Local-frame BRDFs.
LocalBrdf localBrdf(const svbrdf::Basis& b, double scale = 1.0);           // evalBasis(b, z, o, i) * scale
LocalBrdf localBrdf(const sim::Material& m);
LocalBrdf localMixture(const std::vector<svbrdf::Basis>& bases, const std::vector<double>& w, double scale = 1.0);

struct MaterialReport {
  int id = 0;
  std::string name;
  int basis = -1;              // matched basis (-1 none)
  double pixel_fraction = 0;   // of the field
  double basis_error = 0;      // relative RMS over comparisonDirections(), matched basis x its mean weight there
  double mixture_error = 0;    // same for the pixel-mean BRDF of the material's pixels (all bases)
  SliceError slice;            // 135 degree slice of the pixel-mean BRDF (green)
};

struct BrdfReport {
  double scale = 1;
  std::string scale_source;
  Matching matching;
  std::vector<MaterialReport> materials;
  double median_basis_error = 0, median_mixture_error = 0, median_slice_error = 0;
  Json toJson() const;
};

BrdfReport compareBrdfs(const svbrdf::Svbrdf& fit, const GroundTruth& gt, double scale, const cv::Mat& mask = cv::Mat());

struct RoughnessReport {
  double ours_deg = 0;   // normal deviation of the fitted normals
  double truth_deg = 0;  // of the ground-truth normals
  Json toJson() const;
};
RoughnessReport compareRoughness(const cv::Mat& normals, const cv::Mat& truth_normals, const cv::Mat& mask = cv::Mat());

// Angular error of a normal map against gt.normals, by ground-truth material: one entry per
// material present in the field (inside `mask` when given), in id order:
// {"id", "name", "pixel_fraction" (of the pixels compared), "mean_deg", "median_deg", "p95_deg",
//  "pixels"}. Where the error of a whole map comes from (docs/evaluation.md).
Json normalErrorByMaterial(const cv::Mat& normals, const GroundTruth& gt, const cv::Mat& mask = cv::Mat());

// Angular error of a normal map against the true normals, by the true slope (the true normal's
// angle from the stage's z axis) in the bins [0, 5), [5, 10), [10, 20), [20, 30), [30, 40),
// [40, 50), [50, 90] degrees: one entry per bin with pixels (inside `mask` when given):
// {"from_deg", "to_deg", "pixel_fraction", "mean_deg", "median_deg", "p95_deg", "pixels",
//  "slope_bias_deg"}. slope_bias_deg is the mean of (the map's slope - the true slope): negative
// where the map is flatter than the truth (as unmodelled stray light makes steep flanks;
// docs/evaluation.md). Pixels whose estimate is zero or not finite count in the angular figures
// (as 180 degrees) but not in the bias.
Json normalErrorBySlope(const cv::Mat& normals, const cv::Mat& truth_normals, const cv::Mat& mask = cv::Mat());

}  // namespace md::eval
