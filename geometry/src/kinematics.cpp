#include "coplan/geometry/kinematics.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace coplan {

namespace {
void checkSize(const RobotModel& model, Eigen::Index size, const char* what) {
  if (size != model.dof())
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(model.dof()) +
                                " joint values for robot '" + model.name + "', got " + std::to_string(size));
}
void checkFrame(const KinematicsWorkspace& ws, int frame) {
  if (frame < 0 || frame > ws.toolFrame())
    throw std::out_of_range("frame index " + std::to_string(frame) + " outside [0, " +
                            std::to_string(ws.toolFrame()) + "]");
}
}  // namespace

KinematicsWorkspace::KinematicsWorkspace(const RobotModel& model)
    : T_base_frame(static_cast<std::size_t>(model.dof()) + 2, Pose::Identity()),
      q(VecX::Zero(model.dof())),
      J(Jacobian::Zero(6, model.dof())),
      alpha_trig(static_cast<std::size_t>(model.dof()), {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}) {}

void forwardKinematics(const RobotModel& model, KinematicsWorkspace& ws, const Eigen::Ref<const VecX>& q) {
  checkSize(model, q.size(), "forwardKinematics");
  const int n = model.dof();
  if (ws.alpha_trig.size() != static_cast<std::size_t>(n))
    ws.alpha_trig.assign(static_cast<std::size_t>(n), {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0});
  ws.T_base_frame[0].setIdentity();
  // T_0_(j+1) = T_0_j (j)T_(j+1) [2.5], with (j)T_(j+1) = Rot(x, alpha) Trans(x, d) Rot(z, theta)
  // Trans(z, r) [2.1] multiplied out: with c0, c1, c2 the columns of R_0_j, the new z axis is
  // cos(alpha) c2 - sin(alpha) c1, u = cos(alpha) c1 + sin(alpha) c2, the new x and y axes are
  // cos(theta) c0 + sin(theta) u and cos(theta) u - sin(theta) c0, and the origin moves by
  // d c0 + r z (about 40 operations instead of a 4 x 4 product; alpha's sine and cosine kept).
  for (int j = 0; j < n; ++j) {
    const Joint& J = model.joints[static_cast<std::size_t>(j)];
    auto& trig = ws.alpha_trig[static_cast<std::size_t>(j)];
    if (!(trig[0] == J.alpha)) trig = {J.alpha, std::cos(J.alpha), std::sin(J.alpha)};
    const double ca = trig[1], sa = trig[2];
    const double theta = J.revolute() ? J.theta + q[j] : J.theta;
    const double r = J.revolute() ? J.r : J.r + q[j];
    const double ct = std::cos(theta), st = std::sin(theta);
    const Pose& P = ws.T_base_frame[static_cast<std::size_t>(j)];
    Pose& N = ws.T_base_frame[static_cast<std::size_t>(j) + 1];
    const Vec3 c0 = P.linear().col(0), c1 = P.linear().col(1), c2 = P.linear().col(2);
    const Vec3 u = ca * c1 + sa * c2;
    const Vec3 z = ca * c2 - sa * c1;
    N.linear().col(0) = ct * c0 + st * u;
    N.linear().col(1) = ct * u - st * c0;
    N.linear().col(2) = z;
    N.translation() = P.translation() + J.d * c0 + r * z;
    N.makeAffine();
  }
  ws.T_base_frame[n + 1] = ws.T_base_frame[n] * model.T_flange_tool;
  ws.q = q;
}

Pose framePose(const RobotModel& model, const KinematicsWorkspace& ws, int frame, Expressed in) {
  checkFrame(ws, frame);
  return in == Expressed::World ? model.T_world_base * ws.T_base_frame[frame] : ws.T_base_frame[frame];
}

Pose toolPose(const RobotModel& model, KinematicsWorkspace& ws, const Eigen::Ref<const VecX>& q) {
  forwardKinematics(model, ws, q);
  return model.T_world_base * ws.T_base_frame[ws.toolFrame()];
}

void frameJacobian(const RobotModel& model, const KinematicsWorkspace& ws, int frame, Expressed in,
                   Eigen::Ref<Jacobian> J) {
  checkFrame(ws, frame);
  if (J.rows() != 6 || J.cols() != model.dof()) throw std::invalid_argument("frameJacobian: J must be 6 x dof");
  const int n = model.dof();
  const Vec3 p_m = ws.T_base_frame[frame].translation();
  const int last = std::min(frame, n);  // joints 1..last move the frame
  for (int k = 1; k <= n; ++k) {
    auto col = J.col(k - 1);
    if (k > last) {
      col.setZero();
      continue;
    }
    const Vec3 a_k = ws.T_base_frame[k].linear().col(2);
    if (model.joints[k - 1].revolute()) {
      col.head<3>() = a_k.cross(p_m - ws.T_base_frame[k].translation());  // [2.13]
      col.tail<3>() = a_k;
    } else {
      col.head<3>() = a_k;
      col.tail<3>().setZero();
    }
  }
  if (in == Expressed::World) {
    const Mat3 R = model.T_world_base.linear();
    for (int k = 0; k < n; ++k) {
      J.col(k).head<3>() = R * J.col(k).head<3>();
      J.col(k).tail<3>() = R * J.col(k).tail<3>();
    }
  }
}

FrameMotion frameMotion(const RobotModel& model, KinematicsWorkspace& ws, const Eigen::Ref<const VecX>& q,
                        const Eigen::Ref<const VecX>& qd, const Eigen::Ref<const VecX>& qdd, int frame,
                        Expressed in) {
  checkSize(model, qd.size(), "frameMotion (qd)");
  checkSize(model, qdd.size(), "frameMotion (qdd)");
  forwardKinematics(model, ws, q);
  checkFrame(ws, frame);
  // Forward recursion [2.28-2.32] with all vectors in base axes; origin velocities.
  Vec3 w = Vec3::Zero(), wd = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero();
  const int n = model.dof();
  for (int k = 1; k <= frame; ++k) {
    const Vec3 r = ws.T_base_frame[k].translation() - ws.T_base_frame[k - 1].translation();
    v += w.cross(r);
    a += wd.cross(r) + w.cross(w.cross(r));
    if (k > n) break;  // the tool frame is rigid on body n
    const Vec3 z = ws.T_base_frame[k].linear().col(2);
    const double qdk = qd[k - 1], qddk = qdd[k - 1];
    if (model.joints[k - 1].revolute()) {
      wd += qddk * z + w.cross(qdk * z);
      w += qdk * z;
    } else {
      v += qdk * z;
      a += qddk * z + 2.0 * w.cross(qdk * z);
    }
  }
  FrameMotion m{v, w, a, wd};
  if (in == Expressed::World) {
    const Mat3 R = model.T_world_base.linear();
    m.v = R * m.v;
    m.w = R * m.w;
    m.a = R * m.a;
    m.wd = R * m.wd;
  }
  return m;
}

Vec6 frameJdotQdot(const RobotModel& model, KinematicsWorkspace& ws, const Eigen::Ref<const VecX>& q,
                   const Eigen::Ref<const VecX>& qd, int frame, Expressed in) {
  const FrameMotion m = frameMotion(model, ws, q, qd, VecX::Zero(model.dof()), frame, in);
  Vec6 out;
  out << m.a, m.wd;
  return out;
}

namespace {
Eigen::VectorXd toolSingularValues(const RobotModel& model, KinematicsWorkspace& ws, const Eigen::Ref<const VecX>& q,
                                   bool translational_only) {
  forwardKinematics(model, ws, q);
  frameJacobian(model, ws, ws.toolFrame(), Expressed::Base, ws.J);
  const MatX J = translational_only ? MatX(ws.J.topRows<3>()) : MatX(ws.J);
  return Eigen::JacobiSVD<MatX>(J).singularValues();
}
}  // namespace

double manipulability(const RobotModel& model, KinematicsWorkspace& ws, const Eigen::Ref<const VecX>& q,
                      bool translational_only) {
  // Product of the singular values: sqrt(det(J J^T)) (Yoshikawa) when J has at least as many
  // columns as rows, sqrt(det(J^T J)) otherwise.
  return toolSingularValues(model, ws, q, translational_only).prod();
}

SingularityMeasure singularityMeasure(const RobotModel& model, KinematicsWorkspace& ws,
                                      const Eigen::Ref<const VecX>& q, bool translational_only) {
  const Eigen::VectorXd s = toolSingularValues(model, ws, q, translational_only);
  SingularityMeasure m;
  if (s.size() == 0) return m;
  m.sigma_min = s.minCoeff();
  m.inverse_condition = s.maxCoeff() > 0.0 ? m.sigma_min / s.maxCoeff() : 0.0;
  return m;
}

bool withinLimits(const RobotModel& model, const Eigen::Ref<const VecX>& q, double tol) {
  checkSize(model, q.size(), "withinLimits");
  for (int j = 0; j < model.dof(); ++j)
    if (q[j] < model.joints[j].limits.q_min - tol || q[j] > model.joints[j].limits.q_max + tol) return false;
  return true;
}

}  // namespace coplan
