// glTF 2.0 binary (.glb) of the height mesh: metres, glTF's Y-up frame, vertex normals and tangents
// of the mesh, UVs, and a PBR metallic-roughness material with the albedo (baseColor), the measured
// normals as a tangent-space normal map and the roughness (metallicRoughness), embedded as PNG.
#include <algorithm>
#include <cmath>

#include "core/export/internal.hpp"
#include "core/export/pbr.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"
#include "microdome/version.hpp"

namespace md::exporting::detail {
namespace fs = std::filesystem;

namespace {

// Stage frame (x right, y up in the image, z toward the camera) to glTF's (+Y up, +Z toward the
// viewer in front): (x, y, z) -> (x, z, -y), a rotation.
inline cv::Vec3f toGltf(const cv::Vec3f& v) { return {v[0], v[2], -v[1]}; }

inline cv::Vec3f unit(cv::Vec3f v) {
  const float l = std::sqrt(v.dot(v));
  return l > 0 ? v / l : cv::Vec3f(0, 0, 1);
}

// The mesh's own normal at pixel (r, c): central differences of the (exaggerated) heights over the
// decimation step, in the stage frame.
cv::Vec3f surfaceNormal(const cv::Mat& h, int r, int c, int N, double pitch, double e) {
  const int c0 = std::max(c - N, 0), c1 = std::min(c + N, h.cols - 1);
  const int r0 = std::max(r - N, 0), r1 = std::min(r + N, h.rows - 1);
  const double hx = c1 > c0 ? e * (h.at<float>(r, c1) - h.at<float>(r, c0)) / ((c1 - c0) * pitch) : 0.0;
  const double hy = r1 > r0 ? -e * (h.at<float>(r1, c) - h.at<float>(r0, c)) / ((r1 - r0) * pitch) : 0.0;
  return unit(cv::Vec3f(float(-hx), float(-hy), 1.0f));
}

// Tangent along +x (the direction of +u) made orthogonal to n.
inline cv::Vec3f tangentFor(const cv::Vec3f& n) { return unit(cv::Vec3f(1, 0, 0) - n[0] * n); }

void pad4(std::string& s, char with) {
  while (s.size() % 4) s.push_back(with);
}

}  // namespace

void exportGlb(const Session& s, const fs::path& out, const ExportOptions& o, ExportReport& rep) {
  checkWritable(out);
  if (!s.hasResult("height_um.exr")) missing(s, "height_um.exr", "heights", "integrate");
  const cv::Mat h = s.readResultExr("height_um");
  const Grid g = buildGrid(s, o.decimate, o.exaggerate, false, nullptr);
  const int N = g.N;
  const double e = o.exaggerate;
  const size_t nv = size_t(g.gw) * size_t(g.gh);

  // vertex data, metres
  std::string bin;
  Json views = Json::array(), accessors = Json::array();
  auto addView = [&](const std::string& bytes, int target) {
    pad4(bin, '\0');
    Json v{{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}};
    if (target) v["target"] = target;
    bin += bytes;
    views.push_back(v);
    return int(views.size() - 1);
  };
  std::string pos, nrm, tan, uv, idx;
  pos.reserve(nv * 12);
  nrm.reserve(nv * 12);
  tan.reserve(nv * 16);
  uv.reserve(nv * 8);
  cv::Vec3f lo(1e30f, 1e30f, 1e30f), hi(-1e30f, -1e30f, -1e30f);
  for (int gr = 0; gr < g.gh; ++gr)
    for (int gc = 0; gc < g.gw; ++gc) {
      const size_t v = g.idx(gr, gc);
      const int r = gr * N, c = gc * N;
      const cv::Vec3f p = toGltf(cv::Vec3f(g.pos[3 * v], g.pos[3 * v + 1], g.pos[3 * v + 2]) * 1e-6f);
      for (int k = 0; k < 3; ++k) {
        put(pos, p[k]);
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
      const cv::Vec3f n = surfaceNormal(h, r, c, N, g.pitch, e);
      const cv::Vec3f t = tangentFor(n);
      const cv::Vec3f ng = toGltf(n), tg = toGltf(t);
      for (int k = 0; k < 3; ++k) put(nrm, ng[k]);
      for (int k = 0; k < 3; ++k) put(tan, tg[k]);
      put(tan, 1.0f);
      put(uv, float((c + 0.5) / g.W));
      put(uv, float((r + 0.5) / g.H));
    }
  idx.reserve(size_t(g.triangles()) * 12);
  forEachTriangle(g, [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    put(idx, a);
    put(idx, b);
    put(idx, c);
  });
  const int vPos = addView(pos, 34962), vNrm = addView(nrm, 34962), vTan = addView(tan, 34962),
            vUv = addView(uv, 34962), vIdx = addView(idx, 34963);
  accessors.push_back({{"bufferView", vPos}, {"componentType", 5126}, {"count", nv}, {"type", "VEC3"},
                       {"min", {lo[0], lo[1], lo[2]}}, {"max", {hi[0], hi[1], hi[2]}}});
  accessors.push_back({{"bufferView", vNrm}, {"componentType", 5126}, {"count", nv}, {"type", "VEC3"}});
  accessors.push_back({{"bufferView", vTan}, {"componentType", 5126}, {"count", nv}, {"type", "VEC4"}});
  accessors.push_back({{"bufferView", vUv}, {"componentType", 5126}, {"count", nv}, {"type", "VEC2"}});
  accessors.push_back({{"bufferView", vIdx}, {"componentType", 5125}, {"count", g.triangles() * 3}, {"type", "SCALAR"},
                       {"min", {0}}, {"max", {nv - 1}}});

  // textures at the maps' full resolution
  Json images = Json::array(), textures = Json::array();
  auto addImage = [&](const cv::Mat& img8, const std::string& name) {
    const int view = addView(pngBytes(img8), 0);
    images.push_back({{"bufferView", view}, {"mimeType", "image/png"}, {"name", name}});
    textures.push_back({{"sampler", 0}, {"source", int(images.size() - 1)}});
    return int(textures.size() - 1);
  };
  Json pbr{{"metallicFactor", 0.0}, {"roughnessFactor", 1.0}};
  Json material{{"name", "microdome_fit"}, {"doubleSided", false}};
  cv::Mat base = albedo8(s, h.size());
  if (!base.empty()) pbr["baseColorTexture"] = {{"index", addImage(base, "baseColor (albedo, sRGB)")}};
  else rep.messages.push_back("glb: no albedo in the session (run `microdome fit`): the material is plain grey");
  // measured normals in each texel's tangent frame (T along +u, B = N x T, N the mesh's normal)
  if (s.hasResult("normals.exr")) {
    const cv::Mat nm = s.readResultExr("normals");
    if (nm.size() == h.size() && nm.channels() == 3) {
      cv::Mat t8(h.size(), CV_8UC3);
      for (int r = 0; r < h.rows; ++r)
        for (int c = 0; c < h.cols; ++c) {
          cv::Vec3f n = nm.at<cv::Vec3f>(r, c);
          n = unit(cv::Vec3f(float(e) * n[0], float(e) * n[1], n[2]));
          const cv::Vec3f N0 = surfaceNormal(h, r, c, N, g.pitch, e), T = tangentFor(N0), B = N0.cross(T);
          const cv::Vec3f nt(n.dot(T), n.dot(B), n.dot(N0));
          for (int k = 0; k < 3; ++k)
            t8.at<cv::Vec3b>(r, c)[k] = cv::saturate_cast<uchar>(std::lround((nt[k] * 0.5 + 0.5) * 255.0));
        }
      material["normalTexture"] = {{"index", addImage(t8, "normal (tangent space)")}};
    }
  }
  if (s.hasResult("svbrdf/bases.json") && basisCount(s) > 0) {
    // metallicRoughness: G = roughness = sqrt(GGX alpha), B = metallic = 0
    const cv::Mat alpha = roughnessMap(requireFit(s));
    cv::Mat mr(alpha.size(), CV_8UC3, cv::Scalar(255, 0, 0));
    for (int r = 0; r < alpha.rows; ++r)
      for (int c = 0; c < alpha.cols; ++c)
        mr.at<cv::Vec3b>(r, c)[1] =
            cv::saturate_cast<uchar>(std::lround(std::sqrt(std::clamp(alpha.at<float>(r, c), 0.0f, 1.0f)) * 255.0));
    pbr["metallicRoughnessTexture"] = {{"index", addImage(mr, "metallicRoughness (G roughness, B metallic)")}};
  } else {
    rep.messages.push_back("glb: no fit in the session (run `microdome fit`): roughness 1 everywhere");
  }
  material["pbrMetallicRoughness"] = pbr;
  pad4(bin, '\0');

  Json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", std::string("MicroDome ") + kVersion}};
  doc["scene"] = 0;
  doc["scenes"] = Json::array({Json{{"nodes", {0}}}});
  doc["nodes"] = Json::array({Json{
      {"mesh", 0},
      {"name", s.dir().filename().string()},
      {"extras",
       {{"units", "m"},
        {"pixel_pitch_um", g.pitch},
        {"decimate", N},
        {"vertical_exaggeration", e},
        {"width_px", g.W},
        {"height_px", g.H},
        {"frame", "glTF (x, y, z) = stage (x, z, -y): stage x along image columns, stage y up in the image, "
                  "stage z (height) toward the camera"},
        {"roughness", "sqrt of the GGX alpha fitted to each basis' NDF, mixed by weights (docs/cli.md)"}}}}});
  doc["meshes"] = Json::array({Json{{"name", "height field"},
                                    {"primitives", Json::array({Json{{"attributes",
                                                                      {{"POSITION", 0}, {"NORMAL", 1}, {"TANGENT", 2},
                                                                       {"TEXCOORD_0", 3}}},
                                                                     {"indices", 4},
                                                                     {"material", 0},
                                                                     {"mode", 4}}})}}});
  doc["materials"] = Json::array({material});
  doc["buffers"] = Json::array({Json{{"byteLength", bin.size()}}});
  doc["bufferViews"] = views;
  doc["accessors"] = accessors;
  if (!images.empty()) {
    doc["samplers"] = Json::array({Json{{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 33071}, {"wrapT", 33071}}});
    doc["images"] = images;
    doc["textures"] = textures;
  }
  std::string json = doc.dump();
  pad4(json, ' ');
  std::string glb;
  glb.reserve(28 + json.size() + bin.size());
  put(glb, std::uint32_t(0x46546C67));  // "glTF"
  put(glb, std::uint32_t(2));
  put(glb, std::uint32_t(12 + 8 + json.size() + 8 + bin.size()));
  put(glb, std::uint32_t(json.size()));
  put(glb, std::uint32_t(0x4E4F534A));  // "JSON"
  glb += json;
  put(glb, std::uint32_t(bin.size()));
  put(glb, std::uint32_t(0x004E4942));  // "BIN\0"
  glb += bin;
  if (glb.size() > 0xFFFFFFFFull)
    throw InputError(out.string(), "--decimate", "the glTF would exceed 4 GiB; decimate more");
  writeFileAtomic(out, glb);
  rep.files.push_back(out);
  rep.decimate = N;
  rep.vertices = nv;
  rep.triangles = g.triangles();
}

}  // namespace md::exporting::detail
