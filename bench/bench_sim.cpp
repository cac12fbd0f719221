// Closed-loop two-UAV simulation and flight planning on the tunnel scenario.
//   build-*/bench_sim [--benchmark_filter=...]
// Scenario directory: scenarios/ of the repository, or TETHERPLAN_SCENARIO_DIR.

#include "core/execution/flight_plan.h"
#include "core/execution/fly.h"
#include "core/execution/rope_dynamics.h"
#include "core/execution/rope_monitor.h"
#include "core/execution/sim.h"
#include "core/planning/formation_planner.h"
#include "core/world/scene.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace tetherplan {
namespace {

std::string ScenarioPath(const std::string& name) {
  const char* dir = std::getenv("TETHERPLAN_SCENARIO_DIR");
  const std::string file = __FILE__;
  const std::string root = dir ? dir : file.substr(0, file.rfind("/bench/")) + "/scenarios";
  return root + "/" + name + "/scenario.yaml";
}

struct Tunnel {
  std::shared_ptr<const Scene> scene;  // nominal
  FlyOptions options;                  // the scenario's defaults
  FlyResult fly;
};

// Planned and flown once by the pipeline: RRT, seed 1, 10 s, in the scene grown by the default
// tracking margin.
const Tunnel& GetTunnel() {
  static const Tunnel tunnel = [] {
    Tunnel t;
    t.scene = Scene::Load(ScenarioPath("tunnel"));
    PlanRequest request = RequestFromScenario(t.scene->scenario());
    request.algorithm = "rrt";
    request.seed = 1;
    request.time_limit_s = 10;
    t.options = FlyOptionsFromScenario(t.scene->scenario());
    t.fly = PlanAndFly(*t.scene, request, t.options);
    if (t.fly.path->status != PlanStatus::kSolved) {
      throw std::runtime_error(std::string("bench_sim: tunnel ") + ToString(t.fly.path->status));
    }
    if (!t.fly.flight_plan.valid)
      throw std::runtime_error("bench_sim: " + t.fly.flight_plan.problem);
    return t;
  }();
  return tunnel;
}

void Report(benchmark::State& state, const SimSummary& s) {
  state.counters["sim_s"] = s.simulated_time_s;
  state.counters["real_time_factor"] = s.real_time_factor;
  state.counters["mpc_p50_ms"] = s.mpc_ms_median;
  state.counters["mpc_p99_ms"] = s.mpc_ms_p99;
  state.counters["mpc_evals"] = s.mpc_evaluations_mean;
  state.counters["rms_mm"] = 1e3 * s.position_error_rms_overall_m;
  state.counters["max_mm"] = 1e3 * s.position_error_max_overall_m;
  state.counters["min_clear_mm"] = 1e3 * s.min_clearance_m;
  state.counters["collisions"] = s.collisions;
  state.counters["sync_lookup_us"] = s.sync_lookup_us_mean;
  state.counters["rope_dev_mm"] = 1e3 * s.rope.deviation_max_m;
  state.counters["rope_clear_mm"] = 1e3 * s.rope.clearance_min_m;
  state.counters["rope_out_mm"] = 1e3 * s.rope.outside_body_max_m;
  state.counters["rope_queries"] = s.rope.clearance_queries;
}

void RunSim(benchmark::State& state, const SimOptions& options) {
  const Tunnel& t = GetTunnel();
  SimSummary last;
  double simulated = 0;
  for (auto _ : state) {
    const SimResult r = Simulate(*t.scene, t.fly.flight_plan.trajectories, options);
    benchmark::DoNotOptimize(r.rows.data());
    last = r.summary;
    simulated += r.summary.simulated_time_s;
  }
  Report(state, last);
  // Simulated seconds per wall second over all iterations.
  state.counters["sim_s_per_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}

void BM_SimulateTunnel(benchmark::State& state) { RunSim(state, SimOptions()); }
BENCHMARK(BM_SimulateTunnel)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SimulateTunnelDisturbed(benchmark::State& state) { RunSim(state, DefaultDisturbance()); }
BENCHMARK(BM_SimulateTunnelDisturbed)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SimulateTunnelNoClearance(benchmark::State& state) {
  SimOptions options;
  options.monitor_clearance = false;
  RunSim(state, options);
}
BENCHMARK(BM_SimulateTunnelNoClearance)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SimulateTunnelNoRopeMonitor(benchmark::State& state) {
  SimOptions options;
  options.monitor_rope = false;  // the simulator as it was before the rope monitor
  RunSim(state, options);
}
BENCHMARK(BM_SimulateTunnelNoRopeMonitor)->Unit(benchmark::kMillisecond)->UseRealTime();

// The real rope and UAV: dynamic rope (N = 20), the scenario's plant, the rope monitor against
// the body certified with the default tracking margin.
SimOptions RealRope(bool monitor_rope) {
  SimOptions options;
  options.rope_model = RopeModel::kDynamic;
  options.plant_model = PlantModel::kScenario;
  options.monitor_rope = monitor_rope;
  options.certified_margin_m = FlyOptions{}.tracking_margin_m;
  return options;
}

void BM_SimulateTunnelDynamicRope(benchmark::State& state) { RunSim(state, RealRope(true)); }
BENCHMARK(BM_SimulateTunnelDynamicRope)->Unit(benchmark::kMillisecond)->UseRealTime();

// As before the monitor bounded its clearances: an FCL query at every sample.
void BM_SimulateTunnelDynamicRopeAlwaysQuery(benchmark::State& state) {
  SimOptions options = RealRope(true);
  options.rope_clearance_exact_below_m = std::numeric_limits<double>::infinity();
  RunSim(state, options);
}
BENCHMARK(BM_SimulateTunnelDynamicRopeAlwaysQuery)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SimulateTunnelDynamicRopeNoRopeMonitor(benchmark::State& state) {
  RunSim(state, RealRope(false));
}
BENCHMARK(BM_SimulateTunnelDynamicRopeNoRopeMonitor)->Unit(benchmark::kMillisecond)->UseRealTime();

// One physics step (2 ms, 2 substeps) of the N-node rope between mounts swinging sideways.
void BM_RopeStep(benchmark::State& state) {
  RopeOptions options;
  options.nodes = static_cast<int>(state.range(0));
  const Eigen::Vector3d p1(0.35, 0, 1.5), p2(-0.35, 0, 1.5);
  RopeDynamics rope(p1, p2, 1.2, 0.003, 9.81, options);
  int n = 0;
  for (auto _ : state) {
    const Eigen::Vector3d shift(0, 0.1 * std::sin(0.01 * n++), 0);
    rope.Step(p1 + shift, p2 + shift, 0.002);
    benchmark::DoNotOptimize(rope.mount_force_n(0));
  }
}
BENCHMARK(BM_RopeStep)
    ->Arg(10)
    ->Arg(20)
    ->Arg(40)
    ->ArgNames({"nodes"})
    ->Unit(benchmark::kMicrosecond);

// One rope-monitor sample on the flown tunnel: capsule + sphere clearance, deviation from the
// catenary, distance outside the certified body.
void BM_RopeMonitorSample(benchmark::State& state) {
  const Tunnel& t = GetTunnel();
  RopeMonitor monitor(*t.scene, t.options.tracking_margin_m, RopeOptions{}.radius_m);
  const PiecewisePolynomial& tr1 = t.fly.flight_plan.trajectories.uav[0];
  const PiecewisePolynomial& tr2 = t.fly.flight_plan.trajectories.uav[1];
  int i = 0;
  for (auto _ : state) {
    const double time = (i++ % 1000) * 1e-3 * tr1.duration_s();
    const Eigen::Vector3d p1 = tr1.Evaluate(time), p2 = tr2.Evaluate(time);
    const std::vector<Eigen::Vector3d> nodes =
        StaticRopeNodes(p1, p2, t.scene->scenario().rope_length_m, RopeOptions{}.nodes);
    benchmark::DoNotOptimize(monitor.Sample(nodes, Compose(p1, p2)));
  }
}
BENCHMARK(BM_RopeMonitorSample)->Unit(benchmark::kMicrosecond);

// Its FCL part alone: Scene::RopeClearance of the 19 capsules and 2 UAV spheres.
void BM_RopeClearance(benchmark::State& state) {
  const Tunnel& t = GetTunnel();
  const PiecewisePolynomial& tr1 = t.fly.flight_plan.trajectories.uav[0];
  const PiecewisePolynomial& tr2 = t.fly.flight_plan.trajectories.uav[1];
  int i = 0;
  for (auto _ : state) {
    const double time = (i++ % 1000) * 1e-3 * tr1.duration_s();
    const Eigen::Vector3d p1 = tr1.Evaluate(time), p2 = tr2.Evaluate(time);
    const std::vector<Eigen::Vector3d> nodes =
        StaticRopeNodes(p1, p2, t.scene->scenario().rope_length_m, RopeOptions{}.nodes);
    benchmark::DoNotOptimize(t.scene->RopeClearance(nodes, RopeOptions{}.radius_m));
  }
}
BENCHMARK(BM_RopeClearance)->Unit(benchmark::kMicrosecond);

void BM_PlanFlightTunnel(benchmark::State& state) {
  const Tunnel& t = GetTunnel();
  FlightPlan plan;
  for (auto _ : state) {
    plan = PlanFlight(*t.fly.grown_scene, t.fly.path->formation, t.options.limits,
                      t.options.flight_plan);
    benchmark::DoNotOptimize(plan.valid);
  }
  state.counters["valid"] = plan.valid;
  state.counters["refinements"] = plan.refinements;
  state.counters["waypoints"] = static_cast<double>(plan.waypoints.size());
  state.counters["samples_total"] = static_cast<double>(plan.samples_checked_total);
  state.counters["flight_s"] = plan.trajectories.uav[0].duration_s();
}
BENCHMARK(BM_PlanFlightTunnel)->Unit(benchmark::kMillisecond)->UseRealTime();

// Cost of one execution-monitor sample: Scene::CheckUavs and Clearance of a flown tunnel state.
void BM_MonitorSample(benchmark::State& state) {
  const Tunnel& t = GetTunnel();
  CollisionScratch scratch(*t.scene);
  const PiecewisePolynomial& tr1 = t.fly.flight_plan.trajectories.uav[0];
  const PiecewisePolynomial& tr2 = t.fly.flight_plan.trajectories.uav[1];
  const bool clearance = state.range(0) != 0;
  int i = 0;
  for (auto _ : state) {
    const double time = (i++ % 1000) * 1e-3 * tr1.duration_s();
    const Eigen::Vector3d p1 = tr1.Evaluate(time), p2 = tr2.Evaluate(time);
    if (clearance) {
      benchmark::DoNotOptimize(t.scene->Clearance(Compose(p1, p2), &scratch));
    } else {
      benchmark::DoNotOptimize(t.scene->CheckUavs(p1, p2, &scratch));
    }
  }
}
BENCHMARK(BM_MonitorSample)->Arg(0)->Arg(1)->ArgNames({"clearance"})->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tetherplan

BENCHMARK_MAIN();
