// MosaicCapture on the simulated rig (tiny tiles, time scale 0): every tile captured at the stage's
// true XY with its window's truth, neighbours agreeing at their true offsets; a tile beyond the
// travel and a stage without X and Y refused before the first move; a stage that stops answering
// fails its tile and the mosaic resumes; a cancel mid-tile resumes at the frame where it stopped.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "capture/capture_test_util.hpp"
#include "core/image/exr_io.hpp"
#include "core/mosaic/mosaic.hpp"
#include "devices/mosaic/mosaic_capture.hpp"
#include "devices/sim/physics_scene.hpp"
#include "devices/stage/zaber_emulator.hpp"
#include "devices_api/device_test_util.hpp"

using namespace md;
using namespace md::mosaic;
namespace fs = std::filesystem;

namespace {
constexpr double kPitch = 10.0;  // um/px: a 32 px field is 0.32 mm
constexpr int kField = 32;

fs::path rigFile(const fs::path& dir, const Json& stage = Json::object(), const std::string& name = "rig.json") {
  const fs::path p = md::test::writeRig(dir, kField, Json::object(), Json::object(), stage, 10000, "printout",
                                        {{"pixel_pitch_um", kPitch}, {"drift_max_px", 0}, {"noise", false}});
  if (name == "rig.json") return p;
  fs::rename(p, dir / name);
  return dir / name;
}

// 2 x 2 tiles (rows = 1: 1 x 2) of 32 px with 8 px of overlap around the stage's home.
Mosaic makeMosaic(const fs::path& dir, int rows = 2) {
  PlanOptions po;
  po.region = rows == 2 ? Region::rect(-0.2, -0.2, 0.2, 0.2) : Region::rect(-0.2, -0.05, 0.2, 0.05);
  po.field_w = po.field_h = kField;
  po.pitch_um = kPitch;
  po.overlap = 0.25;
  po.min_overlap_px = 4;
  po.order = VisitOrder::Serpentine;
  return Mosaic::create(dir / "M", makePlan(po));
}

// A short capture plan per tile: the dark frame, all LEDs, two point lights.
fs::path tinyPlan(const fs::path& dir) {
  const fs::path f = md::test::writePlan(dir, 2);
  Json p = readJsonFile(f);
  Json keep = Json::array();
  for (const Json& c : p["conditions"])
    if (c["id"] == "DARK" || c["id"] == "ALLON_000" || c["id"] == "L000" || c["id"] == "L187") keep.push_back(c);
  p["conditions"] = keep;
  writeJsonFile(f, p);
  return f;
}

MosaicCaptureOptions options(const fs::path& rig, const fs::path& plan) {
  MosaicCaptureOptions o;
  o.rig_file = rig;
  o.plan = plan.string();
  o.time_scale = 0.0;
  o.move_timeout_ms = 300;
  return o;
}

std::vector<std::string> events(const Mosaic& m, const std::string& tile) {
  std::vector<std::string> e;
  for (const Json& j : m.journal())
    if (j.value("tile", std::string()) == tile) e.push_back(j["event"]);
  return e;
}

struct Canceller : MosaicObserver {
  std::function<void(const MosaicProgress&)> fn;
  int last_tile = -1;
  void progress(const MosaicProgress& p) override {
    last_tile = p.tile_index;
    if (fn) fn(p);
  }
};
}  // namespace

TEST(MosaicCapture, CapturesEveryTileAtItsTrueWindowWithTheTruth) {
  dev::test::app();
  if (!dev::PhysicsScene::available()) GTEST_SKIP() << "built without core/sim";
  const fs::path d = md::test::freshDir("mosaic-all");
  const fs::path rig = rigFile(d, {{"xy_error_um", 3.0}});
  const fs::path plan = tinyPlan(d);
  makeMosaic(d);
  MosaicCapture mc(d / "M", options(rig, plan));
  const MosaicReport r = mc.run();
  EXPECT_EQ(r.tiles_total, 4);
  EXPECT_EQ(r.tiles_captured, 4);
  EXPECT_TRUE(r.ground_truth);

  const Mosaic m = Mosaic::open(d / "M", Mosaic::Mode::ReadOnly);
  const Json truth = readJsonFile(d / "M/ground_truth/tiles.json");
  ASSERT_EQ(truth["tiles"].size(), 4u);
  double max_err = 0;
  std::map<std::string, cv::Point2d> offset;
  for (size_t k = 0; k < m.tiles().size(); ++k) {
    const Tile& t = m.tiles()[k];
    EXPECT_EQ(m.tileState(t), TileState::Captured) << t.id;
    EXPECT_EQ(events(m, t.id), (std::vector<std::string>{"tile_started", "tile_captured"})) << t.id;
    // The tile's truth: where the stage really was and the window the camera showed there.
    const Json s = readJsonFile(m.tileSessionPath(t.id) / "ground_truth/stage.json");
    const double xt = s["true_mm"][0].get<double>() * 1000, yt = s["true_mm"][1].get<double>() * 1000;
    EXPECT_NEAR(xt - t.x_mm * 1000, s["error_um"][0].get<double>(), 1e-6);
    max_err = std::max({max_err, std::abs(xt - t.x_mm * 1000), std::abs(yt - t.y_mm * 1000)});
    EXPECT_TRUE(fs::exists(m.tileSessionPath(t.id) / "ground_truth/normals.exr")) << t.id;
    // tiles.json: the planned canvas offset plus the stage's error in px (y up = rows down).
    const Json& e = truth["tiles"][k];
    EXPECT_EQ(e["id"], t.id);
    const cv::Point2d nominal = m.nominalOffset(t);
    offset[t.id] = {e["true_offset_px"][0].get<double>(), e["true_offset_px"][1].get<double>()};
    EXPECT_NEAR(offset[t.id].x, nominal.x + (xt - t.x_mm * 1000) / kPitch, 1e-6);
    EXPECT_NEAR(offset[t.id].y, nominal.y - (yt - t.y_mm * 1000) / kPitch, 1e-6);
    // The window the camera showed is the object's at the true canvas offset (the object on the canvas).
    EXPECT_NEAR(s["origin_px"][0].get<double>(), offset[t.id].x, 1e-6);
    EXPECT_NEAR(s["origin_px"][1].get<double>(), offset[t.id].y, 1e-6);
  }
  EXPECT_GT(max_err, 0.3);   // the stage's error is there
  // The whole object's truth on the canvas, as `mosaic simulate` writes it.
  const cv::Mat h = readExr(d / "M/ground_truth/height_um.exr");
  EXPECT_EQ(h.size(), m.canvasSize());
  EXPECT_TRUE(fs::exists(d / "M/ground_truth/normals.exr"));
  EXPECT_TRUE(fs::exists(d / "M/ground_truth/material_ids.png"));
  EXPECT_LT(max_err, 15.0);  // and a few um

  // Each tile's truth is the whole object's at the tile's true offset, not at the planned one (the
  // window the camera showed moved with the stage's error).
  const cv::Mat H = readExr(d / "M/ground_truth/height_um.exr");
  for (const Tile& t : m.tiles()) {
    const cv::Mat h_tile = readExr(m.tileSessionPath(t.id) / "ground_truth/height_um.exr");
    ASSERT_EQ(h_tile.size(), cv::Size(kField, kField));
    auto rmsAt = [&](cv::Point2d o) {
      cv::Mat w;
      cv::warpAffine(H, w, cv::Matx23d(1, 0, o.x, 0, 1, o.y), h_tile.size(), cv::INTER_CUBIC | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
      const cv::Rect inner(3, 3, kField - 6, kField - 6);  // away from the canvas's edge
      return cv::norm(w(inner), h_tile(inner), cv::NORM_L2) / std::sqrt(double(inner.area()));
    };
    const double at_true = rmsAt(offset[t.id]), at_planned = rmsAt(m.nominalOffset(t));
    EXPECT_LT(at_true, 0.5 * at_planned) << t.id << ": " << at_true << " against " << at_planned << " um RMS";
    EXPECT_LT(at_true, 0.1) << t.id;  // um
  }
}

TEST(MosaicCapture, ATileBeyondTheTravelIsRefusedBeforeTheFirstMove) {
  dev::test::app();
  const fs::path d = md::test::freshDir("mosaic-travel");
  const fs::path rig = rigFile(d, {{"x_max_um", 100.0}});
  const fs::path plan = tinyPlan(d);
  makeMosaic(d);
  MosaicCapture mc(d / "M", options(rig, plan));
  try {
    mc.run();
    FAIL() << "a mosaic beyond the travel was captured";
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("tile r00c01 at x = 0.12 mm is beyond the stage's X travel -12.50 .. 0.10 mm"), std::string::npos) << w;
  }
  const Mosaic m = Mosaic::open(d / "M", Mosaic::Mode::ReadOnly);
  for (const Json& e : m.journal()) EXPECT_NE(e["event"], "tile_started");
  for (const Tile& t : m.tiles()) EXPECT_FALSE(fs::exists(m.tileSessionPath(t.id) / "session.json"));
}

TEST(MosaicCapture, AStageWithoutXYIsAClearError) {
  dev::test::app();
  const fs::path d = md::test::freshDir("mosaic-noxy");
  const fs::path rig = rigFile(d, {{"xy", false}});
  const fs::path plan = tinyPlan(d);
  makeMosaic(d);
  MosaicCapture mc(d / "M", options(rig, plan));
  try {
    mc.run();
    FAIL();
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("has no X and Y axes (only z)"), std::string::npos) << w;
  }
}

TEST(MosaicCapture, AStageThatStopsAnsweringFailsItsTileAndTheMosaicResumes) {
  dev::test::app();
  if (!dev::PhysicsScene::available()) GTEST_SKIP() << "built without core/sim";
  const fs::path d = md::test::freshDir("mosaic-silent");
  // Tile 1 takes X, Y and the engine's Z move; tile 2's X is the fourth and its Y gets no answer.
  const fs::path bad = rigFile(d, {{"silent_after_moves", 4}}, "bad.json");
  const fs::path good = rigFile(d);
  const fs::path plan = tinyPlan(d);
  makeMosaic(d, 1);
  {
    MosaicCapture mc(d / "M", options(bad, plan));
    try {
      mc.run();
      FAIL() << "the silent stage was not noticed";
    } catch (const MosaicStopped& e) {
      EXPECT_EQ(e.tile(), "r00c01");
      EXPECT_NE(e.reason().find("did not reach"), std::string::npos) << e.reason();
      EXPECT_FALSE(e.io());
    }
  }
  {
    const Mosaic m = Mosaic::open(d / "M", Mosaic::Mode::ReadOnly);
    EXPECT_EQ(m.tileState(m.tile("r00c00")), TileState::Captured);
    EXPECT_EQ(events(m, "r00c01"), std::vector<std::string>{"tile_failed"});
  }
  MosaicCapture again(d / "M", options(good, plan));
  const MosaicReport r = again.run();
  EXPECT_EQ(r.tiles_skipped, 1);
  EXPECT_EQ(r.tiles_captured, 1);
  const Mosaic m = Mosaic::open(d / "M", Mosaic::Mode::ReadOnly);
  for (const auto& s : m.status()) EXPECT_EQ(s.state, TileState::Captured) << s.tile.id;
  EXPECT_EQ(events(m, "r00c01"), (std::vector<std::string>{"tile_failed", "tile_started", "tile_captured"}));
  EXPECT_EQ(events(m, "r00c00"), (std::vector<std::string>{"tile_started", "tile_captured"}));  // not taken again
}

TEST(MosaicCapture, ACancelMidTileResumesAtTheTileAndFrameWhereItStopped) {
  dev::test::app();
  if (!dev::PhysicsScene::available()) GTEST_SKIP() << "built without core/sim";
  const fs::path d = md::test::freshDir("mosaic-cancel");
  const fs::path rig = rigFile(d);
  const fs::path plan = tinyPlan(d);
  makeMosaic(d, 1);
  Canceller obs;
  MosaicCapture mc(d / "M", options(rig, plan), &obs);
  obs.fn = [&](const MosaicProgress& p) {
    if (p.tile_index == 1 && p.step == "capturing" && p.capture.frames_done >= 4) mc.cancel();  // DARK's 3 frames and more
  };
  EXPECT_THROW(mc.run(), Cancelled);
  {
    const Mosaic m = Mosaic::open(d / "M", Mosaic::Mode::ReadOnly);
    EXPECT_EQ(m.tileState(m.tiles()[0]), TileState::Captured);
    EXPECT_EQ(m.tileState(m.tiles()[1]), TileState::Partial);
  }
  // The resume names no rig: the mosaic recorded the one it was captured with (the default rig's
  // camera is not the plan's 32 px field, so it would be refused).
  EXPECT_EQ(Mosaic::open(d / "M", Mosaic::Mode::ReadOnly).document()["capture_rig"]["path"].get<std::string>(), rig.string());
  MosaicCapture again(d / "M", options(fs::path(), plan));
  const MosaicReport r = again.run();
  EXPECT_EQ(r.tiles_skipped, 1);
  EXPECT_EQ(r.tiles_resumed, 1);
  EXPECT_EQ(r.tiles_captured, 1);
  // The interrupted tile went on where it stopped: what it had taken (conditions merged, or frames
  // not yet merged) was kept, not taken again.
  EXPECT_GT(r.conditions_skipped + r.frames_reused, 0);
  EXPECT_EQ(r.conditions_skipped + r.conditions_captured, 4);
  const Mosaic m = Mosaic::open(d / "M", Mosaic::Mode::ReadOnly);
  for (const auto& s : m.status()) EXPECT_EQ(s.state, TileState::Captured) << s.tile.id;
  EXPECT_EQ(events(m, m.tiles()[1].id), (std::vector<std::string>{"tile_started", "tile_started", "tile_captured"}));
}

TEST(MosaicCapture, PerTileAutofocusFindsTheFocusAndAResumedTileKeepsIt) {
  dev::test::app();
  if (!dev::PhysicsScene::available()) GTEST_SKIP() << "built without core/sim";
  const fs::path d = md::test::freshDir("mosaic-af");
  // In focus at stage Z = 60 um, a 10 um depth of field.
  const fs::path rig = md::test::writeRig(d, kField, Json::object(), Json::object(), Json::object(), 10.0, "coin",
                                          {{"pixel_pitch_um", kPitch}, {"drift_max_px", 0}, {"noise", false},
                                           {"focus_z_um", 60.0}, {"sigma_px_per_um", 0.3}});
  const fs::path plan = tinyPlan(d);
  PlanOptions po;
  po.region = Region::rect(-0.2, -0.05, 0.2, 0.05);
  po.field_w = po.field_h = kField;
  po.pitch_um = kPitch;
  po.overlap = 0.25;
  po.min_overlap_px = 4;
  po.focus.mode = FocusSpec::Mode::Autofocus;
  po.focus.z_um = 0.0;
  Mosaic::create(d / "M", makePlan(po));
  Canceller obs;
  MosaicCaptureOptions o = options(rig, plan);
  o.autofocus.range_um = 150;
  MosaicCapture mc(d / "M", o, &obs);
  obs.fn = [&](const MosaicProgress& p) {
    if (p.tile_index == 1 && p.step == "capturing") mc.cancel();  // the tile's session begun, focused
  };
  EXPECT_THROW(mc.run(), Cancelled);
  auto zOf = [&](const std::string& id) {
    std::vector<double> z;
    for (const Json& e : Mosaic::open(d / "M", Mosaic::Mode::ReadOnly).journal())
      if (e["event"] == "tile_started" && e["tile"] == id) z.push_back(e["z_um"].get<double>());
    return z;
  };
  const Mosaic m = Mosaic::open(d / "M", Mosaic::Mode::ReadOnly);
  const std::vector<double> z1 = zOf(m.tiles()[1].id);
  ASSERT_EQ(z1.size(), 1u);
  EXPECT_NEAR(zOf(m.tiles()[0].id).at(0), 60.0, 5.0);  // within half the depth of field
  EXPECT_NEAR(z1[0], 60.0, 5.0);
  MosaicCapture again(d / "M", options(rig, plan));
  const MosaicReport r = again.run();
  EXPECT_EQ(r.autofocus_frames, 0);  // the resumed tile was not focused again
  const std::vector<double> z1b = zOf(m.tiles()[1].id);
  ASSERT_EQ(z1b.size(), 2u);
  EXPECT_EQ(z1b[1], z1[0]);
}

TEST(MosaicCaptureCli, RefusalsExitWithThreeAndSayWhatAndWhere) {
  const fs::path d = md::test::freshDir("mosaic-cli");
  const fs::path rig = rigFile(d, {{"x_max_um", 100.0}});
  const fs::path plan = tinyPlan(d);
  makeMosaic(d, 1);
  auto run = [&](const std::string& args, std::string* out) {
    const std::string cmd = std::string(MICRODOME_BINARY_DIR) + "/app/cli/microdome mosaic capture " + args + " 2>&1";
    FILE* p = ::popen(cmd.c_str(), "r");
    char buf[512];
    out->clear();
    while (p && std::fgets(buf, sizeof buf, p)) *out += buf;
    const int st = p ? ::pclose(p) : -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  };
  std::string out;
  EXPECT_EQ(run((d / "M").string() + " --rig " + rig.string() + " --plan " + plan.string() + " --time-scale 0", &out), 3) << out;
  EXPECT_NE(out.find("tile r00c01 at x = 0.12 mm is beyond the stage's X travel -12.50 .. 0.10 mm"), std::string::npos) << out;
  EXPECT_EQ(run((d / "nothing").string() + " --rig " + rig.string(), &out), 3) << out;
  EXPECT_NE(out.find("mosaic.json"), std::string::npos) << out;
  EXPECT_EQ(run("", &out), 2) << out;
}

TEST(MosaicCapture, DrivesAZaberDaisyChainsXAndYAxes) {
  dev::test::app();
  if (!dev::PhysicsScene::available()) GTEST_SKIP() << "built without core/sim";
  const fs::path d = md::test::freshDir("mosaic-zaber");
  // Z, X and Y on devices 1, 2 and 3 of one port, homed; the sim camera and dome.
  dev::ZaberEmulatorOptions eo;
  eo.chain = {{1, 0.047625, 25000.0, 10000.0, 2.0, true}, {2, 0.047625, 25000.0, 10000.0, 2.0, true},
              {3, 0.047625, 25000.0, 10000.0, 2.0, true}};
  dev::ZaberEmulator emu(eo);
  Json rig = readJsonFile(rigFile(d));
  for (auto& dv : rig["devices"])
    if (dv["kind"] == "stage")
      dv = {{"name", "stage"}, {"kind", "stage"}, {"driver", "zaber"},
            {"settings", {{"port", emu.portPath()}, {"z", {{"device", 1}}}, {"x", {{"device", 2}}}, {"y", {{"device", 3}}}}}};
  writeJsonFile(d / "zaber.json", rig);
  // The Zaber travel is 0 .. 25 mm: the mosaic lies at (1.2, 2.0) mm.
  PlanOptions po;
  po.region = Region::rect(1.0, 1.95, 1.4, 2.05);
  po.field_w = po.field_h = kField;
  po.pitch_um = kPitch;
  po.overlap = 0.25;
  po.min_overlap_px = 4;
  Mosaic::create(d / "M", makePlan(po));
  MosaicCapture mc(d / "M", options(d / "zaber.json", tinyPlan(d)));
  const MosaicReport r = mc.run();
  EXPECT_EQ(r.tiles_captured, 2);
  EXPECT_FALSE(r.ground_truth);  // the camera's world does not know where a Zaber stage is
  const Mosaic m = Mosaic::open(d / "M", Mosaic::Mode::ReadOnly);
  const Tile& last = m.tiles().back();
  EXPECT_NEAR(emu.position_um(2), last.x_mm * 1000.0, 0.05);  // X on device 2
  EXPECT_NEAR(emu.position_um(3), last.y_mm * 1000.0, 0.05);  // Y on device 3
  EXPECT_NEAR(emu.position_um(1), 0.0, 0.05);                  // Z stayed at the plan's 0
  for (const auto& s : m.status()) EXPECT_EQ(s.state, TileState::Captured) << s.tile.id;
}
