// Tests for core/world/obstacle_bvh: the BVH BuildObstacleBvh makes has FCL's own tree and OBBs
// (so collision queries traverse it identically), RSSs that enclose their triangles, and gives
// the same collision and distance answers as FCL's own build.

#include "core/world/obstacle_bvh.h"

#include "core/world/scene.h"
#include "tests/core/test_support.h"

#include <gtest/gtest.h>

#include <fcl/fcl.h>

#include <memory>
#include <random>
#include <vector>

namespace tetherplan {
namespace {

using Vec3 = Eigen::Vector3d;
using Model = fcl::BVHModel<fcl::OBBRSS<double>>;

// Random triangles of up to 0.5 m in the cube [-2, 2]³, fixed seed; two meshes.
std::vector<TriangleMesh> RandomMeshes() {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> place(-2, 2), size(-0.25, 0.25);
  std::vector<TriangleMesh> meshes(2);
  for (TriangleMesh& mesh : meshes) {
    for (int t = 0; t < 700; ++t) {
      const Vec3 centre(place(random), place(random), place(random));
      const int base = static_cast<int>(mesh.vertices.size());
      for (int j = 0; j < 3; ++j) {
        mesh.vertices.push_back(centre + Vec3(size(random), size(random), size(random)));
      }
      mesh.triangles.emplace_back(base, base + 1, base + 2);
    }
  }
  return meshes;
}

std::shared_ptr<Model> FclBuild(const std::vector<TriangleMesh>& meshes) {
  std::vector<Vec3> vertices;
  std::vector<fcl::Triangle> triangles;
  for (const TriangleMesh& mesh : meshes) {
    const int base = static_cast<int>(vertices.size());
    vertices.insert(vertices.end(), mesh.vertices.begin(), mesh.vertices.end());
    for (const Eigen::Vector3i& t : mesh.triangles) {
      triangles.emplace_back(base + t[0], base + t[1], base + t[2]);
    }
  }
  auto model = std::make_shared<Model>();
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  model->addSubModel(vertices, triangles);
  model->endModel();
  return model;
}

// The triangles under node `i`.
void Primitives(const Model& model, int i, std::vector<int>* out) {
  const fcl::BVNode<fcl::OBBRSS<double>>& node = model.getBV(i);
  if (node.isLeaf()) {
    out->push_back(node.primitiveId());
    return;
  }
  Primitives(model, node.leftChild(), out);
  Primitives(model, node.rightChild(), out);
}

class ObstacleBvhTest : public ::testing::TestWithParam<int> {
 protected:
  std::vector<TriangleMesh> Meshes() const {
    if (GetParam() == 0) return RandomMeshes();
    return Scene::Load(testing::ScenarioFile("tunnel"))->obstacle_meshes();
  }
};

TEST_P(ObstacleBvhTest, SameTreeAndObbsAsFclAndEnclosingRss) {
  const std::vector<TriangleMesh> meshes = Meshes();
  const std::shared_ptr<Model> ours = BuildObstacleBvh(meshes), fcl_own = FclBuild(meshes);
  ASSERT_EQ(ours->getNumBVs(), fcl_own->getNumBVs());
  ASSERT_EQ(ours->num_tris, fcl_own->num_tris);
  for (int i = 0; i < ours->num_vertices; ++i) EXPECT_EQ(ours->vertices[i], fcl_own->vertices[i]);
  for (int i = 0; i < ours->getNumBVs(); ++i) {
    const auto &a = ours->getBV(i), &b = fcl_own->getBV(i);
    ASSERT_EQ(a.first_child, b.first_child) << i;
    ASSERT_EQ(a.num_primitives, b.num_primitives) << i;
    EXPECT_EQ(a.bv.obb.axis, b.bv.obb.axis) << i;
    EXPECT_EQ(a.bv.obb.To, b.bv.obb.To) << i;
    EXPECT_EQ(a.bv.obb.extent, b.bv.obb.extent) << i;
    // Every corner under the node lies within r of the RSS rectangle.
    std::vector<int> primitives;
    Primitives(*ours, i, &primitives);
    const fcl::RSS<double>& rss = a.bv.rss;
    for (int t : primitives) {
      for (int j = 0; j < 3; ++j) {
        const Vec3 local =
            rss.axis.transpose() * (ours->vertices[ours->tri_indices[t][j]] - rss.To);
        const Vec3 nearest(std::clamp(local.x(), 0.0, rss.l[0]),
                           std::clamp(local.y(), 0.0, rss.l[1]), 0.0);
        EXPECT_LE((local - nearest).norm(), rss.r * (1 + 1e-12) + 1e-12) << i;
      }
    }
  }
}

TEST_P(ObstacleBvhTest, SameCollisionsAndDistancesAsFcl) {
  const std::vector<TriangleMesh> meshes = Meshes();
  fcl::CollisionObject<double> ours(BuildObstacleBvh(meshes)), fcl_own(FclBuild(meshes));
  auto box = std::make_shared<fcl::Box<double>>(0.3, 0.1, 0.5);
  std::mt19937 random(11);
  std::uniform_real_distribution<double> place(-2.5, 2.5), angle(-M_PI, M_PI);
  int collisions = 0;
  for (int k = 0; k < 300; ++k) {
    fcl::Transform3<double> pose = fcl::Transform3<double>::Identity();
    pose.translation() = Vec3(place(random), place(random), place(random));
    pose.linear() = RotationFromRollPitchYaw(angle(random), angle(random), angle(random));
    fcl::CollisionObject<double> body(box, pose);
    fcl::CollisionRequest<double> request;
    fcl::CollisionResult<double> a, b;
    fcl::collide(&ours, &body, request, a);
    fcl::collide(&fcl_own, &body, request, b);
    EXPECT_EQ(a.isCollision(), b.isCollision()) << k;
    collisions += a.isCollision();
    fcl::DistanceRequest<double> distance_request;
    fcl::DistanceResult<double> da, db;
    fcl::distance(&ours, &body, distance_request, da);
    fcl::distance(&fcl_own, &body, distance_request, db);
    EXPECT_EQ(da.min_distance, db.min_distance) << k;
  }
  EXPECT_GT(collisions, 0);  // both outcomes were exercised
  EXPECT_LT(collisions, 300);
}

INSTANTIATE_TEST_SUITE_P(RandomAndTunnel, ObstacleBvhTest, ::testing::Values(0, 1));

}  // namespace
}  // namespace tetherplan
