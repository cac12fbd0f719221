#pragma once
// The formation space as OMPL sees it: R³ (centre) × SO(2) (yaw) × R² (d, theta), its metric,
// its locally seeded samplers and the conversion of states. Internal to core/planning (it
// exposes OMPL types); code above the planning layer uses formation_planner.h.

#include "core/geometry/formation.h"
#include "core/world/scenario.h"

#include <ompl/base/State.h>
#include <ompl/base/StateSpace.h>

#include <Eigen/Core>

#include <atomic>
#include <cmath>
#include <cstdint>

namespace tetherplan {

/// What the formation space is built from.
struct SpaceParams {
  Eigen::Vector3d bounds_min, bounds_max;  ///< box of the formation centre (m)
  FormationLimits limits;
  double rope_length_m = 1;
  double resolution_m = 0.01;    ///< largest UAV / rope displacement between checked states
  std::uint32_t seed = 1;        ///< the request seed; each sampler draws its own stream of it
  double distance_weight = 0.5;  ///< DistanceWeight(limits, rope_length_m)
};

/// The space of `scenario` checked at `resolution_m`, its samplers seeded from `seed`.
SpaceParams SpaceParamsFor(const Scenario& scenario, double resolution_m, std::uint32_t seed);

/// Weight of d in the metric (m of motion per m of d): a change of d moves each UAV by |Δd|/2
/// and the rope's lowest point by the change of its sag, whose mean rate over the allowed d
/// range is added — for L = 1.2 m over d ∈ [0.3, 1.1] m, 0.43, so 0.93 in all.
double DistanceWeight(const FormationLimits& limits, double rope_length_m);

/// Mixes a request seed and a stream index into a 32-bit seed (splitmix64 finaliser), so that
/// every random stream of one request is seeded locally and apart from the others.
std::uint32_t MixSeed(std::uint32_t seed, std::uint32_t stream);

/// The metric of FormationSpace from the differences of two states' components (m, rad):
///   |Δc| + half_dmax (|Δψ| + |Δθ|) + distance_weight |Δd|,
/// `turn` being the shorter-arc |Δψ| (AngleDistance). The one formula of the metric, inline so
/// that every caller (FormationSpace::distance, FlatNearest's scan) rounds alike.
struct FormationMetric {
  double half_dmax = 0.5;        ///< d_max / 2 (m per rad)
  double distance_weight = 0.5;  ///< SpaceParams::distance_weight
  double Distance(double dx, double dy, double dz, double turn, double dd, double dtheta) const {
    return std::sqrt(dx * dx + dy * dy + dz * dz) + half_dmax * (turn + std::abs(dtheta)) +
           distance_weight * std::abs(dd);
  }
};

/// A state of FormationSpace as [x, y, z, yaw, d, theta] (yaw as OMPL stores it, in [−π, π]).
FormationState FromOmpl(const ompl::base::State* state);
/// Writes `s` into a state of FormationSpace (yaw wrapped to (−π, π]).
void ToOmpl(const FormationState& s, ompl::base::State* state);

/// R³ × SO(2) × R² with a metric in metres of UAV and rope motion:
///   |Δc| + (d_max/2)(|Δψ| + |Δθ|) + w_d|Δd|,   w_d = DistanceWeight(...),
/// a bound on how far either UAV moves along the straight (shorter-arc) interpolation, with the
/// rope's mean sag change added to the d term. A weighted sum of metrics: GNAT's pruning holds.
/// Motions are checked at SegmentCount(...) states, i.e. at the requested resolution in metres
/// (OMPL's own resolution is a fraction of the extent, which means nothing here). Every sampler
/// it allocates draws from its own stream of the seed, in allocation order; its default
/// projection (for KPIECE1) is the centre.
class FormationSpace : public ompl::base::CompoundStateSpace {
 public:
  explicit FormationSpace(const SpaceParams& params);

  double distance(const ompl::base::State* a, const ompl::base::State* b) const override;
  ompl::base::State* allocState() const override;
  void freeState(ompl::base::State* state) const override;
  double getMaximumExtent() const override;
  unsigned int validSegmentCount(const ompl::base::State* a,
                                 const ompl::base::State* b) const override;
  ompl::base::StateSamplerPtr allocDefaultStateSampler() const override;
  void registerProjections() override;
  /// The weights of distance().
  FormationMetric metric() const { return {HalfDmax(), p_.distance_weight}; }

 private:
  struct StateBlock;
  double HalfDmax() const { return 0.5 * p_.limits.distance_max_m; }

  SpaceParams p_;
  mutable std::atomic<std::uint32_t> next_stream_{0};
};

}  // namespace tetherplan
