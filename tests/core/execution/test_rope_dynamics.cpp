#include "core/execution/rope_dynamics.h"

#include "core/geometry/catenary.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

namespace tetherplan {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;
constexpr double kRho = 0.003;  // kg/m, the scenario default
constexpr double kLength = 1.2;
constexpr double kDt = 0.002;  // the simulator's physics step

const Eigen::Vector3d kLevel1(0.35, 0, 1.5), kLevel2(-0.35, 0, 1.5);
const Eigen::Vector3d kSlant1(0.4, 0.1, 1.7), kSlant2(-0.3, -0.1, 1.4);

RopeOptions Options(int nodes, double linear_drag, double quadratic_drag) {
  RopeOptions o;
  o.nodes = nodes;
  o.linear_drag_n_s_per_m2 = linear_drag;
  o.quadratic_drag_n_s2_per_m3 = quadratic_drag;
  return o;
}

void Run(RopeDynamics* rope, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
         double duration_s) {
  const int steps = static_cast<int>(std::lround(duration_s / kDt));
  for (int i = 0; i < steps; ++i) rope->Step(p1, p2, kDt);
}

// A rope settled by strong linear drag between fixed mounts.
RopeDynamics Settled(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, int nodes) {
  RopeDynamics rope(p1, p2, kLength, kRho, kG, Options(nodes, 0.05, 0.0));
  Run(&rope, p1, p2, 20.0);
  return rope;
}

// Largest distance of a node from the catenary's point at the same arc length, over L.
double CatenaryError(const RopeDynamics& rope) {
  const Catenary c =
      Catenary::SolveOrThrow(rope.nodes_world().front(), rope.nodes_world().back(), kLength);
  double worst = 0;
  for (int i = 0; i < rope.node_count(); ++i) {
    worst = std::max(worst,
                     (rope.nodes_world()[i] - c.PointAtArcLength(i * rope.link_length_m())).norm());
  }
  return worst / kLength;
}

double Energy(const RopeDynamics& rope) { return rope.KineticEnergyJ() + rope.PotentialEnergyJ(); }

TEST(RopeDynamics, RestConvergesToTheCatenaryAtSecondOrder) {
  for (const auto& [p1, p2] : {std::pair{kLevel1, kLevel2}, std::pair{kSlant1, kSlant2}}) {
    std::vector<double> errors;
    for (int nodes : {10, 20, 40}) {
      const RopeDynamics rope = Settled(p1, p2, nodes);
      errors.push_back(CatenaryError(rope));
      EXPECT_LT(rope.MaxStrain(), 1e-6);
      EXPECT_LT(rope.KineticEnergyJ(), 1e-12);
      std::cout << "[ catenary ] N = " << nodes << ": max error " << 100 * errors.back()
                << " % of L\n";
    }
    EXPECT_LT(errors[1], 0.005);  // default N: within 0.5 % of L
    // Second order in the link length: halving it divides the error by ~4.
    for (size_t i = 0; i + 1 < errors.size(); ++i) {
      const double rate = std::log2(errors[i] / errors[i + 1]);
      std::cout << "[ catenary ] observed order " << rate << "\n";
      EXPECT_GT(rate, 1.8);
      EXPECT_LT(rate, 2.2);
    }
  }
}

TEST(RopeDynamics, StaticMountTensionIsTheCatenarys) {
  for (const auto& [p1, p2] : {std::pair{kLevel1, kLevel2}, std::pair{kSlant1, kSlant2}}) {
    const RopeDynamics rope = Settled(p1, p2, 40);
    const Catenary c = Catenary::SolveOrThrow(p1, p2, kLength);
    const double h_analytic = kRho * kG * c.a();
    for (int e = 0; e < 2; ++e) {
      const Eigen::Vector3d f = rope.mount_force_n(e);
      const double horizontal = std::hypot(f.x(), f.y());
      std::cout << "[ tension  ] mount " << e << ": horizontal " << horizontal << " N vs rho g a "
                << h_analytic << " N\n";
      EXPECT_NEAR(horizontal, h_analytic, 0.002 * h_analytic);
    }
    // The mounts carry the whole weight, and the horizontal pulls balance.
    const Eigen::Vector3d total = rope.mount_force_n(0) + rope.mount_force_n(1);
    EXPECT_NEAR(total.z(), -kRho * kLength * kG, 1e-9);
    EXPECT_NEAR(std::hypot(total.x(), total.y()), 0, 1e-9);
  }
}

// Starts a rope at rest on the catenary with a sideways velocity profile of peak v_peak.
RopeDynamics Swinging(int nodes, double linear_drag, double quadratic_drag, double v_peak) {
  RopeOptions o = Options(nodes, linear_drag, quadratic_drag);
  o.compliance_m_per_n = 0;
  RopeDynamics rope(kLevel1, kLevel2, kLength, kRho, kG, o);
  std::vector<Eigen::Vector3d> v(nodes, Eigen::Vector3d::Zero());
  for (int i = 1; i + 1 < nodes; ++i) v[i].y() = v_peak * std::sin(kPi * i / (nodes - 1));
  rope.SetState(rope.nodes_world(), v);
  return rope;
}

TEST(RopeDynamics, EnergyIsConservedWithoutDragAndNeverGrowsWithIt) {
  RopeDynamics free_rope = Swinging(20, 0, 0, 0.5);
  const double e0 = Energy(free_rope);
  const double swing = free_rope.KineticEnergyJ();
  double drift = 0;
  for (int i = 0; i < 5000; ++i) {  // 10 s
    free_rope.Step(kLevel1, kLevel2, kDt);
    drift = std::max(drift, std::abs(Energy(free_rope) - e0));
  }
  std::cout << "[ energy   ] largest |E - E0| over 10 s: " << drift / swing
            << " of the swing energy\n";
  // Symplectic (SHAKE): measured 2e-5 of the swing energy at the default 2 substeps.
  EXPECT_LT(drift, 1e-3 * swing);

  RopeDynamics damped = Swinging(20, RopeOptions{}.linear_drag_n_s_per_m2,
                                 RopeOptions{}.quadratic_drag_n_s2_per_m3, 0.5);
  double previous = Energy(damped);
  double worst_rise = -1;
  for (int i = 0; i < 5000; ++i) {
    damped.Step(kLevel1, kLevel2, kDt);
    const double e = Energy(damped);
    worst_rise = std::max(worst_rise, e - previous);
    previous = e;
  }
  std::cout << "[ energy   ] with drag: largest step rise " << worst_rise / swing << ", end "
            << (previous - e0) / swing << " of the swing energy\n";
  EXPECT_LE(worst_rise, 0.0);
  EXPECT_LT(previous, e0 - 0.5 * swing);
}

TEST(RopeDynamics, SwingPeriodIsTheLinearisedChainsLowestMode) {
  constexpr int kNodes = 20;
  const Catenary c = Catenary::SolveOrThrow(kLevel1, kLevel2, kLength);
  const double link = kLength / (kNodes - 1);
  // Out of the plane, small displacements y of the interior nodes obey m·ÿ = −K·y with the
  // static link tensions T_k = ρ·g·a·sqrt(1 + slope²) at the link midpoints (the catenary's).
  const int m = kNodes - 2;
  Eigen::MatrixXd k_matrix = Eigen::MatrixXd::Zero(m, m);
  for (int k = 0; k < kNodes - 1; ++k) {
    const Eigen::Vector3d mid =
        0.5 * (c.PointAtArcLength(k * link) + c.PointAtArcLength((k + 1) * link));
    const double u = (mid - kLevel1).dot(c.horizontal_direction());
    const double tension = kRho * kG * c.a() * std::sqrt(1 + std::pow(c.SlopeAt(u), 2));
    const double s = tension / link;
    const int i = k - 1, j = k;  // the link joins interior nodes i and j (when they exist)
    if (i >= 0) k_matrix(i, i) += s;
    if (j < m) k_matrix(j, j) += s;
    if (i >= 0 && j < m) k_matrix(i, j) = k_matrix(j, i) = -s;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(k_matrix / (kRho * link));
  const double omega = std::sqrt(eig.eigenvalues()[0]);
  const double period = 2 * kPi / omega;
  // The simulated swing: the lowest mode's shape, a small amplitude, no drag.
  RopeOptions o = Options(kNodes, 0, 0);
  RopeDynamics rope(kLevel1, kLevel2, kLength, kRho, kG, o);
  std::vector<Eigen::Vector3d> v(kNodes, Eigen::Vector3d::Zero());
  const Eigen::VectorXd shape = eig.eigenvectors().col(0);
  for (int i = 0; i < m; ++i) v[i + 1].y() = 0.01 * shape[i] / shape.cwiseAbs().maxCoeff();
  rope.SetState(rope.nodes_world(), v);
  std::vector<double> crossings;  // upward zero crossings of the middle node's y
  double y_prev = 0;
  for (int n = 1; n <= 5000 && crossings.size() < 6; ++n) {
    rope.Step(kLevel1, kLevel2, kDt);
    const double y = rope.nodes_world()[kNodes / 2].y();
    if (y_prev < 0 && y >= 0) crossings.push_back((n - 1 + y_prev / (y_prev - y)) * kDt);
    y_prev = y;
  }
  ASSERT_GE(crossings.size(), 3u);
  const double simulated = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  std::cout << "[ period   ] simulated " << simulated << " s, lowest eigenmode " << period
            << " s\n";
  EXPECT_NEAR(simulated, period, 0.01 * period);
}

TEST(RopeDynamics, RejectsBadOptionsAndTautMounts) {
  RopeOptions o;
  o.nodes = 2;
  EXPECT_THROW(RopeDynamics(kLevel1, kLevel2, kLength, kRho, kG, o), std::invalid_argument);
  EXPECT_THROW(RopeDynamics(kLevel1, kLevel2, 0.5, kRho, kG), std::invalid_argument);
  EXPECT_THROW(RopeDynamics(kLevel1, kLevel2, kLength, 0, kG), std::invalid_argument);
}

}  // namespace
}  // namespace tetherplan
