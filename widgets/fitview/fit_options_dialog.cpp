#include "widgets/fitview/fit_options_dialog.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QCoreApplication>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/svbrdf/fit_options.hpp"
#include "core/util/error.hpp"

namespace md::widgets {

namespace {
using Decl = svbrdf::FitOptionDecl;
using T = Decl::Type;

QString coreTr(const std::string& s) { return QCoreApplication::translate("md::svbrdf::FitOptionDecl", s.c_str()); }
QString fieldName(const std::string& json) { return QStringLiteral("fit_") + QString::fromStdString(json).replace('/', '_'); }
double shown(const Decl& d, double v) { return d.unit == "%" ? 100.0 * v : v; }
double stored(const Decl& d, double v) { return d.unit == "%" ? v / 100.0 : v; }

// The row's value in its field, as the table's text.
std::string fieldText(const Decl& d, QWidget* w) {
  switch (d.type) {
    case T::Integer: {
      auto* s = static_cast<QSpinBox*>(w);
      if (!d.special.empty() && s->value() == s->minimum() && !s->specialValueText().isEmpty()) return d.special;
      return std::to_string(s->value());
    }
    case T::Number: {
      std::ostringstream o;
      o.precision(17);
      o << stored(d, static_cast<QDoubleSpinBox*>(w)->value());
      return o.str();
    }
    case T::Flag: return static_cast<QCheckBox*>(w)->isChecked() ? "on" : "off";
    case T::Choice: return d.choices.at(static_cast<size_t>(std::max(0, static_cast<QComboBox*>(w)->currentIndex())));
  }
  return {};
}

void setFieldText(const Decl& d, QWidget* w, const std::string& t) {
  switch (d.type) {
    case T::Integer: {
      auto* s = static_cast<QSpinBox*>(w);
      if (!d.special.empty() && t == d.special) s->setValue(s->minimum());
      else s->setValue(static_cast<int>(std::min<double>(std::stod(t), std::numeric_limits<int>::max())));
      break;
    }
    case T::Number: static_cast<QDoubleSpinBox*>(w)->setValue(shown(d, std::stod(t))); break;
    case T::Flag: static_cast<QCheckBox*>(w)->setChecked(t == "on"); break;
    case T::Choice:
      for (size_t i = 0; i < d.choices.size(); ++i)
        if (d.choices[i] == t) static_cast<QComboBox*>(w)->setCurrentIndex(static_cast<int>(i));
      break;
  }
}

QWidget* makeField(const Decl& d, QWidget* parent) {
  QWidget* w = nullptr;
  switch (d.type) {
    case T::Integer: {
      auto* s = new QSpinBox(parent);
      const double hi = std::min<double>(d.max, std::numeric_limits<int>::max());
      if (!d.special.empty()) {
        s->setRange(static_cast<int>(d.min) - 1, static_cast<int>(hi));
        s->setSpecialValueText(d.special == "auto" ? FitOptionsDialog::tr("automatic (cross-validation)") : QString::fromStdString(d.special));
      } else {
        s->setRange(static_cast<int>(d.min), static_cast<int>(hi));
      }
      w = s;
      break;
    }
    case T::Number: {
      auto* s = new QDoubleSpinBox(parent);
      const double hi = d.max >= 1e300 ? 1e6 : d.max;
      s->setDecimals(d.unit == "%" ? 1 : 3);
      // an open upper limit is shown as the largest value below it
      const double step = std::pow(10.0, -s->decimals());
      s->setRange(shown(d, d.min), shown(d, hi) - (d.open_max ? step : 0.0));
      s->setSingleStep(d.unit == "°" ? 0.25 : d.unit == "%" ? 1.0 : 0.01);
      if (d.unit == "%") s->setSuffix(QStringLiteral(" %"));
      else if (!d.unit.empty()) s->setSuffix(QString::fromStdString(d.unit));
      w = s;
      break;
    }
    case T::Flag: w = new QCheckBox(parent); break;
    case T::Choice: {
      auto* c = new QComboBox(parent);
      for (size_t i = 0; i < d.choices.size(); ++i)
        c->addItem(i < d.choice_labels.size() ? coreTr(d.choice_labels[i]) : QString::fromStdString(d.choices[i]));
      w = c;
      break;
    }
  }
  w->setObjectName(fieldName(d.json));
  w->setToolTip(coreTr(d.help));
  return w;
}
}  // namespace

FitOptionsDialog::FitOptionsDialog(QWidget* parent) : QDialog(parent) {
  setObjectName(QStringLiteral("fitOptionsDialog"));
  setWindowTitle(tr("Fit SVBRDF"));

  auto* layout = new QVBoxLayout(this);
  // the groups in this order; the rows of each in the table's order
  for (const char* group : {"Bases", "Model", "Normals", "Evaluation"}) {
    auto* box = new QGroupBox(coreTr(group), this);
    auto* form = new QFormLayout(box);
    for (const auto& d : svbrdf::fitOptionDecls()) {
      if (d.group != group) continue;
      QWidget* w = makeField(d, box);
      fields_[d.json] = w;
      form->addRow(coreTr(d.label) + QStringLiteral(":"), w);
    }
    layout->addWidget(box);
  }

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
  connect(kSpin(), qOverload<int>(&QSpinBox::valueChanged), this, [this] { updateEnabled(); });
  connect(static_cast<QCheckBox*>(field("refine_normals")), &QCheckBox::toggled, this, [this] { updateEnabled(); });

  layout->addWidget(error_);
  layout->addWidget(buttons);
  setOptions(svbrdf::FitOptions{});
}

QWidget* FitOptionsDialog::field(const std::string& json) const {
  const auto it = fields_.find(json);
  return it == fields_.end() ? nullptr : it->second;
}
QSpinBox* FitOptionsDialog::kSpin() const { return qobject_cast<QSpinBox*>(field("K")); }
QComboBox* FitOptionsDialog::strayCombo() const { return qobject_cast<QComboBox*>(field("stray_light_mode")); }
QCheckBox* FitOptionsDialog::castShadowsCheck() const { return qobject_cast<QCheckBox*>(field("cast_shadows")); }
QComboBox* FitOptionsDialog::fresnelCombo() const { return qobject_cast<QComboBox*>(field("fresnel")); }

void FitOptionsDialog::setOptions(const svbrdf::FitOptions& o) {
  base_ = o;
  for (const auto& d : svbrdf::fitOptionDecls())
    if (QWidget* w = field(d.json); w && !d.group.empty()) setFieldText(d, w, d.get(o));
  error_->clear();
  error_->hide();
  updateEnabled();
}

svbrdf::FitOptions FitOptionsDialog::options() const {
  svbrdf::FitOptions o = base_;
  for (const auto& d : svbrdf::fitOptionDecls()) {
    QWidget* w = field(d.json);
    if (!w || d.group.empty()) continue;
    const std::string t = fieldText(d, w);
    // a spin box rounds to its decimals: keep the given value where the field still shows it
    if (d.type == T::Number) {
      const double given = std::stod(d.get(o)), now = std::stod(t);
      if (std::abs(shown(d, given) - shown(d, now)) < 0.5 * std::pow(10.0, -static_cast<QDoubleSpinBox*>(w)->decimals())) continue;
    }
    d.set(o, t);
  }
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
  const bool autoK = kSpin()->value() == kSpin()->minimum();
  if (QWidget* w = field("k_max")) w->setEnabled(autoK);
  if (QWidget* w = field("k_small/share")) w->setEnabled(autoK);
  const bool refine = static_cast<QCheckBox*>(field("refine_normals"))->isChecked();
  for (const char* n : {"normal_prior_deg", "normal_prior_spread", "normal_prior_residual_deg", "sh_choice_margin"})
    if (QWidget* w = field(n)) w->setEnabled(refine);
}

svbrdf::FitOptions readFitOptions(QSettings& settings, const QString& group, const svbrdf::FitOptions& defaults) {
  svbrdf::FitOptions o = defaults;
  settings.beginGroup(group);
  try {
    for (const auto& d : svbrdf::fitOptionDecls()) {
      if (d.group.empty()) continue;
      const QString key = QString::fromStdString(d.json);
      if (!settings.contains(key)) continue;
      // the stored text goes through the same checks as the command line's
      svbrdf::setFitOptionText(o, d, settings.value(key).toString().toStdString(), "settings");
    }
  } catch (const md::InputError&) {
    settings.endGroup();
    return defaults;  // settings edited by hand into something unusable: start again from the defaults
  }
  settings.endGroup();
  try {
    o.validate();
  } catch (const md::InputError&) {
    return defaults;
  }
  return o;
}

void writeFitOptions(QSettings& settings, const QString& group, const svbrdf::FitOptions& o) {
  settings.beginGroup(group);
  for (const auto& d : svbrdf::fitOptionDecls())
    if (!d.group.empty()) settings.setValue(QString::fromStdString(d.json), QString::fromStdString(d.get(o)));
  settings.endGroup();
}

}  // namespace md::widgets
