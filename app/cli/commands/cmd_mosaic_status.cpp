// `microdome mosaic status M`: each tile's state, derived from its folder (docs/mosaic.md).
#include <iomanip>
#include <iostream>
#include <map>

#include "command.hpp"
#include "core/mosaic/mosaic.hpp"
#include "core/util/error.hpp"

namespace md::cli {
namespace {

const char* kUsageText =
    "usage: microdome mosaic status MOSAIC [--json] [--deep]\n"
    "  Each tile's state: planned (no session), partial (a session with conditions left to capture),\n"
    "  failed (partial, the journal's last word on it a failure), captured, fitted (results/svbrdf/\n"
    "  fit.json), missing (the journal records it captured, its session is gone: a hole), invalid\n"
    "  (its session.json does not open). Exit 3 when a tile is missing or invalid, or the captured\n"
    "  tiles do not share one calibration.\n"
    "  --deep   also check every captured tile's files (`session check`: every HDR image decoded)\n"
    "  --json   print it as JSON\n";

int runStatus(const std::vector<std::string>& argv) {
  const Args a(argv, {"json", "deep"});
  a.allowOnly({"json", "deep"});
  if (a.positional().size() != 1) throw UsageError("expected exactly one mosaic folder");
  const mosaic::Mosaic m = mosaic::Mosaic::open(a.positional()[0], mosaic::Mosaic::Mode::ReadOnly);
  const auto st = m.status(a.has("deep"));
  std::map<std::string, int> counts;
  bool bad = false;
  for (const auto& s : st) {
    ++counts[mosaic::tileStateName(s.state)];
    bad = bad || s.state == mosaic::TileState::Missing || s.state == mosaic::TileState::Invalid;
  }
  std::string calibrationProblem;
  try {
    (void)m.validateCalibrations();
  } catch (const InputError& e) {
    calibrationProblem = e.what();
    bad = true;
  }
  const mosaic::CanvasGeometry cg = m.canvas();
  if (a.has("json")) {
    Json tiles = Json::array();
    for (const auto& s : st) {
      const cv::Point2d o = cg.nominalOffset(s.tile);
      Json t = {{"id", s.tile.id},   {"row", s.tile.row},          {"col", s.tile.col},
                {"x_mm", s.tile.x_mm}, {"y_mm", s.tile.y_mm},      {"z_um", s.tile.z_um},
                {"state", mosaic::tileStateName(s.state)}, {"hdr_images", s.hdr_images}, {"conditions", s.conditions},
                {"canvas_offset_px", {o.x, o.y}}, {"session", m.tileSessionPath(s.tile.id).string()}};
      if (!s.detail.empty()) t["detail"] = s.detail;
      tiles.push_back(t);
    }
    Json out = {{"mosaic", m.dir().string()}, {"tiles", tiles}, {"counts", counts}, {"canvas_px", {cg.width, cg.height}},
                {"calibration_consistent", calibrationProblem.empty()}};
    if (!calibrationProblem.empty()) out["calibration_problem"] = calibrationProblem;
    std::cout << out.dump(2) << "\n";
    return bad ? kBadInput : kOk;
  }
  for (const auto& s : st) {
    std::cout << std::left << std::setw(10) << s.tile.id << std::setw(10) << mosaic::tileStateName(s.state);
    if (s.conditions > 0) std::cout << s.hdr_images << "/" << s.conditions << " conditions";
    if (!s.detail.empty() && s.state != mosaic::TileState::Partial) std::cout << "  " << s.detail;
    std::cout << "\n";
  }
  std::cout << st.size() << " tiles:";
  for (const auto& [name, n] : counts) std::cout << " " << n << " " << name;
  std::cout << "; canvas " << cg.width << "x" << cg.height << " px\n";
  if (!calibrationProblem.empty()) std::cout << "calibration: " << calibrationProblem << "\n";
  return bad ? kBadInput : kOk;
}

const Registrar reg({"mosaic status", "each tile's state in a mosaic (planned, captured, fitted, missing...)", kUsageText,
                     runStatus});
}  // namespace
}  // namespace md::cli
