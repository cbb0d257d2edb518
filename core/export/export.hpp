#pragma once
// Exports of a session's results for other tools: maps (OpenEXR float, 16-bit
// PNG or TIFF with a JSON sidecar) and meshes in µm at true scale (binary PLY, binary STL, OBJ with
// MTL and texture). Reads only results/ through md::Session; writes atomically.
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/session/session.hpp"

namespace md::exporting {

enum class Format { Exr, Png16, Tiff16, Ply, Stl, Obj };
enum class MapKind { Normals, Albedo, Height, Weights };

Format parseFormat(const std::string& s);    // exr|png16|tiff16|ply|stl|obj; InputError otherwise
MapKind parseMapKind(const std::string& s);  // normals|albedo|height|weights
std::string formatName(Format f);
std::string mapName(MapKind m);
bool isMeshFormat(Format f);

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
SessionMap loadMap(const Session& s, MapKind kind, int basis = 0);
// Number of fitted bases (weights_<k>.exr), 0 without a fit.
int basisCount(const Session& s);

struct ExportOptions {
  Format format = Format::Exr;
  MapKind map = MapKind::Height;  // maps only
  int basis = -1;                 // weights: one basis, or -1 for all (PATH_<k>.ext each)
  int decimate = 1;               // meshes: every Nth pixel in x and y
  // STL: the most triangles a file may hold (32-bit count); beyond it the mesh is decimated.
  std::uint64_t stl_max_triangles = 0xFFFFFFFFull;
};

struct ExportReport {
  std::vector<std::filesystem::path> files;  // everything written (map, sidecar, mtl, texture)
  std::uint64_t vertices = 0, triangles = 0;
  int decimate = 1;           // the decimation used
  std::vector<std::string> messages;  // notes for the person (e.g. STL decimated to fit)
};

// Writes the export. Throws InputError (missing results, bad options) or IoError naming the path
// that cannot be written.
ExportReport exportSession(const Session& s, const std::filesystem::path& out, const ExportOptions& o);

// Mesh grid: vertex (r, c) of the decimated grid sits at pixel (r*N, c*N); position in µm in the
// stage frame: x = (col + 0.5 - W/2) * pitch, y = (H/2 - row - 0.5) * pitch, z = height.
inline int gridCount(int pixels, int decimate) { return (pixels - 1) / decimate + 1; }

}  // namespace md::exporting
