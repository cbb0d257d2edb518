// `microdome calibrate mtf` as a person runs it: the JSON report on a synthetic edge and the exit
// codes of bad input.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "calibration/edge_render.hpp"
#include "core/image/image_io.hpp"

namespace fs = std::filesystem;

namespace {

std::string cli() { return std::string(MICRODOME_BINARY_DIR) + "/app/cli/microdome"; }

int run(const std::string& args, const fs::path& out) {
  const int rc = std::system((cli() + " " + args + " > " + out.string() + " 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(CalibrateMtfCli, JsonReportAndExitCodes) {
  const fs::path d = fs::temp_directory_path() / ("md-calibrate-cli-" + std::to_string(::getpid()));
  fs::create_directories(d);
  md::test::EdgeSpec e;
  e.channels = 3;
  e.sigma_px = {1.4, 1.0, 1.2};
  md::writePng16(d / "edge.png", md::toPreview16(md::test::renderEdge(e), 0.0, 1.0));

  ASSERT_EQ(run("calibrate mtf " + (d / "edge.png").string() + " --pitch-um 2.5 --json", d / "out.json"), 0)
      << slurp(d / "out.json");
  const auto j = nlohmann::json::parse(slurp(d / "out.json"));
  const double g50 = j["mtf50"]["g"].get<double>();
  EXPECT_NEAR(g50, md::test::gaussianMtf50(1.0), 0.02 * md::test::gaussianMtf50(1.0));
  for (const char* k : {"lum", "r", "g", "b"}) {
    EXPECT_TRUE(j["mtf50"][k].is_number()) << k;
    EXPECT_EQ(j["curves"][k].size(), j["curves"]["frequency"].size()) << k;
    EXPECT_GT(j["sparrow_um"][k].get<double>(), 0) << k;
  }
  EXPECT_NEAR(j["psf_sigma_px"]["r"].get<double>(), 1.4, 0.04);
  EXPECT_NEAR(j["edge"]["angle_deg"].get<double>(), 5.0, 0.05);
  EXPECT_EQ(j["image"], (d / "edge.png").string());

  EXPECT_EQ(run("calibrate mtf " + (d / "edge.png").string() + " --roi 0,0,30,40", d / "err.txt"), 3);
  EXPECT_NE(slurp(d / "err.txt").find("no edge"), std::string::npos) << slurp(d / "err.txt");
  EXPECT_EQ(run("calibrate mtf " + (d / "missing.png").string(), d / "err.txt"), 4);
  EXPECT_NE(slurp(d / "err.txt").find("missing.png"), std::string::npos);
  EXPECT_EQ(run("calibrate mtf " + (d / "edge.png").string() + " --roi 1,2,3", d / "err.txt"), 2);
  fs::remove_all(d);
}
