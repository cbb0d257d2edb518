#pragma once
// MosaicCaptureRunner: runs one mosaic capture (devices/mosaic's MosaicCapture) on its own QThread,
// as `microdome mosaic capture` runs it. The capture opens, drives and closes the rig's devices in
// that thread; its observer's calls come back to the GUI thread as queued signals. pause(), resume()
// and cancel() are called from the GUI thread and go straight to the capture (thread-safe); the GUI
// thread never waits.
//
// Destroying a runner while a capture runs cancels it; the thread then ends by itself (the tile
// stays resumable) and its late signals go nowhere.
#include <QObject>
#include <QString>
#include <memory>

#include "devices/mosaic/mosaic_capture.hpp"

namespace md::studio {

class MosaicCaptureRunner : public QObject {
  Q_OBJECT
public:
  explicit MosaicCaptureRunner(QObject* parent = nullptr);
  ~MosaicCaptureRunner() override;

  // False when a capture runs already.
  bool start(const QString& mosaic_dir, const md::mosaic::MosaicCaptureOptions& options);
  void pause();
  void resume();
  void cancel();

  bool isRunning() const { return running_; }
  bool isPaused() const { return paused_; }

signals:
  void progress(const md::mosaic::MosaicProgress& progress);
  void tileState(int index, const QString& id, int state);  // state: md::mosaic::TileState
  void paused(const QString& reason);
  void resumed();
  // ok: every tile captured; cancelled: stopped by cancel(); message: the summary or the error.
  void finished(bool ok, bool cancelled, const QString& message);

public:
  struct Shared;

private:
  std::shared_ptr<Shared> shared_;
  bool running_ = false;
  bool paused_ = false;
};

}  // namespace md::studio

Q_DECLARE_METATYPE(md::mosaic::MosaicProgress)
