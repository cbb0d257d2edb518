#pragma once
// Exports of a session's results for other tools: maps (OpenEXR float, 16-bit PNG or TIFF with a
// JSON sidecar), meshes in µm at true scale (binary PLY, binary STL, OBJ with MTL and texture), a
// glTF 2.0 binary (.glb, metres, PBR metallic-roughness), a polynomial texture map (PTM_1.2 LRGB),
// a DeepZoom tile pyramid (.dzi) and an HTML report folder. Reads only results/ through
// md::Session; writes atomically. The options are declared once in options.hpp.
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/session/session.hpp"
#include "core/util/progress.hpp"

namespace md::exporting {

enum class Format { Exr, Png16, Tiff16, Ply, Stl, Obj, Glb, Ptm, Dzi, Report };
enum class MapKind { Normals, Albedo, Height, Weights, Specular, Roughness };

Format parseFormat(const std::string& s);    // exr|png16|tiff16|ply|stl|obj|glb|ptm|dzi|report
MapKind parseMapKind(const std::string& s);  // normals|albedo|height|weights|specular|roughness
std::string formatName(Format f);
std::string mapName(MapKind m);
std::vector<std::string> formatNames();
std::vector<std::string> mapNames();
bool isMapFormat(Format f);   // exr, png16, tiff16
bool isMeshFormat(Format f);  // ply, stl, obj, glb

// A map as read from the session, with what its metadata says.
struct SessionMap {
  cv::Mat image;            // CV_32FC1 or CV_32FC3 (RGB / xyz)
  std::string source;       // e.g. "results/height_um.exr"
  std::string units;        // "um", "unit vector (x, y, z), stage frame", ...
  std::string colour_space; // the session's colour space for colour maps, else "none (data)"
};

// The map of a session. Throws InputError naming the missing result and the step that makes it
// ("run `microdome integrate S`"). Albedo: the fit's (sum of weights x basis diffuse_rgb) when the
// session has one, else results/albedo_ps.exr. `basis` picks the weight map (Weights only).
// Specular and Roughness need a fit (pbr.hpp says how they are derived).
SessionMap loadMap(const Session& s, MapKind kind, int basis = 0);
// Number of fitted bases (weights_<k>.exr), 0 without a fit.
int basisCount(const Session& s);

struct ExportOptions {
  Format format = Format::Exr;
  MapKind map = MapKind::Height;  // maps only
  int basis = -1;                 // weights: one basis, or -1 for all (PATH_<k>.ext each)
  int decimate = 1;               // meshes: every Nth pixel in x and y
  double exaggerate = 1.0;        // meshes: heights multiplied by this (1 = true scale)
  // STL: the most triangles a file may hold (32-bit count); beyond it the mesh is decimated.
  std::uint64_t stl_max_triangles = 0xFFFFFFFFull;
  // DZI: the image (albedo or relit), tile size and overlap in pixels, tile format (png or jpg).
  std::string image = "albedo";
  int tile_size = 254;
  int overlap = 1;
  std::string tile_format = "png";
  // Relit images (dzi --image relit, the report) and the PTM: a directional light at this
  // azimuth (degrees from +x toward +y) and elevation (degrees above the stage).
  double light_azimuth_deg = 45.0;
  double light_elevation_deg = 45.0;
  int ptm_lights = 64;  // PTM: directional lights the fit is rendered under
};

struct ExportReport {
  std::vector<std::filesystem::path> files;  // everything written (map, sidecar, mtl, texture, tiles)
  std::uint64_t vertices = 0, triangles = 0;
  int decimate = 1;           // the decimation used
  std::vector<std::string> messages;  // notes for the person (e.g. STL decimated to fit)
};

// Writes the export. Throws InputError (missing results, bad options) or IoError naming the path
// that cannot be written; Cancelled when `cancel` is set.
ExportReport exportSession(const Session& s, const std::filesystem::path& out, const ExportOptions& o,
                           const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

// Mesh grid: vertex (r, c) of the decimated grid sits at pixel (r*N, c*N); position in µm in the
// stage frame: x = (col + 0.5 - W/2) * pitch, y = (H/2 - row - 0.5) * pitch, z = height.
inline int gridCount(int pixels, int decimate) { return (pixels - 1) / decimate + 1; }

}  // namespace md::exporting
