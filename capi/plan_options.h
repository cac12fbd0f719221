#pragma once
// tp_plan_options as the core's PlanRequest: the one conversion (tp_plan, tp_fly_plan).

#include "capi/tetherplan.h"
#include "core/planning/formation_planner.h"
#include "core/world/scene.h"

namespace tetherplan::capi {

/// The request `opts` asks for on `scene`: the scenario's (RequestFromScenario) with every
/// field of `opts` applied, or just the scenario's when `opts` is NULL. Throws Error for an
/// unsupported version, a NULL algorithm or non-finite overriding endpoints; the planner
/// validates the rest.
PlanRequest ToPlanRequest(const Scene& scene, const tp_plan_options* opts);

}  // namespace tetherplan::capi
