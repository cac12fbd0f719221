// Geometry hot paths: Catenary::Solve (target ≤ 100 ns), BodyBuilder::Vertices with K = 24
// (target ≤ 1 µs), Compose / Decompose. Each benchmark cycles through a pre-generated array of
// varied inputs so that branch prediction and caches see a realistic mix, not one repeated case.
//
// Run: bench_geometry --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/geometry/body.h"
#include "core/geometry/catenary.h"
#include "core/geometry/formation.h"

namespace tetherplan {
namespace {

constexpr int kCases = 1024;  // a power of two: the index wraps with a mask

struct RopeInput {
  Eigen::Vector3d p1, p2;
  double length;
};

enum class RopeMix { kMixed, kLevel, kSlanted, kNearTaut, kSlack };

// Mounts from (L, dz/L, r − 1) with a random azimuth and offset, as in test_catenary.cpp.
std::vector<RopeInput> MakeRopes(RopeMix mix, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<RopeInput> ropes;
  while (static_cast<int>(ropes.size()) < kCases) {
    RopeMix kind = mix;
    if (mix == RopeMix::kMixed) kind = static_cast<RopeMix>(1 + static_cast<int>(4 * unit(rng)));
    const double L = 0.5 + 2.0 * unit(rng);
    double fraction = 0, rho = 0;  // dz/L and r − 1
    switch (kind) {
      case RopeMix::kLevel:
        rho = std::pow(10.0, -3 + 4 * unit(rng));
        break;
      case RopeMix::kSlanted:
        fraction = -0.8 + 1.6 * unit(rng);
        rho = std::pow(10.0, -3 + 4 * unit(rng));
        break;
      case RopeMix::kNearTaut:
        fraction = -0.8 + 1.6 * unit(rng);
        rho = std::pow(10.0, -12 + 8 * unit(rng));
        break;
      default:  // slack: mounts close together, r − 1 up to 1e4
        fraction = -0.9 + 1.8 * unit(rng);
        rho = std::pow(10.0, 1 + 3 * unit(rng));
        break;
    }
    const double dz = fraction * L;
    const double dh = std::sqrt((L - dz) * (L + dz)) / (1 + rho);
    const double azimuth = 2 * M_PI * unit(rng);
    const Eigen::Vector3d p1(-5 + 10 * unit(rng), -5 + 10 * unit(rng), 1 + 3 * unit(rng));
    const Eigen::Vector3d p2 =
        p1 + Eigen::Vector3d(dh * std::cos(azimuth), dh * std::sin(azimuth), dz);
    Catenary check;
    if (Catenary::Solve(p1, p2, L, &check) != CatenaryError::kOk) continue;
    ropes.push_back({p1, p2, L});
  }
  return ropes;
}

void BM_CatenarySolve(benchmark::State& state, RopeMix mix) {
  const std::vector<RopeInput> ropes = MakeRopes(mix, 1 + static_cast<int>(mix));
  Catenary rope;
  size_t i = 0;
  for (auto _ : state) {
    const RopeInput& in = ropes[i++ & (kCases - 1)];
    CatenaryError error = Catenary::Solve(in.p1, in.p2, in.length, &rope);
    benchmark::DoNotOptimize(error);
    benchmark::DoNotOptimize(rope);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_CatenarySolve, mixed, RopeMix::kMixed);
BENCHMARK_CAPTURE(BM_CatenarySolve, level, RopeMix::kLevel);
BENCHMARK_CAPTURE(BM_CatenarySolve, slanted, RopeMix::kSlanted);
BENCHMARK_CAPTURE(BM_CatenarySolve, near_taut, RopeMix::kNearTaut);
BENCHMARK_CAPTURE(BM_CatenarySolve, slack, RopeMix::kSlack);

void BM_SolveSinhcRatio(benchmark::State& state) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> rhos(kCases);
  for (double& rho : rhos) rho = std::pow(10.0, -12 + 18 * unit(rng));
  size_t i = 0;
  for (auto _ : state) {
    double A = SolveSinhcRatio(rhos[i++ & (kCases - 1)]);
    benchmark::DoNotOptimize(A);
  }
}
BENCHMARK(BM_SolveSinhcRatio);

// r − 1 ∈ [0.04, 0.16] (A ≈ 0.5 … 1, d/L ≈ 0.86 … 0.96 for a level rope): where a cancelling
// sinh(A)/A − 1 once kept Newton from converging for up to 30 iterations.
void BM_SolveSinhcRatioBand(benchmark::State& state) {
  std::mt19937_64 rng(10);
  std::uniform_real_distribution<double> unit(0.04, 0.16);
  std::vector<double> rhos(kCases);
  for (double& rho : rhos) rho = unit(rng);
  size_t i = 0;
  for (auto _ : state) {
    double A = SolveSinhcRatio(rhos[i++ & (kCases - 1)]);
    benchmark::DoNotOptimize(A);
  }
}
BENCHMARK(BM_SolveSinhcRatioBand);

void BM_CatenarySample200(benchmark::State& state) {
  const std::vector<RopeInput> ropes = MakeRopes(RopeMix::kMixed, 17);
  std::vector<Catenary> solved(kCases);
  for (int k = 0; k < kCases; ++k) {
    solved[k] = Catenary::SolveOrThrow(ropes[k].p1, ropes[k].p2, ropes[k].length);
  }
  size_t i = 0;
  for (auto _ : state) {
    std::vector<Eigen::Vector3d> points = solved[i++ & (kCases - 1)].Sample(200);
    benchmark::DoNotOptimize(points.data());
  }
}
BENCHMARK(BM_CatenarySample200);

// Valid formation states for a 1.2 m rope: d ∈ [0.1, 1.15], θ ∈ [−70°, 70°], some nearly taut.
std::vector<FormationState> MakeStates(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<FormationState> states(kCases);
  for (int k = 0; k < kCases; ++k) {
    const double d = (k % 16 == 0) ? 1.2 * (1 - 1e-9) : 0.1 + 1.05 * unit(rng);
    states[k] << -20 + 40 * unit(rng), -20 + 40 * unit(rng), 1 + 5 * unit(rng),
        -M_PI + 2 * M_PI * unit(rng), d, (-70 + 140 * unit(rng)) * M_PI / 180;
  }
  return states;
}

void BM_BodyVertices(benchmark::State& state) {
  BodyParams params;
  params.directions = static_cast<int>(state.range(0));
  const BodyBuilder builder(params, 1.2);
  const std::vector<FormationState> states = MakeStates(3);
  std::vector<Eigen::Vector3d> vertices(builder.vertex_count());
  size_t i = 0;
  for (auto _ : state) {
    CatenaryError error = builder.Vertices(states[i++ & (kCases - 1)], vertices.data());
    benchmark::DoNotOptimize(error);
    benchmark::DoNotOptimize(vertices.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BodyVertices)->Arg(24)->Arg(8)->Arg(64);

void BM_Decompose(benchmark::State& state) {
  const std::vector<FormationState> states = MakeStates(4);
  size_t i = 0;
  for (auto _ : state) {
    UavPositions uav = Decompose(states[i++ & (kCases - 1)]);
    benchmark::DoNotOptimize(uav);
  }
}
BENCHMARK(BM_Decompose);

void BM_Compose(benchmark::State& state) {
  const std::vector<FormationState> states = MakeStates(5);
  std::vector<UavPositions> positions;
  for (const FormationState& s : states) positions.push_back(Decompose(s));
  size_t i = 0;
  for (auto _ : state) {
    const UavPositions& uav = positions[i++ & (kCases - 1)];
    FormationState s = Compose(uav.p1_world, uav.p2_world);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_Compose);

}  // namespace
}  // namespace tetherplan

BENCHMARK_MAIN();
