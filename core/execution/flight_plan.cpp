#include "core/execution/flight_plan.h"

#include "core/geometry/formation_segment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tetherplan {
namespace {

// Closer than this (m) counts as the same position.
constexpr double kCoincident_m = 1e-9;

[[noreturn]] void ThrowOption(const char* field, const char* requirement) {
  throw std::invalid_argument(std::string("FlightPlanOptions::") + field + " must be " +
                              requirement);
}

// The formation waypoints with, for each knot segment k (knot k to k+1), the input path segment
// it lies on.
struct Knots {
  std::vector<FormationState> states;
  std::vector<int> path_segment;
};

std::vector<std::vector<Eigen::Vector3d>> Decomposed(const std::vector<FormationState>& states) {
  std::vector<std::vector<Eigen::Vector3d>> sets(2);
  sets[0].reserve(states.size());
  sets[1].reserve(states.size());
  for (const FormationState& s : states) {
    const UavPositions p = Decompose(s);
    sets[0].push_back(p.p1_world);
    sets[1].push_back(p.p2_world);
  }
  return sets;
}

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
    const std::vector<double> d = AllocateDurations(Decomposed(knots->states), limits);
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

}  // namespace

void ValidateFlightPlanOptions(const FlightPlanOptions& options) {
  if (!(std::isfinite(options.sample_spacing_m) && options.sample_spacing_m > 0)) {
    ThrowOption("sample_spacing_m", "finite and > 0");
  }
  if (options.max_refinements < 0) ThrowOption("max_refinements", ">= 0");
  if (options.max_waypoints < 2) ThrowOption("max_waypoints", ">= 2");
  if (!(std::isfinite(options.min_segment_length_m) && options.min_segment_length_m > 0)) {
    ThrowOption("min_segment_length_m", "finite and > 0");
  }
  if (!(std::isfinite(options.max_duration_ratio) && options.max_duration_ratio > 1)) {
    ThrowOption("max_duration_ratio", "finite and > 1");
  }
}

TrajectoryLimits LimitsFromScenario(const Scenario& scenario) {
  TrajectoryLimits limits;
  limits.v_max_mps = scenario.flight.v_max_mps;
  limits.a_max_mps2 = scenario.flight.a_max_mps2;
  return limits;
}

FlightPlan PlanFlight(const Scene& scene, const std::vector<FormationState>& formation_path,
                      const TrajectoryLimits& limits, const FlightPlanOptions& options) {
  ValidateFlightPlanOptions(options);
  if (!(std::isfinite(limits.v_max_mps) && limits.v_max_mps > 0 &&
        std::isfinite(limits.a_max_mps2) && limits.a_max_mps2 > 0)) {
    throw std::invalid_argument("PlanFlight: limits must be finite and > 0");
  }
  if (formation_path.size() < 2) {
    throw std::invalid_argument("PlanFlight: the formation path needs at least 2 waypoints, got " +
                                std::to_string(formation_path.size()));
  }
  const double rope_length = scene.scenario().rope_length_m;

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
      if (same && i + 1 < formation_path.size()) continue;
      if (same && knots.states.size() >= 2) {  // a duplicate goal: keep the earlier copy
        continue;
      }
      knots.path_segment.push_back(static_cast<int>(i) - 1);
    }
    knots.states.push_back(s);
  }

  FlightPlan plan;
  CollisionScratch scratch(scene);
  // A waypoint that is itself invalid cannot be repaired by refinement.
  for (size_t i = 0; i < formation_path.size(); ++i) {
    const StateRule rule = scene.Check(formation_path[i], &scratch);
    if (rule == StateRule::kValid) continue;
    plan.waypoints = knots.states;
    plan.failed_rule = rule;
    plan.failed_path_segment = static_cast<int>(std::min(i, formation_path.size() - 2));
    plan.problem = "formation waypoint " + std::to_string(i) + " is invalid: " + ToString(rule);
    return plan;
  }
  BalanceDurations(limits, options, &knots);
  for (int round = 0;; ++round) {
    plan.refinements = round;
    plan.waypoints = knots.states;
    plan.trajectories = PlanSynchronized(Decomposed(knots.states), limits);
    plan.duration_ratio = DurationRatio(plan.trajectories.durations_s);
    const PiecewisePolynomial& tr1 = plan.trajectories.uav[0];
    const PiecewisePolynomial& tr2 = plan.trajectories.uav[1];

    // Dense check on one time grid; both trajectories respect v_max.
    const double duration = tr1.duration_s();
    const int steps = std::max(
        1, static_cast<int>(std::ceil(duration * limits.v_max_mps / options.sample_spacing_m)));
    const double dt = duration / steps;
    plan.check_step_s = dt;
    const int segments = tr1.segment_count();
    std::vector<char> failing(segments, 0);
    int first_segment = -1;
    double first_time = 0;
    StateRule first_rule = StateRule::kValid;
    plan.samples_checked = 0;
    for (int i = 0; i <= steps; ++i) {
      const double t = i == steps ? duration : i * dt;
      const Eigen::Vector3d p1 = tr1.Evaluate(t);
      const Eigen::Vector3d p2 = tr2.Evaluate(t);
      const double distance = (p1 - p2).norm();
      StateRule rule;
      if (!p1.allFinite() || !p2.allFinite()) {
        rule = StateRule::kNonFinite;
      } else if (distance >= rope_length) {
        rule = StateRule::kTautRope;
      } else if (distance <= kCoincident_m) {
        rule = StateRule::kDistanceBelowMin;
      } else {
        rule = scene.Check(Compose(p1, p2), &scratch);
      }
      ++plan.samples_checked;
      if (rule == StateRule::kValid) continue;
      const int k = tr1.SegmentAt(t);
      failing[k] = 1;
      if (first_segment < 0) {
        first_segment = k;
        first_time = t;
        first_rule = rule;
      }
    }
    plan.samples_checked_total += plan.samples_checked;
    if (first_segment < 0) {
      if (options.compute_clearance) {
        plan.min_clearance_m = std::numeric_limits<double>::infinity();
        for (int i = 0; i <= steps; ++i) {
          const double t = i == steps ? duration : i * dt;
          const double c = scene.Clearance(Compose(tr1.Evaluate(t), tr2.Evaluate(t)), &scratch);
          if (!std::isnan(c)) plan.min_clearance_m = std::min(plan.min_clearance_m, c);
        }
      }
      plan.valid = true;
      plan.problem.clear();
      plan.failed_segment = plan.failed_path_segment = -1;
      plan.failed_rule = StateRule::kValid;
      plan.failed_time_s = 0;
      return plan;
    }

    plan.valid = false;
    plan.failed_segment = first_segment;
    plan.failed_path_segment = knots.path_segment[first_segment];
    plan.failed_time_s = first_time;
    plan.failed_rule = first_rule;
    const auto describe = [&](const std::string& why) {
      std::ostringstream out;
      out << "trajectory segment " << first_segment << " of " << segments
          << " (formation path segment " << plan.failed_path_segment << ", t = " << first_time
          << " s): " << ToString(first_rule) << "; " << why;
      return out.str();
    };
    if (round >= options.max_refinements) {
      plan.problem = describe("not repaired after " + std::to_string(round) + " refinements (" +
                              std::to_string(knots.states.size()) + " waypoints)");
      return plan;
    }
    // Split failing segments, last first so that indices stay valid.
    int split = 0;
    bool too_short = false;
    for (int k = segments - 1; k >= 0; --k) {
      if (!failing[k]) continue;
      if (ChordLength(knots.states[k], knots.states[k + 1]) < options.min_segment_length_m) {
        too_short = true;
        continue;
      }
      if (static_cast<int>(knots.states.size()) >= options.max_waypoints) break;
      Split(&knots, k);
      ++split;
    }
    if (split == 0) {
      plan.problem = describe(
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
