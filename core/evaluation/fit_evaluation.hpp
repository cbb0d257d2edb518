#pragma once
// The Table 2 protocol: the fitted model rendered for every point light of the session and
// compared with the captured HDR image, separately on the lights the fit used (training) and on
// the lights it left out (held-out, results/svbrdf/heldout.json, a random 10 %).
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "core/evaluation/image_metrics.hpp"
#include "core/relight/render.hpp"
#include "core/svbrdf/fit.hpp"
#include "core/util/progress.hpp"

namespace md {
class Session;
}

namespace md::eval {

// The held-out condition ids recorded by the fit: results/svbrdf/heldout.json (an array of ids, or
// an object with "conditions" / "heldout_conditions"), else fit.json's "heldout_conditions".
// Throws InputError when neither exists or the content is malformed.
std::set<std::string> heldoutConditions(const Session& s);

struct FitEvaluationOptions {
  int max_train_lights = 0;  // > 0: evaluate an evenly strided subset of the training lights (speed)
  cv::Mat mask;              // optional CV_8UC1 (non-zero = evaluated)
  SsimOptions ssim;
  // The fit's stray-light term (svbrdf::FitOptions::stray_light): when both are set the rendering
  // of rig LED j gains sum_k w_k ambient_rgb[k] / pi * stray_rgb[j] (uniform, unshadowed), as the
  // fit predicted it. One RGB irradiance per rig LED (svbrdf::strayIrradiance), one albedo per basis.
  std::vector<Eigen::Vector3d> stray_rgb;
  std::vector<Eigen::Vector3d> ambient_rgb;
  // Optional relief (CV_32FC1, µm, the maps' size): the rendering then has its cast shadows
  // (relight::RenderOptions::cast_shadows), as the captured images do. fittedRelief gives it.
  cv::Mat relief_um;
  // Optional, per source light (DN/s, 0 = none, e.g. svbrdf::sessionSaturationLevels): the
  // evaluation then also reports the metrics without the clipped highlights (observations at or
  // above the level, which no unclipped rendering can match): FitEvaluation::*_unclipped.
  std::vector<double> saturation_per_light;
  bool unclipped_sets = true;  // false: the levels serve only the label split (no *_unclipped sets)
  // Optional labels (CV_8UC1, the maps' size, e.g. the simulator's material ids): the evaluation
  // then also splits its errors by label and by the light's zenith angle (FitEvaluation::*_groups),
  // leaving out the clipped observations when saturation_per_light is given.
  cv::Mat labels;
};

// The errors of one label's pixels within one band of the light's zenith angle (seen from the
// field centre): RMSE over pixel-channels and the signed bias, (sum predicted - sum observed) /
// sum observed, which says whether the model over- or under-predicts there.
struct BandMetrics {
  double from_deg = 0, to_deg = 0;
  long long values = 0;
  double rmse = 0, bias_rel = 0, mean_observed = 0;
};

// The same over all lights of a set, with PSNR against the label's own peak observation, and the
// per-band split (zenith 0-30, 30-60, 60-90 degrees).
struct GroupMetrics {
  int id = 0;
  long long pixels = 0;
  double pixel_fraction = 0;
  long long values = 0;
  double rmse = 0, psnr = 0, peak = 0, bias_rel = 0, mean_observed = 0;
  std::vector<BandMetrics> bands;
};

// `base` (CV_8UC1 or empty = all) less the pixels of `observed` (CV_32FC1/3) whose largest channel
// is at or above `level` (no change when level <= 0). CV_8UC1 0/255.
cv::Mat unclippedMask(const cv::Mat& observed, double level, const cv::Mat& base = cv::Mat());

// The relief of a fit for the cast shadows of its rendering: the fitted normals integrated by the
// DCT Poisson solver (core/height) at the rig's pixel pitch.
cv::Mat fittedRelief(const svbrdf::Svbrdf& fit, const Rig& rig);

// The stray term of a fit of session `s` (from results/svbrdf/fit.json "options.stray_light" and
// the bases' ambient_rgb), or nothing when the fit had none. Fills o.stray_rgb and o.ambient_rgb.
void strayFromFit(const Session& s, const svbrdf::Svbrdf& fit, FitEvaluationOptions& o);
// predicted (CV_32FC3) += sum_k w_k ambient[k] / pi * stray, per channel (weights CV_32FC(K)).
void addStrayTerm(const cv::Mat& weights, const std::vector<Eigen::Vector3d>& ambient, const Eigen::Vector3d& stray,
                  cv::Mat& predicted);

struct FitEvaluation {
  SetMetrics train, heldout;
  SetMetrics train_unclipped, heldout_unclipped;  // with saturation_per_light only (else images = 0)
  std::vector<GroupMetrics> train_groups, heldout_groups;  // with labels only: one per label present
};

// Renders with `brdf` (K bases sharing `weights` and `normals`) for each light of `src`, compares
// with the source's images. `rig` gives the light positions (Rig::lights[src.led(l)]) and the grid.
FitEvaluation evaluateRendering(const svbrdf::ObservationSource& src, const Rig& rig, const cv::Mat& weights,
                                const cv::Mat& normals, int K, const relight::BasisBrdfFn& brdf,
                                const std::set<std::string>& heldout, const FitEvaluationOptions& opt = {},
                                const ProgressFn& progress = {});

// The optional results/mask.png of a session as CV_8UC1 (empty when absent).
cv::Mat sessionMask(const Session& s);

Json toJson(const SetMetrics& m);
Json toJson(const GroupMetrics& g);

}  // namespace md::eval
