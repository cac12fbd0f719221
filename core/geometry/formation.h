#pragma once
// The formation state of the two-UAV system and its limits.

#include "core/util/validation.h"

#include <Eigen/Core>

#include <vector>

namespace tetherplan {

/// s = [x, y, z, yaw, d, theta]: the centre between the UAVs (m, world frame), the heading of
/// the line from UAV2 to UAV1 (rad, in (−π, π]), their distance (m) and the elevation angle of
/// that line (rad, positive when UAV1 is higher).
using FormationState = Eigen::Matrix<double, 6, 1>;

enum FormationIndex { kCentreX = 0, kCentreY, kCentreZ, kYaw, kDistance, kTheta };

/// The two UAV positions of a formation state (world frame, m).
struct UavPositions {
  Eigen::Vector3d p1_world;
  Eigen::Vector3d p2_world;
};

/// p1 = c + h, p2 = c − h with h = (d/2)(cos θ cos ψ, cos θ sin ψ, sin θ). Never throws.
UavPositions Decompose(const FormationState& state);

/// Each UAV's positions along a formation path: [0] UAV1 (p1), [1] UAV2 (p2) of Decompose(s)
/// for every s in `states`.
std::vector<std::vector<Eigen::Vector3d>> DecomposePath(const std::vector<FormationState>& states);

/// The inverse of Decompose: ψ = atan2(y1 − y2, x1 − x2), d = |p1 − p2|,
/// θ = asin((z1 − z2)/d) (evaluated as atan2 for full precision near ±π/2).
/// Throws std::invalid_argument if the positions are not finite or coincide.
FormationState Compose(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world);

/// Wraps an angle to (−π, π].
double WrapAngle(double angle_rad);

/// Bounds on the shape of the formation.
struct FormationLimits {
  double distance_min_m = 0.3;
  double distance_max_m = 1.0;
  double theta_min_rad = -1.0471975511965976;  // −60°
  double theta_max_rad = 1.0471975511965976;   // +60°
};

/// The first rule a state breaks.
enum class LimitViolation {
  kNone = 0,
  kNonFinite,
  kDistanceBelowMin,
  kDistanceAboveMax,
  kThetaBelowMin,
  kThetaAboveMax,
};

const char* ToString(LimitViolation violation);

/// Checks d and θ of `state` against `limits` (the centre and yaw are unconstrained here).
LimitViolation CheckLimits(const FormationLimits& limits, const FormationState& state);

/// Throws (std::invalid_argument unless `v` says otherwise) naming the field unless
/// 0 < d_min ≤ d_max < rope_length and −π/2 < θ_min ≤ θ_max < π/2, all finite. Fields are
/// named distance_min_m, distance_max_m, theta_min_rad, theta_max_rad and rope_length_m.
void ValidateLimits(const FormationLimits& limits, double rope_length_m,
                    const Validation& v = Validation("FormationLimits::"));

}  // namespace tetherplan
