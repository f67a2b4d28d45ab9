#include "kdl_chain.hpp"

#include <stdexcept>
#include <string>

namespace coplan::kdl {

KDL::Vector toKdl(const Vec3& v) { return KDL::Vector(v.x(), v.y(), v.z()); }
Vec3 fromKdl(const KDL::Vector& v) { return Vec3(v.x(), v.y(), v.z()); }

KDL::Rotation toKdl(const Mat3& R) {
  // KDL::Rotation's constructor takes the matrix row by row.
  return KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
}

Mat3 fromKdl(const KDL::Rotation& R) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = R(i, j);
  return m;
}

KDL::Frame toKdl(const Pose& T) { return KDL::Frame(toKdl(Mat3(T.linear())), toKdl(Vec3(T.translation()))); }
Pose fromKdl(const KDL::Frame& T) { return makePose(fromKdl(T.M), fromKdl(T.p)); }

KDL::RigidBodyInertia toKdl(const Inertial& inertial) {
  // RigidBodyInertia(m, c, I_C): c from the reference point (O_j) to the centre of mass, I_C
  // about the centre of mass; RotationalInertia(Ixx, Iyy, Izz, Ixy, Ixz, Iyz) takes tensor
  // entries (products of inertia with their sign folded in), as coplan's Mat3 holds them.
  const Mat3 Ic = inertial.inertiaAboutCom();
  return KDL::RigidBodyInertia(inertial.mass, toKdl(inertial.com),
                               KDL::RotationalInertia(Ic(0, 0), Ic(1, 1), Ic(2, 2), Ic(0, 1), Ic(0, 2), Ic(1, 2)));
}

KDL::Chain makeChain(const RobotModel& model, const ChainOptions& options) {
  KDL::Chain chain;
  for (const Joint& joint : model.joints) {
    if (options.two_segments) {
      chain.addSegment(KDL::Segment(joint.name + "_fixed", KDL::Joint(joint.name + "_fixed", KDL::Joint::Fixed),
                                    toKdl(mdhTransform(joint.alpha, joint.d, 0.0, 0.0))));
      const KDL::Joint kdl_joint(joint.name, joint.revolute() ? KDL::Joint::RotZ : KDL::Joint::TransZ, 1.0, 0.0,
                                 options.rotor_inertia ? joint.rotor_inertia : 0.0);
      chain.addSegment(KDL::Segment(joint.name, kdl_joint, toKdl(mdhTransform(0.0, 0.0, joint.theta, joint.r)),
                                    toKdl(joint.inertial)));
      continue;
    }
    const Pose T_prev_this = joint.transform(0.0);  // (j-1)T_j at q = 0, in R_(j-1)
    const KDL::Vector origin = toKdl(Vec3(T_prev_this.translation()));
    const KDL::Vector axis = toKdl(Vec3(T_prev_this.linear().col(2)));
    const KDL::Joint kdl_joint(joint.name, origin, axis,
                               joint.revolute() ? KDL::Joint::RotAxis : KDL::Joint::TransAxis, 1.0, 0.0,
                               options.rotor_inertia ? joint.rotor_inertia : 0.0);
    chain.addSegment(KDL::Segment(joint.name, kdl_joint, toKdl(T_prev_this), toKdl(joint.inertial)));
  }
  if (options.tool_segment)
    chain.addSegment(KDL::Segment("tool", KDL::Joint("tool_fixed", KDL::Joint::Fixed), toKdl(model.T_flange_tool)));
  return chain;
}

KDL::Vector gravityInBase(const RobotModel& model, const Vec3& g_world) {
  return toKdl(Vec3(model.T_world_base.linear().transpose() * g_world));
}

KDL::JntArray toJntArray(const Eigen::Ref<const VecX>& q) {
  KDL::JntArray out(static_cast<unsigned int>(q.size()));
  out.data = q;
  return out;
}

void toJntArray(const Eigen::Ref<const VecX>& q, KDL::JntArray& out) {
  if (out.data.size() != q.size())
    throw std::invalid_argument("toJntArray: expected size " + std::to_string(out.data.size()) + ", got " +
                                std::to_string(q.size()));
  out.data = q;
}

VecX fromJntArray(const KDL::JntArray& q) { return q.data; }

MatX fromKdl(const KDL::JntSpaceInertiaMatrix& H) { return H.data; }

Jacobian fromKdl(const KDL::Jacobian& J) { return J.data; }

}  // namespace coplan::kdl
