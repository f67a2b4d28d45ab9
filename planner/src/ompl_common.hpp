#pragma once
// The OMPL problem shared by plan() (ompl_planning.cpp) and OmplProblem (ompl_setup.cpp, used by
// benchmark runs): planner registry, per-thread collision workspaces, validity checker and
// motion validators. Internal to coplan::planner (not installed).

#include <algorithm>
#include <cstdio>
#include <map>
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
#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/est/ProjEST.h>
#include <ompl/geometric/planners/fmt/BFMT.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/informedtrees/ABITstar.h>
#include <ompl/geometric/planners/informedtrees/AITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/pdst/PDST.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/prm/SPARS.h>
#include <ompl/geometric/planners/prm/SPARStwo.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/LBTRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTXstatic.h>
#include <ompl/geometric/planners/rrt/RRTsharp.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/SORRTstar.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/geometric/planners/rrt/pRRT.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/geometric/planners/sbl/pSBL.h>
#include <ompl/geometric/planners/stride/STRIDE.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "coplan/planner/ompl_planning.hpp"

namespace coplan::planner::detail {

namespace ob = ompl::base;
namespace og = ompl::geometric;

using PlannerAllocator = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&)>;

template <class P>
PlannerAllocator alloc() {
  return [](const ob::SpaceInformationPtr& si) { return std::make_shared<P>(si); };
}

// Planners that suit a real-vector joint space and need nothing beyond a validity checker,
// a motion validator and (for the projection-based ones) the space's default projection.
// Left out: LazyRRT and SST (failed the gap scene of tests/test_planner.cpp within 10 s),
// CForest, QRRT, XXL, TSRRT, VFRRT, Lightning/Thunder (need extra structure: parallel state
// space wrappers, quotient spaces, decompositions, task spaces, vector fields, experience).
inline const std::vector<std::pair<std::string, PlannerAllocator>>& registry() {
  static const std::vector<std::pair<std::string, PlannerAllocator>> r = {
      {"PRM", alloc<og::PRM>()},
      {"PRMstar", alloc<og::PRMstar>()},
      {"LazyPRM", alloc<og::LazyPRM>()},
      {"LazyPRMstar", alloc<og::LazyPRMstar>()},
      {"SPARS", alloc<og::SPARS>()},
      {"SPARStwo", alloc<og::SPARStwo>()},
      {"RRT", alloc<og::RRT>()},
      {"RRTConnect", alloc<og::RRTConnect>()},
      {"RRTstar", alloc<og::RRTstar>()},
      {"InformedRRTstar", alloc<og::InformedRRTstar>()},
      {"SORRTstar", alloc<og::SORRTstar>()},
      {"RRTsharp", alloc<og::RRTsharp>()},
      {"RRTXstatic", alloc<og::RRTXstatic>()},
      {"TRRT", alloc<og::TRRT>()},
      {"BiTRRT", alloc<og::BiTRRT>()},
      {"LBTRRT", alloc<og::LBTRRT>()},
      {"pRRT", alloc<og::pRRT>()},
      {"EST", alloc<og::EST>()},
      {"BiEST", alloc<og::BiEST>()},
      {"ProjEST", alloc<og::ProjEST>()},
      {"SBL", alloc<og::SBL>()},
      {"pSBL", alloc<og::pSBL>()},
      {"KPIECE1", alloc<og::KPIECE1>()},
      {"BKPIECE1", alloc<og::BKPIECE1>()},
      {"LBKPIECE1", alloc<og::LBKPIECE1>()},
      {"STRIDE", alloc<og::STRIDE>()},
      {"PDST", alloc<og::PDST>()},
      {"FMT", alloc<og::FMT>()},
      {"BFMT", alloc<og::BFMT>()},
      {"BITstar", alloc<og::BITstar>()},
      {"ABITstar", alloc<og::ABITstar>()},
      {"AITstar", alloc<og::AITstar>()},
  };
  return r;
}

inline const PlannerAllocator* findPlanner(const std::string& name) {
  for (const auto& [n, a] : registry())
    if (n == name) return &a;
  return nullptr;
}

inline std::string joinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

[[noreturn]] inline void unknownPlanner(const std::string& name) {
  throw std::invalid_argument("unknown planner '" + name + "'; known planners: " + joinNames(plannerNames()));
}
// One CollisionWorkspace per thread for one CollisionModel. A thread-local single-entry cache
// (keyed by a process-unique pool id, never reused) makes the common case lock-free; a
// different pool or a new thread takes the mutex once.
class WorkspacePool {
 public:
  struct Entry {
    explicit Entry(const CollisionModel& m) : ws(m) { result.pairs.reserve(4); }
    std::thread::id thread;
    CollisionWorkspace ws;
    CollisionResult result;
    MotionResult motion;
  };

  explicit WorkspacePool(const CollisionModel& model) : model_(model), id_(nextId()) {}

  Entry& local() {
    thread_local std::uint64_t cached_id = 0;
    thread_local Entry* cached = nullptr;
    if (cached_id == id_) return *cached;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto me = std::this_thread::get_id();
    Entry* e = nullptr;
    for (auto& p : entries_)
      if (p->thread == me) e = p.get();
    if (!e) {
      entries_.push_back(std::make_unique<Entry>(model_));
      e = entries_.back().get();
      e->thread = me;
    }
    cached_id = id_;
    cached = e;
    return *e;
  }

 private:
  static std::uint64_t nextId() {
    static std::atomic<std::uint64_t> counter{0};
    return ++counter;
  }
  const CollisionModel& model_;
  const std::uint64_t id_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<Entry>> entries_;
};

using RVState = ob::RealVectorStateSpace::StateType;

inline Eigen::Map<const VecX> asVec(const ob::State* s, int n) {
  return Eigen::Map<const VecX>(s->as<RVState>()->values, n);
}

struct Counters {
  std::atomic<long> validity{0}, motions{0}, motion_states{0};
};

class ValidityChecker : public ob::StateValidityChecker {
 public:
  ValidityChecker(const ob::SpaceInformationPtr& si, const CollisionModel& model, WorkspacePool& pool,
                  const CollisionRequest& request, Counters& counters)
      : ob::StateValidityChecker(si), model_(model), pool_(pool), request_(request), counters_(counters) {}

  bool isValid(const ob::State* s) const override {
    counters_.validity.fetch_add(1, std::memory_order_relaxed);
    if (!si_->satisfiesBounds(s)) return false;
    auto& e = pool_.local();
    return !checkCollision(model_, e.ws, asVec(s, model_.dof()), request_, e.result);
  }

 private:
  const CollisionModel& model_;
  WorkspacePool& pool_;
  CollisionRequest request_;
  Counters& counters_;
};

// Straight joint-space segments checked by coplan::checkMotion (Certified or DisplacementBound).
class CoplanMotionValidator : public ob::MotionValidator {
 public:
  CoplanMotionValidator(ob::SpaceInformation* si, const CollisionModel& model, WorkspacePool& pool,
                              const MotionRequest& request, Counters& counters)
      : ob::MotionValidator(si), model_(model), pool_(pool), request_(request), counters_(counters) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    return run(s1, s2).valid;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& lastValid) const override {
    const MotionResult& r = run(s1, s2);
    if (!r.valid) {
      // checkMotion reports the fraction known valid; OMPL wants the last valid state there.
      lastValid.second = r.last_valid;
      if (lastValid.first) si_->getStateSpace()->interpolate(s1, s2, r.last_valid, lastValid.first);
    }
    return r.valid;
  }

 private:
  const MotionResult& run(const ob::State* s1, const ob::State* s2) const {
    counters_.motions.fetch_add(1, std::memory_order_relaxed);
    auto& e = pool_.local();
    const int n = model_.dof();
    // Both ends inside the (convex) joint box keep the whole segment inside it.
    if (!si_->satisfiesBounds(s2)) {
      e.motion.valid = false;
      e.motion.last_valid = 0.0;
      ++invalid_;
      return e.motion;
    }
    coplan::checkMotion(model_, e.ws, asVec(s1, n), asVec(s2, n), request_, e.motion);
    counters_.motion_states.fetch_add(e.motion.states_checked, std::memory_order_relaxed);
    if (e.motion.valid)
      ++valid_;
    else
      ++invalid_;
    return e.motion;
  }

  const CollisionModel& model_;
  WorkspacePool& pool_;
  MotionRequest request_;
  Counters& counters_;
};

// OMPL's DiscreteMotionValidator, with the motion-call counter.
class CountingDiscreteValidator : public ob::DiscreteMotionValidator {
 public:
  CountingDiscreteValidator(ob::SpaceInformation* si, Counters& counters)
      : ob::DiscreteMotionValidator(si), counters_(counters) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    counters_.motions.fetch_add(1, std::memory_order_relaxed);
    return ob::DiscreteMotionValidator::checkMotion(s1, s2);
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& lastValid) const override {
    counters_.motions.fetch_add(1, std::memory_order_relaxed);
    return ob::DiscreteMotionValidator::checkMotion(s1, s2, lastValid);
  }

 private:
  Counters& counters_;
};

// The request plan() and OmplProblem really run: with the displacement bound, every accepted
// state keeps a clearance of c/2 (the collision margin is raised to c/2), so a contact between
// two checked states is impossible; the certified check and OMPL's discrete validator use the
// user's margin as given (default 0).
inline PlanningRequest effectiveRequest(const PlanningRequest& request) {
  PlanningRequest req = request;
  if (req.motion_check == MotionCheck::DisplacementBound)
    req.collision.margin = std::max(req.collision.margin, 0.5 * req.clearance);
  return req;
}

// Validity checker and motion validator of `req` (an effectiveRequest) on `si`.
inline void setValidators(const ob::SpaceInformationPtr& si, const CollisionModel& model, WorkspacePool& pool,
                          const PlanningRequest& req, Counters& counters) {
  si->setStateValidityChecker(std::make_shared<ValidityChecker>(si, model, pool, req.collision, counters));
  if (req.motion_check == MotionCheck::FixedResolution) {
    si->setStateValidityCheckingResolution(req.resolution);
    si->setMotionValidator(std::make_shared<CountingDiscreteValidator>(si.get(), counters));
    return;
  }
  MotionRequest mreq;
  if (req.motion_check == MotionCheck::Certified) {
    mreq.resolution = MotionResolution::Certified;
    mreq.max_checks = req.max_motion_states;
  } else {
    mreq.resolution = MotionResolution::DisplacementBound;
    mreq.max_displacement = req.clearance;
  }
  mreq.collision = req.collision;
  mreq.collision.stop_at_first = true;
  si->setMotionValidator(std::make_shared<CoplanMotionValidator>(si.get(), model, pool, mreq, counters));
}

inline void setParams(ob::Planner& planner, const std::string& name, const std::map<std::string, std::string>& params) {
  for (const auto& [key, value] : params) {
    if (!planner.params().hasParam(key)) {
      std::vector<std::string> names;
      planner.params().getParamNames(names);
      throw std::invalid_argument("planner '" + name + "': unknown parameter '" + key +
                                  "'; valid parameters: " + joinNames(names));
    }
    if (!planner.params().setParam(key, value))
      throw std::invalid_argument("planner '" + name + "': parameter '" + key + "' rejects value '" + value + "'");
  }
}

// coplan's default `range` (OMPL: the longest motion a tree planner adds at once; LazyPRM's
// longest roadmap edge) in joint
// space: 1 (rad, for revolute joints) unless OMPL's own default, 0.2 x the space's maximum
// extent, is shorter; only when the user gives none. A certified motion check costs more the
// longer the motion, and long extensions through clutter are mostly rejected: on the
// MotionBenchMaker Panda problems RRTConnect at 1 rad solved more runs within 1 s with a lower
// median and p90 than at OMPL's 2.6 rad (docs/planning.md, "Range").
constexpr double kDefaultRange = 1.0;
inline void applyDefaultRange(ob::Planner& planner, const ob::SpaceInformation& si,
                              const std::map<std::string, std::string>& params) {
  if (params.count("range") || !planner.params().hasParam("range")) return;
  const double r = std::min(kDefaultRange, 0.2 * si.getMaximumExtent());
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", r);
  planner.params().setParam("range", buf);
}

inline ob::SpaceInformationPtr makeSpace(const CollisionModel& model) {
  const int n = model.dof();
  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(n));
  ob::RealVectorBounds bounds(static_cast<unsigned>(n));
  for (int i = 0; i < model.robotCount(); ++i) {
    const VecX lo = model.robot(i).lowerLimits(), hi = model.robot(i).upperLimits();
    for (int j = 0; j < lo.size(); ++j) {
      const auto k = static_cast<std::size_t>(model.robotOffset(i) + j);
      bounds.low[k] = lo[j];
      // OMPL needs low < high; a locked joint gets a sliver (its value is checked exactly).
      bounds.high[k] = hi[j] > lo[j] ? hi[j] : lo[j] + 1e-9;
    }
  }
  space->setBounds(bounds);
  return std::make_shared<ob::SpaceInformation>(space);
}

// Silences OMPL's console for the scope (global log level; restored on exit).
struct OmplLogScope {
  explicit OmplLogScope(bool enabled) : saved(ompl::msg::getLogLevel()) {
    if (!enabled) ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  }
  ~OmplLogScope() { ompl::msg::setLogLevel(saved); }
  ompl::msg::LogLevel saved;
};

}  // namespace coplan::planner::detail
