// The plot writer of cli/outputs.cpp on names that the scene and robot loaders refuse (the
// loaders make these unreachable from files; this checks the writer does not rely on them):
// gnuplot string literals are single-quoted, so gnuplot evaluates nothing inside them, and
// gnuplot runs without a shell. Also the JSON UTF-8 cleaning and the non-finite check.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "coplan/geometry/scene.hpp"
#include "outputs.hpp"

namespace fs = std::filesystem;
using coplan::cli::gnuplotString;

namespace {

TEST(GnuplotString, QuotesAndNeutralisesEverything) {
  EXPECT_EQ(gnuplotString("arm/j1"), "'arm/j1'");
  EXPECT_EQ(gnuplotString("it's"), "'it''s'");
  EXPECT_EQ(gnuplotString("a`touch X`b"), "'a?touch X?b'");
  EXPECT_EQ(gnuplotString("two\nlines\r"), "'two?lines?'");
  EXPECT_EQ(gnuplotString("caf\xc3\xa9"), "'caf?" "?'");
  EXPECT_EQ(gnuplotString("back\\slash \"q\" @m"), "'back\\slash \"q\" @m'");  // literal in '...'
}

// A robot instance whose name would run commands in a double-quoted gnuplot string or a shell.
TEST(PlotOutputs, HostileNamesRunNothing) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot not on PATH";
  const fs::path dir = fs::temp_directory_path() / ("coplan_plot_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  coplan::Scene scene = coplan::loadScene(std::string(COPLAN_SOURCE_DIR) + "/scenes/planar2_thesis.yaml");
  const std::string evil = "a`touch PWNED1`b\"`touch PWNED2`\"';system('touch PWNED3')\n!touch PWNED4";
  scene.collision.robots[0].name = evil;
  scene.collision.object.reset();
  scene.collision.allowed_pairs.clear();
  const coplan::CollisionModel model(scene.collision, "test");
  coplan::planner::Samples s;
  const int n = 5;
  s.t = {0.0, 0.1, 0.2, 0.3, 0.4};
  s.q = coplan::MatX::Zero(2, n);
  s.qd = coplan::MatX::Ones(2, n);
  s.qdd = coplan::MatX::Zero(2, n);
  s.tau = coplan::MatX::Ones(2, n);
  {
    std::ofstream(dir / "trajectory.csv") << coplan::cli::trajectoryCsv(model, s);
    std::ofstream(dir / "torques.csv") << coplan::cli::torquesCsv(model, s);
  }
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  const bool ok = coplan::cli::plotOutputs(dir.string(), model, s);
  fs::current_path(cwd);
  EXPECT_TRUE(ok);
  for (const char* f : {"PWNED1", "PWNED2", "PWNED3", "PWNED4"}) {
    EXPECT_FALSE(fs::exists(dir / f)) << f;
    EXPECT_FALSE(fs::exists(cwd / f)) << f;
  }
  EXPECT_TRUE(fs::exists(dir / "positions.png"));
  std::ifstream in(dir / "plots.gp");
  std::stringstream gp;
  gp << in.rdbuf();
  EXPECT_EQ(gp.str().find('`'), std::string::npos);
  EXPECT_EQ(gp.str().find(dir.string()), std::string::npos);  // relative file names
  fs::remove_all(dir);
}

TEST(Utf8Clean, ReplacesInvalidSequences) {
  nlohmann::ordered_json j;
  j["ok"] = "caf\xc3\xa9";
  j["bad"] = "x\xff\xfey";
  j["arr"] = {"\xc0\xaf", 1.5};
  const auto c = coplan::cli::utf8Clean(j);
  EXPECT_EQ(c["ok"], "caf\xc3\xa9");
  EXPECT_EQ(c["bad"], "x??y");
  EXPECT_EQ(c["arr"][0], "??");
  EXPECT_NO_THROW((void)c.dump());
  EXPECT_THROW((void)j.dump(), nlohmann::json::type_error);
}

TEST(FirstNonFinite, NamesColumnAndTime) {
  coplan::Scene scene = coplan::loadScene(std::string(COPLAN_SOURCE_DIR) + "/scenes/planar2_thesis.yaml");
  const coplan::CollisionModel model(scene.collision, "test");
  coplan::planner::Samples s;
  s.t = {0.0, 0.5};
  s.q = s.qd = s.qdd = s.tau = coplan::MatX::Zero(2, 2);
  EXPECT_EQ(coplan::cli::firstNonFinite(model, s), "");
  s.tau(1, 1) = std::nan("");
  EXPECT_EQ(coplan::cli::firstNonFinite(model, s), "arm.tau2 at t = 0.5 s");
}

}  // namespace
