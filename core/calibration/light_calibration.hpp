#pragma once
// Light positions from chrome-ball captures (`microdome calibrate lights`, docs/calibration.md
// "Light positions"): per session (one ball placement) the ball on the all-on HDR image and each
// LED's highlight on its point-light image give a ray from the ball's centre toward the LED; per
// LED the rays of every placement and the dome's known radius give its 3D position in the camera
// frame by robust least squares (Ceres).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "core/calibration/chrome_ball.hpp"
#include "core/rig/rig.hpp"
#include "core/util/json_util.hpp"
#include "core/util/progress.hpp"

namespace md {
class Session;
}

namespace md::calibration {

struct LightCalibrationOptions {
  double dome_radius_mm = 0;      // the dome's radius about the field centre; 0: the nominal rig's (median LED distance)
  double radius_sigma_mm = 0.15;  // how far an LED may sit off that radius (the prior's width)
  double robust_deg = 0.25;       // scale of the Cauchy loss on the rays' angular residuals
  // The ball's radius in the image. The outline's radius is widened by the darker ring of stage
  // around the ball (its contact shadow; about 0.8 px on the simulated rig), which tilts every normal
  // by tan(theta) * dR / R, so by default the radius is fitted to the highlights instead: each
  // highlight's distance from the centre against R sin(theta / 2), theta the nominal LED's polar
  // angle (median over the LEDs beyond 30 degrees; the LEDs' assembly offsets average out).
  // ball_radius_um > 0: the ball's known radius (its specification, µm on the sample) instead.
  double ball_radius_um = 0;
  bool radius_from_highlights = true;  // false: the outline's radius
  HighlightOptions highlight;
};

struct BallPlacement {
  std::string session;            // the session folder
  std::string image;              // the all-on HDR image the ball was found on
  BallFit ball;                   // radius_px: the one used (the known radius when given)
  double fitted_radius_px = 0;    // the outline's
  double highlight_radius_px = 0; // fitted to the highlights (0: too few LEDs beyond 30 degrees)
  std::string radius_source;      // "highlights", "outline" or "given"
  std::vector<std::pair<size_t, Eigen::Vector2d>> highlight_px;  // rig light index, sub-pixel position
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();  // the ball's centre, camera frame
  int highlights = 0;
};

struct LedEstimate {
  int id = 0;
  size_t index = 0;                                     // in the rig's light list
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();  // camera frame
  Eigen::Vector3d nominal_mm = Eigen::Vector3d::Zero();
  int placements = 0;
  double residual_deg = 0, residual_mm = 0;  // RMS of the rays against the position (0 with one ray)
  double radius_residual_mm = 0;             // |position| minus the dome's radius
  double nominal_offset_deg = 0, nominal_offset_mm = 0;  // measured against nominal
  bool has_truth = false;
  double error_deg = 0, error_mm = 0, nominal_error_deg = 0, nominal_error_mm = 0;  // against the simulator's truth
  std::vector<Eigen::Vector3d> ray_origins, ray_directions;
};

struct LightCalibration {
  Rig nominal;
  double dome_radius_mm = 0;
  std::vector<BallPlacement> placements;
  std::vector<LedEstimate> leds;  // in rig order, the LEDs with at least one highlight
  bool has_truth = false;
  std::string truth_file;
  double mean_error_deg = 0, mean_error_mm = 0, max_error_deg = 0, max_error_mm = 0;
  double nominal_mean_error_deg = 0, nominal_mean_error_mm = 0;
  double mean_residual_deg = 0, mean_residual_mm = 0;
  std::vector<std::string> warnings;
};

// Measures one placement: the ball and every point-light condition's highlight. Appends the rays
// (by rig light index) to `rays`.
BallPlacement measurePlacement(const Session& s, const LightCalibrationOptions& opt,
                               std::vector<std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>>& rays,
                               const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

// The whole calibration over one or more placements of the same rig (InputError when the sessions'
// rigs differ). With the sessions' ground_truth/rig_truth.json, the errors against the truth.
LightCalibration calibrateLights(const std::vector<const Session*>& sessions, const LightCalibrationOptions& opt = {},
                                 const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

// The calibration file's "lights" section (CalibrationFile; docs/session-format.md).
Json lightsSection(const LightCalibration& c);
// The report `calibrate lights --json` prints: placements, per-LED results, the truth figures.
Json lightsReport(const LightCalibration& c);
// The measured against the nominal positions on an azimuthal-equidistant map of the dome (the
// paper's Fig. 3c), offsets drawn as arrows magnified `magnify` times. SVG.
void writeLightsPlotSvg(const LightCalibration& c, const std::filesystem::path& file, double magnify = 10);

// calibratePart's "lights": opens nothing itself; options {"plot": path, "dome_radius_mm": r}.
Json runLightCalibration(const std::vector<const Session*>& sessions, const std::filesystem::path& calibration_dir,
                         const Json& options, const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

}  // namespace md::calibration
