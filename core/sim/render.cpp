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
  int32_t sub = -1;        // first of this pixel's sub-samples in Impl::sub (-1: none, the pixel is one sample)
  float lobe_cos = -2;     // with sub-samples: below this n.h (n the pixel's normal) no sub-sample's lobe reaches h
};
struct Sub {               // one sub-sample of a pixel with sub-pixel detail (Sample::subsample)
  float nx, ny, nz, oz, g1o[3];
  uint8_t mat;
  bool unshadowed;         // Sample::sub_unshadowed: takes no cast shadow
};
}  // namespace

struct Renderer::Impl {
  std::vector<Px> px;
  std::vector<Sub> sub;    // subsample^2 entries per pixel that has them
  int subs_per_px = 0;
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
  const int Q = sample.subsample;
  if (Q > 1) {
    if (sample.sub_normals.type() != CV_32FC3 || sample.sub_material.type() != CV_8U ||
        sample.sub_normals.rows != I.rows * Q || sample.sub_normals.cols != I.cols * Q ||
        sample.sub_material.size() != sample.sub_normals.size() ||
        (!sample.sub_unshadowed.empty() && (sample.sub_unshadowed.size() != sample.sub_normals.size() ||
                                            sample.sub_unshadowed.type() != CV_8U)))
      throw InputError("simulator", "sample.sub_normals", "sub-pixel maps must be " + std::to_string(Q) +
                                                                 " times the sample's grid, CV_32FC3 and CV_8U");
    I.subs_per_px = Q * Q;
    // Per material: the angle between n and h beyond which its lobe is 0 in addLed (A >= 80 in every
    // channel: tan^2 = (80 - alpha) alpha); pi for a material with no lobe term to skip.
    std::vector<double> lobe_cut;
    for (const auto& mat : sample.materials) {
      double t2 = 0;
      for (const SgdChannel& ch : mat.rgb)
        if (ch.rhoS != 0) t2 = std::max(t2, ch.alpha > 0 && ch.alpha < 80 ? (80.0 - ch.alpha) * ch.alpha : 1e300);
      lobe_cut.push_back(t2 >= 1e300 ? kPi : std::atan(std::sqrt(t2)));
    }
    // Only pixels whose sub-samples differ get them; the rest keep their one sample.
    for (int r = 0; r < I.rows; ++r)
      for (int c = 0; c < I.cols; ++c) {
        const cv::Vec3f n0 = sample.sub_normals.at<cv::Vec3f>(r * Q, c * Q);
        const uint8_t m0 = sample.sub_material.at<uint8_t>(r * Q, c * Q);
        // Uniform, and the same as the pixel's own normal and material (a ray-cast ball may cover
        // a pixel whose heights are the stage's, or the other way round).
        const Px& own = I.px[size_t(r) * size_t(I.cols) + size_t(c)];
        bool uniform = m0 == own.mat && cv::norm(n0 - cv::Vec3f(own.nx, own.ny, own.nz)) < 1e-6;
        for (int i = 0; i < Q && uniform; ++i)
          for (int j = 0; j < Q && uniform; ++j)
            uniform = sample.sub_material.at<uint8_t>(r * Q + i, c * Q + j) == m0 &&
                      cv::norm(sample.sub_normals.at<cv::Vec3f>(r * Q + i, c * Q + j) - n0) < 1e-7;
        if (uniform) continue;
        Px& p = I.px[size_t(r) * size_t(I.cols) + size_t(c)];
        p.sub = int32_t(I.sub.size());
        double minCos = 1, cut = 0;  // the sub-samples' largest angle from the pixel's normal; the widest lobe
        for (int i = 0; i < Q; ++i)
          for (int j = 0; j < Q; ++j) {
            const cv::Vec3f n = sample.sub_normals.at<cv::Vec3f>(r * Q + i, c * Q + j);
            Sub q;
            q.nx = n[0];
            q.ny = n[1];
            q.nz = n[2];
            q.mat = sample.sub_material.at<uint8_t>(r * Q + i, c * Q + j);
            q.unshadowed = !sample.sub_unshadowed.empty() && sample.sub_unshadowed.at<uint8_t>(r * Q + i, c * Q + j) != 0;
            if (q.mat >= sample.materials.size())
              throw InputError("simulator", "sample.sub_material", "material index beyond the material list");
            const double oz = Eigen::Vector3d(n[0], n[1], n[2]).dot(I.view);
            q.oz = float(oz);
            const double th = std::acos(std::clamp(oz, -1.0, 1.0));
            for (int k = 0; k < 3; ++k) q.g1o[k] = float(sample.materials[q.mat].g1(k, th));
            I.sub.push_back(q);
            minCos = std::min(minCos, double(n[0] * p.nx + n[1] * p.ny + n[2] * p.nz));
            cut = std::max(cut, lobe_cut[q.mat]);
          }
        p.lobe_cos = float(std::cos(std::min(kPi, std::acos(std::clamp(minCos, -1.0, 1.0)) + cut)) - 1e-6);
      }
  }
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
  if (sample_.sphere.radius_um > 0) {
    // The stage point under each pixel (z = 0) against the sphere: visibility falls from 1 to 0 as
    // the ray toward the light passes from half a pixel outside the sphere to half a pixel inside.
    const int m = sample_.spec.margin_px;
    const double rad = sample_.sphere.radius_um * 1e-3, soft = 0.5 * sample_.spec.pixel_pitch_um * 1e-3;
    const Eigen::Vector3d centre = rig_.pixelPosition_mm(sample_.sphere.cx_px - m, sample_.sphere.cy_px - m, sample_.sphere.radius_um);
    const bool dir = rig_.light_model == LightModel::Directional;
    const Light& L = rig_.lights[k];
    cv::parallel_for_(cv::Range(0, R), [&](const cv::Range& rows) {
      for (int r = rows.start; r < rows.end; ++r)
        for (int c = 0; c < C; ++c) {
          const Eigen::Vector3d p0 = rig_.pixelPosition_mm(c - m, r - m, 0.0);
          const Eigen::Vector3d d = dir ? Eigen::Vector3d(L.direction * 1e4) : Eigen::Vector3d(L.position_mm - p0);
          const double t = std::clamp((centre - p0).dot(d) / d.squaredNorm(), 0.0, 1.0);
          const double dist = (centre - (p0 + t * d)).norm();
          vis.at<float>(r, c) = float(std::clamp((dist - rad) / (2 * soft) + 0.5, 0.0, 1.0));
        }
    });
    return vis;
  }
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
  // Direct light (without the stray term) of one sample: normal n, n.view oz, the view's G1, material.
  // hv: the half vector of i and the view, cd = i.hv; lobe false: the specular lobe is known to be 0.
  auto direct = [&](const Eigen::Vector3d& n, double oz, const float* g1o, uint8_t mi, const Eigen::Vector3d& i,
                    const Eigen::Vector3d& hv, double cd, bool lobe, double fall, double vis, Eigen::Vector3d& val) {
    const double iz = n.dot(i);
    if (!(iz > 0 && oz > 0)) return;
    const Material& mat = sample_.materials[mi];
    const double ch = std::clamp(n.dot(hv), 0.0, 1.0);
    const double c2 = ch * ch;
    const double t = c2 > 1e-8 ? (1.0 - c2) / c2 : 0.0;
    const double geo = iz * fall * vis;
    double thI = -1;
    for (int q = 0; q < 3; ++q) {
      const SgdChannel& s = mat.rgb[size_t(q)];
      double spec = 0;
      // exp(-A) with A > 80 is below 1e-34: the lobe contributes nothing measurable there.
      const double A = c2 > 1e-8 ? s.alpha + t / s.alpha : 1e300;
      if (lobe && s.rhoS != 0 && A < 80.0) {
        if (thI < 0) thI = std::acos(std::min(1.0, iz));
        const double om = 1.0 - cd, om2 = om * om, om5 = om2 * om2 * om;
        const double D = s.kap * std::exp(-A - s.p * std::log(A)) / (kPi * c2 * c2);
        const double F = s.f0 - cd * s.f1 + om5 * (1.0 - s.f0);
        spec = s.rhoS * F * D * mat.g1(q, thI) * double(g1o[q]) / (iz * oz);
      }
      val[q] += Ik[q] * geo * (s.rhoD + spec) / kPi;
    }
  };
  cv::parallel_for_(cv::Range(0, I.rows), [&](const cv::Range& range) {
    for (int r = range.start; r < range.end; ++r) {
      cv::Vec3f* out = acc.ptr<cv::Vec3f>(r);
      const float* vr = vis.ptr<float>(r);
      for (int c = 0; c < I.cols; ++c) {
        const Px& p = I.px[size_t(r) * size_t(I.cols) + size_t(c)];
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
        Eigen::Vector3d val = Eigen::Vector3d::Zero();
        Eigen::Vector3d hv = i + v;
        hv.normalize();
        const double cd = std::clamp(i.dot(hv), 0.0, 1.0);
        const Eigen::Vector3d n(p.nx, p.ny, p.nz);
        if (p.sub < 0) {
          const Eigen::Vector3d& alb = I.albedo[p.mat];
          val = stray.cwiseProduct(alb);
          if (vr[c] > 0) direct(n, p.oz, p.g1o, p.mat, i, hv, cd, true, fall, vr[c], val);
        } else {
          // The pixel's aperture: the mean over its sub-samples.
          const bool lobe = n.dot(hv) >= double(p.lobe_cos);
          const Sub* q = &I.sub[size_t(p.sub)];
          for (int k = 0; k < I.subs_per_px; ++k, ++q) {
            val += stray.cwiseProduct(I.albedo[q->mat]);
            const double vis = q->unshadowed ? 1.0 : double(vr[c]);
            if (vis > 0) direct(Eigen::Vector3d(q->nx, q->ny, q->nz), q->oz, q->g1o, q->mat, i, hv, cd, lobe, fall, vis, val);
          }
          val /= double(I.subs_per_px);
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
