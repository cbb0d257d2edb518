#include "widgets/imageview/image_view.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QLocale>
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
#include <fstream>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <vector>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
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

const std::array<QRgb, 256>& viridis() {
  static const std::array<QRgb, 256> table = [] {
    cv::Mat ramp(1, 256, CV_8U);
    for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(0, i) = static_cast<uint8_t>(i);
    cv::Mat bgr;
    cv::applyColorMap(ramp, bgr, cv::COLORMAP_VIRIDIS);
    std::array<QRgb, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const cv::Vec3b c = bgr.at<cv::Vec3b>(0, i);
      t[static_cast<size_t>(i)] = qRgb(c[2], c[1], c[0]);
    }
    return t;
  }();
  return table;
}

QRgb heightRgb(double t) {
  return viridis()[static_cast<size_t>(std::lround(std::clamp(t, 0.0, 1.0) * 255.0))];
}

// The first bytes of an OpenEXR file.
bool looksLikeExr(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  unsigned char m[4] = {0, 0, 0, 0};
  f.read(reinterpret_cast<char*>(m), 4);
  return f.gcount() == 4 && m[0] == 0x76 && m[1] == 0x2f && m[2] == 0x31 && m[3] == 0x01;
}

}  // namespace

std::pair<double, double> finiteRange(const cv::Mat& m) {
  if (m.empty() || m.type() != CV_32FC1) return {0.0, 0.0};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int y = 0; y < m.rows; ++y) {
    const float* p = m.ptr<float>(y);
    for (int x = 0; x < m.cols; ++x)
      if (std::isfinite(p[x])) lo = std::min(lo, double(p[x])), hi = std::max(hi, double(p[x]));
  }
  if (lo > hi) return {0.0, 0.0};
  return {lo, hi};
}

QColor heightScaleColour(double t) { return QColor(heightRgb(t)); }

cv::Mat readViewImage(const std::string& path, bool* displayReferred) {
  if (displayReferred) *displayReferred = false;
  if (looksLikeExr(path)) return md::readExr(path);
  cv::Mat img;
  try {
    img = md::readImageAnyDepth(path);
  } catch (const md::Error& e) {
    throw md::InputError(path, {}, "not an image the Image panel can read (OpenEXR, PNG, TIFF or JPEG): " +
                                       std::string(e.what()));
  }
  if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_RGBA2RGB);
  cv::Mat f;
  switch (img.depth()) {
    case CV_8U: {
      img.convertTo(f, CV_32F, 1.0 / 255.0);
      // 8-bit files are display images (previews, screenshots): sRGB-decode them to linear
      f.forEach<float>([](float& v, const int*) {
        v = v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
      });
      if (displayReferred) *displayReferred = true;
      break;
    }
    case CV_16U: img.convertTo(f, CV_32F, 1.0 / 65535.0); break;
    case CV_32F: f = img; break;
    default: img.convertTo(f, CV_32F); break;
  }
  if (f.channels() != 1 && f.channels() != 3)
    throw md::InputError(path, {}, "has " + std::to_string(f.channels()) + " channels; the Image panel shows 1 or 3");
  return f;
}

QImage toDisplayImage(const cv::Mat& linear, const ImageDisplayOptions& options) {
  if (linear.empty()) return {};
  if (linear.type() != CV_32FC1 && linear.type() != CV_32FC3)
    throw md::InputError("image view", "image", "expected a linear float image (CV_32FC1 or CV_32FC3)");
  const int ch = linear.channels();
  if (options.mode == ImageDisplayMode::Normals && ch != 3)
    throw md::InputError("image view", "mode", "a normal map needs three channels (x, y, z)");
  if (options.mode == ImageDisplayMode::Height && ch != 1)
    throw md::InputError("image view", "mode", "a height map has one channel");
  QImage out(linear.cols, linear.rows, QImage::Format_RGB888);
  if (options.mode == ImageDisplayMode::Height) {
    auto [lo, hi] = options.height_lo < options.height_hi ? std::pair{options.height_lo, options.height_hi}
                                                          : finiteRange(linear);
    const double span = hi > lo ? hi - lo : 1.0;
    for (int y = 0; y < linear.rows; ++y) {
      const float* src = linear.ptr<float>(y);
      uint8_t* dst = out.scanLine(y);
      for (int x = 0; x < linear.cols; ++x, dst += 3) {
        if (!std::isfinite(src[x])) {
          dst[0] = 255, dst[1] = 0, dst[2] = 255;
          continue;
        }
        const QRgb c = heightRgb((src[x] - lo) / span);
        dst[0] = static_cast<uint8_t>(qRed(c)), dst[1] = static_cast<uint8_t>(qGreen(c)), dst[2] = static_cast<uint8_t>(qBlue(c));
      }
    }
    return out;
  }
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

// ---------------- the canvas: fit-to-window display, wheel zoom, drag pan, hover readout ----------------

class ImageCanvas : public QWidget {
public:
  explicit ImageCanvas(QWidget* parent) : QWidget(parent) {
    setMouseTracking(true);
    setMinimumSize(120, 90);
    setAutoFillBackground(false);
    setObjectName(QStringLiteral("imageCanvas"));
  }
  void setImage(const QImage& img, bool keepView) {
    if (!keepView || img.size() != image_.size()) zoom_ = 1.0, pan_ = {};
    image_ = img;
    update();
  }
  // Height mode: the colour bar at the right, labelled lo / hi (already formatted, with units).
  void setScale(bool shown, const QString& lo, const QString& hi, const QString& units) {
    scale_ = shown, lo_ = lo, hi_ = hi, units_ = units;
    update();
  }
  double zoom() const { return zoom_; }
  QPointF pan() const { return pan_; }
  void setZoom(double z) {
    zoom_ = std::clamp(z, 0.1, 64.0);
    update();
  }
  void setPan(const QPointF& p) {
    pan_ = p;
    update();
  }
  std::function<void(int, int)> onHover;
  std::function<void(int, int)> onClick;

protected:
  int scaleWidth() const { return scale_ ? std::max(64, fontMetrics().horizontalAdvance(hi_) + 30) : 0; }
  QRectF target() const {
    if (image_.isNull()) return {};
    const double w = std::max(1, width() - scaleWidth());
    const double s = std::min(w / double(image_.width()), height() / double(image_.height())) * zoom_;
    const QSizeF sz(image_.width() * s, image_.height() * s);
    return QRectF(QPointF((w - sz.width()) / 2 + pan_.x(), (height() - sz.height()) / 2 + pan_.y()), sz);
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
    if (!scale_) return;
    // the colour bar: the scale's high end at the top, with its labels and units
    const int sw = scaleWidth(), fh = fontMetrics().height();
    const QRect bar(width() - sw + 6, fh + 4, 14, std::max(10, height() - 2 * fh - 8));
    p.fillRect(QRect(width() - sw, 0, sw, height()), QColor(40, 42, 46));
    for (int y = 0; y < bar.height(); ++y) {
      p.setPen(heightScaleColour(1.0 - double(y) / std::max(1, bar.height() - 1)));
      p.drawLine(bar.left(), bar.top() + y, bar.right(), bar.top() + y);
    }
    p.setPen(QColor(220, 220, 220));
    p.drawRect(bar.adjusted(0, 0, -1, -1));
    p.drawText(QPoint(bar.right() + 4, bar.top() + fh / 2), hi_);
    p.drawText(QPoint(bar.right() + 4, bar.bottom() + fh / 4), lo_);
    p.drawText(QPoint(width() - sw + 4, fh), units_);
  }
  void wheelEvent(QWheelEvent* e) override {
    const double f = e->angleDelta().y() > 0 ? 1.25 : 0.8;
    const double z = std::clamp(zoom_ * f, 0.1, 64.0);
    pan_ *= z / zoom_;  // zoom about the panel's centre
    zoom_ = z;
    update();
  }
  void mouseDoubleClickEvent(QMouseEvent*) override {
    zoom_ = 1.0;
    pan_ = {};
    update();
  }
  void mouseMoveEvent(QMouseEvent* e) override {
    if (pressed_ && (e->buttons() & Qt::LeftButton)) {
      const QPointF d = e->position() - pressAt_;
      if (dragging_ || d.manhattanLength() > 4) {
        dragging_ = true;
        pan_ = panAtPress_ + d;
        update();
      }
      return;
    }
    int x, y;
    if (onHover && pixelAt(e->position(), x, y)) onHover(x, y);
  }
  void mousePressEvent(QMouseEvent* e) override {
    if (e->button() != Qt::LeftButton) return;
    pressed_ = true, dragging_ = false;
    pressAt_ = e->position(), panAtPress_ = pan_;
  }
  // A left click (pressed and released without dragging) picks the pixel.
  void mouseReleaseEvent(QMouseEvent* e) override {
    if (e->button() != Qt::LeftButton || !pressed_) return;
    pressed_ = false;
    if (dragging_) {
      dragging_ = false;
      return;
    }
    int x, y;
    if (onClick && pixelAt(e->position(), x, y)) onClick(x, y);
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
  QPointF pan_, pressAt_, panAtPress_;
  bool pressed_ = false, dragging_ = false;
  bool scale_ = false;
  QString lo_, hi_, units_;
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
  modeCombo_->addItem(QString(), static_cast<int>(ImageDisplayMode::Height));
  exposureLabel_ = new QLabel(this);
  exposureSlider_ = new QSlider(Qt::Horizontal, this);
  exposureSlider_->setObjectName(QStringLiteral("exposureSlider"));
  exposureSlider_->setRange(-400, 400);  // tenths of a stop
  exposureSlider_->setMinimumWidth(50);
  // a narrow tool bar, so the panel fits beside the others in a 1000 px window
  modeCombo_->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
  modeCombo_->setMinimumContentsLength(12);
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
    try {
      applyLoaded(r.image, path, r.displayReferred, pendingKeepView_);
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
  if (options_.mode == ImageDisplayMode::Height && linear.channels() != 1) options_.mode = ImageDisplayMode::Radiance;
  image_ = linear.clone();
  title_ = title;
  path_.clear();
  heightUnits_.clear();
  options_.height_lo = options_.height_hi = 0.0;
  refresh();
}

void ImageView::applyLoaded(const cv::Mat& image, const QString& path, bool displayReferred, bool keepView) {
  const QString name = QFileInfo(path).fileName();
  const bool same = keepView && !image_.empty() && image.size() == image_.size() && image.channels() == image_.channels();
  const ImageDisplayOptions kept = options_;
  if (!same) {
    if (name.contains(QStringLiteral("normal"), Qt::CaseInsensitive) && image.channels() == 3)
      options_.mode = ImageDisplayMode::Normals;
    else if (name.contains(QStringLiteral("height"), Qt::CaseInsensitive) && image.channels() == 1)
      options_.mode = ImageDisplayMode::Height;
    else
      options_.mode = ImageDisplayMode::Radiance;
  }
  if (!image.empty() && image.type() != CV_32FC1 && image.type() != CV_32FC3)
    throw md::InputError(path.toStdString(), "image", "expected a linear float image (CV_32FC1 or CV_32FC3)");
  image_ = image.clone();
  title_ = name;
  path_ = path;
  // a height map's units: µm for results/height_um.exr (and other *_um* maps)
  heightUnits_ = name.contains(QStringLiteral("_um"), Qt::CaseInsensitive) ? QStringLiteral("µm") : QString();
  const auto range = image_.channels() == 1 ? finiteRange(image_) : std::pair{0.0, 0.0};
  options_.height_lo = range.first, options_.height_hi = range.second;
  if (same) {
    options_.mode = kept.mode;
    options_.exposure_ev = kept.exposure_ev;
  } else if (options_.mode == ImageDisplayMode::Radiance) {
    // HDR values are radiance per second of exposure: start from an exposure that shows them
    // (8-bit display images as they are).
    options_.exposure_ev = displayReferred ? 0.0 : std::round(autoExposure_ev(image_) * 10.0) / 10.0;
  }
  refresh();
}

void ImageView::openFile(const QString& path, bool keepView) {
  pendingPath_ = path;
  pendingKeepView_ = keepView;
  const std::string p = path.toStdString();
  watcher_->setFuture(QtConcurrent::run([p]() -> Loaded {
    try {
      Loaded l;
      l.image = readViewImage(p, &l.displayReferred);
      return l;
    } catch (const std::exception& e) {
      return {{}, QString::fromStdString(e.what()), false};
    }
  }));
}

void ImageView::clear() {
  image_.release();
  title_.clear();
  path_.clear();
  heightUnits_.clear();
  refresh();
}

double ImageView::zoom() const { return canvas_->zoom(); }
QPointF ImageView::pan() const { return canvas_->pan(); }
void ImageView::setZoom(double zoom) { canvas_->setZoom(zoom); }
void ImageView::setPan(const QPointF& pan) { canvas_->setPan(pan); }
QString ImageView::infoText() const { return info_->text(); }

void ImageView::setMode(ImageDisplayMode mode) {
  if (updating_) return;
  if (mode == ImageDisplayMode::Normals && !image_.empty() && image_.channels() != 3) mode = ImageDisplayMode::Radiance;
  if (mode == ImageDisplayMode::Height && !image_.empty() && image_.channels() != 1) mode = ImageDisplayMode::Radiance;
  if (mode == ImageDisplayMode::Height && options_.height_lo >= options_.height_hi) {
    const auto range = finiteRange(image_);
    options_.height_lo = range.first, options_.height_hi = range.second;
  }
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
  canvas_->setImage(display_, true);  // zoom and pan reset when the size changes
  const bool height = options_.mode == ImageDisplayMode::Height && !image_.empty();
  canvas_->setScale(height, heightValue(options_.height_lo), heightValue(options_.height_hi),
                    heightUnits_.isEmpty() ? tr("height") : heightUnits_);
  if (image_.empty())
    info_->setText(tr("No image"));
  else if (height)
    info_->setText(tr("%1  %2 x %3; height %4 to %5").arg(title_).arg(image_.cols).arg(image_.rows)
                       .arg(heightValue(options_.height_lo), heightValue(options_.height_hi)));
  else
    info_->setText(tr("%1  %2 x %3, %4 channel(s)").arg(title_).arg(image_.cols).arg(image_.rows).arg(image_.channels()));
}

QString ImageView::heightValue(double v) const {
  const QString n = QLocale().toString(v, 'f', std::abs(options_.height_hi - options_.height_lo) < 10 ? 2 : 1);
  return heightUnits_.isEmpty() ? n : n + QStringLiteral(" ") + heightUnits_;
}

void ImageView::showPixel(int x, int y) {
  if (image_.empty() || x < 0 || y < 0 || x >= image_.cols || y >= image_.rows) return;
  const QLocale loc;
  QString v;
  if (image_.channels() == 3) {
    const cv::Vec3f p = image_.at<cv::Vec3f>(y, x);
    v = QStringLiteral("%1; %2; %3").arg(loc.toString(p[0], 'g', 5), loc.toString(p[1], 'g', 5), loc.toString(p[2], 'g', 5));
  } else if (options_.mode == ImageDisplayMode::Height) {
    v = heightValue(image_.at<float>(y, x));
  } else {
    v = loc.toString(image_.at<float>(y, x), 'g', 5);
  }
  info_->setText(tr("%1  pixel (%2, %3): %4").arg(title_).arg(x).arg(y).arg(v));
  emit pixelHovered(x, y);
}

void ImageView::retranslate() {
  modeCombo_->setItemText(0, tr("Radiance (sRGB)"));
  modeCombo_->setItemText(1, tr("Normals (false colour)"));
  modeCombo_->setItemText(2, tr("Height (colour scale)"));
  exposureLabel_->setText(tr("EV:"));
  exposureSlider_->setToolTip(tr("Exposure in stops (EV) for radiance images"));
  exposureSpin_->setToolTip(exposureSlider_->toolTip());
  if (auto* b = findChild<QPushButton*>(QStringLiteral("autoExposure"))) b->setText(tr("Auto"));
  refresh();
}

void ImageView::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QWidget::changeEvent(e);
}

}  // namespace md::widgets
