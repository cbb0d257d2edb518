// GLib headers use "signals" as an identifier: include Aravis before any Qt header.
#include <arv.h>

#include "devices/camera/aravis_camera.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>
#include <set>

#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "devices/camera/aravis_discovery.hpp"

namespace md::dev {

namespace {

using Clock = std::chrono::steady_clock;

QString takeError(GError*& err) {
  QString m = err ? QString::fromUtf8(err->message) : QString("unknown Aravis error");
  g_clear_error(&err);
  return m;
}

struct PfMap {
  ArvPixelFormat arv;
  PixelFormat md;
};
constexpr PfMap kPfMap[] = {
    {ARV_PIXEL_FORMAT_MONO_8, PixelFormat::Mono8},         {ARV_PIXEL_FORMAT_MONO_12, PixelFormat::Mono12},
    {ARV_PIXEL_FORMAT_MONO_16, PixelFormat::Mono16},       {ARV_PIXEL_FORMAT_BAYER_RG_8, PixelFormat::BayerRG8},
    {ARV_PIXEL_FORMAT_BAYER_GR_8, PixelFormat::BayerGR8},  {ARV_PIXEL_FORMAT_BAYER_GB_8, PixelFormat::BayerGB8},
    {ARV_PIXEL_FORMAT_BAYER_BG_8, PixelFormat::BayerBG8},  {ARV_PIXEL_FORMAT_BAYER_RG_12, PixelFormat::BayerRG12},
    {ARV_PIXEL_FORMAT_BAYER_GR_12, PixelFormat::BayerGR12}, {ARV_PIXEL_FORMAT_BAYER_GB_12, PixelFormat::BayerGB12},
    {ARV_PIXEL_FORMAT_BAYER_BG_12, PixelFormat::BayerBG12}, {ARV_PIXEL_FORMAT_BAYER_RG_16, PixelFormat::BayerRG16},
    {ARV_PIXEL_FORMAT_BAYER_GR_16, PixelFormat::BayerGR16}, {ARV_PIXEL_FORMAT_BAYER_GB_16, PixelFormat::BayerGB16},
    {ARV_PIXEL_FORMAT_BAYER_BG_16, PixelFormat::BayerBG16}, {ARV_PIXEL_FORMAT_RGB_8_PACKED, PixelFormat::RGB8},
};
std::optional<PixelFormat> fromArv(ArvPixelFormat f) {
  for (const auto& m : kPfMap)
    if (m.arv == f) return m.md;
  return std::nullopt;
}

const char* bufferStatusName(ArvBufferStatus s) {
  switch (s) {
    case ARV_BUFFER_STATUS_SUCCESS: return "success";
    case ARV_BUFFER_STATUS_CLEARED: return "cleared";
    case ARV_BUFFER_STATUS_TIMEOUT: return "timeout before all packets arrived";
    case ARV_BUFFER_STATUS_MISSING_PACKETS: return "missing packets";
    case ARV_BUFFER_STATUS_WRONG_PACKET_ID: return "wrong packet id";
    case ARV_BUFFER_STATUS_SIZE_MISMATCH: return "image larger than the buffer";
    case ARV_BUFFER_STATUS_FILLING: return "still filling";
    case ARV_BUFFER_STATUS_ABORTED: return "aborted";
    default: return "unknown status";
  }
}

bool hasFeature(ArvDevice* d, const char* name) {
  ArvGcNode* n = arv_device_get_feature(d, name);
  if (!n || !ARV_IS_GC_FEATURE_NODE(n)) return false;
  GError* err = nullptr;
  const bool ok = arv_gc_feature_node_is_implemented(ARV_GC_FEATURE_NODE(n), &err);
  g_clear_error(&err);
  return ok;
}

}  // namespace

void AravisCameraOptions::check() const {
  if (device_id.empty()) throw md::InputError("aravis camera", "device_id", "is required");
  if (width < 0 || height < 0 || offset_x < 0 || offset_y < 0)
    throw md::InputError("aravis camera", "width/height/offset", "must be >= 0");
  if (!pixel_format.empty() && !parsePixelFormat(pixel_format))
    throw md::InputError("aravis camera", "pixel_format", "unsupported pixel format '" + pixel_format + "'");
  if (buffer_count < 2 || buffer_count > 1024) throw md::InputError("aravis camera", "buffer_count", "must be 2..1024");
  if (reconnect_interval_ms < 10) throw md::InputError("aravis camera", "reconnect_interval_ms", "must be >= 10");
}

struct AravisCamera::Arv {
  ArvCamera* camera = nullptr;
  ArvDevice* device = nullptr;  // owned by camera
  ArvStream* stream = nullptr;
  size_t payload = 0;
  int pool_size = 0;
  std::string exposure_feature;  // "ExposureTime" or "ExposureTimeAbs"
  std::string gain_feature;      // "Gain" or "GainRaw"
  bool gain_is_integer = false;
  bool has_frame_rate = false;
  bool software_trigger_supported = false;
  TriggerMode trigger = TriggerMode::FreeRun;
  double exposure_us = 0.0, gain = 0.0;
  std::string vendor, model, serial;

  // What the user asked for: re-applied after a reconnection.
  std::optional<double> want_exposure, want_gain, want_rate;
  std::optional<std::string> want_format, want_acq_mode;
  TriggerMode want_trigger = TriggerMode::FreeRun;
  bool want_open = false;
  bool reconnecting = false;
  Clock::time_point next_attempt{};

  // Host wall-clock time (ns, g_get_real_time) just before the current acquisition started. A
  // frame whose leader packet reached the host earlier (its system timestamp) was exposed with the
  // previous settings - one still in flight when the last acquisition stopped - and is dropped:
  // after an exposure change it would carry the old exposure under the new one's label.
  guint64 acquisition_start_ns = 0;

  // Stream state.
  StreamOptions sopt;
  quint64 stream_request = 0;
  Clock::time_point last_progress{};
  int pending_triggers = 0;
  quint64 stream_frames = 0;
  bool have_last_id = false;
  quint64 last_id = 0;
  guint64 base_completed = 0, base_failures = 0, base_underruns = 0;
  Clock::time_point stream_start{};
  quint64 sequence = 0;
};

AravisCamera::AravisCamera(QString name, AravisCameraOptions options, QObject* parent)
    : Camera(std::move(name), parent), options_(std::move(options)), arv_(std::make_unique<Arv>()) {
  options_.check();
  if (!options_.pixel_format.empty()) arv_->want_format = options_.pixel_format;
  if (options_.exposure_us >= 0) arv_->want_exposure = options_.exposure_us;
  if (options_.gain >= 0) arv_->want_gain = options_.gain;
  worker_ = std::thread([this] { workerLoop(); });
}

AravisCamera::~AravisCamera() {
  {
    std::lock_guard lock(queue_mutex_);
    quit_ = true;
  }
  queue_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

QString AravisCamera::description() const {
  return QString("Aravis camera %1").arg(QString::fromStdString(options_.device_id));
}

void AravisCamera::enqueue(std::function<void()> fn) {
  {
    std::lock_guard lock(queue_mutex_);
    queue_.push_back(std::move(fn));
  }
  queue_cv_.notify_all();
}

quint64 AravisCamera::open() {
  const quint64 req = nextRequest();
  enqueue([this, req] {
    arv_->want_open = true;
    if (arv_->camera) {
      notifyOpened();
      return;
    }
    setState(DeviceState::Busy);
    if (!connectCamera(req, false)) setState(DeviceState::Disconnected);
  });
  return req;
}

void AravisCamera::close() {
  enqueue([this] {
    arv_->want_open = false;
    arv_->reconnecting = false;
    if (streaming_) doStopStream(true);
    releaseCamera();
    notifyClosed();
  });
}

quint64 AravisCamera::grab(int timeout_ms) {
  const quint64 req = nextRequest();
  if (timeout_ms <= 0) {
    fail(req, "grab", DeviceError::Kind::InvalidArgument, "timeout_ms must be positive");
    return req;
  }
  enqueue([this, req, timeout_ms] { doGrab(req, timeout_ms); });
  return req;
}

quint64 AravisCamera::startStream(const StreamOptions& options) {
  const quint64 req = nextRequest();
  try {
    options.check();
  } catch (const md::Error& e) {
    fail(req, "start stream", DeviceError::Kind::InvalidArgument, QString::fromStdString(e.what()));
    return req;
  }
  enqueue([this, req, options] { doStartStream(req, options); });
  return req;
}

void AravisCamera::stopStream() {
  enqueue([this] {
    if (streaming_) doStopStream(true);
  });
}

void AravisCamera::trigger() {
  enqueue([this] {
    if (!arv_->camera || !streaming_) return;
    GError* err = nullptr;
    if (arv_->pending_triggers == 0) arv_->last_progress = Clock::now();
    arv_camera_software_trigger(arv_->camera, &err);
    if (err) fail(0, "trigger", DeviceError::Kind::Rejected, takeError(err));
    else arv_->pending_triggers++;
  });
}

StreamStatistics AravisCamera::statistics() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

quint64 AravisCamera::requestFeatureTree() {
  const quint64 req = nextRequest();
  enqueue([this, req] { doFeatureTree(req); });
  return req;
}

void AravisCamera::applyProperty(quint64 request, const QString& name, const QVariant& value) {
  enqueue([this, request, name, value] { doProperty(request, name, value); });
}

// ---------------------------------------------------------------- worker thread

void AravisCamera::workerLoop() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock lock(queue_mutex_);
      if (queue_.empty() && !quit_) {
        if (streaming_) {
          // poll below without waiting
        } else if (arv_->reconnecting) {
          queue_cv_.wait_until(lock, arv_->next_attempt, [this] { return quit_ || !queue_.empty(); });
        } else {
          queue_cv_.wait(lock, [this] { return quit_ || !queue_.empty(); });
        }
      }
      if (quit_) break;
      if (!queue_.empty()) {
        job = std::move(queue_.front());
        queue_.pop_front();
      }
    }
    if (job) {
      job();
      continue;
    }
    if (streaming_) {
      pollStream();
    } else if (arv_->reconnecting && Clock::now() >= arv_->next_attempt) {
      if (connectCamera(0, true)) {
        arv_->reconnecting = false;
        reconnections_++;
        md::log::info("devices", "camera " + name().toStdString() + " reconnected to " + options_.device_id);
      } else {
        arv_->next_attempt = Clock::now() + std::chrono::milliseconds(options_.reconnect_interval_ms);
      }
    }
  }
  if (streaming_) doStopStream(false);
  releaseCamera();
}

bool AravisCamera::connectCamera(quint64 request, bool reconnecting) {
  GError* err = nullptr;
  ArvCamera* cam = nullptr;
  {
    AravisGlobalLock lock;
    // A GigE Vision camera on the loopback interface can answer discovery through another
    // interface too; Aravis may then pick that interface for the stream and no packet arrives.
    // Open loopback cameras through the loopback interface explicitly.
    arv_update_device_list();
    std::string address;
    for (unsigned i = 0; i < arv_get_n_devices(); ++i)
      if (const char* id = arv_get_device_id(i); id && options_.device_id == id) {
        const char* proto = arv_get_device_protocol(i);
        const char* addr = arv_get_device_address(i);
        if (proto && std::string(proto) == "GigEVision" && addr) address = addr;
      }
    GInetAddress* dev_addr = address.empty() ? nullptr : g_inet_address_new_from_string(address.c_str());
    if (dev_addr && g_inet_address_get_is_loopback(dev_addr)) {
      GInetAddress* iface = g_inet_address_new_loopback(G_SOCKET_FAMILY_IPV4);
      ArvDevice* d = arv_gv_device_new(iface, dev_addr, &err);
      if (d) {
        cam = arv_camera_new_with_device(d, &err);
        g_object_unref(d);
      }
      g_object_unref(iface);
    } else {
      cam = arv_camera_new(options_.device_id.c_str(), &err);
    }
    if (dev_addr) g_object_unref(dev_addr);
  }
  if (!cam) {
    const QString why = takeError(err);
    if (!reconnecting)
      fail(request, "open", DeviceError::Kind::Disconnected,
           QString("camera '%1' not found or not answering (%2)").arg(QString::fromStdString(options_.device_id), why));
    return false;
  }
  Arv& a = *arv_;
  a.camera = cam;
  a.device = arv_camera_get_device(cam);

  auto setupFail = [&](const QString& what) {
    fail(request, "open", DeviceError::Kind::Rejected,
         QString("camera '%1': %2").arg(QString::fromStdString(options_.device_id), what));
    releaseCamera();
    return false;
  };

  if (arv_camera_is_gv_device(cam) && options_.packet_size > 0)
    arv_camera_gv_set_packet_size(cam, options_.packet_size, &err), g_clear_error(&err);

  // The camera may keep state from an earlier client (Aravis's fake camera does): stop any
  // acquisition and clear every trigger so a free-running grab cannot wait forever.
  arv_camera_stop_acquisition(cam, &err);
  g_clear_error(&err);
  arv_camera_clear_triggers(cam, &err);
  g_clear_error(&err);
  if (hasFeature(a.device, "TriggerMode")) {
    arv_device_set_string_feature_value(a.device, "TriggerMode", "Off", &err);
    g_clear_error(&err);
  }
  a.trigger = TriggerMode::FreeRun;

  a.exposure_feature = hasFeature(a.device, "ExposureTime") ? "ExposureTime"
                       : hasFeature(a.device, "ExposureTimeAbs") ? "ExposureTimeAbs" : "";
  if (hasFeature(a.device, "Gain")) {
    a.gain_feature = "Gain";
    a.gain_is_integer = false;
  } else if (hasFeature(a.device, "GainRaw")) {
    a.gain_feature = "GainRaw";
    a.gain_is_integer = true;
  } else {
    a.gain_feature.clear();
  }
  a.has_frame_rate = hasFeature(a.device, "AcquisitionFrameRate");
  a.software_trigger_supported = arv_camera_is_software_trigger_supported(cam, &err);
  g_clear_error(&err);
  auto dupStr = [&](const char* s) { return s ? std::string(s) : std::string(); };
  a.vendor = dupStr(arv_camera_get_vendor_name(cam, &err));
  g_clear_error(&err);
  a.model = dupStr(arv_camera_get_model_name(cam, &err));
  g_clear_error(&err);
  a.serial = dupStr(arv_camera_get_device_serial_number(cam, &err));
  g_clear_error(&err);

  if (options_.width > 0 && options_.height > 0) {
    arv_camera_set_region(cam, options_.offset_x, options_.offset_y, options_.width, options_.height, &err);
    if (err) return setupFail("cannot set the region of interest: " + takeError(err));
  }
  if (a.want_format) {
    arv_camera_set_pixel_format_from_string(cam, a.want_format->c_str(), &err);
    if (err) return setupFail(QString("cannot set PixelFormat %1: %2").arg(a.want_format->c_str(), takeError(err)));
  }
  if (a.want_acq_mode) {
    arv_device_set_string_feature_value(a.device, "AcquisitionMode", a.want_acq_mode->c_str(), &err);
    g_clear_error(&err);
  }
  if (a.want_exposure && !a.exposure_feature.empty()) {
    arv_device_set_float_feature_value(a.device, a.exposure_feature.c_str(), *a.want_exposure, &err);
    if (err) return setupFail("cannot set " + QString::fromStdString(a.exposure_feature) + ": " + takeError(err));
  }
  if (a.want_gain && !a.gain_feature.empty()) {
    if (a.gain_is_integer)
      arv_device_set_integer_feature_value(a.device, a.gain_feature.c_str(), std::llround(*a.want_gain), &err);
    else
      arv_device_set_float_feature_value(a.device, a.gain_feature.c_str(), *a.want_gain, &err);
    if (err) return setupFail("cannot set " + QString::fromStdString(a.gain_feature) + ": " + takeError(err));
  }
  if (a.want_rate && a.has_frame_rate) {
    arv_camera_set_frame_rate(cam, *a.want_rate, &err);
    g_clear_error(&err);
  }
  if (a.want_trigger == TriggerMode::Software && a.software_trigger_supported) {
    arv_camera_set_trigger(cam, "Software", &err);
    if (err) return setupFail("cannot set the software trigger: " + takeError(err));
    a.trigger = TriggerMode::Software;
  }
  publishAll();
  notifyOpened();
  return true;
}

void AravisCamera::releaseCamera() {
  Arv& a = *arv_;
  if (a.stream) {
    arv_stream_set_emit_signals(a.stream, FALSE);
    g_object_unref(a.stream);
    a.stream = nullptr;
  }
  a.payload = 0;
  a.pool_size = 0;
  if (a.camera) {
    g_object_unref(a.camera);
    a.camera = nullptr;
    a.device = nullptr;
  }
}

void AravisCamera::publishAll() {
  Arv& a = *arv_;
  GError* err = nullptr;
  auto ro = [](const char* name, QVariant v, const char* desc) {
    Property p;
    p.name = name;
    p.value = std::move(v);
    p.read_only = true;
    p.description = desc;
    return p;
  };
  publishProperty(ro("device_id", QString::fromStdString(options_.device_id), "Aravis device id"));
  publishProperty(ro("vendor", QString::fromStdString(a.vendor), "DeviceVendorName"));
  publishProperty(ro("model", QString::fromStdString(a.model), "DeviceModelName"));
  publishProperty(ro("serial", QString::fromStdString(a.serial), "DeviceSerialNumber"));

  if (!a.exposure_feature.empty()) {
    Property p;
    p.name = kExposure;
    p.unit = "us";
    double lo = 0, hi = 0;
    arv_device_get_float_feature_bounds(a.device, a.exposure_feature.c_str(), &lo, &hi, &err);
    g_clear_error(&err);
    a.exposure_us = arv_device_get_float_feature_value(a.device, a.exposure_feature.c_str(), &err);
    g_clear_error(&err);
    p.value = a.exposure_us;
    p.minimum = lo;
    p.maximum = hi;
    p.description = QString("GenICam %1").arg(a.exposure_feature.c_str());
    publishProperty(p);
  }
  if (!a.gain_feature.empty()) {
    Property p;
    p.name = kGain;
    p.unit = a.gain_is_integer ? "raw" : "dB";
    if (a.gain_is_integer) {
      gint64 lo = 0, hi = 0;
      arv_device_get_integer_feature_bounds(a.device, a.gain_feature.c_str(), &lo, &hi, &err);
      g_clear_error(&err);
      a.gain = static_cast<double>(arv_device_get_integer_feature_value(a.device, a.gain_feature.c_str(), &err));
      p.minimum = static_cast<double>(lo);
      p.maximum = static_cast<double>(hi);
    } else {
      double lo = 0, hi = 0;
      arv_device_get_float_feature_bounds(a.device, a.gain_feature.c_str(), &lo, &hi, &err);
      g_clear_error(&err);
      a.gain = arv_device_get_float_feature_value(a.device, a.gain_feature.c_str(), &err);
      p.minimum = lo;
      p.maximum = hi;
    }
    g_clear_error(&err);
    p.value = a.gain;
    p.description = QString("GenICam %1").arg(a.gain_feature.c_str());
    publishProperty(p);
  }
  {
    Property p;
    p.name = kPixelFormat;
    const char* cur = arv_camera_get_pixel_format_as_string(a.camera, &err);
    g_clear_error(&err);
    p.value = QString(cur ? cur : "");
    guint n = 0;
    const char** fmts = arv_camera_dup_available_pixel_formats_as_strings(a.camera, &n, &err);
    g_clear_error(&err);
    for (guint i = 0; fmts && i < n; ++i)
      if (fmts[i] && parsePixelFormat(fmts[i])) p.choices << fmts[i];
    g_free(fmts);
    p.description = "GenICam PixelFormat (those MicroDome decodes)";
    publishProperty(p);
  }
  {
    Property p;
    p.name = kTriggerMode;
    p.value = QString(triggerModeName(a.trigger));
    p.choices << "free_run";
    if (a.software_trigger_supported) p.choices << "software";
    p.description = "free_run: TriggerMode Off; software: TriggerSource Software";
    publishProperty(p);
  }
  if (hasFeature(a.device, "AcquisitionMode")) {
    Property p;
    p.name = kAcquisitionMode;
    const char* cur = arv_device_get_string_feature_value(a.device, "AcquisitionMode", &err);
    g_clear_error(&err);
    p.value = QString(cur ? cur : "");
    guint n = 0;
    const char** modes = arv_device_dup_available_enumeration_feature_values_as_strings(a.device, "AcquisitionMode", &n, &err);
    g_clear_error(&err);
    for (guint i = 0; modes && i < n; ++i) p.choices << modes[i];
    g_free(modes);
    p.description = "GenICam AcquisitionMode (single grabs start and stop the acquisition themselves)";
    publishProperty(p);
  }
  if (a.has_frame_rate) {
    Property p;
    p.name = kFrameRate;
    p.unit = "Hz";
    double lo = 0, hi = 0;
    arv_camera_get_frame_rate_bounds(a.camera, &lo, &hi, &err);
    g_clear_error(&err);
    p.value = arv_camera_get_frame_rate(a.camera, &err);
    g_clear_error(&err);
    p.minimum = lo;
    p.maximum = hi;
    p.description = "GenICam AcquisitionFrameRate";
    publishProperty(p);
  }
  gint x = 0, y = 0, w = 0, h = 0;
  arv_camera_get_region(a.camera, &x, &y, &w, &h, &err);
  g_clear_error(&err);
  Property pw = ro(kWidth, static_cast<qlonglong>(w), "image width (pixels)");
  Property ph = ro(kHeight, static_cast<qlonglong>(h), "image height (pixels)");
  pw.unit = ph.unit = "px";
  publishProperty(pw);
  publishProperty(ph);
}

bool AravisCamera::ensureStream(QString* why) {
  Arv& a = *arv_;
  GError* err = nullptr;
  const guint payload = arv_camera_get_payload(a.camera, &err);
  if (err) {
    *why = "cannot read the payload size: " + takeError(err);
    return false;
  }
  const int want_pool = streaming_ ? a.sopt.buffer_count : options_.buffer_count;
  if (a.stream && a.payload == payload && a.pool_size == want_pool) return true;
  if (a.stream) {
    g_object_unref(a.stream);
    a.stream = nullptr;
  }
  a.stream = arv_camera_create_stream(a.camera, nullptr, nullptr, &err);
  if (!a.stream) {
    *why = "cannot create the stream: " + takeError(err);
    return false;
  }
  if (ARV_IS_GV_STREAM(a.stream))
    g_object_set(a.stream, "packet-resend", ARV_GV_STREAM_PACKET_RESEND_ALWAYS, "socket-buffer",
                 ARV_GV_STREAM_SOCKET_BUFFER_AUTO, nullptr);
  for (int i = 0; i < want_pool; ++i) arv_stream_push_buffer(a.stream, arv_buffer_new_allocate(payload));
  a.payload = payload;
  a.pool_size = want_pool;
  return true;
}

void AravisCamera::flushStream() {
  Arv& a = *arv_;
  if (!a.stream) return;
  while (ArvBuffer* b = arv_stream_try_pop_buffer(a.stream)) arv_stream_push_buffer(a.stream, b);
}

bool AravisCamera::isStale(void* buffer_ptr) {
  auto* b = static_cast<ArvBuffer*>(buffer_ptr);
  if (arv_buffer_get_system_timestamp(b) >= arv_->acquisition_start_ns) return false;
  std::lock_guard lock(stats_mutex_);
  stats_.stale++;
  return true;
}

bool AravisCamera::deliverBuffer(void* buffer_ptr, quint64 request, QString* why) {
  auto* b = static_cast<ArvBuffer*>(buffer_ptr);
  Arv& a = *arv_;
  const ArvBufferStatus status = arv_buffer_get_status(b);
  if (status != ARV_BUFFER_STATUS_SUCCESS) {
    *why = QString("frame %1 arrived incomplete (%2)").arg(arv_buffer_get_frame_id(b)).arg(bufferStatusName(status));
    return false;
  }
  const auto fmt = fromArv(arv_buffer_get_image_pixel_format(b));
  if (!fmt) {
    *why = QString("frame %1 has pixel format 0x%2, which MicroDome does not decode")
               .arg(arv_buffer_get_frame_id(b))
               .arg(static_cast<unsigned>(arv_buffer_get_image_pixel_format(b)), 0, 16);
    return false;
  }
  const int w = arv_buffer_get_image_width(b), h = arv_buffer_get_image_height(b);
  size_t size = 0;
  const void* data = arv_buffer_get_image_data(b, &size);
  int type = CV_8UC1;
  if (*fmt == PixelFormat::RGB8) type = CV_8UC3;
  else if (pixelFormatBits(*fmt) > 8) type = CV_16UC1;
  const size_t need = static_cast<size_t>(w) * static_cast<size_t>(h) * CV_ELEM_SIZE(type);
  if (!data || w <= 0 || h <= 0 || size < need) {
    *why = QString("frame %1: %2 bytes for a %3x%4 %5 image").arg(arv_buffer_get_frame_id(b)).arg(size).arg(w).arg(h)
               .arg(pixelFormatName(*fmt));
    return false;
  }
  Frame f;
  f.camera = name();
  f.frame_id = arv_buffer_get_frame_id(b);
  f.request = request;
  f.sequence = ++a.sequence;
  f.timestamp_ns = static_cast<qint64>(arv_buffer_get_timestamp(b));
  f.system_timestamp_ns = static_cast<qint64>(arv_buffer_get_system_timestamp(b));
  f.format = *fmt;
  f.exposure_us = a.exposure_us;
  f.gain = a.gain;
  f.data = cv::Mat(h, w, type, const_cast<void*>(data)).clone();
  post([this, f] { emit frameReady(f); });
  return true;
}

void AravisCamera::doGrab(quint64 request, int timeout_ms) {
  Arv& a = *arv_;
  if (!a.camera) {
    fail(request, "grab", DeviceError::Kind::Disconnected,
         a.reconnecting ? "the camera went away; reconnecting" : "the camera is not open");
    return;
  }
  if (streaming_) {
    fail(request, "grab", DeviceError::Kind::Rejected, "a stream is running; stop it first");
    return;
  }
  QString why;
  if (!ensureStream(&why)) {
    fail(request, "grab", DeviceError::Kind::Hardware, why);
    return;
  }
  setState(DeviceState::Busy);
  flushStream();
  GError* err = nullptr;
  arv_camera_set_acquisition_mode(a.camera, ARV_ACQUISITION_MODE_CONTINUOUS, &err);
  g_clear_error(&err);
  a.acquisition_start_ns = static_cast<guint64>(g_get_real_time()) * 1000u;
  arv_camera_start_acquisition(a.camera, &err);
  if (err) {
    const QString m = takeError(err);
    lostCamera("grab", "cannot start the acquisition: " + m);
    return;
  }
  if (a.trigger == TriggerMode::Software) {
    arv_camera_software_trigger(a.camera, &err);
    if (err) fail(request, "grab", DeviceError::Kind::Rejected, "software trigger: " + takeError(err));
  }
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  bool got = false;
  QString last_failure;
  while (!got && Clock::now() < deadline) {
    ArvBuffer* b = arv_stream_timeout_pop_buffer(a.stream, 20000);
    if (!b) continue;
    if (isStale(b)) {
      arv_stream_push_buffer(a.stream, b);
      continue;
    }
    QString bad;
    if (deliverBuffer(b, request, &bad)) {
      got = true;
    } else {
      std::lock_guard lock(stats_mutex_);
      stats_.failed++;
      last_failure = bad;
    }
    arv_stream_push_buffer(a.stream, b);
  }
  arv_camera_stop_acquisition(a.camera, &err);
  const bool stop_failed = err != nullptr;
  g_clear_error(&err);
  flushStream();
  if (got) {
    setState(DeviceState::Idle);
    return;
  }
  // Is the camera still there? A register read answers in a few ms when it is.
  guint32 v = 0;
  const bool alive = !stop_failed && arv_device_read_register(a.device, 0x0, &v, &err);
  g_clear_error(&err);
  const QString reason = QString("no frame within %1 ms%2").arg(timeout_ms).arg(last_failure.isEmpty() ? "" : " (last: " + last_failure + ")");
  if (!alive) {
    fail(request, "grab", DeviceError::Kind::Timeout, reason + "; the camera does not answer");
    lostCamera("grab", "camera " + QString::fromStdString(options_.device_id) + " stopped answering");
  } else {
    fail(request, "grab", DeviceError::Kind::Timeout, reason);
    setState(DeviceState::Idle);
  }
}

void AravisCamera::doStartStream(quint64 request, StreamOptions options) {
  Arv& a = *arv_;
  if (!a.camera) {
    fail(request, "start stream", DeviceError::Kind::Disconnected,
         a.reconnecting ? "the camera went away; reconnecting" : "the camera is not open");
    return;
  }
  if (streaming_) {
    fail(request, "start stream", DeviceError::Kind::Rejected, "a stream is already running");
    return;
  }
  a.sopt = options;
  streaming_ = true;  // ensureStream sizes the pool from sopt
  QString why;
  if (!ensureStream(&why)) {
    streaming_ = false;
    fail(request, "start stream", DeviceError::Kind::Hardware, why);
    return;
  }
  flushStream();
  arv_stream_get_statistics(a.stream, &a.base_completed, &a.base_failures, &a.base_underruns);
  {
    std::lock_guard lock(stats_mutex_);
    stats_ = StreamStatistics{};
  }
  GError* err = nullptr;
  arv_camera_set_acquisition_mode(a.camera, ARV_ACQUISITION_MODE_CONTINUOUS, &err);
  g_clear_error(&err);
  a.acquisition_start_ns = static_cast<guint64>(g_get_real_time()) * 1000u;
  arv_camera_start_acquisition(a.camera, &err);
  if (err) {
    streaming_ = false;
    const QString m = takeError(err);
    fail(request, "start stream", DeviceError::Kind::Hardware, "cannot start the acquisition: " + m);
    return;
  }
  a.stream_request = request;
  a.stream_frames = 0;
  a.pending_triggers = 0;
  a.have_last_id = false;
  a.stream_start = a.last_progress = Clock::now();
  setState(DeviceState::Busy);
  post([this, request] { emit streamStarted(request); });
}

void AravisCamera::doStopStream(bool emit_stopped) {
  Arv& a = *arv_;
  streaming_ = false;
  if (a.camera) {
    GError* err = nullptr;
    arv_camera_stop_acquisition(a.camera, &err);
    g_clear_error(&err);
  }
  // Frames already received are delivered, not dropped.
  if (a.stream) {
    while (ArvBuffer* b = arv_stream_try_pop_buffer(a.stream)) {
      QString bad;
      if (deliverBuffer(b, 0, &bad)) {
        std::lock_guard lock(stats_mutex_);
        stats_.completed++;
      }
      arv_stream_push_buffer(a.stream, b);
    }
  }
  StreamStatistics s;
  {
    std::lock_guard lock(stats_mutex_);
    const double secs = std::chrono::duration<double>(Clock::now() - a.stream_start).count();
    if (secs > 0) stats_.frame_rate_hz = static_cast<double>(stats_.completed) / secs;
    s = stats_;
  }
  if (a.camera) setState(DeviceState::Idle);
  if (emit_stopped) post([this, s] { emit streamStopped(s); });
}

void AravisCamera::pollStream() {
  Arv& a = *arv_;
  ArvBuffer* b = arv_stream_timeout_pop_buffer(a.stream, 20000);
  if (b && isStale(b)) {
    arv_stream_push_buffer(a.stream, b);
    return;
  }
  if (b) {
    const quint64 id = arv_buffer_get_frame_id(b);
    const bool ok_status = arv_buffer_get_status(b) == ARV_BUFFER_STATUS_SUCCESS;
    bool duplicate = false;
    if (a.have_last_id) {
      // GigE Vision 1.x block ids are 16 bits and skip 0 when they wrap.
      quint64 expected = a.last_id + 1;
      if (a.last_id == 65535 && id < 65535) expected = (id == 0) ? 0 : 1;
      if (id == a.last_id) {
        duplicate = true;
      } else if (id > expected) {
        const quint64 gap = id - expected;
        {
          std::lock_guard lock(stats_mutex_);
          stats_.missing_ids += gap;
        }
        fail(0, "stream", DeviceError::Kind::Protocol,
             QString("frames %1..%2 never arrived (lost before the host saw them)").arg(expected).arg(id - 1));
      }
    }
    a.last_progress = Clock::now();
    if (a.pending_triggers > 0) a.pending_triggers--;
    if (duplicate) {
      fail(0, "stream", DeviceError::Kind::Protocol, QString("frame id %1 arrived twice; the copy was discarded").arg(id));
    } else {
      a.have_last_id = true;
      a.last_id = id;
      QString bad;
      if (ok_status && deliverBuffer(b, 0, &bad)) {
        std::lock_guard lock(stats_mutex_);
        stats_.completed++;
        a.stream_frames++;
      } else {
        if (bad.isEmpty()) bad = QString("frame %1 arrived incomplete (%2)").arg(id).arg(bufferStatusName(arv_buffer_get_status(b)));
        {
          std::lock_guard lock(stats_mutex_);
          stats_.failed++;
        }
        fail(0, "stream", DeviceError::Kind::Protocol, bad);
      }
    }
    arv_stream_push_buffer(a.stream, b);
    guint64 c = 0, f = 0, u = 0;
    arv_stream_get_statistics(a.stream, &c, &f, &u);
    {
      std::lock_guard lock(stats_mutex_);
      stats_.underruns = u - a.base_underruns;
    }
    if (a.sopt.max_frames > 0 && a.stream_frames >= static_cast<quint64>(a.sopt.max_frames)) doStopStream(true);
    return;
  }
  const bool waiting = a.trigger == TriggerMode::FreeRun || a.pending_triggers > 0;
  if (!waiting) {
    a.last_progress = Clock::now();
    return;
  }
  const auto idle_ms = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - a.last_progress).count();
  if (idle_ms < a.sopt.frame_timeout_ms) return;
  {
    std::lock_guard lock(stats_mutex_);
    stats_.timeouts++;
  }
  const QString reason = QString("no frame for %1 ms (camera %2)").arg(idle_ms).arg(QString::fromStdString(options_.device_id));
  fail(a.stream_request, "stream", DeviceError::Kind::Timeout, reason);
  GError* err = nullptr;
  guint32 v = 0;
  const bool alive = arv_device_read_register(a.device, 0x0, &v, &err);
  g_clear_error(&err);
  if (!alive) {
    lostCamera("stream", "camera " + QString::fromStdString(options_.device_id) + " stopped answering");
  } else {
    doStopStream(true);
  }
}

void AravisCamera::lostCamera(const QString& operation, const QString& reason) {
  Arv& a = *arv_;
  const bool reconnect = options_.reconnect && a.want_open;
  fail(0, operation, DeviceError::Kind::Disconnected, reason + (reconnect ? "; reconnecting" : ""));
  if (streaming_) {
    streaming_ = false;
    StreamStatistics s = statistics();
    post([this, s] { emit streamStopped(s); });
  }
  releaseCamera();
  setState(reconnect ? DeviceState::Error : DeviceState::Disconnected);
  if (reconnect) {
    a.reconnecting = true;
    a.next_attempt = Clock::now() + std::chrono::milliseconds(options_.reconnect_interval_ms);
  }
}

void AravisCamera::doProperty(quint64 request, const QString& name, const QVariant& value) {
  Arv& a = *arv_;
  const QString op = "set " + name;
  if (!a.camera) {
    fail(request, op, DeviceError::Kind::Disconnected, "the camera is not open");
    return;
  }
  GError* err = nullptr;
  auto done = [&](const QVariant& actual) {
    publishValue(name, actual);
    completePropertySet(request, name);
  };
  if (name == kExposure) {
    arv_device_set_float_feature_value(a.device, a.exposure_feature.c_str(), value.toDouble(), &err);
    if (err) return fail(request, op, DeviceError::Kind::Rejected, a.exposure_feature.c_str() + QString(": ") + takeError(err));
    a.want_exposure = value.toDouble();
    a.exposure_us = arv_device_get_float_feature_value(a.device, a.exposure_feature.c_str(), &err);
    g_clear_error(&err);
    return done(a.exposure_us);
  }
  if (name == kGain) {
    if (a.gain_is_integer)
      arv_device_set_integer_feature_value(a.device, a.gain_feature.c_str(), std::llround(value.toDouble()), &err);
    else
      arv_device_set_float_feature_value(a.device, a.gain_feature.c_str(), value.toDouble(), &err);
    if (err) return fail(request, op, DeviceError::Kind::Rejected, a.gain_feature.c_str() + QString(": ") + takeError(err));
    a.want_gain = value.toDouble();
    a.gain = a.gain_is_integer
                 ? static_cast<double>(arv_device_get_integer_feature_value(a.device, a.gain_feature.c_str(), &err))
                 : arv_device_get_float_feature_value(a.device, a.gain_feature.c_str(), &err);
    g_clear_error(&err);
    return done(a.gain);
  }
  if (name == kPixelFormat) {
    if (streaming_) return fail(request, op, DeviceError::Kind::Rejected, "stop the stream before changing the pixel format");
    const std::string f = value.toString().toStdString();
    arv_camera_set_pixel_format_from_string(a.camera, f.c_str(), &err);
    if (err) return fail(request, op, DeviceError::Kind::Rejected, "PixelFormat: " + takeError(err));
    a.want_format = f;
    const char* cur = arv_camera_get_pixel_format_as_string(a.camera, &err);
    g_clear_error(&err);
    return done(QString(cur ? cur : ""));
  }
  if (name == kTriggerMode) {
    const auto m = parseTriggerMode(value.toString());
    if (streaming_) return fail(request, op, DeviceError::Kind::Rejected, "stop the stream before changing the trigger mode");
    if (*m == TriggerMode::Software) arv_camera_set_trigger(a.camera, "Software", &err);
    else arv_camera_clear_triggers(a.camera, &err);
    if (err) return fail(request, op, DeviceError::Kind::Rejected, "trigger: " + takeError(err));
    a.trigger = a.want_trigger = *m;
    return done(QString(triggerModeName(*m)));
  }
  if (name == kFrameRate) {
    arv_camera_set_frame_rate(a.camera, value.toDouble(), &err);
    if (err) return fail(request, op, DeviceError::Kind::Rejected, "AcquisitionFrameRate: " + takeError(err));
    a.want_rate = value.toDouble();
    const double r = arv_camera_get_frame_rate(a.camera, &err);
    g_clear_error(&err);
    return done(r);
  }
  if (name == kAcquisitionMode) {
    const std::string m = value.toString().toStdString();
    arv_device_set_string_feature_value(a.device, "AcquisitionMode", m.c_str(), &err);
    if (err) return fail(request, op, DeviceError::Kind::Rejected, "AcquisitionMode: " + takeError(err));
    a.want_acq_mode = m;
    return done(value.toString());
  }
  fail(request, op, DeviceError::Kind::NotSupported, "the Aravis driver cannot set " + name);
}

void AravisCamera::doFeatureTree(quint64 request) {
  Arv& a = *arv_;
  if (!a.camera) {
    fail(request, "feature tree", DeviceError::Kind::Disconnected, "the camera is not open");
    return;
  }
  ArvGc* gc = arv_device_get_genicam(a.device);
  QList<FeatureNode> nodes;
  std::set<std::string> seen;
  std::function<void(const char*, int)> walk = [&](const char* fname, int depth) {
    if (!fname || depth > 32 || nodes.size() > 20000 || !seen.insert(fname).second) return;
    ArvGcNode* node = arv_gc_get_node(gc, fname);
    if (!node || !ARV_IS_GC_FEATURE_NODE(node)) return;
    ArvGcFeatureNode* fn = ARV_GC_FEATURE_NODE(node);
    GError* err = nullptr;
    const bool implemented = arv_gc_feature_node_is_implemented(fn, &err);
    g_clear_error(&err);
    if (!implemented) return;
    FeatureNode out;
    out.name = fname;
    out.depth = depth;
    const char* desc = arv_gc_feature_node_get_description(fn);
    out.description = desc ? desc : "";
    switch (arv_gc_feature_node_get_actual_access_mode(fn)) {
      case ARV_GC_ACCESS_MODE_RO: out.access = "RO"; break;
      case ARV_GC_ACCESS_MODE_WO: out.access = "WO"; break;
      case ARV_GC_ACCESS_MODE_RW: out.access = "RW"; break;
      default: out.access = "NA"; break;
    }
    if (ARV_IS_GC_CATEGORY(node)) out.type = "Category";
    else if (ARV_IS_GC_COMMAND(node)) out.type = "Command";
    else if (ARV_IS_GC_ENUMERATION(node)) out.type = "Enumeration";
    else if (ARV_IS_GC_BOOLEAN(node)) out.type = "Boolean";
    else if (ARV_IS_GC_FLOAT(node)) out.type = "Float";
    else if (ARV_IS_GC_INTEGER(node)) out.type = "Integer";
    else if (ARV_IS_GC_STRING(node)) out.type = "String";
    else out.type = G_OBJECT_TYPE_NAME(node);
    if (out.type != "Category" && out.type != "Command" && out.access != "WO" && out.access != "NA") {
      const char* v = arv_gc_feature_node_get_value_as_string(fn, &err);
      if (err) out.value = "<" + takeError(err) + ">";
      else out.value = v ? v : "";
    }
    nodes.push_back(out);
    if (ARV_IS_GC_CATEGORY(node))
      for (const GSList* l = arv_gc_category_get_features(ARV_GC_CATEGORY(node)); l; l = l->next)
        walk(static_cast<const char*>(l->data), depth + 1);
  };
  walk("Root", 0);
  if (nodes.isEmpty()) {
    fail(request, "feature tree", DeviceError::Kind::NotSupported, "the camera's GenICam description has no Root category");
    return;
  }
  post([this, request, nodes] { emit featureTreeReady(request, nodes); });
}

}  // namespace md::dev
