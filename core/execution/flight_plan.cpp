#include "core/execution/flight_plan.h"

#include "core/geometry/formation_segment.h"
#include "core/util/validation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tetherplan {
namespace {

// Closer than this (m) counts as the same position.
constexpr double kCoincident_m = 1e-9;

// The formation waypoints with, for each knot segment k (knot k to k+1), the input path segment
// it lies on.
struct Knots {
  std::vector<FormationState> states;
  std::vector<int> path_segment;
};

double ChordLength(const FormationState& a, const FormationState& b) {
  const UavPositions pa = Decompose(a);
  const UavPositions pb = Decompose(b);
  return std::max((pb.p1_world - pa.p1_world).norm(), (pb.p2_world - pa.p2_world).norm());
}

void Split(Knots* knots, int k) {
  const FormationState mid = Interpolate(knots->states[k], knots->states[k + 1], 0.5);
  knots->states.insert(knots->states.begin() + k + 1, mid);
  knots->path_segment.insert(knots->path_segment.begin() + k + 1, knots->path_segment[k]);
}

// Splits segments whose allocated duration exceeds max_ratio times a neighbour's, until none
// does or the waypoint budget is reached.
void BalanceDurations(const TrajectoryLimits& limits, const FlightPlanOptions& options,
                      Knots* knots) {
  for (int pass = 0; pass < 64; ++pass) {
    const std::vector<double> d = AllocateDurations(DecomposePath(knots->states), limits);
    std::vector<int> split;
    const int m = static_cast<int>(d.size());
    for (int k = 0; k < m; ++k) {
      const bool too_long = (k > 0 && d[k] > options.max_duration_ratio * d[k - 1]) ||
                            (k + 1 < m && d[k] > options.max_duration_ratio * d[k + 1]);
      if (too_long) split.push_back(k);
    }
    if (split.empty()) return;
    for (auto it = split.rbegin(); it != split.rend(); ++it) {
      if (static_cast<int>(knots->states.size()) >= options.max_waypoints) return;
      Split(knots, *it);
    }
  }
}

double DurationRatio(const std::vector<double>& d) {
  double ratio = 1;
  for (size_t k = 1; k < d.size(); ++k) {
    ratio = std::max(ratio, std::max(d[k] / d[k - 1], d[k - 1] / d[k]));
  }
  return ratio;
}

void ValidateInputs(const std::vector<FormationState>& formation_path,
                    const TrajectoryLimits& limits, const FlightPlanOptions& options) {
  ValidateFlightPlanOptions(options);
  ValidateTrajectoryLimits(limits, Validation("PlanFlight: limits."));
  if (formation_path.size() < 2) {
    throw std::invalid_argument("PlanFlight: the formation path needs at least 2 waypoints, got " +
                                std::to_string(formation_path.size()));
  }
}

// The knots of the input path: every waypoint finite with the UAVs apart; consecutive waypoints
// with the same UAV positions merged (a duplicate goal keeps the earlier copy).
Knots KnotsOf(const std::vector<FormationState>& formation_path) {
  Knots knots;
  for (size_t i = 0; i < formation_path.size(); ++i) {
    const FormationState& s = formation_path[i];
    if (!s.allFinite()) {
      throw std::invalid_argument("PlanFlight: formation waypoint " + std::to_string(i) +
                                  " is not finite");
    }
    const UavPositions p = Decompose(s);
    if ((p.p1_world - p.p2_world).norm() <= kCoincident_m) {
      throw std::invalid_argument("PlanFlight: formation waypoint " + std::to_string(i) +
                                  " puts both UAVs at one point (d = 0)");
    }
    if (!knots.states.empty()) {
      const UavPositions q = Decompose(knots.states.back());
      const bool same = (p.p1_world - q.p1_world).norm() <= kCoincident_m &&
                        (p.p2_world - q.p2_world).norm() <= kCoincident_m;
      if (same && (i + 1 < formation_path.size() || knots.states.size() >= 2)) continue;
      knots.path_segment.push_back(static_cast<int>(i) - 1);
    }
    knots.states.push_back(s);
  }
  return knots;
}

// Fills *plan as invalid and returns true when an input waypoint itself breaks a rule: no
// refinement can repair that.
bool RejectInvalidWaypoint(const Scene& scene, const std::vector<FormationState>& formation_path,
                           const Knots& knots, CollisionScratch* scratch, FlightPlan* plan) {
  for (size_t i = 0; i < formation_path.size(); ++i) {
    const StateRule rule = scene.Check(formation_path[i], scratch);
    if (rule == StateRule::kValid) continue;
    plan->waypoints = knots.states;
    plan->failed_rule = rule;
    plan->failed_path_segment = static_cast<int>(std::min(i, formation_path.size() - 2));
    plan->problem = "formation waypoint " + std::to_string(i) + " is invalid: " + ToString(rule);
    return true;
  }
  return false;
}

// One dense check of the flown formation on one time grid.
struct DenseCheck {
  int steps = 0;  // grid intervals: samples at i·dt_s, i = 0..steps (the last at the end)
  double dt_s = 0;
  std::vector<char> failing;  // per knot segment: a sample on it failed
  int first_segment = -1;     // the first failing sample's knot segment, time and rule
  double first_time_s = 0;
  StateRule first_rule = StateRule::kValid;

  double TimeOf(int i, double duration_s) const { return i == steps ? duration_s : i * dt_s; }
};

// Samples both trajectories so that no UAV moves more than options.sample_spacing_m between
// samples (both respect v_max) and classifies each flown formation with Scene::CheckUavs.
DenseCheck CheckFlown(const Scene& scene, const SynchronizedTrajectories& trajectories,
                      const TrajectoryLimits& limits, const FlightPlanOptions& options,
                      CollisionScratch* scratch) {
  const PiecewisePolynomial& tr1 = trajectories.uav[0];
  const PiecewisePolynomial& tr2 = trajectories.uav[1];
  const double duration = tr1.duration_s();
  DenseCheck check;
  check.steps = std::max(
      1, static_cast<int>(std::ceil(duration * limits.v_max_mps / options.sample_spacing_m)));
  check.dt_s = duration / check.steps;
  check.failing.assign(tr1.segment_count(), 0);
  for (int i = 0; i <= check.steps; ++i) {
    const double t = check.TimeOf(i, duration);
    const StateRule rule = scene.CheckUavs(tr1.Evaluate(t), tr2.Evaluate(t), scratch);
    if (rule == StateRule::kValid) continue;
    const int k = tr1.SegmentAt(t);
    check.failing[k] = 1;
    if (check.first_segment < 0) {
      check.first_segment = k;
      check.first_time_s = t;
      check.first_rule = rule;
    }
  }
  return check;
}

// The smallest Scene::Clearance over the grid of `check` (+inf without obstacles).
double MinClearance(const Scene& scene, const SynchronizedTrajectories& trajectories,
                    const DenseCheck& check, CollisionScratch* scratch) {
  const PiecewisePolynomial& tr1 = trajectories.uav[0];
  const PiecewisePolynomial& tr2 = trajectories.uav[1];
  double clearance = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= check.steps; ++i) {
    const double t = check.TimeOf(i, tr1.duration_s());
    const double c = scene.Clearance(Compose(tr1.Evaluate(t), tr2.Evaluate(t)), scratch);
    if (!std::isnan(c)) clearance = std::min(clearance, c);
  }
  return clearance;
}

// "trajectory segment k of n (formation path segment j, t = ... s): <rule>; <why>".
std::string Describe(const FlightPlan& plan, const DenseCheck& check, const std::string& why) {
  std::ostringstream out;
  out << "trajectory segment " << check.first_segment << " of " << check.failing.size()
      << " (formation path segment " << plan.failed_path_segment << ", t = " << check.first_time_s
      << " s): " << ToString(check.first_rule) << "; " << why;
  return out.str();
}

// Splits the failing segments of `check` (last first, so that indices stay valid). Returns the
// number split; *too_short tells whether a failing segment was too short to split.
int SplitFailing(const DenseCheck& check, const FlightPlanOptions& options, Knots* knots,
                 bool* too_short) {
  int split = 0;
  *too_short = false;
  for (int k = static_cast<int>(check.failing.size()) - 1; k >= 0; --k) {
    if (!check.failing[k]) continue;
    if (ChordLength(knots->states[k], knots->states[k + 1]) < options.min_segment_length_m) {
      *too_short = true;
      continue;
    }
    if (static_cast<int>(knots->states.size()) >= options.max_waypoints) break;
    Split(knots, k);
    ++split;
  }
  return split;
}

}  // namespace

void ValidateFlightPlanOptions(const FlightPlanOptions& options) {
  const Validation v("FlightPlanOptions::");
  using O = FlightPlanOptions;
  v.InRange(options.sample_spacing_m, O::kMinSampleSpacing_m, O::kMaxLength_m, "sample_spacing_m");
  v.IntInRange(options.max_refinements, 0, O::kMaxRefinements, "max_refinements");
  v.IntInRange(options.max_waypoints, 2, O::kMaxWaypoints, "max_waypoints");
  v.InRange(options.min_segment_length_m, O::kMinSampleSpacing_m, O::kMaxLength_m,
            "min_segment_length_m");
  v.Require(options.max_duration_ratio > 1 && options.max_duration_ratio <= O::kMaxDurationRatio,
            "max_duration_ratio", "in (1, " + FormatValue(O::kMaxDurationRatio) + "]",
            options.max_duration_ratio);
}

TrajectoryLimits LimitsFromScenario(const Scenario& scenario) {
  TrajectoryLimits limits;
  limits.v_max_mps = scenario.flight.v_max_mps;
  limits.a_max_mps2 = scenario.flight.a_max_mps2;
  return limits;
}

FlightPlan PlanFlight(const Scene& scene, const std::vector<FormationState>& formation_path,
                      const TrajectoryLimits& limits, const FlightPlanOptions& options,
                      const CancelToken* cancel) {
  ValidateInputs(formation_path, limits, options);
  Knots knots = KnotsOf(formation_path);
  FlightPlan plan;
  CollisionScratch scratch(scene);
  if (RejectInvalidWaypoint(scene, formation_path, knots, &scratch, &plan)) return plan;
  BalanceDurations(limits, options, &knots);
  for (int round = 0;; ++round) {
    ThrowIfCancelled(cancel, "flight planning");
    plan.refinements = round;
    plan.waypoints = knots.states;
    plan.trajectories = PlanSynchronized(DecomposePath(knots.states), limits);
    plan.duration_ratio = DurationRatio(plan.trajectories.durations_s);
    const DenseCheck check = CheckFlown(scene, plan.trajectories, limits, options, &scratch);
    plan.check_step_s = check.dt_s;
    plan.samples_checked = check.steps + 1;
    plan.samples_checked_total += plan.samples_checked;
    if (check.first_segment < 0) {
      if (options.compute_clearance) {
        plan.min_clearance_m = MinClearance(scene, plan.trajectories, check, &scratch);
      }
      plan.valid = true;
      plan.problem.clear();
      plan.failed_segment = plan.failed_path_segment = -1;
      plan.failed_rule = StateRule::kValid;
      plan.failed_time_s = 0;
      return plan;
    }
    plan.valid = false;
    plan.failed_segment = check.first_segment;
    plan.failed_path_segment = knots.path_segment[check.first_segment];
    plan.failed_time_s = check.first_time_s;
    plan.failed_rule = check.first_rule;
    if (round >= options.max_refinements) {
      plan.problem = Describe(plan, check,
                              "not repaired after " + std::to_string(round) + " refinements (" +
                                  std::to_string(knots.states.size()) + " waypoints)");
      return plan;
    }
    bool too_short = false;
    if (SplitFailing(check, options, &knots, &too_short) == 0) {
      plan.problem = Describe(
          plan, check,
          too_short
              ? "the failing segment is already shorter than min_segment_length_m (" +
                    std::to_string(options.min_segment_length_m) + " m)"
              : "the waypoint budget (" + std::to_string(options.max_waypoints) + ") is used up");
      return plan;
    }
    BalanceDurations(limits, options, &knots);
  }
}

}  // namespace tetherplan
