# Long stress runs (docs/stability.md): bench/stress/run_stress.sh
add_executable(granbend_stress granbend_stress.cpp)
target_link_libraries(granbend_stress PRIVATE granbend_bench_support CLI11::CLI11)
target_compile_options(granbend_stress PRIVATE ${GRANBEND_WARNINGS})
