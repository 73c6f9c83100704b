#include "world.hpp"

#include "circle_pairs.hpp"

#include "fire.hpp"
#include "integrate.hpp"
#include "orientation_trig.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <omp.h>
#include <sstream>

namespace granbend {

NumericalBlowup::NumericalBlowup(std::uint64_t step_, std::int64_t particle_, const std::string& what)
    : std::runtime_error("numerical blow-up at step " + std::to_string(step_) +
                         (particle_ >= 0 ? ", particle " + std::to_string(particle_) : std::string()) + ": " +
                         what),
      step(step_),
      particle(particle_) {}

namespace {
void require(bool ok, const char* name, double value, const char* expected) {
  if (ok) return;
  std::ostringstream msg;
  msg << "invalid parameter " << name << " = " << value << ": expected " << expected;
  throw std::invalid_argument(msg.str());
}
bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }
bool finite_nonnegative(double v) { return std::isfinite(v) && v >= 0.0; }
}  // namespace

void check_params(const WorldParams& p) {
  require(finite_positive(p.law.kn), "kn", p.law.kn, "a finite value > 0");
  require(finite_nonnegative(p.law.kt), "kt", p.law.kt, "a finite value >= 0");
  require(finite_nonnegative(p.law.mu), "mu", p.law.mu, "a finite value >= 0");
  require(finite_nonnegative(p.law.normal_damping_ratio) && p.law.normal_damping_ratio < 1.0,
          "normal_damping_ratio", p.law.normal_damping_ratio, "a value in [0, 1)");
  require(finite_nonnegative(p.law.tangential_damping_ratio) && p.law.tangential_damping_ratio < 1.0,
          "tangential_damping_ratio", p.law.tangential_damping_ratio, "a value in [0, 1)");
  require(finite_positive(p.density), "density", p.density, "a finite value > 0");
  require(finite_positive(p.time_step_factor), "time_step_factor", p.time_step_factor, "a finite value > 0");
  require(finite_nonnegative(p.damping_coefficient), "damping_coefficient", p.damping_coefficient,
          "a finite value >= 0");
  if (p.damping == DampingStyle::CundallLocal)
    require(p.damping_coefficient < 1.0, "damping_coefficient", p.damping_coefficient,
            "alpha < 1 for local damping");
  require(finite_nonnegative(p.free_drag), "free_drag", p.free_drag, "a finite value >= 0");
  require(finite_positive(p.skin), "skin", p.skin, "a finite value > 0");
  require(finite_nonnegative(p.circle_pair_skin), "circle_pair_skin", p.circle_pair_skin, "a finite value >= 0");
  require(finite_positive(p.overlap_limit), "overlap_limit", p.overlap_limit, "a finite value > 0");
}

int add_shape(World& world, const ShapeSpec& spec) {
  if (world.shapes.size() >= 255) throw std::length_error("at most 255 shape templates per world");
  ShapeTemplate shape = make_shape(spec);
  if (shape.circles.size() > static_cast<std::size_t>(kMaxCirclesPerShape))
    throw std::invalid_argument("a shape may have at most " + std::to_string(kMaxCirclesPerShape) + " circles");
  world.shapes.push_back(std::move(shape));
  world.shape_specs.push_back(spec);
  return static_cast<int>(world.shapes.size() - 1);
}

int find_or_add_shape(World& world, const ShapeSpec& spec) {
  for (std::size_t k = 0; k < world.shape_specs.size(); ++k) {
    const ShapeSpec& s = world.shape_specs[k];
    const bool same = s.kind == spec.kind &&
                      (s.kind != ShapeKind::Oval || (s.oval.aspect_ratio == spec.oval.aspect_ratio &&
                                                     s.oval.end_radius_factor == spec.oval.end_radius_factor)) &&
                      (s.kind != ShapeKind::Nobby ||
                       (s.nobby.satellites == spec.nobby.satellites &&
                        s.nobby.satellite_radius_ratio == spec.nobby.satellite_radius_ratio &&
                        s.nobby.satellite_distance_ratio == spec.nobby.satellite_distance_ratio));
    if (same) return static_cast<int>(k);
  }
  return add_shape(world, spec);
}

std::uint32_t add_particle(World& world, int shape_index, double size, Vec2 position, double angle) {
  if (shape_index < 0 || shape_index >= static_cast<int>(world.shapes.size()))
    throw std::out_of_range("add_particle: no shape template " + std::to_string(shape_index));
  if (!(std::isfinite(size) && size > 0.0)) throw std::invalid_argument("add_particle: size must be finite and > 0");
  if (!position.allFinite() || !std::isfinite(angle))
    throw std::invalid_argument("add_particle: position and angle must be finite");
  const ShapeTemplate& shape = world.shapes[static_cast<std::size_t>(shape_index)];
  Particles& p = world.particles;
  Circles& c = world.circles;
  Arcs& a = world.arcs;
  const auto index = static_cast<std::uint32_t>(p.count());
  const double rho = world.params.density;
  const double mass = rho * shape.area * size * size;                       // m = rho A s^2
  const double inertia = rho * shape.polar_moment * size * size * size * size;  // I = rho J s^4
  // 1/m and 1/I must be finite too, or the integrator silently produces inf/NaN.
  if (!(std::isnormal(mass) && std::isnormal(inertia) && std::isnormal(1.0 / mass) && std::isnormal(1.0 / inertia)))
    throw std::invalid_argument("add_particle: size " + std::to_string(size) +
                                " gives a mass or moment of inertia out of floating-point range");
  p.shape.push_back(static_cast<std::uint8_t>(shape_index));
  p.size.push_back(size);
  p.mass.push_back(mass);
  p.inertia.push_back(inertia);
  p.inv_mass.push_back(1.0 / mass);
  p.inv_inertia.push_back(1.0 / inertia);
  p.bound_radius.push_back(shape.bounding_radius * size);
  p.circle_begin.push_back(static_cast<std::uint32_t>(c.count()));
  p.circle_count.push_back(static_cast<std::uint32_t>(shape.circles.size()));
  p.x.push_back(position.x());
  p.y.push_back(position.y());
  p.theta.push_back(angle);
  for (auto* v : {&p.vx, &p.vy, &p.w, &p.fx, &p.fy, &p.tz, &p.fx_ext, &p.fy_ext, &p.tz_ext}) v->push_back(0.0);
  p.dof.push_back(kDofFree);
  double cs, sn;
  orientation_cos_sin(1, &angle, &cs, &sn);  // (the function update_geometry caches them with)
  p.cos_theta.push_back(cs);
  p.sin_theta.push_back(sn);
  for (std::size_t k = 0; k < shape.circles.size(); ++k) {
    const OutlineCircle& oc = shape.circles[k];
    c.owner.push_back(index);
    c.bx.push_back(oc.center.x() * size);
    c.by.push_back(oc.center.y() * size);
    c.radius.push_back(oc.radius * size);
    c.group.push_back(oc.history_group);
    c.arc_begin.push_back(static_cast<std::uint32_t>(a.count()));
    std::uint32_t arcs_of_circle = 0;
    if (shape.kind == ShapeKind::Nobby) {
      // A nobby's circles collide as whole circles (a clump): near a concave
      // corner a neighbour touches both circles, and a contact never vanishes
      // with a finite overlap, so the contact potential stays continuous and
      // an elastic assembly conserves energy. Spans matter only for ovals,
      // whose arcs are pieces of much larger circles.
      a.mid_x.push_back(1.0);
      a.mid_y.push_back(0.0);
      a.cos_half.push_back(-2.0);
      a.sin_half.push_back(0.0);
      ++arcs_of_circle;
    }
    for (const OutlineArc& arc : shape.arcs) {
      if (shape.kind == ShapeKind::Nobby) break;
      if (arc.circle != static_cast<int>(k)) continue;
      const double mid = arc.start + 0.5 * arc.span;
      a.mid_x.push_back(std::cos(mid));
      a.mid_y.push_back(std::sin(mid));
      const bool full = arc.span >= 2.0 * kPi - 1e-12;
      a.cos_half.push_back(full ? -2.0 : std::cos(0.5 * arc.span));
      a.sin_half.push_back(full ? 0.0 : std::sin(0.5 * arc.span));
      ++arcs_of_circle;
    }
    c.arc_count.push_back(arcs_of_circle);
    const Vec2 wc = position + rotate(oc.center * size, angle);
    c.wx.push_back(wc.x());
    c.wy.push_back(wc.y());
  }
  world.pair_list.valid = false;
  reset_energy_budget(world);  // a new body brings energy no boundary put in
  return index;
}

std::vector<std::int64_t> remove_particles(World& world, const std::vector<bool>& keep) {
  Particles& p = world.particles;
  const std::size_t n = p.count();
  if (keep.size() != n) throw std::invalid_argument("remove_particles: keep has the wrong size");
  std::vector<std::int64_t> map(n, -1);
  Particles q;
  Circles c;
  Arcs a;
  const Circles& oc = world.circles;
  const Arcs& oa = world.arcs;
  std::int64_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    map[i] = next++;
    q.shape.push_back(p.shape[i]);
    q.size.push_back(p.size[i]);
    q.mass.push_back(p.mass[i]);
    q.inertia.push_back(p.inertia[i]);
    q.inv_mass.push_back(p.inv_mass[i]);
    q.inv_inertia.push_back(p.inv_inertia[i]);
    q.bound_radius.push_back(p.bound_radius[i]);
    q.circle_begin.push_back(static_cast<std::uint32_t>(c.count()));
    q.circle_count.push_back(p.circle_count[i]);
    q.x.push_back(p.x[i]);
    q.y.push_back(p.y[i]);
    q.theta.push_back(p.theta[i]);
    q.vx.push_back(p.vx[i]);
    q.vy.push_back(p.vy[i]);
    q.w.push_back(p.w[i]);
    q.fx.push_back(p.fx[i]);
    q.fy.push_back(p.fy[i]);
    q.tz.push_back(p.tz[i]);
    q.fx_ext.push_back(p.fx_ext[i]);
    q.fy_ext.push_back(p.fy_ext[i]);
    q.tz_ext.push_back(p.tz_ext[i]);
    q.dof.push_back(p.dof[i]);
    q.cos_theta.push_back(p.cos_theta[i]);
    q.sin_theta.push_back(p.sin_theta[i]);
    for (std::uint32_t k = p.circle_begin[i]; k < p.circle_begin[i] + p.circle_count[i]; ++k) {
      c.owner.push_back(static_cast<std::uint32_t>(map[i]));
      c.bx.push_back(oc.bx[k]);
      c.by.push_back(oc.by[k]);
      c.radius.push_back(oc.radius[k]);
      c.group.push_back(oc.group[k]);
      c.arc_begin.push_back(static_cast<std::uint32_t>(a.count()));
      c.arc_count.push_back(oc.arc_count[k]);
      c.wx.push_back(oc.wx[k]);
      c.wy.push_back(oc.wy[k]);
      for (std::uint32_t m = oc.arc_begin[k]; m < oc.arc_begin[k] + oc.arc_count[k]; ++m) {
        a.mid_x.push_back(oa.mid_x[m]);
        a.mid_y.push_back(oa.mid_y[m]);
        a.cos_half.push_back(oa.cos_half[m]);
        a.sin_half.push_back(oa.sin_half[m]);
      }
    }
  }
  world.particles = std::move(q);
  world.circles = std::move(c);
  world.arcs = std::move(a);
  // The map is monotonic, so the surviving pairs stay sorted; the next step
  // rebuilds the list and carries their history over.
  std::vector<NeighborPair> kept;
  for (NeighborPair pair : world.pair_list.pairs) {
    if (map[pair.i] < 0 || map[pair.j] < 0) continue;
    pair.i = static_cast<std::uint32_t>(map[pair.i]);
    pair.j = static_cast<std::uint32_t>(map[pair.j]);
    kept.push_back(pair);
  }
  world.pair_list.pairs = std::move(kept);
  world.pair_list.valid = false;
  world.contacts.clear();
  reset_energy_budget(world);  // the removed bodies take their energy along
  return map;
}

void update_time_step(World& world) {
  const Particles& p = world.particles;
  double m_min = std::numeric_limits<double>::infinity();
  for (double m : p.mass) m_min = std::min(m_min, m);
  if (!std::isfinite(m_min)) throw std::logic_error("update_time_step: the world has no particles");
  const double k = std::max(world.params.law.kn, world.params.law.kt);
  world.dt = world.params.time_step_factor * std::sqrt(m_min / k);
}

namespace {
using Clock = std::chrono::steady_clock;
struct StageTimer {
  bool on;
  double& slot;
  Clock::time_point t0;
  StageTimer(bool enabled, double& s) : on(enabled), slot(s), t0(enabled ? Clock::now() : Clock::time_point{}) {}
  ~StageTimer() {
    if (on) slot += std::chrono::duration<double>(Clock::now() - t0).count();
  }
};

// update_geometry_range's loop, its columns as parameters: GCC honours __restrict there, so that a
// circle's stores do not make it load the particle's position and orientation again (through
// std::vector, every store of a double may alias them, as far as the compiler knows).
void place_circles(std::size_t first, std::size_t last, const double* __restrict x, const double* __restrict y,
                   const double* __restrict theta, const std::uint32_t* __restrict circle_begin,
                   const std::uint32_t* __restrict circle_count, const double* __restrict bx,
                   const double* __restrict by, double* __restrict cos_theta, double* __restrict sin_theta,
                   double* __restrict wx, double* __restrict wy) {
  // The range's orientations in one vectorised loop first (a disk's too, unused: its circle is at
  // its centre); std::sin and std::cos per particle had been 13 % of a 4096-oval step.
  orientation_cos_sin(last - first, theta + first, cos_theta + first, sin_theta + first);
  for (std::size_t i = first; i < last; ++i) {
    const std::uint32_t k0 = circle_begin[i], end = k0 + circle_count[i];
    // Circles have one circle at their centre: no rotation-dependent geometry.
    if (circle_count[i] == 1 && bx[k0] == 0.0 && by[k0] == 0.0) {
      wx[k0] = x[i];
      wy[k0] = y[i];
      continue;
    }
    const double cs = cos_theta[i], sn = sin_theta[i];
    const double xi = x[i], yi = y[i];
    for (std::uint32_t k = k0; k < end; ++k) {
      wx[k] = xi + cs * bx[k] - sn * by[k];
      wy[k] = yi + sn * bx[k] + cs * by[k];
    }
  }
}

}  // namespace

void update_geometry_range(World& world, std::size_t first, std::size_t last) {
  Particles& p = world.particles;
  Circles& c = world.circles;
  // Disks only (the last pair-list build's flag, valid as in collide_then): the circles' centres are
  // the particles', copied (the test below cost 32 instructions a disk). add_particle and
  // remove_particles append each particle's circles in particle order, so disk i owns circle i.
  const PairList& list = world.pair_list;
  if (list.valid && list.all_disks && list.x_built.size() == p.count()) {
    std::copy(p.x.begin() + first, p.x.begin() + last, c.wx.begin() + first);
    std::copy(p.y.begin() + first, p.y.begin() + last, c.wy.begin() + first);
    return;
  }
  place_circles(first, last, p.x.data(), p.y.data(), p.theta.data(), p.circle_begin.data(), p.circle_count.data(),
                c.bx.data(), c.by.data(), p.cos_theta.data(), p.sin_theta.data(), c.wx.data(), c.wy.data());
}

void update_geometry(World& world) {
  const std::size_t n = world.particles.count();
  const int threads = particle_threads(world);
  if (threads > 1) {  // (a serial world never enters an OpenMP region: no team set-up per step)
    const std::size_t blocks = (n + kParticleBlock - 1) / kParticleBlock;
#pragma omp parallel num_threads(threads)
    {
      const auto [b0, b1] = team_blocks(blocks, static_cast<std::size_t>(omp_get_thread_num()), static_cast<std::size_t>(omp_get_num_threads()));
      for (std::size_t b = b0; b < b1; ++b) update_geometry_range(world, b * kParticleBlock, std::min(n, (b + 1) * kParticleBlock));
    }
  } else {
    update_geometry_range(world, 0, n);
  }
}

namespace {
// check_state's verdict on the sum of every particle's x, y, theta, vx, vy, w: finite values sum to
// a finite number, so one branch-free pass (integrate's, or check_state's) tests them all, and
// only the rare failing case looks for its particle.
void check_state_sum(const World& world, double acc) {
  const Particles& p = world.particles;
  const std::size_t n = p.count();
  if (std::isfinite(acc) && std::isfinite(world.cell.lx) && std::isfinite(world.cell.ly) && world.cell.lx > 0.0 &&
      world.cell.ly > 0.0)
    return;
  for (std::size_t i = 0; i < n; ++i) {
    const double v[] = {p.x[i], p.y[i], p.theta[i], p.vx[i], p.vy[i], p.w[i]};
    for (double value : v)
      if (!std::isfinite(value))
        throw NumericalBlowup(world.step_count, static_cast<std::int64_t>(i), "non-finite position or velocity");
  }
  if (!std::isfinite(acc))  // finite values summing to overflow: velocities have run away
    throw NumericalBlowup(world.step_count, -1, "positions or velocities overflow");
  throw NumericalBlowup(world.step_count, -1, "the periodic cell collapsed or became non-finite");
}
}  // namespace


namespace {
// update_pairs and update_geometry on one team: each thread measures its particles' displacements,
// every thread then reads the same verdict from all of them and, when the list holds, places its
// particles' outline circles. A rebuild (its own serial stage) is followed by update_geometry.
void pairs_and_geometry_on_team(World& world, int threads) {
  Profile& prof = world.profile;
  const bool on = world.profile_enabled;
  const std::size_t n = world.particles.count();
  const std::size_t blocks = (n + kParticleBlock - 1) / kParticleBlock;
  static thread_local std::vector<double> displacement2, mask_motion;
  displacement2.assign(blocks, 0.0);
  double* const d2 = displacement2.data();
  // (the nobbies' circle pairs: their check's pass over the particles on this team, circle_pairs.hpp)
  const bool masks = circle_pair_masks_current(world);
  if (masks) mask_motion.assign(blocks, 0.0);
  double* const motion = mask_motion.data();
  bool rebuild = false;
  const Clock::time_point t0 = on ? Clock::now() : Clock::time_point{};
  Clock::time_point t1 = t0;
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num()), team = static_cast<std::size_t>(omp_get_num_threads());
    const auto [b0, b1] = team_blocks(blocks, t, team);
    for (std::size_t b = b0; b < b1; ++b) d2[b] = pair_displacement2(world, b * kParticleBlock, std::min(n, (b + 1) * kParticleBlock));
#pragma omp barrier
    double largest = 0.0;
    for (std::size_t b = 0; b < blocks; ++b) largest = std::max(largest, d2[b]);
    const bool need = pairs_need_rebuild_for(world, largest);  // (the same on every thread)
    if (t == 0) {
      rebuild = need;
      if (on) t1 = Clock::now();
    }
    if (!need)
      for (std::size_t b = b0; b < b1; ++b) {
        const std::size_t first = b * kParticleBlock, last = std::min(n, (b + 1) * kParticleBlock);
        update_geometry_range(world, first, last);
        if (masks) motion[b] = circle_pair_motion(world, first, last);
      }
  }
  if (masks && !rebuild) set_circle_pair_motion(world, circle_pair_motion_of_blocks(motion, blocks));
  if (on) {
    prof.update_pairs += std::chrono::duration<double>(t1 - t0).count();
    prof.update_geometry += std::chrono::duration<double>(Clock::now() - t1).count();
  }
  if (rebuild) {
    { StageTimer t(on, prof.update_pairs); rebuild_pairs(world); }
    { StageTimer t(on, prof.update_geometry); update_geometry(world); }
  }
}
}  // namespace

void step(World& world) {
  Profile& prof = world.profile;
  const bool on = world.profile_enabled;
  const std::uint64_t builds = world.pair_list.builds;
  // Pairs first: a rebuild wraps centres into the cell, and the outline
  // circles must follow them.
  const int threads = particle_threads(world);
  if (threads > 1 && world.pair_list.valid && world.pair_list.x_built.size() == world.particles.count()) {
    pairs_and_geometry_on_team(world, threads);
  } else {
    { StageTimer t(on, prof.update_pairs); update_pairs(world); }
    { StageTimer t(on, prof.update_geometry); update_geometry(world); }
  }
  double state_sum = 0.0;
  // (the energy budget's start, in integrate, and its check after this step read the records: the
  // contacts' elastic energy)
  // (and a step that rebuilt the pairs: the flexible boundary's ring is refreshed from them)
  const bool record = world.contacts_wanted || world.pair_list.builds != builds ||
                      (world.energy.enabled &&
                       (!world.energy.started || (world.step_count + 1) % kEnergyCheckInterval == 0));
  if (world.fire.active) {
    { StageTimer t(on, prof.collide); collide_then(world, nullptr, nullptr, record); }
    StageTimer t(on, prof.integrate);
    fire_stage(world);  // a minimiser's velocity update over every force (fire.hpp), then the step
    state_sum = integrate_returning_state(world);
  } else {
    // Integrate on collide's team as each thread's forces are done: one team start-up less per
    // step (about 3 us on this machine's two cores, against a 4096-disk step's 180).
    struct Fused {
      IntegrateJob job;
      bool timed;
      double seconds = 0.0;  // thread 0's integrate share, moved from collide's time to integrate's
    } fused{prepare_integrate(world), on};
    const Clock::time_point t0 = on ? Clock::now() : Clock::time_point{};
    collide_then(
        world,
        [](World& w, void* data, int thread, int team) {
          Fused& f = *static_cast<Fused*>(data);
          const bool timed = f.timed && thread == 0;
          const Clock::time_point s0 = timed ? Clock::now() : Clock::time_point{};
          integrate_share(w, f.job, thread, team);
          if (timed) f.seconds = std::chrono::duration<double>(Clock::now() - s0).count();
        },
        &fused, record);
    const Clock::time_point t1 = on ? Clock::now() : Clock::time_point{};
    state_sum = finish_integrate(world, fused.job);
    if (on) {
      prof.collide += std::chrono::duration<double>(t1 - t0).count() - fused.seconds;
      prof.integrate += fused.seconds + std::chrono::duration<double>(Clock::now() - t1).count();
    }
  }
  ++world.step_count;
  world.time += world.dt;
  {
    StageTimer t(on, prof.checks);
    check_state_sum(world, state_sum);  // (check_state, on integrate's pass over the new state)
    if (world.step_count % kEnergyCheckInterval == 0) check_energy_growth(world);
  }
  ++prof.steps;
}

void run(World& world, std::uint64_t steps) {
  for (std::uint64_t s = 0; s < steps; ++s) step(world);
}


void check_state(const World& world) {
  const Particles& p = world.particles;
  const std::size_t n = p.count();
  // (Threaded as integrate is: a serial pass pulled every particle's lines into one core's cache,
  // and the other core's integrate took 2.4 times as long for them: 4096 disks. step() takes the
  // sum from integrate's own pass instead.)
  const std::size_t blocks = (n + kParticleBlock - 1) / kParticleBlock;
  static thread_local std::vector<double> partial;
  partial.assign(blocks, 0.0);
  double* const sums = partial.data();
  auto block = [&p, n, sums](std::size_t b) {
    double s = 0.0;
    for (std::size_t i = b * kParticleBlock; i < std::min(n, (b + 1) * kParticleBlock); ++i)
      s += p.x[i] + p.y[i] + p.theta[i] + p.vx[i] + p.vy[i] + p.w[i];
    sums[b] = s;
  };
  const int threads = particle_threads(world);
  if (threads > 1) {
#pragma omp parallel num_threads(threads)
    {
      const auto [b0, b1] = team_blocks(blocks, static_cast<std::size_t>(omp_get_thread_num()), static_cast<std::size_t>(omp_get_num_threads()));
      for (std::size_t b = b0; b < b1; ++b) block(b);
    }
  } else {
    for (std::size_t b = 0; b < blocks; ++b) block(b);
  }
  double acc = 0.0;
  for (std::size_t b = 0; b < blocks; ++b) acc += sums[b];
  check_state_sum(world, acc);
}

void clear_boundary_conditions(World& world) {
  Particles& p = world.particles;
  std::fill(p.dof.begin(), p.dof.end(), kDofFree);
  std::fill(p.fx_ext.begin(), p.fx_ext.end(), 0.0);
  std::fill(p.fy_ext.begin(), p.fy_ext.end(), 0.0);
  std::fill(p.tz_ext.begin(), p.tz_ext.end(), 0.0);
}

}  // namespace granbend
