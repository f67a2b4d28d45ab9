#include "coplan/geometry/collision.hpp"
#include "coplan/geometry/mesh.hpp"

#include <fcl/fcl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace coplan {

const char* toString(CheckLevel level) {
  switch (level) {
    case CheckLevel::Spheres: return "spheres";
    case CheckLevel::Cascade: return "cascade";
    case CheckLevel::Exact: return "exact";
    case CheckLevel::Broadphase: return "broadphase";
  }
  return "?";
}

const char* toString(MotionResolution r) {
  switch (r) {
    case MotionResolution::FixedFraction: return "fixed_fraction";
    case MotionResolution::DisplacementBound: return "displacement_bound";
    case MotionResolution::ConservativeAdvancement: return "conservative_advancement";
    case MotionResolution::Certified: return "certified";
  }
  return "?";
}

void CollisionResult::clear() {
  in_collision = false;
  pairs.clear();
  clearance = std::numeric_limits<double>::infinity();
  closest = {};
  p_world_a.setZero();
  p_world_b.setZero();
  sphere_tests = 0;
  exact_tests = 0;
}

RobotGeometry rodGeometry(const RobotModel& model, double diameter_ratio) {
  RobotGeometry g;
  const int n = model.dof();
  g.bodies.resize(static_cast<std::size_t>(n) + 1);
  g.bodies[0].name = "base";
  for (int j = 1; j <= n; ++j) {
    BodyGeometry& b = g.bodies[j];
    b.name = "link" + std::to_string(j);
    // O_(j+1) in R_j at q = 0 (independent of q_(j+1) for a revolute joint j+1), or the grasp point.
    const Vec3 end = j < n ? Vec3(model.joints[j].transform(0.0).translation()) : Vec3(model.T_flange_tool.translation());
    const double l = end.norm();
    if (l > 0.0) b.shapes.push_back(Shape::rod(Vec3::Zero(), end, diameter_ratio * l));
  }
  return g;
}

// ---------------------------------------------------------------------------------------------
namespace {

using GeometryPtr = std::shared_ptr<fcl::CollisionGeometryd>;

enum class ElementKind { Body, Obstacle, Object };
enum class PairClass { Self, Environment, RobotRobot, Object };

GeometryPtr makeGeometry(const Shape& s);

struct ShapeEntry {
  GeometryPtr geom;
  Pose T_element_shape;
  BoundingSphere bound;  ///< element frame
  ShapeType type = ShapeType::Mesh;
  Vec3 half = Vec3::Zero();  ///< box half extents
  double radius = 0.0, half_length = 0.0;  ///< sphere/capsule radius, capsule half length
  std::vector<double> px, py, pz;  ///< a mesh's distinct vertices (shape frame), for support()
  /// FCL convex polytope on a mesh's distinct vertices (its triangles as faces), used only to
  /// find separating directions with FCL's GJK (the bound itself comes from separatingGap);
  /// primitives: their own geometry.
  GeometryPtr hull;
  /// Convex up to kNearConvex (primitives; meshes whose every vertex lies within it of every
  /// triangle's plane on one side): the hull's distance is then within about that of the
  /// mesh's, so the exact BVH distance is not worth its cost for a mere refinement.
  bool near_convex = true;
  /// Obstacles only (fixed): world pose of the shape, its inverse and the world bound centre,
  /// computed once with the model by the same products the queries would make.
  Pose T_world_fixed = Pose::Identity(), T_fixed_world = Pose::Identity();
  Vec3 centre_world_fixed = Vec3::Zero();
};

// Concavity below which a mesh counts as convex for the choice of the exact level (a speed
// choice only: every bound used stays a lower bound). The Panda's hulls are within 1 mm.
constexpr double kNearConvex = 2e-3;

// Whether every distinct vertex (px, py, pz) lies within kNearConvex of one side of every
// triangle's plane (either winding). Stops at the first concave triangle; meshes beyond a work
// budget (large scanned meshes, rarely convex) count as concave without the test.
bool nearConvex(const ShapeEntry& e, const TriangleMesh& mesh) {
  const std::size_t n = e.px.size();
  if (n < 4 || static_cast<double>(n) * static_cast<double>(mesh.triangles.size()) > 2e7) return false;
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[t[0]];
    Vec3 nrm = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a);
    const double len = nrm.norm();
    if (!(len > 1e-12)) continue;
    nrm /= len;
    double lo = 0.0, hi = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = nrm.x() * (e.px[i] - a.x()) + nrm.y() * (e.py[i] - a.y()) + nrm.z() * (e.pz[i] - a.z());
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    if (std::min(hi, -lo) > kNearConvex) return false;
  }
  return true;
}

ShapeEntry makeShapeEntry(const Shape& s) {
  ShapeEntry e;
  e.geom = makeGeometry(s);
  e.T_element_shape = s.T_frame_shape;
  e.bound = enclosingSphere(s);
  e.type = s.type;
  e.half = 0.5 * s.size;
  e.radius = s.radius;
  e.half_length = 0.5 * s.length;
  e.hull = e.geom;
  if (s.type == ShapeType::Mesh && s.mesh) {
    std::vector<std::array<double, 3>> v;
    v.reserve(s.mesh->vertices.size());
    for (const Vec3& x : s.mesh->vertices) v.push_back({x.x(), x.y(), x.z()});
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    auto pts = std::make_shared<std::vector<fcl::Vector3d>>();
    for (const auto& x : v) {
      e.px.push_back(x[0]);
      e.py.push_back(x[1]);
      e.pz.push_back(x[2]);
      pts->emplace_back(x[0], x[1], x[2]);
    }
    // Faces on the distinct vertices (FCL's Convex walks vertex neighbours through them).
    auto index = [&](const Vec3& x) {
      const std::array<double, 3> k{x.x(), x.y(), x.z()};
      return static_cast<int>(std::lower_bound(v.begin(), v.end(), k) - v.begin());
    };
    auto faces = std::make_shared<std::vector<int>>();
    int n_faces = 0;
    for (const auto& t : s.mesh->triangles) {
      const int a = index(s.mesh->vertices[t[0]]), b = index(s.mesh->vertices[t[1]]), c = index(s.mesh->vertices[t[2]]);
      if (a == b || b == c || a == c) continue;
      faces->insert(faces->end(), {3, a, b, c});
      ++n_faces;
    }
    if (n_faces > 0 && pts->size() >= 4) {
      e.hull = std::make_shared<fcl::Convexd>(pts, n_faces, faces);
      e.hull->computeLocalAABB();
    }
    e.near_convex = e.hull != e.geom && nearConvex(e, *s.mesh);
  }
  return e;
}

// Support function of the solid shape at pose T (world): max over its points x of n . x, for a
// unit world direction n. Meshes: the maximum over their vertices, i.e. the support of their
// convex hull, which contains the mesh. Used by separatingGap().
double support(const ShapeEntry& e, const Pose& T, const Vec3& n) {
  const Vec3 m = T.linear().transpose() * n;
  const double c = n.dot(T.translation());
  switch (e.type) {
    case ShapeType::Box: return c + e.half.dot(m.cwiseAbs());
    case ShapeType::Sphere: return c + e.radius;
    case ShapeType::Capsule: return c + e.half_length * std::abs(m.z()) + e.radius;
    case ShapeType::Cylinder: return c + e.half_length * std::abs(m.z()) + e.radius * std::sqrt(m.x() * m.x() + m.y() * m.y());
    case ShapeType::Mesh: {
      // Vertices stored as three coordinate arrays: Eigen's vectorised reduction (2 or 4 lanes).
      const auto n_pts = static_cast<Eigen::Index>(e.px.size());
      if (n_pts == 0) return -std::numeric_limits<double>::infinity();
      const Eigen::Map<const Eigen::ArrayXd> x(e.px.data(), n_pts), y(e.py.data(), n_pts), z(e.pz.data(), n_pts);
      return c + (m.x() * x + m.y() * y + m.z() * z).maxCoeff();
    }
  }
  return std::numeric_limits<double>::infinity();
}

// Rounding allowance of a separating gap (m): support values are sums of a few products of
// numbers below ~10 m, exact to ~1e-14; this is far above that.
constexpr double kGapTolerance = 1e-9;

// Lower bound of the distance between shapes a and b from a separating direction n (world,
// unit, pointing from a to b): the projections onto n of the two solids are the intervals
// [-h_a(-n), h_a(n)] and [-h_b(-n), h_b(n)], and projection does not increase distances, so
// dist(a, b) >= -h_b(-n) - h_a(n). True for any unit n, however it was found (here: the
// nearest points of the last exact query of the pair, kept in a's frame); <= 0 proves nothing.
double separatingGap(const ShapeEntry& a, const Pose& Ta, const ShapeEntry& b, const Pose& Tb, const Vec3& n) {
  return -support(b, Tb, -n) - support(a, Ta, n) - kGapTolerance;
}

// False when the sphere (centre p in the shape's frame, radius r) certainly does not reach the
// primitive shape (analytic distance for boxes, spheres, capsules and cylinders; meshes: true).
bool sphereMayTouchLocal(const ShapeEntry& e, const Vec3& p, double r) {
  switch (e.type) {
    case ShapeType::Box: return (p.cwiseAbs() - e.half).cwiseMax(0.0).squaredNorm() <= r * r;
    case ShapeType::Sphere: return p.squaredNorm() <= (r + e.radius) * (r + e.radius);
    case ShapeType::Capsule: {
      const Vec3 axis_point(0.0, 0.0, std::clamp(p.z(), -e.half_length, e.half_length));
      return (p - axis_point).squaredNorm() <= (r + e.radius) * (r + e.radius);
    }
    case ShapeType::Cylinder: {
      const double dr = std::max(std::sqrt(p.x() * p.x() + p.y() * p.y()) - e.radius, 0.0);
      const double dz = std::max(std::abs(p.z()) - e.half_length, 0.0);
      return dr * dr + dz * dz <= r * r;
    }
    default: return true;
  }
}

// Euclidean distance from point p (in the shape's frame) to the solid primitive (0 inside):
// exact for boxes, spheres, capsules and cylinders. Not for meshes (callers use sphere covers).
double pointShapeDistanceLocal(const ShapeEntry& e, const Vec3& p) {
  switch (e.type) {
    case ShapeType::Box: return (p.cwiseAbs() - e.half).cwiseMax(0.0).norm();
    case ShapeType::Sphere: return std::max(p.norm() - e.radius, 0.0);
    case ShapeType::Capsule: {
      const Vec3 axis_point(0.0, 0.0, std::clamp(p.z(), -e.half_length, e.half_length));
      return std::max((p - axis_point).norm() - e.radius, 0.0);
    }
    case ShapeType::Cylinder: {
      const double dr = std::max(std::sqrt(p.x() * p.x() + p.y() * p.y()) - e.radius, 0.0);
      const double dz = std::max(std::abs(p.z()) - e.half_length, 0.0);
      return std::sqrt(dr * dr + dz * dz);
    }
    default: return 0.0;
  }
}

// The same for a point c in the world and the primitive at T_world_shape.
double pointShapeDistance(const ShapeEntry& e, const Pose& T_world_shape, const Vec3& c) {
  return pointShapeDistanceLocal(e, T_world_shape.linear().transpose() * (c - T_world_shape.translation()));
}

// Closest point (world) of the solid primitive at T_world_shape to the point c outside it;
// false when c is inside (or the shape is a mesh).
bool closestPointOnPrimitive(const ShapeEntry& e, const Pose& T_world_shape, const Vec3& c, Vec3& out) {
  const Vec3 p = T_world_shape.linear().transpose() * (c - T_world_shape.translation());
  Vec3 q;
  switch (e.type) {
    case ShapeType::Box: q = p.cwiseMax(-e.half).cwiseMin(e.half); break;
    case ShapeType::Sphere: {
      const double n = p.norm();
      if (!(n > e.radius)) return false;
      q = p * (e.radius / n);
      break;
    }
    case ShapeType::Capsule: {
      const Vec3 axis_point(0.0, 0.0, std::clamp(p.z(), -e.half_length, e.half_length));
      const Vec3 v = p - axis_point;
      const double n = v.norm();
      if (!(n > e.radius)) return false;
      q = axis_point + v * (e.radius / n);
      break;
    }
    case ShapeType::Cylinder: {
      const double rr = std::sqrt(p.x() * p.x() + p.y() * p.y());
      const double k = rr > e.radius ? e.radius / rr : 1.0;
      q = Vec3(p.x() * k, p.y() * k, std::clamp(p.z(), -e.half_length, e.half_length));
      break;
    }
    default: return false;
  }
  if (!((p - q).squaredNorm() > 1e-18)) return false;
  out = T_world_shape * q;
  return true;
}

// A mesh part a and a primitive b (either way round), world bound centres ca and cb: the
// separating gap (separatingGap) along the direction from the mesh part's bound centre to its
// closest point on the primitive (a wall's normal, for one). That direction is often the
// separating one, and far cheaper to find than with GJK. False when the pair is not a mesh and a
// primitive or the centre lies inside the primitive; else `gap` and the unit direction `n`
// (world, from a to b).
bool closestPointGap(const ShapeEntry& sa, const Pose& Ta, const Vec3& ca, const ShapeEntry& sb, const Pose& Tb,
                     const Vec3& cb, double& gap, Vec3& n) {
  if ((sa.type == ShapeType::Mesh) == (sb.type == ShapeType::Mesh)) return false;
  Vec3 from, to;
  if (sb.type != ShapeType::Mesh) {
    from = ca;
    if (!closestPointOnPrimitive(sb, Tb, from, to)) return false;
  } else {
    to = cb;
    if (!closestPointOnPrimitive(sa, Ta, to, from)) return false;
  }
  n = (to - from).normalized();
  gap = separatingGap(sa, Ta, sb, Tb, n);
  return true;
}

struct Element {
  std::string name;
  ElementKind kind = ElementKind::Obstacle;
  int robot = -1, body = -1;
  std::vector<ShapeEntry> shapes;  ///< the certified check's and cascade's shapes (meshes as parts)
  /// The shapes as given (a mesh whole, one BVH): CheckLevel::Exact and ::Broadphase query
  /// these, so they stay plain FCL on the user's geometry.
  std::vector<std::pair<GeometryPtr, Pose>> whole;
  int sphere_begin = 0, sphere_end = 0;  ///< range in Impl::spheres
  BoundingSphere bound;                  ///< element frame, encloses its spheres
  bool analytic = false;  ///< every shape a box, sphere, capsule or cylinder (exact sphere tests possible)
  Pose T_world_fixed = Pose::Identity();  ///< obstacles
  bool moving() const { return kind != ElementKind::Obstacle; }
};

// World pose of shape s of element E (TE = E's world pose), its inverse and the world centre of
// its bound: an obstacle's are fixed (ShapeEntry::T_world_fixed, bit for bit the same products).
inline Pose shapePose(const Element& E, const ShapeEntry& s, const Pose& TE) {
  return E.moving() ? Pose(TE * s.T_element_shape) : s.T_world_fixed;
}
inline Pose shapePoseInverse(const Element& E, const ShapeEntry& s, const Pose& TE) {
  return E.moving() ? Pose((TE * s.T_element_shape).inverse(Eigen::Isometry)) : s.T_fixed_world;
}
inline Vec3 shapeCentre(const Element& E, const ShapeEntry& s, const Pose& TE) {
  return E.moving() ? Vec3(TE * s.bound.center) : s.centre_world_fixed;
}

struct PairEntry {
  int a, b;
  PairClass cls;
  /// Two moving elements of one robot: only the joints between them move one relative to the
  /// other. rel_elem is the distal element, rel_from the 0-based index of the first joint
  /// between them (the proximal element's body index); -1 otherwise.
  int rel_elem = -1, rel_from = 0;
};

GeometryPtr makeGeometry(const Shape& s) {
  GeometryPtr g;
  switch (s.type) {
    case ShapeType::Sphere: g = std::make_shared<fcl::Sphered>(s.radius); break;
    case ShapeType::Box: g = std::make_shared<fcl::Boxd>(s.size.x(), s.size.y(), s.size.z()); break;
    case ShapeType::Cylinder: g = std::make_shared<fcl::Cylinderd>(s.radius, s.length); break;
    case ShapeType::Capsule: g = std::make_shared<fcl::Capsuled>(s.radius, s.length); break;
    case ShapeType::Mesh: {
      auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Vector3d> v(s.mesh->vertices.begin(), s.mesh->vertices.end());
      std::vector<fcl::Triangle> t;
      t.reserve(s.mesh->triangles.size());
      for (const auto& tri : s.mesh->triangles) t.emplace_back(tri[0], tri[1], tri[2]);
      bvh->beginModel(static_cast<int>(t.size()), static_cast<int>(v.size()));
      bvh->addSubModel(v, t);
      bvh->endModel();
      g = bvh;
      break;
    }
  }
  g->computeLocalAABB();
  return g;
}

}  // namespace

struct CollisionModel::Impl {
  std::vector<RobotInstance> robots;
  std::vector<Pose> T_base_world;  ///< per robot: the inverse of its model's T_world_base
  std::vector<char> base_at_origin;  ///< per robot: T_world_base is exactly the identity
  std::vector<int> offset;  ///< first stacked joint of each robot
  int dof = 0;
  std::vector<Element> elements;
  std::vector<BoundingSphere> spheres;  ///< element frames, grouped by element
  std::vector<std::vector<int>> body_element;  ///< [robot][body] -> element id or -1
  int object = -1, object_robot = -1;
  Pose T_tool_object = Pose::Identity();  ///< (object_T_grasp)^-1  [2.50]
  /// Allowed pairs, key min * 2^32 + max (sparse: a scene's thousands of obstacles would make
  /// a dense elementCount^2 table gigabytes).
  std::unordered_set<std::uint64_t> allowed;
  std::vector<PairEntry> pairs;  ///< checked pairs (not allowed, not static-static)
  /// Obstacle broadphase (CollisionScene::obstacle_broadphase_from): on when obstacle_ids is
  /// not empty. free_pairs: the pairs visited one by one (without the broadphase, every pair;
  /// with it, the pairs without an obstacle), the moving elements (broadphase only), and per
  /// moving element the pair index of each obstacle (by its position in obstacle_ids; -1 when
  /// allowed). Each workspace builds its own tree of the obstacles' bounding spheres.
  std::vector<int> obstacle_ids, free_pairs, moving_ids;
  std::vector<std::vector<int>> obstacle_pair;  ///< [moving index][obstacle position]
  VecX lever;
  /// Per-element lever arms (elementLeverArm): element e's row starts at lever_row[e] (-1 for
  /// obstacles and the base) and holds its robot's dof values, joint by joint.
  std::vector<int> lever_row;
  std::vector<double> elem_lever;
  double extent = 0.0;
  /// Separating directions: pair i's shape pairs (sa, sb) own the workspace slots
  /// sep[pair_sep[i] + ia * |B.shapes| + ib] (direction in sa's frame, zero until known).
  std::vector<int> pair_sep;
  int sep_count = 0;
  /// Per moving element: the start of its block of dof values in the workspace's per-state
  /// lever sums (CollisionWorkspace::Impl::a_suffix); -1 for obstacles and the base.
  std::vector<int> a_off;
  int a_count = 0;
  std::unordered_map<std::string, int> by_name;

  int count() const { return static_cast<int>(elements.size()); }
  static std::uint64_t pairKey(int a, int b) {
    if (a > b) std::swap(a, b);
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
  }
  bool isAllowed(int a, int b) const { return allowed.count(pairKey(a, b)) != 0; }
  void allow(int a, int b) {
    allowed.insert(pairKey(a, b));
  }
};

struct CollisionWorkspace::Impl {
  const CollisionModel::Impl* model = nullptr;  ///< the model this workspace was built for
  std::vector<KinematicsWorkspace> kin;
  std::vector<Pose> T_world_element;
  std::vector<Vec3> centres;        ///< world centres of Impl::spheres (see sphereCentres)
  std::vector<std::uint64_t> centre_stamp;  ///< per element: pose_stamp its centres were computed at
  std::uint64_t pose_stamp = 0;             ///< counts updatePoses calls (64 bits: never wraps)
  std::vector<Vec3> bound_centres;  ///< world centres of element bounds
  fcl::CollisionRequestd creq;
  fcl::CollisionResultd cres;
  fcl::DistanceRequestd dreq;
  fcl::DistanceResultd dres;
  std::vector<std::pair<double, int>> order;  ///< distance branch and bound: (lower bound, pair)
  VecX q_state;
  // Certified motion checks: per-element displacement bound of the segment, interval queue
  // (breadth first) and the certified pieces (for last_valid).
  VecX dq;
  std::vector<double> delta;
  std::vector<std::pair<double, int>> near_a, near_b;  ///< coverBound's scratch (reserved)
  std::vector<Vec3> shape_centres;  ///< certifiedPairBound's scratch (reserved)
  std::vector<Pose> shape_poses;    ///< certifiedPairBound's scratch (reserved)
  std::vector<Vec3> sep;  ///< separating directions (Impl::pair_sep), updated by exact queries
  // MotionRequest::chain: the anchor state's per-pair clearance above the kept distance, the
  // pair displacement bounds summed since, the path's current end.
  std::vector<double> anchor_slack, anchor_moved, chain_step;
  // With the obstacle broadphase (ModelImpl::obstacle_ids) the obstacle pairs' terms are kept
  // per moving element instead (ModelImpl::moving_ids order): an element-obstacle pair's
  // displacement bound is the element's, the same for all its obstacles, so one slack (the
  // minimum over its obstacles) decides for all of them.
  std::vector<double> env_slack, env_moved, env_step;
  VecX anchor_end;
  bool anchor_valid = false;
  double anchor_keep = 0.0;
  std::array<bool, 4> anchor_classes{};
  std::vector<double> a_suffix;  ///< per element, per state: sum_{i>=k} |dq_i| min(rho_ie(t), R_ie)
  std::vector<std::uint64_t> lever_stamp;  ///< per element: pose_stamp its a_suffix row was computed at
  std::vector<double> c_suffix;  ///< per lever row, per segment: sum_{i>=k} |dq_i| sigma_i / 2
  std::vector<double> suffix;  ///< per lever row: sum_{i>=k} |dq_i| R_ie (relative bounds of same-robot pairs)
  struct Interval {
    double lo, hi;
    bool closed;  ///< certified pieces: [lo, hi] (else (lo, hi))
  };
  std::vector<Interval> queue;
  std::vector<Interval> certified;
  // Per pair, within the current certified motion check: an open interval of the segment's
  // parameter (lo, hi) on which the pair is proven to keep the clearance (from the bound and
  // radius of an earlier state of the same check); valid while pair_stamp equals motion_stamp.
  std::vector<double> pair_lo, pair_hi;
  std::vector<std::uint64_t> pair_stamp;
  std::uint64_t motion_stamp = 0;
  int hint = 0;  ///< pair that limited the last certified state (checked first)
  int distance_hint = -1;  ///< closest pair of the last distance query (checked first)
  std::vector<std::pair<double, int>> part_order;  ///< exactDistance's shape pairs (reserved)
  // Obstacle broadphase (ModelImpl::obstacle_ids): the obstacles' bounding spheres in an FCL
  // tree, a query sphere, and the pairs to visit at the current state.
  fcl::DynamicAABBTreeCollisionManagerd obstacle_tree;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacle_balls;
  std::vector<int> obstacle_pos;  ///< user data of obstacle_balls: position in obstacle_ids
  std::shared_ptr<fcl::Sphered> query_ball;
  std::unique_ptr<fcl::CollisionObjectd> query;
  std::vector<int> near_obstacles, visit;
  CollisionResult scratch;
  // Broadphase reference: one FCL object per shape, all in one dynamic AABB tree.
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<int> object_element;
  std::vector<int> object_shape;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  bool manager_ready = false;
};

namespace {

using ModelImpl = CollisionModel::Impl;
using WsImpl = CollisionWorkspace::Impl;

void initWorkspace(const ModelImpl& m, WsImpl& w) {
  w.model = &m;
  for (const auto& r : m.robots) w.kin.emplace_back(r.model);
  w.T_world_element.assign(m.elements.size(), Pose::Identity());
  w.centres.assign(m.spheres.size(), Vec3::Zero());
  w.centre_stamp.assign(m.elements.size(), 0);
  w.pose_stamp = 0;
  w.bound_centres.assign(m.elements.size(), Vec3::Zero());
  w.creq.num_max_contacts = 1;
  if (!m.obstacle_ids.empty()) {
    w.obstacle_pos.resize(m.obstacle_ids.size());
    for (std::size_t i = 0; i < m.obstacle_ids.size(); ++i) {
      const Element& el = m.elements[m.obstacle_ids[i]];
      auto ball = std::make_shared<fcl::Sphered>(el.bound.radius);
      w.obstacle_balls.push_back(std::make_unique<fcl::CollisionObjectd>(ball));
      w.obstacle_balls.back()->setTranslation(el.T_world_fixed * el.bound.center);
      w.obstacle_balls.back()->computeAABB();
      w.obstacle_pos[i] = static_cast<int>(i);
      w.obstacle_balls.back()->setUserData(&w.obstacle_pos[i]);
      w.obstacle_tree.registerObject(w.obstacle_balls.back().get());
    }
    w.obstacle_tree.setup();
    w.query_ball = std::make_shared<fcl::Sphered>(1.0);
    w.query = std::make_unique<fcl::CollisionObjectd>(w.query_ball);
    w.near_obstacles.reserve(m.obstacle_ids.size());
    w.visit.reserve(m.pairs.size());
  }
  w.dreq.enable_nearest_points = true;
  w.order.reserve(m.pairs.size());
  std::size_t most_pairs = 0;
  for (const PairEntry& p : m.pairs)
    most_pairs = std::max(most_pairs, m.elements[p.a].shapes.size() * m.elements[p.b].shapes.size());
  w.part_order.reserve(most_pairs);
  w.q_state = VecX::Zero(m.dof);
  w.dq = VecX::Zero(m.dof);
  w.delta.assign(m.elements.size(), 0.0);
  w.suffix.assign(m.elem_lever.size(), 0.0);
  w.c_suffix.assign(m.elem_lever.size(), 0.0);
  w.a_suffix.assign(static_cast<std::size_t>(m.a_count), 0.0);
  w.lever_stamp.assign(m.elements.size(), 0);
  w.anchor_slack.assign(m.pairs.size(), 0.0);
  w.anchor_moved.assign(m.pairs.size(), 0.0);
  w.chain_step.assign(m.pairs.size(), 0.0);
  w.pair_lo.assign(m.pairs.size(), 0.0);
  w.pair_hi.assign(m.pairs.size(), 0.0);
  w.pair_stamp.assign(m.pairs.size(), 0);
  w.env_slack.assign(m.moving_ids.size(), 0.0);
  w.env_moved.assign(m.moving_ids.size(), 0.0);
  w.env_step.assign(m.moving_ids.size(), 0.0);
  w.anchor_end = VecX::Zero(m.dof);
  w.sep.assign(static_cast<std::size_t>(m.sep_count), Vec3::Zero());
  std::size_t most = 0;
  for (const Element& e : m.elements) most = std::max(most, static_cast<std::size_t>(e.sphere_end - e.sphere_begin));
  w.near_a.reserve(most);
  w.near_b.reserve(most);
  std::size_t most_shapes = 0;
  for (const Element& e : m.elements) most_shapes = std::max(most_shapes, e.shapes.size());
  w.shape_centres.resize(most_shapes);
  w.shape_poses.resize(most_shapes);
  w.queue.reserve(256);
  w.certified.reserve(256);
  w.scratch.pairs.reserve(16);
  w.cres.clear();
  for (int e = 0; e < m.count(); ++e) {
    const Element& el = m.elements[e];
    if (el.kind == ElementKind::Obstacle) {
      w.T_world_element[e] = el.T_world_fixed;
      for (int s = el.sphere_begin; s < el.sphere_end; ++s) w.centres[s] = el.T_world_fixed * m.spheres[s].center;
      w.bound_centres[e] = el.T_world_fixed * el.bound.center;
    }
    for (std::size_t s = 0; s < el.whole.size(); ++s) {
      w.objects.push_back(std::make_unique<fcl::CollisionObjectd>(el.whole[s].first));
      w.object_element.push_back(e);
      w.object_shape.push_back(static_cast<int>(s));
    }
  }
  for (std::size_t i = 0; i < w.objects.size(); ++i) w.objects[i]->setUserData(&w.object_element[i]);
}

void updatePoses(const ModelImpl& m, WsImpl& w, const Eigen::Ref<const VecX>& q) {
  if (w.model != &m) throw std::invalid_argument("collision query: workspace built for another CollisionModel");
  if (q.size() != m.dof)
    throw std::invalid_argument("collision query: expected " + std::to_string(m.dof) + " stacked joint values, got " +
                                std::to_string(q.size()));
  for (std::size_t r = 0; r < m.robots.size(); ++r) {
    const RobotModel& rm = m.robots[r].model;
    forwardKinematics(rm, w.kin[r], q.segment(m.offset[r], rm.dof()));
  }
  for (int e = 0; e < m.count(); ++e) {
    const Element& el = m.elements[e];
    if (el.kind == ElementKind::Obstacle) continue;  // fixed, set in initWorkspace
    Pose& T = w.T_world_element[e];
    if (el.kind == ElementKind::Body) {
      const Pose& T_base_body = w.kin[el.robot].T_base_frame[el.body];
      // The identity product is exact, so skipping it changes no bit.
      if (m.base_at_origin[static_cast<std::size_t>(el.robot)])
        T = T_base_body;
      else
        T = m.robots[el.robot].model.T_world_base * T_base_body;
    } else if (el.kind == ElementKind::Object) {
      const KinematicsWorkspace& k = w.kin[m.object_robot];
      T = m.robots[m.object_robot].model.T_world_base * k.T_base_frame[k.toolFrame()] * m.T_tool_object;
    }
    w.bound_centres[e] = T * el.bound.center;
  }
  ++w.pose_stamp;  // sphere centres of moving elements: computed when first needed
}

// World centres of element e's spheres at the current poses, computed on first use after each
// updatePoses (most pairs are settled by the element bounds, and their spheres never needed).
// Obstacles' centres are fixed (initWorkspace).
inline void sphereCentres(const ModelImpl& m, WsImpl& w, int e) {
  const Element& el = m.elements[e];
  if (el.kind == ElementKind::Obstacle || w.centre_stamp[e] == w.pose_stamp) return;
  w.centre_stamp[e] = w.pose_stamp;
  const Pose& T = w.T_world_element[e];
  for (int s = el.sphere_begin; s < el.sphere_end; ++s) w.centres[s] = T * m.spheres[s].center;
}

// Lower bound of the distance between elements a and b from their bounding spheres (m; < 0 when
// they overlap): the first test of every pair query.
inline double elementBoundGap(const ModelImpl& m, const WsImpl& w, int a, int b) {
  return (w.bound_centres[a] - w.bound_centres[b]).norm() - m.elements[a].bound.radius - m.elements[b].bound.radius;
}

bool classRequested(PairClass c, const CollisionRequest& r) {
  switch (c) {
    case PairClass::Self: return r.self;
    case PairClass::Environment: return r.environment;
    case PairClass::RobotRobot: return r.robot_robot;
    case PairClass::Object: return r.object;
  }
  return false;
}

// Lower bound of the distance between the sphere covers of elements a and b (m; may be < 0),
// in two levels: each sphere against the other element's bounding sphere, then sphere against
// sphere only for the spheres of both elements that are within `near` of the other's bound.
// Sound for any `near`: a pair (i, j) skipped has i (or j) farther than its bound value from
// the whole other cover. Stops as soon as the bound is <= `stop`.
double coverBound(const ModelImpl& m, WsImpl& w, int a, int b, double near, double stop, int& tests) {
  const Element& A = m.elements[a];
  const Element& B = m.elements[b];
  const Vec3& ca = w.bound_centres[a];
  const Vec3& cb = w.bound_centres[b];
  sphereCentres(m, w, a);
  double lb = std::numeric_limits<double>::infinity();
  // E's spheres against the other element's bounding sphere (centre c, radius r): the far ones
  // bound the distance, the near ones are listed.
  auto split = [&](const Element& E, const Vec3& c, double r, std::vector<std::pair<double, int>>& list) {
    list.clear();
    for (int i = E.sphere_begin; i < E.sphere_end; ++i) {
      const double d = (w.centres[i] - c).norm() - m.spheres[i].radius - r;
      if (d > near)
        lb = std::min(lb, d);
      else
        list.emplace_back(d, i);
    }
    tests += E.sphere_end - E.sphere_begin;
  };
  split(A, cb, B.bound.radius, w.near_a);
  if (w.near_a.empty()) return lb;
  sphereCentres(m, w, b);
  split(B, ca, A.bound.radius, w.near_b);
  // A sphere's term against the other's bound is below all its pair terms: not below the
  // minimum so far, its pairs cannot lower it (the minimum is the same as with all of them).
  for (const auto& [da, i] : w.near_a) {
    if (da >= lb) continue;
    const Vec3& ci = w.centres[i];
    const double ri = m.spheres[i].radius;
    for (const auto& [db, j] : w.near_b) {
      if (db >= lb) continue;
      lb = std::min(lb, (ci - w.centres[j]).norm() - ri - m.spheres[j].radius);
      ++tests;
    }
    if (lb <= stop) return lb;
  }
  return lb;
}

// True when some sphere of A and some sphere of B are closer than margin.
bool spheresOverlap(const ModelImpl& m, WsImpl& w, const PairEntry& p, double margin, int& tests) {
  const Element& A = m.elements[p.a];
  const Element& B = m.elements[p.b];
  ++tests;
  const double rb = A.bound.radius + B.bound.radius + margin;
  if ((w.bound_centres[p.a] - w.bound_centres[p.b]).squaredNorm() > rb * rb) return false;
  return !(coverBound(m, w, p.a, p.b, margin, margin, tests) > margin);
}

// True when some sphere of element E (world centres in w) may reach shape `s` at T_world_shape.
// E's spheres are taken in E's frame and moved into the shape's frame by one transform (no world
// centres needed).
bool spheresMayTouchShape(const ModelImpl& m, const Pose& T_world_E, const Element& E, const ShapeEntry& s,
                          const Pose& T_world_shape, double margin) {
  if (s.type == ShapeType::Mesh) return true;
  const Pose T_shape_E = T_world_shape.inverse(Eigen::Isometry) * T_world_E;
  for (int i = E.sphere_begin; i < E.sphere_end; ++i) {
    if (sphereMayTouchLocal(s, T_shape_E * m.spheres[i].center, m.spheres[i].radius + margin)) return true;
  }
  return false;
}

// Cascade's cheap stage: element bounds, then, when one element has only analytic primitive
// shapes, the other's spheres against those shapes exactly (tighter and cheaper than its sphere
// cover); otherwise sphere cover against sphere cover. Conservative: false means no contact.
bool cascadeOverlap(const ModelImpl& m, WsImpl& w, const PairEntry& p, double margin, int& tests) {
  const Element* A = &m.elements[p.a];
  const Element* B = &m.elements[p.b];
  int b_id = p.b;
  if (!B->analytic && A->analytic) {
    std::swap(A, B);
    b_id = p.a;
  }
  if (!B->analytic) return spheresOverlap(m, w, p, margin, tests);
  ++tests;
  const int a_id = b_id == p.b ? p.a : p.b;
  const double rb = A->bound.radius + B->bound.radius + margin;
  if ((w.bound_centres[a_id] - w.bound_centres[b_id]).squaredNorm() > rb * rb) return false;
  const Pose& TB = w.T_world_element[b_id];
  const Pose& TA = w.T_world_element[a_id];
  for (const ShapeEntry& sb : B->shapes) {
    const Pose T_b_world = shapePoseInverse(*B, sb, TB);
    // A's bounding sphere against the primitive itself (far tighter than the primitive's
    // circumsphere for walls and boards): one test for all of A's spheres.
    if (!sphereMayTouchLocal(sb, T_b_world * w.bound_centres[a_id], A->bound.radius + margin)) continue;
    // A's spheres in sb's frame: one transform per shape instead of world centres.
    const Pose T_b_A = T_b_world * TA;
    for (int i = A->sphere_begin; i < A->sphere_end; ++i) {
      ++tests;
      if (sphereMayTouchLocal(sb, T_b_A * m.spheres[i].center, m.spheres[i].radius + margin)) return true;
    }
  }
  return false;
}

// The cascade's exact stage: FCL on the shape pairs (near-convex parts) not excluded by bounds: a
// pair of shapes is skipped when their bounding spheres are apart, or when no sphere of one element's cover reaches the
// other's primitive shape (analytic sphere-box/sphere/capsule distances): the covers contain
// the shapes, so the answer stays exact.
// `dirs` (may be null): the pair's separating directions (Impl::pair_sep); a shape pair whose
// separating gap along its direction exceeds the margin is apart (separatingGap).
// FCL's test of two placed geometries: contact, or (margin > 0) closer than the margin.
bool geometriesHit(WsImpl& w, const fcl::CollisionGeometryd* a, const Pose& Ta, const fcl::CollisionGeometryd* b,
                   const Pose& Tb, double margin) {
  w.cres.clear();
  if (fcl::collide(a, Ta, b, Tb, w.creq, w.cres) > 0) return true;
  if (!(margin > 0.0)) return false;
  w.dres.clear();
  fcl::distance(a, Ta, b, Tb, w.dreq, w.dres);
  return w.dres.min_distance < margin;
}

bool exactCollide(const ModelImpl& m, WsImpl& w, const PairEntry& p, double margin, int& tests,
                  Vec3* dirs = nullptr) {
  const Element& A = m.elements[p.a];
  const Element& B = m.elements[p.b];
  const Pose& TA = w.T_world_element[p.a];
  const Pose& TB = w.T_world_element[p.b];
  const std::size_t nb = B.shapes.size();
  for (std::size_t ia = 0; ia < A.shapes.size(); ++ia) {
    const ShapeEntry& sa = A.shapes[ia];
    const Vec3 ca = shapeCentre(A, sa, TA);
    const Pose Ta = shapePose(A, sa, TA);
    if (!spheresMayTouchShape(m, TB, B, sa, Ta, margin)) continue;
    for (std::size_t ib = 0; ib < nb; ++ib) {
      const ShapeEntry& sb = B.shapes[ib];
      const double r = sa.bound.radius + sb.bound.radius + margin;
      const Vec3 cb = shapeCentre(B, sb, TB);
      if ((ca - cb).squaredNorm() > r * r) continue;
      const Pose Tb = shapePose(B, sb, TB);
      if (!spheresMayTouchShape(m, TA, A, sb, Tb, margin)) continue;
      if (dirs && dirs[ia * nb + ib].squaredNorm() > 0.0 &&
          separatingGap(sa, Ta, sb, Tb, Ta.linear() * dirs[ia * nb + ib]) > margin)
        continue;
      // A mesh and a primitive: the closest-point direction often separates them (then it is
      // kept for the pair's next query).
      double gap;
      Vec3 n;
      if (dirs && closestPointGap(sa, Ta, ca, sb, Tb, cb, gap, n) && gap > margin) {
        dirs[ia * nb + ib] = Ta.linear().transpose() * n;
        continue;
      }
      ++tests;
      if (geometriesHit(w, sa.geom.get(), Ta, sb.geom.get(), Tb, margin)) return true;
    }
  }
  return false;
}

// CheckLevel::Exact: FCL on every pair of the elements' shapes as given (whole meshes), with no
// bound in front: the plain reference the other levels are checked against.
bool wholeCollide(const ModelImpl& m, WsImpl& w, const PairEntry& p, double margin, int& tests) {
  const Element& A = m.elements[p.a];
  const Element& B = m.elements[p.b];
  for (const auto& [ga, Pa] : A.whole) {
    const Pose Ta = w.T_world_element[p.a] * Pa;
    for (const auto& [gb, Pb] : B.whole) {
      const Pose Tb = w.T_world_element[p.b] * Pb;
      ++tests;
      if (geometriesHit(w, ga.get(), Ta, gb.get(), Tb, margin)) return true;
    }
  }
  return false;
}

// Exact distance between two non-colliding elements, skipping shape pairs whose bounds are
// farther apart than `best`. Updates best and the closest pair and points.
void exactDistance(const ModelImpl& m, WsImpl& w, int pair, double& best, CollisionResult& res) {
  const PairEntry& p = m.pairs[pair];
  const Element& A = m.elements[p.a];
  const Element& B = m.elements[p.b];
  const Pose& TA = w.T_world_element[p.a];
  const Pose& TB = w.T_world_element[p.b];
  Vec3* dirs = w.sep.data() + m.pair_sep[static_cast<std::size_t>(pair)];
  const std::size_t nb = B.shapes.size();
  // Cheap lower bounds of every shape pair first (bounding spheres, the separating gap along the
  // pair's last direction); then, in increasing order of those, the convex hulls' gap (GJK on
  // the hulls, which contain the shapes) and the meshes' BVH distance, until a bound reaches the
  // best distance so far.
  w.part_order.clear();
  for (std::size_t ia = 0; ia < A.shapes.size(); ++ia) {
    const ShapeEntry& sa = A.shapes[ia];
    const Vec3 ca = shapeCentre(A, sa, TA);
    for (std::size_t ib = 0; ib < nb; ++ib) {
      const ShapeEntry& sb = B.shapes[ib];
      double lb = (ca - shapeCentre(B, sb, TB)).norm() - sa.bound.radius - sb.bound.radius;
      if (lb >= best) continue;
      const Vec3& dir = dirs[ia * nb + ib];
      if (dir.squaredNorm() > 0.0) {
        const Pose Ta = shapePose(A, sa, TA);
        lb = std::max(lb, separatingGap(sa, Ta, sb, shapePose(B, sb, TB), Ta.linear() * dir));
        if (lb >= best) continue;
      }
      w.part_order.emplace_back(lb, static_cast<int>(ia * nb + ib));
    }
  }
  // A min-heap (linear to build; most queries pop only a few).
  const auto later = [](const std::pair<double, int>& x, const std::pair<double, int>& y) { return x > y; };
  std::make_heap(w.part_order.begin(), w.part_order.end(), later);
  while (!w.part_order.empty()) {
    std::pop_heap(w.part_order.begin(), w.part_order.end(), later);
    const auto [lb, k] = w.part_order.back();
    w.part_order.pop_back();
    if (lb >= best) break;
    const std::size_t ia = static_cast<std::size_t>(k) / nb, ib = static_cast<std::size_t>(k) % nb;
    const ShapeEntry& sa = A.shapes[ia];
    const ShapeEntry& sb = B.shapes[ib];
    const Pose Ta = shapePose(A, sa, TA);
    const Pose Tb = shapePose(B, sb, TB);
    if (sa.hull != sa.geom || sb.hull != sb.geom) {
      w.dres.clear();
      fcl::distance(sa.hull.get(), Ta, sb.hull.get(), Tb, w.dreq, w.dres);
      if (w.dres.min_distance > 0.0) {
        const Vec3 v = w.dres.nearest_points[1] - w.dres.nearest_points[0];
        if (v.allFinite() && v.norm() > 1e-9) {
          const Vec3 n = v.normalized();
          const double gap = separatingGap(sa, Ta, sb, Tb, n);
          if (gap > 0.0) dirs[k] = Ta.linear().transpose() * n;
          if (gap >= best) continue;
        }
      }
    }
    ++res.exact_tests;
    w.dres.clear();
    fcl::distance(sa.geom.get(), Ta, sb.geom.get(), Tb, w.dreq, w.dres);
    const double d = std::max(w.dres.min_distance, 0.0);
    if (d < best) {
      best = d;
      res.closest = {p.a, p.b};
      res.p_world_a = w.dres.nearest_points[0];
      res.p_world_b = w.dres.nearest_points[1];
    }
  }
}

PairClass classOf(const ModelImpl& m, int a, int b) {
  const Element& A = m.elements[a];
  const Element& B = m.elements[b];
  if (A.kind == ElementKind::Object || B.kind == ElementKind::Object) return PairClass::Object;
  if (A.kind == ElementKind::Body && B.kind == ElementKind::Body)
    return A.robot == B.robot ? PairClass::Self : PairClass::RobotRobot;
  return PairClass::Environment;
}

struct BroadphaseData {
  const ModelImpl* m;
  WsImpl* w;
  const CollisionRequest* req;
  CollisionResult* res;
};

bool broadphaseCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto& d = *static_cast<BroadphaseData*>(data);
  const int a = *static_cast<const int*>(o1->getUserData());
  const int b = *static_cast<const int*>(o2->getUserData());
  if (a == b || d.m->isAllowed(a, b)) return false;
  if (!d.m->elements[a].moving() && !d.m->elements[b].moving()) return false;
  if (!classRequested(classOf(*d.m, a, b), *d.req)) return false;
  ++d.res->exact_tests;
  d.w->cres.clear();
  if (fcl::collide(o1, o2, d.w->creq, d.w->cres) == 0) return false;
  if (!d.res->in_collision || !d.req->stop_at_first) d.res->pairs.push_back({std::min(a, b), std::max(a, b)});
  d.res->in_collision = true;
  return d.req->stop_at_first;
}

void broadphaseCollide(const ModelImpl& m, WsImpl& w, const CollisionRequest& req, CollisionResult& res) {
  for (std::size_t i = 0; i < w.objects.size(); ++i) {
    const int e = w.object_element[i];
    if (w.manager_ready && !m.elements[e].moving()) continue;
    w.objects[i]->setTransform(w.T_world_element[e] * m.elements[e].whole[static_cast<std::size_t>(w.object_shape[i])].second);
    w.objects[i]->computeAABB();
  }
  if (!w.manager_ready) {
    for (auto& o : w.objects) w.manager.registerObject(o.get());
    w.manager.setup();
    w.manager_ready = true;
  } else {
    w.manager.update();
  }
  BroadphaseData data{&m, &w, &req, &res};
  w.manager.collide(&data, broadphaseCallback);
}

void nearPairs(const ModelImpl& m, WsImpl& w, double h, double keep);
void nearObstacles(const ModelImpl& m, WsImpl& w, std::size_t k, double reach);

bool checkImpl(const ModelImpl& m, WsImpl& w, const Eigen::Ref<const VecX>& q, const CollisionRequest& req,
               CollisionResult& res) {
  res.clear();
  updatePoses(m, w, q);
  if (req.object_pose && m.object >= 0) {  // CollisionRequest::object_pose: the object placed by the caller
    w.T_world_element[m.object] = *req.object_pose;
    w.bound_centres[m.object] = *req.object_pose * m.elements[m.object].bound.center;
  }
  if (req.level == CheckLevel::Broadphase) {
    broadphaseCollide(m, w, req, res);
    if (res.in_collision) res.closest = res.pairs.front();
    return res.in_collision;
  }
  const bool spheres = req.level != CheckLevel::Exact;
  const bool stop = req.stop_at_first;
  // Many obstacles: only those whose bounding spheres come within the margin of a moving
  // element's bound can pass the first test of the sphere levels (the same answers).
  const bool broad = spheres && !m.obstacle_ids.empty();
  if (broad) nearPairs(m, w, 0.0, std::max(0.0, req.margin));
  const std::size_t n_visit = broad ? w.visit.size() : m.pairs.size();
  for (std::size_t iv = 0; iv < n_visit; ++iv) {
    const std::size_t pi = broad ? static_cast<std::size_t>(w.visit[iv]) : iv;
    const PairEntry& p = m.pairs[pi];
    if (!classRequested(p.cls, req)) continue;
    bool hit;
    if (spheres) {
      if (req.level == CheckLevel::Cascade) {
        hit = cascadeOverlap(m, w, p, req.margin, res.sphere_tests) &&
              exactCollide(m, w, p, req.margin, res.exact_tests, w.sep.data() + m.pair_sep[pi]);
      } else {
        hit = spheresOverlap(m, w, p, req.margin, res.sphere_tests);
      }
    } else {
      hit = wholeCollide(m, w, p, req.margin, res.exact_tests);
    }
    if (!hit) continue;
    res.in_collision = true;
    res.pairs.push_back({p.a, p.b});
    if (stop) break;
  }
  if (res.in_collision) {
    res.closest = res.pairs.front();
    if (req.distance) res.clearance = 0.0;
    return true;
  }
  if (req.distance && req.level != CheckLevel::Spheres) {
    // Branch and bound: pairs in the order of their element bounds' distance; the pair that was
    // closest in the last query goes first (its exact distance is usually near the answer, so
    // the others are cut early). A pair is refined to its sphere covers' bound, limited to the
    // spheres within the best distance so far (coverBound: sound for any such limit), and to
    // the exact distance only when that bound is below the best.
    const auto later = [](const std::pair<double, int>& x, const std::pair<double, int>& y) { return x > y; };
    auto push = [&](int i) {
      const PairEntry& p = m.pairs[static_cast<std::size_t>(i)];
      if (!classRequested(p.cls, req)) return;
      ++res.sphere_tests;
      const double lb = elementBoundGap(m, w, p.a, p.b);
      w.order.emplace_back(i == w.distance_hint ? -std::numeric_limits<double>::infinity() : lb, i);
    };
    double best = std::numeric_limits<double>::infinity();
    int closest = -1;
    // The queued pairs as a min-heap (linear to build), popped until the bound reaches best.
    auto run = [&]() {
      std::make_heap(w.order.begin(), w.order.end(), later);
      while (!w.order.empty()) {
        std::pop_heap(w.order.begin(), w.order.end(), later);
        const auto [lb, i] = w.order.back();
        w.order.pop_back();
        if (lb >= best) break;
        const PairEntry& p = m.pairs[static_cast<std::size_t>(i)];
        if (std::isfinite(best) &&
            coverBound(m, w, p.a, p.b, best, -std::numeric_limits<double>::infinity(), res.sphere_tests) >= best)
          continue;
        const double before = best;
        exactDistance(m, w, i, best, res);
        if (best < before) closest = i;
      }
      w.order.clear();
    };
    // The pairs visited one by one (every pair without the obstacle broadphase). With it
    // (ModelImpl::obstacle_ids) the last closest pair joins them, and then only the obstacles
    // whose bounding spheres come within r_e + best of a moving element's bounding sphere's
    // centre can hold a closer pair (any other pair's element-bound distance exceeds best).
    w.order.clear();
    for (const int i : m.free_pairs) push(i);
    const int hint = w.distance_hint;
    const bool hint_obstacle = !m.obstacle_ids.empty() && hint >= 0 && hint < static_cast<int>(m.pairs.size()) &&
                               !(m.elements[m.pairs[static_cast<std::size_t>(hint)].a].moving() &&
                                 m.elements[m.pairs[static_cast<std::size_t>(hint)].b].moving());
    if (hint_obstacle) push(hint);
    run();
    for (std::size_t k = 0; k < m.moving_ids.size(); ++k) {  // empty without the broadphase
      if (std::isfinite(best)) {
        nearObstacles(m, w, k, m.elements[m.moving_ids[k]].bound.radius + best);
        for (const int pos : w.near_obstacles)
          if (const int pi = m.obstacle_pair[k][static_cast<std::size_t>(pos)]; pi >= 0 && pi != hint) push(pi);
      } else {
        for (const int pi : m.obstacle_pair[k])
          if (pi >= 0 && pi != hint) push(pi);
      }
    }
    run();
    if (closest >= 0) w.distance_hint = closest;
    res.clearance = best;
  }
  return false;
}

// ---- certified motion checks (docs/collision.md, "Certified") --------------------------------

// Per-element lever arms R_kj. For body j of a robot and its joint k <= j (frames of the
// modified-DH chain, O_i the origin of R_i, z_i joint i's axis), any point p of body j's sphere
// cover satisfies, in every configuration,
//   dist(p, axis_k) <= |p - O_k| <= sum_{i=k}^{j-1} |O_i O_(i+1)|_max + max_s (|c_s| + rho_s)
// (triangle inequality along the chain; |O_i O_(i+1)| is constant for a revolute joint i+1 and
// taken at the worse end of a prismatic one's range), and for k = j exactly
//   dist(p, axis_j) <= max_s (sqrt(c_x^2 + c_y^2) + rho_s)  (c in R_j, axis_j = z_j).
// A prismatic joint moves every point of the bodies after it by |dq_k|. The carried object's
// spheres (in R_n) count for the last body n. The base and obstacles do not move.
void computeElementLevers(ModelImpl& m) {
  m.lever_row.assign(m.elements.size(), -1);
  m.elem_lever.clear();
  for (std::size_t r = 0; r < m.robots.size(); ++r) {
    const RobotModel& rm = m.robots[r].model;
    const int n = rm.dof();
    std::vector<double> reach(static_cast<std::size_t>(n) + 1, 0.0), axis(reach);
    auto addSphere = [&](int j, const Vec3& c, double rho) {
      reach[j] = std::max(reach[j], c.norm() + rho);
      axis[j] = std::max(axis[j], std::hypot(c.x(), c.y()) + rho);
    };
    for (int j = 1; j <= n; ++j) {
      const int e = m.body_element[r][j];
      if (e < 0) continue;
      for (int s = m.elements[e].sphere_begin; s < m.elements[e].sphere_end; ++s)
        addSphere(j, m.spheres[s].center, m.spheres[s].radius);
    }
    if (m.object >= 0 && m.object_robot == static_cast<int>(r)) {
      const Pose T_n_object = rm.T_flange_tool * m.T_tool_object;
      const Element& el = m.elements[m.object];
      for (int s = el.sphere_begin; s < el.sphere_end; ++s) addSphere(n, T_n_object * m.spheres[s].center, m.spheres[s].radius);
    }
    std::vector<double> link(static_cast<std::size_t>(n) + 1, 0.0);  // link[i] = max |O_i O_(i+1)|
    for (int i = 1; i < n; ++i) {
      const Joint& J = rm.joints[i];
      link[i] = J.revolute() ? J.transform(0.0).translation().norm()
                             : std::max(J.transform(J.limits.q_min).translation().norm(),
                                        J.transform(J.limits.q_max).translation().norm());
    }
    std::vector<int> row(static_cast<std::size_t>(n) + 1, -1);
    for (int j = 1; j <= n; ++j) {
      row[j] = static_cast<int>(m.elem_lever.size());
      m.elem_lever.resize(m.elem_lever.size() + static_cast<std::size_t>(n), 0.0);
      double chain = 0.0;  // sum_{i=k}^{j-1} link[i], built from k = j downwards
      for (int k = j; k >= 1; --k) {
        if (k < j) chain += link[k];
        const double R = rm.joints[k - 1].revolute() ? (k == j ? axis[j] : chain + reach[j]) : 1.0;
        m.elem_lever[static_cast<std::size_t>(row[j] + k - 1)] = R;
      }
    }
    for (int j = 1; j <= n; ++j)
      if (const int e = m.body_element[r][j]; e >= 0) m.lever_row[e] = row[j];
    if (m.object >= 0 && m.object_robot == static_cast<int>(r) && n >= 1) m.lever_row[m.object] = row[n];
  }
}

double elementDelta(const ModelImpl& m, int e, const VecX& dq) {
  const int row = m.lever_row[e];
  if (row < 0) return 0.0;
  const Element& el = m.elements[e];
  const int o = m.offset[el.robot], n = m.robots[el.robot].model.dof();
  double d = 0.0;
  for (int k = 0; k < n; ++k) d += std::abs(dq[o + k]) * m.elem_lever[static_cast<std::size_t>(row + k)];
  return d;
}

// Segment displacement bounds: w.delta[e] (every joint, world frame) and, per lever row, the
// suffix sums w.suffix[row + k] = sum_{i>=k} |dq_i| R_i (the motion relative to body k of the
// same robot: joints 1..k do not change the distance between two bodies distal to them).
void segmentBounds(const ModelImpl& m, WsImpl& w) {
  // Every moving element's row (the object shares its carrier's last row: computed twice).
  for (int e = 0; e < m.count(); ++e) {
    const int row = m.lever_row[e];
    w.delta[static_cast<std::size_t>(e)] = 0.0;
    if (row < 0) continue;
    const std::size_t r = static_cast<std::size_t>(m.elements[e].robot);
    const RobotModel& rm = m.robots[r].model;
    const int o = m.offset[r], n = rm.dof();
    double acc = 0.0;
    for (int k = n - 1; k >= 0; --k) {
      acc += std::abs(w.dq[o + k]) * m.elem_lever[static_cast<std::size_t>(row + k)];
      w.suffix[static_cast<std::size_t>(row + k)] = acc;
    }
    w.delta[static_cast<std::size_t>(e)] = acc;
    // sigma_k = sum_{i>k} |dq_i| R_i bounds how fast the body's points move relative to joint
    // k's axis (joints up to k keep their distance to it); a prismatic joint's rate is exact.
    double cacc = 0.0;
    for (int k = n - 1; k >= 0; --k) {
      const double sigma = k + 1 < n ? w.suffix[static_cast<std::size_t>(row + k + 1)] : 0.0;
      if (rm.joints[static_cast<std::size_t>(k)].revolute()) cacc += 0.5 * std::abs(w.dq[o + k]) * sigma;
      w.c_suffix[static_cast<std::size_t>(row + k)] = cacc;
    }
  }
}

// Per-state lever sums (the local refinement of the displacement bound, docs/collision.md): at
// state t, rho_ke = dist(c_e, axis_k) + r_e (c_e, r_e: the element's bounding sphere) bounds the
// distance of its points from joint k's axis, and within |u - t| <= tau that distance grows by
// at most tau sigma_ke, so a point moves at most sum_k |dq_k| (min(rho_ke, R_ke) tau +
// sigma_ke tau^2 / 2): A_e tau + C_e tau^2 with A from a_suffix, C from c_suffix. Computed for
// element e on its first use after each updatePoses (most pairs are settled by a bound of an
// earlier state or their element bounds, and never need it).
void elementLevers(const ModelImpl& m, WsImpl& w, int e) {
  const int off = m.a_off[e];
  if (off < 0 || w.lever_stamp[static_cast<std::size_t>(e)] == w.pose_stamp) return;
  w.lever_stamp[static_cast<std::size_t>(e)] = w.pose_stamp;
  const Element& el = m.elements[e];
  const RobotModel& rm = m.robots[el.robot].model;
  const KinematicsWorkspace& kin = w.kin[el.robot];
  const int n = rm.dof(), row = m.lever_row[e];
  const Vec3 c = m.T_base_world[static_cast<std::size_t>(el.robot)] * w.bound_centres[e];  // base frame
  const double rb = el.bound.radius;
  double acc = 0.0;
  for (int k = n - 1; k >= 0; --k) {
    const double R = m.elem_lever[static_cast<std::size_t>(row + k)];
    double lever = R;
    if (R > 0.0 && rm.joints[static_cast<std::size_t>(k)].revolute()) {
      const Pose& F = kin.T_base_frame[static_cast<std::size_t>(k + 1)];
      const Vec3 v = c - F.translation();
      const Vec3 z = F.linear().col(2);
      lever = std::min(R, (v - v.dot(z) * z).norm() + rb);
    }
    acc += std::abs(w.dq[m.offset[el.robot] + k]) * lever;
    w.a_suffix[static_cast<std::size_t>(off + k)] = acc;
  }
}

// Element e's terms of the displacement bound A tau + C tau^2 at the current state (all its
// robot's joints; 0 for obstacles).
void elementLocal(const ModelImpl& m, WsImpl& w, int e, double& A, double& C) {
  const int off = m.a_off[e];
  if (off < 0) {
    A = C = 0.0;
    return;
  }
  elementLevers(m, w, e);
  A = w.a_suffix[static_cast<std::size_t>(off)];
  C = w.c_suffix[static_cast<std::size_t>(m.lever_row[e])];
}

// Coefficients of pair p's displacement bound min(s tau, A tau + C tau^2) at the current state.
void pairLocal(const ModelImpl& m, WsImpl& w, const PairEntry& p, double& A, double& C) {
  A = C = 0.0;
  if (p.rel_elem == -2) return;
  if (p.rel_elem >= 0) {
    const int off = m.a_off[p.rel_elem], row = m.lever_row[p.rel_elem];
    if (off < 0) return;
    elementLevers(m, w, p.rel_elem);
    A = w.a_suffix[static_cast<std::size_t>(off + p.rel_from)];
    C = w.c_suffix[static_cast<std::size_t>(row + p.rel_from)];
    return;
  }
  for (const int e : {p.a, p.b}) {
    double Ae, Ce;
    elementLocal(m, w, e, Ae, Ce);
    A += Ae;
    C += Ce;
  }
}

// Displacement bound of pair p along the segment: relative for two elements of one robot.
double pairDelta(const ModelImpl& m, const WsImpl& w, const PairEntry& p) {
  if (p.rel_elem == -2) return 0.0;  // rigidly attached (the object and its carrier's last body)
  if (p.rel_elem >= 0) {
    const int row = m.lever_row[p.rel_elem];
    return row >= 0 ? w.suffix[static_cast<std::size_t>(row + p.rel_from)] : 0.0;
  }
  return w.delta[static_cast<std::size_t>(p.a)] + w.delta[static_cast<std::size_t>(p.b)];
}

// FCL's GJK distances converge to within distance_tolerance (1e-6 by default); this much is
// taken off every exact distance used as a lower bound.
constexpr double kExactTolerance = 1e-5;

// Lower bound of the distance between the elements of pair p at the workspace's poses,
// refined level by level until it exceeds `target` (then the returned value is that level's
// bound, > target) or the exact level is reached. Below `contact` (or overlapping: a value
// <= 0) the pair is in contact. `refine_gap`: skip the exact level when the sphere bound is
// above contact and more than this below target (the sphere bound is returned; sound).
double certifiedPairBound(const ModelImpl& m, WsImpl& w, int pi, double target, double contact, double refine_gap,
                          CollisionResult& res) {
  const PairEntry& p = m.pairs[static_cast<std::size_t>(pi)];
  const Element* A = &m.elements[p.a];
  const Element* B = &m.elements[p.b];
  int a_id = p.a, b_id = p.b;
  ++res.sphere_tests;
  const double lb0 = elementBoundGap(m, w, a_id, b_id);
  if (lb0 > target) return lb0;
  // Sphere level: one element's spheres against the other's primitives (exact point-primitive
  // distances) when it has only primitives, else sphere cover against sphere cover.
  if (!B->analytic && A->analytic) {
    std::swap(A, B);
    std::swap(a_id, b_id);
  }
  double lb1 = std::numeric_limits<double>::infinity();
  bool full = true;  // lb1 is the minimum over all sphere terms (a true lower bound)
  if (B->analytic) {
    const Pose& TB = w.T_world_element[b_id];
    const Pose& TA = w.T_world_element[a_id];
    const Vec3& ca = w.bound_centres[a_id];
    for (const ShapeEntry& sb : B->shapes) {
      const double lbs = (ca - shapeCentre(*B, sb, TB)).norm() - A->bound.radius - sb.bound.radius;
      if (lbs > target) {
        lb1 = std::min(lb1, lbs);
        continue;
      }
      const Pose Tb = shapePose(*B, sb, TB);
      // A's bounding sphere against the primitive itself (far tighter than the primitive's
      // circumsphere for walls and boards): one exact test for all of A's spheres.
      const double lbe = pointShapeDistance(sb, Tb, ca) - A->bound.radius;
      if (lbe > target) {
        lb1 = std::min(lb1, lbe);
        continue;
      }
      const Pose T_b_A = Tb.inverse(Eigen::Isometry) * TA;  // A's spheres in sb's frame
      for (int i = A->sphere_begin; i < A->sphere_end; ++i) {
        ++res.sphere_tests;
        lb1 = std::min(lb1, pointShapeDistanceLocal(sb, T_b_A * m.spheres[i].center) - m.spheres[i].radius);
      }
      if (lb1 <= contact) {
        full = false;
        break;
      }
    }
  } else {
    lb1 = coverBound(m, w, a_id, b_id, target, contact, res.sphere_tests);
    full = lb1 > contact;
  }
  if (full && lb1 > target) return lb1;
  // Below the need: separating gaps along the kept directions are cheap and often much tighter
  // than the covers (their overshoot); FCL only where the bound is within refine_gap of the need
  // or cannot exclude contact.
  const double floor = full ? lb1 : -std::numeric_limits<double>::infinity();
  // Per shape pair: the separating gap along the pair's last known direction (cheap, sound),
  // then, when that does not suffice, the exact FCL distance (which renews the direction).
  const Element& EA = m.elements[p.a];
  const Element& EB = m.elements[p.b];
  const Pose& TA = w.T_world_element[p.a];
  const Pose& TB = w.T_world_element[p.b];
  Vec3* dirs = w.sep.data() + m.pair_sep[static_cast<std::size_t>(pi)];
  const std::size_t nb = EB.shapes.size();
  double d = std::numeric_limits<double>::infinity();
  // World centres of B's shape bounds, computed once for all of A's shapes (concave meshes are
  // split into many parts, nearConvexParts).
  // Kept in A's element frame, where A's shape bounds are given: no transform per A shape.
  const Pose T_A_B = TA.inverse(Eigen::Isometry) * TB;
  w.shape_centres.resize(std::max(w.shape_centres.size(), nb));
  w.shape_poses.resize(std::max(w.shape_poses.size(), nb));
  for (std::size_t ib = 0; ib < nb; ++ib) {
    w.shape_centres[ib] = T_A_B * EB.shapes[ib].bound.center;
    if (EB.shapes[ib].type != ShapeType::Mesh) w.shape_poses[ib] = T_A_B * EB.shapes[ib].T_element_shape;
  }
  const Vec3 cB = T_A_B * EB.bound.center;
  for (std::size_t ia = 0; ia < EA.shapes.size(); ++ia) {
    const ShapeEntry& sa = EA.shapes[ia];
    const Vec3& ca = sa.bound.center;
    // B's element bound contains all of B (its sphere cover does): one test for all B's shapes.
    const double lba = (ca - cB).norm() - sa.bound.radius - EB.bound.radius;
    if (lba > target) {
      d = std::min(d, lba);
      continue;
    }
    Pose Ta;
    bool have_ta = false;
    for (std::size_t ib = 0; ib < nb; ++ib) {
      const ShapeEntry& sb = EB.shapes[ib];
      double lbs = (ca - w.shape_centres[ib]).norm() - sa.bound.radius - sb.bound.radius;
      // A primitive: the exact distance from sa's bounding sphere (A's frame) to it.
      if (lbs <= target && sb.type != ShapeType::Mesh)
        lbs = std::max(lbs, pointShapeDistance(sb, w.shape_poses[ib], ca) - sa.bound.radius);
      if (lbs > target) {
        d = std::min(d, lbs);
        continue;
      }
      if (!have_ta) {
        Ta = shapePose(EA, sa, TA);
        have_ta = true;
      }
      const Pose Tb = shapePose(EB, sb, TB);
      Vec3& dir = dirs[ia * nb + ib];
      auto enough = [&](double gap) { return gap > target || (gap > contact && target - gap > refine_gap); };
      double kept = floor;  // this shape pair's best bound so far
      if (dir.squaredNorm() > 0.0) {
        ++res.sphere_tests;
        kept = std::max(kept, separatingGap(sa, Ta, sb, Tb, Ta.linear() * dir));
      }
      if (enough(kept)) {
        d = std::min(d, kept);
        continue;
      }
      // A mesh and a primitive: the gap along the closest-point direction.
      {
        double gap;
        Vec3 n;
        if (closestPointGap(sa, Ta, TA * ca, sb, Tb, shapeCentre(EB, sb, TB), gap, n)) {
          ++res.sphere_tests;
          if (gap > kept) {
            kept = gap;
            dir = Ta.linear().transpose() * n;
          }
          if (enough(kept)) {
            d = std::min(d, kept);
            continue;
          }
        }
      }
      if (sa.hull != sa.geom || sb.hull != sb.geom) {
        // A fresh direction from FCL's GJK on the convex hulls (cheap next to the meshes' BVH
        // distance); only the direction is used, the bound is the gap along it.
        ++res.sphere_tests;
        w.dres.clear();
        fcl::distance(sa.hull.get(), Ta, sb.hull.get(), Tb, w.dreq, w.dres);
        const Vec3 v = w.dres.nearest_points[1] - w.dres.nearest_points[0];
        if (!(w.dres.min_distance > 0.0)) {
          // The hulls overlap: most often the shapes do too, and FCL's boolean test finds that
          // far cheaper than a distance query through the mesh's BVH (a contact found ends the
          // check as the exact level would; none found falls through to the exact distance).
          ++res.exact_tests;
          w.cres.clear();
          if (fcl::collide(sa.geom.get(), Ta, sb.geom.get(), Tb, w.creq, w.cres) > 0) return std::min(0.0, contact);
        }
        if (w.dres.min_distance > 0.0 && v.allFinite() && v.norm() > 1e-9) {
          const Vec3 n = v.normalized();
          const double gap = separatingGap(sa, Ta, sb, Tb, n);
          if (gap > 0.0) dir = Ta.linear().transpose() * n;
          kept = std::max(kept, gap);
          // Both (nearly) convex: the mesh distance exceeds the hulls' by at most their
          // concavity, so the exact level would only refine a free pair's bound; keep the gap.
          if (enough(kept) || (sa.near_convex && sb.near_convex && gap > contact && gap > w.dres.min_distance - 1e-4)) {
            d = std::min(d, kept);
            continue;
          }
        }
      }
      ++res.exact_tests;
      w.dres.clear();
      fcl::distance(sa.geom.get(), Ta, sb.geom.get(), Tb, w.dreq, w.dres);
      const double de = w.dres.min_distance - kExactTolerance;
      if (!(de > contact)) return std::min(de, contact);  // also NaN
      const Vec3 v = w.dres.nearest_points[1] - w.dres.nearest_points[0];
      if (v.allFinite() && v.norm() > 1e-9) dir = Ta.linear().transpose() * v.normalized();
      d = std::min(d, de);
    }
  }
  return full ? std::max(d, lb1) : d;
}

// FCL broadphase callback of nearPairs: collects the obstacles whose bounding spheres' boxes
// overlap the query sphere's box.
bool nearObstacleCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto& w = *static_cast<WsImpl*>(data);
  const fcl::CollisionObjectd* o = o1 == w.query.get() ? o2 : o1;
  w.near_obstacles.push_back(*static_cast<const int*>(o->getUserData()));
  return false;
}

// The pairs a certified state of half-interval h must visit (ModelImpl::obstacle_ids): every
// pair without an obstacle, and each moving element's pairs with the obstacles whose bounding
// spheres come within r_e + keep + need_e(h) of its bounding sphere's centre, need_e(h) being the
// element's displacement bound within h (pairDelta and pairLocal of an element-obstacle pair).
// A skipped obstacle is farther than keep + need_e(h) from the element's bound, so its pair's
// bound d exceeds keep + need(cap) for every cap <= h and its certified radius exceeds h: it
// would change no decision (docs/collision.md). The last limiting pair goes first.
// The obstacles (positions in obstacle_ids, in w.near_obstacles) whose bounding spheres may come
// within `reach` of moving element k's bounding sphere's centre.
void nearObstacles(const ModelImpl& m, WsImpl& w, std::size_t k, double reach) {
  w.query_ball->radius = reach * (1.0 + 1e-9) + 1e-9;  // rounding: the box test must not lose one
  w.query_ball->computeLocalAABB();
  w.query->setTranslation(w.bound_centres[m.moving_ids[k]]);
  w.query->computeAABB();
  w.near_obstacles.clear();
  w.obstacle_tree.collide(w.query.get(), &w, nearObstacleCallback);
}

void nearPairs(const ModelImpl& m, WsImpl& w, double h, double keep) {
  w.visit.clear();
  w.visit.insert(w.visit.end(), m.free_pairs.begin(), m.free_pairs.end());
  for (std::size_t k = 0; k < m.moving_ids.size(); ++k) {
    const int e = m.moving_ids[k];
    const double s = w.delta[static_cast<std::size_t>(e)];
    double A, C;
    elementLocal(m, w, e, A, C);  // an element-obstacle pair's pairLocal
    const double need = h > 0.0 ? std::min(s * h, (A + C * h) * h) : 0.0;  // h = 0: a single state
    nearObstacles(m, w, k, m.elements[e].bound.radius + keep + need);
    for (const int pos : w.near_obstacles)
      if (const int pi = m.obstacle_pair[k][static_cast<std::size_t>(pos)]; pi >= 0) w.visit.push_back(pi);
  }
  const auto it = std::find(w.visit.begin(), w.visit.end(), w.hint);
  if (it != w.visit.end()) std::iter_swap(w.visit.begin(), it);
}

// Sorted sweep over the certified pieces: the end of the prefix [0, t] known free, reported at
// the last checked state inside it (a state OMPL may add to its tree).
double certifiedPrefix(WsImpl& w) {
  std::sort(w.certified.begin(), w.certified.end(),
            [](const WsImpl::Interval& x, const WsImpl::Interval& y) { return x.lo < y.lo; });
  double cover = 0.0, last = 0.0;
  for (const auto& c : w.certified) {
    if (c.lo > cover || (c.lo == cover && !c.closed)) break;
    cover = std::max(cover, c.hi);
    last = std::max(last, std::min(0.5 * (c.lo + c.hi), cover));
  }
  return last;
}

// Clearance of reach beyond the kept distance that an anchor state's pair bounds aim at (m):
// pairs farther than this stop at their cheapest bound.
constexpr double kAnchorReach = 0.05;

// MotionRequest::chain: makes qb (the end of a certified chord) the anchor. Returns false when
// a bound is not above the kept distance (then there is no anchor).
bool setAnchor(const ModelImpl& m, WsImpl& w, const Eigen::Ref<const VecX>& qb, const MotionRequest& req, double keep,
               MotionResult& res) {
  w.anchor_valid = false;
  updatePoses(m, w, qb);
  ++res.states_checked;
  auto pairSlack = [&](int pi, double& slack) {
    const double d = certifiedPairBound(m, w, pi, keep + kAnchorReach, keep, req.refine_gap, res.collision);
    if (!(d > keep)) return false;
    slack = d - keep;
    return true;
  };
  for (const int pi : m.free_pairs) {
    w.anchor_moved[static_cast<std::size_t>(pi)] = 0.0;
    if (classRequested(m.pairs[static_cast<std::size_t>(pi)].cls, req.collision) &&
        !pairSlack(pi, w.anchor_slack[static_cast<std::size_t>(pi)]))
      return false;
  }
  // With the obstacle broadphase, obstacle pairs per moving element: the obstacles farther than
  // keep + kAnchorReach from the element (not returned by nearObstacles) have a slack above
  // kAnchorReach; the near ones are bounded one by one.
  std::fill(w.env_moved.begin(), w.env_moved.end(), 0.0);
  std::fill(w.env_slack.begin(), w.env_slack.end(), kAnchorReach);
  for (std::size_t k = 0; k < m.moving_ids.size(); ++k) {
    nearObstacles(m, w, k, m.elements[m.moving_ids[k]].bound.radius + keep + kAnchorReach);
    for (const int pos : w.near_obstacles) {
      const int pi = m.obstacle_pair[k][static_cast<std::size_t>(pos)];
      if (pi < 0 || !classRequested(m.pairs[static_cast<std::size_t>(pi)].cls, req.collision)) continue;
      double slack;
      if (!pairSlack(pi, slack)) return false;
      w.env_slack[k] = std::min(w.env_slack[k], slack);
    }
  }
  w.anchor_end = qb;
  w.anchor_keep = keep;
  w.anchor_classes = {req.collision.self, req.collision.environment, req.collision.robot_robot, req.collision.object};
  w.anchor_valid = true;
  return true;
}

bool certifiedMotion(const ModelImpl& m, WsImpl& w, const Eigen::Ref<const VecX>& qa, const Eigen::Ref<const VecX>& qb,
                     const MotionRequest& req, MotionResult& res) {
  if (!(req.min_clearance > 0.0)) throw std::invalid_argument("checkMotion: min_clearance must be > 0");
  const double keep = std::max(0.0, req.collision.margin) + req.min_clearance;  // clearance every point keeps
  w.dq = qb - qa;
  segmentBounds(m, w);
  if (!req.chain) {
    w.anchor_valid = false;
  } else if (w.anchor_valid && w.anchor_keep == keep && qa == w.anchor_end &&
             w.anchor_classes == std::array<bool, 4>{req.collision.self, req.collision.environment,
                                                     req.collision.robot_robot, req.collision.object}) {
    // Every point's relative displacement since the anchor is at most the sum of the chords'
    // bounds (path lengths add up); below the anchor's slack the pair cannot have closed it.
    bool covered = true;
    for (std::size_t i = 0; i < m.free_pairs.size() && covered; ++i) {
      const auto pi = static_cast<std::size_t>(m.free_pairs[i]);
      if (!classRequested(m.pairs[pi].cls, req.collision)) continue;
      w.chain_step[pi] = w.anchor_moved[pi] + pairDelta(m, w, m.pairs[pi]);
      covered = w.chain_step[pi] < w.anchor_slack[pi];
    }
    // Broadphase: an element-obstacle pair's pairDelta is the element's delta (obstacles do
    // not move).
    for (std::size_t k = 0; k < m.moving_ids.size() && covered; ++k) {
      w.env_step[k] = w.env_moved[k] + w.delta[static_cast<std::size_t>(m.moving_ids[k])];
      covered = w.env_step[k] < w.env_slack[k];
    }
    if (covered) {
      for (const int pi : m.free_pairs)
        if (classRequested(m.pairs[static_cast<std::size_t>(pi)].cls, req.collision))
          w.anchor_moved[static_cast<std::size_t>(pi)] = w.chain_step[static_cast<std::size_t>(pi)];
      w.env_moved.swap(w.env_step);
      w.anchor_end = qb;
      res.last_valid = 1.0;
      res.valid = true;
      return true;
    }
  }
  w.anchor_valid = false;
  w.queue.clear();
  w.certified.clear();
  w.queue.push_back({0.0, 1.0, true});
  const std::uint64_t stamp = ++w.motion_stamp;
  std::size_t head = 0;
  while (head < w.queue.size()) {
    const WsImpl::Interval I = w.queue[head++];
    if (res.states_checked >= req.max_checks) {
      res.last_valid = certifiedPrefix(w);
      return false;
    }
    const double t = 0.5 * (I.lo + I.hi), h = 0.5 * (I.hi - I.lo);
    w.q_state = qa + t * w.dq;
    updatePoses(m, w, w.q_state);  // the lever sums follow on first use (elementLevers)
    ++res.states_checked;
    // Branch and bound over the pairs: a pair is refined only as far as needed to beat the
    // smallest radius found so far (starting at h), and the pair that limited the previous
    // state is tried first.
    double radius = std::numeric_limits<double>::infinity();
    const bool broad = !m.obstacle_ids.empty();
    if (broad) nearPairs(m, w, h, keep);
    const int np = broad ? static_cast<int>(w.visit.size()) : static_cast<int>(m.pairs.size());
    const int first = broad ? 0 : (w.hint < np ? w.hint : 0);
    for (int ip = 0; ip < np; ++ip) {
      const int pi = broad ? w.visit[static_cast<std::size_t>(ip)] : (ip + first < np ? ip + first : ip + first - np);
      const PairEntry& p = m.pairs[static_cast<std::size_t>(pi)];
      if (!classRequested(p.cls, req.collision)) continue;
      const auto upi = static_cast<std::size_t>(pi);
      // Proven free on the whole closed interval by an earlier state: its radius here is >= h.
      if (w.pair_stamp[upi] == stamp && w.pair_lo[upi] < I.lo && I.hi < w.pair_hi[upi]) continue;
      // Remembers that the pair is free on (t - r, t + r), for the later states of this check:
      // the union with the interval known so far when they overlap, else the longer of the two.
      auto remember = [&](double r) {
        const double lo = t - r, hi = t + r;
        if (w.pair_stamp[upi] != stamp) {
          w.pair_lo[upi] = lo;
          w.pair_hi[upi] = hi;
          w.pair_stamp[upi] = stamp;
        } else if (lo < w.pair_hi[upi] && w.pair_lo[upi] < hi) {
          w.pair_lo[upi] = std::min(lo, w.pair_lo[upi]);
          w.pair_hi[upi] = std::max(hi, w.pair_hi[upi]);
        } else if (hi - lo > w.pair_hi[upi] - w.pair_lo[upi]) {
          w.pair_lo[upi] = lo;
          w.pair_hi[upi] = hi;
        }
      };
      const double s = pairDelta(m, w, p);
      const double cap = std::min(h, radius);
      // The element bounds first, against the segment's bound s cap (>= the need): most pairs
      // end here, without the state's lever sums (certifiedPairBound would return this bound).
      if (const double lb0 = elementBoundGap(m, w, p.a, p.b); lb0 > keep + s * cap) {
        ++res.collision.sphere_tests;
        remember(s > 0.0 ? (lb0 - keep) / s : std::numeric_limits<double>::infinity());
        continue;
      }
      double A, C;
      pairLocal(m, w, p, A, C);
      const double need = std::min(s * cap, (A + C * cap) * cap);  // displacement within cap
      const double d = certifiedPairBound(m, w, pi, keep + need, keep, req.refine_gap, res.collision);
      if (!(d > keep)) {
        w.hint = pi;
        res.collision.in_collision = true;
        res.collision.pairs.push_back({p.a, p.b});
        res.collision.closest = {p.a, p.b};
        res.collision.clearance = std::max(d, 0.0);
        res.exact_queries = res.collision.exact_tests;
        res.last_valid = certifiedPrefix(w);
        return false;
      }
      // The pair's own radius: the largest tau with min(s tau, A tau + C tau^2) <= D = d - keep
      // (the larger of the two roots); above cap = min(h, radius) when d > keep + need.
      double r = std::numeric_limits<double>::infinity();
      if (s > 0.0) {
        const double D = d - keep;
        const double quad = C > 0.0 ? 2.0 * D / (A + std::sqrt(A * A + 4.0 * C * D))
                                    : (A > 0.0 ? D / A : std::numeric_limits<double>::infinity());
        r = std::max(D / s, quad);
      }
      if (d <= keep + need && r < radius) {
        radius = r;
        if (radius <= h) w.hint = pi;
      }
      remember(r);
    }
    if (radius > h) {
      w.certified.push_back(I);  // the closed interval
      continue;
    }
    // The open interval (t - radius, t + radius) is free; its closed remainders are queued.
    w.certified.push_back({t - radius, t + radius, false});
    w.queue.push_back({I.lo, t - radius, true});
    w.queue.push_back({t + radius, I.hi, true});
  }
  if (req.chain) setAnchor(m, w, qb, req, keep, res);
  res.exact_queries = res.collision.exact_tests;
  res.last_valid = 1.0;
  res.valid = true;
  return true;
}

// Position of a moving element along its robot's chain: its body index (the object: the last).
int chainIndex(const ModelImpl& m, const Element& e) {
  return e.kind == ElementKind::Object ? m.robots[e.robot].model.dof() : e.body;
}

void setRelative(const ModelImpl& m, PairEntry& p) {
  const Element& A = m.elements[p.a];
  const Element& B = m.elements[p.b];
  p.rel_elem = -1;
  if (!A.moving() || !B.moving() || A.robot < 0 || A.robot != B.robot) return;
  const int ia = chainIndex(m, A), ib = chainIndex(m, B);
  if (ia == ib) {
    p.rel_elem = -2;
    return;
  }
  p.rel_elem = ia > ib ? p.a : p.b;
  p.rel_from = std::min(ia, ib);
}

bool nameMatches(const std::string& pattern, const std::string& element) {
  return element == pattern ||
         (element.size() > pattern.size() && element.compare(0, pattern.size(), pattern) == 0 && element[pattern.size()] == '/');
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// A mesh's near-convex parts as shape entries in the mesh's own frame (geometry, BVH and hull
// built once per mesh in the process: models of the same robot share them; FCL's geometries
// are only read by queries). Keyed by the mesh object, which loadMesh's cache reuses.
struct MeshGeometry {
  std::vector<ShapeEntry> parts;  ///< near-convex parts, in the mesh's frame
  GeometryPtr whole;              ///< the whole mesh's BVH
};
std::shared_ptr<const MeshGeometry> meshGeometry(const std::shared_ptr<const TriangleMesh>& mesh) {
  struct Cached {
    std::weak_ptr<const TriangleMesh> mesh;
    std::shared_ptr<const MeshGeometry> parts;
  };
  static std::mutex mutex;
  static std::map<const TriangleMesh*, Cached> cache;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = cache.find(mesh.get()); it != cache.end() && it->second.mesh.lock() == mesh)
      return it->second.parts;
  }
  auto parts = std::make_shared<MeshGeometry>();
  for (TriangleMesh& part : nearConvexParts(*mesh, kNearConvex)) {
    Shape ps = Shape::fromMesh(std::make_shared<const TriangleMesh>(std::move(part)));
    parts->parts.push_back(makeShapeEntry(ps));
  }
  parts->whole = parts->parts.size() == 1 ? parts->parts.front().geom : makeGeometry(Shape::fromMesh(mesh));
  const std::lock_guard<std::mutex> lock(mutex);
  for (auto it = cache.begin(); it != cache.end();) it = it->second.mesh.expired() ? cache.erase(it) : std::next(it);
  cache[mesh.get()] = Cached{mesh, parts};
  return parts;
}

CollisionModel::CollisionModel(const CollisionScene& scene, const std::string& source) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  auto addElement = [&](Element el, const std::vector<Shape>& shapes, const std::vector<BoundingSphere>& spheres) {
    const std::string where = source + ": '" + el.name + "'";
    if (m.by_name.count(el.name)) throw ModelError(source + ": duplicate name '" + el.name + "'");
    std::vector<Shape> geometry = shapes;
    if (geometry.empty())  // spheres alone are the geometry (e.g. a spherized URDF)
      for (const auto& s : spheres) geometry.push_back(Shape::sphere(s.radius, makePose(Mat3::Identity(), s.center)));
    for (const auto& s : spheres)
      if (!s.center.allFinite() || !(s.radius > 0.0) || !std::isfinite(s.radius))
        throw ModelError(where + ": bounding sphere with a non-finite centre or a non-positive radius");
    el.sphere_begin = static_cast<int>(m.spheres.size());
    for (std::size_t i = 0; i < geometry.size(); ++i) {
      const Shape& s = geometry[i];
      s.validate(where);
      if (s.type == ShapeType::Mesh && s.mesh) {
        // Concave meshes become near-convex parts (the same triangles): the hull-based levels
        // of the certified check then stay tight, and the exact level queries smaller BVHs.
        const auto g = meshGeometry(s.mesh);
        for (const ShapeEntry& part : g->parts) {
          ShapeEntry e = part;
          e.T_element_shape = s.T_frame_shape;
          e.bound.center = s.T_frame_shape * part.bound.center;
          el.shapes.push_back(std::move(e));
        }
        el.whole.emplace_back(g->whole, s.T_frame_shape);
      } else {
        el.shapes.push_back(makeShapeEntry(s));
        el.whole.emplace_back(el.shapes.back().geom, s.T_frame_shape);
      }
      if (spheres.empty())
        for (const auto& c : coveringSpheres(s, scene.sphere_options)) m.spheres.push_back(c);
    }
    for (const auto& s : spheres) m.spheres.push_back(s);
    el.sphere_end = static_cast<int>(m.spheres.size());
    el.analytic = !el.shapes.empty() && std::all_of(el.shapes.begin(), el.shapes.end(), [](const ShapeEntry& e) {
      return e.type == ShapeType::Box || e.type == ShapeType::Sphere || e.type == ShapeType::Capsule ||
             e.type == ShapeType::Cylinder;
    });
    el.bound = enclosingSphere(std::vector<BoundingSphere>(m.spheres.begin() + el.sphere_begin, m.spheres.end()));
    m.by_name.emplace(el.name, static_cast<int>(m.elements.size()));
    m.elements.push_back(std::move(el));
    return static_cast<int>(m.elements.size()) - 1;
  };

  std::unordered_map<std::string, int> robot_index;
  for (const RobotInstance& r : scene.robots) {
    if (r.name.empty() || r.name.find('/') != std::string::npos)
      throw ModelError(source + ": robot instance name '" + r.name + "' must be non-empty and contain no '/'");
    if (robot_index.count(r.name)) throw ModelError(source + ": duplicate robot instance '" + r.name + "'");
    r.model.validate(source + ": robot '" + r.name + "'");
    if (r.geometry.bodies.size() != static_cast<std::size_t>(r.model.dof()) + 1)
      throw ModelError(source + ": robot '" + r.name + "': geometry: expected " + std::to_string(r.model.dof() + 1) +
                       " bodies (base and one per joint), got " + std::to_string(r.geometry.bodies.size()));
    robot_index.emplace(r.name, static_cast<int>(m.robots.size()));
    m.offset.push_back(m.dof);
    m.dof += r.model.dof();
    m.robots.push_back(r);
    m.T_base_world.push_back(r.model.T_world_base.inverse(Eigen::Isometry));
    m.base_at_origin.push_back(r.model.T_world_base.matrix() == Eigen::Matrix4d::Identity());
  }
  for (std::size_t r = 0; r < m.robots.size(); ++r) {
    const RobotInstance& ri = m.robots[r];
    m.body_element.emplace_back(ri.geometry.bodies.size(), -1);
    for (std::size_t j = 0; j < ri.geometry.bodies.size(); ++j) {
      const BodyGeometry& bg = ri.geometry.bodies[j];
      if (bg.shapes.empty() && bg.spheres.empty()) continue;
      Element el;
      el.kind = ElementKind::Body;
      el.robot = static_cast<int>(r);
      el.body = static_cast<int>(j);
      el.name = ri.name + "/" + (!bg.name.empty() ? bg.name : j == 0 ? std::string("base") : "link" + std::to_string(j));
      m.body_element[r][j] = addElement(std::move(el), bg.shapes, bg.spheres);
    }
  }
  for (const Obstacle& o : scene.obstacles) {
    if (o.name.empty()) throw ModelError(source + ": obstacle without a name");
    if (!o.T_world_obstacle.matrix().allFinite()) throw ModelError(source + ": obstacle '" + o.name + "': pose is not finite");
    if (o.shapes.empty() && o.spheres.empty()) throw ModelError(source + ": obstacle '" + o.name + "': no shapes");
    Element el;
    el.kind = ElementKind::Obstacle;
    el.name = o.name;
    el.T_world_fixed = o.T_world_obstacle;
    const int e = addElement(std::move(el), o.shapes, o.spheres);
    Element& added = m.elements[static_cast<std::size_t>(e)];
    for (ShapeEntry& sh : added.shapes) {
      sh.T_world_fixed = added.T_world_fixed * sh.T_element_shape;
      sh.T_fixed_world = sh.T_world_fixed.inverse(Eigen::Isometry);
      sh.centre_world_fixed = added.T_world_fixed * sh.bound.center;
    }
  }
  if (scene.object) {
    const CarriedObject& o = *scene.object;
    const auto it = robot_index.find(o.robot);
    if (it == robot_index.end())
      throw ModelError(source + ": object '" + o.name + "': unknown carrying robot '" + o.robot + "'");
    if (!o.T_object_grasp.matrix().allFinite()) throw ModelError(source + ": object '" + o.name + "': grasp pose is not finite");
    if (o.shapes.empty() && o.spheres.empty()) throw ModelError(source + ": object '" + o.name + "': no shapes");
    m.object_robot = it->second;
    m.T_tool_object = o.T_object_grasp.inverse();
    Element el;
    el.kind = ElementKind::Object;
    el.robot = m.object_robot;
    el.name = o.name;
    m.object = addElement(std::move(el), o.shapes, o.spheres);
  }

  // Allowed pairs: adjacent bodies, the object and its carrier's last body, named pairs.
  const int N = m.count();
  m.allowed.clear();
  for (const auto& bodies : m.body_element)
    for (std::size_t j = 0; j + 1 < bodies.size(); ++j)
      if (bodies[j] >= 0 && bodies[j + 1] >= 0) m.allow(bodies[j], bodies[j + 1]);
  if (m.object >= 0) {
    const int last = m.body_element[m.object_robot].back();
    if (last >= 0) m.allow(m.object, last);
  }
  for (const auto& [na, nb] : scene.allowed_pairs) {
    std::vector<int> ea, eb;
    for (int e = 0; e < N; ++e) {
      if (nameMatches(na, m.elements[e].name)) ea.push_back(e);
      if (nameMatches(nb, m.elements[e].name)) eb.push_back(e);
    }
    if (ea.empty()) throw ModelError(source + ": allowed pair ('" + na + "', '" + nb + "'): unknown element '" + na + "'");
    if (eb.empty()) throw ModelError(source + ": allowed pair ('" + na + "', '" + nb + "'): unknown element '" + nb + "'");
    for (int a : ea)
      for (int b : eb)  // two obstacles are never checked: not stored (a wildcard pair could be N^2)
        if (a != b && (m.elements[a].moving() || m.elements[b].moving())) m.allow(a, b);
  }
  // Robot files' allowed self pairs (RobotGeometry::allowed_pairs, by body name).
  for (std::size_t r = 0; r < m.robots.size(); ++r) {
    const RobotGeometry& g = m.robots[r].geometry;
    auto bodyElement = [&](const std::string& body) {
      for (std::size_t j = 0; j < g.bodies.size(); ++j)
        if (g.bodies[j].name == body || (g.bodies[j].name.empty() && body == (j == 0 ? std::string("base") : "link" + std::to_string(j))))
          return m.body_element[r][j];
      throw ModelError(source + ": robot '" + m.robots[r].name + "': allowed self pair: unknown body '" + body + "'");
    };
    for (const auto& [na, nb] : g.allowed_pairs) {
      const int a = bodyElement(na), b = bodyElement(nb);
      if (a >= 0 && b >= 0 && a != b) m.allow(a, b);
    }
  }
  // Pairs (a < b) with at least one moving element, in (a, b) order: each moving element
  // against every other (obstacles only against moving ones), not N^2 over all elements.
  std::vector<int> moving;
  for (int e = 0; e < N; ++e)
    if (m.elements[e].moving()) moving.push_back(e);
  auto buildPairs = [&] {
    m.pairs.clear();
    for (const int a : moving)
      for (int b = 0; b < N; ++b) {
        if (b == a || (b < a && m.elements[b].moving())) continue;  // moving pairs once, from the lower
        if (!m.isAllowed(a, b)) m.pairs.push_back({std::min(a, b), std::max(a, b), classOf(m, std::min(a, b), std::max(a, b))});
      }
    std::sort(m.pairs.begin(), m.pairs.end(),
              [](const PairEntry& x, const PairEntry& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
    for (PairEntry& p : m.pairs) setRelative(m, p);
  };
  buildPairs();
  if (scene.allow_touching_at_zero && !m.robots.empty()) {
    WsImpl w;
    initWorkspace(m, w);
    VecX q0 = VecX::Zero(m.dof);
    for (std::size_t r = 0; r < m.robots.size(); ++r) {
      const RobotModel& rm = m.robots[r].model;
      q0.segment(m.offset[r], rm.dof()) = VecX::Zero(rm.dof()).cwiseMax(rm.lowerLimits()).cwiseMin(rm.upperLimits());
    }
    updatePoses(m, w, q0);
    int tests = 0;
    for (const PairEntry& p : m.pairs)
      if (p.cls == PairClass::Self && !m.robots[m.elements[p.a].robot].geometry.self_pairs_listed &&
          exactCollide(m, w, p, 0.0, tests))
        m.allow(p.a, p.b);
    buildPairs();
  }
  // Obstacle broadphase for certified motion checks in scenes with many obstacles.
  {
    std::vector<int> obstacles;
    for (int e = 0; e < N; ++e)
      if (!m.elements[e].moving()) obstacles.push_back(e);
    if (static_cast<int>(obstacles.size()) < scene.obstacle_broadphase_from) {
      for (int pi = 0; pi < static_cast<int>(m.pairs.size()); ++pi) m.free_pairs.push_back(pi);
    } else {
      m.obstacle_ids = obstacles;
      std::vector<int> pos_of(static_cast<std::size_t>(N), -1);
      for (std::size_t i = 0; i < obstacles.size(); ++i) pos_of[static_cast<std::size_t>(obstacles[i])] = static_cast<int>(i);
      std::vector<int> moving_index(static_cast<std::size_t>(N), -1);
      for (const int e : moving) {
        moving_index[static_cast<std::size_t>(e)] = static_cast<int>(m.moving_ids.size());
        m.moving_ids.push_back(e);
      }
      m.obstacle_pair.assign(m.moving_ids.size(), std::vector<int>(obstacles.size(), -1));
      for (int pi = 0; pi < static_cast<int>(m.pairs.size()); ++pi) {
        const PairEntry& p = m.pairs[static_cast<std::size_t>(pi)];
        const int oa = pos_of[static_cast<std::size_t>(p.a)], ob = pos_of[static_cast<std::size_t>(p.b)];
        if (oa < 0 && ob < 0) {
          m.free_pairs.push_back(pi);
        } else {
          const int mv = oa < 0 ? p.a : p.b;
          m.obstacle_pair[static_cast<std::size_t>(moving_index[static_cast<std::size_t>(mv)])]
                         [static_cast<std::size_t>(oa < 0 ? ob : oa)] = pi;
        }
      }
    }
  }

  // Lever arms R_k (docs/collision.md): R_k = max over bodies j >= k of
  // sum_{i=k}^{j-1} |O_i O_(i+1)|_max + max over spheres of body j (|c| + rho).
  m.lever = VecX::Zero(m.dof);
  for (std::size_t r = 0; r < m.robots.size(); ++r) {
    const RobotModel& rm = m.robots[r].model;
    const int n = rm.dof();
    std::vector<double> reach(static_cast<std::size_t>(n) + 1, 0.0);  // body j: farthest sphere point from O_j
    for (int j = 1; j <= n; ++j) {
      const int e = m.body_element[r][j];
      if (e < 0) continue;
      for (int s = m.elements[e].sphere_begin; s < m.elements[e].sphere_end; ++s)
        reach[j] = std::max(reach[j], m.spheres[s].center.norm() + m.spheres[s].radius);
    }
    if (m.object >= 0 && m.object_robot == static_cast<int>(r)) {
      const Pose T_n_object = rm.T_flange_tool * m.T_tool_object;
      const Element& el = m.elements[m.object];
      for (int s = el.sphere_begin; s < el.sphere_end; ++s)
        reach[n] = std::max(reach[n], (T_n_object * m.spheres[s].center).norm() + m.spheres[s].radius);
    }
    std::vector<double> link(static_cast<std::size_t>(n) + 1, 0.0);  // link[i] = max |O_i O_(i+1)|, i = 1..n-1
    for (int i = 1; i < n; ++i) {
      const Joint& J = rm.joints[i];
      link[i] = J.revolute() ? J.transform(0.0).translation().norm()
                             : std::max(J.transform(J.limits.q_min).translation().norm(),
                                        J.transform(J.limits.q_max).translation().norm());
    }
    for (int k = 1; k <= n; ++k) {
      double R = 0.0, chain = 0.0;
      for (int j = k; j <= n; ++j) {
        R = std::max(R, chain + reach[j]);
        if (j < n) chain += link[j];
      }
      m.lever[m.offset[r] + k - 1] = rm.joints[k - 1].revolute() ? R : 1.0;
    }
  }
  double e2 = 0.0;
  for (const auto& r : m.robots) e2 += (r.model.upperLimits() - r.model.lowerLimits()).squaredNorm();
  m.extent = std::sqrt(e2);
  computeElementLevers(m);
  m.a_off.assign(m.elements.size(), -1);
  m.a_count = 0;
  for (int e = 0; e < m.count(); ++e)
    if (m.lever_row[e] >= 0) {
      m.a_off[e] = m.a_count;
      m.a_count += m.robots[m.elements[e].robot].model.dof();
    }
  m.pair_sep.clear();
  m.sep_count = 0;
  for (const PairEntry& p : m.pairs) {
    m.pair_sep.push_back(m.sep_count);
    m.sep_count += static_cast<int>(m.elements[p.a].shapes.size() * m.elements[p.b].shapes.size());
  }
}

CollisionModel::~CollisionModel() = default;
CollisionModel::CollisionModel(CollisionModel&&) noexcept = default;
CollisionModel& CollisionModel::operator=(CollisionModel&&) noexcept = default;

int CollisionModel::robotCount() const { return static_cast<int>(impl_->robots.size()); }
const RobotModel& CollisionModel::robot(int i) const { return impl_->robots.at(i).model; }
const std::string& CollisionModel::robotName(int i) const { return impl_->robots.at(i).name; }
int CollisionModel::robotOffset(int i) const { return impl_->offset.at(i); }
int CollisionModel::dof() const { return impl_->dof; }
int CollisionModel::elementCount() const { return impl_->count(); }
const std::string& CollisionModel::elementName(int id) const { return impl_->elements.at(id).name; }
int CollisionModel::findElement(const std::string& name) const {
  const auto it = impl_->by_name.find(name);
  return it == impl_->by_name.end() ? -1 : it->second;
}
std::vector<BoundingSphere> CollisionModel::elementSpheres(int id) const {
  const Element& el = impl_->elements.at(id);
  return {impl_->spheres.begin() + el.sphere_begin, impl_->spheres.begin() + el.sphere_end};
}
bool CollisionModel::isAllowed(int a, int b) const { return impl_->isAllowed(a, b); }
std::vector<std::pair<std::string, std::string>> CollisionModel::allowedPairNames() const {
  std::vector<std::pair<int, int>> ids;
  for (const std::uint64_t k : impl_->allowed) ids.emplace_back(static_cast<int>(k >> 32), static_cast<int>(k & 0xffffffffu));
  std::sort(ids.begin(), ids.end());
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [a, b] : ids) out.emplace_back(impl_->elements[a].name, impl_->elements[b].name);
  return out;
}
const VecX& CollisionModel::leverArms() const { return impl_->lever; }
double CollisionModel::elementLeverArm(int id, int k) const {
  const Impl& m = *impl_;
  if (id < 0 || id >= m.count() || k < 0 || k >= m.dof) throw std::out_of_range("elementLeverArm: index out of range");
  const int row = m.lever_row[id];
  if (row < 0) return 0.0;
  const Element& el = m.elements[id];
  const int o = m.offset[el.robot], n = m.robots[el.robot].model.dof();
  return k >= o && k < o + n ? m.elem_lever[static_cast<std::size_t>(row + k - o)] : 0.0;
}
double CollisionModel::elementDisplacementBound(int id, const Eigen::Ref<const VecX>& qa, const Eigen::Ref<const VecX>& qb) const {
  const Impl& m = *impl_;
  if (qa.size() != m.dof || qb.size() != m.dof)
    throw std::invalid_argument("elementDisplacementBound: expected " + std::to_string(m.dof) + " stacked joint values");
  if (id < 0 || id >= m.count()) throw std::out_of_range("elementDisplacementBound: element id out of range");
  return elementDelta(m, id, qb - qa);
}
double CollisionModel::maxExtent() const { return impl_->extent; }

double CollisionModel::displacementBound(const Eigen::Ref<const VecX>& qa, const Eigen::Ref<const VecX>& qb) const {
  const Impl& m = *impl_;
  if (qa.size() != m.dof || qb.size() != m.dof)
    throw std::invalid_argument("displacementBound: expected " + std::to_string(m.dof) + " stacked joint values");
  double D = 0.0;
  for (std::size_t r = 0; r < m.robots.size(); ++r) {
    const int o = m.offset[r], n = m.robots[r].model.dof();
    D = std::max(D, ((qb.segment(o, n) - qa.segment(o, n)).cwiseAbs().array() * m.lever.segment(o, n).array()).sum());
  }
  return D;
}

CollisionWorkspace::CollisionWorkspace(const CollisionModel& model) : impl_(std::make_unique<Impl>()) {
  initWorkspace(model.impl(), *impl_);
}
CollisionWorkspace::~CollisionWorkspace() = default;
CollisionWorkspace::CollisionWorkspace(CollisionWorkspace&&) noexcept = default;
CollisionWorkspace& CollisionWorkspace::operator=(CollisionWorkspace&&) noexcept = default;
const Pose& CollisionWorkspace::elementPose(int id) const { return impl_->T_world_element.at(id); }

void updateCollisionPoses(const CollisionModel& model, CollisionWorkspace& ws, const Eigen::Ref<const VecX>& q) {
  updatePoses(model.impl(), ws.impl(), q);
}

bool checkCollision(const CollisionModel& model, CollisionWorkspace& ws, const Eigen::Ref<const VecX>& q,
                    const CollisionRequest& request, CollisionResult& result) {
  return checkImpl(model.impl(), ws.impl(), q, request, result);
}

bool isCollisionFree(const CollisionModel& model, CollisionWorkspace& ws, const Eigen::Ref<const VecX>& q) {
  static const CollisionRequest kRequest;
  return !checkImpl(model.impl(), ws.impl(), q, kRequest, ws.impl().scratch);
}

double shapeDistance(const Shape& a, const Pose& T_world_a, const Shape& b, const Pose& T_world_b) {
  a.validate("shapeDistance");
  b.validate("shapeDistance");
  const GeometryPtr ga = makeGeometry(a), gb = makeGeometry(b);
  const Pose Ta = T_world_a * a.T_frame_shape, Tb = T_world_b * b.T_frame_shape;
  fcl::CollisionRequestd creq;
  fcl::CollisionResultd cres;
  if (fcl::collide(ga.get(), Ta, gb.get(), Tb, creq, cres) > 0) return 0.0;
  fcl::DistanceRequestd dreq;
  fcl::DistanceResultd dres;
  fcl::distance(ga.get(), Ta, gb.get(), Tb, dreq, dres);
  return std::max(dres.min_distance, 0.0);
}

bool shapesCollide(const Shape& a, const Pose& T_world_a, const Shape& b, const Pose& T_world_b) {
  a.validate("shapesCollide");
  b.validate("shapesCollide");
  const GeometryPtr ga = makeGeometry(a), gb = makeGeometry(b);
  fcl::CollisionRequestd creq;
  fcl::CollisionResultd cres;
  return fcl::collide(ga.get(), T_world_a * a.T_frame_shape, gb.get(), T_world_b * b.T_frame_shape, creq, cres) > 0;
}

bool checkMotion(const CollisionModel& model, CollisionWorkspace& ws, const Eigen::Ref<const VecX>& qa,
                 const Eigen::Ref<const VecX>& qb, const MotionRequest& request, MotionResult& result) {
  if (request.collision.object_pose)
    throw std::invalid_argument("checkMotion: CollisionRequest::object_pose is for single-state queries (checkCollision)");
  const ModelImpl& m = model.impl();
  WsImpl& w = ws.impl();
  result.valid = false;
  result.last_valid = 0.0;
  result.states_checked = 0;
  result.collision.clear();
  result.displacement_bound = model.displacementBound(qa, qb);
  const double D = result.displacement_bound;
  result.exact_queries = 0;
  if (request.resolution == MotionResolution::Certified) return certifiedMotion(m, w, qa, qb, request, result);

  if (request.resolution == MotionResolution::ConservativeAdvancement) {
    // The exact clearance d of each state; contact when d < margin + min_clearance, and the
    // next state is where the gap d − margin could first close.
    const double margin = std::max(0.0, request.collision.margin);
    CollisionRequest creq = request.collision;
    creq.distance = true;
    creq.stop_at_first = true;
    creq.margin = 0.0;
    if (creq.level == CheckLevel::Spheres || creq.level == CheckLevel::Broadphase) creq.level = CheckLevel::Cascade;
    // Two moving bodies close their gap at most twice as fast as one.
    const double f = (creq.self || creq.robot_robot || creq.object) ? 2.0 : 1.0;
    double t = 0.0;
    for (;;) {
      if (result.states_checked >= request.max_checks) return false;
      w.q_state = qa + t * (qb - qa);
      ++result.states_checked;
      checkImpl(m, w, w.q_state, creq, result.collision);
      if (result.collision.in_collision || result.collision.clearance < margin + request.min_clearance) {
        result.collision.in_collision = true;
        if (result.collision.pairs.empty()) result.collision.pairs.push_back(result.collision.closest);
        return false;
      }
      result.last_valid = t;
      if (t >= 1.0) break;
      t = D > 0.0 ? std::min(1.0, t + (result.collision.clearance - margin) / (f * D)) : 1.0;
    }
    result.valid = true;
    return true;
  }

  int n = 1;
  if (request.resolution == MotionResolution::FixedFraction) {
    if (!(request.fraction > 0.0)) throw std::invalid_argument("checkMotion: fraction must be > 0");
    n = std::max(1, static_cast<int>(std::ceil((qb - qa).norm() / (request.fraction * m.extent))));
  } else {
    if (!(request.max_displacement > 0.0)) throw std::invalid_argument("checkMotion: max_displacement must be > 0");
    n = std::max(1, static_cast<int>(std::ceil(D / request.max_displacement)));
  }
  if (n + 1 > request.max_checks) return false;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    w.q_state = qa + t * (qb - qa);
    ++result.states_checked;
    if (checkImpl(m, w, w.q_state, request.collision, result.collision)) return false;
    result.last_valid = t;
  }
  result.valid = true;
  return true;
}

}  // namespace coplan
