// C entry points for trajectories, synchronized execution and MPC.

#include "capi/firewall.h"
#include "capi/handles.h"
#include "core/execution/mpc.h"
#include "core/execution/sync.h"
#include "core/execution/trajectory.h"

#include <algorithm>
#include <memory>
#include <vector>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::RequireCapacity;
using tetherplan::capi::RequireFinite;
using tetherplan::capi::RequireNonNull;
using tetherplan::capi::RequireVersion;

struct tp_sync {
  // The follower keeps references into the trajectories; the handle owns copies of them.
  std::unique_ptr<tetherplan::PiecewisePolynomial> leader, follower;
  std::unique_ptr<tetherplan::SyncFollower> sync;
};

struct tp_mpc {
  tetherplan::Mpc mpc;
  int horizon;
};

namespace {

std::vector<Eigen::Vector3d> Points(const double* xyz, size_t n, const char* name) {
  RequireNonNull(xyz, name);
  RequireFinite(xyz, 3 * n, name);
  std::vector<Eigen::Vector3d> points(n);
  for (size_t i = 0; i < n; ++i)
    points[i] = Eigen::Vector3d(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  return points;
}

const tetherplan::PiecewisePolynomial& Polynomial(const tp_trajectory* trajectory,
                                                  const char* name) {
  RequireNonNull(trajectory, name);
  return trajectory->polynomial;
}

}  // namespace

extern "C" {

TP_API int tp_trajectory_create(tp_trajectory** out, const double* waypoints, size_t n,
                                const double* durations) {
  return Guard(__func__, [&] {
    RequireNonNull(out, "out");
    *out = nullptr;
    if (n < 2)
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  "at least 2 waypoints are needed, got " + std::to_string(n));
    const std::vector<Eigen::Vector3d> points = Points(waypoints, n, "waypoints");
    RequireNonNull(durations, "durations");
    const std::vector<double> times(durations, durations + n - 1);
    *out = new tp_trajectory{tetherplan::MinimumSnap(points, times)};
    return TP_OK;
  });
}

TP_API void tp_trajectory_free(tp_trajectory* trajectory) { delete trajectory; }

TP_API int tp_trajectory_duration(const tp_trajectory* trajectory, double* out_duration) {
  return Guard(__func__, [&] {
    const auto& polynomial = Polynomial(trajectory, "trajectory");
    RequireNonNull(out_duration, "out_duration");
    *out_duration = polynomial.duration_s();
    return TP_OK;
  });
}

TP_API int tp_trajectory_evaluate(const tp_trajectory* trajectory, const double* times, size_t n,
                                  int derivative, double* out) {
  return Guard(__func__, [&] {
    const auto& polynomial = Polynomial(trajectory, "trajectory");
    RequireNonNull(times, "times");
    RequireNonNull(out, "out");
    RequireFinite(times, n, "times");
    if (derivative < 0 || derivative > tetherplan::PiecewisePolynomial::kDegree) {
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  "derivative must be within 0..7, got " + std::to_string(derivative));
    }
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d value = polynomial.Evaluate(times[i], derivative);
      std::copy(value.data(), value.data() + 3, out + 3 * i);
    }
    return TP_OK;
  });
}

TP_API int tp_trajectory_durations(const tp_trajectory* trajectory, double* out, size_t capacity,
                                   size_t* count) {
  return Guard(__func__, [&] {
    const auto& durations = Polynomial(trajectory, "trajectory").durations_s();
    RequireCapacity(durations.size(), capacity, count, "out");
    RequireNonNull(out, "out");
    std::copy(durations.begin(), durations.end(), out);
    return TP_OK;
  });
}

TP_API int tp_trajectory_pair_create(tp_trajectory** out_uav1, tp_trajectory** out_uav2,
                                     const double* waypoints1, const double* waypoints2, size_t n,
                                     double v_max, double a_max) {
  return Guard(__func__, [&] {
    RequireNonNull(out_uav1, "out_uav1");
    RequireNonNull(out_uav2, "out_uav2");
    *out_uav1 = *out_uav2 = nullptr;
    if (n < 2)
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  "at least 2 waypoints are needed, got " + std::to_string(n));
    const tetherplan::SynchronizedTrajectories pair = tetherplan::PlanSynchronized(
        {Points(waypoints1, n, "waypoints1"), Points(waypoints2, n, "waypoints2")},
        tetherplan::TrajectoryLimits{v_max, a_max});
    auto first = std::make_unique<tp_trajectory>(tp_trajectory{pair.uav[0]});
    auto second = std::make_unique<tp_trajectory>(tp_trajectory{pair.uav[1]});
    *out_uav1 = first.release();
    *out_uav2 = second.release();
    return TP_OK;
  });
}

TP_API int tp_sync_create(tp_sync** out, const tp_trajectory* leader, const tp_trajectory* follower,
                          double tolerance) {
  return Guard(__func__, [&] {
    RequireNonNull(out, "out");
    *out = nullptr;
    auto handle = std::make_unique<tp_sync>();
    handle->leader =
        std::make_unique<tetherplan::PiecewisePolynomial>(Polynomial(leader, "leader"));
    handle->follower =
        std::make_unique<tetherplan::PiecewisePolynomial>(Polynomial(follower, "follower"));
    if (!std::isfinite(tolerance) || !(tolerance > 0)) {
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  "tolerance must be finite and > 0, got " + std::to_string(tolerance));
    }
    handle->sync =
        std::make_unique<tetherplan::SyncFollower>(*handle->leader, *handle->follower, tolerance);
    *out = handle.release();
    return TP_OK;
  });
}

TP_API void tp_sync_free(tp_sync* sync) { delete sync; }

TP_API int tp_sync_lookup(tp_sync* sync, const double leader_waypoint[3], double* out_time,
                          double out_command[3], int* out_exact) {
  return Guard(__func__, [&] {
    RequireNonNull(sync, "sync");
    RequireNonNull(leader_waypoint, "leader_waypoint");
    RequireNonNull(out_time, "out_time");
    RequireNonNull(out_command, "out_command");
    RequireFinite(leader_waypoint, 3, "leader_waypoint");
    const tetherplan::SyncFollower::Result result = sync->sync->Lookup(
        Eigen::Vector3d(leader_waypoint[0], leader_waypoint[1], leader_waypoint[2]));
    *out_time = result.t_s;
    std::copy(result.command.data(), result.command.data() + 3, out_command);
    if (out_exact != nullptr) *out_exact = result.exact ? 1 : 0;
    return TP_OK;
  });
}

TP_API int tp_mpc_options_init(tp_mpc_options* opts, unsigned int version) {
  return Guard(__func__, [&] {
    RequireNonNull(opts, "opts");
    RequireVersion(version, TP_MPC_OPTIONS_VERSION, "tp_mpc_options");
    const tetherplan::MpcOptions o;
    const tetherplan::QuadrotorModel m;
    tp_mpc_options c{};
    c.version = version;
    c.horizon_steps = o.horizon_steps;
    c.step = o.step_s;
    for (int i = 0; i < 8; ++i) {
      c.state_weight[i] = o.state_weight(i, i);
      c.terminal_state_weight[i] = o.terminal_state_weight(i, i);
    }
    for (int i = 0; i < 3; ++i) {
      c.input_weight[i] = o.input_weight(i, i);
      c.input_rate_weight[i] = o.input_rate_weight(i, i);
    }
    c.thrust_min = o.thrust_min_mps2;
    c.thrust_max = o.thrust_max_mps2;
    c.roll_ref_max = o.roll_ref_max_rad;
    c.pitch_ref_max = o.pitch_ref_max_rad;
    c.separation_weight = o.separation_weight;
    c.separation_min = o.separation_min_m;
    c.separation_max = o.separation_max_m;
    c.algorithm = static_cast<int>(o.algorithm);
    c.ftol_rel = o.ftol_rel;
    c.xtol_rel = o.xtol_rel;
    c.max_evaluations = o.max_evaluations;
    c.max_time = o.max_time_s;
    c.gravity = m.g_mps2;
    c.drag[0] = m.drag_x;
    c.drag[1] = m.drag_y;
    c.drag[2] = m.drag_z;
    c.gain_roll = m.gain_roll;
    c.gain_pitch = m.gain_pitch;
    c.tau_roll = m.tau_roll_s;
    c.tau_pitch = m.tau_pitch_s;
    *opts = c;
    return TP_OK;
  });
}

TP_API int tp_mpc_create(tp_mpc** out, const tp_mpc_options* opts) {
  return Guard(__func__, [&] {
    RequireNonNull(out, "out");
    *out = nullptr;
    RequireNonNull(opts, "opts");
    RequireVersion(opts->version, TP_MPC_OPTIONS_VERSION, "tp_mpc_options");
    tetherplan::MpcOptions o;
    o.horizon_steps = opts->horizon_steps;
    o.step_s = opts->step;
    o.state_weight = Eigen::Map<const tetherplan::Vector8d>(opts->state_weight).asDiagonal();
    o.terminal_state_weight =
        Eigen::Map<const tetherplan::Vector8d>(opts->terminal_state_weight).asDiagonal();
    o.input_weight = Eigen::Map<const Eigen::Vector3d>(opts->input_weight).asDiagonal();
    o.input_rate_weight = Eigen::Map<const Eigen::Vector3d>(opts->input_rate_weight).asDiagonal();
    o.thrust_min_mps2 = opts->thrust_min;
    o.thrust_max_mps2 = opts->thrust_max;
    o.roll_ref_max_rad = opts->roll_ref_max;
    o.pitch_ref_max_rad = opts->pitch_ref_max;
    o.separation_weight = opts->separation_weight;
    o.separation_min_m = opts->separation_min;
    o.separation_max_m = opts->separation_max;
    if (opts->algorithm < TP_MPC_LBFGS || opts->algorithm > TP_MPC_SLSQP) {
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  "algorithm must be a tp_mpc_algorithm, got " + std::to_string(opts->algorithm));
    }
    o.algorithm = static_cast<tetherplan::MpcAlgorithm>(opts->algorithm);
    o.ftol_rel = opts->ftol_rel;
    o.xtol_rel = opts->xtol_rel;
    o.max_evaluations = opts->max_evaluations;
    o.max_time_s = opts->max_time;
    tetherplan::QuadrotorModel m;
    m.g_mps2 = opts->gravity;
    m.drag_x = opts->drag[0];
    m.drag_y = opts->drag[1];
    m.drag_z = opts->drag[2];
    m.gain_roll = opts->gain_roll;
    m.gain_pitch = opts->gain_pitch;
    m.tau_roll_s = opts->tau_roll;
    m.tau_pitch_s = opts->tau_pitch;
    *out = new tp_mpc{tetherplan::Mpc(m, o), o.horizon_steps};
    return TP_OK;
  });
}

TP_API void tp_mpc_free(tp_mpc* mpc) { delete mpc; }

TP_API int tp_mpc_solve(tp_mpc* mpc, const double x0[8], const double* reference,
                        const double* other_uav, tp_mpc_solution* out) {
  return Guard(__func__, [&] {
    RequireNonNull(mpc, "mpc");
    RequireNonNull(x0, "x0");
    RequireNonNull(reference, "reference");
    RequireNonNull(out, "out");
    const size_t steps = static_cast<size_t>(mpc->horizon) + 1;
    RequireFinite(x0, 8, "x0");
    RequireFinite(reference, 8 * steps, "reference");
    std::vector<tetherplan::Vector8d> ref(steps);
    for (size_t k = 0; k < steps; ++k)
      ref[k] = Eigen::Map<const tetherplan::Vector8d>(reference + 8 * k);
    std::vector<Eigen::Vector3d> other;
    if (other_uav != nullptr) other = Points(other_uav, steps, "other_uav");
    const tetherplan::Mpc::Solution solution = mpc->mpc.Solve(
        Eigen::Map<const tetherplan::Vector8d>(x0), ref, other_uav != nullptr ? &other : nullptr);
    tp_mpc_solution result;
    std::copy(solution.u0.data(), solution.u0.data() + 3, result.u0);
    result.cost = solution.cost;
    result.evaluations = solution.evaluations;
    result.nlopt_result = solution.nlopt_result;
    result.solve_time = solution.solve_time_s;
    *out = result;
    return TP_OK;
  });
}

TP_API int tp_mpc_reset(tp_mpc* mpc) {
  return Guard(__func__, [&] {
    RequireNonNull(mpc, "mpc");
    mpc->mpc.Reset();
    return TP_OK;
  });
}

}  // extern "C"
