#pragma once
// The DEM world: parameters (WorldParams, fixed during a run) apart from the
// state (particles, cell, pairs, contacts). `step` reads as its stages:
// update pairs, update geometry, collide, integrate, check; each is a
// plain function over the SoA columns and is timed in the profile.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cell.hpp"
#include "contact.hpp"
#include "contact_law.hpp"
#include "energy_budget.hpp"
#include "fire_state.hpp"
#include "pair_list.hpp"
#include "particles.hpp"
#include "shape.hpp"
#include "shape_spec.hpp"

namespace granbend {

// Quasi-static relaxation styles (physics.md, "Units and scales").
enum class DampingStyle {
  None,           // plain Newtonian dynamics
  CundallLocal,   // F <- F - alpha |F| sign(v) per degree of freedom (PFC's local damping)
  GlobalViscous,  // F <- F - c m v (and T <- T - c I w), c in 1/time
};

struct WorldParams {
  ContactLaw law;
  double density = 1.0;              // mass per unit area
  // dt = time_step_factor * sqrt(m_min / max(kn, kt)); a single spring is
  // stable below 2 sqrt(m/k), the disk's rotation mode is sqrt(2) stiffer and a
  // particle has several contacts, hence a small factor.
  double time_step_factor = 0.1;
  DampingStyle damping = DampingStyle::CundallLocal;
  double damping_coefficient = 0.7;  // alpha (local) or c (global viscous)
  // Local damping is proportional to the net force, so it never slows a particle without
  // contacts: one kicked out of a force chain flies on at its speed (seen: 4e-3 D per unit time,
  // 100 times the flow, taking membrane particles and their links with it). With local damping,
  // a particle whose contact force and torque are zero gets the viscous drag -c m v (-c I w)
  // instead, c = free_drag [1/time]: it stops within v / c (0.1 D for such a kick) and does not
  // touch the quasi-static response (no contact force, no stress).
  double free_drag = 0.05;
  double skin = 0.15;                // Verlet skin [length]
  // The nobbies' circle pairs (circle_pairs.hpp) keep the outline circles within this distance of
  // touching [length]; 0 turns them off (collide then searches every step: the same bits).
  double circle_pair_skin = 0.05;
  // A contact overlap beyond this fraction of the smaller circle radius is a
  // numerical blow-up (the time step or the loading is too large).
  double overlap_limit = 0.25;
  // Threads that step this world (OpenMP, docs/benchmarks.md): 1 is serial. The results do not
  // depend on it, bit for bit: forces are added in the serial order, sums over fixed blocks.
  int threads = 1;
  // Fewer particles than this run on one thread whatever `threads` says: a team's start-up and
  // barriers (five per step) cost more than a small world's work (1024 spatially numbered disks:
  // 2 threads 0.75x one, ovals 1.13x; 4096: 1.27x and 1.5x; docs/benchmarks.md).
  std::size_t threads_from_particles = 4096;
  // How collide shares the pairs among threads (collide.cpp): Auto chooses by a measured cost;
  // the others force a way (tests and benchmarks; the results are the same bits every way).
  enum class ThreadSplit : std::uint8_t { Auto, Owners, Gather, Serial } thread_split = ThreadSplit::Auto;
  // How many pairs collide computes at once (collide.cpp): Auto is four where the processor has
  // AVX2, else two for disks and one for the ovals' persisting contacts; Two forces the SSE2 disk
  // loop and the ovals' scalar one, Four falls back to them without AVX2 (tests and benchmarks;
  // the same bits every way).
  enum class PairLanes : std::uint8_t { Auto, Two, Four } pair_lanes = PairLanes::Auto;
};

// Thrown when the state stops being physical; names the step and particle.
class NumericalBlowup : public std::runtime_error {
 public:
  NumericalBlowup(std::uint64_t step, std::int64_t particle, const std::string& what);
  std::uint64_t step;
  std::int64_t particle;  // -1 when no single particle is to blame
};

// The mean flow that body damping leaves alone. In the periodic cell the velocities are
// already relative to the cell's affine field; in open space a boundary that moves the
// assembly gives its field here, else local damping drags the whole flow (a body force
// alpha |F| against the motion, seen as a 5-13 % difference between the RVE's boundary and
// contact sums). Damping then acts on
//   v_1 - (exx (x_1 - o_1) + psi (x_1 - o_1)(x_2 - o_2)),   v_2 - eyy (x_2 - o_2),   w + psi (x_1 - o_1)
// (the flexible boundary's Eqs. 1-2, and a vertical rate it holds fixed).
struct DampingReference {
  bool active = false;
  Vec2 origin = Vec2::Zero();
  double exx = 0.0, psi = 0.0, eyy = 0.0;
  // The velocity (vx, vy, w) of a particle at (x, y) made relative to the flow, in place.
  void subtract_from(double x, double y, double& vx, double& vy, double& w) const {
    if (!active) return;
    const double rx = x - origin.x(), ry = y - origin.y();
    vx -= exx * rx + psi * rx * ry;
    vy -= eyy * ry;
    w += psi * rx;
  }
};

// Wall time spent per stage, accumulated over steps [seconds].
struct Profile {
  double update_geometry = 0, update_pairs = 0, collide = 0, integrate = 0, checks = 0;
  std::uint64_t steps = 0;
  double total() const { return update_geometry + update_pairs + collide + integrate + checks; }
};

struct World {
  WorldParams params;
  Cell cell;
  std::vector<ShapeSpec> shape_specs;   // what each template was made from
  std::vector<ShapeTemplate> shapes;
  Particles particles;
  Circles circles;
  Arcs arcs;
  PairList pair_list;
  ContactRecords contacts;  // contacts of the last force evaluation, if it recorded them
  // Whether the next step writes world.contacts. A loop that reads them only at some steps (the
  // servo's stress every kCellControlInterval steps, a check every check_interval) clears it for the
  // others (advance, relax.cpp); a step records anyway when its own energy check reads them.
  bool contacts_wanted = true;
  double dt = 0.0;                // set by update_time_step (or by hand)
  double time = 0.0;
  std::uint64_t step_count = 0;
  bool profile_enabled = true;
  Profile profile;
  EnergyAccumulators energy;      // energy_budget.hpp (energy.enabled switches it)
  DampingReference damping_reference;  // open space only
  FireState fire;                 // a FIRE minimisation in progress (fire.hpp), else inactive
};

// Restores World::contacts_wanted when it goes out of scope (a loop that sets it per step, also when
// a step throws).
struct ContactsWantedScope {
  explicit ContactsWantedScope(World& w) : world(w), saved(w.contacts_wanted) {}
  ~ContactsWantedScope() { world.contacts_wanted = saved; }
  ContactsWantedScope(const ContactsWantedScope&) = delete;
  ContactsWantedScope& operator=(const ContactsWantedScope&) = delete;
  World& world;
  bool saved;
};

// Validates parameters; throws std::invalid_argument naming the bad one.
void check_params(const WorldParams& params);

// Registers a shape template built from `spec`; returns its index.
int add_shape(World& world, const ShapeSpec& spec);
// Index of the template made from an equal spec, registering it if new.
int find_or_add_shape(World& world, const ShapeSpec& spec);
// Adds a particle of template `shape` with equivalent diameter `size`.
std::uint32_t add_particle(World& world, int shape, double size, Vec2 position, double angle);
// Removes all particles for which keep[p] is false (contacts between the
// remaining ones keep their history). Returns the old -> new index map (-1 =
// removed).
std::vector<std::int64_t> remove_particles(World& world, const std::vector<bool>& keep);

// dt from the smallest particle mass and the stiffer spring (see WorldParams).
void update_time_step(World& world);

// Advances the world by one time step.
void step(World& world);
void run(World& world, std::uint64_t steps);

// Threaded loops over particles (WorldParams::threads) go over blocks of this many, each thread a
// contiguous run of blocks (team_blocks), the same run in every stage: a particle's data then stay
// in one core's cache from stage to stage. Sums over particles add the blocks' partial sums in block
// order, on one thread as on many.
inline constexpr std::size_t kParticleBlock = 512;
// Thread t's run [first, second) of `blocks` blocks in a team of `team`: the one split of every
// threaded stage over particles, and of collide's pair blocks by the gather (which relies on it: a
// thread integrates, on collide's team, the particles whose forces it gathered).
inline std::pair<std::size_t, std::size_t> team_blocks(std::size_t blocks, std::size_t t, std::size_t team) {
  return {blocks * t / team, blocks * (t + 1) / team};
}
// (serial too when collide's split of the pairs does not pay: collide.cpp, PairList::ThreadSplit)
inline int particle_threads(const World& world) {
  const std::size_t n = world.particles.count();
  return n >= 2 * kParticleBlock && n >= world.params.threads_from_particles && world.pair_list.split.pays
             ? world.params.threads
             : 1;
}

// Stages (exposed for tests and benchmarks).
void update_geometry(World& world);
bool pairs_need_rebuild(const World& world);
// pairs_need_rebuild in parts (step() runs it and update_geometry on one team): the largest squared
// non-affine displacement of particles [first, last) since the last build of a valid list, and the
// verdict on the largest over all particles.
double pair_displacement2(const World& world, std::size_t first, std::size_t last);
bool pairs_need_rebuild_for(const World& world, double max_disp2);
// update_geometry of particles [first, last).
void update_geometry_range(World& world, std::size_t first, std::size_t last);
void rebuild_pairs(World& world);
void update_pairs(World& world);
void collide(World& world);
// collide, then `after(world, data, t, team)` on each thread t of collide's team as soon as the
// forces are added (inside collide's parallel region: step() integrates so, without a team of its
// own; a serial collide calls it once with t = 0, team = 1; not at all when collide throws).
// record: whether world.contacts get this evaluation's records (collide() always records; the
// gather records whatever it is asked, its forces come from the records).
using AfterForces = void (*)(World& world, void* data, int thread, int team);
void collide_then(World& world, AfterForces after, void* data, bool record = true);
void integrate(World& world);
void check_state(const World& world);

// Frees particles to move (clears prescribed DOFs and external loads).
void clear_boundary_conditions(World& world);

}  // namespace granbend
