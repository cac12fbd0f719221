// C entry points for scenes and state validity.

#include "core/world/scene.h"
#include "capi/conversions.h"
#include "capi/firewall.h"
#include "capi/handles.h"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::RequireCapacity;
using tetherplan::capi::RequireNonNull;
using tetherplan::capi::RequireVersion;
using tetherplan::capi::SceneOf;
using tetherplan::capi::StateRuleFromC;
using tetherplan::capi::WriteText;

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

// The caps of tp_load_options hold every value of LoadLimits' fields, and back.
static_assert(sizeof(std::uintmax_t) == sizeof(uint64_t) &&
                  sizeof(tetherplan::LoadLimits::max_obstacles) == sizeof(size_t),
              "tp_load_options and LoadLimits differ");

// The body of tp_scene_load*: sets *out to the loaded scene, NULL on failure. `checker`: a
// tp_checker (TP_CHECKER_SCENARIO: the scenario's).
int LoadScene(tp_scene** out, const char* path, const tetherplan::LoadLimits& limits, int checker,
              const std::vector<tetherplan::ScenarioOverride>& overrides = {}) {
  RequireNonNull(out, "out");
  *out = nullptr;
  RequireNonNull(path, "path");
  tetherplan::Checker chosen = tetherplan::Checker::kSat;
  if (checker != TP_CHECKER_SCENARIO && !tetherplan::capi::CheckerFromC(checker, &chosen)) {
    throw Error(TP_ERR_INVALID_ARGUMENT,
                "opts->checker must be a tp_checker, got " + std::to_string(checker));
  }
  try {
    auto handle = std::make_unique<tp_scene>();
    handle->scene = tetherplan::Scene::Load(
        path, limits, overrides,
        checker == TP_CHECKER_SCENARIO ? std::nullopt : std::optional<tetherplan::Checker>(chosen));
    *out = handle.release();
  } catch (const tetherplan::ScenarioError& e) {
    throw Error(StatusOf(e.kind()), e.what());
  }
  return TP_OK;
}

// Throws TP_ERR_INVALID_ARGUMENT unless `index` names one of the scene's obstacles.
void RequireObstacleIndex(const tetherplan::Scene& scene, size_t index) {
  const size_t count = scene.obstacle_meshes().size();
  if (index >= count) {
    throw Error(TP_ERR_INVALID_ARGUMENT, "obstacle index " + std::to_string(index) +
                                             " out of range (the scene has " +
                                             std::to_string(count) + ")");
  }
}

// What a tp_load_options says (NULL: the defaults).
struct LoadSettings {
  tetherplan::LoadLimits limits;
  int checker = TP_CHECKER_SCENARIO;
};

LoadSettings SettingsOf(const tp_load_options* opts) {
  LoadSettings settings;
  if (opts != nullptr) {
    RequireVersion(opts->version, 1, TP_LOAD_OPTIONS_VERSION, "tp_load_options");
    settings.limits.max_file_bytes = opts->max_file_bytes;
    settings.limits.max_obstacles = opts->max_obstacles;
    settings.limits.max_scene_triangles = opts->max_scene_triangles;
    settings.limits.max_mesh_file_bytes = opts->max_mesh_file_bytes;
    if (opts->version >= 2) settings.checker = opts->checker;
  }
  return settings;
}

}  // namespace

extern "C" {

TP_API int tp_scene_load(tp_scene** out, const char* path) {
  return Guard(__func__,
               [&] { return LoadScene(out, path, tetherplan::LoadLimits{}, TP_CHECKER_SCENARIO); });
}

TP_API int tp_load_options_init(tp_load_options* opts, unsigned int version) {
  return Guard(__func__, [&] {
    RequireNonNull(opts, "opts");
    RequireVersion(version, 1, TP_LOAD_OPTIONS_VERSION, "tp_load_options");
    const tetherplan::LoadLimits defaults;
    // Field by field: a version-1 struct has no room for the fields after them.
    opts->version = version;
    opts->max_file_bytes = defaults.max_file_bytes;
    opts->max_obstacles = defaults.max_obstacles;
    opts->max_scene_triangles = defaults.max_scene_triangles;
    opts->max_mesh_file_bytes = defaults.max_mesh_file_bytes;
    if (version >= 2) opts->checker = TP_CHECKER_SCENARIO;
    return TP_OK;
  });
}

TP_API int tp_scene_load_with_options(tp_scene** out, const char* path,
                                      const tp_load_options* opts) {
  return Guard(__func__, [&] {
    if (out != nullptr) *out = nullptr;
    const LoadSettings settings = SettingsOf(opts);
    return LoadScene(out, path, settings.limits, settings.checker);
  });
}

TP_API int tp_scene_load_with_overrides(tp_scene** out, const char* path,
                                        const tp_load_options* opts, const char* const* keys,
                                        const char* const* values, size_t count) {
  return Guard(__func__, [&] {
    if (out != nullptr) *out = nullptr;
    const LoadSettings settings = SettingsOf(opts);
    std::vector<tetherplan::ScenarioOverride> overrides;
    if (count > 0) {
      RequireNonNull(keys, "keys");
      RequireNonNull(values, "values");
    }
    for (size_t i = 0; i < count; ++i) {
      const std::string index = "[" + std::to_string(i) + "]";
      RequireNonNull(keys[i], ("keys" + index).c_str());
      RequireNonNull(values[i], ("values" + index).c_str());
      overrides.push_back({keys[i], values[i]});
    }
    return LoadScene(out, path, settings.limits, settings.checker, overrides);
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
    Eigen::Map<tetherplan::FormationState>(info.start) = s.start;
    Eigen::Map<tetherplan::FormationState>(info.goal) = s.goal;
    info.obstacle_count = s.obstacles.size();
    info.v_max = s.flight.v_max_mps;
    info.a_max = s.flight.a_max_mps2;
    *out = info;
    return TP_OK;
  });
}

TP_API int tp_scene_name(const tp_scene* scene, char* name, size_t capacity, size_t* required) {
  return Guard(__func__, [&] {
    WriteText(SceneOf(scene).scenario().name, name, capacity, required, "name");
    return TP_OK;
  });
}

TP_API int tp_scene_obstacle_mesh(const tp_scene* scene, size_t index, double* vertices_xyz,
                                  size_t vertex_capacity, size_t* vertex_count, int32_t* triangles,
                                  size_t triangle_capacity, size_t* triangle_count) {
  return Guard(__func__, [&] {
    const tetherplan::Scene& s = SceneOf(scene);
    RequireObstacleIndex(s, index);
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

TP_API int tp_scene_obstacle_file(const tp_scene* scene, size_t index, char* path, size_t capacity,
                                  size_t* required) {
  return Guard(__func__, [&] {
    const tetherplan::Scene& s = SceneOf(scene);
    RequireObstacleIndex(s, index);
    WriteText(s.scenario().obstacles[index].mesh_path, path, capacity, required, "path");
    return TP_OK;
  });
}

TP_API int tp_scene_obstacle_report(const tp_scene* scene, size_t index, tp_obstacle_report* out) {
  return Guard(__func__, [&] {
    const tetherplan::Scene& s = SceneOf(scene);
    RequireObstacleIndex(s, index);
    RequireNonNull(out, "out");
    const tetherplan::TriangleMesh& mesh = s.obstacle_meshes()[index];
    const tetherplan::ObstacleReport& loaded = s.obstacle_report(static_cast<int>(index));
    tp_obstacle_report report;
    report.triangles = mesh.triangles.size();
    report.vertices = mesh.vertices.size();
    report.triangles_read = loaded.triangles_read;
    report.triangles_dropped = loaded.triangles_dropped;
    report.vertices_welded = loaded.vertices_welded;
    report.closed = s.obstacle_is_closed(static_cast<int>(index)) ? 1 : 0;
    Eigen::Vector3d lo = mesh.vertices.front(), hi = mesh.vertices.front();
    for (const Eigen::Vector3d& v : mesh.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    for (int i = 0; i < 3; ++i) {
      report.bounds_min[i] = lo[i];
      report.bounds_max[i] = hi[i];
    }
    *out = report;
    return TP_OK;
  });
}

TP_API int tp_scene_with_margin(const tp_scene* scene, double margin, tp_scene** out) {
  return Guard(__func__, [&] {
    if (out != nullptr) *out = nullptr;
    RequireNonNull(out, "out");
    auto handle = std::make_unique<tp_scene>();
    handle->scene = SceneOf(scene).WithMargin(margin);
    *out = handle.release();
    return TP_OK;
  });
}

}  // extern "C"
