#include "core/geometry/formation_segment.h"

#include "core/geometry/catenary.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tetherplan {
namespace {

/// Upper bound on SegmentCount, so that absurd inputs cannot stall a check.
constexpr double kMaxSegments = 1e6;

/// d/dA of sinh(A)/A, (A·cosh A − sinh A)/A², from its series below A = 0.5 (where the
/// difference cancels): the first omitted term is below 1e-11 of the sum.
double SinhcSlope(double A) {
  if (A < 0.5) {
    const double a2 = A * A;
    return A * (1.0 / 3 + a2 * (1.0 / 30 + a2 * (1.0 / 840 + a2 * (1.0 / 45360 + a2 / 3991680))));
  }
  return (A * std::cosh(A) - std::sinh(A)) / (A * A);
}

/// ∫ (αY + β)/(1 + Y²) dY from a to b, as differences that do not cancel for close a, b.
double RationalIntegral(double alpha, double beta, double a, double b) {
  return 0.5 * alpha * std::log1p((b - a) * (b + a) / (1 + a * a)) +
         beta * std::atan2(b - a, 1 + a * b);
}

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

double RopeShapeRate(double d, double theta, double d_rate, double theta_rate,
                     double rope_length_m) {
  const double L = rope_length_m;
  const double dh = d * std::cos(theta), dz = d * std::sin(theta);
  if (!(d > 0) || !(d < L) || !(dh > 1e-9 * L) || !std::isfinite(d_rate + theta_rate)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const double slack2 = (L - dz) * (L + dz);  // L² − dz²
  const double free = std::sqrt(slack2);
  const double rho = (free - dh) / dh;  // sinh(A)/A − 1
  if (!(rho > 0)) return std::numeric_limits<double>::quiet_NaN();
  const double A = SolveSinhcRatio(rho);
  const double g = 0.5 * std::log((L + dz) / (L - dz));  // atanh(dz/L)
  // Rates of the chord, then of g and A (docs/motion_continuity.md, section 3).
  const double dh_rate = d_rate * std::cos(theta) - d * std::sin(theta) * theta_rate;
  const double dz_rate = d_rate * std::sin(theta) + d * std::cos(theta) * theta_rate;
  const double g_rate = L * dz_rate / slack2;
  const double r_rate = -(1 + rho) * (dz * dz_rate / slack2 + dh_rate / dh);
  const double A_rate = r_rate / SinhcSlope(A);
  const double sinh_a = std::sinh(A), cosh_a = std::cosh(A);
  const double sinh_g = std::sinh(g), cosh_g = std::cosh(g);
  // Ṫ = αT + β along the rope, whose slope T runs linearly in arc length from T2 to T1.
  const double alpha = g_rate * (sinh_g / cosh_g) + A_rate * (cosh_a / sinh_a);
  const double beta = g_rate * cosh_a / cosh_g - A_rate * sinh_g / sinh_a;
  const double t2 = std::sinh(g - A), t1 = std::sinh(g + A);
  double integral;
  const double root = alpha != 0 ? -beta / alpha : t1;
  if (root > t2 && root < t1) {
    integral = std::abs(RationalIntegral(alpha, beta, t2, root)) +
               std::abs(RationalIntegral(alpha, beta, root, t1));
  } else {
    integral = std::abs(RationalIntegral(alpha, beta, t2, t1));
  }
  return L * integral / (4 * cosh_g * sinh_a);
}

// The bound (docs/motion_continuity.md derives it): per unit of the interpolation parameter,
// every UAV or rope point x = c + Rz(ψ)·(q_u, 0, q_w) moves at the rate
// |ẋ| ≤ |ċ| + |ψ̇|·|q_u| + |q̇| with |q_u| ≤ d/2, ċ and ψ̇ constant, d ≤ d̄ = max(d_a, d_b):
//  * UAVs: q̇ = ḋ/2·e + (d/2)·θ̇·e⊥, so |q̇| ≤ ½·sqrt(Δd² + d̄²·Δθ²);
//  * rope at a fixed arc length: |q̇| ≤ ½∫|φ̇| over the rope (φ the tangent angle), which
//    RopeShapeRate evaluates in closed form from the catenary's derivatives in d and θ.
// The sample count makes the rate times the segment length ≤ resolution, so every point's path
// between two samples is at most the resolution long. The rope rate is proven at each state and
// maximised over nodes of the motion at most 0.02 m of d and 0.05 rad of θ apart: that this
// maximum bounds the rate between nodes is the one step not proven (the document's section 5),
// checked by SegmentCount.NoPointTravelsMoreThanTheResolutionBetweenSamples.
int SegmentCount(const FormationState& a, const FormationState& b, double rope_length_m,
                 double resolution_m) {
  if (!(resolution_m > 0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument("SegmentCount: resolution must be finite and > 0, got " +
                                std::to_string(resolution_m));
  }
  if (!a.allFinite() || !b.allFinite()) return 1;
  const double dd = b[kDistance] - a[kDistance];
  const double dtheta = b[kTheta] - a[kTheta];
  const double max_d = std::max(std::abs(a[kDistance]), std::abs(b[kDistance]));
  const double rigid =
      (b.head<3>() - a.head<3>()).norm() + 0.5 * max_d * std::abs(AngleDiff(a[kYaw], b[kYaw]));
  double shape = 0.5 * std::sqrt(dd * dd + max_d * max_d * dtheta * dtheta);
  if (dd != 0 || dtheta != 0) {
    const int nodes = static_cast<int>(
        std::clamp(std::ceil(std::abs(dd) / 0.02 + std::abs(dtheta) / 0.05), 1.0, 64.0));
    for (int k = 0; k <= nodes; ++k) {
      const double t = double(k) / nodes;
      const double rate =
          RopeShapeRate(a[kDistance] + t * dd, a[kTheta] + t * dtheta, dd, dtheta, rope_length_m);
      if (rate > shape) shape = rate;  // NaN (no rope: taut or vertical) leaves the UAVs' bound
    }
  }
  // A relative pad for rounding in the shape rates (the rigid part is exact for a translation).
  const double bound = rigid + shape * (1 + 1e-9);
  if (!std::isfinite(bound)) return 1;
  return static_cast<int>(std::clamp(std::ceil(bound / resolution_m), 1.0, kMaxSegments));
}

FormationState Interpolate(const FormationState& a, const FormationState& b, double t) {
  FormationState s = a + t * (b - a);
  s[kYaw] = WrapAngle(a[kYaw] + t * AngleDiff(a[kYaw], b[kYaw]));
  return s;
}

}  // namespace tetherplan
