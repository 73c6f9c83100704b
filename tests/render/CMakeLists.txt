# Headless rendering tests (OSMesa, no X display). Needs granbend::render (render/) and GTest.
include(GoogleTest)

add_executable(granbend_render_tests
  test_increment_field.cpp
  test_offscreen.cpp
  test_snapshot.cpp
  test_scene.cpp
  test_snapshot_images.cpp
  test_vtk_export.cpp)
granbend_enable_osmesa(granbend_render_tests)  # before target_link_libraries: libOSMesa first
target_link_libraries(granbend_render_tests PRIVATE granbend::render GTest::gtest GTest::gtest_main)
target_compile_options(granbend_render_tests PRIVATE ${GRANBEND_WARNINGS})
# Reference images: tests/snapshots/ (regenerate: GRANBEND_UPDATE_SNAPSHOTS=1, see image_compare.hpp).
target_compile_definitions(granbend_render_tests PRIVATE
  GRANBEND_RENDER_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  GRANBEND_SNAPSHOT_DIR="${PROJECT_SOURCE_DIR}/tests/snapshots")
gtest_discover_tests(granbend_render_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300 ENVIRONMENT_MODIFICATION "DISPLAY=unset:" LABELS render
             SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# The same library in an executable built without granbend_enable_osmesa(): frames must fail
# with a clear HeadlessContextError instead of coming out black.
add_executable(granbend_render_noglue_tests test_offscreen_noglue.cpp)
target_link_libraries(granbend_render_noglue_tests PRIVATE granbend::render GTest::gtest GTest::gtest_main)
target_compile_options(granbend_render_noglue_tests PRIVATE ${GRANBEND_WARNINGS})
gtest_discover_tests(granbend_render_noglue_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 120 ENVIRONMENT_MODIFICATION "DISPLAY=unset:" LABELS render
             SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# GLX through Xvfb in an OSMesa-enabled executable (what granbend-gui will be): the glue must
# leave GLX alone. Registered only where xvfb-run exists (Debian package xvfb).
find_program(GRANBEND_XVFB_RUN xvfb-run)
if(GRANBEND_XVFB_RUN)
  add_executable(granbend_render_glx_tests test_glx_coexistence.cpp)
  granbend_enable_osmesa(granbend_render_glx_tests)
  target_link_libraries(granbend_render_glx_tests PRIVATE granbend::render GTest::gtest GTest::gtest_main)
  target_compile_options(granbend_render_glx_tests PRIVATE ${GRANBEND_WARNINGS})
  add_test(NAME granbend_render_glx_tests
    COMMAND ${GRANBEND_XVFB_RUN} -a -s "-screen 0 640x480x24" $<TARGET_FILE:granbend_render_glx_tests>)
  set_tests_properties(granbend_render_glx_tests PROPERTIES TIMEOUT 120 LABELS "render;xvfb")
else()
  message(STATUS "granbend: xvfb-run not found, granbend_render_glx_tests not registered")
endif()
