#pragma once
// Obstacle geometry: triangle meshes loaded with assimp.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <string>
#include <vector>

namespace tetherplan {

/// An indexed triangle mesh (world frame once transformed).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

/// What LoadTriangleMesh did to a file.
struct MeshLoadReport {
  std::size_t triangles_read = 0;  ///< triangles in the file (its polygons triangulated)
  /// Vertices of the file's triangles merged into an earlier one at the same position (an STL
  /// repeats every shared corner).
  std::size_t vertices_welded = 0;
};

/// Loads every mesh in `path` (any format assimp reads: STL ascii/binary, OBJ, PLY, Collada, ...)
/// as one welded triangle mesh in the file's own frame: vertices at exactly the same position
/// are merged whatever their other attributes (normals, texture coordinates), so STL facets
/// share their corners. Node transforms are applied; a Collada file's declared <unit> and
/// <up_axis> are honoured, so it loads in metres with its up axis along +Z (a Z_UP file keeps
/// its coordinates, a Y_UP file is turned by +90° about X); other formats load as stored. Points
/// and lines are ignored. Throws std::runtime_error naming the file when it is not a readable
/// regular file (saying why: a directory, a FIFO, permission denied, ...), cannot be parsed,
/// holds no triangles or has a vertex that is not finite. `report`, if given, says what was
/// read and welded.
TriangleMesh LoadTriangleMesh(const std::string& path, MeshLoadReport* report = nullptr);

/// A triangle is degenerate when twice its area is at most this times the square of its longest
/// edge: its height over that edge is at most 1e-10 of the edge (a sliver thinner than any float
/// mesh draws on purpose; removing it opens a gap no wider than that), or its area is not finite.
/// Relative, so that it means the same in any unit and at any scale.
inline constexpr double kDegenerateTriangleRatio = 1e-10;
bool IsDegenerate(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Removes the degenerate triangles (IsDegenerate) and the vertices only they used, keeping the
/// order of the rest; returns how many triangles it removed. Run on the placed mesh: a scale can
/// flatten triangles the file drew well.
std::size_t DropDegenerateTriangles(TriangleMesh* mesh);

/// `mesh` scaled (per axis), then rotated, then translated; a mirroring scale (negative product)
/// reverses the winding so that the mesh stays outward-oriented. Throws std::runtime_error when
/// a transformed vertex is not finite (an overflowing transform).
TriangleMesh TransformMesh(TriangleMesh mesh, const Eigen::Vector3d& scale,
                           const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);

/// True when every undirected edge is shared by exactly two triangles that traverse it in
/// opposite directions (a closed, consistently oriented surface). Triangles with a repeated
/// vertex index bound nothing and are ignored. O(T log T).
bool IsClosed(const TriangleMesh& mesh);

/// Signed volume (m³): positive for a closed, outward-oriented mesh.
double SignedVolume(const TriangleMesh& mesh);

/// R = Rz(yaw)·Ry(pitch)·Rx(roll), angles in radians.
Eigen::Matrix3d RotationFromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad);

}  // namespace tetherplan
