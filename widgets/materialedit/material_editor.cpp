#include "widgets/materialedit/material_editor.hpp"

#include <QAction>
#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QFormLayout>
#include <QFutureWatcher>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QPushButton>
#include <QSpinBox>
#include <QUndoCommand>
#include <QUndoStack>
#include <QUndoView>
#include <QVBoxLayout>
#include <QtConcurrent>
#include <algorithm>
#include <cmath>

#include "core/relight/edits.hpp"
#include "core/session/session.hpp"

namespace md::widgets {
namespace {

svbrdf::Svbrdf deepCopy(const svbrdf::Svbrdf& s) {
  svbrdf::Svbrdf c;
  c.bases = s.bases;
  c.weights = s.weights.clone();
  c.normals = s.normals.clone();
  return c;
}

double toLinear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }
double toSrgb(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
}
QColor colourOf(const Eigen::Vector3d& linear) {
  return QColor::fromRgbF(float(toSrgb(linear.x())), float(toSrgb(linear.y())), float(toSrgb(linear.z())));
}
Eigen::Vector3d linearOf(const QColor& c) { return {toLinear(c.redF()), toLinear(c.greenF()), toLinear(c.blueF())}; }

const char* kEditFile = "results/edits.json";

// Errors of the editor's own ops name the list the way a saved file would.
void applyOne(svbrdf::Svbrdf& s, const Json& op, const std::filesystem::path& base) {
  relight::applyEdits(s, Json{{"edits", Json::array({op})}}, kEditFile, base);
}

void setButtonColour(QPushButton* b, const QColor& c) {
  QPixmap px(28, 14);
  px.fill(c);
  b->setIcon(QIcon(px));
}

}  // namespace

// One operation of the edit list. Its position on the stack is fixed when it is made (pushing
// drops the commands above the index).
class MaterialEditCommand : public QUndoCommand {
public:
  MaterialEditCommand(MaterialEditor* ed, Json op, int position, const QString& text)
      : ed_(ed), op_(std::move(op)), position_(position) {
    setText(text);
  }
  void redo() override { ed_->redoAt(position_, op_); }
  void undo() override { ed_->undoAt(position_); }
  const Json& op() const { return op_; }

private:
  MaterialEditor* ed_;
  Json op_;
  int position_;
};

MaterialEditor::MaterialEditor(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("materialEditor"));
  stack_ = new QUndoStack(this);
  undoAction_ = stack_->createUndoAction(this);
  undoAction_->setObjectName(QStringLiteral("materialUndoAction"));
  redoAction_ = stack_->createRedoAction(this);
  redoAction_->setObjectName(QStringLiteral("materialRedoAction"));

  auto* top = new QVBoxLayout(this);
  status_ = new QLabel(this);
  status_->setWordWrap(true);
  top->addWidget(status_);

  for (auto*& l : labels_) l = new QLabel(this);
  for (auto*& g : groups_) g = new QGroupBox(this);
  auto spin = [this](double lo, double hi, double v, double step, int dec) {
    auto* s = new QDoubleSpinBox(this);
    s->setRange(lo, hi);
    s->setDecimals(dec);
    s->setSingleStep(step);
    s->setValue(v);
    return s;
  };
  auto row = [](std::initializer_list<QWidget*> ws) {
    auto* h = new QHBoxLayout;
    for (QWidget* w : ws) h->addWidget(w);
    h->addStretch(1);
    return h;
  };

  // Basis
  basis_ = new QComboBox(this);
  albedo_ = new QPushButton(this);
  fresnel_ = new QPushButton(this);
  specularScale_ = spin(0, 100, 1, 0.1, 2);
  roughnessScale_ = spin(0.1, 10, 1, 0.1, 2);
  applyBasis_ = new QPushButton(this);
  swapWith_ = new QComboBox(this);
  swap_ = new QPushButton(this);
  replace_ = new QPushButton(this);
  {
    auto* f = new QFormLayout(groups_[0]);
    f->addRow(labels_[0], basis_);
    f->addRow(labels_[1], row({albedo_, fresnel_}));
    f->addRow(labels_[2], specularScale_);
    f->addRow(labels_[3], roughnessScale_);
    f->addRow(QString(), applyBasis_);
    f->addRow(labels_[4], row({swapWith_, swap_}));
    f->addRow(labels_[12], replace_);
  }
  // Weights
  canvas_ = new WeightCanvas(this);
  brushRadius_ = spin(0.5, 500, 8, 1, 1);
  brushValue_ = spin(0, 1, 1, 0.05, 2);
  thresholdBelow_ = spin(0, 1000, 0.2, 0.05, 3);
  applyThreshold_ = new QPushButton(this);
  {
    auto* f = new QFormLayout(groups_[1]);
    f->addRow(canvas_);
    f->addRow(labels_[5], row({brushRadius_, labels_[6], brushValue_}));
    f->addRow(labels_[7], row({thresholdBelow_, applyThreshold_}));
  }
  // Normals
  relief_ = spin(0, 20, 1, 0.1, 2);
  applyRelief_ = new QPushButton(this);
  sigma_ = spin(0.1, 256, 2, 0.5, 1);
  applySmooth_ = new QPushButton(this);
  flatten_ = new QPushButton(this);
  {
    auto* f = new QFormLayout(groups_[2]);
    f->addRow(labels_[8], row({relief_, applyRelief_}));
    f->addRow(labels_[9], row({sigma_, applySmooth_}));
    f->addRow(QString(), flatten_);
  }
  // Tiling
  tileX_ = new QSpinBox(this);
  tileY_ = new QSpinBox(this);
  for (QSpinBox* s : {tileX_, tileY_}) {
    s->setRange(1, 64);
    s->setValue(2);
  }
  mirror_ = new QCheckBox(this);
  mirror_->setChecked(true);
  applyTile_ = new QPushButton(this);
  {
    auto* f = new QFormLayout(groups_[3]);
    f->addRow(labels_[10], row({tileX_, labels_[11], tileY_, mirror_}));
    f->addRow(QString(), applyTile_);
  }
  // Edit list
  undoButton_ = new QPushButton(this);
  redoButton_ = new QPushButton(this);
  save_ = new QPushButton(this);
  save_->setObjectName(QStringLiteral("materialSave"));
  history_ = new QUndoView(stack_, this);
  history_->setMinimumHeight(100);
  {
    auto* v = new QVBoxLayout(groups_[4]);
    v->addLayout(row({undoButton_, redoButton_, save_}));
    v->addWidget(history_);
  }
  for (QGroupBox* g : groups_) top->addWidget(g);
  top->addStretch(1);

  connect(undoButton_, &QPushButton::clicked, stack_, &QUndoStack::undo);
  connect(redoButton_, &QPushButton::clicked, stack_, &QUndoStack::redo);
  connect(stack_, &QUndoStack::indexChanged, this, [this] { refreshControls(); });
  connect(stack_, &QUndoStack::cleanChanged, this, [this] { refreshControls(); });
  connect(save_, &QPushButton::clicked, this, [this] { save(); });
  connect(basis_, &QComboBox::currentIndexChanged, this, [this] {
    refreshControls();
    refreshWeightImage();
  });
  connect(albedo_, &QPushButton::clicked, this, &MaterialEditor::pickAlbedo);
  connect(fresnel_, &QPushButton::clicked, this, &MaterialEditor::pickFresnel);
  connect(applyBasis_, &QPushButton::clicked, this, &MaterialEditor::applyBasisScales);
  connect(swap_, &QPushButton::clicked, this, &MaterialEditor::swapBases);
  connect(replace_, &QPushButton::clicked, this, &MaterialEditor::replaceDialog);
  connect(applyThreshold_, &QPushButton::clicked, this, &MaterialEditor::applyThreshold);
  connect(applyRelief_, &QPushButton::clicked, this, &MaterialEditor::applyRelief);
  connect(applySmooth_, &QPushButton::clicked, this, &MaterialEditor::applySmooth);
  connect(flatten_, &QPushButton::clicked, this, &MaterialEditor::flatten);
  connect(applyTile_, &QPushButton::clicked, this, &MaterialEditor::applyTile);
  retranslate();
  refreshControls();
}

MaterialEditor::~MaterialEditor() {
  ++loadSerial_;
  stack_->disconnect(this);
  // The commands call back into this editor on clear(): cut them off first.
  installing_ = true;
  stack_->clear();
}

void MaterialEditor::changeEvent(QEvent* e) {
  if (e->type() == QEvent::LanguageChange) retranslate();
  QWidget::changeEvent(e);
}

void MaterialEditor::retranslate() {
  setWindowTitle(tr("Materials"));
  groups_[0]->setTitle(tr("Basis"));
  groups_[1]->setTitle(tr("Weight map"));
  groups_[2]->setTitle(tr("Normals"));
  groups_[3]->setTitle(tr("Tiling"));
  groups_[4]->setTitle(tr("Edit list"));
  labels_[0]->setText(tr("Basis:"));
  labels_[1]->setText(tr("Colours:"));
  labels_[2]->setText(tr("Specular weight ×"));
  labels_[3]->setText(tr("Roughness ×"));
  labels_[4]->setText(tr("Swap with:"));
  labels_[5]->setText(tr("Brush radius (px):"));
  labels_[6]->setText(tr("share"));
  labels_[7]->setText(tr("Threshold below:"));
  labels_[8]->setText(tr("Relief ×"));
  labels_[9]->setText(tr("Smooth, sigma (px):"));
  labels_[10]->setText(tr("Tiles:"));
  labels_[11]->setText(tr("by"));
  labels_[12]->setText(tr("Other material:"));
  replace_->setText(tr("Replace from another fit…"));
  albedo_->setText(tr("Albedo…"));
  fresnel_->setText(tr("Fresnel…"));
  applyBasis_->setText(tr("Apply scales"));
  swap_->setText(tr("Swap"));
  applyThreshold_->setText(tr("Threshold"));
  applyRelief_->setText(tr("Scale relief"));
  applySmooth_->setText(tr("Smooth"));
  flatten_->setText(tr("Flatten"));
  mirror_->setText(tr("mirrored"));
  applyTile_->setText(tr("Tile"));
  undoButton_->setText(tr("Undo"));
  redoButton_->setText(tr("Redo"));
  save_->setText(tr("Save"));
  undoAction_->setText(tr("Undo material edit"));
  redoAction_->setText(tr("Redo material edit"));
  history_->setEmptyLabel(tr("<fit as fitted>"));
  canvas_->setToolTip(tr("Drag to paint the basis's share of the weight with the brush"));
  refreshControls();
}

QString MaterialEditor::statusText() const { return status_->text(); }

bool MaterialEditor::isModified() const { return !stack_->isClean(); }

int MaterialEditor::currentBasis() const { return std::max(0, basis_->currentIndex()); }

void MaterialEditor::setCurrentBasis(int k) { basis_->setCurrentIndex(k); }

void MaterialEditor::setBrush(double radius_px, double value) {
  brushRadius_->setValue(radius_px);
  brushValue_->setValue(value);
}

void MaterialEditor::fail(const QString& message) {
  message_ = message;
  refreshControls();
  emit editFailed(message);
}

void MaterialEditor::clear() {
  installing_ = true;
  stack_->clear();
  installing_ = false;
  original_.reset();
  edited_ = {};
  applied_ = 0;
  painting_ = false;
  refreshControls();
  refreshWeightImage();
}

void MaterialEditor::setSession(const QString& dir) {
  const int serial = ++loadSerial_;
  // The same session again (after a processing step): edits not yet saved carry over to the fit read
  // now, instead of the saved list.
  const bool carry = !dir.isEmpty() && dir == sessionDir_ && original_ && !stack_->isClean();
  const Json carried = carry ? editList() : Json();
  sessionDir_ = dir;
  message_.clear();
  clear();
  if (dir.isEmpty()) return;
  message_ = tr("Reading the fit…");
  refreshControls();
  struct Loaded {
    std::shared_ptr<const svbrdf::Svbrdf> fit;
    svbrdf::Svbrdf edited;
    Rig grid;
    Json list;
    QString error, listError;
  };
  auto* w = new QFutureWatcher<Loaded>(this);
  connect(w, &QFutureWatcherBase::finished, this, [this, w, serial, carry] {
    w->deleteLater();
    if (serial != loadSerial_) return;  // another session meanwhile
    Loaded l = w->result();
    if (!l.error.isEmpty()) {
      message_ = l.error;
      refreshControls();
      emit loadFailed(l.error);
      return;
    }
    install(l.fit, l.grid, l.edited, l.list);
    if (carry && l.listError.isEmpty()) stack_->resetClean();  // still not saved
    if (!l.listError.isEmpty()) {
      message_ = tr("The saved edit list was not applied: %1").arg(l.listError);
      refreshControls();
      emit loadFailed(message_);
    }
    emit loaded();
  });
  w->setFuture(QtConcurrent::run([dir, carry, carried]() -> Loaded {
    Loaded l;
    try {
      const Session s = Session::open(dir.toStdString(), Session::Mode::ReadOnly);
      if (!s.hasResult("svbrdf/bases.json")) {
        l.error = MaterialEditor::tr("The session has no fit to edit (run Process > Fit SVBRDF).");
        return l;
      }
      auto fit = std::make_shared<svbrdf::Svbrdf>(svbrdf::loadSvbrdf(s));
      l.grid = s.rig();
      l.fit = fit;
      l.list = Json{{"edits", Json::array()}};
      l.edited = deepCopy(*fit);
      try {
        const std::filesystem::path file = relight::sessionEditsPath(s.dir());
        Json list = carry ? carried : relight::loadEditList(file);
        svbrdf::Svbrdf e = deepCopy(*fit);
        relight::applyEdits(e, list, file.string(), file.parent_path());
        l.edited = std::move(e);
        l.list = std::move(list);
      } catch (const std::exception& e) {
        l.listError = QString::fromStdString(e.what());
      }
    } catch (const std::exception& e) {
      l.error = QString::fromStdString(e.what());
    }
    return l;
  }));
}

void MaterialEditor::setFit(const svbrdf::Svbrdf& fit, const Rig& grid) {
  ++loadSerial_;
  sessionDir_.clear();
  message_.clear();
  clear();
  install(std::make_shared<const svbrdf::Svbrdf>(deepCopy(fit)), grid, deepCopy(fit), Json{{"edits", Json::array()}});
}

void MaterialEditor::install(std::shared_ptr<const svbrdf::Svbrdf> fit, const Rig& grid, const svbrdf::Svbrdf& edited,
                             const Json& list) {
  original_ = std::move(fit);
  grid_ = grid;
  edited_ = edited;
  albedoScale_ = 0;
  for (const auto& b : original_->bases) albedoScale_ = std::max(albedoScale_, b.diffuse_rgb.maxCoeff());
  if (!(albedoScale_ > 0)) albedoScale_ = 1;
  {
    const QSignalBlocker b1(basis_), b2(swapWith_);
    basis_->clear();
    swapWith_->clear();
    for (int k = 0; k < original_->K(); ++k) {
      const std::string& name = original_->bases[size_t(k)].name;
      const QString label = name.empty() ? tr("Basis %1").arg(k) : QStringLiteral("%1: %2").arg(k).arg(QString::fromStdString(name));
      basis_->addItem(label);
      swapWith_->addItem(label);
    }
    swapWith_->setCurrentIndex(std::min(1, original_->K() - 1));
  }
  // The saved list becomes the stack's commands (already applied by the loader).
  installing_ = true;
  const auto& ops = list["edits"];
  for (size_t i = 0; i < ops.size(); ++i)
    stack_->push(new MaterialEditCommand(this, ops[i], int(i), describe(ops[i])));
  installing_ = false;
  applied_ = int(ops.size());
  stack_->setClean();
  refreshWeightImage();
  refreshControls();
  if (applied_ > 0) changed();
}

bool MaterialEditor::pushEdit(const Json& op, const QString& text) {
  if (!original_) {
    fail(tr("No fit to edit."));
    return false;
  }
  const std::filesystem::path base = sessionDir_.isEmpty() ? std::filesystem::current_path()
                                                           : relight::sessionEditsPath(sessionDir_.toStdString()).parent_path();
  auto next = std::make_unique<svbrdf::Svbrdf>(deepCopy(edited_));
  try {
    relight::checkEditListShape(Json{{"edits", Json::array({op})}}, kEditFile);
    applyOne(*next, op, base);
  } catch (const std::exception& e) {
    fail(QString::fromStdString(e.what()));
    return false;
  }
  message_.clear();
  pending_ = std::move(next);
  const QString label = text.isEmpty() ? describe(op) : text;
  stack_->push(new MaterialEditCommand(this, op, stack_->index(), label));
  pending_.reset();
  return true;
}

void MaterialEditor::redoAt(int position, const Json& op) {
  if (installing_) return;
  if (pending_ && applied_ == position) {
    edited_ = std::move(*pending_);
    pending_.reset();
    applied_ = position + 1;
  } else if (applied_ == position) {
    try {
      applyOne(edited_, op, relight::sessionEditsPath(sessionDir_.toStdString()).parent_path());
      applied_ = position + 1;
    } catch (const std::exception& e) {
      rebuild(position);
      fail(QString::fromStdString(e.what()));
    }
  } else {
    rebuild(position + 1);
  }
  changed();
}

void MaterialEditor::undoAt(int position) {
  if (installing_) return;
  rebuild(position);
  changed();
}

Json MaterialEditor::editList() const {
  Json ops = Json::array();
  for (int i = 0; i < stack_->index(); ++i)
    if (const auto* c = dynamic_cast<const MaterialEditCommand*>(stack_->command(i))) ops.push_back(c->op());
  return Json{{"edits", ops}};
}

void MaterialEditor::rebuild(int count) {
  if (!original_) return;
  Json ops = Json::array();
  for (int i = 0; i < count && i < stack_->count(); ++i)
    if (const auto* c = dynamic_cast<const MaterialEditCommand*>(stack_->command(i))) ops.push_back(c->op());
  svbrdf::Svbrdf s = deepCopy(*original_);
  try {
    relight::applyEdits(s, Json{{"edits", ops}}, kEditFile, relight::sessionEditsPath(sessionDir_.toStdString()).parent_path());
  } catch (const std::exception& e) {
    fail(QString::fromStdString(e.what()));
  }
  edited_ = std::move(s);
  applied_ = count;
}

void MaterialEditor::changed() {
  refreshWeightImage();
  refreshControls();
  Rig grid = grid_;
  grid.camera.pixel_pitch_um = grid_.camera.pixel_pitch_um;  // tiling keeps the pitch
  emit svbrdfEdited(deepCopy(edited_), grid);
}

void MaterialEditor::refreshControls() {
  const bool have = original_ != nullptr;
  for (int g = 0; g < 4; ++g) groups_[g]->setEnabled(have);
  save_->setEnabled(have && !sessionDir_.isEmpty() && !stack_->isClean());
  undoButton_->setEnabled(stack_->canUndo());
  redoButton_->setEnabled(stack_->canRedo());
  const bool two = have && edited_.K() >= 2;
  swap_->setEnabled(two);
  applyThreshold_->setEnabled(two);
  canvas_->setEnabled(two);
  if (have && basis_->currentIndex() >= 0 && basis_->currentIndex() < edited_.K()) {
    const svbrdf::Basis& b = edited_.bases[size_t(basis_->currentIndex())];
    setButtonColour(albedo_, colourOf(b.diffuse_rgb / albedoScale_));
    setButtonColour(fresnel_, colourOf(b.fresnel_rgb / std::max(1.0, b.fresnel_rgb.maxCoeff())));
  }
  QString s;
  if (!message_.isEmpty()) s = message_;
  else if (!have) s = tr("No fit: open a session with a fit.");
  else {
    s = tr("%1 x %2 pixels, %3 bases; %n edit(s)", "", stack_->index()).arg(edited_.normals.cols).arg(edited_.normals.rows).arg(edited_.K());
    if (!sessionDir_.isEmpty()) s += QStringLiteral("; ") + (stack_->isClean() ? tr("saved in %1").arg(QString::fromLatin1(kEditFile)) : tr("not saved"));
  }
  status_->setText(s);
}

void MaterialEditor::refreshWeightImage() {
  const int k = currentBasis();
  if (!original_ || edited_.weights.empty() || k >= edited_.K()) {
    canvas_->setImage(QImage());
    return;
  }
  const int K = edited_.K(), W = edited_.weights.cols, H = edited_.weights.rows;
  QImage img(W, H, QImage::Format_Grayscale8);
  for (int r = 0; r < H; ++r) {
    const float* w = edited_.weights.ptr<float>(r);
    uchar* out = img.scanLine(r);
    for (int c = 0; c < W; ++c, w += K) {
      double S = 0;
      for (int j = 0; j < K; ++j) S += w[j];
      const double share = S > 0 ? w[k] / S : 0.0;
      out[c] = uchar(std::lround(255 * std::clamp(share, 0.0, 1.0)));
    }
  }
  canvas_->setImage(img);
}

QString MaterialEditor::describe(const Json& op) {
  const std::string o = op.value("op", std::string()), mode = op.value("mode", std::string());
  auto num = [&](const char* key, double fallback) {
    const auto it = op.find(key);
    return it != op.end() && it->is_number() ? it->get<double>() : fallback;
  };
  auto integer = [&](const char* key) { return QString::number(static_cast<long long>(num(key, -1))); };
  if (o == "basis") {
    const QString k = integer("index");
    if (op.contains("diffuse_rgb")) return tr("Basis %1: albedo").arg(k);
    if (op.contains("fresnel_rgb")) return tr("Basis %1: Fresnel colour").arg(k);
    return tr("Basis %1: specular × %2, roughness × %3").arg(k).arg(num("specular_scale", 1)).arg(num("ndf_theta_scale", 1));
  }
  if (o == "swap_bases") return tr("Swap bases %1 and %2").arg(integer("a"), integer("b"));
  if (o == "replace_basis") return tr("Basis %1 replaced").arg(integer("index"));
  if (o == "weights" && mode == "threshold") return tr("Basis %1: weights below %2 removed").arg(integer("basis")).arg(num("below", 0));
  if (o == "weights" && mode == "paint") {
    const auto it = op.find("strokes");
    const double v = it != op.end() && it->is_array() && !it->empty() ? it->front().value("value", 1.0) : 1.0;
    return tr("Basis %1: weights painted (share %2)").arg(integer("basis")).arg(v);
  }
  if (o == "normals" && mode == "scale_slopes") return tr("Relief × %1").arg(num("scale_x", 1));
  if (o == "normals" && mode == "smooth") return tr("Normals smoothed (%1 px)").arg(num("sigma_px", 0));
  if (o == "normals" && mode == "flat") return tr("Normals flattened");
  if (o == "tile") return tr("Tiled %1 x %2").arg(integer("nx"), integer("ny"));
  return QString::fromStdString(o);
}

// ---- the controls' edits ----

void MaterialEditor::pickAlbedo() {
  if (!original_) return;
  const int k = currentBasis();
  const QColor start = colourOf(edited_.bases[size_t(k)].diffuse_rgb / albedoScale_);
  const QColor c = QColorDialog::getColor(start, this, tr("Albedo of basis %1").arg(k));
  if (!c.isValid()) return;
  const Eigen::Vector3d v = linearOf(c) * albedoScale_;
  pushEdit({{"op", "basis"}, {"index", k}, {"diffuse_rgb", {v.x(), v.y(), v.z()}}});
}

void MaterialEditor::pickFresnel() {
  if (!original_) return;
  const int k = currentBasis();
  const Eigen::Vector3d f = edited_.bases[size_t(k)].fresnel_rgb;
  const QColor c = QColorDialog::getColor(colourOf(f / std::max(1.0, f.maxCoeff())), this, tr("Fresnel colour of basis %1").arg(k));
  if (!c.isValid()) return;
  const Eigen::Vector3d v = linearOf(c);
  pushEdit({{"op", "basis"}, {"index", k}, {"fresnel_rgb", {v.x(), v.y(), v.z()}}});
}

void MaterialEditor::applyBasisScales() {
  const int k = currentBasis();
  Json op = {{"op", "basis"}, {"index", k}};
  if (specularScale_->value() != 1.0) op["specular_scale"] = specularScale_->value();
  if (roughnessScale_->value() != 1.0) op["ndf_theta_scale"] = roughnessScale_->value();
  if (op.size() == 2) return;  // nothing to change
  if (pushEdit(op)) {
    specularScale_->setValue(1);
    roughnessScale_->setValue(1);
  }
}

void MaterialEditor::swapBases() {
  const int a = currentBasis(), b = swapWith_->currentIndex();
  if (b < 0 || a == b) return;
  pushEdit({{"op", "swap_bases"}, {"a", a}, {"b", b}});
}

bool MaterialEditor::replaceBasisFrom(int k, const QString& basesJson, int from_index) {
  std::filesystem::path from = std::filesystem::absolute(basesJson.toStdString());
  if (!sessionDir_.isEmpty()) {
    const std::filesystem::path results = std::filesystem::absolute(relight::sessionEditsPath(sessionDir_.toStdString()).parent_path());
    std::error_code ec;
    const std::filesystem::path rel = std::filesystem::relative(from, results, ec);
    if (!ec && !rel.empty()) from = rel;
  }
  return pushEdit({{"op", "replace_basis"}, {"index", k}, {"from", from.generic_string()}, {"from_index", from_index}});
}

void MaterialEditor::replaceDialog() {
  if (!original_) return;
  const QString f = QFileDialog::getOpenFileName(this, tr("Bases of Another Fit"), sessionDir_,
                                                 tr("Fitted bases (bases.json);;JSON files (*.json)"));
  if (f.isEmpty()) return;
  bool ok = false;
  const int i = QInputDialog::getInt(this, tr("Bases of Another Fit"), tr("Basis of %1 to use:").arg(QFileInfo(f).fileName()), 0, 0, 255, 1, &ok);
  if (ok) replaceBasisFrom(currentBasis(), f, i);
}

void MaterialEditor::applyThreshold() {
  const int k = currentBasis();
  pushEdit({{"op", "weights"}, {"mode", "threshold"}, {"basis", k}, {"below", thresholdBelow_->value()}});
}

void MaterialEditor::applyRelief() {
  const double s = relief_->value();
  pushEdit({{"op", "normals"}, {"mode", "scale_slopes"}, {"scale_x", s}, {"scale_y", s}});
}

void MaterialEditor::applySmooth() {
  pushEdit({{"op", "normals"}, {"mode", "smooth"}, {"sigma_px", sigma_->value()}});
}

void MaterialEditor::flatten() { pushEdit({{"op", "normals"}, {"mode", "flat"}}); }

void MaterialEditor::applyTile() {
  pushEdit({{"op", "tile"}, {"nx", tileX_->value()}, {"ny", tileY_->value()}, {"mirror", mirror_->isChecked()}});
}

// ---- painting ----

void MaterialEditor::strokeBegin(const QPointF& px) {
  if (!original_ || edited_.K() < 2) return;
  painting_ = true;
  dragBase_ = deepCopy(edited_);
  strokes_ = Json::array();
  lastStroke_ = px;
  strokeTo(px);
}

void MaterialEditor::strokeTo(const QPointF& px) {
  if (!painting_) return;
  const double r = brushRadius_->value(), v = brushValue_->value();
  // discs at most half a radius apart along the drag, so a fast drag leaves no gaps
  const QPointF d = px - lastStroke_;
  const double len = std::hypot(d.x(), d.y());
  const int steps = strokes_.empty() ? 1 : std::max(1, int(std::ceil(len / std::max(0.5, r / 2))));
  std::vector<relight::WeightStroke> live;
  for (int i = 1; i <= steps; ++i) {
    const QPointF p = strokes_.empty() ? px : lastStroke_ + d * (double(i) / steps);
    const double x = std::round(p.x() * 100) / 100, y = std::round(p.y() * 100) / 100;
    strokes_.push_back({{"x", x}, {"y", y}, {"radius_px", r}, {"value", v}});
    live.push_back({x, y, r, v});
  }
  lastStroke_ = px;
  try {
    relight::paintWeights(edited_, currentBasis(), live);  // shown at once; pushed on release
  } catch (const std::exception&) {
  }
  refreshWeightImage();
}

void MaterialEditor::strokeEnd() {
  if (!painting_) return;
  painting_ = false;
  edited_ = std::move(dragBase_);
  dragBase_ = {};
  const int k = currentBasis();
  if (strokes_.empty()) return;
  pushEdit({{"op", "weights"}, {"mode", "paint"}, {"basis", k}, {"strokes", strokes_}});
  strokes_ = Json::array();
}

bool MaterialEditor::save() {
  if (sessionDir_.isEmpty() || !original_) {
    fail(tr("No session to save the edits in."));
    return false;
  }
  try {
    relight::saveSessionEdits(sessionDir_.toStdString(), editList());
  } catch (const std::exception& e) {
    fail(tr("The edits were not saved: %1").arg(QString::fromStdString(e.what())));
    return false;
  }
  message_.clear();
  stack_->setClean();
  refreshControls();
  emit saved(QString::fromStdString(relight::sessionEditsPath(sessionDir_.toStdString()).string()));
  return true;
}

// ---- WeightCanvas ----

WeightCanvas::WeightCanvas(MaterialEditor* editor) : QWidget(editor), editor_(editor) {
  setObjectName(QStringLiteral("weightCanvas"));
  setMouseTracking(true);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void WeightCanvas::setImage(const QImage& img) {
  image_ = img;
  update();
}

QRectF WeightCanvas::imageRect() const {
  if (image_.isNull()) return {};
  const double s = std::min(width() / double(image_.width()), height() / double(image_.height()));
  const double w = image_.width() * s, h = image_.height() * s;
  return {(width() - w) / 2, (height() - h) / 2, w, h};
}

QPointF WeightCanvas::toPixel(const QPointF& p) const {
  const QRectF r = imageRect();
  if (r.isEmpty()) return {-1, -1};
  const double s = r.width() / image_.width();
  return {(p.x() - r.left()) / s - 0.5, (p.y() - r.top()) / s - 0.5};  // pixel centres at integers
}

QPointF WeightCanvas::toWidget(const QPointF& px) const {
  const QRectF r = imageRect();
  if (r.isEmpty()) return {};
  const double s = r.width() / image_.width();
  return {r.left() + (px.x() + 0.5) * s, r.top() + (px.y() + 0.5) * s};
}

void WeightCanvas::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), palette().window());
  if (image_.isNull()) return;
  p.drawImage(imageRect(), image_);
  if (hover_.x() >= 0 && isEnabled()) {
    const double s = imageRect().width() / image_.width();
    const double r = editor_->brushRadius_->value() * s;
    p.setRenderHint(QPainter::Antialiasing);
    p.setPen(QPen(QColor(255, 80, 40), 1.5));
    p.setBrush(Qt::NoBrush);
    p.drawEllipse(toWidget(toPixel(hover_)), r, r);
  }
}

void WeightCanvas::mousePressEvent(QMouseEvent* e) {
  if (e->button() != Qt::LeftButton || image_.isNull()) return;
  dragging_ = true;
  editor_->strokeBegin(toPixel(e->position()));
}

void WeightCanvas::mouseMoveEvent(QMouseEvent* e) {
  hover_ = e->position();
  if (dragging_) editor_->strokeTo(toPixel(e->position()));
  update();
}

void WeightCanvas::mouseReleaseEvent(QMouseEvent* e) {
  if (e->button() != Qt::LeftButton || !dragging_) return;
  dragging_ = false;
  editor_->strokeEnd();
}

void WeightCanvas::leaveEvent(QEvent*) {
  hover_ = {-1, -1};
  update();
}

}  // namespace md::widgets
