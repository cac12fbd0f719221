#pragma once
// Exact inside test for a closed triangle mesh: the parity of crossings of an upward ray.

#include "core/geometry/triangle_mesh.h"

#include <Eigen/Core>

#include <vector>

namespace tetherplan {

/// Answers "is this point inside the closed mesh?" in O(triangles in one grid column).
/// Ties (the ray through an edge or a vertex) are broken by a symbolic perturbation of the query
/// point, applied identically to the two triangles sharing an edge, so a closed mesh always
/// gives a consistent parity. Immutable after construction; thread-safe.
class PointInMesh {
 public:
  /// Precondition: IsClosed(mesh). Builds a uniform XY grid of triangle lists.
  explicit PointInMesh(const TriangleMesh& mesh);

  /// True if `p_world` lies strictly inside (points on the surface may go either way).
  bool Contains(const Eigen::Vector3d& p_world) const;

 private:
  struct Triangle {
    Eigen::Vector3d a, b, c;
  };
  int CellIndex(int ix, int iy) const { return iy * cells_x_ + ix; }

  std::vector<Triangle> triangles_;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double inverse_cell_ = 1;
  int cells_x_ = 1, cells_y_ = 1;
  Eigen::Vector3d box_min_, box_max_;
  std::vector<int> cell_start_;  // CSR offsets into cell_triangles_
  std::vector<int> cell_triangles_;
};

}  // namespace tetherplan
