#include "widgets/imageview/image_view.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QPushButton>
#include <QSlider>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <vector>

#include "core/image/exr_io.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::widgets {

namespace {

// sRGB encoding of [0, 1] linear values, tabulated (4096 steps is below 8-bit display resolution
// everywhere except the first few codes, which the linear toe covers exactly).
const std::array<uint8_t, 4097>& srgbTable() {
  static const std::array<uint8_t, 4097> table = [] {
    std::array<uint8_t, 4097> t{};
    for (int i = 0; i <= 4096; ++i) {
      const double v = i / 4096.0;
      const double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
      t[static_cast<size_t>(i)] = static_cast<uint8_t>(std::lround(std::clamp(s, 0.0, 1.0) * 255.0));
    }
    return t;
  }();
  return table;
}

inline uint8_t encodeSrgb(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  return srgbTable()[static_cast<size_t>(v * 4096.0f + 0.5f)];
}

inline uint8_t encodeUnit(float n) {  // [-1, 1] -> [0, 255]
  return static_cast<uint8_t>(std::lround(std::clamp((n + 1.0f) * 0.5f, 0.0f, 1.0f) * 255.0f));
}

}  // namespace

QImage toDisplayImage(const cv::Mat& linear, const ImageDisplayOptions& options) {
  if (linear.empty()) return {};
  if (linear.type() != CV_32FC1 && linear.type() != CV_32FC3)
    throw md::InputError("image view", "image", "expected a linear float image (CV_32FC1 or CV_32FC3)");
  const int ch = linear.channels();
  if (options.mode == ImageDisplayMode::Normals && ch != 3)
    throw md::InputError("image view", "mode", "a normal map needs three channels (x, y, z)");
  QImage out(linear.cols, linear.rows, QImage::Format_RGB888);
  const float gain = static_cast<float>(std::exp2(options.exposure_ev));
  for (int y = 0; y < linear.rows; ++y) {
    const float* src = linear.ptr<float>(y);
    uint8_t* dst = out.scanLine(y);
    for (int x = 0; x < linear.cols; ++x, src += ch, dst += 3) {
      const float r = src[0], g = ch == 3 ? src[1] : src[0], b = ch == 3 ? src[2] : src[0];
      if (!std::isfinite(r) || !std::isfinite(g) || !std::isfinite(b)) {
        dst[0] = 255, dst[1] = 0, dst[2] = 255;
        continue;
      }
      if (options.mode == ImageDisplayMode::Normals) {
        dst[0] = encodeUnit(r), dst[1] = encodeUnit(g), dst[2] = encodeUnit(b);
      } else {
        dst[0] = encodeSrgb(r * gain), dst[1] = encodeSrgb(g * gain), dst[2] = encodeSrgb(b * gain);
      }
    }
  }
  return out;
}

double autoExposure_ev(const cv::Mat& linear) {
  if (linear.empty() || (linear.type() != CV_32FC1 && linear.type() != CV_32FC3)) return 0.0;
  const int ch = linear.channels();
  std::vector<float> lum;
  lum.reserve(static_cast<size_t>(linear.total()));
  for (int y = 0; y < linear.rows; ++y) {
    const float* p = linear.ptr<float>(y);
    for (int x = 0; x < linear.cols; ++x, p += ch) {
      const float l = ch == 3 ? 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2] : p[0];
      if (std::isfinite(l) && l > 0.0f) lum.push_back(l);
    }
  }
  if (lum.empty()) return 0.0;
  auto k = lum.begin() + static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(lum.size() - 1));
  std::nth_element(lum.begin(), k, lum.end());
  return std::clamp(-std::log2(static_cast<double>(*k)), -40.0, 40.0);
}

// ---------------- the canvas: fit-to-window display, wheel zoom, hover readout ----------------

class ImageCanvas : public QWidget {
public:
  explicit ImageCanvas(QWidget* parent) : QWidget(parent) {
    setMouseTracking(true);
    setMinimumSize(120, 90);
    setAutoFillBackground(false);
    setObjectName(QStringLiteral("imageCanvas"));
  }
  void setImage(const QImage& img) {
    if (img.size() != image_.size()) zoom_ = 1.0;
    image_ = img;
    update();
  }
  std::function<void(int, int)> onHover;
  std::function<void(int, int)> onClick;

protected:
  QRectF target() const {
    if (image_.isNull()) return {};
    const double s = std::min(width() / double(image_.width()), height() / double(image_.height())) * zoom_;
    const QSizeF sz(image_.width() * s, image_.height() * s);
    return QRectF(QPointF((width() - sz.width()) / 2, (height() - sz.height()) / 2), sz);
  }
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.fillRect(rect(), QColor(40, 42, 46));
    if (image_.isNull()) {
      p.setPen(QColor(170, 170, 170));
      p.drawText(rect(), Qt::AlignCenter, ImageView::tr("No image"));
      return;
    }
    p.setRenderHint(QPainter::SmoothPixmapTransform, zoom_ * width() < image_.width() * 2);
    p.drawImage(target(), image_);
  }
  void wheelEvent(QWheelEvent* e) override {
    zoom_ = std::clamp(zoom_ * (e->angleDelta().y() > 0 ? 1.25 : 0.8), 0.1, 64.0);
    update();
  }
  void mouseDoubleClickEvent(QMouseEvent*) override {
    zoom_ = 1.0;
    update();
  }
  void mouseMoveEvent(QMouseEvent* e) override {
    int x, y;
    if (onHover && pixelAt(e->position(), x, y)) onHover(x, y);
  }
  void mousePressEvent(QMouseEvent* e) override {
    int x, y;
    if (e->button() == Qt::LeftButton && onClick && pixelAt(e->position(), x, y)) onClick(x, y);
  }

public:
  // The image pixel under widget position `pos` (false outside the image).
  bool pixelAt(const QPointF& pos, int& x, int& y) const {
    const QRectF t = target();
    if (t.isEmpty()) return false;
    x = static_cast<int>(std::floor((pos.x() - t.left()) / t.width() * image_.width()));
    y = static_cast<int>(std::floor((pos.y() - t.top()) / t.height() * image_.height()));
    return x >= 0 && y >= 0 && x < image_.width() && y < image_.height();
  }

private:
  QImage image_;
  double zoom_ = 1.0;
};

// ---------------- ImageView ----------------

ImageView::ImageView(QWidget* parent) : QWidget(parent) {
  canvas_ = new ImageCanvas(this);
  canvas_->onHover = [this](int x, int y) { showPixel(x, y); };
  canvas_->onClick = [this](int x, int y) { emit pixelClicked(x, y); };
  modeCombo_ = new QComboBox(this);
  modeCombo_->setObjectName(QStringLiteral("imageMode"));
  modeCombo_->addItem(QString(), static_cast<int>(ImageDisplayMode::Radiance));
  modeCombo_->addItem(QString(), static_cast<int>(ImageDisplayMode::Normals));
  exposureLabel_ = new QLabel(this);
  exposureSlider_ = new QSlider(Qt::Horizontal, this);
  exposureSlider_->setObjectName(QStringLiteral("exposureSlider"));
  exposureSlider_->setRange(-400, 400);  // tenths of a stop
  exposureSlider_->setMinimumWidth(90);
  exposureSpin_ = new QDoubleSpinBox(this);
  exposureSpin_->setRange(-40.0, 40.0);
  exposureSpin_->setSingleStep(0.1);
  exposureSpin_->setDecimals(1);
  auto* autoButton = new QPushButton(this);
  autoButton->setObjectName(QStringLiteral("autoExposure"));
  info_ = new QLabel(this);
  info_->setTextInteractionFlags(Qt::TextSelectableByMouse);

  auto* bar = new QHBoxLayout;
  bar->setContentsMargins(0, 0, 0, 0);
  bar->addWidget(modeCombo_);
  bar->addWidget(exposureLabel_);
  bar->addWidget(exposureSlider_, 1);
  bar->addWidget(exposureSpin_);
  bar->addWidget(autoButton);
  auto* lay = new QVBoxLayout(this);
  lay->setContentsMargins(2, 2, 2, 2);
  lay->addLayout(bar);
  lay->addWidget(canvas_, 1);
  lay->addWidget(info_);

  connect(modeCombo_, &QComboBox::currentIndexChanged, this,
          [this](int i) { setMode(static_cast<ImageDisplayMode>(modeCombo_->itemData(i).toInt())); });
  connect(exposureSlider_, &QSlider::valueChanged, this, [this](int v) { setExposure(v / 10.0); });
  connect(exposureSpin_, &QDoubleSpinBox::valueChanged, this, [this](double v) { setExposure(v); });
  connect(autoButton, &QPushButton::clicked, this, &ImageView::autoExpose);

  watcher_ = new QFutureWatcher<Loaded>(this);
  connect(watcher_, &QFutureWatcher<Loaded>::finished, this, [this] {
    const Loaded r = watcher_->result();
    const QString path = pendingPath_;
    if (!r.error.isEmpty()) {
      md::log::error("studio.image", r.error.toStdString());
      emit loadFailed(path, r.error);
      return;
    }
    if (QFileInfo(path).fileName().contains(QStringLiteral("normal"), Qt::CaseInsensitive) && r.image.channels() == 3)
      options_.mode = ImageDisplayMode::Normals;
    else
      options_.mode = ImageDisplayMode::Radiance;
    try {
      setImage(r.image, QFileInfo(path).fileName());
      // HDR values are radiance per second of exposure: start from an exposure that shows them.
      if (options_.mode == ImageDisplayMode::Radiance) autoExpose();
    } catch (const md::Error& e) {
      md::log::error("studio.image", path.toStdString() + ": " + e.what());
      emit loadFailed(path, QString::fromStdString(e.what()));
      return;
    }
    emit imageLoaded(path);
  });
  retranslate();
  refresh();
}

ImageView::~ImageView() {
  // A running read finishes on its own; we only stop listening.
  watcher_->disconnect(this);
  watcher_->waitForFinished();
}

bool ImageView::isLoading() const { return watcher_->isRunning(); }

QWidget* ImageView::canvas() const { return canvas_; }

void ImageView::setImage(const cv::Mat& linear, const QString& title) {
  if (!linear.empty() && linear.type() != CV_32FC1 && linear.type() != CV_32FC3)
    throw md::InputError(title.toStdString(), "image", "expected a linear float image (CV_32FC1 or CV_32FC3)");
  if (options_.mode == ImageDisplayMode::Normals && linear.channels() != 3) options_.mode = ImageDisplayMode::Radiance;
  image_ = linear.clone();
  title_ = title;
  refresh();
}

void ImageView::openFile(const QString& path) {
  pendingPath_ = path;
  const std::string p = path.toStdString();
  watcher_->setFuture(QtConcurrent::run([p]() -> Loaded {
    try {
      return {md::readExr(p), {}};
    } catch (const std::exception& e) {
      return {{}, QString::fromStdString(e.what())};
    }
  }));
}

void ImageView::clear() {
  image_.release();
  title_.clear();
  refresh();
}

void ImageView::setMode(ImageDisplayMode mode) {
  if (updating_) return;
  if (mode == ImageDisplayMode::Normals && !image_.empty() && image_.channels() != 3) mode = ImageDisplayMode::Radiance;
  if (mode == options_.mode) return;
  options_.mode = mode;
  refresh();
}

void ImageView::setExposure(double ev) {
  if (updating_) return;
  ev = std::clamp(ev, -40.0, 40.0);
  if (std::abs(ev - options_.exposure_ev) < 1e-9) return;
  options_.exposure_ev = ev;
  refresh();
}

void ImageView::autoExpose() { setExposure(std::round(autoExposure_ev(image_) * 10.0) / 10.0); }

void ImageView::refresh() {
  updating_ = true;
  modeCombo_->setCurrentIndex(static_cast<int>(options_.mode));
  exposureSlider_->setValue(static_cast<int>(std::lround(options_.exposure_ev * 10.0)));
  exposureSpin_->setValue(options_.exposure_ev);
  const bool radiance = options_.mode == ImageDisplayMode::Radiance;
  exposureSlider_->setEnabled(radiance);
  exposureSpin_->setEnabled(radiance);
  updating_ = false;
  display_ = image_.empty() ? QImage() : toDisplayImage(image_, options_);
  canvas_->setImage(display_);
  if (image_.empty())
    info_->setText(tr("No image"));
  else
    info_->setText(tr("%1  %2 x %3, %4 channel(s)").arg(title_).arg(image_.cols).arg(image_.rows).arg(image_.channels()));
}

void ImageView::showPixel(int x, int y) {
  if (image_.empty() || x < 0 || y < 0 || x >= image_.cols || y >= image_.rows) return;
  QString v;
  if (image_.channels() == 3) {
    const cv::Vec3f p = image_.at<cv::Vec3f>(y, x);
    v = QStringLiteral("%1, %2, %3").arg(p[0], 0, 'g', 5).arg(p[1], 0, 'g', 5).arg(p[2], 0, 'g', 5);
  } else {
    v = QString::number(image_.at<float>(y, x), 'g', 5);
  }
  info_->setText(tr("%1  pixel (%2, %3): %4").arg(title_).arg(x).arg(y).arg(v));
  emit pixelHovered(x, y);
}

void ImageView::retranslate() {
  modeCombo_->setItemText(0, tr("Radiance (sRGB)"));
  modeCombo_->setItemText(1, tr("Normals (false colour)"));
  exposureLabel_->setText(tr("Exposure (EV):"));
  if (auto* b = findChild<QPushButton*>(QStringLiteral("autoExposure"))) b->setText(tr("Auto"));
  refresh();
}

void ImageView::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QWidget::changeEvent(e);
}

}  // namespace md::widgets
