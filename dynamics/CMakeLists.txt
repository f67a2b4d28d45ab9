add_library(coplan_dynamics src/newton_euler.cpp src/object_dynamics.cpp src/load_distribution.cpp)
add_library(coplan::dynamics ALIAS coplan_dynamics)
set_target_properties(coplan_dynamics PROPERTIES EXPORT_NAME dynamics OUTPUT_NAME coplan_dynamics)
target_include_directories(coplan_dynamics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(coplan_dynamics PUBLIC coplan::geometry)

# rneaBatch (several states per call, one per SIMD lane): xsimd batches, one kernel file per
# x86-64 instruction set with its own flags, the best one the CPU has picked at run time
# (newton_euler.cpp), so the library still runs on any x86-64. Elsewhere: the scalar recursion.
# Header only: its include directory, not its CMake target (whose link interface names xtl, an
# optional package coplan does not use).
find_path(COPLAN_XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)
target_include_directories(coplan_dynamics PRIVATE $<BUILD_INTERFACE:${COPLAN_XSIMD_INCLUDE_DIR}>)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(coplan_dynamics PRIVATE src/rnea_batch_sse2.cpp src/rnea_batch_avx2.cpp src/rnea_batch_avx512.cpp)
  set_source_files_properties(src/rnea_batch_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  # -Wno-maybe-uninitialized: GCC 12's own avx512fintrin.h (_mm512_undefined_pd, "__Y = __Y",
  # reached through xsimd's floor) triggers it; nothing of coplan's is uninitialised there.
  set_source_files_properties(src/rnea_batch_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mavx512dq;-mfma;-Wno-maybe-uninitialized")
  target_compile_definitions(coplan_dynamics PRIVATE COPLAN_RNEA_BATCH_X86=1)
endif()

install(TARGETS coplan_dynamics EXPORT coplanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
