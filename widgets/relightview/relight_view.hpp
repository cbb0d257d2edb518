#pragma once
// RelightView: a fitted SVBRDF relit interactively (core/relight/interactive.hpp), or an RTI file
// made elsewhere (PTM / HSH .rti, core/export/ptm.hpp) relit with the same light control.
//
// The light is dragged with the mouse over the virtual hemisphere drawn in the image's lower right
// corner, or over the image itself (its rectangle stands for the hemisphere seen from above: the
// centre is the zenith, the edges the horizon). Frames are shaded on a QtConcurrent worker; while one
// is being shaded only the latest request waits, so the GUI thread never waits and stale light
// positions are dropped. While the button is held the fit is shaded at half resolution.
//
// Modes (core/relight/enhance.hpp): relit; specular enhancement of one basis or all; unsharp
// masking of the luminance or of the normals (amount, radius); diffuse gain (gain, radius). Lights:
// directional, a point light at a distance (mm) along the dragged direction from the field's
// centre, or an environment map (equirectangular EXR; the drag's azimuth turns it; shaded offline
// from 256 samples, 32 while dragging). Exposure in stops over an automatic level. A snapshot saves
// what is shown as PNG.
#include <Eigen/Core>
#include <QFutureWatcher>
#include <QImage>
#include <QWidget>
#include <memory>

#include "core/rig/rig.hpp"
#include "core/svbrdf/model.hpp"

class QAction;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;

namespace md::widgets {

class RelightCanvas;

class RelightView : public QWidget {
  Q_OBJECT
public:
  enum class Mode { Relit = 0, SpecularEnhancement, UnsharpLuminance, UnsharpNormals, DiffuseGain };
  enum class LightKind { Directional = 0, Point, Environment };
  struct Engine;   // what the worker shades from (relight_view.cpp)
  struct Request;  // one frame's light and mode

  explicit RelightView(QWidget* parent = nullptr);
  ~RelightView() override;

  // A session's fit (results/svbrdf), read on a worker; an empty dir clears the view.
  void setSession(const QString& dir);
  // A fit given directly (the grid gives the pixel pitch).
  void setSvbrdf(const svbrdf::Svbrdf& fit, const Rig& grid);
  // A .ptm (PTM 1.2 LRGB/RGB) or .rti (HSH) file, read on a worker; loadFailed on error.
  void openRti(const QString& path);
  // An equirectangular EXR for the environment light, read on a worker.
  void openEnvironmentMap(const QString& path);

  void setLight(const Eigen::Vector3d& direction);  // unit vector toward the light, z > 0
  Eigen::Vector3d light() const { return light_; }
  void setMode(Mode m);
  void setLightKind(LightKind k);

  bool hasSource() const;
  bool showsRti() const { return source_ == Source::Rti; }
  QImage image() const { return shown_; }     // what is shown (8-bit sRGB)
  bool saveSnapshot(const QString& path) const;  // PNG of image()
  QAction* openRtiAction() const { return openRtiAction_; }
  int framesShown() const { return framesShown_; }

signals:
  void frameReady();
  void loadFailed(const QString& message);

protected:
  void changeEvent(QEvent* e) override;

private:
  friend class RelightCanvas;
  enum class Source { None, Fit, Rti };
  void retranslate();
  void request(bool preview);
  void startJob();
  void lightFromCanvas(const QPointF& unitDisc, bool preview);
  void updateControls();
  void snapshotDialog();
  void openRtiDialog();

  std::shared_ptr<Engine> engine_;
  Source source_ = Source::None;
  Eigen::Vector3d light_{0.5, 0.3, 0.81};
  std::unique_ptr<Request> pending_;
  bool busy_ = false;
  QFutureWatcher<QImage>* watcher_ = nullptr;
  QImage shown_;
  int framesShown_ = 0;
  QString sessionDir_;
  std::shared_ptr<const cv::Mat> env_;  // the environment map, once read

  RelightCanvas* canvas_ = nullptr;
  QComboBox* mode_ = nullptr;
  QComboBox* basis_ = nullptr;
  QDoubleSpinBox* amount_ = nullptr;
  QDoubleSpinBox* radius_ = nullptr;
  QComboBox* lightKind_ = nullptr;
  QDoubleSpinBox* distance_ = nullptr;
  QDoubleSpinBox* exposure_ = nullptr;
  QPushButton* envButton_ = nullptr;
  QPushButton* snapshot_ = nullptr;
  QPushButton* openRtiButton_ = nullptr;
  QPushButton* showFit_ = nullptr;
  QLabel* source_label_ = nullptr;
  QLabel* labels_[7] = {};
  QAction* openRtiAction_ = nullptr;
};

// The image with the hemisphere overlay; mouse drags set the light.
class RelightCanvas : public QWidget {
  Q_OBJECT
public:
  explicit RelightCanvas(RelightView* view);
  QSize sizeHint() const override { return {640, 640}; }
  QRectF imageRect() const;  // where the image is drawn
  QRectF discRect() const;   // the hemisphere overlay

protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;
  void mouseReleaseEvent(QMouseEvent*) override;

private:
  QPointF toDisc(const QPointF& p) const;
  RelightView* view_;
  bool dragging_ = false, onDisc_ = false;
};

}  // namespace md::widgets
