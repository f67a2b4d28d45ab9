// The jerk-limited double-S law (planner/time_law.hpp, TimeLaw::DoubleS; docs/time-laws.md §9)
// against Biagiotti & Melchiorri's closed-form minimum time (§3.4, written out again here), an
// independent bisection for the asymmetric case, and properties checked by finite differences
// of the evaluated trajectory: limits never exceeded, a bound reached, never faster than the
// trapezoid/actuator law, approaching it as j_max grows. Then the jerk check of the verifier
// and the pipeline on the Panda scene.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "coplan/geometry/scene.hpp"
#include "coplan/planner/pipeline.hpp"
#include "coplan/planner/scene_request.hpp"
#include "coplan/planner/time_law.hpp"
#include "coplan/planner/trajectory.hpp"
#include "coplan/planner/verification.hpp"
#include "count_allocations.hpp"
#include "fuzz.hpp"

namespace {

using namespace coplan;
using namespace coplan::planner;

// Biagiotti & Melchiorri §3.4, rest to rest (v0 = v1 = 0), symmetric limits: the minimum time.
// Case 1: v_max reached (T_v > 0), with a_max reached or not in the acceleration phase [3.19];
// case 2: v_max not reached, a_max reached [3.26]; a_max not reached either: T = 4 T_j with
// h = 2 j T_j³ (jerk +j, −j, −j, +j for T_j each).
double bmMinimumTime(double h, double vmax, double amax, double jmax) {
  double Tj, Ta;
  if (vmax * jmax >= amax * amax) {
    Tj = amax / jmax;
    Ta = Tj + vmax / amax;
  } else {
    Tj = std::sqrt(vmax / jmax);
    Ta = 2 * Tj;
  }
  const double Tv = h / vmax - Ta;  // Ta = Td
  if (Tv >= 0) return 2 * Ta + Tv;
  Tj = amax / jmax;
  const double delta = std::pow(amax, 4) / (jmax * jmax) + 4 * h * amax;
  Ta = (amax * amax / jmax + std::sqrt(delta)) / (2 * amax);
  if (Ta >= 2 * Tj) return 2 * Ta;
  return 4 * std::cbrt(h / (2 * jmax));
}

// Asymmetric limits (acceleration a, braking b), by bisection on the peak speed: the fastest
// speed change 0 -> v lasts v/a + a/j (a reached) or 2 sqrt(v/j), and covers v T/2.
double bisectionMinimumTime(double h, double vmax, double a, double b, double j) {
  auto dur = [j](double v, double acc) { return v * j >= acc * acc ? v / acc + acc / j : 2 * std::sqrt(v / j); };
  auto dist = [&](double v) { return 0.5 * v * (dur(v, a) + dur(v, b)); };
  double v = vmax;
  if (dist(vmax) > h) {
    double lo = 0, hi = vmax;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (dist(mid) <= h ? lo : hi) = mid;
    }
    v = 0.5 * (lo + hi);
  }
  return dur(v, a) + dur(v, b) + std::max(0.0, (h - dist(v)) / v);
}

using test::Fuzz;

std::string describe(double D, const KinematicLimits& l) {
  std::ostringstream s;
  s.precision(17);
  s << "D=" << D << " k_v=" << l.k_v << " k_a=" << l.k_a << " k_d=" << l.k_d << " k_j=" << l.k_j;
  return s.str();
}

// ---- minimum durations ------------------------------------------------------------------------

TEST(DoubleS, MinimumTimeOfEachCaseMatchesTheClosedForm) {
  struct Case {
    double h, v, a, j, expected;
    const char* what;
  };
  const std::vector<Case> cases = {
      {10, 1, 2, 10, 10.7, "v and a reached: h/v + v/a + a/j"},
      {10, 1, 5, 10, 10 + 2 * std::sqrt(0.1), "v reached, a not: h/v + 2 sqrt(v/j)"},
      {1, 10, 2, 10, (0.4 + std::sqrt(8.16)) / 2, "v not reached, a reached: 2 Ta [3.26]"},
      {0.01, 10, 10, 10, 4 * std::cbrt(0.0005), "neither reached: 4 (h/(2j))^(1/3)"},
  };
  for (const Case& c : cases) {
    const KinematicLimits l{c.v, c.a, 0, c.j};
    EXPECT_NEAR(minimumDuration(TimeLaw::DoubleS, c.h, l), c.expected, 1e-9 * c.expected) << c.what;
    EXPECT_NEAR(minimumDuration(TimeLaw::DoubleS, -c.h, l), c.expected, 1e-9 * c.expected) << c.what;
    EXPECT_NEAR(bmMinimumTime(c.h, c.v, c.a, c.j), c.expected, 1e-9 * c.expected) << c.what << " (the test's formula)";
  }
  // The regime of each case, from the profile itself.
  const JointProfile p1 = JointProfile::minimumTime(TimeLaw::DoubleS, 0, 10, {1, 2, 0, 10});
  EXPECT_DOUBLE_EQ(p1.cruiseSpeed(), 1);
  EXPECT_DOUBLE_EQ(p1.accelerationMagnitude(), 2);
  const JointProfile p3 = JointProfile::minimumTime(TimeLaw::DoubleS, 0, 1, {10, 2, 0, 10});
  EXPECT_LT(p3.cruiseSpeed(), 10);
  EXPECT_EQ(p3.accelerationEnd(), p3.brakingStart());  // no cruise
  EXPECT_DOUBLE_EQ(p3.accelerationMagnitude(), 2);
  const JointProfile p4 = JointProfile::minimumTime(TimeLaw::DoubleS, 0, 0.01, {10, 10, 0, 10});
  EXPECT_LT(p4.accelerationMagnitude(), 10);
  EXPECT_NEAR(p4.accelerationJerkTime() * 4, p4.duration(), 1e-12);
}

TEST(DoubleS, RandomMinimumTimesMatchTheClosedFormAndTheBisection) {
  Fuzz f(2024);
  int counts[4] = {0, 0, 0, 0};  // v&a reached, v reached a not, v not a reached, neither
  for (int i = 0; i < 20000; ++i) {
    const double h = f.logUniform(1e-6, 20), v = f.logUniform(0.05, 10), a = f.logUniform(0.05, 100);
    const double j = f.logUniform(0.1, 1e5);
    const double b = i % 2 ? a : f.logUniform(0.05, 100);  // half of them asymmetric
    const KinematicLimits l{v, a, b, j};
    const double T = minimumDuration(TimeLaw::DoubleS, h, l);
    const double ref = b == a ? bmMinimumTime(h, v, a, j) : bisectionMinimumTime(h, v, a, b, j);
    ASSERT_NEAR(T, ref, 1e-9 * ref) << describe(h, l);
    if (b == a) {
      const JointProfile p = JointProfile::minimumTime(TimeLaw::DoubleS, 0, h, l);
      const bool v_reached = p.cruiseSpeed() == v, a_reached = p.accelerationMagnitude() == a;
      ++counts[v_reached ? (a_reached ? 0 : 1) : (a_reached ? 2 : 3)];
    }
  }
  for (int c : counts) EXPECT_GT(c, 200) << "every case is exercised";
}

// ---- profiles, checked by finite differences of the evaluated trajectory -----------------------

TEST(DoubleS, RandomProfilesStayWithinTheLimitsReachOneAndAreNeverFasterThanTheTrapezoid) {
  Fuzz f(7);
  long over = 0, not_optimal = 0, faster = 0, ends = 0, checks = 0;
  std::string first;
  auto fail = [&](long& counter, const std::string& what) {
    if (counter++ == 0 && first.empty()) first = what;
  };
  const int kProfiles = 12000;
  for (int i = 0; i < kProfiles; ++i) {
    const double sgn = f.integer(0, 1) ? 1.0 : -1.0;
    const double D = sgn * f.logUniform(1e-4, 20), q_i = f.uniform(-3, 3);
    KinematicLimits l{f.logUniform(0.05, 10), f.logUniform(0.05, 100), 0, f.logUniform(0.5, 1e5)};
    if (i % 3 == 0) l.k_d = f.logUniform(0.05, 100);
    const std::string what = describe(D, l);
    const JointProfile p = JointProfile::minimumTime(TimeLaw::DoubleS, q_i, q_i + D, l);
    const double T = p.duration();
    // Never faster than the jerk-unbounded law with the same limits (the actuator law; the
    // trapezoid when k_d = k_a).
    const double T_trap = minimumDuration(l.k_d == 0 ? TimeLaw::Trapezoid : TimeLaw::Actuator, D, l);
    ++checks;
    if (!(T >= T_trap * (1 - 1e-12))) fail(faster, what);
    // Exact rest at both ends.
    double q, qd, qdd;
    p.evaluate(0, q, qd, qdd);
    if (q != q_i || qd != 0 || qdd != 0) fail(ends, what + " start");
    p.evaluate(T, q, qd, qdd);
    if (q != q_i + D || std::abs(qd) > 1e-12 * l.k_v || std::abs(qdd) > 1e-12 * l.k_a) fail(ends, what + " end");
    // Dense samples: derivatives by differences of the evaluated trajectory.
    const int N = 600;
    const double h = T / N;
    double peak_v = 0, peak_a = 0, peak_d = 0, peak_j = 0;
    double q0, v0, a0;
    p.evaluate(0, q0, v0, a0);
    for (int k = 1; k <= N; ++k) {
      const double t = k == N ? T : k * h;
      double q1, v1, a1;
      p.evaluate(t, q1, v1, a1);
      const double dt = t - (k - 1) * h;
      // Velocity and acceleration from the positions and velocities (trapezoid rule), so the
      // reported qd, qdd are those of the motion; jerk from the reported accelerations.
      const double j_fd = std::abs(a1 - a0) / dt;
      const double v_fd = std::abs(q1 - q0) / dt;  // mean speed, <= peak speed
      const double a_fd = std::abs(v1 - v0) / dt;
      const double e_q = std::abs(q1 - q0 - 0.5 * dt * (v0 + v1));
      const double e_v = std::abs(v1 - v0 - 0.5 * dt * (a0 + a1));
      ++checks;
      if (e_q > 0.25 * std::max(l.k_a, l.brake()) * dt * dt * (1 + 1e-9) + 1e-12 * (std::abs(q_i) + std::abs(D)))
        fail(over, what + " q and qd disagree at t=" + std::to_string(t));
      if (e_v > 0.25 * l.k_j * dt * dt * (1 + 1e-9) + 1e-12 * l.k_v)
        fail(over, what + " qd and qdd disagree at t=" + std::to_string(t));
      peak_v = std::max({peak_v, std::abs(v1), v_fd});
      peak_j = std::max(peak_j, j_fd);
      // Speeding up (qd qdd > 0) against k_a, braking against k_d.
      const bool braking = v1 * a1 < 0;
      (braking ? peak_d : peak_a) = std::max(braking ? peak_d : peak_a, std::abs(a1));
      if (a_fd > std::max(l.k_a, l.brake()) * (1 + 1e-9)) fail(over, what + " finite-difference acceleration");
      q0 = q1, v0 = v1, a0 = a1;
    }
    // The phase times (where the peaks are), evaluated too.
    for (double t : {p.accelerationJerkTime(), p.accelerationEnd() - p.accelerationJerkTime(), p.accelerationEnd(),
                     p.brakingStart(), T - p.brakingJerkTime()}) {
      p.evaluate(t, q, qd, qdd);
      peak_v = std::max(peak_v, std::abs(qd));
      (qd * qdd < 0 ? peak_d : peak_a) = std::max(qd * qdd < 0 ? peak_d : peak_a, std::abs(qdd));
    }
    // The jerk inside the first jerk phase, by a difference of accelerations.
    const double tj = p.accelerationJerkTime();
    double qa, va, aa, qb, vb, ab;
    p.evaluate(0.25 * tj, qa, va, aa);
    p.evaluate(0.75 * tj, qb, vb, ab);
    peak_j = std::max(peak_j, std::abs(ab - aa) / (0.5 * tj));
    ++checks;
    const double tol = 1 + 1e-9;
    if (peak_v > l.k_v * tol || peak_a > l.k_a * tol || peak_d > l.brake() * tol || peak_j > l.k_j * tol)
      fail(over, what + " peaks v " + std::to_string(peak_v / l.k_v) + " a " + std::to_string(peak_a / l.k_a) +
                     " d " + std::to_string(peak_d / l.brake()) + " j " + std::to_string(peak_j / l.k_j));
    // Time-optimal: the jerk phases run at k_j, and the speed, the acceleration or the braking
    // limit is reached, unless the profile is jerk-bound alone (T = 4 (|D|/(2 k_j))^(1/3), the
    // fastest rest-to-rest motion under a jerk bound only).
    const bool bound = peak_v >= l.k_v * (1 - 1e-6) || peak_a >= l.k_a * (1 - 1e-6) || peak_d >= l.brake() * (1 - 1e-6);
    const bool jerk_only = std::abs(T - 4 * std::cbrt(std::abs(D) / (2 * l.k_j))) <= 1e-9 * T;
    ++checks;
    if (!(peak_j >= l.k_j * (1 - 1e-6)) || !(bound || jerk_only)) fail(not_optimal, what);
  }
  EXPECT_EQ(over, 0) << first;
  EXPECT_EQ(not_optimal, 0) << first;
  EXPECT_EQ(faster, 0) << first;
  EXPECT_EQ(ends, 0) << first;
  EXPECT_GT(checks, 7000000);
}

TEST(DoubleS, ApproachesTheTrapezoidAsTheJerkLimitGrows) {
  Fuzz f(11);
  for (int i = 0; i < 500; ++i) {
    const double D = f.logUniform(1e-3, 20);
    KinematicLimits l{f.logUniform(0.05, 10), f.logUniform(0.05, 100), 0, 1};
    if (i % 2) l.k_d = f.logUniform(0.05, 100);
    const double T_inf = minimumDuration(i % 2 ? TimeLaw::Actuator : TimeLaw::Trapezoid, D, l);
    double prev = std::numeric_limits<double>::infinity();
    for (double j = 1e-1; j <= 1e12; j *= 10) {
      l.k_j = j;
      const double T = minimumDuration(TimeLaw::DoubleS, D, l);
      ASSERT_GE(T, T_inf * (1 - 1e-12)) << describe(D, l);
      ASSERT_LE(T, prev * (1 + 1e-12)) << describe(D, l) << ": slower with a larger jerk limit";
      prev = T;
    }
    EXPECT_NEAR(prev, T_inf, 1e-6 * T_inf) << describe(D, l);
  }
  // Both the speed and the accelerations reached: exactly (k_a + k_d)/(2 k_j) more.
  const KinematicLimits l{1, 2, 4, 100};
  EXPECT_NEAR(minimumDuration(TimeLaw::DoubleS, 10, l) - minimumDuration(TimeLaw::Actuator, 10, l), 3.0 / 100, 1e-12);
}

TEST(DoubleS, StretchedProfilesAndNoJerkLimit) {
  const KinematicLimits l{1, 2, 0, 10};
  const JointProfile m = JointProfile::minimumTime(TimeLaw::DoubleS, 0, 3, l);
  const JointProfile s = JointProfile::withDuration(TimeLaw::DoubleS, 0, 3, l, 2 * m.duration());
  EXPECT_DOUBLE_EQ(s.duration(), 2 * m.duration());
  EXPECT_DOUBLE_EQ(s.cruiseSpeed(), m.cruiseSpeed() / 2);
  EXPECT_DOUBLE_EQ(s.jerkMagnitude(), m.jerkMagnitude() / 8);
  for (double t : {0.1, 0.7, 1.9, 3.3}) EXPECT_NEAR(s.position(2 * t), m.position(t), 1e-12);
  EXPECT_EQ(s.position(s.duration()), 3.0);
  EXPECT_THROW(JointProfile::withDuration(TimeLaw::DoubleS, 0, 3, l, 0.5 * m.duration()), std::invalid_argument);
  // k_j = 0 in a JointProfile: no jerk bound, the actuator law's duration.
  EXPECT_NEAR(minimumDuration(TimeLaw::DoubleS, 3, {1, 2, 0, 0}), minimumDuration(TimeLaw::Trapezoid, 3, l), 1e-12);
}

// ---- several joints -----------------------------------------------------------------------------

TEST(DoubleS, SynchronisedSegmentsStayOnTheLineAndWithinEveryJointsLimits) {
  Fuzz f(99);
  for (int i = 0; i < 2000; ++i) {
    const int n = f.integer(1, 7);
    std::vector<KinematicLimits> lim;
    VecX q_i(n), q_f(n);
    for (int j = 0; j < n; ++j) {
      lim.push_back({f.logUniform(0.1, 5), f.logUniform(0.5, 50), i % 2 ? f.logUniform(0.5, 50) : 0.0,
                     f.logUniform(10, 1e4)});
      q_i[j] = f.uniform(-2, 2);
      q_f[j] = f.integer(0, 6) == 0 ? q_i[j] : f.uniform(-2, 2);
    }
    const Trajectory tr = pointToPoint(q_i, q_f, lim, TimeLaw::DoubleS);
    const double T = tr.duration();
    ASSERT_EQ(tr.position(T), q_f);
    const VecX D = q_f - q_i;
    const int N = 400;
    VecX q(n), qd(n), qdd(n), qdd_prev = VecX::Zero(n);
    double peak = 0;  // max over joints of the max ratio to a limit
    for (int k = 0; k <= N; ++k) {
      const double t = k == N ? T : T * k / N;
      tr.evaluate(t, q, qd, qdd);
      // On the straight segment: q − q_i parallel to D.
      const double s = D.squaredNorm() > 0 ? (q - q_i).dot(D) / D.squaredNorm() : 0.0;
      ASSERT_LE((q - q_i - s * D).lpNorm<Eigen::Infinity>(), 1e-12 * (1 + D.lpNorm<Eigen::Infinity>()));
      for (int j = 0; j < n; ++j) {
        const KinematicLimits& l = lim[static_cast<std::size_t>(j)];
        const double alim = qd[j] * qdd[j] < 0 ? l.brake() : l.k_a;
        ASSERT_LE(std::abs(qd[j]), l.k_v * (1 + 1e-9));
        ASSERT_LE(std::abs(qdd[j]), alim * (1 + 1e-9));
        if (k > 0 && T > 0) {
          ASSERT_LE(std::abs(qdd[j] - qdd_prev[j]) / (T / N), l.k_j * (1 + 1e-9)) << "joint " << j;
        }
        peak = std::max({peak, std::abs(qd[j]) / l.k_v, std::abs(qdd[j]) / alim});
      }
      qdd_prev = qdd;
    }
    if (D.lpNorm<Eigen::Infinity>() > 0) {
      EXPECT_GT(peak, 0.0);
      // At least as long as each joint's own double-S minimum (the slowest joint's bound).
      for (int j = 0; j < n; ++j)
        EXPECT_GE(T, minimumDuration(TimeLaw::DoubleS, D[j], lim[static_cast<std::size_t>(j)]) * (1 - 1e-12));
    }
  }
}

TEST(DoubleS, IndependentSyncStretchesEveryJointToTheSlowest) {
  const std::vector<KinematicLimits> lim = {{1, 2, 0, 10}, {2, 20, 5, 1000}, {0.5, 1, 0, 4}};
  const VecX q_i = VecX::Zero(3), q_f = (VecX(3) << 1.5, -0.7, 0.2).finished();
  double slowest = 0;
  for (int j = 0; j < 3; ++j)
    slowest = std::max(slowest, minimumDuration(TimeLaw::DoubleS, q_f[j], lim[static_cast<std::size_t>(j)]));
  EXPECT_NEAR(synchronisedDuration(TimeLaw::DoubleS, q_f, lim, SyncMode::Independent), slowest, 1e-12 * slowest);
  EXPECT_GE(synchronisedDuration(TimeLaw::DoubleS, q_f, lim, SyncMode::Straight), slowest * (1 - 1e-12));
  const Trajectory tr = pointToPoint(q_i, q_f, lim, TimeLaw::DoubleS, SyncMode::Independent);
  EXPECT_EQ(tr.position(tr.duration()), q_f);
  const int N = 2000;
  VecX q(3), qd(3), qdd(3), prev = VecX::Zero(3);
  for (int k = 0; k <= N; ++k) {
    tr.evaluate(tr.duration() * k / N, q, qd, qdd);
    for (int j = 0; j < 3; ++j) {
      const KinematicLimits& l = lim[static_cast<std::size_t>(j)];
      EXPECT_LE(std::abs(qd[j]), l.k_v * (1 + 1e-9));
      EXPECT_LE(std::abs(qdd[j]), (qd[j] * qdd[j] < 0 ? l.brake() : l.k_a) * (1 + 1e-9));
      if (k > 0) {
        EXPECT_LE(std::abs(qdd[j] - prev[j]) / (tr.duration() / N), l.k_j * (1 + 1e-9));
      }
    }
    prev = qdd;
  }
}

TEST(DoubleS, RequestErrorsBeforeTiming) {
  TimingRequest r;
  r.law = TimeLaw::DoubleS;
  r.limits = {{1, 1, 0, 10}, {1, 1, 0, 0}};
  r.waypoints = {VecX::Zero(2), VecX::Ones(2)};
  try {
    r.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint 2 has none"), std::string::npos) << e.what();
  }
  r.limits[1].k_j = 10;
  EXPECT_NO_THROW(r.validate());
  r.path = PathMode::Blend;
  try {
    r.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("blend needs the trapezoid or actuator law, got double-s"), std::string::npos)
        << e.what();
  }
  r.limits[1].k_j = -1;
  r.path = PathMode::PointToPoint;
  EXPECT_THROW(r.validate(), std::invalid_argument);
  EXPECT_EQ(parseTimeLaw("double-s"), TimeLaw::DoubleS);
  EXPECT_TRUE(isJerkLimitedLaw(TimeLaw::DoubleS));
  EXPECT_FALSE(isPolynomialLaw(TimeLaw::DoubleS));
}

TEST(DoubleS, EvaluationAllocatesNothing) {
#if !COPLAN_COUNT_ALLOCATIONS
  GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
#else
  TimingRequest r;
  r.law = TimeLaw::DoubleS;
  r.limits.assign(7, {2, 10, 0, 5000});
  Fuzz f(3);
  for (int k = 0; k < 10; ++k) {
    VecX w(7);
    for (int j = 0; j < 7; ++j) w[j] = f.uniform(-2, 2);
    r.waypoints.push_back(w);
  }
  const Trajectory tr = parameterize(r);
  VecX q(7), qd(7), qdd(7);
  g_allocations = 0;
  g_count_allocations = true;
  for (int k = 0; k <= 10000; ++k) tr.evaluate(tr.duration() * k / 10000, q, qd, qdd);
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
#endif
}

// ---- verification and the pipeline on the Panda -------------------------------------------------

std::string sceneFile(const char* name) { return std::string(COPLAN_SOURCE_DIR) + "/scenes/" + name; }

TEST(JerkCheck, DoubleSPassesAndTheTrapezoidFailsOnThePanda) {
  const Scene scene = loadScene(sceneFile("panda_table_shelf.yaml"));
  const CollisionModel model(scene.collision, scene.source);
  ASSERT_GT(model.robot(0).joints[0].limits.j_max, 0.0);
  const VecX q_a = scene.start();
  VecX q_b = q_a;
  q_b[0] += 0.6, q_b[1] -= 0.3, q_b[3] += 0.4, q_b[6] -= 1.0;
  NewtonEulerDynamics dyn(model);
  VerifyOptions opt;
  opt.check_collision = false;
  opt.check_torque = false;
  for (TimeLaw law : {TimeLaw::DoubleS, TimeLaw::Trapezoid}) {
    const Trajectory tr = pointToPoint(q_a, q_b, stackedKinematicLimits(model), law);
    opt.check_jerk = false;  // the default: reported, not checked
    const VerificationReport quiet = verify(model, &dyn, tr, opt);
    EXPECT_TRUE(quiet.verified()) << toString(law) << ": " << toString(quiet.verdict);
    ASSERT_TRUE(quiet.hasJerkLimits());
    EXPECT_FALSE(quiet.jerk_checked);
    opt.check_jerk = true;
    const VerificationReport rep = verify(model, &dyn, tr, opt);
    EXPECT_TRUE(rep.jerk_checked);
    if (law == TimeLaw::DoubleS) {
      EXPECT_TRUE(rep.verified()) << (rep.first_violation ? rep.first_violation->name : "");
      EXPECT_LE(rep.peakJerkRatio(), 1 + 1e-6);
      EXPECT_GT(rep.peakJerkRatio(), 0.9);  // the slowest joint runs at its jerk limit
      EXPECT_EQ(rep.acceleration_jumps, 0);
    } else {
      ASSERT_FALSE(rep.verified());
      EXPECT_EQ(rep.verdict, Verdict::JerkLimit);
      ASSERT_TRUE(rep.first_violation.has_value());
      EXPECT_EQ(rep.first_violation->time, 0.0);  // the acceleration steps from rest at t = 0
      EXPECT_NE(rep.first_violation->name.find("panda_joint"), std::string::npos);
      EXPECT_GT(rep.acceleration_jumps, 0);
      EXPECT_GT(rep.count(Verdict::JerkLimit), 0);
      // Time scaling does not make a step continuous.
      EXPECT_EQ(retime(model, &dyn, tr, opt).status, RetimeStatus::NotRetimable);
    }
  }
}

TEST(JerkCheck, FiniteDifferencesCatchAJerkAboveTheLimit) {
  const Scene scene = loadScene(sceneFile("panda_table_shelf.yaml"));
  const CollisionModel model(scene.collision, scene.source);
  std::vector<KinematicLimits> lim = stackedKinematicLimits(model);
  for (KinematicLimits& l : lim) l.k_j *= 1.5;  // timed for 1.5 times the robot's jerk limits
  const VecX q_a = scene.start();
  VecX q_b = q_a;
  q_b[2] += 0.8;
  const Trajectory tr = pointToPoint(q_a, q_b, lim, TimeLaw::DoubleS);
  VerifyOptions opt;
  opt.check_collision = false;
  opt.check_torque = false;
  opt.check_jerk = true;
  const VerificationReport rep = verify(model, nullptr, tr, opt);
  ASSERT_EQ(rep.verdict, Verdict::JerkLimit);
  EXPECT_EQ(rep.first_violation->joint, 2);
  EXPECT_GT(rep.first_violation->value, 1.2 * 5000);  // joint 3's j_max is 5000
  EXPECT_EQ(rep.first_violation->limit, 5000);
  EXPECT_EQ(rep.acceleration_jumps, 0);
  // Its jerk phases (10/7500 s) outlast a 1 ms check interval: the differences see 7500 exactly.
  EXPECT_NEAR(rep.peakJerkRatio(), 1.5, 1e-6);
  // Retiming by s slows the jerk by s^3: cbrt(1.5).
  const RetimeResult r = retime(model, nullptr, tr, opt);
  ASSERT_EQ(r.status, RetimeStatus::Retimed);
  EXPECT_NEAR(r.scale, std::cbrt(1.5), 2e-3 * std::cbrt(1.5));
  EXPECT_TRUE(r.report.verified());
}

TEST(JerkCheck, PlanAndVerifyThePandaSceneWithTheDoubleSLaw) {
  const Scene scene = loadScene(sceneFile("panda_table_shelf.yaml"));
  const CollisionModel model(scene.collision, scene.source);
  PlanRequest req = planRequestFromScene(scene, model);
  req.law = TimeLaw::DoubleS;
  // Blend is refused before planning.
  EXPECT_THROW(planAndVerify(model, req), std::invalid_argument);
  req.path = PathMode::PointToPoint;
  const PlanAndVerifyResult res = planAndVerify(model, req);
  ASSERT_EQ(res.status, PipelineStatus::Verified) << res.message;
  EXPECT_EQ(res.time_law_used, "double-s");
  EXPECT_TRUE(res.report.jerk_checked);
  EXPECT_LE(res.report.peakJerkRatio(), 1 + 1e-6);
  EXPECT_EQ(res.report.acceleration_jumps, 0);
  EXPECT_EQ(res.retime_status, RetimeStatus::NotNeeded);
  // The trapezoid, same path, with the jerk check on: fails on its acceleration steps.
  PlanRequest trap = req;
  trap.law = TimeLaw::Trapezoid;
  trap.verify.check_jerk = true;
  const PlanAndVerifyResult bad = planAndVerify(model, trap);
  EXPECT_EQ(bad.status, PipelineStatus::InfeasibleAfterRetiming);
  EXPECT_EQ(bad.report.verdict, Verdict::JerkLimit);
  EXPECT_EQ(bad.retime_status, RetimeStatus::NotRetimable);
  EXPECT_GE(res.trajectory.duration(), bad.trajectory.duration());
  // Without the jerk check the trapezoid verifies as before.
  trap.verify.check_jerk = false;
  EXPECT_EQ(planAndVerify(model, trap).status, PipelineStatus::Verified);
  // Jerk scaling: slower, still verified.
  PlanRequest slow = req;
  slow.jerk_scaling = 0.25;
  const PlanAndVerifyResult s = planAndVerify(model, slow);
  ASSERT_EQ(s.status, PipelineStatus::Verified);
  EXPECT_GT(s.trajectory.duration(), res.trajectory.duration());
  EXPECT_LE(s.report.peakJerkRatio(), 0.25 * (1 + 1e-6));
  slow.jerk_scaling = 0;
  EXPECT_THROW(planAndVerify(model, slow), std::invalid_argument);
}

}  // namespace
