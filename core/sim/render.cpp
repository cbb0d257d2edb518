#include "core/sim/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core/utility.hpp>

#include "core/rig/cast_shadows.hpp"
#include "core/util/error.hpp"

namespace md::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
struct Px {
  float x_mm, y_mm, z_mm;  // stage position of the pixel centre at the sample height
  float nx, ny, nz;        // normal
  float oz, g1o[3];        // n.view, G1 of the view per channel
  uint8_t mat;
};
}  // namespace

struct Renderer::Impl {
  std::vector<Px> px;
  int rows = 0, cols = 0;
  Eigen::Vector3d view;
  std::vector<Eigen::Vector3d> albedo;  // per material: hemispherical albedo (stray response)
};

void RenderOptions::validate() const {
  if (!std::isfinite(led_dn_per_s) || led_dn_per_s <= 0)
    throw InputError("render options", "led_dn_per_s", "must be positive");
  if (!(stray_zenith >= 0 && stray_zenith < 1) || !(stray_grazing >= 0 && stray_grazing < 1))
    throw InputError("render options", "stray", "stray fractions must be in [0, 1)");
}

Renderer::Renderer(const Sample& sample, const Rig& rig, const RenderOptions& opt)
    : sample_(sample), rig_(rig), opt_(opt), impl_(new Impl) {
  opt_.validate();
  const int S = sample.spec.size, m = sample.spec.margin_px;
  if (rig.camera.width != S || rig.camera.height != S)
    throw InputError("simulator", "rig.camera", "camera is " + std::to_string(rig.camera.width) + "x" +
                                                    std::to_string(rig.camera.height) + " but the sample field is " +
                                                    std::to_string(S) + "x" + std::to_string(S));
  if (std::abs(rig.camera.pixel_pitch_um - sample.spec.pixel_pitch_um) > 1e-9)
    throw InputError("simulator", "rig.camera.pixel_pitch_um", "differs from the sample's pixel pitch");
  if (rig.lights.empty()) throw InputError("simulator", "rig.lights", "the rig has no lights");
  if (sample.materials.empty()) throw InputError("simulator", "sample.materials", "the sample has no materials");
  double mx = 0;
  cv::minMaxLoc(sample.material_id, nullptr, &mx);
  if (mx >= double(sample.materials.size()))
    throw InputError("simulator", "sample.material_id", "material index beyond the material list");
  Impl& I = *impl_;
  I.rows = sample.height_um.rows;
  I.cols = sample.height_um.cols;
  I.view = rig.camera.view.normalized();
  const cv::Mat N = sample.normals();
  I.px.resize(size_t(I.rows) * size_t(I.cols));
  for (int r = 0; r < I.rows; ++r)
    for (int c = 0; c < I.cols; ++c) {
      Px& p = I.px[size_t(r) * size_t(I.cols) + size_t(c)];
      const double h = sample.height_um.at<float>(r, c);
      const Eigen::Vector3d pos = rig.pixelPosition_mm(c - m, r - m, h);
      p.x_mm = float(pos.x());
      p.y_mm = float(pos.y());
      p.z_mm = float(pos.z());
      const cv::Vec3f n = N.at<cv::Vec3f>(r, c);
      p.nx = n[0];
      p.ny = n[1];
      p.nz = n[2];
      p.mat = sample.material_id.at<uint8_t>(r, c);
      const double oz = Eigen::Vector3d(n[0], n[1], n[2]).dot(I.view);
      p.oz = float(oz);
      const double th = std::acos(std::clamp(oz, -1.0, 1.0));
      for (int k = 0; k < 3; ++k) p.g1o[k] = float(sample.materials[p.mat].g1(k, th));
    }
  for (const auto& mat : sample.materials) I.albedo.push_back(mat.hemisphericalAlbedo());
}

Renderer::~Renderer() { delete impl_; }

Eigen::Vector3d Renderer::strayIrradiance(size_t k) const {
  if (!opt_.stray_light) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d c = Eigen::Vector3d::Zero();
  const Eigen::Vector3d d = rig_.lightDirection(k, c);
  const double theta = std::acos(std::clamp(d.z(), -1.0, 1.0));
  const double frac = opt_.stray_zenith + (opt_.stray_grazing - opt_.stray_zenith) * std::min(1.0, theta / (0.5 * kPi));
  return frac * std::max(0.0, d.z()) * rig_.falloff(k, c) * rig_.lights[k].intensity_rgb;
}

cv::Mat Renderer::shadowVisibility(size_t k) const {
  const Impl& I = *impl_;
  const int R = I.rows, C = I.cols;
  cv::Mat vis(R, C, CV_32F, cv::Scalar(1));
  if (!opt_.shadows) return vis;
  const cv::Mat& h = sample_.height_um;
  const double pitch = sample_.spec.pixel_pitch_um;
  // Horizontal direction toward the light (from the field centre), in pixel axes (col right, row down).
  Eigen::Vector3d P;
  bool directional = rig_.light_model == LightModel::Directional;
  if (directional) P = rig_.lights[k].direction;
  else P = rig_.lights[k].position_mm;
  const double hx = P.x(), hy = P.y();
  const double hl = std::hypot(hx, hy);
  if (hl < 1e-9) return vis;  // light straight above: no cast shadows
  // tan of the light's elevation seen from a pixel
  auto tanElev = [&](int r, int c) -> double {
    const Px& p = I.px[size_t(r) * size_t(C) + size_t(c)];
    if (directional) return P.z() / std::max(1e-12, hl);
    const double dx = P.x() - p.x_mm, dy = P.y() - p.y_mm;
    return (P.z() - p.z_mm) / std::max(1e-9, std::hypot(dx, dy));
  };
  // Soft edge: visibility falls from 1 to 0 as the occluder rises one step's worth above the pixel.
  sweepCastShadows(h, pitch, hx, hy, tanElev, [&](int r, int c, float hv, float M, double rise) {
    const double excess = double(M) - hv;
    if (excess > 0) vis.at<float>(r, c) = float(std::clamp(1.0 - excess / std::max(1e-6, rise), 0.0, 1.0));
  });
  return vis;
}

void Renderer::addLed(size_t k, double weight, cv::Mat& acc) const {
  const Impl& I = *impl_;
  if (k >= rig_.lights.size()) throw InputError("simulator", "led", "LED index " + std::to_string(k) + " out of range");
  if (acc.empty()) acc = cv::Mat(I.rows, I.cols, CV_32FC3, cv::Scalar::all(0));
  if (acc.rows != I.rows || acc.cols != I.cols || acc.type() != CV_32FC3)
    throw InputError("simulator", "accumulator", "wrong size or type");
  if (weight == 0) return;
  const cv::Mat vis = shadowVisibility(k);
  const Light& L = rig_.lights[k];
  const Eigen::Vector3d Ik = L.intensity_rgb * (weight * opt_.led_dn_per_s);
  const Eigen::Vector3d stray = strayIrradiance(k) * (weight * opt_.led_dn_per_s / kPi);
  const bool directional = rig_.light_model == LightModel::Directional;
  const double ref2 = rig_.reference_distance_mm * rig_.reference_distance_mm;
  const Eigen::Vector3d v = I.view;
  cv::parallel_for_(cv::Range(0, I.rows), [&](const cv::Range& range) {
    for (int r = range.start; r < range.end; ++r) {
      cv::Vec3f* out = acc.ptr<cv::Vec3f>(r);
      const float* vr = vis.ptr<float>(r);
      for (int c = 0; c < I.cols; ++c) {
        const Px& p = I.px[size_t(r) * size_t(I.cols) + size_t(c)];
        const Eigen::Vector3d& alb = I.albedo[p.mat];
        Eigen::Vector3d val(stray.x() * alb.x(), stray.y() * alb.y(), stray.z() * alb.z());
        Eigen::Vector3d i;
        double fall = 1;
        if (directional) {
          i = L.direction;
        } else {
          const Eigen::Vector3d d(L.position_mm.x() - p.x_mm, L.position_mm.y() - p.y_mm, L.position_mm.z() - p.z_mm);
          const double r2 = d.squaredNorm();
          i = d / std::sqrt(r2);
          fall = ref2 / r2;
        }
        const Eigen::Vector3d n(p.nx, p.ny, p.nz);
        const double iz = n.dot(i);
        if (iz > 0 && p.oz > 0 && vr[c] > 0) {
          const Material& mat = sample_.materials[p.mat];
          Eigen::Vector3d hv = i + v;
          hv.normalize();
          const double ch = std::clamp(n.dot(hv), 0.0, 1.0), cd = std::clamp(i.dot(hv), 0.0, 1.0);
          const double thI = std::acos(std::min(1.0, iz));
          const double c2 = ch * ch;
          const double om = 1.0 - cd, om2 = om * om, om5 = om2 * om2 * om;
          const double geo = iz * fall * vr[c];
          const double t = c2 > 1e-8 ? (1.0 - c2) / c2 : 0.0;
          for (int q = 0; q < 3; ++q) {
            const SgdChannel& s = mat.rgb[size_t(q)];
            double spec = 0;
            // exp(-A) with A > 80 is below 1e-34: the lobe contributes nothing measurable there.
            const double A = c2 > 1e-8 ? s.alpha + t / s.alpha : 1e300;
            if (s.rhoS != 0 && A < 80.0) {
              const double D = s.kap * std::exp(-A - s.p * std::log(A)) / (kPi * c2 * c2);
              const double F = s.f0 - cd * s.f1 + om5 * (1.0 - s.f0);
              spec = s.rhoS * F * D * mat.g1(q, thI) * double(p.g1o[q]) / (iz * double(p.oz));
            }
            val[q] += Ik[q] * geo * (s.rhoD + spec) / kPi;
          }
        }
        out[c][0] += float(val.x());
        out[c][1] += float(val.y());
        out[c][2] += float(val.z());
      }
    }
  });
}

cv::Mat Renderer::renderPadded(const LightCondition& c) const {
  cv::Mat acc(impl_->rows, impl_->cols, CV_32FC3, cv::Scalar::all(0));
  const size_t K = rig_.lights.size();
  switch (c.kind) {
    case ConditionKind::Dark:
      break;
    case ConditionKind::Point:
      if (c.led < 0 || size_t(c.led) >= K)
        throw InputError("simulator", c.id, "LED index " + std::to_string(c.led) + " out of range");
      addLed(size_t(c.led), 1.0, acc);
      break;
    case ConditionKind::AllOn:
      for (size_t k = 0; k < K; ++k) addLed(k, 1.0, acc);
      break;
    case ConditionKind::Pattern:
      if (c.levels.size() != K)
        throw InputError("simulator", c.id, "pattern has " + std::to_string(c.levels.size()) + " levels for " +
                                                std::to_string(K) + " LEDs");
      for (size_t k = 0; k < K; ++k)
        if (c.levels[k] > 0) addLed(k, c.levels[k], acc);
      break;
  }
  return acc;
}

cv::Mat Renderer::render(const LightCondition& c) const { return renderPadded(c)(sample_.field()).clone(); }

cv::Mat renderCondition(const Sample& sample, const Rig& rig, const LightCondition& c, const RenderOptions& opt) {
  Renderer r(sample, rig, opt);
  return r.render(c);
}

}  // namespace md::sim
