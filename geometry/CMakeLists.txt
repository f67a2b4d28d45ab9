file(GLOB COPLAN_ROBOT_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/robots/*.yaml)
set(COPLAN_EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/bundled_robots.cpp)
add_custom_command(
  OUTPUT ${COPLAN_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${COPLAN_EMBEDDED} "-DFILES=${COPLAN_ROBOT_FILES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_robots.cmake
  DEPENDS ${COPLAN_ROBOT_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_robots.cmake
  COMMENT "Embedding bundled robots"
  VERBATIM)

add_library(coplan_geometry
  src/transform.cpp
  src/robot_model.cpp
  src/validate.cpp
  src/robot_io.cpp
  src/kinematics.cpp
  src/inverse_kinematics.cpp
  src/urdf_import.cpp
  ${COPLAN_EMBEDDED})
# Collision layer (shapes, meshes, bounding spheres, FCL world); sources appear as they land.
foreach(src shapes mesh bounding_spheres collision scene moveit_import three_export)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${src}.cpp)
    target_sources(coplan_geometry PRIVATE src/${src}.cpp)
    set(COPLAN_HAS_COLLISION ON)
  endif()
endforeach()
add_library(coplan::geometry ALIAS coplan_geometry)
set_target_properties(coplan_geometry PROPERTIES EXPORT_NAME geometry OUTPUT_NAME coplan_geometry)
target_include_directories(coplan_geometry PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(coplan_geometry PUBLIC Eigen3::Eigen PRIVATE yaml-cpp fcl assimp::assimp)
# URDF import (urdf_import.cpp): urdfdom and tinyxml2 (SRDF), private; no header of theirs is public.
target_link_libraries(coplan_geometry PRIVATE urdfdom::urdfdom_model tinyxml2::tinyxml2)
# three.js JSON export (three_export.cpp): nlohmann-json, header only, private.
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(coplan_geometry PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_compile_features(coplan_geometry PUBLIC cxx_std_17)
# Eigen's alignment is part of coplan's ABI, and its defaults follow the SIMD flags (16 bytes
# with SSE2, 32 with AVX, 64 with AVX-512): EIGEN_MAX_ALIGN_BYTES sets the layout of Pose (a
# 4x4 matrix) and other fixed-size members in public structs; the heap allocator of VecX/MatX
# (std::malloc, or Eigen's offset allocator whose blocks std::free cannot take) follows the
# SIMD default even then, so EIGEN_MALLOC_ALREADY_ALIGNED fixes it too (64-bit malloc returns
# 16-byte aligned blocks, all Eigen then assumes). Fixed here and exported, so a consumer
# built with -march=native agrees with the library; without them it crashed in free()
# (tests/consumer, consumer_find_package_native).
target_compile_definitions(coplan_geometry PUBLIC EIGEN_MAX_ALIGN_BYTES=16)
if(CMAKE_SIZEOF_VOID_P EQUAL 8)
  target_compile_definitions(coplan_geometry PUBLIC EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
# Data (meshes/) of the bundled robots and scenes: the source tree when built, else the install.
# Only robot_io.cpp needs them; keeping the other files' command lines free of absolute paths
# lets ccache share their objects between checkouts (ccache base_dir).
set_source_files_properties(src/robot_io.cpp PROPERTIES COMPILE_DEFINITIONS
  "COPLAN_DATA_DIR=\"${PROJECT_SOURCE_DIR}\";COPLAN_INSTALL_DATA_DIR=\"${CMAKE_INSTALL_FULLDATADIR}/coplan\"")

install(TARGETS coplan_geometry EXPORT coplanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
