// The fit's options dialog: it shows the options it is given and hands them back with the user's
// choices (the rest untouched), applies the paper's model and the defaults, refuses options that
// cannot be fitted with the reason, and its options survive a round trip through the settings.
#include <QCheckBox>
#include <QComboBox>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTemporaryDir>

#include "core/svbrdf/fit.hpp"
#include "widgets/fitview/fit_options_dialog.hpp"
#include "widgets/gui_test_util.hpp"

using md::svbrdf::FitOptions;
using md::svbrdf::fitOptionsToJson;
using md::widgets::FitOptionsDialog;

namespace {

class FitOptionsDialogTest : public md::test::GuiTest {};

FitOptions nonDefault() {
  FitOptions o;
  o.K = 3;
  o.k_max = 5;
  o.max_iterations = 4;
  o.stray_light = true;
  o.stray_light_auto = false;
  o.cast_shadows = false;
  o.fresnel_theta_d = true;
  o.ndf_per_channel = true;
  o.refine_normals = false;
  o.normal_prior_deg = 2.5;
  o.heldout_fraction = 0.2;
  o.seed = 42;
  o.basis_sample_pixels = 999;  // not shown: kept as given
  o.tile_px = 64;
  return o;
}

TEST_F(FitOptionsDialogTest, ShowsAndReturnsTheOptions) {
  FitOptionsDialog d;
  // a new dialog shows the defaults
  EXPECT_EQ(fitOptionsToJson(d.options()).dump(), fitOptionsToJson(FitOptions{}).dump());
  EXPECT_EQ(d.kSpin()->text(), d.kSpin()->specialValueText()) << "K 0 reads as automatic";
  const FitOptions o = nonDefault();
  d.setOptions(o);
  EXPECT_EQ(fitOptionsToJson(d.options()).dump(), fitOptionsToJson(o).dump());
  EXPECT_EQ(d.options().basis_sample_pixels, 999);
  // a user's choices
  d.kSpin()->setValue(0);
  d.strayCombo()->setCurrentIndex(0);  // automatic
  d.castShadowsCheck()->setChecked(true);
  d.fresnelCombo()->setCurrentIndex(0);
  const FitOptions c = d.options();
  EXPECT_EQ(c.K, 0);
  EXPECT_TRUE(c.stray_light_auto);
  EXPECT_FALSE(c.stray_light);
  EXPECT_TRUE(c.cast_shadows);
  EXPECT_FALSE(c.fresnel_theta_d);
  EXPECT_TRUE(c.ndf_per_channel);
  EXPECT_EQ(c.tile_px, 64);
  // the paper's model, then the defaults
  d.paperButton()->click();
  FitOptions paper = c;
  md::svbrdf::applyPaperSettings(paper);
  EXPECT_EQ(fitOptionsToJson(d.options()).dump(), fitOptionsToJson(paper).dump());
  EXPECT_FALSE(d.castShadowsCheck()->isChecked());
  d.defaultsButton()->click();
  EXPECT_EQ(fitOptionsToJson(d.options()).dump(), fitOptionsToJson(FitOptions{}).dump());
}

TEST_F(FitOptionsDialogTest, RefusesOptionsThatCannotBeFitted) {
  FitOptionsDialog d;
  FitOptions bad;
  bad.tile_px = 4;  // not shown, and out of range
  d.setOptions(bad);
  d.accept();
  EXPECT_EQ(d.result(), QDialog::Rejected) << "the dialog closed with options that cannot be fitted";
  EXPECT_TRUE(d.errorText().contains(QStringLiteral("tile"))) << d.errorText().toStdString();
  d.setOptions(FitOptions{});
  EXPECT_TRUE(d.errorText().isEmpty());
  d.accept();
  EXPECT_EQ(d.result(), QDialog::Accepted);
}

TEST_F(FitOptionsDialogTest, OptionsSurviveTheSettings) {
  QTemporaryDir tmp;
  const QString file = tmp.filePath(QStringLiteral("s.ini"));
  const FitOptions o = nonDefault();
  {
    QSettings s(file, QSettings::IniFormat);
    // nothing stored yet: the defaults given
    FitOptions def;
    def.tile_px = 32;
    EXPECT_EQ(md::widgets::readFitOptions(s, QStringLiteral("fit"), def).tile_px, 32);
    md::widgets::writeFitOptions(s, QStringLiteral("fit"), o);
  }
  QSettings s(file, QSettings::IniFormat);
  const FitOptions back = md::widgets::readFitOptions(s, QStringLiteral("fit"));
  EXPECT_EQ(back.K, 3);
  EXPECT_EQ(back.max_iterations, 4);
  EXPECT_TRUE(back.stray_light);
  EXPECT_FALSE(back.cast_shadows);
  EXPECT_TRUE(back.fresnel_theta_d);
  EXPECT_TRUE(back.ndf_per_channel);
  EXPECT_FALSE(back.refine_normals);
  EXPECT_DOUBLE_EQ(back.normal_prior_deg, 2.5);
  EXPECT_DOUBLE_EQ(back.heldout_fraction, 0.2);
  EXPECT_EQ(back.seed, 42u);
  // a value edited by hand into something unusable: the defaults
  s.setValue(QStringLiteral("fit/heldout_fraction"), 0.9);
  EXPECT_EQ(fitOptionsToJson(md::widgets::readFitOptions(s, QStringLiteral("fit"))).dump(), fitOptionsToJson(FitOptions{}).dump());
}

}  // namespace
