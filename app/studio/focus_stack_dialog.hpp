#pragma once
// FocusStackDialog (File ▸ Open Focus Stack…): a focus stack folder (stack.json, as `microdome focus
// stack` or a tall-sample capture's focus/stack writes it) fused with core/focus on a worker thread
// (the GUI thread never waits; Cancel stops it at the next band):
//   Fused      the all-in-focus image (widgets/imageview), with the timings and, for a simulated
//              stack, the PSNR against the scene's all-in-focus truth and the depth's RMSE
//   Depth      the depth map (stage Z where each pixel is sharpest) in false colour, its range
//   Curve      a click on either image: the focus measures (Brenner, Tenengrad, variance of the
//              Laplacian, core/focus, over 15 x 15 px around the pixel, each slice at its alignment)
//              against Z, each relative to its peak, with the fused depth marked; on a worker too
// The studio has no height view of its own, so the depth map is shown here.
#include <QDialog>
#include <QFutureWatcher>
#include <QString>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "core/focus/fusion.hpp"
#include "core/focus/stack_file.hpp"
#include "core/util/progress.hpp"

class QCheckBox;
class QLabel;
class QProgressBar;
class QPushButton;

namespace md::widgets {
class ChartView;
class ImageView;
}  // namespace md::widgets

namespace md::studio {

class FocusStackDialog : public QDialog {
  Q_OBJECT
public:
  static constexpr int kCurveWindowPx = 15;

  explicit FocusStackDialog(QWidget* parent = nullptr);
  ~FocusStackDialog() override;

  // Reads DIR/stack.json and starts fusing it. False (the reason in status()) when the folder holds
  // no readable stack or a fusion runs already.
  bool openStack(const QString& dir);
  // Fuses the open stack again (e.g. after changing Align). False when none is open or one runs.
  bool fuse();
  void cancel();
  bool isBusy() const;
  QString stackDir() const { return dir_; }
  // A folder offered by Open Stack… first (the open session's focus/stack).
  void setSuggestedDir(const QString& dir) { suggested_ = dir; }

  // The last fusion's result (empty image before the first).
  bool hasResult() const { return result_ != nullptr; }
  const md::focus::FuseResult& result() const;
  // Truth of a simulated stack: < 0 when unknown.
  double truthPsnr_db() const { return truth_psnr_db_; }
  double truthDepthRmse_um() const { return truth_depth_rmse_um_; }

  // The focus curve of reference pixel (x, y), computed on a worker; curveReady when done.
  bool inspectPixel(int x, int y);
  struct Curve {
    int x = -1, y = -1;
    std::vector<double> z_um;
    std::vector<std::string> measures;           // names, in the order of `values`
    std::vector<std::vector<double>> values;     // per measure, per slice, relative to the measure's peak
    std::vector<std::vector<double>> raw;        // the same before normalising
    double depth_um = 0, confidence = 0;         // the fused depth there
  };
  const Curve& lastCurve() const { return curve_; }
  QString status() const;

  md::widgets::ImageView* fusedView() const { return fused_view_; }
  md::widgets::ImageView* depthView() const { return depth_view_; }
  md::widgets::ChartView* curveChart() const { return chart_; }

  // The depth map's false-colour picture (linear RGB for ImageView, exposure 0) over [lo, hi] µm.
  static cv::Mat depthColours(const cv::Mat& depth_um, double lo_um, double hi_um);

signals:
  void fused(bool ok, const QString& message);
  void curveReady(int x, int y);

protected:
  void changeEvent(QEvent* e) override;
  void closeEvent(QCloseEvent* e) override;

private:
  struct Fused {
    std::shared_ptr<const md::focus::FuseResult> result;
    std::shared_ptr<const std::vector<cv::Mat>> greys;  // the slices as read, grey CV_32F, in Z order
    double truth_psnr_db = -1, truth_depth_rmse_um = -1;
    QString error;
    bool cancelled = false;
  };
  void onFused();
  void onCurve();
  void openDialog();
  void showCurve();
  void updateControls();
  void retranslate();

  QString dir_, suggested_, status_;
  md::focus::StackFile stack_;
  std::shared_ptr<const md::focus::FuseResult> result_;
  std::shared_ptr<const std::vector<cv::Mat>> greys_;
  double truth_psnr_db_ = -1, truth_depth_rmse_um_ = -1;
  double depth_lo_um_ = 0, depth_hi_um_ = 0;
  Curve curve_;
  md::CancelToken cancel_;
  QFutureWatcher<Fused>* fuse_watcher_;
  QFutureWatcher<Curve>* curve_watcher_;
  bool curve_pending_ = false;
  int pending_x_ = -1, pending_y_ = -1;

  QPushButton* open_ = nullptr;
  QPushButton* fuse_button_ = nullptr;
  QPushButton* cancel_button_ = nullptr;
  QCheckBox* align_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QLabel* dir_label_ = nullptr;
  QLabel* status_label_ = nullptr;
  QLabel* fused_title_ = nullptr;
  QLabel* depth_title_ = nullptr;
  QLabel* curve_label_ = nullptr;
  md::widgets::ImageView* fused_view_ = nullptr;
  md::widgets::ImageView* depth_view_ = nullptr;
  md::widgets::ChartView* chart_ = nullptr;
};

}  // namespace md::studio
