#include "widgets/relightview/relight_view.hpp"

#include <QAction>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QPushButton>
#include <QVBoxLayout>
#include <QtConcurrent>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "core/export/ptm.hpp"
#include "core/relight/enhance.hpp"
#include "core/relight/interactive.hpp"
#include "core/session/session.hpp"
#include "core/util/log.hpp"

namespace md::widgets {

struct RelightView::Request {
  Eigen::Vector3d light{0, 0, 1};
  Mode mode = Mode::Relit;
  int basis = -1;
  double amount = 1, radius = 4;
  LightKind kind = LightKind::Directional;
  double distance_mm = 40;
  double ev = 0;
  bool preview = false;
  std::shared_ptr<const cv::Mat> env;
};

// What the worker shades from. Only the job running touches the caches (one job at a time); a new
// source makes a new Engine, so a job still running on the old one cannot see a half-set source.
struct RelightView::Engine {
  std::shared_ptr<const svbrdf::Svbrdf> fit;
  Rig grid;
  std::shared_ptr<const rti::Ptm> ptm;
  std::shared_ptr<const rti::Hsh> hsh;
  std::string key[2];  // the SVBRDF variant each cache holds (full, preview)
  std::unique_ptr<relight::RelightCache> cache[2];
  // per light kind, from its first frame (kept for an edited fit of the same size, so that an edit's
  // brightness shows); written by the worker, read by the GUI thread when the fit changes
  std::array<std::atomic<double>, 3> autoScale{};
};

namespace {

// Linear [0, 1] -> sRGB 8 bit.
const std::array<uint8_t, 4096>& srgbLut() {
  static const std::array<uint8_t, 4096> lut = [] {
    std::array<uint8_t, 4096> t{};
    for (int i = 0; i < 4096; ++i) {
      const double v = i / 4095.0;
      const double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
      t[size_t(i)] = uint8_t(std::lround(std::clamp(s, 0.0, 1.0) * 255));
    }
    return t;
  }();
  return lut;
}

QImage toQImage(const cv::Mat& rgb, double scale, bool linear) {
  QImage img(rgb.cols, rgb.rows, QImage::Format_RGB888);
  const auto& lut = srgbLut();
  const float s = float(scale);
  for (int r = 0; r < rgb.rows; ++r) {
    const cv::Vec3f* src = rgb.ptr<cv::Vec3f>(r);
    uchar* dst = img.scanLine(r);
    for (int c = 0; c < rgb.cols; ++c)
      for (int k = 0; k < 3; ++k) {
        const float v = std::clamp(src[c][k] * s, 0.0f, 1.0f);
        dst[3 * c + k] = linear ? lut[size_t(v * 4095.0f + 0.5f)] : uchar(v * 255.0f + 0.5f);
      }
  }
  return img;
}

// The 99.5th percentile of the luminance over a sub-sample.
double highLevel(const cv::Mat& rgb) {
  std::vector<float> y;
  const int step = std::max(1, int(std::sqrt(double(rgb.total()) / 20000.0)));
  for (int r = 0; r < rgb.rows; r += step)
    for (int c = 0; c < rgb.cols; c += step) {
      const cv::Vec3f v = rgb.at<cv::Vec3f>(r, c);
      y.push_back(0.2126f * v[0] + 0.7152f * v[1] + 0.0722f * v[2]);
    }
  if (y.empty()) return 0;
  const size_t k = std::min(y.size() - 1, size_t(0.995 * double(y.size())));
  std::nth_element(y.begin(), y.begin() + long(k), y.end());
  return y[k];
}

std::string variantKey(const RelightView::Mode m, int basis, double amount, double radius) {
  using M = RelightView::Mode;
  switch (m) {
    case M::SpecularEnhancement: return "spec " + std::to_string(basis) + " " + std::to_string(amount);
    case M::UnsharpNormals: return "usn " + std::to_string(amount) + " " + std::to_string(radius);
    case M::DiffuseGain: return "gain " + std::to_string(amount) + " " + std::to_string(radius);
    default: return "plain";
  }
}

}  // namespace

// ---- the worker's frame ----

static QImage shadeFrame(RelightView::Engine& e, const RelightView::Request& r) {
  using M = RelightView::Mode;
  try {
    cv::Mat img;
    bool linear = true;
    double scale = std::pow(2.0, r.ev);
    if (e.ptm || e.hsh) {
      img = e.ptm ? rti::evaluatePtm(*e.ptm, r.light.x(), r.light.y())
                  : rti::evaluateHsh(*e.hsh, cv::Vec3d(r.light.x(), r.light.y(), r.light.z()));
      linear = false;  // display values already
      if (r.mode == M::UnsharpLuminance) img = relight::unsharpLuminance(img, r.radius, r.amount);
    } else if (e.fit) {
      const int slot = r.preview ? 1 : 0;
      const std::string key = variantKey(r.mode, r.basis, r.amount, r.radius);
      if (!e.cache[slot] || e.key[slot] != key) {
        svbrdf::Svbrdf v;
        switch (r.mode) {
          case M::SpecularEnhancement: {
            relight::SpecularEnhancement o;
            o.basis = r.basis;
            o.sharpen = r.amount;
            v = relight::specularEnhance(*e.fit, o);
            break;
          }
          case M::UnsharpNormals:
            v = *e.fit;
            v.normals = relight::unsharpNormals(e.fit->normals, r.radius, r.amount);
            break;
          case M::DiffuseGain: v = relight::diffuseGainView(*e.fit, r.radius, r.amount); break;
          default: v = *e.fit;
        }
        relight::InteractiveOptions io;
        io.downsample = r.preview && e.fit->normals.cols >= 256 ? 2 : 1;
        e.cache[slot] = std::make_unique<relight::RelightCache>(v, e.grid, io);
        e.key[slot] = key;
      }
      const relight::RelightCache& cache = *e.cache[slot];
      relight::RenderLight l;
      const Eigen::Vector3d d = r.light.normalized();
      if (r.kind == RelightView::LightKind::Environment && r.env) {
        const double az = std::atan2(d.y(), d.x()) * 180 / std::numbers::pi;
        img = relight::renderLights(cache, relight::environmentLights(*r.env, r.preview ? 32 : 256, az));
      } else if (r.kind == RelightView::LightKind::Point) {
        l.kind = relight::RenderLight::Kind::Point;
        l.position_mm = d * r.distance_mm;
        l.reference_distance_mm = r.distance_mm;  // irradiance 1 at the field's centre
        img = cache.render(l);
      } else {
        l.kind = relight::RenderLight::Kind::Directional;
        l.direction = d;
        img = cache.render(l);
      }
      if (r.mode == M::UnsharpLuminance) img = relight::unsharpLuminance(img, std::max(0.3, r.radius / cache.downsample()), r.amount);
      double a = e.autoScale[size_t(r.kind)].load();
      if (!(a > 0)) {
        const double hi = highLevel(img);
        a = hi > 0 ? 0.9 / hi : 1.0;
        e.autoScale[size_t(r.kind)].store(a);
      }
      scale *= a;
    } else {
      return {};
    }
    return toQImage(img, scale, linear);
  } catch (const std::exception& ex) {
    QImage err(1, 1, QImage::Format_RGB888);  // a null image keeps no text
    err.setText(QStringLiteral("error"), QString::fromStdString(ex.what()));
    return err;
  }
}

// ---- the view ----

RelightView::RelightView(QWidget* parent) : QWidget(parent), engine_(std::make_shared<Engine>()) {
  setObjectName(QStringLiteral("relightView"));
  canvas_ = new RelightCanvas(this);
  mode_ = new QComboBox(this);
  mode_->setObjectName(QStringLiteral("relightMode"));
  for (int i = 0; i < 5; ++i) mode_->addItem(QString());
  basis_ = new QComboBox(this);
  basis_->setObjectName(QStringLiteral("relightBasis"));
  basis_->addItem(QString());
  amount_ = new QDoubleSpinBox(this);
  amount_->setObjectName(QStringLiteral("relightAmount"));
  amount_->setRange(0.0, 20.0);
  amount_->setSingleStep(0.25);
  amount_->setValue(1.0);
  radius_ = new QDoubleSpinBox(this);
  radius_->setObjectName(QStringLiteral("relightRadius"));
  radius_->setRange(0.5, 100.0);
  radius_->setValue(4.0);
  radius_->setSuffix(QStringLiteral(" px"));
  lightKind_ = new QComboBox(this);
  lightKind_->setObjectName(QStringLiteral("relightLightKind"));
  for (int i = 0; i < 3; ++i) lightKind_->addItem(QString());
  distance_ = new QDoubleSpinBox(this);
  distance_->setObjectName(QStringLiteral("relightDistance"));
  distance_->setRange(0.5, 10000.0);
  distance_->setValue(40.0);
  distance_->setSuffix(QStringLiteral(" mm"));
  exposure_ = new QDoubleSpinBox(this);
  exposure_->setObjectName(QStringLiteral("relightExposure"));
  exposure_->setRange(-10.0, 10.0);
  exposure_->setSingleStep(0.5);
  exposure_->setSuffix(QStringLiteral(" EV"));
  envButton_ = new QPushButton(this);
  envButton_->setObjectName(QStringLiteral("relightEnvironment"));
  snapshot_ = new QPushButton(this);
  snapshot_->setObjectName(QStringLiteral("relightSnapshot"));
  openRtiButton_ = new QPushButton(this);
  openRtiButton_->setObjectName(QStringLiteral("relightOpenRti"));
  showFit_ = new QPushButton(this);
  showFit_->setObjectName(QStringLiteral("relightShowFit"));
  source_label_ = new QLabel(this);
  source_label_->setObjectName(QStringLiteral("relightSource"));
  source_label_->setWordWrap(true);
  openRtiAction_ = new QAction(this);
  openRtiAction_->setObjectName(QStringLiteral("openRtiAction"));

  auto* form = new QFormLayout;
  QWidget* fields[] = {mode_, basis_, amount_, radius_, lightKind_, distance_, exposure_};
  for (int i = 0; i < 7; ++i) {
    labels_[i] = new QLabel(this);
    form->addRow(labels_[i], fields[i]);
  }
  auto* side = new QVBoxLayout;
  side->addLayout(form);
  side->addWidget(envButton_);
  side->addWidget(snapshot_);
  side->addWidget(openRtiButton_);
  side->addWidget(showFit_);
  side->addWidget(source_label_);
  side->addStretch(1);
  auto* row = new QHBoxLayout(this);
  row->addWidget(canvas_, 1);
  row->addLayout(side);

  watcher_ = new QFutureWatcher<QImage>(this);
  connect(watcher_, &QFutureWatcherBase::finished, this, [this] {
    busy_ = false;
    const QImage img = watcher_->result();
    if (!img.text(QStringLiteral("error")).isEmpty()) {
      md::log::warning("relight", img.text(QStringLiteral("error")).toStdString());
      emit loadFailed(img.text(QStringLiteral("error")));
    } else if (!img.isNull()) {
      shown_ = img;
      ++framesShown_;
      canvas_->update();
      emit frameReady();
    }
    if (pending_) startJob();
  });

  connect(mode_, &QComboBox::currentIndexChanged, this, [this](int i) {
    const Mode m = Mode(i);
    const QSignalBlocker b(amount_);
    amount_->setValue(m == Mode::SpecularEnhancement ? 3.0 : m == Mode::DiffuseGain ? 3.0 : 1.0);
    updateControls();
    request(false);
  });
  for (QComboBox* c : {basis_, lightKind_})
    connect(c, &QComboBox::currentIndexChanged, this, [this] {
      updateControls();
      request(false);
    });
  for (QDoubleSpinBox* s : {amount_, radius_, distance_, exposure_})
    connect(s, &QDoubleSpinBox::valueChanged, this, [this] { request(false); });
  connect(envButton_, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, tr("Environment Map"), QString(), tr("OpenEXR images (*.exr)"));
    if (!f.isEmpty()) openEnvironmentMap(f);
  });
  connect(snapshot_, &QPushButton::clicked, this, &RelightView::snapshotDialog);
  connect(openRtiButton_, &QPushButton::clicked, this, &RelightView::openRtiDialog);
  connect(openRtiAction_, &QAction::triggered, this, &RelightView::openRtiDialog);
  connect(showFit_, &QPushButton::clicked, this, [this] {
    const QString dir = sessionDir_;
    sessionDir_.clear();
    setSession(dir);
  });
  retranslate();
  updateControls();
}

RelightView::~RelightView() {
  pending_.reset();
  watcher_->disconnect(this);
  watcher_->waitForFinished();  // the job holds only shared data, but it should not outlive the view
}

void RelightView::retranslate() {
  setWindowTitle(tr("Relight"));
  mode_->setItemText(0, tr("Relit"));
  mode_->setItemText(1, tr("Specular enhancement"));
  mode_->setItemText(2, tr("Unsharp mask (luminance)"));
  mode_->setItemText(3, tr("Unsharp mask (normals)"));
  mode_->setItemText(4, tr("Diffuse gain"));
  basis_->setItemText(0, tr("All bases"));
  lightKind_->setItemText(0, tr("Directional"));
  lightKind_->setItemText(1, tr("Point light"));
  lightKind_->setItemText(2, tr("Environment map"));
  labels_[0]->setText(tr("Mode"));
  labels_[1]->setText(tr("Basis"));
  labels_[3]->setText(tr("Radius"));
  labels_[4]->setText(tr("Light"));
  labels_[5]->setText(tr("Distance"));
  labels_[6]->setText(tr("Exposure"));
  envButton_->setText(tr("Environment Map..."));
  snapshot_->setText(tr("Snapshot..."));
  snapshot_->setToolTip(tr("Save the picture shown as PNG"));
  openRtiButton_->setText(tr("Open RTI..."));
  openRtiButton_->setToolTip(tr("Open a PTM or HSH RTI file made elsewhere and relight it here"));
  showFit_->setText(tr("Show Session Fit"));
  openRtiAction_->setText(tr("Open &RTI..."));
  openRtiAction_->setStatusTip(tr("Relight a PTM (.ptm) or HSH (.rti) file in the Relight panel"));
  updateControls();
}

void RelightView::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QWidget::changeEvent(e);
}

void RelightView::updateControls() {
  const Mode m = Mode(mode_->currentIndex());
  const bool fit = source_ == Source::Fit;
  labels_[2]->setText(m == Mode::SpecularEnhancement ? tr("Sharpen") : m == Mode::DiffuseGain ? tr("Gain") : tr("Amount"));
  basis_->setEnabled(fit && m == Mode::SpecularEnhancement);
  amount_->setEnabled(m != Mode::Relit);
  radius_->setEnabled(m == Mode::UnsharpLuminance || m == Mode::UnsharpNormals || m == Mode::DiffuseGain);
  lightKind_->setEnabled(fit);
  distance_->setEnabled(fit && LightKind(lightKind_->currentIndex()) == LightKind::Point);
  envButton_->setEnabled(fit);
  snapshot_->setEnabled(!shown_.isNull());
  showFit_->setVisible(source_ == Source::Rti && !sessionDir_.isEmpty());
}

bool RelightView::hasSource() const { return source_ != Source::None; }

void RelightView::setSession(const QString& dir) {
  sessionDir_ = dir;
  if (dir.isEmpty()) {
    if (source_ == Source::Fit) {
      engine_ = std::make_shared<Engine>();
      source_ = Source::None;
      shown_ = QImage();
      source_label_->clear();
      canvas_->update();
    }
    updateControls();
    return;
  }
  struct Loaded {
    svbrdf::Svbrdf fit;
    Rig grid;
    QString error;
  };
  auto* w = new QFutureWatcher<Loaded>(this);
  connect(w, &QFutureWatcherBase::finished, this, [this, w, dir] {
    w->deleteLater();
    if (dir != sessionDir_) return;  // another session meanwhile
    const Loaded l = w->result();
    if (!l.error.isEmpty()) {
      source_label_->setText(tr("No fit to relight: %1").arg(l.error));
      return;
    }
    setSvbrdf(l.fit, l.grid);
    source_label_->setText(tr("Session fit: %1 (%2 bases)").arg(QFileInfo(dir).fileName()).arg(l.fit.K()));
  });
  w->setFuture(QtConcurrent::run([dir]() -> Loaded {
    Loaded l;
    try {
      const Session s = Session::open(dir.toStdString(), Session::Mode::ReadOnly);
      if (!s.hasResult("svbrdf/bases.json")) {
        l.error = RelightView::tr("the session has no fit (run Process > Fit SVBRDF)");
        return l;
      }
      l.fit = svbrdf::loadSvbrdf(s);
      l.grid = s.rig();
    } catch (const std::exception& e) {
      l.error = QString::fromStdString(e.what());
    }
    return l;
  }));
}

void RelightView::setSvbrdf(const svbrdf::Svbrdf& fit, const Rig& grid) {
  auto e = std::make_shared<Engine>();
  e->fit = std::make_shared<const svbrdf::Svbrdf>(fit);
  e->grid = grid;
  if (engine_->fit && engine_->fit->normals.size() == fit.normals.size())
    for (size_t k = 0; k < e->autoScale.size(); ++k) e->autoScale[k].store(engine_->autoScale[k].load());
  engine_ = e;
  source_ = Source::Fit;
  const QSignalBlocker b(basis_);
  while (basis_->count() > 1) basis_->removeItem(1);
  for (int k = 0; k < fit.K(); ++k) {
    const std::string& name = fit.bases[size_t(k)].name;
    basis_->addItem(name.empty() ? tr("Basis %1").arg(k) : QString::fromStdString(name));
  }
  source_label_->setText(tr("Fit: %1 x %2 pixels, %3 bases").arg(fit.normals.cols).arg(fit.normals.rows).arg(fit.K()));
  updateControls();
  request(false);
}

void RelightView::openRti(const QString& path) {
  struct Loaded {
    std::shared_ptr<const rti::Ptm> ptm;
    std::shared_ptr<const rti::Hsh> hsh;
    QString error;
  };
  auto* w = new QFutureWatcher<Loaded>(this);
  connect(w, &QFutureWatcherBase::finished, this, [this, w, path] {
    w->deleteLater();
    const Loaded l = w->result();
    if (!l.error.isEmpty()) {
      source_label_->setText(tr("Could not open %1").arg(QFileInfo(path).fileName()));
      emit loadFailed(l.error);
      return;
    }
    auto e = std::make_shared<Engine>();
    e->ptm = l.ptm;
    e->hsh = l.hsh;
    engine_ = e;
    source_ = Source::Rti;
    const int W = l.ptm ? l.ptm->width : l.hsh->width, H = l.ptm ? l.ptm->height : l.hsh->height;
    source_label_->setText(tr("RTI file: %1 (%2 x %3, %4)")
                               .arg(QFileInfo(path).fileName())
                               .arg(W)
                               .arg(H)
                               .arg(l.ptm ? QStringLiteral("PTM") : QStringLiteral("HSH")));
    updateControls();
    request(false);
  });
  w->setFuture(QtConcurrent::run([path]() -> Loaded {
    Loaded l;
    try {
      const std::filesystem::path p = path.toStdString();
      if (QFileInfo(path).suffix().compare(QStringLiteral("rti"), Qt::CaseInsensitive) == 0)
        l.hsh = std::make_shared<const rti::Hsh>(rti::readHsh(p));
      else
        l.ptm = std::make_shared<const rti::Ptm>(rti::readPtm(p));
    } catch (const std::exception& e) {
      l.error = QString::fromStdString(e.what());
    }
    return l;
  }));
}

void RelightView::openEnvironmentMap(const QString& path) {
  auto* w = new QFutureWatcher<QString>(this);
  auto map = std::make_shared<cv::Mat>();
  connect(w, &QFutureWatcherBase::finished, this, [this, w, map, path] {
    w->deleteLater();
    if (!w->result().isEmpty()) {
      emit loadFailed(w->result());
      return;
    }
    env_ = map;
    envButton_->setToolTip(QFileInfo(path).fileName());
    lightKind_->setCurrentIndex(int(LightKind::Environment));
    request(false);
  });
  w->setFuture(QtConcurrent::run([path, map]() -> QString {
    try {
      *map = relight::readEnvironmentMap(path.toStdString());
    } catch (const std::exception& e) {
      return QString::fromStdString(e.what());
    }
    return {};
  }));
}

void RelightView::setLight(const Eigen::Vector3d& d) {
  if (!d.allFinite() || d.z() <= 0) return;
  light_ = d.normalized();
  canvas_->update();
  request(false);
}

void RelightView::setMode(Mode m) { mode_->setCurrentIndex(int(m)); }
void RelightView::setLightKind(LightKind k) { lightKind_->setCurrentIndex(int(k)); }

void RelightView::lightFromCanvas(const QPointF& p, bool preview) {
  double x = p.x(), y = p.y();
  const double r = std::hypot(x, y), rmax = std::cos(2.0 * std::numbers::pi / 180);  // at least 2 degrees up
  if (r > rmax) {
    x *= rmax / r;
    y *= rmax / r;
  }
  light_ = Eigen::Vector3d(x, y, std::sqrt(std::max(0.0, 1 - x * x - y * y)));
  canvas_->update();
  request(preview);
}

void RelightView::request(bool preview) {
  if (source_ == Source::None) return;
  auto r = std::make_unique<Request>();
  r->light = light_;
  r->mode = Mode(mode_->currentIndex());
  r->basis = basis_->currentIndex() - 1;
  r->amount = amount_->value();
  r->radius = radius_->value();
  r->kind = LightKind(lightKind_->currentIndex());
  r->distance_mm = distance_->value();
  r->ev = exposure_->value();
  r->preview = preview;
  r->env = env_;
  if (r->kind == LightKind::Environment && !r->env) r->kind = LightKind::Directional;
  if (r->mode == Mode::SpecularEnhancement && r->amount <= 0) r->amount = 0.25;
  if (source_ == Source::Rti && r->mode != Mode::UnsharpLuminance)
    r->mode = Mode::Relit;  // an RTI file has no normals or bases to enhance
  pending_ = std::move(r);
  if (!busy_) startJob();
}

void RelightView::startJob() {
  if (!pending_) return;
  const Request req = *pending_;
  pending_.reset();
  busy_ = true;
  std::shared_ptr<Engine> e = engine_;
  watcher_->setFuture(QtConcurrent::run([e, req] { return shadeFrame(*e, req); }));
}

bool RelightView::saveSnapshot(const QString& path) const {
  if (shown_.isNull()) return false;
  return shown_.save(path, "PNG");
}

void RelightView::snapshotDialog() {
  if (shown_.isNull()) return;
  QString f = QFileDialog::getSaveFileName(this, tr("Save Snapshot"), QStringLiteral("relit.png"), tr("PNG images (*.png)"));
  if (f.isEmpty()) return;
  if (!f.endsWith(QStringLiteral(".png"), Qt::CaseInsensitive)) f += QStringLiteral(".png");
  if (!saveSnapshot(f)) {
    source_label_->setText(tr("Could not write %1").arg(f));
    emit loadFailed(tr("Could not write %1").arg(f));
  }
}

void RelightView::openRtiDialog() {
  const QString f = QFileDialog::getOpenFileName(this, tr("Open RTI"), QString(), tr("RTI files (*.ptm *.rti)"));
  if (!f.isEmpty()) openRti(f);
}

// ---- canvas ----

RelightCanvas::RelightCanvas(RelightView* view) : QWidget(view), view_(view) {
  setObjectName(QStringLiteral("relightCanvas"));
  setMinimumSize(200, 200);
  setMouseTracking(false);
  setCursor(Qt::CrossCursor);
}

QRectF RelightCanvas::imageRect() const {
  const QImage& img = view_->shown_;
  if (img.isNull()) return QRectF(rect());
  const QSizeF s = QSizeF(img.size()).scaled(QSizeF(size()), Qt::KeepAspectRatio);
  return QRectF(QPointF((width() - s.width()) / 2, (height() - s.height()) / 2), s);
}

QRectF RelightCanvas::discRect() const {
  const double d = std::clamp(std::min(width(), height()) * 0.22, 60.0, 160.0);
  return QRectF(width() - d - 8, height() - d - 8, d, d);
}

QPointF RelightCanvas::toDisc(const QPointF& p) const {
  const QRectF r = onDisc_ ? discRect() : imageRect();
  return {(p.x() - r.center().x()) / (r.width() / 2), -(p.y() - r.center().y()) / (r.height() / 2)};
}

void RelightCanvas::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(30, 30, 30));
  if (!view_->shown_.isNull()) {
    p.setRenderHint(QPainter::SmoothPixmapTransform, true);
    p.drawImage(imageRect(), view_->shown_);
  } else {
    p.setPen(Qt::lightGray);
    p.drawText(rect(), Qt::AlignCenter | Qt::TextWordWrap,
               tr("Open a session with a fit, or an RTI file (File > Open RTI...), to relight it here."));
  }
  // the hemisphere seen from above, with rings every 30 degrees of elevation and the light
  p.setRenderHint(QPainter::Antialiasing, true);
  const QRectF d = discRect();
  p.setPen(QPen(QColor(220, 220, 220, 200), 1.5));
  p.setBrush(QColor(0, 0, 0, 120));
  p.drawEllipse(d);
  p.setBrush(Qt::NoBrush);
  p.setPen(QPen(QColor(200, 200, 200, 120), 1));
  for (double el : {30.0, 60.0}) {
    const double rr = std::cos(el * std::numbers::pi / 180);
    p.drawEllipse(d.center(), d.width() / 2 * rr, d.height() / 2 * rr);
  }
  const Eigen::Vector3d l = view_->light_;
  const QPointF lp(d.center().x() + l.x() * d.width() / 2, d.center().y() - l.y() * d.height() / 2);
  p.setPen(QPen(Qt::black, 1));
  p.setBrush(QColor(255, 220, 60));
  p.drawEllipse(lp, 5, 5);
}

void RelightCanvas::mousePressEvent(QMouseEvent* e) {
  if (e->button() != Qt::LeftButton) return;
  dragging_ = true;
  const QRectF d = discRect();
  const QPointF c = d.center(), q = e->position() - c;
  onDisc_ = std::hypot(q.x(), q.y()) <= d.width() / 2;
  view_->lightFromCanvas(toDisc(e->position()), true);
}

void RelightCanvas::mouseMoveEvent(QMouseEvent* e) {
  if (dragging_) view_->lightFromCanvas(toDisc(e->position()), true);
}

void RelightCanvas::mouseReleaseEvent(QMouseEvent* e) {
  if (!dragging_ || e->button() != Qt::LeftButton) return;
  dragging_ = false;
  view_->lightFromCanvas(toDisc(e->position()), false);
}

}  // namespace md::widgets
