include(GoogleTest)
file(GLOB GRANBEND_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(granbend_tests ${GRANBEND_TEST_SOURCES})
target_link_libraries(granbend_tests PRIVATE granbend::engine granbend_app_core GTest::gtest GTest::gtest_main)
target_compile_options(granbend_tests PRIVATE ${GRANBEND_WARNINGS})
target_compile_definitions(granbend_tests PRIVATE GRANBEND_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                 GRANBEND_GUI_PATH="$<TARGET_FILE:granbend-gui>")
add_dependencies(granbend_tests granbend-gui)
gtest_discover_tests(granbend_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Fuzz targets and their corpus replay (docs/stability.md).
option(GRANBEND_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
add_subdirectory(fuzz)
add_subdirectory(gui)  # the Qt6 workbench (QTest under Xvfb)
