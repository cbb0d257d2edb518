// The small version of the independent test set: samples rendered by tests/indep (not by
// core/sim), imported as DiLiGenT, processed by the standard commands (normals --method ps, fit,
// evaluate) and scored by md-indep-score against the renderer's own truth. The bounds are the
// figures measured at these sizes with a margin (docs/benchmarks.md has the full set's).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <unistd.h>

#include "core/util/json_util.hpp"

namespace fs = std::filesystem;
using md::Json;

namespace {
fs::path cli() { return fs::path(MICRODOME_BINARY_DIR) / "app" / "cli" / "microdome"; }

struct PipelineRun {
  fs::path dir;
  Json score;
};

// render -> import -> normals (PS) -> fit -> evaluate -> score
PipelineRun pipeline(const std::string& sample, int size, int lights, const std::string& fitArgs) {
  PipelineRun r;
  r.dir = fs::temp_directory_path() / ("md-test-indep-" + sample + "-" + std::to_string(::getpid()));
  fs::remove_all(r.dir);
  fs::create_directories(r.dir);
  const fs::path cap = r.dir / "capture", S = r.dir / "S", log = r.dir / "log.txt";
  // stdout to `out` when given, else with stderr to the log
  auto run = [&](const std::string& cmd, const fs::path& out = {}) {
    const std::string redirect = out.empty() ? " >>" + log.string() + " 2>&1" : " >" + out.string() + " 2>>" + log.string();
    const int rc = std::system((cmd + redirect).c_str());
    EXPECT_EQ(rc, 0) << cmd << "\n" << std::ifstream(log).rdbuf();
    return rc == 0;
  };
  if (!run(std::string(MD_INDEP_RENDER) + " " + sample + " " + cap.string() + " --size " + std::to_string(size) + " --lights " +
           std::to_string(lights)))
    return r;
  const Json info = md::readJsonFile(cap / "truth" / "render.json");
  const std::string pitch = std::to_string(info["pitch_um"].get<double>());
  if (!run(cli().string() + " import " + cap.string() + " --out " + S.string() + " --pitch-um " + pitch)) return r;
  if (!run(cli().string() + " normals " + S.string() + " --method ps --quiet")) return r;
  if (!run(cli().string() + " fit " + S.string() + " " + fitArgs + " --quiet")) return r;
  if (!run(cli().string() + " evaluate " + S.string() + " --json", r.dir / "evaluate.json")) return r;
  if (!run(std::string(MD_INDEP_SCORE) + " " + S.string() + " " + cap.string() + " --evaluate " + (r.dir / "evaluate.json").string(),
           r.dir / "score.json"))
    return r;
  r.score = md::readJsonFile(r.dir / "score.json");
  std::cerr << sample << ": " << r.score.dump() << "\n";
  return r;
}

void cleanUp(const PipelineRun& r) {
  if (::testing::Test::HasFailure()) std::cerr << "kept " << r.dir << "\n";
  else fs::remove_all(r.dir);
}

double at(const Json& j, const char* map, const char* key) { return j[map][key].get<double>(); }
}  // namespace

TEST(IndepPipeline, SphereWithAnalyticNormals) {
  if (!fs::exists(cli())) GTEST_SKIP() << "the microdome CLI is not built";
  const PipelineRun r = pipeline("sphere", 48, 48, "--k 1 --max-iterations 3");
  ASSERT_TRUE(r.score.is_object());
  // measured: PS 0.415 deg, fit 0.308 deg (slope bias +0.23), held-out 40.1 dB
  EXPECT_LT(at(r.score, "normals_ps", "mean_deg"), 0.6);
  EXPECT_LT(at(r.score, "normals", "mean_deg"), 0.45);
  EXPECT_LT(at(r.score, "normals", "mean_deg"), at(r.score, "normals_ps", "mean_deg"));
  EXPECT_LT(std::abs(at(r.score, "normals", "slope_bias_deg")), 0.4);
  EXPECT_GT(r.score["heldout_psnr"].get<double>(), 37.0);
  cleanUp(r);
}

TEST(IndepPipeline, CoinGlossyMetals) {
  if (!fs::exists(cli())) GTEST_SKIP() << "the microdome CLI is not built";
  const PipelineRun r = pipeline("coin", 64, 64, "--k 3 --max-iterations 3");
  ASSERT_TRUE(r.score.is_object());
  // measured: 0.24 deg overall (PS 0.32: the glossy pixels' lobe centres), glossy metals 0.21 (PS
  // 0.28), the patina 0.78 (PS 1.02), no region above 0.31; held-out 37.2 dB
  EXPECT_LT(at(r.score, "normals", "mean_deg"), 0.6);
  EXPECT_LT(at(r.score, "normals", "mean_deg"), at(r.score, "normals_ps", "mean_deg"));
  EXPECT_LT(r.score["normals"]["glossy"]["mean_deg"].get<double>(), 0.6);
  for (const auto& reg : r.score["normals"]["regions"]) EXPECT_LT(reg["mean_deg"].get<double>(), 1.5) << reg["name"];
  EXPECT_GT(r.score["heldout_psnr"].get<double>(), 34.0);
  cleanUp(r);
}
