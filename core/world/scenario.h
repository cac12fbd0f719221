#pragma once
// A scenario file: the rope, the margins, the obstacles, start and goal, planner settings.

#include "core/geometry/body.h"
#include "core/geometry/formation.h"

#include <Eigen/Core>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace tetherplan {

/// A scenario file could not be used. what() names the file, the key and the value.
class ScenarioError : public std::runtime_error {
 public:
  enum class Kind { kIo, kParse, kInvalid };
  ScenarioError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

/// One obstacle: a mesh file placed in the world (scale, then rotate, then translate).
struct ObstacleSpec {
  std::string mesh_path;  ///< absolute, or relative to the working directory
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();  ///< R = Rz(yaw)·Ry(pitch)·Rx(roll)
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
};

/// Planner names accepted in scenario files and PlanRequest::algorithm; the first is the default.
const std::vector<std::string>& PlannerNames();

/// Planner settings with their defaults.
struct PlannerSettings {
  std::string algorithm = "rrt";
  double time_limit_s = 10;
  std::uint32_t seed = 1;
  bool simplify = true;
  /// Largest UAV or rope displacement between two checked states of a motion (m).
  double motion_resolution_m = 0.01;
  /// Time budget for simplification, s.
  double simplify_time_s = 1.0;
};

/// Speed and acceleration limits of each UAV for trajectory generation.
struct FlightLimits {
  double v_max_mps = 1.0;
  double a_max_mps2 = 2.0;
};

struct Scenario {
  std::string name;
  std::string source_path;  ///< the YAML file it came from ("" if built in code)
  double rope_length_m = 1.2;
  BodyParams body;  ///< body.uav_radius_m carries the scenario's uav_radius
  Eigen::Vector3d bounds_min_m = Eigen::Vector3d::Constant(-1);
  Eigen::Vector3d bounds_max_m = Eigen::Vector3d::Constant(1);
  FormationLimits limits;
  std::vector<ObstacleSpec> obstacles;
  FormationState start = FormationState::Zero();  ///< radians inside
  FormationState goal = FormationState::Zero();
  PlannerSettings planner;
  FlightLimits flight;
};

/// Reads and validates a scenario YAML file (degrees in the file, radians in the result; mesh
/// paths resolved relative to the file). Throws ScenarioError.
Scenario LoadScenario(const std::string& path);

/// `scenario` with every margin of its V body grown by `margin_m` (uav_radius,
/// horizontal_offset and vertical_margin by margin_m, thickness by 2·margin_m). Planning the
/// path and the flight in this scenario and flying them in the original one leaves about
/// margin_m of room for tracking errors: paths planned against the nominal body may pass
/// obstacles with well under 1 mm of clearance. Throws std::invalid_argument unless margin_m is
/// finite and >= 0.
Scenario WithTrackingMargin(Scenario scenario, double margin_m);

/// Checks the cross-field rules (d_max < rope length, bounds ordered, ...); throws ScenarioError.
void ValidateScenario(const Scenario& scenario);

}  // namespace tetherplan
