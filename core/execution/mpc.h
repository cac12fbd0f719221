#pragma once

#include <chrono>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "core/execution/quadrotor.h"

namespace tetherplan {

/// Algorithm used by Mpc; all of them honour the input box bounds.
enum class MpcAlgorithm {
  kLbfgs,            ///< NLopt LD_LBFGS.
  kTruncatedNewton,  ///< NLopt LD_TNEWTON (~2× the time of L-BFGS at N = 40).
  kSlsqp,            ///< NLopt LD_SLSQP (dense QP subproblems: ~30 ms at N = 40, small N only).
  /// Default. Gauss–Newton steps through a Riccati recursion over the horizon (O(N) per step,
  /// box-constrained per stage, as in control-limited DDP) with a backtracking line search.
  /// Converges in a few steps where L-BFGS needs 100–200 evaluations (cold starts, steps,
  /// disturbances). Hand-written in mpc.cpp: NLopt has no structure-exploiting method.
  kGaussNewton,
};

/// Options of Mpc. Weights act on x = [p, v, φ, θ] and u = [T, φ_ref, θ_ref]; they must be
/// finite, symmetric and positive semidefinite (diagonal ones take a faster path). The default
/// weights settle 1 m steps to < 2 cm in ≈ 2 s without overshoot and track a 1 m/s circle of
/// radius 1 m within 15 mm (Crazyflie-like QuadrotorModel defaults), converged or not.
struct MpcOptions {
  /// Upper bounds of the counts and durations below: beyond them a solve would not return in
  /// useful time (or the buffers of 3·N doubles would not fit an int index).
  static constexpr int kMaxHorizonSteps = 10000;
  static constexpr int kMaxEvaluations = 1000000;
  static constexpr double kMaxTime_s = 1e5;

  int horizon_steps = 40;  ///< N, prediction steps, in [1, kMaxHorizonSteps].
  double step_s = 0.05;    ///< dt (s) of the Euler prediction; > 0 and < 2·τ (Euler stability).

  /// Q_x on x_k − x_ref,k for k = 0..N−1.
  Matrix8d state_weight =
      (Vector8d() << 20.0, 20.0, 30.0, 4.0, 4.0, 6.0, 0.5, 0.5).finished().asDiagonal();
  /// Q_N on x_N − x_ref,N; larger than Q_x so the 2 s horizon ends near the reference.
  Matrix8d terminal_state_weight =
      (Vector8d() << 100.0, 100.0, 150.0, 20.0, 20.0, 30.0, 2.0, 2.0).finished().asDiagonal();
  /// Q_u on u_k − u_hover, u_hover = [g, 0, 0].
  Eigen::Matrix3d input_weight = Eigen::Vector3d(0.05, 1.0, 1.0).asDiagonal();
  /// Q_Δu on u_k − u_{k−1}; u_{−1} is the input applied before the solve.
  Eigen::Matrix3d input_rate_weight = Eigen::Vector3d(0.1, 2.0, 2.0).asDiagonal();

  double thrust_min_mps2 = 0.5 * 9.81;  ///< T lower bound (m/s²), >= 0 (0.5·g by default).
  double thrust_max_mps2 = 2.0 * 9.81;  ///< T upper bound (m/s²), > thrust_min_mps2 (2·g).
  double roll_ref_max_rad = 0.5;        ///< |φ_ref| bound (rad), in (0, π/2).
  double pitch_ref_max_rad = 0.5;       ///< |θ_ref| bound (rad), in (0, π/2).

  /// Soft separation from the other UAV's reference positions q_k (only when Solve is given
  /// them): w·(max(0, d_min − |p_k − q_k|)² + max(0, |p_k − q_k| − d_max)²) for k = 0..N.
  double separation_weight = 2000.0;  ///< w (1/m²), >= 0; 0 disables the term.
  double separation_min_m = 0.5;      ///< d_min (m), >= 0.
  /// d_max (m), > d_min; +inf disables the upper side. Set it below the rope length.
  double separation_max_m = std::numeric_limits<double>::infinity();

  MpcAlgorithm algorithm = MpcAlgorithm::kGaussNewton;
  /// NLopt relative cost tolerance, >= 0. kGaussNewton ignores it: a small cost change is no
  /// sign of convergence for a warm start that begins near a stale optimum.
  double ftol_rel = 1e-6;
  /// NLopt relative input tolerance, >= 0. kGaussNewton stops when its full step moves no input
  /// by more than xtol_rel of that input's bound range (the first input then lies within
  /// ≈ xtol_rel of the range of the converged one).
  double xtol_rel = 1e-5;
  /// Evaluations per solve, in [1, kMaxEvaluations]. kGaussNewton counts each rollout (cost)
  /// and each linearisation (its Riccati backward pass) as one.
  int max_evaluations = 200;
  double max_time_s = 0.0;  ///< Wall-clock limit per solve (s), in [0, kMaxTime_s]; 0: none.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Nonlinear MPC for one quadrotor: minimises over u_0..u_{N−1} (3·N variables, box bounded)
///   Σ_{k=0}^{N−1} [ e_kᵀ Q_x e_k + (u_k − u_hover)ᵀ Q_u (u_k − u_hover)
///                   + (u_k − u_{k−1})ᵀ Q_Δu (u_k − u_{k−1}) ] + e_Nᵀ Q_N e_N
///   + separation penalty (see MpcOptions),
/// with e_k = x_k − x_ref,k and x_{k+1} = QuadrotorModel::EulerStep(x_k, u_k, dt). The gradient
/// is exact (adjoint backward pass); kGaussNewton uses the Gauss–Newton Hessian of these
/// squared residuals. Each solve is warm-started from the previous solution
/// shifted by one step, so call Solve once every dt seconds and apply Solution::u0.
/// An instance keeps that state and its evaluation buffers: it is not thread-safe, but separate
/// instances are independent.
class Mpc {
 public:
  struct Solution {
    Eigen::Vector3d u0;                   ///< Input to apply now, [T, φ_ref, θ_ref].
    std::vector<Eigen::Vector3d> inputs;  ///< u_0..u_{N−1}.
    std::vector<Vector8d> predicted;      ///< x_0..x_N under `inputs` (Euler prediction).
    double cost = 0.0;                    ///< Objective at `inputs`.
    int evaluations = 0;                  ///< Cost+gradient evaluations spent.
    /// nlopt_result code: > 0 success, < 0 failure. kGaussNewton reports NLOPT_XTOL_REACHED
    /// (converged), NLOPT_FTOL_REACHED (the predicted decrease fell to roundoff),
    /// NLOPT_MAXEVAL_REACHED / NLOPT_MAXTIME_REACHED, NLOPT_ROUNDOFF_LIMITED (no step
    /// decreased the cost) or NLOPT_FAILURE (non-finite derivatives).
    int nlopt_result = 0;
    double solve_time_s = 0.0;  ///< Wall-clock time of Solve (s).
  };

  /// Throws std::invalid_argument if model or options are invalid.
  Mpc(const QuadrotorModel& model, const MpcOptions& options);

  /// Solves from state x0 tracking `reference` (N+1 states x_ref,0..x_ref,N, e.g. a trajectory
  /// sampled every dt). `other_uav_reference` (N+1 positions, m), if given, activates the
  /// separation penalty. Never throws on optimiser trouble (the best point found is returned
  /// with its nlopt_result); throws std::invalid_argument on wrong sizes or non-finite inputs.
  Solution Solve(const Vector8d& x0, const std::vector<Vector8d>& reference,
                 const std::vector<Eigen::Vector3d>* other_uav_reference = nullptr);

  /// As Solve with the single reference state `waypoint` repeated over the horizon.
  Solution SolveToWaypoint(const Vector8d& x0, const Vector8d& waypoint,
                           const std::vector<Eigen::Vector3d>* other_uav_reference = nullptr);

  /// Forgets the warm start; the previously applied input becomes u_hover.
  void Reset();

  /// Objective at `inputs` (3·N, stacked u_k) with u_{−1} = previous_input. Testing and
  /// diagnostics hook; same preconditions as Solve.
  double Cost(const Vector8d& x0, const std::vector<Vector8d>& reference,
              const std::vector<Eigen::Vector3d>* other_uav_reference,
              const Eigen::Vector3d& previous_input, const Eigen::VectorXd& inputs);

  /// Gradient of Cost with respect to `inputs` (3·N).
  Eigen::VectorXd Gradient(const Vector8d& x0, const std::vector<Vector8d>& reference,
                           const std::vector<Eigen::Vector3d>* other_uav_reference,
                           const Eigen::Vector3d& previous_input, const Eigen::VectorXd& inputs);

  /// u_{−1} of the next Solve: the u0 of the last solve, or u_hover after Reset.
  const Eigen::Vector3d& previous_input() const { return previous_input_; }
  /// Lower and upper input bounds (3·N, stacked like `inputs`).
  const Eigen::VectorXd& lower_bounds() const { return lower_; }
  const Eigen::VectorXd& upper_bounds() const { return upper_; }
  const QuadrotorModel& model() const { return model_; }
  const MpcOptions& options() const { return options_; }

 private:
  // Weight matrix with a flag for the cheaper diagonal product.
  template <int n>
  struct Weight {
    Eigen::Matrix<double, n, n> full;
    Eigen::Matrix<double, n, 1> diagonal;
    bool is_diagonal = false;
  };

  using Vector11d = Eigen::Matrix<double, 11, 1>;
  using Matrix11d = Eigen::Matrix<double, 11, 11>;
  using Matrix3x11d = Eigen::Matrix<double, 3, 11>;

  static double NloptObjective(unsigned n, const double* u, double* gradient, void* data);
  // Runs the NLopt algorithm on decision_; returns its nlopt_result.
  int SolveNlopt();
  // Runs Gauss–Newton on decision_; returns an nlopt_result code (see Solution).
  int SolveGaussNewton(std::chrono::steady_clock::time_point start);
  // Riccati backward pass of one Gauss–Newton step at (states_, decision_): fills gains_ and
  // feedforward_, returns the predicted cost change at step length 1 as {linear, quadratic}
  // (NaN when a stage's Hessian is not finite).
  Eigen::Vector2d BackwardPass();
  // Rolls out decision_ + α·feedforward_ with the feedback gains into trial_; returns its cost.
  double ForwardPass(double alpha);
  // ∂²/∂x_k² (Gauss–Newton) of StateTerm(k, weight, ·).
  Matrix8d StateTermHessian(int k, const Weight<8>& weight) const;

  // Points the evaluation at a problem; validates sizes and finiteness.
  void SetProblem(const Vector8d& x0, const std::vector<Vector8d>& reference,
                  const std::vector<Eigen::Vector3d>* other_uav_reference,
                  const Eigen::Vector3d& previous_input);
  // Objective at u (3·N); fills gradient (3·N) when non-null. Allocation-free.
  double Evaluate(const double* u, double* gradient);
  // Cost of state k and its gradient ∂/∂x_k (separation included).
  double StateTerm(int k, const Weight<8>& weight, Vector8d* gradient) const;

  QuadrotorModel model_;
  MpcOptions options_;
  Weight<8> state_weight_, terminal_weight_;
  Weight<3> input_weight_, input_rate_weight_;
  Eigen::Vector3d hover_input_;
  Eigen::VectorXd lower_, upper_;

  // Warm start.
  bool has_previous_solution_ = false;
  std::vector<double> previous_solution_;
  Eigen::Vector3d previous_input_;

  // Problem of the current evaluation (non-owning, valid during Solve/Cost/Gradient).
  Vector8d x0_;
  const std::vector<Vector8d>* reference_ = nullptr;
  const std::vector<Eigen::Vector3d>* other_uav_reference_ = nullptr;
  Eigen::Vector3d problem_previous_input_;

  // Preallocated buffers.
  std::vector<Vector8d> states_;
  std::vector<Vector8d> waypoint_reference_;
  std::vector<double> decision_;
  std::vector<double> best_decision_;
  std::vector<Matrix3x11d> gains_;  // Gauss–Newton feedback on [δx_k; δu_{k−1}]
  std::vector<Eigen::Vector3d> feedforward_;
  std::vector<double> trial_;
  std::vector<Vector8d> nominal_states_;  // the rollout of decision_ during Gauss–Newton
  double best_cost_ = 0.0;
  int evaluations_ = 0;
};

}  // namespace tetherplan
