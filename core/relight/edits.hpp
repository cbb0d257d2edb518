#pragma once
// Material edits of a fitted SVBRDF as operations (paper Fig. 16), read from an edit file
// (format in docs/evaluation.md, "Edit files"):
//
//   {"edits": [
//     {"op": "basis", "index": 0, "diffuse_rgb": [0.6, 0.2, 0.1], "specular": 0.3,
//      "specular_scale": 2.0, "fresnel_rgb": [1, 0.8, 0.5], "ndf_theta_scale": 1.5, "ndf_shift_deg": 2},
//     {"op": "swap_bases", "a": 0, "b": 1},
//     {"op": "replace_basis", "index": 1, "from": "other/results/svbrdf/bases.json", "from_index": 0},
//     {"op": "replace_basis", "index": 1, "basis": { ...one basis as in bases.json... }},
//     {"op": "normals", "mode": "flat"},
//     {"op": "normals", "mode": "scale_slopes", "scale_x": 4.0, "scale_y": 0.5},
//     {"op": "normals", "mode": "smooth", "sigma_px": 2.0},
//     {"op": "weights", "mode": "threshold", "basis": 0, "below": 0.2 [, "above": 0.8]},
//     {"op": "weights", "mode": "paint", "basis": 1, "strokes": [{"x": 10, "y": 20, "radius_px": 5, "value": 1}]},
//     {"op": "tile", "nx": 3, "ny": 2, "mirror": true}
//   ]}
//
// Operations apply in order. Every error names the edit file and the JSON pointer of the bad field.
// A session keeps the studio's edit list in results/edits.json, in this same format
// (sessionEditsPath, loadEditList, saveSessionEdits), so `microdome render S --edit
// S/results/edits.json` renders what the studio shows.
#include <filesystem>
#include <vector>

#include "core/svbrdf/model.hpp"
#include "core/util/json_util.hpp"

namespace md::relight {

// Replaces every normal by the stage normal (0, 0, 1): removes all shading from the micro-geometry.
void flattenNormals(svbrdf::Svbrdf& s);
// Scales the slopes of every normal: slope (p, q) = (-nx/nz, -ny/nz) becomes (sx p, sy q), i.e.
// n' = normalize(sx nx, sy ny, nz). sx != sy makes the micro-geometry (and the look) anisotropic.
void scaleNormalSlopes(svbrdf::Svbrdf& s, double scale_x, double scale_y);

// Smooths the normals: the slope maps (p, q) = (-nx/nz, -ny/nz) are blurred with a Gaussian of
// `sigma_px` pixels (mirrored borders) and the normals rebuilt as normalize(-p, -q, 1). A plane is
// unchanged. Normals with nz <= 0 (invalid) are left alone and take no part in their neighbours'
// blur (normalised convolution over the valid pixels).
void smoothNormals(svbrdf::Svbrdf& s, double sigma_px);

// Weight maps. Both edits keep each pixel's weight sum S = sum_j w_j (the fit's weights are
// non-negative and not normalised: a pure pixel has S near 1); they need K >= 2.
// Threshold of basis k: where w_k < below (absolute weight), w_k becomes 0 and its weight goes to
// the other bases in proportion to theirs (equally when they have none). With `above` (> below),
// where w_k > above the pixel becomes pure basis k (w_k = S, the others 0). NaN turns `above` off.
void thresholdWeights(svbrdf::Svbrdf& s, int k, double below, double above);
// Paints a disc (centre x, y in pixels, radius_px) into basis k's weight: inside it basis k gets the
// share `value` (0..1) of the pixel's sum (w_k = value S, so a pure pixel's weight becomes `value`),
// the others share (1 - value) S in proportion to their weights (equally when they have none). A
// pixel with S = 0 is given S = 1.
struct WeightStroke {
  double x = 0, y = 0, radius_px = 1, value = 1;
};
void paintWeights(svbrdf::Svbrdf& s, int k, const std::vector<WeightStroke>& strokes);

// Edits the NDF's shape: D'(theta) = D(max(0, theta - shift) / scale). scale > 1 widens the lobe
// (rougher), shift > 0 flattens its core. The result stays non-negative and non-increasing; it is
// rescaled so that its projected integral (hence the specular albedo) is unchanged, and the
// shadowing table is refreshed when the basis uses the NDF-derived shadowing.
void editNdf(svbrdf::Basis& b, double theta_scale, double shift_deg);

// Tiles the maps nx by ny times (object-scale renders, Fig. 16). With `mirror`, every other tile
// is mirrored (columns for odd tile columns, rows for odd tile rows) so the seams are continuous;
// the normals of a mirrored tile get their x (resp. y) component negated so the geometry is a true
// mirror image. Without `mirror` the tiles repeat (visible seams).
svbrdf::Svbrdf tile(const svbrdf::Svbrdf& s, int nx, int ny, bool mirror);

// Applies the operations of an edit document. `file` names it in errors; relative "from" paths are
// resolved against `base_dir`.
void applyEdits(svbrdf::Svbrdf& s, const Json& doc, const std::string& file, const std::filesystem::path& base_dir);
// Reads an edit file and applies it.
void applyEditFile(svbrdf::Svbrdf& s, const std::filesystem::path& path);

// ---- the session's edit list: SESSION/results/edits.json ----
std::filesystem::path sessionEditsPath(const std::filesystem::path& session_dir);
// Reads an edit list; an absent file is the empty list {"edits": []}. The document's shape is
// checked (an object with an array "edits" of objects, each with a known "op"); errors name the
// file and the JSON pointer.
Json loadEditList(const std::filesystem::path& path);
// Checks the shape as loadEditList does (errors name `file`).
void checkEditListShape(const Json& doc, const std::string& file);
// Writes an edit list atomically (core/util), pretty-printed.
void saveEditList(const std::filesystem::path& path, const Json& doc);
// Writes SESSION/results/edits.json under the session's lock (Session::lockForWriting, step
// "edit materials"): refused with an IoError naming the holder while another step writes.
void saveSessionEdits(const std::filesystem::path& session_dir, const Json& doc);

}  // namespace md::relight
