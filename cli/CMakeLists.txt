find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The viewer's page template, embedded; three.js is inlined from the npm package at run time
# (scripts/viewer, installed by scripts/install-deps.sh; COPLAN_THREE_DIR overrides).
set(COPLAN_VIEW_TEMPLATE ${CMAKE_CURRENT_BINARY_DIR}/view_template.cpp)
add_custom_command(
  OUTPUT ${COPLAN_VIEW_TEMPLATE}
  COMMAND ${CMAKE_COMMAND} -DOUT=${COPLAN_VIEW_TEMPLATE} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/viewer/view.html
          -DNAME=kViewTemplate -DNAMESPACE=coplan::cli -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/view.html ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the viewer's page template"
  VERBATIM)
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
  planners.cpp
  view.cpp
  viewer.cpp
  ${COPLAN_VIEW_TEMPLATE})
target_link_libraries(coplan PRIVATE coplan::dynamics coplan::planner CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(coplan PRIVATE COPLAN_VERSION="${PROJECT_VERSION}")

# Only viewer.cpp sees the three.js paths (ccache shares the other objects between checkouts).
set(COPLAN_THREE_SOURCE_DIR ${PROJECT_SOURCE_DIR}/scripts/viewer/node_modules/three)
set_source_files_properties(viewer.cpp PROPERTIES COMPILE_DEFINITIONS
  "COPLAN_THREE_SOURCE_DIR=\"${COPLAN_THREE_SOURCE_DIR}\";COPLAN_THREE_INSTALL_DIR=\"${CMAKE_INSTALL_FULLDATADIR}/coplan/three\"")

install(TARGETS coplan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(EXISTS ${COPLAN_THREE_SOURCE_DIR}/build/three.module.min.js)
  install(FILES ${COPLAN_THREE_SOURCE_DIR}/package.json ${COPLAN_THREE_SOURCE_DIR}/LICENSE
          DESTINATION ${CMAKE_INSTALL_DATADIR}/coplan/three)
  install(FILES ${COPLAN_THREE_SOURCE_DIR}/build/three.module.min.js DESTINATION ${CMAKE_INSTALL_DATADIR}/coplan/three/build)
  install(FILES ${COPLAN_THREE_SOURCE_DIR}/examples/jsm/controls/OrbitControls.js
          DESTINATION ${CMAKE_INSTALL_DATADIR}/coplan/three/examples/jsm/controls)
endif()
