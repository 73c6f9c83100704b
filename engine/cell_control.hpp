#pragma once
// Control of the deformable periodic cell, one axis at a time: held fixed,
// strain-controlled (constant engineering rate dL/dt = rate * L0), or
// stress-controlled by a proportional servo toward a target normal stress:
//   de/dt = max_rate * clamp(gain * (sigma_target - sigma) / |sigma_target|, -1, 1)
// (tension-positive stresses: a too compressive sigma expands the axis).
#include "world.hpp"

namespace granbend {

struct AxisControl {
  enum class Mode { Fixed, StrainRate, Stress };
  Mode mode = Mode::Fixed;
  double engineering_rate = 0.0;  // StrainRate: dL/dt / L0 (negative compresses)
  double reference_length = 0.0;  // StrainRate: L0 (set on first use when 0)
  double target_stress = 0.0;     // Stress: tension-positive target (-p for a pressure p)
  double max_strain_rate = 1e-4;  // Stress: largest |dL/dt / L|
  double gain = 1.0;              // Stress: dimensionless proportional gain
};

struct CellControl {
  AxisControl x, y;
};

inline AxisControl strain_rate_axis(double rate) {
  AxisControl a;
  a.mode = AxisControl::Mode::StrainRate;
  a.engineering_rate = rate;
  return a;
}
inline AxisControl stress_axis(double target, double max_strain_rate, double gain = 1.0) {
  AxisControl a;
  a.mode = AxisControl::Mode::Stress;
  a.target_stress = target;
  a.max_strain_rate = max_strain_rate;
  a.gain = gain;
  return a;
}

// Sets world.cell.lx_rate / ly_rate from the control and the current stress.
void apply_cell_control(World& world, CellControl& control, const Mat2& stress);

// Largest relative error |sigma - target| / |target| over the stress-controlled axes (0 if none).
double cell_stress_error(const CellControl& control, const Mat2& stress);

}  // namespace granbend
