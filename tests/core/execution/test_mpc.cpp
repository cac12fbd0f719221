#include "core/execution/mpc.h"

#include "tests/core/execution/mpc_oracle.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlopt.hpp>

namespace tetherplan {
namespace {

constexpr double kSimStepS = 0.002;    // 500 Hz plant
constexpr int kSimStepsPerSolve = 25;  // MPC at 20 Hz = 1/MpcOptions::step_s

Vector8d StateAt(double x, double y, double z) {
  Vector8d state = Vector8d::Zero();
  state.head<3>() << x, y, z;
  return state;
}

Eigen::VectorXd RandomInputs(const Mpc& mpc, std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(0.05, 0.95);
  Eigen::VectorXd inputs(mpc.lower_bounds().size());
  for (int i = 0; i < inputs.size(); ++i) {
    inputs[i] =
        mpc.lower_bounds()[i] + unit(*rng) * (mpc.upper_bounds()[i] - mpc.lower_bounds()[i]);
  }
  return inputs;
}

// Central differences of mpc.Cost with a step relative to each variable's bound range.
Eigen::VectorXd FiniteDifferenceGradient(const std::function<double(const Eigen::VectorXd&)>& cost,
                                         const Eigen::VectorXd& inputs) {
  Eigen::VectorXd gradient(inputs.size());
  for (int i = 0; i < inputs.size(); ++i) {
    const double h = 1e-6 * std::max(1.0, std::abs(inputs[i]));
    Eigen::VectorXd plus = inputs, minus = inputs;
    plus[i] += h;
    minus[i] -= h;
    gradient[i] = (cost(plus) - cost(minus)) / (2 * h);
  }
  return gradient;
}

struct GradientCase {
  MpcOptions options;
  bool with_other_uav;
};

void PrintTo(const GradientCase& c, std::ostream* os) {
  *os << "N = " << c.options.horizon_steps << (c.with_other_uav ? ", with other UAV" : "");
}

class MpcGradient : public ::testing::TestWithParam<GradientCase> {};

TEST_P(MpcGradient, MatchesCentralFiniteDifferences) {
  const QuadrotorModel model;
  const MpcOptions options = GetParam().options;
  Mpc mpc(model, options);
  const int n = options.horizon_steps;
  std::mt19937 rng(42);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 3; ++trial) {
    Vector8d x0;
    for (int i = 0; i < 8; ++i) x0[i] = 0.3 * normal(rng);
    std::vector<Vector8d> reference(n + 1);
    for (int k = 0; k <= n; ++k) {
      reference[k] = StateAt(0.05 * k, -0.02 * k, 1.0 + 0.01 * k);
      reference[k].segment<3>(3) << 1.0, -0.4, 0.2;
    }
    // The other UAV's reference sweeps from 0.2 m to 3 m away so that both sides of the
    // separation band are active along the horizon.
    std::vector<Eigen::Vector3d> other(n + 1);
    for (int k = 0; k <= n; ++k) {
      other[k] = x0.head<3>() + Eigen::Vector3d(0.2 + 2.8 * k / n, 0.1, 0.0);
    }
    const std::vector<Eigen::Vector3d>* other_ptr = GetParam().with_other_uav ? &other : nullptr;
    const Eigen::Vector3d previous_input(10.5, 0.1, -0.2);
    const Eigen::VectorXd inputs = RandomInputs(mpc, &rng);

    const Eigen::VectorXd analytic = mpc.Gradient(x0, reference, other_ptr, previous_input, inputs);
    const Eigen::VectorXd numeric = FiniteDifferenceGradient(
        [&](const Eigen::VectorXd& u) {
          return mpc.Cost(x0, reference, other_ptr, previous_input, u);
        },
        inputs);
    EXPECT_LT((analytic - numeric).norm(), 1e-5 * numeric.norm()) << "trial " << trial;
    for (int i = 0; i < inputs.size(); ++i) {
      EXPECT_NEAR(analytic[i], numeric[i], 1e-5 * std::max(1.0, std::abs(numeric[i])))
          << "trial " << trial << " variable " << i;
    }

    if (other_ptr != nullptr) {
      // The penalty must actually be active on both sides.
      const double without = mpc.Cost(x0, reference, nullptr, previous_input, inputs);
      EXPECT_GT(mpc.Cost(x0, reference, other_ptr, previous_input, inputs), without);
      Vector8d x = x0;
      bool too_close = false, too_far = false;
      for (int k = 0; k <= n; ++k) {
        const double distance = (x.head<3>() - other[k]).norm();
        too_close |= distance < options.separation_min_m;
        too_far |= distance > options.separation_max_m;
        if (k < n) x = model.EulerStep(x, inputs.segment<3>(3 * k), options.step_s);
      }
      EXPECT_TRUE(too_close && too_far);
    }
  }
}

MpcOptions GradientOptions(bool full_weights) {
  MpcOptions options;
  options.horizon_steps = 15;
  options.separation_min_m = 0.8;
  options.separation_max_m = 1.6;
  if (full_weights) {
    // Random symmetric positive definite weights exercise the non-diagonal path.
    std::mt19937 rng(9);
    std::normal_distribution<double> normal;
    Matrix8d m8;
    Eigen::Matrix3d m3, r3;
    for (int i = 0; i < 64; ++i) m8(i) = normal(rng);
    for (int i = 0; i < 9; ++i) m3(i) = normal(rng);
    for (int i = 0; i < 9; ++i) r3(i) = normal(rng);
    options.state_weight = m8 * m8.transpose() + Matrix8d::Identity();
    options.terminal_state_weight = 3.0 * options.state_weight;
    options.input_weight = m3 * m3.transpose();
    options.input_rate_weight = r3 * r3.transpose();
  }
  return options;
}

INSTANTIATE_TEST_SUITE_P(Weights, MpcGradient,
                         ::testing::Values(GradientCase{GradientOptions(false), false},
                                           GradientCase{GradientOptions(false), true},
                                           GradientCase{GradientOptions(true), true}),
                         [](const ::testing::TestParamInfo<GradientCase>& param_info) {
                           return std::string(param_info.index == 2 ? "Full" : "Diagonal") +
                                  (param_info.param.with_other_uav ? "WithSeparation" : "");
                         });

TEST(Mpc, OptimumSatisfiesBoundConstrainedFirstOrderConditions) {
  const QuadrotorModel model;
  MpcOptions options;
  options.horizon_steps = 20;
  options.ftol_rel = 1e-14;
  options.xtol_rel = 1e-14;
  options.max_evaluations = 20000;
  Mpc mpc(model, options);
  // A 3 m climb and 3 m sideways jump saturate thrust and tilt early in the horizon.
  const Vector8d x0 = StateAt(0.0, 0.0, 1.0);
  const Vector8d goal = StateAt(3.0, -3.0, 4.0);
  const Mpc::Solution solution = mpc.SolveToWaypoint(x0, goal);
  ASSERT_GT(solution.nlopt_result, 0) << "nlopt result " << solution.nlopt_result;

  Eigen::VectorXd inputs(3 * options.horizon_steps);
  for (int k = 0; k < options.horizon_steps; ++k) inputs.segment<3>(3 * k) = solution.inputs[k];
  const std::vector<Vector8d> reference(options.horizon_steps + 1, goal);
  // Tolerance scale: the gradient at the hover guess.
  const Eigen::VectorXd hover_inputs = model.HoverInput().replicate(options.horizon_steps, 1);
  const Eigen::VectorXd initial_gradient =
      mpc.Gradient(x0, reference, nullptr, model.HoverInput(), hover_inputs);
  const Eigen::VectorXd gradient = mpc.Gradient(x0, reference, nullptr, model.HoverInput(), inputs);
  const double tolerance = 1e-4 * initial_gradient.cwiseAbs().maxCoeff();

  int active = 0;
  for (int i = 0; i < inputs.size(); ++i) {
    const double range = mpc.upper_bounds()[i] - mpc.lower_bounds()[i];
    const bool at_lower = inputs[i] <= mpc.lower_bounds()[i] + 1e-9 * range;
    const bool at_upper = inputs[i] >= mpc.upper_bounds()[i] - 1e-9 * range;
    if (at_lower) {
      EXPECT_GT(gradient[i], -tolerance) << "variable " << i << " at its lower bound";
    } else if (at_upper) {
      EXPECT_LT(gradient[i], tolerance) << "variable " << i << " at its upper bound";
    } else {
      EXPECT_NEAR(gradient[i], 0.0, tolerance) << "interior variable " << i;
    }
    active += at_lower || at_upper;
  }
  EXPECT_GT(active, 0) << "the case should exercise the bounds";
}

// Closed loop: Rk4Step plant at 500 Hz, MPC at 20 Hz, input held in between. Returns the
// plant states after every plant step.
std::vector<Vector8d> SimulateToWaypoint(Mpc* mpc, const Vector8d& x0, const Vector8d& goal,
                                         double duration_s) {
  const int steps = static_cast<int>(std::round(duration_s / kSimStepS));
  std::vector<Vector8d> states;
  Vector8d x = x0;
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  for (int i = 0; i < steps; ++i) {
    if (i % kSimStepsPerSolve == 0) u = mpc->SolveToWaypoint(x, goal).u0;
    x = mpc->model().Rk4Step(x, u, kSimStepS);
    states.push_back(x);
  }
  return states;
}

TEST(Mpc, HoverAtReferenceStaysWithinOneMillimetre) {
  Mpc mpc{QuadrotorModel(), MpcOptions()};
  const Vector8d hover = StateAt(0.5, -1.0, 1.5);
  for (const Vector8d& x : SimulateToWaypoint(&mpc, hover, hover, 5.0)) {
    ASSERT_LT((x.head<3>() - hover.head<3>()).norm(), 1e-3);
  }
}

// 1 m steps settle to < 2 cm within 4 s with < 5 % overshoot (the defaults give ≈ 2 s and no
// measurable overshoot) and little cross-axis motion.
class MpcStep : public ::testing::TestWithParam<int> {};

TEST_P(MpcStep, SettlesWithBoundedOvershoot) {
  const int axis = GetParam();
  Mpc mpc{QuadrotorModel(), MpcOptions()};
  const Vector8d start = StateAt(0.0, 0.0, 1.0);
  Vector8d goal = start;
  goal[axis] += 1.0;
  const std::vector<Vector8d> states = SimulateToWaypoint(&mpc, start, goal, 8.0);
  double overshoot = 0.0, cross_axis = 0.0;
  for (size_t i = 0; i < states.size(); ++i) {
    const Eigen::Vector3d error = states[i].head<3>() - goal.head<3>();
    overshoot = std::max(overshoot, error[axis]);
    for (int j = 0; j < 3; ++j) {
      if (j != axis) cross_axis = std::max(cross_axis, std::abs(error[j]));
    }
    if ((i + 1) * kSimStepS >= 4.0) {
      ASSERT_LT(error.norm(), 0.02) << "t = " << (i + 1) * kSimStepS << " s";
    }
  }
  EXPECT_LT(overshoot, 0.05);
  EXPECT_LT(cross_axis, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Axes, MpcStep, ::testing::Values(0, 2),
                         [](const ::testing::TestParamInfo<int>& param_info) {
                           return std::string(param_info.param == 0 ? "X" : "Z");
                         });

TEST(Mpc, WarmStartReducesEvaluations) {
  const QuadrotorModel model;
  const Vector8d start = StateAt(0.0, 0.0, 1.0);
  const Vector8d goal = StateAt(1.0, 0.0, 1.5);
  Mpc warm(model, MpcOptions());
  const Mpc::Solution first = warm.SolveToWaypoint(start, goal);
  Vector8d x = start;
  for (int i = 0; i < kSimStepsPerSolve; ++i) x = model.Rk4Step(x, first.u0, kSimStepS);
  const Mpc::Solution second = warm.SolveToWaypoint(x, goal);

  Mpc cold(model, MpcOptions());
  const Mpc::Solution cold_second = cold.SolveToWaypoint(x, goal);
  EXPECT_LT(second.evaluations, first.evaluations);
  EXPECT_LT(second.evaluations, cold_second.evaluations);
}

TEST(Mpc, ResetRestoresTheColdStart) {
  Mpc mpc{QuadrotorModel(), MpcOptions()};
  const Vector8d start = StateAt(0.0, 0.0, 1.0);
  const Vector8d goal = StateAt(0.0, 1.0, 1.0);
  const Mpc::Solution cold = mpc.SolveToWaypoint(start, goal);
  EXPECT_EQ(mpc.previous_input(), cold.u0);
  mpc.SolveToWaypoint(start, goal);
  mpc.Reset();
  EXPECT_EQ(mpc.previous_input(), QuadrotorModel().HoverInput());
  const Mpc::Solution again = mpc.SolveToWaypoint(start, goal);
  EXPECT_EQ(again.evaluations, cold.evaluations);
  EXPECT_EQ(again.u0, cold.u0);
}

TEST(Mpc, SolutionIsConsistent) {
  const QuadrotorModel model;
  const MpcOptions options;
  Mpc mpc(model, options);
  const Vector8d start = StateAt(0.0, 0.0, 1.0);
  const Vector8d goal = StateAt(0.7, -0.3, 1.2);
  const Mpc::Solution solution = mpc.SolveToWaypoint(start, goal);
  ASSERT_EQ(solution.inputs.size(), static_cast<size_t>(options.horizon_steps));
  ASSERT_EQ(solution.predicted.size(), static_cast<size_t>(options.horizon_steps) + 1);
  EXPECT_EQ(solution.u0, solution.inputs.front());
  EXPECT_EQ(solution.predicted.front(), start);
  Eigen::VectorXd inputs(3 * options.horizon_steps);
  for (int k = 0; k < options.horizon_steps; ++k) {
    inputs.segment<3>(3 * k) = solution.inputs[k];
    EXPECT_EQ(solution.predicted[k + 1],
              model.EulerStep(solution.predicted[k], solution.inputs[k], options.step_s));
    EXPECT_TRUE((solution.inputs[k].array() >= mpc.lower_bounds().segment<3>(3 * k).array()).all());
    EXPECT_TRUE((solution.inputs[k].array() <= mpc.upper_bounds().segment<3>(3 * k).array()).all());
  }
  const std::vector<Vector8d> reference(options.horizon_steps + 1, goal);
  EXPECT_DOUBLE_EQ(solution.cost, mpc.Cost(start, reference, nullptr, model.HoverInput(), inputs));
  EXPECT_GT(solution.nlopt_result, 0);
  EXPECT_GT(solution.evaluations, 0);
  // The predicted end state approaches the goal.
  EXPECT_LT((solution.predicted.back().head<3>() - goal.head<3>()).norm(),
            (start.head<3>() - goal.head<3>()).norm());
}

TEST(Mpc, AllAlgorithmsReachSimilarCosts) {
  const QuadrotorModel model;
  const Vector8d start = StateAt(0.0, 0.0, 1.0);
  const Vector8d goal = StateAt(1.0, 0.5, 1.5);
  std::vector<double> costs;
  for (MpcAlgorithm algorithm : {MpcAlgorithm::kLbfgs, MpcAlgorithm::kTruncatedNewton,
                                 MpcAlgorithm::kSlsqp, MpcAlgorithm::kGaussNewton}) {
    MpcOptions options;
    options.horizon_steps = 15;
    options.algorithm = algorithm;
    options.ftol_rel = 1e-10;
    options.max_evaluations = 2000;
    Mpc mpc(model, options);
    const Mpc::Solution solution = mpc.SolveToWaypoint(start, goal);
    EXPECT_GT(solution.nlopt_result, 0) << "algorithm " << static_cast<int>(algorithm);
    costs.push_back(solution.cost);
  }
  const double best = *std::min_element(costs.begin(), costs.end());
  for (double cost : costs) EXPECT_LT(cost, best * (1.0 + 1e-3));
}

TEST(Mpc, SeparationPenaltyKeepsUavsApartAndTethered) {
  const QuadrotorModel model;
  MpcOptions options;
  options.separation_min_m = 0.5;
  options.separation_max_m = 1.5;
  const double duration_s = 10.0;
  const auto fly = [&](const Vector8d& goal, const Eigen::Vector3d& other_position, double* closest,
                       double* farthest) {
    Mpc mpc(model, options);
    const std::vector<Eigen::Vector3d> other(options.horizon_steps + 1, other_position);
    Vector8d x = StateAt(0.0, 0.0, 1.0);
    Eigen::Vector3d u;
    *closest = std::numeric_limits<double>::infinity();
    *farthest = 0.0;
    for (int i = 0; i < static_cast<int>(duration_s / kSimStepS); ++i) {
      if (i % kSimStepsPerSolve == 0) u = mpc.SolveToWaypoint(x, goal, &other).u0;
      x = model.Rk4Step(x, u, kSimStepS);
      const double distance = (x.head<3>() - other_position).norm();
      *closest = std::min(*closest, distance);
      *farthest = std::max(*farthest, distance);
    }
    return x;
  };
  double closest = 0.0, farthest = 0.0;
  // The other UAV hovers next to the straight path: pass it with most of d_min kept.
  Vector8d end = fly(StateAt(2.0, 0.0, 1.0), Eigen::Vector3d(1.0, 0.1, 1.0), &closest, &farthest);
  EXPECT_GT(closest, 0.4);
  EXPECT_LT((end.head<3>() - Eigen::Vector3d(2.0, 0.0, 1.0)).norm(), 0.02);
  // A waypoint 3 m from the other UAV: stop near d_max = 1.5 m instead.
  end = fly(StateAt(3.0, 0.0, 1.0), Eigen::Vector3d(0.0, 0.0, 1.0), &closest, &farthest);
  EXPECT_LT(farthest, 1.6);
  EXPECT_GT(end[0], 1.4);
}

// ---- Hard cases: converged, not just stopped ----------------------------------------------------

enum class HardCase { kKicks, kSteps, kColdStart };

// Closed loop on a hard case (see bench/bench_mpc.cpp, which times the same cases): every
// solve's first input must lie within 1e-3 of each input's bound range of the tight solve's,
// within 40 evaluations (the measured maximum is 30), never at the cap.
//   kKicks: the 1 m/s circle, the plant with 2× the model's drag, 0.5 m/s kicks every 1 s;
//   kSteps: a waypoint jumping 1 m every 2 s;
//   kColdStart: cold solves 0.5 m and 0.5 m/s off the circle.
void ExpectConvergedOn(HardCase hard_case, int solves) {
  const QuadrotorModel model;
  QuadrotorModel plant = model;
  if (hard_case == HardCase::kKicks) {
    plant.drag_x *= 2.0;
    plant.drag_y *= 2.0;
    plant.drag_z *= 2.0;
  }
  const MpcOptions options;
  ASSERT_EQ(options.algorithm, MpcAlgorithm::kGaussNewton);
  Mpc mpc(model, options), oracle(model, options);
  const int n = options.horizon_steps;
  const auto circle = [](double t) {
    Vector8d x = StateAt(std::cos(t), std::sin(t), 1.0);
    x.segment<3>(3) << -std::sin(t), std::cos(t), 0.0;
    return x;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto random_direction = [&]() {
    const Eigen::Vector3d d(unit(rng), unit(rng), unit(rng) + 2.0);  // never near zero
    return Eigen::Vector3d(d.normalized());
  };
  std::vector<Vector8d> reference(n + 1);
  Vector8d x = hard_case == HardCase::kSteps ? StateAt(0.0, 0.0, 1.0) : circle(0.0);
  Vector8d waypoint = x;
  double t = 0.0;
  int worst_evaluations = 0;
  for (int solve = 0; solve < solves; ++solve) {
    if (hard_case == HardCase::kColdStart) {
      mpc.Reset();
      t = 3.0 * (unit(rng) + 1.0);
      x = circle(t);
      x.head<3>() += 0.5 * random_direction();
      x.segment<3>(3) -= 0.5 * random_direction();
    } else if (hard_case == HardCase::kKicks && solve > 0 && solve % 20 == 0) {
      x.segment<3>(3) += 0.5 * (solve % 40 == 0 ? 1.0 : -1.0) * random_direction();
    } else if (hard_case == HardCase::kSteps && solve > 0 && solve % 40 == 0) {
      const int step = solve / 40 - 1;
      waypoint[step % 3] += step % 6 < 3 ? 1.0 : -1.0;
    }
    for (int k = 0; k <= n; ++k) {
      reference[k] = hard_case == HardCase::kSteps ? waypoint : circle(t + k * options.step_s);
    }
    const Eigen::Vector3d previous_input = mpc.previous_input();
    const Mpc::Solution solution = mpc.Solve(x, reference);
    // From hover, not from the solution: the oracle shares nothing with the solve under test.
    const Eigen::Vector3d tight = TightFirstInput(
        &oracle, x, reference, previous_input, std::vector<Eigen::Vector3d>(n, model.HoverInput()));
    const double error = InputError(mpc, solution.u0, tight);
    ASSERT_LT(error, 1e-3) << "solve " << solve << ": u0 " << solution.u0.transpose() << ", tight "
                           << tight.transpose();
    ASSERT_EQ(solution.nlopt_result, nlopt::XTOL_REACHED) << "solve " << solve;
    worst_evaluations = std::max(worst_evaluations, solution.evaluations);
    for (int i = 0; i < kSimStepsPerSolve; ++i) x = plant.Rk4Step(x, solution.u0, kSimStepS);
    t += options.step_s;
  }
  EXPECT_LE(worst_evaluations, 40);
}

TEST(MpcHardCase, KicksWithTwiceThePlantDragConverge) { ExpectConvergedOn(HardCase::kKicks, 60); }
TEST(MpcHardCase, ReferenceStepsConverge) { ExpectConvergedOn(HardCase::kSteps, 120); }
TEST(MpcHardCase, ColdStartsOffTheReferenceConverge) {
  ExpectConvergedOn(HardCase::kColdStart, 20);
}

// The NLopt default stopping rule (ftol_rel) stops a warm-started L-BFGS solve early after a
// kick; Gauss–Newton on the same problems does not. Guards the reason for the default.
TEST(MpcHardCase, GaussNewtonNeedsFewerEvaluationsThanLbfgsFromCold) {
  const QuadrotorModel model;
  MpcOptions lbfgs_options;
  lbfgs_options.algorithm = MpcAlgorithm::kLbfgs;
  Mpc gauss_newton(model, MpcOptions()), lbfgs(model, lbfgs_options);
  const Vector8d start = StateAt(0.0, 0.0, 1.0);
  const Vector8d goal = StateAt(1.0, -1.0, 2.0);
  const Mpc::Solution a = gauss_newton.SolveToWaypoint(start, goal);
  const Mpc::Solution b = lbfgs.SolveToWaypoint(start, goal);
  EXPECT_LT(a.evaluations, b.evaluations / 3);
  EXPECT_LE(a.cost, b.cost * (1.0 + 1e-6));
}

// Finite weights whose products overflow make the Gauss–Newton Hessian non-finite: the solve
// must end (reporting a failure) rather than grow its ridge forever.
TEST(Mpc, OverflowingWeightsEndTheSolveWithAFailure) {
  MpcOptions options;
  options.state_weight *= 1e300;
  options.terminal_state_weight *= 1e300;
  Mpc mpc(QuadrotorModel(), options);
  const Mpc::Solution solution = mpc.SolveToWaypoint(StateAt(0.0, 0.0, 1.0), StateAt(1e3, 0, 1));
  EXPECT_LT(solution.nlopt_result, 0);
  EXPECT_LE(solution.evaluations, options.max_evaluations);
}

TEST(Mpc, InvalidOptionsThrowNamingTheField) {
  const auto expect_field = [](const MpcOptions& options, const std::string& field) {
    try {
      Mpc(QuadrotorModel(), options);
      ADD_FAILURE() << "no throw for " << field;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(field), std::string::npos) << error.what();
    }
  };
  const auto with = [](const std::function<void(MpcOptions*)>& change) {
    MpcOptions options;
    change(&options);
    return options;
  };
  expect_field(with([](MpcOptions* o) { o->horizon_steps = 0; }), "horizon_steps");
  expect_field(with([](MpcOptions* o) { o->step_s = 0.0; }), "step_s");
  expect_field(with([](MpcOptions* o) { o->step_s = 0.25; }), "step_s");  // >= 2·τ
  expect_field(with([](MpcOptions* o) { o->state_weight(2, 2) = std::nan(""); }), "state_weight");
  expect_field(with([](MpcOptions* o) { o->terminal_state_weight(0, 1) = 1.0; }),
               "terminal_state_weight");  // not symmetric
  expect_field(with([](MpcOptions* o) { o->input_weight(1, 1) = -1.0; }), "input_weight");
  expect_field(with([](MpcOptions* o) { o->input_rate_weight(0, 0) = INFINITY; }),
               "input_rate_weight");
  expect_field(with([](MpcOptions* o) { o->thrust_max_mps2 = o->thrust_min_mps2; }),
               "thrust_max_mps2");
  expect_field(with([](MpcOptions* o) { o->thrust_min_mps2 = -1.0; }), "thrust_min_mps2");
  expect_field(with([](MpcOptions* o) { o->roll_ref_max_rad = 0.0; }), "roll_ref_max_rad");
  expect_field(with([](MpcOptions* o) { o->pitch_ref_max_rad = 2.0; }), "pitch_ref_max_rad");
  expect_field(with([](MpcOptions* o) { o->separation_weight = -1.0; }), "separation_weight");
  expect_field(with([](MpcOptions* o) { o->separation_min_m = std::nan(""); }), "separation_min_m");
  expect_field(with([](MpcOptions* o) { o->separation_max_m = 0.1; }), "separation_max_m");
  expect_field(with([](MpcOptions* o) { o->ftol_rel = -1.0; }), "ftol_rel");
  expect_field(with([](MpcOptions* o) { o->xtol_rel = std::nan(""); }), "xtol_rel");
  expect_field(with([](MpcOptions* o) { o->max_evaluations = 0; }), "max_evaluations");
  expect_field(with([](MpcOptions* o) { o->max_time_s = -1.0; }), "max_time_s");
  // Upper bounds: INT_MAX steps would overflow the 3·N buffers and never return.
  expect_field(with([](MpcOptions* o) { o->horizon_steps = MpcOptions::kMaxHorizonSteps + 1; }),
               "horizon_steps must be an integer in [1, 10000]");
  expect_field(with([](MpcOptions* o) { o->horizon_steps = std::numeric_limits<int>::max(); }),
               "horizon_steps");
  expect_field(with([](MpcOptions* o) { o->max_evaluations = std::numeric_limits<int>::max(); }),
               "max_evaluations");
  expect_field(with([](MpcOptions* o) { o->max_time_s = 1e300; }), "max_time_s");

  QuadrotorModel bad_model;
  bad_model.tau_pitch_s = -0.1;
  EXPECT_THROW(Mpc(bad_model, MpcOptions()), std::invalid_argument);
}

TEST(Mpc, BadProblemSizesThrow) {
  Mpc mpc{QuadrotorModel(), MpcOptions()};
  const Vector8d x0 = StateAt(0.0, 0.0, 1.0);
  const std::vector<Vector8d> short_reference(10, x0);
  EXPECT_THROW(mpc.Solve(x0, short_reference), std::invalid_argument);
  const std::vector<Vector8d> reference(mpc.options().horizon_steps + 1, x0);
  const std::vector<Eigen::Vector3d> short_other(3, Eigen::Vector3d::Zero());
  EXPECT_THROW(mpc.Solve(x0, reference, &short_other), std::invalid_argument);
  Vector8d bad = x0;
  bad[4] = std::nan("");
  EXPECT_THROW(mpc.Solve(bad, reference), std::invalid_argument);
  EXPECT_THROW(mpc.Cost(x0, reference, nullptr, Eigen::Vector3d::Zero(), Eigen::VectorXd(5)),
               std::invalid_argument);
}

}  // namespace
}  // namespace tetherplan
