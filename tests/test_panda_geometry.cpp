// The bundled Panda is the real Panda: its bodies are the maker's collision meshes placed as in
// the maker's URDF (frames checked against the URDF's joint origins composed here), every
// bundled robot's sphere cover contains every point of its mesh surfaces (dense sampling of
// every triangle), the allowed self pairs are exactly the SRDF's disable_collisions mapped onto
// coplan's bodies, and every start and goal state of the MotionBenchMaker Panda problems is
// collision-free against the real meshes with the exact check.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "shared_dir.hpp"
#include "coplan/geometry/bounding_spheres.hpp"
#include "coplan/geometry/kinematics.hpp"
#include "coplan/geometry/mesh.hpp"
#include "coplan/geometry/moveit_import.hpp"
#include "coplan/geometry/robot_description.hpp"
#include "coplan/geometry/robot_io.hpp"
#include "coplan/geometry/scene.hpp"
#include "mbm_states.hpp"

namespace coplan {
namespace {

namespace fs = std::filesystem;

using coplan::test::sharedDir;

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// URDF origin: T = Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll).
Pose urdfOrigin(const Vec3& xyz, const Vec3& rpy) {
  Pose T = Pose::Identity();
  T.linear() = (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
                   .toRotationMatrix();
  T.translation() = xyz;
  return T;
}

Pose rotZ(double a) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
  return T;
}

struct UrdfJoint {
  const char* name;
  Vec3 xyz, rpy;
};

// Joint origins of ../shared/reference/panda.urdf (the MotionBenchMaker Panda), copied by hand;
// UrdfOriginsAreTheFilesOnes re-reads them from the file when it is present.
const std::vector<UrdfJoint>& urdfJoints() {
  static const std::vector<UrdfJoint> j = {
      {"panda_joint1", {0, 0, 0.333}, {0, 0, 0}},
      {"panda_joint2", {0, 0, 0}, {-1.57079632679, 0, 0}},
      {"panda_joint3", {0, -0.316, 0}, {1.57079632679, 0, 0}},
      {"panda_joint4", {0.0825, 0, 0}, {1.57079632679, 0, 0}},
      {"panda_joint5", {-0.0825, 0.384, 0}, {-1.57079632679, 0, 0}},
      {"panda_joint6", {0, 0, 0}, {1.57079632679, 0, 0}},
      {"panda_joint7", {0.088, 0, 0}, {1.57079632679, 0, 0}},
      {"panda_joint8", {0, 0, 0.107}, {0, 0, 0}},                      // fixed: link7 -> link8 (flange)
      {"panda_hand_joint", {0, 0, 0}, {0, 0, -0.785398163397}},        // fixed: link8 -> hand
      {"panda_finger_joint1", {0, 0.065, 0.0584}, {0, 0, 0}},          // hand -> left finger (fixed here)
      {"panda_finger_joint2", {0, -0.065, 0.0584}, {0, 0, 0}},         // hand -> right finger
  };
  return j;
}

Pose urdf(const char* name) {
  for (const auto& j : urdfJoints())
    if (std::string(j.name) == name) return urdfOrigin(j.xyz, j.rpy);
  ADD_FAILURE() << "no joint " << name;
  return Pose::Identity();
}

TEST(PandaGeometry, UrdfOriginsAreTheFilesOnes) {
  const fs::path p = sharedDir() / "reference/panda.urdf";
  if (!fs::exists(p)) GTEST_SKIP() << p << " not present";
  const std::string text = readFile(p);
  for (const auto& j : urdfJoints()) {
    SCOPED_TRACE(j.name);
    const auto at = text.find(std::string("<joint name=\"") + j.name + "\"");
    ASSERT_NE(at, std::string::npos);
    const std::string element = text.substr(at, text.find("</joint>", at) - at);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(element, m, std::regex("<origin[^>]*rpy=\"([^\"]*)\"[^>]*xyz=\"([^\"]*)\"")));
    std::istringstream rpy(m[1].str()), xyz(m[2].str());
    Vec3 r, x;
    rpy >> r.x() >> r.y() >> r.z();
    xyz >> x.x() >> x.y() >> x.z();
    EXPECT_LT((r - j.rpy).norm(), 1e-15);
    EXPECT_LT((x - j.xyz).norm(), 1e-15);
  }
}

TEST(PandaGeometry, CoplanFramesAreTheUrdfLinkFrames) {
  const RobotModel model = loadRobot("panda");
  KinematicsWorkspace ws(model);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    VecX q(7);
    for (int k = 0; k < 7; ++k)
      q[k] = std::uniform_real_distribution<double>(model.joints[k].limits.q_min, model.joints[k].limits.q_max)(rng);
    if (trial == 0) q.setZero();
    forwardKinematics(model, ws, q);
    Pose T = Pose::Identity();  // URDF: T_0_j = prod origin_k Rz(q_k)
    for (int j = 1; j <= 7; ++j) {
      T = T * urdf(urdfJoints()[j - 1].name) * rotZ(q[j - 1]);
      const Pose C = framePose(model, ws, j, Expressed::Base);
      // The URDF's pi/2 is written with 12 digits (1.57079632679): 4.9e-12 rad off per joint.
      EXPECT_LT((C.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-10) << "frame " << j << " q = " << q.transpose();
    }
    // Flange: URDF panda_link8.
    const Pose F = framePose(model, ws, 7, Expressed::Base) * model.T_flange_tool;
    EXPECT_LT((F.matrix() - (T * urdf("panda_joint8")).matrix()).cwiseAbs().maxCoeff(), 1e-10);
  }
}

// The same check with the URDF's angles taken as exact multiples of pi/2, to 1e-12.
TEST(PandaGeometry, CoplanFramesMatchTheUrdfTo1e12WithExactRightAngles) {
  const RobotModel model = loadRobot("panda");
  KinematicsWorkspace ws(model);
  std::mt19937 rng(12);
  for (int trial = 0; trial < 200; ++trial) {
    VecX q(7);
    for (int k = 0; k < 7; ++k)
      q[k] = std::uniform_real_distribution<double>(model.joints[k].limits.q_min, model.joints[k].limits.q_max)(rng);
    forwardKinematics(model, ws, q);
    Pose T = Pose::Identity();
    for (int j = 1; j <= 7; ++j) {
      const UrdfJoint& u = urdfJoints()[j - 1];
      const Vec3 rpy = (u.rpy / (M_PI / 2)).array().round().matrix() * (M_PI / 2);
      T = T * urdfOrigin(u.xyz, rpy) * rotZ(q[j - 1]);
      EXPECT_LT((framePose(model, ws, j, Expressed::Base).matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-12)
          << "frame " << j;
    }
  }
}

TEST(PandaGeometry, BodiesAreTheMakersMeshesAtTheUrdfPlacements) {
  const RobotDescription d = loadRobotDescription("panda");
  ASSERT_TRUE(d.geometry_from_file);
  ASSERT_EQ(d.geometry.bodies.size(), 8u);
  const char* files[] = {"link0.obj", "link1.obj", "link2.obj", "link3.obj", "link4.obj", "link5.obj", "link6.obj", "link7.obj"};
  for (int j = 0; j <= 7; ++j) {
    const BodyGeometry& b = d.geometry.bodies[j];
    ASSERT_EQ(b.shapes.size(), j == 7 ? 4u : 1u) << b.name;
    EXPECT_EQ(b.shapes[0].type, ShapeType::Mesh);
    EXPECT_EQ(fs::path(b.shapes[0].mesh->source).filename(), files[j]);
    EXPECT_LT((b.shapes[0].T_frame_shape.matrix() - Pose::Identity().matrix()).cwiseAbs().maxCoeff(), 1e-15);
  }
  const auto& s7 = d.geometry.bodies[7].shapes;
  EXPECT_EQ(fs::path(s7[1].mesh->source).filename(), "hand.obj");
  EXPECT_EQ(fs::path(s7[2].mesh->source).filename(), "finger.obj");
  EXPECT_EQ(fs::path(s7[3].mesh->source).filename(), "finger.obj");
  const Pose hand = urdf("panda_joint8") * urdf("panda_hand_joint");
  const Pose left = hand * urdf("panda_finger_joint1");
  const Pose right = hand * urdf("panda_finger_joint2") * rotZ(M_PI);  // the URDF's collision origin rpy 0 0 pi
  EXPECT_LT((s7[1].T_frame_shape.matrix() - hand.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((s7[2].T_frame_shape.matrix() - left.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((s7[3].T_frame_shape.matrix() - right.matrix()).cwiseAbs().maxCoeff(), 1e-12);

  // The shipped meshes are byte-identical copies of the reference ones.
  const fs::path ref = sharedDir() / "reference/meshes/collision";
  if (!fs::is_directory(ref)) GTEST_SKIP() << ref << " not present";
  for (const char* f : {"link0.obj", "link1.obj", "link2.obj", "link3.obj", "link4.obj", "link5.obj", "link6.obj",
                        "link7.obj", "hand.obj", "finger.obj"})
    EXPECT_EQ(readFile(fs::path(COPLAN_SOURCE_DIR) / "meshes/panda" / f), readFile(ref / f)) << f;
}

// Every vertex, every edge midpoint and 24 uniform random points of every triangle of every
// mesh of every bundled robot lie inside the union of the body's spheres (as the collision
// model uses them: given in the file, or computed).
TEST(PandaGeometry, SphereCoversContainEveryMeshTriangleOfEveryBundledRobot) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int robots_with_meshes = 0;
  long points = 0;
  for (const std::string& name : bundledRobotNames()) {
    SCOPED_TRACE(name);
    const RobotDescription d = loadRobotDescription(name);
    CollisionScene cs;
    cs.robots.push_back(RobotInstance{"r", d.model, d.geometry});
    const CollisionModel model(cs, name);
    bool has_mesh = false;
    for (std::size_t j = 0; j < d.geometry.bodies.size(); ++j) {
      const BodyGeometry& b = d.geometry.bodies[j];
      if (b.shapes.empty()) continue;
      const int e = model.findElement("r/" + b.name);
      ASSERT_GE(e, 0) << b.name;
      const std::vector<BoundingSphere> spheres = model.elementSpheres(e);
      auto inside = [&](const Vec3& p) {
        for (const auto& s : spheres)
          if (s.contains(p, 1e-9)) return true;
        return false;
      };
      for (const Shape& s : b.shapes) {
        if (s.type != ShapeType::Mesh) continue;
        has_mesh = true;
        const auto& V = s.mesh->vertices;
        for (const auto& t : s.mesh->triangles) {
          const Vec3 a = s.T_frame_shape * V[t[0]], bb = s.T_frame_shape * V[t[1]], c = s.T_frame_shape * V[t[2]];
          std::vector<Vec3> pts = {a, bb, c, 0.5 * (a + bb), 0.5 * (bb + c), 0.5 * (c + a)};
          for (int k = 0; k < 24; ++k) {
            double x = u01(rng), y = u01(rng);
            if (x + y > 1.0) x = 1.0 - x, y = 1.0 - y;
            pts.push_back(a + x * (bb - a) + y * (c - a));
          }
          for (const Vec3& p : pts) {
            ++points;
            ASSERT_TRUE(inside(p)) << b.name << " " << s.mesh->source << " point " << p.transpose();
          }
        }
      }
    }
    robots_with_meshes += has_mesh;
  }
  EXPECT_GE(robots_with_meshes, 1);  // the Panda
  EXPECT_GT(points, 100000);
}

// nearConvexParts on every bundled robot's meshes: the parts hold exactly the mesh's triangles
// (as coordinate triples, each once), and each part is convex within the tolerance as measured
// independently by meshConcavity; a convex mesh (the Panda's link1) stays one part, and a
// concave one (link6, a triangle soup of 29 pieces) is split.
TEST(PandaGeometry, NearConvexPartsPartitionEveryBundledMesh) {
  constexpr double tol = 2e-3;
  std::map<std::string, std::size_t> parts_of;
  for (const std::string& name : bundledRobotNames()) {
    const RobotDescription d = loadRobotDescription(name);
    for (const BodyGeometry& b : d.geometry.bodies)
      for (const Shape& s : b.shapes) {
        if (s.type != ShapeType::Mesh) continue;
        SCOPED_TRACE(name + "/" + b.name + " " + s.mesh->source);
        const std::vector<TriangleMesh> parts = nearConvexParts(*s.mesh, tol);
        auto key = [](const TriangleMesh& m, const Eigen::Vector3i& t) {
          std::array<std::array<double, 3>, 3> k;
          for (int j = 0; j < 3; ++j) k[static_cast<std::size_t>(j)] = {m.vertices[t[j]].x(), m.vertices[t[j]].y(), m.vertices[t[j]].z()};
          std::rotate(k.begin(), std::min_element(k.begin(), k.end()), k.end());  // same winding, any start
          return k;
        };
        std::multiset<std::array<std::array<double, 3>, 3>> whole, joined;
        for (const auto& t : s.mesh->triangles) whole.insert(key(*s.mesh, t));
        for (const TriangleMesh& p : parts) {
          EXPECT_LE(meshConcavity(p), tol + 1e-12);
          EXPECT_LE(p.triangles.size(), 512u);
          for (const auto& t : p.triangles) joined.insert(key(p, t));
        }
        EXPECT_TRUE(whole == joined) << whole.size() << " triangles in the mesh, " << joined.size() << " in its parts";
        parts_of[name + "/" + b.name] += parts.size();
      }
  }
  for (const auto& [body, n] : parts_of) std::cout << "  " << body << ": " << n << " part(s)\n";
  EXPECT_EQ(parts_of.at("panda/link1"), 1u);
  EXPECT_GT(parts_of.at("panda/link6"), 1u);
}

// tightMeshCover on meshes with a known answer: a closed box and a cylinder prism, and an open
// single long triangle (no interior at all): the union contains every surface point.
TEST(PandaGeometry, TightMeshCoverContainsTheSurfaceAndKeepsItsBudget) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<std::pair<Shape, int>> cases;
  cases.push_back({Shape::fromMesh(std::make_shared<TriangleMesh>(makeBoxMesh(Vec3(0.3, 0.1, 0.05)))), 12});
  Pose P = Pose::Identity();
  P.translation() = Vec3(0.1, -0.2, 0.3);
  P.linear() = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  cases.push_back({Shape::fromMesh(std::make_shared<TriangleMesh>(makeCylinderMesh(0.05, 0.4, 24)), P), 20});
  auto tri = std::make_shared<TriangleMesh>();
  tri->vertices = {Vec3(0, 0, 0), Vec3(1.0, 0, 0), Vec3(0.5, 0.02, 0)};
  tri->triangles = {Eigen::Vector3i(0, 1, 2)};
  cases.push_back({Shape::fromMesh(tri), 8});
  for (const auto& [shape, target] : cases) {
    MeshCoverOptions o;
    o.target_spheres = target;
    o.excess_samples = 5000;
    o.centre_grid = 300;
    o.max_edge = 0.02;
    MeshCoverStats st;
    const auto cover = tightMeshCover({shape}, o, &st);
    EXPECT_EQ(st.spheres, static_cast<int>(cover.size()));
    EXPECT_LE(static_cast<int>(cover.size()), target);
    for (const auto& t : shape.mesh->triangles) {
      const Vec3 a = shape.T_frame_shape * shape.mesh->vertices[t[0]], b = shape.T_frame_shape * shape.mesh->vertices[t[1]],
                 c = shape.T_frame_shape * shape.mesh->vertices[t[2]];
      for (int k = 0; k < 500; ++k) {
        double x = u01(rng), y = u01(rng);
        if (x + y > 1.0) x = 1.0 - x, y = 1.0 - y;
        const Vec3 p = a + x * (b - a) + y * (c - a);
        bool in = false;
        for (const auto& s : cover) in = in || s.contains(p);
        ASSERT_TRUE(in) << p.transpose();
      }
    }
  }
  // The box: the union is much tighter than the enclosing sphere (volume ratio 27 for this box).
  MeshCoverOptions o;
  o.excess_samples = 5000;
  o.centre_grid = 300;
  o.max_edge = 0.02;
  MeshCoverStats st;
  const auto cover = tightMeshCover({cases[0].first}, o, &st);
  measureSphereCover({cases[0].first}, cover, st, 40000);
  EXPECT_NEAR(st.inside_volume, 0.3 * 0.1 * 0.05, 0.05 * 0.3 * 0.1 * 0.05);
  EXPECT_LT(st.union_volume, 3.0 * st.inside_volume);
  EXPECT_GT(st.interior_covered, 0.99);
}

// ---- self-collision pairs --------------------------------------------------------------------

std::set<std::pair<std::string, std::string>> selfAllowed(const CollisionModel& model) {
  std::set<std::pair<std::string, std::string>> out;
  for (auto [a, b] : model.allowedPairNames()) {
    if (a.rfind("panda/", 0) != 0 || b.rfind("panda/", 0) != 0) continue;
    a = a.substr(6), b = b.substr(6);
    if (b < a) std::swap(a, b);
    out.insert({a, b});
  }
  return out;
}

CollisionModel pandaAlone(bool allow_touching_at_zero) {
  CollisionScene cs;
  const RobotDescription d = loadRobotDescription("panda");
  cs.robots.push_back(RobotInstance{"panda", d.model, d.geometry});
  cs.allow_touching_at_zero = allow_touching_at_zero;
  return CollisionModel(cs, "panda");
}

TEST(PandaGeometry, AllowedSelfPairsAreTheSrdfsMappedOntoBodies) {
  const CollisionModel model = pandaAlone(true);
  const auto allowed = selfAllowed(model);
  // allow_touching_at_zero does not apply: the robot file lists its pairs.
  EXPECT_EQ(allowed, selfAllowed(pandaAlone(false)));
  EXPECT_EQ(allowed.size(), 18u);

  const fs::path p = sharedDir() / "reference/panda.srdf";
  if (!fs::exists(p)) GTEST_SKIP() << p << " not present";
  const std::string text = readFile(p);
  const std::regex re("<disable_collisions\\s+link1=\"([^\"]+)\"\\s+link2=\"([^\"]+)\"");
  std::set<std::pair<std::string, std::string>> disabled;  // SRDF link pairs, both orders
  int count = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it, ++count) {
    disabled.insert({(*it)[1], (*it)[2]});
    disabled.insert({(*it)[2], (*it)[1]});
  }
  EXPECT_EQ(count, 34);
  // A body pair is allowed iff every pair of its URDF links is disabled in the SRDF.
  const std::map<std::string, std::vector<std::string>> links = {
      {"base", {"panda_link0"}}, {"link1", {"panda_link1"}}, {"link2", {"panda_link2"}}, {"link3", {"panda_link3"}},
      {"link4", {"panda_link4"}}, {"link5", {"panda_link5"}}, {"link6", {"panda_link6"}},
      {"link7", {"panda_link7", "panda_hand", "panda_leftfinger", "panda_rightfinger"}}};
  std::set<std::pair<std::string, std::string>> expected;
  for (const auto& [a, la] : links)
    for (const auto& [b, lb] : links) {
      if (!(a < b)) continue;
      bool all = true;
      for (const auto& x : la)
        for (const auto& y : lb) all = all && disabled.count({x, y});
      if (all) expected.insert({a, b});
    }
  // Except (link2, link6): "Never" in the SRDF, but the meshes really collide (below), so checked.
  ASSERT_TRUE(expected.count({"link2", "link6"}));
  expected.erase({"link2", "link6"});
  EXPECT_EQ(allowed, expected);
  EXPECT_FALSE(allowed.count({"link5", "link7"}));  // the hand can hit link 5: checked
}

// The SRDF's "Never" pair panda_link2-panda_link6 collides here (found by uniform sampling of the
// joint box, 21 of 20 000 configurations): a pair that can really collide is not skipped.
TEST(PandaGeometry, SrdfNeverPairLink2Link6CanCollide) {
  const CollisionModel model = pandaAlone(true);
  CollisionWorkspace ws(model);
  VecX q(7);
  q << -0.6525, 1.7111, 0.5435, -3.0511, -2.5619, 3.0016, -0.0879;
  ASSERT_TRUE(withinLimits(model.robot(0), q));
  CollisionRequest req;
  req.level = CheckLevel::Exact;
  req.stop_at_first = false;
  CollisionResult r;
  ASSERT_TRUE(checkCollision(model, ws, q, req, r));
  bool link2_link6 = false;
  for (const auto& p : r.pairs) {
    const std::string a = model.elementName(p.a), b = model.elementName(p.b);
    link2_link6 = link2_link6 || (a == "panda/link2" && b == "panda/link6") || (a == "panda/link6" && b == "panda/link2");
  }
  EXPECT_TRUE(link2_link6);
}

TEST(PandaGeometry, AllowedSelfCollisionsKeyErrors) {
  const std::string base = bundledRobotSource("planar2");
  auto err = [&](const std::string& extra) {
    try {
      parseRobotDescription(base + extra, "arm.yaml");
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_NE(err("allowed_self_collisions: [[link1, link7]]\n").find("unknown body 'link7'"), std::string::npos);
  EXPECT_NE(err("allowed_self_collisions: [[link1, link1]]\n").find("paired with itself"), std::string::npos);
  EXPECT_NE(err("allowed_self_collisions: [[link1]]\n").find("allowed_self_collisions[0]: expected a pair"), std::string::npos);
  EXPECT_NE(err("allowed_self_collisions: 3\n").find("arm.yaml: line"), std::string::npos);
  const RobotDescription ok = parseRobotDescription(base + "allowed_self_collisions: [[base, link2]]\n", "arm.yaml");
  EXPECT_TRUE(ok.geometry.self_pairs_listed);
  ASSERT_EQ(ok.geometry.allowed_pairs.size(), 1u);
  EXPECT_EQ(ok.geometry.allowed_pairs[0], (std::pair<std::string, std::string>("base", "link2")));
}

// Real self collisions that the checked pairs catch, at the exact level: at q = 0 (clamped into
// the limits: q4 = -0.0698) the wrist is folded (q6 = 0) and the hand meets link 5, a pair the
// SRDF does not disable; with q6 = pi/2 (the SRDF's "ready" wrist) the arm is free. Joint 4
// fully bent folds the wrist and hand into the upper arm.
TEST(PandaGeometry, RealSelfCollisionsAreCaught) {
  const CollisionModel model = pandaAlone(true);
  CollisionWorkspace ws(model);
  CollisionRequest req;
  req.level = CheckLevel::Exact;
  req.stop_at_first = false;
  CollisionResult r;
  const RobotModel& rm = model.robot(0);
  EXPECT_TRUE(checkCollision(model, ws, VecX::Zero(7).cwiseMax(rm.lowerLimits()).cwiseMin(rm.upperLimits()), req, r));
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_EQ(model.elementName(r.pairs[0].a) + " " + model.elementName(r.pairs[0].b), "panda/link5 panda/link7");
  VecX ready(7);
  ready << 0, 0, 0, -0.0698, 0, 1.571, 0.785;
  EXPECT_FALSE(checkCollision(model, ws, ready, req, r));
  ready << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;  // the SRDF's "ready" state
  EXPECT_FALSE(checkCollision(model, ws, ready, req, r));
  VecX folded(7);
  folded << 0, 0, 0, -3.0, 0, 0.0, 0;
  EXPECT_TRUE(checkCollision(model, ws, folded, req, r));
  EXPECT_TRUE(!isCollisionFree(model, ws, folded));
}

// ---- MotionBenchMaker start and goal states against the real meshes ----------------------

TEST(PandaGeometry, MotionBenchMakerStartsAndGoalsAreFreeWithTheRealMeshes) {
  const fs::path root = sharedDir() / "benchmarks/motionbenchmaker/panda";
  if (!fs::is_directory(root)) GTEST_SKIP() << root << " not present (MotionBenchMaker problems)";
  const test::MbmStates s = test::checkMbmStates(root, loadRobotDescription("panda"), "panda", true);
  const int problems = s.problems, states = s.states, outside_limits = s.outside_limits;
  const std::vector<std::string>& colliding = s.colliding;
  EXPECT_EQ(problems, 105);
  EXPECT_EQ(states, 210);
  EXPECT_LE(outside_limits, 1);  // table_under_pick/request0003's goal: joint 4 = -0.0428 > -0.0698
  std::string list;
  for (const auto& c : colliding) list += "\n  " + c;
  EXPECT_TRUE(colliding.empty()) << colliding.size() << " states collide with the real meshes:" << list;
}

// The clearance of a distance query (branch and bound over the pairs, near-convex parts with
// separating-gap and convex-hull bounds in front of the meshes' BVH distance) equals the brute
// minimum of FCL's distance between the whole shapes of every checked pair.
TEST(PandaGeometry, ClearanceEqualsTheBruteForceMeshDistance) {
  const Scene s = loadScene(std::string(COPLAN_SOURCE_DIR) + "/scenes/panda_table_shelf.yaml");
  const CollisionModel model(s.collision, s.source);
  CollisionWorkspace ws(model);
  // Shapes and frame of every element, by name.
  std::map<std::string, const std::vector<Shape>*> shapes;
  for (const RobotInstance& r : s.collision.robots)
    for (const BodyGeometry& b : r.geometry.bodies) shapes[r.name + "/" + b.name] = &b.shapes;
  for (const Obstacle& o : s.collision.obstacles) shapes[o.name] = &o.shapes;
  if (s.collision.object) shapes[s.collision.object->name] = &s.collision.object->shapes;
  std::mt19937 rng(5);
  const RobotModel& arm = model.robot(0);
  int checked = 0;
  while (checked < 6) {
    VecX q(arm.dof());
    for (int j = 0; j < arm.dof(); ++j)
      q[j] = std::uniform_real_distribution<double>(arm.joints[j].limits.q_min, arm.joints[j].limits.q_max)(rng);
    CollisionRequest req;
    req.distance = true;
    CollisionResult res;
    if (checkCollision(model, ws, q, req, res)) continue;
    ++checked;
    updateCollisionPoses(model, ws, q);
    double brute = std::numeric_limits<double>::infinity();
    for (int a = 0; a < model.elementCount(); ++a)
      for (int b = a + 1; b < model.elementCount(); ++b) {
        const bool obstacles = model.elementName(a).find('/') == std::string::npos &&
                               model.elementName(b).find('/') == std::string::npos;
        if (model.isAllowed(a, b) || obstacles) continue;
        ASSERT_TRUE(shapes.count(model.elementName(a)) && shapes.count(model.elementName(b))) << model.elementName(a);
        for (const Shape& sa : *shapes[model.elementName(a)])
          for (const Shape& sb : *shapes[model.elementName(b)])
            brute = std::min(brute, shapeDistance(sa, ws.elementPose(a), sb, ws.elementPose(b)));
      }
    EXPECT_NEAR(res.clearance, brute, 1e-6) << "configuration " << checked;
  }
}

}  // namespace
}  // namespace coplan
