#pragma once
// Camera RGB -> linear sRGB (D65) from the 24 patches of a ColorChecker (docs/calibration.md,
// "Colour"). The camera's values are first white-balanced and their exposure normalised: one gain
// per channel, least squares over the neutral patches 19..23 (white .. neutral 3.5; black is left
// out, as flare and noise weigh most there) against the patches' reference linear sRGB. Two models
// are then fitted to the balanced values:
//   - a 3 x 3 matrix: linear least squares in linear sRGB, then refined (Ceres, Levenberg-Marquardt)
//     to minimise the sum of squared CIEDE2000 differences to the reference L*a*b* (D50);
//   - a degree-2 root-polynomial (Finlayson, Mackiewicz and Hurlbert 2015: R, G, B, sqrt(RG),
//     sqrt(GB), sqrt(RB); a 3 x 6 matrix, exposure-invariant like the 3 x 3), fitted the same way.
// Each model's held-out error is the mean ΔE00 of leave-one-out over the patches (the whole chain,
// white balance included, refitted without the patch); the model with the lower one is chosen.
// Patches whose reference lies outside the sRGB gamut (the simulator clips them) are flagged.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/calibration/colour_chart.hpp"

namespace md {
class Session;
}

namespace md::calibration {

enum class ColourModel { Matrix3x3, RootPolynomial2 };
const char* colourModelName(ColourModel m);  // "matrix-3x3", "root-polynomial-2"

struct ColourFitOptions {
  std::vector<int> neutral_patches{19, 20, 21, 22, 23};  // 1-based, for the white balance
  std::vector<int> excluded_patches;                     // 1-based, left out of every fit (still reported)
  bool perceptual = true;  // refine the least-squares fit to minimise ΔE00 (Ceres)
  bool leave_one_out = true;
};

struct ColourModelFit {
  ColourModel model = ColourModel::Matrix3x3;
  Eigen::MatrixXd coefficients;  // 3 x 3 or 3 x 6, acting on white-balanced camera RGB (or its root-polynomial terms)
  std::vector<double> delta_e;        // per patch (24), the model fitted on all patches
  double mean_delta_e = 0, max_delta_e = 0;
  std::vector<double> loo_delta_e;    // per patch: fitted without it (NaN for excluded patches)
  double loo_mean_delta_e = 0, loo_max_delta_e = 0;
  bool converged = true;
};

struct PatchColour {
  int index = 0;  // 1..24
  std::string name;
  Eigen::Vector3d camera_rgb{0, 0, 0};     // as sampled
  Eigen::Vector3d reference_lab{0, 0, 0};  // D50
  Eigen::Vector3d reference_rgb{0, 0, 0};  // linear sRGB (D65), unclipped
  Eigen::Vector3d corrected_rgb{0, 0, 0};  // the chosen model's output
  Eigen::Vector3d corrected_lab{0, 0, 0};
  double delta_e = 0;                      // chosen model, ΔE00
  bool out_of_gamut = false;               // the reference is outside [0, 1] in linear sRGB
  bool excluded = false;
};

struct ColourCalibration {
  Eigen::Vector3d white_balance{1, 1, 1};   // gains: balanced = diag(white_balance) camera
  ColourModelFit matrix3, root_poly;
  ColourModel chosen = ColourModel::Matrix3x3;
  // camera RGB -> linear sRGB (D65): matrix3's coefficients times diag(white_balance). Always the
  // 3 x 3 model, whichever is chosen.
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();
  std::vector<PatchColour> patches;         // 24
  double mean_delta_e = 0, max_delta_e = 0; // chosen model, all patches
  double mean_delta_e_in_gamut = 0;         // chosen model, patches inside the sRGB gamut
  std::vector<std::string> warnings;

  const ColourModelFit& chosenFit() const { return chosen == ColourModel::Matrix3x3 ? matrix3 : root_poly; }
  // The chosen model applied to camera RGB (white balance included).
  Eigen::Vector3d apply(const Eigen::Vector3d& camera_rgb) const;
};

// The reference L*a*b* (D50) of the 24 patches from core/color's X-Rite table.
std::vector<Eigen::Vector3d> colorChecker24Lab();

// Fits both models to the 24 sampled camera colours against `reference_lab` (D50, reading order).
// InputError (naming `where`) when the neutral patches are dark or not positive in every channel.
ColourCalibration fitColourCorrection(const std::vector<Eigen::Vector3d>& camera_rgb,
                                      const std::vector<Eigen::Vector3d>& reference_lab, const std::string& where,
                                      const ColourFitOptions& opt = {});

// The model's output for white-balanced camera RGB.
Eigen::Vector3d applyColourModel(ColourModel model, const Eigen::MatrixXd& coefficients, const Eigen::Vector3d& balanced);

// The calibration file's "color" section (without "patches"' rectangles, which the caller adds):
// matrix, model, space, white_balance, matrix_balanced, root_polynomial, delta_e00 {mean, max,
// mean_in_gamut, per_patch}, models {matrix-3x3, root-polynomial-2: loo_mean, loo_max, mean, max},
// patches [{index, name, camera_rgb, reference_lab, corrected_lab, delta_e00, out_of_gamut}].
nlohmann::json toJson(const ColourCalibration& c);

// How far a fitted camera -> sRGB matrix is from the inverse of a known sRGB -> camera mixing
// matrix, after removing the exposure scale s (the least-squares scalar of matrix * mixing ~ s I):
// the Frobenius norm of matrix * mixing / s - I, and the largest element difference of matrix / s
// from mixing^-1.
struct MatrixComparison {
  double scale = 0, frobenius = 0, max_element_error = 0;
};
MatrixComparison compareWithInverse(const Eigen::Matrix3d& matrix, const Eigen::Matrix3d& mixing);

// ---- The whole colour calibration, as `microdome calibrate color` and the wizard run it ----
struct ColourCalibrateOptions {
  ChartOptions chart;
  ColourFitOptions fit;
  // From a request's options (the CLI's flags): {"sample_fraction": F, "exclude": [I, ...],
  // "no_refine": true}. InputError naming the field for bad values.
  static ColourCalibrateOptions fromJson(const nlohmann::json& options);
};

struct ColourRun {
  ChartDetection chart;
  ColourCalibration fit;
};

// The "color" section for a linear CV_32FC3 image: toJson(fit) plus "source", "images", "reference",
// the patches' rect_px, sample_rect_px, centre_px, corners_px, found, camera_spread, pixels, "chart"
// (found_patches, rotation_deg, mirrored, pitch_px, patch_side_px, grid_rms_px, orientation_margin,
// sample_fraction) and "warnings" (the detection's and the fit's, and the out-of-gamut patches).
// `where` names the image in errors (no chart found, ...).
nlohmann::json colourSection(const cv::Mat& image, const std::string& where, const std::string& source,
                             const std::vector<std::string>& images, const ColourCalibrateOptions& opt, ColourRun* run = nullptr);

// A session's chart image: the mean of its all-on HDR images (registered when the session has a
// registration). `used` gets their condition ids. InputError when it has none.
cv::Mat sessionChartImage(const Session& s, std::vector<std::string>* used = nullptr);

// For a simulated session (ground_truth/): the camera's mixing matrix from rig_truth.json (the
// identity for an unperturbed rig) against the fitted matrix, and the patch centres against
// sample.json's rectangles. An empty object for a session without ground truth.
nlohmann::json colourTruth(const Session& s, const ColourRun& run);

// Runs the colour calibration on a session's all-on images; with a non-empty `calibration_dir` writes
// the "color" section there (CalibrationFile::openOrCreate for the session's rig). Returns the report
// `calibrate color --json` prints: the section plus "part": "color", "input", "truth" (simulated
// sessions) and "calibration": {"dir", "revision"}.
nlohmann::json calibrateColourSession(const Session& s, const std::filesystem::path& calibration_dir,
                                      const ColourCalibrateOptions& opt = {}, ColourRun* run = nullptr);

}  // namespace md::calibration
