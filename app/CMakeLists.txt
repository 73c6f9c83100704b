# Presets (JSON), the experiment runner and the headless orchestration, shared
# by the GUI and the tests; no rendering in here (app_core stays GL-free).
add_library(granbend_app_core STATIC json_reader.cpp preset.cpp preset_docs.cpp experiment.cpp headless.cpp)
target_link_libraries(granbend_app_core PUBLIC Threads::Threads)
target_include_directories(granbend_app_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granbend_app_core PUBLIC granbend::engine nlohmann_json::nlohmann_json)
target_compile_options(granbend_app_core PRIVATE ${GRANBEND_WARNINGS})

# The Qt6 workbench (app/gui/), optional: without Qt6 (or without render/) granbend-gui is
# headless-only. Debian's VTK Qt module is Qt5-only, so the view hosts a
# vtkGenericOpenGLRenderWindow in a QOpenGLWindow itself (app/gui/vtk_view.cpp).
set(GRANBEND_HAVE_GUI FALSE)
option(GRANBEND_BUILD_GUI "Build the Qt6 GUI when Qt6 (Widgets, OpenGL, Charts) is found" ON)
if(GRANBEND_BUILD_GUI AND GRANBEND_HAVE_RENDER)
  find_package(Qt6 QUIET COMPONENTS Widgets OpenGL Charts Test)
  if(Qt6Widgets_FOUND AND Qt6OpenGL_FOUND AND Qt6Charts_FOUND)
    set(GRANBEND_HAVE_GUI TRUE)
  else()
    message(STATUS "granbend: Qt6 (Widgets, OpenGL, Charts) not found: granbend-gui is headless-only "
                   "(apt-get install qt6-base-dev qt6-charts-dev libqt6opengl6-dev)")
  endif()
endif()
set(GRANBEND_HAVE_GUI ${GRANBEND_HAVE_GUI} PARENT_SCOPE)

if(GRANBEND_HAVE_GUI)
  message(STATUS "granbend: Qt6 GUI enabled (Qt ${Qt6_VERSION})")
  add_library(granbend_gui STATIC
    gui/engine_worker.cpp
    gui/gui_app.cpp
    gui/main_window.cpp
    gui/plots_panel.cpp
    gui/preset_form.cpp
    gui/preview.cpp
    gui/vtk_view.cpp
    ${PROJECT_SOURCE_DIR}/app/frame_writer.cpp)
  set_target_properties(granbend_gui PROPERTIES AUTOMOC ON)
  # The schema and the key table of docs/presets.md give the form its fields and tooltips.
  qt_add_resources(granbend_gui granbend_gui_docs PREFIX "/granbend" BASE ${PROJECT_SOURCE_DIR}
                   FILES ${PROJECT_SOURCE_DIR}/presets/schema.json ${PROJECT_SOURCE_DIR}/docs/presets.md)
  target_link_libraries(granbend_gui PUBLIC granbend_app_core granbend::render
                        Qt6::Widgets Qt6::OpenGL Qt6::Charts)
  # QT_NO_KEYWORDS: engine/pair_list.hpp has a member named `slots`.
  target_compile_definitions(granbend_gui PUBLIC GRANBEND_HAVE_GUI=1 QT_NO_KEYWORDS
                             GRANBEND_PRESETS_DIR="${PROJECT_SOURCE_DIR}/presets")
  target_compile_options(granbend_gui PRIVATE ${GRANBEND_WARNINGS})
endif()

add_executable(granbend-gui main.cpp)
if(GRANBEND_HAVE_RENDER)
  granbend_enable_osmesa(granbend-gui)  # the OSMesa glue, before any target_link_libraries
  if(NOT GRANBEND_HAVE_GUI)
    target_sources(granbend-gui PRIVATE frame_writer.cpp)
  endif()
  target_link_libraries(granbend-gui PRIVATE granbend::render)
  target_compile_definitions(granbend-gui PRIVATE GRANBEND_HAVE_RENDER=1)
endif()
if(GRANBEND_HAVE_GUI)
  target_link_libraries(granbend-gui PRIVATE granbend_gui)
endif()
target_link_libraries(granbend-gui PRIVATE granbend_app_core CLI11::CLI11)
target_compile_options(granbend-gui PRIVATE ${GRANBEND_WARNINGS})
