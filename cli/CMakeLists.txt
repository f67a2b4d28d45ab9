find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(coplan
  main.cpp
  common.cpp
  parse.cpp
  format.cpp
  robots.cpp
  dynamics.cpp
  fk.cpp
  ik.cpp
  check.cpp
  outputs.cpp
  plan_and_verify.cpp
  import_moveit.cpp
  import_urdf.cpp
  benchmark.cpp
  planners.cpp)
target_link_libraries(coplan PRIVATE coplan::dynamics coplan::planner CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(coplan PRIVATE COPLAN_VERSION="${PROJECT_VERSION}")

install(TARGETS coplan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
