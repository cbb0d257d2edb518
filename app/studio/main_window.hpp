#pragma once
// The studio's main window: dockable panels around the session the StudioDocument holds.
//   Log          every module's warnings and errors (widgets/log)
//   Dome         the rig's LEDs, lit for the selected light condition (widgets/domeview)
//   Session      conditions, history, problems of the open session (widgets/session)
//   Image        the selected condition's HDR image or any EXR (widgets/imageview)
//   Capture      set up, run, pause, cancel and resume a capture on a rig (CapturePanel)
//   Devices      the rig's devices, their states, reconnect, the dome's LEDs (DevicePanel)
//   Stage        the Devices panel's Z stage: position, jog, go to, home, stop, speed, focus, autofocus (StagePanel)
//   Fit          the Fit Inspector
//   Mosaic       plan, open, capture and view a mosaic of tiles (MosaicPanel); a tile double-clicked
//                opens its session, the stitched result opens in the Height view
// File ▸ Open Focus Stack… opens the FocusStackDialog (a stack fused on a worker, its depth map and
// the focus curve of a clicked pixel).
// Tools ▸ Calibrate Rig… opens the CalibrationWizard (calibration_wizard.hpp) on the Capture
// panel's rig, with the Devices panel's camera in its live views.
// Menus File / Edit (undo stack) / View (dock toggles, Reset Layout) / Help (About with versions).
// Window geometry, dock layout and recent sessions are kept with QSettings.
// The default layout: Session, Capture, Devices and Stage tabbed at the left; the Dome with the Fit
// Inspector behind it, and the Image panel beside them; the Log below. A pixel clicked in the Image
// panel is inspected in the Fit Inspector, which is raised unless that would hide the image.
#include <QMainWindow>
#include <QPointer>
#include <QStringList>

#include "app/studio/studio_document.hpp"
#include "core/svbrdf/fit.hpp"

class QAction;
class QDockWidget;
class QLabel;
class QMenu;
class QSettings;
class QProgressBar;
class QToolButton;

namespace md::widgets {
class DomeView;
class FitInspector;
class HeightPanel;
class BrdfPanel;
class ImageView;
class LogPanel;
class SessionPanel;
}  // namespace md::widgets

namespace md::studio {
class ProcessRunner;
class CapturePanel;
class DevicePanel;
class FocusStackDialog;
class CalibrationWizard;
struct CalibrationWizardOptions;
class StagePanel;
class MosaicPanel;

struct StudioOptions {
  QString settings_file;  // INI file for QSettings; empty = the user's default settings
  int max_recent = 8;
  // Opening a session whose capture is incomplete asks whether to resume it (tests turn it off;
  // the Capture panel's Resume capture button is offered either way).
  bool ask_resume_capture = true;
};

class MainWindow : public QMainWindow {
  Q_OBJECT
public:
  explicit MainWindow(const StudioOptions& options = {}, QWidget* parent = nullptr);
  ~MainWindow() override;

  // Opens a session folder (adds it to the recent list). Errors go to a message box unless
  // `quiet`, and always to the log; returns false on failure.
  // While a processing step runs, a non-quiet open asks first: cancel the step and open, keep it
  // running and open, or do not open.
  bool openSession(const QString& dir, bool quiet = false);
  // File ▸ Open Image: shows an OpenEXR, PNG, TIFF or JPEG file in the Image panel; a file that
  // cannot be read is explained in a message box (and the log) and the shown image stays.
  void openImage(const QString& file);
  // View ▸ Reset Layout: every panel back in its default place and size (and shown).
  void resetLayout();
  bool newSession(const QString& dir, const QString& sampleName, bool quiet = false);
  // Undoable edits of the open session's sample.
  bool renameSample(const QString& name);
  bool setSampleDescription(const QString& description);

  StudioDocument* document() const { return doc_; }
  md::widgets::LogPanel* logPanel() const { return log_; }
  md::widgets::DomeView* domeView() const { return dome_; }
  md::widgets::SessionPanel* sessionPanel() const { return sessionPanel_; }
  md::widgets::ImageView* imageView() const { return image_; }
  md::widgets::FitInspector* fitInspector() const { return fit_; }
  ProcessRunner* processRunner() const { return runner_; }
  CapturePanel* capturePanel() const { return capturePanel_; }
  DevicePanel* devicePanel() const { return devicePanel_; }
  StagePanel* stagePanel() const { return stagePanel_; }
  MosaicPanel* mosaicPanel() const { return mosaicPanel_; }
  QMenu* processMenu() const { return processMenu_; }
  QMenu* toolsMenu() const { return toolsMenu_; }
  // Tools ▸ Calibrate Rig…: the calibration wizard, made with `options` (their rig file and time
  // scale are the Capture panel's when left empty / at the default), shown; the open one if any.
  CalibrationWizard* openCalibrationWizard(const CalibrationWizardOptions& options);
  CalibrationWizard* openCalibrationWizard();
  CalibrationWizard* calibrationWizard() const;  // the open one, or nullptr
  // The Focus Stack window (made on first use), shown; `dir` non-empty: that stack is opened and fused.
  FocusStackDialog* showFocusStack(const QString& dir = {});
  FocusStackDialog* focusStackDialog() const { return focusStack_; }

  // The processing steps of the Process menu, run on a worker thread on the open session (as
  // `microdome normals`, `fit` and `integrate`). Fit takes `fit` (the menu asks for them in a
  // FitOptionsDialog); ResumeFit continues with the options the interrupted fit recorded. False when
  // no writable session is open or a step is already running.
  enum class Step { Normals, Fit, ResumeFit, Height };
  bool runStep(Step step, const md::svbrdf::FitOptions& fit = {});
  // The open session has an interrupted fit (fit.json with status "running" or "stopped") that
  // Resume Fit can continue.
  bool hasResumableFit() const { return resumableFit_; }
  // The Fit action: asks for the fit's options (the last ones chosen, from the settings), then runs
  // the fit. False when the dialog was cancelled or the step could not start.
  bool fitWithDialog();
  QList<QDockWidget*> docks() const { return docks_; }
  QDockWidget* dock(const QString& objectName) const;
  QMenu* fileMenu() const { return fileMenu_; }
  QMenu* editMenu() const { return editMenu_; }
  QMenu* viewMenu() const { return viewMenu_; }
  QMenu* helpMenu() const { return helpMenu_; }
  QAction* undoAction() const { return undoAction_; }
  QAction* resumeFitAction() const { return resumeFitAction_; }
  QAction* resetLayoutAction() const { return resetLayoutAction_; }
  QAction* redoAction() const { return redoAction_; }
  QStringList recentSessions() const { return recent_; }

  // Writes geometry, dock state and the recent list to QSettings (also done on close).
  void saveSettings();
  // The About text (versions of MicroDome and its libraries, the OpenGL in use).
  QString aboutText() const;

public slots:
  void showAbout();
  void selectCondition(const QString& id, bool loadImage);

protected:
  void closeEvent(QCloseEvent* e) override;
  void showEvent(QShowEvent* e) override;
  void changeEvent(QEvent* e) override;

private:
  void createDocks();
  void createActions();
  void createMenus();
  void retranslate();
  void restoreSettings();
  void addRecent(const QString& dir);
  void rebuildRecentMenu();
  void onSessionChanged();
  bool openSessionAsking(const QString& dir, bool quiet, bool askResume);
  void onCaptureFinished(bool ok, bool cancelled, const QString& message, const QString& dir);
  void onStepFinished(const QString& name, const QString& dir, bool ok, bool cancelled, const QString& message);
  void updateProcessActions();
  void applyDefaultDockSizes();
  // An unblocking message box (deleted when closed) named `objectName`.
  void showMessage(const QString& objectName, const QString& title, const QString& text);
  void updateTitle();
  void updateStatus();
  std::unique_ptr<QSettings> settings() const;

  void newSessionDialog();
  void openSessionDialog();
  void openImageDialog();
  void renameSampleDialog();
  void descriptionDialog();

  StudioOptions options_;
  StudioDocument* doc_;
  md::widgets::LogPanel* log_ = nullptr;
  md::widgets::DomeView* dome_ = nullptr;
  md::widgets::SessionPanel* sessionPanel_ = nullptr;
  md::widgets::ImageView* image_ = nullptr;
  CapturePanel* capturePanel_ = nullptr;
  DevicePanel* devicePanel_ = nullptr;
  StagePanel* stagePanel_ = nullptr;
  MosaicPanel* mosaicPanel_ = nullptr;
  md::widgets::FitInspector* fit_ = nullptr;
  md::widgets::HeightPanel* height_ = nullptr;
  md::widgets::BrdfPanel* brdf_ = nullptr;
  FocusStackDialog* focusStack_ = nullptr;
  QPointer<CalibrationWizard> calibrationWizard_;
  QPointer<QObject> liveCamera_;  // the Devices panel's camera (md::dev::Camera), for the wizard
  QMenu* toolsMenu_ = nullptr;
  QAction* calibrateAction_ = nullptr;
  QList<QDockWidget*> docks_;
  QStringList recent_;

  ProcessRunner* runner_ = nullptr;
  QMenu* processMenu_ = nullptr;
  QAction* normalsAction_ = nullptr;
  QAction* fitAction_ = nullptr;
  QAction* resumeFitAction_ = nullptr;
  QAction* heightAction_ = nullptr;
  QAction* cancelStepAction_ = nullptr;
  QProgressBar* progressBar_ = nullptr;
  QLabel* progressLabel_ = nullptr;
  QToolButton* cancelButton_ = nullptr;
  QMenu* fileMenu_ = nullptr;
  QMenu* recentMenu_ = nullptr;
  QMenu* editMenu_ = nullptr;
  QMenu* viewMenu_ = nullptr;
  QMenu* helpMenu_ = nullptr;
  QAction* newAction_ = nullptr;
  QAction* openAction_ = nullptr;
  QAction* closeAction_ = nullptr;
  QAction* openImageAction_ = nullptr;
  QAction* openFocusStackAction_ = nullptr;
  QAction* exportAction_ = nullptr;
  QAction* quitAction_ = nullptr;
  QAction* undoAction_ = nullptr;
  QAction* redoAction_ = nullptr;
  QAction* renameAction_ = nullptr;
  QAction* describeAction_ = nullptr;
  QAction* resetLayoutAction_ = nullptr;
  QAction* aboutAction_ = nullptr;
  QAction* aboutQtAction_ = nullptr;
  QAction* clearRecentAction_ = nullptr;
  QLabel* sessionStatus_ = nullptr;
  QLabel* logStatus_ = nullptr;
  QByteArray defaultState_;  // the docks as createDocks() placed them (View ▸ Reset Layout)
  QString shownDir_;          // the session the panels show (a reload of it keeps the Image panel)
  QString shownCondition_;
  QString userImage_;         // the file File ▸ Open Image asked for (its failure gets a message box)
  bool resumableFit_ = false;
  bool restoredState_ = false;
  bool shownOnce_ = false;
};

}  // namespace md::studio
