// `microdome session check` on a capture or simulation that stopped part way: reported as
// incomplete, with the count and the first missing image; `--complete` makes that an error (exit 3).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "core/util/json_util.hpp"
#include "session/session_fixture.hpp"

namespace fs = std::filesystem;

namespace {

fs::path cli() { return fs::path(MICRODOME_BINARY_DIR) / "app" / "cli" / "microdome"; }

struct Ran {
  int code = -1;
  std::string output;
};

Ran run(const fs::path& dir, const std::string& args) {
  const fs::path log = dir / "out.txt";
  const int st = std::system((cli().string() + " " + args + " >" + log.string() + " 2>&1").c_str());
  std::ostringstream text;
  text << std::ifstream(log).rdbuf();
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, text.str()};
}

cv::Mat hdr(int w, int h) { return cv::Mat(h, w, CV_32FC3, cv::Scalar::all(5.0)); }

}  // namespace

TEST(SessionCheckCli, StoppedCaptureIsReportedIncomplete) {
  if (!fs::exists(cli())) GTEST_SKIP() << "the microdome CLI is not built";
  mdtest::TempDir t;
  const fs::path dir = t.path / "s";
  md::Session s = mdtest::makeSession(dir);
  const auto& conds = s.plan().conditions;
  ASSERT_GT(conds.size(), 4u);
  for (size_t i = 0; i < 3; ++i) s.writeHdr({conds[i].id, {100}, 0, 0, 0}, hdr(16, 12));
  const std::string n = std::to_string(conds.size());

  Ran r = run(t.path, "session check " + dir.string());
  EXPECT_EQ(r.code, 0) << r.output;  // consistent so far: a resume continues it
  EXPECT_NE(r.output.find("incomplete: 3 of " + n), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("hdr/" + conds[3].id + ".exr"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("consistent and complete"), std::string::npos) << r.output;
  r = run(t.path, "session check " + dir.string() + " --complete");
  EXPECT_EQ(r.code, 3) << r.output;
  r = run(t.path, "session check " + dir.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const md::Json j = md::Json::parse(r.output);
  EXPECT_EQ(j["complete"], false);
  EXPECT_EQ(j["hdr_images"], 3);
  EXPECT_EQ(j["first_missing"], conds[3].id);

  for (size_t i = 3; i < conds.size(); ++i) s.writeHdr({conds[i].id, {100}, 0, 0, 0}, hdr(16, 12));
  r = run(t.path, "session check " + dir.string() + " --complete");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("consistent and complete"), std::string::npos) << r.output;

  // without its journal nothing written can be checked: a problem (exit 3)
  fs::remove(dir / "journal.jsonl");
  r = run(t.path, "session check " + dir.string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("journal.jsonl: missing"), std::string::npos) << r.output;
}

TEST(SessionCheckCli, OverlongPathComponentIsAnIoError) {
  // a 300-character path component exited 1 (an unexpected error) instead of 4 (I/O)
  if (!fs::exists(cli())) GTEST_SKIP() << "the microdome CLI is not built";
  mdtest::TempDir t;
  const fs::path bad = t.path / std::string(300, 'a') / "S";
  const Ran r = run(t.path, "session check " + bad.string());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find(std::string(300, 'a')), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("File name too long"), std::string::npos) << r.output;
}
