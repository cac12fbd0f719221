#include "core/execution/mpc.h"

#include "core/util/validation.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <nlopt.hpp>

namespace tetherplan {
namespace {

constexpr double kHalfPi = 1.57079632679489661923;
// Ridges (each 100× the last, from 1e-9·(1 + |tr Q_uu|)) tried on a stage's Q_uu before the
// Gauss–Newton backward pass gives up.
constexpr int kMaxRidges = 8;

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

// The 3×3 matrix `h` with the rows and columns of the components not in `free` replaced by
// those of the identity: solving it fixes those components at the right-hand side's values.
Eigen::Matrix3d Restricted(const Eigen::Matrix3d& h, const std::array<bool, 3>& free) {
  Eigen::Matrix3d m = h;
  for (int i = 0; i < 3; ++i) {
    if (free[i]) continue;
    m.row(i).setZero();
    m.col(i).setZero();
    m(i, i) = 1.0;
  }
  return m;
}

// Minimises ½δᵀhδ + gᵀδ over lo ≤ δ ≤ hi exactly (h symmetric positive definite, lo ≤ 0 ≤ hi):
// the unconstrained minimiser if it is feasible, else the best feasible one among the 26
// patterns that fix some components at a bound and minimise over the others (a convex QP's
// minimiser is the free minimiser of its own pattern). *free marks the components left off
// the bounds. Returns false if h is not positive definite.
bool SolveBoxQp3(const Eigen::Matrix3d& h, const Eigen::Vector3d& g, const Eigen::Vector3d& lo,
                 const Eigen::Vector3d& hi, Eigen::Vector3d* delta, std::array<bool, 3>* free) {
  const Eigen::LLT<Eigen::Matrix3d> llt(h);
  if (llt.info() != Eigen::Success) return false;
  const auto feasible = [&](const Eigen::Vector3d& d) {
    return (d.array() >= lo.array()).all() && (d.array() <= hi.array()).all();
  };
  *delta = -llt.solve(g);
  *free = {true, true, true};
  if (feasible(*delta)) return true;
  double best = std::numeric_limits<double>::infinity();
  for (int pattern = 1; pattern < 27; ++pattern) {
    std::array<bool, 3> pattern_free;
    Eigen::Vector3d fixed = Eigen::Vector3d::Zero();
    for (int i = 0, code = pattern; i < 3; ++i, code /= 3) {
      pattern_free[i] = code % 3 == 0;
      if (code % 3 != 0) fixed[i] = code % 3 == 1 ? lo[i] : hi[i];
    }
    Eigen::Vector3d rhs = -g - h * fixed;
    for (int i = 0; i < 3; ++i) {
      if (!pattern_free[i]) rhs[i] = fixed[i];
    }
    const Eigen::Vector3d candidate = Restricted(h, pattern_free).inverse() * rhs;
    const double value = 0.5 * candidate.dot(h * candidate) + g.dot(candidate);
    if (feasible(candidate) && value < best) {
      best = value;
      *delta = candidate;
      *free = pattern_free;
    }
  }
  return true;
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
                algorithm == MpcAlgorithm::kSlsqp || algorithm == MpcAlgorithm::kGaussNewton,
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
  gains_.resize(n);
  feedforward_.resize(n);
  trial_.resize(3 * n);
  nominal_states_.resize(n + 1);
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

Matrix8d Mpc::StateTermHessian(int k, const Weight<8>& weight) const {
  Matrix8d hessian = 2.0 * weight.full;
  if (other_uav_reference_ != nullptr && options_.separation_weight > 0.0) {
    const Eigen::Vector3d offset = states_[k].head<3>() - (*other_uav_reference_)[k];
    const double distance = offset.norm();
    const bool violated =
        distance < options_.separation_min_m || distance > options_.separation_max_m;
    // Gauss–Newton: 2w·∇d·∇dᵀ of the residual √w·violation(d), ∇d = offset / d.
    if (violated && distance > 1e-12) {
      hessian.topLeftCorner<3, 3>() += (2.0 * options_.separation_weight / (distance * distance)) *
                                       (offset * offset.transpose());
    }
  }
  return hessian;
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

Eigen::Vector2d Mpc::BackwardPass() {
  ++evaluations_;
  const int n = options_.horizon_steps;
  const Eigen::Matrix3d rate_hessian = 2.0 * input_rate_weight_.full;
  const Eigen::Matrix3d input_hessian = 2.0 * input_weight_.full + rate_hessian;
  // Value function of z_k = [x_k; u_{k−1}] (u_{k−1} enters through the rate term), with
  // z_{k+1} = [f(x_k, u_k); u_k], so ∂z_{k+1}/∂z_k = [[a, 0], [0, 0]], ∂z_{k+1}/∂u_k = [[b], [I]].
  Vector11d v = Vector11d::Zero();
  Matrix11d vv = Matrix11d::Zero();
  Vector8d state_gradient;
  StateTerm(n, terminal_weight_, &state_gradient);
  v.head<8>() = state_gradient;
  vv.topLeftCorner<8, 8>() = StateTermHessian(n, terminal_weight_);
  Eigen::Vector2d predicted = Eigen::Vector2d::Zero();
  Matrix8d a;
  Matrix83d b;
  for (int k = n - 1; k >= 0; --k) {
    const Eigen::Vector3d u_k = Eigen::Map<const Eigen::Vector3d>(decision_.data() + 3 * k);
    const Eigen::Vector3d u_previous =
        k > 0 ? Eigen::Vector3d(Eigen::Map<const Eigen::Vector3d>(decision_.data() + 3 * k - 3))
              : problem_previous_input_;
    model_.EulerStepJacobians(states_[k], u_k, options_.step_s, &a, &b);
    StateTerm(k, state_weight_, &state_gradient);
    const Eigen::Vector3d rate_gradient = rate_hessian * (u_k - u_previous);

    // Q-function derivatives (blocks of the 11-dimensional z). Products of these small
    // fixed-size blocks are lazy: Eigen's blocked GEMM (packing) costs more than the flops here.
    const auto vv_xx = vv.topLeftCorner<8, 8>();
    const Eigen::Matrix<double, 3, 8> bt_v =
        b.transpose().lazyProduct(vv_xx) + vv.bottomLeftCorner<3, 8>();
    Vector11d qz;
    qz.head<8>() = state_gradient + a.transpose() * v.head<8>();
    qz.tail<3>() = -rate_gradient;
    const Eigen::Vector3d qu = 2.0 * (input_weight_.full * (u_k - hover_input_)) + rate_gradient +
                               b.transpose() * v.head<8>() + v.tail<3>();
    const Matrix8d vv_a = vv_xx.lazyProduct(a);
    Matrix11d qzz = Matrix11d::Zero();
    qzz.topLeftCorner<8, 8>() =
        a.transpose().lazyProduct(vv_a) + StateTermHessian(k, state_weight_);
    qzz.bottomRightCorner<3, 3>() = rate_hessian;
    Matrix3x11d quz;
    quz.leftCols<8>() = bt_v.lazyProduct(a);
    quz.rightCols<3>() = -rate_hessian;
    Eigen::Matrix3d quu = bt_v.lazyProduct(b) +
                          b.transpose().lazyProduct(vv.topRightCorner<8, 3>()) +
                          vv.bottomRightCorner<3, 3>() + input_hessian;

    // Step of this stage within the input bounds; singular (zero-weight) directions get a
    // growing ridge, a few times at most: a Q_uu that stays indefinite holds non-finite values
    // (overflowing weights or states), and the pass reports it instead of spinning.
    const Eigen::Vector3d lo = lower_.segment<3>(3 * k) - u_k, hi = upper_.segment<3>(3 * k) - u_k;
    Eigen::Vector3d delta;
    std::array<bool, 3> free;
    bool solved = SolveBoxQp3(quu, qu, lo, hi, &delta, &free);
    double ridge = 1e-9 * (1.0 + std::abs(quu.trace()));
    for (int attempt = 0; !solved && attempt < kMaxRidges; ++attempt, ridge *= 100.0) {
      quu.diagonal().array() += ridge;
      solved = SolveBoxQp3(quu, qu, lo, hi, &delta, &free);
    }
    if (!solved || !delta.allFinite()) {
      return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
    }
    // Feedback on the free components only: those at a bound stay there to first order.
    Matrix3x11d gain = -Restricted(quu, free).inverse().lazyProduct(quz);
    for (int i = 0; i < 3; ++i) {
      if (!free[i]) gain.row(i).setZero();
    }
    gains_[k] = gain;
    feedforward_[k] = delta;
    predicted += Eigen::Vector2d(delta.dot(qu), 0.5 * delta.dot(quu * delta));

    v = qz + gain.transpose() * (quu * delta + qu) + quz.transpose() * delta;
    const Matrix3x11d quu_gain_quz = quu.lazyProduct(gain) + quz;
    vv = qzz + gain.transpose().lazyProduct(quu_gain_quz) + quz.transpose().lazyProduct(gain);
    vv = 0.5 * (vv + vv.transpose()).eval();
  }
  return predicted;
}

double Mpc::ForwardPass(double alpha) {
  const int n = options_.horizon_steps;
  Vector8d x = x0_;
  Vector11d deviation;
  deviation.tail<3>().setZero();  // u_{−1} is given
  for (int k = 0; k < n; ++k) {
    deviation.head<8>() = x - nominal_states_[k];
    const Eigen::Vector3d nominal = Eigen::Map<const Eigen::Vector3d>(decision_.data() + 3 * k);
    const Eigen::Vector3d u = (nominal + alpha * feedforward_[k] + gains_[k] * deviation)
                                  .cwiseMax(lower_.segment<3>(3 * k))
                                  .cwiseMin(upper_.segment<3>(3 * k));
    Eigen::Map<Eigen::Vector3d>(trial_.data() + 3 * k) = u;
    deviation.tail<3>() = u - nominal;
    x = model_.EulerStep(x, u, options_.step_s);
  }
  return Evaluate(trial_.data(), nullptr);
}

int Mpc::SolveGaussNewton(std::chrono::steady_clock::time_point start) {
  const int n = options_.horizon_steps;
  constexpr int kLineSearchSteps = 12;  // α = 1, ½, …, 2⁻¹¹
  double cost = Evaluate(decision_.data(), nullptr);
  nominal_states_ = states_;
  while (true) {
    if (evaluations_ >= options_.max_evaluations) return nlopt::MAXEVAL_REACHED;
    if (options_.max_time_s > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >=
            options_.max_time_s) {
      return nlopt::MAXTIME_REACHED;
    }
    const Eigen::Vector2d predicted = BackwardPass();
    if (!predicted.allFinite()) return nlopt::FAILURE;
    double step = 0.0;
    for (int k = 0; k < n; ++k) {
      const Eigen::Array3d range =
          upper_.segment<3>(3 * k).array() - lower_.segment<3>(3 * k).array();
      step = std::max(step, (feedforward_[k].array().abs() / range).maxCoeff());
    }
    if (step <= options_.xtol_rel) return nlopt::XTOL_REACHED;
    if (-(predicted[0] + predicted[1]) <= 1e-14 * std::max(1.0, std::abs(cost))) {
      return nlopt::FTOL_REACHED;
    }
    bool accepted = false;
    double alpha = 1.0;
    for (int i = 0; i < kLineSearchSteps && !accepted; ++i, alpha *= 0.5) {
      if (evaluations_ >= options_.max_evaluations) return nlopt::MAXEVAL_REACHED;
      const double trial_cost = ForwardPass(alpha);
      const double expected = alpha * predicted[0] + alpha * alpha * predicted[1];
      // Armijo on the predicted decrease.
      accepted = trial_cost < cost && trial_cost - cost <= 1e-4 * expected;
      if (accepted) {
        cost = trial_cost;
        decision_.swap(trial_);
        nominal_states_ = states_;  // Evaluate rolled out the trial
      }
    }
    if (!accepted) return nlopt::ROUNDOFF_LIMITED;
  }
}

int Mpc::SolveNlopt() {
  const int n = options_.horizon_steps;
  nlopt::algorithm algorithm = nlopt::LD_LBFGS;
  switch (options_.algorithm) {
    case MpcAlgorithm::kTruncatedNewton:
      algorithm = nlopt::LD_TNEWTON;
      break;
    case MpcAlgorithm::kSlsqp:
      algorithm = nlopt::LD_SLSQP;
      break;
    default:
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

  double cost = 0.0;
  // The best evaluated point is tracked in Evaluate, so an early stop still yields a plan.
  try {
    return optimizer.optimize(decision_, cost);
  } catch (const nlopt::roundoff_limited&) {
    return nlopt::ROUNDOFF_LIMITED;
  } catch (const nlopt::forced_stop&) {
    return nlopt::FORCED_STOP;
  } catch (const std::runtime_error&) {
    return nlopt::FAILURE;
  }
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

  evaluations_ = 0;
  best_cost_ = std::numeric_limits<double>::infinity();
  const int result =
      options_.algorithm == MpcAlgorithm::kGaussNewton ? SolveGaussNewton(start) : SolveNlopt();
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
