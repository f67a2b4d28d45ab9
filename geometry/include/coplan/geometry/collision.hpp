#pragma once
// Collision world over FCL with a bounding-sphere fast path (SPEC §4, thesis 2.42-2.43).
// CollisionModel: immutable, built once from a CollisionScene, shared between threads.
// CollisionWorkspace: per thread (link poses, sphere centres, FCL request/result buffers).
// FCL and assimp types stay inside the library (pimpl); see docs/collision.md.
//
// Configurations are stacked: q = [q_robot0; q_robot1; ...] in the order of scene.robots.
// Elements are what collides: each robot body j = 0..n ("instance/body"), each obstacle and the
// carried object; results name them by element id (CollisionModel::elementName).

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "coplan/geometry/bounding_spheres.hpp"
#include "coplan/geometry/kinematics.hpp"
#include "coplan/geometry/shapes.hpp"

namespace coplan {

/// Shapes of one body in its frame R_j; spheres given (e.g. from a spherized URDF) or, when
/// empty, computed with coveringSpheres. Given spheres are trusted to cover the shapes.
struct BodyGeometry {
  std::string name;  ///< element name is "<robot instance>/<name>"; default "base", "link<j>"
  std::vector<Shape> shapes;
  std::vector<BoundingSphere> spheres;
};

/// Collision geometry of a robot: bodies[0] is the base C0, bodies[j] the body C_j moved by
/// joint j (frame R_j of the RobotModel). bodies.size() == dof + 1.
struct RobotGeometry {
  std::vector<BodyGeometry> bodies;
  /// Same-robot body pairs never checked, by body name (robot file `allowed_self_collisions`,
  /// e.g. from an SRDF's disable_collisions). Adjacent bodies are never checked anyway.
  std::vector<std::pair<std::string, std::string>> allowed_pairs;
  /// true: allowed_pairs is the robot's complete list, so CollisionScene::allow_touching_at_zero
  /// does not apply to this robot (every other self pair is checked).
  bool self_pairs_listed = false;
};

/// The thesis's rod geometry (SPEC §6): body j (1..n-1) is a capsule from O_j to O_(j+1), body
/// n one from O_n to the grasp point, diameter `diameter_ratio` times the segment length;
/// zero-length segments give no shape; the base has none. Right for planar2/planar4/scara.
RobotGeometry rodGeometry(const RobotModel& model, double diameter_ratio = 0.05);

struct RobotInstance {
  std::string name;  ///< instance name, unique in the scene
  RobotModel model;  ///< base pose: model.T_world_base
  RobotGeometry geometry;
};

struct Obstacle {
  std::string name;
  Pose T_world_obstacle = Pose::Identity();
  std::vector<Shape> shapes;  ///< in the obstacle frame
  std::vector<BoundingSphere> spheres;  ///< optional, obstacle frame
};

/// Object rigidly held by `robot` at its grasp point: W_T_object = W_T_PS (object_T_grasp)^-1 [2.50].
struct CarriedObject {
  std::string name = "object";
  std::vector<Shape> shapes;  ///< object frame
  std::vector<BoundingSphere> spheres;
  std::string robot;  ///< instance name of the carrying robot
  Pose T_object_grasp = Pose::Identity();
};

struct CollisionScene {
  std::vector<RobotInstance> robots;
  std::vector<Obstacle> obstacles;
  std::optional<CarriedObject> object;
  /// Pairs never checked, by element name; a robot instance name stands for all its bodies.
  std::vector<std::pair<std::string, std::string>> allowed_pairs;
  /// Also allow same-robot body pairs that collide at the zero configuration (clamped into the
  /// joint limits): links that touch by construction. Adjacent bodies are always allowed, and so
  /// is the carried object against the carrying robot's last body.
  bool allow_touching_at_zero = true;
  SphereCoverOptions sphere_options;
  /// From this many obstacles on, certified motion checks visit only the obstacles near each
  /// moving element (a static FCL tree of the obstacles' bounding spheres) instead of every
  /// pair; the answers are the same (docs/collision.md). Tests set it high to compare.
  int obstacle_broadphase_from = 64;
};

enum class CheckLevel {
  Spheres,     ///< bounding spheres only: conservative, may report a false collision
  Cascade,     ///< spheres, then exact FCL for the pairs whose spheres overlap (exact answer)
  Exact,       ///< exact FCL on every pair, no sphere test (reference)
  Broadphase,  ///< plain FCL: DynamicAABBTree broadphase managers, no sphere level (reference)
};
const char* toString(CheckLevel level);

struct CollisionRequest {
  CheckLevel level = CheckLevel::Cascade;
  bool self = true;         ///< bodies of the same robot
  bool environment = true;  ///< robots vs obstacles
  bool robot_robot = true;  ///< bodies of different robots
  bool object = true;       ///< carried object vs robots and obstacles
  bool stop_at_first = true;  ///< stop at the first colliding pair
  /// Also compute the clearance and the closest pair (exact distance, branch and bound on the
  /// sphere lower bounds). Ignored for CheckLevel::Spheres and Broadphase.
  bool distance = false;
  /// Security margin (m): pairs closer than this count as colliding (uses distance queries).
  double margin = 0.0;
  /// checkCollision only: when set, the carried object is placed at this world pose
  /// (W_T_object) instead of from its carrier's grasp point, e.g. the planned pose of an object
  /// several robots carry (ball grasps do not fix it). Read at each query, so it may point at a
  /// pose that changes between queries. checkMotion refuses it (its displacement bounds move
  /// the object with its carrier). Ignored when the scene has no carried object.
  const Pose* object_pose = nullptr;
};

struct ElementPair {
  int a = -1, b = -1;  ///< element ids
};

struct CollisionResult {
  bool in_collision = false;
  std::vector<ElementPair> pairs;  ///< colliding pairs (one when stop_at_first)
  /// Minimum distance over the checked pairs (m); 0 when in collision; +inf if not requested.
  double clearance = std::numeric_limits<double>::infinity();
  ElementPair closest;  ///< pair realising the clearance (or a colliding pair)
  Vec3 p_world_a = Vec3::Zero(), p_world_b = Vec3::Zero();  ///< closest points (distance query)
  int sphere_tests = 0;  ///< sphere-pair tests done
  int exact_tests = 0;   ///< FCL shape-pair queries done
  void clear();          ///< keeps the capacity of `pairs`
};

class CollisionModel {
 public:
  /// Builds FCL geometry and spheres, resolves allowed pairs. Throws ModelError naming
  /// `source` and the element: duplicate or empty names, unknown carrying robot or allowed-pair
  /// name, geometry body count != dof + 1, invalid shapes or robot models.
  explicit CollisionModel(const CollisionScene& scene, const std::string& source = "<scene>");
  ~CollisionModel();
  CollisionModel(CollisionModel&&) noexcept;
  CollisionModel& operator=(CollisionModel&&) noexcept;

  int robotCount() const;
  const RobotModel& robot(int i) const;
  const std::string& robotName(int i) const;
  int robotOffset(int i) const;  ///< index of the robot's first joint in the stacked q
  int dof() const;               ///< total stacked dof

  int elementCount() const;
  const std::string& elementName(int id) const;
  int findElement(const std::string& name) const;  ///< -1 when unknown
  std::vector<BoundingSphere> elementSpheres(int id) const;  ///< element frame (copy; not for hot paths)
  bool isAllowed(int a, int b) const;
  std::vector<std::pair<std::string, std::string>> allowedPairNames() const;

  /// Lever arm R_k per stacked joint (m; 1 for prismatic joints): an upper bound, over all
  /// configurations, of the distance from joint k's axis of any point of the bodies it moves
  /// (and of the carried object). Any point moves at most sum_k |dq_k| R_k along a
  /// joint-space segment (docs/collision.md).
  const VecX& leverArms() const;
  /// max over robots of sum_k |qb_k - qa_k| R_k (m).
  double displacementBound(const Eigen::Ref<const VecX>& qa, const Eigen::Ref<const VecX>& qb) const;
  /// Euclidean length of the joint box (OMPL's maximum extent of a real-vector space).
  double maxExtent() const;

  /// Per-body lever arm R_kj (m; 1 for a prismatic joint k): an upper bound, over all
  /// configurations, of the distance from stacked joint k's axis of any point of element `id`'s
  /// sphere cover (which contains its geometry). 0 when joint k does not move the element
  /// (other robots' joints, joints after the body, obstacles, the base). The carried object
  /// counts as part of its carrier's last body: both share one row. docs/collision.md.
  double elementLeverArm(int id, int k) const;
  /// Upper bound of the path length of any point of element `id` along the straight segment
  /// qa -> qb: sum_k |qb_k - qa_k| R_k,id (m; 0 for obstacles).
  double elementDisplacementBound(int id, const Eigen::Ref<const VecX>& qa, const Eigen::Ref<const VecX>& qb) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Per-thread scratch for one CollisionModel: use it only with the model it was built from
/// (checked; std::invalid_argument otherwise), and keep that model alive and in place.
class CollisionWorkspace {
 public:
  explicit CollisionWorkspace(const CollisionModel& model);
  ~CollisionWorkspace();
  CollisionWorkspace(CollisionWorkspace&&) noexcept;
  CollisionWorkspace& operator=(CollisionWorkspace&&) noexcept;

  /// World pose of an element after the last query.
  const Pose& elementPose(int id) const;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Computes every element's world pose and sphere centres for stacked configuration q.
void updateCollisionPoses(const CollisionModel& model, CollisionWorkspace& ws, const Eigen::Ref<const VecX>& q);

/// Collision (and optionally distance) query at q. Returns result.in_collision. Allocation
/// free on the sphere path once result.pairs has capacity (the workspace's FCL buffers are
/// reused). Throws std::invalid_argument for a wrong size of q.
bool checkCollision(const CollisionModel& model, CollisionWorkspace& ws, const Eigen::Ref<const VecX>& q,
                    const CollisionRequest& request, CollisionResult& result);

/// Cascade, all pair classes, stop at first: true when q is collision-free.
bool isCollisionFree(const CollisionModel& model, CollisionWorkspace& ws, const Eigen::Ref<const VecX>& q);

enum class MotionResolution {
  FixedFraction,      ///< OMPL-like: step = fraction * maxExtent() in joint space
  DisplacementBound,  ///< step such that no point moves more than max_displacement (m)
  ConservativeAdvancement,  ///< steps from exact clearance: continuous check, no gap skipped
  /// Certified (continuous) check, steps from per-pair clearance lower bounds (sphere level,
  /// exact FCL distance only where needed) and per-body displacement bounds; coarse to fine.
  Certified,
};
const char* toString(MotionResolution r);

struct MotionRequest {
  MotionResolution resolution = MotionResolution::DisplacementBound;
  double fraction = 0.01;          ///< FixedFraction: OMPL's longest valid segment fraction
  double max_displacement = 0.01;  ///< DisplacementBound: clearance c (m) that is never skipped
  /// ConservativeAdvancement, Certified: closer than this (plus collision.margin) counts as
  /// contact (m)
  double min_clearance = 1e-4;
  int max_checks = 100000;         ///< give up (report invalid) beyond this many states
  /// Certified: the exact FCL distance of a pair is computed only when its sphere-level bound
  /// is below contact or within `refine_gap` (m) of what the interval needs; otherwise the
  /// interval is split on the sphere bound alone (both are sound; this trades checks for cost).
  double refine_gap = 0.005;
  /// Certified, for the consecutive chords of one path (each call's qa equal to the previous
  /// call's qb, same workspace and request): a successful chord's end becomes an anchor state
  /// with a clearance bound per pair; a following chord is accepted without new states while
  /// its displacement bounds, summed since the anchor, stay below every pair's clearance there
  /// (no point can have moved farther than that along the path), else it is checked as usual.
  bool chain = false;
  /// Pair classes and level of each state check; for Certified only the pair classes and
  /// `margin` are used (the certified check has its own hierarchy).
  CollisionRequest collision;
};

struct MotionResult {
  bool valid = false;
  double last_valid = 0.0;    ///< fraction in [0, 1] of the segment known valid
  int states_checked = 0;
  int exact_queries = 0;      ///< Certified: FCL distance queries
  double displacement_bound = 0.0;  ///< of the whole segment (m)
  CollisionResult collision;  ///< of the first colliding state
};

/// Exact distance between two shapes placed in the world (m; 0 when they overlap) and the
/// collision test, straight on FCL. Builds FCL geometry per call: for tests and reports only.
double shapeDistance(const Shape& a, const Pose& T_world_a, const Shape& b, const Pose& T_world_b);
bool shapesCollide(const Shape& a, const Pose& T_world_a, const Shape& b, const Pose& T_world_b);

/// Checks the straight joint-space segment qa -> qb (endpoints included).
///
/// MotionResolution::Certified (the planner's default; also usable for verification):
///   returns true only when the whole closed segment is proven to keep every checked pair
///   (request.collision's pair classes) farther apart than collision.margin + min_clearance.
///   Intervals [t-h, t+h] around checked states q(t) are certified when, for every pair,
///   (delta_a + delta_b) h < d_ab - margin - min_clearance, with delta the per-body
///   displacement bounds (elementDisplacementBound) and d_ab a lower bound of the pair's
///   distance at q(t) (element bound, sphere level, exact FCL distance); otherwise the interval
///   is split. Midpoints first (breadth first), so colliding segments fail fast. A state closer
///   than margin + min_clearance (or in collision) makes the segment invalid, with the pair in
///   result.collision and result.last_valid the end of the certified prefix from qa (a checked
///   state). More than max_checks states: invalid (result.collision.in_collision false).
///   Allocation free once the workspace's queues have grown.
/// Other resolutions check discrete states from qa onwards (docs/collision.md).
bool checkMotion(const CollisionModel& model, CollisionWorkspace& ws, const Eigen::Ref<const VecX>& qa,
                 const Eigen::Ref<const VecX>& qb, const MotionRequest& request, MotionResult& result);

}  // namespace coplan
