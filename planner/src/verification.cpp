// Trajectory verification and retiming (verification.hpp).
#include "coplan/planner/verification.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "coplan/dynamics/newton_euler.hpp"

namespace coplan::planner {

const char* toString(Verdict v) {
  switch (v) {
    case Verdict::Verified: return "verified";
    case Verdict::PositionLimit: return "position-limit";
    case Verdict::VelocityLimit: return "velocity-limit";
    case Verdict::AccelerationLimit: return "acceleration-limit";
    case Verdict::TorqueLimit: return "torque-limit";
    case Verdict::Collision: return "collision";
    case Verdict::InconsistentDerivatives: return "inconsistent-derivatives";
    case Verdict::NotAtRest: return "not-at-rest";
    case Verdict::JerkLimit: return "jerk-limit";
  }
  return "?";
}

const char* toString(RetimeStatus s) {
  switch (s) {
    case RetimeStatus::NotNeeded: return "not-needed";
    case RetimeStatus::Retimed: return "retimed";
    case RetimeStatus::Infeasible: return "infeasible";
    case RetimeStatus::NotRetimable: return "not-retimable";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
struct NewtonEulerDynamics::Impl {
  std::vector<RobotModel> robots;
  std::vector<dynamics::Workspace> ws;
  Vec3 g;
};

NewtonEulerDynamics::NewtonEulerDynamics(std::vector<RobotModel> robots, const Vec3& g_world)
    : impl_(std::make_unique<Impl>()) {
  impl_->robots = std::move(robots);
  for (const RobotModel& r : impl_->robots) impl_->ws.emplace_back(r);
  impl_->g = g_world;
}

namespace {
std::vector<RobotModel> robotsWithPayloads(const CollisionModel& model, const std::vector<std::optional<Payload>>& p) {
  if (!p.empty() && static_cast<int>(p.size()) != model.robotCount())
    throw std::invalid_argument("NewtonEulerDynamics: expected " + std::to_string(model.robotCount()) +
                                " payload entries (one per robot), got " + std::to_string(p.size()));
  std::vector<RobotModel> robots;
  for (int i = 0; i < model.robotCount(); ++i) {
    const auto& pl = p.empty() ? std::optional<Payload>() : p[static_cast<std::size_t>(i)];
    robots.push_back(pl ? dynamics::withPayload(model.robot(i), pl->mass, pl->com_tool, pl->inertia_com_tool)
                        : model.robot(i));
  }
  return robots;
}
}  // namespace

NewtonEulerDynamics::NewtonEulerDynamics(const CollisionModel& model, const std::vector<std::optional<Payload>>& payloads,
                                         const Vec3& g_world)
    : NewtonEulerDynamics(robotsWithPayloads(model, payloads), g_world) {}

NewtonEulerDynamics::~NewtonEulerDynamics() = default;
int NewtonEulerDynamics::robotCount() const { return static_cast<int>(impl_->robots.size()); }
const RobotModel& NewtonEulerDynamics::robot(int i) const { return impl_->robots.at(static_cast<std::size_t>(i)); }

void NewtonEulerDynamics::compute(int robot, const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& qd,
                                  const Eigen::Ref<const VecX>& qdd, Eigen::Ref<VecX> tau) {
  const auto i = static_cast<std::size_t>(robot);
  tau = dynamics::rnea(impl_->robots[i], impl_->ws[i], q, qd, qdd, impl_->g);
}

bool NewtonEulerDynamics::computeBatch(int robot, const Eigen::Ref<const MatX>& Q, const Eigen::Ref<const MatX>& Qd,
                                       const Eigen::Ref<const MatX>& Qdd, Eigen::Ref<MatX> Tau) {
  const auto i = static_cast<std::size_t>(robot);
  dynamics::rneaBatch(impl_->robots[i], impl_->ws[i], Q, Qd, Qdd, Tau, impl_->g);
  return true;
}

// ---------------------------------------------------------------------------------------------
void VerifyOptions::validate() const {
  auto positive = [](double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("VerifyOptions: ") + what + " must be positive and finite");
  };
  auto rate = [](double v, const char* what) {
    if (!(v >= kMinSampleRate && v <= kMaxSampleRate)) {
      std::ostringstream m;
      m << "VerifyOptions: " << what << " must be within [" << kMinSampleRate << ", " << kMaxSampleRate
        << "] Hz, got " << v;
      throw std::invalid_argument(m.str());
    }
  };
  rate(sample_rate, "sample_rate");
  rate(min_check_rate, "min_check_rate");
  positive(clearance, "clearance");
  if (!(position_resolution >= 0.0) || !std::isfinite(position_resolution))
    throw std::invalid_argument("VerifyOptions: position_resolution must be finite and >= 0");
  for (const double t : check_times)
    if (!std::isfinite(t)) throw std::invalid_argument("VerifyOptions: check_times must be finite");
  for (const double t : boundary_times)
    if (!std::isfinite(t)) throw std::invalid_argument("VerifyOptions: boundary_times must be finite");
  if (!(clearance_period >= 0.0)) throw std::invalid_argument("VerifyOptions: clearance_period must be >= 0");
  if (!(beta >= 0.0 && beta <= 1.0)) throw std::invalid_argument("VerifyOptions: beta must be in [0, 1]");
  if (!(tolerance >= 0.0)) throw std::invalid_argument("VerifyOptions: tolerance must be >= 0");
}

double VerificationReport::peakTorqueRatio() const {
  double m = 0.0;
  for (const auto& p : torque) m = std::max(m, p.ratio);
  return m;
}
double VerificationReport::peakVelocityRatio() const {
  double m = 0.0;
  for (const auto& p : velocity) m = std::max(m, p.ratio);
  return m;
}
double VerificationReport::peakAccelerationRatio() const {
  double m = 0.0;
  for (const auto& p : acceleration) m = std::max(m, p.ratio);
  return m;
}
double VerificationReport::peakJerkRatio() const {
  double m = 0.0;
  for (const auto& p : jerk) m = std::max(m, p.ratio);
  return m;
}

namespace {

struct JointInfo {
  std::string name;
  JointLimits limits;
};

std::vector<JointInfo> stackedJoints(const CollisionModel& model) {
  std::vector<JointInfo> j;
  for (int i = 0; i < model.robotCount(); ++i)
    for (const Joint& joint : model.robot(i).joints) j.push_back({model.robotName(i) + "/" + joint.name, joint.limits});
  return j;
}

std::string pairName(const CollisionModel& model, const CollisionResult& r) {
  if (r.pairs.empty()) return "collision";
  return model.elementName(r.pairs[0].a) + " - " + model.elementName(r.pairs[0].b);
}

void computeTorques(const CollisionModel& model, InverseDynamics& dyn, const VecX& q, const VecX& qd, const VecX& qdd,
                    VecX& tau) {
  for (int i = 0; i < model.robotCount(); ++i) {
    const int off = model.robotOffset(i), n = model.robot(i).dof();
    dyn.compute(i, q.segment(off, n), qd.segment(off, n), qdd.segment(off, n), tau.segment(off, n));
  }
}

}  // namespace

namespace {

// Whether x / y > r may hold (y > 0, r >= 0): a multiplication with a margin far above its
// rounding, so that the division, and the exact comparison after it, run only on the few states
// that can set a new peak or break a limit. Peaks and verdicts stay those of the plain quotient.
inline bool mayExceed(double x, double y, double r) { return x >= r * y * (1.0 - 1e-12); }

// Acceleration bound of a joint: speeding up within a_max, braking within d_max (actuator law).
double accelerationBound(const JointLimits& l) { return std::max(l.a_max, l.d_max); }

void addViolation(VerificationReport& rep, Violation v, bool win_ties) {
  ++rep.counts[static_cast<std::size_t>(v.kind)];
  ++rep.violation_count;
  if (!rep.first_violation || v.time < rep.first_violation->time || (win_ties && v.time <= rep.first_violation->time))
    rep.first_violation = std::move(v);
  rep.verdict = rep.first_violation->kind;
}

// Joint j across a piece boundary at tb (q: the state there): a change of q̇ by dv beyond
// dv_allow is a velocity jump (an AccelerationLimit violation of infinite value); with a jerk
// limit, a change of q̈ by da beyond da_allow (when `accel` is set) an acceleration step, counted
// and with check_jerk a JerkLimit violation of infinite value.
void boundaryStep(VerificationReport& rep, const JointInfo& ji, int j, double tb, const VecX& q, double dv,
                  double dv_allow, double da, double da_allow, bool accel, bool check_jerk) {
  const JointLimits& l = ji.limits;
  if (dv > dv_allow) {
    ++rep.velocity_jumps;
    addViolation(rep,
                 Violation{Verdict::AccelerationLimit, j, ji.name, tb, q, std::numeric_limits<double>::infinity(),
                           accelerationBound(l)},
                 true);
  }
  if (l.j_max > 0.0 && accel && da > da_allow) {
    ++rep.acceleration_jumps;
    if (check_jerk)
      addViolation(rep,
                   Violation{Verdict::JerkLimit, j, ji.name, tb, q, std::numeric_limits<double>::infinity(), l.j_max},
                   true);
  }
}

// S = max over robots of sum_j R_j A_j (R_j the lever arm): between two states h apart, a
// motion with |q̈_j| <= A_j stays within A_j h²/8 of the joint-space chord on every joint, so
// no point of a robot (or of what it carries) is farther than S h²/8 from where the chord puts it.
double chordConstant(const CollisionModel& model) {
  const VecX& R = model.leverArms();
  double S = 0.0;
  for (int i = 0; i < model.robotCount(); ++i) {
    double s = 0.0;
    for (int j = 0; j < model.robot(i).dof(); ++j)
      s += R[model.robotOffset(i) + j] * accelerationBound(model.robot(i).joints[static_cast<std::size_t>(j)].limits);
    S = std::max(S, s);
  }
  return S;
}

struct CheckGrid {
  double rate = 0.0;    // Hz, checked states at t = k / rate
  long m = 1;           // checked intervals per output interval
  long intervals = 1;   // checked intervals on [0, T]
  long outputs = 2;     // kept samples: every m-th checked state and the end
};

CheckGrid checkGrid(double duration, const VerifyOptions& opt, double S) {
  double needed = opt.min_check_rate;
  // The chord deviation S h²/8 at most clearance/10.
  if (opt.check_collision && S > 0.0) needed = std::max(needed, std::sqrt(S / (0.8 * opt.clearance)));
  CheckGrid g;
  const double m = std::ceil(needed / opt.sample_rate - 1e-9);  // >= 0, finite (validated rates)
  if (!(m <= kMaxCheckedStates)) throw std::invalid_argument("verify: the check rate needed is out of range");
  g.m = std::max(1L, static_cast<long>(m));
  g.rate = opt.sample_rate * static_cast<double>(g.m);
  const double x = std::ceil(duration * g.rate - 1e-9);  // compared as a double before any conversion
  if (!(x <= kMaxCheckedStates)) {
    std::ostringstream msg;
    msg << "verify: " << duration << " s checked at " << g.rate << " Hz is " << x
        << " states, more than the maximum of " << kMaxCheckedStates << " (lower the sample rate or split the trajectory)";
    throw std::invalid_argument(msg.str());
  }
  g.intervals = std::max(1L, static_cast<long>(x));
  g.outputs = (g.intervals - 1) / g.m + 2;
  if (static_cast<double>(g.outputs) > kMaxOutputSamples) {
    std::ostringstream msg;
    msg << "verify: " << duration << " s at " << opt.sample_rate << " Hz is " << g.outputs
        << " output samples, more than the maximum of " << kMaxOutputSamples << " (lower the sample rate)";
    throw std::invalid_argument(msg.str());
  }
  return g;
}

}  // namespace

VerificationReport verify(const CollisionModel& model, InverseDynamics* dynamics, const TrajectorySampler& sampler,
                          double duration, const VerifyOptions& opt) {
  opt.validate();
  if (!(duration >= 0.0) || !std::isfinite(duration))
    throw std::invalid_argument("verify: duration must be finite and >= 0");
  if (opt.check_torque) {
    if (!dynamics) throw std::invalid_argument("verify: torque check needs an InverseDynamics");
    if (dynamics->robotCount() != model.robotCount())
      throw std::invalid_argument("verify: inverse dynamics has " + std::to_string(dynamics->robotCount()) +
                                  " robots, expected " + std::to_string(model.robotCount()));
  }
  const auto t_start = std::chrono::steady_clock::now();
  const int n = model.dof();
  const std::vector<JointInfo> joints = stackedJoints(model);
  VerificationReport rep;
  rep.torque.assign(static_cast<std::size_t>(n), {});
  rep.velocity.assign(static_cast<std::size_t>(n), {});
  rep.acceleration.assign(static_cast<std::size_t>(n), {});
  rep.criteria.beta = opt.beta;
  bool any_jerk_limit = false;
  for (const JointInfo& ji : joints) any_jerk_limit = any_jerk_limit || ji.limits.j_max > 0.0;
  if (any_jerk_limit) rep.jerk.assign(static_cast<std::size_t>(n), {});
  rep.jerk_checked = any_jerk_limit && opt.check_jerk;

  const double S = chordConstant(model);
  const CheckGrid grid = checkGrid(duration, opt, S);
  const double hc = 1.0 / grid.rate;
  rep.check_rate = grid.rate;
  rep.sample_count = static_cast<int>(grid.outputs);
  const long count = grid.outputs;
  if (opt.keep_samples) {
    rep.samples.t.resize(static_cast<std::size_t>(count));
    rep.samples.q.resize(n, count);
    rep.samples.qd.resize(n, count);
    rep.samples.qdd.resize(n, count);
    rep.samples.tau.setZero(n, count);
  }
  // Extra checked times strictly inside (0, T), sorted.
  std::vector<double> extra;
  for (const double t : opt.check_times)
    if (t > 0.0 && t < duration) extra.push_back(t);
  std::sort(extra.begin(), extra.end());

  VecX q(n), qd(n), qdd(n), tau = VecX::Zero(n), q_prev(n), qd_prev(n), qdd_prev(n);
  CollisionWorkspace cws(model);
  CollisionResult cres;
  cres.pairs.reserve(4);
  CollisionRequest state_req = opt.collision;
  state_req.stop_at_first = true;
  state_req.distance = false;
  CollisionRequest dist_req = opt.collision;
  dist_req.distance = true;
  dist_req.stop_at_first = false;
  if (dist_req.level == CheckLevel::Spheres || dist_req.level == CheckLevel::Broadphase)
    dist_req.level = CheckLevel::Cascade;
  // Continuous collision check (docs/planning.md, "Verification"): every chord between two
  // consecutive checked states is proven free by the certified motion check (per-body
  // displacement bounds against per-pair clearance lower bounds, MotionResolution::Certified)
  // with the margin f δ on top of the user's, δ = S h²/8 the largest distance of the actual
  // motion from the chord motion between two checked states (f = 2 when bodies may move towards
  // each other). Every point of the actual motion is within δ of the chord's, so the verdict is
  // exact up to δ (<= clearance/10) and the contact tolerance MotionRequest::min_clearance.
  const bool moving_pairs = opt.collision.self || opt.collision.robot_robot || opt.collision.object;
  const double f_pairs = moving_pairs ? 2.0 : 1.0;
  const double delta = S * hc * hc / 8.0;
  rep.chord_deviation = delta;
  // Verification must be exact: the conservative levels are promoted to the cascade.
  if (state_req.level == CheckLevel::Spheres || state_req.level == CheckLevel::Broadphase)
    state_req.level = CheckLevel::Cascade;
  MotionRequest exact_req;  // certified check of the chord, kept f δ away from contact
  exact_req.resolution = MotionResolution::Certified;
  exact_req.chain = true;  // consecutive chords of one motion: anchors carry over short chords
  // Contact tolerance 0.05 mm, half the 0.1 mm the planner's certified check keeps: a planned
  // path timed point to point (the motion on its segments) then verifies whenever f δ < 0.05 mm
  // (µm at 1 kHz), instead of failing on a segment the planner certified at 0.1 mm + ε.
  exact_req.min_clearance = 5e-5;
  exact_req.collision = state_req;
  exact_req.collision.margin = state_req.margin + f_pairs * delta;
  MotionResult mres;
  bool collision_found = false;
  double next_distance_time = 0.0;
  double L_prev = 0.0, t_prev = 0.0;
  const double tol = 1.0 + opt.tolerance;

  auto violate = [&](Verdict kind, int joint, const std::string& name, double t, const VecX& qv, double value,
                     double limit) { addViolation(rep, Violation{kind, joint, name, t, qv, value, limit}, false); };

  std::size_t ei = 0;
  long k = 0;          // next grid index
  long out = 0;        // next output column
  bool first = true;
  // States are sampled and their torques computed in blocks of kBlock (InverseDynamics::
  // computeBatch: several states per SIMD instruction), then checked one by one in time order.
  constexpr int kBlock = 64;
  struct Slot {
    double t;
    bool on_grid, last, output;
  };
  Slot slots[kBlock];
  MatX Qb(n, kBlock), Qdb(n, kBlock), Qddb(n, kBlock), Taub = MatX::Zero(n, kBlock);
  for (bool done = false; !done;) {
    int filled = 0;
    while (filled < kBlock && !done) {
      const double tg = k == grid.intervals ? duration : static_cast<double>(k) * hc;
      const double eps_t = 1e-12 * std::max(1.0, tg);
      Slot& s = slots[filled];
      s.t = tg;
      s.on_grid = true;
      if (ei < extra.size() && extra[ei] < tg - eps_t) {
        s.t = extra[ei++];
        s.on_grid = false;
      } else {
        while (ei < extra.size() && extra[ei] <= tg + eps_t) ++ei;  // the grid state covers it
      }
      s.last = s.on_grid && k == grid.intervals;
      s.output = s.on_grid && (k % grid.m == 0 || s.last);
      sampler(s.t, Qb.col(filled), Qdb.col(filled), Qddb.col(filled));
      ++filled;
      if (s.on_grid) {
        if (s.last) done = true;
        ++k;
      }
    }
    if (opt.check_torque) {
      bool batched = true;
      for (int i = 0; i < model.robotCount() && batched; ++i) {
        const int off = model.robotOffset(i), ni = model.robot(i).dof();
        batched = dynamics->computeBatch(i, Qb.block(off, 0, ni, filled), Qdb.block(off, 0, ni, filled),
                                         Qddb.block(off, 0, ni, filled), Taub.block(off, 0, ni, filled));
      }
      if (!batched) {
        for (int b = 0; b < filled; ++b) {
          q = Qb.col(b);
          qd = Qdb.col(b);
          qdd = Qddb.col(b);
          dynamics->prepare(slots[b].t, q, qd, qdd);
          computeTorques(model, *dynamics, q, qd, qdd, tau);
          Taub.col(b) = tau;
        }
      }
    }
    for (int b = 0; b < filled; ++b) {
      const double t = slots[b].t;
      const bool last = slots[b].last, output = slots[b].output;
      ++rep.checked_states;
      q = Qb.col(b);
      qd = Qdb.col(b);
      qdd = Qddb.col(b);
      tau = Taub.col(b);

      double L = 0.0;
      const double dt = t - t_prev;
      for (int j = 0; j < n; ++j) {
        const JointLimits& l = joints[static_cast<std::size_t>(j)].limits;
        const std::string& name = joints[static_cast<std::size_t>(j)].name;
        const double span_tol = opt.tolerance * std::max(1.0, l.q_max - l.q_min);
        if (q[j] < l.q_min - span_tol || q[j] > l.q_max + span_tol)
          violate(Verdict::PositionLimit, j, name, t, q, q[j], q[j] < l.q_min ? l.q_min : l.q_max);
        auto& pv = rep.velocity[static_cast<std::size_t>(j)];
        if (mayExceed(std::abs(qd[j]), l.v_max, std::min(pv.ratio, tol))) {
          const double rv = std::abs(qd[j]) / l.v_max;
          if (rv > pv.ratio) pv = {rv, t};
          if (rv > tol) violate(Verdict::VelocityLimit, j, name, t, q, std::abs(qd[j]), l.v_max);
        }
        // Braking (|qd| decreasing) against d_max, speeding up against a_max (actuator law).
        const double a_lim = (qd[j] * qdd[j] < 0.0 && l.d_max > 0.0) ? l.d_max : l.a_max;
        auto& pa = rep.acceleration[static_cast<std::size_t>(j)];
        if (mayExceed(std::abs(qdd[j]), a_lim, std::min(pa.ratio, tol))) {
          const double ra = std::abs(qdd[j]) / a_lim;
          if (ra > pa.ratio) pa = {ra, t};
          if (ra > tol) violate(Verdict::AccelerationLimit, j, name, t, q, std::abs(qdd[j]), a_lim);
        }
        if (opt.check_torque) {
          // Always divided: the effort criterion sums every ratio.
          const double rt = std::abs(tau[j]) / l.effort_max;
          auto& pt = rep.torque[static_cast<std::size_t>(j)];
          if (rt > pt.ratio) pt = {rt, t};
          if (rt > tol) violate(Verdict::TorqueLimit, j, name, t, q, std::abs(tau[j]), l.effort_max);
          L += rt * rt;
        }
        // Between the previous checked state and this one: what q̇ and q say about q̈.
        if (!first && dt > 0.0) {
          const double A = accelerationBound(l);
          const double dv = std::abs(qd[j] - qd_prev[j]);
          // dv / dt: the least peak |q̈| of any motion with these two velocities.
          if (mayExceed(dv, dt * A, pa.ratio)) {
            const double r = dv / (dt * A);
            if (r > pa.ratio) pa = {r, t_prev};
          }
          if (dv > A * dt * tol + 1e-9 * l.v_max) {
            violate(Verdict::AccelerationLimit, j, name, t_prev, q_prev, dv / dt, A);
          } else {
            const double e = std::abs(q[j] - q_prev[j] - 0.5 * dt * (qd[j] + qd_prev[j]));
            if (e > 0.25 * A * dt * dt * tol + opt.position_resolution)
              violate(Verdict::InconsistentDerivatives, j, name, t_prev, q_prev, e / dt, 0.25 * A * dt);
          }
        }
        if (opt.require_rest && (first || last) && std::abs(qd[j]) > opt.tolerance * l.v_max)
          violate(Verdict::NotAtRest, j, name, t, q, std::abs(qd[j]), 0.0);
        // Jerk (joints with j_max), one derivative above the acceleration checks: what q̈ and q̇
        // say about the jerk between the previous checked state and this one.
        if (l.j_max > 0.0) {
          const double J = l.j_max;
          if (!first && dt > 0.0) {
            const double da = std::abs(qdd[j] - qdd_prev[j]);
            // da / dt / J: the least peak |jerk| of any motion with these accelerations.
            auto& pj = rep.jerk[static_cast<std::size_t>(j)];
            if (mayExceed(da, dt * J, pj.ratio)) {
              const double rj = da / (dt * J);
              if (rj > pj.ratio) pj = {rj, t_prev};
            }
            if (opt.check_jerk) {
              if (da > J * dt * tol + 1e-9 * l.a_max) {
                violate(Verdict::JerkLimit, j, name, t_prev, q_prev, da / dt, J);
              } else {
                const double e = std::abs(qd[j] - qd_prev[j] - 0.5 * dt * (qdd[j] + qdd_prev[j]));
                if (e > 0.25 * J * dt * dt * tol + 1e-12 * l.v_max)
                  violate(Verdict::JerkLimit, j, name, t_prev, q_prev, 4.0 * e / (dt * dt), J);
              }
            }
          }
          // At rest before the start and after the end: q̈ must start and end at 0.
          if (opt.require_rest && (first || last) && std::abs(qdd[j]) > opt.tolerance * l.a_max) {
            ++rep.acceleration_jumps;
            if (opt.check_jerk)
              violate(Verdict::JerkLimit, j, name, t, q, std::numeric_limits<double>::infinity(), J);
          }
        }
      }
      // SPEC table 3.1, trapezoid rule over the checked states.
      if (!first) rep.criteria.quadratic_effort += 0.5 * (L + L_prev) * dt;
      L_prev = L;

      if (opt.check_collision && !collision_found) {
        // Exact check of a state; returns true (and records the violation) in collision.
        auto collides = [&](const VecX& qs, double ts) {
          ++rep.collision_states;
          if (!checkCollision(model, cws, qs, state_req, cres)) return false;
          collision_found = true;
          violate(Verdict::Collision, -1, pairName(model, cres), ts, qs, 0.0, 0.0);
          return true;
        };
        // Certified check of the chord qa -> qb (times ta, tb).
        auto chordCollides = [&](const VecX& qa, double ta, const VecX& qb, double tb) {
          checkMotion(model, cws, qa, qb, exact_req, mres);
          rep.collision_states += mres.states_checked;
          if (mres.valid) return false;
          collision_found = true;
          // The certified prefix ends at a checked state before the contact (within
          // min_clearance + the margin of it, or earlier); walk on from there in steps of min_clearance to report a configuration that does collide.
          double f = mres.last_valid;
          std::string name =
              mres.states_checked > 0 ? pairName(model, mres.collision) : "motion check gave up (max_checks)";
          const VecX qf = qa + f * (qb - qa);
          MotionRequest walk;
          walk.resolution = MotionResolution::DisplacementBound;
          walk.max_displacement = exact_req.min_clearance;
          walk.collision = state_req;
          MotionResult wres;
          checkMotion(model, cws, qf, qb, walk, wres);
          if (!wres.valid && wres.states_checked > 0) {
            const int m = std::max(1, static_cast<int>(std::ceil(wres.displacement_bound / walk.max_displacement)));
            f += (1.0 - f) * static_cast<double>(wres.states_checked - 1) / m;
            name = pairName(model, wres.collision);
            violate(Verdict::Collision, -1, name, ta + f * (tb - ta), VecX(qa + f * (qb - qa)), 0.0, 0.0);
            return true;
          }
          // The chord only comes within the contact tolerance (plus the margin): the motion may
          // touch a little later. Look ahead along the actual motion (steps of hc/20, at most 50
          // check intervals) for the first colliding state and report it; if there is none, the
          // near contact itself is the violation. Either way the verdict is the same; only the
          // reported time and configuration differ, and they no longer depend on the check grid.
          VecX qw(n), qdw(n), qddw(n);
          for (int i = 1; i <= 1000; ++i) {
            const double tw = tb + i * hc / 20.0;
            if (tw > duration) break;
            sampler(tw, qw, qdw, qddw);
            ++rep.collision_states;
            if (checkCollision(model, cws, qw, state_req, cres)) {
              violate(Verdict::Collision, -1, pairName(model, cres), tw, qw, 0.0, 0.0);
              return true;
            }
          }
          violate(Verdict::Collision, -1, name + " (within the contact tolerance)", ta + f * (tb - ta),
                  VecX(qa + f * (qb - qa)), 0.0, 0.0);
          return true;
        };
        if (first)
          collides(q, t);
        else if (!collision_found)
          chordCollides(q_prev, t_prev, q, t);
        if (opt.clearance_period > 0.0 && t >= next_distance_time) {
          next_distance_time += opt.clearance_period;
          ++rep.distance_queries;
          checkCollision(model, cws, q, dist_req, cres);
          const double c = cres.in_collision ? 0.0 : cres.clearance;
          if (c < rep.min_clearance) {
            rep.min_clearance = c;
            rep.min_clearance_time = t;
          }
        }
      }

      if (output && opt.keep_samples && out < count) {
        rep.samples.t[static_cast<std::size_t>(out)] = t;
        rep.samples.q.col(out) = q;
        rep.samples.qd.col(out) = qd;
        rep.samples.qdd.col(out) = qdd;
        rep.samples.tau.col(out) = tau;
      }
      if (output) ++out;
      q_prev = q;
      qd_prev = qd;
      qdd_prev = qdd;
      t_prev = t;
      first = false;
    }
  }
  if (collision_found) rep.min_clearance = 0.0;

  // Piece boundaries of the sampled motion: q̇ (and q̈ under jerk limits) just before and just
  // after, 2 ε apart. A motion within its acceleration bound changes q̇ by at most 2 ε A there;
  // anything more is a step (at 1 kHz the grid's own test only sees steps above A h).
  for (const double tb : opt.boundary_times) {
    if (!(tb > 0.0 && tb < duration)) continue;
    const double eps = 1e-9 * std::max(1.0, tb);
    const double ta = std::max(0.0, tb - eps), tc = std::min(duration, tb + eps), dt = tc - ta;
    sampler(ta, q_prev, qd_prev, qdd_prev);
    sampler(tc, q, qd, qdd);
    for (int j = 0; j < n; ++j) {
      const JointInfo& ji = joints[static_cast<std::size_t>(j)];
      const JointLimits& l = ji.limits;
      boundaryStep(rep, ji, j, tb, q, std::abs(qd[j] - qd_prev[j]), accelerationBound(l) * dt * tol + 1e-9 * l.v_max,
                   std::abs(qdd[j] - qdd_prev[j]), l.j_max * dt * tol + 1e-9 * l.a_max, true, opt.check_jerk);
    }
  }

  rep.criteria.duration = duration;
  rep.criteria.mixed = opt.beta * duration + (1.0 - opt.beta) * rep.criteria.quadratic_effort;
  rep.verdict = rep.first_violation ? rep.first_violation->kind : Verdict::Verified;
  rep.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return rep;
}

VerificationReport verify(const CollisionModel& model, InverseDynamics* dynamics, const Trajectory& trajectory,
                          const VerifyOptions& options) {
  if (trajectory.dof() != model.dof())
    throw std::invalid_argument("verify: trajectory has " + std::to_string(trajectory.dof()) +
                                " joints, the scene's robots " + std::to_string(model.dof()));
  VerificationReport rep = verify(
      model, dynamics,
      [&trajectory](double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) {
        trajectory.evaluate(t, q, qd, qdd);
      },
      trajectory.duration(), options);
  // Velocity jumps at the piece boundaries, at 0 (rest before) and at the end (rest after).
  const auto t0 = std::chrono::steady_clock::now();
  const int n = model.dof();
  const std::vector<JointInfo> joints = stackedJoints(model);
  VecX ql(n), qdl(n), qddl(n), qr(n), qdr(n), qddr(n);
  std::vector<double> bounds{0.0};
  for (int p = 1; p < trajectory.pieceCount(); ++p) bounds.push_back(trajectory.pieceStart(p));
  bounds.push_back(trajectory.duration());
  for (std::size_t b = 0; b < bounds.size(); ++b) {
    const double tb = bounds[b];
    const bool end = b + 1 == bounds.size();
    trajectory.evaluateBefore(tb, ql, qdl, qddl);
    trajectory.evaluate(tb, qr, qdr, qddr);
    if (end) {  // at rest after the end
      qdr.setZero();
      qddr.setZero();
    }
    for (int j = 0; j < n; ++j) {
      const JointInfo& ji = joints[static_cast<std::size_t>(j)];
      // An acceleration step (infinite jerk). At the two ends with require_rest the sampled
      // check has already counted it (q̈ != 0 at a rest end).
      boundaryStep(rep, ji, j, tb, qr, std::abs(qdr[j] - qdl[j]), 1e-9 * ji.limits.v_max, std::abs(qddr[j] - qddl[j]),
                   1e-9 * ji.limits.a_max, !(options.require_rest && (b == 0 || end)), options.check_jerk);
    }
  }
  rep.time += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

// ---------------------------------------------------------------------------------------------
RetimeResult retime(const CollisionModel& model, InverseDynamics* dynamics, const Trajectory& trajectory,
                    const VerifyOptions& options, const RetimeOptions& ropt) {
  if (!(ropt.tolerance > 0.0) || !(ropt.max_scale > 1.0))
    throw std::invalid_argument("RetimeOptions: tolerance must be > 0 and max_scale > 1");
  RetimeResult out;
  out.report = verify(model, dynamics, trajectory, options);
  out.trajectory = trajectory;
  auto peak = [](const VerificationReport& r) {
    return std::max({r.peakTorqueRatio(), r.peakVelocityRatio(), r.peakAccelerationRatio(),
                     r.jerk_checked ? r.peakJerkRatio() : 0.0});
  };
  out.peak_ratio = peak(out.report);
  if (out.report.verified()) return out;
  // Time scaling keeps the path (position limits, collisions), never brings q̇ to 0 where it is
  // not, and never makes a velocity jump finite or inconsistent derivatives consistent.
  if (out.report.count(Verdict::PositionLimit) > 0 || out.report.count(Verdict::Collision) > 0 ||
      out.report.count(Verdict::InconsistentDerivatives) > 0 || out.report.count(Verdict::NotAtRest) > 0 ||
      out.report.velocity_jumps > 0 || (out.report.jerk_checked && out.report.acceleration_jumps > 0)) {
    out.status = RetimeStatus::NotRetimable;
    return out;
  }

  const int n = model.dof();
  const double tol = 1.0 + options.tolerance;
  // s → ∞: Γ(q, q̇/s, 0) → Q(q) + Fs sign(q̇). Checked at the same sample times.
  if (options.check_torque) {
    const std::vector<JointInfo> joints = stackedJoints(model);
    VecX q(n), qd(n), qdd(n), tau(n), qd_slow(n);
    const VecX zero = VecX::Zero(n);
    const double T = trajectory.duration(), h = 1.0 / options.sample_rate;
    // out.report.sample_count samples were taken at this rate, so the count is in range.
    const long intervals = std::max(1L, static_cast<long>(out.report.sample_count) - 1);
    // The joint and time where gravity exceeds a limit by the largest ratio (the first such
    // sample on ties): the one to strengthen or unload.
    double worst = tol;
    for (long k = 0; k <= intervals; ++k) {
      const double t = k == intervals ? T : static_cast<double>(k) * h;
      trajectory.evaluate(t, q, qd, qdd);
      qd_slow = qd * 1e-9;
      dynamics->prepare(t, q, qd_slow, zero);  // a shared load at rest, as verify() would set it up
      computeTorques(model, *dynamics, q, qd_slow, zero, tau);
      for (int j = 0; j < n; ++j) {
        const double limit = joints[static_cast<std::size_t>(j)].limits.effort_max;
        if (std::abs(tau[j]) > worst * limit) {
          worst = std::abs(tau[j]) / limit;
          out.gravity_violation = Violation{Verdict::TorqueLimit, j, joints[static_cast<std::size_t>(j)].name,
                                            t, q, std::abs(tau[j]), limit};
        }
      }
    }
    if (out.gravity_violation) {
      out.status = RetimeStatus::Infeasible;
      return out;
    }
  }

  VerifyOptions fast = options;
  fast.check_collision = false;
  fast.keep_samples = false;
  auto passes = [&](double s) {
    ++out.iterations;
    return verify(model, dynamics, trajectory.timeScaled(s), fast).verified();
  };
  // Velocity scales as 1/s, acceleration and the dynamic torque as 1/s^2 (at most).
  double lo = 1.0;
  // The jerk as 1/s^3.
  double hi = std::max({1.0 + ropt.tolerance, out.report.peakVelocityRatio(), std::sqrt(out.report.peakAccelerationRatio()),
                        std::sqrt(out.report.peakTorqueRatio()),
                        out.report.jerk_checked ? std::cbrt(out.report.peakJerkRatio()) : 0.0});
  hi = std::min(hi, ropt.max_scale);
  while (!passes(hi)) {
    if (hi >= ropt.max_scale) {  // max_scale itself tried and failed
      out.status = RetimeStatus::Infeasible;
      return out;
    }
    lo = hi;
    hi = std::min(2.0 * hi, ropt.max_scale);
  }
  while (hi - lo > ropt.tolerance * hi) {
    const double mid = 0.5 * (lo + hi);
    (passes(mid) ? hi : lo) = mid;
  }
  out.scale = hi;
  out.trajectory = trajectory.timeScaled(hi);
  out.report = verify(model, dynamics, out.trajectory, options);
  out.peak_ratio = peak(out.report);
  out.status = out.report.verified() ? RetimeStatus::Retimed : RetimeStatus::Infeasible;
  return out;
}

}  // namespace coplan::planner
