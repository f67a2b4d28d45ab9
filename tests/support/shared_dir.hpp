#pragma once
// The shared reference folder of the tests: $COPLAN_SHARED, else ../shared next to the source
// tree (MotionBenchMaker problems, the Panda's and the UR5's URDF, SRDF and meshes). Tests that
// need it skip when it is missing.
#include <cstdlib>
#include <filesystem>

namespace coplan::test {
inline std::filesystem::path sharedDir() {
  if (const char* e = std::getenv("COPLAN_SHARED")) return e;
  return std::filesystem::path(COPLAN_SOURCE_DIR).parent_path() / "shared";
}
}  // namespace coplan::test
