#include "equilibrium.hpp"

#include <cmath>
#include <limits>

namespace granbend {

EquilibriumMeasure measure_equilibrium(const World& world) {
  const Particles& p = world.particles;
  const DampingReference& ref = world.damping_reference;
  EquilibriumMeasure m;
  m.contacts = world.contacts.size();
  double fn_sum = 0.0;
  const ContactLaw& law = world.params.law;
  for (const Contact& c : world.contacts) {
    fn_sum += c.fn;
    m.elastic_energy += 0.5 * law.kn * c.overlap * c.overlap;  // normal spring
    if (law.kt > 0.0) m.elastic_energy += 0.5 * c.ft * c.ft / law.kt;  // tangential spring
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
    // Kinetic energy of the motion relative to the mean flow (world.hpp, DampingReference): a
    // periodic cell's velocities already are.
    double ux = p.vx[i], uy = p.vy[i], uw = p.w[i];
    ref.subtract_from(p.x[i], p.y[i], ux, uy, uw);
    m.kinetic_energy += 0.5 * p.mass[i] * (ux * ux + uy * uy) + 0.5 * p.inertia[i] * uw * uw;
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
  const Particles& p = world.particles;
  const ContactLaw& law = world.params.law;
  std::vector<bool> in(p.count(), false);
  double kinetic = 0.0, elastic = 0.0;
  for (std::uint32_t k : members) {
    in[k] = true;
    double ux = p.vx[k], uy = p.vy[k], uw = p.w[k];
    world.damping_reference.subtract_from(p.x[k], p.y[k], ux, uy, uw);
    kinetic += 0.5 * p.mass[k] * (ux * ux + uy * uy) + 0.5 * p.inertia[k] * uw * uw;
  }
  for (const Contact& c : world.contacts) {
    if (!in[c.i] && !in[c.j]) continue;
    elastic += 0.5 * law.kn * c.overlap * c.overlap;
    if (law.kt > 0.0) elastic += 0.5 * c.ft * c.ft / law.kt;
  }
  return elastic > 0.0 ? kinetic / elastic : kinetic > 0.0 ? 1e300 : 0.0;
}

EnergyMeasure measure_energy(const World& world) {
  const Particles& p = world.particles;
  const ContactLaw& law = world.params.law;
  EnergyMeasure e;
  for (std::size_t i = 0; i < p.count(); ++i)
    e.kinetic += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) + 0.5 * p.inertia[i] * p.w[i] * p.w[i];
  for (const Contact& c : world.contacts) {
    e.elastic += 0.5 * law.kn * c.overlap * c.overlap;  // normal spring
    if (law.kt > 0.0) e.elastic += 0.5 * c.ft * c.ft / law.kt;  // tangential spring
  }
  return e;
}

double coordination_number(const World& world) {
  const std::size_t n = world.particles.count();
  return n ? 2.0 * static_cast<double>(world.contacts.size()) / static_cast<double>(n) : 0.0;
}

}  // namespace granbend
