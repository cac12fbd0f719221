// Where the time of loading a big mesh goes (issue 9: a 2-million-triangle binary STL loads,
// file to scene ready to check, in <= 5 s and <= 1 GB). Each stage of Scene::Load on a finely
// tessellated closed wall (bench/mesh_load_bench.py's geometry; --triangles there, Arg here in
// thousands of triangles), one iteration each: the assimp read and weld (LoadTriangleMesh),
// placing, the closedness check, the inside-test grid, dropping degenerate triangles, the BVH as
// FCL builds it and as BuildObstacleBvh does, and the whole Scene::Load. Peak memory: run
// bench/mesh_load_bench.py (a fresh process under /usr/bin/time -v). BM_TunnelDistance prices
// the BVH's looser RSS for distance queries. BM_MergeCoplanar times MergeCoplanarTriangles, and
// BM_TunnelNarrowphaseCalls counts narrowphase calls per state on the re-tessellated tunnel.
//
//   build/bench_mesh_load --benchmark_filter='/2000'

#include <benchmark/benchmark.h>

#include <fcl/fcl.h>
#include <fcl/narrowphase/detail/gjk_solver_libccd.h>
#include <fcl/narrowphase/detail/traversal/collision/mesh_shape_collision_traversal_node.h>
#include <fcl/narrowphase/detail/traversal/collision_node.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/geometry/coplanar_merge.h"
#include "core/geometry/point_in_mesh.h"
#include "core/geometry/triangle_mesh.h"
#include "core/world/obstacle_bvh.h"
#include "core/world/scene.h"
#include "tests/core/test_support.h"

namespace tetherplan {
namespace {

using Vec3 = Eigen::Vector3d;
using testing::Facet;

// The box [lo, hi] with each face an n x n grid of quads, outward: 12 n² triangles.
std::vector<Facet> GridBox(const Vec3& lo, const Vec3& hi, int n) {
  std::vector<Facet> facets;
  facets.reserve(12 * static_cast<size_t>(n) * n);
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;  // (a, b, axis) right-handed
    for (const bool high : {true, false}) {
      auto point = [&](int i, int j) {
        Vec3 p;
        p[axis] = high ? hi[axis] : lo[axis];
        p[a] = lo[a] + (hi[a] - lo[a]) * i / n;
        p[b] = lo[b] + (hi[b] - lo[b]) * j / n;
        return p;
      };
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          Facet f1{point(i, j), point(i + 1, j), point(i + 1, j + 1)};
          Facet f2{point(i, j), point(i + 1, j + 1), point(i, j + 1)};
          if (!high) {
            std::swap(f1[1], f1[2]);
            std::swap(f2[1], f2[2]);
          }
          facets.push_back(f1);
          facets.push_back(f2);
        }
      }
    }
  }
  return facets;
}

// The wall STL and a scenario naming it, written once per size.
struct Files {
  std::string stl, yaml;
};

const Files& FilesFor(int thousand_triangles) {
  static testing::TempDir dir("tetherplan_bench_mesh_");
  static std::map<int, Files> files;
  auto found = files.find(thousand_triangles);
  if (found != files.end()) return found->second;
  const int n = static_cast<int>(std::ceil(std::sqrt(thousand_triangles * 1000.0 / 12)));
  Files f{(dir.path() / ("wall" + std::to_string(n) + ".stl")).string(),
          (dir.path() / ("wall" + std::to_string(n) + ".yaml")).string()};
  testing::WriteBinaryStl(f.stl, GridBox(Vec3(0.9, -3, 0), Vec3(1.1, 3, 3), n));
  std::ofstream(f.yaml) << "name: bench\nrope_length: 1.2\nuav_radius: 0.08\n"
                           "bounds: {min: [-1.5, -3.0, 0.0], max: [3.5, 3.0, 3.0]}\n"
                           "distance: [0.3, 1.1]\nobstacles:\n  - mesh: "
                        << f.stl
                        << "\nstart: [-1.0, 1.2, 1.9, 90, 0.7, 0]\n"
                           "goal: [3.0, -1.2, 0.8, 90, 0.7, 0]\n";
  return files.emplace(thousand_triangles, f).first->second;
}

void Once(benchmark::State& state, const TriangleMesh& mesh) {
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
  state.counters["vertices"] = static_cast<double>(mesh.vertices.size());
}

void BM_LoadTriangleMesh(benchmark::State& state) {
  const Files& f = FilesFor(static_cast<int>(state.range(0)));
  TriangleMesh mesh;
  for (auto _ : state) mesh = LoadTriangleMesh(f.stl);
  Once(state, mesh);
}

void BM_Place(benchmark::State& state) {
  const TriangleMesh file = LoadTriangleMesh(FilesFor(static_cast<int>(state.range(0))).stl);
  const Eigen::Matrix3d rotation = RotationFromRollPitchYaw(0, 0, 0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(TransformMesh(file, Vec3::Ones(), rotation, Vec3::Zero()));
  }
}

void BM_IsClosed(benchmark::State& state) {
  const TriangleMesh mesh = LoadTriangleMesh(FilesFor(static_cast<int>(state.range(0))).stl);
  for (auto _ : state) benchmark::DoNotOptimize(IsClosed(mesh));
}

void BM_PointInMesh(benchmark::State& state) {
  const TriangleMesh mesh = LoadTriangleMesh(FilesFor(static_cast<int>(state.range(0))).stl);
  for (auto _ : state) PointInMesh inside(mesh);
}

void BM_DropDegenerate(benchmark::State& state) {
  const TriangleMesh mesh = LoadTriangleMesh(FilesFor(static_cast<int>(state.range(0))).stl);
  for (auto _ : state) {
    state.PauseTiming();
    TriangleMesh copy = mesh;
    state.ResumeTiming();
    benchmark::DoNotOptimize(DropDegenerateTriangles(&copy));
  }
}

void BM_MergeCoplanar(benchmark::State& state) {
  const TriangleMesh mesh = LoadTriangleMesh(FilesFor(static_cast<int>(state.range(0))).stl);
  TriangleMesh merged;
  for (auto _ : state) merged = MergeCoplanarTriangles(mesh);
  state.counters["merged_triangles"] = static_cast<double>(merged.triangles.size());
}

void BM_BvhFcl(benchmark::State& state) {
  const TriangleMesh mesh = LoadTriangleMesh(FilesFor(static_cast<int>(state.range(0))).stl);
  std::vector<fcl::Triangle> triangles;
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  for (auto _ : state) {
    fcl::BVHModel<fcl::OBBRSS<double>> model;
    model.beginModel(static_cast<int>(triangles.size()), static_cast<int>(mesh.vertices.size()));
    model.addSubModel(mesh.vertices, triangles);
    model.endModel();
  }
}

void BM_BvhOurs(benchmark::State& state) {
  const std::vector<TriangleMesh> meshes = {
      LoadTriangleMesh(FilesFor(static_cast<int>(state.range(0))).stl)};
  for (auto _ : state) benchmark::DoNotOptimize(BuildObstacleBvh(meshes));
}

void BM_SceneLoad(benchmark::State& state) {
  const Files& f = FilesFor(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(Scene::Load(f.yaml));
}

// fcl::distance of a body-sized box at fixed random poses in the tunnel against the BVH of FCL's
// own build (Arg 0) and BuildObstacleBvh's (Arg 1): the looser RSS of the latter costs distance
// queries (Scene::Clearance) this much; the answers are the same (test_obstacle_bvh).
void BM_TunnelDistance(benchmark::State& state) {
  const std::vector<TriangleMesh> meshes =
      Scene::Load(testing::ScenarioFile("tunnel"))->obstacle_meshes();
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSS<double>>> model;
  if (state.range(0) == 1) {
    model = BuildObstacleBvh(meshes);
  } else {
    std::vector<Vec3> vertices;
    std::vector<fcl::Triangle> triangles;
    for (const TriangleMesh& mesh : meshes) {
      const int base = static_cast<int>(vertices.size());
      vertices.insert(vertices.end(), mesh.vertices.begin(), mesh.vertices.end());
      for (const Eigen::Vector3i& t : mesh.triangles) {
        triangles.emplace_back(base + t[0], base + t[1], base + t[2]);
      }
    }
    model = std::make_shared<fcl::BVHModel<fcl::OBBRSS<double>>>();
    model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
    model->addSubModel(vertices, triangles);
    model->endModel();
  }
  fcl::CollisionObject<double> obstacles(model);
  auto box = std::make_shared<fcl::Box<double>>(0.9, 0.16, 0.5);
  std::mt19937 random(5);
  std::uniform_real_distribution<double> x(-1.5, 3.5), y(-3, 3), z(0.2, 2.8), yaw(-M_PI, M_PI);
  std::vector<fcl::Transform3<double>> poses(256, fcl::Transform3<double>::Identity());
  for (auto& pose : poses) {
    pose.translation() = Vec3(x(random), y(random), z(random));
    pose.linear() = RotationFromRollPitchYaw(0, 0, yaw(random));
  }
  std::size_t k = 0;
  for (auto _ : state) {
    fcl::CollisionObject<double> body(box, poses[k++ % poses.size()]);
    fcl::DistanceRequest<double> request;
    fcl::DistanceResult<double> result;
    fcl::distance(&obstacles, &body, request, result);
    benchmark::DoNotOptimize(result.min_distance);
  }
}
BENCHMARK(BM_TunnelDistance)->Arg(0)->Arg(1);

// The shipped tunnel with each triangle cut into k² on its barycentric grid (Arg 0: k), as
// bench/mesh_size_bench.py writes it, and the FCL leaf tests (narrowphase calls) per random
// state against its BVH unmerged (Arg 1: 0) or merged (1): the traversal Scene::Check runs, with
// FCL's own fit of the body's bounding volume and its libccd narrowphase, stopping at the first
// contact. Random states as in mesh_size_bench.py, those that pass CheckRules. Time per state.
void BM_TunnelNarrowphaseCalls(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const std::shared_ptr<const Scene> scene = Scene::Load(testing::ScenarioFile("tunnel"));
  static testing::TempDir dir("tetherplan_bench_tunnel_");
  std::vector<TriangleMesh> meshes;
  for (const TriangleMesh& mesh : scene->obstacle_meshes()) {
    std::vector<Facet> fine;
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
      auto point = [&](int i, int j) {
        Vec3 p;
        for (int m = 0; m < 3; ++m) p[m] = ((a[m] * (k - i - j) + b[m] * i) + c[m] * j) / k;
        return p;
      };
      for (int i = 0; i < k; ++i) {
        for (int j = 0; i + j < k; ++j) {
          fine.push_back({point(i, j), point(i + 1, j), point(i, j + 1)});
          if (i + j <= k - 2)
            fine.push_back({point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)});
        }
      }
    }
    const std::string stl = (dir.path() / "fine.stl").string();
    testing::WriteBinaryStl(stl, fine);
    TriangleMesh loaded = LoadTriangleMesh(stl);
    meshes.push_back(state.range(1) != 0 ? MergeCoplanarTriangles(loaded) : loaded);
  }
  const auto obstacles = BuildObstacleBvh(meshes);
  const BodyBuilder& body = scene->body();
  auto vertices = std::make_shared<std::vector<Vec3>>(body.vertex_count());
  auto faces = std::make_shared<std::vector<int>>();
  for (const Eigen::Vector3i& t : body.triangles())
    faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  std::mt19937 random(7);
  std::uniform_real_distribution<double> x(-1.5, 3.5), y(-3, 3), z(0, 3), yaw(-M_PI, M_PI),
      d(0.3, 1.1), theta(-1, 1);
  std::vector<FormationState> states;
  while (states.size() < 4096) {
    const FormationState s =
        testing::StateRad(x(random), y(random), z(random), yaw(random), d(random), theta(random));
    if (scene->CheckRules(s) == StateRule::kValid) states.push_back(s);
  }
  fcl::detail::GJKSolver_libccd<double> solver;
  fcl::CollisionRequest<double> request;
  long leaf_tests = 0, queries = 0;
  for (auto _ : state) {
    const FormationState& s = states[queries++ % states.size()];
    if (body.Vertices(s, vertices->data()) != CatenaryError::kOk) continue;
    const fcl::Convex<double> convex(vertices, body.triangle_count(), faces);
    fcl::detail::MeshShapeCollisionTraversalNodeOBBRSS<fcl::Convex<double>,
                                                       fcl::detail::GJKSolver_libccd<double>>
        node;
    fcl::CollisionResult<double> result;
    node.model1 = obstacles.get();
    node.tf1 = fcl::Transform3<double>::Identity();
    node.model2 = &convex;
    node.tf2 = fcl::Transform3<double>::Identity();
    node.nsolver = &solver;
    fcl::computeBV(convex, node.tf2, node.model2_bv);
    node.vertices = obstacles->vertices;
    node.tri_indices = obstacles->tri_indices;
    node.request = request;
    node.result = &result;
    node.enable_statistics = true;
    fcl::detail::collide(&node);
    leaf_tests += node.num_leaf_tests;
  }
  state.counters["triangles"] = static_cast<double>(obstacles->num_tris);
  state.counters["narrowphase_per_state"] =
      static_cast<double>(leaf_tests) / static_cast<double>(std::max(1L, queries));
}
BENCHMARK(BM_TunnelNarrowphaseCalls)
    ->Args({1, 0})
    ->Args({96, 0})
    ->Args({96, 1})
    ->Unit(benchmark::kMicrosecond);

#define MESH_BENCH(name) \
  BENCHMARK(name)->Arg(200)->Arg(2000)->Iterations(1)->Unit(benchmark::kMillisecond)
MESH_BENCH(BM_LoadTriangleMesh);
MESH_BENCH(BM_Place);
MESH_BENCH(BM_IsClosed);
MESH_BENCH(BM_PointInMesh);
MESH_BENCH(BM_DropDegenerate);
MESH_BENCH(BM_MergeCoplanar);
MESH_BENCH(BM_BvhFcl);
MESH_BENCH(BM_BvhOurs);
MESH_BENCH(BM_SceneLoad);
#undef MESH_BENCH

}  // namespace
}  // namespace tetherplan

BENCHMARK_MAIN();
