// C entry points for one UAV's model predictive control.

#include "core/execution/mpc.h"
#include "capi/conversions.h"
#include "capi/firewall.h"
#include "capi/points.h"
#include "core/execution/quadrotor.h"

#include <algorithm>
#include <string>
#include <vector>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::MpcAlgorithmFromC;
using tetherplan::capi::Points;
using tetherplan::capi::RequireFinite;
using tetherplan::capi::RequireNonNull;
using tetherplan::capi::RequireVersion;
using tetherplan::capi::ToC;

struct tp_mpc {
  tetherplan::Mpc mpc;
  int horizon;
};

namespace {

// The C options of MpcOptions `o` and model `m`.
tp_mpc_options ToCOptions(unsigned int version, const tetherplan::MpcOptions& o,
                          const tetherplan::QuadrotorModel& m) {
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
  c.algorithm = ToC(o.algorithm);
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
  return c;
}

// The MpcOptions of C options `c` (the Mpc validates them).
tetherplan::MpcOptions ToMpcOptions(const tp_mpc_options& c) {
  tetherplan::MpcOptions o;
  o.horizon_steps = c.horizon_steps;
  o.step_s = c.step;
  o.state_weight = Eigen::Map<const tetherplan::Vector8d>(c.state_weight).asDiagonal();
  o.terminal_state_weight =
      Eigen::Map<const tetherplan::Vector8d>(c.terminal_state_weight).asDiagonal();
  o.input_weight = Eigen::Map<const Eigen::Vector3d>(c.input_weight).asDiagonal();
  o.input_rate_weight = Eigen::Map<const Eigen::Vector3d>(c.input_rate_weight).asDiagonal();
  o.thrust_min_mps2 = c.thrust_min;
  o.thrust_max_mps2 = c.thrust_max;
  o.roll_ref_max_rad = c.roll_ref_max;
  o.pitch_ref_max_rad = c.pitch_ref_max;
  o.separation_weight = c.separation_weight;
  o.separation_min_m = c.separation_min;
  o.separation_max_m = c.separation_max;
  if (!MpcAlgorithmFromC(c.algorithm, &o.algorithm)) {
    throw Error(TP_ERR_INVALID_ARGUMENT, "opts->algorithm must be a tp_mpc_algorithm (" +
                                             std::to_string(TP_MPC_LBFGS) + ".." +
                                             std::to_string(TP_MPC_GAUSS_NEWTON) + "), got " +
                                             std::to_string(c.algorithm));
  }
  o.ftol_rel = c.ftol_rel;
  o.xtol_rel = c.xtol_rel;
  o.max_evaluations = c.max_evaluations;
  o.max_time_s = c.max_time;
  return o;
}

// The model of C options `c` (the Mpc validates it).
tetherplan::QuadrotorModel ToModel(const tp_mpc_options& c) {
  tetherplan::QuadrotorModel m;
  m.g_mps2 = c.gravity;
  m.drag_x = c.drag[0];
  m.drag_y = c.drag[1];
  m.drag_z = c.drag[2];
  m.gain_roll = c.gain_roll;
  m.gain_pitch = c.gain_pitch;
  m.tau_roll_s = c.tau_roll;
  m.tau_pitch_s = c.tau_pitch;
  return m;
}

}  // namespace

extern "C" {

TP_API int tp_mpc_options_init(tp_mpc_options* opts, unsigned int version) {
  return Guard(__func__, [&] {
    RequireNonNull(opts, "opts");
    RequireVersion(version, TP_MPC_OPTIONS_VERSION, "tp_mpc_options");
    *opts = ToCOptions(version, tetherplan::MpcOptions(), tetherplan::QuadrotorModel());
    return TP_OK;
  });
}

TP_API int tp_mpc_create(tp_mpc** out, const tp_mpc_options* opts) {
  return Guard(__func__, [&] {
    RequireNonNull(out, "out");
    *out = nullptr;
    RequireNonNull(opts, "opts");
    RequireVersion(opts->version, TP_MPC_OPTIONS_VERSION, "tp_mpc_options");
    const tetherplan::MpcOptions o = ToMpcOptions(*opts);
    *out = new tp_mpc{tetherplan::Mpc(ToModel(*opts), o), o.horizon_steps};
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
