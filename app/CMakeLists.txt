# Presets (JSON) and the headless runner, shared by the GUI and the tests.
add_library(granbend_app_core STATIC json_reader.cpp preset.cpp experiment.cpp headless.cpp)
target_link_libraries(granbend_app_core PUBLIC Threads::Threads)
target_include_directories(granbend_app_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granbend_app_core PUBLIC granbend::engine nlohmann_json::nlohmann_json)
target_compile_options(granbend_app_core PRIVATE ${GRANBEND_WARNINGS})

add_executable(granbend-gui main.cpp)
target_link_libraries(granbend-gui PRIVATE granbend_app_core CLI11::CLI11)
target_compile_options(granbend-gui PRIVATE ${GRANBEND_WARNINGS})
