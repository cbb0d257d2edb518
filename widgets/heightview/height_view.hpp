#pragma once
// HeightView: a height map (µm) as a 3D surface at true scale, in our Qt6 VtkView adaptor.
//
//  - x and y in µm at the session's pixel pitch (the stage frame of core/rig/rig.hpp), z the height
//    in µm times a vertical exaggeration (1 = true scale; the actor's scale, so nothing is rebuilt);
//  - coloured by height with a scalar bar in µm, or textured by an albedo, a relit image or a
//    normal map (each given as an image of the map's size);
//  - one directional light, placed by azimuth and elevation in the stage frame;
//  - tools: Rotate (trackball camera), Pick (a click gives x, y in µm and the height; the last three
//    picks define a plane for tilt removal) and Profile (press, drag and release draws a line on
//    the surface; its heights against distance, both in µm, are emitted);
//  - tilt removal: a least-squares plane, or the plane through the last three picks;
//  - level of detail: while the camera moves (mouse held down, or setInteracting(true)) a grid of
//    at most interactiveSize() points a side is drawn without multisampling; when still, the full
//    map, multisampled.
#include <Eigen/Core>
#include <QImage>
#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>
#include <vtkSmartPointer.h>

#include "widgets/heightview/height_tools.hpp"
#include "widgets/vtkview/vtk_view.hpp"

class vtkActor;
class vtkLight;
class vtkLookupTable;
class vtkPolyData;
class vtkScalarBarActor;
class vtkTexture;
class vtkTextActor;

namespace md::widgets {

class HeightView : public VtkView {
  Q_OBJECT
public:
  enum class Colouring { Height, Albedo, Relit, Normals };
  enum class Tool { Rotate, Pick, Profile };

  struct Pick {
    double x_um = 0, y_um = 0, height_um = 0;
  };

  explicit HeightView(QWidget* parent = nullptr);
  ~HeightView() override;

  // A height map (CV_32FC1, µm) at `pitch_um` µm per pixel. Throws md::InputError for an empty map,
  // another type or a pitch that is not positive; the view keeps what it showed before then.
  // Textures of another size are dropped; picks and the profile are cleared.
  void setHeights(const cv::Mat& height_um, double pitch_um);
  // The heights shown (after any tilt removal) and their pitch.
  const cv::Mat& heights() const { return heights_; }
  double pitch_um() const { return pitch_; }
  bool hasHeights() const { return !heights_.empty(); }

  // Albedo or relit image: CV_32FC3 linear RGB (shown with an sRGB curve, its 99.5th percentile
  // white) or CV_8UC3 RGB as it is. Normals: CV_32FC3 unit vectors, shown as (n + 1) / 2.
  // Throws md::InputError for another size or type. An empty Mat removes that texture.
  void setTexture(Colouring which, const cv::Mat& image);
  bool hasTexture(Colouring which) const;
  // Falls back to Height (and returns false) when that texture is missing.
  bool setColouring(Colouring c);
  Colouring colouring() const { return colouring_; }

  void setExaggeration(double factor);  // > 0; throws md::InputError otherwise
  double exaggeration() const { return exaggeration_; }

  // The light's direction from the surface: azimuth from +x toward +y, elevation above the sample
  // plane, degrees.
  void setLight(double azimuth_deg, double elevation_deg);
  double lightAzimuth() const { return lightAz_; }
  double lightElevation() const { return lightEl_; }
  Eigen::Vector3d lightDirection() const;

  void setTool(Tool t);
  Tool tool() const { return tool_; }

  // ---- level of detail ----
  void setInteractiveSize(int points_per_side);  // >= 16
  int interactiveSize() const { return interactiveSize_; }
  // True while the reduced grid is drawn (the camera is being moved).
  bool interacting() const { return interacting_; }
  void setInteracting(bool on);
  // Points a side of the grid drawn now (rows, cols).
  std::array<int, 2> drawnGrid() const;

  // ---- camera ----
  void resetCamera();   // an oblique view of the whole map
  void viewFromTop();   // looking down -z with a parallel projection, +y up: a 2D image of the heights

  // ---- measurements ----
  // The surface under a widget position (logical pixels): x, y in µm and the map's height there.
  std::optional<Pick> pickAt(const QPointF& widgetPos) const;
  // Adds a pick (as a click in Pick mode does); keeps the last three.
  void addPick(const Pick& p);
  const std::vector<Pick>& picks() const { return picks_; }
  void clearPicks();

  // Sets the profile line (x, y in µm) and emits profileChanged.
  void setProfileLine(const Eigen::Vector2d& from_um, const Eigen::Vector2d& to_um);
  const heightfield::Profile& profile() const { return profile_; }
  bool hasProfile() const { return hasProfile_; }

  // Tilt removal. The least-squares plane of the whole map, or the plane through the last three
  // picks (md::InputError with fewer, or collinear ones). Returns the plane removed.
  heightfield::Plane removeTilt();
  heightfield::Plane removeTiltThroughPicks();
  // Back to the map as given to setHeights.
  void restoreHeights();

  // The colour the height colouring gives a height (for legends and tests).
  QColor colourForHeight(double height_um) const;
  std::array<double, 2> heightRange() const { return range_; }

signals:
  void picked(double x_um, double y_um, double height_um);
  void profileChanged();
  void heightsChanged();

protected:
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;

private:
  void rebuild();
  void rebuildSurface(bool full);
  void updateColouring();
  void updateLight();
  void updateOverlays();
  void updateDrawn();
  vtkSmartPointer<vtkPolyData> buildGrid(int stride) const;
  std::optional<Eigen::Vector3d> worldRay(const QPointF& widgetPos, Eigen::Vector3d& origin) const;

  cv::Mat original_, heights_;
  double pitch_ = 1.0;
  std::array<cv::Mat, 4> textures_;  // by Colouring; [Height] unused
  std::array<vtkSmartPointer<vtkTexture>, 4> vtkTextures_;
  Colouring colouring_ = Colouring::Height;
  double exaggeration_ = 1.0;
  double lightAz_ = 135.0, lightEl_ = 45.0;
  Tool tool_ = Tool::Rotate;
  int interactiveSize_ = 384;
  bool interacting_ = false;
  int stillMultiSamples_ = 4;
  bool mouseDown_ = false;
  std::array<double, 2> range_{0, 1};

  std::vector<Pick> picks_;
  heightfield::Profile profile_;
  bool hasProfile_ = false;
  std::optional<Eigen::Vector2d> profileStart_;

  vtkSmartPointer<vtkPolyData> full_, reduced_;
  vtkSmartPointer<vtkActor> fullActor_, reducedActor_;
  vtkSmartPointer<vtkActor> profileActor_, picksActor_;
  vtkSmartPointer<vtkLookupTable> lut_;
  vtkSmartPointer<vtkScalarBarActor> scalarBar_;
  vtkSmartPointer<vtkLight> light_;
  vtkSmartPointer<vtkTextActor> caption_;
};

}  // namespace md::widgets
