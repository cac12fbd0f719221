#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/execution/trajectory.h"

namespace tetherplan {
namespace {

using Coeffs = PiecewisePolynomial::SegmentCoefficients;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<Eigen::Vector3d> RandomWaypoints(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<Eigen::Vector3d> w(n);
  for (auto& p : w) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return w;
}

std::vector<double> RandomDurations(std::mt19937& rng, int m, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> d(m);
  for (double& x : d) x = u(rng);
  return d;
}

double FallingFactorial(int i, int r) {
  double f = 1.0;
  for (int m = 0; m < r; ++m) f *= i - m;
  return f;
}

// Row vector e with e·c = d^r/dτ^r of Σ c_i τ^i at τ.
Eigen::Matrix<double, 1, 8> DerivativeRow(double tau, int r) {
  Eigen::Matrix<double, 1, 8> e = Eigen::Matrix<double, 1, 8>::Zero();
  for (int i = r; i < 8; ++i) e(i) = FallingFactorial(i, r) * std::pow(tau, i - r);
  return e;
}

// Hessian of ∫_0^d (d⁴/dτ⁴ Σ c_i τ^i)² dτ in the raw coefficients c.
Eigen::Matrix<double, 8, 8> SnapHessian(double d) {
  Eigen::Matrix<double, 8, 8> q = Eigen::Matrix<double, 8, 8>::Zero();
  for (int i = 4; i < 8; ++i) {
    for (int j = 4; j < 8; ++j) {
      const int p = i + j - 7;
      q(i, j) = FallingFactorial(i, 4) * FallingFactorial(j, 4) * std::pow(d, p) / p;
    }
  }
  return q;
}

double SnapCost(const std::vector<Coeffs>& c, const std::vector<double>& d) {
  double cost = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    cost += (c[k].transpose() * SnapHessian(d[k]) * c[k]).trace();
  }
  return cost;
}

double SnapCost(const PiecewisePolynomial& p) {
  std::vector<Coeffs> c;
  for (int k = 0; k < p.segment_count(); ++k) c.push_back(p.coefficients(k));
  return SnapCost(c, p.durations_s());
}

// The independent oracle: min ∫|snap|² over all 8M raw coefficients subject only to what a
// snap-integrable trajectory must satisfy — positions at the knots, rest at both ends and C³
// at interior knots — solved as one dense KKT system. C⁴..C⁶ must come out on their own.
struct Oracle {
  Eigen::MatrixXd a;  // constraints A x = b (x stacks the segments' raw coefficients)
  Eigen::MatrixX3d b;
  Eigen::MatrixXd q;  // block-diagonal snap Hessian
};

Oracle BuildOracle(const std::vector<Eigen::Vector3d>& w, const std::vector<double>& d) {
  const int m = static_cast<int>(d.size());
  const int n = 8 * m;
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<Eigen::RowVector3d> rhs;
  const auto add = [&](int k, const Eigen::Matrix<double, 1, 8>& e, int k2,
                       const Eigen::Matrix<double, 1, 8>& e2, const Eigen::RowVector3d& r) {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(n);
    row.segment<8>(8 * k) += e;
    if (k2 >= 0) row.segment<8>(8 * k2) -= e2;
    rows.push_back(row);
    rhs.push_back(r);
  };
  const Eigen::RowVector3d zero = Eigen::RowVector3d::Zero();
  for (int k = 0; k < m; ++k) {
    add(k, DerivativeRow(0.0, 0), -1, {}, w[k].transpose());
    add(k, DerivativeRow(d[k], 0), -1, {}, w[k + 1].transpose());
  }
  for (int r = 1; r <= 3; ++r) {
    add(0, DerivativeRow(0.0, r), -1, {}, zero);
    add(m - 1, DerivativeRow(d[m - 1], r), -1, {}, zero);
    for (int k = 0; k + 1 < m; ++k)
      add(k, DerivativeRow(d[k], r), k + 1, DerivativeRow(0.0, r), zero);
  }
  Oracle o;
  o.a.resize(rows.size(), n);
  o.b.resize(rows.size(), 3);
  for (std::size_t i = 0; i < rows.size(); ++i) o.a.row(i) = rows[i], o.b.row(i) = rhs[i];
  o.q = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < m; ++k) o.q.block<8, 8>(8 * k, 8 * k) = SnapHessian(d[k]);
  return o;
}

std::vector<Coeffs> SolveOracle(const Oracle& o) {
  const int n = static_cast<int>(o.q.rows()), c = static_cast<int>(o.a.rows());
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + c, n + c);
  kkt.topLeftCorner(n, n) = 2.0 * o.q;
  kkt.topRightCorner(n, c) = o.a.transpose();
  kkt.bottomLeftCorner(c, n) = o.a;
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(n + c, 3);
  rhs.bottomRows(c) = o.b;
  const Eigen::MatrixX3d x = kkt.fullPivLu().solve(rhs);
  std::vector<Coeffs> out(n / 8);
  for (int k = 0; k < n / 8; ++k) out[k] = x.block<8, 3>(8 * k, 0);
  return out;
}

double MaxAbsCoefficient(const PiecewisePolynomial& p) {
  double m = 0.0;
  for (int k = 0; k < p.segment_count(); ++k)
    m = std::max(m, p.coefficients(k).cwiseAbs().maxCoeff());
  return m;
}

// Checks the defining properties of a minimum-snap spline; tolerances are relative to the
// size of each derivative so they hold for any time scale.
void ExpectMinimumSnapProperties(const PiecewisePolynomial& p,
                                 const std::vector<Eigen::Vector3d>& w, double pos_tol) {
  const int m = p.segment_count();
  for (int k = 0; k < m; ++k) {
    const double d = p.durations_s()[k];
    EXPECT_LE((EvaluateSegment(p.coefficients(k), 0.0, 0) - w[k]).norm(), pos_tol) << "k=" << k;
    EXPECT_LE((EvaluateSegment(p.coefficients(k), d, 0) - w[k + 1]).norm(), pos_tol) << "k=" << k;
    EXPECT_LE((p.Evaluate(p.segment_start_times_s()[k]) - w[k]).norm(), pos_tol) << "k=" << k;
  }
  EXPECT_LE((p.Evaluate(p.duration_s()) - w.back()).norm(), pos_tol);
  for (int r = 1; r <= 3; ++r) {
    const double d0 = p.durations_s().front(), d1 = p.durations_s().back();
    const double scale0 = std::pow(d0, r), scale1 = std::pow(d1, r);
    EXPECT_LE(p.Evaluate(0.0, r).norm() * scale0, pos_tol) << "start derivative " << r;
    EXPECT_LE(p.Evaluate(p.duration_s(), r).norm() * scale1, pos_tol) << "end derivative " << r;
  }
  for (int k = 0; k + 1 < m; ++k) {
    const double h = std::min(p.durations_s()[k], p.durations_s()[k + 1]);
    for (int r = 1; r <= 6; ++r) {
      const Eigen::Vector3d left = EvaluateSegment(p.coefficients(k), p.durations_s()[k], r);
      const Eigen::Vector3d right = EvaluateSegment(p.coefficients(k + 1), 0.0, r);
      // Derivative r times h^r is a length: compare it against the position tolerance.
      EXPECT_LE((left - right).norm() * std::pow(h, r), pos_tol * FallingFactorial(7, r))
          << "knot " << k + 1 << " derivative " << r;
    }
  }
}

TEST(PiecewisePolynomial, EvaluateAndSegmentLookup) {
  std::vector<Coeffs> c(2, Coeffs::Zero());
  c[0](0, 0) = 1.0;  // x = 1 + τ on segment 0
  c[0](1, 0) = 1.0;
  c[1](0, 0) = 3.0;  // x = 3 + 2τ² on segment 1
  c[1](2, 0) = 2.0;
  const PiecewisePolynomial p({2.0, 1.0}, c);
  EXPECT_EQ(p.segment_count(), 2);
  EXPECT_DOUBLE_EQ(p.duration_s(), 3.0);
  EXPECT_EQ(p.segment_start_times_s(), (std::vector<double>{0.0, 2.0}));
  EXPECT_EQ(p.SegmentAt(-1.0), 0);
  EXPECT_EQ(p.SegmentAt(1.999), 0);
  EXPECT_EQ(p.SegmentAt(2.0), 1);  // a knot belongs to the later segment
  EXPECT_EQ(p.SegmentAt(3.0), 1);  // except at the end
  EXPECT_EQ(p.SegmentAt(10.0), 1);
  EXPECT_DOUBLE_EQ(p.Evaluate(0.5).x(), 1.5);
  EXPECT_DOUBLE_EQ(p.Evaluate(2.0, 1).x(), 0.0);  // later segment's velocity at the knot
  EXPECT_DOUBLE_EQ(p.Evaluate(2.5).x(), 3.5);
  EXPECT_DOUBLE_EQ(p.Evaluate(2.5, 1).x(), 2.0);
  EXPECT_DOUBLE_EQ(p.Evaluate(2.5, 2).x(), 4.0);
  EXPECT_DOUBLE_EQ(p.Evaluate(2.5, 3).x(), 0.0);
  EXPECT_DOUBLE_EQ(p.Evaluate(-5.0).x(), 1.0);  // clamped
  EXPECT_DOUBLE_EQ(p.Evaluate(50.0).x(), 5.0);
  EXPECT_THROW(p.Evaluate(1.0, -1), std::invalid_argument);
  EXPECT_THROW(p.Evaluate(1.0, 8), std::invalid_argument);
}

TEST(PiecewisePolynomial, RejectsBadConstruction) {
  EXPECT_THROW(PiecewisePolynomial({}, {}), std::invalid_argument);
  EXPECT_THROW(PiecewisePolynomial({1.0, 1.0}, {Coeffs::Zero()}), std::invalid_argument);
  EXPECT_THROW(PiecewisePolynomial({0.0}, {Coeffs::Zero()}), std::invalid_argument);
  EXPECT_THROW(PiecewisePolynomial({kNaN}, {Coeffs::Zero()}), std::invalid_argument);
  Coeffs bad = Coeffs::Zero();
  bad(3, 1) = kInf;
  EXPECT_THROW(PiecewisePolynomial({1.0}, {bad}), std::invalid_argument);
}

TEST(MinimumSnap, SingleSegmentIsTheRestToRestPolynomial) {
  // With M = 1 the 8 boundary conditions fix the polynomial: x(s) = 35s⁴ − 84s⁵ + 70s⁶ − 20s⁷.
  const double d = 2.0;
  const auto p = MinimumSnap({Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, -2.0, 0.5)}, {d});
  const double s = 0.3;
  const double shape =
      35 * std::pow(s, 4) - 84 * std::pow(s, 5) + 70 * std::pow(s, 6) - 20 * std::pow(s, 7);
  EXPECT_NEAR(p.Evaluate(s * d).x(), shape, 1e-12);
  EXPECT_NEAR(p.Evaluate(s * d).y(), -2.0 * shape, 1e-12);
  EXPECT_NEAR(p.Evaluate(d / 2, 1).x(), 35.0 / 16.0 / d, 1e-12);  // peak speed 35/16 L/T
}

TEST(MinimumSnap, InterpolatesRestsAndIsC6) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 9;
    const auto w = RandomWaypoints(rng, n, 5.0);
    const auto d = RandomDurations(rng, n - 1, 0.3, 4.0);
    const auto p = MinimumSnap(w, d);
    ASSERT_EQ(p.segment_count(), n - 1);
    EXPECT_EQ(p.durations_s(), d);
    ExpectMinimumSnapProperties(p, w, 1e-9);
  }
}

TEST(MinimumSnap, SeventhDerivativeIsNotContinuous) {
  // Sanity check that the solution is a genuine degree-7 spline, not one polynomial.
  std::mt19937 rng(3);
  const auto w = RandomWaypoints(rng, 4, 2.0);
  const auto p = MinimumSnap(w, {1.0, 1.5, 0.8});
  const double jump =
      (EvaluateSegment(p.coefficients(0), 1.0, 7) - EvaluateSegment(p.coefficients(1), 0.0, 7))
          .norm();
  EXPECT_GT(jump, 1e-3);
}

TEST(MinimumSnap, MatchesDenseKktOracle) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 24; ++trial) {
    const int m = 1 + trial % 4;
    const auto w = RandomWaypoints(rng, m + 1, 3.0);
    const auto d = RandomDurations(rng, m, 0.5, 2.5);
    const auto p = MinimumSnap(w, d);
    const auto oracle = SolveOracle(BuildOracle(w, d));
    const double scale = MaxAbsCoefficient(p);
    for (int k = 0; k < m; ++k) {
      EXPECT_LE((p.coefficients(k) - oracle[k]).cwiseAbs().maxCoeff(), 1e-8 * scale)
          << "trial " << trial << " segment " << k;
    }
    const double cost = SnapCost(p), oracle_cost = SnapCost(oracle, d);
    EXPECT_NEAR(cost, oracle_cost, 1e-9 * oracle_cost) << "trial " << trial;
  }
}

TEST(MinimumSnap, CostBelowRandomFeasiblePerturbations) {
  std::mt19937 rng(99);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    const int m = 2 + trial % 3;
    const auto w = RandomWaypoints(rng, m + 1, 3.0);
    const auto d = RandomDurations(rng, m, 0.5, 2.0);
    const auto p = MinimumSnap(w, d);
    const Oracle o = BuildOracle(w, d);
    const Eigen::MatrixXd null_space = o.a.fullPivLu().kernel();
    ASSERT_GT(null_space.cols(), 0);
    std::vector<Coeffs> c;
    for (int k = 0; k < m; ++k) c.push_back(p.coefficients(k));
    const double cost = SnapCost(c, d);
    for (int s = 0; s < 50; ++s) {
      Eigen::MatrixX3d z(null_space.cols(), 3);
      for (int i = 0; i < z.size(); ++i) z.data()[i] = normal(rng);
      const double size = std::pow(10.0, -4 + s % 5);  // from tiny to large perturbations
      const Eigen::MatrixX3d delta = size * null_space * z;
      std::vector<Coeffs> perturbed = c;
      for (int k = 0; k < m; ++k) perturbed[k] += delta.block<8, 3>(8 * k, 0);
      // Still feasible...
      Eigen::MatrixX3d x(8 * m, 3);
      for (int k = 0; k < m; ++k) x.block<8, 3>(8 * k, 0) = perturbed[k];
      ASSERT_LE((o.a * x - o.b).cwiseAbs().maxCoeff(), 1e-8);
      // ...and never cheaper.
      EXPECT_GE(SnapCost(perturbed, d), cost * (1.0 - 1e-12)) << "trial " << trial;
    }
  }
}

TEST(MinimumSnap, WellConditionedFromShortToLongDurations) {
  std::mt19937 rng(5);
  const auto w = RandomWaypoints(rng, 7, 4.0);
  const std::vector<double> base{1.0, 0.7, 1.3, 0.9, 1.1, 1.6};
  const auto reference = MinimumSnap(w, base);
  for (double k : {0.05, 0.3, 10.0, 100.0}) {
    std::vector<double> d = base;
    for (double& x : d) x *= k;
    const auto p = MinimumSnap(w, d);
    ExpectMinimumSnapProperties(p, w, 1e-9);
    // Uniform stretching is the time-scaled solution: p_k(t) = reference(t / k).
    for (double u : {0.1, 0.37, 0.5, 0.81}) {
      const double t = u * reference.duration_s();
      EXPECT_LE((p.Evaluate(t * k) - reference.Evaluate(t)).norm(), 1e-9) << "k=" << k;
      EXPECT_LE((p.Evaluate(t * k, 2) * k * k - reference.Evaluate(t, 2)).norm(), 1e-8);
    }
  }
  // Mixed: a log-uniform time scale in [0.05, 100] and neighbours within a factor of 10 (the
  // accuracy depends on that ratio, not on the scale).
  std::uniform_real_distribution<double> log_base(std::log(0.05), std::log(100.0));
  std::uniform_real_distribution<double> log_ratio(0.0, std::log(10.0));
  for (int trial = 0; trial < 20; ++trial) {
    const double scale = std::exp(log_base(rng));
    std::vector<double> d(6);
    for (double& x : d) x = scale * std::exp(log_ratio(rng));
    ExpectMinimumSnapProperties(MinimumSnap(w, d), w, 1e-9);
  }
}

TEST(MinimumSnap, FiftyWaypoints) {
  std::mt19937 rng(50);
  const auto w = RandomWaypoints(rng, 50, 20.0);
  const auto d = RandomDurations(rng, 49, 0.5, 5.0);
  const auto p = MinimumSnap(w, d);
  EXPECT_EQ(p.segment_count(), 49);
  ExpectMinimumSnapProperties(p, w, 1e-9);
}

TEST(MinimumSnap, CoincidentWaypointsAreFine) {
  const Eigen::Vector3d a(1.0, 2.0, 3.0), b(2.0, 2.0, 3.0);
  const auto p = MinimumSnap({a, a, b, b}, {0.5, 2.0, 0.5});
  ExpectMinimumSnapProperties(p, {a, a, b, b}, 1e-9);
  const auto still = MinimumSnap({a, a, a}, {1.0, 1.0});
  EXPECT_LE((still.Evaluate(0.7) - a).norm(), 1e-12);
  EXPECT_LE(still.Evaluate(1.3, 1).norm(), 1e-12);
}

TEST(MinimumSnap, RejectsBadInput) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0);
  const auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message([&] { MinimumSnap({a}, {}); }).find("at least 2 waypoints"), std::string::npos);
  EXPECT_NE(message([&] { MinimumSnap({a, b}, {1.0, 1.0}); }).find("durations"), std::string::npos);
  EXPECT_NE(message([&] { MinimumSnap({a, b}, {}); }).find("durations"), std::string::npos);
  for (double bad : {0.0, -1.0, kNaN, kInf}) {
    EXPECT_NE(message([&] {
                MinimumSnap({a, b, a}, {1.0, bad});
              }).find("segment 1"),
              std::string::npos);
  }
  EXPECT_NE(message([&] {
              MinimumSnap({a, Eigen::Vector3d(0, kNaN, 0)}, {1.0});
            }).find("waypoint 1"),
            std::string::npos);
}

// Every duration and coordinate inside the bounds gives a trajectory (no "factorisation
// failed"), whatever the neighbour ratio; outside them, invalid_argument names the value.
TEST(MinimumSnap, BoundsAreTheWholeStory) {
  const Eigen::Vector3d a(-kMaxWaypointCoordinate_m, 0, kMaxWaypointCoordinate_m);
  const Eigen::Vector3d b(kMaxWaypointCoordinate_m, -kMaxWaypointCoordinate_m, 0);
  const double lo = kMinSnapSegmentDuration_s, hi = kMaxSnapSegmentDuration_s;
  for (const std::vector<double>& d :
       std::vector<std::vector<double>>{{lo, lo}, {hi, hi}, {lo, 10 * lo}, {hi / 10, hi}}) {
    const PiecewisePolynomial p = MinimumSnap({a, b, a}, d);
    EXPECT_LE((p.Evaluate(0) - a).norm(), 1e-6 * kMaxWaypointCoordinate_m);
    EXPECT_LE((p.Evaluate(d[0]) - b).norm(), 1e-6 * kMaxWaypointCoordinate_m);
    EXPECT_LE((p.Evaluate(p.duration_s()) - a).norm(), 1e-6 * kMaxWaypointCoordinate_m);
  }
  // Within the bounds but far too unequal: an error, not a trajectory that misses its waypoints
  // (by 3.7e13 m at 1e8:1 before the check).
  const auto message = [](const std::vector<Eigen::Vector3d>& w, const std::vector<double>& d) {
    try {
      MinimumSnap(w, d);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  for (const std::vector<double>& d :
       std::vector<std::vector<double>>{{lo, hi}, {hi, lo}, {1.0, hi}}) {
    EXPECT_NE(message({a, b, a}, d).find("too unequal"), std::string::npos) << d[0] << ", " << d[1];
  }
  for (double bad : {1e300, 1e-300, 0.99 * lo, 1.01 * hi}) {
    EXPECT_NE(message({a, b, a}, {1.0, bad}).find("segment 1 must be in [0.001, 1e+05]"),
              std::string::npos)
        << bad;
  }
  const Eigen::Vector3d far(0, 1.0001 * kMaxWaypointCoordinate_m, 0);
  EXPECT_NE(message({a, far}, {1.0}).find("waypoint 1 y must be in [-10000, 10000]"),
            std::string::npos);
}

TEST(AllocateDurations, TrapezoidOfLongestSegment) {
  const TrajectoryLimits limits{2.0, 1.0};  // v²/a = 4 m
  const std::vector<Eigen::Vector3d> uav1{{0, 0, 0}, {1, 0, 0}, {1, 10, 0}, {1, 10, 0}};
  const std::vector<Eigen::Vector3d> uav2{{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  const auto d = AllocateDurations({uav1, uav2}, limits);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_DOUBLE_EQ(d[0], 2.0 * std::sqrt(1.0 / 1.0));  // triangular: 1 m < 4 m
  EXPECT_DOUBLE_EQ(d[1], 10.0 / 2.0 + 2.0 / 1.0);      // trapezoid
  EXPECT_DOUBLE_EQ(d[2], kMinSegmentDuration_s);       // coincident for everyone
  // The longer of the two UAVs' segments decides.
  const auto swapped = AllocateDurations({uav2, uav1}, limits);
  EXPECT_EQ(swapped, d);
}

TEST(AllocateDurations, RejectsBadInput) {
  const std::vector<Eigen::Vector3d> ok{{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(AllocateDurations({}, {}), std::invalid_argument);
  EXPECT_THROW(AllocateDurations({{Eigen::Vector3d::Zero()}}, {}), std::invalid_argument);
  EXPECT_THROW(AllocateDurations({ok, {ok[0], ok[1], ok[0]}}, {}), std::invalid_argument);
  EXPECT_THROW(AllocateDurations({ok, {ok[0], Eigen::Vector3d(kInf, 0, 0)}}, {}),
               std::invalid_argument);
  for (const TrajectoryLimits bad :
       {TrajectoryLimits{0.0, 1.0}, TrajectoryLimits{-1.0, 1.0}, TrajectoryLimits{1.0, kNaN},
        TrajectoryLimits{kInf, 1.0}, TrajectoryLimits{1e-300, 1.0}, TrajectoryLimits{1e300, 1.0},
        TrajectoryLimits{1.0, 1e-300}, TrajectoryLimits{1.0, 1e300}}) {
    EXPECT_THROW(AllocateDurations({ok}, bad), std::invalid_argument);
    EXPECT_THROW(PlanSynchronized({ok}, bad), std::invalid_argument);
  }
}

// Peak speed and acceleration of p over dense uniform samples.
std::pair<double, double> DensePeaks(const PiecewisePolynomial& p, int samples_per_segment) {
  double v = 0.0, a = 0.0;
  for (int k = 0; k < p.segment_count(); ++k) {
    for (int i = 0; i <= samples_per_segment; ++i) {
      const double tau = p.durations_s()[k] * i / samples_per_segment;
      v = std::max(v, EvaluateSegment(p.coefficients(k), tau, 1).norm());
      a = std::max(a, EvaluateSegment(p.coefficients(k), tau, 2).norm());
    }
  }
  return {v, a};
}

TEST(PlanSynchronized, RespectsLimitsWithSharedDurations) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 8; ++trial) {
    const int n = 3 + trial * 3;
    const auto w1 = RandomWaypoints(rng, n, 6.0);
    std::vector<Eigen::Vector3d> w2 = w1;  // a rope length away, plus some independent motion
    std::normal_distribution<double> jitter(0.0, 0.5);
    for (auto& p : w2) p += Eigen::Vector3d(1.5 + jitter(rng), jitter(rng), jitter(rng));
    const TrajectoryLimits limits{0.5 + 0.3 * trial, 0.4 + 0.5 * trial};
    const auto plan = PlanSynchronized({w1, w2}, limits);
    ASSERT_EQ(plan.uav.size(), 2u);
    EXPECT_GE(plan.scale_applied, 1.0);
    const auto allocated = AllocateDurations({w1, w2}, limits);
    double worst = 0.0;  // the largest fraction of a limit used
    for (std::size_t j = 0; j < 2; ++j) {
      EXPECT_EQ(plan.uav[j].durations_s(), plan.durations_s);
      for (std::size_t k = 0; k < allocated.size(); ++k) {
        EXPECT_NEAR(plan.durations_s[k], allocated[k] * plan.scale_applied, 1e-9 * allocated[k]);
      }
      ExpectMinimumSnapProperties(plan.uav[j], j == 0 ? w1 : w2, 1e-9);
      const auto [v, a] = DensePeaks(plan.uav[j], 1000);
      EXPECT_LE(v, limits.v_max_mps) << "trial " << trial << " uav " << j;
      EXPECT_LE(a, limits.a_max_mps2) << "trial " << trial << " uav " << j;
      worst = std::max({worst, v / limits.v_max_mps, std::sqrt(a / limits.a_max_mps2)});
    }
    // Stretching stops as soon as a limit is met, so when it stretched one limit is active.
    if (plan.scale_applied > 1.0) {
      EXPECT_GT(worst, 0.999) << "trial " << trial;
    }
  }
}

TEST(PlanSynchronized, StationaryUavsNeedNoScaling) {
  const Eigen::Vector3d a(1, 1, 1), b(2, 1, 1);
  const auto plan = PlanSynchronized({{a, a, a}, {b, b, b}}, {});
  EXPECT_EQ(plan.scale_applied, 1.0);
  EXPECT_EQ(plan.durations_s, (std::vector<double>{kMinSegmentDuration_s, kMinSegmentDuration_s}));
  EXPECT_LE((plan.uav[1].Evaluate(0.13) - b).norm(), 1e-12);
}

TEST(WriteTrajectoryCsv, HeaderRowsAndValues) {
  const auto p1 = MinimumSnap({{0, 0, 0}, {1, 2, 3}, {2, 0, 1}}, {0.5, 0.55});
  const auto p2 = MinimumSnap({{1, 0, 0}, {1, 1, 1}}, {0.8});
  std::ostringstream out;
  WriteTrajectoryCsv({p1, p2}, 10.0, out);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,x1,y1,z1,vx1,vy1,vz1,ax1,ay1,az1,x2,y2,z2,vx2,vy2,vz2,ax2,ay2,az2");
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
    ASSERT_EQ(row.size(), 19u);
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 12u);  // 0, 0.1, ..., 1.0 and the end 1.05
  EXPECT_DOUBLE_EQ(rows.front()[0], 0.0);
  EXPECT_NEAR(rows[10][0], 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(rows.back()[0], 1.05);
  for (const auto& row : rows) {
    for (int r = 0; r <= 2; ++r) {
      const Eigen::Vector3d e1 = p1.Evaluate(row[0], r), e2 = p2.Evaluate(row[0], r);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(row[1 + 3 * r + i], e1[i], 1e-9 * (1.0 + std::abs(e1[i])));
        EXPECT_NEAR(row[10 + 3 * r + i], e2[i], 1e-9 * (1.0 + std::abs(e2[i])));
      }
    }
  }
  // An end time on the grid is written once.
  std::ostringstream exact;
  WriteTrajectoryCsv({p2}, 10.0, exact);
  const std::string s = exact.str();
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 1 + 9);
  EXPECT_THROW(WriteTrajectoryCsv({}, 10.0, out), std::invalid_argument);
  EXPECT_THROW(WriteTrajectoryCsv({p1}, 0.0, out), std::invalid_argument);
  EXPECT_THROW(WriteTrajectoryCsv({p1}, kNaN, out), std::invalid_argument);
}

}  // namespace
}  // namespace tetherplan
