#pragma once
// Start and goal states of a MotionBenchMaker problem set against a robot's real meshes: shared
// by tests/test_panda_geometry.cpp and tests/test_ur5_geometry.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "coplan/geometry/collision.hpp"
#include "coplan/geometry/kinematics.hpp"
#include "coplan/geometry/moveit_import.hpp"
#include "coplan/geometry/robot_description.hpp"

namespace coplan::test {

struct MbmStates {
  int problems = 0, states = 0, outside_limits = 0;
  std::vector<std::string> colliding;  ///< "family/sceneNNNN.yaml start|goal: pairs"
};

/// Every sceneNNNN.yaml + requestNNNN.yaml under root's family directories: the start and goal
/// states checked with CheckLevel::Exact (the meshes as given) on the robot, built without the
/// scene validation (so a state outside the limits is still checked, and counted); the cascade
/// must agree. place_base: put the robot at the problem's base pose. on_problem: extra checks.
inline MbmStates checkMbmStates(const std::filesystem::path& root, const RobotDescription& d, const std::string& name,
                                bool place_base, const std::function<void(const MoveItProblem&)>& on_problem = {}) {
  namespace fs = std::filesystem;
  MbmStates out;
  for (const auto& fam : fs::directory_iterator(root)) {
    if (!fam.is_directory()) continue;
    for (const auto& f : fs::directory_iterator(fam.path())) {
      const std::string file = f.path().filename().string();
      if (file.rfind("scene", 0) != 0) continue;
      const fs::path req = fam.path() / ("request" + file.substr(5));
      ++out.problems;
      const MoveItProblem p = loadMoveItProblem(f.path().string(), req.string());
      if (on_problem) on_problem(p);
      CollisionScene cs;
      RobotInstance ri{name, d.model, d.geometry};
      if (place_base) ri.model.T_world_base = p.T_world_base;
      cs.robots.push_back(ri);
      cs.obstacles = p.obstacles;
      const CollisionModel model(cs, f.path().string());
      CollisionWorkspace ws(model);
      for (const auto& [which, q] : {std::pair<const char*, VecX>{"start", p.start}, {"goal", p.goal}}) {
        ++out.states;
        if (!withinLimits(ri.model, q)) ++out.outside_limits;
        CollisionRequest exact;
        exact.level = CheckLevel::Exact;
        exact.stop_at_first = false;
        CollisionResult r;
        const bool hit = checkCollision(model, ws, q, exact, r);
        EXPECT_EQ(hit, !isCollisionFree(model, ws, q)) << "cascade and exact disagree";
        if (hit) {
          std::string pairs;
          for (const auto& e : r.pairs) pairs += " " + model.elementName(e.a) + "-" + model.elementName(e.b);
          out.colliding.push_back(fam.path().filename().string() + "/" + file + " " + which + ":" + pairs);
        }
      }
    }
  }
  return out;
}

}  // namespace coplan::test
