#pragma once
// Simulated samples: a height field (µm) on the camera's pixel grid, a material map and the
// materials (MERL SGD fits). Presets are modelled on the paper's subjects (docs/simulator.md).
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/sim/materials.hpp"
#include "core/util/json_util.hpp"

namespace md::sim {

struct SampleSpec {
  std::string preset;            // "coin", "banknote", "printout", "leather", "roughness-s1".."-s4", "flat"
  int size = 512;                // field size in pixels (square)
  unsigned long long seed = 1;
  double pixel_pitch_um = 0.62;  // on the sample
  int margin_px = 0;             // extra border generated around the field (for drift / blur)
  std::string material_override; // MERL name replacing every material of the preset ("" = none)
  // An object larger than one field (mosaics, docs/mosaic.md). 0: the object is the field, as
  // always. Else the object is object_px x object_px px (the preset's composition scaled to it, e.g.
  // the coin) and the sample is the window of it whose field top-left lies at origin_px in the
  // object's pixels (fractional allowed: heights resampled bicubically, materials nearest), plus
  // margin_px around it. The same (preset, seed, object_px, pitch) is the same object at any origin.
  int object_px = 0;
  cv::Point2d origin_px{0, 0};
  void validate() const;         // InputError for an unknown preset (lists the valid ones), bad size...
};

struct Sample {
  SampleSpec spec;
  cv::Mat height_um;     // CV_32F, (size + 2 margin)^2
  cv::Mat material_id;   // CV_8U, index into materials
  std::vector<Material> materials;
  // Optional sub-pixel geometry, where a pixel holds detail finer than itself (the chrome ball,
  // whose highlights are narrower than a pixel): subsample x subsample normals and materials per
  // pixel, and the renderer averages each such pixel over them (the camera's pixel aperture).
  // subsample 1 (the default): one normal per pixel, from the heights.
  int subsample = 1;
  cv::Mat sub_normals;   // CV_32FC3, (rows * subsample) x (cols * subsample), the convention of normals()
  cv::Mat sub_material;  // CV_8U, the same size
  // Optional, CV_8U, the same size: 1 where a sub-sample takes no cast shadow (a convex body's own
  // surface, whose self-shadowing is attached only); empty: cast shadows of the pixel apply to all.
  cv::Mat sub_unshadowed;
  // An optional sphere resting on the stage (the chrome ball, centre on the padded grid, radius in
  // µm): when set, the stage's cast shadows are the sphere's, traced per pixel and light, instead of
  // the horizon sweep over the heights (which stand for the top hemisphere only, as if it stood on
  // a wall, and leave the stage under its overhang lit). radius_um 0: none.
  struct Sphere { double cx_px = 0, cy_px = 0, radius_um = 0; } sphere;
  // The field (without margin) inside the padded arrays.
  cv::Rect field() const { return {spec.margin_px, spec.margin_px, spec.size, spec.size}; }
  // Unit normals (CV_32FC3: x right, y up in the image, z toward the camera) from central
  // differences of height_um at the pixel pitch (one-sided at the borders), of the padded grid.
  cv::Mat normals() const;
  // Statistics over the field: Ra (mean |h - mean|), Rq, min, max.
  struct Stats { double ra_um = 0, rq_um = 0, min_um = 0, max_um = 0; };
  Stats stats() const;
  Json toJson() const;  // sample.json: preset, seed, size, pitch, Ra_um, relief range, materials by name
};

// The presets' names, in display order, and a one-line description of each.
const std::vector<std::string>& presetNames();
std::string presetDescription(const std::string& preset);
// Target Ra (µm) of "roughness-sN"; 0 for other presets.
double presetTargetRa_um(const std::string& preset);

// Builds the sample deterministically from (preset, size, seed, margin, pitch): std::mt19937_64 seeded
// with the seed; the same spec gives the same sample bit for bit on one platform.
Sample makeSample(const SampleSpec& spec);
inline Sample makeSample(const std::string& preset, int size, unsigned long long seed) {
  SampleSpec s;
  s.preset = preset;
  s.size = size;
  s.seed = seed;
  return makeSample(s);
}

// A larger object (spec.object_px > 0): the whole object as one Sample of object_px x object_px
// (spec.size, margin_px and origin_px are ignored), its ground truth; a window of it at any origin
// (makeSample) is resampled from exactly these heights and materials. Objects are generated over
// objectPadPx(object_px) more pixels on every side, so windows near the border (their margins, a
// stage error) see the preset continued; beyond that the border values repeat.
Sample makeObject(const SampleSpec& spec);
int objectPadPx(int object_px);

// Normals from a height field (µm) at `pitch_um` (central differences, one-sided at the borders).
cv::Mat normalsFromHeight(const cv::Mat& height_um, double pitch_um);

}  // namespace md::sim
