#include "app/studio/capture_runner.hpp"

#include <QMetaObject>
#include <QThread>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>

#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::studio {

namespace cap = md::capture;
using Clock = std::chrono::steady_clock;

// What the GUI thread and the capture thread share. `target` is the runner while it lives (the
// destructor clears it), `engine` the running engine (set and cleared by the capture thread).
struct CaptureRunner::Shared {
  std::mutex m;
  CaptureRunner* target = nullptr;
  cap::CaptureEngine* engine = nullptr;
  bool pause_pending = false;  // pause() before the engine existed
  md::CancelToken cancel;
  int frame_interval_ms = 100;

  // Runs `f(runner)` in the GUI thread, if the runner is still there.
  template <class F>
  void post(F f) {
    const std::lock_guard<std::mutex> lock(m);
    if (!target) return;
    CaptureRunner* r = target;
    QMetaObject::invokeMethod(r, [r, f = std::move(f)] { f(r); }, Qt::QueuedConnection);
  }
};

namespace {

// The engine's observer: called in the capture thread, forwards to the GUI thread. Progress at most
// every 100 ms (and every pause and finished condition), frames at most every frame_interval_ms
// (the last one is flushed at the end).
class Forwarder : public cap::CaptureObserver {
public:
  explicit Forwarder(std::shared_ptr<CaptureRunner::Shared> s) : s_(std::move(s)) {}

  void progress(const cap::CaptureProgress& p) override {
    const auto now = Clock::now();
    if (!p.paused && p.conditions_done == last_done_ && p.condition_index == last_index_ &&
        now - last_progress_ < std::chrono::milliseconds(100))
      return;
    last_progress_ = now;
    last_done_ = p.conditions_done;
    last_index_ = p.condition_index;
    s_->post([p](CaptureRunner* r) { emit r->progress(p); });
  }
  void conditionStatus(int index, const std::string& id, cap::ConditionStatus st) override {
    const QString q = QString::fromStdString(id);
    s_->post([index, q, st](CaptureRunner* r) { emit r->conditionStatus(index, q, st); });
  }
  void frameCaptured(const std::string& condition, const dev::Frame& f) override {
    const auto now = Clock::now();
    pending_ = f;
    pending_condition_ = QString::fromStdString(condition);
    if (now - last_frame_ < std::chrono::milliseconds(s_->frame_interval_ms)) return;
    last_frame_ = now;
    flush();
  }
  void paused(const std::string& reason) override {
    const QString q = QString::fromStdString(reason);
    s_->post([q](CaptureRunner* r) { emit r->paused(q); });
  }
  void resumed() override {
    s_->post([](CaptureRunner* r) { emit r->resumed(); });
  }
  void flush() {
    if (!pending_) return;
    dev::Frame f = std::move(*pending_);
    pending_.reset();
    const QString c = pending_condition_;
    s_->post([c, f](CaptureRunner* r) { emit r->frameCaptured(c, f); });
  }

private:
  std::shared_ptr<CaptureRunner::Shared> s_;
  Clock::time_point last_progress_{}, last_frame_{};
  int last_done_ = -1, last_index_ = -2;
  std::optional<dev::Frame> pending_;
  QString pending_condition_;
};

}  // namespace

CaptureRunner::CaptureRunner(QObject* parent) : QObject(parent) {
  connect(this, &CaptureRunner::paused, this, [this] { paused_ = true; });
  connect(this, &CaptureRunner::resumed, this, [this] { paused_ = false; });
}

CaptureRunner::~CaptureRunner() {
  if (!shared_) return;
  const std::lock_guard<std::mutex> lock(shared_->m);
  shared_->target = nullptr;
  shared_->cancel.cancel();
  if (shared_->engine) shared_->engine->cancel();
}

bool CaptureRunner::start(const cap::CaptureRequest& request, const cap::EngineOptions& options) {
  if (running_) return false;
  return launch([request] { return cap::prepareCapture(request); }, QString::fromStdString(request.out.string()), false,
                options);
}

bool CaptureRunner::startResume(const QString& dir, double time_scale, const cap::EngineOptions& options) {
  if (running_) return false;
  const std::string path = dir.toStdString();
  return launch([path, time_scale] { return cap::prepareResume(path, time_scale); }, dir, true, options);
}

bool CaptureRunner::launch(std::function<cap::PreparedCapture()> prepare, const QString& dir, bool resume,
                           const cap::EngineOptions& options) {
  if (shared_) {
    const std::lock_guard<std::mutex> lock(shared_->m);
    shared_->target = nullptr;  // a previous capture's late signals go nowhere
  }
  shared_ = std::make_shared<Shared>();
  shared_->target = this;
  shared_->frame_interval_ms = frame_interval_ms_;
  running_ = true;
  paused_ = false;
  resume_ = resume;
  dir_ = dir;
  const std::shared_ptr<Shared> sh = shared_;

  QThread* thread = QThread::create([sh, prepare = std::move(prepare), options] {
    bool ok = false, cancelled = false;
    QString message, dir;
    cap::PreparedCapture pc;
    Forwarder fw(sh);
    try {
      // the devices are created, opened, driven and closed in this thread only
      pc = prepare();
      dir = QString::fromStdString(pc.session->dir().string());
      {
        QVector<bool> done;
        const auto hdr = pc.session->journal().hdrDone();
        for (const auto& c : pc.session->plan().conditions) done << (hdr.count(c.id) > 0);
        const md::Rig rig = pc.session->rig();
        const md::CapturePlan plan = pc.session->plan();
        sh->post([dir, rig, plan, done](CaptureRunner* r) { emit r->prepared(dir, rig, plan, done); });
      }
      if (sh->cancel.cancelled()) throw md::Cancelled();
      cap::EngineOptions eo = options;
      eo.cancel = &sh->cancel;
      cap::CaptureEngine engine(pc.devices, *pc.session, eo, &fw, pc.sim);
      {
        const std::lock_guard<std::mutex> lock(sh->m);
        sh->engine = &engine;
        if (sh->pause_pending) engine.pause();
        sh->pause_pending = false;
      }
      struct Unset {
        Shared* s;
        ~Unset() {
          const std::lock_guard<std::mutex> lock(s->m);
          s->engine = nullptr;
        }
      } unset{sh.get()};
      const cap::CaptureReport r = engine.run();
      ok = true;
      message = QObject::tr("%1 conditions captured (%2 already done), %3 frames in %4 s")
                    .arg(r.conditions_captured)
                    .arg(r.conditions_skipped)
                    .arg(r.frames_written)
                    .arg(r.wall_s, 0, 'f', 1);
    } catch (const md::Cancelled&) {
      cancelled = true;
      message = QObject::tr("cancelled; the capture can be resumed");
    } catch (const std::exception& e) {
      message = QString::fromStdString(e.what());
    }
    cap::closeRig(pc.devices);
    fw.flush();
    sh->post([ok, cancelled, message, dir](CaptureRunner* r) { r->onFinished(ok, cancelled, message, dir); });
  });
  thread->setObjectName(QStringLiteral("capture"));
  connect(thread, &QThread::finished, thread, &QObject::deleteLater);
  emit started(dir);
  thread->start();
  return true;
}

void CaptureRunner::pause() {
  if (!running_ || !shared_) return;
  const std::lock_guard<std::mutex> lock(shared_->m);
  if (shared_->engine) shared_->engine->pause();
  else shared_->pause_pending = true;
}

void CaptureRunner::resume() {
  if (!running_ || !shared_) return;
  const std::lock_guard<std::mutex> lock(shared_->m);
  shared_->pause_pending = false;
  if (shared_->engine) shared_->engine->resume();
}

void CaptureRunner::cancel() {
  if (!running_ || !shared_) return;
  const std::lock_guard<std::mutex> lock(shared_->m);
  shared_->cancel.cancel();
  if (shared_->engine) shared_->engine->cancel();
}

void CaptureRunner::onFinished(bool ok, bool cancelled, const QString& message, const QString& dir) {
  running_ = false;
  paused_ = false;
  if (!dir.isEmpty()) dir_ = dir;
  if (ok)
    md::log::info("studio", "capture: " + message.toStdString());
  else if (cancelled)
    md::log::warning("studio", "capture " + message.toStdString());
  else
    md::log::error("studio", "capture failed: " + message.toStdString());
  emit finished(ok, cancelled, message, dir);
}

}  // namespace md::studio
