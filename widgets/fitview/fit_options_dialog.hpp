#pragma once
// FitOptionsDialog: the options of a session's SVBRDF fit that a user chooses, built from the fit's
// option table (core/svbrdf/fit_options.hpp: every row with a dialog group): the number of bases,
// iterations, the model's extensions beyond the paper (stray light, cast shadows, the Fresnel slope,
// one NDF per colour), the normals and their prior, and the held-out lights. Everything else keeps
// the value given to setOptions. "Paper's model" applies svbrdf::applyPaperSettings; "Restore
// Defaults" the defaults. OK is refused, with the reason shown, while the options fail
// svbrdf::FitOptions::validate.
//
// readFitOptions / writeFitOptions keep the dialog's options (the same rows, as their CLI text) in a
// QSettings group, so the studio offers the last fit's choices again.
#include <QDialog>
#include <QSettings>
#include <map>
#include <string>

#include "core/svbrdf/fit.hpp"

class QCheckBox;
class QComboBox;
class QLabel;
class QSpinBox;
class QPushButton;

namespace md::widgets {

class FitOptionsDialog : public QDialog {
  Q_OBJECT
public:
  explicit FitOptionsDialog(QWidget* parent = nullptr);

  void setOptions(const svbrdf::FitOptions& o);
  // The options given to setOptions with the dialog's choices in place.
  svbrdf::FitOptions options() const;
  // The reason OK was last refused ("" when it was not).
  QString errorText() const;

  void accept() override;

  // The field of the option whose fit.json member is `json` (objectName "fit_<json>", '/' as '_');
  // nullptr when the dialog has none.
  QWidget* field(const std::string& json) const;
  // For tests and the studio's scripted use.
  QSpinBox* kSpin() const;
  QComboBox* strayCombo() const;
  QCheckBox* castShadowsCheck() const;
  QComboBox* fresnelCombo() const;
  QPushButton* paperButton() const { return paper_; }
  QPushButton* defaultsButton() const { return defaults_; }

private:
  void updateEnabled();

  svbrdf::FitOptions base_;
  std::map<std::string, QWidget*> fields_;  // by fit.json member
  QLabel* error_;
  QPushButton* paper_;
  QPushButton* defaults_;
};

// The dialog's options (those it shows) in `group` of `settings`, over `defaults` for the rest.
svbrdf::FitOptions readFitOptions(QSettings& settings, const QString& group, const svbrdf::FitOptions& defaults = {});
void writeFitOptions(QSettings& settings, const QString& group, const svbrdf::FitOptions& o);

}  // namespace md::widgets
