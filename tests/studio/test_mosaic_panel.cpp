// The studio's Mosaic panel and its MosaicView: a rectangle drawn with the mouse plans the tiles
// core/mosaic plans for it; a region beyond the stage's travel and a too small overlap show the
// core's error beside their fields; a mosaic folder made here (core/mosaic, tile sessions from
// core/session) shows each tile state in its colour and follows its journal; a
// double-click opens a tile's session (in the main window too); the stitched result's DeepZoom
// pyramid gives the preview and opens in the Height view.
#include <QDir>
#include <QDockWidget>
#include <QFile>
#include <QFileInfo>
#include <QLabel>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QWheelEvent>
#include <QProgressBar>
#include <QPushButton>
#include <QToolButton>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

#include "app/studio/main_window.hpp"
#include "capture/capture_test_util.hpp"
#include "app/studio/mosaic_panel.hpp"
#include "core/export/export.hpp"
#include "core/mosaic/mosaic.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "widgets/gui_test_util.hpp"
#include "widgets/mosaicview/mosaic_view.hpp"

using md::studio::MosaicPanel;
using md::test::waitUntil;
using md::widgets::MosaicTileState;
using md::widgets::MosaicView;
namespace mm = md::mosaic;
namespace fs = std::filesystem;

namespace {

constexpr int kField = 160;      // px: a 20 % overlap is the 32 px registration needs
constexpr double kPitch = 0.62;  // µm/px

mm::PlanOptions planOptions(const mm::Region& r) {
  mm::PlanOptions o;
  o.region = r;
  o.field_w = o.field_h = kField;
  o.pitch_um = kPitch;
  o.overlap = 0.2;
  o.order = mm::VisitOrder::Serpentine;
  o.focus.mode = mm::FocusSpec::Mode::Fixed;
  o.travel.x_min_mm = o.travel.y_min_mm = -1;
  o.travel.x_max_mm = o.travel.y_max_mm = 1;
  return o;
}

// A tile session of an 8 x 8 px camera and a two-condition plan; `complete`: both conditions have
// their HDR image.
void tileSession(const fs::path& dir, bool complete) {
  md::Rig rig;
  rig.lights = md::defaultDomeLayout();
  rig.camera.width = rig.camera.height = 8;
  md::CapturePlan plan;
  plan.default_exposures_us = {1000};
  for (int led : {0, 7}) {
    md::LightCondition c;
    c.led = led;
    c.id = md::pointConditionId(led);
    c.kind = md::ConditionKind::Point;
    plan.conditions.push_back(c);
  }
  md::Session s = md::Session::create(dir, rig, plan);
  if (!complete) return;
  for (const md::LightCondition& c : plan.conditions) {
    md::HdrInfo h;
    h.condition = c.id;
    h.exposures_us = {1000};
    s.writeHdr(h, cv::Mat(8, 8, CV_32FC3, cv::Scalar(0.2, 0.3, 0.4)));
  }
}
void completeTile(const fs::path& dir) { tileSession(dir, true); }
void startedTile(const fs::path& dir) { tileSession(dir, false); }

// A mosaic of 4 x 2 tiles, the first seven in seven different states, the last planned.
struct StatedMosaic {
  std::vector<mm::Tile> tiles;
  std::vector<MosaicTileState> states;
};

StatedMosaic makeStatedMosaic(const QString& dir) {
  StatedMosaic s;
  mm::Mosaic m = mm::Mosaic::create(dir.toStdString(), mm::makePlan(planOptions(mm::Region::rect(-0.165, -0.085, 0.165, 0.085))));
  s.tiles = m.tiles();
  if (s.tiles.size() != 8) throw md::Error("the test mosaic has " + std::to_string(s.tiles.size()) + " tiles, not 8");
  const auto& t = s.tiles;
  startedTile(m.tileSessionPath(t[1].id));  // partial
  startedTile(m.tileSessionPath(t[2].id));  // failed
  m.appendJournal("tile_started", t[2].id);
  m.appendJournal("tile_failed", t[2].id, {{"reason", "the stage stopped answering"}});
  completeTile(m.tileSessionPath(t[3].id));  // captured
  completeTile(m.tileSessionPath(t[4].id));  // fitted
  md::Session::open(m.tileSessionPath(t[4].id)).writeResultJson("svbrdf/fit", {{"status", "complete"}});
  m.appendJournal("tile_captured", t[5].id);  // missing
  fs::create_directories(m.tileSessionPath(t[6].id));
  std::ofstream(m.tileSessionPath(t[6].id) / "session.json") << "{ not json";  // invalid
  s.states = {MosaicTileState::Planned, MosaicTileState::Partial, MosaicTileState::Failed,  MosaicTileState::Captured,
              MosaicTileState::Fitted,  MosaicTileState::Missing, MosaicTileState::Invalid, MosaicTileState::Planned};
  return s;
}

class MosaicPanelTest : public md::test::GuiTest {
protected:
  void SetUp() override {
    GuiTest::SetUp();
    if (IsSkipped()) return;
    ASSERT_TRUE(tmp.isValid());
  }
  QString path(const char* name) const { return tmp.filePath(QLatin1String(name)); }

  // A panel with a 2 x 2 mm travel and a 160 px field, shown.
  static void setUpPanel(MosaicPanel& p) {
    p.setField(kField, kField, kPitch);
    p.setTravel(planOptions({}).travel);
    p.setOverlap(0.2);
    p.setOrder(mm::VisitOrder::Serpentine);
    mm::FocusSpec f;
    f.mode = mm::FocusSpec::Mode::Fixed;
    p.setFocus(f);
    p.resize(520, 1000);
    p.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&p));
  }
  static QLabel* label(QWidget* w, const char* name) { return w->findChild<QLabel*>(QLatin1String(name)); }
  static QPoint at(const MosaicView* v, double x_mm, double y_mm) { return v->toWidget(QPointF(x_mm, y_mm)).toPoint(); }

  QTemporaryDir tmp;
};

}  // namespace

TEST_F(MosaicPanelTest, DrawnRegionPlansTheCoresTilesAndBadInputShowsItsError) {
  MosaicPanel p;
  setUpPanel(p);
  MosaicView* v = p.view();
  EXPECT_FALSE(p.hasPlan());
  EXPECT_TRUE(v->tiles().isEmpty());
  p.findChild<QToolButton*>(QStringLiteral("rectangleTool"))->click();
  ASSERT_EQ(v->tool(), MosaicView::Tool::Rectangle);
  // drag from (-0.40, 0.25) to (0.35, -0.30) mm
  const QPoint a = at(v, -0.40, 0.25), b = at(v, 0.35, -0.30);
  QTest::mousePress(v, Qt::LeftButton, {}, a);
  QTest::mouseMove(v, (a + b) / 2);
  QTest::mouseMove(v, b);
  QTest::mouseRelease(v, Qt::LeftButton, {}, b);
  ASSERT_TRUE(p.hasRegion());
  ASSERT_TRUE(p.hasPlan()) << p.planError().toStdString();
  // the region is the rectangle drawn, to a pixel
  const double px_mm = 1.0 / v->pixelsPerMm();
  ASSERT_LT(px_mm, 0.01);
  const cv::Rect2d r = p.planOptions().region.bounds();
  EXPECT_EQ(p.planOptions().region.kind, mm::Region::Kind::Rect);
  EXPECT_NEAR(r.x, -0.40, px_mm);
  EXPECT_NEAR(r.y, -0.30, px_mm);
  EXPECT_NEAR(r.x + r.width, 0.35, px_mm);
  EXPECT_NEAR(r.y + r.height, 0.25, px_mm);
  // the tiles are the core's plan of that rectangle, drawn at their positions and size
  const mm::Plan expected = mm::makePlan(planOptions(mm::Region::rect(-0.40, -0.30, 0.35, 0.25)));
  ASSERT_EQ(p.plan()->tiles.size(), expected.tiles.size());
  EXPECT_EQ(p.plan()->rows, expected.rows);
  EXPECT_EQ(p.plan()->cols, expected.cols);
  EXPECT_GE(expected.tiles.size(), 20u);
  ASSERT_EQ(v->tiles().size(), int(expected.tiles.size()));
  for (size_t i = 0; i < expected.tiles.size(); ++i) {
    EXPECT_EQ(v->tiles()[int(i)].id.toStdString(), expected.tiles[i].id);
    EXPECT_NEAR(v->tiles()[int(i)].centre_mm.x(), expected.tiles[i].x_mm, px_mm);
    EXPECT_NEAR(v->tiles()[int(i)].centre_mm.y(), expected.tiles[i].y_mm, px_mm);
    EXPECT_NEAR(v->tiles()[int(i)].size_mm.width(), kField * kPitch * 1e-3, 1e-12);
    EXPECT_EQ(v->tiles()[int(i)].state, MosaicTileState::Planned);
  }
  EXPECT_EQ(v->tileCount(MosaicTileState::Planned), int(expected.tiles.size()));
  const QString summary = label(&p, "planSummary")->text();
  EXPECT_TRUE(summary.startsWith(QString::number(expected.tiles.size()) + QStringLiteral(" tile"))) << summary.toStdString();
  EXPECT_TRUE(summary.contains(QStringLiteral("%1 rows × %2 columns").arg(expected.rows).arg(expected.cols))) << summary.toStdString();
  EXPECT_TRUE(summary.contains(QString::number(expected.travel_mm, 'f', 1))) << summary.toStdString();
  EXPECT_GT(p.estimate_s(), 0);
  for (const char* e : {"regionError", "overlapError", "travelError", "focusError"}) EXPECT_FALSE(label(&p, e)->isVisible()) << e;

  // a polygon by clicks (the last one a double-click) replaces it
  p.findChild<QToolButton*>(QStringLiteral("polygonTool"))->click();
  QTest::mouseClick(v, Qt::LeftButton, {}, at(v, -0.5, -0.4));
  QTest::mouseClick(v, Qt::LeftButton, {}, at(v, 0.5, -0.4));
  QTest::mouseClick(v, Qt::LeftButton, {}, at(v, 0.0, 0.45));
  QTest::mouseDClick(v, Qt::LeftButton, {}, at(v, 0.0, 0.45));
  ASSERT_EQ(p.planOptions().region.kind, mm::Region::Kind::Polygon);
  ASSERT_TRUE(p.hasPlan()) << p.planError().toStdString();
  mm::PlanOptions po = planOptions(p.planOptions().region);
  EXPECT_EQ(p.plan()->tiles.size(), mm::makePlan(po).tiles.size());
  EXPECT_LT(p.plan()->tiles.size(), mm::makePlan(planOptions(mm::Region::rect(-0.5, -0.4, 0.5, 0.45))).tiles.size())
      << "a triangle needs fewer tiles than its bounding box";

  // the wheel zooms about the cursor: the point under it stays, the tiles grow; Fit goes back
  {
    const QPointF cursor = at(v, 0.2, 0.1);
    const QPointF before = v->toMm(cursor);
    const double ppm = v->pixelsPerMm();
    QWheelEvent wheel(cursor, v->mapToGlobal(cursor), QPoint(), QPoint(0, 240), Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
    QCoreApplication::sendEvent(v, &wheel);
    EXPECT_NEAR(v->pixelsPerMm(), ppm * 1.25 * 1.25, 1e-6 * ppm);
    EXPECT_NEAR(v->zoom(), 1.5625, 1e-9);
    EXPECT_NEAR(v->toMm(cursor).x(), before.x(), 1e-9);
    EXPECT_NEAR(v->toMm(cursor).y(), before.y(), 1e-9);
    p.findChild<QToolButton*>(QStringLiteral("fitViewButton"))->click();
    EXPECT_NEAR(v->zoom(), 1.0, 1e-12);
    EXPECT_NEAR(v->pixelsPerMm(), ppm, 1e-9);
  }

  // bad input: a region reaching beyond the 2 x 2 mm travel shows the core's error beside the region
  const mm::Region beyond = mm::Region::rect(0.5, 0.2, 1.6, 0.6);
  std::string coreMessage;
  try {
    mm::makePlan(planOptions(beyond));
  } catch (const md::Error& e) {
    coreMessage = e.what();
  }
  ASSERT_FALSE(coreMessage.empty()) << "the core accepted a region beyond the travel";
  p.setRegion(beyond);
  EXPECT_FALSE(p.hasPlan());
  EXPECT_TRUE(p.view()->tiles().isEmpty());
  QLabel* regionError = label(&p, "regionError");
  ASSERT_TRUE(regionError->isVisible());
  EXPECT_EQ(regionError->text().toStdString(), coreMessage);
  EXPECT_TRUE(regionError->text().contains(QStringLiteral("travel")));
  EXPECT_FALSE(label(&p, "overlapError")->isVisible());
  EXPECT_FALSE(p.findChild<QWidget*>(QStringLiteral("createMosaicButton"))->isEnabled());

  // inside the travel again: planned, the error gone
  p.setRegion(mm::Region::rect(0.1, 0.1, 0.5, 0.5));
  EXPECT_TRUE(p.hasPlan()) << p.planError().toStdString();
  EXPECT_FALSE(regionError->isVisible());

  // an overlap too small to register: the error beside the overlap
  p.setOverlap(0.05);
  EXPECT_FALSE(p.hasPlan());
  QLabel* overlapError = label(&p, "overlapError");
  ASSERT_TRUE(overlapError->isVisible());
  EXPECT_TRUE(overlapError->text().contains(QStringLiteral("overlap"))) << overlapError->text().toStdString();
  EXPECT_FALSE(regionError->isVisible());
  mm::PlanOptions o = planOptions(mm::Region::rect(0.1, 0.1, 0.5, 0.5));
  o.overlap = 0.05;
  EXPECT_THROW(mm::makePlan(o), md::InputError);
  p.setOverlap(0.25);
  EXPECT_TRUE(p.hasPlan());
  EXPECT_FALSE(overlapError->isVisible());
}

TEST_F(MosaicPanelTest, CreatedAndOpenedMosaicsShowTheirTilesStatesAndFollowTheJournal) {
  {  // a mosaic created from the plan, captured tile by tile elsewhere
    MosaicPanel p;
    setUpPanel(p);
    p.setRegion(mm::Region::rect(-0.165, -0.085, 0.165, 0.085));
    ASSERT_TRUE(p.hasPlan());
    const QString dir = path("created");
    ASSERT_TRUE(p.createMosaic(dir)) << p.lastMessage().toStdString();
    ASSERT_TRUE(mm::Mosaic::exists(dir.toStdString()));
    EXPECT_EQ(QFileInfo(p.mosaicDir()), QFileInfo(dir));
    ASSERT_TRUE(waitUntil([&] { return p.refreshCount() >= 1 && !p.isRefreshing(); }));
    const mm::Mosaic m = mm::Mosaic::open(dir.toStdString(), mm::Mosaic::Mode::ReadOnly);
    ASSERT_EQ(p.view()->tiles().size(), int(m.tiles().size()));
    EXPECT_EQ(p.view()->tileCount(MosaicTileState::Planned), int(m.tiles().size()));
    EXPECT_FALSE(p.createMosaic(dir)) << "a second mosaic over the first";
    // a tile captured by another process: the journal grows and the panel shows it
    const std::string id = m.tiles()[1].id;
    completeTile(m.tileSessionPath(id));
    mm::Mosaic::open(dir.toStdString()).appendJournal("tile_captured", id);
    ASSERT_TRUE(waitUntil([&] { return p.view()->tileCount(MosaicTileState::Captured) == 1; }, 4000))
        << "the panel did not follow the journal";
    EXPECT_EQ(p.view()->tiles()[1].state, MosaicTileState::Captured);
  }

  // a mosaic with a tile in each state
  const QString dir = path("states");
  const StatedMosaic sm = makeStatedMosaic(dir);
  MosaicPanel p;
  setUpPanel(p);
  QSignalSpy opened(&p, &MosaicPanel::openSessionRequested);
  ASSERT_TRUE(p.openMosaic(dir)) << p.lastMessage().toStdString();
  ASSERT_TRUE(waitUntil([&] { return p.refreshCount() >= 1 && !p.isRefreshing(); }));
  MosaicView* v = p.view();
  v->setShowOrder(false);
  ASSERT_EQ(v->tiles().size(), 8);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(v->tiles()[i].id.toStdString(), sm.tiles[size_t(i)].id);
    EXPECT_EQ(v->tiles()[i].state, sm.states[size_t(i)]) << sm.tiles[size_t(i)].id;
  }
  EXPECT_EQ(v->tileCount(MosaicTileState::Planned), 2);
  for (MosaicTileState s : {MosaicTileState::Partial, MosaicTileState::Failed, MosaicTileState::Captured, MosaicTileState::Fitted,
                            MosaicTileState::Missing, MosaicTileState::Invalid})
    EXPECT_EQ(v->tileCount(s), 1) << md::widgets::mosaicStateName(s).toStdString();
  // the seven colours differ, and each tile's centre is painted in its state's colour
  for (int a = 0; a < md::widgets::kMosaicTileStateCount; ++a)
    for (int b = a + 1; b < md::widgets::kMosaicTileStateCount; ++b)
      EXPECT_NE(md::widgets::mosaicStateColour(MosaicTileState(a)), md::widgets::mosaicStateColour(MosaicTileState(b)));
  const QImage img = v->grab().toImage();
  ASSERT_FALSE(img.isNull());
  const double dpr = img.devicePixelRatio();
  for (int i = 0; i < 8; ++i) {
    const QPointF c = v->toWidget(v->tiles()[i].centre_mm) * dpr;
    EXPECT_EQ(img.pixelColor(c.toPoint()), md::widgets::mosaicStateColour(sm.states[size_t(i)])) << sm.tiles[size_t(i)].id;
  }
  EXPECT_TRUE(label(&p, "stateCounts")->text().contains(QStringLiteral("fitted 1")));
  // the failed tile's reason is said
  EXPECT_TRUE(p.lastMessage().contains(QStringLiteral("the stage stopped answering"))) << p.lastMessage().toStdString();

  // a double-click on the captured tile opens its session; on a planned or missing one it says why not
  QTest::mouseDClick(v, Qt::LeftButton, {}, v->toWidget(v->tiles()[3].centre_mm).toPoint());
  ASSERT_EQ(opened.count(), 1);
  EXPECT_EQ(QFileInfo(opened[0][0].toString()), QFileInfo(QDir(dir).filePath(QStringLiteral("tiles/") + v->tiles()[3].id)));
  EXPECT_EQ(v->selectedTile(), v->tiles()[3].id);
  QTest::mouseDClick(v, Qt::LeftButton, {}, v->toWidget(v->tiles()[0].centre_mm).toPoint());
  EXPECT_EQ(opened.count(), 1);
  EXPECT_TRUE(p.lastMessage().contains(QStringLiteral("no session yet"))) << p.lastMessage().toStdString();
  QTest::mouseDClick(v, Qt::LeftButton, {}, v->toWidget(v->tiles()[5].centre_mm).toPoint());
  EXPECT_EQ(opened.count(), 1);
  EXPECT_TRUE(p.lastMessage().contains(QStringLiteral("missing"))) << p.lastMessage().toStdString();
  // the plan's fields show the mosaic's plan and are not editable while it is open
  EXPECT_NEAR(p.overlap(), 0.2, 1e-9);
  EXPECT_FALSE(p.findChild<QWidget*>(QStringLiteral("overlapSpin"))->isEnabled());
  p.closeMosaic();
  EXPECT_TRUE(p.mosaicDir().isEmpty());
  EXPECT_TRUE(p.findChild<QWidget*>(QStringLiteral("overlapSpin"))->isEnabled());
  EXPECT_TRUE(p.hasPlan()) << "New Plan starts from the mosaic's settings";
}

TEST_F(MosaicPanelTest, StitchedResultGivesItsPyramidPreviewAndOpensInTheHeightView) {
  const QString dir = path("stitched");
  mm::Mosaic::create(dir.toStdString(), mm::makePlan(planOptions(mm::Region::rect(-0.1, -0.1, 0.1, 0.1))));
  // MOSAIC/stitched: an ordinary session with a 300 x 200 albedo (left half red, right half blue)
  // and its DeepZoom pyramid in 64 px tiles, as `mosaic stitch` writes them
  const fs::path st = fs::path(dir.toStdString()) / "stitched";
  completeTile(st);
  {
    md::Session s = md::Session::open(st);
    cv::Mat alb(200, 300, CV_32FC3, cv::Scalar(0.02, 0.02, 0.02));
    alb(cv::Rect(0, 0, 150, 200)).setTo(cv::Scalar(0.6, 0.02, 0.02));
    alb(cv::Rect(150, 0, 150, 200)).setTo(cv::Scalar(0.02, 0.02, 0.6));
    s.writeResultExr("albedo_ps", alb);
    md::exporting::ExportOptions eo;
    eo.format = md::exporting::Format::Dzi;
    eo.tile_size = 64;
    fs::create_directories(st / "dzi");
    md::exporting::exportSession(s, st / "dzi" / "albedo.dzi", eo);
  }
  const QString dzi = QString::fromStdString((st / "dzi" / "albedo.dzi").string());
  // the preview is composed from the tiles of the level that fits
  const QImage full = md::studio::deepZoomPreview(dzi, 512);
  ASSERT_EQ(full.size(), QSize(300, 200));
  EXPECT_GT(full.pixelColor(20, 100).red(), 150);
  EXPECT_LT(full.pixelColor(20, 100).blue(), 60);
  EXPECT_GT(full.pixelColor(280, 100).blue(), 150);
  EXPECT_LT(full.pixelColor(280, 100).red(), 60);
  for (int x : {63, 64, 65, 127, 128, 129})  // across the tile borders: no seam or gap
    EXPECT_EQ(full.pixelColor(x, 63), full.pixelColor(20, 100)) << x;
  for (int x : {191, 192, 193, 255, 256, 257})
    EXPECT_EQ(full.pixelColor(x, 128), full.pixelColor(280, 100)) << x;
  const QImage small = md::studio::deepZoomPreview(dzi, 100);
  EXPECT_EQ(small.size(), QSize(75, 50));
  EXPECT_TRUE(md::studio::deepZoomPreview(path("none.dzi")).isNull());

  MosaicPanel p;
  setUpPanel(p);
  QSignalSpy ready(&p, &MosaicPanel::previewReady);
  QSignalSpy stitched(&p, &MosaicPanel::openStitchedRequested);
  ASSERT_TRUE(p.openMosaic(dir));
  EXPECT_EQ(QFileInfo(p.stitchedDir()), QFileInfo(QString::fromStdString(st.string())));
  ASSERT_TRUE(p.findChild<QWidget*>(QStringLiteral("stitchedBox"))->isVisible());
  EXPECT_TRUE(label(&p, "dziPath")->text().contains(QStringLiteral("albedo.dzi")));
  ASSERT_TRUE(ready.count() > 0 || ready.wait(3000));
  EXPECT_EQ(p.previewImage().size(), QSize(300, 200));
  // the preview under the tiles, where the canvas lies in mm: its corners are the outer tiles' corners
  ASSERT_TRUE(p.showStitchedOverview());
  ASSERT_TRUE(p.view()->hasOverview());
  const QRectF ov = p.view()->overviewExtent();
  QRectF tilesBox;
  for (const auto& t : p.view()->tiles()) tilesBox = tilesBox.isNull() ? t.rect_mm() : tilesBox.united(t.rect_mm());
  const double px_mm = kPitch * 1e-3;
  EXPECT_NEAR(ov.left(), tilesBox.left(), 1e-9);
  EXPECT_NEAR(ov.bottom(), tilesBox.bottom(), 1e-9);  // the top edge (largest y)
  EXPECT_NEAR(ov.width(), tilesBox.width(), px_mm);   // the canvas is whole px
  EXPECT_NEAR(ov.height(), tilesBox.height(), px_mm);
  ASSERT_TRUE(p.openStitched());
  ASSERT_EQ(stitched.count(), 1);
  EXPECT_EQ(QFileInfo(stitched[0][0].toString()), QFileInfo(QString::fromStdString(st.string())));
}

// The main window's Mosaic dock: a double-clicked tile opens as the studio's session, the stitched
// result too, with the Height view raised.
TEST_F(MosaicPanelTest, MainWindowOpensTheDoubleClickedTile) {
  const QString dir = path("window");
  const StatedMosaic sm = makeStatedMosaic(dir);
  md::studio::StudioOptions options;
  options.settings_file = path("studio.ini");
  options.ask_resume_capture = false;
  md::studio::MainWindow w(options);
  w.show();
  QDockWidget* dock = w.dock(QStringLiteral("mosaicDock"));
  ASSERT_NE(dock, nullptr);
  EXPECT_FALSE(dock->windowTitle().isEmpty());
  dock->raise();
  MosaicPanel* p = w.mosaicPanel();
  ASSERT_NE(p, nullptr);
  ASSERT_TRUE(p->openMosaic(dir));
  ASSERT_TRUE(waitUntil([&] { return p->refreshCount() >= 1 && !p->isRefreshing(); }));
  ASSERT_TRUE(waitUntil([&] { return p->view()->isVisible() && p->view()->width() > 50; }));
  MosaicView* v = p->view();
  QTest::mouseDClick(v, Qt::LeftButton, {}, v->toWidget(v->tiles()[4].centre_mm).toPoint());
  ASSERT_TRUE(w.document()->isOpen());
  EXPECT_EQ(QFileInfo(w.document()->dir()), QFileInfo(QDir(dir).filePath(QStringLiteral("tiles/") + v->tiles()[4].id)));
  (void)sm;
}

// Capture: the mosaic's two tiles captured on the simulated rig (32 px, 2 point lights, time scale
// 0) by devices/mosaic's MosaicCapture on the panel's worker thread, with the tile index in the
// progress, the GUI thread free meanwhile, and the tiles captured at the end.
TEST_F(MosaicPanelTest, CapturesTheMosaicOnAWorkerWithProgress) {
  MosaicPanel p;
  if (!p.captureAvailable()) GTEST_SKIP() << "built without devices/mosaic";
  const fs::path d = tmp.path().toStdString();
  const fs::path rig = md::test::writeRig(d, 32, md::Json::object(), md::Json::object(), {{"xy_error_um", 1.0}}, 10000, "printout",
                                          {{"pixel_pitch_um", 10.0}, {"drift_max_px", 0}, {"noise", false}});
  const fs::path plan = md::test::writePlan(d, 2);
  mm::PlanOptions po;
  po.region = mm::Region::rect(-0.2, -0.05, 0.2, 0.05);
  po.field_w = po.field_h = 32;
  po.pitch_um = 10.0;
  po.overlap = 0.25;
  po.min_overlap_px = 4;
  po.order = mm::VisitOrder::Serpentine;
  po.focus.mode = mm::FocusSpec::Mode::Fixed;
  const QString dir = QString::fromStdString((d / "M").string());
  ASSERT_EQ(mm::Mosaic::create(d / "M", mm::makePlan(po)).tiles().size(), 2u);
  p.setRigFile(QString::fromStdString(rig.string()));
  p.setCapturePlan(QString::fromStdString(plan.string()));
  p.setTimeScale(0.0);
  p.resize(520, 1000);
  p.show();
  auto* capture = p.findChild<QPushButton*>(QStringLiteral("captureMosaicButton"));
  EXPECT_FALSE(capture->isEnabled()) << "no mosaic open yet";
  ASSERT_TRUE(p.openMosaic(dir));
  ASSERT_TRUE(waitUntil([&] { return p.refreshCount() >= 1 && !p.isRefreshing(); }));
  EXPECT_EQ(p.view()->tileCount(MosaicTileState::Planned), 2);
  ASSERT_TRUE(capture->isEnabled()) << capture->toolTip().toStdString();
  int ticks = 0;
  QTimer tick;
  QObject::connect(&tick, &QTimer::timeout, [&] { ++ticks; });
  tick.start(10);
  QElapsedTimer wall;
  wall.start();
  capture->click();
  ASSERT_TRUE(p.isCapturing()) << p.lastMessage().toStdString();
  EXPECT_FALSE(capture->isEnabled());
  EXPECT_TRUE(p.findChild<QPushButton*>(QStringLiteral("cancelMosaicButton"))->isEnabled());
  int maxIndex = -1;
  QString lastFormat;
  ASSERT_TRUE(waitUntil([&] {
    maxIndex = std::max(maxIndex, p.captureTileIndex());
    if (p.progressBar()->format().startsWith(QStringLiteral("tile"))) lastFormat = p.progressBar()->format();
    return !p.isCapturing();
  }, 30000)) << "the capture did not finish";
  const double seconds = wall.elapsed() / 1000.0;
  EXPECT_TRUE(p.lastMessage().startsWith(QStringLiteral("Mosaic captured"))) << p.lastMessage().toStdString();
  EXPECT_EQ(maxIndex, 1);
  EXPECT_TRUE(lastFormat.startsWith(QStringLiteral("tile 2 of 2"))) << lastFormat.toStdString();
  EXPECT_EQ(p.progressBar()->value(), 1000);
  // the GUI thread kept running its timers while the tiles were captured
  EXPECT_GT(ticks, int(seconds * 100 * 0.3)) << seconds << " s";
  ASSERT_TRUE(waitUntil([&] { return p.view()->tileCount(MosaicTileState::Captured) == 2; }, 4000));
  const mm::Mosaic m = mm::Mosaic::open(d / "M", mm::Mosaic::Mode::ReadOnly);
  for (const mm::Tile& t : m.tiles()) EXPECT_EQ(m.tileState(t), mm::TileState::Captured) << t.id;
  EXPECT_TRUE(capture->isEnabled());
}
