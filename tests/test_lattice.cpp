// Love-Weber stress of a regular hexagonal lattice of equal disks under a
// small affine strain, against its analytic elastic moduli (physics.md):
// lambda = (sqrt3/4)(kn - kt), mu = (sqrt3/4)(kn + kt), independent of the disk size.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/packing.hpp"
#include "engine/relax.hpp"
#include "engine/stress.hpp"

using namespace granbend;

namespace {
struct Moduli {
  double lambda, mu;
};
Moduli hex_moduli(double kn, double kt) {
  return {std::sqrt(3.0) / 4.0 * (kn - kt), std::sqrt(3.0) / 4.0 * (kn + kt)};
}

// Applies a strain increment eps to one axis of the cell over `steps` steps
// and returns the stress change.
Mat2 stress_increment(World& w, int axis, double eps, int steps) {
  step(w);
  const Mat2 before = cell_stress(w);
  const double rate = eps / (steps * w.dt);
  (axis == 0 ? w.cell.lx_rate : w.cell.ly_rate) = rate * (axis == 0 ? w.cell.lx : w.cell.ly);
  run(w, static_cast<std::uint64_t>(steps));
  w.cell.lx_rate = w.cell.ly_rate = 0.0;
  run(w, 2);  // contacts now describe the strained configuration
  return cell_stress(w) - before;
}
}  // namespace

TEST(HexLattice, IncrementalStressMatchesAnalyticModuli) {
  for (double kt : {1.0, 0.5}) {
    for (double size : {1.0, 2.5}) {
      WorldParams params;
      params.law.kt = kt;
      params.law.mu = 100.0;  // 60-degree contacts would slide at mu = 0.5 (physics.md)
      params.damping = DampingStyle::None;
      World w = make_hex_lattice(8, 10, size, 1e-4 * size, params);
      const double eps = -1e-6;
      const Mat2 d = stress_increment(w, 0, eps, 50);
      const Moduli m = hex_moduli(1.0, kt);
      // Uniaxial strain along x: d sigma_11 = (lambda + 2 mu) eps, d sigma_22 = lambda eps.
      EXPECT_NEAR(d(0, 0) / eps, m.lambda + 2.0 * m.mu, 2e-3 * (m.lambda + 2 * m.mu)) << "kt " << kt << " size " << size;
      EXPECT_NEAR(d(1, 1) / eps, m.lambda, 2e-3 * (m.lambda + 2 * m.mu)) << "kt " << kt << " size " << size;
      EXPECT_NEAR(d(0, 1), 0.0, 1e-12);
      // An affinely strained Bravais lattice stays in equilibrium: nothing moves.
      EXPECT_LT(measure_equilibrium(w).force_ratio, 1e-6);
    }
  }
}

TEST(HexLattice, YoungsModulusUnderLateralServoIsSqrt3TimesK) {
  // The 2D Young's modulus E = 2 sqrt3 kn (kn + kt) / (3 kn + kt) (sqrt3 k for kn = kt):
  // strain x while the servo holds sigma_22 at its initial value.
  WorldParams params;
  params.law.mu = 100.0;
  World w = make_hex_lattice(8, 10, 1.0, 1e-4, params);
  step(w);
  const Mat2 s0 = cell_stress(w);
  CellControl control{strain_rate_axis(-1e-7 / (200 * w.dt)), stress_axis(s0(1, 1), 1e-4)};
  const double l0 = w.cell.lx;
  advance(w, 200, &control);
  control.x = AxisControl{};
  RelaxCriterion crit;
  crit.force_ratio = 1e-7;
  crit.stress_error = 1e-6;
  ASSERT_TRUE(relax(w, crit, &control).converged);
  const Mat2 s1 = cell_stress(w);
  const double eps = w.cell.lx / l0 - 1.0;
  EXPECT_NEAR((s1(0, 0) - s0(0, 0)) / eps, std::sqrt(3.0), 5e-3 * std::sqrt(3.0));
}
