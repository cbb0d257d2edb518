// The basis BRDF views under Xvfb: the lobe is drawn (and leans toward the mirror side of the
// light), the slice chart and the theta_h - theta_d image carry the basis' values, and the panel
// shows two bases side by side (screenshot for the user guide with MICRODOME_TEST_DUMP=DIR).
#include <QTest>
#include <vtkCamera.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include "widgets/brdfview/brdf_view.hpp"
#include "widgets/fitview/chart_view.hpp"
#include "widgets/gui_test_util.hpp"

using md::test::waitUntil;
using md::widgets::BasisLobeView;

namespace {

class BrdfViewTest : public md::test::GuiTest {};

// Non-background pixels right (x > centre) and left of the view's centre column.
std::pair<int, int> lobePixels(const QImage& img, const QColor& bg) {
  int left = 0, right = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width() * 4 / 5; ++x) {  // leave out the scalar bar
      const QColor c = img.pixelColor(x, y);
      if (std::abs(c.red() - bg.red()) + std::abs(c.green() - bg.green()) + std::abs(c.blue() - bg.blue()) < 40) continue;
      (x < img.width() * 2 / 5 ? left : right)++;
    }
  return {left, right};
}

TEST_F(BrdfViewTest, GlossyLobeLeansAwayFromTheLight) {
  BasisLobeView v;
  v.resize(400, 320);
  v.show();
  ASSERT_TRUE(waitUntil([&] { return v.framesRendered() > 0; }));
  // Seen from -y: light from -x (phi 180) at 50 degrees, so the mirror lobe points to +x (right).
  v.setBasis(md::svbrdf::makeBeckmannBasis({0.02, 0.02, 0.02}, 1.0, 0.1));
  v.setIncident(50, 180);
  vtkCamera* cam = v.renderer()->GetActiveCamera();
  cam->SetFocalPoint(0, 0, 0.4);
  cam->SetPosition(0, -4, 0.4);
  cam->SetViewUp(0, 0, 1);
  v.renderer()->ResetCameraClippingRange();
  const QImage img = v.grabFrame();
  const QColor bg = QColor::fromRgbF(0.10f, 0.11f, 0.13f);
  const auto [left, right] = lobePixels(img, bg);
  EXPECT_GT(right, 500) << "the lobe is not drawn";
  EXPECT_GT(right, 2 * left) << "the lobe should lean to the mirror side";
  EXPECT_NEAR(std::acos(v.lobe().maxDirection.dot(md::widgets::brdfplot::direction(50, 0))) * 180 / M_PI, 0, 3);
  // The peak's colour is the top of the scale.
  EXPECT_EQ(v.colourForValue(v.lobe().maxValue), QColor::fromRgbF(1, 0, 0));
}

TEST_F(BrdfViewTest, PanelShowsTwoBasesSideBySide) {
  std::vector<md::svbrdf::Basis> bases{md::svbrdf::makeBeckmannBasis({0.6, 0.45, 0.1}, 0.05, 0.45),
                                       md::svbrdf::makeBeckmannBasis({0.03, 0.03, 0.03}, 1.2, 0.08)};
  bases[0].name = "rough gold";
  bases[1].name = "polished steel";
  md::widgets::BrdfPanel panel;
  panel.resize(1000, 820);
  panel.setBases(bases);
  panel.show();
  ASSERT_TRUE(waitUntil([&] { return panel.column(1)->lobeView()->framesRendered() > 0; }));
  EXPECT_EQ(panel.column(0)->shownBasis(), 0);
  EXPECT_EQ(panel.column(1)->shownBasis(), 1);
  // Each column's slice has the figure's 161 points; the glossy basis peaks far higher.
  EXPECT_EQ(panel.column(0)->sliceChart()->seriesPoints(0), 161);
  EXPECT_EQ(panel.column(1)->sliceChart()->seriesPoints(0), 161);
  EXPECT_GT(panel.column(1)->lobeView()->lobe().maxValue, 10 * panel.column(0)->lobeView()->lobe().maxValue);
  // The theta_h - theta_d images differ and carry the model's values.
  const cv::Mat a = panel.column(0)->thetaImage()->values(), b = panel.column(1)->thetaImage()->values();
  EXPECT_GT(cv::norm(a - b), 1.0);
  EXPECT_GT(md::test::distinctColors(panel.column(1)->thetaImage()->image()), 50);
  // Moving the light moves both lobes.
  panel.setIncident(20, 90);
  EXPECT_NEAR(panel.column(1)->lobeView()->incident().z(), std::cos(20 * M_PI / 180), 1e-12);
  const QString dump = qEnvironmentVariable("MICRODOME_TEST_DUMP");
  if (!dump.isEmpty()) {
    panel.setIncident(45, 180);
    QTest::qWait(300);
    panel.grab().save(dump + QStringLiteral("/brdf-views.png"));
  }
}

}  // namespace
