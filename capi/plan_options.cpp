#include "capi/plan_options.h"

#include "capi/firewall.h"

namespace tetherplan::capi {

PlanRequest ToPlanRequest(const Scene& scene, const tp_plan_options* opts) {
  PlanRequest request = RequestFromScenario(scene.scenario());
  if (opts == nullptr) return request;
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
    request.start = Eigen::Map<const FormationState>(opts->start);
    request.goal = Eigen::Map<const FormationState>(opts->goal);
  }
  return request;
}

}  // namespace tetherplan::capi
