// Carried-object load split for verification of joint trajectories (carried_load.hpp).
#include "coplan/planner/carried_load.hpp"

#include "carrier_torques.hpp"

#include <stdexcept>
#include <string>

#include "coplan/dynamics/newton_euler.hpp"
#include "coplan/dynamics/object_dynamics.hpp"
#include "coplan/geometry/kinematics.hpp"

namespace coplan::planner {

struct CarriedLoadDynamics::Impl {
  const CollisionModel& model;
  std::vector<CooperativeCarrier> carriers;
  dynamics::RigidObject object;
  Vec3 g;
  Pose T_start;
  int leader = -1;                 // rigid carrier whose tool fixes the object, or -1: two balls                 // carrier whose tool fixes the object
  detail::CarrierTorques torques;
  dynamics::LoadDistributor dist;
  std::optional<std::pair<double, dynamics::LoadStatus>> unproducible;

  Impl(const CollisionModel& m, const std::vector<CooperativeCarrier>& c, const dynamics::RigidObject& o,
       const Pose& T0, const Vec3& gw)
      : model(m), carriers(c), object(o), g(gw), T_start(T0), torques(m, c, "CarriedLoadDynamics"), dist(detail::graspsOf(c)) {
    for (std::size_t k = 0; k < c.size(); ++k)
      if (leader < 0 && c[k].rigid) leader = static_cast<int>(k);
    if (leader < 0 && (c.size() < 2 || (c[1].T_object_grasp.translation() - c[0].T_object_grasp.translation()).norm() < 1e-9))
      throw std::invalid_argument(
          "CarriedLoadDynamics: no rigid grasp and no two ball grasps at distinct points: the robots' joints do not fix "
          "the object's motion");
  }
};

CarriedLoadDynamics::CarriedLoadDynamics(const CollisionModel& model, const std::vector<CooperativeCarrier>& carriers,
                                         const dynamics::RigidObject& object, const Pose& T_world_object_start,
                                         const Vec3& g_world)
    : impl_(std::make_unique<Impl>(model, carriers, object, T_world_object_start, g_world)) {}
CarriedLoadDynamics::~CarriedLoadDynamics() = default;
int CarriedLoadDynamics::robotCount() const { return impl_->model.robotCount(); }
const std::optional<std::pair<double, dynamics::LoadStatus>>& CarriedLoadDynamics::unproducible() const {
  return impl_->unproducible;
}

void CarriedLoadDynamics::prepare(double t, const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& qd,
                                  const Eigen::Ref<const VecX>& qdd) {
  Impl& d = *impl_;
  Pose T_world_object;
  dynamics::ObjectMotion m;
  if (d.leader >= 0) {
    const CooperativeCarrier& lead = d.carriers[static_cast<std::size_t>(d.leader)];
    const int off = d.model.robotOffset(lead.robot), n = d.model.robot(lead.robot).dof();
    m = dynamics::objectMotionFromTool(d.model.robot(lead.robot), d.torques.kws[static_cast<std::size_t>(lead.robot)],
                                       q.segment(off, n), qd.segment(off, n), qdd.segment(off, n), d.object,
                                       lead.T_object_grasp, T_world_object);
  } else {
    // Two ball grasps: the motion of their points (tool origins).
    Vec3 p[2], v[2], a[2];
    for (int k = 0; k < 2; ++k) {
      const int r = d.carriers[static_cast<std::size_t>(k)].robot;
      const RobotModel& rm = d.model.robot(r);
      KinematicsWorkspace& kws = d.torques.kws[static_cast<std::size_t>(r)];
      const int off = d.model.robotOffset(r), n = rm.dof();
      const FrameMotion fm = frameMotion(rm, kws, q.segment(off, n), qd.segment(off, n), qdd.segment(off, n),
                                         kws.toolFrame(), Expressed::World);
      p[k] = (rm.T_world_base * kws.T_base_frame[static_cast<std::size_t>(kws.toolFrame())]).translation();
      v[k] = fm.v;
      a[k] = fm.a;
    }
    const Vec3 g1 = d.carriers[0].T_object_grasp.translation(), g2 = d.carriers[1].T_object_grasp.translation();
    const Vec3 r = p[1] - p[0];
    const Mat3 R = Eigen::Quaterniond::FromTwoVectors(d.T_start.linear() * (g2 - g1), r).toRotationMatrix() *
                   d.T_start.linear();
    T_world_object = makePose(R, p[0] - R * g1);
    const double r2 = r.squaredNorm();
    const Vec3 w = r.cross(v[1] - v[0]) / r2;
    const Vec3 wd = r.cross(a[1] - a[0] - w.cross(w.cross(r))) / r2;
    m = dynamics::objectMotionFromPoint(p[0], v[0], a[0], w, wd, T_world_object * d.object.com);
  }
  const dynamics::Wrench total = dynamics::objectWrench(d.object, T_world_object.linear(), m, d.g);
  for (std::size_t k = 0; k < d.carriers.size(); ++k)
    d.dist.setGraspPoint(static_cast<int>(k), T_world_object * d.carriers[k].T_object_grasp.translation());
  d.dist.minimumNorm(total);
  if (d.dist.result().status != dynamics::LoadStatus::Ok && !d.unproducible)
    d.unproducible = std::make_pair(t, d.dist.result().status);
}

void CarriedLoadDynamics::compute(int robot, const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& qd,
                                  const Eigen::Ref<const VecX>& qdd, Eigen::Ref<VecX> tau) {
  Impl& d = *impl_;
  d.torques.compute(d.model, d.dist, d.g, robot, q, qd, qdd, tau);
}

}  // namespace coplan::planner
