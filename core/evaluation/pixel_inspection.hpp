#pragma once
// One pixel of a fitted session, light by light: what the camera recorded, what the fitted model
// predicts, the angles of each light against the fitted normal, and whether the light was held
// out of the fit, saturated or cast-shadowed by the fitted relief. The studio's Fit Inspector
// and `microdome inspect` both show it (docs/evaluation.md, "Inspecting one pixel").
//
// The prediction is the one the Table 2 protocol renders (relight::renderWeighted with
// svbrdf::evalBasis, plus the fit's stray-light term when it had one), so an inspected pixel and
// `microdome evaluate` never disagree. Cast shadows are flagged, not rendered: an observation the
// fitted relief shadows is marked and left out of the pixel's error figures, as saturated ones are.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/rig/led_visibility.hpp"
#include "core/svbrdf/fit.hpp"
#include "core/svbrdf/model.hpp"
#include "core/util/json_util.hpp"

namespace md {
class Session;
}

namespace md::eval {

struct LightObservation {
  int light = 0;  // index into the session's point-light conditions (svbrdf::ObservationSource)
  int led = 0;    // index into Rig::lights
  std::string condition;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // unit, from the pixel toward the light
  double theta_i_deg = 0, theta_h_deg = 0, theta_d_deg = 0;  // against the fitted normal and the view
  Eigen::Vector3d observed = Eigen::Vector3d::Zero();   // DN/s (registered HDR image)
  Eigen::Vector3d predicted = Eigen::Vector3d::Zero();  // DN/s (fitted model, stray term included)
  bool heldout = false;      // one of the fit's held-out lights (results/svbrdf/heldout.json)
  bool saturated = false;    // some channel at or above the light's saturation level
  bool cast_shadow = false;  // the fitted relief hides the LED from the pixel
  bool valid = true;         // finite observation
};

struct ErrorFigures {
  long long values = 0;  // pixel-channels counted (finite, unsaturated, unshadowed)
  double rmse = 0;       // DN/s
  double rel = 0;        // rmse / mean observed value (0 when nothing counted)
};

// The simulator's ground truth at the pixel (sessions from `microdome simulate`).
struct PixelTruth {
  int material_id = -1;
  std::string material;  // its name (a MERL material)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double normal_error_deg = 0;  // between the fitted and the true normal
};

struct PixelInspection {
  int x = 0, y = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  std::vector<double> weights;  // one per basis
  std::vector<LightObservation> lights;
  ErrorFigures train, heldout;
  int saturated = 0, cast_shadows = 0;  // observations left out of the figures
  std::optional<PixelTruth> truth;       // when the session has the simulator's ground truth
};

struct InspectorOptions {
  bool cast_shadows = true;  // flag observations the fitted relief shadows (one sweep per LED on load)
};

// Loads a session's fit once (bases, maps, the source of registered HDR images, the held-out set,
// saturation levels, the stray term, the cast-shadow bits and, for a simulated session, the ground
// truth's material and normal maps) and inspects pixels of it. Throws
// InputError naming the file when the session has no fit or its results are unreadable.
// The inspector keeps its own copy of the session (the image source reads through it), so it may
// outlive the caller's Session. inspect() is const and may run on a worker thread (one call at a
// time: the source's reads are not meant to be concurrent).
class PixelInspector {
public:
  explicit PixelInspector(const Session& s, const InspectorOptions& opt = {});
  ~PixelInspector();

  // Throws InputError (where = the session, field = "pixel") for a pixel outside the maps.
  PixelInspection inspect(int x, int y) const;

  const svbrdf::Svbrdf& fit() const { return fit_; }
  const Rig& rig() const { return rig_; }
  cv::Size size() const { return fit_.normals.size(); }
  int lightCount() const;
  const std::set<std::string>& heldoutConditions() const { return heldout_; }
  // results/svbrdf/fit.json as the fit wrote it (iterations, k_selection, ...); null without one.
  const Json& fitReport() const { return report_; }

private:
  std::unique_ptr<Session> session_;
  std::string where_;
  Rig rig_;
  svbrdf::Svbrdf fit_;
  std::unique_ptr<svbrdf::ObservationSource> src_;
  std::set<std::string> heldout_;
  std::vector<double> saturation_;
  std::vector<Eigen::Vector3d> stray_rgb_, ambient_rgb_;
  LedVisibility visibility_;
  cv::Mat truth_ids_, truth_normals_;  // empty without ground truth
  std::vector<std::string> truth_names_;
  bool haveVisibility_ = false;
  Json report_;
};

Json toJson(const ErrorFigures& e);
Json toJson(const PixelInspection& p);

}  // namespace md::eval
