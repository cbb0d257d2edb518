#include "widgets/fitview/chart_view.hpp"

#include <cmath>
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

void ChartView::rescale() {
  chart_->RecalculateBounds();
  requestRender();
}

}  // namespace md::widgets
