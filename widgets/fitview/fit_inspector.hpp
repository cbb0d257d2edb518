#pragma once
// FitInspector: the studio's view of a fitted session (results/svbrdf/).
//   - "Bases": the fit's summary (K, iterations, why it stopped), one row per basis (diffuse albedo
//     with a colour swatch, specular, Fresnel, the lobe's half width, the share of the field it
//     dominates) and their NDFs on a log chart. Double-clicking a row asks for its weight map
//     (mapRequested; the studio shows it in the Image panel).
//   - "Convergence": the fit's errors per iteration (training, 10-fold CV, held-out RMSE) and, when
//     K was chosen by cross-validation, the CV error against K with the chosen K marked (the
//     paper's Fig. 12), from results/svbrdf/fit.json.
//   - "Relight": the fit rendered under a distant light from any azimuth and elevation
//     (core/relight, as `microdome render --directional`), handed out as an image (mapRequested).
//   - "Pixel": one pixel light by light (core/evaluation/pixel_inspection.hpp): observed and
//     predicted luminance against theta_h, theta_d, theta_i or the light's index, training, held-out
//     and left-out (saturated, cast-shadowed) observations apart, with the pixel's weights, normal
//     and error figures. The studio inspects the pixel clicked in the Image panel.
// The fit is loaded and each pixel inspected on a worker thread (QtConcurrent); the GUI never waits.
#include <QFutureWatcher>
#include <QString>
#include <QWidget>
#include <memory>
#include <vector>
#include <opencv2/core.hpp>

#include "core/evaluation/pixel_inspection.hpp"

class QComboBox;
class QDoubleSpinBox;
class QCheckBox;
class QLabel;
class QPushButton;
class QSpinBox;
class QTabWidget;
class QTableWidget;

namespace md::widgets {

class ChartView;

class FitInspector : public QWidget {
  Q_OBJECT
public:
  explicit FitInspector(QWidget* parent = nullptr);
  ~FitInspector() override;

  // Loads the fit of the session folder `dir` on a worker thread ("" = no session). Emits fitLoaded
  // or loadFailed (a session without a fit is not a failure: hasFit() stays false and the view says
  // how to make one).
  void setSession(const QString& dir);
  // Inspects pixel (x, y) on a worker thread (the latest request wins when one is running); emits
  // pixelInspected, or inspectionFailed for a pixel outside the maps.
  void inspectPixel(int x, int y);

  // Renders the fit under a distant light (azimuth from +x toward +y, elevation above the stage, in
  // degrees; the rig's view) on a worker thread; emits mapRequested with the linear RGB image.
  void relight(double azimuth_deg, double elevation_deg);

  enum class Axis { ThetaH = 0, ThetaD = 1, ThetaI = 2, Light = 3 };
  void setAxis(Axis a);

  bool hasFit() const { return inspector_ != nullptr; }
  bool isBusy() const;
  int basisCount() const;
  // The last inspection (null before the first).
  const eval::PixelInspection* inspection() const { return inspection_.get(); }
  QString statusText() const;
  QString pixelText() const;
  // The Convergence tab's caption (kept iterations; how K was chosen: the CV sweep's lowest error,
  // the K cross-validation chose, what the small-material check added).
  QString convergenceText() const;
  ChartView* ndfChart() const { return ndfChart_; }
  ChartView* pixelChart() const { return pixelChart_; }
  ChartView* iterationChart() const { return iterChart_; }
  ChartView* kChart() const { return kChart_; }
  QTableWidget* basisTable() const { return table_; }
  QTabWidget* tabs() const { return tabs_; }

  // The map of basis k's weights (CV_32FC1; empty without a fit or for k out of range).
  cv::Mat weightMap(int k) const;

signals:
  void fitLoaded(int K);
  void loadFailed(const QString& message);
  void pixelInspected(int x, int y);
  void inspectionFailed(const QString& message);
  void mapRequested(const cv::Mat& map, const QString& title);

protected:
  void changeEvent(QEvent* e) override;

private:
  // What a worker hands back: its value, or the message of the exception that stopped it, and the
  // generation (setSession's count) it was started in, so that a result for a replaced session is
  // dropped.
  template <class T>
  struct Outcome {
    T value{};
    QString error;
    int generation = 0;
  };
  struct Loaded {
    std::shared_ptr<const eval::PixelInspector> inspector;
    bool noFit = false;
    std::vector<double> dominantShare;  // per basis, the share of the field where it has the largest weight
  };
  void onLoaded();
  void onInspected();
  void onRendered();
  void startInspection(int x, int y);
  void fillBases(const std::vector<double>& dominantShare);
  void fillConvergence();
  void plotPixel();
  void retranslate();
  void updateStatus();

  QTabWidget* tabs_;
  QLabel* status_;
  QTableWidget* table_;
  ChartView* ndfChart_;
  QSpinBox* xSpin_;
  QSpinBox* ySpin_;
  QPushButton* inspectButton_;
  QComboBox* axisCombo_;
  QCheckBox* logCheck_;
  QLabel* pixelInfo_;
  QLabel* azimuthLabel_;
  QLabel* elevationLabel_;
  QDoubleSpinBox* azimuthSpin_;
  QDoubleSpinBox* elevationSpin_;
  QPushButton* renderButton_;
  QLabel* renderInfo_;
  QFutureWatcher<Outcome<cv::Mat>>* renderWatcher_;
  ChartView* pixelChart_;
  ChartView* iterChart_;
  ChartView* kChart_;
  QLabel* convergenceInfo_;
  QFutureWatcher<Outcome<Loaded>>* loadWatcher_;
  QFutureWatcher<Outcome<std::shared_ptr<const eval::PixelInspection>>>* inspectWatcher_;

  QString dir_;
  int generation_ = 0;
  bool noFit_ = false;
  QString error_;
  std::shared_ptr<const eval::PixelInspector> inspector_;
  std::shared_ptr<const eval::PixelInspection> inspection_;
  bool loading_ = false, inspecting_ = false, rendering_ = false;  // a worker's result is still to come (its watcher may already be done)
  QString renderTitle_;
  bool pending_ = false;
  int pendingX_ = 0, pendingY_ = 0;
  Axis axis_ = Axis::ThetaH;
};

}  // namespace md::widgets
