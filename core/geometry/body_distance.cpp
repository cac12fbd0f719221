#include "core/geometry/body_distance.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace tetherplan {
namespace {

// Distance from q to the convex counter-clockwise polygon (0 inside).
double DistanceToPolygon(const Eigen::Vector2d* polygon, int count, const Eigen::Vector2d& q) {
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d& a = polygon[k];
    const Eigen::Vector2d& b = polygon[(k + 1) % count];
    const Eigen::Vector2d edge = b - a;
    const Eigen::Vector2d aq = q - a;
    if (edge.x() * aq.y() - edge.y() * aq.x() < 0) inside = false;  // right of a CCW edge
    const double length2 = edge.squaredNorm();
    const double t = length2 > 0 ? std::clamp(aq.dot(edge) / length2, 0.0, 1.0) : 0.0;
    best = std::min(best, (aq - t * edge).squaredNorm());
  }
  return inside ? 0.0 : std::sqrt(best);
}

}  // namespace

double MaxDistanceOutsideBody(const BodyBuilder& body, const FormationState& state,
                              const Eigen::Vector3d* points_world, int count) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (!state.allFinite()) return kNaN;
  std::array<Eigen::Vector2d, kMaxDirections> profile;  // stack scratch: no allocation
  if (body.Profile(state, profile.data()) != CatenaryError::kOk) return kNaN;
  const int k_count = body.params().directions;
  const Eigen::Vector3d centre = state.head<3>();
  const Eigen::Vector3d e_u(std::cos(state[kYaw]), std::sin(state[kYaw]), 0);
  const Eigen::Vector3d e_across(-e_u.y(), e_u.x(), 0);
  double worst = 0;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d q = points_world[i] - centre;
    if (!q.allFinite()) return kNaN;
    const double in_plane =
        DistanceToPolygon(profile.data(), k_count, Eigen::Vector2d(q.dot(e_u), q.z()));
    const double across = std::max(0.0, std::abs(q.dot(e_across)) - body.half_thickness_m());
    worst = std::max(worst, std::hypot(in_plane, across));
  }
  return worst;
}

double DistanceOutsideBody(const BodyBuilder& body, const FormationState& state,
                           const Eigen::Vector3d& p_world) {
  return MaxDistanceOutsideBody(body, state, &p_world, 1);
}

}  // namespace tetherplan
