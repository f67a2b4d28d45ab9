// Verification and retiming: injected torque, velocity and collision violations, retiming to a
// peak ratio in [0.97, 1], gravity-infeasible trajectories, SPEC table 3.1 criteria against a
// hand-computed case; the plan-and-verify pipeline's statuses, exit codes and latency.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "time_scale.hpp"
#include "coplan/dynamics/newton_euler.hpp"
#include "coplan/geometry/collision.hpp"
#include "coplan/geometry/kinematics.hpp"
#include "coplan/geometry/robot_description.hpp"
#include "coplan/geometry/robot_io.hpp"
#include "coplan/planner/pipeline.hpp"
#include "coplan/planner/verification.hpp"
#include "planar_scenes.hpp"

namespace coplan::planner {
namespace {

using test::box;
using test::plane;

CollisionModel scene(const RobotModel& robot, std::vector<Obstacle> obstacles = {}) {
  return CollisionModel(test::rodScene(robot, std::move(obstacles)), "test scene");
}

VecX vec2(double a, double b) { return (VecX(2) << a, b).finished(); }

const VecX kQa = vec2(0.4, 0.3);
const VecX kQb = vec2(2.4, 1.6);

Trajectory swing(const RobotModel& robot, double limit_factor = 1.0) {
  std::vector<KinematicLimits> lim = kinematicLimits(robot);
  for (auto& l : lim) {
    l.k_v *= limit_factor;
    l.k_a *= limit_factor;
    l.k_d *= limit_factor;
  }
  return pointToPoint(kQa, kQb, lim, TimeLaw::Trapezoid);
}

// Peak |Γ_j| along the trajectory, dynamic and gravity-only (q̇ = q̈ = 0), at 1 kHz.
void peakTorques(const RobotModel& robot, const Trajectory& traj, VecX& full, VecX& gravity) {
  dynamics::Workspace ws(robot);
  const int n = robot.dof();
  full = VecX::Zero(n);
  gravity = VecX::Zero(n);
  VecX q(n), qd(n), qdd(n);
  const VecX zero = VecX::Zero(n);
  for (double t = 0.0; t <= traj.duration(); t += 1e-3) {
    traj.evaluate(t, q, qd, qdd);
    full = full.cwiseMax(dynamics::rnea(robot, ws, q, qd, qdd).cwiseAbs());
    gravity = gravity.cwiseMax(dynamics::rnea(robot, ws, q, zero, zero).cwiseAbs());
  }
}

TEST(Verification, PassingTrajectoryIsVerified) {
  const RobotModel robot = loadRobot("planar2");
  // A post 0.3 m beside the base (clear of the arm): the only pair class with a distance.
  const CollisionModel model = scene(robot, {box("post", 0.75, 0.85, 0.0, 1.0)});
  NewtonEulerDynamics dyn(model);
  const Trajectory traj = swing(robot);
  const VerificationReport rep = verify(model, &dyn, traj);
  EXPECT_EQ(rep.verdict, Verdict::Verified) << (rep.first_violation ? rep.first_violation->name : "");
  EXPECT_FALSE(rep.first_violation);
  // The trapezoid at its minimum touches k_v on the slowest joint (SyncMode::Straight).
  EXPECT_NEAR(rep.peakVelocityRatio(), 1.0, 1e-6);
  EXPECT_GT(rep.peakTorqueRatio(), 0.0);
  EXPECT_LT(rep.peakTorqueRatio(), 1.0);
  EXPECT_GT(rep.min_clearance, 0.0);
  EXPECT_LT(rep.min_clearance, 0.75);
  EXPECT_GT(rep.distance_queries, 100);
  // Samples at 1 kHz plus the end time, torques equal to an independent rnea call.
  const long expected = static_cast<long>(std::ceil(traj.duration() * 1000.0 - 1e-9)) + 1;
  ASSERT_EQ(rep.sample_count, expected);
  ASSERT_EQ(rep.samples.tau.cols(), expected);
  EXPECT_DOUBLE_EQ(rep.samples.t.back(), traj.duration());
  dynamics::Workspace ws(robot);
  const long k = expected / 3;
  const VecX tau = dynamics::rnea(robot, ws, rep.samples.q.col(k), rep.samples.qd.col(k), rep.samples.qdd.col(k));
  EXPECT_LT((tau - rep.samples.tau.col(k)).norm(), 1e-12);
  EXPECT_LT((rep.samples.q.col(expected - 1) - kQb).norm(), 1e-12);
}

// Torque limits lowered below the dynamic peak but above the gravity peak: fails, and retiming
// finds the slowest-needed scale with a peak ratio in [0.97, 1].
TEST(Verification, InjectedTorqueViolationAndRetiming) {
  RobotModel robot = loadRobot("planar2");
  const Trajectory traj = swing(robot, 3.0);  // 3x the robot's speed and acceleration limits
  VecX full, gravity;
  peakTorques(robot, traj, full, gravity);
  ASSERT_GT(full[0], 1.2 * gravity[0]) << "test needs a dynamic peak well above gravity on joint 1";
  for (int j = 0; j < robot.dof(); ++j) {
    robot.joints[static_cast<std::size_t>(j)].limits.effort_max = std::max(1.05 * gravity[j], 0.85 * full[j]);
    // keep the kinematic limits out of the way: the trajectory was timed at 3x them
    robot.joints[static_cast<std::size_t>(j)].limits.v_max *= 10.0;
    robot.joints[static_cast<std::size_t>(j)].limits.a_max *= 10.0;
    robot.joints[static_cast<std::size_t>(j)].limits.d_max *= 10.0;
  }
  const CollisionModel model = scene(robot);
  NewtonEulerDynamics dyn(model);
  const VerificationReport rep = verify(model, &dyn, traj);
  EXPECT_EQ(rep.verdict, Verdict::TorqueLimit);
  ASSERT_TRUE(rep.first_violation);
  EXPECT_EQ(rep.first_violation->kind, Verdict::TorqueLimit);
  EXPECT_GT(rep.first_violation->value, rep.first_violation->limit);
  EXPECT_GT(rep.peakTorqueRatio(), 1.0);
  EXPECT_NEAR(rep.peakTorqueRatio(), 1.0 / 0.85, 0.01);  // the joint whose limit is 0.85 * peak

  const RetimeResult r = retime(model, &dyn, traj);
  EXPECT_EQ(r.status, RetimeStatus::Retimed);
  EXPECT_GT(r.scale, 1.0);
  EXPECT_TRUE(r.report.verified());
  EXPECT_LE(r.report.peakTorqueRatio(), 1.0 + 1e-6);
  EXPECT_GE(r.report.peakTorqueRatio(), 0.97);
  EXPECT_NEAR(r.trajectory.duration(), r.scale * traj.duration(), 1e-9);
  // Just below the factor found, it fails again (bisection bracket of 1e-3 relative).
  const VerificationReport below = verify(model, &dyn, traj.timeScaled(r.scale * (1.0 - 3e-3)));
  EXPECT_EQ(below.verdict, Verdict::TorqueLimit);
}

// A hand-made sampler 20 % over joint 1's speed limit.
TEST(Verification, VelocityViolation) {
  const RobotModel robot = loadRobot("planar2");
  const CollisionModel model = scene(robot);
  NewtonEulerDynamics dyn(model);
  const double v = 1.2 * robot.joints[0].limits.v_max;
  auto sampler = [v](double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) {
    q << 0.5 + v * t, 0.5;
    qd << v, 0.0;
    qdd.setZero();
  };
  const VerificationReport rep = verify(model, &dyn, sampler, 1.0);
  EXPECT_EQ(rep.verdict, Verdict::VelocityLimit);
  ASSERT_TRUE(rep.first_violation);
  EXPECT_EQ(rep.first_violation->joint, 0);
  EXPECT_EQ(rep.first_violation->time, 0.0);
  EXPECT_NEAR(rep.velocity[0].ratio, 1.2, 1e-12);
  EXPECT_EQ(rep.velocity[1].ratio, 0.0);

  // A trajectory timed at 1.5x the limits: retiming brings it back to exactly the limits.
  const Trajectory fast = swing(robot, 1.5);
  const RetimeResult r = retime(model, &dyn, fast);
  EXPECT_EQ(r.status, RetimeStatus::Retimed);
  EXPECT_NEAR(r.scale, 1.5, 2e-3);
  EXPECT_LE(r.report.peakVelocityRatio(), 1.0 + 1e-6);
  EXPECT_GE(r.report.peakVelocityRatio(), 0.997);
}

TEST(Verification, AccelerationAndPositionViolations) {
  const RobotModel robot = loadRobot("planar2");
  const CollisionModel model = scene(robot);
  NewtonEulerDynamics dyn(model);
  const double a = 2.0 * robot.joints[1].limits.a_max;
  auto accel = [a](double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) {
    q << 1.0, 0.5 * a * t * t;
    qd << 0.0, a * t;
    qdd << 0.0, a;
  };
  VerificationReport rep = verify(model, &dyn, accel, 0.1);
  EXPECT_EQ(rep.verdict, Verdict::AccelerationLimit);
  EXPECT_EQ(rep.first_violation->joint, 1);
  EXPECT_NEAR(rep.acceleration[1].ratio, 2.0, 1e-12);

  auto beyond = [](double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) {
    q << 3.0 + 0.5 * t, 0.0;  // q1 leaves [0, pi] at t = 0.283 s
    qd << 0.5, 0.0;
    qdd.setZero();
  };
  VerifyOptions moving;
  moving.require_rest = false;  // the sampler starts at speed
  rep = verify(model, &dyn, beyond, 1.0, moving);
  EXPECT_EQ(rep.verdict, Verdict::PositionLimit);
  EXPECT_NEAR(rep.first_violation->time, (M_PI - 3.0) / 0.5, 2e-3);
  EXPECT_EQ(retime(model, &dyn, swing(robot)).status, RetimeStatus::NotNeeded);
}

// A plate 0.03 m thick crossed by link 1 when it is upright (q1 = pi/2 at t*), sampled so
// coarsely that the samples straddle t*: no sample is in collision, the continuous check
// between samples still finds it; at 1 kHz the sample check finds it too.
TEST(Verification, CollisionFoundBetweenSamples) {
  const RobotModel robot = loadRobot("planar2");
  const CollisionModel model = scene(robot, {box("plate", -0.015, 0.015, 0.2, 0.45)});
  NewtonEulerDynamics dyn(model);
  const Trajectory traj = swing(robot);
  double lo = 0.0, hi = traj.duration();
  for (int i = 0; i < 60; ++i) ((traj.position(0.5 * (lo + hi))[0] < M_PI / 2) ? lo : hi) = 0.5 * (lo + hi);
  VerifyOptions coarse;
  coarse.sample_rate = 2.5 / lo;  // samples at 0.8 t* and 1.2 t*
  CollisionWorkspace ws(model);
  const double T = traj.duration();
  ASSERT_FALSE(isCollisionFree(model, ws, traj.position(lo)));
  for (double t = 0.0; t < T; t += 1.0 / coarse.sample_rate)
    ASSERT_TRUE(isCollisionFree(model, ws, traj.position(t))) << t;
  ASSERT_TRUE(isCollisionFree(model, ws, traj.position(T)));

  const VerificationReport rep = verify(model, &dyn, traj, coarse);
  EXPECT_EQ(rep.verdict, Verdict::Collision);
  ASSERT_TRUE(rep.first_violation);
  EXPECT_NE(rep.first_violation->name.find("plate"), std::string::npos) << rep.first_violation->name;
  EXPECT_EQ(rep.min_clearance, 0.0);
  EXPECT_FALSE(isCollisionFree(model, ws, rep.first_violation->q));

  const VerificationReport fine = verify(model, &dyn, traj);
  EXPECT_EQ(fine.verdict, Verdict::Collision);
  // The check grid does not depend on the output rate: the same first contact.
  EXPECT_NEAR(fine.first_violation->time, rep.first_violation->time, 1e-3);
  EXPECT_EQ(rep.sample_count, static_cast<int>(std::ceil(traj.duration() * coarse.sample_rate - 1e-9)) + 1);
  EXPECT_EQ(retime(model, &dyn, traj).status, RetimeStatus::NotRetimable);
}

// Joint 1's torque limit below the static gravity torque somewhere on the path.
TEST(Verification, GravityInfeasibleReportsJointTimeConfiguration) {
  RobotModel robot = loadRobot("planar2");
  const Trajectory traj = swing(robot);
  VecX full, gravity;
  peakTorques(robot, traj, full, gravity);
  robot.joints[0].limits.effort_max = 0.5 * gravity[0];
  const CollisionModel model = scene(robot);
  NewtonEulerDynamics dyn(model);
  const RetimeResult r = retime(model, &dyn, traj);
  EXPECT_EQ(r.status, RetimeStatus::Infeasible);
  ASSERT_TRUE(r.gravity_violation);
  EXPECT_EQ(r.gravity_violation->joint, 0);
  EXPECT_EQ(r.gravity_violation->name, "planar2/j1");
  EXPECT_GT(r.gravity_violation->value, robot.joints[0].limits.effort_max);
  EXPECT_LT((r.gravity_violation->q - traj.position(r.gravity_violation->time)).norm(), 1e-12);
  dynamics::Workspace ws(robot);
  const VecX g = dynamics::gravityVector(robot, ws, r.gravity_violation->q);
  EXPECT_NEAR(std::abs(g[0]), r.gravity_violation->value, 1e-6);
  EXPECT_FALSE(r.report.verified());
}

// At rest, Γ = Q(q) is constant: quadratic effort = T Σ (Q_j/Γ_j,max)², mixed = βT + (1-β) that.
TEST(Verification, CriteriaAgainstConstantTorque) {
  const RobotModel robot = loadRobot("planar2");
  const CollisionModel model = scene(robot);
  NewtonEulerDynamics dyn(model);
  const VecX q0 = vec2(0.3, 0.8);
  auto rest = [&q0](double, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) {
    q = q0;
    qd.setZero();
    qdd.setZero();
  };
  dynamics::Workspace ws(robot);
  const VecX g = dynamics::gravityVector(robot, ws, q0);
  double L = 0.0;
  for (int j = 0; j < 2; ++j) L += std::pow(g[j] / robot.joints[static_cast<std::size_t>(j)].limits.effort_max, 2);
  const double T = 2.0005;  // not a multiple of the sample period
  VerifyOptions opt;
  opt.beta = 0.3;
  const VerificationReport rep = verify(model, &dyn, rest, T, opt);
  EXPECT_TRUE(rep.verified());
  EXPECT_DOUBLE_EQ(rep.criteria.duration, T);
  EXPECT_NEAR(rep.criteria.quadratic_effort, T * L, 1e-12);
  EXPECT_NEAR(rep.criteria.mixed, 0.3 * T + 0.7 * T * L, 1e-12);
  EXPECT_NEAR(rep.torque[0].ratio, std::abs(g[0]) / robot.joints[0].limits.effort_max, 1e-12);
  EXPECT_EQ(rep.sample_count, 2002);

  EXPECT_THROW(verify(model, &dyn, rest, -1.0), std::invalid_argument);
  VerifyOptions bad;
  bad.sample_rate = 0.0;
  EXPECT_THROW(verify(model, &dyn, rest, 1.0, bad), std::invalid_argument);
  // The sane range, and sample counts beyond any integer refused before anything is allocated.
  for (const double r : {1e-320, 0.5, 1e6, 1e19, std::nan("")}) {
    bad.sample_rate = r;
    EXPECT_THROW(verify(model, &dyn, rest, 1.0, bad), std::invalid_argument) << r;
  }
  EXPECT_THROW(verify(model, &dyn, rest, 1e12, opt), std::invalid_argument);
  EXPECT_THROW(verify(model, &dyn, rest, 1e300, opt), std::invalid_argument);
}

// Issue 11, item 3: the linear law's velocity jumps at its ends (and at every via point) are
// infinite accelerations; the arm does not start from rest. Never verified, not retimable.
TEST(Verification, VelocityJumpsAreInfiniteAccelerations) {
  const RobotModel robot = loadRobot("planar2");
  const CollisionModel model = scene(robot);
  NewtonEulerDynamics dyn(model);
  TimingRequest req;
  req.law = TimeLaw::Linear;
  req.limits = kinematicLimits(robot);
  req.waypoints = {kQa, vec2(1.4, 1.2), kQb};
  const Trajectory traj = parameterize(req);
  const VerificationReport rep = verify(model, &dyn, traj);
  EXPECT_EQ(rep.verdict, Verdict::AccelerationLimit);
  ASSERT_TRUE(rep.first_violation);
  EXPECT_EQ(rep.first_violation->time, 0.0);
  EXPECT_TRUE(std::isinf(rep.first_violation->value));
  EXPECT_GE(rep.velocity_jumps, 3);  // start, via point, end (per joint that moves)
  EXPECT_GT(rep.count(Verdict::NotAtRest), 0);
  EXPECT_EQ(retime(model, &dyn, traj).status, RetimeStatus::NotRetimable);

  // As a plain sampler (no knowledge of the pieces), the jump at the via point is seen between
  // the two checked states around it: finite-difference acceleration far over the limit.
  VerifyOptions opt;
  opt.require_rest = false;
  const VerificationReport s = verify(
      model, &dyn, [&](double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) { traj.evaluate(t, q, qd, qdd); },
      traj.duration(), opt);
  EXPECT_EQ(s.verdict, Verdict::AccelerationLimit);
  ASSERT_TRUE(s.first_violation);
  EXPECT_NEAR(s.first_violation->time, traj.waypointTime(1), 2e-3);
  EXPECT_GT(s.first_violation->value, 10.0 * s.first_violation->limit);

  // The trapezoid law through the same points is continuous in velocity: verified.
  req.law = TimeLaw::Trapezoid;
  req.path = PathMode::Blend;
  const VerificationReport ok = verify(model, &dyn, parameterize(req));
  EXPECT_TRUE(ok.verified()) << toString(ok.verdict);
  EXPECT_EQ(ok.velocity_jumps, 0);
}

// A sampler's piece boundaries (VerifyOptions::boundary_times): a velocity step far below what
// the 1 kHz grid sees (A h) is a jump there, and a smooth motion through the same time is not.
TEST(Verification, BoundaryTimesCatchSmallVelocitySteps) {
  const RobotModel robot = loadRobot("planar2");
  const CollisionModel model = scene(robot);
  NewtonEulerDynamics dyn(model);
  const double tb = 0.5, T = 1.0;
  const double A = std::max(robot.joints[0].limits.a_max, robot.joints[0].limits.d_max);
  const double step = 0.05 * A * 1e-3;  // 1/20 of the grid's finite-difference threshold
  // Joint 1 at constant velocity, which steps by `step` at tb; joint 2 at rest.
  auto stepped = [&](double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) {
    const double v1 = 0.2, v2 = 0.2 + step;
    q = kQa;
    qd.setZero();
    qdd.setZero();
    q[0] += t < tb ? v1 * t : v1 * tb + v2 * (t - tb);
    qd[0] = t < tb ? v1 : v2;
  };
  // Joint 1 at constant acceleration through tb: q̇ changes by 2 ε a across it, no step.
  auto smooth = [&](double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) {
    const JointLimits& l = robot.joints[0].limits;
    const double a = std::min(0.9 * l.a_max, 0.5 * l.v_max / T);  // within v_max until T
    q = kQa;
    qd.setZero();
    qdd.setZero();
    q[0] += 0.1 * t + 0.5 * a * t * t;
    qd[0] = 0.1 + a * t;
    qdd[0] = a;
  };
  VerifyOptions opt;
  opt.require_rest = false;
  opt.check_collision = false;
  const VerificationReport blind = verify(model, &dyn, stepped, T, opt);
  EXPECT_TRUE(blind.verified()) << "the grid alone was expected to miss a step this small: " << toString(blind.verdict);
  opt.boundary_times = {tb, 0.0, T, 2.0 * T};  // outside (0, T): ignored
  const VerificationReport seen = verify(model, &dyn, stepped, T, opt);
  EXPECT_EQ(seen.verdict, Verdict::AccelerationLimit);
  EXPECT_EQ(seen.velocity_jumps, 1);
  ASSERT_TRUE(seen.first_violation);
  EXPECT_EQ(seen.first_violation->joint, 0);
  EXPECT_DOUBLE_EQ(seen.first_violation->time, tb);
  EXPECT_TRUE(std::isinf(seen.first_violation->value));
  const VerificationReport fine = verify(model, &dyn, smooth, T, opt);
  EXPECT_TRUE(fine.verified()) << toString(fine.verdict);
  EXPECT_EQ(fine.velocity_jumps, 0);
  opt.boundary_times = {std::nan("")};
  EXPECT_THROW(verify(model, &dyn, smooth, T, opt), std::invalid_argument);
}

// retime's gravity check (s → ∞) prepares every state like verify() does: a load that a
// dynamics sets up in prepare() (here: one that exists only after t = 0.6 s) is the state's own,
// not whatever the last verified state left behind.
TEST(Verification, RetimeGravityCheckPreparesEveryState) {
  const RobotModel robot = loadRobot("planar2");
  const CollisionModel model = scene(robot);
  struct TimedLoad : InverseDynamics {
    double t = 0.0, effort = 0.0;
    int robotCount() const override { return 1; }
    void prepare(double time, const Eigen::Ref<const VecX>&, const Eigen::Ref<const VecX>&,
                 const Eigen::Ref<const VecX>&) override {
      t = time;
    }
    void compute(int, const Eigen::Ref<const VecX>&, const Eigen::Ref<const VecX>&, const Eigen::Ref<const VecX>&,
                 Eigen::Ref<VecX> tau) override {
      tau.setZero();
      if (t > 0.6) tau[0] = 2.0 * effort;
    }
  } dyn;
  dyn.effort = robot.joints[0].limits.effort_max;
  const Trajectory traj = swing(robot);
  ASSERT_GT(traj.duration(), 0.6);
  VerifyOptions opt;
  opt.check_collision = false;
  const RetimeResult r = retime(model, &dyn, traj, opt);
  EXPECT_EQ(r.status, RetimeStatus::Infeasible);
  ASSERT_TRUE(r.gravity_violation);
  EXPECT_GT(r.gravity_violation->time, 0.6);
  EXPECT_LT(r.gravity_violation->time, 0.6 + 2e-3);
}

// Issue 11, item 1: q̇ that disagrees with the motion of q (here q moves, q̇ claims rest).
TEST(Verification, InconsistentDerivatives) {
  const RobotModel robot = loadRobot("planar2");
  const CollisionModel model = scene(robot);
  NewtonEulerDynamics dyn(model);
  auto liar = [](double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) {
    q << 0.5, 0.5 + 0.2 * t;  // 0.2 rad/s, within the limit
    qd.setZero();
    qdd.setZero();
  };
  const VerificationReport rep = verify(model, &dyn, liar, 1.0);
  EXPECT_EQ(rep.verdict, Verdict::InconsistentDerivatives);
  ASSERT_TRUE(rep.first_violation);
  EXPECT_EQ(rep.first_violation->joint, 1);
  EXPECT_EQ(rep.first_violation->time, 0.0);
  EXPECT_NEAR(rep.first_violation->value, 0.2, 1e-9);  // velocity error, rad/s
  EXPECT_EQ(rep.peakVelocityRatio(), 0.0);             // the columns alone look harmless

  // Honest derivatives, started from rest by a short ramp: consistent, and the speed is seen.
  auto honest = [](double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) {
    const double a = 2.0, tr = 0.1;  // accelerate at a for tr, then cruise
    const double s = t < tr ? 0.5 * a * t * t : 0.5 * a * tr * tr + a * tr * (t - tr);
    q << 0.5, 0.5 + s;
    qd << 0.0, t < tr ? a * t : a * tr;
    qdd << 0.0, t < tr ? a : 0.0;
  };
  VerifyOptions opt;
  opt.require_rest = false;  // it does not stop at the end
  const VerificationReport ok = verify(model, &dyn, honest, 1.0, opt);
  EXPECT_EQ(ok.count(Verdict::InconsistentDerivatives), 0);
  EXPECT_EQ(ok.count(Verdict::AccelerationLimit), 0);
  EXPECT_TRUE(ok.verified()) << toString(ok.verdict);
  opt.require_rest = true;
  const VerificationReport end = verify(model, &dyn, honest, 1.0, opt);
  EXPECT_EQ(end.verdict, Verdict::NotAtRest);
  EXPECT_DOUBLE_EQ(end.first_violation->time, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Pipeline on planar2 with a plate: plan around it, time, verify, retime.
// Link 1 passes under the plate; link 2 must fold down while the elbow is below it.
CollisionModel plateScene(const RobotModel& robot) { return scene(robot, {box("plate", -0.015, 0.015, 0.56, 0.9)}); }

PlanRequest pipelineRequest(std::uint32_t seed) {
  PlanRequest r;
  r.planning.start = kQa;
  r.planning.goal = kQb;
  r.planning.seed = seed;
  r.planning.time_limit = 2.0 * test::timeScale();
  return r;
}

TEST(Pipeline, PlansTimesAndVerifies) {
  const RobotModel robot = loadRobot("planar2");
  const CollisionModel model = plateScene(robot);
  const PlanAndVerifyResult r = planAndVerify(model, pipelineRequest(3));
  ASSERT_EQ(r.status, PipelineStatus::Verified) << r.message;
  EXPECT_EQ(exitCode(r.status), 0);
  EXPECT_TRUE(r.report.verified());
  EXPECT_EQ(r.retime_factor, 1.0);
  EXPECT_GT(r.trajectory.duration(), 0.0);
  EXPECT_LT((r.trajectory.position(r.trajectory.duration()) - kQb).norm(), 1e-9);
  EXPECT_GT(r.times.plan, 0.0);
  EXPECT_GT(r.times.verification, 0.0);

  EXPECT_EQ(r.path_mode_used, PathMode::Blend);

  PlanRequest p2p = pipelineRequest(3);
  p2p.path = PathMode::PointToPoint;
  const PlanAndVerifyResult p = planAndVerify(model, p2p);
  EXPECT_EQ(p.status, PipelineStatus::Verified) << p.message;
  EXPECT_EQ(p.plan.waypoints, r.plan.waypoints);  // same seed, same path
  // Stopping at every waypoint takes longer than blending through them.
  EXPECT_GE(p.trajectory.duration(), r.trajectory.duration() - 1e-9);
}

// Issue 11, item 5: the collision verdict does not depend on the output rate. The blended
// trajectory around the plate is verified at 1 kHz; at 1 Hz its straight chords between the
// output samples cut through the plate, but the check follows the actual motion.
TEST(Pipeline, CollisionVerdictDoesNotDependOnTheSampleRate) {
  const RobotModel robot = loadRobot("planar2");
  const CollisionModel model = plateScene(robot);
  NewtonEulerDynamics dyn(model);
  CollisionWorkspace ws(model);
  int shown = 0;  // seeds whose 1 Hz chords cut the plate
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    const PlanAndVerifyResult r = planAndVerify(model, pipelineRequest(seed));
    ASSERT_EQ(r.status, PipelineStatus::Verified) << r.message;
    VerifyOptions slow;
    slow.sample_rate = 1.0;
    const VerificationReport rep = verify(model, &dyn, r.trajectory, slow);
    EXPECT_TRUE(rep.verified()) << "seed " << seed << ": " << toString(rep.verdict)
                                << (rep.first_violation ? " " + rep.first_violation->name : "");
    EXPECT_EQ(rep.sample_count, static_cast<int>(std::ceil(r.trajectory.duration() - 1e-9)) + 1);
    EXPECT_GE(rep.check_rate, 1000.0);
    EXPECT_GT(rep.chord_deviation, 0.0);
    EXPECT_LT(rep.chord_deviation, 0.1 * slow.clearance);
    // The old check (straight chords between the 1 Hz samples) would have found a collision.
    MotionRequest mr;
    mr.resolution = MotionResolution::DisplacementBound;
    mr.max_displacement = 1e-3;
    MotionResult mres;
    bool chord_collides = false;
    for (int k = 0; k + 1 < rep.sample_count; ++k)
      chord_collides = chord_collides || !checkMotion(model, ws, rep.samples.q.col(k), rep.samples.q.col(k + 1), mr, mres);
    shown += chord_collides;
  }
  EXPECT_GT(shown, 0) << "no 1 Hz chord cuts the plate: the test shows nothing";
  std::printf("1 Hz chords through the plate on %d of 12 seeds; all verified\n", shown);
}

TEST(Pipeline, RetimesWhenTorqueLimited) {
  RobotModel robot = loadRobot("planar2");
  VecX full, gravity;
  peakTorques(robot, swing(robot), full, gravity);
  for (int j = 0; j < 2; ++j)
    robot.joints[static_cast<std::size_t>(j)].limits.effort_max = gravity[j] + 0.3 * (full[j] - gravity[j]);
  const CollisionModel model = scene(robot);
  const PlanAndVerifyResult r = planAndVerify(model, pipelineRequest(1));
  ASSERT_EQ(r.status, PipelineStatus::Verified) << r.message;
  EXPECT_EQ(r.retime_status, RetimeStatus::Retimed);
  EXPECT_GT(r.retime_factor, 1.0);
  EXPECT_GE(r.report.peakTorqueRatio(), 0.97);
  EXPECT_LE(r.report.peakTorqueRatio(), 1.0 + 1e-6);

  PlanRequest no_retime = pipelineRequest(1);
  no_retime.retime = false;
  const PlanAndVerifyResult n = planAndVerify(model, no_retime);
  EXPECT_EQ(n.status, PipelineStatus::InfeasibleAfterRetiming);
  EXPECT_EQ(exitCode(n.status), 1);
}

TEST(Pipeline, StatusesAndExitCodes) {
  RobotModel weak = loadRobot("planar2");
  weak.joints[0].limits.effort_max = 1.0;  // far below the ~5 N m gravity torque of link 1
  const PlanAndVerifyResult g = planAndVerify(scene(weak), pipelineRequest(1));
  EXPECT_EQ(g.status, PipelineStatus::InfeasibleAfterRetiming);
  EXPECT_EQ(exitCode(g.status), 1);
  ASSERT_TRUE(g.gravity_violation);
  EXPECT_NE(g.message.find("planar2/j1"), std::string::npos) << g.message;

  const RobotModel robot = loadRobot("planar2");
  const CollisionModel model = plateScene(robot);
  PlanRequest bad_goal = pipelineRequest(1);
  bad_goal.planning.goal = vec2(M_PI / 2, 0.3);  // link 2 up through the plate
  const PlanAndVerifyResult b = planAndVerify(model, bad_goal);
  EXPECT_EQ(b.status, PipelineStatus::InvalidGoal);
  EXPECT_EQ(exitCode(b.status), 2);

  // Goal under a roof over the arm stretched to the right: link 1 cannot rise above q1 ~ 0.15
  // there, so q1 = 2 is out of reach.
  const CollisionModel cage = scene(robot, {box("roof", 0.0, 0.8, 0.09, 0.13)});
  PlanRequest enclosed = pipelineRequest(1);
  enclosed.planning.start = vec2(2.0, 0.0);
  enclosed.planning.goal = vec2(0.05, 0.0);
  enclosed.planning.time_limit = 0.3;
  CollisionWorkspace ws(cage);
  ASSERT_EQ(stateProblem(cage, ws, enclosed.planning.goal), "");
  ASSERT_EQ(stateProblem(cage, ws, enclosed.planning.start), "");
  const PlanAndVerifyResult e = planAndVerify(cage, enclosed);
  EXPECT_EQ(e.status, PipelineStatus::NoPath) << e.message;
  EXPECT_EQ(exitCode(e.status), 3);
}

// Latency of plan + time law + verification on a planar4 scene, 20 seeds per configuration
// (printed; the numbers go to docs/planning.md). Asserts every run verifies.
void latency(bool smooth, PathMode mode, const char* label) {
  CollisionScene s;
  RobotInstance r;
  r.name = "planar4";
  r.model = loadRobot("planar4");
  r.geometry = rodGeometry(r.model);
  s.robots.push_back(r);
  s.obstacles.push_back(box("floor", -4.0, 4.0, -1.0, -0.06));
  s.obstacles.push_back(box("wall_low", -0.1, 0.1, 1.3, 2.3));
  s.obstacles.push_back(box("wall_high", -0.1, 0.1, 2.7, 4.0));
  const CollisionModel model(s, "gap scene");
  std::vector<double> plan_t, simp_t, law_t, ver_t, total_t, dur, wps;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    PlanRequest req;
    req.planning.start = (VecX(4) << 0.15, 0, 0, 0).finished();
    req.planning.goal = (VecX(4) << M_PI - 0.15, 0, 0, 0).finished();
    req.planning.seed = seed;
    req.planning.time_limit = 5.0 * test::timeScale();
    req.planning.smooth = smooth;
    req.path = mode;
    const PlanAndVerifyResult res = planAndVerify(model, req);
    ASSERT_EQ(res.status, PipelineStatus::Verified) << "seed " << seed << ": " << res.message;
    plan_t.push_back(res.times.plan);
    simp_t.push_back(res.times.simplify);
    law_t.push_back(res.times.time_law);
    ver_t.push_back(res.times.verification + res.times.retiming);
    total_t.push_back(res.times.total);
    dur.push_back(res.trajectory.duration());
    wps.push_back(static_cast<double>(res.plan.waypoints.size()));
  }
  auto stat = [](std::vector<double> v, double p) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(std::lround(p * static_cast<double>(v.size() - 1)))];
  };
  std::printf("planar4 gap scene, RRTConnect, %s, 20 seeds: median / p95\n", label);
  std::printf("  plan (ms)      %8.2f / %8.2f\n", 1e3 * stat(plan_t, 0.5), 1e3 * stat(plan_t, 0.95));
  std::printf("  simplify (ms)  %8.2f / %8.2f\n", 1e3 * stat(simp_t, 0.5), 1e3 * stat(simp_t, 0.95));
  std::printf("  time law (ms)  %8.3f / %8.3f\n", 1e3 * stat(law_t, 0.5), 1e3 * stat(law_t, 0.95));
  std::printf("  verify (ms)    %8.2f / %8.2f\n", 1e3 * stat(ver_t, 0.5), 1e3 * stat(ver_t, 0.95));
  std::printf("  total (ms)     %8.2f / %8.2f\n", 1e3 * stat(total_t, 0.5), 1e3 * stat(total_t, 0.95));
  std::printf("  waypoints      %8.0f / %8.0f\n", stat(wps, 0.5), stat(wps, 0.95));
  std::printf("  duration (s)   %8.2f / %8.2f\n", stat(dur, 0.5), stat(dur, 0.95));
}

TEST(Pipeline, LatencyPlanar4PointToPoint) { latency(true, PathMode::PointToPoint, "shortcut+smooth, point-to-point"); }
TEST(Pipeline, LatencyPlanar4NoSmoothing) { latency(false, PathMode::PointToPoint, "shortcut only, point-to-point"); }
TEST(Pipeline, LatencyPlanar4Blend) { latency(true, PathMode::Blend, "shortcut+smooth, blend (default)"); }

// A margin the user asks for is kept along the whole motion, not only at the checked states:
// planar2 sweeps its tip past a 2 cm ball whose closest approach (0.042 m) lies between states
// 0.133 m away. Margin 0.05 m: rejected by conservative advancement and by verification even
// at 2 Hz; margin 0.03 m: accepted.
TEST(Verification, UserMarginIsKeptBetweenSamples) {
  const RobotDescription d = loadRobotDescription("planar2");
  KinematicsWorkspace kws(d.model);
  VecX qm(2), qa(2), qb(2);
  qm << 1.0, 0.5;
  qa << 0.8, 0.5;
  qb << 1.2, 0.5;
  const Vec3 tip = toolPose(d.model, kws, qm).translation();
  const Vec3 u = (tip - d.model.T_world_base.translation()).normalized();
  CollisionScene sc;
  sc.robots.push_back({"arm", d.model, d.geometry});
  Obstacle ball;
  ball.name = "ball";
  ball.shapes.push_back(Shape::sphere(0.02));
  ball.T_world_obstacle = makePose(Mat3::Identity(), tip + 0.067 * u);
  sc.obstacles.push_back(ball);
  const CollisionModel model(sc, "margin test");
  CollisionWorkspace ws(model);
  CollisionRequest dreq;
  dreq.distance = true;
  dreq.stop_at_first = false;
  CollisionResult r;
  double closest = 1e9;
  for (int i = 0; i <= 4000; ++i) {
    checkCollision(model, ws, VecX(qa + (i / 4000.0) * (qb - qa)), dreq, r);
    closest = std::min(closest, r.clearance);
  }
  checkCollision(model, ws, qa, dreq, r);
  ASSERT_GT(r.clearance, 0.1);
  ASSERT_GT(closest, 0.03);
  ASSERT_LT(closest, 0.05);

  MotionRequest ca;
  ca.resolution = MotionResolution::ConservativeAdvancement;
  MotionResult mres;
  ca.collision.margin = 0.05;
  EXPECT_FALSE(checkMotion(model, ws, qa, qb, ca, mres));
  ca.collision.margin = 0.03;
  EXPECT_TRUE(checkMotion(model, ws, qa, qb, ca, mres));

  auto line = [&](double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) {
    q = qa + t * (qb - qa);
    qd = qb - qa;
    qdd.setZero();
  };
  for (const double rate : {2.0, 1000.0}) {
    VerifyOptions opt;
    opt.check_torque = false;
    opt.require_rest = false;  // a constant-speed sweep
    opt.sample_rate = rate;
    opt.collision.margin = 0.05;
    EXPECT_EQ(verify(model, nullptr, line, 1.0, opt).verdict, Verdict::Collision) << rate;
    opt.collision.margin = 0.03;
    EXPECT_EQ(verify(model, nullptr, line, 1.0, opt).verdict, Verdict::Verified) << rate;
  }
}

}  // namespace
}  // namespace coplan::planner
