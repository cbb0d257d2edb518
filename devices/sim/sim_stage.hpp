#pragma once
// The simulated stage: Z (focus) and, unless turned off, X and Y (a motorised XY stage like a pair of
// 25 mm Zaber X-LSM, here with its home in the middle: -12.5 .. 12.5 mm, the mosaic plan's default
// travel). Each axis moves at its own constant speed plus a settle time and the axes
// move independently (a move of X while Y moves is fine; a second move of a moving axis is refused).
// Z is interpolated during its move and shared with the simulated camera (defocus). X and Y are the
// stage's position in the sample's frame (the point of the sample under the field centre, x right,
// y up in the image), shared with the world when the move has settled: the camera renders the
// sample's window there (an object larger than one field, PhysicsSceneOptions::object_px).
//
// Positioning error: an XY move ends at the target plus an error of about xy_error_um per axis (RMS),
// a seeded function of the target (the same target is reached at the same true position, as a lead
// screw's error map: a tile taken again after an interruption sees the same window). The stage reports
// the target, as an open-loop stage does; the true position is the world's (SimWorld::xy_um) and
// lastXYError() gives the error of the last move (tests, and the mosaic's ground truth).
#include <QTimer>
#include <array>
#include <limits>
#include <memory>

#include "devices/api/stage.hpp"
#include "devices/sim/sim_world.hpp"

namespace md::dev {

struct SimStageOptions {
  double z_min_um = -2000.0, z_max_um = 2000.0;
  double speed_um_s = 2000.0;      // Z
  double settle_ms = 20.0;         // Z
  double command_latency_ms = 2.0;
  bool xy = true;                  // false: a Z stage only
  double x_min_um = -12500.0, x_max_um = 12500.0;
  double y_min_um = -12500.0, y_max_um = 12500.0;
  double xy_speed_um_s = 20000.0;
  double xy_settle_ms = 20.0;
  double xy_error_um = 2.0;        // RMS positioning error per axis and move (0: exact)
  unsigned long long xy_seed = 1;
  // XY where the stage is when it is made (NaN: the middle of the travel).
  double x_start_um = std::numeric_limits<double>::quiet_NaN(), y_start_um = std::numeric_limits<double>::quiet_NaN();
  // Fault injection (tests and demos): the first `fail_moves` moves fail ("motor stalled"); after
  // `silent_after_moves` moves (0 = never) the stage stops answering: moves and reads get no answer.
  int fail_moves = 0;
  int silent_after_moves = 0;
  void check() const;
};

class SimStage : public Stage {
  Q_OBJECT
public:
  SimStage(QString name, std::shared_ptr<SimWorld> world, SimStageOptions options = {}, QObject* parent = nullptr);
  QString driver() const override { return "sim"; }
  QString description() const override { return o_.xy ? "simulated XYZ stage" : "simulated Z stage"; }
  QList<Axis> axes() const override;
  quint64 open() override;
  void close() override;
  void stop() override;

  // The error (true minus reported, um) of the last XY move of `a` (X or Y); 0 before any.
  double lastXYError(Axis a) const;
  // The positioning error this stage makes at a target (um), per axis: what a move there will give.
  double positioningError(Axis a, double target_um) const;
  int moves() const { return moves_; }

protected:
  void applyProperty(quint64 request, const QString& name, const QVariant& value) override;
  void applyMove(quint64 request, Axis axis, double value_um, bool relative) override;
  void applyHome(quint64 request) override;
  void applyReadPosition(quint64 request) override;

private:
  struct Motion {
    QTimer* timer = nullptr;
    quint64 request = 0;
    bool home = false;
    double target = 0.0;   // reported
    double true_pos = 0.0; // reached
  };
  void startMove(quint64 request, Axis axis, double target_um, bool home);
  void motionEnded(Axis axis);
  double truePosition(Axis a) const;
  bool anyMoving() const;
  bool silent() const { return o_.silent_after_moves > 0 && moves_ >= o_.silent_after_moves; }
  std::shared_ptr<SimWorld> world_;
  SimStageOptions o_;
  std::array<Motion, 3> motion_;
  quint64 home_request_ = 0;
  int home_pending_ = 0;
  double xy_error_[2] = {0.0, 0.0};
  bool open_ = false;
  int failed_moves_ = 0;
  int moves_ = 0;
};

}  // namespace md::dev
