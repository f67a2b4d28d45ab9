#pragma once
// Output files shared by `coplan plan-and-verify` and `coplan verify`: trajectory.csv,
// torques.csv, report.json, the human summary, the gnuplot figures, and the all-or-nothing
// output directory (docs/cli.md).

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

#include "coplan/geometry/collision.hpp"
#include "coplan/planner/pipeline.hpp"

namespace coplan::cli {

/// "t,ROBOT.q1..ROBOT.qn,ROBOT.qd1..,ROBOT.qdd1.." per robot in model order, then one row per
/// kept verification sample (%.17g).
std::string trajectoryCsv(const CollisionModel& model, const planner::Samples& s);
/// "t,ROBOT.tau1..ROBOT.taun" per robot (N m or N), then the `extra_names` columns: row r of
/// `extra` (one column per sample) is column extra_names[r] (cooperative grasp wrenches).
std::string torquesCsv(const CollisionModel& model, const planner::Samples& s,
                       const std::vector<std::string>& extra_names = {}, const MatX* extra = nullptr);
/// "t,NAME1..": row k is t[k] then column k of `values` (one row per name); %.17g.
std::string seriesCsv(const std::vector<double>& t, const std::vector<std::string>& names, const MatX& values);

/// The verification part of report.json: verdict, peaks per robot per joint, clearance,
/// criteria, first violation.
nlohmann::ordered_json verificationJson(const CollisionModel& model, const planner::VerificationReport& r);
nlohmann::ordered_json violationJson(const CollisionModel& model, const planner::Violation& v);

/// Peak torque ratio over joints and the "robot/jK" name of that joint ("" when no joints).
std::pair<double, std::string> peakTorque(const CollisionModel& model, const planner::VerificationReport& r);

/// What the figures say besides the samples.
struct PlotInfo {
  std::vector<std::string> title;          ///< lines: scene, robots, planner, verdict, duration, retime factor
  const CollisionScene* scene = nullptr;   ///< obstacle outlines in grasp_path.png (none when null)
};

/// An output directory written all or nothing (docs/cli.md §Output directory). The constructor
/// checks `dir` before any work is done: missing parents are created; an existing `dir` must be
/// a directory (not a symbolic link) holding only files coplan writes, since it is replaced as
/// a whole. Everything is written into a fresh temporary `.coplan-XXXXXX` beside `dir`
/// (mkdtemp; short, so a `dir` name of up to NAME_MAX characters works); commit() swaps it in
/// (renameat2 RENAME_EXCHANGE, or two renames with the signals blocked) and removes the old
/// directory. Until then the old `dir` is untouched. The temporary is removed by the
/// destructor when not committed, and by a SIGINT/SIGTERM/SIGHUP handler (async-signal-safe)
/// that then re-raises the signal. Throws UsageError naming `dir` on failure.
class OutputDir {
 public:
  explicit OutputDir(const std::string& dir);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  const std::string& target() const { return dir_; }
  const std::string& temporary() const { return tmp_; }
  /// Writes `name` (a plain file name) into the temporary directory.
  void write(const std::string& name, const std::string& content);
  /// Renders the figures into the temporary directory (plotOutputs).
  bool plot(const CollisionModel& model, const planner::Samples& s, const PlotInfo& info);
  void commit();

 private:
  void discard() noexcept;
  std::string dir_, tmp_;
  bool committed_ = false;
};

/// The files coplan writes into an output directory; an existing directory holding anything
/// else is not replaced.
const std::vector<std::string>& outputFileNames();

/// A gnuplot single-quoted string literal: no backquote, macro or backslash processing happens
/// inside one; a quote is doubled, and control characters, backquotes and non-ASCII bytes
/// become '?' so the literal stays on its line.
std::string gnuplotString(const std::string& s);

/// Renders into `dir` (which holds trajectory.csv and torques.csv) with gnuplot:
/// positions.png, velocities.png, accelerations.png, torques.png, one panel per joint with
/// its limits (red lines, the region beyond shaded) and its peak ratio in the panel title;
/// normalised.png, |x| / x_max of every joint for the four quantities with a line at 1;
/// grasp_path.png, top (x-y) and side (x-z) views of every robot's grasp point (forward
/// kinematics, written to grasp_path.csv) with the obstacles' bounding boxes. Colours follow
/// the joint index, line styles the robot. gnuplot runs without a shell (fork, execv of
/// gnuplot found on PATH, working directory `dir`, the script plots.gp with relative file
/// names, every string single-quoted by gnuplotString). When gnuplot is not on PATH, or
/// fails, warns on stderr and returns false.
bool plotOutputs(const std::string& dir, const CollisionModel& model, const planner::Samples& s,
                 const PlotInfo& info = {});

/// `j` with every string (keys too) made valid UTF-8: bytes of invalid sequences become '?'.
nlohmann::ordered_json utf8Clean(const nlohmann::ordered_json& j);

/// The first non-finite value in the samples ("trajectory.csv column ROBOT.qd2 at t = ..."), or
/// "" when all are finite. Outputs are checked before anything is written.
std::string firstNonFinite(const CollisionModel& model, const planner::Samples& s);

}  // namespace coplan::cli
