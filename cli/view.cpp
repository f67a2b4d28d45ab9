// coplan view SCENE [TRAJ.csv] [--out FILE]: the scene (at its start configuration) or a
// trajectory CSV verified against it, as one self-contained HTML file (viewer.hpp).

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

#include "commands.hpp"
#include "format.hpp"
#include "outputs.hpp"
#include "parse.hpp"
#include "viewer.hpp"

namespace coplan::cli {

namespace {

struct ViewArgs {
  std::string scene, trajectory, out = "view.html";
  double sample_rate = 0.0;
};

int runView(const ViewArgs& args, bool rate_given) {
  const Scene scene = loadScene(args.scene);
  for (const std::string& w : scene.warnings) std::cerr << "coplan: warning: " << scene.source << ": " << w << "\n";
  const CollisionModel model(scene.collision, scene.source);
  const std::string three = threeDir();
  std::string html;
  std::string what;
  if (args.trajectory.empty()) {
    planner::Samples s;  // one frame: the start configuration, no torques
    s.t = {0.0};
    s.q = scene.start();
    s.qd = s.qdd = MatX::Zero(model.dof(), 1);
    ViewText text;
    text.title = scene.name.empty() ? scene.source : scene.name + " (" + scene.source + ")";
    std::string robots;
    for (int i = 0; i < model.robotCount(); ++i)
      robots += (i ? ", " : "") + model.robotName(i) + " (" + model.robot(i).name + ")";
    text.info = {"robots: " + robots, "start configuration (no trajectory given)"};
    html = viewHtml(scene, model, s, nullptr, text, three);
    what = "the scene at its start configuration";
  } else {
    const VerifiedCsv v = verifyTrajectoryFile(scene, model, args.trajectory,
                                               rate_given ? std::optional<double>(args.sample_rate) : std::nullopt);
    if (const std::string bad = firstNonFinite(model, v.report.samples); !bad.empty())
      throw UsageError("internal error: a non-finite value was computed (" + bad + "); nothing written");
    ViewText text = viewText(scene, model, "", v.report, v.duration, 1.0);
    text.info.insert(text.info.begin() + 1, "trajectory: " + args.trajectory + " (" + std::to_string(v.rows) + " rows)");
    text.info.back() = "duration " + formatShort(v.duration, 4) + " s, peak torque ratio " +
                       formatShort(v.report.peakTorqueRatio(), 3);
    if (!v.load_message.empty()) text.info.push_back(v.load_message);
    html = viewHtml(scene, model, v.report.samples, &v.report, text, three);
    what = args.trajectory + " (" + std::string(planner::toString(v.report.verdict)) + ")";
  }
  writeFileAtomically(args.out, html);
  writeStdout("view: " + args.out + " (" + std::to_string(html.size() / 1024) + " KiB): " + what + "\n");
  return kSuccess;
}

}  // namespace

CLI::App* addViewCommand(CLI::App& app, std::function<int()>& run) {
  auto args = std::make_shared<ViewArgs>();
  auto* cmd = app.add_subcommand("view", "Write a self-contained 3-D HTML view of a scene and a trajectory");
  cmd->footer(
      "Writes one HTML file (three.js inlined; opens without network): obstacles, robots with\n"
      "their meshes and sphere covers, the carried object, the grasp-point path, the motion with\n"
      "play/pause, time slider and speed, joint values and torque ratios, and markers at the\n"
      "first violation and the minimum clearance. Without TRAJ.csv: the start configuration.\n"
      "TRAJ.csv is read and verified as by 'coplan verify' (exit code 0 even when not verified:\n"
      "the page shows the verdict). Exit code 2: bad input, or three.js not installed.");
  cmd->add_option("SCENE", args->scene, "Scene file")->required()->type_name("FILE");
  cmd->add_option("TRAJ", args->trajectory, "Trajectory CSV (as written by plan-and-verify)")->type_name("FILE");
  cmd->add_option("--out,-o", args->out, "HTML file to write (default view.html)")->type_name("FILE");
  auto* rate = cmd->add_option("--sample-rate", args->sample_rate, "Verification output rate, Hz (default: the scene's)")
                   ->type_name("HZ");
  run = [args, rate] { return runView(*args, rate->count() > 0); };
  return cmd;
}

}  // namespace coplan::cli
