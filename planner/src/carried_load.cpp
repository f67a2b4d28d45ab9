// Carried-object load split for verification of joint trajectories (carried_load.hpp).
#include "coplan/planner/carried_load.hpp"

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
  std::vector<int> carrier_of;     // per robot: carrier index or -1
  std::vector<KinematicsWorkspace> kws;
  std::vector<dynamics::Workspace> ws;
  dynamics::LoadDistributor dist;
  std::optional<std::pair<double, dynamics::LoadStatus>> unproducible;

  static std::vector<dynamics::Grasp> grasps(const std::vector<CooperativeCarrier>& c) {
    std::vector<dynamics::Grasp> g;
    for (const auto& k : c) g.push_back({Vec3::Zero(), k.rigid ? dynamics::GraspType::Rigid : dynamics::GraspType::Ball});
    return g;
  }
  Impl(const CollisionModel& m, const std::vector<CooperativeCarrier>& c, const dynamics::RigidObject& o,
       const Pose& T0, const Vec3& gw)
      : model(m), carriers(c), object(o), g(gw), T_start(T0), carrier_of(static_cast<std::size_t>(m.robotCount()), -1), dist(grasps(c)) {
    for (std::size_t k = 0; k < c.size(); ++k) {
      if (c[k].robot < 0 || c[k].robot >= m.robotCount())
        throw std::invalid_argument("CarriedLoadDynamics: carrier " + std::to_string(k) + " names robot " +
                                    std::to_string(c[k].robot) + ", the model has " + std::to_string(m.robotCount()));
      carrier_of[static_cast<std::size_t>(c[k].robot)] = static_cast<int>(k);
      if (leader < 0 && c[k].rigid) leader = static_cast<int>(k);
    }
    if (leader < 0 && (c.size() < 2 || (c[1].T_object_grasp.translation() - c[0].T_object_grasp.translation()).norm() < 1e-9))
      throw std::invalid_argument(
          "CarriedLoadDynamics: no rigid grasp and no two ball grasps at distinct points: the robots' joints do not fix "
          "the object's motion");
    for (int i = 0; i < m.robotCount(); ++i) {
      kws.emplace_back(m.robot(i));
      ws.emplace_back(m.robot(i));
    }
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
    m = dynamics::objectMotionFromTool(d.model.robot(lead.robot), d.kws[static_cast<std::size_t>(lead.robot)],
                                       q.segment(off, n), qd.segment(off, n), qdd.segment(off, n), d.object,
                                       lead.T_object_grasp, T_world_object);
  } else {
    // Two ball grasps: the motion of their points (tool origins).
    Vec3 p[2], v[2], a[2];
    for (int k = 0; k < 2; ++k) {
      const int r = d.carriers[static_cast<std::size_t>(k)].robot;
      const RobotModel& rm = d.model.robot(r);
      KinematicsWorkspace& kws = d.kws[static_cast<std::size_t>(r)];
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
  const auto i = static_cast<std::size_t>(robot);
  const RobotModel& m = d.model.robot(robot);
  d.ws[i].clearExternalWrenches();
  const int k = d.carrier_of[i];
  if (k >= 0 && d.dist.result().status == dynamics::LoadStatus::Ok) {
    forwardKinematics(m, d.kws[i], q);
    dynamics::addAppliedWrench(m, d.kws[i], d.ws[i], m.dof(), d.dist.result().grasp[static_cast<std::size_t>(k)]);
  }
  tau = dynamics::rnea(m, d.ws[i], q, qd, qdd, d.g);
}

}  // namespace coplan::planner
