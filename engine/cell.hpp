#pragma once
// The simulation cell: a deformable rectangular periodic cell [0,Lx) x [0,Ly),
// or open space (flexible boundaries). The cell deforms affinely: each step
// the particle centres are mapped by the cell stretch, and particle velocities
// hold only the non-affine part (the usual DEM periodic-space formulation).
#include "vec2.hpp"

namespace granbend {

struct Cell {
  bool periodic = true;
  double lx = 1.0, ly = 1.0;
  // Rates of change of the cell lengths [length/time]: the velocity gradient
  // of the affine field is diag(lx_rate/lx, ly_rate/ly).
  double lx_rate = 0.0, ly_rate = 0.0;

  double area() const { return lx * ly; }
  double strain_rate_x() const { return lx_rate / lx; }
  double strain_rate_y() const { return ly_rate / ly; }
  // Affine velocity of a point at separation d (Eulerian velocity gradient).
  Vec2 affine_velocity(const Vec2& d) const { return {strain_rate_x() * d.x(), strain_rate_y() * d.y()}; }
};

}  // namespace granbend
