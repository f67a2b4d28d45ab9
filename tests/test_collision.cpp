// Collision layer: shapes against closed forms, meshes against FCL primitives, sphere covers
// against the exact geometry, the world's cascade against plain FCL, motion checks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <thread>

#include "coplan/geometry/bounding_spheres.hpp"
#include "coplan/geometry/collision.hpp"
#include "coplan/geometry/mesh.hpp"
#include "coplan/geometry/shapes.hpp"

// Allocation counter for the no-allocation test (counts every operator new in this binary).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
// The nothrow forms too (std::stable_sort's temporary buffer uses them): left to the runtime,
// AddressSanitizer's nothrow new would be freed by the free() above (alloc-dealloc-mismatch).
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(n ? n : 1);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace coplan {
namespace {

const std::string kMeshDir = std::string(COPLAN_TEST_DATA) + "/meshes/";

Pose trans(double x, double y, double z) { return makePose(Mat3::Identity(), Vec3(x, y, z)); }

Pose randomPose(std::mt19937& rng, double extent) {
  std::uniform_real_distribution<double> u(-extent, extent), a(-M_PI, M_PI);
  return makePose(rotationFromRpy(a(rng), a(rng), a(rng)), Vec3(u(rng), u(rng), u(rng)));
}

// Planar arm in the x-y plane (SPEC §6.1/6.2 kinematics, identity base), rods along x_j.
RobotModel planarArm(const std::vector<double>& lengths, double tool) {
  RobotModel m;
  m.name = "planar" + std::to_string(lengths.size() + 1);
  double d = 0.0;
  for (std::size_t j = 0; j <= lengths.size(); ++j) {
    Joint J;
    J.name = "j" + std::to_string(j + 1);
    J.d = d;
    J.limits = {j == 0 ? 0.0 : -M_PI / 2, j == 0 ? M_PI : 3 * M_PI / 2, 1.0, 1.0, 1.0, 10.0};
    const double l = j < lengths.size() ? lengths[j] : tool;
    J.inertial = Inertial::slenderRod(1.0, Vec3::Zero(), Vec3(l, 0, 0));
    m.joints.push_back(J);
    if (j < lengths.size()) d = lengths[j];
  }
  m.T_flange_tool = trans(tool, 0, 0);
  return m;
}

RobotModel planar2() { return planarArm({0.5}, 0.2); }
RobotModel planar4() { return planarArm({1.0, 1.0, 1.0}, 0.2); }

// 1-dof slider along world x carrying a sphere of radius r (body 1).
RobotInstance slider(double r) {
  RobotModel m;
  m.name = "slider";
  Joint J;
  J.name = "x";
  J.type = JointType::Prismatic;
  J.limits = {-5.0, 5.0, 1.0, 1.0, 1.0, 10.0};
  J.inertial.mass = 1.0;
  m.joints.push_back(J);
  m.T_world_base = makePose(rotationFromRpy(0, M_PI / 2, 0), Vec3::Zero());  // z_0 along world x
  RobotGeometry g;
  g.bodies.resize(2);
  g.bodies[1].shapes.push_back(Shape::sphere(r));
  return {"slider", m, g};
}

// ---- shapes against closed forms -----------------------------------------------------------

TEST(ShapeDistance, SphereSphereMatchesClosedForm) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> r(0.05, 0.5);
  for (int i = 0; i < 200; ++i) {
    const double r1 = r(rng), r2 = r(rng);
    const Pose T1 = randomPose(rng, 1.0), T2 = randomPose(rng, 1.0);
    const double gap = (T1.translation() - T2.translation()).norm() - r1 - r2;
    EXPECT_NEAR(shapeDistance(Shape::sphere(r1), T1, Shape::sphere(r2), T2), std::max(gap, 0.0), 1e-6);
    EXPECT_EQ(shapesCollide(Shape::sphere(r1), T1, Shape::sphere(r2), T2), gap < 0.0);
  }
}

TEST(ShapeDistance, SphereBoxMatchesClosedForm) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  const Vec3 size(0.4, 0.6, 1.0);
  const Pose T_box = makePose(rotationFromRpy(0.3, -0.2, 0.9), Vec3(0.1, 0.2, -0.1));
  for (int i = 0; i < 200; ++i) {
    const Vec3 p_world(u(rng), u(rng), u(rng));
    const Vec3 p_box = T_box.inverse() * p_world;
    const Vec3 nearest = p_box.cwiseMax(-0.5 * size).cwiseMin(0.5 * size);
    const double r = 0.05;
    const double gap = (p_box - nearest).norm() - r;
    if (std::abs(gap) < 1e-3) continue;  // skip grazing cases
    EXPECT_NEAR(shapeDistance(Shape::sphere(r), trans(p_world.x(), p_world.y(), p_world.z()), Shape::box(size), T_box),
                std::max(gap, 0.0), 1e-5);
    EXPECT_EQ(shapesCollide(Shape::sphere(r), trans(p_world.x(), p_world.y(), p_world.z()), Shape::box(size), T_box),
              gap < 0.0);
  }
}

TEST(ShapeDistance, CapsuleCases) {
  // Parallel capsules (axes along z) at lateral offset s: distance s - r1 - r2.
  for (double s : {0.05, 0.1, 0.3, 1.0}) {
    const double d = shapeDistance(Shape::capsule(0.02, 1.0), trans(0, 0, 0), Shape::capsule(0.03, 0.5), trans(s, 0, 0.2));
    EXPECT_NEAR(d, std::max(s - 0.05, 0.0), 1e-6) << "s = " << s;
  }
  // Capsule against a sphere: distance from the centre to the segment, minus both radii.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Shape cap = Shape::rod(Vec3(-0.3, 0.1, 0), Vec3(0.4, -0.2, 0.3), 0.1);
  const Vec3 a(-0.3, 0.1, 0), b(0.4, -0.2, 0.3);
  for (int i = 0; i < 100; ++i) {
    const Vec3 c(u(rng), u(rng), u(rng));
    const double t = std::clamp((c - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    const double gap = (c - (a + t * (b - a))).norm() - 0.05 - 0.04;
    if (std::abs(gap) < 1e-3) continue;
    EXPECT_NEAR(shapeDistance(cap, Pose::Identity(), Shape::sphere(0.04), trans(c.x(), c.y(), c.z())), std::max(gap, 0.0),
                1e-5);
  }
  // A zero-length capsule behaves like a sphere.
  EXPECT_NEAR(shapeDistance(Shape::capsule(0.1, 0.0), Pose::Identity(), Shape::sphere(0.1), trans(0.5, 0.2, 0)),
              std::hypot(0.5, 0.2) - 0.2, 1e-6);
}

TEST(ShapeDistance, MeshCylinderAgreesWithFclCylinderWithinFacetError) {
  const double r = 0.1, l = 0.6;
  const int segments = 48;
  const double facet = r * (1.0 - std::cos(M_PI / segments));  // inscribed prism
  const Shape mesh = Shape::fromMesh(std::make_shared<TriangleMesh>(makeCylinderMesh(r, l, segments)));
  const Shape cyl = Shape::cylinder(r, l);
  validateMesh(*mesh.mesh, "cylinder", MeshLoadOptions{Vec3::Ones(), 1.0, false, true});
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  int compared = 0;
  for (int i = 0; i < 300; ++i) {
    const Pose T = trans(u(rng), u(rng), u(rng));
    const double dc = shapeDistance(Shape::sphere(0.02), T, cyl, Pose::Identity());
    const double dm = shapeDistance(Shape::sphere(0.02), T, mesh, Pose::Identity());
    if (dc > 0.0) {
      EXPECT_NEAR(dm, dc, facet + 1e-6);
      EXPECT_GE(dm, dc - 1e-6);  // the mesh lies inside the cylinder
      ++compared;
    }
  }
  // A sphere crossing the cylinder's surface (by more than the facet error) hits both. A sphere
  // wholly inside does not touch the mesh surface: BVH meshes are surfaces (docs/collision.md).
  for (int i = 0; i < 24; ++i) {
    const double a = 2 * M_PI * (i + 0.37) / 24, z = -0.25 + 0.5 * i / 24;
    const Pose T = trans((r - 0.01) * std::cos(a), (r - 0.01) * std::sin(a), z);
    EXPECT_TRUE(shapesCollide(Shape::sphere(0.02), T, mesh, Pose::Identity())) << i;
    EXPECT_TRUE(shapesCollide(Shape::sphere(0.02), T, cyl, Pose::Identity())) << i;
  }
  EXPECT_FALSE(shapesCollide(Shape::sphere(0.02), Pose::Identity(), mesh, Pose::Identity()));
  EXPECT_GT(compared, 100);
}

// ---- bounding spheres -----------------------------------------------------------------------

std::vector<Vec3> surfaceSamples(const Shape& s, std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), t(0.0, 1.0);
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) {
    Vec3 x = Vec3::Zero();
    switch (s.type) {
      case ShapeType::Sphere: x = s.radius * Vec3(u(rng), u(rng), u(rng)).normalized(); break;
      case ShapeType::Box: {
        x = 0.5 * s.size.cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
        const int face = i % 3;
        x[face] = (i % 2 ? 0.5 : -0.5) * s.size[face];
        break;
      }
      case ShapeType::Cylinder: {
        const double a = 2 * M_PI * t(rng);
        x = Vec3(s.radius * std::cos(a), s.radius * std::sin(a), 0.5 * s.length * u(rng));
        if (i % 5 == 0) x.z() = 0.5 * s.length;  // rim
        break;
      }
      case ShapeType::Capsule: {
        const Vec3 d = Vec3(u(rng), u(rng), u(rng)).normalized();
        x = s.radius * d + Vec3(0, 0, 0.5 * s.length * (d.z() > 0 ? 1 : -1) * (i % 2 ? t(rng) : 1.0));
        break;
      }
      case ShapeType::Mesh: {
        const auto& tri = s.mesh->triangles[i % s.mesh->triangles.size()];
        double a = t(rng), b = t(rng);
        if (a + b > 1) a = 1 - a, b = 1 - b;
        const auto& v = s.mesh->vertices;
        x = v[tri[0]] + a * (v[tri[1]] - v[tri[0]]) + b * (v[tri[2]] - v[tri[0]]);
        break;
      }
    }
    p.push_back(s.T_frame_shape * x);
  }
  return p;
}

bool covered(const std::vector<BoundingSphere>& spheres, const Vec3& p) {
  for (const auto& s : spheres)
    if (s.contains(p, 1e-12)) return true;
  return false;
}

TEST(BoundingSpheres, CoverEveryPointOfEveryShape) {
  std::mt19937 rng(5);
  auto table = loadMesh(std::string(COPLAN_SOURCE_DIR) + "/meshes/scenes/table.obj");
  auto ball = loadMesh(std::string(COPLAN_SOURCE_DIR) + "/meshes/objects/ball_0.1m.ply");
  const Pose T = makePose(rotationFromRpy(0.4, 0.1, -0.7), Vec3(0.3, -0.2, 0.5));
  const std::vector<Shape> shapes = {Shape::sphere(0.2, T),       Shape::box(Vec3(1.2, 0.6, 0.04), T),
                                     Shape::cylinder(0.05, 0.8, T), Shape::capsule(0.025, 1.0, T),
                                     Shape::capsule(0.3, 0.1, T),   Shape::fromMesh(table, T),
                                     Shape::fromMesh(ball, T)};
  for (const Shape& s : shapes) {
    const BoundingSphere one = enclosingSphere(s);
    const auto cover = coveringSpheres(s);
    EXPECT_LE(static_cast<int>(cover.size()), SphereCoverOptions{}.max_spheres);
    for (const Vec3& p : surfaceSamples(s, rng, 2000)) {
      EXPECT_TRUE(one.contains(p, 1e-12)) << toString(s.type);
      EXPECT_TRUE(covered(cover, p)) << toString(s.type) << " point " << p.transpose();
    }
    if (s.type == ShapeType::Mesh)
      for (const Vec3& v : s.mesh->vertices) {
        EXPECT_TRUE(one.contains(T * v, 1e-12));
        EXPECT_TRUE(covered(cover, T * v));
      }
  }
}

TEST(BoundingSpheres, EnclosingSphereIsTight) {
  std::mt19937 rng(6);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Vec3> p;
  for (int i = 0; i < 3000; ++i) p.push_back(Vec3(1, 2, 3) + 0.7 * Vec3(n(rng), n(rng), n(rng)).normalized());
  const BoundingSphere s = enclosingSphere(p);
  for (const Vec3& x : p) EXPECT_TRUE(s.contains(x));
  EXPECT_LT(s.radius, 0.7 * 1.03);  // minimum is 0.7
  EXPECT_LT((s.center - Vec3(1, 2, 3)).norm(), 0.03);
  // Capsule cover inflation stays within the option's bound when the budget allows.
  for (const auto& c : coveringSpheres(Shape::capsule(0.025, 0.3))) EXPECT_LE(c.radius, 0.025 * 1.15 + 1e-12);
}

// ---- mesh loading ---------------------------------------------------------------------------

TEST(MeshLoading, EveryFormatLoads) {
  for (const char* file : {"cube.stl", "cube.obj", "cube.ply"}) {
    MeshInfo info;
    auto m = loadMesh(kMeshDir + file, {}, &info);
    EXPECT_EQ(m->vertices.size(), 8u) << file;
    EXPECT_EQ(m->triangles.size(), 12u) << file;
    EXPECT_TRUE(info.closed()) << file;
    Vec3 lo = Vec3::Constant(1e9), hi = -lo;
    for (const Vec3& v : m->vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    EXPECT_TRUE(hi.isApprox(Vec3::Constant(0.05), 1e-6)) << file;
    EXPECT_TRUE(lo.isApprox(Vec3::Constant(-0.05), 1e-6)) << file;
  }
  // COLLADA in millimetres (<unit meter="0.001">), z up: 0.1 x 0.2 x 0.3 m along x, y, z.
  auto dae = loadMesh(kMeshDir + "box_mm.dae");
  Vec3 lo = Vec3::Constant(1e9), hi = -lo;
  for (const Vec3& v : dae->vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  EXPECT_TRUE((hi - lo).isApprox(Vec3(0.1, 0.2, 0.3), 1e-6)) << (hi - lo).transpose();
  // Units and scale options.
  MeshLoadOptions mm;
  mm.units = unitsFromName("mm", "test");
  mm.scale = Vec3(1, 2, 3);
  auto scaled = loadMesh(kMeshDir + "cube.stl", mm);
  hi = -Vec3::Constant(1e9);
  for (const Vec3& v : scaled->vertices) hi = hi.cwiseMax(v);
  EXPECT_TRUE(hi.isApprox(Vec3(0.05e-3, 0.1e-3, 0.15e-3), 1e-6));
}

// loadMesh's process cache: the same file loads once (the same mesh object comes back), and a
// file rewritten at the same size with its modification time put back (cp -p, tar) is read
// again: the key includes the content.
TEST(MeshLoading, CacheReusesMeshesAndSeesRewrittenFiles) {
  const std::string path = ::testing::TempDir() + "coplan_cache_triangle.obj";
  auto write = [&](const char* x) {
    std::ofstream(path) << "v 0 0 0\nv " << x << " 0 0\nv 0 1 0\nf 1 2 3\n";
  };
  write("1");
  const auto first = loadMesh(path);
  EXPECT_EQ(loadMesh(path).get(), first.get());
  const auto when = std::filesystem::last_write_time(path);
  write("2");  // same size
  std::filesystem::last_write_time(path, when);
  const auto second = loadMesh(path);
  ASSERT_EQ(second->vertices.size(), 3u);
  double xmax = 0.0;
  for (const Vec3& v : second->vertices) xmax = std::max(xmax, v.x());
  EXPECT_EQ(xmax, 2.0);
  std::filesystem::remove(path);
}

void expectMeshError(const std::string& file, const std::string& fragment, const MeshLoadOptions& opt = {}) {
  try {
    loadMesh(kMeshDir + file, opt);
    ADD_FAILURE() << file << ": no error";
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

TEST(MeshLoading, EveryBadMeshClassGivesItsError) {
  expectMeshError("missing.stl", "not found");
  expectMeshError("cube.xyz", "unsupported mesh format");
  expectMeshError("empty.stl", "");
  expectMeshError("nan.obj", "not finite");
  expectMeshError("degenerate.obj", "degenerate");
  expectMeshError("nonmanifold.obj", "non-manifold");
  MeshLoadOptions lenient;
  lenient.allow_non_manifold = true;
  EXPECT_NO_THROW(loadMesh(kMeshDir + "nonmanifold.obj", lenient));
  lenient.require_closed = true;
  expectMeshError("nonmanifold.obj", "open mesh", lenient);
  EXPECT_THROW(unitsFromName("furlong", "test"), ModelError);
}

TEST(ShapeYaml, ParsesEveryTypeAndNamesErrors) {
  const auto shapes = parseShapesYaml(R"(
- {type: sphere, radius: 0.1}
- {type: box, size: [1, 2, 3], xyz: [0, 0, 1]}
- {type: cylinder, radius: 0.1, length: 0.5, rpy: [0, 1.5707963267948966, 0]}
- {type: capsule, radius: 0.1, length: 0.5}
- {name: rod1, type: rod, from: [0, 0, 0], to: [1, 0, 0], diameter: 0.05}
- {type: mesh, file: cube.stl, units: mm}
)",
                                      "test.yaml", kMeshDir);
  ASSERT_EQ(shapes.size(), 6u);
  EXPECT_EQ(shapes[4].type, ShapeType::Capsule);
  EXPECT_NEAR(shapes[4].length, 1.0, 1e-12);
  EXPECT_TRUE((shapes[4].T_frame_shape * Vec3(0, 0, 0.5)).isApprox(Vec3(1, 0, 0), 1e-12));
  EXPECT_NEAR(shapes[5].mesh->vertices[0].cwiseAbs().maxCoeff(), 0.05e-3, 1e-12);
  auto expectError = [](const std::string& text, const std::string& fragment) {
    try {
      parseShapesYaml(text, "bad.yaml", kMeshDir);
      ADD_FAILURE() << text;
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
    }
  };
  expectError("- {type: cone, radius: 1}", "unknown type 'cone'");
  expectError("- {type: sphere, radius: -1}", "radius");
  expectError("- {name: leg, type: box, size: [1, .nan, 1]}", "'leg'");
  expectError("- {type: mesh, file: nowhere.stl}", "not found");
  expectError("- {type: mesh, file: cube.stl, units: furlong}", "units");
}

// ---- collision world ------------------------------------------------------------------------

TEST(CollisionWorld, SliderClearanceMatchesClosedForm) {
  CollisionScene scene;
  scene.robots.push_back(slider(0.1));
  scene.obstacles.push_back({"block", trans(1.0, 0, 0), {Shape::box(Vec3(0.2, 1, 1))}, {}});
  const CollisionModel model(scene);
  CollisionWorkspace ws(model);
  CollisionRequest req;
  req.distance = true;
  CollisionResult res;
  for (double x : {-1.0, 0.0, 0.5, 0.75, 0.79, 0.81, 1.0}) {
    VecX q(1);
    q << x;
    checkCollision(model, ws, q, req, res);
    const double gap = 0.9 - x - 0.1;  // block face at x = 0.9
    EXPECT_EQ(res.in_collision, gap < 0.0) << x;
    EXPECT_NEAR(res.clearance, std::max(gap, 0.0), 1e-6) << x;
    ASSERT_GE(res.closest.a, 0);
    EXPECT_EQ(model.elementName(res.closest.a), "slider/link1");
    EXPECT_EQ(model.elementName(res.closest.b), "block");
    if (gap > 0.0) {
      EXPECT_NEAR(res.p_world_b.x(), 0.9, 1e-6);
    }
  }
  EXPECT_NEAR(model.leverArms()[0], 1.0, 0.0);  // prismatic
}

CollisionScene planar4Scene() {
  CollisionScene scene;
  const RobotModel arm = planar4();
  scene.robots.push_back({"arm", arm, rodGeometry(arm)});
  return scene;
}

TEST(CollisionWorld, FoldedPlanar4CollidesWithItself) {
  const CollisionModel model(planar4Scene());
  CollisionWorkspace ws(model);
  // Defaults: adjacent links only (the straight zero configuration touches nothing else).
  EXPECT_EQ(model.allowedPairNames().size(), 3u);
  VecX q(4);
  q << M_PI / 2, 0.3, -0.4, 0.5;
  EXPECT_TRUE(isCollisionFree(model, ws, q));
  q << 0.5, M_PI, M_PI, 0.0;  // link 2 folds back over link 1, link 3 back over link 2: 3 lies on 1
  CollisionRequest req;
  req.stop_at_first = false;
  CollisionResult res;
  EXPECT_TRUE(checkCollision(model, ws, q, req, res));
  // Link 3 lies on link 1; link 4 starts at the folded joint where links 1 and 2 end.
  ASSERT_EQ(res.pairs.size(), 3u);
  std::vector<std::string> names;
  for (const auto& p : res.pairs) names.push_back(model.elementName(p.a) + " " + model.elementName(p.b));
  EXPECT_EQ(names, (std::vector<std::string>{"arm/link1 arm/link3", "arm/link1 arm/link4", "arm/link2 arm/link4"}));
  req.stop_at_first = true;
  EXPECT_TRUE(checkCollision(model, ws, q, req, res));
  EXPECT_EQ(res.pairs.size(), 1u);
  req.self = false;
  EXPECT_FALSE(checkCollision(model, ws, q, req, res));
  // A named allowed pair silences it.
  CollisionScene allowed = planar4Scene();
  allowed.allowed_pairs.push_back({"arm/link1", "arm/link3"});
  allowed.allowed_pairs.push_back({"arm/link4", "arm"});  // an instance name stands for all its bodies
  const CollisionModel model2(allowed);
  CollisionWorkspace ws2(model2);
  EXPECT_TRUE(isCollisionFree(model2, ws2, q));
}

TEST(CollisionWorld, CascadeEqualsPlainFclAndSpheresAreConservative) {
  CollisionScene scene = planar4Scene();
  scene.obstacles.push_back({"table", trans(0, 0, -0.5), {Shape::fromMesh(loadMesh(std::string(COPLAN_SOURCE_DIR) + "/meshes/scenes/table.obj"))}, {}});
  scene.obstacles.push_back({"post", trans(1.5, 1.0, 0), {Shape::cylinder(0.1, 1.0)}, {}});
  scene.obstacles.push_back({"ball", trans(-1.0, 1.5, 0), {Shape::sphere(0.3)}, {}});
  scene.obstacles.push_back({"wall", makePose(rotationFromRpy(0, 0, 0.3), Vec3(0, 2.2, 0)), {Shape::box(Vec3(3, 0.1, 1))}, {}});
  const CollisionModel model(scene);
  CollisionWorkspace ws(model);
  std::mt19937 rng(7);
  int colliding = 0, free = 0;
  for (int i = 0; i < 400; ++i) {
    VecX q(4);
    for (int j = 0; j < 4; ++j) {
      const auto& L = model.robot(0).joints[j].limits;
      q[j] = std::uniform_real_distribution<double>(L.q_min, L.q_max)(rng);
    }
    CollisionRequest req;
    CollisionResult r_cascade, r_exact, r_broad, r_spheres;
    req.level = CheckLevel::Cascade;
    const bool c = checkCollision(model, ws, q, req, r_cascade);
    req.level = CheckLevel::Exact;
    const bool e = checkCollision(model, ws, q, req, r_exact);
    req.level = CheckLevel::Broadphase;
    const bool b = checkCollision(model, ws, q, req, r_broad);
    req.level = CheckLevel::Spheres;
    const bool s = checkCollision(model, ws, q, req, r_spheres);
    EXPECT_EQ(c, e) << q.transpose();
    EXPECT_EQ(c, b) << q.transpose();
    if (c) {
      EXPECT_TRUE(s) << "spheres missed a collision at " << q.transpose();
    }
    EXPECT_LE(r_cascade.exact_tests, r_exact.exact_tests);
    (c ? colliding : free)++;
  }
  EXPECT_GT(colliding, 40);
  EXPECT_GT(free, 40);
}

TEST(CollisionWorld, DistanceBranchAndBoundEqualsBruteForce) {
  CollisionScene scene = planar4Scene();
  scene.obstacles.push_back({"post", trans(1.5, 1.0, 0), {Shape::cylinder(0.1, 1.0)}, {}});
  scene.obstacles.push_back({"box", trans(-1.0, 1.5, 0), {Shape::box(Vec3(0.3, 0.2, 0.5))}, {}});
  const CollisionModel model(scene);
  CollisionWorkspace ws(model);
  std::mt19937 rng(8);
  for (int i = 0; i < 100; ++i) {
    VecX q(4);
    for (int j = 0; j < 4; ++j) q[j] = std::uniform_real_distribution<double>(0.0, 1.5)(rng);
    CollisionRequest req;
    req.distance = true;
    CollisionResult res;
    if (checkCollision(model, ws, q, req, res)) continue;
    double brute = std::numeric_limits<double>::infinity();
    updateCollisionPoses(model, ws, q);
    for (int a = 0; a < model.elementCount(); ++a)
      for (int b = a + 1; b < model.elementCount(); ++b) {
        if (model.isAllowed(a, b) || (model.elementName(a).find('/') == std::string::npos &&
                                      model.elementName(b).find('/') == std::string::npos))
          continue;
        // Every element here has a single primitive shape; rebuild it from the scene.
        auto shapeOf = [&](int e) -> std::pair<Shape, Pose> {
          const std::string& n = model.elementName(e);
          if (n == "post") return {Shape::cylinder(0.1, 1.0), trans(1.5, 1.0, 0)};
          if (n == "box") return {Shape::box(Vec3(0.3, 0.2, 0.5)), trans(-1.0, 1.5, 0)};
          const int j = n.back() - '0';
          return {rodGeometry(model.robot(0)).bodies[j].shapes[0], ws.elementPose(e)};
        };
        const auto [sa, Ta] = shapeOf(a);
        const auto [sb, Tb] = shapeOf(b);
        brute = std::min(brute, shapeDistance(sa, Ta, sb, Tb));
      }
    EXPECT_NEAR(res.clearance, brute, 1e-6);
  }
}

TEST(CollisionWorld, CarriedObjectCollidesWhenSweptIntoAWall) {
  const RobotModel arm = planar2();
  CollisionScene scene;
  scene.robots.push_back({"arm", arm, rodGeometry(arm)});
  CarriedObject ball;
  ball.name = "ball";
  ball.robot = "arm";
  ball.shapes.push_back(Shape::sphere(0.05));
  ball.T_object_grasp = trans(-0.05, 0, 0);  // SPEC §7 (4.7)
  scene.object = ball;
  // Arm reach: grasp point at 0.7 m, ball up to 0.8 m. A wall at y = 0.75, x in [-1, 1].
  scene.obstacles.push_back({"wall", trans(0, 0.78, 0), {Shape::box(Vec3(2.0, 0.04, 0.5))}, {}});
  const CollisionModel model(scene);
  CollisionWorkspace ws(model);
  VecX q0(2), q1(2);
  q0 << 0.3, 0.0;
  q1 << M_PI / 2, 0.0;  // arm straight up (y): ball centre at y = 0.75, wall face at 0.76
  EXPECT_TRUE(isCollisionFree(model, ws, q0));
  CollisionRequest req;
  CollisionResult res;
  ASSERT_TRUE(checkCollision(model, ws, q1, req, res));
  EXPECT_EQ(model.elementName(res.pairs[0].a), "wall");
  EXPECT_EQ(model.elementName(res.pairs[0].b), "ball");
  // Without the object the arm itself clears the wall.
  req.object = false;
  EXPECT_FALSE(checkCollision(model, ws, q1, req, res));
  // The sweep q0 -> q1 is rejected, and stops before the wall.
  MotionRequest mreq;
  mreq.max_displacement = 0.005;
  MotionResult mres;
  EXPECT_FALSE(checkMotion(model, ws, q0, q1, mreq, mres));
  EXPECT_GT(mres.last_valid, 0.5);
  EXPECT_LT(mres.last_valid, 1.0);
  // The object is counted in the lever arm of joint 1: 0.8 m plus the rod cover.
  EXPECT_GE(model.leverArms()[0], 0.8);
}

TEST(MotionCheck, ThinWallSkippedByFixedFractionIsCaughtByTheDisplacementBound) {
  const RobotModel arm = planar2();
  CollisionScene scene;
  scene.robots.push_back({"arm", arm, rodGeometry(arm)});
  // 4 mm wall along the ray at 0.7 rad from 0.3 m to 0.6 m from the base.
  const double a = 0.7;
  scene.obstacles.push_back(
      {"thin", makePose(rotationFromRpy(0, 0, a), Vec3(0.45 * std::cos(a), 0.45 * std::sin(a), 0)), {Shape::box(Vec3(0.3, 0.004, 0.2))}, {}});
  const CollisionModel model(scene);
  CollisionWorkspace ws(model);
  VecX qa(2), qb(2);
  qa << 0.2, 0.0;
  qb << 1.2, 0.0;
  MotionRequest req;
  MotionResult res;
  req.resolution = MotionResolution::FixedFraction;
  req.fraction = 0.05;  // 0.35 rad steps
  EXPECT_TRUE(checkMotion(model, ws, qa, qb, req, res)) << "the wall should have been skipped";
  EXPECT_EQ(res.states_checked, 4);
  req.resolution = MotionResolution::DisplacementBound;
  req.max_displacement = 0.004;
  EXPECT_FALSE(checkMotion(model, ws, qa, qb, req, res));
  EXPECT_NEAR(res.last_valid * 1.0 + 0.2, a, 0.06);
  req.resolution = MotionResolution::ConservativeAdvancement;
  EXPECT_FALSE(checkMotion(model, ws, qa, qb, req, res));
  EXPECT_NEAR(res.last_valid * 1.0 + 0.2, a, 0.06);
  req.resolution = MotionResolution::Certified;
  EXPECT_FALSE(checkMotion(model, ws, qa, qb, req, res));
  EXPECT_TRUE(res.collision.in_collision);
  EXPECT_LT(res.last_valid * 1.0 + 0.2, a);
  // A free segment passes all four.
  qb << 0.6, 0.0;
  for (auto r : {MotionResolution::FixedFraction, MotionResolution::DisplacementBound, MotionResolution::ConservativeAdvancement,
                 MotionResolution::Certified}) {
    req.resolution = r;
    EXPECT_TRUE(checkMotion(model, ws, qa, qb, req, res)) << toString(r);
  }
}

TEST(MotionCheck, DisplacementBoundHoldsForSampledPoints) {
  const CollisionModel model(planar4Scene());
  CollisionWorkspace ws(model);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.5);
  for (int i = 0; i < 200; ++i) {
    VecX qa(4), qb(4);
    for (int j = 0; j < 4; ++j) qa[j] = u(rng), qb[j] = u(rng);
    const double bound = model.displacementBound(qa, qb);
    // Largest arc length of any sphere-cover point, integrated over 200 sub-steps.
    std::vector<Vec3> prev, cur;
    std::vector<double> travelled;
    for (int k = 0; k <= 200; ++k) {
      updateCollisionPoses(model, ws, qa + (k / 200.0) * (qb - qa));
      cur.clear();
      for (int e = 0; e < model.elementCount(); ++e)
        for (const auto& s : model.elementSpheres(e))
          for (const Vec3& d : {Vec3::Zero().eval(), Vec3(s.radius, 0, 0), Vec3(0, s.radius, 0), Vec3(-s.radius, 0, 0)})
            cur.push_back(ws.elementPose(e) * (s.center + d));
      if (k > 0)
        for (std::size_t p = 0; p < cur.size(); ++p) travelled[p] += (cur[p] - prev[p]).norm();
      else
        travelled.assign(cur.size(), 0.0);
      prev = cur;
    }
    for (double t : travelled) EXPECT_LE(t, bound + 1e-9);
  }
}

TEST(CollisionWorld, SpherePathAllocatesNothing) {
  CollisionScene scene = planar4Scene();
  scene.obstacles.push_back({"far", trans(10, 10, 0), {Shape::sphere(0.5)}, {}});
  const CollisionModel model(scene);
  CollisionWorkspace ws(model);
  VecX q(4);
  q << M_PI / 2, 0.3, -0.4, 0.5;
  ASSERT_TRUE(isCollisionFree(model, ws, q));
  const long before = g_allocations.load();
  bool all_free = true;
  for (int i = 0; i < 1000; ++i) {
    q[3] = 0.5 + 1e-4 * i;
    all_free = isCollisionFree(model, ws, q) && all_free;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(all_free);
}

TEST(CollisionWorld, ThreadsWithOwnWorkspacesAgreeWithSerial) {
  CollisionScene scene = planar4Scene();
  scene.obstacles.push_back({"post", trans(1.5, 1.0, 0), {Shape::cylinder(0.1, 1.0)}, {}});
  const CollisionModel model(scene);
  std::mt19937 rng(10);
  std::vector<VecX> qs;
  for (int i = 0; i < 400; ++i) {
    VecX q(4);
    for (int j = 0; j < 4; ++j) q[j] = std::uniform_real_distribution<double>(0.0, M_PI)(rng);
    qs.push_back(q);
  }
  std::vector<char> serial(qs.size()), t1(qs.size()), t2(qs.size());
  CollisionWorkspace ws(model);
  for (std::size_t i = 0; i < qs.size(); ++i) serial[i] = isCollisionFree(model, ws, qs[i]);
  auto run = [&](std::vector<char>& out) {
    CollisionWorkspace w(model);
    for (std::size_t i = 0; i < qs.size(); ++i) out[i] = isCollisionFree(model, w, qs[i]);
  };
  std::thread a(run, std::ref(t1)), b(run, std::ref(t2));
  a.join();
  b.join();
  EXPECT_EQ(serial, t1);
  EXPECT_EQ(serial, t2);
  // A workspace belongs to its model; a wrong size of q is misuse too.
  const CollisionModel other(planar4Scene());
  EXPECT_THROW(isCollisionFree(other, ws, qs[0]), std::invalid_argument);
  EXPECT_THROW(isCollisionFree(model, ws, VecX::Zero(3)), std::invalid_argument);
}

TEST(CollisionWorld, BadScenesNameTheElement) {
  auto expectError = [](const CollisionScene& s, const std::string& fragment) {
    try {
      CollisionModel m(s, "scene.yaml");
      ADD_FAILURE() << "no error for " << fragment;
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("scene.yaml"), std::string::npos) << e.what();
    }
  };
  CollisionScene dup = planar4Scene();
  dup.robots.push_back(dup.robots[0]);
  expectError(dup, "duplicate robot instance 'arm'");
  CollisionScene dupobs = planar4Scene();
  dupobs.obstacles.push_back({"post", Pose::Identity(), {Shape::sphere(0.1)}, {}});
  dupobs.obstacles.push_back({"post", Pose::Identity(), {Shape::sphere(0.1)}, {}});
  expectError(dupobs, "duplicate name 'post'");
  CollisionScene nanpose = planar4Scene();
  Pose bad = Pose::Identity();
  bad.translation().x() = std::nan("");
  nanpose.obstacles.push_back({"post", bad, {Shape::sphere(0.1)}, {}});
  expectError(nanpose, "'post': pose is not finite");
  CollisionScene carrier = planar4Scene();
  carrier.object = CarriedObject{"bar", {Shape::sphere(0.1)}, {}, "nobody", Pose::Identity()};
  expectError(carrier, "unknown carrying robot 'nobody'");
  CollisionScene allowed = planar4Scene();
  allowed.allowed_pairs.push_back({"arm/link1", "arm/link9"});
  expectError(allowed, "unknown element 'arm/link9'");
  CollisionScene bodies = planar4Scene();
  bodies.robots[0].geometry.bodies.pop_back();
  expectError(bodies, "expected 5 bodies");
  CollisionScene badshape = planar4Scene();
  badshape.obstacles.push_back({"slab", Pose::Identity(), {Shape::box(Vec3(1, 0, 1))}, {}});
  expectError(badshape, "'slab'");
}

// Files on which the system's assimp aborts (a failed internal assert) or never returns, found
// by fuzzing: rejected by coplan's pre-checks with a message instead.
TEST(MeshLoading, FilesThatCrashOrHangAssimpAreRejected) {
  expectMeshError("body_mismatch.ply", "PLY header declares 4 element lines, the body has 5");
  expectMeshError("no_end_header.ply", "no end_header");
  expectMeshError("inf.dae", "not a finite number: '-.inf'");
}

}  // namespace
}  // namespace coplan
