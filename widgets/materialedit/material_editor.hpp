#pragma once
// MaterialEditor: edits the materials of a session's fit (the paper's Section 6) with the operations
// of core/relight/edits.hpp. Per basis: the albedo colour, the specular weight, a roughness scale of
// the NDF, the Fresnel colour; two bases swapped; a basis's weight map thresholded or painted (drag
// on the map's picture with a brush of a radius in pixels and a share 0..1); the normals' relief
// scaled, smoothed or flattened; the maps tiled (nx, ny, mirrored).
//
// Every edit is a QUndoCommand on the panel's QUndoStack holding one operation of the edit-file
// format; the edit list is the stack's commands up to its index, serialised as {"edits": [...]}
// (editList()). Each change re-applies the list to the session's fit (incrementally when an edit is
// pushed or redone, from the fit when undone) and hands a copy of the result out (svbrdfEdited),
// which the studio connects to its RelightView. Save writes SESSION/results/edits.json under the
// session's lock (relight::saveSessionEdits), so `microdome render S --edit S/results/edits.json`
// renders what the panel shows; opening a session reads that file back onto the stack.
#include <QImage>
#include <QWidget>
#include <memory>
#include <vector>

#include "core/rig/rig.hpp"
#include "core/svbrdf/model.hpp"
#include "core/util/json_util.hpp"

class QAction;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QGroupBox;
class QLabel;
class QPushButton;
class QSpinBox;
class QUndoStack;
class QUndoView;

namespace md::widgets {

class WeightCanvas;
class MaterialEditCommand;

class MaterialEditor : public QWidget {
  Q_OBJECT
public:
  explicit MaterialEditor(QWidget* parent = nullptr);
  ~MaterialEditor() override;

  // A session: its fit (results/svbrdf) and edit list (results/edits.json) are read on a worker;
  // loaded() or loadFailed() follows. An empty dir clears the panel. The same session again (the
  // studio reloads it after a processing step) keeps edits not yet saved: they are applied to the
  // fit read now and stay unsaved.
  void setSession(const QString& dir);
  // A fit given directly (no session: nothing to save).
  void setFit(const svbrdf::Svbrdf& fit, const Rig& grid);
  bool hasFit() const { return original_ != nullptr; }
  QString sessionDir() const { return sessionDir_; }

  // Pushes one operation of the edit format as an undoable command (`text` names it in the undo
  // list; empty: made from the op). It is checked by applying it first: a bad one is refused
  // (false, editFailed with the message naming the field) and the stack is unchanged.
  bool pushEdit(const Json& op, const QString& text = {});
  Json editList() const;                                 // {"edits": [...]}: the stack up to its index
  const svbrdf::Svbrdf& edited() const { return edited_; }  // the fit with the list applied
  QUndoStack* undoStack() const { return stack_; }
  QAction* undoAction() const { return undoAction_; }
  QAction* redoAction() const { return redoAction_; }
  // Writes SESSION/results/edits.json under the session's lock; false (and editFailed naming the
  // holder) while another step writes, or without a session.
  bool save();
  bool isModified() const;

  // Replaces basis k by basis `from_index` of another fit's bases.json (the paper's Fig. 16 c): one
  // replace_basis op whose "from" is relative to results/ when the file lies on the same volume.
  bool replaceBasisFrom(int k, const QString& basesJson, int from_index);

  int currentBasis() const;
  void setCurrentBasis(int k);
  void setBrush(double radius_px, double value);
  WeightCanvas* weightCanvas() const { return canvas_; }
  QString statusText() const;
  // The undo list's text for an operation of the edit format ("Basis 0: albedo", "Relief × 2").
  static QString describe(const Json& op);

signals:
  void svbrdfEdited(const md::svbrdf::Svbrdf& fit, const md::Rig& grid);  // a deep copy
  void loaded();
  void loadFailed(const QString& message);
  void editFailed(const QString& message);
  void saved(const QString& path);

protected:
  void changeEvent(QEvent* e) override;

private:
  friend class MaterialEditCommand;
  friend class WeightCanvas;
  void retranslate();
  void install(std::shared_ptr<const svbrdf::Svbrdf> fit, const Rig& grid, const svbrdf::Svbrdf& edited, const Json& list);
  void clear();
  void redoAt(int position, const Json& op);
  void undoAt(int position);
  void rebuild(int count);
  void changed();
  void refreshControls();
  void refreshWeightImage();
  void fail(const QString& message);
  // the canvas's strokes
  void strokeBegin(const QPointF& px);
  void strokeTo(const QPointF& px);
  void strokeEnd();
  // the controls' edits
  void pickAlbedo();
  void pickFresnel();
  void applyBasisScales();
  void swapBases();
  void replaceDialog();
  void applyThreshold();
  void applyRelief();
  void applySmooth();
  void flatten();
  void applyTile();

  std::shared_ptr<const svbrdf::Svbrdf> original_;  // the session's fit, never modified
  svbrdf::Svbrdf edited_;
  Rig grid_;
  int applied_ = 0;  // operations of the stack applied in edited_
  std::unique_ptr<svbrdf::Svbrdf> pending_;  // the result of the command being pushed
  bool installing_ = false;
  double albedoScale_ = 1;  // the albedo that the colour dialog shows as white
  QString sessionDir_;
  QString message_;
  int loadSerial_ = 0;
  // a paint drag
  bool painting_ = false;
  svbrdf::Svbrdf dragBase_;
  Json strokes_;
  QPointF lastStroke_;

  QUndoStack* stack_ = nullptr;
  QAction* undoAction_ = nullptr;
  QAction* redoAction_ = nullptr;
  QLabel* status_ = nullptr;
  QComboBox* basis_ = nullptr;
  QPushButton* albedo_ = nullptr;
  QPushButton* fresnel_ = nullptr;
  QDoubleSpinBox* specularScale_ = nullptr;
  QDoubleSpinBox* roughnessScale_ = nullptr;
  QPushButton* applyBasis_ = nullptr;
  QComboBox* swapWith_ = nullptr;
  QPushButton* swap_ = nullptr;
  QPushButton* replace_ = nullptr;
  WeightCanvas* canvas_ = nullptr;
  QDoubleSpinBox* brushRadius_ = nullptr;
  QDoubleSpinBox* brushValue_ = nullptr;
  QDoubleSpinBox* thresholdBelow_ = nullptr;
  QPushButton* applyThreshold_ = nullptr;
  QDoubleSpinBox* relief_ = nullptr;
  QPushButton* applyRelief_ = nullptr;
  QDoubleSpinBox* sigma_ = nullptr;
  QPushButton* applySmooth_ = nullptr;
  QPushButton* flatten_ = nullptr;
  QSpinBox* tileX_ = nullptr;
  QSpinBox* tileY_ = nullptr;
  QCheckBox* mirror_ = nullptr;
  QPushButton* applyTile_ = nullptr;
  QPushButton* save_ = nullptr;
  QPushButton* undoButton_ = nullptr;
  QPushButton* redoButton_ = nullptr;
  QUndoView* history_ = nullptr;
  QGroupBox* groups_[5] = {};
  QLabel* labels_[13] = {};
};

// The picture of one basis's weight map (its share of each pixel's weight sum, black 0 to white 1);
// a drag paints into it with the editor's brush.
class WeightCanvas : public QWidget {
  Q_OBJECT
public:
  explicit WeightCanvas(MaterialEditor* editor);
  void setImage(const QImage& img);
  QImage image() const { return image_; }
  QSize sizeHint() const override { return {320, 320}; }
  QSize minimumSizeHint() const override { return {120, 120}; }
  QRectF imageRect() const;                   // where the map is drawn
  QPointF toPixel(const QPointF& widget) const;  // widget point -> map pixel (x = column)
  QPointF toWidget(const QPointF& pixel) const;

protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;
  void mouseReleaseEvent(QMouseEvent*) override;
  void leaveEvent(QEvent*) override;

private:
  MaterialEditor* editor_;
  QImage image_;
  QPointF hover_{-1, -1};
  bool dragging_ = false;
};

}  // namespace md::widgets
