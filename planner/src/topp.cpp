// TOPP-RA (Pham & Pham, IEEE T-RO 2018) on the planned polyline (topp.hpp, docs/time-laws.md).
#include "coplan/planner/topp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "coplan/dynamics/newton_euler.hpp"

namespace coplan::planner {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One bound on s̈ = u as a function of x = ṡ²: u <= g + e x (an upper row) or u >= g + e x (a
// lower row). The controllable set is the projection on x of {(u, x) : all rows}; by
// Fourier-Motzkin, exactly the x with g_l + e_l x <= g_h + e_h x for every lower l, upper h.
struct Row {
  double g = 0.0, e = 0.0;
};

// Rows of one stage and the bounds on x alone. Fixed capacity, reused.
struct Stage {
  std::vector<Row> up, lo;
  double xl = 0.0, xu = kInf;
  bool infeasible = false;
  double u_scale = 0.0;  // |u| bound of the kinematic rows: rows with a negligible u term use it

  void reset(double x_lo, double x_hi, double u_bound) {
    up.clear();
    lo.clear();
    xl = x_lo;
    xu = x_hi;
    infeasible = false;
    u_scale = u_bound;
  }
  // α u + β x <= γ.
  void add(double alpha, double beta, double gamma) {
    const double mag = std::abs(beta) + std::abs(gamma) + 1.0;
    if (std::abs(alpha) * u_scale <= 1e-13 * mag) {
      // The u term cannot matter beyond rounding: β x <= γ − |α| u_scale (conservative).
      const double r = gamma - std::abs(alpha) * u_scale;
      if (beta > 0.0) {
        xu = std::min(xu, r / beta);
      } else if (beta < 0.0) {
        xl = std::max(xl, r / beta);
      } else if (r < -1e-12 * mag) {
        infeasible = true;
      }
      return;
    }
    (alpha > 0.0 ? up : lo).push_back({gamma / alpha, -beta / alpha});
  }
  // [xl, xu]: the projection on x. False when empty.
  bool project(double& x_lo, double& x_hi) const {
    double a = xl, b = xu;
    if (infeasible) return false;
    for (const Row& h : up)
      for (const Row& l : lo) {
        const double p = l.e - h.e, r = h.g - l.g;  // p x <= r
        const double tiny = 1e-14 * (std::abs(l.e) + std::abs(h.e));
        if (p > tiny) {
          b = std::min(b, r / p);
        } else if (p < -tiny) {
          a = std::max(a, r / p);
        } else if (r < -1e-12 * (std::abs(h.g) + std::abs(l.g) + 1.0)) {
          return false;
        }
      }
    x_lo = a;
    x_hi = b;
    return a <= b + 1e-10 * (1.0 + std::abs(b));
  }
  // The largest u at a given x, and the smallest; for the forward pass.
  void uRange(double x, double& u_lo, double& u_hi) const {
    u_hi = kInf;
    u_lo = -kInf;
    for (const Row& h : up) u_hi = std::min(u_hi, h.g + h.e * x);
    for (const Row& l : lo) u_lo = std::max(u_lo, l.g + l.e * x);
  }
};

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

const char* toString(ToppStatus s) {
  switch (s) {
    case ToppStatus::Ok: return "ok";
    case ToppStatus::Infeasible: return "infeasible";
  }
  return "?";
}

void ToppOptions::validate() const {
  auto unit = [](double v, const char* what) {
    if (!(v > 0.0 && v <= 1.0))
      throw std::invalid_argument(std::string("ToppOptions: ") + what + " must be in (0, 1], got " + num(v));
  };
  unit(velocity_scaling, "velocity_scaling");
  unit(acceleration_scaling, "acceleration_scaling");
  unit(torque_margin, "torque_margin");
  if (grid_intervals < 1 || grid_intervals > 1000000)
    throw std::invalid_argument("ToppOptions: grid_intervals must be in [1, 1e6], got " + std::to_string(grid_intervals));
  if (min_segment_intervals < 2 || min_segment_intervals > 1000000)
    throw std::invalid_argument("ToppOptions: min_segment_intervals must be in [2, 1e6] (the path speed is 0 at both "
                                "ends of a segment), got " + std::to_string(min_segment_intervals));
}

struct ToppSolver::Impl {
  std::vector<RobotModel> robots;
  std::vector<dynamics::Workspace> ws;
  std::vector<int> offset, size;
  std::vector<VecX> zeros;  // per robot
  Vec3 g = Vec3::Zero();
  ToppOptions opt;
  int n = 0;
  VecX vmax, amax, dmax, tmax, fs, fv;  // stacked; scaled limits

  // Path: distinct consecutive points, segments between them.
  MatX P;                      // n x points
  std::vector<int> wp_point;   // waypoint -> point
  std::vector<double> seg_len, seg_xv, seg_ua, seg_ud, seg_ud_rest;
  MatX D;                      // n x segments, unit directions
  std::vector<double> local;   // scratch: grid of one segment
  // Grid: M + 1 points, M intervals.
  std::vector<double> s;
  std::vector<int> iseg;       // segment of interval i
  std::vector<int> point_knot; // point -> grid index
  std::vector<int> gpoint;     // grid index -> point, or -1
  std::vector<double> xhi;     // velocity bound per grid point (0 at rest points)
  MatX Q;                      // n x (M + 1)
  MatX Al, Bl, Cl, Ar, Br, Cr; // n x M: torque coefficients at both ends of each interval
  std::vector<double> Kl, Ku, x;
  Stage stage;
  std::vector<double> knot_t;
  MatX knot_qd;
  ToppResult res;

  void coefficients(const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& d, Eigen::Ref<VecX> a,
                    Eigen::Ref<VecX> b, Eigen::Ref<VecX> c);
  void buildStage(int i);
  void solve(const std::vector<VecX>& waypoints);
  void fail(const std::string& why) {
    res.status = ToppStatus::Infeasible;
    res.message = why;
  }
};

void ToppSolver::Impl::coefficients(const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& d,
                                    Eigen::Ref<VecX> a, Eigen::Ref<VecX> b, Eigen::Ref<VecX> c) {
  dynamics::Options no_friction;
  no_friction.friction = false;  // friction is bounded separately (buildStage)
  const Vec3 g0 = Vec3::Zero();
  for (std::size_t r = 0; r < robots.size(); ++r) {
    const int o = offset[r], m = size[r];
    const auto qr = q.segment(o, m);
    const auto dr = d.segment(o, m);
    c.segment(o, m) = dynamics::rnea(robots[r], ws[r], qr, zeros[r], zeros[r], g, no_friction);     // Q(q)
    a.segment(o, m) = dynamics::rnea(robots[r], ws[r], qr, zeros[r], dr, g0, no_friction);         // A(q) d
    b.segment(o, m) = dynamics::rnea(robots[r], ws[r], qr, dr, zeros[r], g0, no_friction);         // C(q, d) d
  }
}

// Rows of interval i (s_i → s_{i+1}) in (u, x_i), given the controllable set K_{i+1}.
void ToppSolver::Impl::buildStage(int i) {
  const auto iu = static_cast<std::size_t>(i);
  const int k = iseg[iu];
  const auto ku = static_cast<std::size_t>(k);
  const double delta = s[iu + 1] - s[iu];
  const bool rest_next = xhi[iu + 1] == 0.0;
  const double ua = seg_ua[ku], ud = rest_next ? seg_ud_rest[ku] : seg_ud[ku];
  stage.reset(0.0, xhi[iu], std::max(ua, ud));
  stage.up.push_back({ua, 0.0});
  stage.lo.push_back({-ud, 0.0});
  // x_{i+1} = x + 2 Δ u ∈ [Kl_{i+1}, Ku_{i+1}].
  const double h = 0.5 / delta;
  stage.up.push_back({Ku[iu + 1] * h, -h});
  stage.lo.push_back({Kl[iu + 1] * h, -h});
  if (!opt.torque) return;
  const double xbar = seg_xv[ku];
  const double sx = std::sqrt(xbar);
  for (int j = 0; j < n; ++j) {
    const double dj = D(j, k);
    const double T = opt.torque_margin * tmax[j];
    // Friction f = Fs sign(q̇) + Fv q̇ with q̇ = d ṡ: 0 at rest, else sign(d) (Fs + Fv |d| ṡ), and
    // 0 <= ṡ = sqrt(x) <= (x + x̄)/(2 sqrt(x̄)) (tangent of the concave root): f lies between 0
    // and sign(d) (φ x + ψ), both linear in x.
    double phi_up = 0.0, psi_up = 0.0, phi_lo = 0.0, psi_lo = 0.0;
    if (dj != 0.0 && (fs[j] != 0.0 || fv[j] != 0.0)) {
      const double phi = fv[j] * std::abs(dj) / (2.0 * sx), psi = fs[j] + fv[j] * std::abs(dj) * 0.5 * sx;
      if (dj > 0.0) {
        phi_up = phi, psi_up = psi;
      } else {
        phi_lo = -phi, psi_lo = -psi;
      }
    }
    // Left end: Γ = A u + B x + C + f.
    const double A = Al(j, i), B = Bl(j, i), C = Cl(j, i);
    stage.add(A, B + phi_up, T - C - psi_up);
    stage.add(-A, -(B + phi_lo), T + C + psi_lo);
    // Right end: x_{i+1} = x + 2 Δ u.
    const double A2 = Ar(j, i), B2 = Br(j, i), C2 = Cr(j, i);
    stage.add(A2 + 2.0 * delta * (B2 + phi_up), B2 + phi_up, T - C2 - psi_up);
    stage.add(-(A2 + 2.0 * delta * (B2 + phi_lo)), -(B2 + phi_lo), T + C2 + psi_lo);
  }
}

void ToppSolver::Impl::solve(const std::vector<VecX>& W) {
  res.status = ToppStatus::Ok;
  res.message.clear();
  if (W.empty()) throw std::invalid_argument("TOPP-RA: no waypoints");
  for (std::size_t w = 0; w < W.size(); ++w) {
    if (W[w].size() != n)
      throw std::invalid_argument("TOPP-RA: waypoint " + std::to_string(w) + " has " + std::to_string(W[w].size()) +
                                  " joints, expected " + std::to_string(n));
    if (!W[w].allFinite()) throw std::invalid_argument("TOPP-RA: waypoint " + std::to_string(w) + " is not finite");
  }
  // Distinct consecutive points.
  P.resize(n, static_cast<Eigen::Index>(W.size()));
  wp_point.resize(W.size());
  int npts = 0;
  for (std::size_t w = 0; w < W.size(); ++w) {
    if (npts == 0 || (W[w] - P.col(npts - 1)).norm() > 1e-12) P.col(npts++) = W[w];
    wp_point[w] = npts - 1;
  }
  const int nseg = npts - 1;
  const auto useg = static_cast<std::size_t>(std::max(0, nseg));
  seg_len.resize(useg);
  seg_xv.resize(useg);
  seg_ua.resize(useg);
  seg_ud.resize(useg);
  seg_ud_rest.resize(useg);
  D.resize(n, std::max(0, nseg));
  double L = 0.0;
  for (int k = 0; k < nseg; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    D.col(k) = P.col(k + 1) - P.col(k);
    seg_len[ku] = D.col(k).norm();
    D.col(k) /= seg_len[ku];
    L += seg_len[ku];
    // Unit-arc-length limits: |d_j| ṡ <= v_j, |d_j| s̈ <= a_j speeding up, <= d_j braking. Into
    // rest the verifier checks the last instant (q̇ = 0) against a_max: min(a, d) there.
    double sv = kInf, sa = kInf, sd = kInf, sr = kInf;
    for (int j = 0; j < n; ++j) {
      const double dj = std::abs(D(j, k));
      if (dj == 0.0) continue;
      sv = std::min(sv, vmax[j] / dj);
      sa = std::min(sa, amax[j] / dj);
      sd = std::min(sd, dmax[j] / dj);
      sr = std::min(sr, std::min(amax[j], dmax[j]) / dj);
    }
    seg_xv[ku] = sv * sv;
    seg_ua[ku] = sa;
    seg_ud[ku] = sd;
    seg_ud_rest[ku] = sr;
  }

  // Grid: per grid point its segment (that of the interval starting there; the last segment
  // for the end) and, for the points of the polyline, the point index.
  s.clear();
  iseg.clear();
  gpoint.clear();
  point_knot.resize(static_cast<std::size_t>(npts));
  s.push_back(0.0);
  gpoint.push_back(0);
  point_knot[0] = 0;
  double S0 = 0.0;
  for (int k = 0; k < nseg; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const double len = seg_len[ku];
    const int m = std::max(opt.min_segment_intervals,
                           static_cast<int>(std::ceil(opt.grid_intervals * len / L - 1e-9)));
    local.clear();
    for (int p = 1; p < m; ++p) local.push_back(len * p / m);
    // Kinematic switching points (speeding up ends, braking starts, or where they meet): with
    // them on the grid a segment limited by k_v and k_a alone gets the exact minimum-time
    // profile (the trapezoid / actuator law), not a grid approximation of it.
    const double xv = seg_xv[ku], ua = seg_ua[ku], ud = seg_ud[ku];
    const double sa = xv / (2.0 * ua), sb = len - xv / (2.0 * ud);
    if (sa < sb) {
      local.push_back(sa);
      local.push_back(sb);
    } else {
      local.push_back(len * ud / (ua + ud));
    }
    std::sort(local.begin(), local.end());
    double prev = 0.0;
    const double gap = 1e-6 * len;
    for (const double v : local) {
      if (v - prev < gap || len - v < gap) continue;
      iseg.push_back(k);  // interval ending at this point
      s.push_back(S0 + v);
      gpoint.push_back(-1);
      prev = v;
    }
    iseg.push_back(k);
    S0 += len;
    s.push_back(S0);
    gpoint.push_back(k + 1);
    point_knot[static_cast<std::size_t>(k + 1)] = static_cast<int>(s.size()) - 1;
  }
  const int M = static_cast<int>(s.size()) - 1;
  const auto uM = static_cast<std::size_t>(M);

  // Configurations and velocity bounds at the grid points; rest at every point of the polyline.
  Q.resize(n, M + 1);
  xhi.assign(uM + 1, 0.0);
  for (int i = 0; i <= M; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (gpoint[ui] >= 0) {
      Q.col(i) = P.col(gpoint[ui]);  // exact, at rest
      continue;
    }
    const int k = iseg[ui];
    const double sk = s[static_cast<std::size_t>(point_knot[static_cast<std::size_t>(k)])];
    Q.col(i) = P.col(k) + (s[ui] - sk) * D.col(k);
    xhi[ui] = seg_xv[static_cast<std::size_t>(k)];
  }

  // Torque coefficients at both ends of every interval.
  if (opt.torque && M > 0) {
    Al.resize(n, M), Bl.resize(n, M), Cl.resize(n, M), Ar.resize(n, M), Br.resize(n, M), Cr.resize(n, M);
    for (int i = 0; i < M; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const int k = iseg[ui];
      if (i > 0 && iseg[ui - 1] == k) {
        Al.col(i) = Ar.col(i - 1), Bl.col(i) = Br.col(i - 1), Cl.col(i) = Cr.col(i - 1);
      } else {
        coefficients(Q.col(i), D.col(k), Al.col(i), Bl.col(i), Cl.col(i));
      }
      coefficients(Q.col(i + 1), D.col(k), Ar.col(i), Br.col(i), Cr.col(i));
    }
  }

  // Backward pass: controllable sets K_i = [Kl_i, Ku_i] of x_i = ṡ_i², K_M = {0}.
  Kl.assign(uM + 1, 0.0);
  Ku.assign(uM + 1, 0.0);
  for (int i = M - 1; i >= 0; --i) {
    const auto ui = static_cast<std::size_t>(i);
    buildStage(i);
    double lo = 0.0, hi = 0.0;
    if (!stage.project(lo, hi)) {
      fail("no admissible path speed at s = " + num(s[ui]) + " (of " + num(L) + ", segment " +
           std::to_string(iseg[ui] + 1) + "): the torque limits (margin " + num(opt.torque_margin) +
           ") cannot be met there, even at rest");
      break;
    }
    lo = std::max(0.0, lo);
    hi = std::max(lo, std::min(hi, xhi[ui]));
    Kl[ui] = lo;
    Ku[ui] = hi;
  }
  if (res.status == ToppStatus::Ok && M > 0 && Kl[0] > 1e-9 * (1.0 + Ku[0]))
    fail("the path cannot start from rest within the torque limits");

  // Forward pass: greedy largest s̈ keeping x_{i+1} controllable.
  x.assign(uM + 1, 0.0);
  if (res.status == ToppStatus::Ok) {
    for (int i = 0; i < M; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      buildStage(i);
      double u_lo, u_hi;
      stage.uRange(x[ui], u_lo, u_hi);
      const double u = std::max(u_hi, u_lo);  // u_hi < u_lo only by rounding (x_i ∈ K_i)
      double xn = x[ui] + 2.0 * (s[ui + 1] - s[ui]) * u;
      xn = std::clamp(xn, Kl[ui + 1], Ku[ui + 1]);
      x[ui + 1] = std::max(0.0, xn);
      if (x[ui] == 0.0 && x[ui + 1] == 0.0) {
        fail("the path speed stays 0 at s = " + num(s[ui]) + ": the torque limits hold the robot there");
        break;
      }
    }
  }

  res.s.assign(s.begin(), s.end());
  res.sd.resize(uM + 1);
  res.sd_max.resize(uM + 1);
  for (std::size_t i = 0; i <= uM; ++i) {
    res.sd[i] = std::sqrt(x[i]);
    res.sd_max[i] = std::sqrt(Ku[i]);
  }
  if (res.status != ToppStatus::Ok) {
    res.trajectory = Trajectory();
    return;
  }

  // Knots: t_{i+1} = t_i + 2 Δ / (ṡ_i + ṡ_{i+1}), q̇ = d ṡ, constant q̈ = d s̈ between.
  knot_t.resize(uM + 1);
  knot_qd.resize(n, M + 1);
  knot_t[0] = 0.0;
  for (int i = 0; i <= M; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (res.sd[ui] == 0.0) {
      knot_qd.col(i).setZero();
    } else {
      knot_qd.col(i) = D.col(iseg[std::min(ui, uM - 1)]) * res.sd[ui];
    }
    if (i < M) knot_t[ui + 1] = knot_t[ui] + 2.0 * (s[ui + 1] - s[ui]) / (res.sd[ui] + res.sd[ui + 1]);
  }
  std::vector<int>& wk = point_knot;  // reuse: waypoint knots into wp_point
  for (std::size_t w = 0; w < W.size(); ++w) wp_point[w] = wk[static_cast<std::size_t>(wp_point[w])];
  res.trajectory.assignPiecewiseQuadratic(knot_t, Q, knot_qd, wp_point);
}

ToppSolver::ToppSolver(std::vector<RobotModel> robots, const Vec3& g_world, const ToppOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  if (robots.empty()) throw std::invalid_argument("ToppSolver: no robot");
  Impl& m = *impl_;
  m.robots = std::move(robots);
  m.g = g_world;
  m.opt = options;
  for (const RobotModel& r : m.robots) {
    m.ws.emplace_back(r);
    m.offset.push_back(m.n);
    m.size.push_back(r.dof());
    m.zeros.push_back(VecX::Zero(r.dof()));
    m.n += r.dof();
  }
  m.vmax.resize(m.n), m.amax.resize(m.n), m.dmax.resize(m.n), m.tmax.resize(m.n), m.fs.resize(m.n), m.fv.resize(m.n);
  int j = 0;
  for (const RobotModel& r : m.robots)
    for (const Joint& joint : r.joints) {
      const JointLimits& l = joint.limits;
      if (!(l.v_max > 0.0) || !(l.a_max > 0.0) || !(l.effort_max > 0.0) || !(l.d_max >= 0.0))
        throw std::invalid_argument("ToppSolver: " + r.name + "/" + joint.name +
                                    ": v_max, a_max and effort_max must be positive");
      m.vmax[j] = l.v_max * options.velocity_scaling;
      m.amax[j] = l.a_max * options.acceleration_scaling;
      m.dmax[j] = (l.d_max > 0.0 ? l.d_max : l.a_max) * options.acceleration_scaling;
      m.tmax[j] = l.effort_max;
      m.fs[j] = std::abs(joint.coulomb);
      m.fv[j] = std::abs(joint.viscous);
      ++j;
    }
  m.stage.up.reserve(static_cast<std::size_t>(4 * m.n + 4));
  m.stage.lo.reserve(static_cast<std::size_t>(4 * m.n + 4));
}

ToppSolver::~ToppSolver() = default;
ToppSolver::ToppSolver(ToppSolver&&) noexcept = default;
ToppSolver& ToppSolver::operator=(ToppSolver&&) noexcept = default;

const ToppResult& ToppSolver::solve(const std::vector<VecX>& waypoints) {
  impl_->solve(waypoints);
  return impl_->res;
}
const ToppResult& ToppSolver::result() const { return impl_->res; }
int ToppSolver::dof() const { return impl_->n; }
const ToppOptions& ToppSolver::options() const { return impl_->opt; }

ToppResult parameterizeTopp(const std::vector<RobotModel>& robots, const std::vector<VecX>& waypoints,
                            const Vec3& g_world, const ToppOptions& options) {
  ToppSolver solver(robots, g_world, options);
  return solver.solve(waypoints);
}

}  // namespace coplan::planner
