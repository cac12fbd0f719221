#pragma once
// The flight pipeline, in one place: grow the scene by the tracking margin, (plan the path in
// it,) build the synchronized trajectories and repair them in it, then fly them in the nominal
// scene.

#include "core/execution/flight_plan.h"
#include "core/execution/sim.h"
#include "core/execution/trajectory.h"
#include "core/geometry/formation.h"
#include "core/planning/formation_planner.h"
#include "core/world/scene.h"

#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace tetherplan {

/// Settings of FlyPath and PlanAndFly.
struct FlyOptions {
  /// Beyond a metre of tracking error the flight has failed anyway.
  static constexpr double kMaxTrackingMargin_m = SimOptions::kMaxCertifiedMargin_m;

  /// Every margin of the V body is grown by this (m, in [0, kMaxTrackingMargin_m]) to
  /// plan the path and check the trajectories, while the flight and its monitor use the nominal
  /// scene: about this much tracking error then stays collision-free. Paths planned against
  /// the nominal body may pass obstacles with well under 1 mm of clearance.
  double tracking_margin_m = 0.02;
  /// Speed and acceleration bounds of the trajectories; FlyOptionsFromScenario takes the
  /// scenario's.
  TrajectoryLimits limits;
  FlightPlanOptions flight_plan;
  SimOptions sim;
};

/// The defaults for flying in `scenario`: its flight limits, everything else as FlyOptions.
FlyOptions FlyOptionsFromScenario(const Scenario& scenario);

/// Throws std::invalid_argument naming the first bad field.
void ValidateFlyOptions(const FlyOptions& options);

/// What the pipeline made.
struct FlyResult {
  /// The scene grown by tracking_margin_m: the path was planned and the trajectories were
  /// checked in it.
  std::shared_ptr<const Scene> grown_scene;
  /// PlanAndFly's path (planned in grown_scene); empty for FlyPath.
  std::optional<PlanResult> path;
  /// The trajectories, checked and repaired in grown_scene. Without trajectories (valid =
  /// false, `problem` says why) when PlanAndFly's path was not solved.
  FlightPlan flight_plan;
  /// The closed-loop run in the nominal scene; empty unless flight_plan.valid.
  SimResult sim;
};

/// Builds the trajectories of `formation_path` with PlanFlight in the scene grown by
/// options.tracking_margin_m and, if they are valid, flies them with Simulate in `scene`.
/// `progress` is Simulate's; `cancel` (may be null) is PlanFlight's and Simulate's.
/// Thread-safe as PlanFlight and Simulate.
/// @throws std::invalid_argument for invalid options or a path PlanFlight rejects; Cancelled
///         once `cancel` is requested.
FlyResult FlyPath(const Scene& scene, const std::vector<FormationState>& formation_path,
                  const FlyOptions& options,
                  const std::function<void(double fraction)>& progress = {},
                  const CancelToken* cancel = nullptr);

/// Plans `request` with PlanFormationPath in the scene grown by options.tracking_margin_m and,
/// only if the path is kSolved, flies it as FlyPath does; `cancel` is passed to every stage.
/// @throws std::invalid_argument for invalid options or an invalid request; Cancelled once
///         `cancel` is requested.
FlyResult PlanAndFly(const Scene& scene, const PlanRequest& request, const FlyOptions& options,
                     const std::function<void(double fraction)>& progress = {},
                     const CancelToken* cancel = nullptr);

}  // namespace tetherplan
