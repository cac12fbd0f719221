#pragma once
// The oracle of the MPC's convergence, shared by tests/core/execution/test_mpc.cpp and
// bench/bench_mpc.cpp: a tightly converged solve of the same problem by another method.

#include "core/execution/mpc.h"

#include <Eigen/Core>
#include <nlopt.hpp>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace tetherplan {

/// The first input of a tightly converged solve of the problem (x0, reference, u_{−1}): NLopt
/// L-BFGS directly on Mpc::Cost / Mpc::Gradient from `start` (one input per step), to a
/// relative cost change of 1e-15 (20000-evaluation cap). Independent of Mpc::Solve's algorithm
/// and stopping rule.
inline Eigen::Vector3d TightFirstInput(Mpc* mpc, const Vector8d& x0,
                                       const std::vector<Vector8d>& reference,
                                       const Eigen::Vector3d& previous_input,
                                       const std::vector<Eigen::Vector3d>& start) {
  const int size = static_cast<int>(3 * start.size());
  struct Problem {
    Mpc* mpc;
    const Vector8d& x0;
    const std::vector<Vector8d>& reference;
    const Eigen::Vector3d& previous_input;
  } problem{mpc, x0, reference, previous_input};
  nlopt::opt optimizer(nlopt::LD_LBFGS, static_cast<unsigned>(size));
  const Eigen::VectorXd &lower = mpc->lower_bounds(), &upper = mpc->upper_bounds();
  optimizer.set_lower_bounds(std::vector<double>(lower.data(), lower.data() + size));
  optimizer.set_upper_bounds(std::vector<double>(upper.data(), upper.data() + size));
  optimizer.set_min_objective(
      [](unsigned n, const double* u, double* gradient, void* data) {
        const auto* p = static_cast<const Problem*>(data);
        const Eigen::Map<const Eigen::VectorXd> inputs(u, n);
        if (gradient != nullptr) {
          Eigen::Map<Eigen::VectorXd>(gradient, n) =
              p->mpc->Gradient(p->x0, p->reference, nullptr, p->previous_input, inputs);
        }
        return p->mpc->Cost(p->x0, p->reference, nullptr, p->previous_input, inputs);
      },
      &problem);
  optimizer.set_ftol_rel(1e-15);
  optimizer.set_maxeval(20000);
  optimizer.set_vector_storage(20);
  std::vector<double> u(size);
  for (int i = 0; i < size; ++i) u[i] = std::clamp(start[i / 3][i % 3], lower[i], upper[i]);
  double cost = 0.0;
  try {
    optimizer.optimize(u, cost);
  } catch (const std::runtime_error&) {
    // roundoff-limited or failed to progress from an optimum: u holds the best point found
  }
  return Eigen::Vector3d(u[0], u[1], u[2]);
}

/// The worst component of |u0 − tight_u0| as a fraction of its bound range (T: thrust_max −
/// thrust_min; φ_ref, θ_ref: twice the tilt limit).
inline double InputError(const Mpc& mpc, const Eigen::Vector3d& u0,
                         const Eigen::Vector3d& tight_u0) {
  const Eigen::Array3d range =
      mpc.upper_bounds().head<3>().array() - mpc.lower_bounds().head<3>().array();
  return ((u0 - tight_u0).array().abs() / range).maxCoeff();
}

}  // namespace tetherplan
