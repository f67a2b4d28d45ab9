#pragma once
// Time-optimal path parameterisation by reachability analysis (TOPP-RA): H. Pham and Q.-C.
// Pham, "A New Approach to Time-Optimal Path Parameterization Based on Reachability Analysis",
// IEEE Transactions on Robotics 34(3):645-659, 2018. docs/time-laws.md §8 states the
// path, the constraints, the discretisation and what is guaranteed between grid points.
//
// The path timed is the planned polyline (the joint-space straight segments the planner
// certified collision-free), parameterised by joint-space arc length s, or, with
// ToppOptions::blend_deviation > 0, that polyline with a quadratic Bézier blend at each interior
// waypoint (C¹; it leaves the certified segments, so it must be checked again: the pipeline's
// verification does, and falls back to the polyline when it collides). On the polyline the
// path speed ṡ is 0 at every interior waypoint (the joint velocity would jump otherwise) and at
// both ends; on the blended path only at both ends. With q̇ = q' ṡ, q̈ = q' s̈ + q'' ṡ², the
// joint torques are Γ = a(s) s̈ + b(s) ṡ² + c(s) with a = A(q) q' (rotor inertia included),
// b = A(q) q'' + C(q, q') q', c = Q(q), each from one Newton-Euler pass (dynamics::rnea) of the
// robot with its payload; friction is bounded separately (docs/time-laws.md §8).

#include <memory>
#include <string>
#include <vector>

#include "coplan/geometry/robot_model.hpp"
#include "coplan/planner/trajectory.hpp"

namespace coplan::planner {

struct ToppOptions {
  /// MoveIt-style factors in (0, 1] on every joint's v_max and on a_max and d_max.
  double velocity_scaling = 1.0;
  double acceleration_scaling = 1.0;
  /// Bound the joint torques (|Γ_j| <= torque_margin × effort_max at every grid point).
  bool torque = true;
  /// Fraction of effort_max used at the grid points, in (0, 1]: the torque between two grid
  /// points is not constrained, the margin absorbs its excursion (docs/time-laws.md §8).
  double torque_margin = 0.99;
  /// Grid: about this many intervals over the whole path, spread by segment length, at least
  /// min_segment_intervals per segment, plus the kinematic switching points of each segment.
  int grid_intervals = 100;
  /// Corner blends: at each interior waypoint the path leaves the polyline on a quadratic Bézier
  /// tangent to both segments, at most this far (joint-space Euclidean distance, rad or m) from
  /// the waypoint and over at most half of each neighbouring segment; the path speed need not
  /// vanish there. 0: the polyline itself, at rest at every corner (the path the planner
  /// certified; the blended one must be checked again, as the pipeline's verification does).
  double blend_deviation = 0.0;
  int min_segment_intervals = 4;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

enum class ToppStatus {
  Ok,
  /// No parameterisation satisfies the constraints at the grid points: at rest somewhere the
  /// gravity torque exceeds its (margined) limit, or it cannot be held while moving.
  Infeasible,
};
const char* toString(ToppStatus s);

struct ToppResult {
  ToppStatus status = ToppStatus::Ok;
  std::string message;  ///< why Infeasible ("" when Ok)
  /// Constant path acceleration s̈ between grid points (one piece per interval), velocity
  /// continuous, at rest at both ends and, on the polyline, at every corner; waypointTime(k) is
  /// when it is at (blended: nearest to, viaDeviation(k) away from) waypoint k.
  Trajectory trajectory;
  /// The grid (path parameter from 0: arc length on straight pieces, 2ℓσ on a blend) and the
  /// path speed ṡ at each grid point.
  std::vector<double> s, sd;
  /// Controllable set upper bound sqrt(K_i^max) at each grid point (the backward pass).
  std::vector<double> sd_max;
};

/// Reusable solver: buffers are kept between calls, so repeated solves of paths of similar
/// size allocate only the returned trajectory. One instance per thread.
class ToppSolver {
 public:
  /// robots: the models whose stacked joints the waypoints give (payloads already folded in,
  /// dynamics::withPayload); limits and friction are read from them. Throws on bad options.
  explicit ToppSolver(std::vector<RobotModel> robots, const Vec3& g_world = Vec3(0.0, 0.0, -9.81),
                      const ToppOptions& options = {});
  ~ToppSolver();
  ToppSolver(ToppSolver&&) noexcept;
  ToppSolver& operator=(ToppSolver&&) noexcept;

  /// Times the polyline through `waypoints` (>= 1, each of the stacked dof, finite). Throws
  /// std::invalid_argument on bad sizes or values; infeasibility is a status, not an exception.
  const ToppResult& solve(const std::vector<VecX>& waypoints);
  const ToppResult& result() const;
  int dof() const;
  const ToppOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One-shot convenience.
ToppResult parameterizeTopp(const std::vector<RobotModel>& robots, const std::vector<VecX>& waypoints,
                            const Vec3& g_world = Vec3(0.0, 0.0, -9.81), const ToppOptions& options = {});

}  // namespace coplan::planner
