// Threads within one assembly (WorldParams::threads): the step is bit for bit the same on any
// number of threads, for every shape, with the energy bookkeeping on and the cell deforming
// (collide.cpp adds each thread's force records in the serial order; the energy sums go over
// fixed blocks). Speed is measured in bench/ (docs/benchmarks.md), not here.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <vector>

#include "engine/packing.hpp"
#include "engine/world.hpp"

using namespace granbend;

namespace {

// Equal bits, not merely equal values (0.0 and -0.0, or two NaNs, would compare wrongly).
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

::testing::AssertionResult same_columns(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << what << ": sizes differ";
  for (std::size_t k = 0; k < a.size(); ++k)
    if (!same_bits(a[k], b[k])) return ::testing::AssertionFailure() << what << "[" << k << "]: " << a[k] << " vs " << b[k];
  return ::testing::AssertionSuccess();
}

// A loaded, unrelaxed packing (quick to make: a fast compression and a few thousand servo steps).
World packed(ShapeKind kind, PackingNumbering numbering = PackingNumbering::Placement) {
  PackingParams pp;
  pp.numbering = numbering;
  pp.count = 1200;  // over 1024 pairs: three or more blocks of collide's 512, three of integrate's particles
  pp.shape.kind = kind;
  pp.seed = 7;
  pp.compression_rate = 2e-2;
  pp.relax.max_steps = 3000;
  return make_isotropic_packing(pp, WorldParams{});
}

// 400 steps of a biaxial compression (contacts form, slide and open), energy on; with every_record
// false the contact records of the last step only (and of the energy checks'), as advance() asks.
World run_on(World w, int threads, WorldParams::ThreadSplit split = WorldParams::ThreadSplit::Auto,
             bool every_record = true, WorldParams::PairLanes lanes = WorldParams::PairLanes::Auto) {
  w.params.threads = threads;
  w.params.thread_split = split;
  w.params.pair_lanes = lanes;
  w.params.threads_from_particles = 1024;  // (1200 particles: threads would not pay, but must agree)
  w.energy.enabled = true;
  w.cell.lx_rate = -1e-4 * w.cell.lx;
  w.cell.ly_rate = 5e-5 * w.cell.ly;
  w.contacts_wanted = every_record;
  run(w, 399);
  w.contacts_wanted = true;
  run(w, 1);
  return w;
}

}  // namespace

TEST(Threads, StepsAreBitIdenticalOnAnyNumberOfThreads) {
  // Numbered in space (the threads' way to speed), a few pairs come before their particles' owner's
  // share (collide's incoming pairs) and the threads split the pairs; numbered at random in space,
  // about 40 % do, the split does not pay: ovals take the gather over every contact, other shapes
  // step serially.
  // Forced, each way runs every shape numbered at random too (the owners' split then has many
  // incoming pairs, also of a thread's first particle with later threads' ones). Disks run four
  // pairs at a time where the processor has AVX2, and two at a time in two more cases.
  using Split = WorldParams::ThreadSplit;
  using Lanes = WorldParams::PairLanes;
  struct Case {
    ShapeKind kind;
    PackingNumbering numbering;
    Split split;
    Lanes lanes = Lanes::Auto;
  };
  std::vector<Case> cases;
  for (ShapeKind kind : {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby}) {
    cases.push_back({kind, PackingNumbering::Spatial, Split::Auto});
    cases.push_back({kind, PackingNumbering::Placement, Split::Auto});
    cases.push_back({kind, PackingNumbering::Placement, Split::Owners});
    cases.push_back({kind, PackingNumbering::Placement, Split::Gather});
  }
  cases.push_back({ShapeKind::Circle, PackingNumbering::Spatial, Split::Auto, Lanes::Two});
  cases.push_back({ShapeKind::Circle, PackingNumbering::Placement, Split::Owners, Lanes::Two});
  std::map<std::pair<ShapeKind, PackingNumbering>, World> packings;
  for (const auto& [kind, numbering, split, lanes] : cases) {
    auto found = packings.find({kind, numbering});
    if (found == packings.end()) found = packings.emplace(std::pair{kind, numbering}, packed(kind, numbering)).first;
    const World& start = found->second;
    ASSERT_GT(start.pair_list.pairs.size(), 2u * 512u) << "too few pairs for collide's threads to share";
    const World one = run_on(start, 1, split, true, lanes);
    for (int threads : {2, 3}) {
      const World many = run_on(start, threads, split, /*every_record=*/threads == 3, lanes);
      const bool random = numbering == PackingNumbering::Placement;
      if (split == Split::Auto) {
        EXPECT_EQ(many.pair_list.split.pays, !random || kind == ShapeKind::Oval) << threads << " threads";
        EXPECT_EQ(many.pair_list.split.gather, random && kind == ShapeKind::Oval) << threads << " threads";
      } else {
        EXPECT_TRUE(many.pair_list.split.pays);
        EXPECT_EQ(many.pair_list.split.gather, split == Split::Gather);
      }
      const Particles &a = one.particles, &b = many.particles;
      EXPECT_TRUE(same_columns(a.x, b.x, "x"));
      EXPECT_TRUE(same_columns(a.y, b.y, "y"));
      EXPECT_TRUE(same_columns(a.theta, b.theta, "theta"));
      EXPECT_TRUE(same_columns(a.vx, b.vx, "vx"));
      EXPECT_TRUE(same_columns(a.vy, b.vy, "vy"));
      EXPECT_TRUE(same_columns(a.w, b.w, "w"));
      EXPECT_TRUE(same_columns(a.fx, b.fx, "fx"));
      EXPECT_TRUE(same_columns(a.fy, b.fy, "fy"));
      EXPECT_TRUE(same_columns(a.tz, b.tz, "tz"));
      ASSERT_EQ(one.contacts.size(), many.contacts.size());
      for (std::size_t c = 0; c < one.contacts.size(); ++c) {
        const Contact &p = one.contacts[c], &q = many.contacts[c];
        ASSERT_TRUE(p.i == q.i && p.j == q.j && same_bits(p.fn, q.fn) && same_bits(p.ft, q.ft) &&
                    same_bits(p.point.x(), q.point.x()) && p.sliding == q.sliding)
            << "contact " << c << " on " << threads << " threads";
      }
      const EnergyAccumulators &e = one.energy, &f = many.energy;
      for (auto [u, v] : {std::pair{e.friction, f.friction}, {e.contact_damping, f.contact_damping}, {e.opened, f.opened},
                          {e.kinetic, f.kinetic}, {e.boundary_work, f.boundary_work}, {e.body_damping, f.body_damping}})
        EXPECT_TRUE(same_bits(u, v)) << u << " vs " << v << " on " << threads << " threads";
      EXPECT_GT(e.friction, 0.0);  // contacts slid: the sums are not trivially zero
      EXPECT_EQ(one.step_count, many.step_count);
      // Nobbies: the team measures their circle pairs' motion (engine/circle_pairs.hpp) and must
      // make the masks again at the same steps as the serial pass; in 400 steps their own criterion fires.
      EXPECT_EQ(one.pair_list.circle_pairs.builds, many.pair_list.circle_pairs.builds) << threads << " threads";
      if (kind == ShapeKind::Nobby) EXPECT_GT(many.pair_list.circle_pairs.builds, 2 * many.pair_list.builds);
    }
  }
}
