#pragma once
// Straight-line motions between formation states: how finely to sample them, and a checker
// that decides all samples of a motion with few collision queries.

#include "core/geometry/formation.h"
#include "core/geometry/formation_segment.h"
#include "core/world/scene.h"

#include <Eigen/Core>

#include <limits>
#include <vector>

namespace tetherplan {

/// Decides the motion a → b sampled at Interpolate(a, b, k/n), k = 1..n with
/// n = SegmentCount(a, b, L, resolution_m), exactly as Scene::CheckWithMargin(sample,
/// clearance_m) on every sample would — with far fewer collision queries. A query of the body
/// grown by a margin G at one sample (the anchor) certifies every other sample whose own grown
/// body (grown by clearance_m) lies inside the anchor's: the anchor's grown body is
/// collision-free, so theirs is too. Containment is tested on the sample's support values against
/// the anchor's support lines (both bodies are convex), without building the sample's body. The
/// other rules hold along the motion because they hold at both ends and each is convex in the
/// state. In free space one grown query replaces most of a 0.2 m tree extension of 20 plain checks.
///
/// With clearance_m > 0 a sample is valid only when it keeps that clearance
/// (Scene::CheckWithMargin): with half the resolution, no body between two samples can touch an
/// obstacle either (each UAV or rope point moves at most the resolution from one to the next).
///
/// The start `a` is not checked (as OMPL's motion validators assume it valid). Owns a
/// CollisionScratch: use one per thread. The Scene must outlive it.
class MotionChecker {
 public:
  /// Throws std::invalid_argument unless resolution_m is finite and > 0 and clearance_m is
  /// finite and ≥ 0.
  MotionChecker(const Scene& scene, double resolution_m, double clearance_m = 0);

  /// Motions that end exactly at `state` (a planning start or goal: a planner may check a motion
  /// toward either) need only a valid end, without the clearance, so that an endpoint close to
  /// an obstacle stays reachable. May be called for several states.
  void ExemptEnd(const FormationState& state);

  struct Verdict {
    int samples = 0;                     ///< n
    int first_invalid = 0;               ///< 0 when every sample is valid, else k in 1..n
    StateRule rule = StateRule::kValid;  ///< the rule sample first_invalid breaks
  };

  /// The first invalid sample along the motion, in order from a.
  Verdict FirstInvalid(const FormationState& a, const FormationState& b);

  /// Whether every sample is valid. Checks b first, which alone rejects most failing tree
  /// extensions, then the rest in any order.
  bool IsValid(const FormationState& a, const FormationState& b);

  /// Collision queries made so far (plain and grown).
  long queries() const { return scratch_.checks(); }
  /// Samples decided so far without a query of their own.
  long certified() const { return certified_; }

 private:
  void Begin(const FormationState& a, const FormationState& b);
  FormationState Sample(int k) const;
  double ClearanceFor(int k) const;
  /// The first invalid sample in [lo, hi] (0 when none), `ordered`: the lowest such index.
  int Decide(int lo, int hi, bool ordered, bool may_grow, StateRule* rule);
  /// Makes sample `mid` the anchor the overhangs are measured against; false without a body.
  bool SetAnchor(int mid);
  /// An upper bound (exact up to rounding) on the least margin g ≥ 0 such that sample k's body,
  /// grown by its clearance, lies in the anchor's body grown by g (support lines pushed out by
  /// g, thickness by g on each side), from the sample's support values alone; +inf without a
  /// body.
  double Overhang(int k);

  const Scene& scene_;
  double resolution_m_;
  double clearance_m_;
  CollisionScratch scratch_;
  long certified_ = 0;
  // The motion being decided and two vertex buffers (allocated once).
  FormationState a_, b_;
  int n_ = 0;
  std::vector<FormationState> exempt_;
  bool end_exempt_ = false;
  std::vector<double> anchor_support_;  // ungrown
  std::vector<Eigen::Vector2d> anchor_normal_;
  Eigen::Vector3d anchor_centre_ = Eigen::Vector3d::Zero();
  double anchor_yaw_ = 0, anchor_theta_ = 0;
  double anchor_cos_yaw_ = 1, anchor_sin_yaw_ = 0;
  std::vector<double> probe_support_;  // a sample's support values
};

}  // namespace tetherplan
