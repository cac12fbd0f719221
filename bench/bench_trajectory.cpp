// Speed of trajectory generation and of the follower's time recovery.
// Targets: MinimumSnap with 50 waypoints <= 1 ms; SyncFollower::Lookup <= 10 µs.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/execution/sync.h"
#include "core/execution/trajectory.h"

namespace tetherplan {
namespace {

std::vector<Eigen::Vector3d> Waypoints(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  std::vector<Eigen::Vector3d> w(n);
  for (auto& p : w) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return w;
}

// UAV2 a rope length from UAV1 with some independent motion.
std::vector<Eigen::Vector3d> Partner(const std::vector<Eigen::Vector3d>& w1, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> jitter(0.0, 0.3);
  std::vector<Eigen::Vector3d> w2 = w1;
  for (auto& p : w2) p += Eigen::Vector3d(1.5 + jitter(rng), jitter(rng), jitter(rng));
  return w2;
}

void BM_MinimumSnap(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto w = Waypoints(n, 1);
  const auto d = AllocateDurations({w}, {});
  for (auto _ : state) benchmark::DoNotOptimize(MinimumSnap(w, d));
}
BENCHMARK(BM_MinimumSnap)->Arg(5)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);

void BM_PlanSynchronized(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto w1 = Waypoints(n, 2);
  const std::vector<std::vector<Eigen::Vector3d>> sets{w1, Partner(w1, 3)};
  for (auto _ : state) benchmark::DoNotOptimize(PlanSynchronized(sets, {}));
}
BENCHMARK(BM_PlanSynchronized)->Arg(50)->Unit(benchmark::kMicrosecond);

void BM_Evaluate(benchmark::State& state) {
  const auto p = MinimumSnap(Waypoints(50, 4), AllocateDurations({Waypoints(50, 4)}, {}));
  const double step = p.duration_s() / 997.0;
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(p.Evaluate(t, static_cast<int>(state.range(0))));
    t = t + step > p.duration_s() ? 0.0 : t + step;
  }
}
BENCHMARK(BM_Evaluate)->Arg(0)->Arg(2);

// The follower replaying the leader at 100 Hz: exact set-points (range 0) or with 1 mm noise
// (range 1, every lookup takes the closest-point fallback).
void BM_SyncLookup(benchmark::State& state) {
  const auto w1 = Waypoints(50, 5);
  const auto plan = PlanSynchronized({w1, Partner(w1, 6)}, {});
  const auto& tr1 = plan.uav[0];
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, state.range(0) ? 1e-3 / std::sqrt(3.0) : 0.0);
  std::vector<Eigen::Vector3d> published;
  for (double t = 0.0; t <= tr1.duration_s(); t += 0.01) {
    published.push_back(tr1.Evaluate(t) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  SyncFollower follower(tr1, plan.uav[1]);
  std::size_t i = 0;
  int fallbacks = 0;
  for (auto _ : state) {
    const auto r = follower.Lookup(published[i]);
    fallbacks += !r.exact;
    benchmark::DoNotOptimize(r);
    if (++i == published.size()) {
      i = 0;
      follower.Reset();
    }
  }
  state.counters["fallback_fraction"] =
      benchmark::Counter(fallbacks, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_SyncLookup)->Arg(0)->Arg(1);

void BM_SyncFollowerConstruct(benchmark::State& state) {
  const auto w1 = Waypoints(50, 5);
  const auto plan = PlanSynchronized({w1, Partner(w1, 6)}, {});
  for (auto _ : state) benchmark::DoNotOptimize(SyncFollower(plan.uav[0], plan.uav[1]));
}
BENCHMARK(BM_SyncFollowerConstruct)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tetherplan

BENCHMARK_MAIN();
