# The engine: standard library, Eigen, SuiteSparse's KLU and OpenMP only (no Qt, no VTK). One concept per file.
file(GLOB GRANBEND_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(granbend_engine STATIC ${GRANBEND_ENGINE_SOURCES})
add_library(granbend::engine ALIAS granbend_engine)
target_include_directories(granbend_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(granbend_engine PUBLIC Eigen3::Eigen PRIVATE SuiteSparse::KLU OpenMP::OpenMP_CXX)
target_compile_options(granbend_engine PRIVATE ${GRANBEND_WARNINGS})
set_target_properties(granbend_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)
# integrate.cpp's first pass is branch-free selects: GCC vectorises them only when it may compute
# both sides; no fused multiply-adds in its processor clones (no value changes; the file's header says why).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/integrate.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")
# The membrane's strips (flexible_boundary.cpp, reach_strips) likewise, and their square root vectorises
# only without errno (the argument is never negative; no value changes).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/flexible_boundary.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-fno-math-errno;-ffp-contract=off")
# The orientations' cosine and sine: the same bits on every vector width (no fused multiply-adds),
# the quadrant's selects vectorised (orientation_trig.cpp).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/orientation_trig.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")
