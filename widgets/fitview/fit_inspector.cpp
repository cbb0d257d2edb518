#include "widgets/fitview/fit_inspector.hpp"
#include "widgets/log/core_text.hpp"

#include <QCheckBox>
#include <QLocale>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QEvent>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>
#include <QTabWidget>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/relight/render.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "widgets/fitview/chart_view.hpp"

namespace md::widgets {

namespace {

// Distinct colours for the bases (the "tab10" palette of matplotlib, a public colour list).
QColor basisColour(int k) {
  static const QColor c[] = {QColor(31, 119, 180), QColor(255, 127, 14), QColor(44, 160, 44),  QColor(214, 39, 40),
                             QColor(148, 103, 189), QColor(140, 86, 75),  QColor(227, 119, 194), QColor(127, 127, 127),
                             QColor(188, 189, 34),  QColor(23, 190, 207)};
  return c[k % 10];
}

// An albedo shown as a colour: the sRGB curve of the linear value over `white` (the fitted albedos
// carry the session's radiometric scale, so the brightest channel of all bases is shown as 1).
QColor albedoColour(const Eigen::Vector3d& rgb, double white) {
  const double m = white > 0 ? white : 1.0;
  auto ch = [m](double v) {
    const double t = std::clamp(v / m, 0.0, 1.0);
    const double s = t <= 0.0031308 ? 12.92 * t : 1.055 * std::pow(t, 1 / 2.4) - 0.055;
    return static_cast<int>(std::lround(255 * s));
  };
  return QColor(ch(rgb.x()), ch(rgb.y()), ch(rgb.z()));
}

// theta_h (degrees) where the NDF falls to half its value at the pole (linear between bin centres);
// negative when it never does within 90 degrees.
double halfWidthDeg(const std::array<double, svbrdf::kNdfBins>& ndf) {
  const double half = 0.5 * ndf[0];
  if (!(half > 0)) return -1;
  for (int b = 1; b < svbrdf::kNdfBins; ++b)
    if (ndf[size_t(b)] <= half) {
      const double d0 = ndf[size_t(b - 1)], d1 = ndf[size_t(b)];
      const double t = d0 > d1 ? (d0 - half) / (d0 - d1) : 0.0;
      return (b - 1) + 0.5 + t;
    }
  return -1;
}

double luminance(const Eigen::Vector3d& v) { return 0.2126 * v.x() + 0.7152 * v.y() + 0.0722 * v.z(); }

// Runs `work` on the global thread pool. Its value, or the message of the exception that stopped
// it, comes back in an Outcome stamped with `generation`.
template <class Result, class Work>
QFuture<Result> runGuarded(int generation, Work work) {
  return QtConcurrent::run([generation, work = std::move(work)]() -> Result {
    Result r;
    r.generation = generation;
    try {
      r.value = work();
    } catch (const std::exception& e) {
      r.error = QString::fromStdString(e.what());
    }
    return r;
  });
}

// Per basis, the share of the field where it has the largest (and a positive) weight.
std::vector<double> dominantShares(const svbrdf::Svbrdf& fit) {
  const int K = fit.K();
  std::vector<long long> dominant(size_t(K), 0);
  long long pixels = 0;
  for (int r = 0; r < fit.weights.rows; ++r) {
    const float* w = fit.weights.ptr<float>(r);
    for (int c = 0; c < fit.weights.cols; ++c, w += K) {
      const int k = static_cast<int>(std::max_element(w, w + K) - w);
      if (w[k] > 0) ++dominant[size_t(k)];
      ++pixels;
    }
  }
  std::vector<double> share(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) share[size_t(k)] = double(dominant[size_t(k)]) / double(std::max(1LL, pixels));
  return share;
}

QString threeValues(const Eigen::Vector3d& v) {
  return QStringLiteral("%1; %2; %3").arg(QLocale().toString(v.x(), 'g', 3)).arg(QLocale().toString(v.y(), 'g', 3)).arg(QLocale().toString(v.z(), 'g', 3));
}

}  // namespace

FitInspector::FitInspector(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("fitInspector"));
  tabs_ = new QTabWidget(this);
  tabs_->setObjectName(QStringLiteral("fitTabs"));

  auto* bases = new QWidget(tabs_);
  status_ = new QLabel(bases);
  status_->setObjectName(QStringLiteral("fitStatus"));
  status_->setWordWrap(true);
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  table_ = new QTableWidget(0, 6, bases);
  table_->setObjectName(QStringLiteral("basisTable"));
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->verticalHeader()->hide();
  table_->horizontalHeader()->setStretchLastSection(true);
  ndfChart_ = new ChartView(bases);
  ndfChart_->setObjectName(QStringLiteral("ndfChart"));
  ndfChart_->setLogY(true);
  auto* bl = new QVBoxLayout(bases);
  bl->addWidget(status_);
  bl->addWidget(table_, 1);
  bl->addWidget(ndfChart_, 2);

  auto* pixel = new QWidget(tabs_);
  xSpin_ = new QSpinBox(pixel);
  xSpin_->setObjectName(QStringLiteral("pixelX"));
  ySpin_ = new QSpinBox(pixel);
  ySpin_->setObjectName(QStringLiteral("pixelY"));
  inspectButton_ = new QPushButton(pixel);
  inspectButton_->setObjectName(QStringLiteral("inspectButton"));
  axisCombo_ = new QComboBox(pixel);
  axisCombo_->setObjectName(QStringLiteral("axisCombo"));
  for (int i = 0; i < 4; ++i) axisCombo_->addItem(QString(), i);
  logCheck_ = new QCheckBox(pixel);
  logCheck_->setObjectName(QStringLiteral("logCheck"));
  logCheck_->setChecked(true);
  pixelInfo_ = new QLabel(pixel);
  pixelInfo_->setObjectName(QStringLiteral("pixelInfo"));
  pixelInfo_->setWordWrap(true);
  pixelInfo_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  pixelChart_ = new ChartView(pixel);
  pixelChart_->setObjectName(QStringLiteral("pixelChart"));
  pixelChart_->setLogY(true);
  auto* row = new QHBoxLayout;
  row->addWidget(new QLabel(QStringLiteral("x"), pixel));
  row->addWidget(xSpin_);
  row->addWidget(new QLabel(QStringLiteral("y"), pixel));
  row->addWidget(ySpin_);
  row->addWidget(inspectButton_);
  row->addStretch(1);
  row->addWidget(axisCombo_);
  row->addWidget(logCheck_);
  auto* pl = new QVBoxLayout(pixel);
  pl->addLayout(row);
  pl->addWidget(pixelInfo_);
  pl->addWidget(pixelChart_, 1);

  auto* relightTab = new QWidget(tabs_);
  azimuthSpin_ = new QDoubleSpinBox(relightTab);
  azimuthSpin_->setObjectName(QStringLiteral("azimuth"));
  azimuthSpin_->setRange(0.0, 360.0);
  azimuthSpin_->setWrapping(true);
  azimuthSpin_->setDecimals(1);
  azimuthSpin_->setValue(135.0);
  azimuthSpin_->setSuffix(QStringLiteral("°"));
  elevationSpin_ = new QDoubleSpinBox(relightTab);
  elevationSpin_->setObjectName(QStringLiteral("elevation"));
  elevationSpin_->setRange(1.0, 90.0);
  elevationSpin_->setDecimals(1);
  elevationSpin_->setValue(30.0);
  elevationSpin_->setSuffix(QStringLiteral("°"));
  renderButton_ = new QPushButton(relightTab);
  renderButton_->setObjectName(QStringLiteral("renderButton"));
  renderInfo_ = new QLabel(relightTab);
  renderInfo_->setObjectName(QStringLiteral("renderInfo"));
  renderInfo_->setWordWrap(true);
  auto* form = new QFormLayout;
  azimuthLabel_ = new QLabel(relightTab);
  elevationLabel_ = new QLabel(relightTab);
  form->addRow(azimuthLabel_, azimuthSpin_);
  form->addRow(elevationLabel_, elevationSpin_);
  auto* rl = new QVBoxLayout(relightTab);
  rl->addLayout(form);
  rl->addWidget(renderButton_);
  rl->addWidget(renderInfo_);
  rl->addStretch(1);

  auto* conv = new QWidget(tabs_);
  convergenceInfo_ = new QLabel(conv);
  convergenceInfo_->setObjectName(QStringLiteral("convergenceInfo"));
  convergenceInfo_->setWordWrap(true);
  iterChart_ = new ChartView(conv);
  iterChart_->setObjectName(QStringLiteral("iterationChart"));
  kChart_ = new ChartView(conv);
  kChart_->setObjectName(QStringLiteral("kChart"));
  auto* cl = new QVBoxLayout(conv);
  cl->addWidget(convergenceInfo_);
  cl->addWidget(iterChart_, 1);
  cl->addWidget(kChart_, 1);

  tabs_->addTab(bases, QString());
  tabs_->addTab(pixel, QString());
  tabs_->addTab(conv, QString());
  tabs_->addTab(relightTab, QString());
  auto* lay = new QVBoxLayout(this);
  lay->setContentsMargins(0, 0, 0, 0);
  lay->addWidget(tabs_);

  loadWatcher_ = new QFutureWatcher<Outcome<Loaded>>(this);
  inspectWatcher_ = new QFutureWatcher<Outcome<std::shared_ptr<const eval::PixelInspection>>>(this);
  renderWatcher_ = new QFutureWatcher<Outcome<cv::Mat>>(this);
  connect(renderWatcher_, &QFutureWatcher<Outcome<cv::Mat>>::finished, this, &FitInspector::onRendered);
  connect(renderButton_, &QPushButton::clicked, this, [this] { relight(azimuthSpin_->value(), elevationSpin_->value()); });
  connect(loadWatcher_, &QFutureWatcher<Outcome<Loaded>>::finished, this, &FitInspector::onLoaded);
  connect(inspectWatcher_, &QFutureWatcher<Outcome<std::shared_ptr<const eval::PixelInspection>>>::finished, this,
          &FitInspector::onInspected);
  connect(inspectButton_, &QPushButton::clicked, this, [this] { inspectPixel(xSpin_->value(), ySpin_->value()); });
  connect(axisCombo_, &QComboBox::currentIndexChanged, this, [this](int i) { setAxis(static_cast<Axis>(i)); });
  connect(logCheck_, &QCheckBox::toggled, this, [this](bool on) {
    pixelChart_->setLogY(on);
    plotPixel();
  });
  connect(table_, &QTableWidget::cellDoubleClicked, this, [this](int r, int) {
    const cv::Mat m = weightMap(r);
    if (!m.empty()) emit mapRequested(m, tr("weights of basis %1").arg(r));
  });
  retranslate();
  updateStatus();
}

// The workers capture values and shared pointers only, never `this`: a running load or inspection
// may outlive the widget (its result is then dropped), so closing the window never waits for one.
FitInspector::~FitInspector() = default;

bool FitInspector::isBusy() const { return loading_ || inspecting_ || rendering_ || pending_; }

int FitInspector::basisCount() const { return inspector_ ? inspector_->fit().K() : 0; }

QString FitInspector::statusText() const { return status_->text(); }
QString FitInspector::pixelText() const { return pixelInfo_->text(); }
QString FitInspector::convergenceText() const { return convergenceInfo_->text(); }

cv::Mat FitInspector::weightMap(int k) const {
  if (!inspector_ || k < 0 || k >= inspector_->fit().K()) return {};
  cv::Mat out;
  cv::extractChannel(inspector_->fit().weights, out, k);
  return out;
}

void FitInspector::setSession(const QString& dir) {
  dir_ = dir;
  ++generation_;
  inspector_.reset();
  inspection_.reset();
  noFit_ = false;
  error_.clear();
  pending_ = false;
  loading_ = false;
  table_->setRowCount(0);
  ndfChart_->clearSeries();
  pixelChart_->clearSeries();
  iterChart_->clearSeries();
  kChart_->clearSeries();
  convergenceInfo_->clear();
  pixelInfo_->clear();
  if (!dir.isEmpty()) {
    const int gen = generation_;
    const std::string path = dir.toStdString();
    loading_ = true;
    loadWatcher_->setFuture(runGuarded<Outcome<Loaded>>(gen, [path]() {
      Loaded r;
      const Session s = Session::open(path, Session::Mode::ReadOnly);
      if (!std::filesystem::exists(s.resultsDir() / "svbrdf" / "bases.json")) {
        r.noFit = true;
        return r;
      }
      r.inspector = std::make_shared<const eval::PixelInspector>(s);
      r.dominantShare = dominantShares(r.inspector->fit());
      return r;
    }));
  }
  updateStatus();
}

void FitInspector::onLoaded() {
  const Outcome<Loaded> r = loadWatcher_->result();
  if (r.generation != generation_) return;  // a later setSession replaced it (its own load follows)
  loading_ = false;
  noFit_ = r.value.noFit;
  error_ = r.error;
  inspector_ = r.value.inspector;
  if (!error_.isEmpty()) {
    md::log::warning("fit inspector", "cannot load the fit: " + error_.toStdString());
    emit loadFailed(error_);
  }
  if (inspector_) {
    const cv::Size sz = inspector_->size();
    xSpin_->setRange(0, sz.width - 1);
    ySpin_->setRange(0, sz.height - 1);
    fillBases(r.value.dominantShare);
    fillConvergence();
    emit fitLoaded(inspector_->fit().K());
  }
  updateStatus();
}

void FitInspector::inspectPixel(int x, int y) {
  if (!inspector_) return;
  if (inspecting_) {
    pending_ = true;
    pendingX_ = x;
    pendingY_ = y;
    return;
  }
  startInspection(x, y);
}

void FitInspector::startInspection(int x, int y) {
  xSpin_->setValue(x);
  ySpin_->setValue(y);
  const std::shared_ptr<const eval::PixelInspector> insp = inspector_;
  const int gen = generation_;
  pixelInfo_->setText(tr("Inspecting pixel (%1, %2)...").arg(x).arg(y));
  inspecting_ = true;
  inspectWatcher_->setFuture(runGuarded<Outcome<std::shared_ptr<const eval::PixelInspection>>>(
      gen, [insp, x, y]() { return std::make_shared<const eval::PixelInspection>(insp->inspect(x, y)); }));
}

void FitInspector::onInspected() {
  const Outcome<std::shared_ptr<const eval::PixelInspection>> r = inspectWatcher_->result();
  inspecting_ = false;
  if (r.generation == generation_) {
    if (r.value) {
      inspection_ = r.value;
      plotPixel();
      tabs_->setCurrentIndex(1);
      emit pixelInspected(inspection_->x, inspection_->y);
    } else {
      pixelInfo_->setText(r.error);
      emit inspectionFailed(r.error);
    }
  }
  if (pending_ && inspector_) {
    pending_ = false;
    startInspection(pendingX_, pendingY_);
  }
}

void FitInspector::relight(double azimuth_deg, double elevation_deg) {
  if (!inspector_ || rendering_) return;
  const double az = azimuth_deg * 3.14159265358979323846 / 180.0, el = elevation_deg * 3.14159265358979323846 / 180.0;
  relight::RenderLight light;
  light.kind = relight::RenderLight::Kind::Directional;
  light.direction = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const std::shared_ptr<const eval::PixelInspector> insp = inspector_;
  const int gen = generation_;
  const QString title = tr("relit: azimuth %1°, elevation %2°").arg(QLocale().toString(azimuth_deg, 'f', 1)).arg(QLocale().toString(elevation_deg, 'f', 1));
  rendering_ = true;
  renderButton_->setEnabled(false);
  renderInfo_->setText(tr("Rendering..."));
  renderTitle_ = title;
  renderWatcher_->setFuture(runGuarded<Outcome<cv::Mat>>(gen, [insp, light]() {
    relight::RenderOptions ro;
    ro.view = insp->rig().camera.view;
    return relight::render(insp->fit(), insp->rig(), light, ro);
  }));
}

void FitInspector::onRendered() {
  const Outcome<cv::Mat> r = renderWatcher_->result();
  rendering_ = false;
  renderButton_->setEnabled(inspector_ != nullptr);
  if (r.generation != generation_) return;
  if (!r.error.isEmpty()) {
    renderInfo_->setText(r.error);
    return;
  }
  renderInfo_->setText(tr("%1: shown in the Image panel.").arg(renderTitle_));
  emit mapRequested(r.value, renderTitle_);
}

void FitInspector::setAxis(Axis a) {
  axis_ = a;
  if (axisCombo_->currentIndex() != static_cast<int>(a)) axisCombo_->setCurrentIndex(static_cast<int>(a));
  plotPixel();
}

void FitInspector::fillBases(const std::vector<double>& dominantShare) {
  const svbrdf::Svbrdf& fit = inspector_->fit();
  const int K = fit.K();
  table_->setRowCount(K);
  ndfChart_->clearSeries();
  std::vector<double> theta(svbrdf::kNdfBins);
  for (int b = 0; b < svbrdf::kNdfBins; ++b) theta[size_t(b)] = b + 0.5;
  double white = 0;
  for (const svbrdf::Basis& b : fit.bases) white = std::max(white, b.diffuse_rgb.maxCoeff());
  for (int k = 0; k < K; ++k) {
    const svbrdf::Basis& b = fit.bases[size_t(k)];
    auto* name = new QTableWidgetItem(b.name.empty() ? tr("basis %1").arg(k) : QString::fromStdString(b.name));
    name->setForeground(basisColour(k));
    auto* diffuse = new QTableWidgetItem(threeValues(b.diffuse_rgb));
    const QColor swatch = albedoColour(b.diffuse_rgb, white);
    diffuse->setBackground(swatch);
    diffuse->setForeground(swatch.lightnessF() > 0.5 ? Qt::black : Qt::white);
    const double hw = halfWidthDeg(b.ndf);
    table_->setItem(k, 0, name);
    table_->setItem(k, 1, diffuse);
    table_->setItem(k, 2, new QTableWidgetItem(QLocale().toString(b.specular, 'g', 4)));
    table_->setItem(k, 3, new QTableWidgetItem(threeValues(b.fresnel_rgb)));
    table_->setItem(k, 4, new QTableWidgetItem(hw < 0 ? QStringLiteral("> 90°") : QStringLiteral("%1°").arg(QLocale().toString(hw, 'f', 1))));
    table_->setItem(k, 5, new QTableWidgetItem(QStringLiteral("%1 %").arg(QLocale().toString(100.0 * dominantShare[size_t(k)], 'f', 1))));
    std::vector<double> d(b.ndf.begin(), b.ndf.end());
    ndfChart_->addSeries(theta, d, basisColour(k), name->text());
  }
  table_->resizeColumnsToContents();
}

void FitInspector::fillConvergence() {
  iterChart_->clearSeries();
  kChart_->clearSeries();
  const Json& rep = inspector_->fitReport();
  auto number = [](const Json& j, const char* key) {
    return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
  };
  QStringList notes;
  if (rep.is_object() && rep.contains("iterations") && rep["iterations"].is_array()) {
    std::vector<double> it, train, cv, held, itDropped, cvDropped;
    for (const Json& e : rep["iterations"]) {
      const double i = number(e, "iteration");
      if (e.value("kept", true)) {
        it.push_back(i);
        train.push_back(number(e, "train_rmse"));
        cv.push_back(number(e, "cv_rmse"));
        held.push_back(number(e, "heldout_rmse"));
      } else {
        itDropped.push_back(i);
        cvDropped.push_back(number(e, "cv_rmse"));
      }
    }
    iterChart_->addSeries(it, train, QColor(31, 119, 180), tr("training RMSE"));
    iterChart_->addSeries(it, cv, QColor(44, 160, 44), tr("10-fold CV RMSE"));
    iterChart_->addSeries(it, held, QColor(255, 127, 14), tr("held-out RMSE"));
    if (!itDropped.empty())
      iterChart_->addSeries(itDropped, cvDropped, QColor(214, 39, 40), tr("CV RMSE, discarded iteration"), ChartView::Style::Points);
    iterChart_->setAxisTitles(tr("iteration"), tr("RMSE (DN/s)"));
    double lastIt = 1;
    for (double v : it) lastIt = std::max(lastIt, v);
    for (double v : itDropped) lastIt = std::max(lastIt, v);
    iterChart_->setIntegerX(1, static_cast<int>(lastIt));
    notes << tr("%n kept iteration(s)", "", static_cast<int>(it.size()));
  }
  if (rep.is_object() && rep.contains("k_selection") && rep["k_selection"].is_array() && !rep["k_selection"].empty()) {
    // fit.json's K choice: the sweep's CV errors, the smallest K within the tolerance of the lowest
    // (k_auto_tolerance), then the small-material check's accepted candidates (k_small_materials)
    std::vector<double> k, err;
    const double chosen = number(rep, "K");
    for (const Json& e : rep["k_selection"]) {
      k.push_back(number(e, "K"));
      err.push_back(number(e, "cv_error"));
    }
    double tol = 0.03;
    if (rep.contains("options") && rep["options"].is_object()) {
      const double t = number(rep["options"], "k_auto_tolerance");
      if (std::isfinite(t)) tol = t;
    }
    size_t best = 0;
    for (size_t i = 1; i < err.size(); ++i)
      if (err[i] < err[best]) best = i;
    size_t cvPick = best;
    for (size_t i = 0; i < err.size(); ++i)
      if (err[i] <= err[best] * (1 + tol)) {
        cvPick = i;
        break;
      }
    std::vector<const Json*> added;
    if (rep.contains("k_small_materials") && rep["k_small_materials"].is_array())
      for (const Json& m : rep["k_small_materials"])
        if (m.is_object() && m.value("accepted", false)) added.push_back(&m);
    kChart_->addSeries(k, err, QColor(31, 119, 180), tr("CV error of the K sweep"));
    kChart_->addSeries({k[cvPick]}, {err[cvPick]}, QColor(214, 39, 40), tr("K chosen by cross-validation"), ChartView::Style::Points);
    for (size_t i = 0; i < k.size(); ++i)
      if (k[i] == chosen && i != cvPick)
        kChart_->addSeries({k[i]}, {err[i]}, QColor(148, 103, 189), tr("K of the fit (small-material check)"), ChartView::Style::Points);
    kChart_->setAxisTitles(tr("number of bases K"), tr("CV error"));
    kChart_->setIntegerX(static_cast<int>(k.front()), static_cast<int>(k.back()));
    const QLocale loc;
    QString choice = tr("the K sweep's CV error is lowest at K = %1 (of %2 to %3); cross-validation chose K = %4, the smallest within %5 % of it")
                         .arg(k[best])
                         .arg(k.front())
                         .arg(k.back())
                         .arg(k[cvPick])
                         .arg(loc.toString(100.0 * tol, 'g', 3));
    if (!added.empty()) {
      QStringList parts;
      for (const Json* m : added)
        parts << tr("K = %1 for a material on %2 % of the pixels (its error %3 % without, %4 % with its own basis)")
                     .arg(number(*m, "K"))
                     .arg(loc.toString(100.0 * number(*m, "share"), 'f', 1))
                     .arg(loc.toString(100.0 * number(*m, "error_before"), 'f', 0))
                     .arg(loc.toString(100.0 * number(*m, "error_after"), 'f', 0));
      choice += QStringLiteral("; ") + tr("the small-material check added %n basis(es): %1", "", static_cast<int>(added.size()))
                                           .arg(parts.join(QStringLiteral(", ")));
    }
    if (std::isfinite(chosen) && chosen != k[cvPick]) choice += QStringLiteral("; ") + tr("the fit has K = %1").arg(chosen);
    notes << choice;
  } else {
    notes << tr("K was set, not chosen by cross-validation (no K sweep in fit.json)");
  }
  convergenceInfo_->setText(notes.join(QStringLiteral("; ")) + QStringLiteral("."));
}

void FitInspector::plotPixel() {
  pixelChart_->clearSeries();
  if (!inspection_) return;
  const eval::PixelInspection& p = *inspection_;
  std::vector<double> xt, yt, xh, yh, xo, yo, xp, yp;
  for (const eval::LightObservation& ob : p.lights) {
    double x = 0;
    switch (axis_) {
      case Axis::ThetaH: x = ob.theta_h_deg; break;
      case Axis::ThetaD: x = ob.theta_d_deg; break;
      case Axis::ThetaI: x = ob.theta_i_deg; break;
      case Axis::Light: x = ob.light; break;
    }
    const double obs = ob.valid ? luminance(ob.observed) : std::nan("");
    if (ob.saturated || ob.cast_shadow) {
      xo.push_back(x), yo.push_back(obs);
    } else if (ob.heldout) {
      xh.push_back(x), yh.push_back(obs);
    } else {
      xt.push_back(x), yt.push_back(obs);
    }
    xp.push_back(x), yp.push_back(luminance(ob.predicted));
  }
  pixelChart_->addSeries(xp, yp, QColor(20, 20, 20), tr("predicted"), ChartView::Style::Points);
  pixelChart_->addSeries(xt, yt, QColor(31, 119, 180), tr("observed (training)"), ChartView::Style::Points);
  pixelChart_->addSeries(xh, yh, QColor(255, 127, 14), tr("observed (held out)"), ChartView::Style::Points);
  pixelChart_->addSeries(xo, yo, QColor(170, 170, 170), tr("left out (saturated, shadowed)"), ChartView::Style::Points);
  pixelChart_->setAxisTitles(axisCombo_->currentText(), tr("luminance (DN/s)"));
  QStringList w;
  for (size_t k = 0; k < p.weights.size(); ++k) w << QLocale().toString(p.weights[k], 'g', 3);
  const double tilt = std::acos(std::clamp(p.normal.z(), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
  pixelInfo_->setText(tr("Pixel (%1, %2): normal (%3), tilt %4°; weights %5.\n"
                         "Error: training %6 % (%7 values), held out %8 % (%9 values); "
                         "left out: %10 saturated, %11 cast-shadowed.")
                          .arg(p.x)
                          .arg(p.y)
                          .arg(threeValues(p.normal))
                          .arg(QLocale().toString(tilt, 'f', 2))
                          .arg(w.join(QStringLiteral(" / ")))
                          .arg(QLocale().toString(100.0 * p.train.rel, 'f', 1))
                          .arg(p.train.values)
                          .arg(QLocale().toString(100.0 * p.heldout.rel, 'f', 1))
                          .arg(p.heldout.values)
                          .arg(p.saturated)
                          .arg(p.cast_shadows));
  if (p.truth)
    pixelInfo_->setText(pixelInfo_->text() + QStringLiteral("\n") +
                        tr("Ground truth: %1; the fitted normal is %2° from the true one.")
                            .arg(QString::fromStdString(p.truth->material))
                            .arg(QLocale().toString(p.truth->normal_error_deg, 'f', 2)));
}

void FitInspector::updateStatus() {
  const bool ready = inspector_ != nullptr;
  inspectButton_->setEnabled(ready);
  renderButton_->setEnabled(ready && !rendering_);
  xSpin_->setEnabled(ready);
  ySpin_->setEnabled(ready);
  if (dir_.isEmpty()) {
    status_->setText(tr("Open a session to inspect its SVBRDF fit."));
  } else if (loading_) {
    status_->setText(tr("Loading the fit..."));
  } else if (!error_.isEmpty()) {
    status_->setText(tr("The fit could not be loaded:\n%1").arg(error_));
  } else if (noFit_) {
    status_->setText(tr("This session has no SVBRDF fit yet. Fit one with Process ▸ Fit SVBRDF... (after Process ▸ "
                        "Compute Normals); it is shown here when it is done."));
  } else if (ready) {
    const Json& rep = inspector_->fitReport();
    QString text = tr("%n basis BRDF(s), %1 x %2 px, %3 point lights (%4 held out).", "", inspector_->fit().K())
                       .arg(inspector_->size().width)
                       .arg(inspector_->size().height)
                       .arg(inspector_->lightCount())
                       .arg(inspector_->heldoutConditions().size());
    if (rep.is_object() && rep.contains("iterations") && rep["iterations"].is_array())
      text += QStringLiteral(" ") + tr("%n iteration(s)", "", static_cast<int>(rep["iterations"].size()));
    if (rep.is_object() && rep.contains("stopped_because") && rep["stopped_because"].is_string())
      text += QStringLiteral("; ") + tr("stopped: %1").arg(coreText(rep["stopped_because"].get<std::string>()));
    if (rep.is_object() && rep.contains("seconds_total") && rep["seconds_total"].is_number())
      text += QStringLiteral("; ") + tr("%1 s").arg(QLocale().toString(rep["seconds_total"].get<double>(), 'f', 1));
    status_->setText(text + QStringLiteral(". ") + tr("Click a pixel in the Image panel to inspect it; double-click a basis for its weight map."));
  }
}

void FitInspector::retranslate() {
  tabs_->setTabText(0, tr("Bases"));
  tabs_->setTabText(1, tr("Pixel"));
  tabs_->setTabText(2, tr("Convergence"));
  tabs_->setTabText(3, tr("Relight"));
  renderButton_->setText(tr("Render"));
  azimuthLabel_->setText(tr("Azimuth (from +x toward +y):"));
  elevationLabel_->setText(tr("Elevation (above the stage):"));
  renderInfo_->setText(tr("A distant white light of unit intensity from this direction, seen from the rig's camera; the picture opens in the Image panel."));
  table_->setHorizontalHeaderLabels({tr("Basis"), tr("Diffuse albedo (RGB)"), tr("Specular"), tr("Fresnel (RGB)"),
                                     tr("Lobe half width"), tr("Dominates")});
  ndfChart_->setAxisTitles(tr("theta_h (degrees)"), tr("NDF D (1/sr)"));
  inspectButton_->setText(tr("Inspect"));
  axisCombo_->setItemText(0, tr("theta_h (degrees)"));
  axisCombo_->setItemText(1, tr("theta_d (degrees)"));
  axisCombo_->setItemText(2, tr("theta_i (degrees)"));
  axisCombo_->setItemText(3, tr("light index"));
  logCheck_->setText(tr("log scale"));
  updateStatus();
  plotPixel();
}

void FitInspector::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QWidget::changeEvent(e);
}

}  // namespace md::widgets
