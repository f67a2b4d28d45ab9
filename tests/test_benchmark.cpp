// Benchmark runs: sharding partitions the work units, every planner of plannerNames() can be
// allocated for a SimpleSetup, a tiny campaign (2 planners × 2 runs on narrow_passage) writes
// an OMPL log with the extra run properties, and ompl_benchmark_statistics (when installed)
// turns it into a database with tables experiments/runs and those properties as columns.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include <unistd.h>

#include "coplan/geometry/moveit_import.hpp"
#include "coplan/geometry/scene.hpp"
#include "coplan/planner/benchmark.hpp"
#include "coplan/planner/ompl_setup.hpp"
#include "shared_dir.hpp"
#include "time_scale.hpp"

namespace coplan::planner {
namespace {

namespace fs = std::filesystem;

std::string src(const std::string& rel) { return std::string(COPLAN_SOURCE_DIR) + "/" + rel; }

bool onPath(const std::string& tool) {
  return std::system(("command -v " + tool + " > /dev/null 2>&1").c_str()) == 0;
}

fs::path tempDir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("coplan_bench_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Benchmark, ShardsPartitionTheWorkUnits) {
  for (int shards : {1, 2, 3, 7}) {
    for (int runs : {1, 4, 10}) {
      int total = 0;
      for (int p = 0; p < 5; ++p) {
        int per_problem = 0;
        for (int i = 0; i < shards; ++i) per_problem += shardRunCount(p, runs, i, shards);
        EXPECT_EQ(per_problem, runs) << "shards " << shards << " runs " << runs << " problem " << p;
        total += per_problem;
      }
      EXPECT_EQ(total, 5 * runs);
    }
  }
  // 1 run per problem, 2 shards: problems alternate.
  EXPECT_EQ(shardRunCount(0, 1, 0, 2), 1);
  EXPECT_EQ(shardRunCount(1, 1, 0, 2), 0);
  EXPECT_EQ(shardRunCount(1, 1, 1, 2), 1);
  EXPECT_THROW(shardRunCount(0, 1, 2, 2), std::invalid_argument);
}

TEST(Benchmark, EveryPlannerNameAllocatesOnASimpleSetup) {
  const Scene s = loadScene(src("scenes/planar2_thesis.yaml"));
  const CollisionModel model(s.collision, s.source);
  PlanningRequest req;
  req.start = s.start();
  req.goal = *s.goalJoints();
  for (const std::string& name : plannerNames()) {
    SCOPED_TRACE(name);
    req.planner = name;
    EXPECT_NO_THROW(OmplProblem(model, req));  // allocates through makeOmplPlanner
  }
  req.planner = "RRTConnect";
  req.params = {{"range", "0.5"}};
  EXPECT_NO_THROW(OmplProblem(model, req));
  req.params = {{"no_such_param", "1"}};
  EXPECT_THROW(OmplProblem(model, req), std::invalid_argument);
  req.params.clear();
  req.planner = "NoSuchPlanner";
  EXPECT_THROW(OmplProblem(model, req), std::invalid_argument);
  req.planner = "RRTConnect";
  req.use_pose_goal = true;
  EXPECT_THROW(OmplProblem(model, req), std::invalid_argument);
}

TEST(Benchmark, OptionsAreValidated) {
  BenchmarkOptions o;
  EXPECT_NO_THROW(o.validate());
  o.planners = {"RRTConnect", "Nope"};
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.planners = {};
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = BenchmarkOptions{};
  o.time_limit = 0.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = BenchmarkOptions{};
  o.recheck_factor = 0.5;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

std::string readAll(const fs::path& p) {
  std::ifstream f(p);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(Benchmark, TinyCampaignWritesAnOmplLogThatConvertsToADatabase) {
  const Scene s = loadScene(src("scenes/narrow_passage.yaml"));
  const fs::path dir = tempDir("tiny");
  const fs::path log = dir / "narrow_passage.log";
  BenchmarkOptions o;
  o.planners = {"RRTConnect", "BiEST"};
  o.time_limit = 1.5;
  o.seed = 3;
  o.verify.sample_rate = 200.0;
  int lines = 0;
  o.progress = [&](const std::string& line) {
    ++lines;
    EXPECT_NE(line.find("run " + std::to_string(lines) + "/4"), std::string::npos) << line;
  };
  const BenchmarkResult r = runBenchmark(s, "bundled/narrow_passage", "bundled", 2, log.string(), o);
  EXPECT_TRUE(r.skipped.empty()) << r.skipped;
  ASSERT_EQ(r.runs.size(), 4u);
  EXPECT_EQ(lines, 4);
  int solved = 0;
  for (const BenchmarkRun& run : r.runs) {
    if (!run.solved) continue;
    ++solved;
    EXPECT_GT(run.duration, 0.0);
    EXPECT_FALSE(run.recheck_collision) << run.planner;
    EXPECT_FALSE(run.fine_collision) << run.planner;
  }
  EXPECT_GE(solved, 1);
  ASSERT_TRUE(fs::exists(log));
  const std::string text = readAll(log);
  EXPECT_NE(text.find("Experiment bundled/narrow_passage"), std::string::npos);
  EXPECT_NE(text.find("family STRING = bundled"), std::string::npos);
  for (const std::string& key : benchmarkRunProperties()) EXPECT_NE(text.find(key), std::string::npos) << key;
  EXPECT_NE(text.find("2 runs"), std::string::npos);

  if (!onPath("ompl_benchmark_statistics") || !onPath("python3"))
    GTEST_SKIP() << "ompl_benchmark_statistics or python3 not installed (apt-get install ompl-demos)";
  const fs::path db = dir / "out.db";
  ASSERT_EQ(std::system(("ompl_benchmark_statistics " + log.string() + " -d " + db.string() + " > /dev/null").c_str()), 0);
  ASSERT_TRUE(fs::exists(db));
  const fs::path py = dir / "check.py";
  {
    std::ofstream f(py);
    f << "import sqlite3, sys\n"
         "c = sqlite3.connect(sys.argv[1])\n"
         "tables = {r[0] for r in c.execute(\"select name from sqlite_master where type='table'\")}\n"
         "assert {'experiments', 'runs'} <= tables, tables\n"
         "cols = {r[1] for r in c.execute('pragma table_info(runs)')}\n"
         "need = {'trajectory_duration', 'verified', 'retime_factor', 'peak_torque_ratio', 'min_clearance',\n"
         "        'collision_checks', 'recheck_collision', 'time', 'solved'}\n"
         "assert need <= cols, need - cols\n"
         "n = c.execute('select count(*) from runs').fetchone()[0]\n"
         "assert n == 4, n\n"
         "exp = c.execute('select name, family from experiments').fetchall()\n"
         "assert exp == [('bundled/narrow_passage', 'bundled')], exp\n"
         "ok = c.execute('select count(*) from runs where solved = 1 and trajectory_duration > 0 and collision_checks > 0').fetchone()[0]\n"
         "assert ok >= 1, ok\n";
  }
  EXPECT_EQ(std::system(("python3 " + py.string() + " " + db.string()).c_str()), 0);
  fs::remove_all(dir);
}

// OMPL 1.5's simplifier ends with PathGeometric::checkAndRepair, which leaves a random sample in
// the path when a segment fails a re-check and no repair is found. On MotionBenchMaker
// box_panda/0011 with this seed, run 1's simplified path went through the box's side (both
// re-checks flagged it) before the benchmark kept the planner's path in that case. Every
// returned path must pass both re-checks. (Since session 8's changes to the certified check this
// case no longer reaches the guard; the next test does.)
// MotionBenchMaker Panda problem `number` of `family` (scene and request), or nothing when the
// shared problems are not there.
std::optional<Scene> mbmPanda(const std::string& family, int number) {
  const fs::path fam = test::sharedDir() / "benchmarks/motionbenchmaker/panda" / family;
  char scene[32], request[32];
  std::snprintf(scene, sizeof scene, "scene%04d.yaml", number);
  std::snprintf(request, sizeof request, "request%04d.yaml", number);
  if (!fs::exists(fam / scene)) return std::nullopt;
  return importMoveItScene((fam / scene).string(), (fam / request).string());
}

TEST(Benchmark, ReturnedPathsPassTheirChecksAfterSimplification) {
  const std::optional<Scene> problem = mbmPanda("box_panda", 11);
  if (!problem) GTEST_SKIP() << "no MotionBenchMaker problems at " << test::sharedDir();
  const Scene& s = *problem;
  const fs::path dir = tempDir("simplify");
  const fs::path log = dir / "box_panda__0011.log";
  BenchmarkOptions o;
  o.planners = {"RRTConnect:range=0"};  // OMPL's own default range, as in that campaign
  o.seed = 197976;  // the campaign seed of that problem (1 + 7919 * 25) in a table_pick + box run
  o.time_limit = 1.0 * test::timeScale();  // the campaign's 1 s (sanitizer builds: scaled)
  o.trajectory = false;
  const BenchmarkResult r = runBenchmark(s, "box_panda/0011", "box_panda", 3, log.string(), o);
  ASSERT_EQ(r.runs.size(), 3u);
  int solved = 0, reverted = 0;
  for (const BenchmarkRun& run : r.runs) {
    if (!run.solved) continue;
    ++solved;
    reverted += run.simplification_reverted;
    EXPECT_FALSE(run.recheck_collision);
    EXPECT_FALSE(run.fine_collision);
  }
  EXPECT_GE(solved, 2);
  const std::string text = readAll(log);
  EXPECT_NE(text.find("simplification reverted BOOLEAN"), std::string::npos);
  std::printf("solved %d of 3, simplification reverted in %d\n", solved, reverted);
  fs::remove_all(dir);
}

// The values of one run property in an OMPL benchmark log, one per run ("" if absent).
std::vector<std::string> runColumn(const std::string& text, const std::string& property) {
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> out;
  while (std::getline(in, line)) {
    if (line.find(" properties for each run") == std::string::npos) continue;
    const int n = std::stoi(line);
    int col = -1;
    for (int i = 0; i < n && std::getline(in, line); ++i)
      if (line == property) col = i;
    std::getline(in, line);  // "N runs"
    const int runs = std::stoi(line);
    for (int r = 0; r < runs && std::getline(in, line); ++r) {
      std::vector<std::string> v;
      std::istringstream cells(line);
      for (std::string c; std::getline(cells, c, ';');) {
        const std::size_t b = c.find_first_not_of(' ');
        v.push_back(b == std::string::npos ? "" : c.substr(b));
      }
      out.push_back(col >= 0 && col < static_cast<int>(v.size()) ? v[static_cast<std::size_t>(col)] : "");
    }
    break;
  }
  return out;
}

// The guard itself: with OMPL's discrete validator on bookshelf_small/0013 and this seed (found
// by a search over seeds, one process each as here), OMPL's simplifier returns a path that
// fails PathGeometric::check() in one of two runs; the benchmark must return the planner's path
// instead, say so, and that path must pass check(). If a change of the planner or of the
// validity checker moves the case, find another (problem, seed) whose simplified path fails
// check().
TEST(Benchmark, SimplifiedPathsFailingCheckAreReplacedByThePlannersPath) {
  const std::optional<Scene> problem = mbmPanda("bookshelf_small_panda", 13);
  if (!problem) GTEST_SKIP() << "no MotionBenchMaker problems at " << test::sharedDir();
  const Scene& s = *problem;
  const fs::path dir = tempDir("simplify_guard");
  const fs::path log = dir / "bookshelf_small_panda__0013.log";
  BenchmarkOptions o;
  o.planners = {"RRTConnect"};
  o.motion_check = MotionCheck::FixedResolution;
  o.seed = 4;
  o.time_limit = 1.0 * test::timeScale();
  o.trajectory = false;
  const BenchmarkResult r = runBenchmark(s, "bookshelf_small_panda/0013", "bookshelf_small_panda", 2, log.string(), o);
  ASSERT_EQ(r.runs.size(), 2u);
  int reverted = 0;
  for (const BenchmarkRun& run : r.runs) reverted += run.solved && run.simplification_reverted;
  EXPECT_GE(reverted, 1) << "the regression case no longer reaches the guard";
  const std::string text = readAll(log);
  const std::vector<std::string> solved = runColumn(text, "solved BOOLEAN");
  const std::vector<std::string> flagged = runColumn(text, "simplification reverted BOOLEAN");
  const std::vector<std::string> correct = runColumn(text, "simplified correct solution BOOLEAN");
  ASSERT_EQ(correct.size(), 2u);
  ASSERT_EQ(flagged.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(flagged[i], r.runs[i].simplification_reverted ? "1" : "0") << "run " << i;
    if (solved[i] == "1") {
      EXPECT_EQ(correct[i], "1") << "run " << i << ": the returned path fails check()";
    }
  }
  fs::remove_all(dir);
}

// A path the planner certified (0.1 mm kept) verifies once timed: on MotionBenchMaker UR5
// bookshelf_tall/0006 with this seed and OMPL's range, run 2's blended trajectory collided and
// its point-to-point fallback, which moves on the path's segments, failed verification while
// verification also kept 0.1 mm (plus the chord margin) on them.
TEST(Benchmark, CertifiedPathsVerifyWhenTimedPointToPoint) {
  const fs::path shared = test::sharedDir();
  const fs::path fam = shared / "benchmarks/motionbenchmaker/ur5/bookshelf_tall_ur5";
  if (!fs::exists(fam / "scene0006.yaml")) GTEST_SKIP() << "no MotionBenchMaker problems at " << fam;
  const Scene s = importMoveItScene((fam / "scene0006.yaml").string(), (fam / "request0006.yaml").string());
  BenchmarkOptions o;
  o.planners = {"RRTConnect:range=0"};  // OMPL's own default range, as in that campaign
  o.seed = 158381;                      // 1 + 7919 * 20: the campaign seed of that problem
  o.time_limit = 5.0 * test::timeScale();
  o.recheck = false;
  const BenchmarkResult r = runBenchmark(s, "bookshelf_tall_ur5/0006", "bookshelf_tall_ur5", 2, "", o);
  ASSERT_EQ(r.runs.size(), 2u);
  for (const BenchmarkRun& run : r.runs) {
    ASSERT_TRUE(run.solved);
    EXPECT_TRUE(run.verified);
  }
}

}  // namespace
}  // namespace coplan::planner
