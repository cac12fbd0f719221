#include "core/execution/fly.h"

#include "core/util/validation.h"

#include <algorithm>
#include <functional>
#include <sstream>
#include <string>

namespace tetherplan {
namespace {

// The limits of a flight at `speed_factor` of the original speed: every allocated duration
// stretched by 1 / speed_factor (exactly so for trapezoidal allocation above its minimum
// duration), so minimum snap keeps the geometry.
TrajectoryLimits Slowed(const TrajectoryLimits& limits, double speed_factor) {
  TrajectoryLimits slowed = limits;
  slowed.v_max_mps *= speed_factor;
  slowed.a_max_mps2 *= speed_factor * speed_factor;
  return slowed;
}

// Empty when the flight is certified; otherwise what broke it.
std::string RopeProblem(const SimSummary& s) {
  std::ostringstream out;
  const auto add = [&out](int samples, const std::string& what) {
    if (samples == 0) return;
    out << (out.tellp() > 0 ? "; " : "") << what << " in " << samples << " samples";
  };
  add(s.collisions, "the UAVs' body touched an obstacle");
  add(s.rope.rope_collisions, "the rope touched an obstacle");
  add(s.rope.uav_collisions, "a UAV touched an obstacle");
  std::ostringstream outside;
  outside << "the rope left the certified body by up to " << 1e3 * s.rope.outside_body_max_m
          << " mm";
  add(s.rope.outside_body_samples, outside.str());
  return out.str();
}

// Plans the trajectories of `formation_path` at `speed_factor` in result->grown_scene and flies
// them in `scene`; returns the problem of the flight (empty when certified).
std::string FlyOnce(const Scene& scene, const std::vector<FormationState>& formation_path,
                    const FlyOptions& options, double speed_factor,
                    const std::function<void(double fraction)>& progress, const CancelToken* cancel,
                    FlyResult* result) {
  result->flight_plan =
      PlanFlight(*result->grown_scene, formation_path, Slowed(options.limits, speed_factor),
                 options.flight_plan, cancel);
  if (!result->flight_plan.valid) {
    result->sim = SimResult();
    return "the trajectories are invalid: " + result->flight_plan.problem;
  }
  SimOptions sim = options.sim;
  sim.certified_margin_m = options.tracking_margin_m;  // the body the rope is checked against
  result->sim = Simulate(scene, result->flight_plan.trajectories, sim, progress, cancel);
  return RopeProblem(result->sim.summary);
}

// Flies `formation_path` and certifies it against its rope (RopeCertificationOptions).
void Fly(const Scene& scene, const std::vector<FormationState>& formation_path,
         const FlyOptions& options, const std::function<void(double fraction)>& progress,
         const CancelToken* cancel, FlyResult* result) {
  const RopeCertificationOptions& c = options.certification;
  const bool dynamic = options.sim.rope_model == RopeModel::kDynamic;
  // Without the rope monitor nothing says where a dynamic rope went: flown, never certified.
  const bool judged = !dynamic || options.sim.monitor_rope;
  const bool repair = c.repair && dynamic && judged;
  RopeCertification& verdict = result->certification;
  // A repair round simulates again from the start: the fraction reported never goes back.
  double reported = 0;
  const std::function<void(double)> monotone = [&](double fraction) {
    reported = std::max(reported, fraction);
    if (progress) progress(reported);
  };
  double speed_factor = 1;
  for (int round = 0;; ++round) {
    ThrowIfCancelled(cancel, "flight certification");
    std::string problem =
        FlyOnce(scene, formation_path, options, speed_factor, monotone, cancel, result);
    if (problem.empty() && !judged)
      problem = "the dynamic rope was not monitored (sim.monitor_rope)";
    verdict.speed_factor = speed_factor;
    verdict.rounds = round;
    if (!result->flight_plan.valid) {
      // The first flight's invalid plan is PlanFlight's verdict; a slower one's stops repair.
      verdict.problem = round == 0 ? "not flown: " + problem
                                   : "repair stopped at speed factor " +
                                         std::to_string(speed_factor) + ": " + problem;
      return;
    }
    const RopeSummary& rope = result->sim.summary.rope;
    verdict.outside_body_max_m = rope.outside_body_max_m;
    verdict.rope_clearance_min_m = rope.clearance_min_m;
    verdict.certified = problem.empty();
    if (verdict.certified) {
      verdict.problem.clear();
      return;
    }
    const double next = speed_factor * c.speed_step;
    const bool exhausted = !repair || round >= c.max_rounds ||
                           options.limits.v_max_mps * next < TrajectoryLimits::kMinSpeed_mps;
    if (exhausted) {
      std::ostringstream out;
      out << problem << " at speed factor " << speed_factor << " (";
      if (!repair) {
        out << (!c.repair ? "repair is off"
                : dynamic ? "an unmonitored rope is not repaired"
                          : "a static rope is not repaired");
      } else {
        out << "not certified after " << round << " repair rounds of the budget of "
            << c.max_rounds;
      }
      out << ")";
      verdict.problem = out.str();
      return;
    }
    speed_factor = next;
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
  const Validation c("FlyOptions::certification.");
  const RopeCertificationOptions& r = options.certification;
  c.IntInRange(r.max_rounds, 0, RopeCertificationOptions::kMaxRounds, "max_rounds");
  c.Require(r.speed_step > 0 && r.speed_step < 1, "speed_step", "in (0, 1)", r.speed_step);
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
