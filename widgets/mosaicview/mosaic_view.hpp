#pragma once
// MosaicView: a mosaic plan drawn in the sample's frame (millimetres, x right, y up, as the stage
// frame of docs/architecture.md), with a QPainter (no VTK).
//   - the stage's travel rectangle (the reachable field centres), and an overview image placed at
//     its extent in mm when one is given;
//   - the tiles, each a rectangle of the field's size at its position, filled with its state's
//     colour (planned, partial, failed, captured, fitted, missing, invalid) and labelled with its id when
//     there is room (a missing or unreadable tile also gets a dashed inner border: a marked
//     hole); the visiting order as a thin line through the tile centres;
//   - the region the user draws with the mouse: a rectangle (press, drag, release) or a polygon
//     (a click per vertex; double-click, Enter, a right click or a click on the first vertex closes
//     it; Escape drops it);
//   - zoom with the wheel about the cursor (fitAll() shows everything), pan by dragging with the
//     middle button, or with the left one in the Select tool;
//   - in the Select tool a click on a tile selects it and a double-click activates it.
// The view knows nothing of core/mosaic: the panel gives it plain tiles and states.
#include <QColor>
#include <QImage>
#include <QPolygonF>
#include <QRectF>
#include <QString>
#include <QVector>
#include <QWidget>

namespace md::widgets {

// As core/mosaic's TileState: planned (no session), partial (a session not yet complete), failed,
// captured (complete), fitted, missing (journalled as captured, session gone), invalid (a session
// that does not open).
enum class MosaicTileState { Planned = 0, Partial, Failed, Captured, Fitted, Missing, Invalid };
constexpr int kMosaicTileStateCount = 7;

// The fill colour of a state (opaque; the view draws it at a fixed alpha over the background).
QColor mosaicStateColour(MosaicTileState s);
// The state's name, translated ("planned", "captured", ...).
QString mosaicStateName(MosaicTileState s);

struct MosaicViewTile {
  QString id;
  int row = 0, col = 0;
  QPointF centre_mm;  // the field centre on the sample
  QSizeF size_mm;     // the field's width and height on the sample
  MosaicTileState state = MosaicTileState::Planned;
  QRectF rect_mm() const {
    return {centre_mm.x() - size_mm.width() / 2, centre_mm.y() - size_mm.height() / 2, size_mm.width(), size_mm.height()};
  }
};

class MosaicView : public QWidget {
  Q_OBJECT
public:
  enum class Tool { Select, Rectangle, Polygon };

  explicit MosaicView(QWidget* parent = nullptr);

  // The stage travel (the field centres it can reach), in mm. An empty rectangle: none drawn.
  void setTravel(const QRectF& travel_mm);
  QRectF travel() const { return travel_; }
  // An overview image shown under the plan, covering `extent_mm` (its top edge at the larger y).
  void setOverview(const QImage& image, const QRectF& extent_mm);
  void clearOverview();
  bool hasOverview() const { return !overview_.isNull(); }
  QRectF overviewExtent() const { return overview_extent_; }

  void setTiles(const QVector<MosaicViewTile>& tiles);  // in visiting order
  const QVector<MosaicViewTile>& tiles() const { return tiles_; }
  void clearTiles();
  // False when no tile has that id.
  bool setTileState(const QString& id, MosaicTileState state);
  int tileCount(MosaicTileState state) const;
  // The tile whose rectangle holds the point (mm), -1 for none (the last drawn wins in overlaps:
  // the one whose centre is nearest).
  int tileAt_mm(const QPointF& p_mm) const;
  void setShowOrder(bool on);

  // The region (mm). A rectangle is kept as its four corners with isRectangle() true.
  void setRegion(const QPolygonF& polygon_mm, bool rectangle);
  void setRegionRect(const QRectF& rect_mm);
  void clearRegion();
  QPolygonF region() const { return region_; }
  bool isRectangle() const { return region_is_rect_; }
  bool hasRegion() const { return region_.size() >= 3; }
  // Vertices of a polygon being drawn (not yet closed).
  QPolygonF pendingPolygon() const { return pending_; }

  void setTool(Tool t);
  Tool tool() const { return tool_; }

  // Zoom (1 = everything fits), about the view's centre.
  void setZoom(double factor);
  double zoom() const;
  void fitAll();
  // The conversion between widget pixels and mm (with the current zoom and pan).
  QPointF toWidget(const QPointF& mm) const;
  QPointF toMm(const QPointF& widget) const;
  double pixelsPerMm() const;

  QString selectedTile() const;
  void selectTile(const QString& id);

  QSize sizeHint() const override { return {480, 400}; }
  QSize minimumSizeHint() const override { return {160, 120}; }

signals:
  // A rectangle or polygon was drawn (mm).
  void regionDrawn(const QPolygonF& polygon_mm, bool rectangle);
  void tileClicked(const QString& id);
  void tileActivated(const QString& id);  // double-clicked
  void zoomChanged(double factor);

protected:
  void paintEvent(QPaintEvent* e) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void mouseDoubleClickEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;
  void keyPressEvent(QKeyEvent* e) override;
  bool event(QEvent* e) override;

private:
  QRectF contentBounds() const;  // mm: travel, overview, tiles and region
  void closePolygon();
  double fitScale() const;         // px per mm with everything in view

  QRectF travel_;
  QImage overview_;
  QRectF overview_extent_;
  QVector<MosaicViewTile> tiles_;
  QPolygonF region_;
  bool region_is_rect_ = false;
  QPolygonF pending_;
  QPointF hover_mm_;
  bool hover_valid_ = false;
  Tool tool_ = Tool::Select;
  bool show_order_ = true;
  // auto_fit_: the view follows contentBounds() (until the user zooms or pans); else scale_ and
  // centre_mm_ hold the user's view.
  bool auto_fit_ = true;
  double scale_ = 1.0;  // px per mm
  QPointF centre_mm_;
  int selected_ = -1;
  // drags
  bool dragging_rect_ = false;
  QPointF drag_start_mm_, drag_now_mm_;
  bool panning_ = false;
  QPointF pan_last_;
  bool pan_moved_ = false;
};

}  // namespace md::widgets
