#include "core/world/scenario.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

namespace tetherplan {
namespace {

constexpr double kDegToRad = M_PI / 180;

// Reads typed values out of YAML nodes with errors that name file and key.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const {
    throw ScenarioError(ScenarioError::Kind::kInvalid,
                        "scenario '" + file_ + "': key '" + key + "': " + problem);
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

}  // namespace

const std::vector<std::string>& PlannerNames() {
  static const std::vector<std::string> names = {
      "rrt", "rrtconnect", "rrtstar", "informed_rrtstar", "bitstar", "prm", "lazyprm", "kpiece"};
  return names;
}

Scenario LoadScenario(const std::string& path) {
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
  if (!(s.rope_length_m > 0))
    in.Fail("rope_length", "must be > 0, got " + std::to_string(s.rope_length_m));
  s.body.uav_radius_m = in.Number(in.Required(root, "uav_radius"), "uav_radius");
  if (!(s.body.uav_radius_m > 0))
    in.Fail("uav_radius", "must be > 0, got " + std::to_string(s.body.uav_radius_m));
  if (const YAML::Node body = root["body"]) {
    in.RequireMap(body, "body",
                  {"horizontal_offset", "thickness", "vertical_margin", "directions"});
    s.body.horizontal_offset_m =
        in.Number(body, "horizontal_offset", "body.horizontal_offset", s.body.horizontal_offset_m);
    s.body.thickness_m = in.Number(body, "thickness", "body.thickness", s.body.thickness_m);
    s.body.vertical_margin_m =
        in.Number(body, "vertical_margin", "body.vertical_margin", s.body.vertical_margin_m);
    s.body.directions =
        static_cast<int>(in.Number(body, "directions", "body.directions", s.body.directions));
  }
  try {
    ValidateBodyParams(s.body);
  } catch (const std::invalid_argument& e) {
    in.Fail("body", e.what());
  }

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
      s.obstacles.push_back(obstacle);
    }
  }
  s.start = in.State(in.Required(root, "start"), "start");
  s.goal = in.State(in.Required(root, "goal"), "goal");

  if (const YAML::Node planner = root["planner"]) {
    in.RequireMap(planner, "planner",
                  {"algorithm", "time_limit_s", "seed", "simplify", "motion_resolution_m",
                   "simplify_time_s"});
    if (const YAML::Node algorithm = planner["algorithm"]) s.planner.algorithm = algorithm.Scalar();
    s.planner.time_limit_s =
        in.Number(planner, "time_limit_s", "planner.time_limit_s", s.planner.time_limit_s);
    const double seed = in.Number(planner, "seed", "planner.seed", s.planner.seed);
    if (seed < 0 || seed > 4294967295.0 || seed != std::floor(seed)) {
      in.Fail("planner.seed", "must be an integer in [0, 2^32), got " + std::to_string(seed));
    }
    s.planner.seed = static_cast<std::uint32_t>(seed);
    if (const YAML::Node simplify = planner["simplify"]) {
      try {
        s.planner.simplify = simplify.as<bool>();
      } catch (const YAML::Exception&) {
        in.Fail("planner.simplify", "must be true or false, got '" + simplify.Scalar() + "'");
      }
    }
    s.planner.motion_resolution_m =
        in.Number(planner, "motion_resolution_m", "planner.motion_resolution_m",
                  s.planner.motion_resolution_m);
    s.planner.simplify_time_s =
        in.Number(planner, "simplify_time_s", "planner.simplify_time_s", s.planner.simplify_time_s);
  }
  if (const YAML::Node limits = root["limits"]) {
    in.RequireMap(limits, "limits", {"v_max", "a_max"});
    s.flight.v_max_mps = in.Number(limits, "v_max", "limits.v_max", s.flight.v_max_mps);
    s.flight.a_max_mps2 = in.Number(limits, "a_max", "limits.a_max", s.flight.a_max_mps2);
  }
  ValidateScenario(s);
  return s;
}

void ValidateScenario(const Scenario& s) {
  const std::string file = s.source_path.empty() ? "<in memory>" : s.source_path;
  auto fail = [&](const std::string& key, const std::string& problem) {
    throw ScenarioError(ScenarioError::Kind::kInvalid,
                        "scenario '" + file + "': key '" + key + "': " + problem);
  };
  if (!(s.rope_length_m > 0) || !std::isfinite(s.rope_length_m))
    fail("rope_length", "must be finite and > 0");
  try {
    ValidateBodyParams(s.body);
  } catch (const std::invalid_argument& e) {
    fail("body", e.what());
  }
  if (!s.bounds_min_m.allFinite() || !s.bounds_max_m.allFinite() ||
      !(s.bounds_min_m.array() < s.bounds_max_m.array()).all()) {
    fail("bounds", "min must be below max on every axis");
  }
  if (!(s.limits.distance_max_m < s.rope_length_m)) {
    fail("distance", "max " + std::to_string(s.limits.distance_max_m) +
                         " m must be below rope_length " + std::to_string(s.rope_length_m) + " m");
  }
  try {
    ValidateLimits(s.limits, s.rope_length_m);
  } catch (const std::invalid_argument& e) {
    fail(std::string(e.what()).find("theta") != std::string::npos ? "theta_deg" : "distance",
         e.what());
  }
  for (const auto& [key, state] : {std::pair<std::string, FormationState>{"start", s.start},
                                   std::pair<std::string, FormationState>{"goal", s.goal}}) {
    if (!state.allFinite()) fail(key, "must be finite");
    if ((state.head<3>().array() < s.bounds_min_m.array()).any() ||
        (state.head<3>().array() > s.bounds_max_m.array()).any()) {
      fail(key, "centre of " + Describe(state) + " lies outside bounds");
    }
  }
  const auto& names = PlannerNames();
  if (std::find(names.begin(), names.end(), s.planner.algorithm) == names.end()) {
    std::string known;
    for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
    fail("planner.algorithm",
         "unknown planner '" + s.planner.algorithm + "' (known: " + known + ")");
  }
  if (!(s.planner.time_limit_s > 0) || !std::isfinite(s.planner.time_limit_s)) {
    fail("planner.time_limit_s", "must be > 0, got " + std::to_string(s.planner.time_limit_s));
  }
  if (!(s.planner.motion_resolution_m > 0)) {
    fail("planner.motion_resolution_m",
         "must be > 0, got " + std::to_string(s.planner.motion_resolution_m));
  }
  if (!(s.planner.simplify_time_s >= 0)) {
    fail("planner.simplify_time_s",
         "must be >= 0, got " + std::to_string(s.planner.simplify_time_s));
  }
  if (!(s.flight.v_max_mps > 0) || !(s.flight.a_max_mps2 > 0)) {
    fail("limits", "v_max and a_max must be > 0");
  }
}

}  // namespace tetherplan
