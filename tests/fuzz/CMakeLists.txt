# Fuzzing (docs/stability.md). The regression corpora replay through the same
# entry points in every build (ctest: fuzz_corpus_*); the libFuzzer binaries
# themselves need clang and -DGRANBEND_FUZZ=ON.
set(GRANBEND_FUZZ_TARGETS preset member assembly_csv)
foreach(target IN LISTS GRANBEND_FUZZ_TARGETS)
  add_executable(fuzz_replay_${target} replay_corpus.cpp fuzz_${target}.cpp)
  target_link_libraries(fuzz_replay_${target} PRIVATE granbend_app_core granbend::engine)
  target_compile_options(fuzz_replay_${target} PRIVATE ${GRANBEND_WARNINGS})
  add_test(NAME fuzz_corpus_${target} COMMAND fuzz_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set_tests_properties(fuzz_corpus_${target} PROPERTIES TIMEOUT 120)
endforeach()

if(GRANBEND_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GRANBEND_FUZZ=ON needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Instrumented copies of the engine and the preset parser: coverage feedback
  # for libFuzzer, ASan and UBSan (every UB report aborts).
  set(fuzz_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  file(GLOB fuzz_engine_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/engine/*.cpp)
  add_library(granbend_fuzz_code STATIC ${fuzz_engine_sources} ${PROJECT_SOURCE_DIR}/app/json_reader.cpp
                                        ${PROJECT_SOURCE_DIR}/app/preset.cpp ${PROJECT_SOURCE_DIR}/app/experiment.cpp
                                        ${PROJECT_SOURCE_DIR}/app/headless.cpp)
  target_include_directories(granbend_fuzz_code PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine)
  target_link_libraries(granbend_fuzz_code PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
  target_compile_options(granbend_fuzz_code PRIVATE ${fuzz_flags} -fsanitize=fuzzer-no-link)
  foreach(target IN LISTS GRANBEND_FUZZ_TARGETS)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE granbend_fuzz_code)
    target_compile_options(fuzz_${target} PRIVATE ${fuzz_flags} -fsanitize=fuzzer)
    target_compile_definitions(fuzz_${target} PRIVATE GRANBEND_LIBFUZZER=1)  # json_mutator.hpp
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()
