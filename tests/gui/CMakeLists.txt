# The workbench's GUI test (QTest) under Xvfb. Without xvfb-run it is registered all the same and
# reports SKIP (exit code 77) instead of passing silently.
if(GRANBEND_HAVE_GUI)
  find_package(Qt6 QUIET COMPONENTS Widgets OpenGL Charts Test)  # imported targets are per directory
endif()
if(NOT GRANBEND_HAVE_GUI OR NOT TARGET Qt6::Test)
  message(STATUS "granbend: no Qt6 GUI (or Qt6::Test) in this build: tests/gui not built")
  return()
endif()

add_executable(granbend_gui_tests test_gui.cpp)
granbend_enable_osmesa(granbend_gui_tests)  # the headless frame to compare with, as in granbend-gui
set_target_properties(granbend_gui_tests PROPERTIES AUTOMOC ON)
target_link_libraries(granbend_gui_tests PRIVATE granbend_gui Qt6::Test GTest::gtest)
target_compile_options(granbend_gui_tests PRIVATE ${GRANBEND_WARNINGS})
target_compile_definitions(granbend_gui_tests PRIVATE
  GRANBEND_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRANBEND_GUI_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  GRANBEND_RENDER_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  GRANBEND_SNAPSHOT_DIR="${PROJECT_SOURCE_DIR}/tests/snapshots")

find_program(GRANBEND_XVFB_RUN xvfb-run)
if(GRANBEND_XVFB_RUN)
  add_test(NAME granbend_gui_tests
    COMMAND ${GRANBEND_XVFB_RUN} -a -s "-screen 0 1600x1000x24" $<TARGET_FILE:granbend_gui_tests>)
else()
  add_test(NAME granbend_gui_tests COMMAND $<TARGET_FILE:granbend_gui_tests>)
endif()
# Fresh settings (recent files) and runs folder (XDG_DATA_HOME) per run, the suite's temp folder
# (tests/CMakeLists.txt: the GUI leaves nothing there either), and no inherited display when Xvfb
# is missing.
# Qt's runtime folder (else TMPDIR/runtime-<user>) must be the user's alone.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/runtime)
file(CHMOD ${CMAKE_CURRENT_BINARY_DIR}/runtime PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
set_tests_properties(granbend_gui_tests PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS "gui;xvfb"
  FIXTURES_REQUIRED granbend_tmp
  ENVIRONMENT "XDG_CONFIG_HOME=${CMAKE_CURRENT_BINARY_DIR}/config;XDG_DATA_HOME=${CMAKE_CURRENT_BINARY_DIR}/data;XDG_RUNTIME_DIR=${CMAKE_CURRENT_BINARY_DIR}/runtime;TMPDIR=${GRANBEND_TEST_TMPDIR}")
