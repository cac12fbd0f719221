#pragma once
// The rules a formation state can break: one table of identifiers and descriptions.

namespace tetherplan {

/// The first rule a formation state breaks, cheapest rules first (Scene::Check's order). The
/// numbers are those of the C ABI's tp_state_rule.
enum class StateRule {
  kValid = 0,
  kNonFinite,
  kOutOfBounds,  ///< the centre leaves the scenario's bounds
  kDistanceBelowMin,
  kDistanceAboveMax,
  kThetaBelowMin,
  kThetaAboveMax,
  kTautRope,        ///< d >= rope length
  kCollision,       ///< the V body touches an obstacle's surface
  kInsideObstacle,  ///< the V body lies wholly inside a closed obstacle
};

/// The number of StateRule values.
inline constexpr int kStateRuleCount = 10;

/// The rule's identifier, as path JSON, CSV readers, the CLI and Python spell it ("collision").
const char* StateRuleName(StateRule rule);

/// A sentence for messages ("the V body collides with an obstacle").
const char* ToString(StateRule rule);

}  // namespace tetherplan
