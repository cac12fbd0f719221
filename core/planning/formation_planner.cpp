// Formation planning with OMPL 1.5.
//
// Reproducibility without global state: OMPL's RNG::setSeed is process-global and never called.
// Instead every random stream is seeded locally from PlanRequest::seed — the space's samplers
// (one stream per sampler, in allocation order), the planners' protected rng_ (Seeded<P>) and
// the path simplifier's. Same seed, scene and request give the same path for rrt, rrtconnect,
// rrtstar, informed_rrtstar (its rejection sampler draws from our sampler), prm (our solve(),
// see SlicedPrm) and lazyprm (no RNG of its own) — as long as a planner stops on its own and not
// on the clock. Not guaranteed: kpiece (KPIECE1's Discretization has a private RNG) and bitstar
// (BIT*'s ImplicitGraph has one); both were reproducible in our runs but that is not promised.
// The time-bounded simplification is reproducible unless its budget runs out mid-way.
//
// Threads: each call builds its own space, checker (with its own CollisionScratch) and planner,
// and every planner here runs in the calling thread, so concurrent calls on one Scene are safe.
// The only process-wide effect is QuietOmplOnce() below (OMPL's log level).

#include "core/planning/formation_planner.h"

#include "core/geometry/catenary.h"
#include "core/geometry/formation_segment.h"
#include "core/util/atomic_file.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ProjectionEvaluator.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/samplers/informed/RejectionInfSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>

namespace tetherplan {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Clock = std::chrono::steady_clock;

// ---- tuning ---------------------------------------------------------------------------------

/// Extension step of the tree planners, in the metric below (≈ metres of UAV and rope motion).
/// With MotionChecker 0.3 and 0.4 m did no better: on inclined_hole (rrt) they beat 0.2 m over
/// seeds 1–60 and lost over seeds 61–160, and yaw_slot's median rose by a third.
constexpr double kRangeM = 0.2;
/// Cell size of the KPIECE1 projection onto the centre (m). On the window scene 0.25 m solved in
/// 1–9 s where 0.1 m took 9–20 s.
constexpr double kProjectionCellM = 0.25;
/// Optimising planners stop early once their best cost has not improved for as many
/// termination checks (≈ iterations) as it took to find the first solution, and at least this
/// many.
constexpr long kMinRefineIterations = 1000;
/// PRM grows its roadmap in slices of this many termination checks (expansion: half as many),
/// checking for a solution between slices. Counting checks instead of timing slices (as OMPL's
/// PRM::solve does, with a second thread polling for the solution) makes PRM reproducible.
constexpr long kPrmSliceChecks = 64;

// ---- state conversion -----------------------------------------------------------------------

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

// ---- the state space ------------------------------------------------------------------------

struct SpaceParams {
  Eigen::Vector3d bounds_min, bounds_max;
  FormationLimits limits;
  double rope_length_m = 1;
  double resolution_m = 0.01;
  std::uint32_t seed = 1;
  double distance_weight = 0.5;  ///< DistanceWeight(limits, rope_length_m)
};

/// Weight of d in the metric (m of motion per m of d): a change of d moves each UAV by |Δd|/2
/// and the rope's lowest point by the change of its sag, whose mean rate over the allowed d
/// range is added — for L = 1.2 m over d ∈ [0.3, 1.1] m, 0.43, so 0.93 in all. Counting the
/// rope's motion here, as SegmentCount does, made RRT's tree reach into d: on inclined_hole
/// (200 seeds) its median fell from 109 ms with the UAV-only 0.5 to about 80 ms.
double DistanceWeight(const FormationLimits& limits, double rope_length_m) {
  auto sag = [rope_length_m](double d) { return -LowestPointInPlane(d, 0, rope_length_m).y(); };
  const double span = limits.distance_max_m - limits.distance_min_m;
  if (!(span > 0)) return 0.5;
  return 0.5 + std::abs(sag(limits.distance_min_m) - sag(limits.distance_max_m)) / span;
}

/// Mixes a request seed and a stream index into a 32-bit seed (splitmix64 finaliser).
std::uint32_t MixSeed(std::uint32_t seed, std::uint32_t stream) {
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 32) ^ stream;
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<std::uint32_t>(z ^ (z >> 32));
}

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

/// R³ (centre) × SO(2) (yaw) × R² (d, theta) with a metric in metres of UAV and rope motion:
///   |Δc| + (d_max/2)(|Δψ| + |Δθ|) + w_d|Δd|,   w_d = DistanceWeight(...),
/// a bound on how far either UAV moves along the straight (shorter-arc) interpolation, with the
/// rope's mean sag change added to the d term. A weighted sum of metrics: GNAT's pruning holds.
/// Motions are checked at SegmentCount(...) states, i.e. at the requested resolution in metres
/// (OMPL's own resolution is a fraction of the extent, which means nothing here).
class FormationSpace : public ob::CompoundStateSpace {
 public:
  /// Every state of this space: the compound and its components in one cache-aligned block,
  /// the six numbers together after the compound's header.
  struct alignas(64) StateBlock : ob::CompoundState {
    ob::SO2StateSpace::StateType yaw;
    double centre_values[3];
    double shape_values[2];
    ob::RealVectorStateSpace::StateType centre;
    ob::RealVectorStateSpace::StateType shape;
    ob::State* parts[3];
  };
  static const StateBlock& Block(const ob::State* state) {
    return *static_cast<const StateBlock*>(state->as<ob::CompoundState>());
  }

  explicit FormationSpace(const SpaceParams& params) : p_(params) {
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
  double distance(const ob::State* a, const ob::State* b) const override {
    const StateBlock& ba = Block(a);
    const StateBlock& bb = Block(b);
    const double* pa = ba.centre_values;
    const double* pb = bb.centre_values;
    const double* sa = ba.shape_values;
    const double* sb = bb.shape_values;
    const double dx = pb[0] - pa[0], dy = pb[1] - pa[1], dz = pb[2] - pa[2];
    const double yaw = AngleDistance(ba.yaw.value, bb.yaw.value);
    return std::sqrt(dx * dx + dy * dy + dz * dz) + HalfDmax() * (yaw + std::abs(sb[1] - sa[1])) +
           p_.distance_weight * std::abs(sb[0] - sa[0]);
  }

  /// One allocation per state instead of OMPL's seven (the compound, its component array, and
  /// each component with its values): the nearest-neighbour search reads states by the
  /// thousand, and scattered components cost it a cache miss each.
  ob::State* allocState() const override {
    auto* block = new StateBlock();
    block->components = block->parts;
    block->parts[0] = &block->centre;
    block->parts[1] = &block->yaw;
    block->parts[2] = &block->shape;
    block->centre.values = block->centre_values;
    block->shape.values = block->shape_values;
    return block;
  }
  void freeState(ob::State* state) const override {
    delete static_cast<StateBlock*>(state->as<ob::CompoundState>());
  }

  double getMaximumExtent() const override {
    return (p_.bounds_max - p_.bounds_min).norm() +
           HalfDmax() * (M_PI + p_.limits.theta_max_rad - p_.limits.theta_min_rad) +
           p_.distance_weight * (p_.limits.distance_max_m - p_.limits.distance_min_m);
  }

  unsigned int validSegmentCount(const ob::State* a, const ob::State* b) const override {
    return static_cast<unsigned int>(
        SegmentCount(FromOmpl(a), FromOmpl(b), p_.rope_length_m, p_.resolution_m));
  }

  /// Every sampler gets its own stream of the request seed, in allocation order.
  ob::StateSamplerPtr allocDefaultStateSampler() const override {
    return std::make_shared<FormationSampler>(this, p_, MixSeed(p_.seed, next_stream_++));
  }

  void registerProjections() override {
    registerDefaultProjection(std::make_shared<CentreProjection>(this));
  }

 private:
  double HalfDmax() const { return 0.5 * p_.limits.distance_max_m; }

  SpaceParams p_;
  mutable std::atomic<std::uint32_t> next_stream_{0};
};

/// Scene::Check behind OMPL's interface. Owns its CollisionScratch, so one checker serves one
/// thread: every planner below is single-threaded (our PRM solve does not start OMPL's
/// solution-polling thread).
class FormationChecker : public ob::StateValidityChecker {
 public:
  FormationChecker(ob::SpaceInformation* si, const Scene& scene)
      : ob::StateValidityChecker(si),
        scene_(scene),
        scratch_(std::make_unique<CollisionScratch>(scene)) {}
  bool isValid(const ob::State* state) const override {
    return scene_.Check(FromOmpl(state), scratch_.get()) == StateRule::kValid;
  }
  long checks() const { return scratch_->checks(); }

 private:
  const Scene& scene_;
  std::unique_ptr<CollisionScratch> scratch_;
};

/// MotionChecker behind OMPL's interface; like FormationChecker, one per planning call.
class FormationMotionValidator : public ob::MotionValidator {
 public:
  FormationMotionValidator(ob::SpaceInformation* si, const Scene& scene, double resolution_m,
                           double clearance_m, const FormationState& start,
                           const FormationState& goal)
      : ob::MotionValidator(si), checker_(scene, resolution_m, clearance_m) {
    checker_.ExemptEnd(start);
    checker_.ExemptEnd(goal);
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = checker_.IsValid(FromOmpl(s1), FromOmpl(s2));
    ++(ok ? valid_ : invalid_);
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const FormationState a = FromOmpl(s1), b = FromOmpl(s2);
    const MotionChecker::Verdict verdict = checker_.FirstInvalid(a, b);
    if (verdict.first_invalid == 0) {
      ++valid_;
      return true;
    }
    const double t = double(verdict.first_invalid - 1) / verdict.samples;
    if (last_valid.first != nullptr) ToOmpl(Interpolate(a, b, t), last_valid.first);
    last_valid.second = t;
    ++invalid_;
    return false;
  }

  const MotionChecker& checker() const { return checker_; }

 private:
  mutable MotionChecker checker_;
};

/// Path length in the space's metric; its informed sampler is rejection sampling over our own
/// seeded sampler (OMPL's direct path-length sampler accepts only R^n, SE(2) and SE(3)).
class FormationObjective : public ob::PathLengthOptimizationObjective {
 public:
  using ob::PathLengthOptimizationObjective::PathLengthOptimizationObjective;
  ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr& problem,
                                                   unsigned int max_calls) const override {
    return std::make_shared<ob::RejectionInfSampler>(problem, max_calls);
  }
};

// ---- seeded planners ------------------------------------------------------------------------

/// A planner whose protected rng_ is seeded locally (OMPL's RNG::setSeed is process-global).
template <class P>
class Seeded : public P {
 public:
  template <class... Args>
  explicit Seeded(std::uint32_t seed, Args&&... args) : P(std::forward<Args>(args)...) {
    this->rng_.setLocalSeed(seed);
  }
};

/// PRM with a deterministic solve(): the roadmap grows and expands in slices of a fixed number
/// of termination checks, and start/goal connectivity is tested in this thread between slices.
/// Stops at the first exact solution.
class SlicedPrm : public Seeded<og::PRM> {
 public:
  SlicedPrm(std::uint32_t seed, const ob::SpaceInformationPtr& si) : Seeded<og::PRM>(seed, si) {}

  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override {
    checkValidity();
    if (!isSetup()) setup();
    while (const ob::State* st = pis_.nextStart())
      startM_.push_back(addMilestone(si_->cloneState(st)));
    if (startM_.empty()) return ob::PlannerStatus::INVALID_START;
    if (goalM_.empty()) {
      if (const ob::State* st = pis_.nextGoal(ptc))
        goalM_.push_back(addMilestone(si_->cloneState(st)));
    }
    if (goalM_.empty()) return ob::PlannerStatus::INVALID_GOAL;
    bool grow = true;
    while (!ptc) {
      if (ob::PathPtr path = Connected()) {
        ob::PlannerSolution solution(path);
        solution.setPlannerName(getName());
        pdef_->addSolutionPath(solution);
        return ob::PlannerStatus::EXACT_SOLUTION;
      }
      long budget = grow ? 2 * kPrmSliceChecks : kPrmSliceChecks;
      const ob::PlannerTerminationCondition slice(
          [&ptc, &budget] { return --budget < 0 || ptc(); });
      if (grow)
        growRoadmap(slice);
      else
        expandRoadmap(slice);
      grow = !grow;
    }
    return ob::PlannerStatus::TIMEOUT;
  }

 private:
  ob::PathPtr Connected() {
    for (Vertex s : startM_) {
      for (Vertex g : goalM_) {
        if (sameComponent(s, g)) {
          if (ob::PathPtr path = constructSolution(s, g)) return path;
        }
      }
    }
    return nullptr;
  }
};

/// The path simplifier, with its protected rng_ seeded locally.
class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

struct PlannerHandle {
  ob::PlannerPtr planner;
  bool optimizing = false;
  std::function<double()> best_cost;  // for the optimising planners' early stop; inf: none
};

PlannerHandle MakePlanner(const std::string& name, const ob::SpaceInformationPtr& si,
                          std::uint32_t seed) {
  const std::uint32_t planner_seed = MixSeed(seed, 0x70000000u);
  PlannerHandle h;
  if (name == "rrt") {
    auto p = std::make_shared<Seeded<og::RRT>>(planner_seed, si);
    p->setRange(kRangeM);
    h.planner = p;
  } else if (name == "rrtconnect") {
    auto p = std::make_shared<Seeded<og::RRTConnect>>(planner_seed, si);
    p->setRange(kRangeM);
    h.planner = p;
  } else if (name == "rrtstar") {
    auto p = std::make_shared<Seeded<og::RRTstar>>(planner_seed, si);
    p->setRange(kRangeM);
    h.planner = p;
    h.optimizing = true;
    h.best_cost = [raw = p.get()] { return raw->bestCost().value(); };
  } else if (name == "informed_rrtstar") {
    auto p = std::make_shared<Seeded<og::InformedRRTstar>>(planner_seed, si);
    p->setRange(kRangeM);
    h.planner = p;
    h.optimizing = true;
    h.best_cost = [raw = p.get()] { return raw->bestCost().value(); };
  } else if (name == "bitstar") {
    // BIT*'s implicit graph draws from a private RNG that cannot be reseeded.
    auto p = std::make_shared<og::BITstar>(si, "kBITstar");
    h.planner = p;
    h.optimizing = true;
    h.best_cost = [raw = p.get()] { return raw->bestCost().value(); };
  } else if (name == "prm") {
    h.planner = std::make_shared<SlicedPrm>(planner_seed, si);
  } else if (name == "lazyprm") {
    // LazyPRM has no RNG of its own: it samples through the space's (seeded) sampler. Its
    // default connection range (a fifth of the extent) did as well as 1.0–2.5 m on the window.
    h.planner = std::make_shared<og::LazyPRM>(si);
  } else if (name == "kpiece") {
    // KPIECE1's Discretization holds a private RNG that cannot be reseeded.
    auto p = std::make_shared<Seeded<og::KPIECE1>>(planner_seed, si);
    p->setRange(kRangeM);
    h.planner = p;
  } else {
    std::string names;
    for (const std::string& n : PlannerNames()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("formation planner: unknown algorithm '" + name +
                                "' (known: " + names + ")");
  }
  return h;
}

void ValidateRequest(const PlanRequest& r) {
  const auto& names = PlannerNames();
  if (std::find(names.begin(), names.end(), r.algorithm) == names.end()) {
    std::string known;
    for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("formation planner: unknown algorithm '" + r.algorithm +
                                "' (known: " + known + ")");
  }
  auto require = [](bool ok, const std::string& what, double value) {
    if (!ok)
      throw std::invalid_argument("formation planner: " + what + ", got " + std::to_string(value));
  };
  require(std::isfinite(r.time_limit_s) && r.time_limit_s > 0,
          "time_limit_s must be finite and > 0", r.time_limit_s);
  require(std::isfinite(r.motion_resolution_m) && r.motion_resolution_m > 0,
          "motion_resolution_m must be finite and > 0", r.motion_resolution_m);
  require(std::isfinite(r.simplify_time_s) && r.simplify_time_s >= 0,
          "simplify_time_s must be finite and >= 0", r.simplify_time_s);
}

/// OMPL's log level is process-global. Raise it to warnings once (never lowers a stricter
/// setting the host program made) so that planning does not print INFO lines per request.
void QuietOmplOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (ompl::msg::getLogLevel() < ompl::msg::LOG_WARN) ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  });
}

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

/// Dense re-check: the first waypoint, then every segment at half the planning resolution
/// (`dense` is a MotionChecker at resolution/2), so that what was checked at the resolution
/// also holds between its samples — flights are built on these paths. Accumulates the UAV path
/// lengths over the same samples. False at the first invalid state, with `problem` naming it.
bool DenseCheck(const Scene& scene, const std::vector<FormationState>& path, MotionChecker* dense,
                CollisionScratch* scratch, double* length1, double* length2,
                std::string* problem = nullptr) {
  if (path.empty()) return false;
  auto fail = [&](size_t segment, StateRule rule) {
    if (problem != nullptr) {
      *problem = segment == 0 ? std::string("waypoint 0: ") + ToString(rule)
                              : "segment " + std::to_string(segment - 1) + " (waypoints " +
                                    std::to_string(segment - 1) + "-" + std::to_string(segment) +
                                    "): " + ToString(rule);
    }
    return false;
  };
  if (const StateRule rule = scene.Check(path.front(), scratch); rule != StateRule::kValid) {
    return fail(0, rule);
  }
  double l1 = 0, l2 = 0;
  UavPositions previous = Decompose(path.front());
  for (size_t i = 1; i < path.size(); ++i) {
    const MotionChecker::Verdict verdict = dense->FirstInvalid(path[i - 1], path[i]);
    if (verdict.first_invalid != 0) return fail(i, verdict.rule);
    for (int k = 1; k <= verdict.samples; ++k) {
      const UavPositions now = Decompose(
          k == verdict.samples ? path[i]
                               : Interpolate(path[i - 1], path[i], double(k) / verdict.samples));
      l1 += (now.p1_world - previous.p1_world).norm();
      l2 += (now.p2_world - previous.p2_world).norm();
      previous = now;
    }
  }
  *length1 = l1;
  *length2 = l2;
  return true;
}

std::vector<FormationState> ToStates(const og::PathGeometric& path) {
  std::vector<FormationState> states;
  states.reserve(path.getStateCount());
  for (size_t i = 0; i < path.getStateCount(); ++i) {
    FormationState s = FromOmpl(path.getState(i));
    s[kYaw] = WrapAngle(s[kYaw]);
    states.push_back(s);
  }
  return states;
}

/// Seeded, time-bounded simplification without B-spline smoothing. The time is checked between
/// operations, so the result is reproducible unless the budget runs out.
void Simplify(const ob::SpaceInformationPtr& si, std::uint32_t seed, double budget_s,
              og::PathGeometric* path) {
  SeededSimplifier simplifier(si, MixSeed(seed, 0x51000000u));
  const Clock::time_point deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                        std::chrono::duration<double>(budget_s));
  auto time_left = [&] { return Clock::now() < deadline; };
  if (!time_left()) return;
  simplifier.reduceVertices(*path);
  for (int round = 0; round < 16 && time_left(); ++round) {
    bool changed = simplifier.shortcutPath(*path);
    if (!time_left()) break;
    changed |= simplifier.reduceVertices(*path);
    if (!time_left()) break;
    changed |= simplifier.collapseCloseVertices(*path);
    if (!changed) break;
  }
}

}  // namespace

const char* ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kApproximate:
      return "approximate";
    case PlanStatus::kTimeout:
      return "timeout";
    case PlanStatus::kInvalidStart:
      return "invalid_start";
    case PlanStatus::kInvalidGoal:
      return "invalid_goal";
  }
  return "unknown";
}

PlanRequest RequestFromScenario(const Scenario& scenario) {
  PlanRequest r;
  r.algorithm = scenario.planner.algorithm;
  r.time_limit_s = scenario.planner.time_limit_s;
  r.seed = scenario.planner.seed;
  r.simplify = scenario.planner.simplify;
  r.motion_resolution_m = scenario.planner.motion_resolution_m;
  r.simplify_time_s = scenario.planner.simplify_time_s;
  r.override_endpoints = false;
  r.start = scenario.start;
  r.goal = scenario.goal;
  return r;
}

namespace {

/// One OMPL search in the formation space: space, validity and motion checkers, problem and
/// planner, set up for `params` between two valid states.
class TreeSearch {
 public:
  TreeSearch(const Scene& scene, const SpaceParams& params, const FormationState& start,
             const FormationState& goal, const std::string& algorithm, std::uint32_t seed) {
    space_ = std::make_shared<FormationSpace>(params);
    si_ = std::make_shared<ob::SpaceInformation>(space_);
    checker_ = std::make_shared<FormationChecker>(si_.get(), scene);
    si_->setStateValidityChecker(checker_);
    ob::ScopedState<> s(space_), g(space_);
    ToOmpl(start, s.get());
    ToOmpl(goal, g.get());
    // Samples keep half the resolution as clearance, so that nothing touches between them
    // either: the dense re-check at half the resolution then passes, and flights built on
    // the path do not graze. The endpoints are exempt as OMPL stores them (yaw wrapped).
    motions_ = std::make_shared<FormationMotionValidator>(si_.get(), scene, params.resolution_m,
                                                          0.5 * params.resolution_m,
                                                          FromOmpl(s.get()), FromOmpl(g.get()));
    si_->setMotionValidator(motions_);
    si_->setup();
    problem_ = std::make_shared<ob::ProblemDefinition>(si_);
    problem_->setStartAndGoalStates(s, g);
    handle_ = MakePlanner(algorithm, si_, seed);
    auto objective = std::make_shared<FormationObjective>(si_);
    // Satisfied by any path: the non-optimising planners (PRM, LazyPRM) stop at the first one.
    if (!handle_.optimizing) objective->setCostThreshold(objective->infiniteCost());
    problem_->setOptimizationObjective(objective);
    handle_.planner->setProblemDefinition(problem_);
    handle_.planner->setup();
  }

  /// rrt, rrtconnect, kpiece, prm and lazyprm return at their first exact solution. The
  /// optimising planners run to the deadline, or stop early once their best cost has stalled
  /// for max(kMinRefineIterations, checks-to-first-solution) termination checks: counting
  /// checks, not time, keeps them reproducible whenever the early stop (not the clock) ends them.
  void Solve(Clock::time_point deadline) {
    long evaluations = 0, first_solution_at = -1, improved_at = -1;
    double best = std::numeric_limits<double>::infinity();
    const ob::PlannerTerminationCondition ptc([&] {
      if (Clock::now() >= deadline) return true;
      if (!handle_.optimizing) return false;
      ++evaluations;
      const double cost = handle_.best_cost();  // NaN before setup: never "better"
      if (cost < best) {
        if (first_solution_at < 0) first_solution_at = evaluations;
        best = cost;
        improved_at = evaluations;
      }
      return first_solution_at >= 0 &&
             evaluations - improved_at >= std::max(kMinRefineIterations, first_solution_at);
    });
    const ob::PlannerStatus status = handle_.planner->solve(ptc);
    exact_ = status == ob::PlannerStatus::EXACT_SOLUTION && problem_->hasExactSolution();
    approximate_ = !exact_ &&
                   (status == ob::PlannerStatus::EXACT_SOLUTION ||
                    status == ob::PlannerStatus::APPROXIMATE_SOLUTION) &&
                   problem_->hasSolution();
  }

  bool exact() const { return exact_; }
  bool approximate() const { return approximate_; }
  /// The solution; precondition: exact() or approximate().
  og::PathGeometric path() const { return *problem_->getSolutionPath()->as<og::PathGeometric>(); }
  const ob::SpaceInformationPtr& si() const { return si_; }
  long checks() const { return checker_->checks() + motions_->checker().queries(); }

 private:
  std::shared_ptr<FormationSpace> space_;
  ob::SpaceInformationPtr si_;
  std::shared_ptr<FormationChecker> checker_;
  std::shared_ptr<FormationMotionValidator> motions_;
  ob::ProblemDefinitionPtr problem_;
  PlannerHandle handle_;
  bool exact_ = false, approximate_ = false;
};

}  // namespace

PlanResult PlanFormationPath(const Scene& scene, const PlanRequest& request) {
  ValidateRequest(request);
  const Scenario& scenario = scene.scenario();
  const FormationState start = request.override_endpoints ? request.start : scenario.start;
  const FormationState goal = request.override_endpoints ? request.goal : scenario.goal;

  PlanResult result;
  CollisionScratch scratch(scene);  // endpoints and the dense re-check
  const StateRule start_rule = scene.Check(start, &scratch);
  if (start_rule != StateRule::kValid) {
    result.status = PlanStatus::kInvalidStart;
    result.failed_rule = start_rule;
    result.stats.validity_checks = scratch.checks();
    return result;
  }
  const StateRule goal_rule = scene.Check(goal, &scratch);
  if (goal_rule != StateRule::kValid) {
    result.status = PlanStatus::kInvalidGoal;
    result.failed_rule = goal_rule;
    result.stats.validity_checks = scratch.checks();
    return result;
  }
  QuietOmplOnce();

  SpaceParams params;
  params.bounds_min = scenario.bounds_min_m;
  params.bounds_max = scenario.bounds_max_m;
  params.limits = scenario.limits;
  params.rope_length_m = scenario.rope_length_m;
  params.resolution_m = request.motion_resolution_m;
  params.seed = request.seed;
  params.distance_weight = DistanceWeight(scenario.limits, scenario.rope_length_m);

  const Clock::time_point t0 = Clock::now();
  const Clock::time_point deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(request.time_limit_s));
  TreeSearch search(scene, params, start, goal, request.algorithm, request.seed);
  search.Solve(deadline);
  result.stats.planning_time_s = Seconds(Clock::now() - t0);
  MotionChecker dense(scene, 0.5 * request.motion_resolution_m);
  auto count_checks = [&] {
    result.stats.validity_checks = scratch.checks() + search.checks() + dense.queries();
  };
  const bool exact = search.exact();
  if (!exact && !search.approximate()) {
    result.status = PlanStatus::kTimeout;
    count_checks();
    return result;
  }

  const og::PathGeometric raw = search.path();
  result.stats.raw_waypoints = static_cast<int>(raw.getStateCount());
  auto finish = [&](std::vector<FormationState> states) {
    if (states.size() == 1 && exact) states.push_back(goal);
    if (!states.empty()) states.front() = start;
    if (exact) states.back() = goal;
    return states;
  };

  const Clock::time_point t1 = Clock::now();
  std::vector<FormationState> chosen;
  double length1 = 0, length2 = 0;
  bool ok = false;
  if (request.simplify && raw.getStateCount() > 2) {
    og::PathGeometric simplified(raw);
    Simplify(search.si(), request.seed, request.simplify_time_s, &simplified);
    chosen = finish(ToStates(simplified));
    ok = DenseCheck(scene, chosen, &dense, &scratch, &length1, &length2);
    if (!ok) result.stats.simplification_reverted = true;
  }
  if (!ok) {
    chosen = finish(ToStates(raw));
    ok = DenseCheck(scene, chosen, &dense, &scratch, &length1, &length2);
  }
  result.stats.simplification_time_s = Seconds(Clock::now() - t1);
  count_checks();
  if (!ok) {
    result.status = PlanStatus::kTimeout;  // never return a path that failed the re-check
    return result;
  }
  result.status = exact ? PlanStatus::kSolved : PlanStatus::kApproximate;
  result.formation = std::move(chosen);
  for (const FormationState& s : result.formation) {
    const UavPositions p = Decompose(s);
    result.uav1.push_back(p.p1_world);
    result.uav2.push_back(p.p2_world);
  }
  result.stats.uav1_path_length_m = length1;
  result.stats.uav2_path_length_m = length2;
  return result;
}

PlanResult CheckedPath(const Scene& scene, const std::vector<FormationState>& formation,
                       double resolution_m) {
  if (formation.size() < 2) {
    throw std::invalid_argument("path: at least 2 waypoints are needed, got " +
                                std::to_string(formation.size()));
  }
  if (!(resolution_m > 0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument("path: motion resolution must be finite and > 0");
  }
  CollisionScratch scratch(scene);
  MotionChecker dense(scene, 0.5 * resolution_m);
  PlanResult result;
  std::string problem;
  if (!DenseCheck(scene, formation, &dense, &scratch, &result.stats.uav1_path_length_m,
                  &result.stats.uav2_path_length_m, &problem)) {
    throw std::invalid_argument("path is not valid in this scene: " + problem);
  }
  result.status = PlanStatus::kSolved;
  result.formation = formation;
  for (const FormationState& s : formation) {
    const UavPositions p = Decompose(s);
    result.uav1.push_back(p.p1_world);
    result.uav2.push_back(p.p2_world);
  }
  result.stats.raw_waypoints = static_cast<int>(formation.size());
  result.stats.validity_checks = scratch.checks() + dense.queries();
  return result;
}

// ---- JSON -----------------------------------------------------------------------------------

namespace {

class JsonWriter {
 public:
  explicit JsonWriter(const std::string& file) : file_(file) {}
  std::string& out() { return out_; }

  void Number(double value, const char* field) {
    if (!std::isfinite(value)) {
      throw std::runtime_error("WritePathJson: '" + file_ + "': field '" + field +
                               "' is not finite");
    }
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", value);
    out_ += buffer;
  }
  void Integer(long value) { out_ += std::to_string(value); }
  void String(const std::string& value) {
    out_ += '"';
    for (const unsigned char c : value) {
      switch (c) {
        case '"':
          out_ += "\\\"";
          break;
        case '\\':
          out_ += "\\\\";
          break;
        case '\n':
          out_ += "\\n";
          break;
        case '\r':
          out_ += "\\r";
          break;
        case '\t':
          out_ += "\\t";
          break;
        default:
          if (c < 0x20) {
            char buffer[8];
            std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
            out_ += buffer;
          } else {
            out_ += static_cast<char>(c);
          }
      }
    }
    out_ += '"';
  }
  void Key(const char* key) {
    String(key);
    out_ += ": ";
  }
  template <class V>
  void Rows(const std::vector<V>& rows, const char* field) {
    out_ += "[";
    for (size_t i = 0; i < rows.size(); ++i) {
      out_ += i ? ",\n    [" : "\n    [";
      for (int j = 0; j < rows[i].size(); ++j) {
        if (j) out_ += ", ";
        Number(rows[i][j], field);
      }
      out_ += "]";
    }
    out_ += rows.empty() ? "]" : "\n  ]";
  }

 private:
  std::string file_;
  std::string out_;
};

}  // namespace

void WritePathJson(const std::string& path, const std::string& scenario_name, double rope_length_m,
                   const PlanResult& result) {
  JsonWriter w(path);
  std::string& o = w.out();
  o += "{\n  ";
  w.Key("scenario");
  w.String(scenario_name);
  o += ",\n  ";
  w.Key("rope_length");
  w.Number(rope_length_m, "rope_length");
  o += ",\n  ";
  w.Key("status");
  w.String(ToString(result.status));
  if (result.status == PlanStatus::kInvalidStart || result.status == PlanStatus::kInvalidGoal) {
    o += ",\n  ";
    w.Key("failed_rule");
    w.String(StateRuleName(result.failed_rule));
    o += ",\n  ";
    w.Key("failed_rule_message");
    w.String(ToString(result.failed_rule));
  }
  o += ",\n  ";
  w.Key("formation");
  w.Rows(result.formation, "formation");
  o += ",\n  ";
  w.Key("uav1");
  w.Rows(result.uav1, "uav1");
  o += ",\n  ";
  w.Key("uav2");
  w.Rows(result.uav2, "uav2");
  o += ",\n  ";
  const PlanStats& s = result.stats;
  w.Key("stats");
  o += "{";
  w.Key("planning_time_s");
  w.Number(s.planning_time_s, "stats.planning_time_s");
  o += ", ";
  w.Key("simplification_time_s");
  w.Number(s.simplification_time_s, "stats.simplification_time_s");
  o += ", ";
  w.Key("validity_checks");
  w.Integer(s.validity_checks);
  o += ", ";
  w.Key("raw_waypoints");
  w.Integer(s.raw_waypoints);
  o += ", ";
  w.Key("simplification_reverted");
  o += s.simplification_reverted ? "true" : "false";

  o += ", ";
  w.Key("uav1_path_length_m");
  w.Number(s.uav1_path_length_m, "stats.uav1_path_length_m");
  o += ", ";
  w.Key("uav2_path_length_m");
  w.Number(s.uav2_path_length_m, "stats.uav2_path_length_m");
  o += "}\n}\n";

  WriteFileAtomically(path, [&](std::ostream& out) { out << o; });
}

}  // namespace tetherplan
