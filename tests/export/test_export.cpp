// Exports (core/export, `microdome export`): every file is read back by a small reader of our own
// (PLY, STL, OBJ) or through core/image (EXR, PNG, TIFF) and checked against the session's results.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "core/export/export.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"
#include "export/export_fixture.hpp"

using namespace md;
using namespace md::exporting;
using namespace md::test_export;
namespace fs = std::filesystem;

namespace {

// ---- small readers ----
struct Mesh {
  std::vector<float> pos, nrm;
  std::vector<std::uint8_t> rgb;
  std::vector<std::array<std::uint32_t, 3>> tri;
  std::vector<std::array<float, 3>> triNormal;  // STL
  std::vector<std::string> comments;
};

template <class T>
T get(const std::string& b, size_t& at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  at += sizeof(T);
  return v;
}

Mesh readPly(const fs::path& p) {
  const std::string b = slurp(p);
  const size_t end = b.find("end_header\n");
  EXPECT_NE(end, std::string::npos);
  std::istringstream hd(b.substr(0, end));
  std::string line;
  size_t nv = 0, nf = 0;
  std::vector<std::string> props;
  bool format_ok = false;
  while (std::getline(hd, line)) {
    std::istringstream ls(line);
    std::string w;
    ls >> w;
    if (w == "format") format_ok = line == "format binary_little_endian 1.0";
    if (w == "element") {
      std::string what;
      ls >> what;
      (what == "vertex" ? nv : nf) = std::stoul(ls.str().substr(ls.str().rfind(' ') + 1));
    }
    if (w == "property" && line.find("list") == std::string::npos) {
      std::string type, name;
      ls >> type >> name;
      props.push_back(type + " " + name);
    }
  }
  EXPECT_TRUE(format_ok);
  Mesh m;
  size_t at = end + std::strlen("end_header\n");
  const bool colours = props.size() == 9;
  EXPECT_TRUE(props.size() == 6 || props.size() == 9);
  EXPECT_EQ(props[0], "float x");
  EXPECT_EQ(props[3], "float nx");
  if (colours) {
    EXPECT_EQ(props[6], "uchar red");
  }
  for (size_t v = 0; v < nv; ++v) {
    for (int k = 0; k < 3; ++k) m.pos.push_back(get<float>(b, at));
    for (int k = 0; k < 3; ++k) m.nrm.push_back(get<float>(b, at));
    if (colours)
      for (int k = 0; k < 3; ++k) m.rgb.push_back(get<std::uint8_t>(b, at));
  }
  for (size_t f = 0; f < nf; ++f) {
    EXPECT_EQ(get<std::uint8_t>(b, at), 3);
    std::array<std::uint32_t, 3> t{};
    for (auto& i : t) i = get<std::uint32_t>(b, at);
    m.tri.push_back(t);
  }
  EXPECT_EQ(at, b.size());
  m.comments.push_back(b.substr(0, end));
  return m;
}

Mesh readStl(const fs::path& p) {
  const std::string b = slurp(p);
  EXPECT_GE(b.size(), 84u);
  EXPECT_NE(b.substr(0, 5), "solid");
  size_t at = 80;
  const auto n = get<std::uint32_t>(b, at);
  EXPECT_EQ(b.size(), 84u + 50u * n);
  Mesh m;
  for (std::uint32_t t = 0; t < n; ++t) {
    std::array<float, 3> fn{};
    for (auto& v : fn) v = get<float>(b, at);
    m.triNormal.push_back(fn);
    std::array<std::uint32_t, 3> idx{};
    for (int k = 0; k < 3; ++k) {
      idx[size_t(k)] = std::uint32_t(m.pos.size() / 3);
      for (int j = 0; j < 3; ++j) m.pos.push_back(get<float>(b, at));
    }
    m.tri.push_back(idx);
    (void)get<std::uint16_t>(b, at);
  }
  m.comments.push_back(b.substr(0, 80));
  return m;
}

struct Obj {
  std::vector<float> v, vt, vn;
  std::vector<std::array<int, 9>> f;
  std::string mtllib, usemtl;
};

Obj readObj(const fs::path& p) {
  std::ifstream in(p);
  Obj o;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string w;
    ls >> w;
    float a, b, c;
    if (w == "v") ls >> a >> b >> c, o.v.insert(o.v.end(), {a, b, c});
    else if (w == "vt") ls >> a >> b, o.vt.insert(o.vt.end(), {a, b});
    else if (w == "vn") ls >> a >> b >> c, o.vn.insert(o.vn.end(), {a, b, c});
    else if (w == "mtllib") ls >> o.mtllib;
    else if (w == "usemtl") ls >> o.usemtl;
    else if (w == "f") {
      std::array<int, 9> f{};
      for (int k = 0; k < 3; ++k) {
        std::string t;
        ls >> t;
        char s1, s2;
        std::istringstream ts(t);
        ts >> f[size_t(3 * k)] >> s1 >> f[size_t(3 * k + 1)] >> s2 >> f[size_t(3 * k + 2)];
      }
      o.f.push_back(f);
    }
  }
  return o;
}

float xOf(int c) { return float((c + 0.5 - W * 0.5) * kPitch); }
float yOf(int r) { return float((H * 0.5 - r - 0.5) * kPitch); }

}  // namespace

TEST(ExportMaps, ExrHeightNormalsWeightsCarryValuesAndMetadata) {
  TempDir t;
  Session s = makeSession(t.path / "S", true, true);
  ExportOptions o;
  o.format = Format::Exr;
  o.map = MapKind::Height;
  exportSession(s, t.path / "h.exr", o);
  ExrHeaderInfo hi;
  const cv::Mat h = readExr(t.path / "h.exr", std::nullopt, &hi);
  ASSERT_EQ(h.size(), cv::Size(W, H));
  EXPECT_EQ(h.at<float>(5, 7), heightAt(5, 7));
  EXPECT_DOUBLE_EQ(hi.numbers.at("microdome.pixel_pitch_um"), kPitch);
  EXPECT_EQ(hi.strings.at("microdome.units"), "um");
  EXPECT_EQ(hi.strings.at("microdome.map"), "height");
  EXPECT_TRUE(hi.strings.count("microdome.colour_space"));

  o.map = MapKind::Normals;
  exportSession(s, t.path / "n.exr", o);
  EXPECT_EQ(cv::norm(readExr(t.path / "n.exr"), s.readResultExr("normals"), cv::NORM_INF), 0.0);

  o.map = MapKind::Weights;
  const auto rep = exportSession(s, t.path / "w.exr", o);
  ASSERT_EQ(rep.files.size(), 2u);
  EXPECT_EQ(cv::norm(readExr(t.path / "w_1.exr"), s.readResultExr("svbrdf/weights_1"), cv::NORM_INF), 0.0);
  // a weight map beyond the fit's K (bases.json) is not exported
  s.writeResultExr("svbrdf/weights_2", s.readResultExr("svbrdf/weights_0"));
  EXPECT_EQ(basisCount(s), 2);
  EXPECT_EQ(exportSession(s, t.path / "v.exr", o).files.size(), 2u);
  o.basis = 0;
  exportSession(s, t.path / "w0.exr", o);
  EXPECT_EQ(cv::norm(readExr(t.path / "w0.exr"), s.readResultExr("svbrdf/weights_0"), cv::NORM_INF), 0.0);
}

TEST(ExportMaps, AlbedoIsTheFitsWhenThereIsOneElsePhotometricStereos) {
  TempDir t;
  const Session fitted = makeSession(t.path / "F", true, true);
  const cv::Mat a = loadMap(fitted, MapKind::Albedo).image;
  const float w0 = 7.0f / float(W - 1);
  EXPECT_NEAR(a.at<cv::Vec3f>(3, 7)[0], 200 * w0 + 20 * (1 - w0), 1e-3);
  EXPECT_NEAR(a.at<cv::Vec3f>(3, 7)[2], 50 * w0 + 80 * (1 - w0), 1e-3);
  const Session ps = makeSession(t.path / "P", true, false);
  const auto m = loadMap(ps, MapKind::Albedo);
  EXPECT_EQ(m.source, "results/albedo_ps.exr");
  EXPECT_EQ(m.image.at<cv::Vec3f>(3, 7), cv::Vec3f(107.f, 53.f, 10.f));
}

TEST(ExportMaps, Png16AndTiff16DecodeThroughTheirSidecars) {
  TempDir t;
  const Session s = makeSession(t.path / "S", true, true);
  for (Format f : {Format::Png16, Format::Tiff16})
    for (MapKind k : {MapKind::Height, MapKind::Normals, MapKind::Albedo}) {
      ExportOptions o;
      o.format = f;
      o.map = k;
      const fs::path out = t.path / (mapName(k) + (f == Format::Png16 ? ".png" : ".tif"));
      exportSession(s, out, o);
      const Json side = Json::parse(slurp(out.string() + ".json"));
      EXPECT_DOUBLE_EQ(side.at("pixel_pitch_um").get<double>(), kPitch);
      EXPECT_FALSE(side.at("units").get<std::string>().empty());
      EXPECT_FALSE(side.at("colour_space").get<std::string>().empty());
      const cv::Mat stored = readImageAnyDepth(out);
      ASSERT_EQ(stored.depth(), CV_16U);
      const cv::Mat truth = loadMap(s, k).image;
      ASSERT_EQ(stored.size(), truth.size());
      ASSERT_EQ(stored.channels(), truth.channels());
      const auto off = side.at("encoding").at("offset").get<std::vector<double>>();
      const auto sc = side.at("encoding").at("scale").get<std::vector<double>>();
      const int ch = truth.channels();
      double worst = 0;
      for (int r = 0; r < H; ++r)
        for (int c = 0; c < W; ++c)
          for (int j = 0; j < ch; ++j) {
            const double v = off[size_t(j)] + sc[size_t(j)] * stored.ptr<std::uint16_t>(r)[c * ch + j] / 65535.0;
            worst = std::max(worst, std::abs(v - double(truth.ptr<float>(r)[c * ch + j])) / sc[size_t(j)]);
          }
      EXPECT_LE(worst, 0.51 / 65535.0 + 1e-9) << out;
    }
}

TEST(ExportMeshes, PlyHoldsMicrometrePositionsNormalsColoursAndFaces) {
  TempDir t;
  const Session s = makeSession(t.path / "S", true, true);
  ExportOptions o;
  o.format = Format::Ply;
  const auto rep = exportSession(s, t.path / "m.ply", o);
  const Mesh m = readPly(t.path / "m.ply");
  ASSERT_EQ(m.pos.size(), size_t(3 * W * H));
  ASSERT_EQ(m.rgb.size(), size_t(3 * W * H));
  EXPECT_EQ(m.tri.size(), size_t(2 * (W - 1) * (H - 1)));
  EXPECT_EQ(rep.triangles, m.tri.size());
  const cv::Mat n = s.readResultExr("normals");
  for (int r : {0, 6, H - 1})
    for (int c : {0, 11, W - 1}) {
      const size_t v = size_t(r * W + c);
      EXPECT_FLOAT_EQ(m.pos[3 * v], xOf(c));
      EXPECT_FLOAT_EQ(m.pos[3 * v + 1], yOf(r));
      EXPECT_FLOAT_EQ(m.pos[3 * v + 2], heightAt(r, c));
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(m.nrm[3 * v + size_t(k)], n.at<cv::Vec3f>(r, c)[k], 1e-6);
    }
  // extent: (W - 1) pixel pitches in x
  EXPECT_FLOAT_EQ(m.pos[3 * size_t(W - 1)] - m.pos[0], float((W - 1) * kPitch));
  // faces: indices in range, counter-clockwise seen from +z (the camera)
  for (const auto& tr : m.tri) {
    for (auto i : tr) ASSERT_LT(i, size_t(W * H));
    const float ux = m.pos[3 * tr[1]] - m.pos[3 * tr[0]], uy = m.pos[3 * tr[1] + 1] - m.pos[3 * tr[0] + 1];
    const float vx = m.pos[3 * tr[2]] - m.pos[3 * tr[0]], vy = m.pos[3 * tr[2] + 1] - m.pos[3 * tr[0] + 1];
    EXPECT_GT(ux * vy - uy * vx, 0.f);
  }
  // colours follow the albedo: basis 0 (red) grows to the right
  EXPECT_GT(m.rgb[3 * size_t(W - 1)], m.rgb[0]);
  EXPECT_NE(m.comments[0].find("pixel_pitch_um 1.5"), std::string::npos);
}

TEST(ExportMeshes, DecimationTakesEveryNthPixel) {
  TempDir t;
  const Session s = makeSession(t.path / "S", true, false);
  ExportOptions o;
  o.format = Format::Ply;
  o.decimate = 3;
  exportSession(s, t.path / "m.ply", o);
  const Mesh m = readPly(t.path / "m.ply");
  const int gw = (W - 1) / 3 + 1, gh = (H - 1) / 3 + 1;  // 7 x 5
  ASSERT_EQ(m.pos.size(), size_t(3 * gw * gh));
  EXPECT_EQ(m.tri.size(), size_t(2 * (gw - 1) * (gh - 1)));
  const size_t v = size_t(2 * gw + 4);  // grid (2, 4) = pixel (6, 12)
  EXPECT_FLOAT_EQ(m.pos[3 * v], xOf(12));
  EXPECT_FLOAT_EQ(m.pos[3 * v + 1], yOf(6));
  EXPECT_FLOAT_EQ(m.pos[3 * v + 2], heightAt(6, 12));
}

TEST(ExportMeshes, StlTrianglesAndTheirCountLimit) {
  TempDir t;
  const Session s = makeSession(t.path / "S", true, false);
  ExportOptions o;
  o.format = Format::Stl;
  exportSession(s, t.path / "m.stl", o);
  const Mesh m = readStl(t.path / "m.stl");
  ASSERT_EQ(m.tri.size(), size_t(2 * (W - 1) * (H - 1)));
  // the first triangle: pixels (0,0), (1,0), (0,1) (row, col)
  EXPECT_FLOAT_EQ(m.pos[0], xOf(0));
  EXPECT_FLOAT_EQ(m.pos[2], heightAt(0, 0));
  EXPECT_FLOAT_EQ(m.pos[4], yOf(1));
  EXPECT_FLOAT_EQ(m.pos[5], heightAt(1, 0));
  EXPECT_FLOAT_EQ(m.pos[6], xOf(1));
  EXPECT_FLOAT_EQ(m.pos[8], heightAt(0, 1));
  for (const auto& fn : m.triNormal) {
    EXPECT_NEAR(fn[0] * fn[0] + fn[1] * fn[1] + fn[2] * fn[2], 1.0, 1e-5);
    EXPECT_GT(fn[2], 0.f);
  }
  // beyond the count the format holds, the mesh is decimated with a message
  o.stl_max_triangles = 100;
  const auto rep = exportSession(s, t.path / "d.stl", o);
  EXPECT_LE(readStl(t.path / "d.stl").tri.size(), 100u);
  EXPECT_GT(rep.decimate, 1);
  ASSERT_EQ(rep.messages.size(), 1u);
  EXPECT_NE(rep.messages[0].find("decimated"), std::string::npos);
  o.stl_max_triangles = 1;
  EXPECT_THROW(exportSession(s, t.path / "x.stl", o), InputError);
}

TEST(ExportMeshes, ObjWithMtlAndTexture) {
  TempDir t;
  const Session s = makeSession(t.path / "S", true, true);
  ExportOptions o;
  o.format = Format::Obj;
  o.decimate = 2;
  exportSession(s, t.path / "m.obj", o);
  const Obj ob = readObj(t.path / "m.obj");
  const int gw = (W - 1) / 2 + 1, gh = (H - 1) / 2 + 1;
  ASSERT_EQ(ob.v.size(), size_t(3 * gw * gh));
  EXPECT_EQ(ob.vt.size(), size_t(2 * gw * gh));
  EXPECT_EQ(ob.vn.size(), size_t(3 * gw * gh));
  EXPECT_EQ(ob.f.size(), size_t(2 * (gw - 1) * (gh - 1)));
  const size_t v = size_t(3 * gw + 5);  // pixel (6, 10)
  EXPECT_NEAR(ob.v[3 * v], xOf(10), 1e-5);
  EXPECT_NEAR(ob.v[3 * v + 1], yOf(6), 1e-5);
  EXPECT_NEAR(ob.v[3 * v + 2], heightAt(6, 10), 1e-5);
  EXPECT_NEAR(ob.vt[2 * v], (10 + 0.5) / W, 1e-6);
  for (const auto& f : ob.f)
    for (int k : f) ASSERT_TRUE(k >= 1 && k <= gw * gh);
  EXPECT_EQ(ob.mtllib, "m.mtl");
  const std::string mtl = slurp(t.path / "m.mtl");
  EXPECT_NE(mtl.find("newmtl " + ob.usemtl), std::string::npos);
  EXPECT_NE(mtl.find("map_Kd m.png"), std::string::npos);
  EXPECT_THROW(exportSession(s, t.path / "m.png", o), InputError);
  const cv::Mat tex = readImageAnyDepth(t.path / "m.png");
  EXPECT_EQ(tex.size(), cv::Size(W, H));
  EXPECT_EQ(tex.channels(), 3);
}

TEST(ExportBadInput, MissingResultsNameTheStepAndUnwritablePathsAreNamed) {
  TempDir t;
  const Session s = makeSession(t.path / "S", false, false);
  ExportOptions o;
  o.format = Format::Ply;
  try {
    exportSession(s, t.path / "m.ply", o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("microdome integrate"), std::string::npos) << e.what();
  }
  o.format = Format::Exr;
  o.map = MapKind::Weights;
  try {
    exportSession(s, t.path / "w.exr", o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("microdome fit"), std::string::npos) << e.what();
  }
  o.map = MapKind::Normals;
  const fs::path bad = t.path / "no-such-folder" / "n.exr";
  try {
    exportSession(s, bad, o);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
  }
}

namespace {
std::string cli() { return std::string(MICRODOME_BINARY_DIR) + "/app/cli/microdome"; }
int run(const std::string& args, const fs::path& log) {
  const int rc = std::system((cli() + " " + args + " > " + log.string() + " 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST(ExportCli, SimulatedSessionExportsAndExitCodes) {
  TempDir t;
  const std::string S = (t.path / "S").string();
  const fs::path log = t.path / "log.txt";
  ASSERT_EQ(run("simulate --out " + S + " --preset coin --size 32 --plan points --lights 12 --no-noise", log), 0) << slurp(log);
  ASSERT_EQ(run("normals " + S + " --method ps", log), 0) << slurp(log);
  // no heights yet: exit 3, naming the step
  EXPECT_EQ(run("export " + S + " --format stl --out " + (t.path / "m.stl").string(), log), 3);
  EXPECT_NE(slurp(log).find("microdome integrate"), std::string::npos) << slurp(log);
  ASSERT_EQ(run("integrate " + S + " --quiet", log), 0) << slurp(log);
  ASSERT_EQ(run("export " + S + " --format ply --out " + (t.path / "m.ply").string(), log), 0) << slurp(log);
  const Session s = Session::open(S, Session::Mode::ReadOnly);
  const cv::Mat h = s.readResultExr("height_um");
  const double pitch = s.rig().camera.pixel_pitch_um;
  const Mesh m = readPly(t.path / "m.ply");
  ASSERT_EQ(m.pos.size(), size_t(3 * 32 * 32));
  EXPECT_EQ(m.rgb.size(), m.pos.size());  // colours from albedo_ps
  const size_t v = size_t(9 * 32 + 20);
  EXPECT_FLOAT_EQ(m.pos[3 * v], float((20 + 0.5 - 16) * pitch));
  EXPECT_FLOAT_EQ(m.pos[3 * v + 1], float((16 - 9 - 0.5) * pitch));
  EXPECT_FLOAT_EQ(m.pos[3 * v + 2], h.at<float>(9, 20));
  ASSERT_EQ(run("export " + S + " --format png16 --map height --out " + (t.path / "h.png").string(), log), 0) << slurp(log);
  EXPECT_TRUE(fs::exists(t.path / "h.png.json"));
  // no fit: weights say which step to run
  EXPECT_EQ(run("export " + S + " --format exr --map weights --out " + (t.path / "w.exr").string(), log), 3);
  EXPECT_NE(slurp(log).find("microdome fit"), std::string::npos) << slurp(log);
  // an unwritable path: exit 4, named
  const std::string bad = (t.path / "missing" / "m.obj").string();
  EXPECT_EQ(run("export " + S + " --format obj --out " + bad, log), 4);
  EXPECT_NE(slurp(log).find(bad), std::string::npos) << slurp(log);
  // usage
  EXPECT_EQ(run("export " + S + " --format exr --out " + (t.path / "x.exr").string(), log), 2);
}
