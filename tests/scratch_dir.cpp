#include "scratch_dir.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <system_error>

namespace granbend::test {

namespace fs = std::filesystem;

namespace {

fs::path& scratch_storage() {
  static fs::path dir;
  return dir;
}

class RemoveScratchDir : public ::testing::Environment {
 public:
  void TearDown() override {
    if (scratch_storage().empty()) return;
    std::error_code ignored;
    fs::remove_all(scratch_storage(), ignored);
  }
};

// Registered before main (gtest_main) runs the tests.
[[maybe_unused]] ::testing::Environment* const kRemoveScratchDir = ::testing::AddGlobalTestEnvironment(new RemoveScratchDir);

}  // namespace

const fs::path& scratch_dir() {
  fs::path& dir = scratch_storage();
  if (dir.empty()) {
    dir = fs::temp_directory_path() / ("granbend_tests_" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  return dir;
}

}  // namespace granbend::test
