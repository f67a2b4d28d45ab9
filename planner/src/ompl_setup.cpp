// OmplProblem and makeOmplPlanner (ompl_setup.hpp). The planner registry, the workspace pool,
// the validity checker and the motion validators are copies of ompl_planning.cpp's internal
// ones (kept there private); tests/test_benchmark.cpp checks that the registries agree.
#include "coplan/planner/ompl_setup.hpp"
#include "ompl_common.hpp"

#include <algorithm>
#include <atomic>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

#include <ompl/geometric/SimpleSetup.h>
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
#include <ompl/util/RandomNumbers.h>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace coplan::planner {
namespace {

using namespace detail;

}  // namespace

struct OmplProblem::Impl {
  explicit Impl(const CollisionModel& m) : pool(m) {}
  WorkspacePool pool;
  Counters counters;
  std::shared_ptr<og::SimpleSetup> ss;
};

OmplProblem::OmplProblem(const CollisionModel& model, const PlanningRequest& request)
    : impl_(std::make_unique<Impl>(model)) {
  request.validate(model);
  // As plan(): the c/2 margin only with the displacement bound (effectiveRequest).
  const PlanningRequest req = effectiveRequest(request);
  if (req.use_pose_goal) throw std::invalid_argument("OmplProblem: pose goals are not supported (give a joint goal)");
  const int n = model.dof();
  ob::SpaceInformationPtr si = makeSpace(model);
  Impl& I = *impl_;
  setValidators(si, model, I.pool, req, I.counters);
  I.ss = std::make_shared<og::SimpleSetup>(si);
  ob::ScopedState<> start(si->getStateSpace()), goal(si->getStateSpace());
  for (int k = 0; k < n; ++k) {
    start[static_cast<unsigned>(k)] = req.start[k];
    goal[static_cast<unsigned>(k)] = req.goal[k];
  }
  I.ss->setStartAndGoalStates(start, goal, 1e-9);
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  if (!req.anytime) objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
  I.ss->setOptimizationObjective(objective);
  ob::PlannerPtr planner = makeOmplPlanner(req.planner, si, req.params);
  applyDefaultRange(*planner, *si, req.params);
  I.ss->setPlanner(planner);
}

OmplProblem::~OmplProblem() = default;

const std::shared_ptr<og::SimpleSetup>& OmplProblem::setup() const { return impl_->ss; }

CheckCounts OmplProblem::counts() const {
  CheckCounts c;
  c.validity = impl_->counters.validity.load();
  c.motions = impl_->counters.motions.load();
  c.motion_states = impl_->counters.motion_states.load();
  return c;
}

void OmplProblem::resetCounts() {
  impl_->counters.validity = 0;
  impl_->counters.motions = 0;
  impl_->counters.motion_states = 0;
}

std::shared_ptr<ob::Planner> makeOmplPlanner(const std::string& name, const ob::SpaceInformationPtr& si,
                                             const std::map<std::string, std::string>& params) {
  const PlannerAllocator* a = findPlanner(name);
  if (!a) unknownPlanner(name);
  ob::PlannerPtr p = (*a)(si);
  setParams(*p, name, params);
  return p;
}

}  // namespace coplan::planner
