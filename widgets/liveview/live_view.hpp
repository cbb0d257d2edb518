#pragma once
// LiveView: a camera's stream on screen, for focusing and setting the exposure before a capture.
//   - Start / Stop run the camera's stream (Camera::startStream / stopStream); frames arrive through
//     Camera::frameReady in the GUI thread and are converted (LiveFrameConverter, frame_converter.hpp)
//     on a worker thread. One conversion runs at a time; a frame that arrives meanwhile waits, and a
//     newer one replaces it (a "display drop", counted apart from the camera's own losses).
//   - Zoom and pan: the wheel zooms around the cursor, a left drag pans, "1:1" shows one frame pixel
//     per screen pixel, "Fit" the whole frame. Zoomed out, the frame is decimated before conversion.
//   - Histogram per channel (log scale), clipped pixels (at the format's maximum code) in magenta,
//     a focus measure of a region (default: the central quarter) with its last 100 values, the
//     displayed frame rate, dropped-frame counters and a scale bar (setPixelPitch_um).
//   - Exposure and gain boxes set the camera's properties as they change (limits from the camera).
//   - Snapshot saves the last raw frame: .exr as linear float (md::writeExr), .tif/.tiff/.png as
//     16 bits (the format's codes scaled to 0..65535).
//   - showFrame() shows a frame that did not come from the stream (the capture engine's frames).
// The GUI thread never waits on the worker; destroying the view while it converts is safe.
#include <QFutureWatcher>
#include <QImage>
#include <QPointer>
#include <QRect>
#include <QVector>
#include <QWidget>
#include <deque>
#include <functional>
#include <optional>

#include "devices/api/camera.hpp"
#include "widgets/liveview/frame_converter.hpp"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QTimer;

namespace md::widgets {

// The QImage of a converted picture (shares its pixels; Format_RGB32). Null for an empty one.
QImage toQImage(const LiveImage& live);

enum class FocusMeasure { Tenengrad = 0, LaplacianVariance = 1 };

class LiveCanvas;
class LiveHistogram;
class LiveFocusPlot;

class LiveView : public QWidget {
  Q_OBJECT
public:
  static constexpr int kFocusHistoryLength = 100;

  explicit LiveView(QWidget* parent = nullptr);
  // Stops the stream if this view started it; does not wait for a running conversion.
  ~LiveView() override;

  // The camera to show (not owned; may be nullptr). A stream this view started on the previous
  // camera is stopped.
  void setCamera(md::dev::Camera* camera);
  md::dev::Camera* camera() const { return camera_.data(); }

  // Shows a frame that did not come from the stream (e.g. the capture engine's last frame);
  // converted like a stream frame.
  void showFrame(const md::dev::Frame& frame);

  // Saves the last raw frame; the format follows the suffix (.exr: linear float RGB, or Y for
  // mono; .tif, .tiff, .png: 16-bit). Blocks while writing (the Snapshot button writes on a worker).
  // False with the reason in `error` when there is no frame or the file cannot be written.
  bool saveSnapshot(const QString& path, QString* error = nullptr) const;
  // The same for any frame, thread-safe. pixel_pitch_um > 0 is recorded in the EXR's attributes.
  static bool writeSnapshot(const md::dev::Frame& frame, const QString& path, double pixel_pitch_um,
                            QString* error = nullptr);

  // Object-side size of a frame pixel in µm; <= 0 (the default) hides the scale bar.
  void setPixelPitch_um(double um);
  double pixelPitch_um() const { return pitch_um_; }

  void setClippedOverlay(bool on);
  bool clippedOverlay() const { return overlay_; }
  void setFocusMeasure(FocusMeasure m);
  FocusMeasure focusMeasure() const { return measure_; }
  // Frame pixels; an empty rectangle means the central quarter.
  void setFocusRoi(const QRect& roi);
  QRect focusRoi() const { return focus_roi_; }

  // Device pixels per frame pixel.
  double zoom() const;
  void setZoom(double zoom);  // around the view's centre; leaves Fit mode
  bool isFitMode() const;
  // The frame point (frame pixels) at the centre of the view.
  QPointF viewCentre() const;

  // Counters and results (for tests and the status line).
  quint64 displayedFrameCount() const { return displayed_; }  // new frames shown (stream or showFrame)
  quint64 receivedFrameCount() const { return received_; }
  quint64 displayDrops() const { return display_drops_; }
  quint64 cameraDrops() const;  // the camera's failed + underruns + missing ids (StreamStatistics)
  double lastFps() const { return fps_; }  // displayed frames per second over the last second
  // The selected measure's last values (oldest first, at most kFocusHistoryLength).
  QVector<double> focusHistory() const;
  const LiveImage& lastImage() const { return live_; }
  QImage displayedImage() const { return image_; }
  const md::dev::Frame& lastFrame() const { return last_raw_; }
  bool hasFrame() const { return !last_raw_.empty(); }
  bool isConverting() const { return busy_; }
  // True when the frame on screen came from showFrame() rather than the stream.
  bool isShowingStillFrame() const { return still_; }
  QWidget* canvas() const;

public slots:
  void startStream();
  void stopStream();
  void fitToWindow();
  void showOneToOne();
  // Asks for a file name, then saves on a worker (snapshotSaved / snapshotFailed).
  void snapshot();

signals:
  void frameDisplayed(quint64 sequence);
  void snapshotSaved(const QString& path);
  void snapshotFailed(const QString& path, const QString& message);

protected:
  void changeEvent(QEvent* e) override;

private:
  struct Job {
    md::dev::Frame frame;
    bool is_new = true;  // false: the same frame again with new options (zoom, overlay, region)
    bool still = false;  // not from the stream
  };
  struct Result {
    LiveImage live;
    QImage image;
    QString error;
    quint64 sequence = 0;
    bool is_new = true;
    bool still = false;
  };

  void onFrame(const md::dev::Frame& frame, bool still);
  void enqueue(Job job);
  void submit(Job job);
  void onConverted();
  void reconvert();
  ConvertOptions currentOptions(const md::dev::Frame& frame) const;
  void onPropertyChanged(const md::dev::Property& p);
  void onDeviceError(const md::dev::DeviceError& e);
  void loadRanges();
  void updateControls();
  void updateStatus();
  void updateFps();
  void retranslate();

  QPointer<md::dev::Camera> camera_;
  bool want_stream_ = false;  // Start was pressed (and not Stop): a camera that replaces this one streams too
  // Calls the camera in its own thread (the Device threading contract); *request gets the request
  // id when that thread is this one. The camera's owner keeps it alive while it is set here.
  void onCamera(std::function<quint64(md::dev::Camera&)> fn, quint64* request = nullptr);
  QList<QMetaObject::Connection> connections_;
  bool started_stream_ = false;

  md::dev::Frame last_raw_;
  LiveImage live_;
  QImage image_;
  bool still_ = false;
  bool busy_ = false;
  std::optional<Job> pending_;
  QFutureWatcher<Result>* watcher_;
  QFutureWatcher<QString>* snapshot_watcher_;
  QString snapshot_path_;
  QString last_error_;

  quint64 received_ = 0, displayed_ = 0, display_drops_ = 0;
  double fps_ = 0.0;
  std::deque<qint64> display_times_ms_;
  struct FocusSample {
    double tenengrad, laplacian_variance;
  };
  std::deque<FocusSample> focus_history_;

  double pitch_um_ = 0.0;
  bool overlay_ = true;
  FocusMeasure measure_ = FocusMeasure::Tenengrad;
  QRect focus_roi_;
  quint64 exposure_request_ = 0, gain_request_ = 0;
  bool updating_ = false;

  LiveCanvas* canvas_;
  LiveHistogram* histogram_;
  LiveFocusPlot* focus_plot_;
  QPushButton* start_;
  QPushButton* stop_;
  QPushButton* fit_;
  QPushButton* one_to_one_;
  QPushButton* snapshot_;
  QCheckBox* overlay_box_;
  QComboBox* measure_combo_;
  QLabel* exposure_label_;
  QDoubleSpinBox* exposure_;
  QLabel* gain_label_;
  QDoubleSpinBox* gain_;
  QLabel* fps_label_;
  QLabel* drops_label_;
  QLabel* focus_label_;
  QLabel* status_;
  QTimer* status_timer_;
};

}  // namespace md::widgets
