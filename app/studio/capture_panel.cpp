#include "app/studio/capture_panel.hpp"

#include "devices/capture/capture_options.hpp"

#include <QBrush>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QPalette>
#include <QPixmap>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QSplitter>
#include <QTableWidget>
#include <QToolButton>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "app/studio/capture_runner.hpp"
#include "app/studio/device_panel.hpp"
#include "core/capture/standard_plan.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/util/json_util.hpp"
#include "devices/capture/capture_options.hpp"
#include "core/util/log.hpp"
#include "devices/rig/rig_file.hpp"
#include "widgets/domeview/dome_view.hpp"
#include "widgets/session/session_panel.hpp"
#ifdef MICRODOME_HAVE_LIVEVIEW
#include "widgets/liveview/live_view.hpp"
#endif

namespace md::studio {

namespace cap = md::capture;
namespace fs = std::filesystem;

double estimatedCaptureSeconds(const md::CapturePlan& plan) {
  double s = 0;
  for (const md::LightCondition& c : plan.conditions) {
    const std::vector<double> e = plan.exposuresFor(c);
    for (double us : e) s += us * 1e-6 + 0.008;
    s += 0.066;
  }
  return s;
}

namespace {

QString formatDuration(double s) {
  if (s < 90) return QObject::tr("%1 s").arg(s, 0, 'f', 0);
  if (s < 5400) return QObject::tr("%1 min").arg(s / 60, 0, 'f', 0);
  return QObject::tr("%1 h").arg(s / 3600, 0, 'f', 1);
}

// The standard plan on the default dome (what the default rig captures), computed once.
const md::CapturePlan& standardPlan() {
  static const md::CapturePlan plan = [] {
    md::Rig r;
    r.lights = md::defaultDomeLayout();
    return md::standardCapturePlan(r);
  }();
  return plan;
}

// A downscaled 8-bit picture of a raw frame (the preview without the live view).
[[maybe_unused]] QImage previewImage(const md::dev::Frame& f, int max_side) {
  if (f.empty()) return {};
  const int step = std::max(1, std::max(f.width(), f.height()) / std::max(1, max_side));
  cv::Mat small;
  if (step > 1) cv::resize(f.data, small, cv::Size(std::max(1, f.width() / step), std::max(1, f.height() / step)), 0, 0, cv::INTER_NEAREST);
  else small = f.data;
  md::dev::Frame g = f;
  g.data = small;
  cv::Mat rgb = g.toLinearRgb();  // CV_32FC3, 1 = full scale
  cv::Mat u8;
  rgb.convertTo(u8, CV_8UC3, 255.0);
  QImage img(u8.data, u8.cols, u8.rows, int(u8.step), QImage::Format_RGB888);
  return img.copy();
}

}  // namespace

CapturePanel::CapturePanel(QWidget* parent) : QWidget(parent), runner_(new CaptureRunner(this)) {
  setObjectName(QStringLiteral("capturePanel"));
  auto* lay = new QVBoxLayout(this);

  setup_box_ = new QGroupBox(this);
  auto* form = new QFormLayout(setup_box_);
  rig_label_ = new QLabel(this);
  rig_combo_ = new QComboBox(this);
  rig_combo_->setObjectName(QStringLiteral("rigCombo"));
  form->addRow(rig_label_, rig_combo_);
  plan_label_ = new QLabel(this);
  plan_combo_ = new QComboBox(this);
  plan_combo_->setObjectName(QStringLiteral("planCombo"));
  plan_combo_->addItem(QString());  // Standard
  plan_combo_->addItem(QString());  // Plan file...
  form->addRow(plan_label_, plan_combo_);
  plan_info_ = new QLabel(this);
  plan_info_->setObjectName(QStringLiteral("planInfo"));
  plan_info_->setWordWrap(true);
  form->addRow(QString(), plan_info_);
  out_label_ = new QLabel(this);
  auto* outRow = new QHBoxLayout;
  out_edit_ = new QLineEdit(this);
  out_edit_->setObjectName(QStringLiteral("outputEdit"));
  out_browse_ = new QToolButton(this);
  out_browse_->setText(QStringLiteral("…"));
  outRow->addWidget(out_edit_, 1);
  outRow->addWidget(out_browse_);
  form->addRow(out_label_, outRow);
  name_label_ = new QLabel(this);
  name_edit_ = new QLineEdit(this);
  name_edit_->setObjectName(QStringLiteral("sampleNameEdit"));
  form->addRow(name_label_, name_edit_);
  description_label_ = new QLabel(this);
  description_edit_ = new QLineEdit(this);
  description_edit_->setObjectName(QStringLiteral("descriptionEdit"));
  form->addRow(description_label_, description_edit_);
  scale_label_ = new QLabel(this);
  scale_spin_ = new QDoubleSpinBox(this);
  scale_spin_->setObjectName(QStringLiteral("timeScaleSpin"));
  scale_spin_->setRange(0.0, 1000.0);
  scale_spin_->setDecimals(2);
  scale_spin_->setSingleStep(0.1);
  scale_spin_->setValue(1.0);
  form->addRow(scale_label_, scale_spin_);
  lay->addWidget(setup_box_);

  // The engine's options, one field per entry of the declared table (the CLI's flags).
  options_box_ = new QGroupBox(this);
  options_box_->setObjectName(QStringLiteral("captureOptions"));
  options_box_->setCheckable(true);
  options_box_->setChecked(false);
  auto* optForm = new QFormLayout(options_box_);
  for (const auto& spec : md::capture::engineOptionSpecs()) {
    QWidget* field = nullptr;
    const QString name = QString::fromStdString(spec.name);
    if (spec.type == md::capture::OptionSpec::Type::Flag) {
      field = new QCheckBox(options_box_);
    } else if (spec.type == md::capture::OptionSpec::Type::Integer) {
      auto* sb = new QSpinBox(options_box_);
      sb->setRange(int(spec.minimum), int(spec.maximum));
      field = sb;
    } else {
      auto* sb = new QDoubleSpinBox(options_box_);
      sb->setDecimals(3);
      sb->setRange(spec.minimum, spec.maximum);
      if (!spec.unit.empty()) sb->setSuffix(" " + QString::fromStdString(spec.unit));
      field = sb;
    }
    field->setObjectName("option-" + name);
    field->setToolTip(QString::fromStdString(spec.help));
    optForm->addRow(name, field);
    option_fields_.push_back(field);
  }
  // Collapsed by default: the fields show when the box is ticked.
  auto showFields = [this](bool on) {
    for (QWidget* w : option_fields_) w->setVisible(on);
    for (QLabel* l : options_box_->findChildren<QLabel*>()) l->setVisible(on);
  };
  connect(options_box_, &QGroupBox::toggled, this, showFields);
  showFields(false);
  options_box_->setEnabled(true);
  for (QWidget* w : option_fields_) w->setEnabled(true);
  lay->addWidget(options_box_);
  setEngineOptions({});

  auto* buttons = new QGridLayout;
  start_ = new QPushButton(this);
  start_->setObjectName(QStringLiteral("startButton"));
  pause_ = new QPushButton(this);
  pause_->setObjectName(QStringLiteral("pauseButton"));
  resume_ = new QPushButton(this);
  resume_->setObjectName(QStringLiteral("resumeButton"));
  cancel_ = new QPushButton(this);
  cancel_->setObjectName(QStringLiteral("cancelButton"));
  resume_capture_ = new QPushButton(this);
  resume_capture_->setObjectName(QStringLiteral("resumeCaptureButton"));
  buttons->addWidget(start_, 0, 0);
  buttons->addWidget(pause_, 0, 1);
  buttons->addWidget(resume_, 0, 2);
  buttons->addWidget(cancel_, 0, 3);
  buttons->addWidget(resume_capture_, 1, 0, 1, 2);
  lay->addLayout(buttons);

  progress_ = new QProgressBar(this);
  progress_->setObjectName(QStringLiteral("captureProgress"));
  progress_->setRange(0, 1000);
  progress_->setValue(0);
  progress_->setTextVisible(true);
  lay->addWidget(progress_);
  pause_label_ = new QLabel(this);
  pause_label_->setObjectName(QStringLiteral("pauseLine"));
  pause_label_->setWordWrap(true);
  pause_label_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);  // long paths do not widen the panel
  lay->addWidget(pause_label_);

  auto* split = new QSplitter(Qt::Vertical, this);
  table_ = new QTableWidget(0, 3, split);
  table_->setObjectName(QStringLiteral("conditionTable"));
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->verticalHeader()->setVisible(false);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setSectionResizeMode(1, QHeaderView::Stretch);
#ifdef MICRODOME_HAVE_LIVEVIEW
  auto* live = new md::widgets::LiveView(split);
  live->setObjectName(QStringLiteral("capturePreview"));
  preview_ = live;
#else
  auto* label = new QLabel(split);
  label->setObjectName(QStringLiteral("capturePreview"));
  label->setAlignment(Qt::AlignCenter);
  label->setMinimumHeight(120);
  preview_ = label;
#endif
  // the preview takes the panel's width, whatever its own controls would like
  preview_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  preview_->setMinimumHeight(200);
  split->addWidget(table_);
  split->addWidget(preview_);
  lay->addWidget(split, 1);

  fillRigCombo();
  connect(rig_combo_, QOverload<int>::of(&QComboBox::activated), this, &CapturePanel::onRigActivated);
  connect(plan_combo_, QOverload<int>::of(&QComboBox::activated), this, &CapturePanel::onPlanActivated);
  connect(out_browse_, &QToolButton::clicked, this, [this] {
    const QString d = QFileDialog::getSaveFileName(this, tr("New Capture Session Folder"),
                                                   out_edit_->text().isEmpty() ? QDir::homePath() : out_edit_->text());
    if (!d.isEmpty()) out_edit_->setText(d);
  });
  connect(out_edit_, &QLineEdit::textChanged, this, &CapturePanel::updateButtons);
  connect(start_, &QPushButton::clicked, this, [this] { startCapture(); });
  connect(pause_, &QPushButton::clicked, this, &CapturePanel::pauseCapture);
  connect(resume_, &QPushButton::clicked, this, &CapturePanel::resumeCapture);
  connect(cancel_, &QPushButton::clicked, this, &CapturePanel::cancelCapture);
  connect(resume_capture_, &QPushButton::clicked, this, [this] { resumeInterrupted(); });

  connect(runner_, &CaptureRunner::prepared, this, &CapturePanel::onPrepared);
  connect(runner_, &CaptureRunner::progress, this, &CapturePanel::onProgress);
  connect(runner_, &CaptureRunner::conditionStatus, this, &CapturePanel::onConditionStatus);
  connect(runner_, &CaptureRunner::frameCaptured, this, &CapturePanel::onFrame);
  connect(runner_, &CaptureRunner::paused, this, &CapturePanel::onPaused);
  connect(runner_, &CaptureRunner::resumed, this, &CapturePanel::onResumed);
  connect(runner_, &CaptureRunner::finished, this, &CapturePanel::onFinished);

  retranslate();
  updatePlanInfo();
  updateButtons();
}

// A running capture is cancelled by the runner's destructor; its thread ends by itself.
CapturePanel::~CapturePanel() {
  if (release_connection_) disconnect(release_connection_);
}

void CapturePanel::setDomeView(md::widgets::DomeView* view) { dome_view_ = view; }
void CapturePanel::setDevicePanel(DevicePanel* panel) { device_panel_ = panel; }

// ---------------- setup ----------------

void CapturePanel::fillRigCombo() {
  rig_combo_->clear();
  const QString def = QString::fromStdString(md::dev::defaultRigPath().string());
  rig_combo_->addItem(QString(), QString());  // the default rig (text in retranslate)
  std::error_code ec;
  const fs::path dir = md::dev::rigsDirectory();
  QStringList found;
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".json") found << QString::fromStdString(e.path().string());
  found.sort();
  for (const QString& f : found) {
    if (QFileInfo(f) == QFileInfo(def)) continue;
    rig_combo_->addItem(QFileInfo(f).completeBaseName(), f);
  }
  rig_combo_->addItem(QString(), QStringLiteral("<browse>"));  // Rig file...
  rig_combo_->setCurrentIndex(0);
  last_rig_index_ = 0;
}

void CapturePanel::setRigFile(const QString& path) {
  int index = 0;
  if (!path.isEmpty()) {
    index = -1;
    for (int i = 1; i < rig_combo_->count() - 1; ++i)
      if (QFileInfo(rig_combo_->itemData(i).toString()) == QFileInfo(path)) index = i;
    if (index < 0) {
      index = rig_combo_->count() - 1;
      rig_combo_->insertItem(index, QFileInfo(path).fileName(), path);
      rig_combo_->setItemData(index, path, Qt::ToolTipRole);
    }
  }
  const bool changed = rigFile() != path || rig_combo_->currentIndex() != index;
  rig_combo_->setCurrentIndex(index);
  last_rig_index_ = index;
  if (changed) emit rigFileChanged(rigFile());
}

QString CapturePanel::rigFile() const {
  const QString d = rig_combo_->currentData().toString();
  return d == QLatin1String("<browse>") ? QString() : d;
}

void CapturePanel::onRigActivated(int index) {
  if (rig_combo_->itemData(index).toString() == QLatin1String("<browse>")) {
    const QString f = QFileDialog::getOpenFileName(this, tr("Rig File"), QString::fromStdString(md::dev::rigsDirectory().string()),
                                                   tr("Rig files (*.json)"));
    if (f.isEmpty()) {
      rig_combo_->setCurrentIndex(last_rig_index_);
      return;
    }
    setRigFile(f);
    return;
  }
  const bool changed = index != last_rig_index_;
  last_rig_index_ = index;
  if (changed) emit rigFileChanged(rigFile());
}

void CapturePanel::setPlanFile(const QString& path) {
  if (path.isEmpty()) {
    plan_combo_->setCurrentIndex(0);
  } else {
    while (plan_combo_->count() > 2) plan_combo_->removeItem(2);
    plan_combo_->addItem(QFileInfo(path).fileName(), path);
    plan_combo_->setItemData(2, path, Qt::ToolTipRole);
    plan_combo_->setCurrentIndex(2);
  }
  last_plan_index_ = plan_combo_->currentIndex();
  updatePlanInfo();
}

QString CapturePanel::planFile() const { return plan_combo_->currentIndex() >= 2 ? plan_combo_->currentData().toString() : QString(); }

void CapturePanel::onPlanActivated(int index) {
  if (index == 1) {
    const QString f = QFileDialog::getOpenFileName(this, tr("Capture Plan"), QString(), tr("Capture plans (*.json)"));
    if (f.isEmpty()) {
      plan_combo_->setCurrentIndex(last_plan_index_);
      return;
    }
    setPlanFile(f);
    return;
  }
  last_plan_index_ = index;
  updatePlanInfo();
}

void CapturePanel::updatePlanInfo() {
  plan_error_.clear();
  plan_conditions_ = 0;
  plan_estimate_s_ = 0;
  const QString file = planFile();
  try {
    if (file.isEmpty()) {
      const md::CapturePlan& p = standardPlan();
      plan_conditions_ = int(p.conditions.size());
      plan_estimate_s_ = estimatedCaptureSeconds(p);
    } else {
      const std::string f = file.toStdString();
      const md::Json doc = md::readJsonFile(f);
      const md::CapturePlan p = md::CapturePlan::fromJson(md::JsonRef(doc, f), md::defaultDomeLayout().size());
      plan_conditions_ = int(p.conditions.size());
      plan_estimate_s_ = estimatedCaptureSeconds(p);
    }
  } catch (const std::exception& e) {
    plan_error_ = QString::fromStdString(e.what());
  }
  if (!plan_error_.isEmpty())
    plan_info_->setText(tr("The plan cannot be read: %1").arg(plan_error_));
  else
    plan_info_->setText(tr("%n condition(s), about %1 at real timing", "", plan_conditions_).arg(formatDuration(plan_estimate_s_)));
  updateButtons();
}

void CapturePanel::setOutputDir(const QString& dir) { out_edit_->setText(dir); }
QString CapturePanel::outputDir() const { return out_edit_->text().trimmed(); }
void CapturePanel::setSampleName(const QString& name) { name_edit_->setText(name); }
void CapturePanel::setDescription(const QString& text) { description_edit_->setText(text); }
void CapturePanel::setTimeScale(double scale) { scale_spin_->setValue(scale); }
double CapturePanel::timeScale() const { return scale_spin_->value(); }

// ---------------- control ----------------

void CapturePanel::setMessage(const QString& m) {
  message_ = m;
  pause_label_->setText(m);
}

bool CapturePanel::startCapture() {
  if (busy_) {
    setMessage(tr("A capture is already running."));
    return false;
  }
  if (outputDir().isEmpty()) {
    setMessage(tr("Choose an output folder for the new session."));
    return false;
  }
  if (QFileInfo::exists(outputDir())) {
    setMessage(tr("%1 already exists; a capture writes a new folder.").arg(QDir::toNativeSeparators(outputDir())));
    return false;
  }
  if (!plan_error_.isEmpty()) {
    setMessage(tr("The plan cannot be read: %1").arg(plan_error_));
    return false;
  }
  cap::CaptureRequest req;
  req.rig_file = rigFile().toStdString();
  req.out = outputDir().toStdString();
  req.plan = planFile().isEmpty() ? std::string("standard") : planFile().toStdString();
  req.name = name_edit_->text().trimmed().toStdString();
  req.description = description_edit_->text().trimmed().toStdString();
  req.time_scale = timeScale();
  pending_request_ = req;
  pending_resume_.clear();
  launch(false);
  return true;
}

void CapturePanel::setLiveCamera(md::dev::Camera* camera) {
#ifdef MICRODOME_HAVE_LIVEVIEW
  static_cast<md::widgets::LiveView*>(preview_)->setCamera(camera);
#else
  (void)camera;
#endif
}

void CapturePanel::setEngineOptions(const md::capture::EngineOptions& o) {
  engine_options_ = o;
  const auto& specs = md::capture::engineOptionSpecs();
  for (int i = 0; i < option_fields_.size(); ++i) {
    const double v = specs[size_t(i)].get(o);
    if (auto* c = qobject_cast<QCheckBox*>(option_fields_[i])) c->setChecked(v != 0);
    else if (auto* sb = qobject_cast<QSpinBox*>(option_fields_[i])) sb->setValue(int(std::lround(v)));
    else if (auto* db = qobject_cast<QDoubleSpinBox*>(option_fields_[i])) db->setValue(v);
  }
}

md::capture::EngineOptions CapturePanel::engineOptions() const {
  md::capture::EngineOptions o = engine_options_;
  const auto& specs = md::capture::engineOptionSpecs();
  for (int i = 0; i < option_fields_.size(); ++i) {
    double v = 0;
    if (auto* c = qobject_cast<QCheckBox*>(option_fields_[i])) v = c->isChecked() ? 1 : 0;
    else if (auto* sb = qobject_cast<QSpinBox*>(option_fields_[i])) v = sb->value();
    else if (auto* db = qobject_cast<QDoubleSpinBox*>(option_fields_[i])) v = db->value();
    specs[size_t(i)].set(o, v);
  }
  return o;
}

bool CapturePanel::resumeInterrupted() {
  if (busy_ || resumable_.isEmpty()) return false;
  pending_request_.reset();
  pending_resume_ = resumable_;
  launch(true);
  return true;
}

// The Device panel's devices are closed first (the capture's thread opens its own); the capture
// starts when they are.
void CapturePanel::launch(bool resume) {
  busy_ = true;
  setMessage(tr("Starting the capture..."));
  statuses_.clear();
  table_->setRowCount(0);
  current_ = -1;
  progress_->setValue(0);
  progress_->setFormat(tr("starting"));
  updateButtons();
  auto go = [this, resume] {
    if (release_connection_) disconnect(release_connection_);
    release_connection_ = {};
    bool ok = false;
    if (resume) ok = runner_->startResume(pending_resume_, timeScale(), engineOptions());
    else if (pending_request_) ok = runner_->start(*pending_request_, engineOptions());
    if (!ok) {
      busy_ = false;
      setMessage(tr("The capture could not start."));
      if (device_panel_) device_panel_->reopen();
      updateButtons();
      return;
    }
    dir_ = runner_->currentDir();
    emit captureStarted(dir_);
    updateButtons();
  };
  if (device_panel_) {
    device_panel_->setDomeViewBusy(true);
    release_connection_ = connect(device_panel_, &DevicePanel::released, this, go, Qt::QueuedConnection);
    device_panel_->releaseDevices();
  } else {
    go();
  }
}

void CapturePanel::pauseCapture() {
  if (runner_->isRunning()) runner_->pause();
}

void CapturePanel::resumeCapture() {
  if (runner_->isRunning()) runner_->resume();
}

void CapturePanel::cancelCapture() {
  if (runner_->isRunning()) {
    runner_->cancel();
    setMessage(tr("Cancelling at the next frame..."));
  }
}

void CapturePanel::setResumable(const QString& dir) {
  resumable_ = dir;
  updateButtons();
}

bool CapturePanel::isPaused() const { return runner_->isPaused(); }

QString CapturePanel::pauseLine() const { return pause_label_->text(); }

// ---------------- capture signals ----------------

QString CapturePanel::statusText(cap::ConditionStatus s) const {
  switch (s) {
    case cap::ConditionStatus::Pending: return tr("pending");
    case cap::ConditionStatus::Metering: return tr("metering");
    case cap::ConditionStatus::Capturing: return tr("capturing");
    case cap::ConditionStatus::Merging: return tr("merging");
    case cap::ConditionStatus::Done: return tr("done");
    case cap::ConditionStatus::Failed: return tr("failed");
  }
  return {};
}

void CapturePanel::onPrepared(const QString& dir, const md::Rig& rig, const md::CapturePlan& plan, const QVector<bool>& done) {
  dir_ = dir;
  rig_ = rig;
  plan_ = plan;
  const int n = int(plan.conditions.size());
  statuses_.fill(cap::ConditionStatus::Pending, n);
  table_->setUpdatesEnabled(false);
  table_->setRowCount(n);
  for (int i = 0; i < n; ++i) {
    const md::LightCondition& c = plan.conditions[size_t(i)];
    if (i < done.size() && done[i]) statuses_[i] = cap::ConditionStatus::Done;
    table_->setItem(i, 0, new QTableWidgetItem(QString::number(i + 1)));
    table_->setItem(i, 1, new QTableWidgetItem(QString::fromStdString(c.id)));
    table_->setItem(i, 2, new QTableWidgetItem(statusText(statuses_[i])));
  }
  table_->setUpdatesEnabled(true);
  if (dome_view_) dome_view_->setRig(rig);
  setMessage(tr("Capturing %n condition(s) into %1", "", n).arg(QDir::toNativeSeparators(dir)));
}

void CapturePanel::onProgress(const cap::CaptureProgress& p) {
  const double f = p.conditions_total > 0 ? double(p.conditions_done) / p.conditions_total : 0.0;
  progress_->setValue(int(std::lround(1000 * std::clamp(f, 0.0, 1.0))));
  QString text = tr("%1 of %2 conditions").arg(p.conditions_done).arg(p.conditions_total);
  if (!p.condition.empty()) text += QStringLiteral(" · ") + QString::fromStdString(p.condition);
  if (p.eta_s >= 0) text += QStringLiteral(" · ") + tr("ETA %1").arg(formatDuration(p.eta_s));
  if (p.paused) text += QStringLiteral(" · ") + tr("paused");
  progress_->setFormat(text);
}

void CapturePanel::onConditionStatus(int index, const QString& id, cap::ConditionStatus st) {
  (void)id;
  if (index < 0 || index >= statuses_.size()) return;
  statuses_[index] = st;
  if (QTableWidgetItem* it = table_->item(index, 2)) it->setText(statusText(st));
  if (st == cap::ConditionStatus::Metering || st == cap::ConditionStatus::Capturing) {
    if (current_ != index) {
      const QBrush none;
      if (current_ >= 0 && current_ < table_->rowCount())
        for (int c = 0; c < table_->columnCount(); ++c)
          if (QTableWidgetItem* it = table_->item(current_, c)) it->setBackground(none);
      current_ = index;
      const QBrush mark(palette().color(QPalette::Highlight).lighter(160));
      for (int c = 0; c < table_->columnCount(); ++c)
        if (QTableWidgetItem* it = table_->item(index, c)) it->setBackground(mark);
      if (QTableWidgetItem* it = table_->item(index, 0)) table_->scrollToItem(it, QAbstractItemView::PositionAtCenter);
      // the current condition lit in the Dome view
      if (dome_view_ && index < int(plan_.conditions.size())) {
        try {
          dome_view_->setLevels(md::widgets::conditionLevels(plan_.conditions[size_t(index)], size_t(dome_view_->lightCount())));
        } catch (const std::exception& e) {
          md::log::warning("studio", e.what());
        }
      }
    }
  }
}

void CapturePanel::onFrame(const QString& condition, const md::dev::Frame& f) {
  (void)condition;
  last_frame_ = f;
  ++frames_shown_;
#ifdef MICRODOME_HAVE_LIVEVIEW
  static_cast<md::widgets::LiveView*>(preview_)->showFrame(f);
#else
  auto* label = static_cast<QLabel*>(preview_);
  const QImage img = previewImage(f, 320);
  if (!img.isNull()) label->setPixmap(QPixmap::fromImage(img).scaled(label->size().boundedTo(QSize(640, 640)).expandedTo(QSize(64, 64)),
                                                                    Qt::KeepAspectRatio, Qt::FastTransformation));
  label->setToolTip(tr("%1, %2 µs").arg(condition).arg(f.exposure_us, 0, 'f', 0));
#endif
}

void CapturePanel::onPaused(const QString& reason) {
  const QString line = reason.isEmpty() ? tr("Paused.") : tr("Paused: %1").arg(reason);
  setMessage(line);
  updateButtons();
}

void CapturePanel::onResumed() {
  setMessage(tr("Resumed."));
  updateButtons();
}

void CapturePanel::onFinished(bool ok, bool cancelled, const QString& message, const QString& dir) {
  busy_ = false;
  if (!dir.isEmpty()) dir_ = dir;
  if (ok) {
    progress_->setValue(1000);
    progress_->setFormat(tr("done"));
    setMessage(tr("Capture done: %1").arg(message));
    if (resumable_ == dir_) resumable_.clear();
  } else if (cancelled) {
    progress_->setFormat(tr("cancelled"));
    setMessage(tr("Capture cancelled; it can be resumed."));
  } else {
    progress_->setFormat(tr("failed"));
    setMessage(tr("Capture failed: %1").arg(message));
  }
  if (device_panel_) {
    device_panel_->setDomeViewBusy(false);
    device_panel_->reopen();
  }
  updateButtons();
  emit captureFinished(ok, cancelled, message, dir);
}

void CapturePanel::updateButtons() {
  const bool running = runner_->isRunning();
  const bool paused = running && runner_->isPaused();
  // a capture writes a new folder
  start_->setEnabled(!busy_ && !outputDir().isEmpty() && !QFileInfo::exists(outputDir()) && plan_error_.isEmpty());
  pause_->setEnabled(running && !paused);
  resume_->setEnabled(paused);
  cancel_->setEnabled(running);
  resume_capture_->setEnabled(!busy_ && !resumable_.isEmpty());
  setup_box_->setEnabled(!busy_);
}

void CapturePanel::retranslate() {
  setup_box_->setTitle(tr("Setup"));
  options_box_->setTitle(tr("Capture options"));
  rig_label_->setText(tr("Rig:"));
  rig_combo_->setItemText(0, tr("Simulated rig (default)"));
  rig_combo_->setItemText(rig_combo_->count() - 1, tr("Rig file…"));
  plan_label_->setText(tr("Plan:"));
  plan_combo_->setItemText(0, tr("Standard"));
  plan_combo_->setItemText(1, tr("Plan file…"));
  out_label_->setText(tr("Output folder:"));
  out_edit_->setPlaceholderText(tr("a new session folder"));
  out_browse_->setToolTip(tr("Choose the new session folder"));
  name_label_->setText(tr("Sample name:"));
  description_label_->setText(tr("Description:"));
  scale_label_->setText(tr("Time scale:"));
  scale_spin_->setToolTip(tr("Simulated rig only: every device wait times this factor (1 = real timing, 0 = none)"));
  start_->setText(tr("Start"));
  pause_->setText(tr("Pause"));
  resume_->setText(tr("Resume"));
  cancel_->setText(tr("Cancel"));
  resume_capture_->setText(tr("Resume capture"));
  resume_capture_->setToolTip(tr("Continue the open session's interrupted capture from its journal"));
  table_->setHorizontalHeaderLabels({tr("#"), tr("Condition"), tr("Status")});
  for (int i = 0; i < table_->rowCount() && i < statuses_.size(); ++i)
    if (QTableWidgetItem* it = table_->item(i, 2)) it->setText(statusText(statuses_[i]));
  if (preview_) preview_->setToolTip(tr("The last captured frame"));
  updatePlanInfo();
}

void CapturePanel::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QWidget::changeEvent(e);
}

}  // namespace md::studio
