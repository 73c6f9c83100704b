// Conservation laws and determinism of the integrator.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "engine/equilibrium.hpp"
#include "engine/packing.hpp"
#include "engine/random.hpp"

using namespace granbend;

namespace {
// A loose gas of mixed shapes with random velocities in a fixed periodic cell.
World mixed_gas(double mu, std::uint64_t seed, double time_step_factor = 0.1) {
  World w;
  w.params.law.mu = mu;
  w.params.time_step_factor = time_step_factor;
  w.params.damping = DampingStyle::None;
  w.cell.periodic = true;
  w.cell.lx = w.cell.ly = 16.0;
  ShapeSpec oval, nobby;
  oval.kind = ShapeKind::Oval;
  nobby.kind = ShapeKind::Nobby;
  const int shapes[] = {add_shape(w, ShapeSpec{}), add_shape(w, oval), add_shape(w, nobby)};
  Random rng(seed);
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 10; ++c) {
      const std::uint32_t k = add_particle(w, shapes[(r + c) % 3], rng.uniform(0.7, 1.3),
                                           {1.6 * c + 0.8, 1.6 * r + 0.8}, rng.uniform(0, 2 * kPi));
      w.particles.vx[k] = rng.uniform(-1e-2, 1e-2);
      w.particles.vy[k] = rng.uniform(-1e-2, 1e-2);
      w.particles.w[k] = rng.uniform(-1e-2, 1e-2);
    }
  update_time_step(w);
  return w;
}
Vec2 momentum(const World& w) {
  Vec2 p = Vec2::Zero();
  for (std::size_t i = 0; i < w.particles.count(); ++i)
    p += w.particles.mass[i] * Vec2(w.particles.vx[i], w.particles.vy[i]);
  return p;
}
}  // namespace

TEST(Conservation, MomentumWithoutDamping) {
  World w = mixed_gas(0.5, 7);
  const Vec2 p0 = momentum(w);
  std::size_t contacts = 0;
  for (int k = 0; k < 20000; ++k) {
    step(w);
    contacts += w.contacts.size();
  }
  ASSERT_GT(contacts, 1000u);  // the gas did collide
  EXPECT_LT((momentum(w) - p0).norm(), 1e-14);
}

namespace {
double worst_energy_error(double time_step_factor, std::size_t* contact_count) {
  World w = mixed_gas(0.0, 11, time_step_factor);  // frictionless: the contact law is conservative
  step(w);
  const EnergyMeasure e0 = measure_energy(w);
  const double total0 = e0.kinetic + e0.elastic;
  double worst = 0.0;
  std::size_t contacts = 0;
  const int steps = static_cast<int>(40000 * 0.05 / time_step_factor);
  for (int k = 0; k < steps; ++k) {
    step(w);
    contacts += w.contacts.size();
    const EnergyMeasure e = measure_energy(w);
    worst = std::max(worst, std::abs(e.kinetic + e.elastic - total0) / total0);
  }
  *contact_count = contacts;
  return worst;
}
}  // namespace

TEST(Conservation, BoundedEnergyDriftForElasticAssembly) {
  std::size_t contacts = 0;
  const double coarse = worst_energy_error(0.05, &contacts);
  ASSERT_GT(contacts, 1000u);  // the gas did collide
  // Leapfrog's energy error is a bounded fluctuation (staggered velocities),
  // not a drift, over many collisions of circles, ovals and nobbies.
  EXPECT_LT(coarse, 3e-3);
}

TEST(Determinism, SameSeedGivesBitwiseIdenticalStates) {
  PackingParams pp;
  pp.count = 48;
  pp.seed = 3;
  pp.shape.kind = ShapeKind::Oval;
  pp.relax.force_ratio = 1e-3;
  World a = make_isotropic_packing(pp, WorldParams{});
  World b = make_isotropic_packing(pp, WorldParams{});
  ASSERT_EQ(a.particles.count(), b.particles.count());
  EXPECT_EQ(a.step_count, b.step_count);
  EXPECT_EQ(0, std::memcmp(a.particles.x.data(), b.particles.x.data(), a.particles.count() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(a.particles.theta.data(), b.particles.theta.data(), a.particles.count() * sizeof(double)));
  pp.seed = 4;
  World c = make_isotropic_packing(pp, WorldParams{});
  EXPECT_NE(a.particles.x[0], c.particles.x[0]);  // and the seed matters
}
