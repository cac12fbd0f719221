// tp_struct_layout: the size and offsets of every public struct, as this library was compiled.
// tests/python/test_layout.py checks that the table covers every struct and field the header
// declares, and that the ctypes mirrors agree with it.

#include "capi/firewall.h"

#include <cstddef>
#include <cstring>
#include <iterator>
#include <string>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::RequireNonNull;

namespace {

struct FieldLayout {
  const char* name;
  std::size_t size;
  std::size_t offset;
};

struct StructLayout {
  const char* name;
  std::size_t size;
  const FieldLayout* fields;
  std::size_t field_count;
};

// One entry per field: its name, size and offset all come from the compiler.
#define TP_FIELD(type, field) \
  FieldLayout { #field, sizeof(type::field), offsetof(type, field) }
#define TP_STRUCT(type, fields) \
  StructLayout { #type, sizeof(type), fields, std::size(fields) }

constexpr FieldLayout kCatenary[] = {
    TP_FIELD(tp_catenary, a),         TP_FIELD(tp_catenary, b),
    TP_FIELD(tp_catenary, c),         TP_FIELD(tp_catenary, horizontal_span),
    TP_FIELD(tp_catenary, direction), TP_FIELD(tp_catenary, lowest_point),
    TP_FIELD(tp_catenary, sag),       TP_FIELD(tp_catenary, vertical),
};

constexpr FieldLayout kFormationLimits[] = {
    TP_FIELD(tp_formation_limits, distance_min),
    TP_FIELD(tp_formation_limits, distance_max),
    TP_FIELD(tp_formation_limits, theta_min),
    TP_FIELD(tp_formation_limits, theta_max),
};

constexpr FieldLayout kBodyOptions[] = {
    TP_FIELD(tp_body_options, version),           TP_FIELD(tp_body_options, uav_radius),
    TP_FIELD(tp_body_options, horizontal_offset), TP_FIELD(tp_body_options, thickness),
    TP_FIELD(tp_body_options, vertical_margin),   TP_FIELD(tp_body_options, directions),
};

constexpr FieldLayout kSceneInfo[] = {
    TP_FIELD(tp_scene_info, rope_length), TP_FIELD(tp_scene_info, body),
    TP_FIELD(tp_scene_info, bounds_min),  TP_FIELD(tp_scene_info, bounds_max),
    TP_FIELD(tp_scene_info, limits),      TP_FIELD(tp_scene_info, start),
    TP_FIELD(tp_scene_info, goal),        TP_FIELD(tp_scene_info, obstacle_count),
    TP_FIELD(tp_scene_info, v_max),       TP_FIELD(tp_scene_info, a_max),
};

constexpr FieldLayout kLoadOptions[] = {
    TP_FIELD(tp_load_options, version),
    TP_FIELD(tp_load_options, max_file_bytes),
    TP_FIELD(tp_load_options, max_obstacles),
    TP_FIELD(tp_load_options, max_scene_triangles),
    TP_FIELD(tp_load_options, max_mesh_file_bytes),
    TP_FIELD(tp_load_options, checker),
};

constexpr FieldLayout kObstacleReport[] = {
    TP_FIELD(tp_obstacle_report, triangles),       TP_FIELD(tp_obstacle_report, vertices),
    TP_FIELD(tp_obstacle_report, triangles_read),  TP_FIELD(tp_obstacle_report, triangles_dropped),
    TP_FIELD(tp_obstacle_report, vertices_welded), TP_FIELD(tp_obstacle_report, closed),
    TP_FIELD(tp_obstacle_report, bounds_min),      TP_FIELD(tp_obstacle_report, bounds_max),
};

constexpr FieldLayout kPlanOptions[] = {
    TP_FIELD(tp_plan_options, version),       TP_FIELD(tp_plan_options, algorithm),
    TP_FIELD(tp_plan_options, time_limit),    TP_FIELD(tp_plan_options, seed),
    TP_FIELD(tp_plan_options, simplify),      TP_FIELD(tp_plan_options, motion_resolution),
    TP_FIELD(tp_plan_options, simplify_time), TP_FIELD(tp_plan_options, override_endpoints),
    TP_FIELD(tp_plan_options, start),         TP_FIELD(tp_plan_options, goal),
    TP_FIELD(tp_plan_options, cancel),  // NOLINT(bugprone-sizeof-expression): a pointer field
    TP_FIELD(tp_plan_options, threads),
};

constexpr FieldLayout kPlanStats[] = {
    TP_FIELD(tp_plan_stats, planning_time),
    TP_FIELD(tp_plan_stats, simplification_time),
    TP_FIELD(tp_plan_stats, validity_checks),
    TP_FIELD(tp_plan_stats, raw_waypoints),
    TP_FIELD(tp_plan_stats, simplification_reverted),
    TP_FIELD(tp_plan_stats, uav1_length),
    TP_FIELD(tp_plan_stats, uav2_length),
};

constexpr FieldLayout kPathProvenance[] = {
    TP_FIELD(tp_path_provenance, version),           TP_FIELD(tp_path_provenance, planned),
    TP_FIELD(tp_path_provenance, algorithm),         TP_FIELD(tp_path_provenance, seed),
    TP_FIELD(tp_path_provenance, time_limit),        TP_FIELD(tp_path_provenance, simplify),
    TP_FIELD(tp_path_provenance, simplify_time),     TP_FIELD(tp_path_provenance, max_checks),
    TP_FIELD(tp_path_provenance, motion_resolution),
};

constexpr FieldLayout kMpcOptions[] = {
    TP_FIELD(tp_mpc_options, version),
    TP_FIELD(tp_mpc_options, horizon_steps),
    TP_FIELD(tp_mpc_options, step),
    TP_FIELD(tp_mpc_options, state_weight),
    TP_FIELD(tp_mpc_options, terminal_state_weight),
    TP_FIELD(tp_mpc_options, input_weight),
    TP_FIELD(tp_mpc_options, input_rate_weight),
    TP_FIELD(tp_mpc_options, thrust_min),
    TP_FIELD(tp_mpc_options, thrust_max),
    TP_FIELD(tp_mpc_options, roll_ref_max),
    TP_FIELD(tp_mpc_options, pitch_ref_max),
    TP_FIELD(tp_mpc_options, separation_weight),
    TP_FIELD(tp_mpc_options, separation_min),
    TP_FIELD(tp_mpc_options, separation_max),
    TP_FIELD(tp_mpc_options, algorithm),
    TP_FIELD(tp_mpc_options, ftol_rel),
    TP_FIELD(tp_mpc_options, xtol_rel),
    TP_FIELD(tp_mpc_options, max_evaluations),
    TP_FIELD(tp_mpc_options, max_time),
    TP_FIELD(tp_mpc_options, gravity),
    TP_FIELD(tp_mpc_options, drag),
    TP_FIELD(tp_mpc_options, gain_roll),
    TP_FIELD(tp_mpc_options, gain_pitch),
    TP_FIELD(tp_mpc_options, tau_roll),
    TP_FIELD(tp_mpc_options, tau_pitch),
};

constexpr FieldLayout kMpcSolution[] = {
    TP_FIELD(tp_mpc_solution, u0),          TP_FIELD(tp_mpc_solution, cost),
    TP_FIELD(tp_mpc_solution, evaluations), TP_FIELD(tp_mpc_solution, nlopt_result),
    TP_FIELD(tp_mpc_solution, solve_time),
};

constexpr FieldLayout kFlyOptions[] = {
    TP_FIELD(tp_fly_options, version),
    TP_FIELD(tp_fly_options, v_max),
    TP_FIELD(tp_fly_options, a_max),
    TP_FIELD(tp_fly_options, tracking_margin),
    TP_FIELD(tp_fly_options, physics_rate),
    TP_FIELD(tp_fly_options, control_rate),
    TP_FIELD(tp_fly_options, publish_period),
    TP_FIELD(tp_fly_options, log_rate),
    TP_FIELD(tp_fly_options, position_noise),
    TP_FIELD(tp_fly_options, wind),
    TP_FIELD(tp_fly_options, wind_gust),
    TP_FIELD(tp_fly_options, command_delay),
    TP_FIELD(tp_fly_options, seed),
    TP_FIELD(tp_fly_options, hover_after),
    TP_FIELD(tp_fly_options, monitor_clearance),
    TP_FIELD(tp_fly_options, progress),
    TP_FIELD(tp_fly_options, progress_user),
    TP_FIELD(tp_fly_options, cancel),  // NOLINT(bugprone-sizeof-expression): a pointer field
    TP_FIELD(tp_fly_options, rope_model),
    TP_FIELD(tp_fly_options, plant_model),
    TP_FIELD(tp_fly_options, monitor_rope),
    TP_FIELD(tp_fly_options, rope_nodes),
    TP_FIELD(tp_fly_options, rope_substeps),
    TP_FIELD(tp_fly_options, rope_iterations),
    TP_FIELD(tp_fly_options, rope_radius),
    TP_FIELD(tp_fly_options, rope_linear_drag),
    TP_FIELD(tp_fly_options, rope_quadratic_drag),
    TP_FIELD(tp_fly_options, rope_compliance),
    TP_FIELD(tp_fly_options, certify_repair),
    TP_FIELD(tp_fly_options, certify_max_rounds),
    TP_FIELD(tp_fly_options, certify_speed_step),
};

constexpr FieldLayout kFlightSummary[] = {
    TP_FIELD(tp_flight_summary, valid),
    TP_FIELD(tp_flight_summary, refinements),
    TP_FIELD(tp_flight_summary, waypoints),
    TP_FIELD(tp_flight_summary, flight_time),
    TP_FIELD(tp_flight_summary, simulated_time),
    TP_FIELD(tp_flight_summary, samples),
    TP_FIELD(tp_flight_summary, position_error_max),
    TP_FIELD(tp_flight_summary, position_error_rms),
    TP_FIELD(tp_flight_summary, position_error_max_overall),
    TP_FIELD(tp_flight_summary, position_error_rms_overall),
    TP_FIELD(tp_flight_summary, yaw_error_max),
    TP_FIELD(tp_flight_summary, distance_error_max),
    TP_FIELD(tp_flight_summary, theta_error_max),
    TP_FIELD(tp_flight_summary, collisions),
    TP_FIELD(tp_flight_summary, taut_samples),
    TP_FIELD(tp_flight_summary, rule_violations),
    TP_FIELD(tp_flight_summary, min_clearance),
    TP_FIELD(tp_flight_summary, mpc_solves),
    TP_FIELD(tp_flight_summary, mpc_failures),
    TP_FIELD(tp_flight_summary, mpc_ms_median),
    TP_FIELD(tp_flight_summary, mpc_ms_p99),
    TP_FIELD(tp_flight_summary, mpc_ms_max),
    TP_FIELD(tp_flight_summary, sync_error_max),
    TP_FIELD(tp_flight_summary, sync_error_mean),
    TP_FIELD(tp_flight_summary, sync_lookup_us_mean),
    TP_FIELD(tp_flight_summary, wall_time),
    TP_FIELD(tp_flight_summary, real_time_factor),
};

constexpr FieldLayout kFlightRopeSummary[] = {
    TP_FIELD(tp_flight_rope_summary, rope_model),
    TP_FIELD(tp_flight_rope_summary, plant_model),
    TP_FIELD(tp_flight_rope_summary, monitored),
    TP_FIELD(tp_flight_rope_summary, nodes),
    TP_FIELD(tp_flight_rope_summary, clearance_min),
    TP_FIELD(tp_flight_rope_summary, uav_clearance_min),
    TP_FIELD(tp_flight_rope_summary, rope_collisions),
    TP_FIELD(tp_flight_rope_summary, uav_collisions),
    TP_FIELD(tp_flight_rope_summary, deviation_max),
    TP_FIELD(tp_flight_rope_summary, outside_body_max),
    TP_FIELD(tp_flight_rope_summary, outside_body_samples),
    TP_FIELD(tp_flight_rope_summary, tension_max),
};

constexpr FieldLayout kFlightCertification[] = {
    TP_FIELD(tp_flight_certification, certified),
    TP_FIELD(tp_flight_certification, speed_factor),
    TP_FIELD(tp_flight_certification, rounds),
    TP_FIELD(tp_flight_certification, outside_body_max_m),
    TP_FIELD(tp_flight_certification, rope_clearance_min_m),
};

constexpr StructLayout kStructs[] = {
    TP_STRUCT(tp_catenary, kCatenary),
    TP_STRUCT(tp_formation_limits, kFormationLimits),
    TP_STRUCT(tp_body_options, kBodyOptions),
    TP_STRUCT(tp_scene_info, kSceneInfo),
    TP_STRUCT(tp_obstacle_report, kObstacleReport),
    TP_STRUCT(tp_plan_options, kPlanOptions),
    TP_STRUCT(tp_plan_stats, kPlanStats),
    TP_STRUCT(tp_path_provenance, kPathProvenance),
    TP_STRUCT(tp_mpc_options, kMpcOptions),
    TP_STRUCT(tp_mpc_solution, kMpcSolution),
    TP_STRUCT(tp_fly_options, kFlyOptions),
    TP_STRUCT(tp_flight_summary, kFlightSummary),
    TP_STRUCT(tp_flight_rope_summary, kFlightRopeSummary),
    TP_STRUCT(tp_flight_certification, kFlightCertification),
    TP_STRUCT(tp_load_options, kLoadOptions),
};

#undef TP_STRUCT
#undef TP_FIELD

const StructLayout& FindStruct(const char* name) {
  for (const StructLayout& layout : kStructs) {
    if (std::strcmp(layout.name, name) == 0) return layout;
  }
  throw Error(TP_ERR_INVALID_ARGUMENT, std::string("unknown struct '") + name + "'");
}

const FieldLayout& FindField(const StructLayout& layout, const char* name) {
  for (std::size_t i = 0; i < layout.field_count; ++i) {
    if (std::strcmp(layout.fields[i].name, name) == 0) return layout.fields[i];
  }
  throw Error(TP_ERR_INVALID_ARGUMENT, std::string(layout.name) + " has no field '" + name + "'");
}

}  // namespace

extern "C" TP_API int tp_struct_layout(const char* struct_name, const char* field_name,
                                       size_t* out_size, size_t* out_offset) {
  return Guard(__func__, [&] {
    RequireNonNull(struct_name, "struct_name");
    RequireNonNull(out_size, "out_size");
    RequireNonNull(out_offset, "out_offset");
    const StructLayout& layout = FindStruct(struct_name);
    if (field_name == nullptr) {
      *out_size = layout.size;
      *out_offset = 0;
    } else {
      const FieldLayout& field = FindField(layout, field_name);
      *out_size = field.size;
      *out_offset = field.offset;
    }
    return TP_OK;
  });
}
