#include "core/world/scenario.h"

#include "core/util/readable_file.h"
#include "core/util/validation.h"
#include "core/world/scenario_override.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace tetherplan {
namespace {

constexpr double kDegToRad = M_PI / 180;

// "a, b, c", for messages.
std::string JoinNames(const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& name : names) list += (list.empty() ? "" : ", ") + name;
  return list;
}

[[noreturn]] void ThrowInvalidScenario(const std::string& message) {
  throw ScenarioError(ScenarioError::Kind::kInvalid, message);
}

// The one rule for angles, in the file's degrees (yaw is wrapped on reading, so the reader
// checks it; ValidateScenario checks the rest).
void RequireAngle(const Validation& v, double degrees, const std::string& key) {
  const double most = scenario_range::kMaxAngleDeg;
  v.Require(degrees >= -most && degrees <= most, key,
            "in [" + FormatValue(-most) + ", " + FormatValue(most) + "] deg", degrees);
}

void ValidateObstacleCount(std::size_t count, const LoadLimits& limits, const Validation& v) {
  if (count > limits.max_obstacles) {
    v.Fail("obstacles", "lists " + std::to_string(count) + " obstacles, more than " +
                            std::to_string(limits.max_obstacles) + " (LoadLimits::max_obstacles)");
  }
}

// " (line 3)" for a node read from a file, "" otherwise; yaml-cpp counts lines from 0.
std::string LineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? "" : " (line " + std::to_string(mark.line + 1) + ")";
}

// Reads typed values out of YAML nodes with errors that name file, key and line. Remembers the
// last key it was asked for, so that an unexpected yaml-cpp exception can name it too.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const {
    ScenarioKeys(file_).Fail(key, problem);
  }
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& key,
                         const std::string& problem) const {
    Fail(key, problem + LineOf(node));
  }
  // The document is not the YAML a scenario is written in (kParse).
  [[noreturn]] void FailParse(const YAML::Node& node, const std::string& key,
                              const std::string& problem) const {
    throw ScenarioError(ScenarioError::Kind::kParse, Name(key) + " " + problem + LineOf(node));
  }

  // "scenario 'a.yaml': key 'body'", or "scenario 'a.yaml': the top level" for key "".
  std::string Name(const std::string& key) const {
    return key.empty() ? "scenario '" + file_ + "': the top level" : ScenarioKeys(file_).Name(key);
  }

  // A mapping whose keys are distinct strings among `allowed`. yaml-cpp keeps every pair of a
  // duplicated key (and map[key] answers the first), so duplicates are found here.
  void RequireMap(const YAML::Node& node, const std::string& key,
                  const std::set<std::string>& allowed) const {
    Note(key);
    if (!node.IsMap()) Fail(node, key, "must be a mapping");
    std::map<std::string, YAML::Mark> seen;
    for (const auto& item : node) {
      if (!item.first.IsScalar()) FailParse(item.first, key, "has a key that is not a string");
      const std::string name = item.first.Scalar();
      const std::string path = key.empty() ? name : key + "." + name;
      if (!allowed.count(name)) {
        std::string known;
        for (const std::string& a : allowed) known += (known.empty() ? "" : ", ") + a;
        Fail(item.first, path, "unknown key (known: " + known + ")");
      }
      const auto [previous, inserted] = seen.emplace(name, item.first.Mark());
      if (!inserted) {
        throw ScenarioError(ScenarioError::Kind::kParse,
                            Name(path) + " appears twice (lines " +
                                std::to_string(previous->second.line + 1) + " and " +
                                std::to_string(item.first.Mark().line + 1) + ")");
      }
    }
  }

  double Number(const YAML::Node& node, const std::string& key) const {
    Note(key);
    if (!node.IsScalar()) Fail(node, key, "must be a number");
    double value;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      Fail(node, key, "must be a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) Fail(node, key, "must be finite, got " + node.Scalar());
    return value;
  }

  double Number(const YAML::Node& map, const std::string& name, const std::string& key,
                double fallback) const {
    const YAML::Node node = map[name];
    return node ? Number(node, key) : fallback;
  }

  // An integer in [lo, hi]: a float (24.5) or a huge value is an error, not truncated.
  long long Integer(const YAML::Node& map, const std::string& name, const std::string& key,
                    long long lo, long long hi, long long fallback) const {
    const YAML::Node node = map[name];
    if (!node) return fallback;
    const double value = Number(node, key);
    if (value != std::floor(value) || value < static_cast<double>(lo) ||
        value > static_cast<double>(hi)) {
      Fail(node, key,
           "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
               node.Scalar());
    }
    return static_cast<long long>(value);
  }

  std::string String(const YAML::Node& node, const std::string& key,
                     const std::string& what) const {
    Note(key);
    if (!node.IsScalar()) Fail(node, key, "must be " + what);
    return node.Scalar();
  }

  std::vector<double> Numbers(const YAML::Node& node, const std::string& key, size_t n) const {
    Note(key);
    if (!node.IsSequence() || node.size() != n) {
      Fail(node, key, "must be a list of " + std::to_string(n) + " numbers");
    }
    std::vector<double> values;
    for (size_t i = 0; i < n; ++i)
      values.push_back(Number(node[i], key + "[" + std::to_string(i) + "]"));
    return values;
  }

  Eigen::Vector3d Vector3(const YAML::Node& node, const std::string& key) const {
    const std::vector<double> v = Numbers(node, key, 3);
    return Eigen::Vector3d(v[0], v[1], v[2]);
  }

  // Yaw is wrapped on reading, so its range is checked here, in the file's degrees.
  FormationState State(const YAML::Node& node, const std::string& key) const {
    const std::vector<double> v = Numbers(node, key, 6);
    RequireAngle(ScenarioKeys(file_), v[3], key + "[3]");
    FormationState s;
    s << v[0], v[1], v[2], WrapAngle(v[3] * kDegToRad), v[4], v[5] * kDegToRad;
    return s;
  }

  // map[name], which must be there; `parent` is the key of `map` ("" at the top level).
  const YAML::Node Required(const YAML::Node& map, const std::string& name,
                            const std::string& parent = "") const {
    const std::string key = parent.empty() ? name : parent + "." + name;
    Note(key);
    const YAML::Node node = map[name];
    if (!node) Fail(map, key, "is required");
    return node;
  }

  const std::string& file() const { return file_; }
  const std::string& last_key() const { return last_key_; }

 private:
  void Note(const std::string& key) const { last_key_ = key; }

  std::string file_;
  mutable std::string last_key_;
};

std::string Describe(const FormationState& s) {
  std::ostringstream out;
  out << "[" << s[0] << ", " << s[1] << ", " << s[2] << ", " << s[3] / kDegToRad << " deg, " << s[4]
      << ", " << s[5] / kDegToRad << " deg]";
  return out.str();
}

// The one size cap of a scenario document (LoadLimits::max_file_bytes).
void RequireYamlSize(const std::string& text, const std::string& path, std::uintmax_t max_bytes) {
  if (text.size() > max_bytes) {
    throw ScenarioError(ScenarioError::Kind::kInvalid, "scenario '" + path + "': is larger than " +
                                                           std::to_string(max_bytes) +
                                                           " bytes (LoadLimits::max_file_bytes)");
  }
}

// The text of a scenario file, or ScenarioError (kIo, kInvalid) naming the file. Read here
// rather than by YAML::LoadFile, so that the size cap holds for whatever is read.
std::string ReadYamlText(const std::string& path, std::uintmax_t max_bytes) {
  const std::string name = "scenario '" + path + "': ";
  if (const std::string problem = UnreadableFileProblem(path); !problem.empty()) {
    throw ScenarioError(ScenarioError::Kind::kIo, name + problem);
  }
  std::ifstream file(path, std::ios::binary);
  std::string text;
  std::vector<char> chunk(1 << 16);
  while (file && text.size() <= max_bytes) {
    file.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    text.append(chunk.data(), static_cast<size_t>(file.gcount()));
  }
  if (file.bad()) throw ScenarioError(ScenarioError::Kind::kIo, name + "cannot be read");
  RequireYamlSize(text, path, max_bytes);
  return text;
}

// The YAML document in `text`, or ScenarioError (kParse) naming the file.
YAML::Node ParseYaml(const std::string& text, const std::string& path) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(ScenarioError::Kind::kParse,
                        "scenario '" + path + "': not valid YAML: " + e.what());
  }
}

void ReadBody(const Reader& in, const YAML::Node& body, BodyParams* params) {
  in.RequireMap(body, "body", {"horizontal_offset", "thickness", "vertical_margin", "directions"});
  params->horizontal_offset_m =
      in.Number(body, "horizontal_offset", "body.horizontal_offset", params->horizontal_offset_m);
  params->thickness_m = in.Number(body, "thickness", "body.thickness", params->thickness_m);
  params->vertical_margin_m =
      in.Number(body, "vertical_margin", "body.vertical_margin", params->vertical_margin_m);
  // ValidateBodyParams checks the range; this only keeps the value an int.
  params->directions = static_cast<int>(
      in.Integer(body, "directions", "body.directions", std::numeric_limits<int>::min(),
                 std::numeric_limits<int>::max(), params->directions));
}

// The resolved path of an obstacle's mesh file, or a failure naming the key and the problem.
// `checked` holds the files found readable already: an obstacle list names few files, often
// many times.
std::string MeshPath(const Reader& in, const YAML::Node& mesh, const std::string& key,
                     const std::filesystem::path& directory, std::set<std::string>* checked) {
  std::filesystem::path path(in.String(mesh, key, "a file name"));
  if (path.is_relative()) path = directory / path;
  std::string resolved = path.lexically_normal().string();
  if (checked->count(resolved)) return resolved;
  if (const std::string problem = UnreadableFileProblem(resolved); !problem.empty()) {
    in.Fail(mesh, key, "file '" + resolved + "' " + problem);
  }
  checked->insert(resolved);
  return resolved;
}

std::vector<ObstacleSpec> ReadObstacles(const Reader& in, const YAML::Node& obstacles,
                                        const std::filesystem::path& directory,
                                        const LoadLimits& limits) {
  if (!obstacles.IsSequence()) in.Fail(obstacles, "obstacles", "must be a list");
  // Before reading any: a few aliases can list any number of obstacles.
  ValidateObstacleCount(obstacles.size(), limits, ScenarioKeys(in.file()));
  std::set<std::string> checked_files;
  std::vector<ObstacleSpec> specs;
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const std::string key = "obstacles[" + std::to_string(i) + "]";
    const YAML::Node item = obstacles[i];
    in.RequireMap(item, key, {"mesh", "position", "rpy_deg", "scale"});
    ObstacleSpec obstacle;
    obstacle.mesh_path =
        MeshPath(in, in.Required(item, "mesh", key), key + ".mesh", directory, &checked_files);
    if (item["position"]) obstacle.position_m = in.Vector3(item["position"], key + ".position");
    if (item["rpy_deg"])
      obstacle.rpy_rad = in.Vector3(item["rpy_deg"], key + ".rpy_deg") * kDegToRad;
    if (const YAML::Node scale = item["scale"]) {
      obstacle.scale = scale.IsScalar()
                           ? Eigen::Vector3d::Constant(in.Number(scale, key + ".scale"))
                           : in.Vector3(scale, key + ".scale");
    }
    specs.push_back(obstacle);
  }
  return specs;
}

void ReadPlanner(const Reader& in, const YAML::Node& planner, PlannerSettings* settings) {
  in.RequireMap(
      planner, "planner",
      {"algorithm", "time_limit_s", "seed", "simplify", "motion_resolution_m", "simplify_time_s"});
  if (const YAML::Node algorithm = planner["algorithm"]) {
    settings->algorithm = in.String(algorithm, "planner.algorithm", "a planner name");
  }
  settings->time_limit_s =
      in.Number(planner, "time_limit_s", "planner.time_limit_s", settings->time_limit_s);
  settings->seed = static_cast<std::uint32_t>(in.Integer(planner, "seed", "planner.seed", 0,
                                                         std::numeric_limits<std::uint32_t>::max(),
                                                         settings->seed));
  if (const YAML::Node simplify = planner["simplify"]) {
    in.String(simplify, "planner.simplify", "true or false");
    try {
      settings->simplify = simplify.as<bool>();
    } catch (const YAML::Exception&) {
      in.Fail(simplify, "planner.simplify",
              "must be true or false, got '" + simplify.Scalar() + "'");
    }
  }
  settings->motion_resolution_m = in.Number(
      planner, "motion_resolution_m", "planner.motion_resolution_m", settings->motion_resolution_m);
  settings->simplify_time_s =
      in.Number(planner, "simplify_time_s", "planner.simplify_time_s", settings->simplify_time_s);
}

// The `plant:` section (PlantParams), each key optional.
void ReadPlant(const Reader& in, const YAML::Node& plant, PlantParams* p) {
  in.RequireMap(plant, "plant",
                {"drag_scale", "attitude_time_constant_scale", "attitude_gain_scale",
                 "thrust_lag_s", "command_delay_s"});
  p->drag_scale = in.Number(plant, "drag_scale", "plant.drag_scale", p->drag_scale);
  p->attitude_time_constant_scale =
      in.Number(plant, "attitude_time_constant_scale", "plant.attitude_time_constant_scale",
                p->attitude_time_constant_scale);
  p->attitude_gain_scale =
      in.Number(plant, "attitude_gain_scale", "plant.attitude_gain_scale", p->attitude_gain_scale);
  p->thrust_lag_s = in.Number(plant, "thrust_lag_s", "plant.thrust_lag_s", p->thrust_lag_s);
  p->command_delay_s =
      in.Number(plant, "command_delay_s", "plant.command_delay_s", p->command_delay_s);
}

// The checker a name selects; its set of names is the rule, so it is checked here.
Checker ReadChecker(const Reader& in, const YAML::Node& node) {
  const std::string name = in.String(node, "checker", "a checker name");
  const std::vector<std::string>& names = CheckerNames();
  const auto found = std::find(names.begin(), names.end(), name);
  if (found == names.end()) {
    in.Fail(node, "checker",
            "names an unknown checker '" + name + "' (known: " + JoinNames(CheckerNames()) + ")");
  }
  return static_cast<Checker>(found - names.begin());
}

// Every key of the document, unvalidated but for types and YAML structure.
Scenario ReadScenario(const Reader& in, const YAML::Node& root, const LoadLimits& limits) {
  namespace fs = std::filesystem;
  const std::string& path = in.file();
  if (!root.IsMap()) {
    throw ScenarioError(ScenarioError::Kind::kParse, "scenario '" + path + "': must be a mapping");
  }
  in.RequireMap(root, "",
                {"name", "rope_length", "uav_radius", "body", "bounds", "distance", "theta_deg",
                 "obstacles", "start", "goal", "planner", "limits", "uav_mass_kg",
                 "rope_mass_kg_per_m", "plant", "checker"});
  Scenario s;
  s.source_path = path;
  const fs::path directory = fs::absolute(fs::path(path)).parent_path();
  s.name =
      root["name"] ? in.String(root["name"], "name", "a string") : fs::path(path).stem().string();
  s.rope_length_m = in.Number(in.Required(root, "rope_length"), "rope_length");
  s.body.uav_radius_m = in.Number(in.Required(root, "uav_radius"), "uav_radius");
  if (const YAML::Node body = root["body"]) ReadBody(in, body, &s.body);

  const YAML::Node bounds = in.Required(root, "bounds");
  in.RequireMap(bounds, "bounds", {"min", "max"});
  s.bounds_min_m = in.Vector3(in.Required(bounds, "min", "bounds"), "bounds.min");
  s.bounds_max_m = in.Vector3(in.Required(bounds, "max", "bounds"), "bounds.max");
  const std::vector<double> distance = in.Numbers(in.Required(root, "distance"), "distance", 2);
  s.limits.distance_min_m = distance[0];
  s.limits.distance_max_m = distance[1];
  if (const YAML::Node theta = root["theta_deg"]) {
    const std::vector<double> t = in.Numbers(theta, "theta_deg", 2);
    s.limits.theta_min_rad = t[0] * kDegToRad;
    s.limits.theta_max_rad = t[1] * kDegToRad;
  }

  if (const YAML::Node obstacles = root["obstacles"]) {
    s.obstacles = ReadObstacles(in, obstacles, directory, limits);
  }
  s.start = in.State(in.Required(root, "start"), "start");
  s.goal = in.State(in.Required(root, "goal"), "goal");

  if (const YAML::Node planner = root["planner"]) ReadPlanner(in, planner, &s.planner);
  if (const YAML::Node flight = root["limits"]) {
    in.RequireMap(flight, "limits", {"v_max", "a_max"});
    s.flight.v_max_mps = in.Number(flight, "v_max", "limits.v_max", s.flight.v_max_mps);
    s.flight.a_max_mps2 = in.Number(flight, "a_max", "limits.a_max", s.flight.a_max_mps2);
  }
  s.uav_mass_kg = in.Number(root, "uav_mass_kg", "uav_mass_kg", s.uav_mass_kg);
  s.rope_mass_kg_per_m =
      in.Number(root, "rope_mass_kg_per_m", "rope_mass_kg_per_m", s.rope_mass_kg_per_m);
  if (const YAML::Node plant = root["plant"]) ReadPlant(in, plant, &s.plant);
  if (const YAML::Node checker = root["checker"]) s.checker = ReadChecker(in, checker);
  return s;
}

// lo <= |value| <= hi, the message quoting both.
void MagnitudeInRange(const Validation& v, double value, double lo, double hi,
                      const std::string& key, const std::string& unit) {
  v.Require(std::abs(value) >= lo && std::abs(value) <= hi, key,
            "of magnitude in [" + FormatValue(lo) + ", " + FormatValue(hi) + "]" + unit, value);
}

void ValidateObstacles(const Scenario& s, const LoadLimits& limits, const Validation& v) {
  namespace r = scenario_range;
  ValidateObstacleCount(s.obstacles.size(), limits, v);
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    const ObstacleSpec& o = s.obstacles[i];
    const std::string key = "obstacles[" + std::to_string(i) + "]";
    for (int a = 0; a < 3; ++a) {
      const std::string axis = "[" + std::to_string(a) + "]";
      v.InRange(o.position_m[a], -r::kMaxCoordinateM, r::kMaxCoordinateM, key + ".position" + axis);
      RequireAngle(v, o.rpy_rad[a] / kDegToRad, key + ".rpy_deg" + axis);
      MagnitudeInRange(v, o.scale[a], r::kMinScale, r::kMaxScale, key + ".scale" + axis, "");
    }
  }
}

}  // namespace

Validation ScenarioKeys(const std::string& source_path) {
  return Validation(
      "scenario '" + (source_path.empty() ? std::string("<in memory>") : source_path) + "': key '",
      "'", &ThrowInvalidScenario);
}

const std::vector<std::string>& PlannerNames() {
  static const std::vector<std::string> names = {
      "rrt", "rrtconnect", "rrtstar", "informed_rrtstar", "bitstar", "prm", "lazyprm", "kpiece"};
  return names;
}

const std::vector<std::string>& CheckerNames() {
  static const std::vector<std::string> names = {"sat", "fcl"};
  return names;
}

std::string PlannerNameList() { return JoinNames(PlannerNames()); }

Scenario LoadScenario(const std::string& path) { return LoadScenario(path, LoadLimits{}); }

Scenario LoadScenario(const std::string& path, const LoadLimits& limits) {
  return ParseScenario(ReadYamlText(path, limits.max_file_bytes), path, limits);
}

Scenario LoadScenario(const std::string& path, const LoadLimits& limits,
                      const std::vector<ScenarioOverride>& overrides) {
  return ParseScenario(ReadYamlText(path, limits.max_file_bytes), path, limits, overrides);
}

Scenario ParseScenario(const std::string& yaml_text, const std::string& path,
                       const LoadLimits& limits, const std::vector<ScenarioOverride>& overrides) {
  RequireYamlSize(yaml_text, path, limits.max_file_bytes);
  const YAML::Node root = ParseYaml(yaml_text, path);
  SpliceOverrides(root, overrides, path);
  const Reader in(path);
  Scenario s;
  try {
    s = ReadScenario(in, root, limits);
    ValidateScenario(s, limits);
  } catch (const YAML::Exception& e) {
    // Every yaml-cpp call above is guarded; this names the file, key and line of any other.
    throw ScenarioError(ScenarioError::Kind::kParse,
                        in.Name(in.last_key()) + " cannot be read (line " +
                            std::to_string(e.mark.line + 1) + "): " + e.what());
  } catch (const ScenarioError& e) {
    // The value at fault may be the file's, made invalid by an override of another key.
    const std::string message = e.what();
    const bool names_an_override =
        std::any_of(overrides.begin(), overrides.end(), [&](const ScenarioOverride& o) {
          return message.find("key '" + o.key + "'") != std::string::npos;
        });
    if (overrides.empty() || e.kind() != ScenarioError::Kind::kInvalid || names_an_override) throw;
    throw ScenarioError(e.kind(), message + " (with the overrides " + DescribeOverrides(overrides) +
                                      "; values that depend on them are not adjusted: "
                                      "override those too)");
  }
  return s;
}

void ValidateScenario(const Scenario& s, const LoadLimits& limits) {
  namespace r = scenario_range;
  const Validation v = ScenarioKeys(s.source_path);
  v.InRange(s.rope_length_m, r::kMinLengthM, r::kMaxLengthM, "rope_length");
  ValidateBodyParams(s.body, v.Renamed({{"uav_radius_m", "uav_radius"},
                                        {"horizontal_offset_m", "body.horizontal_offset"},
                                        {"thickness_m", "body.thickness"},
                                        {"vertical_margin_m", "body.vertical_margin"},
                                        {"directions", "body.directions"}}));
  for (int i = 0; i < 3; ++i) {
    const std::string axis = "[" + std::to_string(i) + "]";
    v.InRange(s.bounds_min_m[i], -r::kMaxCoordinateM, r::kMaxCoordinateM, "bounds.min" + axis);
    v.InRange(s.bounds_max_m[i], -r::kMaxCoordinateM, r::kMaxCoordinateM, "bounds.max" + axis);
    v.Require(s.bounds_min_m[i] < s.bounds_max_m[i], "bounds.max" + axis,
              "above bounds.min" + axis + " = " + FormatValue(s.bounds_min_m[i]),
              s.bounds_max_m[i]);
  }
  v.InRange(s.limits.distance_min_m, r::kMinLengthM, r::kMaxLengthM, "distance");
  ValidateLimits(s.limits, s.rope_length_m,
                 v.Renamed({{"rope_length_m", "rope_length"},
                            {"distance_min_m", "distance"},
                            {"distance_max_m", "distance"},
                            {"theta_min_rad", "theta_deg"},
                            {"theta_max_rad", "theta_deg"}}));
  ValidateObstacles(s, limits, v);
  for (const auto& [key, state] : {std::pair<std::string, FormationState>{"start", s.start},
                                   std::pair<std::string, FormationState>{"goal", s.goal}}) {
    v.Require(state.allFinite(), key, "finite");
    if ((state.head<3>().array() < s.bounds_min_m.array()).any() ||
        (state.head<3>().array() > s.bounds_max_m.array()).any()) {
      v.Fail(key, "has its centre outside bounds: " + Describe(state));
    }
    RequireAngle(v, state[kYaw] / kDegToRad, key + "[3]");
    v.InRange(state[kDistance], r::kMinLengthM, r::kMaxLengthM, key + "[4]");
    RequireAngle(v, state[kTheta] / kDegToRad, key + "[5]");
  }
  const auto& names = PlannerNames();
  if (std::find(names.begin(), names.end(), s.planner.algorithm) == names.end()) {
    v.Fail("planner.algorithm", "names an unknown planner '" + s.planner.algorithm +
                                    "' (known: " + PlannerNameList() + ")");
  }
  v.Require(s.planner.time_limit_s > 0 && s.planner.time_limit_s <= r::kMaxTimeS,
            "planner.time_limit_s", "in (0, " + FormatValue(r::kMaxTimeS) + "] s",
            s.planner.time_limit_s);
  v.InRange(s.planner.motion_resolution_m, r::kMinMotionResolutionM, r::kMaxMotionResolutionM,
            "planner.motion_resolution_m");
  v.InRange(s.planner.simplify_time_s, 0, r::kMaxTimeS, "planner.simplify_time_s");
  // An in-code scenario can hold any value of the enum's type.
  const int checker = static_cast<int>(s.checker);
  v.Require(checker >= 0 && checker < static_cast<int>(CheckerNames().size()), "checker",
            "one of " + JoinNames(CheckerNames()), checker);
  v.InRange(s.flight.v_max_mps, r::kMinSpeedMps, r::kMaxSpeedMps, "limits.v_max");
  v.InRange(s.flight.a_max_mps2, r::kMinAccelerationMps2, r::kMaxAccelerationMps2, "limits.a_max");
  v.InRange(s.uav_mass_kg, r::kMinMassKg, r::kMaxMassKg, "uav_mass_kg");
  v.InRange(s.rope_mass_kg_per_m, r::kMinLinearDensityKgPerM, r::kMaxLinearDensityKgPerM,
            "rope_mass_kg_per_m");
  ValidatePlantParams(
      s.plant, v.Renamed({{"drag_scale", "plant.drag_scale"},
                          {"attitude_time_constant_scale", "plant.attitude_time_constant_scale"},
                          {"attitude_gain_scale", "plant.attitude_gain_scale"},
                          {"thrust_lag_s", "plant.thrust_lag_s"},
                          {"command_delay_s", "plant.command_delay_s"}}));
}

Scenario WithTrackingMargin(Scenario scenario, double margin_m) {
  Validation("WithTrackingMargin: ").NonNegative(margin_m, "margin_m");
  scenario.body.uav_radius_m += margin_m;
  scenario.body.horizontal_offset_m += margin_m;
  scenario.body.vertical_margin_m += margin_m;
  scenario.body.thickness_m += 2 * margin_m;
  return scenario;
}

}  // namespace tetherplan
