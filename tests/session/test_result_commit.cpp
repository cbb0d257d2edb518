// A step's results and its history entry commit together (core/session/result_commit.hpp): a full
// disk before the commit point leaves neither, a stop after it is completed by the next writer.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/height/height_session.hpp"
#include "core/session/result_commit.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "session/session_fixture.hpp"

namespace fs = std::filesystem;

namespace {

struct DiskHook {
  explicit DiskHook(md::DiskSpaceHook h) { md::setDiskSpaceHookForTesting(std::move(h)); }
  ~DiskHook() { md::setDiskSpaceHookForTesting(nullptr); }
};

// A session with a tilted-plane normal map to integrate.
md::Session sessionWithNormals(const fs::path& dir, float tilt = 0.1f) {
  md::Session s = mdtest::makeSession(dir);
  cv::Mat n(12, 16, CV_32FC3, cv::Scalar(tilt, 0.0f, std::sqrt(1.0f - tilt * tilt)));
  s.writeResultExr("normals", n);
  return s;
}

int countSteps(const md::Session& s, const std::string& step) {
  int n = 0;
  for (const auto& h : s.history()) n += h.step == step;
  return n;
}

std::vector<fs::path> stagingFolders(const md::Session& s) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(s.resultsDir()))
    if (e.path().filename().string().rfind(md::kCommitStagingPrefix, 0) == 0) out.push_back(e.path());
  return out;
}

std::string bytes(const fs::path& p) {
  std::ostringstream o;
  o << std::ifstream(p, std::ios::binary).rdbuf();
  return o.str();
}

bool endsWith(const fs::path& p, const std::string& name) { return p.filename().string() == name; }

}  // namespace

TEST(ResultCommit, FullDiskOnSessionJsonLeavesNeitherResultsNorEntry) {
  mdtest::TempDir t;
  md::Session s = sessionWithNormals(t.path / "s");
  {
    // The results fit, session.json does not.
    DiskHook hook([](const fs::path& p) { return endsWith(p, "session.json") ? 10LL : (1LL << 40); });
    EXPECT_THROW(md::height::integrateSession(s, {}), md::IoError);
  }
  EXPECT_FALSE(fs::exists(s.resultsDir() / "height_um.exr")) << "results without their history entry";
  EXPECT_FALSE(fs::exists(s.resultsDir() / "height_preview.png"));
  EXPECT_EQ(countSteps(md::Session::open(s.dir()), "integrate"), 0);
  EXPECT_TRUE(stagingFolders(s).empty());
  // With room again, the same step lands with its entry and files.
  md::height::integrateSession(s, {});
  EXPECT_TRUE(fs::exists(s.resultsDir() / "height_um.exr"));
  const md::Session again = md::Session::open(s.dir());
  ASSERT_EQ(countSteps(again, "integrate"), 1);
  const md::Json rec = again.document()["history"].back()["results"];
  EXPECT_EQ(rec["files"], md::Json({"height_preview.png", "height_um.exr"}));
}

TEST(ResultCommit, FullDiskWhileWritingResultsKeepsTheOldOnes) {
  mdtest::TempDir t;
  md::Session s = sessionWithNormals(t.path / "s");
  md::height::integrateSession(s, {});
  const std::string before = bytes(s.resultsDir() / "height_um.exr");
  s.writeResultExr("normals", cv::Mat(12, 16, CV_32FC3, cv::Scalar(0.3f, 0.0f, std::sqrt(1.0f - 0.09f))));
  {
    // The new height map is written, the preview does not fit.
    DiskHook hook([](const fs::path& p) { return endsWith(p, "height_preview.png") ? 10LL : (1LL << 40); });
    EXPECT_THROW(md::height::integrateSession(s, {}), md::IoError);
  }
  EXPECT_EQ(bytes(s.resultsDir() / "height_um.exr"), before) << "a half-written step replaced a recorded result";
  EXPECT_EQ(countSteps(md::Session::open(s.dir()), "integrate"), 1);
  EXPECT_TRUE(stagingFolders(s).empty());
}

TEST(ResultCommit, RecordedButUnmovedResultsAreMovedByTheNextWriter) {
  mdtest::TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  // A folder where the result goes makes its rename fail after the commit point.
  fs::create_directories(s.resultsDir() / "x" / "a.json" / "blocker");
  {
    md::ResultCommit c(s, "step");
    c.writeJson("x/a", md::Json{{"v", 7}});
    try {
      c.commit({{"p", 1}});
      FAIL() << "the rename over a folder should have failed";
    } catch (const md::IoError& e) {
      EXPECT_NE(std::string(e.what()).find("recorded in session.json"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(countSteps(md::Session::open(s.dir()), "step"), 1);
  ASSERT_EQ(stagingFolders(s).size(), 1u) << "the recorded results were lost";
  fs::remove_all(s.resultsDir() / "x" / "a.json");
  const md::SessionLock lock = s.lockForWriting("next");
  EXPECT_TRUE(stagingFolders(s).empty());
  EXPECT_EQ(md::readJsonFile(s.resultsDir() / "x" / "a.json")["v"], 7);
}

TEST(ResultCommit, StagingOfAKilledStepIsRemovedByTheNextWriter) {
  mdtest::TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  s.writeResultJson("y", md::Json{{"old", true}});
  const pid_t pid = ::fork();
  if (pid == 0) {
    md::Session child = md::Session::open(s.dir());
    auto* c = new md::ResultCommit(child, "killed");  // never destroyed: the process dies mid-step
    c->writeJson("y", md::Json{{"old", false}});
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_EQ(stagingFolders(s).size(), 1u);
  bool reported = false;
  for (const auto& p : md::Session::open(s.dir(), md::Session::Mode::ReadOnly).check())
    reported |= p.file.find(md::kCommitStagingPrefix) != std::string::npos;
  EXPECT_TRUE(reported) << "session check does not report the stopped step's staging folder";
  const md::SessionLock lock = s.lockForWriting("next");
  EXPECT_TRUE(stagingFolders(s).empty());
  EXPECT_EQ(md::readJsonFile(s.resultsDir() / "y.json")["old"], true);
  EXPECT_EQ(countSteps(md::Session::open(s.dir()), "killed"), 0);
}

TEST(ResultCommit, RetiredFilesGoWithTheCommit) {
  mdtest::TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  s.writeResultJson("svbrdf/stale", md::Json::object());
  md::ResultCommit c(s, "fit");
  c.writeJson("svbrdf/bases", md::Json{{"k", 1}});
  c.remove("svbrdf/stale.json");
  EXPECT_TRUE(fs::exists(s.resultsDir() / "svbrdf" / "stale.json"));
  c.commit({});
  EXPECT_FALSE(fs::exists(s.resultsDir() / "svbrdf" / "stale.json"));
  EXPECT_TRUE(fs::exists(s.resultsDir() / "svbrdf" / "bases.json"));
  EXPECT_THROW(c.path("../session.json"), md::InputError);
}

TEST(ResultCommit, ABadResultsRecordIsNamedByItsPointer) {
  mdtest::TempDir t;
  const fs::path dir = t.path / "s";
  {
    md::Session s = mdtest::makeSession(dir);
    md::ResultCommit c(s, "step");
    c.writeJson("z", md::Json::object());
    c.commit({});
  }
  mdtest::editSessionJson(dir, [](md::Json& j) { j["history"][0]["results"]["files"] = 5; });
  try {
    md::Session::open(dir);
    FAIL() << "a history entry with files = 5 was accepted";
  } catch (const md::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/history/0/results/files"), std::string::npos) << e.what();
  }
}
