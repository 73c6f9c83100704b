// Narrow phase and contact forces: for each Verlet pair, every touching pair of
// outline circles whose contact direction lies on an arc of both bodies is a
// contact; the linear-frictional law (contact_law.hpp) gives its force.
#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <sstream>
#include <type_traits>

#include <omp.h>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "circle_pairs.hpp"
#include "separation.hpp"
#include "world.hpp"

namespace granbend {

namespace {

struct Touch {
  std::int16_t gi, gj;
  std::uint8_t ci, cj;  // the touching outline circles, offsets within each body's (ContactSlot's hint)
  double nx, ny;     // unit normal from i's circle to j's circle
  double overlap;
  double px, py;     // contact point (midway between the two surfaces)
};

// The energy sums of one block of pairs (kPairBlock): blocks are summed in their order, so that
// the totals do not depend on how many threads computed them.
struct EnergyPartial {
  double friction = 0.0, dashpot = 0.0, opened = 0.0, sum_fl_x = 0.0, sum_fl_y = 0.0;
};

// What every contact of one force evaluation shares: raw column pointers
// (no aliasing between columns, so the compiler keeps them in registers) and
// the contact output buffer, grown by hand.
struct CollideContext {
  const double* __restrict x;
  const double* __restrict y;
  const double* __restrict vx;
  const double* __restrict vy;
  const double* __restrict w;
  const double* __restrict mass;
  double* __restrict fx;
  double* __restrict fy;
  double* __restrict tz;
  ContactList& out;
  std::size_t count;
  const ContactLaw& law;
  double dt, erx, ery;
  bool damped;
  EnergyPartial energy;  // energy bookkeeping (energy_budget.hpp) of the current block
  double half_inv_kt = 0.0;  // 1/(2 kt), 0 when kt = 0 (no spring, no spring energy)
  // A thread's particles [own_begin, own_begin + own_count): the only ones whose forces it adds.
  std::uint32_t own_begin = 0, own_count = 0;
  // Owned: the pairs of its share that a later thread reads as incoming (ascending), whose new
  // springs go to `deferred` until every thread has read the old ones (collide_impl commits them).
  const std::uint32_t* defer = nullptr;
  std::size_t defer_count = 0, defer_done = 0;
  NeighborPair* deferred = nullptr;
};

// Who adds what (collide_impl): the serial step adds every force; a thread adds only its own
// particles' forces, from its share of the pairs (Owned: it also writes their springs, records
// and energy) or from the earlier pairs that touch its particles (Incoming: forces only).
// Recorded (the gather, for ovals numbered at random): no forces added, the gather adds them from the records.
enum class Share { Serial, Owned, Incoming, Recorded };

inline bool owns(const CollideContext& ctx, std::uint32_t k) { return k - ctx.own_begin < ctx.own_count; }

// A pair whose contacts all opened: their tangential springs go, and with
// them their energy (1/2 s^2 / kt); usually ~0, as the Coulomb cap has
// already drained a spring whose normal force vanished.
template <bool kEnergy>
inline void forget_slots(CollideContext& ctx, NeighborPair& pair) {
  if constexpr (kEnergy)
    for (int s = 0; s < pair.slot_count; ++s)
      ctx.energy.opened += ctx.half_inv_kt * pair.slots[s].tangential_spring * pair.slots[s].tangential_spring;
  pair.slot_count = 0;
}

// Is the world direction (nx, ny) on one of the circle's arcs? Arcs hold their
// mid-direction in the body frame; rotate the direction into it.
inline bool on_arc(const Arcs& arcs, std::uint32_t begin, std::uint32_t count, double cs, double sn, double nx,
                   double ny) {
  const double bx = cs * nx + sn * ny, by = -sn * nx + cs * ny;
  // A little slack: at a junction of two arcs, round-off must not let a
  // direction fall between them (a duplicate is harmless: arcs of one convex
  // piece share a history group and the deeper touch is kept).
  constexpr double kSlack = 1e-9;
  for (std::uint32_t a = begin; a < begin + count; ++a)
    if (bx * arcs.mid_x[a] + by * arcs.mid_y[a] >= arcs.cos_half[a] - kSlack) return true;
  return false;
}

// Can outline circle k (of a body with orientation cs, sn) touch a body whose
// bounding circle has centre (bx, by) and radius rb? Its circumference must
// pass within rb of that centre, and one of its arcs must face the bounding
// circle (the arc's half-angle widened by the angle the circle subtends).
// This is the reference form of the test; near_circles below (with
// circle_faces) gives the same answer without its square roots and divisions.
inline bool circle_can_reach_exact(const Circles& c, const Arcs& arcs, std::uint32_t k, double cs, double sn, double bx,
                                   double by, double rb) {
  const double vx = bx - c.wx[k], vy = by - c.wy[k];
  const double d2 = vx * vx + vy * vy;
  const double r = c.radius[k];
  if (d2 >= (r + rb) * (r + rb)) return false;
  if (r > rb && d2 <= (r - rb) * (r - rb)) return false;  // the bounding circle lies inside: no outline nearby
  if (arcs.cos_half[c.arc_begin[k]] < -1.0) return true;  // a full circle faces every way
  const double d = std::sqrt(d2);
  if (d <= rb) return true;
  const double sa = rb / d, ca = std::sqrt(1.0 - sa * sa);
  const double ux = (cs * vx + sn * vy) / d, uy = (-sn * vx + cs * vy) / d;
  for (std::uint32_t a = c.arc_begin[k]; a < c.arc_begin[k] + c.arc_count[k]; ++a) {
    if (arcs.cos_half[a] < -1.0) return true;  // full circle
    // cos(h + alpha) = cos h cos alpha - sin h sin alpha; past pi everything faces.
    const double limit = arcs.cos_half[a] * ca - arcs.sin_half[a] * sa;
    if (ux * arcs.mid_x[a] + uy * arcs.mid_y[a] >= limit) return true;
  }
  return false;
}

// The arc part of circle_can_reach_exact, for a circle that passed its
// distance tests, decided without square roots or divisions wherever the
// answer is certain, and by circle_can_reach_exact at near-ties (bit-identical
// answers, hence bit-identical contacts). Multiplied by d, the arc test
// u . m >= ch ca - sh sa reads L >= ch S, with q = (R v) . m, L = q + sh rb and
// S = sqrt(d^2 - rb^2); its sign follows from L and g = L^2 - ch^2 S^2 (for
// L >= 0 and ch >= 0, or both < 0). The margins: |L - ch S| = |g| / |L + ch S|
// >= |g| / (|L| + |ch| d), so |g| > eps d (|L| + |ch| d) puts u . m - limit at
// least eps away from 0 (eps = 1e-10), far beyond the round-off of either form
// (~1e-15; the exact form's ca = sqrt(1 - sa^2) loses accuracy as d -> rb,
// hence the exact form whenever d^2 - rb^2 < 1e-4 d^2).
inline bool circle_faces(const Circles& c, const Arcs& arcs, std::uint32_t k, double cs, double sn, double bx,
                         double by, double rb) {
  const double vx = bx - c.wx[k], vy = by - c.wy[k];
  const double d2 = vx * vx + vy * vy;
  const std::uint32_t a0 = c.arc_begin[k];
  if (arcs.cos_half[a0] < -1.0) return true;
  const double rb2 = rb * rb;
  const double s2 = d2 - rb2;  // S^2 (d > rb when this is positive)
  constexpr double kEps = 1e-10;
  if (!(s2 > 1e-4 * d2)) return circle_can_reach_exact(c, arcs, k, cs, sn, bx, by, rb);
  const double wx = cs * vx + sn * vy, wy = -sn * vx + cs * vy;  // R v = d u
  // d only enters the margins, where any upper bound of it serves.
  const double dmax = std::abs(vx) + std::abs(vy);
  for (std::uint32_t a = a0; a < a0 + c.arc_count[k]; ++a) {
    const double ch = arcs.cos_half[a];
    if (ch < -1.0) return true;
    const double L = wx * arcs.mid_x[a] + wy * arcs.mid_y[a] + arcs.sin_half[a] * rb;
    const double g = L * L - ch * ch * s2;
    const double margin = kEps * dmax * (std::abs(L) + std::abs(ch) * dmax);
    if (ch >= 0.0) {
      if (L < -kEps * dmax) continue;          // L < 0 <= ch S: faces away
      if (L < 0.0) return circle_can_reach_exact(c, arcs, k, cs, sn, bx, by, rb);
      if (g > margin) return true;             // L > ch S
      if (g < -margin) continue;               // L < ch S
      return circle_can_reach_exact(c, arcs, k, cs, sn, bx, by, rb);
    }
    if (L > kEps * dmax) return true;          // L > 0 >= ch S
    if (L >= 0.0) return circle_can_reach_exact(c, arcs, k, cs, sn, bx, by, rb);
    if (g < -margin) return true;              // |L| < |ch| S: L > ch S
    if (g > margin) continue;
    return circle_can_reach_exact(c, arcs, k, cs, sn, bx, by, rb);
  }
  return false;
}

// near_circles' test of one circle (kAllFull false): the distance tests, then circle_faces.
inline bool circle_is_near(const Circles& c, const Arcs& arcs, std::uint32_t k, double cs, double sn, double bx,
                           double by, double rb) {
  const double vx = bx - c.wx[k], vy = by - c.wy[k];
  const double d2 = vx * vx + vy * vy;
  const double r = c.radius[k];
  if (d2 >= (r + rb) * (r + rb)) return false;
  if (r > rb && d2 <= (r - rb) * (r - rb)) return false;
  return circle_faces(c, arcs, k, cs, sn, bx, by, rb);
}

// on_arc for a circle with one arc: the same arithmetic without the loop. With `inside`, the
// direction must lie inside the arc by kHintMargin (in the cosine) instead of within its slack.
inline constexpr double kHintMargin = 1e-6;
template <bool kInside = false>
inline bool on_single_arc(const Arcs& arcs, std::uint32_t a, double cs, double sn, double nx, double ny) {
  const double bx = cs * nx + sn * ny, by = -sn * nx + cs * ny;
  constexpr double kSlack = 1e-9;
  const double v = bx * arcs.mid_x[a] + by * arcs.mid_y[a];
  if constexpr (kInside) return v >= arcs.cos_half[a] + kHintMargin;
  return v >= arcs.cos_half[a] - kSlack;
}

// near_circles for bodies whose every circle carries one arc with cos_half > 0 (ovals):
// circle_is_near's tests with its expressions in its order (so the same answers), without the
// loops over arcs and the branches for full circles and for arcs past a right angle. (Two
// circles at a time in SSE2, as near_circles<true>, was measured 5 % slower: most circles here
// leave at one of the early tests.)
inline int near_single_arc_circles(const Circles& c, const Arcs& arcs, std::uint32_t k0, std::uint32_t count, double cs,
                                   double sn, double bx, double by, double rb, std::uint32_t* near) {
  constexpr double kEps = 1e-10;
  const double rb2 = rb * rb;
  int n = 0;
  for (std::uint32_t k = k0; k < k0 + count; ++k) {
    const double vx = bx - c.wx[k], vy = by - c.wy[k];
    const double d2 = vx * vx + vy * vy;
    const double r = c.radius[k];
    if (d2 >= (r + rb) * (r + rb)) continue;
    if (r > rb && d2 <= (r - rb) * (r - rb)) continue;
    const double s2 = d2 - rb2;
    bool faces;
    if (!(s2 > 1e-4 * d2)) {
      faces = circle_can_reach_exact(c, arcs, k, cs, sn, bx, by, rb);
    } else {
      const std::uint32_t a = c.arc_begin[k];
      const double wx = cs * vx + sn * vy, wy = -sn * vx + cs * vy;
      const double dmax = std::abs(vx) + std::abs(vy);
      const double L = wx * arcs.mid_x[a] + wy * arcs.mid_y[a] + arcs.sin_half[a] * rb;
      if (L < -kEps * dmax) continue;  // faces away
      const double ch = arcs.cos_half[a];
      const double g = L * L - ch * ch * s2;
      const double margin = kEps * dmax * (std::abs(L) + std::abs(ch) * dmax);
      if (L >= 0.0 && g > margin) faces = true;
      else if (L >= 0.0 && g < -margin) continue;
      else faces = circle_can_reach_exact(c, arcs, k, cs, sn, bx, by, rb);
    }
    near[n] = k;
    n += faces;
  }
  return n;
}

// The outline circles of one body (circles k0 .. k0 + count) that pass
// circle_can_reach_exact, in order, into `near`; returns how many. When every circle
// of the world is a full circle (disks, nobbies) only the distance tests
// remain, and they run without branches over the body's contiguous circles.
template <bool kAllFull>
inline int near_circles(const Circles& c, const Arcs& arcs, std::uint32_t k0, std::uint32_t count, double cs, double sn,
                        double bx, double by, double rb, std::uint32_t* near) {
  const double* __restrict wx = c.wx.data();
  const double* __restrict wy = c.wy.data();
  const double* __restrict radius = c.radius.data();
  int n = 0;
  if constexpr (kAllFull) {
    std::uint32_t k = k0;
    const std::uint32_t end = k0 + count;
#if defined(__SSE2__)
    // Two circles at a time: the same IEEE operations in the same order as the scalar loop below
    // (x86-64's scalar doubles are SSE2 too), and ordered compares that are false for NaN as
    // the scalar ones are; so the same answers. (Measured: this loop was 40 % of a nobby
    // step's collide, scalar; GCC does not vectorise it for the compacting store.)
    const __m128d vbx = _mm_set1_pd(bx), vby = _mm_set1_pd(by), vrb = _mm_set1_pd(rb);
    for (; k + 2 <= end; k += 2) {
      const __m128d vx = _mm_sub_pd(vbx, _mm_loadu_pd(wx + k)), vy = _mm_sub_pd(vby, _mm_loadu_pd(wy + k));
      const __m128d d2 = _mm_add_pd(_mm_mul_pd(vx, vx), _mm_mul_pd(vy, vy));
      const __m128d r = _mm_loadu_pd(radius + k);
      const __m128d sum = _mm_add_pd(r, vrb), diff = _mm_sub_pd(r, vrb);
      const __m128d beyond = _mm_cmpge_pd(d2, _mm_mul_pd(sum, sum));
      const __m128d enclosed = _mm_and_pd(_mm_cmpgt_pd(r, vrb), _mm_cmple_pd(d2, _mm_mul_pd(diff, diff)));
      const int out = _mm_movemask_pd(_mm_or_pd(beyond, enclosed));
      near[n] = k;
      n += !(out & 1);
      near[n] = k + 1;
      n += !(out & 2);
    }
#endif
    for (; k < end; ++k) {
      const double vx = bx - wx[k], vy = by - wy[k];
      const double d2 = vx * vx + vy * vy;
      const double r = radius[k];
      const bool beyond = d2 >= (r + rb) * (r + rb);
      const bool enclosed = (r > rb) & (d2 <= (r - rb) * (r - rb));  // the bounding circle lies inside: no outline nearby
      near[n] = k;
      n += !(beyond | enclosed);
    }
  } else {
    // Most circles pass the distance tests here (ovals: 70 %), and the arc test decides.
    for (std::uint32_t k = k0; k < k0 + count; ++k)
      if (circle_is_near(c, arcs, k, cs, sn, bx, by, rb)) near[n++] = k;
  }
  return n;
}

[[noreturn]] void overlap_blowup(const World& world, std::uint32_t i, std::uint32_t j, double overlap, double r) {
  std::ostringstream msg;
  msg << "overlap " << overlap << " between particles " << i << " and " << j << " exceeds overlap_limit * radius = "
      << world.params.overlap_limit * r << " (time step too large, loading too fast, or overlapping input)";
  throw NumericalBlowup(world.step_count, i, msg.str());
}

// A contact's record (World::contacts), in the buffer that collide grows by hand.
[[gnu::always_inline]] inline void record_contact(CollideContext& ctx, const NeighborPair& pair, std::int16_t gi,
                                                  std::int16_t gj, double px, double py, double nx, double ny,
                                                  double overlap, double dx, double dy, double fn, double ft, bool sliding) {
  if (ctx.count == ctx.out.size()) ctx.out.resize(std::max<std::size_t>(64, 2 * ctx.out.size()));
  Contact& c = ctx.out[ctx.count++];
  c.i = pair.i;
  c.j = pair.j;
  c.shift_x = pair.shift_x;
  c.shift_y = pair.shift_y;
  c.group_i = gi;
  c.group_j = gj;
  c.point = {px, py};
  c.normal = {nx, ny};
  c.branch = {dx, dy};
  c.overlap = overlap;
  c.fn = fn;
  c.ft = ft;
  c.sliding = sliding;
}

// The linear-frictional law for one contact: forces and torques on both
// particles, the updated tangential spring, and the contact record.
template <bool kEnergy, Share kShare, bool kRecord>
[[gnu::always_inline]] inline void apply_contact(CollideContext& ctx, const NeighborPair& pair, const Touch& t, double dx, double dy,
                          double ox, double oy, double& spring) {
  const ContactLaw& law = ctx.law;
  const std::uint32_t i = pair.i, j = pair.j;
  // Lever arms from the centres to the contact point.
  const double rix = t.px - ctx.x[i], riy = t.py - ctx.y[i];
  const double rjx = t.px - (ctx.x[j] + ox), rjy = t.py - (ctx.y[j] + oy);
  // Velocity of j's surface relative to i's at the contact, with the affine
  // velocity difference of the deforming cell.
  const double vrx = (ctx.vx[j] - ctx.w[j] * rjy) - (ctx.vx[i] - ctx.w[i] * riy) + ctx.erx * dx;
  const double vry = (ctx.vy[j] + ctx.w[j] * rjx) - (ctx.vy[i] + ctx.w[i] * rix) + ctx.ery * dy;
  const double tx = -t.ny, ty = t.nx;
  const double vn = vrx * t.nx + vry * t.ny;
  const double vt = vrx * tx + vry * ty;
  const double fn_spring = law.kn * t.overlap;  // f_n = kn * overlap
  double fn = fn_spring;
  double ft_damp = 0.0;
  if (ctx.damped) {
    const double m_eff = ctx.mass[i] * ctx.mass[j] / (ctx.mass[i] + ctx.mass[j]);
    fn -= 2.0 * law.normal_damping_ratio * std::sqrt(m_eff * law.kn) * vn;  // dashpot c = 2 zeta sqrt(m* k)
    ft_damp = -2.0 * law.tangential_damping_ratio * std::sqrt(m_eff * law.kt) * vt;
  }
  fn = std::max(fn, 0.0);      // contacts carry no tension
  [[maybe_unused]] const double spring_old = spring;
  spring -= law.kt * vt * ctx.dt;  // incremental tangential spring
  double ft = spring + ft_damp;
  const double limit = law.mu * fn;  // Coulomb: |ft| <= mu fn
  bool sliding = false;
  if (std::abs(ft) > limit) {
    ft = std::copysign(limit, ft);
    // Coulomb sliding work |Ft| * slip: slip (s_trial - s) / kt at the step's
    // mean force (s_old + s) / 2, the trapezoid that closes the budget with
    // the spring's energy change (energy_budget.hpp).
    if constexpr (kEnergy) ctx.energy.friction += ctx.half_inv_kt * (spring - ft) * (spring_old + ft);
    spring = ft;
    sliding = true;
  } else if (kEnergy && ctx.damped) {
    ctx.energy.dashpot -= ft_damp * vt * ctx.dt;  // tangential dashpot power -F_d v_t
  }
  if (kEnergy && ctx.damped) ctx.energy.dashpot -= (fn - fn_spring) * vn * ctx.dt;  // normal dashpot (and no-tension clamp)
  const double fx = fn * t.nx + ft * tx, fy = fn * t.ny + ft * ty;  // on j by i
  if constexpr (kEnergy) {
    ctx.energy.sum_fl_x += fx * dx;  // for the cell's work, -sum F . (D l) dt
    ctx.energy.sum_fl_y += fy * dy;
  }
  if (kShare == Share::Serial || (kShare != Share::Recorded && owns(ctx, j))) {
    ctx.fx[j] += fx;
    ctx.fy[j] += fy;
    ctx.tz[j] += rjx * fy - rjy * fx;
  }
  if (kShare == Share::Serial || (kShare != Share::Recorded && owns(ctx, i))) {
    ctx.fx[i] -= fx;
    ctx.fy[i] -= fy;
    ctx.tz[i] -= rix * fy - riy * fx;
  }
  if constexpr (kShare == Share::Incoming) return;  // (its owner's thread records it)
  if constexpr (!kRecord) return;  // (World::contacts_wanted)
  record_contact(ctx, pair, t.gi, t.gj, t.px, t.py, t.nx, t.ny, t.overlap, dx, dy, fn, ft, sliding);
}

// kAllDisks: every particle is a disk (one circle at its centre); kAllFull:
// every outline circle is a full circle (disks and nobbies), so that no arc
// test can fail (for finite states). Both only skip tests whose outcome they
// know: the contacts and forces are bit for bit those of the general path.
// kSingleArcs: every outline circle has one arc of half-angle below 90 degrees (ovals):
// near_single_arc_circles and on_single_arc stand for near_circles and on_arc.
// kShare: see Share; Incoming leaves the pairs' springs as they were (their owner's thread updates them).
// The pairs [first, last) of the pair list, or with Incoming the pairs index[first, last); energy
// sums into ctx.
template <bool kEnergy, bool kAllDisks, bool kAllFull, bool kSingleArcs, Share kShare, bool kRecord>
void collide_pairs(World& world, CollideContext& shared_ctx, std::size_t first, std::size_t last,
                   const std::uint32_t* index = nullptr) {
  constexpr bool kWrites = kShare != Share::Incoming;  // springs, records, energy
  constexpr bool kE = kEnergy && kWrites;
  // A local copy: a context reached through a reference must be reloaded after every store of a
  // double (a contact's fields may alias its sums, as far as the compiler knows), which made the
  // serial step 5-12 % slower (4096 disks, ovals); a local one whose address only inlined code
  // sees stays in registers.
  CollideContext ctx = shared_ctx;
  Particles& p = world.particles;
  const Circles& c = world.circles;
  const Arcs& arcs = world.arcs;
  const Cell& cell = world.cell;
  const double overlap_limit = world.params.overlap_limit;
  const double* __restrict px = p.x.data();
  const double* __restrict py = p.y.data();
  const double* __restrict bound = p.bound_radius.data();
  const double lx = cell.lx, ly = cell.ly;
  NeighborPair* const base = world.pair_list.pairs.data();  // (hoisted: a slot count's byte store may alias the vector)
  [[maybe_unused]] const bool hints = world.pair_list.single_arc_hints;
  [[maybe_unused]] const bool certificates = world.pair_list.separation_certificates;
  // (the nobbies' circle pairs, circle_pairs.hpp: made for this evaluation by collide_then)
  [[maybe_unused]] const std::uint64_t* const circle_pairs =
      kAllFull && world.pair_list.circle_pairs.active ? world.pair_list.circle_pairs.bits.data() : nullptr;
  [[maybe_unused]] const double hint_depth = 0.25;  // (collide_pairs' argument for the hint; overlap_limit is checked by `consider`)
  for (std::size_t q = first; q != last; ++q) {
    NeighborPair* at = base + (kShare == Share::Incoming ? index[q] : q);
    if constexpr (kShare == Share::Owned)
      if (ctx.defer_done < ctx.defer_count && ctx.defer[ctx.defer_done] == q) {
        NeighborPair& copy = ctx.deferred[ctx.defer_done++];
        copy = *at;  // (a later thread reads *at's old springs as its incoming pair)
        at = &copy;
      }
    NeighborPair& pair = *at;
    const std::uint32_t i = pair.i, j = pair.j;
    const double ox = pair.shift_x * lx, oy = pair.shift_y * ly;
    const double dx = px[j] + ox - px[i], dy = py[j] + oy - py[i];
    const double reach = bound[i] + bound[j];
    const double d2 = dx * dx + dy * dy;
    if (d2 >= reach * reach) {
      if (kWrites && pair.slot_count) forget_slots<kE>(ctx, pair);
      continue;
    }
    // A pair that had no contact and whose outlines are apart along its centres cannot touch: its
    // search would find nothing and write nothing (separation.hpp).
    if constexpr (kSingleArcs)
      if (certificates && pair.slot_count == 0 && single_arc_bodies_apart(p, c, arcs, i, j, ox, oy, dx, dy)) continue;
    if (kAllDisks || (p.circle_count[i] == 1 && p.circle_count[j] == 1 && c.bx[p.circle_begin[i]] == 0.0 &&
                      c.by[p.circle_begin[i]] == 0.0 && c.bx[p.circle_begin[j]] == 0.0 &&
                      c.by[p.circle_begin[j]] == 0.0)) {
      // Two disks: the bounding circles are the outlines.
      const double dist = std::sqrt(d2);
      const double overlap = reach - dist;
      const double rmin = std::min(bound[i], bound[j]);
      if (kWrites && overlap > overlap_limit * rmin) overlap_blowup(world, i, j, overlap, rmin);  // (Incoming: its owner's check)
      const double nx = dx / dist, ny = dy / dist;
      const double reach_i = bound[i] - 0.5 * overlap;
      const Touch t{0, 0, 0, 0, nx, ny, overlap, px[i] + nx * reach_i, py[i] + ny * reach_i};
      double spring = pair.slot_count ? pair.slots[0].tangential_spring : 0.0;
      apply_contact<kE, kShare, kRecord>(ctx, pair, t, dx, dy, ox, oy, spring);
      if constexpr (kWrites) {
        pair.slot_count = 1;
        pair.slots[0] = ContactSlot{0, 0, 0, 0, spring};
      }
      continue;
    }
    if constexpr (kAllDisks) continue;  // (not reached)
    const std::uint32_t ci0 = p.circle_begin[i], cj0 = p.circle_begin[j];
    Touch touch[kMaxContactsPerPair];
    int touches = 0;
    // The contact test of outline circles ci (of i) and cj (of j) past its distance test (below, in
    // `consider`), from that test's centre-to-centre vector e and sum of radii; a touch goes into `touch`.
    // `inside` (std::true_type: the ovals' hint, below) asks for the direction inside both arcs by
    // kHintMargin instead of within the arc test's slack.
    auto consider_near = [&](auto inside, std::uint32_t ci, std::uint32_t cj, double ex, double ey, double e2, double rsum) {
      constexpr bool kInside = decltype(inside)::value;
      const double dist = std::sqrt(e2);
      const double nx = ex / dist, ny = ey / dist;
      // Convex pieces touch with each one's interior on its own side of the
      // tangent line: the normal must point from i's piece towards j's. An
      // arc stands for its convex body (an oval: its centroid), a full
      // circle for itself. This rejects "touches" of two arcs on the far
      // sides of elongated neighbours, which the spans alone let through.
      if constexpr (kSingleArcs) {
        // (no full circles: both pieces stand for their bodies, and X_j - X_i is (dx, dy))
        if (dx * nx + dy * ny <= 0.0) return;
        if (!on_single_arc<kInside>(arcs, c.arc_begin[ci], p.cos_theta[i], p.sin_theta[i], nx, ny)) return;
        if (!on_single_arc<kInside>(arcs, c.arc_begin[cj], p.cos_theta[j], p.sin_theta[j], -nx, -ny)) return;
      } else if constexpr (!kAllFull) {
        const bool full_i = arcs.cos_half[c.arc_begin[ci]] < -1.0, full_j = arcs.cos_half[c.arc_begin[cj]] < -1.0;
        if (!(full_i && full_j)) {
          const double rx = (full_j ? c.wx[cj] + ox : px[j] + ox) - (full_i ? c.wx[ci] : px[i]);
          const double ry = (full_j ? c.wy[cj] + oy : py[j] + oy) - (full_i ? c.wy[ci] : py[i]);
          if (rx * nx + ry * ny <= 0.0) return;
        }
        if (!on_arc(arcs, c.arc_begin[ci], c.arc_count[ci], p.cos_theta[i], p.sin_theta[i], nx, ny)) return;
        if (!on_arc(arcs, c.arc_begin[cj], c.arc_count[cj], p.cos_theta[j], p.sin_theta[j], -nx, -ny)) return;
      }
      const double overlap = rsum - dist;
      if (kWrites && overlap > overlap_limit * std::min(c.radius[ci], c.radius[cj]))
        overlap_blowup(world, i, j, overlap, std::min(c.radius[ci], c.radius[cj]));
      const auto gi = static_cast<std::int16_t>(c.group[ci]), gj = static_cast<std::int16_t>(c.group[cj]);
      const double reach_i = c.radius[ci] - 0.5 * overlap;
      const Touch t{gi, gj, static_cast<std::uint8_t>(ci - ci0), static_cast<std::uint8_t>(cj - cj0), nx, ny, overlap,
                    c.wx[ci] + nx * reach_i, c.wy[ci] + ny * reach_i};
      // One contact per pair of history groups: keep the deepest (a convex
      // oval's arcs share a group, and only one of them truly touches).
      int same = -1;
      for (int k = 0; k < touches; ++k)
        if (touch[k].gi == gi && touch[k].gj == gj) same = k;
      if (same >= 0) {
        if (overlap > touch[same].overlap) touch[same] = t;
      } else if (touches < kMaxContactsPerPair) {
        touch[touches++] = t;
      }
    };
    auto consider = [&](auto inside, std::uint32_t ci, std::uint32_t cj) {
      const double ex = c.wx[cj] + ox - c.wx[ci], ey = c.wy[cj] + oy - c.wy[ci];
      const double rsum = c.radius[ci] + c.radius[cj];
      const double e2 = ex * ex + ey * ey;
      // A genuine touch of two convex arcs has each circle's centre outside
      // the other circle (its overlap is below the smaller radius). Without
      // this, the big side circles of an elongated oval (r2 > 2b) can "touch"
      // through the far sides of two neighbours with an overlap of 4b.
      const double rmax = std::max(c.radius[ci], c.radius[cj]);
      if (e2 >= rsum * rsum || e2 <= rmax * rmax) return;
      consider_near(inside, ci, cj, ex, ey, e2, rsum);
    };
    // A contact that persists between ovals: last step's two circles, when they still touch well
    // inside both arcs (kHintMargin) and by at most a quarter of the smaller radius, are the only
    // touch the search below would find, so the search is skipped, with the same bits. Why only:
    // with a valid touch of circles k, l the pair's relative position p lies on the inner normal of
    // the Minkowski difference M = A - B at the point of normal angle phi, at depth delta < r_k + r_l;
    // M is convex with radii of curvature rho >= rho_min = r_min(A) + r_min(B). Two inner normals at
    // angles phi_1, phi_2 less than 90 degrees apart meet at a depth that is an average of rho over
    // [phi_1, phi_2] (support function h, h'' + h = rho), so at least rho_min; at 90 degrees or more
    // their foot points are a chord of at least sqrt(2) rho_min apart. A second touch would need
    // depths of at least rho_min, or two summing to sqrt(2) rho_min, where the first is at most
    // r_min / 4 and any other the search accepts without a blow-up at most overlap_limit r_min,
    // r_min <= (R / 2) rho_min with R the largest ratio of a body's circles' radii
    // (pair_list.single_arc_hints: (1/4 + overlap_limit) R / 2 < 1). The margin keeps the touch off
    // the junctions of arcs, where the slack of the arc test accepts two neighbouring pairs. (That the
    // search finds this touch too rests on its prefilters dropping no touching circle: they test the
    // reach of the other body's bounding circle, with margins and an exact fallback; a build that ran
    // both for 3.4 G hinted contacts found them equal every time, docs/benchmarks.md.)
    bool settled = false;  // the touches are known without the search below
    if constexpr (kAllFull) {
      // The circle pairs that can touch (circle_pairs.hpp), in the search's order (i's circles
      // ascending, then j's): the search's touches in its order. Pairs the masks leave out are
      // beyond touching, and the search's prefilter drops only circles that cannot touch.
      if (circle_pairs) {
        std::uint64_t bits = circle_pairs[kShare == Share::Incoming ? index[q] : q];
        if (bits == 0) {
          if (kWrites && pair.slot_count) forget_slots<kE>(ctx, pair);
          continue;
        }
        for (; bits; bits &= bits - 1) {
          const auto bit = static_cast<std::uint32_t>(__builtin_ctzll(bits));
          consider(std::false_type{}, ci0 + (bit >> 3), cj0 + (bit & 7u));
        }
        settled = true;
      }
    }
    if constexpr (kSingleArcs) {
      const ContactSlot& last_slot = pair.slots[0];
      if (hints && pair.slot_count == 1 && last_slot.circle_i < p.circle_count[i] &&
          last_slot.circle_j < p.circle_count[j]) {
        const std::uint32_t ci = ci0 + last_slot.circle_i, cj = cj0 + last_slot.circle_j;
        consider(std::true_type{}, ci, cj);  // (the search's own test of these two circles, inside the arcs)
        settled = touches == 1 && touch[0].overlap <= hint_depth * std::min(c.radius[ci], c.radius[cj]);
        if (!settled) touches = 0;
      }
    }
    if (!settled) {
      // Only the circles that can reach the other body's bounding circle.
      std::uint32_t near_i[kMaxCirclesPerShape], near_j[kMaxCirclesPerShape];
      const int ni = kSingleArcs ? near_single_arc_circles(c, arcs, ci0, p.circle_count[i], p.cos_theta[i], p.sin_theta[i],
                                                           px[j] + ox, py[j] + oy, bound[j], near_i)
                                 : near_circles<kAllFull>(c, arcs, ci0, p.circle_count[i], p.cos_theta[i], p.sin_theta[i],
                                                          px[j] + ox, py[j] + oy, bound[j], near_i);
      if (ni == 0) {
        if (kWrites && pair.slot_count) forget_slots<kE>(ctx, pair);
        continue;
      }
      if constexpr (kSingleArcs) {
        // j's prefilter only for the circles that pass the circle-pair distance test with one of
        // i's (the test `consider` begins with, in its expressions): the same contact tests
        // (consider_near, given this test's numbers) in the same order, at about half of j's
        // prefilter tests.
        unsigned known_j = 0, near_bits_j = 0;
        const std::uint32_t count_j = p.circle_count[j];
        for (int a = 0; a < ni; ++a) {
          const std::uint32_t ci = near_i[a];
          for (std::uint32_t b = 0; b < count_j; ++b) {
            const std::uint32_t cj = cj0 + b;
            const double ex = c.wx[cj] + ox - c.wx[ci], ey = c.wy[cj] + oy - c.wy[ci];
            const double rsum = c.radius[ci] + c.radius[cj];
            const double e2 = ex * ex + ey * ey;
            const double rmax = std::max(c.radius[ci], c.radius[cj]);
            if (e2 >= rsum * rsum || e2 <= rmax * rmax) continue;
            if (!(known_j >> b & 1u)) {
              known_j |= 1u << b;
              std::uint32_t one;
              near_bits_j |= static_cast<unsigned>(near_single_arc_circles(c, arcs, cj, 1, p.cos_theta[j], p.sin_theta[j],
                                                                           px[i] - ox, py[i] - oy, bound[i], &one))
                             << b;
            }
            if (near_bits_j >> b & 1u) consider_near(std::false_type{}, ci, cj, ex, ey, e2, rsum);
          }
        }
      } else {
        const int nj = near_circles<kAllFull>(c, arcs, cj0, p.circle_count[j], p.cos_theta[j], p.sin_theta[j],
                                              px[i] - ox, py[i] - oy, bound[i], near_j);
        for (int a = 0; a < ni; ++a)
          for (int b = 0; b < nj; ++b) consider(std::false_type{}, near_i[a], near_j[b]);
      }
    }
    // The new slots are written in place, matched against a copy of the old ones (one
    // fixed-size copy; a copy of `touches` slots became a call to memcpy per pair, and a
    // local array copied back stalled on store forwarding: 5 % of a nobby step each).
    const std::array<ContactSlot, kMaxContactsPerPair> old = pair.slots;
    const int old_count = pair.slot_count;
    unsigned carried = 0;  // old slots that continue as a touch
    for (int k = 0; k < touches; ++k) {
      const Touch& t = touch[k];
      double spring = 0.0;  // a new contact starts with a relaxed tangential spring
      for (int s = 0; s < old_count; ++s)
        if (old[s].group_i == t.gi && old[s].group_j == t.gj) {
          spring = old[s].tangential_spring;
          carried |= 1u << s;
        }
      apply_contact<kE, kShare, kRecord>(ctx, pair, t, dx, dy, ox, oy, spring);
      if constexpr (kWrites) pair.slots[k] = ContactSlot{t.gi, t.gj, t.ci, t.cj, spring};
    }
    if constexpr (kE)
      for (int s = 0; s < old_count; ++s)
        if (!(carried & (1u << s)))
          ctx.energy.opened += ctx.half_inv_kt * old[s].tangential_spring * old[s].tangential_spring;
    if constexpr (kWrites) pair.slot_count = static_cast<std::uint8_t>(touches);
  }
  shared_ctx.count = ctx.count;  // (after a blow-up the state is abandoned: nothing to write back)
  shared_ctx.energy = ctx.energy;
  shared_ctx.defer_done = ctx.defer_done;
}

constexpr std::size_t kPairBlock = 512;

CollideContext make_context(World& world, ContactList& out) {
  Particles& p = world.particles;
  const ContactLaw& law = world.params.law;
  const Cell& cell = world.cell;
  CollideContext ctx{p.x.data(),
                     p.y.data(),
                     p.vx.data(),
                     p.vy.data(),
                     p.w.data(),
                     p.mass.data(),
                     p.fx.data(),
                     p.fy.data(),
                     p.tz.data(),
                     out,
                     0,
                     law,
                     world.dt,
                     cell.periodic ? cell.strain_rate_x() : 0.0,
                     cell.periodic ? cell.strain_rate_y() : 0.0,
                     law.normal_damping_ratio > 0.0 || law.tangential_damping_ratio > 0.0,
                     EnergyPartial{},
                     law.kt > 0.0 ? 0.5 / law.kt : 0.0};
  return ctx;
}

// One disk pair of a packed block (collide_disk_pairs_paired, _quad), finished as collide_pairs
// finishes it, in the pairs' order: its energy terms, forces, spring and record. `rec` holds the
// block's lanes when kRecord.
template <int kLanes>
struct DiskLaneRecord {
  alignas(32) double cx[kLanes], cy[kLanes], nx[kLanes], ny[kLanes], dx[kLanes], dy[kLanes], overlap[kLanes],
      fn[kLanes], ft[kLanes];
  int sliding;
};

// A contact computed on lanes, added as apply_contact adds it: its energy terms in apply_contact's
// order (a term that does not apply is +0.0), then the forces on j and on i (kAddI false: the caller
// sums i's itself; Recorded: none, the gather adds them).
template <bool kEnergy, bool kDamped, Share kShare, bool kAddI = true>
[[gnu::always_inline]] inline void add_lane_contact(CollideContext& ctx, std::uint32_t i, std::uint32_t j, double fx1,
                                                    double fy1, double tj1, double ti1, double friction1, double fl_x1,
                                                    double fl_y1, double dashpot_t1, double dashpot_n1) {
  if constexpr (kEnergy) {
    ctx.energy.friction += friction1;
    if constexpr (kDamped) {
      ctx.energy.dashpot -= dashpot_t1;
      ctx.energy.dashpot -= dashpot_n1;
    }
    ctx.energy.sum_fl_x += fl_x1;
    ctx.energy.sum_fl_y += fl_y1;
  }
  const bool adds_j = kShare == Share::Serial || (kShare != Share::Recorded && owns(ctx, j));  // (a thread its own only)
  if (adds_j) {
    ctx.fx[j] += fx1;
    ctx.fy[j] += fy1;
    ctx.tz[j] += tj1;
  }
  if (kAddI && (kShare == Share::Serial || (kShare != Share::Recorded && owns(ctx, i)))) {
    ctx.fx[i] -= fx1;
    ctx.fy[i] -= fy1;
    ctx.tz[i] -= ti1;
  }
}

template <bool kEnergy, bool kDamped, bool kRecord, Share kShare, int kLanes, bool kAddI = true>
[[gnu::always_inline]] inline void finish_disk_pair(CollideContext& ctx, NeighborPair& pair, bool touches,
                                                    const DiskLaneRecord<kLanes>& rec, int lane, double fx1, double fy1,
                                                    double tj1, double ti1, double spring1, double friction1,
                                                    double fl_x1, double fl_y1, double dashpot_t1, double dashpot_n1) {
  if (!touches) {
    if (pair.slot_count) forget_slots<kEnergy>(ctx, pair);
    return;
  }
  add_lane_contact<kEnergy, kDamped, kShare, kAddI>(ctx, pair.i, pair.j, fx1, fy1, tj1, ti1, friction1, fl_x1, fl_y1,
                                                    dashpot_t1, dashpot_n1);
  pair.slot_count = 1;
  pair.slots[0] = ContactSlot{0, 0, 0, 0, spring1};
  if constexpr (kRecord) {
    record_contact(ctx, pair, 0, 0, rec.cx[lane], rec.cy[lane], rec.nx[lane], rec.ny[lane], rec.overlap[lane],
                   rec.dx[lane], rec.dy[lane], rec.fn[lane], rec.ft[lane], (rec.sliding >> lane & 1) != 0);
  }
}

// Owned: a pair of the share that a later thread reads as incoming gets its new spring in a copy
// (as collide_pairs).
[[gnu::always_inline]] inline NeighborPair* deferred_copy(CollideContext& ctx, NeighborPair* at, std::size_t k) {
  if (!(ctx.defer_done < ctx.defer_count && ctx.defer[ctx.defer_done] == k)) return at;
  NeighborPair& copy = ctx.deferred[ctx.defer_done++];
  copy = *at;
  return &copy;
}

inline double spring_of(const NeighborPair& pair) { return pair.slot_count ? pair.slots[0].tangential_spring : 0.0; }

// Disks, two pairs at a time in SSE2 (x86-64's baseline): the serial step's pairs and a thread's
// own share (Owned; its incoming pairs stay with collide_pairs), kRecord with the contact records;
// 4096 disks 0.89x (docs/benchmarks.md, "two pairs at a time"). Each of apply_contact's scalar
// expressions is one packed instruction, in the same order: no fused multiply-adds, IEEE square
// roots and divisions, and the min, max and selects written so that NaNs and signed zeros come out
// as std::min, std::max and the branches of collide_pairs give them. Each pair's forces, spring and energy are then added
// in the pairs' order with collide_pairs' expressions: the same bits as collide_pairs<kAllDisks>.
// A masked term is +0.0, which leaves a sum as it was (a sum that starts at +0.0 never becomes
// -0.0 in round-to-nearest).
template <bool kEnergy, bool kDamped, bool kRecord, Share kShare>
__attribute__((target_clones("avx2", "default"))) void collide_disk_pairs_paired(World& world, CollideContext& shared_ctx,
                                                                              std::size_t first, std::size_t last) {
  CollideContext ctx = shared_ctx;  // (a local copy, as collide_pairs: its sums stay in registers)
  const ContactLaw& law = ctx.law;
  const __m128d kn = _mm_set1_pd(law.kn), kt = _mm_set1_pd(law.kt), mu = _mm_set1_pd(law.mu);
  const __m128d dt = _mm_set1_pd(ctx.dt), erx = _mm_set1_pd(ctx.erx), ery = _mm_set1_pd(ctx.ery);
  const __m128d two_zeta_n = _mm_set1_pd(2.0 * law.normal_damping_ratio);
  const __m128d minus_two_zeta_t = _mm_set1_pd(-2.0 * law.tangential_damping_ratio);
  const __m128d half_inv_kt = _mm_set1_pd(ctx.half_inv_kt), half = _mm_set1_pd(0.5), zero = _mm_setzero_pd();
  const __m128d lx = _mm_set1_pd(world.cell.lx), ly = _mm_set1_pd(world.cell.ly);
  const __m128d limit_factor = _mm_set1_pd(world.params.overlap_limit), sign = _mm_set1_pd(-0.0);
  const double* __restrict bound = world.particles.bound_radius.data();
  const double* __restrict x = ctx.x;
  const double* __restrict y = ctx.y;
  const double* __restrict vx = ctx.vx;
  const double* __restrict vy = ctx.vy;
  const double* __restrict w = ctx.w;
  const double* __restrict mass = ctx.mass;
  NeighborPair* const base = world.pair_list.pairs.data();
  const auto gather = [](const double* a, std::uint32_t u0, std::uint32_t u1) {
    return _mm_loadh_pd(_mm_load_sd(a + u0), a + u1);
  };
  const auto lane1 = [](__m128d v) { return _mm_cvtsd_f64(_mm_unpackhi_pd(v, v)); };
  const auto sel = [](__m128d mask, __m128d a, __m128d b) { return _mm_or_pd(_mm_and_pd(mask, a), _mm_andnot_pd(mask, b)); };
  std::size_t q = first;
  static_assert(kShare == Share::Serial || kShare == Share::Owned);
  for (; q + 1 < last; q += 2) {
    NeighborPair* at0 = base + q;
    NeighborPair* at1 = base + q + 1;
    if constexpr (kShare == Share::Owned) {
      at0 = deferred_copy(ctx, at0, q);
      at1 = deferred_copy(ctx, at1, q + 1);
    }
    NeighborPair& pair0 = *at0;
    NeighborPair& pair1 = *at1;
    const std::uint32_t i0 = pair0.i, i1 = pair1.i, j0 = pair0.j, j1 = pair1.j;
    const __m128d xi = gather(x, i0, i1), xj = gather(x, j0, j1), yi = gather(y, i0, i1), yj = gather(y, j0, j1);
    const __m128d bi = gather(bound, i0, i1), bj = gather(bound, j0, j1);
    const __m128d ox = _mm_mul_pd(_mm_set_pd(pair1.shift_x, pair0.shift_x), lx);
    const __m128d oy = _mm_mul_pd(_mm_set_pd(pair1.shift_y, pair0.shift_y), ly);
    const __m128d xjo = _mm_add_pd(xj, ox), yjo = _mm_add_pd(yj, oy);
    const __m128d dx = _mm_sub_pd(xjo, xi), dy = _mm_sub_pd(yjo, yi);
    const __m128d reach = _mm_add_pd(bi, bj);
    const __m128d d2 = _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
    const __m128d touch = _mm_cmpnge_pd(d2, _mm_mul_pd(reach, reach));  // !(d2 >= reach^2)
    const int touches = _mm_movemask_pd(touch);
    if (touches == 0) {  // (both apart: collide_pairs' first test, no more)
      if (pair0.slot_count) forget_slots<kEnergy>(ctx, pair0);
      if (pair1.slot_count) forget_slots<kEnergy>(ctx, pair1);
      continue;
    }
    const __m128d dist = _mm_sqrt_pd(d2);
    const __m128d overlap = _mm_sub_pd(reach, dist);
    const __m128d rmin = _mm_min_pd(bj, bi);  // std::min(bi, bj) = bj < bi ? bj : bi
    if (const int blows = touches & _mm_movemask_pd(_mm_cmpgt_pd(overlap, _mm_mul_pd(limit_factor, rmin)))) {
      // (the first in the pairs' order, as collide_pairs would name; the state is abandoned)
      alignas(16) double o[2], r[2];
      _mm_store_pd(o, overlap);
      _mm_store_pd(r, rmin);
      const int lane = blows & 1 ? 0 : 1;
      const NeighborPair& blown = lane ? pair1 : pair0;
      overlap_blowup(world, blown.i, blown.j, o[lane], r[lane]);
    }
    const __m128d nx = _mm_div_pd(dx, dist), ny = _mm_div_pd(dy, dist);
    const __m128d reach_i = _mm_sub_pd(bi, _mm_mul_pd(half, overlap));
    const __m128d cx = _mm_add_pd(xi, _mm_mul_pd(nx, reach_i)), cy = _mm_add_pd(yi, _mm_mul_pd(ny, reach_i));
    // apply_contact's expressions, one by one.
    const __m128d rix = _mm_sub_pd(cx, xi), riy = _mm_sub_pd(cy, yi);
    const __m128d rjx = _mm_sub_pd(cx, xjo), rjy = _mm_sub_pd(cy, yjo);
    const __m128d vxi = gather(vx, i0, i1), vxj = gather(vx, j0, j1), vyi = gather(vy, i0, i1), vyj = gather(vy, j0, j1);
    const __m128d wi = gather(w, i0, i1), wj = gather(w, j0, j1);
    const __m128d vrx = _mm_add_pd(_mm_sub_pd(_mm_sub_pd(vxj, _mm_mul_pd(wj, rjy)), _mm_sub_pd(vxi, _mm_mul_pd(wi, riy))),
                                   _mm_mul_pd(erx, dx));
    const __m128d vry = _mm_add_pd(_mm_sub_pd(_mm_add_pd(vyj, _mm_mul_pd(wj, rjx)), _mm_add_pd(vyi, _mm_mul_pd(wi, rix))),
                                   _mm_mul_pd(ery, dy));
    const __m128d tx = _mm_xor_pd(ny, sign), ty = nx;
    const __m128d vn = _mm_add_pd(_mm_mul_pd(vrx, nx), _mm_mul_pd(vry, ny));
    const __m128d vt = _mm_add_pd(_mm_mul_pd(vrx, tx), _mm_mul_pd(vry, ty));
    const __m128d fn_spring = _mm_mul_pd(kn, overlap);
    __m128d fn = fn_spring, ft_damp = zero;
    if constexpr (kDamped) {
      const __m128d mi = gather(mass, i0, i1), mj = gather(mass, j0, j1);
      const __m128d m_eff = _mm_div_pd(_mm_mul_pd(mi, mj), _mm_add_pd(mi, mj));
      fn = _mm_sub_pd(fn, _mm_mul_pd(_mm_mul_pd(two_zeta_n, _mm_sqrt_pd(_mm_mul_pd(m_eff, kn))), vn));
      ft_damp = _mm_mul_pd(_mm_mul_pd(minus_two_zeta_t, _mm_sqrt_pd(_mm_mul_pd(m_eff, kt))), vt);
    }
    fn = _mm_max_pd(zero, fn);  // std::max(fn, 0.0) = fn < 0 ? 0 : fn
    const __m128d spring_old = _mm_set_pd(spring_of(pair1), spring_of(pair0));
    const __m128d spring_trial = _mm_sub_pd(spring_old, _mm_mul_pd(_mm_mul_pd(kt, vt), dt));
    const __m128d ft_trial = _mm_add_pd(spring_trial, ft_damp);
    const __m128d limit = _mm_mul_pd(mu, fn);
    const __m128d sliding = _mm_cmpgt_pd(_mm_andnot_pd(sign, ft_trial), limit);  // |ft| > mu fn
    const __m128d capped = _mm_or_pd(_mm_andnot_pd(sign, limit), _mm_and_pd(sign, ft_trial));  // copysign(limit, ft)
    const __m128d ft = sel(sliding, capped, ft_trial);
    const __m128d fx = _mm_add_pd(_mm_mul_pd(fn, nx), _mm_mul_pd(ft, tx));
    const __m128d fy = _mm_add_pd(_mm_mul_pd(fn, ny), _mm_mul_pd(ft, ty));
    const __m128d spring = sel(sliding, ft, spring_trial);
    const __m128d torque_j = _mm_sub_pd(_mm_mul_pd(rjx, fy), _mm_mul_pd(rjy, fx));
    const __m128d torque_i = _mm_sub_pd(_mm_mul_pd(rix, fy), _mm_mul_pd(riy, fx));
    __m128d friction = zero, fl_x = zero, fl_y = zero, dashpot_t = zero, dashpot_n = zero;
    if constexpr (kEnergy) {
      fl_x = _mm_mul_pd(fx, dx);
      fl_y = _mm_mul_pd(fy, dy);
      friction = _mm_and_pd(sliding, _mm_mul_pd(_mm_mul_pd(half_inv_kt, _mm_sub_pd(spring_trial, ft)), _mm_add_pd(spring_old, ft)));
      if constexpr (kDamped) {
        dashpot_t = _mm_andnot_pd(sliding, _mm_mul_pd(_mm_mul_pd(ft_damp, vt), dt));
        dashpot_n = _mm_mul_pd(_mm_mul_pd(_mm_sub_pd(fn, fn_spring), vn), dt);
      }
    }
    // The two pairs in order, each as collide_pairs finishes it.
    DiskLaneRecord<2> rec;
    if constexpr (kRecord) {
      _mm_store_pd(rec.cx, cx);
      _mm_store_pd(rec.cy, cy);
      _mm_store_pd(rec.nx, nx);
      _mm_store_pd(rec.ny, ny);
      _mm_store_pd(rec.dx, dx);
      _mm_store_pd(rec.dy, dy);
      _mm_store_pd(rec.overlap, overlap);
      _mm_store_pd(rec.fn, fn);
      _mm_store_pd(rec.ft, ft);
      rec.sliding = _mm_movemask_pd(sliding);
    }
    finish_disk_pair<kEnergy, kDamped, kRecord, kShare>(
        ctx, pair0, touches & 1, rec, 0, _mm_cvtsd_f64(fx), _mm_cvtsd_f64(fy), _mm_cvtsd_f64(torque_j),
        _mm_cvtsd_f64(torque_i), _mm_cvtsd_f64(spring), _mm_cvtsd_f64(friction), _mm_cvtsd_f64(fl_x),
        _mm_cvtsd_f64(fl_y), _mm_cvtsd_f64(dashpot_t), _mm_cvtsd_f64(dashpot_n));
    finish_disk_pair<kEnergy, kDamped, kRecord, kShare>(ctx, pair1, touches & 2, rec, 1, lane1(fx), lane1(fy),
                                                        lane1(torque_j), lane1(torque_i), lane1(spring),
                                                        lane1(friction), lane1(fl_x), lane1(fl_y), lane1(dashpot_t),
                                                        lane1(dashpot_n));
  }
  shared_ctx.energy = ctx.energy;
  shared_ctx.count = ctx.count;
  shared_ctx.defer_done = ctx.defer_done;
  if (q < last)  // (an odd block's last pair)
    collide_pairs<kEnergy, true, true, false, kShare, kRecord>(world, shared_ctx, q, last);
}

// Disks, four pairs at a time in AVX2 where the processor has it (WorldParams::pair_lanes): the
// paired loop's expressions, instruction for instruction, on four lanes instead of two (AVX2 without
// FMA: the same roundings, the same bits); the last 0-3 pairs of a block go to the paired loop. 4096
// disks 0.82x of two lanes, about as many instructions: the divisions and roots go four at a time
// (docs/benchmarks.md, "four pairs at a time").
#pragma GCC push_options
#pragma GCC target("avx2")
[[gnu::always_inline]] inline __m256d gather4(const double* a, const std::uint32_t* k) {
  return _mm256_set_pd(a[k[3]], a[k[2]], a[k[1]], a[k[0]]);
}
[[gnu::always_inline]] inline __m256d select4(__m256d mask, __m256d a, __m256d b) {
  return _mm256_or_pd(_mm256_and_pd(mask, a), _mm256_andnot_pd(mask, b));
}
// apply_contact's law on four lanes (collide_disk_pairs_quad, collide_oval_pairs_quad): the
// paired loop's expressions, instruction for instruction, from each lane's touch (normal, overlap,
// contact point c) and the bodies' centres (i's, and j's image). The energy terms that do not apply
// to a lane are +0.0.
struct Law4 {
  __m256d kn, kt, mu, dt, erx, ery, two_zeta_n, minus_two_zeta_t, half_inv_kt, zero, sign;
  explicit Law4(const CollideContext& ctx)
      : kn(_mm256_set1_pd(ctx.law.kn)), kt(_mm256_set1_pd(ctx.law.kt)), mu(_mm256_set1_pd(ctx.law.mu)),
        dt(_mm256_set1_pd(ctx.dt)), erx(_mm256_set1_pd(ctx.erx)), ery(_mm256_set1_pd(ctx.ery)),
        two_zeta_n(_mm256_set1_pd(2.0 * ctx.law.normal_damping_ratio)),
        minus_two_zeta_t(_mm256_set1_pd(-2.0 * ctx.law.tangential_damping_ratio)),
        half_inv_kt(_mm256_set1_pd(ctx.half_inv_kt)), zero(_mm256_setzero_pd()), sign(_mm256_set1_pd(-0.0)) {}
};
struct LawLanes4 {
  __m256d fn, ft, sliding, fx, fy, torque_j, torque_i, spring, friction, fl_x, fl_y, dashpot_t, dashpot_n;
};
template <bool kEnergy, bool kDamped>
[[gnu::always_inline]] inline LawLanes4 contact_law4(const Law4& k, const CollideContext& ctx, const std::uint32_t* ii,
                                                     const std::uint32_t* jj, __m256d nx, __m256d ny, __m256d overlap,
                                                     __m256d cx, __m256d cy, __m256d xi, __m256d yi, __m256d xjo,
                                                     __m256d yjo, __m256d dx, __m256d dy, __m256d spring_old) {
  LawLanes4 out;
  const __m256d rix = _mm256_sub_pd(cx, xi), riy = _mm256_sub_pd(cy, yi);
  const __m256d rjx = _mm256_sub_pd(cx, xjo), rjy = _mm256_sub_pd(cy, yjo);
  const __m256d vxi = gather4(ctx.vx, ii), vxj = gather4(ctx.vx, jj), vyi = gather4(ctx.vy, ii), vyj = gather4(ctx.vy, jj);
  const __m256d wi = gather4(ctx.w, ii), wj = gather4(ctx.w, jj);
  const __m256d vrx = _mm256_add_pd(
      _mm256_sub_pd(_mm256_sub_pd(vxj, _mm256_mul_pd(wj, rjy)), _mm256_sub_pd(vxi, _mm256_mul_pd(wi, riy))),
      _mm256_mul_pd(k.erx, dx));
  const __m256d vry = _mm256_add_pd(
      _mm256_sub_pd(_mm256_add_pd(vyj, _mm256_mul_pd(wj, rjx)), _mm256_add_pd(vyi, _mm256_mul_pd(wi, rix))),
      _mm256_mul_pd(k.ery, dy));
  const __m256d tx = _mm256_xor_pd(ny, k.sign), ty = nx;
  const __m256d vn = _mm256_add_pd(_mm256_mul_pd(vrx, nx), _mm256_mul_pd(vry, ny));
  const __m256d vt = _mm256_add_pd(_mm256_mul_pd(vrx, tx), _mm256_mul_pd(vry, ty));
  const __m256d fn_spring = _mm256_mul_pd(k.kn, overlap);
  __m256d fn = fn_spring, ft_damp = k.zero;
  if constexpr (kDamped) {
    const __m256d mi = gather4(ctx.mass, ii), mj = gather4(ctx.mass, jj);
    const __m256d m_eff = _mm256_div_pd(_mm256_mul_pd(mi, mj), _mm256_add_pd(mi, mj));
    fn = _mm256_sub_pd(fn, _mm256_mul_pd(_mm256_mul_pd(k.two_zeta_n, _mm256_sqrt_pd(_mm256_mul_pd(m_eff, k.kn))), vn));
    ft_damp = _mm256_mul_pd(_mm256_mul_pd(k.minus_two_zeta_t, _mm256_sqrt_pd(_mm256_mul_pd(m_eff, k.kt))), vt);
  }
  fn = _mm256_max_pd(k.zero, fn);  // std::max(fn, 0.0) = fn < 0 ? 0 : fn
  const __m256d spring_trial = _mm256_sub_pd(spring_old, _mm256_mul_pd(_mm256_mul_pd(k.kt, vt), k.dt));
  const __m256d ft_trial = _mm256_add_pd(spring_trial, ft_damp);
  const __m256d limit = _mm256_mul_pd(k.mu, fn);
  const __m256d sliding = _mm256_cmp_pd(_mm256_andnot_pd(k.sign, ft_trial), limit, _CMP_GT_OQ);  // |ft| > mu fn
  const __m256d capped = _mm256_or_pd(_mm256_andnot_pd(k.sign, limit), _mm256_and_pd(k.sign, ft_trial));  // copysign
  const __m256d ft = select4(sliding, capped, ft_trial);
  const __m256d fx = _mm256_add_pd(_mm256_mul_pd(fn, nx), _mm256_mul_pd(ft, tx));
  const __m256d fy = _mm256_add_pd(_mm256_mul_pd(fn, ny), _mm256_mul_pd(ft, ty));
  out.fn = fn;
  out.ft = ft;
  out.sliding = sliding;
  out.fx = fx;
  out.fy = fy;
  out.spring = select4(sliding, ft, spring_trial);
  out.torque_j = _mm256_sub_pd(_mm256_mul_pd(rjx, fy), _mm256_mul_pd(rjy, fx));
  out.torque_i = _mm256_sub_pd(_mm256_mul_pd(rix, fy), _mm256_mul_pd(riy, fx));
  out.friction = out.fl_x = out.fl_y = out.dashpot_t = out.dashpot_n = k.zero;
  if constexpr (kEnergy) {
    out.fl_x = _mm256_mul_pd(fx, dx);
    out.fl_y = _mm256_mul_pd(fy, dy);
    out.friction = _mm256_and_pd(sliding, _mm256_mul_pd(_mm256_mul_pd(k.half_inv_kt, _mm256_sub_pd(spring_trial, ft)),
                                                        _mm256_add_pd(spring_old, ft)));
    if constexpr (kDamped) {
      out.dashpot_t = _mm256_andnot_pd(sliding, _mm256_mul_pd(_mm256_mul_pd(ft_damp, vt), k.dt));
      out.dashpot_n = _mm256_mul_pd(_mm256_mul_pd(_mm256_sub_pd(fn, fn_spring), vn), k.dt);
    }
  }
  return out;
}
template <bool kEnergy, bool kDamped, bool kRecord, Share kShare>
void collide_disk_pairs_quad(World& world, CollideContext& shared_ctx, std::size_t first, std::size_t last) {
  CollideContext ctx = shared_ctx;
  const Law4 law4(ctx);
  const __m256d half = _mm256_set1_pd(0.5);
  const __m256d lx = _mm256_set1_pd(world.cell.lx), ly = _mm256_set1_pd(world.cell.ly);
  const __m256d limit_factor = _mm256_set1_pd(world.params.overlap_limit);
  const double* __restrict bound = world.particles.bound_radius.data();
  const double* __restrict x = ctx.x;
  const double* __restrict y = ctx.y;
  NeighborPair* const base = world.pair_list.pairs.data();
  // Particle i's force and torque summed in registers over its run of pairs, in the pairs' order:
  // the list is sorted by (i, j) with i < j, so no pair of the run adds to i as its j, and the sums
  // are those of finish_disk_pair's `ctx.fx[i] -= ...` without a store and a load per pair.
  std::uint32_t run_i = UINT32_MAX;
  bool run_owned = false;
  double run_fx = 0.0, run_fy = 0.0, run_tz = 0.0;
  const auto end_run = [&] {
    if (run_owned) {
      ctx.fx[run_i] = run_fx;
      ctx.fy[run_i] = run_fy;
      ctx.tz[run_i] = run_tz;
    }
  };
  std::size_t q = first;
  static_assert(kShare == Share::Serial || kShare == Share::Owned);
  // A block of four pairs: computed (`compute`, which writes nothing but the deferred copies and
  // throws at a blow-up) and then finished in order (`finish`). Two blocks are computed before the
  // first is finished, so that the second's square roots and divisions overlap the first's instead of
  // waiting behind its finishing (the loop is bound by their latency); the pairs are still finished,
  // and a blow-up still named, in the list's order.
  struct QuadOut {
    alignas(32) double fx[4], fy[4], tj[4], ti[4], spring[4], friction[4], fl_x[4], fl_y[4], dashpot_t[4],
        dashpot_n[4];
  };
  struct Quad {
    NeighborPair* at[4];
    std::uint32_t ii[4], jj[4];
    int touches;
    QuadOut out;
    DiskLaneRecord<4> rec;
  };
  const auto compute = [&](std::size_t q0, Quad& quad) __attribute__((always_inline)) {
    NeighborPair** const at = quad.at;
    for (int k = 0; k < 4; ++k) at[k] = base + q0 + k;
    if constexpr (kShare == Share::Owned)
      for (int k = 0; k < 4; ++k) at[k] = deferred_copy(ctx, at[k], q0 + k);
    std::uint32_t* const ii = quad.ii;
    std::uint32_t* const jj = quad.jj;
    for (int k = 0; k < 4; ++k) {
      ii[k] = at[k]->i;
      jj[k] = at[k]->j;
    }
    const __m256d xi = gather4(x, ii), xj = gather4(x, jj), yi = gather4(y, ii), yj = gather4(y, jj);
    const __m256d bi = gather4(bound, ii), bj = gather4(bound, jj);
    const __m256d ox = _mm256_mul_pd(_mm256_set_pd(at[3]->shift_x, at[2]->shift_x, at[1]->shift_x, at[0]->shift_x), lx);
    const __m256d oy = _mm256_mul_pd(_mm256_set_pd(at[3]->shift_y, at[2]->shift_y, at[1]->shift_y, at[0]->shift_y), ly);
    const __m256d xjo = _mm256_add_pd(xj, ox), yjo = _mm256_add_pd(yj, oy);
    const __m256d dx = _mm256_sub_pd(xjo, xi), dy = _mm256_sub_pd(yjo, yi);
    const __m256d reach = _mm256_add_pd(bi, bj);
    const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
    const __m256d touch = _mm256_cmp_pd(d2, _mm256_mul_pd(reach, reach), _CMP_NGE_UQ);  // !(d2 >= reach^2)
    const int touches = quad.touches = _mm256_movemask_pd(touch);
    if (touches == 0) return;  // (all four apart)
    const __m256d dist = _mm256_sqrt_pd(d2);
    const __m256d overlap = _mm256_sub_pd(reach, dist);
    const __m256d rmin = _mm256_min_pd(bj, bi);  // std::min(bi, bj) = bj < bi ? bj : bi
    if (const int blows =
            touches & _mm256_movemask_pd(_mm256_cmp_pd(overlap, _mm256_mul_pd(limit_factor, rmin), _CMP_GT_OQ))) {
      // (the first in the pairs' order, as collide_pairs would name; the state is abandoned)
      alignas(32) double o[4], r[4];
      _mm256_store_pd(o, overlap);
      _mm256_store_pd(r, rmin);
      const int lane = __builtin_ctz(static_cast<unsigned>(blows));
      overlap_blowup(world, at[lane]->i, at[lane]->j, o[lane], r[lane]);
    }
    const __m256d nx = _mm256_div_pd(dx, dist), ny = _mm256_div_pd(dy, dist);
    const __m256d reach_i = _mm256_sub_pd(bi, _mm256_mul_pd(half, overlap));
    const __m256d cx = _mm256_add_pd(xi, _mm256_mul_pd(nx, reach_i)), cy = _mm256_add_pd(yi, _mm256_mul_pd(ny, reach_i));
    const __m256d spring_old = _mm256_set_pd(spring_of(*at[3]), spring_of(*at[2]), spring_of(*at[1]), spring_of(*at[0]));
    const LawLanes4 f = contact_law4<kEnergy, kDamped>(law4, ctx, ii, jj, nx, ny, overlap, cx, cy, xi, yi, xjo, yjo, dx,
                                                       dy, spring_old);
    QuadOut& out = quad.out;
    _mm256_store_pd(out.fx, f.fx);
    _mm256_store_pd(out.fy, f.fy);
    _mm256_store_pd(out.tj, f.torque_j);
    _mm256_store_pd(out.ti, f.torque_i);
    _mm256_store_pd(out.spring, f.spring);
    if constexpr (kEnergy) {
      _mm256_store_pd(out.fl_x, f.fl_x);
      _mm256_store_pd(out.fl_y, f.fl_y);
      _mm256_store_pd(out.friction, f.friction);
      if constexpr (kDamped) {
        _mm256_store_pd(out.dashpot_t, f.dashpot_t);
        _mm256_store_pd(out.dashpot_n, f.dashpot_n);
      }
    }
    DiskLaneRecord<4>& rec = quad.rec;
    if constexpr (kRecord) {
      _mm256_store_pd(rec.cx, cx);
      _mm256_store_pd(rec.cy, cy);
      _mm256_store_pd(rec.nx, nx);
      _mm256_store_pd(rec.ny, ny);
      _mm256_store_pd(rec.dx, dx);
      _mm256_store_pd(rec.dy, dy);
      _mm256_store_pd(rec.overlap, overlap);
      _mm256_store_pd(rec.fn, f.fn);
      _mm256_store_pd(rec.ft, f.ft);
      rec.sliding = _mm256_movemask_pd(f.sliding);
    }
  };
  const auto finish = [&](Quad& quad) __attribute__((always_inline)) {
    const int touches = quad.touches;
    NeighborPair* const* const at = quad.at;
    const QuadOut& out = quad.out;
    const DiskLaneRecord<4>& rec = quad.rec;
    if (touches == 0) {
      for (int k = 0; k < 4; ++k)
        if (at[k]->slot_count) forget_slots<kEnergy>(ctx, *at[k]);
      return;
    }
    for (int k = 0; k < 4; ++k) {
      finish_disk_pair<kEnergy, kDamped, kRecord, kShare, 4, false>(
          ctx, *at[k], touches >> k & 1, rec, k, out.fx[k], out.fy[k], out.tj[k], out.ti[k], out.spring[k],
          kEnergy ? out.friction[k] : 0.0, kEnergy ? out.fl_x[k] : 0.0, kEnergy ? out.fl_y[k] : 0.0,
          kEnergy && kDamped ? out.dashpot_t[k] : 0.0, kEnergy && kDamped ? out.dashpot_n[k] : 0.0);
      if (!(touches >> k & 1)) continue;
      if (const std::uint32_t i = quad.ii[k]; i != run_i) {
        end_run();
        run_i = i;
        run_owned = kShare == Share::Serial || owns(ctx, i);
        if (run_owned) {
          run_fx = ctx.fx[i];
          run_fy = ctx.fy[i];
          run_tz = ctx.tz[i];
        }
      }
      if (run_owned) {
        run_fx -= out.fx[k];
        run_fy -= out.fy[k];
        run_tz -= out.ti[k];
      }
    }
  };
  for (; q + 7 < last; q += 8) {
    Quad first_quad, second_quad;
    compute(q, first_quad);
    compute(q + 4, second_quad);
    finish(first_quad);  // (in the list's order)
    finish(second_quad);
  }
  if (q + 3 < last) {  // (one more block of four at most)
    Quad quad;
    compute(q, quad);
    finish(quad);
    q += 4;
  }
  end_run();  // (the block's last run, before the paired loop takes its last pairs)
  shared_ctx.energy = ctx.energy;
  shared_ctx.count = ctx.count;
  shared_ctx.defer_done = ctx.defer_done;
  if (q < last)  // (a block's last 1-3 pairs)
    collide_disk_pairs_paired<kEnergy, kDamped, kRecord, kShare>(world, shared_ctx, q, last);
}
// Ovals whose contact persists (collide_pairs' hint: last step's two circles still touch inside
// both arcs, by at most a quarter of the smaller radius), four pairs at a time in AVX2: 92 % of a
// dense 1024-oval packing's pairs. Each run of 64 pairs is read first for the pairs with a hint;
// those are computed four at a time (the hint's test, then apply_contact's law), each of
// collide_pairs' scalar expressions one packed instruction in the same order (AVX2 without FMA,
// IEEE roots and divisions, the comparisons negated where collide_pairs returns early, so that a
// NaN fails the hint as it fails there); then the run is finished in the pairs' order: a pair whose
// hint held is finished from its lanes with collide_pairs' expressions, every other pair (apart,
// no hint, a hint that failed, a blow-up to name) goes to collide_pairs itself, which decides it
// from the beginning. The same contacts, forces, springs, records and energy terms in the same order:
// the bits of collide_pairs<kSingleArcs>.
template <bool kEnergy, bool kDamped, bool kRecord, Share kShare>
void collide_oval_pairs_quad(World& world, CollideContext& shared_ctx, std::size_t first, std::size_t last) {
  static_assert(kShare == Share::Serial || kShare == Share::Owned || kShare == Share::Recorded);
  constexpr std::size_t kRun = 64;
  CollideContext ctx = shared_ctx;
  const Particles& p = world.particles;
  const Circles& c = world.circles;
  const Arcs& arcs = world.arcs;
  const Law4 law4(ctx);
  const __m256d half = _mm256_set1_pd(0.5), zero = law4.zero, sign = law4.sign;
  const __m256d lx = _mm256_set1_pd(world.cell.lx), ly = _mm256_set1_pd(world.cell.ly);
  const __m256d limit_factor = _mm256_set1_pd(world.params.overlap_limit);
  const __m256d hint_depth = _mm256_set1_pd(0.25), hint_margin = _mm256_set1_pd(kHintMargin);  // (collide_pairs' hint)
  const double* __restrict bound = p.bound_radius.data();
  const double* __restrict x = ctx.x;
  const double* __restrict y = ctx.y;
  const double* __restrict cos_theta = p.cos_theta.data();
  const double* __restrict sin_theta = p.sin_theta.data();
  const std::uint32_t* __restrict circle_begin = p.circle_begin.data();
  const std::uint32_t* __restrict circle_count = p.circle_count.data();
  const double* __restrict cwx = c.wx.data();
  const double* __restrict cwy = c.wy.data();
  const double* __restrict radius = c.radius.data();
  const std::uint32_t* __restrict arc_begin = c.arc_begin.data();
  const std::int32_t* __restrict group = c.group.data();
  const double* __restrict mid_x = arcs.mid_x.data();
  const double* __restrict mid_y = arcs.mid_y.data();
  const double* __restrict cos_half = arcs.cos_half.data();
  NeighborPair* const base = world.pair_list.pairs.data();
  const bool one_group = world.pair_list.one_history_group;
  // A run's pairs with a hint (their offsets in the run, padded to a multiple of four with the
  // last), their circles, and what the lanes computed for them.
  struct Lanes {
    alignas(32) double fx[kRun], fy[kRun], tj[kRun], ti[kRun], spring[kRun], friction[kRun], fl_x[kRun],
        fl_y[kRun], dashpot_t[kRun], dashpot_n[kRun];
    alignas(32) double cx[kRun], cy[kRun], nx[kRun], ny[kRun], dx[kRun], dy[kRun], overlap[kRun], fn[kRun],
        ft[kRun];
    std::uint32_t pair[kRun + 3], ci[kRun + 3], cj[kRun + 3];
    std::uint64_t settled, sliding;
  } lanes;
  for (std::size_t r0 = first; r0 < last; r0 += kRun) {
    const std::size_t r1 = std::min(last, r0 + kRun);
    int n = 0;
    for (std::size_t q = r0; q < r1; ++q) {
      const NeighborPair& pair = base[q];
      const ContactSlot& s = pair.slots[0];
      const std::uint32_t ni = circle_count[pair.i], nj = circle_count[pair.j];
      if (pair.slot_count == 1 && s.circle_i < ni && s.circle_j < nj && ni > 1 && nj > 1) {
        const std::uint32_t ci = circle_begin[pair.i] + s.circle_i, cj = circle_begin[pair.j] + s.circle_j;
        // (the slot's spring carries over when the touch's history groups are the slot's, as
        // collide_pairs matches them; a hint that was the same circles always has them. With one
        // group, every circle's is 0: group[cj], a load of j's circle at random, was 2.5 % of a
        // 4096-oval step)
        if (one_group ? (s.group_i != 0 || s.group_j != 0)
                      : (s.group_i != static_cast<std::int16_t>(group[ci]) || s.group_j != static_cast<std::int16_t>(group[cj])))
          continue;
        lanes.pair[n] = static_cast<std::uint32_t>(q - r0);
        lanes.ci[n] = ci;
        lanes.cj[n] = cj;
        ++n;
      }
    }
    lanes.settled = 0;
    lanes.sliding = 0;
    for (int k = n; k < ((n + 3) & ~3); ++k) {  // (padding lanes repeat the last pair; never finished)
      lanes.pair[k] = lanes.pair[n - 1];
      lanes.ci[k] = lanes.ci[n - 1];
      lanes.cj[k] = lanes.cj[n - 1];
    }
    for (int k0 = 0; k0 < n; k0 += 4) {
      const NeighborPair* at[4];
      std::uint32_t ii[4], jj[4], ai[4], aj[4];
      const std::uint32_t* const ci = lanes.ci + k0;
      const std::uint32_t* const cj = lanes.cj + k0;
      for (int k = 0; k < 4; ++k) {
        at[k] = base + r0 + lanes.pair[k0 + k];
        ii[k] = at[k]->i;
        jj[k] = at[k]->j;
        ai[k] = arc_begin[ci[k]];
        aj[k] = arc_begin[cj[k]];
      }
      // collide_pairs: the bounding circles' test.
      const __m256d xi = gather4(x, ii), xj = gather4(x, jj), yi = gather4(y, ii), yj = gather4(y, jj);
      const __m256d ox = _mm256_mul_pd(_mm256_set_pd(at[3]->shift_x, at[2]->shift_x, at[1]->shift_x, at[0]->shift_x), lx);
      const __m256d oy = _mm256_mul_pd(_mm256_set_pd(at[3]->shift_y, at[2]->shift_y, at[1]->shift_y, at[0]->shift_y), ly);
      const __m256d xjo = _mm256_add_pd(xj, ox), yjo = _mm256_add_pd(yj, oy);
      const __m256d dx = _mm256_sub_pd(xjo, xi), dy = _mm256_sub_pd(yjo, yi);
      const __m256d reach = _mm256_add_pd(gather4(bound, ii), gather4(bound, jj));
      const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
      __m256d held = _mm256_cmp_pd(d2, _mm256_mul_pd(reach, reach), _CMP_NGE_UQ);  // !(d2 >= reach^2)
      // `consider`: the circle-pair distance tests.
      const __m256d wxi = gather4(cwx, ci), wyi = gather4(cwy, ci);
      const __m256d ex = _mm256_sub_pd(_mm256_add_pd(gather4(cwx, cj), ox), wxi);
      const __m256d ey = _mm256_sub_pd(_mm256_add_pd(gather4(cwy, cj), oy), wyi);
      const __m256d ri = gather4(radius, ci), rj = gather4(radius, cj);
      const __m256d rsum = _mm256_add_pd(ri, rj);
      const __m256d e2 = _mm256_add_pd(_mm256_mul_pd(ex, ex), _mm256_mul_pd(ey, ey));
      const __m256d rmax = _mm256_max_pd(rj, ri);  // std::max(ri, rj) = ri < rj ? rj : ri
      held = _mm256_and_pd(held, _mm256_cmp_pd(e2, _mm256_mul_pd(rsum, rsum), _CMP_NGE_UQ));
      held = _mm256_and_pd(held, _mm256_cmp_pd(e2, _mm256_mul_pd(rmax, rmax), _CMP_NLE_UQ));
      // `consider_near` with `inside`: the side of the bodies, then both arcs by kHintMargin.
      const __m256d dist = _mm256_sqrt_pd(e2);
      const __m256d nx = _mm256_div_pd(ex, dist), ny = _mm256_div_pd(ey, dist);
      held = _mm256_and_pd(held, _mm256_cmp_pd(_mm256_add_pd(_mm256_mul_pd(dx, nx), _mm256_mul_pd(dy, ny)), zero, _CMP_NLE_UQ));
      const auto on_arc_inside = [&](const std::uint32_t* body, const std::uint32_t* arc, __m256d ux, __m256d uy) {
        const __m256d cs = gather4(cos_theta, body), sn = gather4(sin_theta, body);
        const __m256d bx = _mm256_add_pd(_mm256_mul_pd(cs, ux), _mm256_mul_pd(sn, uy));
        const __m256d by = _mm256_add_pd(_mm256_mul_pd(_mm256_xor_pd(sn, sign), ux), _mm256_mul_pd(cs, uy));
        const __m256d v = _mm256_add_pd(_mm256_mul_pd(bx, gather4(mid_x, arc)), _mm256_mul_pd(by, gather4(mid_y, arc)));
        return _mm256_cmp_pd(v, _mm256_add_pd(gather4(cos_half, arc), hint_margin), _CMP_GE_OQ);
      };
      held = _mm256_and_pd(held, on_arc_inside(ii, ai, nx, ny));
      held = _mm256_and_pd(held, on_arc_inside(jj, aj, _mm256_xor_pd(nx, sign), _mm256_xor_pd(ny, sign)));
      const __m256d overlap = _mm256_sub_pd(rsum, dist);
      const __m256d rmin = _mm256_min_pd(rj, ri);  // std::min(ri, rj) = rj < ri ? rj : ri
      // A blow-up is left to collide_pairs, which names it in the pairs' order; the hint's depth.
      held = _mm256_andnot_pd(_mm256_cmp_pd(overlap, _mm256_mul_pd(limit_factor, rmin), _CMP_GT_OQ), held);
      held = _mm256_and_pd(held, _mm256_cmp_pd(overlap, _mm256_mul_pd(hint_depth, rmin), _CMP_LE_OQ));
      const int settled = _mm256_movemask_pd(held);
      if (settled == 0) continue;
      // The touch, then apply_contact's expressions (collide_disk_pairs_quad's, about the circles' point).
      const __m256d reach_i = _mm256_sub_pd(ri, _mm256_mul_pd(half, overlap));
      const __m256d cx = _mm256_add_pd(wxi, _mm256_mul_pd(nx, reach_i)), cy = _mm256_add_pd(wyi, _mm256_mul_pd(ny, reach_i));
      const __m256d spring_old = _mm256_set_pd(at[3]->slots[0].tangential_spring, at[2]->slots[0].tangential_spring,
                                               at[1]->slots[0].tangential_spring, at[0]->slots[0].tangential_spring);
      const LawLanes4 f = contact_law4<kEnergy, kDamped>(law4, ctx, ii, jj, nx, ny, overlap, cx, cy, xi, yi, xjo, yjo,
                                                         dx, dy, spring_old);
      _mm256_store_pd(lanes.fx + k0, f.fx);
      _mm256_store_pd(lanes.fy + k0, f.fy);
      _mm256_store_pd(lanes.tj + k0, f.torque_j);
      _mm256_store_pd(lanes.ti + k0, f.torque_i);
      _mm256_store_pd(lanes.spring + k0, f.spring);
      if constexpr (kEnergy) {
        _mm256_store_pd(lanes.fl_x + k0, f.fl_x);
        _mm256_store_pd(lanes.fl_y + k0, f.fl_y);
        _mm256_store_pd(lanes.friction + k0, f.friction);
        if constexpr (kDamped) {
          _mm256_store_pd(lanes.dashpot_t + k0, f.dashpot_t);
          _mm256_store_pd(lanes.dashpot_n + k0, f.dashpot_n);
        }
      }
      if constexpr (kRecord) {
        _mm256_store_pd(lanes.cx + k0, cx);
        _mm256_store_pd(lanes.cy + k0, cy);
        _mm256_store_pd(lanes.nx + k0, nx);
        _mm256_store_pd(lanes.ny + k0, ny);
        _mm256_store_pd(lanes.dx + k0, dx);
        _mm256_store_pd(lanes.dy + k0, dy);
        _mm256_store_pd(lanes.overlap + k0, overlap);
        _mm256_store_pd(lanes.fn + k0, f.fn);
        _mm256_store_pd(lanes.ft + k0, f.ft);
        lanes.sliding |= static_cast<std::uint64_t>(_mm256_movemask_pd(f.sliding)) << k0;
      }
      lanes.settled |= static_cast<std::uint64_t>(settled) << k0;
    }
    if (n < 64) lanes.settled &= (std::uint64_t{1} << n) - 1;  // (not the padding)
    // The run in the pairs' order.
    std::size_t pending = r0;  // the first pair not yet finished
    for (std::uint64_t bits = lanes.settled; bits; bits &= bits - 1) {
      const int k = __builtin_ctzll(bits);
      const std::size_t q = r0 + lanes.pair[k];
      if (pending < q) collide_pairs<kEnergy, false, false, true, kShare, kRecord>(world, ctx, pending, q);
      pending = q + 1;
      NeighborPair* at = base + q;
      if constexpr (kShare == Share::Owned) at = deferred_copy(ctx, at, q);
      NeighborPair& pair = *at;
      const std::uint32_t i = pair.i, j = pair.j;
      add_lane_contact<kEnergy, kDamped, kShare>(ctx, i, j, lanes.fx[k], lanes.fy[k], lanes.tj[k], lanes.ti[k],
                                                 kEnergy ? lanes.friction[k] : 0.0, kEnergy ? lanes.fl_x[k] : 0.0,
                                                 kEnergy ? lanes.fl_y[k] : 0.0, kEnergy && kDamped ? lanes.dashpot_t[k] : 0.0,
                                                 kEnergy && kDamped ? lanes.dashpot_n[k] : 0.0);
      // The slot keeps its circles and history groups (the hint's, which the run's reading matched
      // with the circles'), and the pair its one slot: only the spring is new.
      ContactSlot& slot = pair.slots[0];
      if constexpr (kRecord)
        record_contact(ctx, pair, slot.group_i, slot.group_j, lanes.cx[k], lanes.cy[k], lanes.nx[k], lanes.ny[k],
                       lanes.overlap[k], lanes.dx[k], lanes.dy[k], lanes.fn[k], lanes.ft[k], (lanes.sliding >> k & 1) != 0);
      slot.tangential_spring = lanes.spring[k];
    }
    if (pending < r1) collide_pairs<kEnergy, false, false, true, kShare, kRecord>(world, ctx, pending, r1);
  }
  shared_ctx.energy = ctx.energy;
  shared_ctx.count = ctx.count;
  shared_ctx.defer_done = ctx.defer_done;
}

#pragma GCC pop_options

inline bool four_pair_lanes(const WorldParams& params) {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2 && params.pair_lanes != WorldParams::PairLanes::Two;
}

// Runs pair blocks [b0, b1) into ctx, one energy partial per block.
template <bool kEnergy, bool kAllDisks, bool kAllFull, bool kSingleArcs, Share kShare, bool kRecord>
__attribute__((always_inline)) inline void collide_blocks_impl(World& world, CollideContext& ctx, std::size_t b0,
                                                               std::size_t b1, EnergyPartial* partial) {
  const std::size_t pairs = world.pair_list.pairs.size();
  for (std::size_t b = b0; b < b1; ++b) {
    ctx.energy = EnergyPartial{};
    if constexpr (kAllDisks && (kShare == Share::Serial || kShare == Share::Owned)) {
      const std::size_t first = b * kPairBlock, last = std::min(pairs, (b + 1) * kPairBlock);
      if (four_pair_lanes(world.params)) {
        if (ctx.damped)
          collide_disk_pairs_quad<kEnergy, true, kRecord, kShare>(world, ctx, first, last);
        else
          collide_disk_pairs_quad<kEnergy, false, kRecord, kShare>(world, ctx, first, last);
      } else if (ctx.damped) {
        collide_disk_pairs_paired<kEnergy, true, kRecord, kShare>(world, ctx, first, last);
      } else {
        collide_disk_pairs_paired<kEnergy, false, kRecord, kShare>(world, ctx, first, last);
      }
    } else if constexpr (kSingleArcs && kShare != Share::Incoming) {
      const std::size_t first = b * kPairBlock, last = std::min(pairs, (b + 1) * kPairBlock);
      if (world.pair_list.single_arc_hints && four_pair_lanes(world.params)) {
        if (ctx.damped)
          collide_oval_pairs_quad<kEnergy, true, kRecord, kShare>(world, ctx, first, last);
        else
          collide_oval_pairs_quad<kEnergy, false, kRecord, kShare>(world, ctx, first, last);
      } else {
        collide_pairs<kEnergy, kAllDisks, kAllFull, kSingleArcs, kShare, kRecord>(world, ctx, first, last);
      }
    } else {
      collide_pairs<kEnergy, kAllDisks, kAllFull, kSingleArcs, kShare, kRecord>(world, ctx, b * kPairBlock, std::min(pairs, (b + 1) * kPairBlock));
    }
    partial[b] = ctx.energy;
  }
}

// Disks: compiled twice, and the AVX2 code runs where the processor has it (AVX2 without FMA: the
// same roundings, the same bits). 4096 disks 1.04-1.06x as fast on one thread; the same clone of every
// shape gave ovals 1.01x and nobbies 0.98x (their prefilter is SSE2 by hand), so only disks take it.
template <bool kEnergy, Share kShare, bool kRecord>
__attribute__((target_clones("avx2", "default"))) void collide_disk_blocks(World& world, CollideContext& ctx, std::size_t b0,
                                                                           std::size_t b1, EnergyPartial* partial) {
  collide_blocks_impl<kEnergy, true, true, false, kShare, kRecord>(world, ctx, b0, b1, partial);
}

template <bool kEnergy, bool kAllDisks, bool kAllFull, bool kSingleArcs, Share kShare, bool kRecord>
void collide_blocks(World& world, CollideContext& ctx, std::size_t b0, std::size_t b1, EnergyPartial* partial) {
  if constexpr (kAllDisks)
    collide_disk_blocks<kEnergy, kShare, kRecord>(world, ctx, b0, b1, partial);
  else
    collide_blocks_impl<kEnergy, kAllDisks, kAllFull, kSingleArcs, kShare, kRecord>(world, ctx, b0, b1, partial);
}

void store_energy(World& world, const std::vector<EnergyPartial>& partial) {
  EnergyPartial total;
  for (const EnergyPartial& e : partial) {
    total.friction += e.friction;
    total.dashpot += e.dashpot;
    total.opened += e.opened;
    total.sum_fl_x += e.sum_fl_x;
    total.sum_fl_y += e.sum_fl_y;
  }
  EnergyAccumulators& e = world.energy;
  e.friction += total.friction;
  e.contact_damping += total.dashpot;
  e.opened += total.opened;
  e.sum_fl_x = total.sum_fl_x;
  e.sum_fl_y = total.sum_fl_y;
}

// What a thread keeps of its share of the pairs. Each on cache lines of its own: the vectors' end
// pointers change with every contact, and two threads' in one line cost a 2-thread step 2.5 times
// a serial one (seen: 4096 disks, 1.13 s against 0.45 s).
struct alignas(128) ThreadShare {
  ContactList contacts;
  std::vector<NeighborPair> deferred;  // CollideContext::deferred
  std::size_t count = 0;
  std::exception_ptr error;
  std::size_t error_block = SIZE_MAX;
};

// A thread's contact buffer and context: its share of world.contacts' capacity (read before the
// team starts: thread 0 may grow world.contacts meanwhile), room to spare.
inline CollideContext thread_context(World& world, ThreadShare& mine, int team, std::size_t capacity) {
  mine.error = nullptr;
  mine.error_block = SIZE_MAX;
  const std::size_t room = capacity / static_cast<std::size_t>(team) + 64;
  if (mine.contacts.size() < room) mine.contacts.resize(room);
  return make_context(world, mine.contacts);
}

// A thread's run of pair blocks [b0, b1); a blow-up is kept with its block for rethrow_first_error.
template <bool kEnergy, bool kAllDisks, bool kAllFull, bool kSingleArcs, Share kShare, bool kRecord>
void thread_blocks(World& world, CollideContext& ctx, ThreadShare& mine, std::size_t b0, std::size_t b1,
                   EnergyPartial* partials) {
  const std::uint8_t* const interior = world.pair_list.split.interior.data();
  for (std::size_t b = b0; b < b1 && !mine.error; ++b) {
    try {
      if (kShare == Share::Owned && interior[b])  // (make_split: the serial step's operations)
        collide_blocks<kEnergy, kAllDisks, kAllFull, kSingleArcs, Share::Serial, kRecord>(world, ctx, b, b + 1, partials);
      else
        collide_blocks<kEnergy, kAllDisks, kAllFull, kSingleArcs, kShare, kRecord>(world, ctx, b, b + 1, partials);
    } catch (...) {
      mine.error = std::current_exception();
      mine.error_block = b;
    }
  }
  mine.count = ctx.count;
}

// Within the team, after every thread's share: the threads' contacts into world.contacts, in
// order (the serial list); each thread copies its own part, with no barrier after it.
// (first_in_place: thread 0 wrote its contacts into world.contacts itself, which the copying keeps.)
// (record false: the barrier only, no records.)
inline void copy_records(World& world, std::vector<ThreadShare>& shares, std::vector<std::size_t>& offset, int team,
                         std::size_t t, int& team_size, bool first_in_place, bool record) {
  ContactList& out = world.contacts.buffer();
#pragma omp barrier
#pragma omp single
  {
    team_size = team;
    if (record) {
      for (int u = 0; u < team; ++u) offset[static_cast<std::size_t>(u) + 1] = offset[static_cast<std::size_t>(u)] + shares[static_cast<std::size_t>(u)].count;
      if (out.capacity() < offset[static_cast<std::size_t>(team)]) out.reserve(2 * offset[static_cast<std::size_t>(team)]);
      out.resize(offset[static_cast<std::size_t>(team)]);
    }
  }  // (implicit barrier)
  if (!record || (t == 0 && first_in_place)) return;
  std::copy(shares[t].contacts.begin(), shares[t].contacts.begin() + static_cast<std::ptrdiff_t>(shares[t].count),
            out.begin() + static_cast<std::ptrdiff_t>(offset[t]));
}

// Whether a thread of the team failed (after copy_records: every share is done).
inline bool any_error(const std::vector<ThreadShare>& shares, int team) {
  for (int u = 0; u < team; ++u)
    if (shares[static_cast<std::size_t>(u)].error) return true;
  return false;
}

// The first error in the serial order is the one the serial run would have thrown.
inline void rethrow_first_error(const std::vector<ThreadShare>& shares, int team_size) {
  const ThreadShare* failed = nullptr;
  for (int u = 0; u < team_size; ++u)
    if (shares[static_cast<std::size_t>(u)].error && (!failed || shares[static_cast<std::size_t>(u)].error_block < failed->error_block))
      failed = &shares[static_cast<std::size_t>(u)];
  if (failed) std::rethrow_exception(failed->error);
}

// An incoming pair costs its thread about as much as 2.6 pairs of its share (4096 disks: 42 against
// 16 ns; it is read from the other core's cache, and written there again by its owner); threads run
// collide when the slowest thread's pairs, counted so, are at most 0.75 of all pairs (1.33 times
// faster before the copying), else the step is serial (the same bits). Particles numbered in space
// give 2 % incoming pairs on 2 threads (4096 disks: 0.56 of the pairs), numbered at random about
// 40 % (0.9 and more: 2 threads were 0.6x one). Ovals so numbered take the gather instead (below:
// 1.35x on 4096 ovals numbered at random, where disks were 0.74x and nobbies 1.05x).
constexpr double kIncomingCost = 3.0, kThreadsPayBelow = 0.75;

// A split's cost: each thread's pairs, its incoming ones counted kIncomingCost times (the slowest
// thread's sets the step's pace). Thread u takes the pairs [first_pair[u], first_pair[u+1]) and
// owns the particles from its first pair's i up to the next thread's, so that a particle's pairs
// that come before its owner's share are all incoming (in_count[u] of them).
double split_cost(const PairList& list, std::size_t n, const std::vector<std::size_t>& first_pair,
                  std::vector<std::uint32_t>& own_begin, std::vector<std::size_t>& in_count) {
  const std::size_t team = first_pair.size() - 1, pairs = list.pairs.size();
  own_begin.assign(team + 1, static_cast<std::uint32_t>(n));
  for (std::size_t u = 0; u < team; ++u)
    own_begin[u] = u == 0 ? 0u : first_pair[u] < pairs ? list.pairs[first_pair[u]].i : static_cast<std::uint32_t>(n);
  in_count.assign(team, 0);
  double slowest = 0.0;
  for (std::size_t u = 0; u < team; ++u) {
    const std::uint32_t lo = own_begin[u], span = own_begin[u + 1] - lo;
    std::size_t count = 0;
    for (std::size_t k = 0; k < first_pair[u]; ++k) {
      const NeighborPair& pr = list.pairs[k];
      count += (pr.i - lo < span) | (pr.j - lo < span);
    }
    in_count[u] = count;
    const double share = static_cast<double>(first_pair[u + 1] - first_pair[u]);
    slowest = std::max(slowest, share + kIncomingCost * static_cast<double>(count));
  }
  return slowest;
}

// Thread u's pairs: a run of whole 512-pair blocks (the serial step's energy blocks, so the energy
// sums keep their rounding), starting from the even split (blocks u / T) and moving each boundary
// by up to kSplitShift blocks a pass (two passes) where that lowers the slowest thread's cost: the later threads have
// the incoming pairs, so they take fewer of their own (4096 disks numbered in space: thread 0 had
// waited 10 us a step for thread 1's incoming pairs, a block's worth).
constexpr std::ptrdiff_t kSplitShift = 3;

void make_split(PairList& list, std::size_t n, int threads, std::size_t blocks, WorldParams::ThreadSplit style) {
  PairList::ThreadSplit& split = list.split;
  const std::size_t pairs = list.pairs.size();
  const auto team = static_cast<std::size_t>(threads);
  std::vector<std::size_t> first_block(team + 1, blocks);
  for (std::size_t u = 0; u < team; ++u) first_block[u] = team_blocks(blocks, u, team).first;
  auto first_pairs = [&](const std::vector<std::size_t>& fb) {
    std::vector<std::size_t> fp(team + 1, pairs);
    for (std::size_t u = 0; u < team; ++u) fp[u] = std::min(pairs, kPairBlock * fb[u]);
    return fp;
  };
  std::vector<std::size_t> in_count;
  // Whether threads pay is judged on the even split, as kThreadsPayBelow was measured (judged on
  // the balanced one, 4096 disks in 2 x 2 tiles took threads, 0.60 of the pairs, and ran 0.95 times
  // as fast as one: their incoming pairs, numbered at random in each tile, cost more than 3 pairs).
  const double even = split_cost(list, n, first_pairs(first_block), split.own_begin, in_count);
  double best = even;
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t u = 1; u < team; ++u)
      for (std::ptrdiff_t d = -kSplitShift; d <= kSplitShift; ++d) {
        const auto b = static_cast<std::ptrdiff_t>(first_block[u]) + d;
        if (d == 0 || b <= static_cast<std::ptrdiff_t>(first_block[u - 1]) || b >= static_cast<std::ptrdiff_t>(first_block[u + 1])) continue;
        std::vector<std::size_t> trial = first_block;
        trial[u] = static_cast<std::size_t>(b);
        const double c = split_cost(list, n, first_pairs(trial), split.own_begin, in_count);
        if (c < best) {
          best = c;
          first_block = trial;
        }
      }
  split.first_pair = first_pairs(first_block);
  split_cost(list, n, split.first_pair, split.own_begin, in_count);
  // Incoming: the earlier pairs (before first_pair[u]) with one of thread u's particles, in order;
  // deferred: those of thread u's share that a later thread reads so (ascending, once each).
  split.incoming.resize(team);
  split.deferred.assign(team, {});
  for (std::size_t u = 0; u < team; ++u) {
    const std::uint32_t lo = split.own_begin[u], span = split.own_begin[u + 1] - lo;
    std::vector<std::uint32_t>& in = split.incoming[u];
    in.clear();
    in.reserve(in_count[u]);
    std::size_t owner = 0;
    for (std::size_t k = 0; k < split.first_pair[u]; ++k) {
      const NeighborPair& pr = list.pairs[k];
      if (pr.i - lo < span || pr.j - lo < span) {
        in.push_back(static_cast<std::uint32_t>(k));
        while (k >= split.first_pair[owner + 1]) ++owner;
        split.deferred[owner].push_back(static_cast<std::uint32_t>(k));
      }
    }
  }
  for (std::vector<std::uint32_t>& d : split.deferred) {
    std::sort(d.begin(), d.end());
    d.erase(std::unique(d.begin(), d.end()), d.end());
  }
  // Interior blocks, whose every pair has both particles of the block's thread: Share::Owned would
  // add all their forces and write all their springs in place (no other thread reads such a pair as
  // incoming, so none is deferred), as Share::Serial does; they run the serial code, without the
  // owners' checks and the deferral test per pair. (A share's pairs have i >= own_begin[u], the
  // list being sorted, and j > i: j owned makes i owned.)
  split.interior.assign(blocks, 0);
  for (std::size_t u = 0; u < team; ++u) {
    const std::uint32_t lo = split.own_begin[u], span = split.own_begin[u + 1] - lo;
    for (std::size_t b = (split.first_pair[u] + kPairBlock - 1) / kPairBlock;
         b < (split.first_pair[u + 1] + kPairBlock - 1) / kPairBlock; ++b) {
      bool own = true;
      for (std::size_t k = b * kPairBlock; k < std::min(pairs, (b + 1) * kPairBlock) && own; ++k)
        own = list.pairs[k].j - lo < span;
      split.interior[b] = own;
    }
  }
  using Style = WorldParams::ThreadSplit;
  split.pays = style == Style::Owners || (style == Style::Auto && even <= kThreadsPayBelow * static_cast<double>(pairs));
  split.gather = style == Style::Gather || (style == Style::Auto && !split.pays && list.all_single_arc);
  if (split.gather) split.pays = true;
  split.style = static_cast<int>(style);
  split.builds = list.builds;
  split.pair_count = pairs;
  split.threads = threads;
}

template <bool kEnergy, bool kAllDisks, bool kAllFull, bool kSingleArcs>
void collide_serial(World& world, std::size_t blocks, std::vector<EnergyPartial>& partial, bool record) {
  Particles& p = world.particles;
  {
    std::fill(p.fx.begin(), p.fx.end(), 0.0);
    std::fill(p.fy.begin(), p.fy.end(), 0.0);
    std::fill(p.tz.begin(), p.tz.end(), 0.0);
    // The buffer keeps its size between steps; only `count` entries are valid.
    ContactList& out = world.contacts.buffer();
    if (record) out.resize(out.capacity());
    CollideContext ctx = make_context(world, out);
    world.contacts.set_current(record);  // (a step asked for none has none: reading them throws)
    try {
      if (record)
        collide_blocks<kEnergy, kAllDisks, kAllFull, kSingleArcs, Share::Serial, true>(world, ctx, 0, blocks, partial.data());
      else
        collide_blocks<kEnergy, kAllDisks, kAllFull, kSingleArcs, Share::Serial, false>(world, ctx, 0, blocks, partial.data());
    } catch (...) {
      // A blow-up: keep the contacts of the blocks that finished (the entries past them are
      // uninitialised, ContactList) for whoever shows the state it stopped at (none when the
      // step was not recording: an empty list, not another step's).
      if (record) out.resize(ctx.count); else world.contacts.clear();
      throw;
    }
    if (record) out.resize(ctx.count);  // no reallocation: shrinking keeps the capacity
    if constexpr (kEnergy) store_energy(world, partial);
  }
}

// The gather (ovals whose split does not pay): each thread computes its run of pair blocks into
// contacts of its own without adding their forces, the records are copied into world.contacts in
// order, then each thread walks the whole list and adds each contact's forces, recomputed from its
// record with apply_contact's expressions, to its particles (the particle stages' blocks): every
// particle's forces in the list's order, so the serial result bit for bit. (On x86-64 without -march
// there is no fused multiply-add to contract one expression and not the other; -ffp-contract=off
// cost ovals 2-6 %.) Its cost is the gather's reading of every record by every thread: on disks
// (0.74x) and nobbies (1.05x) it does not pay.
template <bool kEnergy, bool kAllDisks, bool kAllFull, bool kSingleArcs>
void collide_gather(World& world, int threads, std::size_t blocks, std::vector<EnergyPartial>& partial,
                    AfterForces after, void* data) {
  Particles& p = world.particles;
  static thread_local std::vector<ThreadShare> scratch;
  if (scratch.size() < static_cast<std::size_t>(threads)) scratch.resize(static_cast<std::size_t>(threads));
  std::vector<ThreadShare>& shares = scratch;
  EnergyPartial* const partials = partial.data();
  const std::size_t n = p.count();
  const std::size_t particle_blocks = (n + kParticleBlock - 1) / kParticleBlock;
  std::vector<std::size_t> offset(static_cast<std::size_t>(threads) + 1, 0);
  int team_size = 1;
  const std::size_t capacity = world.contacts.buffer().capacity();
  world.contacts.set_current(true);  // (the gather's forces come from the records: always recorded)
#pragma omp parallel num_threads(threads)
  {
    const int team = omp_get_num_threads();
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    CollideContext ctx = thread_context(world, shares[t], team, capacity);
    const auto [b0, b1] = team_blocks(blocks, t, static_cast<std::size_t>(team));
    thread_blocks<kEnergy, kAllDisks, kAllFull, kSingleArcs, Share::Recorded, true>(world, ctx, shares[t], b0, b1, partials);
    // (the particles this thread integrates afterwards, integrate_share: the same team_blocks)
    const auto [pb0, pb1] = team_blocks(particle_blocks, t, static_cast<std::size_t>(team));
    const std::size_t k0 = std::min(n, kParticleBlock * pb0), k1 = std::min(n, kParticleBlock * pb1);
    std::fill(p.fx.begin() + static_cast<std::ptrdiff_t>(k0), p.fx.begin() + static_cast<std::ptrdiff_t>(k1), 0.0);
    std::fill(p.fy.begin() + static_cast<std::ptrdiff_t>(k0), p.fy.begin() + static_cast<std::ptrdiff_t>(k1), 0.0);
    std::fill(p.tz.begin() + static_cast<std::ptrdiff_t>(k0), p.tz.begin() + static_cast<std::ptrdiff_t>(k1), 0.0);
    copy_records(world, shares, offset, team, t, team_size, false, true);
#pragma omp barrier
    const double* __restrict px = p.x.data();
    const double* __restrict py = p.y.data();
    double* __restrict fx = p.fx.data();
    double* __restrict fy = p.fy.data();
    double* __restrict tz = p.tz.data();
    const double lx = world.cell.lx, ly = world.cell.ly;
    for (const Contact& c : world.contacts.buffer()) {
      const bool own_i = c.i >= k0 && c.i < k1, own_j = c.j >= k0 && c.j < k1;
      if (!own_i && !own_j) continue;
      // As apply_contact: the force on j by i and the lever arms from the contact point.
      const double nx = c.normal.x(), ny = c.normal.y();
      const double tx = -ny, ty = nx;
      const double f_x = c.fn * nx + c.ft * tx, f_y = c.fn * ny + c.ft * ty;
      const double ox = c.shift_x * lx, oy = c.shift_y * ly;
      if (own_j) {
        const double rjx = c.point.x() - (px[c.j] + ox), rjy = c.point.y() - (py[c.j] + oy);
        fx[c.j] += f_x;
        fy[c.j] += f_y;
        tz[c.j] += rjx * f_y - rjy * f_x;
      }
      if (own_i) {
        const double rix = c.point.x() - px[c.i], riy = c.point.y() - py[c.i];
        fx[c.i] -= f_x;
        fy[c.i] -= f_y;
        tz[c.i] -= rix * f_y - riy * f_x;
      }
    }
    // This thread's particles have every force (no other thread adds to them, and none reads
    // their positions): the next stage may start on them at once.
    if (after && !any_error(shares, team)) after(world, data, static_cast<int>(t), team);
  }
  // (the team shares the blocks and particles among the threads it has: any number does them all)
  rethrow_first_error(shares, team_size);
  if constexpr (kEnergy) store_energy(world, partial);
}

template <bool kEnergy, bool kAllDisks, bool kAllFull, bool kSingleArcs>
void collide_impl(World& world, AfterForces after, void* data, bool record) {
  Particles& p = world.particles;
  const std::size_t blocks = (world.pair_list.pairs.size() + kPairBlock - 1) / kPairBlock;
  static thread_local std::vector<EnergyPartial> partial;
  partial.assign(blocks, EnergyPartial{});
  // (a list being rebuilt by hand, PairList::valid false, has no split: serially, the same result)
  // (and a small world on one thread, as the particle stages: WorldParams::threads_from_particles)
  const int threads = world.pair_list.valid && p.count() >= 2 * kParticleBlock &&
                              p.count() >= world.params.threads_from_particles
                          ? std::min<int>(world.params.threads, static_cast<int>(blocks))
                          : 1;
  world.pair_list.split.used = 0;
  if (threads <= 1) {
    collide_serial<kEnergy, kAllDisks, kAllFull, kSingleArcs>(world, blocks, partial, record);
    if (after) after(world, data, 0, 1);
    return;
  }
  // Threads: thread u computes its run of pair blocks into contacts of its own (copied into
  // world.contacts in order: the serial list), writing their springs and energy, and adds the forces
  // of its own particles only. A particle's forces are summed in the list's order, as the serial step
  // sums them: first those of the earlier pairs that touch it (incoming[u], recomputed from the same
  // state: the same numbers), then those of its owner's share, after which no pair touches it. So any
  // number of threads gives the serial result bit for bit. With particles numbered in space
  // (packing `numbering: "spatial"`) few pairs are incoming; numbered at random, about 40 %.
  // (The gather, below, has every thread read every contact's record instead: 0.74x on 4096 disks.)
  const std::size_t n = p.count();
  PairList::ThreadSplit& split = world.pair_list.split;
  // (made for a team of `threads`; a runtime that gives fewer runs this step serially, below)
  const bool fresh = !(split.builds == world.pair_list.builds && split.pair_count == world.pair_list.pairs.size() &&
                       split.threads == threads && split.style == static_cast<int>(world.params.thread_split) &&
                       split.own_begin.size() == static_cast<std::size_t>(threads) + 1 &&
                       split.own_begin.back() == n);
  if (fresh) make_split(world.pair_list, n, threads, blocks, world.params.thread_split);
  if (!split.pays) {
    collide_serial<kEnergy, kAllDisks, kAllFull, kSingleArcs>(world, blocks, partial, record);
    if (after) after(world, data, 0, 1);
    return;
  }
  if (split.gather) {
    split.used = 2;
    collide_gather<kEnergy, kAllDisks, kAllFull, kSingleArcs>(world, threads, blocks, partial, after, data);
    return;
  }
  split.used = 1;
  // (thread_local: the calling thread's own scratch; the team reaches it through this reference.)
  static thread_local std::vector<ThreadShare> scratch;
  if (scratch.size() < static_cast<std::size_t>(threads)) scratch.resize(static_cast<std::size_t>(threads));
  std::vector<ThreadShare>& shares = scratch;
  EnergyPartial* const partials = partial.data();
  std::vector<std::size_t> offset(static_cast<std::size_t>(threads) + 1, 0);
  int team_size = 1;
  ContactList& out = world.contacts.buffer();
  const std::size_t capacity = out.capacity();
  if (record) out.resize(capacity);  // (thread 0's room; no reallocation, no zeroing)
  world.contacts.set_current(record);  // (copy_records writes them, if asked)
#pragma omp parallel num_threads(threads)
  {
    const int team = omp_get_num_threads();
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    if (team == threads) {  // (an OpenMP runtime may give fewer: then the serial order below)
      const std::uint32_t lo = split.own_begin[t], hi = split.own_begin[t + 1];
      std::fill(p.fx.begin() + lo, p.fx.begin() + hi, 0.0);
      std::fill(p.fy.begin() + lo, p.fy.begin() + hi, 0.0);
      std::fill(p.tz.begin() + lo, p.tz.begin() + hi, 0.0);
      // (thread 0 writes its contacts in place: the others' follow them, copied)
      CollideContext ctx = t == 0 ? make_context(world, out) : thread_context(world, shares[t], team, capacity);
      if (t == 0) {
        shares[0].error = nullptr;
        shares[0].error_block = SIZE_MAX;
      }
      ctx.own_begin = lo;
      ctx.own_count = hi - lo;
      const std::vector<std::uint32_t>& in = split.incoming[t];
      collide_pairs<kEnergy, kAllDisks, kAllFull, kSingleArcs, Share::Incoming, false>(world, ctx, 0, in.size(), in.data());
      // No barrier: the pairs a later thread reads as incoming keep their old springs in place
      // while their owner writes the new ones aside (CollideContext::deferred), committed below
      // once every thread is past its share. (Thread 0 had waited for thread 1's incoming pairs:
      // 10 us a step, 4096 disks numbered in space.)
      const std::vector<std::uint32_t>& defer = split.deferred[t];
      if (shares[t].deferred.size() < defer.size()) shares[t].deferred.resize(defer.size());
      ctx.defer = defer.data();
      ctx.defer_count = defer.size();
      ctx.defer_done = 0;
      ctx.deferred = shares[t].deferred.data();
      if (record)
        thread_blocks<kEnergy, kAllDisks, kAllFull, kSingleArcs, Share::Owned, true>(
          world, ctx, shares[t], (split.first_pair[t] + kPairBlock - 1) / kPairBlock,
          (split.first_pair[t + 1] + kPairBlock - 1) / kPairBlock, partials);
      else
        thread_blocks<kEnergy, kAllDisks, kAllFull, kSingleArcs, Share::Owned, false>(
          world, ctx, shares[t], (split.first_pair[t] + kPairBlock - 1) / kPairBlock,
          (split.first_pair[t + 1] + kPairBlock - 1) / kPairBlock, partials);
      copy_records(world, shares, offset, team, t, team_size, true, record);
      // (every thread is past its share: no one reads the old springs any more)
      NeighborPair* const pairs = world.pair_list.pairs.data();
      for (std::size_t k = 0; k < ctx.defer_done; ++k) pairs[defer[k]] = shares[t].deferred[k];
      // Every force is added (copy_records began with a barrier); positions may change now, as the
      // copying reads none.
      if (after && !any_error(shares, team)) after(world, data, static_cast<int>(t), team);
    }
  }
  if (team_size != threads) {  // the runtime gave fewer threads than the split (nothing ran): serially
    split.used = 0;
    collide_serial<kEnergy, kAllDisks, kAllFull, kSingleArcs>(world, blocks, partial, record);
    if (after) after(world, data, 0, 1);
    return;
  }
  if (!record && any_error(shares, team_size)) world.contacts.clear();  // (as collide_serial: none, not another step's)
  rethrow_first_error(shares, team_size);
  if constexpr (kEnergy) store_energy(world, partial);
}

}  // namespace

void collide(World& world) { collide_then(world, nullptr, nullptr, true); }

void collide_then(World& world, AfterForces after, void* data, bool record) {
  update_circle_pairs(world);  // (nobbies: the circle pairs that can touch; inactive for other worlds)
  // The flags of the last pair-list build hold while it is valid (adding or
  // removing particles invalidates it).
  const PairList& list = world.pair_list;
  const bool known = list.valid && list.x_built.size() == world.particles.count();
  const bool all_disks = known && list.all_disks, all_full = known && list.all_full;
  const bool single_arcs = known && list.all_single_arc;
  // Every shape records only on request (`record`: the loading's servo every fifth step, the energy
  // checks, the last step of a stage). Shaped particles had recorded at every step because the two
  // copies of their pair loop (kRecord) run in turn cost more than the records (1024 ovals 1.14x;
  // docs/benchmarks.md, "Shaped particles record every step"); since the ovals' hint took most of
  // their data-dependent branches, records every fifth step make the dense 1024-oval step 0.86 of
  // records at every step, and the nobbies' 0.955 (docs/benchmarks.md, first section).
  const bool e = world.energy.enabled;
  if (all_disks) {
    if (e) collide_impl<true, true, true, false>(world, after, data, record); else collide_impl<false, true, true, false>(world, after, data, record);
  } else if (all_full) {
    if (e) collide_impl<true, false, true, false>(world, after, data, record); else collide_impl<false, false, true, false>(world, after, data, record);
  } else if (single_arcs) {
    if (e) collide_impl<true, false, false, true>(world, after, data, record); else collide_impl<false, false, false, true>(world, after, data, record);
  } else {
    if (e) collide_impl<true, false, false, false>(world, after, data, record); else collide_impl<false, false, false, false>(world, after, data, record);
  }
}

}  // namespace granbend
