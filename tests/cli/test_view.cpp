// view.html in a real browser (issue 12): coplan writes the page, headless Chromium opens it
// (tests/viewer/drive_view.cjs, playwright-core), and the page must show no errors, the scene's
// shapes as meshes, and, at each slider time, the trajectory's configuration from
// trajectory.csv with the bodies where the library's forward kinematics puts them. Skipped
// only when chromium is not installed.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "coplan/geometry/scene.hpp"

namespace fs = std::filesystem;
using coplan::test::readFile;
using coplan::test::runCoplan;

namespace {

std::string onPath(const std::string& exe) {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string d;
  while (std::getline(ss, d, ':'))
    if (!d.empty() && ::access((d + "/" + exe).c_str(), X_OK) == 0) return d + "/" + exe;
  return "";
}

std::string chromium() {
  if (const char* env = std::getenv("COPLAN_CHROMIUM"); env && *env) return env;
  for (const char* name : {"chromium", "chromium-browser"})
    if (std::string p = onPath(name); !p.empty()) return p;
  return "";
}

struct Csv {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
};

Csv readCsv(const fs::path& p) {
  Csv c;
  std::stringstream in(readFile(p));
  std::string line;
  std::getline(in, line);
  std::stringstream h(line);
  for (std::string f; std::getline(h, f, ',');) c.names.push_back(f);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> r;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) r.push_back(std::stod(f));
    c.rows.push_back(r);
  }
  return c;
}

int shapeCount(const coplan::CollisionScene& s) {
  int n = 0;
  for (const auto& r : s.robots)
    for (const auto& b : r.geometry.bodies) n += static_cast<int>(b.shapes.size());
  for (const auto& o : s.obstacles) n += static_cast<int>(o.shapes.size());
  if (s.object) n += static_cast<int>(s.object->shapes.size());
  return n;
}

struct Browser {
  std::string chromium, node, playwright;
};

// Finds chromium (skip when absent), node and playwright-core (failures: the install script
// installs both).
bool browser(Browser& b) {
  b.chromium = chromium();
  if (b.chromium.empty()) return false;
  b.node = onPath("node");
  EXPECT_FALSE(b.node.empty()) << "node not on PATH (scripts/install-deps.sh installs nodejs)";
  b.playwright = std::string(COPLAN_SOURCE_DIR) + "/scripts/viewer/node_modules/playwright-core";
  EXPECT_TRUE(fs::exists(b.playwright)) << b.playwright << " missing (scripts/install-deps.sh runs npm ci there)";
  return true;
}

// Runs the page in the browser at `times`; the result JSON.
nlohmann::json drive(const Browser& b, const fs::path& html, const fs::path& dir, const std::vector<double>& times,
                     const fs::path& png) {
  std::string list;
  for (double t : times) list += (list.empty() ? "" : ",") + std::to_string(t);
  const fs::path result = dir / "browser.json";
  const std::string cmd = "'" + b.node + "' '" + std::string(COPLAN_SOURCE_DIR) + "/tests/viewer/drive_view.cjs' '" +
                          b.playwright + "' '" + b.chromium + "' '" + html.string() + "' '" + result.string() + "' '" +
                          png.string() + "' " + list + " > '" + (dir / "node.txt").string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0) << cmd << "\n" << readFile(dir / "node.txt");
  if (rc != 0) return {};
  return nlohmann::json::parse(readFile(result));
}

// The page's state at each time against the CSV and the library's element poses.
void checkStates(const nlohmann::json& r, const coplan::Scene& scene, const Csv& traj) {
  const coplan::CollisionModel model(scene.collision, scene.source);
  coplan::CollisionWorkspace ws(model);
  const int n = model.dof();
  // Column of ROBOT.qJ for stacked joint k.
  std::vector<int> qcol;
  for (int i = 0; i < model.robotCount(); ++i)
    for (int j = 1; j <= model.robot(i).dof(); ++j) {
      const std::string name = model.robotName(i) + ".q" + std::to_string(j);
      const auto it = std::find(traj.names.begin(), traj.names.end(), name);
      ASSERT_NE(it, traj.names.end()) << name;
      qcol.push_back(static_cast<int>(it - traj.names.begin()));
    }
  std::vector<coplan::Vec3> tips;
  for (const auto& s : r["states"]) {
    const double t = s["t"], requested = s["requested"];
    EXPECT_LE(t, requested + 1e-9);
    EXPECT_LT(requested - t, 1.0 / 50 + 1e-6) << "the page shows a frame too far from the slider's time";
    EXPECT_NEAR(s["sliderValue"].get<double>(), requested, 1e-9);
    std::size_t row = traj.rows.size();
    for (std::size_t k = 0; k < traj.rows.size(); ++k)
      if (std::abs(traj.rows[k][0] - t) < 1e-9) row = k;
    ASSERT_LT(row, traj.rows.size()) << "no trajectory.csv row at the page's t = " << t;
    coplan::VecX q(n);
    for (int k = 0; k < n; ++k) {
      q[k] = traj.rows[row][static_cast<std::size_t>(qcol[static_cast<std::size_t>(k)])];
      EXPECT_NEAR(s["q"][k].get<double>(), q[k], 1e-6) << "joint " << k << " at t = " << t;
      EXPECT_NEAR(std::stod(s["qText"][k].get<std::string>()), q[k], 6e-5) << "shown value of joint " << k;
    }
    EXPECT_EQ(s["meshes"].get<int>(), shapeCount(scene.collision));
    coplan::updateCollisionPoses(model, ws, q);
    int bodies = 0;
    for (int id = 0; id < model.elementCount(); ++id) {
      const std::string& name = model.elementName(id);
      ASSERT_TRUE(s["bodies"].contains(name)) << name;
      const auto& m = s["bodies"][name];
      const Eigen::Matrix4d& T = ws.elementPose(id).matrix();
      for (int c = 0; c < 4; ++c)
        for (int rr = 0; rr < 4; ++rr)
          EXPECT_NEAR(m[4 * c + rr].get<double>(), T(rr, c), 2e-5) << name << " at t = " << t;
      ++bodies;
    }
    EXPECT_EQ(bodies, model.elementCount());
    const int last = model.findElement(model.robotName(0) + "/" + scene.collision.robots[0].geometry.bodies.back().name);
    if (last >= 0) tips.push_back(ws.elementPose(last).translation());
  }
  ASSERT_GE(tips.size(), 2u);
  EXPECT_GT((tips.front() - tips.back()).norm(), 0.02) << "the robot's last body should move between the slider times";
}

void checkClean(const nlohmann::json& r) {
  EXPECT_TRUE(r["console"].empty()) << r["console"].dump(1);
  EXPECT_TRUE(r["pageErrors"].empty()) << r["pageErrors"].dump(1);
  EXPECT_TRUE(r["recorded"].empty()) << r["recorded"].dump(1);
  EXPECT_TRUE(r["recordedAfter"].empty()) << r["recordedAfter"].dump(1);
  EXPECT_TRUE(r["requests"].empty()) << "the page must not need the network: " << r["requests"].dump(1);
  EXPECT_TRUE(r["webgl"].get<bool>());
}

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::path(COPLAN_BINARY_DIR) / "view_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

// The default scene: the Panda's meshes, the shelf, the carried box.
TEST(ViewBrowser, PlanAndVerifyViewShowsTheTrajectory) {
  Browser b;
  if (!browser(b)) GTEST_SKIP() << "chromium is not installed (apt-get install chromium; scripts/install-deps.sh)";
  const fs::path dir = freshDir("panda");
  const std::string scene_file = std::string(COPLAN_SOURCE_DIR) + "/scenes/panda_table_shelf.yaml";
  const auto o = runCoplan(dir, {"plan-and-verify", scene_file, "--out", (dir / "out").string(), "--view"});
  ASSERT_EQ(o.code, 0) << o.err;
  const fs::path html = dir / "out" / "view.html";
  ASSERT_TRUE(fs::exists(html));
  const std::string page = readFile(html);
  EXPECT_EQ(page.find("src=\"http"), std::string::npos);
  // The data block ends at its own </script>: it parses whole.
  const std::string open = "id=\"coplan-data\">";
  const std::size_t a = page.find(open);
  ASSERT_NE(a, std::string::npos);
  const std::size_t e = page.find("</script>", a);
  const nlohmann::json data = nlohmann::json::parse(page.substr(a + open.size(), e - a - open.size()));
  EXPECT_TRUE(data.contains("frames"));
  const Csv traj = readCsv(dir / "out" / "trajectory.csv");
  const double T = traj.rows.back()[0];
  const nlohmann::json r = drive(b, html, dir, {0.3 * T, 0.61 * T, T}, dir / "view.png");
  ASSERT_FALSE(r.is_null());
  checkClean(r);
  const coplan::Scene scene = coplan::loadScene(scene_file);
  EXPECT_EQ(r["shapeMeshes"].get<int>(), shapeCount(scene.collision));
  EXPECT_GT(r["visibleSpheres"].get<int>(), 20);
  checkStates(r, scene, traj);
  ASSERT_TRUE(fs::exists(dir / "view.png"));
  EXPECT_GT(fs::file_size(dir / "view.png"), 30000u) << "a blank screenshot compresses to almost nothing";
}

// Two robots carrying a bar, through `coplan view SCENE TRAJ.csv`.
TEST(ViewBrowser, ViewCommandShowsTwoRobots) {
  Browser b;
  if (!browser(b)) GTEST_SKIP() << "chromium is not installed (apt-get install chromium; scripts/install-deps.sh)";
  const fs::path dir = freshDir("two_arm_bar");
  const std::string scene_file = std::string(COPLAN_SOURCE_DIR) + "/scenes/two_arm_bar.yaml";
  const auto p = runCoplan(dir, {"plan-and-verify", scene_file, "--out", (dir / "out").string()});
  ASSERT_EQ(p.code, 0) << p.err;
  const auto o = runCoplan(dir, {"view", scene_file, (dir / "out" / "trajectory.csv").string(), "--out",
                                 (dir / "bar.html").string()});
  ASSERT_EQ(o.code, 0) << o.err;
  const Csv traj = readCsv(dir / "out" / "trajectory.csv");
  const double T = traj.rows.back()[0];
  // verify resamples at the scene's rate from the CSV's first row: its sample times are the CSV's.
  const nlohmann::json r = drive(b, dir / "bar.html", dir, {0.25 * T, 0.5 * T, 0.9 * T}, dir / "view.png");
  ASSERT_FALSE(r.is_null());
  checkClean(r);
  const coplan::Scene scene = coplan::loadScene(scene_file);
  checkStates(r, scene, traj);
}

// Bad input: no three.js where COPLAN_THREE_DIR points: exit 2, a clear message, nothing written.
TEST(View, MissingThreeJsIsAClearError) {
  const fs::path dir = freshDir("no_three");
  ::setenv("COPLAN_THREE_DIR", (dir / "nowhere").c_str(), 1);
  const auto o = runCoplan(dir, {"view", std::string(COPLAN_SOURCE_DIR) + "/scenes/planar2_thesis.yaml", "--out",
                                 (dir / "v.html").string()});
  ::unsetenv("COPLAN_THREE_DIR");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("three.js"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("COPLAN_THREE_DIR"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(dir / "v.html"));
}
