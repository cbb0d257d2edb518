// The height view under Xvfb: the colours of a known height field at known places (by height, by
// texture, under a moved light), picks and profiles of known planes and steps in µm, tilt removal,
// the level of detail, bad input, and the panel on a coin-like relief (screenshots for the user guide
// with MICRODOME_TEST_DUMP=DIR).
#include <QPushButton>
#include <QTest>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include "core/util/error.hpp"
#include "widgets/fitview/chart_view.hpp"
#include "widgets/gui_test_util.hpp"
#include "widgets/heightview/height_panel.hpp"
#include "widgets/heightview/height_view.hpp"

using md::test::waitUntil;
using md::widgets::HeightView;
namespace hf = md::widgets::heightfield;

namespace {

cv::Mat stepMap(int n, float low, float high) {
  cv::Mat h(n, n, CV_32FC1, cv::Scalar(low));
  h(cv::Rect(n / 2, 0, n - n / 2, n)).setTo(high);
  return h;
}

cv::Mat planeMap(int n, double pitch, double a, double b, double c) {
  const hf::Grid g{n, n, pitch};
  cv::Mat h(n, n, CV_32FC1);
  for (int r = 0; r < n; ++r)
    for (int col = 0; col < n; ++col) {
      const auto xy = g.toUm(col, r);
      h.at<float>(r, col) = static_cast<float>(a * xy.x() + b * xy.y() + c);
    }
  return h;
}

QColor mean3x3(const QImage& img, QPoint p) {
  int r = 0, g = 0, b = 0, n = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const QColor c = img.pixelColor(p.x() + dx, p.y() + dy);
      r += c.red();
      g += c.green();
      b += c.blue();
      ++n;
    }
  return QColor(r / n, g / n, b / n);
}

bool near(const QColor& a, const QColor& b, int tol) {
  return std::abs(a.red() - b.red()) <= tol && std::abs(a.green() - b.green()) <= tol &&
         std::abs(a.blue() - b.blue()) <= tol;
}

class HeightViewTest : public md::test::GuiTest {
protected:
  void SetUp() override {
    GuiTest::SetUp();
    if (IsSkipped()) return;
    view = std::make_unique<HeightView>();
    view->resize(400, 300);
    view->show();
    ASSERT_TRUE(waitUntil([&] { return view->framesRendered() > 0; }));
  }
  QImage frame() {
    const int before = view->framesRendered();
    view->requestRender();
    EXPECT_TRUE(waitUntil([&] { return view->framesRendered() > before; }));
    return view->grabFrame();
  }
  // World point (x, y in µm, z in exaggerated µm) -> widget position (logical) and image pixel.
  QPointF toWidget(double x, double y, double zWorld) {
    vtkRenderer* ren = view->renderer();
    ren->SetWorldPoint(x, y, zWorld, 1.0);
    ren->WorldToDisplay();
    double d[3];
    ren->GetDisplayPoint(d);
    const int h = view->renderWindow()->GetSize()[1];
    const qreal dpr = view->devicePixelRatioF();
    return {d[0] / dpr, (h - d[1]) / dpr};
  }
  QPoint toPixel(double x, double y, double zWorld) {
    const QPointF w = toWidget(x, y, zWorld);
    const qreal dpr = view->devicePixelRatioF();
    return {int(std::lround(w.x() * dpr)), int(std::lround(w.y() * dpr))};
  }
  std::unique_ptr<HeightView> view;
};

TEST_F(HeightViewTest, ColoursByHeightAtKnownPlaces) {
  // 128 px at 1 µm: left half 0 µm, right half 10 µm; seen from the top, lit from straight above.
  view->setHeights(stepMap(128, 0.0f, 10.0f), 1.0);
  view->setLight(0, 90);
  view->viewFromTop();
  const QImage img = frame();
  const QColor low = view->colourForHeight(0.0), high = view->colourForHeight(10.0);
  ASSERT_FALSE(near(low, high, 60)) << "the lookup table must tell the two heights apart";
  for (double y : {-40.0, 0.0, 40.0}) {
    const QColor l = mean3x3(img, toPixel(-32, y, 0.0)), r = mean3x3(img, toPixel(32, y, 10.0));
    EXPECT_TRUE(near(l, low, 10)) << "left at y " << y << ": " << l.name().toStdString() << " vs " << low.name().toStdString();
    EXPECT_TRUE(near(r, high, 10)) << "right at y " << y << ": " << r.name().toStdString() << " vs " << high.name().toStdString();
  }
  // Outside the map: the background, neither colour.
  const QColor out = mean3x3(img, toPixel(-80, 0, 0));
  EXPECT_FALSE(near(out, low, 30));
  EXPECT_FALSE(near(out, high, 30));
  EXPECT_EQ(view->heightRange()[0], 0.0);
  EXPECT_EQ(view->heightRange()[1], 10.0);
}

TEST_F(HeightViewTest, TextureAndMovedLightShowAtKnownPlaces) {
  view->setHeights(cv::Mat(96, 96, CV_32FC1, cv::Scalar(0.0f)), 0.5);
  cv::Mat albedo(96, 96, CV_8UC3, cv::Scalar(200, 40, 40));  // RGB: red left
  albedo(cv::Rect(48, 0, 48, 96)).setTo(cv::Scalar(40, 200, 40));  // green right
  view->setTexture(HeightView::Colouring::Albedo, albedo);
  ASSERT_TRUE(view->setColouring(HeightView::Colouring::Albedo));
  view->setLight(0, 90);
  view->viewFromTop();
  QImage img = frame();
  EXPECT_TRUE(near(mean3x3(img, toPixel(-12, 0, 0)), QColor(200, 40, 40), 10));
  EXPECT_TRUE(near(mean3x3(img, toPixel(12, 0, 0)), QColor(40, 200, 40), 10));
  // The light at 30 degrees above the plane: ambient 0.25 + diffuse 0.75 sin 30 = 0.625 of it.
  view->setLight(0, 30);
  img = frame();
  const QColor dim = mean3x3(img, toPixel(12, 0, 0));
  EXPECT_NEAR(dim.green() / 200.0, 0.625, 0.04);
  // A colouring without its texture falls back to height.
  EXPECT_FALSE(view->setColouring(HeightView::Colouring::Relit));
  EXPECT_EQ(view->colouring(), HeightView::Colouring::Height);
}

TEST_F(HeightViewTest, PickReturnsTheHeightInMicrons) {
  // z = 0.1 x + 0.05 y + 2 µm over 64 px at 0.62 µm (facing the oblique camera, which looks
  // toward +y).
  const double pitch = 0.62;
  view->setHeights(planeMap(64, pitch, 0.1, 0.05, 2.0), pitch);
  view->viewFromTop();
  frame();
  auto p = view->pickAt(toWidget(10, -5, 0));
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x_um, 10, 0.5 * pitch);
  EXPECT_NEAR(p->y_um, -5, 0.5 * pitch);
  EXPECT_NEAR(p->height_um, 0.1 * p->x_um + 0.05 * p->y_um + 2.0, 1e-4);
  // In 3D, exaggerated 20x: the screen position of the surface point (10, -5) picks it again.
  view->resetCamera();
  view->setExaggeration(20);
  frame();
  const double h = 0.1 * 10 - 0.05 * 5 + 2.0;
  p = view->pickAt(toWidget(10, -5, 20 * h));
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x_um, 10, pitch);
  EXPECT_NEAR(p->y_um, -5, pitch);
  EXPECT_NEAR(p->height_um, 0.1 * p->x_um + 0.05 * p->y_um + 2.0, 1e-4);
  // A click with the pick tool reports the same through the signal.
  view->setTool(HeightView::Tool::Pick);
  double got = -1;
  QObject::connect(view.get(), &HeightView::picked, [&](double, double, double z) { got = z; });
  QTest::mouseClick(view.get(), Qt::LeftButton, {}, toWidget(10, -5, 20 * h).toPoint());
  EXPECT_NEAR(got, h, 0.1 * 2 * pitch);
  EXPECT_EQ(view->picks().size(), 1u);
  EXPECT_FALSE(view->pickAt(QPointF(2, 2)));  // the background corner
}

TEST_F(HeightViewTest, ProfileOfAStepAcrossTheSurface) {
  view->setHeights(stepMap(128, 1.0f, 6.0f), 0.5);  // x from -32 to 32 µm; the step at x = 0
  view->viewFromTop();
  frame();
  view->setTool(HeightView::Tool::Profile);
  int changes = 0;
  QObject::connect(view.get(), &HeightView::profileChanged, [&] { ++changes; });
  QTest::mousePress(view.get(), Qt::LeftButton, {}, toWidget(-20, 3, 0).toPoint());
  QTest::mouseRelease(view.get(), Qt::LeftButton, {}, toWidget(20, 3, 0).toPoint());
  ASSERT_TRUE(view->hasProfile());
  EXPECT_GE(changes, 1);
  const hf::Profile& p = view->profile();
  EXPECT_NEAR(p.length_um(), 40.0, 1.0);
  ASSERT_GE(p.distance_um.size(), 60u);
  for (size_t i = 0; i < p.distance_um.size(); ++i) {
    const double x = p.xy_um[i].x();
    if (x < -0.6) {
      EXPECT_NEAR(p.height_um[i], 1.0, 1e-5) << "x " << x;
    }
    if (x > 0.6) {
      EXPECT_NEAR(p.height_um[i], 6.0, 1e-5) << "x " << x;
    }
  }
  // The line is drawn on the surface.
  const QImage img = frame();
  const QColor line = mean3x3(img, toPixel(-10, 3, 1.0));
  EXPECT_GT(line.red(), 150);
  EXPECT_GT(line.blue(), 120);
  EXPECT_LT(line.green(), 120);
}

TEST_F(HeightViewTest, TiltRemovalFlattensATiltedPlane) {
  const double pitch = 0.62;
  const cv::Mat tilted = planeMap(200, pitch, 0.03, 0.02, -4.0);  // about 4.5 µm of tilt
  view->setHeights(tilted, pitch);
  EXPECT_GT(hf::rmsAboutMean(view->heights()), 1.0);
  const hf::Plane p = view->removeTilt();
  EXPECT_NEAR(p.a, 0.03, 1e-6);
  EXPECT_LT(hf::rmsAboutMean(view->heights()), 1e-3);
  view->restoreHeights();
  EXPECT_GT(hf::rmsAboutMean(view->heights()), 1.0);
  // Through three picked points.
  EXPECT_THROW(view->removeTiltThroughPicks(), md::InputError);
  view->viewFromTop();
  frame();
  for (auto xy : {std::pair{-40.0, -40.0}, {40.0, -30.0}, {0.0, 45.0}}) {
    const auto pk = view->pickAt(toWidget(xy.first, xy.second, 0));
    ASSERT_TRUE(pk);
    view->addPick(*pk);
  }
  view->removeTiltThroughPicks();
  EXPECT_LT(hf::rmsAboutMean(view->heights()), 1e-3);
}

TEST_F(HeightViewTest, LevelOfDetailWhileTheCameraMoves) {
  view->setInteractiveSize(250);
  view->setHeights(planeMap(1000, 0.62, 0.01, 0.0, 0.0), 0.62);
  EXPECT_EQ(view->drawnGrid(), (std::array<int, 2>{1000, 1000}));
  // Dragging with the rotate tool draws the reduced grid; releasing draws the full map again.
  const QPoint c(200, 150);
  QTest::mousePress(view.get(), Qt::LeftButton, {}, c);
  EXPECT_TRUE(view->interacting());
  EXPECT_EQ(view->drawnGrid(), (std::array<int, 2>{251, 251}));
  EXPECT_GT(md::test::distinctColors(frame()), 20);
  QTest::mouseRelease(view.get(), Qt::LeftButton, {}, c + QPoint(30, 0));
  EXPECT_FALSE(view->interacting());
  EXPECT_EQ(view->drawnGrid(), (std::array<int, 2>{1000, 1000}));
}

TEST_F(HeightViewTest, BadInputIsRefusedAndKeepsTheMap) {
  view->setHeights(stepMap(32, 0, 1), 1.0);
  EXPECT_THROW(view->setHeights(cv::Mat(8, 8, CV_32FC3), 1.0), md::InputError);
  EXPECT_THROW(view->setHeights(stepMap(8, 0, 1), 0.0), md::InputError);
  EXPECT_EQ(view->heights().cols, 32);
  try {
    view->setTexture(HeightView::Colouring::Albedo, cv::Mat(10, 10, CV_32FC3));
    FAIL() << "a texture of another size was accepted";
  } catch (const md::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("10x10"), std::string::npos) << e.what();
  }
  EXPECT_THROW(view->setExaggeration(0), md::InputError);
}

TEST_F(HeightViewTest, PanelShowsACoinLikeRelief) {
  // A coin-like relief of about 3 µm at 0.62 µm/px: a rim, raised letters, a rough field; the
  // letters gold, the field bronze.
  const int n = 256;
  cv::Mat raised(n, n, CV_8UC1, cv::Scalar(0));
  cv::putText(raised, "MD", {38, 170}, cv::FONT_HERSHEY_DUPLEX, 4.0, cv::Scalar(255), 14);
  cv::circle(raised, {n / 2, n / 2}, 120, cv::Scalar(100), 5);  // the rim, lower than the letters
  cv::Mat h;
  raised.convertTo(h, CV_32FC1, 2.5 / 255.0);
  cv::GaussianBlur(h, h, {0, 0}, 2.0);
  cv::Mat rough(n, n, CV_32FC1);
  cv::randn(rough, 0.0, 0.6);
  cv::GaussianBlur(rough, rough, {0, 0}, 4.0);
  h += rough;
  md::widgets::HeightData d;
  d.height_um = h;
  d.pitch_um = 0.62;
  d.albedo = cv::Mat(n, n, CV_32FC3, cv::Scalar(0.35f, 0.22f, 0.12f));
  d.albedo.setTo(cv::Scalar(0.8f, 0.6f, 0.2f), raised > 128);
  d.normals = cv::Mat(n, n, CV_32FC3);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const int cl = std::max(0, c - 1), cr = std::min(n - 1, c + 1), ru = std::max(0, r - 1), rd = std::min(n - 1, r + 1);
      const double gx = (h.at<float>(r, cr) - h.at<float>(r, cl)) / ((cr - cl) * d.pitch_um);
      const double gy = (h.at<float>(ru, c) - h.at<float>(rd, c)) / ((rd - ru) * d.pitch_um);
      const double l = std::sqrt(gx * gx + gy * gy + 1);
      d.normals.at<cv::Vec3f>(r, c) = cv::Vec3f(float(-gx / l), float(-gy / l), float(1 / l));
    }
  md::widgets::HeightPanel panel;
  panel.resize(900, 760);
  panel.setData(d);
  panel.show();
  HeightView* v = panel.view();
  ASSERT_TRUE(waitUntil([&] { return v->framesRendered() > 0; }));
  panel.setExaggeration(12);
  EXPECT_EQ(v->exaggeration(), 12.0);
  v->setProfileLine({-70, -8}, {70, -8});
  EXPECT_GT(panel.profileChart()->seriesPoints(0), 100);
  const QImage img = v->grabFrame();
  EXPECT_GT(md::test::distinctColors(img), 500);
  EXPECT_FALSE(panel.setColouring(HeightView::Colouring::Relit));  // no relit image given
  EXPECT_EQ(v->colouring(), HeightView::Colouring::Height);
  const QString dump = qEnvironmentVariable("MICRODOME_TEST_DUMP");
  if (!dump.isEmpty()) {
    QTest::qWait(200);
    panel.grab().save(dump + QStringLiteral("/height-view.png"));
    EXPECT_TRUE(panel.setColouring(HeightView::Colouring::Albedo));
    QTest::qWait(200);
    panel.grab().save(dump + QStringLiteral("/height-view-albedo.png"));
  }
}

TEST_F(HeightViewTest, PanelButtonsRemoveTheTiltAndReportIt) {
  md::widgets::HeightPanel panel;
  md::widgets::HeightData d;
  d.height_um = planeMap(120, 0.62, 0.04, -0.02, 1.0);
  d.pitch_um = 0.62;
  panel.setData(d);
  panel.resize(700, 600);
  panel.show();
  ASSERT_TRUE(waitUntil([&] { return panel.view()->framesRendered() > 0; }));
  QPushButton *tilt = nullptr, *tilt3 = nullptr;
  for (auto* b : panel.findChildren<QPushButton*>()) {
    if (b->text() == QStringLiteral("Remove tilt")) tilt = b;
    if (b->text() == QStringLiteral("Tilt through 3 picks")) tilt3 = b;
  }
  ASSERT_TRUE(tilt && tilt3);
  EXPECT_FALSE(tilt3->isEnabled()) << "no picks yet";
  QTest::mouseClick(tilt, Qt::LeftButton);
  EXPECT_LT(hf::rmsAboutMean(panel.view()->heights()), 1e-3);
  EXPECT_TRUE(panel.readout().contains(QStringLiteral("rms now"))) << panel.readout().toStdString();
  for (int k = 0; k < 3; ++k) panel.view()->addPick({double(k * 10), double(k * k), 0.5 * k});
  EXPECT_TRUE(tilt3->isEnabled());
  EXPECT_TRUE(panel.readout().contains(QStringLiteral("height"))) << panel.readout().toStdString();
}

}  // namespace
