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
