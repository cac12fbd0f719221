#include "core/world/triangle_bvh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace tetherplan {

TriangleBvh::TriangleBvh(const std::vector<TriangleMesh>& meshes) {
  std::size_t count = 0;
  for (const TriangleMesh& mesh : meshes) count += mesh.triangles.size();
  std::vector<Triangle> input;
  input.reserve(count);
  std::vector<Eigen::Vector3d> centroids;
  centroids.reserve(count);
  for (const TriangleMesh& mesh : meshes) {
    for (const Eigen::Vector3i& t : mesh.triangles) {
      Triangle triangle;
      triangle.a = mesh.vertices[t[0]];
      triangle.b = mesh.vertices[t[1]];
      triangle.c = mesh.vertices[t[2]];
      const Eigen::Vector3d normal = (triangle.b - triangle.a).cross(triangle.c - triangle.a);
      const double length = normal.norm();
      // A zero or overflowing normal prunes nothing (the plane test compares 0 > reach).
      triangle.normal = length > 0 && std::isfinite(length) ? Eigen::Vector3d(normal / length)
                                                            : Eigen::Vector3d::Zero();
      triangle.offset = triangle.normal.dot(triangle.a);
      input.push_back(triangle);
      centroids.push_back((triangle.a + triangle.b + triangle.c) / 3);
    }
  }
  if (input.empty()) return;
  std::vector<int> order(count);
  std::iota(order.begin(), order.end(), 0);
  // Halving splits leave leaves of at least kLeafSize / 2 triangles (or the only one): fewer
  // than 4T / kLeafSize nodes.
  nodes_.reserve(4 * count / kLeafSize + 1);
  triangles_.reserve(count);
  index_.reserve(count);
  // The leaves list the triangles in `order` as Build left it.
  Build(&order, 0, static_cast<int>(count), input, centroids);
  for (const int i : order) {
    triangles_.push_back(input[i]);
    index_.push_back(i);
  }
}

// Appends the subtree of the triangles input[order[begin, end)] in depth-first order: a leaf
// when few enough, else split at the median centroid along their widest spread. Recursion depth
// is O(log T): every split halves.
void TriangleBvh::Build(std::vector<int>* order, int begin, int end,
                        const std::vector<Triangle>& input,
                        const std::vector<Eigen::Vector3d>& centroids) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
  Eigen::Vector3d centroid_lo = lo, centroid_hi = hi;
  for (int k = begin; k < end; ++k) {
    const int i = (*order)[k];
    const Triangle& t = input[i];
    lo = lo.cwiseMin(t.a).cwiseMin(t.b).cwiseMin(t.c);
    hi = hi.cwiseMax(t.a).cwiseMax(t.b).cwiseMax(t.c);
    centroid_lo = centroid_lo.cwiseMin(centroids[i]);
    centroid_hi = centroid_hi.cwiseMax(centroids[i]);
  }
  // Rounding may leave this box a hair inside [lo, hi]: the searches' kSlackM covers it.
  nodes_[index].centre = 0.5 * (lo + hi);
  nodes_[index].half = 0.5 * (hi - lo);
  if (end - begin <= kLeafSize) {
    nodes_[index].first = begin;
    nodes_[index].count = end - begin;
    nodes_[index].next = index + 1;
    return;
  }
  int axis;
  (centroid_hi - centroid_lo).maxCoeff(&axis);
  const int middle = begin + (end - begin) / 2;
  std::nth_element(order->begin() + begin, order->begin() + middle, order->begin() + end,
                   [&](int i, int j) { return centroids[i][axis] < centroids[j][axis]; });
  Build(order, begin, middle, input, centroids);
  Build(order, middle, end, input, centroids);
  nodes_[index].first = 0;
  nodes_[index].count = 0;
  nodes_[index].next = static_cast<int>(nodes_.size());
}

std::vector<int> TriangleBvh::Candidates(const HeadingBox& box) const {
  std::vector<int> out;
  AnyIndex(box, [&](int k) {
    out.push_back(index_[k]);
    return false;
  });
  return out;
}

}  // namespace tetherplan
