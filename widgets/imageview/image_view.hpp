#pragma once
// ImageView: shows a linear HDR image (an hdr/*.exr of a session, a result map) on screen.
//   - Radiance mode: value * 2^exposure_ev, then the sRGB transfer curve, clipped to [0, 1].
//   - Normals mode: false colour of a unit-vector map, (n + 1) / 2 per channel (x red, y green,
//     z blue), exposure ignored.
//   - Height mode (one-channel maps such as results/height_um.exr): the values from the low to the
//     high end of the range coloured by OpenCV's viridis scale, with a colour bar labelled in the
//     map's units (µm for a file named *_um*); exposure ignored.
// Non-finite pixels are drawn magenta in every mode so they can't pass unnoticed.
// Files are read on a worker thread (the GUI never waits): OpenEXR by its content (md::readExr),
// anything else through OpenCV's imgcodecs (PNG, TIFF, JPEG: 8-bit as sRGB, 16-bit as linear
// [0, 1]). Images in memory are CV_32FC1 or CV_32FC3 in RGB order, like all of core/.
// The canvas zooms with the wheel (double-click: fit to the panel) and pans by dragging.
#include <QFutureWatcher>
#include <QImage>
#include <QWidget>
#include <utility>
#include <opencv2/core.hpp>

class QComboBox;
class QLabel;
class QSlider;
class QDoubleSpinBox;

namespace md::widgets {

enum class ImageDisplayMode { Radiance = 0, Normals = 1, Height = 2 };

struct ImageDisplayOptions {
  ImageDisplayMode mode = ImageDisplayMode::Radiance;
  double exposure_ev = 0.0;  // Radiance: multiply by 2^exposure_ev before the sRGB curve
  // Height: `height_lo` maps to the scale's low end, `height_hi` to its high end (clamped beyond);
  // height_lo >= height_hi: the image's finite range.
  double height_lo = 0.0, height_hi = 0.0;
};

// The display conversion (pure, any thread). Throws md::InputError for an image that is not
// CV_32FC1/CV_32FC3, or a one-channel image in Normals mode, or a three-channel one in Height mode.
QImage toDisplayImage(const cv::Mat& linear, const ImageDisplayOptions& options);

// The smallest and largest finite value of a one-channel float image ({0, 0} when it has none).
std::pair<double, double> finiteRange(const cv::Mat& oneChannel);

// The height scale's colour at t in [0, 1] (clamped): OpenCV's viridis colour map.
QColor heightScaleColour(double t);

// Reads an image file for the view (any thread): OpenEXR when its content is OpenEXR, else through
// OpenCV (8-bit as sRGB, decoded to linear; 16-bit divided by 65535). Sets *displayReferred for
// 8-bit files (shown at exposure 0). Throws md::Error naming the file and what it found.
cv::Mat readViewImage(const std::string& path, bool* displayReferred = nullptr);

// The exposure (EV) that maps the 99th percentile of the finite luminance to display white; 0 for
// an empty or all-black image.
double autoExposure_ev(const cv::Mat& linear);

class ImageCanvas;

class ImageView : public QWidget {
  Q_OBJECT
public:
  explicit ImageView(QWidget* parent = nullptr);
  ~ImageView() override;

  // Shows `linear` (copied). Throws md::InputError as toDisplayImage does.
  void setImage(const cv::Mat& linear, const QString& title = {});
  // Reads an image file on a worker thread; emits imageLoaded or loadFailed (also logged to
  // md::log). Files whose name contains "normal" open in Normals mode, one-channel files whose
  // name contains "height" in Height mode, others auto-exposed (autoExpose()). keepView: the mode,
  // exposure, zoom and pan stay as they are when the new image has the same size and channels
  // (a result rewritten by a processing step is shown again as it was viewed).
  void openFile(const QString& path, bool keepView = false);
  void clear();

  const cv::Mat& image() const { return image_; }
  // The file shown (empty for an image given by setImage, or none).
  QString path() const { return path_; }
  // The units of the shown height map ("µm"; empty when unknown) and its scale's range.
  QString heightUnits() const { return heightUnits_; }
  std::pair<double, double> heightRange() const { return {options_.height_lo, options_.height_hi}; }
  QString infoText() const;
  QImage displayedImage() const { return display_; }
  QString title() const { return title_; }
  bool isLoading() const;
  // The canvas (for tests: a click at a widget position there).
  QWidget* canvas() const;

  void setMode(ImageDisplayMode mode);
  ImageDisplayMode mode() const { return options_.mode; }
  void setExposure(double ev);
  double exposure() const { return options_.exposure_ev; }
  // Sets the exposure to autoExposure_ev(image()).
  void autoExpose();
  // The canvas' zoom (1 = the image fits the panel) and pan (widget pixels from the centred image).
  double zoom() const;
  QPointF pan() const;
  void setZoom(double zoom);
  void setPan(const QPointF& pan);

signals:
  void imageLoaded(const QString& path);
  void loadFailed(const QString& path, const QString& message);
  void pixelHovered(int x, int y);
  // A left click on pixel (x, y) of the shown image (the Fit Inspector inspects it).
  void pixelClicked(int x, int y);

protected:
  void changeEvent(QEvent* e) override;

private:
  void refresh();
  void retranslate();
  void applyLoaded(const cv::Mat& image, const QString& path, bool displayReferred, bool keepView);
  void showPixel(int x, int y);
  QString heightValue(double v) const;  // in the locale's format, with the units

  struct Loaded {
    cv::Mat image;
    QString error;
    bool displayReferred = false;
  };
  cv::Mat image_;
  QImage display_;
  QString title_;
  QString path_;
  QString heightUnits_;
  QString pendingPath_;
  bool pendingKeepView_ = false;
  ImageDisplayOptions options_;
  ImageCanvas* canvas_;
  QComboBox* modeCombo_;
  QSlider* exposureSlider_;
  QDoubleSpinBox* exposureSpin_;
  QLabel* exposureLabel_;
  QLabel* info_;
  QFutureWatcher<Loaded>* watcher_;
  bool updating_ = false;
};

}  // namespace md::widgets
