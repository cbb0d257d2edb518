#pragma once
// A camera: single grabs and streams of frames, with exposure, gain, pixel format, trigger mode and
// frame rate as standard properties. Drivers: "aravis" (GenICam GigE Vision / USB3 Vision,
// devices/camera/) and "sim" (devices/sim/).
#include <QList>

#include "devices/api/device.hpp"
#include "devices/api/frame.hpp"

namespace md::dev {

enum class TriggerMode { FreeRun, Software };  // FreeRun = TriggerMode Off; Software = TriggerSource Software
const char* triggerModeName(TriggerMode m);    // "free_run", "software"
std::optional<TriggerMode> parseTriggerMode(const QString& s);

struct StreamOptions {
  int buffer_count = 8;            // buffers in the pool the camera fills (>= 2)
  int frame_timeout_ms = 2000;     // no frame for this long while streaming -> error(Timeout)
  int max_frames = 0;              // stop after this many frames; 0 = until stopStream()
  // Throws md::InputError naming the field.
  void check() const;
};

struct StreamStatistics {
  quint64 completed = 0;   // frames delivered through frameReady
  quint64 failed = 0;      // buffers the camera/stack reported incomplete, aborted or corrupt
  quint64 underruns = 0;   // frames lost because no buffer was free
  quint64 timeouts = 0;    // frame timeouts
  quint64 missing_ids = 0; // gaps in the camera's frame ids (frames never seen by the host)
  quint64 stale = 0;       // frames exposed before the acquisition started (the previous settings), dropped
  double frame_rate_hz = 0.0;  // measured over the stream
};

// One node of the camera's feature tree (GenICam for Aravis), flattened depth-first.
struct FeatureNode {
  QString name;        // "ExposureTimeAbs"
  QString type;        // "Category", "Integer", "Float", "Enumeration", "Boolean", "String", "Command", ...
  QString value;       // as text; empty for categories and commands
  QString access;      // "RO", "RW", "WO", "NA"
  QString description;
  int depth = 0;       // 0 = root category
};

class Camera : public Device {
  Q_OBJECT
public:
  // Standard property names every camera driver publishes (plus any of its own).
  static constexpr const char* kExposure = "exposure_us";       // double, us
  static constexpr const char* kGain = "gain";                  // double, unit in Property::unit
  static constexpr const char* kPixelFormat = "pixel_format";   // QString, a PixelFormat name
  static constexpr const char* kTriggerMode = "trigger_mode";   // QString, "free_run" | "software"
  static constexpr const char* kFrameRate = "frame_rate_hz";    // double, Hz (free-run rate)
  static constexpr const char* kAcquisitionMode = "acquisition_mode";  // "Continuous", "SingleFrame", ...
  static constexpr const char* kWidth = "width";                // qlonglong, read-only
  static constexpr const char* kHeight = "height";              // qlonglong, read-only
  static constexpr const char* kReadout = "readout_us";         // double, read-only (if known)

  using Device::Device;
  DeviceKind kind() const override { return DeviceKind::Camera; }

  // One frame (async): frameReady(frame with frame.request == id) or error(). In software trigger
  // mode the driver sends the trigger itself. Fails with Rejected while a stream runs.
  virtual quint64 grab(int timeout_ms = 2000) = 0;
  // Starts streaming (async): streamStarted(), then frameReady() per frame; error() on a timeout or
  // when the camera goes away (the stream then stops: streamStopped()).
  virtual quint64 startStream(const StreamOptions& options = {}) = 0;
  // Stops (async): streamStopped(statistics) once the acquisition has ended.
  virtual void stopStream() = 0;
  // In software trigger mode, asks the camera for one frame of the running stream.
  virtual void trigger() = 0;
  virtual bool isStreaming() const = 0;
  // Statistics of the current or last stream (thread-safe).
  virtual StreamStatistics statistics() const = 0;
  // The feature tree for diagnostics (async): featureTreeReady(request, nodes) or error().
  virtual quint64 requestFeatureTree() = 0;

  // Convenience setters over setDeviceProperty (async, same answers).
  quint64 setExposure_us(double us) { return setDeviceProperty(kExposure, us); }
  quint64 setGain(double g) { return setDeviceProperty(kGain, g); }
  quint64 setPixelFormat(PixelFormat f) { return setDeviceProperty(kPixelFormat, QString(pixelFormatName(f))); }
  quint64 setTriggerMode(TriggerMode m) { return setDeviceProperty(kTriggerMode, QString(triggerModeName(m))); }
  quint64 setFrameRate_hz(double hz) { return setDeviceProperty(kFrameRate, hz); }
  double exposure_us() const { return propertyValue(kExposure, 0.0).toDouble(); }
  double gain() const { return propertyValue(kGain, 0.0).toDouble(); }
  std::optional<PixelFormat> pixelFormat() const;

signals:
  void frameReady(const md::dev::Frame& frame);
  void streamStarted(quint64 request);
  void streamStopped(const md::dev::StreamStatistics& statistics);
  void featureTreeReady(quint64 request, const QList<md::dev::FeatureNode>& nodes);
};

}  // namespace md::dev

Q_DECLARE_METATYPE(md::dev::TriggerMode)
Q_DECLARE_METATYPE(md::dev::StreamStatistics)
Q_DECLARE_METATYPE(md::dev::FeatureNode)
