#include "widgets/liveview/live_view.hpp"


#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QEvent>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QPushButton>
#include <QThread>
#include <QTimer>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string_view>
#include <vector>

#include "core/image/exr_io.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::widgets {

namespace {

const char* kLogModule = "studio.liveview";
constexpr double kMinZoom = 1.0 / 64.0;
constexpr double kMaxZoom = 64.0;

QElapsedTimer& liveClock() {
  static QElapsedTimer t = [] {
    QElapsedTimer e;
    e.start();
    return e;
  }();
  return t;
}

std::filesystem::path toPath(const QString& path) { return std::filesystem::path(QFile::encodeName(path).toStdString()); }

// 1, 2 or 5 times a power of ten, at most `v` (v > 0).
double niceBelow(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= v) return m * p;
  return p;
}

}  // namespace

QImage toQImage(const LiveImage& live) {
  if (live.bgra.empty() || live.bgra.type() != CV_8UC4) return {};
  auto* keep = new cv::Mat(live.bgra);  // keeps the pixels alive as long as the QImage shares them
  const QImage img(static_cast<const uchar*>(keep->data), keep->cols, keep->rows, static_cast<qsizetype>(keep->step),
#if Q_BYTE_ORDER == Q_LITTLE_ENDIAN
                   QImage::Format_RGB32,
#else
                   QImage::Format_RGBA8888,
#endif
                   [](void* p) { delete static_cast<cv::Mat*>(p); }, keep);
#if Q_BYTE_ORDER == Q_LITTLE_ENDIAN
  return img;
#else
  return img.rgbSwapped();
#endif
}

// ---------------- the canvas: the picture with zoom and pan, the region, the scale bar ----------------

class LiveCanvas : public QWidget {
public:
  explicit LiveCanvas(QWidget* parent) : QWidget(parent) {
    setObjectName(QStringLiteral("liveCanvas"));
    setMinimumSize(160, 120);
    setMouseTracking(false);
    setFocusPolicy(Qt::WheelFocus);
  }

  std::function<void()> onViewChanged;  // the zoom changed (a new decimation step may be needed)

  void setPicture(const QImage& img, const LiveImage& live, bool still) {
    const QSize frame(live.frame_width, live.frame_height);
    const bool resized = frame != frame_;
    image_ = img;
    step_ = std::max(1, live.step);
    frame_ = frame;
    roi_ = QRect(live.focus_roi.x, live.focus_roi.y, live.focus_roi.width, live.focus_roi.height);
    still_ = still;
    if (resized) {
      if (fit_) fitNow();
      else centre_ = clampCentre(centre_);
    }
    update();
  }
  void setPitch(double um) {
    pitch_um_ = um;
    update();
  }
  void setStillText(const QString& s) {
    still_text_ = s;
    update();
  }
  void setEmptyText(const QString& s) {
    empty_text_ = s;
    update();
  }

  double zoom() const { return fit_ ? fitZoom(frame_) : zoom_; }
  // The zoom a frame of this size would be shown at now.
  double zoomFor(const QSize& frame) const { return fit_ ? fitZoom(frame) : zoom_; }
  bool isFit() const { return fit_; }
  QPointF centre() const { return fit_ ? QPointF(frame_.width() / 2.0, frame_.height() / 2.0) : centre_; }

  void fit() {
    fit_ = true;
    fitNow();
    changed();
  }
  void setZoomAround(double z, const QPointF& pos) {
    z = std::clamp(z, kMinZoom, kMaxZoom);
    const QPointF c = centre();
    const double s0 = zoom() / dpr();
    const QPointF mid(width() / 2.0, height() / 2.0);
    const QPointF p = s0 > 0 ? c + (pos - mid) / s0 : c;  // the frame point under `pos` stays there
    fit_ = false;
    zoom_ = z;
    centre_ = clampCentre(p - (pos - mid) / (zoom_ / dpr()));
    changed();
  }
  void setZoomCentred(double z) { setZoomAround(z, QPointF(width() / 2.0, height() / 2.0)); }

protected:
  void resizeEvent(QResizeEvent*) override {
    if (fit_) {
      fitNow();
      changed();
    }
  }
  void wheelEvent(QWheelEvent* e) override {
    const double steps = e->angleDelta().y() / 120.0;
    if (steps == 0.0 || frame_.isEmpty()) return;
    setZoomAround(zoom() * std::pow(1.25, steps), e->position());
    e->accept();
  }
  void mousePressEvent(QMouseEvent* e) override {
    if (e->button() != Qt::LeftButton) return;
    dragging_ = true;
    last_ = e->position();
    setCursor(Qt::ClosedHandCursor);
  }
  void mouseMoveEvent(QMouseEvent* e) override {
    if (!dragging_ || frame_.isEmpty()) return;
    const QPointF d = e->position() - last_;
    last_ = e->position();
    const QPointF c = centre();
    zoom_ = zoom();
    fit_ = false;
    centre_ = clampCentre(c - d / (zoom_ / dpr()));
    update();
  }
  void mouseReleaseEvent(QMouseEvent*) override {
    dragging_ = false;
    unsetCursor();
  }
  void mouseDoubleClickEvent(QMouseEvent*) override { fit(); }

  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.fillRect(rect(), QColor(24, 25, 28));
    if (image_.isNull() || frame_.isEmpty()) {
      p.setPen(QColor(170, 170, 170));
      p.drawText(rect(), Qt::AlignCenter, empty_text_);
      return;
    }
    const double s = zoom() / dpr();          // logical pixels per frame pixel
    const double si = s * step_;              // logical pixels per picture pixel
    const QPointF origin = QPointF(width() / 2.0, height() / 2.0) - centre() * s;
    // Only the visible part of the picture is drawn.
    QRectF src(-origin.x() / si, -origin.y() / si, width() / si, height() / si);
    src = src.intersected(QRectF(0, 0, image_.width(), image_.height()));
    if (!src.isEmpty()) {
      const QRectF whole(std::floor(src.left()), std::floor(src.top()), 0, 0);
      QRectF srcPx(whole.topLeft(), QPointF(std::ceil(src.right()), std::ceil(src.bottom())));
      const QRectF target(origin + srcPx.topLeft() * si, srcPx.size() * si);
      p.setRenderHint(QPainter::SmoothPixmapTransform, zoom() * step_ < 1.0);
      p.drawImage(target, image_, srcPx);
    }
    if (!roi_.isEmpty()) {
      QPen pen(QColor(255, 210, 0), 1, Qt::DashLine);
      p.setPen(pen);
      p.setBrush(Qt::NoBrush);
      p.drawRect(QRectF(origin + QPointF(roi_.x(), roi_.y()) * s, QSizeF(roi_.width(), roi_.height()) * s));
    }
    if (still_ && !still_text_.isEmpty()) drawBadge(p, QPointF(8, 8), still_text_);
    if (pitch_um_ > 0.0 && s > 0.0) drawScaleBar(p, s);
  }

private:
  double dpr() const { return std::max(1e-3, devicePixelRatioF()); }
  double fitZoom(const QSize& frame) const {
    if (frame.isEmpty() || width() <= 0 || height() <= 0) return 1.0;
    return std::clamp(std::min(width() * dpr() / frame.width(), height() * dpr() / frame.height()), kMinZoom, kMaxZoom);
  }
  void fitNow() {
    zoom_ = fitZoom(frame_);
    centre_ = QPointF(frame_.width() / 2.0, frame_.height() / 2.0);
    update();
  }
  QPointF clampCentre(QPointF c) const {
    return QPointF(std::clamp(c.x(), 0.0, double(frame_.width())), std::clamp(c.y(), 0.0, double(frame_.height())));
  }
  void changed() {
    update();
    if (onViewChanged) onViewChanged();
  }
  void drawBadge(QPainter& p, QPointF at, const QString& text) {
    const QFontMetrics fm(font());
    const QRectF box(at, QSizeF(fm.horizontalAdvance(text) + 12, fm.height() + 6));
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(0, 0, 0, 160));
    p.drawRoundedRect(box, 3, 3);
    p.setPen(QColor(255, 210, 0));
    p.drawText(box, Qt::AlignCenter, text);
  }
  void drawScaleBar(QPainter& p, double s) {
    const double um = niceBelow(120.0 / s * pitch_um_);  // about 120 logical pixels at most
    const double len = um / pitch_um_ * s;
    const QString text = um >= 1000.0 ? LiveView::tr("%1 mm").arg(um / 1000.0) : LiveView::tr("%1 µm").arg(um);
    const QFontMetrics fm(font());
    const QPointF base(12, height() - 12);
    const QRectF box(base.x() - 6, base.y() - fm.height() - 12, std::max(len, double(fm.horizontalAdvance(text))) + 12,
                     fm.height() + 18);
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(0, 0, 0, 140));
    p.drawRoundedRect(box, 3, 3);
    p.setBrush(Qt::white);
    p.drawRect(QRectF(base.x(), base.y() - 4, len, 4));
    p.setPen(Qt::white);
    p.drawText(QPointF(base.x(), base.y() - 8), text);
  }

  QImage image_;
  int step_ = 1;
  QSize frame_;
  QRect roi_;
  bool still_ = false;
  QString still_text_, empty_text_;
  double pitch_um_ = 0.0;
  bool fit_ = true;
  double zoom_ = 1.0;
  QPointF centre_;
  bool dragging_ = false;
  QPointF last_;
};

// ---------------- the histogram: 256 bins per channel, log scale ----------------

class LiveHistogram : public QWidget {
public:
  explicit LiveHistogram(QWidget* parent) : QWidget(parent) {
    setObjectName(QStringLiteral("liveHistogram"));
    setMinimumSize(200, 90);
  }
  void setData(const LiveImage& live) {
    histogram_ = live.histogram;
    channels_ = live.channels;
    clipped_ = live.clipped_fraction;
    has_ = !live.empty();
    update();
  }
  void setClippedText(const QString& s) {
    clipped_text_ = s;
    update();
  }

protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.fillRect(rect(), QColor(24, 25, 28));
    if (!has_) return;
    const QRectF area = QRectF(rect()).adjusted(2, 2, -2, -14);
    std::uint64_t top = 1;
    for (int c = 0; c < channels_; ++c)
      for (auto v : histogram_[static_cast<size_t>(c)]) top = std::max(top, v);
    const double ltop = std::log10(1.0 + static_cast<double>(top));
    static const QColor colours[3] = {QColor(255, 80, 80), QColor(80, 230, 80), QColor(90, 140, 255)};
    p.setRenderHint(QPainter::Antialiasing, true);
    for (int c = 0; c < channels_; ++c) {
      QPainterPath path;
      path.moveTo(area.left(), area.bottom());
      for (int i = 0; i < 256; ++i) {
        const double v = std::log10(1.0 + static_cast<double>(histogram_[static_cast<size_t>(c)][static_cast<size_t>(i)])) / ltop;
        const double x = area.left() + (i + 0.5) / 256.0 * area.width();
        path.lineTo(x, area.bottom() - v * area.height());
      }
      path.lineTo(area.right(), area.bottom());
      QColor fill = channels_ == 1 ? QColor(220, 220, 220) : colours[c];
      p.setPen(QPen(fill, 1));
      fill.setAlpha(60);
      p.setBrush(fill);
      p.drawPath(path);
    }
    p.setPen(clipped_ > 0 ? QColor(255, 0, 255) : QColor(170, 170, 170));
    p.drawText(QRectF(rect()).adjusted(4, 0, -4, 0), Qt::AlignBottom | Qt::AlignLeft, clipped_text_);
  }

private:
  std::array<std::array<std::uint64_t, 256>, 3> histogram_{};
  int channels_ = 1;
  double clipped_ = 0.0;
  bool has_ = false;
  QString clipped_text_;
};

// ---------------- the focus history ----------------

class LiveFocusPlot : public QWidget {
public:
  explicit LiveFocusPlot(QWidget* parent) : QWidget(parent) {
    setObjectName(QStringLiteral("liveFocusPlot"));
    setMinimumSize(200, 70);
  }
  void setValues(const QVector<double>& v) {
    values_ = v;
    update();
  }

protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.fillRect(rect(), QColor(24, 25, 28));
    if (values_.isEmpty()) return;
    const auto [lo_it, hi_it] = std::minmax_element(values_.begin(), values_.end());
    double lo = *lo_it, hi = *hi_it;
    if (!(hi > lo)) {
      lo -= 0.5 * std::abs(lo) + 1e-12;
      hi += 0.5 * std::abs(hi) + 1e-12;
    }
    const QRectF area = QRectF(rect()).adjusted(3, 3, -3, -3);
    const int n = LiveView::kFocusHistoryLength;
    QPainterPath path;
    for (int i = 0; i < values_.size(); ++i) {
      const double x = area.left() + area.width() * (n - values_.size() + i) / double(n - 1);
      const double y = area.bottom() - (values_[i] - lo) / (hi - lo) * area.height();
      if (i == 0) path.moveTo(x, y);
      else path.lineTo(x, y);
    }
    p.setRenderHint(QPainter::Antialiasing, true);
    p.setPen(QPen(QColor(255, 210, 0), 1.5));
    p.setBrush(Qt::NoBrush);
    p.drawPath(path);
  }

private:
  QVector<double> values_;
};

// ---------------- LiveView ----------------

LiveView::LiveView(QWidget* parent) : QWidget(parent) {
  canvas_ = new LiveCanvas(this);
  canvas_->onViewChanged = [this] { reconvert(); };
  histogram_ = new LiveHistogram(this);
  focus_plot_ = new LiveFocusPlot(this);

  auto button = [this](const char* name) {
    auto* b = new QPushButton(this);
    b->setObjectName(QString::fromLatin1(name));
    return b;
  };
  start_ = button("liveStart");
  stop_ = button("liveStop");
  fit_ = button("liveFit");
  one_to_one_ = button("liveOneToOne");
  snapshot_ = button("liveSnapshot");
  overlay_box_ = new QCheckBox(this);
  overlay_box_->setObjectName(QStringLiteral("liveClippedOverlay"));
  overlay_box_->setChecked(overlay_);
  measure_combo_ = new QComboBox(this);
  measure_combo_->setObjectName(QStringLiteral("liveFocusMeasure"));
  measure_combo_->addItem(QString(), static_cast<int>(FocusMeasure::Tenengrad));
  measure_combo_->addItem(QString(), static_cast<int>(FocusMeasure::LaplacianVariance));

  exposure_label_ = new QLabel(this);
  exposure_ = new QDoubleSpinBox(this);
  exposure_->setObjectName(QStringLiteral("liveExposure"));
  exposure_->setDecimals(1);
  exposure_->setKeyboardTracking(false);
  exposure_->setStepType(QAbstractSpinBox::AdaptiveDecimalStepType);
  exposure_->setRange(1.0, 1e9);
  gain_label_ = new QLabel(this);
  gain_ = new QDoubleSpinBox(this);
  gain_->setObjectName(QStringLiteral("liveGain"));
  gain_->setDecimals(2);
  gain_->setKeyboardTracking(false);
  gain_->setSingleStep(0.5);
  gain_->setRange(0.0, 100.0);

  fps_label_ = new QLabel(this);
  fps_label_->setObjectName(QStringLiteral("liveFps"));
  drops_label_ = new QLabel(this);
  drops_label_->setObjectName(QStringLiteral("liveDrops"));
  drops_label_->setWordWrap(true);
  focus_label_ = new QLabel(this);
  focus_label_->setObjectName(QStringLiteral("liveFocusValue"));
  status_ = new QLabel(this);
  status_->setObjectName(QStringLiteral("liveStatus"));
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);

  auto* bar = new QHBoxLayout;
  bar->setContentsMargins(0, 0, 0, 0);
  bar->addWidget(start_);
  bar->addWidget(stop_);
  bar->addSpacing(8);
  bar->addWidget(exposure_label_);
  bar->addWidget(exposure_);
  bar->addWidget(gain_label_);
  bar->addWidget(gain_);
  bar->addSpacing(8);
  bar->addWidget(fit_);
  bar->addWidget(one_to_one_);
  bar->addWidget(overlay_box_);
  bar->addStretch(1);
  bar->addWidget(snapshot_);

  auto* side = new QVBoxLayout;
  side->setContentsMargins(0, 0, 0, 0);
  side->addWidget(histogram_);
  side->addWidget(measure_combo_);
  side->addWidget(focus_label_);
  side->addWidget(focus_plot_);
  side->addWidget(fps_label_);
  side->addWidget(drops_label_);
  side->addStretch(1);
  auto* sideWidget = new QWidget(this);
  sideWidget->setLayout(side);
  sideWidget->setFixedWidth(240);

  auto* middle = new QHBoxLayout;
  middle->setContentsMargins(0, 0, 0, 0);
  middle->addWidget(canvas_, 1);
  middle->addWidget(sideWidget);

  auto* lay = new QVBoxLayout(this);
  lay->setContentsMargins(2, 2, 2, 2);
  lay->addLayout(bar);
  lay->addLayout(middle, 1);
  lay->addWidget(status_);

  connect(start_, &QPushButton::clicked, this, &LiveView::startStream);
  connect(stop_, &QPushButton::clicked, this, &LiveView::stopStream);
  connect(fit_, &QPushButton::clicked, this, &LiveView::fitToWindow);
  connect(one_to_one_, &QPushButton::clicked, this, &LiveView::showOneToOne);
  connect(snapshot_, &QPushButton::clicked, this, &LiveView::snapshot);
  connect(overlay_box_, &QCheckBox::toggled, this, &LiveView::setClippedOverlay);
  connect(measure_combo_, &QComboBox::currentIndexChanged, this, [this](int i) {
    setFocusMeasure(static_cast<FocusMeasure>(measure_combo_->itemData(i).toInt()));
  });
  connect(exposure_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
    if (updating_ || !camera_) return;
    onCamera([v](md::dev::Camera& c) { return c.setExposure_us(v); }, &exposure_request_);
  });
  connect(gain_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
    if (updating_ || !camera_) return;
    onCamera([v](md::dev::Camera& c) { return c.setGain(v); }, &gain_request_);
  });

  watcher_ = new QFutureWatcher<Result>(this);
  connect(watcher_, &QFutureWatcher<Result>::finished, this, &LiveView::onConverted);
  snapshot_watcher_ = new QFutureWatcher<QString>(this);
  connect(snapshot_watcher_, &QFutureWatcher<QString>::finished, this, [this] {
    const QString err = snapshot_watcher_->result();
    if (err.isEmpty()) {
      status_->setText(tr("Snapshot saved: %1").arg(snapshot_path_));
      emit snapshotSaved(snapshot_path_);
    } else {
      status_->setText(tr("Snapshot failed: %1").arg(err));
      md::log::error(kLogModule, "snapshot " + snapshot_path_.toStdString() + ": " + err.toStdString());
      emit snapshotFailed(snapshot_path_, err);
    }
  });
  status_timer_ = new QTimer(this);
  status_timer_->setInterval(250);
  connect(status_timer_, &QTimer::timeout, this, [this] {
    updateFps();
    updateStatus();
  });
  status_timer_->start();

  retranslate();
  loadRanges();
  updateControls();
  updateStatus();
}

LiveView::~LiveView() {
  // A running conversion or snapshot finishes on its own (it holds copies); we stop listening.
  watcher_->disconnect(this);
  snapshot_watcher_->disconnect(this);
  if (camera_ && started_stream_ && camera_->isStreaming()) onCamera([](md::dev::Camera& c) { c.stopStream(); return quint64(0); });
  for (const auto& c : connections_) disconnect(c);
}

QWidget* LiveView::canvas() const { return canvas_; }

void LiveView::onCamera(std::function<quint64(md::dev::Camera&)> fn, quint64* request) {
  md::dev::Camera* cam = camera_.data();
  if (!cam) return;
  if (cam->thread() == QThread::currentThread()) {
    const quint64 id = fn(*cam);
    if (request) *request = id;
    return;
  }
  // Another thread owns the camera (the Device contract): queued into it; its answers come back as
  // signals. The request id is not known here then.
  if (request) *request = 0;
  QMetaObject::invokeMethod(cam, [cam, fn = std::move(fn)] { fn(*cam); }, Qt::QueuedConnection);
}

void LiveView::setCamera(md::dev::Camera* camera) {
  if (camera == camera_.data()) return;
  if (camera_ && started_stream_ && camera_->isStreaming()) onCamera([](md::dev::Camera& c) { c.stopStream(); return quint64(0); });
  for (const auto& c : connections_) disconnect(c);
  connections_.clear();
  started_stream_ = false;
  camera_ = camera;
  if (camera) {
    using md::dev::Camera;
    using md::dev::Device;
    connections_ << connect(camera, &Camera::frameReady, this,
                            [this](const md::dev::Frame& f) { onFrame(f, f.request != 0); });
    connections_ << connect(camera, &Camera::streamStarted, this, [this](quint64) { updateControls(); });
    connections_ << connect(camera, &Camera::streamStopped, this, [this](const md::dev::StreamStatistics&) {
      started_stream_ = false;
      updateControls();
      updateStatus();
    });
    connections_ << connect(camera, &Device::stateChanged, this, [this](md::dev::DeviceState) { updateControls(); });
    connections_ << connect(camera, &Device::opened, this, [this] {
      loadRanges();
      updateControls();
      if (want_stream_ && !camera_->isStreaming()) startStream();  // a replaced camera streams on
    });
    connections_ << connect(camera, &Device::closed, this, [this] { updateControls(); });
    connections_ << connect(camera, &Device::propertyChanged, this, &LiveView::onPropertyChanged);
    connections_ << connect(camera, &Device::error, this, &LiveView::onDeviceError);
    connections_ << connect(camera, &QObject::destroyed, this, [this] {
      connections_.clear();
      started_stream_ = false;
      updateControls();
    });
  }
  loadRanges();
  updateControls();
  updateStatus();
}

void LiveView::startStream() {
  if (!camera_ || !camera_->isOpen()) {
    status_->setText(tr("No open camera"));
    return;
  }
  want_stream_ = true;
  if (camera_->isStreaming()) return;
  onCamera([](md::dev::Camera& c) { return c.startStream(md::dev::StreamOptions{}); });
  started_stream_ = true;
  status_->setText(tr("Streaming from %1").arg(camera_->name()));
  start_->setEnabled(false);
  stop_->setEnabled(true);
}

void LiveView::stopStream() {
  want_stream_ = false;
  if (!camera_) return;
  onCamera([](md::dev::Camera& c) { c.stopStream(); return quint64(0); });
  started_stream_ = false;
  stop_->setEnabled(false);
}

void LiveView::showFrame(const md::dev::Frame& frame) { onFrame(frame, true); }

void LiveView::onFrame(const md::dev::Frame& frame, bool still) {
  if (frame.empty()) return;
  ++received_;
  last_raw_ = frame;
  snapshot_->setEnabled(true);
  Job j;
  j.frame = frame;
  j.is_new = true;
  j.still = still;
  enqueue(std::move(j));
}

void LiveView::enqueue(Job job) {
  if (!busy_) {
    submit(std::move(job));
    return;
  }
  if (!job.is_new) {
    if (!pending_) pending_ = std::move(job);  // a pending frame is converted with the new options anyway
    return;
  }
  if (pending_ && pending_->is_new) ++display_drops_;
  pending_ = std::move(job);
}

void LiveView::reconvert() {
  if (last_raw_.empty()) return;
  Job j;
  j.frame = last_raw_;
  j.is_new = false;
  j.still = still_;
  enqueue(std::move(j));
}

ConvertOptions LiveView::currentOptions(const md::dev::Frame& frame) const {
  ConvertOptions o;
  o.clipped_overlay = overlay_;
  o.focus = true;
  if (!focus_roi_.isEmpty()) o.focus_roi = cv::Rect(focus_roi_.x(), focus_roi_.y(), focus_roi_.width(), focus_roi_.height());
  if (canvas_->isVisible() && canvas_->width() > 0 && canvas_->height() > 0) {
    const double z = canvas_->zoomFor(QSize(frame.width(), frame.height()));
    if (z < 1.0) {
      o.display_width = std::max(1, static_cast<int>(std::lround(frame.width() * z)));
      o.display_height = std::max(1, static_cast<int>(std::lround(frame.height() * z)));
    }
  }
  return o;
}

void LiveView::submit(Job job) {
  busy_ = true;
  const ConvertOptions o = currentOptions(job.frame);
  watcher_->setFuture(QtConcurrent::run([job = std::move(job), o]() -> Result {
    Result r;
    r.sequence = job.frame.sequence;
    r.is_new = job.is_new;
    r.still = job.still;
    try {
      r.live = LiveFrameConverter::convert(job.frame, o);
      r.image = toQImage(r.live);
    } catch (const std::exception& e) {
      r.error = QString::fromStdString(e.what());
    }
    return r;
  }));
}

void LiveView::onConverted() {
  busy_ = false;
  Result r = watcher_->result();
  if (r.error.isEmpty()) {
    live_ = std::move(r.live);
    image_ = r.image;
    if (r.is_new) still_ = r.still;
    canvas_->setPicture(image_, live_, still_);
    histogram_->setData(live_);
    histogram_->setClippedText(tr("Clipped: %1 %").arg(100.0 * live_.clipped_fraction, 0, 'f', 2));
    if (r.is_new) {
      ++displayed_;
      display_times_ms_.push_back(liveClock().elapsed());
      updateFps();
      if (!live_.focus_roi.empty()) {
        focus_history_.push_back({live_.focus.tenengrad, live_.focus.laplacian_variance});
        while (focus_history_.size() > static_cast<size_t>(kFocusHistoryLength)) focus_history_.pop_front();
        focus_plot_->setValues(focusHistory());
      }
      last_error_.clear();
    }
    const double f = measure_ == FocusMeasure::Tenengrad ? live_.focus.tenengrad : live_.focus.laplacian_variance;
    focus_label_->setText(tr("Focus: %1").arg(f, 0, 'g', 4));
  } else if (r.error != last_error_) {
    last_error_ = r.error;
    status_->setText(tr("Cannot show the frame: %1").arg(r.error));
    md::log::warning(kLogModule, r.error.toStdString());
  }
  if (pending_) {
    Job j = std::move(*pending_);
    pending_.reset();
    submit(std::move(j));
  }
  updateStatus();
  if (r.error.isEmpty() && r.is_new) emit frameDisplayed(r.sequence);
}

QVector<double> LiveView::focusHistory() const {
  QVector<double> v;
  v.reserve(static_cast<qsizetype>(focus_history_.size()));
  for (const auto& s : focus_history_) v.push_back(measure_ == FocusMeasure::Tenengrad ? s.tenengrad : s.laplacian_variance);
  return v;
}

quint64 LiveView::cameraDrops() const {
  if (!camera_) return 0;
  const auto s = camera_->statistics();
  return s.failed + s.underruns + s.missing_ids;
}

double LiveView::zoom() const { return canvas_->zoom(); }
void LiveView::setZoom(double zoom) { canvas_->setZoomCentred(zoom); }
bool LiveView::isFitMode() const { return canvas_->isFit(); }
QPointF LiveView::viewCentre() const { return canvas_->centre(); }
void LiveView::fitToWindow() { canvas_->fit(); }
void LiveView::showOneToOne() { canvas_->setZoomCentred(1.0); }

void LiveView::setPixelPitch_um(double um) {
  pitch_um_ = std::isfinite(um) && um > 0.0 ? um : 0.0;
  canvas_->setPitch(pitch_um_);
}

void LiveView::setClippedOverlay(bool on) {
  if (on == overlay_) return;
  overlay_ = on;
  {
    const QSignalBlocker block(overlay_box_);
    overlay_box_->setChecked(on);
  }
  reconvert();
}

void LiveView::setFocusMeasure(FocusMeasure m) {
  if (m == measure_) return;
  measure_ = m;
  {
    const QSignalBlocker block(measure_combo_);
    measure_combo_->setCurrentIndex(static_cast<int>(m));
  }
  focus_plot_->setValues(focusHistory());
  if (!live_.empty()) {
    const double f = measure_ == FocusMeasure::Tenengrad ? live_.focus.tenengrad : live_.focus.laplacian_variance;
    focus_label_->setText(tr("Focus: %1").arg(f, 0, 'g', 4));
  }
}

void LiveView::setFocusRoi(const QRect& roi) {
  focus_roi_ = roi.normalized();
  focus_history_.clear();
  focus_plot_->setValues({});
  reconvert();
}

void LiveView::onPropertyChanged(const md::dev::Property& p) {
  if (p.name == md::dev::Camera::kExposure || p.name == md::dev::Camera::kGain) loadRanges();
}

void LiveView::onDeviceError(const md::dev::DeviceError& e) {
  status_->setText(e.message());
  if (e.request != 0 && (e.request == exposure_request_ || e.request == gain_request_)) loadRanges();  // show what the camera has
}

void LiveView::loadRanges() {
  updating_ = true;
  auto setup = [this](QDoubleSpinBox* box, const char* name, double lo, double hi) {
    const auto p = camera_ ? camera_->findProperty(QString::fromLatin1(name)) : std::nullopt;
    if (!p) {
      box->setEnabled(false);
      return std::optional<md::dev::Property>{};
    }
    const double min = p->minimum.isValid() ? p->minimum.toDouble() : lo;
    const double max = p->maximum.isValid() ? p->maximum.toDouble() : hi;
    box->setRange(min, std::max(min, max));
    box->setValue(p->value.toDouble());
    return p;
  };
  setup(exposure_, md::dev::Camera::kExposure, 1.0, 1e9);
  const auto g = setup(gain_, md::dev::Camera::kGain, 0.0, 100.0);
  gain_->setSuffix(g && !g->unit.isEmpty() ? QStringLiteral(" ") + g->unit : QString());
  updating_ = false;
  updateControls();
}

void LiveView::updateControls() {
  const bool open = camera_ && camera_->isOpen();
  const bool streaming = camera_ && camera_->isStreaming();
  start_->setEnabled(open && !streaming);
  stop_->setEnabled(camera_ && (streaming || started_stream_));
  auto writable = [this](const char* name) {
    const auto p = camera_ ? camera_->findProperty(QString::fromLatin1(name)) : std::nullopt;
    return p && !p->read_only;
  };
  exposure_->setEnabled(open && writable(md::dev::Camera::kExposure));
  gain_->setEnabled(open && writable(md::dev::Camera::kGain));
  snapshot_->setEnabled(!last_raw_.empty());
}

void LiveView::updateFps() {
  const qint64 now = liveClock().elapsed();
  while (!display_times_ms_.empty() && now - display_times_ms_.front() > 1000) display_times_ms_.pop_front();
  const size_t n = display_times_ms_.size();
  const qint64 span = n >= 2 ? display_times_ms_.back() - display_times_ms_.front() : 0;
  fps_ = span > 0 ? static_cast<double>(n - 1) * 1000.0 / static_cast<double>(span) : 0.0;
}

void LiveView::updateStatus() {
  fps_label_->setText(tr("%1 fps, %2 frames shown").arg(fps_, 0, 'f', 1).arg(displayed_));
  drops_label_->setText(tr("Dropped: %1 by the camera, %2 by the display").arg(cameraDrops()).arg(display_drops_));
}

bool LiveView::saveSnapshot(const QString& path, QString* error) const {
  if (last_raw_.empty()) {
    if (error) *error = tr("No frame to save yet");
    return false;
  }
  return writeSnapshot(last_raw_, path, pitch_um_, error);
}

bool LiveView::writeSnapshot(const md::dev::Frame& frame, const QString& path, double pixel_pitch_um, QString* error) {
  auto fail = [error](const QString& why) {
    if (error) *error = why;
    return false;
  };
  const QString suffix = QFileInfo(path).suffix().toLower();
  try {
    live_detail::checkFrame(frame);
    const std::filesystem::path p = toPath(path);
    if (suffix == QLatin1String("exr")) {
      const cv::Mat img = md::dev::pixelFormatIsColor(frame.format) ? frame.toLinearRgb() : frame.toLinearGray();
      md::ExrWriteOptions o;
      o.half = false;
      o.strings["microdome.camera"] = frame.camera.toStdString();
      o.strings["microdome.pixel_format"] = md::dev::pixelFormatName(frame.format);
      o.numbers["microdome.exposure_us"] = frame.exposure_us;
      o.numbers["microdome.gain"] = frame.gain;
      o.numbers["microdome.frame_id"] = static_cast<double>(frame.frame_id);
      o.numbers["microdome.max_code"] = md::dev::pixelFormatMaxCode(frame.format);
      if (pixel_pitch_um > 0.0) o.numbers["microdome.pixel_pitch_um"] = pixel_pitch_um;
      md::writeExr(p, img, o);
      return true;
    }
    if (suffix == QLatin1String("tif") || suffix == QLatin1String("tiff") || suffix == QLatin1String("png")) {
      // The raw counts as the camera delivered them (12-bit data unscaled, like a session's frames/).
      cv::Mat out;
      frame.data.convertTo(out, frame.data.channels() == 3 ? CV_16UC3 : CV_16UC1);
      if (out.channels() == 3) cv::cvtColor(out, out, cv::COLOR_RGB2BGR);  // imgcodecs writes BGR
      std::vector<uchar> bytes;
      if (!cv::imencode("." + suffix.toStdString(), out, bytes))
        return fail(tr("OpenCV could not encode %1").arg(path));
      md::writeFileAtomic(p, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
      return true;
    }
    return fail(tr("Unknown image type \"%1\": use .exr, .tif, .tiff or .png").arg(suffix));
  } catch (const std::exception& e) {
    return fail(QString::fromStdString(e.what()));
  }
}

void LiveView::snapshot() {
  if (last_raw_.empty()) {
    status_->setText(tr("No frame to save yet"));
    return;
  }
  if (snapshot_watcher_->isRunning()) {
    status_->setText(tr("A snapshot is still being written"));
    return;
  }
  const QString path = QFileDialog::getSaveFileName(this, tr("Save Snapshot"), QStringLiteral("snapshot.exr"),
                                                    tr("OpenEXR, linear float (*.exr);;TIFF, 16-bit raw counts (*.tif *.tiff);;PNG, 16-bit raw counts (*.png)"));
  if (path.isEmpty()) return;
  snapshot_path_ = path;
  status_->setText(tr("Saving %1 ...").arg(path));
  snapshot_watcher_->setFuture(QtConcurrent::run([frame = last_raw_, path, pitch = pitch_um_]() -> QString {
    QString err;
    if (!writeSnapshot(frame, path, pitch, &err) && err.isEmpty()) err = QStringLiteral("unknown error");
    return err;
  }));
}

void LiveView::retranslate() {
  start_->setText(tr("Start"));
  stop_->setText(tr("Stop"));
  fit_->setText(tr("Fit"));
  one_to_one_->setText(tr("1:1"));
  snapshot_->setText(tr("Snapshot..."));
  start_->setToolTip(tr("Start the camera's stream"));
  stop_->setToolTip(tr("Stop the camera's stream"));
  fit_->setToolTip(tr("Show the whole frame (double-click the picture)"));
  one_to_one_->setToolTip(tr("One frame pixel per screen pixel"));
  snapshot_->setToolTip(tr("Save the last raw frame: .exr linear float, .tif/.png 16-bit raw counts"));
  overlay_box_->setText(tr("Show clipped"));
  overlay_box_->setToolTip(tr("Paint pixels at the format's maximum code in magenta"));
  measure_combo_->setItemText(0, tr("Tenengrad (Sobel gradient energy)"));
  measure_combo_->setItemText(1, tr("Variance of the Laplacian"));
  measure_combo_->setToolTip(tr("Focus measure of the dashed region (default: the central quarter)"));
  exposure_label_->setText(tr("Exposure:"));
  exposure_->setSuffix(tr(" µs"));
  gain_label_->setText(tr("Gain:"));
  canvas_->setStillText(tr("Last frame"));
  canvas_->setEmptyText(tr("No frame: open a camera and press Start"));
  canvas_->setToolTip(tr("Wheel: zoom around the cursor; drag: pan; double-click: fit"));
  updateStatus();
}

void LiveView::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QWidget::changeEvent(e);
}

}  // namespace md::widgets
