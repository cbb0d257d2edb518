#pragma once
// StagePanel (the studio's Stage dock): the Z stage of the Device panel's rig, driven through that
// panel's DeviceHost in its "devices" thread (the panel opens no device of its own).
//   Position  Z in µm (updated when the stage reports a position or ends a move), the travel limits,
//             the state (idle, moving, autofocus).
//   Moves     jog by ±1, ±10 and ±100 µm with buttons, or with Page Up / Page Down while the panel
//             has the keyboard focus (1 µm; Shift 10 µm; Ctrl 100 µm); Go to a typed Z; Home; the
//             speed (the stage's speed_um_s property, when it has one). Every move is asynchronous;
//             Stop ends it (Stage::stop). A refused or failed move shows the device's reason.
//   Focus     the focus measure (devices/focus's default measure over the whole frame) of a frame
//             grabbed in the devices thread, on demand or after every move, with the last values
//             against Z; Autofocus runs devices/focus autofocus in the devices thread (cancellable),
//             shows its progress and result (best Z, frames used) and leaves the stage there.
#include <QList>
#include <QPointF>
#include <QPointer>
#include <QString>
#include <QWidget>

#include "devices/api/device.hpp"
#include "devices/api/stage.hpp"

class QCheckBox;
class QDoubleSpinBox;
class QGroupBox;
class QLabel;
class QPushButton;

namespace md::studio {
class DevicePanel;
class FocusCurve;

class StagePanel : public QWidget {
  Q_OBJECT
public:
  static constexpr int kFocusHistoryLength = 100;
  static constexpr double kAutofocusRange_um = 500;
  static constexpr int kAutofocusMaxFrames = 25;

  explicit StagePanel(QWidget* parent = nullptr);
  ~StagePanel() override;

  // The Device panel whose devices (and devices thread) this panel drives.
  void setDevicePanel(DevicePanel* panel);
  DevicePanel* devicePanel() const { return device_panel_.data(); }
  // Connects the Device panel's devices (as showing either panel does).
  void activate();

  // Operations, queued into the devices thread; their answers come back as signals.
  void jog(double delta_um);
  void goTo(double z_um);
  void home();
  void stop();  // also cancels an autofocus
  void setSpeed(double um_s);
  void measureFocus();
  void setMeasureAfterMove(bool on);
  // False (with the reason in lastError()) when no stage and camera are ready or one runs already.
  bool startAutofocus();
  void cancelAutofocus();

  // The jog of Page Up / Page Down with these modifiers (1, 10 or 100 µm).
  static double keyStep_um(Qt::KeyboardModifiers modifiers);

  // What the devices thread last reported.
  bool hasStage() const;
  bool hasPosition() const { return has_info_; }
  double position_um() const { return position_um_; }
  md::dev::AxisLimits limits() const { return limits_; }
  bool hasSpeed() const { return has_speed_; }
  double speed_um_s() const { return speed_um_s_; }
  bool isMoving() const { return moving_; }
  bool isAutofocusing() const { return autofocusing_; }
  QString lastError() const { return error_; }  // the last refusal or failure shown (empty after a good move)
  QString statusText() const;
  bool hasFocusValue() const { return !history_.isEmpty(); }
  double lastFocusValue() const { return history_.isEmpty() ? 0.0 : history_.last().y(); }
  // (Z, measure), oldest first, at most kFocusHistoryLength; an autofocus replaces it by its samples.
  QList<QPointF> focusHistory() const { return history_; }

  struct AutofocusOutcome {
    bool finished = false, ok = false, cancelled = false;
    double z_um = 0, depth_of_field_um = 0, wall_s = 0;
    int frames = 0;
    QString message;
  };
  const AutofocusOutcome& lastAutofocus() const { return autofocus_; }

signals:
  void positionChanged(double z_um);
  void movingChanged(bool moving);
  void autofocusFinished(bool ok);

protected:
  void keyPressEvent(QKeyEvent* e) override;
  bool eventFilter(QObject* watched, QEvent* event) override;
  void showEvent(QShowEvent* e) override;
  void changeEvent(QEvent* e) override;

private:
  void onStageInfo(double min_um, double max_um, double position_um, bool has_speed, double speed_um_s, double speed_min,
                   double speed_max);
  void onPosition(double z_um);
  void onMoving(bool moving);
  void onFailed(const QString& message);
  void onStopped(double z_um);
  void onFocus(double z_um, double value, const QString& measure);
  void onAutofocusProgress(int frames, double z_um);
  void onAutofocusFinished(bool ok, bool cancelled, double z_um, int frames, double dof_um, double wall_s,
                           const QList<QPointF>& samples, const QString& message);
  void onRigLoaded();
  void setError(const QString& message);
  bool ready() const;  // a stage, open, not released to a capture
  void updateControls();
  void updateLabels();
  void retranslate();
  template <class F>
  void post(F&& f);

  QPointer<DevicePanel> device_panel_;
  bool has_info_ = false;
  double position_um_ = 0;
  md::dev::AxisLimits limits_;
  bool has_speed_ = false;
  double speed_um_s_ = 0;
  bool moving_ = false;
  bool autofocusing_ = false;
  int autofocus_frames_ = 0;
  QString error_, note_, focus_measure_name_;
  QList<QPointF> history_;
  AutofocusOutcome autofocus_;
  bool updating_ = false;

  QGroupBox* position_box_;
  QLabel* position_label_;
  QLabel* limits_label_;
  QLabel* state_label_;
  QGroupBox* move_box_;
  QList<QPushButton*> jog_buttons_;
  QLabel* go_label_;
  QDoubleSpinBox* go_spin_;
  QPushButton* go_button_;
  QPushButton* home_button_;
  QPushButton* stop_button_;
  QLabel* speed_label_;
  QDoubleSpinBox* speed_spin_;
  QLabel* keys_hint_;
  QGroupBox* focus_box_;
  QLabel* focus_label_;
  QPushButton* measure_button_;
  QCheckBox* measure_after_move_;
  FocusCurve* curve_;
  QPushButton* autofocus_button_;
  QPushButton* cancel_autofocus_button_;
  QLabel* autofocus_label_;
  QLabel* error_label_;
};

}  // namespace md::studio
