#pragma once
// A mosaic: a folder of tiles, each an ordinary session captured at one stage XY position
// (docs/mosaic.md). This class is the folder's only reader and writer.
//
//   mosaic.json    format, schema, the plan, the tiles (in visiting order), the calibration identity
//                  the tiles share, history
//   journal.jsonl  append-only, fsynced: tile_started / tile_captured / tile_failed / tile_fitted ...
//   .lock          the writers' lock (flock, as a session's)
//   tiles/<id>/    one session per tile
//   stitched/      the stitched session (`mosaic stitch`)
//   ground_truth/  simulated mosaics: the whole object's truth and tiles.json (true canvas offsets)
#include <filesystem>
#include <optional>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "core/mosaic/plan.hpp"
#include "core/session/session.hpp"
#include "core/util/json_util.hpp"

namespace md::mosaic {

inline constexpr int kMosaicSchemaVersion = 1;
inline constexpr const char* kMosaicFormat = "microdome-mosaic";

// A tile's state, derived from its folder (and the journal, for Missing and Failed).
enum class TileState {
  Planned,   // no session yet
  Partial,   // a session whose plan's conditions do not all have an HDR image yet (resumable)
  Failed,    // Partial, and the journal's last event for it is tile_failed
  Captured,  // a complete session: every condition of its plan has an HDR image
  Fitted,    // Captured, with results/svbrdf/fit.json
  Missing,   // the journal says it was captured, but tiles/<id>/session.json is gone
  Invalid,   // tiles/<id>/session.json does not open (reason in TileStatus::detail)
};
std::string tileStateName(TileState s);  // "planned", "partial", "failed", "captured", "fitted", "missing", "invalid"

struct TileStatus {
  Tile tile;
  TileState state = TileState::Planned;
  int hdr_images = 0, conditions = 0;  // of its session (0 without one)
  std::string detail;                  // why Invalid / Failed (the journal's reason), or empty
};

// The canvas of the stitched maps: pixel (0,0) at the top-left of the union of the planned tiles.
// A tile at (x_mm, y_mm) covers sample columns [cx - W/2, cx + W/2), cx = x_mm*1000/p, and rows
// (growing down) around cy = -y_mm*1000/p; its nominal top-left on the canvas is
// (cx - W/2 - min_x_px, cy - H/2 - min_y_px), fractional in general.
struct CanvasGeometry {
  double pitch_um = 0;
  int field_w = 0, field_h = 0;
  double min_x_px = 0, min_y_px = 0;  // top-left of the union, in sample px (x right, rows down)
  int width = 0, height = 0;          // ceil of the union's extent
  cv::Point2d nominalOffset(const Tile& t) const;
  // The inverse: the stage XY (mm) of a tile whose top-left sits at canvas px `offset`.
  cv::Point2d stagePosition_mm(cv::Point2d offset_px) const;
  cv::Size size() const { return {width, height}; }
};
CanvasGeometry canvasGeometry(const std::vector<Tile>& tiles, int field_w, int field_h, double pitch_um);

// The identity of the rig and calibration a tile was captured with: tiles stitched or fitted
// together must share it. {rig name, light model, LED count, camera width/height/pitch,
// calibration file/revision/sections, a digest of the lights' positions and intensities}.
Json calibrationIdentity(const Session& s);
// The first member where two identities differ, "" when they agree ("calibration revision 3 vs 4").
std::string identityDifference(const Json& a, const Json& b);

// The mosaic's writers' lock: flock on MOSAIC/.lock naming its holder (SessionLock's pattern).
using MosaicLock = SessionLock;

class Mosaic {
public:
  enum class Mode { ReadWrite, ReadOnly };

  // Creates the folder with mosaic.json (and tiles/). Refuses a folder that holds a mosaic.json.
  static Mosaic create(const std::filesystem::path& dir, const Plan& plan);
  // Opens and validates mosaic.json (format, schema version, plan, tiles: unique ids and grid
  // cells, finite positions). InputError naming the file, field (JSON pointer) and reason.
  static Mosaic open(const std::filesystem::path& dir, Mode mode = Mode::ReadWrite);
  static bool exists(const std::filesystem::path& dir);  // has a mosaic.json

  const std::filesystem::path& dir() const { return dir_; }
  const PlanOptions& planOptions() const { return plan_.options; }
  const Plan& plan() const { return plan_; }
  const std::vector<Tile>& tiles() const { return plan_.tiles; }
  const Tile* findTile(const std::string& id) const;
  const Tile& tile(const std::string& id) const;  // InputError naming the id when unknown

  // Replaces the plan and its tiles (mosaic plan over an existing mosaic). Refused (InputError) when
  // any tile folder holds a session.
  void replan(const Plan& plan);

  // tiles/<id>: the tile's ordinary session folder.
  std::filesystem::path tileSessionPath(const std::string& id) const;
  std::filesystem::path stitchedPath() const { return dir_ / "stitched"; }
  std::filesystem::path groundTruthDir() const { return dir_ / "ground_truth"; }
  std::filesystem::path journalPath() const { return dir_ / "journal.jsonl"; }

  // State derived from the folder; `deep` also runs Session::check() on complete sessions (every
  // HDR image decoded: slow) and reports a session with problems as Invalid.
  TileStatus tileStatus(const Tile& t, bool deep = false) const;
  TileState tileState(const Tile& t, bool deep = false) const { return tileStatus(t, deep).state; }
  std::vector<TileStatus> status(bool deep = false) const;

  // Canvas geometry of the planned tiles (plan's field size and pitch).
  CanvasGeometry canvas() const;
  cv::Point2d nominalOffset(const Tile& t) const { return canvas().nominalOffset(t); }
  cv::Size canvasSize() const { return canvas().size(); }

  // journal.jsonl: appends {"event", "tile" (omitted when empty), "time_utc", ...fields} and fsyncs.
  void appendJournal(const std::string& event, const std::string& tile_id, Json fields = Json::object());
  // Complete entries; a torn last line is ignored (tornTail set), an earlier bad line is an InputError
  // naming the line.
  std::vector<Json> journal(bool* tornTail = nullptr) const;

  MosaicLock lockForWriting(const std::string& step) const;  // refused on a read-only mosaic

  // The calibration identity the tiles share ({} until the first tile is captured).
  const Json& calibration() const { return doc_["calibration"]; }
  void setCalibration(const Json& identity);
  void addHistory(const std::string& step, const Json& parameters);
  // The whole mosaic.json as last saved; `extra` members (e.g. "simulation") are kept by saves.
  const Json& document() const { return doc_; }
  void setMember(const std::string& key, const Json& value);

  // Checks that every captured (or fitted) tile among `ids` (all tiles when empty) opens and shares
  // one calibration identity with the others and with mosaic.json's; returns that identity.
  // InputError naming both tiles and what differs ("tiles r00c00 and r01c02 were captured with
  // different calibrations: ..."), or naming the tile whose session does not open. Tiles without
  // a complete session are skipped (the caller decides about holes: see status()).
  Json validateCalibrations(const std::vector<std::string>& ids = {}) const;

private:
  Mosaic(std::filesystem::path dir, Mode mode);
  TileStatus tileStatusWith(const Tile& t, const std::vector<Json>& journal, bool deep) const;
  void save();
  void requireWritable(const std::string& what) const;
  std::filesystem::path dir_;
  Mode mode_ = Mode::ReadWrite;
  Json doc_;
  Plan plan_;
};

}  // namespace md::mosaic
