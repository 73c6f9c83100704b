#pragma once
// Particle state as structure-of-arrays: the hot loops (collide, integrate)
// stream through these contiguous columns.
#include <cstdint>
#include <vector>

#include "shape.hpp"

namespace granbend {

// Outline circles of one shape (a nobby with 12 satellites has 13).
inline constexpr int kMaxCirclesPerShape = 16;

// Degrees of freedom whose velocity is prescribed by a boundary (Eqs. 1-2 fix
// the side particles' horizontal motion and rotation); the integrator leaves
// those velocities as the boundary set them and the net contact force on them
// is the restraining reaction.
enum DofFlags : std::uint8_t {
  kDofFree = 0,
  kPrescribedX = 1u << 0,
  kPrescribedY = 1u << 1,
  kPrescribedRotation = 1u << 2,
};

struct Particles {
  // Static per particle (set at creation).
  std::vector<std::uint8_t> shape;    // index into World::shapes
  std::vector<double> size;           // equivalent diameter (lengths of the template scale by it)
  std::vector<double> mass, inertia;  // mass = density * area; inertia = density * polar moment
  std::vector<double> inv_mass, inv_inertia;
  std::vector<double> bound_radius;
  std::vector<std::uint32_t> circle_begin, circle_count;  // into World::circles
  // Dynamic state.
  std::vector<double> x, y, theta;   // centroid and orientation
  std::vector<double> vx, vy, w;     // velocity (non-affine part in a deforming cell), spin
  std::vector<double> fx, fy, tz;    // net force and torque of the last force evaluation
  std::vector<double> fx_ext, fy_ext, tz_ext;  // external loads (membrane pressure, etc.)
  std::vector<std::uint8_t> dof;     // DofFlags
  std::vector<double> cos_theta, sin_theta;  // cached per step (orientation_trig.hpp; a world of disks only: as added)

  std::size_t count() const { return x.size(); }
};

// Outline circles of all particles, in the order of their owners.
struct Circles {
  std::vector<std::uint32_t> owner;
  std::vector<double> bx, by, radius;  // body frame, scaled by the owner's size
  std::vector<std::int32_t> group;     // history group within the owner
  std::vector<std::uint32_t> arc_begin, arc_count;
  std::vector<double> wx, wy;          // world centre, updated each step
  std::size_t count() const { return owner.size(); }
};

// Arcs of the outline circles. A direction n (unit, body frame) lies on the arc
// when n . mid >= cos_half; a full circle has cos_half = -2 (sin_half = 0).
struct Arcs {
  std::vector<double> mid_x, mid_y, cos_half, sin_half;
  std::size_t count() const { return mid_x.size(); }
};

}  // namespace granbend
