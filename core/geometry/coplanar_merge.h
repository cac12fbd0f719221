#pragma once
// Coplanar merge: a flat wall tessellated into many triangles becomes the few triangles of its
// convex pieces again, so that collision checks cost what the shape costs, not its tessellation.

#include "core/geometry/triangle_mesh.h"

namespace tetherplan {

/// The tolerance of MergeCoplanarTriangles as a fraction of the mesh's size (the longest side of
/// its bounding box). A triangle joins a flat region when its corners lie within it of the
/// region's plane (the plane of the region's first triangle, so that a gently curved surface
/// cannot drift into one region), and a region's re-triangulation covers the region's outline to
/// within it. 1e-6 (5 µm for a 5 m scene) is well above the rounding of a float file (an STL's
/// coordinates are exact to 6e-8 of their size) and below any feature a mesh draws on purpose.
inline constexpr double kCoplanarToleranceRatio = 1e-6;

/// A convex piece of a flat region is re-triangulated with at most this many corners, which
/// bounds the work per piece (a finely drawn circle stays as drawn).
inline constexpr int kMaxMergedPieceCorners = 64;

/// `mesh` with its flat regions re-triangulated into fewer triangles, the same surface to within
/// kCoplanarToleranceRatio × its size. Triangles that share an edge (two triangles, opposite
/// directions) and lie in one plane form a region; a convex region becomes the fan over its
/// convex hull (points on the hull's edges dropped), so a rectangle drawn as 100,000 triangles
/// becomes 2; a non-convex one (a wall with a window) is split greedily into convex pieces, each
/// grown from a triangle by the neighbours that keep it convex, each fanned the same way. A
/// region or piece is replaced only when that reduces its triangle count and a check confirms
/// the fan covers it (every corner within the fan, every outline edge on the fan's outline, the
/// same area); otherwise its triangles stay. The outward orientation is kept, and no vertex is
/// added (unused ones are removed, the rest keep their order). Fans can end in the middle of a
/// neighbour's edge (a T-junction): the union of the triangles is still the surface, which is
/// all a collision or distance query sees, but the edge structure is not closed any more
/// (IsClosed), so decide closedness before. A mesh none of whose regions shrinks is returned as
/// it was, triangle for triangle. O(T log T) for T triangles; bounded work, no iteration to a
/// tolerance. Precondition: no degenerate triangles (DropDegenerateTriangles); fewer than 2³¹
/// vertices and 2³² / 3 triangles.
TriangleMesh MergeCoplanarTriangles(const TriangleMesh& mesh);

}  // namespace tetherplan
