#pragma once
// CaptureRunner: runs one capture (devices/capture's CaptureEngine) on its own QThread, the way
// `microdome capture` runs it. Everything that touches a device happens in that thread: it opens
// the rig (prepareCapture / prepareResume; the blocking device helpers run the thread's local event
// loops), constructs the engine with an observer that forwards everything to the GUI thread as
// queued signals, runs it and closes the rig. pause(), resume() and cancel() are called from the
// GUI thread and go straight to the engine (thread-safe atomics); the GUI thread never waits.
//
// Destroying a runner while a capture runs cancels it; the thread then ends by itself at the next
// frame boundary (the session stays resumable) and deletes itself, and its late signals go nowhere.
#include <QObject>
#include <QString>
#include <QStringList>
#include <QVector>
#include <memory>
#include <vector>

#include "core/rig/rig.hpp"
#include "core/session/capture_plan.hpp"
#include "devices/api/frame.hpp"
#include "devices/capture/capture_engine.hpp"
#include "devices/capture/capture_setup.hpp"

class QThread;

namespace md::studio {

class CaptureRunner : public QObject {
  Q_OBJECT
public:
  explicit CaptureRunner(QObject* parent = nullptr);
  ~CaptureRunner() override;

  // A new capture (prepareCapture(request)); false when one is already running.
  bool start(const md::capture::CaptureRequest& request, const md::capture::EngineOptions& options = {});
  // Continues an interrupted capture (prepareResume(dir, time_scale)); false when one is running.
  bool startResume(const QString& dir, double time_scale, const md::capture::EngineOptions& options = {});

  void pause();
  void resume();
  void cancel();

  bool isRunning() const { return running_; }
  bool isPaused() const { return paused_; }
  bool isResume() const { return resume_; }
  QString currentDir() const { return dir_; }

  // Frames reach the GUI at most this often (ms); the last frame of the capture always does.
  void setFrameInterval_ms(int ms) { frame_interval_ms_ = ms; }

signals:
  void started(const QString& dir);
  // The rig is open and the session exists: its rig, its plan and which conditions the journal
  // already has (resumed captures).
  void prepared(const QString& dir, const md::Rig& rig, const md::CapturePlan& plan, const QVector<bool>& done);
  void progress(const md::capture::CaptureProgress& progress);
  void conditionStatus(int index, const QString& id, md::capture::ConditionStatus status);
  void frameCaptured(const QString& condition, const md::dev::Frame& frame);
  void paused(const QString& reason);  // "" = by the user
  void resumed();
  // ok: every condition has its HDR image; cancelled: stopped by cancel(); message: the summary or
  // the error; dir: the session folder ("" when the session was never created).
  void finished(bool ok, bool cancelled, const QString& message, const QString& dir);

public:
  struct Shared;  // between the GUI thread and the capture thread (capture_runner.cpp)

private:
  bool launch(std::function<md::capture::PreparedCapture()> prepare, const QString& dir, bool resume,
              const md::capture::EngineOptions& options);
  void onFinished(bool ok, bool cancelled, const QString& message, const QString& dir);

  std::shared_ptr<Shared> shared_;
  bool running_ = false;
  bool paused_ = false;
  bool resume_ = false;
  QString dir_;
  int frame_interval_ms_ = 100;
};

}  // namespace md::studio

Q_DECLARE_METATYPE(md::capture::CaptureProgress)
Q_DECLARE_METATYPE(md::capture::ConditionStatus)
Q_DECLARE_METATYPE(md::CapturePlan)
Q_DECLARE_METATYPE(md::Rig)
