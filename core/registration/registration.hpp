#pragma once
// Rigid registration of a capture (paper Section 3.2): the all-on frames (kind AllOn) are registered
// against the first all-on frame (the reference); the drift of every other condition is interpolated
// in time between its neighbouring all-on frames. Point-light frames are never registered against
// each other (their highlights move with the light). See docs/hdr-and-registration.md.
#include <map>
#include <memory>
#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/session/session.hpp"
#include "core/util/progress.hpp"

namespace md::reg {

// Maps reference coordinates to frame coordinates: a point p (pixel coordinates, col/row) of the
// reference appears in the frame at  R(rotation_deg) · (p - c) + c + (dx, dy),  c = image centre
// ((w-1)/2, (h-1)/2), rotation counter-clockwise in the image as displayed (row axis down: the
// matrix is [cos  sin; -sin cos] in (col,row)). Positive dx: content moved right; positive dy: down.
struct RigidTransform { double dx_px = 0, dy_px = 0, rotation_deg = 0; };  // maps reference -> frame coords

// 2x3 matrix (CV_64F) mapping reference pixel coordinates to frame pixel coordinates for an image of `size`.
cv::Mat toAffine(const RigidTransform& t, cv::Size size);
RigidTransform inverse(const RigidTransform& t);
// Linear interpolation of the parameters (small-motion rigid drift) at time t between (t0,a) and (t1,b).
RigidTransform interpolate(const RigidTransform& a, double t0, const RigidTransform& b, double t1, double t);

enum class DriftInterpolation {
  Linear,  // piecewise linear between neighbouring all-on anchors (as described in the paper)
  Cubic,   // cubic Hermite through the anchors with Bessel (3-point parabola) tangents (drift is smooth; default)
};

// Drift at time t from anchors (time_s, transform) sorted by time; held constant before the first and
// after the last anchor. One anchor: that transform everywhere.
RigidTransform interpolateDrift(const std::vector<std::pair<double, RigidTransform>>& anchors, double t,
                                DriftInterpolation mode);

// The intensity the estimate works on (the grey mean of the channels, then normalised to zero mean and
// unit standard deviation). Linear (default): the all-on frames share one lighting, so their
// highlights are features of the sample, not of the light; weighting pixels by their brightness keeps
// the estimate away from dark pixels, where noise and resampling errors are largest relative to the
// signal. Log: log(x + 0.01·mean) compresses the dynamic range but amplifies exactly those dark pixels;
// on the simulated coin it biased the all-on anchors by up to 0.2 px (docs/hdr-and-registration.md).
enum class IntensityTransform { Linear, Log };

struct RegistrationOptions {
  DriftInterpolation interpolation = DriftInterpolation::Cubic;
  IntensityTransform intensity = IntensityTransform::Linear;
  bool estimate_rotation = true;  // rotation search + Euclidean ECC; else translation only
  int max_size_px = 1024;         // centre crop of at most this size for the estimate (speed)
  int ecc_iterations = 100;
  double ecc_epsilon = 1e-6;
  double max_rotation_deg = 10;   // rotations beyond this are refused as implausible
  void validate() const;
};

// Registers `frame` against `reference` (single-channel or RGB float images of the same size, any
// linear scale), on the intensity chosen by `opt.intensity` (linear by default): for the rotation a search over [-max_rotation_deg, max_rotation_deg]
// on a copy of at most 128 px (each candidate de-rotated, shifted by phase correlation and scored by
// the ECC coefficient), the translation by phase correlation (Hann window) of the de-rotated frame,
// then ECC refinement (MOTION_EUCLIDEAN, or MOTION_TRANSLATION without rotation). Returns the transform mapping reference coordinates to frame coordinates.
// `score` receives the ECC correlation coefficient (0..1) if non-null.
RigidTransform registerImages(const cv::Mat& reference, const cv::Mat& frame, const RegistrationOptions& opt = {},
                              double* score = nullptr);

// Per-condition transforms, as in results/registration.json:
// {"reference": "<all-on id>", "conditions": {"L000": {"dx_px":..,"dy_px":..,"rotation_deg":..}, ...},
//  "anchors": {"ALLON_000": {"time_s":.., "dx_px":.., "dy_px":.., "rotation_deg":.., "ecc":..}, ...}}
struct Registration {
  std::string reference;
  std::map<std::string, RigidTransform> conditions;
  struct Anchor { double time_s = 0; RigidTransform t; double ecc = 0; };
  std::map<std::string, Anchor> anchors;
  Json toJson() const;
  static Registration fromJson(const JsonRef& j);
};

// Registers the session: needs hdr/ images of at least one AllOn condition. Conditions are placed in
// time by their HDR time_s attribute (else the plan's time_s). Conditions before the first / after the
// last all-on frame take the nearest anchor's transform. Writes results/registration.json and a
// history entry "register"; returns the result. Throws InputError when there is no all-on HDR image.
Registration registerSession(Session& s, const RegistrationOptions& opt = {}, const ProgressFn& progress = {},
                             const CancelToken* cancel = nullptr);
// Reads results/registration.json if it exists.
std::optional<Registration> loadRegistration(const Session& s);

// Accuracy of an estimated registration against the simulator's ground_truth/drift.json (same
// convention). Per condition present in both, the error is the RMS over a 9x9 grid spanning the field of
// |T_est(p) - T_true(p)| (px), with both transforms taken relative to the estimate's reference
// condition (T_true(c) ∘ T_true(ref)^-1). docs/metrics.md, section "registration".
struct RegistrationError {
  int conditions = 0, anchors = 0;
  double mean_px = 0, rms_px = 0, p95_px = 0, max_px = 0;
  double anchors_rms_px = 0;       // the all-on frames themselves (measured)
  double interpolated_rms_px = 0;  // every other condition (interpolated in time)
  double true_max_shift_px = 0;    // the largest true drift, for context
  std::string worst;               // condition with the largest error
  Json toJson() const;
};
RegistrationError registrationError(const Registration& est, const JsonRef& drift, cv::Size size);

class ImageSource {   // reads HDR images of a session with registration applied (if results/registration.json exists)
public: virtual ~ImageSource() = default;
  virtual cv::Mat read(const std::string& condition, const cv::Rect& roi) const = 0;   // registered, CV_32FC3
  virtual cv::Size size() const = 0;
  // Full image, registered.
  cv::Mat read(const std::string& condition) const { return read(condition, cv::Rect(cv::Point(0, 0), size())); }
  // Whether a registration is applied.
  virtual bool registered() const = 0;
};
// Reads through Session::readHdr (ROI plus a margin covering the drift and the interpolation kernel)
// and warps back into the reference frame with cv::warpAffine (INTER_CUBIC, border replicate).
// Pass-through when the session has no results/registration.json. The Session must outlive the source.
std::unique_ptr<ImageSource> openImageSource(const Session& s);

}  // namespace md::reg
