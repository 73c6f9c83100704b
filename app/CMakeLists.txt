# Presets (JSON), the experiment runner and the headless orchestration, shared
# by the GUI and the tests; no rendering in here (app_core stays GL-free).
add_library(granbend_app_core STATIC json_reader.cpp preset.cpp experiment.cpp headless.cpp)
target_link_libraries(granbend_app_core PUBLIC Threads::Threads)
target_include_directories(granbend_app_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granbend_app_core PUBLIC granbend::engine nlohmann_json::nlohmann_json)
target_compile_options(granbend_app_core PRIVATE ${GRANBEND_WARNINGS})

add_executable(granbend-gui main.cpp)
if(GRANBEND_HAVE_RENDER)
  granbend_enable_osmesa(granbend-gui)  # the OSMesa glue, before any target_link_libraries
  target_sources(granbend-gui PRIVATE frame_writer.cpp)
  target_link_libraries(granbend-gui PRIVATE granbend::render)
  target_compile_definitions(granbend-gui PRIVATE GRANBEND_HAVE_RENDER=1)
endif()
target_link_libraries(granbend-gui PRIVATE granbend_app_core CLI11::CLI11)
target_compile_options(granbend-gui PRIVATE ${GRANBEND_WARNINGS})
