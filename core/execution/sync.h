#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "core/execution/trajectory.h"

namespace tetherplan {

/// How SyncFollower answered a lookup.
enum class SyncRule {
  kRoot,             ///< the one admissible root of tr1(t) = wp1: the seed's mechanism
  kClosestPoint,     ///< no root (a noisy wp1): the one closest point of tr1
  kNearestExpected,  ///< ambiguous, no stamp: the admissible time nearest the expected time
  kStamp,            ///< ambiguous: the leader's stamp sent with wp1
};

/// Settings of SyncFollower. Lengths in m, speeds in m/s.
struct SyncOptions {
  /// Largest |tr1(t) − wp1| accepted as a root; finite and > 0.
  double tolerance_m = 1e-6;
  /// Below this leader speed at the answer the time is ill-determined by the position (a set-
  /// point error δ moves it by δ / speed; at rest every t of the pause matches): the lookup is
  /// ambiguous. Finite and >= 0.
  double min_speed_mps = 0.05;
  /// Without a root, every local closest point of tr1 within this of the closest one explains
  /// wp1 as well (the set-point noise the follower must tolerate): more than one such point
  /// makes the lookup ambiguous. Finite and >= 0.
  double ambiguity_m = 0.01;
};

/// @throws std::invalid_argument naming the first bad field ("SyncOptions::tolerance_m ...").
void ValidateSyncOptions(const SyncOptions& options);

/// What the leader publishes: its current set-point and, optionally, a stamp.
struct LeaderMessage {
  Eigen::Vector3d waypoint_m;  ///< wp1 = tr1(t1) (m)
  /// t1 itself (s, on the shared time line: tr1's own time, not a wall clock), if sent. Used
  /// only when the position is ambiguous; clamped to [0, tr1.duration_s()].
  std::optional<double> stamp_s;
};

/// Synchronised execution of two trajectories on one time line: the leader (UAV1) publishes
/// its current set-point wp1 = tr1(t1); the follower (UAV2), holding tr1 and tr2, recovers a t
/// with tr1(t) = wp1 and commands tr2(t).
///
/// The recovery solves, on a candidate leader segment, the degree-7 equations
/// tr1_x(τ) = wp1_x, tr1_y(τ) = wp1_y, tr1_z(τ) = wp1_z for real roots and keeps a root at which
/// all three agree within the tolerance (a coordinate constant on the segment imposes no
/// constraint; a segment constant in all three matches over its whole interval). Every segment
/// from the one of the previous answer forward is searched for roots not before the previous
/// answer; if there are none, every segment from the first (the leader restarted, or wp1 went
/// back in time) and the earliest root wins. If no root exists (a noisy wp1), the time of the
/// closest point of tr1 is returned instead.
///
/// Position alone cannot tell the time when the leader stands still (a pivot of UAV2 about a
/// standing UAV1: every t of the pause is a root) or when tr1 passes the same place twice (a
/// self-crossing path; with noise, also two nearby branches). A lookup is ambiguous when
///   - more than one admissible answer exists: distinct roots, a constant stretch, or (without
///     a root) local closest points within SyncOptions::ambiguity_m of the closest one, or
///   - the leader's speed at the answer is below SyncOptions::min_speed_mps.
/// An ambiguous lookup takes the message's stamp if one was sent (SyncRule::kStamp). Otherwise
/// it takes the admissible answer nearest the expected time, the previous answer advanced by
/// the elapsed time the caller passes (SyncRule::kNearestExpected): over a constant stretch
/// that is the expected time itself, clamped to the stretch; without a root, the expected time
/// whenever tr1 there is as close to wp1 as an admissible closest point, else the nearest such
/// point. Unambiguous lookups are the seed's and ignore both the stamp and the elapsed time.
/// A real system therefore sends with every set-point the leader's trajectory time t1 at which
/// it evaluated it (seconds since the shared start, from the same clock that drives tr1), and
/// the follower passes its own elapsed time since the previous lookup; the follower then
/// advances the recovered time by its own clock until the next message, as Simulate does.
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
  /// @throws std::invalid_argument if the options are invalid (ValidateSyncOptions).
  SyncFollower(const PiecewisePolynomial& leader, const PiecewisePolynomial& follower,
               const SyncOptions& options);
  /// SyncOptions{tolerance_m} with the other defaults.
  SyncFollower(const PiecewisePolynomial& leader, const PiecewisePolynomial& follower,
               double tolerance_m = SyncOptions().tolerance_m);

  struct Result {
    double t_s;               ///< Recovered time on the shared time line (s).
    Eigen::Vector3d command;  ///< tr2(t_s) (m).
    /// true: a root within tolerance (or, for kStamp and kNearestExpected, an answer within
    /// tolerance of wp1); false: no root, e.g. a noisy wp1.
    bool exact;
    double residual_m;  ///< |tr1(t_s) − wp1| (m).
    SyncRule rule;      ///< which rule gave t_s
    bool ambiguous;     ///< several admissible answers, or the leader slower than min_speed_mps
  };

  /// Recovers t for the leader's published set-point (m) without a stamp and with no elapsed
  /// time (the expected time is the previous answer), and updates the state.
  /// @throws std::invalid_argument if leader_waypoint is not finite.
  Result Lookup(const Eigen::Vector3d& leader_waypoint);
  /// Recovers t for a leader message; elapsed_s is the follower's own time since the previous
  /// lookup (s, >= 0), which makes the expected time.
  /// @throws std::invalid_argument if the waypoint, the stamp or elapsed_s is not finite or
  ///         elapsed_s < 0.
  Result Lookup(const LeaderMessage& message, double elapsed_s);

  /// As Lookup, without throwing: std::nullopt (state unchanged) if the input is not finite.
  std::optional<Result> TryLookup(const Eigen::Vector3d& leader_waypoint) noexcept;
  std::optional<Result> TryLookup(const LeaderMessage& message, double elapsed_s) noexcept;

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
    bool constant;               // all three axes constant: the leader rests
  };

  struct Hit {
    int segment;
    double t_s;
    double residual_m;
  };
  // Admissible answers in time order: roots, or whole constant stretches [lo_s, hi_s].
  struct Candidate {
    int segment;
    double lo_s, hi_s;
    bool stretch;  // a constant stretch, every time of which matches; else a root at lo_s
  };

  // Earliest local time >= tau_min_s at which segment s matches w within the tolerance.
  std::optional<double> EarliestRoot(const Segment& s, const Eigen::Vector3d& w,
                                     double tau_min_s) const;
  // The admissible roots in segments [first, last] not before t_min_s, in time order, with
  // the roots of one crossing merged.
  std::vector<Candidate> RootCandidates(const Eigen::Vector3d& w, int first, int last,
                                        double t_min_s) const;
  // Whether time a is preferable to time b as an answer after previous_t_s_.
  bool Prefer(double a_s, double b_s) const;
  // Time of the point of tr1 closest to w (ties within the tolerance broken by Prefer); the
  // local closest points within options_.ambiguity_m of it go to *others.
  Hit ClosestPoint(const Eigen::Vector3d& w, std::vector<Hit>* others) const;
  // The lookup of a valid message, given the expected time.
  Result Answer(const LeaderMessage& message, double expected_s);
  // Records t_s as the previous answer; root: t_s is a root (exact whatever the residual).
  Result Finish(int segment, double t_s, const Eigen::Vector3d& w, SyncRule rule, bool ambiguous,
                bool root);
  // Whether the leader is slower than min_speed_mps at t_s.
  bool Slow(double t_s) const;

  PiecewisePolynomial leader_;
  PiecewisePolynomial follower_;
  SyncOptions options_;
  std::vector<Segment> segments_;
  int previous_segment_ = 0;
  double previous_t_s_ = 0.0;
};

}  // namespace tetherplan
