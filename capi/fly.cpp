// C entry points for flying a plan: flight trajectories and the closed-loop simulation.

#include "capi/firewall.h"
#include "capi/handles.h"
#include "core/execution/flight_plan.h"
#include "core/execution/sim.h"
#include "core/util/atomic_file.h"

#include <algorithm>
#include <cstring>
#include <memory>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::RequireCapacity;
using tetherplan::capi::RequireFinite;
using tetherplan::capi::RequireNonNull;
using tetherplan::capi::RequireVersion;

struct tp_flight {
  tetherplan::FlightPlan plan;
  tetherplan::SimResult sim;
};

namespace {

constexpr int kLogColumns = 26;  // the columns of tetherplan::SimCsvHeader()

tetherplan::SimOptions ToSimOptions(const tp_fly_options& o) {
  tetherplan::SimOptions sim;
  sim.physics_rate_hz = o.physics_rate;
  sim.control_rate_hz = o.control_rate;
  sim.publish_period_s = o.publish_period;
  sim.log_rate_hz = o.log_rate;
  sim.position_noise_m = o.position_noise;
  sim.wind_mps2 = Eigen::Vector3d(o.wind[0], o.wind[1], o.wind[2]);
  sim.wind_gust_mps2 = o.wind_gust;
  sim.command_delay_s = o.command_delay;
  sim.seed = o.seed;
  sim.hover_after_s = o.hover_after;
  sim.monitor_clearance = o.monitor_clearance != 0;
  tetherplan::ValidateSimOptions(sim);
  return sim;
}

void WriteText(const std::string& text, char* out, size_t capacity, size_t* required) {
  RequireCapacity(text.size() + 1, capacity, required, "text");
  RequireNonNull(out, "text");
  std::memcpy(out, text.c_str(), text.size() + 1);
}

}  // namespace

extern "C" {

TP_API int tp_scene_with_margin(const tp_scene* scene, double margin, tp_scene** out) {
  return Guard(__func__, [&] {
    RequireNonNull(scene, "scene");
    RequireNonNull(out, "out");
    *out = nullptr;
    auto handle = std::make_unique<tp_scene>();
    handle->scene = std::make_shared<const tetherplan::Scene>(
        tetherplan::WithTrackingMargin(scene->scene->scenario(), margin));
    *out = handle.release();
    return TP_OK;
  });
}

TP_API int tp_fly_options_init(tp_fly_options* opts, unsigned int version) {
  return Guard(__func__, [&] {
    RequireNonNull(opts, "opts");
    RequireVersion(version, TP_FLY_OPTIONS_VERSION, "tp_fly_options");
    const tetherplan::SimOptions sim;
    const tetherplan::FlightLimits limits;
    tp_fly_options o{};
    o.version = version;
    o.v_max = limits.v_max_mps;
    o.a_max = limits.a_max_mps2;
    o.tracking_margin = 0.02;
    o.physics_rate = sim.physics_rate_hz;
    o.control_rate = sim.control_rate_hz;
    o.publish_period = sim.publish_period_s;
    o.log_rate = sim.log_rate_hz;
    o.position_noise = sim.position_noise_m;
    for (int i = 0; i < 3; ++i) o.wind[i] = sim.wind_mps2[i];
    o.wind_gust = sim.wind_gust_mps2;
    o.command_delay = sim.command_delay_s;
    o.seed = sim.seed;
    o.hover_after = sim.hover_after_s;
    o.monitor_clearance = sim.monitor_clearance ? 1 : 0;
    *opts = o;
    return TP_OK;
  });
}

TP_API int tp_scene_fly_options(const tp_scene* scene, tp_fly_options* opts) {
  return Guard(__func__, [&] {
    RequireNonNull(scene, "scene");
    RequireNonNull(opts, "opts");
    RequireVersion(opts->version, TP_FLY_OPTIONS_VERSION, "tp_fly_options");
    opts->v_max = scene->scene->scenario().flight.v_max_mps;
    opts->a_max = scene->scene->scenario().flight.a_max_mps2;
    return TP_OK;
  });
}

TP_API int tp_fly_options_default_disturbance(tp_fly_options* opts) {
  return Guard(__func__, [&] {
    RequireNonNull(opts, "opts");
    RequireVersion(opts->version, TP_FLY_OPTIONS_VERSION, "tp_fly_options");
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
    RequireNonNull(scene, "scene");
    RequireNonNull(path, "path");
    RequireNonNull(out, "out");
    *out = nullptr;
    tp_fly_options defaults;
    if (opts == nullptr) {
      tp_fly_options_init(&defaults, TP_FLY_OPTIONS_VERSION);
      tp_scene_fly_options(scene, &defaults);
      opts = &defaults;
    }
    RequireVersion(opts->version, TP_FLY_OPTIONS_VERSION, "tp_fly_options");
    if (path->result.status != tetherplan::PlanStatus::kSolved) {
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  std::string("only a solved path can be flown; this one is ") +
                      tetherplan::ToString(path->result.status));
    }
    if (!std::isfinite(opts->tracking_margin) || opts->tracking_margin < 0) {
      throw Error(TP_ERR_INVALID_ARGUMENT, "tracking_margin must be finite and >= 0, got " +
                                               std::to_string(opts->tracking_margin));
    }
    const tetherplan::SimOptions sim_options = ToSimOptions(*opts);
    const tetherplan::Scene& flown = *scene->scene;
    // The trajectories are checked against the grown body so that tracking errors up to the
    // margin stay collision-free in the real scene, where the monitor watches the flight.
    std::unique_ptr<const tetherplan::Scene> grown;
    if (opts->tracking_margin > 0) {
      grown = std::make_unique<const tetherplan::Scene>(
          tetherplan::WithTrackingMargin(flown.scenario(), opts->tracking_margin));
    }
    auto flight = std::make_unique<tp_flight>();
    flight->plan = tetherplan::PlanFlight(grown ? *grown : flown, path->result.formation,
                                          tetherplan::TrajectoryLimits{opts->v_max, opts->a_max});
    if (flight->plan.valid) {
      std::function<void(double)> progress;
      if (opts->progress != nullptr) {
        const tp_progress_fn callback = opts->progress;
        void* user = opts->progress_user;
        progress = [callback, user](double fraction) { callback(fraction, user); };
      }
      flight->sim = tetherplan::Simulate(flown, flight->plan.trajectories, sim_options, progress);
    }
    *out = flight.release();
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
    RequireNonNull(flight, "flight");
    RequireNonNull(out, "out");
    *out = nullptr;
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

TP_API const char* tp_flight_log_header(void) { return tetherplan::SimCsvHeader(); }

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
