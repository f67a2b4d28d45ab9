// Time law + verification of a 5 s, 7-axis trajectory at 1 kHz (issue 6): the Panda of the
// default scene (scenes/panda_table_shelf.yaml, 1 kg box as payload) along the path RRTConnect
// plans there (seed 1, simplified), trapezoid law with blends stretched to exactly 5 s, 5001
// samples.
//   BM_TimeLawAndVerify/0: limits + Newton-Euler torques (no collision checking)
//   BM_TimeLawAndVerify/1: the same plus the exact continuous collision check
//   BM_TimeLawAndVerify/2: the same plus the minimum-clearance report (an exact distance query
//                          every 10 ms of motion, VerifyOptions' default, as plan-and-verify)
//
//   bench_verification [--benchmark_min_time=0.5]

#include <benchmark/benchmark.h>

#include <string>

#include "coplan/geometry/scene.hpp"
#include "coplan/planner/pipeline.hpp"
#include "coplan/planner/scene_request.hpp"

namespace {

using namespace coplan;
using namespace coplan::planner;

struct Fixture {
  Fixture()
      : scene(loadScene(std::string(COPLAN_SOURCE_DIR) + "/scenes/panda_table_shelf.yaml")),
        model(scene.collision, scene.source),
        dynamics(model, scenePayloads(scene, model)) {
    const PlanRequest req = planRequestFromScene(scene, model);
    const PlanResult path = plan(model, req.planning);
    timing.law = TimeLaw::Trapezoid;
    timing.path = PathMode::Blend;
    timing.limits = stackedKinematicLimits(model);
    timing.waypoints = path.waypoints;
  }
  Scene scene;
  CollisionModel model;
  NewtonEulerDynamics dynamics;
  TimingRequest timing;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_TimeLawAndVerify(benchmark::State& state) {
  Fixture& f = fixture();
  VerifyOptions opt;
  opt.check_collision = state.range(0) != 0;
  opt.clearance_period = state.range(0) == 2 ? 0.01 : 0.0;  // 0: no distance queries (verdict only)
  opt.keep_samples = false;
  int samples = 0;
  bool verified = true;
  for (auto _ : state) {
    const Trajectory raw = parameterize(f.timing);
    const Trajectory tr = raw.timeScaled(5.0 / raw.duration());
    const VerificationReport rep = verify(f.model, &f.dynamics, tr, opt);
    samples = rep.sample_count;
    verified = verified && rep.verdict == Verdict::Verified;
    benchmark::DoNotOptimize(rep.criteria.quadratic_effort);
  }
  state.counters["samples"] = samples;
  state.counters["verified"] = verified ? 1 : 0;
  state.SetLabel(opt.check_collision ? (opt.clearance_period > 0.0 ? "limits+torques+collision+clearance"
                                                                  : "limits+torques+collision")
                                     : "limits+torques");
}
BENCHMARK(BM_TimeLawAndVerify)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
