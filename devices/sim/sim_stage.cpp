#include "devices/sim/sim_stage.hpp"

#include <cmath>
#include <cstdint>

#include "core/util/error.hpp"

namespace md::dev {

namespace {
std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
double unit(std::uint64_t h) { return (static_cast<double>(h >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
int idx(Axis a) { return static_cast<int>(a); }
}  // namespace

void SimStageOptions::check() const {
  if (!(z_max_um > z_min_um)) throw md::InputError("simulated stage", "z_max_um", "must be above z_min_um");
  if (!(speed_um_s > 0)) throw md::InputError("simulated stage", "speed_um_s", "must be positive");
  if (settle_ms < 0 || command_latency_ms < 0) throw md::InputError("simulated stage", "settle_ms", "must be >= 0");
  if (xy) {
    if (!(x_max_um > x_min_um)) throw md::InputError("simulated stage", "x_max_um", "must be above x_min_um");
    if (!(y_max_um > y_min_um)) throw md::InputError("simulated stage", "y_max_um", "must be above y_min_um");
    if (!(xy_speed_um_s > 0)) throw md::InputError("simulated stage", "xy_speed_um_s", "must be positive");
    if (!(xy_settle_ms >= 0)) throw md::InputError("simulated stage", "xy_settle_ms", "must be >= 0");
    if (!(xy_error_um >= 0 && xy_error_um <= 1000)) throw md::InputError("simulated stage", "xy_error_um", "must be 0..1000 um");
    if (x_min_um > 0 || x_max_um < 0 || y_min_um > 0 || y_max_um < 0)
      throw md::InputError("simulated stage", "x_min_um", "the XY travel must contain 0 (home)");
    if (std::isfinite(x_start_um) && (x_start_um < x_min_um || x_start_um > x_max_um))
      throw md::InputError("simulated stage", "x_start_um", "must lie inside the X travel");
    if (std::isfinite(y_start_um) && (y_start_um < y_min_um || y_start_um > y_max_um))
      throw md::InputError("simulated stage", "y_start_um", "must lie inside the Y travel");
  }
  if (fail_moves < 0 || silent_after_moves < 0) throw md::InputError("simulated stage", "fail_moves", "must be >= 0");
}

SimStage::SimStage(QString name, std::shared_ptr<SimWorld> world, SimStageOptions options, QObject* parent)
    : Stage(std::move(name), parent), world_(std::move(world)), o_(options) {
  o_.check();
  setLimits(Axis::Z, {o_.z_min_um, o_.z_max_um});
  if (o_.xy) {
    setLimits(Axis::X, {o_.x_min_um, o_.x_max_um});
    setLimits(Axis::Y, {o_.y_min_um, o_.y_max_um});
    const double x0 = std::isfinite(o_.x_start_um) ? o_.x_start_um : 0.5 * (o_.x_min_um + o_.x_max_um);
    const double y0 = std::isfinite(o_.y_start_um) ? o_.y_start_um : 0.5 * (o_.y_min_um + o_.y_max_um);
    world_->setXY(x0, y0);
    reportPosition(Axis::X, x0);
    reportPosition(Axis::Y, y0);
  }
  for (auto& m : motion_) {
    m.timer = new QTimer(this);
    m.timer->setSingleShot(true);
  }
  for (Axis a : {Axis::X, Axis::Y, Axis::Z})
    connect(motion_[idx(a)].timer, &QTimer::timeout, this, [this, a] { motionEnded(a); });
  auto prop = [this](const char* n, double v, double lo, double hi, const char* d) {
    Property p;
    p.name = n;
    p.unit = "um/s";
    p.value = v;
    p.minimum = lo;
    p.maximum = hi;
    p.description = d;
    publishProperty(p);
  };
  prop("speed_um_s", o_.speed_um_s, 1.0, 100000.0, "travel speed (Z)");
  if (o_.xy) prop("xy_speed_um_s", o_.xy_speed_um_s, 1.0, 100000.0, "travel speed (X and Y)");
}

QList<Axis> SimStage::axes() const {
  if (o_.xy) return {Axis::X, Axis::Y, Axis::Z};
  return {Axis::Z};
}

double SimStage::positioningError(Axis a, double target_um) const {
  if (a == Axis::Z || !(o_.xy_error_um > 0)) return 0.0;
  // Box-Muller from two hashes of (seed, axis, target to the nanometre).
  const std::uint64_t h = splitmix(splitmix(o_.xy_seed ^ (0x5eedull + static_cast<std::uint64_t>(idx(a)))) ^
                                   static_cast<std::uint64_t>(std::llround(target_um * 1e3)));
  const double u1 = unit(splitmix(h)), u2 = unit(splitmix(h ^ 0xabcdefull));
  return o_.xy_error_um * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

double SimStage::lastXYError(Axis a) const { return a == Axis::Z ? 0.0 : xy_error_[idx(a)]; }

double SimStage::truePosition(Axis a) const {
  if (a == Axis::Z) return world_->z_um();
  const auto [x, y] = world_->xy_um();
  return a == Axis::X ? x : y;
}

bool SimStage::anyMoving() const {
  for (const auto& m : motion_)
    if (m.timer->isActive()) return true;
  return false;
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
  bool any = false;
  for (Axis a : {Axis::X, Axis::Y, Axis::Z}) {
    Motion& m = motion_[idx(a)];
    if (!m.timer->isActive()) continue;
    any = true;
    m.timer->stop();
    if (a == Axis::Z) {
      const double z = world_->z_um();
      world_->setZ(z);
      reportPosition(Axis::Z, z);
    } else {
      // An XY motion stopped part-way: the world keeps the settled position it had (the camera's
      // window moves when a move settles), and the stage reports it.
      reportPosition(a, truePosition(a) - xy_error_[idx(a)]);
    }
    if (!m.home) fail(m.request, QString("move %1").arg(axisName(a)), DeviceError::Kind::Rejected, "stopped");
    m.request = 0;
  }
  if (home_pending_ > 0) {
    fail(home_request_, "home", DeviceError::Kind::Rejected, "stopped");
    home_pending_ = 0;
    home_request_ = 0;
  }
  if (any) setState(DeviceState::Idle);
}

void SimStage::applyProperty(quint64 request, const QString& name, const QVariant& value) {
  if (name == "speed_um_s" || (o_.xy && name == "xy_speed_um_s")) {
    (name == "speed_um_s" ? o_.speed_um_s : o_.xy_speed_um_s) = value.toDouble();
    publishValue(name, value.toDouble());
    completePropertySet(request, name);
    return;
  }
  fail(request, "set " + name, DeviceError::Kind::NotSupported, "no such property");
}

void SimStage::startMove(quint64 request, Axis axis, double target_um, bool home) {
  const QString op = home ? QString("home") : QString("move %1").arg(axisName(axis));
  Motion& m = motion_[idx(axis)];
  if (m.timer->isActive()) {
    fail(request, op, DeviceError::Kind::Rejected, "the stage is still moving");
    return;
  }
  const double scale = world_->timeScale();
  const bool z = axis == Axis::Z;
  const double speed = z ? o_.speed_um_s : o_.xy_speed_um_s;
  const double settle_s = (z ? o_.settle_ms : o_.xy_settle_ms) / 1000.0;
  const double from = z ? world_->z_um() : position_um(axis);
  const double dur_s = (std::abs(target_um - from) / speed + settle_s) * scale;
  if (z) world_->startZMotion(from, target_um, dur_s - settle_s * scale);
  m.request = request;
  m.home = home;
  m.target = target_um;
  m.true_pos = target_um + positioningError(axis, target_um);
  setState(DeviceState::Busy);
  m.timer->start(static_cast<int>(std::ceil((dur_s * 1000.0) + o_.command_latency_ms * scale)));
}

void SimStage::motionEnded(Axis a) {
  Motion& m = motion_[idx(a)];
  const quint64 r = m.request;
  m.request = 0;
  if (a == Axis::Z) {
    world_->setZ(m.target);
  } else {
    xy_error_[idx(a)] = m.true_pos - m.target;
    auto [x, y] = world_->xy_um();
    (a == Axis::X ? x : y) = m.true_pos;
    world_->setXY(x, y);
  }
  if (!anyMoving()) setState(DeviceState::Idle);
  if (m.home) {
    reportPosition(a, m.target);
    if (--home_pending_ == 0) {
      const quint64 hr = home_request_;
      home_request_ = 0;
      finishHome(hr);
    }
  } else {
    finishMove(r, a, m.target);
  }
}

void SimStage::applyMove(quint64 request, Axis axis, double value_um, bool relative) {
  const QString op = QString("move %1").arg(axisName(axis));
  if (silent()) return;  // a stage that stopped answering: no answer at all
  ++moves_;
  const double target = relative ? position_um(axis) + value_um : value_um;
  if (!limits(axis).contains(target)) {
    fail(request, op, DeviceError::Kind::InvalidArgument, QString("target %1 um is outside the travel").arg(target));
    return;
  }
  if (failed_moves_ < o_.fail_moves) {
    ++failed_moves_;
    QTimer::singleShot(0, this, [this, request, op] {
      fail(request, op, DeviceError::Kind::Hardware, "motor stalled (simulated fault)");
    });
    return;
  }
  startMove(request, axis, target, false);
}

void SimStage::applyHome(quint64 request) {
  if (silent()) return;
  if (failed_moves_ < o_.fail_moves) {
    ++failed_moves_;
    QTimer::singleShot(0, this, [this, request] {
      fail(request, "home", DeviceError::Kind::Hardware, "motor stalled (simulated fault)");
    });
    return;
  }
  if (home_pending_ > 0 || anyMoving()) {
    fail(request, "home", DeviceError::Kind::Rejected, "the stage is still moving");
    return;
  }
  home_request_ = request;
  home_pending_ = static_cast<int>(axes().size());
  for (Axis a : axes()) {
    startMove(request, a, 0.0, true);
  }
}

void SimStage::applyReadPosition(quint64 request) {
  if (silent()) return;
  QTimer::singleShot(static_cast<int>(o_.command_latency_ms * world_->timeScale()), this, [this, request] {
    reportPosition(Axis::Z, world_->z_um());
    finishRead(request);
  });
}

}  // namespace md::dev
