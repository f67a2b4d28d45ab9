// End-to-end tests of the `coplan` executable. Each test spawns it with stdout and stderr
// redirected to files and checks exit code, stdout and stderr. Numbers are checked against a
// different answer: the library called directly on the same inputs, closed-form gravity
// torques of the planar arm, and the base placement of SPEC §6.1.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "coplan/dynamics/newton_euler.hpp"
#include "coplan/geometry/kinematics.hpp"
#include "coplan/geometry/robot_io.hpp"
#include "coplan/planner/ompl_planning.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using coplan::test::Outcome;
using coplan::test::readFile;
using coplan::test::writeFile;

namespace {

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("coplan_cli_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs coplan with `args`; a crash (signal) fails the test.
  Outcome run(const std::vector<std::string>& args) { return coplan::test::runCoplan(dir_, args); }

  /// Expects a bad-input failure: exit 2, nothing on stdout, one "coplan: error: " line.
  void expectBadInput(const Outcome& r, const std::string& must_contain) {
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err.rfind("coplan: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(must_contain), std::string::npos) << "stderr: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }

  /// plan-and-verify `scene` with --time-law topp at 1 kHz rows into `out`: exit 0, TOPP-RA used
  /// without a note, verified without retiming; its report.json in `rep`. 1 kHz rows: `verify`
  /// interpolates between rows, and a motion at 100 % of a_max sampled at the scene's 100 Hz
  /// comes back above it (seen: acceleration-limit).
  void planToppVerified(const std::string& scene, const fs::path& out, json& rep) {
    const Outcome r = run({"plan-and-verify", scene, "--time-law", "topp", "--sample-rate", "1000", "--out", out.string()});
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("time law: topp"), std::string::npos) << r.out;
    rep = json::parse(readFile(out / "report.json"));
    EXPECT_EQ(rep["time_law"], "topp");
    EXPECT_EQ(rep["time_law_used"], "topp");
    EXPECT_TRUE(rep["time_law_note"].is_null());
    EXPECT_EQ(rep["verdict"], "verified");
    EXPECT_EQ(rep["retime_status"], "not-needed");
  }

  fs::path path(const std::string& name) const { return dir_ / name; }
  fs::path dir_;
};

const fs::path kSource = COPLAN_SOURCE_DIR;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string line;
  while (std::getline(s, line)) out.push_back(line);
  return out;
}

std::vector<double> numbers(const std::string& line) {
  std::vector<double> v;
  std::stringstream s(line);
  std::string field;
  while (std::getline(s, field, ',')) v.push_back(std::stod(field));
  return v;
}

/// Parses a CSV of numbers with one header line; returns the rows.
std::vector<std::vector<double>> csvRows(const std::string& text, std::string* header = nullptr) {
  auto ls = lines(text);
  std::vector<std::vector<double>> rows;
  if (ls.empty()) return rows;
  if (header) *header = ls[0];
  for (std::size_t i = 1; i < ls.size(); ++i) {
    if (!ls[i].empty()) rows.push_back(numbers(ls[i]));
  }
  return rows;
}

std::string join(const std::vector<double>& v) {
  std::string s;
  char buf[40];
  for (double x : v) {
    std::snprintf(buf, sizeof buf, "%.17g", x);
    s += (s.empty() ? "" : ",") + std::string(buf);
  }
  return s;
}


// ---- robots ----------------------------------------------------------------------------------

TEST_F(Cli, RobotsListsAllBundled) {
  const std::vector<std::pair<std::string, int>> expected = {{"planar2", 2}, {"planar4", 4}, {"turntable4", 4},
                                                             {"rx90", 6},    {"scara", 4},   {"puma5", 5},
                                                             {"puma560", 6}, {"panda", 7},   {"ur5", 6}};
  const Outcome r = run({"robots"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto ls = lines(r.out);
  EXPECT_EQ(ls.size(), expected.size());
  for (const auto& [name, dof] : expected) {
    bool found = false;
    for (const auto& l : ls) {
      if (l.rfind(name + " ", 0) == 0) {
        found = true;
        EXPECT_NE(l.find(" " + std::to_string(dof) + " dof"), std::string::npos) << l;
      }
    }
    EXPECT_TRUE(found) << name << " missing from:\n" << r.out;
  }

  const Outcome rj = run({"robots", "--json"});
  ASSERT_EQ(rj.code, 0) << rj.err;
  const json j = json::parse(rj.out);
  ASSERT_EQ(j.at("robots").size(), expected.size());
  for (const auto& [name, dof] : expected) {
    bool found = false;
    for (const auto& e : j["robots"]) {
      if (e.at("name") == name) {
        found = true;
        EXPECT_EQ(e.at("dof").get<int>(), dof) << name;
        EXPECT_TRUE(e.at("description").is_string());
      }
    }
    EXPECT_TRUE(found) << name;
  }
}

// ---- dynamics --------------------------------------------------------------------------------

void expectMatchesLibrary(const std::string& robot, const std::string& csv_out, const fs::path& states,
                          bool friction = true) {
  const coplan::RobotModel model = coplan::loadRobot(robot);
  const int n = model.dof();
  std::string header;
  const auto out_rows = csvRows(csv_out, &header);
  std::string expected_header;
  for (int j = 1; j <= n; ++j) expected_header += (j > 1 ? ",tau" : "tau") + std::to_string(j);
  EXPECT_EQ(header, expected_header);
  const auto in_rows = csvRows(readFile(states));
  ASSERT_EQ(out_rows.size(), in_rows.size());
  coplan::dynamics::Workspace ws(model);
  coplan::dynamics::Options options;
  options.friction = friction;
  for (std::size_t i = 0; i < in_rows.size(); ++i) {
    ASSERT_EQ(in_rows[i].size(), static_cast<std::size_t>(3 * n));
    ASSERT_EQ(out_rows[i].size(), static_cast<std::size_t>(n));
    const Eigen::Map<const coplan::VecX> x(in_rows[i].data(), 3 * n);
    const coplan::VecX tau =
        coplan::dynamics::rnea(model, ws, x.segment(0, n), x.segment(n, n), x.segment(2 * n, n),
                               coplan::dynamics::standardGravity(), options);
    for (int j = 0; j < n; ++j) {
      // %.17g round-trips: the printed value is the library's double.
      EXPECT_EQ(out_rows[i][j], tau[j] + 0.0) << robot << " row " << i + 1 << " tau" << j + 1;
    }
  }
}

TEST_F(Cli, DynamicsBundledStatesMatchLibrary) {
  for (const std::string robot : {"puma560", "panda"}) {
    const fs::path states = kSource / "robots" / "states" / (robot + ".csv");
    const Outcome r = run({"dynamics", robot, "--states", states.string()});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(lines(r.out).size(), 21u) << "header + 20 rows";
    expectMatchesLibrary(robot, r.out, states);
  }
}

TEST_F(Cli, BundledStatesFilesRespectTheRobotLimits) {
  // scripts/make_states.py copies the limits; this catches drift from robots/*.yaml.
  for (const std::string robot : {"puma560", "panda"}) {
    const coplan::RobotModel model = coplan::loadRobot(robot);
    const int n = model.dof();
    const auto rows = csvRows(readFile(kSource / "robots" / "states" / (robot + ".csv")));
    ASSERT_EQ(rows.size(), 20u) << robot;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      ASSERT_EQ(rows[i].size(), static_cast<std::size_t>(3 * n));
      const Eigen::Map<const coplan::VecX> x(rows[i].data(), 3 * n);
      EXPECT_TRUE(coplan::withinLimits(model, x.segment(0, n))) << robot << " row " << i + 1;
      EXPECT_TRUE((x.segment(n, n).cwiseAbs().array() <= model.velocityLimits().array()).all()) << robot << " row " << i + 1;
      EXPECT_TRUE((x.segment(2 * n, n).cwiseAbs().array() <= model.accelerationLimits().array()).all())
          << robot << " row " << i + 1;
    }
  }
}

TEST_F(Cli, DynamicsNoFrictionMatchesLibrary) {
  const fs::path states = kSource / "robots" / "states" / "puma560.csv";
  const Outcome r = run({"dynamics", "puma560", "--states", states.string(), "--no-friction"});
  ASSERT_EQ(r.code, 0) << r.err;
  expectMatchesLibrary("puma560", r.out, states, /*friction=*/false);
}

TEST_F(Cli, DynamicsPlanar2StaticGravityClosedForm) {
  // SPEC §6.1: W_T_0 columns x0 = world y, y0 = world z (up), z0 = world x. The arm moves in
  // its x0-y0 plane with gravity along -y0; at q = 0 both links are horizontal along x0.
  // Holding torque about z0: Γ1 = g (m1 c1 + m2 (d2 + c2)) cos q1 + ..., positive (lifting).
  const coplan::RobotModel model = coplan::loadRobot("planar2");
  ASSERT_EQ(model.dof(), 2);
  const double g = 9.81;
  const double m1 = model.joints[0].inertial.mass, c1 = model.joints[0].inertial.com.x();
  const double m2 = model.joints[1].inertial.mass, c2 = model.joints[1].inertial.com.x();
  const double d2 = model.joints[1].d;
  // The model agrees with the SPEC's table (rod masses 1.9267 and 0.1233 kg).
  EXPECT_NEAR(g * (m1 * c1 + m2 * (d2 + c2)), 9.81 * (1.9267 * 0.25 + 0.1233 * 0.6), 1e-3);

  const double pi = M_PI;
  writeFile(path("static.csv"),
            "q1,q2,qd1,qd2,qdd1,qdd2\n"
            "0,0,0,0,0,0\n" +
                join(std::vector<double>{pi / 2, 0, 0, 0, 0, 0}) + "\n" +
                join(std::vector<double>{0, pi / 2, 0, 0, 0, 0}) + "\n" +
                join(std::vector<double>{pi / 3, -pi / 6, 0, 0, 0, 0}) + "\n");
  const Outcome r = run({"dynamics", "planar2", "--states", path("static.csv").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = csvRows(r.out);
  ASSERT_EQ(rows.size(), 4u);
  const double tol = 1e-9;
  EXPECT_GT(rows[0][0], 5.0);  // sign: the motor lifts the horizontal arm
  EXPECT_NEAR(rows[0][0], g * (m1 * c1 + m2 * (d2 + c2)), tol);
  EXPECT_NEAR(rows[0][1], g * m2 * c2, tol);
  EXPECT_NEAR(rows[1][0], 0.0, tol);  // arm straight up
  EXPECT_NEAR(rows[1][1], 0.0, tol);
  EXPECT_NEAR(rows[2][0], g * (m1 * c1 + m2 * d2), tol);  // link 2 vertical
  EXPECT_NEAR(rows[2][1], 0.0, tol);
  const double q1 = pi / 3, q12 = pi / 6;
  EXPECT_NEAR(rows[3][0], g * ((m1 * c1 + m2 * d2) * std::cos(q1) + m2 * c2 * std::cos(q12)), tol);
  EXPECT_NEAR(rows[3][1], g * m2 * c2 * std::cos(q12), tol);

  // World gravity along -y_world = -x0: along the horizontal arm, no torque.
  const Outcome rs = run({"dynamics", "planar2", "--states", path("static.csv").string(), "--gravity", "0,-9.81,0"});
  ASSERT_EQ(rs.code, 0) << rs.err;
  const auto rows_s = csvRows(rs.out);
  ASSERT_EQ(rows_s.size(), 4u);
  EXPECT_NEAR(rows_s[0][0], 0.0, tol);
  EXPECT_NEAR(rows_s[0][1], 0.0, tol);
  // Arm straight up (along y0 = world z) feels it fully: Γ1 = g (m1 c1 + m2 (d2 + c2)).
  EXPECT_NEAR(std::abs(rows_s[1][0]), g * (m1 * c1 + m2 * (d2 + c2)), tol);

  // World gravity along world x = z0, the joint axes: no torque in any pose. The value starts
  // with '-' and must still be taken as the option's value.
  const Outcome rx = run({"dynamics", "planar2", "--states", path("static.csv").string(), "--gravity", "-9.81,0,0"});
  ASSERT_EQ(rx.code, 0) << rx.err;
  for (const auto& row : csvRows(rx.out)) {
    for (double tau : row) EXPECT_NEAR(tau, 0.0, tol);
  }
}

TEST_F(Cli, DynamicsZeroGravityAtRestGivesZeroTorque) {
  const auto in_rows = csvRows(readFile(kSource / "robots" / "states" / "puma560.csv"));
  std::string text = "q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6\n";
  for (const auto& row : in_rows) {
    std::vector<double> v(row.begin(), row.begin() + 6);
    v.resize(18, 0.0);
    text += join(v) + "\n";
  }
  writeFile(path("rest.csv"), text);
  const Outcome r = run({"dynamics", "puma560", "--states", path("rest.csv").string(), "--gravity", "0,0,0"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = csvRows(r.out);
  ASSERT_EQ(rows.size(), in_rows.size());
  for (const auto& row : rows) {
    for (double tau : row) EXPECT_NEAR(tau, 0.0, 1e-12);
  }
  // With gravity the same poses need torque (the test above is not vacuous).
  const Outcome rg = run({"dynamics", "puma560", "--states", path("rest.csv").string()});
  ASSERT_EQ(rg.code, 0) << rg.err;
  EXPECT_GT(std::abs(csvRows(rg.out).at(0).at(1)), 1.0);
}

TEST_F(Cli, DynamicsToleratesSpacesCrlfAndTrailingBlankLines) {
  writeFile(path("ok.csv"),
            " q1 , q2 ,qd1,qd2 , qdd1,qdd2\r\n 0.1 , 0.2 ,0,0,0,0\r\n0.3,0.4,0,0,0,0\n\n  \n");
  const Outcome r = run({"dynamics", "planar2", "--states", path("ok.csv").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(csvRows(r.out).size(), 2u);
}

TEST_F(Cli, DynamicsOutWritesFileAtomically) {
  const fs::path states = kSource / "robots" / "states" / "panda.csv";
  const Outcome ref = run({"dynamics", "panda", "--states", states.string()});
  ASSERT_EQ(ref.code, 0);
  const Outcome r = run({"dynamics", "panda", "--states", states.string(), "--out", path("tau.csv").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(readFile(path("tau.csv")), ref.out);
  int files = 0;  // no temporary left behind
  for (const auto& e : fs::directory_iterator(dir_)) files += e.path().filename().string().rfind("tau.csv", 0) == 0;
  EXPECT_EQ(files, 1);

  const Outcome bad = run({"dynamics", "panda", "--states", states.string(), "--out",
                       (dir_ / "no_such_dir" / "tau.csv").string()});
  expectBadInput(bad, "no_such_dir");
}

// File names up to NAME_MAX (255): the temporary beside the target has a short name of its own.
TEST_F(Cli, DynamicsOutFileNamesOf255Characters) {
  const fs::path states = kSource / "robots" / "states" / "panda.csv";
  const Outcome ref = run({"dynamics", "panda", "--states", states.string()});
  ASSERT_EQ(ref.code, 0);
  fs::create_directories(path("long"));
  for (const std::size_t len : {245u, 250u, 255u}) {
    const fs::path out = path("long") / std::string(len, 't');
    for (int run_no = 0; run_no < 2; ++run_no) {  // a new file, then replacing it
      const Outcome r = run({"dynamics", "panda", "--states", states.string(), "--out", out.string()});
      ASSERT_EQ(r.code, 0) << len << ": " << r.err;
      EXPECT_EQ(readFile(out), ref.out);
    }
  }
  std::vector<std::string> names;  // the three files and no temporary
  for (const auto& e : fs::directory_iterator(path("long"))) names.push_back(e.path().filename().string());
  EXPECT_EQ(names.size(), 3u);
  for (const std::string& n : names) EXPECT_EQ(n.find_first_not_of('t'), std::string::npos) << n;
}

TEST_F(Cli, DynamicsMalformedStatesFiles) {
  struct Case {
    std::string file, text, message;
  };
  const std::vector<Case> cases = {
      {"header.csv", "q1,q2,qd1,qd2,qdd1,qddX\n0,0,0,0,0,0\n", "header.csv:1: header column 6: expected 'qdd2', got 'qddX'"},
      {"columns.csv", "q1,q2,qd1,qd2\n0,0,0,0\n", "columns.csv:1: header: expected 6 columns"},
      {"field.csv", "q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0\n0,0,0,abc,0,0\n", "field.csv:3: field 'qd2': not a number: 'abc'"},
      {"short.csv", "q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0\n", "short.csv:2: expected 6 numbers, got 5"},
      {"long.csv", "q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0,0\n", "long.csv:2: expected 6 numbers, got 7"},
      {"gap.csv", "q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0\n\n0,0,0,0,0,0\n", "gap.csv:3: expected 6 numbers, got 0"},
      {"nan.csv", "q1,q2,qd1,qd2,qdd1,qdd2\nnan,0,0,0,0,0\n", "nan.csv:2: field 'q1': not a finite number: 'nan'"},
      {"inf.csv", "q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,-inf\n", "inf.csv:2: field 'qdd2': not a finite number: '-inf'"},
      {"empty.csv", "", "empty.csv:1: expected header"},
      {"trailing.csv", "q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,1.5x\n", "trailing.csv:2: field 'qdd2': not a number: '1.5x'"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    writeFile(path(c.file), c.text);
    expectBadInput(run({"dynamics", "planar2", "--states", path(c.file).string()}), c.message);
  }
  expectBadInput(run({"dynamics", "planar2", "--states", path("missing.csv").string()}), "missing.csv");
}

TEST_F(Cli, DynamicsBadFlags) {
  const std::string states = (kSource / "robots" / "states" / "puma560.csv").string();
  expectBadInput(run({"dynamics", "puma560"}), "--states");
  expectBadInput(run({"dynamics", "puma560", "--states", states, "--gravity", "0,0"}), "--gravity");
  expectBadInput(run({"dynamics", "puma560", "--states", states, "--gravity", "0,zero,0"}), "--gravity");
  expectBadInput(run({"dynamics", "puma560", "--states", states, "--frobnicate"}), "--frobnicate");
  // The puma560 file does not fit the 7-joint Panda.
  expectBadInput(run({"dynamics", "panda", "--states", states}), "puma560.csv:1: header: expected 21 columns");
}

// ---- robots as input -------------------------------------------------------------------------

TEST_F(Cli, UnknownRobotAndMalformedRobotFile) {
  const std::string states = (kSource / "robots" / "states" / "puma560.csv").string();
  expectBadInput(run({"dynamics", "no_such_robot", "--states", states}), "unknown robot 'no_such_robot'");
  expectBadInput(run({"fk", "no_such_robot", "0"}), "no_such_robot");
  expectBadInput(run({"ik", "no_such_robot", "--position", "0,0,0"}), "no_such_robot");

  writeFile(path("broken.yaml"), "name: broken\njoints: [ {alpha: 0, d: \n");
  expectBadInput(run({"fk", path("broken.yaml").string(), "0"}), "broken.yaml");
  writeFile(path("nojoints.yaml"), "name: nojoints\ndescription: nothing here\n");
  expectBadInput(run({"fk", path("nojoints.yaml").string(), "0"}), "nojoints.yaml");
}

TEST_F(Cli, RobotFileByPathWorksLikeBundledName) {
  const fs::path file = path("my_planar2.yaml");
  writeFile(file, coplan::bundledRobotSource("planar2"));
  const Outcome a = run({"fk", "planar2", "0.3,0.4", "--json"});
  const Outcome b = run({"fk", file.string(), "0.3,0.4", "--json"});
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(json::parse(a.out)["tool"], json::parse(b.out)["tool"]);
}

// ---- fk --------------------------------------------------------------------------------------

std::vector<double> vec(const json& j) { return j.get<std::vector<double>>(); }

TEST_F(Cli, FkPlanar2AtZeroInWorldAndBase) {
  const Outcome r = run({"fk", "planar2", "0,0", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const json j = json::parse(r.out);
  EXPECT_EQ(j["robot"], "planar2");
  EXPECT_EQ(j["expressed"], "world");
  ASSERT_EQ(j["frames"].size(), 3u);  // R0, R1, R2
  EXPECT_EQ(j["frames"][0]["name"], "R0");
  // W_T_0 origin (2, 2, 0); x0 = world y; l1 + l2 = 0.5 + 0.2 along x0.
  const auto p0 = vec(j["frames"][0]["position"]);
  const auto p2 = vec(j["frames"][2]["position"]);
  const auto pt = vec(j["tool"]["position"]);
  const std::vector<std::vector<double>> expected_points = {{2, 2, 0}, {2, 2.5, 0}, {2, 2.7, 0}};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(p0[k], expected_points[0][k], 1e-12);
    EXPECT_NEAR(p2[k], expected_points[1][k], 1e-12);
    EXPECT_NEAR(pt[k], expected_points[2][k], 1e-12);
  }
  const std::vector<std::vector<double>> R_W0 = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(j["tool"]["rotation"][a][b].get<double>(), R_W0[a][b], 1e-12);
  }
  EXPECT_EQ(j["jacobian_rows"], "translational");
  // Stretched arm: both joint columns point along y0, a singular configuration.
  EXPECT_NEAR(j["manipulability"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(j["sigma_min"].get<double>(), 0.0, 1e-12);
  const Outcome bent = run({"fk", "planar2", "0.6,1.2", "--json"});
  ASSERT_EQ(bent.code, 0) << bent.err;
  // Planar 2R: |det J| = l1 l2 |sin q2| = 0.5 * 0.2 * sin(1.2) (translational 3 x 2 Jacobian).
  EXPECT_NEAR(json::parse(bent.out)["manipulability"].get<double>(), 0.1 * std::sin(1.2), 1e-12);
  EXPECT_GT(json::parse(bent.out)["sigma_min"].get<double>(), 0.01);

  const Outcome rb = run({"fk", "planar2", "0,0", "--json", "--base"});
  ASSERT_EQ(rb.code, 0) << rb.err;
  const json jb = json::parse(rb.out);
  EXPECT_EQ(jb["expressed"], "base");
  const auto pb = vec(jb["tool"]["position"]);
  EXPECT_NEAR(pb[0], 0.7, 1e-12);
  EXPECT_NEAR(pb[1], 0.0, 1e-12);
  EXPECT_NEAR(pb[2], 0.0, 1e-12);

  const Outcome rt = run({"fk", "planar2", "0,0"});
  ASSERT_EQ(rt.code, 0) << rt.err;
  EXPECT_NE(rt.out.find("tool"), std::string::npos);
  EXPECT_NE(rt.out.find("position  [2, 2.7, 0]"), std::string::npos) << rt.out;
  EXPECT_NE(rt.out.find("manipulability"), std::string::npos);
  EXPECT_NE(rt.out.find("sigma_min"), std::string::npos);
}

TEST_F(Cli, FkMatchesLibraryAndAcceptsSeparateArguments) {
  const coplan::RobotModel model = coplan::loadRobot("panda");
  coplan::VecX q(7);
  q << 0.3, -0.5, 0.2, -2.0, 0.1, 1.8, 0.4;
  coplan::KinematicsWorkspace ws(model);
  const coplan::Pose T = coplan::toolPose(model, ws, q);
  const double manip = coplan::manipulability(model, ws, q, false);

  const Outcome a = run({"fk", "panda", "0.3,-0.5,0.2,-2.0,0.1,1.8,0.4", "--json"});
  const Outcome b = run({"fk", "panda", "0.3", "-0.5", "0.2", "-2.0", "0.1", "1.8", "0.4", "--json"});
  const Outcome c = run({"fk", "panda", "0.3,", "-0.5", ",0.2", "-2.0,0.1", "1.8,0.4", "--json"});
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_EQ(a.out, c.out);
  const json j = json::parse(a.out);
  ASSERT_EQ(j["frames"].size(), 8u);
  const auto p = vec(j["tool"]["position"]);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(p[k], T.translation()[k] + 0.0);
  EXPECT_EQ(j["jacobian_rows"], "full");
  EXPECT_DOUBLE_EQ(j["manipulability"].get<double>(), manip);
  EXPECT_TRUE(j["within_limits"].get<bool>());
}

TEST_F(Cli, FkBadJointValues) {
  expectBadInput(run({"fk", "planar2", "0,0,0"}), "expected 2");
  expectBadInput(run({"fk", "planar2", "0"}), "expected 2");
  expectBadInput(run({"fk", "planar2", "0,abc"}), "'abc'");
  expectBadInput(run({"fk", "planar2", "0,nan"}), "'nan'");
  expectBadInput(run({"fk", "planar2"}), "Q");
}

// ---- ik --------------------------------------------------------------------------------------

std::string csv3(const std::vector<double>& v) { return join(v); }

TEST_F(Cli, IkRoundTripPanda) {
  const Outcome f = run({"fk", "panda", "0.3,-0.5,0.2,-2.0,0.1,1.8,0.4", "--json"});
  ASSERT_EQ(f.code, 0) << f.err;
  const json tool = json::parse(f.out)["tool"];
  const auto p = vec(tool["position"]);
  const auto rpy = vec(tool["rpy"]);

  // Full pose.
  const Outcome r = run({"ik", "panda", "--position", csv3(p), "--rpy", csv3(rpy), "--seed", "7", "--json"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["method"], "damped least squares");
  const auto q = vec(j["q"]);
  ASSERT_EQ(q.size(), 7u);
  const Outcome back = run({"fk", "panda", join(q), "--json"});
  ASSERT_EQ(back.code, 0) << back.err;
  const json tool2 = json::parse(back.out)["tool"];
  const auto p2 = vec(tool2["position"]);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(p2[k], p[k], 1e-5);
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      EXPECT_NEAR(tool2["rotation"][a][b].get<double>(), tool["rotation"][a][b].get<double>(), 1e-5);
    }
  }
  EXPECT_TRUE(json::parse(back.out)["within_limits"].get<bool>());

  // Position only, text output.
  const Outcome rp = run({"ik", "panda", "--position", csv3(p)});
  EXPECT_EQ(rp.code, 0) << rp.out << rp.err;
  EXPECT_NE(rp.out.find("status: converged"), std::string::npos) << rp.out;
  EXPECT_NE(rp.out.find("orientation error: n/a"), std::string::npos) << rp.out;

  // Far outside the reach of the arm (~0.9 m): a valid request without solution.
  const Outcome ru = run({"ik", "panda", "--position", "5,5,5", "--json"});
  EXPECT_EQ(ru.code, 1) << ru.out << ru.err;
  EXPECT_NE(json::parse(ru.out)["status"], "converged");
}

TEST_F(Cli, IkPlanar2ClosedFormBothBranches) {
  const double q1 = 0.6, q2 = 1.2;
  const Outcome f = run({"fk", "planar2", join(std::vector<double>{q1, q2}), "--json"});
  ASSERT_EQ(f.code, 0) << f.err;
  const auto p = vec(json::parse(f.out)["tool"]["position"]);

  const Outcome r = run({"ik", "planar2", "--position", csv3(p), "--near", "0.5,1.0", "--json"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["method"], "closed-form two-circle");
  EXPECT_EQ(j["status"], "converged");
  EXPECT_NEAR(j["q"][0].get<double>(), q1, 1e-9);
  EXPECT_NEAR(j["q"][1].get<double>(), q2, 1e-9);

  // Other elbow: q2' = -q2, q1' = q1 + 2 atan2(l2 s2, l1 + l2 c2), l1 = 0.5, l2 = 0.2.
  const double q1b = q1 + 2 * std::atan2(0.2 * std::sin(q2), 0.5 + 0.2 * std::cos(q2));
  const Outcome rb = run({"ik", "planar2", "--position", csv3(p), "--near", join(std::vector<double>{q1b, -q2})});
  ASSERT_EQ(rb.code, 0) << rb.out << rb.err;
  EXPECT_NE(rb.out.find("method: closed-form two-circle"), std::string::npos) << rb.out;
  const Outcome rbj = run({"ik", "planar2", "--position", csv3(p), "--near", join(std::vector<double>{q1b, -q2}), "--json"});
  const json jb = json::parse(rbj.out);
  EXPECT_NEAR(jb["q"][0].get<double>(), q1b, 1e-9);
  EXPECT_NEAR(jb["q"][1].get<double>(), -q2, 1e-9);

  // Beyond l1 + l2 = 0.7 from the shoulder at (2, 2, 0).
  const Outcome ru = run({"ik", "planar2", "--position", "2,3,0", "--json"});
  EXPECT_EQ(ru.code, 1) << ru.out << ru.err;
  EXPECT_EQ(json::parse(ru.out)["status"], "unreachable");
}

TEST_F(Cli, IkBadInput) {
  expectBadInput(run({"ik", "panda"}), "--position");
  expectBadInput(run({"ik", "panda", "--position", "1,2"}), "--position");
  expectBadInput(run({"ik", "panda", "--position", "1,2,3", "--rpy", "0,0"}), "--rpy");
  expectBadInput(run({"ik", "panda", "--position", "1,2,3", "--near", "0,0,0"}), "--near");
  expectBadInput(run({"ik", "panda", "--position", "1,2,3", "--seed", "abc"}), "--seed");
}

// ---- help, version, usage --------------------------------------------------------------------

TEST_F(Cli, HelpForEverySubcommand) {
  for (const std::string sub : {"", "robots", "dynamics", "fk", "ik"}) {
    SCOPED_TRACE(sub);
    std::vector<std::string> args;
    if (!sub.empty()) args.push_back(sub);
    args.push_back("--help");
    const Outcome r = run(args);
    EXPECT_EQ(r.code, 0);
    EXPECT_EQ(r.err, "");
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << r.out;
  }
  const Outcome top = run({"--help"});
  for (const std::string sub : {"robots", "dynamics", "fk", "ik"}) EXPECT_NE(top.out.find(sub), std::string::npos);
  const Outcome v = run({"--version"});
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out.rfind("coplan ", 0), 0u) << v.out;
}

TEST_F(Cli, UsageErrors) {
  expectBadInput(run({}), "subcommand");
  expectBadInput(run({"frobnicate"}), "frobnicate");
  expectBadInput(run({"robots", "--bogus"}), "--bogus");
}

// ---- check (scenes) --------------------------------------------------------------------------

TEST_F(Cli, CheckBundledSceneStartAndGoalFree) {
  const Outcome r = run({"check", (kSource / "scenes/panda_table_shelf.yaml").string(), "--json"});
  EXPECT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["collision_free"].get<bool>());
  ASSERT_EQ(j["configurations"].size(), 2u);
  EXPECT_EQ(j["configurations"][0]["name"], "start");
  EXPECT_GT(j["configurations"][1]["clearance"].get<double>(), 0.0);
  EXPECT_EQ(j["configurations"][1]["closest_pair"].size(), 2u);
}

TEST_F(Cli, CheckReportsCollidingPairsWithExitCode1) {
  // planar2 stretched straight up: the ball and the end-effector rod hit the block.
  const Outcome r = run({"check", (kSource / "scenes/planar2_thesis.yaml").string(), "--config", "up=1.5708,0"});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.out.find("up: IN COLLISION"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("block"), std::string::npos) << r.out;
  const Outcome ok = run({"check", (kSource / "scenes/planar2_thesis.yaml").string(), "--config", "low=0.2,0.3"});
  EXPECT_EQ(ok.code, 0) << ok.out << ok.err;
  EXPECT_NE(ok.out.find("low: collision-free"), std::string::npos) << ok.out;
}

TEST_F(Cli, CheckBadInput) {
  expectBadInput(run({"check", (kSource / "tests/data/scenes/bad_unknown_key.yaml").string()}), "unknown key 'strat'");
  expectBadInput(run({"check", (kSource / "scenes/planar2_thesis.yaml").string(), "--config", "x=1,2,3"}), "expected 2");
  expectBadInput(run({"check", (kSource / "scenes/planar2_thesis.yaml").string(), "--config", "1,2"}), "NAME=");
  expectBadInput(run({"check", "no_such_scene.yaml"}), "no_such_scene.yaml");
}

// ---- plan-and-verify / verify (issue 4) ----

TEST_F(Cli, PlanAndVerifyPlanar2WritesFilesAndVerifyAgrees) {
  const fs::path out = path("out");
  const Outcome r = run({"plan-and-verify", (kSource / "scenes/planar2_thesis.yaml").string(), "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("status: verified"), std::string::npos) << r.out;
  std::string th, qh;
  const auto traj = csvRows(readFile(out / "trajectory.csv"), &th);
  const auto tau = csvRows(readFile(out / "torques.csv"), &qh);
  EXPECT_EQ(th, "t,arm.q1,arm.q2,arm.qd1,arm.qd2,arm.qdd1,arm.qdd2");
  EXPECT_EQ(qh, "t,arm.tau1,arm.tau2");
  const json rep = json::parse(readFile(out / "report.json"));
  ASSERT_EQ(traj.size(), rep["verification"]["sample_count"].get<std::size_t>());
  EXPECT_EQ(tau.size(), traj.size());
  EXPECT_EQ(rep["status"], "verified");
  EXPECT_EQ(rep["exit_code"], 0);
  EXPECT_EQ(rep["planner"], "RRTConnect");
  for (const char* k : {"seed", "times", "path_waypoints", "duration", "retime_status", "retime_factor", "verdict",
                        "gravity_violation", "message"})
    EXPECT_TRUE(rep.contains(k)) << k;
  for (const char* k : {"min_clearance", "criteria", "first_violation", "robots", "peak_torque_ratio"})
    EXPECT_TRUE(rep["verification"].contains(k)) << k;
  EXPECT_NEAR(traj.back()[0], rep["duration"].get<double>(), 1e-9);
  EXPECT_EQ(rep["verification"]["robots"][0]["joints"].size(), 2u);

  const fs::path vout = path("vout");
  const Outcome v = run({"verify", (kSource / "scenes/planar2_thesis.yaml").string(), (out / "trajectory.csv").string(),
                         "--out", vout.string()});
  ASSERT_EQ(v.code, 0) << v.out << v.err;
  const json vrep = json::parse(readFile(vout / "report.json"));
  EXPECT_EQ(vrep["verdict"], rep["verdict"]);
  const double a = rep["verification"]["peak_torque_ratio"], b = vrep["verification"]["peak_torque_ratio"];
  EXPECT_NEAR(a, b, 1e-6 * a);
  EXPECT_EQ(vrep["verification"]["sample_count"], rep["verification"]["sample_count"]);

  // Injected violation: the same samples run 0.3 times as long (t*0.3, qd/0.3, qdd/0.09).
  std::string fast = th + "\n";
  for (const auto& row : traj) {
    std::vector<double> x = row;
    x[0] *= 0.3;
    for (int k = 0; k < 2; ++k) {
      x[3 + k] /= 0.3;
      x[5 + k] /= 0.09;
    }
    fast += join(x) + "\n";
  }
  writeFile(path("fast.csv"), fast);
  const Outcome f = run({"verify", (kSource / "scenes/planar2_thesis.yaml").string(), path("fast.csv").string()});
  EXPECT_EQ(f.code, 1) << f.out << f.err;
  EXPECT_TRUE(f.out.find("verdict: torque-limit") != std::string::npos ||
              f.out.find("verdict: velocity-limit") != std::string::npos ||
              f.out.find("verdict: acceleration-limit") != std::string::npos)
      << f.out;

  // A bad row names file, line and column.
  std::string bad = readFile(out / "trajectory.csv");
  bad.insert(bad.find('\n', bad.find('\n') + 1) + 1, "0.0015,x,1,2,3,4,5\n");
  writeFile(path("bad.csv"), bad);
  expectBadInput(run({"verify", (kSource / "scenes/planar2_thesis.yaml").string(), path("bad.csv").string()}),
                 "bad.csv:3:2");
}

// Issue 11: verify checks what the trajectory does, not what its columns claim.
// Joint 2 jumps from -0.3 to -0.1 rad in 1 ms (about 90x its speed limit) with qd = qdd = 0.
TEST_F(Cli, VerifyRejectsDerivativesThatDisagreeWithPositions) {
  const std::string scene = (kSource / "scenes/planar2_thesis.yaml").string();
  writeFile(path("jump.csv"),
            "t,arm.q1,arm.q2,arm.qd1,arm.qd2,arm.qdd1,arm.qdd2\n"
            "0,0.3,-0.3,0,0,0,0\n0.001,0.3,-0.1,0,0,0,0\n1.0,0.3,-0.1,0,0,0,0\n");
  const fs::path out = path("out");
  const Outcome r = run({"verify", scene, path("jump.csv").string(), "--out", out.string()});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("verdict: inconsistent-derivatives"), std::string::npos) << r.out;
  const json rep = json::parse(readFile(out / "report.json"));
  EXPECT_EQ(rep["verdict"], "inconsistent-derivatives");
  EXPECT_EQ(rep["verification"]["first_violation"]["name"], "arm/j2");
  EXPECT_EQ(rep["verification"]["first_violation"]["time"].get<double>(), 0.0);
  // The same rows as positions only: their derivatives come from the interpolating spline,
  // whose speed in the 1 ms step is far over the limit.
  writeFile(path("jump_q.csv"), "t,arm.q1,arm.q2\n0,0.3,-0.3\n0.001,0.3,-0.1\n1.0,0.3,-0.1\n");
  const fs::path qout = path("qout");
  const Outcome q = run({"verify", scene, path("jump_q.csv").string(), "--out", qout.string()});
  EXPECT_EQ(q.code, 1) << q.out << q.err;
  const json qrep = json::parse(readFile(qout / "report.json"));
  EXPECT_GT(qrep["verification"]["peak_velocity_ratio"].get<double>(), 10.0);
  EXPECT_EQ(qrep["interpolation"], "cubic spline on q, C2, clamped at rest; qd, qdd its derivatives");
  // At rest and consistent: verified.
  writeFile(path("rest.csv"), "t,arm.q1,arm.q2\n0,0.3,0.5\n1.0,0.3,0.5\n");
  const Outcome ok = run({"verify", scene, path("rest.csv").string()});
  EXPECT_EQ(ok.code, 0) << ok.out << ok.err;
  // Not starting at rest.
  writeFile(path("moving.csv"), "t,arm.q1,arm.q2,arm.qd1,arm.qd2\n0,0.3,0.5,0.1,0\n1.0,0.4,0.5,0.1,0\n");
  const Outcome mv = run({"verify", scene, path("moving.csv").string()});
  EXPECT_EQ(mv.code, 1) << mv.out << mv.err;
  EXPECT_NE(mv.out.find("verdict: not-at-rest"), std::string::npos) << mv.out;
}

// Sparse rows: start, a configuration inside the block at t = 10, start. At --sample-rate 1
// every row and the motion between them are checked (the check rate stays >= 1 kHz), so the
// verdict and its time are those of a 1 kHz output.
TEST_F(Cli, VerifySparseRowsAreCheckedWhateverTheSampleRate) {
  const std::string scene = (kSource / "scenes/planar2_thesis.yaml").string();
  writeFile(path("sparse.csv"), "t,arm.q1,arm.q2\n0,0.3,0.5\n10,1.5708,0\n20,0.3,0.5\n");
  std::vector<json> reps;
  for (const char* rate : {"1", "1000"}) {
    const fs::path out = path(std::string("out") + rate);
    const Outcome r = run({"verify", scene, path("sparse.csv").string(), "--sample-rate", rate, "--out", out.string()});
    EXPECT_EQ(r.code, 1) << r.out << r.err;
    EXPECT_NE(r.out.find("verdict: collision"), std::string::npos) << r.out;
    reps.push_back(json::parse(readFile(out / "report.json")));
  }
  ASSERT_EQ(reps.size(), 2u);
  EXPECT_EQ(reps[0]["verification"]["sample_count"], 21);
  EXPECT_GE(reps[0]["verification"]["check_rate"].get<double>(), 1000.0);
  const double t1 = reps[0]["verification"]["first_violation"]["time"], t2 = reps[1]["verification"]["first_violation"]["time"];
  EXPECT_LT(t1, 10.0);
  EXPECT_NEAR(t1, t2, 1e-3);
}

// Non-finite, absurd or out-of-range input is bad input naming file, line and column.
TEST_F(Cli, VerifyRejectsAbsurdInput) {
  const std::string scene = (kSource / "scenes/planar2_thesis.yaml").string();
  const std::string head = "t,arm.q1,arm.q2,arm.qd1,arm.qd2\n";
  writeFile(path("huge.csv"), head + "0,0.3,0.5,0,0\n1,0.3,0.5,1e200,0\n");
  expectBadInput(run({"verify", scene, path("huge.csv").string()}), "huge.csv:3:4");
  writeFile(path("nan.csv"), head + "0,0.3,0.5,0,0\n1,0.3,nan,0,0\n");
  expectBadInput(run({"verify", scene, path("nan.csv").string()}), "nan.csv:3:3");
  writeFile(path("back.csv"), head + "0,0.3,0.5,0,0\n1,0.3,0.5,0,0\n0.5,0.3,0.5,0,0\n");
  expectBadInput(run({"verify", scene, path("back.csv").string()}), "back.csv:4:1");
  writeFile(path("close.csv"), head + "0,0.3,0.5,0,0\n1e-9,0.3,0.5,0,0\n");
  expectBadInput(run({"verify", scene, path("close.csv").string()}), "close.csv:3:1");
  writeFile(path("ok.csv"), head + "0,0.3,0.5,0,0\n1,0.3,0.5,0,0\n");
  // 1e19: duration * rate once overflowed the cast to long and left 2 samples (issue 15).
  for (const char* rate : {"1e-320", "0.5", "1e6", "1e19"})
    expectBadInput(run({"verify", scene, path("ok.csv").string(), "--sample-rate", rate}), "sample");
  // A duration whose sample count overflows any integer: refused before anything is allocated.
  writeFile(path("long.csv"), head + "0,0.3,0.5,0,0\n1e9,0.3,0.5,0,0\n");
  expectBadInput(run({"verify", scene, path("long.csv").string()}), "maximum");
}

// A law whose velocity jumps (linear: the arm does not start from rest) is never verified.
TEST_F(Cli, PlanAndVerifyLinearLawIsNotExecutable) {
  const fs::path out = path("out");
  const Outcome r = run({"plan-and-verify", (kSource / "scenes/planar2_thesis.yaml").string(), "--time-law", "linear",
                         "--out", out.string()});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  const json rep = json::parse(readFile(out / "report.json"));
  EXPECT_EQ(rep["verdict"], "acceleration-limit");
  EXPECT_EQ(rep["retime_status"], "not-retimable");
  EXPECT_GT(rep["verification"]["velocity_jumps"].get<int>(), 0);
  EXPECT_EQ(rep["verification"]["first_violation"]["time"].get<double>(), 0.0);
  EXPECT_TRUE(rep["verification"]["first_violation"]["value"].is_null());  // infinite
}

TEST_F(Cli, PlanAndVerifyNarrowPassage) {
  const fs::path out = path("out");
  const Outcome r = run({"plan-and-verify", (kSource / "scenes/narrow_passage.yaml").string(), "--out", out.string(),
                         "--seed", "2"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(fs::exists(out / "trajectory.csv"));
  EXPECT_EQ(json::parse(readFile(out / "report.json"))["seed"], 2);
}

// Exit 3 writes report.json alone (status no-path), so no earlier run's files can remain.
TEST_F(Cli, PlanAndVerifyNoPathWritesOnlyTheReport) {
  writeFile(path("enclosed.yaml"),
            "name: enclosed\nrobots:\n  - {name: arm, robot: planar2}\nobstacles:\n  - name: post\n"
            "    pose: {xyz: [2, 2, 0.25]}\n    shapes:\n      - {type: box, size: [0.1, 0.1, 0.1]}\n"
            "task:\n  start: {arm: [0.3, 0.5]}\n  goal: {arm: [2.6, -0.4]}\n");
  const fs::path out = path("out");
  const Outcome r = run({"plan-and-verify", path("enclosed.yaml").string(), "--time-limit", "0.1", "--out", out.string()});
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("no-path"), std::string::npos) << r.out;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(out)) files.push_back(e.path().filename().string());
  EXPECT_EQ(files, std::vector<std::string>{"report.json"});
  const json rep = json::parse(readFile(out / "report.json"));
  EXPECT_EQ(rep["status"], "no-path");
  EXPECT_EQ(rep["exit_code"], 3);
  EXPECT_TRUE(rep["verdict"].is_null());
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().rfind(".coplan-", 0), std::string::npos) << e.path();
}

TEST_F(Cli, PlanAndVerifyBadScene) {
  writeFile(path("bad.yaml"), "name: bad\nrobots:\n  - {name: arm, robot: planar2, colour: red}\n");
  expectBadInput(run({"plan-and-verify", path("bad.yaml").string(), "--out", path("out").string()}), "bad.yaml");
  EXPECT_FALSE(fs::exists(path("out")));
}

TEST_F(Cli, PlanAndVerifyPlot) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot not on PATH";
  const fs::path out = path("out");
  const Outcome r =
      run({"plan-and-verify", (kSource / "scenes/planar2_thesis.yaml").string(), "--out", out.string(), "--plot"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  for (const char* f : {"positions.png", "velocities.png", "accelerations.png", "torques.png", "grasp_path.png",
                        "normalised.png"}) {
    ASSERT_TRUE(fs::exists(out / f)) << f << "\n" << r.err;
    EXPECT_GT(fs::file_size(out / f), 1000u) << f;
  }
  // The script is relative to DIR (it renders again there) and carries the limits and titles.
  std::ifstream gp_in(out / "plots.gp");
  const std::string gp((std::istreambuf_iterator<char>(gp_in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(gp.find(out.string()), std::string::npos);
  EXPECT_EQ(gp.find(kSource.string()), std::string::npos);
  EXPECT_NE(gp.find("retime factor"), std::string::npos);
  EXPECT_NE(gp.find("set multiplot layout 1,2"), std::string::npos);  // grasp path: top and side views
  std::size_t limit_lines = 0;  // two red limit lines per joint panel: 2 joints, 4 quantities
  for (std::size_t p = gp.find("with lines lw 1.5 linecolor rgb '#d00000'"); p != std::string::npos;
       p = gp.find("with lines lw 1.5 linecolor rgb '#d00000'", p + 1))
    ++limit_lines;
  EXPECT_EQ(limit_lines, 2u * 2u * 4u);
}


// ---- --time-law topp, --velocity-scaling, --acceleration-scaling (issue 13) ----
TEST_F(Cli, PlanAndVerifyToppLaw) {
  const fs::path out = path("out"), ref = path("ref");
  const std::string scene = (kSource / "scenes/planar2_thesis.yaml").string();
  json rep;
  planToppVerified(scene, out, rep);
  if (HasFatalFailure()) return;
  // The scene's own law on the same path (same seed) is never faster (docs/time-laws.md §8).
  const Outcome d = run({"plan-and-verify", scene, "--out", ref.string()});
  ASSERT_EQ(d.code, 0) << d.out << d.err;
  const json drep = json::parse(readFile(ref / "report.json"));
  EXPECT_LE(rep["duration"].get<double>(), drep["duration"].get<double>() * (1.0 + 1e-9));
}

// A cooperative scene with --time-law topp (docs/time-laws.md §8, Cooperative carrying): TOPP-RA
// times the object's path, verified, faster than the object's trapezoid on the same plan; the
// output written by the CLI verifies again with `coplan verify` (object motion from the joints).
// A law other than topp is ignored with a warning.
TEST_F(Cli, PlanAndVerifyCooperativeTopp) {
  const fs::path out = path("out"), ref = path("ref"), other = path("other");
  const std::string scene = (kSource / "scenes/two_arm_bar.yaml").string();
  json rep;
  planToppVerified(scene, out, rep);
  if (HasFatalFailure()) return;
  const Outcome d = run({"plan-and-verify", scene, "--sample-rate", "1000", "--out", ref.string()});
  ASSERT_EQ(d.code, 0) << d.out << d.err;
  const json drep = json::parse(readFile(ref / "report.json"));
  EXPECT_EQ(drep["time_law_used"], "trapezoid");
  EXPECT_LT(rep["duration"].get<double>(), drep["duration"].get<double>());
  const Outcome v = run({"verify", scene, (out / "trajectory.csv").string()});
  EXPECT_EQ(v.code, 0) << v.out << v.err;
  const Outcome q = run({"plan-and-verify", scene, "--time-law", "quintic", "--out", other.string()});
  EXPECT_EQ(q.code, 0) << q.err;
  EXPECT_NE(q.err.find("--time-law quintic does not apply to a cooperative scene"), std::string::npos) << q.err;
}

TEST_F(Cli, PlanAndVerifyScalingFactors) {
  const std::string scene = (kSource / "scenes/planar2_thesis.yaml").string();
  for (const char* bad : {"0", "1.5", "-0.2", "nan"}) {
    const Outcome r = run({"plan-and-verify", scene, "--velocity-scaling", bad, "--out", path("bad").string()});
    EXPECT_EQ(r.code, 2) << bad << r.err;
    EXPECT_NE(r.err.find("--velocity-scaling"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(path("bad")));
  }
  const Outcome a = run({"plan-and-verify", scene, "--acceleration-scaling", "0", "--out", path("bad").string()});
  EXPECT_EQ(a.code, 2) << a.err;
  // Half the speed and a quarter of the acceleration: every rest-to-rest trapezoid or actuator
  // segment takes exactly twice as long (T = v/a + D/v, or 2 sqrt(c D)), same path, same seed.
  const fs::path one = path("one"), half = path("half");
  ASSERT_EQ(run({"plan-and-verify", scene, "--path", "point-to-point", "--out", one.string()}).code, 0);
  const Outcome h = run({"plan-and-verify", scene, "--path", "point-to-point", "--velocity-scaling", "0.5",
                         "--acceleration-scaling", "0.25", "--out", half.string()});
  ASSERT_EQ(h.code, 0) << h.out << h.err;
  const json r1 = json::parse(readFile(one / "report.json")), r2 = json::parse(readFile(half / "report.json"));
  EXPECT_EQ(r2["velocity_scaling"], 0.5);
  EXPECT_EQ(r2["acceleration_scaling"], 0.25);
  EXPECT_NEAR(r2["duration"].get<double>(), 2.0 * r1["duration"].get<double>(), 1e-9 * r1["duration"].get<double>());
  EXPECT_LE(r2["verification"]["peak_velocity_ratio"].get<double>(), 0.5 + 1e-9);
}

// The jerk-limited law and the jerk check (docs/time-laws.md §9) through the CLI.
TEST_F(Cli, PlanAndVerifyDoubleSAndTheJerkCheck) {
  const std::string panda = (kSource / "scenes/panda_table_shelf.yaml").string();
  const std::string planar = (kSource / "scenes/planar2_thesis.yaml").string();
  // Robots without j_max: refused before planning, nothing written.
  const Outcome no_j = run({"plan-and-verify", planar, "--time-law", "double-s", "--path", "point-to-point", "--out",
                            path("bad").string()});
  EXPECT_EQ(no_j.code, 2) << no_j.err;
  EXPECT_NE(no_j.err.find("has no j_max"), std::string::npos) << no_j.err;
  EXPECT_FALSE(fs::exists(path("bad")));
  const Outcome no_check = run({"plan-and-verify", planar, "--check-jerk", "--out", path("bad").string()});
  EXPECT_EQ(no_check.code, 2) << no_check.err;
  EXPECT_NE(no_check.err.find("--check-jerk: no joint"), std::string::npos) << no_check.err;
  const Outcome bad_scale = run({"plan-and-verify", panda, "--time-law", "double-s", "--path", "point-to-point",
                                 "--jerk-scaling", "0", "--out", path("bad").string()});
  EXPECT_EQ(bad_scale.code, 2) << bad_scale.err;
  EXPECT_NE(bad_scale.err.find("--jerk-scaling"), std::string::npos) << bad_scale.err;
  EXPECT_FALSE(fs::exists(path("bad")));
  // The double-S law on the Panda: verified with the jerk checked, at the jerk limit.
  const fs::path ds = path("ds"), trap = path("trap"), plain = path("plain");
  const Outcome d = run({"plan-and-verify", panda, "--time-law", "double-s", "--path", "point-to-point", "--out", ds.string()});
  ASSERT_EQ(d.code, 0) << d.out << d.err;
  EXPECT_NE(d.out.find("peak jerk ratio: 1 (checked)"), std::string::npos) << d.out;
  const json rd = json::parse(readFile(ds / "report.json"));
  EXPECT_EQ(rd["time_law_used"], "double-s");
  EXPECT_EQ(rd["check_jerk"], true);
  EXPECT_EQ(rd["verification"]["jerk_checked"], true);
  EXPECT_LE(rd["verification"]["peak_jerk_ratio"].get<double>(), 1 + 1e-6);
  EXPECT_EQ(rd["verification"]["acceleration_jumps"], 0);
  EXPECT_TRUE(rd["verification"]["robots"][0]["joints"][0].contains("jerk"));
  // The trapezoid with --check-jerk: its acceleration steps fail, not retimable.
  const Outcome t = run({"plan-and-verify", panda, "--check-jerk", "--path", "point-to-point", "--out", trap.string()});
  EXPECT_EQ(t.code, 1) << t.out << t.err;
  EXPECT_NE(t.out.find("first violation: jerk-limit at t = 0 s: panda/panda_joint"), std::string::npos) << t.out;
  const json rt = json::parse(readFile(trap / "report.json"));
  EXPECT_EQ(rt["verdict"], "jerk-limit");
  EXPECT_EQ(rt["retime_status"], "not-retimable");
  EXPECT_LE(rt["duration"].get<double>(), rd["duration"].get<double>());
  // Without it the default is unchanged: verified, the jerk reported but not checked.
  const Outcome p = run({"plan-and-verify", panda, "--path", "point-to-point", "--out", plain.string()});
  ASSERT_EQ(p.code, 0) << p.out << p.err;
  const json rp = json::parse(readFile(plain / "report.json"));
  EXPECT_EQ(rp["verification"]["jerk_checked"], false);
  EXPECT_GT(rp["verification"]["acceleration_jumps"].get<int>(), 0);
  EXPECT_NE(p.out.find("(not checked; --check-jerk)"), std::string::npos) << p.out;
  // A robot without jerk limits: the jerk fields are null.
  const fs::path pl = path("pl");
  ASSERT_EQ(run({"plan-and-verify", planar, "--out", pl.string()}).code, 0);
  const json rpl = json::parse(readFile(pl / "report.json"));
  EXPECT_TRUE(rpl["verification"]["peak_jerk_ratio"].is_null());
  // `coplan verify --check-jerk` on the double-S trajectory file (q, qd, qdd at 1 kHz).
  const Outcome v = run({"verify", panda, (ds / "trajectory.csv").string(), "--check-jerk"});
  EXPECT_EQ(v.code, 0) << v.out << v.err;
  const Outcome vt = run({"verify", panda, (trap / "trajectory.csv").string(), "--check-jerk"});
  EXPECT_EQ(vt.code, 1) << vt.out << vt.err;
  EXPECT_NE(vt.out.find("jerk-limit"), std::string::npos) << vt.out;
}

}  // namespace

// `coplan planners` lists exactly the library's planner registry, with its parameter names.
TEST_F(Cli, PlannersListsTheRegistry) {
  const Outcome r = run({"planners"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ls = lines(r.out);
  const auto& names = coplan::planner::plannerNames();
  ASSERT_EQ(ls.size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(ls[i].rfind(names[i] + " ", 0), 0u) << ls[i];
  for (const char* required : {"PRM", "PRMstar", "LazyPRM", "LazyPRMstar", "RRT", "RRTConnect", "RRTstar", "BiTRRT", "KPIECE1"})
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  const Outcome j = run({"planners", "--json"});
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_NE(j.out.find("\"RRTConnect\""), std::string::npos);
  EXPECT_NE(j.out.find("\"range\""), std::string::npos);
}

// Cooperative scene (thesis 4.8, two planar2 arms carrying the bar): planCooperative through
// the CLI writes the four files with both arms' columns, the grasp wrenches and the object pose.
TEST_F(Cli, PlanAndVerifyCooperativeThesis48) {
  const fs::path out = path("out");
  const Outcome r = run({"plan-and-verify", (kSource / "scenes/thesis_4_8.yaml").string(), "--out", out.string(),
                         "--time-limit", "2"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("status: verified"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("SE2"), std::string::npos) << r.out;
  std::string th, qh, oh;
  const auto traj = csvRows(readFile(out / "trajectory.csv"), &th);
  const auto tau = csvRows(readFile(out / "torques.csv"), &qh);
  const auto obj = csvRows(readFile(out / "object.csv"), &oh);
  EXPECT_EQ(th,
            "t,arm1.q1,arm1.q2,arm1.qd1,arm1.qd2,arm1.qdd1,arm1.qdd2,"
            "arm2.q1,arm2.q2,arm2.qd1,arm2.qd2,arm2.qdd1,arm2.qdd2");
  EXPECT_EQ(qh,
            "t,arm1.tau1,arm1.tau2,arm2.tau1,arm2.tau2,"
            "arm1.fx,arm1.fy,arm1.fz,arm1.mx,arm1.my,arm1.mz,arm2.fx,arm2.fy,arm2.fz,arm2.mx,arm2.my,arm2.mz");
  EXPECT_EQ(oh, "t,x,y,z,qw,qx,qy,qz");
  ASSERT_GT(traj.size(), 10u);
  EXPECT_EQ(tau.size(), traj.size());
  ASSERT_EQ(obj.size(), traj.size());
  for (std::size_t k = 0; k < traj.size(); ++k) {
    ASSERT_EQ(tau[k].size(), 17u);
    ASSERT_EQ(obj[k].size(), 8u);
    EXPECT_EQ(obj[k][0], traj[k][0]);
    EXPECT_NEAR(std::hypot(std::hypot(obj[k][4], obj[k][5]), std::hypot(obj[k][6], obj[k][7])), 1.0, 1e-9);
  }
  // Start pose of the scene; at rest the carriers' vertical forces hold the bar up (4.624 kg):
  // their sum lies between 0.9 m g and m g (the turn about P starts by lowering the CG).
  EXPECT_NEAR(obj[0][2], 1.1447357, 1e-9);
  EXPECT_NEAR(obj[0][3], 0.4351698, 1e-9);
  const double fz = tau[0][7] + tau[0][13];
  EXPECT_GT(fz, 0.9 * 4.624 * 9.81);
  EXPECT_LT(fz, 4.624 * 9.81 + 1e-6);
  const json rep = json::parse(readFile(out / "report.json"));
  EXPECT_EQ(rep["cooperative"], true);
  EXPECT_EQ(rep["status"], "verified");
  EXPECT_EQ(rep["exit_code"], 0);
  EXPECT_EQ(rep["object_space"], "SE2");
  EXPECT_EQ(rep["load_distribution"], "minimum-norm");
  ASSERT_EQ(rep["carriers"].size(), 2u);
  EXPECT_EQ(rep["carriers"][0]["robot"], "arm1");
  EXPECT_EQ(rep["carriers"][1]["type"], "ball");
  EXPECT_EQ(rep["verification"]["sample_count"].get<std::size_t>(), traj.size());
  EXPECT_NEAR(traj.back()[0], rep["duration"].get<double>(), 1e-9);
  const double p1 = rep["peak_torque_ratios"]["arm1"], p2 = rep["peak_torque_ratios"]["arm2"];
  EXPECT_GT(p1, 0.0);
  EXPECT_NEAR(std::max(p1, p2), rep["verification"]["peak_torque_ratio"].get<double>(), 1e-12);

  // verify applies the same load split (the object's motion from arm1's rigid grasp): its
  // torques agree with plan-and-verify's, which use the planned object motion.
  const fs::path vout = path("vout");
  const Outcome v = run({"verify", (kSource / "scenes/thesis_4_8.yaml").string(), (out / "trajectory.csv").string(),
                         "--out", vout.string()});
  ASSERT_EQ(v.code, 0) << v.out << v.err;
  const json vrep = json::parse(readFile(vout / "report.json"));
  EXPECT_EQ(vrep["load_distribution"], "minimum-norm");
  const double pv = rep["verification"]["peak_torque_ratio"], vv = vrep["verification"]["peak_torque_ratio"];
  EXPECT_NEAR(vv, pv, 0.01 * pv);
  const auto vtau = csvRows(readFile(vout / "torques.csv"));
  ASSERT_EQ(vtau.size(), tau.size());
  double worst = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < tau.size(); ++k)
    for (std::size_t c = 1; c < 5; ++c) {
      worst = std::max(worst, std::abs(vtau[k][c] - tau[k][c]));
      scale = std::max(scale, std::abs(tau[k][c]));
    }
  // The joints follow IK knots by splines, so the object they carry deviates slightly from the
  // planned motion whose load plan-and-verify applies: about 1 % of the largest torque here.
  EXPECT_LT(worst, 0.02 * scale) << "largest torque difference " << worst << " N m of " << scale;
}

// Two Puma 560s carrying the bar with rigid grasps (the object's motion from the first one's
// tool): verify applies the same load split as plan-and-verify; before issue 11 it ignored the
// bar and reported a lower peak torque.
TEST_F(Cli, VerifyCooperativeRigidGraspsAgreesWithPlanAndVerify) {
  const std::string scene = (kSource / "scenes/two_arm_bar.yaml").string();
  const fs::path out = path("out"), vout = path("vout");
  const Outcome r = run({"plan-and-verify", scene, "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const Outcome v = run({"verify", scene, (out / "trajectory.csv").string(), "--out", vout.string()});
  ASSERT_EQ(v.code, 0) << v.out << v.err;
  const json rep = json::parse(readFile(out / "report.json")), vrep = json::parse(readFile(vout / "report.json"));
  EXPECT_EQ(vrep["load_distribution"], "minimum-norm");
  const double pv = rep["verification"]["peak_torque_ratio"], vv = vrep["verification"]["peak_torque_ratio"];
  EXPECT_NEAR(vv, pv, 0.01 * pv);
  // Sample by sample, every joint of both arms.
  const auto tau = csvRows(readFile(out / "torques.csv")), vtau = csvRows(readFile(vout / "torques.csv"));
  ASSERT_EQ(vtau.size(), tau.size());
  double worst = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < tau.size(); ++k)
    for (std::size_t c = 1; c < 13; ++c) {
      worst = std::max(worst, std::abs(vtau[k][c] - tau[k][c]));
      scale = std::max(scale, std::abs(tau[k][c]));
    }
  EXPECT_LT(worst, 0.02 * scale) << "largest torque difference " << worst << " N m of " << scale;
}

// Two redundant carriers (issue 14): plan-and-verify's trajectory of the two Pandas passes
// `verify`, whose load split takes the box's motion from the left Panda's joints (not from the
// planned object motion), with the same torques sample by sample.
TEST_F(Cli, VerifyTwoPandaBoxAgreesWithPlanAndVerify) {
  const std::string scene = (kSource / "scenes/two_panda_box.yaml").string();
  const fs::path out = path("out"), vout = path("vout");
  const Outcome r = run({"plan-and-verify", scene, "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const Outcome v = run({"verify", scene, (out / "trajectory.csv").string(), "--out", vout.string()});
  ASSERT_EQ(v.code, 0) << v.out << v.err;
  const json rep = json::parse(readFile(out / "report.json")), vrep = json::parse(readFile(vout / "report.json"));
  EXPECT_EQ(rep["cooperative"], true);
  const double pv = rep["verification"]["peak_torque_ratio"], vv = vrep["verification"]["peak_torque_ratio"];
  EXPECT_NEAR(vv, pv, 0.01 * pv);
  const auto tau = csvRows(readFile(out / "torques.csv")), vtau = csvRows(readFile(vout / "torques.csv"));
  ASSERT_EQ(vtau.size(), tau.size());
  double worst = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < tau.size(); ++k)
    for (std::size_t c = 1; c < 15; ++c) {  // t, then left.tau1..7, right.tau1..7
      worst = std::max(worst, std::abs(vtau[k][c] - tau[k][c]));
      scale = std::max(scale, std::abs(tau[k][c]));
    }
  EXPECT_LT(worst, 0.02 * scale) << "largest torque difference " << worst << " N m of " << scale;
}
