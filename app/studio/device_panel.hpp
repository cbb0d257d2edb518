#pragma once
// DevicePanel (the studio's Devices dock): the rig's devices (camera, dome, stage), each with its
// state (disconnected / idle / busy / error), its last error and a Reconnect button; for the dome
// All on, All off, and one LED lit by clicking it in the Dome view.
//
// The devices live in the panel's own "devices" QThread (DeviceHost, created and used only there,
// as the Device threading contract asks): operations are queued into that thread with
// QMetaObject::invokeMethod and states come back as queued signals. The GUI thread never waits.
// A capture opens its own devices: releaseDevices() closes these first (released() when they are
// closed), reopen() opens them again afterwards. The Stage panel (stage_panel.hpp) drives the same
// devices through host(): the stage's moves, a focus measure of a grabbed frame and the autofocus.
#include <QHash>
#include <QObject>
#include <QPoint>
#include <QPointF>
#include <QPointer>
#include <QString>
#include <QStringList>
#include <QVector>
#include <QWidget>
#include <vector>

#include "core/rig/rig.hpp"
#include "core/util/progress.hpp"
#include "devices/api/device.hpp"
#include "devices/api/light_dome.hpp"
#include "devices/api/stage.hpp"
#include "devices/rig/rig_file.hpp"

class QLabel;
class QPushButton;
class QThread;
class QGridLayout;

namespace md::widgets {
class DomeView;
}

namespace md::studio {

// Lives in the devices thread; owns the rig's devices.
class DeviceHost : public QObject {
  Q_OBJECT
public:
  DeviceHost() = default;
  ~DeviceHost() override;

  // All of these run in the host's thread (queue them with QMetaObject::invokeMethod).
  void load(const QString& rigPath);  // closes the current devices, creates the rig's and opens them
  void release();                     // closes and deletes the devices; then released()
  void reconnect(int kind);           // closes (if open) and opens the device of that kind
  void allOn();
  void allOff();
  void showLed(int index);

  // The stage's Z axis (the Stage panel). A relative jog that arrives while a move runs is added to
  // the next one, sent when the move ends; other moves are refused until it ends.
  void stageMoveAbsolute(double z_um);
  void stageMoveRelative(double delta_um);
  void stageHome();
  void stageStop();                    // also cancels a running autofocus
  void stageSetSpeed(double um_s);     // the stage's speed_um_s property
  void reportStage();                  // stageInfo now, when the stage is open
  // Grabs one frame and measures its focus (focusMeasured or focusFailed); with
  // setMeasureAfterMove(true) also after every finished stage move.
  void measureFocus();
  void setMeasureAfterMove(bool on) { measure_after_move_ = on; }
  // Runs devices/focus autofocus on these devices, in this thread; the stage is left at the focus.
  // Meanwhile the thread keeps answering (the blocking helpers run nested event loops): moves,
  // reconnects and dome operations are refused, a release or load cancels the autofocus and
  // follows when it has ended.
  void autofocus(double range_um, int max_frames);
  // Thread-safe: a running autofocus stops before its next frame.
  void cancelAutofocus() { autofocus_cancel_.cancel(); }
  // For the panel's destructor, in this thread: false when idle; during an autofocus cancels it,
  // and the host deletes itself and ends its thread once the autofocus has returned.
  bool deferDeletion();

signals:
  // One entry per device of the rig: its kind (md::dev::DeviceKind), name, driver and description.
  void rigLoaded(const QList<int>& kinds, const QStringList& names, const QStringList& descriptions, const QString& error);
  // The rig's camera, opened or opening, for a live view; it stays valid until cameraGoing().
  void cameraReady(md::dev::Camera* camera);
  // Emitted before the camera is deleted; DevicePanel takes it with a blocking connection, so every
  // user of the pointer has let go of it when this returns.
  void cameraGoing();
  void deviceState(int kind, int state, const QString& message);
  void domeLevels(const QVector<quint16>& levels);
  void released();
  void operationFailed(const QString& message);
  // The stage's Z axis: travel, position and speed (has_speed: it has a speed_um_s property).
  void stageInfo(double min_um, double max_um, double position_um, bool has_speed, double speed_um_s,
                 double speed_min, double speed_max);
  void stagePosition(double z_um);
  void stageMoving(bool moving);
  void stageFailed(const QString& message);  // DeviceError::message() of a refused or failed stage operation
  void stageStopped(double z_um);            // a move ended by stageStop()
  void stageSpeed(double um_s);
  void focusMeasured(double z_um, double value, const QString& measure);
  void focusFailed(const QString& message);
  void autofocusStarted();
  void autofocusProgress(int frames, double z_um);
  // samples: (Z, measure) in the order taken.
  void autofocusFinished(bool ok, bool cancelled, double z_um, int frames, double depth_of_field_um, double wall_s,
                         const QList<QPointF>& samples, const QString& message);

private:
  void wireStage(md::dev::Device* d);
  void wireCamera(md::dev::Device* d);
  void startStageMove(quint64 request);
  void stageMoveEnded();
  bool refuseWhileAutofocus();
  md::dev::Stage* openStage();
  void wire(md::dev::Device* d);
  void destroyDevices();
  md::dev::Device* device(int kind) const;
  md::dev::RigDevices devices_;
  int closing_ = 0;
  bool releasing_ = false;

  quint64 stage_request_ = 0;  // the running move or home (0: none)
  double pending_delta_um_ = 0;
  bool stop_requested_ = false;
  bool measure_after_move_ = false;
  quint64 focus_request_ = 0;
  double focus_z_um_ = 0;
  bool autofocusing_ = false;
  int autofocus_frames_ = 0;
  md::CancelToken autofocus_cancel_;
  enum class After { Nothing, Release, Load } after_autofocus_ = After::Nothing;
  QString after_rig_;
  bool delete_after_autofocus_ = false;
};

class DevicePanel : public QWidget {
  Q_OBJECT
public:
  explicit DevicePanel(QWidget* parent = nullptr);
  ~DevicePanel() override;

  // Loads a rig file (empty: the default rig) and opens its devices in the devices thread.
  void setRigFile(const QString& path);
  QString rigFile() const { return rig_file_; }
  // Closes the devices (a capture is about to open its own); released() once they are closed.
  void releaseDevices();
  // Opens the current rig's devices again (after a capture).
  void reopen();
  bool isReleased() const { return released_; }

  // The Dome view whose clicks light one LED, and the LEDs it shows (their positions pick the LED).
  void setDomeView(md::widgets::DomeView* view);
  void setRig(const md::Rig& rig);
  // Connects the devices (the first time the panel is shown, or now); until then setRigFile only
  // records the rig.
  void activate();
  bool isActive() const { return active_; }
  // True while a capture drives the dome view: the dome's levels are not drawn then.
  void setDomeViewBusy(bool busy) { dome_view_busy_ = busy; }

  // The dome operations (queued into the devices thread).
  void allOn();
  void allOff();
  void showLed(int index);
  void reconnect(md::dev::DeviceKind kind);

  // The LED drawn nearest to `pos` (DomeView widget coordinates, within 12 px), -1 when none.
  int ledAt(const QPoint& pos) const;
  // Where LED `index` is drawn in the Dome view (widget coordinates); (-1, -1) when unknown.
  QPoint ledPosition(int index) const;

  // States as last reported by the devices thread.
  bool hasDevice(md::dev::DeviceKind kind) const { return rows_.contains(int(kind)); }
  md::dev::DeviceState state(md::dev::DeviceKind kind) const;
  QString lastMessage(md::dev::DeviceKind kind) const;
  // The levels the dome last confirmed (empty before the first confirmation).
  md::dev::LedLevels domeLevels() const { return levels_; }
  // The rig last asked for is loaded (its devices may still be opening).
  bool isLoaded() const { return loaded_; }
  // The devices' host, for other panels that drive these devices (the Stage panel): queue calls
  // into its thread with QMetaObject::invokeMethod, connect to its signals.
  DeviceHost* host() const { return host_; }

signals:
  void released();
  // The camera for a live view (nullptr: none, or it is about to go). It lives in the devices
  // thread: call it through QMetaObject::invokeMethod (LiveView does).
  void liveCamera(md::dev::Camera* camera);
  void stateChanged(md::dev::DeviceKind kind, md::dev::DeviceState state);
  void domeLevelsChanged();
  void rigLoaded();

protected:
  bool eventFilter(QObject* watched, QEvent* event) override;
  void showEvent(QShowEvent* e) override;
  void changeEvent(QEvent* e) override;

private:
  struct Row {
    QLabel* name = nullptr;
    QLabel* state = nullptr;
    QLabel* message = nullptr;
    QPushButton* reconnect = nullptr;
    md::dev::DeviceState value = md::dev::DeviceState::Disconnected;
    QString text;
  };
  void onRigLoaded(const QList<int>& kinds, const QStringList& names, const QStringList& descriptions, const QString& error);
  void onDeviceState(int kind, int state, const QString& message);
  void onDomeLevels(const QVector<quint16>& levels);
  void clearRows();
  void updateButtons();
  void retranslate();
  QString stateText(md::dev::DeviceState s) const;

  QThread* thread_;
  DeviceHost* host_;
  bool requested_ = false;  // a load of rig_file_ was queued (setRigFile then does nothing for the same path)
  QString rig_file_;
  bool released_ = false;
  bool active_ = false;
  bool loaded_ = false;
  int pending_loads_ = 0;  // loads queued to the host whose rigLoaded has not come back
  bool dome_view_busy_ = false;
  QHash<int, Row> rows_;
  md::dev::LedLevels levels_;
  QPointer<md::widgets::DomeView> dome_view_;
  std::vector<md::Light> lights_;
  QPoint press_pos_;
  bool pressed_ = false;

  QLabel* rig_label_;
  QLabel* error_label_;
  QGridLayout* grid_;
  QPushButton* all_on_;
  QPushButton* all_off_;
  QLabel* hint_;
};

}  // namespace md::studio
