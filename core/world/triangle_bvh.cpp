#include "core/world/triangle_bvh.h"

#include <algorithm>
#include <limits>

namespace tetherplan {

// What building needs besides the tree: the input triangles, their centroids with their input
// indices (sorted in place by the splits: contiguous, so the splits scan memory in order), and
// each node's exact bounds (the nodes keep them as centre ± half, rounded).
struct TriangleBvh::BuildScratch {
  struct Item {
    Eigen::Vector3d centroid;
    int index;
  };
  std::vector<Triangle> input;
  std::vector<Item> items;
  std::vector<Eigen::Vector3d> lo, hi;  // per node
};

TriangleBvh::TriangleBvh(const std::vector<TriangleMesh>& meshes) {
  std::size_t count = 0, vertex_count = 0;
  for (const TriangleMesh& mesh : meshes) {
    count += mesh.triangles.size();
    vertex_count += mesh.vertices.size();
  }
  BuildScratch scratch;
  scratch.input.reserve(count);
  scratch.items.reserve(count);
  vertices_.reserve(vertex_count);
  for (const TriangleMesh& mesh : meshes) {
    const auto base = static_cast<std::int32_t>(vertices_.size());
    vertices_.insert(vertices_.end(), mesh.vertices.begin(), mesh.vertices.end());
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Triangle triangle = {base + t[0], base + t[1], base + t[2]};
      scratch.items.push_back(
          {(vertices_[triangle[0]] + vertices_[triangle[1]] + vertices_[triangle[2]]) / 3,
           static_cast<int>(scratch.input.size())});
      scratch.input.push_back(triangle);
    }
  }
  if (count == 0) return;
  // Halving splits leave leaves of at least kLeafSize / 2 triangles (or the only one): fewer
  // than 4T / kLeafSize nodes.
  nodes_.reserve(4 * count / kLeafSize + 1);
  scratch.lo.reserve(nodes_.capacity());
  scratch.hi.reserve(nodes_.capacity());
  Build(&scratch, 0, static_cast<int>(count));
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    // Rounding may leave this box a hair inside [lo, hi]: the searches' kSlackM covers it.
    nodes_[i].centre = 0.5 * (scratch.lo[i] + scratch.hi[i]);
    nodes_[i].half = 0.5 * (scratch.hi[i] - scratch.lo[i]);
  }
  // The leaves list the triangles in the order the splits left the items.
  triangles_.reserve(count);
  index_.reserve(count);
  for (const BuildScratch::Item& item : scratch.items) {
    triangles_.push_back(scratch.input[item.index]);
    index_.push_back(item.index);
  }
}

// Appends the subtree of the triangles of items [begin, end) in depth-first order: a leaf when
// few enough, else split at the median centroid along their widest spread; its bounds are its
// triangles' or its children's. Recursion depth is O(log T): every split halves.
void TriangleBvh::Build(BuildScratch* scratch, int begin, int end) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  scratch->lo.emplace_back();
  scratch->hi.emplace_back();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (end - begin <= kLeafSize) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
    for (int k = begin; k < end; ++k) {
      for (const std::int32_t v : scratch->input[scratch->items[k].index]) {
        lo = lo.cwiseMin(vertices_[v]);
        hi = hi.cwiseMax(vertices_[v]);
      }
    }
    scratch->lo[index] = lo;
    scratch->hi[index] = hi;
    nodes_[index].first = begin;
    nodes_[index].count = end - begin;
    nodes_[index].next = index + 1;
    return;
  }
  Eigen::Vector3d centroid_lo = Eigen::Vector3d::Constant(kInf), centroid_hi = -centroid_lo;
  for (int k = begin; k < end; ++k) {
    centroid_lo = centroid_lo.cwiseMin(scratch->items[k].centroid);
    centroid_hi = centroid_hi.cwiseMax(scratch->items[k].centroid);
  }
  int axis;
  (centroid_hi - centroid_lo).maxCoeff(&axis);
  const int middle = begin + (end - begin) / 2;
  std::nth_element(scratch->items.begin() + begin, scratch->items.begin() + middle,
                   scratch->items.begin() + end,
                   [axis](const BuildScratch::Item& i, const BuildScratch::Item& j) {
                     return i.centroid[axis] < j.centroid[axis];
                   });
  Build(scratch, begin, middle);
  const int right = static_cast<int>(nodes_.size());
  Build(scratch, middle, end);
  scratch->lo[index] = scratch->lo[index + 1].cwiseMin(scratch->lo[right]);
  scratch->hi[index] = scratch->hi[index + 1].cwiseMax(scratch->hi[right]);
  nodes_[index].first = 0;
  nodes_[index].count = 0;
  nodes_[index].next = static_cast<int>(nodes_.size());
}

std::vector<int> TriangleBvh::Candidates(const HeadingBox& box) const {
  std::vector<int> out;
  AnyIndex(box, [&](const Eigen::Vector3d&, const Eigen::Vector3d&, const Eigen::Vector3d&, int k) {
    out.push_back(index_[k]);
    return false;
  });
  return out;
}

}  // namespace tetherplan
