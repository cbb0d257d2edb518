// The exports other tools open (core/export): specular and roughness maps against the GGX lobes the
// fit was made of, the glTF binary parsed chunk by chunk, the PTM written, read and evaluated, the
// DeepZoom pyramid's levels and tiles, the HTML report, and the option table the CLI and the
// studio's dialog share.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <fstream>
#include <iomanip>
#include <regex>
#include <sys/wait.h>

#include "core/export/export.hpp"
#include "core/export/options.hpp"
#include "core/export/pbr.hpp"
#include "core/export/ptm.hpp"
#include "core/image/exr_io.hpp"
#include "core/relight/render.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"
#include "export/export_fixture.hpp"

using namespace md;
using namespace md::exporting;
using namespace md::test_export;
namespace fs = std::filesystem;

namespace {

template <class T>
T rd(const std::string& b, size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}

double expectedAlpha(int c) {
  const double w0 = double(c) / (W - 1), w1 = 1 - w0;
  const double s0 = w0 * kSpec0, s1 = w1 * kSpec1 * 0.9;  // basis 1: mean Fresnel 0.9
  return (s0 * kAlpha0 + s1 * kAlpha1) / (s0 + s1);
}

std::string cli() { return std::string(MICRODOME_BINARY_DIR) + "/app/cli/microdome"; }
int run(const std::string& args, const fs::path& log) {
  const int rc = std::system((cli() + " " + args + " > " + log.string() + " 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST(ExportPbr, EffectiveAlphaRecoversTabulatedGgxLobes) {
  for (double a : {0.05, 0.15, 0.4, 0.8}) {
    const auto b = ggxBasis({0.5, 0.5, 0.5}, 1.0, a);
    EXPECT_NEAR(effectiveGgxAlpha(b.ndf), a, 0.02 * a) << "alpha " << a;
  }
  // a Beckmann lobe of slope RMS 0.2 has a GGX alpha near it (same peak 1 / (pi alpha^2))
  const auto beck = svbrdf::makeBeckmannBasis({0.5, 0.5, 0.5}, 1.0, 0.2);
  EXPECT_NEAR(effectiveGgxAlpha(beck.ndf), 0.2, 0.04);
}

TEST(ExportPbr, SpecularAndRoughnessMapsFollowTheBasesAndWeights) {
  TempDir t;
  const Session s = makeFitSession(t.path / "S");
  ExportOptions o;
  o.format = Format::Exr;
  o.map = MapKind::Roughness;
  exportSession(s, t.path / "rough.exr", o);
  o.map = MapKind::Specular;
  exportSession(s, t.path / "spec.exr", o);
  const cv::Mat r = readExr(t.path / "rough.exr"), sp = readExr(t.path / "spec.exr");
  ASSERT_EQ(r.channels(), 1);
  ASSERT_EQ(sp.channels(), 3);
  for (int c : {0, 5, 10, 19}) {
    EXPECT_NEAR(r.at<float>(7, c), expectedAlpha(c), 0.02 * expectedAlpha(c)) << "col " << c;
    const double w0 = double(c) / (W - 1);
    const cv::Vec3d F1(0.8, 0.9, 1.0);
    for (int ch = 0; ch < 3; ++ch)
      EXPECT_NEAR(sp.at<cv::Vec3f>(3, c)[ch], w0 * kSpec0 + (1 - w0) * kSpec1 * F1[ch], 1e-5);
  }
  const auto hd = readExrHeader(t.path / "rough.exr");
  EXPECT_EQ(hd.strings.at("microdome.map"), "roughness");
  // 16-bit PNG with its sidecar's encoding gives the same values
  o.format = Format::Png16;
  o.map = MapKind::Roughness;
  exportSession(s, t.path / "rough.png", o);
  const Json side = readJsonFile(t.path / "rough.png.json");
  const cv::Mat p = cv::imread((t.path / "rough.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(p.type(), CV_16UC1);
  const double v = side["encoding"]["offset"][0].get<double>() +
                   side["encoding"]["scale"][0].get<double>() * p.at<std::uint16_t>(7, 10) / 65535.0;
  EXPECT_NEAR(v, r.at<float>(7, 10), 1e-4);
}

TEST(ExportGlb, ChunksJsonAccessorsAndTexturesAreConsistent) {
  TempDir t;
  const Session s = makeFitSession(t.path / "S");
  ExportOptions o;
  o.format = Format::Glb;
  o.decimate = 2;
  const fs::path out = t.path / "m.glb";
  const auto rep = exportSession(s, out, o);
  const std::string b = slurp(out);
  ASSERT_GE(b.size(), 28u);
  EXPECT_EQ(rd<std::uint32_t>(b, 0), 0x46546C67u);  // "glTF"
  EXPECT_EQ(rd<std::uint32_t>(b, 4), 2u);
  EXPECT_EQ(rd<std::uint32_t>(b, 8), b.size());
  const std::uint32_t jlen = rd<std::uint32_t>(b, 12);
  EXPECT_EQ(rd<std::uint32_t>(b, 16), 0x4E4F534Au);  // "JSON"
  EXPECT_EQ(jlen % 4, 0u);
  const Json j = Json::parse(b.substr(20, jlen));
  const size_t binAt = 20 + jlen;
  const std::uint32_t blen = rd<std::uint32_t>(b, binAt);
  EXPECT_EQ(rd<std::uint32_t>(b, binAt + 4), 0x004E4942u);  // "BIN\0"
  EXPECT_EQ(binAt + 8 + blen, b.size());
  const std::string bin = b.substr(binAt + 8, blen);
  EXPECT_EQ(j["asset"]["version"], "2.0");
  EXPECT_EQ(j["buffers"][0]["byteLength"].get<size_t>(), size_t(blen));
  for (const auto& v : j["bufferViews"]) {
    EXPECT_LE(v["byteOffset"].get<size_t>() + v["byteLength"].get<size_t>(), size_t(blen));
    EXPECT_EQ(v["byteOffset"].get<size_t>() % 4, 0u);
  }
  const int gw = gridCount(W, 2), gh = gridCount(H, 2);
  const auto& prim = j["meshes"][0]["primitives"][0];
  const auto& acc = j["accessors"];
  const auto& pa = acc[prim["attributes"]["POSITION"].get<int>()];
  EXPECT_EQ(pa["count"].get<int>(), gw * gh);
  EXPECT_EQ(acc[prim["attributes"]["NORMAL"].get<int>()]["count"].get<int>(), gw * gh);
  EXPECT_EQ(acc[prim["attributes"]["TEXCOORD_0"].get<int>()]["count"].get<int>(), gw * gh);
  EXPECT_EQ(acc[prim["indices"].get<int>()]["count"].get<int>(), 6 * (gw - 1) * (gh - 1));
  EXPECT_EQ(rep.triangles, std::uint64_t(2 * (gw - 1) * (gh - 1)));
  // accessors fit their views
  for (const auto& a : acc) {
    const auto& v = j["bufferViews"][a["bufferView"].get<int>()];
    const size_t comps = a["type"] == "SCALAR" ? 1 : a["type"] == "VEC2" ? 2 : a["type"] == "VEC3" ? 3 : 4;
    EXPECT_LE(a["count"].get<size_t>() * comps * 4, v["byteLength"].get<size_t>());
  }
  // positions in metres in glTF's frame: (x, height, -y); vertex (r, c) of the grid
  const size_t posAt = j["bufferViews"][pa["bufferView"].get<int>()]["byteOffset"].get<size_t>();
  float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
  for (int v = 0; v < gw * gh; ++v)
    for (int k = 0; k < 3; ++k) {
      const float x = rd<float>(bin, posAt + size_t(12 * v + 4 * k));
      lo[k] = std::min(lo[k], x);
      hi[k] = std::max(hi[k], x);
    }
  for (int k = 0; k < 3; ++k) {
    EXPECT_FLOAT_EQ(pa["min"][k].get<float>(), lo[k]);
    EXPECT_FLOAT_EQ(pa["max"][k].get<float>(), hi[k]);
  }
  const int vr = 3, vc = 4;  // pixel (6, 8)
  const size_t vi = size_t(vr * gw + vc);
  EXPECT_NEAR(rd<float>(bin, posAt + 12 * vi), (8 + 0.5 - W / 2.0) * kPitch * 1e-6, 1e-12);
  EXPECT_NEAR(rd<float>(bin, posAt + 12 * vi + 4), heightAt(6, 8) * 1e-6, 1e-12);
  EXPECT_NEAR(rd<float>(bin, posAt + 12 * vi + 8), -((H / 2.0 - 6 - 0.5) * kPitch * 1e-6), 1e-12);
  EXPECT_DOUBLE_EQ(j["nodes"][0]["extras"]["pixel_pitch_um"].get<double>(), kPitch);
  EXPECT_EQ(j["nodes"][0]["extras"]["units"], "m");
  // the three textures decode as PNG at the maps' size
  const auto& mat = j["materials"][0];
  auto image = [&](int tex) {
    const int img = j["textures"][tex]["source"].get<int>();
    EXPECT_EQ(j["images"][img]["mimeType"], "image/png");
    const auto& v = j["bufferViews"][j["images"][img]["bufferView"].get<int>()];
    const std::string bytes = bin.substr(v["byteOffset"].get<size_t>(), v["byteLength"].get<size_t>());
    cv::Mat m = cv::imdecode(std::vector<uchar>(bytes.begin(), bytes.end()), cv::IMREAD_COLOR);
    EXPECT_EQ(m.size(), cv::Size(W, H));
    if (!m.empty()) cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
    return m;
  };
  const cv::Mat base = image(mat["pbrMetallicRoughness"]["baseColorTexture"]["index"].get<int>());
  const cv::Mat mr = image(mat["pbrMetallicRoughness"]["metallicRoughnessTexture"]["index"].get<int>());
  const cv::Mat nt = image(mat["normalTexture"]["index"].get<int>());
  ASSERT_FALSE(base.empty() || mr.empty() || nt.empty());
  // albedo: basis 0 is red, weighted by column: red grows to the right, blue falls
  EXPECT_GT(base.at<cv::Vec3b>(5, 18)[0], base.at<cv::Vec3b>(5, 1)[0]);
  EXPECT_LT(base.at<cv::Vec3b>(5, 18)[2], base.at<cv::Vec3b>(5, 1)[2]);
  for (int c : {0, 9, 19}) {
    EXPECT_NEAR(mr.at<cv::Vec3b>(4, c)[1], std::sqrt(expectedAlpha(c)) * 255.0, 2.5) << "roughness, col " << c;
    EXPECT_EQ(mr.at<cv::Vec3b>(4, c)[2], 0) << "metallic";
  }
  // the normal map, turned back into the stage frame with the tangent frame of the mesh (T along
  // +x, B = N x T, N from the heights at the decimation step), gives the measured normal
  const cv::Mat nm = s.readResultExr("normals");
  for (auto [r, c] : {std::pair{6, 8}, std::pair{2, 15}, std::pair{11, 3}}) {
    auto hgt = [&](int rr, int cc) { return double(heightAt(std::clamp(rr, 0, H - 1), std::clamp(cc, 0, W - 1))); };
    const int c0 = std::max(c - 2, 0), c1 = std::min(c + 2, W - 1), r0 = std::max(r - 2, 0), r1 = std::min(r + 2, H - 1);
    const double hx = (hgt(r, c1) - hgt(r, c0)) / ((c1 - c0) * kPitch), hy = -(hgt(r1, c) - hgt(r0, c)) / ((r1 - r0) * kPitch);
    cv::Vec3d N(-hx, -hy, 1);
    N /= cv::norm(N);
    cv::Vec3d T = cv::Vec3d(1, 0, 0) - N[0] * N;
    T /= cv::norm(T);
    const cv::Vec3d B = N.cross(T);
    const auto px = nt.at<cv::Vec3b>(r, c);
    const cv::Vec3d tv(px[0] / 127.5 - 1, px[1] / 127.5 - 1, px[2] / 127.5 - 1);
    cv::Vec3d n = tv[0] * T + tv[1] * B + tv[2] * N;
    n /= cv::norm(n);
    const cv::Vec3f m = nm.at<cv::Vec3f>(r, c);
    const double deg = std::acos(std::clamp(n.dot(cv::Vec3d(m[0], m[1], m[2])), -1.0, 1.0)) * 180 / M_PI;
    EXPECT_LT(deg, 1.0) << "pixel " << r << "," << c;
  }
  // The Khronos validator, where it is installed (MICRODOME_GLTF_VALIDATOR: the folder holding
  // node_modules/gltf-validator): no errors.
  if (const char* dir = std::getenv("MICRODOME_GLTF_VALIDATOR")) {
    const fs::path js = t.path / "validate.js";
    std::ofstream(js) << "const v=require('gltf-validator');const fs=require('fs');"
                         "v.validateBytes(new Uint8Array(fs.readFileSync(process.argv[2]))).then(r=>{"
                         "console.log(JSON.stringify(r.issues));process.exit(r.issues.numErrors?1:0);});";
    const std::string cmd = "NODE_PATH=" + std::string(dir) + "/node_modules node " + js.string() + " " + out.string() +
                            " > " + (t.path / "v.txt").string() + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(t.path / "v.txt");
  }
}

TEST(ExportPtm, WrittenReadAndEvaluatedMatchesTheFitAndTheRenders) {
  TempDir t;
  const Session s = makeFitSession(t.path / "S");
  const auto fit = svbrdf::loadSvbrdf(s);
  const auto lights = rti::hemisphereLights(64);
  ASSERT_EQ(lights.size(), 64u);
  for (const auto& l : lights) EXPECT_GE(l[2], std::sin(10 * M_PI / 180) - 1e-9);
  double exposure = 0;
  rti::Ptm fitted = rti::fitLrgbPtm(fit, s.rig(), lights, &exposure);
  EXPECT_GT(exposure, 0);
  const rti::Ptm inMemory = fitted;
  const fs::path p = t.path / "x.ptm";
  rti::writePtm(p, fitted);
  const std::string bytes = slurp(p);
  EXPECT_EQ(bytes.rfind("PTM_1.2\nPTM_FORMAT_LRGB\n20\n14\n", 0), 0u);
  const size_t header = bytes.size() - size_t(W * H * 9);
  EXPECT_LT(header, 200u);
  const rti::Ptm back = rti::readPtm(p);
  ASSERT_EQ(back.width, W);
  ASSERT_EQ(back.height, H);
  ASSERT_EQ(back.kind, rti::Ptm::Kind::Lrgb);
  // coefficients within one quantisation step of the fit's; colours identical
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      for (int i = 0; i < 6; ++i)
        ASSERT_NEAR(back.coeffs[0].ptr<float>(r)[6 * c + i], inMemory.coeffs[0].ptr<float>(r)[6 * c + i],
                    back.scale[size_t(i)] * 1.01)
            << r << "," << c << " a" << i;
      ASSERT_EQ(back.rgb.at<cv::Vec3b>(r, c), inMemory.rgb.at<cv::Vec3b>(r, c));
    }
  // evaluated at a light: the read PTM against the fit of the data, and against the render itself
  const cv::Vec3d L = lights[17];
  const cv::Mat e1 = rti::evaluatePtm(back, L[0], L[1]), e0 = rti::evaluatePtm(inMemory, L[0], L[1]);
  double maxd = 0;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c)
      for (int k = 0; k < 3; ++k) maxd = std::max(maxd, double(std::abs(e1.at<cv::Vec3f>(r, c)[k] - e0.at<cv::Vec3f>(r, c)[k])));
  EXPECT_LT(maxd, 0.02);
  relight::RenderLight rl;
  rl.kind = relight::RenderLight::Kind::Directional;
  rl.direction = Eigen::Vector3d(L[0], L[1], L[2]);
  const cv::Mat ref = relight::render(fit, s.rig(), rl) * exposure;
  auto psnr = [&](const cv::Mat& a, const cv::Mat& b) {
    return 10 * std::log10(1.0 / (cv::norm(a, b, cv::NORM_L2SQR) / double(W * H * 3)));
  };
  // a glossy fit is beyond a biquadratic (its lobes are narrower than the polynomial can follow)
  const double glossy = psnr(e1, ref);
  EXPECT_GT(glossy, 15.0) << "glossy PTM against the render";
  // the same surface without its specular lobes: the PTM follows the renders closely
  svbrdf::Svbrdf matte = fit;
  for (auto& bb : matte.bases) bb.specular = 0;
  double ex2 = 0;
  rti::Ptm pm = rti::fitLrgbPtm(matte, s.rig(), lights, &ex2);
  rti::writePtm(t.path / "matte.ptm", pm);
  const rti::Ptm pmBack = rti::readPtm(t.path / "matte.ptm");
  const double diffuse = psnr(rti::evaluatePtm(pmBack, L[0], L[1]), relight::render(matte, s.rig(), rl) * ex2);
  EXPECT_GT(diffuse, 30.0) << "matte PTM against the render";
  std::cout << "re-read PTM against the render at light 17: PSNR " << glossy << " dB (glossy fit), " << diffuse
            << " dB (matte)\n";
}

TEST(ExportPtm, FileLayoutIsBottomRowFirstAndBadFilesAreNamed) {
  TempDir t;
  rti::Ptm p;
  p.width = 3;
  p.height = 2;
  p.coeffs = {cv::Mat::zeros(2, 3, CV_32FC(6))};
  p.rgb = cv::Mat(2, 3, CV_8UC3, cv::Scalar(10, 20, 30));
  p.rgb.at<cv::Vec3b>(1, 0) = cv::Vec3b(200, 100, 50);  // bottom-left pixel
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) p.coeffs[0].ptr<float>(r)[6 * c + 5] = float(100 * r + c);
  const fs::path f = t.path / "a.ptm";
  rti::writePtm(f, p);
  const std::string b = slurp(f);
  const size_t data = b.size() - 2 * 3 * 9;
  // the RGB block starts with the bottom-left pixel
  EXPECT_EQ(static_cast<unsigned char>(b[data + 2 * 3 * 6]), 200);
  const rti::Ptm q = rti::readPtm(f);
  EXPECT_NEAR(q.coeffs[0].ptr<float>(1)[6 * 2 + 5], 102.0f, float(q.scale[5]));
  EXPECT_NEAR(q.coeffs[0].ptr<float>(0)[5], 0.0f, float(q.scale[5]));
  EXPECT_EQ(q.rgb.at<cv::Vec3b>(1, 0), cv::Vec3b(200, 100, 50));
  // bad files name what is wrong
  auto expectInput = [&](const std::string& content, const std::string& words) {
    const fs::path bad = t.path / "bad.ptm";
    std::ofstream(bad, std::ios::binary) << content;
    try {
      rti::readPtm(bad);
      ADD_FAILURE() << "accepted: " << words;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
    }
  };
  expectInput("not a ptm\n", "PTM_1.2");
  expectInput("PTM_1.2\nPTM_FORMAT_JPEG_LRGB\n1\n1\n", "not supported");
  expectInput(b.substr(0, b.size() - 5), "truncated");
}

TEST(ExportDzi, LevelsTilesAndOverlap) {
  TempDir t;
  const Session s = makeFitSession(t.path / "S");
  ExportOptions o;
  o.format = Format::Dzi;
  o.tile_size = 8;
  o.overlap = 1;
  const fs::path out = t.path / "web" / "albedo.dzi";
  fs::create_directories(out.parent_path());
  exportSession(s, out, o);
  const std::string x = slurp(out);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(x, m, std::regex("TileSize=\"(\\d+)\"")));
  EXPECT_EQ(m[1], "8");
  ASSERT_TRUE(std::regex_search(x, m, std::regex("Overlap=\"(\\d+)\"")));
  EXPECT_EQ(m[1], "1");
  ASSERT_TRUE(std::regex_search(x, m, std::regex("Width=\"(\\d+)\" Height=\"(\\d+)\"")));
  EXPECT_EQ(m[1], "20");
  EXPECT_EQ(m[2], "14");
  EXPECT_NE(x.find("http://schemas.microsoft.com/deepzoom/2008"), std::string::npos);
  const fs::path files = t.path / "web" / "albedo_files";
  // levels 0 .. ceil(log2(20)) = 5; level L is ceil(20 / 2^(5-L)) x ceil(14 / 2^(5-L))
  int levels = 0;
  for (const auto& e : fs::directory_iterator(files)) levels += e.is_directory();
  EXPECT_EQ(levels, 6);
  for (int L = 0; L <= 5; ++L) {
    const int w = int(std::ceil(20.0 / (1 << (5 - L)))), h = int(std::ceil(14.0 / (1 << (5 - L))));
    const int cols = (w + 7) / 8, rows = (h + 7) / 8;
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(files / std::to_string(L))) ++n;
    EXPECT_EQ(n, cols * rows) << "level " << L;
    for (int c = 0; c < cols; ++c)
      for (int r = 0; r < rows; ++r) {
        const cv::Mat tile = cv::imread((files / std::to_string(L) / (std::to_string(c) + "_" + std::to_string(r) + ".png")).string());
        ASSERT_FALSE(tile.empty()) << L << "/" << c << "_" << r;
        const int x0 = std::max(0, c * 8 - 1), x1 = std::min(w, (c + 1) * 8 + 1);
        const int y0 = std::max(0, r * 8 - 1), y1 = std::min(h, (r + 1) * 8 + 1);
        EXPECT_EQ(tile.cols, x1 - x0) << L << "/" << c << "_" << r;
        EXPECT_EQ(tile.rows, y1 - y0) << L << "/" << c << "_" << r;
      }
  }
  // full resolution: neighbouring tiles share their overlapping columns
  const cv::Mat a = cv::imread((files / "5" / "0_0.png").string()), b = cv::imread((files / "5" / "1_0.png").string());
  EXPECT_EQ(cv::norm(a.col(7), b.col(0), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.col(8), b.col(1), cv::NORM_INF), 0.0);
  // the top level's columns carry the albedo: basis 0 (red) grows to the right
  EXPECT_GT(b.at<cv::Vec3b>(3, 8)[2], a.at<cv::Vec3b>(3, 1)[2]);
  // a relit pyramid of JPEG tiles; a name that is not .dzi is refused
  o.image = "relit";
  o.tile_format = "jpg";
  exportSession(s, t.path / "web" / "relit.dzi", o);
  EXPECT_TRUE(fs::exists(t.path / "web" / "relit_files" / "0" / "0_0.jpg"));
  EXPECT_THROW(exportSession(s, t.path / "web" / "x.png", o), InputError);
}

TEST(ExportReport, FolderWithImagesFiguresCalibrationAndHistory) {
  TempDir t;
  Session s = makeFitSession(t.path / "S");
  s.addHistory("fit", Json{{"k", 2}});
  Json fj{{"K", 2},
          {"k_selection", Json::array({Json{{"K", 1}, {"cv_error", 0.25}}, Json{{"K", 2}, {"cv_error", 0.125}}})},
          {"iterations", Json::array({Json{{"train_rmse", 0.5}, {"cv_rmse", 0.75}, {"heldout_rmse", 0.8125}, {"kept", true}}})},
          {"heldout_conditions", Json::array({"L001", "L002"})}};
  s.writeResultJson("svbrdf/fit", fj);
  ExportOptions o;
  o.format = Format::Report;
  const fs::path out = t.path / "report";
  exportSession(s, out, o);
  const std::string html = slurp(out / "index.html");
  for (const std::string img : {"albedo.png", "normals.png", "relit.png", "height.png", "height_colourbar.png"}) {
    EXPECT_NE(html.find("src=\"" + img + "\""), std::string::npos) << img;
    const cv::Mat m = cv::imread((out / img).string());
    ASSERT_FALSE(m.empty()) << img;
    if (img != "height_colourbar.png") {
      EXPECT_EQ(m.size(), cv::Size(W, H)) << img;
    }
  }
  EXPECT_NE(html.find("0.125"), std::string::npos);   // CV error at K = 2
  EXPECT_NE(html.find("0.8125"), std::string::npos);  // held-out RMSE
  EXPECT_NE(html.find("<td>fit</td>"), std::string::npos);  // history
  EXPECT_NE(html.find("No calibration applied"), std::string::npos);
  double lo = 1e9, hi = -1e9;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) lo = std::min(lo, double(heightAt(r, c))), hi = std::max(hi, double(heightAt(r, c)));
  std::ostringstream range;
  range << std::setprecision(4) << (hi - lo);
  EXPECT_NE(html.find("relief range " + range.str()), std::string::npos) << range.str();
}

TEST(ExportBadInput, MissingStepsAndUnwritablePathsAreNamed) {
  TempDir t;
  const Session noFit = makeSession(t.path / "A", false, false);
  ExportOptions o;
  auto expectStep = [&](Format f, const std::string& step, const std::string& name) {
    o.format = f;
    try {
      exportSession(noFit, t.path / name, o);
      ADD_FAILURE() << formatName(f);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("microdome " + step), std::string::npos) << e.what();
    }
  };
  expectStep(Format::Glb, "integrate", "m.glb");
  expectStep(Format::Ptm, "fit", "m.ptm");
  o.image = "relit";
  expectStep(Format::Dzi, "fit", "m.dzi");
  o.map = MapKind::Roughness;
  expectStep(Format::Exr, "fit", "r.exr");
  // an unwritable place for a report folder: a path under a file
  std::ofstream(t.path / "file") << "x";
  o.format = Format::Report;
  const fs::path bad = t.path / "file" / "report";
  try {
    exportSession(makeFitSession(t.path / "B"), bad, o);
    ADD_FAILURE();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
  }
}

TEST(ExportOptions, OneTableForLimitsHelpAndTheCli) {
  ExportOptions o;
  for (const auto& d : optionDecls()) {
    EXPECT_EQ(optionValue(o, d.name), d.default_value) << d.name;
  }
  setOption(o, "decimate", "4");
  EXPECT_EQ(o.decimate, 4);
  try {
    setOption(o, "decimate", "0");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--decimate"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[1, 4096]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(setOption(o, "exaggerate", "abc"), InputError);
  EXPECT_THROW(setOption(o, "tile-format", "gif"), InputError);
  const std::string help = optionsHelp();
  for (const auto& d : optionDecls()) EXPECT_NE(help.find("--" + d.name), std::string::npos) << d.name;
  // the CLI reads the same table
  TempDir t;
  const Session s = makeFitSession(t.path / "S");
  const fs::path log = t.path / "log.txt";
  const std::string S = s.dir().string();
  EXPECT_EQ(run("export " + S + " --format glb --exaggerate 3 --out " + (t.path / "m.glb").string(), log), 0) << slurp(log);
  EXPECT_NE(slurp(log).find("glb mesh"), std::string::npos) << slurp(log);
  EXPECT_EQ(run("export " + S + " --format ptm --decimate 2 --out " + (t.path / "m.ptm").string(), log), 2);
  EXPECT_NE(slurp(log).find("--decimate is for --format ply, stl, obj, glb"), std::string::npos) << slurp(log);
  EXPECT_EQ(run("export " + S + " --format dzi --tile-size 5 --out " + (t.path / "m.dzi").string(), log), 2);
  EXPECT_NE(slurp(log).find("--tile-size"), std::string::npos) << slurp(log);
  EXPECT_EQ(run("export " + S + " --help", log), 0);
  EXPECT_NE(slurp(log).find("--ptm-lights"), std::string::npos);
}

TEST(ExportMesh, ExaggerationScalesHeightsAndIsRecorded) {
  TempDir t;
  const Session s = makeFitSession(t.path / "S");
  ExportOptions o;
  o.format = Format::Ply;
  o.exaggerate = 3;
  exportSession(s, t.path / "m.ply", o);
  const std::string b = slurp(t.path / "m.ply");
  EXPECT_NE(b.find("comment vertical_exaggeration 3"), std::string::npos);
  const size_t at = b.find("end_header\n") + 11;
  // vertex (6, 8): x, y unchanged, z three times the height; 9 floats/bytes per vertex: xyz, n, rgb
  const size_t v = size_t(6 * W + 8), stride = 6 * 4 + 3;
  EXPECT_FLOAT_EQ(rd<float>(b, at + v * stride), float((8 + 0.5 - W / 2.0) * kPitch));
  EXPECT_FLOAT_EQ(rd<float>(b, at + v * stride + 8), 3.0f * heightAt(6, 8));
  // the measured normal with its slopes tripled
  const cv::Vec3f n = s.readResultExr("normals").at<cv::Vec3f>(6, 8);
  cv::Vec3f e(3 * n[0], 3 * n[1], n[2]);
  e /= std::sqrt(e.dot(e));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(rd<float>(b, at + v * stride + 12 + 4 * size_t(k)), e[k], 1e-6);
}

namespace {
// glTF 2.0's metallic-roughness BRDF (the specification's Appendix B) for a dielectric (metallic 0):
// Schlick Fresnel with F0 = 0.04, Lambert diffuse scaled by 1 - F, GGX D with alpha = roughness^2
// and the height-correlated Smith visibility. RGB radiance for unit irradiance from `l`.
cv::Vec3d gltfShade(const cv::Vec3d& base, double roughness, const cv::Vec3d& n, const cv::Vec3d& v, const cv::Vec3d& l) {
  const double nl = n.dot(l), nv = n.dot(v);
  if (nl <= 0 || nv <= 0) return {0, 0, 0};
  cv::Vec3d h = v + l;
  h /= cv::norm(h);
  const double nh = std::max(0.0, n.dot(h)), vh = std::abs(v.dot(h));
  const double a = roughness * roughness, a2 = a * a;
  const double F = 0.04 + 0.96 * std::pow(1 - vh, 5);
  const double D = a2 / (M_PI * std::pow(nh * nh * (a2 - 1) + 1, 2));
  const double Vis = 0.5 / (nl * std::sqrt(nv * nv * (1 - a2) + a2) + nv * std::sqrt(nl * nl * (1 - a2) + a2));
  return (base * ((1 - F) / M_PI) + cv::Vec3d(1, 1, 1) * (F * D * Vis)) * nl;
}
double srgbToLinear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

// PSNR (peak: the reference's largest value) of the .glb's material, shaded with glTF's BRDF on the
// session's measured normals, against our own render of the fit, at a directional light.
double gltfAgainstRender(const Session& s, const svbrdf::Svbrdf& fit, const fs::path& glb, const cv::Vec3d& light) {
  const std::string b = slurp(glb);
  const std::uint32_t jlen = rd<std::uint32_t>(b, 12);
  const Json j = Json::parse(b.substr(20, jlen));
  const std::string bin = b.substr(20 + jlen + 8);
  auto image = [&](int tex) {
    const auto& v = j["bufferViews"][j["images"][j["textures"][tex]["source"].get<int>()]["bufferView"].get<int>()];
    const std::string bytes = bin.substr(v["byteOffset"].get<size_t>(), v["byteLength"].get<size_t>());
    cv::Mat m = cv::imdecode(std::vector<uchar>(bytes.begin(), bytes.end()), cv::IMREAD_COLOR);
    cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
    return m;
  };
  const auto& pbr = j["materials"][0]["pbrMetallicRoughness"];
  const cv::Mat base = image(pbr["baseColorTexture"]["index"].get<int>());
  const cv::Mat mr = image(pbr["metallicRoughnessTexture"]["index"].get<int>());
  // the base colour is the albedo divided by its 99.5th percentile (of the largest channel)
  std::vector<float> mx;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const float* w = fit.weights.ptr<float>(r) + 2 * c;
      cv::Vec3d a(0, 0, 0);
      for (int k = 0; k < 2; ++k)
        for (int ch = 0; ch < 3; ++ch) a[ch] += w[k] * fit.bases[size_t(k)].diffuse_rgb[ch];
      mx.push_back(float(std::max({a[0], a[1], a[2]})));
    }
  const size_t k = std::min(mx.size() - 1, size_t(0.995 * double(mx.size())));
  std::nth_element(mx.begin(), mx.begin() + long(k), mx.end());
  const double ref = mx[k];
  relight::RenderLight rl;
  rl.kind = relight::RenderLight::Kind::Directional;
  rl.direction = Eigen::Vector3d(light[0], light[1], light[2]).normalized();
  const cv::Mat ours = relight::render(fit, s.rig(), rl);
  cv::Mat theirs(H, W, CV_32FC3);
  const cv::Vec3d l = light / cv::norm(light), v(0, 0, 1);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const auto px = base.at<cv::Vec3b>(r, c);
      const cv::Vec3d bc(srgbToLinear(px[0] / 255.0) * ref, srgbToLinear(px[1] / 255.0) * ref, srgbToLinear(px[2] / 255.0) * ref);
      const cv::Vec3f n = fit.normals.at<cv::Vec3f>(r, c);
      const cv::Vec3d sh = gltfShade(bc, mr.at<cv::Vec3b>(r, c)[1] / 255.0, cv::Vec3d(n[0], n[1], n[2]), v, l);
      theirs.at<cv::Vec3f>(r, c) = cv::Vec3f(float(sh[0]), float(sh[1]), float(sh[2]));
    }
  double peak = 0;
  cv::minMaxLoc(ours.reshape(1), nullptr, &peak);
  const double mse = cv::norm(ours, theirs, cv::NORM_L2SQR) / double(W * H * 3);
  return 10 * std::log10(peak * peak / mse);
}
}  // namespace

// The glTF material's error: the .glb shaded with glTF's own BRDF against our render of the fit.
TEST(ExportGlb, MaterialRelitWithGltfsBrdfAgainstTheFitsRender) {
  TempDir t;
  Session s = makeFitSession(t.path / "S");
  ExportOptions o;
  o.format = Format::Glb;
  exportSession(s, t.path / "glossy.glb", o);
  const auto fit = svbrdf::loadSvbrdf(s);
  // matte bases: only glTF's 4 % dielectric reflection separates the two
  svbrdf::Svbrdf matte = fit;
  for (auto& b : matte.bases) b.specular = 0;
  svbrdf::saveSvbrdf(s, matte);
  exportSession(s, t.path / "matte.glb", o);
  for (const cv::Vec3d& l : {cv::Vec3d(0.3, 0.2, 1.0), cv::Vec3d(-0.8, 0.4, 0.6)}) {
    const double pm = gltfAgainstRender(s, matte, t.path / "matte.glb", l);
    const double pg = gltfAgainstRender(s, fit, t.path / "glossy.glb", l);
    std::cout << "glTF material vs render, light (" << l[0] << ", " << l[1] << ", " << l[2] << "): matte " << pm
              << " dB, glossy " << pg << " dB\n";
    EXPECT_GT(pm, 25.0);
    EXPECT_GT(pg, 8.0);
  }
}

TEST(RtiHsh, BasisIsOrthonormalOverTheHemisphere) {
  constexpr int nt = 300, np = 600;
  std::vector<std::vector<double>> gram(16, std::vector<double>(16, 0.0));
  for (int i = 0; i < nt; ++i)
    for (int j = 0; j < np; ++j) {
      const double th = (i + 0.5) * (M_PI / 2) / nt, ph = (j + 0.5) * 2 * M_PI / np;
      const double dA = std::sin(th) * (M_PI / 2 / nt) * (2 * M_PI / np);
      const auto h = rti::hshBasis(16, {std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)});
      for (int a = 0; a < 16; ++a)
        for (int b = 0; b < 16; ++b) gram[size_t(a)][size_t(b)] += h[size_t(a)] * h[size_t(b)] * dA;
    }
  for (int a = 0; a < 16; ++a)
    for (int b = 0; b < 16; ++b) EXPECT_NEAR(gram[size_t(a)][size_t(b)], a == b ? 1.0 : 0.0, 2e-3) << a << "," << b;
}

TEST(RtiHsh, ReadsAnRtiFileAndEvaluatesIt) {
  TempDir t;
  // 3 x 2 pixels, 3 bands, 9 terms; every coefficient byte 0 except terms 0 and 2
  const int w = 3, h = 2, T = 9;
  std::string f = "#HSH1.2\n#made by the test\n3\n3 2 3\n9 2 1\n";
  auto putf = [&](float v) {
    char c[4];
    std::memcpy(c, &v, 4);
    f.append(c, 4);
  };
  for (int k = 0; k < T; ++k) putf(k == 0 ? 2.0f : 1.0f);  // scales
  for (int k = 0; k < T; ++k) putf(k == 2 ? -0.5f : 0.0f); // biases
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < w; ++x)
      for (int band = 0; band < 3; ++band)
        for (int k = 0; k < T; ++k) {
          int v = 0;
          if (k == 0) v = 50 * r + 10 * x + band;  // c0 = v / 255 * 2
          if (k == 2) v = 255;                     // c2 = 1 - 0.5
          if (k == 2 && r == 1 && x == 2) v = 0;   // c2 = -0.5
          f.push_back(char(static_cast<unsigned char>(v)));
        }
  const fs::path p = t.path / "a.rti";
  std::ofstream(p, std::ios::binary) << f;
  const rti::Hsh hs = rti::readHsh(p);
  ASSERT_EQ(hs.width, 3);
  ASSERT_EQ(hs.height, 2);
  ASSERT_EQ(hs.terms, 9);
  const cv::Vec3d L(0.3, -0.4, std::sqrt(1 - 0.25));
  const cv::Mat img = rti::evaluateHsh(hs, L);
  const double c = L[2];
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < w; ++x)
      for (int band = 0; band < 3; ++band) {
        const double c0 = (50 * r + 10 * x + band) / 255.0 * 2, c2 = (r == 1 && x == 2) ? -0.5 : 0.5;
        const double want = c0 / std::sqrt(2 * M_PI) + c2 * std::sqrt(3 / (2 * M_PI)) * (2 * c - 1);
        EXPECT_NEAR(img.at<cv::Vec3f>(r, x)[band], want, 1e-5) << r << "," << x << "," << band;
      }
  std::ofstream(t.path / "b.rti", std::ios::binary) << "#x\n1\n3 2 3\n9 2 1\n";
  EXPECT_THROW(rti::readHsh(t.path / "b.rti"), InputError);
  std::ofstream(t.path / "c.rti", std::ios::binary) << f.substr(0, f.size() - 3);
  try {
    rti::readHsh(t.path / "c.rti");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}
