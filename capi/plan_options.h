#pragma once
// The one conversion of tp_plan_options into a PlanRequest, shared by every entry point that
// plans (tp_plan, tp_plan_with_budget, and those that plan before flying).

#include "capi/tetherplan.h"
#include "core/planning/formation_planner.h"
#include "core/world/scene.h"

namespace tetherplan::capi {

/// The request `opts` asks for on `scene` (opts NULL: the scenario's request). Throws Error
/// for a wrong version (TP_ERR_VERSION), a NULL algorithm (TP_ERR_NULL_POINTER) or non-finite
/// overridden endpoints (TP_ERR_INVALID_ARGUMENT); PlanFormationPath validates the rest.
PlanRequest ToPlanRequest(const Scene& scene, const tp_plan_options* opts);

}  // namespace tetherplan::capi
