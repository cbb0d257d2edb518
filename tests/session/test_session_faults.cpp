// Session writes under faults: a read-only folder, a disk that fills up, a process killed mid-write.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <grp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <opencv2/core.hpp>
#include <thread>

#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "session/session_fixture.hpp"

namespace fs = std::filesystem;
using mdtest::TempDir;

namespace {
cv::Mat noiseFrame(int w, int h, unsigned seed) {
  cv::Mat m(h, w, CV_16UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 4096);
  return m;
}

// Runs `fn` in a child process and returns its exit status (or 128+signal).
template <class F>
int inChild(F&& fn) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    int rc = 99;
    try {
      rc = fn();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: unexpected exception: %s\n", e.what());
      rc = 98;
    } catch (...) {
      rc = 97;
    }
    ::_exit(rc);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}
}  // namespace

TEST(SessionFaults, ReadOnlyFolderGivesAClearErrorAndStillOpensReadOnly) {
  TempDir t;
  const fs::path dir = t.path / "s";
  mdtest::makeSession(dir).writeFrame({"L000", 100, 0}, noiseFrame(16, 12, 1));
  for (auto& e : fs::recursive_directory_iterator(dir))
    fs::permissions(e.path(), fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                    fs::perm_options::remove);
  fs::permissions(dir, fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                  fs::perm_options::remove);
  fs::permissions(t.path, fs::perms::others_read | fs::perms::others_exec, fs::perm_options::add);
  // Root ignores permission bits, so run the check as an unprivileged user when we are root.
  const int rc = inChild([&] {
    if (::geteuid() == 0 && (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0)) return 10;
    try {
      md::Session::open(dir);  // read-write open of a read-only folder must be refused
      return 1;
    } catch (const md::IoError& e) {
      if (std::string(e.what()).find("read-only") == std::string::npos) return 2;
    }
    md::Session ro = md::Session::open(dir, md::Session::Mode::ReadOnly);
    if (ro.readFrame("L000", 100).empty()) return 3;
    try {
      ro.writeFrame({"L001", 100, 0}, noiseFrame(16, 12, 2));
      return 4;
    } catch (const md::IoError& e) {
      if (std::string(e.what()).find("read-only") == std::string::npos) return 5;
    }
    // Even forcing a write past the session object, the OS refuses and the error names the file.
    try {
      md::writeFileAtomic(dir / "frames" / "x.png", "data");
      return 6;
    } catch (const md::IoError& e) {
      const std::string m = e.what();
      if (m.find("frames/x.png") == std::string::npos || m.find("Permission denied") == std::string::npos) return 7;
    }
    return 0;
  });
  EXPECT_EQ(rc, 0) << "child check " << rc << " failed";
}

TEST(SessionFaults, DiskFullDuringAFrameWriteLosesNothing) {
  TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  s.writeFrame({"L000", 100, 0}, noiseFrame(16, 12, 1));
  const std::string sessionBefore = md::readFile(t.path / "s" / "session.json");
  md::setDiskSpaceHookForTesting([](const fs::path&) { return 100LL; });  // 100 bytes left
  try {
    s.writeFrame({"L001", 100, 0}, noiseFrame(16, 12, 2));
    ADD_FAILURE() << "expected disk full";
  } catch (const md::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("L001_100us.png"), std::string::npos) << e.what();
  }
  EXPECT_THROW(s.addHistory("step", {{"a", 1}}), md::IoError);
  md::setDiskSpaceHookForTesting(nullptr);
  EXPECT_FALSE(s.hasFrame("L001", 100));
  EXPECT_EQ(md::readFile(t.path / "s" / "session.json"), sessionBefore);  // untouched
  EXPECT_TRUE(s.history().empty());  // the failed step was rolled back in memory too
  const md::Session again = md::Session::open(t.path / "s");
  EXPECT_EQ(again.readFrame("L000", 100).cols, 16);
  EXPECT_TRUE(again.check().empty());
}

TEST(SessionFaults, RealFileSizeLimitIsReportedAsAnIoError) {
  // The OS itself refuses the write (RLIMIT_FSIZE gives EFBIG, as a full quota would).
  TempDir t;
  mdtest::makeSession(t.path / "s");
  const int rc = inChild([&] {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit lim{8192, 8192};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    md::Session s = md::Session::open(t.path / "s");
    s.writeFrame({"L002", 100, 0}, noiseFrame(16, 12, 3));  // about 1.2 kB: fits
    // (No OpenEXR here: its thread pool does not survive fork() once an earlier test started it.)
    md::Json big = md::Json::array();
    for (int i = 0; i < 10000; ++i) big.push_back(i * 1.5);  // about 80 kB
    try {
      s.writeResultJson("big", big);
      return 1;
    } catch (const md::IoError& e) {
      const std::string m = e.what();
      return m.find("results/big.json") != std::string::npos && m.find("File too large") != std::string::npos ? 0 : 2;
    }
  });
  EXPECT_EQ(rc, 0);
  const md::Session s = md::Session::open(t.path / "s");
  EXPECT_FALSE(s.hasResult("big.json"));
  EXPECT_EQ(s.readFrame("L002", 100).cols, 16);
  for (const auto& p : s.check()) ADD_FAILURE() << p.file << ": " << p.reason;
}

TEST(SessionFaults, ProcessKilledMidWriteLosesAtMostOneFrame) {
  TempDir t;
  const fs::path dir = t.path / "s";
  const md::Rig rig = mdtest::smallRig(1024, 768);  // ~4.5 MB frames: writes take long enough to be hit
  md::Session::create(dir, rig, mdtest::smallPlan(rig));
  auto journalLines = [&] {
    std::error_code ec;
    if (!fs::exists(dir / "journal.jsonl", ec)) return size_t{0};
    const std::string text = md::readFile(dir / "journal.jsonl");
    return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
  };
  for (int attempt = 0; attempt < 3; ++attempt) {
    const size_t before = journalLines();
    const pid_t pid = ::fork();
    if (pid == 0) {
      md::Session s = md::Session::open(dir);
      const cv::Mat f = noiseFrame(1024, 768, 7);
      for (int i = 0;; ++i) s.writeFrame({md::pointConditionId(i % 8), 100.0 + attempt * 1000 + i, 0}, f);
    }
    // Let it write at least one frame, then kill it at an arbitrary moment of the next write.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (journalLines() <= before && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(40 + 61 * attempt));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
  }
  const md::Session s = md::Session::open(dir);  // still opens
  const auto done = s.journal().framesDone();
  EXPECT_GE(done.size(), 3u);
  size_t onDisk = 0, temps = 0;
  for (const auto& e : fs::directory_iterator(dir / "frames")) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp-") != std::string::npos) ++temps;
    else ++onDisk;
  }
  // Every journaled frame is on disk and decodes; at most one complete frame per kill is not yet
  // journaled (written, then killed before the journal line), and at most one partial temp file.
  EXPECT_GE(onDisk, done.size());
  EXPECT_LE(onDisk, done.size() + 3);
  EXPECT_LE(temps, 3u);
  for (const auto& p : s.check())
    EXPECT_TRUE(p.reason.find("temporary file") != std::string::npos || p.reason.find("incomplete") != std::string::npos)
        << p.file << ": " << p.reason;
}

using mdtest::setImmutable;

TEST(SessionFaults, ImmutableFolderIsNamedWithTheRealReason) {
  TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  if (!setImmutable(s.resultsDir(), true)) GTEST_SKIP() << "cannot make a folder immutable here (needs CAP_LINUX_IMMUTABLE)";
  struct Undo {
    fs::path p;
    ~Undo() { setImmutable(p, false); }
  } undo{s.resultsDir()};
  // A result in a sub-folder that cannot be made: the folder that refuses and why, not ENOENT.
  try {
    s.writeResultJson("svbrdf/bases", md::Json::object());
    FAIL() << "wrote into an immutable folder";
  } catch (const md::IoError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find("No such file or directory"), std::string::npos) << m;
    EXPECT_NE(m.find("results/svbrdf does not exist"), std::string::npos) << m;
    EXPECT_NE(m.find("immutable"), std::string::npos) << m;
  }
  // A file right in it: the folder and the reason.
  try {
    s.writeResultExr("normals", cv::Mat(12, 16, CV_32FC3, cv::Scalar(0, 0, 1)));
    FAIL() << "wrote into an immutable folder";
  } catch (const md::IoError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cannot create a file in " + s.resultsDir().string() + ": Operation not permitted"), std::string::npos) << m;
  }
}

TEST(SessionFaults, UnwritableParentOfAMissingFolderIsNamed) {
  TempDir t;
  const fs::path dir = t.path / "s";
  mdtest::makeSession(dir);
  fs::permissions(dir / "results", fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                  fs::perm_options::remove);
  fs::permissions(t.path, fs::perms::others_read | fs::perms::others_exec, fs::perm_options::add);
  const int rc = inChild([&] {
    if (::geteuid() == 0 && (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0)) return 10;
    try {
      md::writeFileAtomic(dir / "results" / "renders" / "a.json", "{}");
      return 1;
    } catch (const md::IoError& e) {
      const std::string m = e.what();
      if (m.find("results/renders does not exist") == std::string::npos) return 2;
      if (m.find((dir / "results").string() + " refuses new entries: Permission denied") == std::string::npos) return 3;
    }
    return 0;
  });
  EXPECT_EQ(rc, 0) << "child check " << rc << " failed";
}
