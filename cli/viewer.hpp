#pragma once
// view.html: one self-contained HTML file showing a scene and a trajectory in 3-D (three.js,
// inlined), written by `plan-and-verify --view` and `coplan view` (docs/cli.md §view.html).

#include <string>
#include <vector>

#include "coplan/geometry/scene.hpp"
#include "coplan/planner/verification.hpp"

namespace coplan::cli {

/// The directory of the npm package `three` whose build/three.module.min.js and
/// examples/jsm/controls/OrbitControls.js are inlined: $COPLAN_THREE_DIR when set, else the
/// source tree's scripts/viewer/node_modules/three (scripts/install-deps.sh installs it), else
/// the installed share/coplan/three. Throws UsageError naming the places looked in when none
/// holds the files. Called before any work, so a missing three.js fails fast (exit 2).
std::string threeDir();

/// What the page's title block says.
struct ViewText {
  std::string title;              ///< first line, e.g. the scene's name
  std::vector<std::string> info;  ///< further lines: robots, planner, duration, retime factor
  std::string verdict;            ///< "" when none
};

/// The title block of a planned trajectory: scene, robots, planner, duration, retime factor,
/// verdict.
ViewText viewText(const Scene& scene, const CollisionModel& model, const std::string& planner,
                  const planner::VerificationReport& report, double duration, double retime_factor);

/// The page: `scene`'s geometry (threeSceneJson), the samples `s` (at least one; tau may be
/// empty: no torque ratios) decimated to at most 50 frames per second for the animation, the
/// grasp-point path of every robot, and markers for `report`'s first violation and minimum
/// clearance (report may be null). `three_dir` from threeDir(). Every string from an input
/// file reaches the page as JSON (htmlSafeJson) and is shown with textContent only.
std::string viewHtml(const Scene& scene, const CollisionModel& model, const planner::Samples& s,
                     const planner::VerificationReport* report, const ViewText& text, const std::string& three_dir);

}  // namespace coplan::cli
