#pragma once
// The obstacle triangles in a flat, cache-friendly bounding-box tree, searched with the V body's
// box: the candidate search of Scene::Check's `checker: sat`, in place of FCL's OBB traversal.

#include "core/geometry/triangle_mesh.h"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace tetherplan {

/// A box turned about the world z axis (the V body's bounding box, whose frame is the
/// formation's heading): centre (world, m), unit heading (cos ψ, sin ψ) and half extents (m)
/// along the heading, across it and along z.
struct HeadingBox {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double cos_yaw = 1, sin_yaw = 0;
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

/// Every triangle of some meshes (world frame, vertex indices into one copy of the vertices), in
/// the leaves of an axis-aligned bounding-box tree laid out flat in depth-first order (a node's
/// left child follows it, and it names the node after its subtree), so that a search walks one
/// array forward with no stack. Built at scene load in O(T log T) (median splits along the widest
/// spread of the centroids); a search visits only nodes whose box overlaps the query box, so its
/// cost depends on the triangles near the body, and it is bounded (each node is visited at most
/// once). Immutable after construction: searches are thread-safe.
class TriangleBvh {
 public:
  /// Triangles per leaf, at most.
  static constexpr int kLeafSize = 4;
  /// How far (m) a box test errs towards overlap: boxes apart by less than this still overlap,
  /// which covers rounding in the tests (~1e-12 m at the 1e4 m coordinate cap) with room to spare.
  static constexpr double kSlackM = 1e-6;

  /// Triangles of `meshes` in order: triangle i of the concatenation is index i. Accepts none.
  explicit TriangleBvh(const std::vector<TriangleMesh>& meshes);

  std::size_t triangle_count() const { return triangles_.size(); }

  /// Calls `visit(a, b, c)` (world frame corners) for triangles of the tree, in tree order,
  /// until one call returns true; returns whether one did. `visit` returns bool. It visits at
  /// least every triangle whose axis-aligned bounding box overlaps `box` and whose plane passes
  /// through `box` (closed sets, within kSlackM): so every triangle that shares a point with
  /// `box`, and (a prefilter for big flat walls) no triangle whose plane misses it.
  template <typename Visit>
  bool AnyOf(const HeadingBox& box, Visit&& visit) const;

  /// The indices (as in the constructor) of the triangles AnyOf visits for `box`, in its order.
  std::vector<int> Candidates(const HeadingBox& box) const;

 private:
  struct Node {
    Eigen::Vector3d centre, half;  // its box: centre ± half, enclosing its triangles
    std::int32_t next;             // the node after this one's subtree
    std::int32_t first, count;     // its triangles (a leaf, count > 0); count 0 for inner nodes
  };
  using Triangle = std::array<std::int32_t, 3>;  // indices into vertices_
  // The query, prepared once per search.
  struct Query {
    Eigen::Vector3d centre, world_half, half;  // world_half: the box's axis-aligned half extents
    double c, s, abs_c, abs_s;
  };
  static Query Prepare(const HeadingBox& box);
  // Whether node box (centre m, half e) and the query are apart along one of the five axes that
  // separate two boxes sharing their z axis: world x, y, z and the query's heading and across.
  static bool Apart(const Query& q, const Node& node);
  // Whether the triangle (a, b, c) and the query box are apart along the triangle's normal, by
  // more than kSlackM: the box beyond its plane. A separating axis, so valid for whatever normal
  // rounding gives (a sliver's is noisy): it compares the projections of all three corners.
  static bool PlaneMisses(const Query& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c);

  // Calls visit(a, b, c, k) for each triangle AnyOf visits, k its leaf-order index, until one
  // call returns true; returns whether one did.
  template <typename Visit>
  bool AnyIndex(const HeadingBox& box, Visit&& visit) const;

  struct BuildScratch;
  void Build(BuildScratch* scratch, int begin, int end);

  std::vector<Node> nodes_;
  std::vector<Eigen::Vector3d> vertices_;  // of every mesh, in order
  std::vector<Triangle> triangles_;        // in leaf order
  std::vector<int> index_;                 // index_[k]: the input index of triangles_[k]
};

inline TriangleBvh::Query TriangleBvh::Prepare(const HeadingBox& box) {
  Query q;
  q.centre = box.centre;
  q.half = box.half.array() + kSlackM;
  q.c = box.cos_yaw;
  q.s = box.sin_yaw;
  q.abs_c = std::abs(q.c);
  q.abs_s = std::abs(q.s);
  q.world_half = Eigen::Vector3d(q.abs_c * q.half.x() + q.abs_s * q.half.y(),
                                 q.abs_s * q.half.x() + q.abs_c * q.half.y(), q.half.z());
  return q;
}

inline bool TriangleBvh::Apart(const Query& q, const Node& node) {
  const Eigen::Vector3d d = node.centre - q.centre;
  const Eigen::Vector3d& e = node.half;
  if (std::abs(d.z()) > e.z() + q.world_half.z()) return true;
  if (std::abs(d.x()) > e.x() + q.world_half.x()) return true;
  if (std::abs(d.y()) > e.y() + q.world_half.y()) return true;
  const double along = q.c * d.x() + q.s * d.y(), across = q.c * d.y() - q.s * d.x();
  if (std::abs(along) > q.half.x() + q.abs_c * e.x() + q.abs_s * e.y()) return true;
  return std::abs(across) > q.half.y() + q.abs_s * e.x() + q.abs_c * e.y();
}

inline bool TriangleBvh::PlaneMisses(const Query& q, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double along = q.c * n.x() + q.s * n.y(), across = q.c * n.y() - q.s * n.x();
  const double reach =
      q.half.x() * std::abs(along) + q.half.y() * std::abs(across) + q.half.z() * std::abs(n.z());
  // The corners relative to the box's centre, whose projection is [−reach, reach].
  const double pa = n.dot(a - q.centre), pb = n.dot(b - q.centre), pc = n.dot(c - q.centre);
  return std::min(pa, std::min(pb, pc)) > reach || std::max(pa, std::max(pb, pc)) < -reach;
}

template <typename Visit>
bool TriangleBvh::AnyIndex(const HeadingBox& box, Visit&& visit) const {
  const Query q = Prepare(box);
  const int count = static_cast<int>(nodes_.size());
  for (int i = 0; i < count;) {
    const Node& node = nodes_[i];
    if (Apart(q, node)) {
      i = node.next;
      continue;
    }
    for (int k = node.first; k < node.first + node.count; ++k) {
      const Triangle& t = triangles_[k];
      const Eigen::Vector3d &a = vertices_[t[0]], &b = vertices_[t[1]], &c = vertices_[t[2]];
      if (!PlaneMisses(q, a, b, c) && visit(a, b, c, k)) return true;
    }
    ++i;  // an inner node's left child, or a leaf's successor (its `next`)
  }
  return false;
}

template <typename Visit>
bool TriangleBvh::AnyOf(const HeadingBox& box, Visit&& visit) const {
  return AnyIndex(box, [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c, int /*k*/) { return visit(a, b, c); });
}

}  // namespace tetherplan
