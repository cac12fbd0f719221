#include "core/geometry/coplanar_merge.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace tetherplan {
namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

// The triangle across each half-edge 3t + j (from corner j to corner j + 1 of triangle t), or -1
// when that edge is not shared by exactly two triangles running it in opposite directions (an
// open or non-manifold edge, across which nothing merges). Edges bucketed by their lower vertex,
// as in IsClosed: each bucket is small, so sorting it is cheap.
std::vector<int> EdgeNeighbours(const TriangleMesh& mesh) {
  const std::vector<Eigen::Vector3i>& triangles = mesh.triangles;
  std::vector<std::uint32_t> start(mesh.vertices.size() + 1, 0);
  for (const Eigen::Vector3i& t : triangles) {
    for (int j = 0; j < 3; ++j) ++start[std::min(t[j], t[(j + 1) % 3]) + 1];
  }
  for (std::size_t v = 1; v < start.size(); ++v) start[v] += start[v - 1];
  std::vector<std::uint32_t> next(start.begin(), start.end() - 1);
  std::vector<std::uint64_t> entries(start.back());  // (higher vertex << 32) | half-edge
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (int j = 0; j < 3; ++j) {
      const int a = triangles[i][j], b = triangles[i][(j + 1) % 3];
      entries[next[std::min(a, b)]++] =
          (static_cast<std::uint64_t>(std::max(a, b)) << 32) | (3 * i + j);
    }
  }
  std::vector<int> neighbour(3 * triangles.size(), -1);
  auto tail = [&](std::uint64_t e) {
    const std::uint32_t h = static_cast<std::uint32_t>(e);
    return triangles[h / 3][h % 3];
  };
  for (std::size_t v = 0; v + 1 < start.size(); ++v) {
    const auto first = entries.begin() + start[v], last = entries.begin() + start[v + 1];
    std::sort(first, last);
    for (auto e = first; e != last;) {
      auto group_end = e + 1;
      while (group_end != last && (*group_end >> 32) == (*e >> 32)) ++group_end;
      const bool proper = (*e >> 32) != v;  // not an edge from a vertex to itself
      if (proper && group_end - e == 2 && tail(e[0]) != tail(e[1])) {
        const std::uint32_t h0 = static_cast<std::uint32_t>(e[0]);
        const std::uint32_t h1 = static_cast<std::uint32_t>(e[1]);
        neighbour[h0] = static_cast<int>(h1 / 3);
        neighbour[h1] = static_cast<int>(h0 / 3);
      }
      e = group_end;
    }
  }
  return neighbour;
}

// Triangles grouped into flat regions: region r is order[start[r] .. start[r + 1]), grown
// breadth-first from its first triangle (in mesh order) across shared edges while a neighbour
// faces the same side and its corners lie within `tolerance` of the first triangle's plane.
struct FlatRegions {
  std::vector<int> order, start, region;
  std::vector<Vec3> normal;  // per region, unit
};

FlatRegions FindFlatRegions(const TriangleMesh& mesh, const std::vector<int>& neighbour,
                            double tolerance) {
  const std::vector<Vec3>& v = mesh.vertices;
  const std::vector<Eigen::Vector3i>& triangles = mesh.triangles;
  std::vector<Vec3> unit(triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const Eigen::Vector3i& t = triangles[i];
    unit[i] = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).normalized();
  }
  FlatRegions out;
  out.region.assign(triangles.size(), -1);
  out.order.reserve(triangles.size());
  for (std::size_t seed = 0; seed < triangles.size(); ++seed) {
    if (out.region[seed] >= 0) continue;
    const int r = static_cast<int>(out.start.size());
    out.start.push_back(static_cast<int>(out.order.size()));
    out.normal.push_back(unit[seed]);
    out.region[seed] = r;
    out.order.push_back(static_cast<int>(seed));
    const Vec3& n = unit[seed];
    const double offset = n.dot(v[triangles[seed][0]]);
    for (std::size_t k = out.order.size() - 1; k < out.order.size(); ++k) {
      const int t = out.order[k];
      for (int j = 0; j < 3; ++j) {
        const int u = neighbour[3 * t + j];
        if (u < 0 || out.region[u] >= 0 || !(unit[u].dot(n) > 0)) continue;
        const Eigen::Vector3i& c = triangles[u];
        if (std::abs(n.dot(v[c[0]]) - offset) > tolerance ||
            std::abs(n.dot(v[c[1]]) - offset) > tolerance ||
            std::abs(n.dot(v[c[2]]) - offset) > tolerance) {
          continue;
        }
        out.region[u] = r;
        out.order.push_back(u);
      }
    }
  }
  out.start.push_back(static_cast<int>(out.order.size()));
  return out;
}

double Cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// The convex hull of the points `ids` (vertex indices, positions xy[id]), counter-clockwise,
// into `hull` (Andrew's monotone chain). A point within `tolerance` of the chord of its
// neighbours is dropped, so that points along an edge vanish; the result is only a candidate,
// which CoversSameSurface confirms. Sorts `ids`.
void ConvexHull(std::vector<int>* ids, const std::vector<Vec2>& xy, double tolerance,
                std::vector<int>* hull) {
  std::sort(ids->begin(), ids->end(), [&](int a, int b) {
    return xy[a].x() < xy[b].x() || (xy[a].x() == xy[b].x() && xy[a].y() < xy[b].y());
  });
  ids->erase(std::unique(ids->begin(), ids->end()), ids->end());
  const int m = static_cast<int>(ids->size());
  hull->assign(2 * m, -1);
  if (m < 3) {
    hull->assign(ids->begin(), ids->end());
    return;
  }
  std::vector<int>& h = *hull;
  int k = 0;
  auto keep_left_turn = [&](int p, int floor) {
    while (k >= floor &&
           Cross(xy[h[k - 2]], xy[h[k - 1]], xy[p]) <= tolerance * (xy[p] - xy[h[k - 2]]).norm()) {
      --k;
    }
    h[k++] = p;
  };
  for (int i = 0; i < m; ++i) keep_left_turn((*ids)[i], 2);
  for (int i = m - 2, lower = k + 1; i >= 0; --i) keep_left_turn((*ids)[i], lower);
  h.resize(std::max(0, k - 1));
}

double PolygonArea(const std::vector<int>& polygon, const std::vector<Vec2>& xy) {
  double twice = 0;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Vec2& p = xy[polygon[k]];
    const Vec2& q = xy[polygon[(k + 1) % polygon.size()]];
    twice += p.x() * q.y() - p.y() * q.x();
  }
  return 0.5 * twice;
}

double Perimeter(const std::vector<int>& polygon, const std::vector<Vec2>& xy) {
  double length = 0;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    length += (xy[polygon[(k + 1) % polygon.size()]] - xy[polygon[k]]).norm();
  }
  return length;
}

// Whether two areas agree, given that the outlines they come from lie within `tolerance` of each
// other along `perimeter` (plus the rounding of a long sum).
bool SameArea(double a, double b, double perimeter, double tolerance) {
  return std::abs(a - b) <= tolerance * perimeter + 1e-9 * std::max(std::abs(a), std::abs(b));
}

// The working state of one merge: the mesh, its edge neighbours, its regions, and the plane
// coordinates of the vertices of the region being processed.
class Merger {
 public:
  explicit Merger(const TriangleMesh& mesh)
      : mesh_(mesh),
        neighbour_(EdgeNeighbours(mesh)),
        tolerance_(kCoplanarToleranceRatio * Size(mesh)),
        regions_(FindFlatRegions(mesh, neighbour_, tolerance_)),
        xy_(mesh.vertices.size()),
        seen_in_(mesh.vertices.size(), -1),
        label_(mesh.triangles.size(), -1),
        tried_(mesh.triangles.size(), -1),
        fan_of_(mesh.triangles.size(), -1) {}

  TriangleMesh Run();

 private:
  struct Piece {
    std::vector<int> hull;       // counter-clockwise vertex indices
    std::vector<int> triangles;  // the triangles it replaces
    int first = 0;               // the lowest of them, where its fan goes
  };

  static double Size(const TriangleMesh& mesh) {
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (const Vec3& p : mesh.vertices) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    return mesh.vertices.empty() ? 0 : (hi - lo).maxCoeff();
  }

  void Project(int r);
  double TriangleArea(int t) const {
    const Eigen::Vector3i& c = mesh_.triangles[t];
    return 0.5 * Cross(xy_[c[0]], xy_[c[1]], xy_[c[2]]);
  }
  void MergeRegion(int r);
  void SplitRegion(int r);
  bool CoversSameSurface(const Piece& piece, int label) const;
  void Accept(Piece piece, int label);

  const TriangleMesh& mesh_;
  const std::vector<int> neighbour_;
  const double tolerance_;
  const FlatRegions regions_;
  std::vector<Vec2> xy_;       // vertices of the current region in its plane's coordinates
  std::vector<int> seen_in_;   // per vertex: the last region that listed it
  std::vector<int> label_;     // per triangle: the piece last formed of it
  std::vector<int> tried_;     // per triangle: the last piece that tried to take it
  std::vector<int> fan_of_;    // per triangle: index into pieces_ of the piece replacing it
  std::vector<Piece> pieces_;  // accepted replacements
  int next_label_ = 0;
};

// Plane coordinates (x, y) with x × y along the region's normal, so a triangle facing outward
// winds counter-clockwise.
void Merger::Project(int r) {
  const Vec3& n = regions_.normal[r];
  int axis = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(n[i]) < std::abs(n[axis])) axis = i;
  }
  const Vec3 x = n.cross(Vec3::Unit(axis)).normalized();
  const Vec3 y = n.cross(x);
  for (int k = regions_.start[r]; k < regions_.start[r + 1]; ++k) {
    for (int j = 0; j < 3; ++j) {
      const Vec3& p = mesh_.vertices[mesh_.triangles[regions_.order[k]][j]];
      xy_[mesh_.triangles[regions_.order[k]][j]] = Vec2(p.dot(x), p.dot(y));
    }
  }
}

// Whether the fan over piece.hull covers the same surface as piece.triangles (all labelled
// `label`) to within the tolerance: each triangle winds counter-clockwise (none is folded over),
// each corner lies within the hull, each outline edge (an edge whose other side is not in the
// piece) lies along one hull edge, and the areas agree, so the piece covers the hull once, with
// no hole or notch wider than the tolerance.
bool Merger::CoversSameSurface(const Piece& piece, int label) const {
  const std::vector<int>& hull = piece.hull;
  const int h = static_cast<int>(hull.size());
  if (h < 3 || h > kMaxMergedPieceCorners) return false;
  std::vector<Vec2> inward(h);
  std::vector<double> offset(h);
  for (int k = 0; k < h; ++k) {
    const Vec2 d = xy_[hull[(k + 1) % h]] - xy_[hull[k]];
    inward[k] = Vec2(-d.y(), d.x()).normalized();
    offset[k] = inward[k].dot(xy_[hull[k]]);
  }
  auto within = [&](int v) {
    for (int k = 0; k < h; ++k) {
      if (inward[k].dot(xy_[v]) - offset[k] < -tolerance_) return false;
    }
    return true;
  };
  auto on_outline = [&](int a, int b) {
    for (int k = 0; k < h; ++k) {
      if (std::abs(inward[k].dot(xy_[a]) - offset[k]) <= tolerance_ &&
          std::abs(inward[k].dot(xy_[b]) - offset[k]) <= tolerance_) {
        return true;
      }
    }
    return false;
  };
  double area = 0;
  for (const int t : piece.triangles) {
    const double a = TriangleArea(t);
    if (!(a > 0)) return false;
    area += a;
    const Eigen::Vector3i& c = mesh_.triangles[t];
    for (int j = 0; j < 3; ++j) {
      if (!within(c[j])) return false;
      const int across = neighbour_[3 * t + j];
      if ((across < 0 || label_[across] != label) && !on_outline(c[j], c[(j + 1) % 3])) {
        return false;
      }
    }
  }
  return SameArea(area, PolygonArea(hull, xy_), Perimeter(hull, xy_), tolerance_);
}

// Keeps `piece` as a replacement when its fan has fewer triangles and covers it.
void Merger::Accept(Piece piece, int label) {
  if (piece.hull.size() < 3 || piece.hull.size() - 2 >= piece.triangles.size() ||
      !CoversSameSurface(piece, label)) {
    return;
  }
  piece.first = *std::min_element(piece.triangles.begin(), piece.triangles.end());
  for (const int t : piece.triangles) fan_of_[t] = static_cast<int>(pieces_.size());
  pieces_.push_back(std::move(piece));
}

// A convex region becomes one piece; any other is split.
void Merger::MergeRegion(int r) {
  const int first = regions_.start[r], last = regions_.start[r + 1];
  if (last - first < 2) return;  // a lone triangle cannot shrink
  Project(r);
  Piece whole;
  whole.triangles.assign(regions_.order.begin() + first, regions_.order.begin() + last);
  std::vector<int> corners;  // each vertex once: a mesh shares one between about six triangles
  for (const int t : whole.triangles) {
    for (int j = 0; j < 3; ++j) {
      const int v = mesh_.triangles[t][j];
      if (seen_in_[v] != r) corners.push_back(v);
      seen_in_[v] = r;
    }
  }
  ConvexHull(&corners, xy_, tolerance_, &whole.hull);
  const int label = next_label_++;
  for (const int t : whole.triangles) label_[t] = label;
  const std::size_t before = pieces_.size();
  Accept(std::move(whole), label);
  if (pieces_.size() == before) SplitRegion(r);
}

// Splits region r greedily into convex pieces: from each triangle not yet in a piece (in the
// region's order), a piece takes neighbours in the region while the hull of the union has the
// area of the union (it stays convex). Each triangle is tried at most once per piece next to it,
// so the work is linear in the region's triangles times a hull of at most
// kMaxMergedPieceCorners + 3 points.
void Merger::SplitRegion(int r) {
  const int first_label = next_label_;
  std::vector<int> points, hull;
  for (int k = regions_.start[r]; k < regions_.start[r + 1]; ++k) {
    const int seed = regions_.order[k];
    if (label_[seed] >= first_label) continue;
    const int label = next_label_++;
    Piece piece;
    piece.triangles.push_back(seed);
    label_[seed] = label;
    const Eigen::Vector3i& c = mesh_.triangles[seed];
    piece.hull = {c[0], c[1], c[2]};
    double area = TriangleArea(seed);
    for (std::size_t q = 0; q < piece.triangles.size(); ++q) {
      const int t = piece.triangles[q];
      for (int j = 0; j < 3; ++j) {
        const int u = neighbour_[3 * t + j];
        if (u < 0 || regions_.region[u] != r || label_[u] >= first_label || tried_[u] == label) {
          continue;
        }
        tried_[u] = label;
        points = piece.hull;
        points.insert(points.end(), mesh_.triangles[u].data(), mesh_.triangles[u].data() + 3);
        ConvexHull(&points, xy_, tolerance_, &hull);
        const double grown = area + TriangleArea(u);
        if (static_cast<int>(hull.size()) > kMaxMergedPieceCorners ||
            !SameArea(PolygonArea(hull, xy_), grown, Perimeter(hull, xy_), tolerance_)) {
          continue;
        }
        label_[u] = label;
        piece.triangles.push_back(u);
        piece.hull.swap(hull);
        area = grown;
      }
    }
    Accept(std::move(piece), label);
  }
}

TriangleMesh Merger::Run() {
  for (int r = 0; r + 1 < static_cast<int>(regions_.start.size()); ++r) MergeRegion(r);
  if (pieces_.empty()) return mesh_;
  // Kept triangles in their order, each piece's fan where its first triangle was.
  std::vector<Eigen::Vector3i> triangles;
  for (std::size_t t = 0; t < mesh_.triangles.size(); ++t) {
    const int fan = fan_of_[t];
    if (fan < 0) {
      triangles.push_back(mesh_.triangles[t]);
    } else if (pieces_[fan].first == static_cast<int>(t)) {
      const std::vector<int>& hull = pieces_[fan].hull;
      for (std::size_t k = 1; k + 1 < hull.size(); ++k) {
        triangles.emplace_back(hull[0], hull[k], hull[k + 1]);
      }
    }
  }
  // The vertices still used, in their order.
  std::vector<int> index(mesh_.vertices.size(), -1);
  for (const Eigen::Vector3i& t : triangles) index[t[0]] = index[t[1]] = index[t[2]] = 0;
  TriangleMesh out;
  for (std::size_t v = 0; v < mesh_.vertices.size(); ++v) {
    if (index[v] < 0) continue;
    index[v] = static_cast<int>(out.vertices.size());
    out.vertices.push_back(mesh_.vertices[v]);
  }
  out.triangles.reserve(triangles.size());
  for (const Eigen::Vector3i& t : triangles) {
    out.triangles.emplace_back(index[t[0]], index[t[1]], index[t[2]]);
  }
  return out;
}

}  // namespace

TriangleMesh MergeCoplanarTriangles(const TriangleMesh& mesh) { return Merger(mesh).Run(); }

}  // namespace tetherplan
