#pragma once
// Control of the deformable periodic cell, one axis at a time: held fixed,
// strain-controlled (constant engineering rate dL/dt = rate * L0), or
// stress-controlled by a stiffness-scaled PI servo toward a target normal
// stress (tension-positive: a too compressive sigma expands the axis):
//   e = (sigma_target - sigma) / (K tau)            proportional strain rate
//   I <- I + e dt_c / tau                           integral (follows a steady drift)
//   d eps/dt = clamp(e + I, -max_strain_rate, max_strain_rate)
// K is the Voigt (affine) stiffness of the axis, (1/A) sum_c (kn n_a^2 + kt t_a^2) l_a^2,
// an upper bound of the true one, so the error decays no faster than exp(-t/tau):
// stable for tau of many control intervals whatever the packing's stiffness.
#include "world.hpp"

namespace granbend {

struct AxisControl {
  enum class Mode { Fixed, StrainRate, Stress };
  Mode mode = Mode::Fixed;
  double engineering_rate = 0.0;  // StrainRate: dL/dt / L0 (negative compresses)
  double reference_length = 0.0;  // StrainRate: L0 (set on first use when 0)
  double target_stress = 0.0;     // Stress: tension-positive target (-p for a pressure p)
  double max_strain_rate = 1e-3;  // Stress: largest |dL/dt / L|
  double response_steps = 100.0;  // Stress: tau in time steps
  double integral = 0.0;          // Stress: integral term (state)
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
inline AxisControl stress_axis(double target, double max_strain_rate, double response_steps = 100.0) {
  AxisControl a;
  a.mode = AxisControl::Mode::Stress;
  a.target_stress = target;
  a.max_strain_rate = max_strain_rate;
  a.response_steps = response_steps;
  return a;
}

// Sets world.cell.lx_rate / ly_rate from the control and the current stress;
// `interval` is the number of steps until the next call (for the integral).
void apply_cell_control(World& world, CellControl& control, const Mat2& stress, double interval = 1.0);

// Largest relative error |sigma - target| / |target| over the stress-controlled axes (0 if none).
double cell_stress_error(const CellControl& control, const Mat2& stress);

// Voigt stiffness of each cell axis, (1/A) sum_c (kn n_a^2 + kt t_a^2) l_a^2.
Vec2 cell_axis_stiffness(const World& world);

}  // namespace granbend
