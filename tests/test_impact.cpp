// Two-disk collisions against analytic solutions: the linear spring's contact
// time pi sqrt(m*/k), the spring-dashpot restitution with the no-tension
// condition (Schwager & Poeschel 2007), oblique impact in the sliding regime
// (rigid-body impact theory with Coulomb friction) and in the sticking regime
// (tangential spring oscillation, Walton 1993 / Schaefer et al. 1996).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/world.hpp"

using namespace granbend;

namespace {

struct Impact {
  World world;
  double m = 0, r = 0, inertia = 0;
};

// Disk 0 at rest at the origin; disk 1 approaches from +x with normal speed vn
// and tangential (+y) speed vt, starting just out of contact.
Impact make_impact(double vn, double vt, ContactLaw law) {
  Impact s;
  s.world.params.law = law;
  s.world.params.damping = DampingStyle::None;
  s.world.params.time_step_factor = 0.002;
  s.world.cell.periodic = false;
  const int disk = add_shape(s.world, ShapeSpec{});
  add_particle(s.world, disk, 1.0, {0.0, 0.0}, 0.0);
  add_particle(s.world, disk, 1.0, {1.0 + 1e-6, 0.0}, 0.0);
  s.world.particles.vx[1] = -vn;
  s.world.particles.vy[1] = vt;
  update_time_step(s.world);
  s.m = s.world.particles.mass[0];
  s.r = 0.5;
  s.inertia = s.world.particles.inertia[0];
  return s;
}

// Runs until the disks have separated; returns the time spent in contact.
double run_collision(World& w) {
  double in_contact = 0.0;
  bool touched = false;
  for (int k = 0; k < 10'000'000; ++k) {
    step(w);
    if (!w.contacts.empty()) {
      touched = true;
      in_contact += w.dt;
    } else if (touched) {
      break;
    }
  }
  return in_contact;
}

}  // namespace

TEST(Impact, NormalContactTimeAndElasticRestitution) {
  ContactLaw law;
  law.kn = 1.0;
  const double vn = 1e-3;
  Impact s = make_impact(vn, 0.0, law);
  const double contact_time = run_collision(s.world);
  const double m_eff = s.m / 2.0;
  EXPECT_NEAR(contact_time, kPi * std::sqrt(m_eff / law.kn), 2.0 * s.world.dt);  // half period of the spring
  const double v_rel = s.world.particles.vx[1] - s.world.particles.vx[0];
  EXPECT_NEAR(v_rel / vn, 1.0, 1e-3);  // undamped: e = 1
  // Momentum: equal masses exchange velocities.
  EXPECT_NEAR(s.world.particles.vx[0], -vn, 1e-3 * vn);
  EXPECT_NEAR(s.world.particles.vx[1], 0.0, 1e-3 * vn);
}

TEST(Impact, DampedRestitutionMatchesSpringDashpotWithoutTension) {
  for (double zeta : {0.05, 0.2, 0.5}) {
    ContactLaw law;
    law.normal_damping_ratio = zeta;
    const double vn = 1e-3;
    Impact s = make_impact(vn, 0.0, law);
    run_collision(s.world);
    // delta(t) = (v0/w) e^{-a t} sin(w t); the force k delta + c delta' first
    // vanishes where delta'' = 0: tan(w t) = 2 a w / (a^2 - w^2).
    const double m_eff = s.m / 2.0, w0 = std::sqrt(law.kn / m_eff);
    const double a = zeta * w0, w = w0 * std::sqrt(1.0 - zeta * zeta);
    const double t_end = (kPi + std::atan(2.0 * a * w / (a * a - w * w))) / w;
    const double rate = (vn / w) * std::exp(-a * t_end) * (w * std::cos(w * t_end) - a * std::sin(w * t_end));
    const double e_expected = -rate / vn;
    const double v_rel = s.world.particles.vx[1] - s.world.particles.vx[0];
    EXPECT_NEAR(v_rel / vn, e_expected, 2e-3) << "zeta = " << zeta;
    EXPECT_LT(v_rel / vn, std::exp(-kPi * zeta / std::sqrt(1 - zeta * zeta)) + 0.2);
  }
}

TEST(Impact, ObliqueSlidingMatchesRigidBodyCoulombImpulse) {
  ContactLaw law;
  law.mu = 0.5;
  // Stiff springs and slow approach keep the normal's rotation during the
  // contact (vt^2 T / vn) negligible, the rigid-body limit.
  law.kn = law.kt = 1e4;
  const double vn = 1e-4, vt = 10e-4;  // 6 mu vn < vt: slides throughout
  Impact s = make_impact(vn, vt, law);
  run_collision(s.world);
  const Particles& p = s.world.particles;
  // Normal impulse J = m* (1 + e) vn = m vn; tangential impulse mu J opposes slip.
  const double jn = s.m * vn, jt = law.mu * jn;
  EXPECT_NEAR(p.vx[1] - p.vx[0], vn, 2e-3 * vn);
  EXPECT_NEAR(p.vy[1], vt - jt / s.m, 1e-3 * vt);
  EXPECT_NEAR(p.vy[0], jt / s.m, 1e-3 * vt);
  // Spin |dw| = J_t r / I: friction -y on disk 1 at its -x side and +y on
  // disk 0 at its +x side both turn counter-clockwise.
  EXPECT_NEAR(p.w[1], jt * s.r / s.inertia, 2e-3 * jt * s.r / s.inertia);
  EXPECT_NEAR(p.w[0], jt * s.r / s.inertia, 2e-3 * jt * s.r / s.inertia);
}

TEST(Impact, ObliqueStickingFollowsTangentialSpringOscillation) {
  ContactLaw law;
  law.mu = 1000.0;  // never reaches the Coulomb limit
  const double vn = 1e-3, vt = 0.2e-3;
  Impact s = make_impact(vn, vt, law);
  run_collision(s.world);
  const Particles& p = s.world.particles;
  // Tangential contact motion: m_t xi'' = -kt xi with 1/m_t = 2/m + 2 r^2/I = 6/m,
  // normal: 1/m_n = 2/m; over the contact time pi/w_n the tangential contact
  // velocity becomes vt cos(pi w_t / w_n), w_t / w_n = sqrt(3 kt / kn).
  const double ratio = std::sqrt(3.0 * law.kt / law.kn);
  const double expected = vt * std::cos(kPi * ratio);
  const double slip = (p.vy[1] + p.w[1] * (-s.r)) - (p.vy[0] + p.w[0] * s.r);
  EXPECT_NEAR(slip, expected, 0.01 * vt);
  // Rigid-body theory with sticking would give zero; the compliant contact does not.
  EXPECT_GT(std::abs(slip), 0.5 * vt);
}
