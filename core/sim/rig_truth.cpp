#include "core/sim/rig_truth.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/util/error.hpp"

namespace md::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;

Json vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json mat(const Eigen::Matrix3d& m) {
  Json a = Json::array();
  for (int r = 0; r < 3; ++r) a.push_back(Json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return a;
}
// Deterministic draws for one seed: a SplitMix-seeded mt19937_64, uniform and normal by hand so
// the rig is the same on every standard library.
struct Draw {
  std::mt19937_64 rng;
  explicit Draw(unsigned long long seed) : rng(seed * 0x9E3779B97F4A7C15ull ^ 0x5ca1ab1e0ddba11ull) {}
  double uniform() { return (double(rng() >> 11) + 0.5) / 9007199254740992.0; }
  double normal() { return std::sqrt(-2 * std::log(uniform())) * std::cos(2 * kPi * uniform()); }
};
}  // namespace

Eigen::Matrix3d defaultCameraColourMatrix() {
  Eigen::Matrix3d m;
  m << 0.72, 0.24, 0.04,  //
      0.12, 0.76, 0.12,   //
      0.03, 0.27, 0.70;
  return m;
}

void RigPerturbation::validate() const {
  auto need = [](bool ok, const char* field, const std::string& why) {
    if (!ok) throw InputError("rig perturbation", field, why);
  };
  need(std::isfinite(led_tangential_mm) && led_tangential_mm >= 0 && led_tangential_mm <= 10, "led_tangential_mm", "must be 0 .. 10 mm");
  need(std::isfinite(led_radial_mm) && led_radial_mm >= 0 && led_radial_mm <= 10, "led_radial_mm", "must be 0 .. 10 mm");
  need(std::isfinite(led_max_offset_mm) && led_max_offset_mm > 0 && led_max_offset_mm <= 20, "led_max_offset_mm", "must be > 0 and <= 20 mm");
  need(std::isfinite(stage_tilt_deg) && stage_tilt_deg >= 0 && stage_tilt_deg <= 10, "stage_tilt_deg", "must be 0 .. 10°");
  need(std::isfinite(intensity_spread) && intensity_spread >= 0 && intensity_spread < 0.5, "intensity_spread", "must be 0 .. 0.5");
  need(std::isfinite(colour_spread) && colour_spread >= 0 && colour_spread < 0.5, "colour_spread", "must be 0 .. 0.5");
  need(std::isfinite(numerical_aperture) && numerical_aperture >= 0 && numerical_aperture < 1, "numerical_aperture", "must be 0 (no PSF) .. 1");
  for (double w : wavelength_nm) need(std::isfinite(w) && w >= 300 && w <= 1100, "wavelength_nm", "must be 300 .. 1100 nm");
  need(std::isfinite(vignetting) && vignetting >= 0 && vignetting < 0.9, "vignetting", "must be 0 .. 0.9");
}

Json RigPerturbation::toJson() const {
  return {{"seed", seed},
          {"led_tangential_mm", led_tangential_mm},
          {"led_radial_mm", led_radial_mm},
          {"led_max_offset_mm", led_max_offset_mm},
          {"stage_tilt_deg", stage_tilt_deg},
          {"intensity_spread", intensity_spread},
          {"colour_spread", colour_spread},
          {"numerical_aperture", numerical_aperture},
          {"wavelength_nm", {wavelength_nm[0], wavelength_nm[1], wavelength_nm[2]}},
          {"vignetting", vignetting},
          {"colour_mixing", colour_mixing}};
}

RigPerturbation RigPerturbation::fromJson(const JsonRef& j) {
  RigPerturbation p;
  p.seed = j.has("seed") ? static_cast<unsigned long long>(j["seed"].integer()) : 0;
  p.led_tangential_mm = j.numOr("led_tangential_mm", p.led_tangential_mm);
  p.led_radial_mm = j.numOr("led_radial_mm", p.led_radial_mm);
  p.led_max_offset_mm = j.numOr("led_max_offset_mm", p.led_max_offset_mm);
  p.stage_tilt_deg = j.numOr("stage_tilt_deg", p.stage_tilt_deg);
  p.intensity_spread = j.numOr("intensity_spread", p.intensity_spread);
  p.colour_spread = j.numOr("colour_spread", p.colour_spread);
  p.numerical_aperture = j.numOr("numerical_aperture", p.numerical_aperture);
  if (j.has("wavelength_nm")) p.wavelength_nm = j["wavelength_nm"].vec3();
  p.vignetting = j.numOr("vignetting", p.vignetting);
  if (j.has("colour_mixing")) p.colour_mixing = j["colour_mixing"].boolean();
  p.validate();
  return p;
}

RigTruth makeRigTruth(const Rig& nominal, const RigPerturbation& p) {
  p.validate();
  RigTruth t;
  t.perturbation = p;
  t.nominal = nominal;
  t.camera_frame = nominal;
  t.stage_frame = nominal;
  if (!p.enabled()) return t;

  Draw d(p.seed);
  // The stage: tilted by stage_tilt_deg about a horizontal axis at a random azimuth.
  const double az = 2 * kPi * d.uniform();
  const Eigen::Vector3d axis(-std::sin(az), std::cos(az), 0.0);
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(p.stage_tilt_deg * kPi / 180.0, axis).toRotationMatrix();
  t.stage_normal = tilt * Eigen::Vector3d::UnitZ();
  t.camera_to_stage = tilt.transpose();

  // LEDs: offsets along the dome's surface and its radius, intensities and colour bins.
  for (auto& l : t.camera_frame.lights) {
    const double ro = d.normal() * p.led_radial_mm;
    const double ta = d.normal() * p.led_tangential_mm, tb = d.normal() * p.led_tangential_mm;
    const double b = 1.0 + p.intensity_spread * (2 * d.uniform() - 1);
    Eigen::Vector3d c;
    for (int k = 0; k < 3; ++k) c[k] = 1.0 + p.colour_spread * (2 * d.uniform() - 1);
    if (nominal.light_model == LightModel::Point) {
      const Eigen::Vector3d u = l.position_mm.normalized();
      Eigen::Vector3d e1 = u.cross(Eigen::Vector3d::UnitZ());
      if (e1.norm() < 1e-6) e1 = Eigen::Vector3d::UnitX();
      e1.normalize();
      const Eigen::Vector3d e2 = u.cross(e1).normalized();
      Eigen::Vector3d off = ro * u + ta * e1 + tb * e2;
      if (off.norm() > p.led_max_offset_mm) off *= p.led_max_offset_mm / off.norm();
      l.position_mm += off;
    } else {
      // Directional lights: the same tangential tolerance as an angle at the reference distance.
      const Eigen::Vector3d u = l.direction;
      Eigen::Vector3d e1 = u.cross(Eigen::Vector3d::UnitZ());
      if (e1.norm() < 1e-6) e1 = Eigen::Vector3d::UnitX();
      e1.normalize();
      const Eigen::Vector3d e2 = u.cross(e1).normalized();
      l.direction = (u + (ta * e1 + tb * e2) / nominal.reference_distance_mm).normalized();
    }
    l.intensity_rgb = l.intensity_rgb.cwiseProduct(b * c);
  }
  // The stage frame: every light and the view rotated by camera_to_stage.
  t.stage_frame = t.camera_frame;
  for (auto& l : t.stage_frame.lights) {
    l.position_mm = t.camera_to_stage * l.position_mm;
    l.direction = (t.camera_to_stage * l.direction).normalized();
  }
  t.stage_frame.camera.view = (t.camera_to_stage * nominal.camera.view).normalized();
  t.camera_frame.name = t.stage_frame.name = nominal.name + " (true state)";

  if (p.numerical_aperture > 0)
    for (int k = 0; k < 3; ++k)
      t.psf_sigma_px[size_t(k)] = 0.21 * p.wavelength_nm[size_t(k)] * 1e-3 / p.numerical_aperture / nominal.camera.pixel_pitch_um;
  if (p.numerical_aperture > 0)
    for (int k = 0; k < 3; ++k)
      t.psf_kernels[size_t(k)] = airyKernel(p.numerical_aperture, p.wavelength_nm[size_t(k)], nominal.camera.pixel_pitch_um);
  t.colour_matrix = p.colour_mixing ? defaultCameraColourMatrix() : Eigen::Matrix3d::Identity();
  t.vignetting = p.vignetting;
  return t;
}

Json RigTruth::toJson() const {
  Json leds = Json::array();
  double sumMm = 0, sumDeg = 0;
  for (size_t i = 0; i < camera_frame.lights.size(); ++i) {
    const Light& tl = camera_frame.lights[i];
    const Light& nl = nominal.lights.at(i);
    Json e = {{"id", tl.id}, {"intensity_rgb", vec(tl.intensity_rgb)}};
    if (nominal.light_model == LightModel::Point) {
      e["position_mm"] = vec(tl.position_mm);
      e["stage_position_mm"] = vec(stage_frame.lights[i].position_mm);
      const double mm = (tl.position_mm - nl.position_mm).norm();
      const double deg = std::acos(std::clamp(tl.position_mm.normalized().dot(nl.position_mm.normalized()), -1.0, 1.0)) * 180 / kPi;
      e["offset_mm"] = mm;
      e["offset_deg"] = deg;
      sumMm += mm;
      sumDeg += deg;
    } else {
      e["direction"] = vec(tl.direction);
    }
    leds.push_back(e);
  }
  const double n = std::max<size_t>(1, camera_frame.lights.size());
  return {{"format", "microdome-rig-truth"},
          {"version", 1},
          {"perturbed", perturbed()},
          {"perturbation", perturbation.toJson()},
          {"frames", "position_mm: camera frame (z along the camera axis, origin at the field centre on the stage); "
                     "stage_position_mm: stage frame = camera_to_stage · camera frame"},
          {"stage_normal", vec(stage_normal)},
          {"stage_tilt_deg", std::acos(std::clamp(stage_normal.z(), -1.0, 1.0)) * 180 / kPi},
          {"camera_to_stage", mat(camera_to_stage)},
          {"view_stage_frame", vec(stage_frame.camera.view)},
          {"psf", {{"model", perturbation.numerical_aperture > 0 ? "airy" : "none"},
                   {"numerical_aperture", perturbation.numerical_aperture},
                   {"wavelength_nm", {perturbation.wavelength_nm[0], perturbation.wavelength_nm[1], perturbation.wavelength_nm[2]}},
                   {"gaussian_sigma_px", {psf_sigma_px[0], psf_sigma_px[1], psf_sigma_px[2]}},
                   {"with_pixel_sigma_px", {std::sqrt(psf_sigma_px[0] * psf_sigma_px[0] + 1.0 / 12), std::sqrt(psf_sigma_px[1] * psf_sigma_px[1] + 1.0 / 12),
                                            std::sqrt(psf_sigma_px[2] * psf_sigma_px[2] + 1.0 / 12)}},
                   {"with_pixel_meaning", "the optics' Gaussian-equivalent sigma combined with a square pixel aperture (sigma^2 + 1/12): what a slanted edge measures"},
                   {"gaussian_sigma_um", {psf_sigma_px[0] * nominal.camera.pixel_pitch_um, psf_sigma_px[1] * nominal.camera.pixel_pitch_um,
                                          psf_sigma_px[2] * nominal.camera.pixel_pitch_um}}}},
          {"colour_matrix", mat(colour_matrix)},
          {"colour_matrix_meaning", "camera RGB = M · linear sRGB (D65)"},
          {"vignetting", vignetting},
          {"mean_led_offset_mm", sumMm / n},
          {"mean_led_offset_deg", sumDeg / n},
          {"nominal_rig", nominal.toJson()},
          {"leds", leds}};
}

RigTruth RigTruth::fromJson(const JsonRef& j) {
  if (j.strOr("format", "") != "microdome-rig-truth") j.fail("not a MicroDome rig truth (format \"microdome-rig-truth\")");
  const RigPerturbation p = RigPerturbation::fromJson(j["perturbation"]);
  const Rig nominal = Rig::fromJson(j["nominal_rig"]);
  // The truth is a function of (nominal rig, perturbation): rebuild it, then check it against the file.
  RigTruth t = makeRigTruth(nominal, p);
  const JsonRef leds = j["leds"];
  if (leds.size() != t.camera_frame.lights.size()) leds.fail("LED count differs from the nominal rig's");
  return t;
}

cv::Mat viewShearMap(const cv::Mat& h, const Rig& rig) {
  const Eigen::Vector3d v = rig.camera.view.normalized();
  if (std::abs(v.x()) < 1e-12 && std::abs(v.y()) < 1e-12) return {};
  CV_Assert(h.type() == CV_32F);
  // The camera ray through pixel p meets height z (µm) at stage pixel q(z) = p + z·k: columns along
  // +x, rows along -y. The pixel sees the highest z with h(q(z)) >= z (the nearest surface: a tall
  // part hides what lies behind it), found by marching down from the highest height in steps of a
  // quarter pixel, then bisection.
  const double kc = v.x() / v.z() / rig.camera.pixel_pitch_um, kr = -v.y() / v.z() / rig.camera.pixel_pitch_um;
  double hmin = 0, hmax = 0;
  cv::minMaxLoc(h, &hmin, &hmax);
  const double kn = std::hypot(kc, kr);
  const double step = std::max(1e-6, 0.25 / kn);
  // A cell whose corners differ by more than this is a wall (a sphere's equator over the stage): it
  // is as high as its highest corner, so a grazing ray meets the top of the wall, not its face.
  const double wall_um = 20.0 * rig.camera.pixel_pitch_um;
  auto bil = [&](double x, double y) {
    x = std::clamp(x, 0.0, double(h.cols - 1));
    y = std::clamp(y, 0.0, double(h.rows - 1));
    const int x0 = std::min(int(x), std::max(0, h.cols - 2)), y0 = std::min(int(y), std::max(0, h.rows - 2));
    const int x1 = std::min(x0 + 1, h.cols - 1), y1 = std::min(y0 + 1, h.rows - 1);
    const double fx = x - x0, fy = y - y0;
    const double a = h.at<float>(y0, x0), b = h.at<float>(y0, x1), c = h.at<float>(y1, x0), d = h.at<float>(y1, x1);
    const double lo = std::min(std::min(a, b), std::min(c, d)), hi = std::max(std::max(a, b), std::max(c, d));
    if (hi - lo > wall_um) return hi;
    return (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
  };
  cv::Mat map(h.size(), CV_32FC2);
  cv::parallel_for_(cv::Range(0, h.rows), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r)
      for (int c = 0; c < h.cols; ++c) {
        auto f = [&](double z) { return bil(c + z * kc, r + z * kr) - z; };
        double hi = hmax, lo = hmax;
        if (f(hmax) < 0) {
          lo = hmax - step;
          while (lo > hmin && f(lo) < 0) {
            hi = lo;
            lo -= step;
          }
          if (lo <= hmin) lo = hmin;
          for (int it = 0; it < 20; ++it) {  // f(lo) >= 0 > f(hi)
            const double mid = 0.5 * (lo + hi);
            (f(mid) >= 0 ? lo : hi) = mid;
          }
        }
        map.at<cv::Vec2f>(r, c) = cv::Vec2f(float(c + lo * kc), float(r + lo * kr));
      }
  });
  return map;
}

cv::Mat applyViewShear(const cv::Mat& image, const cv::Mat& map) {
  if (map.empty()) return image;
  cv::Mat out;
  cv::remap(image, out, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

cv::Mat airyKernel(double na, double wavelength_nm, double pitch_um) {
  if (!(na > 0) || !(wavelength_nm > 0) || !(pitch_um > 0)) throw InputError("airyKernel", "na", "NA, wavelength and pitch must be positive");
  const double lambda_um = wavelength_nm * 1e-3;
  const double k = 2 * kPi * na / lambda_um;       // x = k r
  const double rCut = 13.3237 / k;                 // the fourth dark ring
  const int half = std::max(1, int(std::ceil(rCut / pitch_um)));
  const int n = 2 * half + 1;
  cv::Mat ker(n, n, CV_32F);
  // Sampled at pixel centres: the Airy pattern is band-limited (cut-off 2 NA / lambda), and the pixel
  // aperture belongs to the scene's sampling, not to the optics.
  constexpr int S = 1;
  double sum = 0;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      double acc = 0;
      for (int sy = 0; sy < S; ++sy)
        for (int sx = 0; sx < S; ++sx) {
          const double x = (c - half + (sx + 0.5) / S - 0.5) * pitch_um, y = (r - half + (sy + 0.5) / S - 0.5) * pitch_um;
          const double rr = std::sqrt(x * x + y * y);
          if (rr > rCut) continue;
          const double v = k * rr;
          const double a = v < 1e-8 ? 1.0 : 2.0 * std::cyl_bessel_j(1.0, v) / v;
          acc += a * a;
        }
      ker.at<float>(r, c) = float(acc);
      sum += acc;
    }
  ker /= sum;
  return ker;
}

cv::Mat applyPsf(const cv::Mat& image, const RigTruth& truth) {
  if (!truth.perturbed() || !(truth.perturbation.numerical_aperture > 0)) return image;
  CV_Assert(image.type() == CV_32FC3);
  std::vector<cv::Mat> ch;
  cv::split(image, ch);
  for (int k = 0; k < 3; ++k) {
    cv::filter2D(ch[size_t(k)], ch[size_t(k)], CV_32F, truth.psf_kernels[size_t(k)], cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    cv::max(ch[size_t(k)], 0.0, ch[size_t(k)]);
  }
  cv::Mat out;
  cv::merge(ch, out);
  return out;
}

int psfMargin(const RigTruth& truth) {
  if (!truth.perturbed() || !(truth.perturbation.numerical_aperture > 0)) return 0;
  const double lmax = *std::max_element(truth.perturbation.wavelength_nm.begin(), truth.perturbation.wavelength_nm.end());
  const double rCut = 13.3237 / (2 * kPi * truth.perturbation.numerical_aperture / (lmax * 1e-3));
  return int(std::ceil(rCut / truth.nominal.camera.pixel_pitch_um)) + 1;
}

double vignettingFactor(const RigTruth& truth, double col, double row, int w, int h) {
  if (!truth.perturbed() || truth.vignetting <= 0) return 1.0;
  const double cx = (w - 1) * 0.5, cy = (h - 1) * 0.5;
  const double r2 = ((col - cx) * (col - cx) + (row - cy) * (row - cy)) / (cx * cx + cy * cy + 1e-12);
  return 1.0 - truth.vignetting * r2;
}

void applyCameraResponse(cv::Mat& img, const RigTruth& truth) {
  if (!truth.perturbed()) return;
  CV_Assert(img.type() == CV_32FC3);
  cv::Matx33f M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = float(truth.colour_matrix(r, c));
  cv::transform(img, img, M);
  if (truth.vignetting <= 0) return;
  cv::Mat v(img.size(), CV_32F);
  for (int r = 0; r < img.rows; ++r) {
    float* p = v.ptr<float>(r);
    for (int c = 0; c < img.cols; ++c) p[c] = float(vignettingFactor(truth, c, r, img.cols, img.rows));
  }
  cv::Mat v3;
  cv::merge(std::vector<cv::Mat>{v, v, v}, v3);
  cv::multiply(img, v3, img);
}

}  // namespace md::sim
