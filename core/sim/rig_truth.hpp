#pragma once
// The simulated rig's true state against its nominal description (docs/simulator.md, "A rig that
// needs calibrating"). A perturbed rig is drawn from a seed (the rig's serial number: one seed, one
// physical rig, whatever sample is on the stage), so calibration targets and samples captured with
// the same seed share the same truth:
//   - each LED displaced from the nominal layout by assembly tolerances (along the dome's surface
//     about 1 mm, along its radius far less, at most 2 mm);
//   - the stage tilted from the camera axis (0.75° by default, azimuth from the seed);
//   - a per-LED brightness spread (±10 %) and a per-channel colour spread (white-LED bins, 3 %);
//   - the objective's diffraction PSF per channel (an Airy pattern for the numerical aperture and
//     each channel's wavelength, integrated over the pixel);
//   - the camera's colour mixing (camera RGB = M · linear sRGB, rows summing to 1) and vignetting.
// Session rigs record the nominal rig; ground_truth/rig_truth.json records this truth.
#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>

#include "core/rig/rig.hpp"
#include "core/util/json_util.hpp"

namespace md::sim {

struct RigPerturbation {
  unsigned long long seed = 0;       // 0: the nominal rig, unperturbed
  double led_tangential_mm = 1.0;    // sigma of each LED's offset along the dome's surface (per axis)
  double led_radial_mm = 0.15;       // sigma of its offset along the dome's radius
  double led_max_offset_mm = 2.0;    // offsets are clamped to this length
  double stage_tilt_deg = 0.75;      // angle between the stage normal and the camera axis
  double intensity_spread = 0.10;    // per-LED brightness, uniform in [1 - s, 1 + s]
  double colour_spread = 0.03;       // per-LED, per-channel factor, uniform in [1 - s, 1 + s]
  double numerical_aperture = 0.14;  // the objective's NA (Airy PSF); 0: no PSF
  std::array<double, 3> wavelength_nm{610.0, 540.0, 465.0};  // R, G, B centre wavelengths
  double vignetting = 0.06;          // relative fall-off at the field's corners (quadratic in radius)
  bool colour_mixing = true;         // the camera's colour matrix (else identity)

  bool enabled() const { return seed != 0; }
  void validate() const;  // InputError naming the field
  Json toJson() const;
  static RigPerturbation fromJson(const JsonRef& j);
};

// The camera's default colour mixing: linear sRGB to camera RGB, rows summing to 1 (white stays
// white), the overlap of a typical CMOS colour filter array's responses.
Eigen::Matrix3d defaultCameraColourMatrix();

struct RigTruth {
  RigPerturbation perturbation;
  Rig nominal;                       // what the rig file says: recorded in session.json
  Rig camera_frame;                  // true LED positions (mm, camera frame: z along the camera axis) and RGB intensities
  Rig stage_frame;                   // the same rig in the stage frame (what the renderer uses): lights rotated, view tilted
  Eigen::Vector3d stage_normal = Eigen::Vector3d::UnitZ();  // in the camera frame
  Eigen::Matrix3d camera_to_stage = Eigen::Matrix3d::Identity();  // rotation: stage-frame vector = R · camera-frame vector
  std::array<double, 3> psf_sigma_px{0, 0, 0};  // per channel: the Gaussian nearest the Airy core (0.21 λ/NA), in pixels
  Eigen::Matrix3d colour_matrix = Eigen::Matrix3d::Identity();  // camera RGB = M · linear sRGB
  double vignetting = 0;
  std::array<cv::Mat, 3> psf_kernels;  // airyKernel per channel (empty without a PSF), made once by makeRigTruth

  bool perturbed() const { return perturbation.enabled(); }
  Json toJson() const;  // ground_truth/rig_truth.json (lights in both frames, errors against nominal)
  static RigTruth fromJson(const JsonRef& j);
};

// The truth for a nominal rig: unperturbed (all frames equal to `nominal`) when p.seed == 0.
RigTruth makeRigTruth(const Rig& nominal, const RigPerturbation& p);

// The camera looks along its own axis, which is the stage frame's tilted view: camera pixel p sees
// the surface point q with q = p + h(q) · v_xy / v_z (heights over the stage, in pixels). The
// renderer shades every stage-grid pixel for that view; remapping its image by q gives the camera's
// image (a sphere images as a circle with camera-frame normals). Where several surface points lie on
// one camera ray, the highest is seen. Returns the map (CV_32FC2, the padded grid, a bilinear height)
// or an empty Mat when the view is +z.
cv::Mat viewShearMap(const cv::Mat& height_um, const Rig& stage_rig);
// Remaps a stage-grid image by viewShearMap (bilinear, borders replicated); the input when `map` is empty.
cv::Mat applyViewShear(const cv::Mat& image, const cv::Mat& map);

// The Airy intensity pattern for numerical aperture `na` at `wavelength_nm`, sampled at the centres
// of pixels of `pitch_um`, cut at the fourth dark ring, normalised to sum 1 (CV_32F, odd size).
cv::Mat airyKernel(double na, double wavelength_nm, double pitch_um);
// Blurs an RGB image (CV_32FC3) by the truth's per-channel Airy PSF (borders replicated). Returns the
// input unchanged when the truth has no PSF. Applied on the padded grid, before drift and cropping.
cv::Mat applyPsf(const cv::Mat& image, const RigTruth& truth);
// The margin (px) the PSF needs on each side of the field.
int psfMargin(const RigTruth& truth);
// The camera's response on the field (after cropping): colour mixing, then vignetting about the
// field's centre. In place on a CV_32FC3 image; a no-op for an unperturbed truth.
void applyCameraResponse(cv::Mat& field_image, const RigTruth& truth);
// The vignetting factor at pixel (col, row) of a w × h field.
double vignettingFactor(const RigTruth& truth, double col, double row, int w, int h);

}  // namespace md::sim
