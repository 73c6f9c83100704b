// The periodic cell: images, affine deformation, servo and strain control.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/packing.hpp"
#include "engine/relax.hpp"
#include "engine/stress.hpp"

using namespace granbend;

namespace {
World two_disks(Vec2 a, Vec2 b, double side) {
  World w;
  w.params.damping = DampingStyle::None;
  w.cell.periodic = true;
  w.cell.lx = w.cell.ly = side;
  const int disk = add_shape(w, ShapeSpec{});
  add_particle(w, disk, 1.0, a, 0.0);
  add_particle(w, disk, 1.2, b, 0.0);
  update_time_step(w);
  return w;
}
}  // namespace

TEST(PeriodicCell, PairAcrossTheEdgeFeelsTheSameForceAsInside) {
  const double side = 10.0, overlap = 1e-3, reach = 0.5 + 0.6 - overlap;
  const Vec2 dir = Vec2(1.0, 0.3).normalized();
  World inside = two_disks({5.0, 5.0}, Vec2(5.0, 5.0) + reach * dir, side);
  // Same pair, straddling the corner: j's image lies across both edges.
  World across = two_disks({side - 0.2, side - 0.1}, Vec2(side - 0.2, side - 0.1) + reach * dir - Vec2(side, side), side);
  for (World* w : {&inside, &across}) {
    update_geometry(*w);
    update_pairs(*w);
    collide(*w);
  }
  ASSERT_EQ(inside.contacts.size(), 1u);
  ASSERT_EQ(across.contacts.size(), 1u);
  EXPECT_NEAR(across.contacts[0].overlap, overlap, 1e-12);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(across.particles.fx[k], inside.particles.fx[k], 1e-14);
    EXPECT_NEAR(across.particles.fy[k], inside.particles.fy[k], 1e-14);
  }
  EXPECT_NEAR(inside.particles.fx[1], 1.0 * overlap * dir.x(), 1e-14);  // f = kn * overlap along the normal
  const Mat2 s_in = cell_stress(inside), s_across = cell_stress(across);
  EXPECT_LT((s_in - s_across).norm(), 1e-15);
}

TEST(PeriodicCell, StrainRateAxisFollowsItsEngineeringRate) {
  World w = make_hex_lattice(8, 8, 1.0, 1e-3, WorldParams{});
  const double l0 = w.cell.lx, rate = -1e-4;
  CellControl control{strain_rate_axis(rate), AxisControl{}};
  const std::uint64_t steps = 2000;
  advance(w, steps, &control);
  // L = L0 (1 + rate t); the rate is reapplied every kCellControlInterval steps.
  EXPECT_NEAR(w.cell.lx / l0, 1.0 + rate * w.time, 1e-9);
  EXPECT_DOUBLE_EQ(w.cell.ly, make_hex_lattice(8, 8, 1.0, 1e-3, WorldParams{}).cell.ly);
}

TEST(PeriodicCell, ServoReachesTheTargetStress) {
  WorldParams params;
  params.law.mu = 10.0;
  World w = make_hex_lattice(8, 8, 1.0, 1e-3, params);
  const double target = -2e-3;  // twice the initial pressure
  CellControl control{stress_axis(target, 1e-3), stress_axis(target, 1e-3)};
  RelaxCriterion crit;
  crit.stress_error = 1e-4;
  crit.force_ratio = 1e-6;
  const RelaxResult r = relax(w, crit, &control);
  ASSERT_TRUE(r.converged);
  const Mat2 s = cell_stress(w);
  EXPECT_NEAR(s(0, 0), target, 1e-4 * std::abs(target));
  EXPECT_NEAR(s(1, 1), target, 1e-4 * std::abs(target));
}
