#include "widgets/fitview/fit_options_dialog.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>
#include <limits>

#include "core/util/error.hpp"

namespace md::widgets {

namespace {
enum StrayIndex { StrayAuto = 0, StrayOn = 1, StrayOff = 2 };
}

FitOptionsDialog::FitOptionsDialog(QWidget* parent) : QDialog(parent) {
  setObjectName(QStringLiteral("fitOptionsDialog"));
  setWindowTitle(tr("Fit SVBRDF"));

  k_ = new QSpinBox(this);
  k_->setObjectName(QStringLiteral("fitK"));
  k_->setRange(0, 16);
  k_->setSpecialValueText(tr("automatic (cross-validation)"));
  k_->setToolTip(tr("The number of basis BRDFs. Automatic: the smallest K whose 10-fold cross-validation error is within 3 % of the best, "
                    "plus a basis for a small material the overall error does not show."));
  kMax_ = new QSpinBox(this);
  kMax_->setObjectName(QStringLiteral("fitKMax"));
  kMax_->setRange(1, 16);
  iterations_ = new QSpinBox(this);
  iterations_->setObjectName(QStringLiteral("fitIterations"));
  iterations_->setRange(1, 100);
  iterations_->setToolTip(tr("At most this many alternating iterations; the fit stops earlier when the cross-validation error rises."));

  stray_ = new QComboBox(this);
  stray_->setObjectName(QStringLiteral("fitStray"));
  stray_->addItems({tr("automatic (where it lowers the error)"), tr("on"), tr("off")});
  castShadows_ = new QCheckBox(tr("Leave out the LEDs the fitted relief hides from each pixel"), this);
  castShadows_->setObjectName(QStringLiteral("fitCastShadows"));
  fresnel_ = new QComboBox(this);
  fresnel_->setObjectName(QStringLiteral("fitFresnel"));
  fresnel_->addItems({tr("one colour per basis (the paper)"), tr("rising with the angle between light and half vector")});
  ndf_ = new QComboBox(this);
  ndf_->setObjectName(QStringLiteral("fitNdf"));
  ndf_->addItems({tr("one per basis (the paper)"), tr("one per colour channel")});

  refineNormals_ = new QCheckBox(tr("Refine the normals per pixel"), this);
  refineNormals_->setObjectName(QStringLiteral("fitRefineNormals"));
  prior_ = new QDoubleSpinBox(this);
  prior_->setObjectName(QStringLiteral("fitPrior"));
  prior_->setRange(0, 90);
  prior_->setDecimals(2);
  prior_->setSingleStep(0.25);
  prior_->setSuffix(QStringLiteral("°"));
  prior_->setSpecialValueText(tr("none"));
  prior_->setToolTip(tr("Moving a normal this far from its measured start costs as much as the pixel's whole starting misfit."));

  heldout_ = new QDoubleSpinBox(this);
  heldout_->setObjectName(QStringLiteral("fitHeldout"));
  heldout_->setRange(0, 49);
  heldout_->setDecimals(1);
  heldout_->setSuffix(QStringLiteral(" %"));
  heldout_->setToolTip(tr("Lights left out of the whole fit, for the held-out error figures."));
  seed_ = new QSpinBox(this);
  seed_->setObjectName(QStringLiteral("fitSeed"));
  seed_->setRange(0, std::numeric_limits<int>::max());

  auto* bases = new QGroupBox(tr("Bases"), this);
  auto* fb = new QFormLayout(bases);
  fb->addRow(tr("Number of bases:"), k_);
  fb->addRow(tr("Largest K tried:"), kMax_);
  fb->addRow(tr("Iterations at most:"), iterations_);
  auto* model = new QGroupBox(tr("Model"), this);
  auto* fm = new QFormLayout(model);
  fm->addRow(tr("Stray light:"), stray_);
  fm->addRow(tr("Cast shadows:"), castShadows_);
  fm->addRow(tr("Fresnel:"), fresnel_);
  fm->addRow(tr("NDF:"), ndf_);
  auto* normals = new QGroupBox(tr("Normals"), this);
  auto* fn = new QFormLayout(normals);
  fn->addRow(refineNormals_);
  fn->addRow(tr("Prior width:"), prior_);
  auto* evaluation = new QGroupBox(tr("Evaluation"), this);
  auto* fe = new QFormLayout(evaluation);
  fe->addRow(tr("Held-out lights:"), heldout_);
  fe->addRow(tr("Random seed:"), seed_);

  error_ = new QLabel(this);
  error_->setObjectName(QStringLiteral("fitOptionsError"));
  error_->setWordWrap(true);
  error_->setStyleSheet(QStringLiteral("color: #b00020"));
  error_->hide();

  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel | QDialogButtonBox::RestoreDefaults, this);
  buttons->button(QDialogButtonBox::Ok)->setText(tr("Fit"));
  defaults_ = buttons->button(QDialogButtonBox::RestoreDefaults);
  paper_ = buttons->addButton(tr("Paper's Model"), QDialogButtonBox::ResetRole);
  paper_->setObjectName(QStringLiteral("fitPaperButton"));
  paper_->setToolTip(tr("The model and protocol of Nam et al. 2016 alone: no stray-light model, no cast shadows, one prior width, "
                        "one NDF and a constant Fresnel colour per basis."));
  connect(buttons, &QDialogButtonBox::accepted, this, &FitOptionsDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &FitOptionsDialog::reject);
  connect(defaults_, &QPushButton::clicked, this, [this] { setOptions(svbrdf::FitOptions{}); });
  connect(paper_, &QPushButton::clicked, this, [this] {
    svbrdf::FitOptions o = options();
    svbrdf::applyPaperSettings(o);
    setOptions(o);
  });
  connect(k_, qOverload<int>(&QSpinBox::valueChanged), this, [this] { updateEnabled(); });
  connect(refineNormals_, &QCheckBox::toggled, this, [this] { updateEnabled(); });

  auto* layout = new QVBoxLayout(this);
  layout->addWidget(bases);
  layout->addWidget(model);
  layout->addWidget(normals);
  layout->addWidget(evaluation);
  layout->addWidget(error_);
  layout->addWidget(buttons);
  setOptions(svbrdf::FitOptions{});
}

void FitOptionsDialog::setOptions(const svbrdf::FitOptions& o) {
  base_ = o;
  k_->setValue(o.K);
  kMax_->setValue(o.k_max);
  iterations_->setValue(o.max_iterations);
  stray_->setCurrentIndex(o.stray_light ? StrayOn : o.stray_light_auto ? StrayAuto : StrayOff);
  castShadows_->setChecked(o.cast_shadows);
  fresnel_->setCurrentIndex(o.fresnel_theta_d ? 1 : 0);
  ndf_->setCurrentIndex(o.ndf_per_channel ? 1 : 0);
  refineNormals_->setChecked(o.refine_normals);
  prior_->setValue(o.normal_prior_deg);
  heldout_->setValue(100.0 * o.heldout_fraction);
  seed_->setValue(static_cast<int>(std::min<std::uint64_t>(o.seed, std::numeric_limits<int>::max())));
  error_->clear();
  error_->hide();
  updateEnabled();
}

svbrdf::FitOptions FitOptionsDialog::options() const {
  svbrdf::FitOptions o = base_;
  o.K = k_->value();
  o.k_max = kMax_->value();
  o.max_iterations = iterations_->value();
  o.stray_light = stray_->currentIndex() == StrayOn;
  o.stray_light_auto = stray_->currentIndex() == StrayAuto;
  o.cast_shadows = castShadows_->isChecked();
  o.fresnel_theta_d = fresnel_->currentIndex() == 1;
  o.ndf_per_channel = ndf_->currentIndex() == 1;
  o.refine_normals = refineNormals_->isChecked();
  o.normal_prior_deg = prior_->value();
  o.heldout_fraction = heldout_->value() / 100.0;
  o.seed = static_cast<std::uint64_t>(seed_->value());
  return o;
}

QString FitOptionsDialog::errorText() const { return error_->text(); }

void FitOptionsDialog::accept() {
  try {
    options().validate();
  } catch (const md::InputError& e) {
    error_->setText(tr("These options cannot be fitted: %1").arg(QString::fromStdString(e.what())));
    error_->show();
    return;
  }
  error_->clear();
  error_->hide();
  QDialog::accept();
}

void FitOptionsDialog::updateEnabled() {
  kMax_->setEnabled(k_->value() == 0);
  prior_->setEnabled(refineNormals_->isChecked());
}

svbrdf::FitOptions readFitOptions(QSettings& settings, const QString& group, const svbrdf::FitOptions& defaults) {
  svbrdf::FitOptions o = defaults;
  settings.beginGroup(group);
  o.K = settings.value(QStringLiteral("K"), o.K).toInt();
  o.k_max = settings.value(QStringLiteral("k_max"), o.k_max).toInt();
  o.max_iterations = settings.value(QStringLiteral("max_iterations"), o.max_iterations).toInt();
  const QString stray = settings.value(QStringLiteral("stray_light"), o.stray_light ? "on" : o.stray_light_auto ? "auto" : "off").toString();
  o.stray_light = stray == QLatin1String("on");
  o.stray_light_auto = stray == QLatin1String("auto");
  o.cast_shadows = settings.value(QStringLiteral("cast_shadows"), o.cast_shadows).toBool();
  o.shadow_ratio_horizon_deg = settings.value(QStringLiteral("shadow_ratio_horizon_deg"), o.shadow_ratio_horizon_deg).toDouble();
  o.normal_prior_spread = settings.value(QStringLiteral("normal_prior_spread"), o.normal_prior_spread).toDouble();
  o.fresnel_theta_d = settings.value(QStringLiteral("fresnel_theta_d"), o.fresnel_theta_d).toBool();
  o.ndf_per_channel = settings.value(QStringLiteral("ndf_per_channel"), o.ndf_per_channel).toBool();
  o.refine_normals = settings.value(QStringLiteral("refine_normals"), o.refine_normals).toBool();
  o.normal_prior_deg = settings.value(QStringLiteral("normal_prior_deg"), o.normal_prior_deg).toDouble();
  o.heldout_fraction = settings.value(QStringLiteral("heldout_fraction"), o.heldout_fraction).toDouble();
  o.seed = settings.value(QStringLiteral("seed"), static_cast<qulonglong>(o.seed)).toULongLong();
  settings.endGroup();
  try {
    o.validate();
  } catch (const md::InputError&) {
    return defaults;  // settings edited by hand into something unusable: start again from the defaults
  }
  return o;
}

void writeFitOptions(QSettings& settings, const QString& group, const svbrdf::FitOptions& o) {
  settings.beginGroup(group);
  settings.setValue(QStringLiteral("K"), o.K);
  settings.setValue(QStringLiteral("k_max"), o.k_max);
  settings.setValue(QStringLiteral("max_iterations"), o.max_iterations);
  settings.setValue(QStringLiteral("stray_light"), o.stray_light ? "on" : o.stray_light_auto ? "auto" : "off");
  settings.setValue(QStringLiteral("cast_shadows"), o.cast_shadows);
  settings.setValue(QStringLiteral("shadow_ratio_horizon_deg"), o.shadow_ratio_horizon_deg);
  settings.setValue(QStringLiteral("normal_prior_spread"), o.normal_prior_spread);
  settings.setValue(QStringLiteral("fresnel_theta_d"), o.fresnel_theta_d);
  settings.setValue(QStringLiteral("ndf_per_channel"), o.ndf_per_channel);
  settings.setValue(QStringLiteral("refine_normals"), o.refine_normals);
  settings.setValue(QStringLiteral("normal_prior_deg"), o.normal_prior_deg);
  settings.setValue(QStringLiteral("heldout_fraction"), o.heldout_fraction);
  settings.setValue(QStringLiteral("seed"), static_cast<qulonglong>(o.seed));
  settings.endGroup();
}

}  // namespace md::widgets
