// The Relight view: it renders a fit, a drag over the image moves the light and changes the picture,
// the modes change it, a snapshot writes the PNG shown, and a PTM written by core/export opens.
// `MICRODOME_RELIGHT_VIEW_SHOT=FILE` writes a picture of the view on the simulated coin in specular
// enhancement (docs/images/relight-view.png).
#include <gtest/gtest.h>

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <cmath>
#include <cstdlib>

#include "core/export/ptm.hpp"
#include "core/image/exr_io.hpp"
#include "core/sim/sample.hpp"
#include "widgets/gui_test_util.hpp"
#include "widgets/relightview/relight_view.hpp"

using namespace md;
using md::widgets::RelightCanvas;
using md::widgets::RelightView;

namespace {

svbrdf::Svbrdf bumpyFit(int n) {
  svbrdf::Svbrdf s;
  s.bases.push_back(svbrdf::makeBeckmannBasis({0.4, 0.3, 0.2}, 0.6, 0.1));
  s.bases.push_back(svbrdf::makeBeckmannBasis({0.1, 0.3, 0.5}, 0.2, 0.3));
  s.weights.create(n, n, CV_32FC2);
  s.normals.create(n, n, CV_32FC3);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const float a = c < n / 2 ? 1.0f : 0.2f;
      s.weights.at<cv::Vec2f>(r, c) = cv::Vec2f(a, 1 - a);
      const double p = 0.5 * std::sin(0.3 * c), q = 0.4 * std::cos(0.25 * r), len = std::sqrt(p * p + q * q + 1);
      s.normals.at<cv::Vec3f>(r, c) = cv::Vec3f(float(-p / len), float(-q / len), float(1 / len));
    }
  return s;
}

Rig gridOf(int n) {
  Rig g;
  g.camera.width = g.camera.height = n;
  g.camera.pixel_pitch_um = 2.0;
  return g;
}

double meanAbsDiff(const QImage& a, const QImage& b) {
  if (a.size() != b.size()) return 1e9;
  double s = 0;
  const QImage x = a.convertToFormat(QImage::Format_RGB888), y = b.convertToFormat(QImage::Format_RGB888);
  for (int r = 0; r < x.height(); ++r)
    for (int c = 0; c < x.width() * 3; ++c) s += std::abs(int(x.constScanLine(r)[c]) - int(y.constScanLine(r)[c]));
  return s / (x.width() * x.height() * 3.0);
}

bool nextFrame(RelightView& v) {
  const int before = v.framesShown();
  return test::waitUntil([&] { return v.framesShown() > before; }, 8000);
}

class RelightViewTest : public test::GuiTest {};

}  // namespace

TEST_F(RelightViewTest, RendersDragsEnhancesAndSnapshots) {
  RelightView view;
  view.resize(700, 500);
  view.show();
  view.setSvbrdf(bumpyFit(128), gridOf(128));
  ASSERT_TRUE(nextFrame(view));
  const QImage first = view.image();
  ASSERT_EQ(first.size(), QSize(128, 128));
  QImage black(128, 128, QImage::Format_RGB888);
  black.fill(Qt::black);
  EXPECT_GT(meanAbsDiff(first, black), 10.0);  // lit, not black

  // a drag across the image: press left of the centre, move, release right of it
  auto* canvas = view.findChild<RelightCanvas*>();
  ASSERT_NE(canvas, nullptr);
  const QRectF ir = canvas->imageRect();
  const Eigen::Vector3d l0 = view.light();
  QTest::mousePress(canvas, Qt::LeftButton, {}, QPoint(int(ir.center().x() - ir.width() * 0.3), int(ir.center().y())));
  QMouseEvent move(QEvent::MouseMove, QPointF(ir.center().x(), ir.center().y() - ir.height() * 0.2),
                   canvas->mapToGlobal(QPointF(ir.center().x(), ir.center().y() - ir.height() * 0.2)), Qt::NoButton,
                   Qt::LeftButton, Qt::NoModifier);
  QCoreApplication::sendEvent(canvas, &move);
  QTest::mouseRelease(canvas, Qt::LeftButton, {}, QPoint(int(ir.center().x() + ir.width() * 0.35), int(ir.center().y())));
  const Eigen::Vector3d l1 = view.light();
  EXPECT_NEAR(l1.x(), 0.35 * 2, 0.03);  // the image's half width is the horizon
  EXPECT_NEAR(l1.y(), 0.0, 0.03);
  EXPECT_GT((l1 - l0).norm(), 0.3);
  ASSERT_TRUE(test::waitUntil([&] { return view.light() == l1 && view.framesShown() >= 2 && meanAbsDiff(view.image(), first) > 2.0; }));
  // the final frame (after release) is at full resolution
  ASSERT_TRUE(test::waitUntil([&] { return view.image().size() == QSize(128, 128); }));
  const QImage moved = view.image();
  EXPECT_GT(meanAbsDiff(moved, first), 2.0);

  // specular enhancement and diffuse gain change the picture
  view.setMode(RelightView::Mode::SpecularEnhancement);
  ASSERT_TRUE(test::waitUntil([&] { return meanAbsDiff(view.image(), moved) > 1.0; }));
  view.setMode(RelightView::Mode::DiffuseGain);
  ASSERT_TRUE(nextFrame(view));
  ASSERT_TRUE(test::waitUntil([&] { return meanAbsDiff(view.image(), moved) > 1.0; }));

  // one stop more exposure brightens the picture; a near point light changes it
  view.setMode(RelightView::Mode::Relit);
  ASSERT_TRUE(test::waitUntil([&] { return meanAbsDiff(view.image(), moved) < 0.5; }));
  auto* exposure = view.findChild<QDoubleSpinBox*>(QStringLiteral("relightExposure"));
  ASSERT_NE(exposure, nullptr);
  exposure->setValue(1.0);
  ASSERT_TRUE(nextFrame(view));
  auto meanLevel = [](const QImage& img) {
    double s = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) s += qGray(img.pixel(x, y));
    return s / (img.width() * img.height());
  };
  EXPECT_GT(meanLevel(view.image()), meanLevel(moved) * 1.15);
  const QImage brighter = view.image();
  auto* distance = view.findChild<QDoubleSpinBox*>(QStringLiteral("relightDistance"));
  distance->setValue(0.5);  // 0.5 mm over a 0.26 mm field
  view.setLightKind(RelightView::LightKind::Point);
  ASSERT_TRUE(test::waitUntil([&] { return meanAbsDiff(view.image(), brighter) > 1.0; }));

  // the snapshot is the picture shown
  QTemporaryDir tmp;
  const QString png = tmp.filePath(QStringLiteral("snap.png"));
  ASSERT_TRUE(view.saveSnapshot(png));
  QImage back(png);
  ASSERT_FALSE(back.isNull());
  EXPECT_LT(meanAbsDiff(back, view.image()), 0.01);
}

TEST_F(RelightViewTest, OpensAPtmMadeByTheExporterAndRelightsIt) {
  const int n = 48;
  rti::Ptm ptm = rti::fitLrgbPtm(bumpyFit(n), gridOf(n), rti::hemisphereLights(24));
  QTemporaryDir tmp;
  const QString path = tmp.filePath(QStringLiteral("fit.ptm"));
  rti::writePtm(path.toStdString(), ptm);
  RelightView view;
  view.resize(500, 400);
  view.show();
  view.openRti(path);
  ASSERT_TRUE(nextFrame(view));
  EXPECT_TRUE(view.showsRti());
  EXPECT_EQ(view.image().size(), QSize(n, n));
  const QImage a = view.image();
  view.setLight(Eigen::Vector3d(-0.7, 0.2, 0.68).normalized());
  ASSERT_TRUE(nextFrame(view));
  EXPECT_GT(meanAbsDiff(view.image(), a), 2.0);
  // a file that is not an RTI says so
  const QString bad = tmp.filePath(QStringLiteral("bad.ptm"));
  QFile f(bad);
  ASSERT_TRUE(f.open(QIODevice::WriteOnly));
  f.write("not a ptm\n");
  f.close();
  QSignalSpy failed(&view, &RelightView::loadFailed);
  view.openRti(bad);
  ASSERT_TRUE(failed.wait(5000));
  EXPECT_TRUE(failed.front().front().toString().contains(QStringLiteral("bad.ptm")));
}

TEST_F(RelightViewTest, AnEnvironmentMapLightsTheFit) {
  RelightView view;
  view.resize(500, 400);
  view.show();
  view.setSvbrdf(bumpyFit(32), gridOf(32));
  ASSERT_TRUE(nextFrame(view));
  const QImage directional = view.image();
  // a sky brighter toward +x: the slopes facing +x come out brighter than those facing -x
  cv::Mat sky(32, 64, CV_32FC3);
  for (int r = 0; r < sky.rows; ++r)
    for (int c = 0; c < sky.cols; ++c) {
      const double phi = 2 * 3.14159265358979 * (c + 0.5) / sky.cols;
      const float v = float(0.2 + std::max(0.0, std::cos(phi)));
      sky.at<cv::Vec3f>(r, c) = cv::Vec3f(v, v, v);
    }
  QTemporaryDir tmp;
  const QString exr = tmp.filePath(QStringLiteral("sky.exr"));
  md::writeExr(exr.toStdString(), sky);
  view.openEnvironmentMap(exr);
  ASSERT_TRUE(test::waitUntil([&] { return meanAbsDiff(view.image(), directional) > 1.0; }, 8000));
  EXPECT_EQ(view.findChild<QComboBox*>(QStringLiteral("relightLightKind"))->currentIndex(), int(RelightView::LightKind::Environment));
  // normals n = (-p, -q, 1), p = 0.5 sin(0.3 c): column 5 leans toward -x (p = 0.50), column 15
  // toward +x (p = -0.49); both are of basis 0 (columns < 16)
  const QImage img = view.image();
  double minusX = 0, plusX = 0;
  for (int r = 0; r < 32; ++r) {
    minusX += qGray(img.pixel(5, r));
    plusX += qGray(img.pixel(15, r));
  }
  EXPECT_GT(plusX, minusX * 1.1);
}

TEST_F(RelightViewTest, SpecularEnhancementRaisesTheContrastOfACoin) {
  // the simulated coin's relief, metal where its material is the first, a matte varnish elsewhere
  const int n = 160;
  const sim::Sample coin = sim::makeSample("coin", n, 7);
  svbrdf::Svbrdf fit;
  fit.bases.push_back(svbrdf::makeBeckmannBasis({0.35, 0.25, 0.12}, 0.5, 0.2, {1.0, 0.85, 0.6}));
  fit.bases.push_back(svbrdf::makeBeckmannBasis({0.3, 0.3, 0.28}, 0.05, 0.4));
  fit.normals = coin.normals()(coin.field()).clone();
  const cv::Mat mat = coin.material_id(coin.field());
  fit.weights.create(n, n, CV_32FC2);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) fit.weights.at<cv::Vec2f>(r, c) = mat.at<uchar>(r, c) == 0 ? cv::Vec2f(1, 0) : cv::Vec2f(0, 1);
  Rig g = gridOf(n);
  g.camera.pixel_pitch_um = coin.spec.pixel_pitch_um;
  RelightView view;
  view.resize(760, 520);
  view.show();
  view.setSvbrdf(fit, g);
  ASSERT_TRUE(nextFrame(view));
  view.setLight(Eigen::Vector3d(-0.8, 0.35, 0.49).normalized());  // a raking light, 29 degrees up
  ASSERT_TRUE(nextFrame(view));
  auto contrast = [](const QImage& img) {
    double s = 0, s2 = 0;
    const int N = img.width() * img.height();
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) {
        const double v = qGray(img.pixel(x, y));
        s += v;
        s2 += v * v;
      }
    const double m = s / N;
    return std::sqrt(std::max(0.0, s2 / N - m * m)) / std::max(1.0, m);
  };
  const QImage relit = view.image();
  view.setMode(RelightView::Mode::SpecularEnhancement);
  ASSERT_TRUE(test::waitUntil([&] { return meanAbsDiff(view.image(), relit) > 1.0; }));
  EXPECT_GT(contrast(view.image()), 1.2 * contrast(relit));
  if (const char* shot = std::getenv("MICRODOME_RELIGHT_VIEW_SHOT")) {
    QCoreApplication::processEvents();
    EXPECT_TRUE(view.grab().save(QString::fromLocal8Bit(shot)));
  }
}

TEST_F(RelightViewTest, AnEditedFitKeepsTheExposureSoTheEditShows) {
  RelightView view;
  view.resize(500, 400);
  view.show();
  svbrdf::Svbrdf fit = bumpyFit(48);
  view.setSvbrdf(fit, gridOf(48));
  ASSERT_TRUE(nextFrame(view));
  const QImage before = view.image();
  for (auto& b : fit.bases) {  // a material half as bright: the picture darkens (auto exposure would hide it)
    b.diffuse_rgb *= 0.5;
    b.specular *= 0.5;
  }
  view.setSvbrdf(fit, gridOf(48));
  ASSERT_TRUE(nextFrame(view));
  auto mean = [](const QImage& img) {
    double s = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) s += qGray(img.pixel(x, y));
    return s / (img.width() * img.height());
  };
  EXPECT_LT(mean(view.image()), 0.9 * mean(before));
}
