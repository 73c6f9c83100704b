// The damping options of the preset schema against closed forms: global viscous damping as
// exp(-c t) decay of translation and spin (leapfrog: (1 - c dt) per step), the tangential dashpot
// as a damped oscillator of the contact's tangential motion (sticking oblique impact), and normal
// damping together with sliding as the rigid-body Coulomb impulse mu (1 + e) m* v_n with the
// spring-dashpot restitution e (the sliding friction follows the damped normal force).
#include <gtest/gtest.h>

#include <cmath>

#include "app/preset.hpp"
#include "engine/energy_budget.hpp"
#include "engine/world.hpp"

using namespace granbend;

namespace {

// Disk 0 at rest at the origin; disk 1 (same size) approaches from +x with normal speed vn and
// tangential (+y) speed vt, starting just out of contact (as tests/test_impact.cpp).
World impact(double vn, double vt, const ContactLaw& law, double size, double gap = 1e-6) {
  World w;
  w.params.law = law;
  w.params.damping = DampingStyle::None;
  w.params.time_step_factor = 0.002;
  w.cell.periodic = false;
  const int disk = add_shape(w, ShapeSpec{});
  add_particle(w, disk, size, {0.0, 0.0}, 0.0);
  add_particle(w, disk, size, {size * (1.0 + gap), 0.0}, 0.0);
  w.particles.vx[1] = -vn;
  w.particles.vy[1] = vt;
  update_time_step(w);
  return w;
}

void run_collision(World& w) {
  bool touched = false;
  for (int k = 0; k < 10'000'000; ++k) {
    step(w);
    if (!w.contacts.empty()) touched = true;
    else if (touched) return;
  }
  FAIL() << "the disks never separated";
}

// Normal restitution of the linear spring-dashpot with the no-tension condition (Schwager &
// Poeschel 2007): the force k delta + c delta' vanishes first where tan(w t) = 2 a w / (a^2 - w^2).
double restitution_without_tension(double zeta) {
  const double w0 = 1.0, a = zeta * w0, w = w0 * std::sqrt(1.0 - zeta * zeta);  // time in units of 1/w0
  const double t_end = (kPi + std::atan(2.0 * a * w / (a * a - w * w))) / w;
  return -std::exp(-a * t_end) * (std::cos(w * t_end) - (a / w) * std::sin(w * t_end));
}

}  // namespace

TEST(Damping, ViscousDecayOfTranslationAndSpin) {
  // "damping": "viscous" (F <- F - c m v, T <- T - c I w) on a free disk: v and w both decay as
  // exp(-c t); leapfrog's exact discrete form is (1 - c dt)^n (measured to round-off).
  const Preset preset = parse_preset(R"({"integration": {"damping": "viscous", "damping_coefficient": 0.01}})", "p.json");
  ASSERT_EQ(preset.world.damping, DampingStyle::GlobalViscous);
  World w;
  w.params = preset.world;
  w.cell.periodic = false;
  add_particle(w, add_shape(w, ShapeSpec{}), 1.7, {0.0, 0.0}, 0.0);
  update_time_step(w);
  const double c = 0.01, v0 = 1e-3, w0 = 4e-3;
  w.particles.vx[0] = v0;
  w.particles.vy[0] = -2.0 * v0;
  w.particles.w[0] = w0;
  const int steps = 3000;
  run(w, steps);
  const double discrete = std::pow(1.0 - c * w.dt, steps), t = steps * w.dt;
  EXPECT_NEAR(w.particles.vx[0] / v0, discrete, 1e-13);
  EXPECT_NEAR(w.particles.vy[0] / (-2.0 * v0), discrete, 1e-13);
  EXPECT_NEAR(w.particles.w[0] / w0, discrete, 1e-13);
  // The continuous decay exp(-c t): (1 - c dt)^n differs from it by n (c dt)^2 / 2 at first order.
  EXPECT_NEAR(discrete, std::exp(-c * t), std::exp(-c * t) * steps * c * c * w.dt * w.dt);
  EXPECT_LT(discrete, 0.5);  // the decay is real: c t = 3000 c dt
}

TEST(Damping, TangentialDashpotIsADampedOscillatorOfTheContactSlip) {
  // Sticking oblique impact (mu huge) of two equal disks of size 1.6, kt = kn / 2, tangential
  // damping ratio 0.15 (c_t = 2 zeta sqrt(m* kt), m* = m / 2): the contact's tangential slip xi obeys
  // m_t xi'' + c_t xi' + kt xi = 0 with 1/m_t = 2/m + 2 r^2/I = 6/m, from xi' = vt at the touch
  // for the normal contact time pi sqrt(m* / kn) (normal dashpot off). Then
  // xi'(T) = vt e^{-a T} (cos wd T - (a / wd) sin wd T), a = c_t / (2 m_t), wd^2 = kt/m_t - a^2.
  ContactLaw law;
  law.kn = 2.0;
  law.kt = 1.0;
  law.mu = 1000.0;
  law.tangential_damping_ratio = 0.15;
  const double vn = 1e-3, vt = 0.3e-3, size = 1.6;
  World w = impact(vn, vt, law, size);
  run_collision(w);
  const Particles& p = w.particles;
  const double m = p.mass[0], r = 0.5 * size, inertia = p.inertia[0];
  EXPECT_NEAR(inertia, 0.5 * m * r * r, 1e-12 * inertia);  // a uniform disk, I = m r^2 / 2
  const double m_star = 0.5 * m, m_t = 1.0 / (2.0 / m + 2.0 * r * r / inertia);
  const double c_t = 2.0 * law.tangential_damping_ratio * std::sqrt(m_star * law.kt);
  const double a = c_t / (2.0 * m_t), wd = std::sqrt(law.kt / m_t - a * a);
  const double t_contact = kPi * std::sqrt(m_star / law.kn);
  const double expected = vt * std::exp(-a * t_contact) * (std::cos(wd * t_contact) - a / wd * std::sin(wd * t_contact));
  const double slip = (p.vy[1] - p.w[1] * r) - (p.vy[0] + p.w[0] * r);
  // Measured |slip - expected| = 1.5e-3 vt (the normal's rotation during the contact, O(dt) onsets).
  EXPECT_NEAR(slip, expected, 0.005 * vt);
  EXPECT_GT(std::abs(slip - vt * std::cos(std::sqrt(law.kt / m_t) * t_contact)), 0.05 * vt);  // the dashpot matters
  // Momentum is conserved (the dashpot is an internal force), and the energy budget closes with
  // the dashpot's share (its power -F_d v_t).
  EXPECT_NEAR(p.mass[0] * p.vy[0] + p.mass[1] * p.vy[1], m * vt, 1e-15);
  const EnergyBudget b = energy_budget(w);
  EXPECT_GT(b.contact_damping, 0.01 * b.initial);  // measured 1.2e-2 of the impact energy
  EXPECT_LT(std::abs(b.residual()), 1e-4 * b.initial);  // measured 9.5e-6
}

TEST(Damping, NormalDashpotWithSlidingGivesTheCoulombImpulseOfTheDampedImpact) {
  // Sliding throughout (vt > 6 mu vn), normal damping ratio 0.3: the normal impulse is
  // J_n = m* (1 + e) vn with e the spring-dashpot restitution without tension, and Coulomb's law on
  // the total (damped) normal force gives the tangential impulse mu J_n: rigid-body impact theory.
  ContactLaw law;
  law.mu = 0.4;
  law.kn = law.kt = 1e6;  // stiff: the normal hardly turns during the contact (the rigid-body limit)
  law.normal_damping_ratio = 0.3;
  // Two departures from rigid-body theory, both small here: the tangential spring reaches the cap
  // mu fn within t_b = mu c vn / (kt vt) of the touch (the dashpot's c vn is there at once), losing
  // mu c vn t_b / 2 = 2 zeta^2 mu (vn / vt) / (1 + e) of mu J_n (1.2e-3); and the normal turns by
  // vt T / D during the contact time T, which adds vt^2 T / D to the approach speed (3e-4 of vn).
  const double vn = 1e-4, vt = 4e-3;
  World w = impact(vn, vt, law, 1.0, 1e-9);
  run_collision(w);
  const Particles& p = w.particles;
  const double m = p.mass[0], r = 0.5, e = restitution_without_tension(law.normal_damping_ratio);
  const double jn = 0.5 * m * (1.0 + e) * vn, jt = law.mu * jn;
  // Measured: restitution 4.7e-4 (absolute), tangential impulse 1.03e-3 (relative) from these.
  EXPECT_NEAR((p.vx[1] - p.vx[0]) / vn, e, 2e-3);
  EXPECT_NEAR(p.vy[0], jt / m, 3e-3 * jt / m);
  EXPECT_NEAR(p.vy[1], vt - jt / m, 3e-3 * jt / m);
  EXPECT_NEAR(p.w[1], jt * r / p.inertia[1], 3e-3 * jt * r / p.inertia[1]);
  // The energy that went: sliding friction plus the normal dashpot, and the budget closes.
  const EnergyBudget b = energy_budget(w);
  EXPECT_GT(b.friction, 0.0);
  EXPECT_GT(b.contact_damping, 0.0);
  EXPECT_LT(std::abs(b.residual()), 2e-6 * b.initial);  // measured 2.1e-7
}

TEST(Damping, LocalDampingTakesAlphaOfTheNetTorque) {
  // Cundall's local damping T <- T - alpha |T| sign(w) (physics.md): a disk resting on a held one
  // (frictionless, its position held: the contact force makes it a loaded particle) under a constant
  // torque T from rest spins up at (1 - alpha) T / I once its spin has a sign (the first step, from
  // w = 0, is undamped): w_n = (1 + (n - 1)(1 - alpha)) T dt / I, exactly.
  World w;
  w.params.law.mu = 0.0;
  w.cell.periodic = false;
  const int disk = add_shape(w, ShapeSpec{});
  add_particle(w, disk, 1.0, {0.0, 0.0}, 0.0);
  add_particle(w, disk, 1.4, {0.0, 1.2 - 1e-3}, 0.0);
  update_time_step(w);
  Particles& p = w.particles;
  p.dof[0] = kPrescribedX | kPrescribedY | kPrescribedRotation;
  p.dof[1] = kPrescribedX | kPrescribedY;
  const double torque = 2e-4, alpha = w.params.damping_coefficient;
  p.tz_ext[1] = torque;
  const int steps = 400;
  run(w, steps);
  ASSERT_EQ(w.contacts.size(), 1u);
  const double expected = (1.0 + (steps - 1) * (1.0 - alpha)) * torque * w.dt / p.inertia[1];
  EXPECT_NEAR(p.w[1], expected, 1e-12 * expected);
}

TEST(Damping, LocalDampingTakesAlphaOfEachForceComponent) {
  // The same per degree of freedom for translation: a disk pressed sideways onto a held one (the
  // contact along x, its x held) pulled along y by F: v_y grows at (1 - alpha) F / m, damped by
  // alpha |F_y|, not by the contact's |F_x| = kn delta. Over 10 steps the disk moves by y ~ 4.5e-5,
  // the normal turns by y / D and the contact adds kn delta y / D to F_y (3e-4 of F at the end):
  // measured 1.3e-4.
  World w;
  w.params.law.mu = 0.0;
  w.cell.periodic = false;
  const int disk = add_shape(w, ShapeSpec{});
  add_particle(w, disk, 1.0, {0.0, 0.0}, 0.0);
  add_particle(w, disk, 1.0, {1.0 - 2e-3, 0.0}, 0.0);
  update_time_step(w);
  Particles& p = w.particles;
  p.dof[0] = kPrescribedX | kPrescribedY | kPrescribedRotation;
  p.dof[1] = kPrescribedX | kPrescribedRotation;
  const double force = 3e-4, alpha = w.params.damping_coefficient;  // F != kn delta = 2e-3
  p.fy_ext[1] = force;
  const int steps = 10;
  run(w, steps);
  const double expected = (1.0 + (steps - 1) * (1.0 - alpha)) * force * w.dt / p.mass[1];
  EXPECT_NEAR(p.vy[1], expected, 5e-4 * expected);
}

TEST(Damping, PresetKeysReachTheContactLaw) {
  // The schema's contact damping keys are the law's ratios (docs/presets.md).
  const Preset p = parse_preset(R"({"contact": {"normal_damping_ratio": 0.2, "tangential_damping_ratio": 0.35}})", "p.json");
  EXPECT_EQ(p.world.law.normal_damping_ratio, 0.2);
  EXPECT_EQ(p.world.law.tangential_damping_ratio, 0.35);
}
