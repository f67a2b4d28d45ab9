// Forward kinematics, Jacobians, J̇q̇ and manipulability (SPEC §1-2, thesis 2.4-2.15, 4.4),
// each checked against a different answer: matrices typed out from [2.4], closed forms of the
// planar 2R arm, central finite differences of the forward model, and the thesis's example
// 4.4.2 with the numerical differentiation of appendix B.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "coplan/geometry/kinematics.hpp"
#include "coplan/geometry/robot_io.hpp"
#include "kdl_chain.hpp"

using namespace coplan;

namespace {

constexpr double kPi = 3.14159265358979323846;

VecX randomConfig(const RobotModel& model, std::mt19937_64& rng) {
  VecX q(model.dof());
  for (int j = 0; j < model.dof(); ++j) {
    const JointLimits& l = model.joints[static_cast<std::size_t>(j)].limits;
    q(j) = std::uniform_real_distribution<double>(l.q_min, l.q_max)(rng);
  }
  return q;
}

VecX randomVector(int n, std::mt19937_64& rng, double scale = 1.0) {
  VecX v(n);
  std::uniform_real_distribution<double> u(-scale, scale);
  for (int j = 0; j < n; ++j) v(j) = u(rng);
  return v;
}

/// Rot(x, alpha) Trans(x, d) Rot(z, theta) Trans(z, r), composed from Eigen primitives.
Pose composedMdh(double alpha, double d, double theta, double r) {
  return Pose(Eigen::AngleAxisd(alpha, Vec3::UnitX())) * Eigen::Translation3d(d, 0, 0) *
         Eigen::AngleAxisd(theta, Vec3::UnitZ()) * Eigen::Translation3d(0, 0, r);
}

}  // namespace

// ---- forward model ------------------------------------------------------------------------

TEST(Kinematics, MdhTransformMatchesTypedMatrixAndComposition) {
  // [2.4] typed out for alpha = 0.7, d = 0.3, theta = -1.1, r = 0.45.
  const double a = 0.7, d = 0.3, t = -1.1, r = 0.45;
  const double ca = std::cos(a), sa = std::sin(a), ct = std::cos(t), st = std::sin(t);
  Mat4 expected;
  expected << ct, -st, 0, d,                //
      ca * st, ca * ct, -sa, -r * sa,       //
      sa * st, sa * ct, ca, r * ca,         //
      0, 0, 0, 1;
  EXPECT_TRUE(mdhTransform(a, d, t, r).matrix().isApprox(expected, 1e-15));
  EXPECT_TRUE(mdhTransform(a, d, t, r).matrix().isApprox(composedMdh(a, d, t, r).matrix(), 1e-14));

  // Joint variable: revolute adds q to theta, prismatic adds q to r [SPEC §1].
  Joint rev;
  rev.alpha = a, rev.d = d, rev.theta = 0.2, rev.r = r;
  EXPECT_TRUE(rev.transform(-1.3).matrix().isApprox(composedMdh(a, d, -1.1, r).matrix(), 1e-14));
  Joint pri = rev;
  pri.type = JointType::Prismatic;
  pri.theta = t, pri.r = 0.1;
  EXPECT_TRUE(pri.transform(0.35).matrix().isApprox(composedMdh(a, d, t, 0.45).matrix(), 1e-14));
}

TEST(Kinematics, FramesAreProductsOfJointTransformsForEveryRobot) {
  std::mt19937_64 rng(11);
  for (const std::string& name : bundledRobotNames()) {
    SCOPED_TRACE(name);
    const RobotModel model = loadRobot(name);
    KinematicsWorkspace ws(model);
    ASSERT_EQ(static_cast<int>(ws.T_base_frame.size()), model.dof() + 2);
    for (int trial = 0; trial < 5; ++trial) {
      const VecX q = randomConfig(model, rng);
      forwardKinematics(model, ws, q);
      EXPECT_TRUE(ws.q.isApprox(q));
      Mat4 T = Mat4::Identity();  // 0T_j [2.5]
      for (int j = 0; j <= model.dof(); ++j) {
        if (j > 0) {
          const Joint& jt = model.joints[static_cast<std::size_t>(j - 1)];
          T = T * composedMdh(jt.alpha, jt.d, jt.revolute() ? jt.theta + q(j - 1) : jt.theta,
                              jt.revolute() ? jt.r : jt.r + q(j - 1))
                      .matrix();
        }
        EXPECT_TRUE(framePose(model, ws, j, Expressed::Base).matrix().isApprox(T, 1e-12)) << "frame " << j;
        EXPECT_TRUE(framePose(model, ws, j, Expressed::World).matrix().isApprox(model.T_world_base.matrix() * T, 1e-12))
            << "frame " << j;
      }
      const Mat4 T_world_tool = model.T_world_base.matrix() * T * model.T_flange_tool.matrix();  // [2.46]
      EXPECT_TRUE(framePose(model, ws, ws.toolFrame(), Expressed::World).matrix().isApprox(T_world_tool, 1e-12));
      EXPECT_TRUE(toolPose(model, ws, q).matrix().isApprox(T_world_tool, 1e-12));
    }
  }
}

// forwardKinematics keeps each joint's cos/sin(alpha) in the workspace: a model whose alpha
// changed (the same workspace, a copy of the model with other twists) must get its own.
TEST(Kinematics, WorkspaceFollowsChangedTwistAngles) {
  std::mt19937_64 rng(12);
  RobotModel model = loadRobot("puma560");
  KinematicsWorkspace ws(model);
  const VecX q = randomConfig(model, rng);
  forwardKinematics(model, ws, q);
  const Pose before = ws.T_base_frame[static_cast<std::size_t>(model.dof())];
  for (Joint& j : model.joints) j.alpha += 0.3;
  forwardKinematics(model, ws, q);
  KinematicsWorkspace fresh(model);
  forwardKinematics(model, fresh, q);
  for (int j = 0; j <= model.dof() + 1; ++j)
    EXPECT_TRUE(ws.T_base_frame[static_cast<std::size_t>(j)].matrix().isApprox(
        fresh.T_base_frame[static_cast<std::size_t>(j)].matrix(), 1e-14))
        << "frame " << j;
  EXPECT_FALSE(ws.T_base_frame[static_cast<std::size_t>(model.dof())].matrix().isApprox(before.matrix(), 1e-3));
}

TEST(Kinematics, Planar2GraspPointClosedForm) {
  const RobotModel model = loadRobot("planar2");
  ASSERT_EQ(model.dof(), 2);
  const double l1 = 0.5, l2 = 0.2;  // SPEC §6.1
  ASSERT_DOUBLE_EQ(model.joints[1].d, l1);
  ASSERT_TRUE(model.T_flange_tool.translation().isApprox(Vec3(l2, 0, 0)));
  Mat4 W_T_0;  // SPEC §6.1
  W_T_0 << 0, 0, 1, 2, 1, 0, 0, 2, 0, 1, 0, 0, 0, 0, 0, 1;
  ASSERT_TRUE(model.T_world_base.matrix().isApprox(W_T_0, 1e-15));

  KinematicsWorkspace ws(model);
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const VecX q = randomConfig(model, rng);
    const double c1 = std::cos(q(0)), s1 = std::sin(q(0));
    const double c12 = std::cos(q(0) + q(1)), s12 = std::sin(q(0) + q(1));
    const Vec3 p_base(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, 0.0);
    const Vec3 p_world(2.0, 2.0 + p_base.x(), p_base.y());  // W_T_0 applied by hand
    forwardKinematics(model, ws, q);
    EXPECT_LT((framePose(model, ws, ws.toolFrame(), Expressed::Base).translation() - p_base).norm(), 1e-14);
    EXPECT_LT((toolPose(model, ws, q).translation() - p_world).norm(), 1e-14);
  }
}

// ---- Jacobians against finite differences -------------------------------------------------

namespace {

/// Column k of the geometric Jacobian by central differences of the forward model: the
/// origin's velocity and the angular velocity log(R(q+h) R(q-h)^T) / (2h), in `in` axes.
Jacobian finiteDifferenceJacobian(const RobotModel& model, KinematicsWorkspace& ws, const VecX& q, int frame,
                                  Expressed in, double h) {
  Jacobian J(6, model.dof());
  for (int k = 0; k < model.dof(); ++k) {
    VecX qp = q, qm = q;
    qp(k) += h;
    qm(k) -= h;
    forwardKinematics(model, ws, qp);
    const Pose Tp = framePose(model, ws, frame, in);
    forwardKinematics(model, ws, qm);
    const Pose Tm = framePose(model, ws, frame, in);
    J.col(k).head<3>() = (Tp.translation() - Tm.translation()) / (2 * h);
    J.col(k).tail<3>() = rotationError(Tm.linear(), Tp.linear()) / (2 * h);
  }
  return J;
}

Jacobian analyticJacobian(const RobotModel& model, KinematicsWorkspace& ws, const VecX& q, int frame, Expressed in) {
  forwardKinematics(model, ws, q);
  Jacobian J(6, model.dof());
  frameJacobian(model, ws, frame, in, J);
  return J;
}

}  // namespace

TEST(Kinematics, JacobianMatchesFiniteDifferencesForEveryFrameOfEveryRobot) {
  std::mt19937_64 rng(5);
  const double h = 1e-6;
  for (const std::string& name : bundledRobotNames()) {
    SCOPED_TRACE(name);
    const RobotModel model = loadRobot(name);
    KinematicsWorkspace ws(model);
    for (int trial = 0; trial < 10; ++trial) {
      const VecX q = randomConfig(model, rng);
      for (int frame = 0; frame <= ws.toolFrame(); ++frame) {
        for (Expressed in : {Expressed::Base, Expressed::World}) {
          const Jacobian J = analyticJacobian(model, ws, q, frame, in);
          const Jacobian J_fd = finiteDifferenceJacobian(model, ws, q, frame, in, h);
          EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), 1e-6)
              << "frame " << frame << (in == Expressed::World ? " world" : " base") << "\nJ =\n"
              << J << "\nJ_fd =\n"
              << J_fd;
          // Joints beyond the frame do not move it [2.13].
          for (int k = frame; k < model.dof(); ++k) EXPECT_EQ(J.col(k).norm(), 0.0) << "frame " << frame;
        }
      }
    }
  }
}

TEST(Kinematics, JdotQdotMatchesFiniteDifferencesAlongTheMotion) {
  // d/dt (J q̇) at q̈ = 0 is J̇ q̇ ≈ (J(q + h q̇) − J(q − h q̇)) q̇ / (2h)   [2.12]
  std::mt19937_64 rng(8);
  const double h = 1e-6;
  for (const std::string& name : bundledRobotNames()) {
    SCOPED_TRACE(name);
    const RobotModel model = loadRobot(name);
    KinematicsWorkspace ws(model);
    for (int trial = 0; trial < 10; ++trial) {
      const VecX q = randomConfig(model, rng);
      const VecX qd = randomVector(model.dof(), rng, 2.0);
      const VecX qdd = randomVector(model.dof(), rng, 5.0);
      for (int frame = 1; frame <= ws.toolFrame(); ++frame) {
        for (Expressed in : {Expressed::Base, Expressed::World}) {
          const VecX qp = q + h * qd, qm = q - h * qd;
          const Vec6 jdqd_fd =
              (analyticJacobian(model, ws, qp, frame, in) - analyticJacobian(model, ws, qm, frame, in)) * qd / (2 * h);
          const Vec6 jdqd = frameJdotQdot(model, ws, q, qd, frame, in);
          EXPECT_LT((jdqd - jdqd_fd).cwiseAbs().maxCoeff(), 1e-6) << "frame " << frame << "\n"
                                                                   << jdqd.transpose() << "\n"
                                                                   << jdqd_fd.transpose();
          // frameMotion: (v; w) = J q̇ and (a; ẇ) = J q̈ + J̇ q̇ [2.10, 2.12].
          const Jacobian J = analyticJacobian(model, ws, q, frame, in);
          const FrameMotion m = frameMotion(model, ws, q, qd, qdd, frame, in);
          const Vec6 twist = J * qd, accel = J * qdd + jdqd;
          EXPECT_LT((m.v - twist.head<3>()).norm(), 1e-12) << "frame " << frame;
          EXPECT_LT((m.w - twist.tail<3>()).norm(), 1e-12) << "frame " << frame;
          EXPECT_LT((m.a - accel.head<3>()).norm(), 1e-10) << "frame " << frame;
          EXPECT_LT((m.wd - accel.tail<3>()).norm(), 1e-10) << "frame " << frame;
        }
      }
    }
  }
}

TEST(Kinematics, GraspPointPoseJacobianAndJdotQdotMatchKdl) {
  // orocos KDL on a chain built from the same MDH rows (tests/support/kdl_chain.hpp): tip pose,
  // Jacobian (reference point the tip, base axes) and J̇q̇ (hybrid representation).
  std::mt19937_64 rng(13);
  for (const std::string& name : bundledRobotNames()) {
    SCOPED_TRACE(name);
    const RobotModel model = loadRobot(name);
    KinematicsWorkspace ws(model);
    const KDL::Chain chain = kdl::makeChain(model);
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::ChainJntToJacSolver jac(chain);
    KDL::ChainJntToJacDotSolver jacdot(chain);
    const unsigned int n = static_cast<unsigned int>(model.dof());
    KDL::JntArray q_kdl(n);
    KDL::JntArrayVel qqd_kdl(n);
    KDL::Jacobian J_kdl(n);
    KDL::Frame T_kdl;
    KDL::Twist jdqd_kdl;
    for (int trial = 0; trial < 10; ++trial) {
      const VecX q = randomConfig(model, rng), qd = randomVector(model.dof(), rng, 2.0);
      kdl::toJntArray(q, q_kdl);
      qqd_kdl.q = q_kdl;
      kdl::toJntArray(qd, qqd_kdl.qdot);
      ASSERT_GE(fk.JntToCart(q_kdl, T_kdl), 0);
      ASSERT_GE(jac.JntToJac(q_kdl, J_kdl), 0);
      ASSERT_GE(jacdot.JntToJacDot(qqd_kdl, jdqd_kdl), 0);

      forwardKinematics(model, ws, q);
      EXPECT_TRUE(framePose(model, ws, ws.toolFrame(), Expressed::Base)
                      .matrix()
                      .isApprox(kdl::fromKdl(T_kdl).matrix(), 1e-12));
      Jacobian J(6, model.dof());
      frameJacobian(model, ws, ws.toolFrame(), Expressed::Base, J);
      EXPECT_LT((J - kdl::fromKdl(J_kdl)).cwiseAbs().maxCoeff(), 1e-12);
      const Vec6 jdqd = frameJdotQdot(model, ws, q, qd, ws.toolFrame(), Expressed::Base);
      Vec6 jdqd_ref;
      jdqd_ref << kdl::fromKdl(jdqd_kdl.vel), kdl::fromKdl(jdqd_kdl.rot);
      EXPECT_LT((jdqd - jdqd_ref).cwiseAbs().maxCoeff(), 1e-10) << jdqd.transpose() << "\n" << jdqd_ref.transpose();
    }
  }
}

// ---- thesis example 4.4.2 -----------------------------------------------------------------

namespace {

/// Synchronised trapezoid [3.6-3.8]: every joint accelerates for tau, cruises, and brakes for
/// tau; the slowest joint (at v_max, a_max) sets tau = v_max / a_max and t_f = tau + |D|/v_max;
/// the others keep the same phase times with speed |D| / (t_f - tau) [SPEC §5].
struct SyncTrapezoid {
  VecX q_i, D, v, a;  // start, displacement, cruise speed and acceleration per joint (signed)
  double tau = 0.0, t_f = 0.0;

  SyncTrapezoid(const VecX& qi, const VecX& qf, double v_max, double a_max) : q_i(qi), D(qf - qi) {
    const double D_max = D.cwiseAbs().maxCoeff();
    EXPECT_GE(D_max, v_max * v_max / a_max);  // the trapezoid exists (else bang-bang)
    tau = v_max / a_max;
    t_f = tau + D_max / v_max;
    v = D / (t_f - tau);
    a = v / tau;
  }
  void at(double t, VecX& q, VecX& qd, VecX& qdd) const {
    t = std::min(std::max(t, 0.0), t_f);
    if (t < tau) {
      q = q_i + 0.5 * a * t * t, qd = a * t, qdd = a;
    } else if (t <= t_f - tau) {
      q = q_i + v * (t - 0.5 * tau), qd = v, qdd.setZero();
    } else {
      const double s = t_f - t;
      q = q_i + D - 0.5 * a * s * s, qd = a * s, qdd = -a;
    }
  }
};

}  // namespace

TEST(Kinematics, Thesis442GraspVelocityByJacobianMatchesNumericalDifferentiation) {
  // planar2 with its base W_T_0 (SPEC §6.1); joints from (pi/6, pi/3) to (2pi/3, 0), inside the
  // limits q1 in [0, pi], q2 in [-pi/2, 3pi/2]; v_max = 1 rad/s, a_max = 2 rad/s^2: joint 1 is
  // the slowest (|D1| = pi/2), tau = 0.5 s, t_f = 0.5 + pi/2 = 2.0708 s; joint 2 (|D2| = pi/3)
  // keeps the same phase times. Sampled every h = 0.01 s [thesis 4.4.2].
  const RobotModel model = loadRobot("planar2");
  KinematicsWorkspace ws(model);
  VecX q_i(2), q_f(2);
  q_i << kPi / 6, kPi / 3;
  q_f << 2 * kPi / 3, 0.0;
  const SyncTrapezoid law(q_i, q_f, 1.0, 2.0);
  ASSERT_NEAR(law.t_f, 0.5 + kPi / 2, 1e-12);

  struct Errors {
    double v_smooth = 0, v_switch = 0, a_smooth = 0;
  };
  // Appendix B: v_i = (y_(i+1) − y_(i−1)) / 2h, a_i = (y_(i+1) − 2 y_i + y_(i−1)) / h², zero at both ends.
  const auto compare = [&](double h) {
    const int N = static_cast<int>(std::ceil(law.t_f / h));
    std::vector<Vec3> p(static_cast<std::size_t>(N) + 1);
    VecX q(2), qd(2), qdd(2);
    for (int i = 0; i <= N; ++i) {
      law.at(i * h, q, qd, qdd);
      p[static_cast<std::size_t>(i)] = toolPose(model, ws, q).translation();
    }
    Errors err;
    const double switches[] = {law.tau, law.t_f - law.tau, law.t_f};  // q̈ jumps (rest after t_f)
    for (int i = 0; i <= N; ++i) {
      const double t = std::min(i * h, law.t_f);
      law.at(t, q, qd, qdd);
      EXPECT_TRUE(withinLimits(model, q, 1e-12));
      const FrameMotion m = frameMotion(model, ws, q, qd, qdd, ws.toolFrame(), Expressed::World);
      const std::size_t k = static_cast<std::size_t>(i);
      Vec3 v_fd = Vec3::Zero(), a_fd = Vec3::Zero();
      if (i > 0 && i < N) {
        v_fd = (p[k + 1] - p[k - 1]) / (2 * h);
        a_fd = (p[k + 1] - 2 * p[k] + p[k - 1]) / (h * h);
      }
      // Velocity by the Jacobian [2.10], world axes.
      forwardKinematics(model, ws, q);
      Jacobian J(6, 2);
      frameJacobian(model, ws, ws.toolFrame(), Expressed::World, J);
      const Vec3 v_jac = J.topRows<3>() * qd;
      EXPECT_LT((v_jac - m.v).norm(), 1e-12);
      bool near_switch = false;
      for (double ts : switches) near_switch = near_switch || std::abs(t - ts) < 1.5 * h;
      const double ev = (v_jac - v_fd).norm();
      if (near_switch) {
        err.v_switch = std::max(err.v_switch, ev);
      } else {
        err.v_smooth = std::max(err.v_smooth, ev);
        if (i > 0 && i < N) err.a_smooth = std::max(err.a_smooth, (m.a - a_fd).norm());
      }
    }
    return err;
  };

  const Errors e1 = compare(0.01), e2 = compare(0.005);
  std::printf("thesis 4.4.2, h = 0.01: max |v_J - v_fd| = %.3e m/s (%.3e near the phase switches), "
              "max |a - a_fd| = %.3e m/s^2; h = 0.005: %.3e m/s, %.3e m/s^2\n",
              e1.v_smooth, e1.v_switch, e1.a_smooth, e2.v_smooth, e2.a_smooth);
  // O(h^2) away from the switches: h^2/6 max|p'''| (velocity), h^2/12 max|p''''| (acceleration).
  // Each link of length l at absolute angle phi (phi''' = 0 inside a phase) contributes
  // |p'''| <= l (phi'^3 + 3|phi' phi''|) and |p''''| <= l (phi'^4 + 6 phi'^2 |phi''| + 3 phi''^2);
  // with |q1'| <= 1, |q1''| <= 2, |q2'| <= 2/3, |q2''| <= 4/3: |p'''| < 8 m/s^3, |p''''| < 32 m/s^4,
  // i.e. 1.3e-4 m/s and 2.7e-4 m/s^2 at h = 0.01 (measured: 5.1e-5 m/s and 6.8e-5 m/s^2).
  EXPECT_LT(e1.v_smooth, 2e-4);
  EXPECT_LT(e1.a_smooth, 5e-4);
  // At a switch the acceleration jumps (|Δq̈| = 2 rad/s^2): O(h) there, h |Δp̈| / 4 < 1e-2.
  EXPECT_LT(e1.v_switch, 1e-2);
  // Halving h divides the smooth-part error by about 4 (second order), by at least 3.
  EXPECT_LT(e2.v_smooth, e1.v_smooth / 3.0);
  EXPECT_LT(e2.a_smooth, e1.a_smooth / 3.0);
}

// ---- manipulability and singularities -----------------------------------------------------

TEST(Kinematics, Planar2ManipulabilityClosedForm) {
  const RobotModel model = loadRobot("planar2");
  KinematicsWorkspace ws(model);
  const double l1 = 0.5, l2 = 0.2;
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 50; ++trial) {
    const VecX q = randomConfig(model, rng);
    // Translational rows of the plane: |det J| = l1 l2 |sin q2|.
    EXPECT_NEAR(manipulability(model, ws, q, true), l1 * l2 * std::abs(std::sin(q(1))), 1e-14);
  }
  VecX stretched(2), folded(2), bent(2);
  stretched << 1.0, 0.0;
  folded << 1.0, kPi;
  bent << 1.0, kPi / 2;
  EXPECT_LT(manipulability(model, ws, stretched, true), 1e-15);
  EXPECT_LT(manipulability(model, ws, folded, true), 1e-15);
  EXPECT_NEAR(manipulability(model, ws, bent, true), l1 * l2, 1e-14);

  // sigma_min -> 0 as the arm stretches; the product of the singular values is the measure.
  EXPECT_LT(singularityMeasure(model, ws, stretched, true).sigma_min, 1e-15);
  EXPECT_LT(singularityMeasure(model, ws, stretched, true).inverse_condition, 1e-14);
  double previous = singularityMeasure(model, ws, bent, true).sigma_min;
  EXPECT_GT(previous, 0.1);
  for (double q2 : {0.5, 0.1, 1e-2, 1e-3, 1e-4}) {
    VecX q(2);
    q << 1.0, q2;
    const SingularityMeasure s = singularityMeasure(model, ws, q, true);
    EXPECT_LT(s.sigma_min, previous) << "q2 = " << q2;
    EXPECT_GT(s.inverse_condition, 0.0);
    EXPECT_LE(s.inverse_condition, 1.0);
    previous = s.sigma_min;
  }
  EXPECT_LT(previous, 1e-4);
}

TEST(Kinematics, WithinLimits) {
  const RobotModel model = loadRobot("planar2");
  VecX q(2);
  q << 0.0, 3 * kPi / 2;  // both on a bound
  EXPECT_TRUE(withinLimits(model, q));
  q(0) = -1e-9;
  EXPECT_FALSE(withinLimits(model, q));
  EXPECT_TRUE(withinLimits(model, q, 1e-8));
}
