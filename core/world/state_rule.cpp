#include "core/world/state_rule.h"

namespace tetherplan {
namespace {

struct RuleText {
  StateRule rule;
  const char* name;
  const char* description;
};

constexpr RuleText kRules[kStateRuleCount] = {
    {StateRule::kValid, "valid", "valid"},
    {StateRule::kNonFinite, "non_finite", "a state component is not finite"},
    {StateRule::kOutOfBounds, "out_of_bounds", "the centre is outside the bounds"},
    {StateRule::kDistanceBelowMin, "distance_below_min", "distance d below its minimum"},
    {StateRule::kDistanceAboveMax, "distance_above_max", "distance d above its maximum"},
    {StateRule::kThetaBelowMin, "theta_below_min", "elevation theta below its minimum"},
    {StateRule::kThetaAboveMax, "theta_above_max", "elevation theta above its maximum"},
    {StateRule::kTautRope, "taut_rope", "the rope would be taut (d >= rope length)"},
    {StateRule::kCollision, "collision", "the V body collides with an obstacle"},
    {StateRule::kInsideObstacle, "inside_obstacle", "the V body lies inside a closed obstacle"},
};

constexpr bool TableInEnumOrder() {
  for (int i = 0; i < kStateRuleCount; ++i) {
    if (static_cast<int>(kRules[i].rule) != i) return false;
  }
  return static_cast<int>(StateRule::kInsideObstacle) == kStateRuleCount - 1;
}
static_assert(TableInEnumOrder(), "kRules must list every StateRule once, in enum order");

const RuleText* Find(StateRule rule) {
  const int i = static_cast<int>(rule);
  return i >= 0 && i < kStateRuleCount ? &kRules[i] : nullptr;
}

}  // namespace

const char* StateRuleName(StateRule rule) {
  const RuleText* text = Find(rule);
  return text ? text->name : "unknown";
}

const char* ToString(StateRule rule) {
  const RuleText* text = Find(rule);
  return text ? text->description : "unknown rule";
}

}  // namespace tetherplan
