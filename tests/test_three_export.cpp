// The scene geometry export for the viewer (three_export.hpp): one geometry per shape in
// three.js's JSON formats with the right dimensions and poses, shared meshes once, the
// elements in model order with their sphere covers, and names that cannot end the HTML
// <script> element that holds them.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <string>

#include "coplan/geometry/mesh.hpp"
#include "coplan/geometry/scene.hpp"
#include "coplan/geometry/three_export.hpp"

namespace coplan {
namespace {

using nlohmann::json;

std::string src(const std::string& rel) { return std::string(COPLAN_SOURCE_DIR) + "/" + rel; }

Eigen::Matrix4d matrixOf(const json& m) {
  Eigen::Matrix4d a;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) a(r, c) = m[static_cast<std::size_t>(4 * c + r)].get<double>();
  return a;
}

TEST(ThreeExport, PandaSceneElementsShapesAndCovers) {
  const Scene s = loadScene(src("scenes/panda_table_shelf.yaml"));
  const CollisionModel model(s.collision, s.source);
  const json j = json::parse(threeSceneJson(s.collision, model));
  ASSERT_EQ(j["elements"].size(), static_cast<std::size_t>(model.elementCount()));
  std::map<std::string, json> geometry;
  for (const json& g : j["geometries"]) geometry[g["uuid"].get<std::string>()] = g;
  int shapes = 0;
  for (int id = 0; id < model.elementCount(); ++id) {
    const json& e = j["elements"][static_cast<std::size_t>(id)];
    EXPECT_EQ(e["name"], model.elementName(id));
    EXPECT_EQ(e["spheres"].size(), model.elementSpheres(id).size());
    for (const json& sh : e["shapes"]) {
      ASSERT_TRUE(geometry.count(sh["geometry"].get<std::string>()));
      ++shapes;
    }
  }
  int expected = 0;
  for (const auto& r : s.collision.robots)
    for (const auto& b : r.geometry.bodies) expected += static_cast<int>(b.shapes.size());
  for (const auto& o : s.collision.obstacles) expected += static_cast<int>(o.shapes.size());
  expected += static_cast<int>(s.collision.object->shapes.size());
  EXPECT_EQ(shapes, expected);
  // A Panda body's mesh: its vertices and triangles, as three's BufferGeometry.
  const Shape& link1 = s.collision.robots[0].geometry.bodies[1].shapes[0];
  ASSERT_EQ(link1.type, ShapeType::Mesh);
  const json& e1 = j["elements"][static_cast<std::size_t>(model.findElement("panda/link1"))];
  const json& g1 = geometry[e1["shapes"][0]["geometry"].get<std::string>()];
  EXPECT_EQ(g1["type"], "BufferGeometry");
  EXPECT_EQ(g1["data"]["attributes"]["position"]["array"].size(), 3 * link1.mesh->vertices.size());
  EXPECT_EQ(g1["data"]["index"]["array"].size(), 3 * link1.mesh->triangles.size());
  EXPECT_NEAR(g1["data"]["attributes"]["position"]["array"][0].get<double>(), link1.mesh->vertices[0].x(), 1e-6);
  EXPECT_EQ(g1["data"]["index"]["array"][4].get<int>(), link1.mesh->triangles[1][1]);
}

TEST(ThreeExport, PrimitivesHaveThreesParametersAndAxes) {
  CollisionScene cs;
  Obstacle o;
  o.name = "o";
  o.shapes.push_back(Shape::box(Vec3(0.1, 0.2, 0.3)));
  const Pose T = makePose(Eigen::AngleAxisd(0.3, Vec3::UnitY()).toRotationMatrix(), Vec3(1, 2, 3));
  o.shapes.push_back(Shape::cylinder(0.05, 0.4, T));
  o.shapes.push_back(Shape::capsule(0.02, 0.5));
  o.shapes.push_back(Shape::sphere(0.07));
  auto mesh = std::make_shared<TriangleMesh>(makeBoxMesh(Vec3(0.1, 0.1, 0.1)));
  o.shapes.push_back(Shape::fromMesh(mesh));
  o.shapes.push_back(Shape::fromMesh(mesh, T));  // the same mesh: written once
  cs.obstacles.push_back(o);
  const CollisionModel model(cs, "test");
  const json j = json::parse(threeSceneJson(cs, model));
  ASSERT_EQ(j["geometries"].size(), 5u);
  const json& g = j["geometries"];
  EXPECT_EQ(g[0]["type"], "BoxGeometry");
  EXPECT_DOUBLE_EQ(g[0]["width"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(g[0]["depth"].get<double>(), 0.3);
  EXPECT_EQ(g[1]["type"], "CylinderGeometry");
  EXPECT_DOUBLE_EQ(g[1]["height"].get<double>(), 0.4);
  EXPECT_EQ(g[2]["type"], "CapsuleGeometry");
  EXPECT_DOUBLE_EQ(g[2]["length"].get<double>(), 0.5);
  EXPECT_EQ(g[3]["type"], "SphereGeometry");
  EXPECT_EQ(g[4]["type"], "BufferGeometry");
  const json& shapes = j["elements"][0]["shapes"];
  ASSERT_EQ(shapes.size(), 6u);
  EXPECT_EQ(shapes[4]["geometry"], shapes[5]["geometry"]);
  // three's cylinder runs along its y axis, coplan's along z: the matrix maps y onto T's z axis.
  const Eigen::Matrix4d M = matrixOf(shapes[1]["matrix"]);
  const Vec3 y_axis = M.col(1).head<3>(), origin = M.col(3).head<3>();
  EXPECT_LT((y_axis - T.linear().col(2)).norm(), 1e-6) << M;
  EXPECT_LT((origin - T.translation()).norm(), 1e-6) << M;
}

TEST(ThreeExport, HostileNamesStayInsideTheScriptElement) {
  CollisionScene cs;
  Obstacle o;
  o.name = "</script><script>alert('x')</script><!-- & \"q\" \\ \xe2\x80\xa8";
  o.shapes.push_back(Shape::sphere(0.1));
  cs.obstacles.push_back(o);
  const CollisionModel model(cs, "test");
  const std::string text = htmlSafeJson(threeSceneJson(cs, model));
  EXPECT_EQ(text.find('<'), std::string::npos);
  EXPECT_EQ(text.find('>'), std::string::npos);
  EXPECT_EQ(text.find('&'), std::string::npos);
  EXPECT_EQ(json::parse(text)["elements"][0]["name"], o.name);  // the same value, escaped
}

}  // namespace
}  // namespace coplan
