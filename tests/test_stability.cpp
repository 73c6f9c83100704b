// Numerical stability: time steps at and above the critical one, very stiff
// and very soft contacts, large initial overlaps in an imported assembly,
// zero and very high friction, elongated ovals, and blow-ups reported (step,
// particle, exit code 3, no NaN in results.json). Long versions: bench/stress/.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/assembly_csv.hpp"
#include "engine/energy_budget.hpp"
#include "engine/packing.hpp"
#include "engine/random.hpp"
#include "engine/relax.hpp"
#include "tests/scratch_dir.hpp"

using namespace granbend;
namespace fs = std::filesystem;

namespace {

// A hexagonal lattice of equal disks, each contact pre-compressed, with small
// random velocities: undamped, so only the time step decides stability.
World ringing_lattice(double time_step_factor, double overlap_limit = 0.25) {
  WorldParams wp;
  wp.damping = DampingStyle::None;
  wp.time_step_factor = time_step_factor;
  wp.overlap_limit = overlap_limit;
  World w = make_hex_lattice(6, 6, 1.0, 1e-3, wp);
  Random rng(5);
  for (std::size_t i = 0; i < w.particles.count(); ++i) {
    w.particles.vx[i] = rng.uniform(-1e-4, 1e-4);
    w.particles.vy[i] = rng.uniform(-1e-4, 1e-4);
  }
  reset_energy_budget(w);
  return w;
}

// Steps until a blow-up (returns its message and step) or `steps` pass.
struct Outcome {
  bool blew_up = false;
  std::uint64_t step = 0;
  std::int64_t particle = -1;
  std::string what;
};
Outcome run_for(World& w, std::uint64_t steps) {
  Outcome o;
  try {
    run(w, steps);
  } catch (const NumericalBlowup& e) {
    o = {true, e.step, e.particle, e.what()};
  }
  return o;
}

}  // namespace

TEST(Stability, TimeStepBelowCriticalIsStableAndConservesEnergy) {
  for (double f : {0.1, 0.25}) {
    World w = ringing_lattice(f);
    const Outcome o = run_for(w, 20000);
    EXPECT_FALSE(o.blew_up) << "safety " << f << ": " << o.what;
    const EnergyBudget b = energy_budget(w);
    // Elastic lattice, no contact changes: the budget error is O(dt^2) per
    // oscillation; 1e-5 of the (mostly elastic) energy is ~1 % of the kinetic.
    EXPECT_LT(b.relative_error(), 1e-5) << "safety " << f;
  }
}

TEST(Stability, TimeStepAboveCriticalIsReportedWithStepAndParticle) {
  // The stiffest mode of a hex lattice (Z = 6) is a disk's rotation against
  // its six tangential springs: omega^2 = 6 kt r^2 / (m r^2 / 2) = 12 kt/m, so
  // leapfrog (stable for omega dt < 2) needs a safety factor below
  // 2/sqrt(12) = 0.58 (bench/stress finds the first blow-up at 0.7).
  for (double f : {1.0, 2.0, 5.0}) {
    World w = ringing_lattice(f);
    const Outcome o = run_for(w, 20000);
    ASSERT_TRUE(o.blew_up) << "safety " << f;
    EXPECT_GE(o.particle, 0);
    EXPECT_LT(o.step, 2000u) << "detected early";
    for (std::size_t i = 0; i < w.particles.count(); ++i) EXPECT_TRUE(std::isfinite(w.particles.vx[i]));
  }
}

TEST(Stability, KineticEnergyGrowthIsCaughtBeforeTheOverlapBound) {
  // With the widest overlap bound the preset allows, the energy check is what
  // stops an unstable run, while the values are still finite.
  World w = ringing_lattice(0.8, 1.0);
  const Outcome o = run_for(w, 20000);
  ASSERT_TRUE(o.blew_up);
  EXPECT_NE(o.what.find("kinetic energy growth"), std::string::npos) << o.what;
  EXPECT_GE(o.particle, 0);
}

TEST(Stability, GrowthCheckIgnoresAOneOffKick) {
  World w = ringing_lattice(0.1);
  run(w, 1000);
  w.particles.vx[3] += 1e-2;  // by hand, without resetting the budget: energy from nowhere, once
  const Outcome o = run_for(w, 5000);
  EXPECT_FALSE(o.blew_up) << o.what;
}

namespace {
fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path p = granbend::test::scratch_path(name);
  std::ofstream(p) << text;
  return p;
}
std::string two_disks_csv(double overlap) {
  std::ostringstream s;
  s.precision(17);
  s << "# granbend assembly v1\nshape,size,x,y,angle\ncircle,1,0,0,0\ncircle,1," << 1.0 - overlap << ",0,0\n";
  return s.str();
}
}  // namespace

TEST(Stability, LargeInitialOverlapInAnImportedAssembly) {
  WorldParams wp;
  wp.damping = DampingStyle::None;
  wp.time_step_factor = 0.05;
  // Within the bound (0.2 of the radius 0.5): the disks fly apart with the
  // spring's energy 1/2 kn delta^2 as kinetic energy.
  {
    World w = import_assembly_csv(write_temp("ok.csv", two_disks_csv(0.1)).string(), wp);
    const Outcome o = run_for(w, 5000);
    ASSERT_FALSE(o.blew_up) << o.what;
    EXPECT_TRUE(w.contacts.empty());
    const EnergyBudget b = energy_budget(w);
    EXPECT_NEAR(b.initial, 0.5 * 0.1 * 0.1, 1e-3 * 0.005);
    EXPECT_NEAR(b.kinetic, b.initial, 5e-3 * b.initial);  // O(dt): the step the contact opens in
  }
  // Beyond it: reported at the first step, naming the pair.
  {
    World w = import_assembly_csv(write_temp("bad.csv", two_disks_csv(0.3)).string(), wp);
    const Outcome o = run_for(w, 10);
    ASSERT_TRUE(o.blew_up);
    EXPECT_EQ(o.step, 0u);
    EXPECT_EQ(o.particle, 0);
    EXPECT_NE(o.what.find("between particles 0 and 1"), std::string::npos) << o.what;
  }
}

namespace {
World sheared(double mu, double kn, std::uint64_t steps, Outcome* outcome) {
  PackingParams pp;
  pp.count = 40;
  pp.seed = 9;
  pp.relax.force_ratio = 1e-3;
  WorldParams wp;
  wp.law.mu = mu;
  World w = make_isotropic_packing(pp, wp);
  // Stiffer or softer springs on the same packing (generating one at p/kn =
  // 1e-7 takes millions of steps); the time step follows sqrt(m/k).
  w.params.law.kn = w.params.law.kt = kn;
  update_time_step(w);
  reset_energy_budget(w);
  CellControl c;
  c.x = strain_rate_axis(1e-4);
  c.y = strain_rate_axis(-1e-4);
  try {
    advance(w, steps, &c);
  } catch (const NumericalBlowup& e) {
    *outcome = {true, e.step, e.particle, e.what()};
  }
  return w;
}
}  // namespace

TEST(Stability, ZeroAndVeryHighFriction) {
  Outcome o0, o1;
  const World frictionless = sheared(0.0, 1.0, 4000, &o0);
  const World sticky = sheared(1e6, 1.0, 4000, &o1);
  ASSERT_FALSE(o0.blew_up) << o0.what;
  ASSERT_FALSE(o1.blew_up) << o1.what;
  const EnergyBudget b0 = energy_budget(frictionless), b1 = energy_budget(sticky);
  EXPECT_EQ(b0.friction, 0.0);   // mu = 0: no tangential force, nothing slides
  EXPECT_EQ(b0.elastic_tangential, 0.0);
  EXPECT_LT(b1.friction, 1e-9 * b1.boundary_work);  // mu = 1e6: nothing reaches the cap
  for (const EnergyBudget& b : {b0, b1}) {
    EXPECT_GT(b.boundary_work, 0.0);
    EXPECT_LT(std::abs(b.residual()), 1e-3 * std::abs(b.boundary_work));
  }
}

TEST(Stability, VeryStiffAndVerySoftContacts) {
  // The time step follows sqrt(m/k): a stiff law is as stable as the default.
  Outcome stiff;
  const World w = sheared(0.5, 1e4, 4000, &stiff);
  EXPECT_FALSE(stiff.blew_up) << stiff.what;
  const EnergyBudget b = energy_budget(w);
  EXPECT_LT(std::abs(b.residual()), 1e-3 * std::abs(b.boundary_work));
  // Soft contacts (kn = 2e-4 against a pressure of 1e-3): the time step,
  // 0.1 sqrt(m/kn), grows to ~6 time units, so the generator's compression
  // (2e-3 per time unit) strains 1 % per step: overlaps jump past the bound
  // and the packing stage reports it (with step and pair) instead of going on.
  PackingParams pp;
  pp.count = 20;
  pp.relax.force_ratio = 1e-3;
  pp.relax.max_steps = 50000;
  WorldParams soft;
  soft.law.kn = soft.law.kt = 2e-4;
  EXPECT_THROW(make_isotropic_packing(pp, soft), NumericalBlowup);
}

TEST(Stability, ElongatedOvalsConserveEnergyWithoutBlowUp) {
  World w;
  w.params.damping = DampingStyle::None;
  w.params.law.mu = 0.0;  // frictionless: the law is conservative
  w.cell.lx = w.cell.ly = 24.0;
  ShapeSpec oval;
  oval.kind = ShapeKind::Oval;
  // Aspect 2 (the paper's ovals are 1.3-ish): clean. From 2.5 on, a random gas
  // meets spurious deep side-arc touches (docs/stability.md, open): the
  // overlap bound reports them as blow-ups instead of letting them act.
  oval.oval.aspect_ratio = 2.0;
  const int shape = add_shape(w, oval);
  Random rng(3);
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 8; ++c) {
      const std::uint32_t k = add_particle(w, shape, 1.0, {3.0 * c + 1.5, 3.0 * r + 1.5}, rng.uniform(0, 2 * kPi));
      w.particles.vx[k] = rng.uniform(-1e-2, 1e-2);
      w.particles.vy[k] = rng.uniform(-1e-2, 1e-2);
      w.particles.w[k] = rng.uniform(-1e-2, 1e-2);
    }
  update_time_step(w);
  std::size_t contacts = 0;
  Outcome o;
  try {
    for (int s = 0; s < 20000; ++s) {
      step(w);
      contacts += w.contacts.size();
    }
  } catch (const NumericalBlowup& e) {
    o = {true, e.step, e.particle, e.what()};
  }
  ASSERT_FALSE(o.blew_up) << o.what;
  ASSERT_GT(contacts, 1000u);  // the gas did collide
  EXPECT_LT(energy_budget(w).relative_error(), 1e-2);
}

TEST(Stability, HeadlessBlowUpExitsWithCode3AndNoNaN) {
  const fs::path dir = granbend::test::scratch_path("blowup");
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The largest time-step safety factor the schema allows, undamped.
  const fs::path preset = dir / "blowup.json";
  std::ofstream(preset) << R"({"name": "blowup", "seed": 3,
    "assembly": {"shape": "circle", "count": 40},
    "integration": {"time_step_factor": 2.0, "damping": "none"},
    "relax": {"force_ratio": 1e-3},
    "biaxial": {"save_strains": [0.0, 0.005], "record_interval": 100}})";
  const std::string cmd = std::string(GRANBEND_GUI_PATH) + " --headless -q --preset " + preset.string() + " --out " +
                          (dir / "out").string() + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);
  std::ifstream in(dir / "out" / "results.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  const auto r = nlohmann::json::parse(text);  // strict JSON: no NaN/Infinity literals
  ASSERT_EQ(r["members"].size(), 1u);
  const auto& err = r["members"][0]["error"];
  EXPECT_EQ(err["kind"], "numerical_blowup");
  EXPECT_GE(err["step"].get<std::int64_t>(), 0);
  EXPECT_GE(err["particle"].get<std::int64_t>(), 0);
  fs::remove_all(dir);
}

// An overlap beyond overlap_limit between two disks is reported before its forces act, naming its
// pair, in every lane of the disks' packed loops (four pairs at a time, two, and the odd pair left
// to collide_pairs), and the first in the pairs' order when two pairs are too deep.
TEST(Stability, DiskOverlapBeyondTheLimitNamesItsPair) {
  using Lanes = WorldParams::PairLanes;
  for (Lanes lanes : {Lanes::Two, Lanes::Four})
    for (std::uint32_t deep = 0; deep < 6; ++deep) {
      World w;
      w.params.damping = DampingStyle::None;
      w.params.pair_lanes = lanes;
      w.cell.periodic = true;
      w.cell.lx = w.cell.ly = 16.0;
      ShapeSpec disk;
      disk.kind = ShapeKind::Circle;
      const int shape = add_shape(w, disk);
      // Six disks of diameter 1 in a row: neighbours overlap by 0.02 (below 0.25 * 0.5), the pair
      // (first, first + 1) by 0.4; deep = 5 makes pairs 1 and 3 too deep.
      const std::uint32_t first = deep == 5 ? 1 : deep;
      double x = 0.0;
      for (std::uint32_t k = 0; k < 6; ++k) {
        add_particle(w, shape, 1.0, {x, 0.0}, 0.0);
        x += k == first || (deep == 5 && k == 3) ? 0.6 : 0.98;
      }
      update_time_step(w);
      ASSERT_NEAR(w.params.overlap_limit, 0.25, 1e-12);
      Outcome o;
      try {
        step(w);
      } catch (const NumericalBlowup& e) {
        o = {true, e.step, e.particle, e.what()};
      }
      ASSERT_TRUE(o.blew_up) << "deep pair " << deep;
      EXPECT_EQ(o.particle, static_cast<std::int64_t>(first));
      EXPECT_NE(o.what.find("overlap 0.4"), std::string::npos) << o.what;
      EXPECT_NE(o.what.find("between particles " + std::to_string(first) + " and " + std::to_string(first + 1)),
                std::string::npos)
          << o.what;
      EXPECT_EQ(w.pair_list.pairs.size(), 5u);  // four in the packed loop (or two and two), one after
      EXPECT_TRUE(w.pair_list.all_disks);
    }
}
