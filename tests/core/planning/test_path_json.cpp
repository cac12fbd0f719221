// Tests for core/planning/path_json: the exact text of the path JSON (its layout is what other
// tools read), full-precision numbers that read back bit for bit, the rule of an invalid
// endpoint, and atomic writing (nothing left behind on failure, non-finite numbers refused).

#include "core/planning/path_json.h"

#include "tests/core/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace tetherplan {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

PlanResult SolvedResult() {
  PlanResult r;
  r.status = PlanStatus::kSolved;
  FormationState a, b;
  a << -1.25, -1, 1, 0.1, 0.6, 0;
  b << 1.25, 1, 1, M_PI / 2, 0.6, -0.2;
  r.formation = {a, b};
  r.uav1 = {Eigen::Vector3d(-1, -1, 1), Eigen::Vector3d(1.25, 1.3, 0.9)};
  r.uav2 = {Eigen::Vector3d(-1.5, -1, 1), Eigen::Vector3d(1.25, 0.7, 1e-300)};
  r.stats.planning_time_s = 0.25;
  r.stats.simplification_time_s = 0.125;
  r.stats.validity_checks = 1234;
  r.stats.raw_waypoints = 7;
  r.stats.simplification_reverted = true;
  r.stats.uav1_path_length_m = 3.5;
  r.stats.uav2_path_length_m = 1.0 / 3;
  r.provenance.motion_resolution_m = 1.0 / 64;
  return r;
}

TEST(WritePathJson, WritesTheDocumentedLayoutExactly) {
  const TempDir dir("tetherplan_path_json_");
  const fs::path file = dir.path() / "path.json";
  WritePathJson(file.string(), "tab\there \"q\" \x01", 1.2, SolvedResult());
  // Recorded from the writer before it moved to its own file; %.17g numbers.
  EXPECT_EQ(ReadFile(file),
            "{\n"
            "  \"scenario\": \"tab\\there \\\"q\\\" \\u0001\",\n"
            "  \"rope_length\": 1.2,\n"
            "  \"status\": \"solved\",\n"
            "  \"formation\": [\n"
            "    [-1.25, -1, 1, 0.10000000000000001, 0.59999999999999998, 0],\n"
            "    [1.25, 1, 1, 1.5707963267948966, 0.59999999999999998, -0.20000000000000001]\n"
            "  ],\n"
            "  \"uav1\": [\n"
            "    [-1, -1, 1],\n"
            "    [1.25, 1.3, 0.90000000000000002]\n"
            "  ],\n"
            "  \"uav2\": [\n"
            "    [-1.5, -1, 1],\n"
            "    [1.25, 0.69999999999999996, 1e-300]\n"
            "  ],\n"
            "  \"stats\": {\"planning_time_s\": 0.25, \"simplification_time_s\": 0.125, "
            "\"validity_checks\": 1234, \"raw_waypoints\": 7, \"simplification_reverted\": true, "
            "\"uav1_path_length_m\": 3.5, \"uav2_path_length_m\": 0.33333333333333331},\n"
            // Appended after the recorded keys, which are unchanged: made from given waypoints.
            "  \"provenance\": {\"library_version\": \"" TETHERPLAN_VERSION_STRING
            "\", "
            "\"origin\": \"given_waypoints\", \"planner\": null, \"seed\": null, "
            "\"time_limit_s\": null, \"simplify\": null, \"simplify_time_s\": null, "
            "\"max_checks\": null, \"motion_resolution_m\": 0.015625},\n"
            "  \"units\": {\"length\": \"m\", \"angle\": \"rad\", \"time\": \"s\", "
            "\"frame\": \"world: the scenario's frame, z up\", "
            "\"formation_columns\": [\"x\", \"y\", \"z\", \"yaw\", \"d\", \"theta\"], "
            "\"formation\": \"x, y, z: midpoint of the two UAVs (m); yaw: heading of UAV1 seen "
            "from UAV2, atan2(y1 - y2, x1 - x2) (rad); d: UAV distance (m); theta: elevation of "
            "UAV1 over UAV2, asin((z1 - z2) / d) (rad)\", \"uav_columns\": [\"x\", \"y\", "
            "\"z\"]}\n"
            "}\n");
}

TEST(WritePathJson, APlannedPathRecordsItsRequest) {
  const TempDir dir("tetherplan_path_json_");
  const fs::path file = dir.path() / "planned.json";
  PlanResult r = SolvedResult();
  PlanRequest request;
  request.algorithm = "rrtconnect";
  request.seed = 4000000000u;  // beyond int: written as the unsigned seed
  request.time_limit_s = 2.5;
  request.simplify = false;
  request.simplify_time_s = 0.75;
  request.max_checks = 5000;
  request.motion_resolution_m = 0.03125;
  r.provenance = {request, request.motion_resolution_m};
  WritePathJson(file.string(), "x", 1.2, r);
  EXPECT_NE(ReadFile(file).find(
                "  \"provenance\": {\"library_version\": \"" TETHERPLAN_VERSION_STRING "\", "
                "\"origin\": \"planned\", \"planner\": \"rrtconnect\", \"seed\": 4000000000, "
                "\"time_limit_s\": 2.5, \"simplify\": false, \"simplify_time_s\": 0.75, "
                "\"max_checks\": 5000, \"motion_resolution_m\": 0.03125},\n"),
            std::string::npos)
      << ReadFile(file);
}

TEST(WritePathJson, NumbersReadBackBitForBit) {
  const TempDir dir("tetherplan_path_json_");
  const fs::path file = dir.path() / "path.json";
  const PlanResult r = SolvedResult();
  WritePathJson(file.string(), "x", 1.2, r);
  const std::string json = ReadFile(file);
  // The second formation row: the numbers between its brackets.
  const size_t open = json.find("[1.25, 1, 1, ");
  ASSERT_NE(open, std::string::npos) << json;
  const char* p = json.c_str() + open + 1;
  for (int i = 0; i < 6; ++i) {
    char* next;
    EXPECT_EQ(std::strtod(p, &next), r.formation[1][i]) << i;
    p = next + (*next == ',' ? 2 : 0);
  }
}

TEST(WritePathJson, AnInvalidEndpointNamesTheRule) {
  const TempDir dir("tetherplan_path_json_");
  const fs::path file = dir.path() / "invalid.json";
  PlanResult invalid;
  invalid.status = PlanStatus::kInvalidGoal;
  invalid.failed_rule = StateRule::kTautRope;
  WritePathJson(file.string(), "x", 1.2, invalid);
  const std::string json = ReadFile(file);
  EXPECT_NE(json.find("  \"status\": \"invalid_goal\",\n  \"failed_rule\": \"taut_rope\",\n"
                      "  \"failed_rule_message\": \"" +
                      std::string(ToString(StateRule::kTautRope)) + "\",\n  \"formation\": [],\n"),
            std::string::npos)
      << json;
  // Solved results carry no rule.
  WritePathJson(file.string(), "x", 1.2, SolvedResult());
  EXPECT_EQ(ReadFile(file).find("failed_rule"), std::string::npos);
}

TEST(WritePathJson, ReplacesAtomicallyAndLeavesNothingBehindOnFailure) {
  const TempDir dir("tetherplan_path_json_");
  const fs::path file = dir.path() / "path.json";
  const fs::path fresh = dir.path() / "fresh.json";
  WritePathJson(fresh.string(), "x", 1.2, SolvedResult());
  std::ofstream(file) << std::string(100000, 'x');  // a larger file is replaced whole
  WritePathJson(file.string(), "x", 1.2, SolvedResult());
  EXPECT_EQ(ReadFile(file), ReadFile(fresh));
  int entries = 0;  // no temporary file left
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    ++entries;
    EXPECT_TRUE(entry.path() == file || entry.path() == fresh) << entry.path();
  }
  EXPECT_EQ(entries, 2);

  // A directory that does not exist: throws naming the file, creates nothing.
  const fs::path missing = dir.path() / "no_such_dir" / "path.json";
  try {
    WritePathJson(missing.string(), "x", 1.2, SolvedResult());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(missing.parent_path()));
}

TEST(WritePathJson, RefusesNonFiniteNumbersNamingTheField) {
  const TempDir dir("tetherplan_path_json_");
  const fs::path file = dir.path() / "broken.json";
  PlanResult broken = SolvedResult();
  broken.stats.planning_time_s = std::nan("");
  try {
    WritePathJson(file.string(), "x", 1.2, broken);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'stats.planning_time_s' is not finite"),
              std::string::npos)
        << e.what();
  }
  broken = SolvedResult();
  broken.uav2[1].z() = HUGE_VAL;
  EXPECT_THROW(WritePathJson(file.string(), "x", 1.2, broken), std::runtime_error);
  EXPECT_THROW(WritePathJson(file.string(), "x", std::nan(""), SolvedResult()), std::runtime_error);
  EXPECT_FALSE(fs::exists(file));
}

}  // namespace
}  // namespace tetherplan
