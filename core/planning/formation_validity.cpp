#include "core/planning/formation_validity.h"

#include "core/geometry/formation_segment.h"
#include "core/planning/formation_space.h"

namespace tetherplan {

namespace ob = ompl::base;

FormationChecker::FormationChecker(ob::SpaceInformation* si, const Scene& scene)
    : ob::StateValidityChecker(si),
      scene_(scene),
      scratch_(std::make_unique<CollisionScratch>(scene)) {}

bool FormationChecker::isValid(const ob::State* state) const {
  return scene_.Check(FromOmpl(state), scratch_.get()) == StateRule::kValid;
}

FormationMotionValidator::FormationMotionValidator(ob::SpaceInformation* si, const Scene& scene,
                                                   double resolution_m, double clearance_m,
                                                   const FormationState& start,
                                                   const FormationState& goal)
    : ob::MotionValidator(si), checker_(scene, resolution_m, clearance_m) {
  checker_.ExemptEnd(start);
  checker_.ExemptEnd(goal);
}

bool FormationMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2) const {
  const bool ok = checker_.IsValid(FromOmpl(s1), FromOmpl(s2));
  ++(ok ? valid_ : invalid_);
  return ok;
}

bool FormationMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2,
                                           std::pair<ob::State*, double>& last_valid) const {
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

}  // namespace tetherplan
