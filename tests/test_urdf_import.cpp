// URDF import against independent answers: every URDF link's world pose composed here from
// urdfdom's joint origins and axes (not from coplan's DH table) on random configurations,
// Newton-Euler torques against KDL's ChainIdSolver_RNE on a chain built here from the URDF's
// joints and inertials (branches lumped with KDL's own inertia algebra), the Panda's DH table
// against robots/panda.yaml, the robot-file round trip, and one test per class of malformed URDF.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <sys/wait.h>

#include <kdl/chain.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <urdf_parser/urdf_parser.h>

#include "shared_dir.hpp"
#include "coplan/dynamics/newton_euler.hpp"
#include "coplan/geometry/collision.hpp"
#include "coplan/geometry/kinematics.hpp"
#include "coplan/geometry/robot_description.hpp"
#include "coplan/geometry/robot_io.hpp"
#include "coplan/geometry/urdf_import.hpp"
#include "kdl_chain.hpp"

namespace {

using namespace coplan;
namespace fs = std::filesystem;

using coplan::test::sharedDir;

struct Robot {
  std::string urdf, srdf;
};

std::vector<Robot> referenceRobots() {
  const fs::path r = sharedDir() / "reference";
  return {{(r / "panda.urdf").string(), (r / "panda.srdf").string()},
          {(r / "ur5/ur5.urdf").string(), (r / "ur5/ur5.srdf").string()}};
}

// ---- the independent path: urdfdom's joints composed directly ---------------------------------
Pose pose(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  return makePose(Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix(),
                  Vec3(p.position.x, p.position.y, p.position.z));
}

Pose motion(const urdf::Joint& j, double q) {
  const Vec3 a = Vec3(j.axis.x, j.axis.y, j.axis.z).normalized();
  Pose M = Pose::Identity();
  if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) M.linear() = Eigen::AngleAxisd(q, a).toRotationMatrix();
  if (j.type == urdf::Joint::PRISMATIC) M.translation() = q * a;
  return M;
}

// World (= root link) pose of every link, joints by name (others at 0).
std::map<std::string, Pose> urdfLinkPoses(const urdf::ModelInterface& m, const std::map<std::string, double>& q) {
  std::map<std::string, Pose> out;
  std::function<void(const urdf::Link&, const Pose&)> walk = [&](const urdf::Link& l, const Pose& T) {
    out[l.name] = T;
    for (const auto& c : l.child_links) {
      const urdf::Joint& j = *c->parent_joint;
      const auto it = q.find(j.name);
      walk(*c, T * pose(j.parent_to_joint_origin_transform) * motion(j, it == q.end() ? 0.0 : it->second));
    }
  };
  walk(*m.getRoot(), Pose::Identity());
  return out;
}

KDL::RigidBodyInertia linkInertia(const urdf::Link& l) {
  if (!l.inertial) return KDL::RigidBodyInertia::Zero();
  const auto& in = *l.inertial;
  const KDL::RigidBodyInertia I(in.mass, KDL::Vector::Zero(),
                                KDL::RotationalInertia(in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz));
  return kdl::toKdl(pose(in.origin)) * I;  // KDL moves it into the link frame
}

// KDL chain from the root link to `tip` straight from the URDF's joints; links off the path
// are lumped (at zero joint values) into the path link they hang from, with KDL's algebra.
KDL::Chain kdlChainFromUrdf(const urdf::ModelInterface& m, const std::string& tip) {
  std::vector<const urdf::Joint*> path;
  std::set<std::string> on_path{tip};
  for (auto l = m.getLink(tip); l->parent_joint; l = m.getLink(l->parent_joint->parent_link_name)) {
    path.insert(path.begin(), l->parent_joint.get());
    on_path.insert(l->parent_joint->parent_link_name);
  }
  std::function<KDL::RigidBodyInertia(const urdf::Link&, bool)> lumped = [&](const urdf::Link& l, bool top) {
    KDL::RigidBodyInertia I = linkInertia(l);
    for (const auto& c : l.child_links) {
      if (on_path.count(c->name) && top) continue;
      const urdf::Joint& j = *c->parent_joint;
      I = I + kdl::toKdl(pose(j.parent_to_joint_origin_transform)) * lumped(*c, false);
    }
    return I;
  };
  KDL::Chain chain;
  for (const urdf::Joint* j : path) {
    const Pose F = pose(j->parent_to_joint_origin_transform);
    const Vec3 a = Vec3(j->axis.x, j->axis.y, j->axis.z).normalized();
    KDL::Joint::JointType type = KDL::Joint::Fixed;
    if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) type = KDL::Joint::RotAxis;
    if (j->type == urdf::Joint::PRISMATIC) type = KDL::Joint::TransAxis;
    const KDL::Joint kj = type == KDL::Joint::Fixed
                              ? KDL::Joint(j->name, KDL::Joint::Fixed)
                              : KDL::Joint(j->name, kdl::toKdl(Vec3(F.translation())), kdl::toKdl(Vec3(F.linear() * a)), type);
    chain.addSegment(KDL::Segment(j->child_link_name, kj, kdl::toKdl(F), lumped(*m.getLink(j->child_link_name), true)));
  }
  return chain;
}

VecX randomConfig(const RobotModel& model, std::mt19937& rng) {
  VecX q(model.dof());
  for (int j = 0; j < model.dof(); ++j) {
    const auto& L = model.joints[j].limits;
    q[j] = std::uniform_real_distribution<double>(L.q_min, L.q_max)(rng);
  }
  return q;
}

double poseError(const Pose& a, const Pose& b) {
  return std::max((a.linear() - b.linear()).cwiseAbs().maxCoeff(), (a.translation() - b.translation()).cwiseAbs().maxCoeff());
}

#define REQUIRE_SHARED()                                                                      \
  if (!fs::is_directory(sharedDir() / "reference")) GTEST_SKIP() << sharedDir() << " not present"

TEST(UrdfImport, EveryLinkFrameMatchesTheUrdfOnRandomConfigurations) {
  REQUIRE_SHARED();
  for (const Robot& r : referenceRobots()) {
    for (bool with_srdf : {true, false}) {
      SCOPED_TRACE(r.urdf + (with_srdf ? " with SRDF" : " without SRDF"));
      UrdfImportOptions o;
      if (with_srdf) o.srdf_path = r.srdf;
      o.load_meshes = false;
      const UrdfImport im = importUrdf(r.urdf, o);
      const auto m = urdf::parseURDFFile(r.urdf);
      ASSERT_TRUE(m);
      const RobotModel& model = im.model;
      EXPECT_EQ(im.link_frames.size(), m->links_.size());
      KinematicsWorkspace ws(model);
      std::mt19937 rng(7);
      double worst = 0.0;
      for (int s = 0; s < 1000; ++s) {
        const VecX q = s == 0 ? VecX(VecX::Zero(model.dof())) : randomConfig(model, rng);
        std::map<std::string, double> qm;
        for (int j = 0; j < model.dof(); ++j) qm[model.joints[j].name] = q[j];
        const auto expected = urdfLinkPoses(*m, qm);
        forwardKinematics(model, ws, q);
        for (const UrdfLinkFrame& f : im.link_frames) {
          const Pose got = framePose(model, ws, f.body, Expressed::World) * f.T_body_link;
          worst = std::max(worst, poseError(got, expected.at(f.link)));
        }
        // the tool frame is the tip link's frame
        worst = std::max(worst, poseError(framePose(model, ws, ws.toolFrame(), Expressed::World), expected.at(im.tip_link)));
      }
      EXPECT_LT(worst, 1e-12);
    }
  }
}

TEST(UrdfImport, NewtonEulerMatchesKdlOnAChainBuiltFromTheUrdf) {
  REQUIRE_SHARED();
  for (const Robot& r : referenceRobots()) {
    SCOPED_TRACE(r.urdf);
    // No SRDF: the chain from the root, so that KDL's chain starts in the world frame too.
    UrdfImportOptions o;
    o.load_meshes = false;
    o.base_link = urdf::parseURDFFile(r.urdf)->getRoot()->name;
    o.srdf_path = r.srdf;
    const UrdfImport im = importUrdf(r.urdf, o);
    const auto m = urdf::parseURDFFile(r.urdf);
    const KDL::Chain chain = kdlChainFromUrdf(*m, im.tip_link);
    ASSERT_EQ(static_cast<int>(chain.getNrOfJoints()), im.model.dof());
    KDL::ChainIdSolver_RNE solver(chain, KDL::Vector(0, 0, -9.81));
    const unsigned nj = chain.getNrOfJoints();
    KDL::JntArray q(nj), qd(nj), qdd(nj), tau(nj);
    KDL::Wrenches f(chain.getNrOfSegments(), KDL::Wrench::Zero());
    dynamics::Workspace ws(im.model);
    dynamics::Options opt;
    opt.friction = false;
    std::mt19937 rng(11);
    std::normal_distribution<double> nd(0.0, 1.0);
    double worst = 0.0;
    for (int s = 0; s < 1000; ++s) {
      const VecX qv = randomConfig(im.model, rng);
      VecX qdv(nj), qddv(nj);
      for (unsigned j = 0; j < nj; ++j) {
        qdv[j] = nd(rng);
        qddv[j] = 3.0 * nd(rng);
      }
      q.data = qv;
      qd.data = qdv;
      qdd.data = qddv;
      ASSERT_GE(solver.CartToJnt(q, qd, qdd, f, tau), 0);
      const VecX& t = dynamics::rnea(im.model, ws, qv, qdv, qddv, Vec3(0, 0, -9.81), opt);
      const double scale = std::max(1.0, tau.data.cwiseAbs().maxCoeff());
      worst = std::max(worst, (t - tau.data).cwiseAbs().maxCoeff() / scale);
    }
    EXPECT_LT(worst, 1e-9);
  }
}

TEST(UrdfImport, PandaDhTableEqualsTheBundledPanda) {
  REQUIRE_SHARED();
  UrdfImportOptions o;
  o.srdf_path = referenceRobots()[0].srdf;
  const UrdfImport im = importUrdf(referenceRobots()[0].urdf, o);
  const RobotModel bundled = loadRobot("panda");
  ASSERT_EQ(im.model.dof(), bundled.dof());
  for (int j = 0; j < bundled.dof(); ++j) {
    SCOPED_TRACE(bundled.joints[j].name);
    EXPECT_EQ(im.model.joints[j].name, bundled.joints[j].name);
    // The URDF writes pi/2 as 1.57079632679 (5e-12 short), so the table matches to that precision.
    EXPECT_NEAR(im.model.joints[j].alpha, bundled.joints[j].alpha, 1e-9);
    EXPECT_NEAR(im.model.joints[j].d, bundled.joints[j].d, 1e-9);
    EXPECT_NEAR(im.model.joints[j].r, bundled.joints[j].r, 1e-9);
    EXPECT_NEAR(im.model.joints[j].theta, bundled.joints[j].theta, 1e-9);
  }
  EXPECT_LT(poseError(im.model.T_world_base, Pose::Identity()), 1e-12);
  EXPECT_LT(poseError(im.model.T_flange_tool, bundled.T_flange_tool), 1e-12);  // link8 = the flange
  // The URDF's link frames are the DH frames (docs: the Panda's URDF is modified DH).
  for (int b = 1; b <= 7; ++b) {
    for (const auto& f : im.link_frames) {
      if (f.link == "panda_link" + std::to_string(b)) {
        EXPECT_LT(poseError(f.T_body_link, Pose::Identity()), 1e-9) << f.link;
      }
    }
  }
  // Geometry: meshes of the links, hand and fingers on body 7; SRDF pairs by body.
  EXPECT_EQ(im.geometry.bodies.size(), 8u);
  EXPECT_EQ(im.geometry.bodies[7].shapes.size(), 4u);  // link7, hand, two fingers
  EXPECT_EQ(im.bodyOf("panda_leftfinger"), 7);
  EXPECT_FALSE(im.allowed_pairs.empty());
  bool has_01 = false;
  for (const auto& [a, b] : im.allowed_pairs) has_01 = has_01 || (a == "panda_link0" && b == "panda_link1");
  EXPECT_TRUE(has_01);
}

TEST(UrdfImport, Ur5DerivesDhFramesAndMovesGeometry) {
  REQUIRE_SHARED();
  UrdfImportOptions o;
  o.srdf_path = referenceRobots()[1].srdf;
  const UrdfImport im = importUrdf(referenceRobots()[1].urdf, o);
  EXPECT_EQ(im.model.dof(), 6);
  EXPECT_EQ(im.chain_links.front(), "base_link");
  EXPECT_EQ(im.tip_link, "ee_link");
  // The UR5's frames are not DH frames: some link must sit off its DH frame.
  int off = 0;
  for (const auto& f : im.link_frames) off += poseError(f.T_body_link, Pose::Identity()) > 1e-6 ? 1 : 0;
  EXPECT_GT(off, 0);
  // Every mesh of the URDF's collision elements became a shape, the gripper's on body 6.
  std::size_t shapes = 0;
  for (const auto& b : im.geometry.bodies) shapes += b.shapes.size();
  EXPECT_GE(shapes, 16u);
  EXPECT_EQ(im.bodyOf("robotiq_85_left_finger_tip_link"), 6);
  EXPECT_EQ(im.bodyOf("offset_link"), 0);
  // Acceleration limits are flagged as defaults.
  bool flagged = false;
  for (const auto& w : im.warnings) flagged = flagged || w.find("acceleration limits not in the URDF") != std::string::npos;
  EXPECT_TRUE(flagged);
}

TEST(UrdfImport, RobotFileRoundTripGivesTheSameModelAndGeometry) {
  REQUIRE_SHARED();
  const fs::path dir = fs::temp_directory_path() / "coplan_urdf_roundtrip";
  fs::create_directories(dir);
  for (const Robot& r : referenceRobots()) {
    SCOPED_TRACE(r.urdf);
    UrdfImportOptions o;
    o.srdf_path = r.srdf;
    const UrdfImport im = importUrdf(r.urdf, o);
    const std::string text = urdfImportYaml(im, dir.string());
    const RobotDescription back = parseRobotDescription(text, "roundtrip.yaml", dir.string());
    const RobotModel& a = im.model;
    const RobotModel& b = back.model;
    ASSERT_EQ(a.dof(), b.dof());
    EXPECT_LT(poseError(a.T_world_base, b.T_world_base), 1e-15);
    EXPECT_LT(poseError(a.T_flange_tool, b.T_flange_tool), 1e-15);
    for (int j = 0; j < a.dof(); ++j) {
      EXPECT_EQ(a.joints[j].name, b.joints[j].name);
      EXPECT_EQ(a.joints[j].alpha, b.joints[j].alpha);
      EXPECT_EQ(a.joints[j].d, b.joints[j].d);
      EXPECT_EQ(a.joints[j].theta, b.joints[j].theta);
      EXPECT_EQ(a.joints[j].r, b.joints[j].r);
      EXPECT_EQ(a.joints[j].limits.q_min, b.joints[j].limits.q_min);
      EXPECT_EQ(a.joints[j].limits.v_max, b.joints[j].limits.v_max);
      EXPECT_EQ(a.joints[j].limits.a_max, b.joints[j].limits.a_max);
      EXPECT_EQ(a.joints[j].limits.effort_max, b.joints[j].limits.effort_max);
      EXPECT_EQ(a.joints[j].inertial.mass, b.joints[j].inertial.mass);
      EXPECT_LT((a.joints[j].inertial.com - b.joints[j].inertial.com).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_LT((a.joints[j].inertial.inertia_origin - b.joints[j].inertial.inertia_origin).cwiseAbs().maxCoeff(), 1e-15);
    }
    // The SRDF's pairs travel as allowed_self_collisions, the robot's complete list.
    EXPECT_TRUE(im.geometry.self_pairs_listed);
    EXPECT_FALSE(im.allowed_pairs.empty());
    EXPECT_TRUE(back.geometry.self_pairs_listed);
    EXPECT_EQ(back.geometry.allowed_pairs, im.allowed_pairs);
    ASSERT_EQ(back.geometry.bodies.size(), im.geometry.bodies.size());
    for (std::size_t k = 0; k < im.geometry.bodies.size(); ++k) {
      EXPECT_EQ(back.geometry.bodies[k].name, im.geometry.bodies[k].name);
      ASSERT_EQ(back.geometry.bodies[k].shapes.size(), im.geometry.bodies[k].shapes.size());
      for (std::size_t s = 0; s < im.geometry.bodies[k].shapes.size(); ++s) {
        const Shape& x = im.geometry.bodies[k].shapes[s];
        const Shape& y = back.geometry.bodies[k].shapes[s];
        EXPECT_EQ(x.type, y.type);
        EXPECT_LT(poseError(x.T_frame_shape, y.T_frame_shape), 1e-12);
        if (x.type == ShapeType::Mesh) {
          EXPECT_EQ(x.mesh->vertices.size(), y.mesh->vertices.size());
          EXPECT_LT((x.mesh->vertices[0] - y.mesh->vertices[0]).norm(), 1e-15);
        }
      }
    }
  }
}

TEST(UrdfImport, GeometryBuildsACollisionModelWithTheSrdfPairs) {
  REQUIRE_SHARED();
  for (const Robot& r : referenceRobots()) {
    SCOPED_TRACE(r.urdf);
    UrdfImportOptions o;
    o.srdf_path = r.srdf;
    const UrdfImport im = importUrdf(r.urdf, o);
    CollisionScene scene;
    scene.robots.push_back({"arm", im.model, im.geometry});
    for (const auto& [a, b] : im.allowed_pairs) scene.allowed_pairs.emplace_back("arm/" + a, "arm/" + b);
    const CollisionModel model(scene, r.urdf);  // spheres computed from the meshes here
    EXPECT_EQ(model.elementCount(), im.model.dof() + 1);
    for (const auto& [a, b] : im.allowed_pairs)
      EXPECT_TRUE(model.isAllowed(model.findElement("arm/" + a), model.findElement("arm/" + b))) << a << " " << b;
    for (int e = 1; e < model.elementCount(); ++e) EXPECT_FALSE(model.elementSpheres(e).empty()) << model.elementName(e);
    CollisionWorkspace ws(model);
    // With the SRDF's list as the complete list of allowed pairs, the Panda's zero
    // configuration is really in collision (the hand meets link5 with the wrist folded); its
    // "ready" pose (the MotionBenchMaker start state) is free, and so is the UR5's zero.
    VecX q = VecX::Zero(im.model.dof()).cwiseMax(im.model.lowerLimits()).cwiseMin(im.model.upperLimits());
    if (im.model.dof() == 7) {
      q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
      EXPECT_FALSE(isCollisionFree(model, ws, VecX::Zero(7)));
    }
    EXPECT_TRUE(isCollisionFree(model, ws, q));
  }
}

// ---- malformed URDFs -------------------------------------------------------------------------
class UrdfMalformed : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / "coplan_urdf_malformed";
  void SetUp() override { fs::create_directories(dir); }
  std::string write(const std::string& name, const std::string& body) {
    const fs::path p = dir / (name + ".urdf");
    std::ofstream(p) << "<robot name=\"bad\">\n" << body << "\n</robot>\n";
    return p.string();
  }
  static std::string inertial(const std::string& mass = "1", const std::string& ixx = "0.01") {
    return "<inertial><mass value=\"" + mass + "\"/><inertia ixx=\"" + ixx +
           "\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";
  }
  static std::string joint(const std::string& name, const std::string& parent, const std::string& child,
                           const std::string& type = "revolute", const std::string& xyz = "0 0 0.1") {
    return "<joint name=\"" + name + "\" type=\"" + type + "\"><origin xyz=\"" + xyz + "\"/><parent link=\"" + parent +
           "\"/><child link=\"" + child + "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/></joint>";
  }
  // The ModelError names the file and every given fragment.
  void expectError(const std::string& path, std::initializer_list<const char*> fragments) {
    try {
      importUrdf(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const ModelError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      for (const char* f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
    }
  }
};

TEST_F(UrdfMalformed, GoodSmallUrdfImports) {
  const std::string p = write("good", "<link name=\"a\"/><link name=\"b\">" + inertial() + "</link><link name=\"c\">" +
                                          inertial() + "</link>" + joint("j1", "a", "b") + joint("j2", "b", "c", "revolute", "0.2 0 0"));
  const UrdfImport im = importUrdf(p);
  EXPECT_EQ(im.model.dof(), 2);
}

TEST_F(UrdfMalformed, MissingLink) {
  expectError(write("missing_link", "<link name=\"a\"/><link name=\"b\">" + inertial() + "</link>" + joint("j1", "a", "b") +
                                        joint("j2", "b", "ghost")),
              {"ghost"});
}

TEST_F(UrdfMalformed, LinkWithTwoParents) {
  expectError(write("two_parents", "<link name=\"a\"/><link name=\"b\">" + inertial() + "</link><link name=\"c\">" +
                                       inertial() + "</link>" + joint("j1", "a", "b") + joint("j2", "a", "c") +
                                       joint("j3", "c", "b")),
              {"link 'b'", "two parents"});
}

TEST_F(UrdfMalformed, LoopDetachedFromTheRoot) {
  expectError(write("loop", "<link name=\"a\"/><link name=\"b\">" + inertial() + "</link><link name=\"c\">" + inertial() +
                                "</link><link name=\"d\">" + inertial() + "</link>" + joint("j1", "a", "b") +
                                joint("j2", "c", "d") + joint("j3", "d", "c")),
              {"loop"});
}

TEST_F(UrdfMalformed, FloatingJointInTheChain) {
  expectError(write("floating", "<link name=\"a\"/><link name=\"b\">" + inertial() + "</link><link name=\"c\">" +
                                    inertial() + "</link>" + joint("j1", "a", "b", "floating") + joint("j2", "b", "c")),
              {"joint 'j1'", "floating"});
}

TEST_F(UrdfMalformed, MissingMesh) {
  expectError(write("missing_mesh", "<link name=\"a\"/><link name=\"b\">" + inertial() +
                                        "<collision><geometry><mesh filename=\"package://pkg/meshes/nothere.stl\"/></geometry></collision></link>" +
                                        joint("j1", "a", "b")),
              {"link 'b'", "nothere.stl"});
}

TEST_F(UrdfMalformed, NanValue) {
  expectError(write("nan_origin", "<link name=\"a\"/><link name=\"b\">" + inertial() + "</link>" +
                                      joint("j1", "a", "b", "revolute", "nan 0 0")),
              {"j1"});
  expectError(write("nan_mass", "<link name=\"a\"/><link name=\"forearm\">" + inertial("nan") + "</link>" +
                                    joint("j1", "a", "forearm")),
              {"forearm"});
}

TEST_F(UrdfMalformed, InertiaNotPositiveSemiDefinite) {
  expectError(write("bad_inertia", "<link name=\"a\"/><link name=\"b\">" + inertial("1", "-0.5") + "</link>" +
                                       joint("j1", "a", "b")),
              {"link 'b'", "positive semi-definite"});
}

TEST_F(UrdfMalformed, ZeroMassAtTheEndOfTheChain) {
  expectError(write("massless", "<link name=\"a\"/><link name=\"b\">" + inertial() + "</link><link name=\"c\"/>" +
                                    joint("j1", "a", "b") + joint("j2", "b", "c")),
              {"joint 'j2'", "no mass"});
}

TEST(UrdfImportLoad, LoadRobotAcceptsAUrdfPath) {
  REQUIRE_SHARED();
  const RobotModel m = loadRobot(referenceRobots()[1].urdf);
  EXPECT_EQ(m.dof(), 6);
  const RobotDescription d = loadRobotDescription(referenceRobots()[0].urdf);
  EXPECT_EQ(d.model.dof(), 7);
  EXPECT_TRUE(d.geometry_from_file);
  EXPECT_EQ(d.geometry.bodies.size(), 8u);
}

// ---- the CLI ---------------------------------------------------------------------------------
#ifdef COPLAN_EXE
int runCli(const std::string& args, const fs::path& err) {
  const std::string cmd = std::string("\"") + COPLAN_EXE + "\" " + args + " >/dev/null 2>\"" + err.string() + "\"";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(UrdfImportCli, WritesARobotFileThatLoadsBack) {
  REQUIRE_SHARED();
  const fs::path dir = fs::temp_directory_path() / "coplan_urdf_cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Robot r = referenceRobots()[1];
  const fs::path out = dir / "ur5.yaml", err = dir / "err.txt";
  // Without the sphere covers (minutes for the UR5's gripper meshes; the bundled ur5.yaml is this
  // import with covers, checked in test_panda_geometry and test_ur5_geometry).
  ASSERT_EQ(runCli("import-urdf " + r.urdf + " --srdf " + r.srdf + " --cover-spheres 0 -o " + out.string(), err), 0)
      << slurp(err);
  EXPECT_NE(slurp(err).find("acceleration limits not in the URDF"), std::string::npos) << slurp(err);
  EXPECT_EQ(slurp(out).find("spheres:"), std::string::npos);
  const RobotDescription d = loadRobotDescription(out.string());
  UrdfImportOptions o;
  o.srdf_path = r.srdf;
  const UrdfImport im = importUrdf(r.urdf, o);
  ASSERT_EQ(d.model.dof(), im.model.dof());
  KinematicsWorkspace wa(d.model), wb(im.model);
  std::mt19937 rng(3);
  for (int s = 0; s < 100; ++s) {
    const VecX q = randomConfig(im.model, rng);
    EXPECT_LT(poseError(toolPose(d.model, wa, q), toolPose(im.model, wb, q)), 1e-14);
  }
  for (std::size_t b = 0; b < im.geometry.bodies.size(); ++b)
    EXPECT_EQ(d.geometry.bodies[b].shapes.size(), im.geometry.bodies[b].shapes.size());
}

// The covers import-urdf writes by default: a provable cover of each body's shapes, read back as
// the body's spheres (so loading computes none), containing the shapes.
TEST(UrdfImportCli, WritesProvableSphereCovers) {
  const fs::path dir = fs::temp_directory_path() / "coplan_urdf_cli_covers";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path urdf = dir / "arm.urdf", out = dir / "arm.yaml", err = dir / "err.txt";
  std::ofstream(urdf) << "<robot name=\"arm\"><link name=\"base\"><collision><geometry><cylinder radius=\"0.1\" "
                         "length=\"0.2\"/></geometry></collision></link>"
                         "<link name=\"arm\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" "
                         "ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial><collision><origin xyz=\"0.25 0 0\"/><geometry>"
                         "<box size=\"0.5 0.05 0.04\"/></geometry></collision></link>"
                         "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/>"
                         "<origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/>"
                         "<limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"10\"/></joint></robot>";
  ASSERT_EQ(runCli("import-urdf " + urdf.string() + " -o " + out.string(), err), 0) << slurp(err);
  EXPECT_NE(slurp(out).find("spheres:   #"), std::string::npos) << slurp(out);
  EXPECT_NE(slurp(err).find("sphere covers in"), std::string::npos) << slurp(err);
  const RobotDescription d = loadRobotDescription(out.string());
  ASSERT_EQ(d.geometry.bodies.size(), 2u);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (const BodyGeometry& b : d.geometry.bodies) {
    ASSERT_FALSE(b.spheres.empty()) << b.name;
    ASSERT_EQ(b.shapes.size(), 1u);
    const Shape& s = b.shapes[0];
    // Points of the solid (box: its own frame; cylinder: radius 0.1, half length 0.1 about z).
    for (int k = 0; k < 2000; ++k) {
      Vec3 p;
      if (s.type == ShapeType::Box) {
        p = s.T_frame_shape * Vec3(u(rng) * s.size.x(), u(rng) * s.size.y(), u(rng) * s.size.z());
      } else {
        const double a = 12.0 * u(rng), r = 0.1 * std::sqrt(u(rng) + 0.5);
        p = s.T_frame_shape * Vec3(r * std::cos(a), r * std::sin(a), 0.2 * u(rng));
      }
      bool in = false;
      for (const BoundingSphere& sp : b.spheres) in = in || sp.contains(p, 1e-12);
      ASSERT_TRUE(in) << b.name << " " << p.transpose();
    }
  }
}

TEST(UrdfImportCli, MalformedUrdfExitsTwoAndWritesNothing) {
  const fs::path dir = fs::temp_directory_path() / "coplan_urdf_cli_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path urdf = dir / "bad.urdf", out = dir / "out.yaml", err = dir / "err.txt";
  std::ofstream(urdf) << "<robot name=\"bad\"><link name=\"a\"/><link name=\"b\"><inertial><mass value=\"1\"/>"
                         "<inertia ixx=\"-1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
                         "<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/>"
                         "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>\n";
  EXPECT_EQ(runCli("import-urdf " + urdf.string() + " -o " + out.string(), err), 2);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(slurp(err).find("link 'b'"), std::string::npos) << slurp(err);
  EXPECT_EQ(runCli("import-urdf " + (dir / "absent.urdf").string() + " -o " + out.string(), err), 2);
  EXPECT_FALSE(fs::exists(out));
}
#endif

}  // namespace
