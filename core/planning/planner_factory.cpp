#include "core/planning/planner_factory.h"

#include "core/planning/flat_nearest.h"
#include "core/planning/formation_space.h"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/samplers/informed/RejectionInfSampler.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <memory>
#include <mutex>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace tetherplan {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

/// Extension step of the tree planners, in the space's metric (≈ metres of UAV and rope
/// motion). With MotionChecker 0.3 and 0.4 m did no better: on inclined_hole (rrt) they beat
/// 0.2 m over seeds 1–60 and lost over seeds 61–160, and yaw_slot's median rose by a third.
constexpr double kRangeM = 0.2;
/// PRM grows its roadmap in slices of this many termination checks (expansion: half as many),
/// checking for a solution between slices. Counting checks instead of timing slices (as OMPL's
/// PRM::solve does, with a second thread polling for the solution) makes PRM reproducible.
constexpr long kPrmSliceChecks = 64;
/// The stream of the request seed the planner's own RNG draws from (see MixSeed).
constexpr std::uint32_t kPlannerStream = 0x70000000u;

/// PRM with a deterministic solve(): the roadmap grows and expands in slices of a fixed number
/// of termination checks, and start/goal connectivity is tested in this thread between slices.
/// Stops at the first exact solution.
class SlicedPrm : public Seeded<og::PRM> {
 public:
  SlicedPrm(std::uint32_t seed, const ob::SpaceInformationPtr& si) : Seeded<og::PRM>(seed, si) {}

  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override {
    checkValidity();
    if (!isSetup()) setup();
    while (const ob::State* st = pis_.nextStart())
      startM_.push_back(addMilestone(si_->cloneState(st)));
    if (startM_.empty()) return ob::PlannerStatus::INVALID_START;
    if (goalM_.empty()) {
      if (const ob::State* st = pis_.nextGoal(ptc))
        goalM_.push_back(addMilestone(si_->cloneState(st)));
    }
    if (goalM_.empty()) return ob::PlannerStatus::INVALID_GOAL;
    bool grow = true;
    while (!ptc) {
      if (ob::PathPtr path = Connected()) {
        ob::PlannerSolution solution(path);
        solution.setPlannerName(getName());
        pdef_->addSolutionPath(solution);
        return ob::PlannerStatus::EXACT_SOLUTION;
      }
      long budget = grow ? 2 * kPrmSliceChecks : kPrmSliceChecks;
      const ob::PlannerTerminationCondition slice(
          [&ptc, &budget] { return --budget < 0 || ptc(); });
      if (grow)
        growRoadmap(slice);
      else
        expandRoadmap(slice);
      grow = !grow;
    }
    return ob::PlannerStatus::TIMEOUT;
  }

 private:
  ob::PathPtr Connected() {
    for (Vertex s : startM_) {
      for (Vertex g : goalM_) {
        if (sameComponent(s, g)) {
          if (ob::PathPtr path = constructSolution(s, g)) return path;
        }
      }
    }
    return nullptr;
  }
};

/// Path length whose informed sampler is rejection sampling over our own seeded sampler (OMPL's
/// direct path-length sampler accepts only R^n, SE(2) and SE(3)).
class FormationObjective : public ob::PathLengthOptimizationObjective {
 public:
  using ob::PathLengthOptimizationObjective::PathLengthOptimizationObjective;
  ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr& problem,
                                                   unsigned int max_calls) const override {
    return std::make_shared<ob::RejectionInfSampler>(problem, max_calls);
  }
};

/// A seeded tree planner whose nearest-neighbour structures are FlatNearest (OMPL's default is
/// GNAT; both exact, see flat_nearest.h). Setting the planner's own members, not calling
/// setNearestNeighbors<>(), because FlatNearest needs the metric and that call runs setup().
template <class P>
class FlatTree : public Seeded<P> {
 public:
  FlatTree(std::uint32_t seed, const ob::SpaceInformationPtr& si, const FormationMetric& metric)
      : Seeded<P>(seed, si) {
    using Nearest = FlatNearest<typename P::Motion*>;
    if constexpr (std::is_same_v<P, og::RRTConnect>) {
      this->tStart_ = std::make_shared<Nearest>(metric);
      this->tGoal_ = std::make_shared<Nearest>(metric);
    } else {
      this->nn_ = std::make_shared<Nearest>(metric);
    }
  }
};

/// A seeded tree planner with FlatNearest and the extension step kRangeM.
template <class P>
std::shared_ptr<FlatTree<P>> Ranged(std::uint32_t seed, const ob::SpaceInformationPtr& si) {
  const auto& space = static_cast<const FormationSpace&>(*si->getStateSpace());
  auto p = std::make_shared<FlatTree<P>>(seed, si, space.metric());
  p->setRange(kRangeM);
  return p;
}

PlannerHandle Plain(ob::PlannerPtr planner) {
  PlannerHandle h;
  h.planner = std::move(planner);
  return h;
}

/// An optimising planner, read for its best cost.
template <class P>
PlannerHandle Optimizing(std::shared_ptr<P> p) {
  PlannerHandle h;
  h.planner = p;
  h.optimizing = true;
  h.best_cost = [raw = p.get()] { return raw->bestCost().value(); };
  return h;
}

}  // namespace

PlannerHandle MakePlanner(const std::string& name, const ob::SpaceInformationPtr& si,
                          std::uint32_t seed) {
  const std::uint32_t planner_seed = MixSeed(seed, kPlannerStream);
  if (name == "rrt") return Plain(Ranged<og::RRT>(planner_seed, si));
  if (name == "rrtconnect") return Plain(Ranged<og::RRTConnect>(planner_seed, si));
  if (name == "rrtstar") return Optimizing(Ranged<og::RRTstar>(planner_seed, si));
  if (name == "informed_rrtstar") return Optimizing(Ranged<og::InformedRRTstar>(planner_seed, si));
  // BIT*'s implicit graph draws from a private RNG that cannot be reseeded.
  if (name == "bitstar") return Optimizing(std::make_shared<og::BITstar>(si, "kBITstar"));
  if (name == "prm") return Plain(std::make_shared<SlicedPrm>(planner_seed, si));
  // LazyPRM has no RNG of its own: it samples through the space's (seeded) sampler. Its default
  // connection range (a fifth of the extent) did as well as 1.0–2.5 m on the window.
  if (name == "lazyprm") return Plain(std::make_shared<og::LazyPRM>(si));
  // KPIECE1's Discretization holds a private RNG that cannot be reseeded.
  if (name == "kpiece") {
    auto kpiece = std::make_shared<Seeded<og::KPIECE1>>(planner_seed, si);
    kpiece->setRange(kRangeM);
    return Plain(kpiece);
  }
  throw std::invalid_argument("MakePlanner: unknown algorithm '" + name + "'");
}

ob::OptimizationObjectivePtr MakeObjective(const ob::SpaceInformationPtr& si, bool optimizing) {
  auto objective = std::make_shared<FormationObjective>(si);
  if (!optimizing) objective->setCostThreshold(objective->infiniteCost());
  return objective;
}

void QuietOmplOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (ompl::msg::getLogLevel() < ompl::msg::LOG_WARN) ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  });
}

}  // namespace tetherplan
