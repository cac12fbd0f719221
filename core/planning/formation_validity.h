#pragma once
// Scene validity behind OMPL's interfaces: one state (Scene::Check) and one motion
// (MotionChecker). Internal to core/planning (it exposes OMPL types).

#include "core/geometry/formation.h"
#include "core/planning/motion_check.h"
#include "core/world/scene.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>

#include <memory>
#include <utility>

namespace tetherplan {

/// Scene::Check of a FormationSpace state. Owns its CollisionScratch, so one checker serves one
/// thread: every planner of MakePlanner is single-threaded (its PRM does not start OMPL's
/// solution-polling thread).
class FormationChecker : public ompl::base::StateValidityChecker {
 public:
  FormationChecker(ompl::base::SpaceInformation* si, const Scene& scene);
  bool isValid(const ompl::base::State* state) const override;
  /// Collision queries made so far.
  long checks() const { return scratch_->checks(); }

 private:
  const Scene& scene_;
  std::unique_ptr<CollisionScratch> scratch_;
};

/// MotionChecker of FormationSpace motions; like FormationChecker, one per planning call. Motions
/// ending exactly at `start` or `goal` need only a valid end (MotionChecker::ExemptEnd).
class FormationMotionValidator : public ompl::base::MotionValidator {
 public:
  FormationMotionValidator(ompl::base::SpaceInformation* si, const Scene& scene,
                           double resolution_m, double clearance_m, const FormationState& start,
                           const FormationState& goal);

  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;

  const MotionChecker& checker() const { return checker_; }

 private:
  mutable MotionChecker checker_;
};

}  // namespace tetherplan
