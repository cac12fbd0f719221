#pragma once
// The execution monitor's view of the flown rope: its clearance, how far it swung from the
// static catenary the planner assumes, and whether it left the V body the plan was certified
// with.

#include "core/geometry/body.h"
#include "core/geometry/formation.h"
#include "core/world/scene.h"

#include <Eigen/Core>

#include <array>
#include <limits>
#include <vector>

namespace tetherplan {

/// One monitored sample of the rope (m; NaN where it cannot be computed, e.g. a taut rope).
struct RopeSample {
  /// Scene::RopeClearance of the links as capsules and of the UAV spheres: exact whenever it
  /// is at most the monitor's exact_below_m, else a lower bound above it (see RopeMonitor).
  double clearance_m = 0;
  double uav_clearance_m = 0;
  /// Largest distance of a node from the static catenary between the same mounts.
  double deviation_m = 0;
  /// Largest distance of a node outside the certified body of the planned formation (0 inside).
  double outside_body_m = 0;
  /// |force| (N) of the rope on UAV1 and UAV2 (0 for the static rope, which exerts none).
  std::array<double, 2> tension_n{{0, 0}};
};

/// The worst of the samples of a run (NaN samples are skipped).
struct RopeSummary {
  double clearance_min_m = std::numeric_limits<double>::infinity();
  double uav_clearance_min_m = std::numeric_limits<double>::infinity();
  int rope_collisions = 0;  ///< samples with clearance_m <= 0
  int uav_collisions = 0;   ///< samples with uav_clearance_m <= 0
  double deviation_max_m = 0;
  double outside_body_max_m = 0;
  int outside_body_samples = 0;  ///< samples with a node outside the certified body
  std::array<double, 2> tension_max_n{{0, 0}};
  /// Samples whose clearances were queried with FCL (the others were bounded; see RopeMonitor).
  int clearance_queries = 0;

  bool left_body() const { return outside_body_samples > 0; }
  void Add(const RopeSample& sample);
};

/// N points of the static catenary between p1 and p2 (length_m), equally spaced in arc length;
/// the straight segment when the rope cannot hang (taut). n >= 2.
std::vector<Eigen::Vector3d> StaticRopeNodes(const Eigen::Vector3d& p1_world,
                                             const Eigen::Vector3d& p2_world, double length_m,
                                             int n);

/// Checks rope samples in `scene` against the body of `scene` grown by certified_margin_m (the
/// tracking margin the trajectories were certified with). Keeps a reference to `scene`.
/// Thread-compatible (one per thread).
///
/// The clearances cost one FCL query each (most of a sample); the monitor saves them where they
/// cannot matter. When no node has moved by more than δ since the last sample that queried FCL,
/// every point of every link has moved by at most δ (a link's points are convex combinations of
/// its nodes), so the clearances are at least the queried ones minus δ, and a rope that stayed
/// that clear cannot have entered a closed obstacle either. While both bounds stay above
/// exact_below_m the sample reports them instead of querying: a reported clearance at or below
/// exact_below_m is always exact, one above it is a lower bound above exact_below_m.
class RopeMonitor {
 public:
  /// The default exact_below_m (m): far more than any tracking margin or rope swing per sample.
  static constexpr double kDefaultExactBelow_m = 0.2;

  /// exact_below_m in [0, +inf]: +inf queries FCL at every sample.
  /// @throws std::invalid_argument unless certified_margin_m >= 0, rope_radius_m >= 0 and
  ///         exact_below_m >= 0.
  RopeMonitor(const Scene& scene, double certified_margin_m, double rope_radius_m,
              double exact_below_m = kDefaultExactBelow_m);

  /// The sample of the rope through `nodes_world` (first and last at the UAVs) while the plan
  /// is at formation `planned`.
  RopeSample Sample(const std::vector<Eigen::Vector3d>& nodes_world, const FormationState& planned);

  /// Samples that queried FCL for the clearances (the others reported bounds).
  int exact_queries() const { return exact_queries_; }

 private:
  // The clearances of the rope through `nodes_world`: queried, or bounded from the last query.
  Scene::RopeClearanceResult Clearances(const std::vector<Eigen::Vector3d>& nodes_world);

  const Scene& scene_;
  BodyBuilder certified_body_;
  double rope_radius_m_;
  double exact_below_m_;
  // The nodes and the result of the last FCL query.
  std::vector<Eigen::Vector3d> queried_nodes_;
  Scene::RopeClearanceResult queried_{0, 0};
  int exact_queries_ = 0;
  std::vector<Eigen::Vector3d> catenary_;  // scratch: the static rope, finely sampled
};

}  // namespace tetherplan
