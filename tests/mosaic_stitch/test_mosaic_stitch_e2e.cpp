// `mosaic stitch` end to end on a small simulated 2x2 mosaic (core/mosaic/simulate_mosaic.hpp): each
// tile's photometric-stereo normals, then stitchMosaic against the whole object's truth; a missing
// tile leaves a marked hole.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "core/image/image_io.hpp"
#include "core/mosaic/mosaic.hpp"
#include "core/mosaic/simulate_mosaic.hpp"
#include "core/mosaic/stitch.hpp"
#include "core/normals/normals_session.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

using namespace md;
using namespace md::mosaic;
namespace fs = std::filesystem;

namespace {

class MosaicStitchE2E : public ::testing::Test {
protected:
  static fs::path root() { return fs::temp_directory_path() / ("md_stitch_e2e_" + std::to_string(::getpid())); }
  static fs::path mosaicDir() { return root() / "coin"; }

  static void SetUpTestSuite() {
    fs::remove_all(root());
    fs::create_directories(root());
    MosaicSimOptions o;
    o.preset = "coin";
    o.size = 64;
    o.fields = 2;
    o.overlap = 0.5;
    o.seed = 5;
    o.stage_error_um = 1.0;  // 1.6 px sigma at 0.62 um/px
    o.sim.plan.sh_patterns = false;
    o.sim.point_lights = 24;
    const auto t0 = std::chrono::steady_clock::now();
    simulateMosaic(mosaicDir(), o);
    const auto t1 = std::chrono::steady_clock::now();
    const Mosaic m = Mosaic::open(mosaicDir(), Mosaic::Mode::ReadOnly);
    for (const auto& t : m.tiles()) {
      Session s = Session::open(m.tileSessionPath(t.id));
      normals::SessionNormalsOptions no;
      no.method = normals::Method::Ps;
      normals::computeSessionNormals(s, no);
    }
    std::printf("simulated in %.2f s, normals in %.2f s\n", std::chrono::duration<double>(t1 - t0).count(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
  }
  static void TearDownTestSuite() {
    if (!std::getenv("MD_KEEP_TEST_DATA")) fs::remove_all(root());
  }
};

}  // namespace

// One test (ctest runs every test in its own process, and each would simulate the mosaic again):
// the targets, a missing tile, nothing to stitch.
static void missingTileLeavesAMarkedHole(const fs::path& root) {
  const fs::path dir = root / "holed";
  fs::copy(root / "coin", dir, fs::copy_options::recursive);
  {
    const Mosaic m = Mosaic::open(dir, Mosaic::Mode::ReadOnly);
    fs::remove_all(m.tileSessionPath("r01c01"));
  }
  StitchOptions o;
  o.write_dzi = false;
  const StitchReport r = stitchMosaic(dir, o);
  EXPECT_EQ(r.tiles_present, 3);
  ASSERT_EQ(r.missing.size(), 1u);
  EXPECT_EQ(r.missing[0], "r01c01: no session");
  EXPECT_EQ(r.registration.accepted, 2);
  EXPECT_GT(r.hole_pixels, 30 * 30);
  const cv::Mat mask = readImageAnyDepth(dir / "stitched" / "results" / "mask.png");
  ASSERT_EQ(mask.size(), r.canvas);
  EXPECT_EQ(mask.at<uchar>(r.canvas.height - 10, r.canvas.width - 10), 0) << "the missing tile's corner is a hole";
  EXPECT_NE(mask.at<uchar>(10, 10), 0);
  EXPECT_LE(r.accuracy.registration_max_px, 0.2);
}

static void differentCalibrationsAreRefused(const fs::path& root) {
  const fs::path dir = root / "recalibrated";
  fs::copy(root / "coin", dir, fs::copy_options::recursive);
  {
    const Mosaic m = Mosaic::open(dir, Mosaic::Mode::ReadOnly);
    Session s = Session::open(m.tileSessionPath("r01c00"));
    Rig rig = s.rig();
    rig.lights[7].position_mm.x() += 0.5;  // as if its lights had been calibrated again
    s.setRig(rig);
  }
  try {
    stitchMosaic(dir, StitchOptions{});
    FAIL() << "tiles with different calibrations were stitched";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("r01c00"), std::string::npos) << m;
    EXPECT_NE(m.find("calibration"), std::string::npos) << m;
  }
}

static void nothingToStitchIsAnError(const fs::path& root) {
  const fs::path dir = root / "unfitted";
  fs::copy(root / "coin", dir, fs::copy_options::recursive);
  StitchOptions o;
  o.from = StitchSource::Fit;  // no tile has a fit
  try {
    stitchMosaic(dir, o);
    FAIL() << "a mosaic without any fit was stitched from fits";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no tile has a fit to stitch"), std::string::npos) << e.what();
  }
}

TEST_F(MosaicStitchE2E, SimulatedTwoByTwoMeetsTheTargetsAndMarksHoles) {
  const fs::path dir = root() / "whole";
  fs::copy(mosaicDir(), dir, fs::copy_options::recursive);
  StitchOptions o;
  const StitchReport r = stitchMosaic(dir, o);
  const auto& a = r.accuracy;
  std::printf("2x2 coin of 64 px (50 %% overlap): canvas %dx%d, %d of %zu pairs; registration mean %.3f max %.3f px "
              "(stage shift %.2f, %.2f px); heights rms %.4f um of %.2f um; seam step %.4f um (own tiles %.4f, control %.4f, %lld "
              "samples); seam band %.4f vs off-seam %.4f um; per tile own %.4f um, stitched %.4f um; %.2f s\n",
              r.canvas.width, r.canvas.height, r.registration.accepted, r.registration.pairs.size(),
              a.registration_mean_px, a.registration_max_px, a.mosaic_shift_px.x, a.mosaic_shift_px.y, a.height_rms_um,
              a.relief_um, a.seam_step_rms_um, a.own_seam_step_rms_um, a.control_step_rms_um, a.seam_samples, a.seam_band_rms_um,
              a.off_seam_rms_um, a.tile_own_rms_um, a.stitched_footprint_rms_um, r.seconds);
  for (const auto& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
  EXPECT_EQ(r.tiles_present, 4);
  EXPECT_TRUE(r.missing.empty());
  EXPECT_EQ(r.registration.accepted, 4);
  ASSERT_TRUE(r.evaluated);
  EXPECT_EQ(a.tiles_compared, 4);
  EXPECT_LE(a.registration_max_px, 0.2);
  ASSERT_TRUE(a.has_heights);
  EXPECT_GT(a.seam_samples, 100);
  // The target is 0.1 um; on this mosaic the seams measure about 0.10 um, and each tile's own
  // integration has nearly the same step at the same places (the content there, near the tiles'
  // borders: docs/mosaic-stitch.md, "Measured"). What stitching adds must stay small.
  EXPECT_LE(a.seam_step_rms_um, 0.15);
  EXPECT_GT(a.own_seam_step_rms_um, 0.0);
  EXPECT_LE(a.seam_step_rms_um, 1.25 * a.own_seam_step_rms_um);
  EXPECT_EQ(a.tiles_height_compared, 4);
  EXPECT_LE(a.stitched_footprint_rms_um, a.tile_own_rms_um);

  // The stitched session: an ordinary session of the canvas size with the maps, the mask, the
  // registration and the DeepZoom pyramid.
  const Session s = Session::open(dir / "stitched", Session::Mode::ReadOnly);
  EXPECT_EQ(s.rig().camera.width, r.canvas.width);
  EXPECT_EQ(s.rig().camera.height, r.canvas.height);
  for (const char* f : {"normals.exr", "height_um.exr", "albedo_ps.exr", "mask.png", "stitch.json"}) EXPECT_TRUE(s.hasResult(f)) << f;
  EXPECT_TRUE(fs::exists(dir / "stitched" / "registration.json"));
  EXPECT_TRUE(fs::exists(dir / "stitched" / "dzi" / "albedo.dzi"));
  EXPECT_TRUE(fs::exists(dir / "stitched" / "dzi" / "albedo_files" / "0" / "0_0.png"));
  EXPECT_EQ(s.readResultExr("height_um").size(), r.canvas);
  // Rerunning replaces the results in place.
  const StitchReport again = stitchMosaic(dir, o);
  EXPECT_NEAR(again.accuracy.registration_max_px, a.registration_max_px, 1e-9);

  {
    SCOPED_TRACE("missing tile");
    missingTileLeavesAMarkedHole(root());
  }
  {
    SCOPED_TRACE("different calibrations");
    differentCalibrationsAreRefused(root());
  }
  {
    SCOPED_TRACE("nothing to stitch");
    nothingToStitchIsAnError(root());
  }
}
