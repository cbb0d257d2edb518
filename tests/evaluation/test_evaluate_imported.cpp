// `microdome evaluate` on an imported session (issue 24, section 3): a DiLiGenT folder with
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

namespace fs = std::filesystem;
using md::Json;

namespace {

fs::path cli() { return fs::path(MICRODOME_BINARY_DIR) / "app" / "cli" / "microdome"; }

// A Lambertian sphere cap (radius 0.9 of the half-width) on a flat floor, 40 px, 24 lights.
void writeDiligentSphere(const fs::path& d) {
  fs::create_directories(d);
  const int N = 40;
  cv::Mat n(N, N, CV_32FC3);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const double x = (c + 0.5 - N / 2.0) / (0.45 * N), y = -(r + 0.5 - N / 2.0) / (0.45 * N);
      const double q = x * x + y * y;
      n.at<cv::Vec3f>(r, c) = q < 0.8 ? cv::Vec3f(float(x), float(y), float(std::sqrt(1 - q))) : cv::Vec3f(0, 0, 1);
    }
  std::ostringstream names, dirs, ints;
  for (int i = 0; i < 24; ++i) {
    const double th = (15.0 + 40.0 * (i % 3) / 2.0) * M_PI / 180.0, ph = 2 * M_PI * i / 24.0;
    const cv::Vec3d l(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    cv::Mat img(N, N, CV_16UC3);
    for (int r = 0; r < N; ++r)
      for (int c = 0; c < N; ++c) {
        const cv::Vec3f v = n.at<cv::Vec3f>(r, c);
        const double s = std::max(0.0, v[0] * l[0] + v[1] * l[1] + v[2] * l[2]);
        // written in the file's BGR order: R 0.7, G 0.5, B 0.3
        img.at<cv::Vec3w>(r, c) = cv::Vec3w(cv::saturate_cast<ushort>(65535 * 0.3 * s), cv::saturate_cast<ushort>(65535 * 0.5 * s),
                                            cv::saturate_cast<ushort>(65535 * 0.7 * s));
      }
    char f[16];
    std::snprintf(f, sizeof f, "%03d.png", i + 1);
    cv::imwrite((d / f).string(), img);
    names << f << "\n";
    dirs << l[0] << " " << l[1] << " " << l[2] << "\n";
    ints << "1 1 1\n";
  }
  std::ofstream(d / "filenames.txt") << names.str();
  std::ofstream(d / "light_directions.txt") << dirs.str();
  std::ofstream(d / "light_intensities.txt") << ints.str();
  cv::imwrite((d / "mask.png").string(), cv::Mat(N, N, CV_8UC1, cv::Scalar(255)));
  cv::Mat nb(N, N, CV_16UC3);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const cv::Vec3f v = n.at<cv::Vec3f>(r, c);
      nb.at<cv::Vec3w>(r, c) = cv::Vec3w(cv::saturate_cast<ushort>(65535 * (v[2] + 1) / 2), cv::saturate_cast<ushort>(65535 * (v[1] + 1) / 2),
                                         cv::saturate_cast<ushort>(65535 * (v[0] + 1) / 2));
    }
  cv::imwrite((d / "Normal_gt.png").string(), nb);
}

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
