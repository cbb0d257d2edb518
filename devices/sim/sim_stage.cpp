#include "devices/sim/sim_stage.hpp"

#include <cmath>

#include "core/util/error.hpp"

namespace md::dev {

void SimStageOptions::check() const {
  if (!(z_max_um > z_min_um)) throw md::InputError("simulated stage", "z_max_um", "must be above z_min_um");
  if (!(speed_um_s > 0)) throw md::InputError("simulated stage", "speed_um_s", "must be positive");
  if (settle_ms < 0 || command_latency_ms < 0) throw md::InputError("simulated stage", "settle_ms", "must be >= 0");
}

SimStage::SimStage(QString name, std::shared_ptr<SimWorld> world, SimStageOptions options, QObject* parent)
    : Stage(std::move(name), parent), world_(std::move(world)), o_(options) {
  o_.check();
  setLimits(Axis::Z, {o_.z_min_um, o_.z_max_um});
  motion_.setSingleShot(true);
  connect(&motion_, &QTimer::timeout, this, [this] {
    const quint64 r = motion_request_;
    world_->setZ(motion_target_);
    setState(DeviceState::Idle);
    if (motion_home_) finishHome(r);
    else finishMove(r, Axis::Z, motion_target_);
    motion_request_ = 0;
  });
  Property p;
  p.name = "speed_um_s";
  p.unit = "um/s";
  p.value = o_.speed_um_s;
  p.minimum = 1.0;
  p.maximum = 100000.0;
  p.description = "travel speed";
  publishProperty(p);
}

quint64 SimStage::open() {
  const quint64 req = nextRequest();
  QTimer::singleShot(static_cast<int>((o_.command_latency_ms + 10) * world_->timeScale()), this, [this] {
    open_ = true;
    reportPosition(Axis::Z, world_->z_um());
    notifyOpened();
  });
  return req;
}

void SimStage::close() {
  stop();
  open_ = false;
  notifyClosed();
}

void SimStage::stop() {
  if (!motion_.isActive()) return;
  motion_.stop();
  const double z = world_->z_um();
  world_->setZ(z);
  reportPosition(Axis::Z, z);
  fail(motion_request_, motion_home_ ? "home" : "move z", DeviceError::Kind::Rejected, "stopped");
  motion_request_ = 0;
  setState(DeviceState::Idle);
}

void SimStage::applyProperty(quint64 request, const QString& name, const QVariant& value) {
  if (name == "speed_um_s") {
    o_.speed_um_s = value.toDouble();
    publishValue(name, o_.speed_um_s);
    completePropertySet(request, name);
    return;
  }
  fail(request, "set " + name, DeviceError::Kind::NotSupported, "no such property");
}

void SimStage::moveTo(quint64 request, double target_um, bool home) {
  if (motion_.isActive()) {
    fail(request, home ? "home" : "move z", DeviceError::Kind::Rejected, "the stage is still moving");
    return;
  }
  if (failed_moves_ < o_.fail_moves) {
    ++failed_moves_;
    QTimer::singleShot(0, this, [this, request, home] {
      fail(request, home ? "home" : "move z", DeviceError::Kind::Hardware, "motor stalled (simulated fault)");
    });
    return;
  }
  const double scale = world_->timeScale();
  const double from = world_->z_um();
  const double dur_s = (std::abs(target_um - from) / o_.speed_um_s + o_.settle_ms / 1000.0) * scale;
  world_->startZMotion(from, target_um, dur_s - o_.settle_ms / 1000.0 * scale);
  motion_request_ = request;
  motion_home_ = home;
  motion_target_ = target_um;
  setState(DeviceState::Busy);
  motion_.start(static_cast<int>(std::ceil((dur_s * 1000.0) + o_.command_latency_ms * scale)));
}

void SimStage::applyMove(quint64 request, Axis, double value_um, bool relative) {
  const double target = relative ? world_->z_um() + value_um : value_um;
  if (!limits(Axis::Z).contains(target)) {
    fail(request, "move z", DeviceError::Kind::InvalidArgument, QString("target %1 um is outside the travel").arg(target));
    return;
  }
  moveTo(request, target, false);
}

void SimStage::applyHome(quint64 request) { moveTo(request, 0.0, true); }

void SimStage::applyReadPosition(quint64 request) {
  QTimer::singleShot(static_cast<int>(o_.command_latency_ms * world_->timeScale()), this, [this, request] {
    reportPosition(Axis::Z, world_->z_um());
    finishRead(request);
  });
}

}  // namespace md::dev
