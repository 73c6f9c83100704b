// Assembly CSV import/export and state files: round trips and clear errors.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/assembly_csv.hpp"
#include "engine/input_error.hpp"
#include "engine/packing.hpp"
#include "engine/state_file.hpp"
#include "tests/scratch_dir.hpp"

using namespace granbend;
namespace fs = std::filesystem;

namespace {
fs::path temp_file(const std::string& name, const std::string& contents = "") {
  const fs::path p = granbend::test::scratch_path(name);
  if (!contents.empty()) std::ofstream(p) << contents;
  return p;
}
std::string import_error(const std::string& csv) {
  const fs::path p = temp_file("bad.csv", csv);
  try {
    import_assembly_csv(p.string(), WorldParams{});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
World small_packing() {
  PackingParams pp;
  pp.count = 30;
  pp.shape.kind = ShapeKind::Nobby;
  pp.relax.force_ratio = 1e-2;
  return make_isotropic_packing(pp, WorldParams{});
}
}  // namespace

TEST(AssemblyCsv, ExportImportRoundTripKeepsEveryParticle) {
  World w = small_packing();
  const fs::path p = temp_file("roundtrip.csv");
  export_assembly_csv(w, p.string());
  World back = import_assembly_csv(p.string(), w.params);
  ASSERT_EQ(back.particles.count(), w.particles.count());
  EXPECT_TRUE(back.cell.periodic);
  EXPECT_DOUBLE_EQ(back.cell.lx, w.cell.lx);
  for (std::size_t i = 0; i < w.particles.count(); ++i) {
    EXPECT_DOUBLE_EQ(back.particles.x[i], w.particles.x[i]);
    EXPECT_DOUBLE_EQ(back.particles.theta[i], w.particles.theta[i]);
    EXPECT_DOUBLE_EQ(back.particles.size[i], w.particles.size[i]);
    EXPECT_DOUBLE_EQ(back.particles.mass[i], w.particles.mass[i]);
  }
  // The imported assembly carries the same forces (same geometry).
  step(w);
  step(back);
  EXPECT_EQ(back.contacts.size(), w.contacts.size());
}

TEST(AssemblyCsv, ErrorsNameFileLineAndColumn) {
  const std::string header = "shape,size,x,y,angle\n";
  EXPECT_NE(import_error(header + "circle,abc,0,0,0\n").find(":2, column 'size': expected a finite number, got 'abc'"),
            std::string::npos);
  EXPECT_NE(import_error(header + "square,1,0,0,0\n").find(":2, column 'shape': expected circle, oval or nobby"),
            std::string::npos);
  EXPECT_NE(import_error(header + "circle,-1,0,0,0\n").find("expected a positive size"), std::string::npos);
  EXPECT_NE(import_error(header + "circle,1,0,0\n").find(":2: expected 5 fields, got 4"), std::string::npos);
  EXPECT_NE(import_error("size,shape,x,y,angle\n").find(":1: expected the header"), std::string::npos);
  EXPECT_NE(import_error("# cell: 10 -1\n" + header).find(":1: expected '# cell: Lx Ly'"), std::string::npos);
  EXPECT_NE(import_error(header).find("has no particles"), std::string::npos);
  EXPECT_NE(import_error(header + "circle,1,nan,0,0\n").find("column 'x'"), std::string::npos);
}

TEST(StateFile, RoundTripKeepsEveryFieldOfTheState) {
  // A state away from the defaults in every saved field: the loaded World equals the saved one
  // field by field (17 significant digits: every double survives), and the next step gives the same
  // forces (the tangential history carried over). (WorldParams::free_drag is not in the format; it
  // is not a preset key either, so every saved state has the default.)
  World w = small_packing();
  run(w, 10);
  w.params.law = ContactLaw{1.25, 0.8, 0.45, 0.1, 0.2};
  w.params.time_step_factor = 0.07;
  w.params.damping = DampingStyle::GlobalViscous;
  w.params.damping_coefficient = 0.4;
  w.params.skin = 0.2;
  w.params.overlap_limit = 0.3;
  w.cell.lx_rate = -1.5e-4;
  w.cell.ly_rate = 2.5e-5;
  w.particles.dof[3] = kPrescribedX | kPrescribedRotation;
  w.particles.dof[5] = kPrescribedY;
  w.time += 0.125;
  const World back = deserialize_state(serialize_state(w), "memory");
  EXPECT_EQ(back.time, w.time);
  EXPECT_EQ(back.step_count, w.step_count);
  EXPECT_EQ(back.dt, w.dt);
  const WorldParams &a = w.params, &b = back.params;
  EXPECT_EQ(b.law.kn, a.law.kn);
  EXPECT_EQ(b.law.kt, a.law.kt);
  EXPECT_EQ(b.law.mu, a.law.mu);
  EXPECT_EQ(b.law.normal_damping_ratio, a.law.normal_damping_ratio);
  EXPECT_EQ(b.law.tangential_damping_ratio, a.law.tangential_damping_ratio);
  EXPECT_EQ(b.density, a.density);
  EXPECT_EQ(b.time_step_factor, a.time_step_factor);
  EXPECT_EQ(b.damping, a.damping);
  EXPECT_EQ(b.damping_coefficient, a.damping_coefficient);
  EXPECT_EQ(b.skin, a.skin);
  EXPECT_EQ(b.overlap_limit, a.overlap_limit);
  EXPECT_EQ(back.cell.periodic, w.cell.periodic);
  EXPECT_EQ(back.cell.lx, w.cell.lx);
  EXPECT_EQ(back.cell.ly, w.cell.ly);
  EXPECT_EQ(back.cell.lx_rate, w.cell.lx_rate);
  EXPECT_EQ(back.cell.ly_rate, w.cell.ly_rate);
  ASSERT_EQ(back.shape_specs.size(), w.shape_specs.size());
  for (std::size_t k = 0; k < w.shape_specs.size(); ++k) {
    EXPECT_EQ(back.shape_specs[k].kind, w.shape_specs[k].kind);
    EXPECT_EQ(back.shape_specs[k].nobby.satellites, w.shape_specs[k].nobby.satellites);
    EXPECT_EQ(back.shape_specs[k].nobby.satellite_radius_ratio, w.shape_specs[k].nobby.satellite_radius_ratio);
    EXPECT_EQ(back.shape_specs[k].nobby.satellite_distance_ratio, w.shape_specs[k].nobby.satellite_distance_ratio);
  }
  const Particles &p = w.particles, &q = back.particles;
  ASSERT_EQ(q.count(), p.count());
  EXPECT_EQ(q.shape, p.shape);
  EXPECT_EQ(q.size, p.size);
  EXPECT_EQ(q.mass, p.mass);
  EXPECT_EQ(q.inertia, p.inertia);
  EXPECT_EQ(q.x, p.x);
  EXPECT_EQ(q.y, p.y);
  EXPECT_EQ(q.theta, p.theta);
  EXPECT_EQ(q.vx, p.vx);
  EXPECT_EQ(q.vy, p.vy);
  EXPECT_EQ(q.w, p.w);
  EXPECT_EQ(q.dof, p.dof);
  ASSERT_EQ(back.pair_list.pairs.size(), w.pair_list.pairs.size());
  bool any_tangential = false;
  for (std::size_t k = 0; k < w.pair_list.pairs.size(); ++k) {
    const NeighborPair &s = w.pair_list.pairs[k], &t = back.pair_list.pairs[k];
    EXPECT_EQ(t.i, s.i);
    EXPECT_EQ(t.j, s.j);
    EXPECT_EQ(t.shift_x, s.shift_x);
    EXPECT_EQ(t.shift_y, s.shift_y);
    ASSERT_EQ(t.slot_count, s.slot_count);
    for (int m = 0; m < s.slot_count; ++m) {
      EXPECT_EQ(t.slots[m].group_i, s.slots[m].group_i);
      EXPECT_EQ(t.slots[m].group_j, s.slots[m].group_j);
      EXPECT_EQ(t.slots[m].tangential_spring, s.slots[m].tangential_spring);
      any_tangential |= std::abs(s.slots[m].tangential_spring) > 1e-9;
    }
  }
  EXPECT_TRUE(any_tangential);  // the history is not trivially zero
  // The next step from both: the same contacts and forces (the reloaded list is rebuilt, which
  // re-wraps centres into the cell: measured force differences <= 2e-19, round-off of the images).
  World a1 = w, b1 = back;
  step(a1);
  step(b1);
  ASSERT_EQ(a1.contacts.size(), b1.contacts.size());
  for (std::size_t k = 0; k < a1.particles.count(); ++k) {
    EXPECT_NEAR(b1.particles.fx[k], a1.particles.fx[k], 1e-15);
    EXPECT_NEAR(b1.particles.fy[k], a1.particles.fy[k], 1e-15);
    EXPECT_NEAR(b1.particles.tz[k], a1.particles.tz[k], 1e-15);
  }
}

TEST(StateFile, BadFilesGiveClearErrors) {
  auto error_of = [](const std::string& text) {
    try {
      deserialize_state(text, "s.state");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("granbend-state 9\n").find("format version 9 is not supported"), std::string::npos);
  EXPECT_NE(error_of("hello").find("expected 'granbend-state'"), std::string::npos);
  World w = small_packing();
  std::string text = serialize_state(w);
  EXPECT_NE(error_of(text.substr(0, text.size() / 2)).find("s.state: state file"), std::string::npos);
}

TEST(StateFile, SaveIsAtomicAndLoadable) {
  World w = small_packing();
  const fs::path p = temp_file("w.state");
  save_state(w, p.string());
  EXPECT_FALSE(fs::exists(p.string() + ".tmp"));
  World back = load_state(p.string());
  EXPECT_EQ(back.particles.count(), w.particles.count());
}
