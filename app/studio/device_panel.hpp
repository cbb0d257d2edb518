#pragma once
// DevicePanel (the studio's Devices dock): the rig's devices (camera, dome, stage), each with its
// state (disconnected / idle / busy / error), its last error and a Reconnect button; for the dome
// All on, All off, and one LED lit by clicking it in the Dome view.
//
// The devices live in the panel's own "devices" QThread (DeviceHost, created and used only there,
// as the Device threading contract asks): operations are queued into that thread with
// QMetaObject::invokeMethod and states come back as queued signals. The GUI thread never waits.
// A capture opens its own devices: releaseDevices() closes these first (released() when they are
// closed), reopen() opens them again afterwards.
#include <QHash>
#include <QObject>
#include <QPoint>
#include <QPointer>
#include <QString>
#include <QStringList>
#include <QVector>
#include <QWidget>
#include <vector>

#include "core/rig/rig.hpp"
#include "devices/api/device.hpp"
#include "devices/api/light_dome.hpp"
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

signals:
  // One entry per device of the rig: its kind (md::dev::DeviceKind), name, driver and description.
  void rigLoaded(const QList<int>& kinds, const QStringList& names, const QStringList& descriptions, const QString& error);
  void deviceState(int kind, int state, const QString& message);
  void domeLevels(const QVector<quint16>& levels);
  void released();
  void operationFailed(const QString& message);

private:
  void wire(md::dev::Device* d);
  void destroyDevices();
  md::dev::Device* device(int kind) const;
  md::dev::RigDevices devices_;
  int closing_ = 0;
  bool releasing_ = false;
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
  bool isLoaded() const { return loaded_; }

signals:
  void released();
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
  QString rig_file_;
  bool released_ = false;
  bool active_ = false;
  bool loaded_ = false;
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
