// The Material editor: an edit pushed onto its stack changes the SVBRDF it hands out, undo restores
// it exactly, a drag on the weight map paints, and the list saved in results/edits.json gives
// through relight::applyEditFile (what `microdome render --edit` runs) the same SVBRDF as the panel.
// `MICRODOME_MATERIAL_EDITOR_SHOT=FILE` writes a picture of the panel beside the Relight view on the
// simulated coin after a few edits (docs/images/material-editor.png).
#include <gtest/gtest.h>

#include <QHBoxLayout>
#include <QScrollArea>
#include <QSignalSpy>
#include <QTest>
#include <QUndoStack>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <unistd.h>

#include "core/relight/edits.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/session/session.hpp"
#include "core/sim/sample.hpp"
#include "widgets/gui_test_util.hpp"
#include "widgets/materialedit/material_editor.hpp"
#include "widgets/relightview/relight_view.hpp"

using namespace md;
using md::widgets::MaterialEditor;
namespace fs = std::filesystem;

namespace {

constexpr int N = 40;

svbrdf::Svbrdf twoBases() {
  svbrdf::Svbrdf s;
  s.bases = {svbrdf::makeBeckmannBasis({0.4, 0.3, 0.2}, 0.6, 0.1), svbrdf::makeBeckmannBasis({0.1, 0.3, 0.5}, 0.2, 0.3)};
  s.bases[0].name = "metal";
  s.weights.create(N, N, CV_32FC2);
  s.normals.create(N, N, CV_32FC3);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      const float a = float(c) / (N - 1);
      s.weights.at<cv::Vec2f>(r, c) = cv::Vec2f(a, 1 - a);
      const double p = 0.4 * std::sin(0.5 * c), q = 0.3 * std::cos(0.7 * r), len = std::sqrt(p * p + q * q + 1);
      s.normals.at<cv::Vec3f>(r, c) = cv::Vec3f(float(-p / len), float(-q / len), float(1 / len));
    }
  return s;
}

Rig gridOf(int n) {
  Rig g;
  g.lights = defaultDomeLayout();
  g.camera.width = g.camera.height = n;
  g.camera.pixel_pitch_um = 2.0;
  return g;
}

bool same(const svbrdf::Svbrdf& a, const svbrdf::Svbrdf& b) {
  if (a.K() != b.K() || a.weights.size() != b.weights.size() || a.normals.size() != b.normals.size()) return false;
  for (int k = 0; k < a.K(); ++k) {
    const auto &x = a.bases[size_t(k)], &y = b.bases[size_t(k)];
    if (x.diffuse_rgb != y.diffuse_rgb || x.specular != y.specular || x.fresnel_rgb != y.fresnel_rgb || x.ndf != y.ndf) return false;
  }
  return cv::norm(a.weights, b.weights, cv::NORM_INF) == 0 && cv::norm(a.normals, b.normals, cv::NORM_INF) == 0;
}

struct TempDir {
  TempDir() : path(fs::temp_directory_path() / ("md_mated_" + std::to_string(::getpid()) + "_" + std::to_string(std::random_device{}()))) {
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path path;
};

fs::path makeSession(const fs::path& dir) {
  CapturePlan plan;
  LightCondition c;
  c.id = "L000";
  c.kind = ConditionKind::Point;
  c.led = 0;
  plan.conditions.push_back(c);
  Session s = Session::create(dir, gridOf(N), plan);
  svbrdf::saveSvbrdf(s, twoBases());
  return dir;
}

class MaterialEditorTest : public test::GuiTest {};

}  // namespace

TEST_F(MaterialEditorTest, EditsChangeTheHandedOutFitAndUndoRestoresIt) {
  MaterialEditor ed;
  svbrdf::Svbrdf handed;
  int emitted = 0;
  QObject::connect(&ed, &MaterialEditor::svbrdfEdited, [&](const svbrdf::Svbrdf& s, const Rig& g) {
    handed = s;
    ++emitted;
    EXPECT_EQ(g.camera.pixel_pitch_um, 2.0);
  });
  const svbrdf::Svbrdf fit = twoBases();
  ed.setFit(fit, gridOf(N));
  ASSERT_TRUE(ed.hasFit());
  EXPECT_EQ(emitted, 0);

  ASSERT_TRUE(ed.pushEdit({{"op", "basis"}, {"index", 0}, {"diffuse_rgb", {0.9, 0.1, 0.1}}, {"specular_scale", 2.0}}));
  ASSERT_EQ(emitted, 1);
  EXPECT_EQ(handed.bases[0].diffuse_rgb, Eigen::Vector3d(0.9, 0.1, 0.1));
  EXPECT_DOUBLE_EQ(handed.bases[0].specular, 2 * fit.bases[0].specular);
  const svbrdf::Svbrdf afterFirst = handed;

  ASSERT_TRUE(ed.pushEdit({{"op", "normals"}, {"mode", "smooth"}, {"sigma_px", 3.0}}));
  EXPECT_GT(cv::norm(handed.normals, fit.normals, cv::NORM_INF), 0.05);  // smoothed
  ASSERT_TRUE(ed.pushEdit({{"op", "weights"}, {"mode", "threshold"}, {"basis", 1}, {"below", 0.5}}));
  EXPECT_EQ(handed.weights.at<cv::Vec2f>(5, 30)[1], 0.0f);  // basis 1 has 0.23 there: removed
  EXPECT_EQ(ed.undoStack()->count(), 3);
  EXPECT_EQ(ed.editList()["edits"].size(), 3u);

  ed.undoStack()->undo();
  ed.undoStack()->undo();
  EXPECT_TRUE(same(handed, afterFirst));  // exactly the state after the first edit
  ed.undoStack()->undo();
  EXPECT_TRUE(same(handed, fit));  // the fit as fitted
  EXPECT_TRUE(ed.editList()["edits"].empty());
  ed.undoStack()->redo();
  EXPECT_TRUE(same(handed, afterFirst));

  // A bad edit is refused with its pointer; the stack is unchanged.
  QSignalSpy failed(&ed, &MaterialEditor::editFailed);
  EXPECT_FALSE(ed.pushEdit({{"op", "swap_bases"}, {"a", 0}, {"b", 7}}));
  ASSERT_EQ(failed.count(), 1);
  EXPECT_TRUE(failed.at(0).at(0).toString().contains("/edits/0/b")) << failed.at(0).at(0).toString().toStdString();
  EXPECT_EQ(ed.undoStack()->index(), 1);
  // Pushing after an undo drops the undone edits.
  EXPECT_TRUE(ed.pushEdit({{"op", "swap_bases"}, {"a", 0}, {"b", 1}}));
  EXPECT_EQ(ed.undoStack()->count(), 2);
  EXPECT_EQ(handed.bases[1].diffuse_rgb, Eigen::Vector3d(0.9, 0.1, 0.1));
}

TEST_F(MaterialEditorTest, DraggingOnTheWeightMapPaints) {
  MaterialEditor ed;
  ed.resize(420, 1100);
  ed.show();
  ed.setFit(twoBases(), gridOf(N));
  ed.setCurrentBasis(1);
  ed.setBrush(3.0, 0.9);
  auto* canvas = ed.weightCanvas();
  ASSERT_TRUE(test::waitUntil([&] { return canvas->isVisible() && !canvas->imageRect().isEmpty(); }));
  ASSERT_FALSE(canvas->image().isNull());
  const QPoint from = canvas->toWidget({10, 20}).toPoint(), to = canvas->toWidget({30, 20}).toPoint();
  QTest::mousePress(canvas, Qt::LeftButton, {}, from);
  for (int i = 1; i <= 5; ++i) QTest::mouseMove(canvas, from + (to - from) * i / 5);
  QTest::mouseRelease(canvas, Qt::LeftButton, {}, to);
  ASSERT_EQ(ed.undoStack()->count(), 1);  // one drag, one command
  const Json op = ed.editList()["edits"][0];
  EXPECT_EQ(op["op"], "weights");
  EXPECT_EQ(op["mode"], "paint");
  EXPECT_GE(op["strokes"].size(), 6u);
  // Along the drag basis 1 has the brush's share; the sum is kept; far from it nothing changed.
  const svbrdf::Svbrdf& e = ed.edited();
  for (int c = 12; c <= 28; c += 4) {
    const cv::Vec2f w = e.weights.at<cv::Vec2f>(20, c);
    EXPECT_NEAR(w[1] / (w[0] + w[1]), 0.9, 1e-4) << c;
    EXPECT_NEAR(w[0] + w[1], 1.0, 1e-5);
  }
  EXPECT_EQ(e.weights.at<cv::Vec2f>(5, 20), twoBases().weights.at<cv::Vec2f>(5, 20));
  // The picture shows it: white along the drag.
  EXPECT_GT(qGray(canvas->image().pixel(20, 20)), 225);
  ed.undoStack()->undo();
  EXPECT_EQ(ed.edited().weights.at<cv::Vec2f>(20, 20), twoBases().weights.at<cv::Vec2f>(20, 20));
}

TEST_F(MaterialEditorTest, TheSavedListRendersWhatThePanelShows) {
  TempDir tmp;
  const fs::path dir = makeSession(tmp.path / "S");
  MaterialEditor ed;
  QSignalSpy loaded(&ed, &MaterialEditor::loaded);
  ed.setSession(QString::fromStdString(dir.string()));
  ASSERT_TRUE(loaded.wait(8000));
  ASSERT_TRUE(ed.hasFit());
  ASSERT_TRUE(ed.pushEdit({{"op", "basis"}, {"index", 1}, {"fresnel_rgb", {1.0, 0.7, 0.4}}, {"ndf_theta_scale", 1.5}}));
  ASSERT_TRUE(ed.pushEdit({{"op", "weights"}, {"mode", "paint"}, {"basis", 0},
                           {"strokes", Json::array({Json{{"x", 8}, {"y", 8}, {"radius_px", 4}, {"value", 1}}})}}));
  ASSERT_TRUE(ed.pushEdit({{"op", "normals"}, {"mode", "scale_slopes"}, {"scale_x", 2}, {"scale_y", 2}}));
  // basis 0 replaced by another fit's basis 1, the file named relative to results/
  svbrdf::Svbrdf other = twoBases();
  other.bases[1].diffuse_rgb = {0.05, 0.6, 0.05};
  writeJsonFile(tmp.path / "other_bases.json", svbrdf::basesToJson(other.bases));
  EXPECT_FALSE(ed.replaceBasisFrom(0, QString::fromStdString((tmp.path / "other_bases.json").string()), 5));  // out of range
  ASSERT_TRUE(ed.replaceBasisFrom(0, QString::fromStdString((tmp.path / "other_bases.json").string()), 1));
  EXPECT_EQ(ed.editList()["edits"].back()["from"], "../../other_bases.json");
  EXPECT_EQ(ed.edited().bases[0].diffuse_rgb, Eigen::Vector3d(0.05, 0.6, 0.05));
  ASSERT_TRUE(ed.pushEdit({{"op", "tile"}, {"nx", 2}, {"ny", 1}, {"mirror", true}}));
  EXPECT_TRUE(ed.isModified());
  EXPECT_EQ(ed.edited().normals.cols, 2 * N);

  // Another step holds the session: refused, naming it.
  {
    const SessionLock held = SessionLock::acquire(dir, "fit");
    QSignalSpy failed(&ed, &MaterialEditor::editFailed);
    EXPECT_FALSE(ed.save());
    ASSERT_EQ(failed.count(), 1);
    EXPECT_TRUE(failed.at(0).at(0).toString().contains("fit")) << failed.at(0).at(0).toString().toStdString();
    EXPECT_FALSE(fs::exists(relight::sessionEditsPath(dir)));
  }
  ASSERT_TRUE(ed.save());
  EXPECT_FALSE(ed.isModified());
  EXPECT_EQ(relight::loadEditList(relight::sessionEditsPath(dir)), ed.editList());

  // What `microdome render S --edit S/results/edits.json` applies.
  svbrdf::Svbrdf rendered = svbrdf::loadSvbrdf(Session::open(dir, Session::Mode::ReadOnly));
  relight::applyEditFile(rendered, relight::sessionEditsPath(dir));
  EXPECT_TRUE(same(rendered, ed.edited()));

  // The session opened again: the saved list is on the stack, applied, and can be undone.
  MaterialEditor again;
  QSignalSpy loaded2(&again, &MaterialEditor::loaded);
  svbrdf::Svbrdf handed;
  QObject::connect(&again, &MaterialEditor::svbrdfEdited, [&](const svbrdf::Svbrdf& s, const Rig&) { handed = s; });
  again.setSession(QString::fromStdString(dir.string()));
  ASSERT_TRUE(loaded2.wait(8000));
  EXPECT_EQ(again.undoStack()->count(), 5);
  EXPECT_FALSE(again.isModified());
  EXPECT_TRUE(same(again.edited(), ed.edited()));
  EXPECT_TRUE(same(handed, ed.edited()));  // handed out at once for the relight view
  again.undoStack()->undo();
  EXPECT_EQ(again.edited().normals.cols, N);
  EXPECT_TRUE(again.isModified());

  // Read again (as after a processing step): the unsaved list carries over, still unsaved.
  QSignalSpy loaded3(&again, &MaterialEditor::loaded);
  again.setSession(QString::fromStdString(dir.string()));
  ASSERT_TRUE(loaded3.wait(8000));
  EXPECT_EQ(again.undoStack()->count(), 4);
  EXPECT_TRUE(again.isModified());
  EXPECT_EQ(again.edited().normals.cols, N);
  EXPECT_EQ(relight::loadEditList(relight::sessionEditsPath(dir))["edits"].size(), 5u);  // the file is untouched
}

TEST_F(MaterialEditorTest, TheRelightViewFollowsTheEdits) {
  MaterialEditor ed;
  widgets::RelightView view;
  view.resize(500, 400);
  view.show();
  QObject::connect(&ed, &MaterialEditor::svbrdfEdited, &view, &widgets::RelightView::setSvbrdf);
  const svbrdf::Svbrdf fit = twoBases();
  ed.setFit(fit, gridOf(N));
  view.setSvbrdf(fit, gridOf(N));
  auto nextFrame = [&] {
    const int before = view.framesShown();
    return test::waitUntil([&] { return view.framesShown() > before && !view.image().isNull(); }, 8000);
  };
  ASSERT_TRUE(nextFrame());
  const QImage first = view.image().convertToFormat(QImage::Format_RGB888);
  auto meanRedMinusBlue = [](const QImage& img) {
    double s = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) s += qRed(img.pixel(x, y)) - qBlue(img.pixel(x, y));
    return s / (img.width() * img.height());
  };
  // Both bases red: the relit picture turns red.
  ASSERT_TRUE(ed.pushEdit({{"op", "basis"}, {"index", 0}, {"diffuse_rgb", {0.8, 0.0, 0.0}}}));
  ASSERT_TRUE(ed.pushEdit({{"op", "basis"}, {"index", 1}, {"diffuse_rgb", {0.8, 0.0, 0.0}}}));
  ASSERT_TRUE(test::waitUntil([&] { return meanRedMinusBlue(view.image()) > meanRedMinusBlue(first) + 30; }, 8000))
      << meanRedMinusBlue(first) << " -> " << meanRedMinusBlue(view.image());
  // Undone: the picture of the fit as fitted again.
  ed.undoStack()->undo();
  ed.undoStack()->undo();
  ASSERT_TRUE(test::waitUntil([&] { return view.image().convertToFormat(QImage::Format_RGB888) == first; }, 8000));
}

TEST_F(MaterialEditorTest, EditsTheCoinsMaterials) {
  // the simulated coin: a golden metal on the relief, a matte varnish elsewhere
  const int n = 128;
  const sim::Sample coin = sim::makeSample("coin", n, 7);
  svbrdf::Svbrdf fit;
  fit.bases.push_back(svbrdf::makeBeckmannBasis({0.35, 0.25, 0.12}, 0.5, 0.2, {1.0, 0.85, 0.6}));
  fit.bases.push_back(svbrdf::makeBeckmannBasis({0.3, 0.3, 0.28}, 0.05, 0.4));
  fit.bases[0].name = "metal";
  fit.bases[1].name = "varnish";
  fit.normals = coin.normals()(coin.field()).clone();
  const cv::Mat mat = coin.material_id(coin.field());
  fit.weights.create(n, n, CV_32FC2);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) fit.weights.at<cv::Vec2f>(r, c) = mat.at<uchar>(r, c) == 0 ? cv::Vec2f(1, 0) : cv::Vec2f(0, 1);
  Rig g = gridOf(n);
  g.camera.pixel_pitch_um = coin.spec.pixel_pitch_um;

  QWidget window;
  auto* layout = new QHBoxLayout(&window);
  auto* scroll = new QScrollArea(&window);
  auto* ed = new MaterialEditor;
  scroll->setWidget(ed);
  scroll->setWidgetResizable(true);
  scroll->setMinimumWidth(430);
  auto* view = new widgets::RelightView(&window);
  layout->addWidget(scroll);
  layout->addWidget(view, 1);
  window.resize(1180, 1130);
  window.show();
  QObject::connect(ed, &MaterialEditor::svbrdfEdited, view, &widgets::RelightView::setSvbrdf);
  ed->setFit(fit, g);
  view->setSvbrdf(fit, g);
  view->setLight(Eigen::Vector3d(-0.7, 0.4, 0.59).normalized());
  ASSERT_TRUE(test::waitUntil([&] { return view->framesShown() > 0; }, 8000));
  const QImage before = view->image();
  // the varnish turned a deep red, the metal's relief doubled, a patch of varnish painted metal
  ASSERT_TRUE(ed->pushEdit({{"op", "basis"}, {"index", 1}, {"diffuse_rgb", {0.45, 0.05, 0.04}}}));
  ASSERT_TRUE(ed->pushEdit({{"op", "normals"}, {"mode", "scale_slopes"}, {"scale_x", 2}, {"scale_y", 2}}));
  ASSERT_TRUE(ed->pushEdit({{"op", "weights"}, {"mode", "paint"}, {"basis", 0},
                            {"strokes", Json::array({Json{{"x", 18}, {"y", 18}, {"radius_px", 12}, {"value", 1}}})}}));
  ed->setCurrentBasis(0);
  EXPECT_EQ(ed->undoStack()->count(), 3);
  EXPECT_EQ(ed->edited().weights.at<cv::Vec2f>(18, 18), cv::Vec2f(1, 0));
  ASSERT_TRUE(test::waitUntil([&] {
    const QImage now = view->image();
    if (now.size() != before.size()) return false;
    // the varnish pixels got redder
    double dr = 0;
    for (int y = 60; y < 128; y += 3)
      for (int x = 100; x < 128; x += 3) dr += (qRed(now.pixel(x, y)) - qBlue(now.pixel(x, y))) - (qRed(before.pixel(x, y)) - qBlue(before.pixel(x, y)));
    return dr > 0;
  }, 8000));
  if (const char* shot = std::getenv("MICRODOME_MATERIAL_EDITOR_SHOT")) {
    test::waitUntil([] { return false; }, 300);
    EXPECT_TRUE(window.grab().save(QString::fromLocal8Bit(shot)));
  }
}
