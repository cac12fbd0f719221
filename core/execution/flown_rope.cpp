#include "core/execution/flown_rope.h"

#include "core/execution/rope_monitor.h"

namespace tetherplan {

const char* ToString(RopeModel model) {
  return model == RopeModel::kDynamic ? "dynamic" : "static";
}

FlownRope::FlownRope(RopeModel model, const RopeOptions& options, double length_m,
                     double mass_kg_per_m, double g_mps2, const Eigen::Vector3d& p1_world,
                     const Eigen::Vector3d& p2_world)
    : nodes_(options.nodes), length_m_(length_m) {
  ValidateRopeOptions(options);
  if (model == RopeModel::kDynamic) {
    dynamics_.emplace(p1_world, p2_world, length_m, mass_kg_per_m, g_mps2, options);
  }
}

void FlownRope::Step(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world,
                     double dt_s) {
  if (dynamics_) dynamics_->Step(p1_world, p2_world, dt_s);
}

Eigen::Vector3d FlownRope::MountForce(int end) const {
  return dynamics_ ? dynamics_->mount_force_n(end) : Eigen::Vector3d::Zero();
}

std::vector<Eigen::Vector3d> FlownRope::Nodes(const Eigen::Vector3d& p1_world,
                                              const Eigen::Vector3d& p2_world) const {
  if (dynamics_) return dynamics_->nodes_world();
  return StaticRopeNodes(p1_world, p2_world, length_m_, nodes_);
}

}  // namespace tetherplan
