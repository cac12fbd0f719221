#include "core/execution/fly.h"

#include "core/util/validation.h"

#include <string>

namespace tetherplan {
namespace {

// Checks the trajectories of `formation_path` in result->grown_scene, flies them in `scene`.
void Fly(const Scene& scene, const std::vector<FormationState>& formation_path,
         const FlyOptions& options, const std::function<void(double fraction)>& progress,
         const CancelToken* cancel, FlyResult* result) {
  result->flight_plan =
      PlanFlight(*result->grown_scene, formation_path, options.limits, options.flight_plan, cancel);
  if (result->flight_plan.valid) {
    SimOptions sim = options.sim;
    sim.certified_margin_m = options.tracking_margin_m;  // the body the rope is checked against
    result->sim = Simulate(scene, result->flight_plan.trajectories, sim, progress, cancel);
  }
}

}  // namespace

FlyOptions FlyOptionsFromScenario(const Scenario& scenario) {
  FlyOptions options;
  options.limits = LimitsFromScenario(scenario);
  return options;
}

void ValidateFlyOptions(const FlyOptions& options) {
  const Validation v("FlyOptions::");
  v.InRange(options.tracking_margin_m, 0.0, FlyOptions::kMaxTrackingMargin_m, "tracking_margin_m");
  ValidateTrajectoryLimits(options.limits, Validation("FlyOptions::limits."));
  ValidateFlightPlanOptions(options.flight_plan);
  ValidateSimOptions(options.sim);
}

FlyResult FlyPath(const Scene& scene, const std::vector<FormationState>& formation_path,
                  const FlyOptions& options, const std::function<void(double fraction)>& progress,
                  const CancelToken* cancel) {
  ValidateFlyOptions(options);
  FlyResult result;
  result.grown_scene = scene.WithMargin(options.tracking_margin_m);
  Fly(scene, formation_path, options, progress, cancel, &result);
  return result;
}

FlyResult PlanAndFly(const Scene& scene, const PlanRequest& request, const FlyOptions& options,
                     const std::function<void(double fraction)>& progress,
                     const CancelToken* cancel) {
  ValidateFlyOptions(options);
  FlyResult result;
  result.grown_scene = scene.WithMargin(options.tracking_margin_m);
  result.path = PlanFormationPath(*result.grown_scene, request, cancel);
  if (result.path->status == PlanStatus::kSolved) {
    Fly(scene, result.path->formation, options, progress, cancel, &result);
  } else {
    result.flight_plan.problem =
        std::string("not flown: the path is ") + ToString(result.path->status) + ", not solved";
  }
  return result;
}

}  // namespace tetherplan
