# Google Benchmark microbenchmarks, coplan side by side with its peers in the same binary.
find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)

add_executable(bench_dynamics bench_dynamics.cpp)
if(TARGET coplan_kdl_support)
  target_link_libraries(bench_dynamics PRIVATE coplan_kdl_support)
else()
  # Tests not built: compile the KDL chain builder into the benchmark itself.
  target_sources(bench_dynamics PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/kdl_chain.cpp)
  target_include_directories(bench_dynamics PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(bench_dynamics PRIVATE ${orocos_kdl_LIBRARIES})
endif()
target_link_libraries(bench_dynamics PRIVATE coplan::dynamics benchmark::benchmark)

add_executable(bench_collision bench_collision.cpp)
target_link_libraries(bench_collision PRIVATE coplan::geometry benchmark::benchmark)
target_compile_definitions(bench_collision PRIVATE COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(TARGET coplan_planner)
  add_executable(bench_time_law bench_time_law.cpp)
  target_link_libraries(bench_time_law PRIVATE coplan::planner benchmark::benchmark)
endif()

if(TARGET coplan_planner)
  add_executable(bench_verification bench_verification.cpp)
  target_link_libraries(bench_verification PRIVATE coplan::planner benchmark::benchmark)
  target_compile_definitions(bench_verification PRIVATE COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(TARGET coplan_planner)
  add_executable(bench_topp bench_topp.cpp)
  target_link_libraries(bench_topp PRIVATE coplan::planner benchmark::benchmark)
  target_compile_definitions(bench_topp PRIVATE COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_executable(topp_comparison topp_comparison.cpp)
  target_link_libraries(topp_comparison PRIVATE coplan::planner)
endif()
