// `microdome hdr --deconvolve PSF.json` as a person runs it: a simulated session whose all-on HDR image
// is a slanted edge blurred by a known PSF per channel; `calibrate mtf --json` measures the PSF from
// that image; `hdr --deconvolve` sharpens it (MTF50 up, ringing bounded), leaves the dark condition,
// records the step in the image and the history, is not applied twice, and refuses bad input.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "calibration/edge_render.hpp"
#include "core/calibration/hdr_deconvolution.hpp"
#include "core/calibration/slanted_edge.hpp"
#include "core/image/exr_io.hpp"
#include "core/session/session.hpp"

namespace fs = std::filesystem;
using namespace md;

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

TEST(HdrDeconvolveCli, SharpensTheHdrImagesWithTheMeasuredPsf) {
  const fs::path d = fs::temp_directory_path() / ("md-hdr-deconvolve-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  const fs::path S = d / "S";
  ASSERT_EQ(run("simulate --preset coin --size 96 --lights 2 --plan points --out " + S.string(), d / "sim.txt"), 0)
      << slurp(d / "sim.txt");

  // The all-on image becomes a slanted edge in DN/s, blurred by sigma R 1.8, G 1.4, B 1.6 px.
  test::EdgeSpec e;
  e.width = e.height = 96;
  e.channels = 3;
  e.sigma_px = {1.8, 1.4, 1.6};
  e.low = 2e4;
  e.high = 2e5;
  e.noise = 0.0025 * (e.high - e.low);
  std::string allOn, dark;
  cv::Mat darkBefore;
  {
    Session s = Session::open(S);
    ASSERT_FALSE(s.plan().ofKind(ConditionKind::AllOn).empty());
    ASSERT_FALSE(s.plan().ofKind(ConditionKind::Dark).empty());
    allOn = s.plan().ofKind(ConditionKind::AllOn).front()->id;
    dark = s.plan().ofKind(ConditionKind::Dark).front()->id;
    HdrInfo info = s.readHdrInfo(allOn);
    s.writeHdr(info, test::renderEdge(e));
    darkBefore = s.readHdr(dark);
  }
  const fs::path allOnFile = S / "hdr" / (allOn + ".exr");
  const cv::Rect roi(16, 16, 64, 64);
  ASSERT_EQ(run("calibrate mtf " + allOnFile.string() + " --roi 16,16,64,64 --json", d / "psf.json"), 0) << slurp(d / "psf.json");
  calibration::SlantedEdgeOptions so;
  so.roi = roi;
  const cv::Mat blurred = readExr(allOnFile);
  const auto before = calibration::measureSlantedEdge(blurred, so);

  ASSERT_EQ(run("hdr " + S.string() + " --deconvolve " + (d / "psf.json").string() + " --quiet", d / "out.txt"), 0)
      << slurp(d / "out.txt");
  EXPECT_NE(slurp(d / "out.txt").find("deconvolved "), std::string::npos) << slurp(d / "out.txt");
  const cv::Mat sharp = readExr(allOnFile);
  const auto after = calibration::measureSlantedEdge(sharp, so);
  std::vector<cv::Mat> planes;
  cv::split(sharp(roi), planes);
  const char* names[3] = {"r", "g", "b"};
  for (int c = 0; c < 3; ++c) {
    const double m0 = *before.channel(names[c]).mtf50, m1 = *after.channel(names[c]).mtf50;
    double mn = 0, mx = 0;
    cv::minMaxLoc(planes[size_t(c)], &mn, &mx);
    const double over = (mx - e.high) / (e.high - e.low), under = (e.low - mn) / (e.high - e.low);
    std::printf("%s: sigma %.3f px, MTF50 %.4f -> %.4f (x%.2f), overshoot %.1f %%, undershoot %.1f %%\n", names[c],
                before.channel(names[c]).psf.sigma_px, m0, m1, m1 / m0, 100 * over, 100 * under);
    EXPECT_GT(m1, 1.6 * m0) << names[c];
    EXPECT_LT(over, 0.08) << names[c];
    EXPECT_LT(under, 0.08) << names[c];
  }
  // Recorded in the image and the history; the dark condition is as merged.
  const ExrHeaderInfo h = readExrHeader(allOnFile);
  ASSERT_TRUE(h.strings.count(calibration::kExrDeconvolutionAttribute));
  const auto rec = nlohmann::json::parse(h.strings.at(calibration::kExrDeconvolutionAttribute));
  EXPECT_NEAR(rec["sigma_px"]["r"].get<double>(), 1.8, 0.05);
  EXPECT_NEAR(rec["sigma_px"]["g"].get<double>(), 1.4, 0.05);
  EXPECT_EQ(rec["iterations"], 30);
  {
    Session s = Session::open(S, Session::Mode::ReadOnly);
    EXPECT_EQ(cv::norm(s.readHdr(dark), darkBefore, cv::NORM_INF), 0.0);
    const auto hist = s.history();
    ASSERT_FALSE(hist.empty());
    EXPECT_EQ(hist.back().step, "deconvolve");
    EXPECT_EQ(hist.back().parameters["psf_file"], (d / "psf.json").string());
    EXPECT_GE(hist.back().parameters["deconvolved"].get<int>(), 2);  // the all-on and the point lights
    EXPECT_EQ(hist.back().parameters["skipped_dark"], 1);
  }

  // Again with the same settings: nothing to do. With other settings: refused, nothing changed.
  ASSERT_EQ(run("hdr " + S.string() + " --deconvolve " + (d / "psf.json").string() + " --quiet", d / "again.txt"), 0);
  EXPECT_NE(slurp(d / "again.txt").find("deconvolved 0 image(s)"), std::string::npos) << slurp(d / "again.txt");
  EXPECT_EQ(cv::norm(readExr(allOnFile), sharp, cv::NORM_INF), 0.0);
  EXPECT_EQ(run("hdr " + S.string() + " --deconvolve " + (d / "psf.json").string() + " --rl-iterations 5 --quiet", d / "err.txt"), 3);
  EXPECT_NE(slurp(d / "err.txt").find("already deconvolved"), std::string::npos) << slurp(d / "err.txt");
  EXPECT_EQ(cv::norm(readExr(allOnFile), sharp, cv::NORM_INF), 0.0);

  // Bad input: a document without a PSF (exit 3, naming it), a missing file (4), bad options (2).
  std::ofstream(d / "empty.json") << "{}\n";
  EXPECT_EQ(run("hdr " + S.string() + " --deconvolve " + (d / "empty.json").string(), d / "err.txt"), 3);
  EXPECT_NE(slurp(d / "err.txt").find("empty.json"), std::string::npos) << slurp(d / "err.txt");
  EXPECT_EQ(run("hdr " + S.string() + " --deconvolve " + (d / "missing.json").string(), d / "err.txt"), 4) << slurp(d / "err.txt");
  EXPECT_EQ(run("hdr " + S.string() + " --deconvolve " + (d / "psf.json").string() + " --rl-tv 0.3", d / "err.txt"), 2);
  EXPECT_EQ(run("hdr " + S.string() + " --rl-iterations 10", d / "err.txt"), 2);
  fs::remove_all(d);
}
