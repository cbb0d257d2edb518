#pragma once
// The paper's synthetic experiments, end to end on simulated sessions (docs/evaluation.md):
//  - MERL (Fig. 10): for each MERL material, simulate the roughness standard `roughness-s3` with
//    that single material, fit one basis (K = 1), compare the recovered BRDF with the true SGD
//    material along the 135 degree slice (green channel, relative RMS; brdf_compare.hpp).
//  - Roughness (Fig. 9): simulate roughness-s1..s4, fit, and compare the normal deviation of the
//    fitted normals with that of the true normals; R^2 of the linear fit across the four.
#include <filesystem>
#include <string>
#include <vector>

#include "core/evaluation/brdf_compare.hpp"
#include "core/sim/simulate.hpp"
#include "core/svbrdf/fit.hpp"
#include "core/util/progress.hpp"

namespace md::eval {

struct ExperimentOptions {
  int size = 64;                   // simulated field (pixels, square)
  unsigned long long seed = 1;
  int point_lights = -1;           // -1: all 374 LEDs
  std::filesystem::path work_dir;  // sessions are created here (one sub-folder each); required
  bool keep_sessions = true;       // false: each session folder is removed after its row is measured
  // Initial normals of the fit, as in the paper's pipeline: "sh" (default; the SH-pattern normals of
  // core/normals, which needs the SH pattern conditions simulated) or "ps" (no SH patterns
  // simulated; the fit starts from its own photometric stereo: faster, poorer on metals).
  std::string initial_normals = "sh";
  sim::SimOptions sim;
  svbrdf::FitOptions fit;          // K = 1 for MERL by default
  ExperimentOptions();
  void validate() const;
};

// The "ideal" diagnostic (`experiment merl --ideal`): what the fit's model can recover
// from the dome's view of a sample when nothing else is wrong. The simulation has no sensor noise,
// no stray light, no cast shadows, no LED brightness or colour spread and no drift; the fit keeps
// the true normals and fits the paper's model alone (applyPaperSettings). On the MERL experiment
// its slice error is the part due to the model and the geometry of the observations (a zenith
// camera sees theta_h close to theta_d on a near-flat sample), not to the data or the fit.
void applyIdealSettings(ExperimentOptions& o);

struct MerlRow {
  std::string material;
  double slice_error = 0;   // relative RMS along the 135 degree slice (green)
  double slice_log_rms = 0;
  double slice_error_central = 0;      // views within 10 degrees of the normal (SliceError)
  double slice_error_mirror_side = 0;  // views beyond 20 degrees on the mirror side
  double brdf_error = 0;    // relative RMS over comparisonDirections(), all channels
  double heldout_rmse = 0;  // of the fit (its own report)
  double seconds = 0;       // simulate + fit + compare
  std::vector<double> slice_truth, slice_fit;  // green, t = -80..80 degrees
};

struct MerlSummary {
  std::vector<MerlRow> rows;
  double median_slice_error = 0, mean_slice_error = 0, max_slice_error = 0;
  double median_slice_error_central = 0, median_slice_error_mirror_side = 0;
  double median_brdf_error = 0;
  Json toJson(bool with_slices = false) const;
};

// `materials`: MERL names (empty = all 100, in table order). Rows are computed in order; a
// material whose simulation or fit fails is an error (the exception names the material).
MerlSummary runMerlExperiment(const std::vector<std::string>& materials, const ExperimentOptions& opt,
                              const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

struct RoughnessRow {
  std::string preset;
  double target_ra_um = 0;
  double ra_um = 0;            // of the simulated height field
  double ours_deg = 0;         // normal deviation of the fitted normals
  double truth_deg = 0;        // of the ground-truth normals
  double mean_angular_error_deg = 0;  // per-pixel error of the fitted normals
  double seconds = 0;
};

struct RoughnessSummary {
  std::vector<RoughnessRow> rows;
  LinearFit fit;  // ours (y) against truth (x)
  Json toJson() const;
};

RoughnessSummary runRoughnessExperiment(const ExperimentOptions& opt, const ProgressFn& progress = {},
                                        const CancelToken* cancel = nullptr);

// The normal-deviation evaluation of one fitted session of a roughness preset.
RoughnessRow roughnessRow(const Session& s);

}  // namespace md::eval
