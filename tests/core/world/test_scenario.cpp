// Tests for core/world/scenario (and the mesh loading of core/world/scene) against hostile input:
// numbers outside their ranges, placed meshes outside the coordinate range, non-strict YAML,
// resource caps, and paths that are not readable files. Every case must end in a ScenarioError
// of the right kind whose message names the file, the key and the problem; no case may load.

#include "core/world/scenario.h"

#include "core/geometry/triangle_mesh.h"
#include "core/world/scene.h"
#include "tests/core/test_support.h"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace tetherplan {
namespace {

using testing::Replace;

namespace fs = std::filesystem;
using Vec3 = Eigen::Vector3d;
using Kind = ScenarioError::Kind;

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A plausible scenario: one unit box obstacle at the origin of a 10 m room.
std::string BaseYaml() {
  return "name: hostile\n"
         "rope_length: 1.2\n"
         "uav_radius: 0.08\n"
         "body:\n"
         "  horizontal_offset: 0.05\n"
         "  thickness: 0.1\n"
         "  vertical_margin: 0.03\n"
         "  directions: 24\n"
         "bounds:\n"
         "  min: [-5, -5, 0]\n"
         "  max: [5, 5, 4]\n"
         "distance: [0.3, 1.0]\n"
         "theta_deg: [-60, 60]\n"
         "obstacles:\n"
         "  - {mesh: box.stl, position: [0, 0, 0], rpy_deg: [0, 0, 0], scale: 1}\n"
         "start: [-3, 0, 2, 0, 0.6, 0]\n"
         "goal: [3, 0, 2, 0, 0.6, 0]\n"
         "planner:\n"
         "  algorithm: rrt\n"
         "  time_limit_s: 5\n"
         "  seed: 3\n"
         "  simplify: true\n"
         "  motion_resolution_m: 0.01\n"
         "  simplify_time_s: 1\n"
         "limits:\n"
         "  v_max: 1\n"
         "  a_max: 2\n"
         "uav_mass_kg: 0.03\n"
         "rope_mass_kg_per_m: 0.003\n"
         "plant: {drag_scale: 1.15, attitude_time_constant_scale: 1.3, attitude_gain_scale: 0.95,"
         " thrust_lag_s: 0.02, command_delay_s: 0.01}\n";
}

void ExpectNames(const std::string& message, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) {
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
  }
}

class ScenarioTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir("tetherplan_scenario_");
    testing::WriteBoxStl((dir_->path() / "box.stl").string(), Vec3(-0.5, -0.5, 0),
                         Vec3(0.5, 0.5, 1));
  }
  static void TearDownTestSuite() { delete dir_; }

  static std::string Write(const std::string& text, const std::string& file) {
    std::string path = (dir_->path() / file).string();
    WriteText(path, text);
    return path;
  }

  // Loads `path` as a scene, which must fail with a ScenarioError: its message (and kind).
  static std::string LoadPathError(const std::string& path, Kind* kind = nullptr,
                                   const LoadLimits& limits = {}) {
    try {
      Scene::Load(path, limits);
    } catch (const ScenarioError& e) {
      if (kind) *kind = e.kind();
      return e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a ScenarioError for " << path << ": " << e.what();
      return "";
    }
    ADD_FAILURE() << "no ScenarioError for " << path;
    return "";
  }
  static std::string LoadError(const std::string& text, const std::string& file,
                               Kind* kind = nullptr, const LoadLimits& limits = {}) {
    return LoadPathError(Write(text, file), kind, limits);
  }

  static testing::TempDir* dir_;
};
testing::TempDir* ScenarioTest::dir_ = nullptr;

TEST_F(ScenarioTest, PlausibleScenarioLoads) {
  const std::shared_ptr<const Scene> scene = Scene::Load(Write(BaseYaml(), "plausible.yaml"));
  EXPECT_EQ(scene->scenario().name, "hostile");
  EXPECT_EQ(scene->obstacle_meshes().size(), 1u);
  EXPECT_EQ(scene->Check(scene->scenario().start), StateRule::kValid);
  EXPECT_EQ(scene->scenario().uav_mass_kg, 0.03);
  EXPECT_EQ(scene->scenario().rope_mass_kg_per_m, 0.003);
  EXPECT_EQ(scene->scenario().plant.attitude_gain_scale, 0.95);
}

TEST_F(ScenarioTest, PlantAndMassesDefaultWhenAbsent) {
  std::string text = Replace(BaseYaml(), "uav_mass_kg: 0.03\n", "");
  text = Replace(text, "rope_mass_kg_per_m: 0.003\n", "");
  text = text.substr(0, text.find("plant:"));
  const Scenario s = LoadScenario(Write(text, "no_plant.yaml"));
  EXPECT_EQ(s.uav_mass_kg, Scenario{}.uav_mass_kg);
  EXPECT_EQ(s.rope_mass_kg_per_m, Scenario{}.rope_mass_kg_per_m);
  EXPECT_EQ(s.plant.drag_scale, PlantParams{}.drag_scale);
  EXPECT_EQ(s.plant.thrust_lag_s, PlantParams{}.thrust_lag_s);
  const std::string message = LoadError(Replace(BaseYaml(), "drag_scale", "drag"), "bad_key.yaml");
  ExpectNames(message, {"'plant.drag'", "unknown key"});
}

// The narrowphase: sat by default, fcl on request, anything else named with the choices. Both
// decide the plausible scenario's start alike.
TEST_F(ScenarioTest, CheckerKeySelectsTheNarrowphase) {
  EXPECT_EQ(CheckerNames(), (std::vector<std::string>{"sat", "fcl"}));
  EXPECT_EQ(LoadScenario(Write(BaseYaml(), "checker_default.yaml")).checker, Checker::kSat);
  for (const auto& [name, checker] :
       {std::pair<std::string, Checker>{"sat", Checker::kSat}, {"fcl", Checker::kFcl}}) {
    const auto scene =
        Scene::Load(Write(BaseYaml() + "checker: " + name + "\n", "checker_" + name + ".yaml"));
    EXPECT_EQ(scene->scenario().checker, checker);
    EXPECT_EQ(scene->Check(scene->scenario().start), StateRule::kValid);
    // The grown scene keeps the checker.
    EXPECT_EQ(scene->WithMargin(0.01)->scenario().checker, checker);
  }
  Kind kind = Kind::kIo;
  ExpectNames(LoadError(BaseYaml() + "checker: gjk\n", "checker_unknown.yaml", &kind),
              {"checker_unknown.yaml", "'checker'", "'gjk'", "sat, fcl"});
  EXPECT_EQ(kind, Kind::kInvalid);
  ExpectNames(LoadError(BaseYaml() + "checker: [sat]\n", "checker_list.yaml"), {"'checker'"});
  Scenario s = LoadScenario(Write(BaseYaml(), "checker_in_code.yaml"));
  s.source_path.clear();
  s.checker = static_cast<Checker>(7);
  try {
    Scene scene(s);
    ADD_FAILURE() << "accepted checker 7";
  } catch (const ScenarioError& e) {
    ExpectNames(e.what(), {"<in memory>", "'checker'", "sat, fcl", "7"});
  }
}

// ---------------------------------------------------------------------------------------------
// 1. Ranges: a huge value (which once made every state valid) or a tiny one is rejected with
// its key and the bound.

struct OutOfRange {
  std::string from, to, key, bound;
};

TEST_F(ScenarioTest, EveryNumberHasItsRange) {
  const std::vector<OutOfRange> cases = {
      {"rope_length: 1.2", "rope_length: 1e300", "'rope_length'", "10000"},
      {"rope_length: 1.2", "rope_length: 1e-7", "'rope_length'", "1e-06"},
      {"uav_radius: 0.08", "uav_radius: 1e300", "'uav_radius'", "10000"},
      {"uav_radius: 0.08", "uav_radius: 1e100", "'uav_radius'", "10000"},
      {"horizontal_offset: 0.05", "horizontal_offset: 1e300", "'body.horizontal_offset'", "10000"},
      {"thickness: 0.1", "thickness: 1e300", "'body.thickness'", "10000"},
      {"vertical_margin: 0.03", "vertical_margin: 1e300", "'body.vertical_margin'", "10000"},
      {"max: [5, 5, 4]", "max: [5, 1e300, 4]", "'bounds.max[1]'", "10000"},
      {"min: [-5, -5, 0]", "min: [-1e5, -5, 0]", "'bounds.min[0]'", "-10000"},
      {"position: [0, 0, 0]", "position: [0, 0, 1e300]", "'obstacles[0].position[2]'", "10000"},
      {"rpy_deg: [0, 0, 0]", "rpy_deg: [1e300, 0, 0]", "'obstacles[0].rpy_deg[0]'", "360"},
      {"scale: 1}", "scale: 1e300}", "'obstacles[0].scale[0]'", "1e+06"},
      {"scale: 1}", "scale: [1, 1e-300, 1]}", "'obstacles[0].scale[1]'", "1e-06"},
      {"scale: 1}", "scale: [1, 1, 0]}", "'obstacles[0].scale[2]'", "1e-06"},
      {"start: [-3, 0, 2, 0, 0.6, 0]", "start: [-3, 0, 2, 1e300, 0.6, 0]", "'start[3]'", "360"},
      {"start: [-3, 0, 2, 0, 0.6, 0]", "start: [-3, 0, 2, 0, 1e300, 0]", "'start[4]'", "10000"},
      {"goal: [3, 0, 2, 0, 0.6, 0]", "goal: [3, 0, 2, 0, 0.6, -1e300]", "'goal[5]'", "360"},
      {"time_limit_s: 5", "time_limit_s: 1e300", "'planner.time_limit_s'", "1e+05"},
      {"motion_resolution_m: 0.01", "motion_resolution_m: 1e300", "'planner.motion_resolution_m'",
       "1"},
      {"motion_resolution_m: 0.01", "motion_resolution_m: 1e-300", "'planner.motion_resolution_m'",
       "1e-05"},
      {"simplify_time_s: 1", "simplify_time_s: 1e300", "'planner.simplify_time_s'", "1e+05"},
      {"v_max: 1", "v_max: 1e300", "'limits.v_max'", "1000"},
      {"a_max: 2", "a_max: 1e300", "'limits.a_max'", "10000"},
      {"uav_mass_kg: 0.03", "uav_mass_kg: 0", "'uav_mass_kg'", "1e-04"},
      {"uav_mass_kg: 0.03", "uav_mass_kg: 1e300", "'uav_mass_kg'", "1000"},
      {"rope_mass_kg_per_m: 0.003", "rope_mass_kg_per_m: 0", "'rope_mass_kg_per_m'", "1e-06"},
      {"drag_scale: 1.15", "drag_scale: 1e300", "'plant.drag_scale'", "10"},
      {"attitude_time_constant_scale: 1.3", "attitude_time_constant_scale: 0",
       "'plant.attitude_time_constant_scale'", "0.1"},
      {"attitude_gain_scale: 0.95", "attitude_gain_scale: 1e3", "'plant.attitude_gain_scale'",
       "10"},
      {"thrust_lag_s: 0.02", "thrust_lag_s: -1", "'plant.thrust_lag_s'", "1"},
      {"command_delay_s: 0.01", "command_delay_s: 2", "'plant.command_delay_s'", "1"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const OutOfRange& c = cases[i];
    Kind kind = Kind::kIo;
    const std::string file = "range_" + std::to_string(i) + ".yaml";
    const std::string message = LoadError(Replace(BaseYaml(), c.from, c.to), file, &kind);
    EXPECT_EQ(kind, Kind::kInvalid) << message;
    ExpectNames(message, {file, c.key, c.bound});
  }
}

TEST_F(ScenarioTest, RangeEndsAreAccepted) {
  namespace r = scenario_range;
  std::string text = Replace(BaseYaml(), "rope_length: 1.2", "rope_length: 10000");
  text = Replace(text, "thickness: 0.1", "thickness: 1e-6");
  text = Replace(text, "min: [-5, -5, 0]", "min: [-10000, -5, 0]");
  text = Replace(text, "motion_resolution_m: 0.01", "motion_resolution_m: 1");
  text = Replace(text, "time_limit_s: 5", "time_limit_s: 100000");
  text = Replace(text, "scale: 1}", "scale: [-1e-6, 1, 1]}");
  const Scenario s = LoadScenario(Write(text, "range_ends.yaml"));
  EXPECT_EQ(s.rope_length_m, r::kMaxLengthM);
  EXPECT_EQ(s.body.thickness_m, r::kMinLengthM);
  EXPECT_EQ(s.bounds_min_m.x(), -r::kMaxCoordinateM);
  EXPECT_EQ(s.planner.motion_resolution_m, r::kMaxMotionResolutionM);
  EXPECT_EQ(s.planner.time_limit_s, r::kMaxTimeS);
  EXPECT_EQ(s.obstacles[0].scale.x(), -r::kMinScale);
}

// An in-code scenario meets the same ranges (Scene validates it).
TEST_F(ScenarioTest, InCodeScenarioMeetsTheRanges) {
  Scenario s = LoadScenario(Write(BaseYaml(), "in_code.yaml"));
  s.source_path.clear();
  s.body.uav_radius_m = 1e300;
  try {
    Scene scene(s);
    ADD_FAILURE() << "accepted uav_radius 1e300";
  } catch (const ScenarioError& e) {
    ExpectNames(e.what(), {"<in memory>", "'uav_radius'", "1e+300", "10000"});
  }
}

// ---------------------------------------------------------------------------------------------
// 2. Derived quantities: the placed mesh must lie within the coordinate range.

TEST_F(ScenarioTest, PlacedMeshBeyondTheCoordinateRangeIsRejected) {
  // Each value is in range, but the unit box placed by them reaches 10000.25 m, or 1e6 m.
  const std::string obstacle =
      "  - {mesh: box.stl, position: [0, 0, 0], rpy_deg: [0, 0, 0], scale: 1}\n";
  for (const auto& [placed, reach] :
       {std::pair<std::string, std::string>{"  - {mesh: box.stl, position: [9999.75, 0, 0]}\n",
                                            "10000.25"},
        std::pair<std::string, std::string>{"  - {mesh: box.stl, scale: 1e6}\n", "1e+06"}}) {
    Kind kind = Kind::kIo;
    const std::string message =
        LoadError(Replace(BaseYaml(), obstacle, placed), "far_mesh.yaml", &kind);
    EXPECT_EQ(kind, Kind::kInvalid);
    ExpectNames(message, {"far_mesh.yaml", "'obstacles[0].mesh'", "box.stl", reach, "10000"});
  }
}

// A vertex that is not finite in the file (an ASCII STL overflowing float) is reported with the
// obstacle and the file.
TEST_F(ScenarioTest, NonFiniteMeshVertexIsRejected) {
  std::ostringstream stl;
  stl << "solid bad\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1e39 0 0\n"
      << "  vertex 0 1 0\n endloop\nendfacet\nendsolid bad\n";
  WriteText(dir_->path() / "overflow.stl", stl.str());
  const std::string message =
      LoadError(Replace(BaseYaml(), "mesh: box.stl", "mesh: overflow.stl"), "overflow_mesh.yaml");
  ExpectNames(message, {"overflow_mesh.yaml", "'obstacles[0].mesh'", "overflow.stl", "finite"});
}

// ---------------------------------------------------------------------------------------------
// 3. Strict YAML: duplicate and non-string keys, integers, and every yaml-cpp failure are
// ScenarioErrors naming the file, the key and the line.

TEST_F(ScenarioTest, DuplicateKeysAreRejectedAtEveryLevel) {
  struct Case {
    std::string from, to, key, lines;
  };
  const std::vector<Case> cases = {
      {"uav_radius: 0.08\n", "uav_radius: 0.08\nrope_length: 1.3\n", "'rope_length'",
       "lines 2 and 4"},
      {"  directions: 24\n", "  directions: 24\n  thickness: 0.2\n", "'body.thickness'",
       "lines 6 and 9"},
      {"  max: [5, 5, 4]\n", "  max: [5, 5, 4]\n  min: [-1, -1, 0]\n", "'bounds.min'",
       "lines 10 and 12"},
      {"scale: 1}", "scale: 1, mesh: box.stl}", "'obstacles[0].mesh'", "lines 15 and 15"},
      {"  seed: 3\n", "  seed: 3\n  seed: 4\n", "'planner.seed'", "lines 21 and 22"},
      {"  a_max: 2\n", "  a_max: 2\n  v_max: 9\n", "'limits.v_max'", "lines 26 and 28"},
  };
  for (const Case& c : cases) {
    Kind kind = Kind::kIo;
    const std::string message = LoadError(Replace(BaseYaml(), c.from, c.to), "dup.yaml", &kind);
    EXPECT_EQ(kind, Kind::kParse) << message;
    ExpectNames(message, {"dup.yaml", c.key, "twice", c.lines});
  }
}

TEST_F(ScenarioTest, NonStringKeysAreParseErrors) {
  for (const char* key : {"? [a, b]\n: 1\n", "? {a: 1}\n: 1\n"}) {
    Kind kind = Kind::kIo;
    const std::string message = LoadError(BaseYaml() + std::string(key), "complex_key.yaml", &kind);
    EXPECT_EQ(kind, Kind::kParse) << message;
    ExpectNames(message, {"complex_key.yaml", "not a string", "line 31"});
  }
  Kind kind = Kind::kIo;
  const std::string message = LoadError(
      Replace(BaseYaml(), "  seed: 3\n", "  seed: 3\n  ? [x]\n  : 1\n"), "nested_key.yaml", &kind);
  EXPECT_EQ(kind, Kind::kParse);
  ExpectNames(message, {"nested_key.yaml", "'planner'", "not a string", "line 22"});
}

TEST_F(ScenarioTest, IntegerKeysRejectFractionsAndOverflow) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"  seed: 3", "  seed: 1.5"},
      {"  seed: 3", "  seed: -1"},
      {"  seed: 3", "  seed: 4294967296"},
      {"  seed: 3", "  seed: 1e300"},
      {"  directions: 24", "  directions: 24.5"},
      {"  directions: 24", "  directions: 1e300"}};
  for (const auto& [from, to] : cases) {
    const std::string message = LoadError(Replace(BaseYaml(), from, to), "integer.yaml");
    ExpectNames(message,
                {"integer.yaml",
                 from.find("seed") != std::string::npos ? "'planner.seed'" : "'body.directions'",
                 "integer", to.substr(to.find(": ") + 2)});
  }
  EXPECT_EQ(LoadScenario(Write(Replace(BaseYaml(), "  seed: 3", "  seed: 4294967295"), "max.yaml"))
                .planner.seed,
            4294967295u);
}

TEST_F(ScenarioTest, MalformedYamlNamesTheLine) {
  const struct {
    std::string text, words;
  } cases[] = {
      {Replace(BaseYaml(), "  seed: 3\n", "  seed: [3\n"), "line"},
      {Replace(BaseYaml(), "  seed: 3\n", "  seed: *nowhere\n"), "anchor"},
      {"a: " + std::string(5000, '[') + std::string(5000, ']') + "\n", "YAML"},
      {"\t- x\n: : :\n", "YAML"},
  };
  for (const auto& c : cases) {
    Kind kind = Kind::kIo;
    const std::string message = LoadError(c.text, "malformed.yaml", &kind);
    EXPECT_EQ(kind, Kind::kParse) << message;
    ExpectNames(message, {"malformed.yaml", "not valid YAML", c.words});
  }
}

// Every key of the base scenario given every kind of hostile YAML value: the load either
// succeeds or throws a ScenarioError; nothing else (no yaml-cpp "bad conversion") escapes.
TEST_F(ScenarioTest, HostileValuesOnlyEverGiveScenarioErrors) {
  const std::vector<std::string> values = {
      "[1, 2]",      "{a: 1}",        "~",     "",          "!!binary AAAA", "*nowhere",
      "&x 1",        "1e400",         "-.inf", ".nan",      "0x10",          "'1'",
      "\"\\u0000\"", "[[1, 2], [3]]", "? a",   "|\n  text", "!custom 3",     "- 1"};
  const std::string base = BaseYaml();
  std::istringstream lines(base);
  std::vector<std::string> all_lines;
  for (std::string line; std::getline(lines, line);) all_lines.push_back(line);
  int errors = 0, loads = 0;
  for (size_t n = 0; n < all_lines.size(); ++n) {
    const size_t colon = all_lines[n].find(':');
    if (colon == std::string::npos) continue;
    for (const std::string& value : values) {
      std::string text;
      for (size_t m = 0; m < all_lines.size(); ++m) {
        text += (m == n ? all_lines[m].substr(0, colon + 1) + " " + value : all_lines[m]) + "\n";
      }
      try {
        LoadScenario(Write(text, "hostile_value.yaml"));
        ++loads;
      } catch (const ScenarioError&) {
        ++errors;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "line " << n + 1 << " = '" << value << "': " << e.what();
      }
    }
  }
  EXPECT_GT(errors, 300);
  EXPECT_GT(loads, 0);  // e.g. name: '1'
}

// ---------------------------------------------------------------------------------------------
// 4. Resource caps.

TEST_F(ScenarioTest, HundredThousandAliasedObstaclesAreRejected) {
  std::string text = Replace(BaseYaml(),
                             "obstacles:\n  - {mesh: box.stl, position: [0, 0, 0], "
                             "rpy_deg: [0, 0, 0], scale: 1}\n",
                             "obstacles: [&o {mesh: box.stl}");
  std::string aliases;
  for (int i = 1; i < 100000; ++i) aliases += ",*o";
  text = Replace(text, "{mesh: box.stl}", "{mesh: box.stl}" + aliases + "]\n");
  const auto begin = std::chrono::steady_clock::now();
  Kind kind = Kind::kIo;
  const std::string message = LoadError(text, "aliases.yaml", &kind);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  EXPECT_EQ(kind, Kind::kInvalid);
  ExpectNames(message, {"aliases.yaml", "'obstacles'", "100000", "1000", "max_obstacles"});
  std::printf("100000 aliased obstacles rejected in %.3f s\n", seconds);  // measured, not asserted
  // The cap is the caller's to raise.
  LoadLimits more;
  more.max_obstacles = 2;
  const std::string two =
      Replace(BaseYaml(), "start:", "  - {mesh: box.stl, position: [2, 2, 0]}\nstart:");
  EXPECT_EQ(Scene::Load(Write(two, "two.yaml"), more)->obstacle_meshes().size(), 2u);
  more.max_obstacles = 1;
  ExpectNames(LoadPathError(Write(two, "two.yaml"), nullptr, more), {"2 obstacles", "than 1"});
}

TEST_F(ScenarioTest, FileSizeCap) {
  const std::string padded = BaseYaml() + "# " + std::string(LoadLimits{}.max_file_bytes, 'x');
  Kind kind = Kind::kIo;
  ExpectNames(LoadError(padded, "big.yaml", &kind), {"big.yaml", "1048576", "max_file_bytes"});
  EXPECT_EQ(kind, Kind::kInvalid);
  LoadLimits more;
  more.max_file_bytes = 4u << 20;
  EXPECT_EQ(Scene::Load(Write(padded, "big.yaml"), more)->scenario().name, "hostile");
}

TEST_F(ScenarioTest, ParsedTextEqualsTheLoadedFile) {
  // The text is read as if it were the file named: relative mesh paths resolve beside it.
  const std::string path = Write(BaseYaml(), "parsed.yaml");
  const Scenario loaded = LoadScenario(path);
  const Scenario parsed = ParseScenario(BaseYaml(), path);
  EXPECT_EQ(parsed.source_path, path);
  ASSERT_EQ(parsed.obstacles.size(), 1u);
  EXPECT_EQ(parsed.obstacles[0].mesh_path, loaded.obstacles[0].mesh_path);
  EXPECT_EQ(parsed.start, loaded.start);
  EXPECT_EQ(parsed.planner.seed, loaded.planner.seed);
  // The caps and the messages are the file's, naming the path given.
  LoadLimits small;
  small.max_file_bytes = 100;
  try {
    ParseScenario(BaseYaml(), "nowhere/text.yaml", small);
    ADD_FAILURE() << "no ScenarioError for a text over the size cap";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.kind(), Kind::kInvalid);
    ExpectNames(e.what(), {"nowhere/text.yaml", "100 bytes", "max_file_bytes"});
  }
  try {
    ParseScenario("rope_length: [", "nowhere/text.yaml");
    ADD_FAILURE() << "no ScenarioError for malformed YAML";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.kind(), Kind::kParse);
    ExpectNames(e.what(), {"nowhere/text.yaml", "not valid YAML"});
  }
}

TEST_F(ScenarioTest, TriangleCap) {
  const std::string two =
      Replace(BaseYaml(), "start:", "  - {mesh: box.stl, position: [2, 2, 0]}\nstart:");
  LoadLimits limits;
  limits.max_scene_triangles = 23;  // two boxes of 12
  Kind kind = Kind::kIo;
  const std::string message = LoadError(two, "triangles.yaml", &kind, limits);
  EXPECT_EQ(kind, Kind::kInvalid);
  ExpectNames(message, {"'obstacles[1].mesh'", "24 triangles", "23", "max_scene_triangles"});
  limits.max_scene_triangles = 24;
  EXPECT_EQ(Scene::Load(Write(two, "triangles.yaml"), limits)->obstacle_meshes().size(), 2u);
  limits.max_mesh_file_bytes = 100;
  ExpectNames(LoadError(two, "triangles.yaml", nullptr, limits),
              {"'obstacles[0].mesh'", "box.stl", "max_mesh_file_bytes"});
}

// Bytes this process has read from files so far (Linux), or -1.
long long BytesRead() {
  std::ifstream io("/proc/self/io");
  for (std::string name; io >> name;) {
    long long value;
    io >> value;
    if (name == "rchar:") return value;
  }
  return -1;
}

// A mesh named by many obstacles is read once, each obstacle placing its own copy.
TEST_F(ScenarioTest, EachMeshFileIsReadOnce) {
  std::vector<testing::Facet> facets;
  for (int i = 0; i < 100; ++i) {
    testing::AddBox(Vec3(i * 0.01, 0, 0), Vec3(i * 0.01 + 0.005, 0.005, 0.005), &facets);
  }
  testing::WriteBinaryStl(dir_->path() / "many.stl", facets);  // 1200 facets, 60 kB
  const long long file_bytes = static_cast<long long>(fs::file_size(dir_->path() / "many.stl"));
  std::string obstacles = "obstacles:\n";
  const int count = 200;
  for (int i = 0; i < count; ++i) {
    obstacles += "  - {mesh: " + std::string(i % 2 ? "./many.stl" : "many.stl") + ", position: [" +
                 std::to_string(-4 + i * 0.02) + ", 3, 0]}\n";
  }
  const std::string text = Replace(BaseYaml(),
                                   "obstacles:\n  - {mesh: box.stl, position: [0, 0, 0], "
                                   "rpy_deg: [0, 0, 0], scale: 1}\n",
                                   obstacles);
  const std::string path = Write(text, "many.yaml");
  const long long before = BytesRead();
  const std::shared_ptr<const Scene> scene = Scene::Load(path);
  const long long read = BytesRead() - before;
  if (before < 0) GTEST_SKIP() << "/proc/self/io is not available";
  ASSERT_EQ(scene->obstacle_meshes().size(), static_cast<size_t>(count));
  EXPECT_LT(read, 3 * file_bytes) << "read " << read << " bytes for a " << file_bytes
                                  << "-byte mesh named " << count << " times";
  // Each obstacle is the file's mesh placed by its own position.
  const TriangleMesh file = LoadTriangleMesh((dir_->path() / "many.stl").string());
  for (int i : {0, 1, count - 1}) {
    const TriangleMesh placed = TransformMesh(file, Vec3::Ones(), Eigen::Matrix3d::Identity(),
                                              scene->scenario().obstacles[i].position_m);
    EXPECT_EQ(scene->obstacle_meshes()[i].vertices, placed.vertices) << i;
    EXPECT_EQ(scene->obstacle_meshes()[i].triangles, placed.triangles) << i;
  }
}

// ---------------------------------------------------------------------------------------------
// 5. Paths that are not readable files, given as the scenario or as a mesh, say what they are.

struct BadPath {
  std::string name;
  std::function<std::string(const fs::path& dir)> make;  // creates it, returns its path
  std::string words;
};

std::vector<BadPath> BadPaths() {
  return {
      {"missing", [](const fs::path& d) { return (d / "absent.file").string(); }, "does not exist"},
      {"missing_dir", [](const fs::path& d) { return (d / "absent_dir" / "x").string(); },
       "no such file"},
      {"directory",
       [](const fs::path& d) {
         fs::create_directories(d / "a_dir");
         return (d / "a_dir").string();
       },
       "is a directory"},
      {"dev_null", [](const fs::path&) { return std::string("/dev/null"); },
       "is not a regular file (a character device)"},
      {"dev_zero", [](const fs::path&) { return std::string("/dev/zero"); },
       "is not a regular file (a character device)"},
      {"fifo",
       [](const fs::path& d) {
         const fs::path p = d / "a_fifo";
         ::mkfifo(p.c_str(), 0600);
         return p.string();
       },
       "is not a regular file (a FIFO)"},
      {"symlink_loop",
       [](const fs::path& d) {
         std::error_code ec;
         fs::create_symlink(d / "loop_b", d / "loop_a", ec);
         fs::create_symlink(d / "loop_a", d / "loop_b", ec);
         return (d / "loop_a").string();
       },
       "symlink loop"},
      {"dangling_symlink",
       [](const fs::path& d) {
         std::error_code ec;
         fs::create_symlink(d / "nothing_here", d / "dangling", ec);
         return (d / "dangling").string();
       },
       "dangling symlink"},
  };
}

TEST_F(ScenarioTest, UnreadableScenarioFilesSayWhy) {
  for (const BadPath& bad : BadPaths()) {
    const std::string path = bad.make(dir_->path());
    Kind kind = Kind::kParse;
    const std::string message = LoadPathError(path, &kind);
    EXPECT_EQ(kind, Kind::kIo) << bad.name;
    ExpectNames(message, {"scenario '" + path + "'", bad.words});
  }
}

TEST_F(ScenarioTest, UnreadableMeshFilesSayWhy) {
  for (const BadPath& bad : BadPaths()) {
    const std::string path = bad.make(dir_->path());
    Kind kind = Kind::kParse;
    const std::string message = LoadError(
        Replace(BaseYaml(), "mesh: box.stl", "mesh: '" + path + "'"), "bad_mesh.yaml", &kind);
    EXPECT_EQ(kind, Kind::kInvalid) << bad.name;
    ExpectNames(message, {"bad_mesh.yaml", "'obstacles[0].mesh'", path, bad.words});
    // A scenario built in code reaches the mesh loader, which says the same.
    Scenario s = LoadScenario(Write(BaseYaml(), "in_code_mesh.yaml"));
    s.obstacles[0].mesh_path = path;
    try {
      Scene scene(s);
      ADD_FAILURE() << bad.name << " loaded";
    } catch (const ScenarioError& e) {
      ExpectNames(e.what(), {"'obstacles[0].mesh'", path, bad.words});
    }
  }
}

TEST_F(ScenarioTest, UnreadableFileSaysPermissionDenied) {
  if (::geteuid() == 0) {
    GTEST_SKIP() << "running as root, which may read any file: permission denied cannot happen";
  }
  const fs::path path = dir_->path() / "secret.yaml";
  WriteText(path, BaseYaml());
  fs::permissions(path, fs::perms::none);
  Kind kind = Kind::kParse;
  ExpectNames(LoadPathError(path.string(), &kind), {"secret.yaml", "permission denied"});
  EXPECT_EQ(kind, Kind::kIo);
  const fs::path mesh = dir_->path() / "secret.stl";
  fs::copy_file(dir_->path() / "box.stl", mesh, fs::copy_options::overwrite_existing);
  fs::permissions(mesh, fs::perms::none);
  ExpectNames(
      LoadError(Replace(BaseYaml(), "mesh: box.stl", "mesh: secret.stl"), "secret_mesh.yaml"),
      {"'obstacles[0].mesh'", "secret.stl", "permission denied"});
}

// Overrides are spliced into the document, so they pass the same checks as the file's values.
TEST_F(ScenarioTest, OverridesReplaceValuesAtDottedAndIndexedKeys) {
  const std::string path = Write(BaseYaml(), "overridden.yaml");
  const Scenario s = LoadScenario(path, {},
                                  {{"rope_length", "1.5"},
                                   {"body.thickness", "0.2"},
                                   {"distance[1]", "1.3"},
                                   {"obstacles[0].position", "[1, 0, 0]"},
                                   {"planner", "{algorithm: prm}"},
                                   {"planner.seed", "9"},
                                   {"checker", "fcl"},
                                   {"rope_length", "1.4"}});
  EXPECT_EQ(s.rope_length_m, 1.4);  // the later override of a key wins
  EXPECT_EQ(s.body.thickness_m, 0.2);
  EXPECT_EQ(s.body.vertical_margin_m, 0.03);  // the rest of the mapping stays
  EXPECT_EQ(s.limits.distance_min_m, 0.3);
  EXPECT_EQ(s.limits.distance_max_m, 1.3);
  EXPECT_EQ(s.obstacles[0].position_m, Vec3(1, 0, 0));
  EXPECT_EQ(s.planner.algorithm, "prm");
  EXPECT_EQ(s.planner.seed, 9u);
  EXPECT_EQ(s.planner.time_limit_s, 10);  // `planner` was replaced whole, then seed set in it
  EXPECT_EQ(s.checker, Checker::kFcl);
  // Without overrides the file loads as it is.
  EXPECT_EQ(LoadScenario(path, {}, {}).rope_length_m, 1.2);
}

TEST_F(ScenarioTest, OverridesAreValidatedAsTheFileIsAndNameTheKey) {
  const std::string path = Write(BaseYaml(), "checked.yaml");
  struct Case {
    ScenarioOverride o;
    Kind kind;
    std::vector<std::string> parts;
  };
  const std::vector<Case> cases = {
      {{"rope_length", "-1"}, Kind::kInvalid, {"checked.yaml", "'rope_length'", "-1"}},
      {{"rope_length", "long"}, Kind::kInvalid, {"'rope_length'", "must be a number", "long"}},
      {{"body.thickness", "[1, 2]"}, Kind::kInvalid, {"'body.thickness'", "must be a number"}},
      {{"body.colour", "red"}, Kind::kInvalid, {"'body.colour'", "unknown key"}},
      {{"rope_lenght", "1"}, Kind::kInvalid, {"'rope_lenght'", "unknown key"}},
      {{"planner.algorithm", "astar"}, Kind::kInvalid, {"'planner.algorithm'", "astar"}},
      {{"rope_length.x", "1"}, Kind::kInvalid, {"'rope_length.x'", "not a mapping"}},
      {{"distance[2]", "1"}, Kind::kInvalid, {"'distance[2]'", "not a list with an element 2"}},
      {{"body..thickness", "1"}, Kind::kParse, {"'body..thickness'", "is not a key"}},
      {{"[0]", "1"}, Kind::kParse, {"'[0]'", "is not a key"}},
      {{"distance[x]", "1"}, Kind::kParse, {"'distance[x]'", "is not a key"}},
      {{"", "1"}, Kind::kParse, {"''", "is not a key"}},
      {{"distance", "[0.3, "}, Kind::kParse, {"'distance'", "not valid YAML"}},
  };
  for (const Case& c : cases) {
    try {
      LoadScenario(path, {}, {c.o});
      ADD_FAILURE() << c.o.key << "=" << c.o.value << " loaded";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.kind(), c.kind) << e.what();
      ExpectNames(e.what(), c.parts);
      // A value from an override has no line of the file.
      EXPECT_EQ(std::string(e.what()).find("(line"), std::string::npos) << e.what();
    }
  }
}

// The dependent-value rule: nothing is adjusted, the error says which overrides were applied.
TEST_F(ScenarioTest, ADependentValueIsNotAdjustedAndTheErrorListsTheOverrides) {
  const std::string path = Write(BaseYaml(), "dependent.yaml");
  try {
    LoadScenario(path, {}, {{"rope_length", "0.8"}});
    ADD_FAILURE() << "a rope shorter than distance loaded";
  } catch (const ScenarioError& e) {
    ExpectNames(e.what(), {"'distance'", "below rope_length = 0.8",
                           "with the overrides "
                           "rope_length=0.8",
                           "override those too"});
  }
  const Scenario s = LoadScenario(path, {}, {{"rope_length", "0.8"}, {"distance", "[0.3, 0.7]"}});
  EXPECT_EQ(s.limits.distance_max_m, 0.7);
}

}  // namespace
}  // namespace tetherplan
