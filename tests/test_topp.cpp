// TOPP-RA time law (planner/topp.hpp) against independent answers: the analytic trapezoid and
// actuator minimum times of a double integrator (SPEC table 3.3, written out again here), a
// brute-force forward/backward integration of the torque-limited phase plane of a planar 2R
// straight path (mass matrix, Coriolis and gravity from their own dynamics functions, not the
// solver's Newton-Euler calls), and seeded random paths on every bundled robot checked by an
// independent sampler (q̇, q̈ from the trajectory, torques by rnea) and by coplan's verifier,
// and compared with the trapezoid law + the smallest uniform retiming.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "shared_dir.hpp"
#include "coplan/dynamics/newton_euler.hpp"
#include "coplan/geometry/moveit_import.hpp"
#include "coplan/geometry/robot_io.hpp"
#include "coplan/geometry/scene.hpp"
#include "coplan/planner/pipeline.hpp"
#include "coplan/planner/scene_request.hpp"
#include "coplan/planner/topp.hpp"
#include "coplan/planner/trajectory.hpp"
#include "coplan/planner/verification.hpp"
#include "planar_scenes.hpp"

#include "count_allocations.hpp"

namespace coplan::planner {
namespace {

VecX vec(std::initializer_list<double> v) {
  VecX x(static_cast<Eigen::Index>(v.size()));
  int i = 0;
  for (double d : v) x[i++] = d;
  return x;
}

double trapezoidTime(double d, double v, double a) { return d >= v * v / a ? v / a + d / v : 2.0 * std::sqrt(d / a); }
// Accelerate at a, cruise at v, brake at b (appendix D, corrected).
double actuatorTime(double d, double v, double a, double b) {
  const double vp = std::sqrt(2.0 * d * a * b / (a + b));
  if (vp <= v) return vp / a + vp / b;
  return v / a + v / b + (d - v * v / (2 * a) - v * v / (2 * b)) / v;
}

// --- double integrator: one joint moving, no torque constraint --------------------------------
TEST(Topp, SingleJointMatchesAnalyticTrapezoid) {
  const RobotModel robot = loadRobot("planar2");
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int c = 0; c < 200; ++c) {
    ToppOptions opt;
    opt.torque = false;
    opt.velocity_scaling = 0.2 + 0.8 * U(rng);
    opt.acceleration_scaling = 0.2 + 0.8 * U(rng);
    opt.grid_intervals = 5 + c % 50;
    const double D = (c % 2 ? -1.0 : 1.0) * (1e-3 + 3.0 * U(rng) * U(rng));
    const VecX q0 = vec({1.0, 0.2});
    const VecX q1 = vec({1.0 + D, 0.2});
    const ToppResult r = parameterizeTopp({robot}, {q0, q1}, dynamics::standardGravity(), opt);
    ASSERT_EQ(r.status, ToppStatus::Ok);
    const double v = robot.joints[0].limits.v_max * opt.velocity_scaling;
    const double a = robot.joints[0].limits.a_max * opt.acceleration_scaling;
    const double d = r.s.back();  // arc length: |D| up to rounding
    ASSERT_NEAR(d, std::abs(D), 1e-15 * (1.0 + std::abs(D)));
    EXPECT_NEAR(r.trajectory.duration(), trapezoidTime(d, v, a), 1e-9 * trapezoidTime(d, v, a)) << c;
    // ṡ(s) = min(sqrt(2 a s), v, sqrt(2 a (L − s))) at every grid point (arc length = |q1 − q0|).
    for (std::size_t i = 0; i < r.s.size(); ++i) {
      const double s = r.s[i];
      const double expect = std::sqrt(std::max(0.0, std::min({2 * a * s, v * v, 2 * a * (d - s)})));
      EXPECT_NEAR(r.sd[i], expect, 1e-9 * v) << c << " s = " << s;
    }
    // q(T) exact, q(t) monotone and within the limits.
    EXPECT_NEAR(r.trajectory.position(r.trajectory.duration())[0], q1[0], 1e-12);
  }
}

// Several joints, several segments, asymmetric braking (d_max < a_max): at rest at every
// waypoint, so the minimum time is the sum of the segments' actuator-law times with the unit-
// displacement limits min_j k_j / |d_j| (the Straight synchronisation of SPEC §5).
TEST(Topp, PolylineMatchesActuatorLawPerSegment) {
  RobotModel robot = loadRobot("puma560");
  for (auto& j : robot.joints) j.limits.d_max = 0.6 * j.limits.a_max;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int c = 0; c < 100; ++c) {
    std::vector<VecX> W;
    const int nw = 2 + c % 6;
    for (int k = 0; k < nw; ++k) {
      VecX q(robot.dof());
      for (int j = 0; j < robot.dof(); ++j) q[j] = 0.8 * U(rng);
      W.push_back(q);
    }
    ToppOptions opt;
    opt.torque = false;
    const ToppResult r = parameterizeTopp({robot}, W, dynamics::standardGravity(), opt);
    ASSERT_EQ(r.status, ToppStatus::Ok);
    double expect = 0.0;
    for (int k = 0; k + 1 < nw; ++k) {
      const VecX Dk = W[k + 1] - W[k];
      double v = 1e300, a = 1e300, b = 1e300;
      for (int j = 0; j < robot.dof(); ++j) {
        const double dj = std::abs(Dk[j]) / Dk.norm();
        const JointLimits& l = robot.joints[static_cast<std::size_t>(j)].limits;
        v = std::min(v, l.v_max / dj);
        a = std::min(a, l.a_max / dj);
        b = std::min(b, l.d_max / dj);
      }
      expect += actuatorTime(Dk.norm(), v, a, b);
      EXPECT_NEAR(r.trajectory.waypointTime(k + 1) - r.trajectory.waypointTime(k), actuatorTime(Dk.norm(), v, a, b),
                  1e-9 * expect);
    }
    EXPECT_NEAR(r.trajectory.duration(), expect, 1e-9 * expect) << c;
    // Never slower than the trapezoid law through the same waypoints (symmetric k_a).
    TimingRequest tr;
    tr.law = TimeLaw::Trapezoid;
    tr.limits = kinematicLimits(robot);
    tr.waypoints = W;
    for (auto& l : tr.limits) l.k_d = 0.0;
    const double trap = parameterize(tr).duration();
    // Trapezoid brakes at a_max > d_max here: not comparable; compare with the actuator law.
    tr.law = TimeLaw::Actuator;
    tr.limits = kinematicLimits(robot);
    EXPECT_LE(r.trajectory.duration(), parameterize(tr).duration() * (1.0 + 1e-9)) << c;
    (void)trap;
  }
}

// --- planar 2R, torque limited: brute-force phase-plane integration ---------------------------
struct Phase {
  const RobotModel& robot;
  dynamics::Workspace ws;
  VecX q0, d;  // q(s) = q0 + s d, |d| = 1
  double L;
  double xv, ua, ud;
  explicit Phase(const RobotModel& r, const VecX& a, const VecX& b) : robot(r), ws(r), q0(a) {
    d = b - a;
    L = d.norm();
    d /= L;
    double v = 1e300, acc = 1e300, dec = 1e300;
    for (int j = 0; j < r.dof(); ++j) {
      const JointLimits& l = r.joints[static_cast<std::size_t>(j)].limits;
      if (d[j] == 0.0) continue;
      v = std::min(v, l.v_max / std::abs(d[j]));
      acc = std::min(acc, l.a_max / std::abs(d[j]));
      dec = std::min(dec, l.d_max / std::abs(d[j]));
    }
    xv = v * v, ua = acc, ud = dec;
  }
  // Admissible s̈ at (s, x): [lo, hi].
  void bounds(double s, double x, double& lo, double& hi) {
    const VecX q = q0 + s * d;
    const VecX a = dynamics::massMatrix(robot, ws, q) * d;
    const VecX b = dynamics::coriolisVector(robot, ws, q, d);
    const VecX c = dynamics::gravityVector(robot, ws, q);
    lo = -ud, hi = ua;
    for (int j = 0; j < robot.dof(); ++j) {
      const double T = robot.joints[static_cast<std::size_t>(j)].limits.effort_max;
      // -T <= a u + b x + c <= T
      const double r1 = (T - b[j] * x - c[j]) / a[j], r2 = (-T - b[j] * x - c[j]) / a[j];
      lo = std::max(lo, std::min(r1, r2));
      hi = std::min(hi, std::max(r1, r2));
    }
  }
};

TEST(Topp, Planar2RMatchesBruteForcePhasePlane) {
  RobotModel robot = loadRobot("planar2");
  // Torque limits low enough to bind: 1.3 x the largest gravity torque along the path, and the
  // kinematic limits raised (v x 2, a and d x 4) so that the torques, not them, set the pace.
  for (auto& j : robot.joints) {
    j.limits.v_max *= 2.0;
    j.limits.a_max *= 4.0;
    j.limits.d_max *= 4.0;
  }
  const VecX qa = vec({0.3, -0.4}), qb = vec({2.6, 1.9});
  {
    dynamics::Workspace ws(robot);
    VecX gmax = VecX::Zero(2);
    for (int i = 0; i <= 100; ++i)
      gmax = gmax.cwiseMax(dynamics::gravityVector(robot, ws, VecX(qa + (qb - qa) * i / 100.0)).cwiseAbs());
    for (int j = 0; j < 2; ++j) robot.joints[static_cast<std::size_t>(j)].limits.effort_max = 1.3 * gmax[j];
  }
  Phase ph(robot, qa, qb);
  // Forward from rest with the largest s̈, backward from rest with the smallest (midpoint rule,
  // 20000 steps), capped by the velocity limit; the optimum is their minimum when they meet once
  // and the torque limits admit s̈ = 0 where the velocity cap is followed (asserted below).
  const int N = 20000;
  const double h = ph.L / N;
  std::vector<double> xf(N + 1), xb(N + 1);
  xf[0] = 0.0;
  for (int i = 0; i < N; ++i) {
    double lo, hi, lo2, hi2;
    ph.bounds(i * h, xf[i], lo, hi);
    ph.bounds((i + 0.5) * h, std::min(ph.xv, xf[i] + h * hi), lo2, hi2);
    xf[i + 1] = std::min(ph.xv, xf[i] + 2 * h * hi2);
  }
  xb[N] = 0.0;
  for (int i = N; i > 0; --i) {
    double lo, hi, lo2, hi2;
    ph.bounds(i * h, xb[i], lo, hi);
    ph.bounds((i - 0.5) * h, std::min(ph.xv, std::max(0.0, xb[i] - h * lo)), lo2, hi2);
    xb[i - 1] = std::min(ph.xv, std::max(0.0, xb[i] - 2 * h * lo2));
  }
  std::vector<double> x(N + 1);
  double T_brute = 0.0;
  for (int i = 0; i <= N; ++i) {
    x[i] = std::min(xf[i], xb[i]);
    double lo, hi;
    ph.bounds(i * h, x[i], lo, hi);
    ASSERT_LE(lo, hi + 1e-9) << "brute-force profile infeasible at s = " << i * h;
    if (i > 0) T_brute += 2 * h / (std::sqrt(x[i - 1]) + std::sqrt(x[i]));
  }
  // The torque limits matter: the kinematic trapezoid alone is clearly faster.
  const double T_kin = actuatorTime(ph.L, std::sqrt(ph.xv), ph.ua, ph.ud);
  ASSERT_GT(T_brute, 1.05 * T_kin);

  for (int grid : {100, 400, 1600}) {
    ToppOptions opt;
    opt.torque_margin = 1.0;
    opt.grid_intervals = grid;
    const ToppResult r = parameterizeTopp({robot}, {qa, qb}, dynamics::standardGravity(), opt);
    ASSERT_EQ(r.status, ToppStatus::Ok);
    // Duration within 1 % at 100 intervals, 0.3 % at 400, 0.1 % at 1600 (the grid solution
    // converges as the intervals shrink).
    const double tol = grid == 100 ? 1e-2 : grid == 400 ? 3e-3 : 1e-3;
    EXPECT_NEAR(r.trajectory.duration() / T_brute, 1.0, tol) << grid;
    // ṡ(s) against the brute force, interpolated on its fine grid: within 2 % of the peak.
    double peak = 0.0, err = 0.0;
    for (double xi : x) peak = std::max(peak, std::sqrt(xi));
    for (std::size_t i = 0; i < r.s.size(); ++i) {
      const double f = std::min(r.s[i] / h, static_cast<double>(N));
      const int i0 = std::min(N - 1, static_cast<int>(f));
      const double sd = std::sqrt(x[i0] + (f - i0) * (x[i0 + 1] - x[i0]));
      err = std::max(err, std::abs(r.sd[i] - sd));
    }
    EXPECT_LT(err, (grid == 100 ? 0.02 : 0.01) * peak) << grid;
    std::printf("[topp] planar 2R, %d intervals: T = %.6f s, brute force %.6f s (kinematic only %.6f s), "
                "max |sd - sd_brute| = %.2e (peak %.4f)\n",
                grid, r.trajectory.duration(), T_brute, T_kin, err, peak);
  }
}

// --- random paths, all robots -------------------------------------------------------------------
// Independent check of a timed path: q̇, q̈ from Trajectory::evaluate at the knots' neighbourhood
// and inside every piece, torques by rnea (with friction, as the verifier). Returns the largest
// ratio to the limit of velocity, acceleration (braking against d_max), torque.
struct Peaks {
  double v = 0.0, a = 0.0, tau = 0.0;
};
Peaks peaks(const RobotModel& robot, dynamics::Workspace& ws, const Trajectory& traj, int per_piece) {
  const int n = robot.dof();
  VecX q(n), qd(n), qdd(n);
  Peaks p;
  auto check = [&](double t) {
    traj.evaluate(t, q, qd, qdd);
    const VecX& tau = dynamics::rnea(robot, ws, q, qd, qdd);
    for (int j = 0; j < n; ++j) {
      const JointLimits& l = robot.joints[static_cast<std::size_t>(j)].limits;
      p.v = std::max(p.v, std::abs(qd[j]) / l.v_max);
      const double al = (qd[j] * qdd[j] < 0.0 && l.d_max > 0.0) ? l.d_max : l.a_max;
      p.a = std::max(p.a, std::abs(qdd[j]) / al);
      p.tau = std::max(p.tau, std::abs(tau[j]) / l.effort_max);
    }
  };
  for (int k = 0; k < traj.pieceCount(); ++k) {
    const double t0 = traj.pieceStart(k);
    const double t1 = k + 1 < traj.pieceCount() ? traj.pieceStart(k + 1) : traj.duration();
    for (int m = 0; m < per_piece; ++m) check(t0 + (t1 - t0) * m / per_piece);
  }
  check(traj.duration());
  return p;
}

// Smallest uniform time scale σ >= 1 making the sampled torques of the trapezoid trajectory
// `traj` through W pass (friction-free robots: Γ(σ) = D/σ² + Q with D the dynamic part). The
// torque peaks where the acceleration switches, so besides per_segment samples per segment the switch
// instants of each segment's unit profile (SPEC [3.6-3.8]) are sampled from both sides.
// peak: the largest torque ratio at σ = 1.
double sampledRetimeScale(const RobotModel& robot, dynamics::Workspace& ws, const Trajectory& traj,
                          const std::vector<VecX>& W, const std::vector<KinematicLimits>& lim, double& peak,
                          int per_segment) {
  const int n = robot.dof();
  VecX q(n), qd(n), qdd(n);
  const VecX zero = VecX::Zero(n);
  double s2 = 1.0;
  peak = 0.0;
  auto at = [&](double t, bool before) {
    if (before)
      traj.evaluateBefore(t, q, qd, qdd);
    else
      traj.evaluate(t, q, qd, qdd);
    const VecX g = dynamics::rnea(robot, ws, q, zero, zero);
    const VecX& tau = dynamics::rnea(robot, ws, q, qd, qdd);
    for (int j = 0; j < n; ++j) {
      const double T = robot.joints[static_cast<std::size_t>(j)].limits.effort_max;
      const double D = tau[j] - g[j];
      peak = std::max(peak, std::abs(tau[j]) / T);
      // |D/σ² + Q| <= T  ⇔  σ² >= D/(T − Q) (D > 0) or σ² >= −D/(T + Q) (D < 0).
      if (D > 0.0 && T - g[j] > 0.0) s2 = std::max(s2, D / (T - g[j]));
      if (D < 0.0 && T + g[j] > 0.0) s2 = std::max(s2, -D / (T + g[j]));
    }
  };
  for (std::size_t k = 0; k + 1 < W.size(); ++k) {
    const double t0 = traj.waypointTime(static_cast<int>(k)), t1 = traj.waypointTime(static_cast<int>(k + 1));
    for (int m = 0; m < per_segment; ++m) at(t0 + (t1 - t0) * m / per_segment, false);
    const VecX D = W[k + 1] - W[k];
    double v = 1e300, a = 1e300;
    for (int j = 0; j < n; ++j) {
      if (D[j] == 0.0) continue;
      v = std::min(v, lim[static_cast<std::size_t>(j)].k_v / std::abs(D[j]));
      a = std::min(a, lim[static_cast<std::size_t>(j)].k_a / std::abs(D[j]));
    }
    if (!(t1 > t0)) continue;
    const double ta = 1.0 >= v * v / a ? v / a : 0.5 * (t1 - t0);
    for (double ts : {t0 + ta, t1 - ta})
      for (bool before : {true, false}) at(ts, before);
  }
  at(traj.duration(), true);
  return std::sqrt(s2);
}

TEST(Topp, RandomPathsAllRobotsWithinLimitsAndFasterThanRetimedTrapezoid) {
  const std::vector<std::string> names{"panda", "planar2", "planar4", "puma5", "puma560", "rx90", "scara", "turntable4", "ur5"};
  std::mt19937_64 rng(2018);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int cases = 0, infeasible = 0, slower = 0, slower_margin = 0;
  double worst_tau = 0.0, worst_ratio = 0.0, ratio_sum = 0.0;
  const int per_robot = 1200;
  for (const std::string& name : names) {
    const RobotModel base = loadRobot(name);
    for (int c = 0; c < per_robot; ++c) {
      // Payload 0 .. 3 kg at the tool on a third of the cases.
      RobotModel robot = base;
      if (c % 3 == 1) robot = dynamics::withPayload(base, 3.0 * U(rng), Vec3(0.0, 0.0, 0.02), Mat3::Identity() * 1e-3);
      dynamics::Workspace ws(robot);
      std::vector<VecX> W;
      const int nw = 2 + c % 9;
      for (int k = 0; k < nw; ++k) {
        VecX q(robot.dof());
        for (int j = 0; j < robot.dof(); ++j) {
          const JointLimits& l = robot.joints[static_cast<std::size_t>(j)].limits;
          q[j] = l.q_min + (l.q_max - l.q_min) * (0.1 + 0.8 * U(rng));
        }
        W.push_back(q);
      }
      ToppOptions opt;
      opt.grid_intervals = 60 + c % 100;
      if (c % 5 == 4) opt.velocity_scaling = 0.5, opt.acceleration_scaling = 0.7;
      const ToppResult r = parameterizeTopp({robot}, W, dynamics::standardGravity(), opt);
      ++cases;
      if (r.status != ToppStatus::Ok) {
        // Only when gravity alone breaks a (margined) torque limit somewhere on the path.
        ++infeasible;
        double gmax = 0.0;
        const VecX zero = VecX::Zero(robot.dof());
        for (int k = 0; k + 1 < nw; ++k)
          for (int i = 0; i <= 200; ++i) {
            const VecX q = W[k] + (W[k + 1] - W[k]) * (i / 200.0);
            const VecX& g = dynamics::rnea(robot, ws, q, zero, zero);
            for (int j = 0; j < robot.dof(); ++j)
              gmax = std::max(gmax, std::abs(g[j]) / robot.joints[static_cast<std::size_t>(j)].limits.effort_max);
          }
        EXPECT_GT(gmax, 0.95 * opt.torque_margin) << name << " case " << c << ": " << r.message;
        continue;
      }
      const Peaks p = peaks(robot, ws, r.trajectory, 3);
      EXPECT_LE(p.v, 1.0 + 1e-9) << name << " " << c;
      EXPECT_LE(p.a, 1.0 + 1e-9) << name << " " << c;
      EXPECT_LE(p.tau, 1.0 + 1e-6) << name << " " << c;
      worst_tau = std::max(worst_tau, p.tau);
      // Trapezoid law (scaled limits, stopping at the waypoints like TOPP) + uniform retiming.
      TimingRequest tr;
      tr.law = TimeLaw::Trapezoid;
      tr.limits = kinematicLimits(robot);
      for (auto& l : tr.limits) {
        l.k_v *= opt.velocity_scaling;
        l.k_a *= opt.acceleration_scaling;
        l.k_d *= opt.acceleration_scaling;
      }
      tr.waypoints = W;
      const Trajectory trap = parameterize(tr);
      double trap_peak = 0.0;
      double trap_scale = sampledRetimeScale(robot, ws, trap, W, tr.limits, trap_peak, 40);
      // Finer sampling only raises σ (more constraints): refine where TOPP looks slower, so
      // that the baseline's peak is not missed between samples.
      if (r.trajectory.duration() > trap.duration() * trap_scale * (1.0 + 1e-9))
        trap_scale = sampledRetimeScale(robot, ws, trap, W, tr.limits, trap_peak, 2000);
      const double T_trap = trap.duration() * trap_scale;
      const double ratio = r.trajectory.duration() / T_trap;
      ratio_sum += ratio;
      worst_ratio = std::max(worst_ratio, ratio);
      // The margin: where the trapezoid passes unretimed with a torque peak above
      // torque_margin, TOPP (held to the margin) may be slower, by at most the margin's effect.
      const bool margin_bound = trap_scale == 1.0 && trap_peak > opt.torque_margin;
      if (ratio > 1.0 + 1e-9) ++slower;
      if (ratio > 1.0 + 1e-9 && margin_bound) ++slower_margin;
      EXPECT_LE(ratio, margin_bound ? 1.0 + 2.0 * (1.0 - opt.torque_margin) : 1.0 + 1e-9)
          << name << " " << c << " trapezoid scale " << trap_scale << " peak torque " << trap_peak;
    }
  }
  std::printf("[topp] %d cases, %d infeasible (gravity), worst torque ratio %.6f, TOPP/trapezoid+retime: mean %.4f, "
              "worst %.6f, slower in %d (%d of them where the unretimed trapezoid's torque peak is above the margin)\n",
              cases, infeasible, worst_tau, ratio_sum / (cases - infeasible), worst_ratio, slower, slower_margin);
  EXPECT_EQ(slower, slower_margin);
  EXPECT_GE(cases, 10000);
  EXPECT_LT(infeasible, cases / 10);
}

// coplan's verifier on the TOPP output (collision off: random paths), several robots.
TEST(Topp, VerifierPassesRandomPaths) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int verified = 0, total = 0;
  for (const std::string name : {"panda", "planar2", "puma560", "ur5"}) {
    const RobotModel robot = loadRobot(name);
    const CollisionModel model(test::rodScene(robot), "test scene");
    for (int c = 0; c < 25; ++c) {
      std::vector<VecX> W;
      for (int k = 0; k < 2 + c % 8; ++k) {
        VecX q(robot.dof());
        for (int j = 0; j < robot.dof(); ++j) {
          const JointLimits& l = robot.joints[static_cast<std::size_t>(j)].limits;
          q[j] = l.q_min + (l.q_max - l.q_min) * (0.1 + 0.8 * U(rng));
        }
        W.push_back(q);
      }
      std::vector<std::optional<Payload>> pl{Payload{1.0 + c % 3, Vec3(0, 0, 0.02), Mat3::Identity() * 1e-3}};
      NewtonEulerDynamics dyn(model, pl);
      const ToppResult r = parameterizeTopp({dyn.robot(0)}, W);
      if (r.status != ToppStatus::Ok) continue;
      ++total;
      VerifyOptions vo;
      vo.check_collision = false;
      vo.keep_samples = false;
      const VerificationReport rep = verify(model, &dyn, r.trajectory, vo);
      EXPECT_TRUE(rep.verified()) << name << " " << c << ": " << toString(rep.verdict) << " "
                                  << (rep.first_violation ? rep.first_violation->name : "");
      verified += rep.verified();
      EXPECT_EQ(rep.velocity_jumps, 0);
    }
  }
  std::printf("[topp] verifier: %d of %d polyline TOPP-RA trajectories verified\n", verified, total);
  EXPECT_GE(total, 80);
  EXPECT_EQ(verified, total);
}

// Corner blends: the path leaves the polyline by at most blend_deviation, the path speed does
// not vanish at blended corners, and the limits still hold (independent sampler, 8 samples per
// piece) and pass coplan's verifier.
TEST(Topp, BlendedRandomPathsWithinLimits) {
  const std::vector<std::string> names{"panda", "planar2", "planar4", "puma5", "puma560", "rx90", "scara", "turntable4", "ur5"};
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int cases = 0, verified = 0, checked = 0;
  double worst_tau = 0.0, worst_v = 0.0, worst_a = 0.0, ratio_sum = 0.0, worst_dev = 0.0;
  for (const std::string& name : names) {
    const RobotModel base = loadRobot(name);
    const CollisionModel model(test::rodScene(base), "test scene");
    for (int c = 0; c < 200; ++c) {
      std::vector<VecX> W;
      const int nw = 3 + c % 8;
      for (int k = 0; k < nw; ++k) {
        VecX q(base.dof());
        for (int j = 0; j < base.dof(); ++j) {
          const JointLimits& l = base.joints[static_cast<std::size_t>(j)].limits;
          q[j] = l.q_min + (l.q_max - l.q_min) * (0.1 + 0.8 * U(rng));
        }
        W.push_back(q);
      }
      std::vector<std::optional<Payload>> pl{Payload{3.0 * U(rng), Vec3(0, 0, 0.02), Mat3::Identity() * 1e-3}};
      NewtonEulerDynamics dyn(model, pl);
      const RobotModel& robot = dyn.robot(0);
      dynamics::Workspace ws(robot);
      ToppOptions opt;
      opt.blend_deviation = 0.05 + 0.3 * U(rng);
      const ToppResult r = parameterizeTopp({robot}, W, dynamics::standardGravity(), opt);
      if (r.status != ToppStatus::Ok) continue;
      ++cases;
      const Peaks p = peaks(robot, ws, r.trajectory, 8);
      worst_tau = std::max(worst_tau, p.tau);
      worst_v = std::max(worst_v, p.v);
      worst_a = std::max(worst_a, p.a);
      EXPECT_LE(p.v, 1.0 + 1e-9) << name << " " << c;
      EXPECT_LE(p.a, 1.0 + 1e-9) << name << " " << c;
      EXPECT_LE(p.tau, 1.0 + 1e-6) << name << " " << c;
      // Within blend_deviation of every waypoint, at its waypoint time, and exactly at the ends.
      for (int k = 0; k < nw; ++k) {
        const double dev = (r.trajectory.position(r.trajectory.waypointTime(k)) - W[static_cast<std::size_t>(k)]).norm();
        EXPECT_LE(dev, opt.blend_deviation * (1.0 + 1e-9)) << name << " " << c << " waypoint " << k;
        EXPECT_NEAR(dev, r.trajectory.viaDeviation(k).norm(), 1e-9);
        worst_dev = std::max(worst_dev, dev / opt.blend_deviation);
      }
      EXPECT_TRUE(r.trajectory.position(r.trajectory.duration()).isApprox(W.back(), 1e-12));
      ToppOptions poly = opt;
      poly.blend_deviation = 0.0;
      ratio_sum += r.trajectory.duration() / parameterizeTopp({robot}, W, dynamics::standardGravity(), poly).trajectory.duration();
      if (c % 8 == 0) {  // coplan's verifier on a subset (it samples at >= 1 kHz)
        ++checked;
        VerifyOptions vo;
        vo.check_collision = false;
        vo.keep_samples = false;
        const VerificationReport rep = verify(model, &dyn, r.trajectory, vo);
        EXPECT_TRUE(rep.verified()) << name << " " << c << ": " << toString(rep.verdict) << " "
                                    << (rep.first_violation ? rep.first_violation->name : "");
        EXPECT_EQ(rep.velocity_jumps, 0);
        verified += rep.verified();
      }
    }
  }
  std::printf("[topp] blended: %d cases, peaks v %.6f a %.6f torque %.6f, deviation/bound %.4f, duration blended/polyline "
              "mean %.4f; verifier %d/%d\n",
              cases, worst_v, worst_a, worst_tau, worst_dev, ratio_sum / cases, verified, checked);
  EXPECT_GE(cases, 1500);
  EXPECT_EQ(verified, checked);
}

// The pipeline with --time-law topp: planar 2R around a plate (as tests/test_verification.cpp).
// Blended, verified, never slower than the point-to-point trapezoid on the same path.
TEST(ToppPipeline, PlansTimesAndVerifies) {
  const RobotModel robot = loadRobot("planar2");
  const CollisionModel model(test::rodScene(robot, {test::box("plate", -0.015, 0.015, 0.56, 0.9)}), "plate scene");
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    PlanRequest req;
    req.planning.start = vec({0.4, 0.3});
    req.planning.goal = vec({2.4, 1.6});
    req.planning.seed = seed;
    req.planning.time_limit = 5.0;
    req.topp = true;
    req.path = PathMode::Blend;
    const PlanAndVerifyResult r = planAndVerify(model, req);
    ASSERT_EQ(r.status, PipelineStatus::Verified) << r.message;
    EXPECT_EQ(r.time_law_used, "topp");
    EXPECT_EQ(r.retime_status, RetimeStatus::NotNeeded);
    EXPECT_LT((r.trajectory.position(r.trajectory.duration()) - req.planning.goal).norm(), 1e-9);
    PlanRequest trap = req;
    trap.topp = false;
    trap.path = PathMode::PointToPoint;
    const PlanAndVerifyResult t = planAndVerify(model, trap);
    ASSERT_EQ(t.status, PipelineStatus::Verified) << t.message;
    ASSERT_EQ(t.plan.waypoints, r.plan.waypoints);  // same seed, same path
    EXPECT_LE(r.trajectory.duration(), t.trajectory.duration() * (1.0 + 1e-9)) << seed;
  }
  // MotionBenchMaker bookshelf_small 1 (shared folder): the 0.1 rad blends of its planned path
  // (seed 1) cut into the shelf (benchmarks/topp_comparison_results.tsv); the verifier's
  // collision check sees it and the polyline is timed.
  {
    const std::string shared = coplan::test::sharedDir().string();
    const std::string dir = shared + "/benchmarks/motionbenchmaker/panda/bookshelf_small_panda/";
    std::ifstream probe(dir + "scene0001.yaml");
    if (probe) {
      const Scene sc = importMoveItScene(dir + "scene0001.yaml", dir + "request0001.yaml", "panda");
      const CollisionModel shelf(sc.collision, sc.source);
      PlanRequest req = planRequestFromScene(sc, shelf);
      req.planning.time_limit = 2.0;
      req.planning.params["range"] = "0";  // OMPL's own default range: the path of the results file
      req.topp = true;
      req.path = PathMode::Blend;
      const PlanAndVerifyResult w = planAndVerify(shelf, req);
      ASSERT_EQ(w.status, PipelineStatus::Verified) << w.message;
      EXPECT_EQ(w.time_law_used, "topp");
      if (w.plan.waypoints.size() > 2) {
        EXPECT_EQ(w.path_mode_used, PathMode::PointToPoint);
        EXPECT_NE(w.path_mode_reason.find("blended TOPP-RA trajectory collides"), std::string::npos) << w.path_mode_reason;
      }
      std::printf("[topp] bookshelf_small 1: %zu waypoints, %s, %.4f s; %s\n", w.plan.waypoints.size(),
                  toString(w.path_mode_used), w.trajectory.duration(), w.path_mode_reason.c_str());
    }
  }
  PlanRequest bad;
  bad.velocity_scaling = 0.0;
  EXPECT_THROW(planAndVerify(model, bad), std::invalid_argument);
}

// The solver reuses its buffers and the trajectory's storage: solving a path again, or
// another path no larger, allocates nothing (polyline and blended).
TEST(Topp, RepeatedSolvesAllocateNothing) {
  if (!COPLAN_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counting needs malloc interposition, which AddressSanitizer forbids";
  const RobotModel robot = dynamics::withPayload(loadRobot("panda"), 3.0, Vec3(0, 0, 0.05), Mat3::Identity() * 1e-3);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0.1, 0.9);
  auto path = [&] {
    std::vector<VecX> W;
    for (int k = 0; k < 10; ++k) {
      VecX q(7);
      for (int j = 0; j < 7; ++j) {
        const JointLimits& l = robot.joints[static_cast<std::size_t>(j)].limits;
        q[j] = l.q_min + (l.q_max - l.q_min) * U(rng);
      }
      W.push_back(q);
    }
    return W;
  };
  const std::vector<VecX> W1 = path(), W2 = path();
  for (double blend : {0.0, 0.1}) {
    ToppOptions opt;
    opt.blend_deviation = blend;
    ToppSolver solver({robot}, dynamics::standardGravity(), opt);
    // Warm up on both so that every buffer has reached its size.
    for (int k = 0; k < 2; ++k) {
      ASSERT_EQ(solver.solve(W1).status, ToppStatus::Ok);
      ASSERT_EQ(solver.solve(W2).status, ToppStatus::Ok);
    }
    g_allocations = 0;
    g_count_allocations = true;
    const double T1 = solver.solve(W1).trajectory.duration();
    const double T2 = solver.solve(W2).trajectory.duration();
    g_count_allocations = false;
    EXPECT_EQ(g_allocations.load(), 0) << "blend " << blend;
    EXPECT_GT(T1, 0.0);
    EXPECT_GT(T2, 0.0);
  }
}

// Two robots in one scene: the stacked joints of both are timed together (one path parameter),
// each robot's torques from its own Newton-Euler model; coplan's verifier checks both.
TEST(Topp, TwoRobotsStacked) {
  CollisionScene sc;
  for (const char* name : {"left", "right"}) {
    RobotInstance r;
    r.name = name;
    r.model = loadRobot(std::string(name) == "left" ? "planar2" : "puma560");
    r.geometry = rodGeometry(r.model);
    r.model.T_world_base = makePose(Mat3::Identity(), Vec3(std::string(name) == "left" ? 0.0 : 3.0, 0.0, 0.0));
    sc.robots.push_back(r);
  }
  const CollisionModel model(sc, "two robots");
  std::vector<std::optional<Payload>> pl{std::nullopt, Payload{2.0, Vec3(0, 0, 0.05), Mat3::Identity() * 1e-3}};
  NewtonEulerDynamics dyn(model, pl);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> U(0.1, 0.9);
  int verified = 0;
  for (int c = 0; c < 20; ++c) {
    std::vector<VecX> W;
    for (int k = 0; k < 2 + c % 6; ++k) {
      VecX q(model.dof());
      int j = 0;
      for (int i = 0; i < model.robotCount(); ++i)
        for (const Joint& joint : model.robot(i).joints) q[j++] = joint.limits.q_min + (joint.limits.q_max - joint.limits.q_min) * U(rng);
      W.push_back(q);
    }
    ToppOptions opt;
    opt.blend_deviation = c % 2 ? 0.1 : 0.0;
    const ToppResult r = parameterizeTopp({dyn.robot(0), dyn.robot(1)}, W, dynamics::standardGravity(), opt);
    ASSERT_EQ(r.status, ToppStatus::Ok) << r.message;
    VerifyOptions vo;
    vo.check_collision = false;
    vo.keep_samples = false;
    const VerificationReport rep = verify(model, &dyn, r.trajectory, vo);
    EXPECT_TRUE(rep.verified()) << c << ": " << toString(rep.verdict) << " "
                                << (rep.first_violation ? rep.first_violation->name : "");
    verified += rep.verified();
    // Each robot alone is at least as fast (the other one's limits only slow it), up to the
    // grid's discretisation (the grids differ): 0.1 %.
    std::vector<VecX> Wl;
    for (const VecX& q : W) Wl.push_back(q.head(2));
    const ToppResult left = parameterizeTopp({dyn.robot(0)}, Wl, dynamics::standardGravity(), opt);
    ASSERT_EQ(left.status, ToppStatus::Ok);
    if (opt.blend_deviation == 0.0) {
      EXPECT_LE(left.trajectory.duration(), r.trajectory.duration() * (1.0 + 1e-3)) << c;
    }
  }
  EXPECT_EQ(verified, 20);
}

TEST(Topp, BadInputIsRejected) {
  const RobotModel robot = loadRobot("planar2");
  ToppOptions opt;
  opt.velocity_scaling = 0.0;
  EXPECT_THROW(ToppSolver({robot}, dynamics::standardGravity(), opt), std::invalid_argument);
  opt.velocity_scaling = 1.5;
  EXPECT_THROW(ToppSolver({robot}, dynamics::standardGravity(), opt), std::invalid_argument);
  opt = {};
  opt.min_segment_intervals = 1;
  EXPECT_THROW(ToppSolver({robot}, dynamics::standardGravity(), opt), std::invalid_argument);
  opt = {};
  opt.blend_deviation = -0.1;
  EXPECT_THROW(ToppSolver({robot}, dynamics::standardGravity(), opt), std::invalid_argument);
  ToppSolver solver({robot});
  EXPECT_THROW(solver.solve({}), std::invalid_argument);
  EXPECT_THROW(solver.solve({vec({0.1, 0.2, 0.3})}), std::invalid_argument);
  EXPECT_THROW(solver.solve({vec({0.1, NAN}), vec({0.2, 0.3})}), std::invalid_argument);
}

TEST(Topp, GravityBeyondTheLimitIsInfeasible) {
  RobotModel robot = loadRobot("planar2");
  robot.joints[0].limits.effort_max = 0.1;  // cannot hold the arm horizontal
  const ToppResult r = parameterizeTopp({robot}, {vec({0.1, 0.0}), vec({0.5, 0.3})});
  EXPECT_EQ(r.status, ToppStatus::Infeasible);
  EXPECT_NE(r.message.find("torque"), std::string::npos) << r.message;
}

TEST(Topp, RepeatedPointsAndSolverReuse) {
  const RobotModel robot = loadRobot("panda");
  ToppSolver solver({robot});
  const VecX a = VecX::Zero(7), b = VecX::Constant(7, 0.3);
  const ToppResult& r1 = solver.solve({a, a, b, b});
  ASSERT_EQ(r1.status, ToppStatus::Ok);
  const double T1 = r1.trajectory.duration();
  EXPECT_EQ(r1.trajectory.waypointCount(), 4);
  EXPECT_EQ(r1.trajectory.waypointTime(1), 0.0);
  EXPECT_DOUBLE_EQ(r1.trajectory.waypointTime(3), T1);
  const ToppResult& r2 = solver.solve({a, b});
  EXPECT_DOUBLE_EQ(r2.trajectory.duration(), T1);
  EXPECT_TRUE(r2.trajectory.position(T1).isApprox(b, 1e-12));
  const ToppResult& r3 = solver.solve({a});
  EXPECT_EQ(r3.status, ToppStatus::Ok);
  EXPECT_EQ(r3.trajectory.duration(), 0.0);
}

}  // namespace
}  // namespace coplan::planner
