// Time laws and time parameterisation (planner/time_law.hpp, trajectory.hpp) against the closed
// forms of SPEC table 3.3 and appendix D, written out again here, and against properties:
// endpoints exact, limits never exceeded, minimality, velocity continuity, time scaling.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "coplan/planner/time_law.hpp"
#include "coplan/planner/trajectory.hpp"
#include "fuzz.hpp"

namespace {

using namespace coplan;
using namespace coplan::planner;

constexpr double kLimitTol = 1e-9;   // relative, limits and minimality
constexpr double kExactTol = 1e-12;  // relative, endpoints and durations

// Table 3.3 and appendix D (two phases below V_max, else three), independent of the library.
double expectedMinimum(TimeLaw law, double D, double kv, double ka, double kd) {
  const double d = std::abs(D);
  switch (law) {
    case TimeLaw::Linear: return d / kv;
    case TimeLaw::Cubic: return std::max(3 * d / (2 * kv), std::sqrt(6 * d / ka));
    case TimeLaw::Quintic: return std::max(15 * d / (8 * kv), std::sqrt(10 * d / (std::sqrt(3.0) * ka)));
    case TimeLaw::BangBang: return std::max(2 * d / kv, 2 * std::sqrt(d / ka));
    case TimeLaw::Trapezoid: return d >= kv * kv / ka ? kv / ka + d / kv : 2 * std::sqrt(d / ka);
    case TimeLaw::Actuator: {
      const double vp = std::sqrt(2 * d * ka * kd / (ka + kd));  // two-phase peak speed
      if (vp <= kv) return vp / ka + vp / kd;                     // accelerate, brake
      return kv / ka + kv / kd + (d - kv * kv / (2 * ka) - kv * kv / (2 * kd)) / kv;  // [D.24–D.26]
    }
    case TimeLaw::DoubleS: break;  // tests/test_double_s.cpp
  }
  return 0;
}

// Peak speed of the phase-form laws at their minimum, for the critical sample time t1 = v/a1.
double expectedPeakSpeed(TimeLaw law, double D, double kv, double ka, double kd) {
  const double a2 = law == TimeLaw::Actuator ? kd : ka;
  return std::min(kv, std::sqrt(2 * std::abs(D) * ka * a2 / (ka + a2)));
}

struct Fuzz : test::Fuzz {
  using test::Fuzz::Fuzz;
  // Zero, tiny, short and long displacements of both signs.
  double displacement() {
    const int kind = integer(0, 19);
    const double sgn = integer(0, 1) ? 1.0 : -1.0;
    if (kind == 0) return 0.0;
    if (kind <= 2) return sgn * logUniform(1e-12, 1e-6);
    return sgn * logUniform(1e-3, 20.0);
  }
  KinematicLimits limits() { return {logUniform(0.05, 10.0), logUniform(0.05, 100.0), logUniform(0.05, 100.0)}; }
};

// Builds the message only on failure.
#define TALLY(tally, cond, msg) (tally).check((cond), [&] { return std::string(msg); })

// Worst violation of a family of checks, with the first offending case kept for the message.
struct Tally {
  long checks = 0, failures = 0;
  std::string first;
  template <class Message>
  void check(bool ok, Message&& what) {
    ++checks;
    if (ok) return;
    if (failures++ == 0) first = what();
  }
  void expectClean(const char* name) const {
    EXPECT_EQ(failures, 0) << name << ": " << failures << " of " << checks
                           << " checks failed; first: " << first;
  }
};

std::string describe(TimeLaw law, double q_i, double D, const KinematicLimits& l, double t = -1) {
  std::ostringstream s;
  s.precision(17);
  s << toString(law) << " q_i=" << q_i << " D=" << D << " k_v=" << l.k_v << " k_a=" << l.k_a
    << " k_d=" << l.k_d;
  if (t >= 0) s << " t=" << t;
  return s.str();
}

// Acceleration limit that applies to a sample: the actuator law brakes at k_d.
double accelLimit(TimeLaw law, const KinematicLimits& l, double D, double qdd) {
  return law == TimeLaw::Actuator && qdd * D < 0 ? l.k_d : l.k_a;
}

// ---- names and validation ----------------------------------------------------------------

TEST(TimeLawNames, RoundTripAndUnknown) {
  const std::vector<std::string> names{"linear", "cubic", "quintic", "bang-bang", "trapezoid", "actuator", "double-s"};
  ASSERT_EQ(allTimeLaws().size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(toString(allTimeLaws()[i]), names[i]);
    ASSERT_TRUE(timeLawFromString(names[i]).has_value());
    EXPECT_EQ(*timeLawFromString(names[i]), allTimeLaws()[i]);
  }
  EXPECT_FALSE(timeLawFromString("trapezoidal").has_value());
  try {
    parseTimeLaw("bangbang");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bang-bang"), std::string::npos) << e.what();
  }
}

TEST(TimeLawValidate, MessagesNameJointAndLimit) {
  TimingRequest r;
  r.limits = {{1, 1, 0}, {1, -2, 0}};
  r.waypoints = {VecX::Zero(2), VecX::Ones(2)};
  try {
    r.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("joint 2"), std::string::npos) << m;
    EXPECT_NE(m.find("k_a"), std::string::npos) << m;
  }
  r.limits[1] = {std::nan(""), 1, 0};
  EXPECT_THROW(r.validate(), std::invalid_argument);
  r.limits[1] = {1, 1, 0};
  EXPECT_NO_THROW(r.validate());
  r.waypoints[1] = VecX::Ones(3);
  EXPECT_THROW(r.validate(), std::invalid_argument);
  r.waypoints = {VecX::Zero(2)};
  EXPECT_THROW(r.validate(), std::invalid_argument);
  r.waypoints = {VecX::Zero(2), VecX::Ones(2)};
  r.path = PathMode::Blend;
  r.law = TimeLaw::Cubic;
  EXPECT_THROW(r.validate(), std::invalid_argument);
  EXPECT_THROW(JointProfile::withDuration(TimeLaw::Cubic, 0, 1, {1, 1, 0}, 0.5), std::invalid_argument);
}

// ---- single-joint laws, >= 1e5 seeded random profiles in total ------------------------------

void fuzzLaw(TimeLaw law, std::uint64_t seed, int profiles) {
  Fuzz f(seed);
  Tally duration, ends, limits, minimal, derivative;
  for (int i = 0; i < profiles; ++i) {
    const double q_i = f.uniform(-3, 3), q_f = q_i + f.displacement(), D = q_f - q_i;
    const KinematicLimits l = f.limits();
    const double kd = law == TimeLaw::Actuator ? l.k_d : l.k_a;
    const JointProfile p = JointProfile::minimumTime(law, q_i, q_f, l);
    const double T = p.duration(), Te = expectedMinimum(law, D, l.k_v, l.k_a, kd);
    TALLY(duration, std::abs(T - Te) <= kExactTol * Te, describe(law, q_i, D, l) + " T=" + std::to_string(T));
    TALLY(duration, std::abs(minimumDuration(law, D, l) - Te) <= kExactTol * Te, describe(law, q_i, D, l));

    const double qscale = std::max({std::abs(q_i), std::abs(q_f), 1e-300});
    double q, qd, qdd;
    p.evaluate(0.0, q, qd, qdd);
    TALLY(ends, std::abs(q - q_i) <= kExactTol * qscale, describe(law, q_i, D, l, 0));
    if (law != TimeLaw::Linear) TALLY(ends, std::abs(qd) <= kExactTol * l.k_v, describe(law, q_i, D, l, 0));
    p.evaluate(T, q, qd, qdd);
    TALLY(ends, std::abs(q - q_f) <= kExactTol * qscale, describe(law, q_i, D, l, T));
    if (law != TimeLaw::Linear) TALLY(ends, std::abs(qd) <= kExactTol * l.k_v, describe(law, q_i, D, l, T));
    p.evaluate(-1.0, q, qd, qdd);
    TALLY(ends, q == q_i && qd == 0 && qdd == 0, describe(law, q_i, D, l, -1));
    p.evaluate(T + 1.0, q, qd, qdd);
    TALLY(ends, q == q_f && qd == 0 && qdd == 0, describe(law, q_i, D, l, T + 1));
    if (D == 0.0) {
      TALLY(duration, T == 0.0, describe(law, q_i, D, l));
      continue;
    }

    // Dense sample plus the times where the peaks are: λ = ½ (peak speed of every polynomial
    // law), λ = (3 − √3)/6 (quintic peak acceleration), t1 = v/a1 (phase-form peak speed).
    std::vector<double> times;
    constexpr int kSamples = 48;
    for (int k = 0; k <= kSamples; ++k) times.push_back(T * k / kSamples);
    times.push_back(0.5 * T);
    times.push_back(T * (3 - std::sqrt(3.0)) / 6);
    if (!isPolynomialLaw(law)) times.push_back(expectedPeakSpeed(law, D, l.k_v, l.k_a, kd) / l.k_a);
    double peak_v = 0, peak_a_ratio = 0;
    double lo = std::min(q_i, q_f), hi = std::max(q_i, q_f);
    for (double t : times) {
      p.evaluate(t, q, qd, qdd);
      const double amax = accelLimit(law, l, D, qdd);
      TALLY(limits, std::abs(qd) <= l.k_v * (1 + kLimitTol), describe(law, q_i, D, l, t) + " qd=" + std::to_string(qd));
      TALLY(limits, std::abs(qdd) <= amax * (1 + kLimitTol), describe(law, q_i, D, l, t) + " qdd=" + std::to_string(qdd));
      TALLY(limits, q >= lo - kExactTol * qscale && q <= hi + kExactTol * qscale, describe(law, q_i, D, l, t) + " overshoot");
      TALLY(limits, qd * D >= 0, describe(law, q_i, D, l, t) + " moves backwards");
      peak_v = std::max(peak_v, std::abs(qd));
      peak_a_ratio = std::max(peak_a_ratio, std::abs(qdd) / amax);
    }
    const bool touches_v = std::abs(peak_v - l.k_v) <= kLimitTol * l.k_v;
    const bool touches_a = std::abs(peak_a_ratio - 1) <= kLimitTol;
    TALLY(minimal, touches_v || touches_a, describe(law, q_i, D, l) + " peak v/k_v=" + std::to_string(peak_v / l.k_v) +
                                              " peak a/k_a=" + std::to_string(peak_a_ratio));

    // qd and qdd are the derivatives of q: central differences away from the switch times.
    const double h = 1e-5 * T;
    for (int k = 0; k < 4; ++k) {
      const double t = f.uniform(2 * h, T - 2 * h);
      double qp, qm, vp, vm, a;
      p.evaluate(t + h, qp, vp, a);
      p.evaluate(t - h, qm, vm, a);
      p.evaluate(t, q, qd, qdd);
      const double amax = std::max(l.k_a, kd);
      TALLY(derivative, std::abs((qp - qm) / (2 * h) - qd) <= 1e-6 * l.k_v + h * amax + 1e-9 * qscale / h,
                       describe(law, q_i, D, l, t) + " dq/dt");
      bool near_switch = std::abs(t - 0.5 * T) < 2 * h;  // bang-bang
      if (!isPolynomialLaw(law)) {
        const double v = expectedPeakSpeed(law, D, l.k_v, l.k_a, kd);
        near_switch = std::abs(t - v / l.k_a) < 2 * h || std::abs(t - (T - v / kd)) < 2 * h;
      }
      if (!near_switch)
        TALLY(derivative, std::abs((vp - vm) / (2 * h) - qdd) <= 1e-6 * amax + 1e-9 * l.k_v / h,
                         describe(law, q_i, D, l, t) + " dqd/dt");
    }
  }
  std::ostringstream name;
  name << toString(law);
  duration.expectClean((name.str() + " duration").c_str());
  ends.expectClean((name.str() + " endpoints").c_str());
  limits.expectClean((name.str() + " limits").c_str());
  minimal.expectClean((name.str() + " minimality").c_str());
  derivative.expectClean((name.str() + " derivatives").c_str());
  EXPECT_GE(duration.checks, 2L * profiles);
}

constexpr int kProfilesPerLaw = 20000;  // 6 laws: 120 000 profiles

TEST(TimeLawFuzz, Linear) { fuzzLaw(TimeLaw::Linear, 101, kProfilesPerLaw); }
TEST(TimeLawFuzz, Cubic) { fuzzLaw(TimeLaw::Cubic, 102, kProfilesPerLaw); }
TEST(TimeLawFuzz, Quintic) { fuzzLaw(TimeLaw::Quintic, 103, kProfilesPerLaw); }
TEST(TimeLawFuzz, BangBang) { fuzzLaw(TimeLaw::BangBang, 104, kProfilesPerLaw); }
TEST(TimeLawFuzz, Trapezoid) { fuzzLaw(TimeLaw::Trapezoid, 105, kProfilesPerLaw); }
TEST(TimeLawFuzz, Actuator) { fuzzLaw(TimeLaw::Actuator, 106, kProfilesPerLaw); }

// Hand-worked cases: table 3.3 at a glance and the two/three-phase switch of appendix D.
TEST(TimeLaw, WorkedExamples) {
  const KinematicLimits l{1.0, 2.0, 0.5};
  EXPECT_DOUBLE_EQ(minimumDuration(TimeLaw::Linear, 3.0, l), 3.0);
  EXPECT_DOUBLE_EQ(minimumDuration(TimeLaw::Cubic, 3.0, l), 4.5);         // 3D/(2k_v) > sqrt(9)
  EXPECT_DOUBLE_EQ(minimumDuration(TimeLaw::BangBang, 0.125, l), 0.5);    // 2 sqrt(D/k_a)
  EXPECT_DOUBLE_EQ(minimumDuration(TimeLaw::Trapezoid, 3.0, l), 3.5);     // k_v/k_a + D/k_v
  EXPECT_DOUBLE_EQ(minimumDuration(TimeLaw::Trapezoid, -0.125, l), 0.5);  // below k_v²/k_a
  // Actuator, a1 = 2, a2 = 0.5: two phases up to |D| = V²(1/a1 + 1/a2)/2 = 1.25.
  // D = 0.8: v_p = sqrt(2·0.8·2·0.5/2.5) = 0.8, t1 = 0.4, T = 0.4 + 1.6 = 2.
  const JointProfile two = JointProfile::minimumTime(TimeLaw::Actuator, 1.0, 1.8, l);
  EXPECT_NEAR(two.duration(), 2.0, 1e-15);
  EXPECT_NEAR(two.accelerationEnd(), 0.4, 1e-15);
  EXPECT_NEAR(two.brakingStart(), 0.4, 1e-15);
  EXPECT_NEAR(two.velocity(0.4), 0.8, 1e-15);
  EXPECT_NEAR(two.acceleration(1.0), -0.5, 1e-15);
  // D = −3: t1 = 0.5, braking 2 s, cruise (3 − 0.25 − 1)/1 = 1.75 s, T = 4.25.
  const JointProfile three = JointProfile::minimumTime(TimeLaw::Actuator, 0.0, -3.0, l);
  EXPECT_NEAR(three.duration(), 4.25, 1e-14);
  EXPECT_NEAR(three.brakingStart(), 2.25, 1e-14);
  EXPECT_NEAR(three.velocity(1.0), -1.0, 1e-15);
  EXPECT_NEAR(three.acceleration(0.1), -2.0, 1e-15);
  EXPECT_NEAR(three.acceleration(3.0), 0.5, 1e-15);
  EXPECT_NEAR(three.position(0.5), -0.25, 1e-15);
}

// Stretched to T >= T_min: same law, endpoints, limits; phase laws keep full acceleration and
// cruise at the root of |D| = v T − c v².
TEST(TimeLaw, StretchedProfiles) {
  Fuzz f(7);
  Tally t;
  for (int i = 0; i < 20000; ++i) {
    const TimeLaw law = allTimeLaws()[static_cast<std::size_t>(f.integer(0, 5))];
    const double q_i = f.uniform(-3, 3), q_f = q_i + f.displacement(), D = q_f - q_i;
    if (D == 0) continue;
    const KinematicLimits l = f.limits();
    const double kd = law == TimeLaw::Actuator ? l.k_d : l.k_a;
    const double T = minimumDuration(law, D, l) * f.uniform(1.0, 4.0);
    const JointProfile p = JointProfile::withDuration(law, q_i, q_f, l, T);
    const std::string what = describe(law, q_i, D, l) + " T=" + std::to_string(T);
    TALLY(t, p.duration() == T, what + " duration");
    TALLY(t, std::abs(p.position(T) - q_f) <= kExactTol * std::max(std::abs(q_f), std::abs(q_i)), what + " end");
    for (int k = 0; k <= 32; ++k) {
      double q, qd, qdd;
      p.evaluate(T * k / 32, q, qd, qdd);
      TALLY(t, std::abs(qd) <= l.k_v * (1 + kLimitTol), what + " speed");
      TALLY(t, std::abs(qdd) <= accelLimit(law, l, D, qdd) * (1 + kLimitTol), what + " accel");
    }
    if (!isPolynomialLaw(law)) {
      const double c = 0.5 * (1 / l.k_a + 1 / kd), v = p.cruiseSpeed();
      TALLY(t, std::abs(v * T - c * v * v - std::abs(D)) <= 1e-10 * std::abs(D), what + " cruise speed");
      TALLY(t, std::abs(p.acceleration(0.0)) == l.k_a, what + " full acceleration");
    } else {  // λ-scaling: the shape at λ = 0.3 is the minimum-time one's
      const JointProfile m = JointProfile::minimumTime(law, q_i, q_f, l);
      TALLY(t, std::abs(p.position(0.3 * T) - m.position(0.3 * m.duration())) <= 1e-12 * (std::abs(q_i) + std::abs(D)),
              what + " shape");
    }
  }
  t.expectClean("stretch");
}

// ---- synchronisation ---------------------------------------------------------------------

struct RandomSegment {
  VecX q_i, q_f;
  std::vector<KinematicLimits> limits;
};

RandomSegment randomSegment(Fuzz& f, int n) {
  RandomSegment s{VecX(n), VecX(n), {}};
  for (int j = 0; j < n; ++j) {
    s.q_i[j] = f.uniform(-3, 3);
    s.q_f[j] = s.q_i[j] + f.displacement();
    s.limits.push_back(f.limits());
  }
  return s;
}

void checkSegmentWithinLimits(const Trajectory& tr, const RandomSegment& s, TimeLaw law, Tally& t,
                              const std::string& what) {
  const int n = tr.dof();
  VecX q(n), qd(n), qdd(n);
  const double T = tr.duration();
  for (int k = 0; k <= 64; ++k) {
    tr.evaluate(T * k / 64, q, qd, qdd);
    for (int j = 0; j < n; ++j) {
      const KinematicLimits& l = s.limits[static_cast<std::size_t>(j)];
      const double D = s.q_f[j] - s.q_i[j];
      TALLY(t, std::abs(qd[j]) <= l.k_v * (1 + kLimitTol), what + " speed joint " + std::to_string(j));
      TALLY(t, std::abs(qdd[j]) <= accelLimit(law, l, D, qdd[j]) * (1 + kLimitTol), what + " accel joint " + std::to_string(j));
    }
  }
  tr.evaluate(0, q, qd, qdd);
  TALLY(t, (q - s.q_i).lpNorm<Eigen::Infinity>() == 0, what + " start");
  tr.evaluate(T, q, qd, qdd);
  TALLY(t, (q - s.q_f).lpNorm<Eigen::Infinity>() == 0, what + " end");
  if (law != TimeLaw::Linear) TALLY(t, qd.lpNorm<Eigen::Infinity>() == 0, what + " rest at end");
}

// Straight (default): q(t) = q_i + s(t) D. T is the unit law's minimum under the normalised
// limits; for the polynomial laws this is max_j T_min,j.
TEST(Synchronisation, StraightScaledCopies) {
  Fuzz f(11);
  Tally t;
  for (int i = 0; i < 6000; ++i) {
    const TimeLaw law = allTimeLaws()[static_cast<std::size_t>(i % 6)];
    const int n = f.integer(1, 7);
    const RandomSegment s = randomSegment(f, n);
    const Trajectory tr = pointToPoint(s.q_i, s.q_f, s.limits, law, SyncMode::Straight);
    const std::string what = std::string(toString(law)) + " case " + std::to_string(i);
    double slowest = 0, kv = INFINITY, ka = INFINITY, kd = INFINITY;
    for (int j = 0; j < n; ++j) {
      const KinematicLimits& l = s.limits[static_cast<std::size_t>(j)];
      const double D = s.q_f[j] - s.q_i[j];
      slowest = std::max(slowest, expectedMinimum(law, D, l.k_v, l.k_a, law == TimeLaw::Actuator ? l.k_d : l.k_a));
      if (D == 0) continue;
      kv = std::min(kv, l.k_v / std::abs(D));
      ka = std::min(ka, l.k_a / std::abs(D));
      kd = std::min(kd, (law == TimeLaw::Actuator ? l.k_d : l.k_a) / std::abs(D));
    }
    const double T = tr.duration();
    const double expected = std::isfinite(kv) ? expectedMinimum(law, 1.0, kv, ka, kd) : 0.0;
    TALLY(t, std::abs(T - expected) <= kExactTol * expected, what + " duration");
    TALLY(t, T >= slowest * (1 - kExactTol), what + " faster than the slowest joint");
    if (isPolynomialLaw(law)) TALLY(t, std::abs(T - slowest) <= kExactTol * slowest, what + " slowest sets T");
    checkSegmentWithinLimits(tr, s, law, t, what);
    // Straight: the same fraction s(t) of D for every moving joint.
    for (int k = 1; k < 8; ++k) {
      const VecX q = tr.position(T * k / 8);
      double frac = -1;
      for (int j = 0; j < n; ++j) {
        const double D = s.q_f[j] - s.q_i[j];
        if (std::abs(D) < 1e-3) continue;
        const double fj = (q[j] - s.q_i[j]) / D;
        if (frac < 0) frac = fj;
        TALLY(t, std::abs(fj - frac) <= 1e-9, what + " not straight");
      }
    }
  }
  t.expectClean("straight synchronisation");
}

// When every joint's own phase times agree (limits proportional to |D_j|), the straight rule
// gives exactly the slowest joint's minimum; a counter-example shows it can be longer.
TEST(Synchronisation, StraightTrapezoidSlowestJoint) {
  Fuzz f(12);
  for (int i = 0; i < 1000; ++i) {
    const int n = f.integer(2, 7);
    const double kv = f.logUniform(0.1, 5), ka = f.logUniform(0.1, 50);
    RandomSegment s{VecX::Zero(n), VecX(n), {}};
    for (int j = 0; j < n; ++j) {
      const double D = (f.integer(0, 1) ? 1 : -1) * f.logUniform(1e-3, 20), slack = j == 0 ? 1.0 : f.uniform(1.0, 3.0);
      s.q_f[j] = D;
      s.limits.push_back({kv * std::abs(D) * slack, ka * std::abs(D) * slack, 0});
    }
    const double T = synchronisedDuration(TimeLaw::Trapezoid, s.q_f, s.limits);
    const double T0 = minimumDuration(TimeLaw::Trapezoid, s.q_f[0], s.limits[0]);
    ASSERT_NEAR(T, T0, 1e-12 * T0) << "case " << i;
  }
  // Joint 1 cruises almost all the way (τ = 0.01 s), joint 2 is acceleration-bound: a common
  // τ must satisfy both, T = 10.5 + 25/10.5 s > max(10.51, 10) s.
  const VecX D = (VecX(2) << 10.5, 10.0).finished();
  const std::vector<KinematicLimits> lim{{1.0, 100.0, 0}, {100.0, 0.4, 0}};
  EXPECT_NEAR(minimumDuration(TimeLaw::Trapezoid, D[0], lim[0]), 10.51, 1e-12);
  EXPECT_NEAR(minimumDuration(TimeLaw::Trapezoid, D[1], lim[1]), 10.0, 1e-12);
  EXPECT_NEAR(synchronisedDuration(TimeLaw::Trapezoid, D, lim, SyncMode::Straight), 10.5 + 25 / 10.5, 1e-12);
  EXPECT_NEAR(synchronisedDuration(TimeLaw::Trapezoid, D, lim, SyncMode::Independent), 10.51, 1e-12);
}

// Independent: T = max_j T_min,j, the slowest joint at its minimum (touches a limit).
TEST(Synchronisation, IndependentSlowestAtMinimum) {
  Fuzz f(13);
  Tally t;
  for (int i = 0; i < 6000; ++i) {
    const TimeLaw law = allTimeLaws()[static_cast<std::size_t>(i % 6)];
    const int n = f.integer(1, 7);
    const RandomSegment s = randomSegment(f, n);
    const Trajectory tr = pointToPoint(s.q_i, s.q_f, s.limits, law, SyncMode::Independent);
    const std::string what = std::string(toString(law)) + " case " + std::to_string(i);
    double slowest = 0;
    int js = 0;
    for (int j = 0; j < n; ++j) {
      const KinematicLimits& l = s.limits[static_cast<std::size_t>(j)];
      const double Tj = expectedMinimum(law, s.q_f[j] - s.q_i[j], l.k_v, l.k_a, law == TimeLaw::Actuator ? l.k_d : l.k_a);
      if (Tj > slowest) slowest = Tj, js = j;
    }
    TALLY(t, std::abs(tr.duration() - slowest) <= kExactTol * slowest, what + " duration");
    checkSegmentWithinLimits(tr, s, law, t, what);
    if (slowest == 0) continue;
    // The slowest joint's profile is its minimum-time one.
    const KinematicLimits& l = s.limits[static_cast<std::size_t>(js)];
    const JointProfile m = JointProfile::minimumTime(law, s.q_i[js], s.q_f[js], l);
    for (int k = 0; k <= 16; ++k) {
      const double tk = slowest * k / 16;
      TALLY(t, std::abs(tr.velocity(tk)[js] - m.velocity(tk)) <= 1e-9 * l.k_v, what + " slowest joint not minimal");
    }
  }
  t.expectClean("independent synchronisation");
}

// ---- multi-segment paths -------------------------------------------------------------------

std::vector<VecX> randomPath(Fuzz& f, int n, int waypoints) {
  std::vector<VecX> w(static_cast<std::size_t>(waypoints), VecX(n));
  for (int j = 0; j < n; ++j) w[0][j] = f.uniform(-3, 3);
  for (int k = 1; k < waypoints; ++k) {
    for (int j = 0; j < n; ++j) w[static_cast<std::size_t>(k)][j] = w[static_cast<std::size_t>(k - 1)][j] + f.displacement();
    if (f.integer(0, 15) == 0) w[static_cast<std::size_t>(k)] = w[static_cast<std::size_t>(k - 1)];  // repeated waypoint
  }
  return w;
}

TEST(MultiSegment, PointToPointStopsAtEveryWaypoint) {
  Fuzz f(21);
  Tally t;
  for (int i = 0; i < 2000; ++i) {
    TimingRequest r;
    r.law = allTimeLaws()[static_cast<std::size_t>(1 + i % 5)];  // rest-to-rest laws
    const int n = f.integer(1, 7);
    for (int j = 0; j < n; ++j) r.limits.push_back(f.limits());
    r.waypoints = randomPath(f, n, f.integer(2, 8));
    const Trajectory tr = parameterize(r);
    const std::string what = std::string(toString(r.law)) + " case " + std::to_string(i);
    double total = 0;
    for (std::size_t k = 0; k + 1 < r.waypoints.size(); ++k)
      total += synchronisedDuration(r.law, r.waypoints[k + 1] - r.waypoints[k], r.limits);
    TALLY(t, std::abs(tr.duration() - total) <= 1e-12 * total, what + " duration");
    TALLY(t, tr.waypointCount() == static_cast<int>(r.waypoints.size()), what + " waypoint count");
    VecX q(n), qd(n), qdd(n);
    for (int k = 0; k < tr.waypointCount(); ++k) {
      tr.evaluate(tr.waypointTime(k), q, qd, qdd);
      const VecX& w = r.waypoints[static_cast<std::size_t>(k)];
      TALLY(t, (q - w).lpNorm<Eigen::Infinity>() <= 1e-12 * (1 + w.lpNorm<Eigen::Infinity>()), what + " misses waypoint");
      TALLY(t, qd.lpNorm<Eigen::Infinity>() <= 1e-12, what + " does not stop");
    }
    const double T = tr.duration();
    for (int k = 0; k <= 200; ++k) {
      tr.evaluate(T * k / 200, q, qd, qdd);
      for (int j = 0; j < n; ++j) {
        TALLY(t, std::abs(qd[j]) <= r.limits[static_cast<std::size_t>(j)].k_v * (1 + kLimitTol), what + " speed");
        const KinematicLimits& l = r.limits[static_cast<std::size_t>(j)];
        const double amax = r.law == TimeLaw::Actuator ? std::max(l.k_a, l.brake()) : l.k_a;
        TALLY(t, std::abs(qdd[j]) <= amax * (1 + kLimitTol), what + " accel");
      }
    }
  }
  t.expectClean("point to point");
}

void checkBlend(const TimingRequest& r, const Trajectory& tr, Tally& t, const std::string& what) {
  const int n = tr.dof();
  VecX q(n), qd(n), qdd(n), q2(n), qd2(n), qdd2(n);
  std::vector<double> amax(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const KinematicLimits& l = r.limits[static_cast<std::size_t>(j)];
    amax[static_cast<std::size_t>(j)] = r.law == TimeLaw::Actuator ? std::min(l.k_a, l.brake()) : l.k_a;
  }
  const double T = tr.duration();
  tr.evaluate(0, q, qd, qdd);
  TALLY(t, q == r.waypoints.front(), what + " start");
  TALLY(t, qd.lpNorm<Eigen::Infinity>() == 0, what + " not at rest at start");
  tr.evaluate(T, q, qd, qdd);
  TALLY(t, q == r.waypoints.back(), what + " end");
  TALLY(t, qd.lpNorm<Eigen::Infinity>() == 0, what + " not at rest at end");
  // Limits on a dense sample.
  for (int k = 0; k <= 400; ++k) {
    tr.evaluate(T * k / 400, q, qd, qdd);
    for (int j = 0; j < n; ++j) {
      TALLY(t, std::abs(qd[j]) <= r.limits[static_cast<std::size_t>(j)].k_v * (1 + kLimitTol), what + " speed");
      TALLY(t, std::abs(qdd[j]) <= amax[static_cast<std::size_t>(j)] * (1 + kLimitTol), what + " accel");
    }
  }
  // Velocity (and position) continuous at every piece boundary.
  for (int p = 1; p < tr.pieceCount(); ++p) {
    const double tb = tr.pieceStart(p), eps = 1e-9 * std::max(1.0, T);
    tr.evaluate(tb - eps, q, qd, qdd);
    tr.evaluate(tb + eps, q2, qd2, qdd2);
    for (int j = 0; j < n; ++j) {
      const double vscale = r.limits[static_cast<std::size_t>(j)].k_v;
      TALLY(t, std::abs(qd2[j] - qd[j]) <= 2 * eps * amax[static_cast<std::size_t>(j)] * (1 + 1e-6) + 1e-12 * vscale,
              what + " velocity jump at piece " + std::to_string(p));
      TALLY(t, std::abs(q2[j] - q[j]) <= 2 * eps * vscale * (1 + 1e-6) + 1e-12 * (1 + std::abs(q[j])),
              what + " position jump at piece " + std::to_string(p));
    }
  }
  // Passes each via point at its stated deviation, |v_k − v_{k−1}| b_k / 8 per joint.
  for (int k = 0; k < tr.waypointCount(); ++k) {
    tr.evaluate(tr.waypointTime(k), q, qd, qdd);
    const VecX& w = r.waypoints[static_cast<std::size_t>(k)];
    const VecX& dev = tr.viaDeviation(k);
    TALLY(t, (q - w - dev).lpNorm<Eigen::Infinity>() <= 1e-9 * (1 + w.lpNorm<Eigen::Infinity>()), what + " deviation");
    if (k == 0 || k + 1 == tr.waypointCount()) TALLY(t, dev.lpNorm<Eigen::Infinity>() == 0, what + " end deviation");
  }
}

TEST(MultiSegment, BlendsRandom) {
  Fuzz f(22);
  Tally t;
  for (int i = 0; i < 3000; ++i) {
    TimingRequest r;
    r.law = i % 2 ? TimeLaw::Actuator : TimeLaw::Trapezoid;
    r.path = PathMode::Blend;
    const int n = f.integer(1, 7);
    for (int j = 0; j < n; ++j) r.limits.push_back(f.limits());
    r.waypoints = randomPath(f, n, f.integer(2, 9));
    const Trajectory tr = parameterize(r);
    checkBlend(r, tr, t, std::string(toString(r.law)) + " case " + std::to_string(i));
  }
  t.expectClean("blends");
}

// Hand-worked blends: a straight line through collinear via points is one trapezoid; a
// reversal 0 → 1 → 0 turns at 1 − k_v²/(2k_a).
TEST(MultiSegment, BlendWorkedExamples) {
  TimingRequest r;
  r.path = PathMode::Blend;
  r.limits = {{1.0, 1.0, 0}};
  r.waypoints = {VecX::Constant(1, 0.0), VecX::Constant(1, 1.0), VecX::Constant(1, 2.0)};
  const Trajectory line = parameterize(r);
  EXPECT_NEAR(line.duration(), minimumDuration(TimeLaw::Trapezoid, 2.0, r.limits[0]), 1e-12);
  EXPECT_NEAR(line.position(line.waypointTime(1))[0], 1.0, 1e-12);
  EXPECT_NEAR(line.velocity(1.5)[0], 1.0, 1e-12);

  r.limits = {{1.0, 10.0, 0}};
  r.waypoints = {VecX::Constant(1, 0.0), VecX::Constant(1, 1.0), VecX::Constant(1, 0.0)};
  const Trajectory turn = parameterize(r);
  EXPECT_NEAR(turn.duration(), 2.1, 1e-12);  // 0.1 start + 2 × 1 s lines + 0.1 stop, blends centred
  EXPECT_NEAR(turn.waypointTime(1), 1.05, 1e-12);
  EXPECT_NEAR(turn.position(1.05)[0], 0.95, 1e-12);
  EXPECT_NEAR(turn.viaDeviation(1)[0], -0.05, 1e-12);
  EXPECT_NEAR(turn.velocity(1.05)[0], 0.0, 1e-12);
  EXPECT_NEAR(turn.acceleration(1.05)[0], -10.0, 1e-12);
  double peak = 0;
  for (int k = 0; k <= 2100; ++k) peak = std::max(peak, turn.position(k * 1e-3)[0]);
  EXPECT_NEAR(peak, 0.95, 1e-12);
}

// Short segments that must be slowed so that the blends fit.
TEST(MultiSegment, BlendsDenseWaypoints) {
  Fuzz f(23);
  Tally t;
  for (int i = 0; i < 300; ++i) {
    TimingRequest r;
    r.path = PathMode::Blend;
    const int n = f.integer(1, 7);
    for (int j = 0; j < n; ++j) r.limits.push_back({f.logUniform(1, 10), f.logUniform(0.1, 1), 0});
    r.waypoints.assign(static_cast<std::size_t>(f.integer(10, 40)), VecX::Zero(n));
    for (std::size_t k = 1; k < r.waypoints.size(); ++k)
      for (int j = 0; j < n; ++j) r.waypoints[k][j] = r.waypoints[k - 1][j] + f.uniform(-0.05, 0.1);
    checkBlend(r, parameterize(r), t, "dense case " + std::to_string(i));
  }
  t.expectClean("dense blends");
}

// ---- time scaling -------------------------------------------------------------------------

TEST(TimeScaling, VelocityAndAccelerationScale) {
  Fuzz f(31);
  Tally t;
  for (int i = 0; i < 500; ++i) {
    TimingRequest r;
    r.law = i % 3 == 0 ? TimeLaw::Quintic : TimeLaw::Trapezoid;
    r.path = i % 3 == 2 ? PathMode::Blend : PathMode::PointToPoint;
    const int n = f.integer(1, 7);
    for (int j = 0; j < n; ++j) r.limits.push_back(f.limits());
    r.waypoints = randomPath(f, n, f.integer(2, 5));
    const Trajectory a = parameterize(r);
    const double s = f.uniform(1.0, 5.0);
    const Trajectory b = a.timeScaled(s);
    const std::string what = "case " + std::to_string(i);
    TALLY(t, std::abs(b.duration() - s * a.duration()) <= 1e-15 * s * a.duration(), what + " duration");
    TALLY(t, b.timeScale() == s, what + " scale");
    for (int k = 0; k <= 20; ++k) {
      const double ta = a.duration() * (k + 0.5) / 21;  // off the switch times
      const double sc = std::max(1.0, a.position(ta).lpNorm<Eigen::Infinity>());
      TALLY(t, (b.position(s * ta) - a.position(ta)).lpNorm<Eigen::Infinity>() <= 1e-12 * sc, what + " q");
      TALLY(t, (b.velocity(s * ta) * s - a.velocity(ta)).lpNorm<Eigen::Infinity>() <= 1e-12 * (1 + a.velocity(ta).lpNorm<Eigen::Infinity>()), what + " qd");
      TALLY(t, (b.acceleration(s * ta) * s * s - a.acceleration(ta)).lpNorm<Eigen::Infinity>() <= 1e-12 * (1 + a.acceleration(ta).lpNorm<Eigen::Infinity>()), what + " qdd");
    }
    const Trajectory c = b.timeScaled(2.0);
    TALLY(t, std::abs(c.duration() - 2 * s * a.duration()) <= 1e-14 * c.duration(), what + " composes");
  }
  t.expectClean("time scaling");
  EXPECT_THROW(Trajectory().timeScaled(0.0), std::invalid_argument);
  EXPECT_THROW(Trajectory().timeScaled(-1.0), std::invalid_argument);
}

TEST(Trajectory, DegenerateSegments) {
  const std::vector<KinematicLimits> lim(2, {1, 1, 0, 10});  // k_j for the double-S law
  const VecX q_i = (VecX(2) << 0.5, -1).finished();
  for (TimeLaw law : allTimeLaws()) {
    const Trajectory still = pointToPoint(q_i, q_i, lim, law);
    EXPECT_EQ(still.duration(), 0.0) << toString(law);
    EXPECT_EQ(still.position(0.0), q_i);
    EXPECT_EQ(still.position(1.0), q_i);
    EXPECT_EQ(still.velocity(0.0).lpNorm<Eigen::Infinity>(), 0.0);
    // Displacements so small that k/|D| overflows.
    const VecX q_f = (VecX(2) << 1e-310, 0).finished();
    const Trajectory tiny = pointToPoint(VecX::Zero(2), q_f, lim, law);
    EXPECT_EQ(tiny.position(tiny.duration()), q_f) << toString(law);
    EXPECT_EQ(tiny.position(-1.0), VecX::Zero(2)) << toString(law);
  }
  TimingRequest r;
  r.path = PathMode::Blend;
  r.limits = lim;
  r.waypoints = {q_i, q_i, q_i};
  const Trajectory still = parameterize(r);
  EXPECT_EQ(still.duration(), 0.0);
  EXPECT_EQ(still.position(0.3), q_i);
}

TEST(Trajectory, EvaluateChecksSizes) {
  const Trajectory tr = pointToPoint(VecX::Zero(3), VecX::Ones(3), std::vector<KinematicLimits>(3, {1, 1, 0}));
  VecX q(3), qd(3), qdd(2);
  EXPECT_THROW(tr.evaluate(0.1, q, qd, qdd), std::invalid_argument);
  qdd.resize(3);
  EXPECT_NO_THROW(tr.evaluate(0.1, q, qd, qdd));
  // Eigen blocks work too (for example one robot's columns of a compound state).
  Eigen::MatrixXd buf(3, 3);
  tr.evaluate(0.1, buf.col(0), buf.col(1), buf.col(2));
  EXPECT_EQ(buf.col(0), q);
}

}  // namespace
