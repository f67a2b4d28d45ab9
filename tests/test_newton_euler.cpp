// Newton-Euler dynamics (SPEC §3) against independent answers: the thesis's closed-form 2-link
// model (table 4.13), orocos KDL (ChainIdSolver_RNE, ChainDynParam) on every bundled robot,
// the Lagrange decomposition, the power balance and the inverse of forward dynamics.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "coplan/dynamics/newton_euler.hpp"
#include "coplan/geometry/kinematics.hpp"
#include "coplan/geometry/robot_io.hpp"
#include "kdl_chain.hpp"

#include "count_allocations.hpp"

namespace {

using namespace coplan;
using dynamics::Options;
using dynamics::Workspace;

constexpr int kStates = 1000;  // random states per robot and test

Options noFriction() {
  Options o;
  o.friction = false;
  o.rotor_inertia = true;
  return o;
}

std::vector<RobotModel> bundledRobots() {
  std::vector<RobotModel> robots;
  for (const std::string& name : bundledRobotNames()) robots.push_back(loadRobot(name));
  return robots;
}

// Runs f on every robot; an ASSERT failure inside f ends that robot only.
template <class F>
void forEachRobot(const std::vector<RobotModel>& robots, F&& f) {
  for (const RobotModel& model : robots) f(model);
}

struct State {
  VecX q, qd, qdd;
};

// q uniform within the limits (clipped to ±π for wide ranges), q̇ and q̈ of a few rad/s(^2).
State randomState(const RobotModel& model, std::mt19937_64& rng) {
  const int n = model.dof();
  State s{VecX(n), VecX(n), VecX(n)};
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int j = 0; j < n; ++j) {
    const JointLimits& l = model.joints[j].limits;
    const double lo = std::max(l.q_min, -M_PI), hi = std::min(l.q_max, M_PI);
    s.q(j) = lo + 0.5 * (u(rng) + 1.0) * (hi - lo);
    s.qd(j) = 2.0 * u(rng);
    s.qdd(j) = 5.0 * u(rng);
  }
  return s;
}

// The bundled robots whose inertia matrix is invertible (smallest eigenvalue above 1e-12 times
// the largest at 20 random states). Teaching models whose last body is a rod with zero inertia about its own joint
// axis have a singular A(q); MassMatrixMatchesKdlAndRneaColumns reports them, and the tests
// that need A^-1 (forward dynamics) run on the others.
std::vector<RobotModel> invertibleRobots() {
  std::vector<RobotModel> out;
  std::mt19937_64 rng(99);
  for (RobotModel& model : bundledRobots()) {
    Workspace ws(model);
    bool ok = true;
    for (int k = 0; k < 20 && ok; ++k) {
      const VecX eig = Eigen::SelfAdjointEigenSolver<MatX>(dynamics::massMatrix(model, ws, randomState(model, rng).q))
                           .eigenvalues();
      ok = eig.minCoeff() > 1e-12 * eig.maxCoeff();
    }
    if (ok) out.push_back(std::move(model));
  }
  return out;
}

std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

double relativeError(const VecX& a, const VecX& b) { return (a - b).norm() / std::max(1.0, b.norm()); }
double relativeError(const MatX& a, const MatX& b) { return (a - b).norm() / std::max(1.0, b.norm()); }

// KDL's solvers for one robot, with gravity from the robot's base placement.
struct KdlRobot {
  KDL::Chain chain;
  KDL::ChainIdSolver_RNE rne;
  KDL::ChainDynParam dyn;
  KDL::JntArray q, qd, qdd, tau;
  KDL::Wrenches f_ext;
  KdlRobot(const RobotModel& model, const Vec3& g_world, const kdl::ChainOptions& options = {})
      : KdlRobot(kdl::makeChain(model, options), kdl::gravityInBase(model, g_world)) {}
  KdlRobot(const KDL::Chain& chain_in, const KDL::Vector& g_base)
      : chain(chain_in),
        rne(chain, g_base),
        dyn(chain, g_base),
        q(chain.getNrOfJoints()),
        qd(chain.getNrOfJoints()),
        qdd(chain.getNrOfJoints()),
        tau(chain.getNrOfJoints()),
        f_ext(chain.getNrOfSegments(), KDL::Wrench::Zero()) {}
  VecX inverseDynamics(const State& s) {
    kdl::toJntArray(s.q, q);
    kdl::toJntArray(s.qd, qd);
    kdl::toJntArray(s.qdd, qdd);
    EXPECT_GE(rne.CartToJnt(q, qd, qdd, f_ext, tau), 0);
    return kdl::fromJntArray(tau);
  }
  MatX mass(const VecX& q_in) {
    kdl::toJntArray(q_in, q);
    KDL::JntSpaceInertiaMatrix H(chain.getNrOfJoints());
    EXPECT_GE(dyn.JntToMass(q, H), 0);
    return kdl::fromKdl(H);
  }
};

// A copy of `model` with random Coulomb and viscous friction on every joint.
RobotModel withRandomFriction(RobotModel model, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.1, 2.0);
  for (Joint& j : model.joints) {
    j.coulomb = u(rng);
    j.viscous = u(rng);
  }
  return model;
}

// Random rigid-body inertia about the centre of mass: principal moments of a box, rotated.
Mat3 randomInertiaAboutCom(double mass, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> side(0.02, 0.2), angle(-M_PI, M_PI);
  const double a = side(rng), b = side(rng), c = side(rng);
  const Vec3 d(mass * (b * b + c * c) / 12, mass * (a * a + c * c) / 12, mass * (a * a + b * b) / 12);
  const Mat3 R = rotationFromRpy(angle(rng), angle(rng), angle(rng));
  return R * d.asDiagonal() * R.transpose();
}

// ---- the KDL chain itself -----------------------------------------------------------------

TEST(KdlChain, SegmentPoseIsMdhTransformAndFkMatchesCoplan) {
  const std::vector<RobotModel> robots = bundledRobots();
  ASSERT_FALSE(robots.empty());
  std::mt19937_64 rng(11);
  forEachRobot(robots, [&](const RobotModel& model) {
    SCOPED_TRACE(model.name);
    const KDL::Chain chain = kdl::makeChain(model);
    ASSERT_EQ(static_cast<int>(chain.getNrOfJoints()), model.dof());
    ASSERT_EQ(static_cast<int>(chain.getNrOfSegments()), model.dof() + 1);
    KDL::ChainFkSolverPos_recursive fk(chain);
    KinematicsWorkspace kws(model);
    KDL::JntArray q(chain.getNrOfJoints());
    KDL::Frame frame;
    for (int k = 0; k < 100; ++k) {
      const State s = randomState(model, rng);
      // Segment pose (root to tip) at q is (j-1)T_j(q) = (j-1)T_j(0) * Rot(z, q) (or Trans(z, q)).
      for (int j = 0; j < model.dof(); ++j) {
        const Pose T_kdl = kdl::fromKdl(chain.getSegment(j).pose(s.q(j)));
        EXPECT_LT((T_kdl.matrix() - model.joints[j].transform(s.q(j)).matrix()).norm(), 1e-12);
      }
      forwardKinematics(model, kws, s.q);
      kdl::toJntArray(s.q, q);
      for (int j = 1; j <= model.dof() + 1; ++j) {
        ASSERT_GE(fk.JntToCart(q, frame, j), 0);
        EXPECT_LT((kdl::fromKdl(frame).matrix() - kws.T_base_frame[j].matrix()).norm(), 1e-12) << "frame " << j;
      }
    }
  });
}

// ---- 1. closed form of the thesis's 2-link example ---------------------------------------

TEST(NewtonEuler, TwoLinkClosedFormTable413) {
  const double m1 = 1.9267, m2 = 0.1233, l1 = 0.5, l2 = 0.2, g = 9.8;
  RobotModel model;
  model.name = "planar2_point_masses";
  for (int j = 0; j < 2; ++j) {
    Joint joint;
    joint.name = "j" + std::to_string(j + 1);
    joint.d = j == 0 ? 0.0 : l1;
    joint.limits = {-M_PI, M_PI, 3.0, 10.0, 10.0, 100.0};
    model.joints.push_back(joint);
  }
  // Point masses at the link tips in Khalil's form: MS = (m l, 0, 0), Jyy = Jzz = m l^2.
  model.joints[0].inertial.mass = m1;
  model.joints[0].inertial.com = Vec3(l1, 0, 0);
  model.joints[0].inertial.inertia_origin = Vec3(0, m1 * l1 * l1, m1 * l1 * l1).asDiagonal();
  model.joints[1].inertial.mass = m2;
  model.joints[1].inertial.com = Vec3(l2, 0, 0);
  model.joints[1].inertial.inertia_origin = Vec3(0, m2 * l2 * l2, m2 * l2 * l2).asDiagonal();
  EXPECT_NEAR(m1 * l1 * l1, 0.4817, 5e-5);  // table 4.13
  EXPECT_NEAR(m2 * l2 * l2, 0.0049, 5e-5);
  // Base of SPEC §6.1: y_0 is the world's z, so the arm moves in a vertical plane and gravity
  // is (0, -g, 0) in base axes; angles are measured from the horizontal x_0.
  model.T_world_base.matrix() << 0, 0, 1, 2, 1, 0, 0, 2, 0, 1, 0, 0, 0, 0, 0, 1;
  model.T_flange_tool = makePose(Mat3::Identity(), Vec3(l2, 0, 0));
  model.validate("planar2_point_masses");
  const Vec3 g_world(0, 0, -g);

  Workspace ws(model);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> uq(-M_PI, M_PI), uqd(-3.0, 3.0), uqdd(-10.0, 10.0);
  double worst = 0.0;
  for (int k = 0; k < kStates; ++k) {
    const Eigen::Vector2d q(uq(rng), uq(rng)), qd(uqd(rng), uqd(rng)), qdd(uqdd(rng), uqdd(rng));
    const double c1 = std::cos(q(0)), c2 = std::cos(q(1)), s2 = std::sin(q(1)), c12 = std::cos(q(0) + q(1));
    Eigen::Vector2d tau_closed;
    tau_closed(0) = m2 * l2 * l2 * (qdd(0) + qdd(1)) + m2 * l1 * l2 * c2 * (2 * qdd(0) + qdd(1)) +
                    (m1 + m2) * l1 * l1 * qdd(0) - m2 * l1 * l2 * s2 * qd(1) * qd(1) -
                    2 * m2 * l1 * l2 * s2 * qd(0) * qd(1) + m2 * l2 * g * c12 + (m1 + m2) * l1 * g * c1;
    tau_closed(1) = m2 * l1 * l2 * c2 * qdd(0) + m2 * l1 * l2 * s2 * qd(0) * qd(0) + m2 * l2 * g * c12 +
                    m2 * l2 * l2 * (qdd(0) + qdd(1));
    const VecX tau = dynamics::rnea(model, ws, q, qd, qdd, g_world);
    const double err = (tau - tau_closed).cwiseAbs().maxCoeff() / std::max(1.0, tau_closed.cwiseAbs().maxCoeff());
    worst = std::max(worst, err);
    ASSERT_LE(err, 1e-10) << "q " << q.transpose() << " qd " << qd.transpose() << " qdd " << qdd.transpose();
  }
  RecordProperty("worst_relative_error", sci(worst));
}

// ---- 2. RNEA vs KDL -----------------------------------------------------------------------

TEST(NewtonEuler, RneaMatchesKdlOnEveryBundledRobot) {
  const std::vector<RobotModel> robots = bundledRobots();
  ASSERT_FALSE(robots.empty());
  const Vec3 g_world = dynamics::standardGravity();
  std::mt19937_64 rng(2);
  forEachRobot(robots, [&](const RobotModel& model) {
    SCOPED_TRACE(model.name);
    KdlRobot kdl_robot(model, g_world);  // rotor inertia as KDL joint inertia
    Workspace ws(model);
    double worst = 0.0;
    for (int k = 0; k < kStates; ++k) {
      const State s = randomState(model, rng);
      const VecX tau = dynamics::rnea(model, ws, s.q, s.qd, s.qdd, g_world, noFriction());
      const VecX tau_kdl = kdl_robot.inverseDynamics(s);
      worst = std::max(worst, relativeError(tau, tau_kdl));
      ASSERT_LE(relativeError(tau, tau_kdl), 1e-9) << "tau " << tau.transpose() << "\nkdl " << tau_kdl.transpose();
    }
    RecordProperty("worst_" + model.name, sci(worst));
  });
}

// KDL 1.5 adds the joint inertia times q̈ in ChainIdSolver_RNE; coplan's rotor term must be
// exactly Ia q̈ as well.
TEST(NewtonEuler, RotorInertiaAddsIaQdd) {
  const std::vector<RobotModel> robots = bundledRobots();
  ASSERT_FALSE(robots.empty());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ia(0.01, 2.0);
  forEachRobot(robots, [&](RobotModel model) {
    SCOPED_TRACE(model.name);
    for (Joint& j : model.joints) j.rotor_inertia = ia(rng);
    Workspace ws(model);
    Options off = noFriction();
    off.rotor_inertia = false;
    KdlRobot kdl_robot(model, dynamics::standardGravity());
    for (int k = 0; k < 100; ++k) {
      const State s = randomState(model, rng);
      const VecX tau_on = dynamics::rnea(model, ws, s.q, s.qd, s.qdd, dynamics::standardGravity(), noFriction());
      const VecX tau_off = dynamics::rnea(model, ws, s.q, s.qd, s.qdd, dynamics::standardGravity(), off);
      for (int j = 0; j < model.dof(); ++j)
        EXPECT_NEAR(tau_on(j) - tau_off(j), model.joints[j].rotor_inertia * s.qdd(j), 1e-12 * (1 + std::abs(tau_on(j))));
      EXPECT_LE(relativeError(tau_on, kdl_robot.inverseDynamics(s)), 1e-9);
    }
  });
}

// coplan: wrench that body j exerts ON its environment (moment about a point p of R_j).
// KDL: wrench applied BY the environment ON segment i, in the segment (tip) frame, about its
// origin. Hence f_kdl = -f, moved to the segment origin (or the tool frame for the grasp).
TEST(NewtonEuler, ExternalWrenchesMatchKdl) {
  const std::vector<RobotModel> robots = bundledRobots();
  ASSERT_FALSE(robots.empty());
  const Vec3 g_world = dynamics::standardGravity();
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto randomVec = [&](double scale) -> Vec3 { return Vec3(u(rng), u(rng), u(rng)) * scale; };
  forEachRobot(robots, [&](const RobotModel& model) {
    SCOPED_TRACE(model.name);
    const int n = model.dof();
    KdlRobot kdl_robot(model, g_world);
    Workspace ws(model);
    const Mat3 R_flange_tool = model.T_flange_tool.linear();
    const Vec3 p_flange_tool = model.T_flange_tool.translation();
    for (int k = 0; k < kStates; ++k) {
      const State s = randomState(model, rng);
      ws.clearExternalWrenches();
      std::fill(kdl_robot.f_ext.begin(), kdl_robot.f_ext.end(), KDL::Wrench::Zero());
      // At the grasp point, in R_n axes: KDL's tool segment, tool axes, about the grasp point.
      const Vec3 f_tool = randomVec(50.0), m_tool = randomVec(10.0);
      ws.addExternalWrench(n, f_tool, m_tool, p_flange_tool);
      kdl_robot.f_ext[n] = KDL::Wrench(kdl::toKdl(Vec3(-R_flange_tool.transpose() * f_tool)),
                                       kdl::toKdl(Vec3(-R_flange_tool.transpose() * m_tool)));
      // Every other state: one more wrench on a random body at a random point.
      if (k % 2 == 1) {
        const int body = 1 + static_cast<int>(rng() % static_cast<unsigned>(n));
        const Vec3 f = randomVec(30.0), m = randomVec(5.0), p = randomVec(0.3);
        ws.addExternalWrench(body, f, m, p);
        kdl_robot.f_ext[body - 1] = kdl_robot.f_ext[body - 1] -
                                    KDL::Wrench(kdl::toKdl(f), kdl::toKdl(Vec3(m + p.cross(f))));
      }
      const VecX tau = dynamics::rnea(model, ws, s.q, s.qd, s.qdd, g_world, noFriction());
      const VecX tau_kdl = kdl_robot.inverseDynamics(s);
      ASSERT_LE(relativeError(tau, tau_kdl), 1e-9) << "state " << k << "\ntau " << tau.transpose()
                                                   << "\nkdl " << tau_kdl.transpose();
    }
    // Cleared wrenches no longer act.
    ws.clearExternalWrenches();
    std::fill(kdl_robot.f_ext.begin(), kdl_robot.f_ext.end(), KDL::Wrench::Zero());
    const State s = randomState(model, rng);
    EXPECT_LE(relativeError(dynamics::rnea(model, ws, s.q, s.qd, s.qdd, g_world, noFriction()),
                            kdl_robot.inverseDynamics(s)),
              1e-9);
  });
}

// ---- 3. mass matrix -----------------------------------------------------------------------

TEST(NewtonEuler, MassMatrixMatchesKdlAndRneaColumns) {
  const std::vector<RobotModel> robots = bundledRobots();
  ASSERT_FALSE(robots.empty());
  std::mt19937_64 rng(5);
  forEachRobot(robots, [&](const RobotModel& model) {
    SCOPED_TRACE(model.name);
    const int n = model.dof();
    KdlRobot kdl_robot(model, dynamics::standardGravity());
    Workspace ws(model);
    double worst_kdl = 0.0, worst_cols = 0.0, min_eig = 1e300;
    bool reported_not_pd = false;
    for (int k = 0; k < kStates; ++k) {
      const State s = randomState(model, rng);
      const MatX A = dynamics::massMatrix(model, ws, s.q, noFriction());
      const MatX A_kdl = kdl_robot.mass(s.q);
      worst_kdl = std::max(worst_kdl, relativeError(A, A_kdl));
      ASSERT_LE(relativeError(A, A_kdl), 1e-9) << "A\n" << A << "\nkdl\n" << A_kdl;
      // Column i = RNEA(q, 0, e_i) - RNEA(q, 0, 0), gravity off.
      if (k % 10 == 0) {
        MatX A_cols(n, n);
        const VecX zero = VecX::Zero(n);
        const VecX tau0 = dynamics::rnea(model, ws, s.q, zero, zero, Vec3::Zero(), noFriction());
        for (int i = 0; i < n; ++i)
          A_cols.col(i) = dynamics::rnea(model, ws, s.q, zero, VecX::Unit(n, i), Vec3::Zero(), noFriction()) - tau0;
        worst_cols = std::max(worst_cols, relativeError(A, A_cols));
        ASSERT_LE(relativeError(A, A_cols), 1e-9);
      }
      ASSERT_EQ((A - A.transpose()).norm(), 0.0) << "not exactly symmetric";
      // Positive definite: Cholesky succeeds and the smallest eigenvalue is clearly positive.
      // Reported once per robot so the KDL comparison still runs on every state.
      const VecX eigs = Eigen::SelfAdjointEigenSolver<MatX>(A).eigenvalues();
      min_eig = std::min(min_eig, eigs.minCoeff());
      const bool pd = Eigen::LLT<MatX>(A).info() == Eigen::Success && eigs.minCoeff() > 1e-12 * eigs.maxCoeff();
      if (!pd && !reported_not_pd) {
        ADD_FAILURE() << "A(q) not positive definite at q = " << s.q.transpose() << ", eigenvalues "
                      << eigs.transpose();
        reported_not_pd = true;
      }
    }
    RecordProperty("mass_worst_" + model.name,
                   sci(worst_kdl) + " cols " + sci(worst_cols) + " min_eig " + sci(min_eig));
  });
}

// ---- 4. Lagrange decomposition and friction ----------------------------------------------

TEST(NewtonEuler, RneaIsMassTimesQddPlusCoriolisPlusGravity) {
  const std::vector<RobotModel> robots = bundledRobots();
  ASSERT_FALSE(robots.empty());
  const Vec3 g_world = dynamics::standardGravity();
  std::mt19937_64 rng(6);
  forEachRobot(robots, [&](const RobotModel& model) {
    SCOPED_TRACE(model.name);
    Workspace ws(model);
    for (int k = 0; k < kStates; ++k) {
      const State s = randomState(model, rng);
      const VecX tau = dynamics::rnea(model, ws, s.q, s.qd, s.qdd, g_world, noFriction());
      const MatX A = dynamics::massMatrix(model, ws, s.q, noFriction());
      const VecX c = dynamics::coriolisVector(model, ws, s.q, s.qd);
      const VecX Q = dynamics::gravityVector(model, ws, s.q, g_world);
      ASSERT_LE(relativeError(VecX(A * s.qdd + c + Q), tau), 1e-9);
      // Each term alone: Q = RNEA(q, 0, 0), C q̇ = RNEA(q, q̇, 0) without gravity.
      const VecX zero = VecX::Zero(model.dof());
      ASSERT_LE(relativeError(Q, VecX(dynamics::rnea(model, ws, s.q, zero, zero, g_world, noFriction()))), 1e-12);
      ASSERT_LE(relativeError(c, VecX(dynamics::rnea(model, ws, s.q, s.qd, zero, Vec3::Zero(), noFriction()))), 1e-12);
    }
  });
}

TEST(NewtonEuler, FrictionAddsCoulombAndViscousTerms) {
  const std::vector<RobotModel> robots = bundledRobots();
  ASSERT_FALSE(robots.empty());
  std::mt19937_64 rng(7);
  forEachRobot(robots, [&](const RobotModel& base_model) {
    SCOPED_TRACE(base_model.name);
    const RobotModel model = withRandomFriction(base_model, rng);
    Workspace ws(model);
    for (int k = 0; k < kStates; ++k) {
      const State s = randomState(model, rng);
      const VecX tau_on = dynamics::rnea(model, ws, s.q, s.qd, s.qdd);
      const VecX tau_off = dynamics::rnea(model, ws, s.q, s.qd, s.qdd, dynamics::standardGravity(), noFriction());
      for (int j = 0; j < model.dof(); ++j) {
        const Joint& jt = model.joints[j];
        const double expected = jt.coulomb * (s.qd(j) > 0 ? 1.0 : -1.0) + jt.viscous * s.qd(j);
        ASSERT_NEAR(tau_on(j) - tau_off(j), expected, 1e-12 * (1.0 + std::abs(tau_on(j))));
      }
    }
    // Friction is not part of the gravity or Coriolis vectors.
    const State s = randomState(model, rng);
    EXPECT_LE(relativeError(VecX(dynamics::gravityVector(model, ws, s.q)),
                            VecX(dynamics::gravityVector(base_model, ws, s.q))),
              1e-14);
  });
}

// rneaBatch: every instruction set this machine has gives rnea's torques column by column, with
// friction, rotor inertia, an external wrench, a payload, strided blocks and every tail length
// (K not a multiple of the lane count); the prismatic joint of the SCARA included.
TEST(NewtonEuler, RneaBatchEqualsRneaOnEveryInstructionSet) {
  const std::vector<RobotModel> robots = bundledRobots();
  ASSERT_FALSE(robots.empty());
  std::mt19937_64 rng(21);
  std::vector<dynamics::SimdIsa> isas;
  for (const auto isa : {dynamics::SimdIsa::Scalar, dynamics::SimdIsa::Sse2, dynamics::SimdIsa::Avx2,
                         dynamics::SimdIsa::Avx512})
    if (dynamics::simdIsaAvailable(isa)) isas.push_back(isa);
  RecordProperty("best_isa", dynamics::simdIsaName(dynamics::bestSimdIsa()));
#if defined(__x86_64__)
  ASSERT_GE(isas.size(), 2u) << "no SIMD kernel available on an x86-64 machine";  // SSE2 is baseline there
#endif
  forEachRobot(robots, [&](const RobotModel& base_model) {
    SCOPED_TRACE(base_model.name);
    const RobotModel model = dynamics::withPayload(withRandomFriction(base_model, rng), 0.7, Vec3(0.01, -0.02, 0.05),
                                                   Vec3(1e-3, 2e-3, 3e-3).asDiagonal());
    const int n = model.dof();
    Workspace ws(model);
    ws.addExternalWrench(n, Vec3(1, -2, 3), Vec3(0.1, 0.2, -0.3), Vec3(0.0, 0.0, 0.1));
    if (n > 1) ws.addExternalWrench(1, Vec3(0.5, 0, 0), Vec3(0, 0.4, 0), Vec3::Zero());
    const Vec3 g(0.3, -0.2, -9.81);
    for (const int K : {1, 2, 3, 5, 7, 8, 9, 16, 17, 61}) {
      // States in the middle rows of taller matrices: outer strides differ from n.
      MatX Qa = MatX::Zero(n + 2, K), Qda = MatX::Zero(n + 3, K), Qdda = MatX::Zero(n, K);
      for (int k = 0; k < K; ++k) {
        const State s = randomState(model, rng);
        Qa.col(k).segment(1, n) = s.q;
        Qda.col(k).segment(2, n) = s.qd;
        Qdda.col(k) = s.qdd;
      }
      if (K > 3) Qda.col(2).segment(2, n).setZero();  // sign(0) of the Coulomb term
      MatX expected(n, K);
      for (int k = 0; k < K; ++k)
        expected.col(k) = dynamics::rnea(model, ws, Qa.col(k).segment(1, n), Qda.col(k).segment(2, n), Qdda.col(k), g);
      for (const dynamics::SimdIsa isa : isas) {
        SCOPED_TRACE(dynamics::simdIsaName(isa));
        MatX out = MatX::Constant(n + 1, K, 12345.0);
        dynamics::rneaBatch(model, ws, Qa.middleRows(1, n), Qda.middleRows(2, n), Qdda, out.topRows(n), g, {}, isa);
        for (int k = 0; k < K; ++k)
          ASSERT_LE(relativeError(VecX(out.col(k).head(n)), VecX(expected.col(k))), 1e-12)
              << "K " << K << " column " << k << "\nbatch " << out.col(k).head(n).transpose() << "\nrnea  "
              << expected.col(k).transpose();
        EXPECT_TRUE((out.row(n).array() == 12345.0).all()) << "wrote outside Tau";
      }
    }
    // Options as in rnea.
    MatX Q(n, 5), Qd(n, 5), Qdd(n, 5), out(n, 5);
    for (int k = 0; k < 5; ++k) {
      const State s = randomState(model, rng);
      Q.col(k) = s.q, Qd.col(k) = s.qd, Qdd.col(k) = s.qdd;
    }
    Options off;
    off.friction = false;
    off.rotor_inertia = false;
    dynamics::rneaBatch(model, ws, Q, Qd, Qdd, out, g, off);
    for (int k = 0; k < 5; ++k)
      EXPECT_LE(relativeError(VecX(out.col(k)), VecX(dynamics::rnea(model, ws, Q.col(k), Qd.col(k), Qdd.col(k), g, off))),
                1e-12);
  });
}

// Run by ctest with COPLAN_SIMD=scalar and =sse2 (tests/CMakeLists.txt); skipped without it.
TEST(NewtonEuler, SimdEnvironmentVariableNarrowsTheChoice) {
  const char* env = std::getenv("COPLAN_SIMD");
  if (!env) GTEST_SKIP() << "COPLAN_SIMD not set";
  const std::string want(env);
  ASSERT_TRUE(want == "scalar" || want == "sse2") << "the test knows scalar and sse2, got " << want;
  if (want == "sse2" && !dynamics::simdIsaAvailable(dynamics::SimdIsa::Sse2)) GTEST_SKIP() << "no SSE2 kernel here";
  EXPECT_STREQ(dynamics::simdIsaName(dynamics::bestSimdIsa()), want.c_str());
  // Best now runs that kernel: bit for bit what asking for it by name (parsed here, not by the
  // library) gives; the kernels differ in their last bits (FMA, lanes of sin/cos).
  const dynamics::SimdIsa named_isa = want == "scalar" ? dynamics::SimdIsa::Scalar : dynamics::SimdIsa::Sse2;
  const RobotModel model = loadRobot("panda");
  Workspace ws(model);
  std::mt19937_64 rng(3);
  MatX Q(model.dof(), 9), Qd(model.dof(), 9), Qdd(model.dof(), 9), best(model.dof(), 9), named(model.dof(), 9);
  for (int k = 0; k < 9; ++k) {
    const State s = randomState(model, rng);
    Q.col(k) = s.q, Qd.col(k) = s.qd, Qdd.col(k) = s.qdd;
  }
  dynamics::rneaBatch(model, ws, Q, Qd, Qdd, best);
  dynamics::rneaBatch(model, ws, Q, Qd, Qdd, named, dynamics::standardGravity(), {}, named_isa);
  EXPECT_TRUE((best.array() == named.array()).all());
#if defined(__x86_64__)
  // The variable narrows Best only: every kernel the CPU has stays available by name.
  EXPECT_EQ(dynamics::simdIsaAvailable(dynamics::SimdIsa::Avx2),
            __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"));
#endif
}

TEST(NewtonEuler, RneaBatchRejectsMismatchedSizes) {
  const RobotModel model = loadRobot("puma560");
  Workspace ws(model);
  const int n = model.dof();
  MatX Q = MatX::Zero(n, 4), bad_rows = MatX::Zero(n + 1, 4), bad_cols = MatX::Zero(n, 3), out(n, 4);
  EXPECT_THROW(dynamics::rneaBatch(model, ws, bad_rows, Q, Q, out), std::invalid_argument);
  EXPECT_THROW(dynamics::rneaBatch(model, ws, Q, bad_cols, Q, out), std::invalid_argument);
  MatX out_bad(n, 3);
  EXPECT_THROW(dynamics::rneaBatch(model, ws, Q, Q, Q, out_bad), std::invalid_argument);
  MatX empty(n, 0);
  EXPECT_NO_THROW(dynamics::rneaBatch(model, ws, empty, empty, empty, empty));
}

// ---- 5. power balance ---------------------------------------------------------------------

// q_j(t) = c_j + Σ_k a_jk sin(w_jk t + phi_jk), derivatives analytic.
struct SineMotion {
  static constexpr int kTerms = 3;
  VecX c;
  MatX a, w, phi;
  SineMotion(const RobotModel& model, std::mt19937_64& rng) {
    const int n = model.dof();
    c.resize(n);
    a.resize(n, kTerms);
    w.resize(n, kTerms);
    phi.resize(n, kTerms);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int j = 0; j < n; ++j) {
      const JointLimits& l = model.joints[j].limits;
      const double lo = std::max(l.q_min, -M_PI), hi = std::min(l.q_max, M_PI);
      c(j) = 0.5 * (lo + hi);
      for (int k = 0; k < kTerms; ++k) {
        a(j, k) = 0.15 * (hi - lo) * u(rng) / kTerms;
        w(j, k) = 0.5 + 3.0 * u(rng);
        phi(j, k) = 2 * M_PI * u(rng);
      }
    }
  }
  State at(double t) const {
    const int n = static_cast<int>(c.size());
    State s{c, VecX::Zero(n), VecX::Zero(n)};
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < kTerms; ++k) {
        const double x = w(j, k) * t + phi(j, k);
        s.q(j) += a(j, k) * std::sin(x);
        s.qd(j) += a(j, k) * w(j, k) * std::cos(x);
        s.qdd(j) -= a(j, k) * w(j, k) * w(j, k) * std::sin(x);
      }
    return s;
  }
};

TEST(NewtonEuler, PowerBalanceAlongSmoothMotion) {
  const std::vector<RobotModel> robots = bundledRobots();
  ASSERT_FALSE(robots.empty());
  const Vec3 g_world = dynamics::standardGravity();
  std::mt19937_64 rng(8);
  const double h = 1e-3;  // s, fourth-order central difference
  forEachRobot(robots, [&](const RobotModel& model) {
    SCOPED_TRACE(model.name);
    Workspace ws(model);
    for (int m = 0; m < 5; ++m) {
      const SineMotion motion(model, rng);
      auto energy = [&](double t) {
        const State s = motion.at(t);
        return dynamics::totalEnergy(model, ws, s.q, s.qd, g_world, noFriction());
      };
      for (int k = 0; k < 200; ++k) {
        const double t = 0.01 * k;
        const State s = motion.at(t);
        const VecX tau = dynamics::rnea(model, ws, s.q, s.qd, s.qdd, g_world, noFriction());
        const double power = s.qd.dot(tau);
        const double dE = (-energy(t + 2 * h) + 8 * energy(t + h) - 8 * energy(t - h) + energy(t - 2 * h)) / (12 * h);
        const double scale = std::max(1.0, s.qd.cwiseProduct(tau).cwiseAbs().sum());
        ASSERT_NEAR(power, dE, 1e-6 * scale) << "motion " << m << " t " << t;
      }
    }
  });
}

// ---- 6. forward dynamics ------------------------------------------------------------------

TEST(NewtonEuler, ForwardDynamicsInvertsRnea) {
  const std::vector<RobotModel> robots = invertibleRobots();
  ASSERT_FALSE(robots.empty());
  const Vec3 g_world = dynamics::standardGravity();
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  forEachRobot(robots, [&](const RobotModel& base_model) {
    SCOPED_TRACE(base_model.name);
    const RobotModel model = withRandomFriction(base_model, rng);
    const int n = model.dof();
    Workspace ws(model);
    VecX qdd(n), tau(n);
    for (int k = 0; k < kStates; ++k) {
      const State s = randomState(model, rng);
      ws.clearExternalWrenches();
      ws.addExternalWrench(n, Vec3(u(rng), u(rng), u(rng)) * 20, Vec3(u(rng), u(rng), u(rng)) * 5,
                           model.T_flange_tool.translation());
      ws.addExternalWrench(1 + static_cast<int>(rng() % static_cast<unsigned>(n)), Vec3(u(rng), u(rng), u(rng)) * 20,
                           Vec3::Zero(), Vec3(u(rng), u(rng), u(rng)) * 0.2);
      for (int j = 0; j < n; ++j) tau(j) = model.joints[j].limits.effort_max * u(rng);
      dynamics::forwardDynamics(model, ws, s.q, s.qd, tau, qdd, g_world);
      const VecX tau_back = dynamics::rnea(model, ws, s.q, s.qd, qdd, g_world);
      ASSERT_LE(relativeError(tau_back, tau), 1e-9) << "tau " << tau.transpose() << "\nback " << tau_back.transpose();
    }
  });
}

// Workspaces moved and copied before their first use (a vector of them growing, as the
// cooperative carriers' vector did before it reserved; issue 15): every member, the LLT's status
// included, is initialised, so the moves are defined (UBSan in scripts/sanitize.sh checks the
// loads) and the moved-to workspaces give the same answers as fresh ones.
TEST(NewtonEuler, WorkspacesMovedOrCopiedBeforeFirstUseWork) {
  const std::vector<RobotModel> robots = invertibleRobots();
  ASSERT_FALSE(robots.empty());
  const Vec3 g_world = dynamics::standardGravity();
  std::mt19937_64 rng(10);
  std::vector<Workspace> grown;  // no reserve: every growth moves the never-used workspaces
  for (int round = 0; round < 3; ++round)
    for (const RobotModel& m : robots) grown.emplace_back(m);
  for (std::size_t r = 0; r < robots.size(); ++r) {
    const RobotModel& model = robots[r];
    SCOPED_TRACE(model.name);
    const State s = randomState(model, rng);
    VecX tau(model.dof());
    for (int j = 0; j < model.dof(); ++j) tau(j) = 0.5 * model.joints[j].limits.effort_max;
    Workspace fresh(model);
    VecX expected(model.dof()), got(model.dof());
    dynamics::forwardDynamics(model, fresh, s.q, s.qd, tau, expected, g_world);
    Workspace copied(grown[r]);
    Workspace moved(std::move(grown[robots.size() + r]));
    for (Workspace* ws : {&grown[2 * robots.size() + r], &copied, &moved}) {
      dynamics::forwardDynamics(model, *ws, s.q, s.qd, tau, got, g_world);
      EXPECT_EQ(got, expected);
    }
  }
}

// ---- 7. payload ---------------------------------------------------------------------------

// A point mass at the grasp point: static torques equal those of an external wrench equal to
// its weight; in motion, equal to its weight plus its inertial force m (a_P - g).
TEST(NewtonEuler, PayloadPointMassEqualsItsWrench) {
  const std::vector<RobotModel> robots = bundledRobots();
  ASSERT_FALSE(robots.empty());
  const Vec3 g_world = dynamics::standardGravity();
  std::mt19937_64 rng(10);
  std::uniform_real_distribution<double> umass(0.5, 5.0);
  forEachRobot(robots, [&](const RobotModel& model) {
    SCOPED_TRACE(model.name);
    const int n = model.dof();
    const double mass = umass(rng);
    const RobotModel loaded = dynamics::withPayload(model, mass, Vec3::Zero(), Mat3::Zero());
    Workspace ws(model), ws_loaded(loaded);
    KinematicsWorkspace kws(model);
    // KDL for the tool point's acceleration: a_P = J q̈ + J̇ q̇ (base axes, reference point P).
    const KDL::Chain chain = kdl::makeChain(model);
    KDL::ChainJntToJacSolver jac_solver(chain);
    KDL::ChainJntToJacDotSolver jacdot_solver(chain);
    KDL::Jacobian J(chain.getNrOfJoints());
    KDL::Twist jdot_qd;
    const Vec3 p_flange_tool = model.T_flange_tool.translation();
    const VecX zero = VecX::Zero(n);
    for (int k = 0; k < kStates; ++k) {
      const State s = randomState(model, rng);
      forwardKinematics(model, kws, s.q);
      const Mat3 R_world_n = model.T_world_base.linear() * kws.T_base_frame[n].linear();
      const Vec3 g_n = R_world_n.transpose() * g_world;
      // Static: the body holds the payload up with -m g.
      ws.clearExternalWrenches();
      ws.addExternalWrench(n, -mass * g_n, Vec3::Zero(), p_flange_tool);
      const VecX tau_static = dynamics::rnea(model, ws, s.q, zero, zero, g_world, noFriction());
      ASSERT_LE(relativeError(VecX(dynamics::rnea(loaded, ws_loaded, s.q, zero, zero, g_world, noFriction())),
                              tau_static),
                1e-12);
      // Moving: m (a_P - g), a_P from KDL in base axes.
      KDL::JntArrayVel qv(kdl::toJntArray(s.q), kdl::toJntArray(s.qd));
      ASSERT_GE(jac_solver.JntToJac(qv.q, J), 0);
      ASSERT_GE(jacdot_solver.JntToJacDot(qv, jdot_qd), 0);
      const Vec3 a_base = (J.data * s.qdd).head<3>() + kdl::fromKdl(jdot_qd.vel);
      const Mat3 R_base_n = kws.T_base_frame[n].linear();
      ws.clearExternalWrenches();
      ws.addExternalWrench(n, mass * (R_base_n.transpose() * a_base - g_n), Vec3::Zero(), p_flange_tool);
      const VecX tau_moving = dynamics::rnea(model, ws, s.q, s.qd, s.qdd, g_world, noFriction());
      ASSERT_LE(relativeError(VecX(dynamics::rnea(loaded, ws_loaded, s.q, s.qd, s.qdd, g_world, noFriction())),
                              tau_moving),
                1e-9);
    }
  });
}

// A rigid payload (offset centre of mass, rotated inertia) against KDL with the payload as the
// tool segment's inertia (tool axes, about the centre of mass: KDL's own convention).
TEST(NewtonEuler, PayloadMatchesKdl) {
  const std::vector<RobotModel> robots = bundledRobots();
  ASSERT_FALSE(robots.empty());
  const Vec3 g_world = dynamics::standardGravity();
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0), umass(0.5, 5.0);
  forEachRobot(robots, [&](const RobotModel& model) {
    SCOPED_TRACE(model.name);
    const double mass = umass(rng);
    const Vec3 com_tool = Vec3(u(rng), u(rng), u(rng)) * 0.1;
    const Mat3 inertia = randomInertiaAboutCom(mass, rng);
    const RobotModel loaded = dynamics::withPayload(model, mass, com_tool, inertia);
    kdl::ChainOptions no_tool;
    no_tool.tool_segment = false;
    KDL::Chain chain = kdl::makeChain(model, no_tool);
    chain.addSegment(KDL::Segment(
        "payload", KDL::Joint(KDL::Joint::Fixed), kdl::toKdl(model.T_flange_tool),
        KDL::RigidBodyInertia(mass, kdl::toKdl(com_tool),
                              KDL::RotationalInertia(inertia(0, 0), inertia(1, 1), inertia(2, 2), inertia(0, 1),
                                                     inertia(0, 2), inertia(1, 2)))));
    KdlRobot kdl_robot(chain, kdl::gravityInBase(model, g_world));
    Workspace ws(loaded);
    for (int k = 0; k < kStates; ++k) {
      const State s = randomState(model, rng);
      const VecX tau = dynamics::rnea(loaded, ws, s.q, s.qd, s.qdd, g_world, noFriction());
      ASSERT_LE(relativeError(tau, kdl_robot.inverseDynamics(s)), 1e-9);
      if (k % 10 == 0) {
        ASSERT_LE(relativeError(dynamics::massMatrix(loaded, ws, s.q, noFriction()), kdl_robot.mass(s.q)), 1e-9);
      }
    }
    // The unloaded model is untouched and the loaded one is heavier.
    EXPECT_EQ(loaded.dof(), model.dof());
    EXPECT_NEAR(loaded.joints.back().inertial.mass, model.joints.back().inertial.mass + mass, 1e-12);
  });
}

// ---- 8. workspace reuse and allocations ---------------------------------------------------

struct Results {
  VecX tau, Q, c, qdd;
  MatX A;
  double energy = 0.0;
  bool operator==(const Results& o) const {
    return tau == o.tau && Q == o.Q && c == o.c && qdd == o.qdd && A == o.A && energy == o.energy;
  }
};

enum Call { kRnea, kMass, kGravity, kCoriolis, kForward, kEnergy, kCalls };

void runCall(Call call, const RobotModel& model, Workspace& ws, const State& s, Results& r) {
  const Vec3 g = dynamics::standardGravity();
  switch (call) {
    case kRnea: r.tau = dynamics::rnea(model, ws, s.q, s.qd, s.qdd, g); break;
    case kMass: r.A = dynamics::massMatrix(model, ws, s.q); break;
    case kGravity: r.Q = dynamics::gravityVector(model, ws, s.q, g); break;
    case kCoriolis: r.c = dynamics::coriolisVector(model, ws, s.q, s.qd); break;
    case kForward:
      r.qdd.resize(model.dof());
      dynamics::forwardDynamics(model, ws, s.q, s.qd, s.qdd, r.qdd, g);
      break;
    case kEnergy: r.energy = dynamics::totalEnergy(model, ws, s.q, s.qd, g); break;
    default: break;
  }
}

TEST(NewtonEuler, WorkspaceReuseGivesIdenticalResults) {
  std::vector<RobotModel> robots = invertibleRobots();
  ASSERT_FALSE(robots.empty());
  std::mt19937_64 rng(13);
  for (RobotModel& m : robots) m = withRandomFriction(m, rng);
  // Reference: a fresh workspace for every single call.
  std::vector<std::vector<State>> states(robots.size());
  std::vector<std::vector<Results>> expected(robots.size());
  for (std::size_t r = 0; r < robots.size(); ++r)
    for (int k = 0; k < 20; ++k) {
      states[r].push_back(randomState(robots[r], rng));
      Results res;
      for (int c = 0; c < kCalls; ++c) {
        Workspace fresh(robots[r]);
        runCall(static_cast<Call>(c), robots[r], fresh, states[r].back(), res);
      }
      expected[r].push_back(res);
    }
  // One workspace per robot, all alive at once, calls interleaved across robots, states and
  // functions in a random order.
  std::vector<Workspace> workspaces;
  for (const RobotModel& m : robots) workspaces.emplace_back(m);
  std::vector<std::vector<Results>> got(robots.size());
  for (std::size_t r = 0; r < robots.size(); ++r) got[r].resize(states[r].size());
  struct Job {
    std::size_t robot;
    int state;
    Call call;
  };
  std::vector<Job> jobs;
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t r = 0; r < robots.size(); ++r)
      for (int k = 0; k < static_cast<int>(states[r].size()); ++k)
        for (int c = 0; c < kCalls; ++c) jobs.push_back({r, k, static_cast<Call>(c)});
  std::shuffle(jobs.begin(), jobs.end(), rng);
  for (const Job& j : jobs) runCall(j.call, robots[j.robot], workspaces[j.robot], states[j.robot][j.state], got[j.robot][j.state]);
  for (std::size_t r = 0; r < robots.size(); ++r)
    for (std::size_t k = 0; k < states[r].size(); ++k)
      EXPECT_TRUE(got[r][k] == expected[r][k]) << robots[r].name << " state " << k;
}

// External wrenches live in the workspace; the gravity and Coriolis vectors ignore them.
TEST(NewtonEuler, GravityAndCoriolisIgnoreExternalWrenches) {
  const std::vector<RobotModel> robots = bundledRobots();
  ASSERT_FALSE(robots.empty());
  std::mt19937_64 rng(14);
  forEachRobot(robots, [&](const RobotModel& model) {
    SCOPED_TRACE(model.name);
    Workspace clean(model), loaded(model);
    loaded.addExternalWrench(model.dof(), Vec3(10, -20, 30), Vec3(1, 2, 3), model.T_flange_tool.translation());
    const State s = randomState(model, rng);
    EXPECT_EQ(VecX(dynamics::gravityVector(model, clean, s.q)), VecX(dynamics::gravityVector(model, loaded, s.q)));
    EXPECT_EQ(VecX(dynamics::coriolisVector(model, clean, s.q, s.qd)),
              VecX(dynamics::coriolisVector(model, loaded, s.q, s.qd)));
    // ... and rnea does use them.
    EXPECT_NE(VecX(dynamics::rnea(model, clean, s.q, s.qd, s.qdd)), VecX(dynamics::rnea(model, loaded, s.q, s.qd, s.qdd)));
  });
}

TEST(NewtonEuler, NoHeapAllocationPerCall) {
  if (!COPLAN_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counting needs malloc interposition, which AddressSanitizer forbids";
  const std::vector<RobotModel> robots = invertibleRobots();
  ASSERT_FALSE(robots.empty());
  std::mt19937_64 rng(15);
  // Self-check: the counter sees both operator new and Eigen's allocations.
  g_allocations = 0;
  g_count_allocations = true;
  {
    std::vector<double>* v = new std::vector<double>(10);
    VecX x = VecX::Ones(100);
    delete v;
    (void)x;
  }
  g_count_allocations = false;
  ASSERT_GE(g_allocations.load(), 3);

  forEachRobot(robots, [&](const RobotModel& model) {
    SCOPED_TRACE(model.name);
    const int n = model.dof();
    Workspace ws(model);
    const State s = randomState(model, rng);
    VecX qdd(n);
    MatX batch_q = s.q.replicate(1, 21), batch_tau(n, 21);
    const Vec3 g = dynamics::standardGravity();
    ws.addExternalWrench(n, Vec3(1, 2, 3), Vec3(0.1, 0.2, 0.3), model.T_flange_tool.translation());
    const std::pair<const char*, std::function<void()>> calls[] = {
        {"rnea", [&] { dynamics::rnea(model, ws, s.q, s.qd, s.qdd, g); }},
        {"rneaBatch", [&] { dynamics::rneaBatch(model, ws, batch_q, batch_q, batch_q, batch_tau, g); }},
        {"massMatrix", [&] { dynamics::massMatrix(model, ws, s.q); }},
        {"gravityVector", [&] { dynamics::gravityVector(model, ws, s.q, g); }},
        {"coriolisVector", [&] { dynamics::coriolisVector(model, ws, s.q, s.qd); }},
        {"forwardDynamics", [&] { dynamics::forwardDynamics(model, ws, s.q, s.qd, s.qdd, qdd, g); }},
        {"totalEnergy", [&] { dynamics::totalEnergy(model, ws, s.q, s.qd, g); }},
        {"clear/addExternalWrench",
         [&] {
           ws.clearExternalWrenches();
           ws.addExternalWrench(n, Vec3(1, 2, 3), Vec3(0.1, 0.2, 0.3), model.T_flange_tool.translation());
         }},
    };
    for (const auto& [name, call] : calls) {
      call();  // warm-up: a first call may size things lazily
      g_allocations = 0;
      g_count_allocations = true;
      for (int k = 0; k < 10; ++k) call();
      g_count_allocations = false;
      EXPECT_EQ(g_allocations.load(), 0) << "heap allocations in 10 calls of " << name;
    }
  });
}

}  // namespace
