// Per-configuration collision check time: sphere level alone, the cascade, exact FCL on every
// pair and plain FCL (broadphase manager), free and colliding configurations separately.
// Scenes: planar4 (rod capsules, SPEC §6.2) among 30 seeded random obstacles, one of them a mesh;
// the Panda (arm, hand, fingers) in scenes/panda_cluttered.yaml (table, shelf, 36 objects,
// carried box). 500 seeded random configurations of each class (classified by the exact cascade).
#include <benchmark/benchmark.h>

#include <random>

#include "coplan/geometry/collision.hpp"
#include "coplan/geometry/kinematics.hpp"
#include "coplan/geometry/scene.hpp"
#include "coplan/geometry/mesh.hpp"

namespace {

using namespace coplan;

RobotModel planar4() {
  RobotModel m;
  m.name = "planar4";
  const double d[4] = {0, 1, 1, 1};
  for (int j = 0; j < 4; ++j) {
    Joint J;
    J.name = "j" + std::to_string(j + 1);
    J.d = d[j];
    J.limits = {j == 0 ? 0.0 : -M_PI / 2, j == 0 ? M_PI : 3 * M_PI / 2, 1.0, 1.0, 1.0, 10.0};
    J.inertial = Inertial::slenderRod(1.0, Vec3::Zero(), Vec3(j < 3 ? 1.0 : 0.2, 0, 0));
    m.joints.push_back(J);
  }
  m.T_flange_tool.translation() = Vec3(0.2, 0, 0);
  return m;
}

// 500 free and 500 colliding configurations of the model's first robot, uniform in its limits.
void sampleConfigurations(const CollisionModel& model, unsigned seed, std::vector<VecX>& free,
                          std::vector<VecX>& colliding) {
  CollisionWorkspace ws(model);
  std::mt19937 rng(seed);
  const RobotModel& m = model.robot(0);
  while (free.size() < 500 || colliding.size() < 500) {
    VecX q(m.dof());
    for (int j = 0; j < m.dof(); ++j)
      q[j] = std::uniform_real_distribution<double>(m.joints[j].limits.q_min, m.joints[j].limits.q_max)(rng);
    auto& bucket = isCollisionFree(model, ws, q) ? free : colliding;
    if (bucket.size() < 500) bucket.push_back(q);
  }
}

struct Fixture {
  CollisionModel model;
  std::vector<VecX> free, colliding;
  static CollisionScene scene() {
    CollisionScene s;
    const RobotModel arm = planar4();
    s.robots.push_back({"arm", arm, rodGeometry(arm)});
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> pos(-3.2, 3.2), size(0.05, 0.3), ang(-M_PI, M_PI);
    for (int i = 0; i < 30; ++i) {
      Vec3 p(pos(rng), std::abs(pos(rng)), std::uniform_real_distribution<double>(-0.3, 0.3)(rng));
      if (p.head<2>().norm() < 0.5) p.x() += 1.0;  // keep the base free
      const Pose T = makePose(rotationFromRpy(ang(rng), ang(rng), ang(rng)), p);
      Shape shape = i % 3 == 0   ? Shape::box(Vec3(size(rng), size(rng), size(rng)))
                    : i % 3 == 1 ? Shape::cylinder(size(rng), 2 * size(rng))
                                 : Shape::sphere(size(rng));
      if (i == 29) shape = Shape::fromMesh(std::make_shared<TriangleMesh>(makeCylinderMesh(0.15, 0.4, 32)));
      s.obstacles.push_back({"obstacle" + std::to_string(i), T, {shape}, {}});
    }
    return s;
  }
  Fixture() : model(scene()) { sampleConfigurations(model, 7, free, colliding); }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

// state.range(0): CheckLevel; state.range(1): 0 free, 1 colliding configurations.
void runChecks(benchmark::State& state, const CollisionModel& model, const std::vector<VecX>& free,
               const std::vector<VecX>& colliding, const std::string& label) {
  const auto level = static_cast<CheckLevel>(state.range(0));
  const auto& qs = state.range(1) ? colliding : free;
  CollisionWorkspace ws(model);
  CollisionRequest req;
  req.level = level;
  CollisionResult res;
  res.pairs.reserve(64);
  std::size_t i = 0, hits = 0;
  for (auto _ : state) {
    hits += checkCollision(model, ws, qs[i], req, res);
    i = (i + 1) % qs.size();
  }
  state.SetLabel(label + toString(level) + (state.range(1) ? "/colliding" : "/free"));
  state.counters["reported_colliding"] = benchmark::Counter(static_cast<double>(hits) / state.iterations());
}

void BM_Check(benchmark::State& state) {
  const Fixture& f = fixture();
  runChecks(state, f.model, f.free, f.colliding, "");
}
BENCHMARK(BM_Check)->ArgsProduct({{0, 1, 2, 3}, {0, 1}});

struct PandaFixture {
  Scene scene = loadScene(std::string(COPLAN_SOURCE_DIR) + "/scenes/panda_cluttered.yaml");
  CollisionModel model{scene.collision, scene.source};
  std::vector<VecX> free, colliding;
  PandaFixture() { sampleConfigurations(model, 11, free, colliding); }
};

const PandaFixture& pandaFixture() {
  static const PandaFixture f;
  return f;
}

void BM_PandaCluttered(benchmark::State& state) {
  const PandaFixture& f = pandaFixture();
  runChecks(state, f.model, f.free, f.colliding, "panda_cluttered ");
}
// Levels: 0 Spheres, 1 Cascade, 3 Broadphase (plain FCL); then 2 Exact for reference.
BENCHMARK(BM_PandaCluttered)->ArgsProduct({{0, 1, 3, 2}, {0, 1}});

// Certified motion checks (the planner's default motion validator) on panda_cluttered: 200
// seeded segments between free configurations at most 1 rad apart (coplan's default range),
// about half of them colliding. Time per segment; states per segment as a counter.
void BM_PandaCertifiedMotion(benchmark::State& state) {
  const PandaFixture& f = pandaFixture();
  std::vector<std::pair<VecX, VecX>> segs;
  std::mt19937 rng(3);
  for (std::size_t i = 0; segs.size() < 200; ++i) {
    const VecX& a = f.free[i % f.free.size()];
    VecX d(a.size());
    for (int j = 0; j < d.size(); ++j) d[j] = std::normal_distribution<double>(0.0, 1.0)(rng);
    const VecX b = a + d.normalized() * std::uniform_real_distribution<double>(0.1, 1.0)(rng);
    if (withinLimits(f.model.robot(0), b)) segs.emplace_back(a, b);
  }
  CollisionWorkspace ws(f.model);
  MotionRequest req;
  req.resolution = MotionResolution::Certified;
  req.collision.stop_at_first = true;
  MotionResult res;
  std::size_t i = 0;
  long states = 0, valid = 0;
  for (auto _ : state) {
    valid += checkMotion(f.model, ws, segs[i].first, segs[i].second, req, res);
    states += res.states_checked;
    i = (i + 1) % segs.size();
  }
  state.counters["states_per_segment"] = static_cast<double>(states) / state.iterations();
  state.counters["valid_fraction"] = static_cast<double>(valid) / state.iterations();
  state.counters["us_per_state"] =
      benchmark::Counter(static_cast<double>(states), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PandaCertifiedMotion)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
