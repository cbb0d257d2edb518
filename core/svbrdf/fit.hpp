#pragma once
// The SVBRDF fit (paper Section 4.2.2): alternating optimisation of per-pixel weights, per-pixel
// normals and K shared basis BRDFs, streamed over image tiles so that memory stays bounded.
// See docs/svbrdf-fit.md for the algorithm, its choices and its limits.
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/rig/rig.hpp"
#include "core/svbrdf/model.hpp"
#include "core/util/progress.hpp"

namespace md {
class Session;
}

namespace md::svbrdf {

// Where the fit's observations come from: one linear RGB image (CV_32FC3, DN/s) per point light.
class ObservationSource {
public:
  virtual ~ObservationSource() = default;
  virtual cv::Size size() const = 0;
  virtual int lightCount() const = 0;
  virtual std::string condition(int l) const = 0;  // condition id (e.g. "L017")
  virtual int led(int l) const = 0;                // index into Rig::lights
  // The `roi` of light l's image, CV_32FC3. Must be thread-safe (called from worker threads).
  virtual cv::Mat read(int l, const cv::Rect& roi) const = 0;
  // Optional: every light of `roi` at once, written to obs[(p * 3 + c) * lightCount() + l] with
  // p = r * roi.width + column (the fit's own layout), equal to what read() gives. A source that
  // renders (makeSyntheticSource) does this far faster per pixel than per light. Returns false when
  // not provided (the fit then calls read() per light). Thread-safe for disjoint rois.
  virtual bool readAllLights(const cv::Rect& roi, float* obs) const {
    (void)roi;
    (void)obs;
    return false;
  }
  virtual bool providesAllLights() const { return false; }
};

// Point-light conditions of a session that have an HDR image, read through md::reg::ImageSource
// (registration applied) when that module is built, else Session::readHdr.
// Throws InputError when the session has no point-light HDR images.
std::unique_ptr<ObservationSource> openSessionSource(const Session& s);

// Renders the model itself (noiseless unless noise_rel > 0): for tests and benchmarks.
// `weights` CV_32FC(K), `normals` CV_32FC3 of the rig camera's size. Uses the reference evalBasis
// (exact) unless `fast` (the fit's own tabulated kernel, for big benchmarks).
// `stray` (optional, one RGB irradiance per rig light, e.g. from strayIrradiance) adds the bases'
// response to stray light, sum_k w_k ambient_rgb_k / pi * stray_l, unshadowed.
std::unique_ptr<ObservationSource> makeSyntheticSource(const Rig& rig, std::vector<Basis> bases, cv::Mat weights,
                                                       cv::Mat normals, double noise_rel = 0.0,
                                                       std::uint64_t seed = 1, bool fast = false,
                                                       std::vector<Eigen::Vector3d> stray = {});

// The stray-light irradiance the fit assumes for rig light `led` (FitOptions::stray_*), uniform
// over the field and evaluated at its centre: fraction(theta) max(0, cos theta) falloff intensity,
// theta the LED's polar angle, the fraction linear in theta from `zenith` to `grazing`.
Eigen::Vector3d strayIrradiance(const Rig& rig, int led, cv::Size field, double zenith, double grazing);

struct FitOptions {
  int K = 0;                       // number of bases; 0 = choose by cross-validation (--k auto)
  int k_max = 6;                   // largest K tried by the automatic choice
  double k_auto_tolerance = 0.03;  // smallest K whose CV error is within this fraction of the best
  bool k_auto_mae = true;          // the K choice compares CV mean absolute errors (robust to a few
                                   // mirror highlights, which dominate squared errors), else RMSE
  // The automatic K's sweep fits the paper's model: without the stray model, cast shadows, the
  // horizon limit, the prior spread and the Fresnel slope, which are switched back on for the full
  // fit. With them, CV rewards extra bases for what one basis per material still cannot fit (the
  // coin: K 4 for 3 materials); without them its curve settles at the materials' count
  // (docs/history/benchmarks-svbrdf-rounds.md). Changes nothing when those options are off.
  bool k_sweep_paper_model = true;
  // Small materials: a material of under 1 % of the field (a banknote's security fibres) moves the
  // global CV error by less than k_auto_tolerance, so the CV curve alone cannot find it. After the
  // automatic K is chosen, the sample pixels whose relative CV error exceeds k_small_factor times
  // their cluster's median form one candidate cluster; when there are at least k_small_share of
  // the sample and a basis of their own lowers their mean error by k_small_gain without raising the
  // global CV error, K grows by one (repeated up to k_max). 0 = off (the paper's global curve only).
  double k_small_share = 0.002;
  double k_small_factor = 3.0;
  double k_small_gain = 0.5;
  int max_iterations = 6;          // alternating iterations (stops earlier when the CV error rises)
  int tile_px = 128;
  int threads = 0;                 // 0 = all cores
  double heldout_fraction = 0.1;   // lights left out of the whole fit (Table 2 protocol)
  std::uint64_t seed = 1;
  int cv_folds = 10;
  int basis_sample_pixels = 30000;  // pixels whose observations enter each basis update
  int cv_sample_pixels = 8000;      // pixels on which the 10-fold CV error is computed
  bool refine_normals = true;
  int normal_iterations = 3;        // Levenberg-Marquardt steps per pixel and iteration
  // Prior on the normal toward the initial normal (SH / given; not the fit's own photometric
  // stereo): the refined normal moves from it toward the best-fitting normal by the fraction
  // gain / (gain + f_b (D / normal_prior_deg)^2) (gain: the misfit the move removes, f_b: the
  // model mismatch left at the best normal, D: their angle; 0 = no prior). docs/svbrdf-fit.md.
  double normal_prior_deg = 1.0;
  // With two measured maps (the SH and the PS normals): a pixel's prior width is the larger of
  // normal_prior_deg and this factor times the angle between the two maps there (where two
  // independent estimates disagree, the start is that uncertain); 0 = normal_prior_deg everywhere.
  double normal_prior_spread = 3.0;
  // With the photometric-stereo normals as the only start (FitInput::initial_residual): a pixel's
  // prior width is the larger of normal_prior_deg and this many degrees times the PS fit's relative
  // residual there (a pixel PS cannot explain as Lambertian, e.g. a glossy one whose PS normal is
  // its specular lobe's centre, is that much less certain); 0 = normal_prior_deg everywhere.
  double normal_prior_residual_deg = 90.0;
  // fitSession: when the session has both results/normals_sh.exr and normals_ps.exr (`microdome
  // normals` writes both), start from their per-pixel mean (FitInput::alternative_normals).
  bool fuse_ps_normals = true;
  // With two measured maps: per pixel and iteration the first map (the SH normals) replaces their
  // mean as the prior's centre where the model explains the data with it at least this fraction
  // better (the SH normals follow the highlights, which a mean may not; 1 = always the mean).
  double sh_choice_margin = 0.2;
  // With FitInput::alternative_residual: the second map's share of the weighted mean is
  // ps_share_max up to the residual ps_residual_full and falls linearly to 0 at ps_residual_none
  // (measured per material on the simulator: 0.02-0.06 on the fabrics, paints, plastics and brass
  // where PS beats SH; 0.10 on nickel, 0.27-0.30 on the black oxide and black plastic where it does
  // not). Without a residual map the share is 1/2. ps_share_max 0.9: PS's error on those
  // materials is a quarter to two thirds of SH's, docs/svbrdf-fit.md.
  double ps_residual_full = 0.06;
  double ps_residual_none = 0.09;
  double ps_share_max = 0.9;
  // Expected relative noise of one observation (the HDR images' sensor noise): misfit up to this
  // level is noise, not model mismatch, for the normal prior.
  double observation_noise_rel = 0.01;
  double shadow_ratio = 0.2;        // an observation below this fraction of its prediction is a shadow
  // Cast shadows by geometry: the fit integrates its current normals to a relief (core/height,
  // DCT) and leaves out the observations of every LED the relief hides from a pixel (the horizon
  // sweep of core/rig/led_visibility.hpp, with cast_shadow_tol_um of tolerance); refreshed after
  // every kept iteration. On by default (docs/benchmarks.md, "svbrdf").
  bool cast_shadows = true;
  double cast_shadow_tol_um = 0.05;
  // With cast_shadows: the ratio test (shadow_ratio) only for the LEDs that stand less than this
  // many degrees above the relief's horizon at the pixel (where the integrated relief, smoother than
  // the truth, may miss a shadow); 0 = the ratio test for all LEDs.
  double shadow_ratio_horizon_deg = 10.0;
  double noise_floor = 0.0;         // DN/s: observations below are not used as shadow evidence
  double saturation_dn_per_s = 0.0; // > 0: observations at or above are saturated (else FitInput's levels)
  // Saturated observations are censored (a lower bound: they count only while the prediction is
  // below the saturation level) rather than dropped; never in the train/CV/held-out errors.
  bool censor_saturated = true;
  double min_light_spread_deg = 20; // lights' directions must spread at least this much (else error)
  // Stray light of the dome (paper Section 3.2, Fig. 7b: about 10 % of the direct light for an LED
  // at the zenith down to about 3 % at grazing angles): diffuse, unshadowed light proportional to
  // the lit LED's power, modelled per light as fraction(theta) cos(theta) falloff intensity (linear
  // in the LED's polar angle theta between the two fractions) and per basis by ambient_rgb.
  bool stray_light = false;  // on, whatever the data (fit --stray-light on)
  // Where stray_light is false: decide it from the data (fit --stray-light auto, the default).
  // Once K is known, the sweep's sub-sample is fitted with and without the stray model from the
  // same labels, and the model is used when it lowers the CV error by more than stray_auto_margin.
  // stray_light = true forces the model on; both false: off.
  bool stray_light_auto = true;
  double stray_auto_margin = 0.01;
  // One NDF per colour channel in every basis (Basis::ndf_per_channel; an extension of the paper's
  // model, which has one monochrome NDF and a constant RGB Fresnel colour): measured materials have
  // lobes of different widths per channel. Costs about twice the shading time (docs/svbrdf-fit.md).
  bool ndf_per_channel = false;
  // Fresnel varying with theta_d (an extension of the paper's constant colour, which its Section 7
  // names as future work): each basis also fits Basis::fresnel_slope, F_c = fresnel_rgb[c] (1 +
  // slope (1 - cos theta_d)), by a Gauss-Newton step in every basis update. Paper-model bases only.
  bool fresnel_theta_d = false;
  double stray_zenith = 0.10;
  double stray_grazing = 0.03;
  // Continue a fit interrupted after a completed iteration. fitSession continues only with the
  // options the fit was started with (recordedFitOptions; threads, tile_px and max_iterations may
  // differ) and refuses others with an InputError that names the first option that differs.
  bool resume = false;
  bool write_results = true;        // (session fits) write results/ at iteration ends
  void validate() const;            // throws InputError
};

// FitOptions as fit.json's `options` records them (docs/session-format.md), and back. Every option
// that shapes the result is recorded; threads and write_results are not. fitOptionsFromJson takes
// a missing member as its default (a record of an older version) and throws InputError, naming
// `where` and the member, for one of the wrong type or value.
Json fitOptionsToJson(const FitOptions& o);
FitOptions fitOptionsFromJson(const Json& j, const std::string& where);

// The paper's model and protocol alone (`fit --paper`): no stray-light model, no cast shadows by
// geometry (the ratio test for every LED), one prior width everywhere, one NDF and a constant Fresnel
// colour per basis. The defaults add the first three (they bring the simulated presets' normals
// under 1 degree: docs/benchmarks.md, "svbrdf"); this is the
// comparison with the paper, and what the automatic K sweeps (k_sweep_paper_model).
inline void applyPaperSettings(FitOptions& o) {
  o.stray_light = false;
  o.stray_light_auto = false;
  o.cast_shadows = false;
  o.shadow_ratio_horizon_deg = 0;
  o.normal_prior_spread = 0;
  o.normal_prior_residual_deg = 0;
  o.ndf_per_channel = false;
  o.fresnel_theta_d = false;
}

struct IterationReport {
  int iteration = 0;
  double train_rmse = 0;    // over training lights (all pixels)
  double cv_rmse = 0;       // 10-fold over the training lights (sample pixels)
  double cv_mae = 0;        // the same folds, mean absolute error
  double heldout_rmse = 0;  // over the held-out lights (all pixels)
  double seconds = 0;
  double mean_normal_change_deg = 0;
  long long centre_sh_pixels = 0;  // two measured maps: pixels whose prior centre was the SH map
  bool kept = true;         // false: the CV error rose; this iteration's state was discarded
  // One entry of fit.json's `iterations`, and back (fromJson throws Json::exception where a
  // member is missing or of the wrong type; `iteration` and `cv_rmse` are required).
  Json toJson() const;
  static IterationReport fromJson(const Json& j);
};

struct FitReport {
  int K = 0;
  int K_requested = 0;
  std::vector<std::pair<int, double>> k_cv;  // automatic K: (K, CV error: MAE or RMSE, k_auto_mae)
  std::vector<bool> k_split;                 // automatic K: that K's fit started from the previous K's split
  // The small-material check (FitOptions::k_small_share), one entry per candidate tried.
  struct SmallMaterial {
    int K = 0;                  // the K with the candidate's basis
    double share = 0;           // the candidate pixels' share of the check's sample
    double error_before = 0;    // their mean relative CV error without / with their own basis
    double error_after = 0;
    double cv_before = 0, cv_after = 0;  // the global CV error (the check's sample)
    bool accepted = false;
  };
  std::vector<SmallMaterial> k_small;
  // FitOptions::stray_light_auto: the sub-sample's CV error without and with the stray model, and
  // whether the fit used it.
  struct StrayChoice {
    bool decided = false;
    bool resumed = false;  // taken over from the resumed state (no CV errors then)
    double cv_without = 0, cv_with = 0;
    bool used = false;
  };
  StrayChoice stray_choice;
  std::vector<IterationReport> iterations;
  std::vector<std::string> heldout_conditions;
  std::vector<std::string> warnings;
  std::string normals_init;          // "results/normals_sh.exr", "photometric stereo", "given", ...
  long long normals_fused = 0;       // pixels whose start is the mean of two measured maps
  long long excluded_nonfinite = 0;  // observations
  long long excluded_shadow = 0;       // by the shadow_ratio test (channel observations)
  long long excluded_cast_shadow = 0;  // by the relief's cast shadows (channel observations)
  long long excluded_saturated = 0;
  double seconds_total = 0;
  double pixel_lights_per_second = 0;  // pixel-light observations processed per second (all passes)
  std::string stopped_because;
  Json toJson() const;
};

// Sums across the processes of a distributed fit (the MPI ranks of `mosaic fit`, app/cli/mpi/): sum()
// replaces each of the n values by its sum over every process, the same result on every process.
// The fit only sums arrays that one process fills and the others leave at zero, so the sums are
// exact and do not depend on the order of the reduction (docs/mosaic-fit.md).
class Reducer {
public:
  virtual ~Reducer() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  virtual void sum(double* values, size_t n) const = 0;
};

// One process: the identity.
class LocalReducer : public Reducer {
public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void sum(double*, size_t) const override {}
};

// Everything the fit needs besides the options.
struct FitInput {
  const ObservationSource* source = nullptr;
  const Rig* rig = nullptr;
  cv::Mat initial_normals;  // optional CV_32FC3 (else photometric stereo from the data)
  std::string initial_normals_name = "given";
  // optional CV_32FC3 (with initial_normals): a second measured normal map, e.g. the Lambertian
  // photometric-stereo normals beside the SH normals. The fit starts from, and its prior holds
  // toward, their per-pixel normalised mean, or the first map where it explains the data clearly
  // better (FitOptions::sh_choice_margin; docs/svbrdf-fit.md, "Two measured normal maps").
  cv::Mat alternative_normals;
  std::string alternative_normals_name = "given";
  // optional CV_32F beside alternative_normals: the photometric-stereo fit's relative residual
  // (PsResult::residual). Where it is high the pixel is not Lambertian on the lights PS used
  // (glossy or dark materials) and the mean leans to the first map (FitOptions::ps_residual_*).
  cv::Mat alternative_residual;
  // optional CV_32F with initial_normals from photometric stereo alone (no alternative_normals): that
  // fit's relative residual (PsResult::residual), which widens the prior (normal_prior_residual_deg).
  cv::Mat initial_residual;
  std::optional<Svbrdf> resume_state;          // start from here (its bases, weights, normals)
  // Resume (with resume_state, the interrupted run's last kept state): that run's kept iterations.
  // The fit then goes on as if it had never stopped: the next iteration is numbered after the last,
  // starts with the basis update the uninterrupted fit would have made, stops when the CV error
  // rises above the last kept one, and max_iterations counts every iteration. Empty: resume_state
  // is a plain start (its bases are used as they are in the first pass).
  std::vector<IterationReport> resumed_iterations;
  std::vector<std::string> heldout_conditions;  // optional: fixed held-out set (resume)
  // optional, per source light (DN/s, 0 = none): observations at or above are saturated and
  // excluded (FitOptions::saturation_dn_per_s, when set, overrides). fitSession derives it from
  // each HDR image's shortest exposure and the camera (sessionSaturationLevels).
  // With parts (part_rows > 0), optionally one level per light for each part in turn (parts x lights).
  std::vector<double> saturation_per_light;
  // Several fields fitted as one, with one set of bases (the tiles of a mosaic,
  // core/mosaic/mosaic_fit.hpp): `source` stacks them (makeStackedSource), each part_rows rows high,
  // and the maps above are stacked alike. A pixel's geometry is that of its row within its part, the
  // cast shadows' relief is integrated per part, and the sample, the basis update, the CV error and
  // the K choice run over every part's pixels. 0: one field. Does not resume.
  int part_rows = 0;
  // Distributed over processes (docs/mosaic-fit.md): `reducer` sums across them, and each process
  // reads and updates only the parts it owns (parts_owned[part] != 0; the maps of the others are
  // left as they start). Every process must be given the same input otherwise (the stacked start
  // normals included). The result's bases are the same on every process, its maps hold the owned
  // parts. Null: one process, every part.
  const Reducer* reducer = nullptr;
  std::vector<char> parts_owned;
};

// Fields of one size and the same lights (the same conditions, in the same order) stacked one
// below the other: the source of a fit over several parts (FitInput::part_rows = their height).
// The parts must outlive it. Throws InputError naming the first part that differs.
std::unique_ptr<ObservationSource> makeStackedSource(std::vector<const ObservationSource*> parts);

// Per light of `src` (a session source): the HDR value above which an observation is saturated:
// 0.97 x (0.98 x full scale - black level) / shortest exposure. The HDR merge (core/hdr) drops
// exposures at or above 98 % of full scale and falls back to the shortest exposure's clipped value
// when none is left, so values in the top of the shortest exposure's range are clipped highlights.
std::vector<double> sessionSaturationLevels(const Session& s, const ObservationSource& src);

struct FitResult {
  Svbrdf svbrdf;
  FitReport report;
};

// Called at each iteration end with the state kept so far (for atomic result writes).
using IterationCallback = std::function<void(const Svbrdf&, const FitReport&)>;

// The fit on any source. Throws InputError (bad input), md::Cancelled (cancel token).
FitResult fitSvbrdf(const FitInput& in, const FitOptions& opt, const ProgressFn& progress = {},
                    const CancelToken* cancel = nullptr, const IterationCallback& onIteration = {});

// The measured starting normals of a session, as fitSession takes them: results/normals_sh.exr,
// else normals_ps.exr, else normals.exr; with the SH normals (and FitOptions::fuse_ps_normals)
// normals_ps.exr and residual_ps.exr as the second map. Fills in.initial_normals and, when present,
// in.alternative_normals / alternative_residual (with their names).
void loadSessionStartNormals(const Session& s, const FitOptions& opt, FitInput& in);

// The options of the fit recorded in s's results/svbrdf/fit.json (a resume continues with them).
// Throws InputError naming the file when there is no record or it is unreadable.
FitOptions recordedFitOptions(const Session& s);
// The fit of a session: reads point-light HDR images tile by tile, initial normals from
// results/normals_sh.exr (else normals_ps.exr, normals.exr, else photometric stereo); writes
// results/svbrdf/{bases.json, weights_<k>.exr, normals.exr, fit.json, heldout.json} and
// results/normals.exr at each kept iteration's end (atomic), and a "fit" history entry at the end.
FitResult fitSession(Session& s, const FitOptions& opt, const ProgressFn& progress = {},
                     const CancelToken* cancel = nullptr);
// A fit's state in s's results: results/svbrdf/{bases.json, weights_<k>.exr, normals.exr,
// heldout.json, fit.json} and results/normals.exr, fit.json last (its `status`, the options, the
// lights used; `amend` adds to the record before those). What fitSession writes at iteration ends.
void writeFitState(Session& s, const Svbrdf& v, const FitReport& rep, const FitOptions& opt, int lights,
                   const std::string& status, const std::function<void(Json&)>& amend = {});

// Angle between two unit-normal maps (degrees): mean, median, 95th percentile over `mask` (or all).
struct NormalError { double mean_deg = 0, median_deg = 0, p95_deg = 0; };
NormalError normalError(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask = cv::Mat());

// The normal prior's width per pixel (FitOptions::normal_prior_spread): the larger of base_deg and
// spread times the angle in degrees between maps a and b (CV_32FC3 of one size); CV_32F.
cv::Mat priorWidthMap(const cv::Mat& a, const cv::Mat& b, double base_deg, double spread);

// Two measured normal maps (CV_32FC3, same size; SH and photometric stereo, say): `n` becomes their
// per-pixel normalised mean where both are usable (their errors differ in kind: docs/svbrdf-fit.md),
// else the usable one. Returns the number of pixels where both entered the mean.
// With `residual` (CV_32F, optional) the second map's share is `share_max` up to residual `full`,
// falling linearly to 0 at `none` (a weighted mean); without it, 1/2.
long long fuseNormals(cv::Mat& n, const cv::Mat& other, const cv::Mat& residual = cv::Mat(), double full = 0.06,
                      double none = 0.09, double share_max = 0.5);

}  // namespace md::svbrdf
