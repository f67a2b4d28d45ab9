#pragma once
// Planner benchmarks with ompl::tools::Benchmark over the OMPL problem of plan() (ompl_setup.hpp):
// standard OMPL .log files (ompl_benchmark_statistics → Planner Arena database) with, per run,
// trajectory-level properties: after each solved run the returned (simplified) path is time
// parameterised, verified, retimed (pipeline pieces) and re-checked with a continuous check on
// the exact geometry. docs/benchmarking.md lists the properties and the sharding rule.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "coplan/geometry/scene.hpp"
#include "coplan/planner/pipeline.hpp"

namespace coplan::planner {

struct BenchmarkOptions {
  std::vector<std::string> planners = {"RRTConnect"};  ///< plannerNames(); each may be "NAME:param=v,..."
  int runs = 10;               ///< runs per planner (in this shard: see shardRunCount)
  double time_limit = 1.0;     ///< s per run
  double memory_limit = 4096;  ///< MB per run (OMPL's Benchmark::Request::maxMem)
  std::uint32_t seed = 1;      ///< ompl::RNG::setSeed before the experiment (0: OMPL's own)
  bool simplify = true;        ///< OMPL's SimpleSetup::simplifySolution after each solved run; a result failing check() is reverted
  MotionCheck motion_check = MotionCheck::Certified;
  double clearance = 0.01;     ///< m, DisplacementBound step (PlanningRequest::clearance)
  double resolution = 0.01;    ///< FixedResolution fraction (OMPL's default 1 %)
  bool trajectory = true;      ///< time law + verification + retiming per solved run
  TimeLaw law = TimeLaw::Trapezoid;
  PathMode path = PathMode::Blend;  ///< falls back to PointToPoint on collision, as planAndVerify
  VerifyOptions verify;        ///< sample rate, clearance, ...
  bool retime = true;
  /// Re-check of every returned path segment on the exact geometry (Cascade level): with
  /// ConservativeAdvancement and with DisplacementBound at clearance / recheck_factor.
  bool recheck = true;
  double recheck_factor = 10.0;
  bool ompl_log = false;       ///< OMPL's own console messages
  /// Called with one line per run ("run 3/10 RRTConnect: solved 0.0021 s, verified; elapsed 1.2 s").
  std::function<void(const std::string&)> progress;
  void validate() const;  ///< throws std::invalid_argument
};

struct BenchmarkRun {
  std::string planner;
  bool solved = false;        ///< exact solution
  double time = 0.0;          ///< s, OMPL "time REAL"
  bool verified = false;
  double duration = 0.0;      ///< s, final trajectory
  bool recheck_collision = false;  ///< some segment collides under ConservativeAdvancement
  bool fine_collision = false;     ///< some segment collides at the 10× finer DisplacementBound
  bool simplification_reverted = false;  ///< OMPL's simplified path failed check(): the planner's path is kept
};

struct BenchmarkResult {
  std::string experiment;
  std::string log_path;       ///< "" when nothing was written
  std::vector<BenchmarkRun> runs;
  std::string skipped;        ///< non-empty: the problem was not run (invalid start or goal) and why
};

/// Runs `options.planners` × `runs` on the scene's task (its robots' joint start and goal;
/// payload from the carried object) and writes `log_path` (directories must exist;
/// "" writes nothing) with Benchmark::saveResultsToFile. Experiment name `experiment`;
/// experiment properties "family STRING" and "problem STRING". A start or goal in collision,
/// closer than c/2 to an obstacle (with DisplacementBound) or outside the limits, or a task without
/// joint goals, skips the problem (result.skipped says why). Throws std::invalid_argument on
/// misuse (unknown planner or parameter, runs < 1).
BenchmarkResult runBenchmark(const Scene& scene, const std::string& experiment, const std::string& family,
                             int runs, const std::string& log_path, const BenchmarkOptions& options);

/// Sharding rule: the campaign's work units are (problem p, run r), u = p × runs + r, and shard
/// i of n takes the units with u mod n == i. Returns how many runs of problem p shard i gets.
int shardRunCount(int problem, int runs, int shard_index, int shard_count);

/// Extra run property keys written by runBenchmark (OMPL "name TYPE" form), in order.
const std::vector<std::string>& benchmarkRunProperties();

}  // namespace coplan::planner
