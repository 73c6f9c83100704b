#pragma once
// FIRE, the fast inertial relaxation engine (Bitzek, Koskinen, Gaehler, Moseler & Gumbsch,
// Phys. Rev. Lett. 97, 170201, 2006): a minimiser made for jammed packings. Plain dynamics
// without body damping, in which, at every step, the velocities are turned towards the forces
// while the power P = F . v is positive (and the time step grows), and zeroed when it is not
// (and the time step shrinks). The packing's relaxations use it when asked
// (PackingParams::relaxation): it reaches the same kind of jammed state in a fraction of the
// steps of Cundall's local damping (docs/benchmarks.md, "Fewer steps: FIRE for the packing").
#include "fire_state.hpp"
#include "relax.hpp"

namespace granbend {

// The stage step() runs between collide and integrate while world.fire.active: the FIRE
// update of the velocities v(t - dt/2) with the forces F(t) (translations and rotations,
// each in its own space: a velocity and a spin are not added), and of world.dt. The kinetic
// energy it removes is counted as body damping in the energy budget.
void fire_stage(World& world);

// Starts a minimisation from the world's dt (what relax_fire does before relaxing); step() then
// runs fire_stage until world.fire.active is cleared.
void begin_fire(World& world, const FireParams& params = {});

// relax() with FIRE in place of the world's damping: the same criterion, cell control and
// observer; the world's damping style and dt are restored at the end.
RelaxResult relax_fire(World& world, const RelaxCriterion& criterion, CellControl* control,
                       const FireParams& params = {}, const StepObserver& observer = {});

}  // namespace granbend
