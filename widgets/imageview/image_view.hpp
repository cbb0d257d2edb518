#pragma once
// ImageView: shows a linear HDR image (an hdr/*.exr of a session, a result map) on screen.
//   - Radiance mode: value * 2^exposure_ev, then the sRGB transfer curve, clipped to [0, 1].
//   - Normals mode: false colour of a unit-vector map, (n + 1) / 2 per channel (x red, y green,
//     z blue), exposure ignored.
// Non-finite pixels are drawn magenta in both modes so they can't pass unnoticed.
// Files are read with md::readExr (core/image/exr_io.hpp) on a worker thread; the GUI never waits.
// Images in memory are CV_32FC1 or CV_32FC3 in RGB order, like all of core/.
#include <QFutureWatcher>
#include <QImage>
#include <QWidget>
#include <opencv2/core.hpp>

class QComboBox;
class QLabel;
class QSlider;
class QDoubleSpinBox;

namespace md::widgets {

enum class ImageDisplayMode { Radiance = 0, Normals = 1 };

struct ImageDisplayOptions {
  ImageDisplayMode mode = ImageDisplayMode::Radiance;
  double exposure_ev = 0.0;  // Radiance: multiply by 2^exposure_ev before the sRGB curve
};

// The display conversion (pure, any thread). Throws md::InputError for an image that is not
// CV_32FC1/CV_32FC3, or a one-channel image in Normals mode.
QImage toDisplayImage(const cv::Mat& linear, const ImageDisplayOptions& options);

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
  // Reads an EXR on a worker thread; emits imageLoaded or loadFailed (also logged to md::log).
  // Files whose name contains "normal" open in Normals mode, others auto-exposed (autoExpose()).
  void openFile(const QString& path);
  void clear();

  const cv::Mat& image() const { return image_; }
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
  void showPixel(int x, int y);

  struct Loaded {
    cv::Mat image;
    QString error;
  };
  cv::Mat image_;
  QImage display_;
  QString title_;
  QString pendingPath_;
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
