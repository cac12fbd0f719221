#include "core/world/scenario.h"

#include "core/util/validation.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

namespace tetherplan {
namespace {

constexpr double kDegToRad = M_PI / 180;

[[noreturn]] void ThrowInvalidScenario(const std::string& message) {
  throw ScenarioError(ScenarioError::Kind::kInvalid, message);
}

// Messages name the file and the key: "scenario 'a.yaml': key 'rope_length' must be ...".
Validation ScenarioKeys(const std::string& file) {
  return Validation("scenario '" + (file.empty() ? std::string("<in memory>") : file) + "': key '",
                    "'", &ThrowInvalidScenario);
}

// Reads typed values out of YAML nodes with errors that name file and key.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const {
    ScenarioKeys(file_).Fail(key, problem);
  }

  void RequireMap(const YAML::Node& node, const std::string& key,
                  const std::set<std::string>& allowed) const {
    if (!node.IsMap()) Fail(key, "must be a mapping");
    for (const auto& item : node) {
      const std::string name = item.first.as<std::string>();
      if (!allowed.count(name)) {
        std::string known;
        for (const std::string& a : allowed) known += (known.empty() ? "" : ", ") + a;
        Fail(key.empty() ? name : key + "." + name, "unknown key (known: " + known + ")");
      }
    }
  }

  double Number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) Fail(key, "must be a number");
    double value;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      Fail(key, "must be a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) Fail(key, "must be finite, got " + node.Scalar());
    return value;
  }

  double Number(const YAML::Node& map, const std::string& name, const std::string& key,
                double fallback) const {
    const YAML::Node node = map[name];
    return node ? Number(node, key) : fallback;
  }

  std::vector<double> Numbers(const YAML::Node& node, const std::string& key, size_t n) const {
    if (!node.IsSequence() || node.size() != n) {
      Fail(key, "must be a list of " + std::to_string(n) + " numbers");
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

  FormationState State(const YAML::Node& node, const std::string& key) const {
    const std::vector<double> v = Numbers(node, key, 6);
    FormationState s;
    s << v[0], v[1], v[2], WrapAngle(v[3] * kDegToRad), v[4], v[5] * kDegToRad;
    return s;
  }

  const YAML::Node Required(const YAML::Node& map, const std::string& name) const {
    const YAML::Node node = map[name];
    if (!node) Fail(name, "is required");
    return node;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

std::string Describe(const FormationState& s) {
  std::ostringstream out;
  out << "[" << s[0] << ", " << s[1] << ", " << s[2] << ", " << s[3] / kDegToRad << " deg, " << s[4]
      << ", " << s[5] / kDegToRad << " deg]";
  return out.str();
}

// The YAML document of a scenario file, or ScenarioError (kIo, kParse) naming the file.
YAML::Node ReadYaml(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw ScenarioError(ScenarioError::Kind::kIo, "scenario '" + path + "': no such file");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(ScenarioError::Kind::kParse,
                        "scenario '" + path + "': not valid YAML: " + e.what());
  } catch (const YAML::BadFile&) {
    throw ScenarioError(ScenarioError::Kind::kIo, "scenario '" + path + "': cannot be read");
  }
  return root;
}

void ReadBody(const Reader& in, const YAML::Node& body, BodyParams* params) {
  in.RequireMap(body, "body", {"horizontal_offset", "thickness", "vertical_margin", "directions"});
  params->horizontal_offset_m =
      in.Number(body, "horizontal_offset", "body.horizontal_offset", params->horizontal_offset_m);
  params->thickness_m = in.Number(body, "thickness", "body.thickness", params->thickness_m);
  params->vertical_margin_m =
      in.Number(body, "vertical_margin", "body.vertical_margin", params->vertical_margin_m);
  const double directions = in.Number(body, "directions", "body.directions", params->directions);
  ScenarioKeys(in.file()).Require(
      directions == std::floor(directions) && std::abs(directions) < 1e6, "body.directions",
      "an integer", directions);
  params->directions = static_cast<int>(directions);
}

std::vector<ObstacleSpec> ReadObstacles(const Reader& in, const YAML::Node& obstacles,
                                        const std::filesystem::path& directory) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<ObstacleSpec> specs;
  if (!obstacles.IsSequence()) in.Fail("obstacles", "must be a list");
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const std::string key = "obstacles[" + std::to_string(i) + "]";
    const YAML::Node item = obstacles[i];
    in.RequireMap(item, key, {"mesh", "position", "rpy_deg", "scale"});
    ObstacleSpec obstacle;
    const YAML::Node mesh = in.Required(item, "mesh");
    if (!mesh.IsScalar()) in.Fail(key + ".mesh", "must be a file name");
    fs::path mesh_path(mesh.Scalar());
    if (mesh_path.is_relative()) mesh_path = directory / mesh_path;
    if (!fs::is_regular_file(mesh_path, ec)) {
      in.Fail(key + ".mesh", "file '" + mesh_path.string() + "' does not exist");
    }
    obstacle.mesh_path = mesh_path.lexically_normal().string();
    if (item["position"]) obstacle.position_m = in.Vector3(item["position"], key + ".position");
    if (item["rpy_deg"])
      obstacle.rpy_rad = in.Vector3(item["rpy_deg"], key + ".rpy_deg") * kDegToRad;
    if (const YAML::Node scale = item["scale"]) {
      obstacle.scale = scale.IsScalar()
                           ? Eigen::Vector3d::Constant(in.Number(scale, key + ".scale"))
                           : in.Vector3(scale, key + ".scale");
      if ((obstacle.scale.array() == 0).any()) in.Fail(key + ".scale", "must not be zero");
    }
    specs.push_back(obstacle);
  }
  return specs;
}

void ReadPlanner(const Reader& in, const YAML::Node& planner, PlannerSettings* settings) {
  in.RequireMap(
      planner, "planner",
      {"algorithm", "time_limit_s", "seed", "simplify", "motion_resolution_m", "simplify_time_s"});
  if (const YAML::Node algorithm = planner["algorithm"]) settings->algorithm = algorithm.Scalar();
  settings->time_limit_s =
      in.Number(planner, "time_limit_s", "planner.time_limit_s", settings->time_limit_s);
  const double seed = in.Number(planner, "seed", "planner.seed", settings->seed);
  if (seed < 0 || seed > 4294967295.0 || seed != std::floor(seed)) {
    in.Fail("planner.seed", "must be an integer in [0, 2^32), got " + std::to_string(seed));
  }
  settings->seed = static_cast<std::uint32_t>(seed);
  if (const YAML::Node simplify = planner["simplify"]) {
    try {
      settings->simplify = simplify.as<bool>();
    } catch (const YAML::Exception&) {
      in.Fail("planner.simplify", "must be true or false, got '" + simplify.Scalar() + "'");
    }
  }
  settings->motion_resolution_m = in.Number(
      planner, "motion_resolution_m", "planner.motion_resolution_m", settings->motion_resolution_m);
  settings->simplify_time_s =
      in.Number(planner, "simplify_time_s", "planner.simplify_time_s", settings->simplify_time_s);
}

}  // namespace

const std::vector<std::string>& PlannerNames() {
  static const std::vector<std::string> names = {
      "rrt", "rrtconnect", "rrtstar", "informed_rrtstar", "bitstar", "prm", "lazyprm", "kpiece"};
  return names;
}

Scenario LoadScenario(const std::string& path) {
  namespace fs = std::filesystem;
  const YAML::Node root = ReadYaml(path);
  const Reader in(path);
  if (!root.IsMap()) {
    throw ScenarioError(ScenarioError::Kind::kParse, "scenario '" + path + "': must be a mapping");
  }
  in.RequireMap(root, "",
                {"name", "rope_length", "uav_radius", "body", "bounds", "distance", "theta_deg",
                 "obstacles", "start", "goal", "planner", "limits"});
  Scenario s;
  s.source_path = path;
  const fs::path directory = fs::absolute(fs::path(path)).parent_path();
  try {
    s.name = root["name"] ? root["name"].as<std::string>() : fs::path(path).stem().string();
  } catch (const YAML::Exception&) {
    in.Fail("name", "must be a string");
  }
  s.rope_length_m = in.Number(in.Required(root, "rope_length"), "rope_length");
  s.body.uav_radius_m = in.Number(in.Required(root, "uav_radius"), "uav_radius");
  if (const YAML::Node body = root["body"]) ReadBody(in, body, &s.body);

  const YAML::Node bounds = in.Required(root, "bounds");
  in.RequireMap(bounds, "bounds", {"min", "max"});
  s.bounds_min_m = in.Vector3(in.Required(bounds, "min"), "bounds.min");
  s.bounds_max_m = in.Vector3(in.Required(bounds, "max"), "bounds.max");
  const std::vector<double> distance = in.Numbers(in.Required(root, "distance"), "distance", 2);
  s.limits.distance_min_m = distance[0];
  s.limits.distance_max_m = distance[1];
  if (const YAML::Node theta = root["theta_deg"]) {
    const std::vector<double> t = in.Numbers(theta, "theta_deg", 2);
    s.limits.theta_min_rad = t[0] * kDegToRad;
    s.limits.theta_max_rad = t[1] * kDegToRad;
  }

  if (const YAML::Node obstacles = root["obstacles"]) {
    s.obstacles = ReadObstacles(in, obstacles, directory);
  }
  s.start = in.State(in.Required(root, "start"), "start");
  s.goal = in.State(in.Required(root, "goal"), "goal");

  if (const YAML::Node planner = root["planner"]) ReadPlanner(in, planner, &s.planner);
  if (const YAML::Node limits = root["limits"]) {
    in.RequireMap(limits, "limits", {"v_max", "a_max"});
    s.flight.v_max_mps = in.Number(limits, "v_max", "limits.v_max", s.flight.v_max_mps);
    s.flight.a_max_mps2 = in.Number(limits, "a_max", "limits.a_max", s.flight.a_max_mps2);
  }
  ValidateScenario(s);
  return s;
}

void ValidateScenario(const Scenario& s) {
  const Validation v = ScenarioKeys(s.source_path);
  v.Positive(s.rope_length_m, "rope_length");
  ValidateBodyParams(s.body, v.Renamed({{"uav_radius_m", "uav_radius"},
                                        {"horizontal_offset_m", "body.horizontal_offset"},
                                        {"thickness_m", "body.thickness"},
                                        {"vertical_margin_m", "body.vertical_margin"},
                                        {"directions", "body.directions"}}));
  for (int i = 0; i < 3; ++i) {
    const std::string axis = "[" + std::to_string(i) + "]";
    v.Finite(s.bounds_min_m[i], "bounds.min" + axis);
    v.Finite(s.bounds_max_m[i], "bounds.max" + axis);
    v.Require(s.bounds_min_m[i] < s.bounds_max_m[i], "bounds.max" + axis,
              "above bounds.min" + axis + " = " + FormatValue(s.bounds_min_m[i]),
              s.bounds_max_m[i]);
  }
  ValidateLimits(s.limits, s.rope_length_m,
                 v.Renamed({{"rope_length_m", "rope_length"},
                            {"distance_min_m", "distance"},
                            {"distance_max_m", "distance"},
                            {"theta_min_rad", "theta_deg"},
                            {"theta_max_rad", "theta_deg"}}));
  for (const auto& [key, state] : {std::pair<std::string, FormationState>{"start", s.start},
                                   std::pair<std::string, FormationState>{"goal", s.goal}}) {
    v.Require(state.allFinite(), key, "finite");
    if ((state.head<3>().array() < s.bounds_min_m.array()).any() ||
        (state.head<3>().array() > s.bounds_max_m.array()).any()) {
      v.Fail(key, "has its centre outside bounds: " + Describe(state));
    }
  }
  const auto& names = PlannerNames();
  if (std::find(names.begin(), names.end(), s.planner.algorithm) == names.end()) {
    std::string known;
    for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
    v.Fail("planner.algorithm",
           "names an unknown planner '" + s.planner.algorithm + "' (known: " + known + ")");
  }
  v.Positive(s.planner.time_limit_s, "planner.time_limit_s");
  v.Positive(s.planner.motion_resolution_m, "planner.motion_resolution_m");
  v.NonNegative(s.planner.simplify_time_s, "planner.simplify_time_s");
  v.Positive(s.flight.v_max_mps, "limits.v_max");
  v.Positive(s.flight.a_max_mps2, "limits.a_max");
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
