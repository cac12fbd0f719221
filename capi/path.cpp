// C entry points for paths: made from waypoints, read back, saved as JSON.

#include "capi/firewall.h"
#include "capi/handles.h"
#include "capi/plan_options.h"
#include "core/planning/formation_planner.h"
#include "core/planning/path_json.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::NewPath;
using tetherplan::capi::RequireCapacity;
using tetherplan::capi::RequireFinite;
using tetherplan::capi::RequireNonNull;
using tetherplan::capi::RequireVersion;
using tetherplan::capi::SceneOf;

extern "C" {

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
    *out_path = NewPath(s, tetherplan::CheckedPath(s, states, motion_resolution)).release();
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

TP_API int tp_path_seed(const tp_path* path, uint32_t* out_seed) {
  return Guard(__func__, [&] {
    RequireNonNull(path, "path");
    RequireNonNull(out_seed, "out_seed");
    *out_seed = path->result.stats.seed;
    return TP_OK;
  });
}

TP_API int tp_path_formation(const tp_path* path, double* out, size_t capacity, size_t* count) {
  return Guard(__func__, [&] {
    RequireNonNull(path, "path");
    const auto& formation = path->result.formation;
    RequireCapacity(formation.size(), capacity, count, "out");
    if (!formation.empty()) RequireNonNull(out, "out");
    for (size_t i = 0; i < formation.size(); ++i) {
      Eigen::Map<tetherplan::FormationState>(out + 6 * i) = formation[i];
    }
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

TP_API int tp_path_provenance_get(const tp_path* path, tp_path_provenance* out) {
  return Guard(__func__, [&] {
    RequireNonNull(path, "path");
    RequireNonNull(out, "out");
    RequireVersion(out->version, TP_PATH_PROVENANCE_VERSION, "tp_path_provenance");
    const tetherplan::PathProvenance& p = path->result.provenance;
    tp_path_provenance answer{out->version, 0, nullptr, 0, 0, 0, 0, 0, p.motion_resolution_m};
    if (const auto& request = p.request) {
      answer.planned = 1;
      answer.algorithm = tetherplan::capi::StoredAlgorithmName(request->algorithm);
      answer.seed = request->seed;
      answer.time_limit = request->time_limit_s;
      answer.simplify = request->simplify ? 1 : 0;
      answer.simplify_time = request->simplify_time_s;
      answer.max_checks = request->max_checks;
    }
    *out = answer;
    return TP_OK;
  });
}

}  // extern "C"
