#include "devices/sim/sim_dome.hpp"

#include <QTimer>
#include <algorithm>
#include <cmath>

namespace md::dev {

SimDome::SimDome(QString name, std::shared_ptr<SimWorld> world, SimDomeOptions options, QObject* parent)
    : LightDome(std::move(name), kDomeLedCount, parent), world_(std::move(world)), o_(options) {
  clock_.start();
  auto ro = [](const char* n, QVariant v, const char* unit, const char* d) {
    Property p;
    p.name = n;
    p.value = std::move(v);
    p.unit = unit;
    p.read_only = true;
    p.description = d;
    return p;
  };
  publishProperty(ro(kFirmware, QString("sim-1.0"), "", "simulated firmware"));
  publishProperty(ro(kLedCount, static_cast<qlonglong>(ledCount()), "", "LEDs"));
  publishProperty(ro("baud", static_cast<qlonglong>(o_.baud), "baud", "simulated serial link"));
}

double SimDome::patternLatency_s() const { return (2.0 * ledCount() + 8.0) * 10.0 / o_.baud + o_.latch_ms / 1000.0; }

quint64 SimDome::open() {
  const quint64 req = nextRequest();
  QTimer::singleShot(static_cast<int>(o_.open_ms * world_->timeScale()), this, [this] {
    open_ = true;
    notifyOpened();
  });
  return req;
}

void SimDome::close() {
  open_ = false;
  world_->setLevels(std::vector<float>(static_cast<size_t>(ledCount()), 0.0f));
  notifyClosed();
}

void SimDome::applyProperty(quint64 request, const QString& name, const QVariant&) {
  fail(request, "set " + name, DeviceError::Kind::NotSupported, "the simulated dome has no writable properties");
}

void SimDome::schedule(quint64 request, double bytes, LedLevels latched) {
  ++requests_;
  if (o_.nak_count > 0 && requests_ > o_.nak_after && requests_ <= o_.nak_after + o_.nak_count) {
    QTimer::singleShot(0, this, [this, request] {
      fail(request, "set levels", DeviceError::Kind::Protocol, "the dome answered NAK (simulated: corrupted frame)");
    });
    return;
  }
  const double now = static_cast<double>(clock_.nsecsElapsed()) * 1e-9;
  const double start = std::max(now, busy_until_s_);
  const double done = start + (bytes * 10.0 / o_.baud + o_.latch_ms / 1000.0) * world_->timeScale();
  busy_until_s_ = done;
  setState(DeviceState::Busy);
  const int delay_ms = static_cast<int>(std::ceil((done - now) * 1000.0));
  QTimer::singleShot(delay_ms, this, [this, request, latched, done] {
    if (!open_) {
      fail(request, "set levels", DeviceError::Kind::Disconnected, "the dome was closed");
      return;
    }
    std::vector<float> norm(static_cast<size_t>(latched.size()));
    for (int i = 0; i < latched.size(); ++i) norm[static_cast<size_t>(i)] = static_cast<float>(latched[i]) / kDomeLevelMax;
    world_->setLevels(std::move(norm));
    confirmLevels(request, latched);
    const double now2 = static_cast<double>(clock_.nsecsElapsed()) * 1e-9;
    if (now2 + 1e-4 >= busy_until_s_ || done >= busy_until_s_) setState(DeviceState::Idle);
  });
}

void SimDome::applyLevels(quint64 request, const LedLevels& levels) { schedule(request, 2.0 * levels.size() + 8.0, levels); }

void SimDome::applyLed(quint64 request, int index, quint16 level) { schedule(request, 8.0, levelsWith(index, level)); }

void SimDome::applyAll(quint64 request, quint16 level) { schedule(request, 8.0, LedLevels(ledCount(), level)); }

}  // namespace md::dev
