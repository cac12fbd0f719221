// Tests for core/world/triangle_bvh: a search's candidates include every triangle whose bounding
// box overlaps the query box and whose plane passes through it (against a brute-force scan with
// independent tests from the box's corners), each once; and AnyOf stops at the first accepted
// triangle.

#include "core/world/triangle_bvh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>
#include <vector>

namespace tetherplan {
namespace {

using Vec3 = Eigen::Vector3d;

// Random triangles of up to `size` m in the cube [-2, 2]³ (fixed seed), in three meshes, with
// a few long slivers and repeated triangles among them.
std::vector<TriangleMesh> RandomMeshes(unsigned seed, int per_mesh, double size) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> place(-2, 2), offset(-size, size);
  std::vector<TriangleMesh> meshes(3);
  for (TriangleMesh& mesh : meshes) {
    for (int t = 0; t < per_mesh; ++t) {
      const Vec3 centre(place(random), place(random), place(random));
      const int base = static_cast<int>(mesh.vertices.size());
      for (int j = 0; j < 3; ++j) {
        const double stretch = t % 17 == 0 ? 8 : 1;  // a long one now and then
        mesh.vertices.push_back(centre +
                                stretch * Vec3(offset(random), offset(random), offset(random)));
      }
      mesh.triangles.emplace_back(base, base + 1, base + 2);
      if (t % 23 == 0) mesh.triangles.emplace_back(base, base + 1, base + 2);
    }
  }
  return meshes;
}

// The corners of `box`.
std::array<Vec3, 8> Corners(const HeadingBox& box) {
  const Vec3 u(box.cos_yaw, box.sin_yaw, 0), v(-box.sin_yaw, box.cos_yaw, 0), w(0, 0, 1);
  std::array<Vec3, 8> corners;
  for (int i = 0; i < 8; ++i) {
    const double sx = i & 1 ? 1 : -1, sy = i & 2 ? 1 : -1, sz = i & 4 ? 1 : -1;
    corners[i] =
        (box.centre + sx * box.half.x() * u + sy * box.half.y() * v + sz * box.half.z() * w);
  }
  return corners;
}

// Whether the closed box [lo, hi] and `box` share a point: the box's corners and the AABB's
// corners projected onto the five separating axes of two boxes sharing the z axis, computed
// from corners (not from centres and radii as TriangleBvh does).
bool Overlaps(const Vec3& lo, const Vec3& hi, const HeadingBox& box) {
  const Vec3 u(box.cos_yaw, box.sin_yaw, 0), v(-box.sin_yaw, box.cos_yaw, 0), w(0, 0, 1);
  const std::array<Vec3, 8> box_corners = Corners(box);
  std::array<Vec3, 8> aabb_corners;
  for (int i = 0; i < 8; ++i) {
    aabb_corners[i] =
        Vec3(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  }
  for (const Vec3& axis : {Vec3(Vec3::UnitX()), Vec3(Vec3::UnitY()), w, u, v}) {
    auto extent = [&](const std::array<Vec3, 8>& corners, double* low, double* high) {
      *low = *high = axis.dot(corners[0]);
      for (const Vec3& p : corners) {
        *low = std::min(*low, axis.dot(p));
        *high = std::max(*high, axis.dot(p));
      }
    };
    double lo1, hi1, lo2, hi2;
    extent(box_corners, &lo1, &hi1);
    extent(aabb_corners, &lo2, &hi2);
    if (hi1 < lo2 || hi2 < lo1) return false;
  }
  return true;
}

// Whether the plane of triangle (a, b, c) has corners of `box` on both sides (or on it).
bool PlaneCrosses(const Vec3& a, const Vec3& b, const Vec3& c, const HeadingBox& box) {
  const Vec3 normal = (b - a).cross(c - a);
  bool below = false, above = false;
  for (const Vec3& p : Corners(box)) {
    below = below || normal.dot(p - a) <= 0;
    above = above || normal.dot(p - a) >= 0;
  }
  return below && above;
}

HeadingBox RandomBox(std::mt19937* random) {
  std::uniform_real_distribution<double> place(-2.5, 2.5), half(0.0, 0.8), yaw(-M_PI, M_PI);
  HeadingBox box;
  box.centre = Vec3(place(*random), place(*random), place(*random));
  const double psi = yaw(*random);
  box.cos_yaw = std::cos(psi);
  box.sin_yaw = std::sin(psi);
  box.half = Vec3(half(*random), 0.1 * half(*random), half(*random));
  return box;
}

TEST(TriangleBvhTest, CandidatesIncludeEveryTriangleWhoseBoxAndPlaneMeetTheQuery) {
  for (const unsigned seed : {1u, 2u, 3u}) {
    const std::vector<TriangleMesh> meshes = RandomMeshes(seed, 400, 0.2);
    const TriangleBvh bvh(meshes);
    std::vector<Vec3> lo, hi;
    std::vector<std::array<Vec3, 3>> corners;
    for (const TriangleMesh& mesh : meshes) {
      for (const Eigen::Vector3i& t : mesh.triangles) {
        const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
        lo.push_back(a.cwiseMin(b).cwiseMin(c));
        hi.push_back(a.cwiseMax(b).cwiseMax(c));
        corners.push_back({a, b, c});
      }
    }
    ASSERT_EQ(bvh.triangle_count(), lo.size());
    std::mt19937 random(100 + seed);
    long overlapping = 0, candidates = 0;
    for (int q = 0; q < 2000; ++q) {
      const HeadingBox box = RandomBox(&random);
      const std::vector<int> found = bvh.Candidates(box);
      const std::set<int> unique(found.begin(), found.end());
      ASSERT_EQ(unique.size(), found.size()) << "a triangle visited twice";
      for (size_t i = 0; i < lo.size(); ++i) {
        const std::array<Vec3, 3>& t = corners[i];
        if (!Overlaps(lo[i], hi[i], box) || !PlaneCrosses(t[0], t[1], t[2], box)) continue;
        ++overlapping;
        ASSERT_TRUE(unique.count(static_cast<int>(i)))
            << "seed " << seed << ", query " << q << ": triangle " << i << " missed";
      }
      candidates += static_cast<long>(found.size());
    }
    // Not vacuous, and the search prunes: most triangles are far from most boxes.
    EXPECT_GT(overlapping, 10000);
    EXPECT_LT(candidates, 3 * overlapping);
  }
}

// A triangle whose box only touches the query's (a shared face plane) is a candidate.
TEST(TriangleBvhTest, TouchingBoxesAreCandidates) {
  TriangleMesh mesh;
  mesh.vertices = {Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(1, 1, 0)};
  mesh.triangles = {Eigen::Vector3i(0, 1, 2)};
  HeadingBox box;
  box.half = Vec3(1, 0.5, 0.5);  // x reaches 1: touches the triangle's corner
  const TriangleBvh bvh({mesh});
  EXPECT_EQ(bvh.Candidates(box), std::vector<int>{0});
  box.centre.x() = -1e-3;  // apart by 1 mm, far beyond the slack
  EXPECT_TRUE(bvh.Candidates(box).empty());
}

// A big wall triangle whose box holds the query box, but whose plane misses it, is pruned; moved
// onto the box's face it is a candidate again.
TEST(TriangleBvhTest, AWallWhosePlaneMissesTheBoxIsPruned) {
  TriangleMesh mesh;
  mesh.vertices = {Vec3(-10, -10, 0.3), Vec3(10, -10, 0.3), Vec3(-10, 10, 0.5)};
  mesh.triangles = {Eigen::Vector3i(0, 1, 2)};
  HeadingBox box;
  box.half = Vec3(0.2, 0.1, 0.1);
  EXPECT_TRUE(TriangleBvh({mesh}).Candidates(box).empty());
  for (Vec3& v : mesh.vertices) v.z() = 0.1;  // the box's top face
  EXPECT_EQ(TriangleBvh({mesh}).Candidates(box), std::vector<int>{0});
}

// Slivers (corners within 1e-9 m of a line through the box's centre, 200 m long) stay
// candidates: their plane, however its normal rounds, passes through the box.
TEST(TriangleBvhTest, SliversThroughTheBoxAreCandidates) {
  TriangleMesh mesh;
  HeadingBox box;
  box.centre = Vec3(50, 0.01, 0.02);
  box.half = Vec3(0.01, 0.01, 0.01);
  box.cos_yaw = std::cos(0.3);
  box.sin_yaw = std::sin(0.3);
  std::mt19937 random(11);
  std::uniform_real_distribution<double> tiny(-1e-9, 1e-9);
  for (int t = 0; t < 200; ++t) {
    const int base = static_cast<int>(mesh.vertices.size());
    for (const double x : {-100.0, 100.0, 0.0}) {  // along the line through the box's centre
      mesh.vertices.push_back(Vec3(x, 0.01, 0.02) + Vec3(tiny(random), tiny(random), tiny(random)));
    }
    mesh.triangles.emplace_back(base, base + 1, base + 2);
  }
  EXPECT_EQ(TriangleBvh({mesh}).Candidates(box).size(), mesh.triangles.size());
}

TEST(TriangleBvhTest, AnyOfStopsAtTheFirstAcceptedTriangle) {
  const std::vector<TriangleMesh> meshes = RandomMeshes(5, 200, 0.2);
  const TriangleBvh bvh(meshes);
  HeadingBox everything;
  everything.half = Vec3(10, 10, 10);
  ASSERT_EQ(bvh.Candidates(everything).size(), bvh.triangle_count());
  int calls = 0;
  EXPECT_TRUE(
      bvh.AnyOf(everything, [&](const Vec3&, const Vec3&, const Vec3&) { return ++calls == 3; }));
  EXPECT_EQ(calls, 3);
  calls = 0;
  EXPECT_FALSE(bvh.AnyOf(everything, [&](const Vec3&, const Vec3&, const Vec3&) {
    ++calls;
    return false;
  }));
  EXPECT_EQ(calls, static_cast<int>(bvh.triangle_count()));
}

TEST(TriangleBvhTest, NoTrianglesNoCandidates) {
  const TriangleBvh bvh(std::vector<TriangleMesh>{});
  HeadingBox box;
  box.half = Vec3(1, 1, 1);
  EXPECT_EQ(bvh.triangle_count(), 0u);
  EXPECT_TRUE(bvh.Candidates(box).empty());
}

}  // namespace
}  // namespace tetherplan
