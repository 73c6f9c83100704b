# granbend::render: VTK 9.1 scene rendering, headless through OSMesa. Links the engine; never Qt.
# The top level include()s render_deps.cmake first (VTK, OSMesa, granbend_enable_osmesa()); when
# this directory is added on its own, do it here.
include(${CMAKE_CURRENT_LIST_DIR}/render_deps.cmake)
if(NOT GRANBEND_HAVE_RENDER)
  message(FATAL_ERROR "render/ needs VTK 9.1 and OSMesa (apt-get install libvtk9-dev libosmesa6-dev)")
endif()

option(GRANBEND_BUILD_RENDER_PROBE "Build render_frame_probe and scene_frame_probe (frame-time benchmarks)" OFF)

list(TRANSFORM GRANBEND_VTK_MODULES PREPEND "VTK::" OUTPUT_VARIABLE GRANBEND_VTK_TARGETS)

add_library(granbend_render STATIC
  colour.cpp
  frames.cpp
  increment_field.cpp
  key_strip.cpp
  layer_flexible_chain.cpp
  layer_force_chains.cpp
  layer_increment_field.cpp
  layer_mesh.cpp
  layer_orientation.cpp
  layer_particles.cpp
  layer_periodic_cell.cpp
  layer_polyline.cpp
  layer_rotation.cpp
  layer_rve_encompassing.cpp
  layer_rve_through_centres.cpp
  layer_text.cpp
  offscreen_frame.cpp
  particle_outlines.cpp
  scene.cpp
  snapshot.cpp
  synthetic_scene.cpp
  text_metrics.cpp
  vtk_export.cpp)
add_library(granbend::render ALIAS granbend_render)
target_include_directories(granbend_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
# granbend::osmesa first: it must precede glvnd's libOpenGL/libGL on every link line.
target_link_libraries(granbend_render
  PUBLIC granbend::osmesa granbend::engine ${GRANBEND_VTK_TARGETS}
  PRIVATE ${CMAKE_DL_LIBS})
target_compile_options(granbend_render PRIVATE ${GRANBEND_WARNINGS})
set_target_properties(granbend_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
vtk_module_autoinit(TARGETS granbend_render MODULES ${GRANBEND_VTK_TARGETS})

# The GLX/GLEW overrides; linked into each headless executable by granbend_enable_osmesa().
add_library(granbend_osmesa_glue OBJECT osmesa_glue.cpp)
# Only <GL/glew.h> (libglew-dev, a dependency of libvtk9-dev) is used, for glewInit's declaration.
target_link_libraries(granbend_osmesa_glue PUBLIC granbend::osmesa ${CMAKE_DL_LIBS})
target_compile_options(granbend_osmesa_glue PRIVATE ${GRANBEND_WARNINGS})
set_target_properties(granbend_osmesa_glue PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(GRANBEND_BUILD_RENDER_PROBE)
  add_executable(render_frame_probe render_frame_probe.cpp)
  granbend_enable_osmesa(render_frame_probe)
  target_link_libraries(render_frame_probe PRIVATE granbend::render CLI11::CLI11)
  target_compile_options(render_frame_probe PRIVATE ${GRANBEND_WARNINGS})
  # The workbench's scene (Snapshot -> Scene -> frame) on an engine assembly of ~4096 particles.
  add_executable(scene_frame_probe scene_frame_probe.cpp)
  granbend_enable_osmesa(scene_frame_probe)
  target_link_libraries(scene_frame_probe PRIVATE granbend::render CLI11::CLI11)
  target_compile_options(scene_frame_probe PRIVATE ${GRANBEND_WARNINGS})
endif()
