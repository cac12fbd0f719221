#pragma once
// The one conversion of tp_plan_options into a PlanRequest, shared by every entry point that
// plans (tp_plan, tp_plan_with_budget, and those that plan before flying).

#include "capi/tetherplan.h"
#include "core/planning/formation_planner.h"
#include "core/world/scene.h"

#include <string>

namespace tetherplan::capi {

/// The request `opts` asks for on `scene` (opts NULL: the scenario's request). Throws Error
/// for a wrong version (TP_ERR_VERSION), a NULL algorithm (TP_ERR_NULL_POINTER) or non-finite
/// overridden endpoints (TP_ERR_INVALID_ARGUMENT); PlanFormationPath validates the rest.
PlanRequest ToPlanRequest(const Scene& scene, const tp_plan_options* opts);

/// The token of `opts` (version 2 and later; nullptr for NULL options or version 1). Call
/// after ToPlanRequest, which checks the version.
const CancelToken* PlanCancelOf(const tp_plan_options* opts);

/// Throws Error(TP_ERR_VERSION) unless `version` is a tp_plan_options version this library
/// reads (1 or TP_PLAN_OPTIONS_VERSION).
void RequirePlanOptionsVersion(unsigned int version);

/// The name of a known planner in static storage (C structs may point at it); throws
/// Error(TP_ERR_INVALID_ARGUMENT) for an unknown one.
const char* StoredAlgorithmName(const std::string& name);

}  // namespace tetherplan::capi
