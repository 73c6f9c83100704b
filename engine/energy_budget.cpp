#include "energy_budget.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "world.hpp"

namespace granbend {

double EnergyBudget::scale() const {
  return std::max(std::abs(initial) + std::abs(boundary_work), std::abs(stored()) + dissipated());
}

double EnergyBudget::relative_error() const {
  const double s = scale();
  return s > 0.0 ? std::abs(residual()) / s : 0.0;
}

void contact_elastic_energy(const World& world, double& normal, double& tangential) {
  const ContactLaw& law = world.params.law;
  normal = 0.0;
  for (const Contact& c : world.contacts) normal += 0.5 * law.kn * c.overlap * c.overlap;  // 1/2 kn delta^2
  tangential = 0.0;
  if (law.kt > 0.0) {
    for (const NeighborPair& pair : world.pair_list.pairs)
      for (int s = 0; s < pair.slot_count; ++s) {
        const double f = pair.slots[s].tangential_spring;
        tangential += 0.5 * f * f / law.kt;  // 1/2 kt u_t^2 = 1/2 f^2 / kt
      }
  }
}

EnergyBudget energy_budget(const World& world) {
  const EnergyAccumulators& e = world.energy;
  EnergyBudget b;
  b.valid = e.enabled && e.started;
  if (!b.valid) return b;
  b.since_step = e.start_step;
  b.initial = e.initial;
  b.boundary_work = e.boundary_work;
  b.kinetic = e.kinetic;
  contact_elastic_energy(world, b.elastic_normal, b.elastic_tangential);
  b.friction = e.friction;
  b.contact_damping = e.contact_damping;
  b.body_damping = e.body_damping;
  b.opened = e.opened;
  return b;
}

void reset_energy_budget(World& world) {
  world.energy.started = false;
  world.energy.last_created = 0.0;
}

void check_energy_growth(World& world) {
  EnergyAccumulators& e = world.energy;
  if (!e.enabled || !e.started) return;
  const EnergyBudget b = energy_budget(world);
  const double total = std::abs(b.stored()) + b.dissipated();
  const double created = -b.residual();  // energy present that no boundary put in
  // Energies beyond floating-point range while positions are still finite: a blow-up too (the
  // comparisons below would pass on NaN).
  if (!std::isfinite(total) || !std::isfinite(created))
    throw NumericalBlowup(world.step_count, -1,
                          "energy budget not finite (stored " + std::to_string(b.stored()) + ", put in " +
                              std::to_string(b.initial + b.boundary_work) + ")");
  const bool mostly_created = created > 0.5 * total && created > 0.0;
  // Growth against the excess at the first check where it mattered (5 % of
  // the total): a one-off kick jumps from ~0 and then stays; an instability
  // keeps growing, geometrically, or linearly when the Coulomb cap saturates
  // a rotation mode at the Nyquist frequency (seen in dense packings at safety 1).
  if (!(created > 0.05 * total)) {
    e.last_created = 0.0;
    return;
  }
  if (e.last_created <= 0.0) e.last_created = created;
  const bool growing = created > 2.0 * e.last_created;
  if (!(mostly_created && growing)) return;
  const Particles& p = world.particles;
  std::int64_t worst = -1;
  double worst_k = -1.0;
  for (std::size_t i = 0; i < p.count(); ++i) {
    const double k = p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) + p.inertia[i] * p.w[i] * p.w[i];
    if (k > worst_k) {
      worst_k = k;
      worst = static_cast<std::int64_t>(i);
    }
  }
  std::ostringstream msg;
  msg << "kinetic energy growth: the assembly holds " << total << " (kinetic " << b.kinetic << ") but only "
      << b.initial + b.boundary_work << " was put in since step " << b.since_step
      << "; the excess keeps growing (time step above the critical one?); particle " << worst << " has the largest kinetic energy";
  throw NumericalBlowup(world.step_count, worst, msg.str());
}

}  // namespace granbend
