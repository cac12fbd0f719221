#pragma once
// Caller arrays of points as the core's Eigen vectors.

#include "capi/firewall.h"

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace tetherplan::capi {

/// The n points of the row-major xyz[n][3] array `name`; throws Error for NULL or non-finite.
inline std::vector<Eigen::Vector3d> Points(const double* xyz, std::size_t n, const char* name) {
  RequireNonNull(xyz, name);
  RequireFinite(xyz, 3 * n, name);
  std::vector<Eigen::Vector3d> points(n);
  for (std::size_t i = 0; i < n; ++i) {
    points[i] = Eigen::Vector3d(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  }
  return points;
}

}  // namespace tetherplan::capi
