#pragma once
// CalibrationOverlay: a calibration capture's image with what the calibration found drawn over it
// (the calibration wizard's pages): the ball's outline and the LEDs' highlights (lights, stray),
// the chart's patches with their ΔE00 (colour), the edge's region (resolution). The image is a
// linear HDR image (CV_32FC3, RGB) shown as widgets/imageview shows it (auto exposure, sRGB curve);
// the shapes are in image pixels (pixel indices: the centre of pixel (col, row) is (col, row)) and
// drawn with QPainter, scaled with the image to the widget, the aspect ratio kept.
#include <QColor>
#include <QImage>
#include <QPointF>
#include <QRectF>
#include <QString>
#include <QVector>
#include <QWidget>
#include <opencv2/core.hpp>

namespace md::studio {

class CalibrationOverlay : public QWidget {
  Q_OBJECT
public:
  struct Shape {
    enum class Kind { Circle, Point, Rect, Line } kind = Kind::Point;
    QPointF a, b;      // Circle: centre, (radius, 0); Point: position; Rect: top left, size; Line: ends
    QColor color = Qt::green;
    QString label;     // drawn beside the shape (patch numbers, ΔE00)
  };

  explicit CalibrationOverlay(QWidget* parent = nullptr);

  // Shows `linear` (copied; converted once, auto-exposed). An empty image clears the view.
  void setImage(const cv::Mat& linear);
  void clearShapes();
  void addCircle(QPointF centre, double radius_px, QColor color, const QString& label = {});
  void addPoint(QPointF p, QColor color, const QString& label = {});
  void addRect(QRectF r, QColor color, const QString& label = {});
  void addLine(QPointF a, QPointF b, QColor color, const QString& label = {});
  void setCaption(const QString& text);  // one line in the top left corner

  bool hasImage() const { return !image_.isNull(); }
  QSize imageSize() const { return image_.size(); }
  const QVector<Shape>& shapes() const { return shapes_; }
  int shapeCount(Shape::Kind kind) const;
  // The image at `scale` screen pixels per image pixel with the shapes drawn (what the widget
  // paints, without the widget's letterbox); a null image before setImage.
  QImage render(double scale) const;

  QSize sizeHint() const override { return {320, 320}; }
  QSize minimumSizeHint() const override { return {120, 120}; }

protected:
  void paintEvent(QPaintEvent* e) override;

private:
  void paintShapes(QPainter& p, double scale, QPointF offset) const;
  QImage image_;
  QVector<Shape> shapes_;
  QString caption_;
};

}  // namespace md::studio
