#pragma once
// The C handles: each wraps the core object it names.

#include "capi/firewall.h"
#include "core/execution/flight_plan.h"
#include "core/execution/fly.h"
#include "core/execution/sim.h"
#include "core/execution/trajectory.h"
#include "core/planning/formation_planner.h"
#include "core/world/scene.h"

#include <memory>
#include <string>
#include <utility>

struct tp_scene {
  std::shared_ptr<const tetherplan::Scene> scene;
};

struct tp_path {
  std::string scenario_name;  ///< of the scene it was planned or checked in (for the JSON)
  double rope_length_m = 0;
  tetherplan::PlanResult result;
};

struct tp_trajectory {
  tetherplan::PiecewisePolynomial polynomial;
};

struct tp_flight {
  tetherplan::FlightPlan plan;
  tetherplan::SimResult sim;
  /// What was flown (the options' choices, kept for tp_flight_rope_summary_get).
  tetherplan::RopeModel rope_model = tetherplan::RopeModel::kStatic;
  tetherplan::PlantModel plant_model = tetherplan::PlantModel::kNominal;
  bool monitor_rope = false;
  tetherplan::RopeCertification certification;
};

struct tp_cancel {
  tetherplan::CancelToken token;
};

namespace tetherplan::capi {

/// The polynomial of the trajectory handle `name`; throws Error(TP_ERR_NULL_POINTER) for NULL.
inline const PiecewisePolynomial& PolynomialOf(const tp_trajectory* trajectory, const char* name) {
  RequireNonNull(trajectory, name);
  return trajectory->polynomial;
}

/// The token behind a (possibly NULL) tp_cancel* of an options struct.
inline const CancelToken* TokenOf(const tp_cancel* cancel) {
  return cancel == nullptr ? nullptr : &cancel->token;
}

/// The scene behind a handle; throws Error(TP_ERR_NULL_POINTER) for NULL.
inline const Scene& SceneOf(const tp_scene* scene) {
  RequireNonNull(scene, "scene");
  return *scene->scene;
}

/// A new path handle holding `result`, planned or checked in `scene`.
inline std::unique_ptr<tp_path> NewPath(const Scene& scene, PlanResult result) {
  auto path = std::make_unique<tp_path>();
  path->scenario_name = scene.scenario().name;
  path->rope_length_m = scene.scenario().rope_length_m;
  path->result = std::move(result);
  return path;
}

}  // namespace tetherplan::capi
