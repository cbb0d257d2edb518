#include "widgets/heightview/height_panel.hpp"

#include <QButtonGroup>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSlider>
#include <QSplitter>
#include <QStandardItemModel>
#include <QToolButton>
#include <QVBoxLayout>

#include <opencv2/core.hpp>

#include "core/session/session.hpp"
#include "core/svbrdf/model.hpp"
#include "core/util/error.hpp"
#include "widgets/fitview/chart_view.hpp"

namespace md::widgets {

HeightData loadHeightData(const Session& s) {
  HeightData d;
  if (!s.hasResult("height_um.exr"))
    throw InputError(s.dir().string(), "results/height_um.exr",
                     "the session has no heights yet: run `microdome integrate S` (Process > Integrate)");
  d.height_um = s.readResultExr("height_um");
  if (d.height_um.channels() > 1) cv::extractChannel(d.height_um, d.height_um, 0);
  d.source = (s.resultsDir() / "height_um.exr").string();
  d.pitch_um = s.rig().camera.pixel_pitch_um;
  // Albedo: the fit's (sum over the bases of weight x diffuse albedo), else photometric stereo's.
  if (s.hasResult("svbrdf/bases.json")) {
    const svbrdf::Svbrdf f = svbrdf::loadSvbrdf(s);
    if (f.K() > 0 && f.weights.size() == d.height_um.size()) {
      d.albedo = cv::Mat::zeros(f.weights.size(), CV_32FC3);
      const int K = f.K();
      for (int r = 0; r < d.albedo.rows; ++r) {
        const float* w = f.weights.ptr<float>(r);
        auto* a = d.albedo.ptr<cv::Vec3f>(r);
        for (int c = 0; c < d.albedo.cols; ++c)
          for (int k = 0; k < K; ++k)
            for (int ch = 0; ch < 3; ++ch)
              a[c][ch] += w[c * K + k] * static_cast<float>(f.bases[size_t(k)].diffuse_rgb[ch]);
      }
    }
  }
  if (d.albedo.empty() && s.hasResult("albedo_ps.exr")) d.albedo = s.readResultExr("albedo_ps");
  if (s.hasResult("normals.exr")) d.normals = s.readResultExr("normals");
  if (!d.albedo.empty() && (d.albedo.size() != d.height_um.size() || d.albedo.type() != CV_32FC3)) d.albedo.release();
  if (!d.normals.empty() && (d.normals.size() != d.height_um.size() || d.normals.type() != CV_32FC3)) d.normals.release();
  return d;
}

HeightPanel::HeightPanel(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("heightPanel"));
  view_ = new HeightView(this);
  chart_ = new ChartView(this);
  chart_->setAxisTitles(tr("distance (µm)"), tr("height (µm)"));
  chart_->setLegendVisible(false);
  chart_->setTitle(tr("Profile"));

  colour_ = new QComboBox(this);
  colour_->addItem(tr("Height"), int(HeightView::Colouring::Height));
  colour_->addItem(tr("Albedo"), int(HeightView::Colouring::Albedo));
  colour_->addItem(tr("Relit image"), int(HeightView::Colouring::Relit));
  colour_->addItem(tr("Normal map"), int(HeightView::Colouring::Normals));
  exaggeration_ = new QDoubleSpinBox(this);
  exaggeration_->setRange(0.1, 1000.0);
  exaggeration_->setDecimals(1);
  exaggeration_->setValue(1.0);
  exaggeration_->setPrefix(QStringLiteral("\u00d7"));
  exaggeration_->setToolTip(tr("Vertical exaggeration (1 = true scale)"));
  azimuth_ = new QSlider(Qt::Horizontal, this);
  azimuth_->setRange(0, 359);
  azimuth_->setValue(int(view_->lightAzimuth()));
  azimuth_->setToolTip(tr("Light azimuth (degrees from +x)"));
  elevation_ = new QSlider(Qt::Horizontal, this);
  elevation_->setRange(0, 90);
  elevation_->setValue(int(view_->lightElevation()));
  elevation_->setToolTip(tr("Light elevation (degrees above the sample plane)"));

  auto tool = [this](const QString& text, const QString& tip) {
    auto* b = new QToolButton(this);
    b->setText(text);
    b->setToolTip(tip);
    b->setCheckable(true);
    return b;
  };
  rotate_ = tool(tr("Rotate"), tr("Drag to turn the surface, right-drag or wheel to zoom"));
  pick_ = tool(tr("Pick"), tr("Click a point: x, y and its height in µm"));
  profile_ = tool(tr("Profile"), tr("Drag a line on the surface: its heights against distance"));
  rotate_->setChecked(true);
  auto* tools = new QButtonGroup(this);
  tools->addButton(rotate_);
  tools->addButton(pick_);
  tools->addButton(profile_);
  top_ = new QPushButton(tr("Top view"), this);
  top_->setCheckable(true);
  tilt_ = new QPushButton(tr("Remove tilt"), this);
  tilt_->setToolTip(tr("Fit a plane to the whole map and subtract it"));
  tilt3_ = new QPushButton(tr("Tilt through 3 picks"), this);
  tilt3_->setToolTip(tr("Subtract the plane through the last three picked points"));
  restore_ = new QPushButton(tr("Restore"), this);
  restore_->setToolTip(tr("Show the heights as loaded"));
  readout_ = new QLabel(this);
  readout_->setObjectName(QStringLiteral("heightReadout"));
  readout_->setTextInteractionFlags(Qt::TextSelectableByMouse);

  auto* row1 = new QHBoxLayout;
  row1->addWidget(new QLabel(tr("Colour"), this));
  row1->addWidget(colour_);
  row1->addWidget(new QLabel(tr("Vertical"), this));
  row1->addWidget(exaggeration_);
  row1->addWidget(new QLabel(tr("Light azimuth"), this));
  row1->addWidget(azimuth_, 1);
  row1->addWidget(new QLabel(tr("elevation"), this));
  row1->addWidget(elevation_, 1);
  auto* row2 = new QHBoxLayout;
  row2->addWidget(rotate_);
  row2->addWidget(pick_);
  row2->addWidget(profile_);
  row2->addWidget(top_);
  row2->addStretch(1);
  row2->addWidget(tilt_);
  row2->addWidget(tilt3_);
  row2->addWidget(restore_);
  auto* split = new QSplitter(Qt::Vertical, this);
  split->addWidget(view_);
  split->addWidget(chart_);
  split->setStretchFactor(0, 3);
  split->setStretchFactor(1, 1);
  auto* lay = new QVBoxLayout(this);
  lay->addLayout(row1);
  lay->addLayout(row2);
  lay->addWidget(split, 1);
  lay->addWidget(readout_);

  connect(colour_, &QComboBox::currentIndexChanged, this, [this] {
    view_->setColouring(static_cast<HeightView::Colouring>(colour_->currentData().toInt()));
  });
  connect(exaggeration_, &QDoubleSpinBox::valueChanged, this, [this](double v) { view_->setExaggeration(v); });
  auto light = [this] { view_->setLight(azimuth_->value(), elevation_->value()); };
  connect(azimuth_, &QSlider::valueChanged, this, light);
  connect(elevation_, &QSlider::valueChanged, this, light);
  connect(rotate_, &QToolButton::toggled, this, [this](bool on) { if (on) view_->setTool(HeightView::Tool::Rotate); });
  connect(pick_, &QToolButton::toggled, this, [this](bool on) { if (on) view_->setTool(HeightView::Tool::Pick); });
  connect(profile_, &QToolButton::toggled, this, [this](bool on) { if (on) view_->setTool(HeightView::Tool::Profile); });
  connect(top_, &QPushButton::toggled, this, [this](bool on) {
    if (on) view_->viewFromTop();
    else view_->resetCamera();
    top_->setText(on ? tr("3D view") : tr("Top view"));
  });
  connect(tilt_, &QPushButton::clicked, this, [this] { runTilt(false); });
  connect(tilt3_, &QPushButton::clicked, this, [this] { runTilt(true); });
  connect(restore_, &QPushButton::clicked, this, [this] {
    view_->restoreHeights();
    readout_->setText(tr("Heights as loaded"));
  });
  connect(view_, &HeightView::picked, this, [this](double x, double y, double h) {
    readout_->setText(tr("x %1 µm, y %2 µm, height %3 µm (%4 of 3 points for a tilt)")
                          .arg(x, 0, 'f', 2).arg(y, 0, 'f', 2).arg(h, 0, 'f', 3).arg(view_->picks().size()));
    tilt3_->setEnabled(view_->picks().size() >= 3);
  });
  connect(view_, &HeightView::profileChanged, this, &HeightPanel::updateProfileChart);
  tilt3_->setEnabled(false);
  updateColourChoices();
}

void HeightPanel::runTilt(bool throughPicks) {
  try {
    const heightfield::Plane p = throughPicks ? view_->removeTiltThroughPicks() : view_->removeTilt();
    readout_->setText(tr("Removed a plane tilted %1° (rms now %2 µm)")
                          .arg(p.tiltDeg(), 0, 'f', 3)
                          .arg(heightfield::rmsAboutMean(view_->heights()), 0, 'g', 4));
  } catch (const Error& e) {
    readout_->setText(QString::fromStdString(e.what()));
  }
  tilt3_->setEnabled(view_->picks().size() >= 3);
}

void HeightPanel::setData(const HeightData& data) {
  view_->setHeights(data.height_um, data.pitch_um);
  view_->setTexture(HeightView::Colouring::Albedo, data.albedo);
  view_->setTexture(HeightView::Colouring::Normals, data.normals);
  updateColourChoices();
  chart_->clearSeries();
  readout_->setText(QString::fromStdString(data.source));
}

void HeightPanel::setRelitImage(const cv::Mat& rgb) {
  view_->setTexture(HeightView::Colouring::Relit, rgb);
  updateColourChoices();
}

void HeightPanel::updateColourChoices() {
  for (int i = 0; i < colour_->count(); ++i) {
    const auto c = static_cast<HeightView::Colouring>(colour_->itemData(i).toInt());
    if (auto* m = qobject_cast<QStandardItemModel*>(colour_->model()))
      if (QStandardItem* item = m->item(i)) item->setEnabled(view_->hasTexture(c));
  }
}

void HeightPanel::updateProfileChart() {
  chart_->clearSeries();
  const auto& p = view_->profile();
  if (p.distance_um.empty()) return;
  chart_->addSeries(p.distance_um, p.height_um, QColor(200, 40, 160), tr("height"));
  chart_->requestRender();
}

void HeightPanel::setExaggeration(double factor) { exaggeration_->setValue(factor); }

bool HeightPanel::setColouring(HeightView::Colouring c) {
  const bool ok = view_->hasTexture(c);
  colour_->setCurrentIndex(colour_->findData(int(ok ? c : HeightView::Colouring::Height)));
  return ok;
}

QString HeightPanel::readout() const { return readout_->text(); }

}  // namespace md::widgets
