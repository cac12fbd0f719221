// The planning pipeline: validate the request, check the endpoints, search (TreeSearch), simplify
// and re-check densely.
//
// Threads: each search builds its own space, checkers (each with its own CollisionScratch) and
// planner; every planner runs in one thread (the calling one, or with PlanRequest::threads > 1
// one thread per search, joined before the call returns), so concurrent calls on one Scene are
// safe. The only process-wide effect is QuietOmplOnce() (OMPL's log level).

#include "core/planning/formation_planner.h"

#include "core/geometry/formation_segment.h"
#include "core/planning/formation_space.h"
#include "core/planning/formation_validity.h"
#include "core/planning/planner_factory.h"
#include "core/planning/search_race.h"
#include "core/util/cancel_token.h"
#include "core/util/validation.h"
#include "core/world/scenario.h"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

namespace tetherplan {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Clock = std::chrono::steady_clock;

/// Optimising planners stop early once their best cost has not improved for as many
/// termination checks (≈ iterations) as it took to find the first solution, and at least this
/// many.
constexpr long kMinRefineIterations = 1000;
/// Rounds of shortcutting, vertex reduction and collapsing in Simplify (it stops earlier once a
/// round changes nothing).
constexpr int kSimplifyRounds = 16;
/// The stream of the request seed the path simplifier draws from (see MixSeed).
constexpr std::uint32_t kSimplifierStream = 0x51000000u;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

Clock::duration Duration(double seconds) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

void ValidateRequest(const PlanRequest& r) {
  const Validation v("PlanRequest::");
  const auto& names = PlannerNames();
  if (std::find(names.begin(), names.end(), r.algorithm) == names.end()) {
    v.Fail("algorithm", "'" + r.algorithm + "' is not one of " + PlannerNameList());
  }
  namespace sr = scenario_range;
  v.Require(r.time_limit_s > 0 && r.time_limit_s <= sr::kMaxTimeS, "time_limit_s",
            "in (0, " + FormatValue(sr::kMaxTimeS) + "] s", r.time_limit_s);
  v.InRange(r.motion_resolution_m, sr::kMinMotionResolutionM, sr::kMaxMotionResolutionM,
            "motion_resolution_m");
  v.InRange(r.simplify_time_s, 0, sr::kMaxTimeS, "simplify_time_s");
  v.Require(r.max_checks >= 0, "max_checks", ">= 0 (0: unlimited)",
            static_cast<double>(r.max_checks));
  v.IntInRange(r.threads, 0, SearchRace::kMaxEntrants, "threads");
}

/// The waypoints and their decomposition into UAV positions.
void SetFormation(std::vector<FormationState> formation, PlanResult* result) {
  result->formation = std::move(formation);
  std::vector<std::vector<Eigen::Vector3d>> uavs = DecomposePath(result->formation);
  result->uav1 = std::move(uavs[0]);
  result->uav2 = std::move(uavs[1]);
}

/// Dense re-check: the first waypoint, then every segment at half the planning resolution
/// (`dense` is a MotionChecker at resolution/2), so that what was checked at the resolution
/// also holds between its samples — flights are built on these paths. Accumulates the UAV path
/// lengths over the same samples. False at the first invalid state, with `problem` naming it.
bool DenseCheck(const Scene& scene, const std::vector<FormationState>& path, MotionChecker* dense,
                CollisionScratch* scratch, double* length1, double* length2,
                std::string* problem = nullptr) {
  if (path.empty()) return false;
  auto fail = [&](size_t segment, StateRule rule) {
    if (problem != nullptr) {
      *problem = segment == 0 ? std::string("waypoint 0: ") + ToString(rule)
                              : "segment " + std::to_string(segment - 1) + " (waypoints " +
                                    std::to_string(segment - 1) + "-" + std::to_string(segment) +
                                    "): " + ToString(rule);
    }
    return false;
  };
  if (const StateRule rule = scene.Check(path.front(), scratch); rule != StateRule::kValid) {
    return fail(0, rule);
  }
  double l1 = 0, l2 = 0;
  UavPositions previous = Decompose(path.front());
  for (size_t i = 1; i < path.size(); ++i) {
    const MotionChecker::Verdict verdict = dense->FirstInvalid(path[i - 1], path[i]);
    if (verdict.first_invalid != 0) return fail(i, verdict.rule);
    for (int k = 1; k <= verdict.samples; ++k) {
      const UavPositions now = Decompose(
          k == verdict.samples ? path[i]
                               : Interpolate(path[i - 1], path[i], double(k) / verdict.samples));
      l1 += (now.p1_world - previous.p1_world).norm();
      l2 += (now.p2_world - previous.p2_world).norm();
      previous = now;
    }
  }
  *length1 = l1;
  *length2 = l2;
  return true;
}

std::vector<FormationState> ToStates(const og::PathGeometric& path) {
  std::vector<FormationState> states;
  states.reserve(path.getStateCount());
  for (size_t i = 0; i < path.getStateCount(); ++i) {
    FormationState s = FromOmpl(path.getState(i));
    s[kYaw] = WrapAngle(s[kYaw]);
    states.push_back(s);
  }
  return states;
}

/// Seeded, time-bounded simplification without B-spline smoothing. The time (and `cancel`) is
/// checked between operations, so the result is reproducible unless the budget runs out.
void Simplify(const ob::SpaceInformationPtr& si, std::uint32_t seed, double budget_s,
              const CancelToken* cancel, og::PathGeometric* path) {
  Seeded<og::PathSimplifier> simplifier(MixSeed(seed, kSimplifierStream), si);
  const Clock::time_point deadline = Clock::now() + Duration(budget_s);
  auto time_left = [&] { return Clock::now() < deadline && !IsCancelled(cancel); };
  if (!time_left()) return;
  simplifier.reduceVertices(*path);
  for (int round = 0; round < kSimplifyRounds && time_left(); ++round) {
    bool changed = simplifier.shortcutPath(*path);
    if (!time_left()) break;
    changed |= simplifier.reduceVertices(*path);
    if (!time_left()) break;
    changed |= simplifier.collapseCloseVertices(*path);
    if (!changed) break;
  }
}

/// One OMPL search in the formation space: space, validity and motion checkers, problem and
/// planner, set up for `params` between two valid states.
class TreeSearch {
 public:
  TreeSearch(const Scene& scene, const SpaceParams& params, const FormationState& start,
             const FormationState& goal, const std::string& algorithm, std::uint32_t seed) {
    space_ = std::make_shared<FormationSpace>(params);
    si_ = std::make_shared<ob::SpaceInformation>(space_);
    checker_ = std::make_shared<FormationChecker>(si_.get(), scene);
    si_->setStateValidityChecker(checker_);
    ob::ScopedState<> s(space_), g(space_);
    ToOmpl(start, s.get());
    ToOmpl(goal, g.get());
    // Samples keep half the resolution as clearance, so that nothing touches between them
    // either: the dense re-check at half the resolution then passes, and flights built on
    // the path do not graze. The endpoints are exempt as OMPL stores them (yaw wrapped).
    motions_ = std::make_shared<FormationMotionValidator>(si_.get(), scene, params.resolution_m,
                                                          0.5 * params.resolution_m,
                                                          FromOmpl(s.get()), FromOmpl(g.get()));
    si_->setMotionValidator(motions_);
    si_->setup();
    problem_ = std::make_shared<ob::ProblemDefinition>(si_);
    problem_->setStartAndGoalStates(s, g);
    handle_ = MakePlanner(algorithm, si_, seed);
    problem_->setOptimizationObjective(MakeObjective(si_, handle_.optimizing));
    handle_.planner->setProblemDefinition(problem_);
    handle_.planner->setup();
  }

  /// Searches until the deadline, `cancel` is requested, `checks_before` + checks() reaches
  /// max_checks (> 0), or (with a `race`) search `index` of the race is beaten; an exact
  /// solution found unbeaten is entered in the race.
  /// rrt, rrtconnect, kpiece, prm and lazyprm return at their first exact solution. The
  /// optimising planners run to the end, or stop early once their best cost has stalled for
  /// max(kMinRefineIterations, checks-to-first-solution) termination checks: counting checks,
  /// not time, keeps them reproducible whenever the early stop (not the clock) ends them.
  void Solve(Clock::time_point deadline, long max_checks, long checks_before,
             const CancelToken* cancel, SearchRace* race = nullptr, int index = 0) {
    long evaluations = 0, first_solution_at = -1, improved_at = -1;
    double best = std::numeric_limits<double>::infinity();
    bool beaten = false;
    const ob::PlannerTerminationCondition ptc([&] {
      if (Clock::now() >= deadline || IsCancelled(cancel)) return true;
      if (max_checks > 0 && checks_before + checks() >= max_checks) return true;
      if (race != nullptr && race->Beaten(checks(), index)) return beaten = true;
      if (!handle_.optimizing) return false;
      ++evaluations;
      const double cost = handle_.best_cost();  // NaN before setup: never "better"
      if (cost < best) {
        if (first_solution_at < 0) first_solution_at = evaluations;
        best = cost;
        improved_at = evaluations;
      }
      return first_solution_at >= 0 &&
             evaluations - improved_at >= std::max(kMinRefineIterations, first_solution_at);
    });
    const ob::PlannerStatus status = handle_.planner->solve(ptc);
    exact_ = status == ob::PlannerStatus::EXACT_SOLUTION && problem_->hasExactSolution();
    approximate_ = !exact_ &&
                   (status == ob::PlannerStatus::EXACT_SOLUTION ||
                    status == ob::PlannerStatus::APPROXIMATE_SOLUTION) &&
                   problem_->hasSolution();
    if (race != nullptr && exact_ && !beaten) race->Solved(checks(), index);
  }

  bool exact() const { return exact_; }
  bool approximate() const { return approximate_; }
  /// The solution; precondition: exact() or approximate().
  og::PathGeometric path() const { return *problem_->getSolutionPath()->as<og::PathGeometric>(); }
  const ob::SpaceInformationPtr& si() const { return si_; }
  /// Collision queries made so far (states and motions).
  long checks() const { return checker_->checks() + motions_->checker().queries(); }

 private:
  std::shared_ptr<FormationSpace> space_;
  ob::SpaceInformationPtr si_;
  std::shared_ptr<FormationChecker> checker_;
  std::shared_ptr<FormationMotionValidator> motions_;
  ob::ProblemDefinitionPtr problem_;
  PlannerHandle handle_;
  bool exact_ = false, approximate_ = false;
};

/// Checks the endpoints; false (with `result` the kInvalidStart / kInvalidGoal outcome) unless
/// both are valid.
bool EndpointsValid(const Scene& scene, const FormationState& start, const FormationState& goal,
                    CollisionScratch* scratch, PlanResult* result) {
  for (const bool is_start : {true, false}) {
    const StateRule rule = scene.Check(is_start ? start : goal, scratch);
    if (rule != StateRule::kValid) {
      result->status = is_start ? PlanStatus::kInvalidStart : PlanStatus::kInvalidGoal;
      result->failed_rule = rule;
      result->stats.validity_checks = result->stats.search_checks = scratch->checks();
      return false;
    }
  }
  return true;
}

/// The search's path with exactly the requested endpoints (OMPL stores them with yaw wrapped);
/// an approximate path keeps its own end.
std::vector<FormationState> WithEndpoints(std::vector<FormationState> states, bool exact,
                                          const FormationState& start, const FormationState& goal) {
  if (states.size() == 1 && exact) states.push_back(goal);
  if (!states.empty()) states.front() = start;
  if (exact) states.back() = goal;
  return states;
}

/// A search of a request and the seed it drew from.
struct Entrant {
  std::unique_ptr<TreeSearch> search;
  std::uint32_t seed = 0;
};

int ThreadCount(int requested) {
  if (requested > 0) return requested;
  const unsigned int hardware = std::thread::hardware_concurrency();
  return static_cast<int>(std::clamp(hardware, 1u, unsigned{SearchRace::kMaxEntrants}));
}

/// The search of `request` until `deadline`: with one thread, in this one; with n, n searches
/// each in its own thread (this one runs search 0), search i seeded with seed + i (wrapping),
/// raced by SearchRace's rule. Returns the winner, or search 0 when none solved. Each search
/// builds its own space, checkers and planner; the scene is shared read-only.
Entrant SearchFor(const Scene& scene, const PlanRequest& request, const FormationState& start,
                  const FormationState& goal, Clock::time_point deadline, long checks_before,
                  const CancelToken* cancel) {
  const int n = ThreadCount(request.threads);
  SearchRace race;
  auto run = [&](int i) {
    Entrant e;
    e.seed = request.seed + static_cast<std::uint32_t>(i);
    e.search = std::make_unique<TreeSearch>(
        scene, SpaceParamsFor(scene.scenario(), request.motion_resolution_m, e.seed), start, goal,
        request.algorithm, e.seed);
    e.search->Solve(deadline, request.max_checks, checks_before, cancel, n > 1 ? &race : nullptr,
                    i);
    return e;
  };
  if (n == 1) return run(0);
  std::vector<Entrant> entrants(n);
  std::vector<std::exception_ptr> errors(n);
  auto guarded = [&](int i) {
    try {
      entrants[i] = run(i);
    } catch (...) {
      errors[i] = std::current_exception();
      race.Abandon();
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(n - 1);
  try {
    for (int i = 1; i < n; ++i) threads.emplace_back(guarded, i);
  } catch (...) {  // no thread to be had: stop those started, then report it
    race.Abandon();
    for (std::thread& thread : threads) thread.join();
    throw;
  }
  guarded(0);
  for (std::thread& thread : threads) thread.join();
  for (const std::exception_ptr& error : errors) {
    if (error) std::rethrow_exception(error);
  }
  return std::move(entrants[std::max(race.Winner(), 0)]);
}

}  // namespace

const char* ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kApproximate:
      return "approximate";
    case PlanStatus::kTimeout:
      return "timeout";
    case PlanStatus::kInvalidStart:
      return "invalid_start";
    case PlanStatus::kInvalidGoal:
      return "invalid_goal";
  }
  return "unknown";
}

PlanRequest RequestFromScenario(const Scenario& scenario) {
  PlanRequest r;
  r.algorithm = scenario.planner.algorithm;
  r.time_limit_s = scenario.planner.time_limit_s;
  r.seed = scenario.planner.seed;
  r.simplify = scenario.planner.simplify;
  r.motion_resolution_m = scenario.planner.motion_resolution_m;
  r.simplify_time_s = scenario.planner.simplify_time_s;
  r.override_endpoints = false;
  r.start = scenario.start;
  r.goal = scenario.goal;
  return r;
}

PlanResult PlanFormationPath(const Scene& scene, const PlanRequest& request,
                             const CancelToken* cancel) {
  ValidateRequest(request);
  const Scenario& scenario = scene.scenario();
  const FormationState start = request.override_endpoints ? request.start : scenario.start;
  const FormationState goal = request.override_endpoints ? request.goal : scenario.goal;

  PlanResult result;
  result.provenance = {request, request.motion_resolution_m};
  result.stats.seed = request.seed;
  CollisionScratch scratch(scene);  // endpoints and the dense re-check
  if (!EndpointsValid(scene, start, goal, &scratch, &result)) return result;
  QuietOmplOnce();

  const Clock::time_point t0 = Clock::now();
  const Entrant entrant = SearchFor(scene, request, start, goal,
                                    t0 + Duration(request.time_limit_s), scratch.checks(), cancel);
  const TreeSearch& search = *entrant.search;
  ThrowIfCancelled(cancel, "planning");
  result.stats.seed = entrant.seed;
  // The provenance names the seed that reproduces this path alone (threads = 1).
  result.provenance.request->seed = entrant.seed;
  result.stats.planning_time_s = Seconds(Clock::now() - t0);
  result.stats.search_checks = scratch.checks() + search.checks();
  MotionChecker dense(scene, 0.5 * request.motion_resolution_m);
  auto count_checks = [&] {
    result.stats.validity_checks = scratch.checks() + search.checks() + dense.queries();
  };
  const bool exact = search.exact();
  if (!exact && !search.approximate()) {
    result.status = PlanStatus::kTimeout;
    count_checks();
    return result;
  }

  const og::PathGeometric raw = search.path();
  result.stats.raw_waypoints = static_cast<int>(raw.getStateCount());
  const Clock::time_point t1 = Clock::now();
  std::vector<FormationState> chosen;
  double length1 = 0, length2 = 0;
  bool ok = false;
  if (request.simplify && raw.getStateCount() > 2) {
    og::PathGeometric simplified(raw);
    Simplify(search.si(), entrant.seed, request.simplify_time_s, cancel, &simplified);
    ThrowIfCancelled(cancel, "planning");
    chosen = WithEndpoints(ToStates(simplified), exact, start, goal);
    ok = DenseCheck(scene, chosen, &dense, &scratch, &length1, &length2);
    if (!ok) result.stats.simplification_reverted = true;
  }
  if (!ok) {
    chosen = WithEndpoints(ToStates(raw), exact, start, goal);
    ok = DenseCheck(scene, chosen, &dense, &scratch, &length1, &length2);
  }
  result.stats.simplification_time_s = Seconds(Clock::now() - t1);
  count_checks();
  if (!ok) {
    result.status = PlanStatus::kTimeout;  // never return a path that failed the re-check
    return result;
  }
  result.status = exact ? PlanStatus::kSolved : PlanStatus::kApproximate;
  SetFormation(std::move(chosen), &result);
  result.stats.uav1_path_length_m = length1;
  result.stats.uav2_path_length_m = length2;
  return result;
}

PlanResult CheckedPath(const Scene& scene, const std::vector<FormationState>& formation,
                       double resolution_m) {
  const Validation v("CheckedPath: ");
  if (formation.size() < 2) {
    v.Fail("formation", "needs at least 2 waypoints, got " + std::to_string(formation.size()));
  }
  v.Positive(resolution_m, "resolution_m");
  CollisionScratch scratch(scene);
  MotionChecker dense(scene, 0.5 * resolution_m);
  PlanResult result;
  result.provenance.motion_resolution_m = resolution_m;
  std::string problem;
  if (!DenseCheck(scene, formation, &dense, &scratch, &result.stats.uav1_path_length_m,
                  &result.stats.uav2_path_length_m, &problem)) {
    throw std::invalid_argument("CheckedPath: the path is not valid in this scene: " + problem);
  }
  result.status = PlanStatus::kSolved;
  SetFormation(formation, &result);
  result.stats.raw_waypoints = static_cast<int>(formation.size());
  result.stats.validity_checks = scratch.checks() + dense.queries();
  return result;
}

}  // namespace tetherplan
