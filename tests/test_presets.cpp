// Presets: defaults, validation errors naming file, JSON path and expectation,
// and the headless command end to end.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/preset.hpp"
#include "engine/input_error.hpp"

using namespace granbend;
namespace fs = std::filesystem;

namespace {
std::string preset_error(const std::string& json) {
  try {
    parse_preset(json, "p.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Preset, DefaultsFollowThePaper) {
  const Preset p = parse_preset("{}", "p.json");
  EXPECT_EQ(p.world.law.kn, 1.0);
  EXPECT_EQ(p.world.law.kt, 1.0);  // kt = kn
  EXPECT_EQ(p.world.law.mu, 0.5);
  EXPECT_EQ(p.packing.sizes.min, 0.56);
  EXPECT_EQ(p.packing.sizes.max, 1.7);
  EXPECT_EQ(p.shapes.oval.oval.aspect_ratio, 1.3);
  EXPECT_EQ(p.biaxial.save_strains, (std::vector<double>{0.0, 0.01, 0.02, 0.15}));
}

TEST(Preset, ErrorsNameTheJsonPath) {
  EXPECT_EQ(preset_error(R"({"assembly": {"count": "many"}})"),
            "p.json: /assembly/count: expected an integer in [2, 10000000], got \"many\"");
  EXPECT_NE(preset_error(R"({"assembly": {"cout": 3}})").find("p.json: /assembly/cout: unknown key"),
            std::string::npos);
  EXPECT_NE(preset_error(R"({"contact": {"mu": -1}})").find("/contact/mu: expected a number >= 0"), std::string::npos);
  EXPECT_NE(preset_error(R"({"assembly": {"shape": "square"}})").find("/assembly/shape: expected one of \"circle\""),
            std::string::npos);
  EXPECT_NE(preset_error(R"({"biaxial": {"save_strains": [0.02, 0.01]}})").find("strictly ascending"),
            std::string::npos);
  EXPECT_NE(preset_error(R"({"biaxial": {"save_strains": [0, "x"]}})").find("/biaxial/save_strains/1:"),
            std::string::npos);
  EXPECT_NE(preset_error(R"({"shapes": {"nobby": {"satellite_distance_ratio": 1.9}}})").find("/shapes/nobby"),
            std::string::npos);
  EXPECT_NE(preset_error("{ not json").find("p.json: not valid JSON"), std::string::npos);
  EXPECT_NE(preset_error("[1, 2]").find("expected an object"), std::string::npos);
}

TEST(Preset, ShippedPresetsParse) {
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(GRANBEND_SOURCE_DIR) / "presets"))
    if (entry.path().extension() == ".json") {
      EXPECT_NO_THROW(load_preset(entry.path().string())) << entry.path();
    }
}

TEST(Headless, RunsAPresetAndWritesResults) {
  const fs::path out = fs::temp_directory_path() / ("granbend_headless_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string(GRANBEND_GUI_PATH) + " --headless -q --preset " + GRANBEND_SOURCE_DIR +
                          "/tests/data/tiny_compress.json --out " + out.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(out / "results.json");
  const nlohmann::json r = nlohmann::json::parse(in);
  ASSERT_EQ(r["members"].size(), 1u);
  const auto& m = r["members"][0];
  EXPECT_EQ(m["assembly"]["particles"], 40);
  EXPECT_EQ(m["states"].size(), 2u);
  for (const auto& s : m["states"]) EXPECT_TRUE(fs::exists(out / s["file"].get<std::string>()));
  EXPECT_TRUE(fs::exists(out / "members" / "seed5.json"));
  EXPECT_TRUE(fs::exists(out / "assembly_seed5.csv"));
  EXPECT_TRUE(fs::exists(out / "initial_loading_seed5.csv"));
  // A compressed sample: sigma_11 more compressive than sigma_22 = -p.
  EXPECT_NEAR(m["biaxial"]["final"]["sigma_22"].get<double>(), -1e-3, 5e-5);  // the servo holds sigma_22
  EXPECT_GT(m["biaxial"]["final"]["stress_ratio"].get<double>(), 1.0);
}

TEST(Headless, BadPresetExitsWithCode2AndNamesThePath) {
  const fs::path bad = fs::temp_directory_path() / ("granbend_bad_" + std::to_string(::getpid()) + ".json");
  std::ofstream(bad) << R"({"integration": {"damping": "magic"}})";
  const std::string cmd = std::string(GRANBEND_GUI_PATH) + " --headless --preset " + bad.string() + " --out " +
                          (fs::temp_directory_path() / "granbend_bad_out").string() + " 2> " + bad.string() + ".err";
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream err(bad.string() + ".err");
  const std::string text((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("/integration/damping: expected one of"), std::string::npos) << text;
}
