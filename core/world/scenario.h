#pragma once
// A scenario file: the rope, the margins, the obstacles, start and goal, planner settings.

#include "core/geometry/body.h"
#include "core/geometry/formation.h"
#include "core/util/ranges.h"
#include "core/util/validation.h"
#include "core/world/plant_params.h"

#include <Eigen/Core>

#include <cstddef>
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

/// The range of every number in a scenario, in one place: ValidateScenario checks them, its
/// messages quote them, and the README's scenario table lists them. Beyond them the geometry
/// overflows or loses all precision (a uav_radius of 1e300 m made every state valid), and no
/// formation of two tethered UAVs needs more.
namespace scenario_range {
/// Lengths and radii (m): rope_length, uav_radius, body.thickness, distance limits, start and goal
/// d. Margins (body.horizontal_offset, body.vertical_margin) may also be 0.
inline constexpr double kMinLengthM = range::kMinLengthM;
inline constexpr double kMaxLengthM = range::kMaxLengthM;
/// |coordinate| (m) of bounds, obstacle positions and every obstacle vertex once placed.
inline constexpr double kMaxCoordinateM = range::kMaxCoordinateM;
/// |scale| of each axis of an obstacle (not zero; negative mirrors).
inline constexpr double kMinScale = 1e-6;
inline constexpr double kMaxScale = 1e6;
/// |angle| (deg) of start and goal yaw and theta and of obstacle rpy_deg.
inline constexpr double kMaxAngleDeg = 360;
/// planner.time_limit_s (> 0) and planner.simplify_time_s (>= 0), s.
inline constexpr double kMaxTimeS = range::kMaxDurationS;
/// planner.motion_resolution_m, m.
inline constexpr double kMinMotionResolutionM = 1e-5;
inline constexpr double kMaxMotionResolutionM = 1;
/// limits.v_max (m/s) and limits.a_max (m/s²).
inline constexpr double kMinSpeedMps = range::kMinSpeedMps;
inline constexpr double kMaxSpeedMps = range::kMaxSpeedMps;
inline constexpr double kMinAccelerationMps2 = range::kMinAccelerationMps2;
inline constexpr double kMaxAccelerationMps2 = range::kMaxAccelerationMps2;
/// uav_mass_kg (kg) and rope_mass_kg_per_m (kg/m, > 0: the dynamic rope's nodes need a mass).
inline constexpr double kMinMassKg = range::kMinMassKg;
inline constexpr double kMaxMassKg = range::kMaxMassKg;
inline constexpr double kMinLinearDensityKgPerM = 1e-6;
inline constexpr double kMaxLinearDensityKgPerM = range::kMaxLinearDensityKgPerM;
}  // namespace scenario_range

/// Resource caps of loading a scenario and its scene, so that a hostile file is rejected quickly
/// with a message instead of exhausting memory or time. The defaults suit every real scene;
/// raise them for a bigger one.
struct LoadLimits {
  /// Size of the scenario YAML file, bytes.
  std::uintmax_t max_file_bytes = std::uintmax_t{1} << 20;
  /// Number of obstacles (YAML aliases count once per use).
  std::size_t max_obstacles = 1000;
  /// Triangles of all obstacles together (a mesh named twice counts twice).
  std::size_t max_scene_triangles = 5'000'000;
  /// Size of each mesh file, bytes.
  std::uintmax_t max_mesh_file_bytes = std::uintmax_t{512} << 20;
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
/// PlannerNames() as one comma-separated list, for messages.
std::string PlannerNameList();

/// The narrowphase of the validity check: how Scene decides whether the V body touches an
/// obstacle triangle that FCL's bounding-volume traversal found near it.
enum class Checker {
  kSat,  ///< BodyTriangleSat: exact separating axes, bounded work per triangle (the default)
  kFcl,  ///< FCL's GJK/MPR through libccd: the reference; it can spin on a degenerate triangle
};
/// The scenario file's names of the checkers ("sat", "fcl"), indexed by Checker; the first is
/// the default.
const std::vector<std::string>& CheckerNames();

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
  /// Mass of each UAV (kg); the rope's pull acts on it as force / mass. Default 0.03 kg: a
  /// Crazyflie 2.1 (27 g with its battery, Bitcraze's datasheet) plus a few grams of rope mount.
  double uav_mass_kg = 0.030;
  /// Linear density of the rope (kg/m). Default 0.003 kg/m: a light braided string of about
  /// 2–3 mm (1.2 m of it weighs 3.6 g, within the Crazyflie's ~15 g payload).
  double rope_mass_kg_per_m = 0.003;
  /// The simulated UAV's departure from the MPC's model (`plant:`, defaults PlantParams{}).
  PlantParams plant;
  Checker checker = Checker::kSat;  ///< key `checker`
};

/// A value given for a scenario key beside the file: `key` dotted (`body.thickness`), list
/// elements indexed (`distance[1]`, `obstacles[0].position`); `value` YAML text, a scalar or flow
/// collection ("0.8", "[0.3, 0.7]"). It replaces the file's value before the file is read, so
/// it is validated as the file's values are. A value that depends on an overridden one is not
/// adjusted: `distance` must stay below `rope_length`, `start` and `goal` inside `bounds`, and
/// so on; override those keys too (the error's message lists the overrides).
struct ScenarioOverride {
  std::string key;
  std::string value;
};

/// Reads and validates a scenario YAML file (degrees in the file, radians in the result; mesh
/// paths resolved relative to the file). YAML is read strictly: duplicate or non-string keys are
/// errors. Throws ScenarioError: kIo when the file cannot be read (saying why: it does not
/// exist, is a directory, is not a regular file, permission denied, a symlink loop), kParse for
/// malformed YAML (naming the line), kInvalid for a bad value or a cap of `limits` exceeded.
Scenario LoadScenario(const std::string& path, const LoadLimits& limits);
Scenario LoadScenario(const std::string& path);
/// LoadScenario with `overrides` applied to the document, in order (ScenarioOverride). Errors
/// name the key as for the file's own values (an unknown key is an error), and a value made
/// invalid by an override (distance above a shortened rope) says which overrides were applied.
Scenario LoadScenario(const std::string& path, const LoadLimits& limits,
                      const std::vector<ScenarioOverride>& overrides);

/// LoadScenario of a document already in memory: `yaml_text` is read as if it were the file
/// `path` (which names it in messages and resolves relative mesh paths; it need not exist). The
/// size cap of `limits` applies to the text. Throws ScenarioError (kParse, kInvalid) as
/// LoadScenario does, and kIo only for an unreadable mesh file.
Scenario ParseScenario(const std::string& yaml_text, const std::string& path,
                       const LoadLimits& limits = {},
                       const std::vector<ScenarioOverride>& overrides = {});

/// `scenario` with every margin of its V body grown by `margin_m` (uav_radius,
/// horizontal_offset and vertical_margin by margin_m, thickness by 2·margin_m). Planning the
/// path and the flight in this scenario and flying them in the original one leaves about
/// margin_m of room for tracking errors: paths planned against the nominal body may pass
/// obstacles with well under 1 mm of clearance. Throws std::invalid_argument unless margin_m is
/// finite and >= 0.
Scenario WithTrackingMargin(Scenario scenario, double margin_m);

/// Checks every key's range (scenario_range), the cross-field rules (d_max < rope length,
/// bounds ordered, ...) and the obstacle count of `limits`; throws ScenarioError (kInvalid).
void ValidateScenario(const Scenario& scenario, const LoadLimits& limits = {});

/// The validation of a scenario's keys: messages read "scenario '<source_path>': key '<key>'
/// ..." ("<in memory>" for a scenario built in code) and throw ScenarioError (kInvalid).
Validation ScenarioKeys(const std::string& source_path);

}  // namespace tetherplan
