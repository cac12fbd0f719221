#pragma once
// The OMPL planners by name, each seeded locally, and the objective they optimise. Internal to
// core/planning (it exposes OMPL types).
//
// Reproducibility without global state: OMPL's RNG::setSeed is process-global and never called.
// Instead every random stream is seeded locally from the request seed — the space's samplers
// (FormationSpace), the planners' protected rng_ (Seeded<P>) and the path simplifier's. Same
// seed, scene and request give the same path for rrt, rrtconnect, rrtstar, informed_rrtstar (its
// rejection sampler draws from our sampler), prm (our solve(), see planner_factory.cpp) and
// lazyprm (no RNG of its own) — as long as a planner stops on its own or on a check budget, not
// on the clock. Not guaranteed: kpiece (KPIECE1's Discretization has a private RNG) and bitstar
// (BIT*'s ImplicitGraph has one); both were reproducible in our runs but that is not promised.

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>

#include <cstdint>
#include <functional>
#include <string>
#include <utility>

namespace tetherplan {

/// An OMPL planner or path simplifier P whose protected rng_ is seeded locally.
template <class P>
class Seeded : public P {
 public:
  template <class... Args>
  explicit Seeded(std::uint32_t seed, Args&&... args) : P(std::forward<Args>(args)...) {
    this->rng_.setLocalSeed(seed);
  }
};

struct PlannerHandle {
  ompl::base::PlannerPtr planner;
  /// rrtstar, informed_rrtstar and bitstar refine their solution until stopped.
  bool optimizing = false;
  /// The best cost so far, for the optimising planners' early stop (infinite before a solution).
  std::function<double()> best_cost;
};

/// The planner `name` (one of PlannerNames()) on `si` (over a FormationSpace), its RNG seeded
/// from `seed`; the tree planners search neighbours with FlatNearest. Throws
/// std::invalid_argument for another name.
PlannerHandle MakePlanner(const std::string& name, const ompl::base::SpaceInformationPtr& si,
                          std::uint32_t seed);

/// Path length in the space's metric; its informed sampler is rejection sampling over the
/// space's seeded sampler. For a non-optimising planner any path satisfies it, so that PRM and
/// LazyPRM stop at their first solution.
ompl::base::OptimizationObjectivePtr MakeObjective(const ompl::base::SpaceInformationPtr& si,
                                                   bool optimizing);

/// OMPL's log level is process-global. Raises it to warnings once (never lowers a stricter
/// setting the host program made) so that planning does not print INFO lines per request.
void QuietOmplOnce();

}  // namespace tetherplan
