#include "devices/sim/sim_camera.hpp"

#include <QDateTime>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/util/error.hpp"

namespace md::dev {

namespace {
std::uint64_t mixSeedFrame(std::uint64_t x) {  // splitmix64
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
}  // namespace

void SimCameraOptions::check() const {
  if (!(exposure_us >= 1.0 && exposure_us <= 60e6)) throw md::InputError("simulated camera", "exposure_us", "must be 1 us .. 60 s");
  if (!(gain_db >= 0 && gain_db <= 48)) throw md::InputError("simulated camera", "gain_db", "must be 0..48 dB");
  if (!(frame_rate_hz > 0 && frame_rate_hz <= 1000)) throw md::InputError("simulated camera", "frame_rate_hz", "must be in (0, 1000]");
  if (!(readout_us >= 0)) throw md::InputError("simulated camera", "readout_us", "must be >= 0");
  const auto f = parsePixelFormat(pixel_format);
  if (!f || (*f != PixelFormat::RGB12 && *f != PixelFormat::BayerRG12 && *f != PixelFormat::Mono12))
    throw md::InputError("simulated camera", "pixel_format", "must be RGB12, BayerRG12 or Mono12");
}

SimCamera::SimCamera(QString name, std::shared_ptr<SimWorld> world, SimCameraOptions options, QObject* parent)
    : Camera(std::move(name), parent), world_(std::move(world)), o_(std::move(options)) {
  o_.check();
  exposure_us_ = o_.exposure_us;
  gain_db_ = o_.gain_db;
  frame_rate_hz_ = o_.frame_rate_hz;
  format_ = *parsePixelFormat(o_.pixel_format);
  publishAll();
  worker_ = std::thread([this] { loop(); });
}

SimCamera::~SimCamera() {
  {
    std::lock_guard lock(m_);
    quit_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

QString SimCamera::description() const {
  const auto& s = world_->sceneOptions();
  return QString("simulated camera (%1, %2x%2 px)").arg(QString::fromStdString(s.preset)).arg(s.size);
}

void SimCamera::publishAll() {
  auto prop = [](const char* n, QVariant v, const char* unit, QVariant lo, QVariant hi, const char* d) {
    Property p;
    p.name = n;
    p.value = std::move(v);
    p.unit = unit;
    p.minimum = std::move(lo);
    p.maximum = std::move(hi);
    p.description = d;
    return p;
  };
  publishProperty(prop(kExposure, exposure_us_, "us", 1.0, 60e6, "exposure time"));
  publishProperty(prop(kGain, gain_db_, "dB", 0.0, 48.0, "analogue gain (before the noise)"));
  publishProperty(prop(kFrameRate, frame_rate_hz_, "Hz", 0.1, 1000.0, "free-run frame rate limit"));
  Property pf = prop(kPixelFormat, QString(pixelFormatName(format_)), "", {}, {}, "pixel format");
  pf.choices = {"RGB12", "BayerRG12", "Mono12"};
  publishProperty(pf);
  Property tm = prop(kTriggerMode, QString(triggerModeName(trigger_)), "", {}, {}, "trigger");
  tm.choices = {"free_run", "software"};
  publishProperty(tm);
  Property am = prop(kAcquisitionMode, QString("Continuous"), "", {}, {}, "acquisition mode");
  am.choices = {"Continuous"};
  publishProperty(am);
  const auto& s = world_->sceneOptions();
  Property w = prop(kWidth, static_cast<qlonglong>(s.size), "px", {}, {}, "image width");
  w.read_only = true;
  publishProperty(w);
  Property h = prop(kHeight, static_cast<qlonglong>(s.size), "px", {}, {}, "image height");
  h.read_only = true;
  publishProperty(h);
  Property r = prop(kReadout, o_.readout_us, "us", {}, {}, "sensor readout time");
  r.read_only = true;
  publishProperty(r);
  Property bl = prop("black_level_dn", s.black_level_dn, "DN", {}, {}, "black level in every raw value");
  bl.read_only = true;
  publishProperty(bl);
  Property bd = prop("bit_depth", static_cast<qlonglong>(12), "bits", {}, {}, "significant bits");
  bd.read_only = true;
  publishProperty(bd);
}

void SimCamera::enqueue(std::function<void()> fn) {
  {
    std::lock_guard lock(m_);
    queue_.push_back(std::move(fn));
  }
  cv_.notify_all();
}

quint64 SimCamera::open() {
  const quint64 req = nextRequest();
  enqueue([this, req] {
    if (open_) {
      notifyOpened();
      return;
    }
    if (unplugged()) {
      fail(req, "open", DeviceError::Kind::Disconnected, "no camera answers (simulated: the cable is pulled)");
      setState(DeviceState::Disconnected);
      return;
    }
    setState(DeviceState::Busy);
    try {
      (void)world_->scene();  // builds the sample and the renderer once
    } catch (const std::exception& e) {
      fail(req, "open", DeviceError::Kind::NotSupported, e.what());
      setState(DeviceState::Disconnected);
      return;
    }
    sleepFor(o_.open_ms / 1000.0);
    frames_since_open_ = 0;
    open_ = true;
    notifyOpened();
  });
  return req;
}

void SimCamera::close() {
  stop_requested_ = true;
  enqueue([this] {
    streaming_ = false;
    open_ = false;
    notifyClosed();
  });
}

quint64 SimCamera::grab(int timeout_ms) {
  const quint64 req = nextRequest();
  enqueue([this, req, timeout_ms] {
    if (!open_) return fail(req, "grab", DeviceError::Kind::Disconnected, "the camera is not open");
    if (streaming_) return fail(req, "grab", DeviceError::Kind::Rejected, "a stream is running; stop it first");
    const double need_s = (exposure_us_ + o_.readout_us) * 1e-6;
    if (need_s * 1000.0 > timeout_ms)
      return fail(req, "grab", DeviceError::Kind::Timeout,
                  QString("a %1 us exposure plus %2 us readout cannot finish within %3 ms").arg(exposure_us_).arg(o_.readout_us).arg(timeout_ms));
    setState(DeviceState::Busy);
    Frame f;
    QString why;
    DeviceError::Kind kind = DeviceError::Kind::Hardware;
    if (produce(req, &f, &why, &kind)) post([this, f] { emit frameReady(f); });
    else fail(req, "grab", kind, why);
    setState(open_ ? DeviceState::Idle : DeviceState::Disconnected);
  });
  return req;
}

quint64 SimCamera::startStream(const StreamOptions& options) {
  const quint64 req = nextRequest();
  try {
    options.check();
  } catch (const md::Error& e) {
    fail(req, "start stream", DeviceError::Kind::InvalidArgument, e.what());
    return req;
  }
  enqueue([this, req, options] {
    if (!open_) return fail(req, "start stream", DeviceError::Kind::Disconnected, "the camera is not open");
    if (streaming_) return fail(req, "start stream", DeviceError::Kind::Rejected, "a stream is already running");
    sopt_ = options;
    stream_frames_ = 0;
    triggers_ = 0;
    stop_requested_ = false;
    {
      std::lock_guard lock(stats_m_);
      stats_ = {};
    }
    stream_start_s_ = world_->now_s();
    streaming_ = true;
    setState(DeviceState::Busy);
    post([this, req] { emit streamStarted(req); });
  });
  return req;
}

void SimCamera::stopStream() {
  stop_requested_ = true;
  cv_.notify_all();
  enqueue([this] {
    if (!streaming_) return;
    streaming_ = false;
    StreamStatistics s = statistics();
    setState(open_ ? DeviceState::Idle : DeviceState::Disconnected);
    post([this, s] { emit streamStopped(s); });
  });
}

void SimCamera::trigger() {
  triggers_++;
  cv_.notify_all();
}

StreamStatistics SimCamera::statistics() const {
  std::lock_guard lock(stats_m_);
  return stats_;
}

quint64 SimCamera::requestFeatureTree() {
  const quint64 req = nextRequest();
  QList<FeatureNode> nodes;
  nodes.push_back({"Root", "Category", "", "RO", "the simulated camera", 0});
  for (const auto& p : properties()) {
    FeatureNode n;
    n.name = p.name;
    n.type = p.value.typeId() == QMetaType::QString ? (p.choices.isEmpty() ? "String" : "Enumeration")
             : p.value.typeId() == QMetaType::Double ? "Float" : "Integer";
    n.value = p.value.toString();
    n.access = p.read_only ? "RO" : "RW";
    n.description = p.description;
    n.depth = 1;
    nodes.push_back(n);
  }
  post([this, req, nodes] { emit featureTreeReady(req, nodes); });
  return req;
}

void SimCamera::applyProperty(quint64 request, const QString& name, const QVariant& value) {
  enqueue([this, request, name, value] {
    if (name == kExposure) exposure_us_ = value.toDouble();
    else if (name == kGain) gain_db_ = value.toDouble();
    else if (name == kFrameRate) frame_rate_hz_ = value.toDouble();
    else if (name == kPixelFormat) {
      if (streaming_) return fail(request, "set " + name, DeviceError::Kind::Rejected, "stop the stream first");
      format_ = *parsePixelFormat(value.toString().toStdString());
    } else if (name == kTriggerMode) {
      if (streaming_) return fail(request, "set " + name, DeviceError::Kind::Rejected, "stop the stream first");
      trigger_ = *parseTriggerMode(value.toString());
    } else if (name != kAcquisitionMode) {
      return fail(request, "set " + name, DeviceError::Kind::NotSupported, "no such setting");
    }
    publishValue(name, value);
    completePropertySet(request, name);
  });
}

bool SimCamera::unplugged() const { return world_->now_s() < offline_until_s_; }

bool SimCamera::sleepFor(double seconds) {
  seconds *= world_->timeScale();
  if (seconds <= 0.0) {
    std::lock_guard lock(m_);
    return !quit_;
  }
  std::unique_lock lock(m_);
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                            std::chrono::duration<double>(std::max(0.0, seconds)));
  cv_.wait_until(lock, until, [this] { return quit_; });
  return !quit_;
}

bool SimCamera::produce(quint64 request, Frame* out, QString* why, DeviceError::Kind* kind) {
  if (o_.disconnect_after_frames > 0 && !unplugged_once_ && frames_since_open_ >= static_cast<quint64>(o_.disconnect_after_frames)) {
    unplugged_once_ = true;
    open_ = false;
    streaming_ = false;
    offline_until_s_ = world_->now_s() + std::max(0.05, o_.offline_s * world_->timeScale());
    *why = "the camera went away (simulated: the cable was pulled)";
    if (kind) *kind = DeviceError::Kind::Disconnected;
    setState(DeviceState::Disconnected);
    return false;
  }
  // A free-running stream starts its exposures at most 1 / frame_rate_hz apart; a triggered grab as
  // soon as the previous readout has ended (in wall time, scaled by the world's time scale).
  const double scale = world_->timeScale();
  const bool freeRun = request == 0 && trigger_ == TriggerMode::FreeRun;
  const double period = freeRun ? scale / frame_rate_hz_ : 0.0;
  const double now = world_->now_s();
  const double start = std::max({now, last_frame_start_s_ + period, last_frame_end_s_});
  if (start > now && scale > 0 && !sleepFor((start - now) / scale)) return false;
  const double t0 = world_->now_s();
  last_frame_start_s_ = t0;
  // What the sample sees during this exposure: the latched LEDs and the stage Z at its middle.
  const std::vector<float> levels = world_->levels();
  if (!sleepFor(exposure_us_ * 0.5e-6)) return false;
  const double z = world_->z_um();
  const std::optional<double> pinned = world_->sceneTime();
  const double t_mid = pinned ? *pinned + exposure_us_ * 0.5e-6 : world_->now_s();
  std::uint64_t seed = mixSeedFrame(frame_id_ + 1);
  if (pinned) {
    // A function of what the frame shows alone (see SimWorld::setSceneTime).
    seed = mixSeedFrame(world_->sceneOptions().seed ^ 0x5ca9);
    for (const float v : levels) seed = mixSeedFrame(seed ^ static_cast<std::uint64_t>(std::llround(double(v) * 1e6)));
    seed = mixSeedFrame(seed ^ static_cast<std::uint64_t>(std::llround(exposure_us_ * 1e3)));
    seed = mixSeedFrame(seed ^ static_cast<std::uint64_t>(std::llround(gain_db_ * 1e3)));
    seed = mixSeedFrame(seed ^ static_cast<std::uint64_t>(std::llround(z * 1e3)));
    seed = mixSeedFrame(seed ^ static_cast<std::uint64_t>(std::llround(t_mid * 1e6)));
  }
  cv::Mat raw;
  try {
    raw = world_->scene().frame(levels, z, t_mid, exposure_us_, gain_db_, seed);
  } catch (const std::exception& e) {
    *why = e.what();
    return false;
  }
  // Rest of the exposure and the readout (the render's own time counts toward it).
  const double end = t0 + (exposure_us_ + o_.readout_us) * 1e-6 * scale;
  const double left = end - world_->now_s();
  if (left > 0 && scale > 0 && !sleepFor(left / scale)) return false;
  last_frame_end_s_ = std::max(end, world_->now_s());
  ++frames_since_open_;

  Frame f;
  f.camera = name();
  f.frame_id = ++frame_id_;
  f.sequence = ++sequence_;
  f.request = request;
  f.timestamp_ns = static_cast<qint64>((pinned ? *pinned : t0) * 1e9);
  f.system_timestamp_ns = QDateTime::currentMSecsSinceEpoch() * 1000000LL;
  f.format = format_;
  f.exposure_us = exposure_us_;
  f.gain = gain_db_;
  if (format_ == PixelFormat::RGB12) {
    f.data = raw;
  } else if (format_ == PixelFormat::Mono12) {
    cv::Mat fl;
    raw.convertTo(fl, CV_32FC3);
    cv::Mat g;
    cv::transform(fl, g, cv::Matx13f(0.2126f, 0.7152f, 0.0722f));
    g.convertTo(f.data, CV_16UC1);
  } else {  // BayerRG12: R at (even row, even col), B at (odd, odd), G elsewhere
    f.data.create(raw.rows, raw.cols, CV_16UC1);
    for (int y = 0; y < raw.rows; ++y)
      for (int x = 0; x < raw.cols; ++x) {
        const int c = (y % 2 == 0) ? (x % 2 == 0 ? 0 : 1) : (x % 2 == 0 ? 1 : 2);
        f.data.at<quint16>(y, x) = raw.at<cv::Vec<quint16, 3>>(y, x)[c];
      }
  }
  *out = f;
  return true;
}

void SimCamera::loop() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock lock(m_);
      const bool want_frame = streaming_ && !stop_requested_ && (trigger_ == TriggerMode::FreeRun || triggers_ > 0);
      if (queue_.empty() && !quit_ && !want_frame)
        cv_.wait_for(lock, std::chrono::milliseconds(50), [this] {
          return quit_ || !queue_.empty() || (streaming_ && !stop_requested_ && (trigger_ == TriggerMode::FreeRun || triggers_ > 0));
        });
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
    if (!(streaming_ && !stop_requested_ && (trigger_ == TriggerMode::FreeRun || triggers_ > 0))) continue;
    if (trigger_ == TriggerMode::Software) triggers_--;
    Frame f;
    QString why;
    if (produce(0, &f, &why)) {
      {
        std::lock_guard lock(stats_m_);
        stats_.completed++;
        const double secs = world_->now_s() - stream_start_s_;
        if (secs > 0) stats_.frame_rate_hz = static_cast<double>(stats_.completed) / secs;
      }
      post([this, f] { emit frameReady(f); });
      if (sopt_.max_frames > 0 && ++stream_frames_ >= static_cast<quint64>(sopt_.max_frames)) {
        streaming_ = false;
        StreamStatistics s = statistics();
        setState(DeviceState::Idle);
        post([this, s] { emit streamStopped(s); });
      }
    } else if (!why.isEmpty()) {
      {
        std::lock_guard lock(stats_m_);
        stats_.failed++;
      }
      fail(0, "stream", DeviceError::Kind::Hardware, why);
    }
  }
}

}  // namespace md::dev
