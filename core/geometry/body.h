#pragma once
// The dynamic V body: one closed convex mesh per formation state that encloses both UAVs and
// the whole rope, so that a single collision query decides whether the state is free.

#include "core/geometry/catenary.h"
#include "core/geometry/formation.h"
#include "core/util/validation.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace tetherplan {

/// Upper bound on BodyParams::directions.
constexpr int kMaxDirections = 256;

/// Margins of the body. All lengths in metres.
struct BodyParams {
  /// Collision radius of each quadrotor; the body contains a sphere of it around each UAV.
  double uav_radius_m = 0.08;
  /// How far each mount is pushed outward horizontally (the seed's P_left / P_right).
  double horizontal_offset_m = 0.05;
  /// Extrusion across the formation plane. The effective thickness is
  /// max(thickness, 2·uav_radius) so that the UAV spheres fit.
  double thickness_m = 0.1;
  /// Extra depth below the rope.
  double vertical_margin_m = 0.03;
  /// Support directions K of the in-plane polygon: a multiple of 4 in [8, kMaxDirections].
  /// They are spaced evenly and include the UAV line and its normals. The polygon's area over
  /// the exact hull is stated in BodyBuilder's comment.
  int directions = 24;
};

/// Throws (std::invalid_argument unless `v` says otherwise) naming the field unless the UAV
/// radius and thickness lie in [range::kMinLengthM, range::kMaxLengthM], the margins in
/// [0, range::kMaxLengthM], and directions is a multiple of 4 in [8, kMaxDirections].
void ValidateBodyParams(const BodyParams& params, const Validation& v = Validation("BodyParams::"));

/// The seed paper's V construction in the formation plane, for comparison and figures. In-plane
/// coordinates (u, w): u horizontal along the formation heading from the centre (UAV1 at
/// u = +dh/2), w vertical. The tangent lines from P_left and P_right touch the rope at
/// tangent_left / tangent_right (solved by Newton) and meet at P_intersect.
struct SeedVProfile {
  Eigen::Vector2d lower, inner_left, inner_right, left, right;
  Eigen::Vector2d tangent_left, tangent_right, intersect;
  /// Area of the polygon left, inner_left, inner_right, right, intersect (m²).
  double area_m2 = 0;
};

/// A closed, outward-oriented triangle mesh (world frame).
struct BodyMesh {
  std::vector<Eigen::Vector3d> vertices_world;
  std::vector<Eigen::Vector3i> triangles;
};

/// Builds V bodies for one rope and one set of margins. The mesh topology is the same for every
/// state (2K vertices, 4K − 4 triangles), so collision structures can be refitted in place.
///
/// The in-plane profile is the intersection of K support half-planes of: a disc of uav_radius
/// around each UAV, the seed's offset mounts P_left / P_right, and the rope swept down by
/// vertical_margin. Each support value is analytic — the rope's tangency point for a direction
/// is u = b + a·asinh(slope) — so the polygon circumscribes the exact convex hull of those parts.
///
/// Its area can exceed that hull's by far more than the (K/π)·tan(π/K) of a circumscribed disc:
/// the hull's straight edges (from a UAV disc or offset mount down to the rope) have normals
/// between support directions, and the corner beyond an edge of length ℓ adds up to
/// ℓ²·tan(π/K)/4. With the default params (K = 24) and L = 1.2 m, over 5 000 random states the
/// area is at most 1.14× the hull's (median 1.03×) for d ∈ [0.3, 1.1] m and |θ| ≤ 60°, 1.20×
/// (1.04×) for |θ| ≤ 85°, and 1.36× (1.05×) for d down to 0.05·L, where the hull is narrow
/// (tests/core/geometry/test_body.cpp, InPlaneAreaOverHullWithinTheStatedBound).
/// Const methods are thread-safe.
class BodyBuilder {
 public:
  /// Throws std::invalid_argument on invalid params or rope length.
  BodyBuilder(const BodyParams& params, double rope_length_m);

  const BodyParams& params() const { return params_; }
  double rope_length_m() const { return rope_length_; }
  int vertex_count() const { return 2 * params_.directions; }
  int triangle_count() const { return 4 * params_.directions - 4; }
  /// The fixed triangle list, shared by every state.
  const std::vector<Eigen::Vector3i>& triangles() const { return triangles_; }
  /// Half-thickness of the extrusion across the formation plane.
  double half_thickness_m() const { return half_thickness_; }

  /// Writes the in-plane polygon (K vertices, counter-clockwise in (u, w)) for `state`.
  /// Returns kOk or why the rope cannot hang (kTaut when d ≥ L, kOutOfDomain unless d > 0 and
  /// |θ| ≤ π/2); never throws, never allocates. `profile_uw` must hold directions() entries.
  /// With `grow_m` > 0 every support line moves out by grow_m, so the polygon contains every
  /// point within grow_m of the ungrown one.
  CatenaryError Profile(const FormationState& state, Eigen::Vector2d* profile_uw,
                        double grow_m = 0) const;

  /// Writes the K support values (m) of the in-plane polygon for `state`, grown by grow_m: the
  /// polygon of Profile(state, ·, grow_m) is {q : SupportNormal(k, θ)·q ≤ support_m[k] ∀k}.
  /// Same errors as Profile(); never throws, never allocates.
  CatenaryError Supports(const FormationState& state, double* support_m, double grow_m = 0) const;
  /// Vertices() from support values of Supports(state, ·) (ungrown), grown by grow_m: lets a
  /// caller that needs both pay for the rope once.
  void VerticesFromSupports(const FormationState& state, const double* support_m, double grow_m,
                            Eigen::Vector3d* vertices_world) const;
  /// An upper bound on the support value max{m·q : q in the polygon of `support_m`} (m) of the
  /// in-plane polygon of Supports(state, support_m, ·) grown by grow_m, in any direction m (of
  /// any length), given as m_turned = Rotation2D(−θ)·m. Writing m = α·n_i + β·n_(i+1) with
  /// α, β ≥ 0 over the two support normals around it, every point q of the polygon has
  /// n_i·q ≤ h_i and n_(i+1)·q ≤ h_(i+1), so m·q ≤ α·h_i + β·h_(i+1): the bound holds whatever
  /// the support values, and is exact when they are those of a convex set (the two lines then
  /// meet at a vertex of the polygon). `cone` is a guess of i, updated to it (a walk of at most
  /// K steps from the guess). Never throws, never allocates.
  double SupportBound(const double* support_m, double grow_m, const Eigen::Vector2d& m_turned,
                      int* cone) const;
  /// Unit normal k of the in-plane support lines, in (u, w), for elevation theta_rad.
  Eigen::Vector2d SupportNormal(int k, double theta_rad) const {
    return Eigen::Rotation2Dd(theta_rad) * normals_[k];
  }

  /// Writes the 2K mesh vertices for `state` (world frame): never throws, never allocates.
  /// `vertices_world` must hold vertex_count() entries. `grow_m` ≥ 0 grows the profile as in
  /// Profile() and the half-thickness by the same amount: the grown body contains every point
  /// within grow_m (m) of the body.
  CatenaryError Vertices(const FormationState& state, Eigen::Vector3d* vertices_world,
                         double grow_m = 0) const;

  /// The whole mesh; throws std::invalid_argument when the rope cannot hang.
  BodyMesh Mesh(const FormationState& state) const;

  /// The seed's V profile for `state`; throws std::invalid_argument when the rope cannot hang.
  SeedVProfile SeedV(const FormationState& state) const;

 private:
  // The K support normals turned by theta_rad (SupportNormal(k, theta_rad), to the bit).
  void TurnNormals(double theta_rad, Eigen::Vector2d* normals) const;
  // Supports(), also writing the turned normals it used (TurnNormals of the state's θ).
  CatenaryError TurnedSupports(const FormationState& state, Eigen::Vector2d* normals,
                               double* support_m, double grow_m = 0) const;
  // Profile and vertices from the turned normals and the support values.
  void ProfileFromSupports(const Eigen::Vector2d* normals, const double* support_m, double grow_m,
                           Eigen::Vector2d* profile_uw) const;
  void VerticesFromTurned(const FormationState& state, const Eigen::Vector2d* normals,
                          const double* support_m, double grow_m,
                          Eigen::Vector3d* vertices_world) const;

  BodyParams params_;
  double rope_length_;
  double half_thickness_;
  std::vector<Eigen::Vector2d> normals_;  // unit support directions, counter-clockwise
  double sin_step_;                       // sin of the angle between consecutive normals
  std::vector<Eigen::Vector3i> triangles_;
};

/// Area of a simple polygon (m², positive when counter-clockwise).
double PolygonArea(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace tetherplan
