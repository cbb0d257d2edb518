// `mosaic fit` end to end on a simulated 2 x 2 mosaic (core/mosaic): every tile fitted with the same
// bases, the mosaic's records written, and a tile whose session is gone refused by name.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "core/mosaic/mosaic_fit.hpp"
#include "core/mosaic/simulate_mosaic.hpp"
#include "core/svbrdf/model.hpp"
#include "core/util/error.hpp"

using namespace md;
namespace fs = std::filesystem;

TEST(MosaicFitE2E, SimulatedMosaicGetsOneBasisSetInEveryTile) {
  const fs::path dir = fs::temp_directory_path() / ("md_mosaic_fit_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  mosaic::MosaicSimOptions so;
  so.fields = 2;
  so.size = 40;
  so.overlap = 0.8;  // the 32 px the registration needs (the fit does not care)
  so.sim.point_lights = 20;
  so.sim.plan.sh_patterns = false;
  so.sim.render.shadows = false;
  mosaic::simulateMosaic(dir, so);
  mosaic::Mosaic m = mosaic::Mosaic::open(dir);
  mosaic::MosaicFitOptions o;
  o.fit.K = 2;
  o.fit.max_iterations = 2;
  o.fit.basis_sample_pixels = 2000;
  o.fit.cv_sample_pixels = 500;
  o.fit.threads = 2;
  const svbrdf::LocalReducer local;
  const mosaic::MosaicFitReport r = mosaic::fitMosaic(m, o, local);
  ASSERT_EQ(r.tiles.size(), 4u);
  EXPECT_TRUE(r.skipped.empty());
  const std::vector<svbrdf::Basis> first = svbrdf::loadSvbrdf(Session::open(m.tileSessionPath(r.tiles[0]), Session::Mode::ReadOnly)).bases;
  ASSERT_EQ(first.size(), 2u);
  for (const std::string& id : r.tiles) {
    EXPECT_EQ(m.tileState(m.tile(id)), mosaic::TileState::Fitted) << id;
    const Session s = Session::open(m.tileSessionPath(id), Session::Mode::ReadOnly);
    const svbrdf::Svbrdf v = svbrdf::loadSvbrdf(s);
    ASSERT_EQ(v.bases.size(), first.size()) << id;
    for (size_t k = 0; k < first.size(); ++k) {
      EXPECT_EQ(v.bases[k].diffuse_rgb, first[k].diffuse_rgb) << id;
      EXPECT_TRUE(v.bases[k].ndf == first[k].ndf) << id;
    }
    EXPECT_EQ(s.readResultJson("svbrdf/fit").at("mosaic").at("tile"), id);
    EXPECT_EQ(v.weights.size(), cv::Size(40, 40));
  }
  int fitted = 0;
  for (const Json& e : m.journal()) fitted += e.value("event", "") == "tile_fitted";
  EXPECT_EQ(fitted, 4);
  const mosaic::Mosaic saved = mosaic::Mosaic::open(dir, mosaic::Mosaic::Mode::ReadOnly);
  const Json& hist = saved.document().at("history");
  ASSERT_FALSE(hist.empty());
  EXPECT_EQ(hist.back().at("step"), "fit");
  // A captured tile whose session is gone is named, not fitted around silently.
  fs::remove_all(m.tileSessionPath(r.tiles[1]));
  try {
    mosaic::fitMosaic(m, o, local);
    ADD_FAILURE() << "a missing tile session was not refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(r.tiles[1]), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
