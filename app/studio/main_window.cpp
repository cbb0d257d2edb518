#include "app/studio/main_window.hpp"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QShowEvent>
#include <QDir>
#include <QDockWidget>
#include <QFutureWatcher>
#include <QtConcurrent>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QLabel>
#include <QLocale>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QTimer>
#include <QToolButton>
#include <QScrollArea>
#include <QSettings>
#include <QStatusBar>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "app/studio/calibration_wizard.hpp"
#include "app/studio/capture_panel.hpp"
#include "app/studio/device_panel.hpp"
#include "app/studio/export_dialog.hpp"
#include "app/studio/focus_stack_dialog.hpp"
#include "app/studio/mosaic_panel.hpp"
#include "app/studio/process_runner.hpp"
#include "app/studio/stage_panel.hpp"
#include "devices/api/camera.hpp"
#include "devices/capture/capture_setup.hpp"
#include "app/studio/versions.hpp"
#include "core/height/height_session.hpp"
#include "core/normals/normals_session.hpp"
#include "core/svbrdf/fit.hpp"
#include "core/svbrdf/model.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "widgets/brdfview/brdf_view.hpp"
#include "widgets/relightview/relight_view.hpp"
#include "widgets/heightview/height_panel.hpp"
#include "widgets/domeview/dome_view.hpp"
#include "widgets/fitview/fit_inspector.hpp"
#include "widgets/fitview/fit_options_dialog.hpp"
#include "widgets/imageview/image_view.hpp"
#include "widgets/materialedit/material_editor.hpp"
#include "widgets/log/core_text.hpp"
#include "widgets/log/log_panel.hpp"
#include "widgets/session/session_panel.hpp"

// The studio's resources (studio.qrc: the window icon, the calibration diagrams) are compiled into
// this static library; registering them here keeps them from depending on the linker keeping the
// library's unreferenced resource object.
static void initStudioResources() { Q_INIT_RESOURCE(studio); }

namespace md::studio {

MainWindow::MainWindow(const StudioOptions& options, QWidget* parent)
    : QMainWindow(parent), options_(options), doc_(new StudioDocument(this)) {
  setObjectName(QStringLiteral("microdomeStudio"));
  initStudioResources();
  setWindowIcon(QIcon(QStringLiteral(":/studio/icons/microdome.svg")));
  setDockNestingEnabled(true);
  // Every panel is a dock; the central widget is an empty, hidden placeholder (QMainWindow needs
  // one), so the docks share the whole window.
  auto* central = new QWidget(this);
  central->setObjectName(QStringLiteral("centralPlaceholder"));
  central->hide();
  setCentralWidget(central);

  createDocks();
  createActions();
  createMenus();
  sessionStatus_ = new QLabel(this);
  logStatus_ = new QLabel(this);
  statusBar()->addWidget(sessionStatus_, 1);
  progressLabel_ = new QLabel(this);
  progressLabel_->setObjectName(QStringLiteral("progressLabel"));
  progressBar_ = new QProgressBar(this);
  progressBar_->setObjectName(QStringLiteral("progressBar"));
  progressBar_->setRange(0, 1000);
  progressBar_->setMaximumWidth(220);
  progressBar_->setTextVisible(false);
  cancelButton_ = new QToolButton(this);
  cancelButton_->setDefaultAction(cancelStepAction_);
  statusBar()->addPermanentWidget(progressLabel_);
  statusBar()->addPermanentWidget(progressBar_);
  statusBar()->addPermanentWidget(cancelButton_);
  progressLabel_->hide();
  progressBar_->hide();
  cancelButton_->hide();
  statusBar()->addPermanentWidget(logStatus_);

  connect(doc_, &StudioDocument::sessionChanged, this, &MainWindow::onSessionChanged);
  connect(doc_, &StudioDocument::sampleChanged, this, [this] {
    sessionPanel_->refresh();
    updateTitle();
  });
  connect(doc_, &StudioDocument::editFailed, this, [this](const QString& m) { statusBar()->showMessage(m, 8000); });
  connect(log_, &widgets::LogPanel::countsChanged, this, &MainWindow::updateStatus);
  connect(runner_, &ProcessRunner::started, this, [this](const QString& name) {
    progressLabel_->setText(tr("%1: starting").arg(name));
    progressBar_->setValue(0);
    progressLabel_->show();
    progressBar_->show();
    cancelButton_->show();
    updateProcessActions();
  });
  connect(runner_, &ProcessRunner::progress, this, [this](double f, const QString& text, double eta) {
    progressBar_->setValue(static_cast<int>(std::lround(std::clamp(f, 0.0, 1.0) * 1000)));
    QString label = tr("%1: %2 %").arg(runner_->currentName()).arg(QLocale().toString(100.0 * f, 'f', 0));
    if (!text.isEmpty()) label += QStringLiteral(" · ") + widgets::coreText(text);
    if (eta >= 0) label += QStringLiteral(" · ") + (eta < 90 ? tr("%1 s left").arg(QLocale().toString(eta, 'f', 0)) : tr("%1 min left").arg(QLocale().toString(eta / 60, 'f', 0)));
    progressLabel_->setText(label);
  });
  connect(runner_, &ProcessRunner::finished, this, &MainWindow::onStepFinished);
  connect(sessionPanel_, &widgets::SessionPanel::conditionSelected, this,
          [this](const QString& id) { selectCondition(id, false); });
  connect(sessionPanel_, &widgets::SessionPanel::conditionActivated, this,
          [this](const QString& id) { selectCondition(id, true); });
  // A pixel clicked in the Image panel is inspected in the Fit Inspector (when the session has a
  // fit), which is raised unless it shares a tab with the Image panel (raising it would hide the
  // image clicked on); a basis double-clicked there shows its weight map in the Image panel.
  connect(image_, &widgets::ImageView::pixelClicked, this, [this](int x, int y) {
    if (!fit_->hasFit()) return;
    fit_->inspectPixel(x, y);
    QDockWidget* fitDock = dock(QStringLiteral("fitDock"));
    QDockWidget* imageDock = dock(QStringLiteral("imageDock"));
    fitDock->show();
    if (tabifiedDockWidgets(imageDock).contains(fitDock))
      statusBar()->showMessage(tr("Pixel (%1, %2) is inspected in the Fit Inspector tab.").arg(x).arg(y), 8000);
    else
      fitDock->raise();
  });
  connect(image_, &widgets::ImageView::loadFailed, this, [this](const QString& path, const QString& message) {
    statusBar()->showMessage(tr("Could not open %1").arg(QFileInfo(path).fileName()), 10000);
    if (path != userImage_) return;
    userImage_.clear();
    showMessage(QStringLiteral("openImageError"), tr("Open Image"), tr("Could not open the image:\n%1").arg(message));
  });
  connect(image_, &widgets::ImageView::imageLoaded, this, [this](const QString& path) {
    if (path == userImage_) userImage_.clear();
  });
  connect(fit_, &widgets::FitInspector::mapRequested, this, [this](const cv::Mat& map, const QString& title) {
    image_->setImage(map, title);
    image_->autoExpose();
    dock(QStringLiteral("imageDock"))->show();
    dock(QStringLiteral("imageDock"))->raise();
  });
  connect(sessionPanel_, &widgets::SessionPanel::checkFinished, this, [this](int problems) {
    if (problems > 0) statusBar()->showMessage(tr("The session has %n problem(s); see the Session panel.", "", problems), 8000);
  });

  retranslate();
  resize(1400, 900);
  defaultState_ = saveState();
  restoreSettings();
  onSessionChanged();
}

// The document (a child) is deleted after this body, with its undo stack, whose destructor clears
// the stack and signals indexChanged: with undo history left, that reached retranslate() on a half
// destroyed window and crashed on exit. The stack's signals are cut from this window first.
MainWindow::~MainWindow() {
  doc_->undoStack()->disconnect(this);
  doc_->disconnect(this);
}

void MainWindow::createDocks() {
  auto makeDock = [this](QWidget* content, const char* name, Qt::DockWidgetArea area) {
    auto* d = new QDockWidget(this);
    d->setObjectName(QLatin1String(name));
    d->setWidget(content);
    d->setFeatures(QDockWidget::DockWidgetClosable | QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
    addDockWidget(area, d);
    docks_ << d;
    return d;
  };
  sessionPanel_ = new widgets::SessionPanel(this);
  dome_ = new widgets::DomeView(this);
  image_ = new widgets::ImageView(this);
  log_ = new widgets::LogPanel(this);
  capturePanel_ = new CapturePanel(this);
  devicePanel_ = new DevicePanel(this);
  stagePanel_ = new StagePanel(this);
  stagePanel_->setDevicePanel(devicePanel_);
  fit_ = new widgets::FitInspector(this);
  height_ = new widgets::HeightPanel(this);
  brdf_ = new widgets::BrdfPanel(this);
  capturePanel_->setDomeView(dome_);
  capturePanel_->setDevicePanel(devicePanel_);
  devicePanel_->setDomeView(dome_);
  devicePanel_->setRigFile(capturePanel_->rigFile());
  connect(capturePanel_, &CapturePanel::rigFileChanged, devicePanel_, &DevicePanel::setRigFile);
  connect(devicePanel_, &DevicePanel::liveCamera, capturePanel_, &CapturePanel::setLiveCamera);
  connect(devicePanel_, &DevicePanel::liveCamera, this, [this](md::dev::Camera* c) { liveCamera_ = c; });
  connect(capturePanel_, &CapturePanel::captureFinished, this, &MainWindow::onCaptureFinished);
  mosaicPanel_ = new MosaicPanel(this);
  mosaicPanel_->setCapturePanel(capturePanel_);
  mosaicPanel_->setDevicePanel(devicePanel_);
  connect(mosaicPanel_, &MosaicPanel::openSessionRequested, this, [this](const QString& dir) { openSession(dir); });
  connect(mosaicPanel_, &MosaicPanel::openStitchedRequested, this, [this](const QString& dir) {
    if (!openSession(dir)) return;
    dock(QStringLiteral("heightDock"))->show();
    dock(QStringLiteral("heightDock"))->raise();
  });

  QDockWidget* session = makeDock(sessionPanel_, "sessionDock", Qt::LeftDockWidgetArea);
  // the capture and device panels scroll, so their controls do not set the window's minimum size
  auto scrolled = [this](QWidget* content) {
    auto* area = new QScrollArea(this);
    area->setObjectName(content->objectName() + QStringLiteral("Scroll"));
    area->setWidget(content);
    area->setWidgetResizable(true);
    area->setFrameShape(QFrame::NoFrame);
    return area;
  };
  QDockWidget* capture = makeDock(scrolled(capturePanel_), "captureDock", Qt::LeftDockWidgetArea);
  QDockWidget* devices = makeDock(scrolled(devicePanel_), "deviceDock", Qt::LeftDockWidgetArea);
  QDockWidget* stage = makeDock(scrolled(stagePanel_), "stageDock", Qt::LeftDockWidgetArea);
  QDockWidget* mosaic = makeDock(scrolled(mosaicPanel_), "mosaicDock", Qt::LeftDockWidgetArea);
  QDockWidget* dome = makeDock(dome_, "domeDock", Qt::RightDockWidgetArea);
  QDockWidget* image = makeDock(image_, "imageDock", Qt::RightDockWidgetArea);
  QDockWidget* fit = makeDock(fit_, "fitDock", Qt::RightDockWidgetArea);
  // the height and BRDF panels scroll too: their controls would otherwise widen the window
  QDockWidget* heightDock = makeDock(scrolled(height_), "heightDock", Qt::RightDockWidgetArea);
  QDockWidget* brdfDock = makeDock(scrolled(brdf_), "brdfDock", Qt::RightDockWidgetArea);
  QDockWidget* log = makeDock(log_, "logDock", Qt::BottomDockWidgetArea);
  tabifyDockWidget(session, capture);
  tabifyDockWidget(capture, devices);
  tabifyDockWidget(devices, stage);
  tabifyDockWidget(stage, mosaic);
  session->raise();
  splitDockWidget(dome, image, Qt::Horizontal);
  tabifyDockWidget(dome, fit);  // not with the Image panel: an inspected pixel stays in view
  tabifyDockWidget(fit, heightDock);
  tabifyDockWidget(heightDock, brdfDock);
  // Relight: the session's fit relit interactively, and RTI files made elsewhere (File > Open RTI...).
  auto* relight = new widgets::RelightView(this);
  QDockWidget* relightDock = makeDock(scrolled(relight), "relightDock", Qt::RightDockWidgetArea);
  relightDock->setWindowTitle(relight->windowTitle());
  connect(relight, &QWidget::windowTitleChanged, relightDock, &QDockWidget::setWindowTitle);
  tabifyDockWidget(brdfDock, relightDock);
  connect(doc_, &StudioDocument::sessionChanged, relight, [this, relight] { relight->setSession(doc_->isOpen() ? doc_->dir() : QString()); });
  connect(relight->openRtiAction(), &QAction::triggered, relightDock, [relightDock] {
    relightDock->show();
    relightDock->raise();
  });
  // Materials: edits of the fit (results/edits.json), relit live in the Relight tab.
  auto* materials = new widgets::MaterialEditor(this);
  QDockWidget* materialsDock = makeDock(scrolled(materials), "materialsDock", Qt::LeftDockWidgetArea);
  materialsDock->setWindowTitle(materials->windowTitle());
  connect(materials, &QWidget::windowTitleChanged, materialsDock, &QDockWidget::setWindowTitle);
  tabifyDockWidget(mosaic, materialsDock);
  connect(doc_, &StudioDocument::sessionChanged, materials, [this, materials] { materials->setSession(doc_->isOpen() ? doc_->dir() : QString()); });
  connect(materials, &widgets::MaterialEditor::svbrdfEdited, relight, &widgets::RelightView::setSvbrdf);
  dome->raise();
  (void)log;
}

void MainWindow::createActions() {
  runner_ = new ProcessRunner(this);
  normalsAction_ = new QAction(this);
  normalsAction_->setObjectName(QStringLiteral("normalsAction"));
  connect(normalsAction_, &QAction::triggered, this, [this] { runStep(Step::Normals); });
  fitAction_ = new QAction(this);
  fitAction_->setObjectName(QStringLiteral("fitAction"));
  connect(fitAction_, &QAction::triggered, this, [this] { fitWithDialog(); });
  resumeFitAction_ = new QAction(this);
  resumeFitAction_->setObjectName(QStringLiteral("resumeFitAction"));
  connect(resumeFitAction_, &QAction::triggered, this, [this] { runStep(Step::ResumeFit); });
  heightAction_ = new QAction(this);
  heightAction_->setObjectName(QStringLiteral("heightAction"));
  connect(heightAction_, &QAction::triggered, this, [this] { runStep(Step::Height); });
  cancelStepAction_ = new QAction(this);
  cancelStepAction_->setObjectName(QStringLiteral("cancelStepAction"));
  connect(cancelStepAction_, &QAction::triggered, runner_, &ProcessRunner::cancel);

  newAction_ = new QAction(this);
  newAction_->setShortcut(QKeySequence::New);
  connect(newAction_, &QAction::triggered, this, &MainWindow::newSessionDialog);
  openAction_ = new QAction(this);
  openAction_->setShortcut(QKeySequence::Open);
  connect(openAction_, &QAction::triggered, this, &MainWindow::openSessionDialog);
  closeAction_ = new QAction(this);
  closeAction_->setShortcut(QKeySequence::Close);
  connect(closeAction_, &QAction::triggered, doc_, &StudioDocument::close);
  openImageAction_ = new QAction(this);
  connect(openImageAction_, &QAction::triggered, this, &MainWindow::openImageDialog);
  openFocusStackAction_ = new QAction(this);
  openFocusStackAction_->setObjectName(QStringLiteral("openFocusStackAction"));
  connect(openFocusStackAction_, &QAction::triggered, this, [this] { showFocusStack(); });
  exportAction_ = new QAction(this);
  exportAction_->setObjectName(QStringLiteral("exportAction"));
  connect(exportAction_, &QAction::triggered, this, [this] {
    if (!doc_->isOpen()) return;
    auto* d = new ExportDialog(doc_->dir(), this);
    d->setAttribute(Qt::WA_DeleteOnClose);
    d->show();
  });
  quitAction_ = new QAction(this);
  quitAction_->setShortcut(QKeySequence::Quit);
  quitAction_->setMenuRole(QAction::QuitRole);
  connect(quitAction_, &QAction::triggered, this, &MainWindow::close);
  clearRecentAction_ = new QAction(this);
  connect(clearRecentAction_, &QAction::triggered, this, [this] {
    recent_.clear();
    rebuildRecentMenu();
    saveSettings();
  });

  QUndoStack* stack = doc_->undoStack();
  undoAction_ = new QAction(this);
  undoAction_->setShortcut(QKeySequence::Undo);
  undoAction_->setObjectName(QStringLiteral("undoAction"));
  connect(undoAction_, &QAction::triggered, stack, &QUndoStack::undo);
  redoAction_ = new QAction(this);
  redoAction_->setShortcut(QKeySequence::Redo);
  redoAction_->setObjectName(QStringLiteral("redoAction"));
  connect(redoAction_, &QAction::triggered, stack, &QUndoStack::redo);
  auto updateUndo = [this] { retranslate(); };
  connect(stack, &QUndoStack::canUndoChanged, this, updateUndo);
  connect(stack, &QUndoStack::canRedoChanged, this, updateUndo);
  connect(stack, &QUndoStack::indexChanged, this, updateUndo);

  renameAction_ = new QAction(this);
  renameAction_->setShortcut(QKeySequence(Qt::Key_F2));
  connect(renameAction_, &QAction::triggered, this, &MainWindow::renameSampleDialog);
  describeAction_ = new QAction(this);
  connect(describeAction_, &QAction::triggered, this, &MainWindow::descriptionDialog);

  calibrateAction_ = new QAction(this);
  calibrateAction_->setObjectName(QStringLiteral("calibrateAction"));
  connect(calibrateAction_, &QAction::triggered, this, [this] { openCalibrationWizard(); });

  resetLayoutAction_ = new QAction(this);
  connect(resetLayoutAction_, &QAction::triggered, this, &MainWindow::resetLayout);
  aboutAction_ = new QAction(this);
  aboutAction_->setMenuRole(QAction::AboutRole);
  connect(aboutAction_, &QAction::triggered, this, &MainWindow::showAbout);
  aboutQtAction_ = new QAction(this);
  aboutQtAction_->setMenuRole(QAction::AboutQtRole);
  connect(aboutQtAction_, &QAction::triggered, qApp, &QApplication::aboutQt);
}

void MainWindow::createMenus() {
  fileMenu_ = menuBar()->addMenu(QString());
  fileMenu_->setObjectName(QStringLiteral("fileMenu"));
  fileMenu_->addAction(newAction_);
  fileMenu_->addAction(openAction_);
  recentMenu_ = fileMenu_->addMenu(QString());
  recentMenu_->setObjectName(QStringLiteral("recentMenu"));
  fileMenu_->addAction(closeAction_);
  fileMenu_->addSeparator();
  fileMenu_->addAction(openImageAction_);
  fileMenu_->addAction(openFocusStackAction_);
  fileMenu_->addAction(findChild<widgets::RelightView*>()->openRtiAction());
  fileMenu_->addAction(exportAction_);
  fileMenu_->addSeparator();
  fileMenu_->addAction(quitAction_);

  editMenu_ = menuBar()->addMenu(QString());
  editMenu_->setObjectName(QStringLiteral("editMenu"));
  editMenu_->addAction(undoAction_);
  editMenu_->addAction(redoAction_);
  editMenu_->addSeparator();
  editMenu_->addAction(renameAction_);
  editMenu_->addAction(describeAction_);

  processMenu_ = menuBar()->addMenu(QString());
  processMenu_->setObjectName(QStringLiteral("processMenu"));
  processMenu_->addAction(normalsAction_);
  processMenu_->addAction(fitAction_);
  processMenu_->addAction(resumeFitAction_);
  processMenu_->addAction(heightAction_);
  processMenu_->addSeparator();
  processMenu_->addAction(cancelStepAction_);

  toolsMenu_ = menuBar()->addMenu(QString());
  toolsMenu_->setObjectName(QStringLiteral("toolsMenu"));
  toolsMenu_->addAction(calibrateAction_);

  viewMenu_ = menuBar()->addMenu(QString());
  viewMenu_->setObjectName(QStringLiteral("viewMenu"));
  for (QDockWidget* d : docks_) viewMenu_->addAction(d->toggleViewAction());
  viewMenu_->addSeparator();
  viewMenu_->addAction(resetLayoutAction_);

  helpMenu_ = menuBar()->addMenu(QString());
  helpMenu_->setObjectName(QStringLiteral("helpMenu"));
  helpMenu_->addAction(aboutAction_);
  helpMenu_->addAction(aboutQtAction_);
}

void MainWindow::retranslate() {
  fileMenu_->setTitle(tr("&File"));
  editMenu_->setTitle(tr("&Edit"));
  viewMenu_->setTitle(tr("&View"));
  processMenu_->setTitle(tr("&Process"));
  normalsAction_->setText(tr("Compute &Normals"));
  normalsAction_->setStatusTip(tr("SH or photometric-stereo normals from the HDR images (microdome normals)"));
  fitAction_->setText(tr("&Fit SVBRDF..."));
  fitAction_->setStatusTip(tr("Basis BRDFs, weights and refined normals (microdome fit)"));
  resumeFitAction_->setText(tr("&Resume Fit"));
  resumeFitAction_->setStatusTip(tr("Continue an interrupted fit from its last kept iteration (microdome fit --resume)"));
  heightAction_->setText(tr("Integrate &Height"));
  heightAction_->setStatusTip(tr("Height in micrometres from the normals (microdome integrate)"));
  cancelStepAction_->setText(tr("&Cancel"));
  cancelStepAction_->setStatusTip(tr("Stop the running step; the session stays valid"));
  helpMenu_->setTitle(tr("&Help"));
  toolsMenu_->setTitle(tr("&Tools"));
  calibrateAction_->setText(tr("&Calibrate Rig..."));
  calibrateAction_->setStatusTip(tr("Light positions, stage normal, intensities, colour, resolution and stray light, part by part (the calibration wizard)"));
  recentMenu_->setTitle(tr("Open &Recent"));
  newAction_->setText(tr("&New Session..."));
  newAction_->setStatusTip(tr("Create a new session folder with the default dome"));
  openAction_->setText(tr("&Open Session..."));
  openAction_->setStatusTip(tr("Open a session folder"));
  closeAction_->setText(tr("&Close Session"));
  openImageAction_->setText(tr("Open &Image..."));
  openImageAction_->setStatusTip(tr("Show an image (OpenEXR, PNG, TIFF, JPEG) in the Image panel"));
  openFocusStackAction_->setText(tr("Open &Focus Stack..."));
  openFocusStackAction_->setStatusTip(tr("Fuse a focus stack folder (stack.json): the all-in-focus image, the depth map and a pixel's focus curve"));
  exportAction_->setText(tr("&Export..."));
  exportAction_->setStatusTip(tr("Export maps, meshes, glTF, PTM, DeepZoom tiles or an HTML report of the session"));
  quitAction_->setText(tr("&Quit"));
  clearRecentAction_->setText(tr("Clear Recent Sessions"));

  QUndoStack* stack = doc_->undoStack();
  undoAction_->setText(stack->canUndo() ? tr("&Undo %1").arg(stack->undoText()) : tr("&Undo"));
  redoAction_->setText(stack->canRedo() ? tr("&Redo %1").arg(stack->redoText()) : tr("&Redo"));
  undoAction_->setEnabled(stack->canUndo());
  redoAction_->setEnabled(stack->canRedo());
  renameAction_->setText(tr("Re&name Sample..."));
  describeAction_->setText(tr("Sample &Description..."));

  resetLayoutAction_->setText(tr("&Reset Layout"));
  aboutAction_->setText(tr("&About MicroDome"));
  aboutQtAction_->setText(tr("About &Qt"));

  dock(QStringLiteral("sessionDock"))->setWindowTitle(tr("Session"));
  dock(QStringLiteral("captureDock"))->setWindowTitle(tr("Capture"));
  dock(QStringLiteral("deviceDock"))->setWindowTitle(tr("Devices"));
  dock(QStringLiteral("stageDock"))->setWindowTitle(tr("Stage"));
  dock(QStringLiteral("mosaicDock"))->setWindowTitle(tr("Mosaic"));
  dock(QStringLiteral("domeDock"))->setWindowTitle(tr("Dome"));
  dock(QStringLiteral("imageDock"))->setWindowTitle(tr("Image"));
  dock(QStringLiteral("fitDock"))->setWindowTitle(tr("Fit Inspector"));
  dock(QStringLiteral("heightDock"))->setWindowTitle(tr("Height view"));
  dock(QStringLiteral("brdfDock"))->setWindowTitle(tr("Basis BRDFs"));
  dock(QStringLiteral("logDock"))->setWindowTitle(tr("Log"));
  rebuildRecentMenu();
  updateTitle();
  updateStatus();
}

FocusStackDialog* MainWindow::showFocusStack(const QString& dir) {
  if (!focusStack_) focusStack_ = new FocusStackDialog(this);
  // The open session's stack (a tall-sample capture's focus/stack) is offered first.
  const QString own = doc_->isOpen() ? doc_->dir() + QStringLiteral("/focus/stack") : QString();
  focusStack_->setSuggestedDir(!own.isEmpty() && QFileInfo::exists(own + QStringLiteral("/stack.json")) ? own : QString());
  focusStack_->show();
  focusStack_->raise();
  if (!dir.isEmpty()) focusStack_->openStack(dir);
  return focusStack_;
}

CalibrationWizard* MainWindow::calibrationWizard() const { return calibrationWizard_.data(); }

CalibrationWizard* MainWindow::openCalibrationWizard() { return openCalibrationWizard(CalibrationWizardOptions{}); }

CalibrationWizard* MainWindow::openCalibrationWizard(const CalibrationWizardOptions& options) {
  if (calibrationWizard_) {
    calibrationWizard_->show();
    calibrationWizard_->raise();
    return calibrationWizard_;
  }
  CalibrationWizardOptions o = options;
  if (o.rig_file.isEmpty()) o.rig_file = capturePanel_->rigFile();
  if (o.time_scale == CalibrationWizardOptions{}.time_scale) o.time_scale = capturePanel_->timeScale();
  auto* w = new CalibrationWizard(o, devicePanel_, doc_, this);
  w->setAttribute(Qt::WA_DeleteOnClose);
  if (auto* cam = qobject_cast<md::dev::Camera*>(liveCamera_.data())) w->setLiveCamera(cam);
  calibrationWizard_ = w;
  w->show();
  return w;
}

QDockWidget* MainWindow::dock(const QString& objectName) const {
  for (QDockWidget* d : docks_)
    if (d->objectName() == objectName) return d;
  return nullptr;
}

std::unique_ptr<QSettings> MainWindow::settings() const {
  if (!options_.settings_file.isEmpty()) return std::make_unique<QSettings>(options_.settings_file, QSettings::IniFormat);
  return std::make_unique<QSettings>(QStringLiteral("MicroDome"), QStringLiteral("microdome-studio"));
}

void MainWindow::restoreSettings() {
  auto s = settings();
  const QByteArray geometry = s->value(QStringLiteral("window/geometry")).toByteArray();
  if (!geometry.isEmpty()) restoreGeometry(geometry);
  const QByteArray state = s->value(QStringLiteral("window/state")).toByteArray();
  if (!state.isEmpty()) restoredState_ = restoreState(state);
  recent_ = s->value(QStringLiteral("sessions/recent")).toStringList();
  while (recent_.size() > options_.max_recent) recent_.removeLast();
  rebuildRecentMenu();
}

void MainWindow::saveSettings() {
  auto s = settings();
  s->setValue(QStringLiteral("window/geometry"), saveGeometry());
  s->setValue(QStringLiteral("window/state"), saveState());
  s->setValue(QStringLiteral("sessions/recent"), recent_);
  s->sync();
  if (s->status() != QSettings::NoError)
    md::log::warning("studio", "could not save the settings to " + s->fileName().toStdString());
}

void MainWindow::addRecent(const QString& dir) {
  const QString abs = QFileInfo(dir).absoluteFilePath();
  recent_.removeAll(abs);
  recent_.prepend(abs);
  while (recent_.size() > options_.max_recent) recent_.removeLast();
  rebuildRecentMenu();
  saveSettings();
}

void MainWindow::rebuildRecentMenu() {
  if (!recentMenu_) return;
  recentMenu_->clear();
  int i = 1;
  for (const QString& dir : recent_) {
    QAction* a = recentMenu_->addAction(QStringLiteral("&%1  %2").arg(i++).arg(QDir::toNativeSeparators(dir)));
    connect(a, &QAction::triggered, this, [this, dir] { openSession(dir); });
  }
  if (recent_.isEmpty()) {
    QAction* none = recentMenu_->addAction(tr("(none)"));
    none->setEnabled(false);
  }
  recentMenu_->addSeparator();
  recentMenu_->addAction(clearRecentAction_);
  clearRecentAction_->setEnabled(!recent_.isEmpty());
}

bool MainWindow::openSession(const QString& dir, bool quiet) {
  return openSessionAsking(dir, quiet, !quiet && options_.ask_resume_capture);
}

bool MainWindow::openSessionAsking(const QString& dir, bool quiet, bool askResume) {
  // a step running on the open session: ask what becomes of it
  if (!quiet && runner_->isRunning() && QFileInfo(dir) != QFileInfo(runner_->currentDir())) {
    QMessageBox box(QMessageBox::Question, tr("Open Session"),
                    tr("%1 is running on %2.\nCancel it before opening %3, or keep it running? A cancelled step "
                       "leaves its session valid (a fit can be resumed).")
                        .arg(runner_->currentName(), QDir::toNativeSeparators(runner_->currentDir()), QDir::toNativeSeparators(dir)),
                    QMessageBox::NoButton, this);
    box.setObjectName(QStringLiteral("stepRunningBox"));
    QPushButton* cancelStep = box.addButton(tr("Cancel %1 and Open").arg(runner_->currentName()), QMessageBox::DestructiveRole);
    cancelStep->setObjectName(QStringLiteral("cancelStepAndOpen"));
    QPushButton* keep = box.addButton(tr("Keep It Running and Open"), QMessageBox::AcceptRole);
    keep->setObjectName(QStringLiteral("keepStepAndOpen"));
    QPushButton* dont = box.addButton(QMessageBox::Cancel);
    dont->setObjectName(QStringLiteral("dontOpen"));
    box.setDefaultButton(keep);
    box.exec();
    if (box.clickedButton() == cancelStep)
      runner_->cancel();
    else if (box.clickedButton() != keep)
      return false;
  }
  QString error;
  if (!doc_->open(dir, &error)) {
    if (!quiet) QMessageBox::warning(this, tr("Open Session"), tr("Could not open the session:\n%1").arg(error));
    statusBar()->showMessage(tr("Could not open %1").arg(dir), 8000);
    return false;
  }
  addRecent(dir);
  // an interrupted capture (onSessionChanged offered it in the Capture panel): ask to resume it
  if (askResume && !capturePanel_->resumableDir().isEmpty() && !capturePanel_->isBusy() &&
      QMessageBox::question(this, tr("Resume Capture"),
                            tr("The capture of this session is incomplete. Resume it now on its rig?")) == QMessageBox::Yes) {
    dock(QStringLiteral("captureDock"))->show();
    dock(QStringLiteral("captureDock"))->raise();
    capturePanel_->resumeInterrupted();
  }
  return true;
}

// The capture's session opens in the studio (cancelled and failed ones too, when the session
// exists: they can be resumed from the Capture panel).
void MainWindow::onCaptureFinished(bool ok, bool cancelled, const QString& message, const QString& dir) {
  statusBar()->showMessage(ok ? tr("Capture done: %1").arg(message)
                              : cancelled ? tr("Capture cancelled; it can be resumed.") : tr("Capture failed: %1").arg(message),
                           15000);
  if (!ok && !cancelled) {
    dock(QStringLiteral("logDock"))->show();
    dock(QStringLiteral("logDock"))->raise();
  }
  if (!dir.isEmpty() && QFileInfo::exists(QDir(dir).filePath(QStringLiteral("session.json")))) openSessionAsking(dir, true, false);
}

bool MainWindow::newSession(const QString& dir, const QString& sampleName, bool quiet) {
  QString error;
  if (!doc_->create(dir, sampleName, &error)) {
    if (!quiet) QMessageBox::warning(this, tr("New Session"), tr("Could not create the session:\n%1").arg(error));
    return false;
  }
  addRecent(dir);
  return true;
}

bool MainWindow::renameSample(const QString& name) {
  QString error;
  const bool ok = doc_->setSampleField("name", name.trimmed(), &error);
  if (!ok && !error.isEmpty()) statusBar()->showMessage(error, 8000);
  return ok;
}

bool MainWindow::setSampleDescription(const QString& description) {
  QString error;
  const bool ok = doc_->setSampleField("description", description.trimmed(), &error);
  if (!ok && !error.isEmpty()) statusBar()->showMessage(error, 8000);
  return ok;
}

void MainWindow::onSessionChanged() {
  auto s = doc_->session();
  // the same folder read again (a processing step wrote it): the panels keep what they show
  const bool reloaded = s && !shownDir_.isEmpty() && QFileInfo(doc_->dir()) == QFileInfo(shownDir_);
  shownDir_ = s ? doc_->dir() : QString();
  resumableFit_ = false;
  if (s && s->hasResult("svbrdf/fit.json")) {
    try {
      const md::Json fj = s->readResultJson("svbrdf/fit");
      resumableFit_ = fj.is_object() && fj.value("status", std::string()) != "complete";
    } catch (const std::exception& e) {
      md::log::warning("studio", e.what());
    }
  }
  fit_->setSession(s ? doc_->dir() : QString());
  // The height view reads its maps on a worker; the bases are small and read here.
  if (s && s->hasResult("height_um.exr")) {
    const QString dir = doc_->dir();
    auto* w = new QFutureWatcher<widgets::HeightData>(this);
    connect(w, &QFutureWatcherBase::finished, this, [this, w, dir] {
      w->deleteLater();
      if (doc_->dir() != dir) return;  // another session was opened meanwhile
      try {
        height_->setData(w->result());
      } catch (const std::exception& e) {
        md::log::warning("studio", e.what());
      }
    });
    w->setFuture(QtConcurrent::run([dir] {
      return widgets::loadHeightData(md::Session::open(dir.toStdString(), md::Session::Mode::ReadOnly));
    }));
  }
  if (s && s->hasResult("svbrdf/bases.json")) {
    try {
      const auto path = s->resultsDir() / "svbrdf" / "bases.json";
      const md::Json bdoc = s->readResultJson("svbrdf/bases");
      brdf_->setBases(md::svbrdf::basesFromJson(md::JsonRef(bdoc, path.string())));
    } catch (const std::exception& e) {
      md::log::warning("studio", e.what());
    }
  }
  // an incomplete capture made by a capture (its rig is recorded) is offered for resuming
  QString resumable;
  if (s) {
    try {
      const md::Json& d = s->devices();
      if (d.is_object() && d.contains("rig_file") && md::capture::captureIncomplete(*s)) resumable = doc_->dir();
    } catch (const std::exception& e) {
      md::log::warning("studio", e.what());
    }
  }
  if (!capturePanel_->isBusy()) capturePanel_->setResumable(resumable);
  if (s) {
    dome_->setRig(s->rig());
    devicePanel_->setRig(s->rig());
    sessionPanel_->setSession(s);
    if (reloaded) {
      // the condition stays lit; the image shown is read again (a step may have rewritten it) with
      // its exposure, zoom and pan
      if (!shownCondition_.isEmpty()) selectCondition(shownCondition_, false);
      if (!image_->path().isEmpty() && QFileInfo::exists(image_->path())) image_->openFile(image_->path(), /*keepView=*/true);
    } else {
      // Show the first lit condition (its LEDs, and its HDR image when there is one) so the window
      // says at once what the capture looks like.
      for (const md::LightCondition& c : s->plan().conditions)
        if (c.kind != md::ConditionKind::Dark) {
          selectCondition(QString::fromStdString(c.id), s->hasHdr(c.id));
          break;
        }
    }
  } else {
    sessionPanel_->clear();
    dome_->clearLevels();
    shownCondition_.clear();
  }
  closeAction_->setEnabled(s != nullptr);
  exportAction_->setEnabled(s != nullptr);
  updateProcessActions();
  updateTitle();
  updateStatus();
}

void MainWindow::selectCondition(const QString& id, bool loadImage) {
  auto s = doc_->session();
  if (!s) return;
  const md::LightCondition* c = s->plan().find(id.toStdString());
  if (!c) return;
  shownCondition_ = id;
  try {
    dome_->setLevels(widgets::conditionLevels(*c, s->rig().lights.size()));
  } catch (const md::Error& e) {
    md::log::warning("studio", e.what());
  }
  if (loadImage) {
    if (s->hasHdr(c->id))
      image_->openFile(QString::fromStdString(s->hdrPath(c->id).string()));
    else
      statusBar()->showMessage(tr("No HDR image for %1 yet.").arg(id), 5000);
  }
}

void MainWindow::updateTitle() {
  if (!doc_->isOpen()) {
    setWindowTitle(tr("MicroDome Studio"));
    return;
  }
  const QString name = doc_->sampleName();
  setWindowTitle(tr("%1 — MicroDome Studio").arg(name.isEmpty() ? QFileInfo(doc_->dir()).fileName() : name));
}

void MainWindow::updateStatus() {
  if (!sessionStatus_) return;
  if (!doc_->isOpen())
    sessionStatus_->setText(tr("No session open"));
  else
    sessionStatus_->setText(tr("Session: %1%2").arg(QDir::toNativeSeparators(doc_->dir()),
                                                    doc_->isWritable() ? QString() : tr(" (read-only)")));
  logStatus_->setText(tr("%n warning(s)", "", log_->warningCount()) + QStringLiteral(", ") +
                      tr("%n error(s)", "", log_->errorCount()));
}

QString MainWindow::aboutText() const {
  QString rows;
  for (const auto& [name, version] : componentVersions())
    rows += QStringLiteral("<tr><td>%1</td><td>%2</td></tr>").arg(name.toHtmlEscaped(), version.toHtmlEscaped());
  if (!dome_->glVersion().isEmpty())
    rows += QStringLiteral("<tr><td>OpenGL</td><td>%1</td></tr>").arg(dome_->glVersion().toHtmlEscaped());
  return tr("<h3>MicroDome Studio</h3>"
            "<p>Captures microscale reflectance (SVBRDF) and normals with a microscope camera, "
            "a hemispherical LED dome and a Z stage, after Nam et al., SIGGRAPH Asia 2016.</p>"
            "<p>Built with:</p>") +
         QStringLiteral("<table cellspacing=\"4\">%1</table>").arg(rows);
}

void MainWindow::showAbout() { QMessageBox::about(this, tr("About MicroDome"), aboutText()); }

void MainWindow::closeEvent(QCloseEvent* e) {
  if (capturePanel_->isBusy() &&
      QMessageBox::question(this, tr("Quit"), tr("A capture is running. Stop it and quit? It can be resumed later.")) != QMessageBox::Yes) {
    e->ignore();
    return;
  }
  capturePanel_->cancelCapture();
  if (mosaicPanel_ && mosaicPanel_->isCapturing() &&
      QMessageBox::question(this, tr("Quit"), tr("A mosaic capture is running. Stop it and quit? The mosaic can be resumed later.")) !=
          QMessageBox::Yes) {
    e->ignore();
    return;
  }
  if (mosaicPanel_) mosaicPanel_->cancelCapture();
  if (runner_->isRunning() &&
      QMessageBox::question(this, tr("Quit"), tr("%1 is still running. Stop it and quit? The session stays valid.").arg(runner_->currentName())) !=
          QMessageBox::Yes) {
    e->ignore();
    return;
  }
  runner_->cancel();
  saveSettings();
  e->accept();
}

bool MainWindow::fitWithDialog() {
  if (!doc_->isWritable() || runner_->isRunning()) return false;
  md::widgets::FitOptionsDialog dialog(this);
  {
    auto s = settings();
    dialog.setOptions(md::widgets::readFitOptions(*s, QStringLiteral("fit")));
  }
  if (dialog.exec() != QDialog::Accepted) return false;
  const md::svbrdf::FitOptions o = dialog.options();
  {
    auto s = settings();
    md::widgets::writeFitOptions(*s, QStringLiteral("fit"), o);
  }
  return runStep(Step::Fit, o);
}

bool MainWindow::runStep(Step step, const md::svbrdf::FitOptions& fit) {
  if (!doc_->isWritable() || runner_->isRunning()) return false;
  if (step == Step::ResumeFit && !resumableFit_) {
    statusBar()->showMessage(tr("This session has no interrupted fit to resume; Process ▸ Fit SVBRDF... fits it again."), 10000);
    return false;
  }
  QString name;
  std::string lockStep;
  ProcessRunner::Job job;
  switch (step) {
    case Step::Normals:
      name = tr("Normals");
      lockStep = "normals";
      job = [](md::Session& s, const md::ProgressFn& p, const md::CancelToken& c) {
        const auto r = md::normals::computeSessionNormals(s, {}, p, &c);
        return tr("%1 normals in %2 s").arg(QLatin1String(md::normals::methodName(r.method))).arg(QLocale().toString(r.seconds, 'f', 1));
      };
      break;
    case Step::Fit:
    case Step::ResumeFit: {
      name = step == Step::Fit ? tr("Fit") : tr("Resumed fit");
      lockStep = "fit";
      const bool resume = step == Step::ResumeFit;
      job = [fit, resume](md::Session& s, const md::ProgressFn& p, const md::CancelToken& c) {
        md::svbrdf::FitOptions o = fit;
        if (resume) {  // as the interrupted fit was started (fit.json), on this machine's cores
          o = md::svbrdf::recordedFitOptions(s);
          o.threads = fit.threads;
          o.resume = true;
        }
        md::svbrdf::FitResult r;
        try {
          r = md::svbrdf::fitSession(s, o, p, &c);
        } catch (const md::InputError& e) {
          // the core speaks of the command line's flag; the studio's way is its Fit dialog
          std::string m = e.what();
          for (const char* cli : {"fit again without --resume", "fit again without resuming"}) {
            const size_t at = m.find(cli);
            if (at != std::string::npos) m.replace(at, std::strlen(cli), "fit again with Process > Fit SVBRDF...");
          }
          if (m != e.what()) throw md::InputError(m);
          throw;
        }
        return tr("K = %1, %n iteration(s); %2", "", static_cast<int>(r.report.iterations.size()))
            .arg(r.report.K)
            .arg(widgets::coreText(r.report.stopped_because));
      };
      break;
    }
    case Step::Height:
      name = tr("Height");
      lockStep = "integrate";
      job = [](md::Session& s, const md::ProgressFn& p, const md::CancelToken& c) {
        md::height::integrateSession(s, {}, p, &c);
        return tr("results/height_um.exr written");
      };
      break;
  }
  // The worker opens the folder itself; the document is reloaded from disk when the step ends.
  return runner_->start(name, doc_->dir(), std::move(job), lockStep);
}

void MainWindow::onStepFinished(const QString& name, const QString& dir, bool ok, bool cancelled, const QString& message) {
  progressLabel_->hide();
  progressBar_->hide();
  cancelButton_->hide();
  const QString text = ok ? tr("%1 done: %2").arg(name, message)
                          : cancelled ? tr("%1 cancelled; the session is valid.").arg(name)
                                      : tr("%1 failed: %2").arg(name, widgets::coreText(message));
  statusBar()->showMessage(text, 15000);
  if (!ok && !cancelled) {
    dock(QStringLiteral("logDock"))->show();
    dock(QStringLiteral("logDock"))->raise();
  }
  if (runner_->lastRefused())  // another writer holds the session: say who
    showMessage(QStringLiteral("sessionLockedBox"), tr("Session in Use"),
                tr("%1 did not start: %2\nWait until that step has finished (or stop it), then try again.").arg(name, message));
  // the step wrote into the session folder: read it again (the undo history stays)
  if (doc_->isOpen() && QFileInfo(doc_->dir()) == QFileInfo(dir)) {
    QString error;
    if (!doc_->reload(&error)) statusBar()->showMessage(error, 15000);
  }
  updateProcessActions();
}

void MainWindow::updateProcessActions() {
  const bool idle = !runner_->isRunning();
  const bool writable = doc_->isWritable();
  for (QAction* a : {normalsAction_, fitAction_, heightAction_}) a->setEnabled(idle && writable);
  resumeFitAction_->setEnabled(idle && writable && resumableFit_);
  cancelStepAction_->setEnabled(!idle);
  // session.json takes the step's history entry: no sample edits meanwhile
  renameAction_->setEnabled(writable && idle);
  describeAction_->setEnabled(writable && idle);
}

void MainWindow::showEvent(QShowEvent* e) {
  QMainWindow::showEvent(e);
  if (shownOnce_) return;
  shownOnce_ = true;
  if (restoredState_) return;
  // First start: give the panels useful sizes (dock sizes only apply once the window is laid out).
  applyDefaultDockSizes();
}

void MainWindow::applyDefaultDockSizes() {
  const int w = width(), h = height();
  resizeDocks({dock(QStringLiteral("sessionDock")), dock(QStringLiteral("domeDock")), dock(QStringLiteral("imageDock"))},
              {w * 28 / 100, w * 40 / 100, w * 32 / 100}, Qt::Horizontal);
  resizeDocks({dock(QStringLiteral("domeDock")), dock(QStringLiteral("logDock"))}, {h * 72 / 100, h * 28 / 100}, Qt::Vertical);
}

// The arrangement createDocks() made (saved before any settings were restored), then the default
// sizes for the window's present size: a restored layout's sizes are not carried over.
void MainWindow::resetLayout() {
  restoreState(defaultState_);
  for (QDockWidget* d : docks_) {
    d->setFloating(false);
    d->show();
  }
  dock(QStringLiteral("sessionDock"))->raise();
  dock(QStringLiteral("domeDock"))->raise();
  applyDefaultDockSizes();
  // once the restored arrangement is laid out the sizes apply in both directions
  QTimer::singleShot(0, this, [this] {
    applyDefaultDockSizes();
    saveSettings();
  });
}

void MainWindow::showMessage(const QString& objectName, const QString& title, const QString& text) {
  auto* box = new QMessageBox(QMessageBox::Warning, title, text, QMessageBox::Ok, this);
  box->setObjectName(objectName);
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->open();
}

void MainWindow::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QMainWindow::changeEvent(e);
}

// ---------------- dialogs ----------------

void MainWindow::newSessionDialog() {
  const QString dir = QFileDialog::getSaveFileName(this, tr("New Session Folder"),
                                                   recent_.isEmpty() ? QDir::homePath() : QFileInfo(recent_.front()).path());
  if (dir.isEmpty()) return;
  bool ok = false;
  const QString name = QInputDialog::getText(this, tr("New Session"), tr("Sample name:"), QLineEdit::Normal,
                                             QFileInfo(dir).fileName(), &ok);
  if (!ok) return;
  newSession(dir, name);
}

void MainWindow::openSessionDialog() {
  const QString dir = QFileDialog::getExistingDirectory(this, tr("Open Session Folder"),
                                                        recent_.isEmpty() ? QDir::homePath() : recent_.front());
  if (!dir.isEmpty()) openSession(dir);
}

void MainWindow::openImageDialog() {
  const QString start = doc_->isOpen() ? doc_->dir() : QDir::homePath();
  const QString file = QFileDialog::getOpenFileName(
      this, tr("Open Image"), start,
      tr("Images (*.exr *.png *.tif *.tiff *.jpg *.jpeg);;OpenEXR images (*.exr);;All files (*)"));
  if (!file.isEmpty()) openImage(file);
}

void MainWindow::openImage(const QString& file) {
  userImage_ = file;
  image_->openFile(file);
  dock(QStringLiteral("imageDock"))->show();
  dock(QStringLiteral("imageDock"))->raise();
}

void MainWindow::renameSampleDialog() {
  bool ok = false;
  const QString name = QInputDialog::getText(this, tr("Rename Sample"), tr("Sample name:"), QLineEdit::Normal,
                                             doc_->sampleName(), &ok);
  if (ok) renameSample(name);
}

void MainWindow::descriptionDialog() {
  bool ok = false;
  const QString text = QInputDialog::getMultiLineText(this, tr("Sample Description"), tr("Description:"),
                                                      doc_->sampleField("description"), &ok);
  if (ok) setSampleDescription(text);
}

}  // namespace md::studio
