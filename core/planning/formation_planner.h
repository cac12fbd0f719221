#pragma once
// Formation path planning with OMPL in R³ × SO(2) × R² (centre, yaw, d, theta).

#include "core/geometry/formation.h"
#include "core/planning/motion_check.h"
#include "core/world/scene.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace tetherplan {

/// The outcome of a planning request (not an error: errors throw).
enum class PlanStatus {
  kSolved = 0,
  kApproximate,   ///< the planner ran out of time holding a path that ends short of the goal
  kTimeout,       ///< no path within the time limit
  kInvalidStart,  ///< see PlanResult::failed_rule
  kInvalidGoal,   ///< see PlanResult::failed_rule
};

const char* ToString(PlanStatus status);

struct PlanRequest {
  std::string algorithm = "rrt";  ///< one of PlannerNames()
  double time_limit_s = 10;       ///< planning time; simplification has its own budget
  std::uint32_t seed = 1;         ///< same seed, same scene, same request: same path
  bool simplify = true;
  double motion_resolution_m = 0.01;  ///< largest UAV / rope displacement between checks
  double simplify_time_s = 1.0;
  /// Optional overrides of the scenario's start and goal (radians).
  bool override_endpoints = false;
  FormationState start = FormationState::Zero();
  FormationState goal = FormationState::Zero();
};

/// The request the scenario file asks for.
PlanRequest RequestFromScenario(const Scenario& scenario);

struct PlanStats {
  double planning_time_s = 0;
  double simplification_time_s = 0;
  /// FCL queries, of the plain or a grown body (planning + simplification + re-check); with
  /// MotionChecker one query decides many motion samples.
  long validity_checks = 0;
  int raw_waypoints = 0;                 ///< before simplification
  bool simplification_reverted = false;  ///< the simplified path failed the dense re-check
  /// Raw segments that failed the dense re-check and were replaced by detours (see
  /// PlanFormationPath).
  double uav1_path_length_m = 0;
  double uav2_path_length_m = 0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kTimeout;
  StateRule failed_rule = StateRule::kValid;  ///< for kInvalidStart / kInvalidGoal
  std::vector<FormationState> formation;      ///< [start, ..., goal] when solved
  std::vector<Eigen::Vector3d> uav1, uav2;    ///< Decompose(formation[i])
  PlanStats stats;
};

/// Plans a collision-free formation path. Tree motions are sampled at motion_resolution_m and
/// every sample but the goal must keep half of it as clearance (MotionChecker), so that no body
/// between two samples touches an obstacle; every returned path (kSolved or kApproximate) then
/// passed a dense re-check of plain validity at half the resolution. A simplified path that
/// fails it falls back to the raw one. Throws std::invalid_argument for an unknown algorithm or
/// invalid settings. Thread-safe: concurrent calls on one Scene are allowed.
PlanResult PlanFormationPath(const Scene& scene, const PlanRequest& request);

/// A path given as formation waypoints (e.g. read back from a path JSON), re-checked densely at
/// half of `resolution_m`, as PlanFormationPath re-checks its paths: a kSolved result with UAV
/// waypoints and lengths. Throws std::invalid_argument naming the first waypoint or segment that
/// breaks a rule, and which rule.
PlanResult CheckedPath(const Scene& scene, const std::vector<FormationState>& formation,
                       double resolution_m = 0.01);

/// Writes the path as JSON (keys: scenario, rope_length, status, formation, uav1, uav2, stats)
/// to `path` atomically (a temporary file in the same directory, then rename).
/// Throws std::runtime_error naming the file on failure.
void WritePathJson(const std::string& path, const std::string& scenario_name, double rope_length_m,
                   const PlanResult& result);

}  // namespace tetherplan
