// Tests for core/planning/formation_planner: OMPL planning in the formation space on synthetic
// scenes written to a temporary directory (binary STL boxes), with an independent dense re-check
// of every returned path, reproducibility per seed, the outcome codes, the check budget and
// CheckedPath. No test races the clock: every search that must succeed gets a time limit it
// never reaches (a slow build, e.g. under AddressSanitizer on a loaded machine, only takes
// longer) and a check budget that ends it deterministically if it does not.

#include "core/planning/formation_planner.h"

#include "core/geometry/formation_segment.h"
#include "core/world/scenario.h"
#include "core/world/scene.h"
#include "tests/core/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace tetherplan {
namespace {

namespace fs = std::filesystem;
using Vec3 = Eigen::Vector3d;
using testing::AddBox;
using testing::ClockFree;
using testing::Facet;
using testing::kCheckBudget;
using testing::kDeg;
using testing::kNeverReachedS;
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

// `s` with one obstacle: `facets` written to `stl`.
std::shared_ptr<const Scene> WithMesh(Scenario s, const fs::path& stl,
                                      const std::vector<Facet>& facets) {
  WriteBinaryStl(stl, facets);
  AddObstacle(&s, stl);
  return std::make_shared<const Scene>(s);
}

// The four boxes of a wall at x ∈ [−t, t] across the whole bounds with a window y ∈ [−w, w],
// z ∈ [1.25, 2] (the wall rises above the bounds, so only the window leads through).
std::vector<std::pair<Vec3, Vec3>> WallWithWindow(double t, double w) {
  return {{Vec3(-t, -2.5, 0), Vec3(t, -w, 3.5)},
          {Vec3(-t, w, 0), Vec3(t, 2.5, 3.5)},
          {Vec3(-t, -w, 0), Vec3(t, w, 1.25)},
          {Vec3(-t, -w, 2), Vec3(t, w, 3.5)}};
}

// A 0.25 m wall with a window of half width `half_width`: four closed boxes, one mesh each.
std::shared_ptr<const Scene> WindowScene(const TempDir& dir, double half_width = 0.5) {
  Scenario s = BaseScenario("window");
  const std::vector<std::pair<Vec3, Vec3>> boxes = WallWithWindow(0.125, half_width);
  for (size_t i = 0; i < boxes.size(); ++i) {
    std::vector<Facet> facets;
    AddBox(boxes[i].first, boxes[i].second, false, &facets);
    const fs::path stl =
        dir.path() / ("wall" + std::to_string(i) + "_" + std::to_string(half_width) + ".stl");
    WriteBinaryStl(stl, facets);
    AddObstacle(&s, stl);
  }
  return std::make_shared<const Scene>(s);
}

// Open space with one small box away from the straight line.
std::shared_ptr<const Scene> EasyScene(const TempDir& dir) {
  std::vector<Facet> facets;
  AddBox(Vec3(-0.25, 1.25, 0.5), Vec3(0.25, 1.75, 1.0), false, &facets);
  return WithMesh(BaseScenario("easy"), dir.path() / "easy_box.stl", facets);
}

// The goal sits in the cavity of a sealed hollow box (outer shell outward, inner shell inward:
// a closed mesh whose cavity is outside the solid), so it is valid but unreachable.
std::shared_ptr<const Scene> SealedScene(const TempDir& dir) {
  Scenario s = BaseScenario("sealed");
  s.goal = State(1.375, 0, 1.625, 90, 0.6, 0);
  std::vector<Facet> facets;
  AddBox(Vec3(0.25, -1, 0.5), Vec3(2.5, 1, 2.75), false, &facets);
  AddBox(Vec3(0.375, -0.875, 0.625), Vec3(2.375, 0.875, 2.625), true, &facets);
  return WithMesh(s, dir.path() / "sealed.stl", facets);
}

PlanRequest Request(const std::string& algorithm, std::uint32_t seed) {
  PlanRequest r;
  r.algorithm = algorithm;
  r.seed = seed;
  return ClockFree(r);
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
  const PlanRequest request = Request("rrt", 7);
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
  PlanRequest request = Request("rrt", 3);
  request.simplify = false;
  const PlanResult r = PlanFormationPath(*window_, request);
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  EXPECT_EQ(static_cast<int>(r.formation.size()), r.stats.raw_waypoints);
  EXPECT_FALSE(r.stats.simplification_reverted);
  ExpectConsistentResult(*window_, request, r);
}

TEST_F(PlannerTest, SimplificationShortensTheRrtPath) {
  PlanRequest raw_request = Request("rrt", 11);
  raw_request.simplify = false;
  const PlanResult raw = PlanFormationPath(*window_, raw_request);
  const PlanResult simplified = PlanFormationPath(*window_, Request("rrt", 11));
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
    // The planners stop on their own (first solution / refinement budget), never on the
    // clock, so the runs are reproducible.
    const PlanResult a = PlanFormationPath(*window_, Request(algorithm, 42));
    const PlanResult b = PlanFormationPath(*window_, Request(algorithm, 42));
    const PlanResult c = PlanFormationPath(*window_, Request(algorithm, 43));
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
    const PlanResult a = PlanFormationPath(*easy_, Request(algorithm, 8));
    const PlanResult b = PlanFormationPath(*easy_, Request(algorithm, 8));
    ASSERT_EQ(a.status, PlanStatus::kSolved);
    ASSERT_EQ(b.status, PlanStatus::kSolved);
    EXPECT_EQ(a.formation, b.formation);
    EXPECT_EQ(a.stats.validity_checks, b.stats.validity_checks);
  }
}

TEST_F(PlannerTest, ConcurrentPlansOnOneSceneMatchSequentialOnes) {
  // No global state: two threads planning on the same Scene get the sequential answers.
  const PlanResult expected5 = PlanFormationPath(*window_, Request("rrt", 5));
  const PlanResult expected6 = PlanFormationPath(*window_, Request("rrtconnect", 6));
  PlanResult got5, got6;
  std::thread t5([&] { got5 = PlanFormationPath(*window_, Request("rrt", 5)); });
  std::thread t6([&] { got6 = PlanFormationPath(*window_, Request("rrtconnect", 6)); });
  t5.join();
  t6.join();
  ASSERT_EQ(expected5.status, PlanStatus::kSolved);
  ASSERT_EQ(expected6.status, PlanStatus::kSolved);
  EXPECT_EQ(got5.formation, expected5.formation);
  EXPECT_EQ(got6.formation, expected6.formation);
}

TEST_F(PlannerTest, ThreadedRaceReturnsTheSearchWithFewestQueriesReproducibly) {
  // Searches i = 0, 1, 2 of a race are the single-threaded searches of seeds 40 + i: the race
  // returns exactly the one that solved with the fewest search queries (ties: lowest index),
  // whatever the threads' timing, and the same on every run.
  for (const std::string algorithm : {"rrt", "rrtconnect"}) {
    SCOPED_TRACE(algorithm);
    std::vector<PlanResult> alone;
    int winner = -1;
    for (std::uint32_t i = 0; i < 3; ++i) {
      alone.push_back(PlanFormationPath(*window_, Request(algorithm, 40 + i)));
      ASSERT_EQ(alone.back().status, PlanStatus::kSolved);
      EXPECT_EQ(alone.back().stats.seed, 40 + i);
      if (winner < 0 || alone[i].stats.search_checks < alone[winner].stats.search_checks) {
        winner = static_cast<int>(i);
      }
    }
    PlanRequest request = Request(algorithm, 40);
    request.threads = 3;
    for (int run = 0; run < 2; ++run) {
      const PlanResult raced = PlanFormationPath(*window_, request);
      ASSERT_EQ(raced.status, PlanStatus::kSolved);
      EXPECT_EQ(raced.stats.seed, 40u + static_cast<std::uint32_t>(winner));
      EXPECT_EQ(raced.formation, alone[winner].formation);
      EXPECT_EQ(raced.stats.search_checks, alone[winner].stats.search_checks);
      EXPECT_EQ(raced.stats.validity_checks, alone[winner].stats.validity_checks);
      ExpectConsistentResult(*window_, request, raced);
    }
  }
}

TEST_F(PlannerTest, ThreadedRaceThatNobodyWinsReturnsSearchZerosOutcome) {
  // The sealed goal: every search ends on its own check budget; the outcome (rrt: an
  // approximate path) is search 0's, i.e. that of the request's seed alone.
  PlanRequest request = Request("rrt", 3);
  request.max_checks = 3000;
  const PlanResult alone = PlanFormationPath(*sealed_, request);
  request.threads = 2;
  const PlanResult raced = PlanFormationPath(*sealed_, request);
  EXPECT_NE(alone.status, PlanStatus::kSolved);
  EXPECT_EQ(raced.status, alone.status);
  EXPECT_EQ(raced.stats.seed, 3u);
  EXPECT_EQ(raced.formation, alone.formation);
  EXPECT_EQ(raced.stats.search_checks, alone.stats.search_checks);
}

TEST_F(PlannerTest, CoarseResolutionPathsAreValidAtTheirResolution) {
  // A 1 cm plate with a window, planned at a coarse 0.2 m resolution: samples that far apart
  // would step over the plate (the body is 0.16 m thick) but for their clearance of half the
  // resolution, and shortcuts cut segments where their samples did not lie. Whatever comes
  // back must still be valid at every state of the half-resolution re-check.
  std::vector<Facet> facets;
  for (const auto& box : WallWithWindow(0.005, 0.5)) AddBox(box.first, box.second, false, &facets);
  const auto scene_ptr = WithMesh(BaseScenario("thin"), dir_->path() / "thin.stl", facets);
  const Scene& scene = *scene_ptr;
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    SCOPED_TRACE(seed);
    PlanRequest request = Request("rrt", seed);
    request.motion_resolution_m = 0.2;
    const PlanResult r = PlanFormationPath(scene, request);
    ASSERT_EQ(r.status, PlanStatus::kSolved);
    EXPECT_TRUE(DenseValid(scene, r.formation, request.motion_resolution_m));
  }
}

TEST_F(PlannerTest, InvalidStartAndGoalReportTheRule) {
  PlanRequest request = Request("rrt", 1);
  request.override_endpoints = true;
  request.start = State(-3, 0, 1.625, 90, 0.6, 0);  // outside the bounds
  request.goal = window_->scenario().goal;
  PlanResult r = PlanFormationPath(*window_, request);
  EXPECT_EQ(r.status, PlanStatus::kInvalidStart);
  EXPECT_EQ(r.failed_rule, StateRule::kOutOfBounds);
  EXPECT_TRUE(r.formation.empty());
  EXPECT_EQ(r.stats.validity_checks, 1);  // the start's check, nothing planned
  EXPECT_EQ(r.stats.search_checks, 1);

  request.start = window_->scenario().start;
  request.goal = State(0, 1.25, 1.625, 0, 0.6, 0);  // inside the wall
  r = PlanFormationPath(*window_, request);
  EXPECT_EQ(r.status, PlanStatus::kInvalidGoal);
  EXPECT_EQ(r.failed_rule, StateRule::kCollision);
  EXPECT_EQ(r.stats.validity_checks, 2);  // the start's and the goal's

  request.goal = State(1.25, 0, 1.625, 0, 1.1, 0);  // d above its maximum
  r = PlanFormationPath(*window_, request);
  EXPECT_EQ(r.status, PlanStatus::kInvalidGoal);
  EXPECT_EQ(r.failed_rule, StateRule::kDistanceAboveMax);

  request.goal = State(1.25, 0, 1.625, 0, 0.6, 70);  // theta above its maximum
  r = PlanFormationPath(*window_, request);
  EXPECT_EQ(r.status, PlanStatus::kInvalidGoal);
  EXPECT_EQ(r.failed_rule, StateRule::kThetaAboveMax);
}

// The most collision queries one planner iteration made past a spent budget in these scenes
// (measured: rrt ≤ 30, rrtconnect ≤ 45, prm ≤ 150 — a milestone with its 10 connections), with
// room to spare: the search notices the budget at its next termination check.
constexpr long kIterationChecks = 1000;

TEST_F(PlannerTest, UnreachableGoalEndsOnTheCheckBudget) {
  // The goal is valid (in the cavity) but sealed off: only the budget ends the search (the
  // clock, at kNeverReachedS, does not).
  ASSERT_EQ(sealed_->Check(sealed_->scenario().goal), StateRule::kValid);
  ASSERT_EQ(sealed_->Check(sealed_->scenario().start), StateRule::kValid);
  for (const std::string algorithm : {"rrt", "rrtconnect", "prm"}) {
    SCOPED_TRACE(algorithm);
    PlanRequest request = Request(algorithm, 5);
    request.simplify = false;
    request.max_checks = 20000;
    const PlanResult r = PlanFormationPath(*sealed_, request);
    EXPECT_TRUE(r.status == PlanStatus::kTimeout || r.status == PlanStatus::kApproximate)
        << ToString(r.status);
    EXPECT_GE(r.stats.search_checks, request.max_checks);
    EXPECT_LE(r.stats.search_checks, request.max_checks + kIterationChecks);
    EXPECT_GE(r.stats.validity_checks, r.stats.search_checks);  // + the re-check of a path
    if (r.status == PlanStatus::kApproximate) {
      EXPECT_EQ(r.formation.front(), sealed_->scenario().start);
      EXPECT_TRUE(DenseValid(*sealed_, r.formation, request.motion_resolution_m));
    } else {
      EXPECT_TRUE(r.formation.empty());
    }
  }
}

TEST_F(PlannerTest, TheCheckBudgetMakesTheOutcomeReproducible) {
  // The narrow window takes rrt (seed 7) about 20,000 queries: 2,000 end the search short of
  // it, the same way every time (the same queries, the same partial path).
  PlanRequest request = Request("rrt", 7);
  request.max_checks = 2000;
  const PlanResult a = PlanFormationPath(*narrow_, request);
  const PlanResult b = PlanFormationPath(*narrow_, request);
  EXPECT_NE(a.status, PlanStatus::kSolved) << ToString(a.status);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.formation, b.formation);
  EXPECT_EQ(a.stats.search_checks, b.stats.search_checks);
  EXPECT_EQ(a.stats.validity_checks, b.stats.validity_checks);
  EXPECT_GE(a.stats.search_checks, request.max_checks);
  EXPECT_LE(a.stats.search_checks, request.max_checks + kIterationChecks);
  // A larger budget goes on from the same start: more queries, and here the solution.
  request.max_checks = kCheckBudget;
  const PlanResult solved = PlanFormationPath(*narrow_, request);
  ASSERT_EQ(solved.status, PlanStatus::kSolved);
  EXPECT_GT(solved.stats.search_checks, a.stats.search_checks);
  EXPECT_LT(solved.stats.search_checks, request.max_checks);
  // ... the one an unlimited budget finds: a budget that is not spent changes nothing.
  request.max_checks = 0;
  const PlanResult unlimited = PlanFormationPath(*narrow_, request);
  EXPECT_EQ(unlimited.formation, solved.formation);
  EXPECT_EQ(unlimited.stats.validity_checks, solved.stats.validity_checks);
}

TEST_F(PlannerTest, EveryPlannerNameSolvesTheEasyScene) {
  for (const std::string& algorithm : PlannerNames()) {
    SCOPED_TRACE(algorithm);
    PlanRequest request = Request(algorithm, 9);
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
      PlanRequest request = Request(algorithm, 4);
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

// The message of the std::invalid_argument that planning `request` throws ("" if none).
std::string PlanError(const Scene& scene, const PlanRequest& request) {
  try {
    PlanFormationPath(scene, request);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST_F(PlannerTest, UnknownAlgorithmAndBadSettingsThrowNamingTheField) {
  const std::string unknown = PlanError(*easy_, Request("astar", 1));
  EXPECT_NE(unknown.find("PlanRequest::algorithm 'astar'"), std::string::npos) << unknown;
  for (const std::string& name : PlannerNames()) {
    EXPECT_NE(unknown.find(name), std::string::npos) << unknown;
  }
  struct Case {
    void (*set)(PlanRequest*);
    const char* message;
  };
  const Case cases[] = {
      {[](PlanRequest* r) { r->time_limit_s = 0; },
       "PlanRequest::time_limit_s must be in (0, 1e+05] s, got 0"},
      {[](PlanRequest* r) { r->time_limit_s = std::nan(""); },
       "PlanRequest::time_limit_s must be in (0, 1e+05] s, got nan"},
      {[](PlanRequest* r) { r->motion_resolution_m = 0; },
       "PlanRequest::motion_resolution_m must be in [1e-05, 1], got 0"},
      {[](PlanRequest* r) { r->simplify_time_s = -1; },
       "PlanRequest::simplify_time_s must be in [0, 1e+05], got -1"},
      {[](PlanRequest* r) { r->max_checks = -1; },
       "PlanRequest::max_checks must be >= 0 (0: unlimited), got -1"},
      {[](PlanRequest* r) { r->threads = -1; },
       "PlanRequest::threads must be an integer in [0, 256], got -1"},
      {[](PlanRequest* r) { r->threads = 257; },
       "PlanRequest::threads must be an integer in [0, 256], got 257"},
  };
  for (const Case& c : cases) {
    PlanRequest request = Request("rrt", 1);
    c.set(&request);
    EXPECT_EQ(PlanError(*easy_, request), c.message);
  }
  // Checked before any planning: even with endpoints that would end it at once.
  PlanRequest request = Request("rrt", 1);
  request.override_endpoints = true;
  request.start = State(-3, 0, 1.625, 90, 0.6, 0);  // outside the bounds
  request.max_checks = -5;
  EXPECT_NE(PlanError(*easy_, request).find("max_checks"), std::string::npos);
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
  EXPECT_EQ(r.start, s.start);
  EXPECT_EQ(r.goal, s.goal);
  EXPECT_EQ(r.max_checks, 0);  // scenario files set no budget
}

// ---------------------------------------------------------------------------------------------
// CheckedPath.

TEST_F(PlannerTest, CheckedPathAcceptsAPlannedPathAsThePlannerReturnedIt) {
  const PlanRequest request = Request("rrt", 3);
  const PlanResult planned = PlanFormationPath(*window_, request);
  ASSERT_EQ(planned.status, PlanStatus::kSolved);
  const PlanResult checked = CheckedPath(*window_, planned.formation, request.motion_resolution_m);
  EXPECT_EQ(checked.status, PlanStatus::kSolved);
  EXPECT_EQ(checked.formation, planned.formation);
  EXPECT_EQ(checked.uav1, planned.uav1);
  EXPECT_EQ(checked.uav2, planned.uav2);
  // The same dense samples: the same lengths, bit for bit.
  EXPECT_EQ(checked.stats.uav1_path_length_m, planned.stats.uav1_path_length_m);
  EXPECT_EQ(checked.stats.uav2_path_length_m, planned.stats.uav2_path_length_m);
  EXPECT_EQ(checked.stats.raw_waypoints, static_cast<int>(planned.formation.size()));
  EXPECT_GT(checked.stats.validity_checks, 0);
  EXPECT_EQ(checked.stats.search_checks, 0);
}

TEST_F(PlannerTest, CheckedPathNamesTheWaypointOrSegmentThatBreaksARule) {
  auto message = [&](const std::vector<FormationState>& formation, double resolution_m) {
    try {
      CheckedPath(*window_, formation, resolution_m);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  const FormationState start = window_->scenario().start, goal = window_->scenario().goal;
  // Straight through the wall (beside the window): the first segment collides.
  EXPECT_EQ(message({start, goal}, 0.01),
            "CheckedPath: the path is not valid in this scene: segment 0 (waypoints 0-1): " +
                std::string(ToString(StateRule::kCollision)));
  FormationState outside = start;
  outside[kCentreX] = -3;
  EXPECT_EQ(message({outside, start}, 0.01),
            "CheckedPath: the path is not valid in this scene: waypoint 0: " +
                std::string(ToString(StateRule::kOutOfBounds)));
  EXPECT_EQ(message({start}, 0.01), "CheckedPath: formation needs at least 2 waypoints, got 1");
  EXPECT_EQ(message({}, 0.01), "CheckedPath: formation needs at least 2 waypoints, got 0");
  EXPECT_EQ(message({start, start}, 0), "CheckedPath: resolution_m must be finite and > 0, got 0");
  EXPECT_EQ(message({start, start}, 0.01), "no exception");
}

// ---------------------------------------------------------------------------------------------
// Status names.

TEST(PlanStatus, SnakeCaseNames) {
  EXPECT_STREQ(ToString(PlanStatus::kSolved), "solved");
  EXPECT_STREQ(ToString(PlanStatus::kApproximate), "approximate");
  EXPECT_STREQ(ToString(PlanStatus::kTimeout), "timeout");
  EXPECT_STREQ(ToString(PlanStatus::kInvalidStart), "invalid_start");
  EXPECT_STREQ(ToString(PlanStatus::kInvalidGoal), "invalid_goal");
}

}  // namespace
}  // namespace tetherplan
