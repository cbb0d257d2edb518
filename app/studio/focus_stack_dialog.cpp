#include "app/studio/focus_stack_dialog.hpp"

#include <QCheckBox>
#include <QCloseEvent>
#include <QEvent>
#include <QFileDialog>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMetaObject>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QSplitter>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/focus/focus_measure.hpp"
#include "core/image/exr_io.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "widgets/fitview/chart_view.hpp"
#include "widgets/imageview/image_view.hpp"

namespace md::studio {

namespace fs = std::filesystem;

namespace {

cv::Mat toGrey32(const cv::Mat& slice) {
  cv::Mat f;
  slice.convertTo(f, CV_32F);
  if (f.channels() == 3) cv::cvtColor(f, f, cv::COLOR_RGB2GRAY);
  else if (f.channels() == 4) cv::cvtColor(f, f, cv::COLOR_RGBA2GRAY);
  return f;
}

double percentile(const cv::Mat& m, double p) {
  std::vector<float> v;
  v.reserve(m.total());
  for (int r = 0; r < m.rows; ++r) {
    const float* q = m.ptr<float>(r);
    for (int c = 0; c < m.cols; ++c)
      if (std::isfinite(q[c])) v.push_back(q[c]);
  }
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, size_t(p / 100.0 * double(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

QString um(double v) { return QString::number(v, 'f', 1) + QStringLiteral(" µm"); }

}  // namespace

cv::Mat FocusStackDialog::depthColours(const cv::Mat& depth_um, double lo, double hi) {
  cv::Mat u8(depth_um.size(), CV_8U);
  const double span = hi > lo ? hi - lo : 1.0;
  for (int r = 0; r < depth_um.rows; ++r) {
    const float* d = depth_um.ptr<float>(r);
    uchar* o = u8.ptr<uchar>(r);
    for (int c = 0; c < depth_um.cols; ++c) o[c] = cv::saturate_cast<uchar>(std::isfinite(d[c]) ? (d[c] - lo) / span * 255.0 : 0.0);
  }
  cv::Mat bgr;
  cv::applyColorMap(u8, bgr, cv::COLORMAP_VIRIDIS);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  // The sRGB codes back to linear, so that ImageView at exposure 0 shows the colour map's own colours.
  cv::Mat lin(rgb.size(), CV_32FC3);
  for (int r = 0; r < rgb.rows; ++r) {
    const uchar* s = rgb.ptr<uchar>(r);
    float* o = lin.ptr<float>(r);
    for (int c = 0; c < rgb.cols * 3; ++c) {
      const double v = s[c] / 255.0;
      o[c] = float(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
    }
  }
  return lin;
}

FocusStackDialog::FocusStackDialog(QWidget* parent)
    : QDialog(parent), fuse_watcher_(new QFutureWatcher<Fused>(this)), curve_watcher_(new QFutureWatcher<Curve>(this)) {
  setObjectName(QStringLiteral("focusStackDialog"));
  setModal(false);
  auto* lay = new QVBoxLayout(this);
  auto* top = new QHBoxLayout;
  open_ = new QPushButton(this);
  open_->setObjectName(QStringLiteral("openStackButton"));
  fuse_button_ = new QPushButton(this);
  fuse_button_->setObjectName(QStringLiteral("fuseButton"));
  cancel_button_ = new QPushButton(this);
  cancel_button_->setObjectName(QStringLiteral("cancelFuseButton"));
  align_ = new QCheckBox(this);
  align_->setObjectName(QStringLiteral("alignCheck"));
  align_->setChecked(true);
  progress_ = new QProgressBar(this);
  progress_->setObjectName(QStringLiteral("fuseProgress"));
  progress_->setRange(0, 1000);
  progress_->setValue(0);
  top->addWidget(open_);
  top->addWidget(align_);
  top->addWidget(fuse_button_);
  top->addWidget(cancel_button_);
  top->addWidget(progress_, 1);
  lay->addLayout(top);
  dir_label_ = new QLabel(this);
  dir_label_->setObjectName(QStringLiteral("stackDir"));
  dir_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  lay->addWidget(dir_label_);

  auto* split = new QSplitter(Qt::Vertical, this);
  auto* images = new QSplitter(Qt::Horizontal, split);
  auto column = [&](QLabel*& title, md::widgets::ImageView*& view, const char* name) {
    auto* w = new QWidget(images);
    auto* v = new QVBoxLayout(w);
    v->setContentsMargins(0, 0, 0, 0);
    title = new QLabel(w);
    view = new md::widgets::ImageView(w);
    view->setObjectName(QString::fromLatin1(name));
    v->addWidget(title);
    v->addWidget(view, 1);
  };
  column(fused_title_, fused_view_, "fusedView");
  column(depth_title_, depth_view_, "depthView");
  auto* bottom = new QWidget(split);
  auto* bl = new QVBoxLayout(bottom);
  bl->setContentsMargins(0, 0, 0, 0);
  curve_label_ = new QLabel(bottom);
  curve_label_->setObjectName(QStringLiteral("curveStatus"));
  chart_ = new md::widgets::ChartView(bottom);
  chart_->setObjectName(QStringLiteral("focusCurveChart"));
  chart_->setMinimumHeight(180);
  bl->addWidget(curve_label_);
  bl->addWidget(chart_, 1);
  split->setStretchFactor(0, 3);
  split->setStretchFactor(1, 2);
  lay->addWidget(split, 1);
  status_label_ = new QLabel(this);
  status_label_->setObjectName(QStringLiteral("fuseStatus"));
  status_label_->setWordWrap(true);
  lay->addWidget(status_label_);

  connect(open_, &QPushButton::clicked, this, &FocusStackDialog::openDialog);
  connect(fuse_button_, &QPushButton::clicked, this, [this] { fuse(); });
  connect(cancel_button_, &QPushButton::clicked, this, &FocusStackDialog::cancel);
  connect(fuse_watcher_, &QFutureWatcher<Fused>::finished, this, &FocusStackDialog::onFused);
  connect(curve_watcher_, &QFutureWatcher<Curve>::finished, this, &FocusStackDialog::onCurve);
  for (auto* v : {fused_view_, depth_view_}) connect(v, &md::widgets::ImageView::pixelClicked, this, [this](int x, int y) { inspectPixel(x, y); });
  retranslate();
  updateControls();
  resize(1100, 800);
}

FocusStackDialog::~FocusStackDialog() {
  cancel_.cancel();
  fuse_watcher_->waitForFinished();
  curve_watcher_->waitForFinished();
}

const md::focus::FuseResult& FocusStackDialog::result() const {
  static const md::focus::FuseResult empty;
  return result_ ? *result_ : empty;
}

bool FocusStackDialog::isBusy() const { return fuse_watcher_->isRunning(); }

QString FocusStackDialog::status() const { return status_; }

void FocusStackDialog::openDialog() {
  const QString start = !dir_.isEmpty() ? dir_ : suggested_;
  const QString d = QFileDialog::getExistingDirectory(this, tr("Open Focus Stack"), start);
  if (!d.isEmpty()) openStack(d);
}

bool FocusStackDialog::openStack(const QString& dir) {
  if (isBusy()) {
    status_ = tr("A fusion is running; cancel it first.");
    status_label_->setText(status_);
    return false;
  }
  try {
    stack_ = md::focus::StackFile::load(dir.toStdString());
  } catch (const md::Error& e) {
    status_ = tr("Cannot open the focus stack: %1").arg(QString::fromStdString(e.what()));
    status_label_->setText(status_);
    md::log::error("studio", status_.toStdString());
    return false;
  }
  dir_ = dir;
  dir_label_->setText(tr("%1 (%n slice(s))", nullptr, int(stack_.frames.size())).arg(dir));
  return fuse();
}

bool FocusStackDialog::fuse() {
  if (dir_.isEmpty() || isBusy()) return false;
  cancel_.reset();
  progress_->setValue(0);
  status_ = tr("Fusing…");
  status_label_->setText(status_);
  const fs::path dir = dir_.toStdString();
  std::vector<fs::path> files;
  std::vector<double> zs;
  for (const auto& f : stack_.frames) {
    files.push_back(dir / f.file);
    zs.push_back(f.z_um);
  }
  const md::focus::StackFile stack = stack_;
  md::focus::FuseOptions opt;
  opt.align = align_->isChecked();
  opt.cancel = &cancel_;
  QPointer<QProgressBar> bar = progress_;
  opt.progress = [bar](double f, const std::string&) {
    QMetaObject::invokeMethod(bar, [bar, f] { if (bar) bar->setValue(int(std::lround(f * 1000))); }, Qt::QueuedConnection);
  };
  fuse_watcher_->setFuture(QtConcurrent::run([files, zs, opt, stack, dir]() -> Fused {
    Fused out;
    try {
      auto r = std::make_shared<md::focus::FuseResult>(md::focus::fuseFiles(files, zs, opt));
      // The slices again, grey, in the fusion's (Z) order, for the focus curves.
      auto greys = std::make_shared<std::vector<cv::Mat>>();
      std::vector<size_t> order(files.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return zs[a] < zs[b]; });
      for (size_t i : order) {
        if (opt.cancel) opt.cancel->check();
        greys->push_back(toGrey32(md::focus::readSlice(files[i])));
      }
      if (stack.truth_all_in_focus && stack.truth_focus_z) {
        const cv::Mat truth = md::readExr(dir / *stack.truth_all_in_focus);
        if (truth.size() == r->image.size() && truth.type() == r->image.type()) out.truth_psnr_db = md::focus::psnrDb(truth, r->image);
        cv::Mat fz = md::readExr(dir / *stack.truth_focus_z);
        if (fz.channels() > 1) cv::extractChannel(fz, fz, 0);
        if (fz.size() == r->depth_um.size() && !r->depth_um.empty()) {
          cv::Mat e = r->depth_um - fz;
          out.truth_depth_rmse_um = std::sqrt(cv::mean(e.mul(e))[0]);
        }
      }
      out.result = std::move(r);
      out.greys = std::move(greys);
    } catch (const md::Cancelled&) {
      out.cancelled = true;
    } catch (const std::exception& e) {
      out.error = QString::fromStdString(e.what());
    }
    return out;
  }));
  updateControls();
  return true;
}

void FocusStackDialog::cancel() { cancel_.cancel(); }

void FocusStackDialog::onFused() {
  Fused f = fuse_watcher_->result();
  updateControls();
  if (f.cancelled || !f.error.isEmpty()) {
    status_ = f.cancelled ? tr("Fusion cancelled.") : tr("Fusion failed: %1").arg(f.error);
    status_label_->setText(status_);
    if (!f.cancelled) md::log::error("studio", status_.toStdString());
    emit fused(false, status_);
    return;
  }
  result_ = f.result;
  greys_ = f.greys;
  truth_psnr_db_ = f.truth_psnr_db;
  truth_depth_rmse_um_ = f.truth_depth_rmse_um;
  const md::focus::FuseResult& r = *result_;
  progress_->setValue(1000);
  cv::Mat shown;
  r.image.convertTo(shown, CV_32F, 1.0 / std::max(1e-12, r.white));
  fused_view_->setImage(shown, tr("Fused"));
  fused_view_->autoExpose();
  depth_lo_um_ = percentile(r.depth_um, 1);
  depth_hi_um_ = percentile(r.depth_um, 99);
  depth_view_->setImage(depthColours(r.depth_um, depth_lo_um_, depth_hi_um_), tr("Depth"));
  depth_view_->setExposure(0.0);
  depth_title_->setText(tr("Depth (stage Z where each pixel is sharpest): %1 (dark) to %2 (bright)").arg(um(depth_lo_um_), um(depth_hi_um_)));
  fused_title_->setText(tr("All in focus: %1 × %2 px from %n slice(s)", nullptr, int(r.z_um.size())).arg(r.image.cols).arg(r.image.rows));
  QString s = tr("Fused in %1 s (read %2, align %3, fuse %4 s).")
                  .arg(r.read_s + r.align_s + r.fuse_s, 0, 'f', 2)
                  .arg(r.read_s, 0, 'f', 2)
                  .arg(r.align_s, 0, 'f', 2)
                  .arg(r.fuse_s, 0, 'f', 2);
  if (truth_psnr_db_ >= 0) s += QLatin1Char(' ') + tr("Against the simulated truth: %1 dB PSNR").arg(truth_psnr_db_, 0, 'f', 2);
  if (truth_depth_rmse_um_ >= 0) s += tr(", depth RMSE %1.").arg(um(truth_depth_rmse_um_));
  s += QLatin1Char(' ') + tr("Click a pixel for its focus curve.");
  status_ = s;
  status_label_->setText(status_);
  md::log::info("studio", "focus stack " + dir_.toStdString() + " fused");
  emit fused(true, status_);
  if (curve_.x >= 0 && curve_.x < r.image.cols && curve_.y < r.image.rows) inspectPixel(curve_.x, curve_.y);
  else inspectPixel(r.image.cols / 2, r.image.rows / 2);
}

bool FocusStackDialog::inspectPixel(int x, int y) {
  if (!result_ || !greys_) return false;
  const auto r = result_;
  if (x < 0 || y < 0 || x >= r->image.cols || y >= r->image.rows) return false;
  if (curve_watcher_->isRunning()) {  // the latest click wins, after the running one
    curve_pending_ = true;
    pending_x_ = x, pending_y_ = y;
    return true;
  }
  const auto greys = greys_;
  curve_watcher_->setFuture(QtConcurrent::run([r, greys, x, y]() -> Curve {
    Curve c;
    c.x = x, c.y = y;
    c.z_um = r->z_um;
    c.depth_um = r->depth_um.empty() ? 0.0 : r->depth_um.at<float>(y, x);
    c.confidence = r->confidence.empty() ? 0.0 : r->confidence.at<float>(y, x);
    const std::vector<md::focus::Measure> ms{md::focus::Measure::Brenner, md::focus::Measure::Tenengrad, md::focus::Measure::Laplacian};
    const int h = kCurveWindowPx / 2;
    for (auto m : ms) {
      c.measures.push_back(md::focus::measureName(m));
      std::vector<double> v;
      for (size_t k = 0; k < greys->size(); ++k) {
        const cv::Mat& g = (*greys)[k];
        const md::focus::SliceAlignment a = k < r->alignment.size() ? r->alignment[k] : md::focus::SliceAlignment{};
        const int cx = int(std::lround(a.scale * x + a.dx_px)), cy = int(std::lround(a.scale * y + a.dy_px));
        const cv::Rect roi = cv::Rect(cx - h, cy - h, kCurveWindowPx, kCurveWindowPx) & cv::Rect(0, 0, g.cols, g.rows);
        v.push_back(roi.width >= 3 && roi.height >= 3 ? md::focus::focusMeasure(g, m, roi) : 0.0);
      }
      const double peak = *std::max_element(v.begin(), v.end());
      std::vector<double> rel(v.size());
      for (size_t k = 0; k < v.size(); ++k) rel[k] = peak > 0 ? v[k] / peak : 0.0;
      c.raw.push_back(std::move(v));
      c.values.push_back(std::move(rel));
    }
    return c;
  }));
  return true;
}

void FocusStackDialog::onCurve() {
  curve_ = curve_watcher_->result();
  showCurve();
  emit curveReady(curve_.x, curve_.y);
  if (curve_pending_) {
    curve_pending_ = false;
    inspectPixel(pending_x_, pending_y_);
  }
}

void FocusStackDialog::showCurve() {
  chart_->clearSeries();
  const QColor colours[] = {QColor(31, 119, 180), QColor(255, 127, 14), QColor(44, 160, 44)};
  for (size_t i = 0; i < curve_.values.size(); ++i)
    chart_->addSeries(curve_.z_um, curve_.values[i], colours[i % 3], QString::fromStdString(curve_.measures[i]));
  if (!curve_.z_um.empty()) chart_->addSeries({curve_.depth_um, curve_.depth_um}, {0.0, 1.0}, QColor(200, 30, 30), tr("fused depth"));
  chart_->setAxisTitles(tr("Z (µm)"), tr("focus measure / its peak"));
  chart_->rescale();
  curve_label_->setText(tr("Pixel (%1, %2): sharpest at %3, confidence %4 (measures over %5 × %5 px)")
                            .arg(curve_.x)
                            .arg(curve_.y)
                            .arg(um(curve_.depth_um))
                            .arg(curve_.confidence, 0, 'f', 2)
                            .arg(kCurveWindowPx));
}

void FocusStackDialog::updateControls() {
  const bool busy = isBusy();
  open_->setEnabled(!busy);
  fuse_button_->setEnabled(!busy && !dir_.isEmpty());
  align_->setEnabled(!busy);
  cancel_button_->setEnabled(busy);
}

void FocusStackDialog::retranslate() {
  setWindowTitle(tr("Focus Stack"));
  open_->setText(tr("Open Stack…"));
  open_->setToolTip(tr("A folder with stack.json (microdome focus stack, or a tall-sample capture's focus/stack)"));
  fuse_button_->setText(tr("Fuse"));
  cancel_button_->setText(tr("Cancel"));
  align_->setText(tr("Align slices"));
  align_->setToolTip(tr("Fit a magnification and shift between neighbouring slices (off: the slices as they are)"));
  if (dir_.isEmpty()) dir_label_->setText(tr("No stack open."));
  if (!result_) {
    fused_title_->setText(tr("All in focus"));
    depth_title_->setText(tr("Depth"));
    curve_label_->setText(tr("Click a pixel of either image for its focus curve."));
  } else {
    showCurve();
  }
}

void FocusStackDialog::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QDialog::changeEvent(e);
}

void FocusStackDialog::closeEvent(QCloseEvent* e) {
  cancel_.cancel();
  QDialog::closeEvent(e);
}

}  // namespace md::studio
