// collide's fast paths (a world of disks only, a world of full circles only, a
// world of circles with one arc each: pair_list.all_disks / all_full /
// all_single_arc) skip tests whose outcome they know, and update_geometry copies
// the centres of a world of disks; they must give
// bit for bit the state of the general path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <vector>

#include "engine/circle_pairs.hpp"
#include "engine/random.hpp"
#include "engine/world.hpp"

using namespace granbend;

namespace {
// A gas of one shape in a periodic cell that shrinks, so that contacts form,
// slide, open and the pair list is rebuilt.
// With `other`, every second particle is of that shape.
World compressed_gas(ShapeKind kind, std::uint64_t seed, std::optional<ShapeKind> other = std::nullopt) {
  World w;
  w.params.law.mu = 0.5;
  w.params.damping = DampingStyle::CundallLocal;
  w.cell.periodic = true;
  w.cell.lx = w.cell.ly = 16.0;
  w.cell.lx_rate = w.cell.ly_rate = -1.2e-2;  // to about 0.8 solid fraction
  ShapeSpec spec;
  spec.kind = kind;
  const int shape = add_shape(w, spec);
  int second = shape;
  if (other) {
    ShapeSpec other_spec;
    other_spec.kind = *other;
    second = add_shape(w, other_spec);
  }
  Random rng(seed);
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 10; ++c) {
      const std::uint32_t k = add_particle(w, (r + c) % 2 ? second : shape, rng.uniform(0.7, 1.3),
                                           {1.6 * c + 0.8, 1.6 * r + 0.8}, rng.uniform(0, 2 * kPi));
      w.particles.vx[k] = rng.uniform(-1e-2, 1e-2);
      w.particles.vy[k] = rng.uniform(-1e-2, 1e-2);
      w.particles.w[k] = rng.uniform(-1e-2, 1e-2);
    }
  update_time_step(w);
  return w;
}

// step(), with the fast-path flags of the pair list cleared before collide.
void general_step(World& w) {
  update_pairs(w);
  w.pair_list.all_disks = w.pair_list.all_full = w.pair_list.all_single_arc = false;
  update_geometry(w);
  collide(w);
  integrate(w);
  ++w.step_count;
  w.time += w.dt;
  check_state(w);
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_fast_equals_general(ShapeKind kind, bool expect_disks, bool expect_full, bool expect_single_arc,
                                std::optional<ShapeKind> other = std::nullopt, double dashpot_ratio = 0.0,
                                WorldParams::PairLanes lanes = WorldParams::PairLanes::Auto,
                                double circle_pair_skin = WorldParams{}.circle_pair_skin) {
  World fast = compressed_gas(kind, 5, other);
  fast.params.law.normal_damping_ratio = fast.params.law.tangential_damping_ratio = dashpot_ratio;
  fast.params.pair_lanes = lanes;
  fast.params.circle_pair_skin = circle_pair_skin;
  World general = fast;
  std::size_t contacts = 0;
  for (int k = 0; k < 8000; ++k) {
    if (k == 6500)  // hold the cell: the assembly relaxes under the load it has
      for (World* w : {&fast, &general}) w->cell.lx_rate = w->cell.ly_rate = 0.0;
    step(fast);
    general_step(general);
    contacts += fast.contacts.size();
  }
  ASSERT_GT(contacts, 20000u);           // the gas was compressed into contact
  ASSERT_GT(fast.pair_list.builds, 2u);  // and the pair list rebuilt
  EXPECT_EQ(fast.pair_list.all_disks, expect_disks);
  EXPECT_EQ(fast.pair_list.all_full, expect_full);
  EXPECT_EQ(fast.pair_list.all_single_arc, expect_single_arc);
  // (the ovals' pairs apart skip their search, separation.hpp: the same bits as the general path's)
  EXPECT_EQ(fast.pair_list.separation_certificates, expect_single_arc);
  // (nobbies' circle pairs: made again between pair-list builds, by their own criterion)
  if (expect_full && !expect_disks && circle_pair_skin > 0.0) {
    EXPECT_GT(fast.pair_list.circle_pairs.builds, 2 * fast.pair_list.builds);
  } else {
    EXPECT_EQ(fast.pair_list.circle_pairs.builds, 0u);
  }
  if (expect_disks)  // (update_geometry copies the centres: disk i owns circle i)
    for (std::size_t i = 0; i < fast.particles.count(); ++i) EXPECT_EQ(fast.particles.circle_begin[i], i);
  EXPECT_TRUE(same_bits(fast.circles.wx, general.circles.wx));
  EXPECT_TRUE(same_bits(fast.circles.wy, general.circles.wy));
  const Particles& a = fast.particles;
  const Particles& b = general.particles;
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.y, b.y));
  EXPECT_TRUE(same_bits(a.theta, b.theta));
  EXPECT_TRUE(same_bits(a.vx, b.vx));
  EXPECT_TRUE(same_bits(a.vy, b.vy));
  EXPECT_TRUE(same_bits(a.w, b.w));
  EXPECT_TRUE(same_bits(a.fx, b.fx));
  EXPECT_TRUE(same_bits(a.tz, b.tz));
  ASSERT_EQ(fast.contacts.size(), general.contacts.size());
  for (std::size_t c = 0; c < fast.contacts.size(); ++c) {
    EXPECT_EQ(fast.contacts[c].i, general.contacts[c].i);
    EXPECT_EQ(fast.contacts[c].j, general.contacts[c].j);
    EXPECT_EQ(std::memcmp(&fast.contacts[c].fn, &general.contacts[c].fn, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&fast.contacts[c].ft, &general.contacts[c].ft, sizeof(double)), 0);
    // (the whole record: the disks' paired loop writes its own, collide_disk_pairs_paired)
    const Contact& f = fast.contacts[c];
    const Contact& g = general.contacts[c];
    const double fv[] = {f.point.x(), f.point.y(), f.normal.x(), f.normal.y(), f.branch.x(), f.branch.y(), f.overlap};
    const double gv[] = {g.point.x(), g.point.y(), g.normal.x(), g.normal.y(), g.branch.x(), g.branch.y(), g.overlap};
    EXPECT_EQ(std::memcmp(fv, gv, sizeof fv), 0) << "contact " << c;
    EXPECT_EQ(f.sliding, g.sliding);
    EXPECT_EQ(f.shift_x, g.shift_x);
    EXPECT_EQ(f.shift_y, g.shift_y);
    EXPECT_EQ(f.group_i, g.group_i);
    EXPECT_EQ(f.group_j, g.group_j);
  }
  EXPECT_EQ(std::memcmp(&fast.energy.friction, &general.energy.friction, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&fast.energy.body_damping, &general.energy.body_damping, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&fast.energy.contact_damping, &general.energy.contact_damping, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&fast.energy.opened, &general.energy.opened, sizeof(double)), 0);
  EXPECT_TRUE(fast.energy.enabled);
  if (dashpot_ratio > 0.0) EXPECT_GT(fast.energy.contact_damping, 0.0);
}
}  // namespace

// Disks two pairs at a time (SSE2) and four (AVX2, where the processor has it; else two again).
TEST(CollideFastPaths, DisksOnlyGiveTheGeneralPathsBits) {
  for (auto lanes : {WorldParams::PairLanes::Two, WorldParams::PairLanes::Four})
    expect_fast_equals_general(ShapeKind::Circle, true, true, false, std::nullopt, 0.0, lanes);
}

// The dashpots' terms (the packed loops' kDamped).
TEST(CollideFastPaths, DisksWithContactDashpotsGiveTheGeneralPathsBits) {
  for (auto lanes : {WorldParams::PairLanes::Two, WorldParams::PairLanes::Four})
    expect_fast_equals_general(ShapeKind::Circle, true, true, false, std::nullopt, 0.3, lanes);
}

// Nobbies: with their circle pairs (engine/circle_pairs.hpp; made again more often than the pair
// list, so their own criterion was tested) and without (circle_pair_skin 0: the prefilter's search).
TEST(CollideFastPaths, FullCirclesOnlyGiveTheGeneralPathsBits) {
  expect_fast_equals_general(ShapeKind::Nobby, false, true, false);
  expect_fast_equals_general(ShapeKind::Nobby, false, true, false, std::nullopt, 0.0, WorldParams::PairLanes::Auto, 0.0);
}

// Disks among nobbies: bodies of one circle and of six, so that the full-circle prefilter runs
// both its pairs of circles and its odd one.
TEST(CollideFastPaths, FullCirclesOfMixedShapesGiveTheGeneralPathsBits) {
  expect_fast_equals_general(ShapeKind::Nobby, false, true, false, ShapeKind::Circle);
  expect_fast_equals_general(ShapeKind::Nobby, false, true, false, ShapeKind::Circle, 0.0, WorldParams::PairLanes::Auto, 0.0);
}

// The nobbies' circle pairs are made again before two circles can have closed their skin: two
// nobbies approaching satellite to satellite from 1.5 skins apart (each particle's displacement
// counts for both, and the skin is added to the masks' reach), and one spinning in place beside
// another until a satellite swings into it (rotation counts). Against the search at every step
// (circle_pair_skin 0): the same bits, and the contact made.
TEST(CollideFastPaths, NobbyCirclePairsFollowAnApproachAndASpin) {
  for (const bool spin : {false, true}) {
    World w;
    w.cell.periodic = false;
    w.params.damping = DampingStyle::None;
    ShapeSpec spec;
    spec.kind = ShapeKind::Nobby;
    const int shape = add_shape(w, spec);
    add_particle(w, shape, 1.0, Vec2::Zero(), 0.0);
    // (shape.cpp's layout: circle 1 the satellite at angle 0)
    const double reach = w.circles.bx[1] + w.circles.radius[1];
    const double skin = w.params.circle_pair_skin;
    // Spinning: A turned half a satellite's spacing away, so that its nearest satellites clear B's
    // by far more than the skin until the spin brings one round (the satellites' tips overlap
    // 0.02 reach when aligned); else tip to tip, 1.5 skins apart.
    const double gap = spin ? -0.02 * reach : 1.5 * skin;
    add_particle(w, shape, 1.0, {2.0 * reach + gap, 0.0}, kPi);
    if (spin) {
      w.particles.theta[0] = kPi / 5.0;
      w.particles.w[0] = 0.02;
    } else {
      w.particles.vx[0] = 1e-3;
      w.particles.vx[1] = -1e-3;
    }
    update_time_step(w);
    World search = w;
    search.params.circle_pair_skin = 0.0;
    std::size_t contacts = 0;
    for (int k = 0; k < 3000; ++k) {
      step(w);
      step(search);
      if (k == 0) {
        ASSERT_EQ(w.contacts.size(), 0u) << (spin ? "spin" : "approach");
      }
      contacts += search.contacts.size();
    }
    ASSERT_GT(contacts, 0u) << (spin ? "spin" : "approach");  // the satellites met
    EXPECT_GT(w.pair_list.circle_pairs.builds, 1u);
    EXPECT_EQ(search.pair_list.circle_pairs.builds, 0u);
    for (const auto& [a, b] : {std::pair{&w.particles.x, &search.particles.x}, {&w.particles.vx, &search.particles.vx},
                               {&w.particles.w, &search.particles.w}, {&w.particles.theta, &search.particles.theta}})
      EXPECT_TRUE(same_bits(*a, *b)) << (spin ? "spin" : "approach");
  }
}

// The masks' check (engine/circle_pairs.hpp): a particle's bound is |u_x| + |u_y| + lever |dtheta|
// since the masks were made, the blocks' largest is the largest of all, and a non-finite value
// anywhere makes the verdict NaN (the masks are made again) instead of being passed over.
TEST(CollideFastPaths, CirclePairMotionIsEachParticlesBound) {
  const double blocks[] = {0.1, 0.3, 0.2};
  EXPECT_EQ(circle_pair_motion_of_blocks(blocks, 3), 0.3);
  const double with_nan[] = {0.1, std::numeric_limits<double>::quiet_NaN(), 0.2};
  EXPECT_TRUE(std::isnan(circle_pair_motion_of_blocks(with_nan, 3)));
  World w;
  w.cell.periodic = false;
  ShapeSpec spec;
  spec.kind = ShapeKind::Nobby;
  const int shape = add_shape(w, spec);
  for (int k = 0; k < 6; ++k) add_particle(w, shape, 1.0, {3.0 * k, 0.5 * k}, 0.1 * k);
  update_time_step(w);
  step(w);  // (the pair list and the masks are made)
  ASSERT_TRUE(circle_pair_masks_current(w));
  EXPECT_EQ(circle_pair_motion(w, 0, 6), 0.0);
  const double lever = w.pair_list.circle_pairs.lever[4];
  EXPECT_GT(lever, 0.3);
  w.particles.x[4] += 1e-3;
  w.particles.y[4] -= 2e-3;
  w.particles.theta[4] += 4e-3;
  w.particles.x[1] += 1e-4;
  EXPECT_NEAR(circle_pair_motion(w, 0, 6), 3e-3 + lever * 4e-3, 1e-15);
  EXPECT_NEAR(circle_pair_motion(w, 0, 4), 1e-4, 1e-15);  // (a range: particles 0-3)
  w.particles.y[5] = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isnan(circle_pair_motion(w, 0, 6)));
}

// Ovals: their persisting contacts four at a time (AVX2, where the processor has it) and one by one.
TEST(CollideFastPaths, SingleArcsGiveTheGeneralPathsBits) {
  for (auto lanes : {WorldParams::PairLanes::Two, WorldParams::PairLanes::Four})
    expect_fast_equals_general(ShapeKind::Oval, false, false, true, std::nullopt, 0.0, lanes);
}

TEST(CollideFastPaths, SingleArcsWithContactDashpotsGiveTheGeneralPathsBits) {
  for (auto lanes : {WorldParams::PairLanes::Two, WorldParams::PairLanes::Four})
    expect_fast_equals_general(ShapeKind::Oval, false, false, true, std::nullopt, 0.3, lanes);
}

// The ovals' hint (last step's two circles, collide.cpp) is taken only well inside both arcs. Two
// ovals touching at the junction of A's end and side arcs: the arc test's slack accepts both of A's
// circles against B's end, the search keeps one of the two touches; a hint naming the other must
// not be taken.
TEST(CollideFastPaths, OvalHintAtAnArcJunctionIsNotTaken) {
  World w;
  w.cell.periodic = false;
  ShapeSpec spec;
  spec.kind = ShapeKind::Oval;
  const int shape = find_or_add_shape(w, spec);
  const ShapeTemplate& t = w.shapes[static_cast<std::size_t>(shape)];
  // (shape.cpp's layout: circle 0 the right end, 1 the top side, 2 the left end)
  const Vec2 end_center = t.circles[0].center, side_center = t.circles[1].center;
  const double r1 = t.circles[0].radius, a = end_center.x() + r1;
  const double phi = std::atan2(-side_center.y(), end_center.x());  // the junction's normal
  const Vec2 n{std::cos(phi), std::sin(phi)};
  const Vec2 junction = end_center + r1 * n;
  const double overlap = 1e-4;
  add_particle(w, shape, 1.0, Vec2::Zero(), 0.0);
  add_particle(w, shape, 1.0, junction + (a - overlap) * n, phi);  // its left end faces A's junction
  update_time_step(w);
  update_pairs(w);
  ASSERT_TRUE(w.pair_list.single_arc_hints);
  update_geometry(w);
  collide(w);
  ASSERT_EQ(w.contacts.size(), 1u);
  ASSERT_EQ(w.pair_list.pairs.size(), 1u);
  const ContactSlot found = w.pair_list.pairs[0].slots[0];
  ASSERT_EQ(found.circle_j, 2);
  ASSERT_TRUE(found.circle_i == 0 || found.circle_i == 1);
  // (four at a time where the processor has AVX2, and one by one)
  for (auto lanes : {WorldParams::PairLanes::Two, WorldParams::PairLanes::Four})
  for (std::uint8_t hint : {std::uint8_t{0}, std::uint8_t{1}, kNoCircleHint}) {
    World hinted = w, plain = w;
    hinted.params.pair_lanes = plain.params.pair_lanes = lanes;
    hinted.pair_list.pairs[0].slots[0].circle_i = hint;
    plain.pair_list.pairs[0].slots[0].circle_i = kNoCircleHint;
    for (World* x : {&hinted, &plain}) {
      x->particles.fx.assign(x->particles.count(), 0.0);
      x->particles.fy.assign(x->particles.count(), 0.0);
      x->particles.tz.assign(x->particles.count(), 0.0);
      collide(*x);
    }
    ASSERT_EQ(hinted.contacts.size(), 1u);
    const Contact& h = hinted.contacts[0];
    const Contact& g = plain.contacts[0];
    const double hv[] = {h.point.x(), h.point.y(), h.normal.x(), h.normal.y(), h.overlap, h.fn, h.ft};
    const double gv[] = {g.point.x(), g.point.y(), g.normal.x(), g.normal.y(), g.overlap, g.fn, g.ft};
    EXPECT_EQ(std::memcmp(hv, gv, sizeof hv), 0) << "hint " << int{hint};
    EXPECT_TRUE(same_bits(hinted.particles.tz, plain.particles.tz)) << "hint " << int{hint};
    EXPECT_EQ(hinted.pair_list.pairs[0].slots[0].circle_i, found.circle_i);
  }
}

// A slot whose history groups are not its circles' (stale: an oval's circles are all in group 0)
// is no hint: the contact starts again with a new spring, as the search gives it, on both widths,
// and whether the lanes compare the slot's groups with 0 (one_history_group) or with the circles'.
TEST(CollideFastPaths, OvalSlotOfAnotherHistoryGroupStartsAgain) {
  World w;
  w.cell.periodic = false;
  w.params.damping = DampingStyle::None;
  ShapeSpec spec;
  spec.kind = ShapeKind::Oval;
  const int shape = find_or_add_shape(w, spec);
  const ShapeTemplate& t = w.shapes[static_cast<std::size_t>(shape)];
  // (shape.cpp's layout: circle 1 the top side) B on A's top, side to side, B sliding to the right
  const double top = t.circles[1].center.y() + t.circles[1].radius;
  add_particle(w, shape, 1.0, Vec2::Zero(), 0.0);
  add_particle(w, shape, 1.0, {0.01, 2.0 * top - 3e-4}, 0.0);
  w.particles.vx[1] = 1e-5;
  update_time_step(w);
  update_pairs(w);
  ASSERT_TRUE(w.pair_list.single_arc_hints);
  ASSERT_TRUE(w.pair_list.one_history_group);
  update_geometry(w);
  collide(w);
  ASSERT_EQ(w.contacts.size(), 1u);
  ASSERT_EQ(w.pair_list.pairs[0].slot_count, 1);
  ASSERT_NE(w.pair_list.pairs[0].slots[0].circle_i, kNoCircleHint);
  const auto evaluate = [](World x) {
    x.particles.fx.assign(x.particles.count(), 0.0);
    x.particles.fy.assign(x.particles.count(), 0.0);
    x.particles.tz.assign(x.particles.count(), 0.0);
    collide(x);
    return x;
  };
  World carried = w, fresh = w;
  carried.pair_list.pairs[0].slots[0].tangential_spring = 2e-5;  // (below mu fn, about 1e-4: no slip)
  fresh.pair_list.pairs[0].slot_count = 0;
  const World c = evaluate(carried), f = evaluate(fresh);
  ASSERT_EQ(c.contacts.size(), 1u);
  ASSERT_EQ(f.contacts.size(), 1u);
  ASSERT_GT(c.contacts[0].ft * f.contacts[0].ft, -1.0);  // (finite)
  ASSERT_NE(c.contacts[0].ft, f.contacts[0].ft);  // the test can tell a carried spring from a new one
  for (auto lanes : {WorldParams::PairLanes::Two, WorldParams::PairLanes::Four})
    for (const bool one_group : {true, false}) {
      World stale = carried;
      stale.params.pair_lanes = lanes;
      stale.pair_list.one_history_group = one_group;
      stale.pair_list.pairs[0].slots[0].group_i = 1;
      const World s = evaluate(stale);
      ASSERT_EQ(s.contacts.size(), 1u);
      const double sv[] = {s.contacts[0].fn, s.contacts[0].ft, s.pair_list.pairs[0].slots[0].tangential_spring};
      const double fv[] = {f.contacts[0].fn, f.contacts[0].ft, f.pair_list.pairs[0].slots[0].tangential_spring};
      EXPECT_EQ(std::memcmp(sv, fv, sizeof sv), 0) << "one_group " << one_group << " lanes " << static_cast<int>(lanes);
      EXPECT_EQ(s.pair_list.pairs[0].slots[0].group_i, 0);
      EXPECT_TRUE(same_bits(s.particles.tz, f.particles.tz));
    }
  // (a nobby's circles are groups of their own)
  World nobbies = compressed_gas(ShapeKind::Nobby, 3);
  update_pairs(nobbies);
  EXPECT_FALSE(nobbies.pair_list.one_history_group);
}

// The pair list's rebuild test takes the largest squared displacement since the build (four running
// maxima, pair_displacement2): the same number as one pass over every particle of the range, wherever
// the largest sits (each of the four lanes, the tail) and in a deforming cell.
TEST(PairList, LargestDisplacementIsTheLargestOfEveryParticle) {
  World w = compressed_gas(ShapeKind::Circle, 7);
  rebuild_pairs(w);
  w.cell.lx *= 1.001;  // (the build's positions are mapped affinely to the cell of now)
  w.cell.ly *= 0.999;
  Random rng(11);
  Particles& p = w.particles;
  const std::size_t n = p.count();
  for (std::size_t i = 0; i < n; ++i) {
    p.x[i] += rng.uniform(-1e-3, 1e-3);
    p.y[i] += rng.uniform(-1e-3, 1e-3);
  }
  const auto one_pass = [&](std::size_t first, std::size_t last) {
    const double ax = w.cell.lx / w.pair_list.lx_built, ay = w.cell.ly / w.pair_list.ly_built;
    double m = 0.0;
    for (std::size_t i = first; i < last; ++i) {
      const double dx = p.x[i] - w.pair_list.x_built[i] * ax, dy = p.y[i] - w.pair_list.y_built[i] * ay;
      m = std::max(m, dx * dx + dy * dy);
    }
    return m;
  };
  for (std::size_t far = 0; far < 11; ++far) {  // the far particle at each position of [3, 14)
    const double keep = p.x[3 + far];
    p.x[3 + far] += 0.05;
    for (std::size_t last : {std::size_t{14}, std::size_t{17}, n}) {
      const double got = pair_displacement2(w, 3, last), want = one_pass(3, last);
      EXPECT_EQ(std::memcmp(&got, &want, sizeof got), 0) << "far " << far << ", last " << last;
      EXPECT_EQ(want, one_pass(3 + far, 4 + far));  // (the far one is the largest: it sits where asked)
    }
    p.x[3 + far] = keep;
  }
  EXPECT_EQ(pair_displacement2(w, 5, 5), 0.0);  // (an empty range)
}
