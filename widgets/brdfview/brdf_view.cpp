#include "widgets/brdfview/brdf_view.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkLineSource.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include "widgets/fitview/chart_view.hpp"

namespace md::widgets {

namespace {

// The dynamic range shown in log colour: three decades below the peak.
constexpr double kDecades = 3.0;

vtkSmartPointer<vtkActor> lineActor(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, double g, double bl) {
  auto src = vtkSmartPointer<vtkLineSource>::New();
  src->SetPoint1(a.x(), a.y(), a.z());
  src->SetPoint2(b.x(), b.y(), b.z());
  auto m = vtkSmartPointer<vtkPolyDataMapper>::New();
  m->SetInputConnection(src->GetOutputPort());
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(m);
  actor->GetProperty()->SetColor(r, g, bl);
  actor->GetProperty()->SetLineWidth(3);
  actor->GetProperty()->LightingOff();
  return actor;
}

// Hue from blue (low) to red (high), as the lobe's lookup table.
QColor falseColour(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return QColor::fromHsvF(float(0.667 * (1.0 - t)), 1.0f, 1.0f);
}

QString basisLabel(const svbrdf::Basis& b, int k) {
  return b.name.empty() ? QObject::tr("Basis %1").arg(k) : QString::fromStdString(b.name);
}

}  // namespace

// ---- BasisLobeView ----

BasisLobeView::BasisLobeView(QWidget* parent) : VtkView(parent) {
  setObjectName(QStringLiteral("basisLobeView"));
  renderer()->SetBackground(0.10, 0.11, 0.13);
  lut_ = vtkSmartPointer<vtkLookupTable>::New();
  lut_->SetHueRange(0.667, 0.0);
  lut_->SetScaleToLog10();
  lut_->SetRange(1e-3, 1);
  lut_->Build();
  bar_ = vtkSmartPointer<vtkScalarBarActor>::New();
  bar_->SetLookupTable(lut_);
  bar_->SetTitle(tr("BRDF (1/sr)").toUtf8().constData());
  bar_->SetNumberOfLabels(4);
  bar_->SetLabelFormat("%.2g");
  bar_->SetMaximumWidthInPixels(80);
  bar_->SetPosition(0.86, 0.1);
  bar_->SetWidth(0.12);
  bar_->SetHeight(0.8);
  renderer()->AddViewProp(bar_);
  caption_ = vtkSmartPointer<vtkTextActor>::New();
  caption_->GetTextProperty()->SetFontSize(12);
  caption_->GetTextProperty()->SetColor(0.85, 0.87, 0.9);
  caption_->SetPosition(6, 6);
  renderer()->AddViewProp(caption_);
  vtkCamera* cam = renderer()->GetActiveCamera();
  cam->SetFocalPoint(0, 0, 0.35);
  cam->SetPosition(0.4, -3.2, 1.8);
  cam->SetViewUp(0, 0, 1);
}

BasisLobeView::~BasisLobeView() = default;

void BasisLobeView::setBasis(const svbrdf::Basis& b) {
  basis_ = b;
  hasBasis_ = true;
  rebuild();
}

void BasisLobeView::setIncident(double theta_deg, double phi_deg) {
  thetaI_ = std::clamp(theta_deg, 0.0, 89.0);
  phiI_ = phi_deg;
  if (hasBasis_) rebuild();
}

QColor BasisLobeView::colourForValue(double brdf) const {
  double rgb[3];
  lut_->GetColor(brdf, rgb);
  return QColor::fromRgbF(float(rgb[0]), float(rgb[1]), float(rgb[2]));
}

void BasisLobeView::rebuild() {
  vtkRenderer* ren = renderer();
  for (vtkActor* a : {surface_.Get(), lightRay_.Get(), normalAxis_.Get()})
    if (a) ren->RemoveActor(a);
  lobe_ = brdfplot::lobe(basis_, incident());
  const double peak = lobe_.maxValue > 0 ? lobe_.maxValue : 1.0;
  lut_->SetRange(peak * std::pow(10.0, -kDecades), peak);
  lut_->Build();
  const int T = lobe_.thetaSteps, P = lobe_.phiSteps;
  auto pts = vtkSmartPointer<vtkPoints>::New();
  auto vals = vtkSmartPointer<vtkFloatArray>::New();
  vals->SetName("brdf");
  for (size_t k = 0; k < lobe_.directions.size(); ++k) {
    const Eigen::Vector3d p = lobe_.directions[k] * (lobe_.values[k] / peak);
    pts->InsertNextPoint(p.x(), p.y(), p.z());
    vals->InsertNextValue(float(std::max(lobe_.values[k], peak * 1e-6)));
  }
  auto quads = vtkSmartPointer<vtkCellArray>::New();
  for (int t = 0; t < T; ++t)
    for (int p = 0; p < P; ++p) {
      const vtkIdType q[4] = {t * P + p, t * P + (p + 1) % P, (t + 1) * P + (p + 1) % P, (t + 1) * P + p};
      quads->InsertNextCell(4, q);
    }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetPolys(quads);
  pd->GetPointData()->SetScalars(vals);
  auto m = vtkSmartPointer<vtkPolyDataMapper>::New();
  m->SetInputData(pd);
  m->SetLookupTable(lut_);
  m->UseLookupTableScalarRangeOn();
  surface_ = vtkSmartPointer<vtkActor>::New();
  surface_->SetMapper(m);
  surface_->GetProperty()->SetAmbient(0.35);
  surface_->GetProperty()->SetDiffuse(0.65);
  surface_->GetProperty()->BackfaceCullingOff();
  ren->AddActor(surface_);
  lightRay_ = lineActor(Eigen::Vector3d::Zero(), incident() * 1.3, 1.0, 0.85, 0.1);
  normalAxis_ = lineActor(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1.15), 0.7, 0.7, 0.75);
  ren->AddActor(lightRay_);
  ren->AddActor(normalAxis_);
  caption_->SetInput(tr("light %1° from the normal, azimuth %2°; peak %3 /sr")
                         .arg(thetaI_, 0, 'f', 0)
                         .arg(phiI_, 0, 'f', 0)
                         .arg(lobe_.maxValue, 0, 'g', 3)
                         .toUtf8()
                         .constData());
  ren->ResetCameraClippingRange();
  requestRender();
}

// ---- ThetaHThetaDImage ----

ThetaHThetaDImage::ThetaHThetaDImage(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("thetaHThetaDImage"));
  setMinimumSize(160, 160);
}

void ThetaHThetaDImage::setBasis(const svbrdf::Basis& b) {
  values_ = brdfplot::thetaHThetaD(b, 90);
  double mx = 0;
  cv::minMaxLoc(values_, nullptr, &mx);
  hi_ = std::log10(std::max(mx, 1e-12));
  lo_ = hi_ - kDecades;
  image_ = QImage(values_.cols, values_.rows, QImage::Format_RGB32);
  for (int r = 0; r < values_.rows; ++r)
    for (int c = 0; c < values_.cols; ++c) {
      const double v = values_.at<double>(r, c);
      image_.setPixelColor(c, r, v <= 0 ? QColor(20, 20, 24) : falseColour((std::log10(v) - lo_) / (hi_ - lo_)));
    }
  update();
}

void ThetaHThetaDImage::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), palette().window());
  const int m = 28;
  const int side = std::max(10, std::min(width() - 2 * m, height() - 2 * m));
  const QRect r(m, m / 2, side, side);
  if (!image_.isNull()) p.drawImage(r, image_);
  p.setPen(palette().windowText().color());
  p.drawRect(r.adjusted(0, 0, -1, -1));
  p.drawText(QRect(r.left(), r.bottom() + 2, r.width(), m), Qt::AlignHCenter | Qt::AlignTop,
             tr("θh 0–90° →"));
  p.save();
  p.translate(r.left() - 4, r.top() + r.height() / 2);
  p.rotate(-90);
  p.drawText(QRect(-r.height() / 2, -m + 4, r.height(), m - 4), Qt::AlignHCenter | Qt::AlignBottom,
             tr("← θd 0–90°"));
  p.restore();
}

// ---- BrdfColumn ----

BrdfColumn::BrdfColumn(QWidget* parent) : QWidget(parent) {
  choice_ = new QComboBox(this);
  lobe_ = new BasisLobeView(this);
  slice_ = new ChartView(this);
  slice_->setTitle(tr("135° slice (light at 45°, green)"));
  slice_->setAxisTitles(tr("view angle (°)"), tr("BRDF (1/sr)"));
  slice_->setLegendVisible(false);
  image_ = new ThetaHThetaDImage(this);
  summary_ = new QLabel(this);
  summary_->setWordWrap(true);
  auto* lay = new QVBoxLayout(this);
  lay->setContentsMargins(0, 0, 0, 0);
  lay->addWidget(choice_);
  lay->addWidget(lobe_, 3);
  lay->addWidget(slice_, 2);
  auto* row = new QHBoxLayout;
  row->addWidget(image_, 1);
  row->addWidget(summary_, 1);
  lay->addLayout(row, 2);
  connect(choice_, &QComboBox::currentIndexChanged, this, [this](int k) { show(k); });
}

void BrdfColumn::setBases(const std::vector<svbrdf::Basis>& bases, int shown) {
  bases_ = bases;
  const QSignalBlocker block(choice_);
  choice_->clear();
  for (size_t k = 0; k < bases_.size(); ++k) choice_->addItem(basisLabel(bases_[k], int(k)));
  if (bases_.empty()) return;
  shown = std::clamp(shown, 0, int(bases_.size()) - 1);
  choice_->setCurrentIndex(shown);
  show(shown);
}

int BrdfColumn::shownBasis() const { return choice_->currentIndex(); }

void BrdfColumn::setIncident(double theta_deg, double phi_deg) { lobe_->setIncident(theta_deg, phi_deg); }

void BrdfColumn::show(int k) {
  if (k < 0 || k >= int(bases_.size())) return;
  const svbrdf::Basis& b = bases_[size_t(k)];
  lobe_->setBasis(b);
  const brdfplot::Slice s = brdfplot::slice135(b);
  slice_->clearSeries();
  // A log axis where the slice spans more than a decade (a lobe), else linear (a diffuse basis).
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (double v : s.value)
    if (v > 0) lo = std::min(lo, v), hi = std::max(hi, v);
  slice_->setLogY(hi > 10 * lo);
  slice_->addSeries(s.angle_deg, s.value, QColor(30, 140, 60), basisLabel(b, k));
  slice_->requestRender();
  image_->setBasis(b);
  summary_->setText(tr("Diffuse albedo %1, %2, %3\nSpecular %4\nFresnel %5, %6, %7\nθh–θd image: φd = 90°, log colour over 3 decades")
                        .arg(b.diffuse_rgb[0], 0, 'f', 3).arg(b.diffuse_rgb[1], 0, 'f', 3).arg(b.diffuse_rgb[2], 0, 'f', 3)
                        .arg(b.specular, 0, 'g', 3)
                        .arg(b.fresnel_rgb[0], 0, 'f', 2).arg(b.fresnel_rgb[1], 0, 'f', 2).arg(b.fresnel_rgb[2], 0, 'f', 2));
}

// ---- BrdfPanel ----

BrdfPanel::BrdfPanel(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("brdfPanel"));
  left_ = new BrdfColumn(this);
  right_ = new BrdfColumn(this);
  theta_ = new QDoubleSpinBox(this);
  theta_->setRange(0, 89);
  theta_->setValue(45);
  theta_->setSuffix(QStringLiteral("\u00b0"));
  theta_->setToolTip(tr("The light's angle from the normal"));
  phi_ = new QDoubleSpinBox(this);
  phi_->setRange(0, 359);
  phi_->setValue(180);
  phi_->setSuffix(QStringLiteral("\u00b0"));
  phi_->setToolTip(tr("The light's azimuth from +x"));
  auto* top = new QHBoxLayout;
  top->addWidget(new QLabel(tr("Light θ"), this));
  top->addWidget(theta_);
  top->addWidget(new QLabel(tr("φ"), this));
  top->addWidget(phi_);
  top->addStretch(1);
  auto* cols = new QHBoxLayout;
  cols->addWidget(left_, 1);
  cols->addWidget(right_, 1);
  auto* lay = new QVBoxLayout(this);
  lay->addLayout(top);
  lay->addLayout(cols, 1);
  auto apply = [this] { setIncident(theta_->value(), phi_->value()); };
  connect(theta_, &QDoubleSpinBox::valueChanged, this, apply);
  connect(phi_, &QDoubleSpinBox::valueChanged, this, apply);
}

void BrdfPanel::setBases(const std::vector<svbrdf::Basis>& bases) {
  left_->setBases(bases, 0);
  right_->setBases(bases, bases.size() > 1 ? 1 : 0);
  setIncident(theta_->value(), phi_->value());
}

void BrdfPanel::setIncident(double theta_deg, double phi_deg) {
  left_->setIncident(theta_deg, phi_deg);
  right_->setIncident(theta_deg, phi_deg);
}

}  // namespace md::widgets
