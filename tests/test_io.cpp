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

TEST(StateFile, RoundTripIsExact) {
  World w = small_packing();
  run(w, 10);
  const std::string text = serialize_state(w);
  World back = deserialize_state(text, "memory");
  EXPECT_EQ(serialize_state(back), text);  // every double survives (17 digits)
  // The loaded state carries the tangential history: the next step's forces agree.
  step(w);
  step(back);
  ASSERT_EQ(w.contacts.size(), back.contacts.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < w.contacts.size(); ++k)
    worst = std::max(worst, std::abs(w.contacts[k].ft - back.contacts[k].ft));
  EXPECT_LT(worst, 1e-15);
  bool any_tangential = false;
  for (const Contact& c : w.contacts) any_tangential |= std::abs(c.ft) > 1e-9;
  EXPECT_TRUE(any_tangential);  // so the comparison above meant something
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
