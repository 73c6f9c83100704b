#pragma once
// Where the tests of granbend_tests put their files: one folder per test process under the
// system temp folder, removed with everything in it when the process ends its tests (passed
// or failed; scratch_dir.cpp), so that a test run leaves nothing there. ctest points TMPDIR
// at a folder of the build and checks that it is empty after the suite (tests/CMakeLists.txt,
// temp_folder_left_clean).
#include <filesystem>
#include <string>

namespace granbend::test {

const std::filesystem::path& scratch_dir();

// scratch_dir() / name.
inline std::filesystem::path scratch_path(const std::string& name) { return scratch_dir() / name; }

}  // namespace granbend::test
