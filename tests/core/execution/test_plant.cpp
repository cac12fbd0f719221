#include "core/execution/plant.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace tetherplan {
namespace {

Vector8d Moving() {
  Vector8d x;
  x << 0.1, -0.2, 1.5, 0.8, -0.3, 0.2, 0.05, -0.04;
  return x;
}

TEST(Plant, NominalIsTheControllersModelBitForBit) {
  const QuadrotorModel model;
  const Plant plant(model, PlantParams::Nominal(), 0.03);
  PlantState s;
  s.x = Moving();
  Vector8d reference = s.x;
  const Eigen::Vector3d u(10.2, 0.1, -0.05), w(0.3, 0, -0.1);
  for (int i = 0; i < 100; ++i) {
    plant.Step(u, 0.002, w, &s);
    reference = model.Rk4Step(reference, u, 0.002, w);
  }
  for (int j = 0; j < 8; ++j) EXPECT_EQ(s.x[j], reference[j]) << j;
}

TEST(Plant, DefaultsDepartFromTheModelAsDocumented) {
  const QuadrotorModel model;
  const Plant plant(model, PlantParams{}, 0.03);
  EXPECT_DOUBLE_EQ(plant.model().drag_x, 1.15 * model.drag_x);
  EXPECT_DOUBLE_EQ(plant.model().drag_z, 1.15 * model.drag_z);
  EXPECT_DOUBLE_EQ(plant.model().tau_roll_s, 1.3 * model.tau_roll_s);
  EXPECT_DOUBLE_EQ(plant.model().gain_pitch, 0.95 * model.gain_pitch);
  EXPECT_EQ(plant.params().thrust_lag_s, 0.02);
  EXPECT_EQ(plant.params().command_delay_s, 0.01);
  EXPECT_FALSE(PlantParams{}.is_nominal());
  EXPECT_TRUE(PlantParams::Nominal().is_nominal());
}

TEST(Plant, ThrustFollowsItsLagExactly) {
  PlantParams params = PlantParams::Nominal();
  params.thrust_lag_s = 0.02;
  const QuadrotorModel model;
  const Plant plant(model, params, 0.03);
  PlantState s = plant.AtRest(Eigen::Vector3d(0, 0, 1));
  const double t0 = s.thrust_mps2;
  const Eigen::Vector3d u(t0 + 2.0, 0, 0);
  for (int i = 0; i < 10; ++i) plant.Step(u, 0.002, Eigen::Vector3d::Zero(), &s);
  EXPECT_NEAR(s.thrust_mps2, u[0] - 2.0 * std::exp(-0.02 / 0.02), 1e-12);
  // Vertical speed: ∫ (T − g) dt = 2·(t − τ(1 − e^{−t/τ})) (no tilt, drag negligible this short).
  const double expected = 2.0 * (0.02 - 0.02 * (1 - std::exp(-1.0)));
  EXPECT_NEAR(s.x[5], expected, 0.01 * expected + 1e-6);
}

TEST(Plant, RejectsBadParams) {
  PlantParams p;
  p.thrust_lag_s = -1;
  EXPECT_THROW(Plant(QuadrotorModel{}, p, 0.03), std::invalid_argument);
  EXPECT_THROW(Plant(QuadrotorModel{}, PlantParams{}, 0), std::invalid_argument);
  try {
    p = PlantParams{};
    p.drag_scale = 11;
    Plant(QuadrotorModel{}, p, 0.03);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("PlantParams::drag_scale must be in [0, 10]"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tetherplan
