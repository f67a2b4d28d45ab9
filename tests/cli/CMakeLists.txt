# End-to-end tests of the coplan executable: each test runs it (posix_spawn), and checks the
# exit code, stdout and stderr; numeric outputs are compared with the library's own answers.
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(GoogleTest)

add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE coplan::planner nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_cli PRIVATE
  COPLAN_EXE="$<TARGET_FILE:coplan>"
  COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_cli coplan)
gtest_discover_tests(test_cli TEST_PREFIX "cli." DISCOVERY_TIMEOUT 60)

# Hostile input and atomic outputs (issues 11, 15), end to end.
add_executable(test_hostile test_hostile.cpp)
target_link_libraries(test_hostile PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_hostile PRIVATE
  COPLAN_EXE="$<TARGET_FILE:coplan>"
  COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_hostile coplan)
gtest_discover_tests(test_hostile TEST_PREFIX "cli." DISCOVERY_TIMEOUT 60)

# The CLI's output writers as a library unit (plot escaping, UTF-8 cleaning, non-finite check).
add_executable(test_cli_outputs test_outputs.cpp
  ${PROJECT_SOURCE_DIR}/cli/outputs.cpp ${PROJECT_SOURCE_DIR}/cli/parse.cpp ${PROJECT_SOURCE_DIR}/cli/format.cpp)
target_include_directories(test_cli_outputs PRIVATE ${PROJECT_SOURCE_DIR}/cli)
target_link_libraries(test_cli_outputs PRIVATE coplan::planner nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_cli_outputs PRIVATE COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_cli_outputs TEST_PREFIX "cli." DISCOVERY_TIMEOUT 60)

# Clear errors for a new user's mistakes (issue 11), end to end.
add_executable(test_errors test_errors.cpp)
target_link_libraries(test_errors PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_errors PRIVATE
  COPLAN_EXE="$<TARGET_FILE:coplan>"
  COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_errors coplan)
gtest_discover_tests(test_errors TEST_PREFIX "cli." DISCOVERY_TIMEOUT 60)

# view.html in headless Chromium (issue 12): tests/viewer/drive_view.cjs with playwright-core
# from scripts/viewer; skipped when chromium is not installed.
add_executable(test_view test_view.cpp)
target_link_libraries(test_view PRIVATE coplan::geometry nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_view PRIVATE
  COPLAN_EXE="$<TARGET_FILE:coplan>"
  COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  COPLAN_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(test_view coplan)
gtest_discover_tests(test_view TEST_PREFIX "cli." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
