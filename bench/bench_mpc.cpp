// Mpc::Solve in closed loop along a moving reference, warm-started as in flight, and on the
// hard cases a flight meets (disturbances, model error, reference steps, cold starts).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/execution/mpc.h"
#include "tests/core/execution/mpc_oracle.h"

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

Vector8d StateAtHeight(double z) {
  Vector8d x = Vector8d::Zero();
  x[2] = z;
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
    ->Args({static_cast<int>(MpcAlgorithm::kGaussNewton), 0})
    ->Args({static_cast<int>(MpcAlgorithm::kGaussNewton), 1})
    ->Args({static_cast<int>(MpcAlgorithm::kLbfgs), 0})
    ->Args({static_cast<int>(MpcAlgorithm::kLbfgs), 1})
    ->Args({static_cast<int>(MpcAlgorithm::kTruncatedNewton), 0})
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(1.0);

// ---- Hard cases (issue 14 item 6) ------------------------------------------------------------

enum HardCase { kKicks = 0, kSteps = 1, kColdStart = 2 };

// Args: {case}. Every iteration is one timed solve (thread CPU time) followed, untimed, by the
// oracle's solve of the same problem.
//   kicks: the 1 m/s circle; the plant has 2× the model's drag and its velocity is kicked by
//          0.5 m/s in a random direction (fixed seed) every 1 s.
//   steps: hover at a waypoint that jumps 1 m every 2 s (+x, +y, +z, −x, −y, −z, ...).
//   cold:  a fresh Mpc (no warm start) 0.5 m and 0.5 m/s off the circle (random, fixed seed),
//          one solve per iteration.
void BM_MpcHardCase(benchmark::State& state) {
  const int hard_case = static_cast<int>(state.range(0));
  const QuadrotorModel model;
  QuadrotorModel plant = model;
  if (hard_case == kKicks) {
    plant.drag_x *= 2.0;
    plant.drag_y *= 2.0;
    plant.drag_z *= 2.0;
  }
  const MpcOptions options;
  Mpc mpc(model, options);
  Mpc oracle(model, options);
  const Eigen::Vector3d hover = model.HoverInput();
  const int n = options.horizon_steps;
  const int plant_steps = static_cast<int>(std::round(options.step_s / kPlantStepS));
  const int solves_per_kick = static_cast<int>(std::round(1.0 / options.step_s));
  const int solves_per_step = static_cast<int>(std::round(2.0 / options.step_s));
  std::vector<Vector8d> reference(n + 1);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto random_direction = [&]() {
    Eigen::Vector3d d;
    do {
      d << unit(rng), unit(rng), unit(rng);
    } while (d.norm() < 0.1 || d.norm() > 1.0);
    return Eigen::Vector3d(d.normalized());
  };

  Vector8d x = hard_case == kSteps ? StateAtHeight(kHeightM) : CircleState(0.0, 0.0);
  Vector8d waypoint = x;
  double t = 0.0;
  long solve = 0;
  std::vector<double> cpu_s, error, evaluations;
  int cap_hits = 0;
  for (auto _ : state) {
    if (hard_case == kColdStart) {
      mpc.Reset();
      t = 10.0 * (unit(rng) + 1.0);
      x = CircleState(t, 0.0);
      x.head<3>() += 0.5 * random_direction();
      x.segment<3>(3) += 0.5 * random_direction();
    } else if (hard_case == kKicks && solve > 0 && solve % solves_per_kick == 0) {
      x.segment<3>(3) += 0.5 * random_direction();
    } else if (hard_case == kSteps && solve > 0 && solve % solves_per_step == 0) {
      const int step = static_cast<int>(solve / solves_per_step - 1);
      waypoint[step % 3] += step % 6 < 3 ? 1.0 : -1.0;
    }
    for (int k = 0; k <= n; ++k) {
      reference[k] = hard_case == kSteps ? waypoint : CircleState(t + k * options.step_s, 0.0);
    }
    const Eigen::Vector3d previous_input = mpc.previous_input();
    const double cpu_start = ThreadCpuSeconds();
    const Mpc::Solution solution = mpc.Solve(x, reference);
    const double cpu = ThreadCpuSeconds() - cpu_start;
    state.SetIterationTime(cpu);
    cpu_s.push_back(cpu);
    evaluations.push_back(solution.evaluations);
    cap_hits += solution.evaluations >= options.max_evaluations;
    // The oracle starts from hover, not from the solution: it shares nothing with the solve.
    error.push_back(InputError(mpc, solution.u0,
                               TightFirstInput(&oracle, x, reference, previous_input,
                                               std::vector<Eigen::Vector3d>(n, hover))));
    for (int i = 0; i < plant_steps; ++i) x = plant.Rk4Step(x, solution.u0, kPlantStepS);
    t += options.step_s;
    ++solve;
  }
  state.counters["cpu_p50_ms"] = 1e3 * Percentile(cpu_s, 0.5);
  state.counters["cpu_p99_ms"] = 1e3 * Percentile(cpu_s, 0.99);
  state.counters["cpu_max_ms"] = 1e3 * Percentile(cpu_s, 1.0);
  state.counters["evals_p50"] = Percentile(evaluations, 0.5);
  state.counters["evals_max"] = Percentile(evaluations, 1.0);
  state.counters["cap_hit_pct"] = 100.0 * cap_hits / static_cast<double>(cpu_s.size());
  // |u0 − u0_tight| / range, in units of 1e-3 (the tolerance is 1).
  state.counters["conv_p99_e3"] = 1e3 * Percentile(error, 0.99);
  state.counters["conv_max_e3"] = 1e3 * Percentile(error, 1.0);
}

BENCHMARK(BM_MpcHardCase)
    ->ArgNames({"case"})
    ->Arg(kKicks)
    ->Arg(kSteps)
    ->Arg(kColdStart)
    ->Iterations(400)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tetherplan

BENCHMARK_MAIN();
