#pragma once
// A straight motion between two formation states: interpolation, and how finely to sample it so
// that neither UAV nor the rope moves more than a resolution between samples.

#include "core/geometry/formation.h"

#include <Eigen/Core>

#include <cmath>

namespace tetherplan {

/// Shorter-arc difference b − a of two angles (rad), in [−π, π].
inline double AngleDiff(double a, double b) { return WrapAngle(b - a); }

/// |AngleDiff(a, b)|, without std::remainder when both angles lie in [−π, π] (the hot path of
/// the planner's metric, whose states always do).
inline double AngleDistance(double a, double b) {
  const double d = std::abs(b - a);
  if (d <= M_PI) return d;
  if (d <= 2 * M_PI) return 2 * M_PI - d;
  return std::abs(WrapAngle(b - a));
}

/// The rope's lowest point (u along the heading, w up; m) in the formation plane of a state with
/// distance `d` and elevation `theta` centred at the origin, for a rope of `rope_length` (m). When
/// the rope cannot hang (taut, or d not finite) it returns the lower mount.
Eigen::Vector2d LowestPointInPlane(double d, double theta, double rope_length);

/// A bound (m per unit of the interpolation parameter) on how fast any rope point, at a fixed
/// arc length, moves relative to the formation centre in the formation plane, for a rope of
/// `rope_length_m` at distance d and elevation theta while they change at d_rate (m) and
/// theta_rate (rad) per unit: half the integral of |dφ/dt| over the rope (φ the tangent angle),
/// in closed form (docs/motion_continuity.md). NaN when the rope cannot hang (taut, d ≤ 0) or
/// hangs vertically (d·cos θ ≤ 1e-9·L).
double RopeShapeRate(double d, double theta, double d_rate, double theta_rate,
                     double rope_length_m);

/// Number of straight-line (in state space) segments needed between a and b so that no UAV or
/// rope point (at a fixed arc length) travels more than `resolution_m` per segment
/// (docs/motion_continuity.md). Throws std::invalid_argument unless resolution_m is finite and
/// > 0.
int SegmentCount(const FormationState& a, const FormationState& b, double rope_length_m,
                 double resolution_m);

/// Interpolates states: centre, d and theta linearly, yaw along the shorter arc.
FormationState Interpolate(const FormationState& a, const FormationState& b, double t);

}  // namespace tetherplan
