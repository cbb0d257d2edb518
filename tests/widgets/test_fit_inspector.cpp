// The Fit Inspector on a real fitted session (simulated coin, 32 x 32 px, 60 point lights, fitted
// with K = 2): the bases' table and NDF chart, a pixel inspected on the worker thread and plotted,
// the latest of several requests winning, a pixel outside the maps refused, a session without a
// fit explained, a widget closed while it loads, the weight map of a double-clicked basis and a
// relit picture handed out.
#include <QSignalSpy>
#include <QTabWidget>
#include <QTableWidget>
#include <QTemporaryDir>
#include <vtkAxis.h>
#include <vtkChartXY.h>

#include "core/evaluation/pixel_inspection.hpp"
#include "core/relight/render.hpp"
#include "core/session/session.hpp"
#include "core/sim/simulate.hpp"
#include "core/svbrdf/fit.hpp"
#include "widgets/fitview/chart_view.hpp"
#include "widgets/fitview/fit_inspector.hpp"
#include "widgets/gui_test_util.hpp"

using md::test::waitUntil;
using md::widgets::FitInspector;
namespace fs = std::filesystem;

namespace {

// One simulated session, fitted, and an unfitted copy of it (built once per test process).
struct Sessions {
  QTemporaryDir tmp;
  QString fitted, unfitted;
  Sessions() {
    fitted = tmp.filePath(QStringLiteral("fitted"));
    unfitted = tmp.filePath(QStringLiteral("unfitted"));
    md::sim::SimOptions so;
    so.plan.sh_patterns = false;
    so.point_lights = 60;
    md::sim::simulateSession(fitted.toStdString(), "coin", 32, 3, so);
    fs::copy(fitted.toStdString(), unfitted.toStdString(), fs::copy_options::recursive);
    md::Session s = md::Session::open(fitted.toStdString());
    md::svbrdf::FitOptions fo;
    fo.K = 2;
    fo.max_iterations = 1;
    md::svbrdf::fitSession(s, fo);
    // K was set here, so fit.json has no K sweep: the record of one (as an automatic K writes it)
    // is added for the Convergence tab: the CV curve is lowest at K = 1, and the small-material
    // check added the second basis (K = 2); the sweep itself is tested in tests/svbrdf.
    md::Json fj = s.readResultJson("svbrdf/fit");
    fj["k_selection"] = md::Json::array({{{"K", 1}, {"cv_error", 1.1e4}, {"start", "k-means"}},
                                         {{"K", 2}, {"cv_error", 1.2e4}, {"start", "k-means"}},
                                         {{"K", 3}, {"cv_error", 3.0e4}, {"start", "split of K-1"}}});
    fj["k_small_materials"] = md::Json::array({{{"K", 2}, {"share", 0.04}, {"error_before", 0.35},
                                                {"error_after", 0.12}, {"cv_before", 1.1e4}, {"cv_after", 1.2e4},
                                                {"accepted", true}}});
    s.writeResultJson("svbrdf/fit", fj);
  }
};

Sessions& sessions() {
  static Sessions s;
  return s;
}

class FitInspectorTest : public md::test::GuiTest {};

TEST_F(FitInspectorTest, ShowsTheBasesAndInspectsAPixel) {
  const QString dir = sessions().fitted;
  FitInspector w;
  w.resize(700, 700);
  w.show();
  EXPECT_TRUE(w.statusText().contains(QStringLiteral("Open a session")));
  QSignalSpy loaded(&w, &FitInspector::fitLoaded);
  w.setSession(dir);
  ASSERT_TRUE(waitUntil([&] { return loaded.count() == 1; }, 30000)) << w.statusText().toStdString();
  EXPECT_EQ(loaded.at(0).at(0).toInt(), 2);
  ASSERT_TRUE(w.hasFit());
  EXPECT_EQ(w.basisCount(), 2);
  EXPECT_TRUE(w.statusText().contains(QStringLiteral("60 point lights (6 held out)"))) << w.statusText().toStdString();
  EXPECT_TRUE(w.statusText().contains(QStringLiteral("1 iteration"))) << w.statusText().toStdString();
  // one row per basis; the dominance shares cover the field
  ASSERT_EQ(w.basisTable()->rowCount(), 2);
  double share = 0;
  for (int k = 0; k < 2; ++k) share += w.basisTable()->item(k, 5)->text().remove(QStringLiteral(" %")).toDouble();
  EXPECT_NEAR(share, 100.0, 0.15);
  // one NDF curve of 90 bins per basis (the fitted NDFs are positive at every bin on a log axis)
  ASSERT_EQ(w.ndfChart()->seriesCount(), 2);
  EXPECT_GT(w.ndfChart()->seriesPoints(0), 30);
  ASSERT_TRUE(waitUntil([&] { return w.ndfChart()->framesRendered() > 0; }));
  EXPECT_GT(md::test::distinctColors(w.ndfChart()->grabFrame()), 20) << "the NDF chart is blank";

  // Convergence: the kept iteration's three errors, and the K sweep with cross-validation's K and
  // the fit's K (from the small-material check) marked
  ASSERT_EQ(w.iterationChart()->seriesCount(), 3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(w.iterationChart()->seriesPoints(i), 1) << i;
  ASSERT_EQ(w.kChart()->seriesCount(), 3);
  EXPECT_EQ(w.kChart()->seriesPoints(0), 3);
  EXPECT_EQ(w.kChart()->seriesPoints(1), 1);
  EXPECT_EQ(w.kChart()->seriesPoints(2), 1);
  // the caption says where the curve is lowest and that the small-material check gave K = 2
  const QString conv = w.convergenceText();
  EXPECT_TRUE(conv.contains(QStringLiteral("lowest at K = 1"))) << conv.toStdString();
  EXPECT_TRUE(conv.contains(QStringLiteral("cross-validation chose K = 1"))) << conv.toStdString();
  EXPECT_TRUE(conv.contains(QStringLiteral("small-material check added 1 basis"))) << conv.toStdString();
  EXPECT_TRUE(conv.contains(QStringLiteral("K = 2 for a material on ") + w.locale().toString(4.0, 'f', 1) +
                            QStringLiteral(" % of the pixels"))) << conv.toStdString();
  EXPECT_FALSE(conv.contains(QStringLiteral("K = 2 chosen by cross-validation"))) << conv.toStdString();
  // room above the highest point for the legend, integer ticks with half a step to spare
  EXPECT_GT(w.kChart()->chart()->GetAxis(vtkAxis::LEFT)->GetMaximum(), 3.0e4 + 0.3 * (3.0e4 - 1.1e4));
  EXPECT_DOUBLE_EQ(w.kChart()->chart()->GetAxis(vtkAxis::BOTTOM)->GetMinimum(), 0.5);
  EXPECT_DOUBLE_EQ(w.kChart()->chart()->GetAxis(vtkAxis::BOTTOM)->GetMaximum(), 3.5);

  QSignalSpy inspected(&w, &FitInspector::pixelInspected);
  w.inspectPixel(5, 6);
  ASSERT_TRUE(waitUntil([&] { return inspected.count() == 1 && !w.isBusy(); }, 20000))
      << inspected.count() << " " << w.isBusy() << " " << w.pixelText().toStdString();
  ASSERT_NE(w.inspection(), nullptr);
  EXPECT_EQ(w.inspection()->x, 5);
  EXPECT_EQ(w.inspection()->y, 6);
  EXPECT_EQ(w.tabs()->currentIndex(), 1);
  EXPECT_TRUE(w.pixelText().startsWith(QStringLiteral("Pixel (5, 6)"))) << w.pixelText().toStdString();
  EXPECT_TRUE(w.pixelText().contains(QStringLiteral("Ground truth: "))) << w.pixelText().toStdString();
  // the same record as the core's own inspector
  const md::Session s = md::Session::open(dir.toStdString(), md::Session::Mode::ReadOnly);
  const md::eval::PixelInspection ref = md::eval::PixelInspector(s).inspect(5, 6);
  ASSERT_EQ(w.inspection()->lights.size(), ref.lights.size());
  for (size_t i = 0; i < ref.lights.size(); ++i) {
    EXPECT_EQ(w.inspection()->lights[i].observed, ref.lights[i].observed);
    EXPECT_EQ(w.inspection()->lights[i].predicted, ref.lights[i].predicted);
  }
  // the chart: predicted, training, held-out and left-out observations, every light once
  ASSERT_EQ(w.pixelChart()->seriesCount(), 4);
  int positive = 0, positivePred = 0;
  for (const auto& ob : ref.lights) {
    const double y = 0.2126 * ob.observed.x() + 0.7152 * ob.observed.y() + 0.0722 * ob.observed.z();
    const double yp = 0.2126 * ob.predicted.x() + 0.7152 * ob.predicted.y() + 0.0722 * ob.predicted.z();
    positive += std::isfinite(y) && y > 0;
    positivePred += yp > 0;
  }
  EXPECT_EQ(w.pixelChart()->seriesPoints(0), positivePred);
  EXPECT_EQ(w.pixelChart()->seriesPoints(1) + w.pixelChart()->seriesPoints(2) + w.pixelChart()->seriesPoints(3), positive);
  EXPECT_GT(w.pixelChart()->seriesPoints(2), 0);  // held-out lights are drawn apart
  // another axis keeps the points
  w.setAxis(FitInspector::Axis::ThetaD);
  EXPECT_EQ(w.pixelChart()->seriesPoints(0), positivePred);
  ASSERT_TRUE(waitUntil([&] { return w.pixelChart()->framesRendered() > 0; }));
  EXPECT_GT(md::test::distinctColors(w.pixelChart()->grabFrame()), 20) << "the pixel chart is blank";

  // several requests while one runs: the last one wins
  w.inspectPixel(1, 1);
  w.inspectPixel(2, 2);
  w.inspectPixel(30, 31);
  ASSERT_TRUE(waitUntil([&] { return !w.isBusy(); }, 20000));
  EXPECT_EQ(w.inspection()->x, 30);
  EXPECT_EQ(w.inspection()->y, 31);

  // outside the maps: refused, the last inspection kept
  QSignalSpy failed(&w, &FitInspector::inspectionFailed);
  w.inspectPixel(32, 0);
  ASSERT_TRUE(waitUntil([&] { return failed.count() == 1 && !w.isBusy(); }, 20000));
  EXPECT_TRUE(failed.at(0).at(0).toString().contains(QStringLiteral("outside"))) << failed.at(0).at(0).toString().toStdString();
  EXPECT_EQ(w.inspection()->x, 30);

  // a double-clicked basis hands out its weight map
  QSignalSpy map(&w, &FitInspector::mapRequested);
  emit w.basisTable()->cellDoubleClicked(1, 0);
  ASSERT_EQ(map.count(), 1);
  const cv::Mat m = map.at(0).at(0).value<cv::Mat>();
  const md::svbrdf::Svbrdf fit = md::svbrdf::loadSvbrdf(s);
  ASSERT_EQ(m.size(), cv::Size(32, 32));
  EXPECT_EQ(m.at<float>(6, 5), fit.weights.ptr<float>(6)[5 * 2 + 1]);

  // relit under a distant light from azimuth 90, elevation 30: the core's rendering, handed out
  w.relight(90.0, 30.0);
  ASSERT_TRUE(waitUntil([&] { return map.count() == 2 && !w.isBusy(); }, 20000));
  const cv::Mat img = map.at(1).at(0).value<cv::Mat>();
  EXPECT_TRUE(map.at(1).at(1).toString().contains(QStringLiteral("azimuth 90.0"))) << map.at(1).at(1).toString().toStdString();
  ASSERT_EQ(img.type(), CV_32FC3);
  md::relight::RenderLight light;
  light.kind = md::relight::RenderLight::Kind::Directional;
  light.direction = Eigen::Vector3d(0.0, std::cos(M_PI / 6), 0.5);
  const cv::Mat relit = md::relight::render(fit, s.rig(), light);
  EXPECT_LT(cv::norm(img, relit, cv::NORM_INF), 1e-4 * cv::norm(relit, cv::NORM_INF));
  EXPECT_GT(cv::norm(relit, cv::NORM_INF), 0.0);
}

TEST_F(FitInspectorTest, ASessionWithoutAFitIsExplained) {
  {
    // closed while its load runs: the worker finishes on its own and nothing waits or crashes
    FitInspector gone;
    gone.setSession(sessions().fitted);
    EXPECT_TRUE(gone.isBusy());
  }
  waitUntil([] { return false; }, 300);
  FitInspector w;
  w.show();
  QSignalSpy failed(&w, &FitInspector::loadFailed);
  w.setSession(sessions().unfitted);
  ASSERT_TRUE(waitUntil([&] { return !w.isBusy(); }, 20000));
  EXPECT_FALSE(w.hasFit());
  EXPECT_EQ(failed.count(), 0);
  EXPECT_TRUE(w.statusText().contains(QStringLiteral("no SVBRDF fit yet"))) << w.statusText().toStdString();
  // the studio's way to fit, not the command line's
  EXPECT_TRUE(w.statusText().contains(QStringLiteral("Process ▸ Fit SVBRDF"))) << w.statusText().toStdString();
  EXPECT_FALSE(w.statusText().contains(QStringLiteral("microdome fit"))) << w.statusText().toStdString();
  w.inspectPixel(1, 1);  // nothing to inspect: ignored
  EXPECT_FALSE(w.isBusy());
  EXPECT_EQ(w.inspection(), nullptr);
  // a folder that is no session: a load failure that names it
  w.setSession(sessions().tmp.filePath(QStringLiteral("nothing-here")));
  ASSERT_TRUE(waitUntil([&] { return failed.count() == 1 && !w.isBusy(); }, 20000));
  EXPECT_TRUE(w.statusText().contains(QStringLiteral("could not be loaded"))) << w.statusText().toStdString();
}

}  // namespace
