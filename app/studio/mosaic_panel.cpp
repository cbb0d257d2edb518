#include "app/studio/mosaic_panel.hpp"

#include <QComboBox>
#include <QDir>
#include <QDirIterator>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QFileSystemWatcher>
#include <QFormLayout>
#include <QFutureWatcher>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPainter>
#include <QPixmap>
#include <QProgressBar>
#include <QPushButton>
#include <QRegularExpression>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>
#include <QtConcurrent>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "app/studio/capture_panel.hpp"
#include "app/studio/device_panel.hpp"
#ifdef MICRODOME_HAVE_MOSAIC_CAPTURE
#include "app/studio/mosaic_capture_runner.hpp"
#endif
#include "core/capture/standard_plan.hpp"
#include "core/mosaic/mosaic.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "devices/rig/rig_file.hpp"
#include "devices/sim/physics_scene.hpp"
#include "devices/sim/sim_stage.hpp"
#include "widgets/imageview/image_view.hpp"
#include "widgets/mosaicview/mosaic_view.hpp"

namespace md::studio {

namespace mm = md::mosaic;
namespace fs = std::filesystem;
using md::widgets::MosaicTileState;

namespace {

MosaicTileState viewState(mm::TileState s) {
  switch (s) {
    case mm::TileState::Planned: return MosaicTileState::Planned;
    case mm::TileState::Partial: return MosaicTileState::Partial;
    case mm::TileState::Failed: return MosaicTileState::Failed;
    case mm::TileState::Captured: return MosaicTileState::Captured;
    case mm::TileState::Fitted: return MosaicTileState::Fitted;
    case mm::TileState::Missing: return MosaicTileState::Missing;
    case mm::TileState::Invalid: return MosaicTileState::Invalid;
  }
  return MosaicTileState::Planned;
}

md::widgets::MosaicViewTile viewTile(const mm::Tile& t, int w, int h, double pitch_um) {
  md::widgets::MosaicViewTile v;
  v.id = QString::fromStdString(t.id);
  v.row = t.row;
  v.col = t.col;
  v.centre_mm = QPointF(t.x_mm, t.y_mm);
  v.size_mm = QSizeF(w * pitch_um * 1e-3, h * pitch_um * 1e-3);
  return v;
}

QString formatDuration(double s) {
  if (s < 90) return MosaicPanel::tr("%1 s").arg(s, 0, 'f', 0);
  if (s < 5400) return MosaicPanel::tr("%1 min").arg(s / 60, 0, 'f', 0);
  return MosaicPanel::tr("%1 h").arg(s / 3600, 0, 'f', 1);
}

// The standard plan on the default dome: what each tile captures on the default rig.
double standardPlanSeconds() {
  static const double s = [] {
    md::Rig r;
    r.lights = md::defaultDomeLayout();
    return estimatedCaptureSeconds(md::standardCapturePlan(r));
  }();
  return s;
}

// "x,y,z; x,y,z" (mm, mm, µm) -> focus points; InputError naming the entry.
std::vector<mm::FocusPoint> parseFocusPoints(const QString& text) {
  std::vector<mm::FocusPoint> pts;
  const QStringList entries = text.split(QLatin1Char(';'), Qt::SkipEmptyParts);
  for (int i = 0; i < entries.size(); ++i) {
    const QStringList v = entries[i].split(QLatin1Char(','));
    bool ok[3] = {false, false, false};
    mm::FocusPoint p;
    if (v.size() == 3) {
      p.x_mm = v[0].trimmed().toDouble(&ok[0]);
      p.y_mm = v[1].trimmed().toDouble(&ok[1]);
      p.z_um = v[2].trimmed().toDouble(&ok[2]);
    }
    if (!(ok[0] && ok[1] && ok[2]))
      throw md::InputError("mosaic plan", "focus",
                           "focus point " + std::to_string(i + 1) + " (\"" + entries[i].trimmed().toStdString() +
                               "\") is not x_mm,y_mm,z_um");
    pts.push_back(p);
  }
  return pts;
}

struct StatesResult {
  std::vector<mm::TileStatus> states;
  QString error;
};

}  // namespace

// ---------------- free functions ----------------

RigField rigField(const QString& rig_file) {
  const fs::path path = rig_file.isEmpty() ? md::dev::defaultRigPath() : fs::path(rig_file.toStdString());
  const md::dev::RigFile rf = md::dev::RigFile::load(path);
  RigField f;
  const md::CameraModel model;
  f.width = model.width;
  f.height = model.height;
  f.pitch_um = model.pixel_pitch_um;
  std::vector<std::string> defaulted;
  double exposure_s = 0.002, readout_s = 0.008;
  if (const md::dev::DeviceSpec* cam = rf.find(md::dev::DeviceKind::Camera)) {
    const md::Json& s = cam->settings;
    auto num = [](const md::Json& j, const char* key, double fallback) {
      return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
    };
    exposure_s = num(s, "exposure_us", 2000) * 1e-6;
    readout_s = num(s, "readout_us", 8000) * 1e-6;
    if (cam->driver == "sim") {
      const md::dev::PhysicsSceneOptions scene;
      const md::Json sc = s.is_object() && s.contains("scene") ? s["scene"] : md::Json::object();
      f.width = f.height = int(num(sc, "size", scene.size));
      f.pitch_um = num(sc, "pixel_pitch_um", scene.pixel_pitch_um);
    } else {
      for (const char* key : {"width", "height", "pixel_pitch_um"})
        if (!(num(s, key, 0) > 0)) defaulted.push_back(key);
      if (num(s, "width", 0) > 0) f.width = int(num(s, "width", 0));
      if (num(s, "height", 0) > 0) f.height = int(num(s, "height", 0));
      if (num(s, "pixel_pitch_um", 0) > 0) f.pitch_um = num(s, "pixel_pitch_um", 0);
    }
  } else {
    defaulted = {"camera"};
  }
  if (const md::dev::DeviceSpec* st = rf.find(md::dev::DeviceKind::Stage)) {
    const md::Json& s = st->settings;
    auto num = [&s](const char* key, double fallback) {
      return s.is_object() && s.contains(key) && s[key].is_number() ? s[key].get<double>() : fallback;
    };
    if (st->driver == "sim") {
      const md::dev::SimStageOptions d;
      f.xy_speed_mm_s = num("xy_speed_um_s", d.xy_speed_um_s) * 1e-3;
      f.settle_s = num("xy_settle_ms", d.xy_settle_ms) * 1e-3;
      const bool xy = s.is_object() && s.contains("xy") && s["xy"].is_boolean() ? s["xy"].get<bool>() : d.xy;
      if (xy) {
        mm::StageTravel t;
        t.x_min_mm = num("x_min_um", d.x_min_um) * 1e-3;
        t.x_max_mm = num("x_max_um", d.x_max_um) * 1e-3;
        t.y_min_mm = num("y_min_um", d.y_min_um) * 1e-3;
        t.y_max_mm = num("y_max_um", d.y_max_um) * 1e-3;
        f.travel = t;
      }
    } else {
      f.xy_speed_mm_s = num("xy_speed_um_s", num("speed_um_s", f.xy_speed_mm_s * 1e3)) * 1e-3;
      f.settle_s = num("settle_ms", f.settle_s * 1e3) * 1e-3;
    }
  }
  // an autofocus: at most 25 frames, each a Z move's settle, an exposure and a readout
  f.autofocus_s = 25 * (f.settle_s + exposure_s + readout_s);
  if (!defaulted.empty()) {
    std::string list;
    for (const auto& d : defaulted) list += (list.empty() ? "" : ", ") + d;
    f.note = "the rig file gives no " + list + ": the camera model's defaults are used";
  }
  return f;
}

double estimatedMosaicSeconds(const mm::Plan& plan, double per_tile_s, double xy_speed_mm_s, double settle_s,
                              double autofocus_s) {
  const double n = double(plan.tiles.size());
  double s = n * per_tile_s;
  if (plan.options.focus.mode == mm::FocusSpec::Mode::Autofocus) s += n * autofocus_s;
  if (xy_speed_mm_s > 0) s += plan.travel_mm / xy_speed_mm_s;
  s += std::max(0.0, n - 1) * settle_s;
  return s;
}

QImage deepZoomPreview(const QString& dzi_file, int max_side) {
  QFile f(dzi_file);
  if (!f.open(QIODevice::ReadOnly)) return {};
  const QString xml = QString::fromUtf8(f.read(1 << 16));
  auto attr = [&xml](const char* name) {
    const QRegularExpression re(QStringLiteral("\\b%1=\"([^\"]*)\"").arg(QLatin1String(name)));
    const QRegularExpressionMatch m = re.match(xml);
    return m.hasMatch() ? m.captured(1) : QString();
  };
  const int W = attr("Width").toInt(), H = attr("Height").toInt(), ts = attr("TileSize").toInt(), ov = attr("Overlap").toInt();
  const QString format = attr("Format");
  if (W <= 0 || H <= 0 || ts <= 0 || ov < 0 || format.isEmpty()) return {};
  const int maxLevel = int(std::ceil(std::log2(double(std::max(W, H)))));
  // the largest level that fits max_side
  int level = maxLevel, w = W, h = H;
  while (level > 0 && std::max(w, h) > max_side) {
    --level;
    const double s = std::ldexp(1.0, maxLevel - level);
    w = std::max(1, int(std::ceil(W / s)));
    h = std::max(1, int(std::ceil(H / s)));
  }
  const QFileInfo info(dzi_file);
  const QDir files(info.absolutePath() + QLatin1Char('/') + info.completeBaseName() + QStringLiteral("_files/") + QString::number(level));
  QImage out(w, h, QImage::Format_RGB32);
  out.fill(Qt::black);
  QPainter p(&out);
  const int cols = (w + ts - 1) / ts, rows = (h + ts - 1) / ts;
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) {
      const QImage tile(files.filePath(QStringLiteral("%1_%2.%3").arg(c).arg(r).arg(format)));
      if (tile.isNull()) return {};
      p.drawImage(QPoint(std::max(0, c * ts - ov), std::max(0, r * ts - ov)), tile);
    }
  return out;
}

// ---------------- the panel ----------------

MosaicPanel::MosaicPanel(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("mosaicPanel"));
  auto* lay = new QVBoxLayout(this);
  auto errorLabel = [this](const char* name) {
    auto* l = new QLabel(this);
    l->setObjectName(QLatin1String(name));
    l->setWordWrap(true);
    l->setStyleSheet(QStringLiteral("color: #c62828;"));
    l->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    l->hide();
    return l;
  };
  auto spin = [this](const char* name, double lo, double hi, int decimals) {
    auto* s = new QDoubleSpinBox(this);
    s->setObjectName(QLatin1String(name));
    s->setRange(lo, hi);
    s->setDecimals(decimals);
    s->setKeyboardTracking(false);
    return s;
  };

  // ---- mosaic: open / new plan, the folder, counts, capture ----
  mosaic_box_ = new QGroupBox(this);
  auto* mlay = new QVBoxLayout(mosaic_box_);
  auto* openRow = new QHBoxLayout;
  open_ = new QPushButton(this);
  open_->setObjectName(QStringLiteral("openMosaicButton"));
  new_plan_ = new QPushButton(this);
  new_plan_->setObjectName(QStringLiteral("newPlanButton"));
  openRow->addWidget(open_);
  openRow->addWidget(new_plan_);
  openRow->addStretch(1);
  mlay->addLayout(openRow);
  mosaic_info_ = new QLabel(this);
  mosaic_info_->setObjectName(QStringLiteral("mosaicInfo"));
  mosaic_info_->setWordWrap(true);
  mosaic_info_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  mlay->addWidget(mosaic_info_);
  counts_ = new QLabel(this);
  counts_->setObjectName(QStringLiteral("stateCounts"));
  counts_->setWordWrap(true);
  counts_->setTextFormat(Qt::RichText);
  mlay->addWidget(counts_);
  auto* capRow = new QHBoxLayout;
  capture_start_ = new QPushButton(this);
  capture_start_->setObjectName(QStringLiteral("captureMosaicButton"));
  capture_pause_ = new QPushButton(this);
  capture_pause_->setObjectName(QStringLiteral("pauseMosaicButton"));
  capture_resume_ = new QPushButton(this);
  capture_resume_->setObjectName(QStringLiteral("resumeMosaicButton"));
  capture_cancel_ = new QPushButton(this);
  capture_cancel_->setObjectName(QStringLiteral("cancelMosaicButton"));
  for (QPushButton* b : {capture_start_, capture_pause_, capture_resume_, capture_cancel_}) capRow->addWidget(b);
  mlay->addLayout(capRow);
  progress_ = new QProgressBar(this);
  progress_->setObjectName(QStringLiteral("mosaicProgress"));
  progress_->setRange(0, 1000);
  progress_->setValue(0);
  progress_->setTextVisible(true);
  mlay->addWidget(progress_);
  message_label_ = new QLabel(this);
  message_label_->setObjectName(QStringLiteral("mosaicMessage"));
  message_label_->setWordWrap(true);
  message_label_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  mlay->addWidget(message_label_);
  lay->addWidget(mosaic_box_);

  // ---- plan ----
  plan_box_ = new QGroupBox(this);
  auto* form = new QFormLayout(plan_box_);
  field_label_ = new QLabel(this);
  field_info_ = new QLabel(this);
  field_info_->setObjectName(QStringLiteral("fieldInfo"));
  field_info_->setWordWrap(true);
  field_info_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  auto* fieldBox = new QVBoxLayout;
  fieldBox->addWidget(field_info_);
  field_error_ = errorLabel("fieldError");
  fieldBox->addWidget(field_error_);
  form->addRow(field_label_, fieldBox);

  travel_label_ = new QLabel(this);
  auto* travelBox = new QVBoxLayout;
  auto* travelRow = new QHBoxLayout;
  const char* travelNames[4] = {"travelXMin", "travelXMax", "travelYMin", "travelYMax"};
  for (int i = 0; i < 4; ++i) {
    travel_spin_[i] = spin(travelNames[i], -1000, 1000, 2);
    travel_spin_[i]->setSuffix(QStringLiteral(" mm"));
    travelRow->addWidget(travel_spin_[i]);
  }
  travelBox->addLayout(travelRow);
  travel_error_ = errorLabel("travelError");
  travelBox->addWidget(travel_error_);
  form->addRow(travel_label_, travelBox);

  region_label_ = new QLabel(this);
  auto* regionBox = new QVBoxLayout;
  auto* toolRow = new QHBoxLayout;
  auto tool = [this, toolRow](const char* name, bool checkable) {
    auto* b = new QToolButton(this);
    b->setObjectName(QLatin1String(name));
    b->setCheckable(checkable);
    b->setAutoExclusive(checkable);
    toolRow->addWidget(b);
    return b;
  };
  select_tool_ = tool("selectTool", true);
  rect_tool_ = tool("rectangleTool", true);
  polygon_tool_ = tool("polygonTool", true);
  fit_view_ = tool("fitViewButton", false);
  overview_button_ = tool("overviewButton", false);
  toolRow->addStretch(1);
  select_tool_->setChecked(true);
  regionBox->addLayout(toolRow);
  region_info_ = new QLabel(this);
  region_info_->setObjectName(QStringLiteral("regionInfo"));
  region_info_->setWordWrap(true);
  region_info_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  regionBox->addWidget(region_info_);
  region_error_ = errorLabel("regionError");
  regionBox->addWidget(region_error_);
  form->addRow(region_label_, regionBox);

  overlap_label_ = new QLabel(this);
  auto* overlapBox = new QVBoxLayout;
  overlap_spin_ = spin("overlapSpin", 0, 90, 1);
  overlap_spin_->setSuffix(QStringLiteral(" %"));
  overlap_spin_->setValue(100 * mm::PlanOptions{}.overlap);
  overlapBox->addWidget(overlap_spin_);
  overlap_error_ = errorLabel("overlapError");
  overlapBox->addWidget(overlap_error_);
  form->addRow(overlap_label_, overlapBox);

  order_label_ = new QLabel(this);
  order_combo_ = new QComboBox(this);
  order_combo_->setObjectName(QStringLiteral("orderCombo"));
  order_combo_->addItem(QString(), int(mm::VisitOrder::Serpentine));
  order_combo_->addItem(QString(), int(mm::VisitOrder::Shortest));
  order_combo_->setCurrentIndex(order_combo_->findData(int(mm::PlanOptions{}.order)));
  form->addRow(order_label_, order_combo_);

  focus_label_ = new QLabel(this);
  auto* focusBox = new QVBoxLayout;
  auto* focusRow = new QHBoxLayout;
  focus_combo_ = new QComboBox(this);
  focus_combo_->setObjectName(QStringLiteral("focusCombo"));
  focus_combo_->addItem(QString(), int(mm::FocusSpec::Mode::Autofocus));
  focus_combo_->addItem(QString(), int(mm::FocusSpec::Mode::Map));
  focus_combo_->addItem(QString(), int(mm::FocusSpec::Mode::Fixed));
  focus_combo_->setCurrentIndex(focus_combo_->findData(int(mm::FocusSpec{}.mode)));
  focus_z_ = spin("focusZ", -100000, 100000, 1);
  focus_z_->setSuffix(QStringLiteral(" µm"));
  focus_points_ = new QLineEdit(this);
  focus_points_->setObjectName(QStringLiteral("focusPoints"));
  focusRow->addWidget(focus_combo_);
  focusRow->addWidget(focus_z_);
  focusBox->addLayout(focusRow);
  focusBox->addWidget(focus_points_);
  focus_error_ = errorLabel("focusError");
  focusBox->addWidget(focus_error_);
  form->addRow(focus_label_, focusBox);

  summary_ = new QLabel(this);
  summary_->setObjectName(QStringLiteral("planSummary"));
  summary_->setWordWrap(true);
  summary_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  form->addRow(QString(), summary_);

  out_label_ = new QLabel(this);
  auto* outRow = new QHBoxLayout;
  out_edit_ = new QLineEdit(this);
  out_edit_->setObjectName(QStringLiteral("mosaicFolderEdit"));
  out_browse_ = new QToolButton(this);
  out_browse_->setText(QStringLiteral("…"));
  create_ = new QPushButton(this);
  create_->setObjectName(QStringLiteral("createMosaicButton"));
  outRow->addWidget(out_edit_, 1);
  outRow->addWidget(out_browse_);
  outRow->addWidget(create_);
  form->addRow(out_label_, outRow);
  lay->addWidget(plan_box_);

  // ---- the view ----
  view_ = new md::widgets::MosaicView(this);
  view_->setMinimumHeight(260);
  lay->addWidget(view_, 1);

  // ---- stitched ----
  stitched_box_ = new QGroupBox(this);
  stitched_box_->setObjectName(QStringLiteral("stitchedBox"));
  auto* slay = new QVBoxLayout(stitched_box_);
  open_stitched_ = new QPushButton(this);
  open_stitched_->setObjectName(QStringLiteral("openStitchedButton"));
  stitched_overview_ = new QPushButton(this);
  stitched_overview_->setObjectName(QStringLiteral("stitchedOverviewButton"));
  stitched_overview_->setEnabled(false);
  auto* stitchedRow = new QHBoxLayout;
  stitchedRow->addWidget(open_stitched_);
  stitchedRow->addWidget(stitched_overview_);
  stitchedRow->addStretch(1);
  slay->addLayout(stitchedRow);
  dzi_label_ = new QLabel(this);
  dzi_label_->setObjectName(QStringLiteral("dziPath"));
  dzi_label_->setWordWrap(true);
  dzi_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  dzi_label_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  slay->addWidget(dzi_label_);
  preview_ = new QLabel(this);
  preview_->setObjectName(QStringLiteral("stitchedPreview"));
  preview_->setAlignment(Qt::AlignCenter);
  preview_->setMinimumHeight(64);
  preview_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  slay->addWidget(preview_);
  lay->addWidget(stitched_box_);
  stitched_box_->hide();

  // ---- behaviour ----
  watcher_ = new QFileSystemWatcher(this);
  auto* debounce = new QTimer(this);
  debounce->setSingleShot(true);
  debounce->setInterval(150);
  connect(debounce, &QTimer::timeout, this, &MosaicPanel::refresh);
  connect(watcher_, &QFileSystemWatcher::fileChanged, debounce, qOverload<>(&QTimer::start));
  connect(watcher_, &QFileSystemWatcher::directoryChanged, debounce, qOverload<>(&QTimer::start));
  // the journal is also polled: a watch on a file appended by another process is not everywhere reliable
  poll_ = new QTimer(this);
  poll_->setInterval(1000);
  connect(poll_, &QTimer::timeout, this, &MosaicPanel::pollJournal);

  connect(view_, &md::widgets::MosaicView::regionDrawn, this, [this](const QPolygonF& poly, bool rectangle) {
    try {
      if (rectangle) {
        const QRectF r = poly.boundingRect();
        region_ = mm::Region::rect(r.left(), r.top(), r.right(), r.bottom());
      } else {
        std::vector<cv::Point2d> v;
        for (const QPointF& p : poly) v.emplace_back(p.x(), p.y());
        region_ = mm::Region::polygon(std::move(v));
      }
    } catch (const md::Error& e) {
      region_.reset();
      showPlanError(QStringLiteral("region"), QString::fromStdString(e.what()));
      return;
    }
    replan();
  });
  connect(view_, &md::widgets::MosaicView::tileActivated, this, [this](const QString& id) { openTile(id); });
  connect(select_tool_, &QToolButton::toggled, this, [this](bool on) {
    if (on) view_->setTool(md::widgets::MosaicView::Tool::Select);
  });
  connect(rect_tool_, &QToolButton::toggled, this, [this](bool on) {
    if (on) view_->setTool(md::widgets::MosaicView::Tool::Rectangle);
  });
  connect(polygon_tool_, &QToolButton::toggled, this, [this](bool on) {
    if (on) view_->setTool(md::widgets::MosaicView::Tool::Polygon);
  });
  connect(fit_view_, &QToolButton::clicked, view_, &md::widgets::MosaicView::fitAll);
  connect(overview_button_, &QToolButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, tr("Overview Image"), QString(),
                                                   tr("Images (*.exr *.png *.tif *.tiff *.jpg *.jpeg)"));
    if (!f.isEmpty()) loadOverview(f);
  });
  for (QDoubleSpinBox* s : travel_spin_)
    connect(s, &QDoubleSpinBox::valueChanged, this, [this] {
      view_->setTravel(QRectF(QPointF(travel_spin_[0]->value(), travel_spin_[2]->value()),
                              QPointF(travel_spin_[1]->value(), travel_spin_[3]->value())));
      replan();
    });
  connect(overlap_spin_, &QDoubleSpinBox::valueChanged, this, &MosaicPanel::replan);
  connect(order_combo_, &QComboBox::currentIndexChanged, this, &MosaicPanel::replan);
  connect(focus_combo_, &QComboBox::currentIndexChanged, this, [this] {
    updateFocusFields();
    replan();
  });
  connect(focus_z_, &QDoubleSpinBox::valueChanged, this, &MosaicPanel::replan);
  connect(focus_points_, &QLineEdit::editingFinished, this, &MosaicPanel::replan);
  connect(out_edit_, &QLineEdit::textChanged, this, &MosaicPanel::updateButtons);
  connect(out_browse_, &QToolButton::clicked, this, [this] {
    const QString d = QFileDialog::getSaveFileName(this, tr("New Mosaic Folder"), out_edit_->text().isEmpty() ? QDir::homePath() : out_edit_->text());
    if (!d.isEmpty()) out_edit_->setText(d);
  });
  connect(create_, &QPushButton::clicked, this, [this] { createMosaic(out_edit_->text().trimmed()); });
  connect(open_, &QPushButton::clicked, this, [this] {
    const QString d = QFileDialog::getExistingDirectory(this, tr("Open Mosaic"), mosaic_dir_.isEmpty() ? QDir::homePath() : mosaic_dir_);
    if (!d.isEmpty()) openMosaic(d);
  });
  connect(new_plan_, &QPushButton::clicked, this, &MosaicPanel::closeMosaic);
  connect(open_stitched_, &QPushButton::clicked, this, &MosaicPanel::openStitched);
  connect(stitched_overview_, &QPushButton::clicked, this, &MosaicPanel::showStitchedOverview);
  connect(capture_start_, &QPushButton::clicked, this, [this] { startCapture(); });
  connect(capture_pause_, &QPushButton::clicked, this, &MosaicPanel::pauseCapture);
  connect(capture_resume_, &QPushButton::clicked, this, &MosaicPanel::resumeCapture);
  connect(capture_cancel_, &QPushButton::clicked, this, &MosaicPanel::cancelCapture);

  {
    const QSignalBlocker b0(travel_spin_[0]), b1(travel_spin_[1]), b2(travel_spin_[2]), b3(travel_spin_[3]);
    setTravel(mm::StageTravel{});
  }
  try {
    field_ = rigField(QString());
  } catch (const std::exception& e) {
    md::log::warning("studio", std::string("mosaic: ") + e.what());
    field_ = RigField{};
    field_.width = field_.height = 512;
    field_.pitch_um = 0.62;
  }
  per_tile_s_ = standardPlanSeconds();
  retranslate();
  updateFocusFields();
  replan();
}

MosaicPanel::~MosaicPanel() = default;

// ---------------- plan inputs ----------------

void MosaicPanel::setRigFile(const QString& path) {
  rig_file_ = path;
  // an open mosaic keeps the field its tiles were planned with; setField() overrides the rig's
  if (field_overridden_ || !mosaic_dir_.isEmpty()) return;
  try {
    field_ = rigField(path);
  } catch (const std::exception& e) {
    md::log::warning("studio", std::string("mosaic: ") + e.what());
    setMessage(tr("The rig file cannot be read: %1").arg(QString::fromStdString(e.what())));
  }
  if (field_.travel) {
    setTravel(*field_.travel);  // replans
    updateField();
    return;
  }
  updateField();
  replan();
}

void MosaicPanel::setField(int width_px, int height_px, double pitch_um) {
  field_.width = width_px;
  field_.height = height_px;
  field_.pitch_um = pitch_um;
  field_.note.clear();
  field_overridden_ = true;
  updateField();
  replan();
}

void MosaicPanel::setTravel(const mm::StageTravel& t) {
  const double v[4] = {t.x_min_mm, t.x_max_mm, t.y_min_mm, t.y_max_mm};
  for (int i = 0; i < 4; ++i) {
    const QSignalBlocker b(travel_spin_[i]);
    travel_spin_[i]->setValue(v[i]);
  }
  view_->setTravel(QRectF(QPointF(t.x_min_mm, t.y_min_mm), QPointF(t.x_max_mm, t.y_max_mm)));
  replan();
}

mm::StageTravel MosaicPanel::travel() const {
  mm::StageTravel t;
  t.x_min_mm = travel_spin_[0]->value();
  t.x_max_mm = travel_spin_[1]->value();
  t.y_min_mm = travel_spin_[2]->value();
  t.y_max_mm = travel_spin_[3]->value();
  return t;
}

void MosaicPanel::setOverlap(double fraction) { overlap_spin_->setValue(100 * fraction); }
double MosaicPanel::overlap() const { return overlap_spin_->value() / 100; }

void MosaicPanel::setOrder(mm::VisitOrder o) { order_combo_->setCurrentIndex(order_combo_->findData(int(o))); }

void MosaicPanel::setFocus(const mm::FocusSpec& f) {
  const QSignalBlocker b0(focus_combo_), b1(focus_z_), b2(focus_points_);
  focus_combo_->setCurrentIndex(focus_combo_->findData(int(f.mode)));
  focus_z_->setValue(f.z_um);
  QStringList pts;
  for (const mm::FocusPoint& p : f.points) pts << QStringLiteral("%1,%2,%3").arg(p.x_mm).arg(p.y_mm).arg(p.z_um);
  focus_points_->setText(pts.join(QStringLiteral("; ")));
  updateFocusFields();
  replan();
}

void MosaicPanel::setRegion(const mm::Region& r) {
  region_ = r;
  std::vector<cv::Point2d> outline;
  try {
    outline = r.outline();
  } catch (const std::exception&) {
    outline = r.points_mm;
  }
  QPolygonF poly;
  for (const cv::Point2d& p : outline) poly << QPointF(p.x, p.y);
  view_->setRegion(poly, r.kind == mm::Region::Kind::Rect);
  replan();
}

bool MosaicPanel::loadOverview(const QString& file, const QRectF& extent_mm) {
  QImage img;
  try {
    bool display = false;
    const cv::Mat lin = md::widgets::readViewImage(file.toStdString(), &display);
    md::widgets::ImageDisplayOptions o;
    if (lin.channels() == 3) {
      o.exposure_ev = display ? 0.0 : md::widgets::autoExposure_ev(lin);
    } else {
      o.mode = md::widgets::ImageDisplayMode::Height;
    }
    img = md::widgets::toDisplayImage(lin, o);
  } catch (const std::exception& e) {
    setMessage(tr("Could not open the overview image: %1").arg(QString::fromStdString(e.what())));
    return false;
  }
  QRectF extent = extent_mm;
  if (extent.isEmpty()) {
    // fitted into the stage travel, its aspect kept, centred
    const QRectF t = view_->travel();
    const double aspect = double(img.width()) / std::max(1, img.height());
    double w = t.width(), h = w / aspect;
    if (h > t.height()) {
      h = t.height();
      w = h * aspect;
    }
    extent = QRectF(t.center().x() - w / 2, t.center().y() - h / 2, w, h);
  }
  view_->setOverview(img, extent);
  setMessage(tr("Overview %1 covers x %2 to %3 mm, y %4 to %5 mm.")
                 .arg(QFileInfo(file).fileName())
                 .arg(extent.left(), 0, 'f', 2)
                 .arg(extent.right(), 0, 'f', 2)
                 .arg(extent.top(), 0, 'f', 2)
                 .arg(extent.bottom(), 0, 'f', 2));
  return true;
}

mm::PlanOptions MosaicPanel::planOptions() const {
  mm::PlanOptions o;
  if (region_) o.region = *region_;
  o.overlap = overlap();
  o.field_w = field_.width;
  o.field_h = field_.height;
  o.pitch_um = field_.pitch_um;
  o.order = mm::VisitOrder(order_combo_->currentData().toInt());
  o.focus.mode = mm::FocusSpec::Mode(focus_combo_->currentData().toInt());
  o.focus.z_um = focus_z_->value();
  if (o.focus.mode == mm::FocusSpec::Mode::Map) o.focus.points = parseFocusPoints(focus_points_->text());
  o.travel = travel();
  return o;
}

// ---------------- the plan ----------------

void MosaicPanel::clearPlanErrors() {
  for (QLabel* l : {field_error_, travel_error_, region_error_, overlap_error_, focus_error_}) {
    l->clear();
    l->hide();
  }
}

// The core's error beside the field it is about: its `field` names the option.
void MosaicPanel::showPlanError(const QString& field, const QString& text) {
  QLabel* l = region_error_;
  if (field.startsWith(QLatin1String("overlap")) || field.startsWith(QLatin1String("min_overlap")))
    l = overlap_error_;
  else if (field.startsWith(QLatin1String("focus")))
    l = focus_error_;
  else if (field == QLatin1String("field_px") || field == QLatin1String("pitch_um"))
    l = field_error_;
  else if (field == QLatin1String("travel") || field.endsWith(QLatin1String("_min_mm")) || field.endsWith(QLatin1String("_max_mm")))
    l = travel_error_;
  l->setText(text);
  l->show();
}

void MosaicPanel::replan() {
  if (!mosaic_dir_.isEmpty()) return;  // an open mosaic shows its own plan
  clearPlanErrors();
  plan_.reset();
  plan_error_.clear();
  estimate_s_ = 0;
  if (region_) {
    try {
      plan_ = mm::makePlan(planOptions());
    } catch (const md::Error& e) {
      plan_error_ = QString::fromStdString(e.what());
      showPlanError(QString::fromStdString(e.field()), plan_error_);
    } catch (const std::exception& e) {
      plan_error_ = QString::fromStdString(e.what());
      showPlanError(QStringLiteral("region"), plan_error_);
    }
  }
  // per tile: the Capture panel's capture plan (the standard plan without one)
  per_tile_s_ = capture_panel_ && capture_panel_->planEstimate_s() > 0 ? capture_panel_->planEstimate_s() : standardPlanSeconds();
  QVector<md::widgets::MosaicViewTile> tiles;
  if (plan_) {
    for (const mm::Tile& t : plan_->tiles) tiles << viewTile(t, plan_->options.field_w, plan_->options.field_h, plan_->options.pitch_um);
    estimate_s_ = estimatedMosaicSeconds(*plan_, per_tile_s_, field_.xy_speed_mm_s, field_.settle_s, field_.autofocus_s);
  }
  view_->setTiles(tiles);
  updateRegionInfo();
  summary_->setText(summaryText());
  updateCounts();
  updateButtons();
}

void MosaicPanel::updateRegionInfo() {
  if (region_) {
    const cv::Rect2d b = region_->bounds();
    const QString kind = region_->kind == mm::Region::Kind::Rect
                             ? tr("Rectangle")
                             : tr("Polygon of %n vertices", "", int(region_->points_mm.size()));
    region_info_->setText(tr("%1: x %2 to %3 mm, y %4 to %5 mm")
                              .arg(kind)
                              .arg(b.x, 0, 'f', 3)
                              .arg(b.x + b.width, 0, 'f', 3)
                              .arg(b.y, 0, 'f', 3)
                              .arg(b.y + b.height, 0, 'f', 3));
  } else {
    region_info_->setText(tr("Draw the region with the Rectangle or Polygon tool."));
  }
}

QString MosaicPanel::summaryText() const {
  if (!plan_) return plan_error_.isEmpty() ? QString() : tr("No plan: see the message above.");
  return tr("%n tile(s) in %1 rows × %2 columns, %3 mm of travel (serpentine %4 mm), about %5 on this rig", "",
            int(plan_->tiles.size()))
      .arg(plan_->rows)
      .arg(plan_->cols)
      .arg(plan_->travel_mm, 0, 'f', 1)
      .arg(plan_->serpentine_travel_mm, 0, 'f', 1)
      .arg(formatDuration(estimate_s_));
}

bool MosaicPanel::createMosaic(const QString& dir) {
  if (!plan_) {
    setMessage(plan_error_.isEmpty() ? tr("Draw a region first.") : tr("The plan is not valid: %1").arg(plan_error_));
    return false;
  }
  if (dir.isEmpty()) {
    setMessage(tr("Choose a folder for the new mosaic."));
    return false;
  }
  try {
    mm::Mosaic::create(dir.toStdString(), *plan_);
  } catch (const std::exception& e) {
    setMessage(tr("Could not create the mosaic: %1").arg(QString::fromStdString(e.what())));
    return false;
  }
  md::log::info("studio", "mosaic: created " + dir.toStdString() + " with " + std::to_string(plan_->tiles.size()) + " tiles");
  return openMosaic(dir);
}

// ---------------- an open mosaic ----------------

bool MosaicPanel::openMosaic(const QString& dir) {
  if (isCapturing()) {
    setMessage(tr("The mosaic is being captured; cancel the capture first."));
    return false;
  }
  std::optional<mm::Mosaic> m;
  try {
    m.emplace(mm::Mosaic::open(dir.toStdString(), mm::Mosaic::Mode::ReadOnly));
  } catch (const std::exception& e) {
    setMessage(tr("Could not open the mosaic: %1").arg(QString::fromStdString(e.what())));
    return false;
  }
  mosaic_dir_ = QFileInfo(dir).absoluteFilePath();
  journal_size_ = -1;
  const mm::Plan& p = m->plan();
  plan_ = p;
  plan_error_.clear();
  fillPlanFields(p.options);
  clearPlanErrors();
  QVector<md::widgets::MosaicViewTile> tiles;
  for (const mm::Tile& t : p.tiles) tiles << viewTile(t, p.options.field_w, p.options.field_h, p.options.pitch_um);
  view_->setTiles(tiles);
  view_->fitAll();
  estimate_s_ = estimatedMosaicSeconds(p, per_tile_s_, field_.xy_speed_mm_s, field_.settle_s, field_.autofocus_s);
  summary_->setText(summaryText());
  updateRegionInfo();
  setPlanEditable(false);
  mosaic_info_->setText(tr("Mosaic %1").arg(QDir::toNativeSeparators(mosaic_dir_)));
  setMessage(QString());
  watchMosaic();
  poll_->start();
  refresh();
  updateStitched();
  updateButtons();
  emit mosaicOpened(mosaic_dir_);
  return true;
}

void MosaicPanel::closeMosaic() {
  if (isCapturing()) {
    setMessage(tr("The mosaic is being captured; cancel the capture first."));
    return;
  }
  if (!watcher_->files().isEmpty()) watcher_->removePaths(watcher_->files());
  if (!watcher_->directories().isEmpty()) watcher_->removePaths(watcher_->directories());
  poll_->stop();
  mosaic_dir_.clear();
  dzi_file_.clear();
  preview_image_ = {};
  mosaic_info_->setText(tr("No mosaic is open: plan a new one below, or open a mosaic folder."));
  stitched_box_->hide();
  setPlanEditable(true);
  replan();  // the plan's fields as the mosaic had them, editable
}

void MosaicPanel::fillPlanFields(const mm::PlanOptions& o) {
  QList<QWidget*> fields = {overlap_spin_, order_combo_, focus_combo_, focus_z_, focus_points_};
  for (QDoubleSpinBox* s : travel_spin_) fields << s;
  QList<std::shared_ptr<QSignalBlocker>> blockers;
  for (QWidget* w : fields) blockers << std::make_shared<QSignalBlocker>(w);
  overlap_spin_->setValue(100 * o.overlap);
  order_combo_->setCurrentIndex(order_combo_->findData(int(o.order)));
  focus_combo_->setCurrentIndex(focus_combo_->findData(int(o.focus.mode)));
  focus_z_->setValue(o.focus.z_um);
  QStringList pts;
  for (const mm::FocusPoint& fp : o.focus.points) pts << QStringLiteral("%1,%2,%3").arg(fp.x_mm).arg(fp.y_mm).arg(fp.z_um);
  focus_points_->setText(pts.join(QStringLiteral("; ")));
  const double v[4] = {o.travel.x_min_mm, o.travel.x_max_mm, o.travel.y_min_mm, o.travel.y_max_mm};
  for (int i = 0; i < 4; ++i) travel_spin_[i]->setValue(v[i]);
  view_->setTravel(QRectF(QPointF(o.travel.x_min_mm, o.travel.y_min_mm), QPointF(o.travel.x_max_mm, o.travel.y_max_mm)));
  region_ = o.region;
  QPolygonF poly;
  for (const cv::Point2d& p : o.region.outline()) poly << QPointF(p.x, p.y);
  view_->setRegion(poly, o.region.kind == mm::Region::Kind::Rect);
  // the field of the mosaic's plan (its tiles were planned with it)
  field_.width = o.field_w;
  field_.height = o.field_h;
  field_.pitch_um = o.pitch_um;
  field_.note.clear();
  updateField();
  updateFocusFields();
}

void MosaicPanel::setPlanEditable(bool on) {
  for (QWidget* w : std::initializer_list<QWidget*>{overlap_spin_, order_combo_, focus_combo_, focus_z_, focus_points_, rect_tool_,
                                                   polygon_tool_, out_edit_, out_browse_, create_})
    w->setEnabled(on);
  for (QDoubleSpinBox* s : travel_spin_) s->setEnabled(on);
  if (!on) select_tool_->setChecked(true);
  new_plan_->setEnabled(!on);
}

void MosaicPanel::watchMosaic() {
  if (mosaic_dir_.isEmpty()) return;
  const QDir d(mosaic_dir_);
  QStringList want = {mosaic_dir_};
  for (const char* sub : {"journal.jsonl", "tiles", "stitched"})
    if (QFileInfo::exists(d.filePath(QLatin1String(sub)))) want << d.filePath(QLatin1String(sub));
  QStringList have = watcher_->files() + watcher_->directories();
  for (const QString& p : want)
    if (!have.contains(p)) watcher_->addPath(p);
}

void MosaicPanel::pollJournal() {
  if (mosaic_dir_.isEmpty()) return;
  const QFileInfo j(QDir(mosaic_dir_).filePath(QStringLiteral("journal.jsonl")));
  const qint64 size = j.exists() ? j.size() : 0;
  watchMosaic();  // the journal and tiles/ appear with the first tile
  if (size != journal_size_) refresh();
}

void MosaicPanel::refresh() {
  if (mosaic_dir_.isEmpty()) return;
  if (refreshing_) {
    refresh_again_ = true;
    return;
  }
  refreshing_ = true;
  const QString dir = mosaic_dir_;
  const QFileInfo j(QDir(dir).filePath(QStringLiteral("journal.jsonl")));
  journal_size_ = j.exists() ? j.size() : 0;
  auto* w = new QFutureWatcher<StatesResult>(this);
  connect(w, &QFutureWatcherBase::finished, this, [this, w, dir] {
    w->deleteLater();
    refreshing_ = false;
    const StatesResult r = w->result();
    if (dir == mosaic_dir_) onStates(r.states, r.error);
    if (refresh_again_) {
      refresh_again_ = false;
      refresh();
    }
  });
  w->setFuture(QtConcurrent::run([dir] {
    StatesResult r;
    try {
      r.states = mm::Mosaic::open(dir.toStdString(), mm::Mosaic::Mode::ReadOnly).status(false);
    } catch (const std::exception& e) {
      r.error = QString::fromStdString(e.what());
    }
    return r;
  }));
}

void MosaicPanel::onStates(const std::vector<mm::TileStatus>& states, const QString& error) {
  ++refresh_count_;
  if (!error.isEmpty()) {
    setMessage(tr("Could not read the mosaic: %1").arg(error));
    emit statesRefreshed();
    return;
  }
  // the tiles as the folder has them now (a replan by the CLI changes them)
  const mm::PlanOptions& o = plan_ ? plan_->options : mm::PlanOptions{};
  QVector<md::widgets::MosaicViewTile> tiles;
  QStringList problems;
  for (const mm::TileStatus& s : states) {
    md::widgets::MosaicViewTile t = viewTile(s.tile, o.field_w, o.field_h, o.pitch_um);
    t.state = viewState(s.state);
    tiles << t;
    if (!s.detail.empty()) problems << QString::fromStdString(s.tile.id + ": " + s.detail);
  }
  view_->setTiles(tiles);
  updateCounts();
  updateStitched();
  // the first few tiles' problems (every one is in `microdome mosaic status`)
  if (problems.size() > 4) {
    const int more = int(problems.size()) - 3;
    problems = problems.mid(0, 3);
    problems << tr("and %n more tile(s) with problems", "", more);
  }
  if (!problems.isEmpty() && !isCapturing()) setMessage(problems.join(QLatin1Char('\n')));
  emit statesRefreshed();
}

void MosaicPanel::updateCounts() {
  if (view_->tiles().isEmpty()) {
    counts_->clear();
    return;
  }
  QStringList parts;
  for (int i = 0; i < md::widgets::kMosaicTileStateCount; ++i) {
    const auto s = MosaicTileState(i);
    const int n = view_->tileCount(s);
    if (n == 0 && s != MosaicTileState::Planned && s != MosaicTileState::Captured) continue;
    parts << QStringLiteral("<span style=\"color:%1\">■</span> %2 %3")
                 .arg(md::widgets::mosaicStateColour(s).name(), md::widgets::mosaicStateName(s))
                 .arg(n);
  }
  counts_->setText(parts.join(QStringLiteral(" &nbsp; ")));
}

bool MosaicPanel::openTile(const QString& id) {
  if (mosaic_dir_.isEmpty()) {
    setMessage(tr("%1 is only planned: create the mosaic and capture it first.").arg(id));
    return false;
  }
  const md::widgets::MosaicViewTile* tile = nullptr;
  for (const auto& t : view_->tiles())
    if (t.id == id) tile = &t;
  if (!tile) return false;
  const QString path = QDir(mosaic_dir_).filePath(QStringLiteral("tiles/") + id);
  if (tile->state == MosaicTileState::Planned) {
    setMessage(tr("%1 has no session yet.").arg(id));
    return false;
  }
  if (tile->state == MosaicTileState::Missing) {
    setMessage(tr("The session of %1 is missing (%2): the journal says it was captured.").arg(id, QDir::toNativeSeparators(path)));
    return false;
  }
  emit openSessionRequested(path);
  return true;
}

QString MosaicPanel::stitchedDir() const {
  if (mosaic_dir_.isEmpty()) return {};
  const QString s = QDir(mosaic_dir_).filePath(QStringLiteral("stitched"));
  return QFileInfo::exists(s + QStringLiteral("/session.json")) ? s : QString();
}

void MosaicPanel::updateStitched() {
  const QString s = stitchedDir();
  stitched_box_->setVisible(!s.isEmpty());
  if (s.isEmpty()) {
    dzi_file_.clear();
    preview_image_ = {};
    return;
  }
  QString dzi;
  QDirIterator it(s + QStringLiteral("/dzi"), {QStringLiteral("*.dzi")}, QDir::Files);
  if (it.hasNext()) dzi = it.next();
  const QDateTime stamp = dzi.isEmpty() ? QDateTime() : QFileInfo(dzi).lastModified();
  dzi_label_->setText(dzi.isEmpty() ? tr("No DeepZoom pyramid in %1").arg(QDir::toNativeSeparators(s))
                                    : tr("DeepZoom: %1").arg(QDir::toNativeSeparators(dzi)));
  if (dzi == dzi_file_ && stamp == dzi_stamp_) return;
  dzi_file_ = dzi;
  dzi_stamp_ = stamp;
  preview_image_ = {};
  preview_->clear();
  stitched_overview_->setEnabled(false);
  if (dzi.isEmpty()) return;
  auto* w = new QFutureWatcher<QImage>(this);
  connect(w, &QFutureWatcherBase::finished, this, [this, w, dzi] {
    w->deleteLater();
    if (dzi != dzi_file_) return;
    preview_image_ = w->result();
    if (preview_image_.isNull()) {
      preview_->setText(tr("The pyramid's tiles cannot be read."));
      return;
    }
    preview_->setPixmap(QPixmap::fromImage(preview_image_).scaled(QSize(320, 240), Qt::KeepAspectRatio, Qt::SmoothTransformation));
    stitched_overview_->setEnabled(true);
    emit previewReady();
  });
  w->setFuture(QtConcurrent::run([dzi] { return deepZoomPreview(dzi, 512); }));
}

bool MosaicPanel::showStitchedOverview() {
  if (preview_image_.isNull() || mosaic_dir_.isEmpty()) return false;
  try {
    const mm::CanvasGeometry g = mm::Mosaic::open(mosaic_dir_.toStdString(), mm::Mosaic::Mode::ReadOnly).canvas();
    const double mm_per_px = g.pitch_um * 1e-3;
    // canvas pixel (0,0) is sample px (min_x_px, min_y_px); rows grow toward -y
    const double x0 = g.min_x_px * mm_per_px, y_top = -g.min_y_px * mm_per_px;
    view_->setOverview(preview_image_, QRectF(x0, y_top - g.height * mm_per_px, g.width * mm_per_px, g.height * mm_per_px));
  } catch (const std::exception& e) {
    setMessage(tr("Could not read the mosaic: %1").arg(QString::fromStdString(e.what())));
    return false;
  }
  return true;
}

bool MosaicPanel::openStitched() {
  const QString s = stitchedDir();
  if (s.isEmpty()) return false;
  emit openStitchedRequested(s);
  return true;
}

// ---------------- capture ----------------

void MosaicPanel::setCapturePanel(CapturePanel* panel) {
  capture_panel_ = panel;
  if (!panel) return;
  connect(panel, &CapturePanel::rigFileChanged, this, &MosaicPanel::setRigFile);
  setRigFile(panel->rigFile());
}

void MosaicPanel::setDevicePanel(DevicePanel* panel) { device_panel_ = panel; }

#ifdef MICRODOME_HAVE_MOSAIC_CAPTURE
bool MosaicPanel::captureAvailable() const { return true; }
bool MosaicPanel::isCapturing() const { return capture_ && capture_->isRunning(); }
bool MosaicPanel::isCapturePaused() const { return capture_ && capture_->isPaused(); }

bool MosaicPanel::startCapture() {
  if (mosaic_dir_.isEmpty()) {
    setMessage(tr("Open or create a mosaic first."));
    return false;
  }
  if (isCapturing() || release_connection_) {
    setMessage(tr("The mosaic is being captured already."));
    return false;
  }
  if (!capture_) {
    capture_ = new MosaicCaptureRunner(this);
    connect(capture_, &MosaicCaptureRunner::progress, this, [this](const mm::MosaicProgress& p) {
      capture_tile_index_ = p.tile_index;
      double f = p.tiles_total > 0 ? double(p.tiles_done) / p.tiles_total : 0.0;
      if (p.step == "capturing" && p.capture.conditions_total > 0 && p.tiles_total > 0)
        f += double(p.capture.conditions_done) / p.capture.conditions_total / p.tiles_total;
      progress_->setValue(int(std::lround(1000 * std::clamp(f, 0.0, 1.0))));
      QString text = tr("tile %1 of %2").arg(p.tile_index + 1).arg(p.tiles_total);
      if (!p.tile.empty()) text += QStringLiteral(" · ") + QString::fromStdString(p.tile);
      if (p.step == "moving") text += QStringLiteral(" · ") + tr("moving");
      else if (p.step == "focusing") text += QStringLiteral(" · ") + tr("focusing");
      else if (p.step == "capturing") text += QStringLiteral(" · ") + tr("capturing");
      if (p.eta_s >= 0) text += QStringLiteral(" · ") + tr("ETA %1").arg(formatDuration(p.eta_s));
      if (p.paused) text += QStringLiteral(" · ") + tr("paused");
      progress_->setFormat(text);
      view_->selectTile(QString::fromStdString(p.tile));
    });
    connect(capture_, &MosaicCaptureRunner::tileState, this, [this](int, const QString& id, int st) {
      view_->setTileState(id, viewState(mm::TileState(st)));
      updateCounts();
    });
    connect(capture_, &MosaicCaptureRunner::paused, this, [this](const QString& reason) {
      setMessage(reason.isEmpty() ? tr("Paused.") : tr("Paused: %1").arg(reason));
      updateButtons();
    });
    connect(capture_, &MosaicCaptureRunner::resumed, this, [this] {
      setMessage(tr("Resumed."));
      updateButtons();
    });
    connect(capture_, &MosaicCaptureRunner::finished, this, &MosaicPanel::onCaptureFinished);
  }
  capture_tile_index_ = -1;
  progress_->setValue(0);
  progress_->setFormat(tr("starting"));
  setMessage(tr("Starting the mosaic capture..."));
  // the Device panel's devices are closed first: the capture's thread opens its own
  if (device_panel_) {
    device_panel_->setDomeViewBusy(true);
    release_connection_ = connect(device_panel_, &DevicePanel::released, this, &MosaicPanel::launchCapture, Qt::QueuedConnection);
    device_panel_->releaseDevices();
  } else {
    launchCapture();
  }
  updateButtons();
  return true;
}

void MosaicPanel::launchCapture() {
  if (release_connection_) disconnect(release_connection_);
  release_connection_ = {};
  mm::MosaicCaptureOptions o;
  if (capture_panel_) {
    o.rig_file = capture_panel_->rigFile().toStdString();
    o.plan = capture_panel_->planFile().isEmpty() ? std::string("standard") : capture_panel_->planFile().toStdString();
    o.time_scale = capture_panel_->timeScale();
    o.engine = capture_panel_->engineOptions();
  } else {
    o.rig_file = rig_file_.toStdString();
    o.plan = capture_plan_.toStdString();
    o.time_scale = time_scale_;
  }
  o.name = QFileInfo(mosaic_dir_).fileName().toStdString();
  if (!capture_->start(mosaic_dir_, o)) {
    setMessage(tr("The mosaic capture could not start."));
    if (device_panel_) {
      device_panel_->setDomeViewBusy(false);
      device_panel_->reopen();
    }
  }
  updateButtons();
}

void MosaicPanel::onCaptureFinished(bool ok, bool cancelled, const QString& message) {
  if (ok) {
    progress_->setValue(1000);
    progress_->setFormat(tr("done"));
    setMessage(tr("Mosaic captured: %1").arg(message));
  } else if (cancelled) {
    progress_->setFormat(tr("cancelled"));
    setMessage(tr("Mosaic capture cancelled; it can be resumed with Capture."));
  } else {
    progress_->setFormat(tr("failed"));
    setMessage(tr("Mosaic capture failed: %1").arg(message));
  }
  if (device_panel_) {
    device_panel_->setDomeViewBusy(false);
    device_panel_->reopen();
  }
  refresh();
  updateButtons();
}

void MosaicPanel::pauseCapture() {
  if (isCapturing()) capture_->pause();
}
void MosaicPanel::resumeCapture() {
  if (isCapturing()) capture_->resume();
}
void MosaicPanel::cancelCapture() {
  if (!isCapturing()) return;
  capture_->cancel();
  setMessage(tr("Cancelling at the next frame..."));
}
#else
bool MosaicPanel::captureAvailable() const { return false; }
bool MosaicPanel::isCapturing() const { return false; }
bool MosaicPanel::isCapturePaused() const { return false; }
bool MosaicPanel::startCapture() {
  setMessage(tr("The mosaic capture is not part of this build (devices/mosaic)."));
  return false;
}
void MosaicPanel::launchCapture() {}
void MosaicPanel::onCaptureFinished(bool, bool, const QString&) {}
void MosaicPanel::pauseCapture() {}
void MosaicPanel::resumeCapture() {}
void MosaicPanel::cancelCapture() {}
#endif

// ---------------- widgets ----------------

void MosaicPanel::setMessage(const QString& m) {
  message_ = m;
  message_label_->setText(m);
}

void MosaicPanel::updateField() {
  const double w_mm = field_.width * field_.pitch_um * 1e-3, h_mm = field_.height * field_.pitch_um * 1e-3;
  QString t = tr("%1 × %2 px at %3 µm/px: a field of %4 × %5 mm")
                  .arg(field_.width)
                  .arg(field_.height)
                  .arg(field_.pitch_um, 0, 'g', 4)
                  .arg(w_mm, 0, 'f', 3)
                  .arg(h_mm, 0, 'f', 3);
  if (!field_.note.empty()) t += QStringLiteral(" (") + QString::fromStdString(field_.note) + QLatin1Char(')');
  field_info_->setText(t);
}

void MosaicPanel::updateFocusFields() {
  const auto mode = mm::FocusSpec::Mode(focus_combo_->currentData().toInt());
  focus_z_->setVisible(mode != mm::FocusSpec::Mode::Map);
  focus_points_->setVisible(mode == mm::FocusSpec::Mode::Map);
}

void MosaicPanel::updateButtons() {
  const bool open = !mosaic_dir_.isEmpty();
  create_->setEnabled(!open && plan_.has_value() && !out_edit_->text().trimmed().isEmpty());
  const bool available = captureAvailable();
  const bool capturing = isCapturing();
  const bool paused = capturing && isCapturePaused();
  capture_start_->setEnabled(available && open && !capturing && !release_connection_);
  capture_pause_->setEnabled(available && capturing && !paused);
  capture_resume_->setEnabled(available && paused);
  capture_cancel_->setEnabled(available && capturing);
  const QString why = available ? QString() : tr("The mosaic capture (devices/mosaic) is not part of this build; use `microdome mosaic capture`.");
  for (QPushButton* b : {capture_start_, capture_pause_, capture_resume_, capture_cancel_}) b->setToolTip(why);
  open_->setEnabled(!capturing);
  new_plan_->setEnabled(open && !capturing);
}

void MosaicPanel::retranslate() {
  mosaic_box_->setTitle(tr("Mosaic"));
  open_->setText(tr("Open Mosaic..."));
  open_->setToolTip(tr("Open a mosaic folder (mosaic.json): its tiles coloured by their state"));
  new_plan_->setText(tr("New Plan"));
  new_plan_->setToolTip(tr("Close the mosaic and plan a new one from its settings"));
  capture_start_->setText(tr("Capture"));
  capture_pause_->setText(tr("Pause"));
  capture_resume_->setText(tr("Resume"));
  capture_cancel_->setText(tr("Cancel"));
  plan_box_->setTitle(tr("Plan"));
  field_label_->setText(tr("Tile:"));
  travel_label_->setText(tr("Stage travel:"));
  const char* travelTips[4] = {QT_TR_NOOP("X from"), QT_TR_NOOP("X to"), QT_TR_NOOP("Y from"), QT_TR_NOOP("Y to")};
  for (int i = 0; i < 4; ++i) travel_spin_[i]->setToolTip(tr(travelTips[i]));
  region_label_->setText(tr("Region:"));
  select_tool_->setText(tr("Select"));
  select_tool_->setToolTip(tr("Click a tile to select it, double-click to open its session; drag to pan, wheel to zoom"));
  rect_tool_->setText(tr("Rectangle"));
  rect_tool_->setToolTip(tr("Drag a rectangle over the stage travel or the overview"));
  polygon_tool_->setText(tr("Polygon"));
  polygon_tool_->setToolTip(tr("Click each vertex; double-click, Enter or a click on the first vertex closes it"));
  fit_view_->setText(tr("Fit"));
  fit_view_->setToolTip(tr("Show the whole travel and plan"));
  overview_button_->setText(tr("Overview..."));
  overview_button_->setToolTip(tr("Show an image under the plan (fitted into the stage travel)"));
  overlap_label_->setText(tr("Overlap:"));
  overlap_spin_->setToolTip(tr("The part of the field neighbouring tiles share, on each axis"));
  order_label_->setText(tr("Order:"));
  order_combo_->setItemText(0, tr("Serpentine rows"));
  order_combo_->setItemText(1, tr("Shortest travel (2-opt)"));
  focus_label_->setText(tr("Focus:"));
  focus_combo_->setItemText(0, tr("Autofocus per tile"));
  focus_combo_->setItemText(1, tr("Focus map"));
  focus_combo_->setItemText(2, tr("Fixed Z"));
  focus_z_->setToolTip(tr("Fixed: every tile's Z; autofocus: where each tile's search starts"));
  focus_points_->setPlaceholderText(tr("x,y,z; x,y,z; ... (mm, mm, µm)"));
  focus_points_->setToolTip(tr("The measured focus points the map is interpolated from"));
  out_label_->setText(tr("Folder:"));
  out_edit_->setPlaceholderText(tr("a new mosaic folder"));
  out_browse_->setToolTip(tr("Choose the new mosaic folder"));
  create_->setText(tr("Create"));
  create_->setToolTip(tr("Write the plan into a new mosaic folder (mosaic.json)"));
  stitched_box_->setTitle(tr("Stitched result"));
  open_stitched_->setText(tr("Open in Height View"));
  open_stitched_->setToolTip(tr("Open MOSAIC/stitched as the studio's session: its heights in the Height view"));
  stitched_overview_->setText(tr("Show under the Tiles"));
  stitched_overview_->setToolTip(tr("The stitched preview as the overview, at the canvas's place in mm"));
  if (mosaic_dir_.isEmpty()) mosaic_info_->setText(tr("No mosaic is open: plan a new one below, or open a mosaic folder."));
  else mosaic_info_->setText(tr("Mosaic %1").arg(QDir::toNativeSeparators(mosaic_dir_)));
  updateField();
  updateCounts();
  updateButtons();
  if (mosaic_dir_.isEmpty()) replan();
}

void MosaicPanel::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QWidget::changeEvent(e);
}

}  // namespace md::studio
