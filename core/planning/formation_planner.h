#pragma once
// Formation path planning with OMPL in R³ × SO(2) × R² (centre, yaw, d, theta).

#include "core/geometry/formation.h"
#include "core/planning/motion_check.h"
#include "core/util/cancel_token.h"
#include "core/world/scene.h"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tetherplan {

/// The outcome of a planning request (not an error: errors throw).
enum class PlanStatus {
  kSolved = 0,
  kApproximate,   ///< out of time or checks, holding a path that ends short of the goal
  kTimeout,       ///< no path within the time limit or the check budget
  kInvalidStart,  ///< see PlanResult::failed_rule
  kInvalidGoal,   ///< see PlanResult::failed_rule
};

const char* ToString(PlanStatus status);

struct PlanRequest {
  std::string algorithm = "rrt";  ///< one of PlannerNames()
  double time_limit_s = 10;       ///< s of search; simplification has its own budget
  std::uint32_t seed = 1;         ///< same seed, same scene, same request: same path
  bool simplify = true;
  double motion_resolution_m = 0.01;  ///< largest UAV / rope displacement between checks
  double simplify_time_s = 1.0;       ///< s; checked between simplification steps
  /// Optional overrides of the scenario's start and goal (radians).
  bool override_endpoints = false;
  FormationState start = FormationState::Zero();
  FormationState goal = FormationState::Zero();
  /// Budget of collision queries for the search (PlanStats::search_checks); 0 = unlimited.
  /// Once it is spent the search ends as at its time limit (kTimeout, or kApproximate from a
  /// planner holding a partial path) at the planner's next termination check, so it overshoots
  /// by the queries of one planner iteration (rrt: one extension, at most 2n + 1 queries for its
  /// n motion samples; prm: one milestone with its connections). Simplification (bounded by
  /// simplify_time_s) and the dense re-check (bounded by the path's length) come on top and are
  /// not cut short: a path found within the budget is never dropped for it. With a budget and a
  /// time limit the clock does not reach, the outcome is the same at any machine speed — except
  /// for lazyprm, whose roadmap grows without collision queries, so that on an unreachable goal
  /// only the clock ends it.
  long max_checks = 0;
  /// Planners raced (0: one per hardware thread), planner i seeded with seed + i; the result is
  /// the solution found with the fewest collision queries, ties to the lower index (see
  /// PlanFormationPath). 1: one planner in the calling thread, as before threads existed.
  int threads = 1;
};

/// The request the scenario file asks for (no check budget).
PlanRequest RequestFromScenario(const Scenario& scenario);

struct PlanStats {
  double planning_time_s = 0;
  double simplification_time_s = 0;
  /// FCL queries, of the plain or a grown body (planning + simplification + re-check); with
  /// MotionChecker one query decides many motion samples.
  long validity_checks = 0;
  /// Of validity_checks, those made until the search ended (the endpoint checks included):
  /// what PlanRequest::max_checks bounds.
  long search_checks = 0;
  int raw_waypoints = 0;                 ///< before simplification
  bool simplification_reverted = false;  ///< the simplified path failed the dense re-check
  /// Lengths of the UAV paths (m), summed over the dense re-check's samples.
  double uav1_path_length_m = 0;
  double uav2_path_length_m = 0;
  /// The seed of the search whose path this is: PlanRequest::seed + its index in the race (the
  /// request's seed with one thread, or when no search solved).
  std::uint32_t seed = 0;
};

/// How a result came to be: what its path JSON records as "provenance".
struct PathProvenance {
  /// The request it was planned with (PlanFormationPath); empty for CheckedPath's given
  /// waypoints, whose planner, seed and limits are unknown.
  std::optional<PlanRequest> request;
  /// The motion resolution (m) its motions were checked at; the dense re-check ran at half of
  /// it. Known for every result.
  double motion_resolution_m = 0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kTimeout;
  StateRule failed_rule = StateRule::kValid;  ///< for kInvalidStart / kInvalidGoal
  std::vector<FormationState> formation;      ///< [start, ..., goal] when solved
  std::vector<Eigen::Vector3d> uav1, uav2;    ///< Decompose(formation[i])
  PlanStats stats;
  PathProvenance provenance;
};

/// Plans a collision-free formation path. Tree motions are sampled at motion_resolution_m and
/// every sample but the goal must keep half of it as clearance (MotionChecker), so that no body
/// between two samples touches an obstacle; every returned path (kSolved or kApproximate) then
/// passed a dense re-check of plain validity at half the resolution. A simplified path that
/// fails it falls back to the raw one. Throws std::invalid_argument naming the field of an
/// invalid request (an unknown algorithm, a time or resolution not finite and > 0, a negative
/// simplify_time_s or max_checks, threads outside [0, 256]). Thread-safe: concurrent calls on
/// one Scene are allowed.
///
/// With threads n > 1 it races n searches, search i seeded with seed + i (unsigned, wrapping),
/// each with the time limit and the check budget: the path is that of the search that solved
/// with the fewest search queries, ties to the lowest index (a search is stopped once it has
/// made more queries than the best solution so far), simplified with that search's seed
/// (PlanStats::seed). Queries at a solution depend on the seed only, so the result does not
/// depend on thread timing unless the time limit ends a search that would have won; with one
/// thread the result is that of seed alone, as before. When no search solves, search 0's
/// outcome is returned (kApproximate or kTimeout).
/// `cancel` (may be null) is polled at every planner termination check and between
/// simplification steps; once it is requested the call throws Cancelled (within about one
/// planner iteration or simplification step) and returns nothing.
PlanResult PlanFormationPath(const Scene& scene, const PlanRequest& request,
                             const CancelToken* cancel = nullptr);

/// A path given as formation waypoints (e.g. read back from a path JSON), re-checked densely at
/// half of `resolution_m`, as PlanFormationPath re-checks its paths: a kSolved result with UAV
/// waypoints and lengths. Throws std::invalid_argument for fewer than 2 waypoints, a
/// resolution not finite and > 0, or naming the first waypoint or segment that breaks a rule,
/// and which rule.
PlanResult CheckedPath(const Scene& scene, const std::vector<FormationState>& formation,
                       double resolution_m = 0.01);

}  // namespace tetherplan
