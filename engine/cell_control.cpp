#include "cell_control.hpp"

#include <algorithm>
#include <cmath>

namespace granbend {

namespace {
double axis_rate(AxisControl& a, double length, double stress) {
  switch (a.mode) {
    case AxisControl::Mode::Fixed: return 0.0;
    case AxisControl::Mode::StrainRate:
      if (a.reference_length <= 0.0) a.reference_length = length;
      return a.engineering_rate * a.reference_length;
    case AxisControl::Mode::Stress: {
      const double scale = std::max(std::abs(a.target_stress), 1e-300);
      const double demand = std::clamp(a.gain * (a.target_stress - stress) / scale, -1.0, 1.0);
      return a.max_strain_rate * demand * length;
    }
  }
  return 0.0;
}
}  // namespace

void apply_cell_control(World& world, CellControl& control, const Mat2& stress) {
  world.cell.lx_rate = axis_rate(control.x, world.cell.lx, stress(0, 0));
  world.cell.ly_rate = axis_rate(control.y, world.cell.ly, stress(1, 1));
}

double cell_stress_error(const CellControl& control, const Mat2& stress) {
  double err = 0.0;
  const AxisControl* axes[] = {&control.x, &control.y};
  for (int k = 0; k < 2; ++k) {
    const AxisControl& a = *axes[k];
    if (a.mode != AxisControl::Mode::Stress) continue;
    err = std::max(err, std::abs(stress(k, k) - a.target_stress) / std::max(std::abs(a.target_stress), 1e-300));
  }
  return err;
}

}  // namespace granbend
