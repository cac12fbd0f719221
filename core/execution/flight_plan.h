#pragma once
// From a formation path to two synchronised, collision-checked UAV trajectories.

#include "core/execution/trajectory.h"
#include "core/geometry/formation.h"
#include "core/util/cancel_token.h"
#include "core/world/scene.h"

#include <limits>
#include <string>
#include <vector>

namespace tetherplan {

/// Settings of PlanFlight.
struct FlightPlanOptions {
  /// Bounds of the fields below: past them the dense check or the refinement would not end in
  /// useful time.
  static constexpr double kMinSampleSpacing_m = 1e-4, kMaxLength_m = 10.0;
  static constexpr int kMaxRefinements = 100, kMaxWaypoints = 100000;
  static constexpr double kMaxDurationRatio = 1e6;

  /// Largest displacement of either UAV between two checked samples of the flown trajectories
  /// (m), in [kMinSampleSpacing_m, kMaxLength_m]. The time step is sample_spacing_m / v_max
  /// (the trajectories respect v_max).
  double sample_spacing_m = 0.01;
  /// Re-solve rounds after the first, in [0, kMaxRefinements]. Each round splits every failing
  /// segment.
  int max_refinements = 12;
  /// Upper bound on the waypoint count after refinement, in [2, kMaxWaypoints].
  int max_waypoints = 600;
  /// A failing segment whose longer UAV chord is below this (m, in [kMinSampleSpacing_m,
  /// kMaxLength_m]) is not split further.
  double min_segment_length_m = 0.01;
  /// Neighbouring segment durations (as allocated) may differ by at most this factor
  /// (in (1, kMaxDurationRatio]):
  /// after a split, the longer neighbour of a too-short segment is split too (at its midpoint,
  /// on the planned formation segment), so min-snap stays well conditioned.
  double max_duration_ratio = 20.0;
  /// Also compute FlightPlan::min_clearance_m of a valid plan (one Scene::Clearance per
  /// sample of the final grid, ~4× the cost of the check).
  bool compute_clearance = false;
};

/// Throws std::invalid_argument naming the first bad field.
void ValidateFlightPlanOptions(const FlightPlanOptions& options);

/// The outcome of PlanFlight (not an error: errors throw).
struct FlightPlan {
  /// trajectories.uav[0] is UAV1 (p1 of the formation), uav[1] is UAV2; shared durations.
  SynchronizedTrajectories trajectories;
  /// The formation waypoints the trajectories pass through, one per knot: the input path plus
  /// the states inserted by refinement and duration balancing (all on the input path's
  /// straight formation segments). Empty trajectories when a waypoint itself is invalid.
  std::vector<FormationState> waypoints;
  /// Every dense sample of the flown formation passed Scene::Check and kept the rope slack.
  bool valid = false;
  /// Empty when valid; otherwise which segment broke which rule, at what time.
  std::string problem;
  /// Refinement rounds used (re-solves after the first solve).
  int refinements = 0;
  /// Samples checked in the last round (the one that decided `valid`).
  int samples_checked = 0;
  /// Samples checked over all rounds.
  long samples_checked_total = 0;
  /// Time step of the dense check (s).
  double check_step_s = 0;
  /// For an invalid plan: the first failing sample's knot segment, the input path segment it
  /// lies on, its time (s) and the rule it broke; -1 / kValid when valid.
  int failed_segment = -1;
  int failed_path_segment = -1;
  double failed_time_s = 0;
  StateRule failed_rule = StateRule::kValid;
  /// Largest ratio of neighbouring segment durations in `trajectories`.
  double duration_ratio = 1;
  /// Smallest Scene::Clearance over the final grid (m): the tracking error the flight can
  /// afford. NaN unless options.compute_clearance and valid; +inf without obstacles.
  double min_clearance_m = std::numeric_limits<double>::quiet_NaN();
};

/// Turns a formation path [start, ..., goal] into synchronised minimum-snap trajectories:
/// decomposes every waypoint into UAV positions, calls PlanSynchronized (shared durations),
/// then samples both trajectories on one time grid (no UAV moving more than
/// options.sample_spacing_m between samples), composes the flown formation state of each
/// sample and checks it with Scene::Check and for a slack rope (|p1 − p2| < rope length).
/// Between waypoints the UAVs follow the polynomials, not the straight formation segment, so
/// wherever a sample fails, the midpoint of that segment (Interpolate, on the planned formation
/// segment) is inserted as an extra waypoint and the trajectories are solved again, until all
/// samples pass or the refinement budget is used up (then valid = false and `problem` says which
/// segment broke which rule). An input waypoint that fails Scene::Check gives valid = false at
/// once (no trajectories). Consecutive waypoints whose UAV positions coincide are merged.
/// Thread-safe (one CollisionScratch per call). `cancel` (may be null) is polled before every
/// round (one solve and one dense check).
/// @throws std::invalid_argument for fewer than 2 waypoints, a non-finite waypoint or
///         coincident UAVs in one, invalid limits or options; Cancelled once `cancel` is
///         requested.
FlightPlan PlanFlight(const Scene& scene, const std::vector<FormationState>& formation_path,
                      const TrajectoryLimits& limits, const FlightPlanOptions& options = {},
                      const CancelToken* cancel = nullptr);

/// The scenario's flight limits as trajectory limits.
TrajectoryLimits LimitsFromScenario(const Scenario& scenario);

}  // namespace tetherplan
