#include "equilibrium.hpp"

#include <cmath>
#include <limits>

namespace granbend {

namespace {
double contact_elastic_energy(const ContactLaw& law, const Contact& c) {
  double e = 0.5 * law.kn * c.overlap * c.overlap;     // normal spring
  if (law.kt > 0.0) e += 0.5 * c.ft * c.ft / law.kt;  // tangential spring
  return e;
}
}  // namespace

double relative_kinetic_energy(const World& world, std::size_t k) {
  const Particles& p = world.particles;
  double ux = p.vx[k], uy = p.vy[k], uw = p.w[k];
  world.damping_reference.subtract_from(p.x[k], p.y[k], ux, uy, uw);
  return 0.5 * p.mass[k] * (ux * ux + uy * uy) + 0.5 * p.inertia[k] * uw * uw;
}

EquilibriumMeasure measure_equilibrium(const World& world) {
  const Particles& p = world.particles;
  EquilibriumMeasure m;
  m.contacts = world.contacts.size();
  double fn_sum = 0.0;
  const ContactLaw& law = world.params.law;
  for (const Contact& c : world.contacts) {
    fn_sum += c.fn;
    m.elastic_energy += contact_elastic_energy(law, c);
  }
  m.mean_normal_force = m.contacts ? fn_sum / static_cast<double>(m.contacts) : 0.0;
  double force_sum = 0.0, moment_sum = 0.0, radius_sum = 0.0;
  std::size_t force_dofs = 0, moment_dofs = 0;
  for (std::size_t i = 0; i < p.count(); ++i) {
    const double fx = p.fx[i] + p.fx_ext[i], fy = p.fy[i] + p.fy_ext[i];
    const bool free_x = !(p.dof[i] & kPrescribedX), free_y = !(p.dof[i] & kPrescribedY);
    if (free_x && free_y) {
      force_sum += std::hypot(fx, fy);
      ++force_dofs;
    } else if (free_x || free_y) {
      force_sum += std::abs(free_x ? fx : fy);
      ++force_dofs;
    }
    if (!(p.dof[i] & kPrescribedRotation)) {
      moment_sum += std::abs(p.tz[i] + p.tz_ext[i]);
      ++moment_dofs;
    }
    radius_sum += 0.5 * p.size[i];
    // Relative to the mean flow: a periodic cell's velocities already are.
    m.kinetic_energy += relative_kinetic_energy(world, i);
  }
  if (m.mean_normal_force <= 0.0) {
    // No load carried: equilibrium is undefined, never "reached".
    m.force_ratio = m.moment_ratio = std::numeric_limits<double>::infinity();
    return m;
  }
  const double mean_radius = radius_sum / static_cast<double>(p.count());
  m.force_ratio = force_dofs ? force_sum / static_cast<double>(force_dofs) / m.mean_normal_force : 0.0;
  m.moment_ratio =
      moment_dofs ? moment_sum / static_cast<double>(moment_dofs) / (m.mean_normal_force * mean_radius) : 0.0;
  return m;
}

double kinetic_ratio_of(const World& world, const std::vector<std::uint32_t>& members) {
  std::vector<bool> in(world.particles.count(), false);
  double kinetic = 0.0, elastic = 0.0;
  for (std::uint32_t k : members) {
    in[k] = true;
    kinetic += relative_kinetic_energy(world, k);
  }
  for (const Contact& c : world.contacts)
    if (in[c.i] || in[c.j]) elastic += contact_elastic_energy(world.params.law, c);
  return elastic > 0.0 ? kinetic / elastic : kinetic > 0.0 ? 1e300 : 0.0;
}

EnergyMeasure measure_energy(const World& world) {
  const Particles& p = world.particles;
  const ContactLaw& law = world.params.law;
  EnergyMeasure e;
  for (std::size_t i = 0; i < p.count(); ++i)
    e.kinetic += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) + 0.5 * p.inertia[i] * p.w[i] * p.w[i];
  for (const Contact& c : world.contacts) e.elastic += contact_elastic_energy(law, c);
  return e;
}

double coordination_number(const World& world) {
  const std::size_t n = world.particles.count();
  return n ? 2.0 * static_cast<double>(world.contacts.size()) / static_cast<double>(n) : 0.0;
}

}  // namespace granbend
