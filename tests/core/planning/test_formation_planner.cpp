// Tests for core/formation_planner: OMPL planning in the formation space on synthetic scenes
// written to a temporary directory (binary STL boxes), with an independent dense re-check of
// every returned path, reproducibility per seed, the outcome codes and the JSON writer.

#include "core/planning/formation_planner.h"

#include "core/world/scenario.h"
#include "core/world/scene.h"
#include "tests/core/test_support.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace tetherplan {
namespace {

namespace fs = std::filesystem;
using Vec3 = Eigen::Vector3d;
using testing::AddBox;
using testing::Facet;
using testing::kDeg;
using testing::State;
using testing::TempDir;
using testing::WriteBinaryStl;

Scenario BaseScenario(const std::string& name) {
  Scenario s;
  s.name = name;
  s.rope_length_m = 1.2;
  s.bounds_min_m = Vec3(-2, -2, 0.5);
  s.bounds_max_m = Vec3(2, 2, 2.75);
  s.limits.distance_min_m = 0.3;
  s.limits.distance_max_m = 1.0;
  s.start = State(-1.25, -1, 1.0, 90, 0.6, 0);
  s.goal = State(1.25, 1, 1.0, 90, 0.6, 0);
  return s;
}

void AddObstacle(Scenario* s, const fs::path& stl) {
  ObstacleSpec o;
  o.mesh_path = stl.string();
  s->obstacles.push_back(o);
}

// A wall at x ∈ [−0.125, 0.125] across the whole bounds with a window y ∈ [−0.5, 0.5],
// z ∈ [1.25, 2]: four closed boxes (the wall rises above the bounds, so only the window leads
// through).
std::shared_ptr<const Scene> WindowScene(const TempDir& dir, double half_width = 0.5) {
  Scenario s = BaseScenario("window");
  const double t = 0.125, w = half_width;
  const std::vector<std::pair<Vec3, Vec3>> boxes = {{Vec3(-t, -2.5, 0), Vec3(t, -w, 3.5)},
                                                    {Vec3(-t, w, 0), Vec3(t, 2.5, 3.5)},
                                                    {Vec3(-t, -w, 0), Vec3(t, w, 1.25)},
                                                    {Vec3(-t, -w, 2), Vec3(t, w, 3.5)}};
  for (size_t i = 0; i < boxes.size(); ++i) {
    std::vector<Facet> facets;
    AddBox(boxes[i].first, boxes[i].second, false, &facets);
    const fs::path stl =
        dir.path() / ("wall" + std::to_string(i) + "_" + std::to_string(w) + ".stl");
    WriteBinaryStl(stl, facets);
    AddObstacle(&s, stl);
  }
  return std::make_shared<const Scene>(s);
}

// Open space with one small box away from the straight line.
std::shared_ptr<const Scene> EasyScene(const TempDir& dir) {
  Scenario s = BaseScenario("easy");
  std::vector<Facet> facets;
  AddBox(Vec3(-0.25, 1.25, 0.5), Vec3(0.25, 1.75, 1.0), false, &facets);
  const fs::path stl = dir.path() / "easy_box.stl";
  WriteBinaryStl(stl, facets);
  AddObstacle(&s, stl);
  return std::make_shared<const Scene>(s);
}

// The goal sits in the cavity of a sealed hollow box (outer shell outward, inner shell inward:
// a closed mesh whose cavity is outside the solid), so it is valid but unreachable.
std::shared_ptr<const Scene> SealedScene(const TempDir& dir) {
  Scenario s = BaseScenario("sealed");
  std::vector<Facet> facets;
  AddBox(Vec3(0.25, -1, 0.5), Vec3(2.5, 1, 2.75), false, &facets);
  AddBox(Vec3(0.375, -0.875, 0.625), Vec3(2.375, 0.875, 2.625), true, &facets);
  const fs::path stl = dir.path() / "sealed.stl";
  WriteBinaryStl(stl, facets);
  AddObstacle(&s, stl);
  s.goal = State(1.375, 0, 1.625, 90, 0.6, 0);
  return std::make_shared<const Scene>(s);
}

PlanRequest Request(const std::string& algorithm, std::uint32_t seed, double time_limit_s) {
  PlanRequest r;
  r.algorithm = algorithm;
  r.seed = seed;
  r.time_limit_s = time_limit_s;
  return r;
}

// Independent dense re-check: every state of every segment at SegmentCount(…, resolution/2),
// one plain Check each — what PlanFormationPath promises of the paths it returns.
::testing::AssertionResult DenseValid(const Scene& scene, const std::vector<FormationState>& path,
                                      double resolution_m) {
  if (path.size() < 2)
    return ::testing::AssertionFailure() << "path has " << path.size() << " states";
  CollisionScratch scratch(scene);
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const int n =
        SegmentCount(path[i], path[i + 1], scene.scenario().rope_length_m, 0.5 * resolution_m);
    for (int k = 0; k <= n; ++k) {
      const FormationState s = Interpolate(path[i], path[i + 1], double(k) / n);
      const StateRule rule = scene.Check(s, &scratch);
      if (rule != StateRule::kValid) {
        return ::testing::AssertionFailure()
               << "segment " << i << " step " << k << "/" << n << ": " << ToString(rule);
      }
    }
  }
  return ::testing::AssertionSuccess();
}

void ExpectConsistentResult(const Scene& scene, const PlanRequest& request, const PlanResult& r) {
  ASSERT_EQ(r.formation.size(), r.uav1.size());
  ASSERT_EQ(r.formation.size(), r.uav2.size());
  for (size_t i = 0; i < r.formation.size(); ++i) {
    const UavPositions p = Decompose(r.formation[i]);
    EXPECT_EQ(p.p1_world, r.uav1[i]);
    EXPECT_EQ(p.p2_world, r.uav2[i]);
  }
  EXPECT_TRUE(DenseValid(scene, r.formation, request.motion_resolution_m));
  EXPECT_GT(r.stats.validity_checks, 0);
  EXPECT_GE(r.stats.raw_waypoints, 2);
  EXPECT_GT(r.stats.uav1_path_length_m, 0);
  EXPECT_GT(r.stats.uav2_path_length_m, 0);
}

// ---------------------------------------------------------------------------------------------

class PlannerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("tetherplan_planner_");
    window_ = WindowScene(*dir_, 0.5);
    narrow_ = WindowScene(*dir_, 0.25);
    easy_ = EasyScene(*dir_);
    sealed_ = SealedScene(*dir_);
  }
  static void TearDownTestSuite() {
    window_.reset();
    narrow_.reset();
    easy_.reset();
    sealed_.reset();
    delete dir_;
  }
  static TempDir* dir_;
  static std::shared_ptr<const Scene> window_, narrow_, easy_, sealed_;
};
TempDir* PlannerTest::dir_ = nullptr;
std::shared_ptr<const Scene> PlannerTest::window_, PlannerTest::narrow_, PlannerTest::easy_,
    PlannerTest::sealed_;

TEST_F(PlannerTest, RrtSolvesTheWindowWithExactEndpoints) {
  // The narrow window does not let the start's shape through: the formation must reconfigure.
  ASSERT_EQ(narrow_->Check(State(0, 0, 1.8, 90, 0.6, 0)), StateRule::kCollision);
  ASSERT_EQ(window_->Check(State(0, 0, 1.8, 90, 0.6, 0)), StateRule::kValid);
  const PlanRequest request = Request("rrt", 7, 30);
  const PlanResult r = PlanFormationPath(*narrow_, request);
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  EXPECT_EQ(r.formation.front(), narrow_->scenario().start);
  EXPECT_EQ(r.formation.back(), narrow_->scenario().goal);
  ExpectConsistentResult(*narrow_, request, r);
  // Through the window: some state of the path is within the wall's x range.
  bool crossed = false;
  for (size_t i = 0; i + 1 < r.formation.size(); ++i) {
    crossed |= (r.formation[i].x() < 0) != (r.formation[i + 1].x() < 0);
  }
  EXPECT_TRUE(crossed);
  // No UAV path can be shorter than the straight line between its endpoints.
  const UavPositions a = Decompose(narrow_->scenario().start),
                     b = Decompose(narrow_->scenario().goal);
  EXPECT_GE(r.stats.uav1_path_length_m, (b.p1_world - a.p1_world).norm() - 1e-9);
  EXPECT_GE(r.stats.uav2_path_length_m, (b.p2_world - a.p2_world).norm() - 1e-9);
}

TEST_F(PlannerTest, UnsimplifiedPathIsTheRawPathAndValid) {
  PlanRequest request = Request("rrt", 3, 30);
  request.simplify = false;
  const PlanResult r = PlanFormationPath(*window_, request);
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  EXPECT_EQ(static_cast<int>(r.formation.size()), r.stats.raw_waypoints);
  EXPECT_FALSE(r.stats.simplification_reverted);
  ExpectConsistentResult(*window_, request, r);
}

TEST_F(PlannerTest, SimplificationShortensTheRrtPath) {
  PlanRequest raw_request = Request("rrt", 11, 30);
  raw_request.simplify = false;
  const PlanResult raw = PlanFormationPath(*window_, raw_request);
  const PlanResult simplified = PlanFormationPath(*window_, Request("rrt", 11, 30));
  ASSERT_EQ(raw.status, PlanStatus::kSolved);
  ASSERT_EQ(simplified.status, PlanStatus::kSolved);
  EXPECT_EQ(raw.stats.raw_waypoints, simplified.stats.raw_waypoints);  // same planning run
  EXPECT_LE(simplified.formation.size(), raw.formation.size());
  EXPECT_LE(simplified.stats.uav1_path_length_m + simplified.stats.uav2_path_length_m,
            raw.stats.uav1_path_length_m + raw.stats.uav2_path_length_m + 1e-9);
}

TEST_F(PlannerTest, SameSeedSamePathDifferentSeedDifferentPath) {
  for (const std::string algorithm : {"rrt", "rrtconnect", "rrtstar", "prm"}) {
    SCOPED_TRACE(algorithm);
    // A generous limit: the planners stop on their own (first solution / refinement budget),
    // never on the clock, so the runs are reproducible.
    const PlanResult a = PlanFormationPath(*window_, Request(algorithm, 42, 60));
    const PlanResult b = PlanFormationPath(*window_, Request(algorithm, 42, 60));
    const PlanResult c = PlanFormationPath(*window_, Request(algorithm, 43, 60));
    ASSERT_EQ(a.status, PlanStatus::kSolved);
    ASSERT_EQ(b.status, PlanStatus::kSolved);
    ASSERT_EQ(c.status, PlanStatus::kSolved);
    ASSERT_EQ(a.formation.size(), b.formation.size());
    for (size_t i = 0; i < a.formation.size(); ++i) EXPECT_EQ(a.formation[i], b.formation[i]) << i;
    EXPECT_EQ(a.stats.raw_waypoints, b.stats.raw_waypoints);
    EXPECT_EQ(a.stats.validity_checks, b.stats.validity_checks);
    EXPECT_FALSE(a.formation == c.formation);
  }
}

TEST_F(PlannerTest, LazyPrmAndInformedRrtStarAreReproducibleToo) {
  // Reproducible by construction (seeded sampler / seeded rng_); kpiece and bitstar are not
  // guaranteed to be (their private RNGs cannot be reseeded).
  for (const std::string algorithm : {"lazyprm", "informed_rrtstar"}) {
    SCOPED_TRACE(algorithm);
    const PlanResult a = PlanFormationPath(*easy_, Request(algorithm, 8, 60));
    const PlanResult b = PlanFormationPath(*easy_, Request(algorithm, 8, 60));
    ASSERT_EQ(a.status, PlanStatus::kSolved);
    ASSERT_EQ(b.status, PlanStatus::kSolved);
    EXPECT_EQ(a.formation, b.formation);
    EXPECT_EQ(a.stats.validity_checks, b.stats.validity_checks);
  }
}

TEST_F(PlannerTest, ConcurrentPlansOnOneSceneMatchSequentialOnes) {
  // No global state: two threads planning on the same Scene get the sequential answers.
  const PlanResult expected5 = PlanFormationPath(*window_, Request("rrt", 5, 30));
  const PlanResult expected6 = PlanFormationPath(*window_, Request("rrtconnect", 6, 30));
  PlanResult got5, got6;
  std::thread t5([&] { got5 = PlanFormationPath(*window_, Request("rrt", 5, 30)); });
  std::thread t6([&] { got6 = PlanFormationPath(*window_, Request("rrtconnect", 6, 30)); });
  t5.join();
  t6.join();
  ASSERT_EQ(expected5.status, PlanStatus::kSolved);
  ASSERT_EQ(expected6.status, PlanStatus::kSolved);
  EXPECT_EQ(got5.formation, expected5.formation);
  EXPECT_EQ(got6.formation, expected6.formation);
}

TEST_F(PlannerTest, CoarseResolutionPathsAreValidAtTheirResolution) {
  // A 1 cm plate with a window, planned at a coarse 0.2 m resolution: samples that far apart
  // would step over the plate (the body is 0.16 m thick) but for their clearance of half the
  // resolution, and shortcuts cut segments where their samples did not lie. Whatever comes
  // back must still be valid at every state of the half-resolution re-check.
  Scenario s = BaseScenario("thin");
  std::vector<Facet> facets;
  const double t = 0.005, w = 0.5;
  for (const auto& box : std::vector<std::pair<Vec3, Vec3>>{{Vec3(-t, -2.5, 0), Vec3(t, -w, 3.5)},
                                                            {Vec3(-t, w, 0), Vec3(t, 2.5, 3.5)},
                                                            {Vec3(-t, -w, 0), Vec3(t, w, 1.25)},
                                                            {Vec3(-t, -w, 2), Vec3(t, w, 3.5)}}) {
    AddBox(box.first, box.second, false, &facets);
  }
  const fs::path stl = dir_->path() / "thin.stl";
  WriteBinaryStl(stl, facets);
  AddObstacle(&s, stl);
  const Scene scene(s);
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    SCOPED_TRACE(seed);
    PlanRequest request = Request("rrt", seed, 10);
    request.motion_resolution_m = 0.2;
    const PlanResult r = PlanFormationPath(scene, request);
    ASSERT_EQ(r.status, PlanStatus::kSolved);
    EXPECT_TRUE(DenseValid(scene, r.formation, request.motion_resolution_m));
  }
}

TEST_F(PlannerTest, InvalidStartAndGoalReportTheRule) {
  PlanRequest request = Request("rrt", 1, 5);
  request.override_endpoints = true;
  request.start = State(-3, 0, 1.625, 90, 0.6, 0);  // outside the bounds
  request.goal = window_->scenario().goal;
  PlanResult r = PlanFormationPath(*window_, request);
  EXPECT_EQ(r.status, PlanStatus::kInvalidStart);
  EXPECT_EQ(r.failed_rule, StateRule::kOutOfBounds);
  EXPECT_TRUE(r.formation.empty());

  request.start = window_->scenario().start;
  request.goal = State(0, 1.25, 1.625, 0, 0.6, 0);  // inside the wall
  r = PlanFormationPath(*window_, request);
  EXPECT_EQ(r.status, PlanStatus::kInvalidGoal);
  EXPECT_EQ(r.failed_rule, StateRule::kCollision);

  request.goal = State(1.25, 0, 1.625, 0, 1.1, 0);  // d above its maximum
  r = PlanFormationPath(*window_, request);
  EXPECT_EQ(r.status, PlanStatus::kInvalidGoal);
  EXPECT_EQ(r.failed_rule, StateRule::kDistanceAboveMax);

  request.goal = State(1.25, 0, 1.625, 0, 0.6, 70);  // theta above its maximum
  r = PlanFormationPath(*window_, request);
  EXPECT_EQ(r.status, PlanStatus::kInvalidGoal);
  EXPECT_EQ(r.failed_rule, StateRule::kThetaAboveMax);
}

TEST_F(PlannerTest, UnreachableGoalEndsWithinTheLimit) {
  // The goal is valid (in the cavity) but sealed off.
  ASSERT_EQ(sealed_->Check(sealed_->scenario().goal), StateRule::kValid);
  ASSERT_EQ(sealed_->Check(sealed_->scenario().start), StateRule::kValid);
  for (const std::string algorithm : {"rrt", "rrtconnect", "prm"}) {
    SCOPED_TRACE(algorithm);
    PlanRequest request = Request(algorithm, 5, 1.0);
    request.simplify = false;
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult r = PlanFormationPath(*sealed_, request);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_TRUE(r.status == PlanStatus::kTimeout || r.status == PlanStatus::kApproximate)
        << ToString(r.status);
    EXPECT_LE(elapsed, request.time_limit_s * 1.1 + 0.5);
    if (r.status == PlanStatus::kApproximate) {
      EXPECT_EQ(r.formation.front(), sealed_->scenario().start);
      EXPECT_TRUE(DenseValid(*sealed_, r.formation, request.motion_resolution_m));
    } else {
      EXPECT_TRUE(r.formation.empty());
    }
  }
}

TEST_F(PlannerTest, EveryPlannerNameSolvesTheEasyScene) {
  for (const std::string& algorithm : PlannerNames()) {
    SCOPED_TRACE(algorithm);
    PlanRequest request = Request(algorithm, 9, 3);
    request.simplify_time_s = 0.5;
    const PlanResult r = PlanFormationPath(*easy_, request);
    ASSERT_EQ(r.status, PlanStatus::kSolved) << ToString(r.status);
    EXPECT_EQ(r.formation.front(), easy_->scenario().start);
    EXPECT_EQ(r.formation.back(), easy_->scenario().goal);
    ExpectConsistentResult(*easy_, request, r);
  }
}

TEST_F(PlannerTest, EndpointsCloserThanTheSampleClearanceStayReachable) {
  // Tree motions keep half the resolution (5 mm) as clearance at every sample but the start and
  // the goal. An endpoint 0.5–3 mm above the easy scene's box, with a yaw OMPL stores wrapped
  // (270° as −90°), stays reachable: PRM reaches it as a start and as a goal, RRT leaves it as
  // a start. (RRT rarely reaches such a goal: its last motion must come almost straight down
  // onto it, with yaw, d and θ already matched. Measured: not in 30 s.)
  FormationState near = State(0, 1.5, 2.0, 270, 0.6, 0);
  CollisionScratch scratch(*easy_);
  double lo = 1.2, hi = 2.0;  // collides at lo, clear at hi
  ASSERT_NE(easy_->Check(State(0, 1.5, lo, 270, 0.6, 0)), StateRule::kValid);
  for (int i = 0; i < 60; ++i) {
    near[kCentreZ] = 0.5 * (lo + hi);
    const double clearance = easy_->Clearance(near, &scratch);
    if (clearance > 0.0005 && clearance < 0.003) break;
    (clearance <= 0.0005 ? lo : hi) = near[kCentreZ];
  }
  const double clearance = easy_->Clearance(near, &scratch);
  ASSERT_GT(clearance, 0.0005);
  ASSERT_LT(clearance, 0.003);
  ASSERT_EQ(easy_->Check(near), StateRule::kValid);
  for (const std::string algorithm : {"rrt", "prm"}) {
    for (const bool near_is_start : {true, false}) {
      if (algorithm == "rrt" && !near_is_start) continue;
      SCOPED_TRACE(algorithm + (near_is_start ? ": from the box" : ": to the box"));
      PlanRequest request = Request(algorithm, 4, 5);
      request.override_endpoints = true;
      request.start = near_is_start ? near : easy_->scenario().start;
      request.goal = near_is_start ? easy_->scenario().goal : near;
      const PlanResult r = PlanFormationPath(*easy_, request);
      ASSERT_EQ(r.status, PlanStatus::kSolved) << ToString(r.status);
      EXPECT_EQ(r.formation.front(), request.start);
      EXPECT_EQ(r.formation.back(), request.goal);
      ExpectConsistentResult(*easy_, request, r);
    }
  }
}

TEST_F(PlannerTest, UnknownAlgorithmAndBadSettingsThrow) {
  try {
    PlanFormationPath(*easy_, Request("astar", 1, 1));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("astar"), std::string::npos) << what;
    for (const std::string& name : PlannerNames())
      EXPECT_NE(what.find(name), std::string::npos) << what;
  }
  EXPECT_THROW(PlanFormationPath(*easy_, Request("rrt", 1, 0)), std::invalid_argument);
  PlanRequest request = Request("rrt", 1, 1);
  request.motion_resolution_m = 0;
  EXPECT_THROW(PlanFormationPath(*easy_, request), std::invalid_argument);
  request = Request("rrt", 1, 1);
  request.simplify_time_s = -1;
  EXPECT_THROW(PlanFormationPath(*easy_, request), std::invalid_argument);
}

TEST_F(PlannerTest, RequestFromScenarioCopiesThePlannerSettings) {
  Scenario s = easy_->scenario();
  s.planner.algorithm = "prm";
  s.planner.time_limit_s = 3.5;
  s.planner.seed = 77;
  s.planner.simplify = false;
  s.planner.motion_resolution_m = 0.02;
  s.planner.simplify_time_s = 0.25;
  const PlanRequest r = RequestFromScenario(s);
  EXPECT_EQ(r.algorithm, "prm");
  EXPECT_EQ(r.time_limit_s, 3.5);
  EXPECT_EQ(r.seed, 77u);
  EXPECT_FALSE(r.simplify);
  EXPECT_EQ(r.motion_resolution_m, 0.02);
  EXPECT_EQ(r.simplify_time_s, 0.25);
  EXPECT_FALSE(r.override_endpoints);
}

// ---------------------------------------------------------------------------------------------
// Status names and the JSON file.

TEST(PlanStatus, SnakeCaseNames) {
  EXPECT_STREQ(ToString(PlanStatus::kSolved), "solved");
  EXPECT_STREQ(ToString(PlanStatus::kApproximate), "approximate");
  EXPECT_STREQ(ToString(PlanStatus::kTimeout), "timeout");
  EXPECT_STREQ(ToString(PlanStatus::kInvalidStart), "invalid_start");
  EXPECT_STREQ(ToString(PlanStatus::kInvalidGoal), "invalid_goal");
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// The numbers of the array following `"key": [[`, first row.
std::vector<double> FirstRow(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\": [");
  if (at == std::string::npos) return {};
  const size_t open = json.find('[', json.find('[', at) + 1);
  const size_t close = json.find(']', open);
  std::vector<double> values;
  const char* p = json.c_str() + open + 1;
  const char* end = json.c_str() + close;
  while (p < end) {
    char* next;
    values.push_back(std::strtod(p, &next));
    p = next;
    while (p < end && (*p == ',' || *p == ' ')) ++p;
  }
  return values;
}

TEST_F(PlannerTest, WritePathJsonRoundTripAndAtomicity) {
  const PlanResult r = PlanFormationPath(*easy_, Request("rrtconnect", 4, 5));
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  const fs::path out_dir = dir_->path() / "json";
  fs::create_directories(out_dir);
  const fs::path file = out_dir / "path.json";
  WritePathJson(file.string(), "easy \"quoted\"", 1.2, r);
  WritePathJson(file.string(), "easy \"quoted\"", 1.2, r);  // overwrites in place
  const std::string json = ReadFile(file);
  for (const char* key :
       {"\"scenario\": \"easy \\\"quoted\\\"\"", "\"rope_length\": 1.2", "\"status\": \"solved\"",
        "\"formation\": [", "\"uav1\": [", "\"uav2\": [", "\"stats\": {",
        "\"validity_checks\": ", "\"planning_time_s\": ", "\"uav1_path_length_m\": ",
        "\"simplification_reverted\": false"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  }
  EXPECT_EQ(json.find("failed_rule"), std::string::npos);
  EXPECT_EQ(json.find("nan"), std::string::npos);
  // Full precision: the first rows read back bit for bit.
  const std::vector<double> first = FirstRow(json, "formation");
  ASSERT_EQ(first.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(first[i], r.formation.front()[i]) << i;
  const std::vector<double> uav1 = FirstRow(json, "uav1");
  ASSERT_EQ(uav1.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(uav1[i], r.uav1.front()[i]) << i;
  // Balanced brackets and braces (a cheap well-formedness check).
  int square = 0, curly = 0;
  bool in_string = false;
  for (size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    square += (c == '[') - (c == ']');
    curly += (c == '{') - (c == '}');
    ASSERT_GE(square, 0);
    ASSERT_GE(curly, 0);
  }
  EXPECT_EQ(square, 0);
  EXPECT_EQ(curly, 0);
  // Nothing but the file itself is left in the directory.
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(out_dir)) {
    ++entries;
    EXPECT_EQ(entry.path().filename(), "path.json");
  }
  EXPECT_EQ(entries, 1);

  // An invalid-start result names the rule.
  PlanResult invalid;
  invalid.status = PlanStatus::kInvalidStart;
  invalid.failed_rule = StateRule::kOutOfBounds;
  WritePathJson((out_dir / "invalid.json").string(), "x", 1.2, invalid);
  const std::string invalid_json = ReadFile(out_dir / "invalid.json");
  EXPECT_NE(invalid_json.find("\"status\": \"invalid_start\""), std::string::npos) << invalid_json;
  EXPECT_NE(invalid_json.find("\"failed_rule\": \"out_of_bounds\""), std::string::npos)
      << invalid_json;
  EXPECT_NE(invalid_json.find("\"formation\": []"), std::string::npos) << invalid_json;

  // A directory that does not exist: throws naming the file, leaves nothing behind.
  const fs::path missing = dir_->path() / "no_such_dir" / "path.json";
  try {
    WritePathJson(missing.string(), "x", 1.2, r);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(missing.parent_path()));

  // A non-finite number is refused before anything is written.
  PlanResult broken = r;
  broken.stats.planning_time_s = std::nan("");
  const fs::path broken_file = out_dir / "broken.json";
  EXPECT_THROW(WritePathJson(broken_file.string(), "x", 1.2, broken), std::runtime_error);
  EXPECT_FALSE(fs::exists(broken_file));
}

}  // namespace
}  // namespace tetherplan
