#pragma once
// CapturePanel (the studio's Capture dock): sets up and runs a capture on a rig through the capture
// engine (CaptureRunner, on its own thread), as `microdome capture` does.
//   Setup    rig (the default simulated rig, the shipped rigs, or a rig file), plan (standard or a
//            plan file, with its number of conditions and an estimated time), output folder, sample
//            name and description, time scale (simulated rig only).
//   Control  Start, Pause, Resume, Cancel; Resume capture continues an interrupted capture of the
//            open session (setResumable).
//   Progress a progress bar with the ETA, the conditions and their status (scrolled to the current
//            one, which the Dome view lights), the last frame, a line for pauses and faults.
// A capture opens its own devices: the Device panel's are closed first and reopened afterwards.
// When the capture ends, captureFinished() carries the session folder (the studio opens it).
#include <QPointer>
#include <QString>
#include <QVector>
#include <QWidget>
#include <optional>

#include "core/rig/rig.hpp"
#include "core/session/capture_plan.hpp"
#include "devices/api/frame.hpp"
#include "devices/capture/capture_engine.hpp"
#include "devices/capture/capture_setup.hpp"

class QComboBox;
class QDoubleSpinBox;
class QGroupBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QTableWidget;
class QToolButton;

namespace md::dev {
class Camera;
}
namespace md::widgets {
class DomeView;
class LiveView;
}  // namespace md::widgets

namespace md::studio {
class CaptureRunner;
class DevicePanel;

// The estimated capture time of a plan: per condition the sum of its bracket's exposures, 8 ms
// readout per frame and 66 ms for the dome to latch the pattern.
double estimatedCaptureSeconds(const md::CapturePlan& plan);

class CapturePanel : public QWidget {
  Q_OBJECT
public:
  explicit CapturePanel(QWidget* parent = nullptr);
  ~CapturePanel() override;

  void setDomeView(md::widgets::DomeView* view);
  void setDevicePanel(DevicePanel* panel);
  CaptureRunner* runner() const { return runner_; }

  // Setup (what the widgets hold).
  void setRigFile(const QString& path);  // empty: the default simulated rig
  QString rigFile() const;               // empty: the default rig
  void setPlanFile(const QString& path); // empty: the standard plan
  QString planFile() const;              // empty: the standard plan
  int planConditionCount() const { return plan_conditions_; }
  double planEstimate_s() const { return plan_estimate_s_; }
  void setOutputDir(const QString& dir);
  QString outputDir() const;
  void setSampleName(const QString& name);
  void setDescription(const QString& text);
  void setTimeScale(double scale);
  double timeScale() const;
  // Engine options for the next capture (the CLI's flags; tests shorten the fault waits).
  // The options form (one field per md::capture::engineOptionSpecs() entry) shows them.
  void setEngineOptions(const md::capture::EngineOptions& o);
  // The camera the live view streams from between captures (the Device panel's; nullptr: none).
  void setLiveCamera(md::dev::Camera* camera);
  md::capture::EngineOptions engineOptions() const;

  // Control. False (with the reason in lastMessage()) when the capture cannot start.
  bool startCapture();
  void pauseCapture();
  void resumeCapture();
  void cancelCapture();
  // The open session's interrupted capture ("" = none): Resume capture continues it.
  void setResumable(const QString& dir);
  QString resumableDir() const { return resumable_; }
  bool resumeInterrupted();

  bool isBusy() const { return busy_; }  // starting, running or finishing
  bool isPaused() const;
  QString lastMessage() const { return message_; }
  QString currentDir() const { return dir_; }

  // The conditions of the running (or last) capture and their status.
  int conditionCount() const { return int(statuses_.size()); }
  md::capture::ConditionStatus conditionStatus(int index) const { return statuses_.value(index); }
  int currentCondition() const { return current_; }
  QTableWidget* conditionTable() const { return table_; }
  QProgressBar* progressBar() const { return progress_; }
  // The last captured frame (empty before the first).
  const md::dev::Frame& lastFrame() const { return last_frame_; }
  int framesShown() const { return frames_shown_; }
  QString pauseLine() const;

signals:
  void rigFileChanged(const QString& path);
  void captureStarted(const QString& dir);
  void captureFinished(bool ok, bool cancelled, const QString& message, const QString& dir);

protected:
  void changeEvent(QEvent* e) override;

private:
  void launch(bool resume);
  void onPrepared(const QString& dir, const md::Rig& rig, const md::CapturePlan& plan, const QVector<bool>& done);
  void onProgress(const md::capture::CaptureProgress& p);
  void onConditionStatus(int index, const QString& id, md::capture::ConditionStatus st);
  void onFrame(const QString& condition, const md::dev::Frame& f);
  void onPaused(const QString& reason);
  void onResumed();
  void onFinished(bool ok, bool cancelled, const QString& message, const QString& dir);
  void onRigActivated(int index);
  void onPlanActivated(int index);
  void updatePlanInfo();
  void updateButtons();
  void retranslate();
  void fillRigCombo();
  void setMessage(const QString& m);
  QString statusText(md::capture::ConditionStatus s) const;

  CaptureRunner* runner_;
  QPointer<md::widgets::DomeView> dome_view_;
  QPointer<DevicePanel> device_panel_;
  md::capture::EngineOptions engine_options_;  // what the form does not show (ROI, stage Z, cancel token)
  QGroupBox* options_box_ = nullptr;
  QList<QWidget*> option_fields_;  // in engineOptionSpecs() order

  bool busy_ = false;
  QString dir_, resumable_, message_, pause_line_;
  std::optional<md::capture::CaptureRequest> pending_request_;
  QString pending_resume_;
  QMetaObject::Connection release_connection_;
  md::Rig rig_;
  md::CapturePlan plan_;
  QVector<md::capture::ConditionStatus> statuses_;
  int current_ = -1;
  md::dev::Frame last_frame_;
  int frames_shown_ = 0;
  int plan_conditions_ = 0;
  double plan_estimate_s_ = 0;
  QString plan_error_;
  int last_rig_index_ = 0, last_plan_index_ = 0;

  QGroupBox* setup_box_;
  QLabel* rig_label_;
  QComboBox* rig_combo_;
  QLabel* plan_label_;
  QComboBox* plan_combo_;
  QLabel* plan_info_;
  QLabel* out_label_;
  QLineEdit* out_edit_;
  QToolButton* out_browse_;
  QLabel* name_label_;
  QLineEdit* name_edit_;
  QLabel* description_label_;
  QLineEdit* description_edit_;
  QLabel* scale_label_;
  QDoubleSpinBox* scale_spin_;
  QPushButton* start_;
  QPushButton* pause_;
  QPushButton* resume_;
  QPushButton* cancel_;
  QPushButton* resume_capture_;
  QProgressBar* progress_;
  QLabel* pause_label_;
  QTableWidget* table_;
  QWidget* preview_ = nullptr;  // a LiveView when widgets/liveview is built, else a QLabel
};

}  // namespace md::studio
