#include "app/studio/mosaic_capture_runner.hpp"

#include <QMetaObject>
#include <QThread>
#include <chrono>
#include <mutex>

#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::studio {

namespace mm = md::mosaic;
using Clock = std::chrono::steady_clock;

// What the GUI thread and the capture thread share: `target` is the runner while it lives,
// `capture` the running MosaicCapture (set and cleared by the capture thread).
struct MosaicCaptureRunner::Shared {
  std::mutex m;
  MosaicCaptureRunner* target = nullptr;
  mm::MosaicCapture* capture = nullptr;
  bool pause_pending = false;
  md::CancelToken cancel;

  template <class F>
  void post(F f) {
    const std::lock_guard<std::mutex> lock(m);
    if (!target) return;
    MosaicCaptureRunner* r = target;
    QMetaObject::invokeMethod(r, [r, f = std::move(f)] { f(r); }, Qt::QueuedConnection);
  }
};

namespace {

// Called in the capture thread; progress at most every 100 ms (and on every new tile or step).
class Forwarder : public mm::MosaicObserver {
public:
  explicit Forwarder(std::shared_ptr<MosaicCaptureRunner::Shared> s) : s_(std::move(s)) {}
  void progress(const mm::MosaicProgress& p) override {
    const auto now = Clock::now();
    if (!p.paused && p.tile_index == last_index_ && p.step == last_step_ && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    last_index_ = p.tile_index;
    last_step_ = p.step;
    s_->post([p](MosaicCaptureRunner* r) { emit r->progress(p); });
  }
  void tileState(int index, const std::string& id, mm::TileState st) override {
    const QString q = QString::fromStdString(id);
    const int v = int(st);
    s_->post([index, q, v](MosaicCaptureRunner* r) { emit r->tileState(index, q, v); });
  }
  void paused(const std::string& reason) override {
    const QString q = QString::fromStdString(reason);
    s_->post([q](MosaicCaptureRunner* r) { emit r->paused(q); });
  }
  void resumed() override {
    s_->post([](MosaicCaptureRunner* r) { emit r->resumed(); });
  }

private:
  std::shared_ptr<MosaicCaptureRunner::Shared> s_;
  Clock::time_point last_{};
  int last_index_ = -2;
  std::string last_step_;
};

}  // namespace

MosaicCaptureRunner::MosaicCaptureRunner(QObject* parent) : QObject(parent) {
  qRegisterMetaType<md::mosaic::MosaicProgress>();
  connect(this, &MosaicCaptureRunner::paused, this, [this] { paused_ = true; });
  connect(this, &MosaicCaptureRunner::resumed, this, [this] { paused_ = false; });
}

MosaicCaptureRunner::~MosaicCaptureRunner() {
  if (!shared_) return;
  const std::lock_guard<std::mutex> lock(shared_->m);
  shared_->target = nullptr;
  shared_->cancel.cancel();
  if (shared_->capture) shared_->capture->cancel();
}

bool MosaicCaptureRunner::start(const QString& mosaic_dir, const mm::MosaicCaptureOptions& options) {
  if (running_) return false;
  if (shared_) {
    const std::lock_guard<std::mutex> lock(shared_->m);
    shared_->target = nullptr;  // a previous capture's late signals go nowhere
  }
  shared_ = std::make_shared<Shared>();
  shared_->target = this;
  running_ = true;
  paused_ = false;
  const std::shared_ptr<Shared> sh = shared_;
  const std::string dir = mosaic_dir.toStdString();
  QThread* thread = QThread::create([sh, dir, options] {
    bool ok = false, cancelled = false;
    QString message;
    Forwarder fw(sh);
    try {
      mm::MosaicCaptureOptions o = options;
      o.cancel = &sh->cancel;
      mm::MosaicCapture capture(dir, o, &fw);
      {
        const std::lock_guard<std::mutex> lock(sh->m);
        sh->capture = &capture;
        if (sh->pause_pending) capture.pause();
        sh->pause_pending = false;
      }
      struct Unset {
        Shared* s;
        ~Unset() {
          const std::lock_guard<std::mutex> lock(s->m);
          s->capture = nullptr;
        }
      } unset{sh.get()};
      if (sh->cancel.cancelled()) throw md::Cancelled();
      const mm::MosaicReport r = capture.run();
      ok = true;
      message = MosaicCaptureRunner::tr("%1 tiles captured (%2 already complete), %3 frames in %4 s")
                    .arg(r.tiles_captured)
                    .arg(r.tiles_skipped)
                    .arg(r.frames_written)
                    .arg(r.wall_s, 0, 'f', 1);
    } catch (const md::Cancelled&) {
      cancelled = true;
      message = MosaicCaptureRunner::tr("cancelled; the mosaic can be resumed");
    } catch (const std::exception& e) {
      message = QString::fromStdString(e.what());
    }
    sh->post([ok, cancelled, message](MosaicCaptureRunner* r) {
      r->running_ = false;
      r->paused_ = false;
      if (ok)
        md::log::info("studio", "mosaic capture: " + message.toStdString());
      else if (cancelled)
        md::log::warning("studio", "mosaic capture " + message.toStdString());
      else
        md::log::error("studio", "mosaic capture failed: " + message.toStdString());
      emit r->finished(ok, cancelled, message);
    });
  });
  thread->setObjectName(QStringLiteral("mosaic-capture"));
  connect(thread, &QThread::finished, thread, &QObject::deleteLater);
  thread->start();
  return true;
}

void MosaicCaptureRunner::pause() {
  if (!running_ || !shared_) return;
  const std::lock_guard<std::mutex> lock(shared_->m);
  if (shared_->capture) shared_->capture->pause();
  else shared_->pause_pending = true;
}

void MosaicCaptureRunner::resume() {
  if (!running_ || !shared_) return;
  const std::lock_guard<std::mutex> lock(shared_->m);
  shared_->pause_pending = false;
  if (shared_->capture) shared_->capture->resume();
}

void MosaicCaptureRunner::cancel() {
  if (!running_ || !shared_) return;
  const std::lock_guard<std::mutex> lock(shared_->m);
  shared_->cancel.cancel();
  if (shared_->capture) shared_->capture->cancel();
}

}  // namespace md::studio
