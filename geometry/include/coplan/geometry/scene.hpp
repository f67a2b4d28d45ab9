#pragma once
// Scene files (YAML, docs/scene-format.md): robots with their collision geometry and base
// poses, obstacles, an optional carried object (SPEC §4), allowed-collision pairs, and the
// task (start, goal, planner and time-law settings) as plain data for the planner module.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "coplan/geometry/collision.hpp"

namespace coplan {

/// Goal of one robot: a joint configuration, or a grasp-point pose W_T_PS in the world.
struct RobotGoal {
  enum class Kind { None, Joints, Pose };
  Kind kind = Kind::None;
  VecX q;                         ///< Kind::Joints
  Pose T_world_tool = Pose::Identity();  ///< Kind::Pose (from xyz + rpy)
};

struct RobotTask {
  std::string robot;  ///< instance name
  VecX start;         ///< size dof; empty when the file gives none
  RobotGoal goal;
};

struct PlannerSettings {
  std::string name = "RRTConnect";
  double time_limit = 5.0;  ///< s
  std::uint64_t seed = 1;
  bool simplify = true;
  std::map<std::string, std::string> params;  ///< planner parameters by OMPL name, values as written
};

struct TimeLawSettings {
  std::string name = "trapezoid";    ///< linear, cubic, quintic, bang-bang, trapezoid, actuator
  std::string path = "point-to-point";  ///< point-to-point | blend
  double sample_rate = 1000.0;       ///< Hz
};

/// Load carried by a robot at its grasp point, derived from the scene's object.
struct Payload {
  std::string robot;       ///< carrying instance
  double mass = 0.0;       ///< kg
  Vec3 com = Vec3::Zero();  ///< centre of gravity in the object frame (m)
  Mat3 inertia_com = Mat3::Zero();  ///< about the centre of gravity, object axes (kg m^2)
  Pose T_object_grasp = Pose::Identity();  ///< grasp used, in the object frame [2.45]
};

/// Object task of a cooperative scene (several carriers): start and goal poses W_T_object and
/// the limits of its motion along the planned path (docs/cooperative.md §Cooperative planning).
struct ObjectTask {
  std::optional<Pose> start;  ///< absent: from the first carrier's start joints [2.50]
  std::optional<Pose> goal;   ///< required for cooperative planning
  Vec3 reference = Vec3::Zero();  ///< point of the object (object frame, m) moved straight between waypoints
  double v_max = 0.25;  ///< m/s, reference point
  double a_max = 0.5;   ///< m/s^2
  double w_max = 1.0;   ///< rad/s
  double wd_max = 2.0;  ///< rad/s^2
};

struct Task {
  std::vector<RobotTask> robots;  ///< one per scene robot, in scene order
  PlannerSettings planner;
  TimeLawSettings time_law;
  std::optional<Payload> payload;  ///< present when the scene's object is carried by one robot
  std::optional<ObjectTask> object;  ///< `task.object`, cooperative scenes
};

/// One robot holding the object: at grasp `grasp`, rigidly (force and moment) or as a ball
/// joint (force only; the arm's tool orientation is then free).
struct ObjectCarrier {
  std::string robot;  ///< instance name
  std::string grasp;  ///< grasp name
  bool rigid = true;
};

/// The manipulated object as described in the file (SPEC §4); its collision part is
/// Scene::collision.object when it is carried.
struct SceneObject {
  std::string name;
  std::vector<Shape> shapes;            ///< object frame
  std::vector<BoundingSphere> spheres;  ///< given or empty (computed by CollisionModel)
  BoundingSphere bounding_sphere;       ///< given, else enclosing the shapes
  double mass = 0.0;
  Vec3 com = Vec3::Zero();
  Mat3 inertia_com = Mat3::Zero();
  std::vector<std::pair<std::string, Pose>> grasps;  ///< name -> object_T_grasp
  std::string carried_by;  ///< instance name, empty: not carried (then placed at `pose`); = carriers[0]
  std::string grasp;       ///< grasp name used by the carrier; = carriers[0]
  /// Every carrier (one for `carried_by: NAME`); the collision model attaches the object to the
  /// first, and the other carriers' last bodies are allowed to touch it.
  std::vector<ObjectCarrier> carriers;
  Pose T_world_object = Pose::Identity();  ///< when not carried: a static obstacle
};

struct Scene {
  std::string source;  ///< file path (messages)
  std::string name, description;
  CollisionScene collision;
  std::optional<SceneObject> object;
  Task task;
  /// Defaults the scene relies on that its author may not expect (a robot file without
  /// `geometry:` gets rodGeometry's 5 % rods), one sentence each; plan-and-verify prints them
  /// on stderr and records them in report.json.
  std::vector<std::string> warnings;

  /// Stacked start configuration [q_robot0; q_robot1; ...] (robots without start: zeros).
  VecX start() const;
  /// Stacked joint goal; std::nullopt when some robot's goal is a pose or missing.
  std::optional<VecX> goalJoints() const;
  int robotIndex(const std::string& instance) const;  ///< -1 when unknown
  /// The object is held by two or more robots (cooperative planning).
  bool cooperative() const { return object && object->carriers.size() >= 2; }

  /// Throws ModelError "source: element: problem": duplicate or empty names, non-finite or
  /// non-orthonormal poses, invalid shapes, start/goal of the wrong size or outside the joint
  /// limits, unknown robots in the task or object, an unknown grasp, bad planner/time-law
  /// settings, and everything CollisionModel rejects (it is built once here).
  void validate() const;
};

/// Parses a scene's text; relative robot-file and mesh paths resolve against base_dir.
/// Unknown keys, wrong types, non-finite numbers, unknown robots, missing or bad mesh files
/// throw ModelError naming `source`, the line and the element. The result is validated.
Scene parseScene(const std::string& text, const std::string& source, const std::string& base_dir = "");

/// Reads, parses and validates a scene file (paths relative to its directory).
Scene loadScene(const std::string& path);

}  // namespace coplan
