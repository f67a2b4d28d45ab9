#pragma once
// Forward kinematics, Jacobians and the velocity/acceleration recursion (SPEC §2, thesis
// 2.6-2.15). Functions take the immutable RobotModel and a KinematicsWorkspace built once
// from it; they allocate nothing per call.

#include <array>
#include <vector>

#include "coplan/geometry/robot_model.hpp"

namespace coplan {

/// Frames: 0 is the base R_0, j = 1..n the link frames R_j, n+1 the grasp point (tool).
struct KinematicsWorkspace {
  explicit KinematicsWorkspace(const RobotModel& model);
  std::vector<Pose> T_base_frame;  ///< size n+2: T_0_j for j = 0..n, then T_0_PS
  VecX q;                          ///< configuration of the last forwardKinematics call
  Jacobian J;                      ///< scratch, 6 x n
  /// forwardKinematics' scratch, per joint: {alpha, cos alpha, sin alpha} of the model it last
  /// saw (recomputed for a joint whose alpha differs).
  std::vector<std::array<double, 3>> alpha_trig;
  int toolFrame() const { return static_cast<int>(T_base_frame.size()) - 1; }
};

enum class Expressed { Base, World };

/// Computes T_0_j for every frame and the grasp point. q has size n.
void forwardKinematics(const RobotModel& model, KinematicsWorkspace& ws, const Eigen::Ref<const VecX>& q);

/// Pose of a frame (index as in KinematicsWorkspace) after forwardKinematics.
Pose framePose(const RobotModel& model, const KinematicsWorkspace& ws, int frame, Expressed in);

/// Convenience: grasp-point pose in the world, W_T_PS = W_T_0 0T_n nT_PS.
Pose toolPose(const RobotModel& model, KinematicsWorkspace& ws, const Eigen::Ref<const VecX>& q);

/// Geometric Jacobian of the origin of `frame` (rows: linear velocity; angular velocity),
/// after forwardKinematics, expressed in base or world axes [2.13]. J is 6 x n; columns of
/// joints beyond the frame are zero.
void frameJacobian(const RobotModel& model, const KinematicsWorkspace& ws, int frame, Expressed in,
                   Eigen::Ref<Jacobian> J);

/// J̇(q, q̇) q̇ of the origin of `frame`: the acceleration of that point (linear; angular)
/// when q̈ = 0, without gravity, from the forward recursion [2.12, 2.14-2.15].
Vec6 frameJdotQdot(const RobotModel& model, KinematicsWorkspace& ws, const Eigen::Ref<const VecX>& q,
                   const Eigen::Ref<const VecX>& qd, int frame, Expressed in);

/// Twist and its derivative of a frame's origin, by the forward recursion [2.28-2.32]:
/// (v; w) and (a; w_dot) of frame `frame` in base or world axes.
struct FrameMotion {
  Vec3 v, w, a, wd;
};
FrameMotion frameMotion(const RobotModel& model, KinematicsWorkspace& ws, const Eigen::Ref<const VecX>& q,
                        const Eigen::Ref<const VecX>& qd, const Eigen::Ref<const VecX>& qdd, int frame,
                        Expressed in);

/// Yoshikawa manipulability sqrt(det(J J^T)) of the grasp point (translational rows only when
/// translational_only, which suits arms with fewer than 6 joints).
double manipulability(const RobotModel& model, KinematicsWorkspace& ws, const Eigen::Ref<const VecX>& q,
                      bool translational_only = false);

/// Singularity measure: smallest singular value of the grasp-point Jacobian (same rows as
/// manipulability), and the ratio smallest / largest (inverse condition number).
struct SingularityMeasure {
  double sigma_min = 0.0;
  double inverse_condition = 0.0;
};
SingularityMeasure singularityMeasure(const RobotModel& model, KinematicsWorkspace& ws,
                                      const Eigen::Ref<const VecX>& q, bool translational_only = false);

/// True when every q_j lies within [q_min, q_max] (with tolerance tol).
bool withinLimits(const RobotModel& model, const Eigen::Ref<const VecX>& q, double tol = 0.0);

}  // namespace coplan
