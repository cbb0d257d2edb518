#include "core/sim/targets.hpp"

#include <algorithm>
#include <cmath>

#include "core/color/colour.hpp"

namespace md::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
// A small deterministic draw from the seed alone (not the sample's stream), so the targets' truth
// (ball centre, edge angle) can be recomputed from the spec.
double seedUniform(unsigned long long seed, unsigned salt) {
  unsigned long long z = seed * 0x9E3779B97F4A7C15ull + salt * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return (double(z >> 11) + 0.5) / 9007199254740992.0;
}
}  // namespace

Material lambertianMaterial(const std::string& name, double r, double g, double b) {
  Material m;
  m.name = name;
  const double a[3] = {r, g, b};
  for (int k = 0; k < 3; ++k) {
    SgdChannel& c = m.rgb[size_t(k)];
    c.rhoD = a[k];
    c.rhoS = 0;
    c.alpha = 1;
    c.p = 1;
    c.f0 = 1;
    c.f1 = 0;
    c.kap = 0;
  }
  return m;
}

BallTruth chromeBallTruth(const SampleSpec& spec) {
  BallTruth t;
  t.radius_px = 0.38 * spec.size;
  t.radius_um = t.radius_px * spec.pixel_pitch_um;
  const double c = spec.margin_px + (spec.size - 1) * 0.5;
  t.cx_px = c + (seedUniform(spec.seed, 1) - 0.5) * 0.06 * spec.size;
  t.cy_px = c + (seedUniform(spec.seed, 2) - 0.5) * 0.06 * spec.size;
  return t;
}

void makeChromeBall(Sample& s, const TargetGrid& g, std::mt19937_64&) {
  s.materials = {lambertianMaterial("matte-black", 0.02, 0.02, 0.02), merlMaterial("chrome")};
  const BallTruth b = chromeBallTruth(s.spec);
  s.height_um = cv::Mat(g.n, g.n, CV_32F, cv::Scalar(0));
  s.material_id = cv::Mat(g.n, g.n, CV_8U, cv::Scalar(0));
  const double R2 = b.radius_um * b.radius_um;
  for (int r = 0; r < g.n; ++r)
    for (int c = 0; c < g.n; ++c) {
      const double dx = (c - b.cx_px) * g.pitch_um, dy = (r - b.cy_px) * g.pitch_um;
      const double d2 = dx * dx + dy * dy;
      if (d2 < R2) {
        s.height_um.at<float>(r, c) = float(b.radius_um + std::sqrt(R2 - d2));
        s.material_id.at<uint8_t>(r, c) = 1;
      }
    }
  // The ball's normal turns by 1/R rad across a pixel (0.6 deg at R = 97 px), wider than chrome's
  // lobe: sample each pixel so that neighbouring sub-samples differ by at most about 0.08 deg, so a
  // highlight's flux and centroid do not depend on where the specular point falls in its pixel.
  s.sphere = {b.cx_px, b.cy_px, b.radius_um};
  const double per_px_deg = 180.0 / (kPi * b.radius_px);
  s.subsample = std::clamp(int(std::ceil(per_px_deg / 0.08)), 2, 16);
  const int S = s.subsample;
  s.sub_normals = cv::Mat(g.n * S, g.n * S, CV_32FC3, cv::Scalar(0, 0, 1));
  s.sub_material = cv::Mat(g.n * S, g.n * S, CV_8U, cv::Scalar(0));
  s.sub_unshadowed = cv::Mat(g.n * S, g.n * S, CV_8U, cv::Scalar(0));  // the ball's own surface: attached shadows only
  for (int r = 0; r < g.n * S; ++r)
    for (int c = 0; c < g.n * S; ++c) {
      // Sub-sample centres: pixel (c, r) spans [c - 0.5, c + 0.5) about its centre.
      const double x = (c + 0.5) / S - 0.5, y = (r + 0.5) / S - 0.5;
      const double dx = (x - b.cx_px) * g.pitch_um, dy = (y - b.cy_px) * g.pitch_um;
      const double d2 = dx * dx + dy * dy;
      if (d2 >= R2) continue;
      const double dz = std::sqrt(R2 - d2);
      // x right, y up in the image (rows grow toward -y), z toward the camera.
      s.sub_normals.at<cv::Vec3f>(r, c) = cv::Vec3f(float(dx / b.radius_um), float(-dy / b.radius_um), float(dz / b.radius_um));
      s.sub_material.at<uint8_t>(r, c) = 1;
      s.sub_unshadowed.at<uint8_t>(r, c) = 1;
    }
}

bool castChromeBallForView(Sample& s, const Eigen::Vector3d& view_stage) {
  const Eigen::Vector3d v = view_stage.normalized();
  if (s.spec.preset != "chrome-ball" || s.subsample < 2 || (std::abs(v.x()) < 1e-12 && std::abs(v.y()) < 1e-12))
    return false;
  BallTruth b = chromeBallTruth(s.spec);
  const double pitch = s.spec.pixel_pitch_um, R = b.radius_um;
  // A ray through pixel position (x, y) of the grid (at z = 0) rises along the view: at height z
  // (µm) it is at (x + z ax / pitch, y + z ay / pitch), columns along +x and rows along -y.
  const double ax = v.x() / v.z(), ay = -v.y() / v.z();
  const int S = s.subsample, n = s.sub_normals.rows;
  s.sub_normals.setTo(cv::Scalar(0, 0, 1));
  s.sub_material.setTo(cv::Scalar(0));
  s.sub_unshadowed.setTo(cv::Scalar(0));
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double x = (c + 0.5) / S - 0.5, y = (r + 0.5) / S - 0.5;
      const double a = (x - b.cx_px) * pitch, bb = (y - b.cy_px) * pitch;
      // |(a + z ax, bb + z ay, z - R)|^2 = R^2: the highest root is where the camera's ray meets the ball.
      const double qa = ax * ax + ay * ay + 1.0, qb = 2.0 * (a * ax + bb * ay - R), qc = a * a + bb * bb;
      const double disc = qb * qb - 4.0 * qa * qc;
      if (disc < 0) continue;
      const double z = (-qb + std::sqrt(disc)) / (2.0 * qa);
      const double dx = a + z * ax, dy = bb + z * ay, dz = z - R;
      s.sub_normals.at<cv::Vec3f>(r, c) = cv::Vec3f(float(dx / R), float(-dy / R), float(dz / R));
      s.sub_material.at<uint8_t>(r, c) = 1;
      s.sub_unshadowed.at<uint8_t>(r, c) = 1;
    }
  return true;
}

void makeWhiteTarget(Sample& s, const TargetGrid& g, std::mt19937_64& rng) {
  s.materials = {lambertianMaterial("white-target", 0.8, 0.8, 0.8)};
  s.height_um = cv::Mat(g.n, g.n, CV_32F, cv::Scalar(0));
  s.material_id = cv::Mat(g.n, g.n, CV_8U, cv::Scalar(0));
  (void)rng;
}

cv::Rect colorCheckerPatchRect(const SampleSpec& spec, int i) {
  // 6 columns x 4 rows over the field, each cell with a black gap of 1/6 of its pitch around the patch.
  const double cw = spec.size / 6.0, ch = spec.size / 6.0;  // square cells; the chart fills 4/6 of the height
  const double y0 = spec.size / 6.0;
  const int col = i % 6, row = i / 6;
  const double gap = cw / 6.0;
  const int x = spec.margin_px + int(std::lround(col * cw + gap)), y = spec.margin_px + int(std::lround(y0 + row * ch + gap));
  const int w = int(std::lround(cw - 2 * gap)), h = int(std::lround(ch - 2 * gap));
  return {x, y, w, h};
}

void makeColorChecker(Sample& s, const TargetGrid& g, std::mt19937_64&) {
  s.materials = {lambertianMaterial("chart-black", 0.03, 0.03, 0.03)};
  s.height_um = cv::Mat(g.n, g.n, CV_32F, cv::Scalar(0));
  s.material_id = cv::Mat(g.n, g.n, CV_8U, cv::Scalar(0));
  const auto& chart = color::colorChecker24();
  for (int i = 0; i < 24; ++i) {
    const Eigen::Vector3d rgb = color::labD50ToLinearSrgb(chart[size_t(i)].lab).cwiseMax(0.0).cwiseMin(1.0);
    s.materials.push_back(lambertianMaterial(std::string("patch-") + std::to_string(i + 1), rgb[0], rgb[1], rgb[2]));
    const cv::Rect r = colorCheckerPatchRect(s.spec, i) & cv::Rect(0, 0, g.n, g.n);
    s.material_id(r).setTo(uint8_t(i + 1));
  }
}

double slantedEdgeAngleDeg(const SampleSpec& spec) {
  const double mag = 4.0 + 2.0 * seedUniform(spec.seed, 3);
  return seedUniform(spec.seed, 4) < 0.5 ? -mag : mag;
}

void makeSlantedEdge(Sample& s, const TargetGrid& g, std::mt19937_64&) {
  // Materials 0..16: the dark and bright albedos mixed in sixteenths, so that each pixel holds its
  // area's coverage of the edge (the camera's pixel aperture; Lambertian radiance mixes linearly).
  constexpr int kLevels = 16;
  constexpr double dark = 0.04, bright = 0.8;
  s.materials.clear();
  for (int k = 0; k <= kLevels; ++k) {
    const double a = dark + (bright - dark) * k / double(kLevels);
    s.materials.push_back(lambertianMaterial(k == 0 ? "edge-dark" : k == kLevels ? "edge-bright" : "edge-mix-" + std::to_string(k), a, a, a));
  }
  s.height_um = cv::Mat(g.n, g.n, CV_32F, cv::Scalar(0));
  s.material_id = cv::Mat(g.n, g.n, CV_8U, cv::Scalar(0));
  const double ang = slantedEdgeAngleDeg(s.spec) * kPi / 180.0;
  const double c0 = g.margin + (g.size - 1) * 0.5;
  // Right of the line through the centre at angle `ang` from vertical is bright; coverage from
  // 16 x 16 sub-samples per pixel.
  constexpr int S = 16;
  const double nx = std::cos(ang), ny = std::sin(ang);
  for (int r = 0; r < g.n; ++r)
    for (int c = 0; c < g.n; ++c) {
      int in = 0;
      for (int sy = 0; sy < S; ++sy)
        for (int sx = 0; sx < S; ++sx) {
          const double x = c + (sx + 0.5) / S - 0.5 - c0, y = r + (sy + 0.5) / S - 0.5 - c0;
          if (x * nx + y * ny > 0) ++in;
        }
      s.material_id.at<uint8_t>(r, c) = uint8_t(std::lround(double(in) * kLevels / (S * S)));
    }
}

}  // namespace md::sim
