// The isotropic packing: its density set by the compaction's friction.
#include <gtest/gtest.h>

#include "engine/equilibrium.hpp"
#include "engine/packing.hpp"

using namespace granbend;

namespace {
PackingReport pack(double compaction_friction, ShapeKind kind) {
  PackingParams pp;
  pp.count = 200;
  pp.seed = 5;
  pp.shape.kind = kind;
  pp.compaction_friction = compaction_friction;
  pp.relax.force_ratio = 1e-3;
  PackingReport report;
  const World w = make_isotropic_packing(pp, WorldParams{}, &report);
  EXPECT_TRUE(report.converged);
  EXPECT_EQ(w.params.law.mu, WorldParams{}.law.mu);  // the final state has the contacts' friction
  return report;
}
}  // namespace

// Frictionless compaction jams at random close packing with an isostatic network (z -> 4 in 2D
// for disks, rattlers aside); friction during the compaction lets the network jam looser and with
// fewer contacts (random loose packing: Silbert, Soft Matter 6, 2918, 2010; Agnolin & Roux,
// Phys. Rev. E 76, 061302, 2007).
TEST(Packing, FrictionDuringTheCompactionJamsLooser) {
  for (ShapeKind kind : {ShapeKind::Circle, ShapeKind::Oval}) {
    const PackingReport dense = pack(0.0, kind), loose = pack(0.5, kind);
    // Measured (200 particles, seed 5): circles 0.851 / 0.799, z 3.87 / 2.73; ovals 0.893 / 0.810,
    // z 5.35 / 2.97.
    EXPECT_LT(loose.solid_fraction, dense.solid_fraction - 0.04) << static_cast<int>(kind);
    EXPECT_LT(loose.coordination, dense.coordination - 0.9) << static_cast<int>(kind);
    if (kind == ShapeKind::Circle) {
      EXPECT_GT(dense.coordination, 3.6);  // near the isostatic 2d = 4 of frictionless disks ...
      EXPECT_LT(dense.coordination, 4.1);  // ... which it cannot exceed by much
      EXPECT_GT(loose.coordination, 2.5);  // frictional jamming: z -> d + 1 = 3 (rattlers counted)
    }
  }
}

TEST(Packing, CompactionFrictionMustBeANumberAtLeastZero) {
  PackingParams pp;
  pp.count = 20;
  pp.compaction_friction = -0.1;
  EXPECT_THROW(make_isotropic_packing(pp, WorldParams{}), std::invalid_argument);
}
