// The live hooks of run_member (what the GUI's progress bars are built on): every stage that
// begins knows its index and the member's stage count, and the count is the number of stages
// that actually run, also for an imported assembly with no periodic cell (no biaxial stage).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "app/experiment.hpp"
#include "app/preset.hpp"
#include "tests/scratch_dir.hpp"

using namespace granbend;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path p = granbend::test::scratch_path(name);
  fs::create_directories(p);
  return p;
}

// Two touching disks; `periodic` adds the cell line that makes the import a periodic assembly.
fs::path write_two_disks(const fs::path& dir, bool periodic) {
  const fs::path p = dir / (periodic ? "periodic.csv" : "open.csv");
  std::ofstream out(p);
  out << "# granbend assembly v1\n";
  if (periodic) out << "# cell: 4 4\n";
  out << "shape,size,x,y,angle\ncircle,1,1,2,0\ncircle,1,1.99,2,0\n";
  return p;
}

std::vector<LiveStage> stages_of(const fs::path& dir, const fs::path& csv, bool with_dynamics) {
  const std::string json = std::string(R"({"name": "live", "seed": 1, "ensemble": 1,
    "assembly": {"import_csv": ")") + csv.string() + R"("},
    "biaxial": {"strain_rate": 1e-3, "save_strains": [0.0]},
    "probes": {"enabled": false},
    "dynamics": {"steps": )" + (with_dynamics ? "200" : "0") + R"(},
    "output": {"export_csv": false, "save_states": false}})";
  const Preset preset = parse_preset(json, (dir / "live.json").string());
  fs::create_directories(dir / "out");
  std::vector<LiveStage> stages;
  LiveHooks hooks;
  hooks.stage = [&](const LiveStage& s) { stages.push_back(s); };
  run_member(preset, 1, (dir / "out").string(), [](const std::string&) {}, {}, &hooks);
  return stages;
}

void expect_consistent(const std::vector<LiveStage>& stages) {
  ASSERT_FALSE(stages.empty());
  for (std::size_t i = 0; i < stages.size(); ++i) {
    EXPECT_EQ(stages[i].index, static_cast<int>(i)) << stages[i].name;
    EXPECT_EQ(stages[i].count, static_cast<int>(stages.size())) << "stage " << i << " (" << stages[i].name << ")";
  }
}

}  // namespace

TEST(LiveHooks, ImportedOpenAssemblyCountsOnlyTheStagesThatRun) {
  const fs::path dir = temp_dir("open");
  const auto stages = stages_of(dir, write_two_disks(dir, false), true);
  expect_consistent(stages);
  ASSERT_EQ(stages.size(), 2u);  // the import ("packing") and the plain dynamics; no biaxial stage
  EXPECT_EQ(stages[0].name, "packing");
  EXPECT_EQ(stages[1].name, "dynamics");
  fs::remove_all(dir);
}

TEST(LiveHooks, ImportedPeriodicAssemblyRunsItsBiaxialStage) {
  const fs::path dir = temp_dir("periodic");
  const auto stages = stages_of(dir, write_two_disks(dir, true), false);
  expect_consistent(stages);
  ASSERT_EQ(stages.size(), 2u);  // the import and the biaxial loading to its one saved state
  EXPECT_EQ(stages[1].name, "biaxial");
  fs::remove_all(dir);
}
