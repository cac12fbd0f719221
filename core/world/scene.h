#pragma once
// A loaded scenario: obstacles in FCL, the V-body builder, and the state validity check.

#include "core/geometry/body.h"
#include "core/geometry/formation.h"
#include "core/geometry/triangle_mesh.h"
#include "core/world/scenario.h"
#include "core/world/state_rule.h"

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace tetherplan {

class Scene;

/// What loading did to one obstacle's mesh (Scene::obstacle_report).
struct ObstacleReport {
  std::size_t triangles_read = 0;     ///< triangles in its mesh file
  std::size_t triangles_dropped = 0;  ///< degenerate once placed (IsDegenerate), so removed
  std::size_t vertices_welded = 0;    ///< file vertices merged into one at the same position
  /// Triangles of its collision geometry: the sanitised mesh with its flat regions merged
  /// (MergeCoplanarTriangles), what Check, Clearance and RopeClearance query.
  std::size_t collision_triangles = 0;
};

/// Per-thread working memory for Scene::Check: the body's collision geometry, refitted in place
/// for every state so that a check allocates nothing. Not thread-safe; use one per thread.
class CollisionScratch {
 public:
  explicit CollisionScratch(const Scene& scene);
  ~CollisionScratch();
  CollisionScratch(const CollisionScratch&) = delete;
  CollisionScratch& operator=(const CollisionScratch&) = delete;

  /// How many states went through Scene::Check with this scratch.
  long checks() const { return checks_; }

 private:
  friend class Scene;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long checks_ = 0;
};

/// Immutable after construction; Check() is thread-safe given one CollisionScratch per thread.
class Scene {
 public:
  /// Validates `scenario` and loads its meshes, each file once however many obstacles name it,
  /// sanitised (LoadTriangleMesh welds; each placed mesh loses its degenerate triangles,
  /// obstacle_report says how many). Throws ScenarioError naming the obstacle and the file on
  /// failure, or when a placed mesh leaves the coordinate range or has no triangle left, or the
  /// scene exceeds a cap of `limits` (triangles counted as read from the files).
  explicit Scene(Scenario scenario, const LoadLimits& limits = {});
  /// LoadScenario(path, limits) then the scene (the scenario is validated once, at load).
  static std::shared_ptr<const Scene> Load(const std::string& path, const LoadLimits& limits = {});
  /// Load with `overrides` of the file's values (LoadScenario, ScenarioOverride) and, when
  /// given, `checker` instead of the scenario's `checker` key.
  static std::shared_ptr<const Scene> Load(const std::string& path, const LoadLimits& limits,
                                           const std::vector<ScenarioOverride>& overrides,
                                           std::optional<Checker> checker = std::nullopt);
  /// Load with `checker` instead of the scenario's `checker` key.
  static std::shared_ptr<const Scene> Load(const std::string& path, const LoadLimits& limits,
                                           Checker checker);
  ~Scene();

  /// This scene with every margin of its V body grown by `margin_m` (WithTrackingMargin), the
  /// loaded obstacles and their BVH shared, not re-read. Plan in it, fly in this one, and about
  /// margin_m is left for tracking errors. Throws std::invalid_argument unless margin_m is
  /// finite and >= 0 (and the grown body valid).
  std::shared_ptr<const Scene> WithMargin(double margin_m) const;

  const Scenario& scenario() const { return scenario_; }
  const BodyBuilder& body() const { return body_; }
  /// Obstacle meshes in the world frame, in scenario order, sanitised but not merged: the
  /// collision geometry is the same surface with each flat region in fewer triangles
  /// (MergeCoplanarTriangles; ObstacleReport::collision_triangles).
  const std::vector<TriangleMesh>& obstacle_meshes() const;
  /// Whether obstacle i is closed (and so also tested for the body lying inside it).
  bool obstacle_is_closed(int i) const;
  /// What loading obstacle i read, welded and dropped; obstacle_meshes()[i] holds the rest.
  const ObstacleReport& obstacle_report(int i) const;

  /// Decides a state: bounds, limits, rope, then one collide of the V body against all
  /// obstacles (touching is a collision), by the scenario's `checker`: kSat searches the
  /// triangles whose boxes overlap the body's box (TriangleBvh, built at load) and decides each
  /// with BodyTriangleSat, exact and bounded in time; kFcl runs FCL's OBB traversal with libccd.
  /// Then (for closed obstacles) whether the body lies inside one.
  StateRule Check(const FormationState& state, CollisionScratch* scratch) const;
  /// Convenience form that allocates its own scratch (slower).
  StateRule Check(const FormationState& state) const;
  /// Decides the formation two UAV positions (world frame, m) make: kNonFinite unless both are
  /// finite, kDistanceBelowMin when they are within kCoincidentUavsM (no formation state exists
  /// there), else Check(Compose(p1, p2)). `state`, if given, receives Compose(p1, p2) when it
  /// exists. The one classification of flown positions (flight plan check, execution monitor).
  StateRule CheckUavs(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world,
                      CollisionScratch* scratch, FormationState* state = nullptr) const;
  /// UAVs closer than this (m) are taken to coincide.
  static constexpr double kCoincidentUavsM = 1e-9;
  /// Every rule of Check() but the obstacles: finite, bounds, d and θ limits, slack rope.
  /// Cheap (no collision query); not counted in CollisionScratch::checks().
  StateRule CheckRules(const FormationState& state) const;
  /// Check() of the V body grown by `margin_m` ≥ 0 (BodyBuilder::Vertices): kValid certifies
  /// that nothing within margin_m (m) of the state's body touches or lies inside an obstacle,
  /// so any body wholly within that distance is collision-free too. Costs one collide, with the
  /// same checker as Check().
  StateRule CheckWithMargin(const FormationState& state, double margin_m,
                            CollisionScratch* scratch) const;

  /// Minimum distance (m) between the V body of `state` and the obstacles (fcl::distance on
  /// the geometry Check uses; the bounds are not obstacles). 0 or negative when the body
  /// touches an obstacle, minus the distance to its surface when the body lies wholly inside a
  /// closed obstacle, +inf without obstacles, NaN when the body cannot be built (non-finite
  /// state, taut rope). Never throws; thread-safe given one scratch per thread.
  double Clearance(const FormationState& state, CollisionScratch* scratch) const;

  // ---- The flown rope (execution monitor) ----
  /// Clearances of a rope and its two UAVs against the obstacles.
  struct RopeClearanceResult {
    double rope_m;  ///< min fcl::distance of the links as capsules of the rope radius
    double uavs_m;  ///< min fcl::distance of spheres of uav_radius at the first and last node
  };
  /// Clearances (m) of the rope through `nodes_world` (>= 2 points, the first and last at the
  /// UAVs), each link a capsule of rope_radius_m >= 0, and of the UAV spheres: as Clearance, 0 or
  /// negative when touching, minus the distance when lying wholly inside a closed obstacle, +inf
  /// without obstacles, NaN for a non-finite node. Never throws for finite input; thread-safe.
  RopeClearanceResult RopeClearance(const std::vector<Eigen::Vector3d>& nodes_world,
                                    double rope_radius_m) const;

  /// Opaque FCL data of the obstacles, shared by the scenes WithMargin makes.
  struct Collision;

 private:
  friend class CollisionScratch;
  struct Validated {};  // tags a scenario that was validated already
  // Loads the obstacles under `limits` unless `collision` is given.
  Scene(Validated, Scenario scenario, std::shared_ptr<const Collision> collision,
        const LoadLimits& limits = {});

  Scenario scenario_;
  BodyBuilder body_;
  std::shared_ptr<const Collision> collision_;
  std::shared_ptr<const std::vector<int>> body_faces_;  // fcl::Convex face encoding
};

}  // namespace tetherplan
