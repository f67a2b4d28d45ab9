#pragma once
// Cooperative planning (issue 5, thesis 2.8 and 4.8): several robots carry one object. The
// planner searches the OBJECT's pose space (SE2 in the arms' plane when every carrier is a
// coplanar planar 2R arm, else SE3), a state being valid when every carrier reaches its grasp by
// inverse kinematics within its joint limits on the branch tracked from the start, and robots,
// object and obstacles are collision-free. The object's path is timed by a trapezoid law on the
// path parameter per segment (point to point), sampled into IK knots (branch-consistent,
// clamped cubic splines between knots), and every robot's torques are verified under the load
// distributed by the minimum-norm split (dynamics::LoadDistributor), with uniform retiming.
// Redundant carriers (a 7-axis arm, or a 6-axis arm with a ball grasp) are resolved by
// continuation IK with a posture objective (the joint-range-weighted distance to the start
// joints), which makes each state's joints a function of the object pose on a branch; the
// object is in every state check at its planned pose (CollisionRequest::object_pose). With
// CooperativeRequest::topp the object's path is timed by TOPP-RA instead (docs/time-laws.md §8,
// Cooperative carrying).
// docs/cooperative.md §Cooperative planning and §Redundant carriers justify the design.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coplan/dynamics/load_distribution.hpp"
#include "coplan/geometry/scene.hpp"
#include "coplan/planner/pipeline.hpp"
#include "coplan/planner/topp.hpp"

namespace ompl::geometric {
class SimpleSetup;
class PathGeometric;
}  // namespace ompl::geometric

namespace coplan::planner {

struct CooperativeCarrier {
  int robot = 0;                          ///< index in the CollisionModel
  Pose T_object_grasp = Pose::Identity();  ///< object_T_grasp [2.45]
  bool rigid = true;                      ///< false: ball joint (force only, position-only IK)
};

/// True when a carrier holds the object rigidly: the scene's collision model then moves the
/// object with the first such carrier (verification's placement of the object).
bool objectPlacedByCarrier(const std::vector<CooperativeCarrier>& carriers);

enum class ObjectSpace { SE2, SE3 };
const char* toString(ObjectSpace s);

struct CooperativeRequest {
  std::vector<CooperativeCarrier> carriers;  ///< >= 2, distinct robots
  dynamics::RigidObject object;
  Pose T_world_object_start = Pose::Identity();
  Pose T_world_object_goal = Pose::Identity();
  VecX start;  ///< stacked joints (size model.dof()): IK seeds of the carriers, the others' pose
  Vec3 reference = Vec3::Zero();  ///< object point moved straight between waypoints (object frame, m)
  double v_max = 0.25, a_max = 0.5;  ///< reference point, m/s, m/s^2
  double w_max = 1.0, wd_max = 2.0;  ///< rad/s, rad/s^2

  std::string planner = "RRTConnect";
  std::map<std::string, std::string> params;
  std::uint32_t seed = 1;
  double time_limit = 5.0;  ///< s
  bool simplify = true;
  double bounds_margin = 0.3;  ///< m, position box around start and goal
  double max_tilt = 0.5;       ///< rad, SE3 orientation samples within this of the start-goal slerp
  double step = 0.01;          ///< m (reference point) and 2 step rad: motion-check resolution
  double max_joint_step = 0.1;  ///< rad (m): larger IK jumps between neighbours break the branch
  /// m: the planner's state checks (not verification) count pairs closer than this as
  /// colliding, so that its discrete motion checks (every `step`) keep clear of contacts between
  /// their states; 0 checks plain contact.
  double planning_margin = 0.01;
  double knot_rate = 100.0;    ///< Hz, IK knots of the timed motion
  double closure_tolerance = 1e-4;  ///< m: start joints must hold the grasps this well

  Vec3 g_world = Vec3(0.0, 0.0, -9.81);
  VerifyOptions verify;
  bool retime = true;
  RetimeOptions retime_options;

  /// Time the object path with TOPP-RA (topp.hpp; docs/time-laws.md §8, Cooperative carrying)
  /// instead of the trapezoid: IK knots uniform in the object's path parameter, each robot's
  /// joints a cubic spline through them, under every robot's joint velocity, acceleration and
  /// torque limits, the torques with each carrier's share of the object's wrench (the load split
  /// verification uses). When TOPP-RA finds no admissible speed, or its motion collides
  /// between knots, the trapezoid law is used and CooperativeResult::time_law_note says why; a
  /// TOPP motion that fails verification otherwise is retimed as any other.
  bool topp = false;
  /// velocity_scaling, acceleration_scaling and torque_margin apply; the grid is the IK knots
  /// (grid_intervals, blend_deviation, min_segment_intervals do not).
  ToppOptions topp_options;
  /// Also bound the object's reference point by v_max, a_max and its turn by w_max, wd_max (the
  /// trapezoid's limits). Off: the robots' own limits only (what verification checks).
  bool topp_object_limits = false;

  /// Throws std::invalid_argument for < 2 carriers, unknown or repeated robots, a wrong start
  /// size, non-positive limits, an invalid object.
  void validate(const CollisionModel& model) const;
};

/// The timed motion: object path (reference-frame waypoints, a trapezoid on s per segment, or
/// TOPP-RA's s(t)) and the joint knots. evaluate* take the time of the motion run `scale` times slower.
class CooperativeMotion {
 public:
  int dof() const { return n_; }
  double duration(double scale = 1.0) const { return scale * (t_.empty() ? 0.0 : t_.back()); }
  /// Stacked q, q̇, q̈ at t (clamped cubic splines through the knots of each segment).
  void evaluateJoints(double t, double scale, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) const;
  /// Object pose and the motion of its CG at t.
  void evaluateObject(double t, double scale, Pose& T_world_object, dynamics::ObjectMotion& motion) const;
  int segmentCount() const { return static_cast<int>(seg_.size()); }
  /// End time of segment i (0 <= i < segmentCount()), where the object is at waypoint i + 1.
  double segmentEnd(int i, double scale = 1.0) const { return scale * t_.at(static_cast<std::size_t>(i)); }
  const std::vector<Pose>& waypoints() const { return T_ref_; }  ///< W_T_object at the waypoints
  /// True when TOPP-RA timed it: per segment the joints are splines in the path parameter s
  /// through IK knots uniform in the object's segment parameter σ = (s − S)/ℓ, and s(t) is
  /// TOPP-RA's (constant s̈ between knots); else splines in time (the trapezoid law).
  bool topp() const { return topp_; }
  /// TOPP-timed: the path parameter s, ṡ and s̈ at t (0 otherwise).
  void pathState(double t, double scale, double& s, double& sd, double& sdd) const;

 private:
  friend struct CooperativeBuilder;
  friend struct CooperativeToppTerms;
  struct Segment {
    double t0 = 0.0, T = 0.0;
    JointProfile law;        // s from 0 to 1
    Vec3 p0, dp;             // reference point, world
    Eigen::Quaterniond r0, r1;
    Vec3 axis = Vec3::UnitZ();
    double angle = 0.0;      // rad, world axis
    int k0 = 0, count = 0;   // knots [k0, k0 + count] (columns of Y_, M_)
    double h = 0.0;          // knot spacing: in time (trapezoid), in σ (TOPP)
    double S = 0.0, ell = 1.0;  // TOPP: s = S + ℓ σ; ℓ = the segment's joint-space chord length
    int g0 = 0;              // TOPP: grid index of σ = 0 (knot column k0 + j is grid point g0 + j)
  };
  /// Object pose and CG motion at σ with σ̇, σ̈ on segment g.
  void objectAt(const Segment& g, double s, double sd, double sdd, Pose& T, dynamics::ObjectMotion& m) const;
  /// Spline value and first two derivatives (in its variable) at offset u from knot column k.
  void splineAt(int k, double h, double u, Eigen::Ref<VecX> q, Eigen::Ref<VecX> d1, Eigen::Ref<VecX> d2) const;
  /// Index of the segment that holds time tau (unscaled; the last one past the end).
  std::size_t segmentAt(double tau) const;
  /// TOPP: where time tau (unscaled) is: segment, knot column k, offset u in σ from it, and s,
  /// ṡ, s̈; sigma() the segment parameter σ in [0, 1].
  struct PathPoint {
    std::size_t seg = 0;
    int k = 0;
    double u = 0.0, s = 0.0, sd = 0.0, sdd = 0.0;
  };
  PathPoint locate(double tau) const;
  double sigma(const PathPoint& p) const;
  bool topp_ = false;
  std::vector<double> gs_, gsd_, gt_;  // TOPP grid: s, ṡ, t
  int n_ = 0;
  std::vector<double> t_;  // segment end times
  std::vector<Segment> seg_;
  MatX Y_, M_;  // knots: q and spline second derivatives, column per knot
  std::vector<Pose> T_ref_;  // object poses at the waypoints
  Pose T_ref_object_ = Pose::Identity();
  Vec3 com_ = Vec3::Zero();
};

/// InverseDynamics of every robot of `model` under the object's load: setTime(t) computes the
/// object's Newton-Euler wrench at t (objectWrench) and its minimum-norm split over the grasps;
/// compute(robot) adds the carrier's share to its last body (addAppliedWrench) before rnea.
/// verify() calls prepare(t) (= setTime(t)) just before the compute calls of each state.
class CooperativeDynamics : public InverseDynamics {
 public:
  CooperativeDynamics(const CollisionModel& model, const CooperativeRequest& request,
                      std::shared_ptr<const CooperativeMotion> motion);
  ~CooperativeDynamics() override;
  int robotCount() const override;
  void compute(int robot, const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& qd,
               const Eigen::Ref<const VecX>& qdd, Eigen::Ref<VecX> tau) override;
  /// setTime(t): verify() samples several states ahead of their torques, so the time comes
  /// from here, not from a side effect of the sampler.
  void prepare(double t, const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& qd,
               const Eigen::Ref<const VecX>& qdd) override;
  void setScale(double scale);
  void setTime(double t);
  const dynamics::Wrench& total() const;       ///< object wrench at the last setTime, about its CG
  const dynamics::LoadSplit& split() const;    ///< grasp wrenches at the last setTime
  const Pose& objectPose() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct CooperativeResult {
  PipelineStatus status = PipelineStatus::NoPath;
  std::string message;
  /// "topp" when TOPP-RA timed the motion, else "trapezoid"; time_law_note: why TOPP-RA was
  /// requested but not used ("" otherwise).
  std::string time_law_used = "trapezoid";
  std::string time_law_note;
  std::string robot;  ///< UnreachableGoal / InvalidStart: the robot at fault
  ObjectSpace space = ObjectSpace::SE3;
  std::shared_ptr<const CooperativeMotion> motion;  ///< when a path was found
  double retime_factor = 1.0;
  RetimeStatus retime_status = RetimeStatus::NotNeeded;
  VerificationReport report;
  /// Per report sample: the object's pose and, per carrier, the wrench it applies to the object
  /// (rows 6k..6k+5: f, moment about its grasp point; world axes).
  std::vector<Pose> object_pose;
  MatX grasp_wrench;
  long validity_checks = 0;
  StageTimes times;
};

/// The OMPL problem planCooperative solves (the object's pose space, its validity checker and
/// branch-consistent motion validator), for tools that drive OMPL themselves (runBenchmark),
/// and the rest of the pipeline for a path found on it. Keeps a reference to `model`. The
/// constructor solves the start and goal IK: when they fail, ready() is false and
/// setupResult() says why (InvalidStart, UnreachableGoal, InvalidGoal). Seed OMPL's RNG
/// (ompl::RNG::setSeed) before constructing it for reproducible runs.
class CooperativeProblem {
 public:
  /// Throws std::invalid_argument as planCooperative.
  CooperativeProblem(const CollisionModel& model, const CooperativeRequest& request);
  ~CooperativeProblem();
  CooperativeProblem(const CooperativeProblem&) = delete;
  CooperativeProblem& operator=(const CooperativeProblem&) = delete;
  bool ready() const;
  const CooperativeResult& setupResult() const;  ///< status Verified when ready (no path yet)
  /// SimpleSetup with start and goal set, no planner (null when not ready).
  const std::shared_ptr<ompl::geometric::SimpleSetup>& setup() const;
  long validityChecks() const;  ///< IK + collision state checks since construction / resetCounts
  void resetCounts();
  /// Time law, IK knots, verification and retiming of a path of setup()'s space.
  CooperativeResult finish(const ompl::geometric::PathGeometric& path);
  /// The time law alone (IK knots and splines, no verification) along object waypoints (W_T_object,
  /// as CooperativeMotion::waypoints() gives them; the first and last are taken as the request's
  /// start and goal): TOPP-RA when `topp` (the request's topp_options, topp_object_limits), else
  /// the object's trapezoid; null when its knots cannot be tracked or TOPP-RA finds no admissible
  /// speed (`note`, when given, says why). For benchmarks (bench_topp).
  std::shared_ptr<const CooperativeMotion> timeLaw(const std::vector<Pose>& object_waypoints, bool topp,
                                                   std::string* note = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// TOPP-RA's torque coefficients of a TOPP-timed cooperative `motion` at time t (unscaled):
/// every stacked joint's Γ = a s̈ + b ṡ² + c (friction excluded) along the path, from the same
/// object motion, minimum-norm load split and Newton-Euler as CooperativeDynamics (verification),
/// evaluated at (ṡ, s̈) = (0, 0) with gravity for c, (0, 1) and (1, 0) without for a and b.
/// sd, sdd receive the motion's ṡ, s̈ at t. For tests and diagnostics; throws
/// std::invalid_argument when the motion is not TOPP-timed. False when the grasps cannot
/// produce one of the three wrenches (LoadStatus != Ok).
bool cooperativeToppCoefficients(const CollisionModel& model, const CooperativeRequest& request,
                                 const CooperativeMotion& motion, double t, VecX& a, VecX& b, VecX& c, double& sd,
                                 double& sdd);

/// Runs plan → time law → IK knots → verification → retiming. Throws std::invalid_argument on
/// misuse (request.validate, unknown planner or parameter).
CooperativeResult planCooperative(const CollisionModel& model, const CooperativeRequest& request);

/// The request of a cooperative scene (Scene::cooperative()): carriers, object, task.object's
/// start (or the first carrier's start joints with a rigid grasp) and goal, planner settings,
/// sample rate. Throws std::invalid_argument when the scene is not cooperative or has no object goal.
CooperativeRequest cooperativeRequestFromScene(const Scene& scene, const CollisionModel& model);

}  // namespace coplan::planner
