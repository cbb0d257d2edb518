#pragma once
// ChartView: one VTK 2-D chart (vtkChartXY) in our Qt6 VtkView adaptor. The chart sits in a
// vtkContextActor on the view's renderer, and a vtkContextInteractorStyle gives it the mouse (pan
// with the left button, zoom with the wheel, as VTK's charts do). Series are plain vectors: lines
// or points with a colour and a legend label.
#include <QColor>
#include <QString>
#include <vector>
#include <vtkNew.h>

#include "widgets/vtkview/vtk_view.hpp"

class vtkChartXY;
class vtkContextActor;
class vtkContextInteractorStyle;

namespace md::widgets {

class ChartView : public VtkView {
  Q_OBJECT
public:
  explicit ChartView(QWidget* parent = nullptr);
  ~ChartView() override;

  enum class Style { Line, Points };
  // Adds a series (x and y of one length; non-finite pairs and, on a log axis, y <= 0 are dropped).
  void addSeries(const std::vector<double>& x, const std::vector<double>& y, const QColor& color, const QString& label,
                 Style style = Style::Line);
  void clearSeries();
  int seriesCount() const;
  // Points (after dropping) in series i.
  int seriesPoints(int i) const;
  QString seriesLabel(int i) const;

  void setAxisTitles(const QString& x, const QString& y);
  void setLogY(bool on);
  bool logY() const { return logY_; }
  void setTitle(const QString& title);
  void setLegendVisible(bool on);
  // Rescales the axes to the data, with room above the highest point for the legend.
  void rescale();
  // Integer ticks lo..hi on the x axis, with half a step of room on either side (iterations, K).
  void setIntegerX(int lo, int hi);

  vtkChartXY* chart() const;

  QSize sizeHint() const override { return {420, 260}; }

private:
  vtkNew<vtkChartXY> chart_;
  vtkNew<vtkContextActor> actor_;
  vtkNew<vtkContextInteractorStyle> style_;
  bool logY_ = false;
  std::vector<int> counts_;
  double yMin_ = 0, yMax_ = 0;  // over the series' kept points (yMin_ > yMax_: none)
  std::vector<QString> labels_;
};

}  // namespace md::widgets
