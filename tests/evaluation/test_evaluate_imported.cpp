// `microdome evaluate` on an imported session a DiLiGenT folder with
// ground-truth normals and no material map is imported, given PS normals and a small fit, and
// evaluated. The normal errors (mean, median, p95, by slope) are reported for every map; no member
// asks for the material map, and nothing is split by material.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <unistd.h>

#include "core/util/json_util.hpp"
#include "diligent_sphere.hpp"

namespace fs = std::filesystem;
using md::Json;

namespace {

fs::path cli() { return fs::path(MICRODOME_BINARY_DIR) / "app" / "cli" / "microdome"; }

using md::test::writeDiligentSphere;

int run(const std::string& cmd) { return std::system(cmd.c_str()); }

}  // namespace

TEST(EvaluationImported, NormalsOnlyTruthIsReportedWithoutMaterials) {
  if (!fs::exists(cli())) GTEST_SKIP() << "the microdome CLI is not built";
  const fs::path t = fs::temp_directory_path() / ("md-test-eval-imported-" + std::to_string(::getpid()));
  fs::remove_all(t);
  writeDiligentSphere(t / "sphere");
  const fs::path s = t / "S", out = t / "evaluate.json", log = t / "log.txt";
  const std::string q = " >>" + log.string() + " 2>&1";
  ASSERT_EQ(run(cli().string() + " import " + (t / "sphere").string() + " --out " + s.string() + q), 0);
  ASSERT_FALSE(fs::exists(s / "ground_truth" / "material_ids.png"));
  ASSERT_EQ(run(cli().string() + " normals " + s.string() + " --method ps --quiet" + q), 0);

  // normals alone: the normals member, no error about the missing material map
  ASSERT_EQ(run(cli().string() + " evaluate " + s.string() + " --json >" + out.string() + " 2>>" + log.string()), 0)
      << std::ifstream(log).rdbuf();
  Json j = md::readJsonFile(out);
  ASSERT_TRUE(j.contains("normals"));
  const Json& n = j["normals"];
  for (const char* k : {"mean_deg", "median_deg", "p95_deg", "pixels", "slopes"}) EXPECT_TRUE(n.contains(k)) << k;
  EXPECT_FALSE(n.contains("materials"));
  EXPECT_EQ(n["pixels"].get<long long>(), 40 * 40);
  // noise-free Lambertian data with 8-bit-free 16-bit values: PS is close (the Normal_gt.png is quantised)
  EXPECT_LT(n["mean_deg"].get<double>(), 0.5);
  EXPECT_LE(n["median_deg"].get<double>(), n["p95_deg"].get<double>());
  long long slopePixels = 0;
  for (const auto& b : n["slopes"]) slopePixels += b["pixels"].get<long long>();
  EXPECT_EQ(slopePixels, 40 * 40);
  EXPECT_GE(n["slopes"].size(), 3u);  // flat floor and a range of sphere slopes
  ASSERT_TRUE(n.contains("ps"));
  EXPECT_FALSE(n["ps"].contains("materials"));

  // with a fit: train and held-out figures, still nothing by material and no brdf member
  ASSERT_EQ(run(cli().string() + " fit " + s.string() + " --k 1 --max-iterations 2 --quiet" + q), 0) << std::ifstream(log).rdbuf();
  // the images were rendered without cast shadows, so the rendering leaves them out too
  ASSERT_EQ(run(cli().string() + " evaluate " + s.string() + " --json --no-cast-shadows >" + out.string() + " 2>>" + log.string()), 0)
      << std::ifstream(log).rdbuf();
  j = md::readJsonFile(out);
  EXPECT_FALSE(j.contains("brdf"));
  EXPECT_FALSE(j.contains("roughness"));
  for (const char* m : {"train", "heldout"}) {
    ASSERT_TRUE(j.contains(m)) << m;
    EXPECT_FALSE(j[m].contains("materials")) << m;
    EXPECT_GT(j[m]["psnr"].get<double>(), 60.0) << m;  // a Lambertian sample, K = 1, no noise
  }
  ASSERT_TRUE(j.contains("normals"));
  EXPECT_EQ(j["normals"]["source"].get<std::string>(), "results/normals.exr");
  EXPECT_LT(j["normals"]["mean_deg"].get<double>(), 1.0);
  if (::testing::Test::HasFailure()) std::cerr << "kept " << t << "\n";
  else fs::remove_all(t);
}
