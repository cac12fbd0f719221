// libFuzzer target: bytes as an obstacle mesh file, named as assimp would pick its reader from
// the extension: ".stl" when the bytes start with "solid" (ASCII STL) or with none of the
// letters an OBJ statement starts with (binary STL), ".obj" otherwise. The mesh is loaded as the
// one obstacle of a fixed small scenario whose bounds surround it (at most 20 m across), then a
// few hundred fixed-seed states are checked and a short fixed-seed plan runs under a budget of
// collision queries (PlanRequest::max_checks), so that every input ends after a bounded number
// of queries: a narrowphase that does not end shows as a libFuzzer timeout (-timeout). Bad input
// may only get a ScenarioError or a std::invalid_argument (fuzz_support.h). Seeds: the STL
// files of scenarios/ and tests/fuzz/corpus/mesh/ (scripts/fuzz.sh).

#include "core/planning/formation_planner.h"
#include "core/world/scenario.h"
#include "core/world/scene.h"
#include "tests/fuzz/fuzz_support.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

namespace {

using tetherplan::FormationState;

constexpr int kStateChecks = 200;
constexpr long kPlanChecks = 40;
constexpr double kMaxHalfExtentM = 10;

const char* Extension(const uint8_t* data, size_t size) {
  if (size >= 5 && std::memcmp(data, "solid", 5) == 0) return ".stl";
  if (size > 0 && std::strchr("#vfogmu", data[0]) != nullptr && data[0] != '\0') return ".obj";
  return ".stl";
}

// A small scenario around the box [lo, hi] (grown by 2 m, at most kMaxHalfExtentM on either side
// of its centre, within the coordinate range, at least 4 m across), with `mesh_path` as its one
// obstacle.
tetherplan::Scenario ScenarioAround(const std::string& mesh_path, Eigen::Vector3d lo,
                                    Eigen::Vector3d hi) {
  namespace r = tetherplan::scenario_range;
  tetherplan::Scenario s;
  s.name = "fuzz_mesh";
  s.rope_length_m = 1.2;
  s.body.uav_radius_m = 0.08;
  s.limits.distance_min_m = 0.3;
  s.limits.distance_max_m = 1.1;
  const double edge = r::kMaxCoordinateM - 1;
  for (int a = 0; a < 3; ++a) {
    const double centre = 0.5 * (lo[a] + hi[a]);
    const double half = std::clamp(0.5 * (hi[a] - lo[a]), 0.0, kMaxHalfExtentM) + 2;
    s.bounds_min_m[a] = std::clamp(centre - half, -edge, edge - 4);
    s.bounds_max_m[a] = std::clamp(centre + half, s.bounds_min_m[a] + 4, edge);
  }
  s.obstacles.push_back(tetherplan::ObstacleSpec{mesh_path});
  // Start and goal 3 m apart across the middle, so that the plan (and the dense re-check of
  // its path) stays short whatever the bounds.
  const Eigen::Vector3d middle = 0.5 * (s.bounds_min_m + s.bounds_max_m);
  s.start << middle - Eigen::Vector3d(1.5, 0, 0), 0, 0.7, 0;
  s.goal << middle + Eigen::Vector3d(1.5, 0, 0), 0, 0.7, 0;
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tetherplan;
  const std::string path =
      fuzz::WriteScratchFile(std::string("mesh") + Extension(data, size), data, size);
  // The mesh as read, for the box the scenario surrounds; a file that does not load is
  // reported as the scene would report it.
  TriangleMesh file;
  try {
    file = LoadTriangleMesh(path);
  } catch (const std::runtime_error&) {
    fuzz::ExpectOnlyInputErrors("Scene", [&] {
      Scene(ScenarioAround(path, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()));
    });
    return 0;
  }
  Eigen::Vector3d lo = file.vertices.front(), hi = lo;
  for (const Eigen::Vector3d& v : file.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Scenario scenario = ScenarioAround(path, lo, hi);
  fuzz::ExpectOnlyInputErrors("Scene and checks", [&] {
    const Scene scene(scenario);
    CollisionScratch scratch(scene);
    std::mt19937 random(1);
    std::uniform_real_distribution<double> unit(0, 1);
    for (int i = 0; i < kStateChecks; ++i) {
      FormationState state;
      for (int a = 0; a < 3; ++a) {
        state[a] = scenario.bounds_min_m[a] +
                   unit(random) * (scenario.bounds_max_m[a] - scenario.bounds_min_m[a]);
      }
      state[kYaw] = (2 * unit(random) - 1) * M_PI;
      state[kDistance] = 0.3 + 0.8 * unit(random);
      state[kTheta] = (2 * unit(random) - 1) * M_PI / 3;
      scene.Check(state, &scratch);
    }
    PlanRequest request;
    request.algorithm = "rrtconnect";
    request.seed = 1;
    request.simplify = false;
    request.time_limit_s = 3600;  // never reached: the check budget ends the search
    request.max_checks = kPlanChecks;
    PlanFormationPath(scene, request);
  });
  return 0;
}
