#pragma once
// The simulated UAV ("plant"): the MPC's QuadrotorModel changed by PlantParams, with a
// first-order thrust lag, carrying a mass on which external forces (the rope) act.

#include "core/execution/quadrotor.h"
#include "core/world/plant_params.h"

#include <Eigen/Core>

namespace tetherplan {

/// The true state of a simulated UAV: the model's state and the thrust the rotors deliver.
struct PlantState {
  Vector8d x = Vector8d::Zero();  ///< [p (m), v (m/s), φ, θ (rad)]
  double thrust_mps2 = 0;         ///< delivered mass-normalised thrust (m/s²)
};

/// Immutable after construction; const methods are thread-safe.
class Plant {
 public:
  /// The plant of `controller_model` departed by `params` (validated here) with mass_kg > 0.
  /// @throws std::invalid_argument naming the bad field.
  Plant(const QuadrotorModel& controller_model, const PlantParams& params, double mass_kg);

  /// The plant's own model: the controller's with drag × drag_scale, τ × the time constant
  /// scale and K × the gain scale (with PlantParams::Nominal(), the controller's model exactly).
  const QuadrotorModel& model() const { return model_; }
  const PlantParams& params() const { return params_; }
  double mass_kg() const { return mass_kg_; }

  /// At rest, level, at p_world, with the thrust of a hover.
  PlantState AtRest(const Eigen::Vector3d& p_world) const;

  /// Advances *s by dt_s (> 0) under the commanded input u (held) and the external acceleration
  /// w_mps2 (world, added to v̇). The thrust follows u[0] with lag thrust_lag_s, integrated
  /// exactly inside the RK4 stages (stable for any dt). Without a lag this is
  /// model().Rk4Step(s->x, u, dt_s, w_mps2) bit for bit.
  void Step(const Eigen::Vector3d& u, double dt_s, const Eigen::Vector3d& w_mps2,
            PlantState* s) const;

 private:
  QuadrotorModel model_;
  PlantParams params_;
  double mass_kg_;
};

}  // namespace tetherplan
