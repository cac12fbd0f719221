#include "core/execution/sync.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace tetherplan {
namespace {

constexpr int kCoeffs = PiecewisePolynomial::kDegree + 1;
// Answers this much before the previous one still count as "not before" it: a repeated wp1
// reproduces the previous root only up to rounding.
constexpr double kTimeSlack_s = 1e-9;
// Samples per segment when bracketing local minima of the distance in the fallback.
constexpr int kClosestSamples = 32;

double Horner(const double* c, int n, double x) {
  double p = c[n - 1];
  for (int i = n - 2; i >= 0; --i) p = p * x + c[i];
  return p;
}

// A root of f in (lo, hi), where f(lo) has the sign of f_lo and f(hi) the opposite one.
// Newton steps, replaced by bisection whenever they leave the bracket, so it always converges.
// f(x) returns {f(x), f'(x)}.
template <class F>
double BracketedRoot(const F& f, double lo, double hi, double f_lo) {
  const double tol =
      4.0 * std::numeric_limits<double>::epsilon() * std::max({std::abs(lo), std::abs(hi), 1e-300});
  double x = 0.5 * (lo + hi);
  for (int it = 0; it < 100; ++it) {
    const auto [fx, dfx] = f(x);
    if (fx == 0.0) return x;
    if ((fx < 0.0) == (f_lo < 0.0)) {
      lo = x;
    } else {
      hi = x;
    }
    double next = x - fx / dfx;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // also catches dfx == 0 and NaN
    if (std::abs(next - x) <= tol || hi - lo <= tol) return next;
    x = next;
  }
  return x;
}

// The points of [a, b] where the polynomial (coefficients low to high) changes sign or is
// exactly zero, ascending. Recursion on the derivative splits [a, b] into monotone pieces, each
// holding at most one root, so no root is missed however close roots are.
std::vector<double> SignChanges(const std::vector<double>& poly, double a, double b) {
  if (poly.size() <= 1) return {};
  const int n = static_cast<int>(poly.size());
  std::vector<double> derivative(n - 1);
  for (int i = 1; i < n; ++i) derivative[i - 1] = i * poly[i];
  std::vector<double> points{a};
  for (double x : SignChanges(derivative, a, b)) points.push_back(x);
  points.push_back(b);

  const auto f = [&](double x) {
    return std::pair{Horner(poly.data(), n, x), Horner(derivative.data(), n - 1, x)};
  };
  std::vector<double> roots;
  const auto add = [&](double x) {
    if (roots.empty() || x > roots.back()) roots.push_back(x);
  };
  for (std::size_t j = 0; j + 1 < points.size(); ++j) {
    const double l = points[j], r = points[j + 1];
    if (!(l < r)) continue;
    const double fl = f(l).first, fr = f(r).first;
    if (fl == 0.0) {
      add(l);
    } else if ((fl < 0.0) != (fr < 0.0) && fr != 0.0) {
      add(BracketedRoot(f, l, r, fl));
    }
  }
  if (f(b).first == 0.0) add(b);
  return roots;
}

struct State3 {
  Eigen::Vector3d p, v, a;
};

using Coefficients3 = std::array<std::array<double, kCoeffs>, 3>;

State3 EvaluateLeader(const Coefficients3& c3, double tau) {
  State3 out;
  for (int i = 0; i < 3; ++i) {
    const auto& c = c3[i];
    double p = c[kCoeffs - 1], v = 0.0, a = 0.0;
    for (int m = kCoeffs - 2; m >= 0; --m) {
      a = a * tau + 2.0 * v;
      v = v * tau + p;
      p = p * tau + c[m];
    }
    out.p[i] = p, out.v[i] = v, out.a[i] = a;
  }
  return out;
}

Eigen::Vector3d LeaderPosition(const Coefficients3& c, double tau) {
  return Eigen::Vector3d(Horner(c[0].data(), kCoeffs, tau), Horner(c[1].data(), kCoeffs, tau),
                         Horner(c[2].data(), kCoeffs, tau));
}

}  // namespace

SyncFollower::SyncFollower(const PiecewisePolynomial& leader, const PiecewisePolynomial& follower,
                           double tolerance_m)
    : leader_(leader), follower_(follower), tolerance_m_(tolerance_m) {
  if (!(std::isfinite(tolerance_m) && tolerance_m > 0.0)) {
    throw std::invalid_argument("SyncFollower: tolerance_m must be finite and > 0, got " +
                                std::to_string(tolerance_m));
  }
  segments_.reserve(leader_.segment_count());
  for (int k = 0; k < leader_.segment_count(); ++k) {
    Segment s;
    s.t0_s = leader_.segment_start_times_s()[k];
    s.d_s = leader_.durations_s()[k];
    for (int i = 0; i < 3; ++i) {
      Axis& axis = s.axis[i];
      Coefficients& c = s.c[i];
      std::vector<double> derivative(kCoeffs - 1);
      for (int m = 0; m < kCoeffs; ++m) c[m] = leader_.coefficients(k)(m, i);
      for (int m = 1; m < kCoeffs; ++m) derivative[m - 1] = m * c[m];
      axis.knot_tau_s = {0.0};
      for (double x : SignChanges(derivative, 0.0, s.d_s)) {
        if (x > axis.knot_tau_s.back() && x < s.d_s) axis.knot_tau_s.push_back(x);
      }
      axis.knot_tau_s.push_back(s.d_s);
      for (double x : axis.knot_tau_s) axis.knot_value_m.push_back(Horner(c.data(), kCoeffs, x));
      const auto [lo, hi] = std::minmax_element(axis.knot_value_m.begin(), axis.knot_value_m.end());
      s.lo_m[i] = *lo;
      s.hi_m[i] = *hi;
      // Below this a coordinate cannot tell times apart at the requested tolerance.
      axis.constant = *hi - *lo <= 1e-3 * tolerance_m_;
    }
    segments_.push_back(std::move(s));
  }
}

void SyncFollower::Reset() {
  previous_segment_ = 0;
  previous_t_s_ = 0.0;
}

std::optional<double> SyncFollower::EarliestRoot(const Segment& s, const Eigen::Vector3d& w,
                                                 double tau_min_s) const {
  double best = std::numeric_limits<double>::infinity();
  const auto consider = [&](double tau) {
    // Gauss-Newton on |tr1(τ) − w|² pulls a root of one coordinate onto the common root
    // when that coordinate is badly conditioned there (flat) or w carries a little noise.
    double residual = (LeaderPosition(s.c, tau) - w).norm();
    for (int it = 0; it < 2; ++it) {
      const State3 x = EvaluateLeader(s.c, tau);
      const double vv = x.v.squaredNorm();
      if (!(vv > 0.0)) break;
      const double next = std::clamp(tau - (x.p - w).dot(x.v) / vv, 0.0, s.d_s);
      const double next_residual = (LeaderPosition(s.c, next) - w).norm();
      if (!(next_residual < residual)) break;
      tau = next, residual = next_residual;
    }
    if (residual <= tolerance_m_ && tau >= tau_min_s && tau < best) best = tau;
  };

  bool all_constant = true;
  for (int i = 0; i < 3; ++i) {
    const Axis& axis = s.axis[i];
    if (axis.constant) continue;
    all_constant = false;
    const int n = static_cast<int>(axis.knot_tau_s.size());
    const auto f = [&](int j) { return axis.knot_value_m[j] - w[i]; };
    const auto crosses = [&](int j) {  // strict sign change on (τ_j, τ_j+1)
      return j >= 0 && j + 1 < n && f(j) != 0.0 && f(j + 1) != 0.0 &&
             (f(j) < 0.0) != (f(j + 1) < 0.0);
    };
    for (int j = 0; j < n && axis.knot_tau_s[j] < best; ++j) {
      if (f(j) == 0.0) {
        consider(axis.knot_tau_s[j]);
        continue;
      }
      if (crosses(j) && axis.knot_tau_s[j + 1] >= tau_min_s) {
        const auto g = [&](double tau) {
          const Coefficients& c = s.c[i];
          double p = c[kCoeffs - 1], dp = 0.0;
          for (int m = kCoeffs - 2; m >= 0; --m) dp = dp * tau + p, p = p * tau + c[m];
          return std::pair{p - w[i], dp};
        };
        consider(BracketedRoot(g, axis.knot_tau_s[j], axis.knot_tau_s[j + 1], f(j)));
      }
      // A touching (double) root at an extremum shows no sign change; rounding or a little
      // noise may even lift it off zero. Only taken where no crossing root is adjacent,
      // which is the better-conditioned answer.
      if (std::abs(f(j)) <= tolerance_m_ && !crosses(j - 1) && !crosses(j)) {
        consider(axis.knot_tau_s[j]);
      }
    }
  }
  // At rest every τ maps to the same point: take the one nearest the previous answer.
  if (all_constant) consider(std::clamp(tau_min_s, 0.0, s.d_s));
  if (best == std::numeric_limits<double>::infinity()) return std::nullopt;
  return best;
}

bool SyncFollower::Prefer(double a_s, double b_s) const {
  const bool a_after = a_s >= previous_t_s_ - kTimeSlack_s;
  const bool b_after = b_s >= previous_t_s_ - kTimeSlack_s;
  if (a_after != b_after) return a_after;
  return std::abs(a_s - previous_t_s_) < std::abs(b_s - previous_t_s_);
}

SyncFollower::Hit SyncFollower::ClosestPoint(const Eigen::Vector3d& w) const {
  Hit best{previous_segment_, previous_t_s_, std::numeric_limits<double>::infinity()};
  const auto offer = [&](int k, double tau) {
    const Segment& s = segments_[k];
    const Hit h{k, s.t0_s + tau, (LeaderPosition(s.c, tau) - w).norm()};
    const bool better = h.residual_m < best.residual_m - tolerance_m_ ||
                        (h.residual_m <= best.residual_m + tolerance_m_ && Prefer(h.t_s, best.t_s));
    if (better) best = h;
  };
  const int m = static_cast<int>(segments_.size());
  // The previous segment first: it usually holds the answer, and its distance then prunes the
  // others by their bounding boxes (a lower bound on their distance to w).
  for (int step = 0; step < m; ++step) {
    const int k = step == 0 ? previous_segment_ : (step <= previous_segment_ ? step - 1 : step);
    const Segment& s = segments_[k];
    const double lower_bound = (w - w.cwiseMax(s.lo_m).cwiseMin(s.hi_m)).norm();
    if (lower_bound > best.residual_m + tolerance_m_) continue;
    // Local minima of |tr1 − w|²/2 are where g = (tr1 − w)·tr1' rises through zero.
    const auto g = [&](double tau) {
      const State3 x = EvaluateLeader(s.c, tau);
      return std::pair{(x.p - w).dot(x.v), x.v.squaredNorm() + (x.p - w).dot(x.a)};
    };
    double tau_prev = 0.0, g_prev = g(0.0).first;
    if (g_prev >= 0.0) offer(k, 0.0);
    for (int i = 1; i <= kClosestSamples; ++i) {
      const double tau = s.d_s * i / kClosestSamples;
      const double gi = g(tau).first;
      if (g_prev < 0.0 && gi >= 0.0)
        offer(k, gi == 0.0 ? tau : BracketedRoot(g, tau_prev, tau, g_prev));
      tau_prev = tau, g_prev = gi;
    }
    if (g_prev <= 0.0) offer(k, s.d_s);
  }
  return best;
}

std::optional<SyncFollower::Result> SyncFollower::TryLookup(
    const Eigen::Vector3d& leader_waypoint) noexcept {
  if (!leader_waypoint.allFinite()) return std::nullopt;
  const Eigen::Vector3d& w = leader_waypoint;
  const int m = static_cast<int>(segments_.size());
  const auto inside_box = [&](const Segment& s) {
    return ((w - s.lo_m).array() >= -tolerance_m_).all() &&
           ((s.hi_m - w).array() >= -tolerance_m_).all();
  };
  const auto finish = [&](int k, double t, bool exact) {
    previous_segment_ = k;
    previous_t_s_ = t;
    const double residual = (leader_.Evaluate(t) - w).norm();
    return Result{t, follower_.Evaluate(t), exact, residual};
  };

  // Forward from the previous answer, not before it...
  const double t_min = previous_t_s_ - kTimeSlack_s;
  for (int k = previous_segment_; k < m; ++k) {
    const Segment& s = segments_[k];
    if (!inside_box(s)) continue;
    if (const auto tau = EarliestRoot(s, w, t_min - s.t0_s)) {
      return finish(k, std::max(s.t0_s + *tau, previous_t_s_), true);
    }
  }
  // ...then from the start (the leader restarted, or wp1 went back in time).
  for (int k = 0; k <= previous_segment_; ++k) {
    const Segment& s = segments_[k];
    if (!inside_box(s)) continue;
    if (const auto tau = EarliestRoot(s, w, -std::numeric_limits<double>::infinity())) {
      return finish(k, s.t0_s + *tau, true);
    }
  }
  const Hit hit = ClosestPoint(w);
  return finish(hit.segment, hit.t_s, false);
}

SyncFollower::Result SyncFollower::Lookup(const Eigen::Vector3d& leader_waypoint) {
  if (auto result = TryLookup(leader_waypoint)) return *result;
  throw std::invalid_argument("SyncFollower::Lookup: leader_waypoint is not finite");
}

}  // namespace tetherplan
