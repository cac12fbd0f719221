// Planning end to end (PlanFormationPath: search, simplification, dense re-check) with rrt over
// seeds 1–100 of a scenario, as issue 14's targets state it: the median and p90 of each
// request's CPU time (this thread's, so that the other engineers' load on this shared machine
// counts less) and of its planning (search) time, in ms. One benchmark iteration plans all
// seeds; TETHERPLAN_BENCH_SEEDS overrides their count.
//
//   build/bench_planning --benchmark_filter=Rrt/tunnel
//
// BM_Nearest/{0: GNAT, 1: FlatNearest}/n: one nearest-neighbour query among n uniform states of
// the tunnel's FormationSpace (what RRT asks once per iteration), CPU time.
//
// BM_RrtThreads races `threads` planners per request (PlanRequest::threads) and reports wall
// times instead: the other threads' CPU time is not this thread's.

#include <benchmark/benchmark.h>

#include <ompl/base/ScopedState.h>
#include <ompl/base/StateSampler.h>
#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "core/planning/flat_nearest.h"
#include "core/planning/formation_planner.h"
#include "core/planning/formation_space.h"
#include "core/world/scene.h"
#include "tests/core/test_support.h"

namespace tetherplan {
namespace {

const char* const kScenes[] = {"tunnel", "inclined_hole", "corridor_turn", "sag_gap", "yaw_slot"};

double ThreadCpuSeconds() {
  timespec now;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return now.tv_sec + 1e-9 * now.tv_nsec;
}

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int SeedCount() {
  const char* text = std::getenv("TETHERPLAN_BENCH_SEEDS");
  return text != nullptr ? std::max(1, std::atoi(text)) : 100;
}

/// The q-quantile (nearest rank) of `values`, in ms.
double QuantileMs(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  const size_t rank = static_cast<size_t>(q * static_cast<double>(values.size() - 1) + 0.5);
  return 1e3 * values[rank];
}

/// Plans every seed once per iteration; reports quantiles of the request time (`wall`: wall
/// clock, else this thread's CPU time) and of the search time, and the requests solved.
void RunSeeds(benchmark::State& state, int threads, bool wall) {
  const std::string name = kScenes[state.range(0)];
  const std::shared_ptr<const Scene> scene = Scene::Load(testing::ScenarioFile(name));
  state.SetLabel(name);
  PlanRequest request = RequestFromScenario(scene->scenario());
  request.algorithm = "rrt";
  request.threads = threads;
  const int seeds = SeedCount();
  std::vector<double> total, search, queries;
  long solved = 0;
  for (auto _ : state) {
    for (int seed = 1; seed <= seeds; ++seed) {
      request.seed = static_cast<std::uint32_t>(seed);
      const double t0 = wall ? WallSeconds() : ThreadCpuSeconds();
      const PlanResult result = PlanFormationPath(*scene, request);
      total.push_back((wall ? WallSeconds() : ThreadCpuSeconds()) - t0);
      search.push_back(result.stats.planning_time_s);
      queries.push_back(static_cast<double>(result.stats.search_checks));
      solved += result.status == PlanStatus::kSolved;
    }
  }
  state.counters["median_ms"] = QuantileMs(total, 0.5);
  state.counters["p90_ms"] = QuantileMs(total, 0.9);
  state.counters["p90/median"] = QuantileMs(total, 0.9) / QuantileMs(total, 0.5);
  state.counters["search_median_ms"] = QuantileMs(search, 0.5);
  // The search's queries (the winner's, when raced): the load-independent measure of its work.
  state.counters["queries_median"] = 1e-3 * QuantileMs(queries, 0.5);
  state.counters["queries_p90/median"] = QuantileMs(queries, 0.9) / QuantileMs(queries, 0.5);
  state.counters["solved"] = static_cast<double>(solved) / static_cast<double>(total.size());
}

void BM_Rrt(benchmark::State& state) { RunSeeds(state, 1, false); }

void BM_RrtThreads(benchmark::State& state) {
  RunSeeds(state, static_cast<int>(state.range(1)), true);
}

/// A tree node as the planners' Motion: the nearest-neighbour structures read `state`.
struct Node {
  ompl::base::State* state;
};

void BM_Nearest(benchmark::State& state) {
  const std::shared_ptr<const Scene> scene = Scene::Load(testing::ScenarioFile("tunnel"));
  const auto space = std::make_shared<FormationSpace>(SpaceParamsFor(scene->scenario(), 0.01, 1));
  const ompl::base::StateSamplerPtr sampler = space->allocDefaultStateSampler();
  std::unique_ptr<ompl::NearestNeighbors<Node*>> nn;
  if (state.range(0) == 0) {
    nn = std::make_unique<ompl::NearestNeighborsGNATNoThreadSafety<Node*>>();
  } else {
    nn = std::make_unique<FlatNearest<Node*>>(space->metric());
  }
  nn->setDistanceFunction([&](Node* a, Node* b) { return space->distance(a->state, b->state); });
  std::vector<Node> nodes(static_cast<size_t>(state.range(1)) + 256);
  for (Node& node : nodes) {
    node.state = space->allocState();
    sampler->sampleUniform(node.state);
  }
  for (size_t i = 256; i < nodes.size(); ++i) nn->add(&nodes[i]);
  size_t query = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(nn->nearest(&nodes[query]));
    query = (query + 1) % 256;
  }
  for (Node& node : nodes) space->freeState(node.state);
}

BENCHMARK(BM_Nearest)->ArgsProduct({{0, 1}, {1000, 3000, 10000}});
BENCHMARK(BM_Rrt)->DenseRange(0, 4)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RrtThreads)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {1, 2}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace tetherplan

BENCHMARK_MAIN();
