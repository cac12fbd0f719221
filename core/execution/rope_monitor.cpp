#include "core/execution/rope_monitor.h"

#include "core/geometry/body_distance.h"
#include "core/geometry/catenary.h"
#include "core/util/validation.h"
#include "core/world/scenario.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tetherplan {
namespace {

// The static catenary is compared as a polyline of this many segments per rope link: its chords
// then depart from the curve by far less than a micrometre for the shipped ropes.
constexpr int kCatenarySegmentsPerLink = 4;

double DistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (p - a - t * ab).norm();
}

}  // namespace

std::vector<Eigen::Vector3d> StaticRopeNodes(const Eigen::Vector3d& p1_world,
                                             const Eigen::Vector3d& p2_world, double length_m,
                                             int n) {
  Catenary rope;
  if (Catenary::Solve(p1_world, p2_world, length_m, &rope) == CatenaryError::kOk) {
    return rope.Sample(n);
  }
  std::vector<Eigen::Vector3d> nodes(n);
  for (int i = 0; i < n; ++i) {
    nodes[i] = p1_world + (static_cast<double>(i) / (n - 1)) * (p2_world - p1_world);
  }
  return nodes;
}

void RopeSummary::Add(const RopeSample& s) {
  // std::fmin / fmax skip a NaN operand.
  clearance_min_m = std::fmin(clearance_min_m, s.clearance_m);
  uav_clearance_min_m = std::fmin(uav_clearance_min_m, s.uav_clearance_m);
  if (s.clearance_m <= 0) ++rope_collisions;
  if (s.uav_clearance_m <= 0) ++uav_collisions;
  deviation_max_m = std::fmax(deviation_max_m, s.deviation_m);
  outside_body_max_m = std::fmax(outside_body_max_m, s.outside_body_m);
  if (s.outside_body_m > 0) ++outside_body_samples;
  for (int e = 0; e < 2; ++e) tension_max_n[e] = std::fmax(tension_max_n[e], s.tension_n[e]);
}

RopeMonitor::RopeMonitor(const Scene& scene, double certified_margin_m, double rope_radius_m,
                         double exact_below_m)
    : scene_(scene),
      certified_body_(WithTrackingMargin(scene.scenario(), certified_margin_m).body,
                      scene.scenario().rope_length_m),
      rope_radius_m_(rope_radius_m),
      exact_below_m_(exact_below_m) {
  const Validation v("RopeMonitor::");
  v.NonNegative(rope_radius_m, "rope_radius_m");
  v.InRange(exact_below_m, 0.0, std::numeric_limits<double>::infinity(), "exact_below_m");
}

Scene::RopeClearanceResult RopeMonitor::Clearances(
    const std::vector<Eigen::Vector3d>& nodes_world) {
  if (queried_nodes_.size() == nodes_world.size()) {
    const size_t last = nodes_world.size() - 1;
    const double uav_shift = std::max((nodes_world[0] - queried_nodes_[0]).norm(),
                                      (nodes_world[last] - queried_nodes_[last]).norm());
    double rope_shift = uav_shift;
    for (size_t i = 1; i < last; ++i) {
      rope_shift = std::max(rope_shift, (nodes_world[i] - queried_nodes_[i]).norm());
    }
    // NaN (a non-finite node or query) fails the comparisons and queries again.
    const Scene::RopeClearanceResult bound{queried_.rope_m - rope_shift,
                                           queried_.uavs_m - uav_shift};
    if (bound.rope_m > exact_below_m_ && bound.uavs_m > exact_below_m_) return bound;
  }
  ++exact_queries_;
  queried_ = scene_.RopeClearance(nodes_world, rope_radius_m_);
  queried_nodes_ = nodes_world;
  return queried_;
}

RopeSample RopeMonitor::Sample(const std::vector<Eigen::Vector3d>& nodes_world,
                               const FormationState& planned) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  RopeSample s;
  const Scene::RopeClearanceResult clearance = Clearances(nodes_world);
  s.clearance_m = clearance.rope_m;
  s.uav_clearance_m = clearance.uavs_m;
  const int n = static_cast<int>(nodes_world.size());
  s.outside_body_m = MaxDistanceOutsideBody(certified_body_, planned, nodes_world.data(), n);
  Catenary rope;
  if (Catenary::Solve(nodes_world.front(), nodes_world.back(), scene_.scenario().rope_length_m,
                      &rope) != CatenaryError::kOk) {
    s.deviation_m = kNaN;
    return s;
  }
  const int segments = kCatenarySegmentsPerLink * (n - 1);
  catenary_.resize(segments + 1);
  for (int j = 0; j <= segments; ++j) {
    catenary_[j] = rope.PointAtArcLength(rope.length_m() * j / segments);
  }
  double worst = 0;
  for (const Eigen::Vector3d& p : nodes_world) {
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j < segments; ++j) {
      best = std::min(best, DistanceToSegment(p, catenary_[j], catenary_[j + 1]));
    }
    worst = std::max(worst, best);
  }
  s.deviation_m = worst;
  return s;
}

}  // namespace tetherplan
