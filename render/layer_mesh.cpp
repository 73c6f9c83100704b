#include "render/layer_mesh.hpp"

#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

namespace granbend::render {

vtkSmartPointer<vtkUnsignedCharArray> colour_array(vtkIdType n) {
  auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
  a->SetName("colour");
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(n);
  return a;
}

Mesh make_mesh(vtkPoints* points, vtkCellArray* polys, vtkCellArray* lines, bool per_point_colours, double z) {
  Mesh m;
  m.points = points;
  m.poly = vtkSmartPointer<vtkPolyData>::New();
  m.poly->SetPoints(points);
  if (polys != nullptr) m.poly->SetPolys(polys);
  if (lines != nullptr) m.poly->SetLines(lines);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(m.poly);
  if (per_point_colours) {
    m.colours = colour_array(points->GetNumberOfPoints());
    m.poly->GetPointData()->SetScalars(m.colours);
    mapper->SetColorModeToDirectScalars();
    mapper->SetScalarModeToUsePointData();
    mapper->ScalarVisibilityOn();
  } else {
    mapper->ScalarVisibilityOff();
  }
  m.actor = vtkSmartPointer<vtkActor>::New();
  m.actor->SetMapper(mapper);
  m.actor->GetProperty()->LightingOff();
  m.actor->SetPosition(0.0, 0.0, z);
  m.actor->PickableOff();
  return m;
}

vtkSmartPointer<vtkPoints> float_points(vtkIdType n) {
  auto p = vtkSmartPointer<vtkPoints>::New();
  p->SetDataTypeToFloat();
  p->SetNumberOfPoints(n);
  return p;
}

void set_actor_colour(vtkActor* actor, Rgb8 c) {
  actor->GetProperty()->SetColor(c.r / 255.0, c.g / 255.0, c.b / 255.0);
}

void drop_mesh(vtkRenderer& renderer, std::optional<Mesh>& m) {
  if (m) renderer.RemoveActor(m->actor);
  m.reset();
}

}  // namespace granbend::render
