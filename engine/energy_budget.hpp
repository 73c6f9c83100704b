#pragma once
// Energy budget of a run: the work done on the assembly by its boundaries
// equals what it stores (kinetic + elastic energy of the contact springs)
// plus what it dissipates (Coulomb sliding, contact dashpots, Cundall local
// or global viscous damping), up to the integrator's error:
//
//   E_initial + W_boundary = K + E_normal + E_tangential
//                            + D_friction + D_dashpot + D_damping + D_opened
//
// Boundary work W: periodic cell, A sigma : D dt = -sum_c F_c . (D l_c) dt
// (the affine strain of the branch vectors, tension-positive sigma); external
// loads (membrane pressure) times the displacements of the particles they act
// on; reactions of prescribed DOFs (side particles, Eqs. 1-2) times their
// prescribed displacements and rotations.
//
// Discretisation (why the budget closes to O(dt)): leapfrog conserves exactly
// K~_n + V(x_n) with K~_n = 1/2 m v_{n-1/2} . v_{n+1/2} for linear forces, and
// K~_{n+1} - K~_n = 1/2 (F_n + F_{n+1}) . (x_{n+1} - x_n) for any force; so K is
// K~ and every work term is a trapezoid sum. The remaining error comes from
// the contact geometry (normals turning, contacts opening or closing within a
// step) and from the dashpot and friction power taken at v_{n-1/2}: O(dt)
// over a fixed physical time.
//
// The accumulators are per-step sums inside collide and integrate; they can
// be switched off (EnergyAccumulators::enabled) for benchmarks.
#include <cstdint>

namespace granbend {

struct World;

// Mutable bookkeeping, part of the World's state.
struct EnergyAccumulators {
  bool enabled = true;
  bool started = false;            // false: the next step takes the baseline
  std::uint64_t start_step = 0;    // step of the baseline
  double initial = 0.0;            // K~ + elastic energy at the baseline
  double boundary_work = 0.0;      // complete trapezoids of boundary work
  double body_damping = 0.0;       // dissipated by local / viscous damping
  double friction = 0.0;           // Coulomb sliding: mean |Ft| * slip
  double contact_damping = 0.0;    // contact dashpots
  double opened = 0.0;             // tangential spring energy of contacts that opened
  double kinetic = 0.0;            // K~ of the last step (free DOFs only)
  // Forward halves of the last step's trapezoids (complete at the next step).
  double pending_boundary = 0.0, pending_damping = 0.0;
  // Handed from collide to integrate: sum over contacts of F_x l_x and F_y l_y.
  double sum_fl_x = 0.0, sum_fl_y = 0.0;
  double last_rate_x = 0.0, last_rate_y = 0.0;  // cell strain rates of the last integrate
  double last_dt = 0.0;            // dt of the last integrate (a minimiser varies it: fire.hpp)
  // Blow-up detection (check_energy_growth).
  double last_created = 0.0;      // excess when it first exceeded 5 % (0: not yet)
};

// The budget's terms since the baseline [energy, units of k D^2].
struct EnergyBudget {
  bool valid = false;              // tracking on and a step taken since the baseline
  std::uint64_t since_step = 0;
  double initial = 0.0, boundary_work = 0.0;
  double kinetic = 0.0, elastic_normal = 0.0, elastic_tangential = 0.0;
  double friction = 0.0, contact_damping = 0.0, body_damping = 0.0, opened = 0.0;

  double stored() const { return kinetic + elastic_normal + elastic_tangential; }
  double dissipated() const { return friction + contact_damping + body_damping + opened; }
  // What went in minus where it is: zero for an exact integrator.
  double residual() const { return initial + boundary_work - stored() - dissipated(); }
  // The energy scale the residual is measured against.
  double scale() const;
  double relative_error() const;  // |residual| / scale (0 when scale is 0)
};

EnergyBudget energy_budget(const World& world);

// The next step takes a new baseline (the terms restart at zero). Call it after
// changing the state by hand (velocities, positions, particles).
void reset_energy_budget(World& world);

// Elastic energy of the contact springs of the last force evaluation:
// 1/2 kn delta^2 per contact, 1/2 s^2 / kt per tangential spring.
void contact_elastic_energy(const World& world, double& normal, double& tangential);

// Kinetic-energy blow-up: throws NumericalBlowup (naming the particle with the
// largest kinetic energy) when more than half of the energy in the system was
// never put in and that excess has more than doubled since it first exceeded
// 5 % of the total. A one-off change by hand (a kick without a reset) does not
// trigger it; a leapfrog instability, growing geometrically or (saturated by
// the Coulomb cap) linearly, does. step() calls it every kEnergyCheckInterval
// steps.
inline constexpr std::uint64_t kEnergyCheckInterval = 100;
void check_energy_growth(World& world);

}  // namespace granbend
