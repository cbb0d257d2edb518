#include "core/export/export.hpp"

#include <fstream>

#include "core/export/internal.hpp"
#include "core/export/options.hpp"
#include "core/export/pbr.hpp"
#include "core/relight/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"

namespace md::exporting {
namespace fs = std::filesystem;

namespace {
// Function-local tables: the CLI's help text reads them during static initialisation.
const std::vector<std::pair<Format, std::string>>& formatTable() {
  static const std::vector<std::pair<Format, std::string>> t = {
    {Format::Exr, "exr"}, {Format::Png16, "png16"}, {Format::Tiff16, "tiff16"}, {Format::Ply, "ply"},
    {Format::Stl, "stl"}, {Format::Obj, "obj"},     {Format::Glb, "glb"},       {Format::Ptm, "ptm"},
    {Format::Dzi, "dzi"}, {Format::Report, "report"}};
  return t;
}
const std::vector<std::pair<MapKind, std::string>>& mapTable() {
  static const std::vector<std::pair<MapKind, std::string>> t = {
    {MapKind::Normals, "normals"}, {MapKind::Albedo, "albedo"},     {MapKind::Height, "height"},
    {MapKind::Weights, "weights"}, {MapKind::Specular, "specular"}, {MapKind::Roughness, "roughness"}};
  return t;
}
std::string joined(const std::vector<std::string>& v) {
  std::string o;
  for (size_t i = 0; i < v.size(); ++i) o += (i == 0 ? "" : i + 1 == v.size() ? " or " : ", ") + v[i];
  return o;
}
}  // namespace

std::vector<std::string> formatNames() {
  std::vector<std::string> v;
  for (const auto& f : formatTable()) v.push_back(f.second);
  return v;
}
std::vector<std::string> mapNames() {
  std::vector<std::string> v;
  for (const auto& m : mapTable()) v.push_back(m.second);
  return v;
}
Format parseFormat(const std::string& s) {
  for (const auto& f : formatTable())
    if (f.second == s) return f.first;
  throw InputError("", "--format", "expects " + joined(formatNames()) + ", not '" + s + "'");
}
MapKind parseMapKind(const std::string& s) {
  for (const auto& m : mapTable())
    if (m.second == s) return m.first;
  throw InputError("", "--map", "expects " + joined(mapNames()) + ", not '" + s + "'");
}
std::string formatName(Format f) {
  for (const auto& x : formatTable())
    if (x.first == f) return x.second;
  return "?";
}
std::string mapName(MapKind m) {
  for (const auto& x : mapTable())
    if (x.first == m) return x.second;
  return "?";
}
bool isMapFormat(Format f) { return f == Format::Exr || f == Format::Png16 || f == Format::Tiff16; }
bool isMeshFormat(Format f) { return f == Format::Ply || f == Format::Stl || f == Format::Obj || f == Format::Glb; }

namespace {

std::string sessionName(const Session& s) { return s.dir().filename().string(); }
cv::Mat fitAlbedo(const Session& s);

}  // namespace

namespace detail {
[[noreturn]] void missing(const Session& s, const std::string& file, const std::string& what, const std::string& step) {
  throw InputError((s.resultsDir() / file).string(), "",
                   "the session has no " + what + ": run `microdome " + step + " " + s.dir().string() + "` first");
}

void checkWritable(const fs::path& out) {
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw IoError(out.string(), "", "cannot write: the folder " + parent.string() + " does not exist");
  if (fs::is_directory(out, ec)) throw IoError(out.string(), "", "cannot write: it is a folder");
}

svbrdf::Svbrdf requireFit(const Session& s) {
  if (!s.hasResult("svbrdf/bases.json") || basisCount(s) == 0)
    missing(s, "svbrdf/bases.json", "fit (bases and weights)", "fit");
  return svbrdf::loadSvbrdf(s);
}

cv::Vec3d lightDirection(double az_deg, double el_deg) {
  const double az = az_deg * M_PI / 180, el = el_deg * M_PI / 180;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

cv::Mat relitImage(const Session& s, const svbrdf::Svbrdf& fit, double az_deg, double el_deg) {
  relight::RenderLight L;
  L.kind = relight::RenderLight::Kind::Directional;
  const cv::Vec3d d = lightDirection(az_deg, el_deg);
  L.direction = Eigen::Vector3d(d[0], d[1], d[2]);
  L.validate("--light-elevation");
  return relight::render(fit, s.rig(), L);
}

std::string pngBytes(const cv::Mat& img8) {
  cv::Mat bgr = img8;
  if (img8.channels() == 3) cv::cvtColor(img8, bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> buf;
  if (!cv::imencode(".png", bgr, buf)) throw IoError("", "", "cannot encode a PNG");
  return std::string(reinterpret_cast<const char*>(buf.data()), buf.size());
}

void makeFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw IoError(dir.string(), "", "cannot create the folder: " + (ec ? ec.message() : std::string("it is not a folder")));
  const fs::path probe = dir / ".microdome-write-test";
  { std::ofstream t(probe); if (!t) throw IoError(dir.string(), "", "cannot write into the folder"); }
  fs::remove(probe, ec);
}
// Linear albedo to 8-bit sRGB-encoded display colour: divided by its 99.5th percentile (of the
// largest channel), clamped, sRGB transfer curve.
cv::Mat linearTo8(const cv::Mat& albedo, float* ref_out) {
  std::vector<float> mx;
  mx.reserve(albedo.total());
  for (int r = 0; r < albedo.rows; ++r)
    for (int c = 0; c < albedo.cols; ++c) {
      const auto v = albedo.at<cv::Vec3f>(r, c);
      mx.push_back(std::max({v[0], v[1], v[2]}));
    }
  const size_t k = std::min(mx.size() - 1, size_t(0.995 * double(mx.size())));
  std::nth_element(mx.begin(), mx.begin() + long(k), mx.end());
  const float ref = mx[k] > 0 ? mx[k] : 1.0f;
  if (ref_out) *ref_out = ref;
  cv::Mat out(albedo.size(), CV_8UC3);
  for (int r = 0; r < albedo.rows; ++r)
    for (int c = 0; c < albedo.cols; ++c)
      for (int ch = 0; ch < 3; ++ch) {
        const double v = std::clamp(double(albedo.at<cv::Vec3f>(r, c)[ch]) / ref, 0.0, 1.0);
        const double sv = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
        out.at<cv::Vec3b>(r, c)[ch] = static_cast<std::uint8_t>(std::lround(sv * 255.0));
      }
  return out;
}

cv::Mat albedo8(const Session& s, const cv::Size& size) {
  cv::Mat alb;
  if (s.hasResult("svbrdf/bases.json") && basisCount(s) > 0) alb = fitAlbedo(s);
  else if (s.hasResult("albedo_ps.exr")) alb = s.readResultExr("albedo_ps");
  if (alb.empty() || alb.size() != size) return {};
  if (alb.channels() == 1) cv::cvtColor(alb, alb, cv::COLOR_GRAY2RGB);
  if (alb.channels() != 3) return {};
  return linearTo8(alb);
}

Grid buildGrid(const Session& s, int N, double exaggerate, bool colours, cv::Mat* texture) {
  if (!s.hasResult("height_um.exr")) missing(s, "height_um.exr", "heights", "integrate");
  const cv::Mat h = s.readResultExr("height_um");
  Grid g;
  g.W = h.cols;
  g.H = h.rows;
  g.N = N;
  g.exaggerate = exaggerate;
  g.pitch = s.rig().camera.pixel_pitch_um;
  g.gw = gridCount(g.W, N);
  g.gh = gridCount(g.H, N);
  if (g.gw < 2 || g.gh < 2)
    throw InputError("", "--decimate", "leaves fewer than 2x2 vertices of the " + std::to_string(g.W) + "x" +
                                           std::to_string(g.H) + " height map");
  cv::Mat n;
  if (s.hasResult("normals.exr")) n = s.readResultExr("normals");
  if (!n.empty() && (n.size() != h.size() || n.channels() != 3)) n.release();
  cv::Mat col8;
  if (colours || texture) {
    col8 = albedo8(s, h.size());
    if (texture) {
      if (!col8.empty()) *texture = col8;
      else {  // no albedo: the relief in grey
        double lo = 0, hi = 0;
        cv::minMaxLoc(h, &lo, &hi);
        cv::Mat g8;
        h.convertTo(g8, CV_8U, hi > lo ? 255.0 / (hi - lo) : 0.0, hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
        cv::cvtColor(g8, *texture, cv::COLOR_GRAY2RGB);
      }
    }
  }
  const size_t nv = size_t(g.gw) * size_t(g.gh);
  g.pos.resize(3 * nv);
  g.nrm.resize(3 * nv);
  g.uv.resize(2 * nv);
  if (colours && !col8.empty()) g.rgb.resize(3 * nv);
  for (int gr = 0; gr < g.gh; ++gr)
    for (int gc = 0; gc < g.gw; ++gc) {
      const int r = gr * N, c = gc * N;
      const size_t v = g.idx(gr, gc);
      g.pos[3 * v + 0] = float((c + 0.5 - g.W * 0.5) * g.pitch);
      g.pos[3 * v + 1] = float((g.H * 0.5 - r - 0.5) * g.pitch);
      g.pos[3 * v + 2] = float(exaggerate * h.at<float>(r, c));
      cv::Vec3f nn;
      if (!n.empty()) {  // measured; exaggerated heights scale the slopes
        nn = n.at<cv::Vec3f>(r, c);
        nn[0] *= float(exaggerate);
        nn[1] *= float(exaggerate);
      }
      else {  // from the heights' central differences
        const int c0 = std::max(c - 1, 0), c1 = std::min(c + 1, g.W - 1);
        const int r0 = std::max(r - 1, 0), r1 = std::min(r + 1, g.H - 1);
        const double hx = exaggerate * (h.at<float>(r, c1) - h.at<float>(r, c0)) / ((c1 - c0) * g.pitch);
        const double hy = -exaggerate * (h.at<float>(r1, c) - h.at<float>(r0, c)) / ((r1 - r0) * g.pitch);
        nn = cv::Vec3f(float(-hx), float(-hy), 1.0f);
      }
      const float len = std::sqrt(nn.dot(nn));
      if (len > 0) nn /= len;
      else nn = cv::Vec3f(0, 0, 1);
      for (int k = 0; k < 3; ++k) g.nrm[3 * v + k] = nn[k];
      g.uv[2 * v + 0] = float((c + 0.5) / g.W);
      g.uv[2 * v + 1] = float(1.0 - (r + 0.5) / g.H);
      if (!g.rgb.empty())
        for (int k = 0; k < 3; ++k) g.rgb[3 * v + k] = col8.at<cv::Vec3b>(r, c)[k];
    }
  return g;
}

}  // namespace detail

namespace {
using namespace detail;

fs::path weightsFile(int k) { return fs::path("svbrdf") / ("weights_" + std::to_string(k) + ".exr"); }

cv::Mat fitAlbedo(const Session& s) {
  const Json doc = s.readResultJson("svbrdf/bases");
  const auto& bases = doc.at("bases");
  cv::Mat albedo;
  for (size_t k = 0; k < bases.size(); ++k) {
    const auto& d = bases[k].at("diffuse_rgb");
    const cv::Mat w = s.readResultExr("svbrdf/weights_" + std::to_string(k));
    cv::Mat w1;
    if (w.channels() == 1) w1 = w;
    else cv::extractChannel(w, w1, 0);
    if (albedo.empty()) albedo = cv::Mat::zeros(w1.size(), CV_32FC3);
    const cv::Vec3f dk(d.at(0).get<float>(), d.at(1).get<float>(), d.at(2).get<float>());
    for (int r = 0; r < albedo.rows; ++r)
      for (int c = 0; c < albedo.cols; ++c) albedo.at<cv::Vec3f>(r, c) += dk * w1.at<float>(r, c);
  }
  return albedo;
}

// 16-bit encoding of a float map: value = offset + scale * stored / 65535 (per channel).
struct Encoding {
  std::vector<double> offset, scale;
};

Encoding encodingFor(MapKind kind, const cv::Mat& m) {
  const int ch = m.channels();
  Encoding e;
  if (kind == MapKind::Normals) {
    e.offset.assign(ch, -1.0);
    e.scale.assign(ch, 2.0);
  } else if (kind == MapKind::Weights) {
    e.offset.assign(ch, 0.0);
    e.scale.assign(ch, 1.0);
    double lo = 0, hi = 0;
    cv::minMaxLoc(m.reshape(1), &lo, &hi);
    if (hi > 1.0) e.scale.assign(ch, hi);
  } else if (kind == MapKind::Roughness) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(m.reshape(1), &lo, &hi);
    e.offset.assign(ch, 0.0);
    e.scale.assign(ch, std::max(1.0, hi));
  } else if (kind == MapKind::Albedo || kind == MapKind::Specular) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(m.reshape(1), &lo, &hi);
    e.offset.assign(ch, std::min(0.0, lo));
    e.scale.assign(ch, hi > e.offset[0] ? hi - e.offset[0] : 1.0);
  } else {  // height: its own range
    double lo = 0, hi = 0;
    cv::minMaxLoc(m.reshape(1), &lo, &hi);
    e.offset.assign(ch, lo);
    e.scale.assign(ch, hi > lo ? hi - lo : 1.0);
  }
  return e;
}

cv::Mat encode16(const cv::Mat& m, const Encoding& e) {
  cv::Mat out(m.size(), CV_16UC(m.channels()));
  const int ch = m.channels();
  for (int r = 0; r < m.rows; ++r) {
    const float* src = m.ptr<float>(r);
    auto* dst = out.ptr<std::uint16_t>(r);
    for (int i = 0; i < m.cols * ch; ++i) {
      const int c = i % ch;
      const double v = (src[i] - e.offset[c]) / e.scale[c] * 65535.0;
      dst[i] = static_cast<std::uint16_t>(std::clamp(std::lround(v), 0L, 65535L));
    }
  }
  return out;
}

Json sidecar(const Session& s, const SessionMap& sm, MapKind kind, const fs::path& file, const Encoding& e,
             Format f) {
  Json j{{"format", "microdome-export"},
         {"version", 1},
         {"file", file.filename().string()},
         {"file_format", f == Format::Png16 ? "png, 16-bit" : "tiff, 16-bit"},
         {"map", mapName(kind)},
         {"session", s.dir().string()},
         {"source", sm.source},
         {"width", sm.image.cols},
         {"height", sm.image.rows},
         {"channels", sm.image.channels() == 3 ? Json::array({"R", "G", "B"}) : Json::array({"Y"})},
         {"pixel_pitch_um", s.rig().camera.pixel_pitch_um},
         {"units", sm.units},
         {"colour_space", sm.colour_space},
         {"frame", "stage frame: x along columns to the right, y up in the image, z toward the camera"},
         {"encoding",
          {{"formula", "value = offset + scale * stored / 65535"}, {"offset", e.offset}, {"scale", e.scale}}}};
  if (kind == MapKind::Albedo || kind == MapKind::Specular) {
    const auto cm = s.colourMatrix();
    if (!cm.empty()) j["colour_matrix"] = cm;
  }
  return j;
}

void writeMap(const Session& s, const SessionMap& sm, MapKind kind, Format f, const fs::path& out,
              ExportReport& rep) {
  checkWritable(out);
  if (f == Format::Exr) {
    ExrWriteOptions opt;
    opt.half = false;
    opt.strings["microdome.map"] = mapName(kind);
    opt.strings["microdome.source"] = sm.source;
    opt.strings["microdome.session"] = s.dir().string();
    opt.strings["microdome.units"] = sm.units;
    opt.strings["microdome.colour_space"] = sm.colour_space;
    opt.strings["microdome.frame"] = "stage frame: x along columns to the right, y up in the image, z toward the camera";
    opt.numbers["microdome.pixel_pitch_um"] = s.rig().camera.pixel_pitch_um;
    writeExr(out, sm.image, opt);
    rep.files.push_back(out);
    return;
  }
  const Encoding e = encodingFor(kind, sm.image);
  const cv::Mat m16 = encode16(sm.image, e);
  if (f == Format::Png16) {
    writePng16(out, m16);
  } else {
    cv::Mat bgr = m16;
    if (m16.channels() == 3) cv::cvtColor(m16, bgr, cv::COLOR_RGB2BGR);
    std::vector<uchar> buf;
    if (!cv::imencode(".tiff", bgr, buf)) throw IoError(out.string(), "", "cannot encode a 16-bit TIFF");
    writeFileAtomic(out, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
  }
  rep.files.push_back(out);
  const fs::path side = out.string() + ".json";
  writeFileAtomic(side, sidecar(s, sm, kind, out, e, f).dump(2) + "\n");
  rep.files.push_back(side);
}

std::string plyBytes(const Session& s, const Grid& g) {
  std::ostringstream hd;
  hd << "ply\nformat binary_little_endian 1.0\n"
     << "comment MicroDome export of session " << sessionName(s) << "\n"
     << "comment units: um (micrometres), true scale; stage frame x right, y up, z toward the camera\n"
     << "comment pixel_pitch_um " << s.rig().camera.pixel_pitch_um << " decimate " << g.N << "\n";
  if (g.exaggerate != 1.0) hd << "comment vertical_exaggeration " << g.exaggerate << " (z = height x this factor)\n";
  hd << "element vertex " << size_t(g.gw) * size_t(g.gh) << "\n"
     << "property float x\nproperty float y\nproperty float z\n"
     << "property float nx\nproperty float ny\nproperty float nz\n";
  if (!g.rgb.empty()) hd << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  hd << "element face " << g.triangles() << "\nproperty list uchar uint vertex_indices\nend_header\n";
  std::string out = hd.str();
  const size_t nv = size_t(g.gw) * size_t(g.gh);
  out.reserve(out.size() + nv * (24 + (g.rgb.empty() ? 0 : 3)) + g.triangles() * 13);
  for (size_t v = 0; v < nv; ++v) {
    for (int k = 0; k < 3; ++k) put(out, g.pos[3 * v + k]);
    for (int k = 0; k < 3; ++k) put(out, g.nrm[3 * v + k]);
    if (!g.rgb.empty())
      for (int k = 0; k < 3; ++k) put(out, g.rgb[3 * v + k]);
  }
  forEachTriangle(g, [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    put(out, std::uint8_t(3));
    put(out, a);
    put(out, b);
    put(out, c);
  });
  return out;
}

std::string stlBytes(const Session& s, const Grid& g) {
  std::string out;
  std::string head = "MicroDome " + sessionName(s) + " units um pitch_um " + std::to_string(g.pitch) + " decimate " +
                     std::to_string(g.N);
  if (g.exaggerate != 1.0) {
    char e[32];
    std::snprintf(e, sizeof e, " z x%g", g.exaggerate);
    head += e;
  }
  if (head.rfind("solid", 0) == 0) head = " " + head;  // a binary STL must not start with "solid"
  head.resize(80, ' ');
  out.reserve(84 + g.triangles() * 50);
  out += head;
  put(out, std::uint32_t(g.triangles()));
  auto P = [&](std::uint32_t i, int k) { return g.pos[3 * size_t(i) + size_t(k)]; };
  forEachTriangle(g, [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    const double ux = P(b, 0) - P(a, 0), uy = P(b, 1) - P(a, 1), uz = P(b, 2) - P(a, 2);
    const double vx = P(c, 0) - P(a, 0), vy = P(c, 1) - P(a, 1), vz = P(c, 2) - P(a, 2);
    double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (len > 0) nx /= len, ny /= len, nz /= len;
    put(out, float(nx));
    put(out, float(ny));
    put(out, float(nz));
    for (auto i : {a, b, c})
      for (int k = 0; k < 3; ++k) put(out, P(i, k));
    put(out, std::uint16_t(0));
  });
  return out;
}

void writeObj(const Session& s, const Grid& g, const cv::Mat& texture, const fs::path& out, ExportReport& rep) {
  const fs::path mtl = fs::path(out).replace_extension(".mtl");
  const fs::path png = fs::path(out).replace_extension(".png");
  if (out == mtl || out == png)
    throw InputError(out.string(), "", "an OBJ export needs a name that does not end in .mtl or .png (they name its material and texture)");
  checkWritable(mtl);
  checkWritable(png);
  writePng8(png, texture);
  rep.files.push_back(png);
  const std::string mat = "microdome_albedo";
  writeFileAtomic(mtl, "# MicroDome export of session " + sessionName(s) + "\nnewmtl " + mat +
                           "\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd " + png.filename().string() + "\n");
  rep.files.push_back(mtl);
  std::string o;
  const size_t nv = size_t(g.gw) * size_t(g.gh);
  o.reserve(nv * 100 + g.triangles() * 40);
  char buf0[96];
  o += "# MicroDome export of session " + sessionName(s) + "\n# units: um (micrometres), true scale; pixel_pitch_um " +
       std::to_string(g.pitch) + "; decimate " + std::to_string(g.N) + "\n# stage frame: x right, y up, z toward the camera\n";
  if (g.exaggerate != 1.0) {
    std::snprintf(buf0, sizeof buf0, "# vertical_exaggeration %g (z = height x this factor)\n", g.exaggerate);
    o += buf0;
  }
  o += "mtllib " + mtl.filename().string() + "\n";
  char buf[128];
  for (size_t v = 0; v < nv; ++v) {
    std::snprintf(buf, sizeof buf, "v %.7g %.7g %.7g\n", double(g.pos[3 * v]), double(g.pos[3 * v + 1]),
                  double(g.pos[3 * v + 2]));
    o += buf;
  }
  for (size_t v = 0; v < nv; ++v) {
    std::snprintf(buf, sizeof buf, "vt %.7g %.7g\n", double(g.uv[2 * v]), double(g.uv[2 * v + 1]));
    o += buf;
  }
  for (size_t v = 0; v < nv; ++v) {
    std::snprintf(buf, sizeof buf, "vn %.6g %.6g %.6g\n", double(g.nrm[3 * v]), double(g.nrm[3 * v + 1]),
                  double(g.nrm[3 * v + 2]));
    o += buf;
  }
  o += "usemtl " + mat + "\n";
  forEachTriangle(g, [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    std::snprintf(buf, sizeof buf, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", a + 1, a + 1, a + 1, b + 1, b + 1, b + 1, c + 1,
                  c + 1, c + 1);
    o += buf;
  });
  writeFileAtomic(out, o);
  rep.files.push_back(out);
}

}  // namespace

int basisCount(const Session& s) {
  int k = 0;
  while (s.hasResult(weightsFile(k).string())) ++k;
  // bases.json says how many bases the fit has (weight maps beyond it are not the fit's)
  if (k > 0 && s.hasResult("svbrdf/bases.json")) {
    const Json doc = s.readResultJson("svbrdf/bases");
    if (doc.contains("bases") && doc["bases"].is_array()) k = std::min(k, int(doc["bases"].size()));
  }
  return k;
}

SessionMap loadMap(const Session& s, MapKind kind, int basis) {
  SessionMap m;
  const std::string data = "none (data)";
  switch (kind) {
    case MapKind::Height:
      if (!s.hasResult("height_um.exr")) missing(s, "height_um.exr", "heights", "integrate");
      m.image = s.readResultExr("height_um");
      m.source = "results/height_um.exr";
      m.units = "um";
      m.colour_space = data;
      break;
    case MapKind::Normals:
      if (!s.hasResult("normals.exr")) missing(s, "normals.exr", "normals", "normals");
      m.image = s.readResultExr("normals");
      m.source = "results/normals.exr";
      m.units = "unit vector (x, y, z) in the stage frame";
      m.colour_space = data;
      break;
    case MapKind::Weights: {
      const int n = basisCount(s);
      if (n == 0) missing(s, weightsFile(0).string(), "fit (basis weights)", "fit");
      if (basis < 0 || basis >= n)
        throw InputError("", "--basis", "the fit has bases 0.." + std::to_string(n - 1) + ", not " + std::to_string(basis));
      m.image = s.readResultExr("svbrdf/weights_" + std::to_string(basis));
      m.source = "results/" + weightsFile(basis).string();
      m.units = "weight of basis " + std::to_string(basis) + " (dimensionless)";
      m.colour_space = data;
      break;
    }
    case MapKind::Albedo:
      if (s.hasResult("svbrdf/bases.json") && basisCount(s) > 0) {
        m.image = fitAlbedo(s);
        m.source = "results/svbrdf (sum of weights x diffuse_rgb)";
      } else if (s.hasResult("albedo_ps.exr")) {
        m.image = s.readResultExr("albedo_ps");
        m.source = "results/albedo_ps.exr";
      } else {
        throw InputError((s.resultsDir() / "svbrdf").string(), "",
                         "the session has no albedo: run `microdome fit " + s.dir().string() +
                             "` (or `microdome normals " + s.dir().string() + " --method ps`) first");
      }
      m.units = "linear diffuse albedo, DN per second of exposure at the reference irradiance";
      m.colour_space = s.colourSpace();
      break;
    case MapKind::Specular:
      m.image = specularMap(requireFit(s));
      m.source = "results/svbrdf (sum of weights x specular x fresnel_rgb)";
      m.units = "linear specular albedo scale rho_s F, in the units of the albedo";
      m.colour_space = s.colourSpace();
      break;
    case MapKind::Roughness:
      m.image = roughnessMap(requireFit(s));
      m.source = "results/svbrdf (GGX alpha fitted to each basis' NDF, mixed by specular-weighted weights)";
      m.units = "GGX alpha (dimensionless; glTF roughness = sqrt(alpha))";
      m.colour_space = data;
      break;
  }
  return m;
}

ExportReport exportSession(const Session& s, const fs::path& out, const ExportOptions& o, const ProgressFn& progress,
                           const CancelToken* cancel) {
  ExportReport rep;
  validateOptions(o);
  if (o.format == Format::Ptm) {
    exportPtm(s, out, o, rep, progress, cancel);
    return rep;
  }
  if (o.format == Format::Dzi) {
    exportDzi(s, out, o, rep);
    return rep;
  }
  if (o.format == Format::Report) {
    exportReport(s, out, o, rep, progress);
    return rep;
  }
  if (o.format == Format::Glb) {
    exportGlb(s, out, o, rep);
    return rep;
  }
  if (!isMeshFormat(o.format)) {
    if (o.map == MapKind::Weights && o.basis < 0) {
      const int n = basisCount(s);
      if (n == 0) missing(s, weightsFile(0).string(), "fit (basis weights)", "fit");
      for (int k = 0; k < n; ++k) {
        fs::path p = out;
        p.replace_filename(out.stem().string() + "_" + std::to_string(k) + out.extension().string());
        writeMap(s, loadMap(s, MapKind::Weights, k), MapKind::Weights, o.format, p, rep);
      }
    } else {
      writeMap(s, loadMap(s, o.map, o.basis < 0 ? 0 : o.basis), o.map, o.format, out, rep);
    }
    return rep;
  }
  checkWritable(out);
  int N = o.decimate;
  if (o.format == Format::Stl) {
    if (!s.hasResult("height_um.exr")) missing(s, "height_um.exr", "heights", "integrate");
    const auto hd = readExrHeader(s.resultsDir() / "height_um.exr");
    auto tris = [&](int n) { return 2ull * std::uint64_t(gridCount(hd.width, n) - 1) * std::uint64_t(gridCount(hd.height, n) - 1); };
    const int asked = N;
    while (tris(N) > o.stl_max_triangles && gridCount(hd.width, N + 1) >= 2 && gridCount(hd.height, N + 1) >= 2) ++N;
    if (tris(N) > o.stl_max_triangles)
      throw InputError(out.string(), "", "the mesh has more triangles than STL's 32-bit count can hold");
    if (N != asked)
      rep.messages.push_back("STL holds at most " + std::to_string(o.stl_max_triangles) + " triangles: " +
                             std::to_string(tris(asked)) + " at --decimate " + std::to_string(asked) +
                             ", so the mesh was decimated to every " + std::to_string(N) + "th pixel (" +
                             std::to_string(tris(N)) + " triangles)");
  }
  cv::Mat texture;
  const Grid g = buildGrid(s, N, o.exaggerate, o.format == Format::Ply, o.format == Format::Obj ? &texture : nullptr);
  rep.decimate = N;
  rep.vertices = std::uint64_t(g.gw) * std::uint64_t(g.gh);
  rep.triangles = g.triangles();
  if (o.format == Format::Ply) {
    writeFileAtomic(out, plyBytes(s, g));
    rep.files.push_back(out);
  } else if (o.format == Format::Stl) {
    writeFileAtomic(out, stlBytes(s, g));
    rep.files.push_back(out);
  } else {
    writeObj(s, g, texture, out, rep);
  }
  return rep;
}

}  // namespace md::exporting
