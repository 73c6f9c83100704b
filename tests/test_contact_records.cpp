// Contact records on request (World::contacts_wanted, ContactRecords): a step that is not asked
// for them writes none, which changes no bit of the state; reading the records of such a step
// throws instead of giving another step's contacts; the loops that skip them (advance for the
// periodic cell, advance_flexible and the probes for open space) leave current records behind.
#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>

#include "engine/flexible_boundary.hpp"
#include "engine/packing.hpp"
#include "engine/relax.hpp"
#include "engine/stress.hpp"
#include "engine/world.hpp"

using namespace granbend;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// jammed: relaxed to a force ratio of 1e-3 (contacts across every edge of the cell), else a quick,
// loosely jammed one (fewer contacts, still sliding and opening under a deforming cell).
World small_packing(ShapeKind kind, bool jammed = false) {
  PackingParams pp;
  pp.count = 200;
  pp.shape.kind = kind;
  pp.seed = 3;
  if (jammed) {
    pp.relax.force_ratio = 1e-3;
  } else {
    pp.compression_rate = 2e-2;
    pp.relax.max_steps = 2000;
  }
  return make_isotropic_packing(pp, WorldParams{});
}

// The state's bits: positions, velocities, forces and springs.
::testing::AssertionResult same_state(const World& a, const World& b) {
  const Particles &p = a.particles, &q = b.particles;
  for (const auto& [u, v] : {std::pair{&p.x, &q.x}, {&p.y, &q.y}, {&p.theta, &q.theta}, {&p.vx, &q.vx},
                             {&p.vy, &q.vy}, {&p.w, &q.w}, {&p.fx, &q.fx}, {&p.fy, &q.fy}, {&p.tz, &q.tz}})
    for (std::size_t k = 0; k < u->size(); ++k)
      if (!same_bits((*u)[k], (*v)[k])) return ::testing::AssertionFailure() << "particle " << k << " differs";
  if (a.pair_list.pairs.size() != b.pair_list.pairs.size()) return ::testing::AssertionFailure() << "pair counts differ";
  for (std::size_t k = 0; k < a.pair_list.pairs.size(); ++k)
    for (int s = 0; s < a.pair_list.pairs[k].slot_count; ++s)
      if (!same_bits(a.pair_list.pairs[k].slots[s].tangential_spring, b.pair_list.pairs[k].slots[s].tangential_spring))
        return ::testing::AssertionFailure() << "spring of pair " << k << " differs";
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST(ContactRecords, AStepNotAskedForThemWritesNoneAndReadingThemThrows) {
  World w = small_packing(ShapeKind::Circle, true);
  w.energy.enabled = false;  // (its start and checks would ask for records)
  w.contacts_wanted = false;
  step(w);
  EXPECT_FALSE(w.contacts.current());
  EXPECT_THROW((void)w.contacts.size(), std::logic_error);
  EXPECT_THROW((void)cell_stress(w), std::logic_error);
  w.contacts_wanted = true;
  step(w);
  ASSERT_TRUE(w.contacts.current());
  EXPECT_GT(w.contacts.size(), 200u);
  EXPECT_LT(cell_stress(w)(1, 1), 0.0);  // compressive: the records are there
}

TEST(ContactRecords, ThreadsNotAskedForThemWriteNone) {
  // The threads' split (collide.cpp, Owners) and the gather, which always records (its forces come
  // from the records).
  PackingParams pp;
  pp.count = 1100;  // (threads need two particle blocks of 512)
  pp.shape.kind = ShapeKind::Circle;  // (shaped particles record every step: below)
  pp.seed = 3;
  pp.compression_rate = 2e-2;
  pp.relax.max_steps = 1000;
  const World start = make_isotropic_packing(pp, WorldParams{});
  for (auto split : {WorldParams::ThreadSplit::Owners, WorldParams::ThreadSplit::Gather}) {
    World w = start;
    w.params.threads = 2;
    w.params.threads_from_particles = 0;
    w.params.thread_split = split;
    w.energy.enabled = false;
    w.contacts_wanted = false;
    step(w);
    ASSERT_EQ(w.pair_list.split.used, split == WorldParams::ThreadSplit::Owners ? 1 : 2);
    if (split == WorldParams::ThreadSplit::Owners) {
      EXPECT_THROW((void)w.contacts.size(), std::logic_error);
    } else {
      EXPECT_GT(w.contacts.size(), 50u);
    }
    w.contacts_wanted = true;
    step(w);
    EXPECT_GT(w.contacts.size(), 50u);
  }
}

TEST(ContactRecords, SkippingThemChangesNoBitAndTheLastStepHasThem) {
  for (ShapeKind kind : {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby}) {
    const World start = small_packing(kind);
    World every = start, last = start;
    for (World* w : {&every, &last}) {
      w->energy.enabled = true;
      w->cell.lx_rate = -1e-4 * w->cell.lx;
    }
    run(every, 300);
    last.contacts_wanted = false;
    run(last, 299);
    last.contacts_wanted = true;
    run(last, 1);
    EXPECT_TRUE(same_state(every, last)) << "shape " << static_cast<int>(kind);
    ASSERT_EQ(every.contacts.size(), last.contacts.size());
    for (std::size_t c = 0; c < every.contacts.size(); ++c)
      ASSERT_TRUE(every.contacts[c].i == last.contacts[c].i && same_bits(every.contacts[c].fn, last.contacts[c].fn) &&
                  same_bits(every.contacts[c].ft, last.contacts[c].ft))
          << "contact " << c;
    const EnergyAccumulators &e = every.energy, &f = last.energy;
    EXPECT_TRUE(same_bits(e.friction, f.friction) && same_bits(e.kinetic, f.kinetic) && same_bits(e.opened, f.opened));
  }
}

TEST(ContactRecords, ServoedAdvanceReadsOnlyRecordedSteps) {
  // advance() asks for records at the servo's steps and its last one: the servo's stress and the
  // caller's checks read current records (a missed one would throw), and the state is that of a
  // run that recorded every step.
  const World start = small_packing(ShapeKind::Circle);  // (disks: the ones that skip records)
  CellControl a{stress_axis(-2e-3, 1e-3), stress_axis(-2e-3, 1e-3)}, b = a;
  World every = start, skipping = start;
  for (std::uint64_t s = 0; s < 203; ++s) {  // advance's own schedule, one step at a time, every step recorded
    if (every.step_count % kCellControlInterval == 0)
      apply_cell_control(every, a, cell_stress(every), static_cast<double>(kCellControlInterval));
    step(every);
  }
  advance(skipping, 203, &b);
  EXPECT_TRUE(skipping.contacts.current());
  EXPECT_TRUE(same_state(every, skipping));
  EXPECT_TRUE(same_bits(every.cell.lx, skipping.cell.lx) && same_bits(every.cell.ly_rate, skipping.cell.ly_rate));
  EXPECT_TRUE(skipping.contacts_wanted);  // restored
}

TEST(ContactRecords, FlexibleRunsRecordTheirLastStepAndTheRingsRefreshes) {
  World w = small_packing(ShapeKind::Circle, true);
  World ref = w;
  FlexibleBoundary b = convert_to_flexible(w, 1e-3);
  FlexibleBoundary c = convert_to_flexible(ref, 1e-3);
  b.eps_rate = c.eps_rate = -1e-4;
  const std::uint64_t builds = w.pair_list.builds;
  advance_flexible(w, b, 3000);  // enough steps for rebuilds, so the ring is refreshed from recorded steps
  for (int s = 0; s < 3000; ++s) step_flexible(ref, c);
  EXPECT_GT(w.pair_list.builds, builds);
  EXPECT_TRUE(w.contacts.current());
  EXPECT_TRUE(same_state(w, ref));
  EXPECT_EQ(b.chain, c.chain);
}

TEST(ContactRecords, EveryShapeRecordsOnRequest) {
  // Every shape skips the records of a step not asked for them (collide.cpp), and writes them when
  // asked, the same as at every step.
  for (ShapeKind kind : {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby}) {
    World w = small_packing(kind, true);
    w.energy.enabled = false;
    w.contacts_wanted = false;
    step(w);
    step(w);
    EXPECT_FALSE(w.contacts.current()) << "shape " << static_cast<int>(kind);
    w.contacts_wanted = true;
    step(w);
    EXPECT_TRUE(w.contacts.current()) << "shape " << static_cast<int>(kind);
    EXPECT_GT(w.contacts.size(), 200u);  // (a jammed packing of 200)
  }
}
