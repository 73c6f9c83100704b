#include "cell_control.hpp"

#include <algorithm>
#include <cmath>

namespace granbend {

Vec2 cell_axis_stiffness(const World& world) {
  const ContactLaw& law = world.params.law;
  Vec2 k = Vec2::Zero();
  for (const Contact& c : world.contacts) {
    const Vec2 n = c.normal, t = perp(c.normal), l = c.branch;
    k.x() += (law.kn * n.x() * n.x() + law.kt * t.x() * t.x()) * l.x() * l.x();
    k.y() += (law.kn * n.y() * n.y() + law.kt * t.y() * t.y()) * l.y() * l.y();
  }
  return k / world.cell.area();
}

namespace {
double axis_rate(AxisControl& a, double length, double stress, double stiffness, double dt, double interval) {
  switch (a.mode) {
    case AxisControl::Mode::Fixed: return 0.0;
    case AxisControl::Mode::StrainRate:
      if (a.reference_length <= 0.0) a.reference_length = length;
      return a.engineering_rate * a.reference_length;
    case AxisControl::Mode::Stress: {
      // Nothing touching carries no stress: close the gap at full speed.
      double rate = a.target_stress < 0.0 ? -a.max_strain_rate : a.max_strain_rate;
      if (stiffness > 0.0) {
        const double tau = a.response_steps * dt;
        const double e = (a.target_stress - stress) / (stiffness * tau);
        a.integral = std::clamp(a.integral + e * interval * dt / tau, -a.max_strain_rate, a.max_strain_rate);
        rate = e + a.integral;
      }
      return std::clamp(rate, -a.max_strain_rate, a.max_strain_rate) * length;
    }
  }
  return 0.0;
}
}  // namespace

void apply_cell_control(World& world, CellControl& control, const Mat2& stress, double interval) {
  const bool servo = control.x.mode == AxisControl::Mode::Stress || control.y.mode == AxisControl::Mode::Stress;
  const Vec2 k = servo ? cell_axis_stiffness(world) : Vec2::Zero();
  world.cell.lx_rate = axis_rate(control.x, world.cell.lx, stress(0, 0), k.x(), world.dt, interval);
  world.cell.ly_rate = axis_rate(control.y, world.cell.ly, stress(1, 1), k.y(), world.dt, interval);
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
