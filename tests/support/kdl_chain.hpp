#pragma once
// A KDL::Chain built from a coplan::RobotModel: the independent answer that the dynamics
// tests and benchmarks compare against (orocos KDL 1.5, Featherstone's spatial algebra).
//
// Segment j (1..n) is built so that KDL's segment tip frame is coplan's link frame R_j:
// f_tip = (j-1)T_j at q = 0 and the joint sits at the origin of R_j with axis z_j, both in
// R_(j-1); KDL's segment pose is then (j-1)T_j(0) * Rot(z, q) (or Trans(z, q)) = (j-1)T_j(q).
// KDL expresses a segment's inertia in its tip frame, so coplan's inertials go in unchanged.
// An optional last fixed segment is the grasp point (tool frame, n_T_PS).

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/rigidbodyinertia.hpp>

#include "coplan/geometry/robot_model.hpp"

namespace coplan::kdl {

struct ChainOptions {
  bool rotor_inertia = true;  ///< Ia_j as KDL joint inertia (KDL 1.5 adds Ia qdd in RNE and JntToMass)
  bool tool_segment = true;   ///< append a fixed, massless segment for the grasp point
  /// Two segments per joint, as URDF-to-KDL conversions build chains: a fixed, massless one
  /// (Rot(x, alpha) Trans(x, d)) and one whose joint turns (or slides) about its own z with tip
  /// Rot(z, theta) Trans(z, r) and the body's inertia. Same kinematics and dynamics.
  bool two_segments = false;
};

/// Segments 0..n-1 are bodies 1..n (KDL index = coplan body - 1); segment n is the tool when
/// options.tool_segment. With options.two_segments, segments 2j and 2j+1 are joint j+1's.
KDL::Chain makeChain(const RobotModel& model, const ChainOptions& options = {});

/// Spatial inertia of a coplan body in KDL's form: mass, centre of mass and inertia about the
/// centre of mass, all in R_j (the segment tip frame).
KDL::RigidBodyInertia toKdl(const Inertial& inertial);

/// Gravity in base axes for KDL's solvers: g_0 = R_world_base^T g_world.
KDL::Vector gravityInBase(const RobotModel& model, const Vec3& g_world);

KDL::Vector toKdl(const Vec3& v);
Vec3 fromKdl(const KDL::Vector& v);
KDL::Rotation toKdl(const Mat3& R);
Mat3 fromKdl(const KDL::Rotation& R);
KDL::Frame toKdl(const Pose& T);
Pose fromKdl(const KDL::Frame& T);

/// Joint vectors. The two-argument forms do not allocate (sizes must match).
KDL::JntArray toJntArray(const Eigen::Ref<const VecX>& q);
void toJntArray(const Eigen::Ref<const VecX>& q, KDL::JntArray& out);
VecX fromJntArray(const KDL::JntArray& q);

MatX fromKdl(const KDL::JntSpaceInertiaMatrix& H);
/// KDL Jacobian rows are (linear; angular), reference point the chain tip, base axes.
Jacobian fromKdl(const KDL::Jacobian& J);

}  // namespace coplan::kdl
