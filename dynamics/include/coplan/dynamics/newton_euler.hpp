#pragma once
// Recursive Newton-Euler inverse dynamics in Khalil's form (SPEC §3, thesis 2.25-2.39), the
// Lagrange-form terms built on it (mass matrix, Coriolis/centrifugal and gravity vectors) and
// forward dynamics [2.16-2.22]. All functions take the immutable RobotModel and a Workspace
// built once from it, and allocate nothing per call.

#include <vector>

#include <Eigen/Cholesky>

#include "coplan/geometry/robot_model.hpp"

namespace coplan::dynamics {

/// Standard gravity in the world frame (z up), m/s^2.
inline Vec3 standardGravity() { return Vec3(0.0, 0.0, -9.81); }

/// Terms that the user may switch off (for comparisons with models that lack them).
struct Options {
  bool friction = true;       ///< Coulomb Fs sign(qd) + viscous Fv qd   [2.39 completed]
  bool rotor_inertia = true;  ///< Ia qdd
};

/// Per-body state kept between the passes, vectors of body j in its frame R_j. The velocities,
/// accelerations and joint wrenches of the recursion live in locals (rnea), not here.
struct BodyState {
  double ct = 1.0, st = 0.0;  ///< cos, sin of θ_j (offset + q_j for a revolute joint)
  Vec3 p_prev_this;  ///< (j-1)P_j, origin of R_j in R_(j-1)
  Vec3 F, Mo;        ///< inertial wrench [2.33-2.34], forward pass to backward pass
  Vec3 f_ext, m_ext; ///< wrench body j exerts on its environment, moment about O_j
  Mat3 R_prev_this;  ///< rotation of (j-1)T_j (massMatrix, totalEnergy only); jA_(j-1) is its transpose
};

/// Constants of joint j cached when the workspace is built: cos α_j, sin α_j, MS_j = M_j c_j.
struct JointConstants {
  double ca = 1.0, sa = 0.0;
  /// α is 0, +π/2, −π/2 or π (to 1e-12): the x rotation is then a signed permutation. An int,
  /// not a char type, so that reading it does not alias every store of the recursion.
  enum class Alpha : int { Zero, PlusHalfPi, MinusHalfPi, Pi, General } alpha = Alpha::Zero;
  Vec3 ms = Vec3::Zero();
};

struct Workspace {
  explicit Workspace(const RobotModel& model);
  std::vector<BodyState> body;
  std::vector<JointConstants> constants;  ///< from the model the workspace was built for
  VecX tau;      ///< result of rnea, size n
  MatX mass;     ///< result of massMatrix, n x n
  VecX h;        ///< scratch: bias torques
  Eigen::LLT<MatX> llt;
  // Composite-inertia scratch for massMatrix.
  std::vector<double> c_mass;
  std::vector<Vec3> c_ms;
  std::vector<Mat3> c_j;
  std::vector<double> batch;  ///< scratch of rneaBatch (joint table, lanes of the recursion)

  /// Removes all external wrenches.
  void clearExternalWrenches();
  /// Wrench (force f, moment m_P about point p) that body j (1..n) exerts on its environment,
  /// all in R_j axes, p from O_j. Stored as a moment about O_j: m_O = m_P + p x f.
  void addExternalWrench(int body, const Vec3& f, const Vec3& m_at_p, const Vec3& p);
};

/// Γ = RNEA(q, q̇, q̈) with gravity g_world (world frame) and the workspace's external wrenches.
/// Result in ws.tau (also returned). Sizes must equal model.dof().
const VecX& rnea(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                 const Eigen::Ref<const VecX>& qd, const Eigen::Ref<const VecX>& qdd,
                 const Vec3& g_world = standardGravity(), const Options& options = {});

/// Instruction sets rneaBatch can run on. Best: the widest this CPU has (AVX-512, AVX2 with FMA,
/// SSE2 on any x86-64; Scalar elsewhere).
enum class SimdIsa { Best, Scalar, Sse2, Avx2, Avx512 };
/// The instruction set Best stands for on this machine: the widest it has, or a narrower one
/// named by the environment variable COPLAN_SIMD (scalar, sse2, avx2, avx512), read once.
SimdIsa bestSimdIsa();
/// Whether rneaBatch can use `isa` here (this CPU has it and the library was built with it).
bool simdIsaAvailable(SimdIsa isa);
/// "scalar", "sse2", "avx2", "avx512" ("best" for Best).
const char* simdIsaName(SimdIsa isa);

/// Γ for K states at once: column k of Tau (n x K) is rnea(Q.col(k), Qd.col(k), Qdd.col(k)),
/// the same recursion with one state per SIMD lane (2, 4 or 8 states per instruction), equal to
/// rnea's to rounding (FMA contraction and xsimd's sin/cos, within 1 ulp of glibc's). Gravity,
/// options and the workspace's external wrenches as in rnea, the same for every column.
/// Allocates nothing once the workspace exists. `isa` must be available (simdIsaAvailable);
/// Scalar runs rnea column by column.
void rneaBatch(const RobotModel& model, Workspace& ws, const Eigen::Ref<const MatX>& Q,
               const Eigen::Ref<const MatX>& Qd, const Eigen::Ref<const MatX>& Qdd, Eigen::Ref<MatX> Tau,
               const Vec3& g_world = standardGravity(), const Options& options = {},
               SimdIsa isa = SimdIsa::Best);

/// Joint-space inertia matrix A(q), symmetric positive definite, by the composite rigid body
/// algorithm in Khalil's notation; includes rotor inertias when options.rotor_inertia.
/// Result in ws.mass (also returned).
const MatX& massMatrix(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                       const Options& options = {});

/// Gravity vector Q(q) (no external wrench, no friction). Uses ws.tau.
const VecX& gravityVector(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                          const Vec3& g_world = standardGravity());

/// Coriolis and centrifugal torques C(q, q̇) q̇ (no gravity, no friction, no external wrench).
const VecX& coriolisVector(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                           const Eigen::Ref<const VecX>& qd);

/// Direct dynamic model q̈ = A⁻¹ (Γ − C q̇ − Q − Γ_e − Γ_friction) [2.17], with the workspace's
/// external wrenches. Writes qdd.
void forwardDynamics(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                     const Eigen::Ref<const VecX>& qd, const Eigen::Ref<const VecX>& tau,
                     Eigen::Ref<VecX> qdd, const Vec3& g_world = standardGravity(),
                     const Options& options = {});

/// Kinetic plus potential energy (rotor energy included when options.rotor_inertia), J.
double totalEnergy(const RobotModel& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                   const Eigen::Ref<const VecX>& qd, const Vec3& g_world = standardGravity(),
                   const Options& options = {});

/// A copy of `model` whose last body also carries a rigid payload: mass, centre of mass in
/// the grasp (tool) frame, inertia about that centre of mass in tool axes.
RobotModel withPayload(const RobotModel& model, double mass, const Vec3& com_tool, const Mat3& inertia_com_tool);

}  // namespace coplan::dynamics
