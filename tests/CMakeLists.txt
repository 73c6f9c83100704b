include(GoogleTest)
file(GLOB GRANBEND_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(granbend_tests ${GRANBEND_TEST_SOURCES} scratch_dir.cpp)
target_link_libraries(granbend_tests PRIVATE granbend::engine granbend_app_core GTest::gtest GTest::gtest_main)
target_compile_options(granbend_tests PRIVATE ${GRANBEND_WARNINGS})
# GRANBEND_HAVE_RENDER: whether granbend-gui can render frames (tests decide by the build, not by
# exit codes).
if(GRANBEND_HAVE_RENDER)
  set(granbend_have_render 1)
else()
  set(granbend_have_render 0)
endif()
target_compile_definitions(granbend_tests PRIVATE GRANBEND_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                 GRANBEND_GUI_PATH="$<TARGET_FILE:granbend-gui>"
                                                 GRANBEND_HAVE_RENDER=${granbend_have_render})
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
# A GTEST_SKIP shows as "Skipped" in ctest, not as "Passed".
gtest_discover_tests(granbend_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED granbend_tmp ENVIRONMENT "TMPDIR=${GRANBEND_TEST_TMPDIR}"
             SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# The test inventory: the registered tests must be those of tests/inventory/expected_tests.txt,
# so that a missing dependency (VTK, OSMesa, Qt6, xvfb-run), which removes tests at configure time,
# fails ctest instead of shrinking it. Off for a deliberately partial build.
option(GRANBEND_EXPECT_ALL_TESTS "ctest fails (test_inventory) when the registered tests differ from tests/inventory/expected_tests.txt" ON)
find_program(GRANBEND_XVFB_RUN xvfb-run)
if(GRANBEND_EXPECT_ALL_TESTS)
  add_test(NAME test_inventory
    COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
            -DEXPECTED=${CMAKE_CURRENT_SOURCE_DIR}/inventory/expected_tests.txt
            "-DCONFIG=render ${GRANBEND_HAVE_RENDER}, gui ${GRANBEND_HAVE_GUI}, xvfb-run ${GRANBEND_XVFB_RUN}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/inventory/check_test_inventory.cmake)
  set_tests_properties(test_inventory PROPERTIES TIMEOUT 60)
else()
  message(STATUS "granbend: GRANBEND_EXPECT_ALL_TESTS=OFF: the test inventory is not checked")
endif()

# Fuzz targets and their corpus replay (docs/stability.md).
option(GRANBEND_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
add_subdirectory(fuzz)
add_subdirectory(gui)  # the Qt6 workbench (QTest under Xvfb)
