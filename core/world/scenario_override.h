#pragma once
// Overrides of scenario keys: values given beside a scenario file (the CLI's --set KEY=VALUE,
// Scene.load(overrides=...)) spliced into its YAML document before it is read, so that they
// are validated exactly as the file's own values are.

#include "core/world/scenario.h"

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace tetherplan {

/// Replaces, in the document `root` refers to (changed in place: a YAML::Node is a reference), the
/// node at each override's key by its value read as YAML, in order (a later override of a key
/// wins). A key is dotted (`body.thickness`) and may index a list element that exists
/// (`distance[1]`, `obstacles[0].position`); missing mappings on the way are created, and an
/// unknown name is left for the strict reader to reject. Throws ScenarioError naming the key:
/// kParse for a malformed key or value, kInvalid for a key that passes through a value that is not
/// a mapping or a list.
void SpliceOverrides(const YAML::Node& root, const std::vector<ScenarioOverride>& overrides,
                     const std::string& path);

/// "rope_length=1, body.thickness=0.2", for messages.
std::string DescribeOverrides(const std::vector<ScenarioOverride>& overrides);

}  // namespace tetherplan
