#include "widgets/mosaicview/mosaic_view.hpp"

#include <QHelpEvent>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QToolTip>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <limits>

namespace md::widgets {

namespace {
constexpr double kMinDragPx = 3.0;    // a smaller rectangle is a click, not a region
constexpr double kCloseRadiusPx = 8;  // a click this near the first vertex closes a polygon
constexpr double kMaxZoom = 400.0;
constexpr double kMinZoom = 0.05;
}  // namespace

QColor mosaicStateColour(MosaicTileState s) {
  switch (s) {
    case MosaicTileState::Planned: return {176, 190, 208};
    case MosaicTileState::Partial: return {255, 193, 7};
    case MosaicTileState::Failed: return {219, 68, 55};
    case MosaicTileState::Captured: return {66, 133, 244};
    case MosaicTileState::Fitted: return {52, 168, 83};
    case MosaicTileState::Missing: return {156, 39, 176};
    case MosaicTileState::Invalid: return {121, 85, 72};
  }
  return {128, 128, 128};
}

QString mosaicStateName(MosaicTileState s) {
  switch (s) {
    case MosaicTileState::Planned: return MosaicView::tr("planned");
    case MosaicTileState::Partial: return MosaicView::tr("partial");
    case MosaicTileState::Failed: return MosaicView::tr("failed");
    case MosaicTileState::Captured: return MosaicView::tr("captured");
    case MosaicTileState::Fitted: return MosaicView::tr("fitted");
    case MosaicTileState::Missing: return MosaicView::tr("missing");
    case MosaicTileState::Invalid: return MosaicView::tr("invalid");
  }
  return {};
}

MosaicView::MosaicView(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("mosaicView"));
  setMouseTracking(true);
  setFocusPolicy(Qt::StrongFocus);
  setAutoFillBackground(false);
}

// ---------------- content ----------------

void MosaicView::setTravel(const QRectF& travel_mm) {
  travel_ = travel_mm.normalized();
  update();
}

void MosaicView::setOverview(const QImage& image, const QRectF& extent_mm) {
  overview_ = image;
  overview_extent_ = extent_mm.normalized();
  update();
}

void MosaicView::clearOverview() {
  overview_ = {};
  overview_extent_ = {};
  update();
}

void MosaicView::setTiles(const QVector<MosaicViewTile>& tiles) {
  const QString sel = selectedTile();
  tiles_ = tiles;
  selected_ = -1;
  selectTile(sel);
  update();
}

void MosaicView::clearTiles() {
  tiles_.clear();
  selected_ = -1;
  update();
}

bool MosaicView::setTileState(const QString& id, MosaicTileState state) {
  for (MosaicViewTile& t : tiles_)
    if (t.id == id) {
      if (t.state != state) {
        t.state = state;
        update();
      }
      return true;
    }
  return false;
}

int MosaicView::tileCount(MosaicTileState state) const {
  return int(std::count_if(tiles_.begin(), tiles_.end(), [state](const MosaicViewTile& t) { return t.state == state; }));
}

int MosaicView::tileAt_mm(const QPointF& p) const {
  int best = -1;
  double bestD = std::numeric_limits<double>::infinity();
  for (int i = 0; i < tiles_.size(); ++i) {
    if (!tiles_[i].rect_mm().contains(p)) continue;
    const QPointF d = p - tiles_[i].centre_mm;
    const double dd = d.x() * d.x() + d.y() * d.y();
    if (dd < bestD) {
      bestD = dd;
      best = i;
    }
  }
  return best;
}

void MosaicView::setShowOrder(bool on) {
  show_order_ = on;
  update();
}

void MosaicView::setRegion(const QPolygonF& polygon_mm, bool rectangle) {
  region_ = polygon_mm;
  if (region_.size() > 1 && region_.isClosed()) region_.removeLast();
  region_is_rect_ = rectangle;
  pending_.clear();
  update();
}

void MosaicView::setRegionRect(const QRectF& rect_mm) {
  const QRectF r = rect_mm.normalized();
  setRegion(QPolygonF({r.topLeft(), r.topRight(), r.bottomRight(), r.bottomLeft()}), true);
}

void MosaicView::clearRegion() {
  region_.clear();
  region_is_rect_ = false;
  pending_.clear();
  update();
}

void MosaicView::setTool(Tool t) {
  tool_ = t;
  pending_.clear();
  dragging_rect_ = false;
  setCursor(t == Tool::Select ? Qt::ArrowCursor : Qt::CrossCursor);
  update();
}

QString MosaicView::selectedTile() const { return selected_ >= 0 && selected_ < tiles_.size() ? tiles_[selected_].id : QString(); }

void MosaicView::selectTile(const QString& id) {
  selected_ = -1;
  for (int i = 0; i < tiles_.size(); ++i)
    if (!id.isEmpty() && tiles_[i].id == id) selected_ = i;
  update();
}

// ---------------- geometry ----------------

QRectF MosaicView::contentBounds() const {
  QRectF b;
  auto add = [&b](const QRectF& r) {
    if (r.width() <= 0 && r.height() <= 0) return;
    b = b.isNull() ? r : b.united(r);
  };
  add(travel_);
  if (!overview_.isNull()) add(overview_extent_);
  for (const MosaicViewTile& t : tiles_) add(t.rect_mm());
  if (region_.size() >= 2) add(region_.boundingRect());
  if (b.isNull() || b.width() <= 0 || b.height() <= 0) {
    const QPointF c = b.isNull() ? QPointF(0, 0) : b.center();
    b = QRectF(c.x() - 1, c.y() - 1, 2, 2);
  }
  return b;
}

double MosaicView::fitScale() const {
  const QRectF b = contentBounds();
  const double w = std::max(1, width() - 16), h = std::max(1, height() - 16);
  return std::max(1e-6, std::min(w / b.width(), h / b.height()));
}

double MosaicView::pixelsPerMm() const { return auto_fit_ ? fitScale() : scale_; }

double MosaicView::zoom() const { return pixelsPerMm() / fitScale(); }

QPointF MosaicView::toWidget(const QPointF& mm) const {
  const double s = pixelsPerMm();
  const QPointF c = auto_fit_ ? contentBounds().center() : centre_mm_;
  return {width() / 2.0 + (mm.x() - c.x()) * s, height() / 2.0 - (mm.y() - c.y()) * s};
}

QPointF MosaicView::toMm(const QPointF& w) const {
  const double s = pixelsPerMm();
  const QPointF c = auto_fit_ ? contentBounds().center() : centre_mm_;
  return {c.x() + (w.x() - width() / 2.0) / s, c.y() - (w.y() - height() / 2.0) / s};
}

void MosaicView::setZoom(double factor) {
  factor = std::clamp(factor, kMinZoom, kMaxZoom);
  if (auto_fit_) centre_mm_ = contentBounds().center();
  auto_fit_ = false;
  scale_ = fitScale() * factor;
  update();
  emit zoomChanged(zoom());
}

void MosaicView::fitAll() {
  auto_fit_ = true;
  update();
  emit zoomChanged(1.0);
}

// ---------------- painting ----------------

void MosaicView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(72, 76, 82));
  p.setRenderHint(QPainter::Antialiasing, false);
  auto rectOf = [this](const QRectF& mm) {
    return QRectF(toWidget(QPointF(mm.left(), mm.bottom())), toWidget(QPointF(mm.right(), mm.top()))).normalized();
  };

  if (!travel_.isEmpty()) {
    const QRectF r = rectOf(travel_);
    p.fillRect(r, QColor(236, 238, 240));
    p.setPen(QPen(QColor(40, 40, 40), 1, Qt::DashLine));
    p.drawRect(r);
    p.setPen(QColor(90, 90, 90));
    p.drawText(r.adjusted(4, 2, -4, -2), Qt::AlignLeft | Qt::AlignBottom, tr("stage travel"));
  }
  if (!overview_.isNull()) p.drawImage(rectOf(overview_extent_), overview_);

  // tiles: every fill first, then the outlines (overlaps stay visible)
  const double s = pixelsPerMm();
  const int alpha = overview_.isNull() ? 255 : 140;
  for (const MosaicViewTile& t : tiles_) {
    QColor c = mosaicStateColour(t.state);
    c.setAlpha(alpha);
    p.fillRect(rectOf(t.rect_mm()), c);
  }
  p.setPen(QPen(QColor(30, 30, 30, 200), 1));
  p.setBrush(Qt::NoBrush);
  for (const MosaicViewTile& t : tiles_) p.drawRect(rectOf(t.rect_mm()));
  // a missing or unreadable tile is a marked hole: a dashed inner border
  p.setPen(QPen(QColor(0, 0, 0), 1, Qt::DashLine));
  for (const MosaicViewTile& t : tiles_)
    if (t.state == MosaicTileState::Missing || t.state == MosaicTileState::Invalid) {
      const QRectF r = rectOf(t.rect_mm());
      if (r.width() > 10 && r.height() > 10) p.drawRect(r.adjusted(3, 3, -3, -3));
    }
  if (show_order_ && tiles_.size() > 1) {
    QPolygonF line;
    for (const MosaicViewTile& t : tiles_) line << toWidget(t.centre_mm);
    p.setRenderHint(QPainter::Antialiasing, true);
    p.setPen(QPen(QColor(20, 20, 20, 110), 1));
    p.drawPolyline(line);
    p.setRenderHint(QPainter::Antialiasing, false);
  }
  // ids in the top-left corner of tiles wide enough (the centre keeps the state's colour)
  if (!tiles_.isEmpty() && tiles_.front().size_mm.width() * s > 46) {
    QFont f = font();
    f.setPointSizeF(std::max(6.0, f.pointSizeF() * 0.8));
    p.setFont(f);
    p.setPen(QColor(10, 10, 10));
    for (const MosaicViewTile& t : tiles_) {
      const QRectF r = rectOf(t.rect_mm());
      p.drawText(r.adjusted(3, 1, -2, -2), Qt::AlignLeft | Qt::AlignTop, t.id);
    }
  }
  if (selected_ >= 0 && selected_ < tiles_.size()) {
    p.setPen(QPen(QColor(255, 255, 255), 3));
    p.drawRect(rectOf(tiles_[selected_].rect_mm()));
    p.setPen(QPen(QColor(0, 0, 0), 1));
    p.drawRect(rectOf(tiles_[selected_].rect_mm()).adjusted(-2, -2, 2, 2));
  }

  p.setRenderHint(QPainter::Antialiasing, true);
  if (region_.size() >= 3) {
    QPolygonF w;
    for (const QPointF& q : region_) w << toWidget(q);
    p.setPen(QPen(QColor(0, 90, 200), 2));
    p.setBrush(Qt::NoBrush);
    p.drawPolygon(w);
  }
  if (!pending_.isEmpty()) {
    QPolygonF w;
    for (const QPointF& q : pending_) w << toWidget(q);
    if (hover_valid_) w << toWidget(hover_mm_);
    p.setPen(QPen(QColor(0, 90, 200), 1.5, Qt::DashLine));
    p.drawPolyline(w);
    p.setBrush(QColor(0, 90, 200));
    for (const QPointF& q : pending_) p.drawEllipse(toWidget(q), 3, 3);
    p.setBrush(Qt::NoBrush);
  }
  if (dragging_rect_) {
    p.setPen(QPen(QColor(0, 90, 200), 1.5, Qt::DashLine));
    p.drawRect(QRectF(toWidget(drag_start_mm_), toWidget(drag_now_mm_)).normalized());
  }
  // the cursor's position in mm
  if (hover_valid_) {
    p.setPen(QColor(230, 230, 230));
    p.drawText(rect().adjusted(6, 4, -6, -4), Qt::AlignRight | Qt::AlignTop,
               tr("x %1 mm, y %2 mm").arg(hover_mm_.x(), 0, 'f', 3).arg(hover_mm_.y(), 0, 'f', 3));
  }
}

// ---------------- interaction ----------------

void MosaicView::closePolygon() {
  if (pending_.size() < 3) return;
  region_ = pending_;
  region_is_rect_ = false;
  pending_.clear();
  update();
  emit regionDrawn(region_, false);
}

void MosaicView::mousePressEvent(QMouseEvent* e) {
  const QPointF mm = toMm(e->position());
  if (e->button() == Qt::MiddleButton || (e->button() == Qt::LeftButton && tool_ == Tool::Select)) {
    panning_ = true;
    pan_moved_ = false;
    pan_last_ = e->position();
    return;
  }
  if (e->button() == Qt::RightButton && tool_ == Tool::Polygon) {
    closePolygon();
    return;
  }
  if (e->button() != Qt::LeftButton) return;
  if (tool_ == Tool::Rectangle) {
    dragging_rect_ = true;
    drag_start_mm_ = drag_now_mm_ = mm;
  } else if (tool_ == Tool::Polygon) {
    if (pending_.size() >= 3) {
      const QPointF d = toWidget(pending_.front()) - e->position();
      if (std::hypot(d.x(), d.y()) <= kCloseRadiusPx) {
        closePolygon();
        return;
      }
    }
    // a press on the last vertex adds nothing (the second press of a double-click)
    if (!pending_.isEmpty()) {
      const QPointF d = toWidget(pending_.back()) - e->position();
      if (std::hypot(d.x(), d.y()) <= kMinDragPx) return;
    }
    pending_ << mm;
    update();
  }
}

void MosaicView::mouseMoveEvent(QMouseEvent* e) {
  hover_mm_ = toMm(e->position());
  hover_valid_ = true;
  if (panning_) {
    const QPointF d = e->position() - pan_last_;
    if (std::abs(d.x()) + std::abs(d.y()) > 0) {
      if (auto_fit_) {
        centre_mm_ = contentBounds().center();
        scale_ = fitScale();
        auto_fit_ = false;
      }
      centre_mm_ -= QPointF(d.x() / scale_, -d.y() / scale_);
      pan_last_ = e->position();
      pan_moved_ = true;
    }
  }
  if (dragging_rect_) drag_now_mm_ = hover_mm_;
  update();
}

void MosaicView::mouseReleaseEvent(QMouseEvent* e) {
  if (panning_ && (e->button() == Qt::MiddleButton || e->button() == Qt::LeftButton)) {
    panning_ = false;
    if (!pan_moved_ && e->button() == Qt::LeftButton) {
      selected_ = tileAt_mm(toMm(e->position()));
      update();
      if (selected_ >= 0) emit tileClicked(tiles_[selected_].id);
    }
    return;
  }
  if (dragging_rect_ && e->button() == Qt::LeftButton) {
    dragging_rect_ = false;
    drag_now_mm_ = toMm(e->position());
    const QRectF w = QRectF(toWidget(drag_start_mm_), toWidget(drag_now_mm_)).normalized();
    update();
    if (w.width() < kMinDragPx || w.height() < kMinDragPx) return;
    setRegionRect(QRectF(drag_start_mm_, drag_now_mm_));
    emit regionDrawn(region_, true);
  }
}

void MosaicView::mouseDoubleClickEvent(QMouseEvent* e) {
  if (e->button() != Qt::LeftButton) return;
  if (tool_ == Tool::Polygon) {
    closePolygon();  // the double-click's first press added the last vertex
    return;
  }
  if (tool_ == Tool::Select) {
    const int i = tileAt_mm(toMm(e->position()));
    if (i < 0) return;
    selected_ = i;
    update();
    emit tileActivated(tiles_[i].id);
  }
}

void MosaicView::wheelEvent(QWheelEvent* e) {
  const double steps = e->angleDelta().y() / 120.0;
  if (steps == 0) return;
  const QPointF at = e->position();
  const QPointF before = toMm(at);
  const double s0 = pixelsPerMm();
  const double fit = fitScale();
  const double s1 = std::clamp(s0 * std::pow(1.25, steps), fit * kMinZoom, fit * kMaxZoom);
  auto_fit_ = false;
  scale_ = s1;
  // keep the point under the cursor where it is
  centre_mm_ = QPointF(before.x() - (at.x() - width() / 2.0) / s1, before.y() + (at.y() - height() / 2.0) / s1);
  update();
  emit zoomChanged(zoom());
  e->accept();
}

void MosaicView::keyPressEvent(QKeyEvent* e) {
  switch (e->key()) {
    case Qt::Key_Return:
    case Qt::Key_Enter: closePolygon(); return;
    case Qt::Key_Escape:
      pending_.clear();
      dragging_rect_ = false;
      update();
      return;
    case Qt::Key_Plus: setZoom(zoom() * 1.25); return;
    case Qt::Key_Minus: setZoom(zoom() / 1.25); return;
    case Qt::Key_0: fitAll(); return;
    default: QWidget::keyPressEvent(e);
  }
}

bool MosaicView::event(QEvent* e) {
  if (e->type() == QEvent::ToolTip) {
    auto* h = static_cast<QHelpEvent*>(e);
    const int i = tileAt_mm(toMm(h->pos()));
    if (i >= 0) {
      const MosaicViewTile& t = tiles_[i];
      QToolTip::showText(h->globalPos(), tr("%1 (row %2, column %3): %4\nx %5 mm, y %6 mm")
                                             .arg(t.id)
                                             .arg(t.row)
                                             .arg(t.col)
                                             .arg(mosaicStateName(t.state))
                                             .arg(t.centre_mm.x(), 0, 'f', 3)
                                             .arg(t.centre_mm.y(), 0, 'f', 3),
                         this);
    } else {
      QToolTip::hideText();
    }
    return true;
  }
  if (e->type() == QEvent::Leave) {
    hover_valid_ = false;
    update();
  }
  return QWidget::event(e);
}

}  // namespace md::widgets
