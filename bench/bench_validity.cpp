// The cost of one state validity check (Scene::Check) against a bare FCL collide of a fixed
// convex body with the same vertex and face count against the same obstacle BVH, at the same
// random poses: the floor of issue 14 (FCL traversal + narrowphase with the body's bounding
// volume supplied). Target: Check <= 0.5x the bare collide.
//
// Scenes: 0 = synthetic (256 random boxes in one closed mesh, 3072 triangles, written to a
// temporary directory), 1 = scenarios/tunnel, 2 = scenarios/inclined_hole (skipped when the
// scenarios are not there). Check uses each scenario's checker (sat, the default);
// BM_SatVsLibccd prices it against checker: fcl (libccd) on the same states.
// BM_CheckVsCollide interleaves both in batches, so machine noise hits them alike, and reports
// check_ns, collide_ns and their ratio. BM_SceneClearance prices fcl::distance on the same
// states: why MotionChecker certifies margins with grown collides instead of distances.

#include <benchmark/benchmark.h>

#include <fcl/fcl.h>

#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/world/scene.h"
#include "tests/core/test_support.h"

namespace tetherplan {
namespace {

namespace fs = std::filesystem;
using Vec3 = Eigen::Vector3d;

constexpr int kStates = 4096;
constexpr int kBatch = 256;

double ThreadCpuSeconds() {
  timespec now;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return now.tv_sec + 1e-9 * now.tv_nsec;
}

// 256 random boxes (0.1–0.5 m) in [−3, 3]² × [0, 3], as one closed mesh.
std::shared_ptr<const Scene> SyntheticScene() {
  const fs::path dir =
      fs::temp_directory_path() / ("tetherplan_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<testing::Facet> facets;
  for (int b = 0; b < 256; ++b) {
    const Vec3 size(0.1 + 0.4 * unit(rng), 0.1 + 0.4 * unit(rng), 0.1 + 0.4 * unit(rng));
    const Vec3 lo(-3 + 6 * unit(rng), -3 + 6 * unit(rng), 3 * unit(rng));
    const Vec3 hi = lo + size;
    testing::AddBox(lo, hi, &facets);
  }
  const fs::path stl = dir / "boxes.stl";
  testing::WriteBinaryStl(stl, facets, "tetherplan bench_validity");
  Scenario s;
  s.name = "synthetic_boxes";
  s.bounds_min_m = Vec3(-3, -3, 0);
  s.bounds_max_m = Vec3(3, 3, 3);
  s.start = FormationState::Zero();
  s.start[kDistance] = 0.6;
  s.goal = s.start;
  ObstacleSpec o;
  o.mesh_path = stl.string();
  s.obstacles.push_back(o);
  auto scene = std::make_shared<const Scene>(s);
  std::error_code ec;
  fs::remove_all(dir, ec);
  return scene;
}

// A scenario of the repository (scenarios/<name>), found from this source file's location.
std::shared_ptr<const Scene> ShippedScene(const std::string& name) {
  const fs::path path =
      fs::path(__FILE__).parent_path().parent_path() / "scenarios" / name / "scenario.yaml";
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return nullptr;
  return Scene::Load(path.string());
}

struct Workload {
  std::shared_ptr<const Scene> scene;      // its scenario's checker: sat, the default
  std::shared_ptr<const Scene> fcl_scene;  // the same with checker: fcl (shipped scenes only)
  std::vector<FormationState> states;
  // The bare-collide side: a fixed Convex with the body's vertex/face counts, the same BVH.
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSS<double>>> obstacles;
  std::unique_ptr<fcl::CollisionObject<double>> obstacle_object;
  std::shared_ptr<fcl::Convex<double>> convex;
  std::unique_ptr<fcl::CollisionObject<double>> body_object;
  int triangles = 0;
};

Workload* GetWorkload(int which) {
  static std::unique_ptr<Workload> cache[3];
  if (cache[which]) return cache[which].get();
  auto w = std::make_unique<Workload>();
  w->scene = which == 0   ? SyntheticScene()
             : which == 1 ? ShippedScene("tunnel")
                          : ShippedScene("inclined_hole");
  if (!w->scene) return nullptr;
  const Scenario& sc = w->scene->scenario();
  if (which != 0) {  // the synthetic scene's mesh file is gone already
    Scenario with_fcl = sc;
    with_fcl.checker = Checker::kFcl;
    w->fcl_scene = std::make_shared<const Scene>(with_fcl);
  }

  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int i = 0; i < kStates; ++i) {
    FormationState s;
    for (int k = 0; k < 3; ++k)
      s[k] = sc.bounds_min_m[k] + (sc.bounds_max_m[k] - sc.bounds_min_m[k]) * unit(rng);
    s[kYaw] = -M_PI + 2 * M_PI * unit(rng);
    s[kDistance] = sc.limits.distance_min_m +
                   (sc.limits.distance_max_m - sc.limits.distance_min_m) * unit(rng);
    s[kTheta] =
        sc.limits.theta_min_rad + (sc.limits.theta_max_rad - sc.limits.theta_min_rad) * unit(rng);
    w->states.push_back(s);
  }

  std::vector<fcl::Vector3<double>> vertices;
  std::vector<fcl::Triangle> triangles;
  for (const TriangleMesh& mesh : w->scene->obstacle_meshes()) {
    const int base = static_cast<int>(vertices.size());
    for (const Vec3& v : mesh.vertices) vertices.push_back(v);
    for (const Eigen::Vector3i& t : mesh.triangles)
      triangles.emplace_back(base + t[0], base + t[1], base + t[2]);
  }
  w->triangles = static_cast<int>(triangles.size());
  w->obstacles = std::make_shared<fcl::BVHModel<fcl::OBBRSS<double>>>();
  w->obstacles->beginModel(triangles.size(), vertices.size());
  w->obstacles->addSubModel(vertices, triangles);
  w->obstacles->endModel();
  w->obstacle_object = std::make_unique<fcl::CollisionObject<double>>(w->obstacles);

  const BodyBuilder& body = w->scene->body();
  FormationState reference = FormationState::Zero();
  reference[kDistance] = 0.5 * (sc.limits.distance_min_m + sc.limits.distance_max_m);
  auto body_vertices = std::make_shared<std::vector<fcl::Vector3<double>>>(body.vertex_count());
  body.Vertices(reference, body_vertices->data());
  auto faces = std::make_shared<std::vector<int>>();
  for (const Eigen::Vector3i& t : body.triangles())
    faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  w->convex = std::make_shared<fcl::Convex<double>>(body_vertices, body.triangle_count(), faces);
  w->convex->computeLocalAABB();
  w->body_object = std::make_unique<fcl::CollisionObject<double>>(w->convex);
  cache[which] = std::move(w);
  return cache[which].get();
}

// One bare collide at the pose (centre, yaw) of `s`; true on contact.
bool BareCollide(Workload& w, const FormationState& s, fcl::CollisionRequest<double>& request,
                 fcl::CollisionResult<double>& result) {
  fcl::Transform3<double> pose = fcl::Transform3<double>::Identity();
  pose.linear() = Eigen::AngleAxisd(s[kYaw], Vec3::UnitZ()).toRotationMatrix();
  pose.translation() = s.head<3>();
  w.body_object->setTransform(pose);
  w.body_object->computeAABB();
  result.clear();
  fcl::collide(w.body_object.get(), w.obstacle_object.get(), request, result);
  return result.isCollision();
}

fcl::CollisionRequest<double> Request() {
  fcl::CollisionRequest<double> request;
  request.num_max_contacts = 1;
  request.enable_contact = false;
  return request;
}

// The workload of state.range(0), or nullptr after marking the benchmark skipped.
Workload* WorkloadOrSkip(benchmark::State& state) {
  Workload* w = GetWorkload(static_cast<int>(state.range(0)));
  if (!w) state.SkipWithError("scenarios/ not found");
  return w;
}

void Label(benchmark::State& state, const Workload& w) {
  state.SetLabel(w.scene->scenario().name + " (" + std::to_string(w.triangles) + " triangles)");
}

void BM_SceneCheck(benchmark::State& state) {
  Workload* w = WorkloadOrSkip(state);
  if (!w) return;
  CollisionScratch scratch(*w->scene);
  size_t i = 0;
  long invalid = 0, total = 0;
  for (auto _ : state) {
    const StateRule rule = w->scene->Check(w->states[i], &scratch);
    benchmark::DoNotOptimize(rule);
    invalid += rule != StateRule::kValid;
    ++total;
    i = (i + 1) % w->states.size();
  }
  state.counters["invalid_fraction"] = double(invalid) / double(total);
  Label(state, *w);
}

void BM_BareCollide(benchmark::State& state) {
  Workload* w = WorkloadOrSkip(state);
  if (!w) return;
  fcl::CollisionRequest<double> request = Request();
  fcl::CollisionResult<double> result;
  size_t i = 0;
  long hits = 0, total = 0;
  for (auto _ : state) {
    const bool hit = BareCollide(*w, w->states[i], request, result);
    benchmark::DoNotOptimize(hit);
    hits += hit;
    ++total;
    i = (i + 1) % w->states.size();
  }
  state.counters["invalid_fraction"] = double(hits) / double(total);
  Label(state, *w);
}

// Interleaved batches of kBatch states each: Check, then bare collide on the same states.
void BM_CheckVsCollide(benchmark::State& state) {
  Workload* w = WorkloadOrSkip(state);
  if (!w) return;
  CollisionScratch scratch(*w->scene);
  fcl::CollisionRequest<double> request = Request();
  fcl::CollisionResult<double> result;
  double check_s = 0, collide_s = 0;
  long count = 0;
  size_t offset = 0;
  for (auto _ : state) {
    const double t0 = ThreadCpuSeconds();
    for (int k = 0; k < kBatch; ++k) {
      benchmark::DoNotOptimize(
          w->scene->Check(w->states[(offset + k) % w->states.size()], &scratch));
    }
    const double t1 = ThreadCpuSeconds();
    for (int k = 0; k < kBatch; ++k) {
      benchmark::DoNotOptimize(
          BareCollide(*w, w->states[(offset + k) % w->states.size()], request, result));
    }
    const double t2 = ThreadCpuSeconds();
    check_s += t1 - t0;
    collide_s += t2 - t1;
    count += kBatch;
    offset = (offset + kBatch) % w->states.size();
  }
  state.counters["check_ns"] = 1e9 * check_s / double(count);
  state.counters["collide_ns"] = 1e9 * collide_s / double(count);
  state.counters["ratio"] = check_s / collide_s;
  Label(state, *w);
}

// Scene::Check with checker: sat and checker: fcl (libccd) on the same states, in interleaved
// batches: sat_ns, libccd_ns and their ratio (below 1: the SAT is faster).
void BM_SatVsLibccd(benchmark::State& state) {
  Workload* w = WorkloadOrSkip(state);
  if (!w) return;
  CollisionScratch sat_scratch(*w->scene), fcl_scratch(*w->fcl_scene);
  double sat_s = 0, libccd_s = 0;
  long count = 0, disagreements = 0;
  size_t offset = 0;
  for (auto _ : state) {
    const double t0 = ThreadCpuSeconds();
    for (int k = 0; k < kBatch; ++k) {
      benchmark::DoNotOptimize(
          w->scene->Check(w->states[(offset + k) % w->states.size()], &sat_scratch));
    }
    const double t1 = ThreadCpuSeconds();
    for (int k = 0; k < kBatch; ++k) {
      benchmark::DoNotOptimize(
          w->fcl_scene->Check(w->states[(offset + k) % w->states.size()], &fcl_scratch));
    }
    const double t2 = ThreadCpuSeconds();
    sat_s += t1 - t0;
    libccd_s += t2 - t1;
    count += kBatch;
    offset = (offset + kBatch) % w->states.size();
  }
  // Outside the timed batches: both decide the sample alike (random states are rarely within
  // 1e-6 m of contact).
  for (const FormationState& s : w->states) {
    disagreements += w->scene->Check(s, &sat_scratch) != w->fcl_scene->Check(s, &fcl_scratch);
  }
  state.counters["sat_ns"] = 1e9 * sat_s / double(count);
  state.counters["libccd_ns"] = 1e9 * libccd_s / double(count);
  state.counters["ratio"] = sat_s / libccd_s;
  state.counters["disagreements"] = double(disagreements);
  Label(state, *w);
}

// Scene::Clearance (fcl::distance) on the same states: the price of a certified free radius.
void BM_SceneClearance(benchmark::State& state) {
  Workload* w = WorkloadOrSkip(state);
  if (!w) return;
  CollisionScratch scratch(*w->scene);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(w->scene->Clearance(w->states[i], &scratch));
    i = (i + 1) % w->states.size();
  }
  Label(state, *w);
}

BENCHMARK(BM_SceneCheck)->Arg(0)->Arg(1);
BENCHMARK(BM_SceneClearance)->Arg(0)->Arg(1);
BENCHMARK(BM_BareCollide)->Arg(0)->Arg(1);
BENCHMARK(BM_CheckVsCollide)->Arg(0)->Arg(1)->Arg(2);
BENCHMARK(BM_SatVsLibccd)->Arg(1)->Arg(2);

}  // namespace
}  // namespace tetherplan

BENCHMARK_MAIN();
