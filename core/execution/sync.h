#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "core/execution/trajectory.h"

namespace tetherplan {

/// Synchronised execution of two trajectories on one time line: the leader (UAV1) publishes
/// its current set-point wp1 = tr1(t1); the follower (UAV2), holding tr1 and tr2, recovers a t
/// with tr1(t) = wp1 and commands tr2(t).
///
/// The recovery solves, on a candidate leader segment, the degree-7 equations
/// tr1_x(τ) = wp1_x, tr1_y(τ) = wp1_y, tr1_z(τ) = wp1_z for real roots and keeps a root at which
/// all three agree within the tolerance (a coordinate constant on the segment imposes no
/// constraint). Segments are tried from the one of the previous answer forward, then from the
/// first; among several roots the earliest one not before the previous answer wins, which
/// resolves the many-to-one map while the leader is at rest. If no root exists (a noisy wp1),
/// the time of the closest point of tr1 is returned instead.
///
/// Each segment's per-coordinate extrema are found once at construction, so a lookup only
/// brackets and polishes roots on monotone pieces; segments whose bounding box misses wp1 are
/// skipped, also in the fallback.
///
/// An instance keeps the previous answer as state, so it is not thread-safe; separate
/// instances are independent.
class SyncFollower {
 public:
  /// @param leader tr1, copied.
  /// @param follower tr2, copied; evaluated at the recovered t (clamped to its own duration).
  /// @param tolerance_m largest |tr1(t) − wp1| (m) accepted as a root; finite and > 0.
  /// @throws std::invalid_argument if tolerance_m is not finite and positive.
  SyncFollower(const PiecewisePolynomial& leader, const PiecewisePolynomial& follower,
               double tolerance_m = 1e-6);

  struct Result {
    double t_s;               ///< Recovered time on the shared time line (s).
    Eigen::Vector3d command;  ///< tr2(t_s) (m).
    bool exact;               ///< true: a root within tolerance; false: closest-point fallback.
    double residual_m;        ///< |tr1(t_s) − wp1| (m).
  };

  /// Recovers t for the leader's published set-point (m) and updates the state.
  /// @throws std::invalid_argument if leader_waypoint is not finite.
  Result Lookup(const Eigen::Vector3d& leader_waypoint);

  /// As Lookup, without throwing: std::nullopt (state unchanged) if leader_waypoint is not
  /// finite.
  std::optional<Result> TryLookup(const Eigen::Vector3d& leader_waypoint) noexcept;

  /// Forgets the previous answer: the next lookup starts from t = 0.
  void Reset();

 private:
  using Coefficients = std::array<double, PiecewisePolynomial::kDegree + 1>;
  // One coordinate of one leader segment: the sorted points 0 = τ_0 < ... < τ_n = d between
  // which it is monotone, with its values there.
  struct Axis {
    std::vector<double> knot_tau_s;
    std::vector<double> knot_value_m;
    bool constant;  // varies by less than a negligible fraction of the tolerance
  };
  struct Segment {
    double t0_s;
    double d_s;
    std::array<Coefficients, 3> c;  // x, y, z monomial coefficients in local time
    std::array<Axis, 3> axis;
    Eigen::Vector3d lo_m, hi_m;  // tight bounding box of the segment
  };

  struct Hit {
    int segment;
    double t_s;
    double residual_m;
  };

  // Earliest local time >= tau_min_s at which segment s matches w within the tolerance.
  std::optional<double> EarliestRoot(const Segment& s, const Eigen::Vector3d& w,
                                     double tau_min_s) const;
  // Whether time a is preferable to time b as an answer after previous_t_s_.
  bool Prefer(double a_s, double b_s) const;
  // Time of the point of tr1 closest to w (ties within the tolerance broken by Prefer).
  Hit ClosestPoint(const Eigen::Vector3d& w) const;

  PiecewisePolynomial leader_;
  PiecewisePolynomial follower_;
  double tolerance_m_;
  std::vector<Segment> segments_;
  int previous_segment_ = 0;
  double previous_t_s_ = 0.0;
};

}  // namespace tetherplan
