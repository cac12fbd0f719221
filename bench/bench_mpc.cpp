// Mpc::Solve in closed loop along a moving reference, warm-started as in flight.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/execution/mpc.h"

namespace tetherplan {
namespace {

constexpr double kRadiusM = 1.0;
constexpr double kSpeedMps = 1.0;
constexpr double kHeightM = 1.0;
constexpr double kPlantStepS = 0.002;  // 500 Hz plant between 20 Hz solves
constexpr double kPi = 3.14159265358979323846;

// Circle of radius kRadiusM at kSpeedMps; `phase_rad` offsets the second UAV.
Vector8d CircleState(double t, double phase_rad) {
  const double omega = kSpeedMps / kRadiusM, angle = omega * t + phase_rad;
  Vector8d x = Vector8d::Zero();
  x << kRadiusM * std::cos(angle), kRadiusM * std::sin(angle), kHeightM,
      -kSpeedMps * std::sin(angle), kSpeedMps * std::cos(angle), 0.0, 0.0, 0.0;
  return x;
}

// Thread CPU time (s): unlike wall time it excludes preemption by other processes, which on a
// shared 2-core machine otherwise dominates the tail.
double ThreadCpuSeconds() {
  timespec now;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return now.tv_sec + 1e-9 * now.tv_nsec;
}

double Percentile(std::vector<double> values, double fraction) {
  std::sort(values.begin(), values.end());
  const size_t index = static_cast<size_t>(fraction * (values.size() - 1) + 0.5);
  return values[index];
}

// Args: {algorithm, tethered}. Tethered adds the other UAV's reference on the opposite side of
// the circle (2 m away) with d_max = 1.9 m, so the separation term is active throughout.
void BM_MpcSolveCircle(benchmark::State& state) {
  const QuadrotorModel model;
  MpcOptions options;
  options.algorithm = static_cast<MpcAlgorithm>(state.range(0));
  const bool tethered = state.range(1) != 0;
  if (tethered) options.separation_max_m = 1.9;
  Mpc mpc(model, options);
  const int n = options.horizon_steps;
  const int plant_steps = static_cast<int>(std::round(options.step_s / kPlantStepS));
  std::vector<Vector8d> reference(n + 1);
  std::vector<Eigen::Vector3d> other(n + 1);

  double t = 0.0;
  Vector8d x = CircleState(0.0, 0.0);
  std::vector<double> solve_times_s, cpu_times_s, evaluations, tracking_error_m;
  const auto closed_loop_step = [&]() -> double {
    for (int k = 0; k <= n; ++k) {
      reference[k] = CircleState(t + k * options.step_s, 0.0);
      other[k] = CircleState(t + k * options.step_s, kPi).head<3>();
    }
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = ThreadCpuSeconds();
    const Mpc::Solution solution = mpc.Solve(x, reference, tethered ? &other : nullptr);
    cpu_times_s.push_back(ThreadCpuSeconds() - cpu_start);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (int i = 0; i < plant_steps; ++i) x = model.Rk4Step(x, solution.u0, kPlantStepS);
    t += options.step_s;
    evaluations.push_back(solution.evaluations);
    tracking_error_m.push_back((x.head<3>() - CircleState(t, 0.0).head<3>()).norm());
    return elapsed;
  };
  // Skip the cold start and the first second of transient.
  for (int i = 0; i < 20; ++i) closed_loop_step();
  evaluations.clear();
  tracking_error_m.clear();
  cpu_times_s.clear();

  for (auto _ : state) {
    const double elapsed = closed_loop_step();
    state.SetIterationTime(elapsed);
    solve_times_s.push_back(elapsed);
  }
  double mean_evaluations = 0.0;
  for (double e : evaluations) mean_evaluations += e / evaluations.size();
  state.counters["p50_ms"] = 1e3 * Percentile(solve_times_s, 0.5);
  state.counters["p99_ms"] = 1e3 * Percentile(solve_times_s, 0.99);
  state.counters["max_ms"] = 1e3 * Percentile(solve_times_s, 1.0);
  state.counters["cpu_p50_ms"] = 1e3 * Percentile(cpu_times_s, 0.5);
  state.counters["cpu_p99_ms"] = 1e3 * Percentile(cpu_times_s, 0.99);
  state.counters["evals"] = mean_evaluations;
  state.counters["evals_p99"] = Percentile(evaluations, 0.99);
  state.counters["err_max_mm"] = 1e3 * Percentile(tracking_error_m, 1.0);
}

BENCHMARK(BM_MpcSolveCircle)
    ->ArgNames({"alg", "tethered"})
    ->Args({static_cast<int>(MpcAlgorithm::kLbfgs), 0})
    ->Args({static_cast<int>(MpcAlgorithm::kLbfgs), 1})
    ->Args({static_cast<int>(MpcAlgorithm::kTruncatedNewton), 0})
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(1.0);

}  // namespace
}  // namespace tetherplan

BENCHMARK_MAIN();
