#pragma once
// Runs the `coplan` executable (COPLAN_EXE) for the end-to-end tests: stdout and stderr go to
// DIR/stdout.txt and DIR/stderr.txt; the outcome holds the exit code (-1 when killed) and both.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace coplan::test {

struct Outcome {
  int code = -1;
  std::string out, err;
};

inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

/// Starts coplan with `args`, output files in `dir`, in the working directory `cwd` (empty: the
/// test's own). Returns the pid, or -1 (and a test failure) when it cannot be started.
inline pid_t spawnCoplan(const std::filesystem::path& dir, const std::vector<std::string>& args,
                         const std::filesystem::path& cwd = {}) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, (dir / "stdout.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, (dir / "stderr.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> argv_s = {COPLAN_EXE};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::filesystem::path here = std::filesystem::current_path();
  if (!cwd.empty()) std::filesystem::current_path(cwd);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, COPLAN_EXE, &actions, nullptr, argv.data(), environ);
  if (!cwd.empty()) std::filesystem::current_path(here);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) ADD_FAILURE() << "posix_spawn failed: " << rc;
  return rc == 0 ? pid : -1;
}

/// Waits for `pid`. A signal fails the test unless `signal` is given (then it receives the
/// signal number, 0 for a normal exit).
inline Outcome waitCoplan(pid_t pid, const std::filesystem::path& dir, int* signal = nullptr) {
  Outcome r;
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) {
    if (signal != nullptr)
      *signal = WTERMSIG(status);
    else
      ADD_FAILURE() << "coplan killed by signal " << WTERMSIG(status);
  } else {
    r.code = WEXITSTATUS(status);
    if (signal != nullptr) *signal = 0;
  }
  r.out = readFile(dir / "stdout.txt");
  r.err = readFile(dir / "stderr.txt");
  return r;
}

inline Outcome runCoplan(const std::filesystem::path& dir, const std::vector<std::string>& args,
                         const std::filesystem::path& cwd = {}) {
  const pid_t pid = spawnCoplan(dir, args, cwd);
  return pid < 0 ? Outcome{} : waitCoplan(pid, dir);
}

}  // namespace coplan::test
