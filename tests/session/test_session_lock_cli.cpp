// `microdome integrate` on a session another writer holds: refused, exit 4, the holder named.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "session/session_fixture.hpp"

namespace fs = std::filesystem;

namespace {

fs::path cliBinary() { return fs::path(MICRODOME_BINARY_DIR) / "app" / "cli" / "microdome"; }

std::pair<int, std::string> runCli(const fs::path& dir, const std::string& args) {
  const fs::path log = dir / "lock_out.txt";
  const int st = std::system((cliBinary().string() + " " + args + " >" + log.string() + " 2>&1").c_str());
  std::ostringstream text;
  text << std::ifstream(log).rdbuf();
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, text.str()};
}

}  // namespace

TEST(SessionLockCli, IntegrateIsRefusedWhileAnotherWriterHoldsTheSession) {
  if (!fs::exists(cliBinary())) GTEST_SKIP() << "the microdome CLI is not built";
  mdtest::TempDir t;
  const fs::path dir = t.path / "s";
  md::Session s = mdtest::makeSession(dir);
  {
    const md::SessionLock lock = s.lockForWriting("fit");
    const auto [code, out] = runCli(t.path, "integrate " + dir.string() + " --quiet");
    EXPECT_EQ(code, 4) << out;
    EXPECT_NE(out.find("session is being written by `fit` (pid " + std::to_string(::getpid())), std::string::npos)
        << out;
  }
  // Released: integrate gets past the lock (and fails only for want of normals).
  const auto [code, out] = runCli(t.path, "integrate " + dir.string() + " --quiet");
  EXPECT_EQ(out.find("being written"), std::string::npos) << out;
}
