#pragma once
// Geometric joint-space planning with OMPL over the stacked configuration of a CollisionModel's
// robots (SPEC §5 path search; thesis 3.3, 3.7). OMPL stays inside the library: this header
// exposes plain request/result types. docs/planning.md documents planners, parameters, seeds
// and the motion validator.
//
// Configurations are stacked as in CollisionModel: q = [q_robot0; q_robot1; ...].

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "coplan/geometry/collision.hpp"
#include "coplan/geometry/inverse_kinematics.hpp"

namespace coplan::planner {

/// Expected outcomes of a planning query (misuse throws instead).
enum class PlanStatus {
  Solved,           ///< exact path from start to a goal configuration
  NoPath,           ///< no path within the time limit (an approximate one is not returned)
  InvalidStart,     ///< start outside the joint limits or in collision
  InvalidGoal,      ///< goal configuration outside the limits or in collision (all IK solutions)
  UnreachableGoal,  ///< pose goal: inverse kinematics found no solution within the limits
};
const char* toString(PlanStatus s);

/// How OMPL checks the straight joint-space segment between two states.
enum class MotionCheck {
  /// coplan's checkMotion with MotionResolution::Certified (default): a segment is accepted
  /// only when proven to keep every point farther than collision.margin + 0.1 mm from contact
  /// (clearance lower bounds and per-body displacement bounds; docs/collision.md).
  Certified,
  /// coplan's checkMotion with MotionResolution::DisplacementBound: no point of any body moves
  /// more than `clearance` (m) between two checked states (docs/collision.md).
  DisplacementBound,
  /// OMPL's DiscreteMotionValidator: states every `resolution` × maxExtent() in joint space.
  FixedResolution,
};
const char* toString(MotionCheck m);

/// Grasp-point pose goal for one robot, solved by inverse kinematics into several distinct
/// joint solutions (seeded restarts) that form an OMPL GoalStates region. The other robots'
/// goal joints are their start joints.
struct PoseGoal {
  int robot = 0;                          ///< robot index in the CollisionModel
  Pose T_world_target = Pose::Identity();  ///< W_T_PS wanted
  int max_solutions = 8;                  ///< distinct collision-free solutions kept (>= 1)
  int attempts = 32;                      ///< solveIk calls (first seeded at the start joints)
  double distinct_tolerance = 1e-3;       ///< rad/m: solutions closer than this (max norm) are one
  IkOptions ik;                           ///< position_only for arms with < 6 joints
};

struct PlanningRequest {
  VecX start;                              ///< stacked, size model.dof()
  /// Joint goal (stacked, size model.dof()); ignored when use_pose_goal.
  VecX goal;
  bool use_pose_goal = false;
  PoseGoal pose_goal;

  std::string planner = "RRTConnect";      ///< one of plannerNames()
  std::map<std::string, std::string> params;  ///< planner parameters by OMPL name (e.g. range)
  /// Seed of OMPL's global RNG (ompl::RNG::setSeed) and of the IK restarts; 0 leaves OMPL's
  /// seed alone. Reproducibility limits: docs/planning.md §Seeds.
  std::uint32_t seed = 1;
  double time_limit = 5.0;                 ///< s, planning only (simplification not included)
  /// false: stop at the first solution (cost threshold +inf) even for asymptotically optimal
  /// planners; true: optimal planners use the whole time limit to improve path length.
  bool anytime = false;
  bool simplify = true;                    ///< shortcut, then smooth (PathSimplifier)
  bool smooth = true;                      ///< B-spline smoothing after shortcutting

  MotionCheck motion_check = MotionCheck::Certified;
  /// m, DisplacementBound step c. With DisplacementBound every accepted state keeps a clearance
  /// of c/2 (the collision margin is raised to c/2), so every accepted segment is
  /// collision-free. Not used by Certified, whose states need only keep collision.margin.
  double clearance = 0.01;
  /// Certified: a segment needing more checked states than this is rejected (bounds the work
  /// near contact).
  int max_motion_states = 20000;
  double resolution = 0.01;   ///< FixedResolution: fraction of maxExtent()
  /// Pair classes and level of every state check; collision.margin (m, default 0) is the
  /// clearance every accepted state (and, with Certified, every point of every accepted
  /// segment) keeps.
  CollisionRequest collision;
  bool ompl_log = false;      ///< let OMPL print its messages (off: silenced during plan())

  /// Throws std::invalid_argument for wrong sizes, non-finite numbers, a non-positive time
  /// limit, clearance or resolution, an unknown planner or robot index.
  void validate(const CollisionModel& model) const;
};

struct PlanResult {
  PlanStatus status = PlanStatus::NoPath;
  std::string planner;
  std::string message;             ///< why, for anything but Solved (names pairs, joints)
  double planning_time = 0.0;      ///< s, OMPL solve()
  double simplification_time = 0.0;  ///< s
  double ik_time = 0.0;            ///< s, pose goal only
  std::vector<VecX> waypoints;     ///< stacked, start first, goal last (Solved only)
  std::vector<VecX> goal_configurations;  ///< the joint goals planned to (IK solutions or goal)
  long validity_checks = 0;        ///< state validity checker calls
  long motion_checks = 0;          ///< motion validator calls
  long motion_states = 0;          ///< states checked inside motion validator calls
  double path_length = 0.0;        ///< joint-space length of the returned path (rad/m)
};

/// Names accepted by PlanningRequest::planner, in a fixed order.
const std::vector<std::string>& plannerNames();
/// The planner's OMPL parameter names (e.g. "range", "goal_bias"); throws for an unknown planner.
std::vector<std::string> plannerParameterNames(const std::string& planner);

/// Plans from request.start to the goal. Throws std::invalid_argument on misuse
/// (request.validate), unknown planners or parameter names (the message lists the valid ones)
/// and values OMPL rejects. Expected failures come back in PlanResult::status.
PlanResult plan(const CollisionModel& model, const PlanningRequest& request);

/// Joint limits and collision at q (stacked). Returns "" when valid, else the reason
/// ("joint 'planar4/j2' = 5 outside [-1.57, 4.71]", "collision planar4/link1 - wall").
std::string stateProblem(const CollisionModel& model, CollisionWorkspace& ws, const VecX& q,
                         const CollisionRequest& request = {});

}  // namespace coplan::planner
