#pragma once
// CalibrationWizard (Tools ▸ Calibrate Rig…): the rig's calibration one part at a time, as
// docs/calibration.md describes it and `microdome calibrate <part>` computes it. Pages, in
// md::calibration::calibrationParts()'s order: Lights (chrome ball), Stage normal, Intensity and flat
// field (white target), Colour (ColorChecker), Resolution (slanted edge), Stray light (chrome
// ball), then Summary.
//
// Each part's page shows what goes on the stage (instructions and a diagram), the live view of the
// Devices panel's camera, and a Capture button. Capture runs the part's plan
// (md::calibration::calibrationPlan) through the capture engine on a CaptureRunner thread into
// <captures>/<part>-<n> (the Devices panel's devices are released meanwhile and reopened after),
// then md::calibration::calibratePart on a worker thread into an attempt folder that starts as a copy of
// the calibration so far. The page then shows the detection over the capture's all-on image (the
// ball and the highlights, the chart's patches, the edge's region), the result's plot (VTK charts:
// the LED map measured against nominal, each LED's intensity, ΔE00 per patch, the MTF curves, the
// stray-light ratio) and its key figures. Accept copies the attempt's section (and its maps) into
// the calibration folder; Redo captures again. Intensity reuses the Stage page's white-target
// capture and Stray light the Lights page's chrome-ball capture unless told not to. A part can be
// skipped (the calibration keeps no such section from this run).
//
// On a simulated rig the wizard puts each page's target on the stage itself
// (md::dev::SimWorld::placeSample, the rig's perturbation kept), since nobody can place one there;
// the sample that was there goes back when the wizard closes.
//
// Summary: each section's key figures against the previous calibration (the rig file's
// "calibration", or one given), and Apply to the open session (md::calibration::applyCalibrationToSession)
// and Reference from the rig file (the rig file's top-level "calibration" names the folder).
//
// The GUI thread never waits: placing a target, the capture and the calibration run on other
// threads and report back with queued calls; closing the wizard cancels what runs.
#include <QFutureWatcher>
#include <QPointer>
#include <QString>
#include <QStringList>
#include <QWizard>
#include <QWizardPage>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>

#include "core/calibration/calibrate.hpp"
#include "core/rig/rig.hpp"
#include "core/util/json_util.hpp"
#include "core/util/progress.hpp"
#include "devices/capture/capture_engine.hpp"

class QCheckBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QTableWidget;
class QTabWidget;

namespace md::dev {
class Camera;
class SimWorld;
}  // namespace md::dev
namespace md::widgets {
class ChartView;
class LiveView;
}  // namespace md::widgets

namespace md::studio {

class CalibrationOverlay;
class CalibrationWizard;
class CaptureRunner;
class DevicePanel;
class StudioDocument;

struct CalibrationWizardOptions {
  QString rig_file;              // empty: the default rig (md::dev::defaultRigPath())
  QString calibration_dir;       // the calibration folder (calibration.json, maps/); created
  QString captures_dir;          // the parts' captures; empty: "<calibration_dir>-captures"
  QString previous_calibration;  // the Summary compares with it; empty: the rig file's "calibration"
  double time_scale = 1.0;       // simulated rig: the devices' waits (0 = none)
  int point_lights = 0;          // > 0: only this many point lights, spread over the dome (a quick
                                 // calibration; the full one takes every LED)
  bool place_targets = true;     // simulated rig: put each page's target on the stage
  std::map<std::string, Json> part_options;  // md::calibration::CalibrateRequest::options per part
  md::capture::EngineOptions engine;
};

// The plan a part captures: md::calibration::calibrationPlan, its point lights thinned to `point_lights`
// spread evenly over the LEDs when > 0.
md::CapturePlan wizardPlan(const md::Rig& rig, const std::string& part, int point_lights);

class CalibrationPartPage : public QWizardPage {
  Q_OBJECT
public:
  enum class State { Idle, Placing, Capturing, Calibrating, Done, Failed };
  CalibrationPartPage(CalibrationWizard* wizard, const md::calibration::PartInfo& info);

  const md::calibration::PartInfo& info() const { return info_; }
  State state() const { return state_; }
  bool isAccepted() const { return accepted_; }
  bool isSkipped() const;
  bool isComplete() const override;
  void initializePage() override;

  // The last run: its capture session(s), its report, the message of a failure.
  QStringList sessions() const { return sessions_; }
  const Json& report() const { return report_; }
  QString attemptDir() const { return attempt_; }
  QString message() const { return message_; }
  // Reuse the capture of another page (Intensity: Stage's; Stray light: Lights'); "" = none.
  std::string reusePart() const { return reuse_part_; }
  bool reuseChecked() const;
  void setReuse(bool on);

  CalibrationOverlay* overlay() const { return overlay_; }
  md::widgets::ChartView* chart() const { return chart_; }
  md::widgets::LiveView* liveView() const { return live_; }
  QPushButton* captureButton() const { return capture_; }
  QPushButton* acceptButton() const { return accept_; }
  QPushButton* redoButton() const { return redo_; }
  QLabel* figuresLabel() const { return figures_; }

  // Capture (or calibrate from the reused capture); false when it cannot start now.
  bool capture();
  // Accepts the last result: its section goes into the calibration folder.
  bool acceptResult();
  void redo();

  // From the wizard.
  void setPlacing(bool placing, const QString& text);
  void captureStarted();
  void captureProgress(double fraction, const QString& text);
  void calibrating();
  void showResult(const QStringList& sessions, const QString& attempt, const Json& report, const cv::Mat& image);
  void showFailure(const QString& message);
  void setCamera(md::dev::Camera* camera);

  void updateButtons();

signals:
  void resultShown();

private:
  void setState(State s);

  CalibrationWizard* wizard_;
  md::calibration::PartInfo info_;
  std::string reuse_part_;
  State state_ = State::Idle;
  bool accepted_ = false;
  bool placing_ = false;
  QStringList sessions_;
  QString attempt_, message_;
  Json report_;

  QLabel* instructions_;
  QLabel* picture_;
  QLabel* status_;
  QProgressBar* progress_;
  QPushButton* capture_;
  QPushButton* redo_;
  QPushButton* accept_;
  QCheckBox* reuse_ = nullptr;
  QCheckBox* skip_;
  QTabWidget* tabs_;
  md::widgets::LiveView* live_;
  CalibrationOverlay* overlay_;
  md::widgets::ChartView* chart_;
  QLabel* figures_;
};

class CalibrationSummaryPage : public QWizardPage {
  Q_OBJECT
public:
  explicit CalibrationSummaryPage(CalibrationWizard* wizard);
  void initializePage() override;
  // Rebuilds the comparison from the calibration folder and the previous calibration.
  void refresh();

  QTableWidget* table() const { return table_; }
  QPushButton* applyButton() const { return apply_; }
  QPushButton* referenceButton() const { return reference_; }
  QLabel* statusLabel() const { return status_; }
  // Rows of the comparison whose "this calibration" cell has a value.
  int figureRows() const;

private:
  CalibrationWizard* wizard_;
  QLabel* intro_;
  QTableWidget* table_;
  QPushButton* apply_;
  QPushButton* reference_;
  QLabel* status_;
};

class CalibrationWizard : public QWizard {
  Q_OBJECT
public:
  // `devices` (optional): the Devices panel, whose camera the pages' live views show and whose
  // devices a capture releases; `document` (optional): the open session, for Apply.
  CalibrationWizard(const CalibrationWizardOptions& options, DevicePanel* devices = nullptr,
                    StudioDocument* document = nullptr, QWidget* parent = nullptr);
  ~CalibrationWizard() override;

  const CalibrationWizardOptions& options() const { return options_; }
  QString calibrationDir() const { return options_.calibration_dir; }
  QString capturesDir() const { return options_.captures_dir; }
  QString previousCalibration() const { return previous_; }
  // The rig the calibration is of (the nominal rig: the simulated scene's, or the default dome).
  const md::Rig& rig() const { return rig_; }
  bool isSimulated() const { return simulated_; }
  bool isBusy() const { return busy_; }
  // The last error that kept a part from starting or running.
  QString lastMessage() const { return message_; }

  // The camera the pages' live views show (the Devices panel's; its liveCamera signal updates it).
  void setLiveCamera(md::dev::Camera* camera);

  CalibrationPartPage* partPage(const std::string& part) const;
  CalibrationSummaryPage* summaryPage() const { return summary_; }
  QList<CalibrationPartPage*> partPages() const { return pages_; }

  // The pages' work (also their buttons).
  bool startPart(const std::string& part);   // capture (or reuse) and calibrate
  bool acceptPart(const std::string& part);  // the attempt's section into the calibration folder
  // Summary's actions. False with lastMessage() when they cannot be done.
  bool applyToSession();
  bool referenceFromRigFile(const QString& rig_file);  // writes `rig_file` (may be the rig's own)
  // The preset on the simulated stage now ("" when the rig is not simulated).
  QString placedSample() const;

signals:
  void samplePlaced(const QString& part, const QString& preset);
  void partFinished(const QString& part, bool ok, const QString& message);
  void partAccepted(const QString& part);
  void applied(const QString& session_dir);

protected:
  void done(int result) override;

private:
  friend class CalibrationPartPage;
  struct Link;  // the workers' way back (see calibration_wizard.cpp)
  struct Outcome {
    bool ok = false;
    QString message;
    Json report;
    cv::Mat image;
  };
  void loadRig();
  void onPageChanged(int id);
  void placeTarget(CalibrationPartPage* page);
  void runCapture(CalibrationPartPage* page);
  void onCaptureFinished(bool ok, bool cancelled, const QString& message, const QString& dir);
  void runCalibration(CalibrationPartPage* page, const QStringList& sessions, const QString& attempt);
  void onCalibrated();
  void finishPart(CalibrationPartPage* page, bool ok, const QString& message);
  void restoreSample();
  QString nextCaptureDir(const std::string& part) const;

  CalibrationWizardOptions options_;
  QPointer<DevicePanel> devices_;
  QPointer<StudioDocument> document_;
  md::Rig rig_;
  bool simulated_ = false;
  std::shared_ptr<md::dev::SimWorld> world_;
  std::string original_sample_;
  QString previous_;
  QList<CalibrationPartPage*> pages_;
  CalibrationSummaryPage* summary_ = nullptr;
  QPointer<md::dev::Camera> camera_;
  CaptureRunner* runner_ = nullptr;
  QMetaObject::Connection release_connection_;
  QFutureWatcher<Outcome>* calib_watcher_ = nullptr;
  QFutureWatcher<QString>* place_watcher_ = nullptr;
  std::shared_ptr<Link> link_;
  std::shared_ptr<md::CancelToken> cancel_;
  QPointer<CalibrationPartPage> running_;  // the page whose part runs
  QString running_dir_;          // the capture's session folder
  QStringList running_sessions_;  // what the calibration runs on
  QString running_attempt_;       // where it writes
  bool busy_ = false;
  QString message_;
};

}  // namespace md::studio
