// C entry points for planning: options, outcomes, and planning itself.

#include "capi/conversions.h"
#include "capi/firewall.h"
#include "capi/handles.h"
#include "capi/plan_options.h"
#include "core/planning/formation_planner.h"
#include "core/world/scenario.h"

#include <string>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::NewPath;
using tetherplan::capi::PlanStatusFromC;
using tetherplan::capi::RequireFinite;
using tetherplan::capi::RequireNonNull;
using tetherplan::capi::RequirePlanOptionsVersion;
using tetherplan::capi::SceneOf;
using tetherplan::capi::StoredAlgorithmName;

namespace tetherplan::capi {

PlanRequest ToPlanRequest(const Scene& scene, const tp_plan_options* opts) {
  PlanRequest request = RequestFromScenario(scene.scenario());
  if (opts == nullptr) return request;
  RequirePlanOptionsVersion(opts->version);
  RequireNonNull(opts->algorithm, "opts->algorithm");
  request.algorithm = opts->algorithm;
  request.time_limit_s = opts->time_limit;
  request.seed = opts->seed;
  request.simplify = opts->simplify != 0;
  request.motion_resolution_m = opts->motion_resolution;
  request.simplify_time_s = opts->simplify_time;
  request.override_endpoints = opts->override_endpoints != 0;
  if (opts->version >= 3) request.threads = opts->threads;
  if (request.override_endpoints) {
    RequireFinite(opts->start, 6, "opts->start");
    RequireFinite(opts->goal, 6, "opts->goal");
    request.start = Eigen::Map<const FormationState>(opts->start);
    request.goal = Eigen::Map<const FormationState>(opts->goal);
  }
  return request;
}

const CancelToken* PlanCancelOf(const tp_plan_options* opts) {
  return opts == nullptr || opts->version < 2 ? nullptr : TokenOf(opts->cancel);
}

void RequirePlanOptionsVersion(unsigned int version) {
  RequireVersion(version, 1, TP_PLAN_OPTIONS_VERSION, "tp_plan_options");
}

// Algorithm names live in static storage so option structs can point at them.
const char* StoredAlgorithmName(const std::string& name) {
  for (const std::string& known : PlannerNames()) {
    if (known == name) return known.c_str();
  }
  throw Error(TP_ERR_INVALID_ARGUMENT, "unknown planner '" + name + "'");
}

}  // namespace tetherplan::capi

namespace {

// Every field of opts->version's struct; the token (version 2) is NULL.
void FillOptions(const tetherplan::PlanRequest& request, tp_plan_options* opts) {
  opts->algorithm = StoredAlgorithmName(request.algorithm);
  opts->time_limit = request.time_limit_s;
  opts->seed = request.seed;
  opts->simplify = request.simplify ? 1 : 0;
  opts->motion_resolution = request.motion_resolution_m;
  opts->simplify_time = request.simplify_time_s;
  opts->override_endpoints = request.override_endpoints ? 1 : 0;
  Eigen::Map<tetherplan::FormationState>(opts->start) = request.start;
  Eigen::Map<tetherplan::FormationState>(opts->goal) = request.goal;
  if (opts->version >= 2) opts->cancel = nullptr;
  if (opts->version >= 3) opts->threads = request.threads;
}

/// tp_plan and tp_plan_with_budget: a new path in *out_path (NULL on failure).
void PlanInto(const tp_scene* scene, const tp_plan_options* opts, long long max_checks,
              tp_path** out_path) {
  RequireNonNull(out_path, "out_path");
  *out_path = nullptr;
  const tetherplan::Scene& s = SceneOf(scene);
  tetherplan::PlanRequest request = tetherplan::capi::ToPlanRequest(s, opts);
  request.max_checks = static_cast<long>(max_checks);
  const tetherplan::CancelToken* cancel = tetherplan::capi::PlanCancelOf(opts);
  *out_path = NewPath(s, tetherplan::PlanFormationPath(s, request, cancel)).release();
}

}  // namespace

extern "C" {

TP_API int tp_plan_options_init(tp_plan_options* opts, unsigned int version) {
  return Guard(__func__, [&] {
    RequireNonNull(opts, "opts");
    RequirePlanOptionsVersion(version);
    opts->version = version;
    FillOptions(tetherplan::PlanRequest{}, opts);
    return TP_OK;
  });
}

TP_API int tp_scene_plan_options(const tp_scene* scene, tp_plan_options* opts) {
  return Guard(__func__, [&] {
    const tetherplan::Scene& s = SceneOf(scene);
    RequireNonNull(opts, "opts");
    RequirePlanOptionsVersion(opts->version);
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
    PlanInto(scene, opts, 0, out_path);
    return TP_OK;
  });
}

TP_API int tp_plan_with_budget(const tp_scene* scene, const tp_plan_options* opts,
                               long long max_checks, tp_path** out_path) {
  return Guard(__func__, [&] {
    PlanInto(scene, opts, max_checks, out_path);
    return TP_OK;
  });
}

}  // extern "C"
