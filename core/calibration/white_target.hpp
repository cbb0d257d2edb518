#pragma once
// The stage normal, the per-LED RGB intensities and the flat field from a flat diffuse white target
// captured under every LED (docs/calibration.md, "Stage normal" and "Intensity and flat field").
//
// A white target under LED l gives, per pixel p and channel k,
//   W_lk(p) = s_lk · m_l(p; n) · F_k(p) · (1 + q_lk(p)),
//   m_l(p; n) = max(0, n·d_l(p)) · falloff_l(p) + stray_l(p)   (the rig's model, stage frame)
// with n the stage normal in the camera frame, s_lk the LED's intensity, F_k the flat field common
// to every LED (vignetting, the target's own texture) and q_lk a smooth per-LED residual.
//
// What a flat target can and cannot tell: from one placement the normal and the per-LED
// intensities trade exactly (any normal explains the images with intensities s_l / m_l(n)), so the
// stage normal is solved with the intensities as a common scale and their spread treated as
// noise, uncorrelated with the LED's direction; the tilt shows as a dipole over the dome that
// grows with tan(zenith). Its accuracy is set by the intensity spread (about ±10 %) and the light
// positions' errors; the intensities are then measured against that normal.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/rig/rig.hpp"
#include "core/util/json_util.hpp"

namespace md {
class Session;
namespace reg {
class ImageSource;
}
}  // namespace md

namespace md::calibration {

struct WhiteTargetOptions {
  int block_px = 8;                    // the images are reduced to block medians of this size
  double stray_zenith = 0.10;          // the dome's stray light (Rig::strayIrradiance)
  double stray_grazing = 0.03;
  double max_zenith_deg = 86.0;        // LEDs beyond this zenith angle (stage frame) are left out
  double min_signal = 0.02;            // ... and those whose mean is below this fraction of the LEDs' median
  // The light positions' uncertainty (mm): weighs each LED by 1 / (spread² + (tan θ · σ_pos / r)²),
  // the variance of its log signal. 0: the positions are taken as exact.
  double position_sigma_mm = 0.0;
  double intensity_spread = 0.06;      // the LEDs' relative intensity spread (standard deviation)
  double huber_sigmas = 3.0;           // robust (Huber) loss beyond this many standard deviations
  int poly_degree = 2;                 // per-LED flat-field residual: polynomial in (u, v) ∈ [-1, 1]²
  void validate() const;               // InputError naming the field
};

// The white-target images reduced to blocks: one RGB value per LED and block.
struct WhiteTargetData {
  std::vector<int> leds;               // indices into the rig's lights
  std::vector<std::string> ids;        // their conditions
  int block_px = 8, blocks_x = 0, blocks_y = 0;
  cv::Size size;
  std::vector<Eigen::Vector2d> block_centre_px;   // (col, row) of each block's centre
  std::vector<std::vector<Eigen::Vector3d>> value;  // [led][block] RGB block median (DN/s)
  std::string where;                   // the session (for errors)
};

// The point-light conditions of `s` with HDR images, read through `src` (registration applied).
// InputError naming the hdr folder when there are fewer than 6.
WhiteTargetData readWhiteTarget(const Session& s, const reg::ImageSource& src, int block_px);

// The geometry term m_l(p; n) for a flat target whose normal (camera frame) is `normal`, lights in
// the camera frame `camera_rig`: the rig is rotated into the stage frame (cameraToStage) and
// evaluated at the stage-frame pixel position.
double whiteTargetModel(const Rig& stage_rig, size_t led, double col, double row, const WhiteTargetOptions& opt);
// camera_rig rotated into the stage frame of `normal` (lights and view), as applyCalibration does.
Rig stageFrameRig(const Rig& camera_rig, const Eigen::Vector3d& normal);

struct StageNormalResult {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // camera frame, unit, z > 0
  double tilt_deg = 0, azimuth_deg = 0;  // angle from the camera axis; azimuth of the tilt (from +x toward +y)
  Eigen::Vector3d view_stage = Eigen::Vector3d::UnitZ();  // the camera axis in the stage frame
  int leds_used = 0, leds_rejected = 0;
  double residual_rms = 0;               // log units (≈ relative): the LEDs' intensity spread as seen
  double sigma_deg = 0;                  // the fit's standard error of the normal (per axis)
  int iterations = 0;
  std::vector<int> used;                 // LED indices used
  std::vector<int> rejected;             // LED ids left out (zenith, signal) or rejected as outliers
  Json toJson() const;
};

// The flat field a point-light image of LED `led_id` is divided by: F(p) · (1 + q_l(p)).
struct FlatField {
  cv::Mat common;                        // CV_32FC3
  int degree = 2;
  std::map<int, std::array<std::vector<double>, 3>> poly;  // by LED id
  bool empty() const { return common.empty(); }
  // Divides `image` (CV_32FC3, the full field or its `roi`) by the flat field of LED `led_id`
  // (< 0: the common map only, for patterns and all-on frames).
  void apply(cv::Mat& image, const cv::Rect& roi, int led_id) const;
};
// An intensity reference that breaks the normal/intensity trade: each LED's highlight flux on a
// chrome ball (same rig), J_l = s_l · h(θ_l) · falloff_l with h an unknown smooth function of the
// LED's angle from the camera axis alone (a sphere looks the same from every azimuth), so the
// ratio W_l / J_l no longer holds s_l and the tilt's azimuthal dipole is left to measure.
struct IntensityReference {
  std::map<int, double> flux;          // by LED index: the highlight's flux (R + G + B, DN/s · px)
  double sigma = 0.004;                // its relative noise (standard deviation)
  std::string source;                  // the chrome-ball session
  int found = 0, skipped = 0;          // highlights measured, LEDs left out (highlight near the border)
};
struct BallFluxOptions {
  int window_px = 5;                   // the highlight's flux: a disk of this radius around the brightest pixel
  int annulus_inner_px = 7, annulus_outer_px = 10;  // the background (stray light on the ball): median of this ring
};
// The highlight fluxes of every point-light image of a chrome-ball session, divided by the flat field
// first when one is given (the flat field of the white target).
IntensityReference chromeBallReference(const Session& ball, const reg::ImageSource& src, const FlatField* ff,
                                       const BallFluxOptions& opt = {});

// Photometric stereo on the flat target: the normal and a per-block scale (the flat field) by
// robust weighted least squares (Ceres) on log signals over every LED and block; with a reference,
// on log(W / J) with h(θ) (a polynomial of degree 4 in 1 - cos θ) fitted beside them.
StageNormalResult solveStageNormal(const Rig& camera_rig, const WhiteTargetData& data, const WhiteTargetOptions& opt,
                                   const IntensityReference* reference = nullptr);

struct LedIntensity {
  int id = 0;
  size_t index = 0;
  Eigen::Vector3d intensity_rgb = Eigen::Vector3d::Ones();  // camera RGB, relative (mean 1 per channel)
  Eigen::Vector3d raw = Eigen::Vector3d::Zero();            // DN/s per unit of the model
  std::array<std::vector<double>, 3> poly;                  // per channel: residual polynomial coefficients
  double residual_rms = 0;                                  // of the flat-fielded block ratios after the polynomial
};

struct IntensityResult {
  std::vector<LedIntensity> leds;
  cv::Mat flat_field;                    // CV_32FC3, mean 1 per channel over the field
  int poly_degree = 2;
  double flat_field_min = 0, flat_field_max = 0;
};

// The monomials u^i v^j (i + j <= degree) in the order the coefficients are stored.
std::vector<double> polyTerms(double u, double v, int degree);
// u, v ∈ [-1, 1] of pixel (col, row) in a w × h image.
Eigen::Vector2d polyCoords(double col, double row, int w, int h);

// The per-LED intensities and the flat field given the stage normal: reads every image once more
// (through `src`) for the full-resolution flat field.
IntensityResult measureIntensities(const Rig& camera_rig, const Eigen::Vector3d& normal, const WhiteTargetData& data,
                                   const reg::ImageSource& src, const WhiteTargetOptions& opt);

// Loads the intensity section's flat field of the calibration in `dir` (InputError naming the file).
FlatField loadFlatField(const std::filesystem::path& calibration_dir);

// An ImageSource dividing the point-light images of `s` by the flat field (other conditions by
// the common map only). The session and `inner` must outlive it.
std::unique_ptr<reg::ImageSource> flatFieldedSource(const Session& s, std::unique_ptr<reg::ImageSource> inner, FlatField ff);
// The session's images as the calibrated pipeline should read them: reg::openImageSource(s), divided
// by the flat field of the calibration applied to the session (session.json "calibration": its
// "file", when that calibration's intensity section has a flat field); just openImageSource(s)
// otherwise. The hook for normals and the SVBRDF fit (docs/calibration.md, "Using the flat field").
std::unique_ptr<reg::ImageSource> calibratedImageSource(const Session& s);

// The simulator's truth (ground_truth/rig_truth.json) as far as these calibrations need it.
struct WhiteTargetTruth {
  bool present = false;
  std::string file;
  Eigen::Vector3d stage_normal = Eigen::Vector3d::UnitZ();  // camera frame
  Eigen::Matrix3d colour_matrix = Eigen::Matrix3d::Identity();  // camera RGB = M · linear sRGB
  double vignetting = 0;
  std::map<int, Eigen::Vector3d> intensity_rgb;  // linear sRGB, by LED id
  std::map<int, Eigen::Vector3d> position_mm;    // camera frame, by LED id
};
// present = false when the session has no rig truth; InputError naming the file when it is malformed.
WhiteTargetTruth readWhiteTargetTruth(const Session& s);
// camera_rig with the truth's LED positions (camera frame).
Rig withTrueLightPositions(const Rig& camera_rig, const WhiteTargetTruth& t);
// Angle (degrees) between a measured and the true stage normal.
double normalErrorDeg(const Eigen::Vector3d& measured, const Eigen::Vector3d& truth);
// The intensities against the truth, like with like: the camera sees M · (LED rgb) on a white
// target, so the measured camera-RGB intensities are compared with M · truth, both normalised to
// mean 1 per channel over the measured LEDs ("camera"); also M⁻¹ · measured against the truth
// ("linear_srgb"). Each: rms, mean_abs, max (relative). The flat field against the truth's
// vignetting (both mean 1): rms and max.
Json intensityErrors(const IntensityResult& r, const WhiteTargetTruth& t, cv::Size size);

// `microdome calibrate stage` and `microdome calibrate intensity` (and the calibration wizard):
// run on one white-target session, write the section (stage; intensity with maps/flat_field.exr)
// into the calibration folder `cal_dir` (created for the session's nominal rig when absent) and
// return the report that `--json` prints, with "truth" figures when the session carries
// ground_truth/rig_truth.json. The light positions come from the calibration's lights section
// when it has one, else from the session's (nominal) rig. Options (JSON, as the CLI's flags):
//   block_px, max_zenith_deg, position_sigma_mm ("auto": 0 for measured positions' own figure,
//   1 mm for nominal ones), poly_degree, truth_lights (evaluation only: the truth's LED positions).
// Intensity uses the calibration's stage section when it has one, else solves the normal first.
Json calibrateStage(const std::filesystem::path& session, const std::filesystem::path& cal_dir, const Json& options = Json::object());
Json calibrateIntensity(const std::filesystem::path& session, const std::filesystem::path& cal_dir, const Json& options = Json::object());

}  // namespace md::calibration
