#pragma once
// The simulated dome: 374 LEDs at 12 bits, with the latency of the real one (the serial transfer of
// the levels at `baud` plus a latch time), confirming each pattern only once it is "on the LEDs"
// (written into the SimWorld the simulated camera renders from).
#include <QElapsedTimer>
#include <memory>

#include "devices/api/light_dome.hpp"
#include "devices/sim/sim_world.hpp"

namespace md::dev {

struct SimDomeOptions {
  int baud = 115200;        // the real dome's serial link (docs/dome-protocol.md)
  double latch_ms = 0.5;    // TLC5940 shift-out and latch
  double open_ms = 50.0;    // "handshake"
  // Fault injection (tests and demos): requests number nak_after + 1 .. nak_after + nak_count are
  // answered with a NAK (a Protocol error), as a corrupted frame would be. 0 = none.
  int nak_after = 0;
  int nak_count = 0;
};

class SimDome : public LightDome {
  Q_OBJECT
public:
  SimDome(QString name, std::shared_ptr<SimWorld> world, SimDomeOptions options = {}, QObject* parent = nullptr);
  QString driver() const override { return "sim"; }
  QString description() const override { return "simulated 374-LED dome"; }
  quint64 open() override;
  void close() override;
  // Seconds one full pattern takes to reach the LEDs.
  double patternLatency_s() const;

protected:
  void applyProperty(quint64 request, const QString& name, const QVariant& value) override;
  void applyLevels(quint64 request, const LedLevels& levels) override;
  void applyLed(quint64 request, int index, quint16 level) override;
  void applyAll(quint64 request, quint16 level) override;

private:
  void schedule(quint64 request, double bytes, LedLevels latched);
  std::shared_ptr<SimWorld> world_;
  SimDomeOptions o_;
  QElapsedTimer clock_;
  double busy_until_s_ = 0.0;
  bool open_ = false;
  int requests_ = 0;
};

}  // namespace md::dev
