// Output files of plan-and-verify and verify (outputs.hpp).

#include "outputs.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdint>
#include <cstdio>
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

// ---------------------------------------------------------------------------------------
// The output directory: a temporary beside the target, swapped in at the end.

namespace {

// State of the one uncommitted temporary directory, for the signal handler (static storage,
// plain types only; set before the handler can see them, cleared before commit's unblock).
char g_tmp_path[PATH_MAX];
volatile sig_atomic_t g_tmp_fd = -1;
volatile sig_atomic_t g_child = 0;  // gnuplot's pid while it runs

struct LinuxDirent64 {  // the kernel's struct linux_dirent64
  std::uint64_t d_ino;
  std::int64_t d_off;
  unsigned short d_reclen;
  unsigned char d_type;
  char d_name[];
};

// Removes the files of the directory open as `fd` and the directory `path` itself; only
// async-signal-safe calls (getdents64 is a raw system call).
void removeTreeSignalSafe(int fd, const char* path) {
  alignas(8) static char buf[4096];
  for (int pass = 0; pass < 4; ++pass) {
    bool any = false;
    ::lseek(fd, 0, SEEK_SET);
    for (;;) {
      const long n = ::syscall(SYS_getdents64, fd, buf, sizeof buf);
      if (n <= 0) break;
      for (long off = 0; off < n;) {
        const auto* d = reinterpret_cast<const LinuxDirent64*>(buf + off);
        off += d->d_reclen;
        const char* name = d->d_name;
        if (name[0] == '.' && (name[1] == '\0' || (name[1] == '.' && name[2] == '\0'))) continue;
        ::unlinkat(fd, name, 0);
        any = true;
      }
    }
    if (!any) break;
  }
  ::rmdir(path);
}

extern "C" void onTerminatingSignal(int sig) {
  const int fd = g_tmp_fd;
  if (fd >= 0) {
    const pid_t child = g_child;
    if (child > 0) {
      ::kill(child, SIGKILL);
      ::waitpid(child, nullptr, 0);
    }
    removeTreeSignalSafe(fd, g_tmp_path);
    g_tmp_fd = -1;
  }
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
}

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

void installHandlers() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  struct sigaction sa {};
  sa.sa_handler = onTerminatingSignal;
  sigemptyset(&sa.sa_mask);
  for (const int s : kSignals) sigaddset(&sa.sa_mask, s);
  for (const int s : kSignals) {
    struct sigaction old {};
    ::sigaction(s, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // e.g. nohup: keep ignoring
    ::sigaction(s, &sa, nullptr);
  }
}

sigset_t blockedSignals() {
  sigset_t set;
  sigemptyset(&set);
  for (const int s : kSignals) sigaddset(&set, s);
  return set;
}

std::string errnoText() { return std::strerror(errno); }

}  // namespace

const std::vector<std::string>& outputFileNames() {
  static const std::vector<std::string> names = {
      "trajectory.csv", "torques.csv", "object.csv",        "report.json",   "grasp_path.csv", "plots.gp",
      "positions.png",  "velocities.png", "accelerations.png", "torques.png", "grasp_path.png",
      "view.html"};
  return names;
}

OutputDir::OutputDir(const std::string& dir_arg) {
  std::string dir = dir_arg;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  if (dir.empty()) throw UsageError("--out: empty directory name");
  dir_ = dir;
  const fs::path p(dir);
  const std::string leaf = p.filename().string();
  if (leaf == "." || leaf == ".." || dir == "/")
    throw UsageError("--out " + dir + ": name a directory of its own (coplan replaces the whole directory)");
  fs::path parent = p.parent_path();
  if (parent.empty()) parent = ".";
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw UsageError("--out " + dir + ": cannot create the parent directory " + parent.string() + ": " + ec.message());
  struct stat st {};
  if (::lstat(dir.c_str(), &st) == 0) {
    if (S_ISLNK(st.st_mode))
      throw UsageError("--out " + dir + ": is a symbolic link; give the directory itself (coplan replaces it as a whole)");
    if (!S_ISDIR(st.st_mode)) throw UsageError("--out " + dir + ": exists and is not a directory");
    const auto& known = outputFileNames();
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      const bool regular = it->is_regular_file(ec) && !it->is_symlink(ec);
      if (!regular || std::find(known.begin(), known.end(), name) == known.end())
        throw UsageError("--out " + dir + ": holds '" + name +
                         "', which coplan does not write; coplan replaces the whole directory, so give a new or "
                         "empty directory, or one of an earlier run");
    }
    if (ec) throw UsageError("--out " + dir + ": cannot list: " + ec.message());
  } else if (errno != ENOENT) {
    throw UsageError("--out " + dir + ": " + errnoText());
  }
  std::string tmpl = (parent / ".coplan-XXXXXX").string();
  if (tmpl.size() >= sizeof g_tmp_path) throw UsageError("--out " + dir + ": path too long");
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (g_tmp_fd >= 0) throw std::logic_error("OutputDir: only one at a time");
  installHandlers();
  // The handler must never see a half-set state: block the signals while it is set.
  const sigset_t block = blockedSignals();
  sigset_t old;
  ::sigprocmask(SIG_BLOCK, &block, &old);
  if (::mkdtemp(buf.data()) == nullptr) {
    const std::string err = errnoText();
    ::sigprocmask(SIG_SETMASK, &old, nullptr);
    throw UsageError("--out " + dir + ": cannot create a temporary directory in " + parent.string() + ": " + err);
  }
  tmp_ = buf.data();
  const int fd = ::open(tmp_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    const std::string err = errnoText();
    ::rmdir(tmp_.c_str());
    ::sigprocmask(SIG_SETMASK, &old, nullptr);
    throw UsageError("--out " + dir + ": cannot open " + tmp_ + ": " + err);
  }
  std::memcpy(g_tmp_path, tmp_.c_str(), tmp_.size() + 1);
  g_tmp_fd = fd;
  ::sigprocmask(SIG_SETMASK, &old, nullptr);
  const mode_t mask = ::umask(0);  // mkdtemp gives 0700; use what mkdir would
  ::umask(mask);
  ::chmod(tmp_.c_str(), 0777 & ~mask);
}

OutputDir::~OutputDir() {
  if (!committed_) discard();
}

void OutputDir::discard() noexcept {
  const sigset_t block = blockedSignals();
  sigset_t old;
  ::sigprocmask(SIG_BLOCK, &block, &old);
  if (g_tmp_fd >= 0) {
    removeTreeSignalSafe(g_tmp_fd, g_tmp_path);
    ::close(g_tmp_fd);
    g_tmp_fd = -1;
  }
  ::sigprocmask(SIG_SETMASK, &old, nullptr);
}

void OutputDir::write(const std::string& name, const std::string& content) {
  if (committed_) throw std::logic_error("OutputDir::write after commit");
  writeFileAtomically(tmp_ + "/" + name, content);
}

bool OutputDir::plot(const CollisionModel& model, const Samples& s) { return plotOutputs(tmp_, model, s); }

void OutputDir::commit() {
  if (committed_) return;
  if (::fsync(g_tmp_fd) != 0) throw UsageError("--out " + dir_ + ": cannot flush " + tmp_ + ": " + errnoText());
  const sigset_t block = blockedSignals();
  sigset_t old;
  ::sigprocmask(SIG_BLOCK, &block, &old);
  std::string failure;
  std::string old_dir;  // where the previous directory ended up, to be removed
  struct stat st {};
  if (::lstat(dir_.c_str(), &st) != 0) {
    if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_NOREPLACE) != 0 &&
        !((errno == EINVAL || errno == ENOSYS) && std::rename(tmp_.c_str(), dir_.c_str()) == 0))
      failure = "cannot rename " + tmp_ + " to " + dir_ + ": " + errnoText();
  } else if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) == 0) {
    old_dir = tmp_;  // the exchange left the previous directory at the temporary's name
  } else if (errno == EINVAL || errno == ENOSYS) {  // no RENAME_EXCHANGE here: two renames
    fs::path parent = fs::path(dir_).parent_path();
    if (parent.empty()) parent = ".";
    std::string tmpl = (parent / ".coplan-XXXXXX").string();
    std::vector<char> b(tmpl.begin(), tmpl.end());
    b.push_back('\0');
    if (::mkdtemp(b.data()) == nullptr) {
      failure = "cannot create a temporary directory: " + errnoText();
    } else if (std::rename(dir_.c_str(), b.data()) != 0) {  // onto the empty directory
      failure = "cannot move the previous " + dir_ + " aside: " + errnoText();
      ::rmdir(b.data());
    } else if (std::rename(tmp_.c_str(), dir_.c_str()) != 0) {
      failure = "cannot rename " + tmp_ + " to " + dir_ + ": " + errnoText();
      std::rename(b.data(), dir_.c_str());  // put the previous one back
    } else {
      old_dir = b.data();
    }
  } else {
    failure = "cannot exchange " + tmp_ + " with " + dir_ + ": " + errnoText();
  }
  if (!failure.empty()) {
    ::sigprocmask(SIG_SETMASK, &old, nullptr);
    throw UsageError("--out " + dir_ + ": " + failure);
  }
  committed_ = true;
  ::close(g_tmp_fd);
  g_tmp_fd = -1;
  std::error_code ec;
  if (!old_dir.empty()) fs::remove_all(old_dir, ec);
  ::sigprocmask(SIG_SETMASK, &old, nullptr);
  if (ec) std::cerr << "coplan: warning: --out " << dir_ << ": could not remove the previous directory, now " << old_dir
                    << ": " << ec.message() << "\n";
}

namespace {

// The full path of `exe` in PATH, "" when absent.
std::string findOnPath(const std::string& exe) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return "";
  std::string p = path;
  std::size_t start = 0;
  while (start <= p.size()) {
    std::size_t end = p.find(':', start);
    if (end == std::string::npos) end = p.size();
    const std::string d = p.substr(start, end - start);
    const std::string f = (d.empty() ? "." : d) + "/" + exe;
    if (::access(f.c_str(), X_OK) == 0) return f;
    start = end + 1;
  }
  return "";
}

// Runs `exe script` in `dir` without a shell, its stdout sent to stderr; the exit status.
int runInDir(const std::string& exe, const std::string& dir, const std::string& script) {
  std::vector<std::string> argv_s = {"gnuplot", script};
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  const sigset_t block = blockedSignals();
  sigset_t old;
  ::sigprocmask(SIG_BLOCK, &block, &old);
  const pid_t pid = ::fork();
  if (pid == 0) {  // child: async-signal-safe calls only
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    for (const int s : kSignals) ::sigaction(s, &dfl, nullptr);
    ::sigprocmask(SIG_SETMASK, &old, nullptr);
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    ::dup2(2, 1);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  if (pid < 0) {
    ::sigprocmask(SIG_SETMASK, &old, nullptr);
    return -1;
  }
  g_child = pid;
  ::sigprocmask(SIG_SETMASK, &old, nullptr);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  g_child = 0;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace

std::string gnuplotString(const std::string& s) {
  std::string q = "'";
  for (const char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '\'')
      q += "''";
    else if (u < 0x20 || u >= 0x7f || c == '`')
      q += '?';
    else
      q += c;
  }
  return q + "'";
}

bool plotOutputs(const std::string& dir, const CollisionModel& model, const Samples& s) {
  const std::string gnuplot = findOnPath("gnuplot");
  if (gnuplot.empty()) {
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

  // Column c of trajectory.csv (1-based): t, then per robot n q, n qd, n qdd. Every string is
  // single-quoted (gnuplotString): file names relative to `dir`, gnuplot's working directory.
  std::string gp = "set terminal pngcairo noenhanced size 1000,600\nset datafile separator ','\nset key outside right\n"
                   "set grid\nset xlabel 't (s)'\n";
  auto plotFigure = [&](const std::string& png, const std::string& file, const std::string& ylabel, int block,
                        int blocks, bool limits) {
    gp += "set output " + gnuplotString(png) + "\nset ylabel " + gnuplotString(ylabel) + "\nplot ";
    bool first = true;
    int col = 2;
    for (int i = 0; i < model.robotCount(); ++i) {
      const RobotModel& m = model.robot(i);
      for (int j = 0; j < m.dof(); ++j) {
        const int c = col + block * m.dof() + j;
        gp += std::string(first ? "" : ", ") + gnuplotString(file) + " every ::1 using 1:" + std::to_string(c) +
              " with lines title " + gnuplotString(model.robotName(i) + "/" + m.joints[static_cast<std::size_t>(j)].name);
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
  gp += "set output 'grasp_path.png'\nset ylabel 'grasp point, world frame (m)'\nplot ";
  for (int i = 0; i < model.robotCount(); ++i)
    for (int a = 0; a < 3; ++a)
      gp += std::string(i + a == 0 ? "" : ", ") + "'grasp_path.csv' every ::1 using 1:" + std::to_string(2 + 3 * i + a) +
            " with lines title " + gnuplotString(model.robotName(i) + " " + std::string(1, "xyz"[a]));
  gp += "\nunset output\n";
  writeFileAtomically(dir + "/plots.gp", gp);
  const int rc = runInDir(gnuplot, dir, "plots.gp");
  if (rc != 0) {
    std::cerr << "coplan: warning: --plot: gnuplot failed (status " << rc << "); see plots.gp in the output\n";
    return false;
  }
  return true;
}

namespace {

std::string utf8CleanString(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  std::size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    bool ok = len > 0 && i + len <= s.size();
    for (std::size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 2;
    if (ok && len == 2) ok = c >= 0xc2;  // no overlong forms
    if (ok && len == 3) {
      const unsigned char c1 = static_cast<unsigned char>(s[i + 1]);
      ok = !(c == 0xe0 && c1 < 0xa0) && !(c == 0xed && c1 >= 0xa0);  // overlong, surrogates
    }
    if (ok && len == 4) {
      const unsigned char c1 = static_cast<unsigned char>(s[i + 1]);
      ok = c <= 0xf4 && !(c == 0xf0 && c1 < 0x90) && !(c == 0xf4 && c1 >= 0x90);
    }
    if (ok) {
      out.append(s, i, len);
      i += len;
    } else {
      out += '?';
      ++i;
    }
  }
  return out;
}

}  // namespace

ordered_json utf8Clean(const ordered_json& j) {
  if (j.is_string()) return utf8CleanString(j.get<std::string>());
  if (j.is_array()) {
    ordered_json a = ordered_json::array();
    for (const auto& e : j) a.push_back(utf8Clean(e));
    return a;
  }
  if (j.is_object()) {
    ordered_json o = ordered_json::object();
    for (auto it = j.begin(); it != j.end(); ++it) o[utf8CleanString(it.key())] = utf8Clean(it.value());
    return o;
  }
  return j;
}

std::string firstNonFinite(const CollisionModel& model, const Samples& s) {
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    const Eigen::Index c = static_cast<Eigen::Index>(k);
    if (!std::isfinite(s.t[k])) return "t at sample " + std::to_string(k);
    for (int i = 0; i < model.robotCount(); ++i)
      for (const auto& [m, kind] : {std::pair<const MatX*, const char*>{&s.q, "q"}, {&s.qd, "qd"}, {&s.qdd, "qdd"},
                                    {&s.tau, "tau"}})
        for (int j = 0; j < model.robot(i).dof(); ++j) {
          const Eigen::Index r = model.robotOffset(i) + j;
          if (r < m->rows() && c < m->cols() && !std::isfinite((*m)(r, c)))
            return model.robotName(i) + "." + kind + std::to_string(j + 1) + " at t = " + formatShort(s.t[k]) + " s";
        }
  }
  return "";
}

}  // namespace coplan::cli
