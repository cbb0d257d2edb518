#pragma once
// HeightPanel: the height view (HeightView) with its controls and the profile chart.
//   - Colour: height (with the µm scalar bar), albedo, relit image, normal map (those given);
//   - Vertical: the exaggeration factor (1 = true scale);
//   - Light: azimuth and elevation of the directional light;
//   - Tool: rotate, pick, profile; Top view / 3D view; Remove tilt (plane fit), Tilt through 3 picks,
//     Restore;
//   - the readout of the last pick (x, y, height in µm) and the profile chart (height in µm against
//     distance in µm).
// HeightData and loadHeightData read what the panel shows from a session (call it on a worker
// thread; it only reads files).
#include <QWidget>
#include <opencv2/core.hpp>
#include <string>

#include "widgets/heightview/height_view.hpp"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QSlider;
class QToolButton;

namespace md {
class Session;
}

namespace md::widgets {

class ChartView;

// A session's heights and what can colour them. Missing maps stay empty.
struct HeightData {
  cv::Mat height_um;  // results/height_um.exr
  double pitch_um = 0;
  cv::Mat albedo;     // the fit's albedo (weights x diffuse albedo), else results/albedo_ps.exr
  cv::Mat normals;    // results/normals.exr
  std::string source;
};
// Throws md::InputError naming the step to run when the session has no heights.
HeightData loadHeightData(const Session& s);

class HeightPanel : public QWidget {
  Q_OBJECT
public:
  explicit HeightPanel(QWidget* parent = nullptr);

  // Shows `data` (md::InputError for bad maps; the panel keeps what it showed then).
  void setData(const HeightData& data);
  // A relit image of the map's size (CV_32FC3 linear RGB) for the "relit image" colouring.
  void setRelitImage(const cv::Mat& rgb);

  // The vertical exaggeration, through the panel's control.
  void setExaggeration(double factor);
  // The colouring, through the panel's control (false, and Height, when that texture is missing).
  bool setColouring(HeightView::Colouring c);

  HeightView* view() const { return view_; }
  ChartView* profileChart() const { return chart_; }
  QString readout() const;

private:
  void updateColourChoices();
  void updateProfileChart();
  void runTilt(bool throughPicks);

  HeightView* view_ = nullptr;
  ChartView* chart_ = nullptr;
  QComboBox* colour_ = nullptr;
  QDoubleSpinBox* exaggeration_ = nullptr;
  QSlider* azimuth_ = nullptr;
  QSlider* elevation_ = nullptr;
  QToolButton* rotate_ = nullptr;
  QToolButton* pick_ = nullptr;
  QToolButton* profile_ = nullptr;
  QPushButton* top_ = nullptr;
  QPushButton* tilt_ = nullptr;
  QPushButton* tilt3_ = nullptr;
  QPushButton* restore_ = nullptr;
  QLabel* readout_ = nullptr;
};

}  // namespace md::widgets
