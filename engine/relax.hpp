#pragma once
// Quasi-static stepping: advance under cell control, and relax until the
// equilibrium criterion holds (and stops as soon as it does).
#include <functional>

#include "cell_control.hpp"
#include "equilibrium.hpp"

namespace granbend {

// Called at every check of a stage; returning false stops the stage (the GUI's
// pause/stop, or a progress printer).
using StepObserver = std::function<bool(const World&)>;

struct RelaxCriterion {
  double force_ratio = 1e-4;    // equilibrium.hpp
  double moment_ratio = 1e-4;
  double kinetic_ratio = 1e300; // kinetic / elastic energy (equilibrium.hpp); off unless set
  double stress_error = 1e-3;   // stress-controlled axes within this relative error
  std::uint64_t max_steps = 2'000'000;
  std::uint64_t check_interval = 50;
  std::uint64_t min_steps = 0;  // at least this many steps
  bool holds(const EquilibriumMeasure& m) const {
    return m.force_ratio < force_ratio && m.moment_ratio < moment_ratio && m.kinetic_ratio() < kinetic_ratio;
  }
};

struct RelaxResult {
  bool converged = false;
  bool stopped = false;  // by the observer
  std::uint64_t steps = 0;
  EquilibriumMeasure measure;
  double stress_error = 0.0;
};

// Steps between cell-stress evaluations for the servo: the stress is a sum
// over all contacts, so the servo does not need it every step.
inline constexpr std::uint64_t kCellControlInterval = 5;

// Advances `steps` steps; with a control, the cell follows it.
void advance(World& world, std::uint64_t steps, CellControl* control);

// Steps until the criterion holds or max_steps pass.
RelaxResult relax(World& world, const RelaxCriterion& criterion, CellControl* control,
                  const StepObserver& observer = {});

}  // namespace granbend
