#include "widgets/fitview/chart_view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextActor.h>
#include <vtkContextInteractorStyle.h>
#include <vtkContextScene.h>
#include <vtkDoubleArray.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include "core/util/error.hpp"

namespace md::widgets {

ChartView::ChartView(QWidget* parent) : VtkView(parent) {
  setObjectName(QStringLiteral("chartView"));
  renderer()->SetBackground(1.0, 1.0, 1.0);
  actor_->GetScene()->AddItem(chart_);
  renderer()->AddActor(actor_);
  style_->SetScene(actor_->GetScene());
  interactor()->SetInteractorStyle(style_);
  yMin_ = std::numeric_limits<double>::infinity();
  yMax_ = -std::numeric_limits<double>::infinity();
  chart_->SetShowLegend(true);
  chart_->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
  chart_->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
}

ChartView::~ChartView() = default;

vtkChartXY* ChartView::chart() const { return chart_.Get(); }

void ChartView::addSeries(const std::vector<double>& x, const std::vector<double>& y, const QColor& color,
                          const QString& label, Style style) {
  if (x.size() != y.size()) throw InputError("chart", label.toStdString(), "x and y differ in length");
  vtkNew<vtkTable> table;
  vtkNew<vtkDoubleArray> ax, ay;
  ax->SetName("x");
  const QByteArray name = label.toUtf8();
  ay->SetName(name.constData());
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || (logY_ && y[i] <= 0)) continue;
    ax->InsertNextValue(x[i]);
    ay->InsertNextValue(y[i]);
    yMin_ = std::min(yMin_, y[i]);
    yMax_ = std::max(yMax_, y[i]);
  }
  table->AddColumn(ax);
  table->AddColumn(ay);
  vtkPlot* plot = chart_->AddPlot(style == Style::Line ? vtkChart::LINE : vtkChart::POINTS);
  plot->SetInputData(table, 0, 1);
  plot->SetColor(static_cast<unsigned char>(color.red()), static_cast<unsigned char>(color.green()),
                 static_cast<unsigned char>(color.blue()), 255);
  plot->SetWidth(style == Style::Line ? 2.0f : 1.0f);
  plot->SetLabel(name.constData());
  if (style == Style::Points)
    if (auto* pts = vtkPlotPoints::SafeDownCast(plot)) pts->SetMarkerStyle(vtkPlotPoints::CIRCLE);
  counts_.push_back(static_cast<int>(ax->GetNumberOfTuples()));
  labels_.push_back(label);
  rescale();
}

void ChartView::clearSeries() {
  chart_->ClearPlots();
  yMin_ = std::numeric_limits<double>::infinity();
  yMax_ = -std::numeric_limits<double>::infinity();
  vtkAxis* x = chart_->GetAxis(vtkAxis::BOTTOM);
  x->SetCustomTickPositions(nullptr);
  x->SetBehavior(vtkAxis::AUTO);
  counts_.clear();
  labels_.clear();
  requestRender();
}

int ChartView::seriesCount() const { return static_cast<int>(counts_.size()); }
int ChartView::seriesPoints(int i) const { return counts_.at(static_cast<size_t>(i)); }
QString ChartView::seriesLabel(int i) const { return labels_.at(static_cast<size_t>(i)); }

void ChartView::setAxisTitles(const QString& x, const QString& y) {
  chart_->GetAxis(vtkAxis::BOTTOM)->SetTitle(x.toUtf8().constData());
  chart_->GetAxis(vtkAxis::LEFT)->SetTitle(y.toUtf8().constData());
  requestRender();
}

void ChartView::setLogY(bool on) {
  logY_ = on;
  chart_->GetAxis(vtkAxis::LEFT)->SetLogScale(on);
  rescale();
}

void ChartView::setTitle(const QString& title) {
  chart_->SetTitle(title.toUtf8().constData());
  requestRender();
}

void ChartView::setLegendVisible(bool on) {
  chart_->SetShowLegend(on);
  requestRender();
}

void ChartView::setIntegerX(int lo, int hi) {
  vtkAxis* x = chart_->GetAxis(vtkAxis::BOTTOM);
  vtkNew<vtkDoubleArray> ticks;
  for (int i = lo; i <= hi; ++i) ticks->InsertNextValue(i);
  x->SetCustomTickPositions(ticks);
  x->SetBehavior(vtkAxis::FIXED);
  x->SetRange(lo - 0.5, hi + 0.5);
  requestRender();
}

void ChartView::rescale() {
  chart_->RecalculateBounds();
  vtkAxis* y = chart_->GetAxis(vtkAxis::LEFT);
  if (yMin_ <= yMax_) {
    // the legend sits in the top right corner: a third more room above the data keeps it clear
    double lo = yMin_, hi = yMax_;
    if (logY_) {
      // at most eight decades below the highest point: a log axis over hundreds of decades (an
      // NDF's tail of 1e-250) makes VTK label every decade and exhausts the memory
      hi = std::max(hi, 1e-300);
      lo = std::clamp(lo, hi * 1e-8, hi);
      const double span = std::log10(hi / lo) + 1.0;
      lo /= std::pow(10.0, 0.05 * span);
      hi *= std::pow(10.0, 0.45 * span);
    } else {
      const double span = hi > lo ? hi - lo : std::max(std::abs(hi), 1.0);
      lo = lo >= 0 && lo - 0.05 * span < 0 ? 0.0 : lo - 0.05 * span;
      hi += 0.4 * span;
    }
    y->SetBehavior(vtkAxis::FIXED);
    y->SetUnscaledRange(lo, hi);  // data units (SetRange takes log10 values on a log axis)
  } else {
    y->SetBehavior(vtkAxis::AUTO);
  }
  requestRender();
}

}  // namespace md::widgets
