#pragma once
// Torques of robots sharing a carried object, for a trajectory given as joint motion only
// (`coplan verify` on a cooperative scene): the same minimum-norm load split as
// planCooperative, with the object's motion taken from the robots themselves.

#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "coplan/dynamics/load_distribution.hpp"
#include "coplan/planner/cooperative.hpp"
#include "coplan/planner/verification.hpp"

namespace coplan::planner {

/// InverseDynamics of every robot of `model` under a carried object's load. At each state
/// (prepare): the object's pose, velocity and acceleration follow from the tool of the first
/// rigid carrier (dynamics::objectMotionFromTool with its q, q̇, q̈), or, when every grasp is a
/// ball joint, from the first two grasp points p1, p2 (their tools' motion): the orientation
/// is the start orientation turned by the smallest rotation that carries the start direction
/// of p2 − p1 onto the current one, ω and ω̇ are those normal to r = p2 − p1,
/// ω = r × (v2 − v1)/|r|², ω̇ = r × (a2 − a1 − ω × (ω × r))/|r|² (no spin about the line of
/// the two balls, which they cannot transmit anyway; exact for a planar motion such as thesis
/// 4.8); its Newton-Euler wrench
/// (objectWrench) is split over the grasps, placed where that pose puts them, by the
/// minimum-norm split (LoadDistributor::minimumNorm), as CooperativeDynamics does for a planned
/// motion; compute(robot) adds the carrier's share to its last body before rnea. Where the
/// grasps cannot produce the wrench (LoadStatus != Ok) the torques are computed without the
/// object, and unproducible() reports the first such time: such a trajectory is not executable.
class CarriedLoadDynamics : public InverseDynamics {
 public:
  /// T_world_object_start: the object's pose at the start (orientation reference of two ball
  /// grasps). Throws std::invalid_argument when there is neither a rigid grasp nor two ball
  /// grasps at distinct points, or a carrier names an unknown robot.
  CarriedLoadDynamics(const CollisionModel& model, const std::vector<CooperativeCarrier>& carriers,
                      const dynamics::RigidObject& object, const Pose& T_world_object_start,
                      const Vec3& g_world = Vec3(0.0, 0.0, -9.81));
  ~CarriedLoadDynamics() override;
  int robotCount() const override;
  void prepare(double t, const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& qd,
               const Eigen::Ref<const VecX>& qdd) override;
  void compute(int robot, const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& qd,
               const Eigen::Ref<const VecX>& qdd, Eigen::Ref<VecX> tau) override;
  /// First time (and status) at which the load split failed, if any.
  const std::optional<std::pair<double, dynamics::LoadStatus>>& unproducible() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coplan::planner
