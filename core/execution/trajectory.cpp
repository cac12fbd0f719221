#include "core/execution/trajectory.h"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace tetherplan {
namespace {

constexpr int kCoeffs = PiecewisePolynomial::kDegree + 1;

// i! / (i − r)!, the factor d^r/dτ^r brings down from τ^i.
double FallingFactorial(int i, int r) {
  double f = 1.0;
  for (int m = 0; m < r; ++m) f *= i - m;
  return f;
}

double Binomial(int n, int k) {
  double b = 1.0;
  for (int m = 1; m <= k; ++m) b = b * (n - k + m) / m;
  return b;
}

std::string SegmentName(std::size_t k) { return "segment " + std::to_string(k); }

// A trajectory waypoint `what` ("MinimumSnap: waypoint 3"): finite and within the coordinate
// bound.
void CheckWaypoint(const Eigen::Vector3d& p, const std::string& what) {
  if (!p.allFinite()) throw std::invalid_argument(what + " is not finite");
  const Validation v(what + " ");
  constexpr const char* kAxes[] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    v.InRange(p[axis], -kMaxWaypointCoordinate_m, kMaxWaypointCoordinate_m, kAxes[axis]);
  }
}

void CheckWaypointSets(const std::vector<std::vector<Eigen::Vector3d>>& sets) {
  if (sets.empty()) throw std::invalid_argument("waypoint_sets is empty");
  const std::size_t n = sets.front().size();
  if (n < 2) throw std::invalid_argument("waypoint_sets: need at least 2 waypoints per UAV");
  for (std::size_t j = 0; j < sets.size(); ++j) {
    if (sets[j].size() != n) {
      throw std::invalid_argument("waypoint_sets: UAV " + std::to_string(j) + " has " +
                                  std::to_string(sets[j].size()) + " waypoints, UAV 0 has " +
                                  std::to_string(n));
    }
    for (std::size_t i = 0; i < n; ++i) {
      CheckWaypoint(sets[j][i], "waypoint " + std::to_string(i) + " of UAV " + std::to_string(j));
    }
  }
}

// Largest |d^r p/dt^r| on segment k: the maximum of dense samples, each discrete local maximum
// refined by golden-section search between its neighbours (the norm² is smooth, so the true
// peak is not missed by more than the refinement tolerance).
double PeakNorm(const PiecewisePolynomial& p, int k, int derivative, int samples) {
  const auto& c = p.coefficients(k);
  const double d = p.durations_s()[k];
  const auto norm2 = [&](double tau) { return EvaluateSegment(c, tau, derivative).squaredNorm(); };
  std::vector<double> v(samples + 1);
  for (int i = 0; i <= samples; ++i) v[i] = norm2(d * i / samples);
  double best = *std::max_element(v.begin(), v.end());
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 1; i < samples; ++i) {
    if (v[i] < v[i - 1] || v[i] < v[i + 1]) continue;
    double a = d * (i - 1) / samples, b = d * (i + 1) / samples;
    double x1 = b - golden * (b - a), x2 = a + golden * (b - a);
    double f1 = norm2(x1), f2 = norm2(x2);
    for (int it = 0; it < 60 && b - a > 1e-13 * d; ++it) {
      if (f1 > f2) {
        b = x2, x2 = x1, f2 = f1;
        x1 = b - golden * (b - a), f1 = norm2(x1);
      } else {
        a = x1, x1 = x2, f1 = f2;
        x2 = a + golden * (b - a), f2 = norm2(x2);
      }
    }
    best = std::max({best, f1, f2});
  }
  return std::sqrt(best);
}

// Very unequal neighbouring durations (within the duration bounds) leave the normalised
// system so ill-conditioned that the solve returns a trajectory missing its own waypoints (by
// kilometres at 1e5:1) without any error: checked here, so that no wrong answer leaves.
void RequireInterpolates(const std::vector<Eigen::Vector3d>& waypoints,
                         const std::vector<double>& durations_s,
                         const std::vector<PiecewisePolynomial::SegmentCoefficients>& c) {
  double scale = 1.0;
  for (const Eigen::Vector3d& w : waypoints) scale = std::max(scale, w.cwiseAbs().maxCoeff());
  const double tolerance = 1e-6 * scale;
  for (std::size_t k = 0; k < durations_s.size(); ++k) {
    const double error =
        std::max((EvaluateSegment(c[k], 0.0, 0) - waypoints[k]).norm(),
                 (EvaluateSegment(c[k], durations_s[k], 0) - waypoints[k + 1]).norm());
    if (!(error <= tolerance)) {
      throw std::invalid_argument(
          "MinimumSnap: " + SegmentName(k) + " misses its waypoints by " + FormatValue(error) +
          " m: neighbouring durations too unequal for an accurate solve (durations " +
          (k > 0 ? FormatValue(durations_s[k - 1]) + ", " : "") + FormatValue(durations_s[k]) +
          (k + 1 < durations_s.size() ? ", " + FormatValue(durations_s[k + 1]) : "") + " s)");
    }
  }
}

}  // namespace

PiecewisePolynomial::PiecewisePolynomial(std::vector<double> durations_s,
                                         std::vector<SegmentCoefficients> coefficients)
    : durations_s_(std::move(durations_s)), coefficients_(std::move(coefficients)) {
  if (durations_s_.empty()) throw std::invalid_argument("PiecewisePolynomial: no segments");
  if (durations_s_.size() != coefficients_.size()) {
    throw std::invalid_argument("PiecewisePolynomial: " + std::to_string(durations_s_.size()) +
                                " durations but " + std::to_string(coefficients_.size()) +
                                " coefficient blocks");
  }
  start_times_s_.reserve(durations_s_.size());
  double t = 0.0;
  for (std::size_t k = 0; k < durations_s_.size(); ++k) {
    if (!(std::isfinite(durations_s_[k]) && durations_s_[k] > 0.0)) {
      throw std::invalid_argument("PiecewisePolynomial: duration of " + SegmentName(k) +
                                  " must be finite and > 0, got " +
                                  std::to_string(durations_s_[k]));
    }
    if (!coefficients_[k].allFinite()) {
      throw std::invalid_argument("PiecewisePolynomial: coefficients of " + SegmentName(k) +
                                  " are not finite");
    }
    start_times_s_.push_back(t);
    t += durations_s_[k];
  }
  duration_s_ = t;
}

Eigen::Vector3d EvaluateSegment(const PiecewisePolynomial::SegmentCoefficients& c, double tau_s,
                                int derivative) {
  Eigen::Vector3d r = FallingFactorial(kCoeffs - 1, derivative) * c.row(kCoeffs - 1).transpose();
  for (int i = kCoeffs - 2; i >= derivative; --i) {
    r = r * tau_s + FallingFactorial(i, derivative) * c.row(i).transpose();
  }
  return r;
}

int PiecewisePolynomial::SegmentAt(double t_s) const {
  const auto it = std::upper_bound(start_times_s_.begin(), start_times_s_.end(), t_s);
  const int k = static_cast<int>(it - start_times_s_.begin()) - 1;
  return std::clamp(k, 0, segment_count() - 1);
}

Eigen::Vector3d PiecewisePolynomial::Evaluate(double t_s, int derivative) const {
  if (derivative < 0 || derivative > kDegree) {
    throw std::invalid_argument("PiecewisePolynomial::Evaluate: derivative must be in 0..7, got " +
                                std::to_string(derivative));
  }
  const double t = std::clamp(t_s, 0.0, duration_s_);
  const int k = SegmentAt(t);
  // Clamp τ too: rounding in the start times must not extrapolate past the segment.
  const double tau = std::clamp(t - start_times_s_[k], 0.0, durations_s_[k]);
  return EvaluateSegment(coefficients_[k], tau, derivative);
}

PiecewisePolynomial MinimumSnap(const std::vector<Eigen::Vector3d>& waypoints,
                                const std::vector<double>& durations_s) {
  if (waypoints.size() < 2) {
    throw std::invalid_argument("MinimumSnap: need at least 2 waypoints, got " +
                                std::to_string(waypoints.size()));
  }
  if (durations_s.size() != waypoints.size() - 1) {
    throw std::invalid_argument("MinimumSnap: " + std::to_string(waypoints.size()) +
                                " waypoints need " + std::to_string(waypoints.size() - 1) +
                                " durations, got " + std::to_string(durations_s.size()));
  }
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    CheckWaypoint(waypoints[i], "MinimumSnap: waypoint " + std::to_string(i));
  }
  const Validation v("MinimumSnap: duration of ");
  for (std::size_t k = 0; k < durations_s.size(); ++k) {
    v.InRange(durations_s[k], kMinSnapSegmentDuration_s, kMaxSnapSegmentDuration_s, SegmentName(k));
  }

  // Unknowns: per segment k the coefficients c_{k,i} of s^i with s = τ/d_k ∈ [0, 1], so every
  // segment looks the same to the solver whatever its duration. The j-th derivative in real
  // time is d_k^{-j} Σ i!/(i−j)! c_{k,i} s^{i−j}; continuity rows are multiplied by h^j / j!
  // with h = min(d_k, d_{k+1}), which keeps every entry at most a binomial coefficient.
  const int m = static_cast<int>(durations_s.size());
  const int n = kCoeffs * m;
  const auto col = [](int k, int i) { return kCoeffs * k + i; };
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(m) * 80);
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(n, 3);
  int row = 0;

  // Start: position, and rest (c_{0,j} = 0 for j = 1..3).
  entries.emplace_back(row, col(0, 0), 1.0);
  rhs.row(row++) = waypoints.front().transpose();
  for (int j = 1; j <= 3; ++j) entries.emplace_back(row++, col(0, j), 1.0);

  for (int k = 0; k + 1 < m; ++k) {
    const Eigen::RowVector3d w = waypoints[k + 1].transpose();
    for (int i = 0; i < kCoeffs; ++i) entries.emplace_back(row, col(k, i), 1.0);
    rhs.row(row++) = w;
    entries.emplace_back(row, col(k + 1, 0), 1.0);
    rhs.row(row++) = w;
    const double h = std::min(durations_s[k], durations_s[k + 1]);
    const double rk = h / durations_s[k], rk1 = h / durations_s[k + 1];
    for (int j = 1; j <= 6; ++j) {
      const double sk = std::pow(rk, j);
      for (int i = j; i < kCoeffs; ++i) entries.emplace_back(row, col(k, i), sk * Binomial(i, j));
      entries.emplace_back(row, col(k + 1, j), -std::pow(rk1, j));
      ++row;
    }
  }

  // End: position, and rest (Σ_i C(i, j) c_{M−1,i} = 0 for j = 1..3).
  for (int i = 0; i < kCoeffs; ++i) entries.emplace_back(row, col(m - 1, i), 1.0);
  rhs.row(row++) = waypoints.back().transpose();
  for (int j = 1; j <= 3; ++j) {
    for (int i = j; i < kCoeffs; ++i) entries.emplace_back(row, col(m - 1, i), Binomial(i, j));
    ++row;
  }

  Eigen::SparseMatrix<double> a(n, n);
  a.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(a);
  if (lu.info() != Eigen::Success) {
    throw std::runtime_error("MinimumSnap: factorisation failed: " + lu.lastErrorMessage());
  }
  const Eigen::MatrixX3d c = lu.solve(rhs);  // one factorisation, all three axes

  std::vector<PiecewisePolynomial::SegmentCoefficients> coefficients(m);
  for (int k = 0; k < m; ++k) {
    double scale = 1.0;  // d_k^{-i}: back from normalised s to local time τ
    for (int i = 0; i < kCoeffs; ++i) {
      coefficients[k].row(i) = c.row(col(k, i)) * scale;
      scale /= durations_s[k];
    }
  }
  RequireInterpolates(waypoints, durations_s, coefficients);
  return PiecewisePolynomial(durations_s, std::move(coefficients));
}

void ValidateTrajectoryLimits(const TrajectoryLimits& limits, const Validation& v) {
  v.InRange(limits.v_max_mps, TrajectoryLimits::kMinSpeed_mps, TrajectoryLimits::kMaxSpeed_mps,
            "v_max_mps");
  v.InRange(limits.a_max_mps2, TrajectoryLimits::kMinAcceleration_mps2,
            TrajectoryLimits::kMaxAcceleration_mps2, "a_max_mps2");
}

std::vector<double> AllocateDurations(
    const std::vector<std::vector<Eigen::Vector3d>>& waypoint_sets,
    const TrajectoryLimits& limits) {
  ValidateTrajectoryLimits(limits);
  CheckWaypointSets(waypoint_sets);
  const double v = limits.v_max_mps, a = limits.a_max_mps2;
  const std::size_t segments = waypoint_sets.front().size() - 1;
  std::vector<double> durations(segments);
  for (std::size_t k = 0; k < segments; ++k) {
    double length = 0.0;
    for (const auto& set : waypoint_sets) length = std::max(length, (set[k + 1] - set[k]).norm());
    // Rest to rest: a triangular profile if v_max is never reached, else a trapezoid.
    const double t = length < v * v / a ? 2.0 * std::sqrt(length / a) : length / v + v / a;
    durations[k] = std::max(t, kMinSegmentDuration_s);
  }
  return durations;
}

SynchronizedTrajectories PlanSynchronized(
    const std::vector<std::vector<Eigen::Vector3d>>& waypoint_sets,
    const TrajectoryLimits& limits) {
  constexpr int kSamplesPerSegment = 50;
  constexpr int kMaxIterations = 8;
  // Scaling is exact in theory; the margin absorbs rounding so the final check passes.
  constexpr double kMargin = 1.0 + 1e-6;

  SynchronizedTrajectories out{{}, AllocateDurations(waypoint_sets, limits), 1.0};
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    out.uav.clear();
    double ratio = 0.0;  // the stretch factor that would make the worst limit exactly active
    for (const auto& set : waypoint_sets) {
      out.uav.push_back(MinimumSnap(set, out.durations_s));
      const PiecewisePolynomial& p = out.uav.back();
      for (int k = 0; k < p.segment_count(); ++k) {
        ratio = std::max(ratio, PeakNorm(p, k, 1, kSamplesPerSegment) / limits.v_max_mps);
        ratio =
            std::max(ratio, std::sqrt(PeakNorm(p, k, 2, kSamplesPerSegment) / limits.a_max_mps2));
      }
    }
    if (ratio <= 1.0) return out;
    const double k = ratio * kMargin;
    for (double& d : out.durations_s) d *= k;
    out.scale_applied *= k;
  }
  throw std::runtime_error("PlanSynchronized: limits still violated after " +
                           std::to_string(kMaxIterations) + " rescalings");
}

void WriteTrajectoryCsv(const std::vector<PiecewisePolynomial>& trajectories, double rate_hz,
                        std::ostream& out) {
  if (trajectories.empty()) throw std::invalid_argument("WriteTrajectoryCsv: no trajectories");
  if (!(std::isfinite(rate_hz) && rate_hz > 0.0)) {
    throw std::invalid_argument("WriteTrajectoryCsv: rate_hz must be finite and > 0, got " +
                                std::to_string(rate_hz));
  }
  double end_s = 0.0;
  for (const auto& p : trajectories) end_s = std::max(end_s, p.duration_s());

  // Format into a local stream so the caller's stream flags stay untouched.
  std::ostringstream text;
  text << std::setprecision(12);
  text << 't';
  for (std::size_t j = 1; j <= trajectories.size(); ++j) {
    for (const char* q : {"", "v", "a"}) {
      for (const char* axis : {"x", "y", "z"}) text << ',' << q << axis << j;
    }
  }
  text << '\n';
  const auto row = [&](double t) {
    text << t;
    for (const auto& p : trajectories) {
      for (int derivative = 0; derivative <= 2; ++derivative) {
        const Eigen::Vector3d v = p.Evaluate(t, derivative);
        text << ',' << v.x() << ',' << v.y() << ',' << v.z();
      }
    }
    text << '\n';
  };
  const double step = 1.0 / rate_hz;
  // Counting samples (not accumulating t) avoids drift; the tolerance keeps an end time that is
  // a whole number of steps from being written twice.
  const long long last = static_cast<long long>(std::floor(end_s * rate_hz + 1e-9));
  for (long long i = 0; i <= last; ++i) row(std::min(static_cast<double>(i) * step, end_s));
  if (end_s - static_cast<double>(last) * step > 1e-9 * std::max(1.0, end_s)) row(end_s);
  out << text.str();
}

}  // namespace tetherplan
