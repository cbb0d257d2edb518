// The distributed fit over Open MPI (app/cli/mpi/): run under `mpirun -n N` (ctest: N = 1 and 2),
// every rank fits its share of the tiles with the MPI reducer and compares with the one-process
// fit it also runs on its own: bases, the iterations' errors and its tiles' weights and normals
// are the same to the bit.
#include <gtest/gtest.h>

#include "mosaic_fit/mosaic_fit_test_util.hpp"
#include "mpi/mpi_reducer.hpp"

using namespace md;
using namespace md::svbrdf;
using namespace md::svbrdf::testing;

namespace {
const md::cli::MpiContext* gMpi = nullptr;
}

TEST(MosaicFitMpi, RanksGiveTheOneProcessResultToTheBit) {
  ASSERT_TRUE(gMpi && gMpi->active()) << "run under mpirun";
  const Reducer& red = gMpi->reducer();
  std::vector<char> owned(kTiles, 0);
  for (int t = 0; t < kTiles; ++t) owned[size_t(t)] = t % red.size() == red.rank();
  const FitResult d = fitJoint(true, &red, owned);
  const FitResult one = fitJoint(true);
  ASSERT_EQ(d.svbrdf.bases.size(), one.svbrdf.bases.size());
  for (size_t k = 0; k < one.svbrdf.bases.size(); ++k) {
    EXPECT_EQ(d.svbrdf.bases[k].diffuse_rgb, one.svbrdf.bases[k].diffuse_rgb) << "rank " << red.rank() << " basis " << k;
    EXPECT_EQ(d.svbrdf.bases[k].fresnel_rgb, one.svbrdf.bases[k].fresnel_rgb);
    EXPECT_EQ(d.svbrdf.bases[k].specular, one.svbrdf.bases[k].specular);
    EXPECT_TRUE(d.svbrdf.bases[k].ndf == one.svbrdf.bases[k].ndf);
  }
  ASSERT_EQ(d.report.iterations.size(), one.report.iterations.size());
  for (size_t i = 0; i < one.report.iterations.size(); ++i) {
    EXPECT_EQ(d.report.iterations[i].cv_rmse, one.report.iterations[i].cv_rmse);
    EXPECT_EQ(d.report.iterations[i].train_rmse, one.report.iterations[i].train_rmse);
  }
  for (int t = 0; t < kTiles; ++t) {
    if (!owned[size_t(t)]) continue;
    const cv::Range rows(t * kSize, (t + 1) * kSize);
    EXPECT_EQ(cv::norm(d.svbrdf.weights.rowRange(rows), one.svbrdf.weights.rowRange(rows), cv::NORM_INF), 0.0) << "tile " << t;
    EXPECT_EQ(cv::norm(d.svbrdf.normals.rowRange(rows), one.svbrdf.normals.rowRange(rows), cv::NORM_INF), 0.0) << "tile " << t;
  }
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const md::cli::MpiContext mpi;
  gMpi = &mpi;
  return RUN_ALL_TESTS();
}
