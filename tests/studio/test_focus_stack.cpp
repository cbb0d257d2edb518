// The studio's Focus Stack window (File ▸ Open Focus Stack…) on a synthetic stack: nine slices of a
// texture whose in-focus Z grows from -20 µm at the left edge to 20 µm at the right (each slice
// blurred by 0.25 px per µm away from it), with the truth beside them as a simulated stack has it.
// The stack fuses on a worker (the window answers while it runs), the fused image and the depth map
// are shown and agree with the truth, a click on the fused image gives that pixel's focus curve
// peaking at the slice nearest its true Z, and a folder without a stack is refused with the reason.
// `MICRODOME_FOCUS_STACK_SHOT=FILE` writes a picture of the window (docs/images/focus-stack.png);
// `MICRODOME_FOCUS_STACK_DIR=DIR` takes that stack for the picture instead.
#include <QAction>
#include <QCheckBox>
#include <QMenu>
#include <QLabel>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "app/studio/focus_stack_dialog.hpp"
#include "app/studio/main_window.hpp"
#include "core/focus/stack_file.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "focus/focus_test_util.hpp"
#include "widgets/fitview/chart_view.hpp"
#include "widgets/gui_test_util.hpp"
#include "widgets/imageview/image_view.hpp"

using md::studio::FocusStackDialog;
using md::studio::MainWindow;
using md::studio::StudioOptions;
using md::test::waitUntil;
namespace fs = std::filesystem;

namespace {

constexpr int kW = 160, kH = 96;
const std::vector<double> kZ{-20, -15, -10, -5, 0, 5, 10, 15, 20};
double trueZ(int col) { return -20.0 + 40.0 * col / (kW - 1); }

// Writes the stack (16-bit PNG slices, stack.json, truth/) into `dir`; returns the sharp image in codes.
cv::Mat writeStack(const fs::path& dir) {
  const cv::Mat sharp = md::test::texture(kW, kH, 7) * 65535.0;
  std::vector<cv::Mat> levels;  // blurred copies at sigma 0, 0.25, ... 10 px
  for (int i = 0; i <= 40; ++i) levels.push_back(md::test::blurred(sharp, 0.25 * i));
  md::focus::StackFile sf;
  fs::create_directories(dir / "frames");
  fs::create_directories(dir / "truth");
  for (size_t k = 0; k < kZ.size(); ++k) {
    cv::Mat slice(kH, kW, CV_32FC3);
    for (int c = 0; c < kW; ++c) {
      const int l = std::min(40, int(std::lround(std::abs(kZ[k] - trueZ(c)))));  // 0.25 px per um
      levels[size_t(l)].col(c).copyTo(slice.col(c));
    }
    cv::Mat u16;
    slice.convertTo(u16, CV_16UC3);
    const std::string name = "frames/slice_" + std::to_string(k) + ".png";
    md::writePng16(dir / name, u16);
    sf.frames.push_back({name, kZ[k]});
  }
  cv::Mat fz(kH, kW, CV_32F);
  for (int c = 0; c < kW; ++c) fz.col(c).setTo(trueZ(c));
  md::ExrWriteOptions eo;
  eo.half = false;
  md::writeExr(dir / "truth/all_in_focus.exr", sharp, eo);
  md::writeExr(dir / "truth/focus_z_um.exr", fz, eo);
  sf.truth_all_in_focus = "truth/all_in_focus.exr";
  sf.truth_focus_z = "truth/focus_z_um.exr";
  sf.step_um = 5;
  sf.depth_of_field_um = 4;
  sf.white_level_dn = 65535;
  sf.save(dir);
  return sharp;
}

class FocusStackTest : public md::test::GuiTest {
protected:
  void SetUp() override {
    GuiTest::SetUp();
    if (IsSkipped()) return;
    ASSERT_TRUE(tmp.isValid());
    options.settings_file = tmp.filePath(QStringLiteral("studio.ini"));
    options.ask_resume_capture = false;
  }
  QTemporaryDir tmp;
  StudioOptions options;
};

}  // namespace

TEST_F(FocusStackTest, FusesOnAWorkerShowsDepthAndAPixelsFocusCurve) {
  const fs::path dir = fs::path(tmp.path().toStdString()) / "stack";
  const cv::Mat sharp = writeStack(dir);
  MainWindow w(options);
  w.show();
  QAction* act = w.findChild<QAction*>(QStringLiteral("openFocusStackAction"));
  ASSERT_NE(act, nullptr);
  EXPECT_TRUE(w.fileMenu()->actions().contains(act));

  FocusStackDialog* d = w.showFocusStack(QString::fromStdString(dir.string()));
  ASSERT_NE(d, nullptr);
  EXPECT_TRUE(d->isVisible());
  QSignalSpy fused(d, &FocusStackDialog::fused);
  QSignalSpy curve(d, &FocusStackDialog::curveReady);
  // Asynchronous: openStack returned while the worker fuses; the window keeps handling events.
  EXPECT_TRUE(d->isBusy() || fused.count() == 1);
  ASSERT_TRUE(waitUntil([&] { return fused.count() == 1; }, 30000)) << d->status().toStdString();
  ASSERT_TRUE(fused.at(0).at(0).toBool()) << d->status().toStdString();
  ASSERT_TRUE(d->hasResult());

  // The fused image against the sharp texture, and the depth against the ramp.
  const md::focus::FuseResult& r = d->result();
  ASSERT_EQ(r.image.size(), cv::Size(kW, kH));
  // Pixels halfway between slices are 2.5 um from the nearest, 0.6 px of blur there; the middle slice
  // alone is sharp only in the middle.
  const double psnr = md::focus::psnrDb(sharp, r.image);
  cv::Mat middle;
  md::focus::readSlice(dir / "frames/slice_4.png").convertTo(middle, CV_32F);
  const double psnr_middle = md::focus::psnrDb(sharp, middle);
  EXPECT_GT(psnr, psnr_middle + 6.0);  // measured 29.4 against 20.1 dB
  EXPECT_NEAR(d->truthPsnr_db(), psnr, 1e-6);
  EXPECT_GE(d->truthDepthRmse_um(), 0.0);
  EXPECT_LT(d->truthDepthRmse_um(), 3.0);  // measured 1.8 um (steps of 5 um)
  std::cout << "fused: " << psnr << " dB (the middle slice " << psnr_middle << " dB), depth RMSE " << d->truthDepthRmse_um() << " um\n";
  EXPECT_TRUE(d->findChild<QLabel*>(QStringLiteral("fuseStatus"))->text().contains(QStringLiteral("dB")));

  // Shown: the fused image, and the depth in false colour, dark at the left (low Z), bright at the right.
  ASSERT_EQ(d->fusedView()->image().size(), cv::Size(kW, kH));
  const cv::Mat dv = d->depthView()->image();
  ASSERT_EQ(dv.size(), cv::Size(kW, kH));
  const cv::Scalar left = cv::mean(dv.colRange(5, 25)), right = cv::mean(dv.colRange(kW - 25, kW - 5));
  EXPECT_LT(left[0] + left[1] + left[2], 0.5 * (right[0] + right[1] + right[2]));

  // The centre pixel's curve came with the result; a click on the fused image gives another's.
  ASSERT_TRUE(waitUntil([&] { return curve.count() >= 1; }, 10000));
  const int before = curve.count();
  QWidget* canvas = d->fusedView()->canvas();
  QTest::mouseClick(canvas, Qt::LeftButton, {}, QPoint(canvas->width() * 3 / 4, canvas->height() / 2));
  ASSERT_TRUE(waitUntil([&] { return curve.count() > before; }, 10000));
  const FocusStackDialog::Curve& c = d->lastCurve();
  EXPECT_GT(c.x, kW / 2 + 10);  // right of the centre, where the image sits in the canvas
  EXPECT_NEAR(c.y, kH / 2, 3);
  ASSERT_EQ(c.values.size(), 3u);
  ASSERT_EQ(c.z_um.size(), kZ.size());
  size_t nearest = 0;
  for (size_t k = 0; k < kZ.size(); ++k)
    if (std::abs(kZ[k] - trueZ(c.x)) < std::abs(kZ[nearest] - trueZ(c.x))) nearest = k;
  for (size_t m = 0; m < c.values.size(); ++m) {
    ASSERT_EQ(c.values[m].size(), kZ.size());
    const size_t peak = size_t(std::max_element(c.values[m].begin(), c.values[m].end()) - c.values[m].begin());
    EXPECT_EQ(peak, nearest) << c.measures[m] << " at column " << c.x;
    EXPECT_DOUBLE_EQ(c.values[m][peak], 1.0);
  }
  EXPECT_NEAR(c.depth_um, trueZ(c.x), 5.0);
  EXPECT_EQ(d->curveChart()->seriesCount(), 4);  // three measures and the depth marker
  EXPECT_TRUE(d->findChild<QLabel*>(QStringLiteral("curveStatus"))->text().contains(QString::number(c.x)));

  // Fused again without alignment: the same stack, the same depth within a step.
  d->findChild<QCheckBox*>(QStringLiteral("alignCheck"))->setChecked(false);
  ASSERT_TRUE(d->fuse());
  ASSERT_TRUE(waitUntil([&] { return fused.count() == 2; }, 30000));
  EXPECT_TRUE(fused.at(1).at(0).toBool());
  for (const auto& a : d->result().alignment) EXPECT_TRUE(a.identity);

  // A folder without stack.json: refused, the reason shown, the last result kept.
  EXPECT_FALSE(d->openStack(tmp.filePath(QStringLiteral("nothing-here"))));
  EXPECT_TRUE(d->status().contains(QStringLiteral("stack.json")) || d->status().contains(QStringLiteral("Cannot open")))
      << d->status().toStdString();
  EXPECT_TRUE(d->hasResult());

  if (const QByteArray shot = qgetenv("MICRODOME_FOCUS_STACK_SHOT"); !shot.isEmpty()) {
    if (const QByteArray other = qgetenv("MICRODOME_FOCUS_STACK_DIR"); !other.isEmpty()) {
      ASSERT_TRUE(d->openStack(QString::fromLocal8Bit(other))) << d->status().toStdString();
      ASSERT_TRUE(waitUntil([&] { return fused.count() == 3; }, 120000));
      ASSERT_TRUE(waitUntil([&] { return !d->isBusy(); }, 1000));
      const int n = curve.count();
      QWidget* cv2 = d->fusedView()->canvas();
      QTest::mouseClick(cv2, Qt::LeftButton, {}, QPoint(cv2->width() * 2 / 5, cv2->height() * 2 / 5));
      ASSERT_TRUE(waitUntil([&] { return curve.count() > n; }, 20000));
    }
    d->resize(1100, 760);
    waitUntil([] { return false; }, 500);
    EXPECT_TRUE(d->grab().toImage().save(QString::fromLocal8Bit(shot)));
  }
}
