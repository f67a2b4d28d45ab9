#pragma once
// Newton-Euler for several states at once (rneaBatch): the recursion of rneaImpl
// (newton_euler.cpp, thesis 2.25-2.39) with every scalar replaced by a SIMD batch of L states,
// one state per lane. The kernel is compiled once per instruction set (rnea_batch_<isa>.cpp,
// each with its own compiler flags) and newton_euler.cpp picks the best one the CPU has at
// run time, so the library runs on any x86-64 and uses AVX2 or AVX-512 where present.
//
// The kernel files see only this header's plain structs and raw pointers, never Eigen or the
// standard containers: an inline function those files instantiated with AVX instructions could
// otherwise be the copy the linker keeps for the whole program (one definition rule), and
// crash a CPU without AVX. The batch types and math come from xsimd (Debian libxsimd-dev).

namespace coplan::dynamics::detail {

/// Constants of joint j for the batch kernel (newton_euler.cpp fills them from the model and
/// the workspace; the workspace's external wrenches included).
struct BatchJoint {
  double theta = 0.0, r = 0.0, d = 0.0;  ///< MDH θ_j, r_j (offsets), d_j
  double ca = 1.0, sa = 0.0;             ///< cos α_j, sin α_j
  int alpha = 4;                          ///< JointConstants::Alpha as int (4 = general)
  int revolute = 1;
  double mass = 0.0;
  double ms[3] = {0.0, 0.0, 0.0};         ///< M_j c_j in R_j
  double J[6] = {0, 0, 0, 0, 0, 0};       ///< inertia about O_j: xx, xy, xz, yy, yz, zz
  double f_ext[3] = {0, 0, 0}, m_ext[3] = {0, 0, 0};
  double coulomb = 0.0, viscous = 0.0, rotor = 0.0;
};

/// One call: K states of an n-joint robot. q, qd, qdd: column k (state k) starts at
/// q + k * ld_q (column-major n x K with outer stride ld); tau likewise.
struct BatchArgs {
  int n = 0;
  long K = 0;
  const double* q = nullptr;
  const double* qd = nullptr;
  const double* qdd = nullptr;
  double* tau = nullptr;
  long ld_q = 0, ld_qd = 0, ld_qdd = 0, ld_tau = 0;
  const BatchJoint* joints = nullptr;
  double vd0[3] = {0, 0, 0};  ///< V̇_0 = -g in R_0
  bool friction = true, rotor_inertia = true, external = true;
  double* scratch = nullptr;  ///< kBatchScratchPerJoint * kMaxLanes doubles per joint
};

constexpr int kMaxLanes = 8;              ///< AVX-512: 8 doubles
constexpr int kBatchScratchPerJoint = 11;  ///< per lane: q, q̇, q̈, cos θ, sin θ, F (3), Mo (3)

void rneaBatchSse2(const BatchArgs& a);
void rneaBatchAvx2(const BatchArgs& a);
void rneaBatchAvx512(const BatchArgs& a);

}  // namespace coplan::dynamics::detail
