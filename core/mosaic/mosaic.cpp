#include "core/mosaic/mosaic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>
#include <sstream>

#include "core/session/journal.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "microdome/version.hpp"

namespace md::mosaic {

namespace fs = std::filesystem;

namespace {

bool validId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return id != "." && id != "..";
}

Json tilesToJson(const std::vector<Tile>& tiles) {
  Json a = Json::array();
  for (const auto& t : tiles)
    a.push_back({{"id", t.id}, {"row", t.row}, {"col", t.col}, {"x_mm", t.x_mm}, {"y_mm", t.y_mm}, {"z_um", t.z_um}});
  return a;
}

Json planToJson(const Plan& p) {
  Json j = p.options.toJson();
  j["rows"] = p.rows;
  j["cols"] = p.cols;
  j["step_mm"] = {p.step_x_mm, p.step_y_mm};
  j["travel_mm"] = p.travel_mm;
  j["serpentine_travel_mm"] = p.serpentine_travel_mm;
  return j;
}

// Parses and checks the plan and tiles of mosaic.json.
Plan parsePlan(const Json& doc, const std::string& file) {
  const JsonRef root(doc, file);
  root.requireObject();
  if (root["format"].str() != kMosaicFormat) root["format"].fail(std::string("expected \"") + kMosaicFormat + "\"");
  const long long v = root["schema_version"].integer();
  if (v > kMosaicSchemaVersion)
    root["schema_version"].fail("written by a newer MicroDome (schema " + std::to_string(v) + ", this one reads up to " +
                                std::to_string(kMosaicSchemaVersion) + ")");
  if (v < 1) root["schema_version"].fail("must be >= 1");
  Plan p;
  const JsonRef pj = root["plan"];
  p.options = PlanOptions::fromJson(pj);
  try {
    p.options.validate(file);
  } catch (const InputError& e) {
    throw InputError(file, "/plan/" + e.field(), e.reason());
  }
  p.rows = int(pj["rows"].integer());
  p.cols = int(pj["cols"].integer());
  if (pj.has("step_mm")) {
    const auto s = pj["step_mm"].numbers();
    if (s.size() == 2) {
      p.step_x_mm = s[0];
      p.step_y_mm = s[1];
    }
  }
  p.travel_mm = pj.numOr("travel_mm", 0.0);
  p.serpentine_travel_mm = pj.numOr("serpentine_travel_mm", 0.0);
  const JsonRef tj = root["tiles"];
  tj.requireArray();
  std::set<std::string> ids;
  std::set<std::pair<int, int>> cells;
  for (size_t i = 0; i < tj.size(); ++i) {
    const JsonRef t = tj[i];
    Tile tile;
    tile.id = t["id"].str();
    if (!validId(tile.id)) t["id"].fail("a tile id is 1-64 characters of A-Z a-z 0-9 _ - . (it names its folder)");
    if (!ids.insert(tile.id).second) t["id"].fail("tile id \"" + tile.id + "\" appears twice");
    tile.row = int(t["row"].integer());
    tile.col = int(t["col"].integer());
    if (tile.row < 0 || tile.col < 0 || tile.row >= p.rows || tile.col >= p.cols)
      t["row"].fail("tile " + tile.id + " at row " + std::to_string(tile.row) + ", col " + std::to_string(tile.col) +
                    " lies outside the plan's " + std::to_string(p.rows) + " x " + std::to_string(p.cols) + " grid");
    if (!cells.insert({tile.row, tile.col}).second) t["row"].fail("two tiles share row " + std::to_string(tile.row) + ", col " + std::to_string(tile.col));
    tile.x_mm = t["x_mm"].num();
    tile.y_mm = t["y_mm"].num();
    tile.z_um = t["z_um"].num();
    p.tiles.push_back(tile);
  }
  if (p.tiles.empty()) tj.fail("a mosaic has at least one tile");
  return p;
}

std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace

std::string tileStateName(TileState s) {
  switch (s) {
    case TileState::Planned: return "planned";
    case TileState::Partial: return "partial";
    case TileState::Failed: return "failed";
    case TileState::Captured: return "captured";
    case TileState::Fitted: return "fitted";
    case TileState::Missing: return "missing";
    case TileState::Invalid: return "invalid";
  }
  return "planned";
}

// ------------------------------------------------------------------ canvas

cv::Point2d CanvasGeometry::nominalOffset(const Tile& t) const {
  return {t.x_mm * 1000.0 / pitch_um - field_w / 2.0 - min_x_px, -t.y_mm * 1000.0 / pitch_um - field_h / 2.0 - min_y_px};
}

cv::Point2d CanvasGeometry::stagePosition_mm(cv::Point2d o) const {
  return {(o.x + min_x_px + field_w / 2.0) * pitch_um / 1000.0, -(o.y + min_y_px + field_h / 2.0) * pitch_um / 1000.0};
}

CanvasGeometry canvasGeometry(const std::vector<Tile>& tiles, int field_w, int field_h, double pitch_um) {
  CanvasGeometry g;
  g.pitch_um = pitch_um;
  g.field_w = field_w;
  g.field_h = field_h;
  if (tiles.empty()) return g;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& t : tiles) {
    const double cx = t.x_mm * 1000.0 / pitch_um, cy = -t.y_mm * 1000.0 / pitch_um;
    x0 = std::min(x0, cx - field_w / 2.0);
    x1 = std::max(x1, cx + field_w / 2.0);
    y0 = std::min(y0, cy - field_h / 2.0);
    y1 = std::max(y1, cy + field_h / 2.0);
  }
  g.min_x_px = x0;
  g.min_y_px = y0;
  // A tolerance against rounding: an extent of 435.2000000001 px is 436, 435.0000000001 is 435.
  g.width = int(std::ceil(x1 - x0 - 1e-6));
  g.height = int(std::ceil(y1 - y0 - 1e-6));
  return g;
}

// ------------------------------------------------------------------ calibration identity

Json calibrationIdentity(const Session& s) {
  const Rig& r = s.rig();
  // The lights' positions and intensities at 1e-6 (mm / relative): two sessions with the same
  // calibrated rig agree, a re-calibration or another rig does not.
  std::ostringstream os;
  os.precision(6);
  os << std::fixed;
  // Only what session.json records of a light enters (a point light's position, a directional
  // light's direction): a rig made in memory and the same rig read back give one digest.
  const bool point = r.light_model == LightModel::Point;
  for (const auto& l : r.lights) {
    const Eigen::Vector3d& p = point ? l.position_mm : l.direction;
    os << p.x() << ',' << p.y() << ',' << p.z() << ',' << l.intensity_rgb[0] << ',' << l.intensity_rgb[1] << ','
       << l.intensity_rgb[2] << ';';
  }
  os << r.camera.view.x() << ',' << r.camera.view.y() << ',' << r.camera.view.z();
  char digest[32];
  std::snprintf(digest, sizeof digest, "%016llx", static_cast<unsigned long long>(fnv1a64(os.str())));
  const Json& cal = s.calibration();
  Json c = Json::object();
  if (cal.is_object() && !cal.empty()) {
    c["file"] = cal.value("file", std::string());
    c["revision"] = cal.contains("revision") ? cal["revision"] : Json();
    c["sections"] = cal.contains("sections") ? cal["sections"] : Json::array();
  }
  return {{"rig_name", r.name},
          {"light_model", r.light_model == LightModel::Point ? "point" : "directional"},
          {"led_count", r.lights.size()},
          {"camera", {{"width", r.camera.width}, {"height", r.camera.height}, {"pixel_pitch_um", r.camera.pixel_pitch_um}}},
          {"calibration", c},
          {"lights_digest", digest}};
}

std::string identityDifference(const Json& a, const Json& b) {
  if (a == b) return {};
  auto get = [](const Json& j, const char* k) { return j.is_object() && j.contains(k) ? j[k] : Json(); };
  if (get(a, "rig_name") != get(b, "rig_name")) return "rig " + get(a, "rig_name").dump() + " vs " + get(b, "rig_name").dump();
  if (get(a, "light_model") != get(b, "light_model"))
    return "light model " + get(a, "light_model").dump() + " vs " + get(b, "light_model").dump();
  if (get(a, "led_count") != get(b, "led_count")) return get(a, "led_count").dump() + " vs " + get(b, "led_count").dump() + " LEDs";
  if (get(a, "camera") != get(b, "camera")) return "camera " + get(a, "camera").dump() + " vs " + get(b, "camera").dump();
  const Json ca = get(a, "calibration"), cb = get(b, "calibration");
  if (ca != cb) {
    if (get(ca, "file") != get(cb, "file")) {
      auto f = [](const Json& c) { return c.is_object() && c.contains("file") ? c["file"].dump() : std::string("none"); };
      return "calibration " + f(ca) + " vs " + f(cb);
    }
    if (get(ca, "revision") != get(cb, "revision"))
      return "calibration revision " + get(ca, "revision").dump() + " vs " + get(cb, "revision").dump();
    return "calibration sections " + get(ca, "sections").dump() + " vs " + get(cb, "sections").dump();
  }
  return "lights (positions or intensities: digest " + get(a, "lights_digest").dump() + " vs " + get(b, "lights_digest").dump() + ")";
}

// ------------------------------------------------------------------ Mosaic

Mosaic::Mosaic(fs::path dir, Mode mode) : dir_(std::move(dir)), mode_(mode) {}

bool Mosaic::exists(const fs::path& dir) { return fs::exists(dir / "mosaic.json"); }

Mosaic Mosaic::create(const fs::path& dir, const Plan& plan) {
  if (exists(dir))
    throw InputError((dir / "mosaic.json").string(), {}, "a mosaic already exists here; open it or choose another folder");
  plan.options.validate();
  if (plan.tiles.empty()) throw InputError(dir.string(), "tiles", "a mosaic has at least one tile");
  std::error_code ec;
  fs::create_directories(dir / "tiles", ec);
  if (ec) throw IoError(dir.string(), {}, "cannot create the mosaic folder: " + ec.message());
  Mosaic m(dir, Mode::ReadWrite);
  m.doc_ = {{"format", kMosaicFormat},
            {"schema_version", kMosaicSchemaVersion},
            {"created_utc", utcNowIso()},
            {"program", {{"name", "MicroDome"}, {"version", kVersion}}},
            {"plan", planToJson(plan)},
            {"tiles", tilesToJson(plan.tiles)},
            {"calibration", Json::object()},
            {"history", Json::array()}};
  m.plan_ = parsePlan(m.doc_, (dir / "mosaic.json").string());
  m.save();
  m.appendJournal("created", {}, {{"tiles", plan.tiles.size()}});
  return m;
}

Mosaic Mosaic::open(const fs::path& dir, Mode mode) {
  const fs::path file = dir / "mosaic.json";
  if (!fs::exists(file)) {
    if (fs::exists(dir / "session.json"))
      throw InputError(dir.string(), {}, "this folder is a session, not a mosaic (no mosaic.json)");
    throw InputError(dir.string(), {}, "not a mosaic folder: mosaic.json is missing");
  }
  Mosaic m(dir, mode);
  m.doc_ = readJsonFile(file);
  m.plan_ = parsePlan(m.doc_, file.string());
  if (!m.doc_.contains("calibration") || !m.doc_["calibration"].is_object()) m.doc_["calibration"] = Json::object();
  if (!m.doc_.contains("history") || !m.doc_["history"].is_array()) m.doc_["history"] = Json::array();
  if (mode == Mode::ReadWrite) {
    // A read-write open of a read-only folder is refused now, not at the first write.
    std::error_code ec;
    const auto st = fs::status(dir, ec);
    if (!ec && (st.permissions() & fs::perms::owner_write) == fs::perms::none)
      throw IoError(dir.string(), {}, "the mosaic folder is read-only; open it read-only to inspect it");
  }
  return m;
}

void Mosaic::requireWritable(const std::string& what) const {
  if (mode_ == Mode::ReadOnly) throw IoError(dir_.string(), {}, "mosaic opened read-only: cannot " + what);
}

void Mosaic::save() {
  requireWritable("save mosaic.json");
  writeJsonFile(dir_ / "mosaic.json", doc_);
}

const Tile* Mosaic::findTile(const std::string& id) const {
  for (const auto& t : plan_.tiles)
    if (t.id == id) return &t;
  return nullptr;
}

const Tile& Mosaic::tile(const std::string& id) const {
  if (const Tile* t = findTile(id)) return *t;
  throw InputError((dir_ / "mosaic.json").string(), "tiles", "no tile \"" + id + "\" in this mosaic (" +
                                                                 std::to_string(plan_.tiles.size()) + " tiles, e.g. " +
                                                                 plan_.tiles.front().id + ")");
}

void Mosaic::replan(const Plan& plan) {
  requireWritable("change the plan");
  plan.options.validate();
  for (const auto& t : plan_.tiles)
    if (fs::exists(tileSessionPath(t.id) / "session.json"))
      throw InputError((dir_ / "mosaic.json").string(), "plan",
                       "tile " + t.id + " already has a session (" + tileSessionPath(t.id).string() +
                           "): a mosaic with captured tiles keeps its plan; make a new mosaic folder");
  Json backup = doc_;
  doc_["plan"] = planToJson(plan);
  doc_["tiles"] = tilesToJson(plan.tiles);
  try {
    plan_ = parsePlan(doc_, (dir_ / "mosaic.json").string());
    save();
  } catch (...) {
    doc_ = backup;
    plan_ = parsePlan(doc_, (dir_ / "mosaic.json").string());
    throw;
  }
}

fs::path Mosaic::tileSessionPath(const std::string& id) const { return dir_ / "tiles" / id; }

TileStatus Mosaic::tileStatus(const Tile& t, bool deep) const {
  bool torn = false;
  return tileStatusWith(t, journal(&torn), deep);
}

TileStatus Mosaic::tileStatusWith(const Tile& t, const std::vector<Json>& entries, bool deep) const {
  TileStatus st;
  st.tile = t;
  const fs::path sd = tileSessionPath(t.id);
  // The journal's last word on this tile.
  std::string lastEvent, lastReason;
  bool everCaptured = false;
  for (const auto& e : entries) {
    if (!e.is_object() || e.value("tile", std::string()) != t.id) continue;
    lastEvent = e.value("event", std::string());
    if (lastEvent == "tile_captured") everCaptured = true;
    if (lastEvent == "tile_failed") lastReason = e.value("reason", std::string());
  }
  if (!fs::exists(sd / "session.json")) {
    if (everCaptured) {
      st.state = TileState::Missing;
      st.detail = "the journal records it as captured, but " + (sd / "session.json").string() + " is missing";
    } else if (lastEvent == "tile_failed") {
      st.state = TileState::Failed;
      st.detail = lastReason;
    }
    return st;
  }
  try {
    const Session s = Session::open(sd, Session::Mode::ReadOnly);
    st.conditions = int(s.plan().conditions.size());
    for (const auto& c : s.plan().conditions)
      if (s.hasHdr(c.id)) ++st.hdr_images;
    if (st.hdr_images < st.conditions) {
      st.state = lastEvent == "tile_failed" ? TileState::Failed : TileState::Partial;
      st.detail = lastEvent == "tile_failed" ? lastReason
                                             : std::to_string(st.hdr_images) + " of " + std::to_string(st.conditions) + " conditions";
      return st;
    }
    if (deep) {
      const auto problems = s.check();
      if (!problems.empty()) {
        st.state = TileState::Invalid;
        const auto& p = problems.front();
        st.detail = std::to_string(problems.size()) + " problem(s), first: " + p.file + (p.field.empty() ? "" : ": " + p.field) + ": " + p.reason;
        return st;
      }
    }
    st.state = fs::exists(s.resultsDir() / "svbrdf" / "fit.json") ? TileState::Fitted : TileState::Captured;
  } catch (const Error& e) {
    st.state = TileState::Invalid;
    st.detail = e.what();
  }
  return st;
}

std::vector<TileStatus> Mosaic::status(bool deep) const {
  std::vector<TileStatus> out;
  bool torn = false;
  const std::vector<Json> entries = journal(&torn);  // read once for every tile
  for (const auto& t : plan_.tiles) out.push_back(tileStatusWith(t, entries, deep));
  return out;
}

CanvasGeometry Mosaic::canvas() const {
  return canvasGeometry(plan_.tiles, plan_.options.field_w, plan_.options.field_h, plan_.options.pitch_um);
}

void Mosaic::appendJournal(const std::string& event, const std::string& tile_id, Json fields) {
  requireWritable("append to the journal");
  if (!fields.is_object()) fields = Json::object();
  Json e = Json::object();
  e["event"] = event;
  if (!tile_id.empty()) e["tile"] = tile_id;
  e["time_utc"] = utcNowIso();
  for (auto it = fields.begin(); it != fields.end(); ++it) e[it.key()] = it.value();
  appendLineDurable(journalPath(), e.dump());
}

std::vector<Json> Mosaic::journal(bool* tornTail) const {
  // The session journal's reader: the same line rules (a torn last line is ignored).
  return Journal(journalPath()).entries(tornTail);
}

MosaicLock Mosaic::lockForWriting(const std::string& step) const {
  requireWritable("take the writers' lock for " + step);
  return SessionLock::acquire(dir_, step);
}

void Mosaic::setCalibration(const Json& identity) {
  requireWritable("record the calibration");
  Json backup = doc_["calibration"];
  doc_["calibration"] = identity.is_object() ? identity : Json::object();
  try {
    save();
  } catch (...) {
    doc_["calibration"] = backup;
    throw;
  }
}

void Mosaic::addHistory(const std::string& step, const Json& parameters) {
  requireWritable("record history");
  doc_["history"].push_back({{"step", step},
                             {"time_utc", utcNowIso()},
                             {"program_version", kVersion},
                             {"parameters", parameters.is_object() ? parameters : Json{{"value", parameters}}}});
  try {
    save();
  } catch (...) {
    doc_["history"].erase(doc_["history"].size() - 1);
    throw;
  }
}

void Mosaic::setMember(const std::string& key, const Json& value) {
  static const std::set<std::string> owned = {"format", "schema_version", "plan", "tiles", "calibration", "history"};
  if (owned.count(key)) throw InputError("Mosaic::setMember", key, "is written through its own function");
  requireWritable("change mosaic.json");
  Json backup = doc_;
  doc_[key] = value;
  try {
    save();
  } catch (...) {
    doc_ = backup;
    throw;
  }
}

Json Mosaic::validateCalibrations(const std::vector<std::string>& ids) const {
  std::vector<const Tile*> list;
  if (ids.empty())
    for (const auto& t : plan_.tiles) list.push_back(&t);
  else
    for (const auto& id : ids) list.push_back(&tile(id));
  Json ref = calibration().is_object() && !calibration().empty() ? calibration() : Json();
  std::string refTile = ref.is_null() ? "" : "mosaic.json";
  bool torn = false;
  const std::vector<Json> entries = journal(&torn);
  for (const Tile* t : list) {
    const TileStatus st = tileStatusWith(*t, entries, false);
    if (st.state == TileState::Invalid)
      throw InputError(tileSessionPath(t->id).string(), {}, "tile " + t->id + "'s session does not open: " + st.detail);
    if (st.state != TileState::Captured && st.state != TileState::Fitted) continue;
    const Session s = Session::open(tileSessionPath(t->id), Session::Mode::ReadOnly);
    const Json id = calibrationIdentity(s);
    if (ref.is_null()) {
      ref = id;
      refTile = t->id;
      continue;
    }
    const std::string diff = identityDifference(ref, id);
    if (!diff.empty()) {
      const std::string other = refTile == "mosaic.json" ? "the mosaic's recorded calibration (mosaic.json)" : "tile " + refTile;
      throw InputError(tileSessionPath(t->id).string(), "calibration",
                       (refTile == "mosaic.json" ? "tile " + t->id + " and " + other
                                                 : "tiles " + refTile + " and " + t->id) +
                           " were captured with different calibrations: " + diff +
                           "; recapture the odd tile or re-process it with `microdome calibrate apply`");
    }
  }
  return ref.is_null() ? Json::object() : ref;
}

}  // namespace md::mosaic
