#include "core/execution/sync.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/util/validation.h"

namespace tetherplan {
namespace {

constexpr int kCoeffs = PiecewisePolynomial::kDegree + 1;
// Answers this much before the previous one still count as "not before" it: a repeated wp1
// reproduces the previous root only up to rounding.
constexpr double kTimeSlack_s = 1e-9;
// Samples per segment when bracketing local minima of the distance in the fallback.
constexpr int kClosestSamples = 32;
// Answers closer in time than this are one answer (the roots of one crossing from different
// coordinates, a root at a knot found in both segments); answers farther apart are distinct
// visits of the leader.
constexpr double kSameAnswer_s = 1e-6;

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

void ValidateSyncOptions(const SyncOptions& options) {
  const Validation v("SyncOptions::");
  v.Positive(options.tolerance_m, "tolerance_m");
  v.NonNegative(options.min_speed_mps, "min_speed_mps");
  v.NonNegative(options.ambiguity_m, "ambiguity_m");
}

SyncFollower::SyncFollower(const PiecewisePolynomial& leader, const PiecewisePolynomial& follower,
                           double tolerance_m)
    : SyncFollower(leader, follower, SyncOptions{tolerance_m}) {}

SyncFollower::SyncFollower(const PiecewisePolynomial& leader, const PiecewisePolynomial& follower,
                           const SyncOptions& options)
    : leader_(leader), follower_(follower), options_(options) {
  ValidateSyncOptions(options);
  const double tolerance_m = options.tolerance_m;
  segments_.reserve(leader_.segment_count());
  for (int k = 0; k < leader_.segment_count(); ++k) {
    Segment s;
    s.t0_s = leader_.segment_start_times_s()[k];
    s.d_s = leader_.durations_s()[k];
    s.constant = true;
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
      axis.constant = *hi - *lo <= 1e-3 * tolerance_m;
      s.constant = s.constant && axis.constant;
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
  const double tolerance_m = options_.tolerance_m;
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
    if (residual <= tolerance_m && tau >= tau_min_s && tau < best) best = tau;
  };

  for (int i = 0; i < 3; ++i) {
    const Axis& axis = s.axis[i];
    if (axis.constant) continue;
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
      if (std::abs(f(j)) <= tolerance_m && !crosses(j - 1) && !crosses(j)) {
        consider(axis.knot_tau_s[j]);
      }
    }
  }
  // At rest every τ maps to the same point: the one nearest the previous answer (the caller
  // widens it to the rest of the segment).
  if (s.constant) consider(std::clamp(tau_min_s, 0.0, s.d_s));
  if (best == std::numeric_limits<double>::infinity()) return std::nullopt;
  return best;
}

std::vector<SyncFollower::Candidate> SyncFollower::RootCandidates(const Eigen::Vector3d& w,
                                                                  int first, int last,
                                                                  double t_min_s) const {
  std::vector<Candidate> out;
  for (int k = first; k <= last; ++k) {
    const Segment& s = segments_[k];
    const bool inside_box = ((w - s.lo_m).array() >= -options_.tolerance_m).all() &&
                            ((s.hi_m - w).array() >= -options_.tolerance_m).all();
    if (!inside_box) continue;
    // The earliest root (the seed's answer, so its value stays the seed's), then the next one
    // past it by more than the same-answer gap, and so on.
    double tau_min = t_min_s - s.t0_s;
    while (const auto tau = EarliestRoot(s, w, tau_min)) {
      const Candidate c{k, s.t0_s + *tau, s.constant ? s.t0_s + s.d_s : s.t0_s + *tau, s.constant};
      // One visit if the leader did not leave wp1 in between: a crossing found on several
      // coordinates, or a slow approach that stays within the tolerance for a while.
      const bool same_visit =
          !out.empty() && (c.lo_s <= out.back().hi_s + kSameAnswer_s ||
                           (leader_.Evaluate(0.5 * (out.back().hi_s + c.lo_s)) - w).norm() <=
                               2.0 * options_.tolerance_m);
      if (same_visit) {
        out.back().hi_s = std::max(out.back().hi_s, c.hi_s);
        out.back().stretch = out.back().stretch || c.stretch;
      } else {
        out.push_back(c);
      }
      if (s.constant) break;
      tau_min = *tau + kSameAnswer_s;
    }
  }
  return out;
}

bool SyncFollower::Prefer(double a_s, double b_s) const {
  const bool a_after = a_s >= previous_t_s_ - kTimeSlack_s;
  const bool b_after = b_s >= previous_t_s_ - kTimeSlack_s;
  if (a_after != b_after) return a_after;
  return std::abs(a_s - previous_t_s_) < std::abs(b_s - previous_t_s_);
}

SyncFollower::Hit SyncFollower::ClosestPoint(const Eigen::Vector3d& w,
                                             std::vector<Hit>* others) const {
  const double tolerance_m = options_.tolerance_m;
  Hit best{previous_segment_, previous_t_s_, std::numeric_limits<double>::infinity()};
  std::vector<Hit> offers;
  const auto offer = [&](int k, double tau) {
    const Segment& s = segments_[k];
    const Hit h{k, s.t0_s + tau, (LeaderPosition(s.c, tau) - w).norm()};
    offers.push_back(h);
    const bool better = h.residual_m < best.residual_m - tolerance_m ||
                        (h.residual_m <= best.residual_m + tolerance_m && Prefer(h.t_s, best.t_s));
    if (better) best = h;
  };
  const int m = static_cast<int>(segments_.size());
  const double margin_m = std::max(tolerance_m, options_.ambiguity_m);
  // The previous segment first: it usually holds the answer, and its distance then prunes the
  // others by their bounding boxes (a lower bound on their distance to w).
  for (int step = 0; step < m; ++step) {
    const int k = step == 0 ? previous_segment_ : (step <= previous_segment_ ? step - 1 : step);
    const Segment& s = segments_[k];
    const double lower_bound = (w - w.cwiseMax(s.lo_m).cwiseMin(s.hi_m)).norm();
    if (lower_bound > best.residual_m + margin_m) continue;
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
  // Other visits that explain w as well: a candidate on the stretch of tr1 around the best one
  // (a segment end next to it, another minimum of a slow wiggle) is the same visit; another
  // visit has the leader away from w somewhere in between.
  const double admissible_m = best.residual_m + options_.ambiguity_m;
  others->clear();
  for (const Hit& h : offers) {
    if (!(h.residual_m <= admissible_m) || std::abs(h.t_s - best.t_s) <= kSameAnswer_s) continue;
    bool left = false;
    for (const double f : {0.25, 0.5, 0.75}) {
      left =
          left || (leader_.Evaluate(best.t_s + f * (h.t_s - best.t_s)) - w).norm() > admissible_m;
    }
    if (left) others->push_back(h);
  }
  return best;
}

bool SyncFollower::Slow(double t_s) const {
  return leader_.Evaluate(t_s, 1).norm() < options_.min_speed_mps;
}

SyncFollower::Result SyncFollower::Finish(int segment, double t_s, const Eigen::Vector3d& w,
                                          SyncRule rule, bool ambiguous, bool root) {
  previous_segment_ = segment;
  previous_t_s_ = t_s;
  const double residual = (leader_.Evaluate(t_s) - w).norm();
  const bool exact = root || residual <= options_.tolerance_m;
  return Result{t_s, follower_.Evaluate(t_s), exact, residual, rule, ambiguous};
}

SyncFollower::Result SyncFollower::Answer(const LeaderMessage& message, double expected_s) {
  const Eigen::Vector3d& w = message.waypoint_m;
  const int m = static_cast<int>(segments_.size());
  const double duration = leader_.duration_s();
  const auto at = [&](double t, SyncRule rule, bool root) {
    return Finish(leader_.SegmentAt(t), t, w, rule, true, root);
  };
  const auto stamped = [&](bool root) {
    return at(std::clamp(*message.stamp_s, 0.0, duration), SyncRule::kStamp, root);
  };

  // Roots not before the previous answer. Distinct visits of a moving leader, and a constant
  // stretch, are told apart by the expected time; roots where the leader is slow are one rest
  // (it stays within the tolerance of wp1 between them), of which the seed's earliest stays.
  std::vector<Candidate> roots =
      RootCandidates(w, previous_segment_, m - 1, previous_t_s_ - kTimeSlack_s);
  if (!roots.empty()) {
    const auto value = [&](const Candidate& c) {
      return c.stretch ? std::clamp(expected_s, c.lo_s, c.hi_s) : c.lo_s;
    };
    bool stretch = false, moving = true;
    for (const Candidate& c : roots) {
      stretch = stretch || c.stretch;
      moving = moving && !c.stretch && !Slow(c.lo_s);
    }
    const bool by_expected = stretch || (roots.size() > 1 && moving);
    const Candidate* pick = &roots.front();
    for (const Candidate& c : roots) {
      if (by_expected && std::abs(value(c) - expected_s) < std::abs(value(*pick) - expected_s)) {
        pick = &c;
      }
    }
    const double t = std::max(value(*pick), previous_t_s_);
    const bool ambiguous = roots.size() > 1 || stretch || Slow(t);
    if (!ambiguous) return Finish(pick->segment, t, w, SyncRule::kRoot, false, true);
    if (message.stamp_s) return stamped(true);
    const SyncRule rule = by_expected ? SyncRule::kNearestExpected : SyncRule::kRoot;
    return Finish(pick->segment, t, w, rule, true, true);
  }
  // ...then from the start (the leader restarted, or wp1 went back in time): the earliest,
  // since the expected time says nothing about a restart.
  roots = RootCandidates(w, 0, previous_segment_, -std::numeric_limits<double>::infinity());
  if (!roots.empty()) {
    const Candidate& first = roots.front();
    const bool ambiguous = roots.size() > 1 || first.stretch || Slow(first.lo_s);
    if (ambiguous && message.stamp_s) return stamped(true);
    return Finish(first.segment, first.lo_s, w, SyncRule::kRoot, ambiguous, true);
  }
  // No root: the closest point, unless another local closest point or a slow leader makes
  // the position ambiguous.
  std::vector<Hit> others;
  const Hit hit = ClosestPoint(w, &others);
  if (others.empty() && !Slow(hit.t_s)) {
    return Finish(hit.segment, hit.t_s, w, SyncRule::kClosestPoint, false, false);
  }
  if (message.stamp_s) return stamped(false);
  const double t_expected = std::clamp(expected_s, 0.0, duration);
  const double admissible_m = hit.residual_m + options_.ambiguity_m;
  if ((leader_.Evaluate(t_expected) - w).norm() <= admissible_m) {
    return at(t_expected, SyncRule::kNearestExpected, false);
  }
  Hit pick = hit;
  for (const Hit& h : others) {
    if (std::abs(h.t_s - expected_s) < std::abs(pick.t_s - expected_s)) pick = h;
  }
  return Finish(pick.segment, pick.t_s, w, SyncRule::kNearestExpected, true, false);
}

std::optional<SyncFollower::Result> SyncFollower::TryLookup(const LeaderMessage& message,
                                                            double elapsed_s) noexcept {
  if (!message.waypoint_m.allFinite()) return std::nullopt;
  if (message.stamp_s && !std::isfinite(*message.stamp_s)) return std::nullopt;
  if (!(std::isfinite(elapsed_s) && elapsed_s >= 0.0)) return std::nullopt;
  return Answer(message, previous_t_s_ + elapsed_s);
}

std::optional<SyncFollower::Result> SyncFollower::TryLookup(
    const Eigen::Vector3d& leader_waypoint) noexcept {
  return TryLookup(LeaderMessage{leader_waypoint, std::nullopt}, 0.0);
}

SyncFollower::Result SyncFollower::Lookup(const LeaderMessage& message, double elapsed_s) {
  if (auto result = TryLookup(message, elapsed_s)) return *result;
  const Validation v("SyncFollower::Lookup: ");
  v.Require(message.waypoint_m.allFinite(), "leader_waypoint", "finite");
  if (message.stamp_s) v.Finite(*message.stamp_s, "stamp_s");
  v.NonNegative(elapsed_s, "elapsed_s");
  v.Fail("input", "is invalid");  // not reached: TryLookup fails only for the cases above
}

SyncFollower::Result SyncFollower::Lookup(const Eigen::Vector3d& leader_waypoint) {
  return Lookup(LeaderMessage{leader_waypoint, std::nullopt}, 0.0);
}

}  // namespace tetherplan
