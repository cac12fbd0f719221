#pragma once
// The rope as the simulation flies it: today's static catenary (massless, no force on the UAVs)
// or the lumped-mass RopeDynamics that swings and pulls.

#include "core/execution/rope_dynamics.h"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace tetherplan {

/// Which rope Simulate flies.
enum class RopeModel {
  kStatic,   ///< massless catenary between the actual UAV positions; no force on the UAVs
  kDynamic,  ///< RopeDynamics between the UAVs; its mount forces act on them
};

/// "static" / "dynamic".
const char* ToString(RopeModel model);

class FlownRope {
 public:
  /// The rope of `model` at rest between p1 and p2 (world, m). For kDynamic, as RopeDynamics
  /// (throws std::invalid_argument when it cannot hang); kStatic validates nothing but options.
  FlownRope(RopeModel model, const RopeOptions& options, double length_m, double mass_kg_per_m,
            double g_mps2, const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world);

  RopeModel model() const { return dynamics_ ? RopeModel::kDynamic : RopeModel::kStatic; }
  /// Advances the dynamic rope by dt_s with the mounts moving to p1, p2; nothing when static.
  void Step(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world, double dt_s);
  /// The force (N, world) on UAV `end` (0 or 1): RopeDynamics::mount_force_n, zero when static.
  Eigen::Vector3d MountForce(int end) const;
  /// options.nodes points along the rope from UAV1 to UAV2: the dynamic rope's nodes, or the
  /// static catenary between p1 and p2 (StaticRopeNodes).
  std::vector<Eigen::Vector3d> Nodes(const Eigen::Vector3d& p1_world,
                                     const Eigen::Vector3d& p2_world) const;
  /// The dynamic rope; nullptr when static.
  const RopeDynamics* dynamics() const { return dynamics_ ? &*dynamics_ : nullptr; }

 private:
  int nodes_;
  double length_m_;
  std::optional<RopeDynamics> dynamics_;
};

}  // namespace tetherplan
