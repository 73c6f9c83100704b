#include "fire.hpp"

#include <algorithm>
#include <cmath>

#include "world.hpp"

namespace granbend {

void fire_stage(World& world) {
  FireState& s = world.fire;
  const FireParams& fp = s.params;
  Particles& p = world.particles;
  const std::size_t n = p.count();
  // The power of the forces F(t) on the half-step velocities v(t - dt/2), and the norms of the
  // mixing, in mass-weighted coordinates (|v|_M^2 = sum m v^2, the acceleration F / m as the
  // descent direction): then |v'|_M <= |v|_M, so the mixing never adds kinetic energy, with
  // any spread of masses (Bitzek et al. mix plain vectors, for equal masses).
  double power = 0.0, vv = 0.0, aa = 0.0, ww = 0.0, bb = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t dof = p.dof[i];
    const double fx = p.fx[i] + p.fx_ext[i], fy = p.fy[i] + p.fy_ext[i], tz = p.tz[i] + p.tz_ext[i];
    if (!(dof & kPrescribedX)) {
      power += fx * p.vx[i];
      vv += p.mass[i] * p.vx[i] * p.vx[i];
      aa += fx * fx * p.inv_mass[i];
    }
    if (!(dof & kPrescribedY)) {
      power += fy * p.vy[i];
      vv += p.mass[i] * p.vy[i] * p.vy[i];
      aa += fy * fy * p.inv_mass[i];
    }
    if (!(dof & kPrescribedRotation)) {
      power += tz * p.w[i];
      ww += p.inertia[i] * p.w[i] * p.w[i];
      bb += tz * tz * p.inv_inertia[i];
    }
  }
  const double kinetic_before = 0.5 * (vv + ww);
  const double dt_before = world.dt;
  double kinetic_after = 0.0, power_after = 0.0;  // (both 0 after an uphill step)
  if (power > 0.0) {
    // v <- (1 - alpha) v + alpha |v|_M a / |a|_M, and the same for the spins.
    const double a = s.alpha;
    const double cv = aa > 0.0 ? a * std::sqrt(vv / aa) : 0.0, cw = bb > 0.0 ? a * std::sqrt(ww / bb) : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t dof = p.dof[i];
      if (!(dof & kPrescribedX)) p.vx[i] = (1.0 - a) * p.vx[i] + cv * (p.fx[i] + p.fx_ext[i]) * p.inv_mass[i];
      if (!(dof & kPrescribedY)) p.vy[i] = (1.0 - a) * p.vy[i] + cv * (p.fy[i] + p.fy_ext[i]) * p.inv_mass[i];
      if (!(dof & kPrescribedRotation)) p.w[i] = (1.0 - a) * p.w[i] + cw * (p.tz[i] + p.tz_ext[i]) * p.inv_inertia[i];
      if (!(dof & kPrescribedX)) {
        kinetic_after += 0.5 * p.mass[i] * p.vx[i] * p.vx[i];
        power_after += (p.fx[i] + p.fx_ext[i]) * p.vx[i];
      }
      if (!(dof & kPrescribedY)) {
        kinetic_after += 0.5 * p.mass[i] * p.vy[i] * p.vy[i];
        power_after += (p.fy[i] + p.fy_ext[i]) * p.vy[i];
      }
      if (!(dof & kPrescribedRotation)) {
        kinetic_after += 0.5 * p.inertia[i] * p.w[i] * p.w[i];
        power_after += (p.tz[i] + p.tz_ext[i]) * p.w[i];
      }
    }
    if (++s.downhill > fp.n_min) {
      world.dt = std::min(world.dt * fp.f_inc, fp.dt_max_factor * s.dt_base);
      s.alpha *= fp.f_alpha;
    }
  } else {
    // Uphill: stop (the free degrees of freedom), shorter steps, the mixing from its start.
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t dof = p.dof[i];
      if (!(dof & kPrescribedX)) p.vx[i] = 0.0;
      if (!(dof & kPrescribedY)) p.vy[i] = 0.0;
      if (!(dof & kPrescribedRotation)) p.w[i] = 0.0;
    }
    world.dt = std::max(world.dt * fp.f_dec, fp.dt_min_factor * s.dt_base);
    s.alpha = fp.alpha_start;
    s.downhill = 0;
    ++s.restarts;
  }
  // What the stage took out is dissipated, as damping would have (energy_budget.hpp). In the
  // budget's staggered kinetic energy K~_n = 1/2 m v(n-1/2) . v(n+1/2), replacing v(n-1/2) by v'
  // changes K~_n by 1/2 m (v'^2 - v^2) + 1/2 dt F . (v' - v), and a new dt by 1/2 F . v' (dt' - dt)
  // (the kick's half that K~_n holds); both are the stage's, not the dynamics'.
  if (world.energy.enabled && world.energy.started)
    world.energy.body_damping += kinetic_before - kinetic_after - 0.5 * dt_before * (power_after - power) -
                                 0.5 * power_after * (world.dt - dt_before);
}

void begin_fire(World& world, const FireParams& params) {
  world.fire = FireState{};
  world.fire.active = true;
  world.fire.params = params;
  world.fire.dt_base = world.dt;
  world.fire.alpha = params.alpha_start;
}

RelaxResult relax_fire(World& world, const RelaxCriterion& criterion, CellControl* control, const FireParams& params,
                       const StepObserver& observer) {
  if (!(params.alpha_start > 0.0 && params.alpha_start < 1.0 && params.f_alpha > 0.0 && params.f_alpha <= 1.0 &&
        params.f_inc >= 1.0 && params.f_dec > 0.0 && params.f_dec < 1.0 && params.n_min >= 0 &&
        params.dt_max_factor >= 1.0 && params.dt_min_factor > 0.0 && params.dt_min_factor <= 1.0))
    throw std::invalid_argument("FIRE parameters out of range (fire_state.hpp)");
  const DampingStyle damping = world.params.damping;
  const double dt = world.dt;
  world.params.damping = DampingStyle::None;  // FIRE is the dissipation
  begin_fire(world, params);
  auto restore = [&] {
    world.fire.active = false;
    world.params.damping = damping;
    world.dt = dt;
  };
  RelaxResult result;
  try {
    result = relax(world, criterion, control, observer);
  } catch (...) {
    restore();
    throw;
  }
  restore();
  return result;
}

}  // namespace granbend
