#pragma once
// The leapfrog integration of the particles (integrate.cpp), in three parts so that its blocks can
// run on collide's team as soon as the forces are added (world.cpp's step, collide_then):
// prepare (serial), each thread's share of the blocks, finish (serial: energy, the cell).
#include "world.hpp"

#include <cstddef>

namespace granbend {

// One block's sums (kParticleBlock particles), added in block order by finish_integrate.
struct IntegratePartial {
  double kin = 0.0, bnd_old = 0.0, bnd_new = 0.0, dmp_old = 0.0, dmp_new = 0.0;
  double state = 0.0;  // sum of the new x, y, theta, vx, vy, w: check_state's test, on the same pass
};

struct IntegrateJob {
  double sx = 1.0, sy = 1.0;  // the cell's affine map of the centres: x <- x * L(t+dt)/L(t)
  std::size_t n = 0, blocks = 0;
  IntegratePartial* partial = nullptr;  // one per block, in the calling thread's scratch
};

IntegrateJob prepare_integrate(World& world);
// Thread t of a team of `team`: its run of blocks (the particle stages' split, world.hpp).
void integrate_share(World& world, const IntegrateJob& job, int t, int team);
// The energy bookkeeping and the cell's update; returns the sum of the new state (check_state_sum).
double finish_integrate(World& world, const IntegrateJob& job);
// All three, on the particle stages' threads.
double integrate_returning_state(World& world);

}  // namespace granbend
