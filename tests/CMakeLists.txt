find_package(GTest REQUIRED)
find_package(orocos_kdl REQUIRED)

# KDL chain built from a coplan model: the independent answer for dynamics tests and benchmarks.
add_library(coplan_kdl_support STATIC support/kdl_chain.cpp)
target_include_directories(coplan_kdl_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(coplan_kdl_support PUBLIC coplan::geometry ${orocos_kdl_LIBRARIES})

# KDL is linked only into the dynamics/kinematics cross-check tests: KDL and OMPL export the
# same Eigen template instantiations with incompatible layouts, and a binary that loads KDL
# before OMPL crashes in OMPL's informed samplers (InformedRRTstar, BITstar, ...).
function(coplan_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE coplan::dynamics GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             COPLAN_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

include(GoogleTest)
coplan_test(test_robot_io)
coplan_test(test_kinematics)
target_link_libraries(test_kinematics PRIVATE coplan_kdl_support)
coplan_test(test_inverse_kinematics)
coplan_test(test_newton_euler)
target_link_libraries(test_newton_euler PRIVATE coplan_kdl_support)
# COPLAN_SIMD narrows rneaBatch's instruction set; read once per process, so one process each.
foreach(isa scalar sse2)
  add_test(NAME NewtonEuler.SimdEnvironmentVariable.${isa}
           COMMAND test_newton_euler --gtest_filter=NewtonEuler.SimdEnvironmentVariableNarrowsTheChoice)
  set_tests_properties(NewtonEuler.SimdEnvironmentVariable.${isa} PROPERTIES ENVIRONMENT COPLAN_SIMD=${isa})
endforeach()
coplan_test(test_urdf_import)
target_link_libraries(test_urdf_import PRIVATE coplan_kdl_support urdfdom::urdfdom_model)  # the test's independent URDF path
if(TARGET coplan)
  target_compile_definitions(test_urdf_import PRIVATE COPLAN_EXE="$<TARGET_FILE:coplan>")
  add_dependencies(test_urdf_import coplan)
endif()
if(TARGET coplan_planner AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_time_law.cpp)
  coplan_test(test_time_law)
  target_link_libraries(test_time_law PRIVATE coplan::planner)
endif()
foreach(t test_planner test_verification test_scene test_cartesian test_object_dynamics test_load_distribution test_moveit_import test_benchmark test_cooperative test_cooperative_topp test_certified test_topp test_double_s)
  if(TARGET coplan_planner AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cpp)
    coplan_test(${t})
    target_link_libraries(${t} PRIVATE coplan::planner)
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_collision.cpp)
  coplan_test(test_collision)
endif()
coplan_test(test_panda_geometry)
find_package(nlohmann_json 3 REQUIRED)
coplan_test(test_three_export)  # the viewer's geometry export (issue 12)
target_link_libraries(test_three_export PRIVATE nlohmann_json::nlohmann_json)
coplan_test(test_ur5_geometry)

if(COPLAN_BUILD_CLI)
  add_subdirectory(cli)
endif()

# find_package(coplan) from a consumer project, against a staged install of this build. The
# consumer gets this build's compiler and linker flags: static libraries built with sanitizers
# (scripts/sanitize.sh) link only into a program built with them too.
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DCOPLAN_BINARY_DIR=${PROJECT_BINARY_DIR}
    "-DCONSUMER_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DCONSUMER_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
# The same consumer built with -march=native (AVX/AVX-512 where the machine has them), against
# the library built without: Eigen's alignment must not differ between the two (issue 11).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native COPLAN_HAS_MARCH_NATIVE)
if(COPLAN_HAS_MARCH_NATIVE)
  add_test(NAME consumer_find_package_native
    COMMAND ${CMAKE_COMMAND}
      -DCOPLAN_BINARY_DIR=${PROJECT_BINARY_DIR}
      -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_native_work
      "-DCONSUMER_CXX_FLAGS=${CMAKE_CXX_FLAGS} -march=native"
      "-DCONSUMER_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
endif()

# Generator of the provable sphere covers written into robot files (robots/panda.yaml);
# not installed: ./build/tests/coplan_sphere_cover robots/panda.yaml --body 7=48 --write
add_executable(coplan_sphere_cover ${PROJECT_SOURCE_DIR}/scripts/sphere_cover.cpp)
target_link_libraries(coplan_sphere_cover PRIVATE coplan::geometry)
