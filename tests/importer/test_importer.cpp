// Importer: small generated fixtures for the RTI .lp and DiLiGenT layouts, and every bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>


#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/importer/importer.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace fs = std::filesystem;
using namespace md;
using namespace md::importer;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    static int n = 0;
    path = fs::temp_directory_path() / ("md_import_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

constexpr int W = 24, H = 16;

// A bumpy surface's normals (stage frame, y up: row 0 is the top).
cv::Mat normalsField() {
  cv::Mat n(H, W, CV_32FC3);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const double gx = 0.4 * std::sin(c * 0.5), gy = 0.3 * std::cos(r * 0.7);
      cv::Vec3d v(-gx, -gy, 1.0);
      v /= cv::norm(v);
      n.at<cv::Vec3f>(r, c) = cv::Vec3f(float(v[0]), float(v[1]), float(v[2]));
    }
  return n;
}

std::vector<cv::Vec3d> lightDirs(int count) {
  std::vector<cv::Vec3d> out;
  for (int i = 0; i < count; ++i) {
    const double az = 2 * M_PI * i / count, el = 0.6 + 0.1 * (i % 3);
    out.push_back({std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), std::sin(el)});
  }
  return out;
}

// Linear Lambertian image in [0, 1) (RGB albedo 0.3/0.5/0.7).
cv::Mat render(const cv::Mat& n, const cv::Vec3d& l) {
  cv::Mat img(H, W, CV_32FC3);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const cv::Vec3f& v = n.at<cv::Vec3f>(r, c);
      const double s = std::max(0.0, v[0] * l[0] + v[1] * l[1] + v[2] * l[2]);
      img.at<cv::Vec3f>(r, c) = cv::Vec3f(float(0.3 * s), float(0.5 * s), float(0.7 * s));
    }
  return img;
}

cv::Mat to16(const cv::Mat& lin) {
  cv::Mat o;
  lin.convertTo(o, CV_16UC3, 65535.0);
  return o;
}

void writeText(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

// A DiLiGenT folder with `count` 16-bit images, mask, Normal_gt.png.
void makeDiligent(const fs::path& d, int count) {
  fs::create_directories(d);
  const cv::Mat n = normalsField();
  const auto L = lightDirs(count);
  std::ostringstream names, dirs, ints;
  for (int i = 0; i < count; ++i) {
    char f[16];
    std::snprintf(f, sizeof f, "%03d.png", i + 1);
    writePng16(d / f, to16(render(n, L[size_t(i)])));
    names << f << "\n";
    dirs << L[size_t(i)][0] << " " << L[size_t(i)][1] << " " << L[size_t(i)][2] << "\n";
    ints << 1.0 + 0.01 * i << " " << 1.1 << " " << 0.9 << "\n";
  }
  writeText(d / "filenames.txt", names.str());
  writeText(d / "light_directions.txt", dirs.str());
  writeText(d / "light_intensities.txt", ints.str());
  cv::Mat mask(H, W, CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, 0, 3, H)).setTo(0);
  writePng8(d / "mask.png", mask);
  cv::Mat nv;
  n.convertTo(nv, CV_16UC3, 65535.0 / 2, 65535.0 / 2);  // v = (n + 1) / 2
  writePng16(d / "Normal_gt.png", nv);
}

template <class F>
std::string inputErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("OTHER: ") + e.what();
  }
  return "NO ERROR";
}

bool noLeftovers(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".importing-") != std::string::npos) return false;
  return true;
}

}  // namespace

TEST(Import, DiligentRoundTrip) {
  TempDir t;
  makeDiligent(t.path / "obj", 6);
  const ImportReport r = importCapture(t.path / "obj", t.path / "S");
  EXPECT_EQ(r.layout, Layout::Diligent);
  EXPECT_EQ(r.images, 6);
  EXPECT_TRUE(r.mask);
  EXPECT_TRUE(r.ground_truth_normals);
  EXPECT_TRUE(r.dropped.empty());
  const Session s = Session::open(t.path / "S", Session::Mode::ReadOnly);
  EXPECT_EQ(s.rig().light_model, LightModel::Directional);
  ASSERT_EQ(s.rig().lights.size(), 6u);
  ASSERT_EQ(s.plan().conditions.size(), 6u);
  const auto L = lightDirs(6);
  for (int i = 0; i < 6; ++i) {
    const auto& l = s.rig().lights[size_t(i)];
    EXPECT_NEAR(l.direction.x(), L[size_t(i)][0], 1e-5);
    EXPECT_NEAR(l.direction.y(), L[size_t(i)][1], 1e-5);
    EXPECT_NEAR(l.intensity_rgb.x(), 1.0 + 0.01 * i, 1e-9);
    EXPECT_NEAR(l.intensity_rgb.z(), 0.9, 1e-9);
    const LightCondition& c = s.plan().conditions[size_t(i)];
    EXPECT_EQ(c.kind, ConditionKind::Point);
    EXPECT_EQ(c.led, i);
    // HDR = the 16-bit value / 65535, in float.
    const cv::Mat hdr = s.readHdr(c.id);
    const cv::Mat expect = to16(render(normalsField(), L[size_t(i)]));
    cv::Mat e32;
    expect.convertTo(e32, CV_32FC3, 1.0 / 65535);
    EXPECT_LT(cv::norm(hdr, e32, cv::NORM_INF), 1e-6) << c.id;
  }
  EXPECT_EQ(s.rig().camera.width, W);
  EXPECT_EQ(s.rig().camera.height, H);
  // Mask and ground truth normals (zero outside the mask).
  const cv::Mat m = readImageAnyDepth(s.resultsDir() / "mask.png");
  EXPECT_EQ(m.at<uint8_t>(5, 1), 0);
  EXPECT_EQ(m.at<uint8_t>(5, 10), 255);
  const cv::Mat gt = readExr(s.groundTruthDir() / "normals.exr");
  const cv::Mat n = normalsField();
  EXPECT_EQ(gt.at<cv::Vec3f>(5, 1), cv::Vec3f(0, 0, 0));
  double maxErr = 0;  // |Δn| ≈ the angle in radians
  for (int r = 0; r < H; ++r)
    for (int c = 3; c < W; ++c) maxErr = std::max(maxErr, double(cv::norm(gt.at<cv::Vec3f>(r, c) - n.at<cv::Vec3f>(r, c))));
  EXPECT_LT(maxErr, 1e-4);  // 16-bit quantisation of (n + 1) / 2
  ASSERT_FALSE(s.history().empty());
  EXPECT_EQ(s.history().back().step, "import");
  EXPECT_EQ(s.history().back().parameters["transfer"]["linear 16-bit"], 6);
  EXPECT_TRUE(noLeftovers(t.path));
}

TEST(Import, DiligentNormalsFromTextAndFlipY) {
  TempDir t;
  makeDiligent(t.path / "obj", 4);
  fs::remove(t.path / "obj" / "Normal_gt.png");
  const cv::Mat n = normalsField();
  std::ostringstream txt;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const auto& v = n.at<cv::Vec3f>(r, c);
      txt << v[0] << " " << v[1] << " " << v[2] << "\n";
    }
  writeText(t.path / "obj" / "Normal_gt.txt", txt.str());
  ImportOptions o;
  o.flip_y = true;
  importCapture(t.path / "obj", t.path / "S", o);
  const Session s = Session::open(t.path / "S", Session::Mode::ReadOnly);
  EXPECT_NEAR(s.rig().lights[1].direction.y(), -lightDirs(4)[1][1], 1e-5);
  const cv::Mat gt = readExr(s.groundTruthDir() / "normals.exr");
  EXPECT_NEAR(gt.at<cv::Vec3f>(7, 9)[1], -n.at<cv::Vec3f>(7, 9)[1], 1e-5);
  EXPECT_NEAR(gt.at<cv::Vec3f>(7, 9)[0], n.at<cv::Vec3f>(7, 9)[0], 1e-5);
  // A truncated normal file is refused.
  writeText(t.path / "obj" / "Normal_gt.txt", "0 0 1\n0 0 1\n");
  const std::string e = inputErrorOf([&] { importCapture(t.path / "obj", t.path / "S2"); });
  EXPECT_NE(e.find("Normal_gt.txt"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(t.path / "S2"));
}

namespace {
// An .lp folder: images 16-bit PNG, one 8-bit JPEG (flat colour), one with a Windows path.
void makeLp(const fs::path& d, int count, bool withJpeg) {
  fs::create_directories(d);
  const auto L = lightDirs(count);
  const cv::Mat n = normalsField();
  std::ostringstream lp;
  lp << count << "\n";
  for (int i = 0; i < count; ++i) {
    std::string f = "img " + std::to_string(i) + ".png";  // a space in the name
    if (withJpeg && i == 1) {
      f = "flat.jpg";
      cv::Mat bgr(H, W, CV_8UC3, cv::Scalar(40, 120, 200));  // BGR for imwrite: RGB (200, 120, 40)
      cv::imwrite((d / f).string(), bgr, {cv::IMWRITE_JPEG_QUALITY, 98});
    } else {
      writePng16(d / f, to16(render(n, L[size_t(i)])));
    }
    const std::string listed = i == 2 ? "C:\\capture\\rti\\" + f : f;
    lp << listed << " " << L[size_t(i)][0] << " " << L[size_t(i)][1] << " " << L[size_t(i)][2] << "\n";
  }
  writeText(d / "lights.lp", lp.str());
}
}  // namespace

TEST(Import, LpRoundTripWithJpegLinearisation) {
  TempDir t;
  makeLp(t.path / "rti", 5, true);
  ImportOptions o;
  o.pitch_um = 2.5;
  const ImportReport r = importCapture(t.path / "rti", t.path / "S", o);
  EXPECT_EQ(r.layout, Layout::Lp);
  EXPECT_EQ(r.images, 5);
  EXPECT_FALSE(r.ground_truth_normals);
  const Session s = Session::open(t.path / "S", Session::Mode::ReadOnly);
  EXPECT_EQ(s.rig().light_model, LightModel::Directional);
  EXPECT_DOUBLE_EQ(s.rig().camera.pixel_pitch_um, 2.5);
  EXPECT_NEAR(s.rig().lights[3].direction.norm(), 1.0, 1e-12);
  EXPECT_NEAR(s.rig().lights[3].direction.z(), lightDirs(5)[3][2], 1e-5);
  // The JPEG: sRGB (200, 120, 40)/255 decoded to linear.
  const cv::Vec3f v = s.readHdr("L001").at<cv::Vec3f>(8, 12);
  EXPECT_NEAR(v[0], srgbToLinear(200 / 255.0), 0.01);
  EXPECT_NEAR(v[1], srgbToLinear(120 / 255.0), 0.01);
  EXPECT_NEAR(v[2], srgbToLinear(40 / 255.0), 0.005);
  EXPECT_NEAR(srgbToLinear(0.5), 0.21404, 1e-4);  // the IEC 61966-2-1 curve
  const Json p = s.history().back().parameters;
  EXPECT_EQ(p["transfer"]["sRGB 8-bit"], 1);
  EXPECT_EQ(p["transfer"]["linear 16-bit"], 4);
  bool warned = false;
  for (const auto& w : r.warnings) warned |= w.find("sRGB") != std::string::npos;
  EXPECT_TRUE(warned);
  // The .lp file itself can be given instead of its folder.
  EXPECT_EQ(importCapture(t.path / "rti" / "lights.lp", t.path / "S2").images, 5);
}

TEST(ImportBadInput, MissingImageNamesFileAndLine) {
  TempDir t;
  makeLp(t.path / "rti", 4, false);
  fs::remove(t.path / "rti" / "img 3.png");
  const std::string e = inputErrorOf([&] { importCapture(t.path / "rti", t.path / "S"); });
  EXPECT_NE(e.find("lights.lp:5"), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(t.path / "S"));
}

TEST(ImportBadInput, ExtraImageIsReportedAndIgnored) {
  TempDir t;
  makeLp(t.path / "rti", 3, false);
  writePng16(t.path / "rti" / "stray.png", cv::Mat(H, W, CV_16UC3, cv::Scalar::all(100)));
  const ImportReport r = importCapture(t.path / "rti", t.path / "S");
  EXPECT_EQ(r.images, 3);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("stray.png"), std::string::npos);
  // and recorded in the provenance
  const Session s = Session::open(t.path / "S", Session::Mode::ReadOnly);
  EXPECT_NE(s.history().back().parameters["warnings"].dump().find("stray.png"), std::string::npos);
}

TEST(ImportBadInput, LightCountMismatch) {
  TempDir t;
  makeLp(t.path / "rti", 3, false);
  writeText(t.path / "rti" / "lights.lp", "4\nimg 0.png 0 0 1\nimg 1.png 0.1 0 1\nimg 2.png 0 0.1 1\n");
  std::string e = inputErrorOf([&] { importCapture(t.path / "rti", t.path / "S"); });
  EXPECT_NE(e.find("lights.lp:1"), std::string::npos) << e;
  EXPECT_NE(e.find("declares 4 images but lists 3"), std::string::npos) << e;
  // DiLiGenT: directions and file names disagree.
  makeDiligent(t.path / "obj", 4);
  writeText(t.path / "obj" / "light_directions.txt", "0 0 1\n0.1 0 1\n0 0.1 1\n");
  e = inputErrorOf([&] { importCapture(t.path / "obj", t.path / "S"); });
  EXPECT_NE(e.find("filenames.txt lists 4 images, light_directions.txt 3"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(t.path / "S"));
}

TEST(ImportBadInput, NanZeroAndBelowPlaneVectors) {
  TempDir t;
  makeLp(t.path / "rti", 3, false);
  const std::vector<std::pair<std::string, std::string>> cases{
      {"3\nimg 0.png 0 0 1\nimg 1.png nan 0 1\nimg 2.png 0 0.1 1\n", "lights.lp:3"},
      {"3\nimg 0.png 0 0 1\nimg 1.png 0.1 0 1\nimg 2.png 0 0 0\n", "zero-length"},
      {"3\nimg 0.png 0 0 -1\nimg 1.png 0.1 0 1\nimg 2.png 0 0.1 1\n", "below the sample plane"},
      {"3\nimg 0.png 0 0 1\nimg 1.png 0.1 zero 1\nimg 2.png 0 0.1 1\n", "is not a number"},
      {"3\nimg 0.png 0 0 1\nimg 1.png 1\nimg 2.png 0 0.1 1\n", "expected `filename x y z`"},
      {"three\n", "lights.lp:1"},
  };
  for (const auto& [text, expect] : cases) {
    writeText(t.path / "rti" / "lights.lp", text);
    const std::string e = inputErrorOf([&] { importCapture(t.path / "rti", t.path / "S"); });
    EXPECT_NE(e.find(expect), std::string::npos) << "for\n" << text << "got: " << e;
  }
  // DiLiGenT intensities: NaN.
  makeDiligent(t.path / "obj", 3);
  writeText(t.path / "obj" / "light_intensities.txt", "1 1 1\n1 inf 1\n1 1 1\n");
  const std::string e = inputErrorOf([&] { importCapture(t.path / "obj", t.path / "S"); });
  EXPECT_NE(e.find("light_intensities.txt:2"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(t.path / "S"));
}

TEST(ImportBadInput, ImagesOfDifferentSizes) {
  TempDir t;
  makeLp(t.path / "rti", 3, false);
  writePng16(t.path / "rti" / "img 2.png", cv::Mat(H + 1, W, CV_16UC3, cv::Scalar::all(1000)));
  const std::string e = inputErrorOf([&] { importCapture(t.path / "rti", t.path / "S"); });
  EXPECT_NE(e.find("img 2.png"), std::string::npos) << e;
  EXPECT_NE(e.find("different sizes"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(t.path / "S"));
  EXPECT_TRUE(noLeftovers(t.path));
}

TEST(ImportBadInput, EightBitWhereSixteenWasPromised) {
  TempDir t;
  makeLp(t.path / "rti", 3, false);
  writePng8(t.path / "rti" / "img 1.png", cv::Mat(H, W, CV_8UC3, cv::Scalar::all(100)));
  ImportOptions o;
  o.expect_16bit = true;
  std::string e = inputErrorOf([&] { importCapture(t.path / "rti", t.path / "S", o); });
  EXPECT_NE(e.find("img 1.png"), std::string::npos) << e;
  EXPECT_NE(e.find("8-bit image where 16-bit"), std::string::npos) << e;
  // Without the promise it is accepted (sRGB-decoded).
  EXPECT_EQ(importCapture(t.path / "rti", t.path / "S").images, 3);
  // DiLiGenT promises 16-bit by itself.
  makeDiligent(t.path / "obj", 3);
  writePng8(t.path / "obj" / "002.png", cv::Mat(H, W, CV_8UC3, cv::Scalar::all(100)));
  e = inputErrorOf([&] { importCapture(t.path / "obj", t.path / "S3"); });
  EXPECT_NE(e.find("002.png"), std::string::npos) << e;
}

TEST(ImportBadInput, AllSaturatedImageIsDroppedAndReported) {
  TempDir t;
  makeDiligent(t.path / "obj", 4);
  writePng16(t.path / "obj" / "003.png", cv::Mat(H, W, CV_16UC3, cv::Scalar::all(65535)));
  const ImportReport r = importCapture(t.path / "obj", t.path / "S");
  EXPECT_EQ(r.images, 3);
  ASSERT_EQ(r.dropped.size(), 1u);
  EXPECT_NE(r.dropped[0].find("003.png"), std::string::npos);
  const Session s = Session::open(t.path / "S", Session::Mode::ReadOnly);
  ASSERT_EQ(s.plan().conditions.size(), 3u);
  EXPECT_EQ(s.plan().find("L002"), nullptr);
  EXPECT_FALSE(s.hasHdr("L002"));
  EXPECT_NE(s.history().back().parameters["dropped"].dump().find("003.png"), std::string::npos);
  // Every image saturated: nothing to import.
  for (const char* f : {"001.png", "002.png", "004.png"})
    writePng16(t.path / "obj" / f, cv::Mat(H, W, CV_16UC3, cv::Scalar::all(65535)));
  const std::string e = inputErrorOf([&] { importCapture(t.path / "obj", t.path / "S2"); });
  EXPECT_NE(e.find("no usable image"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(t.path / "S2"));
}

TEST(ImportBadInput, RefusesExistingOutputAndUnknownFolders) {
  TempDir t;
  makeLp(t.path / "rti", 3, false);
  fs::create_directories(t.path / "S");
  EXPECT_NE(inputErrorOf([&] { importCapture(t.path / "rti", t.path / "S"); }).find("already exists"), std::string::npos);
  fs::create_directories(t.path / "empty");
  EXPECT_NE(inputErrorOf([&] { importCapture(t.path / "empty", t.path / "S9"); }).find("neither"), std::string::npos);
  EXPECT_THROW(parseLayout("bogus"), InputError);
  EXPECT_EQ(parseLayout("DiLiGenT"), Layout::Diligent);
  // Corrupt image file.
  writeText(t.path / "rti" / "img 1.png", "not a png");
  EXPECT_NE(inputErrorOf([&] { importCapture(t.path / "rti", t.path / "S8"); }).find("img 1.png"), std::string::npos);
  EXPECT_TRUE(noLeftovers(t.path));
}

TEST(ImportBadInput, AllBlackMaskIsRefused) {
  // an all-black mask.png went through import, normals, integrate and fit ("relief 0.00 um")
  TempDir t;
  makeDiligent(t.path / "obj", 3);
  writePng8(t.path / "obj" / "mask.png", cv::Mat(H, W, CV_8UC1, cv::Scalar(0)));
  const std::string e = inputErrorOf([&] { importCapture(t.path / "obj", t.path / "S"); });
  EXPECT_NE(e.find("mask.png"), std::string::npos) << e;
  EXPECT_NE(e.find("all black"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(t.path / "S"));
  EXPECT_TRUE(noLeftovers(t.path));
}

TEST(ImportBadInput, ImageDeclaringAHugeSizeIsRefusedFromItsHeader) {
  // a 30000x30000 16-bit PNG of 1.7 MB took 20 GB and 90 s before failing: the header is read
  // first, and the image is refused without being decoded
  TempDir t;
  makeDiligent(t.path / "obj", 3);
  auto be32 = [](std::string& s, unsigned v) {
    for (int k = 3; k >= 0; --k) s.push_back(char((v >> (8 * k)) & 0xFF));
  };
  std::string png("\x89PNG\r\n\x1a\n", 8);
  be32(png, 13);
  png += "IHDR";
  be32(png, 30000);
  be32(png, 30000);
  png += std::string("\x10\x02\x00\x00\x00", 5);  // 16-bit RGB
  be32(png, 0);                                    // (CRC not checked by the header read)
  png += std::string(1 << 16, '\0');
  writeText(t.path / "obj" / "002.png", png);
  std::string e = inputErrorOf([&] { importCapture(t.path / "obj", t.path / "S"); });
  EXPECT_NE(e.find("002.png"), std::string::npos) << e;
  EXPECT_NE(e.find("30000x30000"), std::string::npos) << e;
  EXPECT_NE(e.find("limit"), std::string::npos) << e;
  EXPECT_TRUE(noLeftovers(t.path));
  // the same for the mask
  makeDiligent(t.path / "obj2", 3);
  writeText(t.path / "obj2" / "mask.png", png);
  e = inputErrorOf([&] { importCapture(t.path / "obj2", t.path / "S2"); });
  EXPECT_NE(e.find("mask.png"), std::string::npos) << e;
  EXPECT_NE(e.find("30000x30000"), std::string::npos) << e;
}

TEST(ImportBadInput, FolderOfAKilledImportIsRemovedByTheNextOne) {
  // a killed import left its hidden .S.importing-<pid> folder behind for good
  TempDir t;
  makeDiligent(t.path / "obj", 3);
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);  // a process id that no longer runs
  const fs::path stale = t.path / (".S.importing-" + std::to_string(dead));
  const fs::path live = t.path / (".S.importing-" + std::to_string(::getppid()));  // a running process's
  fs::create_directories(stale / "hdr");
  fs::create_directories(live);
  writeText(stale / "session.json", "{}");
  EXPECT_EQ(importCapture(t.path / "obj", t.path / "S").images, 3);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  fs::remove_all(live);
  EXPECT_TRUE(noLeftovers(t.path));
}

TEST(ImportBadInput, AbsurdPixelPitchIsRefusedUpFront) {
  // import --pitch-um 1e308 was accepted and failed later
  TempDir t;
  makeDiligent(t.path / "obj", 3);
  for (double p : {1e308, 0.0, -1.0, std::nan(""), 1e-9}) {
    ImportOptions o;
    o.pitch_um = p;
    const std::string e = inputErrorOf([&] { importCapture(t.path / "obj", t.path / "S", o); });
    EXPECT_NE(e.find("pitch_um"), std::string::npos) << p << ": " << e;
    EXPECT_NE(e.find("0.001..10000"), std::string::npos) << p << ": " << e;
  }
  EXPECT_FALSE(fs::exists(t.path / "S"));
  ImportOptions o;
  o.pitch_um = 5000;
  EXPECT_EQ(importCapture(t.path / "obj", t.path / "S", o).images, 3);
}

TEST(ImportBadInput, NanInNormalTextNamesItsLine) {
  // a NaN on line 8 of Normal_gt.txt was reported as "Normal_gt.txt:0"
  TempDir t;
  makeDiligent(t.path / "obj", 3);
  fs::remove(t.path / "obj" / "Normal_gt.png");
  std::ostringstream txt;
  for (int i = 0; i < W * H; ++i) txt << (i == 7 ? "0 nan 1" : "0 0 1") << "\n";
  writeText(t.path / "obj" / "Normal_gt.txt", txt.str());
  const std::string e = inputErrorOf([&] { importCapture(t.path / "obj", t.path / "S"); });
  EXPECT_NE(e.find("Normal_gt.txt:8"), std::string::npos) << e;
  EXPECT_NE(e.find("pixel 7"), std::string::npos) << e;
  EXPECT_NE(e.find("not finite"), std::string::npos) << e;
  // too many numbers are still refused
  std::ostringstream extra;
  for (int i = 0; i <= W * H; ++i) extra << "0 0 1\n";
  writeText(t.path / "obj" / "Normal_gt.txt", extra.str());
  EXPECT_NE(inputErrorOf([&] { importCapture(t.path / "obj", t.path / "S"); }).find("found more"), std::string::npos);
}

TEST(ImportBadInput, TargetThatAppearsMeanwhileIsNotReplaced) {
  // Another import or writer makes the (empty) output folder while this import runs: rename(2) would
  // silently replace it; the import refuses and leaves it alone.
  TempDir t;
  makeLp(t.path / "rti", 3, false);
  const fs::path out = t.path / "S";
  bool made = false;
  const auto progress = [&](double, const std::string&) {
    if (!made) made = fs::create_directories(out);
  };
  try {
    importCapture(t.path / "rti", out, {}, progress);
    FAIL() << "the import replaced a folder that appeared at its target";
  } catch (const md::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("appeared while importing"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(made);
  EXPECT_TRUE(fs::is_directory(out));
  EXPECT_TRUE(fs::is_empty(out)) << "the other writer's folder was changed";
  EXPECT_TRUE(noLeftovers(t.path));
}
