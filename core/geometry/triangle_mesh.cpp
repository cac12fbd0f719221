#include "core/geometry/triangle_mesh.h"

#include "core/util/readable_file.h"

#include <assimp/commonMetaData.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace tetherplan {
namespace {

// Merges vertices at the same position (-0 and +0 alike) in the order of their first use.
// assimp's JoinIdenticalVertices is not used: it compares every vertex attribute, so an OBJ
// stays unwelded along its texture seams and an STL's facet normals had to be removed first;
// it says nothing of what it joined; and it took most of the time of loading a big STL. An open
// addressing table of vertex indices, at most half full, so a probe is short.
class VertexWelder {
 public:
  // `corners`: how many triangle corners will be added at most. Meshes share each vertex
  // between about six triangles, so the table starts at that many slots and doubles when half
  // full: a small table misses the cache less.
  VertexWelder(std::size_t corners, std::vector<Eigen::Vector3d>* vertices) : vertices_(vertices) {
    std::size_t capacity = 16;
    while (capacity < corners / 2) capacity *= 2;
    slots_.assign(capacity, -1);
    recent_.fill(-1);
  }

  // The index of the vertex at `p` (finite), added if it is new.
  int Add(const Eigen::Vector3d& p) {
    const std::size_t hash = Hash(p);
    // Neighbouring triangles of a file share corners: a small table of recent vertices, which
    // stays in the cache, answers most repeats without probing the big one.
    int& recent = recent_[hash % recent_.size()];
    if (recent >= 0 && (*vertices_)[recent] == p) return recent;
    if (2 * vertices_->size() >= slots_.size()) Grow();
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t slot = hash & mask;; slot = (slot + 1) & mask) {
      int& index = slots_[slot];
      if (index < 0) {
        index = static_cast<int>(vertices_->size());
        vertices_->push_back(p);
        return recent = index;
      }
      if ((*vertices_)[index] == p) return recent = index;
    }
  }

 private:
  static std::size_t Hash(const Eigen::Vector3d& p) {
    std::uint64_t h = 0;
    for (int i = 0; i < 3; ++i) {
      const double x = p[i] + 0.0;  // -0 becomes +0: equal positions hash alike
      std::uint64_t bits;
      std::memcpy(&bits, &x, sizeof bits);
      h = (h ^ bits) * 0x9E3779B97F4A7C15ull;
      h ^= h >> 29;
    }
    return static_cast<std::size_t>(h);
  }

  void Grow() {
    slots_.assign(2 * slots_.size(), -1);
    const std::size_t mask = slots_.size() - 1;
    for (int index = 0; index < static_cast<int>(vertices_->size()); ++index) {
      std::size_t slot = Hash((*vertices_)[index]) & mask;
      while (slots_[slot] >= 0) slot = (slot + 1) & mask;
      slots_[slot] = index;
    }
  }

  std::vector<Eigen::Vector3d>* vertices_;
  std::vector<int> slots_;
  std::array<int, 4096> recent_;
};

struct Appender {
  const aiScene* scene;
  VertexWelder* welder;
  TriangleMesh* out;
  MeshLoadReport* report;
  bool finite = true;

  void Node(const aiNode* node, const aiMatrix4x4& parent) {
    const aiMatrix4x4 transform = parent * node->mTransformation;
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      Mesh(*scene->mMeshes[node->mMeshes[m]], transform);
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) Node(node->mChildren[c], transform);
  }

  // Only the corners of triangles enter the mesh, welded; points and lines are skipped.
  void Mesh(const aiMesh& mesh, const aiMatrix4x4& transform) {
    std::vector<int> index(mesh.mNumVertices, -1);
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;
      Eigen::Vector3i triangle;
      for (int j = 0; j < 3; ++j) {
        const unsigned v = face.mIndices[j];
        if (index[v] < 0) {
          const aiVector3D p = transform * mesh.mVertices[v];
          const Eigen::Vector3d q(p.x, p.y, p.z);
          if (!q.allFinite()) {
            finite = false;
            return;
          }
          const std::size_t before = out->vertices.size();
          index[v] = welder->Add(q);
          if (out->vertices.size() == before) ++report->vertices_welded;
        }
        triangle[j] = index[v];
      }
      out->triangles.push_back(triangle);
    }
  }
};

std::size_t TriangleCorners(const aiScene& scene) {
  std::size_t corners = 0;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    for (unsigned f = 0; f < scene.mMeshes[m]->mNumFaces; ++f) {
      if (scene.mMeshes[m]->mFaces[f].mNumIndices == 3) corners += 3;
    }
  }
  return corners;
}

// assimp turns every Collada file into its own Y-up frame in metres (the root node carries the
// <unit> scale and the turn from the declared <up_axis>); this turns Y-up into tetherplan's
// Z-up (+90° about X), so a Z_UP file keeps its coordinates exactly and a Y_UP file (Collada's
// default) stands up. Other formats declare no frame: identity.
aiMatrix4x4 FrameOf(const aiScene& scene) {
  aiString format;
  if (scene.mMetaData != nullptr && scene.mMetaData->Get(AI_METADATA_SOURCE_FORMAT, format) &&
      std::strncmp(format.C_Str(), "Collada", 7) == 0) {
    return aiMatrix4x4(1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1);
  }
  return aiMatrix4x4();
}

}  // namespace

TriangleMesh LoadTriangleMesh(const std::string& path, MeshLoadReport* report) {
  // Checked first: assimp would block on a FIFO and report any other problem as "unable to open".
  if (const std::string problem = UnreadableFileProblem(path); !problem.empty()) {
    throw std::runtime_error("mesh '" + path + "': " + problem);
  }
  Assimp::Importer importer;
  // assimp validates the scene (face indices in range, meshes not empty) and triangulates
  // polygons; nothing else of its post-processing is used: tetherplan welds (VertexWelder) and
  // drops degenerate triangles itself, on the placed mesh (DropDegenerateTriangles), where
  // assimp's FindDegenerates would judge areas in file units before the obstacle's scale.
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_ValidateDataStructure | aiProcess_Triangulate);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw std::runtime_error("mesh '" + path + "': cannot be read: " + importer.GetErrorString());
  }
  MeshLoadReport local;
  TriangleMesh mesh;
  const std::size_t corners = TriangleCorners(*scene);
  mesh.triangles.reserve(corners / 3);
  VertexWelder welder(corners, &mesh.vertices);
  Appender appender{scene, &welder, &mesh, &local};
  appender.Node(scene->mRootNode, FrameOf(*scene));
  if (!appender.finite) throw std::runtime_error("mesh '" + path + "': a vertex is not finite");
  if (mesh.triangles.empty()) {
    throw std::runtime_error("mesh '" + path + "': contains no triangles");
  }
  local.triangles_read = mesh.triangles.size();
  if (report != nullptr) *report = local;
  return mesh;
}

bool IsDegenerate(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a;
  const double longest_squared =
      std::max({ab.squaredNorm(), ac.squaredNorm(), (c - b).squaredNorm()});
  return !(ab.cross(ac).norm() > kDegenerateTriangleRatio * longest_squared);  // NaN: degenerate
}

std::size_t DropDegenerateTriangles(TriangleMesh* mesh) {
  std::vector<Eigen::Vector3d>& vertices = mesh->vertices;
  std::vector<Eigen::Vector3i>& triangles = mesh->triangles;
  const auto kept =
      std::remove_if(triangles.begin(), triangles.end(), [&](const Eigen::Vector3i& t) {
        return IsDegenerate(vertices[t[0]], vertices[t[1]], vertices[t[2]]);
      });
  const std::size_t dropped = static_cast<std::size_t>(triangles.end() - kept);
  triangles.erase(kept, triangles.end());
  if (dropped == 0) return 0;
  std::vector<int> index(vertices.size(), -1);
  for (const Eigen::Vector3i& t : triangles) index[t[0]] = index[t[1]] = index[t[2]] = 0;
  int next = 0;
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    if (index[v] < 0) continue;
    vertices[next] = vertices[v];
    index[v] = next++;
  }
  vertices.resize(next);
  for (Eigen::Vector3i& t : triangles) t = Eigen::Vector3i(index[t[0]], index[t[1]], index[t[2]]);
  return dropped;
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
  // Each undirected edge once per side, bucketed by its lower vertex: (higher vertex << 1) |
  // "traversed downwards". In a closed surface each bucket holds every higher vertex exactly
  // twice, once each way. Buckets are small (a vertex's neighbours), so sorting them is cheap.
  auto proper = [](const Eigen::Vector3i& t) {
    return t[0] != t[1] && t[1] != t[2] && t[2] != t[0];
  };
  std::vector<std::uint32_t> start(mesh.vertices.size() + 1, 0);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (!proper(t)) continue;
    for (int j = 0; j < 3; ++j) ++start[std::min(t[j], t[(j + 1) % 3]) + 1];
  }
  for (std::size_t v = 1; v < start.size(); ++v) start[v] += start[v - 1];
  std::vector<std::uint32_t> next(start.begin(), start.end() - 1), entries(start.back());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (!proper(t)) continue;
    for (int j = 0; j < 3; ++j) {
      const int a = t[j], b = t[(j + 1) % 3];
      entries[next[std::min(a, b)]++] =
          (static_cast<std::uint32_t>(std::max(a, b)) << 1) | (a > b ? 1u : 0u);
    }
  }
  for (std::size_t v = 0; v + 1 < start.size(); ++v) {
    const auto first = entries.begin() + start[v], last = entries.begin() + start[v + 1];
    if ((last - first) % 2 != 0) return false;
    std::sort(first, last);
    for (auto e = first; e != last; e += 2) {
      if ((*e & 1) != 0 || e[1] != (*e | 1)) return false;
      if (e + 2 != last && (e[2] >> 1) == (*e >> 1)) return false;
    }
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
