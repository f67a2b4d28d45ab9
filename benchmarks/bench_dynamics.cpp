// coplan's kinematics and Newton-Euler dynamics against orocos KDL 1.5 on the same robots and
// the same pre-generated seeded states, and Newton-Euler also against a plain-Eigen reference
// (PlainRnea). After the runs, prints KDL time / coplan time and plain time / coplan time, and
// rneaBatch (64 states per call, every instruction set this CPU has) per state against rnea.
//
//   bench_dynamics [--benchmark_filter=...] [--benchmark_repetitions=N] ...

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "coplan/dynamics/newton_euler.hpp"
#include "coplan/geometry/kinematics.hpp"
#include "coplan/geometry/robot_io.hpp"
#include "kdl_chain.hpp"

namespace {

using namespace coplan;

constexpr int kStates = 1024;  // cycled by every benchmark

struct States {
  std::vector<VecX> q, qd, qdd;
  std::vector<KDL::JntArray> kq, kqd, kqdd;
};

States makeStates(const RobotModel& model, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  States s;
  const int n = model.dof();
  for (int k = 0; k < kStates; ++k) {
    VecX q(n), qd(n), qdd(n);
    for (int j = 0; j < n; ++j) {
      const JointLimits& l = model.joints[j].limits;
      q(j) = l.q_min + 0.5 * (u(rng) + 1.0) * (l.q_max - l.q_min);
      qd(j) = 2.0 * u(rng);
      qdd(j) = 5.0 * u(rng);
    }
    s.q.push_back(q);
    s.qd.push_back(qd);
    s.qdd.push_back(qdd);
    s.kq.push_back(kdl::toJntArray(q));
    s.kqd.push_back(kdl::toJntArray(qd));
    s.kqdd.push_back(kdl::toJntArray(qdd));
  }
  return s;
}

// A careful plain-Eigen RNEA: the same modified-DH recursion (Khalil, SPEC §3 [2.27-2.39]) as
// coplan, written the textbook way: a 3x3 rotation (j-1)R_j = Rot(x, α) Rot(z, θ) per joint,
// the recursion state in locals, per-body arrays only for what the backward pass needs. The
// reference coplan's RNEA is measured against (plain / coplan in the table); no friction.
struct PlainRnea {
  std::vector<Mat3> R;    // (j-1)R_j
  std::vector<Vec3> P;    // (j-1)P_j
  std::vector<Vec3> F, M; // inertial wrench of body j at O_j, R_j axes
  std::vector<Mat3> J;    // inertia about O_j
  std::vector<Vec3> ms;   // first moment M_j c_j
  std::vector<double> mass, ca, sa;
  VecX tau;

  explicit PlainRnea(const RobotModel& m)
      : R(m.dof()), P(m.dof()), F(m.dof()), M(m.dof()), J(m.dof()), ms(m.dof()), mass(m.dof()), ca(m.dof()),
        sa(m.dof()), tau(m.dof()) {
    for (int j = 0; j < m.dof(); ++j) {
      const Joint& jt = m.joints[j];
      J[j] = jt.inertial.inertia_origin;
      ms[j] = jt.inertial.mass * jt.inertial.com;
      mass[j] = jt.inertial.mass;
      ca[j] = std::cos(jt.alpha);
      sa[j] = std::sin(jt.alpha);
    }
  }

  const VecX& operator()(const RobotModel& m, const VecX& q, const VecX& qd, const VecX& qdd, const Vec3& g_world) {
    const int n = m.dof();
    const Vec3 z = Vec3::UnitZ();
    Vec3 w = Vec3::Zero(), wd = Vec3::Zero(), vd = -(m.T_world_base.linear().transpose() * g_world);
    for (int j = 0; j < n; ++j) {
      const Joint& jt = m.joints[j];
      const bool rev = jt.revolute();
      const double th = rev ? jt.theta + q[j] : jt.theta, r = rev ? jt.r : jt.r + q[j];
      const double ct = std::cos(th), st = std::sin(th);
      R[j] << ct, -st, 0.0, ca[j] * st, ca[j] * ct, -sa[j], sa[j] * st, sa[j] * ct, ca[j];
      P[j] = Vec3(jt.d, -r * sa[j], r * ca[j]);
      const Mat3 A = R[j].transpose();
      const Vec3 w_in = A * w;
      Vec3 vd_j = A * (vd + wd.cross(P[j]) + w.cross(w.cross(P[j])));
      Vec3 wd_j = A * wd;
      Vec3 w_j = w_in;
      if (rev) {
        w_j += qd[j] * z;
        wd_j += qdd[j] * z + w_in.cross(qd[j] * z);
      } else {
        vd_j += 2.0 * w_in.cross(qd[j] * z) + qdd[j] * z;
      }
      F[j] = mass[j] * vd_j + wd_j.cross(ms[j]) + w_j.cross(w_j.cross(ms[j]));
      M[j] = J[j] * wd_j + w_j.cross(J[j] * w_j) + ms[j].cross(vd_j);
      w = w_j;
      wd = wd_j;
      vd = vd_j;
    }
    Vec3 f = Vec3::Zero(), mo = Vec3::Zero();
    for (int j = n - 1; j >= 0; --j) {
      Vec3 f_j = F[j], m_j = M[j];
      if (j + 1 < n) {
        const Vec3 f_child = R[j + 1] * f;
        f_j += f_child;
        m_j += R[j + 1] * mo + P[j + 1].cross(f_child);
      }
      const Joint& jt = m.joints[j];
      tau[j] = (jt.revolute() ? m_j.z() : f_j.z()) + jt.rotor_inertia * qdd[j];
      f = f_j;
      mo = m_j;
    }
    return tau;
  }
};

kdl::ChainOptions twoSegments() {
  kdl::ChainOptions o;
  o.two_segments = true;
  return o;
}

// Everything one robot's benchmarks need, built once.
struct Bench {
  RobotModel model;
  States states;
  Vec3 g_world = dynamics::standardGravity();
  dynamics::Options options;
  dynamics::Workspace ws;
  KinematicsWorkspace kws;
  Jacobian J;
  KDL::Chain chain;
  KDL::ChainIdSolver_RNE rne;
  KDL::Chain chain2;  ///< two segments per joint (kdl::ChainOptions::two_segments)
  KDL::ChainIdSolver_RNE rne2;
  KDL::Wrenches f_ext2;
  KDL::ChainDynParam dyn;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::JntArray tau;
  KDL::Wrenches f_ext;
  KDL::JntSpaceInertiaMatrix H;
  KDL::Frame frame;
  KDL::Jacobian kjac;
  PlainRnea plain;
  MatX Q, Qd, Qdd, Tau;  ///< the states as columns, for rneaBatch

  explicit Bench(const std::string& name)
      : model(loadRobot(name)),
        states(makeStates(model, 2024)),
        ws(model),
        kws(model),
        J(6, model.dof()),
        chain(kdl::makeChain(model)),
        rne(chain, kdl::gravityInBase(model, g_world)),
        chain2(kdl::makeChain(model, twoSegments())),
        rne2(chain2, kdl::gravityInBase(model, g_world)),
        f_ext2(chain2.getNrOfSegments(), KDL::Wrench::Zero()),
        dyn(chain, kdl::gravityInBase(model, g_world)),
        fk(chain),
        jac(chain),
        tau(chain.getNrOfJoints()),
        f_ext(chain.getNrOfSegments(), KDL::Wrench::Zero()),
        H(chain.getNrOfJoints()),
        kjac(chain.getNrOfJoints()),
        plain(model) {
    options.friction = false;  // KDL has no friction model
    Q.resize(model.dof(), kStates), Qd.resizeLike(Q), Qdd.resizeLike(Q), Tau.resizeLike(Q);
    for (int k = 0; k < kStates; ++k) Q.col(k) = states.q[k], Qd.col(k) = states.qd[k], Qdd.col(k) = states.qdd[k];
    options.rotor_inertia = true;  // KDL applies joint inertia (rotor) in RNE and JntToMass
  }
};

std::map<std::string, std::unique_ptr<Bench>>& benches() {
  static std::map<std::string, std::unique_ptr<Bench>> b;
  return b;
}

void coplanRnea(benchmark::State& st, Bench* b) {
  int k = 0;
  for (auto _ : st) {
    const VecX& tau = dynamics::rnea(b->model, b->ws, b->states.q[k], b->states.qd[k], b->states.qdd[k], b->g_world,
                                     b->options);
    benchmark::DoNotOptimize(tau.data());
    k = (k + 1) % kStates;
  }
}
constexpr int kBatch = 64;  // states per rneaBatch call
void coplanRneaBatch(benchmark::State& st, Bench* b, dynamics::SimdIsa isa) {
  int k = 0;
  for (auto _ : st) {
    dynamics::rneaBatch(b->model, b->ws, b->Q.middleCols(k, kBatch), b->Qd.middleCols(k, kBatch),
                        b->Qdd.middleCols(k, kBatch), b->Tau.middleCols(k, kBatch), b->g_world, b->options, isa);
    benchmark::DoNotOptimize(b->Tau.data());
    k = (k + kBatch) % kStates;
  }
  st.SetItemsProcessed(st.iterations() * kBatch);
}
void plainRnea(benchmark::State& st, Bench* b) {
  int k = 0;
  for (auto _ : st) {
    const VecX& tau = b->plain(b->model, b->states.q[k], b->states.qd[k], b->states.qdd[k], b->g_world);
    benchmark::DoNotOptimize(tau.data());
    k = (k + 1) % kStates;
  }
}
void kdlRnea(benchmark::State& st, Bench* b) {
  int k = 0;
  for (auto _ : st) {
    b->rne.CartToJnt(b->states.kq[k], b->states.kqd[k], b->states.kqdd[k], b->f_ext, b->tau);
    benchmark::DoNotOptimize(b->tau.data.data());
    k = (k + 1) % kStates;
  }
}
void kdl2Rnea(benchmark::State& st, Bench* b) {
  int k = 0;
  for (auto _ : st) {
    b->rne2.CartToJnt(b->states.kq[k], b->states.kqd[k], b->states.kqdd[k], b->f_ext2, b->tau);
    benchmark::DoNotOptimize(b->tau.data.data());
    k = (k + 1) % kStates;
  }
}
void coplanMass(benchmark::State& st, Bench* b) {
  int k = 0;
  for (auto _ : st) {
    const MatX& A = dynamics::massMatrix(b->model, b->ws, b->states.q[k], b->options);
    benchmark::DoNotOptimize(A.data());
    k = (k + 1) % kStates;
  }
}
void kdlMass(benchmark::State& st, Bench* b) {
  int k = 0;
  for (auto _ : st) {
    b->dyn.JntToMass(b->states.kq[k], b->H);
    benchmark::DoNotOptimize(b->H.data.data());
    k = (k + 1) % kStates;
  }
}
void coplanFk(benchmark::State& st, Bench* b) {
  int k = 0;
  for (auto _ : st) {
    forwardKinematics(b->model, b->kws, b->states.q[k]);
    Pose T = framePose(b->model, b->kws, b->kws.toolFrame(), Expressed::Base);
    benchmark::DoNotOptimize(T.data());
    k = (k + 1) % kStates;
  }
}
void kdlFk(benchmark::State& st, Bench* b) {
  int k = 0;
  for (auto _ : st) {
    b->fk.JntToCart(b->states.kq[k], b->frame);
    benchmark::DoNotOptimize(&b->frame);
    k = (k + 1) % kStates;
  }
}
void coplanJacobian(benchmark::State& st, Bench* b) {
  int k = 0;
  for (auto _ : st) {
    forwardKinematics(b->model, b->kws, b->states.q[k]);
    frameJacobian(b->model, b->kws, b->kws.toolFrame(), Expressed::Base, b->J);
    benchmark::DoNotOptimize(b->J.data());
    k = (k + 1) % kStates;
  }
}
void kdlJacobian(benchmark::State& st, Bench* b) {
  int k = 0;
  for (auto _ : st) {
    b->jac.JntToJac(b->states.kq[k], b->kjac);
    benchmark::DoNotOptimize(b->kjac.data.data());
    k = (k + 1) % kStates;
  }
}

struct Pair {
  const char* op;
  void (*coplan)(benchmark::State&, Bench*);
  void (*kdl)(benchmark::State&, Bench*);
  double target;  ///< required KDL / coplan ratio, 0 when none
  void (*plain)(benchmark::State&, Bench*) = nullptr;  ///< plain-Eigen reference, when there is one
};
const Pair kPairs[] = {
    {"rnea", coplanRnea, kdlRnea, 7.0, plainRnea},
    {"rnea_kdl2seg", coplanRnea, kdl2Rnea, 7.0},
    {"mass_matrix", coplanMass, kdlMass, 5.0},
    {"fk_tool", coplanFk, kdlFk, 0.0},
    {"jacobian_tool", coplanJacobian, kdlJacobian, 0.0},
};
const char* kRobots[] = {"puma560", "panda"};
const dynamics::SimdIsa kIsas[] = {dynamics::SimdIsa::Scalar, dynamics::SimdIsa::Sse2, dynamics::SimdIsa::Avx2,
                                   dynamics::SimdIsa::Avx512};

// Console output as usual, plus the per-iteration CPU time of every run for the ratio table.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      const double t = r.GetAdjustedCPUTime();
      auto it = best_.find(r.run_name.function_name);
      if (it == best_.end() || t < it->second) best_[r.run_name.function_name] = t;  // fastest repetition
    }
  }
  void printRatios() const {
    std::printf("\n%-14s %-8s %12s %12s %10s %8s %12s\n", "operation", "robot", "coplan", "kdl", "kdl/coplan", "target",
                "plain/coplan");
    for (const char* robot : kRobots)
      for (const Pair& p : kPairs) {
        const std::string base = std::string(p.op) + "/" + robot + "/";
        auto c = best_.find(base + "coplan"), k = best_.find(base + "kdl"), pl = best_.find(base + "plain");
        if (c == best_.end() || k == best_.end()) continue;
        const double ratio = k->second / c->second;
        char target[32] = "-", plain[32] = "-";
        if (p.target > 0) std::snprintf(target, sizeof target, "%.0fx %s", p.target, ratio >= p.target ? "ok" : "MISS");
        if (pl != best_.end()) std::snprintf(plain, sizeof plain, "%.2fx", pl->second / c->second);
        std::printf("%-14s %-8s %10.1f%s %10.1f%s %9.2fx %8s %12s\n", p.op, robot, c->second, "ns", k->second, "ns", ratio,
                    target, plain);
      }
    std::printf("\n%-22s %-8s %14s %18s\n", "rneaBatch (64 states)", "robot", "per state", "rnea / per state");
    for (const char* robot : kRobots)
      for (const dynamics::SimdIsa isa : kIsas) {
        auto bt = best_.find(std::string("rnea_batch64/") + robot + "/" + dynamics::simdIsaName(isa));
        auto c = best_.find(std::string("rnea/") + robot + "/coplan");
        if (bt == best_.end() || c == best_.end()) continue;
        const double per_state = bt->second / kBatch;
        std::printf("%-22s %-8s %12.1fns %17.2fx\n", dynamics::simdIsaName(isa), robot, per_state, c->second / per_state);
      }
  }

 private:
  std::map<std::string, double> best_;
};

}  // namespace

int main(int argc, char** argv) {
  for (const char* robot : kRobots) {
    benches()[robot] = std::make_unique<Bench>(robot);
    Bench* b = benches()[robot].get();
    // The reference must compute what coplan computes, or the ratio means nothing.
    for (int k = 0; k < kStates; ++k) {
      const VecX& ref = b->plain(b->model, b->states.q[k], b->states.qd[k], b->states.qdd[k], b->g_world);
      const VecX& tau = dynamics::rnea(b->model, b->ws, b->states.q[k], b->states.qd[k], b->states.qdd[k], b->g_world,
                                       b->options);
      if (!((ref - tau).norm() <= 1e-9 * (1.0 + tau.norm()))) {
        std::fprintf(stderr, "bench_dynamics: plain RNEA differs from coplan on %s, state %d\n", robot, k);
        return 1;
      }
      b->rne.CartToJnt(b->states.kq[k], b->states.kqd[k], b->states.kqdd[k], b->f_ext, b->tau);
      const VecX t1 = b->tau.data;
      b->rne2.CartToJnt(b->states.kq[k], b->states.kqd[k], b->states.kqdd[k], b->f_ext2, b->tau);
      if (!((t1 - tau).norm() <= 1e-9 * (1.0 + tau.norm())) || !((b->tau.data - tau).norm() <= 1e-9 * (1.0 + tau.norm()))) {
        std::fprintf(stderr, "bench_dynamics: a KDL chain's RNEA differs from coplan on %s, state %d\n", robot, k);
        return 1;
      }
    }
    for (const Pair& p : kPairs) {
      const std::string base = std::string(p.op) + "/" + robot + "/";
      benchmark::RegisterBenchmark((base + "coplan").c_str(), p.coplan, b)->Unit(benchmark::kNanosecond);
      benchmark::RegisterBenchmark((base + "kdl").c_str(), p.kdl, b)->Unit(benchmark::kNanosecond);
      if (p.plain) benchmark::RegisterBenchmark((base + "plain").c_str(), p.plain, b)->Unit(benchmark::kNanosecond);
    }
    // rneaBatch must give rnea's torques before it is timed.
    for (const dynamics::SimdIsa isa : kIsas) {
      if (!dynamics::simdIsaAvailable(isa)) continue;
      dynamics::rneaBatch(b->model, b->ws, b->Q, b->Qd, b->Qdd, b->Tau, b->g_world, b->options, isa);
      for (int k = 0; k < kStates; ++k) {
        const VecX& tau = dynamics::rnea(b->model, b->ws, b->states.q[k], b->states.qd[k], b->states.qdd[k],
                                         b->g_world, b->options);
        if (!((b->Tau.col(k) - tau).norm() <= 1e-12 * (1.0 + tau.norm()))) {
          std::fprintf(stderr, "bench_dynamics: rneaBatch (%s) differs from rnea on %s, state %d\n",
                       dynamics::simdIsaName(isa), robot, k);
          return 1;
        }
      }
      benchmark::RegisterBenchmark((std::string("rnea_batch64/") + robot + "/" + dynamics::simdIsaName(isa)).c_str(),
                                   coplanRneaBatch, b, isa)
          ->Unit(benchmark::kNanosecond);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.printRatios();
  benchmark::Shutdown();
  return 0;
}
