cmake_minimum_required(VERSION 3.16)
project(coplan VERSION 0.1.0 LANGUAGES CXX)

option(COPLAN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(COPLAN_BUILD_BENCHMARKS "Build the Google Benchmark microbenchmarks (needs KDL)" ON)
option(COPLAN_BUILD_CLI "Build the coplan command-line tool" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(GNUInstallDirs)

# Dependencies, all from Debian packages (scripts/install-deps.sh).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(ompl REQUIRED)
find_package(fcl REQUIRED)
find_package(assimp REQUIRED)
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)

add_compile_options(-Wall -Wextra)

add_subdirectory(geometry)
add_subdirectory(dynamics)
add_subdirectory(planner)
if(COPLAN_BUILD_CLI)
  add_subdirectory(cli)
endif()

if(COPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COPLAN_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# ---- install / export: find_package(coplan) ---------------------------------
include(CMakePackageConfigHelpers)
install(EXPORT coplanTargets NAMESPACE coplan:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coplan)
configure_package_config_file(cmake/coplanConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/coplanConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coplan)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/coplanConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/coplanConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/coplanConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coplan)
install(DIRECTORY robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/coplan/robots)
install(DIRECTORY meshes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/coplan/meshes)
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/coplan/scenes)
