// The live view: the display conversion on hand-made frames (Mono8, Mono12, Mono16, RGB12,
// BayerRG12: known codes to known 8-bit values, histograms, clipping, decimation, focus measures),
// and the widget on the simulated camera (streaming, clipping against exposure, the exposure and
// gain boxes, snapshots, zoom, focus against the stage's Z, showFrame and display drops, and
// destroying the view while a conversion runs).
#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QPushButton>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QWheelEvent>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/image/exr_io.hpp"
#include "core/util/error.hpp"
#include "devices/api/sync.hpp"
#include "devices/sim/sim_camera.hpp"
#include "widgets/gui_test_util.hpp"
#include "widgets/liveview/frame_converter.hpp"
#include "widgets/liveview/live_view.hpp"

using md::dev::Frame;
using md::dev::PixelFormat;
using md::test::waitUntil;
using md::widgets::ConvertOptions;
using md::widgets::LiveFrameConverter;
using md::widgets::LiveImage;
using md::widgets::LiveView;

namespace {

Frame makeFrame(PixelFormat f, const cv::Mat& data) {
  Frame fr;
  fr.camera = QStringLiteral("test");
  fr.format = f;
  fr.data = data;
  fr.sequence = 1;
  return fr;
}

cv::Vec4b px(const LiveImage& live, int x, int y) { return live.bgra.at<cv::Vec4b>(y, x); }

std::uint64_t sum(const std::array<std::uint64_t, 256>& h) { return std::accumulate(h.begin(), h.end(), std::uint64_t{0}); }

// ---------------- the converter ----------------

TEST(LiveViewConverter, Mono8KnownValuesHistogramAndClipping) {
  cv::Mat m(2, 3, CV_8UC1);
  m.at<uchar>(0, 0) = 0;
  m.at<uchar>(0, 1) = 17;
  m.at<uchar>(0, 2) = 200;
  m.at<uchar>(1, 0) = 200;
  m.at<uchar>(1, 1) = 254;
  m.at<uchar>(1, 2) = 255;
  ConvertOptions o;
  o.focus = false;
  const LiveImage live = LiveFrameConverter::convert(makeFrame(PixelFormat::Mono8, m), o);
  ASSERT_EQ(live.bgra.type(), CV_8UC4);
  ASSERT_EQ(live.bgra.size(), cv::Size(3, 2));
  EXPECT_EQ(live.step, 1);
  EXPECT_EQ(live.channels, 1);
  EXPECT_EQ(px(live, 1, 0), cv::Vec4b(17, 17, 17, 255));
  EXPECT_EQ(px(live, 2, 1), cv::Vec4b(255, 255, 255, 255));  // no overlay asked for
  EXPECT_EQ(live.histogram[0][0], 1u);
  EXPECT_EQ(live.histogram[0][17], 1u);
  EXPECT_EQ(live.histogram[0][200], 2u);
  EXPECT_EQ(live.histogram[0][254], 1u);
  EXPECT_EQ(live.histogram[0][255], 1u);
  EXPECT_EQ(sum(live.histogram[0]), 6u);
  EXPECT_EQ(live.sampled_pixels, 6u);
  EXPECT_EQ(live.clipped_pixels, 1u);
  EXPECT_NEAR(live.clipped_fraction, 1.0 / 6.0, 1e-12);

  o.clipped_overlay = true;
  const LiveImage over = LiveFrameConverter::convert(makeFrame(PixelFormat::Mono8, m), o);
  EXPECT_EQ(px(over, 2, 1), cv::Vec4b(255, 0, 255, 255));  // magenta
  EXPECT_EQ(px(over, 1, 1), cv::Vec4b(254, 254, 254, 255));
  EXPECT_EQ(over.histogram, live.histogram);  // counted before the overlay
}

TEST(LiveViewConverter, Mono12AndMono16ScaleToEightBits) {
  cv::Mat m12(1, 5, CV_16UC1);
  const std::uint16_t c12[5] = {0, 1000, 2048, 4094, 4095};
  for (int i = 0; i < 5; ++i) m12.at<std::uint16_t>(0, i) = c12[i];
  ConvertOptions o;
  o.focus = false;
  const LiveImage a = LiveFrameConverter::convert(makeFrame(PixelFormat::Mono12, m12), o);
  const int want12[5] = {0, 62, 128, 255, 255};  // round(c * 255 / 4095)
  for (int i = 0; i < 5; ++i) EXPECT_EQ(px(a, i, 0)[0], want12[i]) << "code " << c12[i];
  EXPECT_EQ(a.histogram[0][62], 1u);
  EXPECT_EQ(a.histogram[0][128], 1u);
  EXPECT_EQ(a.histogram[0][255], 2u);
  EXPECT_EQ(a.clipped_pixels, 1u);  // 4094 shows as 255 but is not at the maximum code

  cv::Mat m16(1, 4, CV_16UC1);
  const std::uint16_t c16[4] = {257, 32768, 65534, 65535};
  for (int i = 0; i < 4; ++i) m16.at<std::uint16_t>(0, i) = c16[i];
  const LiveImage b = LiveFrameConverter::convert(makeFrame(PixelFormat::Mono16, m16), o);
  const int want16[4] = {1, 128, 255, 255};
  for (int i = 0; i < 4; ++i) EXPECT_EQ(px(b, i, 0)[1], want16[i]) << "code " << c16[i];
  EXPECT_EQ(b.clipped_pixels, 1u);
  EXPECT_EQ(sum(b.histogram[0]), 4u);
}

TEST(LiveViewConverter, Rgb12KeepsChannelsApartAndCountsAnyClippedChannel) {
  cv::Mat m(2, 2, CV_16UC3, cv::Scalar(4095, 2048, 0));  // R, G, B
  m.at<cv::Vec<std::uint16_t, 3>>(1, 1) = {1000, 1000, 1000};
  ConvertOptions o;
  o.focus = false;
  o.clipped_overlay = true;
  const LiveImage live = LiveFrameConverter::convert(makeFrame(PixelFormat::RGB12, m), o);
  EXPECT_EQ(live.channels, 3);
  EXPECT_EQ(px(live, 1, 1), cv::Vec4b(62, 62, 62, 255));     // B, G, R
  EXPECT_EQ(px(live, 0, 0), cv::Vec4b(255, 0, 255, 255));    // R at 4095: clipped, overlaid
  EXPECT_EQ(live.clipped_pixels, 3u);
  EXPECT_EQ(live.histogram[0][255], 3u);  // R
  EXPECT_EQ(live.histogram[1][128], 3u);  // G
  EXPECT_EQ(live.histogram[2][0], 3u);    // B
  EXPECT_EQ(live.histogram[0][62], 1u);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(sum(live.histogram[static_cast<size_t>(c)]), 4u);

  o.clipped_overlay = false;
  const LiveImage plain = LiveFrameConverter::convert(makeFrame(PixelFormat::RGB12, m), o);
  EXPECT_EQ(px(plain, 0, 0), cv::Vec4b(0, 128, 255, 255));
}

// An RGGB mosaic with the same code on every site of a colour.
cv::Mat bayerRggb(int w, int h, std::uint16_t r, std::uint16_t g1, std::uint16_t g2, std::uint16_t b) {
  cv::Mat m(h, w, CV_16UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      m.at<std::uint16_t>(y, x) = (y % 2 == 0) ? (x % 2 == 0 ? r : g1) : (x % 2 == 0 ? g2 : b);
  return m;
}

TEST(LiveViewConverter, BayerRG12CellsWhenZoomedOutAndDemosaicAtFullSize) {
  ConvertOptions o;
  o.focus = false;
  o.display_width = 4;
  o.display_height = 4;
  // Zoomed out (step 2): one 2x2 cell per pixel: R, the mean of both G, B.
  const LiveImage cells = LiveFrameConverter::convert(makeFrame(PixelFormat::BayerRG12, bayerRggb(8, 8, 3000, 1000, 1003, 100)), o);
  ASSERT_EQ(cells.step, 2);
  ASSERT_EQ(cells.bgra.size(), cv::Size(4, 4));
  EXPECT_EQ(cells.channels, 3);
  // R 3000 -> 187, G (1000 + 1003 + 1) / 2 = 1002 -> 62, B 100 -> 6
  EXPECT_EQ(px(cells, 2, 3), cv::Vec4b(6, 62, 187, 255));
  EXPECT_EQ(cells.histogram[0][187], 16u);
  EXPECT_EQ(cells.histogram[1][62], 16u);
  EXPECT_EQ(cells.histogram[2][6], 16u);
  EXPECT_EQ(cells.clipped_pixels, 0u);
  // One G site at the maximum clips its cell.
  cv::Mat one = bayerRggb(8, 8, 3000, 1000, 1003, 100);
  one.at<std::uint16_t>(3, 4) = 4095;  // the second G of cell (2, 1)
  const LiveImage c2 = LiveFrameConverter::convert(makeFrame(PixelFormat::BayerRG12, one), o);
  EXPECT_EQ(c2.clipped_pixels, 1u);
  EXPECT_NEAR(c2.clipped_fraction, 1.0 / 16.0, 1e-12);

  // Full size (step 1): demosaiced; uniform colour planes stay uniform.
  o.display_width = 0;
  o.display_height = 0;
  const LiveImage full = LiveFrameConverter::convert(makeFrame(PixelFormat::BayerRG12, bayerRggb(8, 8, 3000, 1000, 1000, 100)), o);
  ASSERT_EQ(full.step, 1);
  ASSERT_EQ(full.bgra.size(), cv::Size(8, 8));
  EXPECT_EQ(px(full, 3, 4), cv::Vec4b(6, 62, 187, 255));
  EXPECT_EQ(px(full, 4, 3), cv::Vec4b(6, 62, 187, 255));
  EXPECT_EQ(full.histogram[0][187], 64u);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(sum(full.histogram[static_cast<size_t>(c)]), 64u);
  // The pattern matters: the same mosaic read as BGGR swaps red and blue.
  const LiveImage bg = LiveFrameConverter::convert(makeFrame(PixelFormat::BayerBG12, bayerRggb(8, 8, 3000, 1000, 1000, 100)), o);
  EXPECT_EQ(px(bg, 3, 4), cv::Vec4b(187, 62, 6, 255));
}

TEST(LiveViewConverter, DecimatesToTheDisplaySize) {
  cv::Mat m(60, 100, CV_8UC1);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) m.at<uchar>(y, x) = static_cast<uchar>((x + 3 * y) % 250);
  ConvertOptions o;
  o.display_width = 50;
  o.display_height = 30;
  EXPECT_EQ(LiveFrameConverter::decimationStep(100, 60, o), 2);
  const LiveImage live = LiveFrameConverter::convert(makeFrame(PixelFormat::Mono8, m), o);
  ASSERT_EQ(live.bgra.size(), cv::Size(50, 30));
  EXPECT_EQ(px(live, 7, 5)[0], m.at<uchar>(10, 14));
  EXPECT_EQ(sum(live.histogram[0]), 1500u);
  o.display_width = 20;
  o.display_height = 20;  // the picture stays at least as large as the display: step min(5, 3)
  EXPECT_EQ(LiveFrameConverter::decimationStep(100, 60, o), 3);
  o.display_width = 400;
  o.display_height = 300;
  EXPECT_EQ(LiveFrameConverter::decimationStep(100, 60, o), 1);
  EXPECT_EQ(LiveFrameConverter::decimationStep(100, 60, ConvertOptions{}), 1);
}

TEST(LiveViewConverter, RefusesMismatchedData) {
  EXPECT_THROW(LiveFrameConverter::convert(makeFrame(PixelFormat::Mono12, cv::Mat(4, 4, CV_8UC1, cv::Scalar(1)))), md::InputError);
  EXPECT_THROW(LiveFrameConverter::convert(makeFrame(PixelFormat::RGB12, cv::Mat(4, 4, CV_16UC1, cv::Scalar(1)))), md::InputError);
  EXPECT_THROW(LiveFrameConverter::convert(makeFrame(PixelFormat::Mono8, cv::Mat())), md::InputError);
}

TEST(LiveViewConverter, FocusMeasuresPreferSharpDetail) {
  cv::Mat sharp(64, 64, CV_16UC1);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) sharp.at<std::uint16_t>(y, x) = ((x / 4 + y / 4) % 2) ? 3000 : 500;
  cv::Mat blurred;
  cv::GaussianBlur(sharp, blurred, cv::Size(0, 0), 2.5);
  const auto fs = LiveFrameConverter::focusMeasures(makeFrame(PixelFormat::Mono12, sharp), cv::Rect(16, 16, 32, 32));
  const auto fb = LiveFrameConverter::focusMeasures(makeFrame(PixelFormat::Mono12, blurred), cv::Rect(16, 16, 32, 32));
  EXPECT_GT(fs.tenengrad, 3.0 * fb.tenengrad);
  EXPECT_GT(fs.laplacian_variance, 3.0 * fb.laplacian_variance);
  const auto flat = LiveFrameConverter::focusMeasures(makeFrame(PixelFormat::Mono12, cv::Mat(64, 64, CV_16UC1, cv::Scalar(1234))),
                                                      cv::Rect(0, 0, 64, 64));
  EXPECT_DOUBLE_EQ(flat.tenengrad, 0.0);
  EXPECT_DOUBLE_EQ(flat.laplacian_variance, 0.0);
  // A vertical step of 1.0 (full scale): |Sobel x| = 4 on the two columns beside it.
  cv::Mat step(16, 16, CV_8UC1, cv::Scalar(0));
  step.colRange(8, 16).setTo(255);
  const auto fstep = LiveFrameConverter::focusMeasures(makeFrame(PixelFormat::Mono8, step), cv::Rect(0, 0, 16, 16));
  EXPECT_NEAR(fstep.tenengrad, 2.0 * 16.0 * 16.0 / 256.0, 1e-9);  // 2 of 16 columns with 4^2
  // The default region is the central quarter; convert() measures it.
  EXPECT_EQ(LiveFrameConverter::focusRegion(64, 48, {}), cv::Rect(16, 12, 32, 24));
  const LiveImage live = LiveFrameConverter::convert(makeFrame(PixelFormat::Mono12, sharp));
  EXPECT_EQ(live.focus_roi, cv::Rect(16, 16, 32, 32));
  EXPECT_DOUBLE_EQ(live.focus.tenengrad, fs.tenengrad);
  // Bayer: measured on 2x2 cell means, so the mosaic's pattern itself is not "detail".
  const auto fbayer = LiveFrameConverter::focusMeasures(makeFrame(PixelFormat::BayerRG12, bayerRggb(32, 32, 3000, 1000, 1000, 100)),
                                                        cv::Rect(0, 0, 32, 32));
  EXPECT_NEAR(fbayer.tenengrad, 0.0, 1e-12);
}

// ---------------- the widget on the simulated camera ----------------

class LiveViewTest : public md::test::GuiTest {
protected:
  void SetUp() override {
    md::test::GuiTest::SetUp();
    if (IsSkipped()) return;
    if (!md::dev::PhysicsScene::available()) GTEST_SKIP() << "built without core/sim";
    md::dev::PhysicsSceneOptions opts;
    opts.size = 64;
    opts.noise = false;
    world = std::make_shared<md::dev::SimWorld>(opts);
    md::dev::SimCameraOptions co;
    co.exposure_us = 20;  // all LEDs on: about 0.7 % of the coin's pixels clip
    co.readout_us = 2000;
    co.frame_rate_hz = 60;
    camera = std::make_unique<md::dev::SimCamera>("camera", world, co);
    md::dev::openSync(*camera, 20000);
    allLeds(1.0f);
    view = std::make_unique<LiveView>();
    view->resize(900, 640);
    view->show();
    view->setCamera(camera.get());
    QObject::connect(camera.get(), &md::dev::Camera::frameReady, view.get(),
                     [this](const Frame& f) { exposure_of[f.sequence] = f.exposure_us; });
    QObject::connect(view.get(), &LiveView::frameDisplayed, view.get(),
                     [this](quint64 seq) { shown.push_back({seq, view->lastImage()}); });
  }
  void TearDown() override {
    if (camera && camera->isStreaming()) {
      camera->stopStream();
      waitUntil([&] { return !camera->isStreaming(); }, 3000);
    }
    view.reset();
    camera.reset();
  }
  void allLeds(float level) { world->setLevels(std::vector<float>(static_cast<size_t>(world->ledCount()), level)); }
  template <class T>
  T* child(const char* name) {
    return view->findChild<T*>(QString::fromLatin1(name));
  }
  void start() {
    child<QPushButton>("liveStart")->click();
    ASSERT_TRUE(waitUntil([&] { return camera->isStreaming(); }, 3000));
  }
  // Sets the exposure through the view's box and waits for `frames` displayed frames taken with it.
  std::vector<LiveImage> showWithExposure(double us, int frames) {
    child<QDoubleSpinBox>("liveExposure")->setValue(us);
    std::vector<LiveImage> got;
    const size_t from = shown.size();
    waitUntil(
        [&] {
          got.clear();
          for (size_t i = from; i < shown.size(); ++i)
            if (exposure_of.count(shown[i].first) && exposure_of[shown[i].first] == us) got.push_back(shown[i].second);
          return static_cast<int>(got.size()) >= frames;
        },
        10000);
    return got;
  }

  std::shared_ptr<md::dev::SimWorld> world;
  std::unique_ptr<md::dev::SimCamera> camera;
  std::unique_ptr<LiveView> view;
  std::map<quint64, double> exposure_of;
  std::vector<std::pair<quint64, LiveImage>> shown;
};

TEST_F(LiveViewTest, StreamsFromTheSimulatedCamera) {
  EXPECT_FALSE(child<QPushButton>("liveStop")->isEnabled());
  start();
  ASSERT_TRUE(waitUntil([&] { return view->displayedFrameCount() >= 5; }, 10000)) << view->displayedFrameCount();
  const LiveImage& live = view->lastImage();
  EXPECT_EQ(live.frame_width, 64);
  EXPECT_EQ(live.step, 1);  // the frame is smaller than the view: full resolution
  EXPECT_EQ(live.sampled_pixels, 64u * 64u);
  EXPECT_EQ(live.channels, 3);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(sum(live.histogram[static_cast<size_t>(c)]), 64u * 64u);
  EXPECT_EQ(view->displayedImage().size(), QSize(64, 64));
  // The rate shown follows the camera's 60 Hz once a second's worth of frames has been displayed.
  ASSERT_TRUE(waitUntil([&] { return view->displayedFrameCount() >= 60; }, 20000));
  EXPECT_GT(view->lastFps(), 5.0);
  EXPECT_LE(view->lastFps(), 1.5 * 60.0);
  EXPECT_GE(view->focusHistory().size(), 5);
  EXPECT_FALSE(view->isShowingStillFrame());
  EXPECT_TRUE(child<QPushButton>("liveStop")->isEnabled());
  EXPECT_FALSE(child<QPushButton>("liveStart")->isEnabled());
  EXPECT_EQ(view->cameraDrops(), 0u);
  child<QPushButton>("liveStop")->click();
  ASSERT_TRUE(waitUntil([&] { return !camera->isStreaming(); }, 3000));
  waitUntil([] { return false; }, 300);  // frames already on their way are still shown
  ASSERT_FALSE(view->isConverting());
  const quint64 n = view->displayedFrameCount();
  waitUntil([] { return false; }, 300);
  EXPECT_EQ(view->displayedFrameCount(), n);  // nothing after the stop
  EXPECT_EQ(view->receivedFrameCount(), n + view->displayDrops());  // every frame shown or dropped
  ASSERT_TRUE(waitUntil([&] { return view->lastFps() == 0.0; }, 3000));  // the rate decays once frames stop
  EXPECT_TRUE(child<QPushButton>("liveStart")->isEnabled());
}

TEST_F(LiveViewTest, ClippedFractionFollowsTheExposure) {
  start();
  const auto longer = showWithExposure(200000.0, 2);
  ASSERT_EQ(longer.size(), 2u);
  EXPECT_GT(longer.back().clipped_fraction, 0.2) << longer.back().clipped_fraction;
  const int magenta = md::test::countNear(view->displayedImage(), QColor(255, 0, 255), 0);
  EXPECT_EQ(static_cast<std::uint64_t>(magenta), view->lastImage().clipped_pixels);
  const auto shorter = showWithExposure(2.0, 2);
  ASSERT_EQ(shorter.size(), 2u);
  EXPECT_LT(shorter.back().clipped_fraction, 1e-3) << shorter.back().clipped_fraction;
  // Without the overlay clipped pixels are still counted but not painted.
  showWithExposure(200000.0, 1);
  child<QCheckBox>("liveClippedOverlay")->setChecked(false);
  EXPECT_FALSE(view->clippedOverlay());
  const quint64 n = view->displayedFrameCount();
  ASSERT_TRUE(waitUntil([&] { return view->displayedFrameCount() > n + 1; }, 10000));
  EXPECT_GT(view->lastImage().clipped_fraction, 0.2);
  EXPECT_EQ(md::test::countNear(view->displayedImage(), QColor(255, 0, 255), 0), 0);
}

TEST_F(LiveViewTest, ExposureAndGainBoxesSetTheCamera) {
  auto* exposure = child<QDoubleSpinBox>("liveExposure");
  auto* gain = child<QDoubleSpinBox>("liveGain");
  ASSERT_TRUE(exposure && gain);
  const auto pe = camera->findProperty(md::dev::Camera::kExposure);
  ASSERT_TRUE(pe.has_value());
  EXPECT_DOUBLE_EQ(exposure->minimum(), pe->minimum.toDouble());
  EXPECT_DOUBLE_EQ(exposure->maximum(), pe->maximum.toDouble());
  EXPECT_DOUBLE_EQ(exposure->value(), 20.0);
  EXPECT_DOUBLE_EQ(gain->maximum(), 48.0);
  EXPECT_TRUE(gain->suffix().contains(QStringLiteral("dB")));
  EXPECT_TRUE(exposure->isEnabled());
  exposure->setValue(5000.0);
  ASSERT_TRUE(waitUntil([&] { return camera->exposure_us() == 5000.0; }, 3000)) << camera->exposure_us();
  gain->setValue(6.0);
  ASSERT_TRUE(waitUntil([&] { return camera->gain() == 6.0; }, 3000)) << camera->gain();
  // A change made elsewhere shows in the box.
  md::dev::setPropertySync(*camera, md::dev::Camera::kExposure, 777.0);
  ASSERT_TRUE(waitUntil([&] { return exposure->value() == 777.0; }, 3000));
  EXPECT_DOUBLE_EQ(camera->exposure_us(), 777.0);  // showing it did not send it back changed
}

TEST_F(LiveViewTest, SnapshotWritesTheLastRawFrame) {
  QTemporaryDir tmp;
  QString error;
  EXPECT_FALSE(view->saveSnapshot(tmp.filePath("none.exr"), &error));
  EXPECT_FALSE(error.isEmpty());
  start();
  showWithExposure(500.0, 1);
  ASSERT_TRUE(view->hasFrame());
  view->setPixelPitch_um(0.62);
  const Frame raw = view->lastFrame();
  ASSERT_TRUE(view->saveSnapshot(tmp.filePath("snap.exr"), &error)) << error.toStdString();
  md::ExrHeaderInfo h;
  const cv::Mat exr = md::readExr(tmp.filePath("snap.exr").toStdString(), std::nullopt, &h);
  ASSERT_EQ(exr.type(), CV_32FC3);
  EXPECT_EQ(exr.cols, 64);
  EXPECT_EQ(exr.rows, 64);
  using Px16 = cv::Vec<std::uint16_t, 3>;
  EXPECT_NEAR(exr.at<cv::Vec3f>(10, 20)[1], raw.data.at<Px16>(10, 20)[1] / 4095.0, 1e-6);
  EXPECT_DOUBLE_EQ(h.numbers["microdome.exposure_us"], raw.exposure_us);
  EXPECT_DOUBLE_EQ(h.numbers["microdome.pixel_pitch_um"], 0.62);
  EXPECT_EQ(h.strings["microdome.pixel_format"], "RGB12");

  ASSERT_TRUE(view->saveSnapshot(tmp.filePath("snap.tif"), &error)) << error.toStdString();
  const cv::Mat tif = cv::imread(tmp.filePath("snap.tif").toStdString(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(tif.type(), CV_16UC3);
  EXPECT_EQ(tif.size(), cv::Size(64, 64));
  EXPECT_EQ(tif.at<Px16>(10, 20)[0], raw.data.at<Px16>(10, 20)[2]);  // BGR on disk
  EXPECT_FALSE(view->saveSnapshot(tmp.filePath("snap.bmpx"), &error));
  EXPECT_TRUE(error.contains(QStringLiteral("bmpx")));
  EXPECT_FALSE(view->saveSnapshot(tmp.filePath("missing/dir/snap.exr"), &error));
}

TEST_F(LiveViewTest, ZoomOneToOneFitAndWheelAroundTheCursor) {
  start();
  ASSERT_TRUE(waitUntil([&] { return view->displayedFrameCount() >= 1; }, 10000));
  QWidget* canvas = view->canvas();
  EXPECT_TRUE(view->isFitMode());
  const double fit = std::min(canvas->width() / 64.0, canvas->height() / 64.0) * canvas->devicePixelRatioF();
  EXPECT_NEAR(view->zoom(), fit, 1e-9);
  child<QPushButton>("liveOneToOne")->click();
  EXPECT_DOUBLE_EQ(view->zoom(), 1.0);
  EXPECT_FALSE(view->isFitMode());
  // The wheel zooms by 1.25 a notch and keeps the frame point under the cursor in place.
  const QPointF mid(canvas->width() / 2.0, canvas->height() / 2.0);
  const QPointF cursor = mid + QPointF(20, -10);
  const double dpr = canvas->devicePixelRatioF();
  const QPointF before = view->viewCentre() + (cursor - mid) / (view->zoom() / dpr);
  QWheelEvent wheel(cursor, canvas->mapToGlobal(cursor), QPoint(), QPoint(0, 120), Qt::NoButton, Qt::NoModifier,
                    Qt::NoScrollPhase, false);
  QCoreApplication::sendEvent(canvas, &wheel);
  EXPECT_NEAR(view->zoom(), 1.25, 1e-9);
  const QPointF after = view->viewCentre() + (cursor - mid) / (view->zoom() / dpr);
  EXPECT_NEAR(after.x(), before.x(), 1e-9);
  EXPECT_NEAR(after.y(), before.y(), 1e-9);
  child<QPushButton>("liveFit")->click();
  EXPECT_TRUE(view->isFitMode());
  EXPECT_NEAR(view->zoom(), fit, 1e-9);
}

TEST_F(LiveViewTest, ZoomedOutFramesAreDecimated) {
  start();
  view->setZoom(0.25);
  ASSERT_TRUE(waitUntil([&] { return !shown.empty() && shown.back().second.step == 4; }, 10000));
  EXPECT_EQ(view->lastImage().bgra.size(), cv::Size(16, 16));
  EXPECT_EQ(sum(view->lastImage().histogram[0]), 256u);
  view->setZoom(2.0);
  ASSERT_TRUE(waitUntil([&] { return view->lastImage().step == 1; }, 10000));
}

TEST_F(LiveViewTest, FocusMeasureDropsWhenTheStageDefocuses) {
  start();
  world->setZ(0.0);
  const auto focused = showWithExposure(10.0, 3);
  ASSERT_EQ(focused.size(), 3u);
  world->setZ(300.0);
  const auto blurred = showWithExposure(11.0, 3);
  ASSERT_EQ(blurred.size(), 3u);
  const double f = focused.back().focus.tenengrad, b = blurred.back().focus.tenengrad;
  EXPECT_LT(b, 0.5 * f) << "focused " << f << " defocused " << b;
  EXPECT_LT(blurred.back().focus.laplacian_variance, 0.5 * focused.back().focus.laplacian_variance);
  EXPECT_LT(focused.back().clipped_fraction, 0.05);  // the measure is not made on a clipped picture
  // The history holds the last values, oldest first, and follows the chosen measure.
  const QVector<double> h = view->focusHistory();
  ASSERT_GE(h.size(), 6);
  EXPECT_LE(h.size(), LiveView::kFocusHistoryLength);
  EXPECT_DOUBLE_EQ(h.back(), view->lastImage().focus.tenengrad);
  view->setFocusMeasure(md::widgets::FocusMeasure::LaplacianVariance);
  EXPECT_DOUBLE_EQ(view->focusHistory().back(), view->lastImage().focus.laplacian_variance);
}

TEST_F(LiveViewTest, ScaleBarIsDrawnOnlyWithAPixelPitch) {
  start();
  ASSERT_TRUE(waitUntil([&] { return view->displayedFrameCount() >= 1; }, 10000));
  child<QPushButton>("liveStop")->click();
  ASSERT_TRUE(waitUntil([&] { return !camera->isStreaming() && !view->isConverting(); }, 3000));
  QWidget* canvas = view->canvas();
  auto whiteInCorner = [&] {
    const QImage img = canvas->grab().toImage();
    const QImage corner = img.copy(0, img.height() - 40, 160, 40);
    return md::test::countNear(corner, QColor(255, 255, 255), 0);
  };
  const int without = whiteInCorner();
  view->setPixelPitch_um(0.62);
  EXPECT_DOUBLE_EQ(view->pixelPitch_um(), 0.62);
  EXPECT_GT(whiteInCorner(), without + 50);
  view->setPixelPitch_um(0.0);
  EXPECT_EQ(whiteInCorner(), without);
}

TEST_F(LiveViewTest, ShowFrameKeepsOnlyTheNewestPendingFrame) {
  auto frame = [](std::uint16_t v, quint64 seq) {
    Frame f = makeFrame(PixelFormat::Mono12, cv::Mat(256, 256, CV_16UC1, cv::Scalar(v)));
    f.sequence = seq;
    return f;
  };
  // The first one goes to the worker at once; each later one replaces the one waiting.
  for (quint64 i = 1; i <= 5; ++i) view->showFrame(frame(static_cast<std::uint16_t>(400 * i), i));
  EXPECT_EQ(view->displayDrops(), 3u);
  ASSERT_TRUE(waitUntil([&] { return view->displayedFrameCount() == 2 && !view->isConverting(); }, 5000));
  EXPECT_EQ(shown.size(), 2u);
  EXPECT_EQ(shown.back().first, 5u);
  EXPECT_EQ(px(view->lastImage(), 10, 10)[0], 125);  // 2000 * 255 / 4095
  EXPECT_TRUE(view->isShowingStillFrame());
  EXPECT_EQ(view->receivedFrameCount(), 5u);
  EXPECT_EQ(view->lastFrame().sequence, 5u);
}

TEST_F(LiveViewTest, DestroyingOrStoppingWhileConvertingNeitherHangsNorCrashes) {
  Frame big = makeFrame(PixelFormat::BayerRG12, cv::Mat(2048, 2048, CV_16UC1));
  cv::randu(big.data, 0, 4096);
  // Destroyed with a conversion running and one pending.
  view->showFrame(big);
  view->showFrame(big);
  EXPECT_TRUE(view->isConverting());
  QElapsedTimer t;
  t.start();
  view.reset();
  EXPECT_LT(t.elapsed(), 1000);
  // A view that started the stream stops it when it goes away, also mid-conversion.
  view = std::make_unique<LiveView>();
  view->show();
  view->setCamera(camera.get());
  start();
  ASSERT_TRUE(waitUntil([&] { return view->displayedFrameCount() >= 2; }, 10000));
  view->showFrame(big);
  EXPECT_TRUE(view->isConverting());
  view.reset();
  ASSERT_TRUE(waitUntil([&] { return !camera->isStreaming(); }, 3000));
  // Stop pressed while a conversion runs: the stream ends and the view settles.
  view = std::make_unique<LiveView>();
  view->show();
  view->setCamera(camera.get());
  start();
  ASSERT_TRUE(waitUntil([&] { return view->displayedFrameCount() >= 1; }, 10000));
  view->showFrame(big);
  child<QPushButton>("liveStop")->click();
  ASSERT_TRUE(waitUntil([&] { return !camera->isStreaming() && !view->isConverting(); }, 5000));
  EXPECT_EQ(view->receivedFrameCount(), view->displayedFrameCount() + view->displayDrops());
  // The camera going away first is fine too.
  view = std::make_unique<LiveView>();
  view->setCamera(camera.get());
  view->showFrame(big);
  camera.reset();
  EXPECT_EQ(view->camera(), nullptr);
  EXPECT_TRUE(waitUntil([&] { return !view->isConverting(); }, 5000));
  EXPECT_EQ(view->cameraDrops(), 0u);
}

}  // namespace
