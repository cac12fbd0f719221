#pragma once
// The physical UAV the simulator flies, as it departs from the controller's model: the MPC keeps
// its nominal QuadrotorModel, while the plant's drag, attitude loop, thrust and command path
// differ by these factors and lags (a scenario's `plant:` section).

#include "core/util/validation.h"

namespace tetherplan {

/// How the simulated UAV differs from the MPC's QuadrotorModel. The defaults are plausible,
/// documented mismatches for a Crazyflie-class UAV, not identified values:
/// - drag_scale 1.15: +15 % effective linear drag (the MPC's drag is a fit; rotor-induced drag
///   grows with the rotor speed, i.e. with the payload the rope adds);
/// - attitude_time_constant_scale 1.3 and attitude_gain_scale 0.95: an attitude loop 30 % slower
///   than modelled (0.13 s instead of 0.1 s) that settles 5 % short of its set-point (trim and
///   gain errors of the onboard controller);
/// - thrust_lag_s 0.02: the first-order motor / propeller spin-up lag of a 4 cm propeller;
/// - command_delay_s 0.01: radio and firmware latency from the MPC's answer to the motors.
/// Nominal() is the MPC's own model: every scale 1, no lag, no delay.
struct PlantParams {
  /// Upper bounds: beyond them the plant is not a quadrotor the MPC could fly.
  static constexpr double kMinScale = 0.1;
  static constexpr double kMaxScale = 10;
  static constexpr double kMaxLagS = 1;

  double drag_scale = 1.15;                   ///< × the model's drag, in [0, kMaxScale]
  double attitude_time_constant_scale = 1.3;  ///< × τ_φ, τ_θ, in [kMinScale, kMaxScale]
  double attitude_gain_scale = 0.95;          ///< × K_φ, K_θ, in [kMinScale, kMaxScale]
  double thrust_lag_s = 0.02;                 ///< first-order thrust time constant, [0, kMaxLagS]
  double command_delay_s = 0.01;              ///< actuator-side delay (s), in [0, kMaxLagS]

  /// The MPC's own model: scales 1, no lag, no delay.
  static PlantParams Nominal() { return {1.0, 1.0, 1.0, 0.0, 0.0}; }
  bool is_nominal() const;
};

/// Throws (std::invalid_argument unless `v` says otherwise) naming the first field outside the
/// ranges stated in PlantParams.
void ValidatePlantParams(const PlantParams& params,
                         const Validation& v = Validation("PlantParams::"));

}  // namespace tetherplan
