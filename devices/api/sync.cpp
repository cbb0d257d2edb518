#include "devices/api/sync.hpp"

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QThread>
#include <QTimer>
#include <cmath>
#include <optional>

namespace md::dev {

namespace {

// Collects the answer of one request: the first error with that request id (or with id 0 after the
// request started, for drivers that report spontaneous failures) ends the wait.
class Waiter {
public:
  explicit Waiter(Device& d) : dev_(d) {
    QObject::connect(&dev_, &Device::error, &ctx_, [this](const DeviceError& e) {
      if (request_ == 0 || e.request == request_ || e.request == 0) {
        if (!error_) error_ = e;
      }
    });
  }
  void setRequest(quint64 r) { request_ = r; }
  QObject* context() { return &ctx_; }
  void finish() { done_ = true; }
  // Waits; throws on error or timeout.
  void wait(const QString& operation, int timeout_ms) {
    const bool ok = waitUntil([this] { return done_ || error_.has_value(); }, timeout_ms);
    if (error_) throw DeviceFailure(*error_);
    if (!ok) {
      DeviceError e;
      e.device = dev_.name();
      e.operation = operation;
      e.kind = DeviceError::Kind::Timeout;
      e.request = request_;
      e.reason = QString("no answer within %1 ms").arg(timeout_ms);
      throw DeviceFailure(e);
    }
  }

private:
  Device& dev_;
  QObject ctx_;
  quint64 request_ = 0;
  bool done_ = false;
  std::optional<DeviceError> error_;
};

}  // namespace

bool waitUntil(const std::function<bool()>& done, int timeout_ms) {
  if (done()) return true;
  QElapsedTimer clock;
  clock.start();
  if (!QCoreApplication::instance()) {
    // No event loop to run (signals from devices need one): just poll.
    while (!done() && clock.elapsed() < timeout_ms) QThread::msleep(2);
    return done();
  }
  // Each event (a device's answer arrives as one) is followed by a look at done(), so an answer ends
  // the wait at once; the timer wakes the loop every 2 ms for conditions no event announces.
  QTimer poll;
  poll.setInterval(2);
  poll.start();
  while (!done() && clock.elapsed() < timeout_ms) QCoreApplication::processEvents(QEventLoop::WaitForMoreEvents);
  return done();
}

void openSync(Device& d, int timeout_ms) {
  if (d.isOpen()) return;
  Waiter w(d);
  QObject::connect(&d, &Device::opened, w.context(), [&w] { w.finish(); });
  w.setRequest(d.open());
  w.wait("open", timeout_ms);
}

void closeSync(Device& d, int timeout_ms) {
  if (d.state() == DeviceState::Disconnected) return;
  Waiter w(d);
  QObject::connect(&d, &Device::closed, w.context(), [&w] { w.finish(); });
  d.close();
  try {
    w.wait("close", timeout_ms);
  } catch (const DeviceFailure&) {
    if (d.state() != DeviceState::Disconnected) throw;
  }
}

QVariant setPropertySync(Device& d, const QString& name, const QVariant& value, int timeout_ms) {
  Waiter w(d);
  quint64 req = 0;
  QObject::connect(&d, &Device::propertySet, w.context(), [&](quint64 r, const QString&) {
    if (r == req) w.finish();
  });
  req = d.setDeviceProperty(name, value);
  w.setRequest(req);
  w.wait("set " + name, timeout_ms);
  return d.propertyValue(name);
}

Frame grabSync(Camera& c, int timeout_ms) {
  Waiter w(c);
  quint64 req = 0;
  Frame out;
  QObject::connect(&c, &Camera::frameReady, w.context(), [&](const Frame& f) {
    if (req != 0 && f.request == req) {
      out = f;
      w.finish();
    }
  });
  req = c.grab(timeout_ms);
  w.setRequest(req);
  w.wait("grab", timeout_ms + 1000);
  return out;
}

QList<FeatureNode> featureTreeSync(Camera& c, int timeout_ms) {
  Waiter w(c);
  quint64 req = 0;
  QList<FeatureNode> out;
  QObject::connect(&c, &Camera::featureTreeReady, w.context(), [&](quint64 r, const QList<FeatureNode>& n) {
    if (r == req) {
      out = n;
      w.finish();
    }
  });
  req = c.requestFeatureTree();
  w.setRequest(req);
  w.wait("feature tree", timeout_ms);
  return out;
}

namespace {
void waitPattern(LightDome& d, const QString& op, const std::function<quint64()>& start, int timeout_ms) {
  Waiter w(d);
  quint64 req = 0;
  QObject::connect(&d, &LightDome::patternApplied, w.context(), [&](quint64 r) {
    if (r == req) w.finish();
  });
  req = start();
  w.setRequest(req);
  w.wait(op, timeout_ms);
}

double waitMove(Stage& s, const QString& op, Axis axis, const std::function<quint64()>& start, int timeout_ms) {
  Waiter w(s);
  quint64 req = 0;
  double pos = std::nan("");
  QObject::connect(&s, &Stage::moveFinished, w.context(), [&](quint64 r, Axis, double p) {
    if (r == req) {
      pos = p;
      w.finish();
    }
  });
  req = start();
  w.setRequest(req);
  w.wait(op, timeout_ms);
  (void)axis;
  return pos;
}
}  // namespace

void setLevelsSync(LightDome& d, const LedLevels& levels, int timeout_ms) {
  waitPattern(d, "set levels", [&] { return d.setLevels(levels); }, timeout_ms);
}
void setLedSync(LightDome& d, int index, quint16 level, int timeout_ms) {
  waitPattern(d, "set led", [&] { return d.setLed(index, level); }, timeout_ms);
}
void allOffSync(LightDome& d, int timeout_ms) {
  waitPattern(d, "all off", [&] { return d.allOff(); }, timeout_ms);
}

double moveAbsoluteSync(Stage& s, Axis axis, double target_um, int timeout_ms) {
  return waitMove(s, QString("move %1").arg(axisName(axis)), axis,
                  [&] { return s.moveAbsolute(axis, target_um); }, timeout_ms);
}
double moveRelativeSync(Stage& s, Axis axis, double delta_um, int timeout_ms) {
  return waitMove(s, QString("move %1 by").arg(axisName(axis)), axis,
                  [&] { return s.moveRelative(axis, delta_um); }, timeout_ms);
}

void homeSync(Stage& s, int timeout_ms) {
  Waiter w(s);
  quint64 req = 0;
  QObject::connect(&s, &Stage::homed, w.context(), [&](quint64 r) {
    if (r == req) w.finish();
  });
  req = s.home();
  w.setRequest(req);
  w.wait("home", timeout_ms);
}

double readPositionSync(Stage& s, Axis axis, int timeout_ms) {
  Waiter w(s);
  quint64 req = 0;
  QObject::connect(&s, &Stage::positionRead, w.context(), [&](quint64 r) {
    if (r == req) w.finish();
  });
  req = s.requestPosition();
  w.setRequest(req);
  w.wait("read position", timeout_ms);
  return s.position_um(axis);
}

}  // namespace md::dev
