#include "biaxial_loading.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stress.hpp"

namespace granbend {

BiaxialResult run_biaxial_loading(World& world, const BiaxialLoadingParams& params, const StateSink& on_state,
                                  const StepObserver& observer) {
  if (!world.cell.periodic) throw std::invalid_argument("biaxial loading needs a periodic cell");
  if (!(params.strain_rate > 0.0)) throw std::invalid_argument("biaxial loading: strain_rate must be > 0");
  if (!std::is_sorted(params.save_strains.begin(), params.save_strains.end()) ||
      (!params.save_strains.empty() && params.save_strains.front() < 0.0))
    throw std::invalid_argument("biaxial loading: save_strains must be ascending and >= 0");
  if (!(params.time_step_factor >= 0.0 && std::isfinite(params.time_step_factor)))
    throw std::invalid_argument("biaxial loading: time_step_factor must be finite and >= 0");
  BiaxialResult result;
  const double lx0 = world.cell.lx, ly0 = world.cell.ly, area0 = world.cell.area();
  // The loading's own time step (params.time_step_factor): the servo's tau and the curve's interval,
  // given in the world's steps, are scaled to keep their time.
  const double world_factor = world.params.time_step_factor;
  const bool own_step = params.time_step_factor > 0.0 && params.time_step_factor != world_factor;
  const double steps_scale = own_step ? world_factor / params.time_step_factor : 1.0;
  const auto use_factor = [&world](double factor) {
    world.params.time_step_factor = factor;
    update_time_step(world);
  };
  if (own_step) use_factor(params.time_step_factor);
  CellControl control{strain_rate_axis(-params.strain_rate),
                      stress_axis(-params.pressure, params.servo_max_rate,
                                  std::max(1.0, params.servo_response_steps * steps_scale))};
  const auto record_interval = static_cast<std::uint64_t>(
      std::max(1.0, std::round(static_cast<double>(params.record_interval) * steps_scale)));
  const double final_strain = params.save_strains.empty() ? 0.0 : params.save_strains.back();
  std::size_t next_save = 0;
  auto record = [&] {
    const Mat2 s = cell_stress(world);
    BiaxialRecord r;
    r.step = world.step_count;
    r.time = world.time;
    r.strain_11 = (lx0 - world.cell.lx) / lx0;
    r.strain_22 = (ly0 - world.cell.ly) / ly0;
    r.volumetric_strain = (area0 - world.cell.area()) / area0;
    r.sigma_11 = s(0, 0);
    r.sigma_22 = s(1, 1);
    r.stress_ratio = s(1, 1) != 0.0 ? s(0, 0) / s(1, 1) : 0.0;
    r.coordination = coordination_number(world);
    result.curve.push_back(r);
  };
  if (world.contacts.empty()) step(world);  // contacts describe the current state
  record();
  std::uint64_t since_record = 0;
  while (true) {
    const double strain = (lx0 - world.cell.lx) / lx0;
    // Hand out every state whose strain has been reached (0 immediately).
    while (next_save < params.save_strains.size() && strain >= params.save_strains[next_save] - 1e-12) {
      if (on_state) {
        if (own_step) use_factor(world_factor);  // (a state is handed out at the world's time step)
        on_state(params.save_strains[next_save], world);
        if (own_step) use_factor(params.time_step_factor);
      }
      ++next_save;
    }
    if (next_save >= params.save_strains.size() || strain >= final_strain) break;
    // Do not step past the next saved strain by more than one step.
    const double to_go = params.save_strains[next_save] - strain;
    const double per_step = params.strain_rate * world.dt;
    const auto steps = static_cast<std::uint64_t>(std::clamp(to_go / per_step, 1.0, 50.0));
    advance(world, steps, &control);
    since_record += steps;
    if (since_record >= record_interval) {
      record();
      since_record = 0;
      if (observer && !observer(world)) {
        result.stopped = true;
        break;
      }
    }
  }
  record();
  world.cell.lx_rate = world.cell.ly_rate = 0.0;
  if (own_step) use_factor(world_factor);
  return result;
}

}  // namespace granbend
