#pragma once
// The basis BRDF views, from a fit's bases (core/svbrdf/model.hpp):
//  - BasisLobeView: a VTK polar surface of one basis' BRDF for a chosen incident direction (radius
//    along each outgoing direction proportional to the BRDF, normalised to the lobe's peak; colour
//    log10 of the BRDF in 1/sr with a scalar bar), the light's direction and the normal drawn;
//  - ThetaHThetaDImage: the BRDF over theta_h (across) and theta_d (down), phi_d = 90 degrees,
//    in log10 false colour;
//  - BrdfColumn: one basis (chosen from the fit) with its lobe, the 135 degree slice of the
//    paper's Fig. 10 (a ChartView, log y where it spans more than a decade) and its theta_h - theta_d image;
//  - BrdfPanel: two columns side by side and the incident direction (theta, phi) they share.
#include <QImage>
#include <QWidget>
#include <vector>
#include <vtkSmartPointer.h>

#include "core/svbrdf/model.hpp"
#include "widgets/brdfview/brdf_plots.hpp"
#include "widgets/vtkview/vtk_view.hpp"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class vtkActor;
class vtkLookupTable;
class vtkPolyData;
class vtkScalarBarActor;
class vtkTextActor;

namespace md::widgets {

class ChartView;

class BasisLobeView : public VtkView {
  Q_OBJECT
public:
  explicit BasisLobeView(QWidget* parent = nullptr);
  ~BasisLobeView() override;

  void setBasis(const svbrdf::Basis& b);
  // The light's direction: theta from the normal, phi from +x, degrees (theta in [0, 89]).
  void setIncident(double theta_deg, double phi_deg);
  Eigen::Vector3d incident() const { return brdfplot::direction(thetaI_, phiI_); }
  const brdfplot::Lobe& lobe() const { return lobe_; }
  // The lobe's colour for a BRDF value (for tests and legends).
  QColor colourForValue(double brdf) const;

private:
  void rebuild();
  svbrdf::Basis basis_;
  bool hasBasis_ = false;
  double thetaI_ = 45, phiI_ = 180;
  brdfplot::Lobe lobe_;
  vtkSmartPointer<vtkActor> surface_, lightRay_, normalAxis_;
  vtkSmartPointer<vtkLookupTable> lut_;
  vtkSmartPointer<vtkScalarBarActor> bar_;
  vtkSmartPointer<vtkTextActor> caption_;
};

class ThetaHThetaDImage : public QWidget {
  Q_OBJECT
public:
  explicit ThetaHThetaDImage(QWidget* parent = nullptr);
  void setBasis(const svbrdf::Basis& b);
  const cv::Mat& values() const { return values_; }  // CV_64F, rows theta_d, columns theta_h
  const QImage& image() const { return image_; }
  QSize sizeHint() const override { return {240, 240}; }

protected:
  void paintEvent(QPaintEvent*) override;

private:
  cv::Mat values_;
  QImage image_;
  double lo_ = 0, hi_ = 0;  // log10 range shown
};

class BrdfColumn : public QWidget {
  Q_OBJECT
public:
  explicit BrdfColumn(QWidget* parent = nullptr);
  void setBases(const std::vector<svbrdf::Basis>& bases, int shown);
  void setIncident(double theta_deg, double phi_deg);
  int shownBasis() const;
  BasisLobeView* lobeView() const { return lobe_; }
  ChartView* sliceChart() const { return slice_; }
  ThetaHThetaDImage* thetaImage() const { return image_; }

private:
  void show(int k);
  std::vector<svbrdf::Basis> bases_;
  QComboBox* choice_ = nullptr;
  BasisLobeView* lobe_ = nullptr;
  ChartView* slice_ = nullptr;
  ThetaHThetaDImage* image_ = nullptr;
  QLabel* summary_ = nullptr;
};

class BrdfPanel : public QWidget {
  Q_OBJECT
public:
  explicit BrdfPanel(QWidget* parent = nullptr);
  // The fit's bases; the left column shows basis 0, the right basis 1 (0 when there is one).
  void setBases(const std::vector<svbrdf::Basis>& bases);
  void setIncident(double theta_deg, double phi_deg);
  BrdfColumn* column(int i) const { return i == 0 ? left_ : right_; }

private:
  BrdfColumn* left_ = nullptr;
  BrdfColumn* right_ = nullptr;
  QDoubleSpinBox* theta_ = nullptr;
  QDoubleSpinBox* phi_ = nullptr;
};

}  // namespace md::widgets
