#pragma once
// The simulated camera: renders the simulated sample (core/sim physics through PhysicsScene) for
// the LED levels the simulated dome has latched, the exposure, the gain and the simulated stage's Z
// (defocus against the depth of field), with drift over time and sensor noise; with the timing of a
// real camera: each frame takes max(exposure + readout, 1 / frame rate) of wall time, in a worker
// thread (the GUI never waits on a render).
// Pixel formats: RGB12 (native: 16-bit containers, 0..4095 with the black level), BayerRG12
// (mosaiced like a colour sensor), Mono12 (Rec.709 luminance).
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "devices/api/camera.hpp"
#include "devices/sim/sim_world.hpp"

namespace md::dev {

struct SimCameraOptions {
  double exposure_us = 2000.0;
  double gain_db = 0.0;
  double frame_rate_hz = 30.0;   // free-run limit
  double readout_us = 8000.0;    // sensor readout after each exposure
  std::string pixel_format = "RGB12";
  double open_ms = 100.0;
  // Fault injection (tests and demos): after this many frames since it was opened the camera goes
  // away once, as if its cable were pulled (0 = never), and refuses to open for `offline_s` (scaled
  // by the world's time scale, at least 50 ms of wall time).
  int disconnect_after_frames = 0;
  double offline_s = 1.0;
  void check() const;
};

class SimCamera : public Camera {
  Q_OBJECT
public:
  SimCamera(QString name, std::shared_ptr<SimWorld> world, SimCameraOptions options = {}, QObject* parent = nullptr);
  ~SimCamera() override;

  QString driver() const override { return "sim"; }
  QString description() const override;
  quint64 open() override;
  void close() override;
  quint64 grab(int timeout_ms = 2000) override;
  quint64 startStream(const StreamOptions& options = {}) override;
  void stopStream() override;
  void trigger() override;
  bool isStreaming() const override { return streaming_.load(); }
  StreamStatistics statistics() const override;
  quint64 requestFeatureTree() override;

  const SimWorld& world() const { return *world_; }
  SimWorld& world() { return *world_; }

protected:
  void applyProperty(quint64 request, const QString& name, const QVariant& value) override;

private:
  void enqueue(std::function<void()> fn);
  void loop();
  // Exposes and reads out one frame (sleeping the real time); false if interrupted.
  bool produce(quint64 request, Frame* out, QString* why, DeviceError::Kind* kind = nullptr);
  bool unplugged() const;
  bool sleepFor(double seconds);  // interruptible by close/stop/quit
  void publishAll();

  std::shared_ptr<SimWorld> world_;
  SimCameraOptions o_;
  std::thread worker_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> queue_;
  bool quit_ = false;
  std::atomic<bool> open_{false}, streaming_{false}, stop_requested_{false};
  std::atomic<int> triggers_{0};
  StreamOptions sopt_;
  quint64 frame_id_ = 0, sequence_ = 0, stream_frames_ = 0;
  double stream_start_s_ = 0;
  mutable std::mutex stats_m_;
  StreamStatistics stats_;
  // Settings as seen by the worker (written in the worker).
  double exposure_us_, gain_db_, frame_rate_hz_;
  PixelFormat format_;
  TriggerMode trigger_ = TriggerMode::FreeRun;
  double last_frame_end_s_ = -1e9, last_frame_start_s_ = -1e9;
  quint64 frames_since_open_ = 0;
  bool unplugged_once_ = false;
  double offline_until_s_ = -1.0;
};

}  // namespace md::dev
