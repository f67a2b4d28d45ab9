// Cooperative planning over the object's pose space (docs/cooperative.md §Cooperative planning).

#include "coplan/planner/cooperative.hpp"

#include <optional>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "carrier_torques.hpp"
#include "topp_core.hpp"
#include "coplan/geometry/inverse_kinematics.hpp"
#include "coplan/planner/ompl_setup.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace coplan::planner {

const char* toString(ObjectSpace s) { return s == ObjectSpace::SE2 ? "SE2" : "SE3"; }

bool objectPlacedByCarrier(const std::vector<CooperativeCarrier>& carriers) {
  return std::any_of(carriers.begin(), carriers.end(), [](const CooperativeCarrier& c) { return c.rigid; });
}

void CooperativeRequest::validate(const CollisionModel& model) const {
  if (carriers.size() < 2) throw std::invalid_argument("cooperative: expected at least 2 carriers");
  for (std::size_t k = 0; k < carriers.size(); ++k) {
    if (carriers[k].robot < 0 || carriers[k].robot >= model.robotCount())
      throw std::invalid_argument("cooperative: carrier " + std::to_string(k) + ": unknown robot index");
    for (std::size_t l = 0; l < k; ++l)
      if (carriers[l].robot == carriers[k].robot)
        throw std::invalid_argument("cooperative: robot '" + model.robotName(carriers[k].robot) + "' carries twice");
  }
  if (start.size() != model.dof())
    throw std::invalid_argument("cooperative: start has " + std::to_string(start.size()) + " values, expected " +
                                std::to_string(model.dof()));
  for (double v : {v_max, a_max, w_max, wd_max, time_limit, step, max_joint_step, knot_rate, closure_tolerance})
    if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument("cooperative: limits and steps must be > 0");
  object.validate();
  verify.validate();
}

// ---- timed motion ------------------------------------------------------------------------

namespace {

// Numbers in messages: 6 significant digits, as the CLI's summaries print them.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v + 0.0);
  return buf;
}

Pose interpolate(const Vec3& p0, const Vec3& dp, const Eigen::Quaterniond& r0, const Eigen::Quaterniond& r1,
                 double s) {
  return makePose(r0.slerp(s, r1).toRotationMatrix(), p0 + s * dp);
}

}  // namespace

void CooperativeMotion::objectAt(const Segment& g, double s, double sd, double sdd, Pose& T,
                                 dynamics::ObjectMotion& m) const {
  const Pose T_ref = interpolate(g.p0, g.dp, g.r0, g.r1, s);
  T = T_ref * T_ref_object_;
  // Reference point moves straight, orientation turns about a fixed world axis (slerp).
  const Vec3 v = sd * g.dp, a = sdd * g.dp, w = sd * g.angle * g.axis, wd = sdd * g.angle * g.axis;
  m = dynamics::objectMotionFromPoint(T_ref.translation(), v, a, w, wd, T * com_);
}

void CooperativeMotion::splineAt(int k, double h, double u, Eigen::Ref<VecX> q, Eigen::Ref<VecX> d1,
                                 Eigen::Ref<VecX> d2) const {
  const double w = h - u;
  // Cubic spline: y = M_k w³/6h + M_k+1 u³/6h + (y_k/h − M_k h/6) w + (y_k+1/h − M_k+1 h/6) u.
  const auto yk = Y_.col(k), yk1 = Y_.col(k + 1), mk = M_.col(k), mk1 = M_.col(k + 1);
  q = mk * (w * w * w / (6 * h)) + mk1 * (u * u * u / (6 * h)) + (yk / h - mk * (h / 6)) * w + (yk1 / h - mk1 * (h / 6)) * u;
  d1 = -mk * (w * w / (2 * h)) + mk1 * (u * u / (2 * h)) - (yk / h - mk * (h / 6)) + (yk1 / h - mk1 * (h / 6));
  d2 = mk * (w / h) + mk1 * (u / h);
}

std::size_t CooperativeMotion::segmentAt(double tau) const {
  const auto i = static_cast<std::size_t>(std::lower_bound(t_.begin(), t_.end(), tau) - t_.begin());
  return std::min(i, seg_.size() - 1);
}

double CooperativeMotion::sigma(const PathPoint& p) const {
  const Segment& g = seg_[p.seg];
  return std::clamp((p.k - g.k0) * g.h + p.u, 0.0, 1.0);
}

CooperativeMotion::PathPoint CooperativeMotion::locate(double tau) const {
  PathPoint r;
  r.seg = segmentAt(tau);
  const Segment& g = seg_[r.seg];
  // Grid interval: constant s̈ from (s_p, ṡ_p) at t_p.
  const auto first = gt_.begin() + g.g0;
  int j = static_cast<int>(std::upper_bound(first, first + g.count, tau) - first) - 1;
  j = std::clamp(j, 0, g.count - 1);
  const auto p = static_cast<std::size_t>(g.g0 + j);
  const double delta = gs_[p + 1] - gs_[p];
  r.sdd = (gsd_[p + 1] * gsd_[p + 1] - gsd_[p] * gsd_[p]) / (2.0 * delta);
  const double dt = std::max(0.0, tau - gt_[p]);
  r.sd = std::max(0.0, gsd_[p] + r.sdd * dt);
  r.s = std::clamp(gs_[p] + gsd_[p] * dt + 0.5 * r.sdd * dt * dt, gs_[p], gs_[p + 1]);
  r.k = g.k0 + j;
  r.u = std::clamp((r.s - gs_[p]) / g.ell, 0.0, g.h);
  return r;
}

void CooperativeMotion::pathState(double t, double scale, double& s, double& sd, double& sdd) const {
  s = sd = sdd = 0.0;
  if (!topp_ || seg_.empty()) return;
  const PathPoint p = locate(std::clamp(t / scale, 0.0, duration()));
  s = p.s;
  sd = p.sd / scale;
  sdd = p.sdd / (scale * scale);
}

void CooperativeMotion::evaluateObject(double t, double scale, Pose& T, dynamics::ObjectMotion& m) const {
  const double tau = std::clamp(t / scale, 0.0, duration());
  if (topp_) {
    const PathPoint p = locate(tau);
    const Segment& g = seg_[p.seg];
    // σ = (s − S)/ℓ, σ̇ = ṡ/ℓ, σ̈ = s̈/ℓ.
    objectAt(g, sigma(p), p.sd / (g.ell * scale), p.sdd / (g.ell * scale * scale), T, m);
    return;
  }
  const Segment& g = seg_[segmentAt(tau)];
  double s = 0, sd = 0, sdd = 0;
  g.law.evaluate(tau - g.t0, s, sd, sdd);
  objectAt(g, s, sd / scale, sdd / (scale * scale), T, m);
}

void CooperativeMotion::evaluateJoints(double t, double scale, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd,
                                       Eigen::Ref<VecX> qdd) const {
  const double tau = std::clamp(t / scale, 0.0, duration());
  if (topp_) {
    // q(s(t)): q̇ = q' ṡ, q̈ = q' s̈ + q'' ṡ², q' = q_σ/ℓ, q'' = q_σσ/ℓ².
    const PathPoint p = locate(tau);
    const Segment& g = seg_[p.seg];
    splineAt(p.k, g.h, p.u, q, qd, qdd);
    const double r1 = 1.0 / (g.ell * scale);
    qdd *= p.sd * p.sd * r1 * r1;
    qdd += qd * (p.sdd * r1 / scale);
    qd *= p.sd * r1;
    return;
  }
  const Segment& g = seg_[segmentAt(tau)];
  const double h = g.h, x = tau - g.t0;
  const int j = std::clamp(static_cast<int>(std::floor(x / h)), 0, g.count - 1);
  const double u = std::clamp(x - j * h, 0.0, h);
  // Clamped cubic spline in time.
  splineAt(g.k0 + j, h, u, q, qd, qdd);
  qd /= scale;
  qdd /= scale * scale;
}

// ---- IK per carrier -----------------------------------------------------------------------

namespace {

struct CarrierSolver {
  const RobotModel* model = nullptr;
  int offset = 0;
  bool planar = false;
  bool rigid = true;
  /// More joints than grasp constraints (a 7-axis arm with a rigid grasp, a 6-axis arm with a
  /// ball grasp): IK by continuation with a posture objective (solveRedundant).
  bool redundant = false;
  Pose T_object_grasp = Pose::Identity();
  std::unique_ptr<KinematicsWorkspace> kws;
  // solveRedundant: posture reference (the start joints), joint scaling, scratch.
  struct Scratch {
    Scratch(int n, int m) : J6(6, n), Ju(m, n), A(m, m), e(m), r(m), y(m), z(n), du(n), dq(n), ldlt(m) {}
    Jacobian J6;
    MatX Ju, A;
    VecX e, r, y, z, du, dq;
    Eigen::LDLT<MatX> ldlt;
  };
  VecX q_ref, scale;
  std::unique_ptr<Scratch> scratch;

  void setupRedundancy(const VecX& q_start) {
    q_ref = q_start;
    scale = (model->upperLimits() - model->lowerLimits()).cwiseMax(1e-3);
    scratch = std::make_unique<Scratch>(model->dof(), rigid ? 6 : 3);
  }

  /// Grasp error at q (position m; orientation rad for rigid grasps), leaves kws at q.
  void graspError(const Pose& target, const VecX& q) const {
    VecX& e = scratch->e;
    forwardKinematics(*model, *kws, q);
    const Pose T = framePose(*model, *kws, kws->toolFrame(), Expressed::World);
    e.head<3>() = target.translation() - T.translation();
    if (rigid) e.tail<3>() = rotationError(T.linear(), target.linear());
  }

  /// Redundancy resolution (docs/cooperative.md §Redundant carriers): the solution of a grasp
  /// pose is q*(x) = argmin |S^-1 (q - q_ref)| subject to grasp(q) = x, S = diag(joint ranges),
  /// q_ref = the start joints, reached by Gauss-Newton from `seed`:
  ///   du = J_u# e + (I - J_u# J_u)(u_ref - u),  u = S^-1 q,  J_u = J S,
  /// J_u# the damped pseudo-inverse J_u^T (J_u J_u^T + lambda^2 I)^-1 (lambda^2 = 1e-12), steps
  /// capped at `max_step` rad; converged when the grasp error is below 1e-11 (m, rad) and the
  /// null-space step below 1e-9 (a stationary point of the posture objective), then two pure
  /// task steps polish the closure. Deterministic: a function of (target, seed); from a nearby
  /// seed on the same branch it returns the continuation of the seed's solution.
  bool solveRedundant(const Pose& target, const Eigen::Ref<const VecX>& seed, VecX& q, int max_iterations,
                      double max_step) const {
    const int m = rigid ? 6 : 3;
    Scratch& w = *scratch;
    Jacobian& J6 = w.J6;
    MatX &Ju = w.Ju, &A = w.A;
    VecX &e = w.e, &r = w.r, &y = w.y, &z = w.z, &du = w.du, &dq = w.dq;
    Eigen::LDLT<MatX>& ldlt = w.ldlt;
    // Grasp error e, scaled task Jacobian Ju and the factorised Ju Ju^T at q.
    auto linearize = [&]() {
      graspError(target, q);
      frameJacobian(*model, *kws, kws->toolFrame(), Expressed::World, J6);
      Ju.noalias() = J6.topRows(m) * scale.asDiagonal();
      A.noalias() = Ju * Ju.transpose();
      A.diagonal().array() += 1e-12;
      ldlt.compute(A);
    };
    q = seed;
    for (int it = 0; it < max_iterations; ++it) {
      linearize();
      z = (q_ref - q).cwiseQuotient(scale);
      r = e;
      r.noalias() -= Ju * z;
      y = ldlt.solve(r);
      du = z;
      du.noalias() += Ju.transpose() * y;  // J#e + (I - J#J) z
      dq = du.cwiseProduct(scale);
      const double big = dq.cwiseAbs().maxCoeff();
      if (!std::isfinite(big)) return false;
      const bool task_done = e.head<3>().norm() < 1e-11 && (m == 3 || e.tail<3>().norm() < 1e-11);
      if (task_done && big < 1e-9) {
        for (int k = 0; k < 2; ++k) {  // polish: pure task steps (no null-space motion)
          y = ldlt.solve(e);
          du.noalias() = Ju.transpose() * y;
          q += du.cwiseProduct(scale);
          linearize();
        }
        return e.head<3>().norm() < 1e-10 && (m == 3 || e.tail<3>().norm() < 1e-10);
      }
      if (big > max_step) dq *= max_step / big;
      q += dq;
    }
    return false;
  }

  mutable VecX q_out;  // solve's result in Checker::valid

  /// IK of the grasp at object pose T seeded at `seed`; false when unreachable or off limits.
  /// `continuation`: the seed is the solution of a nearby pose (tracking), else a far seed.
  bool solve(const Pose& T_world_object, const Eigen::Ref<const VecX>& seed, VecX& q, int restarts,
             bool continuation = false) const {
    const Pose target = T_world_object * T_object_grasp;
    if (redundant) {
      if (!solveRedundant(target, seed, q, continuation ? 50 : 300, continuation ? 0.1 : 0.2)) return false;
      return withinLimits(*model, q, 1e-9);
    }
    IkResult r;
    if (planar) {
      r = planarIk(*model, target.translation(), seed);
      // planarIk is exact in the arm's plane: check the target is in it.
      if (r.status == IkStatus::Converged &&
          (toolPose(*model, *kws, r.q).translation() - target.translation()).norm() > 1e-6)
        r.status = IkStatus::Unreachable;
    } else {
      IkOptions o;
      o.position_only = !rigid;
      o.max_restarts = restarts;
      o.max_iterations = 100;
      r = solveIk(*model, *kws, target, seed, o);
    }
    if (r.status != IkStatus::Converged || !withinLimits(*model, r.q, 1e-9)) return false;
    q = r.q;
    return true;
  }
};

bool isPlanar2(const RobotModel& m) {
  if (m.dof() != 2) return false;
  try {
    planarIk(m, m.T_world_base.translation() + Vec3(0.1, 0, 0), VecX::Zero(2));
  } catch (const std::invalid_argument&) {
    return false;
  }
  return true;
}

/// Everything a state check needs (one thread).
struct Checker {
  const CollisionModel& model;
  const CooperativeRequest& req;
  std::vector<CarrierSolver> solvers;
  CollisionWorkspace cws;
  CollisionRequest creq;
  VecX q_canon_seed;  // stacked start joints
  Pose T_ref_object = Pose::Identity();
  long checks = 0;
  // Why the last check failed (messages built only when asked: no allocation per check).
  enum class Failure { None, Ik, Collision, Branch };
  Failure last_failure = Failure::None;
  int last_robot_index = -1;
  ElementPair last_pair;
  CollisionResult cr;
  // Scratch of track / trackStep (per halving depth) and of the motion validator and the
  // state validity checker: sized once, so tracking allocates nothing per step.
  VecX track_q, q_a, q_b, q_c, q_check;
  std::array<VecX, 8> step_q, mid_q;

  std::string lastRobot() const {
    return last_failure == Failure::Ik && last_robot_index >= 0 ? model.robotName(last_robot_index) : std::string();
  }
  std::string lastReason() const {
    switch (last_failure) {
      case Failure::Ik: return "cannot reach its grasp (inverse kinematics within the joint limits)";
      case Failure::Collision: return "collision " + model.elementName(last_pair.a) + " - " + model.elementName(last_pair.b);
      case Failure::Branch: return "inverse kinematics changes branch";
      case Failure::None: break;
    }
    return "";
  }
  Pose T_object_now = Pose::Identity();  // the pose of the current state check (creq.object_pose)

  Checker(const CollisionModel& m, const CooperativeRequest& r) : model(m), req(r), cws(m) {
    for (const CooperativeCarrier& c : r.carriers) {
      CarrierSolver s;
      s.model = &m.robot(c.robot);
      s.offset = m.robotOffset(c.robot);
      s.planar = isPlanar2(*s.model);
      s.rigid = c.rigid;
      s.T_object_grasp = c.T_object_grasp;
      s.kws = std::make_unique<KinematicsWorkspace>(*s.model);
      s.redundant = !s.planar && s.model->dof() > (c.rigid ? 6 : 3);
      if (s.redundant) s.setupRedundancy(r.start.segment(s.offset, s.model->dof()));
      s.q_out = VecX::Zero(s.model->dof());
      solvers.push_back(std::move(s));
    }
    const int n = m.dof();
    for (VecX* v : {&track_q, &q_a, &q_b, &q_c, &q_check}) *v = VecX::Zero(n);
    for (std::size_t d = 0; d < step_q.size(); ++d) step_q[d] = mid_q[d] = VecX::Zero(n);
    cr.pairs.reserve(4);
    // The object is in every state check, at its planned pose (CollisionRequest::object_pose),
    // whatever the grasps. Verification moves it with the first rigid carrier (the scene's
    // collision model does), which holds it there to within the IK closure.
    creq.object = true;
    creq.object_pose = &T_object_now;
    creq.margin = r.planning_margin;
    q_canon_seed = r.start;
  }

  /// IK of every carrier at object pose T, each seeded from `seed` (stacked); q receives the
  /// stacked solution (non-carriers keep seed). Then limits and collision.
  bool valid(const Pose& T_world_object, const VecX& seed, VecX& q, int restarts = 3, bool continuation = false) {
    ++checks;
    q = seed;
    for (const CarrierSolver& s : solvers) {
      if (!s.solve(T_world_object, seed.segment(s.offset, s.model->dof()), s.q_out, restarts, continuation)) {
        last_failure = Failure::Ik;
        for (int i = 0; i < model.robotCount(); ++i)
          if (model.robotOffset(i) == s.offset) last_robot_index = i;
        return false;
      }
      q.segment(s.offset, s.model->dof()) = s.q_out;
    }
    T_object_now = T_world_object;
    if (checkCollision(model, cws, q, creq, cr)) {
      last_failure = Failure::Collision;
      last_pair = cr.pairs.empty() ? cr.closest : cr.pairs[0];
      return false;
    }
    return true;
  }

  /// Tracks the straight reference motion A → B from joints qa: IK seeded by the previous
  /// step (continuation), steps of at most req.step (m) and 2 req.step (rad); each step valid
  /// and within max_joint_step of the previous, a larger step being halved (up to 6 times, so
  /// down to 1/64 of it) before it counts as a branch change. qb receives the joints at B.
  bool track(const Pose& A, const Pose& B, const VecX& qa, VecX& qb) {
    const Vec3 dp = B.translation() - A.translation();
    const Eigen::Quaterniond r0(A.linear()), r1(B.linear());
    const double ang = r0.angularDistance(r1);
    const int n = std::max(1, static_cast<int>(std::ceil(std::max(dp.norm() / req.step, ang / (2 * req.step)))));
    track_q = qa;
    for (int i = 1; i <= n; ++i) {
      if (!trackStep(A.translation(), dp, r0, r1, static_cast<double>(i - 1) / n, static_cast<double>(i) / n, track_q, 0))
        return false;
    }
    qb = track_q;
    return true;
  }

  /// One continuation step s0 → s1 of the straight reference motion, from q (solution at s0,
  /// replaced by the solution at s1); halves the step when the joints jump.
  bool trackStep(const Vec3& p0, const Vec3& dp, const Eigen::Quaterniond& r0, const Eigen::Quaterniond& r1, double s0,
                 double s1, VecX& q, int depth) {
    VecX& qn = step_q[static_cast<std::size_t>(depth)];
    const Pose T = interpolate(p0, dp, r0, r1, s1) * T_ref_object;
    const bool ok = valid(T, q, qn, 0, true);
    if (ok && (qn - q).cwiseAbs().maxCoeff() <= req.max_joint_step) {
      q = qn;
      return true;
    }
    if (depth < 6 && (ok || last_failure == Failure::Ik)) {
      const double sm = 0.5 * (s0 + s1);
      VecX& qm = mid_q[static_cast<std::size_t>(depth)];
      qm = q;
      if (trackStep(p0, dp, r0, r1, s0, sm, qm, depth + 1) && trackStep(p0, dp, r0, r1, sm, s1, qm, depth + 1)) {
        q = qm;
        return true;
      }
      return false;
    }
    if (ok) last_failure = Failure::Branch;
    return false;
  }
};

// State <-> reference pose.
struct PoseMap {
  ObjectSpace space = ObjectSpace::SE3;
  Pose T_W_plane = Pose::Identity();  // SE2: plane frame (origin: start reference, z: normal)
  Pose T_ref_start = Pose::Identity();

  Pose toPose(const ob::State* s) const {
    if (space == ObjectSpace::SE2) {
      const auto* st = s->as<ob::SE2StateSpace::StateType>();
      const Pose Tp = makePose(Eigen::AngleAxisd(st->getYaw(), Vec3::UnitZ()).toRotationMatrix(),
                               Vec3(st->getX(), st->getY(), 0));
      return T_W_plane * Tp * T_W_plane.inverse() * T_ref_start;
    }
    const auto* st = s->as<ob::SE3StateSpace::StateType>();
    const auto& r = st->rotation();
    return makePose(Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix(),
                    Vec3(st->getX(), st->getY(), st->getZ()));
  }
  /// false when the pose is not reachable in the space (SE2: leaves the plane).
  bool fromPose(const Pose& T, ob::State* s) const {
    if (space == ObjectSpace::SE2) {
      const Pose G = T_W_plane.inverse() * T * T_ref_start.inverse() * T_W_plane;
      const Mat3 R = G.linear();
      if (std::abs(G.translation().z()) > 1e-6 || (R.col(2) - Vec3::UnitZ()).norm() > 1e-6) return false;
      auto* st = s->as<ob::SE2StateSpace::StateType>();
      st->setXY(G.translation().x(), G.translation().y());
      st->setYaw(std::atan2(R(1, 0), R(0, 0)));
      return true;
    }
    auto* st = s->as<ob::SE3StateSpace::StateType>();
    st->setXYZ(T.translation().x(), T.translation().y(), T.translation().z());
    const Eigen::Quaterniond q(T.linear());
    st->rotation().w = q.w(), st->rotation().x = q.x(), st->rotation().y = q.y(), st->rotation().z = q.z();
    return true;
  }
};

/// SE3 sampler: positions uniform in the bounds, orientations within max_tilt of the
/// start-goal slerp (the carriers reach little of SO(3) together).
class TiltSampler : public ob::StateSampler {
 public:
  TiltSampler(const ob::StateSpace* space, Eigen::Quaterniond r0, Eigen::Quaterniond r1, double tilt)
      : ob::StateSampler(space), base_(space->allocDefaultStateSampler()), r0_(r0), r1_(r1), tilt_(tilt) {}
  void sampleUniform(ob::State* state) override {
    base_->sampleUniform(state);
    const Vec3 axis = Vec3(rng_.gaussian01(), rng_.gaussian01(), rng_.gaussian01()).normalized();
    const Eigen::Quaterniond q =
        Eigen::Quaterniond(Eigen::AngleAxisd(rng_.uniformReal(0, tilt_), axis)) * r0_.slerp(rng_.uniform01(), r1_);
    auto& r = state->as<ob::SE3StateSpace::StateType>()->rotation();
    r.w = q.w(), r.x = q.x(), r.y = q.y(), r.z = q.z();
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    base_->sampleUniformNear(state, near, distance);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stdDev) override {
    base_->sampleGaussian(state, mean, stdDev);
  }

 private:
  ob::StateSamplerPtr base_;
  Eigen::Quaterniond r0_, r1_;
  double tilt_;
};

/// Canonical joints of a state: IK seeded from the start joints (deterministic).
class CoopMotionValidator : public ob::MotionValidator {
 public:
  CoopMotionValidator(const ob::SpaceInformationPtr& si, Checker& c, const PoseMap& map)
      : ob::MotionValidator(si), c_(c), map_(map) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    VecX &qa = c_.q_a, &qb = c_.q_b, &qc = c_.q_c;
    const Pose A = map_.toPose(s1), B = map_.toPose(s2);
    if (!c_.valid(A * c_.T_ref_object, c_.q_canon_seed, qa)) return invalid();
    if (!c_.track(A, B, qa, qb)) return invalid();
    // Branch consistency at the waypoint: the tracked joints must be B's canonical solution.
    if (!c_.valid(B * c_.T_ref_object, c_.q_canon_seed, qc) || (qb - qc).cwiseAbs().maxCoeff() > 1e-3)
      return invalid();
    ++valid_;
    return true;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last) const override {
    const bool ok = checkMotion(s1, s2);
    if (!ok) {
      if (last.first) si_->copyState(last.first, s1);  // null from SpaceInformation::averageValidMotionLength
      last.second = 0.0;
    }
    return ok;
  }

 private:
  bool invalid() const {
    ++invalid_;
    return false;
  }
  Checker& c_;
  const PoseMap& map_;
};

/// Clamped cubic spline second derivatives, uniform spacing h: end slopes d0, d1 (zero when null).
void clampedSpline(const MatX& Y, int k0, int count, double h, MatX& M, const VecX* d0 = nullptr,
                   const VecX* d1 = nullptr) {
  const int n = count + 1;  // knots
  const int dof = static_cast<int>(Y.rows());
  std::vector<double> c(static_cast<std::size_t>(n)), dd(static_cast<std::size_t>(n));
  for (int r = 0; r < dof; ++r) {
    // rows: [2 1; 1 4 1; ...; 1 2] M = 6/h² [Δ...]
    auto y = [&](int i) { return Y(r, k0 + i); };
    std::vector<double> b(static_cast<std::size_t>(n)), diag(static_cast<std::size_t>(n), 4.0);
    diag[0] = 2.0, diag[static_cast<std::size_t>(n - 1)] = 2.0;
    for (int i = 0; i < n; ++i) {
      const double right = i + 1 < n ? (y(i + 1) - y(i)) / h : (d1 ? (*d1)[r] : 0.0);
      const double left = i > 0 ? (y(i) - y(i - 1)) / h : (d0 ? (*d0)[r] : 0.0);
      b[static_cast<std::size_t>(i)] = 6.0 * (right - left) / h;
    }
    // Thomas algorithm, off-diagonals 1.
    c[0] = 1.0 / diag[0];
    dd[0] = b[0] / diag[0];
    for (int i = 1; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const double m = diag[ui] - c[ui - 1];
      c[ui] = 1.0 / m;
      dd[ui] = (b[ui] - dd[ui - 1]) / m;
    }
    M(r, k0 + n - 1) = dd[static_cast<std::size_t>(n - 1)];
    for (int i = n - 2; i >= 0; --i) M(r, k0 + i) = dd[static_cast<std::size_t>(i)] - c[static_cast<std::size_t>(i)] * M(r, k0 + i + 1);
  }
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

/// TOPP-RA's torque coefficients on a cooperative path (CooperativeBuilder::buildTopp,
/// cooperativeToppCoefficients): the object's motion from CooperativeMotion::objectAt (what
/// evaluateObject gives verification), its wrench split by detail::splitObjectLoad and each
/// robot's torques by detail::CarrierTorques (what CooperativeDynamics computes), friction off.
struct CooperativeToppTerms {
  const CollisionModel& model;
  const CooperativeRequest& req;
  detail::CarrierTorques torques;
  dynamics::LoadDistributor dist;
  dynamics::Wrench total;
  VecX zeros;

  CooperativeToppTerms(const CollisionModel& m, const CooperativeRequest& r)
      : model(m), req(r), torques(m, r.carriers, "cooperative TOPP-RA"), dist(detail::graspsOf(r.carriers)),
        zeros(VecX::Zero(m.dof())) {}

  /// Γ = a s̈ + b ṡ² + c at σ on segment g, stacked joints q with q' = d1, q'' = d2 (per s):
  /// c at rest with gravity, a = Γ(ṡ = 0, s̈ = 1) and b = Γ(ṡ = 1, s̈ = 0) without (σ̇ = ṡ/ℓ,
  /// σ̈ = s̈/ℓ). False when the grasps cannot produce one of the three wrenches.
  bool eval(const CooperativeMotion& mo, const CooperativeMotion::Segment& g, double sigma,
            const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& d1, const Eigen::Ref<const VecX>& d2,
            Eigen::Ref<VecX> a, Eigen::Ref<VecX> b, Eigen::Ref<VecX> c) {
    dynamics::Options no_friction;
    no_friction.friction = false;
    Pose T;
    dynamics::ObjectMotion om;
    auto pass = [&](double sd, double sdd, const Vec3& grav, const Eigen::Ref<const VecX>& qd,
                    const Eigen::Ref<const VecX>& qdd, Eigen::Ref<VecX> out) {
      mo.objectAt(g, sigma, sd, sdd, T, om);
      detail::splitObjectLoad(dist, req.carriers, req.object, T, om, grav, total);
      if (dist.result().status != dynamics::LoadStatus::Ok) return false;
      for (int r = 0; r < model.robotCount(); ++r) {
        const int o = model.robotOffset(r), nr = model.robot(r).dof();
        torques.compute(model, dist, grav, r, q.segment(o, nr), qd.segment(o, nr), qdd.segment(o, nr),
                        out.segment(o, nr), no_friction);
      }
      return true;
    };
    const Vec3 g0 = Vec3::Zero();
    return pass(0.0, 0.0, req.g_world, zeros, zeros, c) && pass(0.0, 1.0 / g.ell, g0, zeros, d1, a) &&
           pass(1.0 / g.ell, 0.0, g0, d1, d2, b);
  }
};

struct CooperativeBuilder {
  /// Times the path and computes the knots by tracking IK from q0; false when tracking fails.
  static bool build(const CooperativeRequest& req, Checker& c, const std::vector<Pose>& refs, const VecX& q0,
                    CooperativeMotion& m) {
    m.n_ = static_cast<int>(q0.size());
    m.T_ref_object_ = c.T_ref_object;
    m.com_ = req.object.com;
    std::vector<VecX> knots;
    double t = 0.0;
    for (std::size_t i = 0; i + 1 < refs.size(); ++i) {
      CooperativeMotion::Segment g;
      KinematicLimits lim;
      if (!geometry(req, refs[i], refs[i + 1], g, lim)) continue;
      g.law = JointProfile::minimumTime(TimeLaw::Trapezoid, 0.0, 1.0, lim);
      g.t0 = t, g.T = g.law.duration();
      g.count = std::max(2, static_cast<int>(std::ceil(g.T * req.knot_rate)));
      g.h = g.T / g.count;
      // The segment's own columns, its first knot a copy of the previous segment's last: each
      // segment's clamped spline keeps its second derivatives (a shared column would take the
      // next segment's, and the motion would leave the waypoint with a velocity step).
      g.k0 = static_cast<int>(knots.size());
      knots.push_back(knots.empty() ? q0 : VecX(knots.back()));
      VecX q = knots.back(), qn;
      for (int k = 1; k <= g.count; ++k) {
        const double s = g.law.position(k * g.h);
        const Pose T = interpolate(g.p0, g.dp, g.r0, g.r1, s) * c.T_ref_object;
        if (!c.valid(T, q, qn, 0, true)) return false;
        if ((qn - q).cwiseAbs().maxCoeff() > req.max_joint_step) {
          c.last_failure = Checker::Failure::Branch;
          return false;
        }
        knots.push_back(qn);
        q = qn;
      }
      t += g.T;
      m.t_.push_back(t);
      m.seg_.push_back(g);
    }
    if (m.seg_.empty()) return false;
    m.Y_.resize(m.n_, static_cast<Eigen::Index>(knots.size()));
    for (std::size_t k = 0; k < knots.size(); ++k) m.Y_.col(static_cast<Eigen::Index>(k)) = knots[k];
    m.M_ = MatX::Zero(m.n_, m.Y_.cols());
    for (const auto& g : m.seg_) clampedSpline(m.Y_, g.k0, g.count, g.h, m.M_);
    for (const Pose& T : refs) m.T_ref_.push_back(T * c.T_ref_object);
    return true;
  }
  static constexpr double kPi() { return 3.14159265358979323846; }

  /// Segment A → B of the reference path (straight reference point, slerp) and the limits of
  /// the object's trapezoid on σ ∈ [0, 1]. False when A and B coincide.
  static bool geometry(const CooperativeRequest& req, const Pose& A_, const Pose& B_, CooperativeMotion::Segment& g,
                       KinematicLimits& lim) {
    g.p0 = A_.translation();
    g.dp = B_.translation() - g.p0;
    g.r0 = Eigen::Quaterniond(A_.linear());
    g.r1 = Eigen::Quaterniond(B_.linear());
    if (g.r0.dot(g.r1) < 0) g.r1.coeffs() *= -1;  // slerp takes the short way; keep ω consistent
    const Eigen::AngleAxisd aa(g.r1 * g.r0.inverse());
    g.angle = aa.angle(), g.axis = aa.axis();
    if (g.angle > kPi()) g.angle -= 2 * kPi();
    // Trapezoid on s ∈ [0, 1]: ṡ ≤ min(v/|Δp|, ω/|Δθ|), s̈ likewise.
    lim = KinematicLimits{1e9, 1e9, 0.0};
    const double D = g.dp.norm(), A = std::abs(g.angle);
    if (D > 1e-12) lim.k_v = std::min(lim.k_v, req.v_max / D), lim.k_a = std::min(lim.k_a, req.a_max / D);
    if (A > 1e-12) lim.k_v = std::min(lim.k_v, req.w_max / A), lim.k_a = std::min(lim.k_a, req.wd_max / A);
    return D > 1e-12 || A > 1e-12;
  }

  enum class ToppBuild { Ok, Tracking, Infeasible };

  /// TOPP-RA timing (docs/time-laws.md §8, Cooperative carrying): per segment, IK knots uniform
  /// in σ (as many as the trapezoid would place, at least 4), tracked from q0 exactly as build()
  /// tracks its knots (continuation IK, limits, collision, branch), the joints a clamped cubic
  /// spline in σ (end slopes by one-sided 4-point differences), s = S + ℓ σ with ℓ the joint
  /// chord length; the TOPP grid is the knots, constraints at both ends and the middle of each
  /// interval. Tracking: a knot failed (c says why); Infeasible: `why`.
  static ToppBuild buildTopp(const CooperativeRequest& req, const CollisionModel& model, Checker& c,
                             const std::vector<Pose>& refs, const VecX& q0, CooperativeMotion& m, std::string& why) {
    m.n_ = static_cast<int>(q0.size());
    m.T_ref_object_ = c.T_ref_object;
    m.com_ = req.object.com;
    m.topp_ = true;
    std::vector<VecX> cols;  // a segment's first column repeats the previous segment's last
    VecX q = q0, qn;
    int grid_end = 0;  // last grid point so far
    double S = 0.0;
    for (std::size_t i = 0; i + 1 < refs.size(); ++i) {
      CooperativeMotion::Segment g;
      KinematicLimits lim;
      if (!geometry(req, refs[i], refs[i + 1], g, lim)) continue;
      const double T_trap = JointProfile::minimumTime(TimeLaw::Trapezoid, 0.0, 1.0, lim).duration();
      g.count = std::max(4, static_cast<int>(std::ceil(T_trap * req.knot_rate)));
      g.h = 1.0 / g.count;
      g.k0 = static_cast<int>(cols.size());
      g.g0 = grid_end;
      cols.push_back(q);
      double ell = 0.0;
      for (int k = 1; k <= g.count; ++k) {
        const Pose T = interpolate(g.p0, g.dp, g.r0, g.r1, k * g.h) * c.T_ref_object;
        if (!c.valid(T, q, qn, 0, true)) return ToppBuild::Tracking;
        if ((qn - q).cwiseAbs().maxCoeff() > req.max_joint_step) {
          c.last_failure = Checker::Failure::Branch;
          return ToppBuild::Tracking;
        }
        ell += (qn - q).norm();
        cols.push_back(qn);
        q = qn;
      }
      g.ell = ell > 1e-12 ? ell : 1.0;
      g.S = S;
      S += g.ell;
      grid_end += g.count;
      m.seg_.push_back(g);
    }
    if (m.seg_.empty()) return ToppBuild::Tracking;
    const int n = m.n_;
    m.Y_.resize(n, static_cast<Eigen::Index>(cols.size()));
    for (std::size_t k = 0; k < cols.size(); ++k) m.Y_.col(static_cast<Eigen::Index>(k)) = cols[k];
    m.M_ = MatX::Zero(n, m.Y_.cols());
    for (const auto& g : m.seg_) {
      const auto y = [&](int k) { return m.Y_.col(g.k0 + k); };
      const int N = g.count;
      const VecX d0 = (-11.0 * y(0) + 18.0 * y(1) - 9.0 * y(2) + 2.0 * y(3)) / (6.0 * g.h);
      const VecX d1 = (11.0 * y(N) - 18.0 * y(N - 1) + 9.0 * y(N - 2) - 2.0 * y(N - 3)) / (6.0 * g.h);
      clampedSpline(m.Y_, g.k0, N, g.h, m.M_, &d0, &d1);
    }
    for (const Pose& T : refs) m.T_ref_.push_back(T * c.T_ref_object);

    // The grid: one interval per knot interval.
    detail::ToppGrid G;
    std::vector<const RobotModel*> robots;
    for (int r = 0; r < model.robotCount(); ++r) robots.push_back(&model.robot(r));
    detail::setToppLimits(G, robots, req.topp_options);
    const int Mi = grid_end;
    const auto uM = static_cast<std::size_t>(Mi);
    G.setPoints({0.0, 0.5, 1.0});
    // q̈ = q' s̈ + q'' ṡ² is quadratic in s on an interval (q' quadratic, q'' and ṡ² linear):
    // exact at the three points, a little beyond them in between.
    G.accel_margin = kAccelMargin;
    // Torques at both ends only (as for one robot: the margin absorbs what lies between).
    G.torque_at = {1, 0, 1};
    for (std::vector<MatX>* v : {&G.D1, &G.D2, &G.A, &G.B, &G.C})
      for (MatX& mat : *v) mat.resize(n, Mi);
    G.s.assign(uM + 1, S);
    G.rest.assign(uM + 1, 0);
    G.curved.assign(uM, 1);
    G.xv.assign(uM, 0.0);
    G.ua.assign(uM, 0.0);
    G.ud.assign(uM, 0.0);
    if (req.topp_object_limits) G.u_abs.assign(uM, kInf());
    G.rest.back() = 1;
    CooperativeToppTerms terms(model, req);
    VecX qv(n), q1(n), q2(n);
    for (const auto& g : m.seg_) {
      G.rest[static_cast<std::size_t>(g.g0)] = 1;
      const double D = g.dp.norm(), Ang = std::abs(g.angle);
      for (int j = 0; j < g.count; ++j) {
        const int i = g.g0 + j, k = g.k0 + j;
        const auto ui = static_cast<std::size_t>(i);
        G.s[ui] = g.S + g.ell * (j * g.h);
        for (std::size_t p = 0; p < G.theta.size(); ++p) {
          if (p == 0 && j > 0) {  // the previous interval's right end (the spline is C² there)
            for (std::vector<MatX>* v : {&G.D1, &G.D2, &G.A, &G.B, &G.C}) (*v)[0].col(i) = (*v)[2].col(i - 1);
            continue;
          }
          const double u = G.theta[p] * g.h;
          m.splineAt(k, g.h, u, qv, q1, q2);
          G.D1[p].col(i) = q1 / g.ell;
          G.D2[p].col(i) = q2 / (g.ell * g.ell);
          if (G.torque_at[p] && !terms.eval(m, g, std::min(1.0, j * g.h + u), qv, G.D1[p].col(i), G.D2[p].col(i), G.A[p].col(i),
                          G.B[p].col(i), G.C[p].col(i))) {
            why = "the grasps cannot produce the object's wrench at s = " + num(g.S + g.ell * (j * g.h + u)) +
                  " (load distribution " + dynamics::toString(terms.dist.result().status) + ")";
            return ToppBuild::Infeasible;
          }
        }
        // Velocity: max |q'_j| over the interval (q_σ is quadratic in the offset u: its ends
        // and its vertex, where q_σσ = M_k (h − u)/h + M_k+1 u/h vanishes).
        double sv = kInf();
        for (int r = 0; r < n; ++r) {
          const double mk = m.M_(r, k), mk1 = m.M_(r, k + 1), h = g.h;
          const double c0 = (m.Y_(r, k + 1) - m.Y_(r, k)) / h - (mk1 - mk) * h / 6.0;
          auto slope = [&](double u) { return -mk * (h - u) * (h - u) / (2 * h) + mk1 * u * u / (2 * h) + c0; };
          double big = std::max(std::abs(slope(0.0)), std::abs(slope(h)));
          if (mk != mk1) {
            const double us = h * mk / (mk - mk1);
            if (us > 0.0 && us < h) big = std::max(big, std::abs(slope(us)));
          }
          big /= g.ell;
          if (big > 0.0) sv = std::min(sv, G.vmax[r] / big);
        }
        double xv = sv * sv;
        if (req.topp_object_limits) {
          // σ̇ = ṡ/ℓ: |Δp| σ̇ <= v_max, |Δθ| σ̇ <= w_max; s̈ likewise.
          double ua = kInf();
          if (D > 1e-12) xv = std::min(xv, std::pow(req.v_max * g.ell / D, 2)), ua = std::min(ua, req.a_max * g.ell / D);
          if (Ang > 1e-12)
            xv = std::min(xv, std::pow(req.w_max * g.ell / Ang, 2)), ua = std::min(ua, req.wd_max * g.ell / Ang);
          G.u_abs[ui] = ua;
        }
        G.xv[ui] = xv;
      }
    }
    ToppResult tr;
    detail::ToppPasses passes;
    if (!passes.run(G, tr)) {
      why = tr.message;
      return ToppBuild::Infeasible;
    }
    m.gs_ = G.s;
    m.gsd_ = tr.sd;
    m.gt_.assign(uM + 1, 0.0);
    for (std::size_t i = 0; i < uM; ++i) m.gt_[i + 1] = m.gt_[i] + 2.0 * (G.s[i + 1] - G.s[i]) / (tr.sd[i] + tr.sd[i + 1]);
    for (auto& g : m.seg_) {
      g.t0 = m.gt_[static_cast<std::size_t>(g.g0)];
      g.T = m.gt_[static_cast<std::size_t>(g.g0 + g.count)] - g.t0;
      m.t_.push_back(g.t0 + g.T);
    }
    return ToppBuild::Ok;
  }
  static double kInf() { return std::numeric_limits<double>::infinity(); }
  static constexpr double kAccelMargin = 0.9999;

  static bool coefficients(const CollisionModel& model, const CooperativeRequest& req, const CooperativeMotion& m,
                           double t, VecX& a, VecX& b, VecX& c, double& sd, double& sdd) {
    if (!m.topp_) throw std::invalid_argument("cooperativeToppCoefficients: the motion is not timed by TOPP-RA");
    if (m.n_ != model.dof()) throw std::invalid_argument("cooperativeToppCoefficients: the motion is not of this model");
    const CooperativeMotion::PathPoint p = m.locate(std::clamp(t, 0.0, m.duration()));
    sd = p.sd;
    sdd = p.sdd;
    const CooperativeMotion::Segment& g = m.seg_[p.seg];
    const int n = m.n_;
    VecX q(n), d1(n), d2(n);
    m.splineAt(p.k, g.h, p.u, q, d1, d2);
    d1 /= g.ell;
    d2 /= g.ell * g.ell;
    a.resize(n), b.resize(n), c.resize(n);
    CooperativeToppTerms terms(model, req);
    return terms.eval(m, g, m.sigma(p), q, d1, d2, a, b, c);
  }
};

// ---- dynamics -----------------------------------------------------------------------------

struct CooperativeDynamics::Impl {
  const CollisionModel& model;
  CooperativeRequest req;
  std::shared_ptr<const CooperativeMotion> motion;
  detail::CarrierTorques torques;
  dynamics::LoadDistributor dist;
  dynamics::Wrench total;
  Pose T = Pose::Identity();
  double scale = 1.0;

  Impl(const CollisionModel& m, const CooperativeRequest& r, std::shared_ptr<const CooperativeMotion> mo)
      : model(m), req(r), motion(std::move(mo)), torques(m, r.carriers, "CooperativeDynamics"),
        dist(detail::graspsOf(r.carriers)) {}
};

CooperativeDynamics::CooperativeDynamics(const CollisionModel& model, const CooperativeRequest& request,
                                         std::shared_ptr<const CooperativeMotion> motion)
    : impl_(std::make_unique<Impl>(model, request, std::move(motion))) {}
CooperativeDynamics::~CooperativeDynamics() = default;
int CooperativeDynamics::robotCount() const { return impl_->model.robotCount(); }
void CooperativeDynamics::setScale(double scale) { impl_->scale = scale; }
const dynamics::Wrench& CooperativeDynamics::total() const { return impl_->total; }
const dynamics::LoadSplit& CooperativeDynamics::split() const { return impl_->dist.result(); }
const Pose& CooperativeDynamics::objectPose() const { return impl_->T; }

void CooperativeDynamics::setTime(double t) {
  Impl& d = *impl_;
  dynamics::ObjectMotion m;
  d.motion->evaluateObject(t, d.scale, d.T, m);
  detail::splitObjectLoad(d.dist, d.req.carriers, d.req.object, d.T, m, d.req.g_world, d.total);
}

void CooperativeDynamics::prepare(double t, const Eigen::Ref<const VecX>&, const Eigen::Ref<const VecX>&,
                                  const Eigen::Ref<const VecX>&) {
  setTime(t);
}

void CooperativeDynamics::compute(int robot, const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& qd,
                                  const Eigen::Ref<const VecX>& qdd, Eigen::Ref<VecX> tau) {
  Impl& d = *impl_;
  d.torques.compute(d.model, d.dist, d.req.g_world, robot, q, qd, qdd, tau);
}

// ---- pipeline -----------------------------------------------------------------------------

struct CooperativeProblem::Impl {
  const CollisionModel& model;
  CooperativeRequest req;
  Checker c;
  PoseMap map;
  VecX q_start;
  Pose T_ref_start = Pose::Identity(), T_ref_goal = Pose::Identity();
  CooperativeResult setup_result;  // status Verified when ready
  std::shared_ptr<og::SimpleSetup> ss;
  std::chrono::steady_clock::time_point t_all;

  Impl(const CollisionModel& m, const CooperativeRequest& r) : model(m), req(r), c(m, req) {
    t_all = std::chrono::steady_clock::now();
    CooperativeResult& res = setup_result;
    res.status = PipelineStatus::Verified;
    c.T_ref_object = makePose(Mat3::Identity(), req.reference).inverse();  // ref_T_object
    T_ref_start = req.T_world_object_start * c.T_ref_object.inverse();
    T_ref_goal = req.T_world_object_goal * c.T_ref_object.inverse();

    // Start: the given joints must hold the grasps; their IK solution becomes the start.
    const auto t_ik = std::chrono::steady_clock::now();
    for (const CarrierSolver& s : c.solvers) {
      const Pose target = req.T_world_object_start * s.T_object_grasp;
      const Vec3 err = toolPose(*s.model, *s.kws, req.start.segment(s.offset, s.model->dof())).translation() -
                       target.translation();
      if (err.norm() > req.closure_tolerance) {
        for (int i = 0; i < model.robotCount(); ++i)
          if (model.robotOffset(i) == s.offset) res.robot = model.robotName(i);
        res.status = PipelineStatus::InvalidStart;
        res.message = "start: robot '" + res.robot + "' does not hold its grasp (" + std::to_string(err.norm()) + " m off)";
        return;
      }
    }
    if (!c.valid(req.T_world_object_start, req.start, q_start, 3)) {
      res.status = PipelineStatus::InvalidStart;
      res.robot = c.lastRobot();
      res.message = "start: " + (res.robot.empty() ? "" : "robot '" + res.robot + "' ") + c.lastReason();
      return;
    }
    c.q_canon_seed = q_start;
    // Goal: reported per robot (UnreachableGoal names the first robot that cannot reach).
    VecX q_goal;
    if (!c.valid(req.T_world_object_goal, q_start, q_goal, 20)) {
      res.robot = c.lastRobot();
      res.status = res.robot.empty() ? PipelineStatus::InvalidGoal : PipelineStatus::UnreachableGoal;
      res.message = "goal: " + (res.robot.empty() ? "" : "robot '" + res.robot + "' ") + c.lastReason();
      return;
    }
    res.times.ik = since(t_ik);

    // Space: SE2 when every carrier is a planar 2R arm in one plane.
    map.T_ref_start = T_ref_start;
    bool planar = true;
    const Vec3 n0 = model.robot(req.carriers[0].robot).T_world_base.linear().col(2);
    for (const CarrierSolver& s : c.solvers) {
      const Pose& B = s.model->T_world_base;
      planar = planar && s.planar && B.linear().col(2).cross(n0).norm() < 1e-9 &&
               std::abs(n0.dot(B.translation() - T_ref_start.translation())) < 1e-6;
    }
    map.space = planar ? ObjectSpace::SE2 : ObjectSpace::SE3;
    res.space = map.space;
    if (planar) {
      Mat3 R;
      const Vec3 x = n0.unitOrthogonal();
      R.col(0) = x, R.col(1) = n0.cross(x), R.col(2) = n0;
      map.T_W_plane = makePose(R, T_ref_start.translation());
    }

    ob::StateSpacePtr space;
    const double mg = req.bounds_margin;
    if (planar) {
      auto se2 = std::make_shared<ob::SE2StateSpace>();
      const Pose G = map.T_W_plane.inverse() * T_ref_goal;
      ob::RealVectorBounds b(2);
      b.setLow(0, std::min(0.0, G.translation().x()) - mg), b.setHigh(0, std::max(0.0, G.translation().x()) + mg);
      b.setLow(1, std::min(0.0, G.translation().y()) - mg), b.setHigh(1, std::max(0.0, G.translation().y()) + mg);
      se2->setBounds(b);
      space = se2;
    } else {
      auto se3 = std::make_shared<ob::SE3StateSpace>();
      ob::RealVectorBounds b(3);
      for (int a = 0; a < 3; ++a) {
        b.setLow(a, std::min(T_ref_start.translation()[a], T_ref_goal.translation()[a]) - mg);
        b.setHigh(a, std::max(T_ref_start.translation()[a], T_ref_goal.translation()[a]) + mg);
      }
      se3->setBounds(b);
      const Eigen::Quaterniond r0(T_ref_start.linear()), r1(T_ref_goal.linear());
      const double tilt = req.max_tilt;
      se3->setStateSamplerAllocator(
          [r0, r1, tilt](const ob::StateSpace* s) { return std::make_shared<TiltSampler>(s, r0, r1, tilt); });
      space = se3;
    }
    ss = std::make_shared<og::SimpleSetup>(space);
    const ob::SpaceInformationPtr si = ss->getSpaceInformation();
    ss->setStateValidityChecker(
        [this](const ob::State* s) { return c.valid(map.toPose(s) * c.T_ref_object, c.q_canon_seed, c.q_check); });
    si->setMotionValidator(std::make_shared<CoopMotionValidator>(si, c, map));
    ob::ScopedState<> start(space), goal(space);
    map.fromPose(T_ref_start, start.get());
    if (!map.fromPose(T_ref_goal, goal.get())) {
      res.status = PipelineStatus::UnreachableGoal;
      res.message = "goal: the object's goal pose leaves the planar arms' plane";
      ss.reset();
      return;
    }
    ss->setStartAndGoalStates(start, goal, 1e-9);
  }

  std::vector<Pose> refsOf(const og::PathGeometric& path) const {
    std::vector<Pose> refs;
    for (std::size_t i = 0; i < path.getStateCount(); ++i) refs.push_back(map.toPose(path.getState(i)));
    refs.front() = T_ref_start;
    refs.back() = T_ref_goal;
    return refs;
  }

  /// The time law's motion along refs: TOPP-RA when `topp` (falling back to the trapezoid, `note`
  /// says why), else the trapezoid; `used` receives "topp" or "trapezoid". Null when the
  /// trapezoid's IK knots cannot be tracked (c says why).
  std::shared_ptr<CooperativeMotion> timed(const std::vector<Pose>& refs, bool topp, std::string& used,
                                           std::string& note, bool trapezoid_fallback = true) {
    const double margin = c.creq.margin;
    c.creq.margin = 0.0;  // the knots check contact; the planning margin kept their chords clear
    auto motion = std::make_shared<CooperativeMotion>();
    bool built = false;
    used = "trapezoid";
    if (topp) {
      std::string why;
      const auto st = CooperativeBuilder::buildTopp(req, model, c, refs, q_start, *motion, why);
      if (st == CooperativeBuilder::ToppBuild::Ok) {
        built = true;
        used = "topp";
      } else {
        if (st == CooperativeBuilder::ToppBuild::Tracking)
          why = "IK knots: " + (c.lastRobot().empty() ? "" : "robot '" + c.lastRobot() + "' ") + c.lastReason();
        note = "TOPP-RA: " + why + "; the trapezoid law is used instead";
      }
    }
    if (!built && (!topp || trapezoid_fallback)) {
      motion = std::make_shared<CooperativeMotion>();
      built = CooperativeBuilder::build(req, c, refs, q_start, *motion);
    }
    c.creq.margin = margin;
    return built ? motion : nullptr;
  }

  // No timed motion: IK tracking between the knots failed (the checker says where).
  CooperativeResult untimed(CooperativeResult res) const {
    res.status = PipelineStatus::NoPath;
    res.message = "timed object path, between IK knots: " +
                  (c.lastRobot().empty() ? "" : "robot '" + c.lastRobot() + "' ") + c.lastReason();
    return res;
  }

  CooperativeResult finish(const og::PathGeometric& path, CooperativeResult res) {
    const std::vector<Pose> refs = refsOf(path);

    // Time law and knots.
    const auto t_law = std::chrono::steady_clock::now();
    std::shared_ptr<CooperativeMotion> motion = timed(refs, req.topp, res.time_law_used, res.time_law_note);
    if (!motion) {
      return untimed(std::move(res));
    }
    res.motion = motion;
    res.times.time_law = since(t_law);
    res.validity_checks = c.checks;

    // Verification and retiming by uniform time scaling (bisection on s; collision once, at the end).
    auto dyn_ptr = std::make_unique<CooperativeDynamics>(model, req, motion);
    auto verifyAt = [&](double scale, bool collision) {
      CooperativeDynamics& dyn = *dyn_ptr;
      dyn.setScale(scale);
      VerifyOptions o = req.verify;
      o.check_collision = collision;
      o.collision.object = objectPlacedByCarrier(req.carriers);
      for (int i = 0; i + 1 < motion->segmentCount(); ++i) o.boundary_times.push_back(motion->segmentEnd(i, scale));
      const TrajectorySampler sampler = [&](double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) {
        motion->evaluateJoints(t, scale, q, qd, qdd);
      };
      return verify(model, &dyn, sampler, motion->duration(scale), o);
    };
    const auto t_ver = std::chrono::steady_clock::now();
    VerificationReport rep = verifyAt(1.0, true);
    if (res.time_law_used == "topp" && (rep.count(Verdict::Collision) > 0 || rep.count(Verdict::PositionLimit) > 0)) {
      // The TOPP knots are not the trapezoid's: between them its motion collided or left a
      // joint range (no time scaling helps): the trapezoid's, as without --time-law topp.
      res.time_law_note = "TOPP-RA: its motion " +
                          std::string(rep.count(Verdict::Collision) > 0 ? "collides" : "leaves a joint range");
      if (rep.first_violation &&
          (rep.first_violation->kind == Verdict::Collision || rep.first_violation->kind == Verdict::PositionLimit))
        res.time_law_note += " (" + rep.first_violation->name + " at t = " + num(rep.first_violation->time) + " s)";
      res.time_law_note += "; the trapezoid law is used instead";
      std::string unused;
      motion = timed(refs, false, res.time_law_used, unused);
      if (!motion) {
        return untimed(std::move(res));
      }
      res.motion = motion;
      dyn_ptr = std::make_unique<CooperativeDynamics>(model, req, motion);
      rep = verifyAt(1.0, true);
    }
    res.times.verification = since(t_ver);
    double scale = 1.0;
    const auto t_ret = std::chrono::steady_clock::now();
    if (!rep.verified() && req.retime) {
      const bool timeable = rep.count(Verdict::Collision) == 0 && rep.count(Verdict::PositionLimit) == 0;
      if (!timeable) {
        res.retime_status = RetimeStatus::NotRetimable;
      } else {
        const double max_scale = req.retime_options.max_scale;
        double lo = 1.0, hi = std::min(2.0, max_scale);
        bool passed = false;
        for (;;) {  // doubling up to max_scale, which is itself tried
          if ((passed = verifyAt(hi, false).verified()) || hi >= max_scale) break;
          lo = hi;
          hi = std::min(2.0 * hi, max_scale);
        }
        if (!passed) {
          res.retime_status = RetimeStatus::Infeasible;
        } else {
          while ((hi - lo) / hi > req.retime_options.tolerance) {
            const double mid = 0.5 * (lo + hi);
            (verifyAt(mid, false).verified() ? hi : lo) = mid;
          }
          scale = hi;
          rep = verifyAt(scale, true);
          res.retime_status = rep.verified() ? RetimeStatus::Retimed : RetimeStatus::Infeasible;
        }
      }
    }
    res.times.retiming = since(t_ret);
    res.retime_factor = scale;
    CooperativeDynamics& dyn = *dyn_ptr;
    dyn.setScale(scale);
    // Object pose and grasp wrenches at the kept samples.
    const auto ns = rep.samples.t.size();
    res.grasp_wrench = MatX::Zero(6 * static_cast<Eigen::Index>(req.carriers.size()), static_cast<Eigen::Index>(ns));
    std::optional<std::pair<double, dynamics::LoadStatus>> unproducible;  // first sample the grasps cannot carry
    for (std::size_t i = 0; i < ns; ++i) {
      dyn.setTime(rep.samples.t[i]);
      res.object_pose.push_back(dyn.objectPose());
      if (dyn.split().status != dynamics::LoadStatus::Ok) {
        if (!unproducible) unproducible = std::make_pair(rep.samples.t[i], dyn.split().status);
        continue;
      }
      for (std::size_t k = 0; k < req.carriers.size(); ++k) {
        const auto r = static_cast<Eigen::Index>(6 * k), col = static_cast<Eigen::Index>(i);
        res.grasp_wrench.block<3, 1>(r, col) = dyn.split().grasp[k].f;
        res.grasp_wrench.block<3, 1>(r + 3, col) = dyn.split().grasp[k].m;
      }
    }
    res.status = rep.verified() ? PipelineStatus::Verified : PipelineStatus::InfeasibleAfterRetiming;
    if (!rep.verified() && rep.first_violation)
      res.message = std::string(toString(rep.first_violation->kind)) + " at t = " + num(rep.first_violation->time) +
                    " s: " + rep.first_violation->name;
    // Torques were computed without the object where the grasps cannot produce its wrench: such a
    // trajectory is not executable, whatever the verification says (SPEC §4).
    if (unproducible) {
      res.status = PipelineStatus::InfeasibleAfterRetiming;
      res.message = "the grasps cannot produce the object's wrench at t = " + num(unproducible->first) +
                    " s (load distribution " + dynamics::toString(unproducible->second) + ")";
    }
    res.report = std::move(rep);
    return res;
  }
};

bool cooperativeToppCoefficients(const CollisionModel& model, const CooperativeRequest& request,
                                 const CooperativeMotion& motion, double t, VecX& a, VecX& b, VecX& c, double& sd,
                                 double& sdd) {
  return CooperativeBuilder::coefficients(model, request, motion, t, a, b, c, sd, sdd);
}

CooperativeProblem::CooperativeProblem(const CollisionModel& model, const CooperativeRequest& request) {
  request.validate(model);
  impl_ = std::make_unique<Impl>(model, request);
}
CooperativeProblem::~CooperativeProblem() = default;
bool CooperativeProblem::ready() const { return impl_->ss != nullptr && impl_->setup_result.status == PipelineStatus::Verified; }
const CooperativeResult& CooperativeProblem::setupResult() const { return impl_->setup_result; }
const std::shared_ptr<og::SimpleSetup>& CooperativeProblem::setup() const { return impl_->ss; }
long CooperativeProblem::validityChecks() const { return impl_->c.checks; }
void CooperativeProblem::resetCounts() { impl_->c.checks = 0; }
std::shared_ptr<const CooperativeMotion> CooperativeProblem::timeLaw(const std::vector<Pose>& object_waypoints,
                                                                   bool topp, std::string* note) {
  if (object_waypoints.size() < 2) throw std::invalid_argument("CooperativeProblem::timeLaw: expected >= 2 waypoints");
  std::vector<Pose> refs;
  for (const Pose& T : object_waypoints) refs.push_back(T * impl_->c.T_ref_object.inverse());
  refs.front() = impl_->T_ref_start;
  refs.back() = impl_->T_ref_goal;
  std::string used, why;
  auto m = impl_->timed(refs, topp, used, why, false);
  if (note) *note = !m ? (why.empty() ? impl_->c.lastReason() : why) : "";
  return m;
}
CooperativeResult CooperativeProblem::finish(const og::PathGeometric& path) {
  CooperativeResult res = impl_->setup_result;
  res.status = PipelineStatus::NoPath;
  return impl_->finish(path, std::move(res));
}

CooperativeResult planCooperative(const CollisionModel& model, const CooperativeRequest& req) {
  const auto t_all = std::chrono::steady_clock::now();
  req.validate(model);
  const ompl::msg::LogLevel level = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  struct Restore {
    ompl::msg::LogLevel l;
    ~Restore() { ompl::msg::setLogLevel(l); }
  } restore{level};
  if (req.seed != 0) ompl::RNG::setSeed(req.seed);  // before any OMPL object of this query (docs/planning.md §Seeds)
  CooperativeProblem problem(model, req);
  CooperativeResult res = problem.setupResult();
  if (!problem.ready()) return res;
  og::SimpleSetup& ss = *problem.setup();
  ss.setPlanner(makeOmplPlanner(req.planner, ss.getSpaceInformation(), req.params));
  ss.setup();
  const auto t_plan = std::chrono::steady_clock::now();
  const ob::PlannerStatus st = ss.solve(req.time_limit);
  res.times.plan = since(t_plan);
  if (st != ob::PlannerStatus::EXACT_SOLUTION) {
    res.status = PipelineStatus::NoPath;
    res.message = "no object path within " + std::to_string(req.time_limit) + " s";
    res.validity_checks = problem.validityChecks();
    return res;
  }
  const auto t_simp = std::chrono::steady_clock::now();
  if (req.simplify) ss.simplifySolution();
  res.times.simplify = since(t_simp);
  const StageTimes times = res.times;
  res = problem.finish(ss.getSolutionPath());
  res.times.ik = times.ik, res.times.plan = times.plan, res.times.simplify = times.simplify;
  res.times.total = since(t_all);
  return res;
}

CooperativeRequest cooperativeRequestFromScene(const Scene& scene, const CollisionModel& model) {
  if (!scene.cooperative()) throw std::invalid_argument(scene.source + ": the object is not held by several robots");
  if (!scene.task.object || !scene.task.object->goal)
    throw std::invalid_argument(scene.source + ": task.object.goal: a cooperative scene needs the object's goal pose");
  const SceneObject& o = *scene.object;
  const ObjectTask& ot = *scene.task.object;
  CooperativeRequest r;
  for (const ObjectCarrier& k : o.carriers) {
    CooperativeCarrier c;
    c.robot = scene.robotIndex(k.robot);
    c.rigid = k.rigid;
    for (const auto& [name, T] : o.grasps)
      if (name == k.grasp) c.T_object_grasp = T;
    r.carriers.push_back(c);
  }
  // Verification moves the object with the first rigid carrier (the collision model's holder).
  // With ball grasps only, no carrier's joints fix the object's orientation, so verification
  // would be blind to the object's contacts between its checked states: with obstacles, refused.
  if (!objectPlacedByCarrier(r.carriers) && !scene.collision.obstacles.empty())
    throw std::invalid_argument(scene.source + ": object '" + o.name +
                                "': carried_by: every grasp is a ball grasp, so the object's collisions with the " +
                                std::to_string(scene.collision.obstacles.size()) +
                                " obstacle(s) cannot be verified between samples; make one grasp rigid");
  r.object = dynamics::RigidObject::fromScene(o);
  r.start = scene.start();
  if (ot.start) {
    r.T_world_object_start = *ot.start;
  } else {
    // From the start joints of the first rigid carrier (its tool fixes the object's pose).
    const auto it = std::find_if(r.carriers.begin(), r.carriers.end(), [](const CooperativeCarrier& k) { return k.rigid; });
    if (it == r.carriers.end())
      throw std::invalid_argument(scene.source + ": task.object.start: needed when every grasp is a ball grasp");
    const CooperativeCarrier& c = *it;
    const RobotModel& m = model.robot(c.robot);
    KinematicsWorkspace kws(m);
    r.T_world_object_start = dynamics::objectPoseFromGrasp(
        toolPose(m, kws, r.start.segment(model.robotOffset(c.robot), m.dof())), c.T_object_grasp);
  }
  r.T_world_object_goal = *ot.goal;
  r.reference = ot.reference;
  r.v_max = ot.v_max, r.a_max = ot.a_max, r.w_max = ot.w_max, r.wd_max = ot.wd_max;
  const PlannerSettings& p = scene.task.planner;
  r.planner = p.name;
  r.params = p.params;
  r.seed = static_cast<std::uint32_t>(p.seed);
  r.time_limit = p.time_limit;
  r.simplify = p.simplify;
  r.verify.sample_rate = scene.task.time_law.sample_rate;
  // Knots at least as dense as the output samples (the splines between knots close the chain
  // only approximately; at 1 kHz to ~1e-9 m, docs/cooperative.md).
  r.knot_rate = std::max(r.knot_rate, r.verify.sample_rate);
  return r;
}

}  // namespace coplan::planner
