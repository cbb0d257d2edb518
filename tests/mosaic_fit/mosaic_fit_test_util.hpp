#pragma once
// The mosaic fit tests' data: three tiles rendered from one set of three known bases, each tile with
// two of them (so every material is in two tiles), its own weight map and its own normals.
#include <cmath>
#include <memory>
#include <vector>

#include "core/svbrdf/fit.hpp"
#include "svbrdf/svbrdf_test_util.hpp"

namespace md::svbrdf::testing {
constexpr int kSize = 32;  // one tile
constexpr int kTiles = 3;

inline std::vector<Basis> threeBases() {
  std::vector<Basis> b = twoBases();
  Basis c = makeBeckmannBasis({0.3, 0.5, 0.25}, 0.5, 0.22, {1.0, 0.85, 0.6});
  c.name = "C";
  b.push_back(c);
  return b;
}

// Tile t holds materials t and (t + 1) % 3: the first in a disc, the second around it (its own
// layout per tile: the disc's centre and radius move).
inline cv::Mat tileWeights(int t) {
  cv::Mat w(kSize, kSize, CV_32FC3, cv::Scalar::all(0));
  const double cx = 11 + 5 * t, cy = 19 - 4 * t, rad = 8 + 2 * t;
  for (int r = 0; r < kSize; ++r)
    for (int c = 0; c < kSize; ++c) {
      const bool in = std::hypot(c - cx, r - cy) < rad;
      w.ptr<float>(r, c)[in ? t : (t + 1) % 3] = 1.0f;
    }
  return w;
}

// Smooth bumps of a period and phase of the tile's own.
inline cv::Mat tileNormals(int t) {
  cv::Mat n(kSize, kSize, CV_32FC3);
  const double P = 13.0 + 4 * t, A = 0.3, ph = 0.7 * t;
  for (int r = 0; r < kSize; ++r)
    for (int c = 0; c < kSize; ++c) {
      const double x = 2 * M_PI * c / P + ph, y = 2 * M_PI * r / P;
      const cv::Vec3f v(float(-A * std::cos(x) * std::sin(y)), float(A * std::sin(x) * std::cos(y)), 1.0f);
      n.at<cv::Vec3f>(r, c) = v / float(cv::norm(v));
    }
  return n;
}

// The dome's lights, every other one (the tests' time is in the lights).
inline Rig tileRig() {
  Rig r = smallRig(kSize);
  std::vector<Light> half;
  for (size_t l = 0; l < r.lights.size(); l += 2) half.push_back(r.lights[l]);
  r.lights = half;
  return r;
}

struct TileSet {
  Rig rig = tileRig();
  std::vector<Basis> truth = threeBases();
  std::vector<cv::Mat> w, n, start;  // per tile: true weights, true normals, start normals
  std::vector<std::unique_ptr<ObservationSource>> tiles;
  std::unique_ptr<ObservationSource> stacked;
  cv::Mat stackedStart;
  TileSet() {
    std::vector<const ObservationSource*> parts;
    for (int t = 0; t < kTiles; ++t) {
      w.push_back(tileWeights(t));
      n.push_back(tileNormals(t));
      start.push_back(perturbNormals(n.back(), 2.0, 11u + unsigned(t)));
      tiles.push_back(makeSyntheticSource(rig, truth, w.back(), n.back(), 0.01, 7 + t));
      parts.push_back(tiles.back().get());
    }
    stacked = makeStackedSource(parts);
    cv::vconcat(start, stackedStart);
  }
};

inline const TileSet& tileSet() {
  static const TileSet m;
  return m;
}

inline FitOptions quickOptions(int K) {
  FitOptions o;
  o.K = K;
  o.max_iterations = 3;
  o.tile_px = 16;
  o.threads = 2;
  o.basis_sample_pixels = 1000;
  o.cv_sample_pixels = 400;
  o.stray_light_auto = false;
  return o;
}

// The fit of the stacked tiles; `fast`: the options of the distribution tests (two iterations, one
// thread per process: they compare results to the bit, not with the truth).
inline FitResult fitJoint(bool fast = false, const Reducer* reducer = nullptr, std::vector<char> owned = {}) {
  const TileSet& m = tileSet();
  FitInput in;
  in.source = m.stacked.get();
  in.rig = &m.rig;
  in.initial_normals = m.stackedStart;
  in.part_rows = kSize;
  in.reducer = reducer;
  in.parts_owned = std::move(owned);
  FitOptions o = quickOptions(3);
  if (fast) {
    o.max_iterations = 2;
    o.threads = 1;
    o.basis_sample_pixels = 600;
    o.cv_sample_pixels = 300;
  }
  return fitSvbrdf(in, o);
}

}  // namespace md::svbrdf::testing
