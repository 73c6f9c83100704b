// The periodic cell: images, affine deformation, servo and strain control.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/biaxial_loading.hpp"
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

// The initial loading on its own time step (BiaxialLoadingParams::time_step_factor): twice the
// world's dt takes half the steps; the servo's time constant and the curve's interval keep their
// time (an elastic lattice whose sigma_22 is servoed to twice its pressure halves its error at the
// same time), and every state is handed out, and the world left, at the world's own dt.
TEST(PeriodicCell, BiaxialLoadingOnItsOwnTimeStepKeepsTheServosTime) {
  WorldParams params;
  params.law.mu = 10.0;
  const World start = make_hex_lattice(8, 8, 1.0, 1e-3, params);
  BiaxialLoadingParams bp;
  bp.pressure = 2e-3;
  bp.strain_rate = 1e-6;
  bp.save_strains = {0.0, 2e-4, 5e-4};
  bp.servo_response_steps = 4000;  // (tau about 350 time units, resolved by the curve's 100 steps)
  bp.record_interval = 100;
  struct Run {
    BiaxialResult result;
    std::vector<double> state_dt;
    World world;
  };
  const auto load = [&](double factor) {
    Run r{{}, {}, start};
    bp.time_step_factor = factor;
    r.result = run_biaxial_loading(r.world, bp, [&](double, const World& s) { r.state_dt.push_back(s.dt); });
    return r;
  };
  const Run own = load(0.0), twice = load(0.2);
  ASSERT_EQ(twice.state_dt.size(), 3u);
  for (double dt : twice.state_dt) EXPECT_EQ(dt, start.dt);
  EXPECT_EQ(twice.world.dt, start.dt);
  EXPECT_EQ(twice.world.params.time_step_factor, start.params.time_step_factor);
  const double steps_own = static_cast<double>(own.world.step_count - start.step_count);
  const double steps_twice = static_cast<double>(twice.world.step_count - start.step_count);
  EXPECT_NEAR(steps_twice / steps_own, 0.5, 0.01);
  EXPECT_NEAR(static_cast<double>(twice.result.curve.size()), static_cast<double>(own.result.curve.size()), 2.0);
  // The time at which sigma_22's error from the target has halved.
  const auto half_time = [&](const BiaxialResult& r) {
    const double e0 = std::abs(r.curve.front().sigma_22 + bp.pressure);
    for (const BiaxialRecord& p : r.curve)
      if (std::abs(p.sigma_22 + bp.pressure) < 0.5 * e0) return p.time - r.curve.front().time;
    return -1.0;
  };
  const double t_own = half_time(own.result), t_twice = half_time(twice.result);
  ASSERT_GT(t_own, 1000.0 * start.dt);  // (resolved by the curve's points)
  EXPECT_NEAR(t_twice / t_own, 1.0, 0.1) << t_own << " " << t_twice;
}
