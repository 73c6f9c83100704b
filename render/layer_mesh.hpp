// The VTK pieces every world-space layer is made of: one polydata + mapper + actor, colours per
// point (direct RGB) or one colour for the actor, unlit, at the layer's depth. The layers write
// the float point array in place between frames instead of building new polydata.
#pragma once

#include <vtkActor.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <optional>

#include "render/colour.hpp"

class vtkCellArray;
class vtkRenderer;

namespace granbend::render {

struct Mesh {
  vtkSmartPointer<vtkPoints> points;
  vtkSmartPointer<vtkUnsignedCharArray> colours;  // null: the actor's colour
  vtkSmartPointer<vtkPolyData> poly;
  vtkSmartPointer<vtkActor> actor;

  float* xyz() { return static_cast<float*>(points->GetVoidPointer(0)); }
  void modified() {
    points->Modified();
    if (colours) colours->Modified();
    poly->Modified();
  }
};

/// `points` may be shared with another mesh (the particle edges use the fills' points).
Mesh make_mesh(vtkPoints* points, vtkCellArray* polys, vtkCellArray* lines, bool per_point_colours, double z);

/// `n` points stored as floats (what the layers write in place).
vtkSmartPointer<vtkPoints> float_points(vtkIdType n);

/// An RGB array named "colour" of `n` tuples.
vtkSmartPointer<vtkUnsignedCharArray> colour_array(vtkIdType n);

inline void set_rgb(unsigned char* p, Rgb8 c) {
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

inline void write_point(float*& d, double x, double y, float z = 0.0f) {
  d[0] = static_cast<float>(x);
  d[1] = static_cast<float>(y);
  d[2] = z;
  d += 3;
}

void set_actor_colour(vtkActor* actor, Rgb8 c);

/// Removes the mesh's actor from `renderer` and forgets the mesh.
void drop_mesh(vtkRenderer& renderer, std::optional<Mesh>& m);

}  // namespace granbend::render
