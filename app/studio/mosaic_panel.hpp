#pragma once
// MosaicPanel (the studio's Mosaic dock): plans, opens, captures and shows a mosaic (a folder of
// tile sessions, core/mosaic; docs/mosaic.md) in a MosaicView (widgets/mosaicview).
//   Plan      the region drawn over the stage's travel (or an overview image) as a rectangle or a
//             polygon, the overlap, the visiting order and the focus mode; the tile size and pitch
//             come from the rig's camera (the Capture panel's rig). The tiles appear at once
//             (md::mosaic::makePlan) with their count, rows and columns, the total travel and an
//             estimated capture time; bad input shows the core's error beside the field it is
//             about (region, overlap, travel, focus). Create writes the mosaic folder.
//   Mosaic    an open mosaic's tiles coloured by their state (derived from their folders on a
//             worker thread, again whenever the journal or the tiles folder change), the count of
//             each state; a double-click on a tile opens its session in the studio.
//   Capture   Capture / Pause / Resume / Cancel of the mosaic's capture on the rig
//             (devices/mosaic's MosaicCapture on its own thread, when that area is built),
//             progress with the tile index and the ETA.
//   Stitched  when MOSAIC/stitched/ exists: Open in Height View (the stitched session opened in
//             the studio, its heights in the Height view), the DeepZoom pyramid's path and a
//             preview from one of its levels.
#include <QDateTime>
#include <QImage>
#include <QPointer>
#include <QPolygonF>
#include <QRectF>
#include <QString>
#include <QWidget>
#include <memory>
#include <optional>
#include <vector>

#include "core/mosaic/plan.hpp"

class QComboBox;
class QDoubleSpinBox;
class QFileSystemWatcher;
class QGroupBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QTimer;
class QToolButton;

namespace md::mosaic {
struct TileStatus;
}
namespace md::widgets {
class MosaicView;
}

namespace md::studio {

class CapturePanel;
class DevicePanel;
class MosaicCaptureRunner;

// The camera field a rig file gives (its simulated scene's size and pitch, or the camera's
// width/height/pixel_pitch_um settings; the camera model's defaults otherwise, said in `note`),
// its stage's XY speed and settle time for the estimate, and the simulated stage's XY travel. md::InputError for an unreadable file.
struct RigField {
  int width = 0, height = 0;
  double pitch_um = 0;
  double xy_speed_mm_s = 2.0;  // the stage's xy_speed_um_s (or speed_um_s) / 1000
  double settle_s = 0.02;
  double autofocus_s = 0;      // one autofocus: 25 frames of settle, exposure and readout
  // The stage's XY travel when the rig says it (the simulated stage's x/y_min/max_um, or its
  // defaults); none for other stages (the plan's default then).
  std::optional<md::mosaic::StageTravel> travel;
  std::string note;  // "" when the rig gave every figure
};
RigField rigField(const QString& rig_file);

// The estimated capture time (s) of a plan: per tile `per_tile_s` (the capture plan's time) plus,
// with autofocus, `autofocus_s`; the XY travel at `xy_speed_mm_s` and a settle per move.
double estimatedMosaicSeconds(const md::mosaic::Plan& plan, double per_tile_s, double xy_speed_mm_s, double settle_s,
                              double autofocus_s);

// The DeepZoom pyramid's picture at its largest level no wider or taller than `max_side` px,
// composed from that level's tiles (a null image when the .dzi cannot be read).
QImage deepZoomPreview(const QString& dzi_file, int max_side = 512);

class MosaicPanel : public QWidget {
  Q_OBJECT
public:
  explicit MosaicPanel(QWidget* parent = nullptr);
  ~MosaicPanel() override;

  md::widgets::MosaicView* view() const { return view_; }

  // ---- the plan's inputs (what the widgets hold) ----
  // The rig whose camera gives the tile size and pitch (empty: the default rig).
  void setRigFile(const QString& path);
  QString rigFile() const { return rig_file_; }
  // Overrides the rig's field (tests, or a rig whose camera size is known only when open).
  void setField(int width_px, int height_px, double pitch_um);
  void setTravel(const md::mosaic::StageTravel& t);
  md::mosaic::StageTravel travel() const;
  void setOverlap(double fraction);
  double overlap() const;
  void setOrder(md::mosaic::VisitOrder o);
  void setFocus(const md::mosaic::FocusSpec& f);
  // The region (mm, sample frame); as drawing it in the view does, it plans at once.
  void setRegion(const md::mosaic::Region& r);
  bool hasRegion() const { return region_.has_value(); }
  // An image under the plan covering `extent_mm` (empty: fitted into the stage travel).
  bool loadOverview(const QString& file, const QRectF& extent_mm = {});

  // ---- the plan ----
  md::mosaic::PlanOptions planOptions() const;
  bool hasPlan() const { return plan_.has_value(); }
  const md::mosaic::Plan* plan() const { return plan_ ? &*plan_ : nullptr; }
  QString planError() const { return plan_error_; }  // the core's message, "" when the plan is good
  QString summaryText() const;
  double estimate_s() const { return estimate_s_; }
  // Writes the planned mosaic into `dir` (a new folder) and opens it. False with the reason in
  // lastMessage().
  bool createMosaic(const QString& dir);

  // ---- an open mosaic ----
  bool openMosaic(const QString& dir);
  void closeMosaic();
  QString mosaicDir() const { return mosaic_dir_; }
  bool isRefreshing() const { return refreshing_; }
  int refreshCount() const { return refresh_count_; }  // state reads finished since opening
  // Reads the tiles' states again (on a worker).
  void refresh();
  // The tile's session folder, when it has a session ("" and a message otherwise); emits
  // openSessionRequested.
  bool openTile(const QString& id);
  QString stitchedDir() const;  // "" without MOSAIC/stitched/session.json
  QString dziFile() const { return dzi_file_; }
  QImage previewImage() const { return preview_image_; }
  bool openStitched();
  // The stitched preview as the view's overview, at the mosaic canvas's place in mm (the tiles are
  // drawn over it); false without a preview.
  bool showStitchedOverview();

  // ---- capture ----
  // Each tile is captured with the Capture panel's rig, capture plan, time scale and engine options;
  // the Device panel's devices are closed for the capture and opened again afterwards.
  void setCapturePanel(CapturePanel* panel);
  void setDevicePanel(DevicePanel* panel);
  bool captureAvailable() const;  // built with devices/mosaic
  bool startCapture();
  void pauseCapture();
  void resumeCapture();
  void cancelCapture();
  bool isCapturing() const;
  bool isCapturePaused() const;
  // Without a Capture panel: the rig file (setRigFile), this capture plan ("standard" or a plan
  // file) and time scale.
  void setCapturePlan(const QString& plan) { capture_plan_ = plan; }
  void setTimeScale(double scale) { time_scale_ = scale; }
  MosaicCaptureRunner* captureRunner() const { return capture_; }
  int captureTileIndex() const { return capture_tile_index_; }  // -1 before the first tile
  QProgressBar* progressBar() const { return progress_; }

  QString lastMessage() const { return message_; }

signals:
  void openSessionRequested(const QString& dir);   // a tile's session
  void openStitchedRequested(const QString& dir);  // MOSAIC/stitched, shown in the Height view
  void mosaicOpened(const QString& dir);
  void statesRefreshed();
  void previewReady();  // the DeepZoom preview was read

protected:
  void changeEvent(QEvent* e) override;

private:
  void replan();
  void showPlanError(const QString& field, const QString& text);
  void clearPlanErrors();
  void updateRegionInfo();
  void updateField();
  void updateFocusFields();
  void updateButtons();
  void updateCounts();
  void updateStitched();
  void onStates(const std::vector<md::mosaic::TileStatus>& states, const QString& error);
  void watchMosaic();
  void pollJournal();
  void fillPlanFields(const md::mosaic::PlanOptions& o);
  void setPlanEditable(bool on);
  void setMessage(const QString& m);
  void launchCapture();
  void onCaptureFinished(bool ok, bool cancelled, const QString& message);
  void retranslate();

  md::widgets::MosaicView* view_ = nullptr;
  QString rig_file_;
  RigField field_;
  bool field_overridden_ = false;
  std::optional<md::mosaic::Region> region_;
  std::optional<md::mosaic::Plan> plan_;
  QString plan_error_, message_;
  double estimate_s_ = 0;
  double per_tile_s_ = 0;
  double time_scale_ = 1.0;
  QString capture_plan_ = QStringLiteral("standard");
  QPointer<CapturePanel> capture_panel_;
  QPointer<DevicePanel> device_panel_;
  QMetaObject::Connection release_connection_;
  int capture_tile_index_ = -1;

  QString mosaic_dir_;
  bool refreshing_ = false, refresh_again_ = false;
  int refresh_count_ = 0;
  qint64 journal_size_ = -1;
  QString dzi_file_;
  QDateTime dzi_stamp_;
  QImage preview_image_;
  QFileSystemWatcher* watcher_ = nullptr;
  QTimer* poll_ = nullptr;
  MosaicCaptureRunner* capture_ = nullptr;

  // plan
  QGroupBox* plan_box_ = nullptr;
  QLabel* field_label_ = nullptr;
  QLabel* field_info_ = nullptr;
  QLabel* field_error_ = nullptr;
  QLabel* travel_label_ = nullptr;
  QDoubleSpinBox* travel_spin_[4] = {};  // x min, x max, y min, y max (mm)
  QLabel* travel_error_ = nullptr;
  QLabel* region_label_ = nullptr;
  QToolButton* rect_tool_ = nullptr;
  QToolButton* polygon_tool_ = nullptr;
  QToolButton* select_tool_ = nullptr;
  QToolButton* fit_view_ = nullptr;
  QToolButton* overview_button_ = nullptr;
  QLabel* region_info_ = nullptr;
  QLabel* region_error_ = nullptr;
  QLabel* overlap_label_ = nullptr;
  QDoubleSpinBox* overlap_spin_ = nullptr;
  QLabel* overlap_error_ = nullptr;
  QLabel* order_label_ = nullptr;
  QComboBox* order_combo_ = nullptr;
  QLabel* focus_label_ = nullptr;
  QComboBox* focus_combo_ = nullptr;
  QDoubleSpinBox* focus_z_ = nullptr;
  QLineEdit* focus_points_ = nullptr;
  QLabel* focus_error_ = nullptr;
  QLabel* summary_ = nullptr;
  QLabel* out_label_ = nullptr;
  QLineEdit* out_edit_ = nullptr;
  QToolButton* out_browse_ = nullptr;
  QPushButton* create_ = nullptr;
  // mosaic
  QGroupBox* mosaic_box_ = nullptr;
  QPushButton* open_ = nullptr;
  QPushButton* new_plan_ = nullptr;
  QLabel* mosaic_info_ = nullptr;
  QLabel* counts_ = nullptr;
  QPushButton* capture_start_ = nullptr;
  QPushButton* capture_pause_ = nullptr;
  QPushButton* capture_resume_ = nullptr;
  QPushButton* capture_cancel_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QLabel* message_label_ = nullptr;
  // stitched
  QGroupBox* stitched_box_ = nullptr;
  QPushButton* open_stitched_ = nullptr;
  QPushButton* stitched_overview_ = nullptr;
  QLabel* dzi_label_ = nullptr;
  QLabel* preview_ = nullptr;
};

}  // namespace md::studio
