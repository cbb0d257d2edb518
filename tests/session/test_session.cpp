// The session format v1: round trips and every kind of bad input named in the foundation issue.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"
#include "session/session_fixture.hpp"

namespace fs = std::filesystem;
using mdtest::TempDir;

namespace {

cv::Mat frame16(int w, int h, uint16_t base) {
  cv::Mat m(h, w, CV_16UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<cv::Vec3w>(y, x) = cv::Vec3w(base + x, base + y, base + x + y);
  return m;
}

cv::Mat hdr(int w, int h, float scale) {
  cv::Mat m(h, w, CV_32FC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<cv::Vec3f>(y, x) = cv::Vec3f(scale * x, scale * y, scale);
  return m;
}

// Expects `fn` to throw an md::Error whose message contains every one of `parts`.
template <class E = md::Error, class F>
void expectError(F&& fn, std::initializer_list<std::string> parts) {
  try {
    fn();
    FAIL() << "expected an error";
  } catch (const E& e) {
    const std::string msg = e.what();
    for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "message '" << msg << "' lacks '" << p << "'";
  }
}

}  // namespace

TEST(Session, CreateOpenRoundTrip) {
  TempDir t;
  const fs::path dir = t.path / "s";
  {
    md::Session s = mdtest::makeSession(dir);
    s.addHistory("test-step", {{"alpha", 1.5}});
  }
  for (const char* sub : {"frames", "hdr", "calibration", "results"}) EXPECT_TRUE(fs::is_directory(dir / sub)) << sub;
  const md::Session s = md::Session::open(dir);
  EXPECT_EQ(s.rig().lights.size(), 8u);
  EXPECT_EQ(s.rig().camera.width, 16);
  EXPECT_NEAR(s.rig().lights[3].position_mm.y(), 30 * std::sin(3 * M_PI / 4), 1e-12);
  EXPECT_EQ(s.plan().conditions.size(), 9u);
  ASSERT_EQ(s.history().size(), 1u);
  EXPECT_EQ(s.history()[0].step, "test-step");
  EXPECT_DOUBLE_EQ(s.history()[0].parameters["alpha"].get<double>(), 1.5);
  EXPECT_EQ(s.sample()["name"], "test sample");
  EXPECT_EQ(s.document()["schema_version"], md::kSessionSchemaVersion);
}

TEST(Session, RefusesToOverwriteAnExistingSession) {
  TempDir t;
  mdtest::makeSession(t.path / "s");
  expectError<md::InputError>([&] { mdtest::makeSession(t.path / "s"); }, {"session.json", "already exists"});
}

TEST(Session, FramesAndHdrRoundTripLosslessly) {
  TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  const cv::Mat f = frame16(16, 12, 1000);
  s.writeFrame({"L003", 100, 4.0}, f);
  const cv::Mat back = s.readFrame("L003", 100);
  EXPECT_EQ(cv::norm(back, f, cv::NORM_INF), 0.0);
  EXPECT_TRUE(s.journal().framesDone().count(md::Journal::frameKey("L003", 100)));

  const cv::Mat h = hdr(16, 12, 0.25f);
  s.writeHdr({"L003", {100, 1000}, 4.0, 60.0, 0.01}, h, /*half=*/false);
  EXPECT_EQ(cv::norm(s.readHdr("L003"), h, cv::NORM_INF), 0.0);
  const cv::Mat roi = s.readHdr("L003", cv::Rect(3, 2, 5, 4));
  EXPECT_EQ(cv::norm(roi, h(cv::Rect(3, 2, 5, 4)), cv::NORM_INF), 0.0);
  const md::HdrInfo info = s.readHdrInfo("L003");
  ASSERT_EQ(info.exposures_us.size(), 2u);
  EXPECT_DOUBLE_EQ(info.exposures_us[1], 1000);
  EXPECT_DOUBLE_EQ(info.dynamic_range_db, 60.0);
  const md::ExrHeaderInfo hdrHeader = md::readExrHeader(s.hdrPath("L003"));
  EXPECT_EQ(hdrHeader.strings.at("microdome.condition"), "L003");
  EXPECT_EQ(hdrHeader.strings.at("microdome.kind"), "point");
  EXPECT_DOUBLE_EQ(hdrHeader.numbers.at("microdome.led"), 3);
  EXPECT_TRUE(s.check().empty());
}

TEST(Session, HalfFloatHdrKeepsHalfPrecision) {
  TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  const cv::Mat h = hdr(16, 12, 3.3f);
  s.writeHdr({"L000", {100}, 0, 0, 0}, h, /*half=*/true);
  const cv::Mat back = s.readHdr("L000");
  cv::Mat rel;
  cv::absdiff(back, h, rel);
  double maxErr = 0;
  cv::minMaxLoc(rel.reshape(1), nullptr, &maxErr);
  EXPECT_LE(maxErr, 50.0 * 3.3 / 1024.0);  // half has 11 significant bits
  EXPECT_GT(cv::norm(back), 0.0);
}

TEST(Session, BrightHdrIsStoredAsScaledHalfAndReadBackInDnPerSecond) {
  TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  // 1.2e7 DN/s (a short exposure of a specular highlight) is far past the half range (65504).
  cv::Mat h(12, 16, CV_32FC3);
  for (int y = 0; y < h.rows; ++y)
    for (int x = 0; x < h.cols; ++x) h.at<cv::Vec3f>(y, x) = cv::Vec3f(1.2e7f, 0.37f, 5000.0f + 17.0f * x) * (1.0f + y);
  s.writeHdr({"L000", {100}, 0, 0, 0}, h);
  const md::ExrHeaderInfo head = md::readExrHeader(s.hdrPath("L000"));
  ASSERT_TRUE(head.numbers.count(md::kExrScaleAttribute));
  const double scale = head.numbers.at(md::kExrScaleAttribute);
  EXPECT_EQ(scale, std::exp2(std::round(std::log2(scale))));  // a power of two
  EXPECT_LE(1.2e7 * 12 / scale, 32768.0);
  const cv::Mat back = s.readHdr("L000");
  const cv::Mat roi = s.readHdr("L000", cv::Rect(2, 3, 4, 5));
  for (int y = 0; y < h.rows; ++y)
    for (int x = 0; x < h.cols; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = h.at<cv::Vec3f>(y, x)[c];
        EXPECT_NEAR(back.at<cv::Vec3f>(y, x)[c], v, v * 4.9e-4f) << x << "," << y << "," << c;
      }
  EXPECT_EQ(cv::norm(roi, back(cv::Rect(2, 3, 4, 5)), cv::NORM_INF), 0.0);
  // A dim image needs no scale.
  s.writeHdr({"L001", {100}, 0, 0, 0}, hdr(16, 12, 3.3f));
  EXPECT_FALSE(md::readExrHeader(s.hdrPath("L001")).numbers.count(md::kExrScaleAttribute));
}

TEST(SessionBadInput, BadJsonNamesFileLineAndColumn) {
  TempDir t;
  mdtest::makeSession(t.path / "s");
  std::string text = md::readFile(t.path / "s" / "session.json");
  text.insert(text.find("\"rig\""), "{{oops ");
  md::writeFileAtomic(t.path / "s" / "session.json", text);
  expectError<md::InputError>([&] { md::Session::open(t.path / "s"); }, {"session.json", "line ", "column", "invalid JSON"});
}

TEST(SessionBadInput, DeeplyNestedJsonIsRefusedOnRead) {
  // A 10^5-deep array would pass the reader and overflow the stack when session.json is saved.
  TempDir t;
  mdtest::makeSession(t.path / "s");
  std::string text = md::readFile(t.path / "s" / "session.json");
  text.insert(text.find('{') + 1, "\"sample\": " + std::string(100000, '[') + std::string(100000, ']') + ",");
  md::writeFileAtomic(t.path / "s" / "session.json", text);
  expectError<md::InputError>([&] { md::Session::open(t.path / "s"); },
                              {"session.json", "line 1", "/sample", "nested deeper than 256 levels"});
  // an ordinary nesting depth still reads
  md::writeFileAtomic(t.path / "n.json", "{\"a\": " + std::string(200, '[') + std::string(200, ']') + ", \"s\": \"[[[{\"}");
  EXPECT_EQ(md::readJsonFile(t.path / "n.json")["s"], "[[[{");
}

TEST(SessionBadInput, MissingKeyIsNamedByItsPath) {
  TempDir t;
  mdtest::makeSession(t.path / "s");
  mdtest::editSessionJson(t.path / "s", [](md::Json& d) { d["rig"]["camera"].erase("width"); });
  expectError<md::InputError>([&] { md::Session::open(t.path / "s"); }, {"session.json", "/rig/camera/width", "missing key"});
}

TEST(SessionBadInput, CameraSizeBeyondIntIsNamedWithItsValue) {
  // a width of 2^31 was called "image size must be positive" (it wrapped to a negative int)
  TempDir t;
  mdtest::makeSession(t.path / "s");
  mdtest::editSessionJson(t.path / "s", [](md::Json& d) { d["rig"]["camera"]["width"] = 2147483648LL; });
  expectError<md::InputError>([&] { md::Session::open(t.path / "s"); },
                              {"session.json", "/rig/camera/width", "must be 1..65536 pixels, got 2147483648"});
  mdtest::editSessionJson(t.path / "s", [](md::Json& d) {
    d["rig"]["camera"]["width"] = 16;
    d["rig"]["camera"]["height"] = 0;
  });
  expectError<md::InputError>([&] { md::Session::open(t.path / "s"); }, {"/rig/camera/height", "got 0"});
}

TEST(SessionBadInput, WrongTypeIsNamed) {
  TempDir t;
  mdtest::makeSession(t.path / "s");
  mdtest::editSessionJson(t.path / "s", [](md::Json& d) { d["rig"]["lights"][2]["position_mm"][1] = "north"; });
  expectError<md::InputError>([&] { md::Session::open(t.path / "s"); },
                              {"/rig/lights/2/position_mm/1", "expected a number, found string"});
}

TEST(SessionBadInput, LedIndexOutOfRangeAndDuplicateIds) {
  TempDir t;
  mdtest::makeSession(t.path / "s");
  mdtest::editSessionJson(t.path / "s", [](md::Json& d) { d["capture_plan"]["conditions"][4]["led"] = 40; });
  expectError<md::InputError>([&] { md::Session::open(t.path / "s"); }, {"/capture_plan/conditions/4/led", "out of range", "8 lights"});
  mdtest::editSessionJson(t.path / "s", [](md::Json& d) {
    d["capture_plan"]["conditions"][4]["led"] = 3;
    d["capture_plan"]["conditions"][5]["id"] = "L003";
  });
  expectError<md::InputError>([&] { md::Session::open(t.path / "s"); }, {"/capture_plan/conditions/5/id", "duplicate"});
}

TEST(SessionBadInput, NewerSchemaIsRefusedAndNotRewritten) {
  TempDir t;
  mdtest::makeSession(t.path / "s");
  mdtest::editSessionJson(t.path / "s", [](md::Json& d) { d["schema_version"] = 99; });
  const std::string before = md::readFile(t.path / "s" / "session.json");
  expectError<md::InputError>([&] { md::Session::open(t.path / "s"); }, {"schema version 99", "newer MicroDome"});
  EXPECT_EQ(md::readFile(t.path / "s" / "session.json"), before);
  mdtest::editSessionJson(t.path / "s", [](md::Json& d) { d["schema_version"] = 0; });
  expectError<md::InputError>([&] { md::Session::open(t.path / "s"); }, {"unknown schema version 0"});
}

TEST(SessionBadInput, ForeignFolderAndEmptyFile) {
  TempDir t;
  fs::create_directories(t.path / "photos");
  expectError<md::IoError>([&] { md::Session::open(t.path / "photos"); }, {"session.json", "not a MicroDome session"});
  std::ofstream(t.path / "photos" / "session.json") << "";
  expectError<md::InputError>([&] { md::Session::open(t.path / "photos"); }, {"session.json", "invalid JSON"});
  std::ofstream(t.path / "photos" / "session.json") << "[1, 2, 3]";
  expectError<md::InputError>([&] { md::Session::open(t.path / "photos"); }, {"expected an object"});
}

TEST(SessionBadInput, RegionReadOfAnHdrOfTheWrongSizeNamesTheSize) {
  // a region read of a too-small HDR image said "requested region lies outside the image"
  TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  s.writeHdr({"L000", {100}, 0, 0, 0}, hdr(16, 12, 1.0f));
  md::ExrWriteOptions o;
  md::writeExr(s.hdrPath("L000"), hdr(8, 6, 1.0f), o);
  expectError<md::InputError>([&] { s.readHdr("L000", cv::Rect(4, 4, 8, 8)); },
                              {"L000.exr", "image is 8x6 but the camera is 16x12"});
  expectError<md::InputError>([&] { s.readHdr("L000"); }, {"image is 8x6 but the camera is 16x12"});
}

TEST(SessionBadInput, TruncatedExrIsReportedWithItsFile) {
  TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  s.writeHdr({"L001", {100}, 0, 0, 0}, hdr(16, 12, 1.0f), false);
  const fs::path p = s.hdrPath("L001");
  const std::string bytes = md::readFile(p);
  md::writeFileAtomic(p, std::string_view(bytes).substr(0, bytes.size() * 2 / 3));
  expectError<md::InputError>([&] { s.readHdr("L001"); }, {"hdr/L001.exr", "corrupt or truncated"});
  md::writeFileAtomic(p, "definitely not an EXR");
  expectError<md::InputError>([&] { s.readHdr("L001"); }, {"hdr/L001.exr"});
  const auto problems = s.check();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].file, "hdr/L001.exr");
}

TEST(SessionBadInput, FrameOfTheWrongSize) {
  TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  expectError<md::InputError>([&] { s.writeFrame({"L002", 100, 0}, frame16(15, 12, 0)); }, {"15x12", "camera is 16x12"});
  EXPECT_FALSE(s.hasFrame("L002", 100));
  // A frame replaced on disk by one of another size is caught on read and by check().
  s.writeFrame({"L002", 100, 0}, frame16(16, 12, 0));
  md::writePng16(s.framePath("L002", 100), frame16(20, 12, 0));
  expectError<md::InputError>([&] { s.readFrame("L002", 100); }, {"L002_100us.png", "20x12"});
  const auto problems = s.check();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].reason.find("20x12"), std::string::npos);
}

TEST(SessionBadInput, MissingFrameIsReported) {
  TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  s.writeFrame({"L004", 1000, 0}, frame16(16, 12, 5));
  fs::remove(s.framePath("L004", 1000));
  expectError<md::IoError>([&] { s.readFrame("L004", 1000); }, {"L004_1000us.png", "missing"});
  const auto problems = s.check();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].file, "frames/L004_1000us.png");
  EXPECT_NE(problems[0].reason.find("journal records this frame"), std::string::npos);
}

TEST(SessionBadInput, UnknownConditionAndNonFiniteHdr) {
  TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  expectError<md::InputError>([&] { s.writeFrame({"L999", 100, 0}, frame16(16, 12, 0)); }, {"no condition \"L999\""});
  cv::Mat h = hdr(16, 12, 1.0f);
  h.at<cv::Vec3f>(5, 7)[1] = std::numeric_limits<float>::quiet_NaN();
  expectError<md::InputError>([&] { s.writeHdr({"L000", {100}, 0, 0, 0}, h); }, {"non-finite", "x 7, y 5"});
  EXPECT_FALSE(s.hasHdr("L000"));
}

TEST(SessionBadInput, MissingJournalIsAProblem) {
  // after journal.jsonl was deleted, `session check` called the session consistent
  TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  s.writeHdr({"L000", {100}, 0, 0, 0}, hdr(16, 12, 1.0f));
  EXPECT_TRUE(s.check().empty());
  fs::remove(t.path / "s" / "journal.jsonl");
  const auto problems = md::Session::open(t.path / "s", md::Session::Mode::ReadOnly).check();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].file, "journal.jsonl");
  EXPECT_NE(problems[0].reason.find("missing"), std::string::npos) << problems[0].reason;
}

TEST(SessionBadInput, HalfFloatLimitBlockInHdrIsCaught) {
  // a block of half -65504 passed session check and the fit (a weight map peaked at 32665)
  TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  cv::Mat h = hdr(16, 12, 1.0f);
  s.writeHdr({"L000", {100}, 0, 0, 0}, h, /*half=*/true);
  h(cv::Rect(7, 5, 3, 2)).setTo(cv::Scalar::all(-65504.0));
  md::ExrWriteOptions raw;
  raw.half = true;
  md::writeExr(s.hdrPath("L000"), h, raw);  // planted behind the session's back, as a corrupt file would be
  expectError<md::InputError>([&] { s.readHdr("L000"); }, {"L000.exr", "-65504", "half-float limit", "x 7, y 5"});
  const auto problems = s.check();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].file, "hdr/L000.exr");
  EXPECT_NE(problems[0].reason.find("half-float limit"), std::string::npos) << problems[0].reason;
  // a region clear of the block still reads
  EXPECT_EQ(s.readHdr("L000", cv::Rect(0, 0, 4, 4)).cols, 4);
}

TEST(SessionJournal, TornLastLineIsIgnoredButEarlierGarbageIsAnError) {
  TempDir t;
  {
    md::Session s = mdtest::makeSession(t.path / "s");
    s.writeFrame({"L000", 100, 0}, frame16(16, 12, 1));
  }
  const fs::path j = t.path / "s" / "journal.jsonl";
  {
    std::ofstream out(j, std::ios::app);
    out << R"({"event":"frame","condition":"L001","expo)";  // died mid-append
  }
  md::Session s = md::Session::open(t.path / "s");
  bool torn = false;
  const auto entries = s.journal().entries(&torn);
  EXPECT_TRUE(torn);
  EXPECT_EQ(s.journal().framesDone().size(), 1u);
  // Garbage before the last line is corruption, reported with the line number.
  std::string text = md::readFile(j);
  text.insert(0, "not json at all\n");
  md::writeFileAtomic(j, text);
  expectError<md::InputError>([&] { md::Session::open(t.path / "s"); }, {"journal.jsonl:1", "not valid JSON"});
}
