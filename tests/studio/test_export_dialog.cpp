// The studio's Export dialog (File ▸ Export…) on the export tests' small session with a fit: its
// fields come from the export option table and follow the format, an export runs on a worker while
// the dialog answers, its progress bar reaches the end and the file it names is the glTF or PTM
// asked for, and a missing step is reported in the dialog with the command to run.
// `MICRODOME_EXPORT_DIALOG_SHOT=FILE` writes a picture of the dialog after the glTF export
// (docs/images/export-dialog.png).
#include <QComboBox>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalSpy>
#include <QPixmap>
#include <QSpinBox>
#include <cstdlib>
#include <gtest/gtest.h>

#include "app/studio/export_dialog.hpp"
#include "core/export/options.hpp"
#include "core/export/ptm.hpp"
#include "export/export_fixture.hpp"
#include "widgets/gui_test_util.hpp"

using md::studio::ExportDialog;
using md::test::waitUntil;
using namespace md::test_export;
namespace fs = std::filesystem;

TEST(ExportDialog, FieldsFollowTheOptionTableAndTheFormat) {
  TempDir t;
  const md::Session s = makeFitSession(t.path / "S");
  ExportDialog d(QString::fromStdString(s.dir().string()));
  for (const auto& decl : md::exporting::optionDecls())
    ASSERT_NE(d.field(QString::fromStdString(decl.name)), nullptr) << decl.name;
  auto* dec = qobject_cast<QSpinBox*>(d.field("decimate"));
  ASSERT_NE(dec, nullptr);
  EXPECT_EQ(dec->minimum(), 1);
  EXPECT_EQ(dec->maximum(), 4096);
  d.setFormat("glb");
  EXPECT_TRUE(d.field("decimate")->isEnabled());
  EXPECT_FALSE(d.field("tile-size")->isEnabled());
  EXPECT_TRUE(d.path().endsWith("export/surface.glb")) << d.path().toStdString();
  d.setFormat("dzi");
  EXPECT_FALSE(d.field("decimate")->isEnabled());
  EXPECT_TRUE(d.field("tile-size")->isEnabled());
  d.setOptionText("overlap", "3");
  EXPECT_EQ(d.options().overlap, 3);
  EXPECT_EQ(d.options().format, md::exporting::Format::Dzi);
}

TEST(ExportDialog, ExportsOnAWorkerWithProgressAndReportsMissingSteps) {
  TempDir t;
  const md::Session s = makeFitSession(t.path / "S");
  ExportDialog d(QString::fromStdString(s.dir().string()));
  d.show();
  QSignalSpy done(&d, &ExportDialog::exported), failed(&d, &ExportDialog::failed);
  // a PTM: progress light by light, then the file reads back at the session's size
  d.setFormat("ptm");
  d.setOptionText("ptm-lights", "24");
  const QString ptm = QString::fromStdString((t.path / "s.ptm").string());
  d.setPath(ptm);
  d.exportButton()->click();
  EXPECT_TRUE(d.isRunning() || done.count() == 1);
  ASSERT_TRUE(waitUntil([&] { return done.count() + failed.count() > 0; }, 60000));
  ASSERT_EQ(done.count(), 1) << d.statusText().toStdString();
  EXPECT_EQ(d.progressBar()->value(), d.progressBar()->maximum());
  EXPECT_TRUE(done.at(0).at(0).toStringList().contains(ptm));
  const auto p = md::rti::readPtm(ptm.toStdString());
  EXPECT_EQ(p.width, W);
  EXPECT_EQ(p.height, H);
  // a glTF with decimation: the path keeps its name with the new suffix
  d.setFormat("glb");
  d.setOptionText("decimate", "2");
  const QString glb = d.path();
  EXPECT_EQ(glb, QString::fromStdString((t.path / "s.glb").string()));
  d.exportButton()->click();
  ASSERT_TRUE(waitUntil([&] { return done.count() + failed.count() > 1; }, 60000));
  ASSERT_EQ(done.count(), 2) << d.statusText().toStdString();
  const std::string b = slurp(glb.toStdString());
  ASSERT_GE(b.size(), 12u);
  EXPECT_EQ(b.substr(0, 4), "glTF");
  EXPECT_TRUE(d.statusText().contains("s.glb")) << d.statusText().toStdString();
  if (const char* shot = std::getenv("MICRODOME_EXPORT_DIALOG_SHOT")) {
    EXPECT_TRUE(d.grab().save(QString::fromLocal8Bit(shot)));
  }
  // a session without heights: the dialog says which step to run; the default path is in the
  // session's export/ folder
  const md::Session bare = makeSession(t.path / "B", false, false);
  ExportDialog d2(QString::fromStdString(bare.dir().string()));
  d2.setFormat("stl");
  EXPECT_EQ(d2.path(), QString::fromStdString((bare.dir() / "export" / "surface.stl").string()));
  QSignalSpy failed2(&d2, &ExportDialog::failed);
  d2.exportButton()->click();
  ASSERT_TRUE(waitUntil([&] { return failed2.count() > 0; }, 30000));
  EXPECT_TRUE(d2.statusText().contains("microdome integrate")) << d2.statusText().toStdString();
  EXPECT_TRUE(d2.exportButton()->isEnabled());
}
