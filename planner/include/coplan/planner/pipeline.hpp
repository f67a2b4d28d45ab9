#pragma once
// plan → time law → verification → retiming, the product's main job (issue 4). The CLI maps
// a scene file and flags onto PlanRequest and PlanAndVerifyResult onto files and exit codes.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "coplan/planner/ompl_planning.hpp"
#include "coplan/planner/trajectory.hpp"
#include "coplan/planner/verification.hpp"

namespace coplan::planner {

struct PlanRequest {
  PlanningRequest planning;  ///< start, goal, planner, params, seed, time limit, simplify
  TimeLaw law = TimeLaw::Trapezoid;
  SyncMode sync = SyncMode::Straight;
  /// Blend (default) leaves the planned polyline near the via points (the verifier checks what
  /// is actually run); when that trajectory collides, the pipeline falls back to PointToPoint.
  /// PointToPoint stops at every waypoint: with smoothing on (many waypoints) it is slow
  /// (planar4 gap scene: 33 waypoints, 12.7 s against 5.1 s blended; docs/planning.md).
  PathMode path = PathMode::Blend;
  std::vector<std::optional<Payload>> payloads;  ///< empty or one per robot
  Vec3 g_world = Vec3(0.0, 0.0, -9.81);
  VerifyOptions verify;      ///< sample rate, clearance, β
  bool retime = true;
  RetimeOptions retime_options;
};

/// Final outcome; exitCode() gives the CLI's exit code.
enum class PipelineStatus {
  Verified,                 ///< exit 0 (possibly after retiming)
  InfeasibleAfterRetiming,  ///< exit 1: a path exists but no time scaling makes it pass
  NoPath,                   ///< exit 3: no path within the time limit
  InvalidStart,             ///< exit 2
  InvalidGoal,              ///< exit 2
  UnreachableGoal,          ///< exit 2
};
const char* toString(PipelineStatus s);
int exitCode(PipelineStatus s);

struct StageTimes {
  double ik = 0.0, plan = 0.0, simplify = 0.0, time_law = 0.0, verification = 0.0, retiming = 0.0;  ///< s
  double total = 0.0;
};

struct PlanAndVerifyResult {
  PipelineStatus status = PipelineStatus::NoPath;
  std::string message;
  PlanResult plan;
  Trajectory trajectory;        ///< final (retimed) trajectory; empty unless a path was found
  VerificationReport report;    ///< of `trajectory`
  RetimeStatus retime_status = RetimeStatus::NotNeeded;
  double retime_factor = 1.0;
  std::optional<Violation> gravity_violation;  ///< when gravity alone exceeds a torque limit
  PathMode path_mode_used = PathMode::PointToPoint;
  /// Why path_mode_used differs from the requested PlanRequest::path ("" when it does not):
  /// the blended trajectory collided, so the path is run point to point.
  std::string path_mode_reason;
  StageTimes times;
};

/// Runs the pipeline. Throws std::invalid_argument on misuse (see PlanningRequest::validate,
/// TimingRequest::validate, VerifyOptions::validate).
PlanAndVerifyResult planAndVerify(const CollisionModel& model, const PlanRequest& request);

/// Stacked kinematic limits (k_v, k_a, k_d) of all robots of `model`.
std::vector<KinematicLimits> stackedKinematicLimits(const CollisionModel& model);

}  // namespace coplan::planner
