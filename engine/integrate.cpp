// The leapfrog step of the particles with damping (integrate.hpp). This file is compiled with
// -fno-trapping-math (engine/CMakeLists.txt): it lets GCC compute both sides of a select and so
// vectorise the first pass below; it changes no value, only whether a floating-point exception
// flag could be raised, which nothing reads. And with -ffp-contract=off: the default build has no
// FMA, and the AVX2 clone does not enable it, but a build with -march=native could otherwise fuse
// a * b + c differently in the clones and give other bits on other processors.
#include "integrate.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>

namespace granbend {

namespace {

// One block's per-particle terms of the sums (the first pass's output, the second pass's input).
struct BlockScratch {
  alignas(64) double kin[kParticleBlock], bnd_old[kParticleBlock], bnd_new[kParticleBlock];
  alignas(64) double dmp_old[kParticleBlock], dmp_new[kParticleBlock], state[kParticleBlock];
  // The block's DOF flags widened to the doubles' width: with one-byte flags GCC vectorises the
  // kernel 32 particles at a time and spills most of its registers (a 4096-disk step's integration
  // 1.6x as long); with 64-bit flags it takes four, as the doubles.
  alignas(64) std::uint64_t dof[kParticleBlock];
};

// First pass over particles [first, last): the leapfrog update, v(t+dt/2) = v(t-dt/2) + a(t) dt,
// x(t+dt) = x(t) + v(t+dt/2) dt, with the damping force of kStyle, on velocities relative to
// the mean flow (DampingReference) when kReference, and each particle's terms of the block's sums
// (the energy's when kEnergy), each the very expression `sum += term` added before. Branch-free
// (selects): vectorised, with AVX2 where the processor has it (no FMA: the same roundings).
// (The columns are parameters: GCC honours __restrict on a function's parameters, not on local
// pointers, and without it would have to test 84 pairs of columns for overlap before vectorising.)
// kAllFree: no DOF of the block is prescribed, so its flags are not read (dofs may be null).
template <DampingStyle kStyle, bool kReference, bool kEnergy, bool kAllFree>
__attribute__((target_clones("avx2", "default"))) void leapfrog_kernel(std::size_t count, double dt, double sx, double sy, double alpha, double free_drag,
                     const DampingReference& ref, const double* __restrict fx_c, const double* __restrict fy_c,
                     const double* __restrict tz_c, const double* __restrict fx_e, const double* __restrict fy_e,
                     const double* __restrict tz_e, const double* __restrict mass, const double* __restrict inertia,
                     const double* __restrict inv_mass, const double* __restrict inv_inertia,
                     const std::uint64_t* __restrict dofs, double* __restrict x, double* __restrict y,
                     double* __restrict theta, double* __restrict vx, double* __restrict vy, double* __restrict w,
                     double* __restrict t_kin, double* __restrict t_bnd_old, double* __restrict t_bnd_new,
                     double* __restrict t_dmp_old, double* __restrict t_dmp_new, double* __restrict t_state) {
  const double ox = ref.origin.x(), oy = ref.origin.y(), exx = ref.exx, psi = ref.psi, eyy = ref.eyy;
  for (std::size_t k = 0; k < count; ++k) {
    const double fcx = fx_c[k], fcy = fy_c[k], tcz = tz_c[k];
    const double fx = fcx + fx_e[k], fy = fcy + fy_e[k], tz = tcz + tz_e[k];
    const double vx0 = vx[k], vy0 = vy[k], w0 = w[k];
    const double m = mass[k], mi = inertia[k], im = inv_mass[k], ii = inv_inertia[k];
    // Velocities relative to the mean flow (DampingReference::subtract_from): what damping acts on.
    double ux = vx0, uy = vy0, uw = w0;
    if constexpr (kReference) {
      const double rx = x[k] - ox, ry = y[k] - oy;
      ux -= exx * rx + psi * rx * ry;
      uy -= eyy * ry;
      uw += psi * rx;
    }
    double dx = 0.0, dy = 0.0, dz = 0.0;
    if constexpr (kStyle == DampingStyle::CundallLocal) {
      // F <- F - alpha |F| sign(v), per degree of freedom (Cundall 1987); with no contact force a
      // viscous drag (WorldParams::free_drag). (sign as a select: the same +-1 and +0 as (v>0)-(v<0))
      const bool no_contact = (fcx == 0.0) & (fcy == 0.0) & (tcz == 0.0);
      const double sgx = ux > 0.0 ? 1.0 : (ux < 0.0 ? -1.0 : 0.0);
      const double sgy = uy > 0.0 ? 1.0 : (uy < 0.0 ? -1.0 : 0.0);
      const double sgz = uw > 0.0 ? 1.0 : (uw < 0.0 ? -1.0 : 0.0);
      dx = no_contact ? -free_drag * m * ux : -alpha * std::abs(fx) * sgx;
      dy = no_contact ? -free_drag * m * uy : -alpha * std::abs(fy) * sgy;
      dz = no_contact ? -free_drag * mi * uw : -alpha * std::abs(tz) * sgz;
    } else if constexpr (kStyle == DampingStyle::GlobalViscous) {
      dx = -alpha * m * ux;
      dy = -alpha * m * uy;
      dz = -alpha * mi * uw;
    }
    const std::uint64_t dof = kAllFree ? std::uint64_t{kDofFree} : dofs[k];
    const double vx1 = (dof & kPrescribedX) ? vx0 : vx0 + (fx + dx) * im * dt;
    const double vy1 = (dof & kPrescribedY) ? vy0 : vy0 + (fy + dy) * im * dt;
    const double w1 = (dof & kPrescribedRotation) ? w0 : w0 + (tz + dz) * ii * dt;
    vx[k] = vx1;
    vy[k] = vy1;
    w[k] = w1;
    const double x1 = x[k] * sx + vx1 * dt, y1 = y[k] * sy + vy1 * dt, theta1 = theta[k] + w1 * dt;
    x[k] = x1;
    y[k] = y1;
    theta[k] = theta1;
    t_state[k] = x1 + y1 + theta1 + vx1 + vy1 + w1;
    if constexpr (kEnergy) {
      // Energy: K~ = 1/2 m v_old v_new; boundary and damping power against v_old (backward half
      // of a trapezoid) and v_new (forward half), see energy_budget.hpp.
      const double fex = fx_e[k], fey = fy_e[k], tez = tz_e[k];
      const double kin_free = m * (vx0 * vx1 + vy0 * vy1) + mi * w0 * w1;
      const double bnd_old_free = fex * vx0 + fey * vy0 + tez * w0;
      const double bnd_new_free = fex * vx1 + fey * vy1 + tez * w1;
      const double dmp_old_free = dx * vx0 + dy * vy0 + dz * w0;
      const double dmp_new_free = dx * vx1 + dy * vy1 + dz * w1;
      if constexpr (kAllFree) {  // (a block with no prescribed DOF: most of them)
        t_kin[k] = kin_free;
        t_bnd_old[k] = bnd_old_free;
        t_bnd_new[k] = bnd_new_free;
        t_dmp_old[k] = dmp_old_free;
        t_dmp_new[k] = dmp_new_free;
        continue;
      }
      // A prescribed DOF: its kinetic energy is the boundary's; the reaction -(contact + external)
      // does the boundary work at the prescribed velocity.
      const bool px = dof & kPrescribedX, py = dof & kPrescribedY, pr = dof & kPrescribedRotation;
      const double kin_held = (px ? 0.0 : m * vx0 * vx1) + (py ? 0.0 : m * vy0 * vy1) + (pr ? 0.0 : mi * w0 * w1);
      const double bx = px ? -fcx : fex, by = py ? -fcy : fey, bz = pr ? -tcz : tez;
      const double bnd_old_held = bx * vx0 + by * vy0 + bz * w0;
      const double bnd_new_held = bx * vx1 + by * vy1 + bz * w1;
      const double dmp_old_held = (px ? 0.0 : dx * vx0) + (py ? 0.0 : dy * vy0) + (pr ? 0.0 : dz * w0);
      const double dmp_new_held = (px ? 0.0 : dx * vx1) + (py ? 0.0 : dy * vy1) + (pr ? 0.0 : dz * w1);
      const bool free = dof == kDofFree;
      t_kin[k] = free ? kin_free : kin_held;
      t_bnd_old[k] = free ? bnd_old_free : bnd_old_held;
      t_bnd_new[k] = free ? bnd_new_free : bnd_new_held;
      t_dmp_old[k] = free ? dmp_old_free : dmp_old_held;
      t_dmp_new[k] = free ? dmp_new_free : dmp_new_held;
    }
  }
}

template <DampingStyle kStyle, bool kReference, bool kEnergy, bool kAllFree>
void leapfrog_block(World& world, double sx, double sy, std::size_t first, std::size_t last, BlockScratch& s) {
  Particles& p = world.particles;
  const DampingReference ref = world.damping_reference;
  if constexpr (!kAllFree) std::copy(p.dof.data() + first, p.dof.data() + last, s.dof);
  leapfrog_kernel<kStyle, kReference, kEnergy, kAllFree>(
      last - first, world.dt, sx, sy, world.params.damping_coefficient, world.params.free_drag, ref,
      p.fx.data() + first, p.fy.data() + first, p.tz.data() + first, p.fx_ext.data() + first,
      p.fy_ext.data() + first, p.tz_ext.data() + first, p.mass.data() + first, p.inertia.data() + first,
      p.inv_mass.data() + first, p.inv_inertia.data() + first, kAllFree ? nullptr : s.dof, p.x.data() + first,
      p.y.data() + first, p.theta.data() + first, p.vx.data() + first, p.vy.data() + first, p.w.data() + first,
      s.kin, s.bnd_old, s.bnd_new, s.dmp_old, s.dmp_new, s.state);
}

// Second pass: the block's sums of the terms in particle order (scalar: one loop's roundings).
template <bool kEnergy>
IntegratePartial block_sums(std::size_t count, const BlockScratch& s) {
  IntegratePartial sum;
  for (std::size_t k = 0; k < count; ++k) {
    sum.state += s.state[k];
    if constexpr (kEnergy) {
      sum.kin += s.kin[k];
      sum.bnd_old += s.bnd_old[k];
      sum.bnd_new += s.bnd_new[k];
      sum.dmp_old += s.dmp_old[k];
      sum.dmp_new += s.dmp_new[k];
    }
  }
  return sum;
}

template <DampingStyle kStyle, bool kReference>
void leapfrog(World& world, const IntegrateJob& job, std::size_t b0, std::size_t b1) {
  BlockScratch s;
  for (std::size_t b = b0; b < b1; ++b) {
    const std::size_t first = b * kParticleBlock, last = std::min(job.n, (b + 1) * kParticleBlock);
    const std::uint8_t* dof = world.particles.dof.data();
    const bool all_free = std::all_of(dof + first, dof + last, [](std::uint8_t d) { return d == kDofFree; });
    if (world.energy.enabled) {
      if (all_free)
        leapfrog_block<kStyle, kReference, true, true>(world, job.sx, job.sy, first, last, s);
      else
        leapfrog_block<kStyle, kReference, true, false>(world, job.sx, job.sy, first, last, s);
      job.partial[b] = block_sums<true>(last - first, s);
    } else {
      if (all_free)
        leapfrog_block<kStyle, kReference, false, true>(world, job.sx, job.sy, first, last, s);
      else
        leapfrog_block<kStyle, kReference, false, false>(world, job.sx, job.sy, first, last, s);
      job.partial[b] = block_sums<false>(last - first, s);
    }
  }
}

template <bool kReference>
void leapfrog_style(World& world, const IntegrateJob& job, std::size_t b0, std::size_t b1) {
  switch (world.params.damping) {
    case DampingStyle::None: leapfrog<DampingStyle::None, kReference>(world, job, b0, b1); return;
    case DampingStyle::CundallLocal: leapfrog<DampingStyle::CundallLocal, kReference>(world, job, b0, b1); return;
    case DampingStyle::GlobalViscous: leapfrog<DampingStyle::GlobalViscous, kReference>(world, job, b0, b1); return;
  }
}

// Returns the sum of the new state (IntegratePartial::state), for check_state_sum.
template <bool kEnergy>
double finish_integrate(World& world, const IntegrateJob& job) {
  Cell& cell = world.cell;
  const double dt = world.dt;
  const double sx = job.sx, sy = job.sy;
  const std::size_t blocks = job.blocks;
  const IntegratePartial* const partial = job.partial;
  double kin = 0.0, bnd_old = 0.0, bnd_new = 0.0, dmp_old = 0.0, dmp_new = 0.0, state = 0.0;
  for (std::size_t b = 0; b < blocks; ++b) {
    state += partial[b].state;
    kin += partial[b].kin;
    bnd_old += partial[b].bnd_old;
    bnd_new += partial[b].bnd_new;
    dmp_old += partial[b].dmp_old;
    dmp_new += partial[b].dmp_new;
  }
  if constexpr (kEnergy) {
    EnergyAccumulators& e = world.energy;
    // Cell: W = -sum_c F . (D l) dt (energy_budget.hpp), the affine
    // displacement of the last step (backward half) and of this one (forward).
    const double rx = cell.periodic ? cell.strain_rate_x() : 0.0, ry = cell.periodic ? cell.strain_rate_y() : 0.0;
    // The backward halves close the last step's trapezoids, over the last step's dt (the same as
    // this one's unless a minimiser changed it).
    const double dt_old = e.last_dt > 0.0 ? e.last_dt : dt;
    const double cell_old = -0.5 * (e.sum_fl_x * e.last_rate_x + e.sum_fl_y * e.last_rate_y) * dt_old;
    const double cell_new = -0.5 * (e.sum_fl_x * rx + e.sum_fl_y * ry) * dt;
    e.kinetic = 0.5 * kin;
    if (!e.started) {
      double en = 0.0, et = 0.0;
      contact_elastic_energy(world, en, et);
      e.started = true;
      e.start_step = world.step_count;
      e.initial = e.kinetic + en + et;
      e.boundary_work = e.body_damping = e.friction = e.contact_damping = e.opened = 0.0;
    } else {
      e.boundary_work += e.pending_boundary + 0.5 * dt_old * bnd_old + cell_old;
      e.body_damping -= e.pending_damping + 0.5 * dt_old * dmp_old;
    }
    e.pending_boundary = 0.5 * dt * bnd_new + cell_new;
    e.pending_damping = 0.5 * dt * dmp_new;
    e.last_rate_x = rx;
    e.last_rate_y = ry;
    e.last_dt = dt;
  }
  if (cell.periodic) {
    cell.lx *= sx;
    cell.ly *= sy;
  }
  return state;
}

}  // namespace

IntegrateJob prepare_integrate(World& world) {
  const Cell& cell = world.cell;
  const double dt = world.dt;
  IntegrateJob job;
  job.n = world.particles.count();
  job.sx = cell.periodic ? (cell.lx + cell.lx_rate * dt) / cell.lx : 1.0;
  job.sy = cell.periodic ? (cell.ly + cell.ly_rate * dt) / cell.ly : 1.0;
  job.blocks = (job.n + kParticleBlock - 1) / kParticleBlock;
  static thread_local std::vector<IntegratePartial> scratch;
  scratch.resize(job.blocks);
  job.partial = scratch.data();
  return job;
}

// Thread t of a team of `team`: its run of blocks (the particle stages' split, world.hpp).
void integrate_share(World& world, const IntegrateJob& job, int t, int team) {
  const auto [b0, b1] = team_blocks(job.blocks, static_cast<std::size_t>(t), static_cast<std::size_t>(team));
  if (world.damping_reference.active)
    leapfrog_style<true>(world, job, b0, b1);
  else
    leapfrog_style<false>(world, job, b0, b1);
}

double finish_integrate(World& world, const IntegrateJob& job) {
  return world.energy.enabled ? finish_integrate<true>(world, job) : finish_integrate<false>(world, job);
}

double integrate_returning_state(World& world) {
  const IntegrateJob job = prepare_integrate(world);
  const int threads = particle_threads(world);
  if (threads > 1) {  // (a serial world never enters an OpenMP region)
#pragma omp parallel num_threads(threads)
    integrate_share(world, job, omp_get_thread_num(), omp_get_num_threads());
  } else {
    integrate_share(world, job, 0, 1);
  }
  return finish_integrate(world, job);
}


void integrate(World& world) { integrate_returning_state(world); }

}  // namespace granbend
