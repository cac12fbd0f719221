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
#include <string>
#include <vector>

namespace tetherplan {

/// How FlyPath and PlanAndFly certify a flight against the dynamic rope (SimOptions::rope_model
/// kDynamic): after the flight, if the rope left the certified body or the rope or a UAV touched
/// an obstacle, the trajectories are planned again with every duration stretched by
/// 1 / speed_step (v_max × speed_step, a_max × speed_step²: the same minimum-snap geometry, slower
/// turns and gentler braking, which swing the rope less) and flown again, up to max_rounds times.
/// A static rope is inside the certified body by construction: it is flown once and judged.
struct RopeCertificationOptions {
  static constexpr int kMaxRounds = 50;

  /// When false the flight is flown once and judged, never repaired. A dynamic rope without
  /// SimOptions::monitor_rope is flown once and never certified: nothing saw where it went.
  /// Repair rounds simulate again from the start; the progress reported never goes back.
  bool repair = true;
  /// Repair rounds after the first flight, in [0, kMaxRounds]. Five rounds slow the flight to
  /// speed_step⁵ ≈ 0.33 of its speed by default: beyond that a flight that still swings out of
  /// its body needs more margin, not less speed.
  int max_rounds = 5;
  /// Factor on the speed per round, in (0, 1): 0.8 stretches every duration by 1.25.
  double speed_step = 0.8;
};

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
  /// The rope and plant are sim.rope_model / sim.plant_model; certifying a dynamic rope needs
  /// sim.monitor_rope.
  SimOptions sim;
  RopeCertificationOptions certification;
};

/// The defaults for flying in `scenario`: its flight limits, everything else as FlyOptions.
FlyOptions FlyOptionsFromScenario(const Scenario& scenario);

/// Throws std::invalid_argument naming the first bad field.
void ValidateFlyOptions(const FlyOptions& options);

/// The verdict on a flight against the rope it was flown with.
struct RopeCertification {
  /// Collision-free (UAV bodies, rope links, UAV spheres) with every rope node inside the
  /// certified body (the V body grown by tracking_margin_m) at every monitored sample. False
  /// when no flight was made.
  bool certified = false;
  /// The factor (in (0, 1]) on the limits' speed of the flight in FlyResult: 1 unless repaired.
  double speed_factor = 1;
  /// Repair rounds flown after the first flight (0 for a static rope or without repair).
  int rounds = 0;
  /// The worst rope values of the flight in FlyResult (its SimSummary::rope): the largest
  /// distance of a node outside the certified body (m, 0 inside) and the smallest rope
  /// clearance (m).
  double outside_body_max_m = 0;
  double rope_clearance_min_m = 0;
  /// Empty when certified; otherwise why not (what the last flight did, and why repair stopped).
  std::string problem;
};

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
  /// The closed-loop run in the nominal scene; empty unless flight_plan.valid. After repair,
  /// flight_plan and sim are those of the last round.
  SimResult sim;
  RopeCertification certification;
};

/// Builds the trajectories of `formation_path` with PlanFlight in the scene grown by
/// options.tracking_margin_m and, if they are valid, flies them with Simulate in `scene`, then
/// certifies the flight against its rope (RopeCertificationOptions: a dynamic rope that leaves
/// the certified body or touches an obstacle is flown again, slower). `progress` is Simulate's
/// (it starts again at 0 for each repair round); `cancel` (may be null) is polled per round
/// and passed to PlanFlight and Simulate.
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
