#pragma once
// The calibration targets as simulated samples (docs/simulator.md, "Calibration targets"), made by
// makeSample for the presets chrome-ball, white-target, colorchecker and slanted-edge. Each fills
// the sample's height field (µm), material map and materials on the padded grid (n × n, the field
// of `size` pixels at offset `margin`).
#include <random>

#include "core/sim/sample.hpp"

namespace md::sim {

struct TargetGrid {
  int n = 0, margin = 0, size = 0;
  double pitch_um = 0.62;
};

// A Lambertian material (no specular lobe) of the given linear-sRGB albedo.
Material lambertianMaterial(const std::string& name, double r, double g, double b);

// A polished chrome ball resting on a matte black stage: a sphere of radius 0.38 of the field,
// centred within a few pixels of the field centre (from the seed). Materials: 0 black stage,
// 1 chrome (MERL "chrome").
void makeChromeBall(Sample& s, const TargetGrid& g, std::mt19937_64& rng);
// The ball's geometry as makeChromeBall draws it (padded-grid pixels and µm), for tests and the truth.
struct BallTruth { double cx_px = 0, cy_px = 0, radius_px = 0, radius_um = 0; };
BallTruth chromeBallTruth(const SampleSpec& spec);

// Re-samples the chrome ball's sub-pixel normals as a camera looking along `view_stage` (the
// camera's axis in the stage frame, from a tilted stage) sees it: each sub-sample's ray meets the
// whole sphere, so its outline is the sphere's silhouette and every highlight sits where that camera
// sees it. The images then need no view shear (at the stage's height, z = 0, the camera's pixel is
// the stage's). False (nothing changed) for a sample that is not the chrome ball or a view along z.
bool castChromeBallForView(Sample& s, const Eigen::Vector3d& view_stage);

// A flat diffuse white target (spectrally flat albedo 0.8, a faint texture of ±0.5 %).
void makeWhiteTarget(Sample& s, const TargetGrid& g, std::mt19937_64& rng);
// The ColorChecker Classic: 6 × 4 flat Lambertian patches (the reference L*a*b* in linear sRGB,
// clipped to [0, 1] where a patch lies outside the sRGB gamut) on a black frame.
void makeColorChecker(Sample& s, const TargetGrid& g, std::mt19937_64& rng);
// The field cell (col, row, width, height on the padded grid) of ColorChecker patch i (0..23).
cv::Rect colorCheckerPatchRect(const SampleSpec& spec, int i);
// A flat, etched slanted edge: chrome-on-glass style bright (0.8) and dark (0.04) halves, the edge
// through the field centre at 4 .. 6° from vertical (sign and angle from the seed). Pixels along the
// edge hold their area's coverage (17 mixed materials): the camera's pixel aperture.
void makeSlantedEdge(Sample& s, const TargetGrid& g, std::mt19937_64& rng);
// The edge's angle from vertical (degrees) as makeSlantedEdge draws it.
double slantedEdgeAngleDeg(const SampleSpec& spec);

}  // namespace md::sim
