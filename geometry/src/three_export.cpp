// A collision scene's geometry as three.js JSON (three_export.hpp).

#include "coplan/geometry/three_export.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <map>

namespace coplan {

namespace {

using nlohmann::json;

double round6(double x) { return std::round(x * 1e6) / 1e6; }

json matrixJson(const Pose& T) {
  json m = json::array();
  const Eigen::Matrix4d& a = T.matrix();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m.push_back(round6(a(r, c)));
  return m;
}

// A rotation taking three.js's primitive axis (y) onto coplan's (z): +90 degrees about x.
Pose yToZ() {
  Pose R = Pose::Identity();
  R.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();
  return R;
}

struct Writer {
  json geometries = json::array();
  std::map<const TriangleMesh*, std::string> mesh_uuid;

  std::string add(json g) {
    const std::string uuid = "g" + std::to_string(geometries.size());
    g["uuid"] = uuid;
    geometries.push_back(std::move(g));
    return uuid;
  }

  // {"geometry": uuid, "matrix": [...]} for one shape.
  json shape(const Shape& s) {
    std::string uuid;
    Pose T = s.T_frame_shape;
    switch (s.type) {
      case ShapeType::Sphere:
        uuid = add({{"type", "SphereGeometry"}, {"radius", s.radius}, {"widthSegments", 32}, {"heightSegments", 16}});
        break;
      case ShapeType::Box:
        uuid = add({{"type", "BoxGeometry"}, {"width", s.size.x()}, {"height", s.size.y()}, {"depth", s.size.z()}});
        break;
      case ShapeType::Cylinder:
        uuid = add({{"type", "CylinderGeometry"}, {"radiusTop", s.radius}, {"radiusBottom", s.radius},
                    {"height", s.length}, {"radialSegments", 32}});
        T = T * yToZ();
        break;
      case ShapeType::Capsule:
        uuid = add({{"type", "CapsuleGeometry"}, {"radius", s.radius}, {"length", s.length}, {"capSegments", 8},
                    {"radialSegments", 24}});
        T = T * yToZ();
        break;
      case ShapeType::Mesh: {
        const auto it = mesh_uuid.find(s.mesh.get());
        if (it != mesh_uuid.end()) {
          uuid = it->second;
          break;
        }
        json pos = json::array(), idx = json::array();
        for (const Vec3& v : s.mesh->vertices)
          for (int a = 0; a < 3; ++a) pos.push_back(round6(v[a]));
        for (const Eigen::Vector3i& t : s.mesh->triangles)
          for (int a = 0; a < 3; ++a) idx.push_back(t[a]);
        json data = {{"attributes",
                      {{"position", {{"itemSize", 3}, {"type", "Float32Array"}, {"array", pos}, {"normalized", false}}}}},
                     {"index", {{"type", "Uint32Array"}, {"array", idx}}}};
        uuid = add({{"type", "BufferGeometry"}, {"data", data}});
        mesh_uuid[s.mesh.get()] = uuid;
        break;
      }
    }
    return {{"geometry", uuid}, {"matrix", matrixJson(T)}};
  }
};

json spheresJson(const std::vector<BoundingSphere>& spheres) {
  json a = json::array();
  for (const BoundingSphere& b : spheres)
    a.push_back({round6(b.center.x()), round6(b.center.y()), round6(b.center.z()), round6(b.radius)});
  return a;
}

}  // namespace

std::string threeSceneJson(const CollisionScene& scene, const CollisionModel& model) {
  Writer w;
  json elements = json::array();
  for (int id = 0; id < model.elementCount(); ++id)
    elements.push_back({{"name", model.elementName(id)}, {"kind", "obstacle"}, {"robot", -1}, {"body", -1},
                        {"shapes", json::array()}, {"spheres", spheresJson(model.elementSpheres(id))}});
  auto fill = [&](const std::string& name, const char* kind, int robot, int body, const std::vector<Shape>& shapes) {
    const int id = model.findElement(name);
    if (id < 0) return;
    json& e = elements[static_cast<std::size_t>(id)];
    e["kind"] = kind;
    e["robot"] = robot;
    e["body"] = body;
    for (const Shape& s : shapes) e["shapes"].push_back(w.shape(s));
  };
  for (std::size_t r = 0; r < scene.robots.size(); ++r) {
    const RobotInstance& ri = scene.robots[r];
    for (std::size_t j = 0; j < ri.geometry.bodies.size(); ++j) {
      const BodyGeometry& bg = ri.geometry.bodies[j];
      const std::string body = !bg.name.empty() ? bg.name : j == 0 ? std::string("base") : "link" + std::to_string(j);
      fill(ri.name + "/" + body, "body", static_cast<int>(r), static_cast<int>(j), bg.shapes);
    }
  }
  for (const Obstacle& o : scene.obstacles) fill(o.name, "obstacle", -1, -1, o.shapes);
  if (scene.object) {
    int robot = -1;
    for (std::size_t r = 0; r < scene.robots.size(); ++r)
      if (scene.robots[r].name == scene.object->robot) robot = static_cast<int>(r);
    fill(scene.object->name, "object", robot, -1, scene.object->shapes);
  }
  return json{{"geometries", w.geometries}, {"elements", elements}}.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string htmlSafeJson(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '<')
      out += "\\u003c";
    else if (c == '>')
      out += "\\u003e";
    else if (c == '&')
      out += "\\u0026";
    else
      out += c;
  }
  return out;
}

}  // namespace coplan
