#include "core/geometry/point_in_mesh.h"

#include <algorithm>
#include <cmath>

namespace tetherplan {
namespace {

// Sign of the orientation of (a, b, p) in XY, with p perturbed to (px + ε, py + ε²) so that it
// is never zero. The edge is evaluated in a canonical vertex order, so the two triangles that
// share it see exactly opposite signs.
int PerturbedOrientation(Eigen::Vector2d a, Eigen::Vector2d b, const Eigen::Vector2d& p) {
  int flip = 1;
  if (b.x() < a.x() || (b.x() == a.x() && b.y() < a.y())) {
    std::swap(a, b);
    flip = -1;
  }
  const double det = (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
  if (det != 0) return flip * (det > 0 ? 1 : -1);
  if (b.y() != a.y()) return flip * (b.y() > a.y() ? -1 : 1);  // the ε term: −(by − ay)
  return flip * (b.x() > a.x() ? 1 : -1);                      // the ε² term: bx − ax
}

}  // namespace

PointInMesh::PointInMesh(const TriangleMesh& mesh) {
  box_min_ = Eigen::Vector3d::Constant(INFINITY);
  box_max_ = Eigen::Vector3d::Constant(-INFINITY);
  triangles_.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    triangles_.push_back({mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]});
  }
  for (const Eigen::Vector3d& v : mesh.vertices) {
    box_min_ = box_min_.cwiseMin(v);
    box_max_ = box_max_.cwiseMax(v);
  }
  const Eigen::Vector2d extent = (box_max_ - box_min_).head<2>().cwiseMax(1e-9);
  // About two triangles per cell on average, at most 512 cells a side.
  const double cell =
      std::max(std::sqrt(extent.prod() * 2 / std::max<size_t>(1, triangles_.size())),
               extent.maxCoeff() / 512);
  origin_ = box_min_.head<2>();
  inverse_cell_ = 1 / cell;
  cells_x_ = std::max(1, static_cast<int>(std::ceil(extent.x() * inverse_cell_)));
  cells_y_ = std::max(1, static_cast<int>(std::ceil(extent.y() * inverse_cell_)));

  auto cell_range = [&](const Triangle& t, int* x0, int* x1, int* y0, int* y1) {
    const double min_x = std::min({t.a.x(), t.b.x(), t.c.x()});
    const double max_x = std::max({t.a.x(), t.b.x(), t.c.x()});
    const double min_y = std::min({t.a.y(), t.b.y(), t.c.y()});
    const double max_y = std::max({t.a.y(), t.b.y(), t.c.y()});
    *x0 = std::clamp(static_cast<int>((min_x - origin_.x()) * inverse_cell_), 0, cells_x_ - 1);
    *x1 = std::clamp(static_cast<int>((max_x - origin_.x()) * inverse_cell_), 0, cells_x_ - 1);
    *y0 = std::clamp(static_cast<int>((min_y - origin_.y()) * inverse_cell_), 0, cells_y_ - 1);
    *y1 = std::clamp(static_cast<int>((max_y - origin_.y()) * inverse_cell_), 0, cells_y_ - 1);
  };
  std::vector<int> counts(static_cast<size_t>(cells_x_) * cells_y_ + 1, 0);
  for (const Triangle& t : triangles_) {
    int x0, x1, y0, y1;
    cell_range(t, &x0, &x1, &y0, &y1);
    for (int iy = y0; iy <= y1; ++iy)
      for (int ix = x0; ix <= x1; ++ix) ++counts[CellIndex(ix, iy) + 1];
  }
  for (size_t i = 1; i < counts.size(); ++i) counts[i] += counts[i - 1];
  cell_start_ = counts;
  cell_triangles_.resize(counts.back());
  for (size_t index = 0; index < triangles_.size(); ++index) {
    int x0, x1, y0, y1;
    cell_range(triangles_[index], &x0, &x1, &y0, &y1);
    for (int iy = y0; iy <= y1; ++iy)
      for (int ix = x0; ix <= x1; ++ix) cell_triangles_[counts[CellIndex(ix, iy)]++] = index;
  }
}

bool PointInMesh::Contains(const Eigen::Vector3d& p) const {
  if ((p.array() <= box_min_.array()).any() || (p.array() >= box_max_.array()).any()) {
    return false;
  }
  const int ix =
      std::clamp(static_cast<int>((p.x() - origin_.x()) * inverse_cell_), 0, cells_x_ - 1);
  const int iy =
      std::clamp(static_cast<int>((p.y() - origin_.y()) * inverse_cell_), 0, cells_y_ - 1);
  const int cell = CellIndex(ix, iy);
  const Eigen::Vector2d q = p.head<2>();
  bool inside = false;
  for (int k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
    const Triangle& t = triangles_[cell_triangles_[k]];
    const int s0 = PerturbedOrientation(t.a.head<2>(), t.b.head<2>(), q);
    const int s1 = PerturbedOrientation(t.b.head<2>(), t.c.head<2>(), q);
    const int s2 = PerturbedOrientation(t.c.head<2>(), t.a.head<2>(), q);
    if (s0 != s1 || s1 != s2) continue;  // the vertical line misses the triangle
    // Height of the triangle's plane above q; only crossings above p count.
    const Eigen::Vector3d n = (t.b - t.a).cross(t.c - t.a);
    if (n.z() == 0) continue;  // vertical triangle: measure zero under the perturbation
    const double z = t.a.z() - (n.x() * (q.x() - t.a.x()) + n.y() * (q.y() - t.a.y())) / n.z();
    if (z > p.z()) inside = !inside;
  }
  return inside;
}

}  // namespace tetherplan
