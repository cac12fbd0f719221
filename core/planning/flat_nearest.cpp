// Compiled with -fno-math-errno (CMakeLists.txt): std::sqrt then needs no errno branch, so the
// loop vectorises; the square root is IEEE-exact either way, so the distances are the same bits
// as FormationSpace::distance computes.

#include "core/planning/flat_nearest.h"

#include "core/geometry/formation_segment.h"

namespace tetherplan {

void ScanDistances(const FormationMetric& metric, const double* const columns[6], std::size_t n,
                   const FormationState& query, bool yaws_in_range, double* out) {
  const double* __restrict x = columns[kCentreX];
  const double* __restrict y = columns[kCentreY];
  const double* __restrict z = columns[kCentreZ];
  const double* __restrict yaw = columns[kYaw];
  const double* __restrict d = columns[kDistance];
  const double* __restrict theta = columns[kTheta];
  double* __restrict result = out;
  const double qx = query[kCentreX], qy = query[kCentreY], qz = query[kCentreZ];
  const double qyaw = query[kYaw], qd = query[kDistance], qtheta = query[kTheta];
  if (!yaws_in_range || !(std::abs(qyaw) <= M_PI)) {  // not all from OMPL's SO(2)
    for (std::size_t i = 0; i < n; ++i) {
      result[i] = metric.Distance(x[i] - qx, y[i] - qy, z[i] - qz, AngleDistance(qyaw, yaw[i]),
                                  d[i] - qd, theta[i] - qtheta);
    }
    return;
  }
  // Both yaws in [−π, π]: their difference δ is at most 2π, where AngleDistance's
  // δ <= π ? δ : 2π − δ equals the branch-free min(δ, 2π − δ).
  for (std::size_t i = 0; i < n; ++i) {
    const double turn = std::abs(yaw[i] - qyaw);
    const double other = 2 * M_PI - turn;
    result[i] = metric.Distance(x[i] - qx, y[i] - qy, z[i] - qz, other < turn ? other : turn,
                                d[i] - qd, theta[i] - qtheta);
  }
}

}  // namespace tetherplan
