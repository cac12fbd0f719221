#pragma once
// The path JSON file: what a planning result is saved as.

#include "core/planning/formation_planner.h"

#include <string>

namespace tetherplan {

/// Writes the path as JSON (keys: scenario, rope_length, status, failed_rule and
/// failed_rule_message for an invalid start or goal, formation, uav1, uav2, stats, then
/// provenance (result.provenance and the library version; null for what is unknown) and units;
/// docs/outputs.md lists every key) to `path`
/// atomically (a temporary file in the same directory, then rename). Numbers are written at
/// full precision (they read back bit for bit). Throws std::runtime_error naming the file on
/// failure, or naming the field when a number is not finite (then nothing is written).
void WritePathJson(const std::string& path, const std::string& scenario_name, double rope_length_m,
                   const PlanResult& result);

}  // namespace tetherplan
