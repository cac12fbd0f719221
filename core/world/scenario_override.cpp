#include "core/world/scenario_override.h"

#include <cctype>
#include <cstddef>
#include <optional>

namespace tetherplan {
namespace {

// One step of a key: a mapping's name or a list's index.
struct Step {
  std::string name;
  std::optional<std::size_t> index;
};

[[noreturn]] void Fail(ScenarioError::Kind kind, const std::string& path, const std::string& key,
                       const std::string& problem) {
  throw ScenarioError(kind, "scenario '" + path + "': override of key '" + key + "' " + problem);
}

// "a.b[2].c" as {a}, {b}, {[2]}, {c}.
std::vector<Step> ParseKey(const std::string& key, const std::string& path) {
  std::vector<Step> steps;
  std::size_t i = 0;
  const auto malformed = [&] {
    Fail(ScenarioError::Kind::kParse, path, key,
         "is not a key: write names joined by '.', list elements as [index] "
         "(body.thickness, distance[1])");
  };
  while (i < key.size()) {
    if (key[i] == '[') {
      const std::size_t close = key.find(']', i);
      if (steps.empty() || close == std::string::npos || close == i + 1) malformed();
      std::size_t index = 0;
      for (std::size_t j = i + 1; j < close; ++j) {
        if (!std::isdigit(static_cast<unsigned char>(key[j])) || index > 1'000'000) malformed();
        index = 10 * index + static_cast<std::size_t>(key[j] - '0');
      }
      steps.push_back({"", index});
      i = close + 1;
      if (i < key.size() && key[i] != '.' && key[i] != '[') malformed();
    } else {
      if (key[i] == '.') {
        if (steps.empty()) malformed();
        ++i;
      }
      const std::size_t end = key.find_first_of(".[", i);
      const std::string name = key.substr(i, end == std::string::npos ? end : end - i);
      if (name.empty()) malformed();
      steps.push_back({name, std::nullopt});
      i = end == std::string::npos ? key.size() : end;
    }
  }
  if (steps.empty()) malformed();
  return steps;
}

// A copy of `node` built in code: it has no marks, so that messages about it cite no line of
// the override's own one-line text as if it were the file's.
YAML::Node Unmarked(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return YAML::Node(node.Scalar());
    case YAML::NodeType::Sequence: {
      YAML::Node copy(YAML::NodeType::Sequence);
      for (const YAML::Node& item : node) copy.push_back(Unmarked(item));
      return copy;
    }
    case YAML::NodeType::Map: {
      YAML::Node copy(YAML::NodeType::Map);
      for (const auto& item : node) copy[Unmarked(item.first)] = Unmarked(item.second);
      return copy;
    }
    default:
      return YAML::Node(YAML::NodeType::Null);
  }
}

YAML::Node ParseValue(const ScenarioOverride& o, const std::string& path) {
  try {
    return Unmarked(YAML::Load(o.value));
  } catch (const YAML::Exception& e) {
    Fail(ScenarioError::Kind::kParse, path, o.key,
         "has a value that is not valid YAML ('" + o.value + "'): " + e.msg);
  }
}

// The step's child of `node`, created (as null) when a mapping lacks it.
YAML::Node Child(YAML::Node node, const Step& step, const std::string& walked,
                 const ScenarioOverride& o, const std::string& path) {
  if (step.index) {
    if (!node.IsSequence() || *step.index >= node.size()) {
      Fail(ScenarioError::Kind::kInvalid, path, o.key,
           "indexes '" + walked + "', which is not a list with an element " +
               std::to_string(*step.index));
    }
    return node[*step.index];
  }
  // Assigning to a node shares the assigned data: the mapping made here is the parent's entry.
  if (!node.IsDefined() || node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
  if (!node.IsMap()) {
    Fail(ScenarioError::Kind::kInvalid, path, o.key,
         "names a key inside '" + walked + "', which is not a mapping");
  }
  return node[step.name];
}

}  // namespace

void SpliceOverrides(const YAML::Node& root, const std::vector<ScenarioOverride>& overrides,
                     const std::string& path) {
  for (const ScenarioOverride& o : overrides) {
    const std::vector<Step> steps = ParseKey(o.key, path);
    const YAML::Node value = ParseValue(o, path);
    YAML::Node node;
    node.reset(root);
    std::string walked;
    for (const Step& step : steps) {
      YAML::Node child = Child(node, step, walked.empty() ? "the top level" : walked, o, path);
      walked += step.index ? "[" + std::to_string(*step.index) + "]"
                           : (walked.empty() ? "" : ".") + step.name;
      node.reset(child);
    }
    node = value;  // `node` is still the parent's entry: assigning replaces the entry's value
  }
}

std::string DescribeOverrides(const std::vector<ScenarioOverride>& overrides) {
  std::string text;
  for (const ScenarioOverride& o : overrides) {
    text += (text.empty() ? "" : ", ") + o.key + "=" + o.value;
  }
  return text;
}

}  // namespace tetherplan
