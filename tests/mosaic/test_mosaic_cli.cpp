// `microdome mosaic plan|status` end to end: exit codes and messages (docs/mosaic.md, docs/cli.md).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

#include "core/mosaic/mosaic.hpp"
#include "core/util/atomic_file.hpp"
#include "session/session_fixture.hpp"

namespace fs = std::filesystem;

namespace {
fs::path cli() { return fs::path(MICRODOME_BINARY_DIR) / "app" / "cli" / "microdome"; }

struct CliRun {
  int code = -1;
  std::string out;
};
CliRun run(const fs::path& tmp, const std::string& args) {
  const fs::path log = tmp / "cli.log";
  const int st = std::system((cli().string() + " " + args + " >" + log.string() + " 2>&1").c_str());
  CliRun r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = md::readFile(log);
  return r;
}
}  // namespace

TEST(MosaicCli, PlanStatusAndTheirBadInput) {
  mdtest::TempDir t;
  const std::string M = (t.path / "M").string();
  CliRun r = run(t.path, "mosaic plan " + M + " --rect -0.128,-0.128,0.128,0.128 --size 128 --overlap 0.25");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("16 tiles (4 rows x 4 columns of 128x128 px), overlap 32.0 x 32.0 px, canvas 416x416 px"), std::string::npos)
      << r.out;
  r = run(t.path, "mosaic status " + M + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const md::Json st = md::Json::parse(r.out);
  EXPECT_EQ(st["counts"]["planned"], 16);
  EXPECT_EQ(st["canvas_px"][0], 416);
  EXPECT_EQ(st["tiles"][0]["id"], "r00c00");
  // Bad input: exit 3 with what and where.
  r = run(t.path, "mosaic plan " + M + " --rect 0,0,1,1 --size 128");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("25.6 px of the 128 px field"), std::string::npos) << r.out;
  r = run(t.path, "mosaic plan " + M + " --rect 10,0,14,1 --size 512");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("beyond the stage's travel: tile r00c10"), std::string::npos) << r.out;
  r = run(t.path, "mosaic plan " + M + " --polygon \"0,0;1,1;1,0;0,1\"");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("intersects itself"), std::string::npos) << r.out;
  r = run(t.path, "mosaic plan " + M + " --rect 0,0,1");
  EXPECT_EQ(r.code, 2) << r.out;
  // A tile with a session: the plan stays; a tile recorded as captured whose session is gone is missing.
  md::mosaic::Mosaic m = md::mosaic::Mosaic::open(M);
  mdtest::makeSession(m.tileSessionPath("r00c00"));
  m.appendJournal("tile_captured", "r00c01");
  r = run(t.path, "mosaic plan " + M + " --rect -0.1,-0.1,0.1,0.1 --size 128 --overlap 0.25");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("tile r00c00 already has a session"), std::string::npos) << r.out;
  r = run(t.path, "mosaic status " + M);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("r00c01    missing"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("r00c00    partial   0/9 conditions"), std::string::npos) << r.out;
}
