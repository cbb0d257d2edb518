#include "core/relight/interactive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "core/image/exr_io.hpp"
#include "core/util/error.hpp"

namespace md::relight {
namespace {

constexpr int kN = RelightCache::kTableSize;

// u = sqrt(1 - cos theta) in [0, 1] for cos theta in [0, 1]; theta = acos(1 - u^2).
std::vector<float> tabulate(const std::array<double, svbrdf::kNdfBins>& table) {
  std::vector<float> t(kN + 1);
  for (int j = 0; j < kN; ++j) {
    const double u = double(j) / (kN - 1);
    t[size_t(j)] = float(svbrdf::tableAt(table, std::acos(std::clamp(1.0 - u * u, -1.0, 1.0))));
  }
  t[kN] = t[kN - 1];  // guard for the interpolation at u = 1
  return t;
}

// Table value at cos theta = c (c <= 0 gives the last entry: the callers skip those).
inline float lookup(const float* t, float c) {
  const float u = std::sqrt(std::max(0.0f, 1.0f - c)) * float(kN - 1);
  const int j = std::min(int(u), kN - 1);
  const float f = u - float(j);
  return t[j] + f * (t[j + 1] - t[j]);
}

}  // namespace

RelightCache::RelightCache(const svbrdf::Svbrdf& sIn, const Rig& gridIn, const InteractiveOptions& opt) {
  validateSvbrdf(sIn, "relight cache");
  if (opt.downsample < 1 || opt.downsample > 64) throw InputError("relight cache", "downsample", "must be in 1..64");
  if (!opt.view.allFinite() || opt.view.norm() < 1e-12) throw InputError("relight cache", "view", "zero or not finite");
  if (!opt.height_um.empty() && (opt.height_um.type() != CV_32FC1 || opt.height_um.size() != sIn.normals.size()))
    throw InputError("relight cache", "height_um", "expected CV_32FC1 of the maps' size");
  const int K = sIn.K();
  downsample_ = opt.downsample;
  cv::Mat weights = sIn.weights, normals = sIn.normals, height = opt.height_um;
  if (downsample_ > 1) {
    const cv::Size small(std::max(1, sIn.normals.cols / downsample_), std::max(1, sIn.normals.rows / downsample_));
    cv::resize(sIn.weights, weights, small, 0, 0, cv::INTER_AREA);
    cv::resize(sIn.normals, normals, small, 0, 0, cv::INTER_AREA);
    if (!height.empty()) cv::resize(opt.height_um, height, small, 0, 0, cv::INTER_AREA);
    if (weights.channels() != K) weights = weights.reshape(K);
  }
  size_ = normals.size();
  grid_.camera = gridIn.camera;
  grid_.camera.width = size_.width;
  grid_.camera.height = size_.height;
  grid_.camera.pixel_pitch_um = gridIn.camera.pixel_pitch_um * double(sIn.normals.cols) / double(size_.width);
  const Eigen::Vector3d o = opt.view.normalized();
  view_ = o.cast<float>();

  // Lobes: one per basis, or one per channel of a per-channel basis.
  struct LobeSrc {
    int basis;
    const std::array<double, svbrdf::kNdfBins>* g1;
  };
  std::vector<LobeSrc> src;
  for (int k = 0; k < K; ++k) {
    const svbrdf::Basis& b = sIn.bases[size_t(k)];
    const int channels = b.ndf_per_channel ? 3 : 1;
    for (int c = 0; c < channels; ++c) {
      Lobe l;
      if (b.ndf_per_channel) l.colour[c] = float(b.specular * b.fresnel_rgb[c]);
      else l.colour = (b.specular * b.fresnel_rgb).cast<float>();
      l.fresnel_slope = float(b.fresnel_slope);
      l.vgroove = !b.shadowing_from_ndf;
      l.D = tabulate(svbrdf::ndfTable(b, c));
      if (!l.vgroove) l.G1 = tabulate(svbrdf::shadowingTable(b, c));
      lobes_.push_back(std::move(l));
      src.push_back({k, b.shadowing_from_ndf ? &svbrdf::shadowingTable(b, c) : nullptr});
    }
  }
  const int NL = int(lobes_.size());
  normals_.create(size_, CV_32FC3);
  diffuse_.create(size_, CV_32FC3);
  lobeFactor_.create(size_, CV_32FC(NL));
  if (!height.empty()) height.convertTo(heightMm_, CV_32F, 1e-3);
  std::vector<Eigen::Vector3d> diffuseBasis(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) diffuseBasis[size_t(k)] = sIn.bases[size_t(k)].diffuse_rgb / std::numbers::pi;
  cv::parallel_for_(cv::Range(0, size_.height), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      const float* w = weights.ptr<float>(r);
      const cv::Vec3f* nrow = normals.ptr<cv::Vec3f>(r);
      cv::Vec3f* nd = normals_.ptr<cv::Vec3f>(r);
      cv::Vec3f* dd = diffuse_.ptr<cv::Vec3f>(r);
      float* ld = lobeFactor_.ptr<float>(r);
      for (int c = 0; c < size_.width; ++c) {
        float* lf = ld + size_t(c) * size_t(NL);
        Eigen::Vector3d n(nrow[c][0], nrow[c][1], nrow[c][2]);
        const double len = n.norm();
        const double no = std::isfinite(len) && len > 1e-9 ? n.dot(o) / len : 0.0;
        if (!(no > 0)) {  // no normal, or facing away: black, as render() leaves it
          nd[c] = cv::Vec3f(0, 0, 0);
          dd[c] = cv::Vec3f(0, 0, 0);
          std::fill(lf, lf + NL, 0.0f);
          continue;
        }
        n /= len;
        nd[c] = cv::Vec3f(float(n.x()), float(n.y()), float(n.z()));
        const float* wp = w + size_t(c) * size_t(K);
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        for (int k = 0; k < K; ++k) d += double(wp[k]) * diffuseBasis[size_t(k)];
        dd[c] = cv::Vec3f(float(d.x()), float(d.y()), float(d.z()));
        const double thetaO = std::acos(std::clamp(no, -1.0, 1.0));
        for (int l = 0; l < NL; ++l) {
          const double g1 = src[size_t(l)].g1 ? svbrdf::tableAt(*src[size_t(l)].g1, thetaO) : 1.0;
          lf[l] = float(double(wp[src[size_t(l)].basis]) * g1 / (4.0 * no));
        }
      }
    }
  });
}

cv::Mat RelightCache::render(const RenderLight& light) const {
  cv::Mat out;
  render(light, out);
  return out;
}

void RelightCache::render(const RenderLight& light, cv::Mat& out) const {
  if (empty()) throw InputError("relight cache", {}, "render of an empty cache");
  light.validate("relight light");
  out.create(size_, CV_32FC3);
  const int NL = int(lobes_.size());
  const Eigen::Vector3f o = view_;
  const bool directional = light.kind == RenderLight::Kind::Directional;
  const Eigen::Vector3f E = light.intensity_rgb.cast<float>();
  // Directional: i, h and theta_d are the same for every pixel, so is each lobe's Fresnel colour.
  const Eigen::Vector3f iDir = light.direction.normalized().cast<float>();
  const Eigen::Vector3f hDir = (o + iDir).normalized();
  const float cosD = std::clamp(o.dot(hDir), 0.0f, 1.0f);
  std::vector<Eigen::Vector3f> colourDir(static_cast<size_t>(NL));
  bool anyVgroove = false, anySlope = false;
  for (int l = 0; l < NL; ++l) {
    const Lobe& lb = lobes_[size_t(l)];
    colourDir[size_t(l)] = lb.colour * (1.0f + lb.fresnel_slope * (1.0f - cosD));
    anyVgroove |= lb.vgroove;
    anySlope |= lb.fresnel_slope != 0;
  }
  const Eigen::Vector3f P = light.position_mm.cast<float>();
  const float ref2 = float(light.reference_distance_mm * light.reference_distance_mm);
  // pixel centres as Rig::pixelPosition_mm gives them: x = x0 + c pitch, y = y0 - r pitch
  const float pitch = float(grid_.camera.pixel_pitch_um * 1e-3);
  const float x0 = float((0.5 - size_.width * 0.5) * grid_.camera.pixel_pitch_um * 1e-3);
  const float y0 = float((size_.height * 0.5 - 0.5) * grid_.camera.pixel_pitch_um * 1e-3);
  cv::parallel_for_(cv::Range(0, size_.height), [&](const cv::Range& rows) {
    std::vector<Eigen::Vector3f> colour(colourDir);
    for (int r = rows.start; r < rows.end; ++r) {
      const cv::Vec3f* nrow = normals_.ptr<cv::Vec3f>(r);
      const cv::Vec3f* drow = diffuse_.ptr<cv::Vec3f>(r);
      const float* lrow = lobeFactor_.ptr<float>(r);
      const float* hrow = heightMm_.empty() ? nullptr : heightMm_.ptr<float>(r);
      const float py = y0 - float(r) * pitch;
      cv::Vec3f* dst = out.ptr<cv::Vec3f>(r);
      for (int c = 0; c < size_.width; ++c) {
        const Eigen::Vector3f n(nrow[c][0], nrow[c][1], nrow[c][2]);
        Eigen::Vector3f i = iDir, h = hDir;
        float fall = 1.0f;
        if (!directional) {
          const Eigen::Vector3f d = P - Eigen::Vector3f(x0 + float(c) * pitch, py, hrow ? hrow[c] : 0.0f);
          const float d2 = d.squaredNorm();
          i = d / std::sqrt(d2);
          fall = ref2 / d2;
          h = (o + i).normalized();
          if (anySlope) {
            const float cd = std::clamp(o.dot(h), 0.0f, 1.0f);
            for (int l = 0; l < NL; ++l) colour[size_t(l)] = lobes_[size_t(l)].colour * (1.0f + lobes_[size_t(l)].fresnel_slope * (1.0f - cd));
          }
        }
        const float ni = n.dot(i);
        if (!(ni > 0)) {
          dst[c] = cv::Vec3f(0, 0, 0);
          continue;
        }
        const float nh = n.dot(h);
        Eigen::Vector3f L(drow[c][0], drow[c][1], drow[c][2]);
        L *= ni;
        if (nh > 0) {
          float vg = 1.0f;
          if (anyVgroove) {
            const float oh = o.dot(h), no = n.dot(o);
            vg = oh > 0 ? std::clamp(std::min(2 * nh * no / oh, 2 * nh * ni / oh), 0.0f, 1.0f) : 0.0f;
          }
          const float* lf = lrow + size_t(c) * size_t(NL);
          for (int l = 0; l < NL; ++l) {
            if (lf[l] == 0.0f) continue;
            const Lobe& lb = lobes_[size_t(l)];
            const float D = lookup(lb.D.data(), nh);
            if (D <= 0) continue;
            // APS: G1(n.o) is in the factor, G1(n.i) looked up; V-groove: its G per pixel.
            const float s = lb.vgroove ? lf[l] * D * vg : lf[l] * D * lookup(lb.G1.data(), ni);
            L += s * colour[size_t(l)];
          }
        }
        L = L.cwiseProduct(E) * fall;
        dst[c] = cv::Vec3f(L.x(), L.y(), L.z());
      }
    }
  });
}

// ---- environment ----

cv::Mat readEnvironmentMap(const std::filesystem::path& path) {
  cv::Mat m = readExr(path);
  if (m.channels() == 1) cv::cvtColor(m, m, cv::COLOR_GRAY2RGB);
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_RGBA2RGB);
  if (m.channels() != 3) throw InputError(path.string(), {}, "an environment map needs RGB or grey channels");
  m.convertTo(m, CV_32FC3);
  if (m.cols < 8 || m.rows < 4) throw InputError(path.string(), {}, "an environment map needs at least 8 x 4 pixels");
  if (!cv::checkRange(m, true, nullptr, 0.0, 1e30)) throw InputError(path.string(), {}, "radiance must be finite and >= 0");
  return m;
}

std::vector<RenderLight> environmentLights(const cv::Mat& envIn, int samples, double rotation_deg) {
  if (envIn.empty() || envIn.type() != CV_32FC3) throw InputError("environment", "map", "expected a CV_32FC3 equirectangular map");
  if (samples < 1 || samples > 100000) throw InputError("environment", "samples", "must be in 1..100000");
  cv::Mat env = envIn;
  if (env.cols > 512 || env.rows > 256) {
    const double f = std::min(512.0 / env.cols, 256.0 / env.rows);
    cv::resize(envIn, env, cv::Size(std::max(8, int(env.cols * f)), std::max(4, int(env.rows * f))), 0, 0, cv::INTER_AREA);
  }
  const int W = env.cols, H = env.rows;
  const double pi = std::numbers::pi;
  const double dphi = 2 * pi / W, dtheta = pi / H;
  const int upper = (H + 1) / 2;  // rows whose centre lies above the horizon (theta < 90 deg)
  // texel probability ~ (luminance + floor) x solid angle
  std::vector<double> cdf, omega;
  std::vector<cv::Point> texel;
  double meanLum = 0;
  for (int r = 0; r < upper; ++r)
    for (int c = 0; c < W; ++c) {
      const cv::Vec3f v = env.at<cv::Vec3f>(r, c);
      meanLum += 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
    }
  meanLum /= double(upper * W);
  double total = 0;
  for (int r = 0; r < upper; ++r) {
    const double theta = (r + 0.5) * dtheta;
    if (theta >= pi / 2) continue;
    const double om = dphi * (std::cos(r * dtheta) - std::cos(std::min(pi / 2, (r + 1) * dtheta)));
    for (int c = 0; c < W; ++c) {
      const cv::Vec3f v = env.at<cv::Vec3f>(r, c);
      const double lum = 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
      total += (lum + 1e-3 * meanLum + 1e-30) * om;
      cdf.push_back(total);
      omega.push_back(om);
      texel.emplace_back(c, r);
    }
  }
  std::vector<int> hits(cdf.size(), 0);
  for (int s = 0; s < samples; ++s) {
    const double u = (s + 0.5) / samples * total;
    const size_t j = size_t(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
    ++hits[std::min(j, cdf.size() - 1)];
  }
  std::vector<RenderLight> out;
  const double rot = rotation_deg * pi / 180.0;
  for (size_t j = 0; j < cdf.size(); ++j) {
    if (hits[j] == 0) continue;
    const double P = (cdf[j] - (j ? cdf[j - 1] : 0.0)) / total;  // probability of the texel
    const cv::Vec3f v = env.at<cv::Vec3f>(texel[j]);
    const double theta = (texel[j].y + 0.5) * dtheta, phi = (texel[j].x + 0.5) * dphi + rot;
    RenderLight l;
    l.kind = RenderLight::Kind::Directional;
    l.direction = {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
    // hits / N estimates P; each of the texel's hits carries L omega / (N P)
    const double scale = omega[j] * hits[j] / (double(samples) * P);
    l.intensity_rgb = Eigen::Vector3d(v[0], v[1], v[2]) * scale;
    if (l.intensity_rgb.maxCoeff() <= 0) continue;
    out.push_back(l);
  }
  return out;
}

cv::Mat renderLights(const RelightCache& cache, const std::vector<RenderLight>& lights) {
  cv::Mat sum(cache.size(), CV_32FC3, cv::Scalar::all(0)), one;
  for (const RenderLight& l : lights) {
    cache.render(l, one);
    sum += one;
  }
  return sum;
}

}  // namespace md::relight
