// C entry points for flying a plan: the flight pipeline (trajectories checked in the scene
// grown by the tracking margin, closed-loop simulation in the nominal scene) and its results.

#include "core/execution/fly.h"
#include "capi/conversions.h"
#include "capi/firewall.h"
#include "capi/handles.h"
#include "capi/plan_options.h"
#include "core/util/atomic_file.h"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <utility>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::NewPath;
using tetherplan::capi::RequireCapacity;
using tetherplan::capi::RequireNonNull;
using tetherplan::capi::RequireVersion;
using tetherplan::capi::TokenOf;
using tetherplan::capi::ToPlanRequest;
using tetherplan::capi::WriteText;

namespace {

constexpr int kLogColumns = 26;  // the columns of tetherplan::SimLogHeader()

// Throws Error(TP_ERR_VERSION) unless `version` is in [1, TP_FLY_OPTIONS_VERSION].
void RequireFlyOptionsVersion(unsigned int version) {
  RequireVersion(version, 1, TP_FLY_OPTIONS_VERSION, "tp_fly_options");
}

// The bytes of a tp_fly_options of `version` (a valid one): version 1 ends before `cancel`,
// version 2 before `rope_model`.
size_t FlyOptionsSize(unsigned int version) {
  if (version < 2) return offsetof(tp_fly_options, cancel);
  return version < 3 ? offsetof(tp_fly_options, rope_model) : sizeof(tp_fly_options);
}

// What version 3's tp_fly_options_init flies by default: the product's rope and UAV (older
// versions, and the core's defaults, keep the static rope and nominal plant).
constexpr tetherplan::RopeModel kVersion3Rope = tetherplan::RopeModel::kDynamic;
constexpr tetherplan::PlantModel kVersion3Plant = tetherplan::PlantModel::kScenario;

// The version-3 fields of `fly` into *o.
void SetCRopeOptions(const tetherplan::FlyOptions& fly, tp_fly_options* o) {
  const tetherplan::SimOptions& sim = fly.sim;
  const tetherplan::RopeOptions& rope = sim.rope;
  o->rope_model = tetherplan::capi::ToC(kVersion3Rope);
  o->plant_model = tetherplan::capi::ToC(kVersion3Plant);
  o->monitor_rope = sim.monitor_rope ? 1 : 0;
  o->rope_nodes = rope.nodes;
  o->rope_substeps = rope.substeps;
  o->rope_iterations = rope.max_iterations;
  o->rope_radius = rope.radius_m;
  o->rope_linear_drag = rope.linear_drag_n_s_per_m2;
  o->rope_quadratic_drag = rope.quadratic_drag_n_s2_per_m3;
  o->rope_compliance = rope.compliance_m_per_n;
  const tetherplan::RopeCertificationOptions& c = fly.certification;
  o->certify_repair = c.repair ? 1 : 0;
  o->certify_max_rounds = c.max_rounds;
  o->certify_speed_step = c.speed_step;
}

// The version-3 fields of `o` into *fly (FlyPath and Simulate validate the numbers).
void ReadCRopeOptions(const tp_fly_options& o, tetherplan::FlyOptions* fly) {
  tetherplan::SimOptions* sim = &fly->sim;
  if (!tetherplan::capi::RopeModelFromC(o.rope_model, &sim->rope_model)) {
    throw Error(
        TP_ERR_INVALID_ARGUMENT,
        "tp_fly_options::rope_model must be a tp_rope_model, got " + std::to_string(o.rope_model));
  }
  if (!tetherplan::capi::PlantModelFromC(o.plant_model, &sim->plant_model)) {
    throw Error(TP_ERR_INVALID_ARGUMENT,
                "tp_fly_options::plant_model must be a tp_plant_model, got " +
                    std::to_string(o.plant_model));
  }
  sim->monitor_rope = o.monitor_rope != 0;
  tetherplan::RopeOptions& rope = sim->rope;
  rope.nodes = o.rope_nodes;
  rope.substeps = o.rope_substeps;
  rope.max_iterations = o.rope_iterations;
  rope.radius_m = o.rope_radius;
  rope.linear_drag_n_s_per_m2 = o.rope_linear_drag;
  rope.quadratic_drag_n_s2_per_m3 = o.rope_quadratic_drag;
  rope.compliance_m_per_n = o.rope_compliance;
  tetherplan::RopeCertificationOptions& c = fly->certification;
  c.repair = o.certify_repair != 0;
  c.max_rounds = o.certify_max_rounds;
  c.speed_step = o.certify_speed_step;
}

// The token of `opts` (nullptr for NULL options or version 1; the version is checked).
const tetherplan::CancelToken* FlyCancelOf(const tp_fly_options* opts) {
  return opts == nullptr || opts->version < 2 ? nullptr : TokenOf(opts->cancel);
}

// The fields of `fly` that tp_fly_options carries, into *o (version and callback untouched).
void SetCOptions(const tetherplan::FlyOptions& fly, tp_fly_options* o) {
  const tetherplan::SimOptions& sim = fly.sim;
  o->v_max = fly.limits.v_max_mps;
  o->a_max = fly.limits.a_max_mps2;
  o->tracking_margin = fly.tracking_margin_m;
  o->physics_rate = sim.physics_rate_hz;
  o->control_rate = sim.control_rate_hz;
  o->publish_period = sim.publish_period_s;
  o->log_rate = sim.log_rate_hz;
  o->position_noise = sim.position_noise_m;
  for (int i = 0; i < 3; ++i) o->wind[i] = sim.wind_mps2[i];
  o->wind_gust = sim.wind_gust_mps2;
  o->command_delay = sim.command_delay_s;
  o->seed = sim.seed;
  o->hover_after = sim.hover_after_s;
  o->monitor_clearance = sim.monitor_clearance ? 1 : 0;
}

// tp_fly_options_init's struct of `version` (a valid one; the fields of later versions zero).
tp_fly_options InitCOptions(unsigned int version) {
  tp_fly_options o{};
  o.version = version;
  SetCOptions(tetherplan::FlyOptions(), &o);
  if (version >= 3) SetCRopeOptions(tetherplan::FlyOptions(), &o);
  return o;
}

void SetCLimits(const tetherplan::TrajectoryLimits& limits, tp_fly_options* o) {
  o->v_max = limits.v_max_mps;
  o->a_max = limits.a_max_mps2;
}

// The pipeline's options of `opts`; NULL: tp_fly_options_init's of TP_FLY_OPTIONS_VERSION with
// the scene's flight limits.
// FlyPath and PlanAndFly validate them.
tetherplan::FlyOptions ToFlyOptions(const tetherplan::Scene& scene, const tp_fly_options* opts) {
  if (opts == nullptr) {
    tp_fly_options defaults = InitCOptions(TP_FLY_OPTIONS_VERSION);
    SetCLimits(tetherplan::FlyOptionsFromScenario(scene.scenario()).limits, &defaults);
    return ToFlyOptions(scene, &defaults);
  }
  RequireFlyOptionsVersion(opts->version);
  tetherplan::FlyOptions fly;
  fly.tracking_margin_m = opts->tracking_margin;
  fly.limits = tetherplan::TrajectoryLimits{opts->v_max, opts->a_max};
  tetherplan::SimOptions& sim = fly.sim;
  sim.physics_rate_hz = opts->physics_rate;
  sim.control_rate_hz = opts->control_rate;
  sim.publish_period_s = opts->publish_period;
  sim.log_rate_hz = opts->log_rate;
  sim.position_noise_m = opts->position_noise;
  sim.wind_mps2 = Eigen::Vector3d(opts->wind[0], opts->wind[1], opts->wind[2]);
  sim.wind_gust_mps2 = opts->wind_gust;
  sim.command_delay_s = opts->command_delay;
  sim.seed = opts->seed;
  sim.hover_after_s = opts->hover_after;
  sim.monitor_clearance = opts->monitor_clearance != 0;
  if (opts->version >= 3) ReadCRopeOptions(*opts, &fly);
  return fly;
}

// The progress callback of `opts` (none for NULL options or a NULL callback).
std::function<void(double)> ProgressOf(const tp_fly_options* opts) {
  if (opts == nullptr || opts->progress == nullptr) return {};
  const tp_progress_fn callback = opts->progress;
  void* user = opts->progress_user;
  return [callback, user](double fraction) { callback(fraction, user); };
}

std::unique_ptr<tp_flight> NewFlight(tetherplan::FlyResult* result,
                                     const tetherplan::FlyOptions& options) {
  auto flight = std::make_unique<tp_flight>();
  flight->plan = std::move(result->flight_plan);
  flight->sim = std::move(result->sim);
  flight->rope_model = options.sim.rope_model;
  flight->plant_model = options.sim.plant_model;
  flight->monitor_rope = options.sim.monitor_rope;
  flight->certification = std::move(result->certification);
  return flight;
}

}  // namespace

extern "C" {

TP_API int tp_fly_options_init(tp_fly_options* opts, unsigned int version) {
  return Guard(__func__, [&] {
    RequireNonNull(opts, "opts");
    RequireFlyOptionsVersion(version);
    const tp_fly_options o = InitCOptions(version);
    std::memcpy(opts, &o, FlyOptionsSize(version));  // older versions' structs are shorter
    return TP_OK;
  });
}

TP_API int tp_scene_fly_options(const tp_scene* scene, tp_fly_options* opts) {
  return Guard(__func__, [&] {
    RequireNonNull(scene, "scene");
    RequireNonNull(opts, "opts");
    RequireFlyOptionsVersion(opts->version);
    SetCLimits(tetherplan::FlyOptionsFromScenario(scene->scene->scenario()).limits, opts);
    return TP_OK;
  });
}

TP_API int tp_fly_options_default_disturbance(tp_fly_options* opts) {
  return Guard(__func__, [&] {
    RequireNonNull(opts, "opts");
    RequireFlyOptionsVersion(opts->version);
    const tetherplan::SimOptions disturbed = tetherplan::DefaultDisturbance();
    opts->position_noise = disturbed.position_noise_m;
    for (int i = 0; i < 3; ++i) opts->wind[i] = disturbed.wind_mps2[i];
    opts->wind_gust = disturbed.wind_gust_mps2;
    return TP_OK;
  });
}

TP_API int tp_fly(const tp_scene* scene, const tp_path* path, const tp_fly_options* opts,
                  tp_flight** out) {
  return Guard(__func__, [&] {
    if (out != nullptr) *out = nullptr;
    RequireNonNull(scene, "scene");
    RequireNonNull(path, "path");
    RequireNonNull(out, "out");
    const tetherplan::Scene& nominal = *scene->scene;
    const tetherplan::FlyOptions options = ToFlyOptions(nominal, opts);
    if (path->result.status != tetherplan::PlanStatus::kSolved) {
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  std::string("only a solved path can be flown; this one is ") +
                      tetherplan::ToString(path->result.status));
    }
    tetherplan::FlyResult result = tetherplan::FlyPath(nominal, path->result.formation, options,
                                                       ProgressOf(opts), FlyCancelOf(opts));
    *out = NewFlight(&result, options).release();
    return TP_OK;
  });
}

TP_API int tp_fly_plan(const tp_scene* scene, const tp_plan_options* plan_opts,
                       const tp_fly_options* fly_opts, tp_path** out_path, tp_flight** out_flight) {
  return Guard(__func__, [&] {
    if (out_path != nullptr) *out_path = nullptr;
    if (out_flight != nullptr) *out_flight = nullptr;
    RequireNonNull(scene, "scene");
    RequireNonNull(out_path, "out_path");
    RequireNonNull(out_flight, "out_flight");
    const tetherplan::Scene& nominal = *scene->scene;
    const tetherplan::FlyOptions options = ToFlyOptions(nominal, fly_opts);
    const tetherplan::PlanRequest request = ToPlanRequest(nominal, plan_opts);
    const tetherplan::CancelToken* cancel = FlyCancelOf(fly_opts);
    const tetherplan::CancelToken* plan_cancel = tetherplan::capi::PlanCancelOf(plan_opts);
    if (cancel != nullptr && plan_cancel != nullptr && cancel != plan_cancel) {
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  "plan_opts->cancel and fly_opts->cancel are different tokens: pass one");
    }
    if (cancel == nullptr) cancel = plan_cancel;
    tetherplan::FlyResult result =
        tetherplan::PlanAndFly(nominal, request, options, ProgressOf(fly_opts), cancel);
    std::unique_ptr<tp_path> path = NewPath(nominal, std::move(*result.path));
    std::unique_ptr<tp_flight> flight;
    if (path->result.status == tetherplan::PlanStatus::kSolved)
      flight = NewFlight(&result, options);
    *out_path = path.release();
    *out_flight = flight.release();
    return TP_OK;
  });
}

TP_API void tp_flight_free(tp_flight* flight) { delete flight; }

TP_API int tp_flight_summary_get(const tp_flight* flight, tp_flight_summary* out) {
  return Guard(__func__, [&] {
    RequireNonNull(flight, "flight");
    RequireNonNull(out, "out");
    const tetherplan::SimSummary& s = flight->sim.summary;
    tp_flight_summary r{};
    r.valid = flight->plan.valid ? 1 : 0;
    r.refinements = flight->plan.refinements;
    r.waypoints = static_cast<int>(flight->plan.waypoints.size());
    r.flight_time = s.flight_time_s;
    r.simulated_time = s.simulated_time_s;
    r.samples = s.samples;
    for (int i = 0; i < 2; ++i) {
      r.position_error_max[i] = s.position_error_max_m[i];
      r.position_error_rms[i] = s.position_error_rms_m[i];
    }
    r.position_error_max_overall = s.position_error_max_overall_m;
    r.position_error_rms_overall = s.position_error_rms_overall_m;
    r.yaw_error_max = s.yaw_error_max_rad;
    r.distance_error_max = s.distance_error_max_m;
    r.theta_error_max = s.theta_error_max_rad;
    r.collisions = s.collisions;
    r.taut_samples = s.taut_samples;
    r.rule_violations = s.rule_violations;
    r.min_clearance = s.min_clearance_m;
    r.mpc_solves = s.mpc_solves;
    r.mpc_failures = s.mpc_failures;
    r.mpc_ms_median = s.mpc_ms_median;
    r.mpc_ms_p99 = s.mpc_ms_p99;
    r.mpc_ms_max = s.mpc_ms_max;
    r.sync_error_max = s.sync_error_max_s;
    r.sync_error_mean = s.sync_error_mean_s;
    r.sync_lookup_us_mean = s.sync_lookup_us_mean;
    r.wall_time = s.wall_time_s;
    r.real_time_factor = s.real_time_factor;
    *out = r;
    return TP_OK;
  });
}

TP_API int tp_flight_problem(const tp_flight* flight, char* text, size_t capacity,
                             size_t* required) {
  return Guard(__func__, [&] {
    RequireNonNull(flight, "flight");
    WriteText(flight->plan.problem, text, capacity, required);
    return TP_OK;
  });
}

TP_API int tp_flight_trajectory(const tp_flight* flight, int uav, tp_trajectory** out) {
  return Guard(__func__, [&] {
    if (out != nullptr) *out = nullptr;
    RequireNonNull(flight, "flight");
    RequireNonNull(out, "out");
    if (uav != 1 && uav != 2) {
      throw Error(TP_ERR_INVALID_ARGUMENT, "uav must be 1 or 2, got " + std::to_string(uav));
    }
    if (!flight->plan.valid) {
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  "the flight has no valid trajectories: " + flight->plan.problem);
    }
    *out = new tp_trajectory{flight->plan.trajectories.uav[uav - 1]};
    return TP_OK;
  });
}

TP_API const char* tp_flight_log_header(void) { return tetherplan::SimLogHeader(); }

TP_API int tp_flight_log(const tp_flight* flight, double* out, size_t capacity_rows, size_t* rows,
                         size_t* columns) {
  return Guard(__func__, [&] {
    RequireNonNull(flight, "flight");
    if (columns != nullptr) *columns = kLogColumns;
    const auto& log = flight->sim.rows;
    RequireCapacity(log.size(), capacity_rows, rows, "out");
    if (!log.empty()) RequireNonNull(out, "out");
    for (size_t i = 0; i < log.size(); ++i) {
      const tetherplan::SimRow& r = log[i];
      const double values[kLogColumns] = {r.t_s,
                                          r.p1.x(),
                                          r.p1.y(),
                                          r.p1.z(),
                                          r.p2.x(),
                                          r.p2.y(),
                                          r.p2.z(),
                                          r.r1.x(),
                                          r.r1.y(),
                                          r.r1.z(),
                                          r.r2.x(),
                                          r.r2.y(),
                                          r.r2.z(),
                                          r.yaw,
                                          r.d,
                                          r.theta,
                                          r.yaw_ref,
                                          r.d_ref,
                                          r.theta_ref,
                                          r.sync_error_s,
                                          r.mpc_ms1,
                                          r.mpc_ms2,
                                          r.clearance_m,
                                          static_cast<double>(static_cast<int>(r.rule)),
                                          r.taut ? 1.0 : 0.0,
                                          r.rope_low_z};
      std::copy(values, values + kLogColumns, out + kLogColumns * i);
    }
    return TP_OK;
  });
}

TP_API int tp_flight_write_csv(const tp_flight* flight, const char* sim_csv,
                               const char* trajectory_csv) {
  return Guard(__func__, [&] {
    RequireNonNull(flight, "flight");
    try {
      if (sim_csv != nullptr) {
        tetherplan::WriteFileAtomically(
            sim_csv, [&](std::ostream& out) { tetherplan::WriteSimCsv(flight->sim, out); });
      }
      if (trajectory_csv != nullptr) {
        if (!flight->plan.valid) {
          throw Error(TP_ERR_INVALID_ARGUMENT, "the flight has no valid trajectories");
        }
        tetherplan::WriteFileAtomically(trajectory_csv, [&](std::ostream& out) {
          tetherplan::WriteTrajectoryCsv(flight->plan.trajectories.uav, 100.0, out);
        });
      }
    } catch (const std::runtime_error& e) {
      if (dynamic_cast<const Error*>(&e) != nullptr) throw;
      throw Error(TP_ERR_IO, e.what());
    }
    return TP_OK;
  });
}

}  // extern "C"
