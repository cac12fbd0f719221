// C entry points for scenes, state validity and planning.

#include "core/world/scene.h"
#include "capi/conversions.h"
#include "capi/firewall.h"
#include "capi/handles.h"
#include "core/planning/formation_planner.h"

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::PlanStatusFromC;
using tetherplan::capi::RequireCapacity;
using tetherplan::capi::RequireFinite;
using tetherplan::capi::RequireNonNull;
using tetherplan::capi::RequireVersion;
using tetherplan::capi::StateRuleFromC;

namespace {

int StatusOf(tetherplan::ScenarioError::Kind kind) {
  switch (kind) {
    case tetherplan::ScenarioError::Kind::kIo:
      return TP_ERR_IO;
    case tetherplan::ScenarioError::Kind::kParse:
      return TP_ERR_PARSE;
    case tetherplan::ScenarioError::Kind::kInvalid:
      return TP_ERR_INVALID_ARGUMENT;
  }
  return TP_ERR_INTERNAL;
}

const tetherplan::Scene& SceneOf(const tp_scene* scene) {
  RequireNonNull(scene, "scene");
  return *scene->scene;
}

void CopyState(const tetherplan::FormationState& state, double* out) {
  std::copy(state.data(), state.data() + 6, out);
}

// Algorithm names live in static storage so option structs can point at them.
const char* StoredAlgorithmName(const std::string& name) {
  for (const std::string& known : tetherplan::PlannerNames()) {
    if (known == name) return known.c_str();
  }
  throw Error(TP_ERR_INVALID_ARGUMENT, "unknown planner '" + name + "'");
}

void FillOptions(const tetherplan::PlanRequest& request, tp_plan_options* opts) {
  opts->algorithm = StoredAlgorithmName(request.algorithm);
  opts->time_limit = request.time_limit_s;
  opts->seed = request.seed;
  opts->simplify = request.simplify ? 1 : 0;
  opts->motion_resolution = request.motion_resolution_m;
  opts->simplify_time = request.simplify_time_s;
  opts->override_endpoints = request.override_endpoints ? 1 : 0;
  CopyState(request.start, opts->start);
  CopyState(request.goal, opts->goal);
}

}  // namespace

extern "C" {

TP_API int tp_scene_load(tp_scene** out, const char* path) {
  return Guard(__func__, [&] {
    RequireNonNull(out, "out");
    *out = nullptr;
    RequireNonNull(path, "path");
    try {
      auto handle = std::make_unique<tp_scene>();
      handle->scene = tetherplan::Scene::Load(path);
      *out = handle.release();
    } catch (const tetherplan::ScenarioError& e) {
      throw Error(StatusOf(e.kind()), e.what());
    }
    return TP_OK;
  });
}

TP_API void tp_scene_free(tp_scene* scene) { delete scene; }

TP_API const char* tp_state_rule_string(int rule) {
  tetherplan::StateRule value;
  return StateRuleFromC(rule, &value) ? tetherplan::ToString(value) : "unknown rule";
}

TP_API const char* tp_state_rule_name(int rule) {
  tetherplan::StateRule value;
  return StateRuleFromC(rule, &value) ? tetherplan::StateRuleName(value) : "unknown";
}

TP_API int tp_scene_check(const tp_scene* scene, const double state[6], int* out_rule) {
  return Guard(__func__, [&] {
    const tetherplan::Scene& s = SceneOf(scene);
    RequireNonNull(state, "state");
    RequireNonNull(out_rule, "out_rule");
    *out_rule = static_cast<int>(s.Check(Eigen::Map<const tetherplan::FormationState>(state)));
    return TP_OK;
  });
}

TP_API int tp_scene_check_many(const tp_scene* scene, const double* states, size_t n,
                               int* out_rules) {
  return Guard(__func__, [&] {
    const tetherplan::Scene& s = SceneOf(scene);
    RequireNonNull(states, "states");
    RequireNonNull(out_rules, "out_rules");
    tetherplan::CollisionScratch scratch(s);
    for (size_t i = 0; i < n; ++i) {
      const tetherplan::FormationState state =
          Eigen::Map<const tetherplan::FormationState>(states + 6 * i);
      out_rules[i] = static_cast<int>(s.Check(state, &scratch));
    }
    return TP_OK;
  });
}

TP_API int tp_scene_get_info(const tp_scene* scene, tp_scene_info* out) {
  return Guard(__func__, [&] {
    const tetherplan::Scenario& s = SceneOf(scene).scenario();
    RequireNonNull(out, "out");
    tp_scene_info info;
    info.rope_length = s.rope_length_m;
    info.body.version = TP_BODY_OPTIONS_VERSION;
    info.body.uav_radius = s.body.uav_radius_m;
    info.body.horizontal_offset = s.body.horizontal_offset_m;
    info.body.thickness = s.body.thickness_m;
    info.body.vertical_margin = s.body.vertical_margin_m;
    info.body.directions = s.body.directions;
    for (int i = 0; i < 3; ++i) {
      info.bounds_min[i] = s.bounds_min_m[i];
      info.bounds_max[i] = s.bounds_max_m[i];
    }
    info.limits = {s.limits.distance_min_m, s.limits.distance_max_m, s.limits.theta_min_rad,
                   s.limits.theta_max_rad};
    CopyState(s.start, info.start);
    CopyState(s.goal, info.goal);
    info.obstacle_count = s.obstacles.size();
    info.v_max = s.flight.v_max_mps;
    info.a_max = s.flight.a_max_mps2;
    *out = info;
    return TP_OK;
  });
}

TP_API int tp_scene_name(const tp_scene* scene, char* name, size_t capacity, size_t* required) {
  return Guard(__func__, [&] {
    const std::string& value = SceneOf(scene).scenario().name;
    RequireCapacity(value.size() + 1, capacity, required, "name");
    RequireNonNull(name, "name");
    std::memcpy(name, value.c_str(), value.size() + 1);
    return TP_OK;
  });
}

TP_API int tp_scene_obstacle_mesh(const tp_scene* scene, size_t index, double* vertices_xyz,
                                  size_t vertex_capacity, size_t* vertex_count, int32_t* triangles,
                                  size_t triangle_capacity, size_t* triangle_count) {
  return Guard(__func__, [&] {
    const tetherplan::Scene& s = SceneOf(scene);
    if (index >= s.obstacle_meshes().size()) {
      throw Error(TP_ERR_INVALID_ARGUMENT, "obstacle index " + std::to_string(index) +
                                               " out of range (the scene has " +
                                               std::to_string(s.obstacle_meshes().size()) + ")");
    }
    const tetherplan::TriangleMesh& mesh = s.obstacle_meshes()[index];
    if (vertex_count != nullptr) *vertex_count = mesh.vertices.size();
    RequireCapacity(mesh.triangles.size(), triangle_capacity, triangle_count, "triangles");
    RequireCapacity(mesh.vertices.size(), vertex_capacity, vertex_count, "vertices_xyz");
    RequireNonNull(vertices_xyz, "vertices_xyz");
    RequireNonNull(triangles, "triangles");
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
      std::copy(mesh.vertices[i].data(), mesh.vertices[i].data() + 3, vertices_xyz + 3 * i);
    }
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      for (int j = 0; j < 3; ++j) triangles[3 * t + j] = mesh.triangles[t][j];
    }
    return TP_OK;
  });
}

TP_API int tp_plan_options_init(tp_plan_options* opts, unsigned int version) {
  return Guard(__func__, [&] {
    RequireNonNull(opts, "opts");
    RequireVersion(version, TP_PLAN_OPTIONS_VERSION, "tp_plan_options");
    opts->version = version;
    FillOptions(tetherplan::PlanRequest{}, opts);
    return TP_OK;
  });
}

TP_API int tp_scene_plan_options(const tp_scene* scene, tp_plan_options* opts) {
  return Guard(__func__, [&] {
    const tetherplan::Scene& s = SceneOf(scene);
    RequireNonNull(opts, "opts");
    RequireVersion(opts->version, TP_PLAN_OPTIONS_VERSION, "tp_plan_options");
    FillOptions(tetherplan::RequestFromScenario(s.scenario()), opts);
    return TP_OK;
  });
}

TP_API const char* tp_plan_status_string(int status) {
  tetherplan::PlanStatus value;
  return PlanStatusFromC(status, &value) ? tetherplan::ToString(value) : "unknown";
}

TP_API int tp_plan(const tp_scene* scene, const tp_plan_options* opts, tp_path** out_path) {
  return Guard(__func__, [&] {
    RequireNonNull(out_path, "out_path");
    *out_path = nullptr;
    const tetherplan::Scene& s = SceneOf(scene);
    tetherplan::PlanRequest request = tetherplan::RequestFromScenario(s.scenario());
    if (opts != nullptr) {
      RequireVersion(opts->version, TP_PLAN_OPTIONS_VERSION, "tp_plan_options");
      RequireNonNull(opts->algorithm, "opts->algorithm");
      request.algorithm = opts->algorithm;
      request.time_limit_s = opts->time_limit;
      request.seed = opts->seed;
      request.simplify = opts->simplify != 0;
      request.motion_resolution_m = opts->motion_resolution;
      request.simplify_time_s = opts->simplify_time;
      request.override_endpoints = opts->override_endpoints != 0;
      if (request.override_endpoints) {
        RequireFinite(opts->start, 6, "opts->start");
        RequireFinite(opts->goal, 6, "opts->goal");
        request.start = Eigen::Map<const tetherplan::FormationState>(opts->start);
        request.goal = Eigen::Map<const tetherplan::FormationState>(opts->goal);
      }
    }
    auto path = std::make_unique<tp_path>();
    path->scenario_name = s.scenario().name;
    path->rope_length_m = s.scenario().rope_length_m;
    path->result = tetherplan::PlanFormationPath(s, request);
    *out_path = path.release();
    return TP_OK;
  });
}

TP_API int tp_path_from_formation(const tp_scene* scene, const double* formation, size_t n,
                                  double motion_resolution, tp_path** out_path) {
  return Guard(__func__, [&] {
    RequireNonNull(out_path, "out_path");
    *out_path = nullptr;
    const tetherplan::Scene& s = SceneOf(scene);
    RequireNonNull(formation, "formation");
    RequireFinite(formation, 6 * n, "formation");
    std::vector<tetherplan::FormationState> states(n);
    for (size_t i = 0; i < n; ++i) {
      states[i] = Eigen::Map<const tetherplan::FormationState>(formation + 6 * i);
    }
    auto path = std::make_unique<tp_path>();
    path->scenario_name = s.scenario().name;
    path->rope_length_m = s.scenario().rope_length_m;
    path->result = tetherplan::CheckedPath(s, states, motion_resolution);
    *out_path = path.release();
    return TP_OK;
  });
}

TP_API void tp_path_free(tp_path* path) { delete path; }

TP_API int tp_path_outcome(const tp_path* path, int* out_status, int* out_failed_rule) {
  return Guard(__func__, [&] {
    RequireNonNull(path, "path");
    RequireNonNull(out_status, "out_status");
    *out_status = static_cast<int>(path->result.status);
    if (out_failed_rule != nullptr) *out_failed_rule = static_cast<int>(path->result.failed_rule);
    return TP_OK;
  });
}

TP_API int tp_path_stats(const tp_path* path, tp_plan_stats* out) {
  return Guard(__func__, [&] {
    RequireNonNull(path, "path");
    RequireNonNull(out, "out");
    const tetherplan::PlanStats& s = path->result.stats;
    *out =
        tp_plan_stats{s.planning_time_s,   s.simplification_time_s,           s.validity_checks,
                      s.raw_waypoints,     s.simplification_reverted ? 1 : 0, s.uav1_path_length_m,
                      s.uav2_path_length_m};
    return TP_OK;
  });
}

TP_API int tp_path_formation(const tp_path* path, double* out, size_t capacity, size_t* count) {
  return Guard(__func__, [&] {
    RequireNonNull(path, "path");
    const auto& formation = path->result.formation;
    RequireCapacity(formation.size(), capacity, count, "out");
    if (!formation.empty()) RequireNonNull(out, "out");
    for (size_t i = 0; i < formation.size(); ++i) CopyState(formation[i], out + 6 * i);
    return TP_OK;
  });
}

TP_API int tp_path_uav(const tp_path* path, int uav, double* out, size_t capacity, size_t* count) {
  return Guard(__func__, [&] {
    RequireNonNull(path, "path");
    if (uav != 1 && uav != 2) {
      throw Error(TP_ERR_INVALID_ARGUMENT, "uav must be 1 or 2, got " + std::to_string(uav));
    }
    const auto& points = uav == 1 ? path->result.uav1 : path->result.uav2;
    RequireCapacity(points.size(), capacity, count, "out");
    if (!points.empty()) RequireNonNull(out, "out");
    for (size_t i = 0; i < points.size(); ++i) {
      std::copy(points[i].data(), points[i].data() + 3, out + 3 * i);
    }
    return TP_OK;
  });
}

TP_API int tp_path_save_json(const tp_path* path, const char* file) {
  return Guard(__func__, [&] {
    RequireNonNull(path, "path");
    RequireNonNull(file, "file");
    try {
      tetherplan::WritePathJson(file, path->scenario_name, path->rope_length_m, path->result);
    } catch (const std::runtime_error& e) {
      throw Error(TP_ERR_IO, e.what());
    }
    return TP_OK;
  });
}

}  // extern "C"
