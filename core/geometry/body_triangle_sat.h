#pragma once
// An exact, loop-free intersection test of the V body with one triangle: the separating-axis
// theorem over the complete axis set of a prism with fixed face directions.

#include "core/geometry/body.h"

#include <Eigen/Core>

#include <array>

namespace tetherplan {

/// Decides whether a triangle touches the V body of one state. The body (BodyBuilder) is a
/// prism: a convex K-gon in the body frame's x–z plane (x along the heading, z up), whose K
/// support normals are fixed once the elevation θ is known, extruded over |y| ≤ half-thickness.
/// Two convex polytopes are disjoint exactly when their projections onto one of these axes are:
/// the body's face normals (the K/2 normal lines of the polygon, and y), the triangle's normal,
/// and the cross products of the triangle's 3 edges with the body's edge directions (the K/2
/// polygon edge lines, and y). That is 3K/2 + 5 axes, a fixed amount of arithmetic: no
/// iteration, so no input can make it loop. The body's projection onto all but 4 of them is
/// known in O(1) from the polygon's support values.
///
/// Touching counts as intersecting: the sets are closed, and a triangle is free only when its
/// projection onto some axis lies strictly beyond the body's. A zero axis (a zero-length or
/// collinear triangle edge, a zero-area triangle's normal, an edge parallel to a body edge)
/// projects both sets to {0} and so never separates them: the test needs no special case and
/// stays exact for a segment or a point triangle, whose remaining axes are still complete.
/// Non-finite input fails every comparison and so reads as intersecting: there is no
/// undecided answer, and no answer is "free" without a separating axis. Exact up to rounding
/// (a few ulp of the coordinates: ~1e-12 m at the 1e4 m coordinate cap).
///
/// Not thread-safe (SetBody writes); use one per thread. Allocates only at construction.
class BodyTriangleSat {
 public:
  /// Caches the body's unrotated support directions (BodyBuilder::SupportNormal at θ = 0).
  explicit BodyTriangleSat(const BodyBuilder& body);

  /// Takes the body of one state: `vertices_body` are BodyBuilder::Vertices (grown or not) of
  /// that state with centre and yaw set to 0 (so the body frame), `theta_rad` its elevation.
  /// Reads the body's vertex_count() vertices; never allocates.
  void SetBody(const Eigen::Vector3d* vertices_body, double theta_rad);

  /// Whether the body of the last SetBody and triangle (a, b, c) (body frame, m) share a point.
  bool Intersects(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  const Eigen::Vector3d& c) const;

 private:
  // The polygon's extent along direction (dx, dz) of the x–z plane: a scan of its K vertices.
  void PolygonExtent(double dx, double dz, double* lo, double* hi) const;

  int directions_;                                                // K
  std::array<Eigen::Vector2d, kMaxDirections / 2> base_normals_;  // lines j < K/2, θ = 0
  // The state's body: profile vertices (x, z) as separate arrays for a vectorisable scan, and
  // per normal line j its unit normal (x, z) and the polygon's extent [lo, hi] along it.
  std::array<double, kMaxDirections> vertex_x_, vertex_z_;
  std::array<double, kMaxDirections / 2> normal_x_, normal_z_, line_lo_, line_hi_;
  double half_thickness_ = 0;
};

}  // namespace tetherplan
