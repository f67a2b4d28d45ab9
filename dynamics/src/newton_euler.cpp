#include "coplan/dynamics/newton_euler.hpp"

#include <cmath>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>

#include "rnea_batch.hpp"

namespace coplan::dynamics {

namespace {

void checkSize(const RobotModel& model, const Workspace& ws, Eigen::Index size, const char* what) {
  if (size != model.dof())
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(model.dof()) +
                                " values for robot '" + model.name + "', got " + std::to_string(size));
  if (static_cast<int>(ws.body.size()) != model.dof())
    throw std::invalid_argument("dynamics workspace was built for a robot with " + std::to_string(ws.body.size()) +
                                " joints, robot '" + model.name + "' has " + std::to_string(model.dof()));
}

inline double sign(double x) { return (x > 0.0) - (x < 0.0); }

// Rotation R = Rot(x, α) Rot(z, θ) of (j-1)T_j [2.4] applied as two plane rotations.
// toParent: (j-1)v = R · jv; toChild: jv = jA_(j-1) · (j-1)v = Rᵀ · (j-1)v.
inline Vec3 toParent(const JointConstants& c, double ct, double st, const Vec3& v) {
  const double x = ct * v.x() - st * v.y();
  const double y = st * v.x() + ct * v.y();
  switch (c.alpha) {
    case JointConstants::Alpha::Zero: return Vec3(x, y, v.z());
    case JointConstants::Alpha::PlusHalfPi: return Vec3(x, -v.z(), y);
    case JointConstants::Alpha::MinusHalfPi: return Vec3(x, v.z(), -y);
    case JointConstants::Alpha::Pi: return Vec3(x, -y, -v.z());
    default: return Vec3(x, c.ca * y - c.sa * v.z(), c.sa * y + c.ca * v.z());
  }
}
inline Vec3 toChild(const JointConstants& c, double ct, double st, const Vec3& v) {
  double y, z;
  switch (c.alpha) {
    case JointConstants::Alpha::Zero: y = v.y(), z = v.z(); break;
    case JointConstants::Alpha::PlusHalfPi: y = v.z(), z = -v.y(); break;
    case JointConstants::Alpha::MinusHalfPi: y = -v.z(), z = v.y(); break;
    case JointConstants::Alpha::Pi: y = -v.y(), z = -v.z(); break;
    default: y = c.ca * v.y() + c.sa * v.z(), z = -c.sa * v.y() + c.ca * v.z();
  }
  return Vec3(ct * v.x() + st * y, -st * v.x() + ct * y, z);
}
// Symmetric 3x3 times vector, reading the upper triangle only.
inline Vec3 symMul(const Mat3& J, const Vec3& v) {
  return Vec3(J(0, 0) * v.x() + J(0, 1) * v.y() + J(0, 2) * v.z(),
              J(0, 1) * v.x() + J(1, 1) * v.y() + J(1, 2) * v.z(),
              J(0, 2) * v.x() + J(1, 2) * v.y() + J(2, 2) * v.z());
}

// (j-1)T_j of every body into the workspace: cos/sin θ, rotation and origin [2.4].
void linkTransforms(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q) {
  for (int j = 0; j < model.dof(); ++j) {
    const Joint& joint = model.joints[j];
    const JointConstants& c = ws.constants[j];
    BodyState& b = ws.body[j];
    const double theta = joint.revolute() ? joint.theta + q[j] : joint.theta;
    const double r = joint.revolute() ? joint.r : joint.r + q[j];
    b.st = std::sin(theta);
    b.ct = std::cos(theta);
    b.p_prev_this = Vec3(joint.d, -r * c.sa, r * c.ca);
    b.R_prev_this << b.ct, -b.st, 0.0, c.ca * b.st, c.ca * b.ct, -c.sa, c.sa * b.st, c.sa * b.ct, c.ca;
  }
}

}  // namespace

Workspace::Workspace(const RobotModel& model)
    : body(model.dof()),
      tau(VecX::Zero(model.dof())),
      mass(MatX::Zero(model.dof(), model.dof())),
      h(VecX::Zero(model.dof())),
      llt(model.dof()),
      c_mass(model.dof()),
      c_ms(model.dof()),
      c_j(model.dof()) {
  // rneaBatch: the joint table (BatchJoint, trivially copyable, built in place on each call)
  // followed by the kernel's lanes.
  const std::size_t table = (sizeof(detail::BatchJoint) + sizeof(double) - 1) / sizeof(double);
  batch.assign(static_cast<std::size_t>(model.dof()) *
                   (table + static_cast<std::size_t>(detail::kBatchScratchPerJoint * detail::kMaxLanes)),
               0.0);
  // A default LLT has an indeterminate status (UBSan: invalid ComputationInfo on a move):
  // factor the identity once so every member of a moved or copied workspace is initialised.
  llt.compute(MatX::Identity(model.dof(), model.dof()));
  constants.resize(model.joints.size());
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    const Joint& joint = model.joints[j];
    double ca = std::cos(joint.alpha), sa = std::sin(joint.alpha);
    using A = JointConstants::Alpha;
    A kind = A::General;
    constexpr double kTol = 1e-12;
    if (std::abs(sa) < kTol && ca > 0.0) kind = A::Zero, ca = 1.0, sa = 0.0;
    else if (std::abs(sa) < kTol) kind = A::Pi, ca = -1.0, sa = 0.0;
    else if (std::abs(ca) < kTol && sa > 0.0) kind = A::PlusHalfPi, ca = 0.0, sa = 1.0;
    else if (std::abs(ca) < kTol) kind = A::MinusHalfPi, ca = 0.0, sa = -1.0;
    constants[j].ca = ca;
    constants[j].sa = sa;
    constants[j].alpha = kind;
    constants[j].ms = joint.inertial.mass * joint.inertial.com;
  }
  clearExternalWrenches();
}

void Workspace::clearExternalWrenches() {
  for (auto& b : body) {
    b.f_ext.setZero();
    b.m_ext.setZero();
  }
}

void Workspace::addExternalWrench(int j, const Vec3& f, const Vec3& m_at_p, const Vec3& p) {
  if (j < 1 || j > static_cast<int>(body.size()))
    throw std::out_of_range("addExternalWrench: body " + std::to_string(j) + " outside [1, " +
                            std::to_string(body.size()) + "]");
  body[j - 1].f_ext += f;
  body[j - 1].m_ext += m_at_p + p.cross(f);  // moment moved to O_j (SPEC §3)
}

namespace {

// Newton-Euler core; `external` selects whether the workspace's external wrenches act.
const VecX& rneaImpl(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                     const Eigen::Ref<const VecX>& qd, const Eigen::Ref<const VecX>& qdd, const Vec3& g_world,
                     const Options& options, bool external) {
  const int n = model.dof();

  // The recursion state (ω, ω̇, V̇, f, m) lives in locals; ws.body keeps only what the backward
  // pass needs from the forward one, stored once per body and never reloaded along the
  // dependency chain.

  // Forward recursion [2.27-2.34]; body 0 is at rest with V̇_0 = -g (in R_0).
  Vec3 w_prev = Vec3::Zero(), wd_prev = Vec3::Zero();
  Vec3 vd_prev = -(model.T_world_base.linear().transpose() * g_world);
  for (int j = 0; j < n; ++j) {
    const Joint& joint = model.joints[j];
    const JointConstants& c = ws.constants[j];
    const bool revolute = joint.revolute();
    const double theta = revolute ? joint.theta + q[j] : joint.theta;
    const double r = revolute ? joint.r : joint.r + q[j];
    const double st = std::sin(theta), ct = std::cos(theta);
    const Vec3 P(joint.d, -r * c.sa, r * c.ca);  // (j-1)P_j [2.4]
    const Vec3 w_in = toChild(c, ct, st, w_prev);  // [2.28]
    // U_(j-1) P_j = ω̇ × P + ω × (ω × P)  [2.31-2.32]
    Vec3 vd = toChild(c, ct, st, vd_prev + wd_prev.cross(P) + w_prev.cross(w_prev.cross(P)));
    Vec3 wd = toChild(c, ct, st, wd_prev);
    Vec3 w;
    if (revolute) {
      // ω_j = ω_in + q̇ a [2.29]; ω̇_j = A ω̇_(j-1) + q̈ a + ω_in × q̇ a [2.30], a = z
      w = Vec3(w_in.x(), w_in.y(), w_in.z() + qd[j]);
      wd += Vec3(qd[j] * w_in.y(), -qd[j] * w_in.x(), qdd[j]);
    } else {
      w = w_in;
      vd += Vec3(2.0 * qd[j] * w_in.y(), -2.0 * qd[j] * w_in.x(), qdd[j]);  // [2.32]
    }
    const Mat3& J = joint.inertial.inertia_origin;
    const Vec3 F = joint.inertial.mass * vd + wd.cross(c.ms) + w.cross(w.cross(c.ms));  // [2.33]
    const Vec3 Mo = symMul(J, wd) + w.cross(symMul(J, w)) + c.ms.cross(vd);            // [2.34]
    BodyState& b = ws.body[j];
    b.st = st;
    b.ct = ct;
    b.p_prev_this = P;
    b.F = F;
    b.Mo = Mo;
    w_prev = w;
    wd_prev = wd;
    vd_prev = vd;
  }

  // Backward recursion [2.35-2.39]; f_next, m_next: the wrench of body j+1 (R_(j+1) axes).
  Vec3 f_next = Vec3::Zero(), m_next = Vec3::Zero();
  for (int j = n - 1; j >= 0; --j) {
    const BodyState& b = ws.body[j];
    Vec3 f = b.F, m = b.Mo;
    if (external) {
      f += b.f_ext;
      m += b.m_ext;
    }
    if (j + 1 < n) {
      const BodyState& ch = ws.body[j + 1];
      const JointConstants& cc = ws.constants[j + 1];
      const Vec3 f_child = toParent(cc, ch.ct, ch.st, f_next);  // jA_(j+1) (j+1)f_(j+1)
      f += f_child;                                            // [2.36]
      m += toParent(cc, ch.ct, ch.st, m_next) + ch.p_prev_this.cross(f_child);  // [2.38]
    }
    const Joint& joint = model.joints[j];
    double tau = joint.revolute() ? m.z() : f.z();  // [2.39]
    if (options.friction) tau += joint.coulomb * sign(qd[j]) + joint.viscous * qd[j];
    if (options.rotor_inertia) tau += joint.rotor_inertia * qdd[j];
    ws.tau[j] = tau;
    f_next = f;
    m_next = m;
  }
  return ws.tau;
}

}  // namespace

const VecX& rnea(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                 const Eigen::Ref<const VecX>& qd, const Eigen::Ref<const VecX>& qdd, const Vec3& g_world,
                 const Options& options) {
  checkSize(model, ws, q.size(), "rnea (q)");
  checkSize(model, ws, qd.size(), "rnea (qd)");
  checkSize(model, ws, qdd.size(), "rnea (qdd)");
  return rneaImpl(model, ws, q, qd, qdd, g_world, options, true);
}

namespace {

using BatchKernel = void (*)(const detail::BatchArgs&);

BatchKernel batchKernel(SimdIsa isa) {
#ifdef COPLAN_RNEA_BATCH_X86
  switch (isa) {
    case SimdIsa::Sse2: return detail::rneaBatchSse2;
    case SimdIsa::Avx2: return detail::rneaBatchAvx2;
    case SimdIsa::Avx512: return detail::rneaBatchAvx512;
    default: return nullptr;
  }
#else
  (void)isa;
  return nullptr;
#endif
}

SimdIsa detectBestIsa() {
#ifdef COPLAN_RNEA_BATCH_X86
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")) return SimdIsa::Avx512;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return SimdIsa::Avx2;
  return SimdIsa::Sse2;
#else
  return SimdIsa::Scalar;
#endif
}

}  // namespace

// COPLAN_SIMD=scalar|sse2|avx2|avx512 narrows the choice (to compare kernels end to end, or to
// rule one out); a set the CPU lacks, or an unknown name, leaves the detected one.
SimdIsa chosenIsa() {
  const SimdIsa detected = detectBestIsa();
  const char* env = std::getenv("COPLAN_SIMD");
  if (!env) return detected;
  const std::string v(env);
  for (const SimdIsa isa : {SimdIsa::Scalar, SimdIsa::Sse2, SimdIsa::Avx2, SimdIsa::Avx512})
    if (v == simdIsaName(isa) && static_cast<int>(isa) <= static_cast<int>(detected) &&
        (isa == SimdIsa::Scalar || batchKernel(isa)))
      return isa;
  return detected;
}

SimdIsa bestSimdIsa() {
  static const SimdIsa best = chosenIsa();
  return best;
}

bool simdIsaAvailable(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::Best:
    case SimdIsa::Scalar: return true;
    default: break;
  }
  if (!batchKernel(isa)) return false;
  static const SimdIsa detected = detectBestIsa();
  return static_cast<int>(isa) <= static_cast<int>(detected);
}

const char* simdIsaName(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::Best: return "best";
    case SimdIsa::Scalar: return "scalar";
    case SimdIsa::Sse2: return "sse2";
    case SimdIsa::Avx2: return "avx2";
    case SimdIsa::Avx512: return "avx512";
  }
  return "?";
}

void rneaBatch(const RobotModel& model, Workspace& ws, const Eigen::Ref<const MatX>& Q,
               const Eigen::Ref<const MatX>& Qd, const Eigen::Ref<const MatX>& Qdd, Eigen::Ref<MatX> Tau,
               const Vec3& g_world, const Options& options, SimdIsa isa) {
  const int n = model.dof();
  checkSize(model, ws, Q.rows(), "rneaBatch (Q rows)");
  checkSize(model, ws, Qd.rows(), "rneaBatch (Qd rows)");
  checkSize(model, ws, Qdd.rows(), "rneaBatch (Qdd rows)");
  checkSize(model, ws, Tau.rows(), "rneaBatch (Tau rows)");
  const Eigen::Index K = Q.cols();
  if (Qd.cols() != K || Qdd.cols() != K || Tau.cols() != K)
    throw std::invalid_argument("rneaBatch: Q, Qd, Qdd and Tau must have the same number of columns (" +
                                std::to_string(K) + ", " + std::to_string(Qd.cols()) + ", " +
                                std::to_string(Qdd.cols()) + ", " + std::to_string(Tau.cols()) + ")");
  if (isa == SimdIsa::Best) isa = bestSimdIsa();
  if (!simdIsaAvailable(isa))
    throw std::invalid_argument(std::string("rneaBatch: instruction set ") + simdIsaName(isa) +
                                " is not available on this machine or in this build");
  if (K == 0) return;
  const BatchKernel kernel = batchKernel(isa);
  if (!kernel || n == 0) {
    for (Eigen::Index k = 0; k < K; ++k)
      Tau.col(k) = rneaImpl(model, ws, Q.col(k), Qd.col(k), Qdd.col(k), g_world, options, true);
    return;
  }
  const std::size_t table = (sizeof(detail::BatchJoint) + sizeof(double) - 1) / sizeof(double);
  detail::BatchJoint* joints = new (ws.batch.data()) detail::BatchJoint[static_cast<std::size_t>(n)];
  for (int j = 0; j < n; ++j) {
    const Joint& joint = model.joints[static_cast<std::size_t>(j)];
    const JointConstants& c = ws.constants[static_cast<std::size_t>(j)];
    const BodyState& b = ws.body[static_cast<std::size_t>(j)];
    detail::BatchJoint& t = joints[j];
    t.theta = joint.theta;
    t.r = joint.r;
    t.d = joint.d;
    t.ca = c.ca;
    t.sa = c.sa;
    t.alpha = static_cast<int>(c.alpha);
    t.revolute = joint.revolute() ? 1 : 0;
    t.mass = joint.inertial.mass;
    const Mat3& J = joint.inertial.inertia_origin;
    const double Jv[6] = {J(0, 0), J(0, 1), J(0, 2), J(1, 1), J(1, 2), J(2, 2)};
    for (int i = 0; i < 3; ++i) {
      t.ms[i] = c.ms[i];
      t.f_ext[i] = b.f_ext[i];
      t.m_ext[i] = b.m_ext[i];
    }
    for (int i = 0; i < 6; ++i) t.J[i] = Jv[i];
    t.coulomb = joint.coulomb;
    t.viscous = joint.viscous;
    t.rotor = joint.rotor_inertia;
  }
  detail::BatchArgs a;
  a.n = n;
  a.K = static_cast<long>(K);
  a.q = Q.data();
  a.qd = Qd.data();
  a.qdd = Qdd.data();
  a.tau = Tau.data();
  a.ld_q = static_cast<long>(Q.outerStride());
  a.ld_qd = static_cast<long>(Qd.outerStride());
  a.ld_qdd = static_cast<long>(Qdd.outerStride());
  a.ld_tau = static_cast<long>(Tau.outerStride());
  a.joints = joints;
  const Vec3 vd0 = -(model.T_world_base.linear().transpose() * g_world);
  for (int i = 0; i < 3; ++i) a.vd0[i] = vd0[i];
  a.friction = options.friction;
  a.rotor_inertia = options.rotor_inertia;
  a.external = true;
  a.scratch = ws.batch.data() + static_cast<std::size_t>(n) * table;
  kernel(a);
}

const MatX& massMatrix(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                       const Options& options) {
  checkSize(model, ws, q.size(), "massMatrix (q)");
  const int n = model.dof();
  linkTransforms(model, ws, q);
  // Composite bodies C_j ∪ ... ∪ C_n in R_j: mass, first moment, inertia about O_j.
  for (int j = 0; j < n; ++j) {
    const Inertial& in = model.joints[j].inertial;
    ws.c_mass[j] = in.mass;
    ws.c_ms[j] = in.mass * in.com;
    ws.c_j[j] = in.inertia_origin;
  }
  for (int j = n - 1; j >= 1; --j) {
    const BodyState& b = ws.body[j];
    const JointConstants& c = ws.constants[j];
    const Vec3& p = b.p_prev_this;
    const double m = ws.c_mass[j];
    const Vec3 ms = toParent(c, b.ct, b.st, ws.c_ms[j]);  // R MS
    ws.c_mass[j - 1] += m;
    ws.c_ms[j - 1] += ms + m * p;
    // J about O_(j-1) of a body known about O_j:
    // R J Rᵀ + M (|p|² I − p pᵀ) + 2 (p·R MS) I − (R MS) pᵀ − p (R MS)ᵀ.
    Mat3 RJ;
    for (int k = 0; k < 3; ++k) RJ.col(k) = toParent(c, b.ct, b.st, ws.c_j[j].col(k));
    Mat3 RJRt;
    for (int k = 0; k < 3; ++k) RJRt.col(k) = toParent(c, b.ct, b.st, RJ.row(k).transpose());
    Mat3& Jp = ws.c_j[j - 1];
    Jp += RJRt - m * p * p.transpose() - ms * p.transpose() - p * ms.transpose();
    Jp.diagonal().array() += m * p.squaredNorm() + 2.0 * p.dot(ms);
  }
  const Vec3 z = Vec3::UnitZ();
  for (int i = 0; i < n; ++i) {
    // Wrench at O_i needed to give composite body i a unit acceleration of joint i, all else at rest.
    Vec3 f, m;
    if (model.joints[i].revolute()) {
      f = z.cross(ws.c_ms[i]);
      m = ws.c_j[i] * z;
    } else {
      f = ws.c_mass[i] * z;
      m = ws.c_ms[i].cross(z);
    }
    ws.mass(i, i) = (model.joints[i].revolute() ? m.z() : f.z()) +
                    (options.rotor_inertia ? model.joints[i].rotor_inertia : 0.0);
    for (int k = i - 1; k >= 0; --k) {
      const BodyState& b = ws.body[k + 1];
      const JointConstants& c = ws.constants[k + 1];
      f = toParent(c, b.ct, b.st, f);
      m = toParent(c, b.ct, b.st, m) + b.p_prev_this.cross(f);
      const double v = model.joints[k].revolute() ? m.z() : f.z();
      ws.mass(k, i) = v;
      ws.mass(i, k) = v;
    }
  }
  return ws.mass;
}

const VecX& gravityVector(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                          const Vec3& g_world) {
  checkSize(model, ws, q.size(), "gravityVector (q)");
  ws.h.setZero();
  return rneaImpl(model, ws, q, ws.h, ws.h, g_world, Options{false, false}, false);
}

const VecX& coriolisVector(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                           const Eigen::Ref<const VecX>& qd) {
  checkSize(model, ws, q.size(), "coriolisVector (q)");
  checkSize(model, ws, qd.size(), "coriolisVector (qd)");
  ws.h.setZero();
  return rneaImpl(model, ws, q, qd, ws.h, Vec3::Zero(), Options{false, false}, false);
}

void forwardDynamics(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                     const Eigen::Ref<const VecX>& qd, const Eigen::Ref<const VecX>& tau, Eigen::Ref<VecX> qdd,
                     const Vec3& g_world, const Options& options) {
  checkSize(model, ws, q.size(), "forwardDynamics (q)");
  checkSize(model, ws, qd.size(), "forwardDynamics (qd)");
  checkSize(model, ws, tau.size(), "forwardDynamics (tau)");
  checkSize(model, ws, qdd.size(), "forwardDynamics (qdd)");
  // Bias torques C q̇ + Q + Γ_e + friction: Newton-Euler with q̈ = 0 [2.17].
  ws.h.setZero();
  rneaImpl(model, ws, q, qd, ws.h, g_world, options, true);
  ws.h = tau - ws.tau;
  massMatrix(model, ws, q, options);
  ws.llt.compute(ws.mass);
  if (ws.llt.info() != Eigen::Success)
    throw std::runtime_error("forwardDynamics: inertia matrix of robot '" + model.name + "' is not positive definite");
  ws.llt.solveInPlace(ws.h);
  qdd = ws.h;
}

double totalEnergy(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                   const Eigen::Ref<const VecX>& qd, const Vec3& g_world, const Options& options) {
  checkSize(model, ws, qd.size(), "totalEnergy (qd)");
  massMatrix(model, ws, q, options);  // also fills the link transforms
  ws.h.noalias() = ws.mass * qd;
  const double kinetic = 0.5 * qd.dot(ws.h);
  const Vec3 g_base = model.T_world_base.linear().transpose() * g_world;
  double potential = 0.0;
  Pose T_base_link = Pose::Identity();
  for (int j = 0; j < model.dof(); ++j) {
    T_base_link = T_base_link * makePose(ws.body[j].R_prev_this, ws.body[j].p_prev_this);
    const Inertial& in = model.joints[j].inertial;
    potential -= in.mass * g_base.dot(T_base_link * in.com);
  }
  return kinetic + potential;
}

RobotModel withPayload(const RobotModel& model, double mass, const Vec3& com_tool, const Mat3& inertia_com_tool) {
  if (model.joints.empty()) throw std::invalid_argument("withPayload: robot has no joints");
  RobotModel out = model;
  Inertial& last = out.joints.back().inertial;
  const Mat3 R = model.T_flange_tool.linear();
  const Inertial payload = Inertial::fromCom(mass, model.T_flange_tool * com_tool, R * inertia_com_tool * R.transpose());
  const double total = last.mass + payload.mass;
  // Khalil's parameters add: M, MS and the inertia about the common origin O_n.
  last.com = total > 0.0 ? Vec3((last.mass * last.com + payload.mass * payload.com) / total) : Vec3::Zero();
  last.inertia_origin += payload.inertia_origin;
  last.mass = total;
  return out;
}

}  // namespace coplan::dynamics
