#pragma once
// The facts that tie the C ABI to the core, in one place: every C enum equals its C++ enum
// value for value (checked at compile time, so the casts below cannot drift), and the one
// conversion of each between the two.

#include "capi/tetherplan.h"
#include "core/execution/flown_rope.h"
#include "core/execution/mpc.h"
#include "core/execution/sim.h"
#include "core/geometry/formation.h"
#include "core/planning/formation_planner.h"
#include "core/world/scenario.h"
#include "core/world/state_rule.h"

namespace tetherplan::capi {

template <class CppEnum>
constexpr int ToC(CppEnum value) {
  return static_cast<int>(value);
}

// tp_state_rule <-> StateRule
static_assert(TP_RULE_VALID == ToC(StateRule::kValid));
static_assert(TP_RULE_NON_FINITE == ToC(StateRule::kNonFinite));
static_assert(TP_RULE_OUT_OF_BOUNDS == ToC(StateRule::kOutOfBounds));
static_assert(TP_RULE_DISTANCE_BELOW_MIN == ToC(StateRule::kDistanceBelowMin));
static_assert(TP_RULE_DISTANCE_ABOVE_MAX == ToC(StateRule::kDistanceAboveMax));
static_assert(TP_RULE_THETA_BELOW_MIN == ToC(StateRule::kThetaBelowMin));
static_assert(TP_RULE_THETA_ABOVE_MAX == ToC(StateRule::kThetaAboveMax));
static_assert(TP_RULE_TAUT_ROPE == ToC(StateRule::kTautRope));
static_assert(TP_RULE_COLLISION == ToC(StateRule::kCollision));
static_assert(TP_RULE_INSIDE_OBSTACLE == ToC(StateRule::kInsideObstacle));
static_assert(TP_RULE_INSIDE_OBSTACLE + 1 == kStateRuleCount);

// tp_limit_rule <-> LimitViolation
static_assert(TP_LIMIT_OK == ToC(LimitViolation::kNone));
static_assert(TP_LIMIT_NON_FINITE == ToC(LimitViolation::kNonFinite));
static_assert(TP_LIMIT_DISTANCE_BELOW_MIN == ToC(LimitViolation::kDistanceBelowMin));
static_assert(TP_LIMIT_DISTANCE_ABOVE_MAX == ToC(LimitViolation::kDistanceAboveMax));
static_assert(TP_LIMIT_THETA_BELOW_MIN == ToC(LimitViolation::kThetaBelowMin));
static_assert(TP_LIMIT_THETA_ABOVE_MAX == ToC(LimitViolation::kThetaAboveMax));

// tp_plan_status <-> PlanStatus
static_assert(TP_PLAN_SOLVED == ToC(PlanStatus::kSolved));
static_assert(TP_PLAN_APPROXIMATE == ToC(PlanStatus::kApproximate));
static_assert(TP_PLAN_TIMEOUT == ToC(PlanStatus::kTimeout));
static_assert(TP_PLAN_INVALID_START == ToC(PlanStatus::kInvalidStart));
static_assert(TP_PLAN_INVALID_GOAL == ToC(PlanStatus::kInvalidGoal));

// tp_checker <-> Checker (TP_CHECKER_SCENARIO: no override)
static_assert(TP_CHECKER_SAT == ToC(Checker::kSat));
static_assert(TP_CHECKER_FCL == ToC(Checker::kFcl));

// tp_mpc_algorithm <-> MpcAlgorithm
static_assert(TP_MPC_LBFGS == ToC(MpcAlgorithm::kLbfgs));
static_assert(TP_MPC_TNEWTON == ToC(MpcAlgorithm::kTruncatedNewton));
static_assert(TP_MPC_SLSQP == ToC(MpcAlgorithm::kSlsqp));
static_assert(TP_MPC_GAUSS_NEWTON == ToC(MpcAlgorithm::kGaussNewton));

// tp_rope_model <-> RopeModel
static_assert(TP_ROPE_STATIC == ToC(RopeModel::kStatic));
static_assert(TP_ROPE_DYNAMIC == ToC(RopeModel::kDynamic));

// tp_plant_model <-> PlantModel
static_assert(TP_PLANT_NOMINAL == ToC(PlantModel::kNominal));
static_assert(TP_PLANT_SCENARIO == ToC(PlantModel::kScenario));

/// A C tp_state_rule as StateRule; false for a number outside the enum.
inline bool StateRuleFromC(int rule, StateRule* out) {
  if (rule < TP_RULE_VALID || rule > TP_RULE_INSIDE_OBSTACLE) return false;
  *out = static_cast<StateRule>(rule);
  return true;
}

/// A C tp_plan_status as PlanStatus; false for a number outside the enum.
inline bool PlanStatusFromC(int status, PlanStatus* out) {
  if (status < TP_PLAN_SOLVED || status > TP_PLAN_INVALID_GOAL) return false;
  *out = static_cast<PlanStatus>(status);
  return true;
}

/// A C tp_checker other than TP_CHECKER_SCENARIO as Checker; false for a number outside it.
inline bool CheckerFromC(int checker, Checker* out) {
  if (checker < TP_CHECKER_SAT || checker > TP_CHECKER_FCL) return false;
  *out = static_cast<Checker>(checker);
  return true;
}

/// A C tp_mpc_algorithm as MpcAlgorithm; false for a number outside the enum.
inline bool MpcAlgorithmFromC(int algorithm, MpcAlgorithm* out) {
  if (algorithm < TP_MPC_LBFGS || algorithm > TP_MPC_GAUSS_NEWTON) return false;
  *out = static_cast<MpcAlgorithm>(algorithm);
  return true;
}

/// A C tp_rope_model as RopeModel; false for a number outside the enum.
inline bool RopeModelFromC(int model, RopeModel* out) {
  if (model < TP_ROPE_STATIC || model > TP_ROPE_DYNAMIC) return false;
  *out = static_cast<RopeModel>(model);
  return true;
}

/// A C tp_plant_model as PlantModel; false for a number outside the enum.
inline bool PlantModelFromC(int model, PlantModel* out) {
  if (model < TP_PLANT_NOMINAL || model > TP_PLANT_SCENARIO) return false;
  *out = static_cast<PlantModel>(model);
  return true;
}

}  // namespace tetherplan::capi
