#pragma once
// A GenICam camera (GigE Vision / USB3 Vision) through Aravis 0.8's GObject C API.
//
// All Aravis calls run on one worker thread per camera (Aravis objects are not thread-safe); the
// public methods queue commands and return at once, answers come back as signals (device.hpp).
// Features: ExposureTime (SFNC) or ExposureTimeAbs (older cameras, Aravis's fake camera), Gain (dB)
// or GainRaw, PixelFormat, AcquisitionMode, TriggerMode/TriggerSource=Software, AcquisitionFrameRate;
// a pool of buffers; streams with statistics; frame timeouts; frame-id gap and duplicate checks;
// reconnection when the camera comes back. See docs/devices.md.
#include <QString>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "devices/api/camera.hpp"

namespace md::dev {

struct AravisCameraOptions {
  std::string device_id;          // Aravis id, e.g. "Aravis-Fake-X" or "Basler-21234567"; required
  int width = 0, height = 0;      // region of interest; 0 = leave the camera's
  int offset_x = 0, offset_y = 0;
  std::string pixel_format;       // "" = leave the camera's
  double exposure_us = -1.0;      // < 0 = leave
  double gain = -1.0;             // < 0 = leave
  int buffer_count = 8;           // buffers in the pool for single grabs
  bool reconnect = true;          // retry opening after the camera went away
  int reconnect_interval_ms = 300;
  int packet_size = 0;            // GigE Vision packet size; 0 = Aravis's choice
  // Throws md::InputError naming the field.
  void check() const;
};

class AravisCamera : public Camera {
  Q_OBJECT
public:
  explicit AravisCamera(QString name, AravisCameraOptions options, QObject* parent = nullptr);
  ~AravisCamera() override;

  QString driver() const override { return "aravis"; }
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

  // Number of successful reconnections since construction (thread-safe).
  int reconnections() const { return reconnections_.load(); }

protected:
  void applyProperty(quint64 request, const QString& name, const QVariant& value) override;

private:
  struct Arv;  // Aravis objects and worker-only state
  void enqueue(std::function<void()> fn);
  void workerLoop();
  // Worker-thread operations.
  bool connectCamera(quint64 request, bool reconnecting);
  void releaseCamera();
  void publishAll();
  void doGrab(quint64 request, int timeout_ms);
  void doStartStream(quint64 request, StreamOptions options);
  void doStopStream(bool emit_stopped);
  void pollStream();
  void doProperty(quint64 request, const QString& name, const QVariant& value);
  void doFeatureTree(quint64 request);
  void lostCamera(const QString& operation, const QString& reason);
  bool ensureStream(QString* why);
  void flushStream();
  bool deliverBuffer(void* buffer, quint64 request, QString* why);
  // A buffer whose leader reached the host before the current acquisition started (counted in
  // the statistics' `stale`).
  bool isStale(void* buffer);

  AravisCameraOptions options_;
  std::unique_ptr<Arv> arv_;
  std::thread worker_;
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<std::function<void()>> queue_;
  bool quit_ = false;
  std::atomic<bool> streaming_{false};
  std::atomic<int> reconnections_{0};
  mutable std::mutex stats_mutex_;
  StreamStatistics stats_;
};

}  // namespace md::dev
