#pragma once
// The OMPL problem plan() solves, as an ompl::geometric::SimpleSetup for tools that drive OMPL
// themselves (ompl::tools::Benchmark in benchmark.cpp). Built the way ompl_planning.cpp builds
// its problem: real-vector joint box, coplan validity checker (CollisionRequest), motion
// validator (Certified or DisplacementBound via checkMotion, or OMPL's DiscreteMotionValidator), single goal
// state (threshold 1e-9), path-length objective with an infinite cost threshold. OMPL types are
// only forward-declared here; include OMPL headers yourself to use them.

#include <map>
#include <memory>
#include <string>

#include "coplan/planner/ompl_planning.hpp"

namespace ompl {
namespace base {
class Planner;
class SpaceInformation;
}  // namespace base
namespace geometric {
class SimpleSetup;
}  // namespace geometric
}  // namespace ompl

namespace coplan::planner {

/// Checks counted since construction or the last resetCounts().
struct CheckCounts {
  long validity = 0;       ///< state validity checker calls
  long motions = 0;        ///< motion validator calls
  long motion_states = 0;  ///< states checked inside coplan (Certified, DisplacementBound) motion checks
  long total() const { return validity + motion_states; }  ///< collision checks
};

/// A SimpleSetup for one joint goal (request.use_pose_goal is not supported here) with its
/// collision workspaces (one per thread) and check counters. Keeps a reference to `model`,
/// which must outlive it. Not copyable.
class OmplProblem {
 public:
  /// Throws std::invalid_argument for a request that PlanningRequest::validate rejects or a
  /// pose goal. Does not check the start and goal for collisions (see stateProblem).
  OmplProblem(const CollisionModel& model, const PlanningRequest& request);
  ~OmplProblem();
  OmplProblem(const OmplProblem&) = delete;
  OmplProblem& operator=(const OmplProblem&) = delete;

  const std::shared_ptr<ompl::geometric::SimpleSetup>& setup() const;
  CheckCounts counts() const;
  void resetCounts();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A planner of plannerNames() for `si`, with parameters set by OMPL name (the same planner
/// set and parameter errors as plan()).
std::shared_ptr<ompl::base::Planner> makeOmplPlanner(const std::string& name,
                                                     const std::shared_ptr<ompl::base::SpaceInformation>& si,
                                                     const std::map<std::string, std::string>& params = {});

}  // namespace coplan::planner
