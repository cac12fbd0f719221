#pragma once

#include <Eigen/Core>

#include <optional>

namespace tetherplan {

/// Quadrotor state [p_world (m, 3), v_world (m/s, 3), roll φ (rad), pitch θ (rad)].
using Vector8d = Eigen::Matrix<double, 8, 1>;
using Matrix8d = Eigen::Matrix<double, 8, 8>;
using Matrix83d = Eigen::Matrix<double, 8, 3>;

/// Translational quadrotor model at zero yaw with first-order attitude loops, as in the seed
/// paper with its sign and frame slips fixed. Input u = [T (mass-normalised thrust, m/s²),
/// φ_ref (rad), θ_ref (rad)]:
///   ṗ = v,
///   v̇ = T·(cos φ sin θ, −sin φ, cos φ cos θ) + (0, 0, −g) − diag(A_x, A_y, A_z)·v,
///   φ̇ = (K_φ·φ_ref − φ)/τ_φ,   θ̇ = (K_θ·θ_ref − θ)/τ_θ,
/// where the thrust direction is R·e_z with R = R_y(θ)·R_x(φ).
/// Defaults are Crazyflie 2.x-like: linear drag of ~0.1 s⁻¹ horizontally and ~0.2 s⁻¹
/// vertically (mass-normalised), unit attitude-loop gains and 0.1 s attitude time constants.
struct QuadrotorModel {
  double g_mps2 = 9.81;      ///< Gravity (m/s²), > 0.
  double drag_x = 0.1;       ///< Mass-normalised linear drag A_x (1/s), >= 0.
  double drag_y = 0.1;       ///< A_y (1/s), >= 0.
  double drag_z = 0.2;       ///< A_z (1/s), >= 0.
  double gain_roll = 1.0;    ///< K_φ (dimensionless), finite.
  double gain_pitch = 1.0;   ///< K_θ (dimensionless), finite.
  double tau_roll_s = 0.1;   ///< τ_φ (s), > 0.
  double tau_pitch_s = 0.1;  ///< τ_θ (s), > 0.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;

  /// Continuous-time state derivative ẋ = f(x, u).
  Vector8d Derivative(const Vector8d& x, const Eigen::Vector3d& u) const;

  /// Explicit Euler step x + dt·f(x, u); this is the MPC's prediction model. dt in s.
  Vector8d EulerStep(const Vector8d& x, const Eigen::Vector3d& u, double dt) const;

  /// Classical fourth-order Runge–Kutta step with u held constant over dt (s), plus a constant
  /// disturbance acceleration w_mps2 (m/s², world frame) added to v̇. A zero w reproduces the
  /// undisturbed step (adding +0.0 changes at most the sign of a zero).
  Vector8d Rk4Step(const Vector8d& x, const Eigen::Vector3d& u, double dt,
                   const Eigen::Vector3d& w_mps2 = Eigen::Vector3d::Zero()) const;

  /// Jacobians of EulerStep: a = ∂x⁺/∂x (8×8), b = ∂x⁺/∂u (8×3). Both pointers non-null.
  void EulerStepJacobians(const Vector8d& x, const Eigen::Vector3d& u, double dt, Matrix8d* a,
                          Matrix83d* b) const;

  /// Vector–Jacobian products of EulerStep for adjoint (reverse-mode) gradients, without forming
  /// the Jacobians: *lambda_x = aᵀ·lambda_next, *lambda_u = bᵀ·lambda_next. Pointers non-null and
  /// may not alias lambda_next.
  void EulerStepAdjoint(const Vector8d& x, const Eigen::Vector3d& u, double dt,
                        const Vector8d& lambda_next, Vector8d* lambda_x,
                        Eigen::Vector3d* lambda_u) const;

  /// Input that holds a level hover: [g, 0, 0].
  Eigen::Vector3d HoverInput() const { return {g_mps2, 0.0, 0.0}; }
};

/// The model's thrust direction inverted: [T (m/s²), φ (rad), θ (rad)] with
/// T·(cos φ sin θ, −sin φ, cos φ cos θ) = f for a mass-normalised thrust vector f (m/s², world
/// frame), i.e. T = |f|, φ = asin(−f_y/T), θ = atan2(f_x, f_z). std::nullopt unless |f| > 1e-9
/// (no direction).
std::optional<Eigen::Vector3d> ThrustAndAttitude(const Eigen::Vector3d& f_mps2);

}  // namespace tetherplan
