#pragma once
// HDR assembly: merges the exposure bracket of one light condition (raw frames of a linear 12/16-bit
// sensor) into one linear image in sensor DN per second of exposure, after dark subtraction.
//
// Per pixel and channel, each exposure i with dark-subtracted signal s_i (DN) and time t_i (s)
// estimates the radiance x_i = s_i / t_i. The estimates are combined with inverse-variance weights
// from the sensor model (shot noise + read noise):
//     var(x_i) = (s_i / gain + read²) / t_i²   ->   w_i = t_i² / (s_i / gain + read²)
// (gain in e⁻/DN: shot-noise variance in DN² is s/gain). Raw values ≥ saturation_fraction · full scale
// (saturated) and dark-subtracted values < min_signal_dn (too dark) are excluded. A pixel with no
// valid exposure falls back to the shortest exposure's (clipped) value and is flagged
// (valid_exposures == 0). See docs/hdr-and-registration.md.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/session/session.hpp"
#include "core/util/progress.hpp"

namespace md::hdr {

struct SensorModel {
  int bit_depth = 12;             // raw values are 0 .. 2^bit_depth - 1, stored as is in 16-bit frames
  double gain_e_per_dn = 1.0;     // electrons per DN (shot-noise variance in DN² = signal / gain)
  double read_noise_dn = 2.0;     // read noise, standard deviation in DN
  double black_level_dn = 0.0;    // offset subtracted when no dark frame is given
  double full_well_dn() const { return double((1 << bit_depth) - 1); }
  // Throws InputError on bit_depth outside 8..16, gain <= 0, negative noise or black level.
  void validate() const;
};

struct MergeOptions {
  SensorModel sensor;
  double saturation_fraction = 0.98;  // raw >= this * full scale: saturated, excluded
  double min_signal_dn = 4.0;         // dark-subtracted signal below this: too dark, excluded
  bool check_exposures = true;        // compare declared exposure ratios with the data
  // Exposure check: relative tolerance on the ratio of neighbouring exposures, and the minimum
  // number of pixels well exposed in both frames for the check to run.
  double exposure_tolerance = 0.05;
  int exposure_check_min_pixels = 100;
  bool exposure_mismatch_is_error = false;  // false: warning in MergeResult::warnings
  std::string condition;                    // for messages only ("L000")
  // The bracket is a dark condition (no light on): "no valid exposure" is what it is meant to show,
  // so it is not a warning. invalid_fraction is still reported.
  bool dark_bracket = false;
  void validate() const;
};

struct MergeResult {
  cv::Mat image;            // CV_32FC3 or C1 (as the frames), DN per second
  cv::Mat valid_exposures;  // CV_8U, per pixel: the smallest count of valid exposures over channels
  double dynamic_range_db = 0;   // 20 log10(max / min positive valid radiance), 0 if none
  double invalid_fraction = 0;   // fraction of pixels with no valid exposure in some channel
  std::vector<std::string> warnings;
  // Per neighbouring pair (sorted by exposure): declared and measured ratio (t_{i+1}/t_i), pixels used.
  struct RatioCheck { double declared = 0, measured = 0; int pixels = 0; };
  std::vector<RatioCheck> ratio_checks;
};

// frames: 16-bit raw (CV_16UC1/C3, values in DN, 0..2^bit_depth-1 stored as is); exposures in µs.
// dark16: optional dark frame (same size/channels) taken at dark_exposure_us; it is modelled as
// bias + dark current · t, i.e. scaled linearly to each exposure: dark(t) = black + (dark - black)·t/t_dark,
// and dark_exposure_us == 0 means a pure bias frame (used as is at every exposure).
// Throws InputError on empty input, size/type mismatches, non-positive or duplicate exposures, and
// (if exposure_mismatch_is_error) on a declared exposure ratio that the data contradicts.
MergeResult mergeBracket(const std::vector<cv::Mat>& frames16, const std::vector<double>& exposures_us,
                         const MergeOptions& opt, const cv::Mat& dark16 = cv::Mat(), double dark_exposure_us = 0);

// Same, with one dark estimate per exposure (CV_32F, same size and channels as the frames, in DN, the
// full offset to subtract from that exposure's raw values). Empty vector: black_level_dn is subtracted.
MergeResult mergeBracketWithDarks(const std::vector<cv::Mat>& frames16, const std::vector<double>& exposures_us,
                                  const MergeOptions& opt, const std::vector<cv::Mat>& darks32);
// Same, into `out`, whose image and valid_exposures buffers are reused when they have the size and
// type: a worker that merges condition after condition allocates (and faults in) the memory once.
void mergeBracketInto(const std::vector<cv::Mat>& frames16, const std::vector<double>& exposures_us, const MergeOptions& opt,
                      const std::vector<cv::Mat>& darks32, MergeResult& out);

// Statistics of one mergeSession run.
struct SessionMergeStats {
  int merged = 0, skipped_existing = 0, skipped_no_frames = 0;
  std::vector<std::string> warnings;
};

// frames/ -> hdr/ for every condition of the plan with frames; resumable (skips conditions whose HDR
// exists). The plan's first Dark condition (if it has frames) provides the dark frames: for each
// exposure the dark frame at the same exposure if captured, else the closest one scaled linearly.
// Dark conditions themselves are merged too (without subtraction). Writes half-float EXR with HdrInfo
// (exposures, time, dynamic range, invalid fraction) and a history entry "hdr".
void mergeSession(Session& s, const MergeOptions& opt, const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);
// Same, returning statistics.
SessionMergeStats mergeSessionWithStats(Session& s, const MergeOptions& opt, const ProgressFn& progress = {},
                                        const CancelToken* cancel = nullptr);

// Sensor model from a session's devices/rig description if it has one ({"camera": {"bit_depth", ...}}),
// else the defaults.
SensorModel sensorFromSession(const Session& s);

}  // namespace md::hdr
