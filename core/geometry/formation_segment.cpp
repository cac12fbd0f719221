#include "core/geometry/formation_segment.h"

#include "core/geometry/catenary.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tetherplan {
namespace {

/// Upper bound on SegmentCount, so that absurd inputs cannot stall a check.
constexpr double kMaxSegments = 1e6;

}  // namespace

Eigen::Vector2d LowestPointInPlane(double d, double theta, double rope_length) {
  const double dh = d * std::cos(theta), dz = d * std::sin(theta);
  Catenary curve;
  if (Catenary::Solve(Eigen::Vector3d(0.5 * dh, 0, 0.5 * dz),
                      Eigen::Vector3d(-0.5 * dh, 0, -0.5 * dz), rope_length,
                      &curve) != CatenaryError::kOk) {
    return dz < 0 ? Eigen::Vector2d(0.5 * dh, 0.5 * dz) : Eigen::Vector2d(-0.5 * dh, -0.5 * dz);
  }
  const Eigen::Vector3d p = curve.LowestPoint();
  return Eigen::Vector2d(p.x(), p.z());
}

// The bound, per unit of the interpolation parameter (all rates are constant along it):
//  * UAVs: p1,2 = c ± (d/2)·u(ψ, θ) with |u| = 1, so |dp| ≤ |dc| + |dd|/2 + (d/2)(cos θ|dψ| + |dθ|)
//    ≤ |Δc| + |Δd|/2 + (d̄/2)(|Δψ| + |Δθ|) with d̄ = max(d_a, d_b) (d is linear): rigorous.
//  * Rope: a rope point is c + Rz(ψ)·q with q in the formation plane and |q_horizontal| ≤ d/2,
//    so centre and yaw move it no more than the UAV terms above. The change of its in-plane shape
//    q(d, θ) is bounded by the chord's motion (the UAV terms) plus the motion of the rope's lowest
//    point relative to the centre — the rope's extreme interior point — summed over sub-steps of
//    the segment so that non-monotone sag changes count fully. This rope term is a heuristic
//    bound (the interior points move between the chord and the lowest point), not a proof.
int SegmentCount(const FormationState& a, const FormationState& b, double rope_length_m,
                 double resolution_m) {
  if (!(resolution_m > 0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument("SegmentCount: resolution must be finite and > 0, got " +
                                std::to_string(resolution_m));
  }
  if (!a.allFinite() || !b.allFinite()) return 1;
  const double dd = std::abs(b[kDistance] - a[kDistance]);
  const double dtheta = std::abs(b[kTheta] - a[kTheta]);
  const double half_d = 0.5 * std::max(std::abs(a[kDistance]), std::abs(b[kDistance]));
  double bound = (b.head<3>() - a.head<3>()).norm() + 0.5 * dd +
                 half_d * (std::abs(AngleDiff(a[kYaw], b[kYaw])) + dtheta);
  if (dd > 0 || dtheta > 0) {
    const int steps = static_cast<int>(std::clamp(std::ceil(dd / 0.02 + dtheta / 0.05), 1.0, 64.0));
    Eigen::Vector2d previous = LowestPointInPlane(a[kDistance], a[kTheta], rope_length_m);
    for (int k = 1; k <= steps; ++k) {
      const double t = double(k) / steps;
      const Eigen::Vector2d now =
          LowestPointInPlane(a[kDistance] + t * (b[kDistance] - a[kDistance]),
                             a[kTheta] + t * (b[kTheta] - a[kTheta]), rope_length_m);
      bound += (now - previous).norm();
      previous = now;
    }
  }
  if (!std::isfinite(bound)) return 1;
  return static_cast<int>(std::clamp(std::ceil(bound / resolution_m), 1.0, kMaxSegments));
}

FormationState Interpolate(const FormationState& a, const FormationState& b, double t) {
  FormationState s = a + t * (b - a);
  s[kYaw] = WrapAngle(a[kYaw] + t * AngleDiff(a[kYaw], b[kYaw]));
  return s;
}

}  // namespace tetherplan
