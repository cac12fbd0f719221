#include "core/execution/quadrotor.h"

#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace tetherplan {
namespace {

Vector8d RandomState(std::mt19937* rng) {
  std::uniform_real_distribution<double> position(-2.0, 2.0), velocity(-1.5, 1.5), angle(-0.4, 0.4);
  Vector8d x;
  for (int i = 0; i < 3; ++i) x[i] = position(*rng);
  for (int i = 3; i < 6; ++i) x[i] = velocity(*rng);
  x[6] = angle(*rng);
  x[7] = angle(*rng);
  return x;
}

Eigen::Vector3d RandomInput(std::mt19937* rng) {
  std::uniform_real_distribution<double> thrust(6.0, 14.0), angle(-0.4, 0.4);
  return {thrust(*rng), angle(*rng), angle(*rng)};
}

QuadrotorModel NonDefaultModel() {
  QuadrotorModel model;
  model.drag_x = 0.15;
  model.drag_y = 0.12;
  model.drag_z = 0.3;
  model.gain_roll = 0.9;
  model.gain_pitch = 1.1;
  model.tau_roll_s = 0.08;
  model.tau_pitch_s = 0.12;
  return model;
}

TEST(QuadrotorModel, HoverIsAnEquilibrium) {
  const QuadrotorModel model;
  Vector8d x = Vector8d::Zero();
  x.head<3>() << 1.0, -2.0, 3.5;
  const Eigen::Vector3d u = model.HoverInput();
  EXPECT_EQ(u, Eigen::Vector3d(model.g_mps2, 0.0, 0.0));
  EXPECT_LT(model.Derivative(x, u).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((model.EulerStep(x, u, 0.05) - x).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((model.Rk4Step(x, u, 0.05) - x).cwiseAbs().maxCoeff(), 1e-15);
}

// Oracle: thrust direction R_y(θ)·R_x(φ)·e_z built with Eigen's rotations.
TEST(QuadrotorModel, AccelerationMatchesRotationMatrix) {
  const QuadrotorModel model = NonDefaultModel();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector8d x = RandomState(&rng);
    const Eigen::Vector3d u = RandomInput(&rng);
    const Eigen::Matrix3d rotation = (Eigen::AngleAxisd(x[7], Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(x[6], Eigen::Vector3d::UnitX()))
                                         .toRotationMatrix();
    const Eigen::Vector3d drag(model.drag_x, model.drag_y, model.drag_z);
    const Eigen::Vector3d expected = rotation * Eigen::Vector3d(0.0, 0.0, u[0]) -
                                     Eigen::Vector3d(0.0, 0.0, model.g_mps2) -
                                     drag.cwiseProduct(x.segment<3>(3));
    const Vector8d dx = model.Derivative(x, u);
    EXPECT_LT((dx.segment<3>(3) - expected).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((dx.head<3>() - x.segment<3>(3)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_NEAR(dx[6], (model.gain_roll * u[1] - x[6]) / model.tau_roll_s, 1e-12);
    EXPECT_NEAR(dx[7], (model.gain_pitch * u[2] - x[7]) / model.tau_pitch_s, 1e-12);
  }
}

// Integrates [0, duration] with a held input; returns the final state.
template <typename Step>
Vector8d Integrate(const Vector8d& x0, const Eigen::Vector3d& u, double duration, int steps,
                   Step step) {
  Vector8d x = x0;
  const double dt = duration / steps;
  for (int i = 0; i < steps; ++i) x = step(x, u, dt);
  return x;
}

TEST(QuadrotorModel, EulerIsFirstOrderAndRk4FourthOrder) {
  const QuadrotorModel model = NonDefaultModel();
  const auto euler = [&](const Vector8d& x, const Eigen::Vector3d& u, double dt) {
    return model.EulerStep(x, u, dt);
  };
  const auto rk4 = [&](const Vector8d& x, const Eigen::Vector3d& u, double dt) {
    return model.Rk4Step(x, u, dt);
  };
  std::mt19937 rng(11);
  const double duration = 0.5;
  for (int trial = 0; trial < 5; ++trial) {
    const Vector8d x0 = RandomState(&rng);
    const Eigen::Vector3d u = RandomInput(&rng);
    const Vector8d exact = Integrate(x0, u, duration, 20000, rk4);
    const double euler_coarse = (Integrate(x0, u, duration, 200, euler) - exact).norm();
    const double euler_fine = (Integrate(x0, u, duration, 400, euler) - exact).norm();
    const double rk4_coarse = (Integrate(x0, u, duration, 20, rk4) - exact).norm();
    const double rk4_fine = (Integrate(x0, u, duration, 40, rk4) - exact).norm();
    const double euler_order = std::log2(euler_coarse / euler_fine);
    const double rk4_order = std::log2(rk4_coarse / rk4_fine);
    EXPECT_NEAR(euler_order, 1.0, 0.1) << "trial " << trial;
    EXPECT_NEAR(rk4_order, 4.0, 0.2) << "trial " << trial;
  }
}

// Without drag the velocity does not feed back, so a constant disturbance w adds exactly w·t
// to the velocity and w·t²/2 to the position, which RK4 integrates exactly.
TEST(QuadrotorModel, Rk4DisturbanceIsAConstantAcceleration) {
  QuadrotorModel model = NonDefaultModel();
  model.drag_x = model.drag_y = model.drag_z = 0.0;
  const QuadrotorModel with_drag = NonDefaultModel();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> disturbance(-1.0, 1.0);
  const double dt = 0.01;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector8d x = RandomState(&rng);
    const Eigen::Vector3d u = RandomInput(&rng);
    const Eigen::Vector3d w(disturbance(rng), disturbance(rng), disturbance(rng));
    const Vector8d shift = model.Rk4Step(x, u, dt, w) - model.Rk4Step(x, u, dt);
    EXPECT_LT((shift.head<3>() - 0.5 * w * dt * dt).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((shift.segment<3>(3) - w * dt).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_EQ(shift.tail<2>(), Eigen::Vector2d::Zero());
    // A zero disturbance is the undisturbed step.
    EXPECT_EQ(with_drag.Rk4Step(x, u, dt, Eigen::Vector3d::Zero()), with_drag.Rk4Step(x, u, dt));
  }
}

TEST(ThrustAndAttitude, InvertsTheThrustDirection) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> thrust(0.5, 20.0), angle(-1.5, 1.5);
  for (int trial = 0; trial < 50; ++trial) {
    const double t = thrust(rng), roll = angle(rng), pitch = angle(rng);
    const Eigen::Vector3d f = t * Eigen::Vector3d(std::cos(roll) * std::sin(pitch), -std::sin(roll),
                                                  std::cos(roll) * std::cos(pitch));
    const std::optional<Eigen::Vector3d> inverse = ThrustAndAttitude(f);
    ASSERT_TRUE(inverse.has_value());
    EXPECT_LT((*inverse - Eigen::Vector3d(t, roll, pitch)).cwiseAbs().maxCoeff(), 1e-9)
        << inverse->transpose() << " vs " << t << " " << roll << " " << pitch;
  }
  EXPECT_FALSE(ThrustAndAttitude(Eigen::Vector3d::Zero()).has_value());
  EXPECT_FALSE(ThrustAndAttitude(Eigen::Vector3d(1e-10, 0, 0)).has_value());
  EXPECT_FALSE(ThrustAndAttitude(Eigen::Vector3d(std::nan(""), 0, 1)).has_value());
}

TEST(QuadrotorModel, EulerJacobiansMatchFiniteDifferences) {
  const QuadrotorModel model = NonDefaultModel();
  const double dt = 0.05, h = 1e-6;
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const Vector8d x = RandomState(&rng);
    const Eigen::Vector3d u = RandomInput(&rng);
    Matrix8d a;
    Matrix83d b;
    model.EulerStepJacobians(x, u, dt, &a, &b);
    for (int j = 0; j < 8; ++j) {
      Vector8d dx = Vector8d::Zero();
      dx[j] = h;
      const Vector8d column =
          (model.EulerStep(x + dx, u, dt) - model.EulerStep(x - dx, u, dt)) / (2 * h);
      EXPECT_LT((a.col(j) - column).cwiseAbs().maxCoeff(), 1e-8) << "x column " << j;
    }
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d du = Eigen::Vector3d::Zero();
      du[j] = h;
      const Vector8d column =
          (model.EulerStep(x, u + du, dt) - model.EulerStep(x, u - du, dt)) / (2 * h);
      EXPECT_LT((b.col(j) - column).cwiseAbs().maxCoeff(), 1e-8) << "u column " << j;
    }
  }
}

TEST(QuadrotorModel, AdjointEqualsTransposedJacobians) {
  const QuadrotorModel model = NonDefaultModel();
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector8d x = RandomState(&rng);
    const Eigen::Vector3d u = RandomInput(&rng);
    Vector8d lambda;
    for (int i = 0; i < 8; ++i) lambda[i] = normal(rng);
    Matrix8d a;
    Matrix83d b;
    model.EulerStepJacobians(x, u, 0.05, &a, &b);
    Vector8d lambda_x;
    Eigen::Vector3d lambda_u;
    model.EulerStepAdjoint(x, u, 0.05, lambda, &lambda_x, &lambda_u);
    EXPECT_LT((lambda_x - a.transpose() * lambda).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((lambda_u - b.transpose() * lambda).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(QuadrotorModel, ValidateNamesTheBadField) {
  EXPECT_NO_THROW(QuadrotorModel().Validate());
  const auto expect_field = [](QuadrotorModel model, const std::string& field) {
    try {
      model.Validate();
      ADD_FAILURE() << "no throw for " << field;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(field), std::string::npos) << error.what();
    }
  };
  QuadrotorModel model;
  model.g_mps2 = 0.0;
  expect_field(model, "g_mps2");
  model = QuadrotorModel();
  model.drag_y = -0.1;
  expect_field(model, "drag_y");
  model = QuadrotorModel();
  model.gain_pitch = std::nan("");
  expect_field(model, "gain_pitch");
  model = QuadrotorModel();
  model.tau_roll_s = 0.0;
  expect_field(model, "tau_roll_s");
}

}  // namespace
}  // namespace tetherplan
