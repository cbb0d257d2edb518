#include "core/mosaic/simulate_mosaic.hpp"

#include <algorithm>
#include <chrono>
#include <optional>
#include <cmath>
#include <random>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/sim/sample.hpp"
#include "core/sim/sensor.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::mosaic {

namespace fs = std::filesystem;

namespace {

std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// The stage's positioning error of one tile (µm, sample frame): per axis N(0, sigma) clipped at
// 3 sigma, from the mosaic's seed and the tile's id (not its place in the order).
cv::Point2d stageError_um(unsigned long long seed, const std::string& id, double sigma) {
  if (sigma <= 0) return {0, 0};
  std::mt19937_64 rng(sim::mixSeed(sim::mixSeed(seed, 0x57a6e), fnv1a64(id)));
  auto gauss = [&]() {
    const double u = (double(rng() >> 11) + 0.5) / 9007199254740992.0, v = (double(rng() >> 11) + 0.5) / 9007199254740992.0;
    return std::sqrt(-2 * std::log(u)) * std::cos(2 * 3.14159265358979323846 * v);
  };
  const double ex = std::clamp(sigma * gauss(), -3 * sigma, 3 * sigma);
  const double ey = std::clamp(sigma * gauss(), -3 * sigma, 3 * sigma);
  return {ex, ey};
}

Json offsetsToJson(const std::vector<TrueTileOffset>& v) {
  Json a = Json::array();
  for (const auto& t : v)
    a.push_back({{"id", t.id},
                 {"planned_offset_px", {t.planned_px.x, t.planned_px.y}},
                 {"true_offset_px", {t.true_px.x, t.true_px.y}},
                 {"stage_error_um", {t.error_um.x, t.error_um.y}}});
  return a;
}

int autoShadowMargin(const sim::Sample& obj, const Rig& rig, int size, double pitch_um) {
  double lowest = 90;
  for (const auto& l : rig.lights) {
    const Eigen::Vector3d p = l.position_mm;
    lowest = std::min(lowest, std::atan2(p.z(), std::hypot(p.x(), p.y())) * 180.0 / 3.14159265358979323846);
  }
  const sim::Sample::Stats st = obj.stats();
  const double range = st.max_um - st.min_um;
  const double len_px = range / std::tan(std::max(2.0, lowest) * 3.14159265358979323846 / 180.0) / pitch_um;
  return std::clamp(int(std::ceil(len_px)), 0, size / 2);
}

}  // namespace

void writeObjectTruth(const fs::path& gt, const sim::Sample& obj, const cv::Size& canvas, const Json& sampleDoc,
                      const Json& tilesDoc) {
  std::error_code ec;
  fs::create_directories(gt, ec);
  if (ec) throw IoError(gt.string(), {}, "cannot create folder: " + ec.message());
  const int P = obj.spec.margin_px;
  const cv::Rect crop(P, P, canvas.width, canvas.height);
  // Normals from the padded heights: the same central differences a tile's truth uses inside it.
  writeExr(gt / "normals.exr", obj.normals()(crop).clone(), {false, {{"microdome.frame", "stage: x right, y up, z toward the camera"}}, {}});
  writeExr(gt / "height_um.exr", obj.height_um(crop).clone(), {false, {{"microdome.units", "um"}}, {}});
  writePng8(gt / "material_ids.png", obj.material_id(crop).clone());
  cv::Mat alb(canvas, CV_32FC3);
  for (int r = 0; r < canvas.height; ++r)
    for (int c = 0; c < canvas.width; ++c) {
      const sim::Material& m = obj.materials[obj.material_id.at<uint8_t>(r + P, c + P)];
      alb.at<cv::Vec3f>(r, c) = cv::Vec3f(float(m.rgb[0].rhoD), float(m.rgb[1].rhoD), float(m.rgb[2].rhoD));
    }
  writeExr(gt / "albedo.exr", alb, {false, {{"microdome.meaning", "SGD rhoD per pixel (diffuse albedo)"}}, {}});
  Json mats = Json::array();
  for (size_t i = 0; i < obj.materials.size(); ++i) {
    Json m = obj.materials[i].toJson();
    m["id"] = int(i);
    const Eigen::Vector3d a = obj.materials[i].hemisphericalAlbedo();
    m["hemispherical_albedo_rgb"] = {a.x(), a.y(), a.z()};
    mats.push_back(m);
  }
  writeJsonFile(gt / "materials.json", {{"model", "merl-sgd"}, {"materials", mats}});
  writeJsonFile(gt / "sample.json", sampleDoc);
  writeJsonFile(gt / "tiles.json", tilesDoc);
}

void MosaicSimOptions::validate() const {
  sim::SampleSpec s;
  s.preset = preset;
  s.size = size;
  s.seed = seed;
  s.pixel_pitch_um = sim.pixel_pitch_um;
  s.object_px = 64;
  s.validate();  // preset (a sample, not a target), size
  if (fields < 1 || fields > 256) throw InputError("mosaic simulate", "fields", "must be 1 .. 256 tiles across, got " + std::to_string(fields));
  if (!std::isfinite(stage_error_um) || stage_error_um < 0 || stage_error_um > 1000)
    throw InputError("mosaic simulate", "stage_error_um", "must be 0 .. 1000 µm");
  if (shadow_margin_px < -1 || shadow_margin_px > 4096)
    throw InputError("mosaic simulate", "shadow_margin_px", "must be -1 (automatic) or 0 .. 4096 px");
  sim.validate();
}

Json MosaicSimOptions::toJson() const {
  return {{"preset", preset},       {"size", size},   {"seed", seed},
          {"fields", fields},       {"overlap", overlap}, {"order", visitOrderName(order)},
          {"stage_error_um", stage_error_um}, {"shadow_margin_px", shadow_margin_px}, {"sim", sim.toJson()}};
}

std::vector<TrueTileOffset> readTrueOffsets(const fs::path& dir) {
  const fs::path file = dir / "ground_truth" / "tiles.json";
  if (!fs::exists(file)) throw InputError(file.string(), {}, "no ground truth: this is not a simulated mosaic (or it was never simulated)");
  const Json doc = readJsonFile(file);
  const JsonRef tiles = JsonRef(doc, file.string())["tiles"];
  tiles.requireArray();
  std::vector<TrueTileOffset> out;
  for (size_t i = 0; i < tiles.size(); ++i) {
    TrueTileOffset t;
    t.id = tiles[i]["id"].str();
    auto xy = [&](const char* key) {
      const auto v = tiles[i][key].numbers();
      if (v.size() != 2) tiles[i][key].fail("expected [x, y]");
      return cv::Point2d(v[0], v[1]);
    };
    t.planned_px = xy("planned_offset_px");
    t.true_px = xy("true_offset_px");
    t.error_um = xy("stage_error_um");
    out.push_back(t);
  }
  return out;
}

MosaicSimReport simulateMosaic(const fs::path& dir, const MosaicSimOptions& opt, const ProgressFn& progress,
                               const CancelToken* cancel) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  opt.validate();
  MosaicSimReport rep;
  const double pitch = opt.sim.pixel_pitch_um;
  const Json simDoc = {{"preset", opt.preset}, {"seed", opt.seed}, {"size", opt.size}, {"pixel_pitch_um", pitch},
                       {"stage_error_um", opt.stage_error_um}, {"material_override", opt.sim.material_override},
                       {"rig_perturbation_seed", opt.sim.rig_perturbation.seed}};

  // ---- the mosaic: an existing plan, or a fields x fields one over the object ----
  std::optional<Mosaic> mos;
  if (Mosaic::exists(dir)) {
    mos.emplace(Mosaic::open(dir));
    const PlanOptions& po = mos->planOptions();
    const std::string file = (dir / "mosaic.json").string();
    if (po.field_w != opt.size || po.field_h != opt.size)
      throw InputError(file, "/plan/field_px",
                       "the plan's tiles are " + std::to_string(po.field_w) + "x" + std::to_string(po.field_h) +
                           " px; the simulation makes square tiles of --size " + std::to_string(opt.size));
    if (std::abs(po.pitch_um - pitch) > 1e-9)
      throw InputError(file, "/plan/pitch_um", "the plan's pitch is " + std::to_string(po.pitch_um) + " µm, the simulation's " + std::to_string(pitch));
    const Json& prev = mos->document().contains("simulation") ? mos->document()["simulation"] : Json();
    if (prev.is_object() && prev != simDoc)
      throw InputError(file, "/simulation",
                       "this mosaic holds another simulation (" + prev.dump() + "); choose another folder");
  } else {
    PlanOptions po;
    const double ext_px = opt.size + (opt.fields - 1) * opt.size * (1 - opt.overlap);
    const double half_mm = ext_px * pitch / 2000.0;
    po.region = Region::rect(-half_mm, -half_mm, half_mm, half_mm);
    po.overlap = opt.overlap;
    po.field_w = po.field_h = opt.size;
    po.pitch_um = pitch;
    po.order = opt.order;
    po.focus = opt.focus;
    const Plan plan = makePlan(po);
    mos.emplace(Mosaic::create(dir, plan));
  }
  Mosaic& M = *mos;
  const MosaicLock lock = M.lockForWriting("mosaic simulate");
  if (!M.document().contains("simulation")) M.setMember("simulation", simDoc);

  // ---- the object: the canvas, object pixel (0,0) at canvas pixel (0,0) ----
  const CanvasGeometry cg = M.canvas();
  rep.canvas = cg.size();
  const int N = std::max(cg.width, cg.height);
  rep.object_px = N;
  sim::SampleSpec ospec;
  ospec.preset = opt.preset;
  ospec.seed = opt.seed;
  ospec.size = opt.size;
  ospec.pixel_pitch_um = pitch;
  ospec.material_override = opt.sim.material_override;
  ospec.object_px = N;
  if (progress) progress(0.0, "building the object (" + std::to_string(N) + " px)");
  const sim::Sample obj = sim::makeObject(ospec);
  const Rig rig = sim::simulatedRig(opt.size, opt.seed, opt.sim);
  rep.shadow_margin_px = !opt.sim.render.shadows ? 0
                         : opt.shadow_margin_px >= 0 ? opt.shadow_margin_px
                                                     : autoShadowMargin(obj, rig, opt.size, pitch);

  // ---- every tile's true position ----
  for (const auto& t : M.tiles()) {
    TrueTileOffset o;
    o.id = t.id;
    o.planned_px = cg.nominalOffset(t);
    o.error_um = stageError_um(opt.seed, t.id, opt.stage_error_um);
    // x right is +columns, y up is -rows.
    o.true_px = o.planned_px + cv::Point2d(o.error_um.x / pitch, -o.error_um.y / pitch);
    rep.offsets.push_back(o);
  }
  Json sampleDoc = obj.toJson();
  sampleDoc["object_px"] = N;
  sampleDoc["object_pad_px"] = obj.spec.margin_px;
  sampleDoc["canvas_px"] = {cg.width, cg.height};
  sampleDoc["frame"] = "canvas pixel (0,0) is object pixel (0,0); heights in um, normals in the stage frame";
  const Json tilesDoc = {{"convention", "a tile's pixel (c, r) shows canvas pixel true_offset_px + (c, r); planned_offset_px is "
                                        "the plan's nominal offset, stage_error_um the simulated stage's positioning error "
                                        "(x right, y up)"},
                         {"pitch_um", pitch},
                         {"field_px", {opt.size, opt.size}},
                         {"canvas_px", {cg.width, cg.height}},
                         {"object_px", N},
                         {"interpolation", "heights bicubic (Keys, a = -0.5), materials nearest"},
                         {"tiles", offsetsToJson(rep.offsets)}};
  writeObjectTruth(M.groundTruthDir(), obj, cg.size(), sampleDoc, tilesDoc);

  // ---- the tiles, in visiting order ----
  rep.tiles_total = int(M.tiles().size());
  for (size_t i = 0; i < M.tiles().size(); ++i) {
    const Tile& t = M.tiles()[i];
    const TrueTileOffset& o = rep.offsets[i];
    const TileStatus st = M.tileStatus(t);
    if (st.state == TileState::Captured || st.state == TileState::Fitted) {
      ++rep.tiles_skipped;
      continue;
    }
    if (cancel) cancel->check();
    sim::SimOptions so = opt.sim;
    so.object_px = N;
    so.origin_px = o.true_px;
    so.extra_margin_px = rep.shadow_margin_px;
    so.capture_seed = sim::mixSeed(opt.seed, fnv1a64(t.id)) | 1ull;
    M.appendJournal("tile_started", t.id,
                    {{"true_offset_px", {o.true_px.x, o.true_px.y}}, {"resumed", st.state != TileState::Planned}});
    const auto tt = Clock::now();
    const double n = double(M.tiles().size());
    ProgressFn sub;
    if (progress)
      sub = [&, i, n](double f, const std::string& text) { progress((double(i) + f) / n, t.id + ": " + text); };
    sim::SimReport sr;
    try {
      sr = sim::simulateSession(M.tileSessionPath(t.id), opt.preset, opt.size, opt.seed, so, sub, cancel);
    } catch (const Cancelled&) {
      M.appendJournal("tile_failed", t.id, {{"reason", "cancelled"}});
      throw;
    } catch (const std::exception& e) {
      M.appendJournal("tile_failed", t.id, {{"reason", e.what()}});
      throw;
    }
    M.appendJournal("tile_captured", t.id,
                    {{"conditions_written", sr.conditions_written}, {"conditions_skipped", sr.conditions_skipped},
                     {"seconds", std::chrono::duration<double>(Clock::now() - tt).count()}, {"simulated", true}});
    if (M.calibration().empty()) M.setCalibration(calibrationIdentity(Session::open(M.tileSessionPath(t.id), Session::Mode::ReadOnly)));
    ++rep.tiles_simulated;
  }
  M.validateCalibrations();
  rep.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  M.addHistory("mosaic simulate", {{"options", opt.toJson()},
                                   {"object_px", N},
                                   {"shadow_margin_px", rep.shadow_margin_px},
                                   {"tiles_simulated", rep.tiles_simulated},
                                   {"tiles_skipped", rep.tiles_skipped},
                                   {"seconds", rep.seconds}});
  if (progress) progress(1.0, "simulated " + std::to_string(rep.tiles_simulated) + " tiles");
  return rep;
}

}  // namespace md::mosaic
