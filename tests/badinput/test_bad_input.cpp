// The bad-input catalogue: one row per case, each the input it builds, the command line, the
// expected exit code and a fragment the message must hold. It covers the reliability cases of the
// CLI (a second writer, unclear errors, resource limits, silent garbage) and every row of
// docs/import.md's table of import problems. A row runs the real `microdome` binary.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/calibration/calibration_file.hpp"
#include "core/image/exr_io.hpp"
#include "core/session/session.hpp"
#include "session/session_fixture.hpp"

namespace fs = std::filesystem;

namespace {

fs::path cliBinary() { return fs::path(MICRODOME_BINARY_DIR) / "app" / "cli" / "microdome"; }

// What a row's setup gives the command line: the folder it built in, and anything to hold while
// the command runs (a lock).
struct Context {
  fs::path dir;
  std::optional<md::Session> session;
  std::optional<md::SessionLock> lock;
  bool skip = false;  // the machine cannot build this input (e.g. no chattr)
  std::string skipWhy;
};

struct Row {
  std::string name;
  std::function<void(Context&)> setup;
  std::string args;  // "{D}" is replaced by the row's folder
  int exit_code;
  std::string fragment;
  std::function<void(Context&)> after = {};  // undoes what setup did that a TempDir cannot remove
};

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  return s;
}

std::pair<int, std::string> runCli(const fs::path& dir, const std::string& args) {
  const fs::path log = dir / "cli_out.txt";
  const int st = std::system((cliBinary().string() + " " + args + " >" + log.string() + " 2>&1 </dev/null").c_str());
  std::ostringstream text;
  text << std::ifstream(log).rdbuf();
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, text.str()};
}

void writeText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// A 16-bit RGB image of `value` everywhere (8x6 by default), with a ramp so it is not saturated.
void png16(const fs::path& p, int value = 20000, int w = 8, int h = 6) {
  fs::create_directories(p.parent_path());
  cv::Mat m(h, w, CV_16UC3, cv::Scalar::all(value));
  if (value < 60000)
    for (int x = 0; x < w; ++x) m.at<cv::Vec3w>(0, x) = cv::Vec3w::all(static_cast<uint16_t>(value + 100 * x));
  cv::imwrite(p.string(), m);
}

// An .lp capture: `lines` after the count line, and 16-bit images img_<k>.png for `images` of them.
void lpCapture(const fs::path& dir, const std::string& count, const std::vector<std::string>& lines, int images) {
  std::string text = count + "\n";
  for (const auto& l : lines) text += l + "\n";
  writeText(dir / "in" / "lights.lp", text);
  for (int k = 0; k < images; ++k) png16(dir / "in" / ("img_" + std::to_string(k) + ".png"), 20000 + 500 * k);
}

void threeLights(const fs::path& dir) {
  lpCapture(dir, "3", {"img_0.png 0.1 0.2 0.97", "img_1.png -0.5 0.1 0.86", "img_2.png 0 -0.6 0.8"}, 3);
}

// A DiLiGenT folder with `n` 16-bit images.
void diligent(const fs::path& dir, int n, const std::string& intensities = "") {
  std::string names, dirs, ints;
  for (int k = 0; k < n; ++k) {
    names += std::to_string(k + 1) + ".png\n";
    dirs += std::to_string(0.1 * k) + " 0.1 0.95\n";
    ints += "1 1 1\n";
    png16(dir / "in" / (std::to_string(k + 1) + ".png"), 20000 + 700 * k);
  }
  writeText(dir / "in" / "filenames.txt", names);
  writeText(dir / "in" / "light_directions.txt", dirs);
  writeText(dir / "in" / "light_intensities.txt", intensities.empty() ? ints : intensities);
}

const std::string kImport = "import {D}/in --out {D}/out --quiet";

md::Session& smallSession(Context& c) {
  c.session.emplace(mdtest::makeSession(c.dir / "s"));
  return *c.session;
}

using mdtest::setImmutable;

std::vector<Row> rows() {
  std::vector<Row> r;
  // ---- docs/import.md, "Problems and what import does" ----
  r.push_back({"ImportListedImageMissing", [](Context& c) { lpCapture(c.dir, "2", {"img_0.png 0 0 1", "img_1.png 0.1 0 1"}, 1); },
               kImport, 3, "lights.lp:3: field 'filename': listed image"});
  r.push_back({"ImportExtraImageIsReported", [](Context& c) {
                 threeLights(c.dir);
                 png16(c.dir / "in" / "stray.png");
               },
               "import {D}/in --out {D}/out", 0, "extra image not listed in lights.lp: stray.png"});
  r.push_back({"ImportLpCountDiffersFromEntries", [](Context& c) { lpCapture(c.dir, "4", {"img_0.png 0 0 1", "img_1.png 0.1 0 1", "img_2.png 0 0.1 1"}, 3); },
               kImport, 3, "declares 4 images but lists 3"});
  r.push_back({"ImportLpCountNotAPositiveInteger", [](Context& c) { lpCapture(c.dir, "-2", {"img_0.png 0 0 1"}, 1); },
               kImport, 3, "lights.lp:1"});
  r.push_back({"ImportDiligentListsOfDifferentLengths", [](Context& c) {
                 diligent(c.dir, 3);
                 writeText(c.dir / "in" / "light_intensities.txt", "1 1 1\n1 1 1\n");
               },
               kImport, 3, "filenames.txt lists 3 images, light_directions.txt 3 lights and light_intensities.txt 2"});
  r.push_back({"ImportLineWithTooFewFields", [](Context& c) { lpCapture(c.dir, "2", {"img_0.png 0 0 1", "img_1.png 0.1 0"}, 2); },
               kImport, 3, "lights.lp:3: field 'entry': expected `filename x y z`, found 3 fields"});
  r.push_back({"ImportNonNumber", [](Context& c) { lpCapture(c.dir, "2", {"img_0.png 0 0 1", "img_1.png 0.1 north 1"}, 2); },
               kImport, 3, "lights.lp:3"});
  r.push_back({"ImportNanDirection", [](Context& c) { lpCapture(c.dir, "2", {"img_0.png nan 0 1", "img_1.png 0.1 0 1"}, 2); },
               kImport, 3, "lights.lp:2"});
  r.push_back({"ImportInfiniteDirection", [](Context& c) { lpCapture(c.dir, "2", {"img_0.png 0 0 1", "img_1.png inf 0 1"}, 2); },
               kImport, 3, "is not finite"});
  r.push_back({"ImportZeroLengthLight", [](Context& c) { lpCapture(c.dir, "2", {"img_0.png 0 0 1", "img_1.png 0 0 0"}, 2); },
               kImport, 3, "lights.lp:3: field 'direction': zero-length light vector"});
  r.push_back({"ImportLightBelowThePlane", [](Context& c) { lpCapture(c.dir, "2", {"img_0.png 0 0 1", "img_1.png 0.2 0 -0.5"}, 2); },
               kImport, 3, "light below the sample plane"});
  r.push_back({"ImportNegativeIntensity", [](Context& c) { diligent(c.dir, 2, "1 1 1\n-1 1 1\n"); }, kImport, 3,
               "light_intensities.txt:2: field 'intensity': intensities must be >= 0"});
  r.push_back({"ImportAllZeroIntensity", [](Context& c) { diligent(c.dir, 2, "1 1 1\n0 0 0\n"); }, kImport, 3,
               "light_intensities.txt:2: field 'intensity': all-zero light intensity"});
  r.push_back({"ImportSameImageTwice", [](Context& c) { lpCapture(c.dir, "2", {"img_0.png 0 0 1", "img_0.png 0.1 0 1"}, 1); },
               kImport, 3, "lights.lp:3: field 'filename': image \"img_0.png\" is listed twice"});
  r.push_back({"ImportImagesOfDifferentSizes", [](Context& c) {
                 threeLights(c.dir);
                 png16(c.dir / "in" / "img_2.png", 20000, 10, 6);
               },
               kImport, 3, "images of different sizes"});
  r.push_back({"ImportEightBitWherePromisedSixteen", [](Context& c) {
                 threeLights(c.dir);
                 cv::imwrite((c.dir / "in" / "img_1.png").string(), cv::Mat(6, 8, CV_8UC3, cv::Scalar::all(100)));
               },
               kImport + " --expect-16bit", 3, "img_1.png: field 'bit depth': 8-bit image where 16-bit data was promised"});
  r.push_back({"ImportCorruptImage", [](Context& c) {
                 threeLights(c.dir);
                 writeText(c.dir / "in" / "img_1.png", "\x89PNG\r\n\x1a\nnot really");
               },
               kImport, 3, "img_1.png"});
  r.push_back({"ImportMaskOfAnotherSize", [](Context& c) {
                 diligent(c.dir, 3);
                 cv::imwrite((c.dir / "in" / "mask.png").string(), cv::Mat(4, 4, CV_8UC1, cv::Scalar(255)));
               },
               kImport, 3, "mask.png: field 'size': mask is 4x4 but the images are 8x6"});
  r.push_back({"ImportTruncatedNormalText", [](Context& c) {
                 diligent(c.dir, 3);
                 writeText(c.dir / "in" / "Normal_gt.txt", "0 0 1\n0 0 1\n");
               },
               kImport, 3, "Normal_gt.txt"});
  r.push_back({"ImportFullySaturatedImageIsLeftOut", [](Context& c) {
                 threeLights(c.dir);
                 png16(c.dir / "in" / "img_1.png", 65535);
               },
               "import {D}/in --out {D}/out", 0, "lights.lp:3): all pixels saturated; image left out"});
  r.push_back({"ImportPartlySaturatedImageIsAWarning", [](Context& c) {
                 threeLights(c.dir);
                 cv::Mat m(6, 8, CV_16UC3, cv::Scalar::all(20000));
                 m.row(0).setTo(cv::Scalar::all(65535));
                 cv::imwrite((c.dir / "in" / "img_2.png").string(), m);
               },
               "import {D}/in --out {D}/out", 0, "img_2.png: 16.7 % of pixels saturated"});
  r.push_back({"ImportEveryImageSaturated", [](Context& c) {
                 lpCapture(c.dir, "2", {"img_0.png 0 0 1", "img_1.png 0.1 0 1"}, 0);
                 png16(c.dir / "in" / "img_0.png", 65535);
                 png16(c.dir / "in" / "img_1.png", 65535);
               },
               kImport, 3, "no usable image: every listed image is saturated"});
  r.push_back({"ImportOutputFolderExists", [](Context& c) {
                 threeLights(c.dir);
                 fs::create_directories(c.dir / "out");
               },
               kImport, 3, "output folder already exists"});
  // ---- resource limits and silent garbage ----
  r.push_back({"ImportDecompressionBombHeader", [](Context& c) {
                 threeLights(c.dir);
                 // A PNG header declaring 30000x30000 (its IHDR's CRC fixed by re-encoding is not needed:
                 // the header is read before decoding).
                 std::ifstream in(c.dir / "in" / "img_1.png", std::ios::binary);
                 std::string b((std::istreambuf_iterator<char>(in)), {});
                 const unsigned char wh[8] = {0, 0, 0x75, 0x30, 0, 0, 0x75, 0x30};
                 b.replace(16, 8, reinterpret_cast<const char*>(wh), 8);
                 std::ofstream(c.dir / "in" / "img_1.png", std::ios::binary) << b;
               },
               kImport, 3, "30000x30000"});
  r.push_back({"ImportAllBlackMask", [](Context& c) {
                 diligent(c.dir, 3);
                 cv::imwrite((c.dir / "in" / "mask.png").string(), cv::Mat(6, 8, CV_8UC1, cv::Scalar(0)));
               },
               kImport, 3, "the mask is all black"});
  r.push_back({"ImportAbsurdPitch", [](Context& c) { threeLights(c.dir); }, kImport + " --pitch-um 1e308", 3, "pitch_um"});
  r.push_back({"RenderOutputNotExr", [](Context& c) { smallSession(c); }, "render {D}/s --led 0 --out {D}/x.png", 2,
               "must end in .exr"});
  r.push_back({"SimulateSeedOutOfRange", [](Context&) {}, "simulate --preset coin --size 16 --seed 99999999999999999999 --out {D}/sim",
               2, "--seed is out of range"});
  r.push_back({"UnknownLastOption", [](Context& c) { smallSession(c); }, "integrate {D}/s --frobnicate", 2,
               "unknown option --frobnicate"});
  r.push_back({"DeeplyNestedSessionJson", [](Context& c) {
                 smallSession(c);
                 c.session.reset();
                 mdtest::editSessionJson(c.dir / "s", [](md::Json& j) {
                   md::Json deep = md::Json::array();
                   for (int i = 0; i < 300; ++i) deep = md::Json::array({deep});
                   j["sample"]["deep"] = deep;
                 });
               },
               "session check {D}/s", 3, "nested deeper than 256 levels"});
  r.push_back({"CameraWidthBeyondInt", [](Context& c) {
                 smallSession(c);
                 c.session.reset();
                 mdtest::editSessionJson(c.dir / "s", [](md::Json& j) { j["rig"]["camera"]["width"] = 2147483648LL; });
               },
               "session check {D}/s", 3, "2147483648"});
  r.push_back({"MissingJournalIsAProblem", [](Context& c) {
                 smallSession(c);
                 fs::remove(c.dir / "s" / "journal.jsonl");
               },
               "session check {D}/s", 3, "journal"});
  r.push_back({"HistoryParameterOfTheWrongType", [](Context& c) {
                 md::Session& s = smallSession(c);
                 const cv::Mat h(12, 16, CV_32FC1, cv::Scalar(1.0f));
                 s.writeResultExr("height_um", h);
                 fs::create_directories(s.groundTruthDir());
                 md::writeExr(s.groundTruthDir() / "height_um.exr", h, {});
                 s.addHistory("integrate", {{"source", 5}, {"method", "dct"}});
               },
               "evaluate {D}/s", 3, "session.json: field '/history/0/parameters/source': expected a string, found number"});
  r.push_back({"ColourMatrixWithAString", [](Context& c) {
                 smallSession(c);
                 c.session.reset();
                 mdtest::editSessionJson(c.dir / "s", [](md::Json& j) {
                   j["calibration"]["color"]["matrix"] = md::Json::parse(R"([[1,0,0],[0,"x",0],[0,0,1]])");
                 });
               },
               "session check {D}/s", 3, "session.json: field '/calibration/color/matrix/1/1': expected a number, found string"});
  r.push_back({"OverlongPathComponent", [](Context&) {}, "session check {D}/" + std::string(300, 'a'), 4, "File name too long"});
  // ---- a second writer, the folder that refuses, devices ----
  for (const std::string step : {"hdr", "register", "integrate"})
    r.push_back({"SecondWriterRefused_" + step, [](Context& c) { c.lock.emplace(smallSession(c).lockForWriting("fit")); },
                 step + " {D}/s --quiet", 4, "session is being written by `fit` (pid " + std::to_string(::getpid())});
  r.push_back({"CalibrateApplyRefusedWhileWritten", [](Context& c) {
                 md::Session& s = smallSession(c);
                 md::calibration::CalibrationFile f = md::calibration::CalibrationFile::openOrCreate(c.dir / "cal", s.rig());
                 f.setSection("stage", {{"normal", {0.0, 0.0, 1.0}}});
                 c.lock.emplace(s.lockForWriting("fit"));
               },
               "calibrate apply {D}/s {D}/cal", 4, "session is being written by `fit`"});
  r.push_back({"RenderIntoTheSessionRefusedWhileWritten", [](Context& c) { c.lock.emplace(smallSession(c).lockForWriting("fit")); },
               "render {D}/s --led 0 --out {D}/s/results/renders/a.exr", 4, "session is being written by `fit`"});
  r.push_back({"ImmutableResultsFolder", [](Context& c) {
                 md::Session& s = smallSession(c);
                 s.writeResultExr("normals", cv::Mat(12, 16, CV_32FC3, cv::Scalar(0, 0, 1)));
                 if (!setImmutable(s.resultsDir(), true)) {
                   c.skip = true;
                   c.skipWhy = "cannot make a folder immutable here";
                 }
               },
               "integrate {D}/s --quiet", 4, "Operation not permitted (the folder is immutable",
               [](Context& c) { setImmutable(c.dir / "s" / "results", false); }});
  r.push_back({"StageOnAMissingPortIsADeviceError", [](Context& c) {
                 writeText(c.dir / "rig.json", R"({"format": "microdome-rig", "version": 1, "name": "t", "devices": [
                   {"name": "stage", "kind": "stage", "driver": "zaber",
                    "settings": {"port": ")" + (c.dir / "no-such-tty").string() + R"(", "baud": 115200,
                                 "z": {"device": 1, "axis": 1, "microstep_um": 0.047625}}}]})");
               },
               "stage move --z-um 1 --rig {D}/rig.json --timeout-ms 2000", 5, "device error"});
  return r;
}

class BadInput : public ::testing::TestWithParam<Row> {};

// gtest names a row by its name, not its bytes.
void PrintTo(const Row& r, std::ostream* os) { *os << r.name; }

}  // namespace

TEST_P(BadInput, ExitCodeAndMessage) {
  if (!fs::exists(cliBinary())) GTEST_SKIP() << "the microdome CLI is not built";
  const Row& row = GetParam();
  mdtest::TempDir t;
  Context c{t.path};
  row.setup(c);
  if (c.skip) {
    if (row.after) row.after(c);
    GTEST_SKIP() << c.skipWhy;
  }
  const auto [code, out] = runCli(t.path, replaceAll(row.args, "{D}", t.path.string()));
  c.lock.reset();
  if (row.after) row.after(c);
  EXPECT_EQ(code, row.exit_code) << row.args << "\n" << out;
  EXPECT_NE(out.find(row.fragment), std::string::npos) << "expected \"" << row.fragment << "\" in:\n" << out;
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadInput, ::testing::ValuesIn(rows()),
                         [](const ::testing::TestParamInfo<Row>& i) { return i.param.name; });
