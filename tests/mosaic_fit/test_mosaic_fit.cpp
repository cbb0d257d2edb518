// One set of basis BRDFs over several fields (the tiles of a mosaic, FitInput::part_rows): three
// tiles rendered from one set of three known bases, each tile with two of them (so every material
// is in two tiles), its own weight map and its own normals. The joint fit gives one basis per
// material, close to the truth; fits of the tiles one by one give a material different bases in
// the tiles it is in. The distributed fit (parts spread over processes, here threads with an
// in-process reducer) gives the one-process result to the bit.
#include <gtest/gtest.h>

#include <barrier>
#include <cmath>
#include <cstdio>
#include <thread>

#include "core/svbrdf/fit.hpp"
#include "core/util/error.hpp"
#include "mosaic_fit/mosaic_fit_test_util.hpp"

using namespace md;
using namespace md::svbrdf;
using namespace md::svbrdf::testing;

namespace {

// The fitted basis of a material: the one that dominates the pixels of that material (true weight 1).
int basisOf(const cv::Mat& W, const cv::Mat& wTrue, int material) {
  std::vector<int> votes(size_t(W.channels()), 0);
  for (int r = 0; r < W.rows; ++r)
    for (int c = 0; c < W.cols; ++c)
      if (wTrue.ptr<float>(r, c)[material] > 0.5f) {
        const float* w = W.ptr<float>(r, c);
        votes[size_t(std::max_element(w, w + W.channels()) - w)]++;
      }
  return int(std::max_element(votes.begin(), votes.end()) - votes.begin());
}

// A material's parameters as the report compares them: mean diffuse albedo, specular albedo
// (specular x the largest Fresnel channel: the lobe's scale), and the NDF's half width (degrees,
// the angle where it falls to half its peak).
struct Params {
  double albedo = 0, specular = 0, ndf_half_deg = 0;
};
Params params(const Basis& b) {
  Params p;
  p.albedo = b.diffuse_rgb.mean();
  p.specular = b.specular * b.fresnel_rgb.maxCoeff();
  int j = 0;
  while (j + 1 < kNdfBins && b.ndf[size_t(j)] > 0.5 * b.ndf[0]) ++j;
  p.ndf_half_deg = j;
  return p;
}
double relDiff(double a, double b) { return std::abs(a - b) / std::max(1e-9, std::abs(b)); }

// N "processes" as threads: sum() adds every thread's array in rank order and hands each the total.
class ThreadReducer : public Reducer {
public:
  explicit ThreadReducer(int n) : n_(n), sync_(n), parts_(size_t(n)) {}
  struct Rank : Reducer {
    ThreadReducer* all;
    int r;
    int rank() const override { return r; }
    int size() const override { return all->n_; }
    void sum(double* v, size_t n) const override { all->sum(r, v, n); }
  };
  int rank() const override { return 0; }
  int size() const override { return n_; }
  void sum(double*, size_t) const override { ADD_FAILURE() << "use a Rank"; }
  void sum(int r, double* v, size_t n) {
    parts_[size_t(r)] = v;
    sync_.arrive_and_wait();
    if (r == 0) {
      total_.assign(v, v + n);
      for (int q = 1; q < n_; ++q)
        for (size_t i = 0; i < n; ++i) total_[i] += parts_[size_t(q)][i];
    }
    sync_.arrive_and_wait();
    std::copy(total_.begin(), total_.end(), v);
    sync_.arrive_and_wait();
  }

private:
  int n_;
  std::barrier<> sync_;
  std::vector<double*> parts_;
  std::vector<double> total_;
};

}  // namespace

TEST(MosaicFit, OneBasisPerMaterialCloseToTheTruthWhereTileFitsDiffer) {
  const TileSet& m = tileSet();
  const FitResult joint = fitJoint();
  ASSERT_EQ(joint.report.K, 3);
  ASSERT_EQ(joint.svbrdf.weights.rows, kTiles * kSize);
  // the tiles on their own, two materials each
  std::vector<FitResult> alone;
  for (int t = 0; t < kTiles; ++t) {
    FitInput in;
    in.source = m.tiles[size_t(t)].get();
    in.rig = &m.rig;
    in.initial_normals = m.start[size_t(t)];
    alone.push_back(fitSvbrdf(in, quickOptions(2)));
  }
  std::printf("material  fit       tile  albedo (true)   specular (true)  NDF half width deg (true)\n");
  double spreadSep[3] = {0, 0, 0};
  for (int mat = 0; mat < 3; ++mat) {
    const Params truth = params(m.truth[size_t(mat)]);
    std::vector<Params> sep;
    double worstSep = 0;
    int jointIdx = -1;
    for (int t : {mat, (mat + 2) % 3}) {  // the tiles that hold material mat
      // the joint fit: the material's pixels take the same basis in both tiles
      const int k = basisOf(joint.svbrdf.weights.rowRange(t * kSize, (t + 1) * kSize), m.w[size_t(t)], mat);
      if (jointIdx < 0) jointIdx = k;
      EXPECT_EQ(k, jointIdx) << "material " << mat << " takes another basis in tile " << t;
      const FitResult& one = alone[size_t(t)];
      sep.push_back(params(one.svbrdf.bases[size_t(basisOf(one.svbrdf.weights, m.w[size_t(t)], mat))]));
      worstSep = std::max({worstSep, relDiff(sep.back().albedo, truth.albedo), relDiff(sep.back().specular, truth.specular)});
      std::printf("%-9s separate  %d     %.4f (%.4f)  %.4f (%.4f)   %.0f (%.0f)\n", m.truth[size_t(mat)].name.c_str(), t,
                  sep.back().albedo, truth.albedo, sep.back().specular, truth.specular, sep.back().ndf_half_deg,
                  truth.ndf_half_deg);
    }
    const Params pj = params(joint.svbrdf.bases[size_t(jointIdx)]);
    const double errJoint = std::max(relDiff(pj.albedo, truth.albedo), relDiff(pj.specular, truth.specular));
    std::printf("%-9s joint     both  %.4f (%.4f)  %.4f (%.4f)   %.0f (%.0f)\n", m.truth[size_t(mat)].name.c_str(),
                pj.albedo, truth.albedo, pj.specular, truth.specular, pj.ndf_half_deg, truth.ndf_half_deg);
    // as close to the truth as the tiles' own fits (the diffuse/specular split of a broad lobe, B,
    // is biased alike in every fit), and the NDF's width within one degree
    EXPECT_LE(errJoint, worstSep * 1.1 + 0.01) << m.truth[size_t(mat)].name;
    EXPECT_LE(std::abs(pj.ndf_half_deg - truth.ndf_half_deg), 1.0) << m.truth[size_t(mat)].name;
    spreadSep[0] = std::max(spreadSep[0], relDiff(sep[0].albedo, sep[1].albedo));
    spreadSep[1] = std::max(spreadSep[1], relDiff(sep[0].specular, sep[1].specular));
    spreadSep[2] = std::max(spreadSep[2], std::abs(sep[0].ndf_half_deg - sep[1].ndf_half_deg));
  }
  std::printf("spread of a material's parameters across the tiles it is in (largest over the materials): joint 0 "
              "(one basis);\nseparate: albedo %.4f, specular %.4f (relative), NDF half width %.0f deg\n",
              spreadSep[0], spreadSep[1], spreadSep[2]);
  // the tiles' own fits differ measurably (1 % noise)
  EXPECT_GT(std::max(spreadSep[0], spreadSep[1]), 0.005);
}

TEST(MosaicFit, DistributedOverProcessesGivesTheOneProcessResultToTheBit) {
  const FitResult one = fitJoint(true);
  ThreadReducer all(2);
  std::vector<FitResult> res(2);
  const std::vector<std::vector<char>> owned = {{1, 0, 1}, {0, 1, 0}};
  std::vector<std::thread> ranks;
  std::vector<std::exception_ptr> err(2);
  for (int r = 0; r < 2; ++r)
    ranks.emplace_back([&, r] {
      ThreadReducer::Rank me;
      me.all = &all;
      me.r = r;
      try {
        res[size_t(r)] = fitJoint(true, &me, owned[size_t(r)]);
      } catch (...) {
        err[size_t(r)] = std::current_exception();
      }
    });
  for (auto& t : ranks) t.join();
  for (auto& e : err)
    if (e) std::rethrow_exception(e);
  for (int r = 0; r < 2; ++r) {
    const FitResult& d = res[size_t(r)];
    ASSERT_EQ(d.svbrdf.bases.size(), one.svbrdf.bases.size());
    for (size_t k = 0; k < one.svbrdf.bases.size(); ++k) {
      EXPECT_EQ(d.svbrdf.bases[k].diffuse_rgb, one.svbrdf.bases[k].diffuse_rgb) << "rank " << r << " basis " << k;
      EXPECT_EQ(d.svbrdf.bases[k].fresnel_rgb, one.svbrdf.bases[k].fresnel_rgb);
      EXPECT_EQ(d.svbrdf.bases[k].specular, one.svbrdf.bases[k].specular);
      EXPECT_TRUE(d.svbrdf.bases[k].ndf == one.svbrdf.bases[k].ndf);
    }
    ASSERT_EQ(d.report.iterations.size(), one.report.iterations.size());
    for (size_t i = 0; i < one.report.iterations.size(); ++i) {
      EXPECT_EQ(d.report.iterations[i].cv_rmse, one.report.iterations[i].cv_rmse);
      EXPECT_EQ(d.report.iterations[i].train_rmse, one.report.iterations[i].train_rmse);
      EXPECT_EQ(d.report.iterations[i].heldout_rmse, one.report.iterations[i].heldout_rmse);
    }
    for (int t = 0; t < kTiles; ++t) {
      if (!owned[size_t(r)][size_t(t)]) continue;
      const cv::Range rows(t * kSize, (t + 1) * kSize);
      EXPECT_EQ(cv::norm(d.svbrdf.weights.rowRange(rows), one.svbrdf.weights.rowRange(rows), cv::NORM_INF), 0.0)
          << "rank " << r << " tile " << t;
      EXPECT_EQ(cv::norm(d.svbrdf.normals.rowRange(rows), one.svbrdf.normals.rowRange(rows), cv::NORM_INF), 0.0);
    }
  }
}

TEST(MosaicFit, BadPartsAreRefused) {
  const TileSet& m = tileSet();
  FitInput in;
  in.source = m.stacked.get();
  in.rig = &m.rig;
  in.part_rows = 50;  // 120 rows are not a whole number of parts of 50
  EXPECT_THROW(fitSvbrdf(in, quickOptions(3)), InputError);
  in.part_rows = kSize;
  in.parts_owned = {1, 0};
  EXPECT_THROW(fitSvbrdf(in, quickOptions(3)), InputError);
  in.parts_owned = {1, 0, 1};  // another process's part without a reducer
  EXPECT_THROW(fitSvbrdf(in, quickOptions(3)), InputError);
  // parts of different sizes or lights
  const Rig small = smallRig(20);
  cv::Mat w(20, 20, CV_32FC3, cv::Scalar(1, 0, 0)), n(20, 20, CV_32FC3, cv::Scalar(0, 0, 1));
  auto other = makeSyntheticSource(small, m.truth, w, n);
  EXPECT_THROW(makeStackedSource({m.tiles[0].get(), other.get()}), InputError);
}
