#pragma once
// Saved simulation states (format "granbend-state 2"): everything a later
// stage needs to continue it exactly: parameters, cell and its motion, shapes, particles
// (with velocities and boundary flags) and the contacts' tangential history.
// Plain text, doubles with 17 significant digits (exact round trip), one
// record per line:
//
//   granbend-state 2
//   time <t> step <n> dt <dt>
//   law <kn> <kt> <mu> <normal_damping_ratio> <tangential_damping_ratio>
//   params <density> <time_step_factor> <damping none|local|viscous> <damping_coefficient> <skin> <overlap_limit>
//   cell <periodic 0|1> <lx> <ly> <lx_rate> <ly_rate>     (version 1: no rates, read as 0)
//   shapes <count>, then per shape: circle | oval <aspect> <end_radius_factor> | nobby <n> <rho/R> <d/R>
//   particles <count>, then: <shape> <size> <x> <y> <theta> <vx> <vy> <w> <dof>
//   pairs <count>, then: <i> <j> <shift_x> <shift_y> <slots> {<group_i> <group_j> <spring>}...
//   end
#include <string>

#include "world.hpp"

namespace granbend {

inline constexpr int kStateFormatVersion = 2;

std::string serialize_state(const World& world);
World deserialize_state(const std::string& text, const std::string& source_name);

void save_state(const World& world, const std::string& path);  // atomic
World load_state(const std::string& path);                     // throws InputError

}  // namespace granbend
