#pragma once
// Pieces shared by the exporters of core/export (not part of its interface).
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/export/export.hpp"
#include "core/session/session.hpp"
#include "core/svbrdf/model.hpp"

namespace md::exporting::detail {

[[noreturn]] void missing(const Session& s, const std::string& file, const std::string& what, const std::string& step);
// Throws IoError naming `out` when its folder is missing or it is a folder.
void checkWritable(const std::filesystem::path& out);
// A folder export: creates `dir` (and its parents); IoError naming it when that fails.
void makeFolder(const std::filesystem::path& dir);

// The fit (bases.json, weights, normals) or InputError naming `microdome fit`.
svbrdf::Svbrdf requireFit(const Session& s);

// Linear RGB to 8-bit sRGB-encoded display colour: divided by its 99.5th percentile (of the
// largest channel), clamped, sRGB transfer curve. `ref_out` receives the divisor.
cv::Mat linearTo8(const cv::Mat& rgb, float* ref_out = nullptr);
// The albedo for display (8-bit sRGB), or an empty Mat when the session has none.
cv::Mat albedo8(const Session& s, const cv::Size& size);

// The relit image of the fit under a directional light (linear, CV_32FC3).
cv::Mat relitImage(const Session& s, const svbrdf::Svbrdf& fit, double azimuth_deg, double elevation_deg);
// Unit vector toward a light at azimuth (from +x toward +y) and elevation (above the stage), degrees.
cv::Vec3d lightDirection(double azimuth_deg, double elevation_deg);

struct Grid {
  int W = 0, H = 0, N = 1, gw = 0, gh = 0;
  double pitch = 1;
  double exaggerate = 1;
  std::vector<float> pos, nrm;     // 3 per vertex (µm)
  std::vector<std::uint8_t> rgb;   // 3 per vertex when colours are present
  std::vector<float> uv;           // 2 per vertex (OBJ convention: v up)
  std::uint64_t triangles() const { return 2ull * std::uint64_t(gw - 1) * std::uint64_t(gh - 1); }
  std::uint32_t idx(int r, int c) const { return std::uint32_t(r) * std::uint32_t(gw) + std::uint32_t(c); }
};
// The decimated height grid (heights times `exaggerate`); vertex colours and/or the texture from the
// albedo when asked for.
Grid buildGrid(const Session& s, int N, double exaggerate, bool colours, cv::Mat* texture);

// The two triangles of each grid cell, counter-clockwise seen from the camera (+z).
template <class F>
void forEachTriangle(const Grid& g, F&& f) {
  for (int r = 0; r + 1 < g.gh; ++r)
    for (int c = 0; c + 1 < g.gw; ++c) {
      const auto a = g.idx(r, c), b = g.idx(r + 1, c), cc = g.idx(r, c + 1), d = g.idx(r + 1, c + 1);
      f(a, b, cc);
      f(cc, b, d);
    }
}

template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // little-endian hosts (x86-64, arm64)
  out.append(b, sizeof(T));
}

// PNG bytes of an RGB (or grey) 8-bit image.
std::string pngBytes(const cv::Mat& rgb8);

// The exporters, each writing `out` (a file or a folder) and listing what it wrote in `rep`.
void exportGlb(const Session& s, const std::filesystem::path& out, const ExportOptions& o, ExportReport& rep);
void exportPtm(const Session& s, const std::filesystem::path& out, const ExportOptions& o, ExportReport& rep,
               const ProgressFn& progress, const CancelToken* cancel);
void exportDzi(const Session& s, const std::filesystem::path& out, const ExportOptions& o, ExportReport& rep);
void exportReport(const Session& s, const std::filesystem::path& out, const ExportOptions& o, ExportReport& rep,
                  const ProgressFn& progress);

}  // namespace md::exporting::detail
