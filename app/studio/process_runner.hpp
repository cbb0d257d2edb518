#pragma once
// ProcessRunner: runs one processing step of a session (normals, the SVBRDF fit, the height) on a
// worker thread, the way `microdome normals / fit / integrate` run it. The worker opens its own
// read-write Session from the folder, so the studio's document is never touched from two threads;
// the studio reloads the document when the step ends. Progress (fraction, text, ETA) arrives as
// queued signals at most every 100 ms; cancel() sets the step's CancelToken, and a cancelled step
// leaves the session valid (the fit keeps its last kept iteration and can be resumed).
// The worker holds the session lock (Session::lockForWriting) for the step's whole run, as the CLI's
// writing commands do: a session another process (or another step) is writing is refused, and the
// refusal names the holder.
#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QObject>
#include <QString>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>

#include "core/session/session.hpp"
#include "core/util/progress.hpp"

namespace md::studio {

class ProcessRunner : public QObject {
  Q_OBJECT
public:
  // A step: does its work on `s` and returns a one-line summary for the status bar and the log.
  using Job = std::function<QString(md::Session& s, const md::ProgressFn& progress, const md::CancelToken& cancel)>;

  explicit ProcessRunner(QObject* parent = nullptr);
  ~ProcessRunner() override;

  // Starts `job` named `name` ("Fit SVBRDF") on the session folder `dir`, under the session lock
  // taken for `lockStep` (the holder other writers are told about: "normals", "fit", "integrate");
  // false when a step is already running.
  bool start(const QString& name, const QString& dir, Job job, const std::string& lockStep = "studio");
  void cancel();
  bool isRunning() const { return running_; }
  QString currentName() const { return name_; }
  QString currentDir() const { return dir_; }
  // The last step that finished was refused because another writer held the session lock (its
  // message names the holder).
  bool lastRefused() const { return lastRefused_; }

signals:
  void started(const QString& name);
  // fraction in [0, 1]; eta_s < 0 while unknown
  void progress(double fraction, const QString& text, double eta_s);
  // ok: the step completed; cancelled: it was stopped by cancel(); message: its summary or the error
  void finished(const QString& name, const QString& dir, bool ok, bool cancelled, const QString& message);

private:
  struct Outcome {
    bool ok = false, cancelled = false, refused = false;
    QString message;
  };
  void onFinished();

  // The worker's way back: progress is posted to `target` while it is set (the destructor clears it).
  struct Link {
    std::mutex m;
    ProcessRunner* target = nullptr;
    std::chrono::steady_clock::time_point last{};
  };
  QFutureWatcher<Outcome>* watcher_;
  std::shared_ptr<Link> link_;
  std::shared_ptr<md::CancelToken> cancel_;
  bool running_ = false;
  bool lastRefused_ = false;
  QString name_, dir_;
};

}  // namespace md::studio
