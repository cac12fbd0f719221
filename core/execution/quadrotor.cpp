#include "core/execution/quadrotor.h"

#include "core/util/validation.h"

#include <algorithm>
#include <cmath>

namespace tetherplan {

void QuadrotorModel::Validate() const {
  const Validation v("QuadrotorModel::");
  v.Positive(g_mps2, "g_mps2");
  v.NonNegative(drag_x, "drag_x");
  v.NonNegative(drag_y, "drag_y");
  v.NonNegative(drag_z, "drag_z");
  v.Finite(gain_roll, "gain_roll");
  v.Finite(gain_pitch, "gain_pitch");
  v.Positive(tau_roll_s, "tau_roll_s");
  v.Positive(tau_pitch_s, "tau_pitch_s");
}

Vector8d QuadrotorModel::Derivative(const Vector8d& x, const Eigen::Vector3d& u) const {
  const double sin_roll = std::sin(x[6]), cos_roll = std::cos(x[6]);
  const double sin_pitch = std::sin(x[7]), cos_pitch = std::cos(x[7]);
  const double thrust = u[0];
  Vector8d dx;
  dx.head<3>() = x.segment<3>(3);
  dx[3] = thrust * cos_roll * sin_pitch - drag_x * x[3];
  dx[4] = -thrust * sin_roll - drag_y * x[4];
  dx[5] = thrust * cos_roll * cos_pitch - g_mps2 - drag_z * x[5];
  dx[6] = (gain_roll * u[1] - x[6]) / tau_roll_s;
  dx[7] = (gain_pitch * u[2] - x[7]) / tau_pitch_s;
  return dx;
}

Vector8d QuadrotorModel::EulerStep(const Vector8d& x, const Eigen::Vector3d& u, double dt) const {
  return x + dt * Derivative(x, u);
}

Vector8d QuadrotorModel::Rk4Step(const Vector8d& x, const Eigen::Vector3d& u, double dt,
                                 const Eigen::Vector3d& w_mps2) const {
  const auto f = [&](const Vector8d& s) {
    Vector8d ds = Derivative(s, u);
    ds.segment<3>(3) += w_mps2;
    return ds;
  };
  const Vector8d k1 = f(x);
  const Vector8d k2 = f(x + 0.5 * dt * k1);
  const Vector8d k3 = f(x + 0.5 * dt * k2);
  const Vector8d k4 = f(x + dt * k3);
  return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

void QuadrotorModel::EulerStepJacobians(const Vector8d& x, const Eigen::Vector3d& u, double dt,
                                        Matrix8d* a, Matrix83d* b) const {
  const double sin_roll = std::sin(x[6]), cos_roll = std::cos(x[6]);
  const double sin_pitch = std::sin(x[7]), cos_pitch = std::cos(x[7]);
  const double thrust = u[0];

  Matrix8d dfdx = Matrix8d::Zero();
  dfdx.block<3, 3>(0, 3).setIdentity();
  dfdx(3, 3) = -drag_x;
  dfdx(4, 4) = -drag_y;
  dfdx(5, 5) = -drag_z;
  dfdx(3, 6) = -thrust * sin_roll * sin_pitch;
  dfdx(4, 6) = -thrust * cos_roll;
  dfdx(5, 6) = -thrust * sin_roll * cos_pitch;
  dfdx(3, 7) = thrust * cos_roll * cos_pitch;
  dfdx(5, 7) = -thrust * cos_roll * sin_pitch;
  dfdx(6, 6) = -1.0 / tau_roll_s;
  dfdx(7, 7) = -1.0 / tau_pitch_s;
  *a = Matrix8d::Identity() + dt * dfdx;

  b->setZero();
  (*b)(3, 0) = dt * cos_roll * sin_pitch;
  (*b)(4, 0) = -dt * sin_roll;
  (*b)(5, 0) = dt * cos_roll * cos_pitch;
  (*b)(6, 1) = dt * gain_roll / tau_roll_s;
  (*b)(7, 2) = dt * gain_pitch / tau_pitch_s;
}

void QuadrotorModel::EulerStepAdjoint(const Vector8d& x, const Eigen::Vector3d& u, double dt,
                                      const Vector8d& lambda_next, Vector8d* lambda_x,
                                      Eigen::Vector3d* lambda_u) const {
  // Transposed products of the sparse Jacobians written out: this is the inner loop of the MPC
  // gradient, so avoid the dense 8×8 product.
  const double sin_roll = std::sin(x[6]), cos_roll = std::cos(x[6]);
  const double sin_pitch = std::sin(x[7]), cos_pitch = std::cos(x[7]);
  const double thrust = u[0];
  const double lp0 = lambda_next[0], lp1 = lambda_next[1], lp2 = lambda_next[2];
  const double lv0 = lambda_next[3], lv1 = lambda_next[4], lv2 = lambda_next[5];
  const double l_roll = lambda_next[6], l_pitch = lambda_next[7];

  const double dir_x = cos_roll * sin_pitch, dir_y = -sin_roll, dir_z = cos_roll * cos_pitch;
  const double lv_dot_ddir_droll =
      -sin_roll * sin_pitch * lv0 - cos_roll * lv1 - sin_roll * cos_pitch * lv2;
  const double lv_dot_ddir_dpitch = cos_roll * cos_pitch * lv0 - cos_roll * sin_pitch * lv2;

  Vector8d& gx = *lambda_x;
  gx[0] = lp0;
  gx[1] = lp1;
  gx[2] = lp2;
  gx[3] = lv0 + dt * (lp0 - drag_x * lv0);
  gx[4] = lv1 + dt * (lp1 - drag_y * lv1);
  gx[5] = lv2 + dt * (lp2 - drag_z * lv2);
  gx[6] = l_roll + dt * (thrust * lv_dot_ddir_droll - l_roll / tau_roll_s);
  gx[7] = l_pitch + dt * (thrust * lv_dot_ddir_dpitch - l_pitch / tau_pitch_s);

  Eigen::Vector3d& gu = *lambda_u;
  gu[0] = dt * (dir_x * lv0 + dir_y * lv1 + dir_z * lv2);
  gu[1] = dt * gain_roll / tau_roll_s * l_roll;
  gu[2] = dt * gain_pitch / tau_pitch_s * l_pitch;
}

std::optional<Eigen::Vector3d> ThrustAndAttitude(const Eigen::Vector3d& f_mps2) {
  const double thrust = f_mps2.norm();
  if (!(thrust > 1e-9)) return std::nullopt;
  return Eigen::Vector3d(thrust, std::asin(std::clamp(-f_mps2.y() / thrust, -1.0, 1.0)),
                         std::atan2(f_mps2.x(), f_mps2.z()));
}

}  // namespace tetherplan
