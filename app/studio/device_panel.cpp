#include "app/studio/device_panel.hpp"

#include <algorithm>

#include <QEvent>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMetaObject>
#include <QMouseEvent>
#include <QPushButton>
#include <QShowEvent>
#include <QThread>
#include <QTimer>
#include <QVBoxLayout>
#include <cmath>
#include <limits>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include "core/focus/focus_measure.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/util/log.hpp"
#include "devices/api/camera.hpp"
#include "devices/capture/capture_setup.hpp"
#include "devices/focus/focus_control.hpp"
#include "widgets/domeview/dome_view.hpp"

namespace md::studio {

using md::dev::Device;
using md::dev::DeviceKind;
using md::dev::DeviceState;

// ---------------- DeviceHost (the devices thread) ----------------

DeviceHost::~DeviceHost() { destroyDevices(); }

Device* DeviceHost::device(int kind) const {
  for (Device* d : devices_.all())
    if (d && int(d->kind()) == kind) return d;
  return nullptr;
}

void DeviceHost::destroyDevices() {
  if (devices_.camera) emit cameraGoing();
  for (Device* d : devices_.all())
    if (d) {
      d->disconnect(this);
      if (d->isOpen()) d->close();
    }
  devices_ = {};
  closing_ = 0;
}

void DeviceHost::wire(Device* d) {
  const int kind = int(d->kind());
  connect(d, &Device::stateChanged, this, [this, kind](DeviceState s) { emit deviceState(kind, int(s), QString()); });
  connect(d, &Device::error, this, [this, kind, d](const md::dev::DeviceError& e) {
    emit deviceState(kind, int(d->state()), e.message());
    emit operationFailed(e.message());
  });
  connect(d, &Device::closed, this, [this] {
    if (releasing_ && closing_ > 0 && --closing_ == 0)
      QMetaObject::invokeMethod(this, [this] {
        if (!releasing_) return;
        releasing_ = false;
        destroyDevices();
        emit released();
      }, Qt::QueuedConnection);
  });
  if (auto* dome = qobject_cast<md::dev::LightDome*>(d))
    connect(dome, &md::dev::LightDome::patternApplied, this, [this, dome](quint64) { emit domeLevels(dome->levels()); });
  wireStage(d);
  wireCamera(d);
}

void DeviceHost::load(const QString& rigPath) {
  if (autofocusing_) {
    autofocus_cancel_.cancel();
    after_autofocus_ = After::Load;
    after_rig_ = rigPath;
    return;
  }
  stage_request_ = 0;
  pending_delta_um_ = 0;
  stop_requested_ = false;
  focus_request_ = 0;
  releasing_ = false;
  destroyDevices();
  try {
    const md::dev::RigFile rf =
        md::dev::RigFile::load(rigPath.isEmpty() ? md::dev::defaultRigPath() : std::filesystem::path(rigPath.toStdString()));
    devices_ = md::dev::createRig(rf);
  } catch (const std::exception& e) {
    devices_ = {};
    emit rigLoaded({}, {}, {}, QString::fromStdString(e.what()));
    return;
  }
  QList<int> kinds;
  QStringList names, descriptions;
  for (Device* d : devices_.all())
    if (d) {
      kinds << int(d->kind());
      names << d->name();
      descriptions << QStringLiteral("%1: %2").arg(d->driver(), d->description());
    }
  emit rigLoaded(kinds, names, descriptions, QString());
  for (Device* d : devices_.all())
    if (d) {
      wire(d);
      emit deviceState(int(d->kind()), int(d->state()), QString());
      d->open();
    }
  if (devices_.camera) emit cameraReady(devices_.camera.get());
}

void DeviceHost::release() {
  if (autofocusing_) {
    autofocus_cancel_.cancel();
    after_autofocus_ = After::Release;
    return;
  }
  releasing_ = true;
  closing_ = 0;
  for (Device* d : devices_.all())
    if (d && d->isOpen()) ++closing_;
  if (closing_ == 0) {
    releasing_ = false;
    destroyDevices();
    emit released();
    return;
  }
  for (Device* d : devices_.all())
    if (d && d->isOpen()) d->close();
  // close() never fails, but a driver that does not answer must not hold the capture up
  QTimer::singleShot(3000, this, [this] {
    if (!releasing_) return;
    releasing_ = false;
    destroyDevices();
    emit released();
  });
}

void DeviceHost::reconnect(int kind) {
  if (refuseWhileAutofocus()) return;
  Device* d = device(kind);
  if (!d) return;
  if (d->isOpen()) {
    connect(d, &Device::closed, this, [d] { d->open(); },
            Qt::ConnectionType(Qt::QueuedConnection | Qt::SingleShotConnection));
    d->close();
  } else {
    d->open();
  }
}

void DeviceHost::allOn() {
  if (refuseWhileAutofocus()) return;
  if (devices_.dome && devices_.dome->isOpen()) devices_.dome->allOn();
  else emit operationFailed(tr("the dome is not connected"));
}

void DeviceHost::allOff() {
  if (refuseWhileAutofocus()) return;
  if (devices_.dome && devices_.dome->isOpen()) devices_.dome->allOff();
  else emit operationFailed(tr("the dome is not connected"));
}

void DeviceHost::showLed(int index) {
  if (refuseWhileAutofocus()) return;
  if (devices_.dome && devices_.dome->isOpen()) devices_.dome->showSingleLed(index);
  else emit operationFailed(tr("the dome is not connected"));
}

// ---------------- DeviceHost: the stage, focus measure and autofocus ----------------

bool DeviceHost::refuseWhileAutofocus() {
  if (!autofocusing_) return false;
  emit operationFailed(tr("autofocus is running; cancel it first"));
  return true;
}

bool DeviceHost::deferDeletion() {
  if (!autofocusing_) return false;
  autofocus_cancel_.cancel();
  delete_after_autofocus_ = true;
  return true;
}

md::dev::Stage* DeviceHost::openStage() {
  md::dev::Stage* s = devices_.stage.get();
  return s && s->isOpen() && s->hasAxis(md::dev::Axis::Z) ? s : nullptr;
}

void DeviceHost::wireStage(Device* d) {
  auto* stage = qobject_cast<md::dev::Stage*>(d);
  if (!stage) return;
  using md::dev::Axis;
  connect(stage, &Device::opened, this, &DeviceHost::reportStage);
  connect(stage, &md::dev::Stage::positionChanged, this, [this](Axis a, double um) {
    if (a == Axis::Z) emit stagePosition(um);
  });
  connect(stage, &md::dev::Stage::moveFinished, this, [this](quint64 r, Axis, double) {
    if (r != 0 && r == stage_request_) stageMoveEnded();
  });
  connect(stage, &md::dev::Stage::homed, this, [this](quint64 r) {
    if (r != 0 && r == stage_request_) stageMoveEnded();
  });
  connect(stage, &Device::error, this, [this, stage](const md::dev::DeviceError& e) {
    if (e.request != 0 && e.request == stage_request_) {
      stage_request_ = 0;
      pending_delta_um_ = 0;
      const bool stopped = stop_requested_;
      stop_requested_ = false;
      emit stageMoving(false);
      if (stopped) emit stageStopped(stage->position_um(md::dev::Axis::Z));
      else emit stageFailed(e.message());
    } else if (!autofocusing_) {
      emit stageFailed(e.message());  // a refused move, speed or open
    }
  });
  connect(stage, &Device::propertyChanged, this, [this](const md::dev::Property& p) {
    if (p.name == QLatin1String("speed_um_s")) emit stageSpeed(p.value.toDouble());
  });
}

void DeviceHost::wireCamera(Device* d) {
  auto* cam = qobject_cast<md::dev::Camera*>(d);
  if (!cam) return;
  connect(cam, &md::dev::Camera::frameReady, this, [this](const md::dev::Frame& f) {
    if (focus_request_ != 0 && f.request == focus_request_) {
      focus_request_ = 0;
      try {
        const double v = md::focus::focusMeasure(f.toLinearGray(), md::focus::kDefaultMeasure);
        emit focusMeasured(focus_z_um_, v, QLatin1String(md::focus::measureName(md::focus::kDefaultMeasure)));
      } catch (const std::exception& e) {
        emit focusFailed(QString::fromStdString(e.what()));
      }
    } else if (autofocusing_) {
      ++autofocus_frames_;
      const md::dev::Stage* s = devices_.stage.get();
      emit autofocusProgress(autofocus_frames_, s ? s->position_um(md::dev::Axis::Z) : 0.0);
    }
  });
  connect(cam, &Device::error, this, [this](const md::dev::DeviceError& e) {
    if (focus_request_ != 0 && e.request == focus_request_) {
      focus_request_ = 0;
      emit focusFailed(e.message());
    }
  });
}

void DeviceHost::reportStage() {
  md::dev::Stage* s = openStage();
  if (!s) return;
  const md::dev::AxisLimits l = s->limits(md::dev::Axis::Z);
  const auto speed = s->findProperty(QStringLiteral("speed_um_s"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  emit stageInfo(l.min_um, l.max_um, s->position_um(md::dev::Axis::Z), speed.has_value(), speed ? speed->value.toDouble() : nan,
                 speed && speed->minimum.isValid() ? speed->minimum.toDouble() : nan,
                 speed && speed->maximum.isValid() ? speed->maximum.toDouble() : nan);
}

void DeviceHost::startStageMove(quint64 request) {
  stage_request_ = request;
  stop_requested_ = false;
  emit stageMoving(true);
}

void DeviceHost::stageMoveEnded() {
  stage_request_ = 0;
  stop_requested_ = false;
  md::dev::Stage* s = openStage();
  if (pending_delta_um_ != 0 && s) {
    const double d = pending_delta_um_;
    pending_delta_um_ = 0;
    emit stageMoving(false);
    startStageMove(s->moveRelative(md::dev::Axis::Z, d));
    return;
  }
  pending_delta_um_ = 0;
  emit stageMoving(false);
  if (measure_after_move_) measureFocus();
}

void DeviceHost::stageMoveAbsolute(double z_um) {
  if (refuseWhileAutofocus()) return;
  md::dev::Stage* s = openStage();
  if (!s) emit stageFailed(tr("the stage is not connected"));
  else if (stage_request_ != 0) emit stageFailed(tr("the stage is still moving; stop it first"));
  else startStageMove(s->moveAbsolute(md::dev::Axis::Z, z_um));
}

void DeviceHost::stageMoveRelative(double delta_um) {
  if (refuseWhileAutofocus()) return;
  md::dev::Stage* s = openStage();
  if (!s) emit stageFailed(tr("the stage is not connected"));
  else if (stage_request_ != 0) pending_delta_um_ += delta_um;
  else startStageMove(s->moveRelative(md::dev::Axis::Z, delta_um));
}

void DeviceHost::stageHome() {
  if (refuseWhileAutofocus()) return;
  md::dev::Stage* s = openStage();
  if (!s) emit stageFailed(tr("the stage is not connected"));
  else if (stage_request_ != 0) emit stageFailed(tr("the stage is still moving; stop it first"));
  else startStageMove(s->home());
}

void DeviceHost::stageStop() {
  pending_delta_um_ = 0;
  if (autofocusing_) autofocus_cancel_.cancel();
  md::dev::Stage* s = devices_.stage.get();
  if (!s || !s->isOpen()) return;
  if (stage_request_ != 0) stop_requested_ = true;
  s->stop();
}

void DeviceHost::stageSetSpeed(double um_s) {
  md::dev::Stage* s = openStage();
  if (!s) emit stageFailed(tr("the stage is not connected"));
  else if (!s->findProperty(QStringLiteral("speed_um_s"))) emit stageFailed(tr("this stage has no speed setting"));
  else s->setDeviceProperty(QStringLiteral("speed_um_s"), um_s);
}

void DeviceHost::measureFocus() {
  if (autofocusing_ || focus_request_ != 0) return;
  md::dev::Camera* cam = devices_.camera.get();
  if (!cam || !cam->isOpen()) {
    emit focusFailed(tr("the camera is not connected"));
    return;
  }
  const md::dev::Stage* s = devices_.stage.get();
  focus_z_um_ = s ? s->position_um(md::dev::Axis::Z) : std::numeric_limits<double>::quiet_NaN();
  focus_request_ = cam->grab();
}

void DeviceHost::autofocus(double range_um, int max_frames) {
  if (autofocusing_) return;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto refuse = [&](const QString& m) { emit autofocusFinished(false, false, nan, 0, 0, 0, {}, m); };
  if (!devices_.camera || !devices_.camera->isOpen()) return refuse(tr("autofocus needs the camera connected"));
  if (!openStage()) return refuse(tr("autofocus needs the stage connected"));
  if (stage_request_ != 0) return refuse(tr("the stage is still moving"));
  autofocusing_ = true;
  autofocus_frames_ = 0;
  autofocus_cancel_.reset();
  emit autofocusStarted();
  md::focus::AutofocusOptions o;
  o.range_um = range_um;
  o.max_frames = max_frames;
  o.cancel = &autofocus_cancel_;
  bool ok = false;
  QString message;
  md::focus::AutofocusResult r;
  try {
    r = md::focus::autofocus(devices_, o, md::capture::simulatedWorld(devices_));
    ok = true;
  } catch (const md::dev::DeviceFailure& e) {
    message = e.error().message();
  } catch (const std::exception& e) {
    message = QString::fromStdString(e.what());
  }
  autofocusing_ = false;
  const bool cancelled = !ok && autofocus_cancel_.cancelled();
  if (delete_after_autofocus_) {
    QMetaObject::invokeMethod(this, [this] {
      delete this;
      QThread::currentThread()->quit();
    }, Qt::QueuedConnection);
    return;
  }
  QList<QPointF> samples;
  for (const auto& [z, m] : r.samples) samples << QPointF(z, m);
  const md::dev::Stage* s = devices_.stage.get();
  emit autofocusFinished(ok, cancelled, ok ? r.z_um : (s ? s->position_um(md::dev::Axis::Z) : nan), ok ? r.frames : autofocus_frames_,
                         r.depth_of_field_um, r.wall_s, samples, message);
  const After after = after_autofocus_;
  after_autofocus_ = After::Nothing;
  if (after == After::Load) load(after_rig_);
  else if (after == After::Release) release();
}

// ---------------- DevicePanel (the GUI thread) ----------------

DevicePanel::DevicePanel(QWidget* parent) : QWidget(parent), thread_(new QThread), host_(new DeviceHost) {
  setObjectName(QStringLiteral("devicePanel"));
  thread_->setObjectName(QStringLiteral("devices"));
  host_->moveToThread(thread_);
  connect(thread_, &QThread::finished, thread_, &QObject::deleteLater);
  connect(host_, &DeviceHost::rigLoaded, this, &DevicePanel::onRigLoaded);
  connect(host_, &DeviceHost::cameraReady, this, [this](md::dev::Camera* c) { emit liveCamera(c); });
  connect(host_, &DeviceHost::cameraGoing, this, [this] { emit liveCamera(nullptr); }, Qt::BlockingQueuedConnection);
  connect(host_, &DeviceHost::deviceState, this, &DevicePanel::onDeviceState);
  connect(host_, &DeviceHost::domeLevels, this, &DevicePanel::onDomeLevels);
  connect(host_, &DeviceHost::operationFailed, this, [this](const QString& m) {
    error_label_->setText(m);
    md::log::warning("devices", m.toStdString());
  });
  connect(host_, &DeviceHost::released, this, [this] {
    for (auto it = rows_.begin(); it != rows_.end(); ++it) {
      it->value = DeviceState::Disconnected;
      it->text = tr("in use by the capture");
    }
    updateButtons();
    emit released();
  });
  thread_->start();

  auto* lay = new QVBoxLayout(this);
  rig_label_ = new QLabel(this);
  rig_label_->setObjectName(QStringLiteral("rigLabel"));
  rig_label_->setWordWrap(true);
  lay->addWidget(rig_label_);
  grid_ = new QGridLayout;
  lay->addLayout(grid_);
  auto* domeRow = new QHBoxLayout;
  all_on_ = new QPushButton(this);
  all_on_->setObjectName(QStringLiteral("allOnButton"));
  all_off_ = new QPushButton(this);
  all_off_->setObjectName(QStringLiteral("allOffButton"));
  domeRow->addWidget(all_on_);
  domeRow->addWidget(all_off_);
  domeRow->addStretch(1);
  lay->addLayout(domeRow);
  connect(all_on_, &QPushButton::clicked, this, &DevicePanel::allOn);
  connect(all_off_, &QPushButton::clicked, this, &DevicePanel::allOff);
  hint_ = new QLabel(this);
  hint_->setWordWrap(true);
  hint_->setEnabled(false);
  lay->addWidget(hint_);
  error_label_ = new QLabel(this);
  error_label_->setObjectName(QStringLiteral("deviceError"));
  error_label_->setWordWrap(true);
  lay->addWidget(error_label_);
  lay->addStretch(1);
  lights_ = md::defaultDomeLayout();
  retranslate();
  updateButtons();
}

// The devices are closed and deleted in their thread, which then ends and deletes itself: the GUI
// thread does not wait for it.
DevicePanel::~DevicePanel() {
  if (dome_view_) dome_view_->removeEventFilter(this);
  host_->disconnect(this);
  DeviceHost* host = host_;
  host->cancelAutofocus();
  QMetaObject::invokeMethod(host, [host] {
    if (host->deferDeletion()) return;
    delete host;
    QThread::currentThread()->quit();
  }, Qt::QueuedConnection);
}

void DevicePanel::setRigFile(const QString& path) {
  const bool same = path == rig_file_ && requested_;
  rig_file_ = path;
  if (released_ || !active_) return;  // a capture has the rig; reopen() loads this one
  if (same) return;                   // that rig is loaded or loading already
  requested_ = true;
  loaded_ = false;
  ++pending_loads_;
  const QString p = path;
  DeviceHost* host = host_;
  QMetaObject::invokeMethod(host, [host, p] { host->load(p); }, Qt::QueuedConnection);
}

void DevicePanel::releaseDevices() {
  released_ = true;
  requested_ = false;
  DeviceHost* host = host_;
  QMetaObject::invokeMethod(host, [host] { host->release(); }, Qt::QueuedConnection);
}

void DevicePanel::reopen() {
  released_ = false;
  setRigFile(rig_file_);
}

void DevicePanel::allOn() {
  if (released_) return;
  DeviceHost* host = host_;
  QMetaObject::invokeMethod(host, [host] { host->allOn(); }, Qt::QueuedConnection);
}

void DevicePanel::allOff() {
  if (released_) return;
  DeviceHost* host = host_;
  QMetaObject::invokeMethod(host, [host] { host->allOff(); }, Qt::QueuedConnection);
}

void DevicePanel::showLed(int index) {
  if (released_) return;
  DeviceHost* host = host_;
  QMetaObject::invokeMethod(host, [host, index] { host->showLed(index); }, Qt::QueuedConnection);
}

void DevicePanel::reconnect(DeviceKind kind) {
  if (released_) return;
  error_label_->clear();
  DeviceHost* host = host_;
  const int k = int(kind);
  QMetaObject::invokeMethod(host, [host, k] { host->reconnect(k); }, Qt::QueuedConnection);
}

DeviceState DevicePanel::state(DeviceKind kind) const {
  const auto it = rows_.find(int(kind));
  return it == rows_.end() ? DeviceState::Disconnected : it->value;
}

QString DevicePanel::lastMessage(DeviceKind kind) const {
  const auto it = rows_.find(int(kind));
  return it == rows_.end() ? QString() : it->text;
}

void DevicePanel::clearRows() {
  for (Row& r : rows_) {
    delete r.name;
    delete r.state;
    delete r.message;
    delete r.reconnect;
  }
  rows_.clear();
}

void DevicePanel::onRigLoaded(const QList<int>& kinds, const QStringList& names, const QStringList& descriptions,
                              const QString& error) {
  if (!error.isEmpty()) requested_ = false;  // the same rig may be asked for again
  clearRows();
  levels_.clear();
  pending_loads_ = std::max(0, pending_loads_ - 1);
  loaded_ = pending_loads_ == 0;  // a later load is still on its way: these devices are about to go
  error_label_->setText(error);
  rig_label_->setText(tr("Rig: %1").arg(rig_file_.isEmpty() ? tr("simulated (default)") : rig_file_));
  for (int i = 0; i < kinds.size(); ++i) {
    Row r;
    r.name = new QLabel(QStringLiteral("<b>%1</b>").arg(names[i].toHtmlEscaped()), this);
    r.name->setToolTip(descriptions[i]);
    r.state = new QLabel(this);
    r.state->setObjectName(QStringLiteral("state_%1").arg(QLatin1String(md::dev::deviceKindName(DeviceKind(kinds[i])))));
    r.message = new QLabel(this);
    r.message->setWordWrap(true);
    r.reconnect = new QPushButton(tr("Reconnect"), this);
    r.reconnect->setObjectName(QStringLiteral("reconnect_%1").arg(QLatin1String(md::dev::deviceKindName(DeviceKind(kinds[i])))));
    const DeviceKind kind = DeviceKind(kinds[i]);
    connect(r.reconnect, &QPushButton::clicked, this, [this, kind] { reconnect(kind); });
    grid_->addWidget(r.name, i, 0);
    grid_->addWidget(r.state, i, 1);
    grid_->addWidget(r.reconnect, i, 2);
    grid_->addWidget(r.message, i, 3);
    rows_.insert(kinds[i], r);
  }
  updateButtons();
  emit rigLoaded();
}

void DevicePanel::onDeviceState(int kind, int state, const QString& message) {
  auto it = rows_.find(kind);
  if (it == rows_.end()) return;
  it->value = DeviceState(state);
  if (!message.isEmpty() || DeviceState(state) == DeviceState::Idle) it->text = message;
  updateButtons();
  emit stateChanged(DeviceKind(kind), DeviceState(state));
}

void DevicePanel::onDomeLevels(const QVector<quint16>& levels) {
  levels_ = levels;
  if (dome_view_ && !dome_view_busy_ && levels.size() == dome_view_->lightCount()) {
    std::vector<float> v(size_t(levels.size()));
    for (int i = 0; i < levels.size(); ++i) v[size_t(i)] = float(levels[i]) / float(md::dev::kDomeLevelMax);
    dome_view_->setLevels(v);
  }
  emit domeLevelsChanged();
}

QString DevicePanel::stateText(DeviceState s) const {
  switch (s) {
    case DeviceState::Disconnected: return tr("disconnected");
    case DeviceState::Idle: return tr("idle");
    case DeviceState::Busy: return tr("busy");
    case DeviceState::Error: return tr("error");
  }
  return {};
}

void DevicePanel::updateButtons() {
  for (Row& r : rows_) {
    r.state->setText(stateText(r.value));
    r.message->setText(r.text);
    r.reconnect->setEnabled(!released_);
  }
  const bool dome = !released_ && rows_.contains(int(DeviceKind::LightDome)) &&
                    (state(DeviceKind::LightDome) == DeviceState::Idle || state(DeviceKind::LightDome) == DeviceState::Busy);
  all_on_->setEnabled(dome);
  all_off_->setEnabled(dome);
}

void DevicePanel::retranslate() {
  all_on_->setText(tr("All on"));
  all_off_->setText(tr("All off"));
  hint_->setText(tr("Click an LED in the Dome view to light it alone."));
  for (Row& r : rows_) r.reconnect->setText(tr("Reconnect"));
  if (!loaded_) rig_label_->setText(tr("Rig: %1").arg(rig_file_.isEmpty() ? tr("simulated (default)") : rig_file_));
  updateButtons();
}

void DevicePanel::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QWidget::changeEvent(e);
}

void DevicePanel::setDomeView(md::widgets::DomeView* view) {
  if (dome_view_) dome_view_->removeEventFilter(this);
  dome_view_ = view;
  if (dome_view_) dome_view_->installEventFilter(this);
}

// As DomeView::setRig draws them: directional lights on the hemisphere of the reference distance.
void DevicePanel::setRig(const md::Rig& rig) {
  lights_ = rig.lights;
  if (rig.light_model == md::LightModel::Directional) {
    const double radius = rig.reference_distance_mm > 0 ? rig.reference_distance_mm : 40.0;
    for (auto& l : lights_) l.position_mm = l.direction.normalized() * radius;
  }
}

void DevicePanel::activate() {
  if (active_) return;
  active_ = true;
  setRigFile(rig_file_);
}

void DevicePanel::showEvent(QShowEvent* e) {
  QWidget::showEvent(e);
  activate();
}

QPoint DevicePanel::ledPosition(int index) const {
  if (!dome_view_ || index < 0 || index >= int(lights_.size()) || index >= dome_view_->lightCount()) return {-1, -1};
  vtkRenderer* ren = dome_view_->renderer();
  if (!ren || !ren->GetRenderWindow()) return {-1, -1};
  const Eigen::Vector3d& p = lights_[size_t(index)].position_mm;
  ren->SetWorldPoint(p.x(), p.y(), p.z(), 1.0);
  ren->WorldToDisplay();
  const double* d = ren->GetDisplayPoint();
  const int* size = ren->GetRenderWindow()->GetSize();
  const double dpr = dome_view_->devicePixelRatioF();
  return {int(std::lround(d[0] / dpr)), int(std::lround((size[1] - d[1]) / dpr))};
}

int DevicePanel::ledAt(const QPoint& pos) const {
  int best = -1;
  double bestD = 12.0 * 12.0;
  const int n = std::min(int(lights_.size()), dome_view_ ? dome_view_->lightCount() : 0);
  for (int i = 0; i < n; ++i) {
    const QPoint q = ledPosition(i);
    if (q.x() < 0) continue;
    const double dx = q.x() - pos.x(), dy = q.y() - pos.y();
    if (dx * dx + dy * dy < bestD) {
      bestD = dx * dx + dy * dy;
      best = i;
    }
  }
  return best;
}

// A click (press and release without a drag) on the Dome view lights the LED under it alone; the
// view still gets every event (the drag rotates it).
bool DevicePanel::eventFilter(QObject* watched, QEvent* event) {
  if (watched == dome_view_) {
    if (event->type() == QEvent::MouseButtonPress) {
      auto* m = static_cast<QMouseEvent*>(event);
      pressed_ = m->button() == Qt::LeftButton;
      press_pos_ = m->position().toPoint();
    } else if (event->type() == QEvent::MouseButtonRelease && pressed_) {
      auto* m = static_cast<QMouseEvent*>(event);
      pressed_ = false;
      if (m->button() == Qt::LeftButton && (m->position().toPoint() - press_pos_).manhattanLength() <= 4 && !released_) {
        const int led = ledAt(m->position().toPoint());
        if (led >= 0) showLed(led);
      }
    }
  }
  return QWidget::eventFilter(watched, event);
}

}  // namespace md::studio
