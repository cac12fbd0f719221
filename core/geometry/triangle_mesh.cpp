#include "core/geometry/triangle_mesh.h"

#include "core/util/readable_file.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

namespace tetherplan {
namespace {

void AppendNode(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent,
                TriangleMesh* out) {
  const aiMatrix4x4 transform = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    const int base = static_cast<int>(out->vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = transform * mesh->mVertices[v];
      out->vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left by triangulation
      out->triangles.emplace_back(base + static_cast<int>(face.mIndices[0]),
                                  base + static_cast<int>(face.mIndices[1]),
                                  base + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) {
    AppendNode(scene, node->mChildren[c], transform, out);
  }
}

}  // namespace

TriangleMesh LoadTriangleMesh(const std::string& path) {
  // Checked first: assimp would block on a FIFO and report any other problem as "unable to open".
  if (const std::string problem = UnreadableFileProblem(path); !problem.empty()) {
    throw std::runtime_error("mesh '" + path + "': " + problem);
  }
  Assimp::Importer importer;
  // STL stores a normal per facet; with normals present JoinIdenticalVertices cannot weld the
  // facets' corners, and the mesh would not be closed.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS);
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_RemoveComponent | aiProcess_Triangulate |
                                  aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw std::runtime_error("mesh '" + path + "': cannot be read: " + importer.GetErrorString());
  }
  TriangleMesh mesh;
  AppendNode(scene, scene->mRootNode, aiMatrix4x4(), &mesh);
  if (mesh.triangles.empty()) {
    throw std::runtime_error("mesh '" + path + "': contains no triangles");
  }
  for (const Eigen::Vector3d& v : mesh.vertices) {
    if (!v.allFinite()) throw std::runtime_error("mesh '" + path + "': a vertex is not finite");
  }
  return mesh;
}

TriangleMesh TransformMesh(TriangleMesh mesh, const Eigen::Vector3d& scale,
                           const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  for (Eigen::Vector3d& v : mesh.vertices) {
    v = rotation * v.cwiseProduct(scale) + translation;
    if (!v.allFinite()) {
      throw std::runtime_error("a vertex is not finite after the scale, rotation and translation");
    }
  }
  // A negative scale mirrors the mesh; keep it outward-oriented.
  if (scale.prod() < 0) {
    for (Eigen::Vector3i& t : mesh.triangles) std::swap(t[1], t[2]);
  }
  return mesh;
}

bool IsClosed(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int j = 0; j < 3; ++j) ++directed[{t[j], t[(j + 1) % 3]}];
  }
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    const auto reverse = directed.find({edge.second, edge.first});
    if (reverse == directed.end() || reverse->second != 1) return false;
  }
  return true;
}

double SignedVolume(const TriangleMesh& mesh) {
  double six_volume = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    six_volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  }
  return six_volume / 6;
}

Eigen::Matrix3d RotationFromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace tetherplan
