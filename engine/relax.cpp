#include "relax.hpp"

#include "stress.hpp"

namespace granbend {

void advance(World& world, std::uint64_t steps, CellControl* control) {
  const bool servo = control && (control->x.mode == AxisControl::Mode::Stress ||
                                 control->y.mode == AxisControl::Mode::Stress);
  // Contact records only for the steps whose contacts are read: the servo's, and the last one
  // (its caller's checks). The state is the same bits either way.
  const ContactsWantedScope restore(world);
  for (std::uint64_t s = 0; s < steps; ++s) {
    // Strain-rate axes are updated every step; the servo's stress sum only
    // every kCellControlInterval steps.
    if (control && (!servo || world.step_count % kCellControlInterval == 0))
      apply_cell_control(world, *control, servo ? cell_stress(world) : Mat2::Zero(),
                         servo ? static_cast<double>(kCellControlInterval) : 1.0);
    world.contacts_wanted = s + 1 == steps || (servo && (world.step_count + 1) % kCellControlInterval == 0);
    step(world);
  }
}

RelaxResult relax(World& world, const RelaxCriterion& criterion, CellControl* control, const StepObserver& observer) {
  RelaxResult result;
  while (result.steps < criterion.max_steps) {
    const std::uint64_t chunk = std::min(criterion.check_interval, criterion.max_steps - result.steps);
    advance(world, chunk, control);
    result.steps += chunk;
    result.measure = measure_equilibrium(world);
    result.stress_error = control ? cell_stress_error(*control, cell_stress(world)) : 0.0;
    if (observer && !observer(world)) {
      result.stopped = true;
      break;
    }
    if (result.steps >= criterion.min_steps && criterion.holds(result.measure) &&
        result.stress_error < criterion.stress_error) {
      result.converged = true;
      break;
    }
  }
  if (control) {  // leave the cell at rest
    world.cell.lx_rate = 0.0;
    world.cell.ly_rate = 0.0;
  }
  return result;
}

}  // namespace granbend
