#pragma once
// How close the assembly is to static equilibrium. Stages relax until
// force_ratio (and moment_ratio) fall below a tolerance:
//   force_ratio  = mean |net force| over free translational DOFs / mean contact normal force
//   moment_ratio = mean |net moment| over free rotations / (mean normal force * mean radius)
// (the "unbalanced force ratio" of PFC-style codes), and the kinetic energy
// against the elastic energy of the contacts: a particle that lost its
// contacts and flies has no net force, so only the kinetic ratio sees it.
#include <cstdint>
#include <vector>

#include "world.hpp"

namespace granbend {

struct EquilibriumMeasure {
  double force_ratio = 0.0;
  double moment_ratio = 0.0;
  double mean_normal_force = 0.0;
  double kinetic_energy = 0.0;  // of the motion relative to the mean flow (non-affine in a periodic cell)
  double elastic_energy = 0.0;  // sum 1/2 kn delta^2 + 1/2 ft^2 / kt over the contacts
  std::size_t contacts = 0;
  double kinetic_ratio() const { return elastic_energy > 0.0 ? kinetic_energy / elastic_energy : kinetic_energy > 0.0 ? 1e300 : 0.0; }
};

EquilibriumMeasure measure_equilibrium(const World& world);

// Kinetic energy of particle k relative to the mean flow (world.hpp, DampingReference).
double relative_kinetic_energy(const World& world, std::size_t k);

// The kinetic ratio of a sub-assembly (an RVE): the kinetic energy of `members` relative to the
// mean flow over the elastic energy of the contacts that touch them. A probe measures the RVE, so
// it is the RVE that must be quasi-static; a ring particle rolling off a corner of the membrane
// (seen: a 256-nobby state at 0 %, 99.7 % of the assembly's kinetic energy) does not enter it.
double kinetic_ratio_of(const World& world, const std::vector<std::uint32_t>& members);

struct EnergyMeasure {
  double kinetic = 0.0;   // sum 1/2 m v^2 + 1/2 I w^2 (non-affine velocities)
  double elastic = 0.0;   // sum 1/2 kn delta^2 + 1/2 ft^2 / kt over the contacts
};
EnergyMeasure measure_energy(const World& world);

// Mean number of contacts per particle, 2 C / N (every particle counted).
double coordination_number(const World& world);

}  // namespace granbend
