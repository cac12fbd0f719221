#include "core/planning/formation_space.h"

#include "core/geometry/catenary.h"
#include "core/geometry/formation_segment.h"

#include <ompl/base/ProjectionEvaluator.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace tetherplan {
namespace {

namespace ob = ompl::base;

/// Cell size of the KPIECE1 projection onto the centre (m). On the window scene 0.25 m solved in
/// 1–9 s where 0.1 m took 9–20 s.
constexpr double kProjectionCellM = 0.25;

/// Uniform sampling of the formation space from its own, locally seeded RNG.
class FormationSampler : public ob::StateSampler {
 public:
  FormationSampler(const ob::StateSpace* space, const SpaceParams& params, std::uint32_t seed)
      : ob::StateSampler(space), p_(params) {
    rng_.setLocalSeed(seed);
  }

  void sampleUniform(ob::State* state) override {
    FormationState s;
    for (int i = 0; i < 3; ++i) s[i] = rng_.uniformReal(p_.bounds_min[i], p_.bounds_max[i]);
    s[kYaw] = rng_.uniformReal(-M_PI, M_PI);
    s[kDistance] = rng_.uniformReal(p_.limits.distance_min_m, p_.limits.distance_max_m);
    s[kTheta] = rng_.uniformReal(p_.limits.theta_min_rad, p_.limits.theta_max_rad);
    ToOmpl(s, state);
  }

  // `distance` is in the space's metric: each component moves by at most distance / weight.
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const FormationState n = FromOmpl(near);
    const double angle = distance / HalfDmax();
    FormationState s;
    for (int i = 0; i < 3; ++i) {
      s[i] = rng_.uniformReal(std::max(p_.bounds_min[i], n[i] - distance),
                              std::min(p_.bounds_max[i], n[i] + distance));
    }
    s[kYaw] = n[kYaw] + rng_.uniformReal(-std::min(angle, M_PI), std::min(angle, M_PI));
    const double reach_d = distance / p_.distance_weight;
    s[kDistance] = rng_.uniformReal(std::max(p_.limits.distance_min_m, n[kDistance] - reach_d),
                                    std::min(p_.limits.distance_max_m, n[kDistance] + reach_d));
    s[kTheta] = rng_.uniformReal(std::max(p_.limits.theta_min_rad, n[kTheta] - angle),
                                 std::min(p_.limits.theta_max_rad, n[kTheta] + angle));
    ToOmpl(Clamp(s), state);
  }

  void sampleGaussian(ob::State* state, const ob::State* mean, double std_dev) override {
    const FormationState m = FromOmpl(mean);
    FormationState s;
    for (int i = 0; i < 3; ++i) s[i] = rng_.gaussian(m[i], std_dev);
    s[kYaw] = rng_.gaussian(m[kYaw], std_dev / HalfDmax());
    s[kDistance] = rng_.gaussian(m[kDistance], std_dev / p_.distance_weight);
    s[kTheta] = rng_.gaussian(m[kTheta], std_dev / HalfDmax());
    ToOmpl(Clamp(s), state);
  }

 private:
  double HalfDmax() const { return 0.5 * p_.limits.distance_max_m; }
  FormationState Clamp(FormationState s) const {
    for (int i = 0; i < 3; ++i) s[i] = std::clamp(s[i], p_.bounds_min[i], p_.bounds_max[i]);
    s[kDistance] = std::clamp(s[kDistance], p_.limits.distance_min_m, p_.limits.distance_max_m);
    s[kTheta] = std::clamp(s[kTheta], p_.limits.theta_min_rad, p_.limits.theta_max_rad);
    return s;
  }

  SpaceParams p_;
};

/// Projection onto the centre (x, y, z) for KPIECE1.
class CentreProjection : public ob::ProjectionEvaluator {
 public:
  explicit CentreProjection(const ob::StateSpace* space) : ob::ProjectionEvaluator(space) {}
  unsigned int getDimension() const override { return 3; }
  void defaultCellSizes() override { cellSizes_.assign(3, kProjectionCellM); }
  void project(const ob::State* state, Eigen::Ref<Eigen::VectorXd> projection) const override {
    const double* c =
        state->as<ob::CompoundState>()->as<ob::RealVectorStateSpace::StateType>(0)->values;
    projection[0] = c[0];
    projection[1] = c[1];
    projection[2] = c[2];
  }
};

}  // namespace

SpaceParams SpaceParamsFor(const Scenario& scenario, double resolution_m, std::uint32_t seed) {
  SpaceParams params;
  params.bounds_min = scenario.bounds_min_m;
  params.bounds_max = scenario.bounds_max_m;
  params.limits = scenario.limits;
  params.rope_length_m = scenario.rope_length_m;
  params.resolution_m = resolution_m;
  params.seed = seed;
  params.distance_weight = DistanceWeight(scenario.limits, scenario.rope_length_m);
  return params;
}

// Counting the rope's motion here, as SegmentCount does, made RRT's tree reach into d: on
// inclined_hole (200 seeds) its median fell from 109 ms with the UAV-only 0.5 to about 80 ms.
double DistanceWeight(const FormationLimits& limits, double rope_length_m) {
  auto sag = [rope_length_m](double d) { return -LowestPointInPlane(d, 0, rope_length_m).y(); };
  const double span = limits.distance_max_m - limits.distance_min_m;
  if (!(span > 0)) return 0.5;
  return 0.5 + std::abs(sag(limits.distance_min_m) - sag(limits.distance_max_m)) / span;
}

std::uint32_t MixSeed(std::uint32_t seed, std::uint32_t stream) {
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 32) ^ stream;
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<std::uint32_t>(z ^ (z >> 32));
}

FormationState FromOmpl(const ob::State* state) {
  const auto* compound = state->as<ob::CompoundState>();
  const double* centre = compound->as<ob::RealVectorStateSpace::StateType>(0)->values;
  const double yaw = compound->as<ob::SO2StateSpace::StateType>(1)->value;
  const double* shape = compound->as<ob::RealVectorStateSpace::StateType>(2)->values;
  FormationState s;
  s << centre[0], centre[1], centre[2], yaw, shape[0], shape[1];
  return s;
}

void ToOmpl(const FormationState& s, ob::State* state) {
  auto* compound = state->as<ob::CompoundState>();
  double* centre = compound->as<ob::RealVectorStateSpace::StateType>(0)->values;
  centre[0] = s[kCentreX];
  centre[1] = s[kCentreY];
  centre[2] = s[kCentreZ];
  // OMPL's SO(2) is [−π, π); WrapAngle gives (−π, π]. Both accept ±π as in bounds.
  compound->as<ob::SO2StateSpace::StateType>(1)->value = WrapAngle(s[kYaw]);
  double* shape = compound->as<ob::RealVectorStateSpace::StateType>(2)->values;
  shape[0] = s[kDistance];
  shape[1] = s[kTheta];
}

/// Every state of this space: the compound and its components in one cache-aligned block, the
/// six numbers together after the compound's header.
struct alignas(64) FormationSpace::StateBlock : ob::CompoundState {
  ob::SO2StateSpace::StateType yaw;
  double centre_values[3];
  double shape_values[2];
  ob::RealVectorStateSpace::StateType centre;
  ob::RealVectorStateSpace::StateType shape;
  ob::State* parts[3];

  static const StateBlock& Of(const ob::State* state) {
    return *static_cast<const StateBlock*>(state->as<ob::CompoundState>());
  }
};

FormationSpace::FormationSpace(const SpaceParams& params) : p_(params) {
  setName("Formation");
  auto centre = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds centre_bounds(3);
  for (int i = 0; i < 3; ++i) {
    centre_bounds.setLow(i, p_.bounds_min[i]);
    centre_bounds.setHigh(i, p_.bounds_max[i]);
  }
  centre->setBounds(centre_bounds);
  auto shape = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds shape_bounds(2);
  shape_bounds.setLow(0, p_.limits.distance_min_m);
  shape_bounds.setHigh(0, p_.limits.distance_max_m);
  shape_bounds.setLow(1, p_.limits.theta_min_rad);
  shape_bounds.setHigh(1, p_.limits.theta_max_rad);
  shape->setBounds(shape_bounds);
  // The weights only matter to OMPL code that reads them; distance() is overridden below
  // because d and theta need different weights inside the R² subspace.
  addSubspace(centre, 1.0);
  addSubspace(std::make_shared<ob::SO2StateSpace>(), HalfDmax());
  addSubspace(shape, 1.0);
  lock();
}

// Read straight from the blocks (every state here comes from allocState below): the
// nearest-neighbour search calls this a few hundred times per query.
double FormationSpace::distance(const ob::State* a, const ob::State* b) const {
  const StateBlock& ba = StateBlock::Of(a);
  const StateBlock& bb = StateBlock::Of(b);
  const double* pa = ba.centre_values;
  const double* pb = bb.centre_values;
  const double* sa = ba.shape_values;
  const double* sb = bb.shape_values;
  return metric().Distance(pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2],
                           AngleDistance(ba.yaw.value, bb.yaw.value), sb[0] - sa[0], sb[1] - sa[1]);
}

// One allocation per state instead of OMPL's seven (the compound, its component array, and each
// component with its values): the nearest-neighbour search reads states by the thousand, and
// scattered components cost it a cache miss each.
ob::State* FormationSpace::allocState() const {
  auto* block = new StateBlock();
  block->components = block->parts;
  block->parts[0] = &block->centre;
  block->parts[1] = &block->yaw;
  block->parts[2] = &block->shape;
  block->centre.values = block->centre_values;
  block->shape.values = block->shape_values;
  return block;
}

void FormationSpace::freeState(ob::State* state) const {
  delete static_cast<StateBlock*>(state->as<ob::CompoundState>());
}

double FormationSpace::getMaximumExtent() const {
  return (p_.bounds_max - p_.bounds_min).norm() +
         HalfDmax() * (M_PI + p_.limits.theta_max_rad - p_.limits.theta_min_rad) +
         p_.distance_weight * (p_.limits.distance_max_m - p_.limits.distance_min_m);
}

unsigned int FormationSpace::validSegmentCount(const ob::State* a, const ob::State* b) const {
  return static_cast<unsigned int>(
      SegmentCount(FromOmpl(a), FromOmpl(b), p_.rope_length_m, p_.resolution_m));
}

ob::StateSamplerPtr FormationSpace::allocDefaultStateSampler() const {
  return std::make_shared<FormationSampler>(this, p_, MixSeed(p_.seed, next_stream_++));
}

void FormationSpace::registerProjections() {
  registerDefaultProjection(std::make_shared<CentreProjection>(this));
}

}  // namespace tetherplan
