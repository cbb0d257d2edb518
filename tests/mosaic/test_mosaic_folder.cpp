// The mosaic folder (core/mosaic/mosaic.hpp): round trip, journal, lock, tile states, calibrations.
#include <gtest/gtest.h>

#include <fstream>

#include "core/mosaic/mosaic.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "session/session_fixture.hpp"

using namespace md;
using namespace md::mosaic;
namespace fs = std::filesystem;

namespace {

Plan smallPlan2x2() {
  PlanOptions o;
  o.field_w = 16;
  o.field_h = 12;
  o.pitch_um = 0.62;
  o.overlap = 0.5;
  o.min_overlap_px = 4;  // tiny test tiles
  const double w = (16 + 8) * 0.62 / 1000, h = (12 + 6) * 0.62 / 1000;
  o.region = Region::rect(-w / 2, -h / 2, w / 2, h / 2);
  o.focus.z_um = 15;
  return makePlan(o);
}

// A tile session of the fixture's small rig; `hdr` of its conditions get an HDR image.
void makeTileSession(const Mosaic& m, const std::string& id, size_t hdr, const Rig& rig = mdtest::smallRig()) {
  Session s = Session::create(m.tileSessionPath(id), rig, mdtest::smallPlan(rig));
  for (size_t i = 0; i < hdr && i < s.plan().conditions.size(); ++i) {
    HdrInfo info;
    info.condition = s.plan().conditions[i].id;
    info.exposures_us = {100};
    s.writeHdr(info, cv::Mat(rig.camera.height, rig.camera.width, CV_32FC3, cv::Scalar::all(1)));
  }
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(MosaicFolder, RoundTripOfPlanTilesJournalAndHistory) {
  mdtest::TempDir t;
  const fs::path dir = t.path / "M";
  const Plan plan = smallPlan2x2();
  ASSERT_EQ(plan.tiles.size(), 4u);
  {
    Mosaic m = Mosaic::create(dir, plan);
    m.appendJournal("tile_started", "r00c00", {{"note", "x"}});
    m.addHistory("mosaic plan", {{"tiles", 4}});
    EXPECT_THROW(Mosaic::create(dir, plan), InputError);  // never over an existing mosaic
  }
  const Mosaic m = Mosaic::open(dir, Mosaic::Mode::ReadOnly);
  ASSERT_EQ(m.tiles().size(), plan.tiles.size());
  for (size_t i = 0; i < plan.tiles.size(); ++i) {
    EXPECT_EQ(m.tiles()[i].id, plan.tiles[i].id);
    EXPECT_EQ(m.tiles()[i].row, plan.tiles[i].row);
    EXPECT_DOUBLE_EQ(m.tiles()[i].x_mm, plan.tiles[i].x_mm);
    EXPECT_DOUBLE_EQ(m.tiles()[i].y_mm, plan.tiles[i].y_mm);
    EXPECT_DOUBLE_EQ(m.tiles()[i].z_um, 15.0);
  }
  EXPECT_EQ(m.planOptions().field_w, 16);
  EXPECT_DOUBLE_EQ(m.planOptions().overlap, 0.5);
  EXPECT_EQ(m.plan().rows, 2);
  EXPECT_EQ(m.document()["format"], "microdome-mosaic");
  EXPECT_EQ(m.document()["history"].size(), 1u);
  // Canvas: 2 x 2 tiles of 16 x 12 at half overlap = 24 x 18 px, offsets 0 and 8 / 6.
  EXPECT_EQ(m.canvasSize(), cv::Size(24, 18));
  const cv::Point2d o = m.nominalOffset(m.tile("r01c01"));
  EXPECT_NEAR(o.x, 8, 1e-9);
  EXPECT_NEAR(o.y, 6, 1e-9);
  EXPECT_EQ(m.tileSessionPath("r01c01"), dir / "tiles" / "r01c01");
  const auto j = m.journal();
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["event"], "created");
  EXPECT_EQ(j[1]["event"], "tile_started");
  EXPECT_EQ(j[1]["tile"], "r00c00");
  EXPECT_EQ(j[1]["note"], "x");
  EXPECT_TRUE(j[1].contains("time_utc"));
  EXPECT_NE(errorOf([&] { m.tile("r09c09"); }).find("no tile \"r09c09\""), std::string::npos);
  // Read-only: no writes.
  Mosaic ro = Mosaic::open(dir, Mosaic::Mode::ReadOnly);
  EXPECT_THROW(ro.appendJournal("tile_started", "r00c00"), IoError);
  // A torn last line (killed mid-append) is ignored; an earlier bad line is corruption.
  { std::ofstream(dir / "journal.jsonl", std::ios::app) << "{\"event\":\"tile_cap"; }
  bool torn = false;
  EXPECT_EQ(m.journal(&torn).size(), 2u);
  EXPECT_TRUE(torn);
  { std::ofstream(dir / "journal.jsonl", std::ios::app) << "\n{\"event\":\"created\"}\n"; }
  EXPECT_NE(errorOf([&] { m.journal(); }).find("journal.jsonl:3"), std::string::npos);
}

TEST(MosaicFolder, BadMosaicJsonNamesTheField) {
  mdtest::TempDir t;
  const fs::path dir = t.path / "M";
  Mosaic::create(dir, smallPlan2x2());
  const Json good = readJsonFile(dir / "mosaic.json");
  auto withEdit = [&](const std::function<void(Json&)>& f) {
    Json d = good;
    f(d);
    writeJsonFile(dir / "mosaic.json", d);
    return errorOf([&] { Mosaic::open(dir); });
  };
  EXPECT_NE(withEdit([](Json& d) { d["tiles"][1]["id"] = d["tiles"][0]["id"]; }).find("/tiles/1/id"), std::string::npos);
  EXPECT_NE(withEdit([](Json& d) { d["schema_version"] = 99; }).find("newer MicroDome"), std::string::npos);
  EXPECT_NE(withEdit([](Json& d) { d["format"] = "other"; }).find("/format"), std::string::npos);
  EXPECT_NE(withEdit([](Json& d) { d["tiles"][2]["x_mm"] = "left"; }).find("/tiles/2/x_mm"), std::string::npos);
  EXPECT_NE(withEdit([](Json& d) { d["plan"]["overlap"] = 0.01; }).find("/plan/overlap"), std::string::npos);
  EXPECT_NE(withEdit([](Json& d) { d["tiles"][0]["id"] = "../x"; }).find("/tiles/0/id"), std::string::npos);
  fs::remove(dir / "mosaic.json");
  EXPECT_NE(errorOf([&] { Mosaic::open(dir); }).find("mosaic.json is missing"), std::string::npos);
}

TEST(MosaicFolder, LockIsExclusiveAndNamesTheHolder) {
  mdtest::TempDir t;
  const Mosaic m = Mosaic::create(t.path / "M", smallPlan2x2());
  MosaicLock a = m.lockForWriting("mosaic simulate");
  const std::string e = errorOf([&] { (void)m.lockForWriting("mosaic capture"); });
  EXPECT_NE(e.find("mosaic simulate"), std::string::npos) << e;
  a.release();
  EXPECT_NO_THROW((void)m.lockForWriting("mosaic capture"));
}

TEST(MosaicFolder, TileStateIsDerivedFromItsFolder) {
  mdtest::TempDir t;
  Mosaic m = Mosaic::create(t.path / "M", smallPlan2x2());
  auto state = [&](const char* id) { return m.tileState(m.tile(id)); };
  EXPECT_EQ(state("r00c00"), TileState::Planned);
  makeTileSession(m, "r00c00", 3);  // 3 of 9 conditions
  EXPECT_EQ(state("r00c00"), TileState::Partial);
  EXPECT_EQ(m.tileStatus(m.tile("r00c00")).detail, "3 of 9 conditions");
  m.appendJournal("tile_failed", "r00c00", {{"reason", "camera timed out"}});
  EXPECT_EQ(state("r00c00"), TileState::Failed);
  EXPECT_EQ(m.tileStatus(m.tile("r00c00")).detail, "camera timed out");
  makeTileSession(m, "r00c01", 9);
  EXPECT_EQ(state("r00c01"), TileState::Captured);
  EXPECT_EQ(m.tileStatus(m.tile("r00c01"), true).state, TileState::Captured);  // deep: Session::check
  fs::create_directories(m.tileSessionPath("r00c01") / "results" / "svbrdf");
  writeJsonFile(m.tileSessionPath("r00c01") / "results" / "svbrdf" / "fit.json", {{"k", 2}});
  EXPECT_EQ(state("r00c01"), TileState::Fitted);
  // Recorded as captured, folder gone: missing (a hole, never silently planned).
  makeTileSession(m, "r01c00", 9);
  m.appendJournal("tile_captured", "r01c00");
  fs::remove_all(m.tileSessionPath("r01c00"));
  EXPECT_EQ(state("r01c00"), TileState::Missing);
  EXPECT_NE(m.tileStatus(m.tile("r01c00")).detail.find("session.json is missing"), std::string::npos);
  // A session that does not open.
  fs::create_directories(m.tileSessionPath("r01c01"));
  writeFileAtomic(m.tileSessionPath("r01c01") / "session.json", "{ not json");
  EXPECT_EQ(state("r01c01"), TileState::Invalid);
  const auto all = m.status();
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(tileStateName(all[0].state), "failed");  // visiting order: r00c00 first
  // A deep check sees an HDR image the journal records that no longer decodes.
  writeFileAtomic(m.tileSessionPath("r00c01") / "hdr" / "L000.exr", "broken");
  EXPECT_EQ(m.tileStatus(m.tile("r00c01"), true).state, TileState::Invalid);
  // Replanning is refused once a tile has a session.
  const std::string e = errorOf([&] { m.replan(smallPlan2x2()); });
  EXPECT_NE(e.find("already has a session"), std::string::npos) << e;
}

TEST(MosaicFolder, TilesWithDifferentCalibrationsAreRefusedNamingBoth) {
  mdtest::TempDir t;
  Mosaic m = Mosaic::create(t.path / "M", smallPlan2x2());
  const Rig rig = mdtest::smallRig();
  makeTileSession(m, "r00c00", 9, rig);
  makeTileSession(m, "r00c01", 9, rig);
  makeTileSession(m, "r01c00", 3, rig);  // partial: skipped
  const Json id = m.validateCalibrations();
  EXPECT_EQ(id["led_count"], 8);
  EXPECT_EQ(id, calibrationIdentity(Session::open(m.tileSessionPath("r00c00"), Session::Mode::ReadOnly)));
  // One LED re-measured: another calibration.
  Rig other = rig;
  other.lights[5].position_mm.x() += 0.2;
  makeTileSession(m, "r01c01", 9, other);
  std::string e = errorOf([&] { m.validateCalibrations(); });
  EXPECT_NE(e.find("tiles r00c00 and r01c01 were captured with different calibrations"), std::string::npos) << e;
  EXPECT_NE(e.find("lights"), std::string::npos) << e;
  // Another calibration revision, named as such.
  Session s = Session::open(m.tileSessionPath("r01c01"));
  s.setRig(rig);
  s.setCalibration({{"file", "cal"}, {"revision", 4}, {"sections", {"lights"}}});
  e = errorOf([&] { m.validateCalibrations(); });
  EXPECT_NE(e.find("calibration none vs \"cal\""), std::string::npos) << e;
  // The identity recorded in mosaic.json is the reference once set.
  m.setCalibration(calibrationIdentity(Session::open(m.tileSessionPath("r01c01"), Session::Mode::ReadOnly)));
  e = errorOf([&] { m.validateCalibrations({"r00c00"}); });
  EXPECT_NE(e.find("tile r00c00 and the mosaic's recorded calibration"), std::string::npos) << e;
  EXPECT_NO_THROW(m.validateCalibrations({"r01c01"}));
}
