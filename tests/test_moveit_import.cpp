// MoveIt YAML import: primitives, poses (object pose ∘ primitive pose, quaternion [x, y, z, w]),
// cylinder [height, radius], start state by name (fingers ignored), joint goal; the written
// coplan scene loads back to the same world geometry; malformed inputs name file and element;
// every MotionBenchMaker problem of the shared folder imports (when the folder is present).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "shared_dir.hpp"
#include "coplan/geometry/kinematics.hpp"
#include "coplan/geometry/moveit_import.hpp"
#include "coplan/geometry/robot_io.hpp"

namespace coplan {
namespace {

namespace fs = std::filesystem;

const char* kScene = R"(robot_model_name: panda
robot_state:
  joint_state:
    name: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7, panda_finger_joint1, panda_finger_joint2]
    position: [0, 0, 0, -1.5, 0, 1.5, 0, 0.04, 0.04]
world:
  collision_objects:
    - id: board
      primitives:
        - type: box
          dimensions: [0.4, 0.6, 0.02]
      primitive_poses:
        - position: [0.6, 0.1, 0.3]
          orientation: [0, 0, 0.7071067811865476, 0.7071067811865476]
    - id: can
      pose:
        position: {x: 0.5, y: -0.4, z: 0.1}
        orientation: {x: 0, y: 0, z: 0, w: 1}
      primitives:
        - type: cylinder
          dimensions: [0.2, 0.05]
        - type: sphere
          dimensions: [0.07]
      primitive_poses:
        - position: [0, 0, 0.1]
          orientation: [0, 0, 0, 1]
        - position: [0, 0, 0.25]
          orientation: [0.7071067811865476, 0, 0, 0.7071067811865476]
)";

const char* kRequest = R"(start_state:
  joint_state:
    name: [panda_joint7, panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_finger_joint1]
    position: [0.785, 0.1, -0.785, 0, -2.356, 0, 1.571, 0.035]
goal_constraints:
  - joint_constraints:
      - {joint_name: panda_joint1, position: 1.0}
      - {joint_name: panda_joint2, position: 0.2}
      - {joint_name: panda_joint3, position: 0.0}
      - {joint_name: panda_joint4, position: -1.5}
      - {joint_name: panda_joint5, position: 0.0}
      - {joint_name: panda_joint6, position: 1.8}
      - {joint_name: panda_joint7, position: 0.5}
allowed_planning_time: 3
planner_id: RRTConnectkConfigDefault
)";

std::string errorOf(const std::string& scene, const std::string& request) {
  try {
    parseMoveItProblem(scene, "s.yaml", request, "r.yaml");
  } catch (const ModelError& e) {
    return e.what();
  }
  return "<no ModelError thrown>";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

TEST(MoveItImport, PrimitivesPosesStartAndGoal) {
  const MoveItProblem p = parseMoveItProblem(kScene, "s.yaml", kRequest, "r.yaml");
  ASSERT_EQ(p.obstacles.size(), 2u);
  const Obstacle& board = p.obstacles[0];
  EXPECT_EQ(board.name, "board");
  ASSERT_EQ(board.shapes.size(), 1u);
  EXPECT_EQ(board.shapes[0].type, ShapeType::Box);
  EXPECT_TRUE(board.shapes[0].size.isApprox(Vec3(0.4, 0.6, 0.02)));
  const Pose T_board = board.T_world_obstacle * board.shapes[0].T_frame_shape;
  EXPECT_TRUE(T_board.translation().isApprox(Vec3(0.6, 0.1, 0.3)));
  // 90° about z: the box's x axis points along world y.
  EXPECT_NEAR((T_board.linear() * Vec3::UnitX() - Vec3::UnitY()).norm(), 0.0, 1e-12);

  const Obstacle& can = p.obstacles[1];
  ASSERT_EQ(can.shapes.size(), 2u);
  EXPECT_EQ(can.shapes[0].type, ShapeType::Cylinder);
  EXPECT_DOUBLE_EQ(can.shapes[0].length, 0.2);  // MoveIt [height, radius]
  EXPECT_DOUBLE_EQ(can.shapes[0].radius, 0.05);
  EXPECT_EQ(can.shapes[1].type, ShapeType::Sphere);
  EXPECT_DOUBLE_EQ(can.shapes[1].radius, 0.07);
  EXPECT_TRUE((can.T_world_obstacle * can.shapes[1].T_frame_shape).translation().isApprox(Vec3(0.5, -0.4, 0.35)));

  VecX start(7), goal(7);
  start << 0.1, -0.785, 0, -2.356, 0, 1.571, 0.785;  // request order differs; fingers ignored
  goal << 1.0, 0.2, 0.0, -1.5, 0.0, 1.8, 0.5;
  EXPECT_TRUE(p.start.isApprox(start));
  EXPECT_TRUE(p.goal.isApprox(goal));
  EXPECT_DOUBLE_EQ(p.allowed_planning_time, 3.0);
  EXPECT_EQ(p.planner_id, "RRTConnectkConfigDefault");
}

TEST(MoveItImport, WrittenSceneLoadsBackToTheSameWorldGeometry) {
  const MoveItProblem p = parseMoveItProblem(kScene, "s.yaml", kRequest, "r.yaml");
  const fs::path file = fs::temp_directory_path() / ("coplan_moveit_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream f(file);
    f << moveItSceneYaml(p);
  }
  const Scene s = loadScene(file.string());
  fs::remove(file);
  ASSERT_EQ(s.collision.robots.size(), 1u);
  EXPECT_EQ(s.collision.robots[0].model.dof(), 7);
  EXPECT_TRUE(s.start().isApprox(p.start, 1e-15));
  ASSERT_TRUE(s.goalJoints().has_value());
  EXPECT_TRUE(s.goalJoints()->isApprox(p.goal, 1e-15));
  EXPECT_DOUBLE_EQ(s.task.planner.time_limit, 3.0);
  ASSERT_EQ(s.collision.obstacles.size(), p.obstacles.size());
  for (std::size_t i = 0; i < p.obstacles.size(); ++i) {
    const Obstacle& a = p.obstacles[i];
    const Obstacle& b = s.collision.obstacles[i];
    EXPECT_EQ(a.name, b.name);
    ASSERT_EQ(a.shapes.size(), b.shapes.size());
    for (std::size_t k = 0; k < a.shapes.size(); ++k) {
      const Pose Ta = a.T_world_obstacle * a.shapes[k].T_frame_shape;
      const Pose Tb = b.T_world_obstacle * b.shapes[k].T_frame_shape;
      EXPECT_LT((Ta.matrix() - Tb.matrix()).cwiseAbs().maxCoeff(), 1e-12) << a.name << " shape " << k;
      EXPECT_EQ(a.shapes[k].type, b.shapes[k].type);
      EXPECT_DOUBLE_EQ(a.shapes[k].radius, b.shapes[k].radius);
      EXPECT_DOUBLE_EQ(a.shapes[k].length, b.shapes[k].length);
      EXPECT_TRUE(a.shapes[k].size == b.shapes[k].size);
    }
  }
  // The direct path gives the same scene.
  const Scene d = moveItScene(p);
  EXPECT_EQ(d.collision.obstacles.size(), s.collision.obstacles.size());
}

TEST(MoveItImport, MalformedInputsNameFileAndElement) {
  struct Case {
    std::string scene, request, expect;
  };
  const std::string S = kScene, R = kRequest;
  const std::vector<Case> cases = {
      {replaced(S, "dimensions: [0.2, 0.05]", "dimensions: [0.2]"), R, "s.yaml: line 21: collision object 'can'.primitives[0].dimensions [height, radius]: expected 2 numbers, got 1"},
      {replaced(S, "type: sphere", "type: cone"), R, "collision object 'can'.primitives[1].type: unsupported primitive 'cone'"},
      {replaced(S, "orientation: [0, 0, 0, 1]", "orientation: [0, 0, 0, 2]"), R, "not a unit quaternion"},
      {replaced(S, "dimensions: [0.07]", "dimensions: [-0.07]"), R, "sphere radius must be positive"},
      {replaced(S, "dimensions: [0.07]", "dimensions: [.nan]"), R, "dimensions [radius][0]: not finite"},
      {replaced(S, "    - id: board\n", "    - id: board\n      meshes: [{}]\n"), R, "collision object 'board'.meshes: not supported"},
      {replaced(S, "robot_model_name: panda", "robot_model_name: kuka_iiwa"), R, "s.yaml: line 1: robot_model_name: 'kuka_iiwa': no bundled robot"},
      // The UR5 problem's robot is bundled, but these are Panda joint names.
      {replaced(S, "robot_model_name: panda", "robot_model_name: ur5_robotiq85"), R, "no position for shoulder_pan_joint (a joint of robot 'ur5')"},
      {S, replaced(R, "position: [0.785, 0.1,", "position: [0.1,"), "r.yaml: line 3: start_state.joint_state: 8 names but 7 positions"},
      {S, replaced(R, "{joint_name: panda_joint4, position: -1.5}", "{joint_name: panda_joint4, position: abc}"), "r.yaml: line 10: goal_constraints[0].joint_constraints[3].position: 'abc' is not a number"},
      {S, replaced(R, "{joint_name: panda_joint7, position: 0.5}", "{joint_name: panda_joint6, position: 0.5}"), "duplicate constraint on panda_joint6"},
      {S, replaced(R, "{joint_name: panda_joint7, position: 0.5}", "{joint_name: panda_joint7, position: 0.5}\n      - {joint_name: elbow, position: 1}"), "unknown joint 'elbow' (neither a joint of robot 'panda' nor in the start state)"},
      {S, "start_state: {}\n", "r.yaml: line 1: goal_constraints: missing"},
      {S, "- [1, 2]\n", "r.yaml: expected a map at the top level"},
      {S + "  bad: [\n", R, "s.yaml: YAML error"},
  };
  for (const Case& c : cases) {
    const std::string e = errorOf(c.scene, c.request);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << e;
  }
  // Start without some arm joint (scene robot_state removed too).
  const std::string no_state = S.substr(S.find("world:"));
  const std::string e = errorOf(no_state, replaced(R, "panda_joint7, panda_joint1", "panda_finger_joint2, panda_joint1"));
  EXPECT_NE(e.find("no position for panda_joint7"), std::string::npos) << e;
  // Missing files name the file.
  try {
    loadMoveItProblem("/nonexistent/scene.yaml", "/nonexistent/request.yaml");
    ADD_FAILURE() << "no ModelError";
  } catch (const ModelError& ex) {
    EXPECT_NE(std::string(ex.what()).find("/nonexistent/scene.yaml"), std::string::npos) << ex.what();
  }
}

using coplan::test::sharedDir;

TEST(MoveItImport, EveryMotionBenchMakerProblemImports) {
  const fs::path root = sharedDir() / "benchmarks/motionbenchmaker/panda";
  if (!fs::is_directory(root)) GTEST_SKIP() << root << " not present";
  int ok = 0, outside_limits = 0, families = 0;
  for (const auto& fam : fs::directory_iterator(root)) {
    if (!fam.is_directory()) continue;
    ++families;
    for (const auto& f : fs::directory_iterator(fam.path())) {
      const std::string name = f.path().filename().string();
      if (name.rfind("scene", 0) != 0) continue;
      const fs::path req = fam.path() / ("request" + name.substr(5));
      SCOPED_TRACE(f.path().string());
      const MoveItProblem p = loadMoveItProblem(f.path().string(), req.string());
      EXPECT_FALSE(p.obstacles.empty());
      try {
        const Scene s = moveItScene(p);
        const CollisionModel model(s.collision, s.source);
        CollisionWorkspace ws(model);
        EXPECT_TRUE(isCollisionFree(model, ws, s.start()));
        EXPECT_TRUE(isCollisionFree(model, ws, *s.goalJoints()));
        ++ok;
      } catch (const ModelError& e) {
        // A goal outside the Panda's published (soft) joint limits: reported, not malformed.
        EXPECT_NE(std::string(e.what()).find("outside its limits"), std::string::npos) << e.what();
        ++outside_limits;
      }
    }
  }
  EXPECT_EQ(families, 7);
  EXPECT_GE(ok, 100);
  EXPECT_LE(outside_limits, 2);
}

// The UR5 problems map onto the bundled ur5 by robot_model_name (ur5_robotiq85), its six joints by
// name; the gripper joints of the start states are held (fixed in the UR5's URDF) and listed.
TEST(MoveItImport, EveryUr5MotionBenchMakerProblemImportsOntoTheBundledUr5) {
  const fs::path root = sharedDir() / "benchmarks/motionbenchmaker/ur5";
  if (!fs::is_directory(root)) GTEST_SKIP() << root << " not present";
  int ok = 0, families = 0;
  for (const auto& fam : fs::directory_iterator(root)) {
    if (!fam.is_directory()) continue;
    ++families;
    for (const auto& f : fs::directory_iterator(fam.path())) {
      const std::string name = f.path().filename().string();
      if (name.rfind("scene", 0) != 0) continue;
      const fs::path req = fam.path() / ("request" + name.substr(5));
      SCOPED_TRACE(f.path().string());
      const MoveItProblem p = loadMoveItProblem(f.path().string(), req.string());
      EXPECT_EQ(p.robot, "ur5");
      EXPECT_EQ(p.robot_model_name, "ur5_robotiq85");
      ASSERT_EQ(p.joints.size(), 6u);
      EXPECT_EQ(p.joints[0], "shoulder_pan_joint");
      EXPECT_EQ(p.held_joints.size(), 6u);  // robotiq_85_* joints
      const std::string text = moveItSceneYaml(p);
      EXPECT_NE(text.find("# Held fixed as in the robot file"), std::string::npos);
      // Validated (start and goal within the UR5's limits, collision model built) for the first
      // problem of each family; all 105 start and goal states are checked against the meshes in
      // test_ur5_geometry.
      if (name == "scene0001.yaml") {
        const Scene s = moveItScene(p);
        EXPECT_EQ(s.collision.robots.at(0).model.dof(), 6);
      }
      EXPECT_TRUE(withinLimits(loadRobot("ur5"), p.start));
      EXPECT_TRUE(withinLimits(loadRobot("ur5"), p.goal));
      ++ok;
    }
  }
  EXPECT_EQ(families, 7);
  EXPECT_EQ(ok, 105);
}

// With a URDF as the robot, the held start-state joints become the scene's joint_values (passed
// to the URDF import); a robot file cannot take them.
TEST(MoveItImport, UrdfRobotGetsTheHeldJointsAsJointValues) {
  const fs::path ref = sharedDir() / "reference/ur5/ur5.urdf";
  const fs::path dir = sharedDir() / "benchmarks/motionbenchmaker/ur5/box_ur5";
  if (!fs::exists(ref) || !fs::is_directory(dir)) GTEST_SKIP() << "shared UR5 data not present";
  const MoveItProblem p =
      loadMoveItProblem((dir / "scene0001.yaml").string(), (dir / "request0001.yaml").string(), ref.string());
  EXPECT_EQ(p.robot, fs::absolute(ref).lexically_normal().string());
  EXPECT_EQ(p.instance, "ur5_robotiq85");
  const std::string text = moveItSceneYaml(p);
  EXPECT_NE(text.find("    joint_values: {robotiq_85_left_inner_knuckle_joint: 0,"), std::string::npos) << text;
  const Scene s = moveItScene(p);
  EXPECT_EQ(s.collision.robots.at(0).model.dof(), 6);
  // A held joint the URDF does not have is an error of the scene's joint_values.
  std::string bad = text;
  bad.replace(bad.find("robotiq_85_left_inner_knuckle_joint"), 35, "no_such_joint");
  try {
    parseScene(bad, "s.yaml");
    ADD_FAILURE() << "no ModelError";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("joint_values: no joint 'no_such_joint'"), std::string::npos) << e.what();
  }
  // joint_values on a robot file: rejected.
  std::string yaml_robot = text;
  yaml_robot.replace(yaml_robot.find("robot: \""), std::string("robot: \"").size() + p.robot.size() + 1, "robot: ur5");
  try {
    parseScene(yaml_robot, "s.yaml");
    ADD_FAILURE() << "no ModelError";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("joint_values: only for a URDF robot"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace coplan
