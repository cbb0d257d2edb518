#include "app/studio/calibration_overlay.hpp"

#include <QPaintEvent>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>

#include "widgets/imageview/image_view.hpp"

namespace md::studio {

CalibrationOverlay::CalibrationOverlay(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("calibrationOverlay"));
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void CalibrationOverlay::setImage(const cv::Mat& linear) {
  if (linear.empty()) {
    image_ = QImage();
  } else {
    md::widgets::ImageDisplayOptions o;
    o.exposure_ev = md::widgets::autoExposure_ev(linear);
    image_ = md::widgets::toDisplayImage(linear, o).copy();
  }
  update();
}

void CalibrationOverlay::clearShapes() {
  shapes_.clear();
  caption_.clear();
  update();
}

void CalibrationOverlay::addCircle(QPointF centre, double radius_px, QColor color, const QString& label) {
  shapes_.push_back({Shape::Kind::Circle, centre, QPointF(radius_px, 0), color, label});
  update();
}
void CalibrationOverlay::addPoint(QPointF p, QColor color, const QString& label) {
  shapes_.push_back({Shape::Kind::Point, p, {}, color, label});
  update();
}
void CalibrationOverlay::addRect(QRectF r, QColor color, const QString& label) {
  shapes_.push_back({Shape::Kind::Rect, r.topLeft(), QPointF(r.width(), r.height()), color, label});
  update();
}
void CalibrationOverlay::addLine(QPointF a, QPointF b, QColor color, const QString& label) {
  shapes_.push_back({Shape::Kind::Line, a, b, color, label});
  update();
}
void CalibrationOverlay::setCaption(const QString& text) {
  caption_ = text;
  update();
}

int CalibrationOverlay::shapeCount(Shape::Kind kind) const {
  return int(std::count_if(shapes_.begin(), shapes_.end(), [kind](const Shape& s) { return s.kind == kind; }));
}

void CalibrationOverlay::paintShapes(QPainter& p, double scale, QPointF offset) const {
  p.setRenderHint(QPainter::Antialiasing);
  // image pixel (col, row) has its centre at (col + 0.5, row + 0.5) in the drawn image
  auto map = [&](QPointF q) { return offset + (q + QPointF(0.5, 0.5)) * scale; };
  QFont f = p.font();
  f.setPixelSize(std::clamp(int(scale * 4), 9, 13));
  p.setFont(f);
  for (const Shape& s : shapes_) {
    QPen pen(s.color, s.kind == Shape::Kind::Point ? 1.5 : 1.5);
    p.setPen(pen);
    p.setBrush(Qt::NoBrush);
    QPointF label_at;
    switch (s.kind) {
      case Shape::Kind::Circle: {
        const double r = s.b.x() * scale;
        const QPointF c = map(s.a);
        p.drawEllipse(c, r, r);
        p.drawLine(c - QPointF(4, 0), c + QPointF(4, 0));
        p.drawLine(c - QPointF(0, 4), c + QPointF(0, 4));
        label_at = c + QPointF(r * 0.72, -r * 0.72);
        break;
      }
      case Shape::Kind::Point: {
        const QPointF c = map(s.a);
        p.drawLine(c - QPointF(3, 3), c + QPointF(3, 3));
        p.drawLine(c - QPointF(3, -3), c + QPointF(3, -3));
        label_at = c + QPointF(4, -4);
        break;
      }
      case Shape::Kind::Rect: {
        // a rectangle of whole pixels: from the top left pixel's corner to the far corner
        const QRectF r(offset + s.a * scale, QSizeF(s.b.x() * scale, s.b.y() * scale));
        p.drawRect(r);
        label_at = r.topLeft() + QPointF(2, f.pixelSize() + 1);
        break;
      }
      case Shape::Kind::Line: {
        p.drawLine(map(s.a), map(s.b));
        label_at = map(s.b) + QPointF(4, 0);
        break;
      }
    }
    if (!s.label.isEmpty()) {
      // dark outline under the text, readable on any image
      QPainterPath path;
      path.addText(label_at, f, s.label);
      p.setPen(QPen(QColor(0, 0, 0, 200), 2.5));
      p.drawPath(path);
      p.fillPath(path, s.color);
    }
  }
  if (!caption_.isEmpty()) {
    QFont cf = p.font();
    cf.setPixelSize(12);
    QPainterPath path;
    path.addText(offset + QPointF(6, image_.height() * scale - 8), cf, caption_);  // bottom left
    p.setPen(QPen(QColor(0, 0, 0, 220), 3));
    p.drawPath(path);
    p.fillPath(path, Qt::white);
  }
}

QImage CalibrationOverlay::render(double scale) const {
  if (image_.isNull() || !(scale > 0)) return {};
  const QSize sz(std::max(1, int(std::lround(image_.width() * scale))), std::max(1, int(std::lround(image_.height() * scale))));
  QImage out(sz, QImage::Format_RGB32);
  QPainter p(&out);
  p.drawImage(QRectF(QPointF(0, 0), QSizeF(sz)), image_);
  paintShapes(p, scale, {});
  return out;
}

void CalibrationOverlay::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(24, 24, 24));
  if (image_.isNull()) {
    p.setPen(QColor(170, 170, 170));
    p.drawText(rect(), Qt::AlignCenter | Qt::TextWordWrap, tr("No capture yet"));
    return;
  }
  const double scale = std::min(double(width()) / image_.width(), double(height()) / image_.height());
  const QSizeF sz(image_.width() * scale, image_.height() * scale);
  const QPointF off((width() - sz.width()) / 2, (height() - sz.height()) / 2);
  p.setRenderHint(QPainter::SmoothPixmapTransform, scale < 1.0);
  p.drawImage(QRectF(off, sz), image_);
  paintShapes(p, scale, off);
}

}  // namespace md::studio
