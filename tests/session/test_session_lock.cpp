// The session lock: one writer at a time, the holder named in the
// refusal, and a lock file left by a killed process never blocks (flock dies with its process).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/util/error.hpp"
#include "session/session_fixture.hpp"

namespace fs = std::filesystem;

namespace {

std::string refusal(const md::Session& s, const std::string& step) {
  try {
    md::SessionLock l = s.lockForWriting(step);
  } catch (const md::IoError& e) {
    return e.what();
  }
  return {};
}

std::string slurp(const fs::path& p) {
  std::ostringstream o;
  o << std::ifstream(p).rdbuf();
  return o.str();
}

}  // namespace

TEST(SessionLock, SecondWriterInOneProcessIsRefusedNamingTheHolder) {
  mdtest::TempDir t;
  md::Session s = mdtest::makeSession(t.path / "s");
  md::SessionLock first = s.lockForWriting("fit");
  ASSERT_TRUE(first.held());
  EXPECT_NE(slurp(t.path / "s" / ".lock").find("\"step\":\"fit\""), std::string::npos);
  const std::string msg = refusal(s, "normals");
  EXPECT_NE(msg.find("session is being written by `fit` (pid " + std::to_string(::getpid())), std::string::npos) << msg;
  EXPECT_NE(msg.find("since "), std::string::npos) << msg;
  // Moved, still held; released, the next writer gets it.
  md::SessionLock moved = std::move(first);
  EXPECT_FALSE(first.held());
  EXPECT_FALSE(refusal(s, "normals").empty());
  moved.release();
  EXPECT_TRUE(refusal(s, "normals").empty());
  { md::SessionLock again = s.lockForWriting("integrate"); }
  EXPECT_TRUE(refusal(s, "fit").empty());
}

TEST(SessionLock, ReadOnlySessionCannotBeLocked) {
  mdtest::TempDir t;
  mdtest::makeSession(t.path / "s");
  const md::Session ro = md::Session::open(t.path / "s", md::Session::Mode::ReadOnly);
  EXPECT_THROW(ro.lockForWriting("fit"), md::IoError);
}

TEST(SessionLock, ChildHoldsItThenIsKilledAndTheStaleLockDoesNotBlock) {
  mdtest::TempDir t;
  const fs::path dir = t.path / "s";
  md::Session s = mdtest::makeSession(dir);
  int pipeFd[2];
  ASSERT_EQ(::pipe(pipeFd), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipeFd[0]);
    try {
      md::SessionLock l = md::SessionLock::acquire(dir, "fit");
      const char ok = 'k';
      if (::write(pipeFd[1], &ok, 1) != 1) ::_exit(2);
      for (;;) ::pause();  // holds the lock until killed
    } catch (...) {
      ::_exit(1);
    }
  }
  ::close(pipeFd[1]);
  char c = 0;
  ASSERT_EQ(::read(pipeFd[0], &c, 1), 1) << "the child did not take the lock";
  ::close(pipeFd[0]);
  const std::string msg = refusal(s, "integrate");
  EXPECT_NE(msg.find("`fit` (pid " + std::to_string(child)), std::string::npos) << msg;

  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  // The dead child's name is still in .lock, but nothing holds the flock: it is taken again.
  EXPECT_NE(slurp(dir / ".lock").find("\"pid\":" + std::to_string(child)), std::string::npos);
  md::SessionLock l = s.lockForWriting("integrate");
  EXPECT_TRUE(l.held());
  EXPECT_NE(slurp(dir / ".lock").find("\"pid\":" + std::to_string(::getpid())), std::string::npos);
}
