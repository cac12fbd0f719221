#pragma once
// The C handles: each wraps the core object it names.

#include "capi/firewall.h"
#include "core/execution/trajectory.h"
#include "core/planning/formation_planner.h"
#include "core/world/scene.h"

#include <memory>
#include <string>

struct tp_scene {
  std::shared_ptr<const tetherplan::Scene> scene;
};

struct tp_path {
  std::string scenario_name;
  double rope_length_m = 0;
  tetherplan::PlanResult result;
};

struct tp_trajectory {
  tetherplan::PiecewisePolynomial polynomial;
};

namespace tetherplan::capi {

/// The polynomial of the trajectory handle `name`; throws Error(TP_ERR_NULL_POINTER) for NULL.
inline const PiecewisePolynomial& PolynomialOf(const tp_trajectory* trajectory, const char* name) {
  RequireNonNull(trajectory, name);
  return trajectory->polynomial;
}

}  // namespace tetherplan::capi
