#include "core/normals/ps.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/height/height.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::normals {

void PsOptions::validate() const {
  auto bad = [](const char* f, const std::string& r) { throw InputError("photometric stereo options", f, r); };
  if (!(dark_fraction >= 0 && dark_fraction < 0.9)) bad("dark_fraction", "must be in [0, 0.9)");
  if (!(bright_fraction >= 0 && bright_fraction < 0.9)) bad("bright_fraction", "must be in [0, 0.9)");
  if (dark_fraction + bright_fraction >= 0.95) bad("dark_fraction", "dark + bright fractions leave no lights");
  if (refits < 0 || refits > 50) bad("refits", "must be in 0..50");
  if (!(outlier_scale > 0)) bad("outlier_scale", "must be positive");
  if (min_lights < 3) bad("min_lights", "at least 3 lights are needed");
  if (near_field_passes < 1 || near_field_passes > 5) bad("near_field_passes", "must be in 1..5");
  if (tile_rows < 1) bad("tile_rows", "must be positive");
  if (!(glossy_residual >= 0)) bad("glossy_residual", "must be >= 0 (0: off)");
}

bool specularNormal(const Eigen::VectorXf& values, const Eigen::Matrix3Xf& s, Eigen::Vector3f& n) {
  const Eigen::Vector3f view(0, 0, 1);
  const Eigen::Index K = values.size();
  float peak = 0;
  std::vector<float> rel(static_cast<size_t>(K), 0.f);
  for (Eigen::Index k = 0; k < K; ++k) {
    const float p = s.col(k).norm();
    if (std::isfinite(values[k]) && p > 0) rel[static_cast<size_t>(k)] = values[k] / p;
    peak = std::max(peak, rel[static_cast<size_t>(k)]);
  }
  if (!(peak > 0)) return false;
  // the bright lights: above half the peak, and at least the three brightest (a sharp lobe between
  // sparse lights)
  std::vector<float> sorted(rel);
  std::sort(sorted.begin(), sorted.end(), std::greater<float>());
  const float level = sorted.size() >= 3 ? std::min(0.5f * peak, 0.5f * sorted[2]) : 0.5f * peak;
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  int bright = 0;
  std::vector<Eigen::Vector3f> h(static_cast<size_t>(K));
  for (Eigen::Index k = 0; k < K; ++k) {
    h[static_cast<size_t>(k)] = (s.col(k).normalized() + view).normalized();
    if (rel[static_cast<size_t>(k)] <= level) continue;
    sum += (rel[static_cast<size_t>(k)] - level) * h[static_cast<size_t>(k)];
    ++bright;
  }
  if (bright < 3 || !(sum.norm() > 0)) return false;
  n = sum.normalized();
  // Refinement: log brightness ~ quadratic in the half-vectors' slopes (x, y) = (h_x, h_y) / h_z
  // around the mean, over the lights above a tenth of the peak.
  const Eigen::Vector2f c0(n.x() / n.z(), n.y() / n.z());
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> y = Eigen::Matrix<double, 6, 1>::Zero();
  float spread = 0;  // the bright lights' largest slope distance from the mean
  int used = 0;
  for (Eigen::Index k = 0; k < K; ++k) {
    const float r = rel[static_cast<size_t>(k)];
    if (r <= 0.1f * peak) continue;
    const Eigen::Vector3f& hk = h[static_cast<size_t>(k)];
    const double x = hk.x() / hk.z() - c0.x(), yy = hk.y() / hk.z() - c0.y();
    if (r > level) spread = std::max(spread, float(std::hypot(x, yy)));
    Eigen::Matrix<double, 6, 1> f;
    f << 1, x, yy, x * x, x * yy, yy * yy;
    const double w = r / peak;  // the brighter, the closer to the lobe's centre and the less noisy
    A += w * f * f.transpose();
    y += w * f * std::log(double(r) / peak);
    ++used;
  }
  if (used < 8) return true;
  const Eigen::Matrix<double, 6, 1> q = A.ldlt().solve(y);
  if (!q.allFinite()) return true;
  Eigen::Matrix2d H;
  H << 2 * q[3], q[4], q[4], 2 * q[5];
  if (!(H.determinant() > 0 && H(0, 0) < 0)) return true;  // not concave: no peak
  const Eigen::Vector2d d = H.ldlt().solve(-Eigen::Vector2d(q[1], q[2]));
  if (!d.allFinite() || d.norm() > spread) return true;
  const Eigen::Vector3f hp(float(c0.x() + d.x()), float(c0.y() + d.y()), 1.f);
  n = hp.normalized();
  return true;
}

namespace {
constexpr double kMaxStrayTilt = 15.0 * 3.14159265358979323846 / 180.0;  // radians

// Least squares of b on the lights in `used`; with t also the stray amplitude a, kept only when it
// is positive and leaves a sound normal (below), else a = 0.
bool fitSubset(const Eigen::VectorXf& v, const Eigen::Matrix3Xf& s, const std::vector<uint8_t>& used,
               const Eigen::VectorXf* t, Eigen::Vector3f& b, float& a) {
  const int m = t ? 4 : 3;
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Vector4d y = Eigen::Vector4d::Zero();
  int n = 0;
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    if (!used[static_cast<size_t>(k)]) continue;
    Eigen::Vector4d sk(s(0, k), s(1, k), s(2, k), t ? double((*t)[k]) : 0.0);
    A += sk * sk.transpose();
    y += sk * static_cast<double>(v[k]);
    ++n;
  }
  if (n < m) return false;
  auto solve = [&](int dim, Eigen::Vector4d& x) {
    x.setZero();
    auto run = [&](const auto& ldlt, auto rhs) {
      if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff())) return false;
      x.head(rhs.size()) = ldlt.solve(rhs);
      return x.allFinite();
    };
    if (dim == 3) return run(Eigen::LDLT<Eigen::Matrix3d>(A.topLeftCorner<3, 3>()), Eigen::Vector3d(y.head<3>()));
    return run(Eigen::LDLT<Eigen::Matrix4d>(A), Eigen::Vector4d(y));
  };
  Eigen::Vector4d x, x3;
  if (!solve(3, x3)) return false;
  x = x3;
  if (m == 4) {
    // The stray column is close to the z column (both follow cos(theta)): a solution that puts
    // the light into the stray term at the cost of a normal facing away, or one that tilts the
    // normal far from the plain fit (the stray light only pulls slopes toward the zenith by a few
    // degrees), is ill-conditioned and the plain fit is kept.
    Eigen::Vector4d x4;
    if (solve(4, x4) && x4[3] > 0 && x4[2] > 0) {
      const double c = x4.head<3>().normalized().dot(x3.head<3>().normalized());
      if (c > std::cos(kMaxStrayTilt)) x = x4;
    }
  }
  b = x.head<3>().cast<float>();
  a = float(x[3]);
  return b.allFinite();
}
}  // namespace

bool solvePixelLambertian(const Eigen::VectorXf& values, const Eigen::Matrix3Xf& s, const PsOptions& opt,
                          Eigen::Vector3f& b, std::vector<uint8_t>& used, const Eigen::VectorXf* t, float* aOut) {
  const Eigen::Index K = values.size();
  used.assign(static_cast<size_t>(K), 0);
  float a = 0;
  auto pred = [&](Eigen::Index k, const Eigen::Vector3f& bb, float aa) { return s.col(k).dot(bb) + (t ? aa * (*t)[k] : 0.f); };
  // Brightness relative to each light's strength ranks shadows and highlights fairly.
  std::vector<std::pair<float, int>> rel;
  rel.reserve(static_cast<size_t>(K));
  for (Eigen::Index k = 0; k < K; ++k) {
    const float p = s.col(k).norm();
    if (std::isfinite(values[k]) && p > 0) rel.emplace_back(values[k] / p, static_cast<int>(k));
  }
  if (static_cast<int>(rel.size()) < opt.min_lights) return false;
  std::sort(rel.begin(), rel.end());
  const size_t n = rel.size();
  size_t lo = static_cast<size_t>(std::floor(opt.dark_fraction * static_cast<double>(n)));
  size_t hi = n - static_cast<size_t>(std::floor(opt.bright_fraction * static_cast<double>(n)));
  if (hi <= lo + 3) { lo = 0; hi = n; }
  for (size_t i = lo; i < hi; ++i) used[static_cast<size_t>(rel[i].second)] = 1;
  if (!fitSubset(values, s, used, t, b, a)) return false;

  std::vector<float> res;
  std::vector<uint8_t> next(static_cast<size_t>(K));
  for (int it = 0; it < opt.refits; ++it) {
    // Robust residual scale over the current set.
    res.clear();
    double meanAbs = 0;
    for (Eigen::Index k = 0; k < K; ++k)
      if (used[static_cast<size_t>(k)]) {
        res.push_back(std::abs(values[k] - pred(k, b, a)));
        meanAbs += std::abs(values[k]);
      }
    meanAbs /= static_cast<double>(res.size());
    std::nth_element(res.begin(), res.begin() + static_cast<long>(res.size() / 2), res.end());
    const float bn = b.norm();
    // The floor keeps noiseless data from rejecting lights for rounding-level residuals.
    const float sigma = std::max(1.4826f * res[res.size() / 2], static_cast<float>(1e-3 * meanAbs) + 1e-30f);
    int count = 0;
    for (Eigen::Index k = 0; k < K; ++k) {
      const float direct = s.col(k).dot(b);
      const bool lit = direct > 0.05f * bn * s.col(k).norm();  // attached shadow (or grazing) excluded
      const bool ok = std::isfinite(values[k]) && lit && std::abs(values[k] - pred(k, b, a)) <= opt.outlier_scale * sigma;
      next[static_cast<size_t>(k)] = ok ? 1 : 0;
      count += ok;
    }
    if (count < opt.min_lights) break;  // keep the previous set
    if (next == used) break;
    Eigen::Vector3f nb;
    float na = 0;
    if (!fitSubset(values, s, next, t, nb, na)) break;
    used = next;
    b = nb;
    a = na;
  }
  int count = 0;
  for (auto u : used) count += u;
  if (aOut) *aOut = a;
  return count >= opt.min_lights && b.norm() > 0;
}

PsResult photometricStereo(const Rig& rig, const std::vector<int>& leds, const std::vector<std::string>& conditions,
                           const ImageReader& read, cv::Size size, const PsOptions& opt, const cv::Mat& height_um,
                           const ProgressFn& progress, const CancelToken* cancel) {
  opt.validate();
  if (leds.size() != conditions.size()) throw InputError("photometric stereo", "conditions", "one LED per condition expected");
  if (static_cast<int>(leds.size()) < opt.min_lights)
    throw InputError("photometric stereo", "conditions", "needs at least " + std::to_string(opt.min_lights) +
                                                            " point-light images, found " + std::to_string(leds.size()));
  for (size_t i = 0; i < leds.size(); ++i)
    if (leds[i] < 0 || static_cast<size_t>(leds[i]) >= rig.lights.size())
      throw InputError("photometric stereo", conditions[i], "LED index " + std::to_string(leds[i]) + " is not in the rig");
  if (!height_um.empty() && (height_um.size() != size || height_um.type() != CV_32FC1))
    throw InputError("photometric stereo", "height_um", "must be CV_32FC1 of the image size");
  const int K = static_cast<int>(leds.size());
  std::vector<double> power(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) power[static_cast<size_t>(k)] = ledPower(rig.lights[static_cast<size_t>(leds[static_cast<size_t>(k)])]);

  PsResult out;
  cv::Mat heights = height_um;
  const int passes = rig.light_model == LightModel::Point ? opt.near_field_passes : 1;
  // Keep the tile's images under ~256 MB.
  const double bytesPerRow = double(K) * size.width * 3 * sizeof(float);
  const int tileRows = std::max(1, std::min(opt.tile_rows, static_cast<int>(256e6 / bytesPerRow)));
  for (int pass = 0; pass < passes; ++pass) {
    out.normals.create(size, CV_32FC3);
    out.albedo.create(size, CV_32FC3);
    out.lights_used.create(size, CV_16U);
    out.residual.create(size, CV_32F);
    std::atomic<long long> failed{0}, glossy{0};
    const auto tiles = rowTiles(size.height, tileRows);
    for (size_t t = 0; t < tiles.size(); ++t) {
      if (cancel) cancel->check();
      const cv::Range rows = tiles[t];
      const cv::Rect roi(0, rows.start, size.width, rows.size());
      std::vector<cv::Mat> rgb(static_cast<size_t>(K));
      for (int k = 0; k < K; ++k) {
        rgb[static_cast<size_t>(k)] = read(conditions[static_cast<size_t>(k)], roi);
        const cv::Mat& m = rgb[static_cast<size_t>(k)];
        if (m.size() != roi.size() || m.type() != CV_32FC3)
          throw InputError(conditions[static_cast<size_t>(k)], "", "image part has the wrong size or type");
      }
      cv::parallel_for_(cv::Range(rows.start, rows.end), [&](const cv::Range& rr) {
        Eigen::VectorXf v(K), tv(K);
        Eigen::Matrix3Xf s(3, K);
        std::vector<uint8_t> used;
        const bool stray = opt.stray_light && rig.light_model == LightModel::Point;
        for (int r = rr.start; r < rr.end; ++r) {
          const int lr = r - rows.start;
          for (int c = 0; c < size.width; ++c) {
            const double h = heights.empty() ? 0.0 : heights.at<float>(r, c);
            const Eigen::Vector3d x = rig.pixelPosition_mm(c, r, h);
            for (int k = 0; k < K; ++k) {
              const size_t li = static_cast<size_t>(leds[static_cast<size_t>(k)]);
              s.col(k) = (rig.lightDirection(li, x) * (power[static_cast<size_t>(k)] * rig.falloff(li, x))).cast<float>();
              if (stray) tv[k] = float(power[static_cast<size_t>(k)] * rig.strayIrradiance(li, x, opt.stray_zenith, opt.stray_grazing));
              const cv::Vec3f px = rgb[static_cast<size_t>(k)].at<cv::Vec3f>(lr, c);
              v[k] = (px[0] + px[1] + px[2]) * (1.f / 3.f);
            }
            Eigen::Vector3f b;
            cv::Vec3f nOut(0, 0, 1), aOut(0, 0, 0);
            int nUsed = 0;
            float relRes = 1;
            float strayAmp = 0;
            if (solvePixelLambertian(v, s, opt, b, used, stray ? &tv : nullptr, &strayAmp)) {
              const Eigen::Vector3f n = b.normalized();
              nOut = cv::Vec3f(n.x(), n.y(), n.z());
              // Per-channel albedo with the normal fixed: rho_c = sum I'_c (s.n) / sum (s.n)^2, I' the
              // observation less the stray light in the channel's share of the grey fit.
              double den = 0, num[3] = {0, 0, 0}, bright[3] = {0, 0, 0}, grey = 0, rr = 0, tsn = 0;
              for (int k = 0; k < K; ++k) {
                if (!used[static_cast<size_t>(k)]) continue;
                const double sn = s.col(k).dot(n);
                const cv::Vec3f px = rgb[static_cast<size_t>(k)].at<cv::Vec3f>(lr, c);
                den += sn * sn;
                for (int ch = 0; ch < 3; ++ch) num[ch] += px[ch] * sn, bright[ch] += px[ch];
                grey += v[k];
                if (stray) tsn += tv[k] * sn;
                const double e = v[k] - (s.col(k).dot(b) + (stray ? strayAmp * tv[k] : 0.f));
                rr += e * e;
                ++nUsed;
              }
              // the fit's relative residual: RMS over the lights used / their mean value
              if (nUsed > 0 && grey > 0) relRes = float(std::sqrt(rr / nUsed) / (grey / nUsed));
              if (stray && strayAmp > 0 && grey > 0)
                for (int ch = 0; ch < 3; ++ch) num[ch] -= strayAmp * (bright[ch] / grey) * tsn;
              if (den > 0) aOut = cv::Vec3f(float(num[0] / den), float(num[1] / den), float(num[2] / den));
              Eigen::Vector3f ns;
              if (opt.glossy_residual > 0 && relRes > opt.glossy_residual && specularNormal(v, s, ns)) {
                nOut = cv::Vec3f(ns.x(), ns.y(), ns.z());
                glossy.fetch_add(1);
              }
            } else {
              failed.fetch_add(1);
            }
            out.normals.at<cv::Vec3f>(r, c) = nOut;
            out.albedo.at<cv::Vec3f>(r, c) = aOut;
            out.lights_used.at<uint16_t>(r, c) = static_cast<uint16_t>(nUsed);
            out.residual.at<float>(r, c) = relRes;
          }
        }
      });
      if (progress)
        progress((pass + (t + 1.0) / tiles.size()) / passes,
                 "photometric stereo: rows " + std::to_string(rows.end) + " of " + std::to_string(size.height));
    }
    out.failed = failed.load();
    out.glossy = glossy.load();
    if (pass + 1 < passes) {
      // Near field: the pixels' true positions are off the stage plane by their heights.
      height::IntegrateOptions io;
      io.pitch_um = rig.camera.pixel_pitch_um;
      heights = height::integrateNormals(out.normals, io);
    }
  }
  if (out.failed > 0)
    log::warning("normals", std::to_string(out.failed) + " pixels had too few usable lights (normal set to +z, albedo 0)");
  return out;
}

}  // namespace md::normals
