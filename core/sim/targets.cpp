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
  for (int r = 0; r < g.n; ++r)
    for (int c = 0; c < g.n; ++c) {
      const double dx = (c - b.cx_px) * g.pitch_um, dy = (r - b.cy_px) * g.pitch_um;
      const double d2 = dx * dx + dy * dy, R2 = b.radius_um * b.radius_um;
      if (d2 < R2) {
        s.height_um.at<float>(r, c) = float(b.radius_um + std::sqrt(R2 - d2));
        s.material_id.at<uint8_t>(r, c) = 1;
      }
    }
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
