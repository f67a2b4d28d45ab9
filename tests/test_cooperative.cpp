// Cooperative planning (issue 5): plans of the bundled cooperative scenes verify, a goal one
// robot cannot reach is reported naming it, and the distributed grasp wrenches along the plan
// reproduce the object's Newton-Euler wrench.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "coplan/planner/cooperative.hpp"

using namespace coplan;
using namespace coplan::planner;

namespace {

Scene scene(const std::string& name) { return loadScene(std::string(COPLAN_SOURCE_DIR) + "/scenes/" + name); }

/// Max over the samples of |Σ_k L_k x_k − (f; m_G)|: the grasp wrenches, moved to the CG, against
/// the object's wrench objectWrench of the sampled object motion.
double wrenchResidual(const CollisionModel& model, const CooperativeRequest& req, const CooperativeResult& res) {
  CooperativeDynamics dyn(model, req, res.motion);
  dyn.setScale(res.retime_factor);
  double worst = 0.0;
  for (std::size_t i = 0; i < res.report.samples.t.size(); ++i) {
    const double t = res.report.samples.t[i];
    dyn.setTime(t);
    Pose T;
    dynamics::ObjectMotion m;
    res.motion->evaluateObject(t, res.retime_factor, T, m);
    const dynamics::Wrench w = dynamics::objectWrench(req.object, T.linear(), m, req.g_world);
    Vec3 f = Vec3::Zero(), mg = Vec3::Zero();
    for (std::size_t k = 0; k < req.carriers.size(); ++k) {
      const auto col = static_cast<Eigen::Index>(i), r = static_cast<Eigen::Index>(6 * k);
      dynamics::Wrench g;
      g.f = res.grasp_wrench.block<3, 1>(r, col);
      g.m = res.grasp_wrench.block<3, 1>(r + 3, col);
      g.p = T * req.carriers[k].T_object_grasp.translation();
      const dynamics::Wrench a = g.about(w.p);
      f += a.f, mg += a.m;
    }
    worst = std::max(worst, std::max((f - w.f).norm(), (mg - w.m).norm()) / (1.0 + w.f.norm()));
  }
  return worst;
}

}  // namespace

TEST(Cooperative, Thesis48PlanVerifiesAndReproducesTheBarsWrench) {
  const Scene s = scene("thesis_4_8.yaml");
  ASSERT_TRUE(s.cooperative());
  const CollisionModel model(s.collision, s.source);
  const CooperativeRequest req = cooperativeRequestFromScene(s, model);
  const CooperativeResult res = planCooperative(model, req);
  ASSERT_EQ(res.status, PipelineStatus::Verified) << res.message;
  EXPECT_EQ(res.space, ObjectSpace::SE2);
  ASSERT_TRUE(res.motion);
  // Obstacle-free: the straight turn about P, one trapezoid of 0.5 + π/2 s (ω 1 rad/s, ω̇ 2 rad/s²).
  EXPECT_EQ(res.motion->segmentCount(), 1);
  EXPECT_NEAR(res.motion->duration(), 0.5 + M_PI / 2, 1e-9);
  // The grasps stay closed along the timed motion (splines between IK knots).
  Pose T;
  dynamics::ObjectMotion m;
  VecX q(4), qd(4), qdd(4);
  double closure = 0.0;
  for (double t = 0; t <= res.motion->duration(); t += 0.0037) {
    res.motion->evaluateJoints(t, 1.0, q, qd, qdd);
    res.motion->evaluateObject(t, 1.0, T, m);
    for (std::size_t k = 0; k < 2; ++k) {
      const RobotModel& r = model.robot(req.carriers[k].robot);
      KinematicsWorkspace kws(r);
      closure = std::max(closure, (toolPose(r, kws, q.segment(model.robotOffset(req.carriers[k].robot), 2)).translation() -
                                   T * req.carriers[k].T_object_grasp.translation()).norm());
    }
  }
  EXPECT_LT(closure, 1e-4);
  // At the end the bar hangs from P: the goal pose.
  res.motion->evaluateObject(res.motion->duration(), 1.0, T, m);
  EXPECT_LT((T.translation() - req.T_world_object_goal.translation()).norm(), 1e-9);
  EXPECT_LT(wrenchResidual(model, req, res), 1e-9);
  EXPECT_GT(res.report.peakTorqueRatio(), 0.1);  // the load is felt
}

TEST(Cooperative, GoalOneRobotCannotReachIsReportedNamingIt) {
  // The bar moved 0.2 m towards arm 1: arm 1 still reaches p1, arm 2's base is 0.75 m from p2.
  const Scene s = scene("thesis_4_8.yaml");
  const CollisionModel model(s.collision, s.source);
  CooperativeRequest req = cooperativeRequestFromScene(s, model);
  req.T_world_object_goal = req.T_world_object_start;
  req.T_world_object_goal.translation() += Vec3(0, -0.2, 0);
  const CooperativeResult res = planCooperative(model, req);
  EXPECT_EQ(res.status, PipelineStatus::UnreachableGoal);
  EXPECT_EQ(res.robot, "arm2");
  EXPECT_NE(res.message.find("arm2"), std::string::npos) << res.message;
  EXPECT_EQ(exitCode(res.status), 2);
}

TEST(Cooperative, SceneFormatCarriersAndLimitOverride) {
  const Scene s = scene("thesis_4_8.yaml");
  ASSERT_TRUE(s.object.has_value());
  ASSERT_EQ(s.object->carriers.size(), 2u);
  EXPECT_EQ(s.object->carriers[1].robot, "arm2");
  EXPECT_FALSE(s.object->carriers[1].rigid);
  EXPECT_EQ(s.object->carried_by, "arm1");
  EXPECT_FALSE(s.task.payload.has_value());  // not a one-robot payload
  EXPECT_NEAR(s.collision.robots[1].model.joints[1].limits.q_min, -1.5 * M_PI, 1e-12);
  EXPECT_NEAR(s.collision.robots[0].model.joints[1].limits.q_min, -0.5 * M_PI, 1e-12);
  // A single-robot object keeps working and gives one carrier.
  const Scene one = scene("planar2_thesis.yaml");
  ASSERT_TRUE(one.object.has_value());
  EXPECT_EQ(one.object->carriers.size(), 1u);
  EXPECT_FALSE(one.cooperative());
  EXPECT_TRUE(one.task.payload.has_value());
  // Errors: unknown carrier robot, bad grasp type, unknown joint in limits.
  const std::string base = R"(
robots:
  - {name: a, robot: planar2}
  - {name: b, robot: planar2, base: {xyz: [0, 0, 0]}LIM}
object:
  shapes: [{type: sphere, radius: 0.05}]
  mass: 1
  grasps: [{name: g, xyz: [0, 0, 0]}]
  carried_by: [{robot: a, grasp: g}, {robot: WHO, grasp: g, type: TYPE}]
)";
  auto make = [&](const std::string& who, const std::string& type, const std::string& lim) {
    std::string t = base;
    t.replace(t.find("WHO"), 3, who);
    t.replace(t.find("TYPE"), 4, type);
    t.replace(t.find("LIM"), 3, lim);
    return t;
  };
  EXPECT_NO_THROW(parseScene(make("b", "ball", ""), "ok.yaml"));
  EXPECT_THROW(parseScene(make("c", "ball", ""), "bad.yaml"), ModelError);
  EXPECT_THROW(parseScene(make("b", "glue", ""), "bad.yaml"), ModelError);
  EXPECT_THROW(parseScene(make("a", "ball", ""), "bad.yaml"), ModelError);  // listed twice
  EXPECT_THROW(parseScene(make("b", "ball", ", limits: {j9: {q_min: 0}}"), "bad.yaml"), ModelError);
}

TEST(Cooperative, TwoPumasCarryTheBarOverTheWall) {
  const Scene s = scene("two_arm_bar.yaml");
  ASSERT_TRUE(s.cooperative());
  const CollisionModel model(s.collision, s.source);
  const CooperativeRequest req = cooperativeRequestFromScene(s, model);
  const CooperativeResult res = planCooperative(model, req);
  ASSERT_EQ(res.status, PipelineStatus::Verified) << res.message;
  EXPECT_EQ(res.space, ObjectSpace::SE3);
  ASSERT_TRUE(res.motion);
  // The straight move hits the wall: the plan goes round (several segments) and rises above it.
  EXPECT_GE(res.motion->segmentCount(), 2);
  double z_max = 0.0;
  for (const Pose& T : res.object_pose) z_max = std::max(z_max, T.translation().z());
  EXPECT_GT(z_max, 0.25);
  EXPECT_TRUE(std::isfinite(res.report.min_clearance));
  EXPECT_LT(wrenchResidual(model, req, res), 1e-9);
}

// With ball grasps only, verification cannot move the object with a carrier, so with obstacles
// in the scene the request is refused instead of verified blind to the object's contacts.
TEST(Cooperative, BallGraspsOnlyWithObstaclesAreRefused) {
  std::ifstream in(std::string(COPLAN_SOURCE_DIR) + "/scenes/thesis_4_8.yaml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string with_post = text.str() +
                                "obstacles:\n  - name: post\n    pose: {xyz: [0, 3, 3]}\n    shapes:\n"
                                "      - {type: box, size: [0.1, 0.1, 0.1]}\n";
  const Scene s = parseScene(with_post, "post.yaml", std::string(COPLAN_SOURCE_DIR) + "/scenes");
  const CollisionModel model(s.collision, s.source);
  try {
    cooperativeRequestFromScene(s, model);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ball grasp"), std::string::npos) << e.what();
  }
}
