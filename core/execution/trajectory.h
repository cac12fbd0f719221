#pragma once

#include "core/util/ranges.h"
#include "core/util/validation.h"

#include <Eigen/Core>
#include <ostream>
#include <vector>

namespace tetherplan {

/// Largest |coordinate| of a trajectory waypoint (m): far beyond any scene, and small enough
/// that positions and their polynomials stay well inside double range.
inline constexpr double kMaxWaypointCoordinate_m = range::kMaxCoordinateM;
/// The durations MinimumSnap accepts for a segment (s): outside them the normalised system
/// loses its precision (coefficients scale as d^-7) or the solve fails.
inline constexpr double kMinSnapSegmentDuration_s = 1e-3;
inline constexpr double kMaxSnapSegmentDuration_s = range::kMaxDurationS;

/// A piecewise polynomial of degree 7 in R^3, continuous in time over [0, duration_s()].
///
/// Segment k starts at t_k = segment_start_times_s()[k] and lasts durations_s()[k]; on it the
/// position is p(t) = Σ_i C_k(i, :) τ^i with local time τ = t − t_k, so row i of
/// coefficients(k) holds the coefficient of τ^i for x, y, z (units m / s^i).
class PiecewisePolynomial {
 public:
  static constexpr int kDegree = 7;
  using SegmentCoefficients = Eigen::Matrix<double, kDegree + 1, 3>;

  /// @param durations_s segment durations, each finite and > 0 (s).
  /// @param coefficients one finite coefficient block per segment, in local time.
  /// @throws std::invalid_argument on empty input, a size mismatch or a bad value.
  PiecewisePolynomial(std::vector<double> durations_s,
                      std::vector<SegmentCoefficients> coefficients);

  /// Total duration (s).
  double duration_s() const { return duration_s_; }
  int segment_count() const { return static_cast<int>(durations_s_.size()); }
  const std::vector<double>& durations_s() const { return durations_s_; }
  /// Start time of every segment (s); the first is 0.
  const std::vector<double>& segment_start_times_s() const { return start_times_s_; }
  /// @pre 0 <= k < segment_count().
  const SegmentCoefficients& coefficients(int k) const { return coefficients_[k]; }

  /// The derivative of order `derivative` at time t_s (m / s^derivative). t_s is clamped to
  /// [0, duration_s()]; at an interior knot the later segment is used.
  /// @throws std::invalid_argument unless 0 <= derivative <= 7.
  Eigen::Vector3d Evaluate(double t_s, int derivative = 0) const;

  /// Index of the segment that Evaluate uses at t_s (clamped as in Evaluate).
  int SegmentAt(double t_s) const;

 private:
  std::vector<double> durations_s_;
  std::vector<double> start_times_s_;
  std::vector<SegmentCoefficients> coefficients_;
  double duration_s_;
};

/// The derivative of order `derivative` (0..7) of one segment's polynomial at local time tau_s.
/// This is the unchecked kernel behind PiecewisePolynomial::Evaluate.
Eigen::Vector3d EvaluateSegment(const PiecewisePolynomial::SegmentCoefficients& c, double tau_s,
                                int derivative);

/// The minimum-snap trajectory through `waypoints` (m) with the given segment durations (s):
/// it passes through waypoint k at the start of segment k, starts and ends at rest
/// (velocity, acceleration and jerk zero) and, being the minimiser of ∫|d⁴p/dt⁴|² dt with only
/// positions fixed at interior knots, has continuous derivatives up to order 6 there.
/// Solved as one sparse 8M×8M linear system (M segments) with time normalised per segment, so
/// the overall time scale does not matter; accuracy does degrade with the ratio of neighbouring
/// durations (constraints hold to ~1e-11 m at 10:1, ~1e-8 m at 100:1 for waypoints ~5 m apart).
/// @throws std::invalid_argument for fewer than 2 waypoints, durations_s.size() !=
///         waypoints.size() − 1, a waypoint coordinate beyond ±kMaxWaypointCoordinate_m (or not
///         finite), a duration outside [kMinSnapSegmentDuration_s, kMaxSnapSegmentDuration_s], or
///         neighbouring durations so unequal (~1e3:1 and beyond) that the solution would miss a
///         waypoint by more than 1e-6 of the largest |coordinate| (checked after the solve).
PiecewisePolynomial MinimumSnap(const std::vector<Eigen::Vector3d>& waypoints,
                                const std::vector<double>& durations_s);

/// Speed and acceleration bounds shared by all UAVs (norms of the 3-D vectors).
struct TrajectoryLimits {
  static constexpr double kMinSpeed_mps = range::kMinSpeedMps;
  static constexpr double kMaxSpeed_mps = range::kMaxSpeedMps;
  static constexpr double kMinAcceleration_mps2 = range::kMinAccelerationMps2;
  static constexpr double kMaxAcceleration_mps2 = range::kMaxAccelerationMps2;

  double v_max_mps = 1.0;   ///< in [kMinSpeed_mps, kMaxSpeed_mps]
  double a_max_mps2 = 2.0;  ///< in [kMinAcceleration_mps2, kMaxAcceleration_mps2]
};

/// The one rule for TrajectoryLimits: throws through `v` (which names the fields, e.g.
/// Validation("FlyOptions::limits.")) unless both bounds are within their ranges.
void ValidateTrajectoryLimits(const TrajectoryLimits& limits,
                              const Validation& v = Validation("TrajectoryLimits::"));

/// Shortest duration AllocateDurations gives a segment (s), so that coincident waypoints still
/// yield a well-posed segment.
inline constexpr double kMinSegmentDuration_s = 0.1;

/// One duration per segment shared by all UAVs: the rest-to-rest trapezoidal-velocity time of
/// the longest of the UAVs' segment lengths, at least kMinSegmentDuration_s.
/// @param waypoint_sets waypoint_sets[j] is UAV j's waypoint list (m); all the same length >= 2.
/// @throws std::invalid_argument on empty or unequal sets, waypoints MinimumSnap rejects or
///         limits ValidateTrajectoryLimits rejects.
std::vector<double> AllocateDurations(
    const std::vector<std::vector<Eigen::Vector3d>>& waypoint_sets, const TrajectoryLimits& limits);

/// Minimum-snap trajectories for several UAVs on one shared time line.
struct SynchronizedTrajectories {
  std::vector<PiecewisePolynomial> uav;  ///< uav[j] follows waypoint_sets[j].
  std::vector<double> durations_s;       ///< The shared segment durations (s).
  double scale_applied = 1.0;            ///< Factor (>= 1) applied to the allocated durations.
};

/// Allocates shared durations, solves MinimumSnap for every UAV with them and stretches all
/// durations by one common factor until the peak speed and acceleration of every UAV (found by
/// dense sampling plus local refinement) are within `limits`. Stretching by k divides speed by k
/// and acceleration by k², and the minimum-snap solution is invariant under it.
/// @throws std::invalid_argument as AllocateDurations.
/// @throws std::runtime_error if the limits cannot be met (not expected in exact arithmetic).
SynchronizedTrajectories PlanSynchronized(
    const std::vector<std::vector<Eigen::Vector3d>>& waypoint_sets, const TrajectoryLimits& limits);

/// Writes `t,x1,y1,z1,vx1,vy1,vz1,ax1,ay1,az1,x2,...` (one group per trajectory) sampled every
/// 1/rate_hz seconds from 0 through the longest duration, whose end time is always included.
/// A trajectory shorter than the longest holds its final state.
/// @throws std::invalid_argument if trajectories is empty or rate_hz is not finite and > 0.
void WriteTrajectoryCsv(const std::vector<PiecewisePolynomial>& trajectories, double rate_hz,
                        std::ostream& out);

}  // namespace tetherplan
