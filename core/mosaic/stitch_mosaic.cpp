// `mosaic stitch`: a MOSAIC folder's tiles -> MOSAIC/stitched/ (stitch.hpp, docs/mosaic-stitch.md).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/export/export.hpp"
#include "core/height/height_session.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/mosaic/mosaic.hpp"
#include "core/mosaic/simulate_mosaic.hpp"
#include "core/mosaic/stitch.hpp"
#include "core/session/result_commit.hpp"
#include "core/util/error.hpp"
#include "core/util/json_util.hpp"
#include "core/util/log.hpp"

namespace fs = std::filesystem;

namespace md::mosaic {
namespace {

// The grey all-on image of a tile: its first all-on condition's HDR image (RGB mean); else none.
cv::Mat allOnGrey(const Session& s) {
  for (const LightCondition* c : s.plan().ofKind(ConditionKind::AllOn)) {
    if (!s.hasHdr(c->id)) continue;
    cv::Mat img = s.readHdr(c->id), g;
    if (img.channels() == 3) cv::cvtColor(img, g, cv::COLOR_RGB2GRAY);
    else g = img;
    g.convertTo(g, CV_32F);
    return g;
  }
  return {};
}

cv::Mat toGrey(const cv::Mat& m) {
  cv::Mat g;
  if (m.channels() == 3) cv::cvtColor(m, g, cv::COLOR_RGB2GRAY);
  else m.convertTo(g, CV_32F);
  return g;
}

// Each tile's true canvas offset from ground_truth/tiles.json (simulated mosaics), in `tiles`' order.
std::vector<cv::Point2d> trueOffsets(const fs::path& mosaic, const std::vector<StitchTile>& tiles) {
  std::map<std::string, cv::Point2d> byId;
  for (const auto& t : readTrueOffsets(mosaic)) byId[t.id] = t.true_px;
  std::vector<cv::Point2d> out;
  for (const auto& t : tiles) {
    const auto it = byId.find(t.id);
    if (it == byId.end()) throw InputError((mosaic / "ground_truth" / "tiles.json").string(), "/tiles", "no true offset for tile " + t.id);
    out.push_back(it->second);
  }
  return out;
}

cv::Mat shadedNormals(const cv::Mat& n) {
  cv::Mat g(n.size(), CV_32F);
  const cv::Vec3f l = cv::normalize(cv::Vec3f(0.5f, 0.5f, 0.7071f));
  for (int r = 0; r < n.rows; ++r)
    for (int c = 0; c < n.cols; ++c) g.at<float>(r, c) = n.at<cv::Vec3f>(r, c).dot(l);
  cv::patchNaNs(g, 0.0);
  return g;
}

std::string fileOf(const Session& s, const std::string& result) { return (s.resultsDir() / result).string(); }

}  // namespace

const char* registerOnName(RegisterOn r) { return r == RegisterOn::Albedo ? "albedo" : r == RegisterOn::Normals ? "normals" : "allon"; }
RegisterOn parseRegisterOn(const std::string& s) {
  if (s == "allon") return RegisterOn::AllOn;
  if (s == "albedo") return RegisterOn::Albedo;
  if (s == "normals") return RegisterOn::Normals;
  throw InputError("", "--register-on", "expected allon, albedo or normals, not '" + s + "'");
}

Json StitchReport::toJson() const {
  Json j{{"stitched", stitched.string()},
         {"canvas_px", {canvas.width, canvas.height}},
         {"tiles", tiles},
         {"tiles_present", tiles_present},
         {"missing", missing},
         {"hole_pixels", hole_pixels},
         {"registration",
          {{"accepted_pairs", registration.accepted},
           {"pairs", registration.pairs.size()},
           {"mean_residual_px", registration.mean_residual_px},
           {"max_residual_px", registration.max_residual_px},
           {"seconds", registration.seconds}}},
         {"integration",
          {{"seconds", integration.seconds},
           {"relief_um", integration.relief_um},
           {"bad_normals", integration.bad_normals},
           {"iterations", integration.iterations},
           {"cg_iterations", integration.cg_iterations}}},
         {"warnings", warnings},
         {"seconds", seconds}};
  if (evaluated) j["accuracy"] = accuracy.toJson();
  return j;
}

StitchReport stitchMosaic(const fs::path& dir, const StitchOptions& opt, const ProgressFn& progress, const CancelToken* cancel) {
  opt.registration.validate();
  const auto t0 = std::chrono::steady_clock::now();
  auto report = [&](double f, const std::string& what) {
    if (progress) progress(f, what);
    if (cancel) cancel->check();
  };
  Mosaic m = Mosaic::open(dir);
  const MosaicLock lock = m.lockForWriting("stitch");
  m.validateCalibrations();  // tiles captured with different calibrations are refused, naming both
  const CanvasGeometry geo = m.canvas();
  StitchReport R;
  R.stitched = m.stitchedPath();
  R.canvas = geo.size();
  R.tiles = int(m.tiles().size());

  // ---- read the tiles ----
  std::vector<StitchTile> tiles;
  std::vector<std::string> basesDocs;  // the fit's bases.json per tile (fit source)
  std::optional<Rig> firstRig;
  std::string colourSpace;
  const auto statuses = m.status();
  for (size_t i = 0; i < statuses.size(); ++i) {
    report(0.3 * double(i) / double(statuses.size()), "reading tile " + statuses[i].tile.id);
    const Tile& tl = statuses[i].tile;
    StitchTile t;
    t.id = tl.id;
    t.row = tl.row;
    t.col = tl.col;
    t.nominal_px = geo.nominalOffset(tl);
    t.size = cv::Size(geo.field_w, geo.field_h);
    auto missing = [&](const std::string& why) {
      R.missing.push_back(tl.id + ": " + why);
      tiles.push_back(t);
    };
    const TileState st = statuses[i].state;
    if (st == TileState::Planned || st == TileState::Missing) {
      missing("no session");
      continue;
    }
    if (st == TileState::Invalid) {
      missing("session does not open (" + statuses[i].detail + ")");
      continue;
    }
    if (st == TileState::Partial || st == TileState::Failed) {
      missing("capture incomplete (" + std::to_string(statuses[i].hdr_images) + " of " +
              std::to_string(statuses[i].conditions) + " images)");
      continue;
    }
    const Session s = Session::open(m.tileSessionPath(tl.id), Session::Mode::ReadOnly);
    if (s.rig().camera.width != geo.field_w || s.rig().camera.height != geo.field_h ||
        std::abs(s.rig().camera.pixel_pitch_um - geo.pitch_um) > 1e-9 * geo.pitch_um)
      throw InputError((s.dir() / "session.json").string(), "/rig/camera",
                       "tile " + tl.id + " has a camera of " + std::to_string(s.rig().camera.width) + "x" +
                           std::to_string(s.rig().camera.height) + " px at " + std::to_string(s.rig().camera.pixel_pitch_um) +
                           " um, the mosaic's plan " + std::to_string(geo.field_w) + "x" + std::to_string(geo.field_h) +
                           " px at " + std::to_string(geo.pitch_um) + " um");
    const std::string normalsName = opt.from == StitchSource::Fit ? "svbrdf/normals.exr" : "normals.exr";
    if (!s.hasResult(normalsName)) {
      missing(opt.from == StitchSource::Fit ? "not fitted (no results/svbrdf/normals.exr)"
                                            : "not processed (no results/normals.exr: run `microdome normals`)");
      continue;
    }
    t.normals = s.readResultExr(normalsName.substr(0, normalsName.size() - 4));
    if (t.normals.size() != t.size || t.normals.channels() != 3)
      throw InputError(fileOf(s, normalsName), "", "the normals are not a 3-channel map of the tile's size");
    t.mask = height::readSessionMask(s);
    if (opt.register_on == RegisterOn::AllOn) t.grey = allOnGrey(s);
    if (opt.from == StitchSource::Fit) {
      t.albedo = exporting::loadMap(s, exporting::MapKind::Albedo).image;
      const int K = exporting::basisCount(s);
      for (int k = 0; k < K; ++k) t.extra.push_back(s.readResultExr("svbrdf/weights_" + std::to_string(k)));
      basesDocs.push_back(s.hasResult("svbrdf/bases.json") ? s.readResultJson("svbrdf/bases").dump() : std::string());
    } else if (s.hasResult("albedo_ps.exr")) {
      t.albedo = s.readResultExr("albedo_ps");
    }
    if (opt.register_on == RegisterOn::Albedo && !t.albedo.empty()) t.grey = toGrey(t.albedo);
    if (opt.register_on == RegisterOn::Normals) t.grey = shadedNormals(t.normals);
    if (t.grey.empty()) {
      // No all-on image (an imported tile) or no albedo: register on the shaded normals.
      t.grey = shadedNormals(t.normals);
      R.warnings.push_back("tile " + tl.id + " has no " + (opt.register_on == RegisterOn::AllOn ? "all-on image" : "albedo") +
                           ": registered on its normals");
    }
    if (!firstRig) {
      firstRig = s.rig();
      colourSpace = s.colourSpace();
    }
    ++R.tiles_present;
    tiles.push_back(std::move(t));
  }
  if (R.tiles_present == 0)
    throw InputError(dir.string(), "tiles",
                     "no tile has " + std::string(opt.from == StitchSource::Fit ? "a fit" : "normals") + " to stitch (" +
                         std::to_string(R.tiles) + " planned)");
  for (const auto& msg : R.missing) log::warning("mosaic", "stitch: hole where tile " + msg);

  // One basis for every tile (the mosaic fit) is what makes blended weights meaningful.
  bool sharedBases = opt.from == StitchSource::Fit && !basesDocs.empty() && !basesDocs.front().empty();
  for (const auto& b : basesDocs) sharedBases = sharedBases && b == basesDocs.front();
  if (opt.from == StitchSource::Fit && !sharedBases) {
    for (auto& t : tiles) t.extra.clear();
    R.warnings.push_back("the tiles' fits have different bases: their weights are not stitched (fit them with `mosaic fit`)");
  }

  // ---- register, blend, integrate ----
  report(0.3, "registering " + std::to_string(R.tiles_present) + " tiles");
  R.registration = registerTiles(tiles, opt.registration, cancel);
  for (const auto& w : R.registration.warnings) R.warnings.push_back(w);
  report(0.45, "blending");
  const Blended b = blendTiles(tiles, R.registration.offsets, R.canvas, opt.blend);
  R.hole_pixels = b.hole_pixels;
  report(0.55, "integrating the stitched normals");
  height::IntegrateOptions io;
  io.method = opt.integrator;
  io.pitch_um = geo.pitch_um;
  io.mask = b.mask;
  const cv::Mat heights = height::integrateNormals(b.normals, io, &R.integration, {}, cancel);

  // ---- truth ----
  const fs::path gt = m.groundTruthDir();
  if (opt.evaluate && fs::exists(gt / "tiles.json")) {
    report(0.75, "comparing with the ground truth");
    StitchTruth truth;
    truth.offsets = trueOffsets(dir, tiles);
    if (fs::exists(gt / "height_um.exr")) truth.height_um = readExr(gt / "height_um.exr");
    std::vector<cv::Mat> own(tiles.size());
    truth.tile_height_um.resize(tiles.size());
    for (size_t i = 0; i < tiles.size(); ++i) {
      if (tiles[i].normals.empty()) continue;
      const fs::path th = m.tileSessionPath(tiles[i].id) / "ground_truth" / "height_um.exr";
      if (!fs::exists(th)) continue;
      truth.tile_height_um[i] = readExr(th);
      height::IntegrateOptions to = io;
      to.mask = tiles[i].mask;
      own[i] = height::integrateNormals(tiles[i].normals, to, nullptr, {}, cancel);
    }
    R.accuracy = evaluateStitch(tiles, R.registration, b, heights, truth, own);
    R.evaluated = true;
  }

  // ---- write MOSAIC/stitched/ ----
  report(0.85, "writing " + R.stitched.string());
  Rig rig = *firstRig;
  rig.camera.width = R.canvas.width;
  rig.camera.height = R.canvas.height;
  rig.camera.pixel_pitch_um = geo.pitch_um;
  const Json sample = {{"name", "stitched mosaic"}, {"mosaic", fs::absolute(dir).lexically_normal().string()},
                       {"tiles", R.tiles}, {"tiles_present", R.tiles_present}};
  Session out = fs::exists(R.stitched / "session.json") ? Session::open(R.stitched)
                                                        : Session::create(R.stitched, rig, CapturePlan{}, sample);
  const SessionLock outLock = out.lockForWriting("stitch");
  out.setRig(rig);
  out.setSample(sample);
  {
    ResultCommit c(out, "stitch");
    const std::map<std::string, std::string> src = {{"microdome.source", std::string("mosaic stitch --from ") + sourceName(opt.from)}};
    c.writeExr("normals", b.normals, src);
    c.writeExr("height_um", heights, src);
    if (!b.albedo.empty()) c.writeExr("albedo_ps", b.albedo, src);
    for (size_t k = 0; k < b.extra.size(); ++k) c.writeExr("svbrdf/weights_" + std::to_string(k), b.extra[k], src);
    if (!b.extra.empty()) c.writeJson("svbrdf/bases", Json::parse(basesDocs.front()));
    writePng8(c.path("mask.png"), b.mask);
    {
      double lo = 0, hi = 0;
      cv::minMaxLoc(heights, &lo, &hi, nullptr, nullptr, b.mask);
      writePng16(c.path("height_preview.png"), toPreview16(heights, lo, hi));
    }
    R.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    c.writeJson("stitch", R.toJson());
    c.commit({{"mosaic", fs::absolute(dir).lexically_normal().string()},
              {"from", sourceName(opt.from)},
              {"integrator", height::methodName(opt.integrator)},
              {"register_on", registerOnName(opt.register_on)},
              {"intensity", intensityName(opt.registration.intensity)},
              {"refine", refineName(opt.registration.refine)},
              {"smooth_px", opt.registration.smooth_px},
              {"tiles_present", R.tiles_present},
              {"missing", R.missing}});
  }
  writeJsonFile(R.stitched / "registration.json", R.registration.toJson(tiles));
  if (opt.write_dzi) {
    if (b.albedo.empty()) R.warnings.push_back("no tile has an albedo: no DeepZoom pyramid");
    else {
      report(0.92, "DeepZoom pyramid");
      exporting::ExportOptions eo;
      eo.format = exporting::Format::Dzi;
      eo.image = "albedo";
      fs::create_directories(R.stitched / "dzi");
      exporting::exportSession(out, R.stitched / "dzi" / "albedo.dzi", eo, {}, cancel);
    }
  }
  m.addHistory("stitch", {{"from", sourceName(opt.from)},
                          {"integrator", height::methodName(opt.integrator)},
                          {"tiles_present", R.tiles_present},
                          {"missing", R.missing},
                          {"accepted_pairs", R.registration.accepted},
                          {"hole_pixels", R.hole_pixels}});
  R.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report(1.0, "stitched");
  return R;
}

}  // namespace md::mosaic
