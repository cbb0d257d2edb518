// `mosaic fit`: the tiles of a mosaic as the parts of one SVBRDF fit (docs/mosaic-fit.md).
#include "core/mosaic/mosaic_fit.hpp"

#include <chrono>
#include <memory>
#include <opencv2/core.hpp>

#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::mosaic {
namespace fs = std::filesystem;

namespace {
const char* kLog = "mosaic";

// Stacks per-tile maps (one per part, of the tile's size); a tile without the map gets NaN there
// (the fit starts such pixels from photometric stereo, with no prior).
cv::Mat stackMaps(const std::vector<cv::Mat>& maps, cv::Size field, int type) {
  std::vector<cv::Mat> parts;
  for (const cv::Mat& m : maps)
    parts.push_back(m.empty() ? cv::Mat(field, type, cv::Scalar::all(std::numeric_limits<double>::quiet_NaN())) : m);
  cv::Mat out;
  cv::vconcat(parts, out);
  return out;
}
}  // namespace

std::vector<int> assignTiles(const std::vector<long long>& pixels, int processes) {
  if (processes < 1) throw InputError("mosaic fit", "processes", "must be at least 1");
  long long total = 0;
  for (long long p : pixels) total += p;
  std::vector<int> owner(pixels.size(), 0);
  long long done = 0;
  for (size_t t = 0; t < pixels.size(); ++t) {
    // the process whose share [r total / N, (r + 1) total / N) holds this tile's middle pixel
    const long long mid = done + pixels[t] / 2;
    owner[t] = total > 0 ? int(std::min<long long>(processes - 1, mid * processes / total)) : int(t % size_t(processes));
    done += pixels[t];
  }
  return owner;
}

Json MosaicFitReport::toJson() const {
  Json bj = Json::array();
  for (const auto& b : bases) bj.push_back(b.name);
  return {{"tiles", tiles}, {"owner", owner}, {"skipped", skipped}, {"processes", processes},
          {"K", fit.K}, {"bases", bj}, {"fit", fit.toJson()}, {"seconds", seconds}};
}

MosaicFitReport fitMosaic(Mosaic& m, const MosaicFitOptions& optIn, const svbrdf::Reducer& reducer,
                          const ProgressFn& progress, const CancelToken* cancel) {
  const auto t0 = std::chrono::steady_clock::now();
  MosaicFitReport rep;
  rep.processes = reducer.size();
  const int rank = reducer.rank();
  svbrdf::FitOptions opt = optIn.fit;
  if (opt.resume) throw InputError("mosaic fit", "resume", "a mosaic fit does not resume: run it again");
  opt.validate();
  // The tiles: every captured one (or those named), in the plan's visiting order.
  for (const std::string& id : optIn.tiles) (void)m.tile(id);  // an unknown id is named
  for (const TileStatus& st : m.status()) {
    const std::string& id = st.tile.id;
    const bool wanted = optIn.tiles.empty() || std::find(optIn.tiles.begin(), optIn.tiles.end(), id) != optIn.tiles.end();
    if (!wanted) continue;
    if (st.state == TileState::Captured || st.state == TileState::Fitted) {
      rep.tiles.push_back(id);
    } else if (st.state == TileState::Missing || st.state == TileState::Invalid) {
      throw InputError(m.tileSessionPath(id).string(), {}, "tile " + id + " is " + tileStateName(st.state) +
                                                               (st.detail.empty() ? "" : ": " + st.detail));
    } else if (!optIn.tiles.empty()) {
      throw InputError(m.tileSessionPath(id).string(), {}, "tile " + id + " is " + tileStateName(st.state) + ", not captured");
    } else {
      rep.skipped.push_back(id + " (" + tileStateName(st.state) + ")");
    }
  }
  if (rep.tiles.empty()) throw InputError(m.dir().string(), "tiles", "no captured tile to fit");
  m.validateCalibrations(rep.tiles);  // one rig and calibration for all (else an error naming both tiles)
  const size_t T = rep.tiles.size();
  std::vector<long long> pixels;
  std::vector<std::unique_ptr<Session>> sessions;
  for (const std::string& id : rep.tiles) {
    sessions.push_back(std::make_unique<Session>(Session::open(m.tileSessionPath(id))));
    const Rig& r = sessions.back()->rig();
    if (r.camera.width != sessions[0]->rig().camera.width || r.camera.height != sessions[0]->rig().camera.height)
      throw InputError(m.tileSessionPath(id).string(), "rig.camera", "tile " + id + "'s field differs from tile " + rep.tiles[0] + "'s");
    pixels.push_back((long long)r.camera.width * r.camera.height);
  }
  rep.owner = assignTiles(pixels, rep.processes);
  std::vector<char> owned(T, 0);
  for (size_t t = 0; t < T; ++t) owned[t] = rep.owner[t] == rank;
  // Each process locks the sessions it writes.
  std::vector<SessionLock> locks;
  for (size_t t = 0; t < T; ++t)
    if (owned[t] && opt.write_results) locks.push_back(sessions[t]->lockForWriting("mosaic fit"));
  // The dome's measured stray light (the tiles share the calibration): as fitSession.
  const Json& cal = sessions[0]->calibration();
  if (cal.is_object() && cal.contains("stray") && cal["stray"].is_object()) {
    opt.stray_zenith = cal["stray"].value("zenith", opt.stray_zenith);
    opt.stray_grazing = cal["stray"].value("grazing", opt.stray_grazing);
  }
  // Sources, start normals and saturation levels of every tile (every process needs the start
  // normals and levels at every tile's sample pixels; it reads observations of its own tiles only).
  std::vector<std::unique_ptr<svbrdf::ObservationSource>> sources;
  std::vector<const svbrdf::ObservationSource*> parts;
  std::vector<cv::Mat> n0, n1, res0, res1;
  std::string name0, name1;
  svbrdf::FitInput in;
  for (size_t t = 0; t < T; ++t) {
    sources.push_back(svbrdf::openSessionSource(*sessions[t]));
    parts.push_back(sources.back().get());
    svbrdf::FitInput one;
    svbrdf::loadSessionStartNormals(*sessions[t], opt, one);
    n0.push_back(one.initial_normals);
    n1.push_back(one.alternative_normals);
    res0.push_back(one.initial_residual);
    res1.push_back(one.alternative_residual);
    if (!one.initial_normals.empty()) name0 = name0.empty() || name0 == one.initial_normals_name ? one.initial_normals_name : "the tiles' start normals";
    if (!one.alternative_normals.empty()) name1 = one.alternative_normals_name;
    if (opt.saturation_dn_per_s <= 0) {
      const std::vector<double> lv = svbrdf::sessionSaturationLevels(*sessions[t], *sources.back());
      in.saturation_per_light.insert(in.saturation_per_light.end(), lv.begin(), lv.end());
    }
  }
  const std::unique_ptr<svbrdf::ObservationSource> stacked = svbrdf::makeStackedSource(parts);
  const cv::Size field = sources[0]->size();
  auto all = [](const std::vector<cv::Mat>& v) { return std::all_of(v.begin(), v.end(), [](const cv::Mat& x) { return !x.empty(); }); };
  auto any = [](const std::vector<cv::Mat>& v) { return std::any_of(v.begin(), v.end(), [](const cv::Mat& x) { return !x.empty(); }); };
  if (any(n0)) {
    in.initial_normals = stackMaps(n0, field, CV_32FC3);
    in.initial_normals_name = name0;
    if (any(n1)) {
      in.alternative_normals = stackMaps(n1, field, CV_32FC3);
      in.alternative_normals_name = name1;
      if (all(res1)) in.alternative_residual = stackMaps(res1, field, CV_32F);
    } else if (all(res0)) {
      in.initial_residual = stackMaps(res0, field, CV_32F);
    }
  }
  in.source = stacked.get();
  in.rig = &sessions[0]->rig();
  in.part_rows = field.height;
  in.reducer = &reducer;
  in.parts_owned = owned;
  log::info(kLog, "mosaic fit: " + std::to_string(T) + " tiles over " + std::to_string(rep.processes) + " process(es); this one (" +
                      std::to_string(rank) + ") fits " + std::to_string(std::count(owned.begin(), owned.end(), 1)));
  svbrdf::FitResult r = svbrdf::fitSvbrdf(in, opt, progress, cancel);
  rep.fit = r.report;
  rep.bases = r.svbrdf.bases;
  if (!rep.skipped.empty())
    rep.fit.warnings.push_back(std::to_string(rep.skipped.size()) + " planned tile(s) not captured, left out as holes (first: " +
                               rep.skipped.front() + ")");
  // Each process writes its own tiles' results.
  if (opt.write_results) {
    for (size_t t = 0; t < T; ++t) {
      if (!owned[t]) continue;
      const cv::Range rows(int(t) * field.height, int(t + 1) * field.height);
      const svbrdf::Svbrdf tileState{r.svbrdf.bases, r.svbrdf.weights.rowRange(rows).clone(), r.svbrdf.normals.rowRange(rows).clone()};
      const Json mosaicRecord = {{"mosaic", fs::absolute(m.dir()).lexically_normal().string()}, {"tile", rep.tiles[t]},
                                 {"part", t}, {"tiles", T}, {"processes", rep.processes}, {"rank", rank}};
      svbrdf::writeFitState(*sessions[t], tileState, rep.fit, opt, stacked->lightCount(), "complete",
                            [&](Json& fj) { fj["mosaic"] = mosaicRecord; });
      Json hp = svbrdf::fitOptionsToJson(opt);
      hp["K_chosen"] = r.report.K;
      hp["iterations"] = r.report.iterations.size();
      hp["normals_init"] = r.report.normals_init;
      hp["outputs"] = {"results/svbrdf/", "results/normals.exr"};
      hp["mosaic"] = mosaicRecord;
      sessions[t]->addHistory("fit", hp);
    }
  }
  locks.clear();
  // Every process has written its tiles (the sum is a barrier); process 0 records the mosaic's.
  double done = 1;
  reducer.sum(&done, 1);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rank == 0 && opt.write_results) {
    for (size_t t = 0; t < T; ++t)
      m.appendJournal("tile_fitted", rep.tiles[t], {{"K", r.report.K}, {"rank", rep.owner[t]}});
    Json hp = svbrdf::fitOptionsToJson(opt);
    hp["K_chosen"] = r.report.K;
    hp["iterations"] = r.report.iterations.size();
    hp["tiles"] = rep.tiles;
    hp["skipped"] = rep.skipped;
    hp["processes"] = rep.processes;
    hp["seconds"] = rep.seconds;
    if (!r.report.iterations.empty()) hp["cv_rmse"] = r.report.iterations.back().cv_rmse;
    m.addHistory("fit", hp);
  }
  return rep;
}

}  // namespace md::mosaic
