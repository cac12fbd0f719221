#pragma once
// Obstacle geometry: triangle meshes loaded with assimp.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace tetherplan {

/// An indexed triangle mesh (world frame once transformed).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

/// Loads every mesh in `path` (any format assimp reads: STL ascii/binary, OBJ, PLY, ...) as one
/// welded triangle mesh in the file's own frame: normals are dropped before identical vertices
/// are joined, so STL facets share their corners. Throws std::runtime_error naming the file when
/// it is not a readable regular file (saying why: a directory, a FIFO, permission denied, ...),
/// cannot be parsed, holds no triangles or has a vertex that is not finite.
TriangleMesh LoadTriangleMesh(const std::string& path);

/// `mesh` scaled (per axis), then rotated, then translated; a mirroring scale (negative product)
/// reverses the winding so that the mesh stays outward-oriented. Throws std::runtime_error when
/// a transformed vertex is not finite (an overflowing transform).
TriangleMesh TransformMesh(TriangleMesh mesh, const Eigen::Vector3d& scale,
                           const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);

/// True when every undirected edge is shared by exactly two triangles that traverse it in
/// opposite directions (a closed, consistently oriented surface).
bool IsClosed(const TriangleMesh& mesh);

/// Signed volume (m³): positive for a closed, outward-oriented mesh.
double SignedVolume(const TriangleMesh& mesh);

/// R = Rz(yaw)·Ry(pitch)·Rx(roll), angles in radians.
Eigen::Matrix3d RotationFromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad);

}  // namespace tetherplan
