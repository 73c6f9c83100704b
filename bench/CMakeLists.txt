# Benchmarks (see docs/benchmarks.md). The engine is serial, and so is everything here.
add_library(granbend_bench_support STATIC dense_packings.cpp)
target_include_directories(granbend_bench_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granbend_bench_support PUBLIC granbend::engine)
target_compile_options(granbend_bench_support PRIVATE ${GRANBEND_WARNINGS})
# Cache of the generated packings when GRANBEND_BENCH_CACHE is not set.
target_compile_definitions(granbend_bench_support PRIVATE GRANBEND_BENCH_CACHE_DEFAULT="${CMAKE_BINARY_DIR}/bench_cache")

add_executable(granbend_bench bench_engine.cpp)
target_link_libraries(granbend_bench PRIVATE granbend_bench_support benchmark::benchmark)
target_compile_options(granbend_bench PRIVATE ${GRANBEND_WARNINGS})

add_executable(granbend_dense_run granbend_dense_run.cpp)
target_link_libraries(granbend_dense_run PRIVATE granbend_bench_support CLI11::CLI11)
target_compile_options(granbend_dense_run PRIVATE ${GRANBEND_WARNINGS})

# Run time against error of the probe moduli (bench/accuracy/run_study.sh, docs/benchmarks.md).
add_executable(accuracy_study accuracy/accuracy_study.cpp)
target_link_libraries(accuracy_study PRIVATE granbend_app_core CLI11::CLI11)
target_compile_options(accuracy_study PRIVATE ${GRANBEND_WARNINGS})

# What skipping unrequested work saves, with and without each skip (docs/benchmarks.md).
add_executable(skip_work_bench skip_work/skip_work_bench.cpp)
target_link_libraries(skip_work_bench PRIVATE granbend_bench_support benchmark::benchmark)
target_compile_options(skip_work_bench PRIVATE ${GRANBEND_WARNINGS})
if(GRANBEND_HAVE_RENDER)
  # Scene update time with overlays on and off (no GL context is made).
  add_executable(scene_layers_bench skip_work/scene_layers_bench.cpp)
  granbend_enable_osmesa(scene_layers_bench)  # before any target_link_libraries (render/render_deps.cmake)
  target_link_libraries(scene_layers_bench PRIVATE granbend_bench_support granbend::render benchmark::benchmark)
  target_compile_options(scene_layers_bench PRIVATE ${GRANBEND_WARNINGS})
endif()
add_subdirectory(stress)  # long stress runs, docs/stability.md

# The probes of one saved state under each style, with the continued probes' time series
# (docs/reproduction.md, "How the probes are run").
add_executable(probe_study reproduction/probe_study.cpp)
target_link_libraries(probe_study PRIVATE granbend_app_core CLI11::CLI11)
target_compile_options(probe_study PRIVATE ${GRANBEND_WARNINGS})

# The packing stage's per-stage cost in windows of steps (docs/benchmarks.md, issue 12).
add_executable(packing_profile packing_profile.cpp)
target_link_libraries(packing_profile PRIVATE granbend_bench_support CLI11::CLI11)
target_compile_options(packing_profile PRIVATE ${GRANBEND_WARNINGS})
