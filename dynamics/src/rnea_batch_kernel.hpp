#pragma once
// The batch Newton-Euler kernel (rnea_batch.hpp), a template on the xsimd batch type. Included
// only by the per-instruction-set files; everything here has internal linkage.

#include <xsimd/xsimd.hpp>

#include "rnea_batch.hpp"

namespace coplan::dynamics::detail {
namespace {

template <class B>
struct V3 {
  B x, y, z;
};
template <class B>
inline V3<B> operator+(const V3<B>& a, const V3<B>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class B>
inline V3<B> cross(const V3<B>& a, const V3<B>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class B>
inline V3<B> broadcast(const double* v) {
  return {B(v[0]), B(v[1]), B(v[2])};
}

// The plane rotations of toParent / toChild in newton_euler.cpp, lane by lane.
template <class B>
inline V3<B> toParent(const BatchJoint& c, const B& ct, const B& st, const V3<B>& v) {
  const B x = ct * v.x - st * v.y;
  const B y = st * v.x + ct * v.y;
  switch (c.alpha) {
    case 0: return {x, y, v.z};
    case 1: return {x, -v.z, y};
    case 2: return {x, v.z, -y};
    case 3: return {x, -y, -v.z};
    default: return {x, B(c.ca) * y - B(c.sa) * v.z, B(c.sa) * y + B(c.ca) * v.z};
  }
}
template <class B>
inline V3<B> toChild(const BatchJoint& c, const B& ct, const B& st, const V3<B>& v) {
  B y, z;
  switch (c.alpha) {
    case 0: y = v.y, z = v.z; break;
    case 1: y = v.z, z = -v.y; break;
    case 2: y = -v.z, z = v.y; break;
    case 3: y = -v.y, z = -v.z; break;
    default: y = B(c.ca) * v.y + B(c.sa) * v.z, z = B(c.ca) * v.z - B(c.sa) * v.y;
  }
  return {ct * v.x + st * y, ct * y - st * v.x, z};
}
// Symmetric inertia (xx, xy, xz, yy, yz, zz) times a vector.
template <class B>
inline V3<B> symMul(const double* J, const V3<B>& v) {
  return {B(J[0]) * v.x + B(J[1]) * v.y + B(J[2]) * v.z, B(J[1]) * v.x + B(J[3]) * v.y + B(J[4]) * v.z,
          B(J[2]) * v.x + B(J[4]) * v.y + B(J[5]) * v.z};
}
// (j-1)P_j [2.4]
template <class B>
inline V3<B> origin(const BatchJoint& c, const B& q) {
  const B r = c.revolute ? B(c.r) : B(c.r) + q;
  return {B(c.d), B(-c.sa) * r, B(c.ca) * r};
}

// Scratch per joint and lane: q, q̇, q̈ (gathered), cos θ, sin θ, F, Mo.
constexpr int kFields = 11;
static_assert(kFields == kBatchScratchPerJoint, "scratch layout of rnea_batch.hpp");

template <class B>
void rneaBatchKernel(const BatchArgs& a) {
  constexpr long L = static_cast<long>(B::size);
  static_assert(L <= kMaxLanes, "kMaxLanes");
  const int n = a.n;
  double* const S = a.scratch;
  auto slot = [S](int j, int field) { return S + (static_cast<long>(j) * kFields + field) * L; };
  alignas(64) double out[kMaxLanes];
  for (long k0 = 0; k0 < a.K; k0 += L) {
    // Gather the block's states, one per lane (the last state repeated past the end).
    for (long l = 0; l < L; ++l) {
      const long k = k0 + l < a.K ? k0 + l : a.K - 1;
      const double* q = a.q + k * a.ld_q;
      const double* qd = a.qd + k * a.ld_qd;
      const double* qdd = a.qdd + k * a.ld_qdd;
      for (int j = 0; j < n; ++j) {
        slot(j, 0)[l] = q[j];
        slot(j, 1)[l] = qd[j];
        slot(j, 2)[l] = qdd[j];
      }
    }
    // Forward recursion [2.27-2.34]; body 0 at rest with V̇_0 = -g.
    V3<B> w{B(0.0), B(0.0), B(0.0)}, wd = w, vd = broadcast<B>(a.vd0);
    for (int j = 0; j < n; ++j) {
      const BatchJoint& c = a.joints[j];
      const B q = B::load_unaligned(slot(j, 0)), qd = B::load_unaligned(slot(j, 1)),
              qdd = B::load_unaligned(slot(j, 2));
      const B theta = c.revolute ? B(c.theta) + q : B(c.theta);
      const auto sc = xsimd::sincos(theta);
      const B st = sc.first, ct = sc.second;
      const V3<B> P = origin(c, q);
      const V3<B> w_in = toChild(c, ct, st, w);                                     // [2.28]
      V3<B> vd_j = toChild(c, ct, st, vd + cross(wd, P) + cross(w, cross(w, P)));  // [2.31-2.32]
      V3<B> wd_j = toChild(c, ct, st, wd);
      V3<B> w_j;
      if (c.revolute) {
        w_j = {w_in.x, w_in.y, w_in.z + qd};                            // [2.29]
        wd_j = wd_j + V3<B>{qd * w_in.y, -(qd * w_in.x), qdd};           // [2.30]
      } else {
        w_j = w_in;
        const B qd2 = qd + qd;
        vd_j = vd_j + V3<B>{qd2 * w_in.y, -(qd2 * w_in.x), qdd};         // [2.32]
      }
      const V3<B> ms = broadcast<B>(c.ms);
      const B m(c.mass);
      const V3<B> F = V3<B>{m * vd_j.x, m * vd_j.y, m * vd_j.z} + cross(wd_j, ms) + cross(w_j, cross(w_j, ms));  // [2.33]
      const V3<B> Mo = symMul(c.J, wd_j) + cross(w_j, symMul(c.J, w_j)) + cross(ms, vd_j);                    // [2.34]
      ct.store_unaligned(slot(j, 3));
      st.store_unaligned(slot(j, 4));
      F.x.store_unaligned(slot(j, 5));
      F.y.store_unaligned(slot(j, 6));
      F.z.store_unaligned(slot(j, 7));
      Mo.x.store_unaligned(slot(j, 8));
      Mo.y.store_unaligned(slot(j, 9));
      Mo.z.store_unaligned(slot(j, 10));
      w = w_j;
      wd = wd_j;
      vd = vd_j;
    }
    // Backward recursion [2.35-2.39].
    V3<B> f_next{B(0.0), B(0.0), B(0.0)}, m_next = f_next;
    for (int j = n - 1; j >= 0; --j) {
      const BatchJoint& c = a.joints[j];
      V3<B> f{B::load_unaligned(slot(j, 5)), B::load_unaligned(slot(j, 6)), B::load_unaligned(slot(j, 7))};
      V3<B> m{B::load_unaligned(slot(j, 8)), B::load_unaligned(slot(j, 9)), B::load_unaligned(slot(j, 10))};
      if (a.external) {
        f = f + broadcast<B>(c.f_ext);
        m = m + broadcast<B>(c.m_ext);
      }
      if (j + 1 < n) {
        const BatchJoint& cc = a.joints[j + 1];
        const B ct = B::load_unaligned(slot(j + 1, 3)), st = B::load_unaligned(slot(j + 1, 4));
        const V3<B> f_child = toParent(cc, ct, st, f_next);                                   // [2.36]
        f = f + f_child;
        m = m + toParent(cc, ct, st, m_next) + cross(origin(cc, B::load_unaligned(slot(j + 1, 0))), f_child);  // [2.38]
      }
      B tau = c.revolute ? m.z : f.z;  // [2.39]
      if (a.friction && (c.coulomb != 0.0 || c.viscous != 0.0)) {
        const B qd = B::load_unaligned(slot(j, 1));
        const B sign = xsimd::select(qd > B(0.0), B(1.0), B(0.0)) - xsimd::select(qd < B(0.0), B(1.0), B(0.0));
        tau = tau + B(c.coulomb) * sign + B(c.viscous) * qd;
      }
      if (a.rotor_inertia && c.rotor != 0.0) tau = tau + B(c.rotor) * B::load_unaligned(slot(j, 2));
      tau.store_aligned(out);
      for (long l = 0; l < L && k0 + l < a.K; ++l) a.tau[(k0 + l) * a.ld_tau + j] = out[l];
      f_next = f;
      m_next = m;
    }
  }
}

}  // namespace
}  // namespace coplan::dynamics::detail
