// OMPL geometric planning over the stacked joint space of a CollisionModel (ompl_planning.hpp).
#include "coplan/planner/ompl_planning.hpp"
#include "ompl_common.hpp"

#include <algorithm>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "coplan/geometry/kinematics.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace coplan::planner {

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Solved: return "solved";
    case PlanStatus::NoPath: return "no-path";
    case PlanStatus::InvalidStart: return "invalid-start";
    case PlanStatus::InvalidGoal: return "invalid-goal";
    case PlanStatus::UnreachableGoal: return "unreachable-goal";
  }
  return "?";
}

const char* toString(MotionCheck m) {
  switch (m) {
    case MotionCheck::Certified: return "certified";
    case MotionCheck::DisplacementBound: return "displacement-bound";
    case MotionCheck::FixedResolution: return "fixed-resolution";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

using namespace detail;



std::string fullJointName(const CollisionModel& model, int k) {
  for (int i = model.robotCount() - 1; i >= 0; --i)
    if (k >= model.robotOffset(i))
      return model.robotName(i) + "/" + model.robot(i).joints[static_cast<std::size_t>(k - model.robotOffset(i))].name;
  return "joint " + std::to_string(k);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}


}  // namespace

const std::vector<std::string>& plannerNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& p : registry()) v.push_back(p.first);
    return v;
  }();
  return names;
}

std::vector<std::string> plannerParameterNames(const std::string& planner) {
  const PlannerAllocator* a = findPlanner(planner);
  if (!a) unknownPlanner(planner);
  OmplLogScope quiet(false);
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  space->setBounds(0.0, 1.0);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([](const ob::State*) { return true; });
  si->setup();
  std::vector<std::string> names;
  (*a)(si)->params().getParamNames(names);
  return names;
}

std::string stateProblem(const CollisionModel& model, CollisionWorkspace& ws, const VecX& q,
                         const CollisionRequest& request) {
  for (int i = 0; i < model.robotCount(); ++i) {
    const RobotModel& r = model.robot(i);
    for (int j = 0; j < r.dof(); ++j) {
      const int k = model.robotOffset(i) + j;
      const JointLimits& l = r.joints[static_cast<std::size_t>(j)].limits;
      if (!(q[k] >= l.q_min && q[k] <= l.q_max))
        return "joint '" + fullJointName(model, k) + "' = " + num(q[k]) + " outside [" + num(l.q_min) + ", " +
               num(l.q_max) + "]";
    }
  }
  CollisionResult result;
  CollisionRequest req = request;
  req.stop_at_first = true;
  if (checkCollision(model, ws, q, req, result)) {
    // Within the margin only, or really in contact?
    CollisionRequest exact = req;
    exact.margin = 0.0;
    const bool contact = req.margin <= 0.0 || checkCollision(model, ws, q, exact, result);
    if (!contact) checkCollision(model, ws, q, req, result);
    std::string s = contact ? "collision" : "clearance below the planning margin " + num(req.margin) + " m:";
    if (!result.pairs.empty())
      s += " " + model.elementName(result.pairs[0].a) + " - " + model.elementName(result.pairs[0].b);
    return s;
  }
  return "";
}

void PlanningRequest::validate(const CollisionModel& model) const {
  const int n = model.dof();
  auto checkVec = [n](const VecX& v, const char* what) {
    if (v.size() != n)
      throw std::invalid_argument(std::string("PlanningRequest: ") + what + " expected size " + std::to_string(n) +
                                  ", got " + std::to_string(v.size()));
    if (!v.allFinite()) throw std::invalid_argument(std::string("PlanningRequest: ") + what + " is not finite");
  };
  checkVec(start, "start");
  if (use_pose_goal) {
    if (pose_goal.robot < 0 || pose_goal.robot >= model.robotCount())
      throw std::invalid_argument("PlanningRequest: pose goal robot index " + std::to_string(pose_goal.robot) +
                                  " outside [0, " + std::to_string(model.robotCount()) + ")");
    if (pose_goal.max_solutions < 1 || pose_goal.attempts < 1)
      throw std::invalid_argument("PlanningRequest: pose goal max_solutions and attempts must be >= 1");
    if (!pose_goal.T_world_target.matrix().allFinite())
      throw std::invalid_argument("PlanningRequest: pose goal is not finite");
  } else {
    checkVec(goal, "goal");
  }
  if (!findPlanner(planner)) unknownPlanner(planner);
  if (!(time_limit > 0.0) || !std::isfinite(time_limit))
    throw std::invalid_argument("PlanningRequest: time_limit must be positive and finite, got " + num(time_limit));
  if (motion_check == MotionCheck::DisplacementBound && !(clearance > 0.0 && std::isfinite(clearance)))
    throw std::invalid_argument("PlanningRequest: clearance must be positive, got " + num(clearance));
  if (motion_check == MotionCheck::Certified && max_motion_states < 1)
    throw std::invalid_argument("PlanningRequest: max_motion_states must be >= 1, got " + std::to_string(max_motion_states));
  if (!(collision.margin >= 0.0) || !std::isfinite(collision.margin))
    throw std::invalid_argument("PlanningRequest: collision margin must be >= 0, got " + num(collision.margin));
  if (motion_check == MotionCheck::FixedResolution && !(resolution > 0.0 && resolution <= 1.0))
    throw std::invalid_argument("PlanningRequest: resolution must be in (0, 1], got " + num(resolution));
}

namespace {

// Distinct, collision-free IK solutions of the pose goal, as stacked configurations.
std::vector<VecX> solvePoseGoal(const CollisionModel& model, CollisionWorkspace& cws, const PlanningRequest& req,
                                PlanResult& out) {
  const PoseGoal& g = req.pose_goal;
  const RobotModel& robot = model.robot(g.robot);
  const int off = model.robotOffset(g.robot), n = robot.dof();
  KinematicsWorkspace kws(robot);
  std::mt19937 rng(req.seed);
  const VecX lo = robot.lowerLimits(), hi = robot.upperLimits();
  std::vector<VecX> converged, valid;
  std::string last_problem;
  IkStatus worst = IkStatus::Unreachable;
  for (int a = 0; a < g.attempts && static_cast<int>(valid.size()) < g.max_solutions; ++a) {
    VecX seed = req.start.segment(off, n);
    if (a > 0)
      for (int j = 0; j < n; ++j) seed[j] = std::uniform_real_distribution<double>(lo[j], hi[j])(rng);
    IkOptions opt = g.ik;
    opt.seed = g.ik.seed + static_cast<std::uint64_t>(req.seed) * 7919u + static_cast<std::uint64_t>(a);
    const IkResult ik = solveIk(robot, kws, g.T_world_target, seed, opt);
    if (ik.status != IkStatus::Converged) {
      if (ik.status == IkStatus::Limits) worst = IkStatus::Limits;
      continue;
    }
    bool fresh = true;
    for (const VecX& c : converged)
      if ((c - ik.q).lpNorm<Eigen::Infinity>() < g.distinct_tolerance) fresh = false;
    if (!fresh) continue;
    converged.push_back(ik.q);
    VecX q = req.start;
    q.segment(off, n) = ik.q;
    const std::string p = stateProblem(model, cws, q, req.collision);
    if (p.empty())
      valid.push_back(q);
    else
      last_problem = p;
  }
  if (converged.empty()) {
    out.status = PlanStatus::UnreachableGoal;
    out.message = "pose goal for robot '" + model.robotName(g.robot) + "': inverse kinematics " +
                  toString(worst) + " after " + std::to_string(g.attempts) + " attempts";
  } else if (valid.empty()) {
    out.status = PlanStatus::InvalidGoal;
    out.message = "pose goal for robot '" + model.robotName(g.robot) + "': all " +
                  std::to_string(converged.size()) + " IK solutions invalid (last: " + last_problem + ")";
  }
  return valid;
}

}  // namespace

PlanResult plan(const CollisionModel& model, const PlanningRequest& request) {
  request.validate(model);
  // Certified (default): states need only be collision-free (plus the user's margin); the
  // displacement bound raises the margin to c/2 (effectiveRequest, ompl_common.hpp).
  const PlanningRequest req = effectiveRequest(request);
  PlanResult out;
  out.planner = req.planner;
  const int n = model.dof();
  OmplLogScope log(req.ompl_log);
  // Before any OMPL object (and its RNG) of this query exists: docs/planning.md §Seeds.
  if (req.seed != 0) ompl::RNG::setSeed(req.seed);

  CollisionWorkspace cws(model);
  if (const std::string p = stateProblem(model, cws, req.start, req.collision); !p.empty()) {
    out.status = PlanStatus::InvalidStart;
    out.message = "start: " + p;
    return out;
  }
  std::vector<VecX> goals;
  if (req.use_pose_goal) {
    const auto t0 = Clock::now();
    goals = solvePoseGoal(model, cws, req, out);
    out.ik_time = secondsSince(t0);
    if (goals.empty()) return out;
  } else {
    if (const std::string p = stateProblem(model, cws, req.goal, req.collision); !p.empty()) {
      out.status = PlanStatus::InvalidGoal;
      out.message = "goal: " + p;
      return out;
    }
    goals.push_back(req.goal);
  }
  out.goal_configurations = goals;

  WorkspacePool pool(model);
  Counters counters;
  ob::SpaceInformationPtr si = makeSpace(model);
  setValidators(si, model, pool, req, counters);
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si->getStateSpace());
  for (int k = 0; k < n; ++k) start[static_cast<unsigned>(k)] = req.start[k];
  pdef->addStartState(start);
  if (goals.size() == 1) {
    ob::ScopedState<> goal(si->getStateSpace());
    for (int k = 0; k < n; ++k) goal[static_cast<unsigned>(k)] = goals[0][k];
    pdef->setGoalState(goal, 1e-9);
  } else {
    auto region = std::make_shared<ob::GoalStates>(si);
    for (const VecX& g : goals) {
      ob::ScopedState<> s(si->getStateSpace());
      for (int k = 0; k < n; ++k) s[static_cast<unsigned>(k)] = g[k];
      region->addState(s);
    }
    region->setThreshold(1e-9);
    pdef->setGoal(region);
  }
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  if (!req.anytime) objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
  pdef->setOptimizationObjective(objective);

  ob::PlannerPtr planner = (*findPlanner(req.planner))(si);
  setParams(*planner, req.planner, req.params);
  applyDefaultRange(*planner, *si, req.params);
  planner->setProblemDefinition(pdef);

  const auto t_plan = Clock::now();
  planner->setup();
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(req.time_limit));
  out.planning_time = secondsSince(t_plan);

  if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) {
    out.status = PlanStatus::NoPath;
    out.message = std::string("no path within ") + num(req.time_limit) + " s (OMPL: " + status.asString() + ")";
    out.validity_checks = counters.validity.load();
    out.motion_checks = counters.motions.load();
    out.motion_states = counters.motion_states.load();
    return out;
  }

  auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  if (req.simplify) {
    const auto t_simp = Clock::now();
    og::PathSimplifier simplifier(si, pdef->getGoal());
    // Fixed sequence (no time limit), so a seeded run simplifies the same way every time.
    for (int round = 0; round < 4; ++round) {
      bool changed = simplifier.reduceVertices(*path);
      changed = simplifier.collapseCloseVertices(*path) || changed;
      changed = simplifier.shortcutPath(*path) || changed;
      if (!changed) break;
    }
    if (req.smooth) simplifier.smoothBSpline(*path, 3);
    out.simplification_time = secondsSince(t_simp);
  }
  for (std::size_t i = 0; i < path->getStateCount(); ++i) out.waypoints.emplace_back(asVec(path->getState(i), n));
  // Drop exact duplicates (zero-length segments) left by the planner or the simplifier.
  for (std::size_t i = 1; i < out.waypoints.size();) {
    if ((out.waypoints[i] - out.waypoints[i - 1]).lpNorm<Eigen::Infinity>() == 0.0)
      out.waypoints.erase(out.waypoints.begin() + static_cast<std::ptrdiff_t>(i));
    else
      ++i;
  }
  for (std::size_t i = 1; i < out.waypoints.size(); ++i)
    out.path_length += (out.waypoints[i] - out.waypoints[i - 1]).norm();
  out.status = PlanStatus::Solved;
  out.validity_checks = counters.validity.load();
  out.motion_checks = counters.motions.load();
  out.motion_states = counters.motion_states.load();
  return out;
}

}  // namespace coplan::planner
