#include "core/execution/mpc.h"

#include "core/util/validation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <nlopt.hpp>

namespace tetherplan {
namespace {

constexpr double kHalfPi = 1.57079632679489661923;

// Weights must be finite, symmetric and positive semidefinite.
template <typename Matrix>
void RequireWeight(const Validation& v, const Matrix& weight, const char* field) {
  v.Require(weight.allFinite(), field, "finite");
  const double scale = std::max(1.0, weight.cwiseAbs().maxCoeff());
  v.Require(!((weight - weight.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale), field,
            "symmetric");
  // Pivoted LDLᵀ handles semidefinite matrices; a negative pivot means an indefinite weight.
  const Eigen::LDLT<Matrix> ldlt(weight);
  v.Require(!(ldlt.vectorD().minCoeff() < -1e-12 * scale), field, "positive semidefinite");
}

template <int n>
void RequireSize(const std::vector<Eigen::Matrix<double, n, 1>>& values, size_t expected,
                 const char* what) {
  if (values.size() != expected) {
    throw std::invalid_argument(std::string("Mpc: ") + what + " has " +
                                std::to_string(values.size()) +
                                " entries, expected N+1 = " + std::to_string(expected));
  }
  for (const auto& value : values) {
    if (!value.allFinite())
      throw std::invalid_argument(std::string("Mpc: ") + what + " is not finite");
  }
}

}  // namespace

void MpcOptions::Validate() const {
  const Validation v("MpcOptions::");
  v.IntInRange(horizon_steps, 1, kMaxHorizonSteps, "horizon_steps");
  v.Positive(step_s, "step_s");
  RequireWeight(v, state_weight, "state_weight");
  RequireWeight(v, terminal_state_weight, "terminal_state_weight");
  RequireWeight(v, input_weight, "input_weight");
  RequireWeight(v, input_rate_weight, "input_rate_weight");
  v.NonNegative(thrust_min_mps2, "thrust_min_mps2");
  v.Require(std::isfinite(thrust_max_mps2) && thrust_max_mps2 > thrust_min_mps2, "thrust_max_mps2",
            "finite and > thrust_min_mps2", thrust_max_mps2);
  v.Require(roll_ref_max_rad > 0.0 && roll_ref_max_rad < kHalfPi, "roll_ref_max_rad",
            "in (0, pi/2)", roll_ref_max_rad);
  v.Require(pitch_ref_max_rad > 0.0 && pitch_ref_max_rad < kHalfPi, "pitch_ref_max_rad",
            "in (0, pi/2)", pitch_ref_max_rad);
  v.NonNegative(separation_weight, "separation_weight");
  v.NonNegative(separation_min_m, "separation_min_m");
  v.Require(separation_max_m > separation_min_m, "separation_max_m", "> separation_min_m (or +inf)",
            separation_max_m);
  v.Require(algorithm == MpcAlgorithm::kLbfgs || algorithm == MpcAlgorithm::kTruncatedNewton ||
                algorithm == MpcAlgorithm::kSlsqp,
            "algorithm", "an MpcAlgorithm enumerator", static_cast<int>(algorithm));
  v.NonNegative(ftol_rel, "ftol_rel");
  v.NonNegative(xtol_rel, "xtol_rel");
  v.IntInRange(max_evaluations, 1, kMaxEvaluations, "max_evaluations");
  v.InRange(max_time_s, 0.0, kMaxTime_s, "max_time_s");
}

Mpc::Mpc(const QuadrotorModel& model, const MpcOptions& options)
    : model_(model), options_(options) {
  model_.Validate();
  options_.Validate();
  Validation("MpcOptions::")
      .Require(options_.step_s < 2.0 * std::min(model_.tau_roll_s, model_.tau_pitch_s), "step_s",
               "< 2·min(tau_roll_s, tau_pitch_s) for a stable Euler prediction", options_.step_s);

  const auto set_weight = [](const auto& matrix, auto* weight) {
    weight->full = matrix;
    weight->diagonal = matrix.diagonal();
    weight->is_diagonal = matrix.isDiagonal(0.0);
  };
  set_weight(options_.state_weight, &state_weight_);
  set_weight(options_.terminal_state_weight, &terminal_weight_);
  set_weight(options_.input_weight, &input_weight_);
  set_weight(options_.input_rate_weight, &input_rate_weight_);

  const int n = options_.horizon_steps;
  hover_input_ = model_.HoverInput();
  lower_.resize(3 * n);
  upper_.resize(3 * n);
  for (int k = 0; k < n; ++k) {
    lower_.segment<3>(3 * k) << options_.thrust_min_mps2, -options_.roll_ref_max_rad,
        -options_.pitch_ref_max_rad;
    upper_.segment<3>(3 * k) << options_.thrust_max_mps2, options_.roll_ref_max_rad,
        options_.pitch_ref_max_rad;
  }
  previous_solution_.resize(3 * n);
  states_.resize(n + 1);
  waypoint_reference_.resize(n + 1);
  decision_.resize(3 * n);
  best_decision_.resize(3 * n);
  Reset();
}

void Mpc::Reset() {
  has_previous_solution_ = false;
  previous_input_ = hover_input_;
}

void Mpc::SetProblem(const Vector8d& x0, const std::vector<Vector8d>& reference,
                     const std::vector<Eigen::Vector3d>* other_uav_reference,
                     const Eigen::Vector3d& previous_input) {
  const size_t n_plus_1 = static_cast<size_t>(options_.horizon_steps) + 1;
  if (!x0.allFinite()) throw std::invalid_argument("Mpc: x0 is not finite");
  if (!previous_input.allFinite()) throw std::invalid_argument("Mpc: previous input is not finite");
  RequireSize(reference, n_plus_1, "reference");
  if (other_uav_reference != nullptr) {
    RequireSize(*other_uav_reference, n_plus_1, "other_uav_reference");
  }
  x0_ = x0;
  reference_ = &reference;
  other_uav_reference_ = other_uav_reference;
  problem_previous_input_ = previous_input;
}

double Mpc::StateTerm(int k, const Weight<8>& weight, Vector8d* gradient) const {
  const Vector8d error = states_[k] - (*reference_)[k];
  const Vector8d weighted = weight.is_diagonal ? Vector8d(weight.diagonal.cwiseProduct(error))
                                               : Vector8d(weight.full * error);
  double cost = error.dot(weighted);
  *gradient = 2.0 * weighted;

  if (other_uav_reference_ != nullptr && options_.separation_weight > 0.0) {
    const Eigen::Vector3d offset = states_[k].head<3>() - (*other_uav_reference_)[k];
    const double distance = offset.norm();
    // Signed violation: negative when too close, positive when too far, 0 inside the band.
    double violation = 0.0;
    if (distance < options_.separation_min_m) {
      violation = distance - options_.separation_min_m;
    } else if (distance > options_.separation_max_m) {
      violation = distance - options_.separation_max_m;
    }
    if (violation != 0.0) {
      cost += options_.separation_weight * violation * violation;
      // At coincident positions the direction is undefined; the penalty then only adds cost.
      if (distance > 1e-12) {
        gradient->head<3>() += (2.0 * options_.separation_weight * violation / distance) * offset;
      }
    }
  }
  return cost;
}

double Mpc::Evaluate(const double* u, double* gradient) {
  ++evaluations_;
  const int n = options_.horizon_steps;
  const double dt = options_.step_s;
  const auto input = [u](int k) { return Eigen::Map<const Eigen::Vector3d>(u + 3 * k); };
  const auto weigh3 = [](const Weight<3>& weight, const Eigen::Vector3d& v) -> Eigen::Vector3d {
    return weight.is_diagonal ? Eigen::Vector3d(weight.diagonal.cwiseProduct(v))
                              : Eigen::Vector3d(weight.full * v);
  };

  states_[0] = x0_;
  for (int k = 0; k < n; ++k) states_[k + 1] = model_.EulerStep(states_[k], input(k), dt);

  // Backward pass: cost terms and the adjoint λ_k = ∂J/∂x_k together.
  Vector8d lambda, lambda_x, state_gradient;
  Eigen::Vector3d lambda_u;
  double cost = StateTerm(n, terminal_weight_, &lambda);
  Eigen::Vector3d rate_gradient_next = Eigen::Vector3d::Zero();  // 2·Q_Δu·(u_{k+1} − u_k)
  for (int k = n - 1; k >= 0; --k) {
    const Eigen::Vector3d u_k = input(k);
    const Eigen::Vector3d deviation = u_k - hover_input_;
    const Eigen::Vector3d rate =
        u_k - (k > 0 ? Eigen::Vector3d(input(k - 1)) : problem_previous_input_);
    const Eigen::Vector3d weighted_deviation = weigh3(input_weight_, deviation);
    const Eigen::Vector3d weighted_rate = weigh3(input_rate_weight_, rate);
    cost += deviation.dot(weighted_deviation) + rate.dot(weighted_rate);
    cost += StateTerm(k, state_weight_, &state_gradient);
    if (gradient != nullptr) {
      model_.EulerStepAdjoint(states_[k], u_k, dt, lambda, &lambda_x, &lambda_u);
      Eigen::Map<Eigen::Vector3d>(gradient + 3 * k) =
          lambda_u + 2.0 * (weighted_deviation + weighted_rate) - rate_gradient_next;
      rate_gradient_next = 2.0 * weighted_rate;
      lambda = lambda_x + state_gradient;
    }
  }

  if (cost < best_cost_) {
    best_cost_ = cost;
    std::copy(u, u + 3 * n, best_decision_.begin());
  }
  return cost;
}

double Mpc::NloptObjective(unsigned /*n*/, const double* u, double* gradient, void* data) {
  return static_cast<Mpc*>(data)->Evaluate(u, gradient);
}

double Mpc::Cost(const Vector8d& x0, const std::vector<Vector8d>& reference,
                 const std::vector<Eigen::Vector3d>* other_uav_reference,
                 const Eigen::Vector3d& previous_input, const Eigen::VectorXd& inputs) {
  if (inputs.size() != 3 * options_.horizon_steps) {
    throw std::invalid_argument("Mpc::Cost: inputs must have 3·N entries");
  }
  SetProblem(x0, reference, other_uav_reference, previous_input);
  return Evaluate(inputs.data(), nullptr);
}

Eigen::VectorXd Mpc::Gradient(const Vector8d& x0, const std::vector<Vector8d>& reference,
                              const std::vector<Eigen::Vector3d>* other_uav_reference,
                              const Eigen::Vector3d& previous_input,
                              const Eigen::VectorXd& inputs) {
  if (inputs.size() != 3 * options_.horizon_steps) {
    throw std::invalid_argument("Mpc::Gradient: inputs must have 3·N entries");
  }
  SetProblem(x0, reference, other_uav_reference, previous_input);
  Eigen::VectorXd gradient(inputs.size());
  Evaluate(inputs.data(), gradient.data());
  return gradient;
}

Mpc::Solution Mpc::SolveToWaypoint(const Vector8d& x0, const Vector8d& waypoint,
                                   const std::vector<Eigen::Vector3d>* other_uav_reference) {
  std::fill(waypoint_reference_.begin(), waypoint_reference_.end(), waypoint);
  return Solve(x0, waypoint_reference_, other_uav_reference);
}

Mpc::Solution Mpc::Solve(const Vector8d& x0, const std::vector<Vector8d>& reference,
                         const std::vector<Eigen::Vector3d>* other_uav_reference) {
  const auto start = std::chrono::steady_clock::now();
  SetProblem(x0, reference, other_uav_reference, previous_input_);
  const int n = options_.horizon_steps;

  // Warm start: the previous plan advanced by one step, its last input repeated.
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < 3; ++i) {
      const double guess = has_previous_solution_
                               ? previous_solution_[3 * std::min(k + 1, n - 1) + i]
                               : hover_input_[i];
      decision_[3 * k + i] = std::clamp(guess, lower_[3 * k + i], upper_[3 * k + i]);
    }
  }

  nlopt::algorithm algorithm = nlopt::LD_LBFGS;
  switch (options_.algorithm) {
    case MpcAlgorithm::kLbfgs:
      algorithm = nlopt::LD_LBFGS;
      break;
    case MpcAlgorithm::kTruncatedNewton:
      algorithm = nlopt::LD_TNEWTON;
      break;
    case MpcAlgorithm::kSlsqp:
      algorithm = nlopt::LD_SLSQP;
      break;
  }
  nlopt::opt optimizer(algorithm, static_cast<unsigned>(3 * n));
  optimizer.set_lower_bounds(std::vector<double>(lower_.data(), lower_.data() + 3 * n));
  optimizer.set_upper_bounds(std::vector<double>(upper_.data(), upper_.data() + 3 * n));
  optimizer.set_min_objective(&Mpc::NloptObjective, this);
  optimizer.set_ftol_rel(options_.ftol_rel);
  optimizer.set_xtol_rel(options_.xtol_rel);
  optimizer.set_maxeval(options_.max_evaluations);
  if (options_.max_time_s > 0.0) optimizer.set_maxtime(options_.max_time_s);

  evaluations_ = 0;
  best_cost_ = std::numeric_limits<double>::infinity();
  int result = nlopt::FAILURE;
  double cost = 0.0;
  // The best evaluated point is tracked in Evaluate, so an early stop still yields a plan.
  try {
    result = optimizer.optimize(decision_, cost);
  } catch (const nlopt::roundoff_limited&) {
    result = nlopt::ROUNDOFF_LIMITED;
  } catch (const nlopt::forced_stop&) {
    result = nlopt::FORCED_STOP;
  } catch (const std::runtime_error&) {
    result = nlopt::FAILURE;
  }
  if (!(best_cost_ < std::numeric_limits<double>::infinity())) {
    Evaluate(decision_.data(), nullptr);  // optimiser gave up before evaluating: use the guess
  }

  previous_solution_ = best_decision_;
  has_previous_solution_ = true;

  Solution solution;
  solution.inputs.resize(n);
  for (int k = 0; k < n; ++k) {
    solution.inputs[k] = Eigen::Map<const Eigen::Vector3d>(best_decision_.data() + 3 * k);
  }
  solution.u0 = solution.inputs.front();
  solution.predicted.resize(n + 1);
  solution.predicted[0] = x0;
  for (int k = 0; k < n; ++k) {
    solution.predicted[k + 1] =
        model_.EulerStep(solution.predicted[k], solution.inputs[k], options_.step_s);
  }
  solution.cost = best_cost_;
  solution.evaluations = evaluations_;
  solution.nlopt_result = result;
  previous_input_ = solution.u0;
  solution.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return solution;
}

}  // namespace tetherplan
