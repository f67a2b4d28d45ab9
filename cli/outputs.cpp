// Output files of plan-and-verify and verify (outputs.hpp).

#include "outputs.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "coplan/geometry/kinematics.hpp"
#include "format.hpp"
#include "parse.hpp"

namespace coplan::cli {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using namespace coplan::planner;

namespace {

void header(std::string& out, const CollisionModel& model, std::initializer_list<const char*> kinds) {
  out += "t";
  for (int i = 0; i < model.robotCount(); ++i)
    for (const char* k : kinds)
      for (int j = 1; j <= model.robot(i).dof(); ++j) out += "," + model.robotName(i) + "." + k + std::to_string(j);
  out += "\n";
}

// One row per sample: t, the robots' blocks of `mats`, then the rows of `extra` (if any).
void rows(std::string& out, const CollisionModel& model, const Samples& s, std::initializer_list<const MatX*> mats,
          const MatX* extra = nullptr) {
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    const Eigen::Index c = static_cast<Eigen::Index>(k);
    out += formatFull(s.t[k]);
    for (int i = 0; i < model.robotCount(); ++i)
      for (const MatX* m : mats)
        for (int j = 0; j < model.robot(i).dof(); ++j) out += "," + formatFull((*m)(model.robotOffset(i) + j, c));
    if (extra != nullptr)
      for (Eigen::Index r = 0; r < extra->rows(); ++r) out += "," + formatFull((*extra)(r, c));
    out += "\n";
  }
}

ordered_json number(double x) { return std::isfinite(x) ? ordered_json(x) : ordered_json(nullptr); }

}  // namespace

std::string trajectoryCsv(const CollisionModel& model, const Samples& s) {
  std::string out;
  header(out, model, {"q", "qd", "qdd"});
  rows(out, model, s, {&s.q, &s.qd, &s.qdd});
  return out;
}

std::string torquesCsv(const CollisionModel& model, const Samples& s, const std::vector<std::string>& extra_names,
                       const MatX* extra) {
  if (extra != nullptr && (extra->rows() != static_cast<Eigen::Index>(extra_names.size()) ||
                           extra->cols() != static_cast<Eigen::Index>(s.t.size())))
    throw std::invalid_argument("torquesCsv: extra columns do not match the names or the samples");
  std::string out;
  header(out, model, {"tau"});
  if (extra != nullptr) {
    out.pop_back();  // the header's newline
    for (const std::string& n : extra_names) out += "," + n;
    out += "\n";
  }
  rows(out, model, s, {&s.tau}, extra);
  return out;
}

std::string seriesCsv(const std::vector<double>& t, const std::vector<std::string>& names, const MatX& values) {
  if (values.rows() != static_cast<Eigen::Index>(names.size()) || values.cols() != static_cast<Eigen::Index>(t.size()))
    throw std::invalid_argument("seriesCsv: values do not match the names or the times");
  std::string out = "t";
  for (const std::string& n : names) out += "," + n;
  out += "\n";
  for (std::size_t k = 0; k < t.size(); ++k) {
    out += formatFull(t[k]);
    for (Eigen::Index r = 0; r < values.rows(); ++r) out += "," + formatFull(values(r, static_cast<Eigen::Index>(k)));
    out += "\n";
  }
  return out;
}

ordered_json violationJson(const CollisionModel& model, const Violation& v) {
  (void)model;
  ordered_json j;
  j["kind"] = toString(v.kind);
  j["joint"] = v.joint;
  j["name"] = v.name;
  j["time"] = v.time;
  j["value"] = number(v.value);  // null: infinite (a velocity jump)
  j["limit"] = number(v.limit);
  j["q"] = v.q.size() > 0 ? vecJson(v.q) : ordered_json::array();
  return j;
}

std::pair<double, std::string> peakTorque(const CollisionModel& model, const VerificationReport& r) {
  double best = 0.0;
  std::string name;
  for (int i = 0; i < model.robotCount(); ++i)
    for (int j = 0; j < model.robot(i).dof(); ++j) {
      const std::size_t k = static_cast<std::size_t>(model.robotOffset(i) + j);
      if (k < r.torque.size() && (name.empty() || r.torque[k].ratio > best)) {
        best = r.torque[k].ratio;
        name = model.robotName(i) + "/" + model.robot(i).joints[static_cast<std::size_t>(j)].name;
      }
    }
  return {best, name};
}

ordered_json verificationJson(const CollisionModel& model, const VerificationReport& r) {
  ordered_json j;
  j["verdict"] = toString(r.verdict);
  j["sample_count"] = r.sample_count;
  j["check_rate"] = r.check_rate;
  j["checked_states"] = r.checked_states;
  j["chord_deviation"] = r.chord_deviation;
  j["violation_count"] = r.violation_count;
  j["velocity_jumps"] = r.velocity_jumps;
  j["peak_torque_ratio"] = r.peakTorqueRatio();
  j["peak_velocity_ratio"] = r.peakVelocityRatio();
  j["peak_acceleration_ratio"] = r.peakAccelerationRatio();
  ordered_json robots = ordered_json::array();
  for (int i = 0; i < model.robotCount(); ++i) {
    ordered_json jr;
    jr["name"] = model.robotName(i);
    ordered_json joints = ordered_json::array();
    for (int q = 0; q < model.robot(i).dof(); ++q) {
      const std::size_t k = static_cast<std::size_t>(model.robotOffset(i) + q);
      ordered_json jj;
      jj["joint"] = model.robot(i).joints[static_cast<std::size_t>(q)].name;
      auto peak = [&](const std::vector<JointPeak>& p) {
        ordered_json x;
        x["ratio"] = k < p.size() ? p[k].ratio : 0.0;
        x["time"] = k < p.size() ? p[k].time : 0.0;
        return x;
      };
      jj["torque"] = peak(r.torque);
      jj["velocity"] = peak(r.velocity);
      jj["acceleration"] = peak(r.acceleration);
      joints.push_back(jj);
    }
    jr["joints"] = joints;
    robots.push_back(jr);
  }
  j["robots"] = robots;
  j["min_clearance"] = number(r.min_clearance);  // null: no distance query (or no pairs)
  j["min_clearance_time"] = r.min_clearance_time;
  j["criteria"] = {{"duration", r.criteria.duration},
                   {"quadratic_effort", r.criteria.quadratic_effort},
                   {"mixed", r.criteria.mixed},
                   {"beta", r.criteria.beta}};
  j["first_violation"] = r.first_violation ? violationJson(model, *r.first_violation) : ordered_json(nullptr);
  return j;
}

void writeOutputDir(const std::string& dir_arg, const std::vector<std::pair<std::string, std::string>>& files) {
  std::string dir = dir_arg;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw UsageError("--out " + dir + ": exists and is not a directory");
    for (const auto& [name, content] : files) writeFileAtomically(dir + "/" + name, content);
    return;
  }
  std::string tmpl = dir + ".tmp-XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (::mkdtemp(buf.data()) == nullptr)
    throw UsageError("--out " + dir + ": cannot create temporary directory: " + std::strerror(errno));
  const std::string tmp(buf.data());
  try {
    const mode_t mask = ::umask(0);  // mkdtemp gives 0700; use what mkdir would
    ::umask(mask);
    ::chmod(tmp.c_str(), 0777 & ~mask);
    for (const auto& [name, content] : files) writeFileAtomically(tmp + "/" + name, content);
    if (std::rename(tmp.c_str(), dir.c_str()) != 0)
      throw UsageError("--out " + dir + ": cannot rename " + tmp + " into place: " + std::strerror(errno));
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

namespace {

bool onPath(const std::string& exe) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::string p = path;
  std::size_t start = 0;
  while (start <= p.size()) {
    std::size_t end = p.find(':', start);
    if (end == std::string::npos) end = p.size();
    const std::string d = p.substr(start, end - start);
    const std::string f = (d.empty() ? "." : d) + "/" + exe;
    if (::access(f.c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

// Single-quoted for the shell and gnuplot: ' inside becomes '\''.
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string gpString(const std::string& s) {  // gnuplot double-quoted string
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

}  // namespace

bool plotOutputs(const std::string& dir, const CollisionModel& model, const Samples& s) {
  if (!onPath("gnuplot")) {
    std::cerr << "coplan: warning: --plot: gnuplot not found on PATH; no figures written\n";
    return false;
  }
  // Grasp-point path by forward kinematics at every sample (world frame, m).
  std::string grasp = "t";
  for (int i = 0; i < model.robotCount(); ++i)
    for (const char* a : {"x", "y", "z"}) grasp += "," + model.robotName(i) + "." + a;
  grasp += "\n";
  std::vector<KinematicsWorkspace> ws;
  for (int i = 0; i < model.robotCount(); ++i) ws.emplace_back(model.robot(i));
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    grasp += formatFull(s.t[k]);
    for (int i = 0; i < model.robotCount(); ++i) {
      const VecX q = s.q.col(static_cast<Eigen::Index>(k)).segment(model.robotOffset(i), model.robot(i).dof());
      const Vec3 p = toolPose(model.robot(i), ws[static_cast<std::size_t>(i)], q).translation();
      for (int a = 0; a < 3; ++a) grasp += "," + formatFull(p[a]);
    }
    grasp += "\n";
  }
  writeFileAtomically(dir + "/grasp_path.csv", grasp);

  // Column c of trajectory.csv (1-based): t, then per robot n q, n qd, n qdd.
  std::string gp = "set terminal pngcairo noenhanced size 1000,600\nset datafile separator ','\nset key outside right\n"
                   "set grid\nset xlabel 't (s)'\n";
  auto plotFigure = [&](const std::string& png, const std::string& file, const std::string& ylabel, int block,
                        int blocks, bool limits) {
    gp += "set output " + gpString(dir + "/" + png) + "\nset ylabel " + gpString(ylabel) + "\nplot ";
    bool first = true;
    int col = 2;
    for (int i = 0; i < model.robotCount(); ++i) {
      const RobotModel& m = model.robot(i);
      for (int j = 0; j < m.dof(); ++j) {
        const int c = col + block * m.dof() + j;
        gp += std::string(first ? "" : ", ") + gpString(dir + "/" + file) + " every ::1 using 1:" +
              std::to_string(c) + " with lines title " +
              gpString(model.robotName(i) + "/" + m.joints[static_cast<std::size_t>(j)].name);
        first = false;
        if (limits) {
          const double lim = m.joints[static_cast<std::size_t>(j)].limits.effort_max;
          gp += ", " + formatFull(lim) + " with lines dashtype 2 linecolor " + std::to_string(j + 1) +
                " notitle, " + formatFull(-lim) + " with lines dashtype 2 linecolor " + std::to_string(j + 1) +
                " notitle";
        }
      }
      col += blocks * m.dof();
    }
    gp += "\n";
  };
  plotFigure("positions.png", "trajectory.csv", "q (rad or m)", 0, 3, false);
  plotFigure("velocities.png", "trajectory.csv", "qd (rad/s or m/s)", 1, 3, false);
  plotFigure("accelerations.png", "trajectory.csv", "qdd (rad/s^2 or m/s^2)", 2, 3, false);
  plotFigure("torques.png", "torques.csv", "torque (N m or N), dashed: +-limit", 0, 1, true);
  gp += "set output " + gpString(dir + "/grasp_path.png") + "\nset ylabel 'grasp point, world frame (m)'\nplot ";
  for (int i = 0; i < model.robotCount(); ++i)
    for (int a = 0; a < 3; ++a)
      gp += std::string(i + a == 0 ? "" : ", ") + gpString(dir + "/grasp_path.csv") + " every ::1 using 1:" +
            std::to_string(2 + 3 * i + a) + " with lines title " +
            gpString(model.robotName(i) + " " + std::string(1, "xyz"[a]));
  gp += "\nunset output\n";
  const std::string script = dir + "/plots.gp";
  writeFileAtomically(script, gp);
  const std::string cmd = "gnuplot " + quoted(script) + " 1>&2";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::cerr << "coplan: warning: --plot: gnuplot failed (status " << rc << "); see " << script << "\n";
    return false;
  }
  return true;
}

}  // namespace coplan::cli
