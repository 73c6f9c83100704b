#pragma once
// The state of a FIRE minimisation (fire.hpp) that the world carries while one runs: step()
// calls its stage between collide and integrate when `active`.
#include <cstdint>

namespace granbend {

// FIRE's parameters: Bitzek et al. 2006's defaults (alpha_start 0.1, f_alpha 0.99, f_inc 1.1,
// f_dec 0.5, N_min 5). The time step grows up to dt_max_factor times the world's stable dt
// (update_time_step; time_step_factor 0.1 leaves that much margin) and shrinks, at an uphill
// step, to no less than dt_min_factor times it.
struct FireParams {
  double alpha_start = 0.1;
  double f_alpha = 0.99;
  double f_inc = 1.1;
  double f_dec = 0.5;
  int n_min = 5;
  double dt_max_factor = 3.0;
  double dt_min_factor = 0.1;
};

struct FireState {
  bool active = false;
  FireParams params;
  double dt_base = 0.0;          // the world's dt when the minimisation began
  double alpha = 0.1;
  std::int64_t downhill = 0;     // steps since the last uphill one (P <= 0)
  std::uint64_t restarts = 0;    // uphill steps: velocities zeroed
};

}  // namespace granbend
