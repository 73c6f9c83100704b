#pragma once
// Assembly generation, reproducible by seed: dense isotropic random packings
// in a periodic cell (loose random placement, then isotropic compression with
// friction off, then friction on), and a regular hexagonal lattice for
// verification.
#include <cstdint>

#include "fire_state.hpp"
#include "relax.hpp"
#include "shape_spec.hpp"

namespace granbend {

// Poly-disperse sizes in [min, max] (in units of the mean size D):
//   s = min + (max - min) u^q,  u uniform in [0, 1),  q = (max - min) / (1 - min) - 1,
// which makes the number-mean size exactly 1 (q = 1.591 for 0.56-1.7: skewed
// toward small particles, as in the paper's 0.56D-1.7D range with mean D).
struct SizeDistribution {
  double min = 0.56;
  double max = 1.7;
  double exponent() const { return (max - min) / (1.0 - min) - 1.0; }
  double sample(double u) const;
};

// How the packing's servo relaxations (steps 2-3 below) reach equilibrium.
enum class PackingRelaxation {
  Damped,  // the world's damping (WorldParams::damping: Cundall's local damping by default)
  Fire,    // FIRE (fire.hpp): the same criterion in a fraction of the steps
};

// How the particles are numbered (their order in the SoA columns and the pair list).
enum class PackingNumbering {
  Placement,  // in the order they are placed: largest first, at random places (so random in space)
  // In row-major bins about one interaction range wide (at placement; the compaction and the
  // loading keep neighbours near), so a particle's partners lie near it in memory. Measured on 4096
  // ovals it gains little (the packing's steps 0.96-0.97 as long; docs/benchmarks.md, "Branch predictors
  // learn a repeated step"). Another order of every sum, so other results bit for bit.
  Spatial,
};

struct PackingParams {
  ShapeSpec shape;
  std::size_t count = 256;
  std::uint64_t seed = 1;
  SizeDistribution sizes;
  double pressure = 1e-3;          // target isotropic pressure p [k], compression positive
  double initial_fraction = 0.3;   // solid area fraction of the random placement
  double compression_rate = 2e-3;  // engineering rate of the initial free compression [1/time]
  double servo_max_rate = 1e-3;    // largest strain rate of the pressure servo [1/time]
  // Friction during the compaction (steps 1-2). 0, frictionless, gives the densest random packing
  // this protocol makes; higher values jam looser (the usual way to set a packing's density in
  // DEM, e.g. Agnolin & Roux, Phys. Rev. E 76, 061302, 2007). The final state has params.law.mu.
  double compaction_friction = 0.0;
  PackingRelaxation relaxation = PackingRelaxation::Damped;
  PackingNumbering numbering = PackingNumbering::Placement;
  FireParams fire;                 // for PackingRelaxation::Fire
  RelaxCriterion relax;            // for the frictionless and frictional relaxations
};

struct PackingReport {
  std::uint64_t steps = 0;
  bool converged = false;
  double solid_fraction = 0.0;
  double coordination = 0.0;
};

// Builds the packing; world.params.law.mu is the friction of the final state.
// Throws NumericalBlowup / std::runtime_error on failure.
World make_isotropic_packing(const PackingParams& packing, const WorldParams& params, PackingReport* report = nullptr,
                             const StepObserver& observer = {});

// rows x cols equal disks of diameter `size` on a hexagonal lattice filling a
// periodic cell exactly (rows must be even), pre-compressed so each contact has
// the given overlap.
World make_hex_lattice(int rows, int cols, double size, double overlap, const WorldParams& params);

// Solid area fraction: particle area / cell area.
double solid_fraction(const World& world);

}  // namespace granbend
