#include "app/studio/process_runner.hpp"

#include <QMetaObject>
#include <QtConcurrent/QtConcurrentRun>
#include <chrono>

#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::studio {

ProcessRunner::ProcessRunner(QObject* parent) : QObject(parent), watcher_(new QFutureWatcher<Outcome>(this)) {
  connect(watcher_, &QFutureWatcher<Outcome>::finished, this, &ProcessRunner::onFinished);
}

// A running step keeps going after the studio closes its window only until the process exits
// (Qt's thread pool waits for it): it is cancelled here so that happens soon, and the session it
// leaves is valid (each step writes its results atomically).
ProcessRunner::~ProcessRunner() {
  if (cancel_) cancel_->cancel();
  if (link_) {
    const std::lock_guard<std::mutex> lock(link_->m);
    link_->target = nullptr;
  }
}

bool ProcessRunner::start(const QString& name, const QString& dir, Job job, const std::string& lockStep) {
  if (running_) return false;
  running_ = true;
  name_ = name;
  dir_ = dir;
  cancel_ = std::make_shared<md::CancelToken>();
  if (link_) {
    const std::lock_guard<std::mutex> lock(link_->m);
    link_->target = nullptr;  // a previous step's late progress goes nowhere
  }
  link_ = std::make_shared<Link>();
  link_->target = this;
  const std::shared_ptr<md::CancelToken> token = cancel_;
  const std::shared_ptr<Link> link = link_;
  const std::string path = dir.toStdString();
  emit started(name);
  watcher_->setFuture(QtConcurrent::run([link, token, path, lockStep, job = std::move(job)]() -> Outcome {
    Outcome out;
    // progress may come from several threads: a tracker for the ETA, and at most one queued
    // signal every 100 ms (and the last), posted while the runner is alive
    auto tracker = std::make_shared<md::ProgressTracker>(md::ProgressFn{});
    const md::ProgressFn progress = [link, tracker](double f, const std::string& text) {
      const std::lock_guard<std::mutex> lock(link->m);
      const auto now = std::chrono::steady_clock::now();
      if (!link->target || (f < 1.0 && now - link->last < std::chrono::milliseconds(100))) return;
      link->last = now;
      const double eta = tracker->etaSeconds(f);
      const QString t = QString::fromStdString(text);
      ProcessRunner* r = link->target;
      QMetaObject::invokeMethod(r, [r, f, t, eta] { emit r->progress(f, t, eta); }, Qt::QueuedConnection);
    };
    try {
      md::Session s = md::Session::open(path, md::Session::Mode::ReadWrite);
      md::SessionLock lock;
      try {
        lock = s.lockForWriting(lockStep);
      } catch (const md::IoError& e) {
        out.refused = true;
        out.message = QString::fromStdString(e.what());
        return out;
      }
      out.message = job(s, progress, *token);
      out.ok = true;
    } catch (const md::Cancelled&) {
      out.cancelled = true;
      out.message = QObject::tr("cancelled; the session is valid");
    } catch (const std::exception& e) {
      out.message = QString::fromStdString(e.what());
    }
    return out;
  }));
  return true;
}

void ProcessRunner::cancel() {
  if (running_ && cancel_) cancel_->cancel();
}

void ProcessRunner::onFinished() {
  const Outcome o = watcher_->result();
  running_ = false;
  lastRefused_ = o.refused;
  const QString name = name_, dir = dir_;
  if (o.ok)
    md::log::info("studio", name.toStdString() + ": " + o.message.toStdString());
  else if (o.cancelled)
    md::log::warning("studio", name.toStdString() + ": " + o.message.toStdString());
  else
    md::log::error("studio", name.toStdString() + " failed: " + o.message.toStdString());
  emit finished(name, dir, o.ok, o.cancelled, o.message);
}

}  // namespace md::studio
