#pragma once
// The initial biaxial compression of the paper (Section 2, Fig. 3): in the
// periodic cell, the width is reduced at a constant engineering rate while the
// servo holds sigma_22 constant; the stress-strain curve is recorded and the
// states at the requested strains are handed out (the paper's 0, 1, 2, 15 %).
#include <functional>
#include <vector>

#include "relax.hpp"

namespace granbend {

struct BiaxialLoadingParams {
  double pressure = 1e-3;            // constant sigma_22 = -pressure [k]
  double strain_rate = 1e-5;         // d eps_11 / dt, compression [1/time]
  std::vector<double> save_strains{0.0, 0.01, 0.02, 0.15};  // compressive eps_11, ascending
  double servo_max_rate = 1e-3;      // largest |d eps_22/dt| of the sigma_22 servo
  double servo_response_steps = 100; // servo time constant tau in steps (cell_control.hpp)
  std::uint64_t record_interval = 500;  // steps between points of the curve
  // The loading's own time step, dt = factor sqrt(m_min / k) (0: the world's). The servo's time
  // constant and the curve's interval stay the same in time (their steps are the world's), and
  // every saved state is handed out at the world's time step.
  double time_step_factor = 0.0;
};

// One point of the curve. Strains are compression-positive engineering strains
// from the start of the stage; stresses tension-positive (so sigma_11 / sigma_22
// is the positive stress ratio of a compressed sample).
struct BiaxialRecord {
  std::uint64_t step = 0;
  double time = 0.0;
  double strain_11 = 0.0, strain_22 = 0.0;
  double volumetric_strain = 0.0;  // -(A - A0) / A0: positive = contraction
  double sigma_11 = 0.0, sigma_22 = 0.0;
  double stress_ratio = 0.0;       // sigma_11 / sigma_22
  double coordination = 0.0;
};

// Called with each saved strain and the state reached at it.
using StateSink = std::function<void(double strain, const World& state)>;

struct BiaxialResult {
  std::vector<BiaxialRecord> curve;
  bool stopped = false;
};

BiaxialResult run_biaxial_loading(World& world, const BiaxialLoadingParams& params, const StateSink& on_state,
                                  const StepObserver& observer = {});

}  // namespace granbend
