#include "app/studio/calibration_wizard.hpp"

#include <QCheckBox>
#include <QDateTime>
#include <QDir>
#include <QFileInfo>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QImageReader>
#include <QLabel>
#include <QMessageBox>
#include <QPixmap>
#include <QProgressBar>
#include <QPushButton>
#include <QSplitter>
#include <QTabWidget>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>

#include "app/studio/calibration_overlay.hpp"
#include "app/studio/calibration_results.hpp"
#include "app/studio/capture_runner.hpp"
#include "app/studio/device_panel.hpp"
#include "app/studio/studio_document.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "devices/api/camera.hpp"
#include "devices/capture/capture_setup.hpp"
#include "devices/rig/rig_file.hpp"
#include "devices/sim/sim_world.hpp"
#include "widgets/fitview/chart_view.hpp"
#ifdef MICRODOME_HAVE_LIVEVIEW
#include "widgets/liveview/live_view.hpp"
#endif

namespace fs = std::filesystem;

// The studio's resources (the diagrams) live in a static library: registered before the first use.
static void initStudioResources() { Q_INIT_RESOURCE(studio); }

namespace md::studio {

namespace {
fs::path toPath(const QString& s) { return fs::path(s.toStdString()); }
QString toQ(const fs::path& p) { return QString::fromStdString(p.string()); }
QString toQ(const std::string& s) { return QString::fromStdString(s); }

// The diagram of where a target goes (resources/studio/calibration/*.svg).
QString diagramFor(const std::string& target) { return QStringLiteral(":/studio/calibration/%1.svg").arg(toQ(target)); }

// Copies calibration.json and maps/ of `from` (when there) into `to` (created).
void copyCalibration(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  if (fs::exists(from / "calibration.json")) fs::copy_file(from / "calibration.json", to / "calibration.json", fs::copy_options::overwrite_existing);
  if (fs::is_directory(from / "maps")) {
    fs::create_directories(to / "maps");
    fs::copy(from / "maps", to / "maps", fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  }
}

// The all-on HDR image of a session (the overlay's background); empty when it has none.
cv::Mat allOnImage(const fs::path& dir) {
  try {
    const Session s = Session::open(dir, Session::Mode::ReadOnly);
    for (const auto& c : s.plan().conditions)
      if (c.kind == ConditionKind::AllOn && s.hasHdr(c.id)) return s.readHdr(c.id);
  } catch (const std::exception&) {
  }
  return {};
}

// The part that a page may take its capture from (same target and lights).
std::string reuseFor(const std::string& part) {
  if (part == "intensity") return "stage";
  if (part == "stray") return "lights";
  return {};
}
}  // namespace

md::CapturePlan wizardPlan(const md::Rig& rig, const std::string& part, int point_lights) {
  md::CapturePlan plan = md::calibration::calibrationPlan(rig, part);
  if (point_lights <= 0) return plan;
  std::vector<int> points;
  for (size_t i = 0; i < plan.conditions.size(); ++i)
    if (plan.conditions[i].kind == md::ConditionKind::Point) points.push_back(int(i));
  const int K = int(points.size());
  if (point_lights >= K) return plan;
  std::vector<bool> keep(plan.conditions.size(), true);
  for (int i : points) keep[size_t(i)] = false;
  for (int i = 0; i < point_lights; ++i) keep[size_t(points[size_t(std::floor((i + 0.5) * K / double(point_lights)))])] = true;
  std::vector<md::LightCondition> kept;
  for (size_t i = 0; i < plan.conditions.size(); ++i)
    if (keep[i]) kept.push_back(plan.conditions[i]);
  plan.conditions = std::move(kept);
  return plan;
}

// ---------------------------------------------------------------------------------------------
// CalibrationPartPage

CalibrationPartPage::CalibrationPartPage(CalibrationWizard* wizard, const md::calibration::PartInfo& info)
    : QWizardPage(wizard), wizard_(wizard), info_(info), reuse_part_(reuseFor(info.part)) {
  setObjectName(toQ("page-" + info.part));
  setTitle(tr(info.title.c_str()));
  setSubTitle(tr("Target: %1. Calibration folder: %2").arg(toQ(info.target), QDir::toNativeSeparators(wizard->calibrationDir())));

  instructions_ = new QLabel(tr(info.instructions.c_str()), this);
  instructions_->setObjectName(QStringLiteral("instructions"));
  instructions_->setWordWrap(true);
  picture_ = new QLabel(this);
  picture_->setObjectName(QStringLiteral("diagram"));
  picture_->setAlignment(Qt::AlignCenter);
  {
    QImageReader reader(diagramFor(info.target));
    reader.setScaledSize(QSize(240, 180));
    const QImage img = reader.read();
    if (!img.isNull()) picture_->setPixmap(QPixmap::fromImage(img));
    else picture_->setText(tr("(%1)").arg(toQ(info.target)));
  }
  status_ = new QLabel(this);
  status_->setObjectName(QStringLiteral("status"));
  status_->setWordWrap(true);
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1000);
  progress_->setValue(0);
  capture_ = new QPushButton(tr("&Capture"), this);
  capture_->setObjectName(QStringLiteral("captureButton"));
  redo_ = new QPushButton(tr("&Redo"), this);
  redo_->setObjectName(QStringLiteral("redoButton"));
  accept_ = new QPushButton(tr("&Accept"), this);
  accept_->setObjectName(QStringLiteral("acceptButton"));
  if (!reuse_part_.empty()) {
    reuse_ = new QCheckBox(tr("Use the %1 capture").arg(tr(md::calibration::partInfo(reuse_part_).title.c_str())), this);
    reuse_->setObjectName(QStringLiteral("reuseCapture"));
    reuse_->setChecked(true);
    connect(reuse_, &QCheckBox::toggled, this, [this] { updateButtons(); });
  }
  skip_ = new QCheckBox(tr("Skip this part"), this);
  skip_->setObjectName(QStringLiteral("skipPart"));
  connect(skip_, &QCheckBox::toggled, this, [this] {
    updateButtons();
    emit completeChanged();
  });

  auto* left = new QVBoxLayout;
  left->addWidget(instructions_);
  left->addWidget(picture_);
  if (reuse_) left->addWidget(reuse_);
  left->addWidget(skip_);
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(capture_);
  buttons->addWidget(redo_);
  buttons->addWidget(accept_);
  left->addLayout(buttons);
  left->addWidget(progress_);
  left->addWidget(status_);
  left->addStretch(1);
  auto* leftw = new QWidget(this);
  leftw->setLayout(left);
  leftw->setMaximumWidth(300);

  tabs_ = new QTabWidget(this);
  tabs_->setObjectName(QStringLiteral("tabs"));
#ifdef MICRODOME_HAVE_LIVEVIEW
  live_ = new md::widgets::LiveView(this);
  tabs_->addTab(live_, tr("Live view"));
#else
  live_ = nullptr;
  tabs_->addTab(new QLabel(tr("The live view is not part of this build."), this), tr("Live view"));
#endif
  auto* result = new QWidget(this);
  auto* rl = new QGridLayout(result);
  overlay_ = new CalibrationOverlay(result);
  chart_ = new md::widgets::ChartView(result);
  chart_->setObjectName(QStringLiteral("resultChart"));
  figures_ = new QLabel(result);
  figures_->setObjectName(QStringLiteral("figures"));
  figures_->setWordWrap(true);
  figures_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  auto* split = new QSplitter(Qt::Horizontal, result);
  split->addWidget(overlay_);
  split->addWidget(chart_);
  split->setStretchFactor(0, 1);
  split->setStretchFactor(1, 1);
  rl->addWidget(split, 0, 0);
  rl->addWidget(figures_, 1, 0);
  rl->setRowStretch(0, 1);
  tabs_->addTab(result, tr("Result"));

  auto* main = new QHBoxLayout(this);
  main->addWidget(leftw);
  main->addWidget(tabs_, 1);

  connect(capture_, &QPushButton::clicked, this, [this] { capture(); });
  connect(accept_, &QPushButton::clicked, this, [this] { acceptResult(); });
  connect(redo_, &QPushButton::clicked, this, [this] { redo(); });
  updateButtons();
}

bool CalibrationPartPage::isSkipped() const { return skip_->isChecked(); }
bool CalibrationPartPage::isComplete() const { return (accepted_ || skip_->isChecked()) && state_ != State::Capturing && state_ != State::Calibrating; }
bool CalibrationPartPage::reuseChecked() const { return reuse_ && reuse_->isChecked(); }
void CalibrationPartPage::setReuse(bool on) {
  if (reuse_) reuse_->setChecked(on);
}

void CalibrationPartPage::initializePage() { wizard_->placeTarget(this); }

bool CalibrationPartPage::capture() {
  if (placing_ || state_ == State::Capturing || state_ == State::Calibrating || skip_->isChecked()) return false;
  return wizard_->startPart(info_.part);
}

bool CalibrationPartPage::acceptResult() {
  if (state_ != State::Done || accepted_) return false;
  if (!wizard_->acceptPart(info_.part)) {
    status_->setText(tr("Could not accept: %1").arg(wizard_->lastMessage()));
    return false;
  }
  accepted_ = true;
  status_->setText(tr("Accepted: the %1 section is in the calibration.").arg(toQ(info_.part)));
  updateButtons();
  emit completeChanged();
  return true;
}

void CalibrationPartPage::redo() {
  if (state_ == State::Capturing || state_ == State::Calibrating) return;
  accepted_ = false;
  report_ = Json();
  setState(State::Idle);
  status_->setText(tr("Capture again when the target is in place."));
  overlay_->clearShapes();
  overlay_->setImage({});
  chart_->clearSeries();
  figures_->clear();
  tabs_->setCurrentIndex(0);
  emit completeChanged();
}

void CalibrationPartPage::setPlacing(bool placing, const QString& text) {
  placing_ = placing;
  if (!text.isEmpty()) status_->setText(text);
  updateButtons();
}

void CalibrationPartPage::captureStarted() {
  setState(State::Capturing);
  progress_->setValue(0);
  status_->setText(tr("Capturing..."));
  tabs_->setCurrentIndex(0);
  emit completeChanged();
}

void CalibrationPartPage::captureProgress(double fraction, const QString& text) {
  progress_->setValue(int(std::lround(std::clamp(fraction, 0.0, 1.0) * 1000)));
  if (!text.isEmpty()) status_->setText(text);
}

void CalibrationPartPage::calibrating() {
  setState(State::Calibrating);
  progress_->setValue(0);
  status_->setText(tr("Calibrating %1...").arg(toQ(info_.part)));
}

void CalibrationPartPage::showResult(const QStringList& sessions, const QString& attempt, const Json& report, const cv::Mat& image) {
  sessions_ = sessions;
  attempt_ = attempt;
  report_ = report;
  accepted_ = false;
  overlay_->setImage(image);
  const int shapes = drawDetection(info_.part, report, *overlay_);
  overlay_->setCaption(tr("%1: %2").arg(tr(info_.title.c_str())).arg(shapes > 0 ? tr("detection") : tr("all-on image")));
  const bool plotted = plotResult(info_.part, report, wizard_->rig(), *chart_);
  chart_->setVisible(plotted);
  QStringList lines;
  for (const CalibrationFigure& f : reportFigures(info_.part, report)) lines << QStringLiteral("%1 = %2").arg(f.name, f.text);
  if (report.contains("warnings") && report["warnings"].is_array())
    for (const auto& w : report["warnings"])
      if (w.is_string()) lines << tr("warning: %1").arg(toQ(w.get<std::string>()));
  figures_->setText(lines.join(QStringLiteral("   ")));
  progress_->setValue(1000);
  setState(State::Done);
  status_->setText(tr("Done. Accept the result, or Redo the capture."));
  tabs_->setCurrentIndex(1);
  emit completeChanged();
  emit resultShown();
}

void CalibrationPartPage::showFailure(const QString& message) {
  message_ = message;
  setState(State::Failed);
  status_->setText(tr("Failed: %1").arg(message));
  emit completeChanged();
}

void CalibrationPartPage::setCamera(md::dev::Camera* camera) {
#ifdef MICRODOME_HAVE_LIVEVIEW
  live_->setCamera(camera);
#else
  (void)camera;
#endif
}

void CalibrationPartPage::setState(State s) {
  state_ = s;
  updateButtons();
}

void CalibrationPartPage::updateButtons() {
  const bool running = state_ == State::Capturing || state_ == State::Calibrating;
  const bool skipped = skip_->isChecked();
  bool reusable = false;
  if (reuse_ && reuse_->isChecked())
    if (auto* other = wizard_->partPage(reuse_part_)) reusable = !other->sessions().isEmpty();
  capture_->setText(reusable ? tr("&Calibrate") : tr("&Capture"));
  capture_->setEnabled(!running && !placing_ && !skipped && state_ != State::Done && !wizard_->isBusy());
  accept_->setEnabled(state_ == State::Done && !accepted_ && !skipped);
  redo_->setEnabled((state_ == State::Done || state_ == State::Failed) && !skipped);
}

// ---------------------------------------------------------------------------------------------
// CalibrationSummaryPage

CalibrationSummaryPage::CalibrationSummaryPage(CalibrationWizard* wizard) : QWizardPage(wizard), wizard_(wizard) {
  setObjectName(QStringLiteral("page-summary"));
  setTitle(tr("Summary"));
  intro_ = new QLabel(this);
  intro_->setWordWrap(true);
  intro_->setObjectName(QStringLiteral("intro"));
  table_ = new QTableWidget(0, 4, this);
  table_->setObjectName(QStringLiteral("comparison"));
  table_->setHorizontalHeaderLabels({tr("Section"), tr("Figure"), tr("Previous"), tr("This calibration")});
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setSectionResizeMode(2, QHeaderView::Stretch);
  table_->horizontalHeader()->setSectionResizeMode(3, QHeaderView::Stretch);
  table_->verticalHeader()->setDefaultSectionSize(table_->fontMetrics().height() + 6);
  table_->verticalHeader()->setVisible(false);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  apply_ = new QPushButton(tr("Apply to the open session"), this);
  apply_->setObjectName(QStringLiteral("applyButton"));
  reference_ = new QPushButton(tr("Reference it from the rig file"), this);
  reference_->setObjectName(QStringLiteral("referenceButton"));
  status_ = new QLabel(this);
  status_->setObjectName(QStringLiteral("status"));
  status_->setWordWrap(true);
  auto* l = new QVBoxLayout(this);
  l->addWidget(intro_);
  l->addWidget(table_, 1);
  auto* b = new QHBoxLayout;
  b->addWidget(apply_);
  b->addWidget(reference_);
  b->addStretch(1);
  l->addLayout(b);
  l->addWidget(status_);
  connect(apply_, &QPushButton::clicked, this, [this] {
    if (wizard_->applyToSession()) status_->setText(tr("Applied to the open session."));
    else status_->setText(wizard_->lastMessage());
  });
  connect(reference_, &QPushButton::clicked, this, [this] {
    QString target = wizard_->options().rig_file.isEmpty() ? toQ(md::dev::defaultRigPath()) : wizard_->options().rig_file;
    // the shipped rigs are not edited: the reference goes into a copy next to the calibration
    if (QFileInfo(target).absolutePath() == QFileInfo(toQ(md::dev::rigsDirectory() / "x")).absolutePath())
      target = QDir(wizard_->calibrationDir()).filePath(QStringLiteral("rig.json"));
    if (wizard_->referenceFromRigFile(target)) status_->setText(tr("The rig file %1 references this calibration.").arg(QDir::toNativeSeparators(target)));
    else status_->setText(wizard_->lastMessage());
  });
}

void CalibrationSummaryPage::initializePage() { refresh(); }

int CalibrationSummaryPage::figureRows() const {
  int n = 0;
  for (int r = 0; r < table_->rowCount(); ++r)
    if (auto* it = table_->item(r, 3); it && !it->text().isEmpty() && it->text() != QStringLiteral("–")) ++n;
  return n;
}

void CalibrationSummaryPage::refresh() {
  table_->setRowCount(0);
  std::optional<md::calibration::CalibrationFile> now, before;
  QString error;
  try {
    if (fs::exists(toPath(wizard_->calibrationDir()) / "calibration.json")) now = md::calibration::CalibrationFile::open(toPath(wizard_->calibrationDir()));
  } catch (const std::exception& e) {
    error = toQ(std::string(e.what()));
  }
  try {
    if (!wizard_->previousCalibration().isEmpty()) before = md::calibration::CalibrationFile::open(toPath(wizard_->previousCalibration()));
  } catch (const std::exception& e) {
    error += (error.isEmpty() ? QString() : QStringLiteral("\n")) + tr("The previous calibration could not be read: %1").arg(toQ(std::string(e.what())));
  }
  QStringList accepted, skipped;
  for (auto* p : wizard_->partPages()) {
    if (p->isAccepted()) accepted << tr(p->info().title.c_str());
    else skipped << tr(p->info().title.c_str());
  }
  QString intro = tr("Calibration: %1 (revision %2).").arg(QDir::toNativeSeparators(wizard_->calibrationDir())).arg(now ? now->revision() : 0);
  intro += QStringLiteral(" ") + (before ? tr("Compared with %1 (revision %2).").arg(QDir::toNativeSeparators(wizard_->previousCalibration())).arg(before->revision())
                                         : tr("There is no previous calibration to compare with."));
  if (!accepted.isEmpty()) intro += QStringLiteral(" ") + tr("Accepted: %1.").arg(accepted.join(QStringLiteral(", ")));
  if (!skipped.isEmpty()) intro += QStringLiteral(" ") + tr("Not calibrated in this run: %1.").arg(skipped.join(QStringLiteral(", ")));
  if (!error.isEmpty()) intro += QStringLiteral("\n") + error;
  intro_->setText(intro);

  const md::Rig nominalNow = now ? now->nominalRig() : wizard_->rig();
  const md::Rig nominalBefore = before ? before->nominalRig() : nominalNow;
  for (const std::string& name : md::calibration::CalibrationFile::sectionNames()) {
    const bool hasNow = now && now->has(name), hasBefore = before && before->has(name);
    if (!hasNow && !hasBefore) continue;
    const QVector<CalibrationFigure> fn = hasNow ? sectionFigures(name, now->section(name), nominalNow) : QVector<CalibrationFigure>{};
    const QVector<CalibrationFigure> fb = hasBefore ? sectionFigures(name, before->section(name), nominalBefore) : QVector<CalibrationFigure>{};
    QStringList names;
    for (const auto& f : fn) names << f.name;
    for (const auto& f : fb)
      if (!names.contains(f.name)) names << f.name;
    bool first = true;
    for (const QString& fig : names) {
      auto find = [&](const QVector<CalibrationFigure>& v) {
        for (const auto& f : v)
          if (f.name == fig) return f.text;
        return QStringLiteral("–");
      };
      const int r = table_->rowCount();
      table_->insertRow(r);
      table_->setItem(r, 0, new QTableWidgetItem(first ? toQ(name) : QString()));
      table_->setItem(r, 1, new QTableWidgetItem(fig));
      table_->setItem(r, 2, new QTableWidgetItem(find(fb)));
      table_->setItem(r, 3, new QTableWidgetItem(find(fn)));
      first = false;
    }
  }
  apply_->setEnabled(now.has_value());
  reference_->setEnabled(now.has_value());
}

// ---------------------------------------------------------------------------------------------
// CalibrationWizard

// The workers' way back to the wizard: progress is posted while `target` is set (the destructor
// clears it), at most every 100 ms.
struct CalibrationWizard::Link {
  std::mutex m;
  CalibrationWizard* target = nullptr;
  std::chrono::steady_clock::time_point last{};
  template <class F>
  void post(F f, bool always = false) {
    const std::lock_guard<std::mutex> lock(m);
    if (!target) return;
    const auto now = std::chrono::steady_clock::now();
    if (!always && now - last < std::chrono::milliseconds(100)) return;
    last = now;
    CalibrationWizard* w = target;
    QMetaObject::invokeMethod(w, [w, f = std::move(f)] { f(w); }, Qt::QueuedConnection);
  }
};

CalibrationWizard::CalibrationWizard(const CalibrationWizardOptions& options, DevicePanel* devices, StudioDocument* document,
                                     QWidget* parent)
    : QWizard(parent), options_(options), devices_(devices), document_(document), link_(std::make_shared<Link>()) {
  initStudioResources();
  setObjectName(QStringLiteral("calibrationWizard"));
  setWindowTitle(tr("Calibrate the rig"));
  setWizardStyle(QWizard::ClassicStyle);
  setOption(QWizard::NoBackButtonOnStartPage);
  setOption(QWizard::HaveFinishButtonOnEarlyPages, false);
  link_->target = this;
  if (options_.calibration_dir.isEmpty())
    options_.calibration_dir = QDir::home().filePath(QStringLiteral("microdome-calibrations/calibration-") +
                                                     QDateTime::currentDateTime().toString(QStringLiteral("yyyyMMdd-HHmmss")));
  if (options_.captures_dir.isEmpty()) options_.captures_dir = QDir::cleanPath(options_.calibration_dir) + QStringLiteral("-captures");
  loadRig();

  runner_ = new CaptureRunner(this);
  runner_->setFrameInterval_ms(200);
  connect(runner_, &CaptureRunner::progress, this, [this](const md::capture::CaptureProgress& p) {
    if (!running_) return;
    const double f = p.conditions_total > 0 ? double(p.conditions_done) / p.conditions_total : 0.0;
    running_->captureProgress(f, tr("Capturing %1 (%2 of %3)").arg(toQ(p.condition)).arg(p.conditions_done).arg(p.conditions_total));
  });
#ifdef MICRODOME_HAVE_LIVEVIEW
  connect(runner_, &CaptureRunner::frameCaptured, this, [this](const QString&, const md::dev::Frame& f) {
    if (running_ && running_->liveView()) running_->liveView()->showFrame(f);
  });
#endif
  connect(runner_, &CaptureRunner::finished, this, &CalibrationWizard::onCaptureFinished);
  calib_watcher_ = new QFutureWatcher<Outcome>(this);
  connect(calib_watcher_, &QFutureWatcher<Outcome>::finished, this, &CalibrationWizard::onCalibrated);
  place_watcher_ = new QFutureWatcher<QString>(this);

  for (const auto& info : md::calibration::calibrationParts()) {
    auto* page = new CalibrationPartPage(this, info);
    pages_ << page;
    addPage(page);
  }
  summary_ = new CalibrationSummaryPage(this);
  addPage(summary_);
  connect(this, &QWizard::currentIdChanged, this, &CalibrationWizard::onPageChanged);
  if (devices_)
    connect(devices_, &DevicePanel::liveCamera, this, [this](md::dev::Camera* c) {
      setLiveCamera(c);
    });
  resize(1100, 720);
}

CalibrationWizard::~CalibrationWizard() {
  {
    const std::lock_guard<std::mutex> lock(link_->m);
    link_->target = nullptr;
  }
  if (cancel_) cancel_->cancel();
  if (release_connection_) disconnect(release_connection_);
  restoreSample();
  if (runner_->isRunning() && devices_) devices_->reopen();
}

void CalibrationWizard::loadRig() {
  rig_ = md::Rig();
  rig_.lights = md::defaultDomeLayout();
  try {
    const fs::path path = options_.rig_file.isEmpty() ? md::dev::defaultRigPath() : toPath(options_.rig_file);
    const md::dev::RigFile rf = md::dev::RigFile::load(path);
    rig_.name = rf.name.empty() ? "rig" : rf.name;
    if (const md::dev::DeviceSpec* cam = rf.find(md::dev::DeviceKind::Camera); cam && cam->driver == "sim") {
      simulated_ = true;
      const JsonRef s = cam->settingsRef();
      world_ = md::dev::SimWorld::shared(s.strOr("world", "default"));
      original_sample_ = world_->samplePreset();
      if (s.has("scene")) {
        // the world may not be configured by a camera yet: what the rig file puts on the stage
        const std::string rigPreset = s["scene"].strOr("preset", original_sample_);
        if (!devices_ || !devices_->isActive()) original_sample_ = rigPreset;
        rig_.camera.width = rig_.camera.height = int(s["scene"].numOr("size", rig_.camera.width));
        rig_.camera.pixel_pitch_um = s["scene"].numOr("pixel_pitch_um", rig_.camera.pixel_pitch_um);
      }
    }
    // the previous calibration: given, or the rig file's reference
    previous_ = options_.previous_calibration;
    if (previous_.isEmpty()) {
      const Json doc = readJsonFile(path);
      if (doc.contains("calibration") && doc["calibration"].is_string()) {
        fs::path p = doc["calibration"].get<std::string>();
        if (p.is_relative()) p = path.parent_path() / p;
        previous_ = toQ(p.lexically_normal());
      }
    }
  } catch (const std::exception& e) {
    message_ = toQ(std::string(e.what()));
    md::log::warning("calibration wizard", std::string(e.what()));
  }
  // the previous calibration is this folder's state before this run (when it has one)
  if (previous_.isEmpty() && fs::exists(toPath(options_.calibration_dir) / "calibration.json")) {
    const fs::path before = toPath(options_.captures_dir) / "previous-calibration";
    try {
      fs::remove_all(before);
      copyCalibration(toPath(options_.calibration_dir), before);
      previous_ = toQ(before);
    } catch (const std::exception& e) {
      md::log::warning("calibration wizard", std::string(e.what()));
    }
  }
}

CalibrationPartPage* CalibrationWizard::partPage(const std::string& part) const {
  for (auto* p : pages_)
    if (p->info().part == part) return p;
  return nullptr;
}

QString CalibrationWizard::placedSample() const { return world_ ? toQ(world_->samplePreset()) : QString(); }

void CalibrationWizard::setLiveCamera(md::dev::Camera* camera) {
  camera_ = camera;
  if (auto* p = qobject_cast<CalibrationPartPage*>(currentPage())) p->setCamera(camera);
}

void CalibrationWizard::onPageChanged(int) {
  for (auto* p : pages_) p->setCamera(p == currentPage() ? camera_.data() : nullptr);
}

void CalibrationWizard::placeTarget(CalibrationPartPage* page) {
  if (!world_ || !options_.place_targets) return;
  const std::string preset = page->info().target;
  page->setPlacing(true, tr("The simulated rig places the %1 on the stage for you...").arg(toQ(preset)));
  auto world = world_;
  auto* watcher = new QFutureWatcher<QString>(this);
  QPointer<CalibrationPartPage> p = page;
  connect(watcher, &QFutureWatcher<QString>::finished, this, [this, watcher, p, preset] {
    const QString error = watcher->result();
    watcher->deleteLater();
    if (!p) return;
    if (error.isEmpty()) {
      p->setPlacing(false, tr("The simulated rig has placed the %1 on the stage.").arg(toQ(preset)));
      emit samplePlaced(toQ(p->info().part), toQ(preset));
    } else {
      p->setPlacing(false, tr("The simulated rig could not place the %1: %2").arg(toQ(preset), error));
    }
  });
  watcher->setFuture(QtConcurrent::run([world, preset]() -> QString {
    try {
      world->placeSample(preset);
      return {};
    } catch (const std::exception& e) {
      return QString::fromStdString(e.what());
    }
  }));
}

void CalibrationWizard::restoreSample() {
  if (!world_ || !options_.place_targets || original_sample_.empty()) return;
  try {
    world_->placeSample(original_sample_);  // its scene is kept when it was built: no waiting
  } catch (const std::exception&) {
  }
}

QString CalibrationWizard::nextCaptureDir(const std::string& part) const {
  const QDir d(options_.captures_dir);
  for (int n = 1;; ++n) {
    const QString name = QStringLiteral("%1-%2").arg(toQ(part)).arg(n);
    if (!d.exists(name) && !d.exists(name + QStringLiteral(".calibration"))) return d.filePath(name);
  }
}

bool CalibrationWizard::startPart(const std::string& part) {
  CalibrationPartPage* page = partPage(part);
  if (!page || busy_) {
    message_ = busy_ ? tr("Another part is running.") : tr("Unknown part %1.").arg(toQ(part));
    return false;
  }
  if (page->reuseChecked())
    if (CalibrationPartPage* other = partPage(page->reusePart()); other && !other->sessions().isEmpty()) {
      busy_ = true;
      running_ = page;
      for (auto* p : pages_) p->updateButtons();
      runCalibration(page, other->sessions(), nextCaptureDir(part) + QStringLiteral(".calibration"));
      return true;
    }
  busy_ = true;
  running_ = page;
  page->captureStarted();
  for (auto* p : pages_) p->updateButtons();
  runCapture(page);
  return true;
}

void CalibrationWizard::runCapture(CalibrationPartPage* page) {
  const std::string part = page->info().part;
  running_dir_ = nextCaptureDir(part);
  md::capture::CaptureRequest rq;
  rq.rig_file = toPath(options_.rig_file);
  rq.out = toPath(running_dir_);
  rq.name = "calibration target: " + page->info().target;
  rq.description = "calibration capture for '" + part + "' (studio calibration wizard)";
  rq.time_scale = options_.time_scale;
  try {
    fs::create_directories(toPath(options_.captures_dir));
    const fs::path planFile = toPath(running_dir_ + QStringLiteral(".plan.json"));
    writeJsonFile(planFile, wizardPlan(rig_, part, options_.point_lights).toJson());
    rq.plan = planFile.string();
  } catch (const std::exception& e) {
    finishPart(page, false, toQ(std::string(e.what())));
    return;
  }
  auto go = [this, rq] {
    if (release_connection_) disconnect(release_connection_);
    release_connection_ = {};
    if (!runner_->start(rq, options_.engine)) {
      if (devices_) devices_->reopen();
      if (running_) finishPart(running_, false, tr("The capture could not start."));
    }
  };
  if (devices_ && devices_->isActive() && !devices_->isReleased()) {
    devices_->setDomeViewBusy(true);
    release_connection_ = connect(devices_, &DevicePanel::released, this, go, Qt::QueuedConnection);
    devices_->releaseDevices();
  } else {
    go();
  }
}

void CalibrationWizard::onCaptureFinished(bool ok, bool cancelled, const QString& message, const QString& dir) {
  if (devices_ && devices_->isActive()) {
    devices_->setDomeViewBusy(false);
    devices_->reopen();
  }
  CalibrationPartPage* page = running_;
  if (!page) {
    busy_ = false;
    return;
  }
  if (!ok) {
    finishPart(page, false, cancelled ? tr("The capture was cancelled.") : tr("The capture failed: %1").arg(message));
    return;
  }
  const QString session = dir.isEmpty() ? running_dir_ : dir;
  runCalibration(page, {session}, session + QStringLiteral(".calibration"));
}

void CalibrationWizard::runCalibration(CalibrationPartPage* page, const QStringList& sessions, const QString& attempt) {
  page->calibrating();
  const std::string part = page->info().part;
  running_sessions_ = sessions;
  running_attempt_ = attempt;
  md::calibration::CalibrateRequest rq;
  for (const QString& s : sessions) rq.sessions.push_back(toPath(s));
  rq.calibration_dir = toPath(attempt);
  if (auto it = options_.part_options.find(part); it != options_.part_options.end()) rq.options = it->second;
  // The stage normal takes the accepted chrome-ball capture as its intensity reference (its
  // highlights' fluxes break the normal/intensity trade of one flat target; docs/calibration.md).
  if (part == "stage" && !rq.options.contains("ball"))
    if (CalibrationPartPage* lights = partPage("lights"); lights && lights->isAccepted() && !lights->sessions().isEmpty())
      rq.options["ball"] = lights->sessions().front().toStdString();
  cancel_ = std::make_shared<md::CancelToken>();
  const auto cancel = cancel_;
  const auto link = link_;
  const fs::path caldir = toPath(options_.calibration_dir);
  calib_watcher_->setFuture(QtConcurrent::run([part, rq, cancel, link, caldir]() -> Outcome {
    Outcome o;
    try {
      fs::remove_all(rq.calibration_dir);
      copyCalibration(caldir, rq.calibration_dir);  // the sections accepted so far (a part may use them)
      auto progress = [link](double f, const std::string& text) {
        const QString t = QString::fromStdString(text);
        link->post([f, t](CalibrationWizard* w) {
          if (w->running_) w->running_->captureProgress(f, t);
        });
      };
      o.report = md::calibration::calibratePart(part, rq, progress, cancel.get());
      o.image = rq.sessions.empty() ? cv::Mat() : allOnImage(rq.sessions.front());
      o.ok = true;
    } catch (const std::exception& e) {
      o.message = QString::fromStdString(e.what());
    }
    return o;
  }));
}

void CalibrationWizard::onCalibrated() {
  const Outcome o = calib_watcher_->result();
  CalibrationPartPage* page = running_;
  if (!page) {
    busy_ = false;
    return;
  }
  const QStringList sessions = running_sessions_;
  if (o.ok) {
    try {
      const Session s = Session::open(toPath(sessions.front()), Session::Mode::ReadOnly);
      rig_ = s.rig();
    } catch (const std::exception&) {
    }
    busy_ = false;
    running_ = nullptr;
    page->showResult(sessions, running_attempt_, o.report, o.image);
    for (auto* p : pages_) p->updateButtons();
    md::log::info("calibration wizard", page->info().part + " calibrated");
    emit partFinished(toQ(page->info().part), true, QString());
  } else {
    finishPart(page, false, o.message);
  }
}

void CalibrationWizard::finishPart(CalibrationPartPage* page, bool ok, const QString& message) {
  busy_ = false;
  running_ = nullptr;
  message_ = message;
  if (!ok) {
    page->showFailure(message);
    md::log::warning("calibration wizard", page->info().part + ": " + message.toStdString());
  }
  for (auto* p : pages_) p->updateButtons();
  emit partFinished(toQ(page->info().part), ok, message);
}

bool CalibrationWizard::acceptPart(const std::string& part) {
  CalibrationPartPage* page = partPage(part);
  if (!page || page->state() != CalibrationPartPage::State::Done) {
    message_ = tr("There is no result to accept.");
    return false;
  }
  try {
    const md::calibration::CalibrationFile attempt = md::calibration::CalibrationFile::open(toPath(page->attemptDir()));
    // A part may write more than its own section (none today); every section the attempt changed
    // beyond the calibration's comes along.
    md::calibration::CalibrationFile cal = md::calibration::CalibrationFile::openOrCreate(toPath(options_.calibration_dir), attempt.nominalRig());
    const std::string section = attempt.has(part) ? part : std::string();
    if (section.empty()) throw md::InputError(attempt.jsonPath().string(), "/sections", "has no " + part + " section");
    const fs::path maps = toPath(page->attemptDir()) / "maps";
    if (fs::is_directory(maps)) {
      fs::create_directories(cal.dir() / "maps");
      fs::copy(maps, cal.dir() / "maps", fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    }
    cal.setSection(part, attempt.section(part));
  } catch (const std::exception& e) {
    message_ = toQ(std::string(e.what()));
    return false;
  }
  emit partAccepted(toQ(part));
  return true;
}

bool CalibrationWizard::applyToSession() {
  if (!document_ || !document_->isOpen()) {
    message_ = tr("No session is open.");
    return false;
  }
  if (!document_->isWritable()) {
    message_ = tr("The open session is read-only.");
    return false;
  }
  const QString dir = document_->dir();
  try {
    const md::calibration::CalibrationFile cal = md::calibration::CalibrationFile::open(toPath(options_.calibration_dir));
    Session s = Session::open(toPath(dir), Session::Mode::ReadWrite);
    md::calibration::applyCalibrationToSession(s, cal);
  } catch (const std::exception& e) {
    message_ = toQ(std::string(e.what()));
    return false;
  }
  QString error;
  if (!document_->reload(&error)) md::log::warning("calibration wizard", "reload: " + error.toStdString());
  emit applied(dir);
  return true;
}

bool CalibrationWizard::referenceFromRigFile(const QString& rig_file) {
  try {
    const fs::path src = options_.rig_file.isEmpty() ? md::dev::defaultRigPath() : toPath(options_.rig_file);
    Json doc = readJsonFile(fs::exists(toPath(rig_file)) ? toPath(rig_file) : src);
    (void)md::dev::RigFile::parse(doc, rig_file.toStdString());  // still a valid rig file
    const fs::path cal = fs::absolute(toPath(options_.calibration_dir));
    (void)md::calibration::CalibrationFile::open(cal);  // something to reference
    doc["calibration"] = cal.string();
    writeJsonFile(toPath(rig_file), doc);
  } catch (const std::exception& e) {
    message_ = toQ(std::string(e.what()));
    return false;
  }
  return true;
}

void CalibrationWizard::done(int result) {
  if (busy_) {
    if (runner_->isRunning()) runner_->cancel();
    if (cancel_) cancel_->cancel();
  }
  restoreSample();
  QWizard::done(result);
}

}  // namespace md::studio
