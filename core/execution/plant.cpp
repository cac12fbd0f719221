#include "core/execution/plant.h"

#include "core/util/validation.h"

#include <cmath>

namespace tetherplan {

Plant::Plant(const QuadrotorModel& controller_model, const PlantParams& params, double mass_kg)
    : model_(controller_model), params_(params), mass_kg_(mass_kg) {
  ValidatePlantParams(params);
  Validation("Plant::").Positive(mass_kg, "mass_kg");
  model_.drag_x *= params.drag_scale;
  model_.drag_y *= params.drag_scale;
  model_.drag_z *= params.drag_scale;
  model_.tau_roll_s *= params.attitude_time_constant_scale;
  model_.tau_pitch_s *= params.attitude_time_constant_scale;
  model_.gain_roll *= params.attitude_gain_scale;
  model_.gain_pitch *= params.attitude_gain_scale;
  model_.Validate();
}

PlantState Plant::AtRest(const Eigen::Vector3d& p_world) const {
  PlantState s;
  s.x.head<3>() = p_world;
  s.thrust_mps2 = model_.g_mps2;
  return s;
}

void Plant::Step(const Eigen::Vector3d& u, double dt_s, const Eigen::Vector3d& w_mps2,
                 PlantState* s) const {
  if (params_.thrust_lag_s == 0) {
    s->x = model_.Rk4Step(s->x, u, dt_s, w_mps2);
    s->thrust_mps2 = u[0];
    return;
  }
  // The thrust's lag is linear: T(t) = u0 + (T0 − u0)·exp(−t/τ), exact at each RK4 stage time.
  const double t0 = s->thrust_mps2;
  const auto thrust_at = [&](double t) {
    return u[0] + (t0 - u[0]) * std::exp(-t / params_.thrust_lag_s);
  };
  const auto f = [&](const Vector8d& x, double thrust) {
    Vector8d dx = model_.Derivative(x, Eigen::Vector3d(thrust, u[1], u[2]));
    dx.segment<3>(3) += w_mps2;
    return dx;
  };
  const double t_half = thrust_at(0.5 * dt_s);
  const Vector8d k1 = f(s->x, t0);
  const Vector8d k2 = f(s->x + 0.5 * dt_s * k1, t_half);
  const Vector8d k3 = f(s->x + 0.5 * dt_s * k2, t_half);
  const Vector8d k4 = f(s->x + dt_s * k3, thrust_at(dt_s));
  s->x += (dt_s / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  s->thrust_mps2 = thrust_at(dt_s);
}

}  // namespace tetherplan
