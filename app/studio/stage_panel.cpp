#include "app/studio/stage_panel.hpp"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QMetaObject>
#include <QPainter>
#include <QPainterPath>
#include <QPushButton>
#include <QShowEvent>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <limits>

#include "app/studio/device_panel.hpp"
#include "devices/focus/focus_control.hpp"

namespace md::studio {

using md::dev::DeviceKind;
using md::dev::DeviceState;

// The focus measure against Z: the measured points, the best one marked.
class FocusCurve : public QWidget {
public:
  explicit FocusCurve(QWidget* parent) : QWidget(parent) {
    setObjectName(QStringLiteral("focusCurve"));
    setMinimumHeight(90);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
  }
  void setPoints(const QList<QPointF>& points, double marker_z) {
    points_ = points;
    marker_z_ = marker_z;
    update();
  }
  QSize sizeHint() const override { return {260, 100}; }

protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    const QRectF r = QRectF(rect()).adjusted(6, 6, -6, -16);
    p.fillRect(rect(), palette().base());
    p.setPen(palette().color(QPalette::Mid));
    p.drawRect(r);
    if (points_.isEmpty()) return;
    double z0 = points_[0].x(), z1 = z0, m0 = points_[0].y(), m1 = m0;
    for (const QPointF& q : points_) {
      z0 = std::min(z0, q.x()), z1 = std::max(z1, q.x());
      m0 = std::min(m0, q.y()), m1 = std::max(m1, q.y());
    }
    if (std::isfinite(marker_z_)) z0 = std::min(z0, marker_z_), z1 = std::max(z1, marker_z_);
    if (z1 - z0 < 1e-9) z0 -= 1, z1 += 1;
    if (m1 - m0 < 1e-12 * std::max(1.0, std::abs(m1))) m0 = 0;
    if (m1 <= m0) m1 = m0 + 1;
    auto map = [&](const QPointF& q) {
      return QPointF(r.left() + (q.x() - z0) / (z1 - z0) * r.width(), r.bottom() - (q.y() - m0) / (m1 - m0) * r.height());
    };
    if (std::isfinite(marker_z_)) {
      p.setPen(QPen(QColor(220, 120, 0), 1.5, Qt::DashLine));
      const double x = map({marker_z_, m0}).x();
      p.drawLine(QPointF(x, r.top()), QPointF(x, r.bottom()));
    }
    QList<QPointF> sorted = points_;
    std::sort(sorted.begin(), sorted.end(), [](const QPointF& a, const QPointF& b) { return a.x() < b.x(); });
    QPainterPath path;
    for (int i = 0; i < sorted.size(); ++i) {
      if (i == 0) path.moveTo(map(sorted[i]));
      else path.lineTo(map(sorted[i]));
    }
    p.setPen(QPen(palette().color(QPalette::Highlight), 1.0));
    p.drawPath(path);
    p.setBrush(palette().color(QPalette::Highlight));
    for (const QPointF& q : points_) p.drawEllipse(map(q), 2.5, 2.5);
    p.setPen(palette().color(QPalette::Text));
    QFont f = font();
    f.setPointSizeF(f.pointSizeF() * 0.85);
    p.setFont(f);
    const QRectF axis(r.left(), r.bottom() + 1, r.width(), 14);
    p.drawText(axis, Qt::AlignLeft | Qt::AlignVCenter, QStringLiteral("%1 µm").arg(z0, 0, 'f', 0));
    p.drawText(axis, Qt::AlignRight | Qt::AlignVCenter, QStringLiteral("%1 µm").arg(z1, 0, 'f', 0));
  }

private:
  QList<QPointF> points_;
  double marker_z_ = std::numeric_limits<double>::quiet_NaN();
};

namespace {

const double kJogSteps[] = {-100, -10, -1, 1, 10, 100};

QString um(double v, int decimals = 1) { return QStringLiteral("%1 µm").arg(v, 0, 'f', decimals); }

}  // namespace

StagePanel::StagePanel(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("stagePanel"));
  setFocusPolicy(Qt::StrongFocus);
  auto* lay = new QVBoxLayout(this);

  position_box_ = new QGroupBox(this);
  auto* pos = new QGridLayout(position_box_);
  position_label_ = new QLabel(position_box_);
  position_label_->setObjectName(QStringLiteral("stagePosition"));
  QFont big = position_label_->font();
  big.setPointSizeF(big.pointSizeF() * 1.6);
  big.setBold(true);
  position_label_->setFont(big);
  position_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  state_label_ = new QLabel(position_box_);
  state_label_->setObjectName(QStringLiteral("stageState"));
  limits_label_ = new QLabel(position_box_);
  limits_label_->setObjectName(QStringLiteral("stageLimits"));
  pos->addWidget(position_label_, 0, 0, 1, 2);
  pos->addWidget(state_label_, 1, 0);
  pos->addWidget(limits_label_, 1, 1, Qt::AlignRight);
  lay->addWidget(position_box_);

  move_box_ = new QGroupBox(this);
  auto* mv = new QVBoxLayout(move_box_);
  auto* jogs = new QHBoxLayout;
  jogs->setSpacing(2);
  for (double s : kJogSteps) {
    auto* b = new QPushButton(s < 0 ? QStringLiteral("−%1").arg(-s) : QStringLiteral("+%1").arg(s), move_box_);
    b->setObjectName(QStringLiteral("jog%1%2").arg(s < 0 ? QStringLiteral("Minus") : QStringLiteral("Plus")).arg(std::abs(s)));
    b->setMinimumWidth(36);
    b->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    connect(b, &QPushButton::clicked, this, [this, s] { jog(s); });
    jogs->addWidget(b);
    jog_buttons_ << b;
  }
  mv->addLayout(jogs);
  auto* go = new QGridLayout;
  go_label_ = new QLabel(move_box_);
  go_spin_ = new QDoubleSpinBox(move_box_);
  go_spin_->setObjectName(QStringLiteral("goToSpin"));
  go_spin_->setRange(-1e6, 1e6);  // the stage refuses targets beyond its travel, with its reason
  go_spin_->setDecimals(1);
  go_spin_->setSuffix(QStringLiteral(" µm"));
  go_spin_->setKeyboardTracking(false);
  go_spin_->installEventFilter(this);
  go_button_ = new QPushButton(move_box_);
  go_button_->setObjectName(QStringLiteral("goToButton"));
  connect(go_button_, &QPushButton::clicked, this, [this] { goTo(go_spin_->value()); });
  connect(go_spin_, &QDoubleSpinBox::editingFinished, this, [this] {
    if (go_spin_->hasFocus()) goTo(go_spin_->value());
  });
  home_button_ = new QPushButton(move_box_);
  home_button_->setObjectName(QStringLiteral("homeButton"));
  connect(home_button_, &QPushButton::clicked, this, &StagePanel::home);
  stop_button_ = new QPushButton(move_box_);
  stop_button_->setObjectName(QStringLiteral("stopButton"));
  connect(stop_button_, &QPushButton::clicked, this, &StagePanel::stop);
  speed_label_ = new QLabel(move_box_);
  speed_spin_ = new QDoubleSpinBox(move_box_);
  speed_spin_->setObjectName(QStringLiteral("speedSpin"));
  speed_spin_->setDecimals(0);
  speed_spin_->setRange(1, 100000);
  speed_spin_->setSuffix(QStringLiteral(" µm/s"));
  speed_spin_->setKeyboardTracking(false);
  speed_spin_->installEventFilter(this);
  connect(speed_spin_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
    if (!updating_) setSpeed(v);
  });
  go->addWidget(go_label_, 0, 0);
  go->addWidget(go_spin_, 0, 1);
  go->addWidget(go_button_, 0, 2);
  go->addWidget(home_button_, 0, 3);
  go->addWidget(speed_label_, 1, 0);
  go->addWidget(speed_spin_, 1, 1);
  go->addWidget(stop_button_, 1, 2, 1, 2);
  go->setColumnStretch(1, 1);
  mv->addLayout(go);
  keys_hint_ = new QLabel(move_box_);
  keys_hint_->setWordWrap(true);
  keys_hint_->setEnabled(false);
  mv->addWidget(keys_hint_);
  lay->addWidget(move_box_);

  focus_box_ = new QGroupBox(this);
  auto* fl = new QVBoxLayout(focus_box_);
  focus_label_ = new QLabel(focus_box_);
  focus_label_->setObjectName(QStringLiteral("focusValue"));
  focus_label_->setWordWrap(true);
  fl->addWidget(focus_label_);
  curve_ = new FocusCurve(focus_box_);
  fl->addWidget(curve_);
  auto* fb = new QHBoxLayout;
  measure_button_ = new QPushButton(focus_box_);
  measure_button_->setObjectName(QStringLiteral("measureFocusButton"));
  connect(measure_button_, &QPushButton::clicked, this, &StagePanel::measureFocus);
  measure_after_move_ = new QCheckBox(focus_box_);
  measure_after_move_->setObjectName(QStringLiteral("measureAfterMove"));
  measure_after_move_->setChecked(true);
  connect(measure_after_move_, &QCheckBox::toggled, this, &StagePanel::setMeasureAfterMove);
  fb->addWidget(measure_button_);
  fb->addWidget(measure_after_move_, 1);
  fl->addLayout(fb);
  auto* ab = new QHBoxLayout;
  autofocus_button_ = new QPushButton(focus_box_);
  autofocus_button_->setObjectName(QStringLiteral("autofocusButton"));
  connect(autofocus_button_, &QPushButton::clicked, this, [this] { startAutofocus(); });
  cancel_autofocus_button_ = new QPushButton(focus_box_);
  cancel_autofocus_button_->setObjectName(QStringLiteral("cancelAutofocusButton"));
  connect(cancel_autofocus_button_, &QPushButton::clicked, this, &StagePanel::cancelAutofocus);
  ab->addWidget(autofocus_button_);
  ab->addWidget(cancel_autofocus_button_);
  ab->addStretch(1);
  fl->addLayout(ab);
  autofocus_label_ = new QLabel(focus_box_);
  autofocus_label_->setObjectName(QStringLiteral("autofocusStatus"));
  autofocus_label_->setWordWrap(true);
  fl->addWidget(autofocus_label_);
  lay->addWidget(focus_box_);

  error_label_ = new QLabel(this);
  error_label_->setObjectName(QStringLiteral("stageError"));
  error_label_->setWordWrap(true);
  error_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  lay->addWidget(error_label_);
  lay->addStretch(1);

  retranslate();
  updateControls();
}

StagePanel::~StagePanel() = default;

template <class F>
void StagePanel::post(F&& f) {
  if (!device_panel_ || device_panel_->isReleased()) return;
  DeviceHost* host = device_panel_->host();
  QMetaObject::invokeMethod(host, [host, f = std::forward<F>(f)] { f(host); }, Qt::QueuedConnection);
}

void StagePanel::setDevicePanel(DevicePanel* panel) {
  if (device_panel_) {
    device_panel_->disconnect(this);
    device_panel_->host()->disconnect(this);
  }
  device_panel_ = panel;
  has_info_ = false;
  if (!panel) {
    updateControls();
    return;
  }
  DeviceHost* host = panel->host();
  connect(host, &DeviceHost::stageInfo, this, &StagePanel::onStageInfo);
  connect(host, &DeviceHost::stagePosition, this, &StagePanel::onPosition);
  connect(host, &DeviceHost::stageMoving, this, &StagePanel::onMoving);
  connect(host, &DeviceHost::stageFailed, this, &StagePanel::onFailed);
  connect(host, &DeviceHost::stageStopped, this, &StagePanel::onStopped);
  connect(host, &DeviceHost::stageSpeed, this, [this](double v) {
    has_speed_ = true;
    speed_um_s_ = v;
    updateLabels();
  });
  connect(host, &DeviceHost::focusMeasured, this, &StagePanel::onFocus);
  connect(host, &DeviceHost::focusFailed, this, [this](const QString& m) {
    focus_label_->setText(tr("Focus: %1").arg(m));
  });
  connect(host, &DeviceHost::autofocusStarted, this, [this] {
    autofocusing_ = true;
    autofocus_frames_ = 0;
    history_.clear();
    curve_->setPoints({}, std::numeric_limits<double>::quiet_NaN());
    updateControls();
    updateLabels();
  });
  connect(host, &DeviceHost::autofocusProgress, this, &StagePanel::onAutofocusProgress);
  connect(host, &DeviceHost::autofocusFinished, this, &StagePanel::onAutofocusFinished);
  connect(panel, &DevicePanel::rigLoaded, this, &StagePanel::onRigLoaded);
  connect(panel, &DevicePanel::stateChanged, this, [this](DeviceKind, DeviceState) { updateControls(); });
  connect(panel, &DevicePanel::released, this, [this] {
    moving_ = false;
    autofocusing_ = false;
    note_ = tr("The devices are in use by the capture.");
    updateControls();
    updateLabels();
  });
  post([on = measure_after_move_->isChecked()](DeviceHost* h) {
    h->setMeasureAfterMove(on);
    h->reportStage();
  });
  updateControls();
}

void StagePanel::activate() {
  if (device_panel_) device_panel_->activate();
}

void StagePanel::showEvent(QShowEvent* e) {
  QWidget::showEvent(e);
  activate();
}

bool StagePanel::hasStage() const { return device_panel_ && device_panel_->hasDevice(DeviceKind::Stage); }

bool StagePanel::ready() const {
  if (!hasStage() || device_panel_->isReleased()) return false;
  const DeviceState s = device_panel_->state(DeviceKind::Stage);
  return s == DeviceState::Idle || s == DeviceState::Busy;
}

double StagePanel::keyStep_um(Qt::KeyboardModifiers m) {
  if (m & Qt::ControlModifier) return 100.0;
  if (m & Qt::ShiftModifier) return 10.0;
  return 1.0;
}

void StagePanel::jog(double delta_um) {
  if (autofocusing_) return;
  setError({});
  post([delta_um](DeviceHost* h) { h->stageMoveRelative(delta_um); });
}

void StagePanel::goTo(double z_um) {
  if (autofocusing_) return;
  setError({});
  post([z_um](DeviceHost* h) { h->stageMoveAbsolute(z_um); });
}

void StagePanel::home() {
  if (autofocusing_) return;
  setError({});
  post([](DeviceHost* h) { h->stageHome(); });
}

void StagePanel::stop() {
  if (device_panel_ && autofocusing_) device_panel_->host()->cancelAutofocus();
  post([](DeviceHost* h) { h->stageStop(); });
}

void StagePanel::setSpeed(double um_s) {
  post([um_s](DeviceHost* h) { h->stageSetSpeed(um_s); });
}

void StagePanel::measureFocus() {
  post([](DeviceHost* h) { h->measureFocus(); });
}

void StagePanel::setMeasureAfterMove(bool on) {
  if (measure_after_move_->isChecked() != on) measure_after_move_->setChecked(on);  // toggled() comes back here
  else post([on](DeviceHost* h) { h->setMeasureAfterMove(on); });
}

bool StagePanel::startAutofocus() {
  if (autofocusing_) {
    setError(tr("Autofocus is already running."));
    return false;
  }
  if (!ready() || !device_panel_->hasDevice(DeviceKind::Camera) || device_panel_->state(DeviceKind::Camera) == DeviceState::Disconnected) {
    setError(tr("Autofocus needs the rig's camera and stage connected (Devices panel)."));
    return false;
  }
  if (moving_) {
    setError(tr("The stage is still moving."));
    return false;
  }
  setError({});
  autofocusing_ = true;
  autofocus_frames_ = 0;
  autofocus_ = {};
  updateControls();
  updateLabels();
  post([](DeviceHost* h) { h->autofocus(kAutofocusRange_um, kAutofocusMaxFrames); });
  return true;
}

void StagePanel::cancelAutofocus() {
  if (!autofocusing_ || !device_panel_) return;
  device_panel_->host()->cancelAutofocus();
  post([](DeviceHost* h) { h->stageStop(); });
}

void StagePanel::onRigLoaded() {
  has_info_ = false;
  has_speed_ = false;
  moving_ = false;
  autofocusing_ = false;
  note_.clear();
  updateControls();
  updateLabels();
}

void StagePanel::onStageInfo(double min_um, double max_um, double position_um, bool has_speed, double speed_um_s, double speed_min,
                             double speed_max) {
  has_info_ = true;
  limits_ = {min_um, max_um};
  position_um_ = position_um;
  has_speed_ = has_speed;
  note_.clear();
  updating_ = true;
  if (has_speed) {
    speed_spin_->setRange(std::isfinite(speed_min) ? speed_min : 0.1, std::isfinite(speed_max) ? speed_max : 1e6);
    speed_um_s_ = speed_um_s;
  }
  go_spin_->setValue(position_um);
  updating_ = false;
  updateControls();
  updateLabels();
  emit positionChanged(position_um_);
}

void StagePanel::onPosition(double z_um) {
  has_info_ = true;
  position_um_ = z_um;
  updateLabels();
  emit positionChanged(z_um);
}

void StagePanel::onMoving(bool moving) {
  moving_ = moving;
  updateControls();
  updateLabels();
  emit movingChanged(moving);
}

void StagePanel::onFailed(const QString& message) { setError(message); }

void StagePanel::onStopped(double z_um) {
  position_um_ = z_um;
  setError({});
  error_label_->setText(tr("Stopped at %1.").arg(um(z_um)));
  updateLabels();
}

void StagePanel::onFocus(double z_um, double value, const QString& measure) {
  focus_measure_name_ = measure;
  history_ << QPointF(std::isfinite(z_um) ? z_um : position_um_, value);
  while (history_.size() > kFocusHistoryLength) history_.removeFirst();
  curve_->setPoints(history_, autofocus_.ok ? autofocus_.z_um : std::numeric_limits<double>::quiet_NaN());
  updateLabels();
}

void StagePanel::onAutofocusProgress(int frames, double z_um) {
  autofocus_frames_ = frames;
  position_um_ = z_um;
  updateLabels();
}

void StagePanel::onAutofocusFinished(bool ok, bool cancelled, double z_um, int frames, double dof_um, double wall_s,
                                     const QList<QPointF>& samples, const QString& message) {
  autofocusing_ = false;
  autofocus_.finished = true;
  autofocus_.ok = ok;
  autofocus_.cancelled = cancelled;
  autofocus_.z_um = z_um;
  autofocus_.frames = frames;
  autofocus_.depth_of_field_um = dof_um;
  autofocus_.wall_s = wall_s;
  autofocus_.message = message;
  if (std::isfinite(z_um)) position_um_ = z_um;
  if (!samples.isEmpty()) {
    history_ = samples;
    focus_measure_name_ = QLatin1String(md::focus::measureName(md::focus::kDefaultMeasure));
  }
  curve_->setPoints(history_, ok ? z_um : std::numeric_limits<double>::quiet_NaN());
  if (!ok && !cancelled) setError(message);
  updateControls();
  updateLabels();
  emit autofocusFinished(ok);
}

void StagePanel::setError(const QString& message) {
  error_ = message;
  error_label_->setText(message.isEmpty() ? QString() : tr("Error: %1").arg(message));
}

QString StagePanel::statusText() const {
  if (!device_panel_) return tr("no Device panel");
  if (device_panel_->isReleased()) return tr("in use by the capture");
  if (!device_panel_->isLoaded()) return tr("not connected");
  if (!hasStage()) return tr("the rig has no stage");
  if (autofocusing_) return tr("autofocus");
  if (moving_) return tr("moving");
  switch (device_panel_->state(DeviceKind::Stage)) {
    case DeviceState::Disconnected: return tr("disconnected");
    case DeviceState::Idle: return tr("idle");
    case DeviceState::Busy: return tr("busy");
    case DeviceState::Error: return tr("error");
  }
  return {};
}

void StagePanel::updateControls() {
  const bool r = ready() && has_info_;
  const bool free = r && !autofocusing_;
  for (QPushButton* b : jog_buttons_) b->setEnabled(free);
  go_spin_->setEnabled(free);
  go_button_->setEnabled(free && !moving_);
  home_button_->setEnabled(free && !moving_);
  stop_button_->setEnabled(r && (moving_ || autofocusing_));
  speed_spin_->setEnabled(r && has_speed_);
  speed_label_->setVisible(!has_info_ || has_speed_);
  speed_spin_->setVisible(!has_info_ || has_speed_);
  measure_button_->setEnabled(free && !moving_ && device_panel_->hasDevice(DeviceKind::Camera));
  measure_after_move_->setEnabled(r);
  autofocus_button_->setEnabled(free && !moving_ && device_panel_->hasDevice(DeviceKind::Camera));
  cancel_autofocus_button_->setEnabled(autofocusing_);
  state_label_->setText(statusText());
}

void StagePanel::updateLabels() {
  position_label_->setText(has_info_ ? tr("Z = %1").arg(um(position_um_, 2)) : tr("Z = —"));
  limits_label_->setText(has_info_ ? tr("Limits %1 … %2").arg(um(limits_.min_um, 0), um(limits_.max_um, 0)) : QString());
  state_label_->setText(statusText());
  if (has_speed_ && !speed_spin_->hasFocus()) {
    updating_ = true;
    speed_spin_->setValue(speed_um_s_);
    updating_ = false;
  }
  if (!note_.isEmpty()) error_label_->setText(note_);
  if (history_.isEmpty())
    focus_label_->setText(tr("Focus: not measured yet (a frame is grabbed and measured in the devices thread)."));
  else
    focus_label_->setText(tr("Focus (%1, whole frame): %2 at Z = %3")
                              .arg(focus_measure_name_, QString::number(history_.last().y(), 'g', 4), um(history_.last().x())));
  if (autofocusing_)
    autofocus_label_->setText(tr("Autofocus: frame %1 of at most %2, Z = %3").arg(autofocus_frames_).arg(kAutofocusMaxFrames).arg(um(position_um_)));
  else if (!autofocus_.finished)
    autofocus_label_->setText(tr("Autofocus searches ±%1 around Z with at most %2 frames and leaves the stage at the focus.")
                                  .arg(um(kAutofocusRange_um, 0))
                                  .arg(kAutofocusMaxFrames));
  else if (autofocus_.ok)
    autofocus_label_->setText(tr("Best focus at Z = %1 after %2 frames (%3 s; depth of field %4); the stage is there.")
                                  .arg(um(autofocus_.z_um, 2))
                                  .arg(autofocus_.frames)
                                  .arg(autofocus_.wall_s, 0, 'f', 1)
                                  .arg(um(autofocus_.depth_of_field_um, 0)));
  else if (autofocus_.cancelled)
    autofocus_label_->setText(tr("Autofocus cancelled after %1 frames, at Z = %2.").arg(autofocus_.frames).arg(um(autofocus_.z_um)));
  else
    autofocus_label_->setText(tr("Autofocus failed: %1").arg(autofocus_.message));
}

void StagePanel::keyPressEvent(QKeyEvent* e) {
  if (e->key() == Qt::Key_PageUp || e->key() == Qt::Key_PageDown) {
    jog((e->key() == Qt::Key_PageUp ? 1.0 : -1.0) * keyStep_um(e->modifiers()));
    e->accept();
    return;
  }
  QWidget::keyPressEvent(e);
}

// Page Up / Page Down jog the stage in the spin boxes too (instead of stepping their values).
bool StagePanel::eventFilter(QObject* watched, QEvent* event) {
  if ((watched == go_spin_ || watched == speed_spin_) && event->type() == QEvent::KeyPress) {
    auto* k = static_cast<QKeyEvent*>(event);
    if (k->key() == Qt::Key_PageUp || k->key() == Qt::Key_PageDown) {
      keyPressEvent(k);
      return true;
    }
  }
  return QWidget::eventFilter(watched, event);
}

void StagePanel::retranslate() {
  position_box_->setTitle(tr("Position"));
  move_box_->setTitle(tr("Move"));
  for (QPushButton* b : jog_buttons_) b->setToolTip(tr("Jog by %1").arg(b->text() + QStringLiteral(" µm")));
  go_label_->setText(tr("Go to"));
  go_button_->setText(tr("Go"));
  home_button_->setText(tr("Home"));
  stop_button_->setText(tr("Stop"));
  speed_label_->setText(tr("Speed"));
  keys_hint_->setText(tr("Page Up / Page Down: ±1 µm; with Shift ±10 µm, with Ctrl ±100 µm."));
  focus_box_->setTitle(tr("Focus"));
  measure_button_->setText(tr("Measure"));
  measure_after_move_->setText(tr("after each move"));
  autofocus_button_->setText(tr("Autofocus"));
  cancel_autofocus_button_->setText(tr("Cancel"));
  updateControls();
  updateLabels();
}

void StagePanel::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QWidget::changeEvent(e);
}

}  // namespace md::studio
