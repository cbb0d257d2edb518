// The fit, render and simulate commands refusing bad requests before any work:
// a resume of a fit with a fixed K, an absurd thread count, a render into a .png, a seed beyond
// the integers. A small imported DiLiGenT sphere (40 px, 24 lights) is fitted once for all of them.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/util/json_util.hpp"
#include "diligent_sphere.hpp"

namespace fs = std::filesystem;
using md::Json;

namespace {

fs::path cli() { return fs::path(MICRODOME_BINARY_DIR) / "app" / "cli" / "microdome"; }

using md::test::writeDiligentSphere;

struct Ran {
  int code = -1;
  std::string output;
};

// Runs the CLI with `args`, returning its exit code and what it wrote on stdout and stderr.
Ran run(const fs::path& dir, const std::string& args) {
  const fs::path log = dir / "out.txt";
  const int st = std::system((cli().string() + " " + args + " >" + log.string() + " 2>&1").c_str());
  std::ostringstream text;
  text << std::ifstream(log).rdbuf();
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, text.str()};
}

class FitCli : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    if (!fs::exists(cli())) return;
    root_ = fs::temp_directory_path() / ("md-test-fit-cli-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    writeDiligentSphere(root_ / "sphere");
    session_ = root_ / "S";
    ok_ = run(root_, "import " + (root_ / "sphere").string() + " --out " + session_.string()).code == 0 &&
          run(root_, "normals " + session_.string() + " --method ps --quiet").code == 0;
  }
  static void TearDownTestSuite() {
    if (!root_.empty()) fs::remove_all(root_);
  }
  void SetUp() override {
    if (!fs::exists(cli())) GTEST_SKIP() << "the microdome CLI is not built";
    ASSERT_TRUE(ok_) << "import or normals failed in " << root_;
  }
  static inline fs::path root_, session_;
  static inline bool ok_ = false;
};

}  // namespace

TEST_F(FitCli, ResumeOfAFitWithAFixedKKeepsItsK) {
  // `fit --resume` of a `fit --k 2` exited 2 with "--k expects 1..16 or 'auto'"
  Ran r = run(root_, "fit " + session_.string() + " --k 2 --max-iterations 1 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run(root_, "fit " + session_.string() + " --resume --max-iterations 2 --quiet");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("--k expects"), std::string::npos) << r.output;
  const Json fj = md::readJsonFile(session_ / "results" / "svbrdf" / "fit.json");
  EXPECT_EQ(fj["options"]["K"], 2) << fj["options"].dump();
  // a resume that asks for another K is still refused, naming the field
  r = run(root_, "fit " + session_.string() + " --resume --k 3 --quiet");
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("options/K"), std::string::npos) << r.output;
}

TEST_F(FitCli, AbsurdThreadCountIsRefusedBeforeAnyWork) {
  const Ran r = run(root_, "fit " + session_.string() + " --k 1 --threads 100000 --quiet");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("threads"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0..256"), std::string::npos) << r.output;
}

TEST_F(FitCli, RenderRefusesAnOutputThatIsNotOpenExr) {
  // `render --out x.png` wrote OpenEXR bytes into a .png
  ASSERT_EQ(run(root_, "fit " + session_.string() + " --k 1 --max-iterations 1 --quiet").code, 0);
  const fs::path png = root_ / "x.png";
  Ran r = run(root_, "render " + session_.string() + " --led 0 --out " + png.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(".exr"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(png));
  r = run(root_, "render " + session_.string() + " --led 0 --out " + (root_ / "x.exr").string() + " --png " +
                     (root_ / "x.jpg").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_FALSE(fs::exists(root_ / "x.exr"));
  r = run(root_, "render " + session_.string() + " --led 0 --out " + (root_ / "x.EXR").string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(root_ / "x.EXR"));
}

TEST_F(FitCli, IntegerFlagsBeyondTheirRangeAreRefused) {
  // `simulate --seed 99999999999999999999` was silently clamped to 2^63 - 1
  Ran r = run(root_, "simulate --preset coin --size 16 --seed 99999999999999999999 --out " + (root_ / "sim").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--seed is out of range"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(root_ / "sim"));
  r = run(root_, "fit " + session_.string() + " --seed 99999999999999999999 --quiet");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("'--seed': must be 0..9007199254740992"), std::string::npos) << r.output;
}

TEST_F(FitCli, UnknownLastOptionIsCalledUnknown) {
  // an unknown last flag was reported as "option --frobnicate needs a value"
  Ran r = run(root_, "fit " + session_.string() + " --quiet --frobnicate");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown option --frobnicate"), std::string::npos) << r.output;
  // a known option given last without its value still needs one
  r = run(root_, "fit " + session_.string() + " --quiet --k");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("option --k needs a value"), std::string::npos) << r.output;
}
