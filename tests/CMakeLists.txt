include(GoogleTest)
file(GLOB GRANBEND_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(granbend_tests ${GRANBEND_TEST_SOURCES} scratch_dir.cpp)
target_link_libraries(granbend_tests PRIVATE granbend::engine granbend_app_core GTest::gtest GTest::gtest_main)
target_compile_options(granbend_tests PRIVATE ${GRANBEND_WARNINGS})
target_compile_definitions(granbend_tests PRIVATE GRANBEND_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                 GRANBEND_GUI_PATH="$<TARGET_FILE:granbend-gui>")
add_dependencies(granbend_tests granbend-gui)
# The suite's temp folder: TMPDIR of every test process that ctest runs, emptied before the suite
# and checked to be empty after it (temp_folder_left_clean): tests clean up after themselves.
set(GRANBEND_TEST_TMPDIR ${CMAKE_BINARY_DIR}/test-tmp)
add_test(NAME temp_folder_prepare COMMAND ${CMAKE_COMMAND} -DDIR=${GRANBEND_TEST_TMPDIR} -DMODE=prepare
                                          -P ${CMAKE_CURRENT_SOURCE_DIR}/temp_folder.cmake)
add_test(NAME temp_folder_left_clean COMMAND ${CMAKE_COMMAND} -DDIR=${GRANBEND_TEST_TMPDIR} -DMODE=check
                                             -P ${CMAKE_CURRENT_SOURCE_DIR}/temp_folder.cmake)
set_tests_properties(temp_folder_prepare PROPERTIES FIXTURES_SETUP granbend_tmp)
set_tests_properties(temp_folder_left_clean PROPERTIES FIXTURES_CLEANUP granbend_tmp)
gtest_discover_tests(granbend_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED granbend_tmp ENVIRONMENT "TMPDIR=${GRANBEND_TEST_TMPDIR}")

# Fuzz targets and their corpus replay (docs/stability.md).
option(GRANBEND_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
add_subdirectory(fuzz)
add_subdirectory(gui)  # the Qt6 workbench (QTest under Xvfb)
