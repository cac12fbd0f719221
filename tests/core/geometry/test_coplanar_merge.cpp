// MergeCoplanarTriangles: the same surface in fewer triangles. Properties on finely
// re-tessellated meshes (fixed seeds): the area is kept, random points of each surface lie on
// the other, a box comes back as 12 triangles, a wall with a hole keeps its hole, meshes that are
// already minimal (every shipped one) come back unchanged, and checks of random states on a
// re-tessellated tunnel give the shipped tunnel's verdicts.

#include "core/geometry/coplanar_merge.h"

#include "core/geometry/triangle_mesh.h"
#include "core/world/scene.h"
#include "tests/core/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace tetherplan {
namespace {

using Vec3 = Eigen::Vector3d;
using testing::Facet;

// Facets welded by exact position.
TriangleMesh MeshOf(const std::vector<Facet>& facets) {
  TriangleMesh mesh;
  std::map<std::array<double, 3>, int> index;
  for (const Facet& f : facets) {
    Eigen::Vector3i t;
    for (int j = 0; j < 3; ++j) {
      const auto [it, added] = index.emplace(std::array<double, 3>{f[j].x(), f[j].y(), f[j].z()},
                                             static_cast<int>(mesh.vertices.size()));
      if (added) mesh.vertices.push_back(f[j]);
      t[j] = it->second;
    }
    mesh.triangles.push_back(t);
  }
  return mesh;
}

std::vector<Facet> FacetsOf(const TriangleMesh& mesh) {
  std::vector<Facet> facets;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    facets.push_back({mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]});
  }
  return facets;
}

// Each facet cut into k² on its barycentric grid, computed so that points of a shared edge come
// out bit-identical from both sides (one weight is zero: the sum of the same two products), as
// bench/mesh_size_bench.py does.
std::vector<Facet> Subdivide(const std::vector<Facet>& facets, int k) {
  std::vector<Facet> out;
  for (const Facet& f : facets) {
    auto point = [&](int i, int j) {
      Vec3 p;
      for (int c = 0; c < 3; ++c) p[c] = ((f[0][c] * (k - i - j) + f[1][c] * i) + f[2][c] * j) / k;
      return p;
    };
    for (int i = 0; i < k; ++i) {
      for (int j = 0; i + j < k; ++j) {
        out.push_back({point(i, j), point(i + 1, j), point(i, j + 1)});
        if (i + j <= k - 2) out.push_back({point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)});
      }
    }
  }
  return out;
}

double Area(const TriangleMesh& mesh) {
  double area = 0;
  for (const Facet& f : FacetsOf(mesh)) area += 0.5 * (f[1] - f[0]).cross(f[2] - f[0]).norm();
  return area;
}

// Distance from p to the triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
double PointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  }
  const double denominator = 1 / (va + vb + vc);
  return (p - (a + ab * vb * denominator + ac * vc * denominator)).norm();
}

double SurfaceDistance(const Vec3& p, const TriangleMesh& mesh) {
  double best = INFINITY;
  for (const Facet& f : FacetsOf(mesh)) {
    best = std::min(best, PointTriangleDistance(p, f[0], f[1], f[2]));
  }
  return best;
}

// The largest distance from `samples` random points on each triangle of `from` to `to`.
double OneSidedDistance(const TriangleMesh& from, const TriangleMesh& to, int samples,
                        std::mt19937* random) {
  std::uniform_real_distribution<double> unit(0, 1);
  double worst = 0;
  for (const Facet& f : FacetsOf(from)) {
    for (int s = 0; s < samples; ++s) {
      double u = unit(*random), v = unit(*random);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      worst = std::max(worst, SurfaceDistance(f[0] + u * (f[1] - f[0]) + v * (f[2] - f[0]), to));
    }
  }
  return worst;
}

// Both one-sided distances agree within the stated tolerance, the area and the orientation
// (signed volume, of closed meshes) to `relative`: to rounding when the fine mesh is exactly
// flat, to the tolerance when it is flat only to float rounding (its bumps add area).
void ExpectSameSurface(const TriangleMesh& fine, const TriangleMesh& merged, double size,
                       double relative = 1e-9) {
  EXPECT_NEAR(Area(merged), Area(fine), relative * Area(fine));
  std::mt19937 random(3);
  const double tolerance = 2 * kCoplanarToleranceRatio * size;
  EXPECT_LE(OneSidedDistance(fine, merged, 3, &random), tolerance);
  EXPECT_LE(OneSidedDistance(merged, fine, 40, &random), tolerance);
  EXPECT_NEAR(SignedVolume(merged), SignedVolume(fine), relative * size * size * size);
}

TEST(CoplanarMerge, FineBoxMergesBackToTwelveTriangles) {
  std::vector<Facet> box;
  testing::AddBox(Vec3(-0.5, 0.25, 1), Vec3(1.5, 1.25, 4), &box);
  const TriangleMesh fine = MeshOf(Subdivide(box, 9));
  ASSERT_EQ(fine.triangles.size(), 12u * 81);
  ASSERT_TRUE(IsClosed(fine));
  const TriangleMesh merged = MergeCoplanarTriangles(fine);
  EXPECT_EQ(merged.triangles.size(), 12u);
  EXPECT_EQ(merged.vertices.size(), 8u);  // the corners; points on edges are dropped
  EXPECT_TRUE(IsClosed(merged));
  ExpectSameSurface(fine, merged, 3);
}

TEST(CoplanarMerge, TiltedFloatBoxMergesWithinTheTolerance) {
  // Rotated off every axis and rounded to float, like an STL: points of a face are coplanar only
  // to rounding, which the tolerance covers.
  std::vector<Facet> box;
  testing::AddBox(Vec3(0, 0, 0), Vec3(2, 1, 0.5), &box);
  const TriangleMesh fine = TransformMesh(MeshOf(Subdivide(box, 8)), Vec3::Ones(),
                                          RotationFromRollPitchYaw(0.3, -0.7, 1.1), Vec3(1, 2, 3));
  TriangleMesh rounded = fine;
  for (Vec3& v : rounded.vertices) v = v.cast<float>().cast<double>();
  ASSERT_TRUE(IsClosed(rounded));
  const TriangleMesh merged = MergeCoplanarTriangles(rounded);
  EXPECT_LE(merged.triangles.size(), 24u);  // most faces back to 2
  EXPECT_LT(merged.triangles.size(), rounded.triangles.size() / 10);
  ExpectSameSurface(rounded, merged, 2, kCoplanarToleranceRatio);
}

TEST(CoplanarMerge, WallWithAHoleKeepsItsHole) {
  // A 3 x 3 m square at z = 0 with the middle 1 x 1 m open, each of its 8 quads cut into 2 x 4²
  // triangles: not convex, so it splits into convex pieces.
  std::vector<Facet> quads;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i == 1 && j == 1) continue;
      const Vec3 p(i, j, 0), px(i + 1, j, 0), pxy(i + 1, j + 1, 0), py(i, j + 1, 0);
      quads.push_back({p, px, pxy});
      quads.push_back({p, pxy, py});
    }
  }
  const TriangleMesh fine = MeshOf(Subdivide(quads, 4));
  const TriangleMesh merged = MergeCoplanarTriangles(fine);
  EXPECT_LT(merged.triangles.size(), fine.triangles.size() / 4);
  EXPECT_NEAR(Area(merged), 8, 1e-12);
  ExpectSameSurface(fine, merged, 3);
  // The hole stays open: its points are as far from the merged surface as from the wall's.
  std::mt19937 random(11);
  std::uniform_real_distribution<double> inside(1.05, 1.95);
  for (int s = 0; s < 200; ++s) {
    const Vec3 p(inside(random), inside(random), 0);
    EXPECT_NEAR(SurfaceDistance(p, merged), SurfaceDistance(p, fine), 1e-12);
  }
}

TEST(CoplanarMerge, MinimalMeshesComeBackUnchanged) {
  std::vector<Facet> box;
  testing::AddBox(Vec3(0, 0, 0), Vec3(1, 2, 3), &box);
  const TriangleMesh single = MeshOf(box);
  TriangleMesh merged = MergeCoplanarTriangles(single);
  EXPECT_EQ(merged.vertices, single.vertices);
  EXPECT_EQ(merged.triangles, single.triangles);
  // Every shipped mesh is minimal already: bundled scenarios plan as before.
  for (const auto& entry : std::filesystem::recursive_directory_iterator(testing::ScenarioDir())) {
    if (entry.path().extension() != ".stl") continue;
    const TriangleMesh mesh = LoadTriangleMesh(entry.path().string());
    merged = MergeCoplanarTriangles(mesh);
    EXPECT_EQ(merged.vertices, mesh.vertices) << entry.path();
    EXPECT_EQ(merged.triangles, mesh.triangles) << entry.path();
  }
}

TEST(CoplanarMerge, TwoTrianglesOfOneTriangleBecomeOne) {
  // A triangle split at the middle of an edge: the smallest reduction, 2 -> 1.
  const TriangleMesh split = MeshOf({{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)},
                                     {Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(0, 1, 0)}});
  const TriangleMesh merged = MergeCoplanarTriangles(split);
  ASSERT_EQ(merged.triangles.size(), 1u);
  EXPECT_EQ(merged.vertices.size(), 3u);
  ExpectSameSurface(split, merged, 2);
}

TEST(CoplanarMerge, BumpsStayAsDrawn) {
  // A fine box with a third of its face vertices pushed 1 mm off their face (1000 times the
  // tolerance): what is still flat merges, the bumps stay, the surface is the same.
  std::vector<Facet> box;
  testing::AddBox(Vec3(0, 0, 0), Vec3(1, 1, 1), &box);
  TriangleMesh bumpy = MeshOf(Subdivide(box, 6));
  std::mt19937 random(5);
  std::uniform_int_distribution<int> pick(0, 2);
  std::uniform_real_distribution<double> bump(-1e-3, 1e-3);
  for (Vec3& v : bumpy.vertices) {
    const bool on_face = ((v.array() > 1e-9) && (v.array() < 1 - 1e-9)).count() == 2;
    if (!on_face || pick(random) != 0) continue;
    for (int i = 0; i < 3; ++i) {
      if (v[i] < 1e-9 || v[i] > 1 - 1e-9) v[i] += bump(random);
    }
  }
  ASSERT_TRUE(IsClosed(bumpy));
  const TriangleMesh merged = MergeCoplanarTriangles(bumpy);
  EXPECT_LT(merged.triangles.size(), bumpy.triangles.size());
  ExpectSameSurface(bumpy, merged, 1);
}

// A closed obstacle drawn finely merges back to a closed box, and its inside test (built from the
// merged box) rejects a body within it, as the coarse box's does.
TEST(CoplanarMerge, FineClosedObstacleStillRejectsBodiesInside) {
  testing::TempDir dir("tetherplan_coplanar_inside_");
  std::vector<Facet> box;
  testing::AddBox(Vec3(-1, -1, 0.2), Vec3(1, 1, 2.8), &box);
  testing::WriteBinaryStl(dir.path() / "coarse.stl", box);
  testing::WriteBinaryStl(dir.path() / "fine.stl", Subdivide(box, 7));
  auto scene_of = [&](const std::string& mesh) {
    std::ofstream(dir.path() / (mesh + ".yaml"))
        << "name: inside\nrope_length: 1.2\nuav_radius: 0.08\n"
           "bounds: {min: [-3, -3, 0], max: [3, 3, 3]}\ndistance: [0.3, 1.1]\nobstacles:\n"
           "  - mesh: "
        << mesh << ".stl\nstart: [-2.5, 0, 1.5, 90, 0.7, 0]\ngoal: [2.5, 0, 1.5, 90, 0.7, 0]\n";
    return Scene::Load((dir.path() / (mesh + ".yaml")).string());
  };
  const auto coarse = scene_of("coarse"), fine = scene_of("fine");
  EXPECT_EQ(fine->obstacle_report(0).collision_triangles, 12u);
  EXPECT_EQ(fine->Check(testing::State(0, 0, 1.8, 0, 0.6, 0)), StateRule::kInsideObstacle);
  CollisionScratch a(*coarse), b(*fine);
  std::mt19937 random(9);
  std::uniform_real_distribution<double> x(-3, 3), z(0, 3), yaw(-M_PI, M_PI), d(0.3, 1.1),
      theta(-1, 1);
  int inside = 0;
  for (int s = 0; s < 5000; ++s) {
    const FormationState state =
        testing::StateRad(x(random), x(random), z(random), yaw(random), d(random), theta(random));
    const StateRule expected = coarse->Check(state, &a);
    inside += expected == StateRule::kInsideObstacle;
    EXPECT_EQ(fine->Check(state, &b), expected) << state.transpose();
  }
  EXPECT_GT(inside, 50);
}

// The shipped tunnel re-tessellated (each triangle into k² on its grid, the same geometry)
// merges back to the shipped count, and random states get the same verdicts as on the shipped
// tunnel (whose meshes are minimal, so unmerged) with either checker, except within 1e-6 m of
// contact, where the checkers themselves may differ.
TEST(CoplanarMerge, RetessellatedTunnelChecksLikeTheShippedOne) {
  const std::shared_ptr<const Scene> shipped = Scene::Load(testing::ScenarioFile("tunnel"));
  testing::TempDir dir("tetherplan_coplanar_");
  std::string yaml;
  {
    std::ifstream in(testing::ScenarioFile("tunnel"));
    yaml.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string source = testing::ScenarioDir() + "/tunnel/";
  std::size_t fine_triangles = 0;
  for (const char* name : {"ground.stl", "tunnel.stl"}) {
    const std::vector<Facet> fine = Subdivide(FacetsOf(LoadTriangleMesh(source + name)), 6);
    fine_triangles += fine.size();
    testing::WriteBinaryStl(dir.path() / name, fine);
  }
  std::ofstream(dir.path() / "scenario.yaml") << yaml;
  const std::shared_ptr<const Scene> fine = Scene::Load((dir.path() / "scenario.yaml").string());
  std::size_t checked = 0, shipped_triangles = 0;
  for (int i = 0; i < 2; ++i) {
    checked += fine->obstacle_report(i).collision_triangles;
    shipped_triangles += shipped->obstacle_report(i).collision_triangles;
    EXPECT_TRUE(fine->obstacle_is_closed(i));
  }
  EXPECT_EQ(fine_triangles, 108u * 36);
  EXPECT_EQ(shipped_triangles, 108u);
  EXPECT_EQ(checked, 108u);
  const std::shared_ptr<const Scene> shipped_fcl =
      Scene::Load(testing::ScenarioFile("tunnel"), {}, Checker::kFcl);
  CollisionScratch a(*fine), b(*shipped), c(*shipped_fcl), clearance(*shipped);
  std::mt19937 random(2026);
  std::uniform_real_distribution<double> x(-1.5, 3.5), y(-3, 3), z(0, 3), yaw(-M_PI, M_PI),
      d(0.3, 1.1), theta(-1, 1);
  int collisions = 0, disagreements = 0;
  for (int s = 0; s < 20000; ++s) {
    const FormationState state =
        testing::StateRad(x(random), y(random), z(random), yaw(random), d(random), theta(random));
    const StateRule on_fine = fine->Check(state, &a);
    const StateRule on_shipped = shipped->Check(state, &b);
    const StateRule with_fcl = shipped_fcl->Check(state, &c);
    collisions += on_shipped == StateRule::kCollision;
    if (on_fine != on_shipped || on_fine != with_fcl) {
      ++disagreements;
      EXPECT_LE(std::abs(shipped->Clearance(state, &clearance)), 1e-6) << state.transpose();
    }
  }
  EXPECT_GT(collisions, 1000);  // the states do test the walls
  EXPECT_LE(disagreements, 2);
}

}  // namespace
}  // namespace tetherplan
