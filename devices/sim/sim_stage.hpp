#pragma once
// The simulated Z stage: constant speed plus a settle time (like a small motorised focus stage), the
// position interpolated during the move and shared with the simulated camera (defocus).
#include <QTimer>
#include <memory>

#include "devices/api/stage.hpp"
#include "devices/sim/sim_world.hpp"

namespace md::dev {

struct SimStageOptions {
  double z_min_um = -2000.0, z_max_um = 2000.0;
  double speed_um_s = 2000.0;
  double settle_ms = 20.0;
  double command_latency_ms = 2.0;
  // Fault injection (tests and demos): the first this many moves fail ("motor stalled"). 0 = none.
  int fail_moves = 0;
  void check() const;
};

class SimStage : public Stage {
  Q_OBJECT
public:
  SimStage(QString name, std::shared_ptr<SimWorld> world, SimStageOptions options = {}, QObject* parent = nullptr);
  QString driver() const override { return "sim"; }
  QString description() const override { return "simulated Z stage"; }
  QList<Axis> axes() const override { return {Axis::Z}; }
  quint64 open() override;
  void close() override;
  void stop() override;

protected:
  void applyProperty(quint64 request, const QString& name, const QVariant& value) override;
  void applyMove(quint64 request, Axis axis, double value_um, bool relative) override;
  void applyHome(quint64 request) override;
  void applyReadPosition(quint64 request) override;

private:
  void moveTo(quint64 request, double target_um, bool home);
  std::shared_ptr<SimWorld> world_;
  SimStageOptions o_;
  QTimer motion_;
  quint64 motion_request_ = 0;
  bool motion_home_ = false;
  double motion_target_ = 0.0;
  bool open_ = false;
  int failed_moves_ = 0;
};

}  // namespace md::dev
