#pragma once
// The rope model: an inextensible rope of length L hanging between two mounts as a catenary in
// the vertical plane through them.

#include <Eigen/Core>

#include <string>
#include <vector>

namespace tetherplan {

/// Why a catenary could not be solved.
enum class CatenaryError {
  kOk = 0,
  kNonFinite,          ///< a coordinate or the length is NaN or infinite
  kNonPositiveLength,  ///< L <= 0
  kTaut,               ///< |p1 - p2| >= L: the rope cannot hang
  kOutOfDomain,        ///< a formation state with d <= 0 or |theta| > 90°
};

/// A human-readable explanation of `error`.
const char* ToString(CatenaryError error);

/// A rope of length `length_m` hanging between mounts p1 and p2 (world frame, z up).
///
/// In the vertical plane through the mounts the horizontal coordinate u runs from 0 at p1 to
/// `horizontal_span_m()` (dh) at p2, and the rope height is z(u) = a·cosh((u − b)/a) + c with
/// sinh(A)/A = sqrt(L² − dz²)/dh, a = dh/(2A), b = dh/2 − a·atanh(dz/L), dz = z2 − z1.
/// When dh is negligible (dh ≤ 1e-9·L) the mounts are vertically aligned and the rope hangs
/// straight down from both to a single lowest point; then a = 0 and u is meaningless. Across
/// that threshold the lowest point and the vertex height move by less than 1e-9·L, and Sag() and
/// horizontal_direction() are continuous.
///
/// Evaluations avoid cancellation so that ropes within 1e-12 of taut keep full precision.
/// Immutable after Solve(); safe to share between threads.
class Catenary {
 public:
  /// Solves the catenary. Returns kOk and fills `out`, or an error and leaves `out` untouched.
  /// Never throws. Cost: a fitted start and at most one Halley step (about 40 ns).
  static CatenaryError Solve(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world,
                             double length_m, Catenary* out);

  /// As Solve(), but throws std::invalid_argument naming the problem.
  static Catenary SolveOrThrow(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world,
                               double length_m);

  const Eigen::Vector3d& p1_world() const { return p1_; }
  const Eigen::Vector3d& p2_world() const { return p2_; }
  double length_m() const { return length_; }
  /// Horizontal distance dh between the mounts.
  double horizontal_span_m() const { return span_; }
  /// Unit horizontal direction from p1 to p2 (the x axis if dh = 0).
  const Eigen::Vector3d& horizontal_direction() const { return e_u_; }
  bool is_vertical() const { return vertical_; }

  /// Catenary parameters of z(u) = a·cosh((u − b)/a) + c; a = 0 for a vertical rope.
  double a() const { return a_; }
  double b() const { return b_; }
  double c() const { return z_vertex_ - a_; }
  /// Height of the curve's vertex (u = b); it lies outside [0, dh] when a mount is lowest.
  double vertex_height_m() const { return z_vertex_; }

  /// Rope height at horizontal coordinate u (u may lie outside [0, dh]: the analytic extension).
  /// Precondition: !is_vertical().
  double HeightAt(double u_m) const;
  /// dz/du at u. Precondition: !is_vertical().
  double SlopeAt(double u_m) const;
  /// The u where the slope equals `slope` (the analytic tangency point, possibly outside
  /// [0, dh]). Precondition: !is_vertical().
  double UWithSlope(double slope) const;
  /// Height of the analytic curve where its slope is `slope`, without evaluating cosh.
  double HeightWithSlope(double slope) const;
  /// The analytic curve's point (u, height) whose outward normal is the unit (n_u, n_w) with
  /// n_w < 0, i.e. where the slope is −n_u/n_w: UWithSlope and HeightWithSlope with one log and
  /// no square root. Precondition: !is_vertical(), n_u² + n_w² = 1, n_w < 0.
  Eigen::Vector2d PointWithNormal(double n_u, double n_w) const;
  /// World point at horizontal coordinate u.
  Eigen::Vector3d PointAt(double u_m) const;

  /// The lowest point of the rope: the vertex if it lies within the span, else the lower mount.
  Eigen::Vector3d LowestPoint() const;
  /// Arc length of the rope between horizontal coordinates u0 <= u1 (equals L over [0, dh]).
  double ArcLength(double u0_m, double u1_m) const;
  /// Sag: the largest vertical distance between the chord p1–p2 and the rope. For vertically
  /// aligned mounts it is still the catenary's at the span dh > 0, and for dh = 0 its limit: the
  /// depth (L + |dz|)/2 of the lowest point below the upper mount. The sag tends to that limit
  /// only like 1/ln(1/dh) (L = 1.2 m, dz = 0.6 m: 0.835 m at dh = 1e-9·L, 0.8965 m at the
  /// smallest positive double, 0.9 m at dh = 0), and a steep chord makes it ill-conditioned: a
  /// vertical distance to a chord of slope dz/dh amplifies horizontal errors by that slope.
  double Sag() const;
  /// `n >= 2` points along the rope from p1 to p2, equally spaced in arc length; for a vertical
  /// rope they run down from p1 to the lowest point and up to p2.
  std::vector<Eigen::Vector3d> Sample(int n) const;
  /// Writes the point at arc length s ∈ [0, L] from p1.
  Eigen::Vector3d PointAtArcLength(double s_m) const;

 private:
  Eigen::Vector3d p1_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d p2_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d e_u_ = Eigen::Vector3d::UnitX();
  double length_ = 0;
  double span_ = 0;
  double a_ = 0;
  double b_ = 0;
  double z_vertex_ = 0;
  bool vertical_ = false;
};

/// Solves sinh(A)/A = 1 + rho for A > 0, given rho = r − 1 > 0 computed without cancellation.
/// Exposed for tests and benchmarks.
double SolveSinhcRatio(double rho);

}  // namespace tetherplan
