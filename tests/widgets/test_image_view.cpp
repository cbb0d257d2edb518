// The image view: the display conversion (exposure, sRGB, false colour, the height colour scale,
// non-finite pixels), reading EXR, PNG and other files on a worker thread (a corrupt one, one that
// is no image), and a re-read that keeps the view.
#include <QSignalSpy>
#include <QSlider>
#include <QTemporaryDir>
#include <fstream>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/util/error.hpp"
#include "widgets/gui_test_util.hpp"
#include "widgets/imageview/image_view.hpp"

using md::test::waitUntil;
using md::widgets::ImageDisplayMode;
using md::widgets::ImageDisplayOptions;
using md::widgets::ImageView;
using md::widgets::toDisplayImage;

namespace {

cv::Mat constant(float r, float g, float b) { return cv::Mat(4, 4, CV_32FC3, cv::Scalar(r, g, b)); }

TEST(ImageDisplay, RadianceUsesExposureAndSrgb) {
  const QImage a = toDisplayImage(constant(0.18f, 1.0f, 0.0f), {});
  ASSERT_EQ(a.format(), QImage::Format_RGB888);
  const QColor p = a.pixelColor(1, 1);
  EXPECT_NEAR(p.red(), 118, 1);  // sRGB(0.18)
  EXPECT_EQ(p.green(), 255);
  EXPECT_EQ(p.blue(), 0);
  ImageDisplayOptions plusOne;
  plusOne.exposure_ev = 1.0;
  EXPECT_NEAR(toDisplayImage(constant(0.18f, 0, 0), plusOne).pixelColor(0, 0).red(), 161, 1);  // sRGB(0.36)
  ImageDisplayOptions minusTwo;
  minusTwo.exposure_ev = -2.0;
  EXPECT_NEAR(toDisplayImage(constant(4.0f, 0, 0), minusTwo).pixelColor(0, 0).red(), 255, 0);
  EXPECT_NEAR(toDisplayImage(constant(0.002f, 0, 0), {}).pixelColor(0, 0).red(), 7, 1);  // linear toe
}

TEST(ImageDisplay, NormalsFalseColour) {
  ImageDisplayOptions n;
  n.mode = ImageDisplayMode::Normals;
  n.exposure_ev = 5.0;  // ignored for normals
  const QColor up = toDisplayImage(constant(0, 0, 1), n).pixelColor(0, 0);
  EXPECT_NEAR(up.red(), 128, 1);
  EXPECT_NEAR(up.green(), 128, 1);
  EXPECT_EQ(up.blue(), 255);
  const QColor x = toDisplayImage(constant(1, 0, 0), n).pixelColor(0, 0);
  EXPECT_EQ(x.red(), 255);
  const QColor mx = toDisplayImage(constant(-1, 0, 0), n).pixelColor(0, 0);
  EXPECT_EQ(mx.red(), 0);
}

TEST(ImageDisplay, NonFiniteIsMagentaAndBadTypesAreRefused) {
  cv::Mat m = constant(0.5f, 0.5f, 0.5f);
  m.at<cv::Vec3f>(2, 3)[1] = std::numeric_limits<float>::quiet_NaN();
  const QImage img = toDisplayImage(m, {});
  EXPECT_EQ(img.pixelColor(3, 2), QColor(255, 0, 255));
  EXPECT_NE(img.pixelColor(0, 0), QColor(255, 0, 255));
  EXPECT_THROW(toDisplayImage(cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)), {}), md::InputError);
  ImageDisplayOptions n;
  n.mode = ImageDisplayMode::Normals;
  EXPECT_THROW(toDisplayImage(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0.5)), n), md::InputError);
  // A one-channel image is grey.
  const QColor g = toDisplayImage(cv::Mat(2, 2, CV_32FC1, cv::Scalar(1.0)), {}).pixelColor(0, 0);
  EXPECT_EQ(g, QColor(255, 255, 255));
}

TEST(ImageDisplay, AutoExposureMapsBrightPixelsToWhite) {
  EXPECT_NEAR(md::widgets::autoExposure_ev(constant(4.0f, 4.0f, 4.0f)), -2.0, 1e-5);
  EXPECT_NEAR(md::widgets::autoExposure_ev(constant(0.25f, 0.25f, 0.25f)), 2.0, 1e-5);
  EXPECT_EQ(md::widgets::autoExposure_ev(constant(0, 0, 0)), 0.0);
}

class ImageViewTest : public md::test::GuiTest {};

TEST_F(ImageViewTest, OpensExrOnWorkerThread) {
  QTemporaryDir tmp;
  const std::string path = (tmp.path() + "/L000.exr").toStdString();
  cv::Mat img(48, 64, CV_32FC3, cv::Scalar(0.18f, 0.18f, 0.18f));
  md::writeExr(path, img, {});
  ImageView view;
  QSignalSpy loaded(&view, &ImageView::imageLoaded);
  view.openFile(QString::fromStdString(path));
  ASSERT_TRUE(waitUntil([&] { return loaded.count() == 1; }));
  EXPECT_EQ(view.image().cols, 64);
  EXPECT_EQ(view.image().rows, 48);
  EXPECT_EQ(view.mode(), ImageDisplayMode::Radiance);
  EXPECT_EQ(view.displayedImage().size(), QSize(64, 48));
  EXPECT_NEAR(view.exposure(), 2.5, 0.06);  // auto-exposed on load: -log2(0.18)
  // The exposure slider changes the display (tenths of a stop).
  auto* slider = view.findChild<QSlider*>(QStringLiteral("exposureSlider"));
  ASSERT_NE(slider, nullptr);
  slider->setValue(0);
  EXPECT_DOUBLE_EQ(view.exposure(), 0.0);
  const int before = view.displayedImage().pixelColor(5, 5).red();
  EXPECT_NEAR(before, 118, 1);
  slider->setValue(20);
  EXPECT_DOUBLE_EQ(view.exposure(), 2.0);
  EXPECT_GT(view.displayedImage().pixelColor(5, 5).red(), before + 50);
}

TEST_F(ImageViewTest, NormalMapOpensInFalseColour) {
  QTemporaryDir tmp;
  const std::string path = (tmp.path() + "/normals.exr").toStdString();
  md::writeExr(path, cv::Mat(8, 8, CV_32FC3, cv::Scalar(0, 0, 1)), {});
  ImageView view;
  QSignalSpy loaded(&view, &ImageView::imageLoaded);
  view.openFile(QString::fromStdString(path));
  ASSERT_TRUE(waitUntil([&] { return loaded.count() == 1; }));
  EXPECT_EQ(view.mode(), ImageDisplayMode::Normals);
  EXPECT_EQ(view.displayedImage().pixelColor(0, 0).blue(), 255);
}

TEST_F(ImageViewTest, CorruptFileReportsErrorAndKeepsImage) {
  QTemporaryDir tmp;
  const QString path = tmp.path() + "/broken.exr";
  {
    std::ofstream f(path.toStdString(), std::ios::binary);
    f << "v/1\x01 this is not an OpenEXR file";
  }
  ImageView view;
  view.setImage(constant(0.5f, 0.5f, 0.5f), QStringLiteral("previous"));
  QSignalSpy failed(&view, &ImageView::loadFailed);
  view.openFile(path);
  ASSERT_TRUE(waitUntil([&] { return failed.count() == 1; }));
  const QString message = failed.at(0).at(1).toString();
  EXPECT_TRUE(message.contains(QStringLiteral("broken.exr"))) << message.toStdString();
  EXPECT_EQ(view.title(), QStringLiteral("previous"));  // nothing lost
  EXPECT_EQ(view.image().cols, 4);
}

// A height map (one channel, results/height_um.exr) opens coloured by height, not as grey
// radiance: its low and high ends are the scale's ends, and the info names its range in µm.
TEST_F(ImageViewTest, HeightMapOpensColouredWithItsUnits) {
  QTemporaryDir tmp;
  const std::string path = (tmp.path() + "/height_um.exr").toStdString();
  cv::Mat h(16, 32, CV_32FC1);
  for (int y = 0; y < h.rows; ++y)
    for (int x = 0; x < h.cols; ++x) h.at<float>(y, x) = -3.0f + 15.0f * float(x) / float(h.cols - 1);  // -3 .. 12 um
  md::writeExr(path, h, {});
  ImageView view;
  QSignalSpy loaded(&view, &ImageView::imageLoaded);
  view.openFile(QString::fromStdString(path));
  ASSERT_TRUE(waitUntil([&] { return loaded.count() == 1; }));
  EXPECT_EQ(view.mode(), ImageDisplayMode::Height);
  EXPECT_EQ(view.heightUnits(), QStringLiteral("µm"));
  EXPECT_NEAR(view.heightRange().first, -3.0, 1e-3);
  EXPECT_NEAR(view.heightRange().second, 12.0, 1e-3);
  const QImage d = view.displayedImage();
  EXPECT_EQ(d.pixelColor(0, 5), md::widgets::heightScaleColour(0.0));
  EXPECT_EQ(d.pixelColor(31, 5), md::widgets::heightScaleColour(1.0));
  const QColor mid = d.pixelColor(16, 5);
  EXPECT_FALSE(mid.red() == mid.green() && mid.green() == mid.blue()) << "grey, not a colour scale";
  EXPECT_GT(md::test::distinctColors(d), 20);
  EXPECT_TRUE(view.infoText().contains(QStringLiteral("µm"))) << view.infoText().toStdString();
  EXPECT_TRUE(view.infoText().contains(view.locale().toString(12.0, 'f', 1))) << view.infoText().toStdString();
  // a three-channel image cannot be shown as heights
  ImageDisplayOptions ho;
  ho.mode = ImageDisplayMode::Height;
  EXPECT_THROW(toDisplayImage(constant(1, 1, 1), ho), md::InputError);
}

// results/height_preview.png (16-bit) and an 8-bit PNG open; a text file named .png is refused
// with a message that names it and says what the panel reads, not "a corrupt OpenEXR".
TEST_F(ImageViewTest, OpensPngAndRefusesANonImageClearly) {
  QTemporaryDir tmp;
  cv::Mat p16(10, 20, CV_16UC1);
  for (int x = 0; x < 20; ++x) p16.col(x).setTo(x * 3000);
  md::writePng16((tmp.path() + "/height_preview.png").toStdString(), p16);
  ImageView view;
  QSignalSpy loaded(&view, &ImageView::imageLoaded);
  QSignalSpy failed(&view, &ImageView::loadFailed);
  view.openFile(tmp.path() + "/height_preview.png");
  ASSERT_TRUE(waitUntil([&] { return loaded.count() + failed.count() == 1; }));
  ASSERT_EQ(loaded.count(), 1) << (failed.isEmpty() ? "" : failed.at(0).at(1).toString().toStdString());
  EXPECT_EQ(view.image().channels(), 1);
  EXPECT_NEAR(view.image().at<float>(0, 19), 57000.0 / 65535.0, 1e-5);
  EXPECT_EQ(view.mode(), ImageDisplayMode::Height);

  cv::Mat p8(4, 4, CV_8UC3, cv::Scalar(118, 118, 118));  // sRGB 118 is linear 0.18
  md::writePng8((tmp.path() + "/photo.png").toStdString(), p8);
  view.openFile(tmp.path() + "/photo.png");
  ASSERT_TRUE(waitUntil([&] { return loaded.count() == 2; }));
  EXPECT_EQ(view.mode(), ImageDisplayMode::Radiance);
  EXPECT_NEAR(view.image().at<cv::Vec3f>(1, 1)[0], 0.18f, 0.005f);
  EXPECT_DOUBLE_EQ(view.exposure(), 0.0);
  EXPECT_NEAR(view.displayedImage().pixelColor(1, 1).red(), 118, 1);

  const QString text = tmp.path() + "/notes.png";
  {
    std::ofstream f(text.toStdString());
    f << "this is a text file";
  }
  view.openFile(text);
  ASSERT_TRUE(waitUntil([&] { return failed.count() == 1; }));
  const QString message = failed.at(0).at(1).toString();
  EXPECT_TRUE(message.contains(QStringLiteral("notes.png"))) << message.toStdString();
  EXPECT_TRUE(message.contains(QStringLiteral("PNG"))) << message.toStdString();
  EXPECT_FALSE(message.contains(QStringLiteral("corrupt OpenEXR"), Qt::CaseInsensitive)) << message.toStdString();
  EXPECT_EQ(view.title(), QStringLiteral("photo.png"));  // the shown image stays
}

// Re-reading the shown file with keepView (a processing step rewrote it) keeps the exposure,
// zoom and pan; an ordinary open starts from the automatic exposure again.
TEST_F(ImageViewTest, ReReadKeepsTheView) {
  QTemporaryDir tmp;
  const std::string path = (tmp.path() + "/L000.exr").toStdString();
  md::writeExr(path, cv::Mat(48, 64, CV_32FC3, cv::Scalar(0.18f, 0.18f, 0.18f)), {});
  ImageView view;
  view.resize(400, 300);
  QSignalSpy loaded(&view, &ImageView::imageLoaded);
  view.openFile(QString::fromStdString(path));
  ASSERT_TRUE(waitUntil([&] { return loaded.count() == 1; }));
  view.setExposure(-1.5);
  view.setZoom(3.0);
  view.setPan(QPointF(25, -10));
  md::writeExr(path, cv::Mat(48, 64, CV_32FC3, cv::Scalar(0.5f, 0.5f, 0.5f)), {});
  view.openFile(QString::fromStdString(path), /*keepView=*/true);
  ASSERT_TRUE(waitUntil([&] { return loaded.count() == 2; }));
  EXPECT_NEAR(view.image().at<cv::Vec3f>(0, 0)[0], 0.5f, 1e-3) << "the new content is shown";
  EXPECT_DOUBLE_EQ(view.exposure(), -1.5);
  EXPECT_DOUBLE_EQ(view.zoom(), 3.0);
  EXPECT_EQ(view.pan(), QPointF(25, -10));
  view.openFile(QString::fromStdString(path));
  ASSERT_TRUE(waitUntil([&] { return loaded.count() == 3; }));
  EXPECT_NEAR(view.exposure(), 1.0, 0.06);  // auto: -log2(0.5)
}

}  // namespace
