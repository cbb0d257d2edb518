#include "widgets/heightview/height_view.hpp"

#include <QMouseEvent>
#include <QWheelEvent>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkLight.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTexture.h>
#include <vtkUnsignedCharArray.h>

#include "core/util/error.hpp"

namespace md::widgets {

using heightfield::Grid;

namespace {

constexpr double kDeg = M_PI / 180.0;

// Linear RGB (float) to 8-bit sRGB with the 99.5th percentile of the largest channel as white;
// 8-bit RGB as it is; normals (n + 1) / 2.
cv::Mat toDisplayRgb8(const cv::Mat& img, bool normals) {
  if (img.type() == CV_8UC3) return img;
  cv::Mat out(img.size(), CV_8UC3);
  if (normals) {
    img.convertTo(out, CV_8UC3, 127.5, 127.5);
    return out;
  }
  std::vector<float> mx;
  mx.reserve(img.total());
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      const auto v = img.at<cv::Vec3f>(r, c);
      const float m = std::max({v[0], v[1], v[2]});
      if (std::isfinite(m)) mx.push_back(m);
    }
  double ref = 1.0;
  if (!mx.empty()) {
    const size_t k = std::min(mx.size() - 1, static_cast<size_t>(0.995 * double(mx.size())));
    std::nth_element(mx.begin(), mx.begin() + static_cast<std::ptrdiff_t>(k), mx.end());
    if (mx[k] > 0) ref = mx[k];
  }
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      const auto v = img.at<cv::Vec3f>(r, c);
      auto& o = out.at<cv::Vec3b>(r, c);
      for (int ch = 0; ch < 3; ++ch) {
        double x = std::isfinite(v[ch]) ? std::clamp(double(v[ch]) / ref, 0.0, 1.0) : 0.0;
        x = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
        o[ch] = static_cast<uchar>(std::lround(255.0 * x));
      }
    }
  return out;
}

// An 8-bit RGB image as a VTK texture (VTK's rows run bottom-up).
vtkSmartPointer<vtkTexture> makeTexture(const cv::Mat& rgb8) {
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetDimensions(rgb8.cols, rgb8.rows, 1);
  img->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* dst = static_cast<unsigned char*>(img->GetScalarPointer());
  for (int r = 0; r < rgb8.rows; ++r)
    std::memcpy(dst + size_t(rgb8.rows - 1 - r) * size_t(rgb8.cols) * 3, rgb8.ptr<uchar>(r), size_t(rgb8.cols) * 3);
  auto tex = vtkSmartPointer<vtkTexture>::New();
  tex->SetInputData(img);
  tex->InterpolateOn();
  tex->SetColorModeToDirectScalars();
  return tex;
}

vtkSmartPointer<vtkActor> surfaceActor(vtkPolyData* data, vtkLookupTable* lut) {
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(data);
  mapper->SetLookupTable(lut);
  mapper->UseLookupTableScalarRangeOn();
  mapper->SetScalarModeToUsePointFieldData();
  mapper->SelectColorArray("height_um");
  mapper->SetColorModeToMapScalars();
  mapper->StaticOn();  // the data never changes in place: a rebuild makes new mappers
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  vtkProperty* p = actor->GetProperty();
  // Flat areas lit along their normal show their colour exactly (ambient + diffuse = 1).
  p->SetAmbient(0.25);
  p->SetDiffuse(0.75);
  p->SetSpecular(0.0);
  p->SetColor(1, 1, 1);
  p->SetInterpolationToGouraud();
  return actor;
}


// An unlit overlay actor (the profile line, the picks) drawn with the surface's exaggeration.
vtkSmartPointer<vtkActor> overlayActor(vtkPolyData* pd, const std::array<double, 3>& rgb, double exaggeration) {
  auto m = vtkSmartPointer<vtkPolyDataMapper>::New();
  m->SetInputData(pd);
  auto a = vtkSmartPointer<vtkActor>::New();
  a->SetMapper(m);
  a->GetProperty()->SetColor(rgb[0], rgb[1], rgb[2]);
  a->GetProperty()->LightingOff();
  a->SetScale(1, 1, exaggeration);
  return a;
}
}  // namespace

HeightView::HeightView(QWidget* parent) : VtkView(parent) {
  setObjectName(QStringLiteral("heightView"));
  vtkRenderer* ren = renderer();
  ren->SetBackground(0.10, 0.11, 0.13);
  ren->SetBackground2(0.22, 0.24, 0.28);
  ren->GradientBackgroundOn();
  ren->AutomaticLightCreationOff();
  ren->RemoveAllLights();
  light_ = vtkSmartPointer<vtkLight>::New();
  light_->SetLightTypeToSceneLight();
  light_->PositionalOff();
  light_->SetIntensity(1.0);
  ren->AddLight(light_);
  updateLight();

  lut_ = vtkSmartPointer<vtkLookupTable>::New();
  lut_->SetHueRange(0.667, 0.0);
  lut_->SetNumberOfTableValues(256);
  lut_->SetRange(0, 1);
  lut_->Build();

  scalarBar_ = vtkSmartPointer<vtkScalarBarActor>::New();
  scalarBar_->SetLookupTable(lut_);
  scalarBar_->SetTitle(tr("height (µm)").toUtf8().constData());
  scalarBar_->SetNumberOfLabels(5);
  scalarBar_->SetLabelFormat("%.3g");
  scalarBar_->SetMaximumWidthInPixels(90);
  scalarBar_->SetPosition(0.88, 0.1);
  scalarBar_->SetWidth(0.1);
  scalarBar_->SetHeight(0.8);
  scalarBar_->VisibilityOff();
  ren->AddViewProp(scalarBar_);

  caption_ = vtkSmartPointer<vtkTextActor>::New();
  caption_->GetTextProperty()->SetFontSize(13);
  caption_->GetTextProperty()->SetColor(0.85, 0.87, 0.9);
  caption_->SetPosition(8, 6);
  caption_->SetInput(tr("no height map").toUtf8().constData());
  ren->AddViewProp(caption_);
}

HeightView::~HeightView() = default;

void HeightView::setHeights(const cv::Mat& height_um, double pitch_um) {
  heightfield::validateHeights(height_um, pitch_um, "height view");
  const bool sizeChanged = heights_.empty() || heights_.size() != height_um.size() || pitch_um != pitch_;
  original_ = height_um.clone();
  heights_ = original_.clone();
  pitch_ = pitch_um;
  for (int k = 1; k < 4; ++k)
    if (!textures_[size_t(k)].empty() && textures_[size_t(k)].size() != heights_.size()) {
      textures_[size_t(k)].release();
      vtkTextures_[size_t(k)] = nullptr;
    }
  if (!hasTexture(colouring_)) colouring_ = Colouring::Height;
  picks_.clear();
  hasProfile_ = false;
  profileStart_.reset();
  rebuild();
  if (sizeChanged) resetCamera();
  emit heightsChanged();
}

bool HeightView::hasTexture(Colouring which) const {
  return which == Colouring::Height || !textures_[size_t(which)].empty();
}

void HeightView::setTexture(Colouring which, const cv::Mat& image) {
  if (which == Colouring::Height) return;
  const auto k = size_t(which);
  const char* names[] = {"height", "albedo", "relit image", "normal map"};
  if (image.empty()) {
    textures_[k].release();
    vtkTextures_[k] = nullptr;
    if (colouring_ == which) setColouring(Colouring::Height);
    return;
  }
  if (image.type() != CV_32FC3 && !(image.type() == CV_8UC3 && which != Colouring::Normals))
    throw InputError("height view", names[k], which == Colouring::Normals
                                                  ? "expects unit normals as three float channels (CV_32FC3)"
                                                  : "expects RGB as three float (linear) or 8-bit channels");
  if (!heights_.empty() && image.size() != heights_.size())
    throw InputError("height view", names[k],
                     "is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) + " but the height map is " +
                         std::to_string(heights_.cols) + "x" + std::to_string(heights_.rows));
  textures_[k] = image.clone();
  vtkTextures_[k] = makeTexture(toDisplayRgb8(textures_[k], which == Colouring::Normals));
  if (colouring_ == which) updateColouring();
}

bool HeightView::setColouring(Colouring c) {
  const bool ok = hasTexture(c);
  colouring_ = ok ? c : Colouring::Height;
  updateColouring();
  return ok;
}

void HeightView::setExaggeration(double factor) {
  if (!std::isfinite(factor) || factor <= 0)
    throw InputError("height view", "exaggeration", "must be a positive factor, got " + std::to_string(factor));
  exaggeration_ = factor;
  for (vtkActor* a : {fullActor_.Get(), reducedActor_.Get(), profileActor_.Get(), picksActor_.Get()})
    if (a) a->SetScale(1, 1, exaggeration_);
  updateOverlays();
  renderer()->ResetCameraClippingRange();
  requestRender();
}

Eigen::Vector3d HeightView::lightDirection() const {
  return {std::cos(lightEl_ * kDeg) * std::cos(lightAz_ * kDeg), std::cos(lightEl_ * kDeg) * std::sin(lightAz_ * kDeg),
          std::sin(lightEl_ * kDeg)};
}

void HeightView::setLight(double azimuth_deg, double elevation_deg) {
  lightAz_ = azimuth_deg;
  lightEl_ = std::clamp(elevation_deg, 0.0, 90.0);
  updateLight();
  requestRender();
}

void HeightView::updateLight() {
  const Eigen::Vector3d d = lightDirection();
  light_->SetFocalPoint(0, 0, 0);
  light_->SetPosition(d.x(), d.y(), d.z());
}

void HeightView::setTool(Tool t) {
  tool_ = t;
  profileStart_.reset();
  updateOverlays();
}

void HeightView::setInteractiveSize(int n) {
  interactiveSize_ = std::max(16, n);
  if (!heights_.empty()) rebuild();
}

void HeightView::setInteracting(bool on) {
  if (interacting_ == on) return;
  interacting_ = on;
  // Multisampling costs llvmpipe about half of each frame: moving frames go without it.
  if (on) stillMultiSamples_ = renderWindow()->GetMultiSamples();
  renderWindow()->SetMultiSamples(on ? 0 : stillMultiSamples_);
  updateDrawn();
  requestRender();
}

std::array<int, 2> HeightView::drawnGrid() const {
  vtkPolyData* d = (interacting_ && reduced_) ? reduced_.Get() : full_.Get();
  if (!d) return {0, 0};
  const int stride = (d == full_.Get()) ? 1 : std::max(1, (std::max(heights_.rows, heights_.cols) + interactiveSize_ - 1) / interactiveSize_);
  return {static_cast<int>(heightfield::strideIndices(heights_.rows, stride).size()),
          static_cast<int>(heightfield::strideIndices(heights_.cols, stride).size())};
}

vtkSmartPointer<vtkPolyData> HeightView::buildGrid(int stride) const {
  const Grid g{heights_.rows, heights_.cols, pitch_};
  const std::vector<int> rows = heightfield::strideIndices(g.rows, stride), cols = heightfield::strideIndices(g.cols, stride);
  const vtkIdType nr = vtkIdType(rows.size()), nc = vtkIdType(cols.size());
  const vtkIdType np = nr * nc;
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToFloat();
  pts->SetNumberOfPoints(np);
  auto* P = static_cast<float*>(pts->GetVoidPointer(0));
  auto heights = vtkSmartPointer<vtkFloatArray>::New();
  heights->SetName("height_um");
  heights->SetNumberOfValues(np);
  auto normals = vtkSmartPointer<vtkFloatArray>::New();
  normals->SetName("normals");
  normals->SetNumberOfComponents(3);
  normals->SetNumberOfTuples(np);
  auto tcoords = vtkSmartPointer<vtkFloatArray>::New();
  tcoords->SetName("tcoords");
  tcoords->SetNumberOfComponents(2);
  tcoords->SetNumberOfTuples(np);
  float* H = heights->GetPointer(0);
  float* N = normals->GetPointer(0);
  float* T = tcoords->GetPointer(0);
  const cv::Mat& h = heights_;
  const float fill = static_cast<float>(range_[0]);
  auto hv = [&](int r, int c) {
    const float v = h.at<float>(r, c);
    return std::isfinite(v) ? v : fill;
  };
  cv::parallel_for_(cv::Range(0, static_cast<int>(nr)), [&](const cv::Range& rr) {
    for (int j = rr.start; j < rr.end; ++j) {
      const int r = rows[size_t(j)];
      const int ru = std::max(0, r - 1), rd = std::min(g.rows - 1, r + 1);
      for (vtkIdType i = 0; i < nc; ++i) {
        const int c = cols[size_t(i)];
        const int cl = std::max(0, c - 1), cr = std::min(g.cols - 1, c + 1);
        const vtkIdType id = vtkIdType(j) * nc + i;
        const Eigen::Vector2d xy = g.toUm(c, r);
        const float z = hv(r, c);
        P[3 * id] = float(xy.x());
        P[3 * id + 1] = float(xy.y());
        P[3 * id + 2] = z;
        H[id] = z;
        // Normal from central differences of the full map (rows grow toward -y).
        const double dzdx = cr > cl ? (hv(r, cr) - hv(r, cl)) / ((cr - cl) * pitch_) : 0.0;
        const double dzdy = rd > ru ? (hv(ru, c) - hv(rd, c)) / ((rd - ru) * pitch_) : 0.0;
        const double len = std::sqrt(dzdx * dzdx + dzdy * dzdy + 1.0);
        N[3 * id] = float(-dzdx / len);
        N[3 * id + 1] = float(-dzdy / len);
        N[3 * id + 2] = float(1.0 / len);
        T[2 * id] = float((c + 0.5) / g.cols);
        T[2 * id + 1] = float((g.rows - 1 - r + 0.5) / g.rows);
      }
    }
  });
  // One triangle strip per pair of kept rows.
  auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
  auto conn = vtkSmartPointer<vtkIdTypeArray>::New();
  const vtkIdType strips = std::max<vtkIdType>(0, nr - 1);
  offsets->SetNumberOfValues(strips + 1);
  conn->SetNumberOfValues(strips * 2 * nc);
  vtkIdType* O = offsets->GetPointer(0);
  vtkIdType* C = conn->GetPointer(0);
  for (vtkIdType s = 0; s <= strips; ++s) O[s] = s * 2 * nc;
  for (vtkIdType s = 0; s < strips; ++s)
    for (vtkIdType i = 0; i < nc; ++i) {
      C[s * 2 * nc + 2 * i] = s * nc + i;
      C[s * 2 * nc + 2 * i + 1] = (s + 1) * nc + i;
    }
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(offsets, conn);
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetStrips(cells);
  pd->GetPointData()->AddArray(heights);
  pd->GetPointData()->SetNormals(normals);
  pd->GetPointData()->SetTCoords(tcoords);
  return pd;
}

void HeightView::rebuild() {
  vtkRenderer* ren = renderer();
  if (fullActor_) ren->RemoveActor(fullActor_);
  if (reducedActor_ && reducedActor_ != fullActor_) ren->RemoveActor(reducedActor_);
  double lo = 0, hi = 0;
  cv::minMaxLoc(heights_, &lo, &hi, nullptr, nullptr, heights_ == heights_);
  if (!(hi > lo)) {
    lo -= 0.5;
    hi += 0.5;
  }
  range_ = {lo, hi};
  lut_->SetRange(lo, hi);
  lut_->Build();
  full_ = buildGrid(1);
  fullActor_ = surfaceActor(full_, lut_);
  const int stride = (std::max(heights_.rows, heights_.cols) + interactiveSize_ - 1) / interactiveSize_;
  if (stride > 1) {
    reduced_ = buildGrid(stride);
    reducedActor_ = surfaceActor(reduced_, lut_);
  } else {
    reduced_ = full_;
    reducedActor_ = fullActor_;
  }
  ren->AddActor(fullActor_);
  if (reducedActor_ != fullActor_) ren->AddActor(reducedActor_);
  for (vtkActor* a : {fullActor_.Get(), reducedActor_.Get()}) a->SetScale(1, 1, exaggeration_);
  updateDrawn();
  updateColouring();
  updateOverlays();
  ren->ResetCameraClippingRange();
  requestRender();
}

void HeightView::updateDrawn() {
  if (!fullActor_) return;
  const bool reduced = interacting_ && reducedActor_ != fullActor_;
  fullActor_->SetVisibility(!reduced);
  reducedActor_->SetVisibility(reduced || reducedActor_ == fullActor_);
}

void HeightView::updateColouring() {
  const bool byHeight = colouring_ == Colouring::Height;
  scalarBar_->SetVisibility(byHeight && !heights_.empty());
  for (vtkActor* a : {fullActor_.Get(), reducedActor_.Get()}) {
    if (!a) continue;
    a->GetMapper()->SetScalarVisibility(byHeight);
    a->SetTexture(byHeight ? nullptr : vtkTextures_[size_t(colouring_)].Get());
  }
  requestRender();
}

void HeightView::updateOverlays() {
  vtkRenderer* ren = renderer();
  if (profileActor_) ren->RemoveActor(profileActor_);
  if (picksActor_) ren->RemoveActor(picksActor_);
  profileActor_ = nullptr;
  picksActor_ = nullptr;
  if (heights_.empty()) {
    caption_->SetInput(tr("no height map").toUtf8().constData());
    return;
  }
  const double lift = 0.004 * (range_[1] - range_[0]) + 1e-3;
  if (hasProfile_ && profile_.xy_um.size() >= 2) {
    auto pts = vtkSmartPointer<vtkPoints>::New();
    auto line = vtkSmartPointer<vtkCellArray>::New();
    line->InsertNextCell(static_cast<int>(profile_.xy_um.size()));
    for (size_t i = 0; i < profile_.xy_um.size(); ++i)
      line->InsertCellPoint(pts->InsertNextPoint(profile_.xy_um[i].x(), profile_.xy_um[i].y(), profile_.height_um[i] + lift));
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->SetPoints(pts);
    pd->SetLines(line);
    profileActor_ = overlayActor(pd, {1.0, 0.2, 0.8}, exaggeration_);
    profileActor_->GetProperty()->SetLineWidth(3);
    ren->AddActor(profileActor_);
  }
  if (!picks_.empty()) {
    auto pts = vtkSmartPointer<vtkPoints>::New();
    auto verts = vtkSmartPointer<vtkCellArray>::New();
    for (const Pick& p : picks_) {
      const vtkIdType id = pts->InsertNextPoint(p.x_um, p.y_um, p.height_um + lift);
      verts->InsertNextCell(1, &id);
    }
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->SetPoints(pts);
    pd->SetVerts(verts);
    picksActor_ = overlayActor(pd, {1.0, 0.9, 0.1}, exaggeration_);
    picksActor_->GetProperty()->SetPointSize(9);
    picksActor_->GetProperty()->RenderPointsAsSpheresOn();
    ren->AddActor(picksActor_);
  }
  caption_->SetInput(tr("%1 x %2 px at %3 µm/px, relief %4 µm, vertical ×%5")
                         .arg(heights_.cols)
                         .arg(heights_.rows)
                         .arg(pitch_, 0, 'g', 4)
                         .arg(range_[1] - range_[0], 0, 'g', 4)
                         .arg(exaggeration_, 0, 'g', 3)
                         .toUtf8()
                         .constData());
  requestRender();
}

void HeightView::resetCamera() {
  vtkRenderer* ren = renderer();
  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOff();
  cam->SetFocalPoint(0, 0, 0);
  cam->SetPosition(0, -1.0, 0.9);
  cam->SetViewUp(0, 0, 1);
  ren->ResetCamera();
  cam->Zoom(1.25);
  ren->ResetCameraClippingRange();
  requestRender();
}

void HeightView::viewFromTop() {
  vtkRenderer* ren = renderer();
  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetFocalPoint(0, 0, 0);
  cam->SetPosition(0, 0, 1);
  cam->SetViewUp(0, 1, 0);
  ren->ResetCamera();
  const double w = heights_.cols * pitch_, h = heights_.rows * pitch_;
  const double aspect = height() > 0 ? double(width()) / height() : 1.0;
  cam->SetParallelScale(0.5 * std::max(h, w / aspect) * 1.02);
  ren->ResetCameraClippingRange();
  requestRender();
}

std::optional<Eigen::Vector3d> HeightView::worldRay(const QPointF& pos, Eigen::Vector3d& origin) const {
  vtkRenderer* ren = renderer();
  const int* sz = renderWindow()->GetSize();
  const qreal dpr = devicePixelRatioF();
  const double dx = pos.x() * dpr, dy = sz[1] - pos.y() * dpr;
  double p[2][4];
  for (int k = 0; k < 2; ++k) {
    ren->SetDisplayPoint(dx, dy, k == 0 ? 0.0 : 1.0);
    ren->DisplayToWorld();
    ren->GetWorldPoint(p[k]);
    if (p[k][3] == 0) return std::nullopt;
    for (int i = 0; i < 3; ++i) p[k][i] /= p[k][3];
  }
  origin = Eigen::Vector3d(p[0][0], p[0][1], p[0][2]);
  return Eigen::Vector3d(p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]);
}

std::optional<HeightView::Pick> HeightView::pickAt(const QPointF& widgetPos) const {
  if (heights_.empty()) return std::nullopt;
  Eigen::Vector3d origin;
  const auto dir = worldRay(widgetPos, origin);
  if (!dir) return std::nullopt;
  const auto hit = heightfield::intersectRay(heights_, pitch_, exaggeration_, origin, *dir);
  if (!hit) return std::nullopt;
  return Pick{hit->x(), hit->y(), hit->z()};
}

void HeightView::addPick(const Pick& p) {
  picks_.push_back(p);
  if (picks_.size() > 3) picks_.erase(picks_.begin());
  updateOverlays();
  emit picked(p.x_um, p.y_um, p.height_um);
}

void HeightView::clearPicks() {
  picks_.clear();
  updateOverlays();
}

void HeightView::setProfileLine(const Eigen::Vector2d& from_um, const Eigen::Vector2d& to_um) {
  if (heights_.empty()) return;
  profile_ = heightfield::profile(heights_, pitch_, from_um, to_um);
  hasProfile_ = true;
  updateOverlays();
  emit profileChanged();
}

heightfield::Plane HeightView::removeTilt() {
  if (heights_.empty()) throw InputError("height view", "tilt removal", "no height map is shown");
  const heightfield::Plane plane = heightfield::fitPlane(heights_, pitch_);
  heights_ = heightfield::subtractPlane(heights_, pitch_, plane);
  picks_.clear();
  if (hasProfile_) profile_ = heightfield::profile(heights_, pitch_, profile_.from_um, profile_.to_um);
  rebuild();
  if (hasProfile_) emit profileChanged();
  emit heightsChanged();
  return plane;
}

heightfield::Plane HeightView::removeTiltThroughPicks() {
  if (heights_.empty()) throw InputError("height view", "tilt removal", "no height map is shown");
  if (picks_.size() < 3)
    throw InputError("height view", "tilt removal",
                     "needs three picked points, " + std::to_string(picks_.size()) + " picked");
  auto v = [](const Pick& p) { return Eigen::Vector3d(p.x_um, p.y_um, p.height_um); };
  const heightfield::Plane plane = heightfield::planeThrough(v(picks_[0]), v(picks_[1]), v(picks_[2]));
  heights_ = heightfield::subtractPlane(heights_, pitch_, plane);
  picks_.clear();
  if (hasProfile_) profile_ = heightfield::profile(heights_, pitch_, profile_.from_um, profile_.to_um);
  rebuild();
  if (hasProfile_) emit profileChanged();
  emit heightsChanged();
  return plane;
}

void HeightView::restoreHeights() {
  if (original_.empty()) return;
  heights_ = original_.clone();
  picks_.clear();
  if (hasProfile_) profile_ = heightfield::profile(heights_, pitch_, profile_.from_um, profile_.to_um);
  rebuild();
  if (hasProfile_) emit profileChanged();
  emit heightsChanged();
}

QColor HeightView::colourForHeight(double height_um) const {
  double rgb[3];
  lut_->GetColor(height_um, rgb);
  return QColor::fromRgbF(float(rgb[0]), float(rgb[1]), float(rgb[2]));
}

// ---- mouse ----

void HeightView::mousePressEvent(QMouseEvent* e) {
  if (e->button() == Qt::LeftButton && tool_ != Tool::Rotate) {
    const auto p = pickAt(e->position());
    if (p && tool_ == Tool::Pick) addPick(*p);
    if (p && tool_ == Tool::Profile) profileStart_ = Eigen::Vector2d(p->x_um, p->y_um);
    e->accept();
    return;
  }
  mouseDown_ = true;
  setInteracting(true);
  VtkView::mousePressEvent(e);
}

void HeightView::mouseMoveEvent(QMouseEvent* e) {
  if (tool_ == Tool::Profile && profileStart_ && (e->buttons() & Qt::LeftButton)) {
    if (const auto p = pickAt(e->position())) setProfileLine(*profileStart_, Eigen::Vector2d(p->x_um, p->y_um));
    e->accept();
    return;
  }
  VtkView::mouseMoveEvent(e);
}

void HeightView::mouseReleaseEvent(QMouseEvent* e) {
  if (e->button() == Qt::LeftButton && tool_ == Tool::Profile && profileStart_) {
    if (const auto p = pickAt(e->position())) setProfileLine(*profileStart_, Eigen::Vector2d(p->x_um, p->y_um));
    profileStart_.reset();
    e->accept();
    return;
  }
  if (e->button() == Qt::LeftButton && tool_ == Tool::Pick) {
    e->accept();
    return;
  }
  VtkView::mouseReleaseEvent(e);
  if (mouseDown_ && e->buttons() == Qt::NoButton) {
    mouseDown_ = false;
    setInteracting(false);
  }
}

void HeightView::wheelEvent(QWheelEvent* e) {
  VtkView::wheelEvent(e);
  renderer()->ResetCameraClippingRange();
}

}  // namespace md::widgets
