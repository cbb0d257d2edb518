// The exported meshes opened by another library: VTK's vtkPLYReader, vtkSTLReader and vtkOBJReader
// (what ParaView uses), checked against the session's heights, normals and counts.
#include <gtest/gtest.h>

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkOBJReader.h>
#include <vtkPLYReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSTLReader.h>

#include "core/export/export.hpp"
#include "export/export_fixture.hpp"

using namespace md;
using namespace md::exporting;
using namespace md::test_export;

TEST(ExportVtk, PlyStlAndObjOpenInVtk) {
  TempDir t;
  const Session s = makeSession(t.path / "S", true, true);
  const cv::Mat n = s.readResultExr("normals");
  ExportOptions o;
  o.format = Format::Ply;
  exportSession(s, t.path / "m.ply", o);
  vtkNew<vtkPLYReader> ply;
  ply->SetFileName((t.path / "m.ply").c_str());
  ply->Update();
  vtkPolyData* p = ply->GetOutput();
  ASSERT_EQ(p->GetNumberOfPoints(), W * H);
  EXPECT_EQ(p->GetNumberOfPolys(), 2 * (W - 1) * (H - 1));
  double x[3];
  p->GetPoint(6 * W + 11, x);
  EXPECT_NEAR(x[0], (11 + 0.5 - W * 0.5) * kPitch, 1e-5);
  EXPECT_NEAR(x[1], (H * 0.5 - 6 - 0.5) * kPitch, 1e-5);
  EXPECT_NEAR(x[2], heightAt(6, 11), 1e-5);
  ASSERT_NE(p->GetPointData()->GetNormals(), nullptr);
  double nn[3];
  p->GetPointData()->GetNormals()->GetTuple(6 * W + 11, nn);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(nn[k], n.at<cv::Vec3f>(6, 11)[k], 1e-6);
  ASSERT_NE(p->GetPointData()->GetScalars(), nullptr);
  EXPECT_EQ(p->GetPointData()->GetScalars()->GetNumberOfComponents(), 3);

  o.format = Format::Stl;
  exportSession(s, t.path / "m.stl", o);
  vtkNew<vtkSTLReader> stl;
  stl->SetFileName((t.path / "m.stl").c_str());
  stl->Update();
  EXPECT_EQ(stl->GetOutput()->GetNumberOfPolys(), 2 * (W - 1) * (H - 1));
  EXPECT_EQ(stl->GetOutput()->GetNumberOfPoints(), W * H);  // merged shared vertices
  double b[6];
  stl->GetOutput()->GetBounds(b);
  EXPECT_NEAR(b[1] - b[0], (W - 1) * kPitch, 1e-4);
  EXPECT_NEAR(b[3] - b[2], (H - 1) * kPitch, 1e-4);

  o.format = Format::Obj;
  o.decimate = 2;
  exportSession(s, t.path / "m.obj", o);
  vtkNew<vtkOBJReader> obj;
  obj->SetFileName((t.path / "m.obj").c_str());
  obj->Update();
  const int gw = (W - 1) / 2 + 1, gh = (H - 1) / 2 + 1;
  vtkPolyData* q = obj->GetOutput();
  EXPECT_EQ(q->GetNumberOfPolys(), 2 * (gw - 1) * (gh - 1));
  ASSERT_EQ(q->GetNumberOfPoints(), gw * gh);
  ASSERT_NE(q->GetPointData()->GetTCoords(), nullptr);
  ASSERT_NE(q->GetPointData()->GetNormals(), nullptr);
  q->GetPoint(3 * gw + 5, x);  // pixel (6, 10)
  EXPECT_NEAR(x[0], (10 + 0.5 - W * 0.5) * kPitch, 1e-5);
  EXPECT_NEAR(x[2], heightAt(6, 10), 1e-5);
}
