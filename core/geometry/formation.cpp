#include "core/geometry/formation.h"

#include <cmath>
#include <stdexcept>

namespace tetherplan {

UavPositions Decompose(const FormationState& state) {
  const Eigen::Vector3d centre = state.head<3>();
  const double half = 0.5 * state[kDistance];
  const double cos_theta = std::cos(state[kTheta]);
  const Eigen::Vector3d h(half * cos_theta * std::cos(state[kYaw]),
                          half * cos_theta * std::sin(state[kYaw]), half * std::sin(state[kTheta]));
  return {centre + h, centre - h};
}

std::vector<std::vector<Eigen::Vector3d>> DecomposePath(const std::vector<FormationState>& states) {
  std::vector<std::vector<Eigen::Vector3d>> uavs(2);
  uavs[0].reserve(states.size());
  uavs[1].reserve(states.size());
  for (const FormationState& s : states) {
    const UavPositions p = Decompose(s);
    uavs[0].push_back(p.p1_world);
    uavs[1].push_back(p.p2_world);
  }
  return uavs;
}

FormationState Compose(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world) {
  if (!p1_world.allFinite() || !p2_world.allFinite()) {
    throw std::invalid_argument("formation: UAV positions must be finite");
  }
  const Eigen::Vector3d delta = p1_world - p2_world;
  const double horizontal = std::hypot(delta.x(), delta.y());
  const double distance = std::hypot(horizontal, delta.z());
  if (!(distance > 0)) throw std::invalid_argument("formation: the two UAV positions coincide");
  FormationState state;
  state.head<3>() = 0.5 * (p1_world + p2_world);
  state[kYaw] = std::atan2(delta.y(), delta.x());
  if (state[kYaw] == -M_PI) state[kYaw] = M_PI;
  state[kDistance] = distance;
  state[kTheta] = std::atan2(delta.z(), horizontal);
  return state;
}

double WrapAngle(double angle_rad) {
  double wrapped = std::remainder(angle_rad, 2 * M_PI);  // [−π, π]
  if (wrapped <= -M_PI) wrapped += 2 * M_PI;
  return wrapped;
}

const char* ToString(LimitViolation violation) {
  switch (violation) {
    case LimitViolation::kNone:
      return "within limits";
    case LimitViolation::kNonFinite:
      return "a state component is not finite";
    case LimitViolation::kDistanceBelowMin:
      return "distance d below its minimum";
    case LimitViolation::kDistanceAboveMax:
      return "distance d above its maximum";
    case LimitViolation::kThetaBelowMin:
      return "elevation theta below its minimum";
    case LimitViolation::kThetaAboveMax:
      return "elevation theta above its maximum";
  }
  return "unknown limit violation";
}

LimitViolation CheckLimits(const FormationLimits& limits, const FormationState& state) {
  if (!state.allFinite()) return LimitViolation::kNonFinite;
  if (state[kDistance] < limits.distance_min_m) return LimitViolation::kDistanceBelowMin;
  if (state[kDistance] > limits.distance_max_m) return LimitViolation::kDistanceAboveMax;
  if (state[kTheta] < limits.theta_min_rad) return LimitViolation::kThetaBelowMin;
  if (state[kTheta] > limits.theta_max_rad) return LimitViolation::kThetaAboveMax;
  return LimitViolation::kNone;
}

void ValidateLimits(const FormationLimits& limits, double rope_length_m, const Validation& v) {
  v.Positive(rope_length_m, "rope_length_m");
  v.Positive(limits.distance_min_m, "distance_min_m");
  v.Require(std::isfinite(limits.distance_max_m) && limits.distance_max_m >= limits.distance_min_m,
            "distance_max_m",
            "finite and >= the minimum " + FormatValue(limits.distance_min_m) + " m",
            limits.distance_max_m);
  v.Require(limits.distance_max_m < rope_length_m, "distance_max_m",
            "below rope_length = " + FormatValue(rope_length_m) + " m", limits.distance_max_m);
  const double half_pi = M_PI / 2;
  v.Require(limits.theta_min_rad > -half_pi && limits.theta_min_rad < half_pi, "theta_min_rad",
            "within (-pi/2, pi/2) rad", limits.theta_min_rad);
  v.Require(limits.theta_max_rad > -half_pi && limits.theta_max_rad < half_pi, "theta_max_rad",
            "within (-pi/2, pi/2) rad", limits.theta_max_rad);
  v.Require(limits.theta_min_rad <= limits.theta_max_rad, "theta_max_rad",
            ">= the minimum " + FormatValue(limits.theta_min_rad) + " rad", limits.theta_max_rad);
}

}  // namespace tetherplan
